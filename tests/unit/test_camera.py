"""Tests of worldmodel.vision.camera: the pinhole camera of thesis §2.1, eq. (2.1)-(2.14).

Independent references: plain trigonometry, scipy's Rotation and OpenCV's cv2.projectPoints.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from worldmodel.vision.camera import (
    BehindCameraError, Camera, CameraIntrinsics, CameraPose, HorizonError, ground_intersection, horizon_plane, pinhole_project, pixel_to_camera, pixel_to_camera_printed,
)
from worldmodel.core.geometry import rotation_xyz

from ._refs import (
    CHEAP, MEDIUM,
    assert_rotation, cameras, cv_camera_z, cv_project, heights, intrinsics, pans, rolls, tilts,
)


pos = st.floats(0.01, 1e4)
anything = st.floats(-1e4, 1e4)


# =========================================================================== (2.1) pinhole projection


def test_pinhole_project_values_eq_2_1():
    """eq-2-1: p_I = f/x (x, y, z), by hand: f = 4, p = (2, 1, -0.5) -> (4, 2, -1)."""
    np.testing.assert_allclose(pinhole_project([2.0, 1.0, -0.5], 4.0), [4.0, 2.0, -1.0])
    np.testing.assert_allclose(pinhole_project([[2.0, 1.0, -0.5], [8.0, 4.0, 2.0]], 4.0),
                               [[4.0, 2.0, -1.0], [4.0, 2.0, 1.0]])


@CHEAP
@given(x=pos, y=anything, z=anything, f=st.floats(0.1, 100.0))
def test_pinhole_project_on_image_plane_and_on_ray_eq_2_1(x, y, z, f):
    """eq-2-1: the image lies on the plane x = f and on the ray from the centre through p."""
    p = np.array([x, y, z])
    img = pinhole_project(p, f)
    assert img[0] == pytest.approx(f, rel=1e-15)
    np.testing.assert_allclose(np.cross(img, p), 0.0, atol=1e-9 * np.linalg.norm(p) * f)
    assert np.dot(img, p) > 0
    # scaling the point along its ray does not move its image
    np.testing.assert_allclose(pinhole_project(3.0 * p, f), img, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("point", [[0.0, 1.0, 1.0], [-1.0, 0.0, 0.0],
                                   [[1.0, 0.0, 0.0], [-2.0, 1.0, 1.0]]])
def test_pinhole_project_behind_camera_eq_2_1(point):
    """eq-2-1: points with x <= 0 have no image: BehindCameraError (a ValueError)."""
    with pytest.raises(BehindCameraError, match="point_camera"):
        pinhole_project(point, 1.0)
    assert issubclass(BehindCameraError, ValueError)


def test_camera_project_behind_camera_eq_2_1_eq_2_8(level_camera):
    """eq-2-1, eq-2-8: Camera.project refuses a robot-frame point behind the camera."""
    with pytest.raises(BehindCameraError):
        level_camera.project([-100.0, 0.0, 400.0])
    with pytest.raises(BehindCameraError):
        level_camera.project([[1000.0, 0.0, 0.0], [0.0, 50.0, 400.0]])


# =========================================================================== the camera's rotation


@CHEAP
@given(tilt=st.floats(-1.5, 1.5), roll=st.floats(-math.pi, math.pi),
       pan=st.floats(-math.pi, math.pi))
def test_pose_rotation_is_thesis_R_of_minus_roll_tilt_minus_pan_eq_2_3(tilt, roll, pan):
    """eq-2-3: robot->camera = R(-roll, tilt, -pan) = Rx Ry Rz, the transpose of camera->robot."""
    pose = CameraPose(height=300.0, tilt=tilt, roll=roll, pan=pan)
    r_c2r = pose.rotation_camera_to_robot()
    r_r2c = pose.rotation_robot_to_camera()
    assert_rotation(r_c2r)
    np.testing.assert_allclose(r_r2c, rotation_xyz(-roll, tilt, -pan), atol=1e-15)
    np.testing.assert_allclose(r_r2c, r_c2r.T, atol=1e-14)
    # independent: intrinsic z-y-x Euler angles (pan, tilt, roll) in scipy
    np.testing.assert_allclose(r_c2r, Rotation.from_euler("ZYX", [pan, tilt, roll]).as_matrix(),
                               atol=1e-12)


@CHEAP
@given(tilt=st.floats(-1.5, 1.5), roll=st.floats(-math.pi, math.pi),
       pan=st.floats(-math.pi, math.pi))
def test_optical_axis_direction_eq_2_3_eq_2_11(tilt, roll, pan):
    """eq-2-3, eq-2-11: the optical axis R e_x = (cos t cos p, cos t sin p, -sin t).

    So a positive tilt points the axis down, a positive pan to the left, and roll leaves it alone.
    """
    cam_r = CameraPose(height=300.0, tilt=tilt, roll=roll, pan=pan).rotation_camera_to_robot()
    axis = cam_r @ np.array([1.0, 0.0, 0.0])
    expected = [math.cos(tilt) * math.cos(pan), math.cos(tilt) * math.sin(pan), -math.sin(tilt)]
    np.testing.assert_allclose(axis, expected, atol=1e-14)
    if tilt > 1e-9:
        assert axis[2] < 0


def test_positive_tilt_looks_down_positive_pan_looks_left_eq_2_3():
    """eq-2-3: sign conventions on plain examples."""
    down = CameraPose(height=300.0, tilt=0.3).rotation_camera_to_robot() @ [1.0, 0.0, 0.0]
    assert down[2] < 0 and down[0] > 0
    left = CameraPose(height=300.0, pan=0.3).rotation_camera_to_robot() @ [1.0, 0.0, 0.0]
    assert left[1] > 0 and left[2] == pytest.approx(0.0, abs=1e-15)


# =========================================================================== (2.7)-(2.11) frames


@CHEAP
@given(cam=cameras(), p=st.tuples(anything, anything, anything).map(np.array))
def test_to_camera_to_robot_and_transform_agree_eq_2_8_eq_2_9_eq_2_11(cam, p):
    """eq-2-8, eq-2-9, eq-2-11: to_camera = M x, to_robot = R p~ + omega, and they are inverse."""
    r, w = cam.rotation, cam.pose.omega
    np.testing.assert_allclose(cam.to_robot(p), r @ p + w, atol=1e-9)
    np.testing.assert_allclose(cam.to_camera(cam.to_robot(p)), p, atol=1e-8)
    np.testing.assert_allclose(cam.to_camera(p), (cam.transform() @ np.append(p, 1.0))[:3],
                               atol=1e-8)
    np.testing.assert_allclose(cam.to_camera(w), 0.0, atol=1e-9)
    np.testing.assert_allclose(w, [cam.pose.x, cam.pose.y, cam.pose.height])


# =========================================================================== (2.10) pixels -> camera


def test_pixel_to_camera_values_eq_2_10():
    """eq-2-10: (f, (cx - x) dx, (cy - y) dy) by hand; the printed form flips the middle sign."""
    args = dict(f=2.0, cx=160.0, cy=120.0, dx=0.01, dy=0.02)
    np.testing.assert_allclose(pixel_to_camera(100.0, 50.0, **args), [2.0, 0.6, 1.4])
    np.testing.assert_allclose(pixel_to_camera_printed(100.0, 50.0, **args), [2.0, -0.6, 1.4])
    stacked = pixel_to_camera([100.0, 160.0], [50.0, 120.0], **args)
    np.testing.assert_allclose(stacked, [[2.0, 0.6, 1.4], [2.0, 0.0, 0.0]])


@CHEAP
@given(k=intrinsics(), d=st.floats(100.0, 5000.0), y=st.floats(1.0, 3000.0),
       z=st.floats(-1000.0, 1000.0))
def test_point_left_of_camera_printed_formula_mirrors_it_eq_2_10(k, d, y, z):
    """eq-2-10: a point to the LEFT (y > 0) of an unrotated camera images at u < cx.

    Back-projecting its pixel with the corrected (2.10) gives a ray with y > 0; the printed
    (x - cx) dx gives y < 0, i.e. the printed formula mirrors the image left-right.
    """
    cam = Camera(k, CameraPose(height=500.0))
    point = np.array([d, y, 500.0 + z])
    u, v = cam.project(point)
    assert u < k.cx
    args = dict(f=1.0, cx=k.cx, cy=k.cy, dx=1.0 / k.fx, dy=1.0 / k.fy)
    good = pixel_to_camera(u, v, **args)
    bad = pixel_to_camera_printed(u, v, **args)
    assert good[1] > 0
    assert bad[1] < 0
    # the corrected ray points at the point; the printed one at its mirror image
    np.testing.assert_allclose(good * d, point - cam.pose.omega, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(bad * d, (point - cam.pose.omega) * [1, -1, 1], rtol=1e-9,
                               atol=1e-6)


@CHEAP
@given(cam=cameras(), u=st.floats(-500.0, 1500.0), v=st.floats(-500.0, 1500.0),
       s=st.floats(1.0, 1e4))
def test_pixel_to_camera_inverts_project_eq_2_10_eq_2_11(cam, u, v, s):
    """eq-2-10, eq-2-11: any point on the pixel's ray, R (s p~) + omega, projects to the pixel."""
    p_tilde = cam.pixel_to_camera([u, v])
    assert p_tilde[0] == 1.0
    np.testing.assert_allclose(cam.project(cam.to_robot(s * p_tilde)), [u, v], atol=1e-7)


