"""Tests of :mod:`worldmodel.core.field` and :mod:`worldmodel.localization.percepts` -- the fields of chapter 4
and the geometry of line landmarks, thesis (4.1), (4.14)-(4.27).

The references are independent: a line seen from a pose is computed by transforming its end
points into robot coordinates with :meth:`Pose2D.inverse` (A.5) and measuring distances and
angles there with plain trigonometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worldmodel.core.field import (
    AIBO_2005, SPL_2010, LineLandmark, get_field, local_line_points,
)
from worldmodel.core.geometry import Pose2D
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Tolerances,
)

from ._refs import CHEAP

coord = st.floats(-3000, 3000)
angle = st.floats(-math.pi, math.pi)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _seen_from(p1, p2, pose: Pose2D):
    """Independent: the segment in robot coordinates -> (d, beta, t_min, t_max)."""
    a, b = pose.inverse() @ np.array([p1, p2])
    direction = b - a
    n = direction / np.linalg.norm(direction)
    # foot of the perpendicular from the origin (the robot) onto the line
    foot = a - (a @ n) * n
    d = float(np.linalg.norm(foot))
    beta = math.atan2(foot[1], foot[0])
    # local direction: the foot direction turned by -90 degrees
    u = np.array([math.sin(beta), -math.cos(beta)])
    ts = sorted((float((a - foot) @ u), float((b - foot) @ u)))
    return d, beta, ts[0], ts[1]


segment = st.tuples(coord, coord, coord, coord).filter(
    lambda s: math.hypot(s[2] - s[0], s[3] - s[1]) > 10)


@CHEAP
@given(segment)
def test_line_parameters_eq_4_14_eq_4_15_eq_4_16(s):
    """eq-4-14, eq-4-15, eq-4-16: g_L(t_min), g_L(t_max) are the end points, eta is the unit
    normal of nu, and every point of the segment satisfies eta^T p = d."""
    p1, p2 = np.array(s[:2]), np.array(s[2:])
    ln = LineLandmark.from_endpoints(p1, p2)
    np.testing.assert_allclose(ln.point(ln.t_min), p1, atol=1e-6)
    np.testing.assert_allclose(ln.point(ln.t_max), p2, atol=1e-6)
    assert abs(ln.eta @ ln.nu) < 1e-12
    np.testing.assert_allclose([np.linalg.norm(ln.eta), np.linalg.norm(ln.nu)], 1.0)
    # nu points from p1 to p2; eta is nu turned by +90 degrees (4.15)
    np.testing.assert_allclose(ln.nu, (p2 - p1) / np.linalg.norm(p2 - p1), atol=1e-12)
    np.testing.assert_allclose(ln.eta, [-ln.nu[1], ln.nu[0]], atol=1e-12)
    ts = np.linspace(ln.t_min, ln.t_max, 7)
    np.testing.assert_allclose(ln.point(ts) @ ln.eta, ln.d, atol=1e-6)
    assert abs(ln.length - np.linalg.norm(p2 - p1)) < 1e-6


@CHEAP
@given(segment, coord, coord)
def test_signed_distance_and_projection_eq_4_18_eq_4_19_eq_4_21(s, x, y):
    """eq-4-18, eq-4-19, eq-4-21: |g_0| is the distance to the infinite line (cross product);
    g_0 has the sign of d on the origin's side and the opposite sign on the other (for d > 0:
    negative exactly when the robot and the origin are on different sides, as the text says);
    q is the foot of the perpendicular."""
    p1, p2 = np.array(s[:2]), np.array(s[2:])
    ln = LineLandmark.from_endpoints(p1, p2)
    p = np.array([x, y])
    e = p2 - p1
    cross = lambda q: float(e[0] * (q[1] - p1[1]) - e[1] * (q[0] - p1[0]))
    dist = abs(cross(p)) / np.linalg.norm(e)
    g0 = float(ln.signed_distance(x, y))
    assert abs(abs(g0) - dist) < 1e-6
    if abs(cross(np.zeros(2))) > 1e-3 and dist > 1e-3:
        same_side = np.sign(cross(p)) == np.sign(cross(np.zeros(2)))
        if abs(ln.d) > 1e-3:
            assert (g0 > 0) == (same_side == (ln.d > 0))
    q = ln.projection(x, y)
    assert abs((q - p) @ e) < 1e-6 * max(1.0, np.linalg.norm(e) * np.linalg.norm(q - p))
    assert abs(cross(q)) / np.linalg.norm(e) < 1e-6


@CHEAP
@given(segment, coord, coord, angle)
def test_local_line_corrected_eq_4_20_eq_4_22_to_eq_4_27(s, x, y, a):
    """eq-4-20, eq-4-22, eq-4-23, eq-4-24, eq-4-25, eq-4-26, eq-4-27: the corrected local
    parameters equal the segment measured in robot coordinates."""
    p1, p2 = np.array(s[:2]), np.array(s[2:])
    ln = LineLandmark.from_endpoints(p1, p2)
    pose = Pose2D(x, y, a)
    ref = _seen_from(p1, p2, pose)
    if ref[0] < 1e-3:
        return                                    # on the line: beta' undefined
    d, b, t0, t1 = (float(v) for v in ln.local(x, y, a))
    assert abs(d - ref[0]) < 1e-6
    assert abs(_wrap(b - ref[1])) < 1e-9
    assert abs(t0 - ref[2]) < 1e-6 and abs(t1 - ref[3]) < 1e-6
    # and the local line form reproduces the end points in robot coordinates
    pts = local_line_points(d, b, np.array([t0, t1]))
    local = pose.inverse() @ np.array([p1, p2])
    assert min(np.abs(pts - local).max(), np.abs(pts[::-1] - local).max()) < 1e-6


def test_printed_eq_4_20_and_eq_4_22_disagree_with_the_geometry():
    """eq-4-20 as printed (pi/2 + alpha - alpha_L) has the heading with the wrong sign;
    eq-4-22 as printed (sign(g^d) = +1 always) never mirrors the ends."""
    ln = LineLandmark.from_endpoints((0.0, 1000.0), (2000.0, 1000.0))   # y = 1000, beta = 0
    # robot below the line (origin side), heading 0.3: the foot is straight "up" in the world
    d, b, _, _ = ln.local(500.0, 0.0, 0.3)
    assert abs(_wrap(float(b) - (math.pi / 2 - 0.3))) < 1e-12
    _, b_pr, _, _ = ln.local_printed(500.0, 0.0, 0.3)
    assert abs(_wrap(float(b_pr) - (math.pi / 2 + 0.3))) < 1e-12            # printed: +alpha
    # robot above the line (far side): the corrected form mirrors, the printed one does not
    ref = _seen_from((0.0, 1000.0), (2000.0, 1000.0), Pose2D(500.0, 2000.0, 0.0))
    good = [float(v) for v in ln.local(500.0, 2000.0, 0.0)]
    bad = [float(v) for v in ln.local_printed(500.0, 2000.0, 0.0)]
    np.testing.assert_allclose(good[2:], ref[2:], atol=1e-9)
    assert not np.allclose(bad[2:], ref[2:], atol=1.0)


def test_relation_vanishes_on_true_measurements_eq_4_1():
    """eq-4-1: the relation f(x, y, d) = ||(x, y) - P|| - d between pose and measured
    distance vanishes for exact measurements and not for others."""
    rng = np.random.default_rng(1)
    post = SPL_2010.landmark("yellow post left")
    f = lambda x, y, d: math.hypot(x - post.x, y - post.y) - d
    for _ in range(100):
        pose = Pose2D(*rng.uniform([-3000, -2000, -math.pi], [3000, 2000, math.pi]))
        loc = pose.inverse() @ post.position
        per = LandmarkPercept("yellow", float(np.hypot(*loc)), math.atan2(loc[1], loc[0]))
        assert abs(f(pose.x, pose.y, per.distance)) < 1e-9
        assert abs(f(pose.x, pose.y, per.distance + 10.0)) > 9.0
        np.testing.assert_allclose(pose @ per.point, post.position, atol=1e-9)


def test_line_percept_from_points_round_trip_eq_4_17():
    """eq-4-17: LinePercept.from_points gives d >= 0 and end points that reproduce the input."""
    rng = np.random.default_rng(2)
    for _ in range(200):
        q1, q2 = rng.uniform(-3000, 3000, (2, 2))
        p = LinePercept.from_points(q1, q2)
        assert p.d >= 0 and p.t_min <= p.t_max
        pts = p.points
        assert min(np.abs(pts - [q1, q2]).max(), np.abs(pts - [q2, q1]).max()) < 1e-6


def test_spl_field_dimensions():
    """The SPL 2010 field as data: 6000 x 4000 lines, carpet 6700 x 4700, posts 1400 apart,
    penalty areas 600 x 2200, centre circle chords on r = 600."""
    f = SPL_2010
    segs = f.segments
    assert np.abs(segs[..., 0]).max() == 3000 and np.abs(segs[..., 1]).max() == 2000
    lo, hi = f.domain
    np.testing.assert_allclose(hi - lo, [6700, 4700, 2 * math.pi])
    for colour in ("blue", "yellow"):
        a, b = f.landmarks_of_colour(colour)
        assert math.isclose(abs(a.y - b.y), 1400) and abs(a.x) == abs(b.x) == 3000
    circle = [ln for ln in f.lines if ln.kind == "circle"]
    assert len(circle) == f.circle_segments == 16
    ends = np.array([ln.endpoints for ln in circle]).reshape(-1, 2)
    np.testing.assert_allclose(np.hypot(ends[:, 0], ends[:, 1]), 600.0)
    fronts = [ln for ln in f.lines if "front" in ln.name]
    assert sorted(abs(ln.endpoints[0, 0]) for ln in fronts) == [2400, 2400]
    assert all(math.isclose(ln.length, 2200) for ln in fronts)
    assert "thesis" in f.source


def test_aibo_field_pylons_are_unique():
    colours = [lm.colour for lm in AIBO_2005.landmarks]
    assert len(set(colours)) == 4 and all(lm.kind == "pylon" for lm in AIBO_2005.landmarks)
    assert all(len(AIBO_2005.landmarks_of_colour(c)) == 1 for c in colours)


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="key"):
        get_field("hockey")
    with pytest.raises(ValueError, match="t_min"):
        LineLandmark(1.0, 0.0, 2.0, 1.0)
    with pytest.raises(ValueError, match="p1 and p2"):
        LineLandmark.from_endpoints((1, 1), (1, 1))
    with pytest.raises(ValueError, match="d must be >= 0"):
        LinePercept(-1.0, 0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="distance"):
        LandmarkPercept("blue", 0.0, 0.0)
    with pytest.raises(ValueError, match="colour"):
        SPL_2010.landmarks_of_colour("pink")
    with pytest.raises(ValueError, match="line_d"):
        Tolerances(line_d=-1.0)
    with pytest.raises(ValueError, match="x"):
        SPL_2010.lines[0].signed_distance(float("nan"), 0.0)
