"""Tests of worldmodel.vision.reference: tilt and roll from reference objects, thesis §2.2 and §2.3.3.

Every method is fed measurements synthesized with the package's camera model
(:class:`worldmodel.vision.camera.Camera`) from a known pose and must give that pose back; the
assumptions of each method are then broken on purpose (roll, off-centre ball, tilt for the
intercept theorem, a corner on the robot's own line). Reference values are textbook
trigonometry written out here, not the code under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from worldmodel.vision import reference as ref
from worldmodel.vision import robots
from worldmodel.vision.camera import (
    BehindCameraError, Camera, CameraIntrinsics, CameraPose, HorizonError,
)
from worldmodel.core.exceptions import NoRootError

from ._refs import MEDIUM, heights

deg = math.radians
AIBO = robots.AIBO_ERS7.intrinsics()          # 208 x 160, 55 x 44 degrees
NAO = robots.NAO_V3.intrinsics()              # 640 x 480, 45 x 34.5 degrees
RHO = 45.0                                    # Aibo ball radius used in fig. 2.11, mm

# SPL goal (rules 2009-2012): posts 1400 mm apart, 800 mm high; the Nao camera at 460 mm
GOAL_WIDTH, POST_HEIGHT, NAO_H = 1400.0, 800.0, 460.0

pans = st.floats(-math.pi, math.pi)
offsets = st.floats(-200.0, 200.0)


def rot2(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def ball_ahead(camera: Camera, d: float, rho: float = RHO, azimuth: float = 0.0) -> np.ndarray:
    """The ball centre at ground distance d from the optical centre, at ``azimuth`` from the
    camera's viewing direction (its pan), resting on the ground."""
    a = camera.pose.pan + azimuth
    return np.array([camera.pose.x + d * math.cos(a), camera.pose.y + d * math.sin(a), rho])


# =========================================================================== §2.2.1 (2.15)-(2.18)


def test_distance_from_angular_radius_by_hand_eq_2_17():
    """eq-2-17: q = rho / sin(alpha): a ball of radius 45 mm subtending 2 x 30 deg is 90 mm away."""
    assert ref.distance_from_angular_radius(deg(30), 45.0) == pytest.approx(90.0, rel=1e-14)
    assert ref.distance_from_angular_radius(math.asin(0.01), 45.0) == pytest.approx(4500.0, rel=1e-12)


@MEDIUM
@given(h=heights, tilt=st.floats(-0.5, 1.2), pan=pans, x=offsets, y=offsets,
       d=st.floats(300.0, 6000.0), rho=st.floats(20.0, 120.0))
def test_ball_observation_and_tilt_from_ball_recover_tilt_eq_2_15_eq_2_16_eq_2_17_eq_2_18(
        h, tilt, pan, x, y, d, rho):
    """eq-2-15, eq-2-16, eq-2-17, eq-2-18: a ball straight ahead of an unrolled camera gives the
    true tilt back; alpha, gamma agree with plain trigonometry and (2.15) holds."""
    assume(math.atan2(h - rho, d) - tilt < 1.2)          # the ball in front of the camera
    cam = Camera(NAO, CameraPose(height=h, tilt=tilt, pan=pan, x=x, y=y))
    centre = ball_ahead(cam, d, rho)
    obs = ref.ball_observation(cam, centre, rho)
    q = math.hypot(d, h - rho)
    eps = math.atan2(h - rho, d)                         # depression of the ball centre
    assert obs.alpha == pytest.approx(math.asin(rho / q), abs=1e-13)
    assert obs.gamma == pytest.approx(tilt - eps, abs=1e-12)
    assert obs.x == pytest.approx(0.0, abs=1e-12)
    assert obs.y == pytest.approx(math.tan(tilt - eps), rel=1e-9, abs=1e-12)
    # (2.15): cos(pi/2 - beta + gamma) = (h - h_object)/q
    assert math.cos(math.pi / 2 - tilt + obs.gamma) == pytest.approx((h - rho) / q, abs=1e-12)
    assert ref.distance_from_angular_radius(obs.alpha, rho) == pytest.approx(q, rel=1e-12)
    assert ref.tilt_from_distance(q, obs.gamma, h, rho) == pytest.approx(tilt, abs=1e-9)
    assert ref.tilt_from_ball(obs.alpha, obs.gamma, h, rho) == pytest.approx(tilt, abs=1e-9)


def test_tilt_from_ball_matches_camera_pixels_eq_2_18(plain_intrinsics):
    """eq-2-18: gamma read off the projected pixel, arctan((cy - v)/fy), gives the same tilt."""
    cam = Camera(plain_intrinsics, CameraPose(height=450.0, tilt=0.35))
    c = ball_ahead(cam, 1500.0)
    u, vv = cam.project(c)
    k = plain_intrinsics
    assert u == pytest.approx(k.cx, abs=1e-9)
    gamma = math.atan((k.cy - vv) / k.fy)
    alpha = math.asin(RHO / math.dist(c, cam.pose.omega))
    assert ref.tilt_from_ball(alpha, gamma, 450.0, RHO) == pytest.approx(0.35, abs=1e-12)


@MEDIUM
@given(h=heights, tilt=st.floats(-0.5, 1.2), d=st.floats(300.0, 6000.0))
def test_printed_2_16_and_2_18_give_pi_minus_tilt_eq_2_16_eq_2_18(h, tilt, d):
    """eq-2-16, eq-2-18: the printed forms are pi minus the corrected ones: arccos - gamma + pi/2
    and pi/2 + gamma - arccos add up to pi, so they return pi - beta for every ball."""
    assume(math.atan2(h - RHO, d) - tilt < 1.2)          # the ball in front of the camera
    cam = Camera(NAO, CameraPose(height=h, tilt=tilt))
    obs = ref.ball_observation(cam, ball_ahead(cam, d), RHO)
    q = RHO / math.sin(obs.alpha)
    assert ref.tilt_from_ball_printed(obs.alpha, obs.gamma, h, RHO) == pytest.approx(math.pi - tilt, abs=1e-9)
    assert ref.tilt_from_distance_printed(q, obs.gamma, h, RHO) == pytest.approx(math.pi - tilt, abs=1e-9)


def test_printed_2_16_gives_160_degrees_for_a_20_degree_tilt_eq_2_16_eq_2_18():
    """eq-2-16, eq-2-18: the ball on the optical axis of a camera tilted by 20 deg: corrected 20,
    printed 160 deg."""
    h, tilt = 150.0, deg(20)
    d = (h - RHO) / math.tan(tilt)                       # the axis passes through the ball centre
    cam = Camera(AIBO, CameraPose(height=h, tilt=tilt))
    obs = ref.ball_observation(cam, ball_ahead(cam, d), RHO)
    assert obs.gamma == pytest.approx(0.0, abs=1e-12)
    assert math.degrees(ref.tilt_from_ball(obs.alpha, obs.gamma, h, RHO)) == pytest.approx(20.0, abs=1e-9)
    assert math.degrees(ref.tilt_from_ball_printed(obs.alpha, obs.gamma, h, RHO)) == pytest.approx(160.0, abs=1e-9)
    q = math.hypot(d, h - RHO)
    assert math.degrees(ref.tilt_from_distance_printed(q, 0.0, h, RHO)) == pytest.approx(160.0, abs=1e-9)


@MEDIUM
@given(tilt=st.floats(0.0, 0.6), d=st.floats(400.0, 3000.0), psi=st.floats(-0.7, 0.7))
def test_off_centre_ball_breaks_the_2d_model_eq_2_18(tilt, d, psi):
    """eq-2-18: a ball at azimuth psi off the viewing direction. gamma = atan2(z_C, x_C) equals the
    trigonometric elevation in the camera's x-z plane, and the 2D model's tilt is off by
    gamma + eps - beta: zero straight ahead, about -eps (1/cos psi - 1) for small angles."""
    h = 460.0
    cam = Camera(NAO, CameraPose(height=h, tilt=tilt))
    obs = ref.ball_observation(cam, ball_ahead(cam, d, azimuth=psi), RHO)
    eps = math.atan2(h - RHO, d)
    # unit ray (cos e cos psi, cos e sin psi, -sin e) in camera axes x = (cos b, 0, -sin b),
    # z = (sin b, 0, cos b)
    xc = math.cos(tilt) * math.cos(eps) * math.cos(psi) + math.sin(tilt) * math.sin(eps)
    zc = math.sin(tilt) * math.cos(eps) * math.cos(psi) - math.cos(tilt) * math.sin(eps)
    gamma_ref = math.atan2(zc, xc)
    assert obs.gamma == pytest.approx(gamma_ref, abs=1e-12)
    err = ref.tilt_from_ball(obs.alpha, obs.gamma, h, RHO) - tilt
    assert err == pytest.approx(gamma_ref + eps - tilt, abs=1e-9)
    assert err <= 1e-12                                  # the 2D model never overestimates here
    if abs(psi) < 1e-3:
        assert abs(err) < 1e-6


