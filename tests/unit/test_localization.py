"""Tests of :mod:`worldmodel.localization.constraint_locator` -- thesis §4.2 (prediction, Algorithms 4 and 5, IDR,
the estimate) and the locator on simulated logs (§4.3).

The references are independent: moved poses are computed with :class:`Pose2D` composition
(A.2)-(A.5), box membership with plain comparisons, set identities by sampling.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worldmodel.core.field import SPL_2010
from worldmodel.core.geometry import Pose2D, relative_motion
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.constraint_locator import (
    ConstraintLocator, clip_to_domain, components, consistent_integration, enlarge_boxes, enlarge_boxes_printed, estimate_pose, greedy_integration, idr, increase_boundaries, move_boxes, move_boxes_printed, predict, xy_area,
)
from worldmodel.localization.percepts import Tolerances

from ._refs import MEDIUM

DOMAIN = SPL_2010.domain


def _sample_in(box_lo, box_hi, rng, m):
    return rng.uniform(box_lo, box_hi, size=(m, 3))


def _in_union(boxes: BoxUnion, pts: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Membership by plain comparison, headings compared modulo 2 pi."""
    out = np.zeros(len(pts), dtype=bool)
    for lo, hi in zip(boxes.lower, boxes.upper):
        for shift in (-2 * math.pi, 0.0, 2 * math.pi):
            q = pts.copy()
            q[:, 2] = q[:, 2] + shift
            out |= np.all((q >= lo - tol) & (q <= hi + tol), axis=1)
    return out


boxes_st = st.tuples(
    st.floats(-2500, 2500), st.floats(-1500, 1500), st.floats(-3.0, 3.0),
    st.floats(1, 600), st.floats(1, 600), st.floats(0.0, 2.5),
)
odo_st = st.tuples(st.floats(-300, 300), st.floats(-300, 300), st.floats(-0.6, 0.6))


@MEDIUM
@given(boxes_st, odo_st, st.integers(0, 2**32 - 1))
def test_move_boxes_contains_every_moved_pose_eq_4_31_eq_4_32(b, o, seed):
    """eq-4-31, eq-4-32: every pose of C, moved by the odometry (Pose2D composition, A.2-A.5),
    lies in the moved box union (conservative prediction)."""
    x, y, a, wx, wy, wa = b
    lo = np.array([x, y, a - wa / 2])
    hi = np.array([x + wx, y + wy, a + wa / 2])
    boxes = BoxUnion.box(lo, hi)
    odo = Pose2D(*o)
    moved = move_boxes(boxes, odo)
    rng = np.random.default_rng(seed)
    pts = _sample_in(lo, hi, rng, 200)
    pts = np.vstack([pts, lo, hi])
    after = np.array([(Pose2D(*p) @ odo).as_tuple() for p in pts])
    assert _in_union(moved, after).all()
    assert np.all(moved.lower[:, 2] >= -math.pi - 1e-12)
    assert np.all(moved.upper[:, 2] <= math.pi + 1e-12)


def test_move_boxes_is_tight_for_a_pure_heading_interval_eq_4_32():
    """eq-4-32: for a point position and a heading interval the moved x-range is exactly the
    range of r cos(alpha) over the interval (a quarter circle here)."""
    boxes = BoxUnion.box([0.0, 0.0, 0.0], [0.0, 0.0, math.pi / 2])
    moved = move_boxes(boxes, Pose2D(100.0, 0.0, 0.0))
    assert moved.n == 1
    np.testing.assert_allclose(moved.bounds[0, 0], [0.0, 100.0], atol=1e-9)
    np.testing.assert_allclose(moved.bounds[0, 1], [0.0, 100.0], atol=1e-9)


