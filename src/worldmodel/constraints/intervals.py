r"""Interval constraints and unions of boxes (thesis §3.4, "Intervall Constraints").

A k-dimensional *interval* (a box) is ``I = [a, b] = {x | a <= x <= b}`` with the order taken
component-wise (3.25). A constraint that is a finite union of boxes is an element of the set
``I_U`` of (3.26); the boxes themselves are one chosen finite cover ``[iota]`` of it (3.27).
:class:`BoxUnion` stores such a cover as one float array ``bounds`` of shape ``(n, k, 2)``
(``bounds[i, j] = (lower, upper)`` of box ``i`` on axis ``j``).

Conventions of the boxes
------------------------
* Boxes are **closed**; degenerate boxes (``lower == upper`` on some axes, e.g. points) are
  allowed. Two boxes that only touch therefore intersect in a degenerate box.
* ``n = 0`` is the empty union; every operation accepts it.
* Bounds must be finite. The only exception is :meth:`BoxUnion.universe`, which may be
  unbounded (``lower = -inf`` and/or ``upper = +inf``) to stand for the universe ``U``.
  Operations that need a centre (:attr:`BoxUnion.centres`, :meth:`BoxUnion.scale_about_centre`)
  reject unbounded boxes; volumes and the diameter of an unbounded box are ``inf``.
* Objects are immutable: ``bounds`` is read-only and every operation returns a new object.
* The result of a pairwise operation (:meth:`BoxUnion.intersect`, :meth:`BoxUnion.soft_cut`)
  lists the pairs ``(i, j)`` in row-major order (box ``i`` of ``self``, box ``j`` of ``other``).
* ``==`` compares *representations* (the same boxes in the same order), not point sets.

Equations covered: (3.25)-(3.42), Definitions 3.4.2/3.4.3, Corollary 3.4.1 and Algorithm 3.
The ambiguity measure ``Amb`` is (3.14) (largest Euclidean distance of two points, with
``Amb(empty) = -1``) -- :meth:`BoxUnion.diameter` -- or, as in figure 3.6, the area/volume of
the union -- :meth:`BoxUnion.union_volume`.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v

__all__ = [
    "BoxUnion", "as_box_union", "hull_union", "merge_condition", "enlargement_factor",
    "caption_factor", "algorithm3_printed", "MERGE_RTOL",
]

Array = NDArray[np.float64]
Measure = Literal["area", "diameter"]

#: relative tolerance of the merge condition (3.41): ``Amb(H) <= delta * Amb(C u D) * (1 +
#: MERGE_RTOL)``. It absorbs the rounding of ``u - l`` so that e.g. two exactly adjacent,
#: aligned boxes merge with ``delta = 1`` although their areas are computed in floating point.
MERGE_RTOL = 1e-12

#: largest dimension k of a box (a union of boxes of dimension 10**6 is not a thing)
MAX_DIM = 1_000_000

#: largest number of cells of the coordinate-compression grid of :meth:`BoxUnion.union_volume`
MAX_GRID_CELLS = 50_000_000

#: work size (elements) of one chunk of :meth:`BoxUnion.contains`
_CHUNK = 1 << 22


def _check_measure(measure: Any) -> str:
    return v.choice("measure", measure, ("area", "diameter"))


def _box_volumes(lower: Array, upper: Array) -> Array:
    """Volumes of boxes given by ``(..., k)`` bounds; degenerate boxes have volume 0 even if
    another side is infinite."""
    w = upper - lower
    with np.errstate(invalid="ignore"):
        vol = np.prod(w, axis=-1)
    return np.where(np.any(w == 0, axis=-1), 0.0, vol)


class BoxUnion:
    r"""A finite union of closed k-dimensional boxes, thesis (3.25)-(3.27).

    Parameters
    ----------
    bounds : array_like, shape (n, k, 2)
        ``bounds[i, j] = (lower, upper)`` of box ``i`` on axis ``j``; ``n = 0`` (shape
        ``(0, k, 2)``) is the empty union, ``k >= 1``. The array is copied.
    allow_unbounded : bool, default False
        Accept ``lower = -inf`` / ``upper = +inf`` (used by :meth:`universe`). ``lower =
        +inf`` or ``upper = -inf`` is never accepted.

    Raises
    ------
    ValueError
        Naming ``bounds``: wrong shape, NaN, infinite bounds, or ``lower > upper`` (the message
        gives the index of the offending box and axis); naming ``allow_unbounded`` if it is
        not True or False.

    Notes
    -----
    The union represents the constraint ``iota = U_{I in [iota]} I`` of (3.26); the stored
    boxes are the fixed cover ``[iota]`` of (3.27). Covers are not unique, and nothing here
    depends on which one is stored, except the representation-level operations (``n``,
    :meth:`volume` with ``kind="sum"``, ``==``).
    """

    __slots__ = ("_bounds", "_axes")

    def __init__(self, bounds: ArrayLike, *, allow_unbounded: bool = False) -> None:
        arr = np.array(v.real_array("bounds", bounds), dtype=float)     # a copy
        allow_unbounded = v.flag("allow_unbounded", allow_unbounded)
        if arr.ndim != 3 or arr.shape[2] != 2 or arr.shape[1] < 1:
            raise ValueError(f"bounds must have shape (n, k, 2) with k >= 1, got {arr.shape}")
        if np.isnan(arr).any():
            i, j, _ = np.argwhere(np.isnan(arr))[0]
            raise ValueError(f"bounds must not contain NaN (box {i}, axis {j})")
        lo, hi = arr[..., 0], arr[..., 1]
        if allow_unbounded:
            bad = (lo == np.inf) | (hi == -np.inf)
            if bad.any():
                i, j = np.argwhere(bad)[0]
                raise ValueError(f"bounds: box {i} has lower = +inf or upper = -inf on axis {j}")
        elif not np.isfinite(arr).all():
            i, j, _ = np.argwhere(~np.isfinite(arr))[0]
            raise ValueError(f"bounds must be finite (box {i}, axis {j}); only "
                             "BoxUnion.universe may be unbounded")
        inv = lo > hi
        if inv.any():
            i, j = np.argwhere(inv)[0]
            raise ValueError(f"bounds: box {i} has lower > upper on axis {j} "
                             f"({lo[i, j]!r} > {hi[i, j]!r})")
        arr.flags.writeable = False
        self._bounds = arr
        self._axes: tuple[Array, Array] | None = None

    # ------------------------------------------------------------------ construction

    @classmethod
    def _trusted(cls, bounds: Array) -> BoxUnion:
        """Wrap an array that is already known to be valid (no checks, no copy)."""
        out = object.__new__(cls)
        bounds = np.ascontiguousarray(bounds, dtype=float)
        bounds.flags.writeable = False
        out._bounds = bounds
        out._axes = None
        return out

    @classmethod
    def _from_lu(cls, lower: Array, upper: Array) -> BoxUnion:
        return cls._trusted(np.stack((lower, upper), axis=-1))

    @classmethod
    def box(cls, lower: ArrayLike, upper: ArrayLike) -> BoxUnion:
        """One box ``[a, b] = {x | a <= x <= b}`` (3.25), component-wise order.

        Parameters
        ----------
        lower, upper : array_like, shape (k,) or float
            Length-k vectors ``a`` and ``b`` with ``a <= b`` (scalars give k = 1); finite,
            ``k >= 1``.

        Returns
        -------
        BoxUnion
            The union of the one box ``[a, b]`` (n = 1).

        Raises
        ------
        ValueError
            Naming ``lower`` or ``upper`` if they are not finite vectors, have different
            lengths, are empty, or ``lower > upper`` on some axis.
        """
        a = np.atleast_1d(v.finite_array("lower", lower, ndim=(0, 1)))
        b = np.atleast_1d(v.finite_array("upper", upper, ndim=(0, 1)))
        if a.shape != b.shape:
            raise ValueError(f"lower and upper must have the same length, got k = {a.size} "
                             f"and k = {b.size}")
        if a.size < 1:
            raise ValueError("lower must have at least one entry (k >= 1)")
        bad = np.flatnonzero(a > b)
        if bad.size:
            j = bad[0]
            raise ValueError(f"lower must be <= upper component-wise; axis {j}: "
                             f"{a[j]!r} > {b[j]!r}")
        return cls._from_lu(a[None], b[None])

    @classmethod
    def empty(cls, k: int) -> BoxUnion:
        """The empty union (n = 0) in k dimensions.

        Parameters
        ----------
        k : int
            Dimension, ``1 <= k <= MAX_DIM``.

        Returns
        -------
        BoxUnion
            The empty union of bounds shape ``(0, k, 2)``.

        Raises
        ------
        ValueError
            Naming ``k`` if it is not an integer in ``[1, MAX_DIM]``.
        """
        return cls._trusted(np.zeros((0, v.integer("k", k, minimum=1, maximum=MAX_DIM), 2)))

    @classmethod
    def from_boxes(cls, boxes: Iterable[Any], k: int | None = None) -> BoxUnion:
        """The union of a list of boxes.

        Parameters
        ----------
        boxes : iterable
            Items are either :class:`BoxUnion` objects (all their boxes are taken) or pairs
            ``(lower, upper)`` of length-k vectors.
        k : int, optional
            Dimension; required if ``boxes`` is empty, checked otherwise.

        Returns
        -------
        BoxUnion
            All the boxes, in the order given.

        Raises
        ------
        ValueError
            Naming ``boxes`` (and the index of a bad item) if it is not an iterable of boxes,
            if it is empty and ``k`` is not given, or if the dimensions differ (also from
            ``k``); naming ``k`` if it is not an integer ``>= 1``.
        """
        parts: list[Array] = []
        for idx, item in enumerate(v.sequence("boxes", boxes, "an iterable of boxes")):
            if isinstance(item, BoxUnion):
                parts.append(item.bounds)
                continue
            try:
                lower, upper = item
            except (TypeError, ValueError):
                raise ValueError(f"boxes[{idx}] must be a BoxUnion or a pair (lower, upper), "
                                 f"got {v.show(item)}") from None
            try:
                parts.append(cls.box(lower, upper).bounds)
            except ValueError as exc:
                raise ValueError(f"boxes[{idx}]: {exc}") from None
        dims = {p.shape[1] for p in parts}
        if k is not None:
            dims.add(cls.empty(k).k)
        if not dims:
            raise ValueError("boxes is empty; pass k to build an empty union")
        if len(dims) > 1:
            raise ValueError(f"boxes must all have the same dimension, got k in {sorted(dims)}")
        kk = dims.pop()
        if not parts:
            return cls.empty(kk)
        return cls._trusted(np.concatenate(parts, axis=0))

    @classmethod
    def universe(cls, lower: ArrayLike, upper: ArrayLike) -> BoxUnion:
        """The universe ``U`` as one box; unlike :meth:`box` the bounds may be infinite.

        ``BoxUnion.universe([-np.inf] * 3, [np.inf] * 3)`` is all of R^3; finite bounds give a
        bounded universe (e.g. the field). This is the start value ``D <- U`` of Algorithm 2.

        Parameters
        ----------
        lower, upper : array_like, shape (k,)
            Lower and upper corners, vectors of the same length ``k >= 1``; ``-inf`` and
            ``+inf`` are allowed, NaN is not.

        Returns
        -------
        BoxUnion
            The one (possibly unbounded) box ``[lower, upper]``.

        Raises
        ------
        ValueError
            Naming ``lower`` or ``upper`` for NaN or shapes that are not two vectors of the
            same length ``k >= 1``; naming ``bounds`` if ``lower > upper`` on some axis.
        """
        a = np.atleast_1d(v.real_array("lower", lower))
        b = np.atleast_1d(v.real_array("upper", upper))
        for name, arr in (("lower", a), ("upper", b)):
            if np.isnan(arr).any():
                raise ValueError(f"{name} must not contain NaN (infinite bounds are allowed), "
                                 f"got {v.show(arr)}")
        if a.ndim != 1 or b.ndim != 1 or a.shape != b.shape or a.size < 1:
            raise ValueError(f"lower and upper must be vectors of the same length k >= 1, got "
                             f"shapes {a.shape} and {b.shape}")
        return cls(np.stack((a, b), axis=-1)[None], allow_unbounded=True)

    # ------------------------------------------------------------------ basic properties

    @property
    def bounds(self) -> Array:
        """Read-only ``(n, k, 2)`` array of (lower, upper) bounds."""
        return self._bounds

    @property
    def n(self) -> int:
        """Number of boxes in the cover."""
        return self._bounds.shape[0]

    @property
    def k(self) -> int:
        """Dimension of the boxes."""
        return self._bounds.shape[1]

    @property
    def is_empty(self) -> bool:
        """True for n = 0 (all stored boxes are non-empty, so this is the empty set)."""
        return self.n == 0

    @property
    def is_bounded(self) -> bool:
        """True unless some bound is infinite (only possible for :meth:`universe`)."""
        return bool(np.isfinite(self._bounds).all())

    @property
    def lower(self) -> Array:
        """``(n, k)`` lower corners ``a``."""
        return self._bounds[..., 0]

    @property
    def upper(self) -> Array:
        """``(n, k)`` upper corners ``b``."""
        return self._bounds[..., 1]

    def _axis_major(self) -> tuple[Array, Array]:
        """Cached contiguous ``(k, n)`` copies of the lower and upper bounds (fast outer ops)."""
        if self._axes is None:
            lt = np.ascontiguousarray(self._bounds[..., 0].T)
            ht = np.ascontiguousarray(self._bounds[..., 1].T)
            lt.flags.writeable = False
            ht.flags.writeable = False
            self._axes = (lt, ht)
        return self._axes

    @property
    def widths(self) -> Array:
        """``(n, k)`` side lengths ``b - a``."""
        return self.upper - self.lower

    @property
    def centres(self) -> Array:
        """``(n, k)`` box centres ``(a + b) / 2``; ValueError for unbounded boxes."""
        if not self.is_bounded:
            raise ValueError("centres: the union has unbounded boxes")
        return 0.5 * (self.lower + self.upper)

    def __len__(self) -> int:
        return self.n

    def __iter__(self) -> Iterator[BoxUnion]:
        """Iterate over the boxes, each as a one-box union."""
        for i in range(self.n):
            yield BoxUnion._trusted(self._bounds[i:i + 1])

    def __getitem__(self, index: Any) -> BoxUnion:
        """Select boxes (int, slice, index array or boolean mask); returns a BoxUnion."""
        sel = self._bounds[index]
        if sel.ndim == 2:
            sel = sel[None]
        return BoxUnion._trusted(sel)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BoxUnion):
            return NotImplemented
        return self._bounds.shape == other._bounds.shape and bool(
            np.array_equal(self._bounds, other._bounds))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        if self.n <= 3:
            body = ", ".join(
                "[" + " x ".join(f"[{lo:g}, {hi:g}]" for lo, hi in box) + "]"
                for box in self._bounds)
            return f"BoxUnion(k={self.k}, n={self.n}: {body})"
        return f"BoxUnion(k={self.k}, n={self.n})"

    def _check_other(self, other: Any, name: str = "other") -> BoxUnion:
        if not isinstance(other, BoxUnion):
            raise ValueError(f"{name} must be a BoxUnion, got {type(other).__name__}")
        if other.k != self.k:
            raise ValueError(f"dimension mismatch: self has k = {self.k}, {name} has "
                             f"k = {other.k}")
        return other

    def _points(self, points: ArrayLike, name: str = "points") -> tuple[Array, bool]:
        pts = v.finite_array(name, points, ndim=(1, 2))
        single = pts.ndim == 1
        pts = np.atleast_2d(pts)
        if pts.shape[1] != self.k:
            raise ValueError(f"{name} must have shape (m, {self.k}) for k = {self.k}, got "
                             f"{np.shape(points)}")
        return pts, single

    # ------------------------------------------------------------------ membership

    def contains(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Which points lie in the union (closed boxes): ``x in iota  <=>  exists I: a <= x <= b``.

        Parameters
        ----------
        points : array_like, shape (m, k) or (k,)
            Finite points (one ``(k,)`` point gives a 0-d result).

        Returns
        -------
        inside : numpy.ndarray of bool, shape (m,)
            Whether each point lies in some box. Cost O(m n k), vectorised in chunks.

        Raises
        ------
        ValueError
            Naming ``points`` if they are not finite or not of shape ``(m, k)`` / ``(k,)``.
        """
        pts, single = self._points(points)
        m = pts.shape[0]
        out = np.zeros(m, dtype=bool)
        if self.n and m:
            lo, hi = self.lower, self.upper
            step = max(1, _CHUNK // max(1, self.n * self.k))
            for s in range(0, m, step):
                p = pts[s:s + step, None, :]
                out[s:s + step] = np.any(np.all((lo <= p) & (p <= hi), axis=-1), axis=1)
        return out[0] if single else out

    # ------------------------------------------------------------------ set operations

    def intersect(self, other: BoxUnion) -> BoxUnion:
        r"""Intersection of two unions, (3.28):

        .. math:: \iota_1 \cap \iota_2 = \bigcup_{I \in [\iota_1], J \in [\iota_2]} (I \cap J),
                  \qquad [a, b] \cap [c, d] = [\max(a, c), \min(b, d)].

        All ``n1 * n2`` candidate boxes are formed in one broadcast; empty ones (``max > min``
        on some axis) are dropped, touching ones are kept as degenerate boxes. Pairs are in
        row-major order. Cost O(n1 n2 k).

        Parameters
        ----------
        other : BoxUnion
            The second union, of the same dimension k.

        Returns
        -------
        BoxUnion
            The non-empty pairwise intersections ``I cap J``.

        Raises
        ------
        ValueError
            If ``other`` is not a BoxUnion or has a different dimension (the message names
            both k).
        """
        other = self._check_other(other)
        l1, h1 = self._axis_major()
        l2, h2 = other._axis_major()
        los, his = [], []
        keep: NDArray[np.bool_] | None = None
        for j in range(self.k):                      # loop over the k axes, not the boxes
            lo = np.maximum.outer(l1[j], l2[j])
            hi = np.minimum.outer(h1[j], h2[j])
            ok = lo <= hi
            keep = ok if keep is None else np.logical_and(keep, ok, out=keep)
            los.append(lo)
            his.append(hi)
        assert keep is not None
        idx = np.flatnonzero(keep)
        out = np.empty((idx.size, self.k, 2))
        for j in range(self.k):
            out[:, j, 0] = los[j].ravel()[idx]
            out[:, j, 1] = his[j].ravel()[idx]
        return BoxUnion._trusted(out)

    def __and__(self, other: BoxUnion) -> BoxUnion:
        return self.intersect(other)

    def union(self, other: BoxUnion) -> BoxUnion:
        """Set union: the two covers concatenated (boxes of ``self`` first).

        Parameters
        ----------
        other : BoxUnion
            The second union, of the same dimension k.

        Returns
        -------
        BoxUnion
            The ``n1 + n2`` boxes of both covers.

        Raises
        ------
        ValueError
            If ``other`` is not a BoxUnion or has a different dimension.
        """
        other = self._check_other(other)
        return BoxUnion._trusted(np.concatenate((self._bounds, other._bounds), axis=0))

    def __or__(self, other: BoxUnion) -> BoxUnion:
        return self.union(other)

    # ------------------------------------------------------------------ projections, hull

    def project(self, var: int) -> tuple[float, float] | None:
        r"""Projection interval ``I_v(M)`` of the union on variable ``var`` (Def. 3.4.2).

        The smallest interval containing the projection ``pi_v(M)``: ``[min pi_v(M),
        max pi_v(M)]``, i.e. the smallest lower and the largest upper bound of the boxes on
        that axis. ``None`` for the empty union (the projection of the empty set is empty).

        Parameters
        ----------
        var : int
            Index of the variable (axis), ``0 <= var <= k - 1``.

        Returns
        -------
        interval : tuple of float or None
            ``(min, max)`` of the projection, or None if the union is empty.

        Raises
        ------
        ValueError
            Naming ``var`` if it is not an integer in ``[0, k - 1]``.
        """
        var = v.integer("var", var, minimum=0, maximum=self.k - 1)
        if self.is_empty:
            return None
        return float(self.lower[:, var].min()), float(self.upper[:, var].max())

    def projection_box(self) -> Array | None:
        r"""``I_{v1}(M) x ... x I_{vk}(M)`` as a ``(k, 2)`` array (None if empty).

        By Theorem 3.4.1 (2) this product of projection intervals is the minimal conservative
        interval containing ``M``; it is the interval hull (3.40) of the boxes, see
        :meth:`hull`.

        Returns
        -------
        box : numpy.ndarray, shape (k, 2), or None
            ``(lower, upper)`` of the projection interval per axis; None if the union is
            empty.
        """
        if self.is_empty:
            return None
        return np.stack((self.lower.min(axis=0), self.upper.max(axis=0)), axis=-1)

    def hull(self) -> BoxUnion:
        r"""Interval hull ``H_I(C)`` of the boxes, Def. 3.4.3 and (3.40):

        .. math:: H_I(\mathcal C) = \bigcap_{D \in \mathcal I,\ \forall C \in \mathcal C:
                  C \subset D} D,

        the smallest box containing every box: lower = min of the lower corners, upper = max of
        the upper corners. One box, or the empty union if ``self`` is empty.

        Returns
        -------
        BoxUnion
            The hull as one box (n = 1), or the empty union (n = 0).
        """
        pb = self.projection_box()
        if pb is None:
            return BoxUnion.empty(self.k)
        return BoxUnion._trusted(pb[None])

    # ------------------------------------------------------------------ soft cut

    def soft_cut(self, other: BoxUnion, lam: float) -> BoxUnion:
        r"""Soft cut ``self cap_lambda other = d_lambda(self, other)``, (3.30)-(3.33).

        For boxes ``I = [a_I, b_I]`` and ``J = [a_J, b_J]`` (3.32):

        .. math:: d_\lambda(I, J) = I (1-\lambda) + J \lambda
                  = [(1-\lambda) a_I + \lambda a_J,\ (1-\lambda) b_I + \lambda b_J],

        the Minkowski combination of (3.30). By distributivity (3.33)-(3.38) in both arguments
        the soft cut of two unions is the union of all ``n1 * n2`` pairwise soft cuts (row-major
        order); none of them is empty. ``lam = 0`` gives ``self`` (repeated per box of ``other``),
        ``lam = 1`` gives ``other``. Conservative (3.31): ``A cap B`` is contained in the result.

        Parameters
        ----------
        other : BoxUnion
            The second union, of the same dimension k.
        lam : float
            Weight ``lambda`` in [0, 1].

        Returns
        -------
        BoxUnion
            The ``n1 * n2`` pairwise soft cuts, in row-major order.

        Raises
        ------
        ValueError
            If ``other`` is not a BoxUnion, the dimensions differ, or ``lam`` is not in
            [0, 1].
        """
        other = self._check_other(other)
        lam = v.in_range("lam", lam, 0.0, 1.0)

        l1, h1 = self._axis_major()
        l2, h2 = other._axis_major()
        n1, n2 = self.n, other.n
        out = np.empty((n1, n2, self.k, 2))
        for j in range(self.k):                      # loop over the k axes, not the boxes
            for side, (x, y) in enumerate(((l1[j], l2[j]), (h1[j], h2[j]))):
                if lam == 0.0:                       # exact ends (also for infinite bounds)
                    out[:, :, j, side] = x[:, None]
                elif lam == 1.0:
                    out[:, :, j, side] = y[None, :]
                else:
                    out[:, :, j, side] = np.add.outer((1.0 - lam) * x, lam * y)
        return BoxUnion._trusted(out.reshape(n1 * n2, self.k, 2))

    # ------------------------------------------------------------------ measures

    def volume(self, kind: Literal["sum", "union"] = "sum") -> float:
        """Volume of the boxes.

        Parameters
        ----------
        kind : {"sum", "union"}, default "sum"
            ``"sum"``: sum of the box volumes (overlaps counted repeatedly; depends on the
            cover). ``"union"``: the measure of the point set, :meth:`union_volume`.

        Returns
        -------
        float
            The volume (0 for the empty union; ``inf`` for an unbounded box of positive
            volume).

        Raises
        ------
        ValueError
            Naming ``kind`` if it is neither ``"sum"`` nor ``"union"``; if the volume of a
            bounded union overflows; from :meth:`union_volume` for ``"union"``.
        """
        kind = v.choice("kind", kind, ("sum", "union"))
        if kind == "union":
            return self.union_volume()
        with np.errstate(over="ignore", invalid="ignore"):
            out = float(_box_volumes(self.lower, self.upper).sum()) if self.n else 0.0
        return self._bounded_result(out, "sum of the box volumes")

    def union_volume(self) -> float:
        r"""Exact Lebesgue measure of the union (overlaps counted once), any k.

        Coordinate compression: per axis the sorted distinct bounds of the boxes cut the
        space into a grid of ``M_1 x ... x M_k`` cells (``M_j <= 2n - 1``); every cell is either
        inside or outside every box. Coverage counts are built with a k-dimensional difference
        array (``+-1`` at the ``2^k`` corners of each box, then a cumulative sum along each axis)
        and the volume is the sum of the covered cells' volumes.

        Complexity: O(n 2^k + k prod M_j) time and O(prod M_j) memory, i.e. O(k (2n)^k) --
        instantaneous for the few hundred boxes in 2-3 D used here. Degenerate boxes
        (volume 0) are dropped first. Raises ValueError if the grid would exceed
        :data:`MAX_GRID_CELLS` cells. Returns ``inf`` if an unbounded box has positive
        volume.

        Returns
        -------
        float
            The measure of the union; 0 for the empty union.

        Raises
        ------
        ValueError
            If the compression grid would exceed :data:`MAX_GRID_CELLS` cells, or the volume of
            a bounded union overflows.
        """
        if self.is_empty:
            return 0.0
        with np.errstate(over="ignore", invalid="ignore"):
            vols = _box_volumes(self.lower, self.upper)
        if np.isinf(vols).any():
            return self._bounded_result(float("inf"), "volume of the union")
        pos = vols > 0
        if not pos.any():
            return 0.0
        lo, hi = self.lower[pos], self.upper[pos]
        n, k = lo.shape
        if n == 1:
            return self._bounded_result(float(vols[pos][0]), "volume of the union")
        edges = [np.unique(np.concatenate((lo[:, j], hi[:, j]))) for j in range(k)]
        shape = tuple(e.size - 1 for e in edges)
        cells = int(np.prod(np.array(shape, dtype=np.int64)))
        if cells > MAX_GRID_CELLS:
            raise ValueError(f"union_volume: compression grid of {cells} cells exceeds "
                             f"MAX_GRID_CELLS = {MAX_GRID_CELLS}")
        i_lo = np.stack([np.searchsorted(edges[j], lo[:, j]) for j in range(k)], axis=1)
        i_hi = np.stack([np.searchsorted(edges[j], hi[:, j]) for j in range(k)], axis=1)
        full = tuple(s + 1 for s in shape)
        corners = (np.arange(2 ** k)[:, None] >> np.arange(k)[None, :]) & 1   # (2^k, k)
        flat = []
        signs = []
        for c in corners:                                  # 2^k corner patterns
            idx = np.where(c.astype(bool), i_hi, i_lo)     # (n, k) grid indices
            flat.append(np.ravel_multi_index(tuple(idx.T), full))
            signs.append(np.full(n, -1 if c.sum() % 2 else 1))
        diff = np.bincount(np.concatenate(flat), weights=np.concatenate(signs),
                           minlength=int(np.prod(full))).reshape(full)
        for j in range(k):
            np.cumsum(diff, axis=j, out=diff)
        covered = (diff[tuple(slice(0, s) for s in shape)] > 0.5).astype(float)
        with np.errstate(over="ignore", invalid="ignore"):
            for e in reversed(edges):                      # contract with the cell widths
                covered = covered @ np.diff(e)
        return self._bounded_result(float(covered), "volume of the union")

    def diameter(self) -> float:
        r"""Ambiguity ``Amb`` (3.14) of the union under the Euclidean metric.

        ``Amb(P) = max{d(p, p') | p, p' in P}``. For boxes ``i`` and ``j`` the farthest points
        are corners, with per-axis distance ``max(|u_i - l_j|, |u_j - l_i|)``; the diameter is
        the maximum over all ``n^2`` box pairs (one broadcast, O(n^2 k)). ``Amb(empty) = -1``
        as defined after (3.14).

        Returns
        -------
        float
            The diameter; -1 for the empty union, ``inf`` for an unbounded one.

        Raises
        ------
        ValueError
            If the diameter of a bounded union overflows.
        """
        if self.is_empty:
            return -1.0
        if not self.is_bounded:
            return float("inf")
        lo, hi = self.lower, self.upper
        best = 0.0
        step = max(1, _CHUNK // max(1, self.n * self.k))
        with np.errstate(over="ignore", invalid="ignore"):
            for s in range(0, self.n, step):
                d = np.maximum(np.abs(hi[s:s + step, None, :] - lo[None, :, :]),
                               np.abs(hi[None, :, :] - lo[s:s + step, None, :]))
                best = max(best, float(np.sqrt(np.einsum("ijk,ijk->ij", d, d).max())))
        return self._bounded_result(best, "diameter")

    def amb(self, measure: Measure = "diameter") -> float:
        """The ambiguity ``Amb`` of the union.

        The ambiguity of the union: :meth:`diameter` (3.14) or, with ``measure="area"``,
        :meth:`union_volume` (the measure of figure 3.6). Both are -1 for the empty union.

        Parameters
        ----------
        measure : {"diameter", "area"}, default "diameter"
            Which ambiguity measure.

        Returns
        -------
        float
            The ambiguity; -1 for the empty union.

        Raises
        ------
        ValueError
            Naming ``measure`` if it is neither ``"area"`` nor ``"diameter"``; from
            :meth:`diameter` or :meth:`union_volume`.
        """
        measure = _check_measure(measure)
        if self.is_empty:
            return -1.0
        return self.diameter() if measure == "diameter" else self.union_volume()

    # ------------------------------------------------------------------ transformations

    def _bounded_result(self, value: float, what: str) -> float:
        """A measure of a bounded union, which must be finite: the boxes' extent beyond
        about 1e154 per side (or their volume beyond 1.8e308) overflows it."""
        if self.is_bounded and not np.isfinite(value):
            raise ValueError(f"the {what} of {self!r} is not finite: its boxes are too large "
                             "for floating point (the measure overflows)")
        return value

    def _finite(self, bounds: Array, what: str, **argument: Any) -> Array:
        """The bounds of a transformed union, checked: a ValueError naming the argument if
        they overflowed (a union with infinite bounds is not a valid BoxUnion)."""
        if self.is_bounded and not np.all(np.isfinite(bounds)):
            (name, value), = argument.items()
            raise ValueError(f"{name} = {v.show(value)} is too large: the {what} boxes would "
                             f"have bounds beyond the float range (|x| < 1.8e308)")
        return bounds

    def _vector(self, name: str, value: ArrayLike) -> Array:
        arr = v.finite_array(name, value, ndim=(0, 1))
        if arr.ndim == 1 and arr.size != self.k:
            raise ValueError(f"{name} must be a scalar or have length k = {self.k}, got "
                             f"length {arr.size}")
        return arr

    def translate(self, offset: ArrayLike) -> BoxUnion:
        """Shift every box by ``offset`` (scalar or length-k vector).

        Parameters
        ----------
        offset : float or array_like, shape (k,)
            Finite shift, the same for all boxes.

        Returns
        -------
        BoxUnion
            The shifted boxes.

        Raises
        ------
        ValueError
            Naming ``offset`` if it is not finite, not a scalar or length-k vector, or so
            large that the bounds overflow.
        """
        d = self._vector("offset", offset)
        with np.errstate(over="ignore", invalid="ignore"):
            out = self._bounds + d[..., None] if d.ndim else self._bounds + d
        return BoxUnion._trusted(self._finite(out, "translated", offset=d))

    def scale_about_centre(self, factor: ArrayLike) -> BoxUnion:
        """Scale each box about its own centre by ``factor`` (scalar or per-axis, ``>= 0``).

        ``[c - w/2, c + w/2] -> [c - f w/2, c + f w/2]``: ``factor > 1`` grows the boxes (the
        enlargement of chapter 4, (4.33)), ``factor < 1`` shrinks them, ``0`` collapses each box
        to its centre.

        Parameters
        ----------
        factor : float or array_like, shape (k,)
            Finite scale factor(s), ``>= 0``.

        Returns
        -------
        BoxUnion
            The scaled boxes, with the same centres.

        Raises
        ------
        ValueError
            Naming ``factor`` if it is not finite, negative, not a scalar or length-k vector,
            or so large that the bounds overflow; for a union with unbounded boxes.
        """
        f = self._vector("factor", factor)
        if np.any(f < 0):
            raise ValueError(f"factor must be >= 0, got {v.show(f)}")
        c = self.centres
        with np.errstate(over="ignore", invalid="ignore"):
            half = 0.5 * self.widths * f
            out = np.stack((c - half, c + half), axis=-1)
        return BoxUnion._trusted(self._finite(out, "scaled", factor=f))

    def enlarge(self, margin: ArrayLike) -> BoxUnion:
        """Move every face outwards by ``margin`` (scalar or per-axis; may be negative).

        Parameters
        ----------
        margin : float or array_like, shape (k,)
            Finite distance per axis by which each face moves outwards (inwards if negative).

        Returns
        -------
        BoxUnion
            The enlarged (or shrunk) boxes.

        Raises
        ------
        ValueError
            Naming ``margin`` if a negative margin would turn a box inside out, or if it is not
            finite, not a scalar or length-k vector, or so large that the bounds overflow.
        """
        m = self._vector("margin", margin)
        with np.errstate(over="ignore", invalid="ignore"):
            lo, hi = self.lower - m, self.upper + m
        self._finite(np.stack((lo, hi), axis=-1), "enlarged", margin=m)
        bad = lo > hi
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise ValueError(f"margin {v.show(m)} shrinks box {i} below zero width on "
                             f"axis {j}")
        return BoxUnion._from_lu(lo, hi)

    def as_rectangles(self) -> tuple[Array, Array, Array, Array]:
        """``(x, y, w, h)`` arrays of the boxes, for drawing (k = 2 only).

        Returns
        -------
        x : numpy.ndarray, shape (n,)
            Lower-left corners of the boxes, first coordinate.
        y : numpy.ndarray, shape (n,)
            Lower-left corners of the boxes, second coordinate.
        w : numpy.ndarray, shape (n,)
            Widths of the boxes (axis 0).
        h : numpy.ndarray, shape (n,)
            Heights of the boxes (axis 1).

        Raises
        ------
        ValueError
            If ``k != 2``.
        """
        if self.k != 2:
            raise ValueError(f"as_rectangles needs k = 2, got k = {self.k}")
        lo, w = self.lower, self.widths
        return lo[:, 0].copy(), lo[:, 1].copy(), w[:, 0].copy(), w[:, 1].copy()

    # ------------------------------------------------------------------ Algorithm 3

    def merge(self, delta: float, measure: Measure = "area", *,
              rtol: float = MERGE_RTOL, log: list[tuple[Array, Array]] | None = None
              ) -> BoxUnion:
        r"""Interval-hull merging, Algorithm 3 with the merge condition (3.41).

        Two boxes ``C, D`` are replaced by their hull ``H_I(C, D)`` if

        .. math:: \mathrm{Amb}(H_I(C, D)) \le \delta\, \mathrm{Amb}(C \cup D), \qquad
                  \delta \ge 1.

        With ``measure="area"`` ``Amb`` is the volume of the point set (as in figure 3.6,
        ``Amb(C u D) = |C| + |D| - |C n D|``); with ``"diameter"`` it is (3.14).

        As printed, Algorithm 3 initialises ``changed <- false`` so its ``while changed = true``
        loop never runs, and it returns an undefined ``C^B_t``. Implemented here is the evident
        intent: repeat *passes* until a pass performs no merge. A pass takes the boxes one by
        one in order; each taken box ``C`` is compared with every box still waiting (in order),
        absorbing each ``D`` that satisfies (3.41) *with the current, possibly already grown,
        C*; then ``C`` goes to the output.

        Guarantees: the output covers the input (``U C  subset  U C_hat``); the number of boxes
        never increases; every merge satisfied (3.41) when it was made; the final pass found
        no pair satisfying (3.41), so a second call with the same ``delta`` returns the same
        union unchanged (idempotent). Each condition check is vectorised over the waiting
        boxes; worst case O(n^2) checks per pass.

        Parameters
        ----------
        delta : float
            Maximal enlargement factor ``delta >= 1`` (finite).
        measure : {"area", "diameter"}, default "area"
            ``"area"`` or ``"diameter"``.
        rtol : float, default MERGE_RTOL
            Relative slack of the comparison against rounding (default :data:`MERGE_RTOL`),
            ``>= 0``.
        log : list, optional
            If a list is given, one entry ``(C, D)`` (two ``(k, 2)`` bound arrays, ``C`` as it
            was at that moment) is appended per merge, so (3.41) can be re-checked afterwards.

        Returns
        -------
        BoxUnion
            The merged cover (``self`` itself if ``n <= 1``).

        Raises
        ------
        ValueError
            Naming ``delta`` (not finite or ``< 1``), ``measure``, ``rtol`` (not finite or
            negative) or ``log`` (neither a list nor None); if the union has unbounded boxes
            (and ``n > 1``).
        """
        delta = v.finite_scalar("delta", delta)
        if delta < 1:
            raise ValueError(f"delta must be >= 1, got {delta!r}")
        measure = _check_measure(measure)
        rtol = v.positive_scalar("rtol", rtol, allow_zero=True)
        if log is not None and not isinstance(log, list):
            raise ValueError(f"log must be a list (to append the merges to) or None, got "
                             f"{type(log).__name__}")
        if self.n <= 1:
            return self
        if not self.is_bounded:
            raise ValueError("merge: the union has unbounded boxes")
        lo = [row for row in self.lower]
        hi = [row for row in self.upper]
        changed = True
        while changed:
            changed = False
            lo_w = np.array(lo)
            hi_w = np.array(hi)
            alive = np.ones(len(lo), dtype=bool)
            out_lo: list[Array] = []
            out_hi: list[Array] = []
            for i in range(len(lo_w)):
                if not alive[i]:
                    continue
                alive[i] = False
                c_lo, c_hi = lo_w[i].copy(), hi_w[i].copy()
                start = i + 1
                while start < len(lo_w):
                    idx = np.flatnonzero(alive[start:]) + start
                    if idx.size == 0:
                        break
                    ok = _merge_ok(c_lo, c_hi, lo_w[idx], hi_w[idx], delta, measure, rtol)
                    hit = np.flatnonzero(ok)
                    if hit.size == 0:
                        break
                    j = idx[hit[0]]
                    if log is not None:
                        log.append((np.stack((c_lo, c_hi), axis=-1),
                                    np.stack((lo_w[j], hi_w[j]), axis=-1)))
                    c_lo = np.minimum(c_lo, lo_w[j])
                    c_hi = np.maximum(c_hi, hi_w[j])
                    alive[j] = False
                    changed = True
                    start = j + 1
                out_lo.append(c_lo)
                out_hi.append(c_hi)
            lo, hi = out_lo, out_hi
        return BoxUnion._from_lu(np.array(lo), np.array(hi))


def _pair_amb(c_lo: Array, c_hi: Array, d_lo: Array, d_hi: Array,
              measure: str) -> tuple[Array, Array]:
    """``Amb(H(C, D_m))`` and ``Amb(C u D_m)`` for one box C and boxes ``D_m`` (``(m, k)``)."""
    h_lo = np.minimum(c_lo, d_lo)
    h_hi = np.maximum(c_hi, d_hi)
    if measure == "area":
        amb_h = _box_volumes(h_lo, h_hi)
        i_lo = np.maximum(c_lo, d_lo)
        i_hi = np.minimum(c_hi, d_hi)
        inter = np.where(np.all(i_lo <= i_hi, axis=-1), _box_volumes(i_lo, i_hi), 0.0)
        amb_u = _box_volumes(c_lo, c_hi) + _box_volumes(d_lo, d_hi) - inter
    else:
        w = h_hi - h_lo
        amb_h = np.sqrt(np.einsum("...k,...k->...", w, w))
        dc = c_hi - c_lo
        dd = d_hi - d_lo
        x = np.maximum(np.abs(c_hi - d_lo), np.abs(d_hi - c_lo))
        amb_u = np.sqrt(np.maximum(np.maximum(np.einsum("...k,...k->...", x, x),
                                              np.einsum("k,k->", dc, dc)),
                                   np.einsum("...k,...k->...", dd, dd)))
    return amb_h, amb_u


def _merge_ok(c_lo: Array, c_hi: Array, d_lo: Array, d_hi: Array, delta: float,
              measure: str, rtol: float) -> NDArray[np.bool_]:
    amb_h, amb_u = _pair_amb(c_lo, c_hi, d_lo, d_hi, measure)
    # a huge delta (or rtol) may overflow the bound to inf: then every hull passes, rightly
    with np.errstate(over="ignore"):
        return amb_h <= delta * amb_u * (1.0 + rtol)


# ---------------------------------------------------------------------- free functions


def _pair(a: Any, b: Any) -> tuple[BoxUnion, BoxUnion]:
    v.instance("a", a, BoxUnion, "a BoxUnion (the set A)")
    v.instance("b", b, BoxUnion, "a BoxUnion (the set B)")
    if a.k != b.k:
        raise ValueError(f"dimension mismatch: a (A) has k = {a.k}, b (B) has k = {b.k}")
    return a, b


def hull_union(a: BoxUnion, b: BoxUnion) -> BoxUnion:
    r"""``A cup_I B := H_I(A, B)`` (3.42): the smallest box containing both (Def. 3.4.3).

    The set of intervals is closed under ``cup_I``; if ``A cup B`` is itself an interval it
    equals ``H_I(A, B)``. Works for unions of boxes (the hull of all their boxes).

    Parameters
    ----------
    a, b : BoxUnion
        The sets ``A`` and ``B``, of the same dimension.

    Returns
    -------
    BoxUnion
        The hull as one box, or the empty union if both are empty.

    Raises
    ------
    ValueError
        Naming ``a`` or ``b`` if it is not a BoxUnion, or if the dimensions differ.
    """
    a, b = _pair(a, b)
    return a.union(b).hull()






def _ambs(a: BoxUnion, b: BoxUnion, measure: Any) -> tuple[float, float]:
    a, b = _pair(a, b)
    measure = _check_measure(measure)
    u = a.union(b)
    return u.hull().amb(measure), u.amb(measure)


def _ratio(num: float, den: float) -> float:
    if num == den:          # includes 0/0 (degenerate) and -1/-1 (both empty)
        return 1.0
    if den == 0:
        return float("inf")
    return num / den


def enlargement_factor(a: BoxUnion, b: BoxUnion, measure: Measure = "area") -> float:
    r"""``Amb(H_I(A, B)) / Amb(A cup B)`` -- the factor ``delta`` bounded in (3.41).

    Always ``>= 1`` by Corollary 3.4.1 (the hull contains the union and ``Amb`` is monotone).
    ``0/0`` (both sets of measure zero, or both empty) counts as 1, ``x/0`` as ``inf``.

    Note: the caption of figure 3.6 writes ``delta = Amb(A u B) / Amb(H_I(A, B))``, the
    reciprocal (see :func:`caption_factor`), which is always ``<= 1``. The values printed in the
    figure (1.25, 1.0, 1.12, 2.0) are ``>= 1``, so they are this ratio; the caption's fraction is
    upside down.

    Parameters
    ----------
    a, b : BoxUnion
        The sets ``A`` and ``B``, of the same dimension.
    measure : {"area", "diameter"}, default "area"
        The ambiguity measure ``Amb`` (:meth:`BoxUnion.amb`).

    Returns
    -------
    float
        The ratio ``delta >= 1`` (1 for ``0/0``, ``inf`` for ``x/0``).

    Raises
    ------
    ValueError
        Naming ``a``, ``b`` or ``measure`` for a wrong type or value; if the dimensions
        differ.
    """
    num, den = _ambs(a, b, measure)
    return _ratio(num, den)


def caption_factor(a: BoxUnion, b: BoxUnion, measure: Measure = "area") -> float:
    """``Amb(A cup B) / Amb(H_I(A, B))`` exactly as the caption of figure 3.6 prints it.

    The reciprocal of :func:`enlargement_factor`, always in [0, 1]; kept so the book can show
    the discrepancy.

    Parameters
    ----------
    a, b : BoxUnion
        The sets ``A`` and ``B``, of the same dimension.
    measure : {"area", "diameter"}, default "area"
        The ambiguity measure ``Amb`` (:meth:`BoxUnion.amb`).

    Returns
    -------
    float
        The ratio in [0, 1] (1 for ``0/0``).

    Raises
    ------
    ValueError
        Naming ``a``, ``b`` or ``measure`` for a wrong type or value; if the dimensions
        differ.
    """
    num, den = _ambs(a, b, measure)
    return _ratio(den, num)


def merge_condition(a: BoxUnion, b: BoxUnion, delta: float, measure: Measure = "area", *,
                    rtol: float = MERGE_RTOL) -> tuple[float, bool]:
    r"""The merge test (3.41) of Algorithm 3: ``Amb(H_I(A, B)) <= delta * Amb(A cup B)``.

    Parameters
    ----------
    a, b : BoxUnion
        The boxes (or unions) ``A`` and ``B``, of the same dimension.
    delta : float
        Maximal enlargement factor ``delta >= 1`` (finite).
    measure : {"area", "diameter"}, default "area"
        The ambiguity measure ``Amb`` (:meth:`BoxUnion.amb`).
    rtol : float, default MERGE_RTOL
        Relative slack of the comparison, ``>= 0``.

    Returns
    -------
    ratio : float
        :func:`enlargement_factor` ``Amb(H_I(A, B)) / Amb(A cup B)`` (1 if both are empty).
    merges : bool
        Whether (3.41) holds (with relative slack ``rtol``), i.e. Algorithm 3 would merge.

    Raises
    ------
    ValueError
        Naming ``delta`` (not finite or ``< 1``), ``rtol`` (not finite or negative), ``a``,
        ``b`` or ``measure``; if the dimensions differ.
    """
    delta = v.finite_scalar("delta", delta)
    if delta < 1:
        raise ValueError(f"delta must be >= 1, got {delta!r}")
    rtol = v.positive_scalar("rtol", rtol, allow_zero=True)
    num, den = _ambs(a, b, measure)
    if den < 0:   # both empty: H = union = empty, nothing to merge but the condition holds
        return 1.0, True
    return _ratio(num, den), bool(num <= delta * den * (1.0 + rtol))


def algorithm3_printed(boxes: BoxUnion, delta: float, measure: Measure = "area", *,
                       changed_init: bool = False, max_iter: int = 10_000) -> BoxUnion:
    r"""Algorithm 3 *literally as printed*, for comparison with :meth:`BoxUnion.merge`.

    The listing reads ``Data: changed <- false`` followed by ``while changed = true do``, so
    with the printed initialisation the loop body never runs and the input is returned
    unchanged (the printed ``return C^B_t`` names no variable of the algorithm; we return the
    set ``C``). With ``changed_init=True`` the body runs as listed: each iteration removes one
    box ``C`` ("C in C" -- here the first one), sets ``changed <- false``, absorbs every box ``D``
    satisfying (3.41) and puts ``C`` back (at the end). The loop therefore stops at the first
    box that absorbs nothing -- possibly while other pairs could still merge, which is why
    :meth:`BoxUnion.merge` repeats full passes instead.

    Parameters
    ----------
    boxes : BoxUnion
        The set ``C`` of boxes to merge.
    delta : float
        Maximal enlargement factor ``delta >= 1`` (finite) of (3.41).
    measure : {"area", "diameter"}, default "area"
        The ambiguity measure ``Amb`` (:meth:`BoxUnion.amb`).
    changed_init : bool, default False
        The initial value of ``changed``; False is the printed listing.
    max_iter : int, default 10000
        Largest number of loop iterations, ``>= 0``.

    Returns
    -------
    BoxUnion
        The set ``C`` after the loop (the input unchanged with ``changed_init=False``).

    Raises
    ------
    ValueError
        Naming ``boxes`` (not a BoxUnion), ``delta`` (not finite or ``< 1``), ``measure``,
        ``changed_init`` (not True or False) or ``max_iter`` (not an integer ``>= 0``).
    """
    v.instance("boxes", boxes, BoxUnion)
    delta = v.finite_scalar("delta", delta)
    if delta < 1:
        raise ValueError(f"delta must be >= 1, got {delta!r}")
    measure = _check_measure(measure)
    changed_init = v.flag("changed_init", changed_init)
    max_iter = v.integer("max_iter", max_iter, minimum=0)
    lo = [row.copy() for row in boxes.lower]
    hi = [row.copy() for row in boxes.upper]
    changed = bool(changed_init)
    it = 0
    while changed and lo and it < max_iter:
        it += 1
        c_lo, c_hi = lo.pop(0), hi.pop(0)
        changed = False
        keep_lo, keep_hi = [], []
        for d_lo, d_hi in zip(lo, hi):
            if _merge_ok(c_lo, c_hi, d_lo[None], d_hi[None], delta, measure, MERGE_RTOL)[0]:
                c_lo, c_hi = np.minimum(c_lo, d_lo), np.maximum(c_hi, d_hi)
                changed = True
            else:
                keep_lo.append(d_lo)
                keep_hi.append(d_hi)
        lo, hi = keep_lo + [c_lo], keep_hi + [c_hi]
    if not lo:
        return BoxUnion.empty(boxes.k)
    return BoxUnion._from_lu(np.array(lo), np.array(hi))


def as_box_union(name: str, value: object, *, k: int | None = None) -> BoxUnion:
    """Check that an argument is a :class:`BoxUnion`.

    ``value`` if it is a :class:`BoxUnion` (of dimension ``k``, if given), else a
    ``ValueError`` that names the argument ``name`` -- the check of every public function that
    takes a union of boxes (a pose set is ``k = 3``: x, y, alpha).

    Parameters
    ----------
    name : str
        Name of the argument, for the message.
    value : object
        The value to check.
    k : int, optional
        Required dimension; any dimension if None.

    Returns
    -------
    BoxUnion
        ``value`` itself.

    Raises
    ------
    ValueError
        Naming ``name`` if ``value`` is not a BoxUnion (of dimension ``k``).
    """
    what = "a BoxUnion" if k is None else (
        "a BoxUnion over (x, y, alpha) (k = 3)" if k == 3 else f"a BoxUnion of dimension {k}")
    if not isinstance(value, BoxUnion) or (k is not None and value.k != k):
        raise ValueError(f"{name} must be {what}, got {v.show(value)}")
    return value
