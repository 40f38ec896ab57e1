"""Tests of :mod:`worldmodel.localization.constraint_kernels`, the compiled step of the constraint locator.

Each kernel is checked against an independent computation: the numpy reference
implementations of :mod:`worldmodel.localization.percept_constraints` and :mod:`worldmodel.localization.constraint_locator`
(boxes compared as sets, order ignored), Pose2D composition for moved poses, exact union
volumes (:meth:`BoxUnion.union_volume`) for the box budget, and sampled membership.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worldmodel.localization import constraint_kernels as bk
from worldmodel.simulation import harness, simulator
from worldmodel.localization import constraint_locator as loc
from worldmodel.localization import percept_constraints as pc
from worldmodel.core.field import AIBO_2005, SPL_2010
from worldmodel.core.geometry import Pose2D, relative_motion
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Tolerances, pack_percepts,
)

from ._refs import MEDIUM

TOL = Tolerances()
DLO, DHI = SPL_2010.domain
FULL_ROI = np.array([[DLO[0], DHI[0]], [DLO[1], DHI[1]]])


def _sorted(b: np.ndarray) -> np.ndarray:
    """Boxes as a canonical (lexicographically sorted) array, to compare covers as sets."""
    flat = np.asarray(b, float).reshape(len(b), 6)
    return flat[np.lexsort(flat.T[::-1])]


def _same_boxes(a: np.ndarray, b: np.ndarray, atol: float = 0.0) -> None:
    assert len(a) == len(b)
    if len(a):
        np.testing.assert_allclose(_sorted(a), _sorted(b), rtol=0.0, atol=atol)


boxes_st = st.tuples(
    st.floats(-3000, 3000), st.floats(-2000, 2000), st.floats(-3.1, 3.1),
    st.floats(0, 800), st.floats(0, 800), st.floats(0.0, 2.5),
)
odo_st = st.tuples(st.floats(-400, 400), st.floats(-400, 400), st.floats(-0.8, 0.8))


@MEDIUM
@given(st.lists(boxes_st, min_size=1, max_size=4), odo_st,
       st.floats(1.0, 1.5), st.floats(0.0, 40.0))
def test_predict_kernel_equals_the_reference_eq_4_31_to_eq_4_34(bs, o, lam, margin):
    """eq-4-31 .. eq-4-34: the compiled prediction (move, enlarge about the centre, clip to
    the carpet, wrap headings) gives the same boxes as the numpy reference predict()."""
    b = np.array([[[x, x + wx], [y, y + wy], [a - wa / 2, a + wa / 2]]
                  for x, y, a, wx, wy, wa in bs])
    odo = Pose2D(*o)
    ref = loc.predict(BoxUnion(b), odo, lam, (margin, margin, margin / 100), SPL_2010.domain)
    lam3 = np.full(3, lam)
    m3 = np.array([margin, margin, margin / 100])
    out, n = bk.predict_boxes(b, len(b), odo.x, odo.y, odo.alpha, lam3, m3, DLO, DHI)
    _same_boxes(out[:n], ref.bounds, atol=1e-9)


@MEDIUM
@given(boxes_st, odo_st, st.integers(0, 2**32 - 1))
def test_prediction_with_zero_margin_keeps_every_moved_pose_eq_4_31(b, o, seed):
    """eq-4-31: with lambda = 1 and no margin the prediction still contains every moved pose
    (the boxes are rounded outwards; Pose2D composition is the independent reference)."""
    x, y, a, wx, wy, wa = b
    lo, hi = np.array([x, y, a - wa / 2]), np.array([x + wx, y + wy, a + wa / 2])
    rng = np.random.default_rng(seed)
    pts = np.vstack([rng.uniform(lo, hi, size=(100, 3)), lo, hi,
                     [lo[0], hi[1], lo[2]], [hi[0], lo[1], hi[2]]])
    odo = Pose2D(*o)
    arr = np.array([[[lo[0], hi[0]], [lo[1], hi[1]], [lo[2], hi[2]]]])
    big_lo, big_hi = np.array([-1e5, -1e5, -math.pi]), np.array([1e5, 1e5, math.pi])
    out, n = bk.predict_boxes(arr, 1, odo.x, odo.y, odo.alpha, np.ones(3), np.zeros(3),
                              big_lo, big_hi)
    for p in pts:
        q = Pose2D(*p) @ odo
        assert bk.contains_pose(out, n, q.x, q.y, q.alpha), (p, q)


def _line_percepts(rng, m):
    out = []
    for _ in range(m):
        d = rng.uniform(0.0, 4000.0)
        t0 = rng.uniform(-2500.0, 1500.0)
        out.append(LinePercept(d, rng.uniform(-math.pi, math.pi), t0, t0 + rng.uniform(1, 2500)))
    return out


@pytest.mark.parametrize("pieces", [1, 2, 4])
def test_line_cover_equals_line_percept_boxes_eq_4_28_to_eq_4_30(pieces):
    """eq-4-28 .. eq-4-30: the compiled line cover over all field lines is the reference
    cover (line_percept_boxes) box for box; restricted to a region it is exactly the
    reference boxes that meet the region."""
    rng = np.random.default_rng(11)
    table = bk.line_table(SPL_2010)
    for p in _line_percepts(rng, 40):
        ref = pc.line_percept_boxes(p, SPL_2010, TOL, pieces=pieces).bounds
        eps_d = TOL.line_distance(p.d)
        out, n, nonempty = bk.line_cover(p.d, p.beta, p.t_min, p.t_max, table, pieces, eps_d,
                                         TOL.line_beta, TOL.line_t, DLO, DHI, FULL_ROI,
                                         np.empty((4, 3, 2)), 0)
        _same_boxes(out[:n], ref, atol=1e-9)
        assert nonempty == (len(ref) > 0)
        roi = np.array([[-800.0, 1200.0], [-300.0, 900.0]])
        out, n, _ = bk.line_cover(p.d, p.beta, p.t_min, p.t_max, table, pieces, eps_d,
                                  TOL.line_beta, TOL.line_t, DLO, DHI, roi,
                                  np.empty((4, 3, 2)), 0)
        meet = ((ref[:, 0, 0] <= roi[0, 1]) & (roi[0, 0] <= ref[:, 0, 1])
                & (ref[:, 1, 0] <= roi[1, 1]) & (roi[1, 0] <= ref[:, 1, 1]))
        _same_boxes(out[:n], ref[meet], atol=1e-9)


@pytest.mark.parametrize("field", [SPL_2010, AIBO_2005], ids=["spl", "aibo"])
def test_landmark_cover_equals_landmark_boxes_eq_4_12_eq_4_13(field):
    """eq-4-12, eq-4-13: the compiled landmark cover (ring cells with their bearing
    intervals) equals the reference landmark_boxes, in full and restricted to a region, and
    its emptiness flag says whether the full cover is empty."""
    rng = np.random.default_rng(12)
    lms = np.ascontiguousarray(field.landmark_table())
    dlo, dhi = field.domain
    full = np.array([[dlo[0], dhi[0]], [dlo[1], dhi[1]]])
    for _ in range(30):
        colour = field.colours[rng.integers(len(field.colours))]
        p = LandmarkPercept(colour, rng.uniform(50.0, 7000.0), rng.uniform(-math.pi, math.pi))
        cell = float(rng.choice([150.0, 250.0, 400.0]))
        ref = pc.landmark_boxes(p, field, TOL, cell=cell).bounds
        eps = TOL.landmark_distance(p.distance)
        ci = float(field.colours.index(colour))
        out, n, nonempty = bk.landmark_cover(p.distance, p.bearing, ci, lms, eps,
                                             TOL.landmark_beta, cell, dlo, dhi, full,
                                             np.empty((4, 3, 2)), 0)
        _same_boxes(out[:n], ref, atol=1e-9)
        assert nonempty == (len(ref) > 0)
        roi = np.array([[-1000.0, 600.0], [-200.0, 1500.0]])
        out, n, _ = bk.landmark_cover(p.distance, p.bearing, ci, lms, eps, TOL.landmark_beta,
                                      cell, dlo, dhi, roi, np.empty((4, 3, 2)), 0)
        meet = ((ref[:, 0, 0] <= roi[0, 1]) & (roi[0, 0] <= ref[:, 0, 1])
                & (ref[:, 1, 0] <= roi[1, 1]) & (roi[1, 0] <= ref[:, 1, 1]))
        _same_boxes(out[:n], ref[meet], atol=1e-9)


def _random_union(rng, n, spread=2000.0, size=600.0):
    lo = rng.uniform([-spread, -spread, -3.0], [spread, spread, 2.5], size=(n, 3))
    w = rng.uniform([1.0, 1.0, 0.0], [size, size, 0.6], size=(n, 3))
    return np.stack((lo, lo + w), axis=-1)


def test_intersect_and_meets_equal_boxunion_intersect_eq_3_28():
    """eq-3-28: the compiled pairwise intersection gives exactly BoxUnion.intersect's boxes
    in the same (row-major) order, and meets() says whether it is non-empty."""
    rng = np.random.default_rng(13)
    for _ in range(50):
        a = _random_union(rng, rng.integers(1, 12))
        b = _random_union(rng, rng.integers(1, 12))
        ref = BoxUnion(a).intersect(BoxUnion(b)).bounds
        out, n = bk.intersect(a, len(a), b, len(b))
        np.testing.assert_array_equal(out[:n], ref)
        assert bk.meets(a, len(a), b, len(b)) == (len(ref) > 0)


def test_reduce_boxes_is_conservative_and_adds_little_volume_alg_3():
    """alg-3 (the box budget): the reduced union covers the input (sampled points), has at
    most max_boxes boxes, and its exact volume grows by no more than the reported added
    volume; within the budget only contained boxes are dropped (the set is unchanged)."""
    rng = np.random.default_rng(14)
    for n, cap in ((30, 10), (80, 25), (12, 40)):
        b = _random_union(rng, n, spread=800.0, size=500.0)
        before = BoxUnion(b)
        red, added = loc.reduce_boxes(before, cap)
        assert red.n <= cap
        pts = np.vstack([rng.uniform(lo, hi, size=(20, 3)) for lo, hi in
                         zip(before.lower, before.upper)])
        assert red.contains(pts).all()
        grow = red.union_volume() - before.union_volume()
        assert grow <= added * (1 + 1e-9) + 1e-6
        if n <= cap:
            assert added == 0.0 and red.union_volume() == pytest.approx(before.union_volume())


def test_reduce_boxes_drops_contained_boxes_and_duplicates():
    """The budget's first stage: a box inside another and an exact duplicate go, at no cost."""
    outer = [[0, 10], [0, 10], [0, 1]]
    b = np.array([outer, [[2, 3], [2, 3], [0.2, 0.3]], outer, [[20, 30], [0, 5], [0, 1]]],
                 dtype=float)
    red, added = loc.reduce_boxes(BoxUnion(b), 3)
    assert red.n == 2 and added == 0.0
    _same_boxes(red.bounds, b[[0, 3]])


