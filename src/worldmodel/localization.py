r"""Constraint-based localization, thesis §4.2: prediction with odometry, integration of
percept constraints, inconsistency handling and the position estimate.

The robot's belief is a union of boxes in ``(x, y, alpha)`` (:class:`~worldmodel.intervals.BoxUnion`,
k = 3), the constraint :math:`C^B_t` of the thesis. One step of :class:`ConstraintLocator`
is the BSCP of chapter 3 specialised to localization:

1. **Prediction** (§4.2.1): move every box with the odometry (4.31)/(4.32) and enlarge it
   about its centre by ``lambda >= 1`` (4.33)/(4.34) -- :func:`predict`.
2. **Correction** (§4.2.2): integrate the percept constraints, greedily (Algorithm 4,
   :func:`greedy_integration`) or consistently (Algorithm 5, :func:`consistent_integration`,
   with ``increaseBoundaries`` when the data contradict the prediction).
3. **Inconsistency** (§4.2.3): count consistent and inconsistent percepts, the ratio
   IDR (4.35) (:func:`idr`); when the data stay inconsistent, add the inconsistent data as
   a possible position -- this is what lets the locator recover from a kidnapping.
4. **Estimate** (§4.2.4): the centre of the largest connected component
   (:func:`estimate_pose`).

Two printed formulas are not used as printed (see the errata page):

* (4.32) moves the two corners ``a, b`` of a box by ``o``. With a heading interval the moved
  set is not a box (each heading turns the step differently), and the box spanned by the two
  moved corners can miss the moved true pose (:func:`move_boxes_printed` keeps the printed
  form for the comparison). :func:`move_boxes` returns the exact bounding box of the moved
  set instead -- conservative. The odometry used is the robot-frame increment
  ``p^-1 q`` (:func:`worldmodel.geometry.relative_motion`): the world-frame ``o = q p^-1`` of
  (A.5) depends on the unknown pose ``p`` itself.
* (4.33)/(4.34) scale about the origin (``[lambda a, lambda b]``), which also *moves* a box
  far from the origin; the enlargement is meant about the box's centre
  (:func:`enlarge_boxes`; the printed form is :func:`enlarge_boxes_printed`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate as v
from .field import Field
from .geometry import Pose2D, normalize_angle
from .intervals import BoxUnion
from .percept_constraints import percept_boxes, wrap_alpha_boxes
from .percepts import Percept, Tolerances

__all__ = [
    "move_boxes", "move_boxes_printed", "enlarge_boxes", "enlarge_boxes_printed",
    "clip_to_domain", "predict", "greedy_integration", "consistent_integration",
    "increase_boundaries", "idr", "IntegrationResult", "components", "estimate_pose",
    "xy_area", "reduce_boxes", "ConstraintLocator", "StepInfo",
]

Array = NDArray[np.float64]
TWO_PI = 2.0 * math.pi


def _check_boxes(name: str, boxes: object) -> BoxUnion:
    if not isinstance(boxes, BoxUnion) or boxes.k != 3:
        raise ValueError(f"{name} must be a BoxUnion over (x, y, alpha) (k = 3), got "
                         f"{boxes!r}")
    return boxes


def _check_pose(name: str, pose: object) -> Pose2D:
    if not isinstance(pose, Pose2D):
        raise ValueError(f"{name} must be a Pose2D, got {type(pose).__name__}")
    return pose


def _cos_range(lo: Array, hi: Array) -> tuple[Array, Array]:
    """Exact ``(min, max)`` of cos over each interval ``[lo, hi]`` (vectorised)."""
    full = (hi - lo) >= TWO_PI
    c_lo, c_hi = np.cos(lo), np.cos(hi)
    mn, mx = np.minimum(c_lo, c_hi), np.maximum(c_lo, c_hi)
    has_max = np.floor(hi / TWO_PI) >= np.ceil(lo / TWO_PI)                   # 2 pi k inside
    has_min = np.floor((hi - math.pi) / TWO_PI) >= np.ceil((lo - math.pi) / TWO_PI)
    mx = np.where(has_max | full, 1.0, mx)
    mn = np.where(has_min | full, -1.0, mn)
    return mn, mx


def move_boxes(boxes: BoxUnion, odometry: Pose2D) -> BoxUnion:
    r"""Move every box with the robot-frame odometry increment, (4.31)/(4.32), conservatively.

    A pose ``(x, y, alpha)`` moves to ``(x, y, alpha) @ odometry``:
    ``x' = x + r cos(alpha + phi)``, ``y' = y + r sin(alpha + phi)``, ``alpha' = alpha + d_alpha``
    with ``(r, phi)`` the step in polar form. For a box, the exact range of
    ``r cos(alpha + phi)`` over its heading interval is added to its x interval (likewise y),
    so the result is the smallest box containing the moved box: every moved member of C lies
    in C' (4.31). Headings are wrapped back into [-pi, pi] (a box crossing +-pi is split).
    """
    boxes = _check_boxes("boxes", boxes)
    o = _check_pose("odometry", odometry)
    if boxes.is_empty:
        return boxes
    lo, hi = boxes.lower.copy(), boxes.upper.copy()
    r, phi = math.hypot(o.x, o.y), math.atan2(o.y, o.x)
    cmin, cmax = _cos_range(lo[:, 2] + phi, hi[:, 2] + phi)
    smin, smax = _cos_range(lo[:, 2] + phi - math.pi / 2, hi[:, 2] + phi - math.pi / 2)
    out = np.empty((boxes.n, 3, 2))
    out[:, 0, 0], out[:, 0, 1] = lo[:, 0] + r * cmin, hi[:, 0] + r * cmax
    out[:, 1, 0], out[:, 1, 1] = lo[:, 1] + r * smin, hi[:, 1] + r * smax
    out[:, 2, 0], out[:, 2, 1] = lo[:, 2] + o.alpha, hi[:, 2] + o.alpha
    return wrap_alpha_boxes(out)


def move_boxes_printed(boxes: BoxUnion, odometry: Pose2D) -> BoxUnion:
    r"""(4.32) as printed: ``I' = [o a, o b]`` -- move the two corners and span a box.

    Each corner ``(x, y, alpha)`` is composed with the increment; the result is the box with
    the component-wise min/max of the two moved corners. Not conservative when the box has a
    heading interval (see the module docstring); kept for the errata page.
    """
    boxes = _check_boxes("boxes", boxes)
    o = _check_pose("odometry", odometry)
    if boxes.is_empty:
        return boxes
    corners = []
    for c in (boxes.lower, boxes.upper):
        a = c[:, 2]
        corners.append(np.stack((c[:, 0] + np.cos(a) * o.x - np.sin(a) * o.y,
                                 c[:, 1] + np.sin(a) * o.x + np.cos(a) * o.y,
                                 a + o.alpha), axis=-1))
    lo, hi = np.minimum(*corners), np.maximum(*corners)
    return wrap_alpha_boxes(np.stack((lo, hi), axis=-1))


def _per_axis(name: str, value: ArrayLike, minimum: float, what: str = "") -> Array:
    """A scalar or an (x, y, alpha) vector, every entry >= ``minimum``."""
    arr = v.finite_array(name, value, ndim=(0, 1))
    if arr.ndim == 1 and arr.size != 3:
        raise ValueError(f"{name} must be a scalar or have 3 entries (x, y, alpha), got "
                         f"{v._show(arr)}")
    if np.any(arr < minimum):
        raise ValueError(f"{name} must be >= {minimum:g}{what}, got {v._show(arr)}")
    return np.broadcast_to(arr, (3,)).astype(float)


def _lam(name: str, lam: ArrayLike) -> Array:
    return _per_axis(name, lam, 1.0, " (an enlargement)")


def _margin(name: str, margin: ArrayLike) -> Array:
    return _per_axis(name, margin, 0.0)


def clip_to_domain(boxes: BoxUnion, domain: tuple[ArrayLike, ArrayLike]) -> BoxUnion:
    """Intersect with the domain box (carpet x [-pi, pi]); headings wider than 2 pi become the
    full circle."""
    boxes = _check_boxes("boxes", boxes)
    if boxes.is_empty:
        return boxes
    dlo = v.finite_array("domain[0]", domain[0], ndim=(1,), last=3)
    dhi = v.finite_array("domain[1]", domain[1], ndim=(1,), last=3)
    b = wrap_alpha_boxes(boxes.bounds.copy()).bounds.copy()
    b[:, :2, 0] = np.maximum(b[:, :2, 0], dlo[:2])
    b[:, :2, 1] = np.minimum(b[:, :2, 1], dhi[:2])
    keep = np.all(b[:, :, 0] <= b[:, :, 1], axis=1)
    return BoxUnion(b[keep]) if keep.any() else BoxUnion.empty(3)


def enlarge_boxes(boxes: BoxUnion, lam: ArrayLike, margin: ArrayLike = 0.0,
                  domain: tuple[ArrayLike, ArrayLike] | None = None) -> BoxUnion:
    r"""Enlarge each box about **its centre** by ``lam >= 1`` (4.33)/(4.34), corrected.

    ``[c - w/2, c + w/2] -> [c - lam w/2 - margin, c + lam w/2 + margin]`` per axis. ``lam``
    and ``margin`` may be scalars or per-axis (x, y, alpha) -- the text suggests choosing the
    factor per variable or from the motion; an additive ``margin`` lets a box that is very
    small still grow by the odometry's absolute error. Clipped to ``domain`` if given.
    """
    boxes = _check_boxes("boxes", boxes)
    f, m = _lam("lam", lam), _margin("margin", margin)
    if boxes.is_empty:
        return boxes
    out = boxes.scale_about_centre(f).enlarge(m)
    if domain is not None:
        return clip_to_domain(out, domain)
    return wrap_alpha_boxes(out.bounds.copy())


def enlarge_boxes_printed(boxes: BoxUnion, lam: float) -> BoxUnion:
    r"""(4.34) as printed: ``I' = [lam a, lam b]`` -- a scaling about the origin (kept for the
    errata page; it moves a box that is not centred on the origin)."""
    boxes = _check_boxes("boxes", boxes)
    f = v.finite_scalar("lam", lam)
    if f < 1:
        raise ValueError(f"lam must be >= 1, got {f!r}")
    return BoxUnion(boxes.bounds * f)


def predict(boxes: BoxUnion, odometry: Pose2D, lam: ArrayLike = 1.0,
            margin: ArrayLike = 0.0, domain: tuple[ArrayLike, ArrayLike] | None = None
            ) -> BoxUnion:
    r"""The prediction step of §4.2.1: :func:`move_boxes` then :func:`enlarge_boxes`."""
    return enlarge_boxes(move_boxes(boxes, odometry), lam, margin, domain)


def _intersect(a: BoxUnion, b: BoxUnion) -> BoxUnion:
    return a.intersect(b)


def greedy_integration(prediction: BoxUnion, constraints: Sequence[BoxUnion]
                       ) -> tuple[BoxUnion, list[bool]]:
    r"""Algorithm 4 (greedy propagation): intersect with each percept constraint in turn,
    skipping one whose intersection would be empty.

    Returns the new belief :math:`C^B_t` and, per constraint, whether it was used. The result
    depends on the order of the constraints (the text's point).
    """
    cb = _check_boxes("prediction", prediction)
    used = []
    for i, c in enumerate(constraints):
        s = cb.intersect(_check_boxes(f"constraints[{i}]", c))
        ok = not s.is_empty
        if ok:
            cb = s
        used.append(ok)
    return cb, used


@dataclass(frozen=True)
class IntegrationResult:
    """The outcome of :func:`consistent_integration`.

    ``boxes`` is the new belief; ``used`` marks the percept constraints that were intersected;
    ``consistent`` marks those that meet the prediction on their own (the counts of (4.35));
    ``accepted`` is False if the data were rejected and the boundaries increased.
    """

    boxes: BoxUnion
    used: tuple[bool, ...]
    consistent: tuple[bool, ...]
    accepted: bool

    @property
    def n_consistent(self) -> int:
        return int(sum(self.consistent))

    @property
    def n_inconsistent(self) -> int:
        return len(self.consistent) - self.n_consistent


def increase_boundaries(boxes: BoxUnion, factor: ArrayLike = 1.2, margin: ArrayLike = 0.0,
                        domain: tuple[ArrayLike, ArrayLike] | None = None) -> BoxUnion:
    r"""``increaseBoundaries`` of Algorithm 5 (not defined in the thesis): enlarge every box
    about its centre by ``factor >= 1`` plus ``margin``, clipped to ``domain``. Repeated
    rejections therefore grow the belief geometrically until the data fit again."""
    return enlarge_boxes(boxes, factor, margin, domain)


def _max_consistent_subset(prediction: BoxUnion, constraints: Sequence[BoxUnion],
                           consistent: Sequence[bool], budget: int
                           ) -> tuple[BoxUnion, tuple[bool, ...]] | None:
    """Largest subset M (of the individually consistent constraints) with
    ``prediction n (n M) != empty``; ties broken by the smallest resulting volume. Exhaustive
    by decreasing size within ``budget`` intersections, then greedy."""
    idx = [i for i, ok in enumerate(consistent) if ok]
    n = len(constraints)
    calls = 0
    for size in range(len(idx), 0, -1):
        best: tuple[float, BoxUnion, tuple[int, ...]] | None = None
        for subset in itertools.combinations(idx, size):
            s = prediction
            for i in subset:
                s = s.intersect(constraints[i])
                calls += 1
                if s.is_empty:
                    break
            if not s.is_empty:
                vol = s.volume()
                if best is None or vol < best[0]:
                    best = (vol, s, subset)
            if calls > budget:
                break
        if best is not None:
            used = tuple(i in best[2] for i in range(n))
            return best[1], used
        if calls > budget:
            break
    # greedy fallback (Algorithm 4 over the consistent constraints)
    s, used_c = greedy_integration(prediction, [constraints[i] for i in idx])
    if not any(used_c):
        return None
    used_set = {i for i, u in zip(idx, used_c) if u}
    return s, tuple(i in used_set for i in range(n))


def consistent_integration(prediction: BoxUnion, constraints: Sequence[BoxUnion], *,
                           subset: Literal["all", "maximal"] = "maximal",
                           factor: ArrayLike = 1.2, margin: ArrayLike = 0.0,
                           domain: tuple[ArrayLike, ArrayLike] | None = None,
                           budget: int = 256) -> IntegrationResult:
    r"""Algorithm 5 (consistent integration / "Sensor Constraints Propagation").

    ``subset="all"`` is the algorithm as printed: ``S = C_z1 n ... n C_zn``; if
    ``S n C^_t != empty`` the belief is ``C^_t n S``, otherwise ``increaseBoundaries(C^_t)``.
    A single false percept thus rejects the whole frame. ``subset="maximal"`` is what the text
    before the algorithm describes: first a maximal consistent subset of the sensor
    constraints, propagated together and with the prediction (here: the largest subset whose
    intersection with the prediction is non-empty -- searched exhaustively within ``budget``
    intersections, then greedily); only if no percept fits are the boundaries increased.

    The intersection ``C^_t n S`` is computed from the prediction outwards (the same set as
    ``S`` first, but the box counts stay small).
    """
    pred = _check_boxes("prediction", prediction)
    if subset not in ("all", "maximal"):
        raise ValueError(f"subset must be 'all' or 'maximal', got {subset!r}")
    cons = [_check_boxes(f"constraints[{i}]", c) for i, c in enumerate(constraints)]
    consistent = tuple(not pred.intersect(c).is_empty for c in cons)
    n = len(cons)
    if n == 0:
        return IntegrationResult(pred, (), (), True)
    if subset == "all":
        s = pred
        for c in cons:
            s = s.intersect(c)
            if s.is_empty:
                break
        if not s.is_empty:
            return IntegrationResult(s, (True,) * n, consistent, True)
    else:
        found = _max_consistent_subset(pred, cons, consistent, budget)
        if found is not None:
            return IntegrationResult(found[0], found[1], consistent, True)
    grown = increase_boundaries(pred, factor, margin, domain)
    return IntegrationResult(grown, (False,) * n, consistent, False)


def idr(n_inconsistent: int, n_consistent: int) -> float:
    r"""The inconsistent data ratio (4.35), ``IDR = #inconsistent / #consistent``.

    (4.35) is undefined when no percept is consistent; here: ``inf`` if some percept is
    inconsistent and none consistent, ``0`` if there are no percepts at all (no evidence of
    inconsistency).
    """
    for name, val in (("n_inconsistent", n_inconsistent), ("n_consistent", n_consistent)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or val < 0:
            raise ValueError(f"{name} must be an integer >= 0, got {val!r}")
    if n_consistent == 0:
        return math.inf if n_inconsistent > 0 else 0.0
    return n_inconsistent / n_consistent


# ------------------------------------------------------------------ §4.2.4 the estimate


def components(boxes: BoxUnion) -> list[NDArray[np.intp]]:
    """Connected components of a union of boxes (closed boxes; touching boxes are connected;
    headings are periodic, so a box ending at +pi touches one starting at -pi)."""
    boxes = _check_boxes("boxes", boxes)
    n = boxes.n
    if n == 0:
        return []
    lo, hi = boxes.lower, boxes.upper
    ov = np.ones((n, n), dtype=bool)
    for j in range(2):
        ov &= (lo[:, None, j] <= hi[None, :, j]) & (lo[None, :, j] <= hi[:, None, j])
    a_lo, a_hi = lo[:, 2], hi[:, 2]
    a_ov = (a_lo[:, None] <= a_hi[None, :]) & (a_lo[None, :] <= a_hi[:, None])
    tol = 1e-9
    wrap = ((a_hi[:, None] >= math.pi - tol) & (a_lo[None, :] <= -math.pi + tol))
    ov &= a_ov | wrap | wrap.T
    label = np.arange(n)
    # label propagation to the minimum index in each component (dense graph, n small)
    while True:
        new = np.where(ov, label[None, :], n).min(axis=1)
        if np.array_equal(new, label):
            break
        label = new
    return [np.flatnonzero(label == lab) for lab in np.unique(label)]


def _circular_hull_centre(a_lo: Array, a_hi: Array, weights: Array) -> float:
    """Centre of the heading interval covered by a connected set of intervals on the circle."""
    if np.any(a_hi - a_lo >= TWO_PI - 1e-9):
        ref = float(np.average(0.5 * (a_lo + a_hi), weights=weights))
        return float(normalize_angle(ref))
    # unwrap relative to the widest interval's centre
    k = int(np.argmax(a_hi - a_lo))
    ref = 0.5 * (a_lo[k] + a_hi[k])
    mid = 0.5 * (a_lo + a_hi)
    shift = np.round((mid - ref) / TWO_PI) * TWO_PI
    lo, hi = a_lo - shift, a_hi - shift
    span_lo, span_hi = lo.min(), hi.max()
    if span_hi - span_lo >= TWO_PI:
        return float(normalize_angle(ref))
    return float(normalize_angle(0.5 * (span_lo + span_hi)))


def estimate_pose(boxes: BoxUnion) -> Pose2D:
    r"""The position estimate of §4.2.4: the centre of the largest connected component.

    "Largest" by the sum of the boxes' volumes; the centre is the centre of the component's
    bounding box, with the heading taken on the circle.

    Raises
    ------
    ValueError
        For an empty belief (there is no estimate).
    """
    boxes = _check_boxes("boxes", boxes)
    if boxes.is_empty:
        raise ValueError("boxes is empty: an empty belief has no position estimate")
    comps = components(boxes)
    vol = np.prod(np.maximum(boxes.widths, 1e-12), axis=1)
    best = max(comps, key=lambda c: float(vol[c].sum()))
    lo, hi = boxes.lower[best], boxes.upper[best]
    x = 0.5 * (lo[:, 0].min() + hi[:, 0].max())
    y = 0.5 * (lo[:, 1].min() + hi[:, 1].max())
    a = _circular_hull_centre(lo[:, 2], hi[:, 2], vol[best])
    return Pose2D(x, y, a)


def xy_area(boxes: BoxUnion) -> float:
    """Area (mm^2) of the union's projection onto the field -- the quality measure of the
    Nao experiment (figure 4.11)."""
    boxes = _check_boxes("boxes", boxes)
    if boxes.is_empty:
        return 0.0
    return BoxUnion(boxes.bounds[:, :2, :]).union_volume()


# ------------------------------------------------------------------ the box budget


def _grid_hulls(boxes: BoxUnion, cell: Array) -> BoxUnion:
    """Hull of the boxes whose centres fall into the same grid cell (vectorised)."""
    keys = np.floor(boxes.centres / cell).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    m = int(inverse.max()) + 1
    lo = np.full((m, 3), np.inf)
    hi = np.full((m, 3), -np.inf)
    np.minimum.at(lo, inverse, boxes.lower)
    np.maximum.at(hi, inverse, boxes.upper)
    return BoxUnion(np.stack((lo, hi), axis=-1))


def reduce_boxes(boxes: BoxUnion, max_boxes: int, delta: float = 1.5,
                 cell: ArrayLike = (100.0, 100.0, 0.1)) -> BoxUnion:
    r"""Keep a belief within ``max_boxes`` boxes, conservatively (the result covers the input).

    Boxes contained in another box are dropped first. If there are still too many, and at most
    ``4 max_boxes``, the interval-hull merging of Algorithm 3 (:meth:`BoxUnion.merge` with
    ``delta``) is applied -- it is a Python loop, so for large unions a vectorised pre-step
    first replaces the boxes whose centres share a grid cell by their hull, doubling the cell
    until the budget holds.
    """
    boxes = _check_boxes("boxes", boxes)
    if not isinstance(max_boxes, (int, np.integer)) or max_boxes < 1:
        raise ValueError(f"max_boxes must be an integer >= 1, got {max_boxes!r}")
    if boxes.n <= max_boxes:
        return boxes
    lo, hi = boxes.lower, boxes.upper
    if boxes.n <= 2000:
        inside = np.all((lo[None, :, :] <= lo[:, None, :]) & (hi[:, None, :] <= hi[None, :, :]),
                        axis=2)                         # inside[i, j]: box i within box j
        np.fill_diagonal(inside, False)
        same = inside & inside.T                         # duplicates: keep the first
        drop = np.any(inside & ~same, axis=1) | np.any(np.triu(same), axis=0)
        if drop.any():
            boxes = boxes[~drop]
    c = np.asarray(cell, dtype=float) * np.ones(3)
    while boxes.n > 4 * max_boxes:
        boxes = _grid_hulls(boxes, c)
        c = 2 * c
    if boxes.n > max_boxes:
        boxes = boxes.merge(delta)
    while boxes.n > max_boxes:
        boxes = _grid_hulls(boxes, c)
        c = 2 * c
    return boxes


# ------------------------------------------------------------------ the locator


@dataclass
class StepInfo:
    """Diagnostics of one :meth:`ConstraintLocator.step` (for the figures)."""

    n_percepts: int = 0
    n_consistent: int = 0
    n_inconsistent: int = 0
    idr: float = 0.0
    accepted: bool = True
    switched: bool = False
    n_boxes: int = 0
    area: float = 0.0
    used: tuple[bool, ...] = ()
    percept_boxes: list[BoxUnion] = field(default_factory=list)


class ConstraintLocator:
    r"""Constraint-based localization on a field (thesis §4.2; the "MCI" locator of §4.3).

    Parameters
    ----------
    field
        The :class:`~worldmodel.field.Field`.
    tol
        The percept tolerances epsilon (:class:`~worldmodel.percepts.Tolerances`).
    lam
        Enlargement factor(s) ``lambda >= 1`` of the prediction (4.33), scalar or per axis.
    margin
        Additive enlargement per step (mm, mm, rad), modelling the odometry's absolute error.
    integration
        ``"maximal"`` (Algorithm 5 with the maximal consistent subset, default), ``"all"``
        (Algorithm 5 as printed) or ``"greedy"`` (Algorithm 4).
    grow
        Factor of ``increaseBoundaries``; ``grow_margin`` its additive part.
    idr_threshold, idr_window
        The switch of §4.2.3: when the IDR summed over the last ``idr_window`` frames
        exceeds ``idr_threshold``, the intersection of the current inconsistent percept
        constraints (if not empty) is added to the belief as a possible position.
    max_boxes, merge_delta
        Box budget: beyond ``max_boxes`` boxes the belief is merged with the interval hull
        (Algorithm 3, ``delta = merge_delta``), then per component, so it stays conservative.
    line_pieces, cell
        Resolution of the oblique-line and landmark constraint covers.
    """

    def __init__(self, field: Field, tol: Tolerances | None = None, *,
                 lam: ArrayLike = 1.0, margin: ArrayLike = (15.0, 15.0, 0.02),
                 integration: Literal["maximal", "all", "greedy"] = "maximal",
                 grow: ArrayLike = 1.25, grow_margin: ArrayLike = (50.0, 50.0, 0.05),
                 idr_threshold: float = 1.0, idr_window: int = 5,
                 max_boxes: int = 60, merge_delta: float = 1.5,
                 line_pieces: int = 2, cell: float = 250.0,
                 initial: BoxUnion | Pose2D | None = None) -> None:
        if not isinstance(field, Field):
            raise ValueError(f"field must be a worldmodel.field.Field, got {type(field).__name__}")
        if integration not in ("maximal", "all", "greedy"):
            raise ValueError(f"integration must be 'maximal', 'all' or 'greedy', got "
                             f"{integration!r}")
        self.field = field
        self.tol = tol if tol is not None else Tolerances()
        if not isinstance(self.tol, Tolerances):
            raise ValueError(f"tol must be a Tolerances, got {type(tol).__name__}")
        self.lam = _lam("lam", lam)
        self.margin = _margin("margin", margin)
        self.integration = integration
        self.grow = _lam("grow", grow)
        self.grow_margin = _margin("grow_margin", grow_margin)
        self.idr_threshold = v.positive_scalar("idr_threshold", idr_threshold)
        if not isinstance(idr_window, (int, np.integer)) or idr_window < 1:
            raise ValueError(f"idr_window must be an integer >= 1, got {idr_window!r}")
        self.idr_window = int(idr_window)
        if not isinstance(max_boxes, (int, np.integer)) or max_boxes < 1:
            raise ValueError(f"max_boxes must be an integer >= 1, got {max_boxes!r}")
        self.max_boxes = int(max_boxes)
        self.merge_delta = v.finite_scalar("merge_delta", merge_delta)
        if self.merge_delta < 1:
            raise ValueError(f"merge_delta must be >= 1, got {self.merge_delta!r}")
        if not isinstance(line_pieces, (int, np.integer)) or line_pieces < 1:
            raise ValueError(f"line_pieces must be an integer >= 1, got {line_pieces!r}")
        self.line_pieces = int(line_pieces)
        self.cell = v.positive_scalar("cell", cell)
        self.domain = field.domain
        self._initial = initial
        self.reset()

    # -- state
    def reset(self, initial: BoxUnion | Pose2D | None = None) -> None:
        """Start again: from ``initial`` (a belief, or a pose known exactly), else from the
        value given to the constructor, else the whole field (global localization)."""
        init = initial if initial is not None else self._initial
        lo, hi = self.domain
        if init is None:
            self.boxes = BoxUnion.box(lo, hi)
        elif isinstance(init, Pose2D):
            p = np.array(init.as_tuple())
            self.boxes = clip_to_domain(BoxUnion.box(p, p), self.domain)
        else:
            self.boxes = clip_to_domain(_check_boxes("initial", init), self.domain)
        self._history: list[tuple[int, int]] = []
        self.info = StepInfo(n_boxes=self.boxes.n, area=xy_area(self.boxes))
        self.prediction = self.boxes

    def percept_constraint(self, percept: Percept) -> BoxUnion:
        """The percept's constraint as boxes (:func:`worldmodel.percept_constraints.percept_boxes`)."""
        return percept_boxes(percept, self.field, self.tol, pieces=self.line_pieces,
                             cell=self.cell)

    def _budget(self, boxes: BoxUnion) -> BoxUnion:
        return reduce_boxes(boxes, self.max_boxes, self.merge_delta)

    def step(self, odometry: Pose2D, percepts: Sequence[Percept]) -> Pose2D:
        """One prediction + correction step; returns the estimate (§4.2.4)."""
        pred = predict(self.boxes, _check_pose("odometry", odometry), self.lam, self.margin,
                       self.domain)
        self.prediction = pred
        cons = [self.percept_constraint(p) for p in percepts]
        cons_nonempty = [c for c in cons if not c.is_empty]
        info = StepInfo(n_percepts=len(percepts), percept_boxes=cons)
        if self.integration == "greedy":
            new, used_ne = greedy_integration(pred, cons_nonempty)
            consistent = tuple(not pred.intersect(c).is_empty for c in cons_nonempty)
            accepted = any(used_ne) or not cons_nonempty
        else:
            res = consistent_integration(pred, cons_nonempty, subset=self.integration,
                                         factor=self.grow, margin=self.grow_margin,
                                         domain=self.domain)
            new, used_ne, consistent, accepted = (res.boxes, res.used, res.consistent,
                                                  res.accepted)
        n_c = int(sum(consistent))
        n_i = len(consistent) - n_c
        self._history.append((n_i, n_c))
        self._history = self._history[-self.idr_window:]
        window = idr(sum(h[0] for h in self._history), sum(h[1] for h in self._history))
        switched = False
        if window > self.idr_threshold and n_i > 0:
            s = BoxUnion.box(*self.domain)
            for c, ok in zip(cons_nonempty, consistent):
                if not ok:
                    t = s.intersect(c)
                    if not t.is_empty:
                        s = t
            if s.n and s.volume() < 0.5 * BoxUnion.box(*self.domain).volume():
                new = new.union(self._budget(s))
                switched = True
                self._history = []
        self.boxes = self._budget(new) if not new.is_empty else pred
        info.n_consistent, info.n_inconsistent = n_c, n_i
        info.idr = idr(n_i, n_c)
        info.accepted, info.switched = accepted, switched
        info.n_boxes, info.area = self.boxes.n, xy_area(self.boxes)
        used_iter = iter(used_ne)
        info.used = tuple(bool(next(used_iter)) if not c.is_empty else False for c in cons)
        self.info = info
        return estimate_pose(self.boxes)

    def estimate(self) -> Pose2D:
        return estimate_pose(self.boxes)

    def contains(self, pose: Pose2D) -> bool:
        """Whether the belief contains ``pose`` (the heading taken modulo 2 pi)."""
        p = _check_pose("pose", pose)
        return bool(self.boxes.contains(np.array(p.as_tuple()))) if self.boxes.n else False
