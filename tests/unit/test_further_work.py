"""Tests of :mod:`worldmodel.further.inconsistency` -- chapter 5.3 and 5.2 (beyond the thesis): the
ways of handling inconsistent data compared, and parameters found by differential evolution.

Properties, not numbers: the soft cut (3.30)-(3.33) on the circle, the maximal subset of
alg-5 never rejecting every percept when a consistent subset exists, soundness on
noise-bounded logs without false positives (coverage 100 %), the counts of a run adding up,
the search staying inside its bounds and never ending worse on its training objective than
the start, and every argument checked by name.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from worldmodel.simulation import harness, simulator
from worldmodel.further import inconsistency, tuning
from worldmodel.core.field import SPL_2010
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.constraint_locator import consistent_integration
from worldmodel.localization.percepts import Tolerances


def _bounded_log(seed: int, n_frames: int = 50):
    """A circle walk with percept noise bounded by the tolerances, exact odometry and no
    false positives: every percept's constraint holds the truth."""
    world = simulator.World(SPL_2010)
    rng = np.random.default_rng(seed)
    centre = rng.uniform([-1500, -800], [1500, 800])
    path = simulator.circle_path(centre, 700.0, n_frames, pan_amplitude=0.8)
    per = simulator.SensorModel(noise=simulator.SensorNoise(model="uniform"))
    return simulator.simulate(world, path, per, simulator.OdometryNoise.exact(), rng)


# ------------------------------------------------------------------ the soft cut (§3.4)


