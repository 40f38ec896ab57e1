r"""Constraints, constraint nets, their quality measures and their propagation (thesis ch. 3).

Variables ``v_1, ..., v_k`` with real domains span the universe
``U = Dom(v_1) x ... x Dom(v_k)`` (3.1), ``Dom(v) ⊆ R`` (3.2), so ``U ⊆ R^k``. A *constraint* is
a subset ``C ⊆ U`` and ``beta`` is a solution of ``C`` iff ``beta ∈ C`` (Def. 3.1.1); a *constraint
net* is a finite set of constraints, solved by the points of ``⋂ C`` and inconsistent if that
is empty (Def. 3.1.2).

What is here
------------
* :class:`Constraint` -- the abstract set ``C ⊆ R^k``: :meth:`~Constraint.contains`,
  the Euclidean distance ``d(p, C)`` (3.5)/(3.8) and the minimal conservative interval
  propagation ``d_minc(D, C)`` (Def. 3.4.1) on a :class:`~worldmodel.intervals.BoxUnion`.
  Concrete sets with *exact* distance and *exact* ``d_minc``: :class:`UnionConstraint`
  (a union of boxes, (3.26)) and :class:`BoxConstraint`, :class:`DiscConstraint`,
  :class:`RingConstraint`, :class:`HalfPlaneConstraint`, :class:`HyperplaneConstraint`,
  :class:`SegmentConstraint`, :class:`PointConstraint`; the generic, *numerical*
  :class:`SetConstraint` (a predicate sampled on a grid).
* :func:`set_distance` (3.5) and :func:`hausdorff` (3.6) between sets.
* :class:`ConstraintNet` with ``d^(p, C) = sum_i d(p, C_i)`` (3.9) and ``P_C(s)`` (3.10);
  :func:`inconsistency` ``IK`` (3.11)/(3.12), :func:`ambiguity` ``Amb`` (3.14),
  :func:`solution_sample` (samples of ``P_C(s)``).
* Propagation: :func:`bscp` (Algorithm 1, Def. 3.3.1) with pluggable selection, propagation and
  stop functions; :func:`mci` (Algorithm 2) on boxes and unions of boxes (§3.4.1);
  the numerical checks :func:`is_locally_consistent` (Def. 3.3.2) and :func:`is_conservative`
  (Def. 3.3.3); the non-convergence example (3.21)-(3.24), :func:`example_nonconvergent`.

Conventions
-----------
* Points are ``(m, k)`` arrays; a single ``(k,)`` point gives a scalar (0-d) result. For
  ``k = 1`` pass ``(m, 1)``.
* All sets are closed. Thin sets (segments, hyperplanes, points) contain a floating-point point
  only if it lies on them exactly; pass ``tol > 0`` to :meth:`Constraint.contains` to accept
  points within distance ``tol``.
* ``propagate_box`` works box by box on a union ``D`` (distributivity (3.29)); boxes whose
  intersection with ``C`` is empty are dropped, so the empty union means ``D ∩ C = ∅``.
  Results of rings, discs, segments and half-spaces are rounded *outwards* by a few ulps of the
  problem scale and clipped to ``D``, so that floating-point rounding can never make the
  propagation non-conservative. Boxes, unions, points and hyperplanes are computed without
  rounding steps beyond ``max``/``min`` and one division (exact for dyadic data such as
  (3.21)-(3.24)).
* The hot paths (distance, membership, box propagation) are numpy-only, vectorised over the
  points and over the boxes of a union.

Thesis notes (verified)
-----------------------
* BSCP (§3.3) is stated "über den Variablen v1, ..., v1 mit dem Wertebereich
  U = Dom(v1) x ... x Dom(v1)" -- a misprint for ``v_1, ..., v_k``; likewise line 7 of
  Algorithm 2 writes ``D(v_1) x ... x D(v_n)`` although its input has ``V = {v_1, ..., v_k}``
  (``n`` is the number of constraints). Everything here is for ``k`` variables.
* (3.10) writes ``P_C(s) = {p | d(p, C) <= s}``; the distance meant is ``d^`` of (3.9)
  (Def. 3.2.1), which is what :meth:`ConstraintNet.in_P` uses.
* The example (3.21)-(3.24) says the propagation function is the set intersection, but
  ``C_2 ∩ D_0`` is a segment, not the printed box ``[0, 1] x [0, 0.5]``: the printed sequence is
  that of the *interval* propagation ``d_minc`` (the projection intervals of ``D ∩ C``). With the
  exact intersection the sequence is stationary after two steps at ``{(0, 0)}``, as Corollary
  3.3.1 says it must be.
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate as v
from .intervals import BoxUnion

__all__ = [
    "Constraint", "UnionConstraint", "BoxConstraint", "RingConstraint", "DiscConstraint",
    "HalfPlaneConstraint", "HyperplaneConstraint", "SegmentConstraint", "PointConstraint",
    "SetConstraint", "ConstraintNet",
    "set_distance", "hausdorff", "inconsistency", "IKResult", "ambiguity", "solution_sample",
    "bscp", "select_round_robin", "select_random", "propagate_intersection", "propagate_minc",
    "propagate_soft", "stop_after", "stop_when_unchanged", "stop_when_stationary",
    "mci", "MCIResult", "simplify", "is_locally_consistent", "is_conservative",
    "example_nonconvergent",
]

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: elements per chunk of the (points x boxes x k) broadcasts
_CHUNK = 1 << 21
#: largest number of sample points a sampling routine builds
MAX_SAMPLES = 4_000_000
#: outward rounding of curved propagation results, in units of eps * (problem scale)
_PAD_ULPS = 16.0
_EPS = float(np.finfo(float).eps)


# ====================================================================== helpers


def _points(name: str, points: ArrayLike, k: int) -> tuple[Array, bool]:
    """Validate ``(m, k)`` (or one ``(k,)``) points; return the 2-D array and the single flag."""
    pts = v.finite_array(name, points, ndim=(1, 2))
    single = pts.ndim == 1
    if single:
        pts = pts[None, :]
    if pts.shape[1] != k:
        raise ValueError(f"{name} must have shape (m, {k}) (or ({k},) for one point), "
                         f"got shape {np.shape(points)}")
    return pts, single


def _out(arr: np.ndarray, single: bool) -> Any:
    return arr[0] if single else arr


def _vector(name: str, value: ArrayLike, k: int | None = None) -> Array:
    arr = v.finite_array(name, value, ndim=(1,))
    if k is not None and arr.size != k:
        raise ValueError(f"{name} must have length {k}, got length {arr.size}")
    if arr.size < 1:
        raise ValueError(f"{name} must have at least one entry")
    return arr


def _check_box(name: str, box: Any, k: int) -> BoxUnion:
    if not isinstance(box, BoxUnion):
        raise ValueError(f"{name} must be a BoxUnion, got {type(box).__name__}")
    if box.k != k:
        raise ValueError(f"{name} must have dimension k = {k}, got k = {box.k}")
    return box


def _union(lo: Array, hi: Array, keep: BoolArray | None = None) -> BoxUnion:
    """A BoxUnion from ``(n, k)`` corner arrays (rows with ``keep`` False dropped)."""
    if keep is not None:
        lo, hi = lo[keep], hi[keep]
    # + 0.0 turns -0.0 into 0.0 (cosmetic); the BoxUnion constructor rejects NaN and lo > hi,
    # so an internal error can never pass silently.
    return BoxUnion(np.stack((lo + 0.0, hi + 0.0), axis=-1), allow_unbounded=True)


def _pad_clip(lo: Array, hi: Array, blo: Array, bhi: Array, scale: float | Array
              ) -> tuple[Array, Array]:
    """Round ``[lo, hi]`` outwards by a few ulps of ``scale`` and clip it to ``[blo, bhi]``."""
    pad = _PAD_ULPS * _EPS * np.asarray(scale)
    lo2 = np.maximum(lo - pad, blo)
    hi2 = np.minimum(hi + pad, bhi)
    return np.minimum(lo2, hi2), np.maximum(lo2, hi2)


def _box_bounds(name: str, bounds: Any, k: int | None = None) -> tuple[Array, Array]:
    """``bounds`` as a BoxUnion (its hull is used) or an array-like ``(k, 2)`` of (lo, hi)."""
    if isinstance(bounds, BoxUnion):
        if k is not None and bounds.k != k:
            raise ValueError(f"{name} must have dimension k = {k}, got k = {bounds.k}")
        if bounds.is_empty:
            raise ValueError(f"{name} must not be empty")
        pb = bounds.projection_box()
        assert pb is not None
        lo, hi = pb[:, 0].copy(), pb[:, 1].copy()
    else:
        arr = v.finite_array(name, bounds, ndim=(2,))
        if arr.shape[1] != 2 or arr.shape[0] < 1:
            raise ValueError(f"{name} must have shape (k, 2) of (lower, upper) pairs, "
                             f"got shape {arr.shape}")
        if k is not None and arr.shape[0] != k:
            raise ValueError(f"{name} must have k = {k} rows, got shape {arr.shape}")
        lo, hi = arr[:, 0].copy(), arr[:, 1].copy()
        bad = np.flatnonzero(lo > hi)
        if bad.size:
            j = bad[0]
            raise ValueError(f"{name}: lower > upper on axis {j} ({lo[j]!r} > {hi[j]!r})")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError(f"{name} must be bounded (finite), got {v._show(np.stack((lo, hi), -1))}")
    return lo, hi


def _grid_nodes(lo: Array, hi: Array, counts: Sequence[int]) -> Array:
    axes = [np.linspace(a, b, int(c)) if c > 1 else np.array([0.5 * (a + b)])
            for a, b, c in zip(lo, hi, counts)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in mesh], axis=-1)


def _grid_by_spacing(lo: Array, hi: Array, h: float, what: str = "spacing") -> Array:
    """Grid nodes over ``[lo, hi]`` (faces included) with spacing at most ``h`` per axis."""
    w = hi - lo
    counts = np.where(w > 0, np.ceil(w / h).astype(np.int64) + 1, 1)
    total = float(np.prod(counts.astype(float)))
    if total > MAX_SAMPLES:
        raise ValueError(f"{what} = {h!r} gives {total:.3g} grid nodes, more than MAX_SAMPLES = "
                         f"{MAX_SAMPLES}; use a larger {what}")
    return _grid_nodes(lo, hi, counts.tolist())


def _circle_points(c: Array, r: float, h: float) -> Array:
    if r <= 0:
        return c[None, :].copy()
    n = max(8, int(math.ceil(2 * math.pi * r / h)))
    if n > MAX_SAMPLES:
        raise ValueError(f"spacing = {h!r} gives {n} circle samples; use a larger spacing")
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return c + r * np.stack((np.cos(t), np.sin(t)), axis=-1)


def _rownorm(d: Array) -> Array:
    """Euclidean norm over the last axis without under-/overflow, so that ``|p - q| = 0`` iff
    ``p = q`` even for tiny differences: the plain sum of squares, recomputed with scaling
    (``hypot`` for k = 2) only where the squares leave the safe range."""
    if d.shape[-1] == 1:
        return np.abs(d[..., 0])
    sq = np.einsum("...k,...k->...", d, d)
    out = np.sqrt(sq)
    bad = (sq < 1e-290) | (sq > 1e290)
    if bad.any():
        db = d[bad]
        if d.shape[-1] == 2:
            out[bad] = np.hypot(db[:, 0], db[:, 1])
        else:
            scale = np.abs(db).max(axis=-1)
            safe = np.where(scale > 0, scale, 1.0)
            q = db / safe[:, None]
            out[bad] = scale * np.sqrt(np.einsum("ik,ik->i", q, q))
    return out


def _pairwise_box_gap(lo1: Array, hi1: Array, lo2: Array, hi2: Array) -> Array:
    """``(n1, n2)`` Euclidean distances between the boxes of two unions."""
    g = np.maximum(np.maximum(lo2[None] - hi1[:, None], lo1[:, None] - hi2[None]), 0.0)
    return _rownorm(g)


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
        points
            ``(m, k)`` array, or one ``(k,)`` point (scalar result).
        tol
            Accept points with ``d(p, C) <= tol`` (default 0: exact membership of the closed
            set). Needed for thin sets (segments, lines, points) and floating-point input.

        Returns
        -------
        ``(m,)`` boolean array.
        """
        pts, single = _points("points", points, self._k)
        tol = v.positive_scalar("tol", tol, allow_zero=True)
        return _out(self._contains_raw(pts, tol), single)

    def distance(self, points: ArrayLike) -> Any:
        r"""Euclidean distance ``d(p, C) = inf_{c ∈ C} d~(p, c)``, (3.5) with (3.7)/(3.8).

        Exact (closed form) for every class except :class:`SetConstraint`. Zero exactly on
        ``C``.

        Parameters
        ----------
        points
            ``(m, k)`` array, or one ``(k,)`` point (scalar result).

        Returns
        -------
        ``(m,)`` float array, ``>= 0``.
        """
        pts, single = _points("points", points, self._k)
        return _out(self._distance_raw(pts), single)

    def propagate_box(self, box: BoxUnion) -> BoxUnion:
        r"""Minimal conservative interval propagation ``d_minc(D, C)`` (Def. 3.4.1), per box.

        For one box ``D`` the result is the smallest box containing ``D ∩ C``, i.e. by Satz 3.4.1
        the product of the projection intervals (Def. 3.4.2)

        .. math:: d_{minc}(D, C) = I_{v_1}(D \cap C) \times \dots \times I_{v_k}(D \cap C),

        which is also the maximal locally consistent restriction ``d_maxlc(D, C)``. For a union
        ``D`` it is applied box by box (distributivity (3.29)); boxes with ``D ∩ C = ∅`` are
        dropped, so the result is empty iff ``D ∩ C = ∅`` (exactly, up to rounding, for the
        exact classes).

        Parameters
        ----------
        box
            The restriction ``D`` as a :class:`BoxUnion` of dimension ``k`` (may be unbounded,
            e.g. :meth:`BoxUnion.universe`).
        """
        box = _check_box("box", box, self._k)
        if box.is_empty:
            return box
        lo, hi, ok = self._minc(box.lower, box.upper)
        return _union(lo, hi, ok)

    def bounding_box(self) -> tuple[Array, Array]:
        """``(lower, upper)`` of the smallest box containing ``C`` (entries may be infinite)."""
        lo, hi = self._bbox()
        return lo.copy(), hi.copy()

    @property
    def is_bounded(self) -> bool:
        lo, hi = self._bbox()
        return bool(np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)))

    def sample(self, spacing: float, bounds: Any = None) -> Array:
        """Points of ``C`` (within ``bounds``) that cover it with spacing about ``spacing``.

        Used by the numerical :func:`set_distance` and :func:`hausdorff`. Full-dimensional sets
        are sampled on a grid (faces included) plus their boundary curves; thin sets along their
        extent. Unbounded sets need ``bounds`` (a :class:`BoxUnion` -- its hull -- or a
        ``(k, 2)`` array).
        """
        h = v.positive_scalar("spacing", spacing)
        lo, hi = self._region(bounds)
        if np.any(lo > hi):
            return np.empty((0, self._k))
        return self._sample_raw(h, lo, hi)

    # ------------------------------------------------------------------ internals

    @abstractmethod
    def _distance_raw(self, pts: Array) -> Array:
        """Distances of validated ``(m, k)`` points."""

    @abstractmethod
    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        """``d_minc`` for ``(n, k)`` boxes: new corners and the non-empty mask."""

    @abstractmethod
    def _bbox(self) -> tuple[Array, Array]:
        """Bounding box corners (may be infinite)."""

    def _contains_raw(self, pts: Array, tol: float) -> BoolArray:
        return self._distance_raw(pts) <= tol

    def _min_linear(self, n: Array) -> float | None:
        """``min_{x ∈ C} n . x`` (support function) if known in closed form, else None."""
        return None

    def _region(self, bounds: Any) -> tuple[Array, Array]:
        lo, hi = self._bbox()
        if bounds is not None:
            blo, bhi = _box_bounds("bounds", bounds, self._k)
            lo, hi = np.maximum(lo, blo), np.minimum(hi, bhi)
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError(f"bounds is required to sample the unbounded {type(self).__name__}")
        return lo, hi

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        nodes = _grid_by_spacing(lo, hi, h)
        return nodes[self._contains_raw(nodes, 0.0)]


