"""Tests of :mod:`worldmodel.localization.particle_filter` -- the Monte Carlo particle filter (MCPF) that §4.3.2
compares with the constraint-based localization.

The percepts are made by a small simulator written here, independently of the filter: a robot
at a true pose sees the parts of the field lines and the landmarks that lie within 3 m and
within +-0.6 rad of its heading. Every field segment is sampled every 20 mm, the extreme
visible samples give the seen segment (:meth:`LinePercept.from_points` in robot coordinates;
each of the 16 chords of the centre circle is a segment of its own), and each seen point is
disturbed like a camera measurement: Gaussian noise of 0.03 rad on its bearing and of
0.02 rad on the angle under which it is seen from a camera 460 mm high. The odometry is the exact
increment ``relative_motion(p_k-1, p_k)`` with 5 % multiplicative and 2 mm additive noise on
the translation and 0.003 rad + 5 % of the turn on the heading.

The scenario of figure fig-4-9: the robot walks a circle of radius 1 m around the centre spot,
40 mm per frame (157 frames a lap), starting from the uniform prior. All numbers asserted
below are bounds with margin over what the seeds measured (the seeds of the tests and
further ones, 100-129, run the same way); the measurements are quoted at each test (they were
re-measured when the filter's hot paths became compiled kernels, which changed the random
stream of a seed; over 100 further seeds, 200-299, the distributions of the convergence
figures before and after agree, Mann-Whitney p >= 0.24). The file runs in about 10 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from worldmodel.localization import particle_kernels as pk
from worldmodel.core.field import AIBO_2005, SPL_2010
from worldmodel.core.geometry import Pose2D, relative_motion, wrap_angle
from worldmodel.localization.particle_filter import (
    MotionNoise, ParticleFilter, Resampling, SensorModel, _density_reference, _estimate_reference, _landmark_cost_reference, _loglik_reference, _mean_shift_reference, circular_mean, effective_sample_size, systematic_resample,
)
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, pack_percepts,
)

#: property tests that run a few filter steps per example
FEW = settings(max_examples=40, deadline=None, database=None)
#: cheap properties
MANY = settings(max_examples=300, deadline=None, database=None)

# =========================================================================== the simulator

CAMERA_HEIGHT = 460.0     # mm, the Nao's camera
VIEW_RANGE = 3000.0       # mm
HALF_FOV = 0.6            # rad
SPACING = 20.0            # mm between the samples of a field segment


def _segment_samples(field):
    """All samples of all segments, ``(N, 2)``, and the index of the segment of each."""
    pts, ids = [], []
    for i, (a, b) in enumerate(field.segments):
        n = max(2, int(math.ceil(math.hypot(*(b - a)) / SPACING)) + 1)
        pts.append(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
        ids.append(np.full(n, i))
    return np.vstack(pts), np.concatenate(ids)


SAMPLES = {f.name: _segment_samples(f) for f in (SPL_2010, AIBO_2005)}


def _to_robot(pose, pts):
    """World points -> robot frame, typed in: R(-alpha) (p - t)."""
    c, s = math.cos(pose.alpha), math.sin(pose.alpha)
    dx, dy = pts[..., 0] - pose.x, pts[..., 1] - pose.y
    return np.stack((c * dx + s * dy, -s * dx + c * dy), axis=-1)


def _measure(point, rng, bearing_noise, elevation_noise):
    """A robot-frame ground point as a camera sees it: noisy bearing and depression angle."""
    if not (bearing_noise or elevation_noise):
        return point
    r = math.hypot(point[0], point[1])
    bearing = math.atan2(point[1], point[0]) + rng.normal(0.0, bearing_noise)
    elev = math.atan2(CAMERA_HEIGHT, r) + rng.normal(0.0, elevation_noise)
    elev = min(max(elev, 1e-3), math.pi / 2 - 1e-3)
    d = CAMERA_HEIGHT / math.tan(elev)
    return np.array([d * math.cos(bearing), d * math.sin(bearing)])


def _visible(loc):
    r = np.hypot(loc[..., 0], loc[..., 1])
    bearing = np.arctan2(loc[..., 1], loc[..., 0])
    return (r <= VIEW_RANGE) & (np.abs(bearing) <= HALF_FOV) & (r > 100.0)


def simulate_percepts(pose, rng, field=SPL_2010, bearing_noise=0.03, elevation_noise=0.02,
                      false_line=0.0):
    """The percepts of a robot at ``pose``: seen segments and landmarks (module docstring).

    ``bearing_noise = elevation_noise = 0`` gives exact percepts; ``false_line`` is the
    probability of one extra, spurious line in the frame.
    """
    pts, ids = SAMPLES[field.name]
    loc = _to_robot(pose, pts)
    vis = np.flatnonzero(_visible(loc))
    out = []
    for i in np.unique(ids[vis]):
        idx = vis[ids[vis] == i]
        if idx.size < 2:
            continue
        q1, q2 = loc[idx[0]], loc[idx[-1]]
        if math.hypot(*(q2 - q1)) < 100.0:
            continue
        q1 = _measure(q1, rng, bearing_noise, elevation_noise)
        q2 = _measure(q2, rng, bearing_noise, elevation_noise)
        if not np.allclose(q1, q2):
            out.append(LinePercept.from_points(q1, q2))
    for lm in field.landmarks:
        loc = _to_robot(pose, lm.position)
        if _visible(loc):
            q = _measure(loc, rng, bearing_noise, elevation_noise)
            out.append(LandmarkPercept(lm.colour, math.hypot(*q), math.atan2(q[1], q[0]),
                                       lm.kind))
    if false_line and rng.uniform() < false_line:
        q1 = np.array([rng.uniform(300.0, 2500.0), rng.uniform(-1000.0, 1000.0)])
        q2 = q1 + rng.uniform(-600.0, 600.0, 2)
        out.append(LinePercept.from_points(q1, q2, false_positive=True))
    return out


def circle_pose(k, step=40.0, radius=1000.0):
    """fig-4-9: frame ``k`` of the walk along the circle of radius 1 m around the centre."""
    t = k * step / radius
    return Pose2D(radius * math.cos(t), radius * math.sin(t), t + math.pi / 2)


def noisy_odometry(o, rng):
    return Pose2D(o.x * (1 + rng.normal(0, 0.05)) + rng.normal(0, 2.0),
                  o.y * (1 + rng.normal(0, 0.05)) + rng.normal(0, 2.0),
                  o.alpha + rng.normal(0, 0.003 + 0.05 * abs(o.alpha)))


def run_circle(seed, frames, kidnap_at=None, jump=40, false_line=0.0):
    """Position errors (mm) of the filter along the circle; at frame ``kidnap_at`` the robot
    is carried ``jump`` frames ahead along the circle without its odometry noticing."""
    world = np.random.default_rng(seed)
    pf = ParticleFilter(SPL_2010, 100, rng=np.random.default_rng(10_000 + seed))
    errors, phase = [], 0
    for k in range(1, frames + 1):
        if k == kidnap_at:
            phase += jump
        true = circle_pose(k + phase)
        odo = relative_motion(circle_pose(k - 1 + phase), true)
        est = pf.step(noisy_odometry(odo, world),
                      simulate_percepts(true, world, false_line=false_line))
        errors.append(math.hypot(est.x - true.x, est.y - true.y))
    return np.array(errors)


def recovery_frames(errors, start, bound=300.0, hold=20):
    """Frames after ``start`` until the error stays below ``bound`` for ``hold`` frames."""
    err = errors[start:]
    for i in range(len(err) - hold + 1):
        if np.all(err[i:i + hold] < bound):
            return i
    return None


# =========================================================================== fig-4-9 scenario

SEEDS = range(6)
LAP = 157             # frames per lap (40 mm steps on the 1 m circle)
KIDNAP_AT = 2 * LAP   # after two laps
FRAMES = KIDNAP_AT + 160


@pytest.fixture(scope="module")
def circle_runs():
    """One run per seed: two laps from the uniform prior, then kidnapped (carried 40 frames
    ahead on the circle: 1.4 m away, heading turned by 1.6 rad) and 160 more frames."""
    return {s: run_circle(s, FRAMES, kidnap_at=KIDNAP_AT, jump=40) for s in SEEDS}


@pytest.mark.slow  # its fixture replays the circle logs (about 10 s on 2 cores)
def test_circle_convergence(circle_runs):
    """fig-4-9, §4.3.2: from the uniform prior on the SPL field the MCPF with 100 particles
    localizes the robot walking the 1 m circle.

    Measured over seeds 0-5 and 100-129 (36 runs) in the last half of the two-lap walk
    (frames 158-313): medians 10-82 mm, 95th percentiles 20-146 mm; no estimate is more than
    170 mm off (one run, seed 113, stays 100-170 mm off for 70 frames). Converged (below
    300 mm for 20 frames in a row) after 12-131 frames.
    Asserted: median < 100 mm and 95th percentile < 300 mm for every seed, converged within
    the first lap.
    """
    for seed, err in circle_runs.items():
        half = err[LAP:KIDNAP_AT - 1]
        assert np.median(half) < 100.0, (seed, np.median(half))
        assert np.percentile(half, 95) < 300.0, (seed, np.percentile(half, 95))
        conv = recovery_frames(err, 0)
        assert conv is not None and conv < LAP, (seed, conv)


def test_kidnapped_robot_recovers(circle_runs):
    """§4.3.2 (kidnapped robot): after the teleport the error is below 300 mm again -- and stays
    there for 20 frames -- within 130 frames, within 40 frames for most seeds.

    Measured (seeds 0-5 and 100-129, 36 runs): 1-76 frames, median 11.5 (seeds 0-5: 17, 2, 8,
    16, 29, 20); in the slow runs inspected the cloud first re-converged some 300 mm off on
    ambiguous lines and was corrected by the next goal post in view. Median error of the
    last 50 frames: 7-108 mm. Recovery goes through the random injection and sensor
    resetting; before it the error is large (the odometry did not see the teleport)."""
    recs = []
    for seed, err in circle_runs.items():
        assert err[KIDNAP_AT - 1] > 1000.0, (seed, err[KIDNAP_AT - 1])   # it was kidnapped
        rec = recovery_frames(err, KIDNAP_AT - 1)
        assert rec is not None and rec <= 130, (seed, rec)
        assert np.median(err[-50:]) < 300.0, (seed, np.median(err[-50:]))
        recs.append(rec)
    assert np.median(recs) <= 40, recs


def test_kidnapped_to_the_mirrored_pose():
    """§4.3.2: the hardest kidnapping on the point-symmetric SPL field -- half a lap ahead, i.e.
    to the mirror image (-x, -y, alpha + pi) of the pose, where every line looks the same. Only a
    goal post tells the two apart, so recovery waits for the next post in view (about 40 frames
    in this walk). Measured (seeds 0-3 and 100-109): 45-89 frames. Asserted: <= 120 frames."""
    for seed in range(4):
        err = run_circle(seed, 300, kidnap_at=160, jump=78)
        rec = recovery_frames(err, 159)
        assert rec is not None and rec <= 120, (seed, rec)


def test_false_lines_do_not_break_localization():
    """§4.3.2 / the robust floor: with a spurious line in 30 % of the frames the filter still
    localizes. Measured (seeds 0-2 and 100-108, last half of two laps): medians 13-40 mm,
    95th percentiles 26-113 mm. Asserted: median < 100 mm, 95th percentile < 300 mm."""
    for seed in range(3):
        half = run_circle(seed, 2 * LAP, false_line=0.3)[LAP:]
        assert np.median(half) < 100.0, (seed, np.median(half))
        assert np.percentile(half, 95) < 300.0, (seed, np.percentile(half, 95))


def test_aibo_field_pylons():
    """The filter on the four-legged field with its pylon landmarks (unique colour pairs): a
    robot turning on the spot at (500, -300) by 0.1 rad a frame is found. Measured (seeds
    0-9): error below 300 mm for good after 0-25 frames; over the last 30 of 120 frames at
    most 11-72 mm, final heading error <= 0.04 rad. Asserted: < 200 mm and < 0.15 rad."""
    for seed in range(3):
        world = np.random.default_rng(seed)
        pf = ParticleFilter(AIBO_2005, 100, rng=np.random.default_rng(seed + 50))
        errors = []
        for k in range(1, 121):
            true = Pose2D(500.0, -300.0, 0.1 * k)
            odo = relative_motion(Pose2D(500.0, -300.0, 0.1 * (k - 1)), true)
            est = pf.step(noisy_odometry(odo, world),
                          simulate_percepts(true, world, field=AIBO_2005))
            errors.append(math.hypot(est.x - true.x, est.y - true.y))
        assert max(errors[-30:]) < 200.0, (seed, max(errors[-30:]))
        assert abs(math.remainder(est.alpha - true.alpha, 2 * math.pi)) < 0.15, (seed, est)


# =========================================================================== properties


@st.composite
def filter_runs(draw):
    """A small filter after a few random steps with random percepts."""
    seed = draw(st.integers(0, 2**32 - 1))
    n = draw(st.integers(5, 60))
    steps = draw(st.integers(1, 6))
    floor = draw(st.sampled_from([0.0, 0.05, 0.3]))
    return seed, n, steps, floor


@FEW
@given(filter_runs())
def test_weights_stay_a_distribution(run):
    """§4.3.2: after every step the weights are finite, >= 0 and sum to 1; particles finite and
    on the carpet with headings in (-pi, pi] (the package's one convention)."""
    seed, n, steps, floor = run
    rng = np.random.default_rng(seed)
    pf = ParticleFilter(SPL_2010, n, rng=np.random.default_rng(seed + 1),
                        sensor=SensorModel(floor=floor))
    lo, hi = SPL_2010.domain
    for _ in range(steps):
        true = Pose2D(rng.uniform(-2500, 2500), rng.uniform(-1800, 1800), rng.uniform(-3, 3))
        odo = Pose2D(rng.uniform(-80, 80), rng.uniform(-40, 40), rng.uniform(-0.3, 0.3))
        pf.step(odo, simulate_percepts(true, rng, false_line=0.5))
        w, p = pf.weights, pf.particles
        assert w.shape == (n,) and p.shape == (n, 3)
        assert np.all(np.isfinite(w)) and np.all(w >= 0) and math.isclose(w.sum(), 1.0,
                                                                          rel_tol=1e-12)
        assert np.all(np.isfinite(p))
        assert np.all(p[:, :2] >= lo[:2]) and np.all(p[:, :2] <= hi[:2])
        assert np.all(p[:, 2] > -math.pi) and np.all(p[:, 2] <= math.pi)
        assert np.all(np.isfinite(pf.estimate().as_tuple()))


@MANY
@given(st.integers(1, 500), st.integers(0, 2**32 - 1))
def test_systematic_resampling_keeps_equal_weights(n, seed):
    """Systematic resampling with equal weights keeps every particle exactly once."""
    idx = systematic_resample(np.full(n, 1.0 / n), np.random.default_rng(seed))
    np.testing.assert_array_equal(idx, np.arange(n))


@MANY
@given(st.lists(st.floats(0.0, 10.0), min_size=1, max_size=60), st.integers(0, 2**32 - 1))
def test_systematic_resampling_counts(raw, seed):
    """Low variance: index j is drawn floor(n w_j) or ceil(n w_j) times (up to rounding)."""
    w = np.array(raw)
    if w.sum() <= 0:
        w = w + 1.0
    n = len(w)
    idx = systematic_resample(w, np.random.default_rng(seed))
    counts = np.bincount(idx, minlength=n)
    expected = n * w / w.sum()
    assert counts.sum() == n
    assert np.all(counts >= np.floor(expected - 1e-9))
    assert np.all(counts <= np.ceil(expected + 1e-9))


def test_equal_weights_survive_resample_step():
    """The filter's own resampling with equal weights and no injection keeps the particle set."""
    pf = ParticleFilter(SPL_2010, 64, rng=np.random.default_rng(3),
                        resampling=Resampling(weight_floor=0.0, mixture=0.0))
    before = pf.particles
    assert pf.resample(force=True)
    np.testing.assert_array_equal(pf.particles, before)
    assert effective_sample_size(pf.weights) == pytest.approx(64.0)


def test_all_zero_weights_guard():
    """§4.3.2: when no particle explains the frame (floor 0, a post seen straight behind every
    particle) the guard resets the weights to uniform, re-draws half of the particles and never
    divides by zero; all-zero weights given directly become uniform."""
    pf = ParticleFilter(SPL_2010, 50, rng=np.random.default_rng(1),
                        sensor=SensorModel(floor=0.0))
    pf.reset(pose=Pose2D(0.0, 0.0, 0.0), spread=(0.0, 0.0, 0.0))
    bad = [LandmarkPercept("blue", 300.0, 0.0), LandmarkPercept("yellow", 300.0, 0.0)] * 4
    with np.errstate(divide="raise", over="raise", invalid="raise"):
        pf.update(bad)
    assert pf.last_guard
    w = pf.weights
    assert np.all(np.isfinite(w)) and np.allclose(w, 1.0 / 50)
    moved = np.any(pf.particles != 0.0, axis=1).sum()
    assert moved == 25
    pf.resample()
    assert np.all(np.isfinite(pf.particles)) and np.all(np.isfinite(pf.estimate().as_tuple()))

    pf.set_state(np.zeros((10, 3)), np.zeros(10))
    np.testing.assert_array_equal(pf.weights, np.full(10, 0.1))


def test_same_seed_same_particles():
    """Determinism: every draw goes through the given generator."""
    def particles(seed):
        world = np.random.default_rng(99)
        pf = ParticleFilter(SPL_2010, 80, rng=np.random.default_rng(seed))
        for k in range(1, 30):
            true = circle_pose(k)
            pf.step(noisy_odometry(relative_motion(circle_pose(k - 1), true), world),
                    simulate_percepts(true, world))
        return pf.particles, pf.weights

    p1, w1 = particles(5)
    p2, w2 = particles(5)
    p3, _ = particles(6)
    np.testing.assert_array_equal(p1, p2)
    np.testing.assert_array_equal(w1, w2)
    assert not np.array_equal(p1, p3)
    # reset with a generator replays the initial draw
    pf = ParticleFilter(SPL_2010, 20, rng=np.random.default_rng(1))
    first = pf.particles
    pf.reset(rng=np.random.default_rng(1))
    np.testing.assert_array_equal(pf.particles, first)


@MANY
@given(st.lists(st.tuples(st.floats(-2000, 2000), st.floats(-1500, 1500),
                          st.floats(-math.pi, math.pi)), min_size=1, max_size=20),
       st.floats(-300, 300), st.floats(-300, 300), st.floats(-math.pi, math.pi))
def test_noise_free_prediction_is_pose_composition(poses, dx, dy, da):
    """With zero motion noise predict() is the pose composition ``Pose2D(p) @ o`` per particle."""
    pf = ParticleFilter(SPL_2010, 1, rng=np.random.default_rng(0),
                        motion=MotionNoise(0.0, 0.0, 0.0, 0.0, 0.0))
    pf.set_state(np.array(poses))
    odo = Pose2D(dx, dy, da)
    pf.predict(odo)
    for (x, y, a), got in zip(poses, pf.particles):
        want = Pose2D(x, y, a) @ odo
        assert got[0] == pytest.approx(want.x, abs=1e-9)
        assert got[1] == pytest.approx(want.y, abs=1e-9)
        assert abs(math.remainder(got[2] - want.alpha, 2 * math.pi)) < 1e-12


def test_motion_noise_is_proportional_to_motion():
    """MotionNoise: standing still only the uniform +-5 mm / +-0.005 rad part acts; walking
    500 mm adds the 10 % slip (std about 50 mm)."""
    pf = ParticleFilter(SPL_2010, 4000, rng=np.random.default_rng(2))
    pf.reset(pose=Pose2D(0.0, 0.0, 0.0), spread=(0.0, 0.0, 0.0))
    pf.predict(Pose2D(0.0, 0.0, 0.0))
    p = pf.particles
    assert np.abs(p[:, :2]).max() <= 5.0 and np.abs(p[:, 2]).max() <= 0.005
    pf.reset(pose=Pose2D(0.0, 0.0, 0.0), spread=(0.0, 0.0, 0.0))
    pf.predict(Pose2D(500.0, 0.0, 0.0))
    p = pf.particles
    assert np.mean(p[:, 0]) == pytest.approx(500.0, abs=5.0)
    assert np.std(p[:, 1]) == pytest.approx(math.sqrt(50.0**2 + 5.0**2 / 3), rel=0.1)


# =========================================================================== likelihood


#: poses that see a goal post and at least two non-parallel lines
SANITY_POSES = [Pose2D(1500.0, 300.0, 0.2), Pose2D(-1200.0, -600.0, math.pi - 0.3),
                Pose2D(2000.0, -900.0, 0.5), Pose2D(-1800.0, 800.0, -2.8),
                Pose2D(800.0, 500.0, -0.2)]


@pytest.mark.parametrize("pose", SANITY_POSES)
def test_true_pose_is_more_likely_than_one_metre_off(pose):
    """§4.3.2: for noise-free percepts the true pose is more likely than any pose 1 m off (8
    directions) and than the true position with the heading 0.3 rad off."""
    qs = simulate_percepts(pose, np.random.default_rng(0), bearing_noise=0.0,
                           elevation_noise=0.0)
    assert any(isinstance(q, LandmarkPercept) for q in qs)
    assert sum(isinstance(q, LinePercept) for q in qs) >= 2
    pf = ParticleFilter(SPL_2010, 10, rng=np.random.default_rng(0))
    ang = np.linspace(0, 2 * math.pi, 8, endpoint=False)
    off = np.column_stack((pose.x + 1000 * np.cos(ang), pose.y + 1000 * np.sin(ang),
                           np.full(8, pose.alpha)))
    off = np.vstack((off, [pose.x, pose.y, pose.alpha + 0.3], [pose.x, pose.y, pose.alpha - 0.3]))
    ll_true = pf.log_likelihood(qs, pose)[0]
    ll_off = pf.log_likelihood(qs, off)
    assert ll_true > -1e-6          # noise-free: every percept fits exactly
    assert np.all(ll_off < ll_true - 1.0), (ll_true, ll_off)


def test_goal_posts_share_a_colour():
    """§4.3.2: a post of a colour fits whichever post of that colour it is (max over the two)."""
    pf = ParticleFilter(SPL_2010, 10, rng=np.random.default_rng(0))
    left, right = SPL_2010.landmark("yellow post left"), SPL_2010.landmark("yellow post right")
    pose = Pose2D(1500.0, 0.0, 0.0)
    for lm in (left, right):
        d = math.hypot(lm.x - pose.x, lm.y - pose.y)
        b = math.atan2(lm.y - pose.y, lm.x - pose.x)
        q = LandmarkPercept("yellow", d, b)
        assert pf.log_likelihood([q], pose)[0] == pytest.approx(0.0, abs=1e-12)
    # seen at the bearing of neither post
    q = LandmarkPercept("yellow", 1650.0, 0.0)
    assert pf.log_likelihood([q], pose)[0] < -1.0


def test_one_false_line_costs_at_most_the_floor():
    """The robust floor: adding a false line lowers no particle's log-likelihood by more than
    log(floor); a poor fit never gives -inf."""
    rng = np.random.default_rng(4)
    pose = SANITY_POSES[0]
    qs = simulate_percepts(pose, rng)
    false = LinePercept.from_points([900.0, 400.0], [1300.0, 900.0], false_positive=True)
    pf = ParticleFilter(SPL_2010, 500, rng=np.random.default_rng(1))
    base = pf.log_likelihood(qs)
    with_false = pf.log_likelihood(qs + [false])
    floor = pf.sensor.floor
    assert np.all(with_false - base >= math.log(floor) - 1e-12)
    assert np.all(with_false - base <= 1e-12)
    assert np.all(np.isfinite(with_false))


def test_line_matches_nearest_field_line():
    """A noise-free line percept fits the true pose exactly and a pose shifted across the line
    by 300 mm badly; sliding along a long line (the end points stay on it) costs nothing."""
    pose = Pose2D(0.0, 1200.0, math.pi / 2)            # looking at the side line y = 2000
    qs = [q for q in simulate_percepts(pose, np.random.default_rng(0), bearing_noise=0.0,
                                       elevation_noise=0.0) if isinstance(q, LinePercept)]
    qs = [q for q in qs if q.d == pytest.approx(800.0, abs=1.0)]
    assert len(qs) == 1
    pf = ParticleFilter(SPL_2010, 10, rng=np.random.default_rng(0))
    ll = pf.log_likelihood(qs, np.array([[0.0, 1200.0, math.pi / 2], [0.0, 1500.0, math.pi / 2],
                                         [-200.0, 1200.0, math.pi / 2]]))
    assert ll[0] == pytest.approx(0.0, abs=1e-9)
    assert ll[1] < -1.0
    assert ll[2] == pytest.approx(0.0, abs=1e-9)


# =========================================================================== estimate


def test_estimate_takes_the_dominant_cluster():
    """The estimate is the centre of the heavier cluster, not the mean between two modes; the
    heading is a circular mean (a cluster around +-pi gives pi, not 0)."""
    rng = np.random.default_rng(0)
    a = np.column_stack((rng.normal(1000, 40, 70), rng.normal(500, 40, 70),
                         math.pi + rng.normal(0, 0.05, 70)))
    b = np.column_stack((rng.normal(-1500, 40, 30), rng.normal(-800, 40, 30),
                         rng.normal(0.5, 0.05, 30)))
    pf = ParticleFilter(SPL_2010, 100, rng=np.random.default_rng(0))
    pf.set_state(np.vstack((a, b)))
    est = pf.estimate()
    assert math.hypot(est.x - 1000, est.y - 500) < 30.0
    assert abs(math.remainder(est.alpha - math.pi, 2 * math.pi)) < 0.03
    assert pf.cluster_weight == pytest.approx(0.7, abs=0.02)
    # with weights the smaller cluster can dominate
    pf.set_state(np.vstack((a, b)), np.r_[np.full(70, 0.1), np.full(30, 1.0)])
    est = pf.estimate()
    assert math.hypot(est.x + 1500, est.y + 800) < 30.0


def test_circular_mean():
    assert circular_mean([math.pi - 0.1, -math.pi + 0.1]) == pytest.approx(math.pi)
    assert circular_mean([0.2, 0.4], [1.0, 0.0]) == pytest.approx(0.2)
    with pytest.raises(ValueError, match="angles"):
        circular_mean([0.0, math.pi])


def test_step_is_the_locator_interface():
    """step(odometry, percepts) returns a Pose2D; reset() starts again from the uniform prior."""
    pf = ParticleFilter(SPL_2010, rng=np.random.default_rng(0))
    assert pf.n_particles == 100
    est = pf.step(Pose2D(10.0, 0.0, 0.0), simulate_percepts(circle_pose(0),
                                                            np.random.default_rng(1)))
    assert isinstance(est, Pose2D)
    assert isinstance(pf.step(Pose2D(0.0, 0.0, 0.0), []), Pose2D)
    pf.reset()
    np.testing.assert_array_equal(pf.weights, np.full(100, 0.01))
    assert pf.w_slow is None and pf.w_fast is None
    lo, hi = SPL_2010.domain
    p = pf.particles
    assert np.all(p >= lo) and np.all(p <= hi)
    assert np.ptp(p[:, 0]) > 0.8 * (hi[0] - lo[0])     # spread over the carpet


# =========================================================================== bad input

PF = ParticleFilter(SPL_2010, 10, rng=np.random.default_rng(0))


@pytest.mark.parametrize("call, match", [
    (lambda: ParticleFilter("spl", rng=np.random.default_rng(0)), "field"),
    (lambda: ParticleFilter(SPL_2010, 0, rng=np.random.default_rng(0)), "n_particles"),
    (lambda: ParticleFilter(SPL_2010, 2.5, rng=np.random.default_rng(0)), "n_particles"),
    (lambda: ParticleFilter(SPL_2010, rng=None), "rng"),
    (lambda: ParticleFilter(SPL_2010, rng=np.random.RandomState(0)), "rng"),
    (lambda: ParticleFilter(SPL_2010, rng=0), "rng"),           # one rng policy: no int seeds
    (lambda: ParticleFilter(SPL_2010, rng=np.int64(7)), "rng"),
    (lambda: ParticleFilter(SPL_2010, rng=np.random.default_rng(0), motion=SensorModel()),
     "motion"),
    (lambda: ParticleFilter(SPL_2010, rng=np.random.default_rng(0), bandwidth=(0.0, 0.4)),
     "bandwidth"),
    (lambda: ParticleFilter(SPL_2010, rng=np.random.default_rng(0), switch_ratio=0.5),
     "switch_ratio"),
    (lambda: MotionNoise(xy=-1.0), "xy"),
    (lambda: MotionNoise(angle=math.nan), "angle"),
    (lambda: SensorModel(floor=1.0), "floor"),
    (lambda: SensorModel(camera_height=0.0), "camera_height"),
    (lambda: SensorModel(line_bearing=-0.1), "line_bearing"),
    (lambda: Resampling(alpha_slow=0.5, alpha_fast=0.1), "alpha_slow"),
    (lambda: Resampling(ess_threshold=1.5), "ess_threshold"),
    (lambda: Resampling(jitter=(1.0, -1.0, 0.0)), "jitter"),
    (lambda: PF.predict(None), "odometry"),
    (lambda: PF.predict((1.0, 2.0, 0.0)), "odometry"),
    (lambda: PF.update([1.0]), r"percepts\[0\]"),
    (lambda: PF.update("line"), "percepts"),
    (lambda: PF.update([LandmarkPercept("green", 1000.0, 0.0)]), "colour"),
    (lambda: PF.reset(spread=(1.0, 1.0, 0.1)), "spread"),
    (lambda: PF.reset(pose=Pose2D(0, 0, 0), spread=(-1.0, 0.0, 0.0)), "spread"),
    (lambda: PF.reset(pose=(0.0, 0.0, 0.0)), "pose"),
    (lambda: PF.reset(rng="42"), "rng"),
    (lambda: PF.reset(rng=-1), "rng"),
    (lambda: PF.reset(rng=42), "rng"),                           # an int seed is refused
    (lambda: PF.set_state([[math.nan, 0.0, 0.0]]), "particles"),
    (lambda: PF.set_state(np.zeros((3, 3)), [1.0, -1.0, 1.0]), "weights"),
    (lambda: PF.log_likelihood([], [[0.0, math.inf, 0.0]]), "poses"),
    (lambda: systematic_resample([-1.0, 2.0], np.random.default_rng(0)), "weights"),
    (lambda: systematic_resample([0.0, 0.0], np.random.default_rng(0)), "weights"),
    (lambda: systematic_resample([1.0], None), "rng"),
    (lambda: effective_sample_size([math.nan]), "weights"),
])
def test_bad_input_raises_value_error_naming_the_argument(call, match):
    """Bad input fails early with a ValueError that names the argument -- never a silent NaN."""
    with pytest.raises(ValueError, match=match):
        call()


def test_initial_pose_is_the_reset_default():
    """A filter built with ``initial`` starts every plain ``reset()`` (as the log player calls
    it) around that pose, with the given spread."""
    start = Pose2D(-1500.0, -1000.0, 0.3)
    pf = ParticleFilter(SPL_2010, 2000, rng=np.random.default_rng(3), initial=start,
                        initial_spread=(50.0, 80.0, 0.05))
    pf.reset()
    p = pf.particles
    np.testing.assert_allclose(p[:, :2].mean(axis=0), [-1500.0, -1000.0], atol=10.0)
    np.testing.assert_allclose(p[:, :2].std(axis=0), [50.0, 80.0], rtol=0.1)
    assert abs(p[:, 2].mean() - 0.3) < 0.01
    with pytest.raises(ValueError, match="initial"):
        ParticleFilter(SPL_2010, rng=np.random.default_rng(0), initial=(0, 0, 0))


# =========================================================================== compiled kernels
#
# The filter runs its hot paths as numba kernels (worldmodel.localization.particle_kernels). They are
# checked here against the numpy implementations kept in worldmodel.localization.particle_filter (the code the
# kernels replaced), against exact probabilities, and against Pose2D composition -- never
# against stored kernel output.

FIELDS = {"spl": SPL_2010, "aibo": AIBO_2005}


def _kernel_map(field, sensor):
    return (pk.segment_table(field.segments), field.landmark_table(),
            pk.sensor_params(sensor.camera_height, sensor.landmark_bearing,
                             sensor.landmark_elevation, sensor.line_bearing,
                             sensor.line_elevation, sensor.line_direction, sensor.floor))


def _random_poses(rng, field, m):
    """Poses over the carpet; a quarter of the headings within 1e-9 of +-pi (and +-pi
    itself), and poses on and next to a landmark (expected distance 0 and ~1e-9)."""
    lo, hi = field.domain
    p = rng.uniform(lo, hi, size=(m, 3))
    edge = rng.random(m) < 0.25
    p[edge, 2] = np.sign(rng.uniform(-1, 1, edge.sum())) * (math.pi - rng.uniform(0, 1e-9,
                                                                                  edge.sum()))
    p[0, 2], p[1, 2] = math.pi, -math.pi
    lm = field.landmarks[int(rng.integers(len(field.landmarks)))]
    p[2, :2] = lm.x, lm.y
    p[3, :2] = lm.x + 1e-9, lm.y - 1e-9
    return p


def _random_frame(rng, field):
    """A frame of 1-8 random percepts: lines anywhere (d from 0 to 4 m, any beta, ends
    either side of the foot point, also of length 0) and landmarks of any colour of the
    field, one of them seen at distance 1e-3 mm; plus, half of the time, the simulated
    percepts of a random true pose (the well-fitting case)."""
    out = []
    for _ in range(int(rng.integers(1, 9))):
        if rng.random() < 0.6:
            t = np.sort(rng.uniform(-2500.0, 2500.0, 2))
            if rng.random() < 0.1:
                t[1] = t[0]
            out.append(LinePercept(rng.uniform(0.0, 4000.0), rng.uniform(-math.pi, math.pi),
                                   t[0], t[1]))
        else:
            out.append(LandmarkPercept(field.colours[int(rng.integers(len(field.colours)))],
                                       rng.uniform(50.0, 6000.0), rng.uniform(-math.pi, math.pi)))
    out.append(LandmarkPercept(field.colours[0], 1e-3, rng.uniform(-math.pi, math.pi)))
    if rng.random() < 0.5:
        lo, hi = field.domain
        true = Pose2D(*rng.uniform(lo, hi))
        out += simulate_percepts(true, rng, field=field)
    rng.shuffle(out)
    return out


@pytest.mark.parametrize("field_key", ["spl", "aibo"])
@pytest.mark.parametrize("floor", [0.0, 0.05, 0.3])
def test_compiled_loglik_matches_numpy_reference(field_key, floor):
    """fig-4-8 / fig-4-9 (the MCPF of §4.3.2): the compiled sensor model
    (particle_kernels.loglik, what the filter runs) equals the numpy implementation
    (_loglik_reference) to 1e-9 for random poses and random frames -- lines and landmarks,
    headings at and within 1e-9 of +-pi, a landmark seen at distance 1e-3 mm, poses on a
    landmark -- and for converged clouds with the percepts of their true pose, with floors
    0, 0.05 and 0.3 (the logaddexp floor)."""
    field = FIELDS[field_key]
    rng = np.random.default_rng(7 + int(100 * floor))
    sensor = SensorModel(floor=floor)
    segs, lms, sp = _kernel_map(field, sensor)
    pf = ParticleFilter(field, 10, rng=np.random.default_rng(0), sensor=sensor)
    lo, hi = field.domain
    for it in range(60):
        if it % 3:
            poses = _random_poses(rng, field, 60)
            frame = _random_frame(rng, field)
        else:
            # a converged cloud and the percepts of its true pose: the headings agree, so
            # the kernel's segment search can skip whole segments
            true = Pose2D(*rng.uniform(lo * 0.8, hi * 0.8))
            poses = np.array(true.as_tuple()) + rng.normal(size=(60, 3)) * [60.0, 60.0, 0.05]
            poses[:, 2] = wrap_angle(poses[:, 2])
            frame = simulate_percepts(true, rng, field=field) or _random_frame(rng, field)
        want = _loglik_reference(poses, frame, field, sensor)
        got = pk.loglik(poses, pack_percepts(frame, field.colours), segs, lms, sp)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
        # the public method goes through the same kernel
        np.testing.assert_allclose(pf.log_likelihood(frame, poses), want, rtol=1e-9, atol=1e-9)
        assert np.all(np.isfinite(got)) and np.all(got <= 1e-12)
        if floor > 0:
            assert np.all(got >= len(frame) * math.log(floor) - 1e-9)


def test_compiled_weight_update_matches_numpy():
    """fig-4-9 (§4.3.2, the update step): update_weights gives the weights ``w exp(ll)``
    normalised, the best per-percept log-likelihood and the Augmented-MCL average ``sum w
    exp(ll / k)``, computed here in numpy from the reference likelihood; zero weights stay
    zero."""
    rng = np.random.default_rng(11)
    sensor = SensorModel()
    segs, lms, sp = _kernel_map(SPL_2010, sensor)
    for _ in range(20):
        poses = _random_poses(rng, SPL_2010, 50)
        frame = _random_frame(rng, SPL_2010)
        w = rng.random(50)
        w[rng.random(50) < 0.2] = 0.0
        w[0] = 1.0
        w /= w.sum()
        ll = _loglik_reference(poses, frame, SPL_2010, sensor)
        k = len(frame)
        w_new = np.empty(50)
        best, max_logw, w_avg = pk.update_weights(poses, w, pack_percepts(frame, SPL_2010.colours),
                                                  segs, lms, sp, w_new)
        with np.errstate(divide="ignore"):
            logw = np.log(w) + ll
        want = np.exp(logw - logw.max())
        np.testing.assert_allclose(w_new, want / want.sum(), rtol=1e-9, atol=1e-300)
        assert best == pytest.approx(ll.max() / k, rel=1e-9, abs=1e-9)
        assert max_logw == pytest.approx(logw.max(), rel=1e-9, abs=1e-9)
        assert w_avg == pytest.approx(float(w @ np.exp(ll / k)), rel=1e-9)
        assert np.all(w_new[w == 0] == 0.0)


def _cloud(rng, n):
    """Two clusters, the first around heading pi (wrapping), the second elsewhere, plus a
    few scattered particles; random weights with some zeros."""
    a = np.column_stack((rng.normal(800, 150, n // 2), rng.normal(300, 150, n // 2),
                         wrap_angle(math.pi + rng.normal(0, 0.2, n // 2))))
    b = np.column_stack((rng.normal(-1200, 200, n - n // 2 - 5),
                         rng.normal(-700, 200, n - n // 2 - 5),
                         rng.normal(0.5, 0.3, n - n // 2 - 5)))
    c = rng.uniform(SPL_2010.domain[0], SPL_2010.domain[1], size=(5, 3))
    p = np.ascontiguousarray(np.vstack((a, b, c)))
    w = rng.random(n) * rng.choice([0.1, 1.0], n)
    w[rng.random(n) < 0.1] = 0.0
    w[0] += 0.01
    return p, w / w.sum()


@pytest.mark.parametrize("n", [12, 100, 600])
def test_compiled_density_and_mean_shift_match_reference(n):
    """fig-4-9 (the estimate of the MCPF, §4.3.2): the compiled kernel density (at given
    centres, and at every particle with the pairwise-symmetric loop or strided), the mean
    shift and the whole estimate (densest particle, mean shift, hysteresis against a tracked
    mode, cluster weight) equal the numpy implementations; for n = 600 the density is
    evaluated at every second particle, as the filter does."""
    rng = np.random.default_rng(n)
    bw = (300.0, 0.4)
    for _ in range(5):
        p, w = _cloud(rng, n)
        centres = np.ascontiguousarray(rng.uniform(-2000, 2000, size=(9, 3)))
        np.testing.assert_allclose(pk.density(p, w, centres, *bw),
                                   _density_reference(p, w, centres, bw), rtol=1e-12,
                                   atol=1e-300)
        stride = max(1, n // 256)
        np.testing.assert_allclose(pk.self_density(p, w, stride, *bw),
                                   _density_reference(p, w, p[::stride], bw), rtol=1e-12,
                                   atol=1e-300)
        np.testing.assert_allclose(pk.self_density(p, w, 1, *bw),
                                   _density_reference(p, w, p, bw), rtol=1e-12, atol=1e-300)
        start = p[int(rng.integers(n))]
        got = pk.mean_shift(p, w, np.sin(p[:, 2]), np.cos(p[:, 2]), start.copy(), *bw, 8)
        want = _mean_shift_reference(p, w, start, bw)
        np.testing.assert_allclose(got[:2], want[:2], rtol=1e-9, atol=1e-6)
        assert abs(math.remainder(got[2] - want[2], 2 * math.pi)) < 1e-9
        for track in (None, start + [150.0, -80.0, 0.1], np.array([-1200.0, -700.0, 0.5])):
            out = np.empty(3)
            cw = pk.estimate(p, w, stride, np.zeros(3) if track is None else track,
                             track is not None, *bw, 2.0, out)
            mode, cw_ref = _estimate_reference(p, w, track, bw, 2.0)
            np.testing.assert_allclose(out[:2], mode[:2], rtol=1e-9, atol=1e-6)
            assert abs(math.remainder(out[2] - mode[2], 2 * math.pi)) < 1e-9
            assert cw == pytest.approx(cw_ref, rel=1e-12, abs=1e-15)


def _successive_sampling_inclusion(w, k):
    """Exact inclusion probabilities of successive sampling (draw proportional to w, remove,
    renormalise) of k out of len(w), by enumerating every ordered draw."""
    from itertools import permutations
    w = np.asarray(w, dtype=float)
    incl = np.zeros(w.size)
    for seq in permutations(range(w.size), k):
        prob, left = 1.0, w.sum()
        for i in seq:
            prob *= w[i] / left
            left -= w[i]
        incl[list(seq)] += prob
    return incl


@pytest.mark.parametrize("k", [1, 2, 3])
def test_weighted_draw_without_replacement_is_successive_sampling(k):
    """fig-4-9 (sensor resetting of the MCPF, §4.3.2): draw_distinct (Efraimidis-Spirakis
    keys from exponential numbers of a numpy Generator) returns k distinct indices, and over
    40000 draws each index is included as often as the exact successive-sampling
    probability says -- the distribution of ``rng.choice(m, k, replace=False, p=w)`` --
    within 4.5 standard errors; the first index drawn follows w itself."""
    w = np.array([0.40, 0.25, 0.15, 0.10, 0.06, 0.04])
    exact = _successive_sampling_inclusion(w, k)
    rng = np.random.default_rng(2024 + k)
    draws = 40_000
    counts = np.zeros(w.size)
    first = np.zeros(w.size)
    for _ in range(draws):
        idx = pk.draw_distinct(w, rng.standard_exponential(w.size), k)
        assert idx.shape == (k,) and len(set(idx.tolist())) == k
        assert np.all((idx >= 0) & (idx < w.size))
        counts[idx] += 1
        first[idx[0]] += 1
    se = np.sqrt(exact * (1 - exact) / draws)
    assert np.all(np.abs(counts / draws - exact) <= 4.5 * se + 1e-12), (counts / draws, exact)
    p1 = w / w.sum()
    se1 = np.sqrt(p1 * (1 - p1) / draws)
    assert np.all(np.abs(first / draws - p1) <= 4.5 * se1), (first / draws, p1)
    # all of them: a permutation; a zero-rate key never wins against a positive one
    perm = pk.draw_distinct(w, rng.standard_exponential(w.size), w.size)
    assert sorted(perm.tolist()) == list(range(w.size))


@MANY
@given(st.lists(st.tuples(st.floats(-3000, 3000), st.floats(-2000, 2000),
                          st.floats(-math.pi, math.pi)), min_size=1, max_size=20),
       st.floats(-300, 300), st.floats(-300, 300), st.floats(-math.pi, math.pi),
       st.integers(0, 2**32 - 1))
def test_prediction_kernel_is_pose_composition(poses, dx, dy, da, seed):
    """fig-4-9 (the motion model of the MCPF, §4.3.2): with zero noise scales the prediction
    kernel is ``Pose2D(p) @ odometry`` (geometry.Pose2D.__matmul__, (A.3)) for every particle
    whatever noise numbers it is given -- and the tracked mode moves the same way; with noise
    it is the composition with the noisy increment, ``dx + xy (2u - 1) + sigma z``,
    positions clipped to the carpet."""
    rng = np.random.default_rng(seed)
    lo, hi = SPL_2010.domain
    p = np.array(poses, dtype=float)
    uni, gauss = rng.random((3, len(p))), rng.standard_normal((3, len(p)))
    odo = Pose2D(dx, dy, da)
    got = p.copy()
    track = np.array(poses[0], dtype=float)
    pk.predict(got, dx, dy, da, uni, gauss, 0.0, 0.0, 0.0, 0.0, lo, hi, track, True)
    for (x, y, a), g in zip(poses, got):
        want = Pose2D(x, y, a) @ odo
        assert g[0] == pytest.approx(min(max(want.x, lo[0]), hi[0]), abs=1e-9)
        assert g[1] == pytest.approx(min(max(want.y, lo[1]), hi[1]), abs=1e-9)
        assert -math.pi < g[2] <= math.pi
        assert abs(math.remainder(g[2] - want.alpha, 2 * math.pi)) < 1e-12
    want = Pose2D(*poses[0]) @ odo
    assert track[0] == pytest.approx(want.x, abs=1e-9)
    assert track[1] == pytest.approx(want.y, abs=1e-9)
    assert abs(math.remainder(track[2] - want.alpha, 2 * math.pi)) < 1e-12
    # with noise: the composition with each particle's own increment
    xy, ang, s_xy, s_a = 5.0, 0.005, 12.0, 0.03
    got = p.copy()
    pk.predict(got, dx, dy, da, uni, gauss, xy, ang, s_xy, s_a, lo, hi, track, False)
    for i, ((x, y, a), g) in enumerate(zip(poses, got)):
        inc = Pose2D(dx + xy * (2 * uni[0, i] - 1) + s_xy * gauss[0, i],
                     dy + xy * (2 * uni[1, i] - 1) + s_xy * gauss[1, i],
                     da + ang * (2 * uni[2, i] - 1) + s_a * gauss[2, i])
        want = Pose2D(x, y, a) @ inc
        assert g[0] == pytest.approx(min(max(want.x, lo[0]), hi[0]), abs=1e-9)
        assert g[1] == pytest.approx(min(max(want.y, lo[1]), hi[1]), abs=1e-9)
        assert abs(math.remainder(g[2] - want.alpha, 2 * math.pi)) < 1e-9


@MANY
@given(st.lists(st.floats(0.0, 10.0), min_size=1, max_size=60), st.integers(0, 2**32 - 1),
       st.integers(1, 80))
def test_compiled_systematic_resampling_matches_numpy(raw, seed, m):
    """fig-4-9 (resampling of the MCPF, §4.3.2): the compiled low-variance resampling gives
    the indices of systematic_resample (numpy searchsorted) for the same pointer offset."""
    w = np.array(raw)
    if w.sum() <= 0:
        w = w + 1.0
    want = systematic_resample(w, np.random.default_rng(seed), m)
    u = np.random.default_rng(seed).uniform(0.0, 1.0)
    np.testing.assert_array_equal(pk.systematic_indices(w, u, m), want)


@MANY
@given(st.lists(st.sampled_from([0, 1, 2, 4]), min_size=1, max_size=30), st.integers(1, 60),
       st.sampled_from([0.0, 0.25, 0.5, 0.999]))
def test_compiled_systematic_resampling_on_exact_boundaries(raw, m, u):
    """fig-4-9 (resampling of the MCPF, §4.3.2): pointers that hit a cumulative weight
    exactly go to the next index, as numpy's ``searchsorted(side="right")``; the reference
    is written here from the definition. (Weights 0, 1, 2, 4 and offsets 0, 1/4, 1/2: every
    sum is exact in any order, so both sides compute the same cumulative weights; with other
    weights a pointer within an ulp of a boundary may fall either way.)"""
    w = np.array(raw, dtype=float)
    if w.sum() <= 0:
        w = w + 1.0
    c = np.cumsum(w / w.max()) * (m / (w / w.max()).sum())
    c[-1] = m
    want = np.minimum(np.searchsorted(c, u + np.arange(m), side="right"), w.size - 1)
    np.testing.assert_array_equal(pk.systematic_indices(w, u, m), want)


@MANY
@given(st.lists(st.sampled_from([0.0, 1e-3, 0.01, 0.2, 0.5, 1.0]), min_size=1, max_size=40),
       st.integers(0, 2**32 - 1), st.data())
def test_replace_lightest_matches_stable_argsort(raw, seed, data):
    """fig-4-9 (injection without resampling, §4.3.2): the k lightest particles -- numpy's
    stable argsort, ties in index order -- are replaced and get the given weight; the weights
    are renormalised."""
    w = np.array(raw) + 1e-6
    w /= w.sum()
    n = w.size
    k = data.draw(st.integers(1, n))
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3))
    new = rng.normal(size=(k, 3)) + 100.0
    want_p, want_w = p.copy(), w.copy()
    idx = np.argsort(w, kind="stable")[:k]
    want_p[idx] = new
    want_w[idx] = 0.05 / n
    want_w /= want_w.sum()
    pk.replace_lightest(p, w, new, 0.05 / n)
    np.testing.assert_array_equal(p, want_p)
    np.testing.assert_allclose(w, want_w, rtol=1e-13)


def test_sensor_resetting_candidates_see_the_landmark():
    """fig-4-9 (sensor resetting of the MCPF, §4.3.2): without noise every candidate built
    from a landmark percept sees a landmark of that colour at the measured distance and
    bearing (its landmark cost, by the numpy reference, is 0); candidates that would leave
    the carpet are replaced by uniform ones; without a landmark percept all are uniform."""
    rng = np.random.default_rng(5)
    sensor = SensorModel()
    _, lms, sp = _kernel_map(SPL_2010, sensor)
    lo, hi = SPL_2010.domain
    frame = [LandmarkPercept("yellow", 1800.0, 0.4), LinePercept(700.0, 0.1, -300.0, 200.0),
             LandmarkPercept("blue", 2600.0, -1.2)]
    packed = pack_percepts(frame, SPL_2010.colours)
    m = 400
    uni = rng.random((6, m))
    cand = pk.reset_candidates(packed, lms, sp, uni, np.zeros(m), np.zeros(m), lo, hi)
    assert np.all(cand >= lo) and np.all(cand <= hi) and np.all(cand[:, 2] <= math.pi)
    fallback = lo + (hi - lo) * uni[3:6].T
    uniform = np.all(np.isclose(cand[:, :2], fallback[:, :2], rtol=0, atol=1e-9), axis=1)
    assert 0 < uniform.sum() < m                       # some were off the carpet
    for q in (frame[0], frame[2]):
        lm = np.array([[x.x, x.y] for x in SPL_2010.landmarks_of_colour(q.colour)])
        costs = _landmark_cost_reference(cand, q, lm, sensor)
        which = np.minimum((uni[0] * 2).astype(int), 1) == (0 if q is frame[0] else 1)
        assert np.all(costs[which & ~uniform] < 1e-18), costs[which & ~uniform].max()
    none = pk.reset_candidates(pack_percepts(frame[1:2], SPL_2010.colours), lms, sp, uni,
                               np.zeros(m), np.zeros(m), lo, hi)
    np.testing.assert_allclose(none[:, :2], fallback[:, :2], rtol=0, atol=1e-9)


def test_sensor_reset_draws_distinct_jittered_candidates():
    """fig-4-9 (sensor resetting of the MCPF, §4.3.2): with zero jitter the k new particles
    are k distinct candidates, on the carpet, and the best-scored candidates are the most
    likely to be drawn (the likelihood of the drawn ones is higher than the average)."""
    rng = np.random.default_rng(3)
    sensor = SensorModel()
    segs, lms, sp = _kernel_map(SPL_2010, sensor)
    lo, hi = SPL_2010.domain
    true = SANITY_POSES[0]
    frame = simulate_percepts(true, rng)
    packed = pack_percepts(frame, SPL_2010.colours)
    m, k = 100, 10
    gain = []
    for _ in range(30):
        uni, gauss = rng.random((7, m)), rng.standard_normal(2 * m + 3 * k)
        new = pk.sensor_reset(packed, segs, lms, sp, uni, gauss, k, np.zeros(3), lo, hi)
        cand = pk.reset_candidates(packed, lms, sp, np.ascontiguousarray(uni[:6]),
                                   gauss[:m], gauss[m:2 * m], lo, hi)
        match = np.flatnonzero(np.all(np.abs(cand[None] - new[:, None]) < 1e-12, axis=2)
                               .any(axis=0))
        assert match.size == k                          # k distinct candidates
        ll = _loglik_reference(cand, frame, SPL_2010, sensor)
        gain.append(ll[match].mean() - ll.mean())
    assert np.mean(gain) > 1.0, gain


def test_kernels_run_as_plain_python():
    """The kernels are also plain Python (NUMBA_DISABLE_JIT=1, _jit docstring): the
    uncompiled sensor model and estimate give the compiled results (fig-4-9, §4.3.2)."""
    rng = np.random.default_rng(9)
    sensor = SensorModel()
    segs, lms, sp = _kernel_map(SPL_2010, sensor)
    poses = _random_poses(rng, SPL_2010, 20)
    packed = pack_percepts(_random_frame(rng, SPL_2010), SPL_2010.colours)
    np.testing.assert_allclose(pk.loglik.py_func(poses, packed, segs, lms, sp),
                               pk.loglik(poses, packed, segs, lms, sp), rtol=1e-12, atol=1e-12)
    p, w = _cloud(rng, 40)
    a, b = np.empty(3), np.empty(3)
    cw_a = pk.estimate.py_func(p, w, 1, np.zeros(3), False, 300.0, 0.4, 2.0, a)
    cw_b = pk.estimate(p, w, 1, np.zeros(3), False, 300.0, 0.4, 2.0, b)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9)
    assert cw_a == pytest.approx(cw_b, rel=1e-12)
