"""Tests of :mod:`worldmodel.further.refinement` and the coupled prediction -- chapter 5.4, "the
package learns from Codac" (beyond the thesis).

Properties that can fail: the interval inclusion tests of (4.12)/(4.13) and (4.28)-(4.30)
never claim "inside" for a box holding a violating point nor "outside" for a box holding a
satisfying point (dense point sampling of the exact predicates); the contraction keeps every
satisfying point; the refined result holds the truth and every exact point of the coarse
result, lies inside the coarse level-0 result and shrinks as the width falls; the pull-back
through the odometry holds every true pre-image; the heading-sliced prediction (4.31)-(4.34)
holds every moved pose and lies inside the corrected prediction; bad input is a ValueError
naming the argument.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from worldmodel.localization import constraint_locator as loc
from worldmodel.further import refinement as rf
from worldmodel.further import solver_comparison as sc
from worldmodel.core.geometry import Pose2D
from worldmodel.constraints.intervals import BoxUnion


def _problem(kind: str, seed: int) -> sc.Problem:
    return sc.make_problem(kind, np.random.default_rng(seed))


def _random_boxes(pr: sc.Problem, rng: np.random.Generator, n: int) -> BoxUnion:
    """Boxes about points of the coarse cover (inside, outside and across the border)."""
    cover = sc.package_solve(pr, 0)
    centre = sc._sample_boxes(cover, n, rng)[0]
    centre[:, :2] += rng.normal(0.0, 150.0, (n, 2))
    half = np.exp(np.stack((rng.uniform(math.log(2.0), math.log(250.0), n),
                            rng.uniform(math.log(2.0), math.log(250.0), n),
                            rng.uniform(math.log(0.002), math.log(0.3), n)), axis=-1))
    lo, hi = centre - half, centre + half
    lo[:, 2] = np.maximum(lo[:, 2], -math.pi)
    hi[:, 2] = np.minimum(hi[:, 2], math.pi)
    return BoxUnion(np.stack((lo, hi), axis=-1))


def _points_in(box: np.ndarray, m: int, rng: np.random.Generator) -> np.ndarray:
    pts = box[:, 0] + rng.random((m, 3)) * (box[:, 1] - box[:, 0])
    corners = np.array([[box[0, i], box[1, j], box[2, k]]
                        for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    return np.concatenate((pts, corners), axis=0)


def _check_claims(pr: sc.Problem, boxes: BoxUnion, status: np.ndarray,
                  rng: np.random.Generator, m: int = 300) -> tuple[int, int]:
    """Dense sampling of each box against the exact predicate of the problem's frame."""
    for box, st in zip(boxes.bounds, status):
        if st == rf.UNDECIDED:
            continue
        ok = sc.exact_member(pr, _points_in(box, m, rng))
        if st == rf.INSIDE:
            assert ok.all(), f"box {box.tolist()} claimed inside holds a violating point"
        else:
            assert not ok.any(), f"box {box.tolist()} claimed outside holds a solution"
    return int(np.sum(status == rf.INSIDE)), int(np.sum(status == rf.OUTSIDE))


def test_landmark_box_test_agrees_with_dense_sampling_eq_4_12_eq_4_13():
    """eq-4-12, eq-4-13 (and eq-4-10, eq-4-11): no "inside" box holds a point outside the
    ring or the bearing condition, no "outside" box a point of the constraint; both claims
    are made (the test is not vacuous)."""
    rng = np.random.default_rng(11)
    n_in = n_out = 0
    for seed in range(4):
        pr = _problem("a", 200 + seed)
        boxes = _random_boxes(pr, rng, 120)
        st = rf.landmark_box_test(pr.percepts[0], pr.field, pr.tol, boxes)
        i, o = _check_claims(pr, boxes, st, rng)
        n_in, n_out = n_in + i, n_out + o
    assert n_in > 10 and n_out > 10


