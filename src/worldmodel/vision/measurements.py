r"""From detections to the quantities the methods of §2.2 take: angles and distances.

:mod:`worldmodel.vision.detection` finds the reference objects in an image, in pixels; this
module turns what it found into the inputs of :mod:`worldmodel.vision.reference`:

* :func:`ball_measurement` (and :func:`ball_from_pixels` for a circle fitted to the ball,
  :func:`tilt_from_ball_pixels` for the tilt from it) inverts the projection of a sphere (the
  silhouette of a ball off the optical axis is an ellipse, elongated along the line to the
  principal point) into the angular radius :math:`\alpha` of (2.17) and the centre's elevation
  :math:`\gamma` of (2.18); :func:`size_distance` and :func:`bearing_distance` are the two
  distances of §2.4.2 (by the ball's size, (2.17); by the direction to a point on the ground,
  (2.12)-(2.14));
* :func:`post_angles` gives the angles to a goal post's top and foot, and
  :func:`horizon_from_posts` marks the horizon on two posts by the intercept theorem (2.28)
  and reads off tilt and roll (§2.2.4).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.vision.camera import Camera, CameraIntrinsics
from worldmodel.vision.detection import BallDetection, PostDetection
from worldmodel.vision.reference import (
    BallObservation, distance_from_angular_radius, tilt_from_ball, horizon_point_on_post, roll_from_horizon_points,
)

__all__ = [
    "ball_measurement", "ball_from_pixels", "tilt_from_ball_pixels", "size_distance", "bearing_distance", "post_angles", "HorizonEstimate",
    "horizon_from_posts",
]

Array = NDArray[np.float64]


def ball_measurement(intrinsics: CameraIntrinsics, detection: BallDetection) -> BallObservation:
    r"""The angular radius :math:`\alpha` and the centre direction of a detected ball.

    A sphere seen at the angle :math:`\psi` from the optical axis, with angular radius
    :math:`\alpha` ((2.17): :math:`\sin\alpha = \rho/q`), has an elliptic silhouette whose
    major axis lies on the line through the principal point: in normalized image coordinates
    (focal length 1) its ends are at the radial distances :math:`\tan(\psi \mp \alpha)`. So
    with :math:`r_c` the normalized distance of the ellipse's centre from the principal point
    and :math:`a` its half-chord along that line,

    .. math:: \psi = \tfrac12\bigl(\arctan(r_c + a) + \arctan(r_c - a)\bigr),

    .. math:: \alpha = \tfrac12\bigl(\arctan(r_c + a) - \arctan(r_c - a)\bigr).

    The centre's image point is :math:`\tan\psi` along that line; its height above the
    principal point gives :math:`\gamma = \arctan y` (the elevation of (2.18) in the camera's
    x-z plane).

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's pixel geometry (focal lengths and principal point, pixels).
    detection : BallDetection
        The ball found by :func:`~worldmodel.vision.detection.detect_ball`: its fitted
        ellipse's centre, semi-axes (px) and angle (rad).

    Returns
    -------
    BallObservation
        A :class:`~worldmodel.vision.reference.BallObservation` like
        :func:`worldmodel.vision.reference.ball_observation` synthesizes it: ``alpha``
        (angular radius, rad), ``gamma`` (elevation of the centre, rad) and the centre's
        normalized image coordinates ``x`` (right) and ``y`` (up).

    Raises
    ------
    ValueError
        If an argument is not of its type, or the ellipse gives no angular radius in
        (0, pi/2).
    """
    k = v.instance("intrinsics", intrinsics, CameraIntrinsics)
    d = v.instance("detection", detection, BallDetection)
    return _sphere_silhouette(k, d.centre, d.axes, d.angle)


def _sphere_silhouette(k: CameraIntrinsics, centre: ArrayLike, axes: tuple[float, float],
                       angle: float) -> BallObservation:
    """:func:`ball_measurement` on an ellipse given by its pixel centre, semi-axes and the
    angle (rad) of its first axis."""
    X = (float(centre[0]) - k.cx) / k.fx
    Y = (k.cy - float(centre[1])) / k.fy
    rc = math.hypot(X, Y)
    phi = math.atan2(Y, X) if rc > 1e-12 else 0.0
    ep = np.array([k.fx * math.cos(phi), -k.fy * math.sin(phi)])     # pixel direction
    e = ep / np.linalg.norm(ep)
    u1 = np.array([math.cos(angle), math.sin(angle)])
    u2 = np.array([-u1[1], u1[0]])
    half = 1.0 / math.sqrt((e @ u1) ** 2 / axes[0] ** 2 + (e @ u2) ** 2 / axes[1] ** 2)
    a = half / float(np.linalg.norm(ep))
    p, m = math.atan(rc + a), math.atan(rc - a)
    psi, alpha = (p + m) / 2, (p - m) / 2
    if not 0.0 < alpha < math.pi / 2:
        raise ValueError(f"detection gives no angular radius in (0, pi/2): {alpha!r}")
    x, y = math.tan(psi) * math.cos(phi), math.tan(psi) * math.sin(phi)
    return BallObservation(alpha=alpha, gamma=math.atan(y), x=x, y=y)


def ball_from_pixels(intrinsics: CameraIntrinsics, centre: ArrayLike, radius: float
                     ) -> BallObservation:
    r"""The angular radius and centre direction of a ball seen as a circle of pixels.

    The pixel-level entry to the ball method of §2.2.1: a detector that fits a circle to the
    ball (centre and radius in pixels) gives, through :func:`ball_measurement`'s inversion of
    the sphere's projection, the :math:`\alpha` of (2.17) and :math:`\gamma` of (2.18) that
    :func:`~worldmodel.vision.reference.tilt_from_ball` takes. The radius is read as the
    silhouette's half-extent along the line to the principal point (where the ellipse of an
    off-axis ball is longest).

    This is the right route, not ``alpha = arctan(radius / f)`` and ``gamma = arctan(y_c / f)``
    from the circle's centre ``y_c``: the image of a sphere off the optical axis is stretched
    (``tan`` is not linear), so the silhouette's centre is not the image of the ball's centre
    and its pixel radius is not ``f tan(alpha)``. For an Aibo camera at 150 mm with tilt
    0.35 rad and a ball straight ahead at 0.3, 0.6 and 1.5 m, the naive route's tilt errs by
    0.02 deg, 0.38 deg and 0.35 deg (``tests/unit/test_perception.py``): small as the
    stretch is, the arccos of (2.18) magnifies an error in a small angular radius.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's pixel geometry (focal lengths and principal point, pixels).
    centre : array_like, shape (2,)
        The circle's centre ``(u, v)`` in pixels (``u`` right, ``v`` down).
    radius : float
        The circle's radius in pixels, positive.

    Returns
    -------
    BallObservation
        ``alpha`` (angular radius, rad), ``gamma`` (elevation of the centre above the optical
        axis, rad), and the centre's normalized image coordinates ``x`` (right), ``y`` (up).

    Raises
    ------
    ValueError
        If an argument is not finite or out of range, or the circle gives no angular radius
        in (0, pi/2) (a radius too large for the field of view).
    """
    k = v.instance("intrinsics", intrinsics, CameraIntrinsics)
    c = v.finite_array("centre", centre, ndim=(1,), last=2)
    bound = 100.0 * max(k.width, k.height)
    if np.any(np.abs(c) > bound):
        raise ValueError(f"centre must lie within {bound:g} px of the image (100 image sizes), "
                         f"got {v.show(c)}")
    r = v.positive_scalar("radius", radius)
    if not r <= bound:
        raise ValueError(f"radius must be at most {bound:g} px (100 image sizes), got {r!r}")
    return _sphere_silhouette(k, c, (r, r), 0.0)


def tilt_from_ball_pixels(intrinsics: CameraIntrinsics, centre: ArrayLike, radius: float,
                          h: float, rho: float) -> float:
    r"""The camera tilt from a ball seen as a circle of pixels: (2.18) from pixels.

    :func:`ball_from_pixels`, then :func:`~worldmodel.vision.reference.tilt_from_ball` with its
    :math:`\alpha` and :math:`\gamma`. The 2D model of fig. 2.4 is assumed as there: the camera
    is not rolled, and the ball is near the image's central column.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's pixel geometry.
    centre : array_like, shape (2,)
        The ball's circle centre ``(u, v)``, pixels.
    radius : float
        Its radius, pixels, positive.
    h : float
        Camera height above the ground, mm, positive.
    rho : float
        Ball radius, mm, positive.

    Returns
    -------
    float
        The tilt (positive looks down), rad.

    Raises
    ------
    ValueError
        For bad arguments, or if no tilt fits (see :func:`ball_from_pixels` and
        :func:`~worldmodel.vision.reference.tilt_from_ball`).
    """
    obs = ball_from_pixels(intrinsics, centre, radius)
    try:
        return tilt_from_ball(obs.alpha, obs.gamma, h, rho)
    except ValueError as exc:
        raise ValueError(
            f"radius = {radius!r} px (centre = {tuple(np.asarray(centre, float))!r}) gives a "
            f"ball no tilt fits: {exc}"
        ) from exc


@v.returns_finite
def size_distance(alpha: float, h: float, rho: float) -> float:
    r"""The ground distance to a ball from its size (2.17).

    :math:`q = \rho/\sin\alpha` (2.17), and :math:`d = \sqrt{q^2 - (h - \rho)^2}` from the
    point below the optical centre (mm).

    Only the camera height ``h`` (mm) of the camera matrix enters, and it enters weakly.

    Parameters
    ----------
    alpha : float
        Angular radius of the ball, rad, in (0, pi/2).
    h : float
        Camera height above the ground, mm, > 0.
    rho : float
        Ball radius, mm, > 0.

    Returns
    -------
    float
        The ground distance :math:`d` from the point below the optical centre to the ball, mm.

    Raises
    ------
    ValueError
        For bad arguments, or if :math:`q < |h - \rho|` (the ball would be nearer than its
        height difference).
    """
    hh = v.positive_scalar("h", h)
    r = v.positive_scalar("rho", rho)
    a = v.in_range("alpha", alpha, 0.0, math.pi / 2, closed=False)
    q = distance_from_angular_radius(a, r)
    dz = hh - r
    if q < abs(dz):
        raise ValueError(f"alpha = {a!r} is too large for h = {hh!r}, rho = {r!r}: the distance "
                         f"q = {q!r} is below the height difference {abs(dz)!r}")
    return math.sqrt(q * q - dz * dz)


def bearing_distance(camera: Camera, pixel: ArrayLike, height: float = 0.0) -> float:
    """The bearing-based distance to a point seen at a pixel, (2.12)-(2.14).

    Where the ray of ``pixel`` meets the horizontal plane at ``height`` mm (0: the ground,
    (2.12)-(2.14); a ball's radius for its centre), as the ground distance from the robot's
    origin (mm).

    Parameters
    ----------
    camera : Camera
        The camera (intrinsics and pose) that saw the pixel.
    pixel : array_like, shape (2,)
        The pixel ``(u, v)``, finite.
    height : float, optional
        Height of the horizontal plane above the ground, mm, in [0, 1e4] and below the camera's
        height; 0 (the ground) by default.

    Returns
    -------
    float
        The horizontal distance from the robot's origin to where the ray meets the plane, mm.

    Raises
    ------
    ValueError
        For bad arguments, or if ``height`` is not below the camera.
    HorizonError
        If the pixel's ray does not descend to that plane (on or above the horizon line).
    """
    cam = v.instance("camera", camera, Camera, "a worldmodel Camera")
    px = v.finite_array("pixel", pixel, shape=(2,))
    z = v.in_range("height", height, 0.0, 1e4)
    if not z < cam.pose.height:
        raise ValueError(f"height must be below the camera ({cam.pose.height!r} mm), got {z!r}")
    g = cam.with_pose(height=cam.pose.height - z).ground_point(px)
    return float(math.hypot(g[0], g[1]))


def post_angles(intrinsics: CameraIntrinsics, post: PostDetection) -> tuple[float, float]:
    r"""The angles :math:`(\gamma, \delta)` of §2.2.3 (fig. 2.8) for a detected post.

    From the image centre up to its top, :math:`\gamma = \arctan\frac{c_y - v_{top}}{f_y}`, and
    down to its foot, :math:`\delta = \arctan\frac{v_{foot} - c_y}{f_y}` -- the 2D model (an
    unrolled camera, the post near the central column), for
    :func:`worldmodel.vision.reference.tilt_intercept` and
    :func:`worldmodel.vision.reference.tilt_implicit`.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's pixel geometry (focal length ``fy`` and principal point ``cy``, pixels).
    post : PostDetection
        The post found by :func:`~worldmodel.vision.detection.detect_posts`.

    Returns
    -------
    gamma : float
        Angle from the image centre up to the post's top, rad.
    delta : float
        Angle from the image centre down to the post's foot, rad.

    Raises
    ------
    ValueError
        If an argument is not of its type.
    """
    k = v.instance("intrinsics", intrinsics, CameraIntrinsics)
    p = v.instance("post", post, PostDetection)
    return (math.atan((k.cy - p.top[1]) / k.fy), math.atan((p.foot[1] - k.cy) / k.fy))


class HorizonEstimate(NamedTuple):
    """What :func:`horizon_from_posts` reads off the goal.

    ``tilt`` and ``roll`` (rad) and the horizon's marks on the posts (px, ``(n, 2)``).

    Parameters
    ----------
    tilt : float
        Camera tilt, rad (positive looks down).
    roll : float
        Camera roll, rad.
    points : numpy.ndarray, shape (n, 2)
        The horizon's marks on the posts, pixels ``(u, v)``.
    """

    tilt: float
    roll: float
    points: Array


def horizon_from_posts(intrinsics: CameraIntrinsics, posts, h: float, H: float, *,
                       roll: float = 0.0) -> HorizonEstimate:
    r"""Tilt and roll from the horizon marked on goal posts (§2.2.3, §2.2.4).

    On each post the horizon lies at the fraction :math:`h/h_R` of its image from the foot
    (the intercept theorem (2.28), :func:`worldmodel.vision.reference.horizon_point_on_post`).
    Two posts give the horizon line, whose slope is the roll
    (:func:`worldmodel.vision.reference.roll_from_horizon_points`); a single post leaves the
    roll at ``roll``. The tilt follows from the horizon's distance to the principal point: in
    normalized coordinates :math:`X = (u - c_x)/f_x`, :math:`Z = (c_y - v)/f_y` the horizon of
    a camera with tilt :math:`\beta` and roll :math:`\theta` is
    :math:`-X\sin\theta + Z\cos\theta = \tan\beta`, averaged over the marks.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The camera's pixel geometry (focal lengths and principal point, pixels).
    posts : sequence of PostDetection
        One or more :class:`PostDetection` (the two leftmost are used).
    h, H : float
        Camera height and post height :math:`h_R` (mm, ``H > h``).
    roll : float, optional
        The roll assumed for a single post, rad, in [-pi/2, pi/2]; 0 by default. Two posts
        (the right one to the right of the left one's mark) replace it by the measured roll.

    Returns
    -------
    HorizonEstimate
        ``tilt`` (rad), ``roll`` (rad) and the horizon's marks ``points`` (px, ``(n, 2)``,
        ``n`` = 1 or 2).

    Raises
    ------
    ValueError
        If ``posts`` is empty or holds something other than a :class:`PostDetection`, or an
        argument is out of range (``h`` > 0, ``H > h``, ``roll``).
    """
    k = v.instance("intrinsics", intrinsics, CameraIntrinsics)
    items = v.sequence("posts", posts, "a sequence of PostDetection")
    if not items:
        raise ValueError("posts must hold at least one PostDetection, got none")
    for i, p in enumerate(items):
        v.instance(f"posts[{i}]", p, PostDetection)
    items = sorted(items, key=lambda p: p.foot[0])[:2]
    th = v.in_range("roll", roll, -math.pi / 2, math.pi / 2)
    marks = np.array([horizon_point_on_post(p.top, p.foot, h, H) for p in items])
    if len(marks) == 2 and marks[1, 0] > marks[0, 0]:
        th = roll_from_horizon_points(marks[0], marks[1], k.fx, k.fy)
    X = (marks[:, 0] - k.cx) / k.fx
    Z = (k.cy - marks[:, 1]) / k.fy
    tilt = math.atan(float(np.mean(-X * math.sin(th) + Z * math.cos(th))))
    return HorizonEstimate(tilt, th, marks)