def test_off_centre_ball_error_quantified_eq_2_18():
    """eq-2-18: small-angle estimate err ~ -eps (1/cos psi - 1); it grows with the azimuth and
    reaches degrees at the edge of a wide image."""
    h, tilt = 460.0, 0.05
    d = (h - RHO) / math.tan(0.05)                       # eps = 0.05
    cam = Camera(NAO, CameraPose(height=h, tilt=tilt))
    errs = []
    for psi in (0.0, 0.1, 0.2, 0.3, 0.4):
        obs = ref.ball_observation(cam, ball_ahead(cam, d, azimuth=psi), RHO)
        errs.append(ref.tilt_from_ball(obs.alpha, obs.gamma, h, RHO) - tilt)
        approx = -0.05 * (1 / math.cos(psi) - 1)
        assert errs[-1] == pytest.approx(approx, rel=0.25, abs=1e-12)
    assert np.all(np.diff(np.abs(errs)) > 0)
    # a ball 30 deg to the side, 20 deg below the horizon: the estimate says -20 (1/cos 30 - 1)
    # = -3.1 deg; it is degrees wrong
    d = (h - RHO) / math.tan(deg(20))
    cam = Camera(NAO, CameraPose(height=h, tilt=deg(20)))
    obs = ref.ball_observation(cam, ball_ahead(cam, d, azimuth=deg(30)), RHO)
    err = math.degrees(ref.tilt_from_ball(obs.alpha, obs.gamma, h, RHO) - deg(20))
    assert err < -2.5
    assert err == pytest.approx(-20.0 * (1 / math.cos(deg(30)) - 1), rel=0.25)


@MEDIUM
@given(tilt=st.floats(0.1, 0.8), d=st.floats(400.0, 3000.0), roll=st.floats(-0.6, 0.6))
def test_roll_breaks_the_ball_method_eq_2_18_eq_2_50(tilt, d, roll):
    """eq-2-18, eq-2-50: a rolled camera and a ball on the (unrolled) central column: the measured
    height is y cos(roll), so gamma shrinks to arctan(tan(gamma0) cos(roll))."""
    h = 300.0
    cam0 = Camera(NAO, CameraPose(height=h, tilt=tilt))
    cam = cam0.with_pose(roll=roll)
    c = ball_ahead(cam0, d)
    g0 = ref.ball_observation(cam0, c, RHO).gamma
    obs = ref.ball_observation(cam, c, RHO)
    assert obs.gamma == pytest.approx(math.atan(math.tan(g0) * math.cos(roll)), abs=1e-12)
    err = ref.tilt_from_ball(obs.alpha, obs.gamma, h, RHO) - tilt
    assert err == pytest.approx(obs.gamma - g0, abs=1e-9)
    assert abs(err) <= abs(math.tan(g0)) * (1 - math.cos(roll)) + 1e-12   # arctan' <= 1


def test_large_roll_error_is_degrees_small_roll_negligible_eq_2_18():
    """eq-2-18: gamma0 = 0.3 rad: roll 0.05 rad costs < 0.05 deg, roll 0.5 rad about 2 deg."""
    h, tilt = 300.0, 0.5
    d = (h - RHO) / math.tan(0.2)                        # gamma0 = tilt - eps = 0.3
    cam0 = Camera(NAO, CameraPose(height=h, tilt=tilt))
    for roll, lo, hi in ((0.05, 0.0, 0.05), (0.5, 1.5, 2.5)):
        obs = ref.ball_observation(cam0.with_pose(roll=roll), ball_ahead(cam0, d), RHO)
        err = math.degrees(tilt - ref.tilt_from_ball(obs.alpha, obs.gamma, h, RHO))
        assert lo <= err <= hi


@pytest.mark.parametrize("func, kwargs, name", [
    (ref.distance_from_angular_radius, dict(alpha=0.0, rho=45.0), "alpha"),
    (ref.distance_from_angular_radius, dict(alpha=math.pi / 2, rho=45.0), "alpha"),
    (ref.distance_from_angular_radius, dict(alpha=0.1, rho=-1.0), "rho"),
    (ref.tilt_from_distance, dict(q=0.0, gamma=0.0, h=100.0, h_object=0.0), "q"),
    (ref.tilt_from_distance, dict(q=50.0, gamma=0.0, h=100.0, h_object=0.0), "q"),
    (ref.tilt_from_distance, dict(q=500.0, gamma=2.0, h=100.0, h_object=0.0), "gamma"),
    (ref.tilt_from_distance, dict(q=500.0, gamma=0.0, h=-1.0, h_object=0.0), "h"),
    (ref.tilt_from_distance, dict(q=500.0, gamma=0.0, h=100.0, h_object=-5.0), "h_object"),
    (ref.tilt_from_distance_printed, dict(q=50.0, gamma=0.0, h=100.0, h_object=0.0), "q"),
    (ref.tilt_from_ball, dict(alpha=0.5, gamma=0.0, h=500.0, rho=45.0), "alpha"),
    (ref.tilt_from_ball, dict(alpha=0.05, gamma=float("nan"), h=500.0, rho=45.0), "gamma"),
    (ref.tilt_from_ball, dict(alpha=0.05, gamma=0.0, h=0.0, rho=45.0), "h"),
    (ref.tilt_from_ball, dict(alpha=0.05, gamma=0.0, h=100.0, rho=0.0), "rho"),
    (ref.tilt_from_ball_printed, dict(alpha=-0.1, gamma=0.0, h=100.0, rho=45.0), "alpha"),
    (ref.tilt_from_ball_ignoring_roll, dict(alpha=0.05, x=0.0, y=0.1, roll=4.0, f=1.0, h=300.0, rho=45.0), "roll"),
    (ref.tilt_from_ball_ignoring_roll, dict(alpha=0.05, x=0.0, y=0.1, roll=0.0, f=0.0, h=300.0, rho=45.0), "f"),
    (ref.tilt_from_ball_ignoring_roll_printed, dict(alpha=0.05, x=math.inf, y=0.1, roll=0.0, f=1.0, h=300.0, rho=45.0), "x"),
])
def test_bad_ball_input_raises_value_error_naming_the_argument_eq_2_16_eq_2_17_eq_2_18_eq_2_52(func, kwargs, name):
    """eq-2-16, eq-2-17, eq-2-18, eq-2-52: bad input is a ValueError that names the argument."""
    with pytest.raises(ValueError, match=name):
        func(**kwargs)


def test_ball_observation_refuses_impossible_geometry_eq_2_17(level_camera):
    """eq-2-17: a ball behind the camera has no image; a camera inside the ball no angular radius."""
    with pytest.raises(BehindCameraError):
        ref.ball_observation(level_camera, [-500.0, 0.0, 45.0], RHO)
    with pytest.raises(ValueError, match="rho"):
        ref.ball_observation(level_camera, [10.0, 0.0, 400.0], RHO)
    with pytest.raises(ValueError, match="camera"):
        ref.ball_observation("camera", [1000.0, 0.0, 45.0], RHO)


# =========================================================================== §2.3.3 (2.48)-(2.52)


@MEDIUM
@given(tilt=st.floats(-0.3, 0.9), roll=st.floats(-math.pi, math.pi), pan=pans,
       d=st.floats(500.0, 4000.0), psi=st.floats(-0.35, 0.35))
def test_roll_rotates_the_image_by_plus_roll_theta_equals_roll_eq_2_48_eq_2_49_eq_2_50(
        tilt, roll, pan, d, psi):
    """eq-2-48, eq-2-49, eq-2-50: with x right and y up (focal-length units) the measured point of
    a rolled camera is R(roll) (x, y), i.e. the matrix printed in (2.49) with theta = roll, and
    y~ = x sin(theta) + y cos(theta). (With x measured to the left, theta would be -roll.)"""
    cam0 = Camera(NAO, CameraPose(height=400.0, tilt=tilt, pan=pan))
    c = ball_ahead(cam0, d, azimuth=psi)
    p = ref.ball_observation(cam0, c, RHO)
    pr = ref.ball_observation(cam0.with_pose(roll=roll), c, RHO)
    th = roll
    m249 = np.array([[math.cos(-th), math.sin(-th)], [-math.sin(-th), math.cos(-th)]])   # (2.49) typed in
    np.testing.assert_allclose([pr.x, pr.y], m249 @ [p.x, p.y], atol=1e-10)
    assert pr.y == pytest.approx(p.x * math.sin(th) + p.y * math.cos(th), abs=1e-10)
    assert ref.measured_image_height(p.x, p.y, roll) == pytest.approx(pr.y, abs=1e-10)
    # the opposite sign does not reproduce the camera unless the point lies on the roll axis
    if abs(math.sin(th) * p.x) > 1e-3:
        assert abs(ref.measured_image_height(p.x, p.y, -roll) - pr.y) > 1e-4


@MEDIUM
@given(tilt=st.floats(0.0, 0.8), roll=st.floats(-0.6, 0.6), d=st.floats(500.0, 4000.0),
       psi=st.floats(-0.3, 0.3), f=st.floats(0.5, 5.0))
