"""Tests of worldmodel.vision.error_analysis: the error analysis of thesis §2.3, eq. (2.41)-(2.52), fig. 2.12/2.13.

Independent references: the pinhole camera of the package (Camera.project for the landmark's
and the ball's image), the intercept theorem (2.28)/(2.29) evaluated directly on pixel rows,
closed forms typed in from the thesis text and textbook trigonometry (tan x - arctan x =
2x^3/3 + ..., tan of a sum), scipy.optimize.brentq run by the test itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy import optimize

from worldmodel.vision import error_analysis as E
from worldmodel.vision import reference as ref
from worldmodel.vision import robots
from worldmodel.vision.camera import Camera, CameraIntrinsics, CameraPose

from ._refs import CHEAP, MEDIUM

DEG = math.pi / 180
AIBO_FOV_V = 44.0 * DEG          # table B.1
H_AIBO, H_GOAL = 150.0, 350.0     # fig. 2.12: h = 150 mm, H = 350 mm

distances = st.floats(300.0, 8000.0)
cam_heights = st.floats(50.0, 600.0)
small_tilts = st.floats(-0.5, 0.5)


# ----------------------------------------------------------------- independent references


def landmark_rows(cam: Camera, d: float, H: float) -> tuple[float, float]:
    """Image rows of a landmark's top and foot straight ahead at distance d (Camera.project)."""
    px = cam.project(np.array([[d, 0.0, H], [d, 0.0, 0.0]]))
    np.testing.assert_allclose(px[:, 0], cam.intrinsics.cx, atol=1e-9)    # central column
    return float(px[0, 1]), float(px[1, 1])


def landmark_angles_by_camera(cam: Camera, d: float, H: float) -> tuple[float, float]:
    """gamma (centre up to the top), delta (centre down to the foot) from the projected rows."""
    k = cam.intrinsics
    v_top, v_foot = landmark_rows(cam, d, H)
    return math.atan((k.cy - v_top) / k.fy), math.atan((v_foot - k.cy) / k.fy)


def strahlensatz_tilt_from_pixels(cam: Camera, d: float, H: float, h: float | None = None,
                                  rows: tuple[float, float] | None = None) -> float:
    """(2.28) + (2.29) on pixel rows: mark the horizon at h * h_I / H above the foot, read beta."""
    k = cam.intrinsics
    h = cam.pose.height if h is None else h
    v_top, v_foot = landmark_rows(cam, d, H) if rows is None else rows
    h_image = v_foot - v_top                      # landmark height in the image (px)
    v_horizon = v_foot - h * h_image / H          # (2.28)
    return math.atan((k.cy - v_horizon) / k.fy)   # (2.29): the horizon lies tan(beta) above centre


def in_front(beta: float, d: float, h: float, H: float, margin: float = 0.1) -> bool:
    """Top and foot at least ``margin`` rad inside the half space in front of the camera."""
    return (abs(math.atan((H - h) / d) + beta) < math.pi / 2 - margin
            and abs(math.atan(h / d) - beta) < math.pi / 2 - margin)


def generic_camera(fov_v: float, h: float, tilt: float, width: int = 208,
                   height: int = 160) -> Camera:
    k = CameraIntrinsics.from_fov(width, height, 55.0 * DEG, fov_v)
    return Camera(k, CameraPose(height=h, tilt=tilt))


# =========================================================================== (2.41)


def test_horizon_tilt_error_thesis_number_eq_2_41():
    """eq-2-41: h_e = 3 cm at d = 1 m gives 'beta_e = 0.03' -- exactly arctan(0.03) = 0.029991."""
    be = E.horizon_tilt_error(30.0, 1000.0)
    assert isinstance(be, float)
    assert be == pytest.approx(0.03, abs=1e-5)            # the thesis' rounded value
    assert be == pytest.approx(0.029991, abs=5e-7)        # arctan(0.03) to six places
    assert math.tan(be) * 1000.0 == pytest.approx(30.0, rel=1e-14)
    assert math.degrees(be) == pytest.approx(1.718, abs=1e-3)


@CHEAP
@given(he=st.floats(-200.0, 200.0), d=distances)
def test_horizon_tilt_error_properties_eq_2_41(he, d):
    """eq-2-41: tan(beta_e) d = h_e; odd in h_e; smaller for a farther landmark ('robuster')."""
    be = E.horizon_tilt_error(he, d)
    assert math.tan(be) * d == pytest.approx(he, rel=1e-12, abs=1e-9)
    assert E.horizon_tilt_error(-he, d) == pytest.approx(-be, abs=1e-15)
    assert abs(E.horizon_tilt_error(he, 2 * d)) <= abs(be)


@MEDIUM
@given(he=st.floats(-60.0, 60.0), d=st.floats(800.0, 6000.0))
def test_horizon_error_is_the_intercept_estimate_with_a_wrong_height_eq_2_41(he, d):
    """eq-2-41: a level Aibo sees the goal; the intercept method (2.32) run with h + h_e instead
    of h returns arctan(h_e/d) (the true tilt is 0) -- angles from Camera.project."""
    cam = robots.AIBO_ERS7.camera(tilt=0.0, height=H_AIBO)
    gamma, delta = landmark_angles_by_camera(cam, d, H_GOAL)
    estimate = ref.tilt_intercept(gamma, delta, H_AIBO + he, H_GOAL)
    assert estimate == pytest.approx(E.horizon_tilt_error(he, d), abs=1e-12)
    # the same with the horizon marked on the pixels directly, (2.28)/(2.29)
    assert strahlensatz_tilt_from_pixels(cam, d, H_GOAL, h=H_AIBO + he) == pytest.approx(
        math.atan(he / d), abs=1e-12)


