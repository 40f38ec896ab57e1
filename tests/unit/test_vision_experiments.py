"""Tests of worldmodel.vision.experiments: the experiments of thesis §2.4 on synthetic images.

The properties are the thesis' claims as chapter 2.4 states and asserts them, checked on
short runs (a few frames each) and, where a claim is geometric, against an independent
formula written here from the text:

* a tilt error moves the bearing-based distance along the ray: with the ray's depression
  :math:`\\theta = \\arctan((h - \\rho)/d)` and a camera tilted by :math:`\\delta` more than the
  joints report, the distance read is :math:`(h - \\rho)/\\tan(\\theta - \\delta)`, to first order
  :math:`(d^2 + (h - \\rho)^2)/(h - \\rho)\\cdot\\delta` too long (the chapter's sensitivity); the
  size-based distance (2.17) does not use the tilt;
* a cell of the ground grid seen at the depression :math:`\\theta` and projected back with a
  tilt :math:`\\delta` too large keeps the aspect ratio :math:`\\sin\\theta/\\sin(\\theta+\\delta)`
  (to first order; exercise ex-grid-aspect);
* orderings of methods (the goal's horizon beats the joints, the corner's tilt beats the
  joints) as the chapter asserts them over its full runs.

Ledger labels (fig-2-1, eq-2-17, ...) name the figure or equation each test covers.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from worldmodel.core.exceptions import NotDetectedError
from worldmodel.core.field import AIBO_2005, SPL_2010
from worldmodel.core.geometry import Pose2D
from worldmodel.vision import detection, experiments as vx, measurements, reference
from worldmodel.vision import render, robots, walk
from worldmodel.vision.camera import Camera, CameraPose

rad = math.radians

AIBO = robots.AIBO_ERS7
K_AIBO = AIBO.intrinsics()
K_HUM = robots.A_SERIES.intrinsics(fov_h_deg=60.0, fov_v_deg=46.8)
RHO = 45.0                     # the ball of fig. 2.11 (mm)
GOAL_H = 300.0                 # the four-legged goal's height, as the chapter assumes
NOISE = 6.0                    # the Aibo's sensor noise (grey levels)
FIELD = render.Scene.from_field(AIBO_2005, goal_height=GOAL_H, post_width=50.0)
CENTRE = Pose2D(0.0, 0.0, math.pi)          # the centre spot, facing the blue goal
CORNER = np.array([-2700.0, 2000.0])       # the blue goal's left field corner


def ahead(x: float, y: float) -> tuple[float, float]:
    """A point in the frame of the robot at CENTRE, on the field."""
    return tuple(CENTRE @ np.array([x, y]))


GRID = render.Grid(*ahead(350.0, -400.0), nx=3, ny=4, cell=200.0, line_width=30.0,
                   heading=math.pi)
SCENE_DIST = dataclasses.replace(
    FIELD, balls=(render.Ball(*ahead(1100.0, -50.0), RHO),),
    robots=(render.Robot(*ahead(1400.0, -420.0), heading=math.atan2(-420.0, 1400.0)),))
SCENE_GRID = dataclasses.replace(FIELD, grids=(GRID,))
AT_CORNER = dict(corner=CORNER, scene=FIELD, intrinsics=K_AIBO, noise=NOISE)

#: a robot standing still whose joints err only by a constant, unseen head tilt ``delta``
#: (no sway, no sensor noise, no neck chain: the camera height stays right)
STILL = walk.Body(head_tilt=rad(10.0), height=150.0)


def offset_gait(delta_deg: float) -> walk.Gait:
    return walk.Gait(neck_noise=0.0, neck_offset=rad(delta_deg), seen_fraction=0.0)


def rms(e) -> float:
    return float(np.sqrt(np.nanmean(np.square(e))))


def bearing_read(d: float, h: float, delta: float) -> float:
    """The distance read by bearing when the camera looks ``delta`` further down than the
    joints say: the ray of depression theta = atan(h / d) taken as theta - delta."""
    return h / math.tan(math.atan2(h, d) - delta)


# ----------------------------------------------------------- fig-2-1: size against bearing


def _ball_run(delta_deg: float, d: float = 920.0, frames: int = 3) -> np.ndarray:
    scene = dataclasses.replace(FIELD, balls=(render.Ball(*ahead(d, 0.0), RHO),))
    trace = walk.walk(STILL, offset_gait(delta_deg), duration=frames / 10.0, fps=10.0,
                      rng=np.random.default_rng(1))
    return vx.size_and_bearing(trace, K_AIBO, scene, CENTRE, np.random.default_rng(2),
                               noise=NOISE, rho=RHO)


def test_size_and_bearing_agree_at_near_range_fig_2_1_eq_2_17_eq_2_14():
    """fig-2-1, eq-2-17, eq-2-14: with the joints right, the ball 92 cm ahead is found at its
    distance by size and by bearing alike -- both within 1 % of the truth, and of each other
    within 1.5 %."""
    r = _ball_run(0.0)
    assert r.shape == (3, 4)
    true, size, bearing = r[:, 1], r[:, 2], r[:, 3]
    assert np.allclose(true, 920.0, atol=1.0)
    assert np.all(np.abs(size - true) < 0.01 * true)
    assert np.all(np.abs(bearing - true) < 0.01 * true)
    assert np.all(np.abs(size - bearing) < 0.015 * true)


def test_bearing_degrades_with_tilt_error_size_does_not_fig_2_1():
    """fig-2-1: an unseen tilt error of 0.5°, 1°, 2° makes the bearing-based distance too long
    by what the ray's geometry predicts ((h - rho) / tan(theta - delta), within 2 %; the first
    order sensitivity (d^2 + (h - rho)^2)/(h - rho) per radian at 0.5°, within 15 %), growing
    with the error, while the size-based distance stays within 1 % of the truth."""
    hc = STILL.height - RHO
    errors = []
    for delta in (0.5, 1.0, 2.0):
        r = _ball_run(delta)
        true, size, bearing = r[:, 1], r[:, 2], r[:, 3]
        assert np.all(np.abs(size - true) < 0.01 * true)
        expected = bearing_read(920.0, hc, rad(delta))
        assert np.allclose(bearing, expected, rtol=0.02)
        errors.append(float(np.mean(bearing - true)))
    assert errors[0] > 0 and np.all(np.diff(errors) > 0)
    per_rad = (920.0 ** 2 + hc ** 2) / hc
    assert errors[0] == pytest.approx(per_rad * rad(0.5), rel=0.15)


def test_size_and_bearing_use_only_the_rng_passed():
    """Every random draw comes from the rng argument: the same seed gives the same run
    whatever numpy's global state, another seed other sensor noise (other distances)."""
    scene = dataclasses.replace(FIELD, balls=(render.Ball(*ahead(920.0, 0.0), RHO),))
    trace = walk.walk(STILL, offset_gait(0.0), duration=0.2, fps=10.0,
                      rng=np.random.default_rng(0))
    runs = []
    for global_seed, seed in ((0, 7), (1, 7), (0, 8)):
        np.random.seed(global_seed)
        runs.append(vx.size_and_bearing(trace, K_AIBO, scene, CENTRE,
                                        np.random.default_rng(seed), noise=NOISE, rho=RHO))
    assert np.array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0][:, 2], runs[2][:, 2])


