"""Tests of worldmodel.constraints: constraints as sets (§3.1), the measures IK and Amb (§3.2),
propagation -- BSCP, local consistency, conservativeness, the non-convergence example (§3.3) --
and minimal conservative intervals with MCI (§3.4).

The references are computed independently of the code under test: distances and memberships by
the textbook formulas typed in below, sets by dense sampling (grids, polar grids, dense boundary
curves), minima by brute-force grids, point-set distances with scipy.spatial.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree
from scipy.spatial.distance import directed_hausdorff, pdist

from worldmodel import constraints as cs
from worldmodel.constraints.intervals import BoxUnion

#: cheap analytic properties
MANY = settings(max_examples=1000, deadline=None, database=None)
#: properties with dense reference samples
SOME = settings(max_examples=100, deadline=None, database=None)
#: properties that run the IK optimiser several times per example
FEW = settings(max_examples=20, deadline=None, database=None)

# =========================================================================== references


def ref_disc_dist(p, c, r):
    return np.maximum(np.sqrt((p[:, 0] - c[0]) ** 2 + (p[:, 1] - c[1]) ** 2) - r, 0.0)


def ref_ring_in(p, c, r_in, r_out):
    rho = np.hypot(p[:, 0] - c[0], p[:, 1] - c[1])          # no underflow for tiny offsets
    return (rho >= r_in) & (rho <= r_out)


def ref_box_dist(p, lo, hi):
    out = np.zeros(len(p))
    for j in range(p.shape[1]):
        g = np.where(p[:, j] < lo[j], lo[j] - p[:, j], np.where(p[:, j] > hi[j], p[:, j] - hi[j], 0))
        out += g * g
    return np.sqrt(out)


def ref_box_in(p, lo, hi):
    return np.all((p >= lo) & (p <= hi), axis=1)


def grid_in(lo, hi, n):
    axes = [np.linspace(a, b, n) for a, b in zip(lo, hi)]
    return np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=-1)


def nearest(points, samples):
    return cKDTree(samples).query(points)[0]


def disc_samples(c, r, n_r=24, n_t=720):
    rr = np.linspace(0, r, n_r)[:, None]
    t = np.linspace(0, 2 * np.pi, n_t, endpoint=False)[None, :]
    pts = np.stack(((c[0] + rr * np.cos(t)).ravel(), (c[1] + rr * np.sin(t)).ravel()), -1)
    cover = math.hypot(r / (n_r - 1) / 2, r * np.pi / n_t) * 1.01      # radial and arc half-gaps
    return pts, cover


def ring_samples(c, r_in, r_out, n_r=16, n_t=720):
    rr = np.linspace(r_in, r_out, n_r)[:, None]
    t = np.linspace(0, 2 * np.pi, n_t, endpoint=False)[None, :]
    pts = np.stack(((c[0] + rr * np.cos(t)).ravel(), (c[1] + rr * np.sin(t)).ravel()), -1)
    cover = math.hypot((r_out - r_in) / (n_r - 1) / 2, r_out * np.pi / n_t) * 1.01
    return pts, cover


def dense_in_box(lo, hi, member, curves=(), n=140):
    """Sample of ``D ∩ C`` for a 2-D box D = [lo, hi]: grid nodes plus boundary curves, kept where
    the reference membership holds; also returns the sampling gap."""
    g = grid_in(lo, hi, n)
    parts = [g[member(g)]]
    t = np.linspace(0, 1, 2000)[:, None]
    corners = [(lo, [hi[0], lo[1]]), ([hi[0], lo[1]], hi), (hi, [lo[0], hi[1]]), ([lo[0], hi[1]], lo)]
    for a, b in corners:
        e = np.asarray(a) + t * (np.asarray(b) - np.asarray(a))
        e = e[ref_box_in(e, lo, hi)]                      # rounding can leave the box
        parts.append(e[member(e)])
    for cpts in curves:
        cpts = cpts[ref_box_in(cpts, lo, hi)]
        parts.append(cpts[member(cpts)])
    gap = float(np.max(np.asarray(hi) - np.asarray(lo))) / (n - 1) * 1.5
    return np.concatenate(parts), gap


def circle(c, r, n=20000):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.stack((c[0] + r * np.cos(t), c[1] + r * np.sin(t)), -1)


# =========================================================================== strategies

coord = st.floats(-4.0, 4.0, allow_nan=False, allow_infinity=False)
centres = st.tuples(coord, coord).map(np.array)
radii = st.floats(0.1, 3.0)
pts2 = st.lists(st.tuples(st.floats(-8, 8), st.floats(-8, 8)), min_size=1, max_size=6).map(np.array)


@st.composite
def boxes2(draw, lo=-4.0, hi=4.0, wmin=0.0, wmax=4.0):
    a = np.array([draw(st.floats(lo, hi)), draw(st.floats(lo, hi))])
    w = np.array([draw(st.floats(wmin, wmax)), draw(st.floats(wmin, wmax))])
    return a, a + w


@st.composite
def rings(draw):
    c = draw(centres)
    r_in = draw(st.floats(0.0, 2.5))
    r_out = r_in + draw(st.floats(0.0, 1.5))
    return c, r_in, r_out


# =========================================================================== §3.1


def test_universe_and_unbound_variables_eq_3_1_eq_3_2():
    """eq-3-1, eq-3-2: constraints are defined over all variables of U = Dom(v1) x ... x Dom(vk);
    a constraint on v1 only leaves the other domains untouched under propagation."""
    U = BoxUnion.universe([-np.inf, 0.0, -5.0], [np.inf, 2.0, 5.0])
    c = cs.HalfPlaneConstraint([1.0, 0.0, 0.0], 3.0)               # v1 <= 3, v2, v3 free
    r = c.propagate_box(U)
    assert r.n == 1
    assert r.lower[0, 0] == -np.inf and r.upper[0, 0] == pytest.approx(3.0, abs=1e-13)
    assert np.array_equal(r.bounds[0, 1:], U.bounds[0, 1:])
    assert c.k == 3 and c.contains(np.array([2.9, 100.0, -100.0])) and not c.contains([3.1, 0, 0])


@MANY
@given(c=centres, r=radii, p=pts2)
def test_solution_iff_member_def_3_1_1(c, r, p):
    """def-3-1-1: beta is a solution of C iff beta ∈ C; for closed sets d(p, C) = 0 iff p ∈ C."""
    disc = cs.DiscConstraint(c, r)
    inside = disc.contains(p)
    np.testing.assert_array_equal(inside, np.hypot(*(p - c).T) <= r)
    np.testing.assert_array_equal(inside, disc.distance(p) == 0)
    box = cs.BoxConstraint(c - r, c + r / 2)
    np.testing.assert_array_equal(box.contains(p), ref_box_in(p, c - r, c + r / 2))
    np.testing.assert_array_equal(box.contains(p), box.distance(p) == 0)


def test_inconsistent_net_def_3_1_2():
    """def-3-1-2 (3.): two disjoint boxes form an inconsistent net: no solution, MCI empties, IK > 0."""
    net = cs.ConstraintNet([cs.BoxConstraint([0, 0], [1, 1]), cs.BoxConstraint([2, 0], [3, 1])])
    g = grid_in([-1, -1], [4, 2], 201)
    assert not net.contains(g).any()
    assert cs.mci(net, BoxUnion.box([-1, -1], [4, 2])).box.is_empty
    ik = cs.inconsistency(net, rng=np.random.default_rng(1))
    assert abs(ik.value - 1.0) < 1e-9
    assert not cs.is_consistent(net, rng=np.random.default_rng(0))


# =========================================================================== distances (3.3)-(3.8)


@MANY
@given(p=pts2, q=pts2)
def test_point_metric_and_point_set_hausdorff_eq_3_3_eq_3_6_eq_3_7(p, q):
    """eq-3-3, eq-3-7: d(p, q) = d({p}, {q}) = d~(p, q) is the Euclidean metric (symmetric, zero
    iff equal, triangle inequality). eq-3-6: for finite point sets the Hausdorff distance is exact
    (scipy's directed_hausdorff), symmetric and zero iff the sets are equal."""
    a, b, c = p[0], q[0], (p[-1] + q[-1]) / 2
    dab = cs.PointConstraint(b).distance(a)
    assert dab == pytest.approx(math.dist(a, b), rel=1e-12, abs=1e-15)
    assert dab == cs.PointConstraint(a).distance(b)
    assert cs.set_distance(cs.PointConstraint(a), cs.PointConstraint(b)) == pytest.approx(dab)
    assert (dab == 0) == bool(np.all(a == b))
    dac, dcb = cs.PointConstraint(c).distance(a), cs.PointConstraint(b).distance(c)
    assert dab <= dac + dcb + 1e-12
    ref = max(directed_hausdorff(p, q)[0], directed_hausdorff(q, p)[0])
    assert cs.hausdorff(p, q) == pytest.approx(ref, abs=1e-12)
    assert cs.hausdorff(p, q) == cs.hausdorff(q, p)
    assert cs.hausdorff(p, p[::-1]) == 0
    same = {tuple(x) for x in p} == {tuple(x) for x in q}
    assert (cs.hausdorff(p, q) == 0) == same


@SOME
@given(c=centres, r=radii, p=pts2)
def test_disc_distance_vs_brute_force_eq_3_5_eq_3_8(c, r, p):
    """eq-3-5, eq-3-8: d(p, C) = inf_c d~(p, c) -- exact value <= the minimum over a dense sample
    of the disc and within the sample's covering radius of it; equals d({p}, C)."""
    s, cover = disc_samples(c, r)
    d = cs.DiscConstraint(c, r).distance(p)
    brute = nearest(p, s)
    assert np.all(d <= brute + 1e-9) and np.all(d >= brute - cover - 1e-12)
    np.testing.assert_allclose(d, ref_disc_dist(p, c, r), atol=1e-12)
    assert cs.set_distance(cs.PointConstraint(p[0]), cs.DiscConstraint(c, r)) == pytest.approx(d[0])


@SOME
@given(rg=rings(), p=pts2)
def test_ring_distance_vs_brute_force_eq_3_5_eq_3_8(rg, p):
    """eq-3-5, eq-3-8: ring distance against a dense polar sample of the annulus."""
    c, r_in, r_out = rg
    s, cover = ring_samples(c, r_in, r_out)
    d = cs.RingConstraint(c, r_in, r_out).distance(p)
    brute = nearest(p, s)
    assert np.all(d <= brute + 1e-9) and np.all(d >= brute - cover - 1e-12)


@SOME
@given(b=boxes2(), b2=boxes2(), p=pts2)
def test_box_and_union_distance_vs_brute_force_eq_3_5(b, b2, p):
    """eq-3-5: distance to a box and to a union of boxes against dense grids of the boxes."""
    s = np.concatenate([grid_in(*b, 60), grid_in(*b2, 60)])
    cover = max(np.max(b[1] - b[0]), np.max(b2[1] - b2[0])) / 59 * math.sqrt(2) / 2 * 1.01
    u = cs.UnionConstraint(BoxUnion.from_boxes([b, b2]))
    d = u.distance(p)
    brute = nearest(p, s)
    assert np.all(d <= brute + 1e-9) and np.all(d >= brute - cover - 1e-12)
    np.testing.assert_allclose(d, np.minimum(ref_box_dist(p, *b), ref_box_dist(p, *b2)), atol=1e-12)


@SOME
@given(a=centres, b=centres, p=pts2)
def test_segment_distance_vs_brute_force_eq_3_5(a, b, p):
    """eq-3-5: distance to a segment against 20 000 points along it."""
    t = np.linspace(0, 1, 10001)[:, None]
    s = a + t * (b - a)
    cover = np.linalg.norm(b - a) / 10000
    d = cs.SegmentConstraint(a, b).distance(p)
    brute = nearest(p, s)
    assert np.all(d <= brute + 1e-9) and np.all(d >= brute - cover - 1e-12)


@SOME
@given(ang=st.floats(0, 2 * np.pi), c=st.floats(-6, 6), p=pts2)
def test_halfplane_distance_vs_brute_force_eq_3_5(ang, c, p):
    """eq-3-5: half-plane distance against a dense sample of the half-plane near the points
    (a grid of the window [-9, 9]^2 plus its boundary line, sampled every 0.001)."""
    n = np.array([math.cos(ang), math.sin(ang)])
    g = grid_in([-9, -9], [9, 9], 101)
    v_ = np.array([-n[1], n[0]])
    line = n * c + np.linspace(-16, 16, 16001)[:, None] * v_
    s = np.concatenate([g[g @ n <= c], line])
    d = cs.HalfPlaneConstraint(n, c).distance(p)
    brute = nearest(p, s)
    assert np.all(d <= brute + 1e-9) and np.all(d >= brute - 18 / 100 * math.sqrt(2) / 2 - 1e-12)


@SOME
@given(m=st.floats(0.2, 5.0), p=pts2)
def test_bounded_line_distance_vs_brute_force_eq_3_5(m, p):
    """eq-3-5: a line through the origin cut to U = [0, 1]^2 (as in (3.21)/(3.22)) -- its exact
    projection distance against dense samples of the segment {y = x / m} ∩ U."""
    c = cs.HyperplaneConstraint([1.0, -m], 0.0, bounds=[(0, 1), (0, 1)])
    x = np.linspace(0, 1, 20001)
    seg = np.stack((x, x / m), -1)
    seg = seg[seg[:, 1] <= 1]
    cover = 1 / 20000 * math.hypot(1, 1 / m)
    d = c.distance(p)
    brute = nearest(p, seg)
    assert np.all(d <= brute + 1e-9) and np.all(d >= brute - cover - 1e-12)


def test_set_constraint_is_approximate_but_close():
    """eq-3-5, eq-3-8: the generic SetConstraint (a predicate on a grid) is numeric: its distance
    overestimates the exact disc distance by at most h sqrt(2), its contains is the predicate."""
    c, r, h = np.array([0.3, -0.2]), 1.1, 0.01
    sc = cs.SetConstraint(lambda q: np.hypot(*(q - c).T) <= r, [(-2, 2), (-2, 2)], h)
    p = np.random.default_rng(3).uniform(-2, 2, (4000, 2))
    np.testing.assert_array_equal(sc.contains(p), np.hypot(*(p - c).T) <= r)
    exact = ref_disc_dist(p, c, r)
    err = sc.distance(p) - exact
    assert np.all(err >= -1e-12) and np.max(err) <= h * math.sqrt(2)
    res = sc.propagate_box(BoxUnion.box([0, 0], [2, 2]))
    ex = cs.DiscConstraint(c, r).propagate_box(BoxUnion.box([0, 0], [2, 2]))
    assert np.max(np.abs(res.bounds - ex.bounds)) <= h


# =========================================================================== set distance, Hausdorff


@MANY
@given(c1=centres, r1=radii, c2=centres, r2=radii)
def test_set_distance_and_hausdorff_discs_exact_eq_3_4_eq_3_5_eq_3_6(c1, r1, c2, r2):
    """eq-3-4, eq-3-5: inf-inf distance of two discs = max(0, |c1 - c2| - r1 - r2) (fig. 3.2);
    eq-3-6: their Hausdorff distance |c1 - c2| + |r1 - r2|, symmetric, >= the inf-inf distance."""
    A, B = cs.DiscConstraint(c1, r1), cs.DiscConstraint(c2, r2)
    d = cs.set_distance(A, B)
    assert d == pytest.approx(max(0.0, math.dist(c1, c2) - r1 - r2), abs=1e-12)
    ref_h = math.dist(c1, c2) + abs(r1 - r2)                  # (3.6) for discs
    assert cs.hausdorff(A, B) == pytest.approx(ref_h, abs=1e-12) == cs.hausdorff(B, A)
    assert d <= cs.hausdorff(A, B) + 1e-12


@MANY
@given(b1=boxes2(), b2=boxes2())
def test_set_distance_boxes_exact_and_box_union_ambiguity_eq_3_5_eq_3_14(b1, b2):
    """eq-3-5: inf-inf distance of two boxes = Euclidean norm of the per-axis gaps; eq-3-14: Amb of
    their union = its diameter = the largest corner distance (scipy pdist); Amb(∅) = -1."""
    gap = np.maximum(np.maximum(b2[0] - b1[1], b1[0] - b2[1]), 0)
    d = cs.set_distance(cs.BoxConstraint(*b1), cs.BoxConstraint(*b2))
    assert d == pytest.approx(float(np.linalg.norm(gap)), abs=1e-12)
    u = BoxUnion.from_boxes([b1, b2])                          # eq-3-14 on a union of boxes
    corners = np.array([[x, y] for lo, hi in (b1, b2) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    assert cs.ambiguity(u) == pytest.approx(pdist(corners).max(), rel=1e-12, abs=1e-12)
    assert cs.ambiguity(BoxUnion.empty(2)) == -1


@SOME
@given(r1=rings(), r2=rings(), a=centres, b=centres, bx=boxes2())
def test_set_distance_exact_against_numeric_eq_3_5(r1, r2, a, b, bx):
    """eq-3-5: the closed forms (rings, segment-segment, segment-box by sampling) agree with the
    numeric path, which is an upper bound within its sampling gap."""
    R1, R2 = cs.RingConstraint(*r1), cs.RingConstraint(*r2)
    ex = cs.set_distance(R1, R2)
    num = cs.set_distance(R1, R2, method="numeric", spacing=0.04)
    assert ex <= num + 1e-12 and num <= ex + 0.04 * math.sqrt(2)
    s1 = cs.SegmentConstraint(a, b)
    s2 = cs.SegmentConstraint(bx[0], bx[1])
    t = np.linspace(0, 1, 1501)[:, None]
    brute = nearest(a + t * (b - a), bx[0] + t * (bx[1] - bx[0])).min()
    ex = cs.set_distance(s1, s2)
    assert ex <= brute + 1e-9 and ex >= brute - 0.01


def test_set_distance_no_triangle_inequality_eq_3_5():
    """eq-3-5: d is no metric -- A∩B ≠ ∅, B∩C ≠ ∅, A∩C = ∅ gives d(A,B) + d(B,C) = 0 < d(A,C)."""
    A, B, C = (cs.DiscConstraint((x, 0.0), 1.0) for x in (0.0, 1.5, 3.0))
    assert cs.set_distance(A, B) == 0 and cs.set_distance(B, C) == 0
    assert cs.set_distance(A, C) == pytest.approx(1.0)
    assert cs.hausdorff(A, B) + cs.hausdorff(B, C) >= cs.hausdorff(A, C)      # d_H is a metric


@SOME
@given(c1=centres, r1=radii, c2=centres, r2=radii)
def test_hausdorff_discs_exact_symmetric_numeric_eq_3_6(c1, r1, c2, r2):
    """eq-3-6: Hausdorff distance of discs |c1 - c2| + |r1 - r2|; symmetric; the numeric path (sup
    over samples, exact inner inf) is a lower bound within the sample spacing; zero iff equal."""
    A, B = cs.DiscConstraint(c1, r1), cs.DiscConstraint(c2, r2)
    ref = math.dist(c1, c2) + abs(r1 - r2)
    assert cs.hausdorff(A, B) == pytest.approx(ref, abs=1e-12) == cs.hausdorff(B, A)
    num_ab = cs.hausdorff(A, B, method="numeric", spacing=0.05)
    num_ba = cs.hausdorff(B, A, method="numeric", spacing=0.05)
    assert num_ab == num_ba
    assert ref - 0.05 <= num_ab <= ref + 1e-9
    assert cs.hausdorff(A, A, method="numeric", spacing=0.05) <= 1e-12
    assert (ref > 0) == (cs.hausdorff(A, B) > 0)


@SOME
@given(b1=boxes2(wmin=0.1), b2=boxes2(wmin=0.1))
def test_hausdorff_boxes_exact_vs_numeric_eq_3_6(b1, b2):
    """eq-3-6: box-box Hausdorff (per-axis excess) equals the numeric value within the spacing."""
    A, B = cs.BoxConstraint(*b1), cs.BoxConstraint(*b2)
    ex = cs.hausdorff(A, B)
    num = cs.hausdorff(A, B, method="numeric", spacing=0.05)
    assert num <= ex + 1e-9 and num >= ex - 0.05
    assert ex == cs.hausdorff(B, A)


# =========================================================================== §3.2.1 nets, IK


@st.composite
def disc_box_nets(draw, n_min=2, n_max=4, halfplanes=False):
    items = []
    for _ in range(draw(st.integers(n_min, n_max))):
        if halfplanes and draw(st.integers(0, 3)) == 0:
            n = np.array([draw(st.floats(-2, 2)), draw(st.floats(-2, 2))])
            items.append(("half", n, draw(st.floats(-3, 3))))
        elif draw(st.booleans()):
            items.append(("disc", draw(st.tuples(st.floats(-2, 2), st.floats(-2, 2))),
                          draw(st.floats(0.2, 1.5))))
        else:
            items.append(("box",) + draw(boxes2(-2.5, 1.5, 0.0, 2.0)))
    return items


def build(items):
    out = []
    for it in items:
        if it[0] == "disc":
            out.append(cs.DiscConstraint(it[1], it[2]))
        elif it[0] == "half":
            out.append(cs.HalfPlaneConstraint(it[1], it[2]))
        else:
            out.append(cs.BoxConstraint(it[1], it[2]))
    return cs.ConstraintNet(out)


def ref_net_dist(items, p):
    tot = np.zeros(len(p))
    for it in items:
        if it[0] == "disc":
            tot += ref_disc_dist(p, np.array(it[1]), it[2])
        elif it[0] == "half":                  # textbook point-line distance
            tot += np.maximum(p @ it[1] - it[2], 0) / np.linalg.norm(it[1])
        else:
            tot += ref_box_dist(p, it[1], it[2])
    return tot


def ref_net_in(items, p):
    ok = np.ones(len(p), dtype=bool)
    for it in items:
        if it[0] == "disc":
            ok &= np.hypot(*(p - np.array(it[1])).T) <= it[2]
        elif it[0] == "half":
            ok &= p @ it[1] <= it[2]
        else:
            ok &= ref_box_in(p, it[1], it[2])
    return ok


@pytest.mark.slow
@MANY
@given(items=disc_box_nets(1, 5, halfplanes=True), p=pts2, s=st.floats(0, 5))
def test_net_solutions_distance_and_P_def_3_1_2_eq_3_9_eq_3_10_def_3_2_1(items, p, s):
    """def-3-1-2: beta solves the net iff it solves every constraint (beta ∈ ⋂C);
    eq-3-9, def-3-2-1: d^(p, C) = Σ d(p, C_i) (discs, boxes, half-planes by textbook formulas);
    eq-3-10: P_C(s) = {p | d^(p, C) <= s}."""
    assume(all(np.linalg.norm(it[1]) > 0.1 for it in items if it[0] == "half"))
    net = build(items)
    np.testing.assert_array_equal(net.contains(p), ref_net_in(items, p))
    ref = ref_net_dist(items, p)
    np.testing.assert_allclose(net.distance(p), ref, atol=1e-12)
    inside = net.in_P(p, s)
    ok = np.abs(ref - s) > 1e-9
    np.testing.assert_array_equal(inside[ok], (ref <= s)[ok])
    np.testing.assert_array_equal(net.in_P(p, 0.0), net.distance(p) == 0)


GRID = grid_in([-4.5, -4.5], [4.5, 4.5], 241)
GRID_H = 9.0 / 240


@pytest.mark.slow
@FEW
@given(items=disc_box_nets())
def test_ik_is_min_of_sum_by_brute_force_eq_3_11_eq_3_12_def_3_2_2_cor_3_2_2(items):
    """eq-3-11, eq-3-12, def-3-2-2, cor-3-2-2: IK = min_p Σ d(p, C_i) -- compared with an
    independent brute-force grid (reference distances): IK <= grid min, and IK >= grid min minus
    the Lipschitz bound n h sqrt(2)/2; the arg-min is in P_C(IK) and P_C(IK - 1e-6) has no grid point."""
    net = build(items)
    res = cs.inconsistency(net, bounds=[(-4.5, 4.5), (-4.5, 4.5)], rng=np.random.default_rng(0))
    vals = ref_net_dist(items, GRID)
    gmin = float(vals.min())
    assert res.value <= gmin + 1e-9
    assert res.value >= gmin - len(items) * GRID_H * math.sqrt(2) / 2
    assert ref_net_dist(items, res.point[None])[0] == pytest.approx(res.value, abs=1e-12)
    assert net.in_P(res.point, res.value)
    assert not np.any(vals <= res.value - 1e-6)                  # (3.11): smaller s, P_C(s) = ∅


@FEW
@given(c1=centres, r1=radii, c2=centres, r2=radii)
def test_consistent_iff_P0_nonempty_cor_3_2_1(c1, r1, c2, r2):
    """cor-3-2-1: C is consistent iff P_C(0) ≠ ∅. Two discs meet iff |c1 - c2| <= r1 + r2."""
    dist = math.dist(c1, c2)
    assume(abs(dist - r1 - r2) > 1e-3)
    net = cs.ConstraintNet([cs.DiscConstraint(c1, r1), cs.DiscConstraint(c2, r2)])
    meets = dist <= r1 + r2
    assert cs.is_consistent(net, rng=np.random.default_rng(1)) == meets
    if meets:      # a common point: on the centre line at distance min(r1, dist) from c1
        u = (c2 - c1) / dist if dist > 0 else np.array([1.0, 0.0])
        q = c1 + u * min(r1, dist)
        assert net.in_P(q, 0.0, tol=1e-12)
    else:
        sample = cs.solution_sample(net, 0.0, [(-8, 8), (-8, 8)], 40000, np.random.default_rng(0))
        assert len(sample) == 0
        assert cs.inconsistency(net, rng=np.random.default_rng(0)).value == pytest.approx(
            dist - r1 - r2, abs=1e-8)


@pytest.mark.parametrize("centre2, r2", [((3.0, 1.0), 0.8), ((0.0, 2.5), 0.5), ((-2.2, -2.0), 1.0)])
def test_two_disjoint_discs_segment_fig_3_2_eq_3_13(centre2, r2):
    """fig-3-2, eq-3-13: for two disjoint discs IK = d(a, b), the gap between the closest points,
    and P_C(IK) is exactly the segment ab: on it d^ = IK, off it (sideways or beyond a, b) larger."""
    c1, r1, c2 = np.zeros(2), 1.0, np.array(centre2)
    net = cs.ConstraintNet([cs.DiscConstraint(c1, r1), cs.DiscConstraint(c2, r2)])
    dist = np.linalg.norm(c2 - c1)
    u = (c2 - c1) / dist
    a, b = c1 + r1 * u, c2 - r2 * u
    gap = dist - r1 - r2
    res = cs.inconsistency(net, bounds=[(-4, 5), (-4, 5)], rng=np.random.default_rng(7))
    assert res.value == pytest.approx(gap, abs=1e-9)
    seg = a + np.linspace(0, 1, 101)[:, None] * (b - a)
    assert net.in_P(seg, res.value, tol=1e-9).all()
    normal = np.array([-u[1], u[0]])
    for e in (1e-2, 1e-1, 0.5):
        assert not net.in_P(seg[1:-1] + e * normal, res.value, tol=1e-9).any()
        assert not net.in_P(np.stack((a - e * u, b + e * u)), res.value, tol=1e-9).any()
    near = cs.solution_sample(net, res.value, [(-4, 5), (-4, 5)], 90000, np.random.default_rng(0),
                              tol=1e-3)
    assert len(near) > 0
    assert np.max(cs.SegmentConstraint(a, b).distance(near)) < 0.1        # hugs the segment


def test_ik_multistart_beats_single_start():
    """cor-3-2-2: Σ d is not convex for unions of boxes; a single Nelder-Mead start in the wrong
    component stops at the local minimum 1, the grid seed + multi-start finds the global 0.5."""
    A = cs.UnionConstraint(BoxUnion.from_boxes([([0, 0], [1, 1]), ([10, 0], [11, 1])]))
    B = cs.UnionConstraint(BoxUnion.from_boxes([([2, 0], [3, 1]), ([11.5, 0], [12.5, 1])]))
    net = cs.ConstraintNet([A, B])
    rng = np.random.default_rng(0)
    single = cs.inconsistency(net, rng=rng, grid=0, starts=0, x0=[0.5, 0.5])
    full = cs.inconsistency(net, rng=rng)
    assert single.value == pytest.approx(1.0, abs=1e-9)
    assert full.value == pytest.approx(0.5, abs=1e-9)
    brute = net.distance(grid_in([0, 0], [12.5, 1], 501)).min()
    assert full.value <= brute + 1e-12 < single.value


# =========================================================================== §3.2.2 Amb


@MANY
@given(p=st.lists(st.tuples(st.floats(-9, 9), st.floats(-9, 9), st.floats(-9, 9)),
                  min_size=0, max_size=12))
def test_ambiguity_small_sets_eq_3_14_def_3_2_3(p):
    """eq-3-14, def-3-2-3: Amb = max pairwise distance; Amb(∅) = -1; 0 iff a single point."""
    pts = np.array(p, dtype=float).reshape(-1, 3)
    amb = cs.ambiguity(pts)
    if len(pts) == 0:
        assert amb == -1
        return
    ref = max((math.dist(a, b) for a, b in itertools.combinations(pts, 2)), default=0.0)
    assert amb == pytest.approx(ref, rel=1e-12, abs=1e-12)
    assert (amb == 0) == (len({tuple(x) for x in pts}) == 1)


def test_ambiguity_large_sets_hull_path_eq_3_14():
    """eq-3-14: above the threshold the 2-D/3-D diameter is taken over hull vertices; it equals the
    O(m^2) value (scipy pdist), also for collinear points (Qhull fails, affine fall-back)."""
    rng = np.random.default_rng(5)
    for pts in (rng.normal(size=(3100, 2)), rng.uniform(-1, 1, (3100, 3)),
                np.linspace(0, 1, 3100)[:, None] * np.array([[3.0, -1.0]]) + [1.0, 2.0]):
        ref = pdist(pts).max()
        assert cs.ambiguity(pts) == pytest.approx(ref, rel=1e-12)
    assert cs.ambiguity(pts[:1500], hull_threshold=10**9) == pytest.approx(pdist(pts[:1500]).max(),
                                                                          rel=1e-12)


# =========================================================================== §3.2.3 monotonicity


@pytest.mark.slow
@FEW
@given(items=disc_box_nets(3, 4), p=pts2, s=st.floats(0, 3))
def test_more_constraints_thm_3_2_1_eq_3_15_to_eq_3_18(items, p, s):
    """thm-3-2-1, eq-3-15, eq-3-16, eq-3-17, eq-3-18: for C ⊆ C' (prefixes of a random net):
    ⋂C ⊇ ⋂C', P_C(s) ⊇ P_C'(s), IK(C) <= IK(C') and Amb(⋂C) >= Amb(⋂C') (same grid sample)."""
    full = build(items)
    bounds = [(-4.5, 4.5), (-4.5, 4.5)]
    prev = None
    for m in range(1, len(items) + 1):
        net = full.subnet(range(m))
        cur = dict(
            sol=net.contains(p), P=net.in_P(p, s),
            ik=cs.inconsistency(net, bounds=bounds, rng=np.random.default_rng(m), grid=41,
                                starts=2).value,
            amb=cs.ambiguity(cs.solution_sample(net, 0.0, bounds, 6400, np.random.default_rng(0))))
        if prev is not None:
            assert np.all(prev["sol"] >= cur["sol"])            # (3.15)
            assert np.all(prev["P"] >= cur["P"])                # (3.16)
            assert prev["ik"] <= cur["ik"] + 1e-7               # (3.17)
            assert prev["amb"] >= cur["amb"]                    # (3.18)
        prev = cur


def test_larger_net_more_ambiguous_estimate_thm_3_2_2():
    """thm-3-2-2: the thesis' example C = {{p}} ⊆ C' = {{p}, {p'}}: IK(C) = 0, IK(C') = d(p, p'),
    P_C(IK(C)) = {p} ⊆ {p, p'} ⊆ P_C'(IK(C')), so Amb grows from 0 to d(p, p')."""
    p, q = np.array([0.5, 0.2]), np.array([2.0, 1.1])
    small = cs.ConstraintNet([cs.PointConstraint(p)])
    large = cs.ConstraintNet([cs.PointConstraint(p), cs.PointConstraint(q)])
    rng = np.random.default_rng(2)
    bounds = [(-1, 3), (-1, 2)]
    ik_s, ik_l = cs.inconsistency(small, bounds, rng=rng).value, cs.inconsistency(large, bounds, rng=rng).value
    assert ik_s == pytest.approx(0, abs=1e-9) and ik_l == pytest.approx(math.dist(p, q), abs=1e-9)
    assert small.in_P(p, ik_s) and not small.in_P(q, ik_s, tol=1e-6)
    assert large.in_P(np.stack((p, q)), ik_l, tol=1e-9).all()
    est_s = np.array([p])                                         # P_C(0) = {p}
    est_l = p + np.linspace(0, 1, 50)[:, None] * (q - p)          # P_C'(IK) ⊇ segment pq
    assert large.in_P(est_l, ik_l, tol=1e-9).all()
    assert cs.ambiguity(est_s) == 0 < cs.ambiguity(est_l) == pytest.approx(math.dist(p, q))


@FEW
@given(items=disc_box_nets(2, 4), s1=st.floats(0, 2), ds=st.floats(0, 2))
def test_monotone_in_s_thm_3_2_3_eq_3_19_eq_3_20(items, s1, ds):
    """thm-3-2-3, eq-3-19, eq-3-20: s <= s' ⇒ P_C(s) ⊆ P_C(s') and Amb(P_C(s)) <= Amb(P_C(s'))."""
    net = build(items)
    s2 = s1 + ds
    b = [(-4.5, 4.5), (-4.5, 4.5)]
    P1 = cs.solution_sample(net, s1, b, 4900, np.random.default_rng(0))
    P2 = cs.solution_sample(net, s2, b, 4900, np.random.default_rng(0))
    assert {tuple(x) for x in P1} <= {tuple(x) for x in P2}
    assert net.in_P(P1, s2).all() if len(P1) else True
    assert cs.ambiguity(P1) <= cs.ambiguity(P2)


# =========================================================================== §3.3 BSCP


def test_bscp_scheme_alg_1_def_3_3_1():
    """alg-1, def-3-3-1: D_i = d(D_{i-1}, c(i)), stop after t(i); returns D_0 ... D_i;
    round robin visits C_1, C_2, ... in turn; max_steps caps a stop that never fires."""
    net = cs.ConstraintNet([cs.BoxConstraint([0, 0], [3, 3]), cs.BoxConstraint([1, -1], [4, 2]),
                            cs.DiscConstraint((2, 1), 1.5)])
    seen = []

    def select(i, n):
        seen.append(i)
        return cs.select_round_robin(i, n)

    D0 = BoxUnion.box([-5, -5], [5, 5])
    seq = cs.bscp(D0, net, select, cs.propagate_minc, cs.stop_after(7))
    assert len(seq) == 8 and seq[0] is D0 and seen == list(range(1, 8))
    for i in range(1, 8):
        assert seq[i] == net[(i - 1) % 3].propagate_box(seq[i - 1])
        assert np.all(seq[i].lower >= seq[i - 1].lower) and np.all(seq[i].upper <= seq[i - 1].upper)
    assert len(cs.bscp(D0, net, cs.select_round_robin, cs.propagate_minc, lambda i, h: False,
                       max_steps=5)) == 6
    r1 = cs.bscp(D0, net, cs.select_random(np.random.default_rng(3)), cs.propagate_minc, cs.stop_after(9))
    r2 = cs.bscp(D0, net, cs.select_random(np.random.default_rng(3)), cs.propagate_minc, cs.stop_after(9))
    assert all(a == b for a, b in zip(r1, r2))


def test_stop_when_unchanged_is_not_convergence_def_3_3_1():
    """def-3-3-1: D_i = D_{i-1} once need not mean convergence (§3.3): with C_1 ⊇ D_0 the first
    step changes nothing, yet C_2 still shrinks D; stop_when_stationary(card C) waits for that."""
    net = cs.ConstraintNet([cs.BoxConstraint([-9, -9], [9, 9]), cs.BoxConstraint([0, 0], [1, 1])])
    D0 = BoxUnion.box([-1, -1], [2, 2])
    early = cs.bscp(D0, net, cs.select_round_robin, cs.propagate_intersection, cs.stop_when_unchanged)
    assert len(early) == 2 and early[-1] == D0
    late = cs.bscp(D0, net, cs.select_round_robin, cs.propagate_intersection,
                   cs.stop_when_stationary(len(net)))
    assert late[-1] == BoxUnion.box([0, 0], [1, 1]) and len(late) == 5


@st.composite
def nets_around_truth(draw):
    """A random net of a ring, a disc, a box, a half-plane (and maybe a segment) that all contain
    a drawn true position x*."""
    x = np.array([draw(st.floats(-1, 1)), draw(st.floats(-1, 1))])
    cs_list = []
    c = x + np.array([draw(st.floats(-2, 2)), draw(st.floats(-2, 2))])
    rho = float(np.hypot(*(x - c)))
    margin = st.floats(1e-9, 0.5)                # x* strictly inside (rounding of the set-up)
    cs_list.append(cs.RingConstraint(c, max(0.0, rho - draw(margin)), rho + draw(margin)))
    c = x + np.array([draw(st.floats(-1, 1)), draw(st.floats(-1, 1))])
    cs_list.append(cs.DiscConstraint(c, float(np.hypot(*(x - c))) + draw(margin)))
    lo = x - np.array([draw(st.floats(1e-9, 1.5)), draw(st.floats(1e-9, 1.5))])
    cs_list.append(cs.BoxConstraint(lo, x + np.array([draw(st.floats(1e-9, 1.5)),
                                                      draw(st.floats(1e-9, 1.5))])))
    ang = draw(st.floats(0, 2 * np.pi))
    n = np.array([math.cos(ang), math.sin(ang)])
    cs_list.append(cs.HalfPlaneConstraint(n, float(n @ x) + draw(margin)))
    if draw(st.booleans()):
        d = np.array([draw(st.floats(-1, 1)), draw(st.floats(-1, 1))])
        cs_list.append(cs.SegmentConstraint(x - d, x + draw(st.floats(0, 1)) * d))
    return x, cs.ConstraintNet(cs_list)


@SOME
@given(data=nets_around_truth(), seed=st.integers(0, 2**16))
def test_conservative_propagation_never_loses_a_solution_thm_3_3_1(data, seed):
    """thm-3-3-1 (1.), def-3-3-3: with the conservative d_minc, ⋂C ⊆ D_i for every step of BSCP
    (round robin and random selection) and for MCI: sampled true solutions and x* stay inside."""
    x, net = data
    g = grid_in([-3.5, -3.5], [3.5, 3.5], 81)
    sol = np.concatenate([x[None], g[net.contains(g)]])
    D0 = BoxUnion.box([-3.5, -3.5], [3.5, 3.5])
    for select in (cs.select_round_robin, cs.select_random(np.random.default_rng(seed))):
        seq = cs.bscp(D0, net, select, cs.propagate_minc, cs.stop_after(3 * len(net)))
        for d in seq:
            assert d.contains(sol).all()
    res = cs.mci(net, D0, max_sweeps=20)
    assert res.box.contains(sol).all()


@SOME
@given(b1=boxes2(-2, 1, 0.2, 2), b2=boxes2(-2, 1, 0.2, 2), b3=boxes2(-2, 1, 0.2, 2),
       lam=st.floats(0, 1))
def test_soft_cut_propagation_is_conservative_thm_3_3_1(b1, b2, b3, lam):
    """thm-3-3-1 (1.), def-3-3-3: the soft cut (3.30)-(3.32) is a conservative (relaxed)
    propagation: BSCP with it keeps every point of ⋂C."""
    net = cs.ConstraintNet([cs.UnionConstraint(BoxUnion.from_boxes([b1, b2])), cs.BoxConstraint(*b3)])
    g = grid_in([-3, -3], [3, 3], 61)
    sol = g[net.contains(g)]
    D0 = BoxUnion.box([-3, -3], [3, 3])
    seq = cs.bscp(D0, net, cs.select_round_robin, cs.propagate_soft(lam), cs.stop_after(4))
    for d in seq:
        assert d.contains(sol).all()
        assert cs.is_conservative(cs.propagate_soft(lam), d, net[0], g)


@FEW
@given(items=disc_box_nets(2, 4))
def test_empty_step_implies_inconsistent_thm_3_3_1(items):
    """thm-3-3-1 (2.): if some D_i is empty there is no solution -- cross-checked with IK > 0
    and an empty grid sample of ⋂C; conversely a known common point forbids an empty step."""
    net = build(items)
    D0 = BoxUnion.box([-4.5, -4.5], [4.5, 4.5])
    res = cs.mci(net, D0)
    seq = cs.bscp(D0, net, cs.select_round_robin, cs.propagate_minc, cs.stop_after(3 * len(net)))
    if res.box.is_empty or any(d.is_empty for d in seq):
        assert cs.inconsistency(net, bounds=D0, rng=np.random.default_rng(0)).value > 0
        assert not net.contains(GRID).any()
    if net.contains(GRID).any():
        assert not res.box.is_empty and not any(d.is_empty for d in seq)


@SOME
@given(b=st.lists(boxes2(-2, 1, 0.1, 2.5), min_size=2, max_size=4),
       extra=st.lists(boxes2(-2, 1, 0.1, 2.5), min_size=0, max_size=2))
def test_intersection_stationary_after_card_steps_cor_3_3_1(b, extra):
    """cor-3-3-1: with d(D, C) = D ∩ C (box and union constraints) the sequence is stationary
    after n = card(C) steps, D_n = ⋂C (compared as point sets on probes and by exact volume)."""
    cons = [cs.BoxConstraint(*x) for x in b]
    if extra:
        cons[0] = cs.UnionConstraint(BoxUnion.from_boxes([b[0]] + extra))
    net = cs.ConstraintNet(cons)
    n = len(net)
    seq = cs.bscp(BoxUnion.box([-5, -5], [5, 5]), net, cs.select_round_robin,
                  cs.propagate_intersection, cs.stop_after(2 * n))
    probe = np.concatenate([grid_in([-3, -3], [4, 4], 71),
                            np.random.default_rng(0).uniform(-3, 4, (2000, 2))])
    truth = net.contains(probe)
    for d in seq[n:]:
        np.testing.assert_array_equal(d.contains(probe), truth)
        assert cs.simplify(d).union_volume() == pytest.approx(seq[n].union_volume(), abs=1e-12)
    if not extra:
        assert all(d == seq[n] for d in seq[n:])                   # identical representation too


# =========================================================================== (3.21)-(3.24)


def test_nonconvergent_example_halves_widths_eq_3_21_to_eq_3_24():
    """eq-3-21, eq-3-22, eq-3-23, eq-3-24: C1 = {a = b}, C2 = {a = 2b} on [0, 1]^2. From D0 = U
    the interval propagation gives D1 = [0,1] x [0,0.5], D2 = [0,0.5]^2, ...: every step halves
    exactly one width (exactly, in binary floating point), the other stays; no two consecutive D
    are equal, [0, 0] is never lost, and after 50 steps the widths are still positive."""
    c1, c2 = cs.example_nonconvergent()
    assert c1.contains(np.array([0.3, 0.3])) and not c1.contains(np.array([0.3, 0.2]))
    assert c2.contains(np.array([0.5, 0.25])) and not c2.contains(np.array([0.5, 0.5]))
    net = cs.ConstraintNet([c2, c1])                          # the thesis starts with C2
    D0 = BoxUnion.box([0, 0], [1, 1])
    seq = cs.bscp(D0, net, cs.select_round_robin, cs.propagate_minc, cs.stop_after(50))
    assert seq[1] == BoxUnion.box([0, 0], [1, 0.5])           # (3.23)
    assert seq[2] == BoxUnion.box([0, 0], [0.5, 0.5])         # (3.24)
    for i in range(1, 51):
        prev, cur = seq[i - 1].widths[0], seq[i].widths[0]
        axis = 1 if i % 2 else 0                              # C2 halves b, C1 halves a
        assert cur[axis] == prev[axis] / 2 and cur[1 - axis] == prev[1 - axis]
        assert seq[i] != seq[i - 1]
        assert seq[i].contains(np.zeros(2)) and np.all(seq[i].lower[0] == 0)
    assert np.all(seq[50].widths[0] == 2.0 ** -25)
    res = cs.mci(cs.ConstraintNet([c1, c2]), D0, max_sweeps=30)
    assert not res.converged and res.sweeps == 30 and np.all(res.box.widths > 0)
    assert res.box.contains(np.zeros(2))


def test_nonconvergent_example_exact_intersection_cor_3_3_1():
    """eq-3-23, cor-3-3-1: the thesis calls its propagation "Mengendurchschnitt", but C2 ∩ D0 is a
    segment, not the printed box; the exact ⋂C is the single point [0, 0] (what Korollar 3.3.1
    would reach in two steps) -- so the printed sequence is the interval propagation d_minc."""
    c1, c2 = cs.example_nonconvergent()
    g = grid_in([0, 0], [1, 1], 257)                          # dyadic grid: exact on both lines
    on2 = g[c2.contains(g)]
    assert len(on2) > 0 and np.all(on2[:, 0] == 2 * on2[:, 1])
    assert not BoxUnion.box([0, 0], [1, 0.5]).contains(g[~c2.contains(g)]).all()
    both = g[c1.contains(g) & c2.contains(g)]
    assert np.array_equal(both, np.zeros((1, 2)))


# =========================================================================== Defs 3.3.2/3.3.3, §3.4


def test_locally_consistent_def_3_3_2():
    """def-3-3-2: D = [-2, 2]^2 is not locally consistent w.r.t. the unit disc (x = 2 has no
    completion in D ∩ C); d_minc(D, C) = [-1, 1]^2 is, and any larger face is not."""
    disc = cs.DiscConstraint((0, 0), 1.0)
    D = BoxUnion.box([-2, -2], [2, 2])
    assert not cs.is_locally_consistent(D, disc)
    R = disc.propagate_box(D)
    np.testing.assert_allclose(R.bounds[0], [[-1, 1], [-1, 1]], atol=1e-14)
    assert cs.is_locally_consistent(R, disc)
    for j, side, step in [(0, 1, 0.05), (1, 0, -0.05), (0, 0, -0.2)]:
        b = R.bounds[0].copy()
        b[j, side] += step
        assert not cs.is_locally_consistent(BoxUnion(b[None]), disc)


def test_conservative_check_can_fail_def_3_3_3():
    """def-3-3-3: d_minc and the intersection pass the check; a propagation that shrinks the
    result (scaling the box by 0.9) loses points of D ∩ C and fails it."""
    ring = cs.RingConstraint((0.2, -0.1), 0.7, 1.3)
    D = BoxUnion.box([-1, -1.5], [1.5, 0.8])
    pts = np.random.default_rng(4).uniform(-2, 2, (20000, 2))
    assert cs.is_conservative(cs.propagate_minc, D, ring, pts)
    box_c = cs.BoxConstraint([0, 0], [2, 2])
    assert cs.is_conservative(cs.propagate_intersection, D, box_c, pts)
    shrunk = lambda D, C: C.propagate_box(D).scale_about_centre(0.9)  # noqa: E731
    assert not cs.is_conservative(shrunk, D, ring, pts)


def _check_minc_against_sample(res, lo, hi, sample, gap, con=None):
    """res ⊇ projection intervals of the sample (conservative) and exceeds them by at most the
    sampling gap (maximal: shrinking any face by 2*gap loses sampled points of D ∩ C). With no
    sample point, D ∩ C is smaller than the gap -- or empty, and then res may only be a rounding
    artefact touching C (its corners within 1e-12 of C)."""
    if len(sample) == 0:
        if not (res.is_empty or res.diameter() <= 2 * gap):
            corners = np.array([[x, y] for x in res.bounds[0, 0] for y in res.bounds[0, 1]])
            assert con is not None and con.distance(corners).max() <= 1e-12
        return False
    assert res.n == 1
    proj = np.stack((sample.min(axis=0), sample.max(axis=0)), -1)       # I_v(D ∩ C) sampled
    b = res.bounds[0]
    assert np.all(b[:, 0] <= proj[:, 0] + 1e-12) and np.all(b[:, 1] >= proj[:, 1] - 1e-12)
    assert np.all(b[:, 0] >= proj[:, 0] - gap) and np.all(b[:, 1] <= proj[:, 1] + gap)
    assert np.all(b[:, 0] >= lo - 1e-12) and np.all(b[:, 1] <= hi + 1e-12)  # d(D, C) ⊆ D
    for j in range(len(lo)):
        for side, sign in ((0, 1), (1, -1)):
            s = b.copy()
            s[j, side] += sign * max(2 * gap, 1e-9)
            if s[j, 0] <= s[j, 1]:
                assert not BoxUnion(s[None]).contains(sample).all()
    return True


def _projections_connected(sample, gap):
    return all(np.diff(np.sort(sample[:, j])).max(initial=0.0) <= 3 * gap
               for j in range(sample.shape[1]))


@SOME
@given(rg=rings(), b=boxes2(-4, 3, 0.01, 3.0))
def test_minc_ring_equals_projection_intervals_thm_3_4_1(rg, b):
    """thm-3-4-1 (2.), def-3-4-1, def-3-4-2: d_minc(D, ring) = I_v1(D ∩ C) x I_v2(D ∩ C), checked
    against dense samples of D ∩ C (grid, box edges, both circles) -- conservative, within the
    sampling gap, maximal (shrinking any face loses points); locally consistent (def-3-3-2)
    whenever the projections of D ∩ C have no gap (see the counterexample test below)."""
    c, r_in, r_out = rg
    ring = cs.RingConstraint(c, r_in, r_out)
    lo, hi = b
    res = ring.propagate_box(BoxUnion.box(lo, hi))
    sample, gap = dense_in_box(lo, hi, lambda q: ref_ring_in(q, c, r_in, r_out),
                               curves=(circle(c, r_in), circle(c, r_out)))
    gap = max(gap, 2 * np.pi * r_out / 20000)
    if _check_minc_against_sample(res, lo, hi, sample, gap, ring) and np.all(res.widths > 1e-3) \
            and _projections_connected(sample, gap):
        assert cs.is_locally_consistent(res, ring, samples=9, slice_samples=129)


def _slice_hull(c, r_in, r_out, x0, y0, y1):
    """Hull of {y ∈ [y0, y1] | r_in <= |(x0, y) - c| <= r_out} by Pythagoras, or None."""
    dx = abs(x0 - c[0])
    if dx > r_out:
        return None
    outer = math.sqrt(r_out ** 2 - dx ** 2)
    inner = math.sqrt(max(r_in, 0.0) ** 2 - dx ** 2) if dx < r_in else 0.0
    pieces = [(max(a, y0), min(b, y1)) for a, b in ((c[1] + inner, c[1] + outer),
                                                   (c[1] - outer, c[1] - inner))]
    pieces = [p for p in pieces if p[0] <= p[1]]
    if not pieces:
        return None
    return min(p[0] for p in pieces), max(p[1] for p in pieces)


@MANY
@given(rg=rings(), x0=st.floats(-4, 4), y=st.tuples(st.floats(-4, 4), st.floats(0, 4)))
def test_minc_ring_on_a_slice_thm_3_4_1(rg, x0, y):
    """thm-3-4-1: on a degenerate box (a slice x = x0, y ∈ [y0, y1]) the ring's d_minc is the hull
    of the y-intervals cy ± [sqrt(r_in² - dx²), sqrt(r_out² - dx²)] within [y0, y1] (Pythagoras).
    Borderline candidates within the documented tolerance are kept (conservative), so the result
    lies between the strict hull and the hull of the set widened by that tolerance."""
    c, r_in, r_out = rg
    y0, y1 = y[0], y[0] + y[1]
    res = cs.RingConstraint(c, r_in, r_out).propagate_box(BoxUnion.box([x0, y0], [x0, y1]))
    tol = 1e-12 * (1 + abs(c).max() + r_out)
    strict = _slice_hull(c, r_in, r_out, x0, y0, y1)
    loose = _slice_hull(c, r_in - tol, r_out + tol, x0, y0 - tol, y1 + tol)
    if loose is None:
        assert res.is_empty
        return
    if strict is None:
        assert res.is_empty or res.n == 1
    else:
        assert res.n == 1
        assert res.lower[0, 1] <= strict[0] + 1e-9 and res.upper[0, 1] >= strict[1] - 1e-9
    if res.n:
        assert res.lower[0, 0] == res.upper[0, 0] == x0
        assert res.lower[0, 1] >= loose[0] - 1e-6 and res.upper[0, 1] <= loose[1] + 1e-6


def test_minc_not_locally_consistent_for_split_projection_thm_3_4_1_def_3_3_2():
    """thm-3-4-1, def-3-3-2: Satz 3.4.1 (1.) d_maxlc = d_minc needs projections of D ∩ C without
    gaps. Ring 1 <= |x| <= 1.2 cut by D = [-1.5, 1.5] x [-0.3, 0.3] gives two pieces; d_minc =
    [-1.2, 1.2] x [-0.3, 0.3] (correct by (2.)), but v1 = 0 has no completion in D ∩ C (the slice
    x = 0 is 0.7 away from the ring), so no box containing D ∩ C is locally consistent."""
    ring = cs.RingConstraint((0.0, 0.0), 1.0, 1.2)
    D = BoxUnion.box([-1.5, -0.3], [1.5, 0.3])
    R = ring.propagate_box(D)
    np.testing.assert_allclose(R.bounds[0], [[-1.2, 1.2], [-0.3, 0.3]], atol=1e-14)
    sample, gap = dense_in_box([-1.5, -0.3], [1.5, 0.3], lambda q: ref_ring_in(q, (0, 0), 1.0, 1.2),
                               curves=(circle((0, 0), 1.0), circle((0, 0), 1.2)))
    xs = np.sort(sample[:, 0])
    assert np.diff(xs).max() > 1.8                                   # the gap in π_v1(D ∩ C)
    slice_x0 = np.stack((np.zeros(61), np.linspace(-0.3, 0.3, 61)), -1)
    assert ref_ring_in(slice_x0, (0, 0), 1.0, 1.2).sum() == 0
    assert not cs.is_locally_consistent(R, ring)


@SOME
@given(c=centres, r=radii, b=boxes2(-4, 3, 0.0, 3.0))
def test_minc_disc_equals_projection_intervals_thm_3_4_1(c, r, b):
    """thm-3-4-1: the same for a disc (fig. 3.4 a)."""
    disc = cs.DiscConstraint(c, r)
    lo, hi = b
    res = disc.propagate_box(BoxUnion.box(lo, hi))
    sample, gap = dense_in_box(lo, hi, lambda q: ref_ring_in(q, c, 0.0, r), curves=(circle(c, r),))
    gap = max(gap, 2 * np.pi * r / 20000)
    if _check_minc_against_sample(res, lo, hi, sample, gap, disc) and np.all(res.widths > 1e-3):
        assert cs.is_locally_consistent(res, disc, samples=9, slice_samples=129)


@SOME
@given(ang=st.floats(0, 2 * np.pi), off=st.floats(-3, 3), b=boxes2(-3, 2, 0.0, 3.0))
def test_minc_halfplane_equals_projection_intervals_thm_3_4_1(ang, off, b):
    """thm-3-4-1: the same for a half-plane."""
    n = np.array([math.cos(ang), math.sin(ang)])
    n[np.abs(n) < 1e-9] = 0.0           # avoid underflowing products in the float reference
    hp = cs.HalfPlaneConstraint(n, off)
    lo, hi = b
    res = hp.propagate_box(BoxUnion.box(lo, hi))
    u = np.array([-n[1], n[0]])
    line = n * off + np.linspace(-12, 12, 24001)[:, None] * u
    sample, gap = dense_in_box(lo, hi, lambda q: q @ n <= off, curves=(line,))
    gap = max(gap, 24 / 24000)
    _check_minc_against_sample(res, lo, hi, sample, gap, hp)


@SOME
@given(a=centres, d=centres, b=boxes2(-4, 3, 0.0, 3.0))
def test_minc_segment_equals_projection_intervals_thm_3_4_1(a, d, b):
    """thm-3-4-1: the same for a segment (sampled along its length)."""
    seg = cs.SegmentConstraint(a, d)
    lo, hi = b
    res = seg.propagate_box(BoxUnion.box(lo, hi))
    t = np.linspace(0, 1, 20001)[:, None]
    s = a + t * (d - a)
    sample = s[ref_box_in(s, lo, hi)]
    gap = float(np.linalg.norm(d - a)) / 20000 * 1.01 + 1e-12
    _check_minc_against_sample(res, lo, hi, sample, gap, seg)


@MANY
@given(b=boxes2(-4, 3, 0.0, 3.0), cb=st.lists(boxes2(-4, 3, 0.0, 3.0), min_size=1, max_size=3))
def test_minc_boxes_exact_thm_3_4_1_eq_3_28_eq_3_29(b, cb):
    """thm-3-4-1, eq-3-28, eq-3-29: for union constraints d_minc(D, ⋃ I) is the hull of the
    pairwise box intersections (exact formula max/min of bounds); the distributive version is
    ⋃ (D ∩ I), whose projection box is the same; on a single box it is D ∩ C."""
    lo, hi = b
    uc = cs.UnionConstraint(BoxUnion.from_boxes(cb))
    D = BoxUnion.box(lo, hi)
    res = uc.propagate_box(D, distributive=False)
    parts = [(np.maximum(lo, l2), np.minimum(hi, h2)) for l2, h2 in cb]
    parts = [(pl, ph) for pl, ph in parts if np.all(pl <= ph)]
    dist = uc.propagate_box(D)
    if not parts:
        assert res.is_empty and dist.is_empty
        return
    ref = np.stack((np.min([p[0] for p in parts], axis=0), np.max([p[1] for p in parts], axis=0)), -1)
    assert np.array_equal(res.bounds[0], ref)
    assert np.array_equal(dist.projection_box(), ref)
    assert dist.n == len(parts)
    if len(cb) == 1:
        assert np.array_equal(res.bounds[0], np.stack(parts[0], -1))


@SOME
@given(m=st.floats(0.2, 5.0), b=boxes2(-0.5, 1.0, 0.0, 1.5))
def test_minc_bounded_line_equals_projection_intervals_thm_3_4_1(m, b):
    """thm-3-4-1: the same for the line {a = m b} cut to [0, 1]^2 (the constraints of (3.21)/(3.22))."""
    line = cs.HyperplaneConstraint([1.0, -m], 0.0, bounds=[(0, 1), (0, 1)])
    lo, hi = b
    res = line.propagate_box(BoxUnion.box(lo, hi))
    y = np.linspace(0, 1, 40001)
    s = np.stack((m * y, y), -1)
    s = s[ref_box_in(s, [0, 0], [1, 1]) & ref_box_in(s, lo, hi)]
    gap = max(m, 1) / 40000 * 1.01 + 1e-12
    _check_minc_against_sample(res, lo, hi, s, gap, line)


def test_minc_per_box_of_a_union_eq_3_29():
    """eq-3-29: on a union D the propagation acts box by box: the ring result on 100 tiles is the
    union of the per-tile results, keeps every sampled point of D ∩ C and is much tighter in area
    than the single-box d_minc."""
    ring = cs.RingConstraint((0.0, 0.0), 1.0, 1.5)
    D = BoxUnion.box([0.2, -0.6], [1.8, 1.7])
    xs, ys = np.linspace(0.2, 1.8, 11), np.linspace(-0.6, 1.7, 11)
    tiles = BoxUnion.from_boxes([([x0, y0], [x1, y1]) for x0, x1 in zip(xs, xs[1:])
                                 for y0, y1 in zip(ys, ys[1:])])
    assert tiles.n == 100
    res = ring.propagate_box(tiles)
    per = [ring.propagate_box(t) for t in tiles]
    assert res == BoxUnion.from_boxes([p for p in per if not p.is_empty], k=2)
    pts = np.random.default_rng(1).uniform([0.2, -0.6], [1.8, 1.7], (50000, 2))
    inside = pts[ref_ring_in(pts, (0, 0), 1.0, 1.5)]
    assert res.contains(inside).all()
    assert res.union_volume() < 0.8 * ring.propagate_box(D).union_volume()


# =========================================================================== Algorithm 2, MCI


def test_mci_alg_2():
    """alg-2: on box constraints one sweep reaches ⋂C and the second confirms D = D_old
    (2 sweeps); max_sweeps is the thesis' T; an empty domain runs no sweep (D = D_old = ∅);
    an inconsistent net ends empty (Satz 3.3.1, 2.); on a union domain every box is propagated."""
    net = cs.ConstraintNet([cs.BoxConstraint([0, 0], [3, 3]), cs.BoxConstraint([1, -1], [4, 2])])
    res = cs.mci(net, BoxUnion.box([-5, -5], [5, 5]))
    D, sweeps = res
    assert D == BoxUnion.box([1, 0], [3, 2]) and sweeps == 2 and res.converged
    assert cs.mci(net, BoxUnion.box([-5, -5], [5, 5]), max_sweeps=1).sweeps == 1
    assert cs.mci(net, BoxUnion.empty(2)).sweeps == 0
    bad = cs.ConstraintNet([cs.DiscConstraint((0, 0), 1), cs.DiscConstraint((3, 0), 1)])
    assert cs.mci(bad, BoxUnion.box([-5, -5], [5, 5])).box.is_empty
    ring_net = cs.ConstraintNet([cs.RingConstraint((0, 0), 1.0, 1.4), cs.RingConstraint((1.8, 0.4), 0.9, 1.2),
                                 cs.HalfPlaneConstraint((0.0, -1.0), 0.0)])
    U = BoxUnion.box([-3, -3], [4, 3])
    one = cs.mci(ring_net, U)
    xs = np.linspace(-3, 4, 15)
    tiles = BoxUnion.from_boxes([([a, -3], [b, 3]) for a, b in zip(xs, xs[1:])])
    many = cs.mci(ring_net, tiles)
    assert one.converged and many.converged
    g = grid_in([-3, -3], [4, 3], 351)
    sol = g[ring_net.contains(g)]
    assert len(sol) > 0 and one.box.contains(sol).all() and many.box.contains(sol).all()
    assert many.box.union_volume() < one.box.union_volume()
    assert cs.mci(ring_net, U, time_limit=1e-9).sweeps == 1        # wall-clock limit


# =========================================================================== validation


@pytest.mark.parametrize("call, word", [
    (lambda: cs.DiscConstraint((0, 0), -1.0), "radius"),
    (lambda: cs.DiscConstraint((0, 0, 0), 1.0), "centre"),
    (lambda: cs.RingConstraint((0, 0), 2.0, 1.0), "r_out"),
    (lambda: cs.RingConstraint((0, np.nan), 0.0, 1.0), "centre"),
    (lambda: cs.HalfPlaneConstraint((0, 0), 1.0), "normal"),
    (lambda: cs.HyperplaneConstraint((1, 1), 5.0, bounds=[(0, 1), (0, 1)]), "offset"),
    (lambda: cs.BoxConstraint([1, 1], [0, 2]), "lower"),
    (lambda: cs.UnionConstraint(BoxUnion.empty(2)), "boxes"),
    (lambda: cs.SegmentConstraint((0, 0), (1, 1, 1)), "b must have length"),
    (lambda: cs.SetConstraint(lambda q: q > 0, [(0, 1), (0, 1)], 0.1), "predicate must return shape"),
    (lambda: cs.SetConstraint(lambda q: q[:, 0] > 5, [(0, 1), (0, 1)], 0.1), "predicate"),
    (lambda: cs.SetConstraint(lambda q: q[:, 0] > 0, [(0, 1), (0, 1)], 0.0), "resolution"),
    (lambda: cs.DiscConstraint((0, 0), 1).distance([[0, np.inf]]), "points"),
    (lambda: cs.DiscConstraint((0, 0), 1).contains([[0, 0, 0]]), "points"),
    (lambda: cs.DiscConstraint((0, 0), 1).contains([[0, 0]], tol=-1), "tol"),
    (lambda: cs.DiscConstraint((0, 0), 1).propagate_box(BoxUnion.box([0], [1])), "box"),
    (lambda: cs.ConstraintNet([]), "constraints"),
    (lambda: cs.ConstraintNet([cs.DiscConstraint((0, 0), 1), cs.PointConstraint([0.0])]), "dimension"),
    (lambda: cs.inconsistency(cs.ConstraintNet([cs.DiscConstraint((0, 0), 1)]), rng=0), "rng"),
    (lambda: cs.inconsistency(cs.ConstraintNet([cs.HalfPlaneConstraint((1, 0), 0)]),
                              rng=np.random.default_rng()), "bounds"),
    (lambda: cs.inconsistency(cs.ConstraintNet([cs.DiscConstraint((0, 0), 1)]),
                              rng=np.random.default_rng(), grid=0, starts=0), "start"),
    (lambda: cs.bscp(BoxUnion.box([0, 0], [1, 1]), [cs.DiscConstraint((0, 0), 1)], 3,
                     cs.propagate_minc, cs.stop_after(1)), "select"),
    (lambda: cs.stop_after(0), "n must be"),
    (lambda: cs.mci([cs.DiscConstraint((0, 0), 1)], BoxUnion.box([0, 0], [1, 1]), max_sweeps=0),
     "max_sweeps"),
    (lambda: cs.mci([cs.DiscConstraint((0, 0), 1)], BoxUnion.box([0, 0], [1, 1]), time_limit=-1),
     "time_limit"),
    (lambda: cs.propagate_intersection(BoxUnion.box([0, 0], [1, 1]), cs.DiscConstraint((0, 0), 1)),
     "propagate_minc"),
    (lambda: cs.propagate_soft(1.5), "lam"),
    (lambda: cs.ambiguity(np.array([1.0, 2.0])), "P"),
    (lambda: cs.solution_sample([cs.DiscConstraint((0, 0), 1)], 0.0, [(0, 1), (0, 1)], 0,
                                np.random.default_rng()), "n must be"),
    (lambda: cs.set_distance(cs.DiscConstraint((0, 0), 1), cs.PointConstraint([0.0])), "dimension"),
    (lambda: cs.is_locally_consistent(BoxUnion.from_boxes([([0, 0], [1, 1])] * 2),
                                      cs.DiscConstraint((0, 0), 1)), "single box"),
])
def test_bad_arguments_raise_value_error_naming_them(call, word):
    """Bad input fails early with a ValueError that names the argument -- never a silent NaN."""
    with pytest.raises(ValueError, match=word):
        call()
