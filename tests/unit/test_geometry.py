"""Tests of worldmodel.core.geometry: rotations (2.3)-(2.6), transforms (2.7)-(2.9), poses and
odometry (A.2)-(A.5), atan2 (A.6)-(A.8).

Reference values are typed in from the thesis or computed independently (scipy's Rotation,
numpy.linalg.inv, math.atan2, plain trigonometry).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from worldmodel.core.geometry import (
    Pose2D, atan2_cases, camera_transform, camera_transform_printed, homogeneous, normalize_angle, odometry, relative_motion, rot_2d, rot_x, rot_y, rot_y_righthanded, rot_z, rotation_xyz, transform_points,
)

from ._refs import (
    CHEAP,
    assert_rotation, coords, finite_angles, pose_matrix, r2_printed, rx_printed, ry_printed,
    rz_printed, wide_angles,
)

S3 = math.sqrt(3.0) / 2.0

vec3 = st.tuples(coords, coords, coords).map(np.array)


# =========================================================================== rotations (2.3)-(2.6)


@pytest.mark.parametrize("angle, expected", [
    (math.pi / 2, [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
    (math.pi / 6, [[S3, -0.5, 0], [0.5, S3, 0], [0, 0, 1]]),
    (-math.pi / 6, [[S3, 0.5, 0], [-0.5, S3, 0], [0, 0, 1]]),
    (math.pi, [[-1, 0, 0], [0, -1, 0], [0, 0, 1]]),
])
def test_rot_z_literal_values_eq_2_4(angle, expected):
    """eq-2-4: Rz at special angles equals the printed matrix evaluated by hand."""
    np.testing.assert_allclose(rot_z(angle), expected, atol=1e-15)


@pytest.mark.parametrize("angle, expected", [
    (math.pi / 2, [[0, 0, -1], [0, 1, 0], [1, 0, 0]]),
    (math.pi / 6, [[S3, 0, -0.5], [0, 1, 0], [0.5, 0, S3]]),
    (-math.pi / 6, [[S3, 0, 0.5], [0, 1, 0], [-0.5, 0, S3]]),
])
def test_rot_y_literal_values_as_printed_eq_2_5(angle, expected):
    """eq-2-5: Ry is the matrix as printed, -sin(a) in the first row, +sin(a) in the last."""
    np.testing.assert_allclose(rot_y(angle), expected, atol=1e-15)


@pytest.mark.parametrize("angle, expected", [
    (math.pi / 2, [[1, 0, 0], [0, 0, -1], [0, 1, 0]]),
    (math.pi / 6, [[1, 0, 0], [0, S3, -0.5], [0, 0.5, S3]]),
])
def test_rot_x_literal_values_eq_2_6(angle, expected):
    """eq-2-6: Rx at special angles equals the printed matrix evaluated by hand."""
    np.testing.assert_allclose(rot_x(angle), expected, atol=1e-15)


@CHEAP
@given(a=wide_angles)
def test_rotations_match_printed_matrices_eq_2_4_eq_2_5_eq_2_6(a):
    """eq-2-4, eq-2-5, eq-2-6: entries equal the matrices typed in from the thesis."""
    np.testing.assert_allclose(rot_z(a), rz_printed(a), rtol=0, atol=1e-15)
    np.testing.assert_allclose(rot_y(a), ry_printed(a), rtol=0, atol=1e-15)
    np.testing.assert_allclose(rot_x(a), rx_printed(a), rtol=0, atol=1e-15)


@CHEAP
@given(a=wide_angles)
def test_rotations_orthonormal_det_plus_one_eq_2_4_eq_2_5_eq_2_6(a):
    """eq-2-4, eq-2-5, eq-2-6: every factor is a proper rotation (R R^T = I, det R = +1)."""
    for m in (rot_x(a), rot_y(a), rot_y_righthanded(a), rot_z(a)):
        assert m.shape == (3, 3)
        assert_rotation(m)


@CHEAP
@given(a=wide_angles)
def test_rot_y_printed_is_righthanded_of_minus_angle_eq_2_5(a):
    """eq-2-5: the printed Ry(a) is the right-handed rotation by -a (= its transpose)."""
    np.testing.assert_allclose(rot_y(a), rot_y_righthanded(-a), atol=1e-15)
    np.testing.assert_allclose(rot_y(a), rot_y_righthanded(a).T, atol=1e-15)


@CHEAP
@given(a=wide_angles)
def test_righthanded_rotations_match_scipy_eq_2_4_eq_2_5_eq_2_6(a):
    """eq-2-4, eq-2-5, eq-2-6: Rx, Rz and the right-handed Ry equal scipy's active rotations."""
    np.testing.assert_allclose(rot_x(a), Rotation.from_euler("x", a).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(rot_y_righthanded(a), Rotation.from_euler("y", a).as_matrix(),
                               atol=1e-12)
    np.testing.assert_allclose(rot_z(a), Rotation.from_euler("z", a).as_matrix(), atol=1e-12)
    # ... and the printed Ry is scipy's rotation by the opposite angle
    np.testing.assert_allclose(rot_y(a), Rotation.from_euler("y", -a).as_matrix(), atol=1e-12)


def test_rotation_senses_eq_2_4_eq_2_5_eq_2_6():
    """eq-2-4, eq-2-5, eq-2-6: which axis a positive quarter turn sends where."""
    ex, ey, ez = np.eye(3)
    q = math.pi / 2
    np.testing.assert_allclose(rot_z(q) @ ex, ey, atol=1e-15)            # x -> y
    np.testing.assert_allclose(rot_x(q) @ ey, ez, atol=1e-15)            # y -> z
    np.testing.assert_allclose(rot_y_righthanded(q) @ ez, ex, atol=1e-15)  # z -> x
    np.testing.assert_allclose(rot_y(q) @ ex, ez, atol=1e-15)            # printed: x -> +z


@CHEAP
@given(a=wide_angles, b=wide_angles, g=wide_angles)
def test_rotation_xyz_is_product_of_printed_factors_eq_2_3(a, b, g):
    """eq-2-3: R(a, b, g) = Rx(a) Ry(b) Rz(g) with the printed factors; a proper rotation."""
    r = rotation_xyz(a, b, g)
    np.testing.assert_allclose(r, rx_printed(a) @ ry_printed(b) @ rz_printed(g), atol=1e-14)
    assert_rotation(r)
    # independent: intrinsic x-y-z Euler angles in scipy, with the printed Ry's sign flip
    np.testing.assert_allclose(r, Rotation.from_euler("XYZ", [a, -b, g]).as_matrix(),
                               atol=1e-12)


def test_rotation_xyz_order_matters_eq_2_3():
    """eq-2-3: the factors are applied in the printed order (Rz first on a vector), not reversed."""
    a, b, g = 0.3, -0.7, 1.1
    r = rotation_xyz(a, b, g)
    assert not np.allclose(r, rz_printed(g) @ ry_printed(b) @ rx_printed(a), atol=1e-6)


@CHEAP
@given(a=wide_angles)
def test_rot_2d_eq_A_3(a):
    """eq-A-3: R(a) is the counter-clockwise planar rotation, the xy block of Rz(a)."""
    np.testing.assert_allclose(rot_2d(a), r2_printed(a), atol=1e-15)
    np.testing.assert_allclose(rot_2d(a), rz_printed(a)[:2, :2], atol=1e-15)
    assert_rotation(rot_2d(a))


# =========================================================================== (2.7)-(2.9), (2.11)


@CHEAP
@given(a=finite_angles, b=finite_angles, g=finite_angles, t=vec3, p=vec3)
def test_homogeneous_applies_rotation_then_translation_eq_2_8(a, b, g, t, p):
    """eq-2-8: [[R, t], [0, 1]] (p, 1) = (R p + t, 1); transform_points agrees."""
    r = rotation_xyz(a, b, g)
    m = homogeneous(r, t)
    assert m.shape == (4, 4)
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
    expected = r @ p + t
    np.testing.assert_allclose((m @ np.append(p, 1.0))[:3], expected, atol=1e-8)
    np.testing.assert_allclose(transform_points(m, p), expected, atol=1e-8)
    stacked = np.stack([p, 2 * p, -p])
    np.testing.assert_allclose(transform_points(m, stacked), stacked @ r.T + t, atol=1e-8)


@CHEAP
@given(a=finite_angles, b=finite_angles, g=finite_angles, w=vec3, p=vec3)
def test_camera_transform_inverts_camera_to_robot_eq_2_7_eq_2_8_eq_2_11(a, b, g, w, p):
    """eq-2-7, eq-2-8, eq-2-11: M (corrected) undoes P = R p~ + omega and maps omega to 0."""
    r = rotation_xyz(a, b, g)
    m = camera_transform(r, w)
    big_p = r @ p + w                                            # (2.11)
    np.testing.assert_allclose(transform_points(m, big_p), p, atol=1e-8)
    np.testing.assert_allclose(transform_points(m, w), 0.0, atol=1e-8)
    np.testing.assert_allclose(m, np.linalg.inv(homogeneous(r, w)), atol=1e-9)
    np.testing.assert_allclose(m[:3, :3], r.T, atol=1e-15)


@CHEAP
@given(a=finite_angles, b=finite_angles, g=finite_angles, w=vec3)
def test_camera_transform_printed_is_not_the_inverse_eq_2_7_eq_2_9(a, b, g, w):
    """eq-2-7, eq-2-9: the printed M = [R, -omega] is not the inverse of P = R p~ + omega.

    It maps the optical centre omega to R omega - omega instead of the origin (whenever omega is
    not on the rotation axis), so it differs from the corrected transform.
    """
    r = rotation_xyz(a, b, g)
    assume(np.linalg.norm(r @ w - w) > 1e-3)        # R != I and omega not fixed by R
    printed = camera_transform_printed(r, w)
    np.testing.assert_array_equal(printed[:3, :3], r)
    np.testing.assert_array_equal(printed[:3, 3], -w)
    image_of_centre = transform_points(printed, w)
    np.testing.assert_allclose(image_of_centre, r @ w - w, atol=1e-8)
    assert np.linalg.norm(image_of_centre) > 1e-4
    # absolute differences (np.allclose's relative tolerance would call a large omega close)
    assert np.abs(printed - camera_transform(r, w)).max() > 1e-6
    assert np.abs(printed @ homogeneous(r, w) - np.eye(4)).max() > 1e-6


def test_camera_transform_printed_counterexample_eq_2_7():
    """eq-2-7: a concrete tilted camera: the printed M sends the camera centre far from 0."""
    r = rot_y_righthanded(0.5)                    # camera tilted down by 0.5 rad
    w = np.array([0.0, 0.0, 500.0])
    assert np.linalg.norm(transform_points(camera_transform_printed(r, w), w)) > 200.0
    np.testing.assert_allclose(transform_points(camera_transform(r, w), w), 0.0, atol=1e-12)


@CHEAP
@given(w=vec3, p=vec3)
def test_printed_and_corrected_transform_agree_for_identity_eq_2_7_eq_2_9(w, p):
    """eq-2-7, eq-2-9: with R = I both are the pure translation by -omega."""
    expected = np.eye(4)
    expected[:3, 3] = -w
    np.testing.assert_allclose(camera_transform(np.eye(3), w), expected, atol=0)
    np.testing.assert_allclose(camera_transform_printed(np.eye(3), w), expected, atol=0)
    np.testing.assert_allclose(transform_points(camera_transform(np.eye(3), w), p), p - w,
                               atol=1e-9)


@CHEAP
@given(a=finite_angles, t=st.tuples(coords, coords).map(np.array),
       p=st.tuples(coords, coords).map(np.array))
def test_planar_homogeneous_and_transform_points_eq_A_3(a, t, p):
    """eq-A-3: the 3x3 homogeneous matrix in the plane maps p to R(a) p + t."""
    m = homogeneous(rot_2d(a), t)
    np.testing.assert_allclose(m, pose_matrix(t[0], t[1], a), atol=1e-15)
    np.testing.assert_allclose(transform_points(m, p), r2_printed(a) @ p + t, atol=1e-8)


# =========================================================================== normalize_angle, atan2


@CHEAP
@given(a=st.floats(-1e4, 1e4))
def test_normalize_angle_range_and_congruence_eq_A_2_eq_A_7(a):
    """eq-A-2, eq-A-7: normalize_angle maps into (-pi, pi] and keeps the angle mod 2 pi."""
    out = normalize_angle(a)
    assert -math.pi < out <= math.pi
    k = (a - out) / (2 * math.pi)
    assert abs(k - round(k)) < 1e-9
    assert math.isclose(math.cos(out), math.cos(a), abs_tol=1e-9)
    assert math.isclose(math.sin(out), math.sin(a), abs_tol=1e-9)
    assert normalize_angle(out) == pytest.approx(out, abs=1e-15)


@pytest.mark.parametrize("a, expected", [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi),
    (1.5 * math.pi, -0.5 * math.pi), (-1.5 * math.pi, 0.5 * math.pi),
    (2 * math.pi + 0.25, 0.25), (-7.0, -7.0 + 2 * math.pi),
])
def test_normalize_angle_values_eq_A_2(a, expected):
    """eq-A-2: hand-computed representatives in (-pi, pi]; -pi itself goes to +pi."""
    assert normalize_angle(a) == pytest.approx(expected, abs=1e-12)