def test_ball_pixel_is_the_centre_direction():
    """The pixel of ball_pixel lies on the ray to the ball's centre: with an exact
    observation (reference.ball_observation) the camera projects the centre there."""
    cam = AIBO.camera(tilt=rad(10.0))
    centre = np.array([900.0, 120.0, RHO])
    obs = reference.ball_observation(cam, centre, RHO)
    assert np.allclose(vx.ball_pixel(K_AIBO, obs), cam.project(centre), atol=1e-6)


# ----------------------------------------------------------- fig-2-7: the horizon on the goal


def test_horizon_from_the_goal_beats_the_joints_fig_2_7_eq_2_28():
    """fig-2-7, eq-2-28, eq-2-36: walking on the spot (1 s, 10 frames), the tilt read off the
    goal's posts by the intercept theorem is off by less than a quarter of the joints' error
    and by less than 0.2° on average; the roll from the horizon line beats the joints'; the
    implicit method on one post beats the joints too. The first columns are the trace's own
    true and joint tilts."""
    trace = walk.walk(dataclasses.replace(walk.AIBO, head_tilt=rad(8.0)), walk.AIBO_WALKING,
                      duration=1.0, fps=10.0, rng=np.random.default_rng([27, 1]))
    hz = vx.horizon_frames(trace, K_AIBO, SCENE_DIST, CENTRE, np.random.default_rng(3),
                           noise=NOISE, goal_height=GOAL_H, step=1)
    assert hz.shape == (10, 7)
    assert np.array_equal(hz[:, 0], [p.tilt for p in trace.true])
    assert np.array_equal(hz[:, 1], [p.tilt for p in trace.joint])
    e_joint, e_goal, e_impl = (np.abs(hz[:, j] - hz[:, 0]) for j in (1, 2, 3))
    assert np.mean(e_goal) < np.mean(e_joint) / 4
    assert np.mean(e_goal) < rad(0.2)
    assert np.mean(e_impl) < np.mean(e_joint)
    assert np.mean(np.abs(hz[:, 6] - hz[:, 4])) < np.mean(np.abs(hz[:, 5] - hz[:, 4]))


# ----------------------------------------------------------- fig-2-14: the calibration grid


def _exact_grid(cam: Camera) -> tuple[detection.GridDetection, np.ndarray]:
    """The crossings of a 4 x 4 grid of 200 mm cells 350-1150 mm ahead, projected exactly."""
    xs, ys = 350.0 + 200.0 * np.arange(5), -400.0 + 200.0 * np.arange(5)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([X, Y, np.zeros_like(X)], axis=-1).reshape(-1, 3)
    px = cam.project(pts).reshape(5, 5, 2)
    return detection.GridDetection((), (), px, np.ones((5, 5), bool)), xs


