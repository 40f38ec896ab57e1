r"""The abstract simulator of thesis §4.3.1: a world, a path, limited view, noisy percepts.

The thesis tested its localization first "in einem speziell dafür entwickelten abstrakten
Simulator": objects (lines, pylons, robots), the robot's motion, its perception (distance and
angle to lines and goal posts), a *limited view* and *sensor noise* -- with no physical
simulation. This module is that simulator; :mod:`worldmodel.simulation.logs` records its output and
replays it into any locator (the thesis' log player).

The pieces
----------
:class:`World`
    A field (:data:`~worldmodel.core.field.SPL_2010` or
    :data:`~worldmodel.core.field.AIBO_2005`), a robot (:data:`~worldmodel.vision.robots.NAO_V3`
    or :data:`~worldmodel.vision.robots.AIBO_ERS7`) with its camera tilt and height, a ball, and
    other robots that hide what is behind them.
paths
    :func:`circle_path` (the circle of figure 4.9), :func:`waypoint_path`,
    :func:`scan_on_the_spot` (walking on the spot with the head scanning, figure 4.11): each
    returns a tuple of :class:`PathFrame` -- a true pose and a head pan per frame.
:class:`ViewModel`
    The ground footprint of the image, derived from the robot's camera.
:class:`SensorModel`, :class:`SensorNoise`
    What is reported of the visible lines and landmarks, and how it is disturbed.
:class:`OdometryNoise`
    Drift and slip of the measured odometry increments.
:class:`Kidnap` and :func:`simulate`
    Run a path through the world and return a :class:`~worldmodel.simulation.logs.Log`.
scenario builders
    :func:`circle_scenario` (fig. 4.9), :func:`aibo_pylon_line_scenario` (fig. 4.10),
    :func:`nao_goal_scan_scenario` (fig. 4.11), :func:`kidnap_scenario` (§4.2.3).

Randomness
----------
Every random draw goes through an explicit :class:`numpy.random.Generator` argument.
:func:`simulate` draws three child seeds from it first (perception, odometry, kidnapping), so
changing, say, the odometry noise leaves the percepts of the same seed unchanged. The
generator's initial state is stored in the log's metadata (``"rng_state"``), which makes
every log reproducible.

The view model (an approximation, stated)
-----------------------------------------
A ground point ``(x, y)`` in robot coordinates is *visible* iff

* its bearing relative to the head pan lies within half the horizontal opening angle,
  ``|atan2(y, x) - pan| <= fov_h / 2``, and
* its ground distance ``r = hypot(x, y)`` lies in ``[near, far]``: ``near`` is the ground
  distance of the bottom image row (pixel ``(cx, height)``), ``far`` that of the top row
  (pixel ``(cx, 0)``) if it lies below the horizon, capped by ``max_range`` (the distance up
  to which image processing detects lines: Nao 4500 mm, Aibo 2500 mm by default).

Along the central image column this is exact; away from it the true footprint of a tilted
pinhole camera is a trapezoid slightly wider at the bottom and narrower at the top, which the
annular sector ignores. Point landmarks (pylons, goal posts) count as visible when their foot
point is. The camera sits above the robot's origin (as :meth:`RobotSpec.camera` builds it).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from dataclasses import field as dc_field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.sequences import longest_true_run
from worldmodel.vision.camera import Camera
from worldmodel.core.exceptions import HorizonError
from worldmodel.core.field import (
    FIELDS, MAX_FIELD_SIZE, SPL_2010, AIBO_2005, Field, LineLandmark,
)
from worldmodel.core.geometry import (
    MAX_STEP, Pose2D, normalize_angle, relative_motion, rot_2d, wrap_angle,
)
from worldmodel.simulation.logs import LOG_VERSION, MAX_TIME, Frame, Log
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Percept,
)
from worldmodel.vision.robots import AIBO_ERS7, NAO_V3, RobotSpec

__all__ = [
    "DEFAULT_TILT", "DEFAULT_MAX_RANGE", "World", "PathFrame", "head_scan", "circle_path",
    "waypoint_path", "scan_on_the_spot", "ViewModel", "SensorNoise", "SensorModel",
    "OdometryNoise", "Kidnap", "perceive", "measure_odometry", "simulate", "circle_scenario",
    "aibo_pylon_line_scenario", "nao_goal_scan_scenario", "kidnap_scenario",
    "AIBO_PYLON_LINE_POSE", "NAO_GOAL_SCAN_POSE",
]

Array = NDArray[np.float64]

#: Default camera tilt (rad, > 0 looks down) per robot key. Nao: 0.3 rad puts the bottom image
#: row 671 mm in front of the robot and the top row above the horizon; Aibo: 0.2 rad gives a
#: nearest visible distance of 227 mm. Not from the thesis -- chosen so that both robots see
#: the field from close by to their maximum range.
DEFAULT_TILT: dict[str, float] = {"nao": 0.3, "aibo": 0.2}

#: Default detection range (mm) per robot key: the far limit of the view when the top image
#: row lies above the horizon. The Aibo's low camera and small image limit line detection
#: strongly (§4.3.3), hence the shorter range.
DEFAULT_MAX_RANGE: dict[str, float] = {"nao": 4500.0, "aibo": 2500.0}

#: The most frames (and samples) a path or a simulation may have: 10**6 (9 hours at 30 fps).
MAX_FRAMES = 1_000_000

#: The most false percepts a frame may expect (:class:`SensorModel`'s rates).
MAX_RATE = 1000.0

#: The largest relative noise of :class:`SensorNoise` (``line_d_relative``,
#: ``landmark_d_relative``): 10, a sigma ten times the distance.
MAX_RELATIVE_NOISE = 10.0

#: The finest sampling of the field lines (:class:`SensorModel`'s ``sample_step``), mm.
MIN_SAMPLE_STEP = 1.0

#: The highest camera of a simulated robot, mm (10 m; a Nao's is 460 mm).
MAX_CAMERA_HEIGHT = 1e4
#: Relative round-off allowed at the border of the view sector (:meth:`ViewModel.visible`).
BORDER_RTOL = 1e-12
#: the bound of a uniform draw with unit variance (OdometryNoise(model="uniform"))
SQRT3 = math.sqrt(3.0)


def _key_of(obj: object, table: Mapping[str, object]) -> str | None:
    for key, val in table.items():
        if val is obj:
            return key
    return None


def _rng(rng: Any) -> np.random.Generator:
    return v.generator("rng", rng)


def _jsonable(obj: Any) -> Any:
    """Plain JSON types for metadata (numpy scalars/arrays, tuples, dataclasses)."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(val) for k, val in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(x) for x in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, Pose2D):
        return [obj.x, obj.y, obj.alpha]
    return obj


# =========================================================================== the world