def test_landmark_box_test_near_the_wrap_of_the_heading():
    """eq-4-13 modulo 2 pi: boxes whose headings touch +-pi are judged like the others."""
    rng = np.random.default_rng(5)
    n_dec = 0
    for seed in range(30):
        pr = _problem("a", 300 + seed)
        lm = pr.field.landmarks_of_colour(pr.percepts[0].colour)[0]
        b = _random_boxes(pr, rng, 60).bounds.copy()
        # headings that see the landmark near the residual's wrap
        phi = np.arctan2(lm.y - b[:, 1].mean(1), lm.x - b[:, 0].mean(1))
        a = np.mod(phi - pr.percepts[0].bearing + math.pi, 2 * math.pi) - math.pi
        near = np.abs(np.abs(a) - math.pi) < 0.4
        if not near.any():
            continue
        b[near, 2, 0] = np.where(a[near] > 0, a[near] - 0.1, -math.pi)
        b[near, 2, 1] = np.where(a[near] > 0, math.pi, a[near] + 0.1)
        boxes = BoxUnion(b[near])
        st = rf.landmark_box_test(pr.percepts[0], pr.field, pr.tol, boxes)
        i, o = _check_claims(pr, boxes, st, rng)
        n_dec += i + o
    assert n_dec > 0


def test_line_box_test_agrees_with_dense_sampling_eq_4_28_to_4_30():
    """eq-4-28, eq-4-29, eq-4-30 (with eq-4-18, eq-4-21): the same for one line percept, any
    field line and side."""
    rng = np.random.default_rng(12)
    n_in = n_out = 0
    for seed in range(4):
        pr = _problem("b", 210 + seed)
        boxes = _random_boxes(pr, rng, 120)
        # shrink some boxes into line rectangles so that "inside" occurs
        cover = sc.package_solve(pr, 0).bounds
        pick = cover[rng.integers(cover.shape[0], size=40)]
        c = 0.5 * (pick[..., 0] + pick[..., 1])
        h = 0.2 * (pick[..., 1] - pick[..., 0])
        inner = BoxUnion(np.stack((c - h, c + h), axis=-1))
        for bx in (boxes, inner):
            st = rf.line_box_test(pr.percepts[0], pr.field, pr.tol, bx)
            i, o = _check_claims(pr, bx, st, rng)
            n_in, n_out = n_in + i, n_out + o
    assert n_in > 10 and n_out > 10


@pytest.mark.parametrize("kind", ["a", "b"])
def test_contraction_keeps_every_satisfying_point(kind):
    """eq-4-12, eq-4-13 / eq-4-28 .. eq-4-30: every point of a box that satisfies the
    constraint lies in the box's contracted box; dropped boxes hold none."""
    rng = np.random.default_rng(13)
    for seed in range(3):
        pr = _problem(kind, 220 + seed)
        boxes = _random_boxes(pr, rng, 80)
        shrunk = 0
        for box in boxes.bounds:
            one = BoxUnion(box[None])
            out = rf.contract_boxes(pr.percepts[0], pr.field, pr.tol, one)
            pts = _points_in(box, 400, rng)
            ok = sc.exact_member(pr, pts)
            if out.is_empty:
                assert not ok.any()
                continue
            assert out.n == 1
            assert np.all(out.lower[0] >= box[:, 0]) and np.all(out.upper[0] <= box[:, 1])
            assert out.contains(pts[ok]).all()
            shrunk += bool(np.any(out.bounds[0] != box))
        assert shrunk > 0


def _inside_some(small: BoxUnion, big: BoxUnion, tol: float = 0.0) -> np.ndarray:
    a, b = small.bounds[:, None], big.bounds[None]
    return np.any(np.all((a[..., 0] >= b[..., 0] - tol) & (a[..., 1] <= b[..., 1] + tol),
                         axis=-1), axis=1)


@pytest.mark.parametrize("kind", sc.KINDS)
def test_refined_solve_is_sound_and_inside_the_coarse_cover(kind):
    """eq-4-12, eq-4-13 (a), eq-4-28 .. eq-4-30 (b, c), eq-4-31 .. eq-4-34 (d): the refined
    result holds the truth and every exact point sampled densely in the coarse level-0
    result, and each of its boxes lies inside a box of that result."""
    rng = np.random.default_rng(14)
    for seed in range(2):
        pr = _problem(kind, 230 + seed)
        coarse = sc.package_solve(pr, 0)
        ex = sc.exact_samples(pr, coarse, 6000, rng)
        assert len(ex.points) > 0
        for w in (200.0, 100.0):
            out = sc.refined_solve(pr, w)
            assert out.contains(np.array([pr.truth.as_tuple()]))[0]
            assert out.contains(ex.points).all()
            assert _inside_some(out, coarse).all()