# ====================================================================== unions of boxes


class UnionConstraint(Constraint):
    r"""A constraint that is a finite union of boxes, ``iota ∈ I_U`` (3.26) with cover ``[iota]``
    (3.27), any ``k``.

    Parameters
    ----------
    boxes
        Non-empty :class:`BoxUnion` (its boxes are the fixed cover ``[iota]``; unbounded boxes
        from :meth:`BoxUnion.universe` are allowed).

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

    def _distance_raw(self, pts: Array) -> Array:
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
            redo = (best < 1e-290) & ~inside.any(axis=1)        # underflow: recompute robustly
            if redo.any():
                q = p[redo][:, None, :]
                g3 = np.maximum(np.maximum(self._lo - q, q - self._hi), 0.0)
                res[redo] = _rownorm(g3).min(axis=1)
            out[s:s + step] = res
        return out

    def _contains_raw(self, pts: Array, tol: float) -> BoolArray:
        if tol > 0.0:
            return self._distance_raw(pts) <= tol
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
        Satz 3.4.1).
        """
        box = _check_box("box", box, self._k)
        if distributive:
            return box.intersect(self._boxes)
        return super().propagate_box(box)

    def _bbox(self) -> tuple[Array, Array]:
        return self._lo.min(axis=0), self._hi.max(axis=0)

    def _min_linear(self, n: Array) -> float | None:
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
        return self._lo[0].copy()

    @property
    def upper(self) -> Array:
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
    r"""A ring (annulus) ``{x ∈ R^2 | r_in <= |x - centre| <= r_out}`` -- e.g. a measured distance
    to a landmark with an error band.

    Parameters
    ----------
    centre
        ``(2,)`` centre.
    r_in, r_out
        Radii with ``0 <= r_in <= r_out``; ``r_in = 0`` is the disc (:class:`DiscConstraint`).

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
        return self._c.copy()

    @property
    def r_in(self) -> float:
        return self._r_in

    @property
    def r_out(self) -> float:
        return self._r_out

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(centre={self._c.tolist()}, r_in={self._r_in:g}, "
                f"r_out={self._r_out:g})")

    def _rho(self, pts: Array) -> Array:
        return np.hypot(pts[:, 0] - self._c[0], pts[:, 1] - self._c[1])

    def _distance_raw(self, pts: Array) -> Array:
        rho = self._rho(pts)
        return np.maximum(np.maximum(self._r_in - rho, rho - self._r_out), 0.0)

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        return _annulus_minc(self._c, self._r_in, self._r_out, lo, hi)

    def _bbox(self) -> tuple[Array, Array]:
        return self._c - self._r_out, self._c + self._r_out

    def _min_linear(self, n: Array) -> float | None:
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
    """

    def __init__(self, centre: ArrayLike, radius: float) -> None:
        radius = v.positive_scalar("radius", radius, allow_zero=True)
        super().__init__(centre, 0.0, radius)

    @property
    def radius(self) -> float:
        return self._r_out

    def __repr__(self) -> str:
        return f"DiscConstraint(centre={self._c.tolist()}, radius={self._r_out:g})"


