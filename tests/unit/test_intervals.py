"""Tests of :mod:`worldmodel.constraints.intervals` -- thesis §3.4 "Intervall Constraints".

Every test names the ledger ids it covers. The references below are written from the thesis
text with plain Python loops over boxes, corners and points (no call into the code under test
except to build the inputs), so each property compares two independent computations.

Exactness: the exact-comparison tests use *dyadic* data (coordinates that are multiples of
1/4 in [-4, 4], lambda a multiple of 1/16), for which every sum and product involved is exact
in floating point, so boundary points can be tested without tolerances.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from worldmodel.constraints.intervals import (
    BoxUnion, algorithm3_printed, caption_factor, enlargement_factor, hull_union, merge_condition,
)

#: example counts: the cheapest properties run 1000 examples, those with brute-force references
#: over points or box pairs 500, the Monte-Carlo check 200 -- about 25 s for the file.
MANY = settings(max_examples=1000, deadline=None, database=None)
HALF = settings(max_examples=500, deadline=None, database=None)
SOME = settings(max_examples=200, deadline=None, database=None)

# ----------------------------------------------------------------- strategies

Q = 4.0   # grid resolution: coordinates are multiples of 1/Q


@st.composite
def box_lists(draw, k: int | None = None, min_n: int = 0, max_n: int = 5, span: int = 16,
              min_width: int = 0, max_width: int = 12) -> list[tuple[list[float], list[float]]]:
    """A list of boxes ``(lower, upper)`` with dyadic coordinates in [-span/Q, span/Q]."""
    if k is None:
        k = draw(st.integers(1, 3))
    n = draw(st.integers(min_n, max_n))
    boxes = []
    for _ in range(n):
        lo, hi = [], []
        for _ in range(k):
            w = draw(st.integers(min_width, max_width))
            a = draw(st.integers(-span, span - w))
            lo.append(a / Q)
            hi.append((a + w) / Q)
        boxes.append((lo, hi))
    return boxes


@st.composite
def unions(draw, k: int | None = None, **kw) -> BoxUnion:
    if k is None:
        k = draw(st.integers(1, 3))
    return BoxUnion.from_boxes(draw(box_lists(k=k, **kw)), k=k)


@st.composite
def union_pairs(draw, **kw) -> tuple[BoxUnion, BoxUnion]:
    k = draw(st.integers(1, 3))
    return draw(unions(k=k, **kw)), draw(unions(k=k, **kw))


lams = st.integers(0, 16).map(lambda i: i / 16)
seeds = st.integers(0, 2**32 - 1)


def probes(boxes_list, k: int, seed: int, m: int = 200) -> np.ndarray:
    """Probe points: random dyadic grid points (which often hit faces exactly), uniform
    points, and every corner and centre of the given boxes."""
    rng = np.random.default_rng(seed)
    pts = [rng.integers(-20, 21, size=(m, k)) / Q, rng.uniform(-5.0, 5.0, size=(m, k))]
    for u in boxes_list:
        if u.n:
            pts.append(all_corners(u))
            pts.append(0.5 * (u.lower + u.upper))
    return np.concatenate(pts, axis=0)


# ----------------------------------------------------------------- references


def boxes_of(u: BoxUnion) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(u.bounds[i, :, 0].copy(), u.bounds[i, :, 1].copy()) for i in range(u.n)]


def in_box(x, lo, hi) -> bool:
    """(3.25): a <= x <= b component-wise."""
    return all(lo[j] <= x[j] <= hi[j] for j in range(len(x)))


def in_union(x, u: BoxUnion) -> bool:
    """(3.26): x is in the union iff it is in one of the boxes of the cover."""
    return any(in_box(x, lo, hi) for lo, hi in boxes_of(u))


def ref_contains(pts: np.ndarray, u: BoxUnion) -> list[bool]:
    """:func:`in_union` for many points: an explicit loop over the boxes, each box tested with
    (3.25) on all points at once."""
    out = np.zeros(len(pts), dtype=bool)
    for lo, hi in boxes_of(u):
        inside = np.ones(len(pts), dtype=bool)
        for j in range(u.k):
            inside &= (lo[j] <= pts[:, j]) & (pts[:, j] <= hi[j])
        out |= inside
    return out.tolist()


def all_corners(u: BoxUnion) -> np.ndarray:
    out = []
    for lo, hi in boxes_of(u):
        for pick in itertools.product((0, 1), repeat=len(lo)):
            out.append([hi[j] if p else lo[j] for j, p in enumerate(pick)])
    return np.array(out).reshape(-1, u.k)


def box_vol(lo, hi) -> float:
    return math.prod(float(hi[j] - lo[j]) for j in range(len(lo)))


def inter_box(lo1, hi1, lo2, hi2):
    lo = [max(a, b) for a, b in zip(lo1, lo2)]
    hi = [min(a, b) for a, b in zip(hi1, hi2)]
    return (lo, hi) if all(a <= b for a, b in zip(lo, hi)) else None


def incl_excl_volume(u: BoxUnion) -> float:
    """Measure of the union by inclusion-exclusion over all non-empty subsets of boxes."""
    bx = boxes_of(u)
    total = 0.0
    for r in range(1, len(bx) + 1):
        for sub in itertools.combinations(bx, r):
            lo, hi = list(sub[0][0]), list(sub[0][1])
            ok = True
            for l2, h2 in sub[1:]:
                res = inter_box(lo, hi, l2, h2)
                if res is None:
                    ok = False
                    break
                lo, hi = res
            if ok:
                total += (-1) ** (r + 1) * box_vol(lo, hi)
    return total


def brute_diameter(u: BoxUnion) -> float:
    """(3.14) on the corners (the farthest points of a union of boxes are corners)."""
    if u.n == 0:
        return -1.0
    c = all_corners(u)
    return max(math.dist(p, q) for p in c for q in c)


def brute_hull(u: BoxUnion):
    bx = boxes_of(u)
    k = u.k
    return ([min(b[0][j] for b in bx) for j in range(k)],
            [max(b[1][j] for b in bx) for j in range(k)])


def soft_cut_brute(pts: np.ndarray, a: BoxUnion, c: BoxUnion, lam: float) -> list[bool]:
    """x in d_lam(I, J) iff on every axis (1-lam) a_I + lam a_J <= x <= (1-lam) b_I + lam b_J,
    for some I in [a], J in [c] (3.32 with (3.33)); explicit loops over box pairs and axes."""
    out = np.zeros(len(pts), dtype=bool)
    for lo1, hi1 in boxes_of(a):
        for lo2, hi2 in boxes_of(c):
            inside = np.ones(len(pts), dtype=bool)
            for j in range(a.k):
                x = pts[:, j]
                inside &= ((1 - lam) * lo1[j] + lam * lo2[j] <= x) & \
                    (x <= (1 - lam) * hi1[j] + lam * hi2[j])
            out |= inside
    return out.tolist()


def amb_area_pair(c_lo, c_hi, d_lo, d_hi):
    """Amb(H(C, D)) and Amb(C u D) with the area measure (inclusion-exclusion)."""
    h = box_vol([min(a, b) for a, b in zip(c_lo, d_lo)], [max(a, b) for a, b in zip(c_hi, d_hi)])
    i = inter_box(c_lo, c_hi, d_lo, d_hi)
    u = box_vol(c_lo, c_hi) + box_vol(d_lo, d_hi) - (box_vol(*i) if i else 0.0)
    return h, u


def amb_diam_pair(c_lo, c_hi, d_lo, d_hi):
    u = BoxUnion.from_boxes([(c_lo, c_hi), (d_lo, d_hi)])
    h_lo, h_hi = brute_hull(u)
    return math.dist(h_lo, h_hi), brute_diameter(u)


# ----------------------------------------------------------------- (3.25)-(3.27)


@MANY
@given(st.data())
def test_eq_3_25_box_membership_is_componentwise(data):
    """eq-3-25: [a, b] = {x | a <= x <= b} with <= component-wise; closed box."""
    (lo, hi), = data.draw(box_lists(min_n=1, max_n=1))
    k = len(lo)
    b = BoxUnion.box(lo, hi)
    assert (b.n, b.k) == (1, k)
    np.testing.assert_array_equal(b.lower[0], lo)
    np.testing.assert_array_equal(b.upper[0], hi)
    pts = probes([b], k, data.draw(seeds))
    got = b.contains(pts)
    want = [in_box(p, lo, hi) for p in pts]
    assert got.tolist() == want == ref_contains(pts, b)
    assert b.contains(np.array(lo)) and b.contains(np.array(hi))      # closed


@HALF
@given(st.data())
def test_eq_3_26_eq_3_27_union_membership_and_cover_independence(data):
    """eq-3-26, eq-3-27: a union is the set of points in some box of its cover; splitting a box
    into two sub-boxes (another cover of the same set) changes no set-level quantity."""
    u = data.draw(unions(min_n=1))
    seed = data.draw(seeds)
    pts = probes([u], u.k, seed)
    assert u.contains(pts).tolist() == ref_contains(pts, u)
    assert [in_union(p, u) for p in pts[:20]] == ref_contains(pts[:20], u)
    # another cover: split box 0 at a dyadic point of one axis
    i = 0
    j = data.draw(st.integers(0, u.k - 1))
    lo, hi = u.bounds[i, :, 0], u.bounds[i, :, 1]
    t = math.floor((lo[j] + hi[j]) / 2 * Q) / Q
    t = min(max(t, lo[j]), hi[j])
    left_hi, right_lo = hi.copy(), lo.copy()
    left_hi[j] = t
    right_lo[j] = t
    other = BoxUnion.from_boxes([(lo, left_hi), (right_lo, hi)] + boxes_of(u)[1:])
    assert other.n == u.n + 1
    assert other.contains(pts).tolist() == u.contains(pts).tolist()
    assert other.union_volume() == pytest.approx(u.union_volume(), abs=1e-12)
    assert other.diameter() == pytest.approx(u.diameter(), abs=1e-12)
    np.testing.assert_array_equal(other.hull().bounds, u.hull().bounds)


# ----------------------------------------------------------------- (3.28), (3.29)


@HALF
@given(st.data())
def test_eq_3_28_intersection_is_pointwise_and_and_pairwise_union(data):
    """eq-3-28: iota1 n iota2 = U_{I, J} (I n J): membership equals the AND of memberships,
    and the boxes are exactly the non-empty pairwise intersections (row-major order)."""
    a, b = data.draw(union_pairs())
    c = a.intersect(b)
    assert c.k == a.k
    pts = probes([a, b, c], a.k, data.draw(seeds))
    assert c.contains(pts).tolist() == (np.array(ref_contains(pts, a))
                                        & np.array(ref_contains(pts, b))).tolist()
    expected = []
    for lo1, hi1 in boxes_of(a):
        for lo2, hi2 in boxes_of(b):
            r = inter_box(lo1, hi1, lo2, hi2)
            if r is not None:
                expected.append(r)
    assert c.n == len(expected) <= a.n * b.n
    for (lo, hi), box in zip(expected, boxes_of(c)):
        np.testing.assert_array_equal(box[0], lo)
        np.testing.assert_array_equal(box[1], hi)
    assert (a & b) == c


@HALF
@given(st.data())
def test_eq_3_29_propagation_distributes_over_the_cover(data):
    """eq-3-29: d(D, iota) = U_{I in [iota]} d(D, I) for the intersection d = n and for the
    soft cut (both distributive in the union argument)."""
    d, iota = data.draw(union_pairs())
    lam = data.draw(lams)
    pts = probes([d, iota], d.k, data.draw(seeds))
    for op in (lambda x, y: x.intersect(y), lambda x, y: x.soft_cut(y, lam)):
        whole = op(d, iota).contains(pts)
        parts = np.zeros(len(pts), dtype=bool)
        for single in iota:
            parts |= op(d, single).contains(pts)
        assert whole.tolist() == parts.tolist()


def test_eq_3_28_dimension_mismatch_names_both_k():
    """eq-3-28: intersecting unions of different dimension is an error naming both k."""
    a = BoxUnion.box([0, 0], [1, 1])
    b = BoxUnion.box([0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match=r"k = 2.*k = 3"):
        a.intersect(b)
    with pytest.raises(ValueError, match="k = 3.*k = 2"):
        b.union(a)
    with pytest.raises(ValueError, match="dimension"):
        a.soft_cut(b, 0.5)


def test_eq_3_28_intersection_with_universe_and_empty():
    """eq-3-28: U is neutral and the empty union absorbing for n; unbounded universe allowed."""
    u = BoxUnion.universe([-np.inf, -np.inf], [np.inf, np.inf])
    a = BoxUnion.from_boxes([([0, 0], [1, 2]), ([3, -1], [4, 0])])
    np.testing.assert_array_equal(u.intersect(a).bounds, a.bounds)
    np.testing.assert_array_equal(a.intersect(u).bounds, a.bounds)
    e = BoxUnion.empty(2)
    assert a.intersect(e).is_empty and e.intersect(a).is_empty and e.intersect(e).is_empty
    assert a.intersect(e).k == 2
    assert u.union_volume() == math.inf and not u.is_bounded
    disjoint = BoxUnion.box([0, 0], [1, 1]).intersect(BoxUnion.box([2, 0], [3, 1]))
    assert disjoint.is_empty
    touching = BoxUnion.box([0, 0], [1, 1]).intersect(BoxUnion.box([1, 0], [3, 1]))
    assert touching.n == 1 and touching.union_volume() == 0.0   # closed boxes touch


# ----------------------------------------------------------------- soft cut (3.30)-(3.38)


@MANY
@given(st.data())
def test_eq_3_30_eq_3_32_soft_cut_of_boxes_is_the_minkowski_combination(data):
    """eq-3-30, eq-3-32: for boxes, d_lam(I, J) = I (1-lam) + J lam. Every combination
    (1-lam) a + lam b of a in I, b in J lies in the result, and its corners are such
    combinations (so the result is no larger than (3.30))."""
    (lo1, hi1), = data.draw(box_lists(min_n=1, max_n=1, k=2))
    (lo2, hi2), = data.draw(box_lists(min_n=1, max_n=1, k=2))
    lam = data.draw(lams)
    r = BoxUnion.box(lo1, hi1).soft_cut(BoxUnion.box(lo2, hi2), lam)
    assert r.n == 1
    np.testing.assert_array_equal(r.lower[0], [(1 - lam) * a + lam * b for a, b in zip(lo1, lo2)])
    np.testing.assert_array_equal(r.upper[0], [(1 - lam) * a + lam * b for a, b in zip(hi1, hi2)])
    rng = np.random.default_rng(data.draw(seeds))
    a = rng.uniform(lo1, hi1, size=(50, 2))
    b = rng.uniform(lo2, hi2, size=(50, 2))
    x = (1 - lam) * a + lam * b
    lo_r, hi_r = r.lower[0], r.upper[0]
    assert np.all(x >= lo_r - 1e-12) and np.all(x <= hi_r + 1e-12)
    # each corner of the result is the combination of the matching corners of I and J
    for pick in itertools.product((0, 1), repeat=2):
        ci = [hi1[j] if p else lo1[j] for j, p in enumerate(pick)]
        cj = [hi2[j] if p else lo2[j] for j, p in enumerate(pick)]
        corner = [(1 - lam) * ci[j] + lam * cj[j] for j in range(2)]
        assert r.contains(np.array(corner))


@HALF
@given(st.data())
def test_eq_3_31_soft_cut_is_conservative(data):
    """eq-3-31: x in A n B  =>  x = x(1-lam) + x lam in A n_lam B, i.e. A n B is a subset of the
    soft cut (checked on probe points and on all corners of the boxes of A n B)."""
    a, b = data.draw(union_pairs())
    lam = data.draw(lams)
    s = a.soft_cut(b, lam)
    cut = a.intersect(b)
    pts = probes([a, b, cut], a.k, data.draw(seeds))
    both = np.array(ref_contains(pts, a)) & np.array(ref_contains(pts, b))
    assert np.all(s.contains(pts)[both])
    if cut.n:
        assert s.contains(all_corners(cut)).all()


@HALF
@given(st.data())
def test_eq_3_33_to_eq_3_38_soft_cut_distributes_over_union(data):
    """eq-3-33, eq-3-34, eq-3-35, eq-3-36, eq-3-37, eq-3-38: d_lam(A u B, C) =
    d_lam(A, C) u d_lam(B, C), checked pointwise against an independent brute force over box
    pairs; the same in the second argument (the remark after (3.33))."""
    k = data.draw(st.integers(1, 3))
    a, b, c = (data.draw(unions(k=k, max_n=3)) for _ in range(3))
    lam = data.draw(lams)
    pts = probes([a, b, c], k, data.draw(seeds), m=100)
    lhs = a.union(b).soft_cut(c, lam).contains(pts)
    rhs = a.soft_cut(c, lam).contains(pts) | b.soft_cut(c, lam).contains(pts)
    brute = soft_cut_brute(pts, a.union(b), c, lam)
    assert lhs.tolist() == rhs.tolist() == brute
    lhs2 = c.soft_cut(a | b, lam).contains(pts)
    rhs2 = c.soft_cut(a, lam).contains(pts) | c.soft_cut(b, lam).contains(pts)
    assert lhs2.tolist() == rhs2.tolist()
    assert a.union(b).soft_cut(c, lam).n == (a.n + b.n) * c.n


def test_eq_3_32_soft_cut_end_points_and_lambda_check():
    """eq-3-32: lam = 0 gives A, lam = 1 gives B (per pair); lam outside [0, 1] is an error."""
    a = BoxUnion.from_boxes([([0, 0], [1, 1]), ([5, 5], [6, 7])])
    b = BoxUnion.box([10, -2], [12, -1])
    np.testing.assert_array_equal(a.soft_cut(b, 0.0).bounds, a.bounds)
    np.testing.assert_array_equal(a.soft_cut(b, 1.0).bounds, np.repeat(b.bounds, 2, axis=0))
    half = a[0].soft_cut(b, 0.5)
    np.testing.assert_array_equal(half.bounds[0], [[5, 6.5], [-1, 0]])
    for bad in (-0.1, 1.5, math.nan, math.inf):
        with pytest.raises(ValueError, match="lam"):
            a.soft_cut(b, bad)
    assert a.soft_cut(BoxUnion.empty(2), 0.3).is_empty
    assert BoxUnion.empty(2).soft_cut(a, 0.3).is_empty


# ----------------------------------------------------------------- Def. 3.4.2, hull


@MANY
@given(st.data())
def test_def_3_4_2_projection_interval_is_min_max_of_samples(data):
    """def-3-4-2: I_v(M) = [min pi_v(M), max pi_v(M)] -- against dense samples of M (a grid of
    5^k points in every box, which includes the corners) and uniform samples inside."""
    u = data.draw(unions(min_n=1))
    rng = np.random.default_rng(data.draw(seeds))
    samples = []
    t = np.linspace(0.0, 1.0, 5)
    for lo, hi in boxes_of(u):
        grids = np.meshgrid(*[lo[j] + t * (hi[j] - lo[j]) for j in range(u.k)], indexing="ij")
        samples.append(np.stack([g.ravel() for g in grids], axis=1))
        samples.append(rng.uniform(lo, hi, size=(20, u.k)))
    s = np.concatenate(samples)
    assert u.contains(s).all()
    pb = u.projection_box()
    for var in range(u.k):
        a, b = u.project(var)
        assert (a, b) == (s[:, var].min(), s[:, var].max())
        assert (pb[var, 0], pb[var, 1]) == (a, b)


def test_def_3_4_2_projection_of_empty_and_bad_var():
    """def-3-4-2: the projection of the empty set is empty (None); var must be an axis."""
    e = BoxUnion.empty(3)
    assert e.project(1) is None and e.projection_box() is None
    u = BoxUnion.box([0, 1], [2, 3])
    assert u.project(1) == (1.0, 3.0)
    for bad in (-1, 2, 0.5, True):
        with pytest.raises(ValueError, match="var"):
            u.project(bad)


@HALF
@given(st.data())
def test_def_3_4_3_eq_3_39_eq_3_40_hull_contains_parts_and_is_minimal(data):
    """def-3-4-3, eq-3-39, eq-3-40: H_I(C) is the smallest box containing every box of the set
    C: it contains all corners, each of its 2k faces touches one of the parts, and it lies in
    any other box D containing all parts; it equals the product of the projection intervals
    (Satz 3.4.1 (2))."""
    u = data.draw(unions())
    h = u.hull()
    if u.is_empty:
        assert h.is_empty and h.k == u.k
        return
    assert h.n == 1
    assert h.contains(all_corners(u)).all()
    lo, hi = brute_hull(u)
    np.testing.assert_array_equal(h.lower[0], lo)
    np.testing.assert_array_equal(h.upper[0], hi)
    for j in range(u.k):
        assert np.any(u.lower[:, j] == h.lower[0, j]) and np.any(u.upper[:, j] == h.upper[0, j])
    # any box D containing all parts contains H: grow H by random non-negative margins
    rng = np.random.default_rng(data.draw(seeds))
    d_lo = np.array(lo) - rng.integers(0, 3, u.k) / Q
    d_hi = np.array(hi) + rng.integers(0, 3, u.k) / Q
    assert np.all(d_lo <= h.lower[0]) and np.all(h.upper[0] <= d_hi)
    np.testing.assert_array_equal(u.projection_box(), h.bounds[0])


@HALF
@given(st.data())
def test_eq_3_42_interval_hull_union(data):
    """eq-3-42: A u_I B := H_I(A, B); intervals are closed under u_I; if A u B is an interval
    (a box cut in two) then A u_I B = A u B."""
    a, b = data.draw(union_pairs(min_n=1, max_n=3))
    h = hull_union(a, b)
    assert h.n == 1
    lo, hi = brute_hull(a.union(b))
    np.testing.assert_array_equal(h.bounds[0], np.stack((lo, hi), axis=-1))
    assert hull_union(a, b) == hull_union(b, a)
    # a box split into two halves: the hull is the box itself
    (blo, bhi), = data.draw(box_lists(k=a.k, min_n=1, max_n=1))
    j = data.draw(st.integers(0, a.k - 1))
    t = data.draw(st.integers(int(blo[j] * Q), int(bhi[j] * Q))) / Q
    left_hi = list(bhi)
    right_lo = list(blo)
    left_hi[j] = t
    right_lo[j] = t
    hh = hull_union(BoxUnion.box(blo, left_hi), BoxUnion.box(right_lo, bhi))
    np.testing.assert_array_equal(hh.bounds, BoxUnion.box(blo, bhi).bounds)
    assert hull_union(a, BoxUnion.empty(a.k)) == a.hull()


# ----------------------------------------------------------------- measures


@HALF
@given(st.data())
def test_union_volume_exact_against_inclusion_exclusion(data):
    """eq-3-26 (measure of the union, the 'area' Amb of fig. 3.6): coordinate compression
    equals inclusion-exclusion over all subsets of boxes; for two boxes |A|+|B|-|A n B|."""
    u = data.draw(unions(max_n=5))
    assert u.union_volume() == pytest.approx(incl_excl_volume(u), rel=1e-12, abs=1e-12)
    assert u.volume("union") == u.union_volume()
    assert u.volume("sum") == pytest.approx(sum(box_vol(lo, hi) for lo, hi in boxes_of(u)))
    assert u.union_volume() <= u.volume("sum") + 1e-12
    if u.n >= 2:
        two = u[:2]
        (l1, h1), (l2, h2) = boxes_of(two)
        i = inter_box(l1, h1, l2, h2)
        want = box_vol(l1, h1) + box_vol(l2, h2) - (box_vol(*i) if i else 0.0)
        assert two.union_volume() == pytest.approx(want, rel=1e-12, abs=1e-12)


@SOME
@given(unions(k=2, min_n=1, max_n=6, min_width=1), seeds)
def test_union_volume_against_monte_carlo(u, seed):
    """eq-3-26: union_volume against a Monte-Carlo estimate inside the hull (generous 5 sigma
    tolerance, 20000 samples)."""
    rng = np.random.default_rng(seed)
    lo, hi = brute_hull(u)
    m = 20_000
    pts = rng.uniform(lo, hi, size=(m, 2))
    hv = box_vol(lo, hi)
    assert u.contains(pts[:2000]).tolist() == ref_contains(pts[:2000], u)
    p = u.contains(pts).mean()
    sigma = math.sqrt(max(p * (1 - p), 1e-4) / m)
    assert u.union_volume() / hv == pytest.approx(p, abs=5 * sigma + 1e-3)


@HALF
@given(unions())
def test_eq_3_14_diameter_against_corner_brute_force(u):
    """Amb (3.14) of the union under the Euclidean metric equals the largest distance between
    two corners of its boxes; Amb(empty) = -1."""
    assert u.diameter() == pytest.approx(brute_diameter(u), rel=1e-12, abs=1e-12)
    assert u.amb("diameter") == u.diameter()
    if u.is_empty:
        assert u.diameter() == -1.0 and u.amb("area") == -1.0


@HALF
@given(st.data())
def test_cor_3_4_1_hull_is_at_least_as_ambiguous(data):
    """cor-3-4-1: Amb(H_I(A, B)) >= Amb(A u B) for the area and the diameter measure (computed
    by the references); hence enlargement_factor >= 1 and the caption's fraction <= 1."""
    a, b = data.draw(union_pairs(min_n=1, max_n=2))
    u = a.union(b)
    lo, hi = brute_hull(u)
    assert box_vol(lo, hi) >= incl_excl_volume(u) - 1e-12
    assert math.dist(lo, hi) >= brute_diameter(u) - 1e-12
    for measure in ("area", "diameter"):
        assert hull_union(a, b).amb(measure) >= u.amb(measure) - 1e-12
        f = enlargement_factor(a, b, measure)
        g = caption_factor(a, b, measure)
        assert f >= 1.0 - 1e-12
        assert 0.0 <= g <= 1.0 + 1e-12
        if math.isfinite(f) and g > 0:
            assert f * g == pytest.approx(1.0)


