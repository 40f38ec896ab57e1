"""Issue 25, "Refuse what cannot be done": each case of the issue, once by hand.

The renderer never returns a non-finite pixel (the camera's focal lengths and heights are
bounded at construction); the line detector finds lines 2 to 120 px wide (a line close before
a Nao looking down); :func:`consistent_integration` caps its running intersection as the
compiled step does and says so; the simulator's and the log's records refuse bad fields when
they are made, naming them; the overflow cases compute without a RuntimeWarning; the circular
mean names the argument at fault.
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from worldmodel.constraints.intervals import BoxUnion
from worldmodel.core.exceptions import NotDetectedError
from worldmodel.core.field import MAX_FIELD_SIZE, SPL_2010
from worldmodel.core.geometry import Pose2D
from worldmodel.localization import constraint_locator as loc
from worldmodel.localization import percepts as pp
from worldmodel.localization.particle_filter import circular_mean
from worldmodel.simulation import logs, simulator as sim
from worldmodel.vision import detection, render, robots, walk
from worldmodel.vision.camera import (
    MAX_FOCAL_PIXELS, MIN_FOCAL_PIXELS, Camera, CameraIntrinsics, CameraPose,
)

NAO = robots.NAO_V3


def _floats(value, path="x"):
    """(path, value) of every float in a truth record (nested dataclasses and tuples)."""
    if isinstance(value, float):
        yield path, value
    elif isinstance(value, (tuple, list)):
        for i, x in enumerate(value):
            yield from _floats(x, f"{path}[{i}]")
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            yield from _floats(getattr(value, f.name), f"{path}.{f.name}")


# =========================================================================== the renderer


@pytest.mark.parametrize("make, name", [
    (lambda: CameraIntrinsics(208, 160, 1e308, 1e308, 104.0, 80.0), "fx"),
    (lambda: CameraIntrinsics(208, 160, 5e-324, 5e-324, 104.0, 80.0), "fx"),
    (lambda: CameraIntrinsics(208, 160, 200.0, 1e308, 104.0, 80.0), "fy"),
    (lambda: CameraIntrinsics(208, 160, 200.0, 200.0, 1e308, 80.0), "cx"),
    (lambda: CameraPose(1e308, tilt=0.3), "height"),
    (lambda: CameraPose(460.0, x=1e308), "x"),
    (lambda: CameraIntrinsics.from_fov(208, 160, math.pi - 1e-15, 0.8), "fov_h"),
])
def test_issue_25_render_extreme_cameras_are_refused_at_construction(make, name):
    """Issue 25 (render.render returned (104, -inf) for fx = 1e308, a horizon of
    (-0, nan, nan) for fx = 5e-324, inf for a height of 1e308): the camera refuses them when
    it is made, naming the field and its range."""
    with pytest.raises(ValueError, match=rf"^{name}\b.*(must lie|too|outside)") as info:
        make()
    assert "inf" not in str(info.value).split("got")[0]


@pytest.mark.parametrize("fx", [MIN_FOCAL_PIXELS, 1.0, 500.0, MAX_FOCAL_PIXELS])
@pytest.mark.parametrize("height", [5e-324, 1.0, 460.0, MAX_FIELD_SIZE])
@pytest.mark.parametrize("tilt", [-1.5707963, 0.0, 0.3, 1.5707963])
def test_issue_25_render_never_returns_a_non_finite_pixel(fx, height, tilt):
    """Issue 25: within the bounds every pixel, angle and distance of the truth is finite and
    no floating-point warning is raised -- down to a subnormal height, up to MAX_FIELD_SIZE,
    for the extreme focal lengths and tilts, with the robot at the field's bound."""
    cam = Camera(CameraIntrinsics(40, 30, fx, fx, 20.0, 15.0), CameraPose(height, tilt=tilt))
    scene = render.Scene(balls=(render.Ball(1100.0, 50.0, 45.0), render.Ball(5.0, 0.0, 45.0)),
                         strips=(render.Strip((300.0, -500.0), (300.0, 500.0), 50.0),
                                 render.Strip((300.0, -500.0), (900.0, -500.0), 50.0)),
                         robots=(render.Robot(1400.0, 420.0, heading=-0.29),))
    for pose in (Pose2D(0.0, 0.0, 0.0), Pose2D(MAX_FIELD_SIZE, -MAX_FIELD_SIZE, 1.0)):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            shot = render.render(cam, scene, rng=np.random.default_rng(0), noise=0.0,
                                 supersample=1, pose=pose)
        bad = [(p, x) for p, x in _floats(shot.truth, "truth") if not math.isfinite(x)]
        assert not bad, bad[:3]