def test_horizon_tilt_error_vectorised_and_validated_eq_2_41():
    """eq-2-41: arrays broadcast; d <= 0, NaN and mismatched shapes raise ValueError."""
    out = E.horizon_tilt_error([[10.0], [30.0]], [500.0, 1000.0, 2000.0])
    assert out.shape == (2, 3)
    np.testing.assert_allclose(out[1, 1], math.atan(0.03), rtol=1e-15)
    with pytest.raises(ValueError, match="d must be > 0"):
        E.horizon_tilt_error(30.0, 0.0)
    with pytest.raises(ValueError, match="h_error"):
        E.horizon_tilt_error(float("nan"), 1000.0)
    with pytest.raises(ValueError, match="broadcastable"):
        E.horizon_tilt_error([1.0, 2.0], [1.0, 2.0, 3.0])


# =========================================================================== (2.43)/(2.44)


@MEDIUM
@given(beta=small_tilts, d=distances, h=cam_heights, H=st.floats(10.0, 1200.0))
def test_landmark_angles_match_camera_projection_eq_2_43_eq_2_44(beta, d, h, H):
    """eq-2-43, eq-2-44 (corrected, arctan): the angles of the projected top and foot."""
    assume(in_front(beta, d, h, H))
    cam = robots.AIBO_ERS7.camera(tilt=beta, height=h)
    gamma, delta = ref.landmark_angles_from_tilt(beta, d, h, H)
    g_cam, d_cam = landmark_angles_by_camera(cam, d, H)
    assert gamma == pytest.approx(g_cam, abs=1e-10)
    assert delta == pytest.approx(d_cam, abs=1e-10)
    # and the (2.33)/(2.34) relations the thesis starts from
    assert math.tan(beta + delta) == pytest.approx(h / d, rel=1e-9)
    assert math.tan(gamma - beta) == pytest.approx((H - h) / d, rel=1e-9, abs=1e-12)


def test_landmark_angles_agree_with_reference_eq_2_43_eq_2_44():
    """eq-2-43, eq-2-44: same numbers as worldmodel.vision.reference.landmark_angles; vectorised."""
    betas = np.linspace(-0.3, 0.3, 7)
    gamma, delta = ref.landmark_angles_from_tilt(betas, 1000.0, H_AIBO, H_GOAL)
    assert gamma.shape == delta.shape == (7,)
    for b, g, dl in zip(betas, gamma, delta):
        cam = robots.AIBO_ERS7.camera(tilt=float(b), height=H_AIBO)
        assert (g, dl) == pytest.approx(ref.landmark_angles(cam, 1000.0, H_GOAL), abs=1e-14)


def test_printed_landmark_angles_are_wrong_eq_2_43_eq_2_44():
    """eq-2-43, eq-2-44 as printed (tan for arctan): at d = 1000, h = 150, H = 350, beta* = 12 deg
    they disagree with the projected landmark by tan x - arctan x (0.30 deg for the top, x = 0.2;
    0.13 deg for the foot, x = 0.15)."""
    beta = 12 * DEG
    cam = robots.AIBO_ERS7.camera(tilt=beta, height=H_AIBO)
    g_cam, d_cam = landmark_angles_by_camera(cam, 1000.0, H_GOAL)
    g_pr, d_pr = E.landmark_angles_from_tilt_printed(beta, 1000.0, H_AIBO, H_GOAL)
    assert g_pr - g_cam == pytest.approx(math.tan(0.2) - math.atan(0.2), abs=1e-12)
    assert d_pr - d_cam == pytest.approx(math.tan(0.15) - math.atan(0.15), abs=1e-12)
    assert math.degrees(g_pr - g_cam) == pytest.approx(0.3045, abs=5e-4)
    assert math.degrees(d_pr - d_cam) == pytest.approx(0.1286, abs=5e-4)
    # the printed form puts the top 1 px (Aibo: 198 px/rad) too high -- not a rounding matter
    fy = cam.intrinsics.fy
    assert fy * (math.tan(g_pr) - math.tan(g_cam)) > 1.0


@CHEAP
@given(beta=small_tilts, x=st.floats(1e-3, 0.05))
def test_printed_landmark_angles_agree_only_to_first_order_eq_2_43(beta, x):
    """eq-2-43: printed - corrected = tan x - arctan x = 2/3 x^3 + O(x^5), whatever the tilt."""
    h, H = 100.0, 300.0
    d = (H - h) / x
    g, _ = ref.landmark_angles_from_tilt(beta, d, h, H)
    g_pr, _ = E.landmark_angles_from_tilt_printed(beta, d, h, H)
    assert (g_pr - g) / x**3 == pytest.approx(2.0 / 3.0, abs=2 * x**2 + 1e-6)


def test_landmark_angles_validation_eq_2_43_eq_2_44():
    """eq-2-43, eq-2-44: a point behind the camera, d <= 0, bad heights -> ValueError."""
    with pytest.raises(ValueError, match="beta_true"):
        ref.landmark_angles_from_tilt(1.5, 1000.0, 150.0, 350.0)   # gamma > pi/2
    with pytest.raises(ValueError, match="d must be > 0"):
        ref.landmark_angles_from_tilt(0.1, [1000.0, -1.0], 150.0, 350.0)
    with pytest.raises(ValueError, match="H must be > 0"):
        ref.landmark_angles_from_tilt(0.1, 1000.0, 150.0, 0.0)
    with pytest.raises(ValueError, match="beta_true"):
        E.landmark_angles_from_tilt_printed(float("inf"), 1000.0, 150.0, 350.0)


# =========================================================================== (2.42)/(2.45)