def test_tilt_ignoring_roll_is_tilt_from_the_rolled_measurement_eq_2_51_eq_2_52(tilt, roll, d, psi, f):
    """eq-2-51, eq-2-52: (2.52) corrected = (2.18) with gamma = arctan(y~/f), y~ the height measured
    in the rolled image; with roll = 0 and the ball on the central column it is the true tilt."""
    h = 300.0
    cam0 = Camera(NAO, CameraPose(height=h, tilt=tilt))
    c = ball_ahead(cam0, d, azimuth=psi)
    p = ref.ball_observation(cam0, c, RHO)
    pr = ref.ball_observation(cam0.with_pose(roll=roll), c, RHO)
    got = ref.tilt_from_ball_ignoring_roll(p.alpha, f * p.x, f * p.y, roll, f, h, RHO)
    assert got == pytest.approx(ref.tilt_from_ball(pr.alpha, pr.gamma, h, RHO), abs=1e-9)
    on_axis = ref.ball_observation(cam0, ball_ahead(cam0, d), RHO)
    assert ref.tilt_from_ball_ignoring_roll(on_axis.alpha, 0.0, f * on_axis.y, 0.0, f, h, RHO) == \
        pytest.approx(tilt, abs=1e-9)


def test_roll_error_of_fig_2_13_eq_2_50_eq_2_51_eq_2_52():
    """eq-2-50, eq-2-51, eq-2-52: fig. 2.13 (right), y = 1 mm, f = 3.5 mm on the Aibo's chip: the
    error arctan(y~/f) - arctan(y/f) vanishes for theta = 0, is even in theta at x = 0 and grows
    with |x| sin(theta)."""
    alpha, h, y, f = math.asin(RHO / 1000.0), 150.0, 1.0, 3.5
    base = ref.tilt_from_ball_ignoring_roll(alpha, 0.0, y, 0.0, f, h, RHO)
    for x in (-1.0, 0.0, 0.5, 1.2):
        assert ref.tilt_from_ball_ignoring_roll(alpha, x, y, 0.0, f, h, RHO) == pytest.approx(base, abs=1e-15)
    for th in (0.05, 0.2):
        plus = ref.tilt_from_ball_ignoring_roll(alpha, 0.0, y, th, f, h, RHO)
        minus = ref.tilt_from_ball_ignoring_roll(alpha, 0.0, y, -th, f, h, RHO)
        assert plus == pytest.approx(minus, abs=1e-15)
        want = math.atan(y * math.cos(th) / f) - math.atan(y / f)
        assert plus - base == pytest.approx(want, abs=1e-14)
        errs = [abs(ref.tilt_from_ball_ignoring_roll(alpha, x, y, th, f, h, RHO) - base)
                for x in (0.0, 0.4, 0.8, 1.2)]
        assert np.all(np.diff(errs) > 0)
    # a small roll near the image centre is negligible; 10 deg at the chip's edge is not
    assert abs(ref.tilt_from_ball_ignoring_roll(alpha, 0.1, y, deg(1), f, h, RHO) - base) < deg(0.1)
    assert abs(ref.tilt_from_ball_ignoring_roll(alpha, 1.2, y, deg(10), f, h, RHO) - base) > deg(2)


def test_printed_2_52_gives_70_degrees_for_20_eq_2_52():
    """eq-2-52: printed (2.52) = arccos(.) + arctan(y~/f): for the ball on the optical axis of a
    camera tilted by 20 deg, arccos(sin 20 deg) = 70 deg; corrected: 20 deg."""
    h, tilt = 150.0, deg(20)
    d = (h - RHO) / math.tan(tilt)
    alpha = math.asin(RHO / math.hypot(d, h - RHO))
    assert math.degrees(ref.tilt_from_ball_ignoring_roll(alpha, 0.0, 0.0, 0.0, 3.5, h, RHO)) == pytest.approx(20.0, abs=1e-9)
    assert math.degrees(ref.tilt_from_ball_ignoring_roll_printed(alpha, 0.0, 0.0, 0.0, 3.5, h, RHO)) == pytest.approx(70.0, abs=1e-9)


# =========================================================================== §2.2.2 corners


def project_corner(cam: Camera, ground: np.ndarray) -> np.ndarray:
    """Pixels of ordered ground points (3, 2)."""
    return cam.project(np.c_[ground, np.zeros(3)])


def right_corner(c, psi: float, l2: float = 200.0, l3: float = 200.0) -> np.ndarray:
    """A right corner at c, legs along psi and psi + 90 deg, in the thesis' order."""
    c = np.asarray(c, float)
    e = np.array([math.cos(psi), math.sin(psi)])
    pts = ref.order_corner_points(c, c + l2 * e, c + l3 * (rot2(math.pi / 2) @ e))
    return np.array(pts)


@st.composite
def corner_scenes(draw, tilt=st.floats(0.15, 1.1), roll=st.floats(-0.3, 0.3)):
    """A camera and a right corner in view of it (all points well below the horizon)."""
    h = draw(st.floats(150.0, 700.0))
    t = draw(tilt)
    r = draw(roll)
    cam = Camera(NAO, CameraPose(height=h, tilt=t, roll=r))
    u = draw(st.floats(0.1, 0.9)) * NAO.width
    vv = draw(st.floats(0.1, 0.9)) * NAO.height
    assume(bool(cam.is_below_horizon([u, vv])))
    c = cam.ground_point([u, vv])[:2]
    assume(math.hypot(*c) < 6000.0)
    ground = right_corner(c, draw(st.floats(-math.pi, math.pi)), draw(st.floats(100.0, 600.0)),
                          draw(st.floats(100.0, 600.0)))
    pc = cam.to_camera(np.c_[ground, np.zeros(3)])
    assume(bool(np.all(pc[:, 0] > 1.0)))
    px = project_corner(cam, ground)
    lo, _ = ref.corner_admissible_tilts(NAO, px, roll=r)
    assume(lo < t - 0.02)                                # well below the horizon at the truth
    return cam, ground, px


@MEDIUM
@given(scene=corner_scenes())
def test_corner_vectors_at_the_true_tilt_are_the_ground_vectors_eq_2_19_eq_2_20(scene):
    """eq-2-19, eq-2-20: projected with the true pose, v = P2 - P1 and w = P3 - P1 on the ground."""
    cam, ground, px = scene
    vv, w = ref.corner_vectors(NAO, px, cam.pose.tilt, cam.pose.height, roll=cam.pose.roll)
    tol = 1e-6 * max(1.0, float(np.max(np.abs(ground))))
    np.testing.assert_allclose(vv, ground[1] - ground[0], atol=tol)
    np.testing.assert_allclose(w, ground[2] - ground[0], atol=tol)


@MEDIUM
@given(scene=corner_scenes(), dt=st.floats(-0.1, 0.1))
def test_vectorized_profile_agrees_with_camera_projection_eq_2_21_eq_2_27(scene, dt):
    """eq-2-21, eq-2-27: corner_profile (vectorized) equals corner_cosine / the oriented residual
    computed through Camera.ground_point."""
    cam, _, px = scene
    t = cam.pose.tilt + dt
    lo, hi = ref.corner_admissible_tilts(NAO, px, roll=cam.pose.roll)
    assume(lo < t < hi)
    cos, res = ref.corner_profile(NAO, px, [t], cam.pose.height, roll=cam.pose.roll)
    assert cos[0] == pytest.approx(ref.corner_cosine(NAO, px, t, cam.pose.height, roll=cam.pose.roll), abs=1e-9)
    assert res[0] == pytest.approx(ref.corner_residual_oriented(NAO, px, t, cam.pose.height,
                                                                roll=cam.pose.roll), abs=1e-9)


def test_corner_cosine_and_dot_of_known_angles_eq_2_21_eq_2_22(plain_intrinsics):
    """eq-2-21, eq-2-22: at the true tilt a right corner has <v, w> = 0, a 60 deg corner cos = 1/2."""
    cam = Camera(plain_intrinsics, CameraPose(height=450.0, tilt=0.5, roll=0.1))
    c = np.array([900.0, 120.0])
    e = np.array([math.cos(0.3), math.sin(0.3)])
    right = np.array([c, c + 300 * e, c + 250 * (rot2(math.pi / 2) @ e)])
    sixty = np.array([c, c + 300 * e, c + 250 * (rot2(math.pi / 3) @ e)])
    kw = dict(tilt=0.5, height=450.0, roll=0.1)
    assert ref.corner_dot(plain_intrinsics, project_corner(cam, right), **kw) == pytest.approx(0.0, abs=1e-6)
    assert ref.corner_cosine(plain_intrinsics, project_corner(cam, right), **kw) == pytest.approx(0.0, abs=1e-10)
    assert ref.corner_cosine(plain_intrinsics, project_corner(cam, sixty), **kw) == pytest.approx(0.5, abs=1e-10)
    assert ref.corner_dot(plain_intrinsics, project_corner(cam, sixty), **kw) == pytest.approx(0.5 * 300 * 250, rel=1e-9)
    # a wrong tilt distorts the right angle
    assert abs(ref.corner_cosine(plain_intrinsics, project_corner(cam, right), 0.3, 450.0, roll=0.1)) > 0.01