# ====================================================================== linear constraints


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
    normal
        Non-zero ``(k,)`` vector ``n``.
    offset
        ``c``.

    Notes
    -----
    Distance ``max(n . p - c, 0) / |n|``, exact. ``d_minc`` exact: for a box ``[l, u]`` with
    ``m_j = sum_{i≠j} min(n_i l_i, n_i u_i)`` the projection on axis ``j`` is ``[l_j, u_j]``
    cut at ``(c - m_j) / n_j`` (from above if ``n_j > 0``, from below if ``n_j < 0``; the cut is
    rounded outwards by a few ulps); empty iff ``min_{box} n . x > c``.
    """

    def __init__(self, normal: ArrayLike, offset: float) -> None:
        self._n = _vector("normal", normal)
        self._norm = float(np.linalg.norm(self._n))
        if self._norm == 0:
            raise ValueError(f"normal must be non-zero, got {v._show(self._n)}")
        self._c = v.finite_scalar("offset", offset)
        self._k = self._n.size

    @property
    def normal(self) -> Array:
        return self._n.copy()

    @property
    def offset(self) -> float:
        return self._c

    def __repr__(self) -> str:
        return f"HalfPlaneConstraint(normal={self._n.tolist()}, offset={self._c:g})"

    def _distance_raw(self, pts: Array) -> Array:
        return np.maximum(pts @ self._n - self._c, 0.0) / self._norm

    def _contains_raw(self, pts: Array, tol: float) -> BoolArray:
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

    def _min_linear(self, n: Array) -> float | None:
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
        inside = nodes[self._contains_raw(nodes, 0.0)]
        # the boundary hyperplane within the region, by projecting the nodes onto it
        plane = HyperplaneConstraint(self._n, self._c, bounds=np.stack((lo, hi), -1),
                                     _check=False)
        if plane._feasible:
            inside = np.concatenate((inside, plane._project(nodes)))
        return inside


class HyperplaneConstraint(Constraint):
    r"""A hyperplane ``{x ∈ R^k | n . x = c}`` (a line for ``k = 2``), optionally intersected with
    a box ``bounds`` (e.g. the universe ``U = [0, 1]^2`` of (3.21)/(3.22)).

    Parameters
    ----------
    normal
        Non-zero ``(k,)`` vector ``n``.
    offset
        ``c``.
    bounds
        Optional box (a one-box :class:`BoxUnion` or a ``(k, 2)`` array); the constraint is then
        ``{n . x = c} ∩ bounds`` (must be non-empty).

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
        self._norm = float(np.linalg.norm(self._n))
        if self._norm == 0:
            raise ValueError(f"normal must be non-zero, got {v._show(self._n)}")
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
        return self._n.copy()

    @property
    def offset(self) -> float:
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

    def _distance_raw(self, pts: Array) -> Array:
        if not self._bounded:
            return np.abs(pts @ self._n - self._c) / self._norm
        return _rownorm(self._project(pts) - pts)

    def _contains_raw(self, pts: Array, tol: float) -> BoolArray:
        inb = np.all((pts >= self._blo) & (pts <= self._bhi), axis=1)
        exact = inb & (pts @ self._n == self._c)
        if tol == 0.0:
            return exact
        return exact | (self._distance_raw(pts) <= tol)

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

    def _min_linear(self, n: Array) -> float | None:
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
    """

    def __init__(self, a: ArrayLike, b: ArrayLike) -> None:
        self._a = _vector("a", a)
        self._b = _vector("b", b, self._a.size)
        self._d = self._b - self._a
        self._l2 = float(self._d @ self._d)
        self._k = self._a.size

    @property
    def a(self) -> Array:
        return self._a.copy()

    @property
    def b(self) -> Array:
        return self._b.copy()

    def __repr__(self) -> str:
        return f"SegmentConstraint(a={self._a.tolist()}, b={self._b.tolist()})"

    def _closest(self, pts: Array) -> Array:
        if self._l2 == 0:
            return np.broadcast_to(self._a, pts.shape)
        with np.errstate(over="ignore", invalid="ignore"):
            t = np.clip((pts - self._a) @ self._d / self._l2, 0.0, 1.0)
        return self._a + t[:, None] * self._d

    def _distance_raw(self, pts: Array) -> Array:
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

    def _min_linear(self, n: Array) -> float | None:
        return float(min(n @ self._a, n @ self._b))

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        L = math.sqrt(self._l2)
        cnt = max(2, int(math.ceil(L / h)) + 1)
        if cnt > MAX_SAMPLES:
            raise ValueError(f"spacing = {h!r} gives {cnt} segment samples; use a larger spacing")
        t = np.linspace(0.0, 1.0, cnt)
        pts = self._a + t[:, None] * self._d
        return pts[np.all((pts >= lo) & (pts <= hi), axis=1)]


class PointConstraint(Constraint):
    r"""A single point ``{p}``; ``d(q, {p}) = d~(q, p)`` is the point-point distance (3.7)."""

    def __init__(self, p: ArrayLike) -> None:
        self._p = _vector("p", p)
        self._k = self._p.size

    @property
    def p(self) -> Array:
        return self._p.copy()

    def __repr__(self) -> str:
        return f"PointConstraint({self._p.tolist()})"

    def _distance_raw(self, pts: Array) -> Array:
        return _rownorm(pts - self._p)

    def _contains_raw(self, pts: Array, tol: float) -> BoolArray:
        if tol == 0.0:
            return np.all(pts == self._p, axis=1)
        return self._distance_raw(pts) <= tol

    def _minc(self, lo: Array, hi: Array) -> tuple[Array, Array, BoolArray]:
        ok = np.all((lo <= self._p) & (self._p <= hi), axis=1)
        pp = np.broadcast_to(self._p, lo.shape).copy()
        return pp, pp.copy(), ok

    def _bbox(self) -> tuple[Array, Array]:
        return self._p.copy(), self._p.copy()

    def _min_linear(self, n: Array) -> float | None:
        return float(n @ self._p)

    def _sample_raw(self, h: float, lo: Array, hi: Array) -> Array:
        return self._p[None].copy()


# ====================================================================== the generic set


class SetConstraint(Constraint):
    r"""A generic constraint ``{x ∈ bounds | predicate(x)}``, handled **numerically** on a grid.

    Parameters
    ----------
    predicate
        Vectorised membership test: ``(m, k)`` float array -> ``(m,)`` booleans.
    bounds
        The box (one-box :class:`BoxUnion` or ``(k, 2)`` array) outside of which the set is
        empty.
    resolution
        Grid spacing ``h > 0``: the set is represented by the grid nodes (faces included)
        where the predicate holds.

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
        if not callable(predicate):
            raise ValueError(f"predicate must be callable, got {type(predicate).__name__}")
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

    def _contains_raw(self, pts: Array, tol: float) -> BoolArray:
        inb = np.all((pts >= self._blo) & (pts <= self._bhi), axis=1)
        res = np.zeros(pts.shape[0], dtype=bool)
        if inb.any():
            res[inb] = self._eval(pts[inb])
        if tol > 0:
            res |= self._distance_raw(pts) <= tol
        return res

    def _distance_raw(self, pts: Array) -> Array:
        if self._tree is None:
            from scipy.spatial import cKDTree
            self._tree = cKDTree(self._nodes)
        d, _ = self._tree.query(pts)
        inside = self._contains_raw(pts, 0.0)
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