@CHEAP
@given(d=distances, h=cam_heights, extra=st.floats(10.0, 1000.0))
def test_intercept_deviation_vanishes_for_a_level_camera_eq_2_42_eq_2_45(d, h, extra):
    """eq-2-42, eq-2-45: the Strahlensatz is exact at beta* = 0 (image plane parallel to the
    landmark), so |beta* - beta(beta*)| = 0; the printed (2.42) is off by arctan(2h(H-h)/(dH))."""
    H = h + extra
    assert E.intercept_deviation(0.0, d, h, H) == pytest.approx(0.0, abs=1e-14)
    assert E.intercept_deviation_printed(0.0, d, h, H) == pytest.approx(
        math.atan(2 * h * (H - h) / (d * H)), rel=1e-9)


@MEDIUM
@given(beta=st.floats(-0.35, 0.35), d=st.floats(600.0, 6000.0))
def test_intercept_deviation_is_the_pixel_strahlensatz_error_eq_2_42_eq_2_45(beta, d):
    """eq-2-42, eq-2-45: (2.45) equals the error of marking the horizon on the projected
    landmark by (2.28) and reading the tilt by (2.29) -- all on Camera pixels."""
    cam = robots.AIBO_ERS7.camera(tilt=beta, height=H_AIBO)
    expected = abs(beta - strahlensatz_tilt_from_pixels(cam, d, H_GOAL))
    assert E.intercept_deviation(beta, d, H_AIBO, H_GOAL) == pytest.approx(expected, abs=1e-11)


def test_intercept_deviation_curve_fig_2_12_left_eq_2_45():
    """eq-2-45, fig-2-12 (left): d = 1000, h = 150, H = 350 on a grid of true tilts; the same as
    scalar calls, zero only at beta* = 0, growing with |beta*|; the printed (2.42) is 9.7 deg off
    at beta* = 0 and up to tens of degrees elsewhere."""
    betas = np.linspace(-25 * DEG, 25 * DEG, 101)
    dev = E.intercept_deviation(betas, 1000.0, H_AIBO, H_GOAL)
    assert dev.shape == betas.shape
    for b, x in zip(betas[::10], dev[::10]):
        assert x == pytest.approx(E.intercept_deviation(float(b), 1000.0, H_AIBO, H_GOAL), abs=0)
    assert dev[50] == pytest.approx(0.0, abs=1e-15)
    assert np.all(np.diff(dev[50:]) > 0) and np.all(np.diff(dev[:51]) < 0)
    # at the 12 deg of fig. 2.9 the approximation is off by a fraction of a degree
    dev12 = math.degrees(E.intercept_deviation(12 * DEG, 1000.0, H_AIBO, H_GOAL))
    assert 0.05 < dev12 < 0.5
    printed = E.intercept_deviation_printed(betas, 1000.0, H_AIBO, H_GOAL)
    assert printed[50] == pytest.approx(math.atan(2 * 150 * 200 / (1000 * 350)), rel=1e-12)
    assert math.degrees(printed[50]) > 9.7 and np.max(printed) > 30 * DEG


def test_intercept_deviation_validation_eq_2_45():
    """eq-2-45: H <= h (no landmark above the horizon) and d <= 0 raise ValueError."""
    with pytest.raises(ValueError, match="H must be > h"):
        E.intercept_deviation(0.1, 1000.0, 350.0, 150.0)
    with pytest.raises(ValueError, match="d must be > 0"):
        E.intercept_deviation(0.1, 0.0, 150.0, 350.0)


# =========================================================================== (2.46)


def test_visible_tilt_range_thesis_situation_eq_2_46():
    """eq-2-46: d = 1000, h = 150, H = 350, theta = 44 deg. Derived: [arctan(0.15) - 22 deg,
    22 deg - arctan(0.2)] = [-13.469, 10.690] deg; printed (symmetric): +-12.080 deg."""
    lo, hi = E.visible_tilt_range(1000.0, H_AIBO, H_GOAL, AIBO_FOV_V)
    plo, phi = E.visible_tilt_range_printed(1000.0, H_AIBO, H_GOAL, AIBO_FOV_V)
    assert math.degrees(lo) == pytest.approx(math.degrees(math.atan(0.15)) - 22.0, abs=1e-12)
    assert math.degrees(hi) == pytest.approx(22.0 - math.degrees(math.atan(0.2)), abs=1e-12)
    assert math.degrees(lo) == pytest.approx(-13.469, abs=1e-3)
    assert math.degrees(hi) == pytest.approx(10.690, abs=1e-3)
    assert math.degrees(phi) == pytest.approx(12.080, abs=1e-3)
    assert plo == -phi
    # same width, different centre
    assert hi - lo == pytest.approx(phi - plo, abs=1e-15)
    assert (lo + hi) / 2 == pytest.approx((math.atan(0.15) - math.atan(0.2)) / 2, abs=1e-15)


def test_visible_tilt_range_bounds_put_the_landmark_on_the_border_eq_2_46():
    """eq-2-46: with the Aibo's camera (vertical FOV 44 deg) the foot lies exactly on the lower
    border at the lower bound, the top exactly on the upper border at the upper bound; the
    printed bounds cut the top off (upper) or leave the foot short of the border (lower)."""
    d = 1000.0
    lo, hi = E.visible_tilt_range(d, H_AIBO, H_GOAL, AIBO_FOV_V)
    n_rows = robots.AIBO_ERS7.height
    assert robots.AIBO_ERS7.intrinsics().fov_v == pytest.approx(AIBO_FOV_V, abs=1e-14)
    top, foot = landmark_rows(robots.AIBO_ERS7.camera(tilt=lo, height=H_AIBO), d, H_GOAL)
    assert foot == pytest.approx(n_rows, abs=1e-9) and 0 < top < n_rows
    top, foot = landmark_rows(robots.AIBO_ERS7.camera(tilt=hi, height=H_AIBO), d, H_GOAL)
    assert top == pytest.approx(0.0, abs=1e-9) and 0 < foot < n_rows
    for eps, inside in ((-1e-4, True), (1e-4, False)):
        t, f = landmark_rows(robots.AIBO_ERS7.camera(tilt=hi + eps, height=H_AIBO), d, H_GOAL)
        assert (t >= 0) == inside
        t, f = landmark_rows(robots.AIBO_ERS7.camera(tilt=lo - eps, height=H_AIBO), d, H_GOAL)
        assert (f <= n_rows) == inside
    plo, phi = E.visible_tilt_range_printed(d, H_AIBO, H_GOAL, AIBO_FOV_V)
    top, _ = landmark_rows(robots.AIBO_ERS7.camera(tilt=phi, height=H_AIBO), d, H_GOAL)
    assert top < -5.0                                    # the top is out of the image
    _, foot = landmark_rows(robots.AIBO_ERS7.camera(tilt=plo, height=H_AIBO), d, H_GOAL)
    assert foot < n_rows - 5.0                           # not yet at the border