@MEDIUM
@given(v=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
       w=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)))
def test_corner_decomposition_eq_2_23_eq_2_24_eq_2_25(v, w):
    """eq-2-23, eq-2-24, eq-2-25: b is the component of v along w, a the one along Rz(pi/2) w, and
    v = b w/|w| + a Rz(pi/2) w/|w|; atan2(a, b) is the angle from w to v."""
    v, w = np.array(v), np.array(w)
    assume(np.linalg.norm(v) > 1e-3 and np.linalg.norm(w) > 1e-3)
    a, b = ref.corner_decomposition(v, w)
    nw = np.linalg.norm(w)
    rw = np.array([-w[1], w[0]])                           # Rz(pi/2) w by hand
    np.testing.assert_allclose(b * w / nw + a * rw / nw, v, atol=1e-9 * max(1.0, np.linalg.norm(v)))
    assert a == pytest.approx((w[0] * v[1] - w[1] * v[0]) / nw, abs=1e-9)
    ang = math.atan2(v[1], v[0]) - math.atan2(w[1], w[0])
    ang = (ang + math.pi) % (2 * math.pi) - math.pi
    assert abs(math.sin(math.atan2(a, b) - ang)) < 1e-9 and math.cos(math.atan2(a, b) - ang) > 0


def test_eq_2_26_is_the_supplement_of_the_corner_angle_eq_2_26_eq_2_27(plain_intrinsics):
    """eq-2-26, eq-2-27: phi = pi - atan2(a, b): a 60 deg corner (v 60 deg counter-clockwise of w)
    gives 120 deg; a right corner 90 deg, where (2.27) vanishes."""
    cam = Camera(plain_intrinsics, CameraPose(height=450.0, tilt=0.5))
    c = np.array([900.0, -80.0])
    w = np.array([math.cos(-0.4), math.sin(-0.4)])
    for angle in (60.0, 90.0, 120.0):
        pts = np.array([c, c + 200 * (rot2(deg(angle)) @ w), c + 300 * w])
        px = project_corner(cam, pts)
        phi = ref.corner_angle_oriented(plain_intrinsics, px, 0.5, 450.0)
        assert math.degrees(phi) == pytest.approx(180.0 - angle, abs=1e-8)
        assert ref.corner_residual_oriented(plain_intrinsics, px, 0.5, 450.0) == \
            pytest.approx(math.pi / 2 - deg(angle), abs=1e-10)


def test_order_corner_points_on_the_ground_fig_2_5():
    """eq-2-24 (a > 0 after ordering), fig. 2.5: the point counter-clockwise of the bisector is p2."""
    p1, x, y = np.zeros(2), np.array([1.0, 0.0]), np.array([0.0, 2.0])
    for a, b in ((x, y), (y, x)):
        o = ref.order_corner_points(p1, a, b)
        np.testing.assert_array_equal(o[1], y)           # (0, 2) lies counter-clockwise of (1, 1)
        np.testing.assert_array_equal(o[2], x)
        aa, _ = ref.corner_decomposition(o[1] - o[0], o[2] - o[0])
        assert aa > 0
    # an obtuse corner seen the other way round
    o = ref.order_corner_points([0, 0], [-1.0, 0.1], [1.0, 0.1])
    np.testing.assert_array_equal(o[1], [-1.0, 0.1])
    with pytest.raises(ValueError, match="collinear"):
        ref.order_corner_points([0, 0], [1, 1], [2, 2])
    with pytest.raises(ValueError, match="frame"):
        ref.order_corner_points([0, 0], [1, 0], [0, 1], frame="image")


@MEDIUM
@given(scene=corner_scenes(), swap=st.booleans())
def test_order_corner_points_in_pixels_matches_the_ground_eq_2_24_fig_2_5(scene, swap):
    """eq-2-24, fig. 2.5: ordering the pixels with frame='pixel' (v down flips the orientation)
    labels the points as the ordering on the ground does; frame='ground' on pixels would not."""
    _, ground, px = scene
    q = px[[0, 2, 1]] if swap else px
    o = ref.order_corner_points(*q, frame="pixel")
    np.testing.assert_array_equal(np.array(o), px)
    wrong = ref.order_corner_points(*q, frame="ground")
    np.testing.assert_array_equal(np.array(wrong), px[[0, 2, 1]])


@MEDIUM
@given(scene=corner_scenes())
def test_oriented_residual_vanishes_at_true_tilt_mirrored_order_does_not_eq_2_27(scene):
    """eq-2-27: the ordered right corner has residual 0 at the true tilt; with p2, p3 swapped it is pi."""
    cam, _, px = scene
    kw = dict(tilt=cam.pose.tilt, height=cam.pose.height, roll=cam.pose.roll)
    assert ref.corner_residual_oriented(NAO, px, **kw) == pytest.approx(0.0, abs=1e-8)
    assert ref.corner_residual_oriented(NAO, px[[0, 2, 1]], **kw) == pytest.approx(math.pi, abs=1e-8)
    assert ref.corner_cosine(NAO, px[[0, 2, 1]], **kw) == pytest.approx(0.0, abs=1e-8)


def fig_2_6_pixels() -> tuple[Camera, np.ndarray]:
    """Fig. 2.6: an Aibo camera 150 mm high tilted by 20 deg looking into a right corner 700 mm
    ahead (corner point on the central column, bisector pointing at the robot)."""
    cam = Camera(AIBO, CameraPose(height=150.0, tilt=deg(20)))
    c = np.array([700.0, 0.0])
    legs = [c + 200 * np.array([math.cos(math.pi + s * math.pi / 4), math.sin(math.pi + s * math.pi / 4)])
            for s in (1, -1)]
    return cam, project_corner(cam, np.array(ref.order_corner_points(c, *legs)))


def test_fig_2_6_cosine_has_a_mirrored_root_the_oriented_residual_not_fig_2_6_eq_2_21_eq_2_27():
    """fig-2-6, eq-2-21, eq-2-27, eq-2-14: applying (2.14) literally over [-89, 89] deg, cos(phi)
    has two roots -- the true tilt and a negative one whose corner lies behind the robot -- while
    the oriented residual is about pi at the negative one and vanishes only at 20 deg."""
    cam, px = fig_2_6_pixels()
    tilts = np.radians(np.linspace(-89.0, 89.0, 3561))
    lo, _ = ref.corner_admissible_tilts(AIBO, px)
    # skip the few tilts next to the horizon singularity of each pixel
    beta_h = np.arctan((AIBO.cy - px[:, 1]) / AIBO.fy)
    keep = np.all(np.abs(tilts[:, None] - beta_h[None, :]) > 1e-3, axis=1)
    tilts = tilts[keep]
    cos, res = ref.corner_profile(AIBO, px, tilts, 150.0, allow_behind=True)
    sc = np.nonzero(np.sign(cos[:-1]) != np.sign(cos[1:]))[0]
    roots = [t for t in tilts[sc] if not np.any(np.abs(t - beta_h) < 0.02)]   # poles are no roots
    assert len(roots) == 2
    neg, pos = sorted(roots)
    assert neg < 0 < lo < pos and pos == pytest.approx(deg(20), abs=deg(0.1))
    vv, w = ref.corner_vectors(AIBO, px, neg, 150.0, allow_behind=True)
    p1 = Camera(AIBO, CameraPose(150.0, neg))
    d = p1.pixel_to_camera(px) @ p1.rotation.T
    assert np.all(d[:, 2] > 0)                                  # all rays above the horizon ...
    ground = p1.pose.omega - (150.0 / d[:, 2])[:, None] * d
    assert np.all(ground[:, 0] < 0)                             # ... so the corner lands behind
    np.testing.assert_allclose(vv, ground[1, :2] - ground[0, :2], rtol=1e-9)
    assert ref.corner_residual_oriented(AIBO, px, neg, 150.0, allow_behind=True) == pytest.approx(math.pi, abs=0.05)
    ok = np.abs(np.diff(res)) < math.pi
    sr = np.nonzero((np.sign(res[:-1]) != np.sign(res[1:])) & ok)[0]
    assert np.all(np.abs(tilts[sr] - deg(20)) < deg(0.1))
    assert ref.tilt_from_corner(AIBO, px, 150.0, tilt0=0.3) == pytest.approx(deg(20), abs=1e-10)
    with pytest.raises(HorizonError):
        ref.corner_vectors(AIBO, px, neg, 150.0)


