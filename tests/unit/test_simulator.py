"""Tests of worldmodel.simulation.simulator -- the abstract simulator of thesis §4.3.1.

The references are computed here, independently of the module: the view from the camera
numbers typed in from tables B.1/B.2 and plain trigonometry, field lines from their end points
with cross products, visibility by sampling every 5 mm with math.atan2, odometry by composing
3x3 matrices of (A.3) (eq-A-4, eq-A-5) and closed-form sums. Thesis items: the simulator's
objects, limited view and noise (§4.3.1, fig-4-7), the circle experiment (§4.3.2, fig-4-9),
the Aibo with one pylon and one line (§4.3.3, fig-4-10), the Nao beside a goal with a scanning
head and false lines (§4.3.4, fig-4-11), kidnapping (§4.2.3).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from worldmodel.simulation import simulator as sim
from worldmodel.core.field import AIBO_2005, SPL_2010
from worldmodel.core.geometry import Pose2D, relative_motion
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Tolerances,
)
from worldmodel.vision.robots import A_SERIES, AIBO_ERS7, NAO_V3

from ._refs import CHEAP, MEDIUM, pose_matrix

# ----------------------------------------------------------------- typed-in references

#: (fov_h, fov_v) in degrees from tables B.2 / B.1, camera heights (mm), the module's default
#: tilts and ranges (the defaults are the module's choice, so they are read from the docs).
NAO = dict(fov_h=math.radians(45.0), fov_v=math.radians(34.5), height=460.0, tilt=0.3,
           max_range=4500.0)
AIBO = dict(fov_h=math.radians(55.0), fov_v=math.radians(44.0), height=150.0, tilt=0.2,
            max_range=2500.0)

NAO_WORLD = sim.World(SPL_2010, NAO_V3)
AIBO_WORLD = sim.World(AIBO_2005, AIBO_ERS7)
WORLDS = {"nao": (NAO_WORLD, NAO), "aibo": (AIBO_WORLD, AIBO)}
EXACT = sim.SensorModel.exact()


def ref_near_far(ref: dict) -> tuple[float, float]:
    """Ground distances of the bottom and top image rows of a tilted camera, by trigonometry:
    the bottom row looks ``tilt + fov_v/2`` below the horizontal, the top row ``tilt - fov_v/2``."""
    near = ref["height"] / math.tan(ref["tilt"] + ref["fov_v"] / 2)
    top = ref["tilt"] - ref["fov_v"] / 2
    far = ref["max_range"] if top <= 0 else min(ref["height"] / math.tan(top), ref["max_range"])
    return near, far


def wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


def in_view(q, pan: float, ref: dict, tol: float = 1e-9) -> bool:
    near, far = ref_near_far(ref)
    r = math.hypot(q[0], q[1])
    return (abs(wrap(math.atan2(q[1], q[0]) - pan)) <= ref["fov_h"] / 2 + tol
            and near - tol <= r <= far + tol)


def to_world(pose: Pose2D, q) -> np.ndarray:
    c, s = math.cos(pose.alpha), math.sin(pose.alpha)
    return np.array([pose.x + c * q[0] - s * q[1], pose.y + s * q[0] + c * q[1]])


def to_robot(pose: Pose2D, p) -> np.ndarray:
    c, s = math.cos(pose.alpha), math.sin(pose.alpha)
    dx, dy = p[0] - pose.x, p[1] - pose.y
    return np.array([c * dx + s * dy, -s * dx + c * dy])


def line_points(p: LinePercept) -> np.ndarray:
    """End points of a line percept by the convention of the percepts module docstring:
    ``d (cos beta, sin beta) + t (sin beta, -cos beta)``."""
    return np.array([[p.d * math.cos(p.beta) + t * math.sin(p.beta),
                      p.d * math.sin(p.beta) - t * math.cos(p.beta)] for t in (p.t_min, p.t_max)])


def on_segment(x, a, b, tol: float = 1e-6) -> bool:
    ab, ax = b - a, x - a
    length = math.hypot(*ab)
    dist = abs(ab[0] * ax[1] - ab[1] * ax[0]) / length
    s = (ax @ ab) / length ** 2
    return dist <= tol and -tol / length <= s <= 1 + tol / length


def segments(fld, include_circle: bool = True):
    return [(ln.name, ln.endpoints[0], ln.endpoints[1]) for ln in fld.lines
            if include_circle or ln.kind != "circle"]


def match_line(world_pts, fld) -> str | None:
    names = [n for n, a, b in segments(fld) if all(on_segment(x, a, b) for x in world_pts)]
    assert len(names) <= 1, names
    return names[0] if names else None


def ref_visible_runs(pose, pan, ref, fld, step: float = 5.0) -> dict[str, float | None]:
    """Per field line: the length of its longest run of visible 5-mm samples (None: none)."""
    near, far = ref_near_far(ref)
    c, s_ = math.cos(pose.alpha), math.sin(pose.alpha)
    out: dict[str, float | None] = {}
    for name, a, b in segments(fld):
        length = math.hypot(*(b - a))
        s = np.linspace(0.0, 1.0, max(2, int(math.ceil(length / step)) + 1))
        dx = a[0] + s * (b[0] - a[0]) - pose.x
        dy = a[1] + s * (b[1] - a[1]) - pose.y
        qx, qy = c * dx + s_ * dy, -s_ * dx + c * dy
        rel = np.remainder(np.arctan2(qy, qx) - pan + math.pi, 2 * math.pi) - math.pi
        r = np.hypot(qx, qy)
        vis = (np.abs(rel) <= ref["fov_h"] / 2) & (r >= near) & (r <= far)
        if not vis.any():
            out[name] = None
            continue
        best, first = 0.0, None
        for i, ok in enumerate(vis):
            if ok and first is None:
                first = i
            if first is not None and (not ok or i == len(vis) - 1):
                last = i if ok else i - 1
                best = max(best, (s[last] - s[first]) * length)
                first = None
        out[name] = best
    return out


carpet_poses = st.builds(
    lambda x, y, a: Pose2D(x, y, a),
    st.floats(-3350.0, 3350.0), st.floats(-2350.0, 2350.0), st.floats(-math.pi, math.pi))
pans = st.floats(-1.5, 1.5)
world_keys = st.sampled_from(["nao", "aibo"])


# =========================================================================== the view model


@pytest.mark.parametrize("key", ["nao", "aibo"])
def test_view_from_camera_typed_in(key):
    """§4.3.1 limited view: fov from the tables (Nao 45°, Aibo 55°), near/far by trigonometry."""
    world, ref = WORLDS[key]
    view = world.view(0.0)
    near, far = ref_near_far(ref)
    assert view.fov_h == pytest.approx(ref["fov_h"], rel=1e-12)
    assert view.near == pytest.approx(near, rel=1e-9)
    assert view.far == pytest.approx(far, rel=1e-12)
    # both defaults have the top image row above the horizon: the far limit is the range
    assert view.far == ref["max_range"]


def test_view_far_limit_from_the_top_row_when_below_horizon():
    """§4.3.1: tilted down so far that the top row meets the ground, the far limit is there."""
    world = sim.World(SPL_2010, NAO_V3, camera_tilt=0.6)
    ref = dict(NAO, tilt=0.6)
    near, far = ref_near_far(ref)
    assert far < 4500.0
    assert world.view().far == pytest.approx(far, rel=1e-9)
    assert world.view().near == pytest.approx(near, rel=1e-9)


@CHEAP
@given(pan=st.floats(-math.pi, math.pi), key=world_keys)
def test_view_follows_the_camera_pan(pan, key):
    """§4.3.1: the view at a head pan equals the view derived from the camera turned by it."""
    world, _ = WORLDS[key]
    got = world.view(pan)
    want = sim.ViewModel.from_camera(world.camera(pan), world.max_range)
    assert got.pan == pytest.approx(want.pan, abs=1e-12)
    assert got.near == pytest.approx(want.near, rel=1e-9)
    assert got.far == pytest.approx(want.far, rel=1e-9)
    assert got.fov_h == want.fov_h


@pytest.mark.parametrize("key", ["nao", "aibo"])
def test_view_exact_along_the_central_column(key):
    """§4.3.1: on the pan direction, visible distances are those imaged inside the camera."""
    world, _ = WORLDS[key]
    pan = 0.4
    cam, view = world.camera(pan), world.view(pan)
    u = np.array([math.cos(pan), math.sin(pan)])
    inside = np.linspace(view.near * 1.001, 0.999 * min(view.far, 20000.0), 50)
    pts = np.column_stack((inside[:, None] * u, np.zeros(50)))
    assert cam.in_image(cam.project(pts)).all()
    assert view.visible(inside[:, None] * u).all()
    nearer = np.array([[*(0.98 * view.near * u), 0.0]])
    assert not cam.in_image(cam.project(nearer)).any()          # below the bottom row
    assert not view.visible(0.98 * view.near * u).any()


@CHEAP
@given(x=st.floats(-6000, 6000), y=st.floats(-6000, 6000), pan=pans, key=world_keys)
def test_view_visible_matches_scalar_reference(x, y, pan, key):
    """§4.3.1: vectorised visibility == a scalar check with math.atan2 (away from the edges)."""
    world, ref = WORLDS[key]
    view = world.view(pan)
    q = np.array([x, y])
    strict_in = in_view(q, pan, ref, tol=-1e-6)
    strict_out = not in_view(q, pan, ref, tol=1e-6)
    got = bool(view.visible(q))
    if strict_in:
        assert got
    if strict_out:
        assert not got
    assert view.visible(np.array([q, q, q])).tolist() == [got] * 3


def test_view_footprint_and_samples_inside():
    """§4.3.1: the drawn footprint and points sampled in the view lie in the view."""
    view = NAO_WORLD.view(0.7)
    rng = np.random.default_rng(5)
    pts = view.sample(rng, 500)
    assert view.visible(pts).all()
    poly = view.footprint(12)
    np.testing.assert_allclose(poly[0], poly[-1])
    r = np.hypot(poly[:, 0], poly[:, 1])
    assert np.all((r > view.near - 1e-9) & (r < view.far + 1e-9))


def test_view_bad_input():
    """Cameras that see no ground or a range inside the near limit are refused."""
    with pytest.raises(ValueError, match="sees no ground"):
        sim.World(SPL_2010, NAO_V3, camera_tilt=-0.5)
    with pytest.raises(ValueError, match="max_range"):
        sim.World(SPL_2010, NAO_V3, max_range=300.0)
    with pytest.raises(ValueError, match="robot"):
        sim.World(SPL_2010, "nao")
    with pytest.raises(ValueError, match="opening angles"):
        sim.World(SPL_2010, A_SERIES)
    with pytest.raises(ValueError, match="others"):
        sim.World(SPL_2010, NAO_V3, others=((1.0, 2.0, 3.0),))
    with pytest.raises(ValueError, match="points"):
        NAO_WORLD.view().visible([[1.0, float("nan")]])


# =========================================================================== noise-free perception


@MEDIUM
@given(pose=carpet_poses, pan=pans, key=world_keys)
def test_exact_percepts_lie_on_field_lines_and_in_view(pose, pan, key):
    """§4.3.1 (noise-free, as in fig-4-7): every line percept, taken back to the field with the
    true pose, lies on a field line and inside its segment; it is inside the view; it agrees with
    LinePercept.from_points; landmark percepts recompute to their landmark's position."""
    world, ref = WORLDS[key]
    fld = world.field
    out = sim.perceive(world, pose, pan, EXACT, np.random.default_rng(0))
    seen_lines = []
    for p in out:
        assert not p.false_positive
        if isinstance(p, LinePercept):
            q = line_points(p)
            assert all(in_view(e, pan, ref) for e in q)
            assert bool(np.all(world.view(pan).visible(q)))
            name = match_line([to_world(pose, e) for e in q], fld)
            assert name is not None, (p, pose)
            seen_lines.append(name)
            assert p.length >= 150.0 - 1e-9
            again = LinePercept.from_points(q[0], q[1])
            np.testing.assert_allclose(line_points(again)[np.argsort(line_points(again)[:, 0])],
                                       q[np.argsort(q[:, 0])], atol=1e-6)
            if p.d > 1.0:
                assert again.d == pytest.approx(p.d, abs=1e-6)
                assert abs(wrap(again.beta - p.beta)) < 1e-9
                assert again.t_min == pytest.approx(p.t_min, abs=1e-6)
                assert again.t_max == pytest.approx(p.t_max, abs=1e-6)
        else:
            assert isinstance(p, LandmarkPercept)
            q = p.distance * np.array([math.cos(p.bearing), math.sin(p.bearing)])
            assert in_view(q, pan, ref)
            w = to_world(pose, q)
            hits = [lm for lm in fld.landmarks if lm.colour == p.colour
                    and math.hypot(w[0] - lm.x, w[1] - lm.y) < 1e-6]
            assert len(hits) == 1 and hits[0].kind == p.kind
    assert len(seen_lines) == len(set(seen_lines))          # one percept per field line