# =========================================================================== (2.12)-(2.14) ground


@CHEAP
@given(tilt=tilts, roll=rolls, pan=pans, h=heights, s=st.floats(0.01, 100.0),
       p=st.tuples(st.floats(0.1, 10.0), st.floats(-10.0, 10.0), st.floats(-10.0, 10.0)))
def test_ground_intersection_matches_2_12_to_2_14(tilt, roll, pan, h, s, p):
    """eq-2-12, eq-2-13, eq-2-14: omega + t R p~ with t = -omega_z / (P_z - omega_z)."""
    r = CameraPose(height=h, tilt=tilt, roll=roll, pan=pan).rotation_camera_to_robot()
    w = np.array([12.0, -7.0, h])
    p = np.array(p)
    big_p = r @ p + w                                      # (2.11)
    assume(big_p[2] - w[2] < -1e-3 * np.linalg.norm(p))    # below the horizon
    t = -w[2] / (big_p[2] - w[2])                          # (2.13)
    expected = w + t * (big_p - w)                         # (2.12)/(2.14)
    got = ground_intersection(w, r, p)
    assert got[2] == 0.0
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-6)
    # (2.14) with (f, x, y): the ground point does not depend on the scale of p~
    np.testing.assert_allclose(ground_intersection(w, r, s * p), got, rtol=1e-9, atol=1e-6)


