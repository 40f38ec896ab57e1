"""Tests of :mod:`worldmodel.further.solver_comparison` -- chapter 5.4 (beyond the thesis): the
package's box covers of the percept constraints (4.12), (4.13), (4.28)-(4.30) and the
prediction (4.31)-(4.34) against Codac's contractors and pavings on identical problems.

Properties, not numbers: soundness (the truth lies in both results), the exact-set estimate
lies inside both outer approximations, the two results overlap, and the inputs are checked.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from worldmodel.further import solver_comparison as sc
from worldmodel.constraints.intervals import BoxUnion

# not pytest.importorskip("codac"): a bare import of codac switches the whole test process to
# upward rounding; the package's guarded import does not (test at the end)
try:
    sc._codac()
except ImportError:  # pragma: no cover - codac is a pinned requirement
    pytest.skip("codac is not installed", allow_module_level=True)


def _problem(kind: str, seed: int) -> sc.Problem:
    return sc.make_problem(kind, np.random.default_rng(seed))


@pytest.mark.parametrize("kind", sc.KINDS)
def test_truth_satisfies_the_exact_constraints(kind):
    """eq-4-12, eq-4-13, eq-4-28, eq-4-29, eq-4-30: the random problems put the truth inside
    the noise bounds (the exact predicates hold for it)."""
    for seed in range(5):
        pr = _problem(kind, seed)
        assert sc.exact_member(pr, np.array([pr.truth.as_tuple()]))[0]


@pytest.mark.parametrize("kind", sc.KINDS)
def test_both_solvers_are_sound_and_contain_the_exact_set(kind):
    """eq-4-12, eq-4-13 (problem a), eq-4-28 .. eq-4-30 (b, c), eq-4-31 .. eq-4-34 and alg-5's
    prediction (d): the truth lies in the package's and in Codac's result; every sampled
    point of the exact set lies in both outer approximations; the results overlap."""
    rng = np.random.default_rng(40)
    for seed in range(3):
        pr = _problem(kind, 100 + seed)
        pkg = sc.package_solve(pr, 0)
        cod = sc.codac_solve(pr, 400.0)
        t = np.array([pr.truth.as_tuple()])
        assert pkg.contains(t)[0] and cod.contains(t)[0]
        for outer in (pkg, cod):
            ex = sc.exact_samples(pr, outer, 1500, rng)
            assert len(ex.points) > 0 and ex.volume > 0
            assert pkg.contains(ex.points).all()
            assert cod.contains(ex.points).all()
        assert not pkg.intersect(cod).is_empty


def test_compare_solvers_rows():
    """alg-2 (propagation to a fixpoint, here by two solvers): every row contains the truth,
    holds every exact point, and its volume is at least the exact volume up to sampling;
    the components that hold exact points are at most all components."""
    pr = _problem("a", 7)
    rows = sc.compare_solvers(pr, np.random.default_rng(1), package_levels=(0, 1),
                              codac_eps=(400.0,), n_samples=2000)
    assert [r["solver"] for r in rows] == ["package", "package", "codac"]
    for r in rows:
        assert r["truth"] == 1.0 and r["exact_inside"] == 1.0
        assert r["volume_ratio"] > 0.9
        assert 1 <= r["components_exact"] <= r["components"]
        assert r["time_ms"] > 0
    summ = sc.summarize_study(rows)
    assert len(summ) == 3 and all(s["truth_pct"] == 100.0 for s in summ)
    text = sc.format_table(summ)
    assert "package" in text and "codac" in text


def test_finer_package_cover_is_not_looser():
    """eq-4-12, eq-4-13: a finer landmark cell gives a cover of smaller volume that still
    contains the truth (the ring-and-cone cover converges from outside)."""
    pr = _problem("a", 3)
    vols = [sc.package_solve(pr, lv).volume("sum") for lv in (0, 1, 2)]
    assert vols[0] >= vols[1] >= vols[2] > 0


def test_exact_member_rejects_poses_far_away():
    """eq-4-12: a pose 1 m beyond the ring is outside the exact set."""
    pr = _problem("a", 2)
    lm = pr.field.landmarks_of_colour(pr.percepts[0].colour)[0]
    d = pr.percepts[0].distance + pr.tol.landmark_distance(pr.percepts[0].distance) + 1000
    far = np.array([[lm.x + d, lm.y, 0.0]])
    assert not sc.exact_member(pr, far)[0]


@pytest.mark.parametrize("call, name", [
    (lambda: sc.make_problem("e", np.random.default_rng(0)), "kind"),
    (lambda: sc.make_problem("a", 3), "rng"),
    (lambda: sc.make_problem("a", np.random.default_rng(0), max_tries=0), "max_tries"),
    (lambda: sc.package_solve(_problem("a", 0), 9), "level"),
    (lambda: sc.codac_solve(_problem("a", 0), 0.5), "eps"),
    (lambda: sc.codac_solve("a", 100.0), "problem"),
    (lambda: sc.exact_member(_problem("a", 0), [[1.0, 2.0]]), "poses"),
    (lambda: sc.exact_samples(_problem("a", 0), BoxUnion.box([0, 0], [1, 1]), 10,
                              np.random.default_rng(0)), "outer"),
    (lambda: sc.compare_solvers(_problem("a", 0), np.random.default_rng(0),
                                package_levels=(), codac_eps=()), "package_levels"),
    (lambda: sc.summarize_study([]), "rows"),
    (lambda: sc.study(["a"], 0, np.random.default_rng(0)), "n_truths"),
])
def test_bad_inputs_name_the_argument(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_codac_result_headings_stay_in_range():
    pr = _problem("b", 4)
    cod = sc.codac_solve(pr, 400.0)
    assert cod.n > 0
    assert cod.lower[:, 2].min() >= -math.pi and cod.upper[:, 2].max() <= math.pi


def test_codac_leaves_the_rounding_mode_as_it_found_it():
    """Codac's interval library rounds upward and sets the FPU so when imported; the package
    keeps that inside codac_solve, so the rest of the process still rounds to nearest (an
    upward-rounding process made an unrelated overflow check pass silently)."""
    import ctypes
    import ctypes.util

    libm = ctypes.CDLL(ctypes.util.find_library("m"))
    before = libm.fegetround()
    pr = sc.make_problem("a", np.random.default_rng(3))
    sc.codac_solve(pr, 400.0)
    assert libm.fegetround() == before
    # round to nearest: 1 + 2**-53 is 1 (upward rounding would give the next float)
    one = np.float64(1.0) + np.float64(2.0**-53)
    assert one == 1.0
