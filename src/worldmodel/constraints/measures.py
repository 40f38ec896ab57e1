r"""Quality measures of constraints (thesis §3.2): distances between sets (3.5)/(3.6), the
inconsistency measure IK (3.11)/(3.12), the ambiguity Amb (3.14) and samples of P_C(s) (3.10)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from worldmodel.core import validation as v
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.constraints._common import (
    Array, MAX_SAMPLES, _CHUNK, _box_bounds, _grid_nodes, _pairwise_box_gap, _points, _rownorm,
)
from worldmodel.constraints.sets import (
    Constraint, ConstraintNet, HalfPlaneConstraint, PointConstraint, RingConstraint,
    SegmentConstraint, UnionConstraint, as_net, net_bounds,
)


__all__ = [
    "set_distance", "hausdorff", "inconsistency", "is_consistent", "IKResult", "ambiguity",
    "solution_sample",
]

# ====================================================================== distances between sets


def _spacing_for(c: Constraint, samples: int, bounds: Any) -> float:
    lo, hi = c.sample_region(bounds)
    w = np.maximum(hi - lo, 0.0)
    diag = float(np.linalg.norm(w))
    if diag == 0:
        return 1.0
    return diag / samples ** (1.0 / c.k)


def _annulus_params(c: Constraint) -> tuple[Array, float, float] | None:
    if isinstance(c, RingConstraint):
        return c.centre, c.r_in, c.r_out
    if isinstance(c, PointConstraint) and c.k == 2:
        return c.p, 0.0, 0.0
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
    ends = min(s2.distance_unchecked(np.stack((a1, b1))).min(),
               s1.distance_unchecked(np.stack((a2, b2))).min())
    return min(best, float(ends))


def _exact_set_distance(c: Constraint, d: Constraint) -> float | None:
    """Closed forms of (3.5) where available, else None."""
    for x, y in ((c, d), (d, c)):
        if isinstance(x, PointConstraint):
            return float(y.distance_unchecked(x.p[None])[0])
    ac, ad = _annulus_params(c), _annulus_params(d)
    if ac is not None and ad is not None:
        (c1, a1, b1), (c2, a2, b2) = ac, ad
        dist = float(np.hypot(*(c1 - c2)))
        return max(0.0, dist - b1 - b2, a1 - dist - b2, a2 - dist - b1)
    for x, y in ((c, d), (d, c)):
        if isinstance(x, RingConstraint) and x.r_in == 0:       # a disc against anything
            return max(0.0, float(y.distance_unchecked(x.centre[None])[0]) - x.r_out)
    if isinstance(c, UnionConstraint) and isinstance(d, UnionConstraint):
        return float(_pairwise_box_gap(c.boxes.lower, c.boxes.upper, d.boxes.lower,
                                        d.boxes.upper).min())
    if isinstance(c, SegmentConstraint) and isinstance(d, SegmentConstraint):
        return _seg_seg_distance(c.a, c.b, d.a, d.b)
    for x, y in ((c, d), (d, c)):
        if isinstance(x, HalfPlaneConstraint):
            m = y.min_linear(x.normal)
            if m is not None:
                return max(0.0, m - x.offset) / float(np.linalg.norm(x.normal))
            if isinstance(y, HalfPlaneConstraint):      # not anti-parallel: they intersect
                return 0.0
    return None


#: the largest number of random starts of :func:`inconsistency` (each is a local search)
MAX_STARTS = 10_000


def _check_pair(c: Any, d: Any) -> None:
    v.instance("C", c, Constraint)
    v.instance("D", d, Constraint)
    if c.k != d.k:
        raise ValueError(f"dimension mismatch: C has k = {c.k}, D has k = {d.k}")


@v.returns_finite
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
    C, D : Constraint
        The two sets, of the same dimension k.
    samples : int, default 4096
        Target number of samples per set (sets the spacing from the set's bounding box),
        ``1 <= samples <= MAX_SAMPLES``.
    spacing : float, optional
        Explicit sample spacing ``> 0`` (overrides ``samples``).
    bounds : BoxUnion or array_like, shape (k, 2), optional
        Restricts unbounded sets (half-spaces, lines) for the numerical path.
    method : {"auto", "numeric"}, default "auto"
        ``"auto"`` or ``"numeric"``.

    Returns
    -------
    float
        ``d(C, D) >= 0`` (exact, or the numerical upper bound).

    Raises
    ------
    ValueError
        Naming ``C`` or ``D`` (not a Constraint, or the dimensions differ), ``method``,
        ``samples`` (not an integer in ``[1, MAX_SAMPLES]``), ``spacing`` (not ``> 0``) or
        ``bounds`` (invalid, or missing for an unbounded set on the numerical path); if no
        samples of C or D lie inside ``bounds``; if the result is not finite.
    """
    _check_pair(C, D)
    v.choice("method", method, ("auto", "numeric"))
    samples = v.integer("samples", samples, minimum=1, maximum=MAX_SAMPLES)
    if spacing is not None:
        v.positive_scalar("spacing", spacing)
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
        best = min(best, float(D.distance_unchecked(sc).min()))
    if len(sd):
        best = min(best, float(C.distance_unchecked(sd).min()))
    if not math.isfinite(best):
        raise ValueError("set_distance: no samples of C or D inside bounds")
    return best


