r"""Propagation (thesis §3.3-§3.4): BSCP (Algorithm 1, Def. 3.3.1) with its selection,
propagation and stop functions, MCI (Algorithm 2), the checks of Defs. 3.3.2/3.3.3 and the
non-convergence example (3.21)-(3.24)."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from worldmodel.core import validation as v
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.constraints._common import (
    MAX_SAMPLES, _CHUNK, _check_box, _grid_nodes, _points,
)
from worldmodel.constraints.sets import (
    Constraint, ConstraintNet, HyperplaneConstraint, PointConstraint, UnionConstraint, as_net,
)


__all__ = [
    "bscp", "select_round_robin", "select_random", "propagate_intersection", "propagate_minc",
    "propagate_soft", "stop_after", "stop_when_unchanged", "stop_when_stationary", "mci",
    "MCIResult", "simplify", "is_locally_consistent", "is_conservative",
    "example_nonconvergent",
]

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
    D0 : BoxUnion or object
        Initial restriction (usually a :class:`BoxUnion`, e.g. ``BoxUnion.universe``).
    net : ConstraintNet or sequence of Constraint
        The constraint net ``C``.
    select : callable
        ``c(i, net) -> Constraint``: the constraint of step ``i = 1, 2, ...`` (e.g.
        :func:`select_round_robin`, :func:`select_random`).
    propagate : callable
        ``d(D, C) -> D'`` with ``d(D, C) ⊆ D`` (e.g. :func:`propagate_minc`,
        :func:`propagate_intersection`).
    stop : callable
        ``t(i, history) -> bool`` after step ``i``; ``history = [D_0, ..., D_i]`` (the thesis'
        ``t`` depends on ``i`` only, and suggests watching the changes of ``D_i``; e.g.
        :func:`stop_after`, :func:`stop_when_unchanged`).
    max_steps : int, default 10000
        Safety bound: at most this many steps even if ``stop`` never fires (the sequence need
        not converge, (3.21)-(3.24)); ``1 <= max_steps <= MAX_SAMPLES``.

    Returns
    -------
    list
        The sequence ``[D_0, D_1, ..., D_i]``.

    Raises
    ------
    ValueError
        Naming ``net`` (not a net or a list of constraints), ``select``, ``propagate`` or
        ``stop`` (not callable), ``max_steps`` (out of range), or ``D0`` if the first
        propagation refuses it with a ValueError; ValueErrors of the later steps pass through.
    """
    net = as_net(net)
    for name, fn in (("select", select), ("propagate", propagate), ("stop", stop)):
        v.function(name, fn)
    max_steps = v.integer("max_steps", max_steps, minimum=1, maximum=MAX_SAMPLES)
    history = [D0]
    i = 1
    while True:
        c = select(i, net)
        if i == 1:
            try:
                history.append(propagate(D0, c))
            except ValueError as exc:
                raise ValueError(f"D0 = {v.show(D0)} is refused by propagate: {exc}") from None
        else:
            history.append(propagate(history[-1], c))
        if stop(i, history) or i >= max_steps:
            return history
        i += 1


def select_round_robin(i: int, net: ConstraintNet) -> Constraint:
    """``c(i) = C_{((i - 1) mod n) + 1}``: the constraints in turn, starting with the first.

    Parameters
    ----------
    i : int
        The step ``i = 1, 2, ...`` (not checked).
    net : ConstraintNet
        The net of ``n`` constraints (not checked).

    Returns
    -------
    Constraint
        The constraint of step ``i``.
    """
    return net[(i - 1) % len(net)]


def select_random(rng: np.random.Generator) -> Select:
    """``c(i)`` drawn uniformly from the net with ``rng`` (independently in every step).

    Parameters
    ----------
    rng : numpy.random.Generator
        The generator of the draws.

    Returns
    -------
    callable
        The selection function ``select(i, net) -> Constraint`` for :func:`bscp`.

    Raises
    ------
    ValueError
        Naming ``rng`` if it is not a Generator.
    """
    rng = v.generator("rng", rng)

    def select(i: int, net: ConstraintNet) -> Constraint:
        return net[int(rng.integers(len(net)))]

    return select


def _box_representation(C: Constraint) -> BoxUnion | None:
    if isinstance(C, UnionConstraint):
        return C.boxes
    if isinstance(C, PointConstraint):
        return BoxUnion(np.stack((C.p, C.p), -1)[None])
    return None


