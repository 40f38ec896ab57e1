"""Rotations, homogeneous transforms and planar poses (thesis §2.1.4 and appendix A).

Conventions (see the book's page *Notation and conventions*):

* Frames are right-handed. Robot frame: x forward, y left, z up. Camera frame: x along the
  optical axis, y left, z up when the camera is not rotated.
* :func:`rot_x` and :func:`rot_z` are the right-handed rotations of (2.6) and (2.4): a positive
  angle turns y towards z (about x) and x towards y (about z), counter-clockwise when looked at
  from the tip of the axis.
* :func:`rot_y` is (2.5) *exactly as printed*. Its sign placement is the transpose of the
  right-handed rotation: a positive angle turns x towards **+z**, i.e.
  ``rot_y(a) == rot_y_righthanded(-a)``. Applied to the camera's optical axis as a
  robot-to-camera rotation (the reading of (2.7)/(2.8)), a positive angle tilts the camera
  *down*, which is the sign of the tilt ("Neigung") used throughout §2.2.
* Angles are in radians; lengths in millimetres.

Planar poses (A.2)/(A.3) are :class:`Pose2D`; the odometry of (A.4)/(A.5) is :func:`odometry`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v

__all__ = [
    "rot_x", "rot_y", "rot_y_righthanded", "rot_z", "rot_2d", "rotation_xyz",
    "homogeneous", "camera_transform_printed", "camera_transform", "transform_points",
    "normalize_angle", "wrap_angle", "wrap_scalar", "cos_range", "cos_range_scalar",
    "atan2_cases", "Pose2D", "odometry",
    "relative_motion", "MAX_STEP",
]

Array = NDArray[np.float64]

#: The longest odometry increment, in mm, that the locators and the simulator take
#: (:meth:`worldmodel.localization.constraint_locator.ConstraintLocator.step`,
#: :meth:`worldmodel.localization.particle_filter.ParticleFilter.predict`,
#: :func:`worldmodel.simulation.simulator.measure_odometry`): 1 km. A frame's step is a few cm; the bound
#: refuses garbage (a ``1e308`` step) before it overflows boxes or particles.
MAX_STEP = 1e6


def rot_z(angle: float) -> Array:
    r"""Rotation about the z axis, thesis (2.4).

    .. math:: R_z(\alpha) = \begin{pmatrix} \cos\alpha & -\sin\alpha & 0\\
              \sin\alpha & \cos\alpha & 0\\ 0 & 0 & 1\end{pmatrix}

    Right-handed: a positive angle turns x towards y (counter-clockwise seen from above).

    Parameters
    ----------
    angle : float
        The rotation angle, rad, finite.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The rotation matrix.

    Raises
    ------
    ValueError
        If ``angle`` is not a finite real number.
    """
    a = v.finite_scalar("angle", angle)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_y(angle: float) -> Array:
    r"""Rotation about the y axis exactly as printed in thesis (2.5).

    .. math:: R_y(\alpha) = \begin{pmatrix} \cos\alpha & 0 & -\sin\alpha\\
              0 & 1 & 0\\ \sin\alpha & 0 & \cos\alpha\end{pmatrix}

    Note the sign placement: this is the *transpose* of the right-handed rotation about y,
    so a positive angle turns x towards +z (``rot_y(a) == rot_y_righthanded(-a)``).

    Parameters
    ----------
    angle : float
        The rotation angle, rad, finite.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The rotation matrix.

    Raises
    ------
    ValueError
        If ``angle`` is not a finite real number.
    """
    a = v.finite_scalar("angle", angle)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def rot_y_righthanded(angle: float) -> Array:
    """The right-handed rotation about y (a positive angle turns z towards x, x towards -z).

    Parameters
    ----------
    angle : float
        The rotation angle, rad, finite.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The rotation matrix.

    Raises
    ------
    ValueError
        If ``angle`` is not a finite real number.
    """
    return rot_y(-v.finite_scalar("angle", angle))


def rot_x(angle: float) -> Array:
    r"""Rotation about the x axis, thesis (2.6).

    .. math:: R_x(\alpha) = \begin{pmatrix} 1 & 0 & 0\\ 0 & \cos\alpha & -\sin\alpha\\
              0 & \sin\alpha & \cos\alpha\end{pmatrix}

    Right-handed: a positive angle turns y towards z.

    Parameters
    ----------
    angle : float
        The rotation angle, rad, finite.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The rotation matrix.

    Raises
    ------
    ValueError
        If ``angle`` is not a finite real number.
    """
    a = v.finite_scalar("angle", angle)
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_2d(angle: float) -> Array:
    """The planar rotation R(alpha) of (A.3): counter-clockwise by ``angle``.

    Parameters
    ----------
    angle : float
        The rotation angle, rad, finite.

    Returns
    -------
    numpy.ndarray, shape (2, 2)
        The rotation matrix.

    Raises
    ------
    ValueError
        If ``angle`` is not a finite real number.
    """
    a = v.finite_scalar("angle", angle)
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def rotation_xyz(alpha: float, beta: float, gamma: float) -> Array:
    r"""The composed rotation of thesis (2.3): :math:`R = R_x(\alpha) R_y(\beta) R_z(\gamma)`.

    With :func:`rot_y` as printed. In the camera model this matrix maps robot coordinates to
    camera coordinates (the reading under which (2.7)/(2.8) and the tilt sign of §2.2 agree);
    see :meth:`worldmodel.vision.camera.CameraPose.rotation_robot_to_camera`.

    Parameters
    ----------
    alpha : float
        The angle of :func:`rot_x`, rad, finite.
    beta : float
        The angle of :func:`rot_y` (as printed), rad, finite.
    gamma : float
        The angle of :func:`rot_z`, rad, finite.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        The rotation matrix :math:`R_x(\alpha) R_y(\beta) R_z(\gamma)`.

    Raises
    ------
    ValueError
        If an angle is not a finite real number.
    """
    return (rot_x(v.finite_scalar("alpha (an angle)", alpha))
            @ rot_y(v.finite_scalar("beta (an angle)", beta))
            @ rot_z(v.finite_scalar("gamma (an angle)", gamma)))


def homogeneous(rotation: ArrayLike, translation: ArrayLike) -> Array:
    """The 4x4 (or 3x3 in the plane) homogeneous matrix ``[[R, t], [0, 1]]``.

    Parameters
    ----------
    rotation : array_like, shape (n, n)
        The rotation ``R``: orthonormal with determinant +1, ``n`` the length of
        ``translation``.
    translation : array_like, shape (n,)
        The translation ``t``, mm, finite; ``n`` is 2 or 3.

    Returns
    -------
    numpy.ndarray, shape (n + 1, n + 1)
        The homogeneous matrix.

    Raises
    ------
    ValueError
        If ``translation`` is not a finite vector of length 2 or 3, or ``rotation`` is not a
        finite rotation matrix of the matching size.
    """
    t = v.finite_array("translation", translation, ndim=(1,))
    n = t.shape[0]
    if n not in (2, 3):
        raise ValueError(f"translation must have length 2 or 3, got {n}")
    r = v.finite_array("rotation", rotation, ndim=(2,))
    if r.shape != (n, n):
        raise ValueError(f"rotation must have shape ({n}, {n}) for a translation of length "
                         f"{n}, got {r.shape}")
    r = v.rotation_matrix("rotation", r, dim=n)
    out = np.eye(n + 1)
    out[:n, :n] = r
    out[:n, n] = t
    return out


def camera_transform_printed(rotation: ArrayLike, omega: ArrayLike) -> Array:
    r"""Thesis (2.7) *as printed*: :math:`M = \begin{pmatrix} R & -\omega\\ 0 & 1\end{pmatrix}`.

    Kept for the errata page. It is not the inverse of the camera-to-robot map
    :math:`P = R\tilde p + \omega` of (2.11) unless :math:`R^\top = R` and
    :math:`R\omega = \omega` (the identity, or a half turn about an axis through
    :math:`\omega`); use :func:`camera_transform`.

    Parameters
    ----------
    rotation : array_like, shape (3, 3)
        The rotation :math:`R`: orthonormal with determinant +1.
    omega : array_like, shape (3,)
        The camera position :math:`\omega` in robot coordinates, mm, finite.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The matrix :math:`M` as printed in (2.7).

    Raises
    ------
    ValueError
        If ``rotation`` is not a finite 3x3 rotation matrix or ``omega`` not a finite vector of
        length 3.
    """
    r = v.rotation_matrix("rotation", rotation)
    w = v.finite_array("omega", omega, ndim=(1,), last=3)
    out = np.eye(4)
    out[:3, :3] = r
    out[:3, 3] = -w
    return out


def camera_transform(rotation_camera_to_robot: ArrayLike, omega: ArrayLike) -> Array:
    r"""Robot-to-camera homogeneous transform, the corrected (2.7).

    For a camera at :math:`\omega` whose camera-to-robot rotation is :math:`R` (so that
    :math:`P = R\tilde p + \omega`, (2.11)), robot coordinates map to camera coordinates by

    .. math:: M = \begin{pmatrix} R^\top & -R^\top\omega\\ 0 & 1\end{pmatrix},\qquad
              \begin{pmatrix}\tilde x\\ 1\end{pmatrix} = M \begin{pmatrix} x\\ 1\end{pmatrix}
              \quad (2.8).

    Parameters
    ----------
    rotation_camera_to_robot : array_like, shape (3, 3)
        The camera-to-robot rotation :math:`R`: orthonormal with determinant +1.
    omega : array_like, shape (3,)
        The camera position :math:`\omega` in robot coordinates, mm, finite.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        The robot-to-camera homogeneous transform :math:`M`.

    Raises
    ------
    ValueError
        If ``rotation_camera_to_robot`` is not a finite 3x3 rotation matrix or ``omega`` not a
        finite vector of length 3.
    """
    r = v.rotation_matrix("rotation_camera_to_robot", rotation_camera_to_robot)
    w = v.finite_array("omega", omega, ndim=(1,), last=3)
    out = np.eye(4)
    out[:3, :3] = r.T
    out[:3, 3] = -r.T @ w
    return out


def transform_points(matrix: ArrayLike, points: ArrayLike) -> Array:
    """Apply a homogeneous ``(n+1) x (n+1)`` matrix to points of shape ``(n,)`` or ``(N, n)``.

    As in (2.8).

    Parameters
    ----------
    matrix : array_like, shape (n + 1, n + 1)
        The homogeneous transform, finite, 3x3 (``n = 2``) or 4x4 (``n = 3``); its last row is
        not checked.
    points : array_like, shape (n,) or (N, n)
        The points, mm, finite.

    Returns
    -------
    numpy.ndarray, shape (n,) or (N, n)
        The transformed points, mm, of the shape of ``points``.

    Raises
    ------
    ValueError
        If ``matrix`` is not a finite 3x3 or 4x4 array, ``points`` is not finite or of the
        wrong shape, or the result overflows.
    """
    m = v.finite_array("matrix", matrix, ndim=(2,))
    n = m.shape[0] - 1
    if m.shape != (n + 1, n + 1) or n not in (2, 3):
        raise ValueError(f"matrix must be 3x3 or 4x4, got shape {m.shape}")
    p = v.finite_array("points", points, ndim=(1, 2), last=n)
    with np.errstate(over="ignore", invalid="ignore"):
        out = p @ m[:n, :n].T + m[:n, n]
    return v.finite_result(out, "the transformed points", matrix=m, points=p)


def wrap_scalar(angle: float) -> float:
    """One angle mapped to (-pi, pi], unchecked: the formula of :func:`wrap_angle` for a float.

    Plain ``math`` code, so that the compiled kernels
    (:mod:`worldmodel.localization.constraint_kernels`,
    :mod:`worldmodel.localization.particle_kernels`) compile this very function instead of a
    copy.

    Parameters
    ----------
    angle : float
        The angle, rad (not validated).

    Returns
    -------
    float
        The equivalent angle in (-pi, pi], rad.
    """
    out = math.pi - (math.pi - angle) % (2.0 * math.pi)
    if out <= -math.pi:          # the modulo can round up to 2 pi just above pi
        out += 2.0 * math.pi
    return out


def wrap_angle(angle: ArrayLike) -> Array | float:
    """Angles mapped to (-pi, pi], unchecked and vectorised -- the package's one convention.

    The hot paths call this; :func:`normalize_angle` is the same with validation. A float
    gives a float.

    Parameters
    ----------
    angle : array_like
        The angle(s), rad (not validated).

    Returns
    -------
    float or numpy.ndarray
        The equivalent angle(s) in (-pi, pi], rad: a float for a 0-d input, else an array of
        the input's shape.
    """
    a = np.asarray(angle, dtype=float)
    out = np.pi - np.mod(np.pi - a, 2.0 * np.pi)
    # np.mod can round up to exactly 2 pi just above pi: keep the half-open range
    out = np.where(out <= -np.pi, out + 2.0 * np.pi, out)
    return float(out) if out.ndim == 0 else out


def cos_range_scalar(lo: float, hi: float) -> tuple[float, float]:
    """The exact ``(min, max)`` of cos over the angle interval ``[lo, hi]`` (``lo <= hi``).

    For one interval, unchecked -- the form the compiled kernels take (:mod:`worldmodel.core.jit`
    compiles it). The range of sin is that of cos over ``[lo - pi/2, hi - pi/2]``.

    Parameters
    ----------
    lo, hi : float
        The ends of the angle interval, rad, ``lo <= hi`` (not validated).

    Returns
    -------
    mn, mx : float
        The minimum and maximum of cos over ``[lo, hi]``.
    """
    two_pi = 2.0 * math.pi
    if hi - lo >= two_pi:
        return -1.0, 1.0
    c0, c1 = math.cos(lo), math.cos(hi)
    mn, mx = min(c0, c1), max(c0, c1)
    if math.floor(hi / two_pi) >= math.ceil(lo / two_pi):                 # 2 pi k inside
        mx = 1.0
    if math.floor((hi - math.pi) / two_pi) >= math.ceil((lo - math.pi) / two_pi):
        mn = -1.0
    return mn, mx


def cos_range(lo: ArrayLike, hi: ArrayLike) -> tuple[Array, Array]:
    """:func:`cos_range_scalar` over arrays of intervals ``[lo, hi]``, unchecked and vectorised.

    The exact ``(min, max)`` of cos over each.

    Parameters
    ----------
    lo, hi : array_like
        The ends of the angle intervals, rad, ``lo <= hi``, of broadcastable shapes (not
        validated).

    Returns
    -------
    mn, mx : numpy.ndarray
        The minimum and maximum of cos over each interval, of the broadcast shape.
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    two_pi = 2.0 * np.pi
    full = (hi - lo) >= two_pi
    c_lo, c_hi = np.cos(lo), np.cos(hi)
    mn, mx = np.minimum(c_lo, c_hi), np.maximum(c_lo, c_hi)
    has_max = np.floor(hi / two_pi) >= np.ceil(lo / two_pi)
    has_min = np.floor((hi - np.pi) / two_pi) >= np.ceil((lo - np.pi) / two_pi)
    return np.where(has_min | full, -1.0, mn), np.where(has_max | full, 1.0, mx)