def _as_sampled(name: str, x: Any, k: int | None, h: float | None, samples: int, bounds: Any
                ) -> tuple[Array, Callable[[Array], Array], int]:
    """Samples of ``x`` and a function giving the exact distance to ``x``."""
    if isinstance(x, Constraint):
        hh = h if h is not None else _spacing_for(x, samples, bounds)
        return x.sample(hh, bounds), x.distance_unchecked, x.k
    pts = v.finite_array(name, x, ndim=(2,))
    if pts.shape[0] == 0:
        raise ValueError(f"{name} must contain at least one point")
    if k is not None and pts.shape[1] != k:
        raise ValueError(f"{name} must have k = {k} columns, got shape {pts.shape}")
    return pts, (lambda q: _min_dist_to_points(q, pts)), pts.shape[1]


@v.returns_finite
def hausdorff(C: Constraint | ArrayLike, D: Constraint | ArrayLike, *, samples: int = 4096,
              spacing: float | None = None, bounds: Any = None, method: str = "auto") -> float:
    r"""Hausdorff distance (3.6) of two sets or point sets.

    Hausdorff distance (3.6)
    ``d_H(C, D) = max{sup_{c ∈ C} d(c, D), sup_{d ∈ D} d(d, C)}``.

    ``C`` and ``D`` are constraints or finite point sets (``(m, k)`` arrays).

    Exact for two discs (``|c1 - c2| + |r1 - r2|``), two single boxes (``sup_{c ∈ B1} d(c, B2)
    = |max(a2 - a1, b1 - b2, 0)|``, the per-axis excesses combined Euclidean-wise) and two
    points. Otherwise
    **numeric**: the sup runs over samples of each set (:meth:`Constraint.sample`, or the given
    points) while the inner inf uses the exact distance to the other set; the result is a lower
    bound that misses the true value by at most the covering radius of the samples (``d(., D)`` is
    1-Lipschitz). For finite point sets it is exact.

    Parameters
    ----------
    C, D : Constraint or array_like, shape (m, k)
        The two sets: constraints, or finite non-empty point sets, of the same dimension k.
    samples : int, default 4096
        Target number of samples per constraint (sets the spacing from its bounding box),
        ``1 <= samples <= MAX_SAMPLES``.
    spacing : float, optional
        Explicit sample spacing ``> 0`` (overrides ``samples``).
    bounds : BoxUnion or array_like, shape (k, 2), optional
        Restricts unbounded constraints (half-spaces, lines) for the numerical path.
    method : {"auto", "numeric"}, default "auto"
        ``"auto"`` (closed forms where available) or ``"numeric"``.

    Returns
    -------
    float
        ``d_H(C, D) >= 0`` (exact, or the numerical lower bound).

    Raises
    ------
    ValueError
        Naming ``C`` or ``D`` (neither a Constraint nor a finite non-empty ``(m, k)`` array, or
        the dimensions differ), ``method``, ``samples``, ``spacing`` or ``bounds``; if no
        samples of C or D lie inside ``bounds``; if the result is not finite.
    """
    v.choice("method", method, ("auto", "numeric"))
    samples = v.integer("samples", samples, minimum=1, maximum=MAX_SAMPLES)
    h = v.positive_scalar("spacing", spacing) if spacing is not None else None
    if isinstance(C, Constraint) and isinstance(D, Constraint):
        _check_pair(C, D)
        if method == "auto":
            if (isinstance(C, RingConstraint) and isinstance(D, RingConstraint)
                    and C.r_in == 0 and D.r_in == 0):
                return float(np.hypot(*(C.centre - D.centre))) + abs(C.r_out - D.r_out)
            if (isinstance(C, UnionConstraint) and isinstance(D, UnionConstraint)
                    and C.boxes.n == 1 and D.boxes.n == 1 and C.is_bounded and D.is_bounded):
                # sup over box 1 of d(., box 2) separates per axis: max(l2 - l1, u1 - u2, 0)
                l1, u1 = C.boxes.lower[0], C.boxes.upper[0]
                l2, u2 = D.boxes.lower[0], D.boxes.upper[0]
                one = np.maximum(np.maximum(l2 - l1, u1 - u2), 0.0)
                two = np.maximum(np.maximum(l1 - l2, u2 - u1), 0.0)
                return float(max(np.linalg.norm(one), np.linalg.norm(two)))
            if isinstance(C, PointConstraint) and isinstance(D, PointConstraint):
                return float(_rownorm((C.p - D.p)[None])[0])
    sc, dist_c, kc = _as_sampled("C", C, None, h, samples, bounds)
    if isinstance(D, Constraint) and D.k != kc:
        raise ValueError(f"dimension mismatch: C has k = {kc}, D has k = {D.k}")
    sd, dist_d, _ = _as_sampled("D", D, kc, h, samples, bounds)
    if len(sc) == 0 or len(sd) == 0:
        raise ValueError("hausdorff: no samples of C or D inside bounds")
    return float(max(dist_d(sc).max(), dist_c(sd).max()))


