r"""A walking robot whose joints lie: the true camera pose and the one the kinematic chain reports.

Thesis §2.1 and §2.4 name the reasons why the camera matrix computed from the joint angles is
wrong on a legged robot: the contact points of the feet with the ground are not known, the
joints have play (the Aibo's neck up to 10°, appendix B.1) and their sensors are inaccurate,
and the body sways while the robot walks -- on a humanoid, with two contact points and a high
centre of mass, strongly (§2.4.2). A robot that is lifted or pushed (the rear legs of the Aibo
lifted by about 10 cm, about 30° of tilt, fig. 2.15 I) changes its camera pose without any
joint noticing.

:func:`walk` turns these into a per-frame pair of camera poses, ``true`` (what the renderer
draws with) and ``joint`` (what the kinematic chain computes). The model, per frame at time
:math:`t`:

* **sway** -- body pitch :math:`s_p(t) = A_p\sin(2\pi f_p t + \varphi_p)`, body roll
  :math:`s_r(t) = A_r\sin(2\pi f_r t + \varphi_r)` and a vertical bob
  :math:`A_h\sin(2\pi f_p t + \varphi_p)` (random phases); the chain reports the fraction
  ``seen_fraction`` of each (the part the leg joints register);
* **unknown ground contact** -- an unseen body pitch drawn anew for every step
  (:math:`N(0, \sigma_c^2)`, held for :math:`1/f_{step}`);
* **neck play and noise** -- the true neck (head tilt) angle is the commanded one plus the
  play ``neck_offset``; the sensor reads the commanded one plus white noise ``neck_noise``;
* **unseen body tilt** -- ``lift`` rad of body pitch, ramped in smoothly from ``lift_start``
  over ``lift_ramp`` seconds.

The body pitches about a *pivot* on the ground (the front paws of the Aibo, the ankles of a
humanoid) ``pivot`` mm behind the camera, so that a pitch also moves the camera: forward by
:math:`a\cos p + h\sin p - a` and to the height :math:`-a\sin p + h\cos p`. The body roll
turns about the robot's x axis on the ground. For the Aibo the head sits on the neck of fig.
2.10: camera height and tilt follow from the neck angle :math:`\varphi` by (2.38)/(2.39)
(:class:`NeckChain`), and the body's pitch turns the whole head about the pivot -- so (2.40),
which eliminates the neck sensor, holds exactly for a level body and approximately for a
swaying one (it attributes the body's pitch to the neck). The camera's
orientation is :math:`R_x(\text{roll}) R_y(\text{tilt})`, expressed as the
:class:`~worldmodel.vision.camera.CameraPose` angles (pan, tilt, roll).

None of these magnitudes is given in the thesis. The presets (:data:`AIBO_STANDING`,
:data:`AIBO_WALKING`, :data:`HUMANOID_WALKING` and the bodies :data:`AIBO`, :data:`HUMANOID`)
are plausible values chosen for this book and documented there; the experiments show the
mechanisms, not the thesis' numbers. Every random draw comes from the ``rng`` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from worldmodel.core import validation as v
from worldmodel.vision.camera import Camera, CameraIntrinsics, CameraPose
from worldmodel.core.geometry import rot_x, rot_y_righthanded
from worldmodel.vision.reference import aibo_camera_height, aibo_tilt

__all__ = [
    "NeckChain", "Body", "Gait", "WalkTrace", "walk", "pose_from_rotation", "AIBO", "HUMANOID",
    "AIBO_STANDING", "AIBO_WALKING", "HUMANOID_WALKING", "MAX_FRAMES",
]

Array = NDArray[np.float64]

#: The most frames one :func:`walk` produces.
MAX_FRAMES = 1_000_000

_DEG = math.pi / 180


def _angle(name: str, value, hi: float = math.pi / 2) -> float:
    return v.in_range(name, value, -hi, hi)


@dataclass(frozen=True)
class NeckChain:
    r"""The Aibo ERS-7's neck of thesis fig. 2.10.

    The neck joint at height ``H`` (mm) above the ground, links ``l1``, ``l2`` (mm) and the
    fixed angle ``theta`` (rad) between them.

    Camera height and tilt from the neck angle :math:`\varphi`, (2.38)/(2.39):

    .. math:: h(\varphi) = H + l_1\cos\varphi - l_2\sin(\tfrac{\pi}{2} - \theta - \varphi),
              \qquad \beta = \pi - \theta + \varphi .

    The defaults take the links of fig. 2.11 (50 mm, 40 mm, :math:`\theta = \pi/2`) and a neck
    joint 180 mm high, which puts the camera at about 150 mm for the tilts of §2.4 (the
    ERS-7's camera height, appendix B.1); the thesis gives no neck height for the real robot.

    Parameters
    ----------
    H : float, optional
        Height of the neck joint above the ground, mm, in [1, 1e4]; 180 by default.
    l1, l2 : float, optional
        Lengths of the neck links, mm, in [0, 1e3]; 50 and 40 by default.
    theta : float, optional
        Fixed angle between the links, rad, in [-pi, pi]; pi/2 by default.

    Raises
    ------
    ValueError
        If a field is not a finite number in its range.
    """

    H: float = 180.0
    l1: float = 50.0
    l2: float = 40.0
    theta: float = math.pi / 2

    def __post_init__(self) -> None:
        object.__setattr__(self, "H", v.in_range("H", self.H, 1.0, 1e4))
        object.__setattr__(self, "l1", v.in_range("l1", self.l1, 0.0, 1e3))
        object.__setattr__(self, "l2", v.in_range("l2", self.l2, 0.0, 1e3))
        object.__setattr__(self, "theta", v.in_range("theta", self.theta, -math.pi, math.pi))

    def neck_angle(self, tilt: float) -> float:
        r"""The neck angle for a camera tilt, (2.39) solved: :math:`\varphi = \theta + \beta - \pi`.

        Parameters
        ----------
        tilt : float
            Camera tilt :math:`\beta`, rad, in [-pi/2, pi/2] (positive looks down).

        Returns
        -------
        float
            The neck angle :math:`\varphi`, rad.

        Raises
        ------
        ValueError
            If ``tilt`` is not a finite number in its range.
        """
        return self.theta + _angle("tilt", tilt) - math.pi

    def camera(self, phi: float, H: float | None = None) -> tuple[float, float]:
        r"""``(height, tilt)`` of the camera for the neck angle ``phi`` (rad), (2.38)/(2.39).

        ``H`` overrides the neck joint's height (mm).

        Parameters
        ----------
        phi : float
            Neck angle :math:`\varphi`, rad, in [-2 pi, 2 pi].
        H : float, optional
            Height of the neck joint, mm, in [1, 1e4]; the chain's ``H`` by default.

        Returns
        -------
        height : float
            Camera height above the ground (2.38), mm.
        tilt : float
            Camera tilt (2.39), rad.

        Raises
        ------
        ValueError
            If an argument is not a finite number in its range.
        """
        p = v.in_range("phi", phi, -2 * math.pi, 2 * math.pi)
        hh = self.H if H is None else v.in_range("H", H, 1.0, 1e4)
        return (float(aibo_camera_height(p, hh, self.l1, self.l2, self.theta)),
                float(aibo_tilt(p, self.theta)))


@dataclass(frozen=True)
class Body:
    """Where the camera sits on a level, standing robot.

    Parameters
    ----------
    head_tilt : float
        The commanded camera tilt relative to the level body (rad, positive down), in
        [-1.4, 1.4].
    height : float, optional
        Camera height (mm) of the level body, in [1, 1e4]; ignored with a ``neck``, whose
        (2.38) gives it. 150 by default.
    neck : NeckChain, optional
        The Aibo's neck chain, or None (the camera tilt is the head tilt).
    pivot : float, optional
        How far (mm) the camera sits ahead of the line on the ground about which the body
        pitches (the front paws, the ankles), in [0, 1e4]; 0 by default.

    Raises
    ------
    ValueError
        If a field is out of range or ``neck`` is not a :class:`NeckChain`.
    """

    head_tilt: float
    height: float = 150.0
    neck: NeckChain | None = None
    pivot: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "head_tilt", _angle("head_tilt", self.head_tilt, 1.4))
        object.__setattr__(self, "height", v.in_range("height", self.height, 1.0, 1e4))
        if self.neck is not None:
            v.instance("neck", self.neck, NeckChain)
        object.__setattr__(self, "pivot", v.in_range("pivot", self.pivot, 0.0, 1e4))

    def level_camera(self, neck_error: float = 0.0) -> tuple[float, float]:
        """``(height, tilt)`` of the camera of the level body with a head (neck) angle error.

        The head (neck) angle is off the commanded one by ``neck_error`` (rad).

        Parameters
        ----------
        neck_error : float, optional
            Error of the head (neck) angle, rad, in [-pi/2, pi/2]; 0 by default.

        Returns
        -------
        height : float
            Camera height above the ground, mm (``height``, or by (2.38) with a neck).
        tilt : float
            Camera tilt, rad (the head tilt plus the error, or by (2.39) with a neck).

        Raises
        ------
        ValueError
            If ``neck_error`` is not a finite number in its range.
        """
        e = _angle("neck_error", neck_error)
        if self.neck is None:
            return self.height, self.head_tilt + e
        return self.neck.camera(self.neck.neck_angle(self.head_tilt) + e)


@dataclass(frozen=True)
class Gait:
    r"""How a robot sways and how its joints err (module docs).

    Angles in rad, frequencies in Hz, lengths in mm. The presets :data:`AIBO_STANDING`,
    :data:`AIBO_WALKING` and :data:`HUMANOID_WALKING` say where their values come from.

    Parameters
    ----------
    tilt_amplitude : float, optional
        Amplitude :math:`A_p` of the body's pitch sway, rad, in [0, 0.5]; 0 by default.
    tilt_frequency : float, optional
        Frequency :math:`f_p` of the pitch sway and the bob, Hz, in [0, 100]; 2 by default.
    roll_amplitude : float, optional
        Amplitude :math:`A_r` of the body's roll sway, rad, in [0, 0.5]; 0 by default.
    roll_frequency : float, optional
        Frequency :math:`f_r` of the roll sway, Hz, in [0, 100]; 1 by default.
    bob_amplitude : float, optional
        Amplitude :math:`A_h` of the vertical bob, mm, in [0, 100]; 0 by default.
    seen_fraction : float, optional
        The fraction of the sway and bob the kinematic chain reports, in [0, 1]; 0.3 by default.
    neck_noise : float, optional
        Standard deviation of the neck sensor's white noise, rad, in [0, 0.5]; 0.5° by default.
    neck_offset : float, optional
        The neck's play (true minus commanded angle), rad, in [-0.5, 0.5]; 0 by default.
    contact_noise : float, optional
        Standard deviation :math:`\sigma_c` of the unseen body pitch drawn per step, rad, in
        [0, 0.5]; 0 by default.
    step_frequency : float, optional
        Steps per second :math:`f_{step}`, Hz, in [0, 100]; 2 by default.

    Raises
    ------
    ValueError
        If a field is not a finite number in its range.
    """

    tilt_amplitude: float = 0.0
    tilt_frequency: float = 2.0
    roll_amplitude: float = 0.0
    roll_frequency: float = 1.0
    bob_amplitude: float = 0.0
    seen_fraction: float = 0.3
    neck_noise: float = 0.5 * _DEG
    neck_offset: float = 0.0
    contact_noise: float = 0.0
    step_frequency: float = 2.0

    def __post_init__(self) -> None:
        for name in ("tilt_amplitude", "roll_amplitude", "neck_noise", "contact_noise"):
            object.__setattr__(self, name, v.in_range(name, getattr(self, name), 0.0, 0.5))
        for name in ("tilt_frequency", "roll_frequency", "step_frequency"):
            object.__setattr__(self, name, v.in_range(name, getattr(self, name), 0.0, 100.0))
        object.__setattr__(self, "bob_amplitude",
                           v.in_range("bob_amplitude", self.bob_amplitude, 0.0, 100.0))
        object.__setattr__(self, "seen_fraction",
                           v.in_range("seen_fraction", self.seen_fraction, 0.0, 1.0))
        object.__setattr__(self, "neck_offset", _angle("neck_offset", self.neck_offset, 0.5))


#: The Aibo ERS-7 (appendix B.1): its neck chain (:class:`NeckChain`), the camera 60 mm ahead
#: of the front paws (an estimate of this book: the head reaches ahead of the front legs),
#: head tilt 8° (set per experiment with ``dataclasses.replace``).
AIBO = Body(head_tilt=8 * _DEG, neck=NeckChain(), pivot=60.0)

#: The humanoid of §2.4.2 (the A-series, appendix B.3): the camera 500 mm high (an estimate
#: of this book for a 58 cm KidSize robot; the thesis gives none), above the ankles.
HUMANOID = Body(head_tilt=20 * _DEG, height=500.0, pivot=0.0)

#: The Aibo standing still (fig. 2.1): no sway; the neck sensor's noise 0.5° (the order of
#: the resolution of a hobby servo's potentiometer) and a play of 1.5° (the thesis reports
#: up to 10° on worn robots, appendix B.1).
AIBO_STANDING = Gait(neck_noise=0.5 * _DEG, neck_offset=1.5 * _DEG, seen_fraction=0.0)

#: The Aibo walking on the spot (figs. 2.14-2.17): a trot of about 1.8 gait cycles per
#: second, i.e. 3.6 steps per second; the body pitches by ±1.5° with every step and rolls by
#: ±2° once per cycle, bobbing by ±3 mm; the joints register 30 % of the sway; every step
#: lands on an unknown contact point worth 0.7° of body pitch; neck as standing.
AIBO_WALKING = Gait(tilt_amplitude=1.5 * _DEG, tilt_frequency=3.6, roll_amplitude=2.0 * _DEG,
                    roll_frequency=1.8, bob_amplitude=3.0, seen_fraction=0.3,
                    neck_noise=0.5 * _DEG, neck_offset=1.5 * _DEG, contact_noise=0.7 * _DEG,
                    step_frequency=3.6)

#: A humanoid walking (figs. 2.18, 2.19): one gait cycle per second, two steps; the body
#: pitches by ±3° with every step and sways sideways by ±4° once per cycle, bobbing by ±8 mm;
#: the joints register 30 % of it; each step's contact is worth 1° of unseen pitch; the head
#: servo reads with 0.5° noise, no play.
HUMANOID_WALKING = Gait(tilt_amplitude=3.0 * _DEG, tilt_frequency=2.0, roll_amplitude=4.0 * _DEG,
                        roll_frequency=1.0, bob_amplitude=8.0, seen_fraction=0.3,
                        neck_noise=0.5 * _DEG, neck_offset=0.0, contact_noise=1.0 * _DEG,
                        step_frequency=2.0)


def pose_from_rotation(rotation, *, height: float, x: float = 0.0,
                       y: float = 0.0) -> CameraPose:
    """The :class:`~worldmodel.vision.camera.CameraPose` whose camera-to-robot rotation is given.

    The rotation ``rotation`` (= ``Rz(pan) Ry(tilt) Rx(roll)``, the camera module's
    convention) is split into the Z-Y-X angles ``tilt = -asin(R[2, 0])``,
    ``roll = atan2(R[2, 1], R[2, 2])``, ``pan = atan2(R[1, 0], R[0, 0])``.

    Parameters
    ----------
    rotation : array_like, shape (3, 3)
        The camera-to-robot rotation matrix (orthonormal, determinant +1).
    height : float
        Height of the optical centre above the ground, mm, > 0.
    x, y : float, optional
        Horizontal offset of the optical centre in the robot frame, mm; 0 by default.

    Returns
    -------
    CameraPose
        The pose with these angles (rad), ``height``, ``x`` and ``y``.

    Raises
    ------
    ValueError
        If ``rotation`` is not a rotation matrix or points the optical axis straight up or
        down, or ``height``, ``x``, ``y`` are out of range.
    """
    r = v.rotation_matrix("rotation", rotation)
    tilt = -math.asin(max(-1.0, min(1.0, float(r[2, 0]))))
    if abs(tilt) >= math.pi / 2 - 1e-9:
        raise ValueError(f"rotation must not point the optical axis straight up or down, got "
                         f"tilt = {tilt!r}")
    roll = math.atan2(r[2, 1], r[2, 2])
    pan = math.atan2(r[1, 0], r[0, 0])
    return CameraPose(height=height, tilt=tilt, roll=roll, pan=pan, x=x, y=y)


@dataclass(frozen=True)
class WalkTrace:
    """What :func:`walk` returns, per frame.

    Per frame, the time ``t`` (s), the ``true`` and the ``joint`` (kinematic chain) camera
    poses, and the pieces of the model -- the true and the seen body pitch and roll (rad), the
    neck angle and the neck joint's height as the chain knows them (for (2.40); NaN-free zeros
    for a body without a neck).

    Parameters
    ----------
    t : numpy.ndarray, shape (n,)
        Time of each frame, s.
    true : tuple of CameraPose
        The true camera pose of each frame (what the renderer draws with).
    joint : tuple of CameraPose
        The camera pose the kinematic chain computes for each frame.
    body_pitch : numpy.ndarray, shape (n,)
        True body pitch per frame (sway, contact and lift), rad.
    body_roll : numpy.ndarray, shape (n,)
        True body roll per frame, rad.
    joint_pitch : numpy.ndarray, shape (n,)
        Body pitch the joints register per frame, rad.
    joint_roll : numpy.ndarray, shape (n,)
        Body roll the joints register per frame, rad.
    joint_neck_height : numpy.ndarray, shape (n,)
        Height of the neck joint as the chain knows it per frame, mm (zeros without a neck).
    """

    t: Array = field(repr=False)
    true: tuple[CameraPose, ...] = field(repr=False)
    joint: tuple[CameraPose, ...] = field(repr=False)
    body_pitch: Array = field(repr=False)
    body_roll: Array = field(repr=False)
    joint_pitch: Array = field(repr=False)
    joint_roll: Array = field(repr=False)
    joint_neck_height: Array = field(repr=False)

    def __len__(self) -> int:
        return len(self.t)

    def _index(self, i) -> int:
        return v.integer("i", i, minimum=0, maximum=len(self.t) - 1)

    def true_camera(self, i: int, intrinsics: CameraIntrinsics) -> Camera:
        """The camera with frame ``i``'s true pose.

        Parameters
        ----------
        i : int
            Frame index, in [0, n - 1].
        intrinsics : CameraIntrinsics
            The camera's pixel geometry.

        Returns
        -------
        Camera
            ``intrinsics`` with the true pose of frame ``i``.

        Raises
        ------
        ValueError
            If ``i`` is not an integer in range or ``intrinsics`` not a ``CameraIntrinsics``.
        """
        return Camera(v.instance("intrinsics", intrinsics, CameraIntrinsics),
                      self.true[self._index(i)])

    def joint_camera(self, i: int, intrinsics: CameraIntrinsics) -> Camera:
        """The camera with frame ``i``'s pose from the kinematic chain.

        Parameters
        ----------
        i : int
            Frame index, in [0, n - 1].
        intrinsics : CameraIntrinsics
            The camera's pixel geometry.

        Returns
        -------
        Camera
            ``intrinsics`` with the joint-based pose of frame ``i``.

        Raises
        ------
        ValueError
            If ``i`` is not an integer in range or ``intrinsics`` not a ``CameraIntrinsics``.
        """
        return Camera(v.instance("intrinsics", intrinsics, CameraIntrinsics),
                      self.joint[self._index(i)])

    @property
    def tilt_error(self) -> Array:
        """Joint-based minus true camera tilt per frame (rad)."""
        return np.array([j.tilt - t.tilt for j, t in zip(self.joint, self.true)])

    @property
    def roll_error(self) -> Array:
        """Joint-based minus true camera roll per frame (rad)."""
        return np.array([j.roll - t.roll for j, t in zip(self.joint, self.true)])


def _camera_pose(level: tuple[float, float], pitch: float, roll: float, bob: float,
                 pivot: float) -> CameraPose:
    h, beta = level
    c, s = math.cos(pitch), math.sin(pitch)
    x = pivot * c + h * s - pivot                 # the body pitched about the pivot line
    z = -pivot * s + h * c + bob
    cr, sr = math.cos(roll), math.sin(roll)      # and rolled about the robot's x axis
    y, z = -z * sr, z * cr
    if not z > 0:
        raise ValueError(f"the camera would be at height {z!r} mm: the sway or the lift is too "
                         "large for this body")
    rot = rot_x(roll) @ rot_y_righthanded(beta + pitch)
    return pose_from_rotation(rot, height=z, x=x, y=y)


def walk(body: Body, gait: Gait, *, duration: float, fps: float, rng: np.random.Generator,
         lift: float = 0.0, lift_start: float = 1.0, lift_ramp: float = 1.0,
         head_tilt=None) -> WalkTrace:
    """The true and the joint-based camera pose of a swaying robot, frame by frame (module docs).

    Parameters
    ----------
    body : Body
        Where the camera sits (:data:`AIBO`, :data:`HUMANOID` or your own :class:`Body`).
    gait : Gait
        The sway and the joint errors (:data:`AIBO_STANDING`, :data:`AIBO_WALKING`,
        :data:`HUMANOID_WALKING`, or a :class:`Gait`).
    duration : float
        Seconds, > 0 (at most 1e5).
    fps : float
        Frames per second, > 0 (30 for the Aibo and the Nao, 5 for the A-series, appendix B;
        at most 1e4); ``round(duration * fps)`` must be 1 to :data:`MAX_FRAMES`.
    rng : numpy.random.Generator
        The random generator: the sway's phases, the contacts, the neck noise.
    lift : float, optional
        Unseen body pitch (rad, in [-pi/3, pi/3]; positive: nose down, as with the rear legs
        lifted), ramped in from ``lift_start`` over ``lift_ramp`` seconds (both >= 0).
        0 by default.
    lift_start : float, optional
        When the lift begins, s, in [0, 1e5]; 1 by default.
    lift_ramp : float, optional
        How long the lift takes to ramp in (smoothly), s, in [0, 1e5]; 0 applies it at once
        at ``lift_start``. 1 by default.
    head_tilt : array_like, shape (n,), optional
        Optional commanded head tilt per frame (rad, ``round(duration * fps)`` values in
        [-1.4, 1.4]), e.g. a head that tracks the ball; default ``body.head_tilt`` throughout.

    Returns
    -------
    WalkTrace
        Per frame the time, the true and the joint-based camera poses and the model's pieces.

    Raises
    ------
    ValueError
        If an argument is out of range or of the wrong type (named in the message), the
        frame count is not 1 to :data:`MAX_FRAMES`, or the sway or lift would put the camera
        at or below the ground.
    """
    v.instance("body", body, Body)
    v.instance("gait", gait, Gait)
    dur = v.in_range("duration", duration, 0.0, 1e5)
    rate = v.in_range("fps", fps, 0.0, 1e4)
    if not dur > 0 or not rate > 0:
        raise ValueError(f"duration and fps must be > 0, got duration = {dur!r}, fps = {rate!r}")
    rng = v.generator("rng", rng)
    lf = v.in_range("lift", lift, -math.pi / 3, math.pi / 3)
    t0 = v.in_range("lift_start", lift_start, 0.0, 1e5)
    tr = v.in_range("lift_ramp", lift_ramp, 0.0, 1e5)
    n = int(round(dur * rate))
    if n < 1 or n > MAX_FRAMES:
        raise ValueError(f"duration * fps must give 1 to MAX_FRAMES = {MAX_FRAMES} frames, got "
                         f"{dur!r} s * {rate!r} fps")
    if head_tilt is None:
        heads = np.full(n, body.head_tilt)
    else:
        heads = v.finite_array("head_tilt", head_tilt, shape=(n,))
        if np.any(np.abs(heads) > 1.4):
            raise ValueError(f"head_tilt must lie in [-1.4, 1.4] rad, got {v.show(heads)}")
    g = gait
    t = np.arange(n) / rate
    ph_p, ph_r, ph_s = rng.uniform(0.0, 2 * math.pi, 3)
    sway_p = g.tilt_amplitude * np.sin(2 * math.pi * g.tilt_frequency * t + ph_p)
    bob = g.bob_amplitude * np.sin(2 * math.pi * g.tilt_frequency * t + ph_p)
    sway_r = g.roll_amplitude * np.sin(2 * math.pi * g.roll_frequency * t + ph_r)
    steps = np.floor(t * g.step_frequency + ph_s / (2 * math.pi)).astype(np.int64)
    steps -= steps.min()
    contact = rng.normal(0.0, g.contact_noise, int(steps.max()) + 1)[steps] \
        if g.contact_noise > 0 else np.zeros(n)
    neck_read = rng.normal(0.0, g.neck_noise, n) if g.neck_noise > 0 else np.zeros(n)
    if tr > 0:
        with np.errstate(over="ignore"):         # a tiny ramp: +-inf, clipped to the step
            x = np.clip((t - t0) / tr, 0.0, 1.0)
        ramp = x * x * (3 - 2 * x)
    else:
        ramp = (t >= t0).astype(float)
    pitch = sway_p + contact + lf * ramp
    jpitch = g.seen_fraction * sway_p
    roll = sway_r
    jroll = g.seen_fraction * sway_r
    true, joint = [], []
    for i in range(n):
        bi = body if heads[i] == body.head_tilt else replace(body, head_tilt=float(heads[i]))
        level_true = bi.level_camera(g.neck_offset)
        true.append(_camera_pose(level_true, float(pitch[i]), float(roll[i]), float(bob[i]),
                                 body.pivot))
        level_j = bi.level_camera(float(neck_read[i]))
        joint.append(_camera_pose(level_j, float(jpitch[i]), float(jroll[i]),
                                  float(g.seen_fraction * bob[i]), body.pivot))
    neck_h = np.full(n, body.neck.H) + g.seen_fraction * bob if body.neck is not None \
        else np.zeros(n)
    return WalkTrace(t=t, true=tuple(true), joint=tuple(joint), body_pitch=pitch, body_roll=roll,
                     joint_pitch=jpitch, joint_roll=jroll, joint_neck_height=neck_h)
