r"""Boundary-refining covers: the package learns from a paving (chapter 5.4, beyond the thesis).

The thesis' covers (§4.1, :func:`~worldmodel.localization.percept_constraints.percept_boxes`)
tile a landmark's ring into cells of one fixed side and keep every cell whole, so they converge only
as fast as the cells shrink. An interval solver (Codac, chapter 5.4) contracts each box with
the exact relations and bisects only the boxes it cannot decide. This module does the same
with the package's own constraints, starting from the package's coarse covers:

* **interval inclusion tests** (:func:`landmark_box_test`, :func:`line_box_test`,
  :func:`percept_box_test`): for a box ``[x] x [y] x [alpha]`` the exact range of the
  distance to a landmark (4.10) and of the directions to it (4.11) give whether the box lies
  certainly inside the ring (4.12) and the bearing condition (4.13), certainly outside, or
  neither; for a line the signed distance ``g_0`` (4.18) and the shift ``u`` (4.21) are
  linear in the position, so their ranges are exact, and (4.28)-(4.30) are decided likewise.
  The bearing conditions (4.13) and (4.29) compare angles modulo ``2 pi``: the residual's
  range is brought next to 0 and compared with ``[-eps, eps] + 2 pi m`` for ``m = -1, 0, 1``.
  Every comparison keeps a relative slack (:data:`REL_SLACK` times the problem's scale, and
  :data:`REL_SLACK` rad): "inside" and "outside" are claimed only with that margin, so that
  the rounding of the float operations (round to nearest) cannot make a claim false.
* **contraction** (:func:`contract_boxes`): the headings of a box are cut to those that can
  meet the bearing condition from some position of the box, and the positions to the polar
  sector ``P - rho (cos phi, sin phi)`` of the ring's radii and the directions the headings
  allow (an interval version of the forward-backward contractor Codac builds from (4.12)
  and (4.13)); for axis-parallel lines the positions are cut to the rectangle of
  (4.28)/(4.30), for every line the headings to (4.29). Over the alternatives (which post,
  which line and side) the hull of the contracted boxes is kept.
* **refinement** (:func:`refine_frame`): contract, test, keep the boxes certainly inside
  whole, drop those certainly outside, bisect the undecided ones along their widest side
  (the heading weighted by ``alpha_scale``, see below; with :data:`ALPHA_SCALE` a width
  means mm in x and y and mrad in the heading, as Codac's) until they are at most ``width``
  wide. A box inside up to a
  shell of :data:`GRACE` slacks is kept whole too: no bisection removes so thin a shell (the
  rectangles the package builds for axis-parallel lines are such boxes, the constraint itself
  rounded outwards by a few ulps, chapter 4.1).
* **two frames and the odometry** (:func:`pull_back`, :func:`refine_odometry`): a box ``Q``
  of poses at the second frame can hold a solution only if some pose ``p`` of the first
  frame's set reaches it, ``q = p @ o + e`` with the error ``|e| <= bound`` (world frame, the
  package's additive margin; (4.33) only scales). :func:`pull_back` gives boxes holding every such ``p`` -- the heading
  interval of the pulled-back poses cut into ``heading_pieces`` slices, each with its own
  position box, which keeps the coupling of heading and position that a single bounding box
  loses. ``Q`` is contracted to the forward image (moved by the step, widened by the error
  bound) of the hull of the first frame's boxes within its slices -- dropped when there are
  none -- and it counts as inside when one pose of the first frame's exact set, certified by
  the inclusion test, is reached from every pose of ``Q`` with an error in the bound.

By default the heading is contracted, never bisected (``alpha_scale = 0``): the contraction
already keeps, per box, only the headings its positions need, which is what the package's
cells do; ``alpha_scale = ALPHA_SCALE`` bisects it as Codac does (chapter 5.4 measures both).

The forward counterpart, the corrected prediction (4.31)-(4.34) with heading slices, is
:func:`worldmodel.localization.constraint_locator.predict` with ``heading_pieces > 1``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.jit import njit
from worldmodel.core.field import Field, LineLandmark
from worldmodel.core.geometry import Pose2D, cos_range, wrap_angle
from worldmodel.constraints.intervals import BoxUnion, as_box_union
from worldmodel.localization.percept_constraints import (
    line_rectangle_corners, line_side_ranges, wrap_alpha_boxes,
)
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Percept, Tolerances,
)

__all__ = [
    "ALPHA_SCALE", "REL_SLACK", "GRACE", "INSIDE", "OUTSIDE", "UNDECIDED", "MAX_BOXES",
    "landmark_box_test", "line_box_test", "percept_box_test", "contract_boxes",
    "refine_frame", "pull_back", "odometry_box_test", "refine_odometry",
]

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: heading scale of the widths: 1 rad counts as 1000 (mrad), so that a width means mm in x
#: and y and mrad in the heading (as Codac's paving widths in chapter 5.4)
ALPHA_SCALE = 1000.0
#: the relative slack of every inclusion test (times the problem's scale in mm; in rad for
#: angles): claims hold with this margin, far above the rounding of the float operations
REL_SLACK = 1e-9
#: status of a box: certainly inside the constraint
INSIDE = 1
#: status of a box: certainly outside
OUTSIDE = -1
#: status of a box: neither could be shown
UNDECIDED = 0
#: the refinement keeps a box whole when it is inside the constraint up to a shell of
#: ``GRACE`` slacks (:data:`REL_SLACK`): the contraction cuts boxes to the constraint's
#: border plus the slack, and bisecting cannot remove a shell that thin (the package's
#: rectangles of axis-parallel lines, rounded outwards by a few ulps, are such boxes). The
#: public inclusion tests claim "inside" strictly.
GRACE = 4.0
#: the default box budget of a refinement: beyond it undecided boxes are kept unbisected
MAX_BOXES = 200_000

_TWO_PI = 2.0 * math.pi
_FULL = 10.0          # a direction range this wide (rad) stands for the full circle


# ---------------------------------------------------------------- validation




def _field(field: Any) -> Field:
    return v.instance("field", field, Field)


def _tol(tol: Any) -> Tolerances:
    return v.instance("tol", tol, Tolerances)


def _percept(name: str, percept: Any) -> Percept:
    return v.instance(name, percept, (LandmarkPercept, LinePercept),
                      "a LandmarkPercept or a LinePercept")


def _percepts(name: str, percepts: Any) -> list[Percept]:
    items = v.sequence(name, percepts, "a sequence of percepts")
    return [_percept(f"{name}[{i}]", p) for i, p in enumerate(items)]


def _width(width: Any) -> float:
    w = v.positive_scalar("width", width)
    if w < 1.0:
        raise ValueError(f"width must be >= 1 (mm / mrad), got {w!r}")
    return w


def _bound(bound: Any) -> Array:
    b = v.finite_array("bound", bound, shape=(3,))
    if np.any(b < 0) or np.any(b[:2] > 1e6) or b[2] > math.pi:
        raise ValueError(f"bound must be (e_x, e_y, e_alpha) with 0 <= e_x, e_y <= 1e6 mm "
                         f"and 0 <= e_alpha <= pi, got {v.show(b)}")
    return b.astype(float)


def _domain_clip(b: Array, field: Field) -> Array:
    """The boxes cut to the field's domain (empty ones dropped)."""
    lo, hi = field.domain
    out = b.copy()
    out[:, :, 0] = np.maximum(out[:, :, 0], lo)
    out[:, :, 1] = np.minimum(out[:, :, 1], hi)
    return out[np.all(out[:, :, 0] <= out[:, :, 1], axis=1)]