def test_principal_point_of_tilted_camera_hits_ground_at_h_over_tan_tilt_eq_2_14(
        plain_intrinsics):
    """eq-2-14: the optical axis of a camera at height h tilted by t meets the ground at h/tan t."""
    h, t, pan = 450.0, 0.4, 0.7
    cam = Camera(plain_intrinsics, CameraPose(height=h, tilt=t, pan=pan, roll=0.2))
    d = h / math.tan(t)
    g = cam.ground_point([plain_intrinsics.cx, plain_intrinsics.cy])
    np.testing.assert_allclose(g, [d * math.cos(pan), d * math.sin(pan), 0.0], rtol=1e-12)


@st.composite
def ground_scenes(draw):
    """A random camera and a ground point in front of it (random height, tilt, roll, pan)."""
    cam = draw(cameras())
    dist = draw(st.floats(50.0, 10000.0))
    bearing = cam.pose.pan + draw(st.floats(-1.2, 1.2))
    w = cam.pose.omega
    point = np.array([w[0] + dist * math.cos(bearing), w[1] + dist * math.sin(bearing), 0.0])
    ray = point - w
    # in front of the camera, not grazing the image plane (independent: OpenCV depth)
    assume(cv_camera_z(cam, point)[0] > 0.05 * np.linalg.norm(ray))
    return cam, point