@MEDIUM
@given(h=st.floats(50.0, 500.0), extra=st.floats(20.0, 800.0), fov=st.floats(20.0, 90.0),
       scale=st.floats(1.0, 10.0))
def test_visible_tilt_range_on_any_camera_eq_2_46_eq_2_47(h, extra, fov, scale):
    """eq-2-46, eq-2-47: for a camera whose vertical FOV is theta the derived bounds are where
    the landmark touches the borders; the width is theta - (gamma + delta) (2.47)."""
    H, theta = h + extra, fov * DEG
    d = E.landmark_fit_distance(h, H, theta) * scale
    lo, hi = E.visible_tilt_range(d, h, H, theta)
    assert hi - lo == pytest.approx(theta - E.landmark_angular_size(d, h, H), abs=1e-12)
    n_rows = 160
    _, foot = landmark_rows(generic_camera(theta, h, lo, height=n_rows), d, H)
    top, _ = landmark_rows(generic_camera(theta, h, hi, height=n_rows), d, H)
    assert foot == pytest.approx(n_rows, abs=1e-7)
    assert top == pytest.approx(0.0, abs=1e-7)


def test_landmark_fit_distance_eq_2_46_eq_2_47():
    """eq-2-46, eq-2-47: the closed form of the distance where the landmark just fits equals the
    brentq root of arctan(h/d) + arctan((H-h)/d) = theta; nearer, (2.46) is empty -> ValueError."""
    for h, H, theta in ((150.0, 350.0, AIBO_FOV_V), (460.0, 800.0, 34.5 * DEG),
                        (100.0, 2000.0, 120 * DEG)):
        root = optimize.brentq(lambda d: math.atan(h / d) + math.atan((H - h) / d) - theta,
                               1e-3, 1e6, xtol=1e-12)
        assert E.landmark_fit_distance(h, H, theta) == pytest.approx(root, rel=1e-10)
    d_min = E.landmark_fit_distance(H_AIBO, H_GOAL, AIBO_FOV_V)
    assert 431.0 < d_min < 433.0
    lo, hi = E.visible_tilt_range(d_min, H_AIBO, H_GOAL, AIBO_FOV_V)
    assert hi - lo == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match=r"d must be >= 431\.8"):
        E.visible_tilt_range([1000.0, 400.0], H_AIBO, H_GOAL, AIBO_FOV_V)
    with pytest.raises(ValueError, match="d must be >="):
        E.visible_tilt_range_printed(400.0, H_AIBO, H_GOAL, AIBO_FOV_V)
    with pytest.raises(ValueError, match="fov_v"):
        E.visible_tilt_range(1000.0, H_AIBO, H_GOAL, math.pi)
    with pytest.raises(ValueError, match="H must be > h"):
        E.landmark_fit_distance(350.0, 350.0, AIBO_FOV_V)


# =========================================================================== (2.47)


@CHEAP
@given(beta=small_tilts, d=distances, h=cam_heights, H=st.floats(10.0, 1200.0))
def test_angular_size_is_gamma_plus_delta_for_any_tilt_eq_2_47(beta, d, h, H):
    """eq-2-47: gamma + delta of (2.43)/(2.44) does not depend on the tilt."""
    assume(in_front(beta, d, h, H, margin=1e-6))
    g, dl = ref.landmark_angles_from_tilt(beta, d, h, H)
    assert g + dl == pytest.approx(E.landmark_angular_size(d, h, H), abs=1e-13)


@MEDIUM
@given(beta=small_tilts, d=distances, h=cam_heights, extra=st.floats(10.0, 800.0))
def test_angular_size_is_the_angle_between_the_rays_eq_2_47(beta, d, h, extra):
    """eq-2-47: the angle between the viewing rays of the projected top and foot (Camera)."""
    H = h + extra
    assume(in_front(beta, d, h, H))
    cam = robots.NAO_V3.camera(tilt=beta, height=h)
    rays = cam.pixel_ray(cam.project(np.array([[d, 0.0, H], [d, 0.0, 0.0]])))
    angle = math.acos(float(np.clip(rays[0] @ rays[1], -1.0, 1.0)))
    assert E.landmark_angular_size(d, h, H) == pytest.approx(angle, abs=1e-7)


# =========================================================================== fig. 2.12 right


@pytest.fixture(scope="module")
def fig_2_12_right():
    d_min = E.landmark_fit_distance(H_AIBO, H_GOAL, AIBO_FOV_V)
    d = np.concatenate([[d_min], np.linspace(440.0, 6000.0, 557)])
    return E.max_intercept_deviation(d, H_AIBO, H_GOAL, AIBO_FOV_V)


def brute_force_max(d: float, samples: int = 801) -> tuple[float, float]:
    """Largest pixel-Strahlensatz error over the derived range, by Camera on a dense grid."""
    lo = math.atan(H_AIBO / d) - AIBO_FOV_V / 2
    hi = AIBO_FOV_V / 2 - math.atan((H_GOAL - H_AIBO) / d)
    best, where = -1.0, lo
    for b in np.linspace(lo, hi, samples):
        cam = robots.AIBO_ERS7.camera(tilt=float(b), height=H_AIBO)
        e = abs(b - strahlensatz_tilt_from_pixels(cam, d, H_GOAL))
        if e > best:
            best, where = e, float(b)
    return best, where