def test_budget_on_a_ring_cover_keeps_the_volume_close_to_the_cover():
    """The budget does not snowball: a pylon-ring cover of a few hundred cells reduced to 60
    boxes grows by a bounded factor (the merge rule adds the least volume first; the
    previous cascade of Algorithm 3 made such covers many times larger)."""
    p = LandmarkPercept("blue", 2200.0, 0.4)
    ring = pc.landmark_boxes(p, SPL_2010, TOL, cell=150.0)
    assert ring.n > 150
    red, added = loc.reduce_boxes(ring, 60)
    ratio = red.union_volume() / ring.union_volume()
    cascade = ring.merge(1.5)                  # Algorithm 3 with (3.41), delta = 1.5
    ratio_cascade = cascade.union_volume() / ring.union_volume()
    assert red.n <= 60 and ratio < 2.0 and ratio < 0.3 * ratio_cascade, (ratio, ratio_cascade)
    assert red.union_volume() - ring.union_volume() <= added * (1 + 1e-9)


def test_components_and_centre_estimate_equal_the_reference_eq_4_2_4():
    """§4.2.4: compiled components and the centre of the largest component equal
    localization.components / estimate_pose (independent numpy label propagation)."""
    rng = np.random.default_rng(15)
    for _ in range(40):
        b = _random_union(rng, rng.integers(1, 25), spread=1500.0, size=900.0)
        b[:, 2] = np.clip(b[:, 2], -math.pi, math.pi)
        u = BoxUnion(b)
        lab = bk.component_labels(b, len(b))
        ref = loc.components(u)
        got = sorted(tuple(np.flatnonzero(lab == k)) for k in np.unique(lab))
        assert got == sorted(tuple(c) for c in ref)
        x, y, a, _ = bk.centre_estimate(b, len(b))
        est = loc.estimate_pose(u)
        assert Pose2D(x, y, a).isclose(est, atol=1e-9)