def test_normalize_angle_keeps_array_shape_eq_A_2():
    """eq-A-2: arrays are normalised element-wise and keep their shape."""
    a = np.array([[0.0, 4.0], [-4.0, 10.0]])
    out = normalize_angle(a)
    assert out.shape == (2, 2)
    np.testing.assert_allclose(out, [[0.0, 4.0 - 2 * math.pi], [2 * math.pi - 4.0,
                                                                 10.0 - 4 * math.pi]], atol=1e-12)


def test_normalize_angle_just_above_pi_stays_in_range_eq_A_2():
    """eq-A-2, eq-A-7 (BUG): the angle one ulp above pi must not come out as -pi.

    normalize_angle documents the half-open range (-pi, pi] and itself maps -pi to +pi, but
    ``np.pi - np.mod(np.pi - a, 2 pi)`` rounds ``np.mod(-4.4e-16, 2 pi)`` up to exactly 2 pi,
    so a = nextafter(pi, inf) gives -pi: outside the range and not idempotent.
    """
    a = float(np.nextafter(math.pi, 4.0))
    out = normalize_angle(a)
    assert -math.pi < out <= math.pi
    assert normalize_angle(out) == out
    assert -math.pi < Pose2D(0.0, 0.0, a).alpha <= math.pi


finite_xy = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@CHEAP
@given(y=finite_xy, x=finite_xy)
@example(y=-0.0, x=-1.0)
@example(y=0.0, x=-1.0)
@example(y=0.0, x=0.0)
@example(y=1e-300, x=-1.0)
def test_atan2_cases_equals_math_atan2_eq_A_7(y, x):
    """eq-A-7: the case-wise atan2 equals math.atan2, except where math.atan2 gives -pi.

    math.atan2 returns -pi for y = -0.0 (or a y so tiny that arctan(y/x) - pi rounds to -pi) and
    x < 0; (A.7) tests y >= 0 there (documented), so +pi is accepted as well.
    """
    r = atan2_cases(y, x)
    ref = math.atan2(y, x)
    if x == 0.0 and y == 0.0:
        assert r == 0.0                                   # last case of (A.7)
    elif ref == -math.pi:
        assert r in (-math.pi, math.pi)
    else:
        assert math.isclose(r, ref, rel_tol=1e-13, abs_tol=1e-300)