# ====================================================================== inconsistency IK


class IKResult(NamedTuple):
    """Result of :func:`inconsistency`: ``IK(C)`` and a point ``p`` with ``d^(p, C) = IK``.

    Parameters
    ----------
    value : float
        The inconsistency ``IK(C) >= 0``.
    point : numpy.ndarray, shape (k,)
        An arg-min ``p`` of ``d^(p, C)``.
    """

    value: float
    point: Array




@v.returns_finite
def inconsistency(net: ConstraintNet | Sequence[Constraint], bounds: Any = None, *,
                  rng: np.random.Generator, starts: int = 4, grid: int | None = None,
                  x0: ArrayLike | None = None, xatol: float | None = None) -> IKResult:
    r"""Inconsistency measure ``IK(C) = min{s | P_C(s) ≠ ∅}`` (3.11), Def. 3.2.2.

    Inconsistency measure ``IK(C) = min{s | P_C(s) ≠ ∅}`` (3.11), Def. 3.2.2, computed by
    Corollary 3.2.2 as ``IK(C) = min_p sum_i d(p, C_i)`` (3.12).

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
    net : ConstraintNet or sequence of Constraint
        The constraint net.
    bounds : BoxUnion or array_like, shape (k, 2), optional
        Search box (one-box :class:`BoxUnion` -- its hull for unions -- or ``(k, 2)`` array).
        Default: the hull of the constraints' bounding boxes; for bounded constraints the
        minimiser lies in the convex hull of ``⋃ C_i`` (projecting onto it shortens every
        distance), so this loses nothing. Required if a constraint is unbounded.
    rng : numpy.random.Generator
        ``numpy.random.Generator`` for the random starts.
    starts : int, default 4
        Number of random starts (>= 0, at most ``MAX_STARTS``).
    grid : int, optional
        Grid nodes per axis (0 disables the seed); default about 4096 nodes in total, at least
        3 per axis; ``grid^k`` must not exceed ``MAX_SAMPLES``.
    x0 : array_like, shape (k,) or (s, k), optional
        Optional extra start(s), ``(k,)`` or ``(s, k)``; finite.
    xatol : float, optional
        Absolute tolerance ``> 0`` of the minimiser in ``p``; default ``1e-10`` times the box
        size.

    Returns
    -------
    IKResult
        ``(value, point)``: ``IK(C)`` and an arg-min ``p`` (``p ∈ P_C(IK(C))``).

    Raises
    ------
    ValueError
        Naming ``net`` (not a net or a list of constraints), ``rng`` (not a Generator),
        ``starts``, ``grid`` (out of range, or ``grid^k > MAX_SAMPLES``), ``x0`` (not finite
        or the wrong shape), ``xatol`` (not ``> 0``) or ``bounds`` (invalid, or missing for an
        unbounded constraint); if there is no start (``grid = 0``, ``starts = 0``, no ``x0``);
        if the result is not finite.
    """
    net = as_net(net)
    rng = v.generator("rng", rng)
    starts = v.integer("starts", starts, minimum=0, maximum=MAX_STARTS)
    k = net.k
    lo, hi = net_bounds(net, bounds)
    w = hi - lo
    size = float(w.max()) if w.max() > 0 else 1.0
    if grid is None:
        grid = max(3, int(round(4096 ** (1.0 / k))))
    grid = v.integer("grid", grid, minimum=0, maximum=MAX_SAMPLES)
    if grid ** k > MAX_SAMPLES:
        raise ValueError(f"grid = {grid} gives {grid}^{k} nodes, more than MAX_SAMPLES = "
                         f"{MAX_SAMPLES}")
    extra = np.empty((0, k)) if x0 is None else np.atleast_2d(_points("x0", x0, k)[0])
    if grid == 0 and starts == 0 and len(extra) == 0:
        raise ValueError("no start: grid = 0, starts = 0 and no x0")
    xatol = 1e-10 * size if xatol is None else v.positive_scalar("xatol", xatol)
    fatol = 1e-3 * xatol

    def f(x: Array) -> float:
        return float(net.distance_unchecked(x[None, :])[0])

    begin: list[Array] = []
    best_x, best_v = None, math.inf
    h = w / max(grid - 1, 1) if grid else w / 8.0
    h = np.where(h > 0, h, size * 1e-3)
    if grid:
        counts = [grid if w[j] > 0 else 1 for j in range(k)]
        nodes = _grid_nodes(lo, hi, counts)
        vals = net.distance_unchecked(nodes)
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