def test_printed_eq_4_32_misses_a_moved_pose():
    """eq-4-32 as printed (move the two corners) is not conservative: a heading interval
    [-pi/2, pi/2] with a forward step of 100 mm -- the pose with heading 0 moves to x = 100,
    but both moved corners have x = 0."""
    boxes = BoxUnion.box([0.0, 0.0, -math.pi / 2], [0.0, 0.0, math.pi / 2])
    odo = Pose2D(100.0, 0.0, 0.0)
    moved_true = (Pose2D(0.0, 0.0, 0.0) @ odo).as_tuple()
    printed = move_boxes_printed(boxes, odo)
    assert not _in_union(printed, np.array([moved_true])).any()
    assert _in_union(move_boxes(boxes, odo), np.array([moved_true])).all()


def test_enlarge_about_centre_vs_printed_origin_scaling_eq_4_33_eq_4_34():
    """eq-4-33, eq-4-34: the corrected enlargement keeps the centre and multiplies the widths;
    the printed [lam a, lam b] also moves a box that is not centred on the origin."""
    b = BoxUnion.box([1000.0, 500.0, 0.1], [1200.0, 700.0, 0.3])
    lam = 1.5
    e = enlarge_boxes(b, lam)
    np.testing.assert_allclose(e.centres, b.centres)
    np.testing.assert_allclose(e.widths, lam * b.widths)
    p = enlarge_boxes_printed(b, lam)
    np.testing.assert_allclose(p.lower[0], [1500.0, 750.0, 0.15])
    assert not np.allclose(p.centres, b.centres)
    # the printed box no longer contains the original one
    assert not np.all((p.lower <= b.lower) & (b.upper <= p.upper))
    assert np.all((e.lower <= b.lower) & (b.upper <= e.upper))


def test_enlarge_full_circle_and_domain_clip():
    b = BoxUnion.box([2900.0, 0.0, -3.0], [3300.0, 100.0, 3.0])
    e = enlarge_boxes(b, 2.0, domain=DOMAIN)
    assert e.upper[:, 0].max() <= DOMAIN[1][0]
    np.testing.assert_allclose([e.lower[:, 2].min(), e.upper[:, 2].max()], [-math.pi, math.pi])


@MEDIUM
@given(boxes_st, odo_st, st.floats(1.0, 2.0), st.integers(0, 2**32 - 1))
def test_prediction_contains_the_moved_true_pose_eq_4_31_to_eq_4_34(b, o, lam, seed):
    """eq-4-31 .. eq-4-34: the prediction (move, then enlarge about the centre) contains every
    moved member of the belief, in particular the moved true pose."""
    x, y, a, wx, wy, wa = b
    lo = np.array([x, y, a - wa / 2])
    hi = np.array([x + wx, y + wy, a + wa / 2])
    rng = np.random.default_rng(seed)
    truth = Pose2D(*_sample_in(lo, hi, rng, 1)[0])
    odo = Pose2D(*o)
    pred = predict(BoxUnion.box(lo, hi), odo, lam=lam, margin=(5.0, 5.0, 0.01))
    assert _in_union(pred, np.array([(truth @ odo).as_tuple()])).all()


def test_greedy_alg_4_skips_an_inconsistent_constraint_and_depends_on_order():
    """alg-4: a constraint that would empty the belief is skipped; the order matters."""
    pred = BoxUnion.box([0, 0, -1], [10, 10, 1])
    a = BoxUnion.box([0, 0, -1], [4, 10, 1])       # left part
    b = BoxUnion.box([6, 0, -1], [10, 10, 1])      # right part, inconsistent with a
    r1, used1 = greedy_integration(pred, [a, b])
    r2, used2 = greedy_integration(pred, [b, a])
    assert used1 == [True, False] and used2 == [True, False]
    assert r1.hull().bounds[0, 0, 1] == 4 and r2.hull().bounds[0, 0, 0] == 6
    assert r1 != r2