@MEDIUM
@given(pose=carpet_poses, pan=pans, key=world_keys)
def test_exact_percepts_are_complete(pose, pan, key):
    """§4.3.1: what is clearly visible (by a 5-mm brute force) is reported, nothing else is."""
    world, ref = WORLDS[key]
    fld = world.field
    out = sim.perceive(world, pose, pan, EXACT, np.random.default_rng(0))
    reported = {match_line([to_world(pose, e) for e in line_points(p)], fld)
                for p in out if isinstance(p, LinePercept)}
    runs = ref_visible_runs(pose, pan, ref, fld)
    for name, run in runs.items():
        if run is None:
            assert name not in reported, name
        elif run >= 150.0 + 50.0:
            assert name in reported, (name, run)
    marks = [p for p in out if isinstance(p, LandmarkPercept)]
    expected = [lm for lm in fld.landmarks
                if in_view(to_robot(pose, (lm.x, lm.y)), pan, ref, tol=-1e-6)]
    absent = [lm for lm in fld.landmarks
              if not in_view(to_robot(pose, (lm.x, lm.y)), pan, ref, tol=1e-6)]
    assert len(expected) <= len(marks) <= len(fld.landmarks) - len(absent)


@pytest.mark.parametrize("key, pose", [
    ("nao", Pose2D(3250.0, 0.0, 0.0)),            # behind the goal line, facing the carpet edge
    ("nao", Pose2D(-500.0, 2300.0, math.pi / 2)),  # beyond the side line, facing outwards
    ("aibo", Pose2D(2690.0, 100.0, 0.0)),          # on the Aibo field's edge, facing out
])
def test_nothing_outside_the_view_is_reported(key, pose):
    """§4.3.1 limited view: a robot facing the carpet border away from the lines sees nothing."""
    world, _ = WORLDS[key]
    assert sim.perceive(world, pose, 0.0, EXACT, np.random.default_rng(1)) == ()


