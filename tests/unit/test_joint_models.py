"""worldmodel.further.joint_models (chapter 5.1, beyond the thesis): properties, not numbers."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from worldmodel.localization import constraint_locator
from worldmodel.simulation import harness, logs, simulator
from worldmodel.vision import walk
from worldmodel.further import joint_models as jm
from worldmodel.core.field import SPL_2010
from worldmodel.core.geometry import Pose2D
from worldmodel.constraints.intervals import BoxUnion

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
    (lambda: jm.distance_interval_from_tilt((0.3, 0.4), (0.0, 0.1), 460.0,
                                            height_error=-1.0), "height_error"),
    (lambda: jm.walk_error_bounds(walk.AIBO, walk.AIBO_WALKING), "body"),
    (lambda: jm.walk_error_bounds(walk.HUMANOID, "gait"), "gait"),
    (lambda: jm.ball_in_view(simulator.World(), Pose2D(0, 0, 0), 0.0, (1.0, 2.0, 3.0)), "ball"),
    (lambda: jm.log_ball_percepts(_small_log(), simulator.World(), (0.0, 0.0), 7), "rng"),
    (lambda: jm.joint_run(_small_log(), constraint_locator.ConstraintLocator(SPL_2010), [None],
                          jm.BallGrid()), "ball_percepts"),
    (lambda: jm.joint_run(_small_log(), harness.DeadReckoning(Pose2D(0, 0, 0)),
                          [None] * 5, jm.BallGrid()), "locator"),
    (lambda: jm.joint_run(_small_log(), constraint_locator.ConstraintLocator(SPL_2010),
                          [None] * 5, jm.BallGrid(), feedback=1), "feedback"),
    (lambda: jm.joint_run(_small_log(), constraint_locator.ConstraintLocator(SPL_2010),
                          [((2.0, 1.0), (0.0, 0.1))] + [None] * 4, jm.BallGrid()),
     "ball_percepts"),
    (lambda: constraint_locator.ConstraintLocator(SPL_2010).set_belief(BoxUnion.box([0, 0], [1, 1])),
     "boxes"),
    (lambda: constraint_locator.ConstraintLocator(SPL_2010).set_belief(
        BoxUnion.box([9e3, 9e3, 0.0], [9.5e3, 9.5e3, 0.1])), "boxes"),
])
def test_invalid_arguments_named(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()


# ---------------------------------------------------------------- the allowed range is named


@pytest.mark.parametrize("call, pattern", [
    (lambda: jm.walk_error_bounds(walk.HUMANOID, walk.HUMANOID_WALKING, k_sigma=11.0),
     r"k_sigma must lie in \[0, 10\]"),
    (lambda: jm.distance_interval_from_tilt((0.3, 0.4), (0.0, 0.1), 460.0, 32.5,
                                            height_error=450.0),
     r"rho must be < height - height_error"),
    (lambda: jm.ball_in_view(simulator.World(), Pose2D(0, 0, 0), 4.0, (1000.0, 0.0)),
     r"pan must lie in \[-3.14159, 3.14159\]"),
    (lambda: jm.log_ball_percepts(_small_log(), simulator.World(), (3000.0, 0.0),
                                  np.random.default_rng(0), distance_tol=0.95),
     r"distance_tol must lie in \[0, 0.9\]"),
    (lambda: jm.joint_run(_small_log(), constraint_locator.ConstraintLocator(SPL_2010),
                          [None] * 5, jm.BallGrid(), tile=0),
     r"tile must be an integer in \[1, 4000\]"),
])
def test_invalid_arguments_name_the_range(call, pattern):
    with pytest.raises(ValueError, match=pattern):
        call()


# ---------------------------------------------------------------- the tilt on the walk model


@pytest.mark.slow
@CHEAP
@given(st.integers(0, 2**32 - 1))
def test_walk_error_bounds_hold_exactly_without_noise(seed):
    """eq-2-33 inputs: with the Gaussian parts of the gait switched off (no contact or neck
    noise) the bounds of walk_error_bounds are exact: no frame of any walk exceeds them."""
    rng = np.random.default_rng(seed)
    deg = math.pi / 180
    body = walk.Body(head_tilt=rng.uniform(-30, 40) * deg, height=rng.uniform(200, 800),
                     pivot=rng.uniform(0, 100))
    gait = walk.Gait(tilt_amplitude=rng.uniform(0, 6) * deg,
                     tilt_frequency=rng.uniform(0.5, 4), roll_amplitude=rng.uniform(0, 8) * deg,
                     roll_frequency=rng.uniform(0.5, 3), bob_amplitude=rng.uniform(0, 15),
                     seen_fraction=rng.uniform(0, 1), neck_noise=0.0,
                     neck_offset=rng.uniform(-3, 3) * deg, contact_noise=0.0)
    d_tilt, d_h = jm.walk_error_bounds(body, gait)
    tr = walk.walk(body, gait, duration=4.0, fps=25.0, rng=rng)
    tilt_err = np.abs([t.tilt - j.tilt for t, j in zip(tr.true, tr.joint)])
    h_err = np.abs([t.height - j.height for t, j in zip(tr.true, tr.joint)])
    assert tilt_err.max() <= d_tilt * (1 + 1e-9) + 1e-12
    assert h_err.max() <= d_h * (1 + 1e-9) + 1e-9


def test_walk_error_bounds_with_noise_on_seeded_walks():
    """The humanoid's gait (Gaussian contact and neck noise at four sigma): the bounds hold on
    seeded walks of 1000 frames each; and they grow with k_sigma."""
    b4 = jm.walk_error_bounds(walk.HUMANOID, walk.HUMANOID_WALKING, k_sigma=4.0)
    b3 = jm.walk_error_bounds(walk.HUMANOID, walk.HUMANOID_WALKING, k_sigma=3.0)
    assert b3[0] < b4[0] and b3[1] < b4[1]
    for seed in range(3):
        tr = walk.walk(walk.HUMANOID, walk.HUMANOID_WALKING, duration=200.0, fps=5.0,
                       rng=np.random.default_rng(seed))
        assert np.max(np.abs(tr.tilt_error)) <= b4[0]
        assert max(abs(t.height - j.height) for t, j in zip(tr.true, tr.joint)) <= b4[1]


@CHEAP
@given(st.floats(0.1, 0.6), st.floats(0.0, 0.12), st.floats(-0.2, 0.3), st.floats(0.0, 0.02),
       st.floats(400.0, 600.0), st.floats(0.0, 20.0))
def test_tilt_interval_matches_dense_sampling_eq_2_33(tilt, big, delta, eps, h, he):
    """eq-2-33, an independent cross-check: the distance interval for a tilt interval, an
    angle interval and a height interval is the hull of (2.33) evaluated on a dense grid of
    tilts, angles and heights -- every sample inside, both ends reached (to the grid)."""
    rho = 32.5
    t = (tilt - big, tilt + big)
    dl = (delta, delta + eps)
    assume(0.01 < t[0] + dl[0] and t[1] + dl[1] < 1.5)   # below the horizon, in range
    lo, hi = jm.distance_interval_from_tilt(t, dl, h, rho, height_error=he,
                                            max_distance=1e9)
    tt, dd, hh = np.meshgrid(np.linspace(*t, 41), np.linspace(*dl, 11),
                             np.linspace(h - he, h + he, 5))
    d = (hh - rho) / np.tan(tt + dd)          # (2.33), typed in from the text
    assert np.all(d >= lo * (1 - 1e-12)) and np.all(d <= hi * (1 + 1e-12))
    assert d.min() == pytest.approx(lo, rel=1e-9) and d.max() == pytest.approx(hi, rel=1e-9)
    # one interior tilt, by bisection on (2.33): reproduces a distance inside the interval
    mid = jm.distance_from_tilt(tilt, delta, h, rho)
    assert lo * (1 - 1e-12) <= mid <= hi * (1 + 1e-12)


# ---------------------------------------------------------------- the field of view


def test_ball_in_view_agrees_with_the_view_model():
    """The ball is in view iff its foot point lies in the simulator's ViewModel sector: inside
    the opening angle and the distance range, not beyond them (turned and shifted poses)."""
    world = simulator.World(SPL_2010)
    rng = np.random.default_rng(3)
    for _ in range(200):
        pose = Pose2D(*rng.uniform(-2000, 2000, 2), rng.uniform(-math.pi, math.pi))
        pan = rng.uniform(-1.5, 1.5)
        view = world.view(pan)
        inside = rng.uniform() < 0.5
        rel = rng.uniform(-0.9, 0.9) * view.fov_h / 2 if inside else \
            rng.choice([-1, 1]) * rng.uniform(1.1, 2.0) * view.fov_h / 2
        r = rng.uniform(view.near * 1.05, view.far * 0.95)
        a = pose.alpha + pan + rel
        ball = (pose.x + r * math.cos(a), pose.y + r * math.sin(a))
        assert jm.ball_in_view(world, pose, pan, ball) is inside
        near = (pose.x + 0.5 * view.near * math.cos(a), pose.y + 0.5 * view.near * math.sin(a))
        assert not jm.ball_in_view(world, pose, pan, near)


# ---------------------------------------------------------------- the joint loop over a log


def _small_log(n=5, seed=0):
    path = simulator.circle_path((-1500.0, 0.0), 1000.0, n, pan_amplitude=1.5, pan_period=20)
    return simulator.simulate(simulator.World(SPL_2010), path, simulator.SensorModel(),
                              simulator.OdometryNoise(), np.random.default_rng(seed))


def _bounded_log(rng, n, dark):
    """A circle log with percept noise within the tolerances and an odometry error far inside
    the locator's margin; no landmark percepts from frame ``dark`` on."""
    path = simulator.circle_path((-1500.0, 0.0), 1000.0, n, pan_amplitude=1.5,
                                 pan_period=float(rng.uniform(10, 30)),
                                 start_angle=float(rng.uniform(-math.pi, math.pi)))
    log = simulator.simulate(
        simulator.World(SPL_2010), path,
        simulator.SensorModel(noise=simulator.SensorNoise(model="uniform")),
        simulator.OdometryNoise(slip_translation=0.01, slip_rotation=0.01, slip_turn=0.0), rng)
    return logs.Log(log.metadata, tuple(
        f if f.index < dark else dataclasses.replace(f, percepts=()) for f in log.frames))


