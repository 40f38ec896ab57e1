"""Tests of :mod:`worldmodel.localization.percept_constraints` -- thesis §4.1 "Perzept-Constraints".

Every test names the ledger ids it covers. The references are computed independently of the
code under test: percepts are produced from a true pose by transforming the landmark (or the
end points of a line) into robot coordinates with ``Pose2D.inverse()`` and building the
percept with ``LinePercept.from_points``; distances, bearings, distances of points to lines
and feet of perpendiculars are typed in from textbook geometry below; the sets are sampled
constructively (polar samples of rings, positions with the heading chosen so that the foot of
the perpendicular is seen at the measured angle) or by rejection.

Noise is drawn uniformly within ``±(1 - 1e-9) eps``: the exact predicates decide boundary
ties by floating-point rounding, so the true pose is kept a hair inside the tolerance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from worldmodel.localization import percept_constraints as pc
from worldmodel.core.field import AIBO_2005, SPL_2010, LineLandmark
from worldmodel.core.geometry import Pose2D
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Tolerances,
)

from ._refs import CHEAP, MEDIUM

TOL = Tolerances()                     # the defaults: 3.5 sigma of the simulator noise
INSIDE = 1.0 - 1e-9                    # noise stays strictly inside the tolerances
FIELDS = (SPL_2010, AIBO_2005)

# ----------------------------------------------------------------- references


def ref_wrap(a):
    """Angles to [-pi, pi) by the textbook formula (independent of normalize_angle)."""
    return np.mod(np.asarray(a, dtype=float) + math.pi, 2 * math.pi) - math.pi


def ref_view_of_point(pose, point):
    """Distance and bearing of a world point seen from ``pose`` via Pose2D.inverse() (A.5)."""
    local = Pose2D(*pose).inverse() @ np.asarray(point, dtype=float)
    return math.hypot(local[0], local[1]), math.atan2(local[1], local[0])


def ref_signed_side(line: LineLandmark, x, y):
    """Signed distance of points from the line through the landmark's end points (cross
    product with the direction p1 -> p2; positive to the left)."""
    p1, p2 = line.endpoints
    e = (p2 - p1) / np.linalg.norm(p2 - p1)
    return e[0] * (np.asarray(y) - p1[1]) - e[1] * (np.asarray(x) - p1[0])


def ref_foot_direction(line: LineLandmark, x, y):
    """World direction from the positions (x, y) to the feet of their perpendiculars."""
    p1, p2 = line.endpoints
    e = (p2 - p1) / np.linalg.norm(p2 - p1)
    s = (np.asarray(x) - p1[0]) * e[0] + (np.asarray(y) - p1[1]) * e[1]
    qx, qy = p1[0] + s * e[0], p1[1] + s * e[1]
    return np.arctan2(qy - y, qx - x)


def ref_line_percept(pose, line: LineLandmark, f1: float, f2: float) -> LinePercept:
    """The sub-segment [f1, f2] (fractions of the landmark from p1 to p2) seen from ``pose``."""
    inv = Pose2D(*pose).inverse()
    p1, p2 = line.endpoints
    q1 = inv @ (p1 + f1 * (p2 - p1))
    q2 = inv @ (p1 + f2 * (p2 - p1))
    return LinePercept.from_points(q1, q2)


def noisy_line(percept: LinePercept, fr, tol: Tolerances = TOL) -> LinePercept:
    """Add noise ``fr[i] * eps`` (|fr| <= INSIDE) to each of the four parameters."""
    d = max(0.0, percept.d + fr[0] * tol.line_d)
    t = sorted((percept.t_min + fr[2] * tol.line_t, percept.t_max + fr[3] * tol.line_t))
    return LinePercept(d, percept.beta + fr[1] * tol.line_beta, t[0], t[1])


def noisy_landmark(colour, dist, bearing, fd, fb, tol: Tolerances = TOL) -> LandmarkPercept:
    """Noise on the distance within the measured-distance tolerance eps(d^) = a + r d^:
    d^ = d + n is admissible for n in [-(a + r d) / (1 + r), a + r d]; d^ is kept > 0 (if
    d + n <= 0 then d < a, and d^ = 1e-3 is within eps(d^) of d)."""
    a, r = tol.landmark_d, tol.landmark_d_relative
    n = fd * ((a + r * dist) if fd >= 0 else (a + r * dist) / (1 + r))
    return LandmarkPercept(colour, max(dist + n, 1e-3), bearing + fb * tol.landmark_beta)


def in_domain(field, x, y):
    return (np.abs(x) <= field.carpet_length / 2) & (np.abs(y) <= field.carpet_width / 2)


# ----------------------------------------------------------------- strategies

fracs = st.floats(-INSIDE, INSIDE, allow_nan=False)
unit = st.floats(0.0, 1.0, allow_nan=False)
seeds = st.integers(0, 2**32 - 1)


@st.composite
def field_poses(draw, field=SPL_2010, reach=None):
    hx, hy = field.carpet_length / 2, field.carpet_width / 2
    if reach is not None:
        hx, hy = min(hx, reach), min(hy, reach)
    return (draw(st.floats(-hx, hx)), draw(st.floats(-hy, hy)),
            draw(st.floats(-math.pi, math.pi)))


@st.composite
def sub_segments(draw):
    f1 = draw(st.floats(0.0, 0.95))
    f2 = draw(st.floats(f1 + 0.03, 1.0))
    return f1, f2


# ========================================================================= (4.1)-(4.9)

P_XY = (1200.0, -400.0)


def g_distance(pts):
    """The distance sensor (4.10) as a sensor model g (4.5), typed in."""
    return np.sqrt((pts[:, 0] - P_XY[0]) ** 2 + (pts[:, 1] - P_XY[1]) ** 2)


def g_bearing(pts):
    """The bearing sensor (corrected 4.11), not normalised."""
    return np.arctan2(P_XY[1] - pts[:, 1], P_XY[0] - pts[:, 0]) - pts[:, 2]


BOUNDS = np.array([[-3000.0, 3000.0], [-2000.0, 2000.0], [-math.pi, math.pi]])


@given(seeds)
@MEDIUM
def test_eq_4_2_to_4_9_sensor_model_form(seed):
    """eq-4-2, eq-4-3, eq-4-5, eq-4-6, eq-4-7, eq-4-8, eq-4-9: for the distance sensor model g,
    the set (4.8) -- in the space (x, y, alpha, w) with the relation f = g - w = 0 (4.7) and
    w in [w^ - eps, w^ + eps] (4.3) -- projects onto (x, y, alpha) as exactly the set of
    :func:`sensor_model_constraint` (the corrected (4.9)); the residual is g - w^."""
    rng = np.random.default_rng(seed)
    w_hat, eps = float(rng.uniform(500, 2500)), float(rng.uniform(20, 300))
    pts = rng.uniform(BOUNDS[:, 0], BOUNDS[:, 1], size=(400, 3))
    con = pc.sensor_model_constraint(g_distance, w_hat, eps, BOUNDS, 150.0)
    # (4.6)/(4.7): the only w with f(x, y, alpha, w) = 0 is w = g(x, y, alpha)
    w = np.hypot(pts[:, 0] - P_XY[0], pts[:, 1] - P_XY[1])
    in_4_8 = (w >= w_hat - eps) & (w <= w_hat + eps)       # exists w: f = 0 and (4.3)
    assert np.array_equal(con.contains(pts), in_4_8)
    np.testing.assert_allclose(pc.percept_residual(g_distance, w_hat, pts), w - w_hat,
                               rtol=0, atol=1e-9)
    # (4.2) is the limit eps -> 0: points with g = w^ exactly belong to every C^
    on = np.array([[P_XY[0] - w_hat, P_XY[1], 0.3]])          # inside BOUNDS
    assert con.contains(on).all()


def test_eq_4_9_angular_residual_wraps():
    """eq-4-9 for an angle sensor: residuals are wrapped to (-pi, pi] with ``angular=True``."""
    pose = np.array([[0.0, 0.0, 0.0]])
    raw = float(g_bearing(pose)[0])                  # atan2(-400, 1200) = -0.32
    w_hat = raw + 2 * math.pi - 0.01                 # the same angle up to 2 pi, off by 0.01
    assert pc.percept_residual(g_bearing, w_hat, pose[0], angular=True) == pytest.approx(0.01)
    assert pc.percept_residual(g_bearing, w_hat, pose[0]) == pytest.approx(0.01 - 2 * math.pi)
    con = pc.sensor_model_constraint(g_bearing, w_hat, 0.05, BOUNDS, 200.0, angular=True)
    assert con.contains(pose).all()
    con_raw = pc.sensor_model_constraint(g_bearing, raw + 0.01, 0.05, BOUNDS, 200.0)
    assert con_raw.contains(pose).all()


def test_eq_4_4_eq_4_9_printed_forms_differ():
    """eq-4-4, eq-4-8, eq-4-9 (errata): printed (4.9) |g - beta(v_i)| <= eps drops w^ and is
    not the set (4.8); printed (4.4) with beta(v_i) = w^ is (4.2), not (4.3)."""
    w_hat, eps = 1000.0, 50.0
    x, y, alpha = P_XY[0] + 3000.0, P_XY[1], 0.0     # g = 3000, far from w^
    g = float(g_distance(np.array([[x, y, alpha]]))[0])
    assert g == 3000.0
    # extended point (x, y, alpha, w) with w = g: in printed (4.9), not in (4.8)
    w = g
    printed_4_9 = abs(g - w) <= eps
    in_4_8 = (g - w == 0) and (w_hat - eps <= w <= w_hat + eps)
    assert printed_4_9 and not in_4_8
    # w = g + eps / 2 with w^ = w: in printed (4.9) but f = g - w != 0 (4.7), so not in (4.8)
    w = g + eps / 2
    assert abs(g - w) <= eps and g - w != 0
    # the corrected (4.9) agrees with (4.8): the pose is rejected
    con = pc.sensor_model_constraint(g_distance, w_hat, eps, BOUNDS, 150.0)
    assert not con.contains(np.array([[x, y, alpha]])).any()
    # (4.4) printed: {f = 0} ∩ {w = w^}; take w = g = w^ + eps/2: in (4.3), not in printed (4.4)
    w = g = w_hat + eps / 2
    in_4_3 = (g - w == 0) and abs(w - w_hat) <= eps
    in_printed_4_4 = (g - w == 0) and w == w_hat
    assert in_4_3 and not in_printed_4_4


# ========================================================================= (4.10)-(4.13)


@given(field_poses(), st.sampled_from(SPL_2010.landmarks + AIBO_2005.landmarks))
@CHEAP
def test_eq_4_10_eq_4_11_distance_bearing_and_erratum(pose, lm):
    """eq-4-10, eq-4-11: distance and bearing agree with the landmark transformed into robot
    coordinates by Pose2D.inverse(); the printed (4.11) is off by pi."""
    d_ref, b_ref = ref_view_of_point(pose, lm.position)
    assume(d_ref > 1e-6)
    x, y, a = pose
    assert pc.landmark_distance(x, y, lm) == pytest.approx(d_ref, rel=1e-12, abs=1e-9)
    b = pc.landmark_bearing(x, y, a, lm)
    assert -math.pi < b <= math.pi
    assert abs(ref_wrap(b - b_ref)) < 1e-9
    printed = pc.landmark_bearing_printed(x, y, a, lm)
    assert abs(abs(ref_wrap(printed - b_ref)) - math.pi) < 1e-9


def test_eq_4_11_printed_example():
    """eq-4-11 (erratum), by hand: a robot at the origin looking along +x sees a landmark at
    (1000, 0) straight ahead (bearing 0); the printed formula gives atan2(0, -1000) = pi."""
    assert pc.landmark_bearing(0.0, 0.0, 0.0, (1000.0, 0.0)) == 0.0
    assert pc.landmark_bearing_printed(0.0, 0.0, 0.0, (1000.0, 0.0)) == pytest.approx(math.pi)
    # vectorised over poses
    out = pc.landmark_bearing(np.zeros(3), np.zeros(3), np.array([0.0, 0.5, -0.5]),
                              (1000.0, 0.0))
    np.testing.assert_allclose(out, [0.0, -0.5, 0.5])


@given(seeds)
@MEDIUM
def test_eq_4_12_distance_constraint_is_ring(seed):
    """eq-4-10, eq-4-12: the ring contains exactly the positions with |f_d - d| <= eps."""
    rng = np.random.default_rng(seed)
    lm = SPL_2010.landmarks[int(rng.integers(4))]
    d, eps = float(rng.uniform(0, 3000)), float(rng.uniform(10, 500))
    ring = pc.distance_constraint(lm, d, eps)
    assert ring.r_in == max(0.0, d - eps) and ring.r_out == d + eps
    pts = rng.uniform([-3350, -2350], [3350, 2350], size=(500, 2))
    ref = np.abs(np.hypot(pts[:, 0] - lm.x, pts[:, 1] - lm.y) - d) <= eps
    assert np.array_equal(ring.contains(pts), ref)


def test_eq_4_13_bearing_residual_is_wrapped():
    """eq-4-13: a bearing of 3.13 and a measurement of -3.13 differ by 0.023, not by 6.26."""
    lm = (1000.0, 0.0)
    alpha = -3.13                                     # bearing = 0 - (-3.13) = 3.13
    assert pc.landmark_bearing(0.0, 0.0, alpha, lm) == pytest.approx(3.13)
    r = pc.bearing_residual(0.0, 0.0, alpha, lm, -3.13)
    assert r == pytest.approx(6.26 - 2 * math.pi)
    pred = pc.bearing_predicate(lm, -3.13, 0.05)
    assert pred(np.array([[0.0, 0.0, alpha]])).all()
    assert not pred(np.array([[0.0, 0.0, alpha + 0.1]])).any()


@given(field_poses(), st.sampled_from(SPL_2010.landmarks), fracs, fracs)
@CHEAP
def test_eq_4_12_eq_4_13_truth_in_landmark_constraint_and_boxes(pose, lm, fd, fb):
    """eq-4-12, eq-4-13: a post percept computed from the true pose (plus noise within the
    tolerances) gives an exact constraint that holds at the truth and boxes that contain it;
    the boxes cover both posts of the goal and stay in the domain."""
    dist, bearing = ref_view_of_point(pose, lm.position)
    assume(dist > 1.0)
    percept = noisy_landmark(lm.colour, dist, bearing, fd, fb)
    assert pc.in_landmark_constraint(percept, lm, np.array(pose), TOL)
    boxes = pc.landmark_boxes(percept, SPL_2010, TOL)
    assert boxes.contains(np.array(pose))
    lo, hi = SPL_2010.domain
    assert np.all(boxes.lower >= lo) and np.all(boxes.upper <= hi)


@given(field_poses(AIBO_2005), st.sampled_from(AIBO_2005.landmarks), fracs, fracs)
@MEDIUM
def test_eq_4_12_eq_4_13_truth_in_pylon_boxes(pose, lm, fd, fb):
    """eq-4-12, eq-4-13 on the Aibo field (unique pylon colours), through percept_boxes."""
    dist, bearing = ref_view_of_point(pose, lm.position)
    assume(dist > 1.0)
    percept = noisy_landmark(lm.colour, dist, bearing, fd, fb)
    assert pc.in_landmark_constraint(percept, lm.position, np.array([pose]), TOL).all()
    assert pc.percept_boxes(percept, AIBO_2005, TOL, cell=150.0).contains(np.array(pose))


def ref_box_point_range(xl, xh, yl, yh, px, py):
    """Min and max distance from rectangles to a point: the distance to the clamped point and
    to the farthest of the four corners (arrays of rectangles)."""
    cx, cy = np.clip(px, xl, xh), np.clip(py, yl, yh)
    far = np.max([np.hypot(x - px, y - py) for x in (xl, xh) for y in (yl, yh)], axis=0)
    return np.hypot(cx - px, cy - py), far


@given(seeds, st.sampled_from([120.0, 200.0, 450.0]))
@MEDIUM
def test_eq_4_12_eq_4_13_landmark_boxes_conservative(seed, cell):
    """eq-4-12, eq-4-13: poses sampled constructively in the exact set (ring x bearing window,
    both posts of a goal) all lie in the boxes; no box is away from the ring."""
    rng = np.random.default_rng(seed)
    colour = ("blue", "yellow")[int(rng.integers(2))]
    percept = LandmarkPercept(colour, float(rng.uniform(50, 6000)),
                              float(rng.uniform(-math.pi, math.pi)))
    boxes = pc.landmark_boxes(percept, SPL_2010, TOL, cell=cell)
    eps_d = TOL.landmark_d + TOL.landmark_d_relative * percept.distance
    r_in, r_out = max(0.0, percept.distance - eps_d), percept.distance + eps_d
    for lm in SPL_2010.landmarks_of_colour(colour):
        m = 800
        r = r_in + (r_out - r_in) * rng.uniform(0, 1, m) * INSIDE
        th = rng.uniform(-math.pi, math.pi, m)
        x, y = lm.x - r * np.cos(th), lm.y - r * np.sin(th)   # direction robot -> P is th
        alpha = ref_wrap(th - percept.bearing - rng.uniform(-1, 1, m) * INSIDE * TOL.landmark_beta)
        ok = in_domain(SPL_2010, x, y)
        poses = np.stack((x, y, alpha), axis=-1)[ok]
        assert pc.in_landmark_constraint(percept, lm, poses, TOL).all()
        assert boxes.contains(poses).all()
    b = boxes.bounds
    assert np.all(-math.pi <= b[:, 2, 0]) and np.all(b[:, 2, 1] <= math.pi)
    near = np.zeros(boxes.n, dtype=bool)
    for lm in SPL_2010.landmarks_of_colour(colour):
        lo, hi = ref_box_point_range(b[:, 0, 0], b[:, 0, 1], b[:, 1, 0], b[:, 1, 1], lm.x, lm.y)
        near |= (lo <= r_out + 1e-6) & (hi >= r_in - 1e-6)
    assert near.all()


def test_landmark_boxes_cell_contains_landmark_gets_full_circle():
    """A cell that contains the post allows every heading (a robot next to the post)."""
    lm = SPL_2010.landmark("yellow post left")
    percept = LandmarkPercept("yellow", 10.0, 0.0)
    boxes = pc.landmark_boxes(percept, SPL_2010, TOL, cell=200.0)
    for a in np.linspace(-math.pi, math.pi, 13):
        assert boxes.contains(np.array([lm.x - 5.0, lm.y + 5.0, a]))


# ========================================================================= (4.17)-(4.30)

ALL_LINES = [(f, i) for f in FIELDS for i in range(len(f.lines))]


@given(st.sampled_from(ALL_LINES), st.data(), sub_segments(), st.tuples(fracs, fracs, fracs, fracs))
@CHEAP
def test_eq_4_17_eq_4_28_to_4_30_truth_in_line_constraint_and_boxes(fl, data, seg, fr):
    """eq-4-17, eq-4-28, eq-4-29, eq-4-30: a line percept computed independently from the true
    pose (a random sub-segment of a field line, plus noise within ±eps on every parameter)
    satisfies C_L at the truth; its boxes -- for that line and for the union over all lines
    of the field -- contain the true pose."""
    field, i = fl
    line = field.lines[i]
    pose = data.draw(field_poses(field))
    assume(abs(ref_signed_side(line, pose[0], pose[1])) > 1e-6)   # not on the line itself
    percept = noisy_line(ref_line_percept(pose, line, *seg), fr)
    assert pc.in_line_constraint(percept, line, np.array(pose), TOL)
    own = pc.line_boxes(percept, line, TOL, field.domain, pieces=3)
    assert own.contains(np.array(pose))
    allb = pc.line_percept_boxes(percept, field, TOL)
    assert allb.contains(np.array(pose))
    lo, hi = field.domain
    assert np.all(allb.lower >= lo) and np.all(allb.upper <= hi)


def test_eq_4_17_percept_without_noise_matches_local():
    """eq-4-17, eq-4-28 to eq-4-30 with zero noise: the full halfway line seen from (1000, 500,
    0.5) has d = 1000 and is in C_L even for tiny tolerances."""
    line = SPL_2010.lines[4]
    assert line.name == "halfway line"
    pose = (1000.0, 500.0, 0.5)
    percept = ref_line_percept(pose, line, 0.0, 1.0)
    assert percept.d == pytest.approx(1000.0)
    # the foot (0, 500) is behind-left: world direction pi, in robot coordinates pi - 0.5
    assert percept.beta == pytest.approx(math.pi - 0.5)
    tiny = Tolerances(line_d=1e-6, line_d_relative=0.0, line_beta=1e-9, line_t=1e-6)
    assert pc.in_line_constraint(percept, line, np.array(pose), tiny)
    assert not pc.in_line_constraint(percept, line, np.array([1000.0, 500.0, 0.6]), tiny)
    assert not pc.in_line_constraint(percept, line, np.array([1001.0, 500.0, 0.5]), tiny)
    # moving along the line shifts the foot, so the seen ends no longer fit within 1e-6
    assert not pc.in_line_constraint(percept, line, np.array([1000.0, 2500.0, 0.5]), tiny)


def _sample_in_boxes(rng, boxes: BoxUnion, per_box: int) -> np.ndarray:
    lo = np.repeat(boxes.lower, per_box, axis=0)
    hi = np.repeat(boxes.upper, per_box, axis=0)
    return lo + (hi - lo) * rng.uniform(0, 1, lo.shape)


AXIS_LINES = [(f, i) for f, i in ALL_LINES if f.lines[i].is_axis_parallel]
OBLIQUE_LINES = [(f, i) for f, i in ALL_LINES if not f.lines[i].is_axis_parallel]


@given(st.sampled_from(AXIS_LINES), st.data(), sub_segments(),
       st.tuples(fracs, fracs, fracs, fracs), seeds)
@MEDIUM
def test_eq_4_28_to_4_30_axis_parallel_boxes_are_exact(fl, data, seg, fr, seed):
    """eq-4-28, eq-4-29, eq-4-30: for axis-parallel lines the boxes are the exact set: random
    poses in the boxes satisfy C_L, and on random poses near the line (in the domain)
    membership in the boxes equals membership in C_L."""
    field, i = fl
    line = field.lines[i]
    pose = data.draw(field_poses(field))
    assume(abs(ref_signed_side(line, pose[0], pose[1])) > 1e-6)
    percept = noisy_line(ref_line_percept(pose, line, *seg), fr)
    boxes = pc.line_boxes(percept, line, TOL, field.domain)
    assert boxes.n >= 1
    rng = np.random.default_rng(seed)
    inside = _sample_in_boxes(rng, boxes, 300)
    off_line = np.abs(ref_signed_side(line, inside[:, 0], inside[:, 1])) > 1e-6
    assert pc.in_line_constraint(percept, line, inside[off_line], TOL).all()
    # around the line: the segment's bounding box grown by the largest band reach
    grow = percept.d + TOL.line_d + 300.0
    (x0, y0), (x1, y1) = line.endpoints.min(axis=0) - grow, line.endpoints.max(axis=0) + grow
    lo, hi = field.domain
    m = 6000
    probe = np.stack((rng.uniform(max(x0, lo[0]), min(x1, hi[0]), m),
                      rng.uniform(max(y0, lo[1]), min(y1, hi[1]), m),
                      rng.uniform(-math.pi, math.pi, m)), axis=-1)
    probe = np.concatenate((probe, inside[off_line]))
    # the poses on the line itself (g0 = 0) are left out: C_L takes s = +1 there, the boxes
    # cover the closure (on the Aibo field the carpet ends at the boundary lines, so such
    # degenerate boxes x = const occur)
    probe = probe[np.abs(ref_signed_side(line, probe[:, 0], probe[:, 1])) > 1e-6]
    exact = pc.in_line_constraint(percept, line, probe, TOL)
    assert np.array_equal(boxes.contains(probe), exact)


def test_eq_4_28_band_below_eps_meets_at_the_line():
    """eq-4-28: d^ < eps_d -- the distance bands of both sides start at the line (g0 = 0) and
    the boxes contain poses on either side, each with its own heading and shift."""
    line = SPL_2010.lines[4]                              # halfway line x = 0, beta = pi/2
    percept = LinePercept(50.0, 0.0, -300.0, 300.0)       # foot straight ahead, 50 mm
    boxes = pc.line_boxes(percept, line, TOL, SPL_2010.domain)
    # robot at x = -50 looking along +x (foot ahead) and at x = +50 looking along -x
    poses = np.array([[-50.0, 0.0, 0.0], [50.0, 0.0, math.pi], [-5.0, 100.0, 0.1],
                      [5.0, 100.0, math.pi - 0.1]])
    assert pc.in_line_constraint(percept, line, poses, TOL).all()
    assert boxes.contains(poses).all()
    assert not boxes.contains(np.array([[-50.0, 0.0, math.pi], [250.0, 0.0, math.pi]])).any()
    xs = sorted({tuple(b) for b in boxes.bounds[:, 0, :].tolist()})
    assert xs[0][1] == pytest.approx(0.0, abs=1e-9) and xs[1][0] == pytest.approx(0.0, abs=1e-9)


@given(st.sampled_from(OBLIQUE_LINES), st.data(), sub_segments(),
       st.tuples(fracs, fracs, fracs, fracs), st.sampled_from([1, 2, 4, 8]), seeds)
@MEDIUM
def test_eq_4_28_to_4_30_oblique_boxes_conservative(fl, data, seg, fr, pieces, seed):
    """eq-4-28, eq-4-29, eq-4-30 for the centre-circle chords: poses of the exact set (positions
    near the chord, heading such that the foot of the perpendicular is seen within eps_beta of
    beta^, filtered by C_L) lie in the boxes; the boxes for ``pieces`` parts lie in those for
    one part."""
    field, i = fl
    line = field.lines[i]
    pose = data.draw(field_poses(field, reach=1500.0))
    assume(abs(ref_signed_side(line, pose[0], pose[1])) > 1e-6)
    percept = noisy_line(ref_line_percept(pose, line, *seg), fr)
    boxes = pc.line_boxes(percept, line, TOL, field.domain, pieces=pieces)
    assert boxes.contains(np.array(pose))
    rng = np.random.default_rng(seed)
    mid = line.endpoints.mean(axis=0)
    reach = percept.d + TOL.line_d + line.length + 2 * TOL.line_t + 100.0
    m = 20000
    x = rng.uniform(mid[0] - reach, mid[0] + reach, m)
    y = rng.uniform(mid[1] - reach, mid[1] + reach, m)
    alpha = ref_wrap(ref_foot_direction(line, x, y) - percept.beta
                     - rng.uniform(-1, 1, m) * INSIDE * TOL.line_beta)
    probe = np.stack((x, y, alpha), axis=-1)[in_domain(field, x, y)]
    exact = probe[pc.in_line_constraint(percept, line, probe, TOL)]
    assert boxes.contains(exact).all()
    one = pc.line_boxes(percept, line, TOL, field.domain, pieces=1)
    for b in boxes.bounds:
        assert np.any(np.all((one.lower <= b[:, 0]) & (b[:, 1] <= one.upper), axis=1))


def test_eq_4_30_too_long_segment_gives_no_boxes():
    """eq-4-30: a seen segment longer than the landmark plus 2 eps_t fits no chord."""
    chord = SPL_2010.lines[-1]
    assert chord.kind == "circle"
    long = LinePercept(500.0, 0.3, 0.0, chord.length + 2 * TOL.line_t + 1.0)
    assert pc.line_boxes(long, chord, TOL, SPL_2010.domain).n == 0
    fits = LinePercept(500.0, 0.3, 0.0, chord.length + 2 * TOL.line_t - 1.0)
    assert pc.line_boxes(fits, chord, TOL, SPL_2010.domain).n >= 1


# ------------------------------------------------------------------ figure 4.4

FIG_LINE = LineLandmark(3.0, -0.3, -1.0, 2.0)
FIG_PERCEPT = LinePercept(2.0, 0.4, 0.5, 1.0)
FIG_TOL = Tolerances(line_d=0.2, line_d_relative=0.0, line_beta=0.1, line_t=0.2)


def test_fig_4_4_region_numbers():
    """eq-4-28, eq-4-30, figure 4.4: landmark (3, -0.3, -1, 2), percept d^ = 2, t^ = (0.5, 1),
    eps_d = eps_t = 0.2. By hand: the distance band is 1.8 <= |g0| <= 2.2. On the origin's side
    (s = +1) t' = (-1 - u, 2 - u), so -1 - u - 0.2 <= 0.5 and 1 <= 2 - u + 0.2 give
    u in [-1.7, 1.2]; on the far side t' = (u - 2, u + 1), so u in [-0.2, 2.7]. The allowed
    shift is 3 - 0.5 + 0.4 = 2.9 long on both sides."""
    plus, minus = pc.line_position_region(FIG_PERCEPT, FIG_LINE, FIG_TOL)
    assert plus.side == 1 and minus.side == -1
    np.testing.assert_allclose(plus.g0, (1.8, 2.2), atol=1e-12)
    np.testing.assert_allclose(minus.g0, (-2.2, -1.8), atol=1e-12)
    np.testing.assert_allclose(plus.u, (-1.7, 1.2), atol=1e-12)
    np.testing.assert_allclose(minus.u, (-0.2, 2.7), atol=1e-12)
    # corners, checked with the line through the end points (4.14): p = d eta + t nu
    eta, nu = np.array([math.sin(0.3), math.cos(0.3)]), np.array([math.cos(-0.3), math.sin(-0.3)])
    p1, p2 = 3 * eta - 1 * nu, 3 * eta + 2 * nu
    e = (p2 - p1) / np.linalg.norm(p2 - p1)
    origin_side = np.sign(e[0] * (0 - p1[1]) - e[1] * (0 - p1[0]))
    for side, g_want, u_want in ((plus, (1.8, 2.2), (-1.7, 1.2)),
                                 (minus, (1.8, 2.2), (-0.2, 2.7))):
        c = side.intersection
        dist = e[0] * (c[:, 1] - p1[1]) - e[1] * (c[:, 0] - p1[0])   # signed, left of p1->p2
        assert np.all(np.sign(dist) == side.side * origin_side)
        np.testing.assert_allclose(sorted(set(np.round(np.abs(dist), 12))), g_want, atol=1e-12)
        shift = (c - 3 * eta) @ nu                                   # foot parameter u
        np.testing.assert_allclose(sorted(set(np.round(shift, 12))), u_want, atol=1e-12)
        # the distance band and the shift band contain the intersection's corners
        band_d = np.abs(e[0] * (side.distance_band[:, 1] - p1[1])
                        - e[1] * (side.distance_band[:, 0] - p1[0]))
        np.testing.assert_allclose(sorted(set(np.round(band_d, 12))), g_want, atol=1e-12)
        band_u = (side.shift_band - 3 * eta) @ nu
        np.testing.assert_allclose(sorted(set(np.round(band_u, 12))), u_want, atol=1e-12)


def test_fig_4_4_region_interior_is_in_the_constraint():
    """eq-4-28 to eq-4-30, figure 4.4: positions inside each intersection, with the heading that
    makes the foot appear at beta^ (alpha = beta_L + s pi/2 - beta^), satisfy C_L; positions
    just outside the shift interval do not."""
    rng = np.random.default_rng(4)
    for side in pc.line_position_region(FIG_PERCEPT, FIG_LINE, FIG_TOL):
        c = side.intersection
        w = rng.dirichlet(np.ones(4), 200)
        pts = w @ c                                              # convex combinations
        alpha = -0.3 + side.side * math.pi / 2 - FIG_PERCEPT.beta
        poses = np.column_stack((pts, np.full(len(pts), alpha)))
        assert pc.in_line_constraint(FIG_PERCEPT, FIG_LINE, poses, FIG_TOL).all()
        nu = np.array([math.cos(-0.3), math.sin(-0.3)])
        mid = c.mean(axis=0)
        for du in (side.u[0] - 0.01, side.u[1] + 0.01):
            q = mid + (du - mid @ nu) * nu
            assert not pc.in_line_constraint(FIG_PERCEPT, FIG_LINE, np.array([*q, alpha]),
                                             FIG_TOL)


# ========================================================================= wrapping, dispatch


@given(seeds)
@CHEAP
def test_wrap_alpha_boxes_preserves_angles(seed):
    """Alpha intervals anywhere (width up to 8 > 2 pi) are mapped into [-pi, pi] without losing
    or adding angles (mod 2 pi), the position parts unchanged."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 6))
    b = np.zeros((n, 3, 2))
    b[:, :2, 0] = rng.uniform(-100, 0, (n, 2))
    b[:, :2, 1] = b[:, :2, 0] + rng.uniform(0, 50, (n, 2))
    b[:, 2, 0] = rng.uniform(-20, 20, n)
    widths = rng.choice([0.0, 0.1, 3.0, 6.0, 6.2, 6.3, 8.0], n) * rng.uniform(0.5, 1.0, n)
    b[:, 2, 1] = b[:, 2, 0] + widths
    out = pc.wrap_alpha_boxes(b)
    assert np.all(out.lower[:, 2] >= -math.pi) and np.all(out.upper[:, 2] <= math.pi)
    assert n <= out.n <= 2 * n
    for i in range(n):
        # samples strictly inside the original interval, mapped to [-pi, pi)
        a = b[i, 2, 0] + (b[i, 2, 1] - b[i, 2, 0]) * rng.uniform(1e-6, 1 - 1e-6, 50)
        pos = b[i, :2, 0] + (b[i, :2, 1] - b[i, :2, 0]) * 0.5
        pts = np.column_stack((np.tile(pos, (50, 1)), ref_wrap(a)))
        assert out.contains(pts).all()
    # and back: every angle of an output box is (mod 2 pi) in some original interval
    for (xl, xh), (yl, yh), (al, ah) in out.bounds:
        a = al + (ah - al) * rng.uniform(1e-6, 1 - 1e-6, 50)
        src = [j for j in range(n) if np.allclose(b[j, :2, 0], (xl, yl))
               and np.allclose(b[j, :2, 1], (xh, yh))]
        assert src
        ok = np.zeros(50, dtype=bool)
        for j in src:
            lo, hi = b[j, 2]
            k = np.ceil((lo - a) / (2 * math.pi))            # smallest shift a + 2 pi k >= lo
            ok |= a + 2 * math.pi * k <= hi + 1e-9
        assert ok.all()