@MEDIUM
@given(scene=ground_scenes())
def test_ground_point_round_trip_eq_2_11_eq_2_12_eq_2_13_eq_2_14(scene):
    """eq-2-11, eq-2-12, eq-2-13, eq-2-14: project a ground point, back-project, recover it."""
    cam, point = scene
    pixel = cam.project(point)
    assert cam.is_below_horizon(pixel)
    back = cam.ground_point(pixel)
    assert back[2] == 0.0
    dist = np.linalg.norm(point - cam.pose.omega)
    np.testing.assert_allclose(back, point, rtol=0, atol=1e-8 * dist)
    # pixel_ray is the unit vector along point - omega
    ray = cam.pixel_ray(pixel)
    assert np.linalg.norm(ray) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(ray, (point - cam.pose.omega) / dist, atol=1e-9)
    np.testing.assert_allclose(np.cross(ray, point - cam.pose.omega), 0.0, atol=1e-9 * dist)


def test_ground_point_stack_eq_2_14(tilted_camera):
    """eq-2-14: a stack of ground points comes back in order, with shape (N, 3)."""
    w = tilted_camera.pose.omega
    pts = np.array([[w[0] + 800.0, w[1] - 400.0, 0.0], [w[0] + 1500.0, w[1] - 600.0, 0.0],
                    [w[0] + 600.0, w[1] - 100.0, 0.0]])
    back = tilted_camera.ground_point(tilted_camera.project(pts))
    assert back.shape == (3, 3)
    np.testing.assert_allclose(back, pts, atol=1e-7)


# =========================================================================== horizon (2.2), (2.14)


@CHEAP
@given(k=intrinsics(), h=heights, tilt=st.floats(-1.2, 1.2), pan=pans)
def test_horizon_line_for_zero_roll_eq_2_2(k, h, tilt, pan):
    """eq-2-2: with roll = 0 the horizon is the image row v = cy - fy tan(tilt), whatever the pan."""
    cam = Camera(k, CameraPose(height=h, tilt=tilt, pan=pan))
    a, b, c = cam.horizon_line()
    assert a * a + b * b == pytest.approx(1.0, abs=1e-12)
    assert a == pytest.approx(0.0, abs=1e-12)
    v_h = k.cy - k.fy * math.tan(tilt)
    for u in (0.0, k.cx, float(k.width), -300.0):
        assert a * u + b * v_h + c == pytest.approx(0.0, abs=1e-9)
    # the sky is above (smaller v) and has a u + b v + c > 0
    assert a * k.cx + b * (v_h - 1.0) + c > 0
    # pan has no influence on the horizon (§2.1.3)
    np.testing.assert_allclose(cam.with_pose(pan=0.0).horizon_line(), [a, b, c], atol=1e-12)


@CHEAP
@given(k=intrinsics(), roll=st.floats(-1.0, 1.0))
def test_horizon_slope_is_roll_eq_2_2(k, roll):
    """eq-2-2: untilted camera: the horizon runs through (cx, cy) with slope dv/du = -fy/fx tan(roll).

    Derivation: (R p~)_z = sin(roll) (cx - u)/fx + cos(roll) (cy - v)/fy = 0.
    """
    cam = Camera(k, CameraPose(height=300.0, roll=roll))
    a, b, c = cam.horizon_line()
    assert a * k.cx + b * k.cy + c == pytest.approx(0.0, abs=1e-9)
    assert -a / b == pytest.approx(-k.fy / k.fx * math.tan(roll), rel=1e-9, abs=1e-12)


@MEDIUM
@given(cam=cameras(), phi=st.floats(-1.0, 1.0), d=st.floats(100.0, 1e5))
def test_points_at_camera_height_image_on_horizon_line_opencv_eq_2_2(cam, phi, d):
    """eq-2-2: points in the horizon plane H (at the camera's height) image onto the horizon line.

    The pixels are computed by OpenCV, independently of the package.
    """
    w = cam.pose.omega
    bearing = cam.pose.pan + phi
    point = w + d * np.array([math.cos(bearing), math.sin(bearing), 0.0])
    assume(cv_camera_z(cam, point)[0] > 0.05 * d)
    u, v = cv_project(cam, point)[0]
    assume(abs(u) < 1e5 and abs(v) < 1e5)
    a, b, c = cam.horizon_line()
    assert a * u + b * v + c == pytest.approx(0.0, abs=1e-7 * max(1.0, abs(u), abs(v)))