@pytest.mark.parametrize("d", [440.0, 565.0, 1000.0, 3000.0])
def test_max_deviation_matches_brute_force_fig_2_12_eq_2_45_eq_2_46(d):
    """fig-2-12 (right), eq-2-45, eq-2-46: the maximum over the derived range equals a dense
    brute-force search on Camera pixels, and lies at the lower end of the range."""
    res = E.max_intercept_deviation(d, H_AIBO, H_GOAL, AIBO_FOV_V)
    best, where = brute_force_max(d)
    assert float(res.maximum) == pytest.approx(best, abs=1e-11)
    assert float(res.tilt_at_max) == pytest.approx(where, abs=1e-12)
    assert bool(res.at_end) and bool(res.at_lower_end)
    assert float(res.tilt_at_max) == pytest.approx(math.atan(H_AIBO / d) - AIBO_FOV_V / 2,
                                                   abs=1e-15)


def test_max_deviation_curve_shape_fig_2_12(fig_2_12_right):
    """fig-2-12 (right), eq-2-45..eq-2-47: the maximum rises from the distance where the goal
    first fits, peaks and then falls ('ab einer bestimmten Entfernung sinkt der Fehler'); it is
    always attained at an end of the visible range (the thesis' 'stets'). Contrary to the
    thesis it exceeds 0.5 deg for some distances with the correctly derived range."""
    res = fig_2_12_right
    m = res.maximum_deg()
    assert np.all(res.at_end)
    peak = int(np.argmax(m))
    assert 0 < peak < len(m) - 1
    assert np.all(np.diff(m[peak:]) < 0)                  # falls beyond the peak
    assert np.all(np.diff(m[: peak + 1]) > 0)             # rises before it
    assert m.max() > 0.5                                  # the thesis' bound fails here
    over = res.d[m > 0.5]
    assert over.min() > 431.9 and over.max() < 1000.0    # ... on an interval below 1 m
    assert m[res.d >= 1000.0].max() < 0.5                 # from 1 m on the bound holds
    # independent check of the exceedance: at 600 mm, the foot on the lower border
    best, _ = brute_force_max(600.0, samples=3)
    assert math.degrees(best) > 0.5


def test_max_deviation_with_the_printed_range_fig_2_12():
    """fig-2-12, eq-2-46: read as printed (symmetric about 0) the range gives a curve whose
    maximum stays at 0.5 deg (to plotting accuracy) -- apparently what the thesis plotted; with
    the printed (2.42) the maximum is tens of degrees."""
    d_min = E.landmark_fit_distance(H_AIBO, H_GOAL, AIBO_FOV_V)
    d = np.linspace(d_min, 6000.0, 400)
    printed = E.max_intercept_deviation(d, H_AIBO, H_GOAL, AIBO_FOV_V, tilt_range="printed")
    derived = E.max_intercept_deviation(d, H_AIBO, H_GOAL, AIBO_FOV_V)
    assert printed.maximum_deg().max() < 0.51
    assert np.all(printed.maximum <= derived.maximum + 1e-15)
    assert np.all(printed.at_end)
    wrong = E.max_intercept_deviation(1000.0, H_AIBO, H_GOAL, AIBO_FOV_V, formula="printed")
    assert float(wrong.maximum) > 10 * DEG


def test_max_deviation_validation_fig_2_12():
    """fig-2-12: bad samples, options and distances raise ValueError."""
    with pytest.raises(ValueError, match="samples"):
        E.max_intercept_deviation(1000.0, H_AIBO, H_GOAL, AIBO_FOV_V, samples=2)
    with pytest.raises(ValueError, match="tilt_range"):
        E.max_intercept_deviation(1000.0, H_AIBO, H_GOAL, AIBO_FOV_V, tilt_range="thesis")
    with pytest.raises(ValueError, match="formula"):
        E.max_intercept_deviation(1000.0, H_AIBO, H_GOAL, AIBO_FOV_V, formula="x")
    with pytest.raises(ValueError, match="d must be >="):
        E.max_intercept_deviation([300.0, 1000.0], H_AIBO, H_GOAL, AIBO_FOV_V)


# =========================================================================== (2.48)-(2.52)

F_CHIP = 3.5          # mm, fig. 2.13
PIXEL = 3.5 / 200.0   # mm per pixel of a synthetic chip with f = 200 px


def rolled_chip_point(x: float, y: float, roll: float, tilt: float = 0.3) -> tuple[float, float]:
    """Where a rolled camera images the point seen at (x, y) mm (right, up) by the unrolled one."""
    k = CameraIntrinsics(400, 400, 200.0, 200.0, 200.0, 200.0)
    level = Camera(k, CameraPose(height=300.0, tilt=tilt))
    rolled = Camera(k, CameraPose(height=300.0, tilt=tilt, roll=roll))
    direction_cam = np.array([F_CHIP, -x, y])            # camera frame: x forward, y left, z up
    point = level.pose.omega + 500.0 * (level.rotation @ direction_cam)
    u, v = rolled.project(point)
    return (u - k.cx) * PIXEL, (k.cy - v) * PIXEL