@pytest.mark.parametrize("y, x, expected", [
    (1.0, 1.0, math.pi / 4),            # x > 0
    (-1.0, math.sqrt(3.0), -math.pi / 6),
    (1.0, -1.0, 3 * math.pi / 4),       # x < 0, y >= 0
    (0.0, -2.0, math.pi),
    (-1.0, -1.0, -3 * math.pi / 4),     # x < 0, y < 0
    (2.0, 0.0, math.pi / 2),            # x = 0, y > 0
    (-2.0, 0.0, -math.pi / 2),          # x = 0, y < 0
    (0.0, 0.0, 0.0),                    # x = 0, y = 0
    (-0.0, -1.0, math.pi),              # documented: y = -0.0 counts as y >= 0
])
def test_atan2_cases_each_case_eq_A_7(y, x, expected):
    """eq-A-7: one hand-computed value per case of the definition."""
    assert atan2_cases(y, x) == pytest.approx(expected, abs=1e-15)


def test_atan2_range_exceeds_printed_range_eq_A_6():
    """eq-A-6: the printed range [-pi/2, pi/2] is wrong: atan2 reaches 3 pi/4, -3 pi/4, pi."""
    for y, x in [(1.0, -1.0), (-1.0, -1.0), (0.0, -1.0)]:
        assert abs(atan2_cases(y, x)) > math.pi / 2


