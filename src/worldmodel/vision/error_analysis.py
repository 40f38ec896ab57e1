r"""Error analysis of the tilt corrections, thesis §2.3 ("Fehleranalyse").

Three error sources of §2.3 and one comparison the book adds:

* §2.3.1 -- a wrong camera height in the horizon (intercept) method, (2.41):
  :func:`horizon_tilt_error`.
* §2.3.2 -- the intercept-theorem ("Strahlensatz") approximation (2.32)/(2.42), studied as a
  function of the true tilt :math:`\beta^*` with the exact landmark angles (2.43)/(2.44)
  (:func:`worldmodel.vision.reference.landmark_angles_from_tilt`, where the thesis first states
  the formula as (2.33)/(2.34)), the deviation (2.45) (:func:`intercept_deviation`), the
  tilts that keep the landmark in view (2.46) (:func:`visible_tilt_range`), the landmark's
  angular size (2.47) (:func:`landmark_angular_size`) and the largest deviation over the
  visible tilts, fig. 2.12 right (:func:`max_intercept_deviation`).
* §2.3.3 -- neglecting the roll :math:`\theta` in the ball method, (2.48)-(2.52), fig. 2.13:
  :func:`worldmodel.vision.reference.measured_image_height` and :func:`roll_tilt_error`
  (vectorised; the scalar tilts with the roll neglected, corrected and printed, are
  :func:`worldmodel.vision.reference.tilt_from_ball_ignoring_roll` and ``..._printed``).
* The book's comparison table: how much a one-pixel measurement error moves each method's tilt
  and the distance computed with it (:func:`pixel_sensitivity`, :func:`sensitivity_table`).

Misprints of the thesis are kept beside the corrected forms, with the suffix ``_printed``,
for the errata page:

* (2.43)/(2.44) print :math:`\tan` where :math:`\arctan` is meant
  (:func:`landmark_angles_from_tilt_printed`);
* (2.42) = (2.32) prints a minus before :math:`\frac{h}{H}\tan\gamma`
  (:func:`intercept_deviation_printed` uses it);
* (2.46) centres the tilt interval on 0 instead of on
  :math:`\frac12(\arctan\frac hd - \arctan\frac{H-h}d)` (:func:`visible_tilt_range_printed`);
* (2.52) drops the :math:`\frac\pi2` and flips the sign of the arccos term against the
  corrected (2.18) (:func:`worldmodel.vision.reference.tilt_from_ball_ignoring_roll_printed`).

Conventions (book page *Notation and conventions*): lengths in mm, angles in rad; the tilt
:math:`\beta > 0` looks down; :math:`\gamma` is the angle from the image centre *up* to the top
of the landmark (or to the ball centre), :math:`\delta` the angle from the image centre *down*
to the landmark's foot; :math:`h` is the camera height, :math:`H` the landmark height,
:math:`d` the distance on the ground. The roll :math:`\theta` of §2.3.3 has the sign of
:attr:`worldmodel.vision.camera.CameraPose.roll` when the image coordinates ``(x, y)`` of (2.48)
point right and up (checked against :meth:`worldmodel.vision.camera.Camera.project` by the tests).

The tilt formulas themselves -- (2.18), (2.32) corrected and printed, the implicit method
(2.35) and the corner method (2.27) -- live in :mod:`worldmodel.vision.reference`; this module
applies them (element-wise where it evaluates grids), so every curve and table here is computed with
exactly the functions the book's chapters use.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from worldmodel.core import validation as v
from worldmodel.vision.camera import Camera
from worldmodel.core.exceptions import (
    AmbiguousRootError, BehindCameraError, DegenerateCornerError, HorizonError, NoRootError, NotInViewError,
)

#: the documented domain errors, which pass through unchanged
DOMAIN_ERRORS = (AmbiguousRootError, BehindCameraError, DegenerateCornerError, HorizonError,
                 NoRootError, NotInViewError)
from worldmodel.vision.reference import (
    landmark_angles_from_tilt, landmark_heights, measured_image_height, order_corner_points, tilt_from_ball, tilt_from_corner, tilt_implicit, tilt_intercept, tilt_intercept_printed,
)
from worldmodel.vision.robots import RobotSpec, get_robot

__all__ = [
    "horizon_tilt_error",
    "landmark_angles_from_tilt_printed",
    "intercept_deviation", "intercept_deviation_printed",
    "landmark_angular_size", "landmark_fit_distance",
    "visible_tilt_range", "visible_tilt_range_printed", "visible_tilt_range_literal",
    "visible_tilt_range_literal_at_tilt",
    "MaxDeviation", "max_intercept_deviation",
    "roll_tilt_error",
    "BALL_RADIUS", "LANDMARK_HEIGHT", "CORNER_ARM", "PixelSensitivity",
    "pixel_sensitivity", "sensitivity_table",
]

Array = NDArray[np.float64]
FloatOrArray = float | Array
#: a synthesized scene: the exact pixels, the method's tilt from pixels, the perturbations
Scene = tuple[Array, Callable[[Array], float], dict[str, Array]]

# --------------------------------------------------------------------------- helpers


def _fov(name: str, value: Any) -> float:
    return v.in_range(name, value, 0.0, math.pi, closed=False)


def _elementwise(func: Callable[..., float], *args: Any) -> Array:
    """Apply a scalar function of :mod:`worldmodel.vision.reference` element-wise over broadcast
    arrays."""
    arrays = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in args])
    ufunc = np.frompyfunc(func, len(arrays), 1)
    return np.asarray(ufunc(*arrays), dtype=float)




# =========================================================================== §2.3.1 (2.41)


@v.returns_finite
def horizon_tilt_error(h_error: ArrayLike, d: ArrayLike) -> FloatOrArray:
    r"""Tilt error of the horizon method caused by a wrong camera height, thesis (2.41).

    .. math:: \tan\beta_e = \frac{h_e}{d}\quad\Longrightarrow\quad
              \beta_e = \arctan\frac{h_e}{d}

    If the camera height is off by :math:`h_e`, the horizon is marked on the landmark at the
    wrong height; at distance :math:`d` that mark is seen under the angle :math:`\beta_e` from
    the true horizon. (For the intercept method (2.32) with exact angles and true tilt 0 this
    is exact: the estimate with height :math:`h + h_e` is :math:`\arctan(h_e/d)`.)

    Parameters
    ----------
    h_error : array_like
        Error of the camera height :math:`h_e` (mm, any sign, finite).
    d : array_like
        Distance to the landmark on which the horizon is marked (mm, > 0); broadcast against
        ``h_error``.

    Returns
    -------
    beta_e : float or numpy.ndarray
        The signed tilt error :math:`\beta_e` (rad), a float for scalar input.

    Raises
    ------
    ValueError
        If an argument is not finite, ``d`` is not > 0, or the shapes do not broadcast.

    Notes
    -----
    The thesis quotes :math:`h_e = 3` cm at :math:`d = 1` m as "0.03"; exactly it is
    :math:`\arctan 0.03 = 0.029991` rad (1.718 deg).
    """
    he = v.finite_array("h_error", h_error)
    dd = v.positive_array("d", unit="mm", value=d)
    he, dd = v.broadcast(h_error=he, d=dd)
    return v.float_or_array(np.arctan(he / dd))


# =========================================================================== §2.3.2 (2.42)-(2.47)




@v.returns_finite
def landmark_angles_from_tilt_printed(beta_true: ArrayLike, d: ArrayLike, h: float,
                                      H: float) -> tuple[FloatOrArray, FloatOrArray]:
    r"""(2.43)/(2.44) exactly as printed, with :math:`\tan` for :math:`\arctan` -- for the errata.

    .. math:: \gamma = \tan\frac{H-h}{d} + \beta^*,\qquad \delta = \tan\frac{h}{d} - \beta^*

    Agrees with :func:`~worldmodel.vision.reference.landmark_angles_from_tilt` only to first
    order: the difference is :math:`\tan x - \arctan x = \frac23 x^3 + O(x^5)` with
    :math:`x = (H-h)/d` resp. :math:`h/d`, independent of the tilt.

    Parameters
    ----------
    beta_true : array_like
        True tilt(s) :math:`\beta^*` (rad, finite).
    d : array_like
        Ground distance to the landmark (mm, > 0); broadcast against ``beta_true``.
    h, H : float
        Camera and landmark height (mm, > 0).

    Returns
    -------
    gamma : float or numpy.ndarray
        The printed (2.43): angle up to the landmark's top (rad), a float for scalar input.
    delta : float or numpy.ndarray
        The printed (2.44): angle down to the landmark's foot (rad), a float for scalar input.

    Raises
    ------
    ValueError
        If an argument is not finite or not > 0, or the shapes do not broadcast.
    """
    b = v.finite_array("beta_true", beta_true)
    dd = v.positive_array("d", unit="mm", value=d)
    hh = v.positive_scalar("h", h)
    HH = v.positive_scalar("H", H)
    b, dd = v.broadcast(beta_true=b, d=dd)
    return v.float_or_array(np.tan((HH - hh) / dd) + b), v.float_or_array(np.tan(hh / dd) - b)


def _deviation(estimator: Callable[..., float], beta_true: ArrayLike, d: ArrayLike, h: float,
               H: float) -> FloatOrArray:
    hh, HH = landmark_heights(h, H)
    b = v.finite_array("beta_true", beta_true)
    dd = v.positive_array("d", unit="mm", value=d)
    b, dd = v.broadcast(beta_true=b, d=dd)
    gamma, delta = landmark_angles_from_tilt(b, dd, hh, HH)
    flat = np.asarray(gamma) + np.asarray(delta) <= 0
    if np.any(flat):
        raise ValueError(f"d must be small enough for the landmark to have an image: at d = "
                         f"{v.show(dd[flat])} mm its angular size gamma + delta rounds to 0")
    estimate = _elementwise(estimator, gamma, delta, hh, HH)
    return v.float_or_array(np.abs(b - estimate))


@v.returns_finite
def intercept_deviation(beta_true: ArrayLike, d: ArrayLike, h: float, H: float) -> FloatOrArray:
    r"""Deviation of the intercept-theorem tilt from the true tilt, thesis (2.45), fig. 2.12 left.

    .. math:: \bigl|\beta^* - \beta(\beta^*)\bigr|,\qquad
              \beta(\beta^*) = \arctan\Bigl(\frac{h-H}{H}\tan\delta + \frac hH\tan\gamma\Bigr)

    with :math:`\beta(\cdot)` the corrected (2.32)/(2.42)
    (:func:`worldmodel.vision.reference.tilt_intercept`) applied to the exact angles
    :math:`\gamma, \delta` of (2.43)/(2.44)
    (:func:`~worldmodel.vision.reference.landmark_angles_from_tilt`). The Strahlensatz (2.28) is
    exact for a level camera, so the deviation vanishes at :math:`\beta^* = 0`.

    Parameters
    ----------
    beta_true : array_like
        True tilt(s) :math:`\beta^*` (rad); a grid for the figure.
    d : array_like
        Distance to the landmark (mm, > 0); broadcast against ``beta_true``.
    h, H : float
        Camera and landmark height (mm), :math:`0 < h < H`.

    Returns
    -------
    deviation : float or numpy.ndarray
        The deviation in rad (float for scalar input).

    Raises
    ------
    ValueError
        For bad arguments (not finite, ``d`` not > 0, not ``0 < h < H``), or if ``d`` is so
        large that the landmark's angular size rounds to 0.
    """
    return _deviation(tilt_intercept, beta_true, d, h, H)


@v.returns_finite
def intercept_deviation_printed(beta_true: ArrayLike, d: ArrayLike, h: float,
                                H: float) -> FloatOrArray:
    r"""(2.45) with the printed (2.42)/(2.32), for the errata.

    The printed formula has a minus before :math:`\frac hH\tan\gamma`.
    Uses :func:`worldmodel.vision.reference.tilt_intercept_printed`. With exact angles and a
    level camera it returns :math:`\arctan\frac{2h(H-h)}{dH}` instead of 0: the printed sign is
    wrong.

    Parameters
    ----------
    beta_true : array_like
        True tilt(s) :math:`\beta^*` (rad).
    d : array_like
        Distance to the landmark (mm, > 0); broadcast against ``beta_true``.
    h, H : float
        Camera and landmark height (mm), :math:`0 < h < H`.

    Returns
    -------
    deviation : float or numpy.ndarray
        The deviation of the printed formula, rad (float for scalar input).

    Raises
    ------
    ValueError
        As :func:`intercept_deviation`.
    """
    return _deviation(tilt_intercept_printed, beta_true, d, h, H)


@v.returns_finite
def landmark_angular_size(d: ArrayLike, h: float, H: float) -> FloatOrArray:
    r"""The angle the whole landmark subtends in the image, thesis (2.47).

    .. math:: \gamma + \delta = \arctan\frac hd + \arctan\frac{H-h}{d}

    Independent of the tilt (it is the angle between the rays to the foot and to the top).

    Parameters
    ----------
    d : array_like
        Ground distance (mm, > 0).
    h, H : float
        Camera and landmark height (mm, > 0).

    Returns
    -------
    size : float or numpy.ndarray
        The angle :math:`\gamma + \delta`, rad (float for scalar ``d``).

    Raises
    ------
    ValueError
        If an argument is not finite or not > 0.
    """
    dd = v.positive_array("d", unit="mm", value=d)
    hh = v.positive_scalar("h", h)
    HH = v.positive_scalar("H", H)
    return v.float_or_array(np.arctan(hh / dd) + np.arctan((HH - hh) / dd))


@v.returns_finite
def landmark_fit_distance(h: float, H: float, fov_v: float) -> float:
    r"""The smallest distance at which the whole landmark fits into the vertical field of view.

    The root of :math:`\arctan\frac hd + \arctan\frac{H-h}{d} = \theta` (2.47); with
    :math:`\tan(a + b)` it is the positive root of
    :math:`d^2 - H\cot\theta\, d - h(H-h) = 0`:

    .. math:: d_{\min} = \tfrac12\Bigl(H\cot\theta + \sqrt{H^2\cot^2\theta + 4h(H-h)}\Bigr)

    Nearer than :math:`d_{\min}` no tilt shows the landmark completely; the range (2.46) is
    empty.

    Parameters
    ----------
    h, H : float
        Camera and landmark height (mm), :math:`0 < h < H`.
    fov_v : float
        Vertical opening angle :math:`\theta` (rad, in (0, pi)).

    Returns
    -------
    d_min : float
        The distance :math:`d_{\min}`, mm.

    Raises
    ------
    ValueError
        If an argument is not finite, not ``0 < h < H``, or ``fov_v`` is not in (0, pi).
    """
    hh, HH = landmark_heights(h, H)
    th = _fov("fov_v", fov_v)
    cot = math.cos(th) / math.sin(th)
    return 0.5 * (HH * cot + math.sqrt((HH * cot) ** 2 + 4.0 * hh * (HH - hh)))


def _check_fits(dd: Array, hh: float, HH: float, th: float) -> tuple[Array, Array]:
    """arctan((H-h)/d), arctan(h/d); ValueError where the landmark is larger than the view."""
    a_top = np.arctan((HH - hh) / dd)
    a_foot = np.arctan(hh / dd)
    too_big = a_top + a_foot > th
    if np.any(too_big):
        # the closed form can land an ulp beyond the exact root: tolerate that
        too_big &= (a_top + a_foot - th) > 1e-12
    if np.any(too_big):
        d_min = landmark_fit_distance(hh, HH, th)
        raise ValueError(
            f"d must be >= {d_min:.6g} mm: nearer, the landmark (H = {HH:g}, h = {hh:g}) does not "
            f"fit into the vertical field of view fov_v = {math.degrees(th):g} deg; got d = "
            f"{v.show(dd[too_big])}"
        )
    return a_top, a_foot


@v.returns_finite
def visible_tilt_range(d: ArrayLike, h: float, H: float,
                       fov_v: float) -> tuple[FloatOrArray, FloatOrArray]:
    r"""The true tilts that keep the whole landmark in view, (2.46) derived.

    The top is in view while :math:`\gamma \le \theta/2`, the foot while
    :math:`\delta \le \theta/2`; with (2.43)/(2.44):

    .. math:: \arctan\frac hd - \frac\theta2 \;\le\; \beta^* \;\le\;
              \frac\theta2 - \arctan\frac{H-h}{d}

    At the lower bound the foot lies on the lower image border, at the upper bound the top on
    the upper border. The width is :math:`\theta - (\gamma + \delta)` as printed in (2.46), but
    the interval is centred on :math:`\frac12(\arctan\frac hd - \arctan\frac{H-h}d)`, not on 0
    (:func:`visible_tilt_range_printed`).

    Parameters
    ----------
    d : array_like
        Ground distance (mm, > 0); every entry >= :func:`landmark_fit_distance`.
    h, H : float
        Camera and landmark height (mm), :math:`0 < h < H`.
    fov_v : float
        Vertical opening angle :math:`\theta` (rad, in (0, pi)), e.g. 44 deg for the Aibo.

    Returns
    -------
    lo, hi : float or numpy.ndarray
        The bounds (rad), floats for scalar ``d``.

    Raises
    ------
    ValueError
        For bad arguments, or if at some ``d`` the landmark does not fit into the view (the
        range is empty).
    """
    hh, HH = landmark_heights(h, H)
    th = _fov("fov_v", fov_v)
    dd = v.positive_array("d", unit="mm", value=d)
    a_top, a_foot = _check_fits(dd, hh, HH, th)
    lo = a_foot - th / 2
    hi = np.maximum(th / 2 - a_top, lo)       # equal at d_min; never an ulp-reversed interval
    return v.float_or_array(lo), v.float_or_array(hi)


@v.returns_finite
def visible_tilt_range_printed(d: ArrayLike, h: float, H: float,
                               fov_v: float) -> tuple[FloatOrArray, FloatOrArray]:
    r"""(2.46) as printed, read as a symmetric interval.

    The interval is :math:`\pm\frac12(\theta - (\gamma+\delta))`.
    The thesis prints ":math:`\frac{-\theta - \gamma + \delta}{2} \le \beta^* \le
    \frac{\theta - \gamma + \delta}{2}`" and says that :math:`\gamma + \delta` is the angle of
    the whole landmark; the only reading consistent with that remark is

    .. math:: -\frac{\theta - (\gamma+\delta)}{2} \le \beta^* \le \frac{\theta - (\gamma+\delta)}{2}

    with :math:`\gamma + \delta` from (2.47). Its width is right, but it is centred on 0
    instead of on :math:`\frac12(\arctan\frac hd - \arctan\frac{H-h}d)`
    (:func:`visible_tilt_range`). Same arguments and errors as :func:`visible_tilt_range`.

    Parameters
    ----------
    d : array_like
        Ground distance (mm, > 0); every entry >= :func:`landmark_fit_distance`.
    h, H : float
        Camera and landmark height (mm), :math:`0 < h < H`.
    fov_v : float
        Vertical opening angle :math:`\theta` (rad, in (0, pi)).

    Returns
    -------
    lo, hi : float or numpy.ndarray
        The bounds :math:`\mp\frac12(\theta - (\gamma+\delta))` (rad), floats for scalar ``d``.

    Raises
    ------
    ValueError
        As :func:`visible_tilt_range`.
    """
    hh, HH = landmark_heights(h, H)
    th = _fov("fov_v", fov_v)
    dd = v.positive_array("d", unit="mm", value=d)
    a_top, a_foot = _check_fits(dd, hh, HH, th)
    half = np.maximum((th - (a_top + a_foot)) / 2, 0.0)
    return v.float_or_array(-half), v.float_or_array(half)


@v.returns_finite
def visible_tilt_range_literal(d: ArrayLike, h: float, H: float,
                               fov_v: float) -> tuple[FloatOrArray, FloatOrArray]:
    r"""(2.46) read literally, with the angles of the level camera (2.47).

    :math:`\frac{-\theta - \gamma + \delta}{2} \le \beta^* \le \frac{\theta - \gamma + \delta}{2}`,
    with :math:`\gamma, \delta` of the level camera, :math:`\gamma = \arctan\frac{H-h}d`,
    :math:`\delta = \arctan\frac hd` (2.47).

    Its centre :math:`\frac{\delta - \gamma}2` is the centre of the derived range
    (:func:`visible_tilt_range`), but its width is :math:`\theta`: the landmark's own angle
    :math:`\gamma + \delta` is not subtracted, so at its ends the landmark is partly out of
    view. Same arguments and errors as :func:`visible_tilt_range`.

    Parameters
    ----------
    d : array_like
        Ground distance (mm, > 0); every entry >= :func:`landmark_fit_distance`.
    h, H : float
        Camera and landmark height (mm), :math:`0 < h < H`.
    fov_v : float
        Vertical opening angle :math:`\theta` (rad, in (0, pi)).

    Returns
    -------
    lo, hi : float or numpy.ndarray
        The bounds (rad), floats for scalar ``d``.

    Raises
    ------
    ValueError
        As :func:`visible_tilt_range`.
    """
    hh, HH = landmark_heights(h, H)
    th = _fov("fov_v", fov_v)
    dd = v.positive_array("d", unit="mm", value=d)
    a_top, a_foot = _check_fits(dd, hh, HH, th)
    return v.float_or_array((-th - a_top + a_foot) / 2), v.float_or_array((th - a_top + a_foot) / 2)


@v.returns_finite
def visible_tilt_range_literal_at_tilt(d: ArrayLike, h: float, H: float,
                                       fov_v: float) -> tuple[FloatOrArray, FloatOrArray]:
    r"""(2.46) read literally, with :math:`\gamma, \delta` taken at the tilt :math:`\beta^*` itself.

    :math:`\frac{-\theta - \gamma + \delta}{2} \le \beta^* \le \frac{\theta - \gamma + \delta}{2}`
    with the corrected (2.43)/(2.44), :math:`\gamma = \arctan\frac{H-h}d + \beta^*`,
    :math:`\delta = \arctan\frac hd - \beta^*`: :math:`\delta - \gamma` falls by
    :math:`2\beta^*`, so the condition is :math:`2\beta^* \le \frac{\pm\theta + \arctan\frac hd
    - \arctan\frac{H-h}d}{2}`, the range

    .. math:: \frac{-\theta + \arctan\frac hd - \arctan\frac{H-h}d}{4} \le \beta^* \le
              \frac{\theta + \arctan\frac hd - \arctan\frac{H-h}d}{4},

    centred on half the derived range's centre, of the width :math:`\theta/2`. (:func:`visible_tilt_range_literal`
    takes :math:`\gamma, \delta` of the level camera, :math:`\beta^* = 0`.) Same arguments and
    errors as :func:`visible_tilt_range`.

    Parameters
    ----------
    d : array_like
        Ground distance (mm, > 0); every entry >= :func:`landmark_fit_distance`.
    h, H : float
        Camera and landmark height (mm), :math:`0 < h < H`.
    fov_v : float
        Vertical opening angle :math:`\theta` (rad, in (0, pi)).

    Returns
    -------
    lo, hi : float or numpy.ndarray
        The bounds (rad), floats for scalar ``d``.

    Raises
    ------
    ValueError
        As :func:`visible_tilt_range`.
    """
    hh, HH = landmark_heights(h, H)
    th = _fov("fov_v", fov_v)
    dd = v.positive_array("d", unit="mm", value=d)
    a_top, a_foot = _check_fits(dd, hh, HH, th)
    return (v.float_or_array((-th - a_top + a_foot) / 4),
            v.float_or_array((th - a_top + a_foot) / 4))


@dataclass(frozen=True)
class MaxDeviation:
    r"""Result of :func:`max_intercept_deviation` (arrays of the shape of ``d``; angles in rad).

    Parameters
    ----------
    d : numpy.ndarray
        The distances (mm).
    maximum : numpy.ndarray
        The largest deviation (2.45) over the tilt range, rad.
    tilt_at_max : numpy.ndarray
        The tilt where the maximum is attained, rad.
    lo, hi : numpy.ndarray
        The tilt range searched, rad.
    at_end : numpy.ndarray of bool
        True where the maximum lies at an end of the range.
    at_lower_end : numpy.ndarray of bool
        True where it is attained at ``lo``.

    Attributes
    ----------
    d
        The distances (mm).
    maximum
        :math:`\max_{\beta^*} |\beta^* - \beta(\beta^*)|` over the tilt range.
    tilt_at_max
        The tilt :math:`\beta^*` where the maximum is attained.
    lo, hi
        The tilt range searched.
    at_end
        True where the maximum lies at an end of the range (up to the sampling and the
        refinement tolerance) -- the thesis' claim; ``at_lower_end`` says which end.
    at_lower_end
        True where it is attained at ``lo`` (the landmark's foot on the lower image border).
    """

    d: Array
    maximum: Array
    tilt_at_max: Array
    lo: Array
    hi: Array
    at_end: NDArray[np.bool_]
    at_lower_end: NDArray[np.bool_]

    def maximum_deg(self) -> Array:
        """The maximum deviation in degrees (as plotted in fig. 2.12 right).

        Returns
        -------
        numpy.ndarray
            ``maximum`` converted to degrees, of the shape of ``d``.
        """
        return np.degrees(self.maximum)


@v.returns_finite
def max_intercept_deviation(d: ArrayLike, h: float, H: float, fov_v: float, *,
                            samples: int = 201, tilt_range: str = "derived",
                            formula: str = "corrected") -> MaxDeviation:
    r"""Largest intercept-theorem deviation (2.45) over the visible tilts (2.46), fig. 2.12 right.

    For each distance the deviation :func:`intercept_deviation` is evaluated on ``samples``
    equally spaced tilts spanning the range, both ends included; where the largest sample is an
    interior one, the maximum is refined by a bounded scalar search between its neighbours
    (:func:`scipy.optimize.minimize_scalar`). Nothing is fitted or tuned.

    Parameters
    ----------
    d : array_like
        Distances (mm, > 0); each >= :func:`landmark_fit_distance` ``(h, H, fov_v)``.
    h, H : float
        Camera and landmark height (mm), :math:`0 < h < H`; fig. 2.12: h = 150, H = 350.
    fov_v : float
        Vertical opening angle :math:`\theta` (rad, in (0, pi)); the Aibo's is 44 deg.
    samples : int, optional
        Number of tilts per distance (3 to 100000; 201 by default).
    tilt_range : str, optional
        ``"derived"`` (default, :func:`visible_tilt_range`), ``"printed"``
        (:func:`visible_tilt_range_printed`, the symmetric reading of the printed (2.46)) or
        ``"literal"`` (:func:`visible_tilt_range_literal`, the printed grouping as it stands, with
        the level camera's angles) or ``"literal_at_tilt"``
        (:func:`visible_tilt_range_literal_at_tilt`, the same with the angles at the tilt itself).
    formula : str, optional
        ``"corrected"`` (default, :func:`intercept_deviation`) or ``"printed"``
        (:func:`intercept_deviation_printed`).

    Returns
    -------
    MaxDeviation
        The maxima, where they are attained, and whether that is an end of the range.

    Raises
    ------
    ValueError
        For bad arguments, or if at some ``d`` the landmark does not fit into the view.
    """
    samples = v.integer("samples", samples, minimum=3, maximum=100_000)
    ranges = {"derived": visible_tilt_range, "printed": visible_tilt_range_printed,
              "literal": visible_tilt_range_literal,
              "literal_at_tilt": visible_tilt_range_literal_at_tilt}
    formulas = {"corrected": intercept_deviation, "printed": intercept_deviation_printed}
    v.choice("tilt_range", tilt_range, sorted(ranges))
    v.choice("formula", formula, sorted(formulas))
    dd = v.positive_array("d", unit="mm", value=d)
    lo, hi = (np.asarray(x, dtype=float) for x in ranges[tilt_range](dd, h, H, fov_v))
    dev = formulas[formula]
    flat_d, flat_lo, flat_hi = dd.ravel(), lo.ravel(), hi.ravel()
    t = np.linspace(0.0, 1.0, int(samples))
    grid = flat_lo[:, None] + (flat_hi - flat_lo)[:, None] * t[None, :]
    values = np.asarray(dev(grid, flat_d[:, None], h, H), dtype=float).reshape(grid.shape)
    idx = np.argmax(values, axis=1)
    rows = np.arange(grid.shape[0])
    best = values[rows, idx].copy()
    where = grid[rows, idx].copy()
    for k in np.flatnonzero((idx > 0) & (idx < samples - 1)):
        a, b = grid[k, idx[k] - 1], grid[k, idx[k] + 1]
        res = optimize.minimize_scalar(lambda x, k=k: -float(dev(x, flat_d[k], h, H)),
                                       bounds=(a, b), method="bounded",
                                       options={"xatol": 1e-12})
        if -res.fun > best[k]:
            best[k], where[k] = -res.fun, float(res.x)
    width = flat_hi - flat_lo
    tol = 1e-9 + 1e-9 * np.abs(width)
    at_lower = np.abs(where - flat_lo) <= tol
    at_upper = np.abs(where - flat_hi) <= tol
    shape = dd.shape
    return MaxDeviation(d=dd.copy(), maximum=best.reshape(shape), tilt_at_max=where.reshape(shape),
                        lo=lo.reshape(shape), hi=hi.reshape(shape),
                        at_end=(at_lower | at_upper).reshape(shape),
                        at_lower_end=at_lower.reshape(shape))


# =========================================================================== §2.3.3 (2.48)-(2.52)




@v.returns_finite
def roll_tilt_error(x: ArrayLike, roll: ArrayLike, y: ArrayLike = 1.0,
                    f: float = 3.5) -> FloatOrArray:
    r"""Tilt error of the ball method when the roll is neglected, (2.48)-(2.52), fig. 2.13 right.

    The method reads the ball centre's elevation from the measured height :math:`\tilde y`
    (2.50) as :math:`\tilde\gamma = \arctan(\tilde y/f)` (2.51) where the unrolled image gives
    :math:`\gamma = \arctan(y/f)`. The tilt (2.52) -- corrected,
    :math:`\beta = \frac\pi2 + \gamma - \arccos(\frac{h-\rho}\rho\sin\alpha)` as (2.18) -- is
    linear in :math:`\gamma` with slope 1 and the ball's angular radius :math:`\alpha` does not
    change under roll, so

    .. math:: |\tilde\beta - \beta| = \Bigl|\arctan\frac{x\sin\theta + y\cos\theta}{f}
              - \arctan\frac yf\Bigr| .

    It vanishes at :math:`\theta = 0`, and for :math:`\theta \ne 0` at
    :math:`x = y\tan(\theta/2)` (where :math:`\tilde y = y`), growing with the distance of
    :math:`x` from there; :math:`(x, \theta)` and :math:`(-x, -\theta)` give the same error,
    so the sign of the roll matters when :math:`x \ne 0`.

    Parameters
    ----------
    x : array_like
        Horizontal position of the ball centre in the unrolled image, relative to the centre
        (mm on the chip).
    roll : array_like
        Roll :math:`\theta` (rad, in [-pi, pi]); broadcast against ``x``.
    y : array_like, optional
        Vertical position (mm); fig. 2.13: 1 mm (the default), nearly the top of the Aibo
        ERS-7's chip.
    f : float, optional
        Focal length (mm, > 0); fig. 2.13: 3.5 mm (the default).

    Returns
    -------
    error : float or numpy.ndarray
        The error (rad), a float for scalar input. It equals the absolute difference of
        ``tilt_from_ball_ignoring_roll(alpha, x, y, roll, f, h, rho)`` and
        ``tilt_from_ball_ignoring_roll(alpha, x, y, 0, f, h, rho)`` of
        :mod:`worldmodel.vision.reference` for every ball (alpha, h, rho) -- the tests check
        that.

    Raises
    ------
    ValueError
        If an argument is not finite, ``f`` is not > 0, ``roll`` lies outside [-pi, pi], or
        the shapes do not broadcast.
    """
    ff = v.positive_scalar("f", f)
    yy = v.finite_array("y", y)
    y_tilde = np.asarray(measured_image_height(x, yy, roll), dtype=float)
    y_true = np.broadcast_to(yy, y_tilde.shape)
    return v.float_or_array(np.abs(np.arctan(y_tilde / ff) - np.arctan(y_true / ff)))


# =========================================================================== pixel sensitivity


#: Ball radii (mm) of the book's sensitivity table: the Aibo-league ball, the Nao's 65 mm ball.
BALL_RADIUS: dict[str, float] = {"aibo": 45.0, "nao": 32.5}
#: Landmark heights (mm): the Aibo-era goal of the thesis' examples, the SPL goal post.
LANDMARK_HEIGHT: dict[str, float] = {"aibo": 350.0, "nao": 800.0}
#: Length (mm) of the two arms of the field-line corner used for the corner method: the
#: points p2, p3 are taken this far from the corner point along its lines.
CORNER_ARM: dict[str, float] = {"aibo": 300.0, "nao": 300.0}

_MEASUREMENTS = {"ball": ("radius", "centre row"),
                 "intercept": ("top row", "foot row"),
                 "implicit": ("top row", "foot row"),
                 "corner": ("corner row", "arm row")}


@dataclass(frozen=True)
class PixelSensitivity:
    """One row of the sensitivity table: a method, a measurement, a pixel error.

    Parameters
    ----------
    robot : str
        Robot key (``'aibo'``, ``'nao'``).
    method : str
        ``'ball'``, ``'intercept'``, ``'implicit'`` or ``'corner'``.
    measurement : str
        Which pixel measurement is perturbed.
    d : float
        True ground distance of the reference object, mm.
    h : float
        Camera height, mm.
    size : float
        Ball radius, landmark height or corner arm length, mm.
    tilt_deg : float
        True camera tilt, deg.
    px : float
        Size of the measurement error, pixels.
    estimate_deg : float
        The method's tilt from the exact pixels, deg.
    dtilt_deg, dtilt_deg_minus : float
        Change of the estimated tilt, deg, for the measurement larger / smaller by ``px``.
    ddist_mm, ddist_mm_minus : float
        The resulting change of the ground distance of the object's foot point, mm.

    Attributes
    ----------
    robot, method, measurement
        Robot key (``'aibo'``, ``'nao'``); method (``'ball'``, ``'intercept'``,
        ``'implicit'``, ``'corner'``); which pixel measurement is perturbed (``'radius'``,
        ``'centre row'``; ``'top row'``, ``'foot row'``; ``'corner row'`` (p1), ``'arm row'``
        (p2)).
    d, h, size
        True ground distance of the reference object, camera height, and the object's size:
        ball radius, landmark height or corner arm length (mm).
    tilt_deg
        True camera tilt (deg).
    px
        Size of the measurement error (pixels).
    estimate_deg
        The method's tilt from the exact pixels (deg): the true tilt for the ball, implicit
        and corner methods, off by the approximation error (2.45) for the intercept method.
    dtilt_deg, dtilt_deg_minus
        Change of the estimated tilt (deg) when the measurement is larger / smaller by ``px``
        (the radius larger; a row further down the image).
    ddist_mm, ddist_mm_minus
        The resulting change (mm) of the ground distance of the object's foot point (at
        distance ``d`` straight ahead), recomputed from its exact pixel with the changed tilt.
    """

    robot: str
    method: str
    measurement: str
    d: float
    h: float
    size: float
    tilt_deg: float
    px: float
    estimate_deg: float
    dtilt_deg: float
    dtilt_deg_minus: float
    ddist_mm: float
    ddist_mm_minus: float

    def as_dict(self) -> dict[str, Any]:
        """The row as a plain dict.

        Returns
        -------
        dict of str to object
            The fields by name (:func:`dataclasses.asdict`).
        """
        return asdict(self)


def _row_angle(cam: Camera, row: float) -> float:
    """Angle above the optical axis of an image row on the central column: arctan((cy - v)/fy)."""
    k = cam.intrinsics
    return math.atan((k.cy - row) / k.fy)


def _ground_distance(cam: Camera, tilt: float, pixel: Array) -> float:
    p = cam.with_pose(tilt=tilt).ground_point(pixel)
    return float(math.hypot(p[0] - cam.pose.x, p[1] - cam.pose.y))


def _resolve_robot(robot: RobotSpec | str, name: str = "robot") -> RobotSpec:
    if isinstance(robot, RobotSpec):
        return robot
    if isinstance(robot, str):
        try:
            return get_robot(robot)
        except ValueError:
            raise ValueError(f"{name} must be a RobotSpec or one of the keys "
                             f"'a-series', 'aibo', 'nao', got {robot!r}") from None
    raise ValueError(f"{name} must be a RobotSpec or a robot key, got {type(robot).__name__}")


def _default_size(method: str, key: str) -> float:
    table = {"ball": BALL_RADIUS, "corner": CORNER_ARM}.get(method, LANDMARK_HEIGHT)
    if key not in table:
        raise ValueError(f"no default object size for robot {key!r}; pass size (mm, > 0)")
    return table[key]


def _ball_scene(cam: Camera, dd: float, rho: float) -> Scene:
    """Rows where the ball's outline crosses the central column, and the estimator from rows."""
    hh = cam.pose.height
    centre = np.array([dd, 0.0, rho])
    offset = centre - cam.pose.omega
    q = float(np.linalg.norm(offset))
    alpha = math.asin(rho / q)
    phi = math.atan2(offset[2], math.hypot(offset[0], offset[1]))    # elevation of the centre
    tangent = q * math.cos(alpha)                                     # camera -> tangent point
    edges = np.array([cam.pose.omega + tangent * np.array(
        [math.cos(phi + s * alpha), 0.0, math.sin(phi + s * alpha)]) for s in (1.0, -1.0)])
    pixels = cam.project(edges)                                       # (top, bottom)

    def estimate(px: Array) -> float:
        e_top, e_bot = _row_angle(cam, px[0, 1]), _row_angle(cam, px[1, 1])
        return tilt_from_ball(0.5 * (e_top - e_bot), 0.5 * (e_top + e_bot), hh, rho)

    changes = {"radius": np.array([[0.0, -1.0], [0.0, 1.0]]),
               "centre row": np.array([[0.0, 1.0], [0.0, 1.0]])}
    return pixels, estimate, changes


def _landmark_scene(cam: Camera, dd: float, HH: float, method: str) -> Scene:
    """Rows of the landmark's top and foot, and the intercept or implicit estimator."""
    hh = cam.pose.height
    pixels = cam.project(np.array([[dd, 0.0, HH], [dd, 0.0, 0.0]]))  # (top, foot)
    solver = tilt_intercept if method == "intercept" else tilt_implicit

    def estimate(px: Array) -> float:
        return solver(_row_angle(cam, px[0, 1]), -_row_angle(cam, px[1, 1]), hh, HH)

    changes = {"top row": np.array([[0.0, 1.0], [0.0, 0.0]]),
               "foot row": np.array([[0.0, 0.0], [0.0, 1.0]])}
    return pixels, estimate, changes


def _corner_scene(cam: Camera, dd: float, arm: float, true_tilt: float) -> Scene:
    """A right-angled corner at (d, 0) seen from inside: arms towards the robot at +-45 deg."""
    s = arm / math.sqrt(2.0)
    p1, p2, p3 = order_corner_points([dd, 0.0], [dd - s, s], [dd - s, -s])
    pixels = cam.project(np.array([[*p1, 0.0], [*p2, 0.0], [*p3, 0.0]]))

    def estimate(px: Array) -> float:
        return tilt_from_corner(cam.intrinsics, px, cam.pose.height, tilt0=true_tilt)

    changes = {"corner row": np.array([[0.0, 1.0], [0.0, 0.0], [0.0, 0.0]]),
               "arm row": np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 0.0]])}
    return pixels, estimate, changes


@v.returns_finite
def pixel_sensitivity(method: str, robot: RobotSpec | str, d: float, *, h: float | None = None,
                      tilt: float | None = None, size: float | None = None,
                      px: float = 1.0) -> list[PixelSensitivity]:
    r"""How much a pixel error moves a method's tilt and the ground distance computed with it.

    The scene is synthesized with the robot's :class:`~worldmodel.vision.camera.Camera` (no roll, no
    pan): the reference object lies straight ahead at ground distance ``d``; its image points
    are computed with :meth:`~worldmodel.vision.camera.Camera.project` and fed to the method, once
    exactly and once with one measurement changed by ``+px`` and by ``-px`` (finite
    differences of size ``px``). Image rows on the central column are converted to angles
    above the optical axis by :math:`\epsilon = \arctan((c_y - v)/f_y)`.

    * ``"ball"`` -- the ball method (2.17)/(2.18)
      (:func:`worldmodel.vision.reference.tilt_from_ball`).
      Measured are the rows :math:`v_t, v_b` where the ball's outline crosses the central
      column, as radius :math:`r = (v_b - v_t)/2` and centre row :math:`(v_t + v_b)/2`; then
      :math:`\alpha = \frac12(\epsilon_t - \epsilon_b)` and
      :math:`\gamma = \frac12(\epsilon_t + \epsilon_b)` (exact: the tangent rays make the
      angles :math:`\pm\alpha` with the ray to the centre). Perturbed: the radius (both rows
      move apart by ``px``), and the centre row.
    * ``"intercept"`` -- the intercept estimate (2.32) corrected
      (:func:`worldmodel.vision.reference.tilt_intercept`); measured are the landmark's top and
      foot rows, :math:`\gamma = \epsilon_{top}`, :math:`\delta = -\epsilon_{foot}`. Perturbed: each
      row.
    * ``"implicit"`` -- the implicit method (2.35)/(2.36)
      (:func:`worldmodel.vision.reference.tilt_implicit`); same measurements.
    * ``"corner"`` -- the corner method (2.27)
      (:func:`worldmodel.vision.reference.tilt_from_corner`,
      start value the true tilt). The corner: a right angle of field lines with its point at
      ``(d, 0)``, seen from inside (its bisector points at the robot), p2 and p3 taken ``size``
      mm along its lines. Perturbed: the row of the corner point p1, and of p2.

    The distance change is that of the object's foot point at ``(d, 0, 0)`` (the landmark's
    foot, the ball's contact point, the corner point): its pixel is kept, its ground point
    (2.14) recomputed with the changed tilt.

    Parameters
    ----------
    method : str
        ``"ball"``, ``"intercept"``, ``"implicit"`` or ``"corner"``.
    robot : RobotSpec or str
        A :class:`~worldmodel.vision.robots.RobotSpec` or its key; its intrinsics are used.
    d : float
        Ground distance of the reference object (mm, > 0).
    h : float, optional
        Camera height (mm, > 0); default the robot's typical height (Aibo 150, Nao 460).
    tilt : float, optional
        True tilt (rad, in (-pi/2, pi/2)). Default: the object centred in the image -- the ball
        centre on the optical axis, :math:`\arctan((h-\rho)/d)`; the landmark centred
        vertically, :math:`\frac12(\arctan\frac hd - \arctan\frac{H-h}d)`; the corner point on
        the optical axis, :math:`\arctan(h/d)`.
    size : float, optional
        Ball radius :math:`\rho`, landmark height :math:`H` or corner arm length (mm); default
        :data:`BALL_RADIUS`, :data:`LANDMARK_HEIGHT`, :data:`CORNER_ARM` of the robot.
    px : float, optional
        Size of the measurement error (pixels, > 0); 1 by default.

    Returns
    -------
    list of PixelSensitivity
        One entry per perturbed measurement.

    Raises
    ------
    NotInViewError
        If the object is not completely inside the image at this tilt (for a landmark at the
        default tilt: it does not fit into the vertical view at this distance).
    ValueError
        For a bad argument. Errors of the methods themselves (e.g.
        :class:`~worldmodel.core.exceptions.NoRootError`) propagate.
    """
    v.choice("method", method, sorted(_MEASUREMENTS))
    spec = _resolve_robot(robot)
    dd = v.positive_scalar("d", d)
    step = v.positive_scalar("px", px)
    if h is None and spec.camera_height_mm is None:
        raise ValueError(f"{spec.name}: no typical camera height known; pass h (mm, > 0)")
    hh = v.positive_scalar("h", spec.camera_height_mm if h is None else h)
    obj = v.positive_scalar("size", _default_size(method, spec.key) if size is None else size)
    if tilt is not None:
        v.in_range("tilt", tilt, -math.pi / 2, math.pi / 2, closed=False)
    try:
        return _pixel_sensitivity(method, spec, dd, hh, tilt, obj, step)
    except DOMAIN_ERRORS:
        raise
    except ValueError as exc:       # the scene or a method breaks down (overflow, no tilt)
        raise ValueError(f"pixel_sensitivity: the scene of method = {method!r} at d = {dd!r}, "
                         f"h = {hh!r}, tilt = {tilt!r}, size = {obj!r}, px = {step!r} has no "
                         f"sensitivity: {exc}") from None


def _pixel_sensitivity(method: str, spec: RobotSpec, dd: float, hh: float, tilt: float | None,
                       obj: float, step: float) -> list[PixelSensitivity]:
    k = spec.intrinsics()
    if method == "ball":
        if not obj < hh:
            raise ValueError(f"size (ball radius) must be < h = {hh!r} mm, got {obj!r}")
        default_tilt = math.atan((hh - obj) / dd)
    elif method == "corner":
        default_tilt = math.atan(hh / dd)
    else:
        landmark_heights(hh, obj)
        if tilt is None and landmark_angular_size(dd, hh, obj) > k.fov_v:
            raise NotInViewError(
                f"d must be >= {landmark_fit_distance(hh, obj, k.fov_v):.6g} mm: nearer, the "
                f"landmark (H = {obj:g} mm) does not fit into the {spec.name}'s vertical view "
                f"of {math.degrees(k.fov_v):.4g} deg at h = {hh:g} mm; got d = {dd:g}"
            )
        default_tilt = 0.5 * (math.atan(hh / dd) - math.atan((obj - hh) / dd))
    true_tilt = v.in_range("tilt", default_tilt if tilt is None else tilt,
                           -math.pi / 2, math.pi / 2, closed=False)
    cam = spec.camera(tilt=true_tilt, height=hh)

    if method == "ball":
        pixels, estimate, changes = _ball_scene(cam, dd, obj)
    elif method == "corner":
        pixels, estimate, changes = _corner_scene(cam, dd, obj, true_tilt)
    else:
        pixels, estimate, changes = _landmark_scene(cam, dd, obj, method)
    foot_pixel = cam.project(np.array([dd, 0.0, 0.0]))
    if not np.all(cam.in_image(np.vstack([pixels, foot_pixel]))):
        raise NotInViewError(
            f"the {method} method's object (size {obj:g} mm at d = {dd:g} mm) is not completely "
            f"in the image of the {spec.name} at tilt {math.degrees(true_tilt):.4g} deg "
            f"(pixels {v.show(pixels)}, image {k.width}x{k.height})"
        )
    base = estimate(pixels)
    dist0 = _ground_distance(cam, base, foot_pixel)
    out = []
    for name, direction in changes.items():
        plus = estimate(pixels + step * direction)
        minus = estimate(pixels - step * direction)
        out.append(PixelSensitivity(
            robot=spec.key, method=method, measurement=name, d=dd, h=hh, size=obj,
            tilt_deg=math.degrees(true_tilt), px=step, estimate_deg=math.degrees(base),
            dtilt_deg=math.degrees(plus - base), dtilt_deg_minus=math.degrees(minus - base),
            ddist_mm=_ground_distance(cam, plus, foot_pixel) - dist0,
            ddist_mm_minus=_ground_distance(cam, minus, foot_pixel) - dist0,
        ))
    return out


def _table_entries(method: str, spec: RobotSpec, dist: float, step: float
                   ) -> list[PixelSensitivity]:
    """:func:`pixel_sensitivity` for one cell of the table; a bad distance is named as such."""
    try:
        return pixel_sensitivity(method, spec, dist, px=step)
    except DOMAIN_ERRORS:
        raise
    except ValueError as exc:
        raise ValueError(f"distances entry {dist!r} (robot {spec.key!r}, method {method!r}): "
                         f"{exc}") from None


@v.returns_finite
def sensitivity_table(robots: tuple[str, ...] = ("aibo", "nao"),
                      distances: tuple[float, ...] = (1000.0, 2000.0),
                      methods: tuple[str, ...] = ("ball", "intercept", "implicit", "corner"), *,
                      px: float = 1.0) -> list[dict[str, Any]]:
    """The book's comparison table: :func:`pixel_sensitivity` for every robot, distance and method.

    Defaults as in :func:`pixel_sensitivity` (each robot's camera height, object sizes and the
    object centred in the image). Returns plain dicts, one per measurement: the fields of
    :class:`PixelSensitivity` plus ``feasible: True`` and ``note: ""``. Where the object does
    not fit into the image -- the Nao's 800 mm goal post at 1000 mm does not fit into its
    34.5 deg vertical view -- each measurement's dict has ``feasible: False``, the reason in
    ``note`` and None for the numbers (no silent NaN).

    Parameters
    ----------
    robots : sequence of str or RobotSpec, optional
        Robot keys (or :class:`~worldmodel.vision.robots.RobotSpec`); ``("aibo", "nao")`` by
        default.
    distances : sequence of float, optional
        Ground distances of the reference object, mm, each > 0; ``(1000, 2000)`` by default.
    methods : sequence of str, optional
        Methods among ``"ball"``, ``"intercept"``, ``"implicit"``, ``"corner"``; all four by
        default.
    px : float, optional
        Size of the measurement error, pixels, > 0; 1 by default.

    Returns
    -------
    list of dict
        One dict per robot, distance, method and measurement, in that nesting order.

    Raises
    ------
    ValueError
        For a bad argument (an entry is named in the message). Errors of the methods
        themselves (documented domain errors other than
        :class:`~worldmodel.core.exceptions.NotInViewError`) propagate.
    """
    specs = [_resolve_robot(key, f"robots[{i}]")
             for i, key in enumerate(v.sequence("robots", robots, "a sequence of robot keys"))]
    dists = [v.positive_scalar(f"distances[{i}]", d) for i, d in
             enumerate(v.sequence("distances", distances, "a sequence of distances (mm)"))]
    meths = [v.choice(f"methods[{i}]", m, sorted(_MEASUREMENTS)) for i, m in
             enumerate(v.sequence("methods", methods, "a sequence of method names"))]
    step = v.positive_scalar("px", px)
    rows: list[dict[str, Any]] = []
    for spec in specs:
        for dist in dists:
            for method in meths:
                try:
                    entries = _table_entries(method, spec, dist, step)
                except NotInViewError as exc:
                    for name in _MEASUREMENTS[method]:
                        rows.append({"robot": spec.key, "method": method, "measurement": name,
                                     "d": float(dist), "feasible": False, "note": str(exc),
                                     "dtilt_deg": None, "dtilt_deg_minus": None,
                                     "ddist_mm": None, "ddist_mm_minus": None})
                    continue
                rows.extend({**e.as_dict(), "feasible": True, "note": ""} for e in entries)
    return rows