@MEDIUM
@given(scene=corner_scenes(), dt0=st.floats(-0.15, 0.15))
def test_tilt_from_corner_recovers_tilt_or_reports_ambiguity_eq_2_27(scene, dt0):
    """eq-2-27 (A.1): the root search returns the true tilt -- never another one; when the oriented
    residual has a second root it raises AmbiguousRootError listing both, and a bracket of
    +-0.05 rad around the truth then gives the truth."""
    cam, ground, px = scene
    t, h, r = cam.pose.tilt, cam.pose.height, cam.pose.roll
    try:
        got = ref.tilt_from_corner(NAO, px, h, tilt0=t + dt0, roll=r)
    except ref.DegenerateCornerError:
        # only for a corner on the forward line through the foot point (see the test below)
        legs = ground[1:] - ground[0]
        along_x = np.abs(legs[:, 1]) < 1e-6 * np.linalg.norm(legs, axis=1)
        assert abs(ground[0, 1]) < 1e-6 * max(1.0, abs(ground[0, 0])) and np.any(along_x)
    except ref.AmbiguousRootError as exc:
        assert min(abs(x - t) for x in exc.roots) < 1e-8
        lo, _ = ref.corner_admissible_tilts(NAO, px, roll=r)
        near = [x for x in exc.roots if abs(x - t) < 0.05]
        if len(near) == 1:
            got = ref.tilt_from_corner(NAO, px, h, tilt0=t, roll=r,
                                       bracket=(max(t - 0.05, lo), t + 0.05))
            assert got == pytest.approx(t, abs=1e-8)
    else:
        assert got == pytest.approx(t, abs=1e-8)


def test_tilt_from_corner_finds_two_roots_within_one_grid_step_eq_2_27():
    """eq-2-27: the residual can cross zero twice between two of the 400 grid tilts (here
    1.5 mrad apart, the grid step is 3.2 mrad): the sign test sees no root there. A CI run's
    random example (tilt 0.65625, roll 0.2676, 150 mm) once returned the other root and missed
    the truth by 1.5 mrad; both roots must be found and reported as ambiguous."""
    cam = Camera(NAO, CameraPose(height=150.0, tilt=0.65625, roll=0.267578125))
    ground = np.array([[315.36694616, -51.1000268], [323.37439704, 48.57886129],
                       [415.04583425, -59.10747768]])
    px = project_corner(cam, ground)
    with pytest.raises(ref.AmbiguousRootError) as exc:
        ref.tilt_from_corner(NAO, px, 150.0, tilt0=0.65625 - 0.125, roll=0.267578125)
    roots = exc.value.roots
    assert len(roots) == 2 and 1e-4 < roots[1] - roots[0] < 3.2e-3
    # the ground points are rounded to 1e-8 mm, so the truth is a root to about 1e-7 rad
    assert min(abs(x - 0.65625) for x in roots) < 1e-6
    for x in roots:                                   # both are roots of the residual (2.27)
        assert abs(ref.corner_residual_oriented(NAO, px, x, 150.0, roll=0.267578125)) < 1e-9
    got = ref.tilt_from_corner(NAO, px, 150.0, tilt0=0.65625, roll=0.267578125,
                               bracket=(0.6555, 0.66))
    assert got == pytest.approx(0.65625, abs=1e-6)


def test_tilt_from_corner_ambiguous_example_eq_2_27():
    """eq-2-27: a real second root. Nao camera 460 mm, tilt 0.5, a right corner 1 m ahead and
    0.3 m left, its legs turned in 5 deg steps: for some direction a second tilt also projects a
    correctly oriented right angle (the thesis' uniqueness does not hold in general). It is
    reported with both roots, not returned; a bracket that holds only the truth returns it."""
    found = None
    for psi in np.linspace(-math.pi, math.pi, 73):
        cam = Camera(NAO, CameraPose(height=460.0, tilt=0.5))
        px = project_corner(cam, right_corner([1000.0, 300.0], psi, 300.0, 150.0))
        try:
            ref.tilt_from_corner(NAO, px, 460.0, tilt0=0.5)
        except ref.AmbiguousRootError as exc:
            found = (px, exc.roots)
            break
    assert found is not None, "no ambiguous view found"
    px, roots = found
    assert len(roots) >= 2 and min(abs(x - 0.5) for x in roots) < 1e-8
    for x in roots:                                          # each is a genuine root
        assert ref.corner_residual_oriented(NAO, px, x, 460.0) == pytest.approx(0.0, abs=1e-9)
    others = [x for x in roots if abs(x - 0.5) > 1e-6]
    gap = min(abs(x - 0.5) for x in others)
    got = ref.tilt_from_corner(NAO, px, 460.0, tilt0=0.5, bracket=(0.5 - gap / 2, 0.5 + gap / 2))
    assert got == pytest.approx(0.5, abs=1e-9)


@pytest.mark.parametrize("roll", [0.0, 0.2])
@pytest.mark.parametrize("corner", [
    [[1000.0, 0.0], [1300.0, 0.0], [1000.0, 200.0]],          # on the forward line, looks along it
    [[1500.0, 0.0], [1200.0, 0.0], [1500.0, -300.0]],         # ... corner at the far end
    [[1000.0, 0.0], [1000.0, 300.0], [700.0, 0.0]],           # lateral line ahead, forward line through F
])
def test_corner_on_the_robots_own_line_is_degenerate_eq_2_27(corner, roll):
    """eq-2-27: a corner of the forward line through the foot point and a sideways line stays a right
    angle for every tilt (tilt changes rotate the rays about the horizontal y axis, which maps
    both line families onto themselves): DegenerateCornerError, whatever the roll."""
    cam = Camera(NAO, CameraPose(height=460.0, tilt=0.5, roll=roll))
    px = project_corner(cam, np.array(ref.order_corner_points(*np.array(corner))))
    tilts = np.linspace(*ref.corner_admissible_tilts(NAO, px, roll=roll), 50)
    _, res = ref.corner_profile(NAO, px, tilts, 460.0, roll=roll)
    np.testing.assert_allclose(res, 0.0, atol=1e-9)
    with pytest.raises(ref.DegenerateCornerError, match="tilt"):
        ref.tilt_from_corner(NAO, px, 460.0, tilt0=0.4, roll=roll)
    assert issubclass(ref.DegenerateCornerError, ValueError)


@pytest.mark.parametrize("offset", [5.0, 50.0])
def test_near_degenerate_corner_is_ill_conditioned_eq_2_27(offset):
    """eq-2-27: the forward line shifted sideways by 5 or 50 mm is not degenerate; the noiseless
    root is exact, but the residual varies little, so a 0.05 deg error in the measured angle moves
    the root by much more -- far more for 5 mm than for 50 mm."""
    cam = Camera(NAO, CameraPose(height=460.0, tilt=0.5))
    ground = np.array(ref.order_corner_points(*np.array([[1000.0, offset], [1300.0, offset],
                                                         [1000.0, offset + 200.0]])))
    px = project_corner(cam, ground)
    assert ref.tilt_from_corner(NAO, px, 460.0, tilt0=0.45) == pytest.approx(0.5, abs=1e-9)
    # slope of the residual at the truth, by central differences
    step = 1e-5
    r = [ref.corner_residual_oriented(NAO, px, 0.5 + s, 460.0) for s in (-step, step)]
    slope = abs(r[1] - r[0]) / (2 * step)
    shift = deg(0.05) / slope                                # tilt error per 0.05 deg of angle error
    if offset == 5.0:
        assert shift > deg(1.0)
    else:
        assert shift < deg(0.5)


def test_corner_horizon_errors_fig_2_6_eq_2_14(plain_intrinsics):
    """eq-2-14, fig-2-6: a pixel above the horizon has no ground point (HorizonError) unless
    allow_behind; a ray exactly in the horizon plane is singular even then; a bracket in which
    a pixel never gets below the horizon is a HorizonError in the root search."""
    px = np.array([[320.0, 200.0], [400.0, 180.0], [250.0, 190.0]])   # above the centre
    with pytest.raises(HorizonError):
        ref.corner_vectors(plain_intrinsics, px, 0.0, 400.0)
    vv, w = ref.corner_vectors(plain_intrinsics, px, 0.0, 400.0, allow_behind=True)
    assert np.all(np.isfinite(vv)) and np.all(np.isfinite(w))
    on = np.array([[320.0, 240.0], [400.0, 300.0], [250.0, 300.0]])   # p1 on the horizon at tilt 0
    with pytest.raises(HorizonError):
        ref.corner_vectors(plain_intrinsics, on, 0.0, 400.0, allow_behind=True)
    with pytest.raises(HorizonError):
        ref.corner_profile(plain_intrinsics, on, [0.1, 0.0], 400.0, allow_behind=True)
    with pytest.raises(HorizonError):
        ref.tilt_from_corner(plain_intrinsics, px, 400.0, tilt0=0.0, bracket=(-0.5, 0.05))


def test_tilt_from_corner_no_root_in_bracket_eq_2_27():
    """eq-2-27: a bracket that excludes the only root: NoRootError, not a wrong tilt."""
    cam, px = fig_2_6_pixels()
    with pytest.raises(NoRootError):
        ref.tilt_from_corner(AIBO, px, 150.0, tilt0=0.6, bracket=(0.5, 1.0))
    # a 60 deg corner is never a right angle for tilts near the truth
    c = np.array([700.0, 0.0])
    w = np.array([-1.0, 0.3]) / math.hypot(1.0, 0.3)
    px60 = project_corner(cam, np.array([c, c + 200 * (rot2(deg(60)) @ w), c + 200 * w]))
    with pytest.raises(NoRootError):
        ref.tilt_from_corner(AIBO, px60, 150.0, tilt0=deg(20), bracket=(deg(15), deg(25)))


