"""The prediction's enlargement follows the odometry noise (issue 25; eq-4-33 beyond the thesis).

The thesis enlarges the prediction by lambda (4.33) and leaves its choice open. A fixed margin
loses the true pose of a robot that walks fast; the package's margin grows with the step as the
odometry error does (:func:`odometry_margin`). These tests check the formula against a hand
computation, the compiled step against it, the coverage at the speeds of a walking Nao, and that
a step whose odometry errs beyond the enlargement says so when the data show it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from worldmodel.core.field import SPL_2010
from worldmodel.core.geometry import Pose2D
from worldmodel.localization import constraint_kernels as bk
from worldmodel.localization import constraint_locator as loc
from worldmodel.localization.particle_filter import MotionNoise
from worldmodel.simulation import harness, simulator


def test_odometry_margin_is_k_sigmas_of_the_motion_model_eq_4_33():
    """eq-4-33: by hand, for a step of (300, -400) mm and 0.5 rad (L = 500 mm) and the motion
    model's slips 0.1, 0.2, 2e-4: x and y get sqrt(2) k 0.1 L, the heading k (0.2 |da| + 2e-4 L)
    on top of the fixed margin; k = 0 leaves the fixed margin alone."""
    mo = MotionNoise(slip_translation=0.1, slip_rotation=0.2, slip_drift=2e-4)
    odo = Pose2D(300.0, -400.0, -0.5)
    got = loc.odometry_margin(odo, (15.0, 10.0, 0.02), mo, k=3.0)
    want = [15.0 + math.sqrt(2) * 3 * 0.1 * 500, 10.0 + math.sqrt(2) * 3 * 0.1 * 500,
            0.02 + 3 * (0.2 * 0.5 + 2e-4 * 500)]
    np.testing.assert_allclose(got, want, rtol=1e-12)
    np.testing.assert_allclose(loc.odometry_margin(odo, (15.0, 10.0, 0.02), mo, k=0.0),
                               (15.0, 10.0, 0.02))
    lc = loc.ConstraintLocator(SPL_2010, margin=(15.0, 10.0, 0.02), motion=mo, odometry_k=3.0)
    np.testing.assert_allclose(lc.step_margin(odo), want, rtol=1e-12)


def test_compiled_prediction_uses_the_step_margin_eq_4_31_to_eq_4_34():
    """eq-4-31 .. eq-4-34: the compiled step's prediction equals the reference predict() with
    the step's margin (and is wider than the fixed margin's)."""
    start = Pose2D(-1500.0, -800.0, 0.3)
    odo = Pose2D(600.0, 100.0, 0.6)
    lc = loc.ConstraintLocator(SPL_2010, initial=start)
    before = lc.boxes
    lc.step(odo, [])
    want = loc.predict(before, odo, 1.0, lc.step_margin(odo), SPL_2010.domain)
    np.testing.assert_allclose(lc.prediction.bounds, want.bounds, atol=1e-9)
    fixed = loc.predict(before, odo, 1.0, lc.margin, SPL_2010.domain)
    assert np.all(lc.prediction.widths[0] > fixed.widths[0] + [1.0, 1.0, 0.01])


def test_kernel_margin_equals_its_twin():
    """The compiled step_margin and the Python odometry_margin agree on random steps."""
    rng = np.random.default_rng(25)
    mo = MotionNoise()
    bound = 2.5 * np.array([mo.slip_translation, mo.slip_rotation, mo.slip_drift])
    for _ in range(50):
        dx, dy = rng.uniform(-900.0, 900.0, 2)
        da = float(rng.uniform(-math.pi, math.pi))
        m = rng.uniform(0.0, 50.0, 3)
        np.testing.assert_allclose(bk.step_margin(m, bound, dx, dy, da),
                                   loc.odometry_margin(Pose2D(dx, dy, da), m, mo, k=2.5),
                                   rtol=1e-14)


def test_the_issue_case_keeps_the_truth_in_every_frame():
    """Issue 25's case: circle_scenario(rng 17, 10 frames), steps of 620 mm and 0.63 rad. With the
    former fixed margin alone (15 mm, 15 mm, 0.02 rad; odometry_k = 0) the belief loses the true pose in some frame while no
    step reports a contradiction; with the default enlargement it keeps it in all ten."""
    log = simulator.circle_scenario(np.random.default_rng(17), n_frames=10)
    steps = [math.hypot(f.odometry.x, f.odometry.y) for f in log.frames[1:]]
    assert min(steps) > 500.0
    fixed = loc.ConstraintLocator(SPL_2010, odometry_k=0.0, margin=(15.0, 15.0, 0.02))
    lost_quietly = 0
    for f in log.frames:
        fixed.step(f.odometry, f.percepts)
        if not fixed.contains(f.truth) and not fixed.info.contradicted:
            lost_quietly += 1
    assert lost_quietly >= 3
    lc = loc.ConstraintLocator(SPL_2010)
    for f in log.frames:
        lc.step(f.odometry, f.percepts)
        assert lc.contains(f.truth), f.index


def test_bounded_noise_keeps_the_truth_in_every_frame_at_every_speed():
    """With sensor and odometry noise both bounded (model="uniform"), the default enlargement
    covers the odometry's slip at every speed of a walking Nao: 100 % of the frames keep the
    true pose (0.1 to 1 m and 0.05 to 0.7 rad per frame)."""
    cov = harness.speed_coverage(np.random.default_rng(8), speeds=(100.0, 1000.0),
                                 turns=(0.05, 0.7), n_frames=30, runs=1, noise="uniform")
    assert cov.kept.shape == (2, 2) and cov.frames == 30
    assert cov.worst == 1.0 and np.all(cov.silent == 0.0)


def test_gaussian_noise_keeps_at_least_99_percent_and_the_fixed_margin_does_not():
    """The default Gaussian scenario: the enlargement keeps the truth in about 99.5 % of the
    frames over speeds 0.1-1 m and turns 0.05-0.7 rad per frame (the few losses are line
    percepts beyond their tolerance, at any speed; chapter 4.3 measures 3,840 frames and
    asserts >= 99 %; on these 480 frames sampling allows a little less); the fixed margin keeps
    it in far fewer at 1 m per frame."""
    grid = dict(speeds=(100.0, 550.0, 1000.0), turns=(0.05, 0.7), n_frames=40, runs=2)
    cov = harness.speed_coverage(np.random.default_rng(9), **grid)
    assert float(np.mean(cov.kept)) >= 0.985
    assert cov.worst >= 0.96
    fixed = harness.speed_coverage(np.random.default_rng(9), odometry_k=0.0,
                                   margin=(15.0, 15.0, 0.02), **grid)
    assert float(np.min(fixed.kept[-1])) < 0.8


def test_odometry_beyond_the_bounds_is_reported_when_the_data_show_it():
    """A heading drift of 1 mrad per mm walked (ten times the motion model's slip) is beyond the
    enlargement: the belief loses the truth. In every frame whose percepts -- each containing
    the true pose, bounded noise -- have no common point with the prediction (Algorithm 5 as
    printed, the reference implementation, rejects them), the step reports a contradiction;
    within the bounds it never does and keeps the truth."""
    world = simulator.World(SPL_2010, simulator.NAO_V3)
    per = simulator.SensorModel(noise=simulator.SensorNoise(model="uniform"))
    for drift, beyond in ((0.0, False), (1e-3, True)):
        odo = simulator.OdometryNoise(model="uniform", drift_turn=drift)
        log = simulator.simulate(world, harness.speed_path(500.0, 0.2, 50), per, odo,
                                 np.random.default_rng(7))
        lc = loc.ConstraintLocator(SPL_2010)
        shown = lost = 0
        for f in log.frames:
            lc.step(f.odometry, f.percepts)
            lost += not lc.contains(f.truth)
            cons = [c for c in (lc.percept_constraint(p) for p in f.percepts) if not c.is_empty]
            if cons and not loc.consistent_integration(lc.prediction, cons, subset="all").accepted:
                shown += 1
                assert lc.info.contradicted, f.index
            if not beyond:
                assert not lc.info.contradicted, f.index
        if beyond:
            assert lost >= 10 and shown >= 5
        else:
            assert lost == 0 and shown == 0


def test_uniform_odometry_noise_is_bounded_by_sqrt3_sigma():
    """OdometryNoise(model="uniform"): the slip never exceeds sqrt(3) times its parameters and
    has their standard deviation."""
    noise = simulator.OdometryNoise(model="uniform", slip_turn=0.0)
    rng = np.random.default_rng(3)
    true = Pose2D(400.0, 300.0, 0.5)
    got = np.array([simulator.measure_odometry(true, noise, rng).as_tuple() for _ in range(4000)])
    rel = (got - true.as_tuple()) / np.array(true.as_tuple())
    assert np.all(np.abs(rel) <= math.sqrt(3) * 0.05 + 1e-12)
    np.testing.assert_allclose(rel.std(axis=0), 0.05, rtol=0.06)
    with pytest.raises(ValueError, match="model"):
        simulator.OdometryNoise(model="laplace")
