"""Tests of :mod:`worldmodel.particles` -- the Monte Carlo particle filter (MCPF) that §4.3.2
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
further ones, 100-129, run the same way); the measurements are quoted at each test. The file
runs in about 20 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from worldmodel.field import AIBO_2005, SPL_2010
from worldmodel.geometry import Pose2D, relative_motion
from worldmodel.particles import (
    MotionNoise,
    ParticleFilter,
    Resampling,
    SensorModel,
    circular_mean,
    effective_sample_size,
    systematic_resample,
)
from worldmodel.percepts import LandmarkPercept, LinePercept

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


def test_circle_convergence(circle_runs):
    """fig-4-9, §4.3.2: from the uniform prior on the SPL field the MCPF with 100 particles
    localizes the robot walking the 1 m circle.

    Measured over seeds 0-5 and 100-129 (36 runs) in the last half of the two-lap walk
    (frames 158-313): medians 10-29 mm, 95th percentiles 22-71 mm; one run (seed 4) has a
    two-frame jump of the estimate by 3.1 m (frames 229-230), no other estimate is more
    than 100 mm off. Converged (below 300 mm for 20 frames in a row) after 6-92 frames.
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

    Measured (seeds 0-5 and 100-129, 36 runs): 1-93 frames, median 17 (seeds 0-5: 19, 19, 19,
    2, 93, 57); in the slow runs inspected the cloud first re-converged some 300 mm off on
    ambiguous lines and was corrected by the next goal post in view. Median error of the
    last 50 frames: 6-130 mm. Recovery goes through the random injection and sensor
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
    in this walk). Measured (seeds 0-3 and 100-109): 42-82 frames. Asserted: <= 120 frames."""
    for seed in range(4):
        err = run_circle(seed, 300, kidnap_at=160, jump=78)
        rec = recovery_frames(err, 159)
        assert rec is not None and rec <= 120, (seed, rec)


def test_false_lines_do_not_break_localization():
    """§4.3.2 / the robust floor: with a spurious line in 30 % of the frames the filter still
    localizes. Measured (seeds 0-2 and 100-108, last half of two laps): medians 15-30 mm,
    95th percentiles 26-89 mm. Asserted: median < 100 mm, 95th percentile < 300 mm."""
    for seed in range(3):
        half = run_circle(seed, 2 * LAP, false_line=0.3)[LAP:]
        assert np.median(half) < 100.0, (seed, np.median(half))
        assert np.percentile(half, 95) < 300.0, (seed, np.percentile(half, 95))


def test_aibo_field_pylons():
    """The filter on the four-legged field with its pylon landmarks (unique colour pairs): a
    robot turning on the spot at (500, -300) by 0.1 rad a frame is found. Measured (seeds
    0-9): error below 300 mm for good after 0-25 frames; over the last 30 of 120 frames at
    most 13-70 mm, final heading error <= 0.04 rad. Asserted: < 200 mm and < 0.15 rad."""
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
    on the carpet with headings in [-pi, pi)."""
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
        assert np.all(p[:, 2] >= -math.pi) and np.all(p[:, 2] < math.pi)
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
    (lambda: ParticleFilter(SPL_2010, rng=0, motion=SensorModel()), "motion"),
    (lambda: ParticleFilter(SPL_2010, rng=0, bandwidth=(0.0, 0.4)), "bandwidth"),
    (lambda: ParticleFilter(SPL_2010, rng=0, switch_ratio=0.5), "switch_ratio"),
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