def test_contains_honours_the_heading_wrap():
    """A belief box ending at -pi contains a pose with heading +pi (and the reverse), as
    ConstraintLocator.contains documents."""
    lc = loc.ConstraintLocator(SPL_2010, initial=BoxUnion.box([0, 0, -math.pi],
                                                              [100, 100, -math.pi + 0.1]))
    assert lc.contains(Pose2D(50.0, 50.0, math.pi))
    assert lc.contains(Pose2D(50.0, 50.0, -math.pi + 0.05))
    assert not lc.contains(Pose2D(50.0, 50.0, 0.0))
    lc.reset(BoxUnion.box([0, 0, math.pi - 0.1], [100, 100, math.pi]))
    assert lc.contains(Pose2D(50.0, 50.0, -math.pi))


# ------------------------------------------------------------------ the whole step


def _reference_step(lc: loc.ConstraintLocator, odo: Pose2D, percepts) -> BoxUnion:
    """One step without budget and switch, from the reference functions."""
    pred = loc.predict(lc.boxes, odo, lc.lam, lc.step_margin(odo), lc.domain)
    cons = [lc.percept_constraint(p) for p in percepts]
    cons = [c for c in cons if not c.is_empty]
    res = loc.consistent_integration(pred, cons, subset="maximal", factor=lc.grow,
                                     margin=lc.grow_margin, domain=lc.domain)
    return res.boxes