def test_alg_5_printed_rejects_everything_for_one_bad_percept_maximal_keeps_the_rest():
    """alg-5: as printed (S = intersection of all), one percept that contradicts the others
    rejects the frame and the boundaries grow; the maximal consistent subset keeps the two
    that agree."""
    pred = BoxUnion.box([0, 0, -1], [10, 10, 1])
    good1 = BoxUnion.box([2, 2, -1], [5, 8, 1])
    good2 = BoxUnion.box([3, 0, -1], [8, 5, 1])
    bad = BoxUnion.box([8, 8, -1], [10, 10, 1])     # meets pred, not good1
    dom = (np.array([-20, -20, -math.pi]), np.array([30, 30, math.pi]))
    printed = consistent_integration(pred, [good1, bad, good2], subset="all", factor=2.0,
                                     domain=dom)
    assert not printed.accepted
    np.testing.assert_allclose(printed.boxes.hull().bounds[0, 0], [-5, 15])
    maximal = consistent_integration(pred, [good1, bad, good2], subset="maximal")
    assert maximal.accepted and maximal.used == (True, False, True)
    np.testing.assert_allclose(maximal.boxes.hull().bounds[0, :2], [[3, 5], [2, 5]])
    assert maximal.consistent == (True, True, True)        # each meets the prediction alone


def test_alg_5_inconsistent_with_prediction_increase_boundaries():
    """alg-5: data that contradict the prediction are rejected; increaseBoundaries grows
    the prediction about its centre (and repeated growth reaches any data)."""
    pred = BoxUnion.box([0, 0, -0.1], [1, 1, 0.1])
    far = BoxUnion.box([50, 50, -0.1], [51, 51, 0.1])
    dom = (np.array([-100, -100, -math.pi]), np.array([100, 100, math.pi]))
    res = consistent_integration(pred, [far], factor=1.5, domain=dom)
    assert not res.accepted and res.n_inconsistent == 1 and res.n_consistent == 0
    np.testing.assert_allclose(res.boxes.centres, pred.centres)
    b = pred
    for k in range(40):
        b = increase_boundaries(b, 1.5, domain=dom)
        if not b.intersect(far).is_empty:
            break
    else:
        pytest.fail("increaseBoundaries never reached the data")


def test_idr_eq_4_35_cases():
    """eq-4-35: IDR = #inconsistent / #consistent; defined also without consistent data."""
    assert idr(1, 4) == 0.25
    assert idr(3, 1) == 3.0
    assert idr(2, 0) == math.inf
    assert idr(0, 0) == 0.0
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="n_inconsistent"):
            idr(bad, 1)


def test_components_and_estimate_of_the_largest_component():
    """§4.2.4: the estimate is the centre of the largest component; touching boxes and the
    heading wrap-around join components."""
    small = BoxUnion.box([0, 0, -0.1], [10, 10, 0.1])
    big1 = BoxUnion.box([100, 100, 3.0], [200, 200, math.pi])
    big2 = BoxUnion.box([150, 150, -math.pi], [300, 250, -3.0])    # joins big1 across pi
    u = BoxUnion.from_boxes([small, big1, big2])
    comps = components(u)
    assert sorted(len(c) for c in comps) == [1, 2]
    est = estimate_pose(u)
    assert est.isclose(Pose2D(200.0, 175.0, math.pi), atol=1e-9)
    with pytest.raises(ValueError, match="empty"):
        estimate_pose(BoxUnion.empty(3))


def test_xy_area_is_union_area():
    u = BoxUnion.from_boxes([BoxUnion.box([0, 0, 0], [2, 2, 1]),
                             BoxUnion.box([1, 1, -1], [3, 3, 0])])
    assert xy_area(u) == pytest.approx(7.0)


def test_clip_to_domain_drops_outside_boxes():
    u = BoxUnion.box([5000, 0, 0], [6000, 10, 0.1])
    assert clip_to_domain(u, DOMAIN).is_empty