def test_nao_sees_lines_and_a_post_fig_4_7():
    """fig-4-7 (left): a Nao sees lines and a goal post -- with exact numbers checked by hand."""
    pose = Pose2D(1000.0, 0.0, 0.0)
    out = sim.perceive(NAO_WORLD, pose, 0.0, EXACT, np.random.default_rng(0))
    posts = {(p.colour, round(p.distance, 6), round(p.bearing, 9))
             for p in out if isinstance(p, LandmarkPercept)}
    d = math.hypot(2000.0, 700.0)
    b = math.atan2(700.0, 2000.0)
    assert posts == {("yellow", round(d, 6), round(b, 9)), ("yellow", round(d, 6), round(-b, 9))}
    lines = [p for p in out if isinstance(p, LinePercept)]
    # the penalty front (x = 2400) is 1400 mm ahead, perpendicular: d = 1400, beta = 0
    front = [p for p in lines if abs(p.d - 1400.0) < 1e-6]
    assert len(front) == 1 and abs(front[0].beta) < 1e-12


def test_aibo_sees_lines_and_the_landmark_fig_4_7():
    """fig-4-7 (right): an Aibo sees lines and a pylon."""
    log = sim.aibo_pylon_line_scenario(np.random.default_rng(0), perception=EXACT)
    kinds = [type(p).__name__ for p in log.frames[0].percepts]
    assert "LinePercept" in kinds and "LandmarkPercept" in kinds