# =========================================================================== wide lines


def _band_image(width: float, angle: float, offset: float, size=(480, 360), ss=4):
    """A white band ``width`` px wide on the carpet, its normal at ``angle``, ``offset`` px
    from the image centre; anti-aliased (``ss`` x ``ss`` samples per pixel)."""
    w, h = size
    uu = (np.arange(w * ss) + 0.5) / ss
    vv = (np.arange(h * ss) + 0.5) / ss
    u, v = np.meshgrid(uu, vv)
    dist = (u - w / 2) * math.cos(angle) + (v - h / 2) * math.sin(angle) - offset
    cover = (np.abs(dist) <= width / 2).astype(float).reshape(h, ss, w, ss).mean(axis=(1, 3))
    carpet = np.array(render.COLOURS["carpet"], float)
    white = np.array(render.COLOURS["white"], float)
    return np.round(carpet + cover[..., None] * (white - carpet)).astype(np.uint8)


@settings(max_examples=30, deadline=None, derandomize=True, database=None)
@given(width=st.floats(2.0, 120.0), angle=st.floats(0.0, math.pi),
       offset=st.floats(-20.0, 20.0))
def test_issue_25_detect_lines_finds_lines_2_to_120_px_wide(width, angle, offset):
    """Issue 25 (detect_lines missed lines wider than about 40 px -- a hard-coded 40 px in
    the edge pairing -- and said "no straight edges"): a straight band of any width from 2 to
    120 px is found, as one line, its thickness within 0.5 px + 2 % and its centreline within
    0.5 px and 0.5 degrees."""
    lines = detection.detect_lines(_band_image(width, angle, offset))
    assert len(lines) == 1
    ln = lines[0]
    n = np.array(ln.line[:2])
    n0 = np.array([math.cos(angle), math.sin(angle)])
    centre = np.array([240.0, 180.0]) + offset * n0
    assert abs(float(n @ centre) + ln.line[2]) < 0.5
    assert math.degrees(math.acos(min(1.0, abs(float(n @ n0))))) < 0.5
    assert abs(ln.thickness - width) <= 0.5 + 0.02 * width


@pytest.mark.parametrize("tilt, x, lo, hi", [(0.8, 400.0, 44.0, 52.0), (1.2, 95.0, 80.0, 90.0)])
def test_issue_25_nao_looking_down_sees_a_wide_line(tilt, x, lo, hi):
    """Issue 25: a 5 cm line close before a Nao looking down is 48 px (tilt 0.8, 40 cm) or
    about 84 px (tilt 1.2, 9.5 cm) wide in its image: it is found, within 2 px of the
    renderer's line and as wide as drawn (2 px)."""
    cam = NAO.camera(tilt=tilt)
    big = 3000.0
    scene = render.Scene(carpet=((-big, -big), (big, -big), (big, big), (-big, big)),
                         strips=(render.Strip((x, -2000.0), (x, 2000.0), 50.0),))
    shot = render.render(cam, scene, rng=np.random.default_rng(1), noise=4.0)
    width = float(np.linalg.norm(cam.project([[x - 25.0, 0.0, 0.0]])
                                 - cam.project([[x + 25.0, 0.0, 0.0]])))
    assert lo < width < hi
    lines = detection.detect_lines(shot.image)
    assert len(lines) == 1
    a, b, c = shot.truth.lines[0].line
    centre = np.mean(lines[0].endpoints, axis=0)
    assert abs(a * centre[0] + b * centre[1] + c) < 2.0
    assert abs(lines[0].thickness - width) < 2.0


def test_issue_25_detect_lines_names_its_width_limit():
    """Issue 25: a line wider than ``max_width`` is not looked for, and the message names the
    limit; ``max_width`` below 40 px or not a number is refused by name."""
    img = _band_image(84.0, 0.4, 0.0)
    assert len(detection.detect_lines(img)) == 1
    with pytest.raises(NotDetectedError, match="max_width = 60 px"):
        detection.detect_lines(img, max_width=60.0)
    for bad in (39.0, math.nan, "84"):
        with pytest.raises(ValueError, match="max_width"):
            detection.detect_lines(img, max_width=bad)