@MEDIUM
@given(x=st.floats(-1.3, 1.3), y=st.floats(-1.0, 1.0), roll=st.floats(-0.6, 0.6))
def test_measured_height_matches_a_rolled_camera_eq_2_48_eq_2_49_eq_2_50(x, y, roll):
    """eq-2-48, eq-2-49, eq-2-50: a point at p = (x, y) of the unrolled image is seen by the
    camera rolled by theta (= CameraPose.roll) at (cos t x - sin t y, sin t x + cos t y)."""
    xt, yt = rolled_chip_point(x, y, roll)
    assert ref.measured_image_height(x, y, roll) == pytest.approx(yt, abs=1e-9)
    assert math.cos(roll) * x - math.sin(roll) * y == pytest.approx(xt, abs=1e-9)
    # vectorised: arrays broadcast, each entry as the scalar call
    xs = np.array([x, 0.5 * x, -x])
    np.testing.assert_allclose(ref.measured_image_height(xs, y, roll),
                               [ref.measured_image_height(float(a), y, roll) for a in xs],
                               rtol=0, atol=1e-15)


def test_roll_error_thesis_corner_fig_2_13_eq_2_51():
    """fig-2-13, eq-2-51: y = 1 mm, f = 3.5 mm, roll 10 deg, x = 1.3 mm: the tilt error is
    arctan(y~/f) - arctan(y/f) with y~ read off a rolled camera -- about 3.1 deg, not negligible."""
    _, yt = rolled_chip_point(1.3, 1.0, 10 * DEG)
    expected = math.atan(yt / F_CHIP) - math.atan(1.0 / F_CHIP)
    err = E.roll_tilt_error(1.3, 10 * DEG)
    assert isinstance(err, float)
    assert err == pytest.approx(abs(expected), abs=1e-9)
    assert 3.0 < math.degrees(err) < 3.3


@CHEAP
@given(x=st.floats(-1.3, 1.3), roll=st.floats(-0.5, 0.5), alpha=st.floats(0.005, 0.1),
       h=st.floats(100.0, 600.0), rho=st.floats(20.0, 80.0))
def test_roll_error_is_the_tilt_difference_for_any_ball_eq_2_51_eq_2_52(x, roll, alpha, h, rho):
    """eq-2-51, eq-2-52 (corrected): (2.52) is linear in gamma, so |beta~ - beta| does not depend
    on the ball (alpha, h, rho): it is the difference of reference.tilt_from_ball_ignoring_roll."""
    assume(abs((h - rho) / rho * math.sin(alpha)) < 1.0)
    rolled = ref.tilt_from_ball_ignoring_roll(alpha, x, 1.0, roll, F_CHIP, h, rho)
    level = ref.tilt_from_ball_ignoring_roll(alpha, x, 1.0, 0.0, F_CHIP, h, rho)
    assert E.roll_tilt_error(x, roll) == pytest.approx(abs(rolled - level), abs=1e-12)


def test_roll_error_properties_fig_2_13_eq_2_50():
    """fig-2-13, eq-2-50: zero at roll 0; zero where y~ = y, at x = y tan(theta/2); growing with
    |x - y tan(theta/2)|; (x, theta) ~ (-x, -theta); the sign of the roll matters for x != 0."""
    xs = np.linspace(-1.3, 1.3, 261)
    rolls = np.radians(np.linspace(-10.0, 10.0, 41))
    grid = E.roll_tilt_error(xs[None, :], rolls[:, None])
    assert grid.shape == (41, 261)
    np.testing.assert_allclose(grid[20], 0.0, atol=1e-16)                 # roll 0
    np.testing.assert_allclose(grid, grid[::-1, ::-1], atol=1e-15)        # (x, t) ~ (-x, -t)
    t = 10 * DEG
    x_star = math.tan(t / 2)
    assert E.roll_tilt_error(x_star, t) == pytest.approx(0.0, abs=1e-15)
    right = E.roll_tilt_error(np.linspace(x_star, 1.3, 50), t)
    left = E.roll_tilt_error(np.linspace(x_star, -1.3, 50), t)
    assert np.all(np.diff(right) > 0) and np.all(np.diff(left) > 0)
    assert E.roll_tilt_error(1.0, t) != pytest.approx(E.roll_tilt_error(1.0, -t), rel=0.1)
    assert E.roll_tilt_error(0.0, t) == pytest.approx(E.roll_tilt_error(0.0, -t), abs=1e-16)
    # near roll 0 the error is small (the thesis' conclusion): below 0.35 deg for |roll| <= 1 deg
    small = E.roll_tilt_error(xs[None, :], np.radians([[-1.0], [1.0]]))
    assert math.degrees(small.max()) < 0.35


def test_printed_2_52_gives_a_wrong_tilt_on_a_synthetic_ball_eq_2_52():
    """eq-2-52 as printed, beta = arccos(.) + arctan(y~/f), vs the corrected (2.18): an Aibo
    tilted by 20 deg sees a ball (rho = 45 mm) 1 m ahead; alpha = arcsin(rho/q), gamma from the
    projected centre. The corrected form returns 20 deg, the printed one does not."""
    beta, rho, d = 20 * DEG, 45.0, 1000.0
    cam = robots.AIBO_ERS7.camera(tilt=beta, height=H_AIBO)
    k = cam.intrinsics
    centre = np.array([d, 0.0, rho])
    q = float(np.linalg.norm(centre - cam.pose.omega))
    alpha = math.asin(rho / q)
    u, v = cam.project(centre)
    y_f = (k.cy - v) / k.fy                    # y/f in focal units; x = 0 on the central column
    gamma = math.atan(y_f)
    assert gamma == pytest.approx(beta - math.atan((H_AIBO - rho) / d), abs=1e-12)
    assert ref.tilt_from_ball(alpha, gamma, H_AIBO, rho) == pytest.approx(beta, abs=1e-12)
    corrected = ref.tilt_from_ball_ignoring_roll(alpha, 0.0, y_f, 0.0, 1.0, H_AIBO, rho)
    printed = ref.tilt_from_ball_ignoring_roll_printed(alpha, 0.0, y_f, 0.0, 1.0, H_AIBO, rho)
    assert corrected == pytest.approx(beta, abs=1e-12)
    assert abs(printed - beta) > 40 * DEG
    # the printed form is pi/2 off, with the arccos term's sign flipped
    c = (H_AIBO - rho) / rho * math.sin(alpha)
    assert printed - corrected == pytest.approx(2 * math.acos(c) - math.pi / 2, abs=1e-12)