@pytest.mark.parametrize("kind", ["a", "c", "d"])
def test_refined_volume_falls_with_the_width(kind):
    """The refinement converges from outside: halving the width gives a smaller summed
    volume and, for one frame (a, c), boxes inside the coarser result's boxes. (For d the
    pulled-back heading slices of a bisected box are not those of its parent, so the boxes
    need not nest.)"""
    for seed in range(2):
        pr = _problem(kind, 240 + seed)
        prev = None
        for w in (400.0, 200.0, 100.0):
            out = sc.refined_solve(pr, w)
            if prev is not None:
                assert out.volume("sum") <= prev.volume("sum") * (1 + 1e-12)
                if kind != "d":
                    assert _inside_some(out, prev, 1e-9).all()
            prev = out
        assert prev.volume("sum") < sc.package_solve(pr, 0).volume("sum")


def test_odometry_box_test_never_drops_a_solution():
    """eq-4-31 .. eq-4-33 read backwards: a box of the second frame claimed "outside" holds
    no point of the exact set (of the grid-of-errors estimate, an inner approximation)."""
    rng = np.random.default_rng(15)
    n_out = 0
    for seed in range(3):
        pr = _problem("d", 250 + seed)
        first = rf.refine_frame(sc._package_frame(pr, pr.previous, 400.0, 1, None),
                                pr.previous, pr.field, pr.tol, 100.0)
        boxes = _random_boxes(pr, rng, 150)
        st = rf.odometry_box_test(boxes, first, pr.previous, pr.odometry,
                                  pr.odometry_bound, pr.field, pr.tol)
        for box, s_ in zip(boxes.bounds, st):
            if s_ == rf.OUTSIDE:
                n_out += 1
                assert not sc.exact_member(pr, _points_in(box, 150, rng)).any()
    assert n_out > 5


@pytest.mark.parametrize("k", [1, 3, 8])
def test_pull_back_holds_every_pre_image(k):
    """eq-4-31/eq-4-32 inverted: for q = p @ o + e with |e| <= bound, p lies in the
    pulled-back boxes of any box holding q; more heading slices lie inside fewer."""
    rng = np.random.default_rng(16)
    o = Pose2D(300.0, -60.0, 0.25)
    bound = np.array([40.0, 30.0, 0.05])
    for _ in range(20):
        c = np.array([rng.uniform(-2000, 2000), rng.uniform(-1500, 1500),
                      rng.uniform(-math.pi, math.pi)])
        h = np.array([rng.uniform(1, 200), rng.uniform(1, 200), rng.uniform(0.001, 0.6)])
        lo, hi = c - h, c + h
        lo[2], hi[2] = max(lo[2], -math.pi), min(hi[2], math.pi)
        box = BoxUnion(np.stack((lo, hi), axis=-1)[None])
        pb = rf.pull_back(box, o, bound, heading_pieces=k)
        q = lo + rng.random((300, 3)) * (hi - lo)
        e = rng.uniform(-bound, bound, (300, 3))
        p = sc._pull_back(q, o, np.zeros(3))
        p[:, :2] -= e[:, :2]
        pa = q[:, 2] - e[:, 2] - o.alpha
        c_, s_ = np.cos(pa), np.sin(pa)
        p[:, 0] = q[:, 0] - e[:, 0] - (c_ * o.x - s_ * o.y)
        p[:, 1] = q[:, 1] - e[:, 1] - (s_ * o.x + c_ * o.y)
        p[:, 2] = np.mod(pa + math.pi, 2 * math.pi) - math.pi
        # p @ o + e is q again
        back = np.stack((p[:, 0] + np.cos(p[:, 2]) * o.x - np.sin(p[:, 2]) * o.y + e[:, 0],
                         p[:, 1] + np.sin(p[:, 2]) * o.x + np.cos(p[:, 2]) * o.y + e[:, 1]),
                        axis=-1)
        assert np.allclose(back, q[:, :2], atol=1e-6)
        assert pb.contains(p).all()
        if k > 1:
            one = rf.pull_back(box, o, bound, heading_pieces=1)
            assert _inside_some(pb, one, 1e-6).all()