def test_constraint_step_equals_the_reference_pipeline_alg_5():
    """alg-5, eq-4-31 .. eq-4-34: on a noisy log, every compiled step gives the same belief
    as predict -> percept_boxes -> consistent_integration of the numpy reference (with a
    budget large enough never to merge)."""
    log = simulator.circle_scenario(np.random.default_rng(3), n_frames=40)
    lc = loc.ConstraintLocator(SPL_2010, max_boxes=100000, chain_cap=100000, idr_threshold=1e9)
    ref = loc.ConstraintLocator(SPL_2010, max_boxes=100000, chain_cap=100000, idr_threshold=1e9)
    for f in log.frames:
        want = _reference_step(ref, f.odometry, f.percepts)
        lc.step(f.odometry, f.percepts)
        # the same set: remove contained boxes from the reference as the kernel does
        want, _ = loc.reduce_boxes(want, 100000)
        _same_boxes(lc.boxes.bounds, want.bounds, atol=1e-9)
        ref.reset(lc.boxes)


def test_point_estimate_stays_inside_the_constraint_and_is_accurate_on_exact_data():
    """§4.4 (beyond the thesis, the best point): on noise-free data the point filter's
    estimate lies inside the constraint in every frame and is within a few mm of the truth,
    closer than the thesis' centre estimate."""
    world = simulator.World(SPL_2010)
    rng = np.random.default_rng(16)
    path = simulator.circle_path((-1200.0, 300.0), 800.0, 120, pan_amplitude=0.6)
    log = simulator.simulate(world, path, simulator.SensorModel.exact(),
                             simulator.OdometryNoise.exact(), rng)
    lc = loc.ConstraintLocator(SPL_2010, estimator="point")
    inside, centre_err = [], []

    def watch(f, l, e):
        inside.append(l.contains(e))
        centre_err.append(math.hypot(l.centre_estimate.x - f.truth.x,
                                     l.centre_estimate.y - f.truth.y))

    run = harness.replay(log, lc, observe=watch)
    assert all(inside)
    assert run.position_errors[30:].mean() < 10.0
    assert run.position_errors[30:].mean() < 0.5 * np.mean(centre_err[30:])


def test_an_odometry_jump_falls_back_to_the_whole_field():
    """§4.2.2/§4.2.3 robustness: an odometry jump of 5 m moves the belief off the carpet; the
    step does not fail but restarts from the whole field and says so (info.recovered), and
    the next frames localize again."""
    log = simulator.circle_scenario(np.random.default_rng(17), n_frames=80)
    lc = loc.ConstraintLocator(SPL_2010, estimator="point")
    for f in log.frames[:40]:
        lc.step(f.odometry, f.percepts)
    lc.step(Pose2D(5000.0, 0.0, 0.0), log.frames[40].percepts)
    assert lc.info.recovered and not lc.boxes.is_empty
    errs = []
    for f in log.frames[41:]:
        e = lc.step(f.odometry, f.percepts)
        assert not lc.info.recovered
        errs.append(math.hypot(e.x - f.truth.x, e.y - f.truth.y))
    assert np.median(errs[-20:]) < 100.0