def propagate_intersection(D: BoxUnion, C: Constraint) -> BoxUnion:
    r"""``d(D, C) = D ∩ C`` -- the exact intersection (3.28).

    ``d(D, C) = D ∩ C`` -- the exact intersection (3.28), for constraints that are unions of
    boxes (:class:`UnionConstraint`, :class:`BoxConstraint`) or points; Corollary 3.3.1.

    Other constraints have no exact box representation: use :func:`propagate_minc`.

    Parameters
    ----------
    D : BoxUnion
        The restriction, of the dimension of ``C``.
    C : Constraint
        A :class:`UnionConstraint` (or :class:`BoxConstraint`) or :class:`PointConstraint`.

    Returns
    -------
    BoxUnion
        ``D ∩ C`` (the pairwise intersections of the boxes, row-major).

    Raises
    ------
    ValueError
        Naming ``C`` (not a Constraint) or ``D`` (not a BoxUnion of that dimension); if ``C``
        is neither a union of boxes nor a point.
    """
    v.instance("C", C, Constraint)
    D = _check_box("D", D, C.k)
    rep = _box_representation(C)
    if rep is None:
        raise ValueError(f"propagate_intersection needs a union-of-boxes or point constraint, got "
                         f"{type(C).__name__}; use propagate_minc")
    return D.intersect(rep)


def propagate_minc(D: BoxUnion, C: Constraint) -> BoxUnion:
    r"""``d(D, C) = d_minc(D, C)`` (Def. 3.4.1), i.e. :meth:`Constraint.propagate_box`.

    ``d(D, C) = d_minc(D, C)`` (Def. 3.4.1), i.e. :meth:`Constraint.propagate_box`: per box
    of ``D`` the product of the projection intervals of ``D ∩ C`` (Theorem 3.4.1); conservative.

    Parameters
    ----------
    D : BoxUnion
        The restriction, of the dimension of ``C`` (may be unbounded).
    C : Constraint
        Any constraint.

    Returns
    -------
    BoxUnion
        ``C.propagate_box(D)``.

    Raises
    ------
    ValueError
        Naming ``C`` (not a Constraint) or ``D`` (not a BoxUnion of that dimension).
    """
    v.instance("C", C, Constraint)
    return C.propagate_box(_check_box("D", D, C.k))


def propagate_soft(lam: float) -> Propagate:
    r"""The soft cut ``d_lambda(D, C)`` (3.30)/(3.32) as a propagation function.

    The soft cut ``d_lambda(D, C) = D (1 - lambda) + C lambda`` (3.30)/(3.32) as a propagation
    function, for union-of-boxes (and point) constraints, distributive over unions (3.33).

    Conservative (3.31): ``D ∩ C ⊆ d_lambda(D, C)``; it never becomes empty, but it is *not*
    contracting (``d_lambda(D, C) ⊄ D`` in general), so it is a relaxed variant of the BSCP
    propagation functions.

    Parameters
    ----------
    lam : float
        The weight ``lambda`` in [0, 1].

    Returns
    -------
    callable
        ``propagate(D, C) -> BoxUnion``, the soft cut :meth:`BoxUnion.soft_cut` of ``D`` with
        the boxes of ``C``; it raises ValueError naming ``C`` or ``D`` for wrong arguments and
        for a constraint that is neither a union of boxes nor a point.

    Raises
    ------
    ValueError
        Naming ``lam`` if it is not in [0, 1].
    """
    lam = v.in_range("lam", lam, 0.0, 1.0)

    def propagate(D: BoxUnion, C: Constraint) -> BoxUnion:
        v.instance("C", C, Constraint)
        D = _check_box("D", D, C.k)
        rep = _box_representation(C)
        if rep is None:
            raise ValueError(f"propagate_soft needs a union-of-boxes or point constraint, got "
                             f"{type(C).__name__}")
        return D.soft_cut(rep, lam)

    return propagate


