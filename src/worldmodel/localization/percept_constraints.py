r"""Percept constraints: from what a robot sees to sets of poses (thesis §4.1).

A percept -- a seen goal post, pylon or line segment, in robot coordinates -- restricts the
robot's pose ``(x, y, alpha)`` to the set of poses from which the robot *would* have seen
(nearly) that percept. This module builds those sets, exactly as predicates on poses and
conservatively as unions of boxes (:class:`~worldmodel.constraints.intervals.BoxUnion`, k = 3) for
the interval localization of §4.2.

The general construction (4.1)-(4.9)
-------------------------------------
A relation ``f_t(v_1, ..., v_m) = 0`` (4.1) between sensor variables and a measurement
``w^_i`` of ``v_i`` give the constraint ``C`` (4.2) and, with a tolerance ``eps``, ``C^`` (4.3)/
(4.4). If the sensor has a model ``g_i`` (4.5) that predicts ``v_i`` from the other variables,
(4.6)/(4.7), then (4.8) becomes

.. math:: \hat C = \{\beta \mid |g_i(\beta) - \hat w_i| \le \varepsilon\}   \quad (4.9)

on the remaining variables (the pose). :func:`sensor_model_constraint` builds this set as a
numerical :class:`~worldmodel.constraints.SetConstraint`, :func:`percept_residual` evaluates
``g_i(beta) - w^_i`` (wrapped for angles).

Point landmarks (4.10)-(4.13)
-----------------------------
:func:`landmark_distance` (4.10) and :func:`landmark_bearing` (the corrected (4.11):
``atan2(y_P - y, x_P - x) - alpha``) predict a percept; :func:`distance_constraint` is the
ring (4.12) in ``(x, y)``, :func:`bearing_residual` / :func:`bearing_predicate` the angular
condition (4.13), :func:`in_landmark_constraint` the exact set (4.12) ∩ (4.13).
:func:`landmark_boxes` covers the union of these sets over all landmarks of the seen colour
by boxes: the ring's bounding square (clipped to the field) is tiled into cells; a cell is
kept when its exact distance range to the landmark meets ``[d - eps_d, d + eps_d]``, and it
gets the alpha interval ``[phi_min, phi_max] - beta^ ± eps_beta``, where ``[phi_min, phi_max]``
is the exact range of the directions from points of the cell to the landmark (a cell that
contains the landmark gets the full circle).

Line landmarks (4.17)-(4.30)
----------------------------
:func:`in_line_constraint` is the exact set ``C_L`` of (4.28)-(4.30), computed with
:meth:`~worldmodel.core.field.LineLandmark.local`. In line coordinates -- the signed distance
``g_0 = d_L - eta_L^T p`` (4.18) and the shift ``u = nu_L^T p`` of the foot (4.21) -- the
position part of ``C_L`` is, on each side ``s = sign(g_0) = ±1`` of the line, a rectangle:

* (4.28): ``s g_0 in [max(0, d^ - eps_d), d^ + eps_d]``;
* (4.30): with ``t'_{0,1} = s (t^L_{min,max} - u)`` (the corrected (4.22)/(4.23)) the two
  conditions ``t'_min - eps_t <= t^_min`` and ``t^_max <= t'_max + eps_t`` are linear in ``u``:

  - ``s = +1``: ``u in [t^L_min - t^_min - eps_t, t^L_max - t^_max + eps_t]``,
  - ``s = -1``: ``u in [t^_max + t^L_min - eps_t, t^_min + t^L_max + eps_t]``;

* (4.29): with this package's convention for (4.20), ``beta' = beta_L + s pi/2 - alpha``, the
  angle condition is ``alpha in beta_L + s pi/2 - beta^ ± eps_beta`` (modulo 2 pi),
  independent of the position.

:func:`line_boxes` turns each rectangle into boxes: for axis-parallel lines the rectangle *is*
a box (the result is exact up to an outward rounding of a few ulps); for oblique lines (the
chords of the centre circle) the rectangle is cut along the line into ``pieces`` parts and
each part is replaced by its axis-aligned bounding box (a conservative cover).
:func:`line_percept_boxes` takes the union over all field lines (a seen segment may be any of
them), :func:`line_position_region` gives the position-only parts for drawing figure 4.4,
:func:`percept_boxes` dispatches on the percept type.

Angles of boxes are kept in ``[-pi, pi]`` by :func:`wrap_alpha_boxes` (an interval that
crosses ±pi becomes two boxes).

Thesis notes (verified numerically in the tests)
------------------------------------------------
* (4.11) is printed as ``atan2(y - y_P, x - x_P) - alpha``: the direction from the *landmark*
  to the robot, off by pi (:func:`landmark_bearing_printed`).
* (4.9) is printed as ``|g_i(...) - beta(v_i)| <= eps`` -- the measurement ``w^_i`` has dropped
  out, and the set is not the set (4.8); the projection of (4.8) onto the other variables is
  ``|g_i(...) - w^_i| <= eps``, which is what :func:`sensor_model_constraint` uses.
* (4.4) is printed with ``beta(v_i) = w^_i`` (the exact constraint (4.2)) although the text and
  (4.3) mean ``beta(v_i) in [w^_i - eps, w^_i + eps]``.
* (4.13) and (4.29) compare angles by a plain difference; they need the difference wrapped to
  (-pi, pi] (a bearing of 3.13 and a measurement of -3.13 differ by 0.023, not by 6.26).

Closure convention: ``C_L`` uses ``s = +1`` on the line itself (``g_0 = 0``, as
:meth:`~worldmodel.core.field.LineLandmark.local` does), so it is not closed when ``d^ < eps_d``;
the boxes cover its closure.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.constraints import RingConstraint, SetConstraint
from worldmodel.core.field import Field, LineLandmark, PointLandmark
from worldmodel.core.geometry import wrap_angle
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Tolerances,
)

__all__ = [
    "percept_residual", "sensor_model_constraint",
    "landmark_distance", "landmark_bearing", "landmark_bearing_printed",
    "distance_constraint", "bearing_residual", "bearing_predicate",
    "in_landmark_constraint", "landmark_boxes",
    "in_line_constraint", "line_boxes", "line_percept_boxes",
    "LineRegionSide", "line_position_region",
    "percept_boxes", "wrap_alpha_boxes", "line_side_ranges", "line_rectangle_corners",
]

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_TWO_PI = 2.0 * math.pi
_EPS = float(np.finfo(float).eps)
#: outward rounding of the boxes, in units of eps * (problem scale)
_PAD_ULPS = 64.0


# ====================================================================== helpers




def _poses(name: str, poses: ArrayLike) -> tuple[Array, bool]:
    """``(m, 3)`` (or one ``(3,)``) finite poses."""
    arr = v.finite_array(name, poses, ndim=(1, 2))
    single = arr.ndim == 1
    if single:
        arr = arr[None, :]
    if arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (m, 3) of (x, y, alpha) (or (3,) for one "
                         f"pose), got shape {np.shape(poses)}")
    return arr, single


def _out(arr: np.ndarray, single: bool) -> Any:
    return arr[0] if single else arr


def _coords(**arrays: ArrayLike) -> tuple[Array, ...]:
    """Finite float arrays, broadcast together (names used in the error messages)."""
    out = [v.finite_array(name, a) for name, a in arrays.items()]
    try:
        return tuple(np.broadcast_arrays(*out))
    except ValueError:
        shapes = ", ".join(f"{n} {np.shape(a)}" for n, a in zip(arrays, out))
        raise ValueError(f"{' and '.join(arrays)} must broadcast together, got {shapes}") \
            from None


def _scalar_out(arr: Array) -> Array | float:
    return float(arr) if np.ndim(arr) == 0 else arr


def _landmark_xy(landmark: Any) -> tuple[float, float]:
    if isinstance(landmark, PointLandmark):
        return float(landmark.x), float(landmark.y)
    try:
        arr = v.finite_array("landmark", landmark, ndim=(1,), last=2)
    except ValueError:
        shown = type(landmark).__name__ if hasattr(landmark, "__dict__") else v.show(landmark)
        raise ValueError(f"landmark must be a PointLandmark or a finite position (x, y), got "
                         f"{shown}") from None
    return float(arr[0]), float(arr[1])


_check_type = v.instance
_check_callable = v.function


def _eval_model(g: Callable[[Array], ArrayLike], pts: Array) -> Array:
    """``g(points)`` checked: shape ``(m,)`` and finite (never a silent NaN)."""
    try:
        raw = g(pts)
    except Exception as exc:          # the model cannot take these points: say which, by name
        raise ValueError(f"g failed on points of shape {pts.shape} ({type(exc).__name__}: "
                         f"{exc}); points must be what g takes") from None
    out = v.real_array("g(points)", raw)
    if out.shape != (pts.shape[0],):
        raise ValueError(f"g must map an (m, k) array to shape (m,); for m = {pts.shape[0]} "
                         f"it returned shape {out.shape}")
    if not np.all(np.isfinite(out)):
        bad = int(np.flatnonzero(~np.isfinite(out))[0])
        raise ValueError(f"g must return finite values, got {out[bad]!r} at points[{bad}] = "
                         f"{v.show(pts[bad])}")
    return out




#: the largest number of parts of an oblique line's cover (:func:`line_boxes`)
MAX_PIECES = 10_000


def _pieces(pieces: Any) -> int:
    return v.integer("pieces", pieces, minimum=1, maximum=MAX_PIECES)


def _clip_boxes(bounds: Array, lo: Array, hi: Array) -> Array:
    """Intersect ``(n, 3, 2)`` boxes with the domain box; drop the empty ones."""
    if bounds.shape[0] == 0:
        return bounds
    nlo = np.maximum(bounds[..., 0], lo)
    nhi = np.minimum(bounds[..., 1], hi)
    keep = np.all(nlo <= nhi, axis=1)
    return np.stack((nlo[keep], nhi[keep]), axis=-1)


# ====================================================================== (4.1)-(4.9)


def percept_residual(g: Callable[[Array], ArrayLike], measured: float, points: ArrayLike,
                     angular: bool = False) -> Array:
    r"""The residual ``g_i(beta) - w^_i`` of a sensor model, the quantity bounded in (4.9).

    Parameters
    ----------
    g : callable
        Sensor model (4.5): maps an ``(m, k)`` array of assignments ``beta`` of the other
        variables to the ``(m,)`` perfect measurements (4.6)/(4.7); it must return finite
        values.
    measured : float
        The measurement ``w^_i`` (finite).
    points : array_like, shape (m, k) or (k,)
        ``(m, k)`` assignments (or one ``(k,)``, giving a float), finite.
    angular : bool, optional
        Wrap the residual to (-pi, pi] (for bearings and other angles); default False.

    Returns
    -------
    residual : numpy.ndarray, shape (m,), or float
        The ``(m,)`` residuals ``g(points) - measured`` (a float for one ``(k,)`` point), in
        the unit of the measurement.

    Raises
    ------
    ValueError
        If ``g`` is not callable, fails on ``points`` or returns a wrong shape or non-finite
        values, or ``measured``, ``points`` or the residual are not finite.
    """
    _check_callable("g", g)
    w = v.finite_scalar("measured", measured)
    pts = v.finite_array("points", points, ndim=(1, 2))
    single = pts.ndim == 1
    pts2 = pts[None, :] if single else pts
    with np.errstate(over="ignore", invalid="ignore"):
        r = _eval_model(g, pts2) - w
    v.finite_result(r, "the residual g(beta) - measured", measured=w, points=pts)
    if v.flag("angular", angular):
        r = wrap_angle(r)
    return float(r[0]) if single else r


def sensor_model_constraint(g: Callable[[Array], ArrayLike], measured: float, eps: float,
                            bounds: Any, resolution: float, *, angular: bool = False
                            ) -> SetConstraint:
    r"""The percept constraint of a sensor model, the corrected (4.9), as a :class:`SetConstraint`.

    .. math:: \hat C = \{\beta \in U \mid |g_i(\beta) - \hat w_i| \le \varepsilon\}

    which is the projection of (4.8) -- ``g_i(beta) - beta(v_i) = 0`` (4.7) and
    ``beta(v_i) in [w^_i - eps, w^_i + eps]`` (4.3) -- onto the other variables.

    Parameters
    ----------
    g : callable
        Sensor model (4.5): ``(m, k)`` assignments -> ``(m,)`` predicted measurements.
    measured : float
        The measurement ``w^_i`` (finite).
    eps : float
        Tolerance ``eps > 0`` of (4.3), in the unit of the measurement.
    bounds : array_like, shape (k, 2), or BoxUnion
        The universe ``U`` as a ``(k, 2)`` array or a one-box :class:`BoxUnion`.
    resolution : float
        Grid spacing of the numerical :class:`SetConstraint` (> 0, in the unit of the
        variables).
    angular : bool, optional
        Compare angles: the residual is wrapped to (-pi, pi] (default False).

    Returns
    -------
    SetConstraint
        The set ``{beta in U | |g(beta) - measured| <= eps}`` on the grid.

    Raises
    ------
    ValueError
        If ``g`` is not callable, ``measured`` is not finite, ``eps`` is not > 0, ``bounds``
        or ``resolution`` are invalid, or no grid node satisfies the constraint (it would be
        empty).
    """
    _check_callable("g", g)
    w = v.finite_scalar("measured", measured)
    e = v.positive_scalar("eps", eps)
    ang = v.flag("angular", angular)

    def predicate(pts: Array) -> BoolArray:
        with np.errstate(over="ignore", invalid="ignore"):
            r = _eval_model(g, pts) - w
        if ang:
            r = wrap_angle(r)
        return np.abs(r) <= e

    try:
        return SetConstraint(predicate, bounds, resolution)
    except ValueError as exc:
        if "holds on no grid node" not in str(exc):
            raise
        raise ValueError(f"no grid node of bounds has |g - measured| <= eps (measured = {w!r}, "
                         f"eps = {e!r}, resolution = {resolution!r}): the constraint would be "
                         "empty") from None


# ====================================================================== (4.10)-(4.13)


def landmark_distance(x: ArrayLike, y: ArrayLike, landmark: Any) -> Array | float:
    r"""Distance from the robot at ``(x, y)`` to a point landmark ``P``, (4.10).

    ``f^P_d = ||(x, y) - (x_P, y_P)||_2``.

    ``landmark`` is a :class:`~worldmodel.core.field.PointLandmark` or a position
    ``(x_P, y_P)``; ``x`` and ``y`` broadcast (scalars give a float).

    Parameters
    ----------
    x, y : float or array_like
        The robot's position, mm, finite; broadcast together.
    landmark : PointLandmark or array_like, shape (2,)
        The landmark, or its finite position ``(x_P, y_P)`` in mm.

    Returns
    -------
    float or numpy.ndarray
        The distance, mm, in the broadcast shape of ``x`` and ``y`` (a float for scalars).

    Raises
    ------
    ValueError
        If ``x``, ``y`` or ``landmark`` are not finite, do not broadcast, or the distance
        overflows.
    """
    xp, yp = _landmark_xy(landmark)
    xx, yy = _coords(x=x, y=y)
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.hypot(xx - xp, yy - yp)
    return _scalar_out(v.finite_result(out, "the distance (4.10)", x=xx, y=yy))


def landmark_bearing(x: ArrayLike, y: ArrayLike, alpha: ArrayLike, landmark: Any
                     ) -> Array | float:
    r"""Bearing of a point landmark seen from pose ``(x, y, alpha)``, the corrected (4.11):

    .. math:: f^P_\beta(x, y, \alpha) = \operatorname{atan2}(y_P - y, x_P - x) - \alpha,

    normalised to (-pi, pi]. (At the landmark itself, atan2(0, 0) = 0.)

    Parameters
    ----------
    x, y : float or array_like
        The robot's position, mm, finite.
    alpha : float or array_like
        The robot's heading, rad, finite; broadcast with ``x`` and ``y``.
    landmark : PointLandmark or array_like, shape (2,)
        The landmark, or its finite position ``(x_P, y_P)`` in mm.

    Returns
    -------
    float or numpy.ndarray
        The bearing, rad, in (-pi, pi], in the broadcast shape of the pose (a float for
        scalars).

    Raises
    ------
    ValueError
        If an argument is not finite or the pose's arrays do not broadcast.
    """
    xp, yp = _landmark_xy(landmark)
    xx, yy, aa = _coords(x=x, y=y, alpha=alpha)
    with np.errstate(over="ignore", invalid="ignore"):
        out = wrap_angle(np.arctan2(yp - yy, xp - xx) - aa)
    return _scalar_out(v.finite_result(out, "the bearing (4.11)", x=xx, y=yy, alpha=aa))


def landmark_bearing_printed(x: ArrayLike, y: ArrayLike, alpha: ArrayLike, landmark: Any
                             ) -> Array | float:
    r"""(4.11) exactly as printed, ``atan2(y - y_P, x - x_P) - alpha`` (not normalised).

    This is the direction from the landmark to the robot: it differs from
    :func:`landmark_bearing` by pi (modulo 2 pi). Kept for the errata page.

    Parameters
    ----------
    x, y : float or array_like
        The robot's position, mm, finite.
    alpha : float or array_like
        The robot's heading, rad, finite; broadcast with ``x`` and ``y``.
    landmark : PointLandmark or array_like, shape (2,)
        The landmark, or its finite position ``(x_P, y_P)`` in mm.

    Returns
    -------
    float or numpy.ndarray
        The printed (4.11), rad, not normalised, in the broadcast shape of the pose (a float
        for scalars).

    Raises
    ------
    ValueError
        If an argument is not finite or the pose's arrays do not broadcast.
    """
    xp, yp = _landmark_xy(landmark)
    xx, yy, aa = _coords(x=x, y=y, alpha=alpha)
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.arctan2(yy - yp, xx - xp) - aa
    return _scalar_out(v.finite_result(out, "the printed bearing (4.11)", x=xx, y=yy,
                                       alpha=aa))


def distance_constraint(landmark: Any, distance: float, eps: float) -> RingConstraint:
    r"""The distance constraint (4.12) in ``(x, y)``: a ring about the landmark.

    ``{p | |f^P_d(p) - d| <= eps}`` = ``RingConstraint(P, max(0, d - eps), d + eps)``.

    Parameters
    ----------
    landmark : PointLandmark or array_like, shape (2,)
        :class:`~worldmodel.core.field.PointLandmark` or position ``(x_P, y_P)``, mm.
    distance : float
        Measured distance ``d >= 0``, mm.
    eps : float
        ``eps_d > 0``, mm.

    Returns
    -------
    RingConstraint
        The ring of radii ``max(0, d - eps)`` and ``d + eps`` (mm) about the landmark.

    Raises
    ------
    ValueError
        If ``landmark`` is not a landmark or a finite position, ``distance < 0``,
        ``eps <= 0``, or ``distance + eps`` overflows.
    """
    xp, yp = _landmark_xy(landmark)
    d = v.positive_scalar("distance", distance, allow_zero=True)
    e = v.positive_scalar("eps", eps)
    v.finite_result(d + e, "the outer radius distance + eps", distance=d, eps=e)
    return RingConstraint((xp, yp), max(0.0, d - e), d + e)


def bearing_residual(x: ArrayLike, y: ArrayLike, alpha: ArrayLike, landmark: Any,
                     bearing: float) -> Array | float:
    r"""``f^P_beta(x, y, alpha) - beta^`` wrapped to (-pi, pi], the quantity bounded in (4.13).

    Parameters
    ----------
    x, y : float or array_like
        The robot's position, mm, finite.
    alpha : float or array_like
        The robot's heading, rad, finite; broadcast with ``x`` and ``y``.
    landmark : PointLandmark or array_like, shape (2,)
        The landmark, or its finite position ``(x_P, y_P)`` in mm.
    bearing : float
        The measured bearing ``beta^``, rad, finite.

    Returns
    -------
    float or numpy.ndarray
        The residual, rad, in (-pi, pi], in the broadcast shape of the pose (a float for
        scalars).

    Raises
    ------
    ValueError
        If an argument is not finite or the pose's arrays do not broadcast.
    """
    b = v.finite_scalar("bearing", bearing)
    pred = landmark_bearing(x, y, alpha, landmark)
    return _scalar_out(wrap_angle(np.asarray(pred) - b))


def bearing_predicate(landmark: Any, bearing: float, eps: float
                      ) -> Callable[[Array], BoolArray]:
    r"""The bearing constraint (4.13) as a vectorised predicate on ``(m, 3)`` poses.

    ``|wrap(f^P_beta(x, y, alpha) - beta^)| <= eps_beta`` (usable with :class:`SetConstraint`).

    Parameters
    ----------
    landmark : PointLandmark or array_like, shape (2,)
        The landmark, or its finite position ``(x_P, y_P)`` in mm.
    bearing : float
        The measured bearing ``beta^``, rad, finite.
    eps : float
        The tolerance ``eps_beta > 0``, rad.

    Returns
    -------
    callable
        ``predicate(poses)``: for finite ``(m, 3)`` poses ``(x, y, alpha)`` (mm, mm, rad;
        or one ``(3,)``) the ``(m,)`` bool array of those inside the constraint.

    Raises
    ------
    ValueError
        If ``landmark`` or ``bearing`` are not finite, or ``eps`` is not > 0 (the predicate
        raises it for poses that are not finite ``(m, 3)``).
    """
    xp, yp = _landmark_xy(landmark)
    b = v.finite_scalar("bearing", bearing)
    e = v.positive_scalar("eps", eps)

    def predicate(poses: Array) -> BoolArray:
        p, _ = _poses("poses", poses)
        r = wrap_angle(np.arctan2(yp - p[:, 1], xp - p[:, 0]) - p[:, 2] - b)
        return np.abs(r) <= e

    return predicate


def in_landmark_constraint(percept: LandmarkPercept, landmark: Any, poses: ArrayLike,
                           tol: Tolerances) -> Any:
    r"""Membership of poses in the exact set (4.12) ∩ (4.13) for one landmark.

    ``|f^P_d(x, y) - d^| <= eps_d`` with ``eps_d = tol.landmark_distance(d^)`` and
    ``|wrap(f^P_beta(x, y, alpha) - beta^)| <= tol.landmark_beta``.

    Parameters
    ----------
    percept : LandmarkPercept
        The :class:`~worldmodel.localization.percepts.LandmarkPercept` (its colour is not
        checked here).
    landmark : PointLandmark or array_like, shape (2,)
        :class:`~worldmodel.core.field.PointLandmark` or position ``(x_P, y_P)``, mm.
    poses : array_like, shape (m, 3) or (3,)
        ``(m, 3)`` poses ``(x, y, alpha)`` (mm, mm, rad; or one ``(3,)`` pose, giving a
        bool), finite.
    tol : Tolerances
        :class:`~worldmodel.localization.percepts.Tolerances`.

    Returns
    -------
    numpy.ndarray of bool, shape (m,), or bool
        Which poses lie in the set.

    Raises
    ------
    ValueError
        If an argument has the wrong type, or ``poses`` is not a finite ``(m, 3)`` or
        ``(3,)`` array.
    """
    _check_type("percept", percept, LandmarkPercept)
    _check_type("tol", tol, Tolerances)
    xp, yp = _landmark_xy(landmark)
    p, single = _poses("poses", poses)
    eps_d = tol.landmark_distance(percept.distance)
    dist = np.hypot(p[:, 0] - xp, p[:, 1] - yp)
    bear = wrap_angle(np.arctan2(yp - p[:, 1], xp - p[:, 0]) - p[:, 2] - percept.bearing)
    ok = (np.abs(dist - percept.distance) <= eps_d) & (np.abs(bear) <= tol.landmark_beta)
    return _out(ok, single)


def _landmark_cells(xp: float, yp: float, r_in: float, r_out: float, bearing: float,
                    eps_b: float, lo: Array, hi: Array, cell: float) -> Array:
    """Boxes (alpha not yet wrapped) covering ring ∩ bearing-cone for one landmark."""
    x0, x1 = max(xp - r_out, lo[0]), min(xp + r_out, hi[0])
    y0, y1 = max(yp - r_out, lo[1]), min(yp + r_out, hi[1])
    if x0 > x1 or y0 > y1:
        return np.zeros((0, 3, 2))

    def edges(a: float, b: float) -> Array:
        n = max(1, int(math.ceil((b - a) / cell)))
        e = np.minimum(a + cell * np.arange(n + 1, dtype=float), b)
        e[-1] = b
        return e

    ex, ey = edges(x0, x1), edges(y0, y1)
    XL, YL = np.meshgrid(ex[:-1], ey[:-1])
    XH, YH = np.meshgrid(ex[1:], ey[1:])
    XL, YL, XH, YH = XL.ravel(), YL.ravel(), XH.ravel(), YH.ravel()
    # exact distance range from a cell to the landmark
    dx_min = np.maximum(np.maximum(XL - xp, xp - XH), 0.0)
    dy_min = np.maximum(np.maximum(YL - yp, yp - YH), 0.0)
    dx_max = np.maximum(np.abs(XL - xp), np.abs(XH - xp))
    dy_max = np.maximum(np.abs(YL - yp), np.abs(YH - yp))
    pad = _PAD_ULPS * _EPS * (r_out + abs(xp) + abs(yp) + float(np.max(np.abs(hi[:2]))))
    keep = (np.hypot(dx_min, dy_min) <= r_out + pad) & (np.hypot(dx_max, dy_max) >= r_in - pad)
    XL, YL, XH, YH = XL[keep], YL[keep], XH[keep], YH[keep]
    # exact range of the directions from points of the cell to the landmark: the vectors
    # P - c form the box [xp - XH, xp - XL] x [yp - YH, yp - YL]; if it misses the origin its
    # directions span less than pi and are spanned by the corners.
    contains = (XL <= xp) & (xp <= XH) & (YL <= yp) & (yp <= YH)
    phi_c = np.arctan2(yp - 0.5 * (YL + YH), xp - 0.5 * (XL + XH))
    corners = np.stack([np.arctan2(yp - cy, xp - cx)
                        for cx in (XL, XH) for cy in (YL, YH)], axis=-1)
    delta = wrap_angle(corners - phi_c[:, None])
    pad_a = _PAD_ULPS * _EPS * math.pi
    a_lo = phi_c + delta.min(axis=1) - bearing - eps_b - pad_a
    a_hi = phi_c + delta.max(axis=1) - bearing + eps_b + pad_a
    a_lo = np.where(contains, -math.pi, a_lo)
    a_hi = np.where(contains, math.pi, a_hi)
    lo3 = np.stack((XL, YL, a_lo), axis=-1)
    hi3 = np.stack((XH, YH, a_hi), axis=-1)
    return np.stack((lo3, hi3), axis=-1)


def landmark_boxes(percept: LandmarkPercept, field: Field, tol: Tolerances,
                   cell: float = 200.0) -> BoxUnion:
    r"""A conservative box cover of the landmark constraint (4.12) ∩ (4.13), k = 3.

    The union, over all landmarks of the percept's colour (a goal's two posts look alike),
    of ``{(x, y, alpha) | |f^P_d - d^| <= eps_d, |wrap(f^P_beta - beta^)| <= eps_beta}``
    intersected with ``field.domain`` is contained in the result.

    Construction: the ring's bounding square, clipped to the carpet, is tiled into cells of
    side ``cell``; a cell is kept if its exact distance range to the landmark meets
    ``[d^ - eps_d, d^ + eps_d]``; its alpha interval is ``[phi_min, phi_max] - beta^ ± eps_beta``
    with ``[phi_min, phi_max]`` the exact range of the directions ``atan2(y_P - y, x_P - x)``
    over the cell (the full circle if the cell contains the landmark), wrapped into
    ``[-pi, pi]`` by :func:`wrap_alpha_boxes`. Bounds are rounded outwards by a few ulps.

    Parameters
    ----------
    percept : LandmarkPercept
        :class:`~worldmodel.localization.percepts.LandmarkPercept`.
    field : Field
        :class:`~worldmodel.core.field.Field` (its landmarks of ``percept.colour`` and its
        domain).
    tol : Tolerances
        :class:`~worldmodel.localization.percepts.Tolerances`;
        ``eps_d = tol.landmark_distance(d^)``, ``eps_beta = tol.landmark_beta``.
    cell : float, optional
        Cell side, mm (> 0; default 200). Smaller cells give a tighter cover and more boxes.

    Returns
    -------
    BoxUnion
        The cover, boxes ``(x, y, alpha)`` (mm, mm, rad) with headings in ``[-pi, pi]``.

    Raises
    ------
    ValueError
        If an argument has the wrong type, ``cell`` is not > 0, or ``cell`` would give more
        than about 4 million cells.
    """
    _check_type("percept", percept, LandmarkPercept)
    _check_type("field", field, Field)
    _check_type("tol", tol, Tolerances)
    h = v.positive_scalar("cell", cell)
    lo, hi = field.domain
    eps_d = tol.landmark_distance(percept.distance)
    r_in, r_out = max(0.0, percept.distance - eps_d), percept.distance + eps_d
    n_est = (min(2 * r_out, hi[0] - lo[0]) / h + 1) * (min(2 * r_out, hi[1] - lo[1]) / h + 1)
    if n_est > 4_000_000:
        raise ValueError(f"cell = {h!r} gives about {n_est:.3g} cells; use a larger cell")
    parts = [_landmark_cells(lm.x, lm.y, r_in, r_out, percept.bearing, tol.landmark_beta,
                             lo, hi, h)
             for lm in field.landmarks_of_colour(percept.colour)]
    return wrap_alpha_boxes(np.concatenate(parts, axis=0))


# ====================================================================== (4.17)-(4.30)


def in_line_constraint(percept: LinePercept, landmark: LineLandmark, poses: ArrayLike,
                       tol: Tolerances) -> Any:
    r"""Membership of poses in the exact line constraint ``C_L`` of (4.28)-(4.30).

    With ``(d', beta', t'_min, t'_max) = landmark.local(x, y, alpha)`` (the corrected
    (4.18)-(4.27)):

    * (4.28) ``|d' - d^| <= eps_d``,
    * (4.29) ``|wrap(beta' - beta^)| <= eps_beta``,
    * (4.30) ``t^_min, t^_max in [t'_min - eps_t, t'_max + eps_t]``, i.e. (as ``t^_min <= t^_max``)
      ``t'_min - eps_t <= t^_min`` and ``t^_max <= t'_max + eps_t``: the seen ends lie on the
      landmark.

    Parameters
    ----------
    percept : LinePercept
        :class:`~worldmodel.localization.percepts.LinePercept`
        ``(d^, beta^, t^_min, t^_max)`` (4.17).
    landmark : LineLandmark
        :class:`~worldmodel.core.field.LineLandmark`.
    poses : array_like, shape (m, 3) or (3,)
        ``(m, 3)`` poses ``(x, y, alpha)`` (mm, mm, rad; or one ``(3,)`` pose, giving a
        bool), finite.
    tol : Tolerances
        :class:`~worldmodel.localization.percepts.Tolerances` (``line_d``, ``line_beta``,
        ``line_t``).

    Returns
    -------
    numpy.ndarray of bool, shape (m,), or bool
        Which poses lie in ``C_L``.

    Raises
    ------
    ValueError
        If an argument has the wrong type, or ``poses`` is not a finite ``(m, 3)`` or
        ``(3,)`` array.
    """
    _check_type("percept", percept, LinePercept)
    _check_type("landmark", landmark, LineLandmark)
    _check_type("tol", tol, Tolerances)
    p, single = _poses("poses", poses)
    d, b, t0, t1 = landmark.local(p[:, 0], p[:, 1], p[:, 2])
    ok = ((np.abs(d - percept.d) <= tol.line_distance(percept.d))
          & (np.abs(wrap_angle(b - percept.beta)) <= tol.line_beta)
          & (t0 - tol.line_t <= percept.t_min)
          & (percept.t_max <= t1 + tol.line_t))
    return _out(ok, single)


def line_side_ranges(percept: LinePercept, landmark: LineLandmark, tol: Tolerances, s: int
                 ) -> tuple[tuple[float, float], tuple[float, float]]:
    """The position rectangle of a line percept on side ``s`` (+1 or -1) of ``landmark``.

    In the line's coordinates (4.28)-(4.30): ``(g0_lo, g0_hi), (u_lo, u_hi)`` -- the signed
    distance ``g0`` to the line within the distance tolerance, and the foot ``u`` along it
    (``u_lo > u_hi``: empty, the percept is longer than the line allows).

    Parameters
    ----------
    percept : LinePercept
        The seen line.
    landmark : LineLandmark
        The field line.
    tol : Tolerances
        The tolerances (``eps_d = tol.line_distance(d^)``, ``eps_t = tol.line_t``).
    s : int
        The side: ``+1``, or ``-1`` (any ``s <= 0`` is taken as ``-1``). Not validated.

    Returns
    -------
    g0 : tuple of float
        ``(g0_lo, g0_hi)``, mm.
    u : tuple of float
        ``(u_lo, u_hi)``, mm.
    """
    eps_d = tol.line_distance(percept.d)
    g_hi = percept.d + eps_d
    g_lo = max(0.0, percept.d - eps_d)
    e_t = tol.line_t
    if s > 0:
        return (g_lo, g_hi), (landmark.t_min - percept.t_min - e_t,
                              landmark.t_max - percept.t_max + e_t)
    return (-g_hi, -g_lo), (percept.t_max + landmark.t_min - e_t,
                            percept.t_min + landmark.t_max + e_t)


def line_rectangle_corners(landmark: LineLandmark, g: tuple[float, float] | Array,
                  u: tuple[float, float] | Array) -> Array:
    """World corners of ``{g0 in g, u in u}``, ``p = u nu + (d - g0) eta`` (4 corners x 2).

    ``g`` and ``u`` may be ``(..., 2)`` arrays; the result has shape ``(..., 4, 2)`` in the
    order (g_lo, u_lo), (g_lo, u_hi), (g_hi, u_hi), (g_hi, u_lo).

    Parameters
    ----------
    landmark : LineLandmark
        The field line (exact unit axes are used for an axis-parallel line).
    g : tuple of float or numpy.ndarray, shape (..., 2)
        ``(lo, hi)`` of the signed distance ``g0`` (4.18), mm.
    u : tuple of float or numpy.ndarray, shape (..., 2)
        ``(lo, hi)`` of the shift ``u`` along the line (4.21), mm; broadcast with ``g``.
        Neither is validated.

    Returns
    -------
    numpy.ndarray, shape (..., 4, 2)
        The corners in world coordinates, mm.
    """
    ga, ua = np.asarray(g, dtype=float), np.asarray(u, dtype=float)
    ga, ua = np.broadcast_arrays(ga, ua)
    gg = np.stack((ga[..., 0], ga[..., 0], ga[..., 1], ga[..., 1]), axis=-1)
    uu = np.stack((ua[..., 0], ua[..., 1], ua[..., 1], ua[..., 0]), axis=-1)
    nu_, eta_ = landmark.nu, landmark.eta
    if landmark.is_axis_parallel:          # exact axes: the rectangle is the box
        nu_, eta_ = np.round(nu_), np.round(eta_)
    return uu[..., None] * nu_ + (landmark.d - gg)[..., None] * eta_


def line_boxes(percept: LinePercept, landmark: LineLandmark, tol: Tolerances, domain: Any,
               pieces: int = 1) -> BoxUnion:
    r"""Boxes (k = 3) covering the line constraint ``C_L`` (4.28)-(4.30) within ``domain``.

    On each side ``s = ±1`` of the line the positions form the rectangle (line coordinates
    ``g_0`` (4.18), ``u = nu_L^T p`` (4.21))

    * ``s g_0 in [max(0, d^ - eps_d), d^ + eps_d]`` (4.28),
    * ``u in [t^L_min - t^_min - eps_t, t^L_max - t^_max + eps_t]`` for ``s = +1`` and
      ``u in [t^_max + t^L_min - eps_t, t^_min + t^L_max + eps_t]`` for ``s = -1`` (4.30),

    and ``alpha in beta_L + s pi/2 - beta^ ± eps_beta`` (4.29), wrapped into [-pi, pi].

    For axis-parallel lines the boxes are exact (the closure of ``C_L`` ∩ domain, rounded
    outwards by a few ulps); for oblique lines the rectangle is split along the line into
    ``pieces`` parts and each is replaced by its axis-aligned bounding box (conservative).
    ``pieces`` is ignored for axis-parallel lines.

    Parameters
    ----------
    percept : LinePercept
        As in :func:`in_line_constraint`.
    landmark : LineLandmark
        As in :func:`in_line_constraint`.
    tol : Tolerances
        As in :func:`in_line_constraint`.
    domain : pair of array_like, shape (3,)
        ``(lower, upper)`` of ``(x, y, alpha)`` (mm, mm, rad), e.g. :attr:`Field.domain`.
    pieces : int, optional
        Number of parts (>= 1, at most ``MAX_PIECES``; default 1) along oblique lines.

    Returns
    -------
    BoxUnion
        Empty if the seen segment is longer than the landmark plus ``2 eps_t`` or the region
        misses the domain.

    Raises
    ------
    ValueError
        If an argument has the wrong type, ``domain`` is not a valid pose domain, or
        ``pieces`` is out of range.
    """
    _check_type("percept", percept, LinePercept)
    _check_type("landmark", landmark, LineLandmark)
    _check_type("tol", tol, Tolerances)
    lo, hi = v.pose_domain("domain", domain)
    k_req = _pieces(pieces)
    k = 1 if landmark.is_axis_parallel else k_req
    scale = (float(np.max(np.abs(np.concatenate((lo[:2], hi[:2]))))) + abs(landmark.d)
             + abs(landmark.t_min) + abs(landmark.t_max) + percept.d
             + tol.line_distance(percept.d)
             + abs(percept.t_min) + abs(percept.t_max) + tol.line_t)
    pad = _PAD_ULPS * _EPS * scale
    pad_a = _PAD_ULPS * _EPS * math.pi
    parts = []
    for s in (1, -1):
        g, u = line_side_ranges(percept, landmark, tol, s)
        if u[0] > u[1]:
            continue
        e = np.linspace(u[0], u[1], k + 1)
        e[0], e[-1] = u[0], u[1]
        us = np.stack((e[:-1], e[1:]), axis=-1)                       # (k, 2)
        corners = line_rectangle_corners(landmark, g, us)                     # (k, 4, 2)
        plo = corners.min(axis=1) - pad
        phi = corners.max(axis=1) + pad
        c = landmark.beta + s * math.pi / 2 - percept.beta
        a = np.array([c - tol.line_beta - pad_a, c + tol.line_beta + pad_a])
        b = np.empty((k, 3, 2))
        b[:, :2, 0], b[:, :2, 1] = plo, phi
        b[:, 2, :] = a
        parts.append(b)
    if not parts:
        return BoxUnion.empty(3)
    wrapped = wrap_alpha_boxes(np.concatenate(parts, axis=0)).bounds
    return BoxUnion(_clip_boxes(np.array(wrapped), lo, hi).reshape(-1, 3, 2))


def line_percept_boxes(percept: LinePercept, field: Field, tol: Tolerances,
                       pieces: int = 4) -> BoxUnion:
    r"""The union of :func:`line_boxes` over all lines of ``field``, clipped to ``field.domain``.

    A seen segment carries no identity: it may be any field line it fits, so one percept
    gives boxes at several places of the field (those of lines shorter than the seen segment
    minus ``2 eps_t`` are empty).

    Parameters
    ----------
    percept : LinePercept
        The seen line.
    field : Field
        The field: its lines and its domain.
    tol : Tolerances
        The tolerances (``line_d``, ``line_d_relative``, ``line_beta``, ``line_t``).
    pieces : int, optional
        Number of parts (>= 1, at most ``MAX_PIECES``; default 4) along oblique lines.

    Returns
    -------
    BoxUnion
        The union of the covers, boxes ``(x, y, alpha)`` (mm, mm, rad) with headings in
        ``[-pi, pi]``; empty if no field line fits.

    Raises
    ------
    ValueError
        If an argument has the wrong type or ``pieces`` is out of range.
    """
    _check_type("percept", percept, LinePercept)
    _check_type("field", field, Field)
    _check_type("tol", tol, Tolerances)
    k = _pieces(pieces)
    lo, hi = field.domain
    table = _line_table(field)
    line_scale = (float(np.max(np.abs(table["d"])))
                  + float(np.max(np.abs(np.concatenate((table["t_min"], table["t_max"]))))))
    parts = []
    for straight, kk in ((True, 1), (False, k)):
        sel = table["straight"] == straight
        if sel.any():
            parts.append(_line_boxes_batch(percept, tol, {n: a[sel] for n, a in table.items()},
                                           kk, lo, hi, line_scale))
    out = np.concatenate(parts, axis=0) if parts else np.empty((0, 3, 2))
    if out.shape[0] == 0:
        return BoxUnion.empty(3)
    wrapped = wrap_alpha_boxes(out).bounds
    return BoxUnion(_clip_boxes(np.array(wrapped), lo, hi).reshape(-1, 3, 2))


_LINE_TABLES: dict[int, tuple[Field, dict[str, Array]]] = {}


def _line_table(field: Field) -> dict[str, Array]:
    """The field's lines as arrays (cached per field object)."""
    hit = _LINE_TABLES.get(id(field))
    if hit is not None and hit[0] is field:
        return hit[1]
    lines = field.lines
    straight = np.array([ln.is_axis_parallel for ln in lines])
    nu_ = np.array([ln.nu for ln in lines])
    eta_ = np.array([ln.eta for ln in lines])
    nu_[straight], eta_[straight] = np.round(nu_[straight]), np.round(eta_[straight])
    table = {"d": np.array([ln.d for ln in lines]), "beta": np.array([ln.beta for ln in lines]),
             "t_min": np.array([ln.t_min for ln in lines]),
             "t_max": np.array([ln.t_max for ln in lines]),
             "nu": nu_, "eta": eta_, "straight": straight}
    _LINE_TABLES[id(field)] = (field, table)
    return table


def _line_boxes_batch(percept: LinePercept, tol: Tolerances, t: dict[str, Array], k: int,
                      lo: Array, hi: Array, line_scale: float) -> Array:
    """:func:`line_boxes` for many lines at once (same formulas, vectorised); ``(n, 3, 2)``
    with unwrapped headings. ``line_scale`` is ``max |d_L| + max |t_L|`` over the field's
    lines (the scale of the outward rounding, as
    :func:`worldmodel.localization.constraint_kernels.line_cover`)."""
    scale = (float(np.max(np.abs(np.concatenate((lo[:2], hi[:2]))))) + line_scale
             + percept.d + tol.line_distance(percept.d) + abs(percept.t_min)
             + abs(percept.t_max) + tol.line_t)
    pad = _PAD_ULPS * _EPS * scale
    pad_a = _PAD_ULPS * _EPS * math.pi
    eps_d = tol.line_distance(percept.d)
    g_hi = percept.d + eps_d
    g_lo = max(0.0, percept.d - eps_d)
    e_t = tol.line_t
    frac = np.linspace(0.0, 1.0, k + 1)
    out = []
    for s in (1, -1):
        if s > 0:
            g = (g_lo, g_hi)
            u_lo = t["t_min"] - percept.t_min - e_t
            u_hi = t["t_max"] - percept.t_max + e_t
        else:
            g = (-g_hi, -g_lo)
            u_lo = percept.t_max + t["t_min"] - e_t
            u_hi = percept.t_min + t["t_max"] + e_t
        ok = u_lo <= u_hi
        if not ok.any():
            continue
        u_lo, u_hi = u_lo[ok], u_hi[ok]
        nu_, eta_, d = t["nu"][ok], t["eta"][ok], t["d"][ok]
        e = u_lo[:, None] + (u_hi - u_lo)[:, None] * frac[None, :]
        e[:, 0], e[:, -1] = u_lo, u_hi
        ua, ub = e[:, :-1], e[:, 1:]                                       # (L, k)
        corners = []
        for gg in g:
            for uu in (ua, ub):
                corners.append(uu[..., None] * nu_[:, None, :]
                               + (d - gg)[:, None, None] * eta_[:, None, :])
        c4 = np.stack(corners, axis=0)                                     # (4, L, k, 2)
        plo = c4.min(axis=0) - pad
        phi = c4.max(axis=0) + pad
        c = t["beta"][ok] + s * math.pi / 2 - percept.beta
        b = np.empty(ua.shape + (3, 2))
        b[..., :2, 0], b[..., :2, 1] = plo, phi
        b[..., 2, 0] = (c - tol.line_beta - pad_a)[:, None]
        b[..., 2, 1] = (c + tol.line_beta + pad_a)[:, None]
        out.append(b.reshape(-1, 3, 2))
    return np.concatenate(out, axis=0) if out else np.empty((0, 3, 2))


@dataclass(frozen=True)
class LineRegionSide:
    r"""The position part of ``C_L`` on one side of a line (figure 4.4), for drawing.

    Parameters
    ----------
    side : int
        ``s = +1`` (the side of the origin for ``d_L > 0``, ``g_0 >= 0``) or ``-1``.
    g0 : tuple of float
        ``(lo, hi)`` of the signed distance ``g_0`` (4.18) in the distance band (4.28), mm.
    u : tuple of float
        ``(lo, hi)`` of the shift ``u = nu_L^T p`` allowed by (4.30), mm; ``lo > hi`` means
        empty.
    distance_band : numpy.ndarray, shape (4, 2)
        ``(4, 2)`` corners of the distance band, drawn along ``u`` over ``draw_u`` (world
        coordinates, mm).
    shift_band : numpy.ndarray, shape (4, 2), or None
        ``(4, 2)`` corners of the shift band, drawn across the line over ``draw_g0``, or
        ``None`` if (4.30) has no solution on this side (the seen segment is longer than the
        landmark plus ``2 eps_t``).
    intersection : numpy.ndarray, shape (4, 2), or None
        ``(4, 2)`` corners of their intersection, or ``None`` if it is empty.
    draw_u, draw_g0 : tuple of float
        The extents used to draw the (infinite) bands, mm.

    Notes
    -----
    A plain record: the fields are not validated.
    """

    side: int
    g0: tuple[float, float]
    u: tuple[float, float]
    distance_band: Array
    shift_band: Array | None
    intersection: Array | None
    draw_u: tuple[float, float]
    draw_g0: tuple[float, float]


def line_position_region(percept: LinePercept, landmark: LineLandmark, tol: Tolerances,
                         margin: float | None = None) -> tuple[LineRegionSide, LineRegionSide]:
    r"""The position-only line constraint (4.28) and (4.30) (no angle), as in figure 4.4.

    Returns one :class:`LineRegionSide` per side ``s = +1, -1``: the distance band
    ``s g_0 in [max(0, d^ - eps_d), d^ + eps_d]``, the shift band of (4.30) (see
    :func:`line_boxes`) and their intersection, each as a polygon of 4 corners in world
    coordinates. The infinite bands are drawn ``margin`` beyond the landmark / the distance
    band (default: a quarter of landmark length plus ``d^ + eps_d``).

    Parameters
    ----------
    percept : LinePercept
        The seen line.
    landmark : LineLandmark
        The field line.
    tol : Tolerances
        The tolerances (``eps_d = tol.line_distance(d^)``, ``eps_t = tol.line_t``).
    margin : float, optional
        How far the bands are drawn beyond the landmark and the distance band, mm, >= 0
        (default None: a quarter of landmark length plus ``d^ + eps_d``).

    Returns
    -------
    plus, minus : LineRegionSide
        The regions on the sides ``s = +1`` and ``s = -1``.

    Raises
    ------
    ValueError
        If an argument has the wrong type, ``margin`` is negative or not finite, or so large
        that the drawn bands overflow.
    """
    _check_type("percept", percept, LinePercept)
    _check_type("landmark", landmark, LineLandmark)
    _check_type("tol", tol, Tolerances)
    reach = percept.d + tol.line_distance(percept.d)
    m = (0.25 * (landmark.length + reach) if margin is None
         else v.positive_scalar("margin", margin, allow_zero=True))
    if not math.isfinite(reach + m + landmark.length):
        raise ValueError(f"margin = {m!r} is too large: the drawn bands overflow")
    out = []
    for s in (1, -1):
        g, u = line_side_ranges(percept, landmark, tol, s)
        du = (min(landmark.t_min, u[0]) - m, max(landmark.t_max, u[1]) + m)
        dg = (0.0, reach + m) if s > 0 else (-(reach + m), 0.0)
        nonempty = u[0] <= u[1]
        out.append(LineRegionSide(s, (float(g[0]) + 0.0, float(g[1]) + 0.0),
                                  (float(u[0]), float(u[1])),
                                  line_rectangle_corners(landmark, g, du),
                                  line_rectangle_corners(landmark, dg, u) if nonempty else None,
                                  line_rectangle_corners(landmark, g, u) if nonempty else None,
                                  du, dg))
    return out[0], out[1]


# ====================================================================== dispatch and wrapping


def percept_boxes(percept: LinePercept | LandmarkPercept, field: Field, tol: Tolerances, *,
                  pieces: int = 4, cell: float = 200.0) -> BoxUnion:
    """Box cover of a percept's constraint, dispatched on the percept's type.

    :func:`line_percept_boxes` (with ``pieces``) for a
    :class:`~worldmodel.localization.percepts.LinePercept`, :func:`landmark_boxes` (with
    ``cell``) for a :class:`~worldmodel.localization.percepts.LandmarkPercept`; the other
    keyword is ignored (but validated).

    Parameters
    ----------
    percept : LinePercept or LandmarkPercept
        The percept.
    field : Field
        The field (its lines or landmarks, and its domain).
    tol : Tolerances
        The tolerances of the constraints.
    pieces : int, optional
        Number of parts (>= 1, at most ``MAX_PIECES``; default 4) along oblique lines.
    cell : float, optional
        Cell side of a landmark cover, mm (> 0; default 200).

    Returns
    -------
    BoxUnion
        The cover, boxes ``(x, y, alpha)`` (mm, mm, rad) with headings in ``[-pi, pi]``.

    Raises
    ------
    ValueError
        If ``percept`` is not a percept, another argument has the wrong type, or ``pieces``
        or ``cell`` are out of range.
    """
    _pieces(pieces)
    v.positive_scalar("cell", cell)
    if isinstance(percept, LinePercept):
        return line_percept_boxes(percept, field, tol, pieces=pieces)
    if isinstance(percept, LandmarkPercept):
        return landmark_boxes(percept, field, tol, cell=cell)
    raise ValueError(f"percept must be a LinePercept or a LandmarkPercept, got "
                     f"{type(percept).__name__}")


def wrap_alpha_boxes(bounds: ArrayLike) -> BoxUnion:
    r"""Boxes ``(x, y, alpha)`` whose alpha intervals may leave [-pi, pi], brought into [-pi, pi].

    Each alpha interval ``[a, b]`` is shifted by a multiple of 2 pi so that ``a`` lies in
    [-pi, pi); if it then crosses pi it is split into ``[a, pi]`` and ``[-pi, b - 2 pi]`` (two
    boxes with the same position part). Intervals of width ``>= 2 pi`` become ``[-pi, pi]``.
    The set of angles modulo 2 pi is preserved.

    Parameters
    ----------
    bounds : array_like, shape (n, 3, 2)
        ``(n, 3, 2)`` array of (lower, upper) per box and axis ``(x, y, alpha)`` (mm, mm,
        rad), finite, lower <= upper.

    Returns
    -------
    BoxUnion
        The boxes, headings in ``[-pi, pi]``; a box whose interval crosses pi is split in two
        (the extra boxes follow the ``n`` first ones).

    Raises
    ------
    ValueError
        If ``bounds`` is not a finite ``(n, 3, 2)`` array or a box has lower > upper.
    """
    arr = v.finite_array("bounds", bounds, shape=(None, 3, 2))
    bad = arr[..., 0] > arr[..., 1]
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise ValueError(f"bounds: box {i} has lower > upper on axis {j} "
                         f"({arr[i, j, 0]!r} > {arr[i, j, 1]!r})")
    lo, hi = arr[:, 2, 0], arr[:, 2, 1]
    # a width beyond the float range is >= 2 pi (full); only a full interval's shifted upper
    # end can overflow, and it is not used
    with np.errstate(over="ignore", invalid="ignore"):
        full = hi - lo >= _TWO_PI
        shift = _TWO_PI * np.floor((lo + math.pi) / _TWO_PI)
        lo1 = lo - shift
        hi1 = hi - shift
    lo1c = np.clip(lo1, -math.pi, math.pi)
    a_lo = np.where(full, -math.pi, lo1c)
    a_hi = np.where(full, math.pi, np.maximum(np.minimum(hi1, math.pi), lo1c))
    second = ~full & (hi1 > math.pi)
    first = arr.copy()
    first[:, 2, 0], first[:, 2, 1] = a_lo, a_hi
    extra = arr[second].copy()
    extra[:, 2, 0] = -math.pi
    extra[:, 2, 1] = np.clip(hi1[second] - _TWO_PI, -math.pi, math.pi)
    return BoxUnion(np.concatenate((first, extra), axis=0))