def test_roll_error_validation_eq_2_50_eq_2_51():
    """eq-2-50, eq-2-51: f <= 0, roll beyond pi and NaN raise ValueError."""
    with pytest.raises(ValueError, match="f must be > 0"):
        E.roll_tilt_error(1.0, 0.1, f=0.0)
    with pytest.raises(ValueError, match="roll"):
        E.roll_tilt_error(1.0, 4.0)
    with pytest.raises(ValueError, match="x"):
        ref.measured_image_height(float("nan"), 1.0, 0.1)


# =========================================================================== pixel sensitivity


def test_sensitivity_ball_radius_closed_form_eq_2_17_eq_2_18():
    """Ball method (eq-2-17, eq-2-18), Aibo at 1 m: with the ball centred (gamma = 0) its
    outline crosses the central column at cy -+ fy tan(alpha); one more pixel of radius gives
    alpha' = arctan(tan(alpha) + 1/fy) and beta' = pi/2 - arccos((h-rho)/rho sin alpha')."""
    h, rho, d = H_AIBO, 45.0, 1000.0
    rows = {r.measurement: r for r in E.pixel_sensitivity("ball", "aibo", d)}
    fy = robots.AIBO_ERS7.intrinsics().fy
    beta = math.atan((h - rho) / d)
    alpha = math.asin(rho / math.hypot(d, h - rho))
    for sign, field in ((1, "dtilt_deg"), (-1, "dtilt_deg_minus")):
        a2 = math.atan(math.tan(alpha) + sign / fy)
        b2 = math.pi / 2 - math.acos((h - rho) / rho * math.sin(a2))
        assert getattr(rows["radius"], field) == pytest.approx(math.degrees(b2 - beta), abs=1e-9)
    r = rows["radius"]
    assert r.tilt_deg == pytest.approx(math.degrees(beta), abs=1e-12)
    assert r.estimate_deg == pytest.approx(r.tilt_deg, abs=1e-9)
    # distance of the ball's contact point with the changed tilt: h / tan(beta' + depression - beta)
    b2 = beta + math.radians(r.dtilt_deg)
    d2 = h / math.tan(math.atan(h / d) + (b2 - beta))
    assert r.ddist_mm == pytest.approx(d2 - d, abs=1e-6)
    # a centre row error of 1 px moves the tilt by about one pixel's angle, 1/fy rad
    assert rows["centre row"].dtilt_deg == pytest.approx(-math.degrees(1 / fy), rel=2e-3)


@pytest.mark.parametrize("robot, d", [("aibo", 1000.0), ("aibo", 2000.0), ("nao", 2000.0)])
def test_sensitivity_intercept_matches_pixel_strahlensatz_eq_2_32(robot, d):
    """eq-2-32 (corrected), eq-2-28, eq-2-29: the intercept method's tilt changes equal those
    of (2.28)/(2.29) applied to the perturbed pixel rows directly."""
    spec = robots.get_robot(robot)
    H = E.LANDMARK_HEIGHT[robot]
    rows = {r.measurement: r for r in E.pixel_sensitivity("intercept", robot, d)}
    cam = spec.camera(tilt=math.radians(rows["top row"].tilt_deg))
    top, foot = landmark_rows(cam, d, H)
    base = strahlensatz_tilt_from_pixels(cam, d, H)
    assert rows["top row"].estimate_deg == pytest.approx(math.degrees(base), abs=1e-9)
    for name, new in (("top row", (top + 1, foot)), ("foot row", (top, foot + 1))):
        changed = strahlensatz_tilt_from_pixels(cam, d, H, rows=new)
        assert rows[name].dtilt_deg == pytest.approx(math.degrees(changed - base), abs=1e-9)


@pytest.mark.parametrize("robot, d", [("aibo", 1000.0), ("nao", 2000.0)])
def test_sensitivity_implicit_and_corner_exact_without_noise_eq_2_35_eq_2_27(robot, d):
    """eq-2-35, eq-2-27: from exact pixels the implicit and the corner method return the true
    tilt; a 1 px error moves it by an amount of the order of one pixel's angle (or more), with
    opposite signs for +1 and -1 px."""
    fy = robots.get_robot(robot).intrinsics().fy
    for method in ("implicit", "corner"):
        for r in E.pixel_sensitivity(method, robot, d):
            assert r.estimate_deg == pytest.approx(r.tilt_deg, abs=1e-8)
            assert r.dtilt_deg * r.dtilt_deg_minus < 0
            assert r.ddist_mm * r.ddist_mm_minus < 0
            assert 0.05 / fy < math.radians(abs(r.dtilt_deg)) < 20.0 / fy


def test_sensitivity_implicit_top_row_closed_form_eq_2_33_eq_2_34():
    """eq-2-33, eq-2-34: the implicit method is exact geometry: with the top row 1 px lower the
    tilt solves tan(gamma' - beta) = (H-h)/h tan(beta + delta) -- checked with brentq here."""
    r = {x.measurement: x for x in E.pixel_sensitivity("implicit", "aibo", 1000.0)}["top row"]
    cam = robots.AIBO_ERS7.camera(tilt=math.radians(r.tilt_deg))
    k = cam.intrinsics
    top, foot = landmark_rows(cam, 1000.0, H_GOAL)
    g2, dl = math.atan((k.cy - top - 1) / k.fy), math.atan((foot - k.cy) / k.fy)
    kk = (H_GOAL - H_AIBO) / H_AIBO
    b2 = optimize.brentq(lambda b: math.tan(g2 - b) - kk * math.tan(b + dl), -0.5, 0.5,
                         xtol=1e-15)
    assert r.dtilt_deg == pytest.approx(math.degrees(b2) - r.tilt_deg, abs=1e-9)