def stop_after(n: int) -> Stop:
    """``t(i) = (i >= n)``: exactly ``n`` steps.

    Parameters
    ----------
    n : int
        Number of steps, ``1 <= n <= MAX_SAMPLES``.

    Returns
    -------
    callable
        The stop function ``stop(i, history) -> bool`` for :func:`bscp`.

    Raises
    ------
    ValueError
        Naming ``n`` if it is not an integer in ``[1, MAX_SAMPLES]``.
    """
    n = v.integer("n", n, minimum=1, maximum=MAX_SAMPLES)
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

    Parameters
    ----------
    i : int
        The step just done (unused).
    history : list
        The sequence ``[D_0, ..., D_i]``.

    Returns
    -------
    bool
        True if the history has at least two entries and the last two are equal.
    """
    return len(history) >= 2 and _same(history[-1], history[-2])


def stop_when_stationary(steps: int) -> Stop:
    """Stop when the last ``steps`` steps changed nothing (``D_i = ... = D_{i-steps}``).

    Parameters
    ----------
    steps : int
        Number of unchanged steps, ``1 <= steps <= MAX_SAMPLES``.

    Returns
    -------
    callable
        The stop function ``stop(i, history) -> bool`` for :func:`bscp`.

    Raises
    ------
    ValueError
        Naming ``steps`` if it is not an integer in ``[1, MAX_SAMPLES]``.
    """
    steps = v.integer("steps", steps, minimum=1, maximum=MAX_SAMPLES)

    def stop(i: int, history: list) -> bool:
        if len(history) < steps + 1:
            return False
        last = history[-1]
        return all(_same(last, d) for d in history[-steps - 1:-1])

    return stop


# ====================================================================== MCI, Algorithm 2


def simplify(D: BoxUnion) -> BoxUnion:
    """Drop boxes of a union that are contained in another box.

    Drop boxes of a union that are contained in another box (and exact duplicates but the
    first); the point set is unchanged, the order of the kept boxes too. O(n^2 k).

    Parameters
    ----------
    D : BoxUnion
        The union to simplify.

    Returns
    -------
    BoxUnion
        The kept boxes (``D`` itself if none is dropped).

    Raises
    ------
    ValueError
        Naming ``D`` if it is not a BoxUnion.
    """
    v.instance("D", D, BoxUnion)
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
    """``(box, sweeps)`` of :func:`mci` (unpacks as a pair).

    ``converged`` says whether the loop ended at a fixed point ``D = D_old`` rather than at a
    limit.

    Parameters
    ----------
    box : BoxUnion
        The final restriction ``D``.
    sweeps : int
        The number of sweeps done.
    converged : bool
        Whether the loop ended at ``D = D_old`` (or at an empty ``D``).
    """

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
    their pieces (3.28). An empty result means the net is inconsistent (Theorem 3.3.1, 2.).

    Parameters
    ----------
    net : ConstraintNet or sequence of Constraint
        The net; its order is the order within a sweep.
    domain : BoxUnion
        ``U`` (or any start restriction) as a :class:`BoxUnion`, of the net's dimension.
    max_sweeps : int, default 100
        The thesis' time limit ``T`` as a sweep counter: at most ``max_sweeps`` sweeps
        (``s < T`` with ``T = max_sweeps + 1``); ``1 <= max_sweeps <= MAX_SAMPLES``.
    time_limit : float, optional
        Optional wall-clock limit in seconds (``> 0``), checked after every sweep.
    prune : bool, default True
        Remove boxes contained in others after each constraint (:func:`simplify`), so that a
        set-level fixed point also shows as ``D = D_old`` (compared as representations).

    Returns
    -------
    MCIResult
        ``(D, sweeps)``; ``.converged`` is True iff the loop stopped at ``D = D_old`` (also
        True when ``D`` became empty).

    Raises
    ------
    ValueError
        Naming ``net`` (not a net or a list of constraints), ``domain`` (not a BoxUnion of the
        net's dimension), ``max_sweeps`` (out of range), ``time_limit`` (not ``> 0``) or
        ``prune`` (not True or False).
    """
    net = as_net(net)
    domain = _check_box("domain", domain, net.k)
    max_sweeps = v.integer("max_sweeps", max_sweeps, minimum=1, maximum=MAX_SAMPLES)
    if time_limit is not None:
        time_limit = v.positive_scalar("time_limit", time_limit)
    prune = v.flag("prune", prune)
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
    r"""Numerical check of Def. 3.3.2 (1.) for a single box ``D``.

    Is every value of every variable in ``D`` completable to a point of ``D ∩ C``?

    For each axis ``i`` and each of ``samples`` equally spaced values ``x_i = t`` in ``D``'s range
    (ends included) the slice ``D ∩ {x_i = t}`` is covered by a grid of ``slice_samples`` nodes
    per remaining axis; the value counts as completable if some node has ``d(node, C) <= tol``.

    Approximation: only finitely many values are tested; with the default ``tol`` (the covering
    radius of the slice grid, plus rounding) a truly completable value always passes, while a
    value whose slice misses ``C`` by less than ``tol`` passes too (one-sided).

    Parameters
    ----------
    D : BoxUnion
        One bounded box (n = 1) of the dimension of ``C``.
    C : Constraint
        The constraint.
    samples : int, default 33
        Values tested per axis, ``1 <= samples <= MAX_SAMPLES``.
    slice_samples : int, default 257
        Grid nodes per remaining axis of a slice, ``1 <= slice_samples <= MAX_SAMPLES``.
    tol : float, optional
        Distance ``>= 0`` within which a node counts as a point of ``C``; default the covering
        radius of the slice grid plus ``1e-9`` times the scale of ``D``.

    Returns
    -------
    bool
        True if every tested value is completable.

    Raises
    ------
    ValueError
        Naming ``C`` (not a Constraint), ``D`` (not a BoxUnion of that dimension, not a
        single box, or unbounded), ``samples``, ``slice_samples`` (out of range, or
        ``samples * slice_samples^(k-1) > MAX_SAMPLES``) or ``tol`` (not finite or negative).
    """
    v.instance("C", C, Constraint)
    D = _check_box("D", D, C.k)
    if D.n != 1:
        raise ValueError(f"D must be a single box (n = 1), got n = {D.n}")
    if not D.is_bounded:
        raise ValueError("D must be bounded")
    samples = v.integer("samples", samples, minimum=1, maximum=MAX_SAMPLES)
    slice_samples = v.integer("slice_samples", slice_samples, minimum=1, maximum=MAX_SAMPLES)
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
        d = C.distance_unchecked(pts.reshape(-1, k)).reshape(values.size, sl.shape[0])
        if not np.all(d.min(axis=1) <= t_tol):
            return False
    return True