magnitudes = st.one_of(st.just(0.0), st.floats(1e-6, 1e6))


@CHEAP
@given(my=magnitudes, mx=magnitudes, sy=st.sampled_from([-1.0, 1.0]),
       sx=st.sampled_from([-1.0, 1.0]))
def test_atan2_cases_range_and_direction_eq_A_6_eq_A_7(my, mx, sy, sx):
    """eq-A-6, eq-A-7: the value lies in (-pi, pi] and is the direction angle of (x, y)."""
    y, x = sy * my, sx * mx
    r = atan2_cases(y, x)
    assert -math.pi < r <= math.pi
    if x != 0.0 or y != 0.0:
        n = math.hypot(x, y)
        # (cos r, sin r) is the unit vector along (x, y)
        assert math.isclose(math.cos(r), x / n, abs_tol=1e-12)
        assert math.isclose(math.sin(r), y / n, abs_tol=1e-12)


def test_atan2_cases_tiny_negative_y_stays_in_range_eq_A_6():
    """eq-A-6, eq-A-7 (BUG, minor): for x < 0 and a tiny y < 0, arctan(y/x) - pi rounds to -pi.

    The documented range is (-pi, pi] (and normalize_angle maps -pi to +pi), but
    atan2_cases(-1e-300, -1.0) returns exactly -pi (math.atan2 does the same).
    """
    r = atan2_cases(-1e-300, -1.0)
    assert -math.pi < r <= math.pi