def test_bad_input_names_the_argument():
    b = BoxUnion.box([0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="lam"):
        enlarge_boxes(b, 0.5)
    with pytest.raises(ValueError, match="odometry"):
        move_boxes(b, (1, 2, 3))
    with pytest.raises(ValueError, match="boxes"):
        move_boxes(BoxUnion.box([0, 0], [1, 1]), Pose2D(0, 0, 0))
    with pytest.raises(ValueError, match="subset"):
        consistent_integration(b, [], subset="some")
    with pytest.raises(ValueError, match="integration"):
        ConstraintLocator(SPL_2010, integration="best")
    with pytest.raises(ValueError, match="max_boxes"):
        ConstraintLocator(SPL_2010, max_boxes=0)


def test_locator_dead_reckoning_keeps_the_truth_without_percepts():
    """eq-4-31 .. eq-4-34 over many steps: with exact odometry and no percepts, a locator
    started at the true pose keeps it inside the belief."""
    rng = np.random.default_rng(4)
    loc = ConstraintLocator(SPL_2010, Tolerances(), initial=Pose2D(0.0, 0.0, 0.0))
    truth = Pose2D(0.0, 0.0, 0.0)
    for _ in range(50):
        nxt = truth @ Pose2D(rng.uniform(0, 80), rng.uniform(-20, 20), rng.uniform(-0.1, 0.1))
        if not SPL_2010.contains(nxt.x, nxt.y):
            nxt = Pose2D(0.0, 0.0, nxt.alpha)
            loc.reset(nxt)
        loc.step(relative_motion(truth, nxt), [])
        truth = nxt
        assert loc.contains(truth)


# ------------------------------------------------------------------ on simulated logs

from worldmodel.simulation import harness, simulator


def _exact_log(seed: int, n_frames: int = 60, perception=None):
    world = simulator.World(SPL_2010)
    rng = np.random.default_rng(seed)
    centre = rng.uniform([-1500, -800], [1500, 800])
    path = simulator.circle_path(centre, 700.0, n_frames, pan_amplitude=0.8)
    return simulator.simulate(world, path, perception or simulator.SensorModel.exact(),
                              simulator.OdometryNoise.exact(), rng)


@pytest.mark.parametrize("integration", ["greedy", "all", "maximal"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noise_free_logs_keep_the_truth_alg_4_alg_5(integration, seed):
    """alg-4, alg-5 (with eq-4-31 .. eq-4-34): on noise-free logs every percept constraint
    contains the true pose, so greedy and consistent integration -- from the whole field,
    with the box budget -- keep it in every frame."""
    lg = _exact_log(seed)
    lc = ConstraintLocator(SPL_2010, Tolerances(), integration=integration)
    misses = []
    harness.replay(lg, lc, observe=lambda f, l, e: misses.append(not l.contains(f.truth)))
    assert not any(misses)


def test_bounded_noise_keeps_the_truth_maximal_subset():
    """alg-5: with percept noise bounded by the tolerances (uniform within epsilon) the
    truth stays inside the constraint in every frame."""
    per = simulator.SensorModel(noise=simulator.SensorNoise(model="uniform"))
    for seed in (4, 5):
        lg = _exact_log(seed, perception=per)
        lc = ConstraintLocator(SPL_2010, Tolerances())
        misses = []
        harness.replay(lg, lc, observe=lambda f, l, e: misses.append(not l.contains(f.truth)))
        assert not any(misses)


def test_constraint_locator_recovers_from_a_kidnapping_eq_4_35():
    """eq-4-35 and §4.2.3: after the robot is carried to the mirror-image place (where the
    lines look alike), the IDR switch lets the constraint locator recover: its error is below
    500 mm for 10 frames in a row within 30 frames of the kidnapping, on several seeds."""
    for seed in (7, 8, 9):
        lg = simulator.kidnap_scenario(np.random.default_rng(seed))
        k = next(f.index for f in lg.frames if f.kidnapped)
        switched = []
        run = harness.replay(lg, ConstraintLocator(SPL_2010, Tolerances()),
                          observe=lambda f, l, e: switched.append(l.info.switched))
        err = run.position_errors[k:]
        ok = [i for i in range(30) if np.all(err[i:i + 10] < 500.0)]
        assert ok, f"seed {seed}: no recovery within 30 frames"
        assert any(switched[k:k + 30]), f"seed {seed}: the IDR switch never fired"