@pytest.mark.parametrize("lam", [1.0, 1.3])
def test_coupled_prediction_holds_the_moved_poses_eq_4_31_to_4_34(lam):
    """eq-4-31, eq-4-32, eq-4-33, eq-4-34 with heading slices: every moved pose of a box plus
    an error within the enlargement lies in the sliced prediction; the sliced prediction lies
    inside the corrected prediction (heading_pieces = 1) and its union is smaller."""
    rng = np.random.default_rng(17)
    o = Pose2D(350.0, 40.0, -0.2)
    margin = np.array([40.0, 40.0, 0.05])
    for _ in range(15):
        c = np.array([rng.uniform(-1500, 1500), rng.uniform(-1000, 1000),
                      rng.uniform(-2.5, 2.5)])
        h = np.array([rng.uniform(10, 300), rng.uniform(10, 300), rng.uniform(0.05, 0.6)])
        boxes = BoxUnion(np.stack((c - h, c + h), axis=-1)[None])
        thesis = loc.predict(boxes, o, lam, margin)
        for k in (2, 8):
            sliced = loc.predict(boxes, o, lam, margin, heading_pieces=k)
            assert _inside_some(sliced, thesis).all()
            assert sliced.volume("union") < thesis.volume("union")
            p = (c - h) + rng.random((400, 3)) * 2 * h
            moved = np.stack((p[:, 0] + np.cos(p[:, 2]) * o.x - np.sin(p[:, 2]) * o.y,
                              p[:, 1] + np.sin(p[:, 2]) * o.x + np.cos(p[:, 2]) * o.y,
                              p[:, 2] + o.alpha), axis=-1)
            moved += rng.uniform(-margin, margin, (400, 3))
            moved[:, 2] = np.mod(moved[:, 2] + math.pi, 2 * math.pi) - math.pi
            assert sliced.contains(moved).all()


def test_coupled_prediction_default_is_the_thesis_prediction():
    """eq-4-33: heading_pieces = 1 (the default) gives exactly the thesis' boxes."""
    boxes = BoxUnion.box([-500.0, -400.0, -0.5], [500.0, 400.0, 0.5])
    o = Pose2D(50.0, 5.0, 0.05)
    a = loc.predict(boxes, o, 1.2, 10.0)
    b = loc.predict(boxes, o, 1.2, 10.0, heading_pieces=1)
    assert np.array_equal(a.bounds, b.bounds)


def test_package_solve_with_the_coupled_prediction_is_sound_and_tighter():
    """eq-4-31 .. eq-4-34 (problem d): the package's result with sliced headings holds the
    truth and the exact points and is no larger than with the corrected prediction."""
    rng = np.random.default_rng(18)
    for seed in range(2):
        pr = _problem("d", 260 + seed)
        thesis = sc.package_solve(pr, 1)
        sliced = sc.package_solve(pr, 1, heading_pieces=4)
        ex = sc.exact_samples(pr, thesis, 4000, rng)
        assert sliced.contains(np.array([pr.truth.as_tuple()]))[0]
        assert sliced.contains(ex.points).all()
        pts, _ = sc._sample_boxes(sliced, 4000, rng)
        assert thesis.contains(pts).all()