def test_arctan_cannot_tell_mirrored_vectors_eq_A_8():
    """eq-A-8: arctan(1/1) = arctan(-1/-1) = pi/4, but atan2 tells (1,1) from (-1,-1) by pi."""
    assert math.atan(1 / 1) == math.atan(-1 / -1) == pytest.approx(math.pi / 4, abs=1e-16)
    assert atan2_cases(1.0, 1.0) == pytest.approx(math.pi / 4, abs=1e-16)
    assert atan2_cases(-1.0, -1.0) == pytest.approx(-3 * math.pi / 4, abs=1e-15)
    assert atan2_cases(1.0, 1.0) - atan2_cases(-1.0, -1.0) == pytest.approx(math.pi, abs=1e-15)


@CHEAP
@given(y=st.floats(-1e3, 1e3), x=st.floats(1e-3, 1e3).flatmap(
    lambda m: st.sampled_from([m, -m])))
def test_atan2_mirrored_vectors_differ_by_pi_eq_A_8(y, x):
    """eq-A-8: (x, y) and (-x, -y) share arctan(y/x) but their atan2 differ by pi (mod 2 pi)."""
    assert math.atan(y / x) == math.atan(-y / -x)
    d = atan2_cases(y, x) - atan2_cases(-y, -x)
    assert abs(abs(normalize_angle(d)) - math.pi) < 1e-12


# =========================================================================== Pose2D (A.2)/(A.3)

poses = st.builds(Pose2D, coords, coords, finite_angles)
points2 = st.tuples(coords, coords).map(np.array)


def test_pose_fields_and_heading_range_eq_A_2():
    """eq-A-2: p = (x, y, alpha), heading kept in (-pi, pi]."""
    p = Pose2D(1.0, -2.0, 0.5)
    assert p.as_tuple() == (1.0, -2.0, 0.5)
    np.testing.assert_array_equal(p.translation, [1.0, -2.0])
    assert Pose2D(0, 0, 1.5 * math.pi).alpha == pytest.approx(-0.5 * math.pi, abs=1e-15)
    assert Pose2D(0, 0, -math.pi).alpha == pytest.approx(math.pi, abs=1e-15)


@CHEAP
@given(x=coords, y=coords, a=wide_angles)
def test_pose_matrix_as_printed_and_round_trip_eq_A_2_eq_A_3(x, y, a):
    """eq-A-2, eq-A-3: p^ = [[R(a), t], [0, 1]]; from_matrix recovers p."""
    p = Pose2D(x, y, a)
    np.testing.assert_allclose(p.matrix(), pose_matrix(x, y, a), atol=1e-12)
    q = Pose2D.from_matrix(pose_matrix(x, y, a))
    assert q.isclose(p, atol=1e-9)
    assert -math.pi < q.alpha <= math.pi


@CHEAP
@given(p=poses, q=poses)
def test_pose_composition_is_matrix_product_eq_A_3(p, q):
    """eq-A-3: p @ q corresponds to the product of the homogeneous matrices."""
    np.testing.assert_allclose((p @ q).matrix(), p.matrix() @ q.matrix(), atol=1e-8)