@pytest.mark.parametrize("kwargs, name", [
    (dict(pixels=[[1, 2], [3, 4]]), "pixels"),
    (dict(pixels=[[1, 2], [1, 2], [3, 4]]), "pixels"),
    (dict(height=-5.0), "height"),
    (dict(tilt0=2.0), "tilt0"),
    (dict(roll=5.0), "roll"),
    (dict(bracket=(0.5, 0.2)), "bracket"),
    (dict(degenerate_tol=0.0), "degenerate_tol"),
    (dict(samples=3), "samples"),
])
def test_tilt_from_corner_bad_input_eq_2_27(kwargs, name):
    """eq-2-27: bad arguments of the root search are ValueErrors naming the argument."""
    _, px = fig_2_6_pixels()
    args = dict(intrinsics=AIBO, pixels=px, height=150.0, tilt0=0.3)
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        ref.tilt_from_corner(**args)


def test_corner_vectors_bad_input_eq_2_19_eq_2_20():
    """eq-2-19, eq-2-20: intrinsics must be CameraIntrinsics; tilt in (-pi/2, pi/2)."""
    _, px = fig_2_6_pixels()
    with pytest.raises(ValueError, match="intrinsics"):
        ref.corner_vectors("nao", px, 0.3, 150.0)
    with pytest.raises(ValueError, match="tilt"):
        ref.corner_vectors(AIBO, px, 2.0, 150.0)
    with pytest.raises(ValueError, match="tilts"):
        ref.corner_profile(AIBO, px, [0.1, 1.6], 150.0)


# =========================================================================== §2.2.3 landmarks


@st.composite
def landmark_scenes(draw, tilt=st.floats(-0.5, 0.9)):
    h = draw(st.floats(50.0, 600.0))
    H = h + draw(st.floats(30.0, 1500.0))
    d = draw(st.floats(300.0, 6000.0))
    cam = Camera(NAO, CameraPose(height=h, tilt=draw(tilt), pan=draw(pans), x=draw(offsets),
                                 y=draw(offsets)))
    g, dl = ref.landmark_angles(cam, d, H)
    assume(abs(g) < 1.5 and abs(dl) < 1.5)
    return cam, d, H, g, dl


def post_points(cam: Camera, d: float, H: float, lateral: float = 0.0) -> np.ndarray:
    """Foot, top and the point at camera height of a post at ground distance d ahead (robot frame)."""
    a = cam.pose.pan
    base = np.array([cam.pose.x, cam.pose.y]) + d * np.array([math.cos(a), math.sin(a)]) \
        + lateral * np.array([-math.sin(a), math.cos(a)])
    return np.array([[*base, 0.0], [*base, H], [*base, cam.pose.height]])


@MEDIUM
@given(scene=landmark_scenes())
def test_landmark_angles_match_camera_projection_eq_2_33_eq_2_34(scene):
    """eq-2-33, eq-2-34: gamma and delta of the (2.33)/(2.34) geometry are the angles at which
    Camera.project sees the landmark's top and foot, and (2.33)/(2.34) give the distance back."""
    cam, d, H, g, dl = scene
    k = cam.intrinsics
    foot, top, _ = post_points(cam, d, H)
    assume(cam.to_camera(top)[0] > 1.0 and cam.to_camera(foot)[0] > 1.0)
    (uf, vf), (ut, vt) = cam.project(foot), cam.project(top)
    assert uf == pytest.approx(k.cx, abs=1e-6) and ut == pytest.approx(k.cx, abs=1e-6)
    assert g == pytest.approx(math.atan((k.cy - vt) / k.fy), abs=1e-10)
    assert dl == pytest.approx(math.atan((vf - k.cy) / k.fy), abs=1e-10)
    b, h = cam.pose.tilt, cam.pose.height
    assert math.tan(b + dl) == pytest.approx(h / d, rel=1e-9)
    assert math.tan(g - b) == pytest.approx((H - h) / d, rel=1e-9)
    assert ref.landmark_distance_from_foot(b, dl, h) == pytest.approx(d, rel=1e-9)
    assert ref.landmark_distance_from_top(b, g, h, H) == pytest.approx(d, rel=1e-9)


@MEDIUM
@given(scene=landmark_scenes())
def test_image_heights_match_pixels_eq_2_29_eq_2_30(scene):
    """eq-2-29, eq-2-30: f (tan beta + tan delta) is the image distance from the foot to the
    horizon (the post's point at camera height lies in the horizon plane), f (tan delta +
    tan gamma) the landmark's image height; f = fy in pixels."""
    cam, d, H, g, dl = scene
    foot, top, at_h = post_points(cam, d, H)
    assume(min(cam.to_camera(p)[0] for p in (foot, top)) > 1.0)
    vf, vt, vh = cam.project(foot)[1], cam.project(top)[1], cam.project(at_h)[1]
    fy = cam.intrinsics.fy
    assert ref.horizon_height_image(fy, cam.pose.tilt, dl) == pytest.approx(vf - vh, rel=1e-8, abs=1e-6)
    assert ref.landmark_height_image(fy, dl, g) == pytest.approx(vf - vt, rel=1e-8, abs=1e-6)


@MEDIUM
@given(scene=landmark_scenes(tilt=st.just(0.0)))
def test_intercept_theorem_exact_at_zero_tilt_eq_2_28_eq_2_31_eq_2_32(scene):
    """eq-2-28, eq-2-31, eq-2-32: with beta = 0 the image plane is parallel to the landmark, so the
    intercept estimate h h_I / h_R of the horizon and the tilt from (2.31)/(2.32) are exact."""
    cam, d, H, g, dl = scene
    h = cam.pose.height
    foot, top, at_h = post_points(cam, d, H)
    vf, vt, vh = cam.project(foot)[1], cam.project(top)[1], cam.project(at_h)[1]
    assert ref.horizon_height_intercept(h, vf - vt, H) == pytest.approx(vf - vh, rel=1e-9, abs=1e-7)
    assert ref.tilt_intercept(g, dl, h, H) == pytest.approx(0.0, abs=1e-10)
    hi = ref.landmark_height_image(1.0, dl, g)
    assert ref.tilt_intercept_image(hi, 1.0, dl, h, H) == pytest.approx(0.0, abs=1e-10)


@MEDIUM
@given(scene=landmark_scenes(), f=st.floats(0.5, 1000.0))
def test_2_31_and_2_32_corrected_agree_printed_differs_eq_2_31_eq_2_32(scene, f):
    """eq-2-31, eq-2-32: (2.31) with h_I from (2.30) equals the corrected (2.32); the printed one
    satisfies tan(printed) = tan(corrected) - 2 h/H tan(gamma)."""
    cam, d, H, g, dl = scene
    h = cam.pose.height
    b = ref.tilt_intercept(g, dl, h, H)
    hi = ref.landmark_height_image(f, dl, g)
    assert ref.tilt_intercept_image(hi, f, dl, h, H) == pytest.approx(b, abs=1e-10)
    bp = ref.tilt_intercept_printed(g, dl, h, H)
    assert math.tan(bp) == pytest.approx(math.tan(b) - 2 * h / H * math.tan(g), rel=1e-9, abs=1e-12)


def test_printed_2_32_at_the_fig_2_9_setting_eq_2_32_fig_2_9():
    """eq-2-32, fig-2-9: d = 1000, h_R = 350, h = 150, beta = 12 deg: corrected within 0.5 deg of
    12 deg (the approximation), the printed sign gives a negative tilt."""
    cam = Camera(AIBO, CameraPose(height=150.0, tilt=deg(12)))
    g, dl = ref.landmark_angles(cam, 1000.0, 350.0)
    assert abs(math.degrees(ref.tilt_intercept(g, dl, 150.0, 350.0)) - 12.0) < 0.5
    assert math.degrees(ref.tilt_intercept_printed(g, dl, 150.0, 350.0)) < 0.0


def test_intercept_error_below_half_a_degree_for_the_aibo_but_not_at_large_tilt_eq_2_28_eq_2_32():
    """eq-2-28, eq-2-32 (§2.3.2, fig. 2.12): h = 150, H = 350, Aibo (44 deg vertical opening).
    Over the symmetric range |beta| <= (theta - (gamma + delta))/2 of (2.46)/(2.47) (our reading
    of the garbled print) the error stays below the thesis' 0.5 deg; over the exact range in
    which top and foot are both in the image (gamma, delta <= theta/2) it reaches more (about
    0.6 deg near d = 500 mm, up to degrees for d < 400 mm). The error grows with the tilt and
    exceeds 1.5 deg at beta = 0.8 rad."""
    h, H, th = 150.0, 350.0, deg(44.0)
    worst_sym, worst_exact = 0.0, 0.0
    for d in np.linspace(500.0, 5000.0, 91):
        span = math.atan(h / d) + math.atan((H - h) / d)          # (2.47)
        bound = (th - span) / 2
        exact = (math.atan(h / d) - th / 2, th / 2 - math.atan((H - h) / d))
        for lo, hi, which in ((-bound, bound, "sym"), (*exact, "exact")):
            if lo >= hi:
                continue
            for b in np.linspace(lo, hi, 201):
                g, dl = math.atan((H - h) / d) + b, math.atan(h / d) - b     # (2.43)/(2.44) with arctan
                e = abs(ref.tilt_intercept(g, dl, h, H) - b)
                if which == "sym":
                    worst_sym = max(worst_sym, e)
                else:
                    worst_exact = max(worst_exact, e)
    assert deg(0.45) < worst_sym < deg(0.51)                     # "0.5 Grad nicht überschreitet"
    assert deg(0.5) < worst_exact < deg(0.7)
    errs = []
    for b in (0.0, 0.2, 0.4, 0.8):
        g, dl = ref.landmark_angles(Camera(AIBO, CameraPose(height=h, tilt=b)), 1000.0, H)
        errs.append(abs(ref.tilt_intercept(g, dl, h, H) - b))
    assert errs[0] < 1e-12 and np.all(np.diff(errs) > 0) and errs[-1] > deg(1.5)