@v.returns_finite
def is_consistent(net: ConstraintNet | Sequence[Constraint], bounds: Any = None, *,
                  rng: np.random.Generator, tol: float = 1e-9) -> bool:
    r"""Consistency by Corollary 3.2.1: is ``IK(C) = 0``?

    Consistency by Corollary 3.2.1: ``C`` is consistent iff ``P_C(0) ≠ ∅``, i.e. iff
    ``IK(C) = 0`` -- computed as ``IK(C) <= tol`` with :func:`inconsistency`, whose random
    restarts draw from ``rng``.

    Parameters
    ----------
    net : ConstraintNet or sequence of Constraint
        A :class:`~worldmodel.constraints.sets.ConstraintNet` (or a list of constraints).
    bounds : BoxUnion or array_like, shape (k, 2), optional
        Where to look for solutions, as for :func:`inconsistency` (needed if a constraint is
        unbounded).
    rng : numpy.random.Generator
        The :class:`numpy.random.Generator` of the restarts.
    tol : float, default 1e-9
        How small ``IK`` must be to count as zero (>= 0).

    Returns
    -------
    bool
        True if the net has a solution (up to ``tol``).

    Raises
    ------
    ValueError
        Naming ``tol`` (not finite or negative); from :func:`inconsistency` for ``net``,
        ``bounds`` and ``rng``.
    """
    tol = v.positive_scalar("tol", tol, allow_zero=True)
    return inconsistency(net, bounds, rng=rng).value <= tol