def _scale(field: Field, *extra: float) -> float:
    lo, hi = field.domain
    return float(np.max(np.abs(np.concatenate((lo[:2], hi[:2]))))) + sum(map(abs, extra))


# ---------------------------------------------------------------- angles


def _angle_status(t_lo: Array, t_hi: Array, eps: float, grace: float = 0.0
                  ) -> tuple[BoolArray, BoolArray]:
    """Whether every / no angle of ``[t_lo, t_hi]`` satisfies ``|wrap(t)| <= eps`` (the
    first claim for ``eps + grace``, see :data:`GRACE`)."""
    s = REL_SLACK
    if eps >= math.pi:
        return np.ones(t_lo.shape, dtype=bool), np.zeros(t_lo.shape, dtype=bool)
    with np.errstate(invalid="ignore", over="ignore"):
        full = ~(t_hi - t_lo + 2 * s < _TWO_PI)
        k = np.where(full, 0.0, np.round(0.5 * (t_lo + t_hi) / _TWO_PI))
        lo, hi = t_lo - _TWO_PI * k, t_hi - _TWO_PI * k
        inside = ~full & (lo >= -eps - grace + s) & (hi <= eps + grace - s)
        outside = ~full
        for m in (-1.0, 0.0, 1.0):
            c = _TWO_PI * m
            outside &= (hi < c - eps - s) | (lo > c + eps + s)
    return inside, outside


def _arc_cut(a0: Array, a1: Array, c0: Array, c1: Array) -> tuple[Array, Array, BoolArray]:
    """Hull of ``[a0, a1]`` ∩ ``([c0, c1] + 2 pi Z)`` elementwise (``a1 - a0 <= 2 pi + ...``);
    an arc at least ``2 pi`` wide leaves ``[a0, a1]`` as it is."""
    a0, a1, c0, c1 = np.broadcast_arrays(a0, a1, c0, c1)
    full = ~(c1 - c0 < _TWO_PI)
    k = np.where(full, 0.0, np.round((0.5 * (a0 + a1) - 0.5 * (c0 + c1)) / _TWO_PI))
    lo = np.full(a0.shape, np.inf)
    hi = np.full(a0.shape, -np.inf)
    for dm in (-1.0, 0.0, 1.0):
        sh = _TWO_PI * (k + dm)
        pl, ph = np.maximum(a0, c0 + sh), np.minimum(a1, c1 + sh)
        ok = pl <= ph
        lo = np.where(ok, np.minimum(lo, pl), lo)
        hi = np.where(ok, np.maximum(hi, ph), hi)
    lo = np.where(full, a0, lo)
    hi = np.where(full, a1, hi)
    return lo, hi, lo <= hi


# ---------------------------------------------------------------- landmarks (4.12), (4.13)


def _polar(b: Array, xp: float, yp: float, s: float
           ) -> tuple[Array, Array, Array, Array, BoolArray]:
    """Exact ranges over the boxes' positions of the distance to ``P`` (4.10) and of the
    direction ``atan2(y_P - y, x_P - x)`` (4.11) (unwrapped about the centre's direction;
    the full circle for a box containing ``P`` within the slack ``s``), outward by the
    slack."""
    XL, XH, YL, YH = b[:, 0, 0], b[:, 0, 1], b[:, 1, 0], b[:, 1, 1]
    dx_min = np.maximum(np.maximum(XL - xp, xp - XH), 0.0)
    dy_min = np.maximum(np.maximum(YL - yp, yp - YH), 0.0)
    dx_max = np.maximum(np.abs(XL - xp), np.abs(XH - xp))
    dy_max = np.maximum(np.abs(YL - yp), np.abs(YH - yp))
    dmin = np.maximum(np.hypot(dx_min, dy_min) - s, 0.0)
    dmax = np.hypot(dx_max, dy_max) + s
    contains = (XL - s <= xp) & (xp <= XH + s) & (YL - s <= yp) & (yp <= YH + s)
    phi_c = np.arctan2(yp - 0.5 * (YL + YH), xp - 0.5 * (XL + XH))
    corners = np.stack([np.arctan2(yp - cy, xp - cx) for cx in (XL, XH) for cy in (YL, YH)],
                       axis=-1)
    delta = wrap_angle(corners - phi_c[:, None])
    f_lo = np.where(contains, phi_c - _FULL, phi_c + delta.min(axis=1) - REL_SLACK)
    f_hi = np.where(contains, phi_c + _FULL, phi_c + delta.max(axis=1) + REL_SLACK)
    return dmin, dmax, f_lo, f_hi, contains


def _landmark_status(b: Array, xp: float, yp: float, d_lo: float, d_hi: float,
                     bearing: float, eps_b: float, s: float, grace: float
                     ) -> tuple[BoolArray, BoolArray]:
    dmin, dmax, f_lo, f_hi, _ = _polar(b, xp, yp, s)
    g = grace * s
    pos_in = (dmin >= d_lo - g + s) & (dmax <= d_hi + g - s)
    pos_out = (dmax < d_lo - s) | (dmin > d_hi + s)
    # residual f_beta - beta^ = phi - alpha - beta^ over the box
    a_in, a_out = _angle_status(f_lo - b[:, 2, 1] - bearing, f_hi - b[:, 2, 0] - bearing,
                                eps_b, grace * REL_SLACK)
    return pos_in & a_in, pos_out | a_out