def test_horizon_plane_eq_2_2():
    """eq-2-2: H = O + t (1, 0, 0) + s (0, 1, 0): through O, parallel to the ground."""
    o, e1, e2 = horizon_plane([10.0, -5.0, 420.0])
    np.testing.assert_array_equal(o, [10.0, -5.0, 420.0])
    np.testing.assert_array_equal(e1, [1.0, 0.0, 0.0])
    np.testing.assert_array_equal(e2, [0.0, 1.0, 0.0])
    for t, s in [(3.0, -2.0), (-100.0, 50.0)]:
        assert (o + t * e1 + s * e2)[2] == 420.0


@MEDIUM
@given(cam=cameras(), u=st.floats(-200.0, 1500.0))
def test_horizon_line_pixels_have_horizontal_rays_eq_2_2_eq_2_14(cam, u):
    """eq-2-2, eq-2-14: pixels with a u + b v + c = 0 have horizontal rays and no ground point."""
    a, b, c = cam.horizon_line()
    assume(abs(b) > 0.1)
    v = -(a * u + c) / b
    assume(abs(v) < 1e4)
    ray = cam.pixel_ray([u, v])
    assert ray[2] == pytest.approx(0.0, abs=1e-9)
    # the ray lies in the horizon plane (2.2): direction in span{(1,0,0), (0,1,0)}
    _, e1, e2 = horizon_plane(cam.pose.omega)
    np.testing.assert_allclose(ray, ray[0] * e1 + ray[1] * e2, atol=1e-9)
    with pytest.raises(HorizonError):
        cam.ground_point([u, v])


@MEDIUM
@given(cam=cameras(), u=st.floats(-200.0, 1500.0), delta=st.floats(0.5, 300.0))
def test_horizon_error_above_ground_point_below_eq_2_14(cam, u, delta):
    """eq-2-14: above the horizon (sky side) HorizonError; below it a ground point exists."""
    a, b, c = cam.horizon_line()
    assume(abs(b) > 0.1)
    v0 = -(a * u + c) / b
    assume(abs(v0) < 1e4)
    sky = np.array([u, v0]) + delta * np.array([a, b])        # a u + b v + c = delta > 0
    ground = np.array([u, v0]) - delta * np.array([a, b])
    assert cam.pixel_ray(sky)[2] > 0
    with pytest.raises(HorizonError, match="horizon"):
        cam.ground_point(sky)
    with pytest.raises(ValueError):                           # HorizonError is a ValueError
        cam.ground_point(sky)
    g = cam.ground_point(ground)
    assert g[2] == 0.0
    np.testing.assert_allclose(cam.project(g), ground, atol=1e-6 * max(1.0, *np.abs(ground)))


def test_horizon_error_is_value_error_eq_2_14():
    """eq-2-14: HorizonError subclasses ValueError; ground_intersection raises it for rays up."""
    assert issubclass(HorizonError, ValueError)
    with pytest.raises(HorizonError):
        ground_intersection([0.0, 0.0, 300.0], np.eye(3), [1.0, 0.0, 0.1])
    with pytest.raises(HorizonError):                          # exactly horizontal
        ground_intersection([0.0, 0.0, 300.0], np.eye(3), [1.0, 0.5, 0.0])
    with pytest.raises(HorizonError):                          # one bad ray spoils the stack
        ground_intersection([0.0, 0.0, 300.0], np.eye(3), [[1.0, 0.0, -0.1], [1.0, 0.0, 0.2]])


def test_level_camera_horizon_is_centre_row_eq_2_2_eq_2_14(level_camera):
    """eq-2-2, eq-2-14: R = I: the horizon is v = cy; rows above it have no ground point."""
    k = level_camera.intrinsics
    np.testing.assert_allclose(level_camera.horizon_segment(), [[0.0, k.cy], [k.width, k.cy]],
                               atol=1e-9)
    with pytest.raises(HorizonError):
        level_camera.ground_point([100.0, k.cy])
    with pytest.raises(HorizonError):
        level_camera.ground_point([100.0, k.cy - 20.0])
    # one row below: distance h fy / (v - cy) straight ahead (similar triangles)
    g = level_camera.ground_point([k.cx, k.cy + 20.0])
    np.testing.assert_allclose(g, [400.0 * k.fy / 20.0, 0.0, 0.0], rtol=1e-12)


