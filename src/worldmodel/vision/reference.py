r"""Camera tilt and roll from reference objects, thesis §2.2 (with the roll error of §2.3.3).

Every method of §2.2 of the thesis is here, once *as printed* (``*_printed``, for the errata
page) where the print has a sign error, and once corrected. The conventions are the book's
(*Notation and conventions*): robot x forward, y left, z up; camera x along the optical axis;
pixels ``u`` right, ``v`` down; millimetres and radians; **tilt** :math:`\beta > 0` **looks
down**; roll positive turns the camera's y axis towards its z axis (the horizon then rises
to the right in the image).

Angles measured in the image (the thesis' 2D model of fig. 2.4, no roll):

* :math:`\gamma` (§2.2.1, ball) -- the vertical angle of the object's centre **above** the
  optical axis, positive up. For a point with camera coordinates :math:`(x_C, y_C, z_C)` it is
  its elevation in the camera's x-z plane, :math:`\gamma = \operatorname{atan2}(z_C, x_C)
  = \arctan(\tilde y / f)` with :math:`\tilde y` the image row measured upwards from the
  principal point (the :math:`\tilde y` of (2.50)/(2.51)). This is exact for an object on the
  image's central column of an unrolled camera; for other objects the 2D model is an
  approximation (see :func:`ball_observation`).
* :math:`\gamma`, :math:`\delta` (§2.2.3, landmark) -- the angles from the image centre *up*
  to the top and *down* to the foot of a landmark; both positive for a landmark that spans
  the image centre.

Sections:

* §2.2.1 objects of known size: (2.15)-(2.18); the roll error (2.48)-(2.52) of §2.3.3;
* §2.2.2 a corner of field lines on the ground: (2.19)-(2.27) and the root search of A.1;
* §2.2.3 objects higher than the horizon: the intercept estimate (2.28)-(2.32) and the
  implicit method (2.33)-(2.37);
* §2.2.4 the roll from the horizon on two goal posts;
* §2.2.5 the Aibo's neck (2.38)-(2.40).

Errata found here (printed vs corrected, see the individual functions): (2.16), (2.18),
(2.32) (and (2.42)), (2.52) and (2.40) have sign errors; (2.26) gives the supplement of the
angle between the corner vectors (equal to it only for the right angle the method looks for);
(2.43)/(2.44) print tan for arctan; the matrix of (2.49) rotates by +theta although the text
says -theta (the formula (2.50) itself matches the camera, with theta = roll).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

from worldmodel.core import validation as v
from worldmodel.vision.camera import (
    HORIZON_EPS, BehindCameraError, Camera, CameraIntrinsics, CameraPose, HorizonError,
)
from worldmodel.core.exceptions import (
    AmbiguousRootError, DegenerateCornerError,
)
from worldmodel.core.field import MAX_FIELD_SIZE
from worldmodel.core.geometry import rot_2d
from worldmodel.core.roots import find_root
from worldmodel.core.exceptions import NoRootError

__all__ = [
    # §2.2.1
    "distance_from_angular_radius", "tilt_from_distance", "tilt_from_distance_printed",
    "tilt_from_ball", "tilt_from_ball_printed", "BallObservation", "ball_observation",
    # §2.3.3
    "measured_image_height", "tilt_from_ball_ignoring_roll", "tilt_from_ball_ignoring_roll_printed",
    # §2.2.2
    "corner_vectors", "corner_cosine", "corner_dot", "corner_decomposition",
    "order_corner_points", "corner_angle_oriented", "corner_residual_oriented",
    "corner_profile", "corner_admissible_tilts", "tilt_from_corner",
    # §2.2.3
    "horizon_height_intercept", "horizon_height_image", "landmark_height_image", "landmark_heights",
    "tilt_intercept_image", "tilt_intercept", "tilt_intercept_printed", "landmark_angles",
    "landmark_angles_from_tilt",
    "landmark_distance_from_foot", "landmark_distance_from_top", "implicit_relation",
    "implicit_residual_f", "implicit_residual_g", "implicit_residual_f_signed",
    "implicit_residual_g_signed", "tilt_implicit",
    # §2.2.4
    "horizon_point_on_post", "roll_from_horizon_points",
    # §2.2.5
    "aibo_camera_height", "aibo_tilt", "neck_residual", "neck_residual_printed", "NeckSolution",
    "tilt_from_neck",
]

Array = NDArray[np.float64]

HALF_PI = math.pi / 2

#: The largest number of samples of the root searches' grids (:func:`tilt_from_corner`,
#: :func:`tilt_from_neck`).
MAX_GRID = 1_000_000

#: The default admissible tilt range of the root searches: the open interval (-pi/2, pi/2) of
#: :class:`~worldmodel.vision.camera.CameraPose`, shrunk by 1e-6 rad.
TILT_RANGE: tuple[float, float] = (-HALF_PI + 1e-6, HALF_PI - 1e-6)


# =========================================================================== helpers


def _scalar_or_array(name: str, value: ArrayLike) -> tuple[Array, bool]:
    arr = v.finite_array(name, value)
    return arr, arr.ndim == 0


def _out(arr: Array, scalar: bool) -> Array | float:
    return float(arr) if scalar else arr


def _angular_radius(alpha: float) -> float:
    return v.in_range("alpha", alpha, 0.0, HALF_PI, closed=False)


def _elevation(name: str, value: float) -> float:
    return v.in_range(name, value, -HALF_PI, HALF_PI, closed=False)


def _ball_cosine(alpha: float, h: float, rho: float) -> float:
    r""":math:`\frac{h-\rho}{\rho}\sin\alpha = (h-\rho)/q`, checked to lie in [-1, 1]."""
    c = (h - rho) / rho * math.sin(alpha)
    if abs(c) > 1.0:
        raise ValueError(
            f"alpha = {alpha!r} is too large for h = {h!r}, rho = {rho!r}: "
            f"(h - rho)/rho * sin(alpha) = {c!r} must lie in [-1, 1] "
            "(the ball would be nearer than the height difference h - rho)"
        )
    return c


# =========================================================================== §2.2.1 known size


@v.returns_finite
def distance_from_angular_radius(alpha: float, rho: float) -> float:
    r"""Distance from the optical centre to the centre of a ball, thesis (2.17).

    .. math:: \sin\alpha = \frac{\rho}{q} \iff q = \frac{\rho}{\sin\alpha}

    Parameters
    ----------
    alpha : float
        Angular radius of the ball (half the angle it subtends), rad, in (0, pi/2).
    rho : float
        Ball radius (> 0), mm.

    Returns
    -------
    q : float
        The distance (> rho), mm.

    Raises
    ------
    ValueError
        If ``alpha`` or ``rho`` is out of range, or the distance overflows.
    """
    a = _angular_radius(alpha)
    r = v.positive_scalar("rho", rho)
    return v.finite_result(r / math.sin(a), "the distance q = rho/sin(alpha) (2.17)", alpha=a,
                           rho=r)


def _check_distance_cosine(q: float, h: float, h_object: float) -> float:
    c = (h - h_object) / q
    if abs(c) > 1.0:
        raise ValueError(
            f"q must be >= |h - h_object| = {abs(h - h_object)!r} (the object cannot be nearer "
            f"than its height difference to the camera), got q = {q!r}: (h - h_object)/q = {c!r}"
        )
    return c


@v.returns_finite
def tilt_from_distance(q: float, gamma: float, h: float, h_object: float) -> float:
    r"""Camera tilt from the distance to an object of known height, thesis (2.16) corrected.

    Fig. 2.4 (left) gives (2.15),

    .. math:: \cos\Bigl(\frac{\pi}{2} - \beta + \gamma\Bigr) = \frac{h - h_{object}}{q},

    whose solution with :math:`\frac{\pi}{2} - \beta + \gamma \in [0, \pi]` (the angle between
    the downward vertical and the ray to the object) is

    .. math:: \beta = \frac{\pi}{2} + \gamma - \arccos\Bigl(\frac{h - h_{object}}{q}\Bigr).

    The thesis prints :math:`\beta = \arccos(\cdot) - \gamma + \frac{\pi}{2}`
    (:func:`tilt_from_distance_printed`), which gives 160° for a camera tilted by 20°.

    Parameters
    ----------
    q : float
        Distance from the optical centre to the object's centre (> 0), mm.
    gamma : float
        Vertical angle of the object's centre above the optical axis (positive up), rad, in
        (-pi/2, pi/2).
    h, h_object : float
        Heights of the camera (> 0) and of the object's centre (>= 0), mm.

    Returns
    -------
    beta : float
        The tilt (positive looks down), rad.

    Raises
    ------
    ValueError
        For bad arguments, or if ``|h - h_object| > q`` (no such triangle).
    """
    qq = v.positive_scalar("q", q)
    g = _elevation("gamma", gamma)
    hh = v.positive_scalar("h", h)
    ho = v.positive_scalar("h_object", h_object, allow_zero=True)
    return HALF_PI + g - math.acos(_check_distance_cosine(qq, hh, ho))


@v.returns_finite
def tilt_from_distance_printed(q: float, gamma: float, h: float, h_object: float) -> float:
    r"""Thesis (2.16) exactly as printed, for the errata page.

    .. math:: \beta = \arccos\bigl(\frac{h-h_{object}}{q}\bigr) - \gamma + \frac{\pi}{2}

    Kept for the errata page: it is not the solution of (2.15); for a ball on the optical axis
    (:math:`\gamma = 0`) of a camera tilted by :math:`\beta` it returns :math:`\pi - \beta`.
    Same arguments and checks as :func:`tilt_from_distance`.

    Parameters
    ----------
    q : float
        Distance from the optical centre to the object's centre (> 0), mm.
    gamma : float
        Vertical angle of the object's centre above the optical axis (positive up), rad, in
        (-pi/2, pi/2).
    h, h_object : float
        Heights of the camera (> 0) and of the object's centre (>= 0), mm.

    Returns
    -------
    beta : float
        The printed formula's tilt, rad.

    Raises
    ------
    ValueError
        For bad arguments, or if ``|h - h_object| > q`` (no such triangle).
    """
    qq = v.positive_scalar("q", q)
    g = _elevation("gamma", gamma)
    hh = v.positive_scalar("h", h)
    ho = v.positive_scalar("h_object", h_object, allow_zero=True)
    return math.acos(_check_distance_cosine(qq, hh, ho)) - g + HALF_PI


@v.returns_finite
def tilt_from_ball(alpha: float, gamma: float, h: float, rho: float) -> float:
    r"""Camera tilt from a ball of known radius, thesis (2.18) corrected.

    (2.17) in (2.16) with :math:`h_{object} = \rho`:

    .. math:: \beta = \frac{\pi}{2} + \gamma - \arccos\Bigl(\frac{h-\rho}{\rho}\sin\alpha\Bigr).

    The printed (2.18) has :math:`\arccos(\cdot) - \gamma + \frac{\pi}{2}`
    (:func:`tilt_from_ball_printed`). Only the 2D model of fig. 2.4 is assumed: the camera is
    not rolled and :math:`\gamma` is the elevation of the ball centre above the optical axis in
    the camera's x-z plane (module docs, :func:`ball_observation`).

    Parameters
    ----------
    alpha : float
        Angular radius of the ball, rad, in (0, pi/2).
    gamma : float
        Vertical angle of the ball centre above the optical axis (positive up), rad, in
        (-pi/2, pi/2).
    h : float
        Camera height (> 0), mm.
    rho : float
        Ball radius (> 0), mm.

    Returns
    -------
    beta : float
        The tilt (positive looks down), rad.

    Raises
    ------
    ValueError
        For bad arguments, or if :math:`|(h-\rho)\sin\alpha/\rho| > 1` (the ball would be nearer
        than its height difference to the camera).
    """
    a = _angular_radius(alpha)
    g = _elevation("gamma", gamma)
    hh = v.positive_scalar("h", h)
    r = v.positive_scalar("rho", rho)
    return HALF_PI + g - math.acos(_ball_cosine(a, hh, r))


@v.returns_finite
def tilt_from_ball_printed(alpha: float, gamma: float, h: float, rho: float) -> float:
    r"""Thesis (2.18) exactly as printed, for the errata page.

    .. math:: \beta = \arccos\bigl(\frac{h-\rho}{\rho}\sin\alpha\bigr) - \gamma + \frac{\pi}{2}

    Same arguments and checks as :func:`tilt_from_ball`.

    Parameters
    ----------
    alpha : float
        Angular radius of the ball, rad, in (0, pi/2).
    gamma : float
        Vertical angle of the ball centre above the optical axis (positive up), rad, in
        (-pi/2, pi/2).
    h : float
        Camera height (> 0), mm.
    rho : float
        Ball radius (> 0), mm.

    Returns
    -------
    beta : float
        The printed formula's tilt, rad.

    Raises
    ------
    ValueError
        For bad arguments, or if :math:`|(h-\rho)\sin\alpha/\rho| > 1`.
    """
    a = _angular_radius(alpha)
    g = _elevation("gamma", gamma)
    hh = v.positive_scalar("h", h)
    r = v.positive_scalar("rho", rho)
    return math.acos(_ball_cosine(a, hh, r)) - g + HALF_PI


class BallObservation(NamedTuple):
    r"""What a camera measures of a ball (:func:`ball_observation`).

    Parameters
    ----------
    alpha : float
        Angular radius, :math:`\arcsin(\rho / |c - \omega|)`, rad.
    gamma : float
        Elevation of the centre above the optical axis in the camera's x-z plane,
        ``atan2(z_C, x_C)`` (= ``arctan(y)``), rad.
    x, y : float
        The centre's image-plane coordinates relative to the principal point in focal-length
        units (f = 1): ``x = -y_C/x_C`` to the right, ``y = z_C/x_C`` up -- the ``(x, y)`` of
        (2.48) (pixels: ``x = (u - cx)/fx``, ``y = (cy - v)/fy``).
    """

    alpha: float
    gamma: float
    x: float
    y: float


@v.returns_finite
def ball_observation(camera: Camera, centre_robot: ArrayLike, rho: float) -> BallObservation:
    r"""Synthesize the measurement of a ball of radius ``rho`` centred at ``centre_robot``.

    * :math:`\alpha = \arcsin(\rho / |c - \omega|)`, the angular radius (2.17) (half the
      opening angle of the cone of rays tangent to the ball);
    * :math:`\gamma = \operatorname{atan2}(z_C, x_C)` for the centre's camera coordinates
      :math:`(x_C, y_C, z_C)` -- its elevation above the optical axis in the camera's x-z
      plane, equivalently :math:`\arctan(y/f)` with ``y`` its image height above the principal
      point (2.51);
    * ``x``, ``y`` the centre's image-plane coordinates in focal-length units (right, up).

    For an unrolled camera and a ball on the image's central column (straight ahead in the
    camera's viewing direction) the 2D model of fig. 2.4 holds exactly and :func:`tilt_from_ball`
    returns the true tilt. A ball off the central column at azimuth :math:`\psi` relative to the
    viewing direction and depression :math:`\varepsilon` below the horizontal gives
    :math:`\gamma \approx \beta - \varepsilon/\cos\psi`, so the 2D model errs by about
    :math:`-\varepsilon(1/\cos\psi - 1)`; a rolled camera moves the measured height to
    :math:`\tilde y = x\sin\theta + y\cos\theta` (2.50). Both are quantified in the tests.

    Parameters
    ----------
    camera : Camera
        The camera that sees the ball.
    centre_robot : array_like, shape (3,)
        The ball centre in robot coordinates, mm (finite).
    rho : float
        Ball radius (> 0), mm.

    Returns
    -------
    observation : BallObservation
        ``(alpha, gamma, x, y)``: angular radius and elevation (rad) and the centre's image-plane
        coordinates in focal-length units.

    Raises
    ------
    ValueError
        If ``camera`` is not a :class:`~worldmodel.vision.camera.Camera`, ``centre_robot`` is
        not a finite 3-vector (or its camera coordinates overflow), ``rho`` is not positive or
        the optical centre lies inside the ball.
    BehindCameraError
        If the ball centre is not in front of the camera (``x_C <= 0``).
    """
    v.instance("camera", camera, Camera, "a worldmodel Camera")
    c = v.finite_array("centre_robot", centre_robot, ndim=(1,), last=3)
    r = v.positive_scalar("rho", rho)
    try:
        pc = camera.to_camera(c)
    except ValueError:
        raise ValueError(f"centre_robot = {v.show(c)} is too large: its camera coordinates "
                         "overflow") from None
    with np.errstate(over="ignore"):
        dist = float(np.linalg.norm(c - camera.pose.omega))
    if not math.isfinite(dist):                # the squares overflow; |c - omega| = |pc|
        dist = math.hypot(*pc)
    if dist <= r:
        raise ValueError(f"rho = {r!r} must be smaller than the distance {dist!r} from the "
                         "optical centre to centre_robot (the camera would be inside the ball)")
    if pc[0] <= 0:
        raise BehindCameraError(f"centre_robot must lie in front of the camera, got camera x = {pc[0]!r}")
    out = BallObservation(alpha=math.asin(r / dist), gamma=math.atan2(pc[2], pc[0]),
                          x=float(-pc[1] / pc[0]), y=float(pc[2] / pc[0]))
    return v.finite_result(out, "the ball's image coordinates", centre_robot=c, rho=r)


# --------------------------------------------------------------------------- §2.3.3 roll error


@v.returns_finite
def measured_image_height(x: ArrayLike, y: ArrayLike, roll: ArrayLike) -> Array | float:
    r"""The measured height :math:`\tilde y` of an image point under roll, thesis (2.49)/(2.50).

    .. math:: \tilde p = \begin{pmatrix}\cos(-\theta) & \sin(-\theta)\\
              -\sin(-\theta) & \cos(-\theta)\end{pmatrix}
              \begin{pmatrix} x\\ y\end{pmatrix},\qquad \tilde y = x\sin\theta + y\cos\theta

    with ``(x, y)`` the point in the unrolled image, ``x`` to the right and ``y`` up (any unit,
    e.g. focal-length units, or mm on the chip relative to the image centre). **Sign:** with
    ``x`` to the right the thesis' :math:`\theta` equals the package's ``roll`` (positive roll
    turns the camera's y axis towards z and the image content counter-clockwise by ``roll``
    about the principal point); with ``x`` measured to the left (the camera's y axis) it would
    be ``-roll``. Checked numerically against :class:`~worldmodel.vision.camera.Camera` in the
    tests.

    Vectorised: ``x``, ``y`` and ``roll`` (rad, in [-pi, pi]) broadcast against each other;
    floats give a float. The error analysis of §2.3.3 (fig. 2.13) uses this function.

    Parameters
    ----------
    x, y : array_like
        The point in the unrolled image, ``x`` to the right and ``y`` up, any unit (finite).
    roll : array_like
        The camera's roll :math:`\theta`, rad, in [-pi, pi].

    Returns
    -------
    y_tilde : float or numpy.ndarray
        The measured height :math:`\tilde y`, in the unit of ``x`` and ``y``; the broadcast
        shape of the arguments (a float for scalars).

    Raises
    ------
    ValueError
        If an argument is not finite, ``roll`` lies outside [-pi, pi], the shapes do not
        broadcast, or the result overflows.
    """
    xx = v.finite_array("x", x)
    yy = v.finite_array("y", y)
    th = v.finite_array("roll", roll)
    if np.any(np.abs(th) > math.pi):
        raise ValueError(f"roll must lie in [-pi, pi], got {v.show(th[np.abs(th) > math.pi])}")
    xx, yy, th = v.broadcast(x=xx, y=yy, roll=th)
    with np.errstate(over="ignore", invalid="ignore"):
        out = xx * np.sin(th) + yy * np.cos(th)
    return v.float_or_array(v.finite_result(out, "the measured height (2.50)", x=xx, y=yy,
                                            roll=th))


def _ignoring_roll_args(alpha, x, y, roll, f, h, rho):
    a = _angular_radius(alpha)
    for name, val in (("x", x), ("y", y), ("roll", roll)):
        v.finite_scalar(name, val)
    yt = measured_image_height(x, y, roll)
    ff = v.positive_scalar("f", f)
    hh = v.positive_scalar("h", h)
    r = v.positive_scalar("rho", rho)
    return a, math.atan(yt / ff), hh, r


@v.returns_finite
def tilt_from_ball_ignoring_roll(alpha: float, x: float, y: float, roll: float, f: float,
                                 h: float, rho: float) -> float:
    r"""The tilt from a ball when the camera's roll is ignored, thesis (2.48)-(2.52) corrected.

    The ball centre is at ``(x, y)`` in the unrolled image (2.48) (``x`` right, ``y`` up, same
    unit as ``f``); the rolled camera measures :math:`\tilde y = x\sin\theta + y\cos\theta`
    (2.50) with :math:`\theta` = ``roll`` (:func:`measured_image_height`), so (2.51)
    :math:`\gamma = \arctan(\tilde y/f)` and, consistent with the corrected (2.18),

    .. math:: \tilde\beta = \frac{\pi}{2} + \arctan\frac{\tilde y}{f}
              - \arccos\Bigl(\frac{h-\rho}{\rho}\sin\alpha\Bigr). \quad (2.52)

    The error of ignoring the roll is ``tilt_from_ball_ignoring_roll(...) -
    tilt_from_ball_ignoring_roll(..., roll=0, ...)``. The printed (2.52),
    :math:`\arccos(\cdot) + \arctan(\tilde y/f)`, is :func:`tilt_from_ball_ignoring_roll_printed`.

    Parameters
    ----------
    alpha : float
        Angular radius of the ball, rad, in (0, pi/2).
    x, y : float
        The ball centre in the unrolled image, ``x`` right, ``y`` up, in the unit of ``f``
        (finite).
    roll : float
        The camera's roll :math:`\theta`, rad, in [-pi, pi].
    f : float
        Focal length (> 0), in the unit of ``x`` and ``y``.
    h : float
        Camera height (> 0), mm.
    rho : float
        Ball radius (> 0), mm.

    Returns
    -------
    beta_tilde : float
        The tilt :math:`\tilde\beta` computed from the measured height, rad.

    Raises
    ------
    ValueError
        For bad arguments, or if :math:`|(h-\rho)\sin\alpha/\rho| > 1`.
    """
    a, g, hh, r = _ignoring_roll_args(alpha, x, y, roll, f, h, rho)
    return HALF_PI + g - math.acos(_ball_cosine(a, hh, r))


@v.returns_finite
def tilt_from_ball_ignoring_roll_printed(alpha: float, x: float, y: float, roll: float, f: float,
                                         h: float, rho: float) -> float:
    r"""Thesis (2.52) exactly as printed, for the errata page.

    .. math:: \beta = \arccos\bigl(\frac{h-\rho}{\rho}\sin\alpha\bigr) + \arctan\frac{\tilde y}{f}

    For the errata page; for a ball on the optical axis of a camera tilted by 20° it gives 70°.

    Parameters
    ----------
    alpha : float
        Angular radius of the ball, rad, in (0, pi/2).
    x, y : float
        The ball centre in the unrolled image, ``x`` right, ``y`` up, in the unit of ``f``
        (finite).
    roll : float
        The camera's roll :math:`\theta`, rad, in [-pi, pi].
    f : float
        Focal length (> 0), in the unit of ``x`` and ``y``.
    h : float
        Camera height (> 0), mm.
    rho : float
        Ball radius (> 0), mm.

    Returns
    -------
    beta : float
        The printed formula's tilt, rad.

    Raises
    ------
    ValueError
        For bad arguments, or if :math:`|(h-\rho)\sin\alpha/\rho| > 1`.
    """
    a, g, hh, r = _ignoring_roll_args(alpha, x, y, roll, f, h, rho)
    return math.acos(_ball_cosine(a, hh, r)) + g


# =========================================================================== §2.2.2 corners


def _pixels3(pixels: ArrayLike) -> Array:
    p = v.finite_array("pixels", pixels, shape=(3, 2))    # p1 = the corner point, p2, p3
    if (np.allclose(p[0], p[1]) or np.allclose(p[0], p[2]) or np.allclose(p[1], p[2])):
        raise ValueError(f"pixels must be three distinct points, got {v.show(p)}")
    return p


def _corner_camera(intrinsics: CameraIntrinsics, tilt: float, height: float, roll: float) -> Camera:
    v.instance("intrinsics", intrinsics, CameraIntrinsics, "CameraIntrinsics")
    return Camera(intrinsics, CameraPose(height=height, tilt=tilt, roll=roll))


def _project_literal(omega: Array, d: Array) -> Array:
    """(2.14) applied literally, also for t < 0 (rays above the horizon)."""
    dz = d[..., 2]
    length = np.linalg.norm(d, axis=-1)
    on = np.abs(dz) <= HORIZON_EPS * length
    if np.any(on):
        n, z = int(np.count_nonzero(on)), dz[on]
        rays = "1 ray lies" if n == 1 else f"{n} rays lie"
        shown = v.show(float(z[0])) if n == 1 else v.show(z)
        raise HorizonError(f"{rays} in the horizon plane ((R p~)_z = {shown}): "
                           "(2.14) is singular")
    out = omega - (omega[2] / dz)[..., None] * d
    out[..., 2] = 0.0
    return out


@v.returns_finite
def corner_vectors(intrinsics: CameraIntrinsics, pixels: ArrayLike, tilt: float, height: float,
                   *, roll: float = 0.0, allow_behind: bool = False) -> tuple[Array, Array]:
    r"""The ground vectors of a corner seen at three pixels, thesis (2.19)/(2.20).

    The pixels ``p1`` (the corner point), ``p2``, ``p3`` are projected onto the ground with the
    camera ``Camera(intrinsics, CameraPose(height, tilt, roll))`` ((2.11)-(2.14)); the results
    :math:`P_i(\beta)` give

    .. math:: v(\beta) = P_2(\beta) - P_1(\beta),\qquad w(\beta) = P_3(\beta) - P_1(\beta).

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's intrinsics.
    pixels : array_like, shape (3, 2)
        Pixel coordinates ``(u, v)`` of p1, p2, p3 (three distinct points).
    tilt, height, roll : float
        The camera pose to project with (tilt in (-pi/2, pi/2) rad, height in
        (0, ``MAX_FIELD_SIZE``] mm, roll in
        [-pi, pi] rad, default 0).
    allow_behind : bool, optional
        Apply (2.14) literally also to rays on the sky side of the horizon: the ray's backward
        extension meets the ground *behind* the camera (t < 0 in (2.13)) -- what fig. 2.6 (left)
        shows for negative tilts. By default such a pixel raises :class:`HorizonError`.

    Returns
    -------
    v, w : numpy.ndarray, shape (2,)
        The 2D ground vectors (x, y) in robot coordinates, mm.

    Raises
    ------
    ValueError
        For bad arguments (``pixels`` not three distinct finite points, ``tilt``, ``height`` or
        ``roll`` out of range), or if the vectors overflow.
    HorizonError
        If a pixel's ray lies on (or, without ``allow_behind``, above) the horizon.
    """
    p = _pixels3(pixels)
    h = v.positive_scalar("height", height)
    rl = v.in_range("roll", roll, -math.pi, math.pi)
    out = _corner_vectors(intrinsics, p, tilt, h, rl, v.flag("allow_behind", allow_behind))
    return v.finite_result(out, "the corner vectors (2.19)/(2.20)", pixels=p, tilt=tilt,
                           height=h)


def _corner_vectors(intrinsics: CameraIntrinsics, p: Array, tilt: float, h: float, roll: float,
                    allow_behind: bool) -> tuple[Array, Array]:
    """(2.19)/(2.20) for validated pixels, height and roll (may overflow for extreme h)."""
    cam = _corner_camera(intrinsics, tilt, h, roll)
    with np.errstate(over="ignore", invalid="ignore"):
        if allow_behind:
            pts = _project_literal(cam.pose.omega, cam.pixel_to_camera(p) @ cam.rotation.T)
        else:
            pts = _ground_points_raw(cam, p)
        return pts[1, :2] - pts[0, :2], pts[2, :2] - pts[0, :2]


def _ground_points_raw(cam: Camera, p: Array) -> Array:
    """:meth:`Camera.ground_point` without the final overflow check (the caller decides)."""
    try:
        return cam.ground_point(p)
    except HorizonError:
        raise
    except ValueError:                      # the points overflow (a huge height): inf/NaN
        d = cam.pixel_to_camera(p) @ cam.rotation.T
        with np.errstate(over="ignore", invalid="ignore"):
            return cam.pose.omega - (cam.pose.omega[2] / d[:, 2])[:, None] * d


def _shape_vectors(intrinsics: CameraIntrinsics, pixels: ArrayLike, tilt: float,
                   height: float, roll: float, allow_behind: bool) -> tuple[Array, Array, float]:
    """The corner vectors for the scale-free measures (cosine, oriented angle): the ground
    points scale with the height, the angle does not -- where the vectors overflow or
    underflow at ``height`` they are taken at height 1 mm. Also returns the height used."""
    p = _pixels3(pixels)
    h = v.positive_scalar("height", height)
    rl = v.in_range("roll", roll, -math.pi, math.pi)
    ab = v.flag("allow_behind", allow_behind)
    h = _scale_free_height(h)
    a, b = _corner_vectors(intrinsics, p, tilt, h, rl, ab)
    return a, b, h


@v.returns_finite
def corner_dot(intrinsics: CameraIntrinsics, pixels: ArrayLike, tilt: float, height: float,
               *, roll: float = 0.0, allow_behind: bool = False) -> float:
    r""":math:`\langle v, w\rangle` of the projected corner, thesis (2.22), mm².

    Zero for a right angle.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's intrinsics.
    pixels : array_like, shape (3, 2)
        Pixel coordinates ``(u, v)`` of p1 (the corner point), p2, p3; three distinct points.
    tilt : float
        The camera tilt to project with, rad, in (-pi/2, pi/2).
    height : float
        Camera height (> 0), mm.
    roll : float, optional
        Camera roll, rad, in [-pi, pi] (default 0).
    allow_behind : bool, optional
        Project also rays on the sky side of the horizon, onto the ground behind the camera
        (see :func:`corner_vectors`); default False.

    Returns
    -------
    dot : float
        The scalar product :math:`\langle v, w\rangle` of the corner vectors
        (:func:`corner_vectors`), mm².

    Raises
    ------
    ValueError
        For bad arguments, or if the product overflows.
    HorizonError
        If a pixel's ray lies on (or, without ``allow_behind``, above) the horizon.
    """
    a, b, h_used = _shape_vectors(intrinsics, pixels, tilt, height, roll, allow_behind)
    hh = v.positive_scalar("height", height)
    with np.errstate(over="ignore", invalid="ignore"):
        dot = float(a @ b) * (hh / h_used) ** 2 if h_used != hh else float(a @ b)
    return v.finite_result(dot, "<v, w> (2.22)", pixels=pixels, tilt=tilt, height=hh)


@v.returns_finite
def corner_cosine(intrinsics: CameraIntrinsics, pixels: ArrayLike, tilt: float, height: float,
                  *, roll: float = 0.0, allow_behind: bool = False) -> float:
    r"""The cosine of the projected corner's angle, thesis (2.21).

    .. math:: \cos\varphi = \frac{\langle v, w\rangle}{\|v\|\,\|w\|}

    The function of fig. 2.6 (left): it ignores the corner's orientation, so the mirrored
    corner behind the robot (``allow_behind=True``, negative tilts) is a second root.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's intrinsics.
    pixels : array_like, shape (3, 2)
        Pixel coordinates ``(u, v)`` of p1 (the corner point), p2, p3; three distinct points.
    tilt : float
        The camera tilt to project with, rad, in (-pi/2, pi/2).
    height : float
        Camera height (> 0), mm.
    roll : float, optional
        Camera roll, rad, in [-pi, pi] (default 0).
    allow_behind : bool, optional
        Project also rays on the sky side of the horizon, onto the ground behind the camera
        (see :func:`corner_vectors`); default False.

    Returns
    -------
    cos_phi : float
        :math:`\cos\varphi`, in [-1, 1].

    Raises
    ------
    ValueError
        For bad arguments.
    HorizonError
        If a pixel's ray lies on (or, without ``allow_behind``, above) the horizon.
    """
    a, b, _ = _shape_vectors(intrinsics, pixels, tilt, height, roll, allow_behind)
    cos = float(np.clip(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)), -1.0, 1.0))
    return v.finite_result(cos, "the corner's cosine (2.21)", pixels=pixels, tilt=tilt,
                           height=height)


@v.returns_finite
def corner_decomposition(vv: ArrayLike, w: ArrayLike) -> tuple[float, float]:
    r"""The components ``(a, b)`` of ``v`` orthogonal and parallel to ``w``, thesis (2.23)/(2.24).

    .. math:: b = \frac{\langle v, w\rangle}{\|w\|},\qquad
              a = \frac{\langle v, R_z(\pi/2)\,w\rangle}{\|w\|},

    so that (2.25) :math:`v = b\frac{w}{\|w\|} + a\frac{R_z(\pi/2)w}{\|w\|}` and
    :math:`\operatorname{atan2}(a, b)` is the angle from ``w`` to ``v``, counter-clockwise
    positive, in (-pi, pi]. :math:`R_z(\pi/2)` acts in the plane as :func:`geometry.rot_2d`.

    Parameters
    ----------
    vv : array_like, shape (2,)
        The vector ``v`` (named ``v`` in error messages), non-zero, finite.
    w : array_like, shape (2,)
        The vector ``w``, non-zero, finite.

    Returns
    -------
    a, b : float
        The components of ``v`` orthogonal to and along ``w``, in the unit of ``v``.

    Raises
    ------
    ValueError
        If ``v`` or ``w`` is not a finite non-zero 2-vector.
    """
    a_ = v.finite_array("v", vv, ndim=(1,), last=2)
    b_ = v.finite_array("w", w, ndim=(1,), last=2)
    if not np.any(b_) or not np.any(a_):
        raise ValueError(f"v and w must be non-zero, got v = {v.show(a_)}, w = {v.show(b_)}")
    with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
        nw = float(np.linalg.norm(b_))
        out = (float(a_ @ (rot_2d(HALF_PI) @ b_)) / nw, float(a_ @ b_) / nw) if nw > 0 \
            else (math.nan, math.nan)
        if not (nw > 0 and math.isfinite(out[0]) and math.isfinite(out[1])):
            # huge or tiny vectors: the same from w's unit direction and v scaled to ~1,
            # so that the products neither overflow nor underflow
            wn = b_ / float(np.max(np.abs(b_)))
            wn = wn / math.hypot(wn[0], wn[1])
            sv = float(np.max(np.abs(a_)))
            vn = a_ / sv
            out = (float(vn @ (rot_2d(HALF_PI) @ wn)) * sv, float(vn @ wn) * sv)
    return v.finite_result(out, "the components (a, b) (2.23)/(2.24)", v=a_, w=b_)


@v.returns_finite
def order_corner_points(p1: ArrayLike, p2: ArrayLike, p3: ArrayLike, *,
                        frame: str = "ground") -> tuple[Array, Array, Array]:
    """Label the outer points of a corner as the thesis does (fig. 2.5, top right).

    ``p1`` is the corner point. Of the other two, the one in the mathematically positive
    (counter-clockwise) direction from the bisector of the angle becomes ``p2``, the other
    ``p3``. Then ``v = P2 - P1`` lies counter-clockwise of ``w = P3 - P1`` by the corner's angle
    in (0, pi), so ``a > 0`` in (2.24) and (2.27) vanishes for a right corner.

    The ordering is defined **on the ground** (robot x forward, y left: counter-clockwise seen
    from above), where (2.24) is evaluated. It can be done before the tilt is known, on the
    pixels: the projection of the image onto the ground reverses the orientation of pixel
    coordinates (``u`` right, ``v`` *down*) for every point below the horizon, so with
    ``frame="pixel"`` the point that is counter-clockwise from the bisector *on the ground*
    -- clockwise in the numbers ``(u, v)``, counter-clockwise as seen on the screen -- becomes
    ``p2``. (For points above the horizon, projected behind the robot, the orientation flips
    once more: that is what makes the mirrored corner of fig. 2.6 fail (2.27).)

    Parameters
    ----------
    p1, p2, p3 : array_like, shape (2,)
        2D points: ground coordinates (``frame="ground"``) or pixels ``(u, v)``
        (``frame="pixel"``).
    frame : {'ground', 'pixel'}, optional
        The frame the points are given in (default ``"ground"``).

    Returns
    -------
    p1, p2, p3 : numpy.ndarray, shape (2,)
        The corner point and the two others in the thesis' order.

    Raises
    ------
    ValueError
        If the three points are collinear (no bisector side can be told) or coincide, or
        ``frame`` is not ``"ground"`` or ``"pixel"``.
    """
    v.choice("frame", frame, ("ground", "pixel"))
    a = v.finite_array("p1", p1, ndim=(1,), last=2)
    b = v.finite_array("p2", p2, ndim=(1,), last=2)
    c = v.finite_array("p3", p3, ndim=(1,), last=2)
    e2, e3 = b - a, c - a
    n2, n3 = float(np.linalg.norm(e2)), float(np.linalg.norm(e3))
    if n2 == 0.0 or n3 == 0.0:
        raise ValueError("p2 and p3 must differ from the corner point p1")
    bis = e2 / n2 + e3 / n3
    cross = float(bis[0] * e2[1] - bis[1] * e2[0])          # > 0: p2 counter-clockwise of bisector
    scale = n2 * float(np.linalg.norm(bis)) if np.any(bis) else 0.0
    if scale == 0.0 or abs(cross) <= 1e-12 * scale:
        raise ValueError(f"p1, p2, p3 must not be collinear, got {v.show(np.stack([a, b, c]))}")
    if frame == "pixel":
        cross = -cross
    return (a, b, c) if cross > 0 else (a, c, b)


@v.returns_finite
def corner_angle_oriented(intrinsics: CameraIntrinsics, pixels: ArrayLike, tilt: float,
                          height: float, *, roll: float = 0.0, allow_behind: bool = False) -> float:
    r"""The corner angle of thesis (2.26), :math:`\varphi = \pi - \operatorname{atan2}(a, b)`.

    ``a``, ``b`` are those of (2.23)/(2.24) (:func:`corner_decomposition`).

    Note: :math:`\operatorname{atan2}(a, b)` is the angle from ``w`` to ``v``; (2.26) is its
    supplement -- for a 60° corner it returns 120°. It equals the corner's angle only for the
    right angle the method looks for, so (2.27) is unaffected. Result in [0, 2 pi).

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's intrinsics.
    pixels : array_like, shape (3, 2)
        Pixel coordinates ``(u, v)`` of p1 (the corner point), p2, p3; three distinct points.
    tilt : float
        The camera tilt to project with, rad, in (-pi/2, pi/2).
    height : float
        Camera height (> 0), mm.
    roll : float, optional
        Camera roll, rad, in [-pi, pi] (default 0).
    allow_behind : bool, optional
        Project also rays on the sky side of the horizon, onto the ground behind the camera
        (see :func:`corner_vectors`); default False.

    Returns
    -------
    phi : float
        :math:`\varphi`, rad, in [0, 2 pi).

    Raises
    ------
    ValueError
        For bad arguments.
    HorizonError
        If a pixel's ray lies on (or, without ``allow_behind``, above) the horizon.
    """
    vv, w, _ = _shape_vectors(intrinsics, pixels, tilt, height, roll, allow_behind)
    a, b = corner_decomposition(vv, w)
    return math.pi - math.atan2(a, b)


@v.returns_finite
def corner_residual_oriented(intrinsics: CameraIntrinsics, pixels: ArrayLike, tilt: float,
                             height: float, *, roll: float = 0.0,
                             allow_behind: bool = False) -> float:
    r"""The oriented corner residual of thesis (2.27).

    .. math:: \frac{\pi}{2} - \operatorname{atan2}(a, b)

    Zero where the projected corner (points ordered by :func:`order_corner_points`) is a right
    angle with the correct orientation; the mirrored corner behind the robot gives about
    :math:`\pi`, not 0 (fig. 2.6 right). Values in [-pi/2, 3 pi/2); the jump from -pi/2 to
    3 pi/2 (``v`` anti-parallel to ``w``) is not a root.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's intrinsics.
    pixels : array_like, shape (3, 2)
        Pixel coordinates ``(u, v)`` of p1 (the corner point), p2, p3; three distinct points.
    tilt : float
        The camera tilt to project with, rad, in (-pi/2, pi/2).
    height : float
        Camera height (> 0), mm.
    roll : float, optional
        Camera roll, rad, in [-pi, pi] (default 0).
    allow_behind : bool, optional
        Project also rays on the sky side of the horizon, onto the ground behind the camera
        (see :func:`corner_vectors`); default False.

    Returns
    -------
    residual : float
        The residual, rad, in [-pi/2, 3 pi/2).

    Raises
    ------
    ValueError
        For bad arguments.
    HorizonError
        If a pixel's ray lies on (or, without ``allow_behind``, above) the horizon.
    """
    vv, w, _ = _shape_vectors(intrinsics, pixels, tilt, height, roll, allow_behind)
    a, b = corner_decomposition(vv, w)
    return HALF_PI - math.atan2(a, b)


def _camera_rays(intrinsics: CameraIntrinsics, pixels: Array, roll: float) -> Array:
    """Rays of the pixels in the camera frame rolled by ``roll`` (x = 1 plane, before the tilt)."""
    k = intrinsics
    rays = np.stack([np.ones(3), (k.cx - pixels[:, 0]) / k.fx, (k.cy - pixels[:, 1]) / k.fy], axis=1)
    c, s = math.cos(roll), math.sin(roll)
    return np.stack([rays[:, 0], c * rays[:, 1] - s * rays[:, 2], s * rays[:, 1] + c * rays[:, 2]],
                    axis=1)


def _profile(rays: Array, tilts: Array, height: float) -> tuple[Array, Array, Array]:
    """Vectorized (2.14)/(2.19)-(2.27) over tilts: returns (dz, cosine, residual)."""
    cb, sb = np.cos(tilts)[:, None], np.sin(tilts)[:, None]
    dx = cb * rays[:, 0] + sb * rays[:, 2]                    # Ry_rh(tilt) applied to the rays
    dy = np.broadcast_to(rays[:, 1], dx.shape)
    dz = -sb * rays[:, 0] + cb * rays[:, 2]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):   # dz = 0: caller raises
        t = -height / dz
        gx, gy = t * dx, t * dy                               # ground points relative to omega
        vx, vy = gx[:, 1] - gx[:, 0], gy[:, 1] - gy[:, 0]
        wx, wy = gx[:, 2] - gx[:, 0], gy[:, 2] - gy[:, 0]
        dot = vx * wx + vy * wy
        cross = wx * vy - wy * vx                             # <v, Rz(pi/2) w>
        cos = dot / (np.hypot(vx, vy) * np.hypot(wx, wy))
        res = HALF_PI - np.arctan2(cross, dot)
    return dz, cos, res


@v.returns_finite
def corner_profile(intrinsics: CameraIntrinsics, pixels: ArrayLike, tilts: ArrayLike, height: float,
                   *, roll: float = 0.0, allow_behind: bool = False) -> tuple[Array, Array]:
    r"""(2.21) and (2.27) over many tilts at once -- the two curves of fig. 2.6.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's intrinsics.
    pixels : array_like, shape (3, 2)
        Pixel coordinates ``(u, v)`` of p1 (the corner point), p2, p3; three distinct points.
    tilts : array_like, shape () or (n,)
        The tilts to evaluate at, rad, each in (-pi/2, pi/2).
    height : float
        Camera height (> 0), mm.
    roll : float, optional
        Camera roll, rad, in [-pi, pi] (default 0).
    allow_behind : bool, optional
        Project also rays on the sky side of the horizon, onto the ground behind the camera
        (see :func:`corner_vectors`); default False.

    Returns
    -------
    cosine, residual : numpy.ndarray
        :math:`\cos\varphi(\beta)` (2.21) and :math:`\frac{\pi}{2} - \operatorname{atan2}(a, b)`
        (2.27), arrays shaped like ``tilts``.

    Raises
    ------
    ValueError
        For bad arguments (e.g. a tilt outside (-pi/2, pi/2)), or if a value is not finite.
    HorizonError
        If for some tilt a pixel's ray lies on (without ``allow_behind``: or above) the horizon.
    """
    p = _pixels3(pixels)
    v.instance("intrinsics", intrinsics, CameraIntrinsics, "CameraIntrinsics")
    tt = v.finite_array("tilts", tilts, ndim=(0, 1))
    if np.any(np.abs(tt) >= HALF_PI):
        raise ValueError(f"tilts must lie in (-pi/2, pi/2), got {v.show(tt)}")
    h = v.positive_scalar("height", height)
    behind = v.flag("allow_behind", allow_behind)
    rays = _camera_rays(intrinsics, p, v.in_range("roll", roll, -math.pi, math.pi))
    dz, cos, res = _profile(rays, np.atleast_1d(tt), _scale_free_height(h))
    length = np.linalg.norm(rays, axis=1)
    bad = np.abs(dz) <= HORIZON_EPS * length if behind else dz >= -HORIZON_EPS * length
    if np.any(bad):
        raise HorizonError(f"for {int(np.count_nonzero(np.any(bad, axis=1)))} tilt(s) a pixel lies "
                           f"{'on' if behind else 'on or above'} the horizon")
    return v.finite_result((cos.reshape(tt.shape), res.reshape(tt.shape)),
                           "the corner profile (2.21)/(2.27)", pixels=p, tilts=tt, height=h)


def _scale_free_height(h: float) -> float:
    """The height to evaluate the scale-free (2.21)/(2.27) with: ``h`` itself, or 1 mm where
    an extreme ``h`` would overflow or underflow the ground points, or lies beyond the
    camera's ``MAX_FIELD_SIZE`` (the angle of the projected corner does not depend on the
    height: the ground points scale with it)."""
    return h if 1e-100 <= h <= MAX_FIELD_SIZE else 1.0


@v.returns_finite
def corner_admissible_tilts(intrinsics: CameraIntrinsics, pixels: ArrayLike, *, roll: float = 0.0,
                            bracket: tuple[float, float] = TILT_RANGE,
                            horizon_margin: float = 1e-4) -> tuple[float, float]:
    r"""The tilts for which all three pixels lie below the horizon, intersected with ``bracket``.

    A pixel whose ray in the rolled (not yet tilted) camera frame is :math:`(1, y, z)` lies below
    the horizon exactly when :math:`\beta > \arctan z` (its ray points down after the tilt), so
    the admissible range is :math:`(\max_i \arctan z_i + \text{margin},\ \text{bracket}[1]]`.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's intrinsics.
    pixels : array_like, shape (3, 2)
        Pixel coordinates ``(u, v)`` of p1 (the corner point), p2, p3; three distinct points.
    roll : float, optional
        Camera roll, rad, in [-pi, pi] (default 0).
    bracket : tuple of float, optional
        ``(lo, hi)``, the tilts to consider, rad, each in [-pi/2, pi/2], ``lo < hi``; default
        :data:`TILT_RANGE`, (-pi/2, pi/2) less 1e-6.
    horizon_margin : float, optional
        The margin (> 0, rad, default 1e-4) kept above the tilt at which a pixel reaches the
        horizon.

    Returns
    -------
    lo, hi : float
        The admissible tilts, rad: ``lo = max(bracket[0], max_i arctan z_i + horizon_margin)``,
        ``hi = min(bracket[1], pi/2 - 1e-9)``.

    Raises
    ------
    ValueError
        For bad arguments.
    HorizonError
        If the range is empty: a pixel stays on or above the horizon for every tilt in the bracket.
    """
    p = _pixels3(pixels)
    v.instance("intrinsics", intrinsics, CameraIntrinsics, "CameraIntrinsics")
    b0, b1 = v.pair("bracket", bracket, "a pair (lo, hi) of tilts")
    lo_b = v.in_range("bracket[0]", b0, -HALF_PI, HALF_PI)
    hi_b = v.in_range("bracket[1]", b1, -HALF_PI, HALF_PI)
    if not lo_b < hi_b:
        raise ValueError(f"bracket must satisfy bracket[0] < bracket[1], got {bracket!r}")
    margin = v.positive_scalar("horizon_margin", horizon_margin)
    rays = _camera_rays(intrinsics, p, v.in_range("roll", roll, -math.pi, math.pi))
    beta_h = float(np.max(np.arctan(rays[:, 2])))             # rays[:, 0] == 1
    lo = max(lo_b, beta_h + margin)
    hi = min(hi_b, HALF_PI - 1e-9)
    if not lo < hi:
        raise HorizonError(
            f"a pixel lies on or above the horizon for every tilt up to {beta_h!r} rad, which "
            f"leaves nothing of the bracket {bracket!r}"
        )
    return lo, hi


def _close_root_pairs(f: Callable[[float], float], grid: Array, res: Array) -> list[float]:
    """Roots of (2.27) that the grid's sign test cannot see: two within one grid step.

    Where the residual comes close to zero at a local extremum of ``|res|`` without changing
    sign between the neighbouring samples, it may cross zero twice between them (or touch it).
    The extremum is located by a bounded scalar minimisation of the signed residual (of its
    negative on the negative side); if it passes zero, each side is a bracket for Brent's
    method, if it only touches zero (``|f| < 1e-12``) the touching point is the root.
    """
    out: list[float] = []
    a = np.abs(res)
    for i in range(1, len(grid) - 1):
        if not (a[i] <= a[i - 1] and a[i] <= a[i + 1]):
            continue
        if np.sign(res[i - 1]) != np.sign(res[i]) or np.sign(res[i]) != np.sign(res[i + 1]):
            continue                                   # a sign change: the main loop has it
        if res[i] == 0.0:
            continue
        sgn = float(np.sign(res[i]))
        lo, hi = float(grid[i - 1]), float(grid[i + 1])
        opt = minimize_scalar(lambda x: sgn * f(x), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-13})
        xm, fm = float(opt.x), sgn * float(opt.fun)
        if np.sign(fm) != sgn:                         # it crosses zero twice
            for br in ((lo, xm), (xm, hi)):
                out.append(find_root(f, bracket=br))
        elif abs(fm) < 1e-12:                          # it touches zero
            out.append(xm)
    return out


@v.returns_finite
def tilt_from_corner(intrinsics: CameraIntrinsics, pixels: ArrayLike, height: float, *,
                     tilt0: float, roll: float = 0.0,
                     bracket: tuple[float, float] = TILT_RANGE,
                     degenerate_tol: float = 1e-6, samples: int = 400,
                     horizon_margin: float = 1e-4) -> float:
    """The camera tilt at which the projected corner is a right angle, thesis (2.27) and A.1.

    The root of the oriented residual :func:`corner_residual_oriented` (points ordered by
    :func:`order_corner_points`) over the **admissible range**: the tilts in ``bracket`` for
    which all three pixels lie below the horizon (:func:`corner_admissible_tilts`; the margin
    keeps away from the singularity (2.14) the thesis warns of).

    The residual is sampled at ``samples`` tilts of that range. Every sign change that is not
    the atan2 branch jump (a step of about 2 pi) is refined by Brent's method
    (:func:`worldmodel.core.roots.find_root` with a bracket). Without a sign change, Newton/secant
    from the joint-based start value ``tilt0`` is tried (A.1). Each root is verified
    (residual below 1e-9 rad). If several roots remain, :class:`AmbiguousRootError` is raised
    (it lists them): contrary to the thesis' remark that the oriented residual has a unique
    root, a second right-angled, correctly oriented projection at another tilt is common (about
    one corner in ten of random views, sometimes within a few degrees of the true tilt) --
    narrow ``bracket`` to the joint-based tilt plus or minus its error to choose.

    Degenerate corners. Changing the tilt rotates all viewing rays about the robot's horizontal
    y axis through the optical centre. Two families of ground lines are mapped onto lines of the
    same family by that rotation: the line *straight ahead* (in the camera's viewing direction)
    *through the point below the camera*
    (its plane through the camera is the x-z plane, which the rotation keeps) and every
    *sideways* line (parallel to y: its plane contains the rotation axis). A corner made of the
    forward line through the robot's foot point and a sideways line therefore stays a right
    angle for every tilt -- the robot "stands on one of the lines" and looks along it. A robot
    standing on a *sideways* line is not degenerate in this sense (the corner's other, forward
    line is off the robot's axis and is skewed by a wrong tilt), though the corner point then
    lies beside the robot, usually outside the image. Near-degenerate corners (a line nearly
    through the foot point) give residuals that hardly vary with the tilt: tiny pixel errors
    move the root far. The tests quantify this.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        Camera intrinsics.
    pixels : array_like, shape (3, 2)
        Pixels (p1 corner point, p2, p3 ordered as in :func:`order_corner_points`); three
        distinct points.
    height : float
        Camera height (> 0), mm.
    tilt0 : float
        Start value for Newton/secant, e.g. the tilt from the joint angles (A.1); rad, in
        [-pi/2, pi/2].
    roll : float, optional
        Known roll of the camera (rad, in [-pi, pi]; default 0).
    bracket : tuple of float, optional
        The admissible tilt range (within [-pi/2, pi/2]); default (-pi/2, pi/2) less 1e-6.
    degenerate_tol : float, optional
        If the residual varies by less than this (rad, > 0, default 1e-6) over the admissible
        range, the corner gives no information: :class:`DegenerateCornerError`.
    samples : int, optional
        Number of sample tilts (>= 10, at most :data:`MAX_GRID`; default 400).
    horizon_margin : float, optional
        Margin (> 0, rad, default 1e-4) kept from the tilts at which a pixel reaches the horizon
        (:func:`corner_admissible_tilts`).

    Returns
    -------
    beta : float
        The tilt (positive looks down), rad.

    Raises
    ------
    ValueError
        For bad arguments.
    DegenerateCornerError
        See above.
    HorizonError
        If no tilt of the bracket puts all three pixels below the horizon.
    NoRootError
        If the residual has no root in the admissible range.
    AmbiguousRootError
        If it has several (a subclass of :class:`NoRootError`).
    """
    p = _pixels3(pixels)
    h = v.positive_scalar("height", height)
    t0 = v.in_range("tilt0", tilt0, -HALF_PI, HALF_PI)
    rl = v.in_range("roll", roll, -math.pi, math.pi)
    tol = v.positive_scalar("degenerate_tol", degenerate_tol)
    samples = v.integer("samples", samples, minimum=10, maximum=MAX_GRID)
    lo, hi = corner_admissible_tilts(intrinsics, p, roll=rl, bracket=bracket,
                                     horizon_margin=horizon_margin)
    rays = _camera_rays(intrinsics, p, rl)
    grid = np.linspace(lo, hi, samples)
    h = _scale_free_height(h)
    _, _, res = _profile(rays, grid, h)
    v.finite_result(res, "the corner residual (2.27)", pixels=p, height=h)
    if float(np.max(res) - np.min(res)) < tol:
        raise DegenerateCornerError(
            f"the corner's residual (2.27) varies by only {float(np.max(res) - np.min(res)):.3g} rad "
            f"over the admissible tilts [{lo:.4f}, {hi:.4f}] (degenerate_tol = {tol:g}): the robot "
            "stands on one of the corner's lines, the projected angle does not depend on the tilt"
        )

    def f(beta: float) -> float:
        return float(_profile(rays, np.array([beta]), h)[2][0])

    roots: list[float] = []
    for i in range(len(grid) - 1):
        r0, r1 = res[i], res[i + 1]
        if r0 == 0.0:
            roots.append(float(grid[i]))
        elif np.sign(r0) != np.sign(r1) and r1 != 0.0 and abs(r1 - r0) < math.pi:
            roots.append(find_root(f, bracket=(float(grid[i]), float(grid[i + 1]))))
    if res[-1] == 0.0:
        roots.append(float(grid[-1]))
    roots += _close_root_pairs(f, grid, res)
    if not roots:
        try:
            roots.append(find_root(f, x0=min(max(t0, lo), hi), bracket=(lo, hi)))
        except NoRootError as exc:
            raise NoRootError(
                f"the corner residual (2.27) has no root for tilts in [{lo:.4f}, {hi:.4f}] "
                f"(it ranges over [{float(np.min(res)):.3g}, {float(np.max(res)):.3g}] rad)"
            ) from exc
    good: list[float] = []
    for r in sorted(r for r in roots if abs(f(r)) < 1e-9):
        if not good or r - good[-1] > 1e-9:               # one root found twice is one root
            good.append(r)
    if not good:
        raise NoRootError(f"no verified root of (2.27) in [{lo:.4f}, {hi:.4f}] "
                          f"(candidates {roots!r})")
    if len(good) > 1:
        raise AmbiguousRootError(
            f"(2.27) has {len(good)} roots in the admissible tilts [{lo:.4f}, {hi:.4f}]: {good!r}; "
            "narrow the bracket around the joint-based tilt", good)
    return good[0]


# =========================================================================== §2.2.3 landmarks


def landmark_heights(h: float, H: float) -> tuple[float, float]:
    """The camera height ``h`` and a landmark's height ``H``, checked: the landmark must reach
    above the camera (§2.2.3).

    Parameters
    ----------
    h : float
        Camera height above the ground (> 0).
    H : float
        Height of the landmark's top above the ground (> ``h``), in the unit of ``h``.

    Returns
    -------
    h, H : float
        The two heights, as floats.

    Raises
    ------
    ValueError
        If ``h`` or ``H`` is not a finite positive number, or if ``H <= h`` (the landmark is
        lower than the camera).
    """
    hh = v.positive_scalar("h", h)
    HH = v.positive_scalar("H", H)
    if not HH > hh:
        raise ValueError(
            f"H must be > h = {hh!r}: the object must reach above the camera (object lower than "
            f"needed), got H = {HH!r}"
        )
    return hh, HH


@v.returns_finite
def horizon_height_intercept(h: float, h_image: float, H: float) -> float:
    r"""The horizon's height on a landmark in the image by the intercept theorem, thesis (2.28).

    .. math:: h_H \approx \frac{h\cdot h_I}{h_R}

    Exact for tilt 0 (the image plane is then parallel to the upright landmark); the error for
    other tilts is studied in §2.3.2.

    Parameters
    ----------
    h : float
        Camera height (> 0), mm.
    h_image : float
        The landmark's height in the image (any unit, e.g. pixels; finite).
    H : float
        The landmark's real height :math:`h_R` (> h), mm.

    Returns
    -------
    h_H : float
        The height of the horizon above the landmark's foot in the image, in the unit of
        ``h_image``.

    Raises
    ------
    ValueError
        For bad arguments; if ``H <= h``.
    """
    hh, HH = landmark_heights(h, H)
    return hh * v.finite_scalar("h_image", h_image) / HH


@v.returns_finite
def horizon_height_image(f: float, beta: float, delta: float) -> float:
    r"""Height of the horizon above the landmark's foot in the image, thesis (2.29).

    .. math:: h_H = f(\tan\beta + \tan\delta)

    Parameters
    ----------
    f : float
        Focal length (> 0), in the unit of the result.
    beta : float
        Camera tilt, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to the landmark's foot, rad, in (-pi/2, pi/2).

    Returns
    -------
    h_H : float
        The horizon's height above the foot in the image, in the unit of ``f``.

    Raises
    ------
    ValueError
        For bad arguments, or if the result overflows.
    """
    ff = v.positive_scalar("f", f)
    return ff * (math.tan(_elevation("beta", beta)) + math.tan(_elevation("delta", delta)))


@v.returns_finite
def landmark_height_image(f: float, delta: float, gamma: float) -> float:
    r"""The landmark's height in the image, thesis (2.30).

    .. math:: h_I = f(\tan\delta + \tan\gamma)

    Parameters
    ----------
    f : float
        Focal length (> 0), in the unit of the result.
    delta : float
        Angle from the image centre down to the landmark's foot, rad, in (-pi/2, pi/2).
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).

    Returns
    -------
    h_I : float
        The landmark's height in the image, in the unit of ``f``.

    Raises
    ------
    ValueError
        For bad arguments, or if the result overflows.
    """
    ff = v.positive_scalar("f", f)
    return ff * (math.tan(_elevation("delta", delta)) + math.tan(_elevation("gamma", gamma)))


@v.returns_finite
def tilt_intercept_image(h_image: float, f: float, delta: float, h: float, H: float) -> float:
    r"""Tilt from the landmark's image height, thesis (2.31).

    .. math:: \beta = \arctan\bigl(\frac{h\,h_I}{f\,h_R} - \tan\delta\bigr)

    (2.29) solved for :math:`\beta` with :math:`h_H` from (2.28).

    Parameters
    ----------
    h_image : float
        The landmark's height :math:`h_I` in the image, in the unit of ``f`` (finite).
    f : float
        Focal length (> 0).
    delta : float
        Angle from the image centre down to the landmark's foot, rad, in (-pi/2, pi/2).
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h), mm.

    Returns
    -------
    beta : float
        The tilt (positive looks down), rad.

    Raises
    ------
    ValueError
        For bad arguments; if ``H <= h``.
    """
    hh, HH = landmark_heights(h, H)
    hi = v.finite_scalar("h_image", h_image)
    ff = v.positive_scalar("f", f)
    return math.atan(hh * hi / (ff * HH) - math.tan(_elevation("delta", delta)))


def _landmark_measurement(gamma: float, delta: float) -> tuple[float, float]:
    g = _elevation("gamma", gamma)
    d = _elevation("delta", delta)
    if not g + d > 0:
        raise ValueError(f"gamma + delta (the landmark's angular size) must be > 0, got "
                         f"gamma = {g!r}, delta = {d!r}")
    return g, d


@v.returns_finite
def tilt_intercept(gamma: float, delta: float, h: float, H: float) -> float:
    r"""Camera tilt from a landmark higher than the camera, thesis (2.31)/(2.32) corrected.

    Substituting (2.30) into (2.31):

    .. math:: \beta = \arctan\Bigl(\frac{h - H}{H}\tan\delta + \frac{h}{H}\tan\gamma\Bigr).

    The thesis prints a minus sign before :math:`\frac{h}{H}\tan\gamma` in (2.32) and again in
    (2.42) (:func:`tilt_intercept_printed`). The intercept approximation (2.28) makes this exact
    for :math:`\beta = 0` only; §2.3.2 bounds the error (for the Aibo at most about 0.67° over
    the tilts with the landmark in view, below 0.5° from about 85 cm on; see
    :func:`worldmodel.vision.error_analysis.max_intercept_deviation`).

    Parameters
    ----------
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to its foot on the ground, rad, in (-pi/2, pi/2);
        ``gamma + delta > 0``.
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h: the object must reach above the camera), mm.

    Returns
    -------
    beta : float
        The tilt (positive looks down), rad.

    Raises
    ------
    ValueError
        For bad arguments; if ``H <= h`` ("object lower than needed").
    """
    g, d = _landmark_measurement(gamma, delta)
    hh, HH = landmark_heights(h, H)
    return math.atan((hh - HH) / HH * math.tan(d) + hh / HH * math.tan(g))


@v.returns_finite
def tilt_intercept_printed(gamma: float, delta: float, h: float, H: float) -> float:
    r"""Thesis (2.32) exactly as printed, for the errata page.

    .. math:: \beta = \arctan\bigl(\frac{h-H}{H}\tan\delta - \frac{h}{H}\tan\gamma\bigr)

    For the errata page; same arguments and checks as :func:`tilt_intercept`.

    Parameters
    ----------
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to its foot on the ground, rad, in (-pi/2, pi/2);
        ``gamma + delta > 0``.
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h: the object must reach above the camera), mm.

    Returns
    -------
    beta : float
        The printed formula's tilt, rad.

    Raises
    ------
    ValueError
        For bad arguments; if ``H <= h``.
    """
    g, d = _landmark_measurement(gamma, delta)
    hh, HH = landmark_heights(h, H)
    return math.atan((hh - HH) / HH * math.tan(d) - hh / HH * math.tan(g))


def _landmark_angles(beta: Array, d: Array, h: float, H: float) -> tuple[Array, Array]:
    """(2.33)/(2.34) solved for the angles, unchecked (the one home of the formula)."""
    return np.arctan((H - h) / d) + beta, np.arctan(h / d) - beta


@v.returns_finite
def landmark_angles_from_tilt(beta_true: ArrayLike, d: ArrayLike, h: float,
                              H: float) -> tuple[Array | float, Array | float]:
    r"""The angles of a landmark's top and foot for a known tilt, (2.33)/(2.34).

    (2.33)/(2.34) are (2.43)/(2.44) corrected:

    .. math:: \gamma = \arctan\frac{H-h}{d} + \beta^*,\qquad
              \delta = \arctan\frac{h}{d} - \beta^*

    :math:`\gamma` is the angle from the image centre up to the top of a landmark of height
    :math:`H` standing straight ahead at ground distance :math:`d`, :math:`\delta` the angle
    from the centre down to its foot, for a camera at height :math:`h` with tilt
    :math:`\beta^*` (> 0 looks down) and no roll. Their sum (2.47) does not depend on the
    tilt. These are (2.33)/(2.34) solved for the angles; the thesis repeats them as
    (2.43)/(2.44) in §2.3.2, printing :math:`\tan` instead of :math:`\arctan`
    (:func:`worldmodel.vision.error_analysis.landmark_angles_from_tilt_printed`).

    Parameters
    ----------
    beta_true : array_like
        True tilt :math:`\beta^*` (rad, finite).
    d : array_like
        Ground distance to the landmark (mm, > 0), broadcast against ``beta_true``.
    h, H : float
        Camera height and landmark height (mm, > 0).

    Returns
    -------
    gamma, delta : float or numpy.ndarray
        In rad, floats for scalar input.

    Raises
    ------
    ValueError
        For bad arguments, or if the top or the foot would not lie in front of the camera
        (:math:`|\gamma| \ge \pi/2` or :math:`|\delta| \ge \pi/2`).
    """
    b = v.finite_array("beta_true", beta_true)
    dd = v.positive_array("d", unit="mm", value=d)
    hh = v.positive_scalar("h", h)
    HH = v.positive_scalar("H", H)
    b, dd = v.broadcast(beta_true=b, d=dd)
    gamma, delta = _landmark_angles(b, dd, hh, HH)
    bad = (np.abs(gamma) >= math.pi / 2) | (np.abs(delta) >= math.pi / 2)
    if np.any(bad):
        raise ValueError(
            "beta_true must lie in (arctan(h/d) - pi/2, pi/2 - arctan((H-h)/d)) so that the "
            f"landmark's top and foot are in front of the camera, got {v.show(b[bad])} rad"
        )
    return v.float_or_array(gamma), v.float_or_array(delta)


@v.returns_finite
def landmark_angles(camera: Camera, d: float, H: float) -> tuple[float, float]:
    r"""The angles :math:`(\gamma, \delta)` at which an unrolled camera sees a landmark ahead.

    For a landmark of height ``H`` standing on the ground at horizontal distance ``d`` from the
    optical centre, in the camera's viewing direction (its pan), (2.33)/(2.34) give

    .. math:: \gamma = \arctan\frac{H - h}{d} + \beta,\qquad
              \delta = \arctan\frac{h}{d} - \beta

    with ``h``, :math:`\beta` the camera's height and tilt -- the correct form of (2.43)/(2.44),
    which print tan for arctan.

    Parameters
    ----------
    camera : Camera
        The camera, not rolled (``camera.pose.roll == 0``).
    d : float
        Horizontal distance from the optical centre to the landmark (> 0), mm.
    H : float
        Landmark height (> 0), mm.

    Returns
    -------
    gamma, delta : float
        The angles from the image centre up to the top and down to the foot, rad.

    Raises
    ------
    ValueError
        If ``camera`` is not a :class:`~worldmodel.vision.camera.Camera` or is rolled (the 2D
        model of fig. 2.8 has no roll), or ``d``/``H`` are not positive.
    """
    if not isinstance(camera, Camera):
        raise ValueError(f"camera must be a worldmodel Camera, got {type(camera).__name__}")
    if camera.pose.roll != 0.0:
        raise ValueError(f"camera.pose.roll must be 0 (2D model of fig. 2.8), got {camera.pose.roll!r}")
    dd = v.positive_scalar("d", d)
    HH = v.positive_scalar("H", H)
    gamma, delta = _landmark_angles(np.float64(camera.pose.tilt), np.float64(dd),
                                    camera.pose.height, HH)
    return float(gamma), float(delta)


@v.returns_finite
def landmark_distance_from_foot(beta: float, delta: float, h: float) -> float:
    r"""Distance to a landmark from its foot, thesis (2.33): :math:`\tan(\beta + \delta) = h/d`.

    Parameters
    ----------
    beta : float
        Camera tilt, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to the landmark's foot, rad, in (-pi/2, pi/2).
    h : float
        Camera height (> 0), mm.

    Returns
    -------
    d : float
        Ground distance to the landmark, mm.

    Raises
    ------
    ValueError
        For bad arguments, or if :math:`\beta + \delta \notin (0, \pi/2)` (the foot is not seen
        below the horizon).
    """
    b = _elevation("beta", beta)
    dl = _elevation("delta", delta)
    hh = v.positive_scalar("h", h)
    if not 0.0 < b + dl < HALF_PI:
        raise ValueError(f"beta + delta must lie in (0, pi/2) (the foot below the horizon), "
                         f"got {b + dl!r}")
    return hh / math.tan(b + dl)


@v.returns_finite
def landmark_distance_from_top(beta: float, gamma: float, h: float, H: float) -> float:
    r"""Distance to a landmark from its top, thesis (2.34).

    .. math:: \tan(\gamma - \beta) = (h_R - h)/d

    Parameters
    ----------
    beta : float
        Camera tilt, rad, in (-pi/2, pi/2).
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h), mm.

    Returns
    -------
    d : float
        Ground distance to the landmark, mm.

    Raises
    ------
    ValueError
        For bad arguments (also ``H <= h``), or if :math:`\gamma - \beta \notin (0, \pi/2)` (the
        top is not seen above the horizon).
    """
    b = _elevation("beta", beta)
    g = _elevation("gamma", gamma)
    hh, HH = landmark_heights(h, H)
    if not 0.0 < g - b < HALF_PI:
        raise ValueError(f"gamma - beta must lie in (0, pi/2) (the top above the horizon), "
                         f"got {g - b!r}")
    return (HH - hh) / math.tan(g - b)


@v.returns_finite
def implicit_relation(beta: ArrayLike, gamma: float, delta: float, h: float, H: float) -> Array | float:
    r"""Thesis (2.35) as a residual.

    .. math:: \tan(\gamma - \beta) - \frac{h_R - h}{h}\tan(\beta + \delta)

    (2.33) solved for ``d`` and put into (2.34); zero at the true tilt.

    Parameters
    ----------
    beta : array_like
        Candidate tilt(s), rad (finite); scalar or array.
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to its foot on the ground, rad, in (-pi/2, pi/2);
        ``gamma + delta > 0``.
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h: the object must reach above the camera), mm.

    Returns
    -------
    residual : float or numpy.ndarray
        The residual, shaped like ``beta`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments (also ``gamma + delta <= 0`` or ``H <= h``), or if a value is not
        finite.
    """
    b, scalar = _scalar_or_array("beta", beta)
    g, d = _landmark_measurement(gamma, delta)
    hh, HH = landmark_heights(h, H)
    return _out(np.tan(g - b) - (HH - hh) / hh * np.tan(b + d), scalar)


@v.returns_finite
def implicit_residual_f_signed(beta: ArrayLike, gamma: float, delta: float, h: float,
                               H: float) -> Array | float:
    r"""The expression squared in (2.36).

    .. math:: \gamma - \beta - \arctan\bigl(\frac{h_R-h}{h}\tan(\beta+\delta)\bigr)

    Strictly decreasing in :math:`\beta` on :math:`\beta + \delta \in (-\pi/2, \pi/2)`, so it has
    exactly one (simple) root there.

    Parameters
    ----------
    beta : array_like
        Candidate tilt(s), rad (finite); scalar or array.
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to its foot on the ground, rad, in (-pi/2, pi/2);
        ``gamma + delta > 0``.
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h: the object must reach above the camera), mm.

    Returns
    -------
    residual : float or numpy.ndarray
        The expression, rad, shaped like ``beta`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments (also ``gamma + delta <= 0`` or ``H <= h``), or if a value is not
        finite.
    """
    b, scalar = _scalar_or_array("beta", beta)
    g, d = _landmark_measurement(gamma, delta)
    hh, HH = landmark_heights(h, H)
    return _out(g - b - np.arctan((HH - hh) / hh * np.tan(b + d)), scalar)


@v.returns_finite
def implicit_residual_g_signed(beta: ArrayLike, gamma: float, delta: float, h: float,
                               H: float) -> Array | float:
    r"""The expression squared in (2.37).

    .. math:: h\tan(\gamma - \beta) - (h_R - h)\tan(\beta + \delta)

    Parameters
    ----------
    beta : array_like
        Candidate tilt(s), rad (finite); scalar or array.
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to its foot on the ground, rad, in (-pi/2, pi/2);
        ``gamma + delta > 0``.
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h: the object must reach above the camera), mm.

    Returns
    -------
    residual : float or numpy.ndarray
        The expression, mm, shaped like ``beta`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments (also ``gamma + delta <= 0`` or ``H <= h``), or if a value is not
        finite.
    """
    b, scalar = _scalar_or_array("beta", beta)
    g, d = _landmark_measurement(gamma, delta)
    hh, HH = landmark_heights(h, H)
    return _out(hh * np.tan(g - b) - (HH - hh) * np.tan(b + d), scalar)


@v.returns_finite
def implicit_residual_f(beta: ArrayLike, gamma: float, delta: float, h: float,
                        H: float) -> Array | float:
    r"""Thesis (2.36), the squared residual :math:`f(\beta)`.

    .. math:: f(\beta) = \bigl[\gamma - \beta
              - \arctan\bigl(\frac{h_R-h}{h}\tan(\beta+\delta)\bigr)\bigr]^2

    A square: its zero at the true tilt is a double root without a sign change (fig. 2.9
    left). ``beta`` may be an array (for plotting).

    Parameters
    ----------
    beta : array_like
        Candidate tilt(s), rad (finite); scalar or array.
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to its foot on the ground, rad, in (-pi/2, pi/2);
        ``gamma + delta > 0``.
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h: the object must reach above the camera), mm.

    Returns
    -------
    f : float or numpy.ndarray
        :math:`f(\beta)`, rad², shaped like ``beta`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments (also ``gamma + delta <= 0`` or ``H <= h``), or if a value is not
        finite.
    """
    out = np.asarray(implicit_residual_f_signed(beta, gamma, delta, h, H)) ** 2
    return _out(out, out.ndim == 0)


@v.returns_finite
def implicit_residual_g(beta: ArrayLike, gamma: float, delta: float, h: float,
                        H: float) -> Array | float:
    r"""Thesis (2.37), the squared residual :math:`g(\beta)`.

    .. math:: g(\beta) = \bigl(h\tan(\gamma - \beta) - (h_R - h)\tan(\beta + \delta)\bigr)^2

    Poles where :math:`\gamma - \beta` or :math:`\beta + \delta` reach :math:`\pm\pi/2`
    (fig. 2.9 right). ``beta`` may be an array.

    Parameters
    ----------
    beta : array_like
        Candidate tilt(s), rad (finite); scalar or array.
    gamma : float
        Angle from the image centre up to the landmark's top, rad, in (-pi/2, pi/2).
    delta : float
        Angle from the image centre down to its foot on the ground, rad, in (-pi/2, pi/2);
        ``gamma + delta > 0``.
    h : float
        Camera height (> 0), mm.
    H : float
        Landmark height :math:`h_R` (> h: the object must reach above the camera), mm.

    Returns
    -------
    g : float or numpy.ndarray
        :math:`g(\beta)`, mm², shaped like ``beta`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments (also ``gamma + delta <= 0`` or ``H <= h``), or if a value is not
        finite.
    """
    out = np.asarray(implicit_residual_g_signed(beta, gamma, delta, h, H)) ** 2
    return _out(out, out.ndim == 0)


@v.returns_finite
def tilt_implicit(gamma: float, delta: float, h: float, H: float, *, tilt0: float | None = None,
                  residual: str = "f") -> float:
    r"""The tilt from a landmark by the implicit method, the root of (2.36) or (2.37).

    Both (2.36) and (2.37) are squares, whose root is a double root with no sign change: a
    bracketing method cannot see it and Newton converges only linearly. So the root is taken of
    the **unsquared** expression (:func:`implicit_residual_f_signed` or
    :func:`implicit_residual_g_signed`) by Brent's method on the physical bracket: the foot below
    and the top above the horizon, :math:`\beta + \delta \in (0, \pi/2)` and
    :math:`\gamma - \beta \in (0, \pi/2)`. On that interval both expressions are strictly
    monotone (decreasing) and change sign, so the root is unique -- the exact tilt, no
    approximation (unlike :func:`tilt_intercept`).

    Parameters
    ----------
    gamma, delta : float
        As in :func:`tilt_intercept` (rad, each in (-pi/2, pi/2), ``gamma + delta > 0``).
    h, H : float
        Camera height (> 0) and landmark height (> h), mm.
    tilt0 : float, optional
        Optional start value (the joint-based tilt or :func:`tilt_intercept`, as the thesis
        suggests; rad, in [-pi/2, pi/2]); used only as a fallback for Newton/secant should the
        bracket fail.
    residual : {'f', 'g'}, optional
        ``'f'`` (2.36) or ``'g'`` (2.37); the root is the same.

    Returns
    -------
    beta : float
        The tilt (positive looks down), rad, in (-pi/2, pi/2).

    Raises
    ------
    ValueError
        For bad arguments.
    NoRootError
        If no tilt puts the foot below and the top above the horizon (impossible for a real
        landmark) or the root lies outside (-pi/2, pi/2).
    """
    v.choice("residual", residual, ("f", "g"))
    g, d = _landmark_measurement(gamma, delta)
    hh, HH = landmark_heights(h, H)
    x0 = None if tilt0 is None else v.in_range("tilt0", tilt0, -HALF_PI, HALF_PI)
    k = (HH - hh) / hh
    eps = 1e-12
    lo = max(-d, g - HALF_PI) + eps
    hi = min(HALF_PI - d, g) - eps
    if not lo < hi:
        raise NoRootError(f"no tilt puts the foot below and the top above the horizon for "
                          f"gamma = {g!r}, delta = {d!r}")

    if residual == "f":
        def fun(b: float) -> float:
            return g - b - math.atan(k * math.tan(b + d))
    else:
        def fun(b: float) -> float:
            return hh * math.tan(g - b) - (HH - hh) * math.tan(b + d)

    root = find_root(fun, x0=x0, bracket=(lo, hi))
    if not -HALF_PI < root < HALF_PI:
        raise NoRootError(f"the root {root!r} lies outside the admissible tilts (-pi/2, pi/2)")
    return root


# =========================================================================== §2.2.4 roll


@v.returns_finite
def horizon_point_on_post(pixels_top: ArrayLike, pixels_foot: ArrayLike, h: float, H: float) -> Array:
    r"""Where the horizon crosses a post in the image, by the intercept theorem (2.28).

    The point at the fraction :math:`h/H` of the post's image from its foot to its top:
    :math:`p_H = p_{foot} + \frac{h}{H}(p_{top} - p_{foot})`. Exact when the image plane is
    parallel to the post (tilt 0, any roll); otherwise the approximation of §2.3.2.

    Parameters
    ----------
    pixels_top, pixels_foot : array_like, shape (2,)
        Pixel coordinates ``(u, v)`` of the post's top and foot (finite).
    h : float
        Camera height (> 0), mm.
    H : float
        Post height (> h), mm.

    Returns
    -------
    p_H : numpy.ndarray, shape (2,)
        Pixel coordinates ``(u, v)`` of the horizon's crossing.

    Raises
    ------
    ValueError
        For bad arguments; if ``H <= h``.
    """
    top = v.finite_array("pixels_top", pixels_top, ndim=(1,), last=2)
    foot = v.finite_array("pixels_foot", pixels_foot, ndim=(1,), last=2)
    hh, HH = landmark_heights(h, H)
    return foot + hh / HH * (top - foot)


@v.returns_finite
def roll_from_horizon_points(p_left: ArrayLike, p_right: ArrayLike, fx: float, fy: float) -> float:
    r"""The camera's roll from two points of the horizon line in the image (§2.2.4).

    With normalized image coordinates :math:`X = (u - c_x)/f_x` (right) and
    :math:`Z = (c_y - v)/f_y` (up), the horizon of a camera with tilt :math:`\beta` and roll
    :math:`\theta` is the line :math:`-X\sin\theta + Z\cos\theta = \tan\beta`: its direction
    makes exactly the angle :math:`\theta` with the image's rows, whatever the tilt. Hence

    .. math:: \theta = \operatorname{atan2}\Bigl(-\frac{v_r - v_l}{f_y},\
              \frac{u_r - u_l}{f_x}\Bigr)

    -- positive when the horizon rises to the right (the package's roll sign). The thesis'
    "slope" is this angle; with non-square pixels the pixel slope
    :math:`-\Delta v/\Delta u` must be rescaled by :math:`f_x/f_y` first.

    Parameters
    ----------
    p_left, p_right : array_like, shape (2,)
        Pixels ``(u, v)`` of two horizon points, ``p_left`` left of ``p_right`` (smaller ``u``).
    fx, fy : float
        Focal lengths in pixels (> 0).

    Returns
    -------
    roll : float
        The roll, rad, in (-pi/2, pi/2).

    Raises
    ------
    ValueError
        For bad arguments, or if ``p_right`` does not lie right of ``p_left``.
    """
    a = v.finite_array("p_left", p_left, ndim=(1,), last=2)
    b = v.finite_array("p_right", p_right, ndim=(1,), last=2)
    ffx = v.positive_scalar("fx", fx)
    ffy = v.positive_scalar("fy", fy)
    if not b[0] > a[0]:
        raise ValueError(f"p_right must lie right of p_left (larger u), got p_left = {v.show(a)}, "
                         f"p_right = {v.show(b)}")
    return math.atan2(-(b[1] - a[1]) / ffy, (b[0] - a[0]) / ffx)


# =========================================================================== §2.2.5 Aibo neck


@v.returns_finite
def aibo_camera_height(phi: ArrayLike, H: float, l1: float, l2: float, theta: float) -> Array | float:
    r"""The Aibo's camera height from its neck angle, thesis (2.38) and fig. 2.10.

    .. math:: h(\varphi) = H + l_1\cos\varphi - l_2\sin\Bigl(\frac{\pi}{2} - \theta - \varphi\Bigr)

    Parameters
    ----------
    phi : array_like
        Neck joint angle (rad, finite), scalar or array.
    H : float
        Height of the neck joint (> 0), mm.
    l1, l2 : float
        Lengths of the neck links (>= 0), mm.
    theta : float
        Fixed angle between the links (rad, finite).

    Returns
    -------
    h : float or numpy.ndarray
        The camera height, mm, shaped like ``phi`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments, or if the result is not finite.
    """
    p, scalar = _scalar_or_array("phi", phi)
    HH = v.positive_scalar("H", H)
    a = v.positive_scalar("l1", l1, allow_zero=True)
    b = v.positive_scalar("l2", l2, allow_zero=True)
    th = v.finite_scalar("theta", theta)
    return _out(HH + a * np.cos(p) - b * np.sin(HALF_PI - th - p), scalar)


@v.returns_finite
def aibo_tilt(phi: ArrayLike, theta: float) -> Array | float:
    r"""The Aibo's camera tilt from its neck angle, thesis (2.39).

    .. math:: \beta = \pi - \theta + \varphi

    Parameters
    ----------
    phi : array_like
        Neck joint angle (rad, finite), scalar or array.
    theta : float
        Fixed angle between the neck links (rad, finite).

    Returns
    -------
    beta : float or numpy.ndarray
        The tilt, rad, shaped like ``phi`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments, or if the result is not finite.
    """
    p, scalar = _scalar_or_array("phi", phi)
    th = v.finite_scalar("theta", theta)
    return _out(math.pi - th + p, scalar)


def _neck_args(alpha, gamma, H, l1, l2, theta, rho):
    a = _angular_radius(alpha)
    g = _elevation("gamma", gamma)
    r = v.positive_scalar("rho", rho)
    HH = v.positive_scalar("H", H)
    a1 = v.positive_scalar("l1", l1, allow_zero=True)
    a2 = v.positive_scalar("l2", l2, allow_zero=True)
    th = v.finite_scalar("theta", theta)
    return a, g, HH, a1, a2, th, r


@v.returns_finite
def neck_residual(beta: ArrayLike, alpha: float, gamma: float, H: float, l1: float, l2: float,
                  theta: float, rho: float) -> Array | float:
    r"""The neck residual of thesis (2.40), the sign of :math:`\gamma` made consistent with (2.15).

    .. math:: f(\beta) = \frac{h(\theta + \beta - \pi) - \rho}{\rho}\sin\alpha
              - \cos\Bigl(\frac{\pi}{2} - \beta + \gamma\Bigr)

    with ``h`` from (2.38) and the neck angle :math:`\varphi = \theta + \beta - \pi` from (2.39):
    (2.15) with (2.17), the camera height no longer a sensor value. The thesis prints
    :math:`\cos(\beta + \gamma - \frac{\pi}{2})` (:func:`neck_residual_printed`), which is
    (2.15) only with :math:`\gamma \to -\gamma`: for :math:`\gamma` measured positive upwards
    (the convention of (2.15) and fig. 2.4) the printed residual does not vanish at the true
    tilt. ``beta`` may be an array.

    Parameters
    ----------
    beta : array_like
        Candidate tilt(s), rad (finite); scalar or array.
    alpha : float
        Angular radius of the ball, rad, in (0, pi/2).
    gamma : float
        Vertical angle of the ball centre above the optical axis (positive up), rad, in
        (-pi/2, pi/2).
    H : float
        Height of the neck joint (> 0), mm.
    l1, l2 : float
        Lengths of the neck links (>= 0), mm.
    theta : float
        Fixed angle between the links (rad, finite).
    rho : float
        Ball radius (> 0), mm.

    Returns
    -------
    residual : float or numpy.ndarray
        :math:`f(\beta)` (dimensionless), shaped like ``beta`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments, or if a value is not finite.
    """
    b, scalar = _scalar_or_array("beta", beta)
    a, g, HH, a1, a2, th, r = _neck_args(alpha, gamma, H, l1, l2, theta, rho)
    phi = v.finite_result(th + b - math.pi, "the neck angle theta + beta - pi (2.39)",
                          beta=b, theta=th)
    hb = np.asarray(aibo_camera_height(phi, HH, a1, a2, th))
    return _out((hb - r) / r * math.sin(a) - np.cos(HALF_PI - b + g), scalar)


@v.returns_finite
def neck_residual_printed(beta: ArrayLike, alpha: float, gamma: float, H: float, l1: float,
                          l2: float, theta: float, rho: float) -> Array | float:
    r"""Thesis (2.40) exactly as printed, for the errata page.

    .. math:: \frac{h(\theta+\beta-\pi)-\rho}{\rho}\sin\alpha - \cos(\beta + \gamma - \frac{\pi}{2})

    For the errata page (a sign error in :math:`\gamma`, see :func:`neck_residual`).

    Parameters
    ----------
    beta : array_like
        Candidate tilt(s), rad (finite); scalar or array.
    alpha : float
        Angular radius of the ball, rad, in (0, pi/2).
    gamma : float
        Vertical angle of the ball centre above the optical axis (positive up), rad, in
        (-pi/2, pi/2).
    H : float
        Height of the neck joint (> 0), mm.
    l1, l2 : float
        Lengths of the neck links (>= 0), mm.
    theta : float
        Fixed angle between the links (rad, finite).
    rho : float
        Ball radius (> 0), mm.

    Returns
    -------
    residual : float or numpy.ndarray
        The printed residual (dimensionless), shaped like ``beta`` (a float for a scalar).

    Raises
    ------
    ValueError
        For bad arguments, or if a value is not finite.
    """
    b, scalar = _scalar_or_array("beta", beta)
    a, g, HH, a1, a2, th, r = _neck_args(alpha, gamma, H, l1, l2, theta, rho)
    phi = v.finite_result(th + b - math.pi, "the neck angle theta + beta - pi (2.39)",
                          beta=b, theta=th)
    hb = np.asarray(aibo_camera_height(phi, HH, a1, a2, th))
    return _out((hb - r) / r * math.sin(a) - np.cos(b + g - HALF_PI), scalar)


class NeckSolution(NamedTuple):
    """Result of :func:`tilt_from_neck`: the tilt and the neck angle.

    The neck angle is ``phi = beta - pi + theta`` (2.39).

    Parameters
    ----------
    beta : float
        The camera tilt, rad.
    phi : float
        The neck joint angle, rad.
    """

    beta: float
    phi: float


@v.returns_finite
def tilt_from_neck(alpha: float, gamma: float, H: float, l1: float, l2: float, theta: float,
                   rho: float, *, bracket: tuple[float, float] = (-HALF_PI, HALF_PI),
                   samples: int = 721) -> NeckSolution:
    """Tilt and neck angle of the Aibo from a ball, the root of (2.40) (:func:`neck_residual`).

    The neck joint's sensor drops out: the camera height is expressed through the tilt by
    (2.38)/(2.39). The residual is sampled at ``samples`` tilts of ``bracket``; every sign change
    is refined by Brent's method and verified. Roots at which the camera would not be above the
    ground (``h <= 0``) are discarded. One root is returned; several raise
    :class:`AmbiguousRootError` (narrow the bracket).

    Parameters
    ----------
    alpha, gamma, rho : float
        The ball measurement and radius as in :func:`tilt_from_ball` (rad, rad, mm).
    H, l1, l2, theta : float
        The neck geometry of (2.38) (neck joint height > 0 and link lengths >= 0 in mm, the
        angle between the links in rad).
    bracket : tuple of float, optional
        Admissible tilts (default [-pi/2, pi/2], the range of fig. 2.11; within [-pi, pi]),
        ``bracket[0] < bracket[1]``.
    samples : int, optional
        Number of sample tilts (>= 10, at most :data:`MAX_GRID`; default 721).

    Returns
    -------
    solution : NeckSolution
        ``NeckSolution(beta, phi)``: the tilt and the neck angle, rad.

    Raises
    ------
    ValueError
        For bad arguments.
    NoRootError
        No root in the bracket.
    AmbiguousRootError
        Several roots in the bracket.
    """
    a, g, HH, a1, a2, th, r = _neck_args(alpha, gamma, H, l1, l2, theta, rho)
    b0, b1 = v.pair("bracket", bracket, "a pair (lo, hi) of tilts")
    lo = v.in_range("bracket[0]", b0, -math.pi, math.pi)
    hi = v.in_range("bracket[1]", b1, -math.pi, math.pi)
    if not lo < hi:
        raise ValueError(f"bracket must satisfy bracket[0] < bracket[1], got {bracket!r}")
    samples = v.integer("samples", samples, minimum=10, maximum=MAX_GRID)

    def fun(b: float) -> float:
        return float(neck_residual(b, a, g, HH, a1, a2, th, r))

    grid = np.linspace(lo, hi, samples)
    res = np.asarray(neck_residual(grid, a, g, HH, a1, a2, th, r))   # finite, or a ValueError
    roots: list[float] = []
    for i in range(len(grid) - 1):
        if res[i] == 0.0:
            roots.append(float(grid[i]))
        elif np.sign(res[i]) != np.sign(res[i + 1]) and res[i + 1] != 0.0:
            roots.append(find_root(fun, bracket=(float(grid[i]), float(grid[i + 1]))))
    if res[-1] == 0.0:
        roots.append(float(grid[-1]))
    roots = [b for b in roots if abs(fun(b)) < 1e-9
             and float(aibo_camera_height(th + b - math.pi, HH, a1, a2, th)) > 0.0]
    if not roots:
        raise NoRootError(f"(2.40) has no root for tilts in [{lo!r}, {hi!r}]")
    if len(roots) > 1:
        raise AmbiguousRootError(f"(2.40) has {len(roots)} roots in [{lo!r}, {hi!r}]: {roots!r}; "
                                 "narrow the bracket", roots)
    best = roots[0]
    return NeckSolution(beta=best, phi=best - math.pi + th)
