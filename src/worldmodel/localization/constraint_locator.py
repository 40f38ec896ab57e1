r"""Constraint-based localization, thesis §4.2: prediction with odometry, integration of
percept constraints, inconsistency handling and the position estimate.

The robot's belief is a union of boxes in ``(x, y, alpha)``
(:class:`~worldmodel.constraints.intervals.BoxUnion`, k = 3), the constraint :math:`C^B_t` of the
thesis. One step of :class:`ConstraintLocator` is the BSCP of chapter 3 specialised to localization:

1. **Prediction** (§4.2.1): move every box with the odometry (4.31)/(4.32) and enlarge it
   about its centre by ``lambda >= 1`` (4.33)/(4.34) -- :func:`predict`.
2. **Correction** (§4.2.2): integrate the percept constraints, greedily (Algorithm 4,
   :func:`greedy_integration`) or consistently (Algorithm 5, :func:`consistent_integration`,
   with ``increaseBoundaries`` when the data contradict the prediction).
3. **Inconsistency** (§4.2.3): count consistent and inconsistent percepts, the ratio
   IDR (4.35) (:func:`idr`); when the data stay inconsistent, add the inconsistent data as
   a possible position -- this is what lets the locator recover from a kidnapping.
4. **Estimate** (§4.2.4): the centre of the largest connected component
   (:func:`estimate_pose`) -- the thesis' estimate; or, beyond the thesis (its §4.4 leaves
   the choice of the best point open), the *point filter*: a pose tracked with the odometry
   and corrected by the frame's percepts that the integration used, kept inside the
   constraint (:func:`worldmodel.localization.constraint_kernels.point_filter`).

:class:`ConstraintLocator` runs a whole step as one compiled call
(:func:`worldmodel.localization.constraint_kernels.constraint_step`); the functions of this module
are the reference implementations of the same formulas on
:class:`~worldmodel.constraints.intervals.BoxUnion` values, used by the book to show each formula
and by the tests to check the kernels.

Two printed formulas are not used as printed (see the errata page):

* (4.32) moves the two corners ``a, b`` of a box by ``o``. How that fails depends on which
  ``o`` is meant. With the robot-frame increment ``p^-1 q``
  (:func:`worldmodel.core.geometry.relative_motion`, what odometry measures), every heading of the
  box turns the step differently, so with a heading interval the moved set is not a box and
  the box spanned by the moved corners can miss moved poses. With the world-frame
  ``o = q p^-1`` of (A.5), applied from the left, the whole box is rotated about the world
  origin by the turn, so even a box with a single heading loses poses: its xy rectangle
  rotates and the two moved corners no longer span it. (:func:`move_boxes_printed` keeps the
  printed form, :func:`move_boxes_printed_world` the world-frame reading.)
  :func:`move_boxes` returns the exact bounding box of the moved set instead, rounded
  outwards -- conservative.
* (4.33)/(4.34) scale about the origin (``[lambda a, lambda b]``), which also *moves* a box
  far from the origin; the enlargement is meant about the box's centre
  (:func:`enlarge_boxes`; the printed form is :func:`enlarge_boxes_printed`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.localization import constraint_kernels as bk
from worldmodel.core.field import Field
from worldmodel.core.geometry import MAX_STEP, Pose2D, cos_range, normalize_angle, wrap_angle
from worldmodel.constraints.intervals import BoxUnion, as_box_union
from worldmodel.localization.particle_filter import MotionNoise
from worldmodel.localization.percept_constraints import (
    MAX_PIECES, percept_boxes, wrap_alpha_boxes,
)
from worldmodel.localization.percepts import (
    Percept, Tolerances, pack_percepts,
)

__all__ = [
    "move_boxes", "move_boxes_printed", "move_boxes_printed_world", "enlarge_boxes",
    "enlarge_boxes_printed",
    "clip_to_domain", "predict", "odometry_margin", "greedy_integration", "consistent_integration",
    "increase_boundaries", "idr", "IntegrationResult", "components", "estimate_pose",
    "xy_area", "reduce_boxes", "point_filter_reference", "ConstraintLocator", "StepInfo",
    "MAX_HEADING_PIECES", "MAX_INTEGRATION_BOXES", "MAX_ODOMETRY_K",
]

Array = NDArray[np.float64]
TWO_PI = 2.0 * math.pi
#: the largest ``odometry_k`` (standard deviations of the odometry's slip) a prediction takes
MAX_ODOMETRY_K = 100.0

#: The largest count (box budget, window, pieces) the locator takes: 2**40. The compiled
#: kernels read the counts as int64 and multiply some by a few; "no budget" is 10**9.
MAX_COUNT = 2 ** 40

#: The largest ``chain_cap`` of :func:`consistent_integration` (and its default): a running
#: intersection of more boxes is reduced, so that the pairwise intersections of the next
#: percept (boxes times the percept's boxes) stay within memory.
MAX_INTEGRATION_BOXES = 4096
#: The longest IDR window (frames) of the locator (its history is an array of that length).
MAX_WINDOW = 1_000_000




def _check_pose(name: str, pose: object) -> Pose2D:
    return v.instance(name, pose, Pose2D)


def _check_motion(name: str, o: Pose2D) -> Pose2D:
    """An odometry increment: a Pose2D whose step is at most
    :data:`worldmodel.core.geometry.MAX_STEP` (1 km) long."""
    o = _check_pose(name, o)
    if not math.hypot(o.x, o.y) <= MAX_STEP:
        raise ValueError(f"{name} must be a step of at most MAX_STEP = {MAX_STEP:g} mm, got "
                         f"{o!r}")
    return o




def _moved_bounds(boxes: BoxUnion, o: Pose2D) -> Array:
    """The moved boxes of :func:`move_boxes` as ``(n, 3, 2)`` bounds, headings not wrapped."""
    lo, hi = boxes.lower, boxes.upper
    r, phi = math.hypot(o.x, o.y), math.atan2(o.y, o.x)
    cmin, cmax = cos_range(lo[:, 2] + phi, hi[:, 2] + phi)
    smin, smax = cos_range(lo[:, 2] + phi - math.pi / 2, hi[:, 2] + phi - math.pi / 2)
    # outward rounding: a few ulps of the problem's scale (as the percept boxes)
    pad = bk.PAD_ULPS * bk.EPS * (np.abs(lo[:, 0]) + np.abs(hi[:, 0]) + np.abs(lo[:, 1])
                                  + np.abs(hi[:, 1]) + r)
    pad_a = bk.PAD_ULPS * bk.EPS * (math.pi + np.abs(lo[:, 2]) + np.abs(hi[:, 2]) + abs(o.alpha))
    out = np.empty((boxes.n, 3, 2))
    out[:, 0, 0], out[:, 0, 1] = lo[:, 0] + r * cmin - pad, hi[:, 0] + r * cmax + pad
    out[:, 1, 0], out[:, 1, 1] = lo[:, 1] + r * smin - pad, hi[:, 1] + r * smax + pad
    out[:, 2, 0], out[:, 2, 1] = lo[:, 2] + o.alpha - pad_a, hi[:, 2] + o.alpha + pad_a
    return out


def move_boxes(boxes: BoxUnion, odometry: Pose2D) -> BoxUnion:
    r"""Move every box with the robot-frame odometry increment, (4.31)/(4.32), conservatively.

    A pose ``(x, y, alpha)`` moves to ``(x, y, alpha) @ odometry``:
    ``x' = x + r cos(alpha + phi)``, ``y' = y + r sin(alpha + phi)``, ``alpha' = alpha + d_alpha``
    with ``(r, phi)`` the step in polar form. For a box, the exact range of
    ``r cos(alpha + phi)`` over its heading interval is added to its x interval (likewise y),
    so the result is the smallest box containing the moved box, widened by a few ulps of the
    problem's scale (:data:`worldmodel.localization.constraint_kernels.PAD_ULPS`) so that
    rounding never moves a pose out: every moved member of C lies in C' (4.31). Headings are
    wrapped back into [-pi, pi] (a box crossing +-pi is split).

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    odometry : Pose2D
        The increment in the robot frame (mm, mm, rad), a step of at most ``MAX_STEP`` mm
        (:func:`worldmodel.core.geometry.relative_motion`).

    Returns
    -------
    BoxUnion
        The moved boxes, headings in [-pi, pi] (empty for an empty ``boxes``).

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3, or ``odometry`` is not a Pose2D of a step
        of at most ``MAX_STEP``.
    """
    boxes = as_box_union("boxes", boxes, k=3)
    o = _check_motion("odometry", odometry)
    if boxes.is_empty:
        return boxes
    return wrap_alpha_boxes(_moved_bounds(boxes, o))


def move_boxes_printed(boxes: BoxUnion, odometry: Pose2D) -> BoxUnion:
    r"""(4.32) as printed: ``I' = [o a, o b]`` -- move the two corners and span a box.

    Each corner ``(x, y, alpha)`` is composed with the increment; the result is the box with
    the component-wise min/max of the two moved corners. Not conservative when the box has a
    heading interval (see the module docstring); kept for the errata page.

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    odometry : Pose2D
        The increment in the robot frame (mm, mm, rad), a step of at most ``MAX_STEP`` mm
        (:func:`worldmodel.core.geometry.relative_motion`).

    Returns
    -------
    BoxUnion
        The boxes spanned by the moved corners, headings in [-pi, pi].

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3, or ``odometry`` is not a Pose2D of a step
        of at most ``MAX_STEP``.
    """
    boxes = as_box_union("boxes", boxes, k=3)
    o = _check_motion("odometry", odometry)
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


def move_boxes_printed_world(boxes: BoxUnion, p: Pose2D, q: Pose2D) -> BoxUnion:
    r"""(4.32) as printed, with the world-frame odometry ``o = q p^-1`` of (A.5).

    ``o`` acts from the left: a pose ``c`` moves to ``o c``, which turns its position about
    the world origin by ``alpha_q - alpha_p``. The two corners are moved this way and span
    the result. Even for a box with a single heading this loses poses: the moved xy rectangle
    is rotated, and the box spanned by its two moved corners does not contain it -- unless the
    turn is a multiple of pi/2 (a pure translation among them), which keeps the rectangle
    axis-parallel and loses nothing. Kept for the errata page.

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    p, q : Pose2D
        The poses before and after the step (world frame; mm, mm, rad); ``o = q p^-1``.

    Returns
    -------
    BoxUnion
        The boxes spanned by the moved corners, headings in [-pi, pi].

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3, or ``p`` or ``q`` is not a Pose2D.
    """
    from worldmodel.core.geometry import odometry as world_odometry
    boxes = as_box_union("boxes", boxes, k=3)
    o = world_odometry(_check_pose("p", p), _check_pose("q", q))
    if boxes.is_empty:
        return boxes
    c, s = math.cos(o.alpha), math.sin(o.alpha)
    corners = []
    for k in (boxes.lower, boxes.upper):
        corners.append(np.stack((c * k[:, 0] - s * k[:, 1] + o.x, s * k[:, 0] + c * k[:, 1] + o.y,
                                 k[:, 2] + o.alpha), axis=-1))
    lo, hi = np.minimum(*corners), np.maximum(*corners)
    return wrap_alpha_boxes(np.stack((lo, hi), axis=-1))


def _per_axis(name: str, value: ArrayLike, minimum: float, what: str = "") -> Array:
    """A scalar or an (x, y, alpha) vector, every entry >= ``minimum``."""
    arr = v.finite_array(name, value, ndim=(0, 1))
    if arr.ndim == 1 and arr.size != 3:
        raise ValueError(f"{name} must be a scalar or have 3 entries (x, y, alpha), got "
                         f"{v.show(arr)}")
    if np.any(arr < minimum):
        raise ValueError(f"{name} must be >= {minimum:g}{what}, got {v.show(arr)}")
    return np.broadcast_to(arr, (3,)).astype(float)


def _lam(name: str, lam: ArrayLike) -> Array:
    return _per_axis(name, lam, 1.0, " (an enlargement)")


def _margin(name: str, margin: ArrayLike) -> Array:
    return _per_axis(name, margin, 0.0)


def clip_to_domain(boxes: BoxUnion, domain: tuple[ArrayLike, ArrayLike]) -> BoxUnion:
    """Intersect with the domain box (carpet x [-pi, pi]).

    Headings are first wrapped into [-pi, pi] (:func:`wrap_alpha_boxes`); headings wider
    than 2 pi become the full circle.

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    domain : pair of array_like, shape (3,)
        ``(lower, upper)`` of ``(x, y, alpha)`` (mm, mm, rad), e.g. ``Field.domain``; only
        its x and y bounds are applied.

    Returns
    -------
    BoxUnion
        The clipped boxes (empty if none meets the domain).

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3, or ``domain`` is not a valid pose domain.
    """
    boxes = as_box_union("boxes", boxes, k=3)
    dlo, dhi = v.pose_domain("domain", domain)
    if boxes.is_empty:
        return boxes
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

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    lam : float or array_like, shape (3,)
        The enlargement factor(s), each >= 1.
    margin : float or array_like, shape (3,), optional
        The additive enlargement(s), mm, mm, rad, each >= 0 (default 0).
    domain : pair of array_like, shape (3,), optional
        ``(lower, upper)`` of ``(x, y, alpha)`` to clip to (default None: no clipping).

    Returns
    -------
    BoxUnion
        The enlarged boxes, headings in [-pi, pi].

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3, ``lam`` or ``margin`` are out of range or
        enlarge the boxes beyond the float range, or ``domain`` is invalid.
    """
    boxes = as_box_union("boxes", boxes, k=3)
    f, m = _lam("lam", lam), _margin("margin", margin)
    if domain is not None:
        v.pose_domain("domain", domain)
    if boxes.is_empty:
        return boxes
    try:
        out = boxes.scale_about_centre(f).enlarge(m)
    except ValueError:
        raise ValueError(f"lam = {v.show(f)}, margin = {v.show(m)} enlarge the boxes beyond "
                         "the float range") from None
    if domain is not None:
        return clip_to_domain(out, domain)
    return wrap_alpha_boxes(out.bounds.copy())