def _inside(a: BoxUnion, b: BoxUnion) -> bool:
    """Every box of ``a`` lies inside one box of ``b`` (up to 1e-9)."""
    if a.is_empty:
        return True
    lo_ok = a.bounds[:, None, :, 0] >= b.bounds[None, :, :, 0] - 1e-9
    hi_ok = a.bounds[:, None, :, 1] <= b.bounds[None, :, :, 1] + 1e-9
    return bool(np.all(np.any(np.all(lo_ok & hi_ok, axis=2), axis=1)))


@settings(max_examples=6, deadline=None, database=None)
@given(st.integers(0, 2**32 - 1))
def test_joint_run_sound_on_random_logs_eq_4_12_eq_4_13(seed):
    """eq-2-17, eq-4-12, eq-4-13 in a loop: percept noise within the tolerances and bounded
    odometry error -> with and without feedback the joint model never loses the true pose or
    the true ball; each frame's contraction is a subset of the step's own belief; the ball's
    set only shrinks; without feedback the locator's sets are those of the locator alone."""
    rng = np.random.default_rng(seed)
    n, dark = 30, int(rng.integers(10, 31))
    log = _bounded_log(rng, n, dark)
    ball = np.array([-1500.0, 0.0]) + rng.uniform(-300, 300, 2)
    world = simulator.World(SPL_2010)
    perc = jm.log_ball_percepts(log, world, ball, rng, **TOL)
    for k, (f, p) in enumerate(zip(log.frames, perc)):     # the field of view
        assert (p is None) is (not jm.ball_in_view(world, f.truth, f.pan, ball))
    grid = jm.BallGrid()
    runs = {fb: jm.joint_run(log, constraint_locator.ConstraintLocator(SPL_2010), perc, grid,
                             feedback=fb, ball=ball, n_split=3) for fb in (False, True)}
    alone = []
    harness.replay(log, constraint_locator.ConstraintLocator(SPL_2010),
                       observe=lambda f, loc, e: alone.append(loc.boxes), warm=False)
    for fb, r in runs.items():
        assert r.pose_in.all() and r.ball_in.all(), fb
        assert r.n_empty == 0 and r.n_ball_reset == 0
        assert np.all(np.diff(r.ball_area) <= 0)
        assert np.array_equal(r.seen, [p is not None for p in perc])
    for before, after in zip(runs[False].poses, runs[False].contracted):
        assert _inside(after, before)                       # contracted within the step's
    for a, b in zip(runs[False].poses, alone):              # default behaviour unchanged
        assert np.array_equal(a.bounds, b.bounds)
    # where the ball is never seen, feedback changes nothing
    first = int(np.argmax(runs[True].seen)) if runs[True].seen.any() else n
    for k in range(first):
        assert np.array_equal(runs[True].poses[k].bounds, runs[False].poses[k].bounds)
    # at the first sighting the fed-back belief is the contraction, inside the plain one
    if first < n:
        assert _inside(runs[True].poses[first], runs[False].poses[first])