@CHEAP
@given(p=poses, q=poses, r=poses)
def test_pose_composition_associative_eq_A_3(p, q, r):
    """eq-A-3: (p q) r = p (q r)."""
    assert ((p @ q) @ r).isclose(p @ (q @ r), atol=1e-7)


@CHEAP
@given(p=poses)
def test_pose_inverse_eq_A_3_eq_A_5(p):
    """eq-A-3, eq-A-5: p p^-1 = p^-1 p = id; p^-1 = [[R(-a), -R(-a) t], [0, 1]] as in (A.5)."""
    ident = Pose2D(0.0, 0.0, 0.0)
    assert (p @ p.inverse()).isclose(ident, atol=1e-8)
    assert (p.inverse() @ p).isclose(ident, atol=1e-8)
    r = r2_printed(-p.alpha)
    expected = np.eye(3)
    expected[:2, :2] = r
    expected[:2, 2] = -r @ np.array([p.x, p.y])
    np.testing.assert_allclose(p.inverse().matrix(), expected, atol=1e-9)
    np.testing.assert_allclose(p.inverse().matrix(), np.linalg.inv(p.matrix()), atol=1e-8)


@CHEAP
@given(p=poses, pt=points2)
def test_pose_maps_local_points_eq_A_3(p, pt):
    """eq-A-3: p @ point = R(a) point + t, for one point and for a stack."""
    expected = r2_printed(p.alpha) @ pt + np.array([p.x, p.y])
    np.testing.assert_allclose(p @ pt, expected, atol=1e-8)
    stacked = p @ np.stack([pt, np.zeros(2)])
    np.testing.assert_allclose(stacked, [expected, [p.x, p.y]], atol=1e-8)


# =========================================================================== odometry (A.4)/(A.5)


@CHEAP
@given(p=poses, q=poses)
def test_odometry_moves_p_to_q_eq_A_4(p, q):
    """eq-A-4: o p = q."""
    assert (odometry(p, q) @ p).isclose(q, atol=1e-7)


@CHEAP
@given(p=poses, q=poses)
def test_odometry_closed_form_eq_A_5(p, q):
    """eq-A-5: o^ = q^ p^-1 (numpy.linalg.inv), and the last line of (A.5) written out."""
    o = odometry(p, q)
    np.testing.assert_allclose(o.matrix(), q.matrix() @ np.linalg.inv(p.matrix()), atol=1e-7)
    d = q.alpha - p.alpha
    t = np.array([q.x, q.y]) - r2_printed(d) @ np.array([p.x, p.y])
    np.testing.assert_allclose(o.matrix(), pose_matrix(t[0], t[1], d), atol=1e-8)


def test_odometry_worked_example_eq_A_4_eq_A_5():
    """eq-A-4, eq-A-5: from (1, 0, 0) to (1, 1, pi/2) by hand.

    o = [[R(pi/2), t_q - R(pi/2) t_p]] with t_q - R(pi/2)(1, 0) = (1, 1) - (0, 1) = (1, 0).
    """
    o = odometry(Pose2D(1.0, 0.0, 0.0), Pose2D(1.0, 1.0, math.pi / 2))
    assert o.isclose(Pose2D(1.0, 0.0, math.pi / 2), atol=1e-12)


@CHEAP
@given(p=poses, q=poses)
def test_relative_motion_and_conjugacy_eq_A_4_eq_A_5(p, q):
    """eq-A-4, eq-A-5: p (p^-1 q) = q, and o = p (p^-1 q) p^-1."""
    m = relative_motion(p, q)
    assert (p @ m).isclose(q, atol=1e-7)
    np.testing.assert_allclose(m.matrix(), np.linalg.inv(p.matrix()) @ q.matrix(), atol=1e-7)
    assert odometry(p, q).isclose(p @ m @ p.inverse(), atol=1e-6)


@CHEAP
@given(p=poses, q=poses, g=poses)
def test_odometry_depends_on_world_origin_relative_motion_does_not_eq_A_4(p, q, g):
    """eq-A-4: moving the world origin by g conjugates o but leaves p^-1 q unchanged."""
    gp, gq = g @ p, g @ q
    assert relative_motion(gp, gq).isclose(relative_motion(p, q), atol=1e-6)
    assert odometry(gp, gq).isclose(g @ odometry(p, q) @ g.inverse(), atol=1e-5)