def test_sensitivity_table_marks_infeasible_entries():
    """Book table: the Nao's 800 mm post at 1 m spans arctan(0.46) + arctan(0.34) = 43.5 deg >
    34.5 deg and cannot be used (no NaN: feasible False, None values, a note); all else runs."""
    table = E.sensitivity_table()
    assert len(table) == 2 * 2 * 4 * 2
    bad = [r for r in table if not r["feasible"]]
    assert {(r["robot"], r["method"], r["d"]) for r in bad} == {
        ("nao", "intercept", 1000.0), ("nao", "implicit", 1000.0)}
    assert math.degrees(math.atan(0.46) + math.atan(0.34)) > 34.5
    for r in bad:
        assert r["dtilt_deg"] is None and "does not fit" in r["note"]
    for r in table:
        if r["feasible"]:
            assert all(math.isfinite(r[k]) for k in ("dtilt_deg", "dtilt_deg_minus",
                                                     "ddist_mm", "ddist_mm_minus"))
    with pytest.raises(E.NotInViewError, match="does not fit"):
        E.pixel_sensitivity("intercept", "nao", 1000.0)


def test_sensitivity_validation():
    """Bad method, distance, pixel size, robot and an object out of view raise ValueError."""
    with pytest.raises(ValueError, match="method"):
        E.pixel_sensitivity("horizon", "aibo", 1000.0)
    with pytest.raises(ValueError, match="d must be > 0"):
        E.pixel_sensitivity("ball", "aibo", -1.0)
    with pytest.raises(ValueError, match="px must be > 0"):
        E.pixel_sensitivity("ball", "aibo", 1000.0, px=0.0)
    with pytest.raises(ValueError, match="key"):
        E.pixel_sensitivity("ball", "pepper", 1000.0)
    with pytest.raises(ValueError, match="A-series"):
        E.pixel_sensitivity("ball", "a-series", 1000.0, h=300.0, size=45.0)   # no FOV, B.3
    with pytest.raises(E.NotInViewError, match="not completely"):
        E.pixel_sensitivity("ball", "aibo", 1000.0, tilt=0.6)          # ball above the image
    with pytest.raises(ValueError, match="H must be > h"):
        E.pixel_sensitivity("intercept", "aibo", 1000.0, size=100.0)


def test_literal_reading_of_eq_2_46_has_the_derived_centre_and_width_theta():
    """eq-2-46 read literally, (-θ - γ + δ)/2 <= β* <= (θ - γ + δ)/2 with the level camera's
    γ = atan((H-h)/d), δ = atan(h/d): the centre of the derived range, but the width θ --
    so its ends put part of the landmark out of view (checked with the camera model)."""
    for d in (700.0, 1000.0, 2500.0):
        lo, hi = E.visible_tilt_range_literal(d, H_AIBO, H_GOAL, AIBO_FOV_V)
        dlo, dhi = E.visible_tilt_range(d, H_AIBO, H_GOAL, AIBO_FOV_V)
        gamma, delta = math.atan((H_GOAL - H_AIBO) / d), math.atan(H_AIBO / d)
        assert hi - lo == pytest.approx(AIBO_FOV_V, abs=1e-12)
        assert (lo + hi) / 2 == pytest.approx((dlo + dhi) / 2, abs=1e-12)
        assert (lo + hi) / 2 == pytest.approx((delta - gamma) / 2, abs=1e-12)
        cam = robots.AIBO_ERS7.camera(tilt=hi, height=H_AIBO)
        assert cam.project(np.array([d, 0.0, H_GOAL]))[1] < 0       # the top is cut off


def test_literal_reading_of_eq_2_46_at_the_tilt_itself_is_self_consistent():
    """eq-2-46 read literally with γ, δ of (2.43)/(2.44) at β* itself: at both ends the printed
    inequality holds with equality, the centre is half the derived range's, the width θ/2."""
    for d in (700.0, 1000.0, 2500.0):
        lo, hi = E.visible_tilt_range_literal_at_tilt(d, H_AIBO, H_GOAL, AIBO_FOV_V)
        dlo, dhi = E.visible_tilt_range(d, H_AIBO, H_GOAL, AIBO_FOV_V)
        assert hi - lo == pytest.approx(AIBO_FOV_V / 2, abs=1e-12)
        assert (lo + hi) / 2 == pytest.approx((dlo + dhi) / 4, abs=1e-12)
        for b, sign in ((lo, -1.0), (hi, 1.0)):
            gamma, delta = ref.landmark_angles_from_tilt(b, d, H_AIBO, H_GOAL)
            assert b == pytest.approx((sign * AIBO_FOV_V - gamma + delta) / 2, abs=1e-12)


def test_readings_of_eq_2_46_give_the_issue_numbers():
    """eq-2-46, fig-2-12: the literal reading's largest deviation is about 4.04° (γ, δ at
    β* = 0) or 1.98° (at β* itself), the symmetric reading's 0.501° (a hair above the thesis'
    0.5°), the derived range's 0.67°."""
    d = np.linspace(E.landmark_fit_distance(H_AIBO, H_GOAL, AIBO_FOV_V), 6000.0, 561)
    peak = {r: float(np.degrees(E.max_intercept_deviation(d, H_AIBO, H_GOAL, AIBO_FOV_V,
                                                          tilt_range=r).maximum.max()))
            for r in ("literal", "literal_at_tilt", "printed", "derived")}
    assert peak["literal"] == pytest.approx(4.04, abs=0.01)
    assert peak["literal_at_tilt"] == pytest.approx(1.98, abs=0.01)
    assert 0.5 < peak["printed"] < 0.502
    assert peak["derived"] == pytest.approx(0.67, abs=0.01)