@pytest.mark.parametrize("delta_deg", [1.0, 2.0])
def test_grid_cells_square_with_true_camera_distorted_by_tilt_fig_2_14(delta_deg):
    """fig-2-14: projected with the true camera the grid's cells are square with right angles
    (to 1e-9); with a tilt too large by delta each cell's |ln aspect ratio| is
    |ln(sin(theta) / sin(theta + delta))| for its centre's depression theta (within 5 %), and
    its corners are no longer right angles (median deviation above 0.5° per degree)."""
    cam = Camera(K_AIBO, CameraPose(height=150.0, tilt=rad(8.0)))
    grid, xs = _exact_grid(cam)
    aspect, angle = vx.grid_cells(cam, grid)
    assert len(aspect) == 16 and len(angle) == 32
    assert max(aspect) < 1e-9 and max(angle) < 1e-9
    aspect, angle = vx.grid_cells(cam.with_pose(tilt=rad(8.0 + delta_deg)), grid)
    th = np.arctan(150.0 / (xs[:-1] + 100.0))                   # the cells' centres
    first_order = np.abs(np.log(np.sin(th) / np.sin(th + rad(delta_deg))))
    assert np.allclose(np.reshape(aspect, (4, 4)), first_order[:, None], rtol=0.05)
    assert np.median(angle) > 0.5 * delta_deg


def test_grid_cells_skip_missing_crossings():
    """A cell is measured only if its four crossings were found: one missing crossing of the
    4 x 4 cells removes the (up to four) cells around it."""
    cam = Camera(K_AIBO, CameraPose(height=150.0, tilt=rad(8.0)))
    grid, _ = _exact_grid(cam)
    valid = grid.valid.copy()
    valid[2, 2] = False
    aspect, angle = vx.grid_cells(cam, dataclasses.replace(grid, valid=valid))
    assert len(aspect) == 12 and len(angle) == 24


def test_grid_cells_on_a_rendered_frame_fig_2_14():
    """fig-2-14: on a rendered, noisy frame the detected crossings projected with the true
    camera give nearly square cells -- what the detection costs: median |ln aspect| below
    0.06 (the far cells' crossings are a few pixels apart), corners within 0.5° -- while with
    a tilt 2° too large both medians are more than three times that of the true camera."""
    cam = AIBO.camera(tilt=rad(8.0))
    shot = render.render(cam, SCENE_GRID, rng=np.random.default_rng(5), pose=CENTRE,
                         noise=NOISE)
    grid = detection.detect_grid(shot.image)
    aspect, angle = vx.grid_cells(cam, grid)
    assert len(aspect) >= 6
    a_true, g_true = np.median(aspect), np.median(angle)
    a_bad, g_bad = (np.median(x) for x in vx.grid_cells(cam.with_pose(tilt=rad(10.0)), grid))
    assert a_true < 0.06 and g_true < 0.5
    assert a_bad > 3 * a_true and g_bad > 3 * g_true


# ----------------------------------------------------------- fig-2-15: field-line corners


@pytest.mark.parametrize("inside", [True, False])
@pytest.mark.parametrize("distance", [400.0, 700.0])
def test_corner_pose_on_the_bisector_facing_the_corner(inside, distance):
    """The robot stands ``distance`` from the corner on its bisector, inside the field (x
    larger, y smaller than the corner's) or outside, and faces the corner (it lies straight
    ahead, on the robot's x axis)."""
    pose = vx.corner_pose(CORNER, inside, distance)
    offset = np.array([pose.x, pose.y]) - CORNER
    assert math.hypot(*offset) == pytest.approx(distance)
    assert abs(offset[0] + offset[1]) < 1e-9                    # on the bisector
    assert (offset[0] > 0) == inside
    seen = render.ground_to_robot(pose, CORNER)
    assert seen[0] == pytest.approx(distance) and abs(seen[1]) < 1e-9


@pytest.mark.parametrize("offset_deg", [-5.0, 5.0, 10.0])
def test_corner_tilt_exact_corner_eq_2_27(offset_deg):
    """eq-2-27: for the exact image of a right-angled ground corner, the tilt whose projection
    is a right angle is the camera's true tilt (to 1e-9 rad), whatever the joint tilt the
    search starts from (5° to 10° off)."""
    cam = Camera(K_AIBO, CameraPose(height=150.0, tilt=0.3))
    p1, p2, p3 = reference.order_corner_points([600.0, 0.0], [450.0, 150.0],
                                               [450.0, -150.0])
    px = cam.project(np.array([[*p1, 0.0], [*p2, 0.0], [*p3, 0.0]]))
    corner = detection.DetectedCorner("L", tuple(px[0]), tuple(px[1]), tuple(px[2]), (0, 1))
    tilt = vx.corner_tilt(K_AIBO, corner, cam.with_pose(tilt=0.3 + rad(offset_deg)))
    assert tilt == pytest.approx(0.3, abs=1e-9)