def test_wrap_alpha_boxes_examples():
    """By hand: [3, 4] -> [3, pi] and [-pi, 4 - 2 pi]; [-7, -6] -> shifted by 2 pi; width 7 ->
    full circle; an empty array stays empty."""
    b = np.array([[[0, 1], [0, 1], [3.0, 4.0]],
                  [[0, 1], [0, 1], [-7.0, -6.0]],
                  [[0, 1], [0, 1], [0.0, 7.0]]])
    out = pc.wrap_alpha_boxes(b).bounds
    alphas = sorted(map(tuple, out[:, 2].round(12).tolist()))
    want = sorted([(3.0, round(math.pi, 12)), (round(-math.pi, 12), round(4 - 2 * math.pi, 12)),
                   (round(-7 + 2 * math.pi, 12), round(-6 + 2 * math.pi, 12)),
                   (round(-math.pi, 12), round(math.pi, 12))])
    assert alphas == want
    assert pc.wrap_alpha_boxes(np.zeros((0, 3, 2))).n == 0


def test_percept_boxes_dispatch():
    """percept_boxes hands line percepts to line_percept_boxes, landmark percepts to
    landmark_boxes (with their keyword arguments)."""
    lp = LinePercept(800.0, 0.2, -200.0, 300.0)
    assert pc.percept_boxes(lp, SPL_2010, TOL, pieces=2) == pc.line_percept_boxes(
        lp, SPL_2010, TOL, pieces=2)
    mp = LandmarkPercept("blue", 2000.0, -0.4)
    assert pc.percept_boxes(mp, SPL_2010, TOL, cell=300.0) == pc.landmark_boxes(
        mp, SPL_2010, TOL, cell=300.0)