def _landmark_contract(b: Array, xp: float, yp: float, d_lo: float, d_hi: float,
                       bearing: float, eps_b: float, s: float) -> tuple[Array, BoolArray]:
    dmin, dmax, f_lo, f_hi, contains = _polar(b, xp, yp, s)
    out = b.copy()
    ok = ~((dmax < d_lo - s) | (dmin > d_hi + s))
    # headings: alpha = phi - beta^ -+ eps for some direction phi of the box
    e = eps_b + REL_SLACK
    a0, a1, ok_a = _arc_cut(b[:, 2, 0], b[:, 2, 1], f_lo - bearing - e, f_hi - bearing + e)
    ok &= ok_a
    a0, a1 = np.where(ok, a0, b[:, 2, 0]), np.where(ok, a1, b[:, 2, 1])
    out[:, 2, 0], out[:, 2, 1] = a0, a1
    # directions the headings allow, within the box's directions
    g0, g1 = a0 + bearing - e, a1 + bearing + e
    p0, p1, ok_p = _arc_cut(np.where(contains, g0, f_lo), np.where(contains, g1, f_hi), g0, g1)
    ok &= ok_p
    p0, p1 = np.where(ok, p0, 0.0), np.where(ok, p1, 0.0)
    r0 = np.maximum(np.maximum(dmin, d_lo - s), 0.0)
    r1 = np.minimum(dmax, d_hi + s)
    ok &= r0 <= r1
    r1 = np.maximum(r1, r0)
    # positions P - rho (cos phi, sin phi), rho in [r0, r1], phi in [p0, p1]
    for j, shift in ((0, 0.0), (1, math.pi / 2)):
        cmin, cmax = cos_range(p0 - shift, p1 - shift)
        lo = np.minimum(r0 * cmin, r1 * cmin)
        hi = np.maximum(r0 * cmax, r1 * cmax)
        c = xp if j == 0 else yp
        out[:, j, 0] = np.maximum(b[:, j, 0], c - hi - s)
        out[:, j, 1] = np.minimum(b[:, j, 1], c - lo + s)
    ok &= np.all(out[:, :, 0] <= out[:, :, 1], axis=1)
    return out, ok


def _landmark_terms(percept: LandmarkPercept, field: Field, tol: Tolerances
                    ) -> tuple[list[tuple[float, float]], float, float, float, float, float]:
    e_d = tol.landmark_distance(percept.distance)
    d_lo, d_hi = percept.distance - e_d, percept.distance + e_d
    pts = [(lm.x, lm.y) for lm in field.landmarks_of_colour(percept.colour)]
    s = REL_SLACK * _scale(field, d_hi)
    return pts, d_lo, d_hi, percept.bearing, tol.landmark_beta, s


def landmark_box_test(percept: LandmarkPercept, field: Field, tol: Tolerances,
                      boxes: BoxUnion) -> NDArray[np.int8]:
    r"""Whether each box lies inside the landmark constraint (4.12) ∩ (4.13), outside, or
    neither -- an interval inclusion test.

    The constraint is the union over the landmarks ``P`` of the percept's colour of
    ``{|f^P_d - d^| <= eps_d} ∩ {|wrap(f^P_beta - beta^)| <= eps_beta}`` (as
    :func:`~worldmodel.localization.percept_constraints.in_landmark_constraint`). For a box the
    exact range ``[d_min, d_max]`` of the distance (4.10) and the exact range ``[phi_min, phi_max]``
    of the direction ``atan2(y_P - y, x_P - x)`` (4.11) (spanned by the corners when the box
    misses ``P``, the full circle otherwise) bound the residual of (4.13) by
    ``[phi_min - alpha_max - beta^, phi_max - alpha_min - beta^]``, compared modulo ``2 pi``.
    A box is :data:`INSIDE` if for some landmark both ranges lie within the tolerances by
    the slack :data:`REL_SLACK`, :data:`OUTSIDE` if for every landmark one of them misses
    them by the slack, else :data:`UNDECIDED`.

    Parameters
    ----------
    percept : LandmarkPercept
        The :class:`~worldmodel.localization.percepts.LandmarkPercept` ``(colour, d^, beta^)``.
    field : Field
        The :class:`~worldmodel.core.field.Field` (its landmarks of the percept's colour).
    tol : Tolerances
        The :class:`~worldmodel.localization.percepts.Tolerances` (``eps_d``, ``eps_beta``).
    boxes : BoxUnion
        A :class:`~worldmodel.constraints.intervals.BoxUnion` over ``(x, y, alpha)``.

    Returns
    -------
    status : numpy.ndarray
        ``int8`` status per box: ``1`` inside, ``-1`` outside, ``0`` undecided.

    Raises
    ------
    ValueError
        If an argument has the wrong type (``boxes`` not a ``k = 3`` :class:`BoxUnion`).
    """
    pc = v.instance("percept", percept, LandmarkPercept)
    f, t, bx = _field(field), _tol(tol), as_box_union("boxes", boxes, k=3)
    return _status(_landmark_parts(pc, f, t), bx.bounds)


def _landmark_parts(pc: LandmarkPercept, f: Field, t: Tolerances, grace: float = 0.0
                    ) -> "_Parts":
    pts, d_lo, d_hi, bearing, eps_b, s = _landmark_terms(pc, f, t)
    status = [lambda b, xp=xp, yp=yp: _landmark_status(b, xp, yp, d_lo, d_hi, bearing,
                                                        eps_b, s, grace) for xp, yp in pts]
    contract = [lambda b, xp=xp, yp=yp: _landmark_contract(b, xp, yp, d_lo, d_hi, bearing,
                                                            eps_b, s) for xp, yp in pts]
    return _Parts(status, contract)


# ---------------------------------------------------------------- lines (4.28)-(4.30)


def _linear_range(b: Array, cx: float, cy: float) -> tuple[Array, Array]:
    """Exact range of ``cx x + cy y`` over the boxes' positions."""
    x = (cx * b[:, 0, 0], cx * b[:, 0, 1])
    y = (cy * b[:, 1, 0], cy * b[:, 1, 1])
    return np.minimum(*x) + np.minimum(*y), np.maximum(*x) + np.maximum(*y)


def _line_side(pc: LinePercept, ln: LineLandmark, tol: Tolerances, side: int
               ) -> tuple[tuple[float, float], tuple[float, float], float] | None:
    g, u = line_side_ranges(pc, ln, tol, side)
    if u[0] > u[1]:
        return None
    return g, u, ln.beta + side * math.pi / 2 - pc.beta


def _line_status(b: Array, ln: LineLandmark, g: tuple[float, float], u: tuple[float, float],
                 c: float, eps: float, side: int, s: float, grace: float
                 ) -> tuple[BoolArray, BoolArray]:
    eta, nu = ln.eta, ln.nu
    e_lo, e_hi = _linear_range(b, float(eta[0]), float(eta[1]))
    g_lo, g_hi = ln.d - e_hi - s, ln.d - e_lo + s          # g_0 = d_L - eta^T p (4.18)
    u_lo, u_hi = _linear_range(b, float(nu[0]), float(nu[1]))
    u_lo, u_hi = u_lo - s, u_hi + s                         # u = nu^T p (4.21)
    # side +1 holds g_0 >= 0, side -1 g_0 < 0 (as LineLandmark.local); g is [g_lo, g_hi]
    # of (4.28) on that side (g = [-d^ - eps, -max(0, d^ - eps)] for side -1)
    gs = grace * s
    pos_in = ((g_lo >= g[0] - gs + s) & (g_hi <= g[1] + gs - s) & (u_lo >= u[0] - gs + s)
              & (u_hi <= u[1] + gs - s))
    if side < 0 and grace == 0.0:
        pos_in &= g_hi < -s
    pos_out = (g_hi < g[0] - s) | (g_lo > g[1] + s) | (u_hi < u[0] - s) | (u_lo > u[1] + s)
    # (4.29): beta' - beta^ = c - alpha (mod 2 pi)
    a_in, a_out = _angle_status(c - b[:, 2, 1], c - b[:, 2, 0], eps, grace * REL_SLACK)
    return pos_in & a_in, pos_out | a_out