@dataclass(frozen=True)
class World:
    """The simulated world: field, robot and its camera, ball, other robots.

    Parameters
    ----------
    field : Field, optional
        :data:`~worldmodel.core.field.SPL_2010` (default) or
        :data:`~worldmodel.core.field.AIBO_2005`.
    robot : RobotSpec, optional
        :data:`~worldmodel.vision.robots.NAO_V3` (default) or
        :data:`~worldmodel.vision.robots.AIBO_ERS7` (any spec with opening angles and a camera
        height works).
    camera_tilt : float or None, optional
        Camera tilt in rad (> 0 looks down), in the open interval (-pi/2, pi/2); ``None``
        takes :data:`DEFAULT_TILT`.
    camera_height : float or None, optional
        Camera height in mm, in (0, 1e4] (``MAX_CAMERA_HEIGHT``); ``None`` takes the robot
        spec's (Nao 460 mm, Aibo 150 mm).
    max_range : float or None, optional
        Detection range in mm (far limit of the view, > 0); ``None`` takes
        :data:`DEFAULT_MAX_RANGE`.
    ball : tuple of float or None, optional
        Ball position ``(x, y)`` in mm, or ``None``. Recorded and drawn; it is not a
        localization percept and hides nothing.
    others : sequence of (float, float), optional
        Positions ``(x, y)`` of other robots, mm. Each is a disc of radius ``other_radius`` that
        hides the lines and landmarks behind it (a disc containing the observer is ignored).
    other_radius : float, optional
        Radius of the other robots' discs, mm (> 0, default 150).

    Raises
    ------
    ValueError
        If an argument has the wrong type or lies out of range, if the robot has no opening
        angles, if ``camera_tilt``, ``camera_height`` or ``max_range`` is ``None`` for a robot
        without a default, or if the camera sees no ground or ``max_range`` is not beyond the
        nearest visible distance (:meth:`ViewModel.from_camera`).
    """

    field: Field = SPL_2010
    robot: RobotSpec = NAO_V3
    camera_tilt: float | None = None
    camera_height: float | None = None
    max_range: float | None = None
    ball: tuple[float, float] | None = None
    others: tuple[tuple[float, float], ...] = ()
    other_radius: float = 150.0
    _view0: "ViewModel" = dc_field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        v.instance("field", self.field, Field, "a worldmodel.core.field.Field")
        v.instance("robot", self.robot, RobotSpec, "a worldmodel.vision.robots.RobotSpec")
        key = self.robot.key
        if self.robot.fov_h_deg is None or self.robot.fov_v_deg is None:
            raise ValueError(f"robot must have opening angles (the Nao or the Aibo), got "
                             f"{self.robot.name!r} whose table gives none")
        tilt = self.camera_tilt if self.camera_tilt is not None else DEFAULT_TILT.get(key)
        if tilt is None:
            raise ValueError(f"camera_tilt must be given for robot {key!r} (no default)")
        object.__setattr__(self, "camera_tilt",
                           v.in_range("camera_tilt", tilt, -math.pi / 2, math.pi / 2, closed=False))
        height = self.camera_height if self.camera_height is not None else self.robot.camera_height_mm
        if height is None:
            raise ValueError(f"camera_height must be given for robot {key!r} (no default)")
        height = v.positive_scalar("camera_height", height)
        if height > MAX_CAMERA_HEIGHT:
            raise ValueError(f"camera_height must be <= {MAX_CAMERA_HEIGHT:g} mm (a robot on the "
                             f"field), got {height!r}")
        object.__setattr__(self, "camera_height", height)
        rng_ = self.max_range if self.max_range is not None else DEFAULT_MAX_RANGE.get(key)
        if rng_ is None:
            raise ValueError(f"max_range must be given for robot {key!r} (no default)")
        object.__setattr__(self, "max_range", v.positive_scalar("max_range", rng_))
        if self.ball is not None:
            b = v.finite_array("ball", self.ball, ndim=(1,), last=2)
            object.__setattr__(self, "ball", (float(b[0]), float(b[1])))
        others = v.sequence("others", self.others, "a sequence of positions (x, y)")
        others = v.finite_array("others", others if others else np.empty((0, 2)), ndim=(2,),
                                last=2)
        object.__setattr__(self, "others", tuple((float(a), float(b)) for a, b in others))
        object.__setattr__(self, "other_radius", v.positive_scalar("other_radius", self.other_radius))
        # fails early if the camera sees no ground; the pan only turns the view about the
        # vertical, so the view at pan 0 is kept and turned (see view())
        try:
            view0 = ViewModel.from_camera(self.camera(0.0), self.max_range)
        except ValueError as exc:
            raise ValueError(f"camera_tilt = {self.camera_tilt!r}, camera_height = "
                             f"{self.camera_height!r}, max_range = {self.max_range!r}: {exc}") \
                from None
        object.__setattr__(self, "_view0", view0)

    def __repr__(self) -> str:
        return (f"World(field={self.field_key!r}, robot={self.robot_key!r}, "
                f"camera_tilt={self.camera_tilt!r}, camera_height={self.camera_height!r}, "
                f"max_range={self.max_range!r}, ball={self.ball!r}, others={self.others!r}, "
                f"other_radius={self.other_radius!r})")

    @property
    def field_key(self) -> str:
        """The key of :data:`worldmodel.core.field.FIELDS` (``"spl"``/``"aibo"``), or the
        field's name."""
        return _key_of(self.field, FIELDS) or self.field.name

    @property
    def robot_key(self) -> str:
        """The robot spec's key (``"nao"``/``"aibo"`` for the built-in robots)."""
        return self.robot.key

    def camera(self, pan: float = 0.0) -> Camera:
        """The robot's camera with the head turned by ``pan`` (rad, positive to the left).

        Parameters
        ----------
        pan : float, optional
            Head pan, rad, in [-pi, pi] (positive to the left); default 0.

        Returns
        -------
        Camera
            The robot spec's camera (:meth:`RobotSpec.camera`) at this world's
            ``camera_tilt`` and ``camera_height``.

        Raises
        ------
        ValueError
            If ``pan`` is not finite or lies outside [-pi, pi].
        """
        return self.robot.camera(tilt=self.camera_tilt, pan=pan, height=self.camera_height)

    def view(self, pan: float = 0.0) -> "ViewModel":
        """The :class:`ViewModel` of :meth:`camera` at head pan ``pan``.

        Equal to ``ViewModel.from_camera(self.camera(pan), self.max_range)`` (the pan turns the
        camera about the vertical through the robot's origin and changes no ground distance);
        computed from the view at pan 0 for speed.

        Parameters
        ----------
        pan : float, optional
            Head pan, rad, in [-pi, pi]; default 0.

        Returns
        -------
        ViewModel
            The view sector at head pan ``pan``.

        Raises
        ------
        ValueError
            If ``pan`` is not finite or lies outside [-pi, pi].
        """
        return self._view0.with_pan(v.in_range("pan", pan, -math.pi, math.pi))

    def occluded(self, pose: Pose2D, points_world: ArrayLike) -> NDArray[np.bool_]:
        """Which world points are hidden from ``pose`` by another robot's disc.

        A point is hidden if the segment from the robot to it passes within ``other_radius``
        of another robot's position (discs containing the observer are ignored).

        Parameters
        ----------
        pose : Pose2D
            The observing robot's pose (mm, rad); only its position is used.
        points_world : array_like
            ``(N, 2)`` points in world coordinates, mm.

        Returns
        -------
        numpy.ndarray of bool
            ``(N,)``: True where the point is hidden (all False without other robots).

        Raises
        ------
        ValueError
            If ``pose`` is not a :class:`Pose2D` or ``points_world`` is not a finite ``(N, 2)``
            array.
        """
        v.instance("pose", pose, Pose2D)
        p = v.finite_array("points_world", points_world, ndim=(2,), last=2)
        hidden = np.zeros(len(p), dtype=bool)
        o = np.array([pose.x, pose.y])
        seg = p - o
        seg_len2 = np.einsum("ij,ij->i", seg, seg)
        for cx, cy in self.others:
            c = np.array([cx, cy]) - o
            if c @ c <= self.other_radius ** 2:
                continue
            with np.errstate(invalid="ignore", divide="ignore"):
                s = np.where(seg_len2 > 0, (seg @ c) / seg_len2, 0.0)
            s = np.clip(s, 0.0, 1.0)
            closest = seg * s[:, None] - c
            hidden |= np.einsum("ij,ij->i", closest, closest) < self.other_radius ** 2
        return hidden

    def describe(self) -> dict[str, Any]:
        """The world as JSON-ready metadata.

        Returns
        -------
        dict
            ``field`` and ``robot`` (their keys), ``camera_tilt`` (rad), ``camera_height`` and
            ``max_range`` (mm), ``ball`` (``[x, y]`` mm or None), ``others`` (a list of
            ``[x, y]``, mm) and ``other_radius`` (mm).
        """
        return {"field": self.field_key, "robot": self.robot_key,
                "camera_tilt": self.camera_tilt, "camera_height": self.camera_height,
                "max_range": self.max_range,
                "ball": list(self.ball) if self.ball is not None else None,
                "others": [list(o) for o in self.others], "other_radius": self.other_radius}


# =========================================================================== the view