def test_compare_solvers_with_refined_rows_and_the_plot():
    """The refined solver's rows (solver "refined") are sound and come last in the summary;
    the plot draws the third solver."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pr = _problem("a", 7)
    rows = sc.compare_solvers(pr, np.random.default_rng(1), package_levels=(0,),
                              codac_eps=(), n_samples=2000, refined_widths=(200.0, 100.0))
    assert [r["solver"] for r in rows] == ["package", "refined", "refined"]
    assert all(r["truth"] == 1.0 and r["exact_inside"] == 1.0 for r in rows)
    summ = sc.summarize_study(rows)
    assert [s["solver"] for s in summ] == ["package", "refined", "refined"]
    assert "refined" in sc.format_table(summ)
    fig = sc.plot_summary(summ)
    assert any(ln.get_marker() == "^" and ln.get_linestyle() == ":"
               for ln in fig.axes[0].get_lines())
    plt.close(fig)
    assert rf.ALPHA_SCALE == sc.ALPHA_SCALE


def test_refine_frame_with_the_heading_bisected_is_sound():
    """alpha_scale = ALPHA_SCALE bisects the heading too (Codac's widths): still sound."""
    rng = np.random.default_rng(19)
    pr = _problem("a", 270)
    coarse = sc.package_solve(pr, 0)
    out = rf.refine_frame(coarse, pr.percepts, pr.field, pr.tol, 200.0,
                          alpha_scale=rf.ALPHA_SCALE)
    ex = sc.exact_samples(pr, coarse, 4000, rng)
    assert out.contains(ex.points).all()
    assert np.max((out.upper - out.lower)[:, 2]) * rf.ALPHA_SCALE <= 200.0 + 1e-9 or (
        out.n > coarse.n)


def test_the_box_budget_keeps_an_outer_cover():
    """max_boxes: over the budget the undecided boxes are kept unbisected (still sound)."""
    rng = np.random.default_rng(20)
    pr = _problem("a", 280)
    coarse = sc.package_solve(pr, 0)
    out = rf.refine_frame(coarse, pr.percepts, pr.field, pr.tol, 10.0, max_boxes=200)
    assert out.n <= 200 + 2 * coarse.n
    ex = sc.exact_samples(pr, coarse, 3000, rng)
    assert out.contains(ex.points).all()


_PR = None


def _pr() -> sc.Problem:
    global _PR
    if _PR is None:
        _PR = _problem("d", 0)
    return _PR


@pytest.mark.parametrize("call, name", [
    (lambda: rf.landmark_box_test("x", _pr().field, _pr().tol, BoxUnion.empty(3)), "percept"),
    (lambda: rf.landmark_box_test(_pr().percepts[0], None, _pr().tol, BoxUnion.empty(3)),
     "field"),
    (lambda: rf.landmark_box_test(_pr().percepts[0], _pr().field, 1, BoxUnion.empty(3)),
     "tol"),
    (lambda: rf.line_box_test(_pr().percepts[0], _pr().field, _pr().tol,
                              BoxUnion.empty(3)), "percept"),
    (lambda: rf.percept_box_test(_pr().percepts[0], _pr().field, _pr().tol,
                                 BoxUnion.box([0, 0], [1, 1])), "boxes"),
    (lambda: rf.contract_boxes(3.0, _pr().field, _pr().tol, BoxUnion.empty(3)), "percept"),
    (lambda: rf.refine_frame(BoxUnion.empty(3), _pr().percepts, _pr().field, _pr().tol,
                             0.5), "width"),
    (lambda: rf.refine_frame(BoxUnion.empty(3), "ab", _pr().field, _pr().tol, 100.0),
     "percepts"),
    (lambda: rf.refine_frame(BoxUnion.empty(3), _pr().percepts, _pr().field, _pr().tol,
                             100.0, alpha_scale=-1.0), "alpha_scale"),
    (lambda: rf.refine_frame(BoxUnion.empty(3), _pr().percepts, _pr().field, _pr().tol,
                             100.0, max_boxes=0), "max_boxes"),
    (lambda: rf.pull_back(BoxUnion.empty(3), _pr().odometry, (1.0, 2.0)), "bound"),
    (lambda: rf.pull_back(BoxUnion.empty(3), _pr().odometry, (1.0, 2.0, -1.0)), "bound"),
    (lambda: rf.pull_back(BoxUnion.empty(3), (1, 2, 3), (1.0, 2.0, 0.1)), "odometry"),
    (lambda: rf.pull_back(BoxUnion.empty(3), _pr().odometry, (1.0, 2.0, 0.1),
                          heading_pieces=0), "heading_pieces"),
    (lambda: rf.odometry_box_test(BoxUnion.empty(3), None, _pr().previous, _pr().odometry,
                                  _pr().odometry_bound, _pr().field, _pr().tol), "previous"),
    (lambda: rf.odometry_box_test(BoxUnion.empty(3), BoxUnion.empty(3), [1], _pr().odometry,
                                  _pr().odometry_bound, _pr().field, _pr().tol),
     "previous_percepts"),
    (lambda: rf.refine_odometry(BoxUnion.empty(3), _pr().percepts, BoxUnion.empty(3),
                                _pr().previous, _pr().odometry, _pr().odometry_bound,
                                _pr().field, _pr().tol, 100.0, heading_pieces=2.5),
     "heading_pieces"),
    (lambda: loc.predict(BoxUnion.box([0, 0, 0], [1, 1, 1]), Pose2D(1.0, 0.0, 0.0),
                         heading_pieces=0), "heading_pieces"),
    (lambda: sc.refined_solve(_pr(), 0.5), "width"),
    (lambda: sc.refined_solve("d", 100.0), "problem"),
    (lambda: sc.refined_solve(_pr(), 100.0, heading_pieces=0), "heading_pieces"),
    (lambda: sc.package_solve(_pr(), 0, heading_pieces=-2), "heading_pieces"),
    (lambda: sc.compare_solvers(_pr(), np.random.default_rng(0), package_levels=(),
                                codac_eps=(), refined_widths=(0.5,)), "refined_widths"),
    (lambda: sc.compare_solvers(_pr(), np.random.default_rng(0), package_levels=(),
                                codac_eps=(), refined_widths="ab"), "refined_widths"),
])
def test_bad_inputs_name_the_argument(call, name):
    with pytest.raises(ValueError, match=name):
        call()