def test_fig_3_6_ratio_direction():
    """eq-3-41, cor-3-4-1: the values printed in fig. 3.6 (1.25, 1.0, 1.12, 2.0) are >= 1, so
    they are Amb(H)/Amb(A u B) of (3.41); the caption's Amb(A u B)/Amb(H) can never exceed 1.
    Two configurations reproduce 2.0 and 1.0 with the area measure."""
    a = BoxUnion.box([0, 0], [1, 1])
    far = BoxUnion.box([1, 1], [2, 2])              # diagonal neighbour: hull area 4, union 2
    assert enlargement_factor(a, far, "area") == 2.0
    assert caption_factor(a, far, "area") == 0.5
    nested = BoxUnion.box([0.25, 0.25], [0.75, 0.5])
    assert enlargement_factor(a, nested, "area") == 1.0
    side = BoxUnion.box([1, 0], [1.25, 1])          # adjacent, aligned: hull = union
    assert enlargement_factor(a, side, "area") == 1.0
    ratio, merges = merge_condition(a, far, 2.0, "area")
    assert (ratio, merges) == (2.0, True)
    assert merge_condition(a, far, 1.99, "area") == (2.0, False)


# ----------------------------------------------------------------- (3.41), Algorithm 3


@MANY
@given(st.data())
def test_eq_3_41_merge_condition_against_reference(data):
    """eq-3-41: merge_condition(A, B, delta) is Amb(H(A, B)) <= delta Amb(A u B), with the
    ratio of the references (area by inclusion-exclusion, diameter by corners)."""
    (c_lo, c_hi), (d_lo, d_hi) = data.draw(box_lists(min_n=2, max_n=2))
    delta = data.draw(st.sampled_from([1.0, 1.1, 1.25, 1.5, 2.0, 4.0]))
    a, b = BoxUnion.box(c_lo, c_hi), BoxUnion.box(d_lo, d_hi)
    for measure, ref in (("area", amb_area_pair), ("diameter", amb_diam_pair)):
        h, u = ref(c_lo, c_hi, d_lo, d_hi)
        ratio, merges = merge_condition(a, b, delta, measure)
        if u > 0:
            assert ratio == pytest.approx(h / u, rel=1e-9)
            if abs(h - delta * u) > 1e-9 * max(1.0, h):
                assert merges == (h <= delta * u)
        elif h == 0:
            assert ratio == 1.0 and merges
        else:
            assert ratio == math.inf and not merges