def test_horizon_segment_none_when_horizon_outside_image_eq_2_2(plain_intrinsics):
    """eq-2-2: tilted down 1.2 rad, the horizon row cy - fy tan 1.2 < 0 lies above the image."""
    cam = Camera(plain_intrinsics, CameraPose(height=300.0, tilt=1.2))
    assert plain_intrinsics.cy - plain_intrinsics.fy * math.tan(1.2) < 0
    assert cam.horizon_segment() is None


@MEDIUM
@given(cam=cameras(), us=st.lists(st.floats(0.0, 640.0), min_size=1, max_size=12),
       vs=st.lists(st.floats(0.0, 480.0), min_size=12, max_size=12))
def test_ground_points_returns_valid_ones_and_mask_eq_2_14(cam, us, vs):
    """eq-2-14: ground_points keeps the pixels below the horizon, in order, and their mask."""
    pixels = np.column_stack([us, vs[:len(us)]])
    a, b, c = cam.horizon_line()
    side = pixels @ np.array([a, b]) + c
    assume(np.all(np.abs(side) > 1e-3))                # none exactly on the line
    pts, mask = cam.ground_points(pixels)
    np.testing.assert_array_equal(mask, side < 0)      # sky side is > 0
    assert pts.shape == (int(mask.sum()), 3)
    if mask.any():
        np.testing.assert_array_equal(pts[:, 2], 0.0)
        np.testing.assert_allclose(pts, cam.ground_point(pixels[mask]), atol=0)
        np.testing.assert_allclose(cam.project(pts), pixels[mask],
                                   atol=1e-6 * max(1.0, float(np.abs(pixels).max())))


def test_ground_points_mixed_eq_2_14(level_camera):
    """eq-2-14: R = I, horizon row v = cy = 240: sky, ground, on-the-line, ground."""
    pixels = np.array([[100.0, 100.0], [100.0, 300.0], [320.0, 240.0], [500.0, 440.0]])
    pts, mask = level_camera.ground_points(pixels)
    np.testing.assert_array_equal(mask, [False, True, False, True])
    # similar triangles: straight-ahead distance h fy / (v - cy), lateral (cx - u) h / (v - cy)
    h, f = 400.0, 500.0
    expected = [[h * f / 60.0, (320.0 - 100.0) * h / 60.0, 0.0],
                [h * f / 200.0, (320.0 - 500.0) * h / 200.0, 0.0]]
    np.testing.assert_allclose(pts, expected, rtol=1e-12)


def test_ground_points_all_above_horizon_eq_2_14(level_camera):
    """eq-2-14: only sky pixels: an empty (0, 3) array and an all-False mask."""
    pts, mask = level_camera.ground_points([[10.0, 10.0], [300.0, 100.0]])
    assert pts.shape == (0, 3)
    np.testing.assert_array_equal(mask, [False, False])


# =========================================================================== OpenCV cross-check


@MEDIUM
@given(cam=cameras(tilt=st.floats(-1.4, 1.4), roll=st.floats(-math.pi, math.pi)),
       local=st.lists(st.tuples(st.floats(10.0, 5000.0), st.floats(-2.0, 2.0),
                                st.floats(-2.0, 2.0)), min_size=1, max_size=8))
def test_project_matches_opencv_project_points_eq_2_1_eq_2_8(cam, local):
    """eq-2-1, eq-2-8: Camera.project equals cv2.projectPoints for random cameras and points.

    Points are drawn in front of the camera (OpenCV depth > 0) via the OpenCV extrinsics.
    """
    r_cv_to_robot = cam.rotation @ np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    pts = np.array([cam.pose.omega + r_cv_to_robot @ np.array([sx * z, sy * z, z])
                    for z, sx, sy in local])
    assert np.all(cv_camera_z(cam, pts) > 0)
    expected = cv_project(cam, pts)
    got = cam.project(pts)
    assert got.shape == (len(local), 2)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-6)