# ====================================================================== distances between sets


def _spacing_for(c: Constraint, samples: int, bounds: Any) -> float:
    lo, hi = c._region(bounds)
    w = np.maximum(hi - lo, 0.0)
    diag = float(np.linalg.norm(w))
    if diag == 0:
        return 1.0
    return diag / samples ** (1.0 / c.k)


def _annulus_params(c: Constraint) -> tuple[Array, float, float] | None:
    if isinstance(c, RingConstraint):
        return c._c, c._r_in, c._r_out
    if isinstance(c, PointConstraint) and c.k == 2:
        return c._p, 0.0, 0.0
    return None


def _seg_seg_distance(a1: Array, b1: Array, a2: Array, b2: Array) -> float:
    """Exact distance of two segments in R^k (closest points, Ericson's clamped solution)."""
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        return _seg_seg_distance_raw(a1, b1, a2, b2)


def _seg_seg_distance_raw(a1: Array, b1: Array, a2: Array, b2: Array) -> float:
    d1, d2, r = b1 - a1, b2 - a2, a1 - a2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    if a == 0 and e == 0:
        return float(np.linalg.norm(r))
    if a == 0:
        s, t = 0.0, min(max(f / e, 0.0), 1.0)
    else:
        c = d1 @ r
        if e == 0:
            s, t = min(max(-c / a, 0.0), 1.0), 0.0
        else:
            b = d1 @ d2
            den = a * e - b * b
            s = min(max((b * f - c * e) / den, 0.0), 1.0) if den > 0 else 0.0
            t = (b * s + f) / e
            if t < 0:
                t, s = 0.0, min(max(-c / a, 0.0), 1.0)
            elif t > 1:
                t, s = 1.0, min(max((b - c) / a, 0.0), 1.0)
    best = float(_rownorm((a1 + s * d1 - (a2 + t * d2))[None])[0])
    # guard the clamped solution with the four end-point distances (exact fall-back)
    s1, s2 = SegmentConstraint(a1, b1), SegmentConstraint(a2, b2)
    ends = min(s2._distance_raw(np.stack((a1, b1))).min(),
               s1._distance_raw(np.stack((a2, b2))).min())
    return min(best, float(ends))


def _exact_set_distance(c: Constraint, d: Constraint) -> float | None:
    """Closed forms of (3.5) where available, else None."""
    for x, y in ((c, d), (d, c)):
        if isinstance(x, PointConstraint):
            return float(y._distance_raw(x._p[None])[0])
    ac, ad = _annulus_params(c), _annulus_params(d)
    if ac is not None and ad is not None:
        (c1, a1, b1), (c2, a2, b2) = ac, ad
        dist = float(np.hypot(*(c1 - c2)))
        return max(0.0, dist - b1 - b2, a1 - dist - b2, a2 - dist - b1)
    for x, y in ((c, d), (d, c)):
        if isinstance(x, RingConstraint) and x._r_in == 0:       # a disc against anything
            return max(0.0, float(y._distance_raw(x._c[None])[0]) - x._r_out)
    if isinstance(c, UnionConstraint) and isinstance(d, UnionConstraint):
        return float(_pairwise_box_gap(c._lo, c._hi, d._lo, d._hi).min())
    if isinstance(c, SegmentConstraint) and isinstance(d, SegmentConstraint):
        return _seg_seg_distance(c._a, c._b, d._a, d._b)
    for x, y in ((c, d), (d, c)):
        if isinstance(x, HalfPlaneConstraint):
            m = y._min_linear(x._n)
            if m is not None:
                return max(0.0, m - x._c) / x._norm
            if isinstance(y, HalfPlaneConstraint):      # not anti-parallel: they intersect
                return 0.0
    return None


def _samples_arg(samples: int) -> int:
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise ValueError(f"samples must be an integer >= 1, got {samples!r}")
    return int(samples)


def _check_pair(c: Any, d: Any) -> None:
    if not isinstance(c, Constraint):
        raise ValueError(f"C must be a Constraint, got {type(c).__name__}")
    if not isinstance(d, Constraint):
        raise ValueError(f"D must be a Constraint, got {type(d).__name__}")
    if c.k != d.k:
        raise ValueError(f"dimension mismatch: C has k = {c.k}, D has k = {d.k}")


def set_distance(C: Constraint, D: Constraint, *, samples: int = 4096,
                 spacing: float | None = None, bounds: Any = None,
                 method: str = "auto") -> float:
    r"""``d(C, D) = inf_{c ∈ C} inf_{d ∈ D} d~(c, d)`` (3.5), Euclidean ``d~`` (3.3).

    Not a metric on non-empty sets (overlapping chains violate the triangle inequality, §3.2.1).

    Exact closed forms (``method="auto"``): a point against any set (``d(p, D)``); discs, rings
    and points among each other (``max(0, |c1 - c2| - R1 - R2, r1 - |c1 - c2| - R2, r2 - |c1 -
    c2| - R1)``); a disc against any set (``max(0, d(centre, D) - r)``); unions of boxes
    (smallest gap of two boxes); two segments; a half-space against a set whose support
    function is known (boxes, discs, rings, segments, points).

    Otherwise (or with ``method="numeric"``) numerically: both sets are sampled
    (:meth:`Constraint.sample`) and ``min(min_{s ∈ S_C} d(s, D), min_{s ∈ S_D} d(s, C))`` is
    returned, using the exact point-set distances. This is an upper bound that exceeds the true
    value by at most the covering radius of the samples (about ``spacing * sqrt(k) / 2``).

    Parameters
    ----------
    samples
        Target number of samples per set (sets the spacing from the set's bounding box).
    spacing
        Explicit sample spacing (overrides ``samples``).
    bounds
        Restricts unbounded sets (half-spaces, lines) for the numerical path.
    method
        ``"auto"`` or ``"numeric"``.
    """
    _check_pair(C, D)
    if method not in ("auto", "numeric"):
        raise ValueError(f"method must be 'auto' or 'numeric', got {method!r}")
    samples = _samples_arg(samples)
    if method == "auto":
        exact = _exact_set_distance(C, D)
        if exact is not None:
            return exact
    hc = v.positive_scalar("spacing", spacing) if spacing is not None else \
        _spacing_for(C, samples, bounds)
    hd = v.positive_scalar("spacing", spacing) if spacing is not None else \
        _spacing_for(D, samples, bounds)
    sc, sd = C.sample(hc, bounds), D.sample(hd, bounds)
    best = math.inf
    if len(sc):
        best = min(best, float(D._distance_raw(sc).min()))
    if len(sd):
        best = min(best, float(C._distance_raw(sd).min()))
    if not math.isfinite(best):
        raise ValueError("set_distance: no samples of C or D inside bounds")
    return best


def _as_sampled(name: str, x: Any, k: int | None, h: float | None, samples: int, bounds: Any
                ) -> tuple[Array, Callable[[Array], Array], int]:
    """Samples of ``x`` and a function giving the exact distance to ``x``."""
    if isinstance(x, Constraint):
        hh = h if h is not None else _spacing_for(x, samples, bounds)
        return x.sample(hh, bounds), x._distance_raw, x.k
    pts = v.finite_array(name, x, ndim=(2,))
    if pts.shape[0] == 0:
        raise ValueError(f"{name} must contain at least one point")
    if k is not None and pts.shape[1] != k:
        raise ValueError(f"{name} must have k = {k} columns, got shape {pts.shape}")
    return pts, (lambda q: _min_dist_to_points(q, pts)), pts.shape[1]


