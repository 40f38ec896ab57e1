r"""The experiments of thesis §2.4 ("Experimente"), run on synthetic camera images.

The thesis evaluates the reference-object methods of §2.2 on real robots; chapter 2.4 of the
book repeats every experiment on images drawn by :mod:`worldmodel.vision.render` from the
*true* camera pose of a walking robot (:mod:`worldmodel.vision.walk`), finds the reference
objects in them from the pixels (:mod:`worldmodel.vision.detection`) and applies the methods
(:mod:`worldmodel.vision.reference`, :mod:`worldmodel.vision.measurements`) with the camera
matrix the joints report. This module holds those experiments, one function per figure:

* the introduction of chapter 2 (fig. 2.1): :func:`size_and_bearing` -- the ball's distance by
  its size (2.17) and by its bearing (2.14) with the joint tilt, frame by frame;
  :func:`ball_pixel` -- the pixel of a ball's centre direction;
* §2.2.3 (fig. 2.7): :func:`horizon_frames` -- the tilt and roll read off the goal's posts by
  the intercept theorem (2.28) and by the implicit method (2.36), against the joints';
* §2.4.1, the horizon-based correction (fig. 2.14): :func:`grid_cells` -- the distortion of
  the calibration grid's cells projected onto the ground with a camera matrix;
* §2.4.1, the tilt from field-line corners (fig. 2.15): :func:`corner_pose`,
  :func:`corner_tilt` (2.27), :func:`corner_run` (the distances to the corner) and
  :func:`corner_views` (one frame, for the figure);
* §2.4.2 on the Aibo (fig. 2.17): :func:`robot_distances` -- another robot's distance with the
  joint matrix and corrected by the ball (2.18), by the ball and the neck chain (2.40) and by
  the goal (§2.2.3); :func:`neck_play_distances` -- the same with the neck's play of appendix
  B.1 ("partly up to 10°") instead of the preset's;
* §2.4.2 on a humanoid (fig. 2.18): :func:`approach` -- the ball's distance by size and by
  bearing while the robot walks towards it;
* §2.4.2, the field line (fig. 2.19): :func:`nearest_crossing_line` and
  :func:`line_point_distance` -- the distance to the line's point straight ahead.

Every random function takes a :class:`numpy.random.Generator` ``rng`` and draws from it in a
fixed order (first the walk, then the sensor noise of each rendered frame), so that a seed
reproduces a run exactly. Arrays of results are in mm and rad unless a docstring says
otherwise. The renderer and the detectors need OpenCV.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.exceptions import AmbiguousRootError, HorizonError, NotDetectedError
from worldmodel.core.field import MAX_FIELD_SIZE, SPL_2010, Field
from worldmodel.core.geometry import Pose2D
from worldmodel.vision import detection, measurements, reference, render, walk
from worldmodel.vision.camera import Camera, CameraIntrinsics
from worldmodel.vision.reference import BallObservation

__all__ = [
    "ball_pixel", "size_and_bearing", "horizon_frames", "grid_cells", "corner_pose",
    "corner_tilt", "corner_run", "corner_views", "robot_distances", "neck_play_distances",
    "THESIS_NECK_PLAY", "approach",
    "nearest_crossing_line", "line_point_distance", "MAX_TARGET",
]

Array = NDArray[np.float64]

#: half the width (px) of the stretch about the image's central column on which
#: :func:`nearest_crossing_line` and :func:`line_point_distance` take a line's points
CENTRAL_HALF_WIDTH = 40.0
#: how far (rad) :func:`corner_tilt` searches either side of the joint tilt (the bracket of
#: (2.27)); the upper end is capped at :data:`CORNER_TILT_MAX`
CORNER_SEARCH = math.radians(40)
CORNER_TILT_MAX = 1.5


# ----------------------------------------------------------------------------- checks


def _trace(trace: Any) -> walk.WalkTrace:
    return v.instance("trace", trace, walk.WalkTrace, "a WalkTrace (worldmodel.vision.walk.walk)")


def _intrinsics(intrinsics: Any) -> CameraIntrinsics:
    return v.instance("intrinsics", intrinsics, CameraIntrinsics)


def _scene(scene: Any) -> render.Scene:
    return v.instance("scene", scene, render.Scene, "a worldmodel.vision.render.Scene")


def _pose(pose: Any) -> Pose2D:
    return v.instance("pose", pose, Pose2D)


def _noise(noise: Any) -> float:
    return v.in_range("noise", noise, 0.0, 100.0)


def _rho(rho: Any) -> float:
    return v.in_range("rho", rho, 0.0, 1e3, closed=False)


def _goal_height(goal_height: Any, trace: walk.WalkTrace | None = None) -> float:
    """The posts' height, in (0, 1e4) mm and above every joint camera of ``trace`` (the
    intercept theorem (2.28) needs the goal to reach above the camera)."""
    h = v.in_range("goal_height", goal_height, 0.0, 1e4, closed=False)
    if trace is not None and len(trace):
        top = max(float(c.height) for c in trace.joint)
        if not h > top:
            raise ValueError(f"goal_height must exceed the joint camera's height ({top:.6g} mm "
                             f"at most in this trace): the goal must reach above the camera, "
                             f"got {h!r}")
    return h


#: How far from the origin a corner or a ball of the experiments may lie, mm: within
#: ``MAX_FIELD_SIZE`` less the 10 m the robot may stand from it.
MAX_TARGET = MAX_FIELD_SIZE - 1e4


def _target(name: str, value: Any) -> NDArray[np.float64]:
    p = v.finite_array(name, value, shape=(2,))
    if np.any(np.abs(p) > MAX_TARGET):
        raise ValueError(f"{name} must lie within MAX_FIELD_SIZE - 10000 = {MAX_TARGET:g} mm of "
                         f"the origin (the robot stands up to 10 m from it), got {v.show(p)}")
    return p


def _step(step: Any) -> int:
    return v.integer("step", step, minimum=1)


def _l_corner(image: NDArray[np.uint8]) -> detection.DetectedCorner:
    """The first L-shaped corner the detector finds (NotDetectedError if there is none)."""
    for c in detection.detect_corners(image):
        if c.kind == "L":
            return c
    raise NotDetectedError("no L-shaped corner of two field lines in the image")


# ----------------------------------------------------------------- size against bearing


def ball_pixel(intrinsics: CameraIntrinsics, observation: BallObservation) -> Array:
    """The pixel of a ball's centre direction, from its measurement.

    Parameters
    ----------
    intrinsics
        The camera's intrinsics (the one the ball was measured with).
    observation
        What :func:`worldmodel.vision.measurements.ball_measurement` returns: the centre's
        normalized image coordinates ``x`` (right) and ``y`` (up).

    Returns
    -------
    numpy.ndarray
        ``(u, v)``, px: the point whose ray the bearing-based distance (2.14) cuts with the
        plane at the ball's centre height.

    Raises
    ------
    ValueError
        If ``intrinsics`` is not a :class:`~worldmodel.vision.camera.CameraIntrinsics` or
        ``observation`` not a :class:`~worldmodel.vision.reference.BallObservation`.
    """
    k = _intrinsics(intrinsics)
    obs = v.instance("observation", observation, BallObservation)
    return np.array([k.cx + k.fx * obs.x, k.cy - k.fy * obs.y])


def size_and_bearing(trace: walk.WalkTrace, intrinsics: CameraIntrinsics, scene: render.Scene,
                     pose: Pose2D, rng: np.random.Generator, *, noise: float, rho: float,
                     step: int = 1) -> Array:
    """The ball's distance by size and by bearing, frame by frame (fig. 2.1).

    Each processed frame is rendered from the trace's true camera pose; the ball is detected
    and measured; its distance is computed from its angular radius (2.17), with only the joint
    camera's height, and from the direction to its centre cut with the plane at the ball's
    centre height (2.14), with the joint camera's tilt.

    Parameters
    ----------
    trace
        The walk (:func:`worldmodel.vision.walk.walk`): true and joint-based camera poses.
    intrinsics
        The robot's camera intrinsics.
    scene
        The scene, with the ball as its first ball.
    pose
        The robot's pose on the field.
    rng
        The random generator of the sensor noise (one draw per processed frame).
    noise
        The sensor noise, grey levels, in [0, 100].
    rho
        The ball's radius (mm), in (0, 1000).
    step
        Process every ``step``-th frame, >= 1.

    Returns
    -------
    numpy.ndarray
        ``(n, 4)``: time (s), the true distance, the size-based and the bearing-based
        distance (mm; NaN where the ray misses the plane, above the joint camera's horizon).

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    NotDetectedError
        If a frame shows no ball.
    """
    trace, k, scene = _trace(trace), _intrinsics(intrinsics), _scene(scene)
    pose, rng = _pose(pose), v.generator("rng", rng)
    noise, rho, step = _noise(noise), _rho(rho), _step(step)
    out = []
    for i in range(0, len(trace), step):
        shot = render.render(trace.true_camera(i, k), scene, rng=rng, pose=pose, noise=noise)
        joint = trace.joint_camera(i, k)
        ball = detection.detect_ball(shot.image)
        obs = measurements.ball_measurement(k, ball)
        size = measurements.size_distance(obs.alpha, joint.pose.height, rho)
        try:
            bearing = measurements.bearing_distance(joint, ball_pixel(k, obs), rho)
        except HorizonError:             # the ray misses the plane
            bearing = np.nan
        out.append((trace.t[i], shot.truth.balls[0].distance, size, bearing))
    return np.array(out)


# ----------------------------------------------------------------- the horizon on the goal


def horizon_frames(trace: walk.WalkTrace, intrinsics: CameraIntrinsics, scene: render.Scene,
                   pose: Pose2D, rng: np.random.Generator, *, noise: float,
                   goal_height: float, colour: str = "blue", step: int = 3) -> Array:
    """Tilt and roll from the joints and read off the goal, frame by frame (§2.2.3, fig. 2.7).

    On each processed frame the goal's posts are detected; the horizon is marked on both by the
    intercept theorem (2.28) and the horizon line through the marks gives tilt and roll
    (§2.2.4); the implicit method (2.36) gives the tilt from the first post alone, started at
    the joint tilt.

    Parameters
    ----------
    trace
        The walk (:func:`worldmodel.vision.walk.walk`).
    intrinsics
        The robot's camera intrinsics.
    scene
        The scene, with the goal of ``colour`` in view.
    pose
        The robot's pose on the field.
    rng
        The random generator of the sensor noise (one draw per processed frame).
    noise
        The sensor noise, grey levels, in [0, 100].
    goal_height
        The posts' height :math:`h_R` (mm), in (0, 10000), above every joint camera of
        ``trace``.
    colour
        The goal's colour, ``"blue"`` or ``"yellow"``.
    step
        Process every ``step``-th frame, >= 1.

    Returns
    -------
    numpy.ndarray
        ``(n, 7)``, rad: the true, the joint-based, the goal-based (2.28) and the implicit
        (2.36) tilt, then the true, the joint-based and the goal-based roll.

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    NotDetectedError
        If a frame shows fewer posts than the horizon needs.
    """
    trace, k, scene = _trace(trace), _intrinsics(intrinsics), _scene(scene)
    pose, rng, noise = _pose(pose), v.generator("rng", rng), _noise(noise)
    goal_h, step = _goal_height(goal_height, trace), _step(step)
    colour = v.choice("colour", colour, ("blue", "yellow"))
    out = []
    for i in range(0, len(trace), step):
        true, joint = trace.true[i], trace.joint[i]
        shot = render.render(trace.true_camera(i, k), scene, rng=rng, pose=pose, noise=noise)
        posts = detection.detect_posts(shot.image, colour)
        hz = measurements.horizon_from_posts(k, posts, joint.height, goal_h)
        g, d = measurements.post_angles(k, posts[0])
        implicit = reference.tilt_implicit(g, d, joint.height, goal_h, tilt0=joint.tilt)
        out.append((true.tilt, joint.tilt, hz.tilt, implicit,
                    true.roll, joint.roll, hz.roll))
    return np.array(out)


# ----------------------------------------------------------------- the calibration grid


def _ground_vertices(camera: Camera, grid: detection.GridDetection) -> Array:
    """The found crossings projected onto the ground, ``(n1, n2, 2)``, NaN where missing."""
    n1, n2 = grid.valid.shape
    ground = np.full((n1, n2, 2), np.nan)
    for i, j in zip(*np.nonzero(grid.valid)):
        try:
            ground[i, j] = camera.ground_point(grid.vertices[i, j])[:2]
        except HorizonError:
            pass
    return ground


def grid_cells(camera: Camera, grid: detection.GridDetection) -> tuple[list[float], list[float]]:
    r"""How distorted the grid's cells are, projected onto the ground with ``camera`` (fig. 2.14).

    With a wrong camera matrix "the aspect ratio of the cells no longer holds and the corners
    are no longer right angles" (§2.4.1). Every cell whose four crossings were found (and lie
    below the camera's horizon) is measured: :math:`|\ln(a/b)|` of the sums of its two pairs of
    opposite sides, and, at two opposite corners, the deviation of the angle from 90°.

    Parameters
    ----------
    camera
        The camera matrix to project with (true, from the joints, or corrected).
    grid
        The grid found in the image (:func:`worldmodel.vision.detection.detect_grid`).

    Returns
    -------
    tuple of list of float
        ``(aspect, angle)``: one :math:`|\ln` aspect ratio:math:`|` per cell, and two angle
        deviations (degrees, >= 0) per cell.

    Raises
    ------
    ValueError
        If ``camera`` is not a :class:`~worldmodel.vision.camera.Camera` or ``grid`` not a
        :class:`~worldmodel.vision.detection.GridDetection`.
    """
    cam = v.instance("camera", camera, Camera, "a worldmodel Camera")
    grid = v.instance("grid", grid, detection.GridDetection)
    ground = _ground_vertices(cam, grid)
    n1, n2 = grid.valid.shape
    aspect, angle = [], []
    for i in range(n1 - 1):
        for j in range(n2 - 1):
            q = ground[i:i + 2, j:j + 2]
            if np.isnan(q).any():
                continue
            a = np.linalg.norm(q[1, :] - q[0, :], axis=1).sum()
            b = np.linalg.norm(q[:, 1] - q[:, 0], axis=1).sum()
            aspect.append(abs(math.log(a / b)))
            for p, u, w in ((q[0, 0], q[1, 0], q[0, 1]),
                            (q[1, 1], q[0, 1], q[1, 0])):
                e1, e2 = u - p, w - p
                c = e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2)
                angle.append(abs(math.degrees(math.acos(np.clip(c, -1, 1))) - 90))
    return aspect, angle


# ----------------------------------------------------------------- field-line corners


def corner_pose(corner: ArrayLike, inside: bool, distance: float) -> Pose2D:
    """The robot's pose on a field corner's bisector, ``distance`` mm from it, facing it.

    Parameters
    ----------
    corner
        The corner ``(x, y)`` (mm, field coordinates) of two lines along the field's axes
        whose inside lies towards ``(+x, -y)`` (the blue goal's left corner of the field),
        within :data:`MAX_TARGET` of the origin.
    inside
        True: on the field's side of the corner (seen from inside); False: outside.
    distance
        mm from the corner, in (0, 10000).

    Returns
    -------
    Pose2D

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    """
    c = _target("corner", corner)
    side = v.flag("inside", inside)
    dist = v.in_range("distance", distance, 0.0, 1e4, closed=False)
    bis = np.array([1.0, -1.0]) / math.sqrt(2) * (1 if side else -1)
    at = c + bis * dist
    return Pose2D(at[0], at[1], math.atan2(*(c - at)[::-1]))


def corner_tilt(intrinsics: CameraIntrinsics, corner: detection.DetectedCorner,
                joint: Camera) -> float:
    """The camera tilt from a detected L corner of field lines, thesis (2.27) (§2.2.2).

    :func:`worldmodel.vision.reference.tilt_from_corner` with the joint camera's height and
    roll, started at its tilt and bracketed :data:`CORNER_SEARCH` either side of it (the upper
    end at most :data:`CORNER_TILT_MAX`); of several roots the one nearest the joint tilt.

    Parameters
    ----------
    intrinsics
        The camera's intrinsics.
    corner
        An L corner (:func:`worldmodel.vision.detection.detect_corners`).
    joint
        The camera matrix from the joints.

    Returns
    -------
    float
        The tilt (rad) at which the corner projects to a right angle.

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    NoRootError
        If no tilt of the bracket makes the corner a right angle.
    DegenerateCornerError
        If the corner's angle does not depend on the tilt.
    """
    k = _intrinsics(intrinsics)
    c = v.instance("corner", corner, detection.DetectedCorner)
    if c.kind != "L":
        raise ValueError(f"corner must be an L corner, got kind {c.kind!r}")
    cam = v.instance("joint", joint, Camera, "a worldmodel Camera")
    jt = cam.pose.tilt
    try:
        return reference.tilt_from_corner(
            k, c.pixels, cam.pose.height, tilt0=jt, roll=cam.pose.roll,
            bracket=(jt - CORNER_SEARCH, min(jt + CORNER_SEARCH, CORNER_TILT_MAX)))
    except AmbiguousRootError as e:   # the root nearest jt
        return min(e.roots, key=lambda x: abs(x - jt))


def _corner_args(rng: Any, inside: Any, gait: Any, lift: Any, head_tilt: Any,
                 distance: Any, corner: Any, scene: Any, intrinsics: Any, noise: Any,
                 body: Any) -> tuple:
    """The checked arguments of :func:`corner_run` and :func:`corner_views`."""
    rng = v.generator("rng", rng)
    pose = corner_pose(corner, inside, distance)
    gait = v.instance("gait", gait, walk.Gait)
    lift = v.in_range("lift", lift, -math.pi / 3, math.pi / 3)
    head = v.in_range("head_tilt", head_tilt, -1.4, 1.4)
    body = walk.AIBO if body is None else v.instance("body", body, walk.Body)
    return (rng, pose, gait, lift, head, v.finite_array("corner", corner, shape=(2,)),
            _scene(scene), _intrinsics(intrinsics), _noise(noise), body)


def _corner_walk(rng: np.random.Generator, body: walk.Body, gait: walk.Gait, lift: float,
                 head: float, duration: float, fps: float) -> walk.WalkTrace:
    """The walk of the corner experiments: the lift ramped in from 1 s over 1 s."""
    return walk.walk(dataclasses.replace(body, head_tilt=head), gait, duration=duration,
                     fps=fps, rng=rng, lift=lift, lift_start=1.0, lift_ramp=1.0)


def _distances_to(point: Array, cameras: Sequence[Camera]) -> list[float]:
    """The bearing-based distance to the ground point seen at pixel ``point`` with each camera
    (NaN where the pixel lies above that camera's horizon)."""
    out = []
    for cam in cameras:
        try:
            out.append(measurements.bearing_distance(cam, point))
        except HorizonError:               # above this matrix's horizon
            out.append(np.nan)
    return out


def corner_run(rng: np.random.Generator, inside: bool, gait: walk.Gait, lift: float,
               head_tilt: float, distance: float, *, corner: ArrayLike, scene: render.Scene,
               intrinsics: CameraIntrinsics, noise: float, body: walk.Body | None = None,
               duration: float = 4.0, fps: float = 30.0, step: int = 3) -> Array:
    """The distance to a field corner with the joint tilt and with the tilt from the corner
    (§2.4.1, fig. 2.15).

    The robot stands on the corner's bisector (:func:`corner_pose`) and walks with ``gait``,
    its rear legs possibly lifted (``lift``: unseen body pitch, ramped in from 1 s over 1 s).
    On every ``step``-th frame the L corner is detected, the tilt found from it by (2.27)
    (:func:`corner_tilt`) and the corner's distance computed by bearing with the joint matrix,
    with the corrected tilt, and with the corrected tilt at the camera's true position (height
    and x, y: what the corner cannot correct).

    Parameters
    ----------
    rng
        The random generator: first the walk, then the sensor noise of each processed frame.
    inside
        Whether the robot looks at the corner from inside the field.
    gait
        The sway and joint errors (:data:`worldmodel.vision.walk.AIBO_STANDING`, ...).
    lift
        Unseen body pitch (rad, in [-pi/3, pi/3]).
    head_tilt
        The commanded head tilt (rad, in [-1.4, 1.4]).
    distance
        mm from the corner, in (0, 10000).
    corner
        The corner ``(x, y)`` (mm, field; see :func:`corner_pose`).
    scene
        The field to render (with the corner's lines).
    intrinsics
        The robot's camera intrinsics.
    noise
        The sensor noise, grey levels, in [0, 100].
    body
        The robot (default the Aibo, :data:`worldmodel.vision.walk.AIBO`).
    duration, fps
        The walk's length (s) and frame rate.
    step
        Process every ``step``-th frame, >= 1.

    Returns
    -------
    numpy.ndarray
        ``(n, 6)``: time (s), the true distance, the joint-based, the corrected, and the
        corrected one at the camera's true position (mm, NaN where the corner lies above that
        matrix's horizon), and the tilt error after correction (degrees).

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    NotDetectedError
        If a frame shows no L corner.
    NoRootError
        If the corner gives no tilt in the bracket.
    """
    rng, pose, gait, lift, head, c, scene, k, noise, body = _corner_args(
        rng, inside, gait, lift, head_tilt, distance, corner, scene, intrinsics, noise, body)
    step = _step(step)
    trace = _corner_walk(rng, body, gait, lift, head, duration, fps)
    rows = []
    for i in range(0, len(trace), step):
        cam = trace.true_camera(i, k)
        joint = trace.joint_camera(i, k)
        shot = render.render(cam, scene, rng=rng, pose=pose, noise=noise)
        found = _l_corner(shot.image)
        true = math.hypot(*render.ground_to_robot(pose, c))
        tilt = corner_tilt(k, found, joint)
        at_true = dict(height=cam.pose.height, x=cam.pose.x, y=cam.pose.y)
        dists = _distances_to(found.point, (joint, joint.with_pose(tilt=tilt),
                                            joint.with_pose(tilt=tilt, **at_true)))
        rows.append((trace.t[i], true, *dists, math.degrees(tilt - cam.pose.tilt)))
    return np.array(rows)


def corner_views(rng: np.random.Generator, inside: bool, gait: walk.Gait, lift: float,
                 head_tilt: float, distance: float, at_time: float, *, corner: ArrayLike,
                 scene: render.Scene, intrinsics: CameraIntrinsics, noise: float,
                 body: walk.Body | None = None, duration: float = 4.0,
                 fps: float = 30.0) -> tuple[render.Rendering, detection.DetectedCorner,
                                             Camera, Camera, list[Array]]:
    """One frame of :func:`corner_run`'s experiment, for the figure (fig. 2.15).

    Parameters
    ----------
    rng
        The random generator: first the walk, then the sensor noise of the frame.
    inside, gait, lift, head_tilt, distance
        As for :func:`corner_run`.
    at_time
        The frame's time (s), in [0, duration).
    corner, scene, intrinsics, noise, body, duration, fps
        As for :func:`corner_run`.

    Returns
    -------
    tuple
        The rendering, the detected L corner, the joint camera, the camera with the tilt from
        the corner (2.27), and the corner's two arms (600 mm each, along the field lines) in
        the robot frame, ``(2, 2)`` each (for drawing the true lines).

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    NotDetectedError
        If the frame shows no L corner.
    NoRootError
        If the corner gives no tilt in the bracket.
    """
    rng, pose, gait, lift, head, c, scene, k, noise, body = _corner_args(
        rng, inside, gait, lift, head_tilt, distance, corner, scene, intrinsics, noise, body)
    dur = v.in_range("duration", duration, 0.0, 1e5, closed=False)
    t = v.in_range("at_time", at_time, 0.0, dur)
    trace = _corner_walk(rng, body, gait, lift, head, duration, fps)
    i = int(t * fps)
    if i >= len(trace):
        raise ValueError(f"at_time must lie before the walk's last frame, got {t!r} s of a "
                         f"walk of {len(trace)} frames at {fps!r} fps")
    cam, joint = trace.true_camera(i, k), trace.joint_camera(i, k)
    shot = render.render(cam, scene, rng=rng, pose=pose, noise=noise)
    found = _l_corner(shot.image)
    tilt = corner_tilt(k, found, joint)
    arms = [render.ground_to_robot(pose, np.array([c, c + a]))
            for a in ((0.0, -600.0), (600.0, 0.0))]
    return shot, found, joint, joint.with_pose(tilt=tilt), arms


# ----------------------------------------------------------------- distance experiments


def _corrected_cameras(joint: Camera, obs: BallObservation, posts: Sequence[Any],
                       neck_height: float, neck: walk.NeckChain, k: CameraIntrinsics,
                       rho: float, goal_h: float, search: float = math.radians(10)
                       ) -> tuple[Camera, Camera, Camera, Camera]:
    """The joint camera and its corrections by the ball (2.18), by the ball and the neck chain
    (2.40), its root searched within ``search`` of the joint tilt, and by the goal (§2.2.3)."""
    jt, h = joint.pose.tilt, joint.pose.height
    ball = reference.tilt_from_ball(obs.alpha, obs.gamma, h, rho)
    sol = reference.tilt_from_neck(obs.alpha, obs.gamma, neck_height, neck.l1, neck.l2,
                                   neck.theta, rho,
                                   bracket=(jt - search, jt + search),
                                   samples=41)
    h_neck = neck.camera(sol.phi, H=neck_height)[0]
    hz = measurements.horizon_from_posts(k, posts, h, goal_h)
    return (joint, joint.with_pose(tilt=ball),
            joint.with_pose(tilt=sol.beta, height=h_neck),
            joint.with_pose(tilt=hz.tilt, roll=hz.roll))


def robot_distances(trace: walk.WalkTrace, rng: np.random.Generator, *,
                    intrinsics: CameraIntrinsics, scene: render.Scene, pose: Pose2D,
                    noise: float, rho: float, goal_height: float, neck: walk.NeckChain,
                    colour: str = "blue", step: int = 6,
                    neck_search: float = math.radians(10), above_horizon: str = "raise") -> Array:
    """Another robot's distance with the joint matrix and corrected three ways (§2.4.2,
    fig. 2.17).

    On every ``step``-th frame the other robot's foot point, the ball and the goal's posts are
    detected; the tilt is corrected by the ball directly (2.18), by the ball and the kinematic
    chain (the root of (2.40), which also gives the camera height), and by the horizon on the
    goal (tilt and roll, (2.28)); with each matrix the foot point's distance is computed by
    bearing.

    Parameters
    ----------
    trace
        The walk (:func:`worldmodel.vision.walk.walk` of the Aibo).
    rng
        The random generator of the sensor noise (one draw per processed frame).
    intrinsics
        The robot's camera intrinsics.
    scene
        The scene: the other robot as its first robot, a ball, the goal of ``colour``.
    pose
        The robot's pose on the field.
    noise
        The sensor noise, grey levels, in [0, 100].
    rho
        The ball's radius (mm), in (0, 1000).
    goal_height
        The posts' height (mm), in (0, 10000), above every joint camera of ``trace``.
    neck
        The neck chain (2.38)/(2.39) of the walking body.
    colour
        The goal's colour, ``"blue"`` or ``"yellow"``.
    step
        Process every ``step``-th frame, >= 1.
    neck_search
        How far either side of the joint tilt the root of (2.40) is searched (rad, in
        [1e-6, 0.7)); 10° by default, more for a neck with more play.
    above_horizon
        ``"raise"`` (default): a foot point on or above a matrix's horizon raises
        :class:`~worldmodel.core.exceptions.HorizonError`; ``"nan"``: that distance is NaN.

    Returns
    -------
    numpy.ndarray
        ``(n, 6)``: time (s), the true distance, and the bearing-based distance (mm) with the
        joint matrix, corrected by the ball, by the ball and the neck, by the goal.

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    NotDetectedError
        If a frame does not show the robot, the ball or the posts.
    NoRootError
        If (2.40) has no root within ``neck_search`` of the joint tilt.
    HorizonError
        If the foot point lies above a matrix's horizon (and ``above_horizon="raise"``).
    """
    trace, rng, k = _trace(trace), v.generator("rng", rng), _intrinsics(intrinsics)
    scene, pose, noise, rho = _scene(scene), _pose(pose), _noise(noise), _rho(rho)
    goal_h, step = _goal_height(goal_height, trace), _step(step)
    neck = v.instance("neck", neck, walk.NeckChain)
    colour = v.choice("colour", colour, ("blue", "yellow"))
    search = v.in_range("neck_search", neck_search, 0.0, 0.7, closed=False)
    if search < 1e-6:                   # the bracket tilt -+ search would collapse to a point
        raise ValueError(f"neck_search must lie in [1e-06, 0.7) rad (a bracket around the "
                         f"joint tilt), got {search!r}")
    nan_above = v.choice("above_horizon", above_horizon, ("raise", "nan")) == "nan"
    rows = []
    for i in range(0, len(trace), step):
        cam = trace.true_camera(i, k)
        joint = trace.joint_camera(i, k)
        shot = render.render(cam, scene, rng=rng, pose=pose, noise=noise)
        foot = detection.detect_robot(shot.image).foot
        obs = measurements.ball_measurement(k, detection.detect_ball(shot.image))
        posts = detection.detect_posts(shot.image, colour)
        cams = _corrected_cameras(joint, obs, posts, trace.joint_neck_height[i], neck, k,
                                  rho, goal_h, search)
        rows.append((trace.t[i], shot.truth.robots[0].distance,
                     *(_bearing_or_nan(c, foot, nan_above) for c in cams)))
    return np.array(rows)


def _bearing_or_nan(cam: Camera, foot: Any, nan_above: bool) -> float:
    """The bearing distance; NaN instead of a HorizonError if ``nan_above``."""
    try:
        return measurements.bearing_distance(cam, foot)
    except HorizonError:
        if nan_above:
            return math.nan
        raise


#: the neck's play the thesis reports for worn Aibos, appendix B.1: "teilweise bis zu 10°"
THESIS_NECK_PLAY = math.radians(10)


def neck_play_distances(play: float, rng: np.random.Generator, *,
                        intrinsics: CameraIntrinsics, scene: render.Scene, pose: Pose2D,
                        noise: float, rho: float, goal_height: float,
                        body: walk.Body | None = None, gait: walk.Gait | None = None,
                        head_tilt: float = math.radians(5), duration: float = 10.0,
                        fps: float = 30.0, step: int = 6) -> Array:
    """Fig. 2.17's experiment (§2.4.2 on the Aibo) with the neck's play set to ``play``.

    Appendix B.1 reports that the Aibo's joints, the neck above all, develop a play of "partly
    up to 10°" (:data:`THESIS_NECK_PLAY`); the walk presets use 1.5°. This walks ``body``
    on the spot with ``gait``'s ``neck_offset`` replaced by ``play`` and runs
    :func:`robot_distances` on it, searching the root of (2.40) within ``|play| + 15°`` of the
    joint tilt; a distance whose ray lies on or above its matrix's horizon is NaN (a positive
    play makes the joints report too little tilt, which can lift the other robot's foot above
    the joint matrix's horizon).

    Parameters
    ----------
    play : float
        The neck's play (true minus commanded angle), rad, in [-0.5, 0.5].
    rng : numpy.random.Generator
        First the walk, then the sensor noise of each processed frame.
    intrinsics, scene, pose, noise, rho, goal_height
        As :func:`robot_distances`.
    body, gait : optional
        The walking body and its gait (None: :data:`worldmodel.vision.walk.AIBO` and
        :data:`worldmodel.vision.walk.AIBO_WALKING`, the Aibo walking on the spot).
    head_tilt : float, optional
        The commanded head tilt (rad), 5° by default (as fig. 2.17).
    duration, fps : float, optional
        The walk's length (s, in (0, 3600]) and frame rate (Hz, in (0, 1000)); 10 s at 30 Hz.
    step : int, optional
        Process every ``step``-th frame (6: 5 Hz).

    Returns
    -------
    numpy.ndarray
        ``(n, 6)`` as :func:`robot_distances`, NaN where a ray misses the ground.

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    NotDetectedError, NoRootError
        As :func:`robot_distances`.
    """
    play = v.in_range("play", play, -0.5, 0.5)
    body = walk.AIBO if body is None else v.instance("body", body, walk.Body)
    gait = walk.AIBO_WALKING if gait is None else v.instance("gait", gait, walk.Gait)
    head = v.in_range("head_tilt", head_tilt, -1.4, 1.4)
    duration = v.in_range("duration", duration, 0.0, 3600.0, closed=False)
    rng = v.generator("rng", rng)
    trace = walk.walk(dataclasses.replace(body, head_tilt=head),
                      dataclasses.replace(gait, neck_offset=play),
                      duration=duration, fps=fps, rng=rng)
    return robot_distances(trace, rng, intrinsics=intrinsics, scene=scene, pose=pose,
                           noise=noise, rho=rho, goal_height=goal_height, neck=body.neck,
                           step=step, neck_search=min(abs(play) + math.radians(15), 0.69),
                           above_horizon="nan")


def approach(rng: np.random.Generator, intrinsics: CameraIntrinsics, *, noise: float,
             rho: float, n: int = 200, fps: float = 5.0, field: Field = SPL_2010,
             ball: ArrayLike = (1500.0, 0.0), distances: ArrayLike = (1750.0, 250.0),
             body: walk.Body | None = None, gait: walk.Gait | None = None) -> Array:
    """A humanoid walks towards a ball: its distance by size and by bearing (§2.4.2, fig. 2.18).

    The robot stands on the line ``y = ball[1]``, facing the ball, at distances from
    ``distances[0]`` to ``distances[1]`` (evenly over ``n`` frames); its head tracks the ball
    (the commanded tilt points the camera at it). Each frame is rendered from the true camera
    pose; the ball's distance is computed from its size (2.17), with the joint camera's height,
    and from its bearing (2.14), with the joint camera's tilt.

    Parameters
    ----------
    rng
        The random generator: first the walk, then the sensor noise of each frame.
    intrinsics
        The robot's camera intrinsics.
    noise
        The sensor noise, grey levels, in [0, 100].
    rho
        The ball's radius (mm), in (0, 1000).
    n
        Frames, in [2, 100000].
    fps
        Frames per second, in (0, 1000) (5 for the A-series, appendix B), and at least
        ``n / 1e5`` (the walk lasts at most 1e5 s).
    field
        The field to render (its lines and goals).
    ball
        The ball's position ``(x, y)`` on the field (mm), within :data:`MAX_TARGET` of the
        origin.
    distances
        The robot's first and last distance from the ball (mm), each in (0, 10000).
    body, gait
        The robot and how it sways (default the humanoid of :mod:`worldmodel.vision.walk`).

    Returns
    -------
    numpy.ndarray
        ``(n, 4)``: frame index, the true, the size-based and the bearing-based distance (mm).

    Raises
    ------
    ValueError
        If an argument is invalid (the message names it).
    NotDetectedError
        If a frame shows no ball.
    HorizonError
        If the ball's centre is seen above the joint camera's horizon.
    """
    rng, k = v.generator("rng", rng), _intrinsics(intrinsics)
    noise, rho = _noise(noise), _rho(rho)
    n = v.integer("n", n, minimum=2, maximum=100_000)
    fps = v.in_range("fps", fps, 0.0, 1e3, closed=False)
    if n / fps > 1e5:
        raise ValueError(f"fps must be at least n / 1e5 s (the walk lasts at most 1e5 s): "
                         f"{n} frames at fps = {fps!r} take {n / fps:.3g} s")
    field = v.instance("field", field, Field)
    bx, by = (float(x) for x in _target("ball", ball))
    d_first, d_last = (float(x) for x in v.finite_array("distances", distances, shape=(2,)))
    for d_end in (d_first, d_last):
        v.in_range("distances", d_end, 0.0, 1e4, closed=False)
    body = walk.HUMANOID if body is None else v.instance("body", body, walk.Body)
    gait = walk.HUMANOID_WALKING if gait is None else v.instance("gait", gait, walk.Gait)
    d = np.linspace(d_first, d_last, n)           # to the ball, mm
    heads = np.arctan((body.height - rho) / d)
    trace = walk.walk(body, gait, duration=n / fps, fps=fps, rng=rng, head_tilt=heads)
    scene = dataclasses.replace(render.Scene.from_field(field),
                                balls=(render.Ball(bx, by, rho),))
    rows = []
    for i in range(n):
        shot = render.render(trace.true_camera(i, k), scene, rng=rng,
                             pose=Pose2D(bx - d[i], by, 0.0), noise=noise)
        joint = trace.joint_camera(i, k)
        obs = measurements.ball_measurement(k, detection.detect_ball(shot.image))
        rows.append((i, shot.truth.balls[0].distance,
                     measurements.size_distance(obs.alpha, joint.pose.height, rho),
                     measurements.bearing_distance(joint, ball_pixel(k, obs), rho)))
    return np.array(rows)


# ----------------------------------------------------------------- a point of a field line


def nearest_crossing_line(lines: Sequence[detection.DetectedLine],
                          intrinsics: CameraIntrinsics) -> detection.DetectedLine:
    """The nearest detected line across the image's central column (§2.4.2, fig. 2.19).

    Of the nearly horizontal lines (direction's vertical component below 0.3) that extend
    :data:`CENTRAL_HALF_WIDTH` px either side of the central column, the one that crosses the
    column lowest in the image -- the nearest on the ground (for the humanoid before the
    penalty area: its front line).

    Parameters
    ----------
    lines
        Detected lines (:func:`worldmodel.vision.detection.detect_lines`).
    intrinsics
        The camera's intrinsics (its principal point gives the central column).

    Returns
    -------
    DetectedLine

    Raises
    ------
    ValueError
        If ``lines`` is not a sequence of detected lines or ``intrinsics`` is invalid.
    NotDetectedError
        If no line crosses the central column so.
    """
    items = v.sequence("lines", lines, "a sequence of DetectedLine")
    for i, ln in enumerate(items):
        v.instance(f"lines[{i}]", ln, detection.DetectedLine)
    k = _intrinsics(intrinsics)
    w = CENTRAL_HALF_WIDTH
    across = [ln for ln in items if abs(ln.direction[1]) < 0.3
              and ln.endpoints[:, 0].min() < k.cx - w
              and ln.endpoints[:, 0].max() > k.cx + w]
    if not across:
        raise NotDetectedError(f"no nearly horizontal line across the image's central column "
                               f"(u = {k.cx:g} +- {w:g} px) among {len(items)} lines")
    return max(across, key=lambda ln: -(ln.line[2] + ln.line[0] * k.cx) / ln.line[1])


def line_point_distance(camera: Camera, line: detection.DetectedLine,
                        intrinsics: CameraIntrinsics) -> float:
    """The distance (mm) from the robot to a detected field line (§2.4.2, fig. 2.19).

    Two points of the line, at :data:`CENTRAL_HALF_WIDTH` px either side of the image's
    central column, are projected onto the ground with ``camera`` (2.12)-(2.14); the result is
    the distance of the robot's origin from the ground line through them -- the distance to
    the foot of the perpendicular, the line's point straight ahead.

    Parameters
    ----------
    camera
        The camera matrix to project with (from the joints, or corrected).
    line
        The detected line (:func:`nearest_crossing_line`).
    intrinsics
        The camera's intrinsics (its principal point gives the central column).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If an argument is invalid, or the line is vertical in the image.
    HorizonError
        If a point of the line lies above the camera's horizon.
    """
    cam = v.instance("camera", camera, Camera, "a worldmodel Camera")
    ln = v.instance("line", line, detection.DetectedLine)
    k = _intrinsics(intrinsics)
    d, p0 = ln.direction, ln.endpoints[0]
    if abs(d[0]) < 1e-9:
        raise ValueError("line must not be vertical in the image (it would not cross the "
                         "rows either side of the central column)")
    w = CENTRAL_HALF_WIDTH
    t = (np.array([k.cx - w, k.cx + w]) - p0[0]) / d[0]
    g = cam.ground_point(p0 + t[:, None] * d)[:, :2]
    e = (g[1] - g[0]) / np.linalg.norm(g[1] - g[0])
    return float(abs(e[0] * g[0][1] - e[1] * g[0][0]))