@dataclass(frozen=True)
class ViewModel:
    """The limited view: an annular sector on the ground, in robot coordinates.

    See the module docstring for the derivation and its approximation.

    Parameters
    ----------
    fov_h : float
        Horizontal opening angle (rad) of the camera, in the open interval (0, pi).
    near, far : float
        Ground distances (mm) of the nearest and farthest visible ground points,
        ``0 <= near < far``.
    pan : float, optional
        Head pan (rad): the sector is centred on bearing ``pan`` (stored normalized to
        (-pi, pi]); default 0.

    Raises
    ------
    ValueError
        If ``fov_h`` lies outside (0, pi), ``near`` is negative, ``near >= far``, or a value
        is not finite.
    """

    fov_h: float
    near: float
    far: float
    pan: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "fov_h", v.in_range("fov_h", self.fov_h, 0.0, math.pi, closed=False))
        near = v.positive_scalar("near", self.near, allow_zero=True)
        far = v.positive_scalar("far", self.far)
        if near >= far:
            raise ValueError(f"near must be < far, got near={near!r}, far={far!r}")
        object.__setattr__(self, "near", near)
        object.__setattr__(self, "far", far)
        object.__setattr__(self, "pan", float(normalize_angle(v.finite_scalar("pan", self.pan))))

    @classmethod
    def from_camera(cls, camera: Camera, max_range: float) -> "ViewModel":
        """The view of ``camera``: its opening angle, pan and ground distances.

        The ground distances are those of the bottom and top pixel of the central image
        column (the top capped by ``max_range``; ``max_range`` itself if the top pixel lies
        above the horizon).

        Parameters
        ----------
        camera : Camera
            The robot's camera (:meth:`World.camera`).
        max_range : float
            Detection range, mm (> 0).

        Returns
        -------
        ViewModel
            The view sector of the camera.

        Raises
        ------
        ValueError
            If ``camera`` is not a :class:`Camera` or ``max_range`` not positive, if the bottom
            image row lies above the horizon (the camera sees no ground) or ``max_range`` is
            not beyond the nearest visible distance.
        """
        v.instance("camera", camera, Camera, "a worldmodel.vision.camera.Camera")
        mr = v.positive_scalar("max_range", max_range)
        k = camera.intrinsics
        try:
            bottom = camera.ground_point(np.array([k.cx, float(k.height)]))
        except HorizonError:
            raise ValueError(f"the camera sees no ground: its bottom image row lies above the "
                             f"horizon (tilt={camera.pose.tilt!r})") from None
        near = math.hypot(bottom[0], bottom[1])
        try:
            top = camera.ground_point(np.array([k.cx, 0.0]))
            far = min(math.hypot(top[0], top[1]), mr)
        except HorizonError:
            far = mr
        if far <= near:
            raise ValueError(f"max_range must exceed the nearest visible ground distance "
                             f"{near:.1f} mm, got {mr!r}")
        return cls(k.fov_h, near, far, camera.pose.pan)

    def with_pan(self, pan: float) -> "ViewModel":
        """The same view with the head turned to ``pan``.

        Parameters
        ----------
        pan : float
            Head pan, rad (normalized to (-pi, pi]).

        Returns
        -------
        ViewModel
            A copy with ``pan`` replaced.

        Raises
        ------
        ValueError
            If ``pan`` is not finite.
        """
        return replace(self, pan=pan)

    def relative_bearing(self, points: ArrayLike) -> Array:
        """Bearing of robot-frame points relative to the head pan, in (-pi, pi].

        Parameters
        ----------
        points : array_like
            A point ``(2,)`` or points ``(N, 2)`` in robot coordinates, mm.

        Returns
        -------
        numpy.ndarray
            The relative bearings, rad in (-pi, pi], shape ``()`` or ``(N,)``.

        Raises
        ------
        ValueError
            If ``points`` is not a finite array of shape ``(2,)`` or ``(N, 2)``.
        """
        p = v.finite_array("points", points, ndim=(1, 2), last=2)
        return np.asarray(normalize_angle(np.arctan2(p[..., 1], p[..., 0]) - self.pan))

    def visible(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Whether ground points ``(2,)`` or ``(N, 2)`` in robot coordinates lie in the view.

        The sector is closed, and a point on its border counts as in view up to round-off
        (``BORDER_RTOL``): the end point of a line clipped to the border is computed with an
        error of an ulp or so and must not fall out of the view it was clipped to.

        Parameters
        ----------
        points : array_like
            A point ``(2,)`` or points ``(N, 2)`` in robot coordinates, mm.

        Returns
        -------
        numpy.ndarray of bool
            Whether each point lies in the view, shape ``()`` or ``(N,)``.

        Raises
        ------
        ValueError
            If ``points`` is not a finite array of shape ``(2,)`` or ``(N, 2)``.
        """
        p = v.finite_array("points", points, ndim=(1, 2), last=2)
        r = np.hypot(p[..., 0], p[..., 1])
        rel = wrap_angle(np.arctan2(p[..., 1], p[..., 0]) - self.pan)
        tol = BORDER_RTOL
        return ((np.abs(rel) <= self.fov_h / 2 * (1 + tol) + tol) & (r >= self.near * (1 - tol))
                & (r <= self.far * (1 + tol)))

    def footprint(self, n: int = 24) -> Array:
        """The sector's outline as a closed polygon ``(2n + 3, 2)`` in robot coordinates.

        Parameters
        ----------
        n : int, optional
            Number of segments of each arc, 1 to ``MAX_FRAMES`` (default 24).

        Returns
        -------
        numpy.ndarray
            ``(2n + 3, 2)`` vertices, mm: the far arc (``n + 1`` points), the near arc back
            (``n + 1`` points), and the first vertex again.

        Raises
        ------
        ValueError
            If ``n`` is not an integer in [1, ``MAX_FRAMES``].
        """
        n = v.integer("n", n, minimum=1, maximum=MAX_FRAMES)
        a = self.pan + np.linspace(-self.fov_h / 2, self.fov_h / 2, n + 1)
        outer = self.far * np.stack((np.cos(a), np.sin(a)), axis=-1)
        inner = self.near * np.stack((np.cos(a[::-1]), np.sin(a[::-1])), axis=-1)
        return np.vstack((outer, inner, outer[:1]))

    def sample(self, rng: np.random.Generator, n: int = 1) -> Array:
        """``n`` points uniformly distributed (by area) in the view, robot coordinates.

        Parameters
        ----------
        rng : numpy.random.Generator
            Source of the random draws.
        n : int, optional
            Number of points, 0 to ``MAX_FRAMES`` (default 1).

        Returns
        -------
        numpy.ndarray
            ``(n, 2)`` points in robot coordinates, mm.

        Raises
        ------
        ValueError
            If ``rng`` is not a :class:`numpy.random.Generator` or ``n`` is not an integer in
            [0, ``MAX_FRAMES``].
        """
        g = _rng(rng)
        n = v.integer("n", n, minimum=0, maximum=MAX_FRAMES)
        r = np.sqrt(g.uniform(self.near ** 2, self.far ** 2, n))
        a = self.pan + g.uniform(-self.fov_h / 2, self.fov_h / 2, n)
        return np.stack((r * np.cos(a), r * np.sin(a)), axis=-1)


# =========================================================================== paths


@dataclass(frozen=True)
class PathFrame:
    """One frame of a path: the robot's true pose and its head pan (rad).

    Parameters
    ----------
    pose : Pose2D
        The robot's true pose (mm, rad).
    pan : float, optional
        Head pan, rad, in [-pi, pi] (default 0).

    Raises
    ------
    ValueError
        If ``pose`` is not a :class:`Pose2D` or ``pan`` lies outside [-pi, pi].
    """

    pose: Pose2D
    pan: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.pose, Pose2D):
            raise ValueError(f"pose must be a Pose2D, got {type(self.pose).__name__}")
        object.__setattr__(self, "pan", v.in_range("pan", self.pan, -math.pi, math.pi))


def head_scan(n_frames: int, amplitude: float, period: float, phase: float = 0.0) -> Array:
    r"""Head pans of a scanning head: ``amplitude * sin(2 pi k / period + phase)``, k = 0..n-1.

    ``amplitude`` in [0, pi] rad, ``period`` > 0 frames.

    Parameters
    ----------
    n_frames : int
        Number of frames ``n``, 1 to ``MAX_FRAMES``.
    amplitude : float
        Amplitude of the scan, rad, in [0, pi].
    period : float
        Period of the scan, frames (> 0).
    phase : float, optional
        Phase at frame 0, rad (default 0).

    Returns
    -------
    numpy.ndarray
        ``(n_frames,)`` head pans, rad, in [-amplitude, amplitude].

    Raises
    ------
    ValueError
        If an argument lies out of range or is not finite, or if the pans are not finite
        (a tiny ``period``).
    """
    n = v.integer("n_frames", n_frames, minimum=1, maximum=MAX_FRAMES)
    amp = v.in_range("amplitude", amplitude, 0.0, math.pi)
    per = v.positive_scalar("period", period)
    ph = v.finite_scalar("phase", phase)
    with np.errstate(over="ignore", invalid="ignore"):
        out = amp * np.sin(2 * math.pi * np.arange(n) / per + ph)
    return v.finite_result(out, "the head pans", period=per, phase=ph)


def _pans(n: int, pan_amplitude: Any, pan_period: Any, phase: float = 0.0,
          period_name: str = "pan_period") -> Array:
    """:func:`head_scan` for a path, its arguments named as the path's parameters."""
    amp = v.in_range("pan_amplitude", pan_amplitude, 0.0, math.pi)
    per = v.positive_scalar(period_name, pan_period)
    if not amp:
        return np.zeros(n)
    try:
        return head_scan(n, amp, per, phase)
    except ValueError:
        raise ValueError(f"{period_name} = {per!r} is too small: the head pans are not "
                         "finite") from None


def circle_path(centre: ArrayLike, radius: float, n_frames: int, speed: float | None = None,
                *, start_angle: float = -math.pi / 2, clockwise: bool = False,
                pan_amplitude: float = 0.0, pan_period: float = 60.0
                ) -> tuple[PathFrame, ...]:
    """A robot walking on a circle, facing along it (the experiment of figure 4.9).

    Parameters
    ----------
    centre : array_like
        The circle's centre ``(x, y)``, mm.
    radius : float
        The circle's radius, mm (``radius > 0``).
    n_frames : int
        Number of frames, 1 to ``MAX_FRAMES``.
    speed : float or None, optional
        Arc length per frame, mm (> 0); ``None``: one lap in ``n_frames`` frames.
    start_angle : float, optional
        Polar angle (about the centre) of the first pose, rad; default -pi/2 (below the centre,
        facing +x for a counter-clockwise walk).
    clockwise : bool, optional
        Walk direction (default False); the heading is the tangent direction (+-pi/2 from the
        polar angle).
    pan_amplitude, pan_period : float, optional
        Head scanning as in :func:`head_scan` (default: head straight): amplitude in rad,
        in [0, pi] (default 0), period in frames, > 0 (default 60).

    Returns
    -------
    tuple of PathFrame
        ``n_frames`` frames: the poses on the circle (mm, rad) and the head pans.

    Raises
    ------
    ValueError
        If an argument lies out of range or is not finite, or the circle's poses overflow.
    """
    c = v.finite_array("centre", centre, ndim=(1,), last=2)
    r = v.positive_scalar("radius", radius)
    n = v.integer("n_frames", n_frames, minimum=1, maximum=MAX_FRAMES)
    step = 2 * math.pi * r / n if speed is None else v.positive_scalar("speed", speed)
    sign = -1.0 if v.flag("clockwise", clockwise) else 1.0
    a0 = v.finite_scalar("start_angle", start_angle)
    pans = _pans(n, pan_amplitude, pan_period)
    with np.errstate(over="ignore", invalid="ignore"):
        phi = a0 + sign * np.arange(n) * step / r
    v.finite_result(phi, "the polar angles of the circle", radius=r, speed=speed)
    try:
        return tuple(PathFrame(Pose2D(c[0] + r * math.cos(p), c[1] + r * math.sin(p),
                                      p + sign * math.pi / 2), float(pan))
                     for p, pan in zip(phi, pans))
    except ValueError:                   # a position beyond the float range
        raise ValueError(f"centre = {v.show(c)} and radius = {r!r}: the circle's poses are "
                         "not finite (floating-point overflow)") from None


def waypoint_path(waypoints: ArrayLike, step: float, *, pan_amplitude: float = 0.0,
                  pan_period: float = 60.0) -> tuple[PathFrame, ...]:
    """Walk along a polyline at ``step`` mm per frame, facing the direction of travel.

    Frames are at arc lengths ``0, step, 2 step, ...`` and at the last waypoint; at a vertex the
    heading is that of the segment that starts there (the robot turns on the spot).

    Parameters
    ----------
    waypoints : array_like
        ``(N, 2)`` positions, mm, N >= 2, consecutive ones distinct.
    step : float
        Distance per frame, mm (> 0); the path may have at most ``MAX_FRAMES`` frames.
    pan_amplitude, pan_period : float, optional
        Head scanning as in :func:`head_scan` (default: head straight): amplitude in rad,
        in [0, pi] (default 0), period in frames, > 0 (default 60).

    Returns
    -------
    tuple of PathFrame
        The frames along the polyline: poses (mm, rad) and head pans; the last one at the last
        waypoint.

    Raises
    ------
    ValueError
        If ``waypoints`` has fewer than 2 points, repeats a point in sequence or is so long
        that its length overflows, if ``step`` gives more than ``MAX_FRAMES`` frames, or if an
        argument lies out of range.
    """
    w = v.finite_array("waypoints", waypoints, ndim=(2,), last=2)
    if len(w) < 2:
        raise ValueError(f"waypoints must hold at least 2 points, got {len(w)}")
    st = v.positive_scalar("step", step)
    with np.errstate(over="ignore", invalid="ignore"):
        seg = np.diff(w, axis=0)
        lengths = np.hypot(seg[:, 0], seg[:, 1])
    if not math.isfinite(float(np.sum(lengths))):
        raise ValueError(f"waypoints are too far apart: the path's length overflows, got "
                         f"{v.show(w)}")
    if float(np.sum(lengths)) / st >= MAX_FRAMES:
        raise ValueError(f"step = {st!r} gives more than MAX_FRAMES = {MAX_FRAMES} frames along "
                         f"the waypoints (a path of {float(np.sum(lengths)):.3g} mm)")
    if np.any(lengths == 0):
        i = int(np.flatnonzero(lengths == 0)[0])
        raise ValueError(f"waypoints must be distinct in sequence, got waypoints[{i}] == "
                         f"waypoints[{i + 1}] = {w[i].tolist()}")
    cum = np.concatenate(([0.0], np.cumsum(lengths)))
    total = cum[-1]
    s = np.arange(0.0, total, st) if total > 0 else np.array([0.0])
    if len(s) == 0 or total - s[-1] > 1e-9:
        s = np.append(s, total)
    idx = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    frac = (s - cum[idx]) / lengths[idx]
    pts = w[idx] + frac[:, None] * seg[idx]
    pts[-1] = w[-1]
    heads = np.arctan2(seg[idx, 1], seg[idx, 0])
    n = len(s)
    pans = _pans(n, pan_amplitude, pan_period)
    return tuple(PathFrame(Pose2D(p[0], p[1], a), float(pan)) for p, a, pan in zip(pts, heads, pans))


def scan_on_the_spot(pose: Pose2D, n_frames: int, pan_amplitude: float = 1.0,
                     period: float = 60.0, phase: float = 0.0) -> tuple[PathFrame, ...]:
    """Walking on the spot with the head scanning (figure 4.11).

    A fixed pose, pans of :func:`head_scan` (``pan_amplitude`` rad, ``period`` frames).

    Parameters
    ----------
    pose : Pose2D
        The fixed pose (mm, rad).
    n_frames : int
        Number of frames, 1 to ``MAX_FRAMES``.
    pan_amplitude : float, optional
        Amplitude of the head scan, rad, in [0, pi] (default 1).
    period : float, optional
        Period of the head scan, frames (> 0, default 60).
    phase : float, optional
        Phase of the head scan at frame 0, rad (default 0).

    Returns
    -------
    tuple of PathFrame
        ``n_frames`` frames, all at ``pose``, with the head pans.

    Raises
    ------
    ValueError
        If ``pose`` is not a :class:`Pose2D` or another argument lies out of range or is not
        finite.
    """
    v.instance("pose", pose, Pose2D)
    n = v.integer("n_frames", n_frames, minimum=1, maximum=MAX_FRAMES)
    ph = v.finite_scalar("phase", phase)
    v.positive_scalar("period", period)
    pans = _pans(n, pan_amplitude, period, ph, "period")
    return tuple(PathFrame(pose, float(p)) for p in pans)


# =========================================================================== perception


@dataclass(frozen=True)
class SensorNoise:
    r"""Noise on the percept parameters.

    ``model``:

    * ``"none"`` -- exact percepts;
    * ``"gaussian"`` -- each parameter gets independent normal noise with the standard
      deviation below (the default);
    * ``"uniform"`` -- each parameter gets independent noise uniform in ``[-b, b]`` with ``b``
      the number below: bounded noise, for tests that need every error within epsilon.

    The numbers (a standard deviation or a bound, each >= 0) are the parameters after
    ``model`` below.

    With ``"uniform"`` the defaults lie inside the default
    :class:`worldmodel.localization.percepts.Tolerances` for distances up to 6 m, so the percept
    constraints of exact data are consistent with the true pose.

    Parameters
    ----------
    model : {"none", "gaussian", "uniform"}, optional
        The noise model (default ``"gaussian"``), as above.
    line_d, line_d_relative : float, optional
        Distance ``d`` of a line: ``line_d + line_d_relative * d`` (mm; grows with distance).
        Default 30 mm + 2 %. A noisy ``d`` below 0 is clipped to 0.
    line_beta : float, optional
        Direction ``beta`` of a line, rad (default 0.05).
    line_t : float, optional
        Each end ``t_min``, ``t_max`` independently, mm (default 50); the two are re-sorted.
    landmark_d, landmark_d_relative : float, optional
        Landmark distance: ``landmark_d + landmark_d_relative * distance``
        (default 50 mm + 5 %); clipped to >= 1 mm.
    landmark_beta : float, optional
        Landmark bearing, rad (default 0.03).

    Raises
    ------
    ValueError
        If ``model`` is not one of the three or a number is not finite or out of its range:
        the lengths ``line_d``, ``line_t``, ``landmark_d`` in [0, ``MAX_FIELD_SIZE``] (1e6
        mm), the relative ones in [0, ``MAX_RELATIVE_NOISE``] (10), the angles in [0, 2 pi].
    """

    model: Literal["none", "gaussian", "uniform"] = "gaussian"
    line_d: float = 30.0
    line_d_relative: float = 0.02
    line_beta: float = 0.05
    line_t: float = 50.0
    landmark_d: float = 50.0
    landmark_d_relative: float = 0.05
    landmark_beta: float = 0.03

    def __post_init__(self) -> None:
        v.choice("model", self.model, ("none", "gaussian", "uniform"))
        for names, hi, unit in ((("line_d", "line_t", "landmark_d"), MAX_FIELD_SIZE,
                                 " mm (MAX_FIELD_SIZE)"),
                                (("line_d_relative", "landmark_d_relative"), MAX_RELATIVE_NOISE,
                                 " (MAX_RELATIVE_NOISE)"),
                                (("line_beta", "landmark_beta"), 2 * math.pi, " rad (2 pi)")):
            for name in names:
                x = v.positive_scalar(name, getattr(self, name), allow_zero=True)
                if x > hi:
                    raise ValueError(f"{name} must lie in [0, {hi:g}]{unit}, got {x!r}")
                object.__setattr__(self, name, x)

    def line_d_scale(self, d: float) -> float:
        """The sigma (or bound) of the distance of a line at distance ``d``.

        Parameters
        ----------
        d : float
            Distance of the line, mm (>= 0).

        Returns
        -------
        float
            ``line_d + line_d_relative * d``, mm.

        Raises
        ------
        ValueError
            If ``d`` is negative or not finite, or the result overflows.
        """
        dd = v.positive_scalar("d", d, allow_zero=True)
        return v.finite_result(self.line_d + self.line_d_relative * dd, "the sigma", d=dd)

    def landmark_d_scale(self, distance: float) -> float:
        """The sigma (or bound) of a landmark distance ``distance``.

        Parameters
        ----------
        distance : float
            Distance of the landmark, mm (>= 0).

        Returns
        -------
        float
            ``landmark_d + landmark_d_relative * distance``, mm.

        Raises
        ------
        ValueError
            If ``distance`` is negative or not finite, or the result overflows.
        """
        dd = v.positive_scalar("distance", distance, allow_zero=True)
        return v.finite_result(self.landmark_d + self.landmark_d_relative * dd,
                               "the sigma", distance=dd)

    def _draw(self, rng: np.random.Generator, scales: ArrayLike) -> Array:
        s = np.asarray(scales, dtype=float)
        if self.model == "gaussian":
            return rng.normal(0.0, 1.0, s.shape) * s
        if self.model == "uniform":
            return rng.uniform(-1.0, 1.0, s.shape) * s
        return np.zeros(s.shape)

    def apply_line(self, p: LinePercept, rng: np.random.Generator) -> LinePercept:
        """A noisy copy of a line percept.

        Parameters
        ----------
        p : LinePercept
            The exact line percept.
        rng : numpy.random.Generator
            Source of the noise (four draws unless the model is ``"none"``).

        Returns
        -------
        LinePercept
            ``p`` with noise on ``d`` (clipped to >= 0 mm), ``beta`` and both ends (re-sorted),
            its ``false_positive`` flag kept; ``p`` itself for the model ``"none"``.

        Raises
        ------
        ValueError
            If ``p`` is not a :class:`LinePercept` or ``rng`` not a
            :class:`numpy.random.Generator`.
        """
        v.instance("p", p, LinePercept)
        _rng(rng)
        if self.model == "none":
            return p
        e = self._draw(rng, [self.line_d_scale(p.d), self.line_beta, self.line_t, self.line_t])
        t0, t1 = sorted((p.t_min + e[2], p.t_max + e[3]))
        return LinePercept(max(p.d + e[0], 0.0), p.beta + e[1], t0, t1, p.false_positive)

    def apply_landmark(self, p: LandmarkPercept, rng: np.random.Generator) -> LandmarkPercept:
        """A noisy copy of a landmark percept.

        Parameters
        ----------
        p : LandmarkPercept
            The exact landmark percept.
        rng : numpy.random.Generator
            Source of the noise (two draws unless the model is ``"none"``).

        Returns
        -------
        LandmarkPercept
            ``p`` with noise on its distance (clipped to >= 1 mm) and bearing, its colour,
            kind and ``false_positive`` flag kept; ``p`` itself for the model ``"none"``.

        Raises
        ------
        ValueError
            If ``p`` is not a :class:`LandmarkPercept` or ``rng`` not a
            :class:`numpy.random.Generator`.
        """
        v.instance("p", p, LandmarkPercept)
        _rng(rng)
        if self.model == "none":
            return p
        e = self._draw(rng, [self.landmark_d_scale(p.distance), self.landmark_beta])
        return LandmarkPercept(p.colour, max(p.distance + e[0], 1.0), p.bearing + e[1], p.kind,
                               p.false_positive)


@dataclass(frozen=True)
class SensorModel:
    """The robot's sensor model: what it reports of what it sees, as the percepts of
    :mod:`worldmodel.localization.percepts` (with noise, misses and false lines).

    Parameters
    ----------
    noise : SensorNoise, optional
        The :class:`SensorNoise` (default: gaussian with its default sigmas).
    sample_step : float, optional
        Field lines are sampled every ``sample_step`` mm (in [``MIN_SAMPLE_STEP``,
        ``MAX_FIELD_SIZE``] = [1, 1e6], default 20); the longest contiguous run of visible,
        unoccluded samples is the seen part. The samples of all lines must not exceed
        ``MAX_FRAMES``.
    min_line_length : float, optional
        Seen parts shorter than this (mm, >= 0, default 150) are not reported.
    include_circle : bool, optional
        Report chords of the centre circle as lines (default True, so that the percepts
        match :attr:`worldmodel.core.field.Field.lines`).
    line_detection, landmark_detection : float, optional
        Probability that a visible line / landmark is reported, in [0, 1] (default 1: no
        misses).
    false_line_rate : float, optional
        Expected number of spurious lines per frame (Poisson; in [0, 1000], default 0). A
        spurious line is a random segment (length uniform in ``false_line_length``) around a
        random point of the view, cut to the view, flagged ``false_positive=True`` -- the
        "Linien, die so nicht vorhanden sind" of the Nao experiment (§4.3.4). It gets no
        further noise.
    false_line_length : tuple of float, optional
        ``(min, max)`` length of spurious lines, mm, ``0 < min <= max`` (default 300, 1500).
    false_landmark_rate : float, optional
        Expected number of spurious landmark percepts per frame (in [0, 1000], default 0): a
        random colour of the field's landmarks at a random point of the view.

    Raises
    ------
    ValueError
        If ``noise`` is not a :class:`SensorNoise` or another field has the wrong type or lies
        out of range.
    """

    noise: SensorNoise = dc_field(default_factory=SensorNoise)
    sample_step: float = 20.0
    min_line_length: float = 150.0
    include_circle: bool = True
    line_detection: float = 1.0
    landmark_detection: float = 1.0
    false_line_rate: float = 0.0
    false_line_length: tuple[float, float] = (300.0, 1500.0)
    false_landmark_rate: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.noise, SensorNoise):
            raise ValueError(f"noise must be a SensorNoise, got {type(self.noise).__name__}")
        step = v.positive_scalar("sample_step", self.sample_step)
        if not MIN_SAMPLE_STEP <= step <= MAX_FIELD_SIZE:
            raise ValueError(f"sample_step must lie in [{MIN_SAMPLE_STEP:g}, {MAX_FIELD_SIZE:g}] "
                             f"mm (MIN_SAMPLE_STEP, MAX_FIELD_SIZE), got {step!r}")
        object.__setattr__(self, "sample_step", step)
        object.__setattr__(self, "min_line_length",
                           v.positive_scalar("min_line_length", self.min_line_length, allow_zero=True))
        object.__setattr__(self, "include_circle", v.flag("include_circle", self.include_circle))
        for name in ("line_detection", "landmark_detection"):
            object.__setattr__(self, name, v.in_range(name, getattr(self, name), 0.0, 1.0))
        for name in ("false_line_rate", "false_landmark_rate"):
            rate = v.positive_scalar(name, getattr(self, name), allow_zero=True)
            if rate > MAX_RATE:
                raise ValueError(f"{name} must be <= {MAX_RATE:g} (expected false percepts per "
                                 f"frame), got {rate!r}")
            object.__setattr__(self, name, rate)
        lo_hi = v.finite_array("false_line_length", self.false_line_length, ndim=(1,), last=2)
        if not 0 < lo_hi[0] <= lo_hi[1]:
            raise ValueError(f"false_line_length must be (min, max) with 0 < min <= max, got "
                             f"{tuple(lo_hi.tolist())}")
        object.__setattr__(self, "false_line_length", (float(lo_hi[0]), float(lo_hi[1])))

    @classmethod
    def exact(cls, **changes: Any) -> "SensorModel":
        """Noise-free perception: no noise, no misses, no false positives (§4.3.1, fig. 4.6 a).

        Parameters
        ----------
        **changes : Any
            Other fields of :class:`SensorModel` to set (not ``noise``).

        Returns
        -------
        SensorModel
            The perception with ``SensorNoise(model="none")`` and ``changes``.

        Raises
        ------
        ValueError
            If a changed field lies out of range.
        """
        return cls(noise=SensorNoise(model="none"), **changes)

    def describe(self) -> dict[str, Any]:
        """The perception model as JSON-ready metadata.

        Returns
        -------
        dict
            The fields by name, the noise as a nested dict of its fields, tuples as lists.
        """
        return _jsonable(asdict(self))