def check_merge(u: BoxUnion, delta: float, measure: str, seed: int) -> BoxUnion:
    """Shared guarantees of Algorithm 3 as implemented (alg-3, eq-3-41)."""
    log: list = []
    out = u.merge(delta, measure, log=log)
    assert out.k == u.k
    assert out.n <= u.n                                          # count never increases
    assert out.n == u.n - len(log)                               # one box less per merge
    pts = probes([u], u.k, seed, m=100)
    inside = u.contains(pts)
    assert out.contains(pts)[inside].all()                       # U C subset U C_hat
    if u.n:
        assert out.contains(all_corners(u)).all()
    ref = amb_area_pair if measure == "area" else amb_diam_pair
    for c, d in log:                                             # (3.41) at merge time
        h, un = ref(c[:, 0], c[:, 1], d[:, 0], d[:, 1])
        assert h <= delta * un * (1 + 1e-9) + 1e-12
    # the output boxes are pairwise non-mergeable
    for (l1, h1), (l2, h2) in itertools.combinations(boxes_of(out), 2):
        h, un = ref(l1, h1, l2, h2)
        assert h > delta * un * (1 - 1e-9)
    return out


@HALF
@given(unions(max_n=6), st.sampled_from([1.0, 1.25, 1.5, 2.0, 3.0]),
       st.sampled_from(["area", "diameter"]), seeds)
