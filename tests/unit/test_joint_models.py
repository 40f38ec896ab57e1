"""worldmodel.joint_models (chapter 5.1, beyond the thesis): properties, not numbers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worldmodel import joint_models as jm
from worldmodel.geometry import Pose2D
from worldmodel.intervals import BoxUnion

from ._refs import CHEAP

TOL = {"distance_tol": 0.1, "bearing_tol": 0.05}


def _pose_box(rng: np.random.Generator, truth: Pose2D, size=(150.0, 150.0, 0.2)) -> BoxUnion:
    """A random box of the given size containing the true pose."""
    t = np.array([truth.x, truth.y, truth.alpha])
    lo = t - rng.uniform(0.0, 1.0, 3) * np.array(size)
    return BoxUnion.box(lo, lo + np.array(size))


def _scene(seed: int):
    rng = np.random.default_rng(seed)
    truth = Pose2D(*rng.uniform(-1500, 1500, 2), rng.uniform(-math.pi, math.pi))
    ball = np.array([truth.x, truth.y]) + rng.uniform(-1500, 1500, 2)
    if np.hypot(*(ball - [truth.x, truth.y])) < 200:
        ball = ball + 500.0
    return rng, truth, ball


@CHEAP
@given(st.integers(0, 2**32 - 1))
def test_sector_cover_contains_its_points(seed):
    """eq-4-12, eq-4-13: every point of the ring sector lies in a box of sector_bounds."""
    rng = np.random.default_rng(seed)
    r0 = rng.uniform(0, 2000)
    r1 = r0 + rng.uniform(0, 500)
    t0 = rng.uniform(-10, 10)
    t1 = t0 + rng.uniform(0, 7)
    boxes = BoxUnion(jm.sector_bounds((r0, r1), (t0, t1), int(rng.integers(1, 9))))
    r = rng.uniform(r0, r1, 50)
    t = rng.uniform(t0, t1, 50)
    pts = np.stack([r * np.cos(t), r * np.sin(t)], axis=1)
    # closed boxes, a rounding margin of 1e-9 mm
    assert boxes.enlarge(1e-9).contains(pts).all()


@CHEAP
@given(st.integers(0, 2**32 - 1))
def test_ball_set_sound_eq_2_17_eq_4_12(seed):
    """eq-2-17, eq-4-12, eq-4-13: noise within the tolerances and the true pose in the pose set
    -> the true ball lies in the ball set (and in its grid mask)."""
    rng, truth, ball = _scene(seed)
    poses = _pose_box(rng, truth)
    d, b = jm.percept_ranges(*jm.ball_percept(truth, ball, rng, **TOL), **TOL)
    bs = jm.ball_set(poses, d, b)
    assert bs.enlarge(1e-6).contains(ball[None])[0]
    grid = jm.BallGrid((-5000.0, 5000.0), (-5000.0, 5000.0), 50.0)
    assert grid.contains(grid.rasterize(bs), ball)


def test_grid_is_an_outer_cover_also_for_huge_boxes():
    """A mask covers its boxes: a huge box marks every cell, a box outside marks none."""
    grid = jm.BallGrid((-1000.0, 1000.0), (-500.0, 500.0), 50.0)
    huge = BoxUnion.box([-1e300, -1e300], [1e300, 1e300])
    assert grid.rasterize(huge).all()
    assert not grid.rasterize(BoxUnion.box([2000.0, 0.0], [3000.0, 1.0])).any()
    edge = grid.rasterize(BoxUnion.box([0.0, 0.0], [0.0, 0.0]))   # a point on a corner
    assert grid.contains(edge, (0.0, 0.0)) and edge.sum() >= 1


@CHEAP
@given(st.integers(0, 2**32 - 1))
def test_contract_poses_sound_and_a_subset(seed):
    """eq-4-12, eq-4-13 backwards: a ball set holding the true ball keeps the true pose, and
    the contracted pose set is a subset of the pose set."""
    rng, truth, ball = _scene(seed)
    poses = _pose_box(rng, truth, (600.0, 600.0, 0.6))
    d, b = jm.percept_ranges(*jm.ball_percept(truth, ball, rng, **TOL), **TOL)
    known = BoxUnion.box(ball - 30.0, ball + 30.0)
    after = jm.contract_poses(poses, known, d, b, n_split=6)
    assert after.enlarge(1e-6).contains([[truth.x, truth.y, truth.alpha]])[0]
    for corner in (after.lower, after.upper):   # each box inside the one pose box
        assert poses.enlarge(1e-9).contains(corner).all()
    assert after.volume() <= poses.volume() + 1e-6


def test_window_joint_is_subset_of_sequential_and_sound():
    """eq-4-12, eq-4-13 over a window: the joint ball set is a subset of the sequential one,
    both hold the true ball, and the joint pose sets hold the true poses."""
    grid = jm.BallGrid((-5000.0, 5000.0), (-5000.0, 5000.0), 25.0)
    for seed in range(6):
        rng, _, ball = _scene(seed)
        truths = [Pose2D(*(ball + rng.uniform(-1500, 1500, 2)), rng.uniform(-3, 3))
                  for _ in range(4)]
        poses = [_pose_box(rng, t, (400.0, 400.0, 0.3)) for t in truths]
        ranges = [jm.percept_ranges(*jm.ball_percept(t, ball, rng, **TOL), **TOL)
                  for t in truths]
        w = jm.window_models(poses, ranges, grid, n_split=6, tile=2)
        assert not np.any(w.ball_joint & ~w.ball_sequential)
        assert w.area_joint <= w.area_sequential
        assert grid.contains(w.ball_sequential, ball)
        assert grid.contains(w.ball_joint, ball)
        for q, t in zip(w.poses_joint, truths):
            assert q.enlarge(1e-6).contains([[t.x, t.y, t.alpha]])[0]
        assert w.pose_area_after <= w.pose_area_before + 1e-6


@CHEAP
@given(st.floats(0.1, 0.6), st.floats(200.0, 4000.0), st.floats(0.0, 0.1),
       st.floats(0.0, 0.02), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_tilt_interval_contains_true_distance_eq_2_33(tilt, dist, big, eps, u, w):
    """eq-2-33: a tilt interval holding the true tilt (and an angle interval holding the true
    angle below the axis) gives a distance interval holding the true distance."""
    h, rho = 460.0, 32.5
    delta = jm.angle_below_axis(tilt, dist, h, rho)
    assert jm.distance_from_tilt(tilt, delta, h, rho) == pytest.approx(dist, rel=1e-9)
    t_lo, t_hi = tilt - u * big, tilt + (1 - u) * big
    d_lo, d_hi = delta - w * eps, delta + (1 - w) * eps
    lo, hi = jm.distance_interval_from_tilt((t_lo, t_hi), (d_lo, d_hi), h, rho,
                                            max_distance=10_000.0)
    assert lo <= dist * (1 + 1e-9) and dist <= hi * (1 + 1e-9)
    # a point interval is the number of (2.33)
    lo0, hi0 = jm.distance_interval_from_tilt((tilt, tilt), (delta, delta), h, rho)
    assert lo0 == pytest.approx(dist, rel=1e-9) and hi0 == pytest.approx(dist, rel=1e-9)


@pytest.mark.parametrize("call, name", [
    (lambda: jm.ball_set(BoxUnion.box([0, 0], [1, 1]), (1, 2), (0, 1)), "poses"),
    (lambda: jm.ball_set(BoxUnion.box([0, 0, 0], [1, 1, 1]), (2, 1), (0, 1)), "distance"),
    (lambda: jm.ball_set(BoxUnion.box([0, 0, 0], [1, 1, 1]), (1, 2), (0, float("nan"))),
     "bearing"),
    (lambda: jm.ball_set(BoxUnion.box([0, 0, 0], [1, 1, 1]), (1, 2), (0, 1), n_sectors=0),
     "n_sectors"),
    (lambda: jm.percept_ranges(-1.0, 0.0), "distance"),
    (lambda: jm.percept_ranges(1.0, 0.0, distance_tol=2.0), "distance_tol"),
    (lambda: jm.ball_percept(Pose2D(0, 0, 0), (1.0, 1.0), 3), "rng"),
    (lambda: jm.ball_percept(Pose2D(0, 0, 0), (1.0,), np.random.default_rng(0)), "ball"),
    (lambda: jm.sector_bounds((1, 2), (0, 1), n=0), "n"),
    (lambda: jm.contract_poses(BoxUnion.box([0, 0, 0], [1, 1, 1]),
                               BoxUnion.box([0, 0, 0], [1, 1, 1]), (1, 2), (0, 1)), "ball"),
    (lambda: jm.BallGrid(cell=-1.0), "cell"),
    (lambda: jm.window_models([], [], jm.BallGrid()), "pose_sets"),
    (lambda: jm.distance_from_tilt(0.3, 0.1, -460.0), "height"),
    (lambda: jm.distance_interval_from_tilt((0.3, 0.2), (0.0, 0.0), 460.0), "tilt"),
])
def test_invalid_arguments_named(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()