class _LineSamples:
    """The field lines sampled once: points, their line index and parameter."""

    def __init__(self, fld: Field, step: float, include_circle: bool) -> None:
        self.field = fld
        self.lines: list[LineLandmark] = [ln for ln in fld.lines
                                          if include_circle or ln.kind != "circle"]
        pts, ts, bounds = [], [], [0]
        total = sum(max(2, math.ceil(ln.length / step) + 1) for ln in self.lines)
        if total > MAX_FRAMES:
            raise ValueError(f"sample_step = {step!r} mm samples the field's lines at {total} "
                             f"points, more than MAX_FRAMES = {MAX_FRAMES}: take a larger step")
        for ln in self.lines:
            n = max(2, math.ceil(ln.length / step) + 1)
            t = np.linspace(ln.t_min, ln.t_max, n)
            ts.append(t)
            pts.append(ln.point(t))
            bounds.append(bounds[-1] + n)
        self.points = np.vstack(pts)
        self.t = np.concatenate(ts)
        self.bounds = bounds


_SAMPLES: dict[tuple[int, float, bool], _LineSamples] = {}


def _samples(fld: Field, step: float, include_circle: bool) -> _LineSamples:
    key = (id(fld), step, include_circle)
    got = _SAMPLES.get(key)
    if got is None or got.field is not fld:
        got = _LineSamples(fld, step, include_circle)
        if len(_SAMPLES) > 32:
            _SAMPLES.clear()
        _SAMPLES[key] = got
    return got


