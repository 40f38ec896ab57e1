"""The pinhole camera of thesis §2.1: projection, pixel rays, ground points, the horizon.

Frames (see the book's *Notation and conventions*):

* robot frame: x forward, y left, z up; the ground is the plane z = 0 (§2.1.2);
* camera frame: x along the optical axis, y left, z up for an unrotated camera (fig. 2.2);
* pixel coordinates ``(u, v)``: ``u`` grows to the right (columns), ``v`` downwards (rows),
  the image spans ``[0, width] x [0, height]`` and the principal point is ``(cx, cy)`` --
  the convention of every image library, OpenCV included.

The camera's orientation is given by three angles with a physical meaning:

* ``tilt`` -- rotation about the camera's y axis; **positive tilts the optical axis down**,
  the "Neigungswinkel" beta of §2.2;
* ``roll`` -- rotation about the optical axis, right-handed (positive turns the camera's y
  axis towards its z axis);
* ``pan``  -- rotation about the robot's z axis, positive to the left.

The camera-to-robot rotation is ``Rz(pan) @ Ry_rh(tilt) @ Rx(roll)``; its transpose, the
robot-to-camera rotation, is exactly the thesis' ``R(alpha, beta, gamma)`` of (2.3) with
``alpha = -roll``, ``beta = tilt`` and ``gamma = -pan`` (with ``Ry`` as printed in (2.5)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.exceptions import BehindCameraError, HorizonError
from worldmodel.core.field import MAX_FIELD_SIZE
from worldmodel.core.geometry import (
    camera_transform, rot_x, rot_y_righthanded, rot_z, rotation_xyz,
)

__all__ = [
    "CameraIntrinsics", "CameraPose", "Camera",
    "pinhole_project", "pixel_to_camera", "pixel_to_camera_printed", "ground_intersection",
    "horizon_plane", "MAX_PIXELS", "MIN_FOCAL_PIXELS", "MAX_FOCAL_PIXELS",
]

Array = NDArray[np.float64]

#: The largest image side, in pixels, of :class:`CameraIntrinsics` (a gigapixel row).
MAX_PIXELS = 1 << 30

#: The range of the focal lengths ``fx``, ``fy`` of :class:`CameraIntrinsics`, in pixels:
#: [1e-3, 1e9]. A 170 degree fisheye of 640 px has ``fx`` = 28, a 0.1 degree telescope of
#: 4000 px ``fx`` = 2.3e6; the bounds keep ``1/fx`` and ``fx`` times any pixel offset or ray
#: slope the renderer and the ground projection meet far from floating-point overflow.
MIN_FOCAL_PIXELS = 1e-3
MAX_FOCAL_PIXELS = 1e9


#: Rays whose downward z component is smaller than this (relative to the ray length) count
#: as lying in the horizon plane: they meet the ground, if at all, farther than ~1e10 camera
#: heights away.
HORIZON_EPS = 1e-10


# --------------------------------------------------------------------------- formulas


def pinhole_project(point_camera: ArrayLike, f: float) -> Array:
    r"""Central projection of thesis (2.1): :math:`p_I = \frac{f}{x}(x, y, z)`.

    Parameters
    ----------
    point_camera : array_like, shape (3,) or (n, 3)
        Points in camera coordinates (finite), each in front of the camera (``x > 0``).
    f : float
        Focal length, > 0, in the unit of the result.

    Returns
    -------
    p_image : numpy.ndarray, shape (3,) or (n, 3)
        The image-plane points ``(f, f y/x, f z/x)``, same shape as the input.

    Raises
    ------
    ValueError
        If ``point_camera`` is not a finite array of shape ``(3,)`` or ``(n, 3)``, ``f`` is not
        > 0, or the result overflows.
    BehindCameraError
        If a point has ``x <= 0``.
    """
    p = v.finite_array("point_camera", point_camera, ndim=(1, 2), last=3)
    ff = v.positive_scalar("f", f)
    x = p[..., 0]
    if np.any(x <= 0):
        raise BehindCameraError(
            f"point_camera must lie in front of the camera (x > 0), got x = {v.show(x)}"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        out = ff / x[..., None] * p
    return v.finite_result(out, "the projection (2.1)", point_camera=p, f=ff)


def pixel_to_camera(u: ArrayLike, vv: ArrayLike, f: float, cx: float, cy: float,
                    dx: float, dy: float) -> Array:
    r"""A pixel in camera coordinates, thesis (2.10) corrected for a left-pointing camera y axis.

    .. math:: \tilde p = \bigl(f,\ (c_x - x)\,\delta_x,\ (c_y - y)\,\delta_y\bigr)

    The thesis prints :math:`(x - c_x)\delta_x` as the second component
    (:func:`pixel_to_camera_printed`); with pixel columns growing to the right and the camera's
    y axis pointing left, that mirrors the image (see the errata page).

    Parameters
    ----------
    u, vv : array_like
        Pixel column(s) and row(s), finite, in pixels; broadcast against each other (``vv`` is
        named ``v`` in error messages).
    f : float
        Focal length, > 0.
    cx, cy : float
        The principal point in pixels (finite).
    dx, dy : float
        The width and height of a pixel, > 0, in the unit of ``f``.

    Returns
    -------
    p_tilde : numpy.ndarray, shape (..., 3)
        The camera points :math:`(f, (c_x - u)\delta_x, (c_y - v)\delta_y)` in the unit of ``f``;
        the leading shape is the broadcast shape of ``u`` and ``vv``.

    Raises
    ------
    ValueError
        If an argument is not finite, ``f``, ``dx`` or ``dy`` is not > 0, ``u`` and ``vv`` do not
        broadcast, or the result overflows.
    """
    uu = v.finite_array("u", u)
    rr = v.finite_array("v", vv)
    ff = v.positive_scalar("f", f)
    ddx = v.positive_scalar("dx", dx)
    ddy = v.positive_scalar("dy", dy)
    ccx, ccy = v.finite_scalar("cx", cx), v.finite_scalar("cy", cy)
    uu, rr = v.broadcast(u=uu, v=rr)
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.stack([np.full(uu.shape, ff), (ccx - uu) * ddx, (ccy - rr) * ddy], axis=-1)
    return v.finite_result(out, "the camera point (2.10)", u=uu, v=rr, f=ff, cx=ccx, cy=ccy,
                           dx=ddx, dy=ddy)


def pixel_to_camera_printed(u: ArrayLike, vv: ArrayLike, f: float, cx: float, cy: float,
                            dx: float, dy: float) -> Array:
    r"""Thesis (2.10) exactly as printed -- for the errata page.

    The printed camera point is :math:`(f, (x - c_x)\delta_x, (c_y - y)\delta_y)`: that of
    :func:`pixel_to_camera` with the second component negated.

    Parameters
    ----------
    u, vv : array_like
        Pixel column(s) and row(s), finite, in pixels; broadcast against each other.
    f : float
        Focal length, > 0.
    cx, cy : float
        The principal point in pixels (finite).
    dx, dy : float
        The width and height of a pixel, > 0, in the unit of ``f``.

    Returns
    -------
    p_tilde : numpy.ndarray, shape (..., 3)
        The camera points as printed, in the unit of ``f``.

    Raises
    ------
    ValueError
        For bad arguments, as :func:`pixel_to_camera`.
    """
    p = pixel_to_camera(u, vv, f, cx, cy, dx, dy)
    p[..., 1] *= -1.0
    return p


def ground_intersection(omega: ArrayLike, rotation: ArrayLike, p_tilde: ArrayLike) -> Array:
    r"""Where the viewing ray of a camera point meets the ground, thesis (2.12)-(2.14).

    With :math:`P = R\tilde p + \omega` (2.11), the ray :math:`\omega + t(P - \omega)` meets
    :math:`z = 0` at :math:`t = -\omega_z/(P_z - \omega_z)` (2.13), so

    .. math:: \tilde P = \omega - \frac{\omega_z}{P_z - \omega_z}\, R\,\tilde p .  \quad (2.14)

    Parameters
    ----------
    omega : array_like, shape (3,)
        Camera position (optical centre) in robot coordinates, mm; ``omega[2] > 0``.
    rotation : array_like, shape (3, 3)
        Camera-to-robot rotation ``R`` (orthonormal, determinant +1).
    p_tilde : array_like, shape (3,) or (n, 3)
        Point(s) in camera coordinates, e.g. from :func:`pixel_to_camera`; non-zero.

    Returns
    -------
    ground : numpy.ndarray, shape (3,) or (n, 3)
        The ground point(s) :math:`\tilde P` in robot coordinates (the unit of ``omega``, mm),
        with ``z = 0`` exactly; same shape as ``p_tilde``.

    Raises
    ------
    ValueError
        If ``omega`` is not a finite 3-vector with ``omega[2] > 0``, ``rotation`` is not a
        rotation, ``p_tilde`` is not finite or is zero, or the result overflows.
    HorizonError
        If a ray does not point below the horizon plane (``(R p~)_z >= 0``): such a pixel lies on
        or above the horizon line and has no ground point.
    """
    w = v.finite_array("omega", omega, ndim=(1,), last=3)
    if w[2] <= 0:
        raise ValueError(f"omega[2] (camera height) must be > 0, got {w[2]!r}")
    r = v.rotation_matrix("rotation", rotation)
    p = v.finite_array("p_tilde", p_tilde, ndim=(1, 2), last=3)
    # a ray's direction is all that matters: scale each p~ to its largest component, so that
    # neither a huge nor a tiny (subnormal) p~ overflows or underflows below
    scale = np.max(np.abs(p), axis=-1, keepdims=True)
    if np.any(scale == 0):
        raise ValueError("p_tilde must be non-zero")
    d = (p / scale) @ r.T                         # R p~ = P - omega, up to a positive factor
    dz = d[..., 2]
    length = np.linalg.norm(d, axis=-1)
    bad = dz >= -HORIZON_EPS * length
    if np.any(bad):
        n, share = int(np.count_nonzero(bad)), np.round(dz[bad] / length[bad], 4) + 0.0
        rays = "the ray lies" if n == 1 else f"{n} rays lie"
        shown = f"{float(share[0]):.4g}" if n == 1 else v.show(share)
        raise HorizonError(
            f"{rays} on or above the horizon ((R p~)_z = {shown} of the ray's length, "
            f"not below -{HORIZON_EPS:g}): no ground point"
        )
    with np.errstate(over="ignore", invalid="ignore"):
        t = -w[2] / dz
        out = w + t[..., None] * d
    out[..., 2] = 0.0                              # exactly on the ground, no rounding residue
    return v.finite_result(out, "the ground point (2.14)", omega=w, rotation=r,
                           p_tilde=p)


def horizon_plane(origin: ArrayLike) -> tuple[Array, Array, Array]:
    """The horizon plane of thesis (2.2): :math:`H: O + t(1,0,0) + s(0,1,0)`.

    Returns ``(O, (1, 0, 0), (0, 1, 0))`` -- a point and the two spanning directions of the
    plane through the optical centre parallel to the ground.

    Parameters
    ----------
    origin : array_like, shape (3,)
        The optical centre :math:`O` in robot coordinates, mm (finite).

    Returns
    -------
    point : numpy.ndarray, shape (3,)
        A copy of ``origin``.
    e1, e2 : numpy.ndarray, shape (3,)
        The spanning directions ``(1, 0, 0)`` and ``(0, 1, 0)``.

    Raises
    ------
    ValueError
        If ``origin`` is not a finite array of shape ``(3,)``.
    """
    o = v.finite_array("origin", origin, ndim=(1,), last=3)
    return o.copy(), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])


# --------------------------------------------------------------------------- the camera


def _below_horizon(d: Array) -> NDArray[np.bool_]:
    """Whether rays ``d`` (robot frame, ``(..., 3)``, finite) point below the horizon plane by
    more than ``HORIZON_EPS`` of their length; each ray is scaled to its largest component
    first, so that the length of a huge ray does not overflow."""
    scale = np.max(np.abs(d), axis=-1, keepdims=True)
    u = d / np.where(scale > 0, scale, 1.0)
    return u[..., 2] < -HORIZON_EPS * np.linalg.norm(u, axis=-1)


def _focal(name: str, value: object) -> float:
    """A focal length in pixels, in [MIN_FOCAL_PIXELS, MAX_FOCAL_PIXELS]."""
    f = v.positive_scalar(name, value)
    if not MIN_FOCAL_PIXELS <= f <= MAX_FOCAL_PIXELS:
        raise ValueError(f"{name} must lie in [{MIN_FOCAL_PIXELS:g}, {MAX_FOCAL_PIXELS:g}] px "
                         f"(MIN_FOCAL_PIXELS, MAX_FOCAL_PIXELS), got {f!r}")
    return f


@dataclass(frozen=True)
class CameraIntrinsics:
    """Internal camera parameters in pixels.

    ``fx``, ``fy`` are the focal length divided by the pixel width and height
    (``f/dx``, ``f/dy`` in (2.10)); ``(cx, cy)`` is the principal point.

    Parameters
    ----------
    width, height : int
        Image size in pixels, in [1, ``MAX_PIXELS``] (2**30).
    fx, fy : float
        Focal length in pixel widths and pixel heights, in [``MIN_FOCAL_PIXELS``,
        ``MAX_FOCAL_PIXELS``] (1e-3 to 1e9).
    cx, cy : float
        The principal point in pixels, within ``MAX_PIXELS`` of the image (``|cx| <=
        2 MAX_PIXELS``).

    Raises
    ------
    ValueError
        If a field is out of range or not finite (the message names it and its range).
    """

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        for name in ("width", "height"):
            object.__setattr__(self, name, v.integer(name, getattr(self, name), minimum=1,
                                                     maximum=MAX_PIXELS))
        for name in ("fx", "fy"):
            object.__setattr__(self, name, _focal(name, getattr(self, name)))
        for name in ("cx", "cy"):
            object.__setattr__(self, name, v.in_range(name, getattr(self, name),
                                                      -2.0 * MAX_PIXELS, 2.0 * MAX_PIXELS))

    @classmethod
    def from_fov(cls, width: int, height: int, fov_h: float, fov_v: float) -> "CameraIntrinsics":
        r"""Intrinsics from a resolution and the full opening angles (radians, in (0, pi)).

        The image spans ``[0, width]``; the opening angle is measured edge to edge, so
        :math:`f_x = \frac{w/2}{\tan(\mathrm{fov}_h/2)}`, likewise :math:`f_y`, and the principal
        point is the image centre ``(width/2, height/2)``.

        Parameters
        ----------
        width, height : int
            Image size in pixels, in [1, ``MAX_PIXELS``].
        fov_h, fov_v : float
            Horizontal and vertical opening angles, rad, in (0, pi).

        Returns
        -------
        intrinsics : CameraIntrinsics
            The intrinsics with ``fx``, ``fy`` from the opening angles and the principal point at
            the image centre.

        Raises
        ------
        ValueError
            For arguments out of range, or an opening angle so small (or so close to pi) that the
            focal length lies outside [``MIN_FOCAL_PIXELS``, ``MAX_FOCAL_PIXELS``].
        """
        w = v.integer("width", width, minimum=1, maximum=MAX_PIXELS)
        h = v.integer("height", height, minimum=1, maximum=MAX_PIXELS)
        fh = v.in_range("fov_h", fov_h, 0.0, math.pi, closed=False)
        fv = v.in_range("fov_v", fov_v, 0.0, math.pi, closed=False)
        # tan(fov/2) of a subnormal angle rounds to 0, a focal length of inf: refuse by name
        for name, fov, size in (("fov_h", fh, w), ("fov_v", fv, h)):
            t = math.tan(fov / 2)
            f = (size / 2) / t if t > 0 else math.inf
            if not MIN_FOCAL_PIXELS <= f <= MAX_FOCAL_PIXELS:
                raise ValueError(f"{name} = {fov!r} is too {'small' if f > 1 else 'large'}: the "
                                 f"focal length ({size}/2)/tan({name}/2) = {f:g} px lies outside "
                                 f"[MIN_FOCAL_PIXELS, MAX_FOCAL_PIXELS] = [{MIN_FOCAL_PIXELS:g}, "
                                 f"{MAX_FOCAL_PIXELS:g}]")
        return cls(w, h, (w / 2) / math.tan(fh / 2), (h / 2) / math.tan(fv / 2), w / 2, h / 2)

    @property
    def fov_h(self) -> float:
        """Horizontal opening angle (radians), recomputed from ``fx``."""
        return 2 * math.atan((self.width / 2) / self.fx)

    @property
    def fov_v(self) -> float:
        """Vertical opening angle (radians), recomputed from ``fy``."""
        return 2 * math.atan((self.height / 2) / self.fy)

    def matrix(self) -> Array:
        """The 3x3 calibration matrix ``K`` in OpenCV's convention.

        Returns
        -------
        K : numpy.ndarray, shape (3, 3)
            ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``, pixels.
        """
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class CameraPose:
    """Where the camera sits on the robot: optical centre and orientation (see module docs).

    Parameters
    ----------
    height : float
        Height of the optical centre above the ground (mm), in (0, ``MAX_FIELD_SIZE``]
        (1e6 mm, :data:`worldmodel.core.field.MAX_FIELD_SIZE`: a robot's camera sits below 1 m;
        the bound keeps the ground points and the rendered pixels finite).
    tilt, roll, pan : float, optional
        Orientation angles in radians (default 0); ``tilt`` > 0 looks down. ``|tilt| < pi/2``;
        ``roll`` and ``pan`` in [-pi, pi].
    x, y : float, optional
        Horizontal offset of the optical centre in the robot frame (mm, in
        [-``MAX_FIELD_SIZE``, ``MAX_FIELD_SIZE``]; default 0).

    Raises
    ------
    ValueError
        If a field is out of range or not finite.
    """

    height: float
    tilt: float = 0.0
    roll: float = 0.0
    pan: float = 0.0
    x: float = 0.0
    y: float = 0.0

    def __post_init__(self) -> None:
        height = v.positive_scalar("height", self.height)
        if height > MAX_FIELD_SIZE:
            raise ValueError(f"height must lie in (0, {MAX_FIELD_SIZE:g}] mm "
                             f"(MAX_FIELD_SIZE), got {height!r}")
        object.__setattr__(self, "height", height)
        object.__setattr__(self, "tilt", v.in_range("tilt", self.tilt, -math.pi / 2, math.pi / 2,
                                                    closed=False))
        object.__setattr__(self, "roll", v.in_range("roll", self.roll, -math.pi, math.pi))
        object.__setattr__(self, "pan", v.in_range("pan", self.pan, -math.pi, math.pi))
        for name in ("x", "y"):
            object.__setattr__(self, name, v.in_range(name, getattr(self, name),
                                                      -MAX_FIELD_SIZE, MAX_FIELD_SIZE))

    @property
    def omega(self) -> Array:
        """The translation vector omega of (2.7)/(2.11): the optical centre in robot coordinates."""
        return np.array([self.x, self.y, self.height])

    def rotation_camera_to_robot(self) -> Array:
        """``R`` of (2.11): camera coordinates -> robot directions.

        ``R = Rz(pan) Ry_rh(tilt) Rx(roll)``.

        Returns
        -------
        R : numpy.ndarray, shape (3, 3)
            The camera-to-robot rotation.
        """
        return rot_z(self.pan) @ rot_y_righthanded(self.tilt) @ rot_x(self.roll)

    def rotation_robot_to_camera(self) -> Array:
        """The transpose; equals the thesis' ``R(-roll, tilt, -pan)`` of (2.3).

        Returns
        -------
        R_T : numpy.ndarray, shape (3, 3)
            The robot-to-camera rotation.
        """
        return rotation_xyz(-self.roll, self.tilt, -self.pan)


@dataclass(frozen=True)
class Camera:
    """A pinhole camera on a robot: intrinsics plus pose (thesis §2.1).

    All methods take and return numpy arrays and accept a single point or a stack of points.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        The internal camera parameters.
    pose : CameraPose
        Where the camera sits on the robot.

    Raises
    ------
    ValueError
        If ``intrinsics`` is not a :class:`CameraIntrinsics` or ``pose`` not a
        :class:`CameraPose`.
    """

    intrinsics: CameraIntrinsics
    pose: CameraPose
    _r: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        v.instance("intrinsics", self.intrinsics, CameraIntrinsics, "CameraIntrinsics")
        v.instance("pose", self.pose, CameraPose, "CameraPose")
        object.__setattr__(self, "_r", self.pose.rotation_camera_to_robot())

    # -- frames ------------------------------------------------------------------------
    @property
    def rotation(self) -> Array:
        """Camera-to-robot rotation ``R`` of (2.11)."""
        return self._r.copy()

    def transform(self) -> Array:
        """Robot-to-camera homogeneous matrix ``M`` (the corrected (2.7)).

        See :func:`camera_transform`.

        Returns
        -------
        M : numpy.ndarray, shape (4, 4)
            Maps homogeneous robot coordinates to camera coordinates, mm.
        """
        return camera_transform(self._r, self.pose.omega)

    def to_camera(self, points_robot: ArrayLike) -> Array:
        """Robot coordinates -> camera coordinates, (2.8): ``R^T (x - omega)``.

        Parameters
        ----------
        points_robot : array_like, shape (3,) or (n, 3)
            Points in robot coordinates, mm (finite).

        Returns
        -------
        points_camera : numpy.ndarray, shape (3,) or (n, 3)
            The points in camera coordinates, mm.

        Raises
        ------
        ValueError
            If ``points_robot`` is not a finite array of shape ``(3,)`` or ``(n, 3)``, or the result
            overflows.
        """
        p = v.finite_array("points_robot", points_robot, ndim=(1, 2), last=3)
        with np.errstate(over="ignore", invalid="ignore"):
            out = (p - self.pose.omega) @ self._r
        return v.finite_result(out, "the camera coordinates (2.8)", points_robot=p)

    def to_robot(self, points_camera: ArrayLike) -> Array:
        """Camera coordinates -> robot coordinates, (2.11): ``R p~ + omega``.

        Parameters
        ----------
        points_camera : array_like, shape (3,) or (n, 3)
            Points in camera coordinates, mm (finite).

        Returns
        -------
        points_robot : numpy.ndarray, shape (3,) or (n, 3)
            The points in robot coordinates, mm.

        Raises
        ------
        ValueError
            If ``points_camera`` is not a finite array of shape ``(3,)`` or ``(n, 3)``, or the
            result overflows.
        """
        p = v.finite_array("points_camera", points_camera, ndim=(1, 2), last=3)
        with np.errstate(over="ignore", invalid="ignore"):
            out = p @ self._r.T + self.pose.omega
        return v.finite_result(out, "the robot coordinates (2.11)", points_camera=p)

    # -- projection --------------------------------------------------------------------
    def project(self, points_robot: ArrayLike) -> Array:
        """Pixel coordinates ``(u, v)`` of robot-frame points, (2.8) then (2.1) then pixels.

        Parameters
        ----------
        points_robot : array_like, shape (3,) or (n, 3)
            Points in robot coordinates, mm (finite).

        Returns
        -------
        pixels : numpy.ndarray, shape (2,) or (n, 2)
            Pixel coordinates ``(u, v)``; not restricted to the image (see :meth:`in_image`).

        Raises
        ------
        ValueError
            If ``points_robot`` is not a finite array of shape ``(3,)`` or ``(n, 3)``, or the result
            overflows.
        BehindCameraError
            If a point is not in front of the camera.
        """
        pc = self.to_camera(points_robot)
        x = pc[..., 0]
        if np.any(x <= 0):
            raise BehindCameraError(
                f"points_robot must lie in front of the camera, got camera x = {v.show(x)}"
            )
        k = self.intrinsics
        with np.errstate(over="ignore", invalid="ignore"):
            u = k.cx - k.fx * pc[..., 1] / x
            w = k.cy - k.fy * pc[..., 2] / x
            out = np.stack([u, w], axis=-1)
            if not np.all(np.isfinite(out)):      # f y overflows where y / x does not
                out = np.stack([k.cx - k.fx * (pc[..., 1] / x), k.cy - k.fy * (pc[..., 2] / x)],
                               axis=-1)
        return v.finite_result(out, "the pixel coordinates", points_robot=points_robot)

    def in_image(self, pixels: ArrayLike) -> NDArray[np.bool_]:
        """Whether pixels lie inside ``[0, width] x [0, height]``.

        Parameters
        ----------
        pixels : array_like, shape (2,) or (n, 2)
            Pixel coordinates ``(u, v)`` (finite).

        Returns
        -------
        inside : bool or numpy.ndarray of bool, shape (n,)
            True for the pixels inside the image, edges included (a numpy bool for a single pixel).

        Raises
        ------
        ValueError
            If ``pixels`` is not a finite array of shape ``(2,)`` or ``(n, 2)``.
        """
        p = v.finite_array("pixels", pixels, ndim=(1, 2), last=2)
        k = self.intrinsics
        return (p[..., 0] >= 0) & (p[..., 0] <= k.width) & (p[..., 1] >= 0) & (p[..., 1] <= k.height)

    def pixel_to_camera(self, pixels: ArrayLike) -> Array:
        """Pixels -> camera coordinates on the plane x = 1, (2.10) with f = 1, dx = 1/fx, dy = 1/fy.

        Parameters
        ----------
        pixels : array_like, shape (2,) or (n, 2)
            Pixel coordinates ``(u, v)`` (finite).

        Returns
        -------
        p_tilde : numpy.ndarray, shape (3,) or (n, 3)
            The camera points ``(1, (cx - u)/fx, (cy - v)/fy)``.

        Raises
        ------
        ValueError
            If ``pixels`` is not a finite array of shape ``(2,)`` or ``(n, 2)``, or the result
            overflows.
        """
        p = v.finite_array("pixels", pixels, ndim=(1, 2), last=2)
        k = self.intrinsics
        return pixel_to_camera(p[..., 0], p[..., 1], 1.0, k.cx, k.cy, 1.0 / k.fx, 1.0 / k.fy)

    def pixel_ray(self, pixels: ArrayLike) -> Array:
        """Unit viewing-ray direction(s) in robot coordinates, ``R p~ / |R p~|`` (2.11).

        Parameters
        ----------
        pixels : array_like, shape (2,) or (n, 2)
            Pixel coordinates ``(u, v)`` (finite).

        Returns
        -------
        rays : numpy.ndarray, shape (3,) or (n, 3)
            Unit direction vectors in robot coordinates.

        Raises
        ------
        ValueError
            If ``pixels`` is not a finite array of shape ``(2,)`` or ``(n, 2)``.
        """
        d = self.pixel_to_camera(pixels) @ self._r.T
        with np.errstate(over="ignore", invalid="ignore"):
            n = np.linalg.norm(d, axis=-1, keepdims=True)
            bad = ~np.isfinite(n)
            if np.any(bad):                       # huge pixels: normalise the scaled ray
                big = np.max(np.abs(d), axis=-1, keepdims=True)
                d = np.where(bad, d / big, d)
                n = np.linalg.norm(d, axis=-1, keepdims=True)
            out = d / n
        return v.finite_result(out, "the viewing ray", pixels=pixels)

    def ground_point(self, pixels: ArrayLike) -> Array:
        """The ground point(s) ``(x, y, 0)`` seen at pixel(s), (2.12)-(2.14).

        Parameters
        ----------
        pixels : array_like, shape (2,) or (n, 2)
            Pixel coordinates ``(u, v)`` (finite), all below the horizon line.

        Returns
        -------
        points : numpy.ndarray, shape (3,) or (n, 3)
            The ground points in robot coordinates, mm, with ``z = 0``.

        Raises
        ------
        ValueError
            If ``pixels`` is not a finite array of shape ``(2,)`` or ``(n, 2)``, or the result
            overflows.
        HorizonError
            If a pixel lies on or above the horizon line.
        """
        return ground_intersection(self.pose.omega, self._r, self.pixel_to_camera(pixels))

    def ground_points(self, pixels: ArrayLike) -> tuple[Array, NDArray[np.bool_]]:
        """Ground points of those pixels that have one.

        Parameters
        ----------
        pixels : array_like, shape (n, 2)
            Pixel coordinates ``(u, v)`` (finite).

        Returns
        -------
        points : numpy.ndarray, shape (m, 3)
            ``(M, 3)`` ground points of the pixels below the horizon, in input order, mm.
        below : numpy.ndarray of bool, shape (n,)
            Boolean mask of length ``N``: which pixels had a ground point.

        Raises
        ------
        ValueError
            If ``pixels`` is not a finite array of shape ``(n, 2)``, or a ground point overflows.
        """
        p = v.finite_array("pixels", pixels, ndim=(2,), last=2)
        below = _below_horizon(self.pixel_to_camera(p) @ self._r.T)
        if not np.any(below):
            return np.empty((0, 3)), below
        return self.ground_point(p[below]), below

    # -- horizon -----------------------------------------------------------------------
    def horizon_line(self) -> Array:
        """Coefficients ``(a, b, c)`` of the image's horizon line ``a u + b v + c = 0`` (§2.1.3).

        The horizon line is where the horizon plane (2.2) cuts the image plane: the pixels whose
        ray is horizontal, ``(R p~)_z = 0``. The coefficients are scaled to ``a^2 + b^2 = 1``;
        ``a u + b v + c > 0`` on the side of the sky.

        Returns
        -------
        line : numpy.ndarray, shape (3,)
            The coefficients ``(a, b, c)``, ``c`` in pixels.

        Raises
        ------
        HorizonError
            If the image plane is parallel to the horizon plane (no horizon line).
        """
        k = self.intrinsics
        r0, r1, r2 = self._r[2]                     # z row: (R p~)_z = r0 + r1 (cx-u)/fx + r2 (cy-v)/fy
        a, b = -r1 / k.fx, -r2 / k.fy
        c = r0 + r1 * k.cx / k.fx + r2 * k.cy / k.fy
        n = math.hypot(a, b)
        if n < 1e-15:
            raise HorizonError("the image plane is parallel to the horizon plane: no horizon line")
        return np.array([a, b, c]) / n

    def horizon_segment(self) -> Array | None:
        """The part of the horizon line inside the image, or None.

        Returns
        -------
        segment : numpy.ndarray, shape (2, 2), or None
            The two endpoints ``(u, v)`` (pixels) of the horizon line's part inside the image,
            sorted by ``u``; None if the horizon line misses the image (or only touches it).

        Raises
        ------
        HorizonError
            If the camera has no horizon line (:meth:`horizon_line`).
        """
        a, b, c = self.horizon_line()
        k = self.intrinsics
        pts: list[tuple[float, float]] = []
        if abs(b) > 1e-15:
            for u in (0.0, float(k.width)):
                w = -(a * u + c) / b
                if 0.0 <= w <= k.height:
                    pts.append((u, w))
        if abs(a) > 1e-15:
            for w in (0.0, float(k.height)):
                u = -(b * w + c) / a
                if 0.0 <= u <= k.width:
                    pts.append((u, w))
        uniq: list[tuple[float, float]] = []
        for p in pts:
            if all(math.hypot(p[0] - q[0], p[1] - q[1]) > 1e-9 for q in uniq):
                uniq.append(p)
        if len(uniq) < 2:
            return None
        uniq.sort()
        return np.array([uniq[0], uniq[-1]])

    def is_below_horizon(self, pixels: ArrayLike) -> NDArray[np.bool_]:
        """True for pixels strictly below the horizon line (those with a ground point).

        Parameters
        ----------
        pixels : array_like, shape (2,) or (n, 2)
            Pixel coordinates ``(u, v)`` (finite).

        Returns
        -------
        below : bool or numpy.ndarray of bool, shape (n,)
            True where the pixel's ray points below the horizon plane (a numpy bool for a single
            pixel).

        Raises
        ------
        ValueError
            If ``pixels`` is not a finite array of shape ``(2,)`` or ``(n, 2)``.
        """
        return _below_horizon(self.pixel_to_camera(pixels) @ self._r.T)

    def with_pose(self, **changes: float) -> "Camera":
        """A copy with some pose fields replaced, e.g. ``cam.with_pose(tilt=0.3)``.

        Parameters
        ----------
        **changes : float
            New values of :class:`CameraPose` fields (``height``, ``tilt``, ``roll``, ``pan``,
            ``x``, ``y``), with that class's units and ranges.

        Returns
        -------
        camera : Camera
            A camera with the same intrinsics and the changed pose.

        Raises
        ------
        ValueError
            For an unknown field name or a value :class:`CameraPose` rejects.
        """
        fields = {name: getattr(self.pose, name) for name in ("height", "tilt", "roll", "pan", "x", "y")}
        unknown = set(changes) - set(fields)
        if unknown:
            raise ValueError(f"unknown pose field(s) {sorted(unknown)}; allowed: {sorted(fields)}")
        fields.update(changes)
        return Camera(self.intrinsics, CameraPose(**fields))