@MEDIUM
@given(scene=landmark_scenes(), residual=st.sampled_from(["f", "g"]))
def test_tilt_implicit_is_exact_eq_2_35_eq_2_36_eq_2_37(scene, residual):
    """eq-2-35, eq-2-36, eq-2-37: the implicit method recovers the true tilt exactly (no
    approximation); (2.35) holds at the truth, f and g vanish there and are >= 0."""
    cam, d, H, g, dl = scene
    h, b = cam.pose.height, cam.pose.tilt
    assert ref.implicit_relation(b, g, dl, h, H) == pytest.approx(0.0, abs=1e-9 * (1 + abs(math.tan(g - b))))
    assert ref.implicit_residual_f(b, g, dl, h, H) == pytest.approx(0.0, abs=1e-18)
    assert ref.implicit_residual_g(b, g, dl, h, H) == pytest.approx(0.0, abs=1e-12 * H ** 2)
    got = ref.tilt_implicit(g, dl, h, H, residual=residual)
    assert got == pytest.approx(b, abs=1e-9)
    start = ref.tilt_intercept(g, dl, h, H)
    assert ref.tilt_implicit(g, dl, h, H, tilt0=start, residual=residual) == pytest.approx(b, abs=1e-9)


def test_fig_2_9_f_and_g_have_a_double_root_at_12_degrees_fig_2_9_eq_2_36_eq_2_37():
    """fig-2-9, eq-2-36, eq-2-37: d = 1000 mm, h_R = 350, h = 150, beta = 12 deg. Both functions are
    squares: >= 0, zero only at 12 deg, no sign change (a bracket sees nothing); their signed
    forms change sign there; g has a pole where beta + delta = pi/2."""
    cam = Camera(AIBO, CameraPose(height=150.0, tilt=deg(12)))
    g, dl = ref.landmark_angles(cam, 1000.0, 350.0)
    betas = np.radians(np.linspace(-60.0, 60.0, 2401))
    betas = betas[np.abs(betas + dl) < math.pi / 2 - 1e-3]
    fv = ref.implicit_residual_f(betas, g, dl, 150.0, 350.0)
    assert np.all(fv >= 0)
    assert math.degrees(betas[np.argmin(fv)]) == pytest.approx(12.0, abs=0.05)
    sf = ref.implicit_residual_f_signed(betas, g, dl, 150.0, 350.0)
    assert np.all(np.diff(sf) < 0)                              # strictly decreasing: one root
    assert np.count_nonzero(np.sign(sf[:-1]) != np.sign(sf[1:])) == 1
    inside = betas[(betas - g > -math.pi / 2 + 1e-3) & (betas - g < math.pi / 2 - 1e-3)]
    gv = ref.implicit_residual_g(inside, g, dl, 150.0, 350.0)
    assert np.all(gv >= 0) and math.degrees(inside[np.argmin(gv)]) == pytest.approx(12.0, abs=0.05)
    pole = math.pi / 2 - dl
    assert ref.implicit_residual_g(pole - 1e-6, g, dl, 150.0, 350.0) > 1e12
    assert math.degrees(ref.tilt_implicit(g, dl, 150.0, 350.0)) == pytest.approx(12.0, abs=1e-9)


@pytest.mark.parametrize("func, args, name", [
    (ref.tilt_intercept, (0.3, 0.2, 400.0, 350.0), "lower than needed"),
    (ref.tilt_intercept, (0.3, 0.2, 350.0, 350.0), "H"),
    (ref.tilt_intercept_printed, (0.3, 0.2, 0.0, 350.0), "h"),
    (ref.tilt_intercept, (0.1, -0.2, 150.0, 350.0), "gamma \\+ delta"),
    (ref.tilt_intercept, (1.6, 0.2, 150.0, 350.0), "gamma"),
    (ref.tilt_implicit, (0.3, 0.2, 400.0, 350.0), "lower than needed"),
    (ref.horizon_height_intercept, (150.0, float("nan"), 350.0), "h_image"),
    (ref.horizon_height_intercept, (500.0, 10.0, 350.0), "lower than needed"),
    (ref.horizon_height_image, (0.0, 0.1, 0.1), "f"),
    (ref.landmark_height_image, (1.0, 2.0, 0.1), "delta"),
    (ref.implicit_residual_f, ([0.1, np.inf], 0.3, 0.2, 150.0, 350.0), "beta"),
    (ref.landmark_distance_from_foot, (-0.3, 0.1, 150.0), "beta \\+ delta"),
    (ref.landmark_distance_from_top, (0.3, 0.1, 150.0, 350.0), "gamma - beta"),
    (ref.horizon_point_on_post, ([1.0, 2.0], [1.0, 50.0], 900.0, 800.0), "lower than needed"),
])
def test_bad_landmark_input_eq_2_28_eq_2_29_eq_2_30_eq_2_32_eq_2_33_eq_2_34_eq_2_36(func, args, name):
    """eq-2-28, eq-2-29, eq-2-30, eq-2-32, eq-2-33, eq-2-34, eq-2-36: ValueError naming the
    argument; a landmark not higher than the camera is "lower than needed"."""
    with pytest.raises(ValueError, match=name):
        func(*args)
    with pytest.raises(ValueError, match="residual"):
        ref.tilt_implicit(0.3, 0.2, 150.0, 350.0, residual="h")
    with pytest.raises(ValueError, match="roll"):
        ref.landmark_angles(Camera(AIBO, CameraPose(150.0, 0.1, roll=0.1)), 1000.0, 350.0)


# =========================================================================== §2.2.4 roll


@MEDIUM
@given(tilt=st.floats(-0.4, 0.4), roll=st.floats(-1.2, 1.2), fy_ratio=st.floats(0.8, 1.25))
def test_roll_from_the_true_horizon_segment_is_exact(tilt, roll, fy_ratio):
    """§2.2.4 (eq-2-2 horizon): two points of the camera's own horizon line give the roll exactly,
    whatever the tilt and non-square pixels; positive roll = horizon rises to the right."""
    k = CameraIntrinsics(640, 480, 500.0, 500.0 * fy_ratio, 322.0, 236.0)
    cam = Camera(k, CameraPose(height=400.0, tilt=tilt, roll=roll))
    seg = cam.horizon_segment()
    assume(seg is not None and seg[1, 0] - seg[0, 0] > 10.0)
    got = ref.roll_from_horizon_points(seg[0], seg[1], k.fx, k.fy)
    assert got == pytest.approx(roll, abs=1e-9)
    if roll > 1e-6:
        assert seg[1, 1] < seg[0, 1]                             # rises to the right
    # the raw pixel slope is only right for square pixels: tan(raw) = fy/fx tan(roll)
    raw = math.atan2(-(seg[1, 1] - seg[0, 1]), seg[1, 0] - seg[0, 0])
    assert math.tan(raw) == pytest.approx(k.fy / k.fx * math.tan(roll), rel=1e-7, abs=1e-9)


def goal_posts(cam: Camera, d: float):
    """Foot, top and camera-height points of the two SPL goal posts d ahead, left post first."""
    return post_points(cam, d, POST_HEIGHT, GOAL_WIDTH / 2), post_points(cam, d, POST_HEIGHT, -GOAL_WIDTH / 2)


@MEDIUM
@given(tilt=st.floats(-0.1, 0.3), roll=st.floats(-0.4, 0.4), d=st.floats(2000.0, 5000.0),
       pan=st.floats(-0.2, 0.2))