def _ambiguous_corners(n: int) -> list[tuple[float, float, detection.DetectedCorner, list]]:
    """n exact corner views (seeded search) for which (2.27) has several roots in the
    bracket about a joint tilt 0.03 rad off: (true tilt, joint tilt, corner, roots)."""
    from worldmodel.core.exceptions import AmbiguousRootError
    rng, out = np.random.default_rng(0), []
    while len(out) < n:
        tilt = rng.uniform(0.1, 0.6)
        cam = Camera(K_AIBO, CameraPose(height=150.0, tilt=tilt))
        c, a = np.array([rng.uniform(300, 900), rng.uniform(-150, 150)]), rng.uniform(-3, 3)
        e1, e2 = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
        jt = tilt + rng.choice([-0.03, 0.03])
        try:
            pts = reference.order_corner_points(c, c + 200.0 * e1, c + 200.0 * e2)
            px = cam.project(np.array([[*p, 0.0] for p in pts]))
            reference.tilt_from_corner(K_AIBO, px, 150.0, tilt0=jt, bracket=(
                jt - vx.CORNER_SEARCH, min(jt + vx.CORNER_SEARCH, vx.CORNER_TILT_MAX)))
        except AmbiguousRootError as e:
            corner = detection.DetectedCorner("L", tuple(px[0]), tuple(px[1]), tuple(px[2]),
                                              (0, 1))
            out.append((tilt, jt, corner, e.roots))
        except ValueError:              # out of view, no root, degenerate: not this test's
            pass
    return out


def test_corner_tilt_takes_the_root_nearest_the_joints_eq_2_27():
    """eq-2-27: where the right-angle condition has several roots in the bracket, the tilt is
    the root nearest the joint tilt -- for a joint tilt 0.03 rad off, the true one (to
    1e-7 rad) whenever every other root lies farther from it."""
    for tilt, jt, corner, roots in _ambiguous_corners(3):
        got = vx.corner_tilt(K_AIBO, corner, Camera(K_AIBO, CameraPose(height=150.0, tilt=jt)))
        assert got == min(roots, key=lambda r: abs(r - jt))
        if all(abs(r - jt) > 0.06 for r in roots if abs(r - tilt) > 1e-6):
            assert got == pytest.approx(tilt, abs=1e-7)


@pytest.mark.parametrize("inside, distance, tilt_deg", [(True, 400.0, 20.0),
                                                        (False, 500.0, 15.0),
                                                        (True, 700.0, 12.0)])
def test_corner_tilt_recovers_true_tilt_noise_free_fig_2_15_eq_2_27(inside, distance,
                                                                    tilt_deg):
    """fig-2-15, eq-2-27: on noise-free synthetic views of the field corner, from inside and
    outside, the tilt from the detected L corner is within 0.3° of the true tilt, with the
    joint tilt 5° too small or 10° too large; the corner's distance by bearing with the
    corrected camera is then within 2 % of the truth."""
    pose = vx.corner_pose(CORNER, inside, distance)
    cam = Camera(K_AIBO, CameraPose(height=150.0, tilt=rad(tilt_deg)))
    shot = render.render(cam, FIELD, rng=np.random.default_rng(0), pose=pose, noise=0.0)
    found = next(c for c in detection.detect_corners(shot.image) if c.kind == "L")
    for off in (-5.0, 10.0):
        tilt = vx.corner_tilt(K_AIBO, found, cam.with_pose(tilt=rad(tilt_deg + off)))
        assert abs(tilt - rad(tilt_deg)) < rad(0.3)
        d = measurements.bearing_distance(cam.with_pose(tilt=tilt), found.point)
        assert d == pytest.approx(distance, rel=0.02)


def test_corner_run_walking_corrected_distance_right_fig_2_15():
    """fig-2-15 (II): walking on the spot before a corner seen from outside (1 s, 10
    frames), the corner's distance with the tilt from the corner is off by less than 20 mm
    (RMS) and by less than a third of the joint matrix's error; the corrected tilt is within
    0.5° of the true one in every frame. The true distance is the one the robot stands at."""
    r = vx.corner_run(np.random.default_rng([215, 1]), False, walk.AIBO_WALKING, 0.0,
                      rad(15.0), 500.0, duration=1.0, fps=10.0, step=1, **AT_CORNER)
    assert r.shape == (10, 6)
    assert np.allclose(r[:, 1], 500.0)
    joint, corrected = rms(r[:, 2] - r[:, 1]), rms(r[:, 3] - r[:, 1])
    assert corrected < 20.0 and corrected < joint / 3
    assert np.all(np.abs(r[:, 5]) < 0.5)