def enlarge_boxes_printed(boxes: BoxUnion, lam: float) -> BoxUnion:
    r"""(4.34) as printed: ``I' = [lam a, lam b]`` -- a scaling about the origin.

    (Kept for the errata page; it moves a box that is not centred on the origin.)

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    lam : float
        The factor, >= 1.

    Returns
    -------
    BoxUnion
        The boxes with every bound times ``lam`` (headings not wrapped).

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3, ``lam < 1`` or is not finite, or the
        scaled bounds overflow.
    """
    boxes = as_box_union("boxes", boxes, k=3)
    f = v.finite_scalar("lam", lam)
    if f < 1:
        raise ValueError(f"lam must be >= 1, got {f!r}")
    with np.errstate(over="ignore", invalid="ignore"):
        out = boxes.bounds * f
    return BoxUnion(v.finite_result(out, "the scaled boxes", lam=f))


#: the most heading pieces :func:`predict` cuts a box into (``heading_pieces``)
MAX_HEADING_PIECES = 1024


def _heading_slices(boxes: BoxUnion, k: int) -> BoxUnion:
    """Each box cut into ``k`` equal pieces along its heading (box ``i``'s pieces are rows
    ``i k .. i k + k - 1``); the pieces' edges are those of the box exactly at the ends."""
    b = boxes.bounds
    n = b.shape[0]
    frac = np.linspace(0.0, 1.0, k + 1)
    lo, hi = b[:, 2, 0], b[:, 2, 1]
    with np.errstate(over="ignore", invalid="ignore"):
        e = lo[:, None] + (hi - lo)[:, None] * frac[None, :]
    e[:, 0], e[:, -1] = lo, hi
    e = np.minimum(np.maximum(e, lo[:, None]), hi[:, None])
    out = np.repeat(b, k, axis=0)
    out[:, 2, 0] = e[:, :-1].ravel()
    out[:, 2, 1] = e[:, 1:].ravel()
    return BoxUnion._trusted(out.reshape(n * k, 3, 2))