def test_single_pose_gives_bool():
    """One (3,) pose gives a 0-d boolean equal to the (1, 3) result."""
    lm = SPL_2010.landmarks[0]                       # blue post at (-3000, -700)
    seen_from = np.array([-2000.0, -700.0, math.pi])  # 1000 mm in front, straight ahead
    mp = LandmarkPercept(lm.colour, 1000.0, 0.0)
    one = pc.in_landmark_constraint(mp, lm, seen_from, TOL)
    assert np.ndim(one) == 0 and bool(one)
    assert pc.in_landmark_constraint(mp, lm, seen_from[None], TOL).tolist() == [True]
    out = pc.in_line_constraint(LinePercept(10.0, 0.0, 0.0, 1.0), SPL_2010.lines[0],
                                np.zeros((5, 3)), TOL)
    assert out.shape == (5,) and out.dtype == bool


# ========================================================================= bad input

LM = SPL_2010.landmarks[0]
LP = LinePercept(500.0, 0.1, -100.0, 100.0)
MP = LandmarkPercept("blue", 1500.0, 0.2)
LINE = SPL_2010.lines[0]
DOM = SPL_2010.domain


def g_nan(pts):
    return np.full(len(pts), np.nan)


@pytest.mark.parametrize("call, name", [
    (lambda: pc.landmark_distance(np.nan, 0.0, LM), "x"),
    (lambda: pc.landmark_bearing(0.0, 0.0, np.inf, LM), "alpha"),
    (lambda: pc.landmark_bearing(0.0, 0.0, 0.0, "post"), "landmark"),
    (lambda: pc.landmark_distance(np.zeros(3), np.zeros(2), LM), "x and y"),
    (lambda: pc.distance_constraint(LM, -1.0, 10.0), "distance"),
    (lambda: pc.distance_constraint(LM, 100.0, 0.0), "eps"),
    (lambda: pc.bearing_residual(0.0, 0.0, 0.0, LM, np.nan), "bearing"),
    (lambda: pc.bearing_predicate(LM, 0.0, -0.1), "eps"),
    (lambda: pc.in_landmark_constraint(LP, LM, np.zeros(3), TOL), "percept"),
    (lambda: pc.in_landmark_constraint(MP, LM, np.zeros((4, 2)), TOL), "poses"),
    (lambda: pc.in_landmark_constraint(MP, LM, np.zeros(3), 0.1), "tol"),
    (lambda: pc.landmark_boxes(MP, SPL_2010, TOL, cell=0.0), "cell"),
    (lambda: pc.landmark_boxes(MP, SPL_2010, TOL, cell=np.nan), "cell"),
    (lambda: pc.landmark_boxes(LandmarkPercept("green", 100.0, 0.0), SPL_2010, TOL), "colour"),
    (lambda: pc.landmark_boxes(MP, "spl", TOL), "field"),
    (lambda: pc.in_line_constraint(LP, LINE, [[0.0, 0.0, np.nan]], TOL), "poses"),
    (lambda: pc.in_line_constraint(LP, LM, np.zeros(3), TOL), "landmark"),
    (lambda: pc.line_boxes(LP, LINE, TOL, DOM, pieces=0), "pieces"),
    (lambda: pc.line_boxes(LP, LINE, TOL, DOM, pieces=1.5), "pieces"),
    (lambda: pc.line_boxes(LP, LINE, TOL, (np.zeros(3),)), "domain"),
    (lambda: pc.line_boxes(LP, LINE, TOL, (np.ones(3), np.zeros(3))), "domain"),
    (lambda: pc.line_percept_boxes(LP, SPL_2010, "tol"), "tol"),
    (lambda: pc.line_position_region(LP, LINE, TOL, margin=-1.0), "margin"),
    (lambda: pc.percept_boxes(object(), SPL_2010, TOL), "percept"),
    (lambda: pc.wrap_alpha_boxes(np.zeros((2, 2, 2))), "bounds"),
    (lambda: pc.wrap_alpha_boxes(np.full((1, 3, 2), np.nan)), "bounds"),
    (lambda: pc.wrap_alpha_boxes([[[0, 1], [0, 1], [1, 0]]]), "bounds"),
    (lambda: pc.sensor_model_constraint(5, 1.0, 0.1, BOUNDS, 100.0), "g"),
    (lambda: pc.sensor_model_constraint(g_distance, 1.0, -0.1, BOUNDS, 100.0), "eps"),
    (lambda: pc.sensor_model_constraint(g_distance, np.nan, 0.1, BOUNDS, 100.0), "measured"),
    (lambda: pc.sensor_model_constraint(g_nan, 1.0, 0.1, BOUNDS, 1000.0), "g"),
    (lambda: pc.percept_residual(g_nan, 1.0, np.zeros((3, 3))), "g"),
    (lambda: pc.percept_residual(lambda p: np.zeros(2), 1.0, np.zeros((3, 3))), "g"),
    (lambda: pc.percept_residual(g_distance, 1.0, [[np.nan, 0.0, 0.0]]), "points"),
])
def test_bad_input_raises_naming_the_argument(call, name):
    """Bad input: ValueError naming the argument (never a silent NaN)."""
    with pytest.raises(ValueError, match=name):
        call()