def _line_contract(b: Array, ln: LineLandmark, g: tuple[float, float],
                   u: tuple[float, float], c: float, eps: float, s: float
                   ) -> tuple[Array, BoolArray]:
    out = b.copy()
    eta, nu = ln.eta, ln.nu
    e_lo, e_hi = _linear_range(b, float(eta[0]), float(eta[1]))
    u_lo, u_hi = _linear_range(b, float(nu[0]), float(nu[1]))
    ok = ~((ln.d - e_lo + s < g[0] - s) | (ln.d - e_hi - s > g[1] + s)
           | (u_hi + s < u[0] - s) | (u_lo - s > u[1] + s))
    e = eps + REL_SLACK
    a0, a1, ok_a = _arc_cut(b[:, 2, 0], b[:, 2, 1], np.full(b.shape[0], c - e),
                            np.full(b.shape[0], c + e))
    ok &= ok_a
    out[:, 2, 0] = np.where(ok, a0, b[:, 2, 0])
    out[:, 2, 1] = np.where(ok, a1, b[:, 2, 1])
    if ln.is_axis_parallel:             # the rectangle of (4.28)/(4.30) is a box
        corners = line_rectangle_corners(ln, g, u)
        out[:, :2, 0] = np.maximum(out[:, :2, 0], corners.min(axis=0) - s)
        out[:, :2, 1] = np.minimum(out[:, :2, 1], corners.max(axis=0) + s)
    ok &= np.all(out[:, :, 0] <= out[:, :, 1], axis=1)
    return out, ok


def _line_parts(pc: LinePercept, f: Field, t: Tolerances, grace: float = 0.0) -> "_Parts":
    scale = _scale(f, pc.d + t.line_distance(pc.d), abs(pc.t_min), abs(pc.t_max), t.line_t,
                   max(abs(ln.d) + abs(ln.t_min) + abs(ln.t_max) for ln in f.lines))
    s = REL_SLACK * scale
    status, contract = [], []
    for ln in f.lines:
        for side in (1, -1):
            terms = _line_side(pc, ln, t, side)
            if terms is None:
                continue
            g, u, c = terms
            status.append(lambda b, ln=ln, g=g, u=u, c=c, side=side: _line_status(
                b, ln, g, u, c, t.line_beta, side, s, grace))
            contract.append(lambda b, ln=ln, g=g, u=u, c=c: _line_contract(
                b, ln, g, u, c, t.line_beta, s))
    return _Parts(status, contract)


def line_box_test(percept: LinePercept, field: Field, tol: Tolerances, boxes: BoxUnion
                  ) -> NDArray[np.int8]:
    r"""Whether each box lies inside the line constraint ``C_L`` (4.28)-(4.30) of some field
    line, outside all of them, or neither -- an interval inclusion test.

    Per line and side ``s`` (``s = +1`` where ``g_0 >= 0``, as
    :meth:`~worldmodel.core.field.LineLandmark.local`): the signed distance ``g_0 = d_L - eta^T p``
    (4.18) and the shift ``u = nu^T p`` (4.21) are linear, so their ranges over a box are
    exact; (4.28) bounds ``s g_0``, (4.30) bounds ``u`` (the rectangle of
    :func:`~worldmodel.localization.percept_constraints.line_boxes`), and (4.29) bounds
    ``wrap(beta_L + s pi/2 - alpha - beta^)``. The status is that of
    :func:`landmark_box_test`, over the lines and sides (a seen segment may be any line).

    Parameters
    ----------
    percept : LinePercept
        The :class:`~worldmodel.localization.percepts.LinePercept`.
    field : Field
        The :class:`~worldmodel.core.field.Field` (its lines).
    tol : Tolerances
        The :class:`~worldmodel.localization.percepts.Tolerances`.
    boxes : BoxUnion
        A :class:`~worldmodel.constraints.intervals.BoxUnion` over ``(x, y, alpha)``.

    Returns
    -------
    status : numpy.ndarray
        ``int8`` status per box: ``1`` inside (:data:`INSIDE`), ``-1`` outside
        (:data:`OUTSIDE`), ``0`` undecided (:data:`UNDECIDED`).

    Raises
    ------
    ValueError
        If an argument has the wrong type (``boxes`` not a ``k = 3`` :class:`BoxUnion`).
    """
    pc = v.instance("percept", percept, LinePercept)
    f, t, bx = _field(field), _tol(tol), as_box_union("boxes", boxes, k=3)
    return _status(_line_parts(pc, f, t), bx.bounds)


def percept_box_test(percept: Percept, field: Field, tol: Tolerances, boxes: BoxUnion
                     ) -> NDArray[np.int8]:
    """:func:`landmark_box_test` or :func:`line_box_test`, by the percept's type.

    Parameters
    ----------
    percept : LandmarkPercept or LinePercept
        The percept.
    field : Field
        The :class:`~worldmodel.core.field.Field`.
    tol : Tolerances
        The :class:`~worldmodel.localization.percepts.Tolerances`.
    boxes : BoxUnion
        A :class:`~worldmodel.constraints.intervals.BoxUnion` over ``(x, y, alpha)``.

    Returns
    -------
    status : numpy.ndarray
        ``int8`` status per box: ``1`` inside, ``-1`` outside, ``0`` undecided.

    Raises
    ------
    ValueError
        If ``percept`` is neither a landmark nor a line percept, or another argument has the
        wrong type.
    """
    pc = _percept("percept", percept)
    if isinstance(pc, LandmarkPercept):
        return landmark_box_test(pc, field, tol, boxes)
    return line_box_test(pc, field, tol, boxes)


# ---------------------------------------------------------------- generic parts


class _Parts:
    """One percept's alternatives: a status and a contraction function each."""

    def __init__(self, status: list[Any], contract: list[Any]) -> None:
        self.status, self.contract = status, contract

    def inside_outside(self, b: Array) -> tuple[BoolArray, BoolArray]:
        ins = np.zeros(b.shape[0], dtype=bool)
        out = np.ones(b.shape[0], dtype=bool)
        with np.errstate(invalid="ignore", over="ignore"):
            for f in self.status:
                i, o = f(b)
                ins |= i
                out &= o
        return ins & ~out, out

    def contract_all(self, b: Array) -> tuple[Array, BoolArray]:
        lo = np.full((b.shape[0], 3), np.inf)
        hi = np.full((b.shape[0], 3), -np.inf)
        with np.errstate(invalid="ignore", over="ignore"):
            for f in self.contract:
                c, ok = f(b)
                lo = np.where(ok[:, None], np.minimum(lo, c[:, :, 0]), lo)
                hi = np.where(ok[:, None], np.maximum(hi, c[:, :, 1]), hi)
        ok = np.all(lo <= hi, axis=1)
        out = b.copy()
        out[ok, :, 0] = np.maximum(b[ok, :, 0], lo[ok])
        out[ok, :, 1] = np.minimum(b[ok, :, 1], hi[ok])
        ok &= np.all(out[:, :, 0] <= out[:, :, 1], axis=1)
        return out, ok