def normalize_angle(angle: ArrayLike) -> Array | float:
    """Map angles to the half-open interval (-pi, pi], the range of :func:`atan2_cases`.

    Validated: ``angle`` must be finite; then :func:`wrap_angle`.

    Parameters
    ----------
    angle : array_like
        The angle(s), rad, finite.

    Returns
    -------
    float or numpy.ndarray
        The equivalent angle(s) in (-pi, pi], rad: a float for a scalar, else an array of the
        input's shape.

    Raises
    ------
    ValueError
        If ``angle`` is not an array of finite real numbers.
    """
    return wrap_angle(v.finite_array("angle", angle))


def atan2_cases(y: float, x: float) -> float:
    r"""atan2 by the cases of thesis (A.7).

    Its range is :math:`(-\pi, \pi]` -- not :math:`[-\pi/2, \pi/2]` as printed in (A.6), which
    is the range of the plain arctan. ``atan2_cases(0, 0)`` is 0 by definition, as in (A.7).
    (For ``y = -0.0`` and ``x < 0`` it returns +pi where :func:`numpy.arctan2` returns -pi,
    because (A.7) tests ``y >= 0``.)

    Parameters
    ----------
    y, x : float
        The coordinates of the point, finite (any common unit).

    Returns
    -------
    float
        The angle of ``(x, y)`` against the x axis, rad, in :math:`(-\pi, \pi]`.

    Raises
    ------
    ValueError
        If ``y`` or ``x`` is not a finite real number.
    """
    yy = v.finite_scalar("y", y)
    xx = v.finite_scalar("x", x)
    if xx > 0:
        return math.atan(yy / xx)
    if xx < 0:
        out = math.atan(yy / xx) + (math.pi if yy >= 0 else -math.pi)
        # for a tiny y < 0 the sum rounds to -pi exactly; the range stays (-pi, pi]
        return math.pi if out <= -math.pi else out
    if yy > 0:
        return math.pi / 2
    if yy < 0:
        return -math.pi / 2
    return 0.0