# =========================================================================== intrinsics


@CHEAP
@given(w=st.integers(2, 4000), h=st.integers(2, 4000), fh=st.floats(0.05, 3.0),
       fv=st.floats(0.05, 3.0))
def test_intrinsics_from_fov_eq_2_10(w, h, fh, fv):
    """eq-2-10: fx = (w/2)/tan(fov_h/2), principal point at the centre; fov recomputed back."""
    k = CameraIntrinsics.from_fov(w, h, fh, fv)
    assert k.fx == pytest.approx((w / 2) / math.tan(fh / 2), rel=1e-12)
    assert k.fy == pytest.approx((h / 2) / math.tan(fv / 2), rel=1e-12)
    assert (k.cx, k.cy) == (w / 2, h / 2)
    assert k.fov_h == pytest.approx(fh, rel=1e-12)
    assert k.fov_v == pytest.approx(fv, rel=1e-12)
    np.testing.assert_array_equal(k.matrix(), [[k.fx, 0, k.cx], [0, k.fy, k.cy], [0, 0, 1]])


# =========================================================================== bad input

ROT = np.eye(3)


@pytest.mark.parametrize("call, match", [
    (lambda: pinhole_project([1.0, 2.0], 1.0), "point_camera"),
    (lambda: pinhole_project([[[1.0, 2.0, 3.0]]], 1.0), "point_camera"),
    (lambda: pinhole_project([1.0, float("nan"), 3.0], 1.0), "point_camera"),
    (lambda: pinhole_project([1.0, 2.0, 3.0], 0.0), "f"),
    (lambda: pinhole_project([1.0, 2.0, 3.0], -2.0), "f"),
    (lambda: pinhole_project([1.0, 2.0, 3.0], float("nan")), "f"),
])
def test_pinhole_bad_input_eq_2_1(call, match):
    """eq-2-1: bad points and focal lengths raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=match):
        call()


PIX = dict(f=1.0, cx=320.0, cy=240.0, dx=0.01, dy=0.01)


@pytest.mark.parametrize("call, match", [
    (lambda: pixel_to_camera(float("nan"), 1.0, **PIX), "u"),
    (lambda: pixel_to_camera(1.0, float("inf"), **PIX), "v"),
    (lambda: pixel_to_camera(1.0, 1.0, **{**PIX, "f": 0.0}), "f"),
    (lambda: pixel_to_camera(1.0, 1.0, **{**PIX, "dx": 0.0}), "dx"),
    (lambda: pixel_to_camera(1.0, 1.0, **{**PIX, "dy": -0.01}), "dy"),
    (lambda: pixel_to_camera(1.0, 1.0, **{**PIX, "cx": float("nan")}), "cx"),
    (lambda: pixel_to_camera_printed(1.0, 1.0, **{**PIX, "cy": float("inf")}), "cy"),
])
def test_pixel_to_camera_bad_input_eq_2_10(call, match):
    """eq-2-10: NaN, non-positive focal length/pixel size raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("call, match", [
    (lambda: ground_intersection([0.0, 0.0, 0.0], ROT, [1.0, 0.0, -0.1]), "omega"),
    (lambda: ground_intersection([0.0, 0.0, -5.0], ROT, [1.0, 0.0, -0.1]), "omega"),
    (lambda: ground_intersection([0.0, 300.0], ROT, [1.0, 0.0, -0.1]), "omega"),
    (lambda: ground_intersection([0.0, 0.0, 300.0], 2 * ROT, [1.0, 0.0, -0.1]), "rotation"),
    (lambda: ground_intersection([0.0, 0.0, 300.0], ROT, [1.0, -0.1]), "p_tilde"),
    (lambda: ground_intersection([0.0, 0.0, 300.0], ROT, [0.0, 0.0, 0.0]), "p_tilde"),
    (lambda: ground_intersection([0.0, 0.0, 300.0], ROT, [float("nan"), 0.0, -1.0]), "p_tilde"),
    (lambda: horizon_plane([0.0, 1.0]), "origin"),
])
def test_ground_intersection_bad_input_eq_2_2_eq_2_12_eq_2_14(call, match):
    """eq-2-2, eq-2-12, eq-2-14: a camera on/below the ground, bad rotation or ray is a ValueError."""
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("kwargs, match", [
    (dict(height=0.0), "height"),
    (dict(height=-100.0), "height"),
    (dict(height=float("nan")), "height"),
    (dict(height=300.0, tilt=math.pi / 2), "tilt"),
    (dict(height=300.0, tilt=-math.pi / 2), "tilt"),
    (dict(height=300.0, tilt=float("nan")), "tilt"),
    (dict(height=300.0, roll=3.5), "roll"),
    (dict(height=300.0, pan=-3.5), "pan"),
    (dict(height=300.0, pan=float("inf")), "pan"),
    (dict(height=300.0, x=float("nan")), "x"),
    (dict(height=300.0, y=float("inf")), "y"),
])
def test_camera_pose_bad_input_eq_2_3_eq_2_11(kwargs, match):
    """eq-2-3, eq-2-11: non-positive height, |tilt| >= pi/2, angles out of range, NaN."""
    with pytest.raises(ValueError, match=match):
        CameraPose(**kwargs)