def test_alg_3_merge_covers_respects_delta_and_reduces(u, delta, measure, seed):
    """alg-3, eq-3-41: the merged set covers the input, has no more boxes, every merge met
    (3.41) when made, and no pair of output boxes satisfies (3.41) any more."""
    check_merge(u, delta, measure, seed)


@HALF
@given(unions(max_n=6), st.sampled_from([1.0, 1.5, 2.0]),
       st.sampled_from(["area", "diameter"]))
def test_alg_3_merge_is_idempotent(u, delta, measure):
    """alg-3: the last pass found nothing to merge, so merging again with the same delta
    returns exactly the same boxes in the same order."""
    once = u.merge(delta, measure)
    log: list = []
    twice = once.merge(delta, measure, log=log)
    assert log == [] and twice == once


@HALF
@given(unions(max_n=6, min_width=1), seeds)
def test_alg_3_delta_one_area_merges_only_when_hull_is_the_union(u, seed):
    """alg-3, eq-3-41, def-3-4-3: with delta = 1 and the area measure two (non-degenerate) boxes
    merge only if H_I(C, D) = C u D, e.g. nested or exactly adjacent and aligned boxes -- so the
    merged set is the same point set as the input."""
    log: list = []
    out = u.merge(1.0, "area", log=log)
    rng = np.random.default_rng(seed)
    for c, d in log:
        h, un = amb_area_pair(c[:, 0], c[:, 1], d[:, 0], d[:, 1])
        assert h == un
        pair = BoxUnion(np.stack((c, d)))
        pts = rng.uniform(np.minimum(c[:, 0], d[:, 0]), np.maximum(c[:, 1], d[:, 1]),
                          size=(100, u.k))
        assert pair.contains(pts).all()
    pts = probes([u, out], u.k, seed)
    assert out.contains(pts).tolist() == u.contains(pts).tolist()
    assert out.union_volume() == pytest.approx(u.union_volume(), abs=1e-12)