@dataclass(frozen=True, repr=False)
class Pose2D:
    r"""A planar pose :math:`p = (x, y, \alpha)` of thesis (A.2).

    Equivalent to the homogeneous matrix :math:`\hat p = \begin{pmatrix} R(\alpha) & t\\
    0 & 1\end{pmatrix}` of (A.3) (:meth:`matrix`). ``p @ q`` is the matrix product
    :math:`\hat p\,\hat q` (the pose ``q`` given in the frame of ``p``, expressed in the parent
    frame); ``p @ points`` maps local coordinates of shape ``(2,)`` or ``(N, 2)`` to the parent
    frame. The heading is kept in (-pi, pi].

    Parameters
    ----------
    x, y : float
        The position, mm, finite.
    alpha : float
        The heading, rad, finite; stored mapped to (-pi, pi].

    Raises
    ------
    ValueError
        If ``x``, ``y`` or ``alpha`` is not a finite real number.
    """

    x: float
    y: float
    alpha: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", v.finite_scalar("x", self.x))
        object.__setattr__(self, "y", v.finite_scalar("y", self.y))
        object.__setattr__(self, "alpha", normalize_angle(v.finite_scalar("alpha", self.alpha)))

    @classmethod
    def _unchecked(cls, x: float, y: float, alpha: float) -> "Pose2D":
        """A pose from values known to be finite floats with ``alpha`` in (-pi, pi] (the
        compiled kernels' results): no validation, for the locators' hot paths."""
        out = object.__new__(cls)
        object.__setattr__(out, "x", x)
        object.__setattr__(out, "y", y)
        object.__setattr__(out, "alpha", alpha)
        return out

    def __repr__(self) -> str:
        # 12 significant digits: a pose composed of short decimals prints as one (alpha=0.05,
        # not 0.04999999999999982); the fields keep every bit
        def num(t: float) -> str:
            out = f"{t:.12g}"
            return out if any(c in out for c in ".enai") else out + ".0"

        return f"Pose2D(x={num(self.x)}, y={num(self.y)}, alpha={num(self.alpha)})"

    @property
    def translation(self) -> Array:
        """The position ``(x, y)``, mm, as an array of shape (2,)."""
        return np.array([self.x, self.y])

    def matrix(self) -> Array:
        """The 3x3 homogeneous matrix of (A.3).

        Returns
        -------
        numpy.ndarray, shape (3, 3)
            The matrix ``[[R(alpha), t], [0, 1]]`` with ``t = (x, y)`` in mm.
        """
        return homogeneous(rot_2d(self.alpha), self.translation)

    @classmethod
    def from_matrix(cls, matrix: ArrayLike) -> "Pose2D":
        """Inverse of :meth:`matrix`; the matrix must be a rigid planar transform.

        Parameters
        ----------
        matrix : array_like, shape (3, 3)
            A homogeneous planar transform: finite, last row ``(0, 0, 1)``, upper-left 2x2 block
            a rotation; translation in mm.

        Returns
        -------
        Pose2D
            The pose whose :meth:`matrix` is ``matrix``.

        Raises
        ------
        ValueError
            If ``matrix`` is not such a rigid planar transform.
        """
        m = v.finite_array("matrix", matrix, shape=(3, 3))
        if not np.allclose(m[2], [0.0, 0.0, 1.0]):
            raise ValueError(f"matrix must be a 3x3 homogeneous transform, got {m}")
        v.rotation_matrix("matrix[:2, :2]", m[:2, :2], dim=2)
        return cls(m[0, 2], m[1, 2], math.atan2(m[1, 0], m[0, 0]))

    def inverse(self) -> "Pose2D":
        r"""The inverse pose, as in (A.5).

        :math:`\hat p^{-1} = \begin{pmatrix} R(-\alpha) & -R(-\alpha)t\\ 0 & 1\end{pmatrix}`.

        Returns
        -------
        Pose2D
            The pose :math:`p^{-1}`.

        Raises
        ------
        ValueError
            If the inverse's translation overflows.
        """
        with np.errstate(over="ignore", invalid="ignore"):
            t = -rot_2d(-self.alpha) @ self.translation
        v.finite_result(t, "the inverse pose", pose=self)
        return Pose2D(t[0], t[1], -self.alpha)

    def __matmul__(self, other: "Pose2D | ArrayLike") -> "Pose2D | Array":
        if isinstance(other, Pose2D):
            with np.errstate(over="ignore", invalid="ignore"):
                t = rot_2d(self.alpha) @ other.translation + self.translation
            v.finite_result(t, "the composed pose", self=self, other=other)
            return Pose2D(t[0], t[1], self.alpha + other.alpha)
        pts = v.finite_array("points", other, ndim=(1, 2), last=2)
        with np.errstate(over="ignore", invalid="ignore"):
            out = pts @ rot_2d(self.alpha).T + self.translation
        return v.finite_result(out, "the mapped points", points=pts, pose=self)

    def as_tuple(self) -> tuple[float, float, float]:
        """The pose as a plain tuple.

        Returns
        -------
        x, y, alpha : float
            The position, mm, and the heading, rad, in (-pi, pi].
        """
        return (self.x, self.y, self.alpha)

    def isclose(self, other: "Pose2D", atol: float = 1e-9) -> bool:
        """Equal up to ``atol`` in position and in heading (modulo 2 pi).

        Parameters
        ----------
        other : Pose2D
            The pose to compare with.
        atol : float, optional
            The tolerance, >= 0, in mm for ``x`` and ``y`` and in rad for the heading
            (default 1e-9).

        Returns
        -------
        bool
            Whether both coordinates differ by at most ``atol`` and the headings (modulo 2 pi)
            by at most ``atol``.

        Raises
        ------
        ValueError
            If ``other`` is not a :class:`Pose2D` or ``atol`` is not a finite number >= 0.
        """
        v.instance("other", other, Pose2D)
        atol = v.positive_scalar("atol", atol, allow_zero=True)
        d_angle = abs(normalize_angle(self.alpha - other.alpha))
        return bool(abs(self.x - other.x) <= atol and abs(self.y - other.y) <= atol
                    and d_angle <= atol)