def odometry_margin(odometry: Pose2D, margin: ArrayLike = 0.0,
                    motion: MotionNoise | None = None, k: float = 3.0) -> Array:
    r"""The prediction's additive enlargement for one odometry step (beyond the thesis).

    The thesis enlarges the prediction by a factor ``lambda`` (4.33) and leaves its choice
    open ("per variable or from the motion"). An odometry error grows with the motion: the
    simulator's :class:`~worldmodel.simulation.simulator.OdometryNoise` and the particle
    filter's :class:`~worldmodel.localization.particle_filter.MotionNoise` both draw a slip
    proportional to the distance walked and the angle turned. A fixed margin is therefore too
    wide for a robot that stands and too narrow for one that walks fast: at 620 mm and
    0.63 rad per frame the heading error of one step reaches 0.1 rad, five times the former
    default 0.02 rad. This margin follows the motion model, ``k`` standard deviations of its
    slip per step, on top of the fixed ``margin``: with ``L = |(dx, dy)|``,

    .. math:: m_x = m_y = m_{xy} + \sqrt{2}\, k\, s_t L, \qquad
              m_\alpha = m_{\alpha} + k\,(s_r |d\alpha| + s_d L),

    where ``s_t, s_r, s_d`` are ``motion.slip_translation``, ``slip_rotation`` and
    ``slip_drift`` (the robot-frame error of at most ``k s_t L`` per axis becomes at most
    ``sqrt(2) k s_t L`` per world axis whatever the heading). The compiled step computes the
    same (:func:`worldmodel.localization.constraint_kernels.step_margin`).

    Parameters
    ----------
    odometry : Pose2D
        The increment in the robot frame (mm, mm, rad), a step of at most ``MAX_STEP`` mm.
    margin : float or array_like, shape (3,), optional
        The fixed part (mm, mm, rad), each >= 0 (default 0).
    motion : MotionNoise, optional
        The odometry's noise model (default ``MotionNoise()``, the locators' shared model).
    k : float, optional
        Standard deviations of the slip the margin covers, in [0, ``MAX_ODOMETRY_K``] (100;
        default 3; 0 gives the fixed margin alone).

    Returns
    -------
    numpy.ndarray
        Shape (3,): the margin of :func:`predict` for this step (mm, mm, rad).

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of range.
    """
    o = _check_motion("odometry", odometry)
    m = _margin("margin", margin)
    mo = MotionNoise() if motion is None else motion
    if not isinstance(mo, MotionNoise):
        raise ValueError(f"motion must be a MotionNoise, got {type(motion).__name__}")
    kk = v.in_range("k", k, 0.0, MAX_ODOMETRY_K)
    bound = kk * np.array([mo.slip_translation, mo.slip_rotation, mo.slip_drift])
    return np.asarray(bk.step_margin(m, bound, o.x, o.y, o.alpha))


def predict(boxes: BoxUnion, odometry: Pose2D, lam: ArrayLike = 1.0,
            margin: ArrayLike = 0.0, domain: tuple[ArrayLike, ArrayLike] | None = None,
            *, heading_pieces: int = 1) -> BoxUnion:
    r"""The prediction step of §4.2.1: :func:`move_boxes` then :func:`enlarge_boxes`.

    The enlargement is applied to the moved boxes before their headings are wrapped into
    [-pi, pi] (so a box that crosses +-pi is enlarged as one box), and it never makes a box
    smaller than the moved box, even by rounding. This is the reference of
    :func:`worldmodel.localization.constraint_kernels.predict_boxes`, which computes the same boxes.

    ``heading_pieces = k > 1`` (beyond the thesis, chapter 5.4) keeps some of the coupling of
    heading and position that the bounding box of a moved box loses: each box is cut into
    ``k`` pieces along its heading, each piece is moved (its bounding box is much smaller,
    as a thin heading slice turns the step by little), enlarged by the *same* amount as the
    whole moved box ((4.33) with ``lam`` about the whole box's centre, plus ``margin``) and
    clipped to the whole box's prediction. The union of the pieces contains every moved and
    enlarged pose of the box and lies inside the corrected prediction (``k = 1``, the default).

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    odometry : Pose2D
        The increment in the robot frame (mm, mm, rad), a step of at most ``MAX_STEP`` mm
        (:func:`worldmodel.core.geometry.relative_motion`).
    lam : float or array_like, shape (3,), optional
        The enlargement factor(s) ``lambda`` of (4.33), each >= 1 (default 1).
    margin : float or array_like, shape (3,), optional
        The additive enlargement(s), mm, mm, rad, each >= 0 (default 0).
    domain : pair of array_like, shape (3,), optional
        ``(lower, upper)`` of ``(x, y, alpha)``; x and y are clipped to it (default None).
    heading_pieces : int, optional
        The number ``k`` of heading pieces per box, in ``[1, MAX_HEADING_PIECES]``
        (default 1).

    Returns
    -------
    BoxUnion
        The prediction, headings in [-pi, pi] (empty if it misses the domain).

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of range, or the enlarged prediction is
        not finite.
    """
    boxes = as_box_union("boxes", boxes, k=3)
    o = _check_motion("odometry", odometry)
    f, m = _lam("lam", lam), _margin("margin", margin)
    k = v.integer("heading_pieces", heading_pieces, minimum=1, maximum=MAX_HEADING_PIECES)
    if domain is not None:
        dlo, dhi = v.pose_domain("domain", domain)
    if boxes.is_empty:
        return boxes
    b = _moved_bounds(boxes, o)
    with np.errstate(over="ignore", invalid="ignore"):
        c = 0.5 * (b[..., 0] + b[..., 1])
        h = 0.5 * (b[..., 1] - b[..., 0]) * f
        grow_lo = b[..., 0] - (np.minimum(b[..., 0], c - h) - m)
        grow_hi = (np.maximum(b[..., 1], c + h) + m) - b[..., 1]
        b[..., 0] = np.minimum(b[..., 0], c - h) - m
        b[..., 1] = np.maximum(b[..., 1], c + h) + m
    v.finite_result(b, "the enlarged prediction (4.33)", lam=f, margin=m)
    if k > 1:
        whole = np.repeat(b, k, axis=0)
        p = _moved_bounds(_heading_slices(boxes, k), o)
        with np.errstate(over="ignore", invalid="ignore"):
            p[..., 0] -= np.repeat(grow_lo, k, axis=0)
            p[..., 1] += np.repeat(grow_hi, k, axis=0)
        # never beyond the whole box's prediction (rounding of the pieces' pads included)
        p[..., 0] = np.clip(p[..., 0], whole[..., 0], whole[..., 1])
        p[..., 1] = np.clip(p[..., 1], whole[..., 0], whole[..., 1])
        b = v.finite_result(p, "the enlarged prediction (4.33)", lam=f, margin=m)
    if domain is not None:
        b[:, :2, 0] = np.maximum(b[:, :2, 0], dlo[:2])
        b[:, :2, 1] = np.minimum(b[:, :2, 1], dhi[:2])
        b = b[np.all(b[:, :2, 0] <= b[:, :2, 1], axis=1)]
        if b.shape[0] == 0:
            return BoxUnion.empty(3)
    return wrap_alpha_boxes(b)


def _intersect(a: BoxUnion, b: BoxUnion) -> BoxUnion:
    return a.intersect(b)


