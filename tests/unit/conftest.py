"""Shared fixtures of the unit tests (tests/unit)."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings

# The property tests draw their examples from a fixed seed (derandomize): a run on two workers,
# in CI or on a student's machine draws the same examples, and a failure is reproducible by
# rerunning. HYPOTHESIS_PROFILE=explore draws fresh random examples, to hunt for new failures.
settings.register_profile("worldmodel", derandomize=True, database=None, deadline=None)
settings.register_profile("explore", derandomize=False, database=None, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "worldmodel"))

from worldmodel.vision import robots
from worldmodel.vision.camera import Camera, CameraIntrinsics, CameraPose


@pytest.fixture
def plain_intrinsics() -> CameraIntrinsics:
    """A 640x480 camera with square pixels, f = 500 px, principal point at the centre."""
    return CameraIntrinsics(640, 480, 500.0, 500.0, 320.0, 240.0)


@pytest.fixture
def level_camera(plain_intrinsics) -> Camera:
    """The plain camera 400 mm above the ground, not rotated (R = I)."""
    return Camera(plain_intrinsics, CameraPose(height=400.0))


@pytest.fixture
def tilted_camera(plain_intrinsics) -> Camera:
    """The plain camera 450 mm high, tilted down by 0.4 rad, rolled and panned a little."""
    return Camera(plain_intrinsics, CameraPose(height=450.0, tilt=0.4, roll=0.1, pan=-0.3,
                                               x=20.0, y=-10.0))


@pytest.fixture
def aibo() -> robots.RobotSpec:
    return robots.AIBO_ERS7


@pytest.fixture
def nao() -> robots.RobotSpec:
    return robots.NAO_V3


@pytest.fixture
def a_series() -> robots.RobotSpec:
    return robots.A_SERIES
