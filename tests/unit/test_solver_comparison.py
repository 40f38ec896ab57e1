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


@pytest.mark.parametrize("kind", sc.KINDS)
def test_locator_is_sound_and_covers_the_raw_covers(kind):
    """alg-5 (the constraint locator of chapter 4 with its box budget), eq-4-31 .. eq-4-34
    (the prediction of problem d): the locator's set holds the truth and every exact point,
    and it covers the package's raw covers at the same resolution (the box budget and the
    running-intersection cap only ever add volume)."""
    rng = np.random.default_rng(41)
    for seed in range(3):
        pr = _problem(kind, 200 + seed)
        for level in (0, 1):
            raw = sc.package_solve(pr, level)
            loc = sc.locator_solve(pr, level)
            assert loc.contains(np.array([pr.truth.as_tuple()]))[0]
            ex = sc.exact_samples(pr, raw, 1500, rng)
            assert loc.contains(ex.points).all()
            pts, _ = sc._sample_boxes(raw, 1500, rng)
            assert loc.contains(pts).all()


@pytest.mark.parametrize("kind", sc.SEPARATOR_KINDS)
def test_separator_pavings_are_sound(kind):
    """eq-4-12, eq-4-13 (a), eq-4-28 .. eq-4-30 (b, c): Codac's separators, one paving per
    candidate (split) and one over the union, hold the truth and every exact point."""
    rng = np.random.default_rng(42)
    for seed in range(3):
        pr = _problem(kind, 300 + seed)
        ex = sc.exact_samples(pr, sc.package_solve(pr, 0), 1500, rng)
        assert len(ex.points) > 0
        for split in (True, False):
            out = sc.codac_separator_solve(pr, 400.0, split=split)
            assert out.contains(np.array([pr.truth.as_tuple()]))[0]
            assert out.contains(ex.points).all()
            assert out.lower[:, 2].min() >= -math.pi and out.upper[:, 2].max() <= math.pi


def test_split_and_single_separator_pavings_agree():
    """eq-4-28 .. eq-4-30 (problem b, a line percept and every field line): where both
    formulations finish, each holds every exact point sampled inside the other and both
    give the same exact volume up to sampling; the split pavings are not looser than the
    single one (their volume at most 10 % above it). The union of the split pavings is not
    contained in the single paving box by box -- the pavings bisect different boxes."""
    rng = np.random.default_rng(43)
    for seed in range(3):
        pr = _problem("b", 400 + seed)
        split = sc.codac_separator_solve(pr, 400.0)
        single = sc.codac_separator_solve(pr, 400.0, split=False)
        ex_split = sc.exact_samples(pr, split, 3000, rng)
        ex_single = sc.exact_samples(pr, single, 3000, rng)
        assert single.contains(ex_split.points).all()
        assert split.contains(ex_single.points).all()
        assert ex_split.volume == pytest.approx(ex_single.volume, rel=0.15)
        assert split.volume("sum") <= 1.1 * single.volume("sum")


def test_centred_form_separators_lose_true_poses():
    """eq-4-28 .. eq-4-30: with Codac 2.1.2's centred form the line separators prove true
    poses outside (why codac_separator_solve does not use it by default); the same problem
    without it holds its truth."""
    pr = sc.make_problem("b", np.random.default_rng(5))
    t = np.array([pr.truth.as_tuple()])
    assert not sc.codac_separator_solve(pr, 400.0, centered_form=True).contains(t)[0]
    assert sc.codac_separator_solve(pr, 400.0).contains(t)[0]


def test_compare_solvers_adds_locator_and_separator_rows():
    """alg-5, eq-4-28 .. eq-4-30: the new rows are measured like the others and sound;
    separators are refused for problem d (two frames)."""
    pr = _problem("b", 8)
    rows = sc.compare_solvers(pr, np.random.default_rng(2), package_levels=(0,),
                              codac_eps=(), locator_levels=(0,), separator_eps=(400.0,),
                              separator_union_eps=(400.0,), n_samples=1500)
    assert [r["solver"] for r in rows] == ["package", "locator", "separator", "sep-union"]
    assert all(r["truth"] == 1.0 and r["exact_inside"] == 1.0 for r in rows)
    summ = sc.summarize_study(rows)
    assert [s["solver"] for s in summ] == ["package", "locator", "separator", "sep-union"]
    with pytest.raises(ValueError, match="separator_eps"):
        sc.compare_solvers(_problem("d", 0), np.random.default_rng(0), package_levels=(),
                           codac_eps=(), separator_eps=(400.0,))
    with pytest.raises(ValueError, match="problem"):
        sc.codac_separator_solve(_problem("d", 0), 400.0)


def test_verdicts_are_computed_from_the_numbers():
    """Codac's finest paving against the package's finest cells: the word follows the
    volume ratios (5 % rule), whatever the widths."""
    line = {"n": 1, "truth_pct": 100.0, "exact_inside_pct": 100.0, "components": 1.0,
            "components_exact": 1.0, "boxes": 1.0}
    summ = [dict(line, kind="d", solver="package", resolution=50.0, volume_ratio=1.29,
                 time_ms=3000.0),
            dict(line, kind="d", solver="package", resolution=100.0, volume_ratio=1.6,
                 time_ms=50.0),
            dict(line, kind="d", solver="codac", resolution=200.0, volume_ratio=1.15,
                 time_ms=500.0),
            dict(line, kind="a", solver="package", resolution=50.0, volume_ratio=1.18,
                 time_ms=1.0),
            dict(line, kind="a", solver="codac", resolution=100.0, volume_ratio=1.20,
                 time_ms=700.0)]
    fv = {f["kind"]: f for f in sc.finest_verdicts(summ)}
    assert fv["d"]["tighter"] == "codac" and fv["d"]["against_resolution"] == 50.0
    assert fv["a"]["tighter"] == "neither"
    text = sc.verdicts(summ)
    assert any("(d) finest: codac at 200 (1.15) is tighter than" in t for t in text)