def test_other_robots_hide_what_is_behind_them():
    """§4.3.1 objects: another robot hides a goal post and the line pieces behind it."""
    pose = Pose2D(1000.0, 0.0, 0.0)
    blocker = (2000.0, 350.0)                       # on the ray to the post (3000, 700)
    world = sim.World(SPL_2010, NAO_V3, others=(blocker,), other_radius=150.0)
    out = sim.perceive(world, pose, 0.0, EXACT, np.random.default_rng(0))
    posts = [p for p in out if isinstance(p, LandmarkPercept)]
    assert len(posts) == 1 and p_bearing_sign(posts[0]) < 0     # only the right post is left
    for p in out:
        if isinstance(p, LinePercept):
            q = line_points(p)
            for s in np.linspace(0.0, 1.0, 41):
                w = to_world(pose, q[0] + s * (q[1] - q[0]))
                assert shadow_distance(pose, w, blocker) >= 150.0 - 1e-6
    free = sim.perceive(NAO_WORLD, pose, 0.0, EXACT, np.random.default_rng(0))
    assert len([p for p in free if isinstance(p, LandmarkPercept)]) == 2


def test_a_split_line_reports_its_longest_visible_part():
    """§4.3.1: a robot in front of the penalty line splits it; the longer piece is reported.

    From (1000, 0) facing +x the line x = 2400 is seen for |y| <= 1400 tan 22.5° = 580 mm; a
    disc of radius 60 at (1700, -100) shades bearings atan2(-100, 700) +- asin(60/707), i.e.
    y in [-323, -79] on the line: pieces of 257 mm and 659 mm remain."""
    pose = Pose2D(1000.0, 0.0, 0.0)
    world = sim.World(SPL_2010, NAO_V3, others=((1700.0, -100.0),), other_radius=60.0)
    out = sim.perceive(world, pose, 0.0, EXACT, np.random.default_rng(0))
    front = [p for p in out if isinstance(p, LinePercept)
             and match_line([to_world(pose, e) for e in line_points(p)], SPL_2010)
             == "penalty yellow front"]
    assert len(front) == 1
    ys = sorted(to_world(pose, e)[1] for e in line_points(front[0]))
    b = math.atan2(-100.0, 700.0)
    h = math.asin(60.0 / math.hypot(700.0, 100.0))
    assert ys[0] == pytest.approx(1400.0 * math.tan(b + h), abs=25.0)
    assert ys[1] == pytest.approx(1400.0 * math.tan(math.radians(22.5)), abs=25.0)


def p_bearing_sign(p: LandmarkPercept) -> float:
    return math.copysign(1.0, p.bearing)


def shadow_distance(pose: Pose2D, w, c) -> float:
    """Distance of the disc centre ``c`` from the segment robot -> ``w`` (plain projection)."""
    o = np.array([pose.x, pose.y])
    seg, rel = np.asarray(w) - o, np.asarray(c) - o
    s = min(max((rel @ seg) / (seg @ seg), 0.0), 1.0)
    return float(np.hypot(*(s * seg - rel)))


def test_circle_chords_can_be_excluded():
    """§4.3.1: the centre circle's chords are reported only with include_circle."""
    pose = Pose2D(-1200.0, 0.0, 0.0)              # looking at the centre circle
    with_c = sim.perceive(NAO_WORLD, pose, 0.0, EXACT, np.random.default_rng(0))
    without = sim.perceive(NAO_WORLD, pose, 0.0, sim.SensorModel.exact(include_circle=False),
                           np.random.default_rng(0))
    circle = [ln for ln in SPL_2010.lines if ln.kind == "circle"]
    n_circle = sum(1 for p in with_c if isinstance(p, LinePercept)
                   and any(all(on_segment(to_world(pose, e), *ln.endpoints) for e in line_points(p))
                           for ln in circle))
    assert n_circle >= 2
    assert len(without) == len(with_c) - n_circle


# =========================================================================== noise


@MEDIUM
@given(pose=carpet_poses, pan=pans, key=world_keys, seed=st.integers(0, 2**32 - 1))
def test_uniform_noise_stays_within_its_bounds(pose, pan, key, seed):
    """§4.3.1 sensor noise: "uniform" errors never exceed their bounds (vs the exact percepts)."""
    world, _ = WORLDS[key]
    noise = sim.SensorNoise(model="uniform")
    exact = sim.perceive(world, pose, pan, EXACT, np.random.default_rng(seed))
    noisy = sim.perceive(world, pose, pan, sim.SensorModel(noise=noise),
                         np.random.default_rng(seed))
    assert len(exact) == len(noisy)
    for e, n in zip(exact, noisy):
        assert type(e) is type(n)
        if isinstance(e, LinePercept):
            assert abs(n.d - e.d) <= 30.0 + 0.02 * e.d + 1e-9        # documented defaults
            assert abs(wrap(n.beta - e.beta)) <= 0.05 + 1e-12
            assert abs(n.t_min - e.t_min) <= 50.0 + 1e-9
            assert abs(n.t_max - e.t_max) <= 50.0 + 1e-9
        else:
            assert n.colour == e.colour
            assert abs(n.distance - e.distance) <= 50.0 + 0.05 * e.distance + 1e-9
            assert abs(wrap(n.bearing - e.bearing)) <= 0.03 + 1e-12


def test_uniform_noise_defaults_inside_default_tolerances():
    """eq-4-12, eq-4-28: the uniform bounds lie inside the percept tolerances up to 6 m (as
    documented), the distance tolerance taken at the *measured* distance (the truth plus
    the largest error)."""
    n, t = sim.SensorNoise(model="uniform"), Tolerances()
    for d in (0.0, 3000.0, 6000.0):
        e = n.line_d_scale(d)
        assert e <= t.line_distance(max(0.0, d - e)) and e <= t.line_distance(d + e)
        e = n.landmark_d_scale(d)
        assert e <= t.landmark_distance(max(1.0, d - e))
    assert n.line_beta <= t.line_beta and n.line_t <= t.line_t
    assert n.landmark_beta <= t.landmark_beta


