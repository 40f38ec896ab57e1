"""Independent reference formulas and hypothesis strategies shared by the unit tests.

Everything here is written from the thesis text (Mellmann 2011, §2.1 and appendices A/B) or
from textbook trigonometry -- not from the code under test -- so that the tests compare two
independent computations.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

from worldmodel.vision.camera import Camera, CameraIntrinsics, CameraPose

#: settings of the property tests: cheap properties get 300 examples, the camera round trips
#: 150; no example database is written (the suite leaves no files behind).
CHEAP = settings(max_examples=300, deadline=None, database=None)
MEDIUM = settings(max_examples=150, deadline=None, database=None)

# ----------------------------------------------------------------- the printed matrices


def rz_printed(a: float) -> np.ndarray:
    """Thesis (2.4), typed in from the text."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0],
                     [s, c, 0.0],
                     [0.0, 0.0, 1.0]])


def ry_printed(a: float) -> np.ndarray:
    """Thesis (2.5), typed in from the text (note: -sin in the top row)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s],
                     [0.0, 1.0, 0.0],
                     [s, 0.0, c]])


def rx_printed(a: float) -> np.ndarray:
    """Thesis (2.6), typed in from the text."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0],
                     [0.0, c, -s],
                     [0.0, s, c]])


def r2_printed(a: float) -> np.ndarray:
    """The planar rotation R(alpha) of (A.3)."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def pose_matrix(x: float, y: float, a: float) -> np.ndarray:
    """(A.3): [[R(a), t], [0, 1]] typed in."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])


def assert_rotation(m: np.ndarray, atol: float = 1e-12) -> None:
    np.testing.assert_allclose(m @ m.T, np.eye(m.shape[0]), atol=atol)
    np.testing.assert_allclose(m.T @ m, np.eye(m.shape[0]), atol=atol)
    assert abs(np.linalg.det(m) - 1.0) < atol


# ----------------------------------------------------------------- OpenCV reference

#: camera frame of the thesis (x forward, y left, z up) -> OpenCV camera frame (X right,
#: Y down, Z forward)
C_CV = np.array([[0.0, -1.0, 0.0],
                 [0.0, 0.0, -1.0],
                 [1.0, 0.0, 0.0]])


def cv_project(camera: Camera, points_robot: np.ndarray) -> np.ndarray:
    """Project robot-frame points with ``cv2.projectPoints`` (zero distortion)."""
    import cv2

    r_cv = C_CV @ camera.rotation.T          # robot -> OpenCV camera frame
    rvec = cv2.Rodrigues(r_cv)[0]
    tvec = -(r_cv @ camera.pose.omega)
    pts = np.asarray(points_robot, dtype=float).reshape(-1, 1, 3)
    img, _ = cv2.projectPoints(pts, rvec, tvec, camera.intrinsics.matrix(), np.zeros(5))
    return img.reshape(-1, 2)


def cv_camera_z(camera: Camera, points_robot: np.ndarray) -> np.ndarray:
    """Depth of robot-frame points along the optical axis, from the OpenCV extrinsics."""
    r_cv = C_CV @ camera.rotation.T
    p = np.atleast_2d(points_robot) - camera.pose.omega
    return (p @ r_cv.T)[:, 2]


# ----------------------------------------------------------------- strategies

finite_angles = st.floats(-math.pi, math.pi, allow_nan=False, allow_infinity=False)
wide_angles = st.floats(-50.0, 50.0, allow_nan=False, allow_infinity=False)
heights = st.floats(50.0, 1000.0)          # camera height above the ground, mm
tilts = st.floats(-0.5, 1.3)               # rad; positive looks down
rolls = st.floats(-0.6, 0.6)
pans = st.floats(-math.pi, math.pi)
offsets = st.floats(-200.0, 200.0)
coords = st.floats(-5000.0, 5000.0, allow_nan=False, allow_infinity=False)


@st.composite
def intrinsics(draw) -> CameraIntrinsics:
    width = draw(st.integers(80, 1280))
    height = draw(st.integers(60, 960))
    fx = draw(st.floats(50.0, 2000.0))
    fy = fx * draw(st.floats(0.8, 1.25))
    cx = width / 2 + draw(st.floats(-20.0, 20.0))
    cy = height / 2 + draw(st.floats(-20.0, 20.0))
    return CameraIntrinsics(width, height, fx, fy, cx, cy)


@st.composite
def poses(draw, tilt=tilts, roll=rolls, pan=pans) -> CameraPose:
    return CameraPose(height=draw(heights), tilt=draw(tilt), roll=draw(roll), pan=draw(pan),
                      x=draw(offsets), y=draw(offsets))


@st.composite
def cameras(draw, tilt=tilts, roll=rolls, pan=pans) -> Camera:
    return Camera(draw(intrinsics()), draw(poses(tilt=tilt, roll=roll, pan=pan)))


poses2d = st.builds(lambda x, y, a: (x, y, a), coords, coords, finite_angles)