def hausdorff(C: Constraint | ArrayLike, D: Constraint | ArrayLike, *, samples: int = 4096,
              spacing: float | None = None, bounds: Any = None, method: str = "auto") -> float:
    r"""Hausdorff distance (3.6)
    ``d_H(C, D) = max{sup_{c ∈ C} d(c, D), sup_{d ∈ D} d(d, C)}``.

    ``C`` and ``D`` are constraints or finite point sets (``(m, k)`` arrays).

    Exact for two discs (``|c1 - c2| + |r1 - r2|``), two single boxes (``sup_{c ∈ B1} d(c, B2)
    = |max(a2 - a1, b1 - b2, 0)|``, the per-axis excesses combined Euclidean-wise) and two
    points. Otherwise
    **numeric**: the sup runs over samples of each set (:meth:`Constraint.sample`, or the given
    points) while the inner inf uses the exact distance to the other set; the result is a lower
    bound that misses the true value by at most the covering radius of the samples (``d(., D)`` is
    1-Lipschitz). For finite point sets it is exact.
    """
    if method not in ("auto", "numeric"):
        raise ValueError(f"method must be 'auto' or 'numeric', got {method!r}")
    samples = _samples_arg(samples)
    h = v.positive_scalar("spacing", spacing) if spacing is not None else None
    if isinstance(C, Constraint) and isinstance(D, Constraint):
        _check_pair(C, D)
        if method == "auto":
            if (isinstance(C, RingConstraint) and isinstance(D, RingConstraint)
                    and C._r_in == 0 and D._r_in == 0):
                return float(np.hypot(*(C._c - D._c))) + abs(C._r_out - D._r_out)
            if (isinstance(C, UnionConstraint) and isinstance(D, UnionConstraint)
                    and C.boxes.n == 1 and D.boxes.n == 1 and C.is_bounded and D.is_bounded):
                # sup over box 1 of d(., box 2) separates per axis: max(l2 - l1, u1 - u2, 0)
                l1, u1, l2, u2 = C._lo[0], C._hi[0], D._lo[0], D._hi[0]
                one = np.maximum(np.maximum(l2 - l1, u1 - u2), 0.0)
                two = np.maximum(np.maximum(l1 - l2, u2 - u1), 0.0)
                return float(max(np.linalg.norm(one), np.linalg.norm(two)))
            if isinstance(C, PointConstraint) and isinstance(D, PointConstraint):
                return float(_rownorm((C._p - D._p)[None])[0])
    sc, dist_c, kc = _as_sampled("C", C, None, h, samples, bounds)
    if isinstance(D, Constraint) and D.k != kc:
        raise ValueError(f"dimension mismatch: C has k = {kc}, D has k = {D.k}")
    sd, dist_d, _ = _as_sampled("D", D, kc, h, samples, bounds)
    if len(sc) == 0 or len(sd) == 0:
        raise ValueError("hausdorff: no samples of C or D inside bounds")
    return float(max(dist_d(sc).max(), dist_c(sd).max()))


# ====================================================================== constraint nets