def _status(parts: _Parts, b: Array) -> NDArray[np.int8]:
    ins, out = parts.inside_outside(b)
    st = np.zeros(b.shape[0], dtype=np.int8)
    st[ins] = INSIDE
    st[out] = OUTSIDE
    return st


def _parts(pc: Percept, f: Field, t: Tolerances, grace: float = 0.0) -> _Parts:
    if isinstance(pc, LandmarkPercept):
        return _landmark_parts(pc, f, t, grace)
    return _line_parts(pc, f, t, grace)


def contract_boxes(percept: Percept, field: Field, tol: Tolerances, boxes: BoxUnion
                   ) -> BoxUnion:
    r"""Each box cut to the hull of its part that can satisfy the percept's constraint.

    For a landmark (4.12)/(4.13): the headings are cut to ``[phi_min, phi_max] - beta^ ±
    eps_beta`` (modulo ``2 pi``), then the directions to those the remaining headings allow,
    and the positions to the hull of ``P - rho (cos phi, sin phi)`` with ``rho`` in the ring
    ``[d^ - eps_d, d^ + eps_d]`` ∩ the box's distance range and ``phi`` in those directions.
    For a line (4.28)-(4.30): the headings to ``beta_L + s pi/2 - beta^ ± eps_beta`` and, for
    axis-parallel lines, the positions to the rectangle of
    :func:`~worldmodel.localization.percept_constraints.line_boxes`.
    Over the alternatives (landmarks of the colour, lines and sides) the hull is taken; a
    box no alternative can meet is dropped. Every pose of a box that satisfies the
    constraint stays in its contracted box (outward by :data:`REL_SLACK`).

    Returns a :class:`~worldmodel.constraints.intervals.BoxUnion` with one box per kept input
    box, in order.

    Parameters
    ----------
    percept : LandmarkPercept or LinePercept
        The percept whose constraint contracts.
    field : Field
        The :class:`~worldmodel.core.field.Field`.
    tol : Tolerances
        The :class:`~worldmodel.localization.percepts.Tolerances`.
    boxes : BoxUnion
        A :class:`~worldmodel.constraints.intervals.BoxUnion` over ``(x, y, alpha)``.

    Returns
    -------
    contracted : BoxUnion
        ``k = 3``, one box per kept input box, in order; ``boxes`` itself if it is empty.

    Raises
    ------
    ValueError
        If ``percept`` is neither a landmark nor a line percept, or another argument has the
        wrong type.
    """
    pc = _percept("percept", percept)
    f, t, bx = _field(field), _tol(tol), as_box_union("boxes", boxes, k=3)
    if bx.is_empty:
        return bx
    b = bx.bounds
    with np.errstate(invalid="ignore", over="ignore"):
        out, ok = _parts(pc, f, t).contract_all(b)
    return BoxUnion(out[ok]) if ok.any() else BoxUnion.empty(3)


# ---------------------------------------------------------------- refinement


def _scaled_widths(b: Array, alpha_scale: float) -> Array:
    w = b[:, :, 1] - b[:, :, 0]
    w[:, 2] *= alpha_scale
    return w


def _bisect(b: Array, alpha_scale: float) -> Array:
    """Each box halved across its widest side (the heading scaled by ``alpha_scale``)."""
    j = np.argmax(_scaled_widths(b, alpha_scale), axis=1)
    r = np.arange(b.shape[0])
    mid = 0.5 * (b[r, j, 0] + b[r, j, 1])
    first, second = b.copy(), b.copy()
    first[r, j, 1] = mid
    second[r, j, 0] = mid
    return np.concatenate((first, second), axis=0)


def _refine(b: Array, parts: Sequence[_Parts], width: float, max_boxes: int,
            alpha_scale: float, extra: Any = None) -> Array:
    """The refinement loop: contract, test, keep / drop / bisect (see the module)."""
    done: list[Array] = []
    n_done = 0
    work = b
    while work.shape[0]:
        for p in parts:
            work, ok = p.contract_all(work)
            work = work[ok]
        if extra is not None:
            work, ok = extra.contract(work)
            work = work[ok]
        ins = np.ones(work.shape[0], dtype=bool)
        out = np.zeros(work.shape[0], dtype=bool)
        for p in parts:
            i, o = p.inside_outside(work)
            ins &= i
            out |= o
        if extra is not None and work.shape[0]:
            ins &= extra.certified(work)      # "outside" was the contraction's empty hull
        small = np.max(_scaled_widths(work, alpha_scale), axis=1) <= width
        keep = ~out & (ins | small)
        split = ~out & ~ins & ~small
        done.append(work[keep])
        n_done += int(keep.sum())
        if n_done + 2 * int(split.sum()) > max_boxes:
            done.append(work[split])            # over budget: keep them as they are
            break
        work = _bisect(work[split], alpha_scale)
    return np.concatenate(done, axis=0) if done else np.zeros((0, 3, 2))


def _max_boxes(max_boxes: Any) -> int:
    return v.integer("max_boxes", max_boxes, minimum=1, maximum=10**8)


def _alpha_scale(alpha_scale: Any) -> float:
    a = v.positive_scalar("alpha_scale", alpha_scale, allow_zero=True)
    if a > 1e4:
        raise ValueError(f"alpha_scale must be <= 1e4, got {a!r}")
    return a