def test_alg_3_examples_nested_adjacent_far():
    """alg-3: nested and adjacent-aligned boxes merge at delta = 1; far apart boxes merge only
    for a large delta; a huge delta merges everything into the hull."""
    nested = BoxUnion.from_boxes([([0, 0], [4, 4]), ([1, 1], [2, 2])])
    np.testing.assert_array_equal(nested.merge(1.0).bounds, [[[0, 4], [0, 4]]])
    adjacent = BoxUnion.from_boxes([([0, 0], [1, 1]), ([1, 0], [3, 1]), ([3, 0], [3.5, 1])])
    np.testing.assert_array_equal(adjacent.merge(1.0).bounds, [[[0, 3.5], [0, 1]]])
    far = BoxUnion.from_boxes([([0, 0], [1, 1]), ([9, 9], [10, 10])])  # hull 100, union 2
    assert far.merge(49.0).n == 2 and far.merge(50.0).n == 1
    assert far.merge(1.0, "diameter").n == 1   # diagonal: hull diagonal = union diameter
    many = BoxUnion.from_boxes([([i, (i * 7) % 5], [i + 1, (i * 7) % 5 + 1]) for i in range(8)])
    assert many.merge(1e6) == many.hull()
    assert BoxUnion.empty(2).merge(2.0).is_empty
    one = BoxUnion.box([0], [1])
    assert one.merge(1.0) == one