def _to_local(pose: Pose2D, pts: Array) -> Array:
    return (pts - np.array([pose.x, pose.y])) @ rot_2d(pose.alpha)


def _exact_percepts(world: World, pose: Pose2D, view: ViewModel, perception: SensorModel
                    ) -> tuple[list[LinePercept], list[LandmarkPercept]]:
    smp = _samples(world.field, perception.sample_step, perception.include_circle)
    local = _to_local(pose, smp.points)
    vis = view.visible(local)
    if world.others and vis.any():
        vis &= ~world.occluded(pose, smp.points)
    lines: list[LinePercept] = []
    for i, ln in enumerate(smp.lines):
        a, b = smp.bounds[i], smp.bounds[i + 1]
        run = longest_true_run(vis[a:b])
        if run is None:
            continue
        ta, tb = smp.t[a + run[0]], smp.t[a + run[1] - 1]
        if tb - ta < perception.min_line_length or tb <= ta:
            continue
        part = replace(ln, t_min=float(ta), t_max=float(tb))
        d, beta, t0, t1 = part.local(pose.x, pose.y, pose.alpha)
        lines.append(LinePercept(float(d), float(beta), float(t0), float(t1)))
    marks: list[LandmarkPercept] = []
    lms = world.field.landmarks
    if lms:
        pos = np.array([[lm.x, lm.y] for lm in lms])
        loc = _to_local(pose, pos)
        ok = view.visible(loc)
        if world.others:
            ok &= ~world.occluded(pose, pos)
        for lm, q, seen in zip(lms, loc, ok):
            if seen:
                marks.append(LandmarkPercept(lm.colour, float(math.hypot(q[0], q[1])),
                                             float(math.atan2(q[1], q[0])), lm.kind))
    return lines, marks