# =========================================================================== bounded memory


def _slabs(axis: int, k: int, shift: float) -> BoxUnion:
    """The pose domain cut into ``k`` slabs across ``axis`` (shifted by ``shift`` of a slab):
    each slab partition of another axis multiplies the intersection's box count by ``k``."""
    lo, hi = (np.array(x, float) for x in SPL_2010.domain)
    edges = np.linspace(lo[axis], hi[axis], k + 1)
    edges[1:-1] += shift * (edges[1] - edges[0])
    boxes = np.repeat(np.stack([lo, hi], axis=-1)[None], k, axis=0)
    boxes[:, axis, 0], boxes[:, axis, 1] = edges[:-1], edges[1:]
    return BoxUnion(boxes)


@pytest.mark.slow
def test_issue_25_consistent_integration_caps_its_box_count():
    """Issue 25 (consistent_integration(..., subset="all") on a frame of 17 percepts needed
    more than 4 GB): each percept of the symmetric field can multiply the running
    intersection's boxes; it is reduced -- conservatively -- as the compiled step reduces it,
    the result says so (capped), and the boxes cover the exact intersection."""
    cons = [_slabs(axis, 18, shift) for shift in (0.0, 0.37) for axis in (0, 1, 2)] * 3
    assert len(cons) == 18
    pred = BoxUnion.box(*SPL_2010.domain)
    exact = pred
    for c in cons[:3]:                                   # 18**3 = 5832 boxes: beyond the cap
        exact = exact.intersect(c)
    assert exact.n == 18 ** 3 > loc.MAX_INTEGRATION_BOXES
    for subset in ("all", "maximal"):
        got = loc.consistent_integration(pred, cons, subset=subset)
        assert got.accepted and got.capped and all(got.used)
        assert got.boxes.n <= loc.MAX_INTEGRATION_BOXES
        pts = np.random.default_rng(0).uniform(*SPL_2010.domain, size=(2000, 3))
        assert np.all(got.boxes.contains(pts))         # the slabs cover the whole domain
    # the locator's own cap (max_boxes 60, chain_cap 240): at most 240 boxes at any time
    small = loc.consistent_integration(pred, cons, subset="all", max_boxes=60, chain_cap=240)
    assert small.capped and small.boxes.n <= 240
    # a frame within the cap is not touched: the plain intersection, capped False
    few = loc.consistent_integration(pred, cons[:2], subset="all")
    assert not few.capped and few.boxes == pred.intersect(cons[0]).intersect(cons[1])
    with pytest.raises(ValueError, match=r"chain_cap must be an integer in \[2, 4096\]"):
        loc.consistent_integration(pred, cons, chain_cap=10 ** 6)


# =========================================================================== named refusals


@pytest.mark.parametrize("make, message", [
    (lambda: sim.SensorModel(sample_step=5e-324),
     r"sample_step must lie in \[1, 1e\+06\] mm"),
    (lambda: sim.SensorNoise(model="uniform", line_d=1e308),
     r"line_d must lie in \[0, 1e\+06\] mm"),
    (lambda: sim.SensorNoise(landmark_d_relative=1e3),
     r"landmark_d_relative must lie in \[0, 10\]"),
    (lambda: sim.SensorNoise(line_beta=100.0), r"line_beta must lie in \[0, 6.28319\] rad"),
    (lambda: pp.LandmarkPercept("bogus", 2000.0, 0.3), r"colour must be a colour of COLOUR_NAMES"),
    (lambda: logs.Frame(10 ** 400, 0.0, Pose2D(0, 0, 0), [], Pose2D(0, 0, 0)),
     r"index must be an integer in \[0, 9007199254740992\], got <an integer of 401 digits>"),
    (lambda: logs.Frame(0, 0.0, Pose2D(0, 0, 0), None, Pose2D(0, 0, 0)),
     r"percepts must be a sequence of LinePercept and LandmarkPercept, got NoneType"),
])
def test_issue_25_records_refuse_bad_fields_at_construction(make, message):
    """Issue 25: simulate(..., SensorModel(sample_step=5e-324)) raised OverflowError inside the
    simulator; SensorNoise(line_d=1e308) was accepted and simulate then blamed d;
    LandmarkPercept("bogus", ...) was refused only when used; Frame(index=10**400) later
    printed all 401 digits; Frame(percepts=None) raised a TypeError naming nothing. Each is
    now a ValueError when the record is made, naming the field and its range (short)."""
    with pytest.raises(ValueError, match=message) as info:
        make()
    assert len(str(info.value)) < 300