def test_alg_3_as_printed_never_runs():
    """alg-3: as printed (changed <- false before 'while changed = true') the loop body never
    runs and the input comes back unchanged; forced to start, the printed loop stops at the
    first box that absorbs nothing, while merge() keeps passing until nothing merges."""
    x = BoxUnion.from_boxes([([0, 0], [1, 1]), ([10, 10], [11, 11]), ([10, 11], [11, 12])])
    assert algorithm3_printed(x, 1.0) == x
    forced = algorithm3_printed(x, 1.0, changed_init=True)
    assert forced.n == 3                       # first box merges nothing -> loop ends
    assert x.merge(1.0).n == 2
    y = BoxUnion.from_boxes([([10, 10], [11, 11]), ([10, 11], [11, 12]), ([0, 0], [1, 1])])
    assert algorithm3_printed(y, 1.0, changed_init=True).n == 2


def test_alg_3_bad_delta_and_measure():
    """alg-3, eq-3-41: delta < 1 (or not finite) and unknown measures are errors."""
    u = BoxUnion.from_boxes([([0, 0], [1, 1]), ([1, 0], [2, 1])])
    for bad in (0.99, 0.0, -2.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="delta"):
            u.merge(bad)
        with pytest.raises(ValueError, match="delta"):
            merge_condition(u[0], u[1], bad)
    with pytest.raises(ValueError, match="measure"):
        u.merge(1.5, "volume")
    with pytest.raises(ValueError, match="measure"):
        enlargement_factor(u[0], u[1], "perimeter")


