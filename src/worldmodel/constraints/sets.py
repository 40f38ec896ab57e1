r"""Constraints as sets (thesis §3.1, §3.4): the abstract :class:`Constraint` with its distance
(3.5)/(3.8) and minimal conservative propagation ``d_minc`` (Def. 3.4.1), the concrete sets
(unions of boxes (3.26), rings, discs, half-planes, hyperplanes, segments, points, sampled sets)
and :class:`ConstraintNet` (Def. 3.1.2, (3.9)/(3.10))."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from worldmodel.core import validation as v
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.constraints._common import (
    Array, BoolArray, MAX_SAMPLES, _CHUNK, _EPS, _PAD_ULPS, _box_bounds, _check_box, _circle_points, _grid_by_spacing, _out, _pad_clip, _points, _rownorm, _union, _vector,
)


__all__ = [
    "Constraint", "UnionConstraint", "BoxConstraint", "RingConstraint", "DiscConstraint",
    "HalfPlaneConstraint", "HyperplaneConstraint", "SegmentConstraint", "PointConstraint",
    "SetConstraint", "ConstraintNet", "as_net", "net_bounds",
]

# ====================================================================== the base class


class Constraint(ABC):
    r"""A constraint ``C ⊆ U ⊆ R^k`` (Def. 3.1.1) over the universe (3.1)/(3.2).

    ``beta ∈ U`` is a solution of ``C`` iff ``beta ∈ C`` -- :meth:`contains`. Subclasses provide
    the Euclidean distance ``d(p, C) = inf_{c ∈ C} |p - c|`` ((3.5) with (3.8)) and the minimal
    conservative interval propagation ``d_minc(D, C)`` (Def. 3.4.1) for boxes ``D``.
    """

    _k: int

    # ------------------------------------------------------------------ public API

    @property
    def k(self) -> int:
        """Number of variables (dimension of ``U``)."""
        return self._k

    def contains(self, points: ArrayLike, *, tol: float = 0.0) -> Any:
        """Which points are solutions of ``C`` (Def. 3.1.1, 2.): ``beta ∈ C``.

        Parameters
        ----------
        points : array_like, shape (m, k) or (k,)
            Finite points; one ``(k,)`` point gives a scalar result.
        tol : float, default 0.0
            Accept points with ``d(p, C) <= tol`` (default 0: exact membership of the closed
            set), ``tol >= 0``. Needed for thin sets (segments, lines, points) and
            floating-point input.

        Returns
        -------
        numpy.ndarray of bool, shape (m,), or bool
            Whether each point is a solution.

        Raises
        ------
        ValueError
            Naming ``points`` (not finite, wrong shape) or ``tol`` (not finite or negative).
        """
        pts, single = _points("points", points, self._k)
        tol = v.positive_scalar("tol", tol, allow_zero=True)
        return _out(self.contains_unchecked(pts, tol), single)

    def distance(self, points: ArrayLike) -> Any:
        r"""Euclidean distance ``d(p, C) = inf_{c ∈ C} d~(p, c)``, (3.5) with (3.7)/(3.8).

        Exact (closed form) for every class except :class:`SetConstraint`. Zero exactly on
        ``C``.

        Parameters
        ----------
        points : array_like, shape (m, k) or (k,)
            Finite points; one ``(k,)`` point gives a scalar result.

        Returns
        -------
        numpy.ndarray, shape (m,), or float
            The distances, ``>= 0``.

        Raises
        ------
        ValueError
            Naming ``points`` if they are not finite, have the wrong shape, or the distance
            overflows.
        """
        pts, single = _points("points", points, self._k)
        with np.errstate(over="ignore", invalid="ignore"):
            out = self.distance_unchecked(pts)
        return _out(v.finite_result(out, "the distance d(p, C) (3.5)", points=pts), single)

    def propagate_box(self, box: BoxUnion) -> BoxUnion:
        r"""Minimal conservative interval propagation ``d_minc(D, C)`` (Def. 3.4.1), per box.

        For one box ``D`` the result is the smallest box containing ``D ∩ C``, i.e. by Theorem 3.4.1
        the product of the projection intervals (Def. 3.4.2)

        .. math:: d_{minc}(D, C) = I_{v_1}(D \cap C) \times \dots \times I_{v_k}(D \cap C),

        which is also the maximal locally consistent restriction ``d_maxlc(D, C)``. For a union
        ``D`` it is applied box by box (distributivity (3.29)); boxes with ``D ∩ C = ∅`` are
        dropped, so the result is empty iff ``D ∩ C = ∅`` (exactly, up to rounding, for the
        exact classes).

        Parameters
        ----------
        box : BoxUnion
            The restriction ``D`` as a :class:`BoxUnion` of dimension ``k`` (may be unbounded,
            e.g. :meth:`BoxUnion.universe`).

        Returns
        -------
        BoxUnion
            One box per box of ``D`` that meets ``C`` (the empty union if none does).

        Raises
        ------
        ValueError
            Naming ``box`` if it is not a BoxUnion of dimension ``k``.
        """
        box = _check_box("box", box, self._k)
        if box.is_empty:
            return box
        lo, hi, ok = self._minc(box.lower, box.upper)
        return _union(lo, hi, ok)

    def bounding_box(self) -> tuple[Array, Array]:
        """``(lower, upper)`` of the smallest box containing ``C`` (entries may be infinite).

        Returns
        -------
        lower : numpy.ndarray, shape (k,)
            The lower corner of the bounding box (a copy).
        upper : numpy.ndarray, shape (k,)
            The upper corner of the bounding box (a copy).
        """
        lo, hi = self._bbox()
        return lo.copy(), hi.copy()

    @property
    def is_bounded(self) -> bool:
        """True if the bounding box of ``C`` is finite."""
        lo, hi = self._bbox()
        return bool(np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)))

    def sample(self, spacing: float, bounds: Any = None) -> Array:
        """Points of ``C`` (within ``bounds``) that cover it with spacing about ``spacing``.

        Used by the numerical :func:`set_distance` and :func:`hausdorff`. Full-dimensional sets
        are sampled on a grid (faces included) plus their boundary curves; thin sets along their
        extent. Unbounded sets need ``bounds`` (a :class:`BoxUnion` -- its hull -- or a
        ``(k, 2)`` array).

        Parameters
        ----------
        spacing : float
            Sample spacing ``> 0``.
        bounds : BoxUnion or array_like, shape (k, 2), optional
            The region to sample (finite, non-empty); required if ``C`` is unbounded.

        Returns
        -------
        numpy.ndarray, shape (m, k)
            The sample points (possibly none, e.g. if ``C`` does not meet ``bounds``).

        Raises
        ------
        ValueError
            Naming ``spacing`` (not ``> 0``, or so small that more than ``MAX_SAMPLES`` points
            would be built) or ``bounds`` (invalid, or missing for an unbounded set).
        """
        h = v.positive_scalar("spacing", spacing)
        lo, hi = self.sample_region(bounds)
        if np.any(lo > hi):
            return np.empty((0, self._k))
        return self._sample_raw(h, lo, hi)

    # ---------------------------------------------------------- the unchecked protocol
    # The fast forms the measures and propagation of this package call in their loops, on
    # points they have already validated: no argument is checked (the checked forms are
    # distance() and contains()).

    @abstractmethod
    def distance_unchecked(self, pts: Array) -> Array:
        """``d(p, C)`` of validated ``(m, k)`` float points (no check; see :meth:`distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The distances, ``>= 0``.
        """

    @abstractmethod
    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        """``d_minc`` for ``(n, k)`` boxes: new corners and the non-empty mask."""

    @abstractmethod
    def _bbox(self) -> tuple[Array, Array]:
        """Bounding box corners (may be infinite)."""

    def contains_unchecked(self, pts: Array, tol: float) -> BoolArray:
        """Membership of validated ``(m, k)`` points within ``tol``, no check.

        Membership of validated ``(m, k)`` points within ``tol`` (no check; see
        :meth:`contains`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).
        tol : float
            Tolerance ``>= 0`` on the distance (not checked).

        Returns
        -------
        numpy.ndarray of bool, shape (m,)
            Whether ``d(p, C) <= tol``.
        """
        return self.distance_unchecked(pts) <= tol

    def min_linear(self, n: Array) -> float | None:
        """The minimum of ``n . x`` over ``C``, if known in closed form.

        ``min_{x ∈ C} n . x`` (the support function in direction ``-n``) if known in closed
        form, else None; ``n`` a ``(k,)`` float vector, unchecked.

        Parameters
        ----------
        n : numpy.ndarray, shape (k,)
            Finite float direction (not checked).

        Returns
        -------
        float or None
            The minimum (``-inf`` is possible for unbounded boxes), or None if not known;
            the base class always returns None.
        """
        return None

    def sample_region(self, bounds: Any) -> tuple[Array, Array]:
        """The box :meth:`sample` covers: the bounding box, cut to ``bounds``.

        Raises ``ValueError`` if it is unbounded and ``bounds`` is None.

        Parameters
        ----------
        bounds : BoxUnion or array_like, shape (k, 2), or None
            The region (a BoxUnion -- its hull -- or ``(lower, upper)`` rows; finite,
            non-empty), or None for the bounding box alone.

        Returns
        -------
        lower : numpy.ndarray, shape (k,)
            The lower corner of the region.
        upper : numpy.ndarray, shape (k,)
            The upper corner of the region (``lower > upper`` on some axis if ``C`` misses
            ``bounds``).

        Raises
        ------
        ValueError
            Naming ``bounds`` if it is invalid, or if the region is unbounded.
        """
        lo, hi = self._bbox()
        if bounds is not None:
            blo, bhi = _box_bounds("bounds", bounds, self._k)
            lo, hi = np.maximum(lo, blo), np.minimum(hi, bhi)
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError(f"bounds is required to sample the unbounded {type(self).__name__}")
        return lo, hi

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        nodes = _grid_by_spacing(lo, hi, h)
        return nodes[self.contains_unchecked(nodes, 0.0)]


# ====================================================================== unions of boxes


class UnionConstraint(Constraint):
    r"""A constraint that is a finite union of boxes, any ``k``.

    A constraint that is a finite union of boxes, ``iota ∈ I_U`` (3.26) with cover ``[iota]``
    (3.27), any ``k``.

    Parameters
    ----------
    boxes : BoxUnion
        Non-empty :class:`BoxUnion` (its boxes are the fixed cover ``[iota]``; unbounded boxes
        from :meth:`BoxUnion.universe` are allowed).

    Raises
    ------
    ValueError
        Naming ``boxes`` if it is not a BoxUnion or is empty.

    Notes
    -----
    Distance: ``d(p, iota) = min_I |max(a_I - p, 0, p - b_I)|``, exact. Propagation: with
    ``distributive=True`` (default) ``d(D, iota) = ⋃_{I ∈ [iota]} d_minc(D, I)`` (3.29), which for
    boxes is the exact intersection ``D ∩ iota`` of (3.28); with ``distributive=False`` one box
    per box of ``D``, the literal ``d_minc`` of Def. 3.4.1 (the hull of those pieces).
    """

    def __init__(self, boxes: BoxUnion) -> None:
        if not isinstance(boxes, BoxUnion):
            raise ValueError(f"boxes must be a BoxUnion, got {type(boxes).__name__}")
        if boxes.is_empty:
            raise ValueError("boxes must contain at least one box (d(p, C) needs C ≠ ∅, (3.4))")
        self._boxes = boxes
        self._k = boxes.k
        self._lo = np.ascontiguousarray(boxes.lower)
        self._hi = np.ascontiguousarray(boxes.upper)

    @property
    def boxes(self) -> BoxUnion:
        """The boxes of the union (the cover ``[iota]``)."""
        return self._boxes

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._boxes!r})"

    def distance_unchecked(self, pts: Array) -> Array:
        """``d(p, C)`` of validated points, no check (see :meth:`Constraint.distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The distances, ``>= 0``.
        """
        m = pts.shape[0]
        n, k = self._lo.shape
        lo_t, hi_t = self._lo.T, self._hi.T                     # (k, n)
        out = np.empty(m)
        step = max(1, (1 << 15) // max(1, n))                  # cache-sized chunks
        for s in range(0, m, step):
            p = pts[s:s + step]
            sq = np.zeros((p.shape[0], n))
            inside = np.ones((p.shape[0], n), dtype=bool)
            for j in range(k):                                  # loop over axes, not boxes
                pj = p[:, j][:, None]
                with np.errstate(invalid="ignore"):
                    g = np.maximum(np.maximum(lo_t[j] - pj, pj - hi_t[j]), 0.0)
                inside &= g == 0
                sq += g * g
            best = sq.min(axis=1)
            res = np.sqrt(best)
            # underflow or overflow of the squares: recompute robustly
            redo = ((best < 1e-290) & ~inside.any(axis=1)) | ~(best <= 1e290)
            if redo.any():
                q = p[redo][:, None, :]
                g3 = np.maximum(np.maximum(self._lo - q, q - self._hi), 0.0)
                res[redo] = _rownorm(g3).min(axis=1)
            out[s:s + step] = res
        return out

    def contains_unchecked(self, pts: Array, tol: float) -> BoolArray:
        """Membership of validated points within ``tol``, no check.

        See :meth:`Constraint.contains`.

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).
        tol : float
            Tolerance ``>= 0`` on the distance (not checked).

        Returns
        -------
        numpy.ndarray of bool, shape (m,)
            Whether ``d(p, C) <= tol``.
        """
        if tol > 0.0:
            return self.distance_unchecked(pts) <= tol
        n, k = self._lo.shape
        lo_t, hi_t = self._lo.T, self._hi.T
        out = np.empty(pts.shape[0], dtype=bool)
        step = max(1, (1 << 15) // max(1, n))                  # per-axis, cache-sized chunks
        for s in range(0, pts.shape[0], step):
            p = pts[s:s + step]
            inside = np.ones((p.shape[0], n), dtype=bool)
            for j in range(k):
                pj = p[:, j][:, None]
                inside &= (lo_t[j] <= pj) & (pj <= hi_t[j])
            out[s:s + step] = inside.any(axis=1)
        return out

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        plo = np.maximum(lo[:, None, :], self._lo[None])          # (nD, nC, k)
        phi = np.minimum(hi[:, None, :], self._hi[None])
        ok = np.all(plo <= phi, axis=-1)                            # (nD, nC)
        nlo = np.where(ok[..., None], plo, np.inf).min(axis=1)
        nhi = np.where(ok[..., None], phi, -np.inf).max(axis=1)
        keep = ok.any(axis=1)
        nlo = np.where(keep[:, None], nlo, lo)
        nhi = np.where(keep[:, None], nhi, hi)
        return nlo, nhi, keep

    def propagate_box(self, box: BoxUnion, *, distributive: bool = True) -> BoxUnion:
        r"""``d(D, iota)`` for a union of boxes ``D``.

        ``distributive=True``: ``⋃_{I ∈ [D], J ∈ [iota]} (I ∩ J)`` -- (3.28)/(3.29), the exact
        intersection ``D ∩ iota`` kept as a union (pairs in row-major order, empty ones
        dropped). ``distributive=False``: per box ``I`` of ``D`` the single box
        ``d_minc(I, iota) = I_{v_1}(I ∩ iota) x ... x I_{v_k}(I ∩ iota)`` (Def. 3.4.1,
        Theorem 3.4.1).

        Parameters
        ----------
        box : BoxUnion
            The restriction ``D``, of dimension ``k`` (may be unbounded).
        distributive : bool, default True
            Keep the exact intersection as a union (True) or one box per box of ``D``
            (False).

        Returns
        -------
        BoxUnion
            The propagated restriction (empty iff ``D ∩ iota = ∅``).

        Raises
        ------
        ValueError
            Naming ``box`` (not a BoxUnion of dimension ``k``) or ``distributive`` (not True
            or False).
        """
        box = _check_box("box", box, self._k)
        if v.flag("distributive", distributive):
            return box.intersect(self._boxes)
        return super().propagate_box(box)

    def _bbox(self) -> tuple[Array, Array]:
        return self._lo.min(axis=0), self._hi.max(axis=0)

    def min_linear(self, n: Array) -> float | None:
        """``min_{x ∈ C} n . x`` in closed form, or None (see :meth:`Constraint.min_linear`).

        Exact for a union of boxes: the smallest minimum over the boxes.

        Parameters
        ----------
        n : numpy.ndarray, shape (k,)
            Finite float direction (not checked).

        Returns
        -------
        float or None
            The minimum, or None where it is not known in closed form.
        """
        with np.errstate(invalid="ignore"):
            t = np.where(n > 0, n * self._lo, np.where(n < 0, n * self._hi, 0.0))
        return float(t.sum(axis=1).min())

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        parts = []
        total = 0
        for a, b in zip(np.maximum(self._lo, lo), np.minimum(self._hi, hi)):
            if np.any(a > b):
                continue
            g = _grid_by_spacing(a, b, h)
            total += g.shape[0]
            if total > MAX_SAMPLES:
                raise ValueError(f"spacing = {h!r} gives more than MAX_SAMPLES = {MAX_SAMPLES} "
                                 "samples; use a larger spacing")
            parts.append(g)
        return np.concatenate(parts) if parts else np.empty((0, self._k))


class BoxConstraint(UnionConstraint):
    r"""One box ``[a, b] = {x | a <= x <= b}`` (3.25) as a constraint, any ``k``.

    ``BoxConstraint(lower, upper)`` or ``BoxConstraint(BoxUnion.box(lower, upper))``. Distance
    ``|max(a - p, 0, p - b)|`` and ``d_minc(D, C) = D ∩ C`` are exact. For unions of boxes use
    :class:`UnionConstraint`.

    Parameters
    ----------
    lower : array_like, shape (k,), or BoxUnion
        The lower corner ``a`` (finite, ``a <= b``), or a one-box :class:`BoxUnion`.
    upper : array_like, shape (k,), optional
        The upper corner ``b``; required with a vector ``lower``, omitted with a BoxUnion.

    Raises
    ------
    ValueError
        Naming ``upper`` (given with a BoxUnion, or missing with a vector) or ``lower`` (a
        BoxUnion with ``n != 1``); from :meth:`BoxUnion.box` for invalid corners.
    """

    def __init__(self, lower: ArrayLike | BoxUnion, upper: ArrayLike | None = None) -> None:
        if isinstance(lower, BoxUnion):
            if upper is not None:
                raise ValueError("upper must be omitted when lower is a BoxUnion")
            if lower.n != 1:
                raise ValueError(f"lower must be a single box (n = 1), got n = {lower.n}; "
                                 "use UnionConstraint for unions")
            box = lower
        else:
            if upper is None:
                raise ValueError("upper is required when lower is a vector")
            box = BoxUnion.box(lower, upper)
        super().__init__(box)

    @property
    def lower(self) -> Array:
        """The lower corner ``a`` (a copy)."""
        return self._lo[0].copy()

    @property
    def upper(self) -> Array:
        """The upper corner ``b`` (a copy)."""
        return self._hi[0].copy()


# ====================================================================== rings and discs


def _annulus_minc(c: Array, r_in: float, r_out: float, lo: Array, hi: Array
                  ) -> tuple[Array, Array, BoolArray]:
    """Exact projection intervals of ``{r_in <= |x - c| <= r_out} ∩ box`` for ``(n, 2)`` boxes.

    The extreme coordinates of the compact set ``S = ring ∩ box`` are attained on its boundary,
    which consists of pieces of the box edges and arcs of the two circles. On a piece the extreme
    is at an end of the piece -- a box corner inside the ring or an intersection of a box edge
    with a circle -- or at an interior critical point: an axis-extreme point ``c ± r e_j`` of a
    circle inside the box. So the candidate set {corners in the ring} ∪ {edge ∩ circle points in
    the box} ∪ {axis-extreme circle points in the box} contains the extremes, all candidates lie
    in ``S``, and ``S`` is empty iff there is no candidate.
    """
    cx, cy = float(c[0]), float(c[1])
    scale = r_out + max(abs(cx), abs(cy)) + 1e-300
    tol = 64 * _EPS * scale                         # accept borderline candidates (conservative)
    blo = np.maximum(lo, c - r_out - tol)           # the ring lies in its bounding square
    bhi = np.minimum(hi, c + r_out + tol)
    ok = np.all(blo <= bhi, axis=1)
    blo = np.where(ok[:, None], blo, c)             # keep the arithmetic finite
    bhi = np.where(ok[:, None], bhi, c)
    x0, y0, x1, y1 = blo[:, 0], blo[:, 1], bhi[:, 0], bhi[:, 1]
    ex = np.stack((x0, x1), axis=1)                 # (n, 2) vertical edges x = const
    ey = np.stack((y0, y1), axis=1)                 # (n, 2) horizontal edges y = const
    # corners inside the ring
    CX = np.repeat(ex, 2, axis=1)                   # x0 x0 x1 x1
    CY = np.tile(ey, (1, 2))                        # y0 y1 y0 y1
    rho = np.hypot(CX - cx, CY - cy)
    xs, ys, vs = [CX], [CY], [(rho <= r_out + tol) & (rho >= r_in - tol)]
    radii = [r_out] + ([r_in] if r_in > 0 else [])
    for r in radii:
        qtol = 2 * r * tol + tol * tol
        for edge, other, centre_e, centre_o, o_lo, o_hi, vertical in (
                (ex, ey, cx, cy, y0, y1, True), (ey, ex, cy, cx, x0, x1, False)):
            q = r * r - (edge - centre_e) ** 2       # (n, 2): edge ∩ circle, two roots each
            good = q >= -qtol
            root = np.sqrt(np.maximum(q, 0.0))
            E = np.concatenate((edge, edge), axis=1)
            O = np.concatenate((centre_o + root, centre_o - root), axis=1)
            V_ = np.concatenate((good, good), axis=1) & (O >= o_lo[:, None] - tol) \
                & (O <= o_hi[:, None] + tol)
            xs.append(E if vertical else O)
            ys.append(O if vertical else E)
            vs.append(V_)
        px = np.array([cx + r, cx - r, cx, cx])      # axis-extreme points of the circle
        py = np.array([cy, cy, cy + r, cy - r])
        xs.append(np.broadcast_to(px, (x0.size, 4)))
        ys.append(np.broadcast_to(py, (x0.size, 4)))
        vs.append((px >= x0[:, None] - tol) & (px <= x1[:, None] + tol)
                  & (py >= y0[:, None] - tol) & (py <= y1[:, None] + tol))
    X = np.concatenate(xs, axis=1)
    Y = np.concatenate(ys, axis=1)
    V = np.concatenate(vs, axis=1) & ok[:, None]
    keep = V.any(axis=1)
    nlo = np.stack((np.where(V, X, np.inf).min(axis=1), np.where(V, Y, np.inf).min(axis=1)), -1)
    nhi = np.stack((np.where(V, X, -np.inf).max(axis=1), np.where(V, Y, -np.inf).max(axis=1)), -1)
    nlo = np.where(keep[:, None], nlo, blo)
    nhi = np.where(keep[:, None], nhi, bhi)
    nlo, nhi = _pad_clip(nlo, nhi, blo, bhi, scale)
    return nlo, nhi, keep


class RingConstraint(Constraint):
    r"""A ring (annulus) ``{x ∈ R^2 | r_in <= |x - centre| <= r_out}``.

    A ring (annulus) ``{x ∈ R^2 | r_in <= |x - centre| <= r_out}`` -- e.g. a measured distance
    to a landmark with an error band.

    Parameters
    ----------
    centre : array_like, shape (2,)
        Finite centre.
    r_in, r_out : float
        Finite radii with ``0 <= r_in <= r_out``; ``r_in = 0`` is the disc
        (:class:`DiscConstraint`).

    Raises
    ------
    ValueError
        Naming ``centre`` (not a finite length-2 vector), ``r_in`` or ``r_out`` (not finite,
        negative, or ``r_out < r_in``).

    Notes
    -----
    Distance ``max(r_in - |p - c|, |p - c| - r_out, 0)``, exact. ``d_minc`` is exact: the
    projection intervals of ``ring ∩ box`` are taken over the candidates {box corners in the
    ring} ∪ {intersections of the box edges with both circles} ∪ {the circles' axis-extreme points
    inside the box} (see the module notes on outward rounding). Candidates are accepted within
    ``64 eps (r_out + |c|_inf)`` of the ring and of the box, so that rounding never drops a true
    extreme point; consequently a piece of ``ring ∩ box`` that misses the box by less than that
    (a tangency or touching corner) is kept and can widen the result.
    """

    def __init__(self, centre: ArrayLike, r_in: float, r_out: float) -> None:
        self._c = _vector("centre", centre, 2)
        self._r_in = v.positive_scalar("r_in", r_in, allow_zero=True)
        self._r_out = v.positive_scalar("r_out", r_out, allow_zero=True)
        if self._r_out < self._r_in:
            raise ValueError(f"r_out must be >= r_in = {self._r_in!r}, got {self._r_out!r}")
        self._k = 2

    @property
    def centre(self) -> Array:
        """The centre (a copy)."""
        return self._c.copy()

    @property
    def r_in(self) -> float:
        """The inner radius."""
        return self._r_in

    @property
    def r_out(self) -> float:
        """The outer radius."""
        return self._r_out

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(centre={self._c.tolist()}, r_in={self._r_in:g}, "
                f"r_out={self._r_out:g})")

    def _rho(self, pts: Array) -> Array:
        return np.hypot(pts[:, 0] - self._c[0], pts[:, 1] - self._c[1])

    def distance_unchecked(self, pts: Array) -> Array:
        """``d(p, C)`` of validated points, no check (see :meth:`Constraint.distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The distances, ``>= 0``.
        """
        rho = self._rho(pts)
        return np.maximum(np.maximum(self._r_in - rho, rho - self._r_out), 0.0)

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        return _annulus_minc(self._c, self._r_in, self._r_out, lo, hi)

    def _bbox(self) -> tuple[Array, Array]:
        return self._c - self._r_out, self._c + self._r_out

    def min_linear(self, n: Array) -> float | None:
        """``min_{x ∈ C} n . x`` in closed form, or None (see :meth:`Constraint.min_linear`).

        ``n . c - r_out |n|``: the minimum over the outer disc, attained on the ring.

        Parameters
        ----------
        n : numpy.ndarray, shape (k,)
            Finite float direction (not checked).

        Returns
        -------
        float or None
            The minimum, or None where it is not known in closed form.
        """
        return float(n @ self._c - self._r_out * np.linalg.norm(n))

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        parts = [super()._sample_raw(h, lo, hi)]
        for r in {self._r_in, self._r_out}:
            circ = _circle_points(self._c, r, h)
            parts.append(circ[np.all((circ >= lo) & (circ <= hi), axis=1)])
        return np.concatenate(parts)


class DiscConstraint(RingConstraint):
    r"""A closed disc ``{x ∈ R^2 | |x - centre| <= radius}`` (a ring with ``r_in = 0``).

    Distance ``max(|p - c| - r, 0)``; ``d_minc`` exact (candidates: corners in the disc,
    edge-circle intersections, the circle's axis-extreme points in the box).

    Parameters
    ----------
    centre : array_like, shape (2,)
        Finite centre.
    radius : float
        Finite radius ``>= 0``.

    Raises
    ------
    ValueError
        Naming ``centre`` (not a finite length-2 vector) or ``radius`` (not finite, or
        negative).
    """

    def __init__(self, centre: ArrayLike, radius: float) -> None:
        radius = v.positive_scalar("radius", radius, allow_zero=True)
        super().__init__(centre, 0.0, radius)

    @property
    def radius(self) -> float:
        """The radius."""
        return self._r_out

    def __repr__(self) -> str:
        return f"DiscConstraint(centre={self._c.tolist()}, radius={self._r_out:g})"


# ====================================================================== linear constraints


def _normal_norm(n: Array) -> float:
    """``|n|`` of a normal vector: non-zero, and finite (so that ``|n|^2`` is a float too)."""
    with np.errstate(over="ignore"):
        norm = float(np.linalg.norm(n))
    if norm == 0:
        raise ValueError(f"normal must be non-zero, got {v.show(n)}")
    if not norm ** 2 < math.inf:
        raise ValueError(f"normal is too large: |normal|^2 overflows, got {v.show(n)} (scale "
                         "the normal and the offset down together)")
    return norm


def _linear_terms(n: Array, lo: Array, hi: Array) -> tuple[Array, Array]:
    """Per box and axis ``min`` and ``max`` of ``n_j x_j`` over ``[lo_j, hi_j]`` (0 if n_j = 0)."""
    with np.errstate(invalid="ignore"):
        a, b = n * lo, n * hi
    zero = n == 0
    t_lo = np.where(zero, 0.0, np.minimum(a, b))
    t_hi = np.where(zero, 0.0, np.maximum(a, b))
    return t_lo, t_hi


def _sum_except(t: Array, j: int) -> Array:
    k = t.shape[1]
    if k == 1:
        return np.zeros(t.shape[0])
    return t[:, [i for i in range(k) if i != j]].sum(axis=1)


class HalfPlaneConstraint(Constraint):
    r"""A half-space ``{x ∈ R^k | n . x <= c}`` (a half-plane for ``k = 2``).

    Parameters
    ----------
    normal : array_like, shape (k,)
        Non-zero finite vector ``n`` (``|n|^2`` must not overflow).
    offset : float
        Finite ``c``.

    Raises
    ------
    ValueError
        Naming ``normal`` (not a finite non-empty vector, zero, or too large) or ``offset``
        (not finite).

    Notes
    -----
    Distance ``max(n . p - c, 0) / |n|``, exact. ``d_minc`` exact: for a box ``[l, u]`` with
    ``m_j = sum_{i≠j} min(n_i l_i, n_i u_i)`` the projection on axis ``j`` is ``[l_j, u_j]``
    cut at ``(c - m_j) / n_j`` (from above if ``n_j > 0``, from below if ``n_j < 0``; the cut is
    rounded outwards by a few ulps); empty iff ``min_{box} n . x > c``.
    """

    def __init__(self, normal: ArrayLike, offset: float) -> None:
        self._n = _vector("normal", normal)
        self._norm = _normal_norm(self._n)
        self._c = v.finite_scalar("offset", offset)
        self._k = self._n.size

    @property
    def normal(self) -> Array:
        """The normal ``n`` (a copy)."""
        return self._n.copy()

    @property
    def offset(self) -> float:
        """The offset ``c``."""
        return self._c

    def __repr__(self) -> str:
        return f"HalfPlaneConstraint(normal={self._n.tolist()}, offset={self._c:g})"

    def distance_unchecked(self, pts: Array) -> Array:
        """``d(p, C)`` of validated points, no check (see :meth:`Constraint.distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The distances, ``>= 0``.
        """
        return np.maximum(pts @ self._n - self._c, 0.0) / self._norm

    def contains_unchecked(self, pts: Array, tol: float) -> BoolArray:
        """Membership of validated points within ``tol``, no check.

        See :meth:`Constraint.contains`.

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).
        tol : float
            Tolerance ``>= 0`` on the distance (not checked).

        Returns
        -------
        numpy.ndarray of bool, shape (m,)
            Whether ``d(p, C) <= tol``.
        """
        return pts @ self._n - self._c <= tol * self._norm

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        n, c = self._n, self._c
        t_lo, t_hi = _linear_terms(n, lo, hi)
        total = t_lo.sum(axis=1)
        # rounding bound of the computed minimum of n . x (k products, k - 1 additions)
        slack = 2 * self._k * _EPS * np.where(np.isfinite(t_lo), np.abs(t_lo), 0.0).sum(axis=1)
        ok = total <= c + slack
        nlo, nhi = lo.copy(), hi.copy()
        for j in range(self._k):
            if n[j] == 0:
                continue
            others = _sum_except(t_lo, j)
            with np.errstate(over="ignore", divide="ignore"):   # tiny n_j: no cut (inf)
                cut = (c - others) / n[j]
                # outward rounding by a few ulps, so that rounding never cuts off a solution
                mag = abs(c) + np.where(np.isfinite(others), np.abs(others), 0.0)
                cut = cut + np.sign(n[j]) * (_PAD_ULPS * _EPS * mag / abs(n[j]))
            if n[j] > 0:
                nhi[:, j] = np.maximum(np.minimum(hi[:, j], cut), lo[:, j])
            else:
                nlo[:, j] = np.minimum(np.maximum(lo[:, j], cut), hi[:, j])
        return nlo, nhi, ok

    def _bbox(self) -> tuple[Array, Array]:
        lo = np.full(self._k, -np.inf)
        hi = np.full(self._k, np.inf)
        nz = np.flatnonzero(self._n)
        if nz.size == 1:                        # axis-parallel: one side is bounded
            j = nz[0]
            if self._n[j] > 0:
                hi[j] = self._c / self._n[j]
            else:
                lo[j] = self._c / self._n[j]
        return lo, hi

    def min_linear(self, n: Array) -> float | None:
        """``min_{x ∈ C} n . x`` in closed form, or None (see :meth:`Constraint.min_linear`).

        Finite only for ``n = -alpha * normal`` with ``alpha >= 0`` (accepted when the cosine
        of the angle between ``n`` and the normal is within 1e-12 of -1); 0 for ``n = 0``.

        Parameters
        ----------
        n : numpy.ndarray, shape (k,)
            Finite float direction (not checked).

        Returns
        -------
        float or None
            The minimum, or None where it is not known in closed form.
        """
        # min of n.x over the half-space is finite only if n = -alpha * normal, alpha >= 0
        nn = float(np.linalg.norm(n))
        if nn == 0:
            return 0.0
        cos = float(n @ self._n) / (nn * self._norm)
        if cos <= -1 + 1e-12:
            return -self._c * nn / self._norm
        return None

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        nodes = _grid_by_spacing(lo, hi, h)
        inside = nodes[self.contains_unchecked(nodes, 0.0)]
        # the boundary hyperplane within the region, by projecting the nodes onto it
        plane = HyperplaneConstraint(self._n, self._c, bounds=np.stack((lo, hi), -1),
                                     _check=False)
        if plane._feasible:
            inside = np.concatenate((inside, plane._project(nodes)))
        return inside


class HyperplaneConstraint(Constraint):
    r"""A hyperplane ``{x ∈ R^k | n . x = c}`` (a line for ``k = 2``), optionally cut to a box.

    A hyperplane ``{x ∈ R^k | n . x = c}`` (a line for ``k = 2``), optionally intersected with
    a box ``bounds`` (e.g. the universe ``U = [0, 1]^2`` of (3.21)/(3.22)).

    Parameters
    ----------
    normal : array_like, shape (k,)
        Non-zero finite vector ``n`` (``|n|^2`` must not overflow).
    offset : float
        Finite ``c``.
    bounds : BoxUnion or array_like, shape (k, 2), optional
        Optional box (a one-box :class:`BoxUnion` or a ``(k, 2)`` array); the constraint is then
        ``{n . x = c} ∩ bounds`` (must be non-empty). A BoxUnion of several boxes stands for
        its hull; the box must be finite.
    _check : bool, default True
        Internal: refuse a hyperplane that misses ``bounds``. The package passes False for
        its own temporary hyperplanes; callers leave the default.

    Raises
    ------
    ValueError
        Naming ``normal`` (not a finite non-empty vector, zero, or too large), ``offset`` (not
        finite, or the hyperplane does not meet ``bounds``) or ``bounds`` (invalid, empty, of
        the wrong dimension, or unbounded).

    Notes
    -----
    ``d_minc`` is exact: for a box ``[l, u]`` (first cut to ``bounds``) and ``S_j`` the interval
    of ``sum_{i≠j} n_i x_i`` over the box, the projection on axis ``j`` is
    ``{x_j ∈ [l_j, u_j] | c - n_j x_j ∈ S_j}``; empty iff ``c`` is outside the range of ``n . x``.
    Distance: without bounds ``|n . p - c| / |n|``; with bounds the exact Euclidean projection
    onto ``{n . x = c} ∩ [l, u]`` (``x(lambda) = clip(p - lambda n, l, u)`` with ``n . x(lambda) =
    c``, solved exactly on the sorted breakpoints of the piecewise-linear ``n . x(lambda)``).
    """

    def __init__(self, normal: ArrayLike, offset: float, bounds: Any = None, *,
                 _check: bool = True) -> None:
        self._n = _vector("normal", normal)
        self._norm = _normal_norm(self._n)
        self._c = v.finite_scalar("offset", offset)
        self._k = self._n.size
        if bounds is None:
            self._blo = np.full(self._k, -np.inf)
            self._bhi = np.full(self._k, np.inf)
            self._bounded = False
        else:
            self._blo, self._bhi = _box_bounds("bounds", bounds, self._k)
            self._bounded = True
        t_lo, t_hi = _linear_terms(self._n, self._blo[None], self._bhi[None])
        self._feasible = bool(t_lo.sum() <= self._c <= t_hi.sum())
        if _check and not self._feasible:
            raise ValueError(f"offset = {self._c!r}: the hyperplane n . x = c does not meet bounds "
                             f"(n . x ranges over [{t_lo.sum():g}, {t_hi.sum():g}] there)")

    @property
    def normal(self) -> Array:
        """The normal ``n`` (a copy)."""
        return self._n.copy()

    @property
    def offset(self) -> float:
        """The offset ``c``."""
        return self._c

    def __repr__(self) -> str:
        b = "" if not self._bounded else f", bounds={np.stack((self._blo, self._bhi), -1).tolist()}"
        return f"HyperplaneConstraint(normal={self._n.tolist()}, offset={self._c:g}{b})"

    def _project(self, pts: Array) -> Array:
        """Exact Euclidean projection onto ``{n . x = c} ∩ bounds`` (bounded case)."""
        n, c, lo, hi = self._n, self._c, self._blo, self._bhi
        if not self._bounded:
            return pts - ((pts @ n - c) / (self._norm ** 2))[:, None] * n
        nz = n != 0
        nn = n[nz]
        with np.errstate(over="ignore"):
            bp = np.concatenate(((pts[:, nz] - lo[nz]) / nn, (pts[:, nz] - hi[nz]) / nn), axis=1)
        bp = np.clip(bp, -1e300, 1e300)            # tiny n_i: far breakpoints, never inf - inf
        bp.sort(axis=1)                                                   # (m, B)
        with np.errstate(over="ignore"):
            xs = np.clip(pts[:, None, nz] - bp[:, :, None] * nn, lo[nz], hi[nz])   # (m, B, k')
        g = xs @ nn + (np.clip(pts[:, ~nz], lo[~nz], hi[~nz]) @ n[~nz])[:, None]  # non-increasing
        m, nb = bp.shape
        below = g <= c                                                    # True from some index on
        idx = np.where(below.any(axis=1), below.argmax(axis=1), nb - 1)
        i0 = np.maximum(idx - 1, 0)
        rows = np.arange(m)
        g0, g1 = g[rows, i0], g[rows, idx]
        l0, l1 = bp[rows, i0], bp[rows, idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            frac = np.where(g0 > g1, (g0 - c) / (g0 - g1), 0.0)
        lam = np.where(idx == 0, l0, l0 + np.clip(frac, 0.0, 1.0) * (l1 - l0))
        with np.errstate(over="ignore"):
            return np.clip(pts - lam[:, None] * n, lo, hi)

    def distance_unchecked(self, pts: Array) -> Array:
        """``d(p, C)`` of validated points, no check (see :meth:`Constraint.distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The distances, ``>= 0``.
        """
        if not self._bounded:
            return np.abs(pts @ self._n - self._c) / self._norm
        return _rownorm(self._project(pts) - pts)

    def contains_unchecked(self, pts: Array, tol: float) -> BoolArray:
        """Membership of validated points within ``tol``, no check.

        See :meth:`Constraint.contains`.

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).
        tol : float
            Tolerance ``>= 0`` on the distance (not checked).

        Returns
        -------
        numpy.ndarray of bool, shape (m,)
            Whether ``d(p, C) <= tol`` (for ``tol = 0``: the point lies in ``bounds`` and
            ``n . p == c`` exactly in floating point).
        """
        inb = np.all((pts >= self._blo) & (pts <= self._bhi), axis=1)
        exact = inb & (pts @ self._n == self._c)
        if tol == 0.0:
            return exact
        return exact | (self.distance_unchecked(pts) <= tol)

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        n, c = self._n, self._c
        lo = np.maximum(lo, self._blo)
        hi = np.minimum(hi, self._bhi)
        ok = np.all(lo <= hi, axis=1)
        lo = np.where(ok[:, None], lo, np.minimum(lo, hi))
        hi = np.where(ok[:, None], hi, np.maximum(lo, hi))
        t_lo, t_hi = _linear_terms(n, lo, hi)
        k2 = 2 * self._k * _EPS
        s_lo = k2 * np.where(np.isfinite(t_lo), np.abs(t_lo), 0.0).sum(axis=1)
        s_hi = k2 * np.where(np.isfinite(t_hi), np.abs(t_hi), 0.0).sum(axis=1)
        ok &= (t_lo.sum(axis=1) <= c + s_lo) & (t_hi.sum(axis=1) >= c - s_hi)
        nlo, nhi = lo.copy(), hi.copy()
        for j in range(self._k):
            if n[j] == 0:
                continue
            with np.errstate(over="ignore", divide="ignore"):
                a = (c - _sum_except(t_hi, j)) / n[j]
                b = (c - _sum_except(t_lo, j)) / n[j]
            if n[j] < 0:
                a, b = b, a
            new_lo = np.maximum(lo[:, j], a)
            new_hi = np.minimum(hi[:, j], b)
            new_lo = np.minimum(new_lo, hi[:, j])        # rounding at a touching corner
            new_hi = np.maximum(new_hi, lo[:, j])
            nlo[:, j] = np.minimum(new_lo, new_hi)
            nhi[:, j] = np.maximum(new_lo, new_hi)
        return nlo, nhi, ok

    def _bbox(self) -> tuple[Array, Array]:
        if not self._bounded:
            lo = np.full(self._k, -np.inf)
            hi = np.full(self._k, np.inf)
            nz = np.flatnonzero(self._n)
            if nz.size == 1:
                lo[nz[0]] = hi[nz[0]] = self._c / self._n[nz[0]]
            return lo, hi
        box = BoxUnion(np.stack((self._blo, self._bhi), -1)[None])
        res = self.propagate_box(box)
        return res.lower[0], res.upper[0]

    def min_linear(self, n: Array) -> float | None:
        """``min_{x ∈ C} n . x`` in closed form, or None (see :meth:`Constraint.min_linear`).

        None with ``bounds``; without, finite only for ``n`` parallel to the normal (accepted
        when the cosine of their angle is within 1e-12 of +-1); 0 for ``n = 0``.

        Parameters
        ----------
        n : numpy.ndarray, shape (k,)
            Finite float direction (not checked).

        Returns
        -------
        float or None
            The minimum, or None where it is not known in closed form.
        """
        if self._bounded:
            return None
        nn = float(np.linalg.norm(n))
        if nn == 0:
            return 0.0
        cos = float(n @ self._n) / (nn * self._norm)
        if abs(abs(cos) - 1) <= 1e-12:
            return float(np.sign(cos)) * self._c * nn / self._norm
        return None

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        plane = HyperplaneConstraint(self._n, self._c,
                                     bounds=np.stack((np.maximum(lo, self._blo),
                                                      np.minimum(hi, self._bhi)), -1),
                                     _check=False)
        if not plane._feasible:
            return np.empty((0, self._k))
        return plane._project(_grid_by_spacing(plane._blo, plane._bhi, h))


# ====================================================================== segments and points


class SegmentConstraint(Constraint):
    r"""A line segment ``{a + t (b - a) | t ∈ [0, 1]}`` (2-D in the thesis; any ``k`` works).

    Distance: the clamped orthogonal projection, exact. ``d_minc`` exact: the segment is clipped
    to the box (Liang-Barsky: ``t ∈ [t0, t1]``) and the result is the box spanned by the clipped
    end points.

    Parameters
    ----------
    a, b : array_like, shape (k,)
        Finite end points of the same length (``a = b`` gives a point).

    Raises
    ------
    ValueError
        Naming ``a`` or ``b`` if they are not finite non-empty vectors of the same length, or
        so far apart that ``|b - a|^2`` overflows.
    """

    def __init__(self, a: ArrayLike, b: ArrayLike) -> None:
        self._a = _vector("a", a)
        self._b = _vector("b", b)
        if self._b.size != self._a.size:
            raise ValueError(f"b must have length {self._a.size} (the length of a), got length "
                             f"{self._b.size}")
        with np.errstate(over="ignore", invalid="ignore"):
            self._d = self._b - self._a
            self._l2 = float(self._d @ self._d)
        if not math.isfinite(self._l2):
            raise ValueError(f"a and b are too far apart: |b - a|^2 overflows (a = "
                             f"{v.show(self._a)}, b = {v.show(self._b)})")
        self._k = self._a.size

    @property
    def a(self) -> Array:
        """The end point ``a`` (a copy)."""
        return self._a.copy()

    @property
    def b(self) -> Array:
        """The end point ``b`` (a copy)."""
        return self._b.copy()

    def __repr__(self) -> str:
        return f"SegmentConstraint(a={self._a.tolist()}, b={self._b.tolist()})"

    def _closest(self, pts: Array) -> Array:
        if self._l2 == 0:
            return np.broadcast_to(self._a, pts.shape)
        with np.errstate(over="ignore", invalid="ignore"):
            t = np.clip((pts - self._a) @ self._d / self._l2, 0.0, 1.0)
        return self._a + t[:, None] * self._d

    def distance_unchecked(self, pts: Array) -> Array:
        """``d(p, C)`` of validated points, no check (see :meth:`Constraint.distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The distances, ``>= 0``.
        """
        return _rownorm(pts - self._closest(pts))

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        a, d = self._a, self._d
        t0 = np.zeros(lo.shape[0])
        t1 = np.ones(lo.shape[0])
        ok = np.ones(lo.shape[0], dtype=bool)
        for j in range(self._k):
            if d[j] == 0:
                ok &= (lo[:, j] <= a[j]) & (a[j] <= hi[:, j])
                continue
            with np.errstate(over="ignore", divide="ignore"):    # tiny d_j: t -> ±inf
                s0 = (lo[:, j] - a[j]) / d[j]
                s1 = (hi[:, j] - a[j]) / d[j]
            t0 = np.maximum(t0, np.minimum(s0, s1))
            t1 = np.minimum(t1, np.maximum(s0, s1))
        scale = float(np.abs(np.concatenate((self._a, self._b))).max()) + 1e-300
        slack = 16 * _EPS * (1.0 + scale / max(math.sqrt(self._l2), 1e-300))
        ok &= t0 <= t1 + slack
        t1 = np.maximum(t0, t1)
        p0 = a + t0[:, None] * d
        p1 = a + t1[:, None] * d
        nlo, nhi = _pad_clip(np.minimum(p0, p1), np.maximum(p0, p1), lo, hi, scale)
        return nlo, nhi, ok

    def _bbox(self) -> tuple[Array, Array]:
        return np.minimum(self._a, self._b), np.maximum(self._a, self._b)

    def min_linear(self, n: Array) -> float | None:
        """``min_{x ∈ C} n . x`` in closed form, or None (see :meth:`Constraint.min_linear`).

        Exact: the smaller of ``n . a`` and ``n . b``.

        Parameters
        ----------
        n : numpy.ndarray, shape (k,)
            Finite float direction (not checked).

        Returns
        -------
        float or None
            The minimum, or None where it is not known in closed form.
        """
        return float(min(n @ self._a, n @ self._b))

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        L = math.sqrt(self._l2)
        cnt_f = L / h + 1
        if not cnt_f <= MAX_SAMPLES:                      # also for inf
            raise ValueError(f"spacing = {h!r} gives {cnt_f:.3g} segment samples; use a larger "
                             "spacing")
        cnt = max(2, int(math.ceil(L / h)) + 1)
        t = np.linspace(0.0, 1.0, cnt)
        pts = self._a + t[:, None] * self._d
        return pts[np.all((pts >= lo) & (pts <= hi), axis=1)]


class PointConstraint(Constraint):
    r"""A single point ``{p}``; ``d(q, {p}) = d~(q, p)`` is the point-point distance (3.7).

    Parameters
    ----------
    p : array_like, shape (k,)
        The finite point.

    Raises
    ------
    ValueError
        Naming ``p`` if it is not a finite non-empty vector.
    """

    def __init__(self, p: ArrayLike) -> None:
        self._p = _vector("p", p)
        self._k = self._p.size

    @property
    def p(self) -> Array:
        """The point (a copy)."""
        return self._p.copy()

    def __repr__(self) -> str:
        return f"PointConstraint({self._p.tolist()})"

    def distance_unchecked(self, pts: Array) -> Array:
        """``d(p, C)`` of validated points, no check (see :meth:`Constraint.distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The distances, ``>= 0``.
        """
        return _rownorm(pts - self._p)

    def contains_unchecked(self, pts: Array, tol: float) -> BoolArray:
        """Membership of validated points within ``tol``, no check.

        See :meth:`Constraint.contains`.

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).
        tol : float
            Tolerance ``>= 0`` on the distance (not checked).

        Returns
        -------
        numpy.ndarray of bool, shape (m,)
            Whether ``d(p, C) <= tol``.
        """
        if tol == 0.0:
            return np.all(pts == self._p, axis=1)
        return self.distance_unchecked(pts) <= tol

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        ok = np.all((lo <= self._p) & (self._p <= hi), axis=1)
        pp = np.broadcast_to(self._p, lo.shape).copy()
        return pp, pp.copy(), ok

    def _bbox(self) -> tuple[Array, Array]:
        return self._p.copy(), self._p.copy()

    def min_linear(self, n: Array) -> float | None:
        """``min_{x ∈ C} n . x`` in closed form, or None (see :meth:`Constraint.min_linear`).

        Exact: ``n . p``.

        Parameters
        ----------
        n : numpy.ndarray, shape (k,)
            Finite float direction (not checked).

        Returns
        -------
        float or None
            The minimum, or None where it is not known in closed form.
        """
        return float(n @ self._p)

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        return self._p[None].copy()


# ====================================================================== the generic set


class SetConstraint(Constraint):
    r"""A generic constraint ``{x ∈ bounds | predicate(x)}``, handled **numerically** on a grid.

    Parameters
    ----------
    predicate : callable
        Vectorised membership test: ``(m, k)`` float array -> ``(m,)`` booleans.
    bounds : BoxUnion or array_like, shape (k, 2)
        The box (one-box :class:`BoxUnion` or ``(k, 2)`` array) outside of which the set is
        empty; finite and non-empty.
    resolution : float
        Grid spacing ``h > 0``: the set is represented by the grid nodes (faces included)
        where the predicate holds.

    Raises
    ------
    ValueError
        Naming ``predicate`` (not callable, a result of the wrong shape or not boolean, or
        true on no grid node), ``bounds`` (invalid) or ``resolution`` (not ``> 0``, or more
        than ``MAX_SAMPLES`` grid nodes).

    Notes
    -----
    ``contains`` evaluates the predicate itself (exact as far as the predicate is). ``distance``
    is 0 where the predicate holds, otherwise the distance to the nearest member grid node --
    **approximate**: an overestimate, by at most about ``h sqrt(k)`` for sets that are smooth
    at scale ``h`` (some node of the cell around the nearest boundary point is a member);
    features thinner than ``h`` can be missed altogether. ``propagate_box`` returns, per box, the
    hull of the member nodes whose cells (side ``h``) meet the box, enlarged by ``h / 2`` and
    clipped to the box and to ``bounds`` -- an approximation of ``d_minc`` at grid resolution.
    """

    def __init__(self, predicate: Callable[[Array], ArrayLike], bounds: Any,
                 resolution: float) -> None:
        v.function("predicate", predicate)
        self._pred = predicate
        self._blo, self._bhi = _box_bounds("bounds", bounds)
        self._k = self._blo.size
        self._h = v.positive_scalar("resolution", resolution)
        nodes = _grid_by_spacing(self._blo, self._bhi, self._h, "resolution")
        mask = self._eval(nodes)
        if not mask.any():
            raise ValueError("predicate holds on no grid node of bounds at this resolution "
                             "(the constraint would be empty)")
        self._nodes = np.ascontiguousarray(nodes[mask])
        self._tree: Any = None

    def __repr__(self) -> str:
        return f"SetConstraint(k={self._k}, resolution={self._h:g}, nodes={len(self._nodes)})"

    @property
    def nodes(self) -> Array:
        """The member grid nodes that represent the set."""
        return self._nodes.copy()

    def _eval(self, pts: Array) -> BoolArray:
        out = np.asarray(self._pred(pts))
        if out.shape != (pts.shape[0],):
            raise ValueError(f"predicate must return shape ({pts.shape[0]},) for "
                             f"{pts.shape[0]} points, got {out.shape}")
        if out.dtype != bool:
            raise ValueError(f"predicate must return booleans, got dtype {out.dtype}")
        return out

    def contains_unchecked(self, pts: Array, tol: float) -> BoolArray:
        """Membership of validated points within ``tol``, no check.

        See :meth:`Constraint.contains`.

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).
        tol : float
            Tolerance ``>= 0`` on the distance (not checked).

        Returns
        -------
        numpy.ndarray of bool, shape (m,)
            For ``tol = 0`` the predicate on the points within ``bounds``; otherwise also
            the points within ``tol`` of a member grid node.
        """
        inb = np.all((pts >= self._blo) & (pts <= self._bhi), axis=1)
        res = np.zeros(pts.shape[0], dtype=bool)
        if inb.any():
            res[inb] = self._eval(pts[inb])
        if tol > 0:
            res |= self.distance_unchecked(pts) <= tol
        return res

    def distance_unchecked(self, pts: Array) -> Array:
        """``d(p, C)`` of validated points, no check (see :meth:`Constraint.distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            0 where the predicate holds, else the distance to the nearest member grid
            node (an approximation, see the class notes).
        """
        if self._tree is None:
            from scipy.spatial import cKDTree
            self._tree = cKDTree(self._nodes)
        d, _ = self._tree.query(pts)
        inside = self.contains_unchecked(pts, 0.0)
        return np.where(inside, 0.0, np.asarray(d, dtype=float))

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        nb = lo.shape[0]
        nlo = np.full_like(lo, np.inf)
        nhi = np.full_like(hi, -np.inf)
        half = 0.5 * self._h
        m = self._nodes.shape[0]
        step = max(1, _CHUNK // max(1, nb * self._k))
        elo, ehi = lo - half, hi + half            # a node's cell meets the box
        for s in range(0, m, step):
            q = self._nodes[s:s + step]
            inside = np.all((q[:, None, :] >= elo) & (q[:, None, :] <= ehi), axis=-1)  # (mq, nb)
            if not inside.any():
                continue
            for j in range(self._k):
                col = q[:, j][:, None]
                nlo[:, j] = np.minimum(nlo[:, j], np.where(inside, col, np.inf).min(axis=0))
                nhi[:, j] = np.maximum(nhi[:, j], np.where(inside, col, -np.inf).max(axis=0))
        ok = np.all(nlo <= nhi, axis=1)
        nlo = np.where(ok[:, None], np.maximum(np.maximum(nlo - half, lo), self._blo), lo)
        nhi = np.where(ok[:, None], np.minimum(np.minimum(nhi + half, hi), self._bhi), hi)
        ok &= np.all(nlo <= nhi, axis=1)
        nlo = np.minimum(nlo, nhi)
        return nlo, np.maximum(nlo, nhi), ok

    def _bbox(self) -> tuple[Array, Array]:
        return self._nodes.min(axis=0), self._nodes.max(axis=0)

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        q = self._nodes
        return q[np.all((q >= lo) & (q <= hi), axis=1)]


# ====================================================================== constraint nets


class ConstraintNet:
    r"""A constraint net ``C = {C_1, ..., C_n}`` over ``k`` variables (Def. 3.1.2).

    ``beta`` is a solution iff it is a solution of every ``C_i``, i.e. ``beta ∈ ⋂ C``; the net is
    inconsistent iff ``⋂ C = ∅``.

    Parameters
    ----------
    constraints : iterable of Constraint
        Non-empty iterable of :class:`Constraint` objects of the same dimension (order is kept;
        it is the order of the sweeps of :func:`mci` and of :func:`select_round_robin`).

    Raises
    ------
    ValueError
        Naming ``constraints`` if it is a single Constraint, not iterable, empty, has an item
        that is not a Constraint, or mixes dimensions.
    """

    def __init__(self, constraints: Iterable[Constraint]) -> None:
        if isinstance(constraints, Constraint):
            raise ValueError("constraints must be an iterable of Constraint objects, got a "
                             "single Constraint")
        try:
            cs = tuple(constraints)
        except TypeError:
            raise ValueError(f"constraints must be an iterable of Constraint objects, got "
                             f"{type(constraints).__name__}") from None
        if not cs:
            raise ValueError("constraints must contain at least one constraint")
        for i, c in enumerate(cs):
            if not isinstance(c, Constraint):
                raise ValueError(f"constraints[{i}] must be a Constraint, got {type(c).__name__}")
        ks = {c.k for c in cs}
        if len(ks) > 1:
            raise ValueError(f"constraints must all have the same dimension k, got {sorted(ks)}")
        self._cs = cs
        self._k = cs[0].k

    @property
    def k(self) -> int:
        """Number of variables."""
        return self._k

    @property
    def constraints(self) -> tuple[Constraint, ...]:
        """The constraints ``C_1, ..., C_n``, in order."""
        return self._cs

    def __len__(self) -> int:
        return len(self._cs)

    def __iter__(self) -> Iterator[Constraint]:
        return iter(self._cs)

    def __getitem__(self, i: int) -> Constraint:
        return self._cs[i]

    def __repr__(self) -> str:
        return f"ConstraintNet(k={self._k}, n={len(self._cs)})"

    def subnet(self, indices: Iterable[int]) -> ConstraintNet:
        """The net of the constraints with the given indices (a subset ``C ⊆ C'``).

        Parameters
        ----------
        indices : iterable of int
            At least one index in ``[-n, n - 1]`` (negative indices count from the end).

        Returns
        -------
        ConstraintNet
            The net of the selected constraints, in the order of ``indices``.

        Raises
        ------
        ValueError
            Naming ``indices`` if it is not an iterable of such integers or is empty.
        """
        idx = v.sequence("indices", indices, "an iterable of constraint indices")
        if not idx:
            raise ValueError("indices must select at least one constraint, got none")
        n = len(self._cs)
        idx = [v.integer("indices", i, minimum=-n, maximum=n - 1) for i in idx]
        return ConstraintNet([self._cs[i] for i in idx])

    def contains(self, points: ArrayLike, *, tol: float = 0.0) -> Any:
        """Solutions of the net, ``beta ∈ ⋂ C`` (Def. 3.1.2, 2.).

        ``tol`` as in :meth:`Constraint.contains`.

        Parameters
        ----------
        points : array_like, shape (m, k) or (k,)
            Finite points; one ``(k,)`` point gives a scalar result.
        tol : float, default 0.0
            Tolerance ``>= 0``: a point is accepted by ``C_i`` if ``d(p, C_i) <= tol``.

        Returns
        -------
        numpy.ndarray of bool, shape (m,), or bool
            Whether each point is a solution of every constraint.

        Raises
        ------
        ValueError
            Naming ``points`` (not finite, wrong shape) or ``tol`` (not finite or negative).
        """
        pts, single = _points("points", points, self._k)
        tol = v.positive_scalar("tol", tol, allow_zero=True)
        out = np.ones(pts.shape[0], dtype=bool)
        for c in self._cs:
            out &= c.contains_unchecked(pts, tol)
        return _out(out, single)

    def distance_unchecked(self, pts: Array) -> Array:
        """``d^(p, C)`` (3.9) of validated points, no check (see :meth:`distance`).

        Parameters
        ----------
        pts : numpy.ndarray, shape (m, k)
            Finite float points (not checked).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The sums of the distances to the constraints, ``>= 0``.
        """
        out = self._cs[0].distance_unchecked(pts)
        for c in self._cs[1:]:
            out = out + c.distance_unchecked(pts)
        return out

    def distance(self, points: ArrayLike) -> Any:
        r"""``d^(p, C) = sum_i d(p, C_i)`` (3.9), Def. 3.2.1.

        Parameters
        ----------
        points : array_like, shape (m, k) or (k,)
            Finite points; one ``(k,)`` point gives a scalar result.

        Returns
        -------
        numpy.ndarray, shape (m,), or float
            The distances ``d^(p, C) >= 0``.

        Raises
        ------
        ValueError
            Naming ``points`` if they are not finite, have the wrong shape, or the distance
            overflows.
        """
        pts, single = _points("points", points, self._k)
        with np.errstate(over="ignore", invalid="ignore"):
            out = self.distance_unchecked(pts)
        return _out(v.finite_result(out, "the distance d^(p, C) (3.9)", points=pts), single)

    def in_P(self, points: ArrayLike, s: float, *, tol: float = 0.0) -> Any:
        r"""Membership in ``P_C(s) = {p | d^(p, C) <= s}`` (3.10).

        (With ``d^`` of (3.9); the thesis prints ``d(p, C)``.) ``tol`` widens it to
        ``P_C(s + tol)`` against rounding.

        Parameters
        ----------
        points : array_like, shape (m, k) or (k,)
            Finite points; one ``(k,)`` point gives a scalar result.
        s : float
            Finite level ``s``.
        tol : float, default 0.0
            Widening ``>= 0``.

        Returns
        -------
        numpy.ndarray of bool, shape (m,), or bool
            Whether ``d^(p, C) <= s + tol``.

        Raises
        ------
        ValueError
            Naming ``points`` (not finite, wrong shape), ``s`` (not finite) or ``tol`` (not
            finite or negative).
        """
        pts, single = _points("points", points, self._k)
        s = v.finite_scalar("s", s)
        tol = v.positive_scalar("tol", tol, allow_zero=True)
        return _out(self.distance_unchecked(pts) <= s + tol, single)


def as_net(net: Any) -> ConstraintNet:
    """A :class:`ConstraintNet` from a net, a single constraint or a list of constraints.

    Parameters
    ----------
    net : ConstraintNet, Constraint or sequence of Constraint
        The constraints; a net is returned as it is, a single constraint becomes a net of
        one.

    Returns
    -------
    ConstraintNet
        The net.

    Raises
    ------
    ValueError
        If ``net`` is neither a net nor a constraint and :class:`ConstraintNet` refuses it
        (not iterable, empty, an item that is not a constraint, mixed dimensions).
    """
    if isinstance(net, ConstraintNet):
        return net
    if isinstance(net, Constraint):
        return ConstraintNet([net])
    try:
        return ConstraintNet(net)
    except ValueError as exc:
        raise ValueError(f"net must be a ConstraintNet or a list of constraints: {exc}") from None


def net_bounds(net: ConstraintNet, bounds: Any) -> tuple[Array, Array]:
    """The box a computation over ``net`` works in: ``bounds`` if given, else the net's hull.

    Parameters
    ----------
    net : ConstraintNet or sequence of Constraint
        The net (as :func:`as_net` takes it).
    bounds : BoxUnion, array_like of shape (k, 2), or None
        The box as ``(lower, upper)`` rows, or a box union whose hull is used; None takes the
        smallest box that holds the bounding box of every constraint of the net.

    Returns
    -------
    lo, hi : numpy.ndarray of shape (k,)
        The lower and upper corner of the box.

    Raises
    ------
    ValueError
        If ``net`` is not a net (:func:`as_net`), if ``bounds`` is given but is not a finite box
        of dimension ``net.k`` (wrong shape,
        lower > upper, an empty union), or if ``bounds`` is None and a constraint of the net
        is unbounded.
    """
    net = as_net(net)
    if bounds is not None:
        return _box_bounds("bounds", bounds, net.k)
    los, his = zip(*(c._bbox() for c in net))
    lo, hi = np.min(los, axis=0), np.max(his, axis=0)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        bad = [i for i, c in enumerate(net) if not c.is_bounded]
        raise ValueError(f"bounds is required: constraint(s) {bad} of the net are unbounded")
    return lo, hi