def refine_frame(boxes: BoxUnion, percepts: Sequence[Percept], field: Field,
                 tol: Tolerances, width: float, *, alpha_scale: float = 0.0,
                 max_boxes: int = MAX_BOXES) -> BoxUnion:
    r"""Refine an outer cover of one frame's constraint where the constraint's border runs.

    Start from ``boxes`` (e.g. the package's coarse covers of the percepts, intersected),
    cut to the field's domain; repeat: contract every box by every percept
    (:func:`contract_boxes`), test it (:func:`percept_box_test`, intersection over the
    percepts; boxes inside one of the package's rectangles of an axis-parallel line count as
    inside that line percept), keep the boxes certainly inside whole, drop those certainly
    outside, and bisect the undecided ones across their widest side (the heading scaled by
    ``alpha_scale``) until they are at most ``width`` wide. Every pose of ``boxes`` that
    satisfies all the percepts' constraints (4.12)/(4.13), (4.28)-(4.30) and lies in the
    domain lies in the result, and the result lies in ``boxes``.

    Parameters
    ----------
    boxes : BoxUnion
        The start cover, a :class:`~worldmodel.constraints.intervals.BoxUnion` over
        ``(x, y, alpha)``.
    percepts : sequence of LandmarkPercept or LinePercept
        The frame's percepts.
    field : Field
        The field of the constraints.
    tol : Tolerances
        The tolerances of the constraints.
    width : float
        The resolution (>= 1): mm in x and y (and in the scaled heading).
    alpha_scale : float, optional
        The heading's weight in the widths (0 .. 1e4): :data:`ALPHA_SCALE` (1000) bisects
        the heading as Codac does (width in mrad); the default 0 never bisects it -- the
        contraction already cuts each box's headings to the hull that its positions allow,
        which is what the package's cells do (chapter 5.4 measures both).
    max_boxes : int, optional
        The box budget (1 .. 1e8, default :data:`MAX_BOXES`): when bisecting would exceed
        it, the undecided boxes are kept as they are (the result stays an outer cover).

    Returns
    -------
    refined : BoxUnion
        ``k = 3``, the refined outer cover, within ``boxes``; ``boxes`` itself if it is
        empty.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    bx = as_box_union("boxes", boxes, k=3)
    pcs = _percepts("percepts", percepts)
    f, t, w = _field(field), _tol(tol), _width(width)
    mb, a_s = _max_boxes(max_boxes), _alpha_scale(alpha_scale)
    if bx.is_empty:
        return bx
    b = _domain_clip(bx.bounds, f)
    with np.errstate(invalid="ignore", over="ignore"):
        out = _refine(b, [_parts(pc, f, t, GRACE) for pc in pcs], w, mb, a_s)
    return BoxUnion(out) if out.shape[0] else BoxUnion.empty(3)


# ---------------------------------------------------------------- two frames


def _motion(odometry: Any) -> Pose2D:
    o = v.instance("odometry", odometry, Pose2D)
    if not math.hypot(o.x, o.y) <= 1e6:
        raise ValueError(f"odometry must be a step of at most 1e6 mm, got {o!r}")
    return o


def _pull_back_bounds(b: Array, o: Pose2D, bound: Array, k: int) -> Array:
    """``(n, k, 3, 2)``: per box and heading slice a box holding every pose ``p`` with
    ``p @ o + e`` in the box for some ``|e| <= bound`` and ``p``'s heading in the slice;
    headings not wrapped."""
    n = b.shape[0]
    r, phi = math.hypot(o.x, o.y), math.atan2(o.y, o.x)
    a_lo = b[:, 2, 0] - bound[2] - o.alpha
    a_hi = b[:, 2, 1] + bound[2] - o.alpha
    frac = np.linspace(0.0, 1.0, k + 1)
    e = a_lo[:, None] + (a_hi - a_lo)[:, None] * frac[None, :]
    e[:, 0], e[:, -1] = a_lo, a_hi
    s0, s1 = e[:, :-1], e[:, 1:]                                       # (n, k)
    cmin, cmax = cos_range(s0 + phi, s1 + phi)
    smin, smax = cos_range(s0 + phi - math.pi / 2, s1 + phi - math.pi / 2)
    pad = REL_SLACK * (np.abs(b[:, :2, :]).sum(axis=(1, 2)) + r + bound[:2].sum())[:, None]
    out = np.empty((n, k, 3, 2))
    # p = q - e - R(p_alpha) o: x_p = x_q - e_x - r cos(p_alpha + phi)
    out[..., 0, 0] = b[:, None, 0, 0] - bound[0] - r * cmax - pad
    out[..., 0, 1] = b[:, None, 0, 1] + bound[0] - r * cmin + pad
    out[..., 1, 0] = b[:, None, 1, 0] - bound[1] - r * smax - pad
    out[..., 1, 1] = b[:, None, 1, 1] + bound[1] - r * smin + pad
    out[..., 2, 0] = s0 - REL_SLACK
    out[..., 2, 1] = s1 + REL_SLACK
    return out


def _heading_pieces(k: Any) -> int:
    return v.integer("heading_pieces", k, minimum=1, maximum=1024)


def pull_back(boxes: BoxUnion, odometry: Pose2D, bound: ArrayLike, *,
              heading_pieces: int = 1) -> BoxUnion:
    r"""Boxes holding every pose ``p`` from which a pose of ``boxes`` is reached by the step.

    The inverse of the prediction (4.31)-(4.33): ``q = p @ odometry + e`` with the world-frame
    error ``|e| <= bound`` per axis (problem (d) of chapter 5.4), so ``alpha_p = alpha_q -
    e_alpha - o_alpha`` and ``(x_p, y_p) = (x_q, y_q) - e_xy - R(alpha_p) o_xy``. The heading
    interval of the pulled-back poses is cut into ``heading_pieces`` slices; each slice gets
    the exact range of ``R(alpha_p) o_xy`` over it (outward by :data:`REL_SLACK`), so more
    slices keep more of the coupling of heading and position. Headings are wrapped into
    ``[-pi, pi]`` (a slice crossing ``±pi`` becomes two boxes).

    Parameters
    ----------
    boxes : BoxUnion
        Poses at the second frame, a :class:`~worldmodel.constraints.intervals.BoxUnion` over
        ``(x, y, alpha)``.
    odometry : Pose2D
        The measured step (robot frame), at most 1e6 mm long.
    bound : array_like
        ``(e_x, e_y, e_alpha)``: the error bound (mm, mm, rad), each >= 0, ``e_x, e_y <=
        1e6`` mm and ``e_alpha <= pi``.
    heading_pieces : int, optional
        Slices of the heading (1 .. 1024, default 1).

    Returns
    -------
    pulled_back : BoxUnion
        ``k = 3``, headings wrapped into ``[-pi, pi]``; ``boxes`` itself if it is empty.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range, or the result is not
        finite.
    """
    bx, o = as_box_union("boxes", boxes, k=3), _motion(odometry)
    bd, k = _bound(bound), _heading_pieces(heading_pieces)
    if bx.is_empty:
        return bx
    with np.errstate(invalid="ignore", over="ignore"):
        out = _pull_back_bounds(bx.bounds, o, bd, k).reshape(-1, 3, 2)
    return wrap_alpha_boxes(v.finite_result(out, "the pulled-back boxes", boxes=bx.bounds))


@njit
def _meets_any(p: Array, s: Array, order: Array, xs: Array, w_max: float) -> BoolArray:
    """Whether each row of slices ``p`` (n, k, 3, 2) meets some box of ``s`` (m, 3, 2),
    headings modulo 2 pi; ``xs`` are the lower x bounds of ``s`` sorted (``order``)."""
    n, k = p.shape[0], p.shape[1]
    out = np.zeros(n, dtype=np.bool_)
    two_pi = 2.0 * np.pi
    for i in range(n):
        for j in range(k):
            x0, x1 = p[i, j, 0, 0], p[i, j, 0, 1]
            lo = np.searchsorted(xs, x0 - w_max, side="left")
            hi = np.searchsorted(xs, x1, side="right")
            for t in range(lo, hi):
                q = order[t]
                if s[q, 0, 1] < x0 or s[q, 1, 1] < p[i, j, 1, 0] or s[q, 1, 0] > p[i, j, 1, 1]:
                    continue
                for sh in (-two_pi, 0.0, two_pi):
                    if (s[q, 2, 0] <= p[i, j, 2, 1] + sh
                            and p[i, j, 2, 0] + sh <= s[q, 2, 1]):
                        out[i] = True
                        break
                if out[i]:
                    break
            if out[i]:
                break
    return out


@njit
def _meet_hull(p: Array, s: Array, order: Array, xs: Array, w_max: float
               ) -> tuple[Array, BoolArray]:
    """Per row of slices ``p`` (n, k, 3, 2): the hull of the parts of the boxes of ``s``
    (m, 3, 2) inside the slices (headings in the slices' frame, modulo 2 pi), and whether
    there is any; ``xs`` are the lower x bounds of ``s`` sorted (``order``)."""
    n, k = p.shape[0], p.shape[1]
    hull = np.empty((n, 3, 2))
    ok = np.zeros(n, dtype=np.bool_)
    two_pi = 2.0 * np.pi
    for i in range(n):
        for a in range(3):
            hull[i, a, 0] = np.inf
            hull[i, a, 1] = -np.inf
        for j in range(k):
            x0, x1 = p[i, j, 0, 0], p[i, j, 0, 1]
            y0, y1 = p[i, j, 1, 0], p[i, j, 1, 1]
            a0, a1 = p[i, j, 2, 0], p[i, j, 2, 1]
            lo = np.searchsorted(xs, x0 - w_max, side="left")
            hi = np.searchsorted(xs, x1, side="right")
            for t in range(lo, hi):
                q = order[t]
                if s[q, 0, 1] < x0 or s[q, 1, 1] < y0 or s[q, 1, 0] > y1:
                    continue
                for sh in (-two_pi, 0.0, two_pi):
                    b0, b1 = s[q, 2, 0] + sh, s[q, 2, 1] + sh
                    if b0 <= a1 and a0 <= b1:
                        ok[i] = True
                        hull[i, 0, 0] = min(hull[i, 0, 0], max(x0, s[q, 0, 0]))
                        hull[i, 0, 1] = max(hull[i, 0, 1], min(x1, s[q, 0, 1]))
                        hull[i, 1, 0] = min(hull[i, 1, 0], max(y0, s[q, 1, 0]))
                        hull[i, 1, 1] = max(hull[i, 1, 1], min(y1, s[q, 1, 1]))
                        hull[i, 2, 0] = min(hull[i, 2, 0], max(a0, b0))
                        hull[i, 2, 1] = max(hull[i, 2, 1], min(a1, b1))
    return hull, ok


class _Odometry:
    """The first frame's condition on boxes of the second frame (see :func:`refine_odometry`)."""

    def __init__(self, previous: Array, parts: list[_Parts], o: Pose2D, bound: Array,
                 k: int, field: Field) -> None:
        self.prev, self.parts, self.o, self.bound, self.k = previous, parts, o, bound, k
        self.field = field
        if previous.shape[0]:
            self.order = np.argsort(previous[:, 0, 0], kind="stable")
            self.xs = np.ascontiguousarray(previous[self.order, 0, 0])
            self.w_max = float(np.max(previous[:, 0, 1] - previous[:, 0, 0]))
        lo, hi = field.domain
        self.s = REL_SLACK * _scale(field, math.hypot(o.x, o.y), float(bound[:2].sum()))
        self.lo, self.hi = lo, hi

    def __call__(self, q: Array) -> tuple[BoolArray, BoolArray]:
        n = q.shape[0]
        if not self.prev.shape[0]:
            return np.zeros(n, dtype=bool), np.ones(n, dtype=bool)
        pb = _pull_back_bounds(q, self.o, self.bound, self.k)
        outside = ~_meets_any(np.ascontiguousarray(pb), np.ascontiguousarray(self.prev),
                              self.order.astype(np.int64), self.xs, self.w_max)
        return self.certified(q) & ~outside, outside

    def contract(self, q: Array) -> tuple[Array, BoolArray]:
        """``q`` cut to the forward image of the hull of the first frame's boxes within its
        pulled-back slices (moved by the step, widened by the error bound)."""
        n = q.shape[0]
        if not self.prev.shape[0] or not n:
            return q, np.zeros(n, dtype=bool)
        pb = _pull_back_bounds(q, self.o, self.bound, self.k)
        h, ok = _meet_hull(np.ascontiguousarray(pb), np.ascontiguousarray(self.prev),
                           self.order.astype(np.int64), self.xs, self.w_max)
        h = np.where(ok[:, None, None], h, 0.0)
        o, b = self.o, self.bound
        r, phi = math.hypot(o.x, o.y), math.atan2(o.y, o.x)
        cmin, cmax = cos_range(h[:, 2, 0] + phi, h[:, 2, 1] + phi)
        smin, smax = cos_range(h[:, 2, 0] + phi - math.pi / 2, h[:, 2, 1] + phi - math.pi / 2)
        pad = REL_SLACK * (np.abs(h[:, :2, :]).sum(axis=(1, 2)) + r + b[:2].sum())
        out = q.copy()
        out[:, 0, 0] = np.maximum(q[:, 0, 0], h[:, 0, 0] + r * cmin - b[0] - pad)
        out[:, 0, 1] = np.minimum(q[:, 0, 1], h[:, 0, 1] + r * cmax + b[0] + pad)
        out[:, 1, 0] = np.maximum(q[:, 1, 0], h[:, 1, 0] + r * smin - b[1] - pad)
        out[:, 1, 1] = np.minimum(q[:, 1, 1], h[:, 1, 1] + r * smax + b[1] + pad)
        a0, a1, ok_a = _arc_cut(q[:, 2, 0], q[:, 2, 1],
                                h[:, 2, 0] + o.alpha - b[2] - REL_SLACK,
                                h[:, 2, 1] + o.alpha + b[2] + REL_SLACK)
        ok &= ok_a
        out[:, 2, 0] = np.where(ok, a0, q[:, 2, 0])
        out[:, 2, 1] = np.where(ok, a1, q[:, 2, 1])
        ok &= np.all(out[:, :, 0] <= out[:, :, 1], axis=1)
        return out, ok

    def certified(self, q: Array) -> BoolArray:
        """A pose ``c`` of the first frame reached from every pose of ``q``: heading ``c_a``
        with ``|alpha_q - o_alpha - c_a| <= e_alpha`` for all headings of ``q``, position with
        ``|x_q - r cos(c_a + phi) - c_x| <= e_x`` for all ``x_q`` (likewise y); ``c`` must lie
        in the first frame's constraint (the inclusion test of the degenerate box) and on the
        carpet, with the slack."""
        o, b, s = self.o, self.bound, self.s
        r, phi = math.hypot(o.x, o.y), math.atan2(o.y, o.x)
        ca_lo = q[:, 2, 1] - o.alpha - b[2] + REL_SLACK
        ca_hi = q[:, 2, 0] - o.alpha + b[2] - REL_SLACK
        ca = 0.5 * (ca_lo + ca_hi)
        ok = ca_lo <= ca_hi
        c = np.empty((q.shape[0], 3, 2))
        for j, (trig, e) in enumerate(((np.cos, b[0]), (np.sin, b[1]))):
            shift = r * trig(ca + phi)
            lo = q[:, j, 1] - shift - e + s
            hi = q[:, j, 0] - shift + e - s
            ok &= lo <= hi
            mid = 0.5 * (lo + hi)
            ok &= (mid >= self.lo[j] + s) & (mid <= self.hi[j] - s)
            c[:, j, 0] = c[:, j, 1] = mid
        c[:, 2, 0] = c[:, 2, 1] = wrap_angle(ca)
        for p in self.parts:
            if not ok.any():
                break
            i, _ = p.inside_outside(c)
            ok &= i
        return ok


def odometry_box_test(boxes: BoxUnion, previous: BoxUnion,
                      previous_percepts: Sequence[Percept], odometry: Pose2D,
                      bound: ArrayLike, field: Field, tol: Tolerances, *,
                      heading_pieces: int = 4) -> NDArray[np.int8]:
    r"""Whether the poses of each box (second frame) can come from the first frame's set.

    :data:`OUTSIDE` if no heading slice of the box's :func:`pull_back` meets ``previous`` (an
    outer cover of the first frame's set, e.g. from :func:`refine_frame`): no pose of the box
    is reached from it. :data:`INSIDE` if one pose ``c`` of the first frame, certainly inside
    its constraints (:func:`percept_box_test` of the point, with the slack) and on the
    carpet, reaches every pose of the box with an error in ``bound`` (possible when the box
    is at most ``2 bound`` wide). Else :data:`UNDECIDED`.

    Parameters
    ----------
    boxes : BoxUnion
        Boxes of poses at the second frame (``k = 3``).
    previous : BoxUnion
        An outer cover of the first frame's set (cut to the field's domain: the robot stood
        on the carpet then too).
    previous_percepts : sequence of LandmarkPercept or LinePercept
        The first frame's percepts (for the certificate of "inside").
    odometry : Pose2D
        The step, as in :func:`pull_back`.
    bound : array_like
        Its error bound ``(e_x, e_y, e_alpha)`` (mm, mm, rad), as in :func:`pull_back`.
    field : Field
        The field.
    tol : Tolerances
        The tolerances.
    heading_pieces : int, optional
        Slices of the pulled-back heading (1 .. 1024, default 4).

    Returns
    -------
    status : numpy.ndarray
        ``int8`` status per box: ``1`` inside (:data:`INSIDE`), ``-1`` outside
        (:data:`OUTSIDE`), ``0`` undecided (:data:`UNDECIDED`).

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    bx, prev = as_box_union("boxes", boxes, k=3), as_box_union("previous", previous, k=3)
    pcs = _percepts("previous_percepts", previous_percepts)
    o, bd = _motion(odometry), _bound(bound)
    f, t, k = _field(field), _tol(tol), _heading_pieces(heading_pieces)
    if bx.is_empty:
        return np.zeros(0, dtype=np.int8)
    test = _Odometry(_domain_clip(prev.bounds, f), [_parts(pc, f, t) for pc in pcs], o, bd,
                     k, f)
    with np.errstate(invalid="ignore", over="ignore"):
        ins, out = test(bx.bounds)
    st = np.zeros(bx.n, dtype=np.int8)
    st[ins] = INSIDE
    st[out] = OUTSIDE
    return st


def refine_odometry(boxes: BoxUnion, percepts: Sequence[Percept], previous: BoxUnion,
                    previous_percepts: Sequence[Percept], odometry: Pose2D,
                    bound: ArrayLike, field: Field, tol: Tolerances, width: float, *,
                    heading_pieces: int = 4, alpha_scale: float = 0.0,
                    max_boxes: int = MAX_BOXES) -> BoxUnion:
    r"""Refine the second frame's set of a frame -> odometry -> frame problem.

    As :func:`refine_frame` for the second frame's ``percepts``, with one more condition:
    the first frame's constraints pulled back through the odometry
    (:func:`odometry_box_test` against ``previous``, an outer cover of the first frame's set,
    best refined to the same ``width``). Every pose of ``boxes`` that satisfies the second
    frame's constraints and is reached by the step, with an error in ``bound``, from a pose
    of ``previous`` lies in the result; the result lies in ``boxes``.

    Parameters
    ----------
    boxes : BoxUnion
        The start cover at the second frame (e.g. the package's prediction intersected with
        the second frame's covers).
    percepts : sequence of LandmarkPercept or LinePercept
        The second frame's percepts.
    previous : BoxUnion
        The first frame's set (an outer cover).
    previous_percepts : sequence of LandmarkPercept or LinePercept
        The first frame's percepts.
    odometry : Pose2D
        The step (robot frame).
    bound : array_like
        Its world-frame error bound ``(e_x, e_y, e_alpha)`` (mm, mm, rad).
    field : Field
        The field.
    tol : Tolerances
        The tolerances.
    width : float
        The resolution (>= 1), as in :func:`refine_frame`.
    heading_pieces : int, optional
        Slices of the pulled-back heading (1 .. 1024, default 4).
    alpha_scale : float, optional
        As in :func:`refine_frame` (default 0).
    max_boxes : int, optional
        As in :func:`refine_frame` (default :data:`MAX_BOXES`).

    Returns
    -------
    refined : BoxUnion
        ``k = 3``, the refined outer cover of the second frame's set, within ``boxes``;
        ``boxes`` itself if it is empty.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    bx = as_box_union("boxes", boxes, k=3)
    pcs = _percepts("percepts", percepts)
    prev = as_box_union("previous", previous, k=3)
    ppcs = _percepts("previous_percepts", previous_percepts)
    o, bd = _motion(odometry), _bound(bound)
    f, t, w = _field(field), _tol(tol), _width(width)
    k, mb = _heading_pieces(heading_pieces), _max_boxes(max_boxes)
    a_s = _alpha_scale(alpha_scale)
    if bx.is_empty:
        return bx
    b = _domain_clip(bx.bounds, f)
    test = _Odometry(_domain_clip(prev.bounds, f), [_parts(pc, f, t) for pc in ppcs], o, bd,
                     k, f)
    with np.errstate(invalid="ignore", over="ignore"):
        out = _refine(b, [_parts(pc, f, t, GRACE) for pc in pcs], w, mb, a_s, extra=test)
    return BoxUnion(out) if out.shape[0] else BoxUnion.empty(3)