# ----------------------------------------------------------------- empty unions


def test_empty_union_is_first_class():
    """eq-3-26: the empty union (n = 0) works everywhere."""
    e = BoxUnion.empty(2)
    a = BoxUnion.box([0, 0], [1, 1])
    assert e.n == 0 and e.k == 2 and e.is_empty and len(e) == 0
    assert e.lower.shape == (0, 2) and e.widths.shape == (0, 2) and e.centres.shape == (0, 2)
    assert e.contains(np.zeros((3, 2))).tolist() == [False] * 3
    assert not e.contains([0.0, 0.0])
    assert e.diameter() == -1.0 and e.union_volume() == 0.0 and e.volume() == 0.0
    assert e.hull().is_empty and e.merge(1.5).is_empty
    assert e.union(a) == a and a.union(e) == a
    assert e.translate([1, 2]).is_empty and e.scale_about_centre(2).is_empty
    assert e.enlarge(1.0).is_empty
    assert [len(r) for r in e.as_rectangles()] == [0, 0, 0, 0]
    assert BoxUnion.from_boxes([], k=3).k == 3
    assert enlargement_factor(e, e) == 1.0 and merge_condition(e, e, 1.0) == (1.0, True)
    assert hull_union(e, e).is_empty


# ----------------------------------------------------------------- transformations