def test_default_tolerances_are_k_sigma_of_the_default_noise_eq_4_3():
    """eq-4-3: the default tolerances are k_sigma standard deviations of the simulator's
    default Gaussian noise, each distance tolerance growing with the distance as the noise
    does (a + b d)."""
    n, t = sim.SensorNoise(), Tolerances()
    made = Tolerances.for_noise(n, t.k_sigma)
    assert dataclasses.astuple(made) == pytest.approx(dataclasses.astuple(t), rel=1e-12)
    for d in (0.0, 1000.0, 4000.0):
        assert t.line_distance(d) == pytest.approx(t.k_sigma * n.line_d_scale(d))
        assert t.landmark_distance(d) == pytest.approx(t.k_sigma * n.landmark_d_scale(d))
    assert t.line_beta == pytest.approx(t.k_sigma * n.line_beta)
    assert t.line_t == pytest.approx(t.k_sigma * n.line_t)
    assert t.landmark_beta == pytest.approx(t.k_sigma * n.landmark_beta)
    wide = t.scaled(2.0)
    assert wide.k_sigma == 2 * t.k_sigma and wide.line_distance(500) == 2 * t.line_distance(500)


def _errors(pose, pan, perception, n_frames, seed):
    exact = sim.perceive(NAO_WORLD, pose, pan, EXACT, np.random.default_rng(0))
    rng = np.random.default_rng(seed)
    errs = {"beta": [], "t": [], "bearing": [], "dist": []}
    for _ in range(n_frames):
        noisy = sim.perceive(NAO_WORLD, pose, pan, perception, rng)
        for e, n in zip(exact, noisy):
            if isinstance(e, LinePercept):
                errs["beta"].append(wrap(n.beta - e.beta))
            else:
                errs["bearing"].append(wrap(n.bearing - e.bearing))
                errs["dist"].append((n.distance - e.distance) / (50.0 + 0.05 * e.distance))
    return {k: np.array(v) for k, v in errs.items()}


def test_gaussian_noise_has_the_documented_sigmas():
    """§4.3.1: gaussian noise: sample standard deviations match the sigmas (0.05, 0.03, scaled 1)."""
    errs = _errors(Pose2D(1000.0, 0.0, 0.0), 0.0, sim.SensorModel(), 600, 11)
    assert len(errs["beta"]) > 1000
    assert np.std(errs["beta"]) == pytest.approx(0.05, rel=0.1)
    assert abs(np.mean(errs["beta"])) < 0.01
    assert np.std(errs["bearing"]) == pytest.approx(0.03, rel=0.1)
    assert np.std(errs["dist"]) == pytest.approx(1.0, rel=0.1)


def test_misses_and_false_positives():
    """§4.3.4: detection probability drops percepts; false lines appear at the given rate,
    flagged, inside the view and at least the minimum length."""
    pose, pan = Pose2D(1000.0, 0.0, 0.0), 0.0
    n_true = len(sim.perceive(NAO_WORLD, pose, pan, EXACT, np.random.default_rng(0)))
    per = sim.SensorModel.exact(line_detection=0.5, landmark_detection=0.5, false_line_rate=2.0)
    rng = np.random.default_rng(3)
    kept, false, frames = 0, 0, 400
    view = NAO_WORLD.view(pan)
    for _ in range(frames):
        out = sim.perceive(NAO_WORLD, pose, pan, per, rng)
        for p in out:
            if p.false_positive:
                false += 1
                assert isinstance(p, LinePercept)
                assert view.visible(line_points(p)).all()
                assert p.length >= 150.0 - 1e-9
            else:
                kept += 1
    assert kept / (frames * n_true) == pytest.approx(0.5, abs=0.05)
    assert false / frames == pytest.approx(2.0, rel=0.12)


def test_false_landmarks_are_flagged():
    per = sim.SensorModel.exact(false_landmark_rate=1.0)
    out = [p for _ in range(50) for p in sim.perceive(NAO_WORLD, Pose2D(0.0, 0.0, 0.0), 0.0, per,
                                                       np.random.default_rng(_))]
    fake = [p for p in out if p.false_positive]
    assert fake and all(isinstance(p, LandmarkPercept) and p.colour in ("blue", "yellow")
                        for p in fake)


def test_noise_bad_input():
    with pytest.raises(ValueError, match="model"):
        sim.SensorNoise(model="laplace")
    with pytest.raises(ValueError, match="line_beta"):
        sim.SensorNoise(line_beta=-0.1)
    with pytest.raises(ValueError, match="line_detection"):
        sim.SensorModel(line_detection=1.5)
    with pytest.raises(ValueError, match="false_line_rate"):
        sim.SensorModel(false_line_rate=float("nan"))
    with pytest.raises(ValueError, match="rng"):
        sim.perceive(NAO_WORLD, Pose2D(0, 0, 0), 0.0, EXACT, 42)


# =========================================================================== paths