def greedy_integration(prediction: BoxUnion, constraints: Sequence[BoxUnion]
                       ) -> tuple[BoxUnion, list[bool]]:
    r"""Algorithm 4 (greedy propagation): intersect with each percept constraint in turn.

    A constraint whose intersection would be empty is skipped.

    Returns the new belief :math:`C^B_t` and, per constraint, whether it was used. The result
    depends on the order of the constraints (the text's point).

    Parameters
    ----------
    prediction : BoxUnion
        The prediction :math:`\hat C^B_t` (k = 3).
    constraints : sequence of BoxUnion
        The percept constraints (k = 3), in the order they are integrated.

    Returns
    -------
    boxes : BoxUnion
        The new belief.
    used : list of bool
        Per constraint, whether it was intersected.

    Raises
    ------
    ValueError
        If ``prediction`` or an item of ``constraints`` is not a BoxUnion with k = 3, or
        ``constraints`` is not a sequence.
    """
    cb = as_box_union("prediction", prediction, k=3)
    used = []
    for i, c in enumerate(v.sequence("constraints", constraints, "a sequence of BoxUnion")):
        s = cb.intersect(as_box_union(f"constraints[{i}]", c, k=3))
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
    ``accepted`` is False if the data were rejected and the boundaries increased; ``capped``
    says whether a running intersection was reduced to stay within the box cap.

    Parameters
    ----------
    boxes : BoxUnion
        The new belief (k = 3).
    used : tuple of bool
        Per percept constraint, whether it was intersected.
    consistent : tuple of bool
        Per percept constraint, whether it meets the prediction on its own.
    accepted : bool
        False if the data were rejected and the boundaries increased.
    capped : bool, optional
        True if a running intersection outgrew ``chain_cap`` boxes and was reduced
        (conservatively, :func:`reduce_boxes`); default False.
    """

    boxes: BoxUnion
    used: tuple[bool, ...]
    consistent: tuple[bool, ...]
    accepted: bool
    capped: bool = False

    @property
    def n_consistent(self) -> int:
        return int(sum(self.consistent))

    @property
    def n_inconsistent(self) -> int:
        return len(self.consistent) - self.n_consistent


def increase_boundaries(boxes: BoxUnion, factor: ArrayLike = 1.2, margin: ArrayLike = 0.0,
                        domain: tuple[ArrayLike, ArrayLike] | None = None) -> BoxUnion:
    r"""``increaseBoundaries`` of Algorithm 5 (not defined in the thesis).

    Enlarge every box about its centre by ``factor >= 1`` plus ``margin``, clipped to
    ``domain``. Repeated rejections therefore grow the belief geometrically until the data
    fit again.

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    factor : float or array_like, shape (3,), optional
        The enlargement factor(s), each >= 1 (default 1.2).
    margin : float or array_like, shape (3,), optional
        The additive enlargement(s), mm, mm, rad, each >= 0 (default 0).
    domain : pair of array_like, shape (3,), optional
        ``(lower, upper)`` of ``(x, y, alpha)`` to clip to (default None: no clipping).

    Returns
    -------
    BoxUnion
        The enlarged boxes (:func:`enlarge_boxes`).

    Raises
    ------
    ValueError
        If an argument is out of range or invalid, or the boxes grow beyond the float range.
    """
    f = _per_axis("factor", factor, 1.0, " (an enlargement)")
    m = _margin("margin", margin)
    try:
        return enlarge_boxes(boxes, f, m, domain)
    except ValueError as exc:
        if "lam" not in str(exc):
            raise
        raise ValueError(f"factor = {v.show(f)}, margin = {v.show(m)} enlarge the boxes "
                         "beyond the float range") from None


class _Chain:
    """The running intersection of :func:`consistent_integration`, capped as the compiled
    step caps it: an intersection of more than ``cap`` boxes is reduced to ``keep`` boxes
    (:func:`reduce_boxes`, conservative); ``capped`` records that it happened."""

    def __init__(self, cap: int, keep: int) -> None:
        self.cap, self.keep, self.capped = cap, keep, False

    def __call__(self, s: BoxUnion, c: BoxUnion) -> BoxUnion:
        t = s.intersect(c)
        if t.n > self.cap:
            t, _ = reduce_boxes(t, self.keep)
            self.capped = True
        return t


def _max_consistent_subset(prediction: BoxUnion, constraints: Sequence[BoxUnion],
                           consistent: Sequence[bool], budget: int, chain: _Chain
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
                s = chain(s, constraints[i])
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
    s, used_c = prediction, []
    for i in idx:
        t = chain(s, constraints[i])
        used_c.append(not t.is_empty)
        if not t.is_empty:
            s = t
    if not any(used_c):
        return None
    used_set = {i for i, u in zip(idx, used_c) if u}
    return s, tuple(i in used_set for i in range(n))


def consistent_integration(prediction: BoxUnion, constraints: Sequence[BoxUnion], *,
                           subset: Literal["all", "maximal"] = "maximal",
                           factor: ArrayLike = 1.2, margin: ArrayLike = 0.0,
                           domain: tuple[ArrayLike, ArrayLike] | None = None,
                           budget: int = 256, max_boxes: int = 60,
                           chain_cap: int = MAX_INTEGRATION_BOXES) -> IntegrationResult:
    r"""Algorithm 5 (consistent integration / "Sensor Constraints Propagation").

    ``subset="all"`` is the algorithm as printed: ``S = C_z1 n ... n C_zn``; if
    ``S n C^_t != empty`` the belief is ``C^_t n S``, otherwise ``increaseBoundaries(C^_t)``.
    A single false percept thus rejects the whole frame. ``subset="maximal"`` is what the text
    before the algorithm describes: first a maximal consistent subset of the sensor
    constraints, propagated together and with the prediction (here: the largest subset whose
    intersection with the prediction is non-empty -- searched exhaustively within ``budget``
    intersections, then greedily); only if no percept fits are the boundaries increased.

    The intersection ``C^_t n S`` is computed from the prediction outwards (the same set as
    ``S`` first, but the box counts stay small). As in the compiled step of
    :class:`ConstraintLocator`, a running intersection of more than
    ``max(chain_cap, 2 n_prediction)`` boxes is reduced (conservatively, :func:`reduce_boxes`)
    to ``max(max_boxes, chain_cap // 2, n_prediction)`` boxes, and the result says so
    (``capped``): the intersections of many ambiguous percepts (each line constraint of
    the symmetric field doubles the count) then cannot multiply beyond memory.
    ``max_boxes=60, chain_cap=240`` are the locator's defaults.

    Parameters
    ----------
    prediction : BoxUnion
        The prediction ``C^_t`` (k = 3).
    constraints : sequence of BoxUnion
        The percept constraints ``C_z1, ..., C_zn`` (k = 3).
    subset : {"maximal", "all"}, optional
        Which constraints are propagated (default ``"maximal"``).
    factor : float or array_like, shape (3,), optional
        Factor(s) of ``increaseBoundaries``, each >= 1 (default 1.2).
    margin : float or array_like, shape (3,), optional
        Additive part(s) of ``increaseBoundaries``, mm, mm, rad, each >= 0 (default 0).
    domain : pair of array_like, shape (3,), optional
        ``(lower, upper)`` of ``(x, y, alpha)`` that ``increaseBoundaries`` clips to
        (default None).
    budget : int, optional
        Intersections the exhaustive search may try before it turns greedy, >= 0
        (default 256).
    max_boxes : int, optional
        The least number of boxes a capped intersection is reduced to, in ``[1, MAX_COUNT]``
        (default 60, the locator's).
    chain_cap : int, optional
        The box count beyond which a running intersection is reduced, in
        ``[2, MAX_INTEGRATION_BOXES]`` (default ``MAX_INTEGRATION_BOXES`` = 4096).

    Returns
    -------
    IntegrationResult
        The new belief and, per constraint, whether it was used and whether it is
        consistent with the prediction; ``capped`` if an intersection was reduced.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of range (``chain_cap`` above
        ``MAX_INTEGRATION_BOXES`` included).
    """
    pred = as_box_union("prediction", prediction, k=3)
    v.choice("subset", subset, ("all", "maximal"))
    cons = [as_box_union(f"constraints[{i}]", c, k=3)
            for i, c in enumerate(v.sequence("constraints", constraints, "a sequence of BoxUnion"))]
    budget = v.integer("budget", budget, minimum=0)
    keep_min = v.integer("max_boxes", max_boxes, minimum=1, maximum=MAX_COUNT)
    cap = v.integer("chain_cap", chain_cap, minimum=2, maximum=MAX_INTEGRATION_BOXES)
    chain = _Chain(max(cap, 2 * pred.n), max(keep_min, cap // 2, pred.n))
    _lam("factor", factor)
    _margin("margin", margin)
    if domain is not None:
        v.pose_domain("domain", domain)
    consistent = tuple(not pred.intersect(c).is_empty for c in cons)
    n = len(cons)
    if n == 0:
        return IntegrationResult(pred, (), (), True)
    if subset == "all":
        s = pred
        for c in cons:
            s = chain(s, c)
            if s.is_empty:
                break
        if not s.is_empty:
            return IntegrationResult(s, (True,) * n, consistent, True, chain.capped)
    else:
        found = _max_consistent_subset(pred, cons, consistent, budget, chain)
        if found is not None:
            return IntegrationResult(found[0], found[1], consistent, True, chain.capped)
    try:
        grown = increase_boundaries(pred, factor, margin, domain)
    except ValueError as exc:
        raise ValueError(f"factor and margin: {exc}") from None
    return IntegrationResult(grown, (False,) * n, consistent, False, chain.capped)


def idr(n_inconsistent: int, n_consistent: int) -> float:
    r"""The inconsistent data ratio (4.35), ``IDR = #inconsistent / #consistent``.

    (4.35) is undefined when no percept is consistent; here: ``inf`` if some percept is
    inconsistent and none consistent, ``0`` if there are no percepts at all (no evidence of
    inconsistency).

    Parameters
    ----------
    n_inconsistent : int
        Number of inconsistent percepts, >= 0.
    n_consistent : int
        Number of consistent percepts, >= 0.

    Returns
    -------
    float
        The ratio, >= 0, or ``inf``.

    Raises
    ------
    ValueError
        If a count is not an integer >= 0, or the ratio is beyond the float range.
    """
    n_inconsistent = v.integer("n_inconsistent", n_inconsistent, minimum=0)
    n_consistent = v.integer("n_consistent", n_consistent, minimum=0)
    if n_consistent == 0:
        return math.inf if n_inconsistent > 0 else 0.0
    try:
        return n_inconsistent / n_consistent
    except OverflowError:                       # 10**400 / 1: beyond the float range
        raise ValueError(f"n_inconsistent / n_consistent = {v.show(n_inconsistent)} / "
                         f"{n_consistent} is beyond the float range") from None


# ------------------------------------------------------------------ §4.2.4 the estimate


def components(boxes: BoxUnion) -> list[NDArray[np.intp]]:
    """Connected components of a union of boxes.

    (Closed boxes; touching boxes are connected; headings are periodic, so a box ending at
    +pi touches one starting at -pi.)

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).

    Returns
    -------
    list of numpy.ndarray of numpy.intp
        Per component, the indices of its boxes in ``boxes`` (empty for no boxes).

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3.
    """
    boxes = as_box_union("boxes", boxes, k=3)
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

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).

    Returns
    -------
    Pose2D
        The estimate ``(x, y, alpha)`` (mm, mm, rad).

    Raises
    ------
    ValueError
        For an empty belief (there is no estimate), or if ``boxes`` is not a BoxUnion with
        k = 3.
    """
    boxes = as_box_union("boxes", boxes, k=3)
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
    """Area (mm^2) of the union's projection onto the field.

    The quality measure of the Nao experiment (figure 4.11).

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).

    Returns
    -------
    float
        The area of the union of the boxes' ``(x, y)`` rectangles, mm^2 (0 if empty).

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3.
    """
    boxes = as_box_union("boxes", boxes, k=3)
    if boxes.is_empty:
        return 0.0
    return BoxUnion(boxes.bounds[:, :2, :]).union_volume()


# ------------------------------------------------------------------ the box budget


def reduce_boxes(boxes: BoxUnion, max_boxes: int) -> tuple[BoxUnion, float]:
    r"""Keep a belief within ``max_boxes`` boxes, conservatively (the result covers the input).

    Boxes contained in another box are dropped first (the set is unchanged). If there are
    still too many, the pair of boxes whose interval hull (3.40) adds the least volume to
    their union, ``|H_I(C, D)| - |C| - |D| + |C n D|`` (volumes regularised by 1 mm, 1 mm,
    1 mrad per side so that flat boxes count), is replaced by the hull, until the budget
    holds (:func:`worldmodel.localization.constraint_kernels.reduce_box_array`).

    Unlike Algorithm 3 with (3.41), which compares the hull of an *already grown* box with
    ``delta`` times its union with the next one -- so that merges cascade and a ring of a
    hundred cells can end as a few boxes many times its volume -- every merge here is ranked
    by the volume it adds, measured on the boxes as they are, and only as many merges are done
    as the budget needs.

    Parameters
    ----------
    boxes : BoxUnion
        The belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).
    max_boxes : int
        The budget, in ``[1, MAX_COUNT]``.

    Returns
    -------
    reduced : BoxUnion
        At most ``max_boxes`` boxes covering ``boxes``.
    added : float
        The volume the merges added (mm^2 rad), an upper bound of the growth of the union.

    Raises
    ------
    ValueError
        If ``boxes`` is not a BoxUnion with k = 3, or ``max_boxes`` is out of range.
    """
    boxes = as_box_union("boxes", boxes, k=3)
    max_boxes = v.integer("max_boxes", max_boxes, minimum=1, maximum=MAX_COUNT)
    if boxes.n == 0:
        return boxes, 0.0
    b = np.ascontiguousarray(boxes.bounds, dtype=float).copy()
    out, n, added = bk.reduce_box_array(b, boxes.n, max_boxes)
    return BoxUnion._trusted(out[:n].copy()), float(added)


# ------------------------------------------------------------------ the locator


class StepInfo:
    """Diagnostics of one :meth:`ConstraintLocator.step` (for the figures and the harness).

    Attributes
    ----------
    n_percepts, n_consistent, n_inconsistent
        Percepts of the frame; those whose constraint meets the prediction, and those whose
        (non-empty) constraint does not -- the counts of (4.35).
    idr
        The frame's inconsistent data ratio (4.35) (:func:`idr`).
    accepted
        False if the data were rejected and the boundaries increased (Algorithm 5).
    switched
        True if the IDR switch added the inconsistent data as a possible position (§4.2.3).
    recovered
        True if the prediction left the carpet (e.g. an odometry jump) and the locator
        restarted from the whole field (global localization) instead of failing.
    used, consistent
        Per percept: intersected into the belief; meets the prediction.
    contradicted
        True if the frame's data contradict the prediction: the data were rejected, or a
        percept misses the prediction, or a percept that meets it on its own was left out
        because it contradicts the others within it (the maximal consistent subset). When the
        odometry errs beyond the prediction's enlargement, this is how the step says so --
        as far as the data show it.
    n_boxes, n_boxes_before_budget
        Boxes of the belief after and before the box budget (:func:`reduce_boxes`).
    budget_added
        Volume the box budget added this step (mm^2 rad; an upper bound).
    area
        Area (mm^2) of the belief's projection onto the field (computed when first read).
    percept_boxes
        The percepts' constraints as boxes over the whole field (computed when first read).

    Parameters
    ----------
    locator : ConstraintLocator
        The locator after the step (its belief and its percept constraints).
    percepts : sequence of LinePercept or LandmarkPercept
        The step's percepts.
    raw : numpy.ndarray
        The info vector of :func:`worldmodel.localization.constraint_kernels.constraint_step`
        (empty before the first step); not validated.
    """

    def __init__(self, locator: "ConstraintLocator", percepts: Sequence[Percept],
                 raw: Array) -> None:
        self._locator = locator
        self._percepts = tuple(percepts)
        self.n_percepts = n = len(self._percepts)
        flags = raw[bk.N_INFO:] > 0.5 if raw.size else np.zeros(0, dtype=bool)
        used, consistent = flags[:n], flags[n:2 * n]
        if raw.size:
            self.n_consistent = int(raw[bk.O_N_CONS])
            self.n_inconsistent = int(raw[bk.O_N_INC])
            self.accepted = bool(raw[bk.O_ACCEPTED])
            self.switched = bool(raw[bk.O_SWITCHED])
            self.recovered = bool(raw[bk.O_RECOVERED])
            self.n_boxes_before_budget = int(raw[bk.O_N_PRE])
            self.budget_added = float(raw[bk.O_ADDED])
        else:
            self.n_consistent = self.n_inconsistent = 0
            self.accepted, self.switched, self.recovered = True, False, False
            self.n_boxes_before_budget = locator.boxes.n
            self.budget_added = 0.0
        self.used = tuple(bool(u) for u in used)
        self.consistent = tuple(bool(c) for c in consistent)
        self.idr = idr(self.n_inconsistent, self.n_consistent)
        self.n_boxes = locator.boxes.n
        self._area: float | None = None
        self._percept_boxes: list[BoxUnion] | None = None
        self._belief = locator.boxes

    @property
    def area(self) -> float:
        if self._area is None:
            self._area = xy_area(self._belief)
        return self._area

    @property
    def percept_boxes(self) -> list[BoxUnion]:
        if self._percept_boxes is None:
            self._percept_boxes = [self._locator.percept_constraint(p) for p in self._percepts]
        return self._percept_boxes

    @property
    def contradicted(self) -> bool:
        return (not self.accepted or self.n_inconsistent > 0
                or any(c and not u for c, u in zip(self.consistent, self.used)))

    def __repr__(self) -> str:
        return (f"StepInfo(n_percepts={self.n_percepts}, n_consistent={self.n_consistent}, "
                f"n_inconsistent={self.n_inconsistent}, accepted={self.accepted}, "
                f"switched={self.switched}, recovered={self.recovered}, "
                f"n_boxes={self.n_boxes})")


_MODES = {"greedy": bk.MODE_GREEDY, "all": bk.MODE_ALL, "maximal": bk.MODE_MAXIMAL}
_ESTIMATORS = ("centre", "point")




def _nearest_in_box(m: Array, box: Array) -> tuple[Array, Array]:
    """The point of ``box`` ((3, 2) bounds) nearest to pose ``m`` per axis, the heading taken
    modulo 2 pi (of the representatives m, m -+ 2 pi the one nearest to its clipped value),
    and the difference (point - m)."""
    xy = np.clip(m[:2], box[:2, 0], box[:2, 1])
    reps = m[2] + TWO_PI * np.array([-1.0, 0.0, 1.0])
    clipped = np.clip(reps, box[2, 0], box[2, 1])
    k = int(np.argmin(np.abs(clipped - reps)))
    point = np.array([xy[0], xy[1], clipped[k]])
    return point, np.array([xy[0] - m[0], xy[1] - m[1], clipped[k] - reps[k]])


def _ekf_step(m: Array, P: Array, H: Array, r: Array, R: Array) -> tuple[Array, Array]:
    """The extended Kalman filter's update, Joseph form:
    ``K = P H^T (H P H^T + R)^-1``, ``m + K r``, ``(I - K H) P (I - K H)^T + K R K^T``."""
    S = H @ P @ H.T + R
    if not np.linalg.det(S) > 0.0:
        return m, P
    K = P @ H.T @ np.linalg.inv(S)
    m = m + K @ r
    m[2] = wrap_angle(m[2])
    A = np.eye(3) - K @ H
    return m, A @ P @ A.T + K @ R @ K.T


def point_filter_reference(state: Array, boxes: Array, dx: float, dy: float, da: float,
                           percepts: Array, used: Array, table: Array, landmarks: Array,
                           params: NDArray[np.void], restart: bool, centre: Array,
                           hull: Array) -> tuple[Array, Array]:
    r"""The constraint locator's point estimate, in numpy: the independent check of the
    compiled :func:`~worldmodel.localization.constraint_kernels.point_filter` (beyond the
    thesis, which leaves the choice of a point in the constraint open, §4.4).

    An extended Kalman filter on the pose, held inside the constraint: predict with the
    odometry (:math:`m \circ o`, :math:`P \leftarrow F P F^T + Q`, the motion noise of the
    particle filter); restart at the thesis' estimate when the belief was reset or is wide
    (:data:`~worldmodel.localization.constraint_kernels.POINT_FILTER_RESTART_WIDTH`) or the
    prediction lies outside it by more than three times the gate; update with each percept
    the integration used (the best-matching field line, the nearest landmark of its colour;
    residuals weighted with :math:`\sigma = \varepsilon / k`, outliers past the chi^2 gate
    skipped); project into the nearest box (Mahalanobis) if the pose left the belief.

    Parameters
    ----------
    state : ndarray, shape (13,)
        ``(initialised, m_x, m_y, m_alpha, P (9 entries))``, as the compiled filter keeps it
        (not changed here).
    boxes : ndarray, shape (n, 3, 2)
        The belief after the step.
    dx, dy, da : float
        The odometry increment (robot frame; mm, mm, rad).
    percepts : ndarray, shape (p, 5)
        The frame's percepts, packed (:func:`worldmodel.localization.percepts.pack_percepts`).
    used : ndarray of bool, shape (p,)
        Which percepts the integration used.
    table, landmarks : ndarray
        The field's line table and landmark table.
    params : numpy.ndarray
        The step's parameters, a record of
        :data:`~worldmodel.localization.constraint_kernels.STEP_PARAMS` (shape ``(1,)``).
    restart : bool
        Whether the belief was reset or re-seeded in this step.
    centre : ndarray, shape (3,)
        The thesis' estimate (:func:`~worldmodel.localization.constraint_kernels.centre_estimate`).
    hull : ndarray, shape (3, 2)
        The hull of its component.

    Returns
    -------
    state : ndarray, shape (13,)
        The new state; ``state[1:4]`` is the estimate ``(x, y, alpha)``.
    P : ndarray, shape (3, 3)
        The new covariance (also in ``state[4:]``).
    """
    rec = params[0]
    tol, k = np.asarray(rec["tolerances"]), float(rec["k_sigma"])
    sigma = tol / k
    eps_t = tol[3]
    gate = float(rec["gate"])
    m = np.array(state[1:4], dtype=float)
    P = np.array(state[4:13], dtype=float).reshape(3, 3)
    width = np.asarray(rec["restart_width"])
    extent = hull[:, 1] - hull[:, 0]
    wide = extent[0] > width[0] or extent[1] > width[0] or extent[2] > width[1]
    tracking = state[0] > 0.5 and not restart and not wide
    if tracking:
        c, s = math.cos(m[2]), math.sin(m[2])
        F = np.array([[1.0, 0.0, -s * dx - c * dy], [0.0, 1.0, c * dx - s * dy],
                      [0.0, 0.0, 1.0]])
        m = m + np.array([c * dx - s * dy, s * dx + c * dy, 0.0])
        m[2] = wrap_angle(m[2] + da)
        mo = np.asarray(rec["motion"])
        dist = math.hypot(dx, dy)
        q_xy = mo[0] / math.sqrt(3.0) + mo[2] * dist
        q_a = mo[1] / math.sqrt(3.0) + mo[3] * abs(da) + mo[4] * dist
        P = F @ P @ F.T + np.diag([q_xy ** 2, q_xy ** 2, q_a ** 2])
        Pi = np.linalg.inv(P)
        d2 = min(float(d @ Pi @ d) for d in (_nearest_in_box(m, b)[1] for b in boxes))
        tracking = d2 <= 3.0 * gate
    if not tracking:
        m = np.array(centre, dtype=float)
        half = 0.5 * extent
        P = np.diag(np.maximum(half, [10.0, 10.0, 0.01]) ** 2 / 3.0)
    for row in np.asarray(percepts)[np.asarray(used, dtype=bool)]:
        if row[0] < 0.5:                                    # a line percept
            sd = sigma[0] + sigma[1] * row[1]
            g0 = table[:, 0] - (table[:, 6] * m[0] + table[:, 7] * m[1])
            side = np.where(g0 >= 0, 1.0, -1.0)
            u = table[:, 4] * m[0] + table[:, 5] * m[1]
            ends = np.sort(side[:, None] * (table[:, 2:4] - u[:, None]), axis=1)
            cost = (((row[1] - np.abs(g0)) / sd) ** 2
                    + (wrap_angle(row[2] - (table[:, 1] + side * math.pi / 2 - m[2]))
                       / sigma[2]) ** 2
                    + (np.maximum(0.0, (ends[:, 0] - eps_t) - row[3]) / sigma[3]) ** 2
                    + (np.maximum(0.0, row[4] - (ends[:, 1] + eps_t)) / sigma[3]) ** 2)
            best = int(np.argmin(cost))
            if not cost[best] <= gate:
                continue
            et, s_ = table[best, 6:8], side[best]
            H = np.array([[-s_ * et[0], -s_ * et[1], 0.0], [0.0, 0.0, -1.0]])
            r = np.array([row[1] - abs(g0[best]),
                          wrap_angle(row[2] - (table[best, 1] + s_ * math.pi / 2 - m[2]))])
            R = np.diag([sd ** 2, sigma[2] ** 2])
        else:                                               # a landmark percept
            sd = sigma[4] + sigma[5] * row[1]
            same = landmarks[landmarks[:, 2] == row[3]]
            if not len(same):
                continue
            d = same[:, :2] - m[:2]
            cost = (((row[1] - np.hypot(d[:, 0], d[:, 1])) / sd) ** 2
                    + (wrap_angle(row[2] - (np.arctan2(d[:, 1], d[:, 0]) - m[2]))
                       / sigma[6]) ** 2)
            best = int(np.argmin(cost))
            if not cost[best] <= gate:
                continue
            ddx, ddy = d[best]
            rr2 = max(ddx * ddx + ddy * ddy, 1.0)
            rr = math.sqrt(rr2)
            H = np.array([[-ddx / rr, -ddy / rr, 0.0], [ddy / rr2, -ddx / rr2, -1.0]])
            r = np.array([row[1] - rr, wrap_angle(row[2] - (math.atan2(ddy, ddx) - m[2]))])
            R = np.diag([sd ** 2, sigma[6] ** 2])
        m, P = _ekf_step(m, P, H, r, R)
    inside = any(np.all((b[:2, 0] <= m[:2]) & (m[:2] <= b[:2, 1]))
                 and any(b[2, 0] <= m[2] + k2 * TWO_PI <= b[2, 1] for k2 in (-1, 0, 1))
                 for b in boxes)
    if not inside:
        Pi = np.linalg.inv(P)
        near = [_nearest_in_box(m, b) for b in boxes]
        point, _ = min(near, key=lambda pd: float(pd[1] @ Pi @ pd[1]))
        m = np.array([point[0], point[1], wrap_angle(point[2])])
    return np.concatenate(([1.0], m, P.ravel())), P

def _vec(values) -> Array:
    """A contiguous float64 vector, as the compiled step's record holds them."""
    return np.ascontiguousarray(np.asarray(values, dtype=np.float64).ravel())

class ConstraintLocator:
    r"""Constraint-based localization on a field (thesis §4.2; the "MCI" locator of §4.3).

    Parameters
    ----------
    field : Field
        The :class:`~worldmodel.core.field.Field`.
    tol : Tolerances, optional
        The percept tolerances epsilon (:class:`~worldmodel.localization.percepts.Tolerances`;
        default ``Tolerances()``).
    lam : float or array_like, shape (3,), optional
        Enlargement factor(s) ``lambda >= 1`` of the prediction (4.33), scalar or per axis
        (default 1).
    margin : float or array_like, shape (3,), optional
        The fixed part of the additive enlargement per step (mm, mm, rad; each >= 0),
        modelling the odometry's error that does not grow with the motion. Default: the
        bound of the ``motion`` model's uniform part in the world frame,
        ``(sqrt(2) xy, sqrt(2) xy, angle)`` -- (7.1 mm, 7.1 mm, 0.005 rad) for the default
        model. (Before the enlargement grew with the motion the default was a fixed
        (15, 15, 0.02).)
    odometry_k : float, optional
        The enlargement that grows with the motion (beyond the thesis,
        :func:`odometry_margin`): each step adds ``odometry_k`` standard deviations of the
        ``motion`` model's slip -- proportional to the distance walked and the angle turned --
        to ``margin``; in [0, ``MAX_ODOMETRY_K``] (default 3; 0: the fixed margin alone, which
        loses the truth of a robot walking 0.6 m and turning 0.6 rad per frame).
    integration : {"maximal", "all", "greedy"}, optional
        ``"maximal"`` (Algorithm 5 with the maximal consistent subset, default), ``"all"``
        (Algorithm 5 as printed) or ``"greedy"`` (Algorithm 4).
    grow : float or array_like, shape (3,), optional
        Factor of ``increaseBoundaries``, each >= 1 (default 1.25).
    grow_margin : float or array_like, shape (3,), optional
        Its additive part (mm, mm, rad; each >= 0, default (50, 50, 0.05)).
    idr_threshold : float, optional
        The switch of §4.2.3: when the IDR summed over the last ``idr_window`` frames
        exceeds ``idr_threshold`` (> 0, default 1), the intersection of the current
        inconsistent percept constraints (if not empty) is added to the belief as a possible
        position.
    idr_window : int, optional
        The frames of the switch's window, in ``[1, MAX_WINDOW]`` (default 5).
    max_boxes : int, optional
        Box budget, in ``[1, MAX_COUNT]`` (default 60): beyond ``max_boxes`` boxes the
        belief is reduced by :func:`reduce_boxes` (conservative; the volume it adds is
        reported in :attr:`info`).
    chain_cap : int, optional
        At least 2. Inside an integration, a running intersection with more than
        ``chain_cap`` boxes (default ``4 max_boxes``) and more than twice the prediction's
        boxes is reduced the same way, to ``max(max_boxes, chain_cap // 2)`` boxes or the
        prediction's size: the intersections of fine covers then cannot multiply.
    subset_budget : int, optional
        Intersections the exhaustive search of the maximal consistent subset may spend
        before it falls back to greedy integration, in ``[1, MAX_COUNT]`` (default 256).
    line_pieces : int, optional
        Resolution of the oblique-line constraint covers: boxes per line, in
        ``[1, MAX_PIECES]`` (default 2).
    cell : float, optional
        Resolution of the landmark constraint covers: the cell side, mm, > 0 (default 250).
    estimator : {"centre", "point"}, optional
        ``"centre"``: the thesis' estimate (§4.2.4), the centre of the largest component;
        ``"point"``: the point filter (beyond the thesis), a pose tracked with the odometry,
        corrected by the percepts the integration used and kept inside the constraint. Both
        are computed every step (:attr:`centre_estimate`, :attr:`point_estimate`); this
        chooses what :meth:`step` returns.
    motion : MotionNoise, optional
        Motion noise of the point filter: the particle filter's
        :class:`~worldmodel.localization.particle_filter.MotionNoise` (same model and
        defaults, so that both locators assume the same odometry).
    initial : BoxUnion or Pose2D, optional
        Start belief (a :class:`BoxUnion`, or a :class:`Pose2D` known exactly); default the
        whole field. It must meet the field's domain.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range, or ``initial`` misses the
        field's domain.
    """

    def __init__(self, field: Field, tol: Tolerances | None = None, *,
                 lam: ArrayLike = 1.0, margin: ArrayLike | None = None,
                 odometry_k: float = 3.0,
                 integration: Literal["maximal", "all", "greedy"] = "maximal",
                 grow: ArrayLike = 1.25, grow_margin: ArrayLike = (50.0, 50.0, 0.05),
                 idr_threshold: float = 1.0, idr_window: int = 5,
                 max_boxes: int = 60, chain_cap: int | None = None, subset_budget: int = 256,
                 line_pieces: int = 2, cell: float = 250.0,
                 estimator: Literal["centre", "point"] = "centre",
                 motion: MotionNoise | None = None,
                 initial: BoxUnion | Pose2D | None = None) -> None:
        v.instance("field", field, Field, "a worldmodel.core.field.Field")
        v.choice("integration", integration, ("maximal", "all", "greedy"))
        v.choice("estimator", estimator, _ESTIMATORS)
        self.field = field
        self.tol = tol if tol is not None else Tolerances()
        if not isinstance(self.tol, Tolerances):
            raise ValueError(f"tol must be a Tolerances, got {type(tol).__name__}")
        self.lam = _lam("lam", lam)
        self.motion = motion if motion is not None else MotionNoise()
        if not isinstance(self.motion, MotionNoise):
            raise ValueError(f"motion must be a particles.MotionNoise, got {type(motion).__name__}")
        if margin is None:
            xy = math.sqrt(2.0) * self.motion.xy
            margin = (xy, xy, self.motion.angle)
        self.margin = _margin("margin", margin)
        self.odometry_k = v.in_range("odometry_k", odometry_k, 0.0, MAX_ODOMETRY_K)
        self.integration = integration
        self.grow = _lam("grow", grow)
        self.grow_margin = _margin("grow_margin", grow_margin)
        self.idr_threshold = v.positive_scalar("idr_threshold", idr_threshold)
        self.idr_window = v.integer("idr_window", idr_window, minimum=1, maximum=MAX_WINDOW)
        self.max_boxes = v.integer("max_boxes", max_boxes, minimum=1, maximum=MAX_COUNT)
        self.chain_cap = (4 * self.max_boxes if chain_cap is None
                          else v.integer("chain_cap", chain_cap, minimum=2, maximum=MAX_COUNT))
        self.subset_budget = v.integer("subset_budget", subset_budget, minimum=1, maximum=MAX_COUNT)
        self.line_pieces = v.integer("line_pieces", line_pieces, minimum=1, maximum=MAX_PIECES)
        self.cell = v.positive_scalar("cell", cell)
        self.estimator = estimator
        self.domain = field.domain
        # the arrays the compiled step reads
        self._colours = {c: i for i, c in enumerate(field.colours)}
        self._table = bk.line_table(field)
        self._landmarks = np.ascontiguousarray(field.landmark_table())
        mo = self.motion
        lo, hi = self.domain
        self._params = bk.step_params(
            lam=_vec(self.lam), margin=_vec(self.margin),
            odometry_bound=_vec(self.odometry_k * np.array(
                [mo.slip_translation, mo.slip_rotation, mo.slip_drift])),
            grow=_vec(self.grow),
            grow_margin=_vec(self.grow_margin), domain_lo=_vec(lo), domain_hi=_vec(hi),
            idr_threshold=float(self.idr_threshold), landmark_cell=float(self.cell),
            tolerances=_vec(self.tol.as_array()), k_sigma=float(self.tol.k_sigma),
            motion=_vec((mo.xy, mo.angle, mo.slip_translation, mo.slip_rotation,
                         mo.slip_drift)),
            gate=bk.POINT_FILTER_GATE, restart_width=_vec(bk.POINT_FILTER_RESTART_WIDTH),
            mode=_MODES[integration], max_boxes=int(self.max_boxes),
            pieces=int(self.line_pieces), window=int(self.idr_window),
            budget=int(self.subset_budget), chain_cap=int(self.chain_cap))
        self._initial = initial
        self.reset()

    # -- state
    def reset(self, initial: BoxUnion | Pose2D | None = None) -> None:
        """Start again: from ``initial``, else the constructor's, else the whole field.

        From ``initial`` (a belief, or a pose known exactly), else from the value given to
        the constructor, else the whole field (global localization).

        Parameters
        ----------
        initial : BoxUnion or Pose2D, optional
            The start belief (k = 3) or pose (mm, mm, rad), clipped to the domain
            (default None).

        Raises
        ------
        ValueError
            If ``initial`` is not a BoxUnion with k = 3 or a Pose2D, or misses the domain.
        """
        init = initial if initial is not None else self._initial
        lo, hi = self.domain
        if init is None:
            start = BoxUnion.box(lo, hi)
        elif isinstance(init, Pose2D):
            p = np.array(init.as_tuple())
            start = clip_to_domain(BoxUnion.box(p, p), self.domain)
        else:
            start = clip_to_domain(as_box_union("initial", init, k=3), self.domain)
        if start.is_empty:
            raise ValueError("initial must meet the field's domain (the carpet x [-pi, pi]), "
                             f"got {init!r}")
        self._b = np.ascontiguousarray(start.bounds, dtype=float).copy()
        self._n = start.n
        self._pred: tuple[Array, int] = (self._b, self._n)
        self._boxes: BoxUnion | None = start
        self._hist = np.full((self.idr_window, 2), -1, dtype=np.int64)
        self._pf = np.zeros(13)
        cx, cy, ca, _ = bk.centre_estimate(self._b, self._n)
        self._centre = Pose2D._unchecked(float(cx), float(cy), float(ca))
        self._point = self._centre
        self._info_raw: tuple[Array, Sequence[Percept]] = (np.zeros(0), ())
        self._info: StepInfo | None = None

    def set_belief(self, boxes: BoxUnion) -> None:
        r"""Replace the belief :math:`C^B_t` by ``boxes`` (clipped to the domain); the next
        :meth:`step` predicts from it.

        For a model that contracts the belief by constraints of its own between two steps
        (the joint robot-and-ball loop of :func:`worldmodel.further.joint_models.joint_run`, beyond
        the thesis). Unlike :meth:`reset` it keeps the IDR history of §4.2.3 and the point
        filter's state; :attr:`info` and :attr:`prediction` still describe the last step,
        the point estimate stays the last step's, the centre estimate (§4.2.4) is recomputed
        for the new belief. Nothing in the package's default paths calls it.

        Parameters
        ----------
        boxes : BoxUnion
            The new belief, boxes ``(x, y, alpha)`` (mm, mm, rad; k = 3).

        Raises
        ------
        ValueError
            If ``boxes`` is not a :class:`BoxUnion` with k = 3 or does not meet the domain.
        """
        start = clip_to_domain(as_box_union("boxes", boxes, k=3), self.domain)
        if start.is_empty:
            raise ValueError("boxes must meet the field's domain (the carpet x [-pi, pi]), "
                             "got an empty set")
        _ = self.info                      # the last step's record, before the belief changes
        self._b = np.ascontiguousarray(start.bounds, dtype=float).copy()
        self._n = start.n
        self._boxes = start
        cx, cy, ca, _n = bk.centre_estimate(self._b, self._n)
        self._centre = Pose2D._unchecked(float(cx), float(cy), float(ca))

    @property
    def boxes(self) -> BoxUnion:
        """The belief :math:`C^B_t` as a :class:`BoxUnion` (k = 3)."""
        if self._boxes is None:
            self._boxes = BoxUnion._trusted(self._b[:self._n])
        return self._boxes

    @property
    def prediction(self) -> BoxUnion:
        r"""The last step's prediction :math:`\hat C^B_t`."""
        b, n = self._pred
        return BoxUnion._trusted(b[:n])

    @property
    def info(self) -> StepInfo:
        """Diagnostics of the last step (:class:`StepInfo`)."""
        if self._info is None:
            raw, percepts = self._info_raw
            self._info = StepInfo(self, percepts, raw)
        return self._info

    @property
    def centre_estimate(self) -> Pose2D:
        """The thesis' estimate (§4.2.4) after the last step."""
        return self._centre

    @property
    def point_estimate(self) -> Pose2D:
        """The point filter's estimate after the last step (beyond the thesis)."""
        return self._point

    def percept_constraint(self, percept: Percept) -> BoxUnion:
        """The percept's constraint as boxes over the whole field.

        (:func:`worldmodel.localization.percept_constraints.percept_boxes`, the reference
        implementation of what the compiled step computes.)

        Parameters
        ----------
        percept : LinePercept or LandmarkPercept
            The percept.

        Returns
        -------
        BoxUnion
            The constraint's cover, boxes ``(x, y, alpha)`` (mm, mm, rad), with the
            locator's tolerances, ``line_pieces`` and ``cell``.

        Raises
        ------
        ValueError
            If ``percept`` is not a percept.
        """
        return percept_boxes(percept, self.field, self.tol, pieces=self.line_pieces,
                             cell=self.cell)

    def step_margin(self, odometry: Pose2D) -> Array:
        """The prediction's additive enlargement for this odometry step (mm, mm, rad).

        :func:`odometry_margin` with the locator's ``margin``, ``motion`` and ``odometry_k``
        -- what :meth:`step` adds to each moved box.

        Parameters
        ----------
        odometry : Pose2D
            The increment in the robot frame (mm, mm, rad).

        Returns
        -------
        numpy.ndarray
            Shape (3,).

        Raises
        ------
        ValueError
            If ``odometry`` is not a Pose2D of a step of at most ``MAX_STEP`` mm.
        """
        return odometry_margin(odometry, self.margin, self.motion, self.odometry_k)

    def step(self, odometry: Pose2D, percepts: Sequence[Percept]) -> Pose2D:
        """One prediction + correction step; returns the estimate.

        (By the ``estimator`` the locator was made with.)

        Parameters
        ----------
        odometry : Pose2D
            The increment since the last step in the robot frame (mm, mm, rad), a step of at
            most ``MAX_STEP`` mm.
        percepts : sequence of LinePercept or LandmarkPercept
            The frame's percepts.

        Returns
        -------
        Pose2D
            :attr:`point_estimate` for ``estimator="point"``, else :attr:`centre_estimate`.

        Raises
        ------
        ValueError
            If ``odometry`` is not a Pose2D of a step of at most ``MAX_STEP``, or
            ``percepts`` is not a sequence of percepts of the field's colours.
        """
        o = _check_motion("odometry", odometry)
        if isinstance(percepts, (str, bytes)) or not isinstance(percepts, Sequence):
            raise ValueError("percepts must be a sequence of LinePercept/LandmarkPercept, got "
                             f"{type(percepts).__name__}")
        packed = pack_percepts(percepts, self._colours)
        out = bk.constraint_step(self._b, self._n, o.x, o.y, o.alpha, packed, self._table,
                                 self._landmarks, self._params, self._hist, self._pf)
        b, n, pred, npred, raw = out
        self._b, self._n, self._pred = b, n, (pred, npred)
        self._boxes = None
        self._info = None
        self._info_raw = (raw, percepts)
        self._centre = Pose2D._unchecked(float(raw[bk.O_CX]), float(raw[bk.O_CX + 1]),
                                         float(raw[bk.O_CX + 2]))
        self._point = Pose2D._unchecked(float(raw[bk.O_BEST]), float(raw[bk.O_BEST + 1]),
                                        float(raw[bk.O_BEST + 2]))
        return self._point if self.estimator == "point" else self._centre

    def estimate(self) -> Pose2D:
        """The estimate of the last step (the start belief's centre before the first).

        Returns
        -------
        Pose2D
            :attr:`point_estimate` for ``estimator="point"``, else :attr:`centre_estimate`.
        """
        return self._point if self.estimator == "point" else self._centre

    def contains(self, pose: Pose2D) -> bool:
        """Whether the belief contains ``pose``, the heading taken modulo 2 pi.

        (A belief box ending at -pi contains a pose with heading +pi.)

        Parameters
        ----------
        pose : Pose2D
            The pose ``(x, y, alpha)`` (mm, mm, rad).

        Returns
        -------
        bool
            True if some box of the belief contains it.

        Raises
        ------
        ValueError
            If ``pose`` is not a Pose2D.
        """
        p = _check_pose("pose", pose)
        return bool(bk.contains_pose(self._b, self._n, p.x, p.y, p.alpha))