def test_issue_25_valid_records_are_kept():
    """The bounds refuse only garbage: the package's colours, a colour pair, a 1 mm sample
    step and the simulator's defaults are accepted unchanged."""
    assert pp.LandmarkPercept("pink-blue", 2000.0, 0.3).colour == "pink-blue"
    assert sim.SensorModel(sample_step=1.0).sample_step == 1.0
    assert sim.SensorNoise() == sim.SensorNoise(line_d=30.0)
    f = logs.Frame(2 ** 53, 0.0, Pose2D(0, 0, 0), (), Pose2D(0, 0, 0))
    assert f.index == 2 ** 53 and f.percepts == ()


# =========================================================================== no overflow warnings


def test_issue_25_overflow_cases_compute_without_warnings():
    """Issue 25: RuntimeWarnings of overflow leaked beside finite results from
    Camera.ground_points([[1e300, 1e300]]), enlarge_boxes(B, 1.2, 1e308),
    BoxUnion.merge(1e308) and walk(..., lift_ramp=5e-324). Computed without overflow, with
    the limits' results: a huge pixel's ray direction, a full heading circle, one hull, the
    lift applied as a step."""
    cam = NAO.camera(tilt=0.3)
    b3 = BoxUnion.box([-500.0, -400.0, -0.5], [500.0, 400.0, 0.5])
    b2 = BoxUnion(np.array([[[0.0, 1.0], [0.0, 1.0]], [[0.5, 2.0], [0.25, 1.5]]]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pts, below = cam.ground_points(np.array([[1e300, 1e300], [320.0, 400.0]]))
        grown = loc.enlarge_boxes(b3, 1.2, 1e308)
        merged = b2.merge(1e308)
        kw = dict(duration=2.0, fps=10.0, lift=0.3, lift_start=0.95)
        tiny = walk.walk(walk.AIBO, walk.AIBO_STANDING, rng=np.random.default_rng(3),
                         lift_ramp=5e-324, **kw)
    step = walk.walk(walk.AIBO, walk.AIBO_STANDING, rng=np.random.default_rng(3),
                     lift_ramp=0.0, **kw)
    assert below.all() and np.all(np.isfinite(pts)) and np.all(pts[:, 2] == 0.0)
    assert np.allclose(pts[1], cam.ground_point([320.0, 400.0]))
    assert np.all(np.isfinite(grown.bounds)) and np.all(grown.contains(b3.bounds[0].T))
    assert np.allclose(grown.bounds[0, 2], [-math.pi, math.pi])
    assert merged.n == 1 and merged == b2.hull()
    np.testing.assert_array_equal(tiny.body_pitch, step.body_pitch)


def test_issue_25_package_runtime_warnings_are_errors_in_the_tests(pytestconfig):
    """Issue 25: the test suite runs with the package's own RuntimeWarnings as errors."""
    assert "error::RuntimeWarning:worldmodel.*" in pytestconfig.getini("filterwarnings")


# =========================================================================== circular mean


@pytest.mark.parametrize("angles, weights, message", [
    ([0.1, 0.2], [0.0, 0.0], r"^weights must not all be 0"),
    ([], [1.0, 2.0], r"^angles must hold at least one angle"),
    ([0.1, 0.2], [1.0, 2.0, 3.0], r"^weights must have one weight per angle \(shape \(2,\)"),
    ([0.1, 0.2], [1.0, -2.0], r"^weights must be >= 0"),
    ([0.0, math.pi], None, r"^angles have no circular mean"),
])
def test_issue_25_circular_mean_names_the_argument_at_fault(angles, weights, message):
    """Issue 25: circular_mean([.1, .2], [0, 0]) said "angles have no circular mean" when the
    weights are the cause; circular_mean([], [1, 2]) said "weights must have shape (0,)"."""
    with pytest.raises(ValueError, match=message):
        circular_mean(angles, weights)


def test_issue_25_circular_mean_of_huge_weights():
    """Weights near the float range's end give the mean of their ratios, without overflow."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = circular_mean([0.1, 0.3], [1.7e308, 1.7e308])
    assert got == pytest.approx(0.2)