# =========================================================================== bad input


@pytest.mark.parametrize("call, match", [
    (lambda: rot_x(float("nan")), "angle"),
    (lambda: rot_y(float("inf")), "angle"),
    (lambda: rot_z("a quarter"), "angle"),
    (lambda: rot_z(np.array([0.1, 0.2])), "angle"),
    (lambda: rot_y_righthanded(None), "angle"),
    (lambda: rotation_xyz(0.0, float("nan"), 0.0), "angle"),
])
def test_rotation_bad_input_eq_2_3_eq_2_4_eq_2_5_eq_2_6(call, match):
    """eq-2-3, eq-2-4, eq-2-5, eq-2-6: bad angles raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=match):
        call()


reflection = np.diag([1.0, 1.0, -1.0])


@pytest.mark.parametrize("call, match", [
    (lambda: homogeneous(np.eye(3), [1.0, 2.0, 3.0, 4.0]), "translation"),
    (lambda: homogeneous(np.eye(3), [[1.0, 2.0, 3.0]]), "translation"),
    (lambda: homogeneous(np.eye(3), [1.0, float("nan"), 3.0]), "translation"),
    (lambda: homogeneous(2 * np.eye(3), [1.0, 2.0, 3.0]), "rotation"),
    (lambda: homogeneous(reflection, [1.0, 2.0, 3.0]), "rotation"),
    (lambda: homogeneous(np.eye(3), [1.0, 2.0]), "rotation"),
    (lambda: camera_transform(np.eye(3), [1.0, 2.0]), "omega"),
    (lambda: camera_transform(np.eye(3), [1.0, 2.0, float("inf")]), "omega"),
    (lambda: camera_transform(np.ones((3, 3)), [1.0, 2.0, 3.0]), "rotation_camera_to_robot"),
    (lambda: camera_transform(reflection, [1.0, 2.0, 3.0]), "rotation_camera_to_robot"),
    (lambda: camera_transform_printed(np.eye(2), [1.0, 2.0, 3.0]), "rotation"),
    (lambda: camera_transform_printed(np.eye(3), [1.0, 2.0]), "omega"),
    (lambda: transform_points(np.eye(4), [[1.0, 2.0]]), "points"),
    (lambda: transform_points(np.eye(4), [1.0, 2.0, float("nan")]), "points"),
    (lambda: transform_points(np.eye(5), [1.0, 2.0, 3.0, 4.0]), "matrix"),
    (lambda: transform_points(np.ones((4, 3)), [1.0, 2.0, 3.0]), "matrix"),
])
def test_transform_bad_input_eq_2_7_eq_2_8(call, match):
    """eq-2-7, eq-2-8: wrong shapes, NaN/inf and non-rotations raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize("call, match", [
    (lambda: normalize_angle(float("nan")), "angle"),
    (lambda: normalize_angle([0.0, float("inf")]), "angle"),
    (lambda: atan2_cases(float("nan"), 1.0), "y"),
    (lambda: atan2_cases(1.0, float("-inf")), "x"),
    (lambda: Pose2D(float("nan"), 0.0, 0.0), "x"),
    (lambda: Pose2D(0.0, float("inf"), 0.0), "y"),
    (lambda: Pose2D(0.0, 0.0, float("nan")), "alpha"),
    (lambda: Pose2D.from_matrix(np.eye(4)), "matrix"),
    (lambda: Pose2D.from_matrix([[2.0, 0.0, 1.0], [0.0, 2.0, 1.0], [0.0, 0.0, 1.0]]), "matrix"),
    (lambda: Pose2D.from_matrix([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 0.0, 1.0]]), "matrix"),
    (lambda: Pose2D(0.0, 0.0, 0.0) @ [1.0, 2.0, 3.0], "points"),
    (lambda: odometry(Pose2D(0.0, 0.0, 0.0), (1.0, 2.0, 0.0)), "p and q"),
    (lambda: relative_motion((1.0, 2.0, 0.0), Pose2D(0.0, 0.0, 0.0)), "p and q"),
])
def test_pose_and_angle_bad_input_eq_A_2_eq_A_4_eq_A_7(call, match):
    """eq-A-2, eq-A-4, eq-A-7: bad poses, matrices and angles raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=match):
        call()