def _false_line(view: ViewModel, perception: SensorModel, rng: np.random.Generator
                ) -> LinePercept | None:
    lo, hi = perception.false_line_length
    for _ in range(10):
        c = view.sample(rng, 1)[0]
        phi = rng.uniform(-math.pi, math.pi)
        length = rng.uniform(lo, hi)
        u = np.array([math.cos(phi), math.sin(phi)])
        n = max(2, math.ceil(length / perception.sample_step) + 1)
        s = np.linspace(-length / 2, length / 2, n)
        pts = c + s[:, None] * u
        run = longest_true_run(view.visible(pts))
        if run is None:
            continue
        q1, q2 = pts[run[0]], pts[run[1] - 1]
        if s[run[1] - 1] - s[run[0]] >= max(perception.min_line_length, 1e-6):
            return LinePercept.from_points(q1, q2, false_positive=True)
    return None


def perceive(world: World, pose: Pose2D, pan: float, perception: SensorModel,
             rng: np.random.Generator) -> tuple[Percept, ...]:
    """What the robot at ``pose`` with head pan ``pan`` reports: lines, landmarks, false ones.

    Order: the seen field lines (in the order of ``field.lines``), the seen landmarks (order
    of ``field.landmarks``), spurious lines, spurious landmarks. Missed percepts are dropped
    (probabilities ``line_detection``/``landmark_detection``), then noise is applied.

    The exact line percept of a seen part ``[t_a, t_b]`` of a field line is
    :meth:`LineLandmark.local` of that part; it equals :meth:`LinePercept.from_points` of the
    part's end points in robot coordinates.

    Parameters
    ----------
    world : World
        The simulated world.
    pose : Pose2D
        The robot's true pose, mm and rad.
    pan : float
        Head pan, rad, in [-pi, pi].
    perception : SensorModel
        What is reported and how it is disturbed.
    rng : numpy.random.Generator
        Source of the misses, the noise and the false percepts.

    Returns
    -------
    tuple of Percept
        The :class:`LinePercept` and :class:`LandmarkPercept` of this frame, in the order
        above.

    Raises
    ------
    ValueError
        If an argument has the wrong type or ``pan`` lies outside [-pi, pi].
    """
    if not isinstance(world, World):
        raise ValueError(f"world must be a World, got {type(world).__name__}")
    if not isinstance(pose, Pose2D):
        raise ValueError(f"pose must be a Pose2D, got {type(pose).__name__}")
    if not isinstance(perception, SensorModel):
        raise ValueError(f"perception must be a SensorModel, got {type(perception).__name__}")
    g = _rng(rng)
    view = world.view(pan)
    lines, marks = _exact_percepts(world, pose, view, perception)
    noise = perception.noise
    out: list[Percept] = []
    for p in lines:
        if perception.line_detection < 1.0 and g.random() >= perception.line_detection:
            continue
        out.append(noise.apply_line(p, g))
    for m in marks:
        if perception.landmark_detection < 1.0 and g.random() >= perception.landmark_detection:
            continue
        out.append(noise.apply_landmark(m, g))
    if perception.false_line_rate > 0:
        for _ in range(int(g.poisson(perception.false_line_rate))):
            fl = _false_line(view, perception, g)
            if fl is not None:
                out.append(fl)
    if perception.false_landmark_rate > 0 and world.field.landmarks:
        kinds = {lm.colour: lm.kind for lm in world.field.landmarks}
        colours = sorted(kinds)
        for _ in range(int(g.poisson(perception.false_landmark_rate))):
            q = view.sample(g, 1)[0]
            col = colours[int(g.integers(len(colours)))]
            out.append(LandmarkPercept(col, float(math.hypot(q[0], q[1])),
                                       float(math.atan2(q[1], q[0])), kinds[col],  # type: ignore[arg-type]
                                       false_positive=True))
    return tuple(out)


# =========================================================================== odometry


@dataclass(frozen=True)
class OdometryNoise:
    r"""Drift and slip of the measured odometry increment (thesis appendix A.2).

    The true increment is ``relative_motion(prev, cur)`` = :math:`p^{-1}q` (the motion in the
    robot's own frame; (A.4)/(A.5) give the world-frame form). With the translation
    ``t = (dx, dy)``, ``L = |t|`` and rotation ``da`` of the true increment and independent
    standard normal draws ``n_x, n_y, n_a, n_b``:

    * slip (random, proportional):
      ``t_s = (dx (1 + slip_translation n_x), dy (1 + slip_translation n_y))``,
      ``da_s = da (1 + slip_rotation n_a) + slip_turn L n_b``;
    * drift (systematic): ``t_m = (1 + drift_scale) R(drift_angle) t_s``,
      ``da_m = da_s + drift_turn L``.

    The measured increment is ``Pose2D(t_m, da_m)``. Defaults: slip 5 % in translation and
    rotation, ``slip_turn`` 1e-4 rad/mm, no drift; :meth:`exact` has everything 0. With
    ``model="uniform"`` the draws ``n`` are uniform on ``[-sqrt(3), sqrt(3)]`` instead (the
    same standard deviation, but bounded: the slip never exceeds ``sqrt(3)`` times the
    parameters -- the odometry counterpart of bounded percept noise).

    Parameters
    ----------
    slip_translation, slip_rotation : float, optional
        Relative standard deviations (dimensionless, >= 0; default 0.05).
    slip_turn : float, optional
        Heading noise per mm walked, rad/mm (>= 0; default 1e-4).
    drift_scale : float, optional
        Relative error of the translation's length (> -1; default 0).
    drift_angle : float, optional
        Rotation of the measured translation direction, rad, in [-pi, pi] (the walk drifts
        sideways; default 0).
    drift_turn : float, optional
        Heading bias per mm walked, rad/mm (the robot believes it curves; finite, default 0).
    model : {"gaussian", "uniform"}, optional
        The distribution of the draws ``n`` (default ``"gaussian"``, standard normal;
        ``"uniform"``: uniform with unit variance, bounded by ``sqrt(3)``).

    Raises
    ------
    ValueError
        If a slip is negative, ``drift_scale <= -1``, ``drift_angle`` lies outside
        [-pi, pi], a value is not finite, or ``model`` is not one of the two.
    """

    slip_translation: float = 0.05
    slip_rotation: float = 0.05
    slip_turn: float = 1e-4
    drift_scale: float = 0.0
    drift_angle: float = 0.0
    drift_turn: float = 0.0
    model: Literal["gaussian", "uniform"] = "gaussian"

    def __post_init__(self) -> None:
        v.choice("model", self.model, ("gaussian", "uniform"))
        for name in ("slip_translation", "slip_rotation", "slip_turn"):
            object.__setattr__(self, name, v.positive_scalar(name, getattr(self, name),
                                                             allow_zero=True))
        ds = v.finite_scalar("drift_scale", self.drift_scale)
        if ds <= -1:
            raise ValueError(f"drift_scale must be > -1, got {ds!r}")
        object.__setattr__(self, "drift_scale", ds)
        object.__setattr__(self, "drift_angle",
                           v.in_range("drift_angle", self.drift_angle, -math.pi, math.pi))
        object.__setattr__(self, "drift_turn", v.finite_scalar("drift_turn", self.drift_turn))

    @classmethod
    def exact(cls, **changes: float) -> "OdometryNoise":
        """No slip and (unless given) no drift: the measured increment is the true one.

        Parameters
        ----------
        **changes : float
            Fields of :class:`OdometryNoise` to set instead (e.g. a drift).

        Returns
        -------
        OdometryNoise
            The model with the slips 0, no drift, and ``changes``.

        Raises
        ------
        ValueError
            If a changed field lies out of range.
        """
        base = dict(slip_translation=0.0, slip_rotation=0.0, slip_turn=0.0)
        base.update(changes)
        return cls(**base)

    @property
    def is_exact(self) -> bool:
        """Whether every slip and drift is 0, so the measured increment is the true one."""
        return all(getattr(self, f) == 0 for f in ("slip_translation", "slip_rotation",
                                                     "slip_turn", "drift_scale", "drift_angle",
                                                     "drift_turn"))

    def describe(self) -> dict[str, Any]:
        """The odometry model as JSON-ready metadata.

        Returns
        -------
        dict
            The seven fields by name.
        """
        return _jsonable(asdict(self))


def measure_odometry(true_increment: Pose2D, noise: OdometryNoise,
                     rng: np.random.Generator) -> Pose2D:
    """The measured increment for a true one, by the model of :class:`OdometryNoise`.

    Draws four standard normals from ``rng`` unless the model has no slip; an exact model
    returns ``true_increment`` itself.

    Parameters
    ----------
    true_increment : Pose2D
        The true increment in the robot's frame (mm, rad); unless the model is exact, a step
        of at most ``MAX_STEP`` mm.
    noise : OdometryNoise
        The odometry model.
    rng : numpy.random.Generator
        Source of the slip (used only if the model has slip).

    Returns
    -------
    Pose2D
        The measured increment (mm, rad).

    Raises
    ------
    ValueError
        If ``true_increment`` is not a :class:`Pose2D`, ``noise`` not an
        :class:`OdometryNoise`, the step is longer than ``MAX_STEP`` (inexact model), or
        ``rng`` is not a :class:`numpy.random.Generator` when slip is drawn.
    """
    v.instance("true_increment", true_increment, Pose2D)
    v.instance("noise", noise, OdometryNoise, "an OdometryNoise")
    if noise.is_exact:
        return true_increment
    if not math.hypot(true_increment.x, true_increment.y) <= MAX_STEP:
        raise ValueError(f"true_increment must be a step of at most MAX_STEP = {MAX_STEP:g} mm, "
                         f"got {true_increment!r}")
    dx, dy, da = true_increment.x, true_increment.y, true_increment.alpha
    length = math.hypot(dx, dy)
    if noise.slip_translation or noise.slip_rotation or noise.slip_turn:
        if noise.model == "uniform":
            nx, ny, na, nb = _rng(rng).uniform(-SQRT3, SQRT3, 4)
        else:
            nx, ny, na, nb = _rng(rng).standard_normal(4)
        dx *= 1.0 + noise.slip_translation * nx
        dy *= 1.0 + noise.slip_translation * ny
        da = da * (1.0 + noise.slip_rotation * na) + noise.slip_turn * length * nb
    c, s = math.cos(noise.drift_angle), math.sin(noise.drift_angle)
    k = 1.0 + noise.drift_scale
    return Pose2D(k * (c * dx - s * dy), k * (s * dx + c * dy), da + noise.drift_turn * length)