@MANY
@given(unions(min_n=1), st.integers(0, 12).map(lambda i: i / 4), seeds)
def test_translate_scale_enlarge(u, f, seed):
    """Helpers of chapter 4 ((4.33) grows boxes about their centres): translate shifts,
    scale_about_centre keeps the centres and scales the widths, enlarge adds a margin."""
    rng = np.random.default_rng(seed)
    off = rng.integers(-8, 9, u.k) / Q
    t = u.translate(off)
    np.testing.assert_array_equal(t.lower, u.lower + off)
    np.testing.assert_array_equal(t.upper, u.upper + off)
    s = u.scale_about_centre(f)
    np.testing.assert_allclose(s.centres, u.centres, atol=1e-12)
    np.testing.assert_allclose(s.widths, f * u.widths, atol=1e-12)
    if f >= 1:
        assert s.contains(all_corners(u)).all()
    m = abs(float(off[0]))
    g = u.enlarge(m)
    np.testing.assert_array_equal(g.lower, u.lower - m)
    np.testing.assert_array_equal(g.upper, u.upper + m)


def test_as_rectangles_and_properties():
    """Convenience accessors for k = 2."""
    u = BoxUnion.from_boxes([([0, 1], [2, 4]), ([-1, -1], [0, 0])])
    x, y, w, h = u.as_rectangles()
    assert x.tolist() == [0, -1] and y.tolist() == [1, -1]
    assert w.tolist() == [2, 1] and h.tolist() == [3, 1]
    np.testing.assert_array_equal(u.centres, [[1, 2.5], [-0.5, -0.5]])
    with pytest.raises(ValueError, match="k = 2"):
        BoxUnion.box([0], [1]).as_rectangles()
    assert u.bounds.flags.writeable is False
    with pytest.raises(ValueError):
        u.bounds[0, 0, 0] = 5.0


# ----------------------------------------------------------------- bad input


def test_bad_input_raises_naming_the_argument():
    """eq-3-25, eq-3-27: invalid bounds are rejected with a ValueError naming the argument."""
    with pytest.raises(ValueError, match=r"bounds: box 1 has lower > upper on axis 0"):
        BoxUnion([[[0, 1], [0, 1]], [[2, 1], [0, 1]]])
    with pytest.raises(ValueError, match="bounds.*NaN"):
        BoxUnion([[[0, math.nan]]])
    with pytest.raises(ValueError, match="bounds.*finite"):
        BoxUnion([[[0, math.inf]]])
    with pytest.raises(ValueError, match=r"bounds.*shape \(n, k, 2\)"):
        BoxUnion(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="bounds.*shape"):
        BoxUnion(np.zeros((2, 3, 3)))
    with pytest.raises(ValueError, match="lower must be <= upper"):
        BoxUnion.box([0, 2], [1, 1])
    with pytest.raises(ValueError, match="lower"):
        BoxUnion.box([0, math.nan], [1, 1])
    with pytest.raises(ValueError, match="k = 2 and k = 3"):
        BoxUnion.box([0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="k must be"):
        BoxUnion.empty(0)
    with pytest.raises(ValueError, match="pass k"):
        BoxUnion.from_boxes([])
    with pytest.raises(ValueError, match=r"boxes\[1\]"):
        BoxUnion.from_boxes([([0], [1]), ([2], [1])])
    with pytest.raises(ValueError, match="same dimension"):
        BoxUnion.from_boxes([([0], [1]), ([0, 0], [1, 1])])
    with pytest.raises(ValueError, match="bounds"):
        BoxUnion.universe([np.inf], [np.inf])
    u = BoxUnion.box([0, 0], [1, 1])
    with pytest.raises(ValueError, match="points"):
        u.contains(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="points"):
        u.contains([[0.0, math.nan]])
    with pytest.raises(ValueError, match="factor"):
        u.scale_about_centre(-1.0)
    with pytest.raises(ValueError, match="offset"):
        u.translate([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="margin"):
        u.enlarge(-0.6)
    with pytest.raises(ValueError, match="kind"):
        u.volume("max")
    with pytest.raises(ValueError, match="other"):
        u.intersect([[0, 1], [0, 1]])
