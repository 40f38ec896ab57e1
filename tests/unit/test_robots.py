"""Tests of worldmodel.vision.robots: the specification tables B.1-B.3 of thesis appendix B.

The expected values are typed in from the thesis text (appendix B), not read from the module.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worldmodel.vision import robots
from worldmodel.vision.camera import Camera

from ._refs import CHEAP


# --------------------------------------------------------------------- the tables as printed
# field: (Aibo ERS-7 table B.1, Nao V3+ table B.2, A-series table B.3)
TABLE_B1 = dict(resolution=(208, 160), fps=30, fov_h_deg=55.0, fov_v_deg=44.0, system="Aperios",
                cpu_mhz=576, ram_mb=64, dof=20, size_cm=None, weight_kg=1.6)
TABLE_B2 = dict(resolution=(640, 480), fps=30, fov_h_deg=45.0, fov_v_deg=34.5,
                system="Embedded Linux", cpu_mhz=500, ram_mb=256, dof=21, size_cm=58.0,
                weight_kg=4.8)
TABLE_B3 = dict(resolution=(320, 240), fps=5, fov_h_deg=None, fov_v_deg=None,
                system="Windows CE", cpu_mhz=450, ram_mb=64, dof=21, size_cm=58.0,
                weight_kg=4.8)


def _check_table(spec: robots.RobotSpec, table: dict) -> None:
    assert spec.resolution == table["resolution"]
    assert (spec.width, spec.height) == table["resolution"]
    assert spec.fps == table["fps"]
    assert spec.fov_h_deg == table["fov_h_deg"]
    assert spec.fov_v_deg == table["fov_v_deg"]
    assert spec.system == table["system"]
    assert spec.cpu.startswith(f"{table['cpu_mhz']} MHz")
    assert spec.ram.startswith(f"{table['ram_mb']} MB")
    assert spec.dof == table["dof"]
    assert spec.size_cm == table["size_cm"]
    assert spec.weight_kg == table["weight_kg"]


def test_aibo_table_tab_B_1(aibo):
    """tab-B-1: Aibo ERS-7: 208x160, 30 fps, 55 x 44 deg, Aperios, 576 MHz, 64 MB SDRAM, 20 DOF, 1.6 kg."""
    _check_table(aibo, TABLE_B1)
    assert aibo.ram == "64 MB SDRAM"
    assert aibo.maker == "Sony"
    assert aibo.table == "B.1"


def test_aibo_camera_height_from_text_tab_B_1(aibo):
    """tab-B-1: the text of B.1 gives the camera height, "ca. 15cm" above the ground."""
    assert aibo.camera_height_mm == pytest.approx(150.0)
    assert aibo.camera().pose.height == pytest.approx(150.0)


def test_nao_table_tab_B_2(nao):
    """tab-B-2: Nao V3+: 640x480, 30 fps, 45 x 34.5 deg, 500 MHz x86 AMD Geode, 256 MB SDRAM,
    21 DOF, 58 cm, 4.8 kg."""
    _check_table(nao, TABLE_B2)
    assert "AMD Geode".lower() in nao.cpu.lower()
    assert "x86" in nao.cpu
    assert nao.ram == "256 MB SDRAM"
    assert nao.maker == "Aldebaran Robotics"
    assert nao.table == "B.2"


def test_nao_camera_height_is_marked_as_assumption_tab_B_2(nao):
    """tab-B-2: table B.2 gives no camera height; the assumed one must be below the 58 cm size
    and flagged as not coming from the thesis."""
    assert 0 < nao.camera_height_mm < 10 * TABLE_B2["size_cm"]
    assert "not in the thesis" in nao.notes["camera_height_mm"]


def test_a_series_table_tab_B_3(a_series):
    """tab-B-3: A-series: 320x240, 5 fps, FOV printed as "x deg", Windows CE, 450 MHz Intel
    XScale, 64 MB, 21 DOF."""
    _check_table(a_series, TABLE_B3)
    assert "XScale" in a_series.cpu and "Intel" in a_series.cpu
    assert a_series.table == "B.3"
    assert "x°" in a_series.notes["fov"]
    assert a_series.camera_height_mm is None


def test_robot_lookup_tab_B_1_tab_B_2_tab_B_3(aibo, nao, a_series):
    """tab-B-1, tab-B-2, tab-B-3: the three robots by key; an unknown key names `key`."""
    assert robots.get_robot("aibo") is aibo
    assert robots.get_robot("nao") is nao
    assert robots.get_robot("a-series") is a_series
    assert set(robots.ROBOTS) == {"aibo", "nao", "a-series"}
    with pytest.raises(ValueError, match="key"):
        robots.get_robot("pepper")


# --------------------------------------------------------------------- intrinsics from the FOV


@pytest.mark.parametrize("key, table", [("aibo", TABLE_B1), ("nao", TABLE_B2)])
def test_intrinsics_reproduce_table_fov_tab_B_1_tab_B_2(key, table):
    """tab-B-1, tab-B-2: fx, fy from resolution and FOV; fov_h/fov_v recomputed equal the table."""
    k = robots.get_robot(key).intrinsics()
    w, h = table["resolution"]
    assert (k.width, k.height) == (w, h)
    assert (k.cx, k.cy) == (w / 2, h / 2)
    assert k.fx == pytest.approx((w / 2) / math.tan(math.radians(table["fov_h_deg"]) / 2),
                                 rel=1e-12)
    assert k.fy == pytest.approx((h / 2) / math.tan(math.radians(table["fov_v_deg"]) / 2),
                                 rel=1e-12)
    assert math.degrees(k.fov_h) == pytest.approx(table["fov_h_deg"], abs=1e-9)
    assert math.degrees(k.fov_v) == pytest.approx(table["fov_v_deg"], abs=1e-9)


def test_intrinsics_reference_numbers_tab_B_1_tab_B_2():
    """tab-B-1, tab-B-2: the focal lengths in pixels, by hand (104/tan 27.5 deg etc.)."""
    aibo = robots.AIBO_ERS7.intrinsics()
    nao = robots.NAO_V3.intrinsics()
    assert aibo.fx == pytest.approx(199.782, abs=0.001)  # 104 / 0.520567
    assert aibo.fy == pytest.approx(198.007, abs=0.001)  # 80 / 0.404026
    assert nao.fx == pytest.approx(772.548, abs=0.001)   # 320 / (sqrt 2 - 1)
    assert nao.fy == pytest.approx(772.926, abs=0.001)   # 240 / 0.310508


@pytest.mark.parametrize("key", ["aibo", "nao"])
def test_point_at_fov_edge_lands_on_image_border_tab_B_1_tab_B_2(key):
    """tab-B-1, tab-B-2: a point at half the opening angle off the axis images on the border."""
    spec = robots.get_robot(key)
    cam = spec.camera(tilt=0.0, height=300.0)
    w = cam.pose.omega
    half_h = math.radians(spec.fov_h_deg) / 2
    half_v = math.radians(spec.fov_v_deg) / 2
    d = 2000.0
    left = w + d * np.array([1.0, math.tan(half_h), 0.0])
    right = w + d * np.array([1.0, -math.tan(half_h), 0.0])
    top = w + d * np.array([1.0, 0.0, math.tan(half_v)])
    bottom = w + d * np.array([1.0, 0.0, -math.tan(half_v)])
    px = cam.project(np.array([left, right, top, bottom]))
    np.testing.assert_allclose(px, [[0.0, spec.height / 2], [spec.width, spec.height / 2],
                                    [spec.width / 2, 0.0], [spec.width / 2, spec.height]],
                               atol=1e-9)
    # just inside the edge angles is inside the image, just beyond is outside
    for eps, inside in [(-1e-3, True), (1e-3, False)]:
        pts = w + d * np.array([[1.0, math.tan(half_h + eps), 0.0],
                                [1.0, -math.tan(half_h + eps), 0.0],
                                [1.0, 0.0, math.tan(half_v + eps)],
                                [1.0, 0.0, -math.tan(half_v + eps)]])
        assert np.all(cam.in_image(cam.project(pts)) == inside)


@CHEAP
@given(fh=st.floats(1.0, 179.0), fv=st.floats(1.0, 179.0))
def test_a_series_intrinsics_with_explicit_fov_tab_B_3(fh, fv):
    """tab-B-3: with explicit opening angles the A-series camera is 320x240 with that FOV."""
    k = robots.A_SERIES.intrinsics(fov_h_deg=fh, fov_v_deg=fv)
    assert (k.width, k.height) == (320, 240)
    assert math.degrees(k.fov_h) == pytest.approx(fh, rel=1e-9)
    assert math.degrees(k.fov_v) == pytest.approx(fv, rel=1e-9)


def test_a_series_intrinsics_without_fov_raises_tab_B_3(a_series):
    """tab-B-3: the table prints "x deg": intrinsics without explicit FOV raise, mentioning fov."""
    with pytest.raises(ValueError, match="fov"):
        a_series.intrinsics()
    with pytest.raises(ValueError, match="fov"):
        a_series.intrinsics(fov_h_deg=60.0)          # one angle is not enough
    with pytest.raises(ValueError, match="fov"):
        a_series.camera(height=400.0)


def test_a_series_camera_needs_height_tab_B_3(a_series):
    """tab-B-3: no camera height is known for the A-series; camera() without it names height."""
    with pytest.raises(ValueError, match="height"):
        a_series.camera(fov_h_deg=60.0, fov_v_deg=45.0)
    cam = a_series.camera(height=400.0, tilt=0.2, fov_h_deg=60.0, fov_v_deg=45.0)
    assert isinstance(cam, Camera)
    assert cam.pose.height == 400.0 and cam.pose.tilt == 0.2


def test_robot_camera_passes_pose_tab_B_1_tab_B_2(aibo, nao):
    """tab-B-1, tab-B-2: camera() builds the table intrinsics and the requested pose."""
    cam = nao.camera(tilt=0.3, roll=-0.1, pan=0.2)
    assert cam.intrinsics == nao.intrinsics()
    assert (cam.pose.tilt, cam.pose.roll, cam.pose.pan) == (0.3, -0.1, 0.2)
    assert cam.pose.height == nao.camera_height_mm
    narrow = aibo.camera(fov_h_deg=30.0, fov_v_deg=20.0)
    assert math.degrees(narrow.intrinsics.fov_h) == pytest.approx(30.0)


@pytest.mark.parametrize("fov, match", [
    (dict(fov_h_deg=0.0, fov_v_deg=40.0), "fov_h_deg"),
    (dict(fov_h_deg=180.0, fov_v_deg=40.0), "fov_h_deg"),
    (dict(fov_h_deg=float("nan"), fov_v_deg=40.0), "fov_h_deg"),
    (dict(fov_h_deg=50.0, fov_v_deg=-5.0), "fov_v_deg"),
    (dict(fov_h_deg=50.0, fov_v_deg=200.0), "fov_v_deg"),
])
def test_intrinsics_bad_fov_tab_B_1_tab_B_3(fov, match):
    """tab-B-1, tab-B-3: opening angles outside (0, 180) deg raise ValueError naming them."""
    with pytest.raises(ValueError, match=match):
        robots.AIBO_ERS7.intrinsics(**fov)
    with pytest.raises(ValueError, match=match):
        robots.A_SERIES.intrinsics(**fov)


@pytest.mark.parametrize("height", [0.0, -150.0, float("nan")])
def test_robot_camera_bad_height_tab_B_1(height):
    """tab-B-1: a non-positive or NaN camera height raises ValueError naming height."""
    with pytest.raises(ValueError, match="height"):
        robots.AIBO_ERS7.camera(height=height)