def test_corner_run_lifted_tilt_right_height_wrong_fig_2_15():
    """fig-2-15 (I): with the rear legs lifted (30° of unseen body pitch; frames after the
    ramp) the joint matrix has no ground point for the corner, the tilt from the corner is
    within 1° of the truth, and the corrected distance is right (within 25 mm) only at the
    camera's true position -- with the joints' camera height it is more than 50 mm too long
    (the chapter's documented disagreement: the lift lowers the camera)."""
    r = vx.corner_run(np.random.default_rng([215, 1]), True, walk.AIBO_STANDING, rad(30),
                      0.0, 400.0, duration=3.0, fps=5.0, step=1, **AT_CORNER)
    after = r[r[:, 0] > 2.2]
    assert len(after) == 3
    assert np.all(np.isnan(after[:, 2]))
    assert np.all(np.abs(after[:, 5]) < 1.0)
    assert np.all(np.abs(after[:, 4] - after[:, 1]) < 25.0)
    assert np.all(after[:, 3] - after[:, 1] > 50.0)


def test_corner_views_is_a_frame_of_corner_run_fig_2_15():
    """fig-2-15: corner_views shows the frame of the same walk (same rng draws) that
    corner_run measures: its corrected camera gives the distance corner_run records."""
    args = (False, walk.AIBO_WALKING, 0.0, rad(15.0), 500.0)
    run = vx.corner_run(np.random.default_rng(9), *args, duration=1.0, fps=10.0, step=5,
                        **AT_CORNER)
    shot, found, joint, corrected, arms = vx.corner_views(
        np.random.default_rng(9), *args, 0.0, duration=1.0, fps=10.0, **AT_CORNER)
    assert found.kind == "L" and len(arms) == 2
    assert measurements.bearing_distance(corrected, found.point) == run[0, 3]
    assert measurements.bearing_distance(joint, found.point) == run[0, 2]
    assert np.allclose(arms[0][0], arms[1][0]) and arms[0][0][0] == pytest.approx(500.0)


# ----------------------------------------------------------- fig-2-17: the other robot


def test_robot_distances_goal_best_joints_worst_fig_2_17_eq_2_18_eq_2_40():
    """fig-2-17, eq-2-18, eq-2-40: walking on the spot (1 s, 10 frames), the other robot's
    distance is worst with the joint matrix (more than three times any correction's RMS
    error), best with the horizon on the goal, and nearly the same corrected by the ball
    directly and with the neck chain (within 15 %)."""
    trace = walk.walk(dataclasses.replace(walk.AIBO, head_tilt=rad(5.0)), walk.AIBO_WALKING,
                      duration=1.0, fps=10.0, rng=np.random.default_rng([217, 1]))
    r = vx.robot_distances(trace, np.random.default_rng(4), intrinsics=K_AIBO,
                           scene=SCENE_DIST, pose=CENTRE, noise=NOISE, rho=RHO,
                           goal_height=GOAL_H, neck=walk.AIBO.neck, step=1)
    assert r.shape == (10, 6)
    joint, ball, neck, goal = (rms(r[:, 2 + m] - r[:, 1]) for m in range(4))
    assert goal < ball and goal < neck
    assert joint > 3 * max(ball, neck, goal)
    assert abs(ball - neck) < 0.15 * ball


def test_neck_play_of_appendix_b1_breaks_the_joints_not_the_corrections_fig_2_17_app_B_1():
    """fig-2-17 with appendix B.1's neck play ("teilweise bis zu 10°", THESIS_NECK_PLAY):
    1 s at 10 Hz. With -10° the joint matrix's distance is off by far more than any
    correction's (RMS); with +10° the joints report so little tilt that the other robot's foot
    lies above the joint matrix's horizon (NaN), while every correction still gives a distance
    within 15 % of the truth."""
    assert vx.THESIS_NECK_PLAY == pytest.approx(rad(10.0))
    runs = {sign: vx.neck_play_distances(sign * vx.THESIS_NECK_PLAY,
                                         np.random.default_rng([2172, 1]), duration=1.0,
                                         fps=10.0, step=1, **RD_ARGS_NO_NECK)
            for sign in (-1, 1)}
    for sign, r in runs.items():
        assert r.shape == (10, 6)
        corrected = r[:, 3:] - r[:, 1:2]
        assert np.all(np.isfinite(corrected))
        assert np.all(np.abs(corrected) < 0.15 * r[:, 1:2])
    minus = runs[-1]
    assert rms(minus[:, 2] - minus[:, 1]) > 5 * max(rms(minus[:, 3 + m] - minus[:, 1])
                                                    for m in range(3))
    assert np.all(np.isnan(runs[1][:, 2]))