def test_joint_run_without_ball_is_the_locator_alone():
    """No ball percept at all: feedback on or off, the loop is the constraint locator alone
    (set_belief is never called), the ball's set the whole grid."""
    log = _small_log(8, seed=2)
    grid = jm.BallGrid(cell=100.0)
    alone = []
    harness.replay(log, constraint_locator.ConstraintLocator(SPL_2010),
                       observe=lambda f, loc, e: alone.append(loc.boxes))
    for fb in (False, True):
        r = jm.joint_run(log, constraint_locator.ConstraintLocator(SPL_2010), [None] * 8, grid,
                         feedback=fb)
        assert not r.seen.any() and np.all(r.ball_area == grid.area(np.ones(grid.shape, bool)))
        for a, b in zip(r.poses, alone):
            assert np.array_equal(a.bounds, b.bounds)


def test_set_belief_keeps_the_history_and_replaces_the_belief():
    """ConstraintLocator.set_belief: replacing the belief by itself changes no later step (the
    IDR history and the point filter are kept); replacing it by a sub-box makes the next
    prediction start from that box."""
    log = _small_log(10, seed=4)
    a, b = constraint_locator.ConstraintLocator(SPL_2010), constraint_locator.ConstraintLocator(SPL_2010)
    for k, f in enumerate(log.frames):
        a.step(f.odometry, f.percepts)
        b.step(f.odometry, f.percepts)
        info = b.info.n_boxes
        b.set_belief(b.boxes)
        assert b.info.n_boxes == info                      # info still the step's
        assert np.array_equal(a.boxes.bounds, b.boxes.bounds)
        assert a.point_estimate == b.point_estimate
    truth = log.frames[-1].truth
    box = BoxUnion.box([truth.x - 10, truth.y - 10, truth.alpha - 0.01],
                       [truth.x + 10, truth.y + 10, truth.alpha + 0.01])
    b.set_belief(box)
    assert np.array_equal(b.boxes.bounds, box.bounds) and b.contains(truth)
    b.step(Pose2D(0.0, 0.0, 0.0), [])
    pred = b.prediction
    assert pred.bounds[:, 0, 0].min() >= truth.x - 10 - 16.0   # the box plus the margin
    assert pred.bounds[:, 0, 1].max() <= truth.x + 10 + 16.0