# =========================================================================== kidnapping


@dataclass(frozen=True)
class Kidnap:
    """A kidnapping: the robot is carried away without its odometry noticing (§4.2.2/§4.2.3).

    At frame ``frame`` the robot is carried to ``pose`` (None: a random pose inside the
    field lines, heading uniform) without its odometry noticing.

    The rest of the path follows from the new pose with the same relative motions (the path
    is moved rigidly); the odometry increment of that frame is the path's own step.

    Parameters
    ----------
    frame : int
        The frame of the kidnapping, 1 to ``MAX_FRAMES`` (and before the path's end, checked
        by :func:`simulate`).
    pose : Pose2D or None, optional
        Where the robot is carried (mm, rad); ``None`` (default): a random pose.

    Raises
    ------
    ValueError
        If ``frame`` is not an integer in [1, ``MAX_FRAMES``] or ``pose`` is neither a
        :class:`Pose2D` nor None.
    """

    frame: int
    pose: Pose2D | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "frame", v.integer("frame", self.frame, minimum=1, maximum=MAX_FRAMES))
        if self.pose is not None and not isinstance(self.pose, Pose2D):
            raise ValueError(f"pose must be a Pose2D or None, got {type(self.pose).__name__}")


def _kidnaps(kidnap: Any, n: int) -> dict[int, Kidnap]:
    try:
        return _kidnaps_unchecked(kidnap, n)
    except ValueError as exc:
        if str(exc).startswith("kidnap"):
            raise
        raise ValueError(f"kidnap: {exc}") from None


def _kidnaps_unchecked(kidnap: Any, n: int) -> dict[int, Kidnap]:
    if kidnap is None:
        return {}
    items: list[Kidnap] = []
    if isinstance(kidnap, Kidnap):
        items = [kidnap]
    elif isinstance(kidnap, Mapping):
        items = [Kidnap(k, p) for k, p in kidnap.items()]
    elif isinstance(kidnap, Sequence) and not isinstance(kidnap, str):
        for k in kidnap:
            items.append(k if isinstance(k, Kidnap) else Kidnap(k))
    else:
        raise ValueError(f"kidnap must be a Kidnap, a sequence of them or of frame numbers, or a "
                         f"mapping frame -> Pose2D | None, got {type(kidnap).__name__}")
    out: dict[int, Kidnap] = {}
    for k in items:
        if k.frame >= n:
            raise ValueError(f"kidnap frame must lie in [1, {n - 1}] (the path has {n} frames), "
                             f"got {k.frame}")
        if k.frame in out:
            raise ValueError(f"kidnap frame {k.frame} given twice")
        out[k.frame] = k
    return out


# =========================================================================== simulate


def simulate(world: World, path: Sequence[PathFrame], perception: SensorModel,
             odometry_noise: OdometryNoise, rng: np.random.Generator,
             kidnap: Kidnap | Sequence[Kidnap | int] | Mapping[int, Pose2D | None] | None = None,
             *, frame_time: float | None = None, description: str = "",
             metadata: Mapping[str, Any] | None = None) -> Log:
    """Run ``path`` through ``world``: percepts, measured odometry, kidnaps -> a :class:`Log`.

    Parameters
    ----------
    world : World
        The world.
    path : sequence of PathFrame
        The true poses and head pans, at least one frame.
    perception : SensorModel
        The sensor model.
    odometry_noise : OdometryNoise
        The odometry model.
    rng : numpy.random.Generator
        The only source of randomness. Three child seeds are drawn from it (perception,
        odometry, kidnap poses) so the models do not disturb each other's draws.
    kidnap : Kidnap or sequence of Kidnap or int or mapping of int to Pose2D or None, optional
        Kidnaps (:class:`Kidnap`, frame numbers for random poses, or ``{frame: pose}``); each
        frame in [1, ``len(path) - 1``], none twice. Default None: no kidnap.
    frame_time : float or None, optional
        Seconds between frames (> 0); default ``1 / robot.fps`` (30 fps for both robots). The
        run may last at most ``MAX_TIME`` s.
    description : str, optional
        Stored in the log's metadata.
    metadata : mapping or None, optional
        Stored in the log's metadata (must be JSON-serialisable); its keys override the
        simulator's.

    Returns
    -------
    Log
        Frame ``k`` holds the measured odometry from frame ``k-1`` to ``k`` (the identity at
        frame 0), the percepts at frame ``k``, the true pose and head pan, and whether the
        robot was kidnapped at ``k``.

    Raises
    ------
    ValueError
        If an argument has the wrong type or lies out of range, a kidnap frame is invalid or
        repeated, a path step cannot be measured (longer than ``MAX_STEP``), the run is longer
        than ``MAX_TIME``, or the metadata is not JSON-serialisable.
    """
    v.instance("world", world, World)
    frames_in = tuple(v.sequence("path", path, "a sequence of PathFrame"))
    if not frames_in:
        raise ValueError("path must hold at least one PathFrame, got an empty sequence")
    for i, f in enumerate(frames_in):
        if not isinstance(f, PathFrame):
            raise ValueError(f"path[{i}] must be a PathFrame, got {type(f).__name__}")
    if not isinstance(perception, SensorModel):
        raise ValueError(f"perception must be a SensorModel, got {type(perception).__name__}")
    if not isinstance(odometry_noise, OdometryNoise):
        raise ValueError(f"odometry_noise must be an OdometryNoise, got "
                         f"{type(odometry_noise).__name__}")
    g = _rng(rng)
    dt = 1.0 / world.robot.fps if frame_time is None else v.positive_scalar("frame_time", frame_time)
    if len(frames_in) * dt > MAX_TIME:
        raise ValueError(f"frame_time = {dt!r} makes the run longer than {MAX_TIME:g} s (the "
                         f"log format's MAX_TIME)")
    v.text("description", description)
    if metadata is not None and not isinstance(metadata, Mapping):
        raise ValueError(f"metadata must be a mapping or None, got {type(metadata).__name__}")
    kid = _kidnaps(kidnap, len(frames_in))
    state = _jsonable(g.bit_generator.state)
    seeds = g.integers(0, 2**63 - 1, size=3)
    g_sense, g_odo, g_kid = (np.random.default_rng(int(s)) for s in seeds)

    shift = Pose2D(0.0, 0.0, 0.0)        # world-frame transform applied to the path after kidnaps
    shifted = False
    hx, hy = world.field.length / 2, world.field.width / 2
    frames: list[Frame] = []
    prev: PathFrame | None = None
    for k, pf in enumerate(frames_in):
        kidnapped = k in kid
        if kidnapped:
            target = kid[k].pose
            if target is None:
                target = Pose2D(g_kid.uniform(-hx, hx), g_kid.uniform(-hy, hy),
                                g_kid.uniform(-math.pi, math.pi))
            shift = target @ pf.pose.inverse()          # type: ignore[assignment]
            shifted = True
        if kidnapped:
            truth = target                               # exactly the given pose
        elif shifted:
            truth = shift @ pf.pose                      # type: ignore[assignment]
        else:
            truth = pf.pose
        if prev is None:
            odo = Pose2D(0.0, 0.0, 0.0)
        else:
            try:
                odo = measure_odometry(relative_motion(prev.pose, pf.pose), odometry_noise, g_odo)
            except ValueError as exc:
                raise ValueError(f"path[{k}]: the step from path[{k - 1}] cannot be measured: "
                                 f"{exc}") from None
        percepts = perceive(world, truth, pf.pan, perception, g_sense)   # type: ignore[arg-type]
        frames.append(Frame(k, k * dt, odo, percepts, truth, pf.pan, kidnapped))  # type: ignore[arg-type]
        prev = pf
    meta: dict[str, Any] = {
        "version": LOG_VERSION, "field": world.field_key, "robot": world.robot_key,
        "description": description, "rng_state": state, "frame_time": dt,
        "world": world.describe(), "perception": perception.describe(),
        "odometry_noise": odometry_noise.describe(),
        "kidnap": [[k, _jsonable(kid[k].pose)] for k in sorted(kid)],
    }
    if metadata:
        meta.update(_jsonable(dict(metadata)))
    json.dumps(meta, allow_nan=False)           # fail here, not when writing
    return Log(meta, tuple(frames))


# =========================================================================== scenarios

#: The Aibo pose of :func:`aibo_pylon_line_scenario`: 800 mm from the yellow-pink pylon's side
#: line, facing the pylon; it sees that pylon and a piece of the side line only.
AIBO_PYLON_LINE_POSE = Pose2D(1000.0, 1200.0, math.atan2(800.0, 350.0))