def test_line_percept_boxes_batch_equals_union_of_line_boxes_eq_4_28_to_eq_4_30():
    """eq-4-28, eq-4-29, eq-4-30: the vectorised union over the field's lines has the same
    boxes as :func:`line_boxes` called line by line (an independent, scalar code path)."""

    rng = np.random.default_rng(77)
    tol = Tolerances()
    for fld in (SPL_2010, AIBO_2005):
        for _ in range(40):
            ln = fld.lines[rng.integers(len(fld.lines))]
            pose = rng.uniform(*fld.domain)
            t0, t1 = np.sort(rng.uniform(ln.t_min, ln.t_max, 2))
            q = Pose2D(*pose).inverse() @ ln.point(np.array([t0, max(t1, t0 + 1.0)]))
            per = LinePercept.from_points(q[0], q[1])
            for pieces in (1, 3):
                a = pc.line_percept_boxes(per, fld, tol, pieces=pieces)
                b = BoxUnion.from_boxes([pc.line_boxes(per, x, tol, fld.domain, pieces=pieces)
                                         for x in fld.lines], k=3)
                assert a.n == b.n
                if a.n:
                    ka = np.sort(a.bounds.reshape(a.n, -1), axis=0)
                    kb = np.sort(b.bounds.reshape(b.n, -1), axis=0)
                    np.testing.assert_allclose(ka, kb, atol=1e-6)