def test_roll_from_two_goal_posts_within_the_intercept_tolerance_eq_2_28(tilt, roll, d, pan):
    """eq-2-28 (§2.2.4): the horizon put on both posts of an SPL goal (1400 mm apart, 800 mm high;
    Nao camera 460 mm) by the intercept theorem gives the roll. Tolerance: if the two estimated
    horizon points are e_l, e_r (normalized image units) off the true ones (the posts' points at
    camera height) the line turns by at most arcsin((e_l + e_r)/L), L the true points' distance."""
    cam = Camera(NAO, CameraPose(height=NAO_H, tilt=tilt, roll=roll, pan=pan))
    k = cam.intrinsics
    est, true = [], []
    for foot, top, at_h in goal_posts(cam, d):
        pf, pt, ph = cam.project(np.array([foot, top, at_h]))
        est.append(ref.horizon_point_on_post(pt, pf, NAO_H, POST_HEIGHT))
        true.append(ph)
    est, true = np.array(est), np.array(true)
    assert est[0, 0] < est[1, 0]                                  # the left post is left
    got = ref.roll_from_horizon_points(est[0], est[1], k.fx, k.fy)
    norm = lambda p: np.array([(p[0] - k.cx) / k.fx, (k.cy - p[1]) / k.fy])  # noqa: E731
    e = [np.linalg.norm(norm(a) - norm(b)) for a, b in zip(est, true)]
    length = np.linalg.norm(norm(true[1]) - norm(true[0]))
    tol = math.asin(min(1.0, (e[0] + e[1]) / length))
    assert abs(got - roll) <= tol + 1e-9
    assert tol < deg(3.0)                                         # and the tolerance is small
    assert ref.roll_from_horizon_points(true[0], true[1], k.fx, k.fy) == pytest.approx(roll, abs=1e-9)


@pytest.mark.parametrize("roll", [-0.3, 0.0, 0.25])
def test_roll_from_goal_posts_exact_at_zero_tilt_eq_2_28(roll):
    """eq-2-28: with tilt 0 the intercept theorem is exact, so is the roll from the two posts."""
    cam = Camera(NAO, CameraPose(height=NAO_H, tilt=0.0, roll=roll))
    pts = []
    for foot, top, at_h in goal_posts(cam, 3000.0):
        pf, pt, ph = cam.project(np.array([foot, top, at_h]))
        pts.append(ref.horizon_point_on_post(pt, pf, NAO_H, POST_HEIGHT))
        np.testing.assert_allclose(pts[-1], ph, atol=1e-9)
    assert ref.roll_from_horizon_points(pts[0], pts[1], NAO.fx, NAO.fy) == pytest.approx(roll, abs=1e-12)


def test_roll_from_horizon_points_bad_input():
    """§2.2.4: ValueError naming the argument; p_right must lie right of p_left."""
    with pytest.raises(ValueError, match="p_right"):
        ref.roll_from_horizon_points([100.0, 50.0], [50.0, 60.0], 500.0, 500.0)
    with pytest.raises(ValueError, match="fy"):
        ref.roll_from_horizon_points([10.0, 50.0], [50.0, 60.0], 500.0, 0.0)
    with pytest.raises(ValueError, match="pixels_top"):
        ref.horizon_point_on_post([1.0], [1.0, 50.0], 400.0, 800.0)


# =========================================================================== §2.2.5 Aibo neck (2.38)-(2.40)


H_NECK, L1, L2 = 100.0, 50.0, 40.0


def test_aibo_height_and_tilt_by_hand_eq_2_38_eq_2_39():
    """eq-2-38, eq-2-39: theta = pi/2, phi = -70 deg: beta = pi - pi/2 - 70 deg = 20 deg and
    h = 100 + 50 cos 70 deg - 40 sin(pi/2 - pi/2 + 70 deg) = 100 + 17.101 - 37.588 mm."""
    phi = deg(-70.0)
    assert math.degrees(ref.aibo_tilt(phi, math.pi / 2)) == pytest.approx(20.0, abs=1e-12)
    want = 100.0 + 50.0 * 0.3420201433256687 - 40.0 * 0.9396926207859084
    assert ref.aibo_camera_height(phi, H_NECK, L1, L2, math.pi / 2) == pytest.approx(want, abs=1e-10)
    # theta = pi/2: h = H + l1 cos(phi) + l2 sin(phi)
    phis = np.linspace(-2.0, 0.5, 11)
    np.testing.assert_allclose(ref.aibo_camera_height(phis, H_NECK, L1, L2, math.pi / 2),
                               H_NECK + L1 * np.cos(phis) + L2 * np.sin(phis), atol=1e-12)


def neck_scene(beta: float, d: float, theta: float = math.pi / 2):
    """alpha, gamma of a ball (radius 45) at ground distance d straight ahead of the Aibo whose
    camera height follows the neck angle phi = beta - pi + theta (2.38)/(2.39)."""
    h = ref.aibo_camera_height(beta - math.pi + theta, H_NECK, L1, L2, theta)
    cam = Camera(AIBO, CameraPose(height=h, tilt=beta))
    obs = ref.ball_observation(cam, [d, 0.0, RHO], RHO)
    return obs.alpha, obs.gamma, h


@MEDIUM
@given(beta=st.floats(0.0, 0.8), d=st.floats(300.0, 3000.0), theta=st.floats(1.2, 1.9))
def test_tilt_from_neck_recovers_tilt_and_neck_angle_eq_2_38_eq_2_39_eq_2_40(beta, d, theta):
    """eq-2-38, eq-2-39, eq-2-40: the consistent (2.40) vanishes at the true tilt and its root gives
    beta and phi = beta - pi + theta without the neck sensor; the printed (2.40) does not vanish."""
    alpha, gamma, _ = neck_scene(beta, d, theta)
    args = (alpha, gamma, H_NECK, L1, L2, theta, RHO)
    assert ref.neck_residual(beta, *args) == pytest.approx(0.0, abs=1e-12)
    sol = ref.tilt_from_neck(*args)
    assert sol.beta == pytest.approx(beta, abs=1e-9)
    assert sol.phi == pytest.approx(beta - math.pi + theta, abs=1e-9)
    assert ref.aibo_tilt(sol.phi, theta) == pytest.approx(sol.beta, abs=1e-12)
    if abs(gamma) > 1e-3:
        assert abs(ref.neck_residual_printed(beta, *args)) > 1e-4


@MEDIUM
@given(beta=st.floats(-1.5, 1.5), alpha=st.floats(0.01, 0.3), gamma=st.floats(-0.5, 0.5))
def test_printed_2_40_is_the_consistent_form_with_gamma_negated_eq_2_40_eq_2_15(beta, alpha, gamma):
    """eq-2-40, eq-2-15: cos(beta + gamma - pi/2) (printed) = cos(pi/2 - beta + (-gamma)): the printed
    residual is (2.15) with gamma measured downwards."""
    args = (H_NECK, L1, L2, math.pi / 2, RHO)
    assert ref.neck_residual_printed(beta, alpha, gamma, *args) == \
        pytest.approx(ref.neck_residual(beta, alpha, -gamma, *args), abs=1e-12)


def test_fig_2_11_exactly_one_root_in_minus_90_to_90_degrees_fig_2_11_eq_2_40():
    """fig-2-11, eq-2-40: H = 100, rho = 45, d = 1000, beta = 20 deg, l1 = 50, l2 = 40, theta = pi/2.
    Sampled densely on [-90, 90] deg, the consistent residual changes sign exactly once, at 20 deg;
    the printed one also changes sign once -- but far from 20 deg (its root is the tilt for which
    the ball would be seen at -gamma)."""
    alpha, gamma, h = neck_scene(deg(20), 1000.0)
    assert h == pytest.approx(100.0 + 50.0 * math.cos(deg(70)) - 40.0 * math.sin(deg(70)), abs=1e-9)
    betas = np.radians(np.linspace(-90.0, 90.0, 180001))
    args = (alpha, gamma, H_NECK, L1, L2, math.pi / 2, RHO)
    for func in (ref.neck_residual, ref.neck_residual_printed):
        r = func(betas, *args)
        sc = np.nonzero(np.sign(r[:-1]) != np.sign(r[1:]))[0]
        assert len(sc) == 1
        if func is ref.neck_residual:
            assert math.degrees(betas[sc[0]]) == pytest.approx(20.0, abs=2e-3)
        else:
            assert abs(math.degrees(betas[sc[0]]) - 20.0) > 10.0
    sol = ref.tilt_from_neck(*args)
    assert math.degrees(sol.beta) == pytest.approx(20.0, abs=1e-9)
    assert math.degrees(sol.phi) == pytest.approx(-70.0, abs=1e-9)


def test_tilt_from_neck_failures_eq_2_40():
    """eq-2-40: a bracket without the root is a NoRootError; bad arguments name themselves."""
    alpha, gamma, _ = neck_scene(deg(20), 1000.0)
    args = (alpha, gamma, H_NECK, L1, L2, math.pi / 2, RHO)
    with pytest.raises(NoRootError):
        ref.tilt_from_neck(*args, bracket=(deg(30), deg(90)))
    with pytest.raises(ValueError, match="bracket"):
        ref.tilt_from_neck(*args, bracket=(1.0, 0.0))
    with pytest.raises(ValueError, match="alpha"):
        ref.tilt_from_neck(0.0, gamma, H_NECK, L1, L2, math.pi / 2, RHO)
    with pytest.raises(ValueError, match="l1"):
        ref.tilt_from_neck(alpha, gamma, H_NECK, -1.0, L2, math.pi / 2, RHO)
    with pytest.raises(ValueError, match="phi"):
        ref.aibo_camera_height(float("nan"), H_NECK, L1, L2, 1.0)