def test_soft_cut_circular_matches_the_plain_soft_cut_away_from_pi_eq_3_32():
    """eq-3-32, eq-3-33: away from +-pi the circular soft cut is BoxUnion.soft_cut."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        lo = rng.uniform([-2000, -2000, -1.0], [0, 0, 0.0], size=(3, 3))
        a = BoxUnion(np.stack((lo, lo + rng.uniform(10, 500, (3, 3)) * [1, 1, 0.002]), -1))
        lo = rng.uniform([-2000, -2000, -1.0], [0, 0, 0.0], size=(2, 3))
        b = BoxUnion(np.stack((lo, lo + rng.uniform(10, 500, (2, 3)) * [1, 1, 0.002]), -1))
        lam = float(rng.uniform(0, 1))
        np.testing.assert_allclose(inconsistency.soft_cut_circular(a, b, lam).bounds,
                                   a.soft_cut(b, lam).bounds, atol=1e-9)


def test_soft_cut_circular_interpolates_headings_the_short_way_eq_3_30():
    """eq-3-30: halfway between headings 3.0 and -3.0 lies pi (not 0)."""
    a = BoxUnion.box([0.0, 0.0, 2.9], [10.0, 10.0, 3.0])
    b = BoxUnion.box([100.0, 0.0, -3.0], [110.0, 10.0, -2.9])
    s = inconsistency.soft_cut_circular(a, b, 0.5)
    assert np.all(np.abs(np.abs(s.bounds[:, 2, :]) - math.pi) < 0.2)
    np.testing.assert_allclose(s.hull().bounds[0, 0], [50.0, 60.0])


def test_soft_cut_circular_is_conservative_where_the_sets_meet_eq_3_31():
    """eq-3-31: A n B lies inside d_lambda(A, B)."""
    a = BoxUnion.box([0.0, 0.0, 0.0], [100.0, 100.0, 0.5])
    b = BoxUnion.box([50.0, 20.0, 0.2], [300.0, 80.0, 1.0])
    for lam in (0.0, 0.2, 0.5, 1.0):
        s = inconsistency.soft_cut_circular(a, b, lam)
        cut = a.intersect(b).hull().bounds[0]
        assert np.all(s.hull().bounds[0, :, 0] <= cut[:, 0] + 1e-9)
        assert np.all(s.hull().bounds[0, :, 1] >= cut[:, 1] - 1e-9)


# ------------------------------------------------------------------ §5.3 inconsistencies


def test_maximal_subset_never_rejects_everything_when_a_subset_fits_alg_5():
    """alg-5 (the text's maximal consistent subset): when some percept constraints meet the
    prediction, the frame is accepted and only percepts that fit are used; "all" (as
    printed) rejects the whole frame for one contradicting percept."""
    rng = np.random.default_rng(3)
    for _ in range(30):
        pred = BoxUnion.box([-500, -500, -0.3], [500, 500, 0.3])
        cons = []
        for _ in range(int(rng.integers(2, 6))):
            lo = rng.uniform([-900, -900, -0.5], [700, 700, 0.3])
            cons.append(BoxUnion.box(lo, lo + [300, 300, 0.3]))
        fits = [not pred.intersect(c).is_empty for c in cons]
        r = consistent_integration(pred, cons, subset="maximal")
        if any(fits):
            assert r.accepted and any(r.used)
            assert all(f for f, u in zip(fits, r.used) if u)
        else:
            assert not r.accepted


@pytest.mark.parametrize("method", inconsistency.METHODS)
def test_noise_bounded_log_without_false_positives_keeps_the_truth_alg_5(method):
    """alg-5, eq-4-35, eq-3-31: without false percepts and with noise bounded by the
    tolerances, every method keeps the truth in every frame (coverage 100 %) and rejects no
    true percept except in "all"-style frames it rejected as a whole."""
    for seed in (4, 5):
        row = inconsistency.inconsistency_run(_bounded_log(seed), method)
        assert row["n_false"] == 0
        assert row["coverage"] == 1.0
        if method.startswith("maximal"):
            assert row["true_rejected"] == 0


def test_inconsistency_run_counts_add_up():
    """The counts of a run are those of the log's percepts; the switch fires only with the
    IDR methods (eq-4-35) or when nothing fitted for a whole window."""
    log = inconsistency.inconsistency_log(np.random.default_rng(2), 80)
    n_false = sum(p.false_positive for f in log.frames for p in f.percepts)
    n_all = sum(len(f.percepts) for f in log.frames)
    rows = [inconsistency.inconsistency_run(log, m) for m in inconsistency.METHODS]
    for r in rows:
        assert r["n_false"] == n_false and r["n_true"] == n_all - n_false
        assert 0 <= r["false_rejected"] <= r["n_false"]
        assert 0 <= r["true_rejected"] <= r["n_true"]
        assert 0.0 <= r["coverage"] <= 1.0
        assert r["recovery"] is None or 0 <= r["recovery"] < 40
    summ = inconsistency.summarize_inconsistency(rows)
    assert [s["method"] for s in summ] == list(inconsistency.METHODS)
    for s in summ:
        assert 0.0 <= s["false_rejected"] <= 100.0 and 0.0 <= s["coverage"] <= 100.0


def test_idr_switch_recovers_from_the_mirror_kidnapping_eq_4_35():
    """eq-4-35 (§4.2.3): after the kidnapping to the mirror-image place the maximal subset
    alone keeps the old place (symmetric data stay consistent), the IDR switch recovers."""
    for seed in (7, 8):
        log = inconsistency.inconsistency_log(np.random.default_rng(seed), 160, false_line_rate=0.0)
        with_switch = inconsistency.inconsistency_run(log, "maximal+idr")
        assert with_switch["recovery"] is not None and with_switch["switched"] >= 1


def test_soft_cut_locator_marks_what_it_used():
    """The soft-cut locator reports the percepts its soft cut took as used."""
    log = inconsistency.inconsistency_log(np.random.default_rng(2), 120)
    lc = inconsistency.inconsistency_locator("all+soft-cut")
    seen = []
    harness.replay(log, lc, observe=lambda f, l, e: seen.append(
        (l.info.accepted, l.info.used, len(f.percepts))))
    soft = [u for a, u, n in seen if not a and n > 0]
    assert soft and all(len(u) > 0 and any(u) for u in soft)


def test_recovery_time_checks_every_window_up_to_the_last():
    # the kidnapping experiment of chapter 4.2 (and §5.3): with hold=4 the only window below
    # the bound is the log's last one (frames 8-11) -- the chapter's old copy, which looped
    # over range(len(err) - hold), never checked it and gave None
    err = np.array([0, 0, 900, 900, 100, 100, 100, 900, 100, 100, 100, 100], float)
    assert harness.recovery_time(err, 2, hold=3) == 2
    assert harness.recovery_time(err, 2, hold=4) == 6
    assert harness.recovery_time(err, 2, hold=20) is None


# ------------------------------------------------------------------ §5.2 parameters


@pytest.mark.parametrize("kind", ["constraint", "particle"])
def test_de_result_within_bounds_and_not_worse_than_the_start(kind):
    """The search keeps its bounds, spends the same budget for both kinds
    (popsize * 4 * (maxiter + 1) evaluations) and ends no worse on the training objective
    than the package's defaults (the first member of the population)."""
    rng = np.random.default_rng(11)
    logs = [tuning.parameter_log(rng, 50) for _ in range(2)]
    res = tuning.tune(kind, logs, rng, maxiter=1, popsize=2, skip=10)
    space = res.space
    assert all(lo <= x <= hi for x, lo, hi in zip(res.x, space.lower, space.upper))
    assert res.nfev == 2 * 4 * 2
    assert res.fun <= res.fun0
    assert res.x0 == space.default
    again = tuning.objective(kind, res.x, logs, res.seeds, skip=10)
    assert again == pytest.approx(res.fun)


def test_make_locator_uses_the_parameters():
    lc = tuning.make_locator("constraint", (1.5, 1.1, 20.0, 0.03))
    assert lc.tol == Tolerances().scaled(1.5)
    np.testing.assert_allclose(lc.lam, 1.1)
    np.testing.assert_allclose(lc.margin, (20.0, 20.0, 0.03))
    pf = tuning.make_locator("particle", (8.0, 0.01, 0.2, 2.0), seed=3)
    assert pf.motion.xy == 8.0 and pf.motion.slip_rotation == 0.2
    assert pf.sensor.line_bearing == pytest.approx(0.16)


def test_evaluate_reports_coverage_for_the_constraint_locator_only():
    logs = [tuning.parameter_log(np.random.default_rng(4), 40)]
    c = tuning.evaluate("constraint", tuning.CONSTRAINT_SPACE.default, logs, skip=10)
    p = tuning.evaluate("particle", tuning.PARTICLE_SPACE.default, logs, skip=10)
    assert 0.0 <= c["coverage"] <= 100.0 and math.isnan(p["coverage"])
    assert c["error"] >= 0.0 and p["step_ms"] > 0.0


# ------------------------------------------------------------------ arguments, by name

LOG = tuning.parameter_log(np.random.default_rng(0), 20)
A = BoxUnion.box([0, 0, 0], [1, 1, 0.1])


@pytest.mark.parametrize("call, name", [
    (lambda: inconsistency.soft_cut_circular(BoxUnion.box([0, 0], [1, 1]), A, 0.5), "a"),
    (lambda: inconsistency.soft_cut_circular(A, "x", 0.5), "b"),
    (lambda: inconsistency.soft_cut_circular(A, A, 1.5), "lam"),
    (lambda: inconsistency.soft_cut_circular(A, A, math.nan), "lam"),
    (lambda: inconsistency.SoftCutLocator(SPL_2010, soft_lam=0.0), "soft_lam"),
    (lambda: inconsistency.SoftCutLocator(SPL_2010, soft_lam=2.0), "soft_lam"),
    (lambda: inconsistency.SoftCutLocator(SPL_2010, estimator="point"), "estimator"),
    (lambda: inconsistency.inconsistency_locator("soft"), "method"),
    (lambda: inconsistency.inconsistency_locator("all", field="spl"), "field"),
    (lambda: inconsistency.inconsistency_log(7), "rng"),
    (lambda: inconsistency.inconsistency_log(np.random.default_rng(0), 1), "n_frames"),
    (lambda: inconsistency.inconsistency_log(np.random.default_rng(0), 10, kidnap_frame=10),
     "kidnap_frame"),
    (lambda: inconsistency.inconsistency_log(np.random.default_rng(0), false_line_rate=-1),
     "false_line_rate"),
    (lambda: inconsistency.inconsistency_log(np.random.default_rng(0), noise="laplace"), "noise"),
    (lambda: inconsistency.inconsistency_log(np.random.default_rng(0), target="moon"), "target"),
    (lambda: harness.recovery_time([1.0, math.inf], 0), "position_errors"),
    (lambda: harness.recovery_time([1.0, 2.0], 2), "start"),
    (lambda: harness.recovery_time([1.0, 2.0], 0, bound=0.0), "bound"),
    (lambda: harness.recovery_time([1.0, 2.0], 0, hold=0), "hold"),
    (lambda: inconsistency.inconsistency_run("log", "all"), "log"),
    (lambda: inconsistency.inconsistency_run(LOG, "none"), "method"),
    (lambda: inconsistency.summarize_inconsistency([]), "rows"),
    (lambda: inconsistency.summarize_inconsistency([{"method": "x"}]), "rows"),
    (lambda: tuning.SearchSpace("x", ("a",), (0.0,), (1.0,), (0.5,)), "kind"),
    (lambda: tuning.SearchSpace("constraint", ("a",), (1.0,), (0.0,), (0.5,)), "lower"),
    (lambda: tuning.SearchSpace("constraint", ("a",), (0.0,), (1.0,), (2.0,)), "default"),
    (lambda: tuning.parameter_log(None), "rng"),
    (lambda: tuning.parameter_log(np.random.default_rng(0), 0), "n_frames"),
    (lambda: tuning.parameter_log(np.random.default_rng(0), false_line_rate=math.inf),
     "false_line_rate"),
    (lambda: tuning.make_locator("mcl", (1, 1, 1, 1)), "kind"),
    (lambda: tuning.make_locator("constraint", (9.0, 1.0, 0.0, 0.0)), "x"),
    (lambda: tuning.make_locator("constraint", (1.0, 1.0)), "x"),
    (lambda: tuning.make_locator("particle", (5, 0.005, 0.1, 1.0), seed=-1), "seed"),
    (lambda: tuning.make_locator("particle", (5, 0.005, 0.1, 1.0), n_particles=0),
     "n_particles"),
    (lambda: tuning.evaluate("constraint", (1, 1, 0, 0), []), "logs"),
    (lambda: tuning.evaluate("constraint", (1, 1, 0, 0), [LOG], [1, 2]), "seeds"),
    (lambda: tuning.evaluate("constraint", (1, 1, 0, 0), [LOG], skip=20), "skip"),
    (lambda: tuning.objective("constraint", (1, 1, math.nan, 0), [LOG]), "x"),
    (lambda: tuning.tune("constraint", [LOG], 5), "rng"),
    (lambda: tuning.tune("constraint", [LOG], np.random.default_rng(0), maxiter=-1),
     "maxiter"),
    (lambda: tuning.tune("constraint", [LOG], np.random.default_rng(0), popsize=1),
     "popsize"),
    (lambda: tuning.tune("constraint", [LOG], np.random.default_rng(0), skip=50), "skip"),
    (lambda: tuning.tune("x", [LOG], np.random.default_rng(0)), "kind"),
])
def test_bad_input_names_the_argument(call, name):
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        call()