def test_circle_path_fig_4_9():
    """fig-4-9: the circle path: on the circle, equal arc steps, heading along the tangent."""
    c, r, n = np.array([-1500.0, 0.0]), 1000.0, 120
    path = sim.circle_path(c, r, n)
    pos = np.array([[f.pose.x, f.pose.y] for f in path])
    np.testing.assert_allclose(np.hypot(*(pos - c).T), r, rtol=1e-12)
    chord = 2 * r * math.sin(math.pi / n)                   # one lap in n frames
    np.testing.assert_allclose(np.hypot(*np.diff(pos, axis=0).T), chord, rtol=1e-9)
    for f in path:
        radial = math.atan2(f.pose.y - c[1], f.pose.x - c[0])
        assert abs(wrap(f.pose.alpha - radial - math.pi / 2)) < 1e-12
    cw = sim.circle_path(c, r, n, speed=50.0, clockwise=True)
    assert cw[1].pose.y < cw[0].pose.y + 1e-9 or cw[1].pose.x < cw[0].pose.x


def test_waypoint_path_steps():
    """Waypoint walks: equal steps, through the corners, facing the direction of travel."""
    path = sim.waypoint_path([(0.0, 0.0), (1000.0, 0.0), (1000.0, 500.0)], 100.0)
    pos = np.array([[f.pose.x, f.pose.y] for f in path])
    assert len(path) == 16
    np.testing.assert_allclose(np.hypot(*np.diff(pos, axis=0).T), 100.0, atol=1e-9)
    assert any(np.allclose(p, (1000.0, 0.0)) for p in pos)
    np.testing.assert_allclose(pos[-1], (1000.0, 500.0))
    assert path[0].pose.alpha == 0.0 and path[-1].pose.alpha == pytest.approx(math.pi / 2)
    with pytest.raises(ValueError, match="waypoints"):
        sim.waypoint_path([(0.0, 0.0), (0.0, 0.0)], 10.0)
    with pytest.raises(ValueError, match="step"):
        sim.waypoint_path([(0.0, 0.0), (1.0, 0.0)], 0.0)


def test_scan_on_the_spot_fig_4_11():
    """fig-4-11: the pose stays, the head pans amplitude * sin(2 pi k / period)."""
    pose = Pose2D(1800.0, -1300.0, 0.8)
    path = sim.scan_on_the_spot(pose, 50, pan_amplitude=1.0, period=20.0)
    assert all(f.pose == pose for f in path)
    np.testing.assert_allclose([f.pan for f in path],
                               [math.sin(2 * math.pi * k / 20.0) for k in range(50)], atol=1e-15)
    with pytest.raises(ValueError, match="amplitude"):
        sim.scan_on_the_spot(pose, 5, pan_amplitude=4.0)
    with pytest.raises(ValueError, match="n_frames"):
        sim.scan_on_the_spot(pose, 0)


# =========================================================================== odometry


def _run(path, odo, kidnap=None, seed=0, perception=None):
    return sim.simulate(NAO_WORLD, path, perception or EXACT, odo, np.random.default_rng(seed),
                        kidnap=kidnap)


def test_exact_odometry_composes_to_the_path_eq_A_4_eq_A_5():
    """eq-A-4, eq-A-5: without noise, prev @ increment == cur on every frame (3x3 matrices)."""
    path = sim.circle_path((-1500.0, 0.0), 1000.0, 60, pan_amplitude=0.5)
    log = _run(path, sim.OdometryNoise.exact())
    assert log.frames[0].odometry == Pose2D(0.0, 0.0, 0.0)
    for a, b in zip(log.frames, log.frames[1:]):
        m = pose_matrix(*a.truth.as_tuple()) @ pose_matrix(*b.odometry.as_tuple())
        np.testing.assert_allclose(m, pose_matrix(*b.truth.as_tuple()), atol=1e-9)
    for f, p in zip(log.frames, path):
        assert f.truth == p.pose and f.pan == p.pan


def _dead_reckon(log):
    m = pose_matrix(*log.frames[0].truth.as_tuple())
    out = [m[:2, 2].copy()]
    for f in log.frames[1:]:
        m = m @ pose_matrix(*f.odometry.as_tuple())
        out.append(m[:2, 2].copy())
    return np.array(out), m


STRAIGHT = sim.waypoint_path([(-2000.0, 0.0), (2000.0, 0.0)], 50.0)     # 81 frames along +x


def test_drift_scale_accumulates_linearly():
    """eq-A-4: a translation scale drift s makes the dead-reckoned distance (1 + s) times the true."""
    log = _run(STRAIGHT, sim.OdometryNoise.exact(drift_scale=0.1))
    pos, _ = _dead_reckon(log)
    travelled = 50.0 * np.arange(len(STRAIGHT))
    np.testing.assert_allclose(pos[:, 0], -2000.0 + 1.1 * travelled, atol=1e-9)
    np.testing.assert_allclose(pos[:, 1], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.hypot(*(pos - log.truth[:, :2]).T), 0.1 * travelled, atol=1e-9)


def test_drift_angle_turns_the_dead_reckoned_line():
    """A drift angle theta: dead reckoning runs straight at angle theta, error 2 sin(theta/2) L."""
    th = 0.05
    log = _run(STRAIGHT, sim.OdometryNoise.exact(drift_angle=th))
    pos, _ = _dead_reckon(log)
    travelled = 50.0 * np.arange(len(STRAIGHT))
    np.testing.assert_allclose(pos, np.column_stack((-2000.0 + travelled * math.cos(th),
                                                     travelled * math.sin(th))), atol=1e-8)
    np.testing.assert_allclose(np.hypot(*(pos - log.truth[:, :2]).T),
                               2 * math.sin(th / 2) * travelled, atol=1e-8)