def test_neck_play_distances_is_robot_distances_on_the_replayed_walk():
    """neck_play_distances walks with the gait's neck_offset replaced and then runs
    robot_distances with the same generator: the same rows."""
    play = rad(4.0)
    got = vx.neck_play_distances(play, np.random.default_rng(9), duration=0.5, fps=10.0,
                                 step=1, **RD_ARGS_NO_NECK)
    rng = np.random.default_rng(9)
    trace = walk.walk(dataclasses.replace(walk.AIBO, head_tilt=rad(5.0)),
                      dataclasses.replace(walk.AIBO_WALKING, neck_offset=play),
                      duration=0.5, fps=10.0, rng=rng)
    want = vx.robot_distances(trace, rng, step=1, neck_search=play + rad(15), **RD_ARGS)
    np.testing.assert_array_equal(got, want)


# ----------------------------------------------------------- fig-2-18: the approach


def test_approach_bearing_error_grows_with_distance_fig_2_18():
    """fig-2-18: approaching the ball from 1.75 m to 0.25 m with an unseen tilt error of 1°,
    the bearing-based distance is off by what the ray's geometry predicts (within 3 % of the
    distance) -- an error that shrinks as the robot comes nearer, (d^2 + h^2)/h per radian --
    while the size-based distance stays within 2 %."""
    gait = walk.Gait(neck_noise=0.0, neck_offset=rad(1.0), seen_fraction=0.0)
    r = vx.approach(np.random.default_rng(5), K_HUM, noise=4.0, rho=RHO, n=6, gait=gait)
    assert r.shape == (6, 4)
    assert np.array_equal(r[:, 0], np.arange(6))
    true, size, bearing = r[:, 1], r[:, 2], r[:, 3]
    assert np.allclose(true, np.linspace(1750.0, 250.0, 6), rtol=0.01)
    assert np.all(np.abs(size - true) < 0.02 * true)
    hc = walk.HUMANOID.height - RHO
    expected = np.array([bearing_read(d, hc, rad(1.0)) for d in true])
    assert np.allclose(bearing, expected, rtol=0.03)
    error = np.abs(bearing - true)
    assert error[0] > 3 * error[-1] and np.all(np.diff(error[:4]) < 0)


def test_approach_default_geometry_fig_2_18():
    """fig-2-18: the humanoid's head tracks the ball, so the ball stays in view and the true
    distances run evenly from 1.75 m to 0.25 m; with the preset gait both estimates stay
    within 25 % of the truth."""
    r = vx.approach(np.random.default_rng([218, 1]), K_HUM, noise=4.0, rho=RHO, n=4)
    assert np.allclose(r[:, 1], [1750.0, 1250.0, 750.0, 250.0], rtol=0.01)
    assert np.all(np.abs(r[:, 2:] - r[:, 1:2]) < 0.25 * r[:, 1:2])


# ----------------------------------------------------------- fig-2-19: the field line


def test_line_point_distance_ball_corrects_the_tilt_fig_2_19_eq_2_18():
    """fig-2-19, eq-2-18: the humanoid 1.4 m before the penalty area's front line; with the
    true camera the distance to the line's point ahead is right within 10 mm; a tilt error of
    ±2° puts it more than 100 mm off; with the tilt from the ball it is right within 15 mm
    again."""
    scene = dataclasses.replace(render.Scene.from_field(SPL_2010),
                                balls=(render.Ball(1900.0, 0.0, RHO),))
    cam = Camera(K_HUM, CameraPose(height=500.0, tilt=rad(23.0)))
    shot = render.render(cam, scene, rng=np.random.default_rng(1), pose=Pose2D(1000.0, 0.0, 0.0),
                         noise=4.0)
    line = vx.nearest_crossing_line(detection.detect_lines(shot.image), K_HUM)
    assert vx.line_point_distance(cam, line, K_HUM) == pytest.approx(1400.0, abs=10.0)
    obs = measurements.ball_measurement(K_HUM, detection.detect_ball(shot.image))
    for err in (-2.0, 2.0):
        joint = cam.with_pose(tilt=rad(23.0 + err))
        assert abs(vx.line_point_distance(joint, line, K_HUM) - 1400.0) > 100.0
        tilt = reference.tilt_from_ball(obs.alpha, obs.gamma, joint.pose.height, RHO)
        corrected = vx.line_point_distance(joint.with_pose(tilt=tilt), line, K_HUM)
        assert corrected == pytest.approx(1400.0, abs=15.0)


def test_nearest_crossing_line_none_across_the_centre():
    """No detected line crosses the central column: NotDetectedError (not a bare max())."""
    with pytest.raises(NotDetectedError):
        vx.nearest_crossing_line([], K_HUM)


# ----------------------------------------------------------- bad arguments


def _trace():
    return walk.walk(STILL, offset_gait(0.0), duration=0.1, fps=10.0,
                     rng=np.random.default_rng(0))


def _obs():
    return reference.ball_observation(AIBO.camera(tilt=0.2), [900.0, 0.0, RHO], RHO)


def _line():
    return detection.DetectedLine((0.0, 1.0, -100.0), np.array([[0.0, 100.0], [300.0, 100.0]]),
                                  4.0, 100)