@pytest.mark.parametrize("args, match", [
    ((0, 480, 500.0, 500.0, 320.0, 240.0), "width"),
    ((640.5, 480, 500.0, 500.0, 320.0, 240.0), "width"),
    ((640, -1, 500.0, 500.0, 320.0, 240.0), "height"),
    ((640, 480, 0.0, 500.0, 320.0, 240.0), "fx"),
    ((640, 480, 500.0, -1.0, 320.0, 240.0), "fy"),
    ((640, 480, 500.0, 500.0, float("nan"), 240.0), "cx"),
    ((640, 480, 500.0, 500.0, 320.0, float("inf")), "cy"),
])
def test_intrinsics_bad_input_eq_2_10(args, match):
    """eq-2-10: bad resolution, non-positive focal length, NaN principal point."""
    with pytest.raises(ValueError, match=match):
        CameraIntrinsics(*args)


@pytest.mark.parametrize("fov, match", [
    ((0.0, 0.5), "fov_h"), ((math.pi, 0.5), "fov_h"), ((-0.1, 0.5), "fov_h"),
    ((0.5, 0.0), "fov_v"), ((0.5, 4.0), "fov_v"), ((0.5, float("nan")), "fov_v"),
])
def test_from_fov_bad_input_eq_2_10(fov, match):
    """eq-2-10: opening angles must lie in (0, pi)."""
    with pytest.raises(ValueError, match=match):
        CameraIntrinsics.from_fov(640, 480, *fov)


def test_camera_bad_input_eq_2_8_eq_2_14(plain_intrinsics, level_camera):
    """eq-2-8, eq-2-14: wrong types and shapes raise ValueError naming the argument."""
    pose = CameraPose(height=300.0)
    with pytest.raises(ValueError, match="intrinsics"):
        Camera("640x480", pose)
    with pytest.raises(ValueError, match="pose"):
        Camera(plain_intrinsics, (300.0, 0.0))
    with pytest.raises(ValueError, match="points_robot"):
        level_camera.project([1.0, 2.0])
    with pytest.raises(ValueError, match="points_robot"):
        level_camera.project([1000.0, float("nan"), 0.0])
    with pytest.raises(ValueError, match="points_camera"):
        level_camera.to_robot([[1.0, 2.0, 3.0, 4.0]])
    with pytest.raises(ValueError, match="pixels"):
        level_camera.ground_point([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="pixels"):
        level_camera.ground_points([100.0, 400.0])       # needs shape (N, 2)
    with pytest.raises(ValueError, match="pixels"):
        level_camera.pixel_ray([float("nan"), 400.0])
    with pytest.raises(ValueError, match="zoom"):
        level_camera.with_pose(zoom=2.0)
    with pytest.raises(ValueError, match="tilt"):
        level_camera.with_pose(tilt=2.0)