def test_drift_turn_bends_the_dead_reckoned_path():
    """A heading drift kappa per mm: after n steps of L the heading is n kappa L and the position
    the geometric sum L sum_k (cos k kappa L, sin k kappa L)."""
    kappa, step = 2e-4, 50.0
    log = _run(STRAIGHT, sim.OdometryNoise.exact(drift_turn=kappa))
    pos, m = _dead_reckon(log)
    n = len(STRAIGHT) - 1
    ang = kappa * step * np.arange(n)
    np.testing.assert_allclose(pos[-1], (-2000.0 + step * np.cos(ang).sum(), step * np.sin(ang).sum()),
                               atol=1e-8)
    assert wrap(math.atan2(m[1, 0], m[0, 0]) - n * kappa * step) == pytest.approx(0.0, abs=1e-12)


def test_measure_odometry_follows_the_documented_formula():
    """The slip and drift formula of OdometryNoise, recomputed with the same four draws."""
    noise = sim.OdometryNoise(slip_translation=0.1, slip_rotation=0.2, slip_turn=1e-3,
                              drift_scale=0.05, drift_angle=0.1, drift_turn=2e-4)
    inc = Pose2D(40.0, -10.0, 0.03)
    got = sim.measure_odometry(inc, noise, np.random.default_rng(9))
    nx, ny, na, nb = np.random.default_rng(9).standard_normal(4)
    L = math.hypot(40.0, -10.0)
    dx, dy = 40.0 * (1 + 0.1 * nx), -10.0 * (1 + 0.1 * ny)
    da = 0.03 * (1 + 0.2 * na) + 1e-3 * L * nb
    c, s = math.cos(0.1), math.sin(0.1)
    want = (1.05 * (c * dx - s * dy), 1.05 * (s * dx + c * dy), da + 2e-4 * L)
    np.testing.assert_allclose(got.as_tuple(), want, rtol=1e-12, atol=1e-12)


def test_slip_is_proportional_and_unbiased():
    """Slip: measured dx / true dx has mean 1 and standard deviation slip_translation."""
    noise = sim.OdometryNoise(slip_translation=0.1, slip_rotation=0.0, slip_turn=0.0)
    rng = np.random.default_rng(2)
    ratios = np.array([sim.measure_odometry(Pose2D(50.0, 0.0, 0.0), noise, rng).x / 50.0
                       for _ in range(3000)])
    assert ratios.mean() == pytest.approx(1.0, abs=0.01)
    assert ratios.std() == pytest.approx(0.1, rel=0.08)
    still = sim.measure_odometry(Pose2D(0.0, 0.0, 0.0), noise, rng)
    assert still == Pose2D(0.0, 0.0, 0.0)                  # no motion, no slip


def test_odometry_bad_input():
    with pytest.raises(ValueError, match="drift_scale"):
        sim.OdometryNoise(drift_scale=-1.0)
    with pytest.raises(ValueError, match="slip_translation"):
        sim.OdometryNoise(slip_translation=-0.1)
    with pytest.raises(ValueError, match="true_increment"):
        sim.measure_odometry((1.0, 0.0, 0.0), sim.OdometryNoise(), np.random.default_rng(0))


# =========================================================================== kidnapping


def test_kidnap_jump_is_not_in_the_odometry():
    """§4.2.3 kidnapped robot: the truth jumps at the frame, the odometry increment does not."""
    path = sim.circle_path((-1500.0, 0.0), 1000.0, 80)
    target = Pose2D(1500.0, -500.0, 1.0)
    log = _run(path, sim.OdometryNoise.exact(), kidnap=[sim.Kidnap(40, target)])
    fr = log.frames
    assert [f.kidnapped for f in fr] == [k == 40 for k in range(80)]
    assert fr[40].truth == target
    assert fr[40].odometry.isclose(relative_motion(path[39].pose, path[40].pose), atol=1e-9)
    jump = relative_motion(fr[39].truth, fr[40].truth)
    assert math.hypot(jump.x, jump.y) > 1000.0
    for j in range(1, 80):
        if j == 40:
            continue
        m = pose_matrix(*fr[j - 1].truth.as_tuple()) @ pose_matrix(*fr[j].odometry.as_tuple())
        np.testing.assert_allclose(m, pose_matrix(*fr[j].truth.as_tuple()), atol=1e-8)
    for j in range(40):
        assert fr[j].truth == path[j].pose


def test_random_kidnap_lands_on_the_field():
    """§4.2.3: a kidnap to a random pose (a frame number or {frame: None}) lands inside the lines."""
    path = sim.circle_path((-1500.0, 0.0), 1000.0, 30)
    for spec in ([10], {10: None}):
        log = _run(path, sim.OdometryNoise.exact(), kidnap=spec, seed=4)
        t = log.frames[10].truth
        assert log.frames[10].kidnapped
        assert abs(t.x) <= 3000.0 and abs(t.y) <= 2000.0
        assert not t.isclose(path[10].pose, atol=1.0)
    with pytest.raises(ValueError, match="kidnap frame"):
        _run(path, sim.OdometryNoise.exact(), kidnap=[30])
    with pytest.raises(ValueError, match="frame"):
        sim.Kidnap(0)


def test_kidnap_scenario():
    """§4.2.3: the kidnap scenario jumps at frame 150 to the mirrored circle."""
    log = sim.kidnap_scenario(np.random.default_rng(0), n_frames=200, kidnap_frame=150)
    assert [k for k, f in enumerate(log.frames) if f.kidnapped] == [150]
    assert log.frames[150].truth == Pose2D(1500.0, 1000.0, math.pi)
    after = log.truth[150:, :2]
    np.testing.assert_allclose(np.hypot(after[:, 0] - 1500.0, after[:, 1]), 1000.0, atol=1e-6)


# =========================================================================== simulate, scenarios