BALL_ARGS = dict(noise=NOISE, rho=RHO)
HZ_ARGS = dict(noise=NOISE, goal_height=GOAL_H)
RD_ARGS = dict(intrinsics=K_AIBO, scene=SCENE_DIST, pose=CENTRE, noise=NOISE, rho=RHO,
               goal_height=GOAL_H, neck=walk.AIBO.neck)
RD_ARGS_NO_NECK = {k: val for k, val in RD_ARGS.items() if k != "neck"}
CORNER_ARGS = (True, walk.AIBO_STANDING, 0.0, 0.0, 400.0)
RNG = np.random.default_rng

BAD_CALLS = {
    "ball_pixel observation": (lambda: vx.ball_pixel(K_AIBO, None), "observation"),
    "ball_pixel intrinsics": (lambda: vx.ball_pixel("aibo", _obs()), "intrinsics"),
    "size_and_bearing trace": (lambda: vx.size_and_bearing(
        [], K_AIBO, FIELD, CENTRE, RNG(0), **BALL_ARGS), "trace"),
    "size_and_bearing rng int seed": (lambda: vx.size_and_bearing(
        _trace(), K_AIBO, FIELD, CENTRE, 42, **BALL_ARGS), "rng"),
    "size_and_bearing scene": (lambda: vx.size_and_bearing(
        _trace(), K_AIBO, None, CENTRE, RNG(0), **BALL_ARGS), "scene"),
    "size_and_bearing pose": (lambda: vx.size_and_bearing(
        _trace(), K_AIBO, FIELD, (0.0, 0.0, 0.0), RNG(0), **BALL_ARGS), "pose"),
    "size_and_bearing noise": (lambda: vx.size_and_bearing(
        _trace(), K_AIBO, FIELD, CENTRE, RNG(0), noise=-1.0, rho=RHO), "noise"),
    "size_and_bearing rho": (lambda: vx.size_and_bearing(
        _trace(), K_AIBO, FIELD, CENTRE, RNG(0), noise=NOISE, rho=0.0), "rho"),
    "size_and_bearing step": (lambda: vx.size_and_bearing(
        _trace(), K_AIBO, FIELD, CENTRE, RNG(0), step=0, **BALL_ARGS), "step"),
    "horizon_frames goal_height": (lambda: vx.horizon_frames(
        _trace(), K_AIBO, FIELD, CENTRE, RNG(0), noise=NOISE, goal_height=-300.0),
        "goal_height"),
    "horizon_frames colour": (lambda: vx.horizon_frames(
        _trace(), K_AIBO, FIELD, CENTRE, RNG(0), colour="red", **HZ_ARGS), "colour"),
    "horizon_frames intrinsics": (lambda: vx.horizon_frames(
        _trace(), None, FIELD, CENTRE, RNG(0), **HZ_ARGS), "intrinsics"),
    "grid_cells camera": (lambda: vx.grid_cells("camera", None), "camera"),
    "grid_cells grid": (lambda: vx.grid_cells(AIBO.camera(tilt=0.1), np.zeros((2, 2))),
                        "grid"),
    "corner_pose corner": (lambda: vx.corner_pose([1.0, 2.0, 3.0], True, 400.0), "corner"),
    "corner_pose inside": (lambda: vx.corner_pose(CORNER, 1, 400.0), "inside"),
    "corner_pose distance": (lambda: vx.corner_pose(CORNER, True, 0.0), "distance"),
    "corner_tilt corner": (lambda: vx.corner_tilt(K_AIBO, None, AIBO.camera(tilt=0.1)),
                           "corner"),
    "corner_tilt kind": (lambda: vx.corner_tilt(
        K_AIBO, detection.DetectedCorner("T", (1.0, 2.0), (3.0, 4.0), (5.0, 6.0), (0, 1)),
        AIBO.camera(tilt=0.1)), "corner"),
    "corner_tilt joint": (lambda: vx.corner_tilt(
        K_AIBO, detection.DetectedCorner("L", (1.0, 2.0), (3.0, 4.0), (5.0, 6.0), (0, 1)),
        None), "joint"),
    "corner_run rng": (lambda: vx.corner_run(None, *CORNER_ARGS, **AT_CORNER), "rng"),
    "corner_run gait": (lambda: vx.corner_run(
        RNG(0), True, "standing", 0.0, 0.0, 400.0, **AT_CORNER), "gait"),
    "corner_run lift": (lambda: vx.corner_run(
        RNG(0), True, walk.AIBO_STANDING, 2.0, 0.0, 400.0, **AT_CORNER), "lift"),
    "corner_run head_tilt": (lambda: vx.corner_run(
        RNG(0), True, walk.AIBO_STANDING, 0.0, 2.0, 400.0, **AT_CORNER), "head_tilt"),
    "corner_run body": (lambda: vx.corner_run(
        RNG(0), *CORNER_ARGS, body=walk.AIBO_STANDING, **AT_CORNER), "body"),
    "corner_run step": (lambda: vx.corner_run(RNG(0), *CORNER_ARGS, step=-1, **AT_CORNER),
                        "step"),
    "corner_run duration": (lambda: vx.corner_run(
        RNG(0), *CORNER_ARGS, duration=-1.0, **AT_CORNER), "duration"),
    "corner_views at_time": (lambda: vx.corner_views(RNG(0), *CORNER_ARGS, 5.0, **AT_CORNER),
                             "at_time"),
    "corner_views at_time last frame": (lambda: vx.corner_views(
        RNG(0), *CORNER_ARGS, 4.0, **AT_CORNER), "at_time"),
    "robot_distances neck": (lambda: vx.robot_distances(
        _trace(), RNG(0), **{**RD_ARGS, "neck": None}), "neck"),
    "robot_distances rho": (lambda: vx.robot_distances(
        _trace(), RNG(0), **{**RD_ARGS, "rho": math.nan}), "rho"),
    "robot_distances rng": (lambda: vx.robot_distances(_trace(), np.random.RandomState(0),
                                                       **RD_ARGS), "rng"),
    "robot_distances neck_search": (lambda: vx.robot_distances(
        _trace(), RNG(0), neck_search=0.0, **RD_ARGS), "neck_search"),
    "robot_distances above_horizon": (lambda: vx.robot_distances(
        _trace(), RNG(0), above_horizon="inf", **RD_ARGS), "above_horizon"),
    "neck_play_distances play": (lambda: vx.neck_play_distances(
        1.0, RNG(0), **RD_ARGS_NO_NECK), "play"),
    "neck_play_distances body": (lambda: vx.neck_play_distances(
        0.1, RNG(0), body="aibo", **RD_ARGS_NO_NECK), "body"),
    "approach n": (lambda: vx.approach(RNG(0), K_HUM, n=1, **BALL_ARGS), "n"),
    "approach fps": (lambda: vx.approach(RNG(0), K_HUM, fps=0.0, **BALL_ARGS), "fps"),
    "approach distances": (lambda: vx.approach(
        RNG(0), K_HUM, distances=(1750.0, 0.0), **BALL_ARGS), "distances"),
    "approach ball": (lambda: vx.approach(RNG(0), K_HUM, ball=(1.0, math.inf), **BALL_ARGS),
                      "ball"),
    "approach field": (lambda: vx.approach(RNG(0), K_HUM, field="SPL", **BALL_ARGS),
                       "field"),
    "approach gait": (lambda: vx.approach(RNG(0), K_HUM, gait=walk.HUMANOID, **BALL_ARGS),
                      "gait"),
    "nearest_crossing_line lines": (lambda: vx.nearest_crossing_line("lines", K_HUM),
                                    "lines"),
    "nearest_crossing_line lines[0]": (lambda: vx.nearest_crossing_line([None], K_HUM),
                                       r"lines\[0\]"),
    "line_point_distance line": (lambda: vx.line_point_distance(
        AIBO.camera(tilt=0.3), None, K_AIBO), "line"),
    "line_point_distance camera": (lambda: vx.line_point_distance(None, _line(), K_AIBO),
                                   "camera"),
    "line_point_distance vertical": (lambda: vx.line_point_distance(
        AIBO.camera(tilt=0.3), detection.DetectedLine(
            (1.0, 0.0, -50.0), np.array([[50.0, 0.0], [50.0, 100.0]]), 4.0, 100), K_AIBO),
        "line"),
}