def is_conservative(propagate: Propagate, D: BoxUnion, C: Constraint, points: ArrayLike, *,
                    tol: float = 0.0) -> bool:
    r"""Check Def. 3.3.3, ``D ∩ C ⊆ d(D, C)``, on the given points.

    Every point that lies in ``D`` and in ``C`` (``C.contains(p, tol=tol)``) must lie in
    ``propagate(D, C)``.

    Parameters
    ----------
    propagate : callable
        The propagation function ``d(D, C) -> BoxUnion``.
    D : BoxUnion
        The restriction, of the dimension of ``C``.
    C : Constraint
        The constraint.
    points : array_like, shape (m, k) or (k,)
        Finite test points.
    tol : float, default 0.0
        Membership tolerance ``>= 0`` for ``C``.

    Returns
    -------
    bool
        True if every test point in ``D ∩ C`` lies in ``propagate(D, C)`` (True without
        calling ``propagate`` if no point lies in ``D ∩ C``).

    Raises
    ------
    ValueError
        Naming ``propagate`` (not callable, or its result is not a BoxUnion), ``C``, ``D``,
        ``points`` (not finite, wrong shape) or ``tol`` (not finite or negative).
    """
    v.function("propagate", propagate)
    v.instance("C", C, Constraint)
    D = _check_box("D", D, C.k)
    pts, _ = _points("points", points, C.k)
    tol = v.positive_scalar("tol", tol, allow_zero=True)
    sel = pts[np.asarray(D.contains(pts), dtype=bool) & C.contains_unchecked(pts, tol)]
    if len(sel) == 0:
        return True
    res = propagate(D, C)
    if not isinstance(res, BoxUnion):
        raise ValueError(f"propagate must return a BoxUnion, got {type(res).__name__}")
    return bool(np.all(res.contains(sel)))


# ====================================================================== the example (3.21)-(3.24)


def example_nonconvergent() -> tuple[HyperplaneConstraint, HyperplaneConstraint]:
    r"""The constraints of (3.21)/(3.22) on ``U = [0, 1]^2``.

    ``C_1 = {[a, b] | a = b}`` and ``C_2 = {[a, b] | a = 2 b}``.

    Both are lines through the origin (``HyperplaneConstraint`` with normals ``(1, -1)`` and
    ``(1, -2)``, offset 0, cut to ``U``) with exact ``d_minc``: for a box ``[0, x] x [0, y]``,
    ``d_minc(., C_1) = [0, min(x, y)]^2`` and ``d_minc(., C_2) = [0, min(x, 2y)] x [0, min(y,
    x/2)]``. From ``D_0 = [0, 1]^2`` the interval propagation gives ``D_1 = [0, 1] x [0, 0.5]``
    (3.23), ``D_2 = [0, 0.5]^2`` (3.24), ...: every step halves one width, the only solution
    ``[0, 0]`` is kept, and no finite step reaches the fixed point ``{[0, 0]}``.

    Returns
    -------
    C_1 : HyperplaneConstraint
        The line ``a = b``, cut to ``U``.
    C_2 : HyperplaneConstraint
        The line ``a = 2 b``, cut to ``U``.
    """
    u = np.array([[0.0, 1.0], [0.0, 1.0]])
    return (HyperplaneConstraint([1.0, -1.0], 0.0, bounds=u),
            HyperplaneConstraint([1.0, -2.0], 0.0, bounds=u))