class ConstraintNet:
    r"""A constraint net ``C = {C_1, ..., C_n}`` over ``k`` variables (Def. 3.1.2).

    ``beta`` is a solution iff it is a solution of every ``C_i``, i.e. ``beta ∈ ⋂ C``; the net is
    inconsistent iff ``⋂ C = ∅``.

    Parameters
    ----------
    constraints
        Non-empty iterable of :class:`Constraint` objects of the same dimension (order is kept;
        it is the order of the sweeps of :func:`mci` and of :func:`select_round_robin`).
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
        return self._k

    @property
    def constraints(self) -> tuple[Constraint, ...]:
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
        """The net of the constraints with the given indices (a subset ``C ⊆ C'``)."""
        idx = list(indices)
        for i in idx:
            if isinstance(i, bool) or not isinstance(i, (int, np.integer)) \
                    or not -len(self._cs) <= i < len(self._cs):
                raise ValueError(f"indices must be integers in [0, {len(self._cs) - 1}], got {i!r}")
        return ConstraintNet([self._cs[i] for i in idx])

    def contains(self, points: ArrayLike, *, tol: float = 0.0) -> Any:
        """Solutions of the net, ``beta ∈ ⋂ C`` (Def. 3.1.2, 2.); ``tol`` as in
        :meth:`Constraint.contains`."""
        pts, single = _points("points", points, self._k)
        tol = v.positive_scalar("tol", tol, allow_zero=True)
        out = np.ones(pts.shape[0], dtype=bool)
        for c in self._cs:
            out &= c._contains_raw(pts, tol)
        return _out(out, single)

    def _distance_raw(self, pts: Array) -> Array:
        out = self._cs[0]._distance_raw(pts)
        for c in self._cs[1:]:
            out = out + c._distance_raw(pts)
        return out

    def distance(self, points: ArrayLike) -> Any:
        r"""``d^(p, C) = sum_i d(p, C_i)`` (3.9), Def. 3.2.1."""
        pts, single = _points("points", points, self._k)
        return _out(self._distance_raw(pts), single)

    def in_P(self, points: ArrayLike, s: float, *, tol: float = 0.0) -> Any:
        r"""Membership in ``P_C(s) = {p | d^(p, C) <= s}`` (3.10) (with ``d^`` of (3.9); the
        thesis prints ``d(p, C)``). ``tol`` widens it to ``P_C(s + tol)`` against rounding."""
        pts, single = _points("points", points, self._k)
        s = v.finite_scalar("s", s)
        tol = v.positive_scalar("tol", tol, allow_zero=True)
        return _out(self._distance_raw(pts) <= s + tol, single)

    def is_consistent(self, bounds: Any = None, *, tol: float = 1e-9,
                      rng: np.random.Generator | None = None) -> bool:
        r"""Consistency by Korollar 3.2.1: ``C`` is consistent iff ``P_C(0) ≠ ∅``, i.e. iff
        ``IK(C) = 0`` -- computed as ``IK(C) <= tol`` with :func:`inconsistency` (``rng``
        defaults to a fixed-seed generator, so the answer is reproducible)."""
        tol = v.positive_scalar("tol", tol, allow_zero=True)
        if rng is None:
            rng = np.random.default_rng(0)
        return inconsistency(self, bounds, rng=rng).value <= tol


def _as_net(net: Any) -> ConstraintNet:
    if isinstance(net, ConstraintNet):
        return net
    if isinstance(net, Constraint):
        return ConstraintNet([net])
    try:
        return ConstraintNet(net)
    except ValueError as exc:
        raise ValueError(f"net must be a ConstraintNet or a list of constraints: {exc}") from None


def _net_bounds(net: ConstraintNet, bounds: Any) -> tuple[Array, Array]:
    if bounds is not None:
        return _box_bounds("bounds", bounds, net.k)
    los, his = zip(*(c._bbox() for c in net))
    lo, hi = np.min(los, axis=0), np.max(his, axis=0)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        bad = [i for i, c in enumerate(net) if not c.is_bounded]
        raise ValueError(f"bounds is required: constraint(s) {bad} of the net are unbounded")
    return lo, hi


# ====================================================================== inconsistency IK


class IKResult(NamedTuple):
    """Result of :func:`inconsistency`: ``IK(C)`` and a point ``p`` with ``d^(p, C) = IK``."""

    value: float
    point: Array


def _int_arg(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise ValueError(f"{name} must be an integer >= {lo}, got {value!r}")
    return int(value)


def inconsistency(net: ConstraintNet | Sequence[Constraint], bounds: Any = None, *,
                  rng: np.random.Generator, starts: int = 4, grid: int | None = None,
                  x0: ArrayLike | None = None, xatol: float | None = None) -> IKResult:
    r"""Inconsistency measure ``IK(C) = min{s | P_C(s) ≠ ∅}`` (3.11), Def. 3.2.2, computed by
    Korollar 3.2.2 as ``IK(C) = min_p sum_i d(p, C_i)`` (3.12).

    Strategy. ``f(p) = d^(p, C)`` (3.9) is convex for convex constraints (discs, boxes,
    half-spaces, segments) but has kinks, flat valleys and -- for rings and unions of boxes --
    local minima. So:

    1. *grid seed*: ``f`` is evaluated (vectorised) on a regular grid over ``bounds`` (``grid``
       nodes per axis); the grid's discrete local minima (3^k neighbourhoods) are candidate
       starts, best first;
    2. *multi-start*: ``starts`` further starts drawn uniformly from ``bounds`` with ``rng``, plus
       any explicit ``x0``;
    3. each start is refined by scipy's bounded Nelder-Mead (derivative-free, robust to the
       kinks; initial simplex of the grid spacing), the best result is restarted with a small
       simplex until it stops improving; the grid minimum is kept if no local run beats it.

    The value is therefore never worse than the best grid node and is exact up to ``xatol``
    when the global minimum's basin contains a start. With ``grid=0, starts=0`` and one ``x0``
    it is a single local run (which can stop in a local minimum, see the tests).

    Parameters
    ----------
    net
        The constraint net.
    bounds
        Search box (one-box :class:`BoxUnion` -- its hull for unions -- or ``(k, 2)`` array).
        Default: the hull of the constraints' bounding boxes; for bounded constraints the
        minimiser lies in the convex hull of ``⋃ C_i`` (projecting onto it shortens every
        distance), so this loses nothing. Required if a constraint is unbounded.
    rng
        ``numpy.random.Generator`` for the random starts.
    starts
        Number of random starts (>= 0).
    grid
        Grid nodes per axis (0 disables the seed); default about 4096 nodes in total, at least
        3 per axis.
    x0
        Optional extra start(s), ``(k,)`` or ``(s, k)``.
    xatol
        Absolute tolerance of the minimiser in ``p``; default ``1e-10`` times the box size.

    Returns
    -------
    IKResult
        ``(value, point)``: ``IK(C)`` and an arg-min ``p`` (``p ∈ P_C(IK(C))``).
    """
    net = _as_net(net)
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    starts = _int_arg("starts", starts, 0)
    k = net.k
    lo, hi = _net_bounds(net, bounds)
    w = hi - lo
    size = float(w.max()) if w.max() > 0 else 1.0
    if grid is None:
        grid = max(3, int(round(4096 ** (1.0 / k))))
    grid = _int_arg("grid", grid, 0)
    extra = np.empty((0, k)) if x0 is None else np.atleast_2d(_points("x0", x0, k)[0])
    if grid == 0 and starts == 0 and len(extra) == 0:
        raise ValueError("no start: grid = 0, starts = 0 and no x0")
    xatol = 1e-10 * size if xatol is None else v.positive_scalar("xatol", xatol)
    fatol = 1e-3 * xatol

    def f(x: Array) -> float:
        return float(net._distance_raw(x[None, :])[0])

    begin: list[Array] = []
    best_x, best_v = None, math.inf
    h = w / max(grid - 1, 1) if grid else w / 8.0
    h = np.where(h > 0, h, size * 1e-3)
    if grid:
        counts = [grid if w[j] > 0 else 1 for j in range(k)]
        nodes = _grid_nodes(lo, hi, counts)
        vals = net._distance_raw(nodes)
        j = int(np.argmin(vals))
        best_x, best_v = nodes[j].copy(), float(vals[j])
        from scipy.ndimage import minimum_filter
        shaped = vals.reshape(counts)
        local = (minimum_filter(shaped, size=3, mode="nearest") == shaped).ravel()
        cand = np.flatnonzero(local)
        cand = cand[np.argsort(vals[cand], kind="stable")][: max(4, starts)]
        begin.extend(nodes[cand])
    if starts:
        begin.extend(rng.uniform(lo, hi, size=(starts, k)))
    begin.extend(extra)

    from scipy.optimize import minimize

    box = list(zip(lo, hi))

    def run(x: Array, step: Array) -> tuple[Array, float]:
        x = np.clip(x, lo, hi)
        simplex = [x]
        for j in range(k):
            e = x.copy()
            e[j] = x[j] + step[j] if x[j] + step[j] <= hi[j] else x[j] - step[j]
            simplex.append(e)
        res = minimize(f, x, method="Nelder-Mead", bounds=box,
                       options={"xatol": xatol, "fatol": fatol, "maxiter": 400 * k * k + 400,
                                "maxfev": 800 * k * k + 800,
                                "initial_simplex": np.array(simplex)})
        xr = np.clip(np.asarray(res.x, dtype=float), lo, hi)
        return xr, f(xr)

    for x in begin:
        xr, fr = run(np.asarray(x, dtype=float), h)
        if fr < best_v:
            best_x, best_v = xr, fr
    assert best_x is not None
    step = h * 1e-2
    for _ in range(4):                                 # restarts at the best point
        xr, fr = run(best_x, step)
        if not fr < best_v - fatol:
            if fr < best_v:
                best_x, best_v = xr, fr
            break
        best_x, best_v = xr, fr
        step = step * 1e-2
    return IKResult(best_v, best_x)


# ====================================================================== ambiguity Amb


def _max_pairwise(pts: Array) -> float:
    m = pts.shape[0]
    best = 0.0
    step = max(1, _CHUNK // max(1, m * pts.shape[1]))
    for s in range(0, m, step):
        best = max(best, float(_rownorm(pts[s:s + step, None, :] - pts[None, :, :]).max()))
    return best


def _min_dist_to_points(q: Array, pts: Array) -> Array:
    """Exact ``min_j |q_i - pts_j|`` (no underflow), chunked; a k-d tree preselects for large
    inputs and the distance to the tree's answer is recomputed exactly."""
    if q.shape[0] * pts.shape[0] <= 1 << 24:
        out = np.empty(q.shape[0])
        step = max(1, _CHUNK // max(1, pts.shape[0] * pts.shape[1]))
        for s in range(0, q.shape[0], step):
            out[s:s + step] = _rownorm(q[s:s + step, None, :] - pts[None, :, :]).min(axis=1)
        return out
    from scipy.spatial import cKDTree
    _, idx = cKDTree(pts).query(q)
    return _rownorm(q - pts[idx])


def _diameter(pts: Array, hull_threshold: int) -> float:
    m, k = pts.shape
    if m == 1:
        return 0.0
    if k == 1:
        return float(pts.max() - pts.min())
    if m > hull_threshold and k in (2, 3):
        from scipy.spatial import ConvexHull, QhullError
        try:
            return _max_pairwise(pts[ConvexHull(pts).vertices])
        except QhullError:
            # degenerate (collinear / coplanar): distances are those in the affine hull
            centred = pts - pts.mean(axis=0)
            _, sv, vt = np.linalg.svd(centred, full_matrices=False)
            rank = int(np.sum(sv > sv[0] * 1e-12)) if sv[0] > 0 else 0
            if rank == 0:
                return 0.0
            return _diameter(centred @ vt[:rank].T, hull_threshold)
    return _max_pairwise(pts)


def ambiguity(P: ArrayLike | BoxUnion, *, hull_threshold: int = 3000) -> float:
    r"""Ambiguity ``Amb(P) = max{d(p, p') | p, p' ∈ P}`` (3.14), Def. 3.2.3; ``Amb(∅) = -1``.

    Parameters
    ----------
    P
        A finite sample ``(m, k)`` of a set (``m = 0`` is the empty set) or a :class:`BoxUnion`
        (then :meth:`BoxUnion.diameter`, exact).
    hull_threshold
        For more points than this in 2-D/3-D the diameter is taken over the convex-hull
        vertices only (``scipy.spatial.ConvexHull``; the farthest pair is always a pair of hull
        vertices); otherwise all ``m^2`` pairs are compared, vectorised in chunks.

    Returns
    -------
    ``-1`` for the empty set, ``0`` iff ``P`` is a single point, else the diameter.
    """
    if isinstance(P, BoxUnion):
        return float(P.diameter())
    hull_threshold = _int_arg("hull_threshold", hull_threshold, 1)
    pts = v.finite_array("P", P, ndim=(1, 2))
    if pts.size == 0:
        return -1.0
    if pts.ndim == 1:
        raise ValueError(f"P must be an (m, k) array of points, got shape {pts.shape}")
    if pts.shape[0] == 0:
        return -1.0
    return _diameter(pts, hull_threshold)


def solution_sample(net: ConstraintNet | Sequence[Constraint], s: float, bounds: Any, n: int,
                    rng: np.random.Generator, *, method: str = "grid", tol: float = 0.0) -> Array:
    r"""A finite sample of ``P_C(s) = {p | d^(p, C) <= s}`` (3.10) inside ``bounds``.

    ``s = 0`` samples the solution set ``⋂ C`` (Korollar 3.2.1); ``s = IK(C)`` the best estimate
    ``P_C(IK(C))`` of §3.2.3, whose ambiguity figure 3.3 plots. ``P_C(IK)`` often has no
    interior (e.g. the segment (3.13)), so a grid rarely hits it: use ``tol > 0`` to sample
    ``P_C(s + tol)`` instead.

    Parameters
    ----------
    bounds
        A :class:`BoxUnion` (points must lie in the union) or a ``(k, 2)`` array.
    n
        About ``n`` candidate points: a regular grid of ``ceil(n^(1/k))`` nodes per axis over
        the bounding box (faces included; deterministic, so the samples for ``s <= s'`` are
        nested) with ``method="grid"``, or ``n`` uniform points drawn with ``rng`` with
        ``method="random"``.

    Returns
    -------
    ``(m, k)`` array of the candidates in ``P_C(s + tol)`` (``m = 0`` if none).
    """
    net = _as_net(net)
    s = v.finite_scalar("s", s)
    tol = v.positive_scalar("tol", tol, allow_zero=True)
    n = _int_arg("n", n, 1)
    if n > MAX_SAMPLES:
        raise ValueError(f"n must be <= MAX_SAMPLES = {MAX_SAMPLES}, got {n}")
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if method not in ("grid", "random"):
        raise ValueError(f"method must be 'grid' or 'random', got {method!r}")
    lo, hi = _box_bounds("bounds", bounds, net.k)
    if method == "grid":
        g = max(2, int(math.ceil(n ** (1.0 / net.k) - 1e-9)))
        pts = _grid_nodes(lo, hi, [g if hi[j] > lo[j] else 1 for j in range(net.k)])
    else:
        pts = rng.uniform(lo, hi, size=(n, net.k))
    if isinstance(bounds, BoxUnion) and bounds.n > 1:
        pts = pts[np.asarray(bounds.contains(pts), dtype=bool)]
    return pts[net._distance_raw(pts) <= s + tol]


# ====================================================================== BSCP, Algorithm 1

Select = Callable[[int, ConstraintNet], Constraint]
Propagate = Callable[[Any, Constraint], Any]
Stop = Callable[[int, list], bool]


def bscp(D0: Any, net: ConstraintNet | Sequence[Constraint], select: Select,
         propagate: Propagate, stop: Stop, *, max_steps: int = 10_000) -> list:
    r"""Basic Scheme for Constraint Propagation, Algorithm 1 (BSCP, Def. 3.3.1).

    ``D_0`` given (the thesis: ``D_0 := U``), ``i := 1``; ``Step(i): D_i := d(D_{i-1}, c(i))``;
    stop if ``t(i)``, else ``i := i + 1``. Every algorithm of this form is a BSCP algorithm.

    Parameters
    ----------
    D0
        Initial restriction (usually a :class:`BoxUnion`, e.g. ``BoxUnion.universe``).
    net
        The constraint net ``C``.
    select
        ``c(i, net) -> Constraint``: the constraint of step ``i = 1, 2, ...`` (e.g.
        :func:`select_round_robin`, :func:`select_random`).
    propagate
        ``d(D, C) -> D'`` with ``d(D, C) ⊆ D`` (e.g. :func:`propagate_minc`,
        :func:`propagate_intersection`).
    stop
        ``t(i, history) -> bool`` after step ``i``; ``history = [D_0, ..., D_i]`` (the thesis'
        ``t`` depends on ``i`` only, and suggests watching the changes of ``D_i``; e.g.
        :func:`stop_after`, :func:`stop_when_unchanged`).
    max_steps
        Safety bound: at most this many steps even if ``stop`` never fires (the sequence need
        not converge, (3.21)-(3.24)).

    Returns
    -------
    list
        The sequence ``[D_0, D_1, ..., D_i]``.
    """
    net = _as_net(net)
    for name, fn in (("select", select), ("propagate", propagate), ("stop", stop)):
        if not callable(fn):
            raise ValueError(f"{name} must be callable, got {type(fn).__name__}")
    max_steps = _int_arg("max_steps", max_steps, 1)
    history = [D0]
    i = 1
    while True:
        c = select(i, net)
        history.append(propagate(history[-1], c))
        if stop(i, history) or i >= max_steps:
            return history
        i += 1


def select_round_robin(i: int, net: ConstraintNet) -> Constraint:
    """``c(i) = C_{((i - 1) mod n) + 1}``: the constraints in turn, starting with the first."""
    return net[(i - 1) % len(net)]


def select_random(rng: np.random.Generator) -> Select:
    """``c(i)`` drawn uniformly from the net with ``rng`` (independently in every step)."""
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")

    def select(i: int, net: ConstraintNet) -> Constraint:
        return net[int(rng.integers(len(net)))]

    return select


def _box_representation(C: Constraint) -> BoxUnion | None:
    if isinstance(C, UnionConstraint):
        return C.boxes
    if isinstance(C, PointConstraint):
        return BoxUnion(np.stack((C._p, C._p), -1)[None])
    return None


def propagate_intersection(D: BoxUnion, C: Constraint) -> BoxUnion:
    r"""``d(D, C) = D ∩ C`` -- the exact intersection (3.28), for constraints that are unions of
    boxes (:class:`UnionConstraint`, :class:`BoxConstraint`) or points; Korollar 3.3.1.

    Other constraints have no exact box representation: use :func:`propagate_minc`.
    """
    if not isinstance(C, Constraint):
        raise ValueError(f"C must be a Constraint, got {type(C).__name__}")
    D = _check_box("D", D, C.k)
    rep = _box_representation(C)
    if rep is None:
        raise ValueError(f"propagate_intersection needs a union-of-boxes or point constraint, got "
                         f"{type(C).__name__}; use propagate_minc")
    return D.intersect(rep)


def propagate_minc(D: BoxUnion, C: Constraint) -> BoxUnion:
    r"""``d(D, C) = d_minc(D, C)`` (Def. 3.4.1), i.e. :meth:`Constraint.propagate_box`: per box
    of ``D`` the product of the projection intervals of ``D ∩ C`` (Satz 3.4.1); conservative."""
    if not isinstance(C, Constraint):
        raise ValueError(f"C must be a Constraint, got {type(C).__name__}")
    return C.propagate_box(_check_box("D", D, C.k))


def propagate_soft(lam: float) -> Propagate:
    r"""The soft cut ``d_lambda(D, C) = D (1 - lambda) + C lambda`` (3.30)/(3.32) as a propagation
    function, for union-of-boxes (and point) constraints, distributive over unions (3.33).

    Conservative (3.31): ``D ∩ C ⊆ d_lambda(D, C)``; it never becomes empty, but it is *not*
    contracting (``d_lambda(D, C) ⊄ D`` in general), so it is a relaxed variant of the BSCP
    propagation functions.
    """
    lam = v.in_range("lam", lam, 0.0, 1.0)

    def propagate(D: BoxUnion, C: Constraint) -> BoxUnion:
        if not isinstance(C, Constraint):
            raise ValueError(f"C must be a Constraint, got {type(C).__name__}")
        D = _check_box("D", D, C.k)
        rep = _box_representation(C)
        if rep is None:
            raise ValueError(f"propagate_soft needs a union-of-boxes or point constraint, got "
                             f"{type(C).__name__}")
        return D.soft_cut(rep, lam)

    return propagate


def stop_after(n: int) -> Stop:
    """``t(i) = (i >= n)``: exactly ``n`` steps."""
    n = _int_arg("n", n, 1)
    return lambda i, history: i >= n


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, BoxUnion) and isinstance(b, BoxUnion):
        return a == b
    return bool(a == b)


def stop_when_unchanged(i: int, history: list) -> bool:
    """Stop as soon as ``D_i = D_{i-1}`` (compared as :class:`BoxUnion` representations).

    Caution (§3.3): one unchanged step does not mean convergence -- another constraint may still
    shrink ``D``. :func:`stop_when_stationary` with the number of constraints is safe for
    round-robin selection.
    """
    return len(history) >= 2 and _same(history[-1], history[-2])


def stop_when_stationary(steps: int) -> Stop:
    """Stop when the last ``steps`` steps changed nothing (``D_i = ... = D_{i-steps}``)."""
    steps = _int_arg("steps", steps, 1)

    def stop(i: int, history: list) -> bool:
        if len(history) < steps + 1:
            return False
        last = history[-1]
        return all(_same(last, d) for d in history[-steps - 1:-1])

    return stop


# ====================================================================== MCI, Algorithm 2


def simplify(D: BoxUnion) -> BoxUnion:
    """Drop boxes of a union that are contained in another box (and exact duplicates but the
    first); the point set is unchanged, the order of the kept boxes too. O(n^2 k)."""
    if not isinstance(D, BoxUnion):
        raise ValueError(f"D must be a BoxUnion, got {type(D).__name__}")
    n = D.n
    if n <= 1:
        return D
    lo, hi = D.lower, D.upper
    keep = np.ones(n, dtype=bool)
    step = max(1, _CHUNK // max(1, n * D.k))
    idx = np.arange(n)
    for s in range(0, n, step):
        a_lo, a_hi = lo[s:s + step, None, :], hi[s:s + step, None, :]
        inside = np.all((lo[None] <= a_lo) & (a_hi <= hi[None]), axis=-1)     # i ⊆ j
        equal = np.all((lo[None] == a_lo) & (a_hi == hi[None]), axis=-1)
        rows = idx[s:s + step, None]
        drop = inside & (~equal | (idx[None, :] < rows)) & (idx[None, :] != rows)
        keep[s:s + step] = ~drop.any(axis=1)
    return D if keep.all() else D[keep]


class MCIResult(tuple):
    """``(box, sweeps)`` of :func:`mci` (unpacks as a pair); ``converged`` says whether the loop
    ended at a fixed point ``D = D_old`` rather than at a limit."""

    box: BoxUnion
    sweeps: int
    converged: bool

    def __new__(cls, box: BoxUnion, sweeps: int, converged: bool) -> MCIResult:
        obj = super().__new__(cls, (box, sweeps))
        obj.box, obj.sweeps, obj.converged = box, sweeps, converged
        return obj


def mci(net: ConstraintNet | Sequence[Constraint], domain: BoxUnion, *,
        max_sweeps: int = 100, time_limit: float | None = None,
        prune: bool = True) -> MCIResult:
    r"""Constraint propagation with minimal conservative intervals, Algorithm 2 (MCI).

    ``D <- U, s <- 1, D_old <- ∅``; while ``s < T`` and ``D ≠ D_old``: ``D_old <- D``; for each
    ``C``: ``D(v) <- I_v(D ∩ C)`` for every variable and ``D <- D(v_1) x ... x D(v_k)`` (printed
    ``D(v_n)``), i.e. ``D <- d_minc(D, C)`` (:meth:`Constraint.propagate_box`); ``s <- s + 1``.
    On a union ``D`` every box is propagated (the extension of §3.4.1); union constraints keep
    their pieces (3.28). An empty result means the net is inconsistent (Satz 3.3.1, 2.).

    Parameters
    ----------
    net
        The net; its order is the order within a sweep.
    domain
        ``U`` (or any start restriction) as a :class:`BoxUnion`.
    max_sweeps
        The thesis' time limit ``T`` as a sweep counter: at most ``max_sweeps`` sweeps
        (``s < T`` with ``T = max_sweeps + 1``).
    time_limit
        Optional wall-clock limit in seconds, checked after every sweep.
    prune
        Remove boxes contained in others after each constraint (:func:`simplify`), so that a
        set-level fixed point also shows as ``D = D_old`` (compared as representations).

    Returns
    -------
    MCIResult
        ``(D, sweeps)``; ``.converged`` is True iff the loop stopped at ``D = D_old``.
    """
    net = _as_net(net)
    domain = _check_box("domain", domain, net.k)
    max_sweeps = _int_arg("max_sweeps", max_sweeps, 1)
    if time_limit is not None:
        time_limit = v.positive_scalar("time_limit", time_limit)
    start = time.perf_counter()
    D = domain
    D_old = BoxUnion.empty(net.k)
    s = 1
    T = max_sweeps + 1
    while s < T and D != D_old:
        D_old = D
        for c in net:
            D = c.propagate_box(D)
            if prune:
                D = simplify(D)
        s += 1
        if D.is_empty:
            return MCIResult(D, s - 1, True)
        if time_limit is not None and time.perf_counter() - start >= time_limit:
            break
    return MCIResult(D, s - 1, D == D_old)


# ====================================================================== checks, Defs. 3.3.2/3.3.3


def is_locally_consistent(D: BoxUnion, C: Constraint, *, samples: int = 33,
                          slice_samples: int = 257, tol: float | None = None) -> bool:
    r"""Numerical check of Def. 3.3.2 (1.) for a single box ``D``: is every value of every
    variable in ``D`` completable to a point of ``D ∩ C``?

    For each axis ``i`` and each of ``samples`` equally spaced values ``x_i = t`` in ``D``'s range
    (ends included) the slice ``D ∩ {x_i = t}`` is covered by a grid of ``slice_samples`` nodes
    per remaining axis; the value counts as completable if some node has ``d(node, C) <= tol``.

    Approximation: only finitely many values are tested; with the default ``tol`` (the covering
    radius of the slice grid, plus rounding) a truly completable value always passes, while a
    value whose slice misses ``C`` by less than ``tol`` passes too (one-sided).
    """
    if not isinstance(C, Constraint):
        raise ValueError(f"C must be a Constraint, got {type(C).__name__}")
    D = _check_box("D", D, C.k)
    if D.n != 1:
        raise ValueError(f"D must be a single box (n = 1), got n = {D.n}")
    if not D.is_bounded:
        raise ValueError("D must be bounded")
    samples = _int_arg("samples", samples, 1)
    slice_samples = _int_arg("slice_samples", slice_samples, 1)
    lo, hi = D.lower[0], D.upper[0]
    k = C.k
    w = hi - lo
    scale = float(np.abs(np.concatenate((lo, hi))).max()) + 1.0
    for i in range(k):
        others = [j for j in range(k) if j != i]
        counts = [slice_samples if w[j] > 0 else 1 for j in others]
        if float(np.prod(np.array(counts, dtype=float))) * samples > MAX_SAMPLES:
            raise ValueError("samples * slice_samples^(k-1) exceeds MAX_SAMPLES; use fewer")
        hs = np.array([w[j] / (c - 1) if c > 1 else 0.0 for j, c in zip(others, counts)])
        t_tol = 0.5 * float(np.linalg.norm(hs)) + 1e-9 * scale if tol is None else \
            v.positive_scalar("tol", tol, allow_zero=True)
        values = np.linspace(lo[i], hi[i], samples) if w[i] > 0 else np.array([lo[i]])
        if others:
            sl = _grid_nodes(lo[others], hi[others], counts)               # (s, k-1)
        else:
            sl = np.empty((1, 0))
        pts = np.empty((values.size, sl.shape[0], k))
        pts[:, :, i] = values[:, None]
        if others:
            pts[:, :, others] = sl[None]
        d = C._distance_raw(pts.reshape(-1, k)).reshape(values.size, sl.shape[0])
        if not np.all(d.min(axis=1) <= t_tol):
            return False
    return True


def is_conservative(propagate: Propagate, D: BoxUnion, C: Constraint, points: ArrayLike, *,
                    tol: float = 0.0) -> bool:
    r"""Check Def. 3.3.3, ``D ∩ C ⊆ d(D, C)``, on the given points: every point that lies in
    ``D`` and in ``C`` (``C.contains(p, tol=tol)``) must lie in ``propagate(D, C)``."""
    if not callable(propagate):
        raise ValueError(f"propagate must be callable, got {type(propagate).__name__}")
    if not isinstance(C, Constraint):
        raise ValueError(f"C must be a Constraint, got {type(C).__name__}")
    D = _check_box("D", D, C.k)
    pts, _ = _points("points", points, C.k)
    tol = v.positive_scalar("tol", tol, allow_zero=True)
    sel = pts[np.asarray(D.contains(pts), dtype=bool) & C._contains_raw(pts, tol)]
    if len(sel) == 0:
        return True
    res = propagate(D, C)
    if not isinstance(res, BoxUnion):
        raise ValueError(f"propagate must return a BoxUnion, got {type(res).__name__}")
    return bool(np.all(res.contains(sel)))


# ====================================================================== the example (3.21)-(3.24)


def example_nonconvergent() -> tuple[HyperplaneConstraint, HyperplaneConstraint]:
    r"""The constraints of (3.21)/(3.22) on ``U = [0, 1]^2``:
    ``C_1 = {[a, b] | a = b}`` and ``C_2 = {[a, b] | a = 2 b}``.

    Both are lines through the origin (``HyperplaneConstraint`` with normals ``(1, -1)`` and
    ``(1, -2)``, offset 0, cut to ``U``) with exact ``d_minc``: for a box ``[0, x] x [0, y]``,
    ``d_minc(., C_1) = [0, min(x, y)]^2`` and ``d_minc(., C_2) = [0, min(x, 2y)] x [0, min(y,
    x/2)]``. From ``D_0 = [0, 1]^2`` the interval propagation gives ``D_1 = [0, 1] x [0, 0.5]``
    (3.23), ``D_2 = [0, 0.5]^2`` (3.24), ...: every step halves one width, the only solution
    ``[0, 0]`` is kept, and no finite step reaches the fixed point ``{[0, 0]}``.

    Returns
    -------
    (C_1, C_2)
    """
    u = np.array([[0.0, 1.0], [0.0, 1.0]])
    return (HyperplaneConstraint([1.0, -1.0], 0.0, bounds=u),
            HyperplaneConstraint([1.0, -2.0], 0.0, bounds=u))