@pytest.mark.parametrize("case", sorted(BAD_CALLS))
def test_bad_arguments_raise_value_error_naming_them(case):
    """Bad arguments raise a ValueError whose message names the argument (and, for numbers,
    what is allowed), before any frame is rendered."""
    call, name = BAD_CALLS[case]
    with pytest.raises(ValueError) as info:
        call()
    assert not isinstance(info.value, NotDetectedError)
    assert re.search(rf"(?<![\w.]){name}(?!\w)", str(info.value)), str(info.value)


@pytest.mark.parametrize("call, allowed", [
    (lambda: vx.size_and_bearing(_trace(), K_AIBO, FIELD, CENTRE, RNG(0), noise=101.0,
                                 rho=RHO), r"noise must lie in \[0, 100\]"),
    (lambda: vx.corner_pose(CORNER, True, -5.0), r"distance must lie in \(0, 10000\)"),
    (lambda: vx.approach(RNG(0), K_HUM, n=0, **BALL_ARGS), r"n must be an integer in \[2, "),
    (lambda: vx.corner_run(RNG(0), True, walk.AIBO_STANDING, 0.0, 1.5, 400.0, **AT_CORNER),
     r"head_tilt must lie in \[-1\.4, 1\.4\]"),
], ids=["noise", "distance", "n", "head_tilt"])
def test_bad_numbers_say_the_allowed_range(call, allowed):
    with pytest.raises(ValueError, match=allowed):
        call()