def ambiguity(P: ArrayLike | BoxUnion, *, hull_threshold: int = 3000) -> float:
    r"""Ambiguity ``Amb(P) = max{d(p, p') | p, p' ∈ P}`` (3.14), Def. 3.2.3; ``Amb(∅) = -1``.

    Parameters
    ----------
    P : array_like, shape (m, k), or BoxUnion
        A finite sample ``(m, k)`` of a set (``m = 0`` is the empty set) or a :class:`BoxUnion`
        (then :meth:`BoxUnion.diameter`, exact).
    hull_threshold : int, default 3000
        An integer ``>= 1``. For more points than this in 2-D/3-D the diameter is taken over the convex-hull
        vertices only (``scipy.spatial.ConvexHull``; the farthest pair is always a pair of hull
        vertices); otherwise all ``m^2`` pairs are compared, vectorised in chunks.

    Returns
    -------
    float
        ``-1`` for the empty set, ``0`` iff ``P`` is a single point, else the diameter.

    Raises
    ------
    ValueError
        Naming ``P`` (not finite, or not an ``(m, k)`` array) or ``hull_threshold`` (not an
        integer ``>= 1``).
    """
    hull_threshold = v.integer("hull_threshold", hull_threshold, minimum=1)
    if isinstance(P, BoxUnion):
        return float(P.diameter())
    pts = v.finite_array("P", P, ndim=(1, 2))
    if pts.size == 0:
        return -1.0
    if pts.ndim == 1:
        raise ValueError(f"P must be an (m, k) array of points, got shape {pts.shape}")
    if pts.shape[0] == 0:
        return -1.0
    return _diameter(pts, hull_threshold)


@v.returns_finite
def solution_sample(net: ConstraintNet | Sequence[Constraint], s: float, bounds: Any, n: int,
                    rng: np.random.Generator, *, method: str = "grid", tol: float = 0.0) -> Array:
    r"""A finite sample of ``P_C(s) = {p | d^(p, C) <= s}`` (3.10) inside ``bounds``.

    ``s = 0`` samples the solution set ``⋂ C`` (Corollary 3.2.1); ``s = IK(C)`` the best estimate
    ``P_C(IK(C))`` of §3.2.3, whose ambiguity figure 3.3 plots. ``P_C(IK)`` often has no
    interior (e.g. the segment (3.13)), so a grid rarely hits it: use ``tol > 0`` to sample
    ``P_C(s + tol)`` instead.

    Parameters
    ----------
    net : ConstraintNet or sequence of Constraint
        The constraint net ``C``.
    s : float
        Finite level ``s`` of ``P_C(s)``.
    bounds : BoxUnion or array_like, shape (k, 2)
        A :class:`BoxUnion` (points must lie in the union) or a ``(k, 2)`` array; finite,
        non-empty.
    n : int
        About ``n`` candidate points (``1 <= n <= MAX_SAMPLES``): a regular grid of
        ``ceil(n^(1/k))`` nodes (at least 2) per axis over the bounding box (faces included;
        deterministic, so the samples for ``s <= s'`` are nested) with ``method="grid"``, or
        ``n`` uniform points drawn with ``rng`` with ``method="random"``.
    rng : numpy.random.Generator
        The generator of ``method="random"`` (required, also for ``"grid"``).
    method : {"grid", "random"}, default "grid"
        How the candidates are placed.
    tol : float, default 0.0
        Widening ``>= 0``: the candidates in ``P_C(s + tol)`` are kept.

    Returns
    -------
    numpy.ndarray, shape (m, k)
        The candidates in ``P_C(s + tol)`` (``m = 0`` if none).

    Raises
    ------
    ValueError
        Naming ``net``, ``s`` (not finite), ``tol`` (not finite or negative), ``n`` (not an
        integer in ``[1, MAX_SAMPLES]``), ``rng`` (not a Generator), ``method`` or ``bounds``
        (invalid, empty, of the wrong dimension, or unbounded).
    """
    net = as_net(net)
    s = v.finite_scalar("s", s)
    tol = v.positive_scalar("tol", tol, allow_zero=True)
    n = v.integer("n", n, minimum=1, maximum=MAX_SAMPLES)
    rng = v.generator("rng", rng)
    v.choice("method", method, ("grid", "random"))
    lo, hi = _box_bounds("bounds", bounds, net.k)
    if method == "grid":
        g = max(2, int(math.ceil(n ** (1.0 / net.k) - 1e-9)))
        pts = _grid_nodes(lo, hi, [g if hi[j] > lo[j] else 1 for j in range(net.k)])
    else:
        pts = rng.uniform(lo, hi, size=(n, net.k))
    if isinstance(bounds, BoxUnion) and bounds.n > 1:
        pts = pts[np.asarray(bounds.contains(pts), dtype=bool)]
    return pts[net.distance_unchecked(pts) <= s + tol]