def test_exact_logs_with_zero_margin_keep_the_truth_eq_4_31():
    """eq-4-31 .. eq-4-34 with exact data: with margin 0, lambda 1 and exact odometry the
    truth is never lost by rounding (the moved boxes are rounded outwards)."""
    world = simulator.World(SPL_2010)
    for seed in (1, 2):
        rng = np.random.default_rng(seed)
        path = simulator.circle_path(rng.uniform([-1500, -800], [1500, 800]), 700.0, 60,
                                     pan_amplitude=0.8)
        log = simulator.simulate(world, path, simulator.SensorModel.exact(),
                                 simulator.OdometryNoise.exact(), rng)
        start = log.frames[0].truth
        lc = loc.ConstraintLocator(SPL_2010, margin=0.0, initial=start)
        run = harness.replay(log, lc)
        assert run.coverage.all(), np.flatnonzero(~run.coverage)


def test_pack_percepts_rows_and_errors():
    """The packed frame the kernels read: one row per percept, colours by index."""
    lp, mp = LinePercept(100.0, 0.3, -10.0, 20.0), LandmarkPercept("yellow", 900.0, -0.2)
    rows = pack_percepts([lp, mp], SPL_2010.colours)
    np.testing.assert_array_equal(rows, [[0, 100.0, lp.beta, -10.0, 20.0],
                                         [1, 900.0, mp.bearing, SPL_2010.colours.index("yellow"),
                                          0]])
    with pytest.raises(ValueError, match=r"percepts\[0\].colour"):
        pack_percepts([LandmarkPercept("green", 900.0, 0.0)], SPL_2010.colours)
    with pytest.raises(ValueError, match=r"percepts\[1\]"):
        pack_percepts([LinePercept(1.0, 0.0, 0.0, 1.0), (1, 2)], SPL_2010.colours)


def test_relative_motion_steps_of_a_log_are_what_the_kernel_moves():
    """A consistency check of the conventions: the kernel moves a point box exactly as
    relative_motion/Pose2D composition (A.4/A.5) do."""
    p, q = Pose2D(1000.0, -300.0, 2.9), Pose2D(1100.0, -250.0, -3.05)
    o = relative_motion(p, q)
    arr = np.array([[[p.x, p.x], [p.y, p.y], [p.alpha, p.alpha]]])
    out, n = bk.predict_boxes(arr, 1, o.x, o.y, o.alpha, np.ones(3), np.zeros(3), DLO, DHI)
    assert bk.contains_pose(out, n, q.x, q.y, q.alpha)
    assert np.all(out[:n, :2, 1] - out[:n, :2, 0] < 1e-9)


@pytest.mark.parametrize("scenario, integration", [("circle", "maximal"), ("kidnap", "greedy"),
                                                   ("kidnap", "maximal")])
def test_point_filter_equals_the_numpy_reference(scenario, integration):
    """§4.4 (beyond the thesis): the compiled point filter (an EKF held inside the
    constraint) and its independent numpy form point_filter_reference give the same state --
    pose and covariance -- in every frame of a run, restarts, kidnapping and projections
    into the belief included."""
    from worldmodel.localization.constraint_locator import point_filter_reference
    from worldmodel.localization.percepts import pack_percepts
    from worldmodel.simulation import simulator

    rng = np.random.default_rng(44)
    log = (simulator.circle_scenario(rng, n_frames=120) if scenario == "circle"
           else simulator.kidnap_scenario(rng))
    lc = loc.ConstraintLocator(SPL_2010, integration=integration, estimator="point")
    restarts = tracked = 0
    for frame in log.frames:
        state = lc._pf.copy()
        lc.step(frame.odometry, frame.percepts)
        info, o = lc.info, frame.odometry
        cx, cy, ca, hull = bk.centre_estimate(lc._b, lc._n)
        want, _ = point_filter_reference(
            state, lc._b[:lc._n], o.x, o.y, o.alpha, pack_percepts(frame.percepts, lc._colours),
            np.array(info.used, dtype=bool), lc._table, lc._landmarks, lc._params,
            info.switched or info.recovered, np.array([cx, cy, ca]), hull)
        np.testing.assert_allclose(lc._pf[1:4], want[1:4], rtol=0, atol=1e-6)
        np.testing.assert_allclose(lc._pf[4:], want[4:], rtol=1e-7, atol=1e-9)
        restarts += state[0] < 0.5 or info.switched or info.recovered
        tracked += state[0] > 0.5
    assert tracked > len(log.frames) // 2 and restarts >= 1