#: The Nao pose of :func:`nao_goal_scan_scenario`: beside and in front of the yellow goal,
#: facing the goal area.
NAO_GOAL_SCAN_POSE = Pose2D(1800.0, -1300.0, math.atan2(1300.0, 1200.0))


def _perception(perception: Any) -> SensorModel:
    if perception is None:
        return SensorModel()
    return v.instance("perception", perception, SensorModel, "a SensorModel or None")


def _odometry_noise(odometry_noise: Any) -> OdometryNoise:
    if odometry_noise is None:
        return OdometryNoise()
    return v.instance("odometry_noise", odometry_noise, OdometryNoise, "an OdometryNoise or None")


def circle_scenario(rng: np.random.Generator, n_frames: int = 300, *,
                    centre: ArrayLike = (-1500.0, 0.0), radius: float = 1000.0,
                    pan_amplitude: float = 0.5, pan_period: float = 60.0,
                    perception: SensorModel | None = None,
                    odometry_noise: OdometryNoise | None = None) -> Log:
    """Figure 4.9: a Nao walks one lap of a 1 m circle on the SPL field (§4.3.2).

    Default sensor noise (gaussian) and odometry noise; the head scans +-0.5 rad. The circle
    around ``(-1500, 0)`` stays inside the field lines.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness (see :func:`simulate`).
    n_frames : int, optional
        Number of frames of the lap, 1 to ``MAX_FRAMES`` (default 300).
    centre : array_like, optional
        The circle's centre ``(x, y)``, mm (default ``(-1500, 0)``).
    radius : float, optional
        The circle's radius, mm (> 0, default 1000).
    pan_amplitude, pan_period : float, optional
        Head scanning as in :func:`head_scan`: amplitude in rad, in [0, pi] (default 0.5),
        period in frames, > 0 (default 60).
    perception : SensorModel or None, optional
        The sensor model; ``None`` (default): ``SensorModel()``, gaussian noise.
    odometry_noise : OdometryNoise or None, optional
        The odometry model; ``None`` (default): ``OdometryNoise()``.

    Returns
    -------
    Log
        The simulated run (see :func:`simulate`).

    Raises
    ------
    ValueError
        If an argument lies out of range or the circle does not lie within
        ``MAX_FIELD_SIZE`` of the field's centre.
    """
    world = World(SPL_2010, NAO_V3)
    path = circle_path(centre, radius, n_frames, pan_amplitude=pan_amplitude,
                       pan_period=pan_period)
    xy = np.array([(f.pose.x, f.pose.y) for f in path])
    if np.any(np.abs(xy) > MAX_FIELD_SIZE):
        raise ValueError(f"centre = {v.show(np.asarray(centre))} and radius = {radius!r}: the "
                         f"circle must lie within MAX_FIELD_SIZE = {MAX_FIELD_SIZE:g} mm of the "
                         "field's centre")
    return simulate(world, path, _perception(perception), _odometry_noise(odometry_noise),
                    rng, description="fig-4-9: Nao walking a circle on the SPL field",
                    metadata={"scenario": "circle", "centre": list(np.asarray(centre, float)),
                              "radius": float(radius), "n_frames": n_frames})


def aibo_pylon_line_scenario(rng: np.random.Generator, n_frames: int = 1, *,
                             pose: Pose2D = AIBO_PYLON_LINE_POSE,
                             perception: SensorModel | None = None,
                             odometry_noise: OdometryNoise | None = None) -> Log:
    """Figure 4.10: an Aibo that sees exactly one pylon and one line (§4.3.3).

    It stands at :data:`AIBO_PYLON_LINE_POSE` (head straight) and sees the yellow-pink pylon
    and the side line it stands on; the ring around the pylon meets the strip along the line
    in two places, the two candidate positions of the figure.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness (see :func:`simulate`).
    n_frames : int, optional
        Number of frames, 1 to ``MAX_FRAMES`` (default 1).
    pose : Pose2D, optional
        Where the Aibo stands (mm, rad); default :data:`AIBO_PYLON_LINE_POSE`.
    perception : SensorModel or None, optional
        The sensor model; ``None`` (default): ``SensorModel()``, gaussian noise.
    odometry_noise : OdometryNoise or None, optional
        The odometry model; ``None`` (default): ``OdometryNoise()``.

    Returns
    -------
    Log
        The simulated run (see :func:`simulate`).

    Raises
    ------
    ValueError
        If an argument has the wrong type or lies out of range.
    """
    world = World(AIBO_2005, AIBO_ERS7)
    path = scan_on_the_spot(pose, n_frames, pan_amplitude=0.0)
    return simulate(world, path, _perception(perception), _odometry_noise(odometry_noise),
                    rng, description="fig-4-10: Aibo seeing one pylon and one line",
                    metadata={"scenario": "aibo_pylon_line", "n_frames": n_frames})


def nao_goal_scan_scenario(rng: np.random.Generator, n_frames: int = 200, *,
                           pose: Pose2D = NAO_GOAL_SCAN_POSE, pan_amplitude: float = 1.0,
                           period: float = 80.0, false_line_rate: float = 0.15,
                           perception: SensorModel | None = None,
                           odometry_noise: OdometryNoise | None = None) -> Log:
    """Figure 4.11: a Nao beside a goal walks on the spot and scans with its head (§4.3.4).

    It sees the goal posts and the penalty-area lines one after the other as the head turns
    (+-1 rad, 80 frames a sweep); spurious lines appear at ``false_line_rate`` per frame.
    ``perception`` overrides everything but the false-line rate.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness (see :func:`simulate`).
    n_frames : int, optional
        Number of frames, 1 to ``MAX_FRAMES`` (default 200).
    pose : Pose2D, optional
        Where the Nao stands (mm, rad); default :data:`NAO_GOAL_SCAN_POSE`.
    pan_amplitude : float, optional
        Amplitude of the head scan, rad, in [0, pi] (default 1).
    period : float, optional
        Period of the head scan, frames (> 0, default 80).
    false_line_rate : float, optional
        Expected spurious lines per frame, in [0, 1000] (default 0.15).
    perception : SensorModel or None, optional
        The sensor model; ``None`` (default): ``SensorModel()``, gaussian noise.
    odometry_noise : OdometryNoise or None, optional
        The odometry model; ``None`` (default): ``OdometryNoise()``.

    Returns
    -------
    Log
        The simulated run (see :func:`simulate`).

    Raises
    ------
    ValueError
        If an argument has the wrong type or lies out of range.
    """
    world = World(SPL_2010, NAO_V3)
    path = scan_on_the_spot(pose, n_frames, pan_amplitude=pan_amplitude, period=period)
    base = _perception(perception)
    per = replace(base, false_line_rate=false_line_rate)
    return simulate(world, path, per, _odometry_noise(odometry_noise), rng,
                    description="fig-4-11: Nao beside the yellow goal, head scanning, false lines",
                    metadata={"scenario": "nao_goal_scan", "n_frames": n_frames})


def kidnap_scenario(rng: np.random.Generator, n_frames: int = 300, *, kidnap_frame: int = 150,
                    target: Pose2D | None = Pose2D(1500.0, 1000.0, math.pi),
                    perception: SensorModel | None = None,
                    odometry_noise: OdometryNoise | None = None) -> Log:
    """§4.2.3: the circle of :func:`circle_scenario` with the robot kidnapped on the way.

    The circle of :func:`circle_scenario`, and at ``kidnap_frame`` the robot is carried to
    ``target`` (None: a random pose) without its odometry noticing.

    The default target puts the rest of the lap on a circle around ``(1500, 0)``, the mirror
    image in the other half -- where the lines look alike.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness (see :func:`simulate`).
    n_frames : int, optional
        Number of frames of the lap, 2 to ``MAX_FRAMES`` (default 300).
    kidnap_frame : int, optional
        The frame of the kidnapping, in [1, ``n_frames - 1``] (default 150).
    target : Pose2D or None, optional
        Where the robot is carried (mm, rad); default ``Pose2D(1500, 1000, pi)``; ``None``: a
        random pose.
    perception : SensorModel or None, optional
        The sensor model; ``None`` (default): ``SensorModel()``, gaussian noise.
    odometry_noise : OdometryNoise or None, optional
        The odometry model; ``None`` (default): ``OdometryNoise()``.

    Returns
    -------
    Log
        The simulated run (see :func:`simulate`), frame ``kidnap_frame`` flagged kidnapped.

    Raises
    ------
    ValueError
        If ``kidnap_frame`` or ``n_frames`` is out of range, ``target`` is neither a
        :class:`Pose2D` nor None, or another argument has the wrong type.
    """
    world = World(SPL_2010, NAO_V3)
    kf = v.integer("kidnap_frame", kidnap_frame, minimum=1, maximum=MAX_FRAMES)
    n = v.integer("n_frames", n_frames, minimum=1, maximum=MAX_FRAMES)
    if kf >= n:
        raise ValueError(f"kidnap_frame must lie in [1, {n - 1}] (n_frames = {n}), got {kf}")
    if target is not None:
        v.instance("target", target, Pose2D, "a Pose2D or None")
    path = circle_path((-1500.0, 0.0), 1000.0, n_frames, pan_amplitude=0.5)
    return simulate(world, path, _perception(perception), _odometry_noise(odometry_noise),
                    rng, kidnap=[Kidnap(kidnap_frame, target)],
                    description="§4.2.3: kidnapped robot on the circle path",
                    metadata={"scenario": "kidnap", "n_frames": n_frames,
                              "kidnap_frame": kidnap_frame})