def test_same_seed_same_log_different_seeds_differ():
    """§4.3.1 reproducibility: the same seed gives an identical log, another seed another."""
    a = sim.circle_scenario(np.random.default_rng(7), n_frames=40)
    b = sim.circle_scenario(np.random.default_rng(7), n_frames=40)
    c = sim.circle_scenario(np.random.default_rng(8), n_frames=40)
    assert a == b
    assert a.frames != c.frames
    assert a.metadata["rng_state"] != c.metadata["rng_state"]
    # the recorded state reproduces the run
    g = np.random.default_rng()
    g.bit_generator.state = a.metadata["rng_state"]
    assert sim.circle_scenario(g, n_frames=40) == a


def test_odometry_noise_does_not_change_the_percepts():
    """Separate random streams: the same seed gives the same percepts whatever the odometry noise."""
    path = sim.circle_path((-1500.0, 0.0), 1000.0, 30)
    a = sim.simulate(NAO_WORLD, path, sim.SensorModel(), sim.OdometryNoise.exact(),
                     np.random.default_rng(1))
    b = sim.simulate(NAO_WORLD, path, sim.SensorModel(), sim.OdometryNoise(slip_translation=0.3),
                     np.random.default_rng(1))
    assert [f.percepts for f in a.frames] == [f.percepts for f in b.frames]
    assert [f.odometry for f in a.frames] != [f.odometry for f in b.frames]


def test_log_metadata_and_times():
    log = sim.circle_scenario(np.random.default_rng(0), n_frames=10)
    m = log.metadata
    assert m["field"] == "spl" and m["robot"] == "nao" and m["version"] == 1
    assert "fig-4-9" in m["description"]
    np.testing.assert_allclose([f.time for f in log.frames], np.arange(10) / 30.0)


def test_circle_scenario_fig_4_9():
    """fig-4-9 (§4.3.2): one lap of a 1 m circle around (-1500, 0); lines seen on every frame."""
    log = sim.circle_scenario(np.random.default_rng(0), n_frames=60)
    pos = log.truth[:, :2]
    np.testing.assert_allclose(np.hypot(pos[:, 0] + 1500.0, pos[:, 1]), 1000.0, atol=1e-9)
    assert all(f.lines for f in log.frames)
    assert np.ptp(log.pans) > 0.5


def test_aibo_pylon_line_scenario_fig_4_10():
    """fig-4-10 (§4.3.3): the Aibo sees exactly one pylon and (exactly, without noise) one line."""
    log = sim.aibo_pylon_line_scenario(np.random.default_rng(0), n_frames=3)
    for f in log.frames:
        assert len(f.landmarks) == 1 and f.landmarks[0].kind == "pylon"
        assert len(f.lines) >= 1
    exact = sim.aibo_pylon_line_scenario(np.random.default_rng(0), perception=EXACT)
    (f,) = exact.frames
    assert [p.colour for p in f.landmarks] == ["yellow-pink"]
    assert len(f.lines) == 1
    name = match_line([to_world(f.truth, e) for e in line_points(f.lines[0])], AIBO_2005)
    assert name == "boundary top"                          # the side line the pylon stands on
    # and the pylon is 873 mm away: sqrt(350^2 + 800^2), straight ahead
    assert f.landmarks[0].distance == pytest.approx(math.hypot(350.0, 800.0), rel=1e-12)
    assert abs(f.landmarks[0].bearing) < 1e-12


def test_nao_goal_scan_scenario_fig_4_11():
    """fig-4-11 (§4.3.4): on the spot beside the goal, head scanning; goal posts, penalty lines
    and false lines appear one after the other."""
    log = sim.nao_goal_scan_scenario(np.random.default_rng(0), n_frames=160)
    assert len({f.truth for f in log.frames}) == 1
    assert np.max(np.abs(log.pans)) == pytest.approx(1.0, abs=0.01)
    false = [p for f in log.frames for p in f.percepts if p.false_positive]
    assert false and all(isinstance(p, LinePercept) for p in false)
    posts = [p for f in log.frames for p in f.landmarks if not p.false_positive]
    assert posts and {p.colour for p in posts} == {"yellow"}
    # not everything at once: some frames without posts, some with
    with_posts = [bool(f.landmarks) for f in log.frames]
    assert any(with_posts) and not all(with_posts)
    exact = sim.nao_goal_scan_scenario(np.random.default_rng(0), n_frames=160, perception=EXACT,
                                       false_line_rate=0.0)
    names = {match_line([to_world(f.truth, e) for e in line_points(p)], SPL_2010)
             for f in exact.frames for p in f.lines}
    assert {"penalty yellow front", "penalty yellow right"} <= names


def test_simulate_bad_input():
    path = sim.circle_path((0.0, 0.0), 500.0, 5)
    with pytest.raises(ValueError, match="path"):
        sim.simulate(NAO_WORLD, [], EXACT, sim.OdometryNoise(), np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"path\[0\]"):
        sim.simulate(NAO_WORLD, [Pose2D(0, 0, 0)], EXACT, sim.OdometryNoise(),
                     np.random.default_rng(0))
    with pytest.raises(ValueError, match="rng"):
        sim.simulate(NAO_WORLD, path, EXACT, sim.OdometryNoise(), 0)
    with pytest.raises(ValueError, match="odometry_noise"):
        sim.simulate(NAO_WORLD, path, EXACT, None, np.random.default_rng(0))
    with pytest.raises(ValueError, match="kidnap"):
        sim.simulate(NAO_WORLD, path, EXACT, sim.OdometryNoise(), np.random.default_rng(0),
                     kidnap="frame 3")