def odometry(p: Pose2D, q: Pose2D) -> Pose2D:
    r"""The odometry :math:`o` with :math:`o\cdot p = q`, thesis (A.4)/(A.5).

    Worked out as in (A.5):

    .. math:: o = q\,p^{-1} = \begin{pmatrix} R(\alpha_q-\alpha_p) &
              t_q - R(\alpha_q-\alpha_p)\,t_p\\ 0 & 1\end{pmatrix}

    Note that this ``o`` acts from the left, in the world frame; it depends on where the world
    origin is. What a robot's own sensors measure is the increment in its own frame,
    :func:`relative_motion` :math:`= p^{-1}q`; the two are conjugate:
    :math:`o = p\,(p^{-1}q)\,p^{-1}`.

    Parameters
    ----------
    p : Pose2D
        The pose before the motion, in the world frame.
    q : Pose2D
        The pose after the motion, in the world frame.

    Returns
    -------
    Pose2D
        The odometry :math:`o = q\,p^{-1}` (translation in mm, angle in rad).

    Raises
    ------
    ValueError
        If ``p`` or ``q`` is not a :class:`Pose2D`, or the result overflows.
    """
    if not isinstance(p, Pose2D) or not isinstance(q, Pose2D):
        raise ValueError(f"p and q must be Pose2D, got {type(p).__name__}, {type(q).__name__}")
    r = rot_2d(q.alpha - p.alpha)
    with np.errstate(over="ignore", invalid="ignore"):
        t = q.translation - r @ p.translation
    v.finite_result(t, "the odometry", p=p, q=q)
    return Pose2D(t[0], t[1], q.alpha - p.alpha)


def relative_motion(p: Pose2D, q: Pose2D) -> Pose2D:
    r"""The motion from ``p`` to ``q`` in the robot frame at ``p``: :math:`p^{-1}q`.

    So ``p @ result == q``.

    Parameters
    ----------
    p : Pose2D
        The pose before the motion, in the world frame.
    q : Pose2D
        The pose after the motion, in the world frame.

    Returns
    -------
    Pose2D
        The increment :math:`p^{-1}q` in the robot frame at ``p`` (translation in mm, angle in
        rad).

    Raises
    ------
    ValueError
        If ``p`` or ``q`` is not a :class:`Pose2D`, or the result overflows.
    """
    if not isinstance(p, Pose2D) or not isinstance(q, Pose2D):
        raise ValueError(f"p and q must be Pose2D, got {type(p).__name__}, {type(q).__name__}")
    with np.errstate(over="ignore", invalid="ignore"):
        t = rot_2d(-p.alpha) @ (q.translation - p.translation)
    v.finite_result(t, "the relative motion", p=p, q=q)
    out = p.inverse() @ q
    assert isinstance(out, Pose2D)
    return out
