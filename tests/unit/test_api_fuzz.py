"""The public API refuses what is not valid input, by name (issue 10) -- a walk over ``__all__``.

For every module of :mod:`worldmodel` (the subpackage :mod:`worldmodel.constraints` and its
modules included; the exempt modules are listed in :data:`EXEMPT_MODULES` with the reason)
every callable of ``__all__`` -- functions, classes' constructors, their class methods, and
the public methods and properties of instances built from examples -- is first called
*validly*, with example arguments from the registry below (looked up by the callable, then by
the parameter's name; parameters with a default keep it). That call must not raise, except a
documented domain error of :mod:`worldmodel.core.exceptions`, and every float in its result must
be finite.

Then, one parameter at a time, the example is replaced by a bad value: NaN, +-inf, the
largest and the smallest floats, bools, numeric strings, bytes, integers beyond the float
range, complex numbers, None, ragged, empty, wrongly shaped arrays and arrays holding NaN,
bools or strings, negative and zero sizes, the example with one entry too few, an extra axis,
or scaled to 1.7e308 -- an exhaustive sweep over :data:`BAD` -- and, drawn by hypothesis, any
float (NaN and infinities included) and integers up to 10**400. Each call must

* raise a ``ValueError`` or ``TypeError`` whose message names the parameter (as a word;
  :data:`ALIASES` lists the few names a message spells differently), or
* raise a documented domain error (a class of :mod:`worldmodel.core.exceptions`), or
* return a result in which every float is finite (:data:`ALLOW_INF` lists the callables
  whose documented result may be infinite, e.g. the universe box);

never an error from inside numpy or Python (``IndexError``, ``ZeroDivisionError``,
``OverflowError``, numpy's "inhomogeneous shape", ...), a NaN, or a hang (each call runs
under a ``signal`` timer of :data:`TIMEOUT` seconds).

New public functions are covered automatically: a parameter without a default that the
registry cannot fill makes :func:`test_registry_covers_every_callable` fail until it gets an
example or an entry in the exemption table :data:`EXEMPT` (with the reason).
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import functools
import importlib
import inspect
import math
import pkgutil
import re
import signal
import typing
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import worldmodel
from worldmodel.core import exceptions

# =========================================================================== what is walked

#: modules not walked, and why
EXEMPT_MODULES = {
    "worldmodel.localization.constraint_kernels": "compiled numba kernels validate nothing by design; the public "
                              "functions that call them (localization) validate first",
    "worldmodel.localization.particle_kernels": "compiled numba kernels validate nothing by design; "
                                   "particles.ParticleFilter validates first",
    "worldmodel.core.validation": "the argument checks themselves (a ValueError naming the "
                                  "argument is their result); every public function that uses "
                                  "them is walked",
    "worldmodel.core.lazy": "the subpackages' on-demand import (PEP 562): takes the package's "
                            "own __name__ and __all__, no user input",
    "worldmodel.core.jit": "the numba options and the njit decorator of the compiled kernels",
    "worldmodel.plotting": "drawing helpers for the book's figures (matplotlib); not a "
                           "computational API",
    "worldmodel.book": "the chapters' tooling (glue for the site, progress bars); not a "
                       "computational API, covered by test_book.py",
    "worldmodel.simulation.logs": "covered by its own tests (test_logs.py, test_logs_corrupt.py)",
}

#: callables (``module.qualname`` without ``worldmodel.``) not called, and why
EXEMPT = {
    "core.field.landmark_colour": "an argument check like core.validation's (its first "
                                  "argument is the name it reports); walked through the field's "
                                  "landmarks and localization.percepts, which call it",
    # abstract or structural types
    "constraints.sets.Constraint": "abstract base class; its methods are walked on every "
                                   "concrete subclass",
    # the constraint protocol's unchecked hot path (the checked forms distance, contains,
    # sample are walked); propagation and measures call these on validated arrays
    **{f"constraints.sets.{c}.{m}": "unchecked protocol method on validated arrays "
       "(documented so); the checked form is walked"
       for c in ("UnionConstraint", "BoxConstraint", "RingConstraint", "DiscConstraint",
                 "HalfPlaneConstraint", "HyperplaneConstraint", "SegmentConstraint",
                 "PointConstraint", "SetConstraint")
       for m in ("distance_unchecked", "contains_unchecked", "min_linear")},
    "constraints.sets.ConstraintNet.distance_unchecked": "unchecked protocol method on "
        "validated arrays (documented so); the checked form is walked",
    "simulation.harness.Locator": "a typing.Protocol (what replay() drives); no behaviour",
    "localization.percepts.Percept": "a typing.Union alias of LinePercept and LandmarkPercept",
    # result records: built by the package from validated values and returned; their
    # methods and properties are walked on real results (see INSTANCES)
    "vision.reference.BallObservation": "result record (NamedTuple) of ball_observation",
    "vision.reference.NeckSolution": "result record (NamedTuple) of tilt_from_neck",
    "constraints.measures.IKResult": "result record (NamedTuple) of inconsistency",
    "constraints.propagation.MCIResult": "result record (tuple) of mci",
    "vision.error_analysis.MaxDeviation": "result record of max_intercept_deviation",
    "vision.error_analysis.PixelSensitivity": "result record of pixel_sensitivity",
    "simulation.harness.Replay": "result record of replay",
    **{f"vision.render.{n}": "result record of render (ground truth)" for n in (
        "PointTruth", "BallTruth", "PostTruth", "RobotTruth", "LineTruth", "Truth",
        "Rendering")},
    **{f"vision.detection.{n}": "result record of a detector" for n in (
        "BallDetection", "DetectedLine", "DetectedCorner", "GridDetection", "PostDetection",
        "RobotDetection")},
    "vision.measurements.HorizonEstimate": "result record of horizon_from_posts",
    "vision.walk.WalkTrace": "result record of walk",
    "further.joint_models.WindowResult": "result record of window_models",
    "further.joint_models.JointRun": "result record of joint_run",
    "further.tuning.TuneResult": "result record of tune",
    "further.solver_comparison.ExactEstimate": "result record of exact_samples",
    "further.solver_comparison.plot_summary": "draws a matplotlib figure of a study's summary "
                                              "(as worldmodel.plotting); not a computational API",
    "simulation.harness.Summary": "result record of summarize",
    "simulation.harness.SpeedCoverage": "result record of speed_coverage",
    "localization.constraint_locator.IntegrationResult": "result record of consistent_integration",
    "localization.constraint_locator.StepInfo": "result record of ConstraintLocator.step (locator.info)",
    "localization.percept_constraints.LineRegionSide": "result record of line_position_region",
    # unchecked by design: the one angle wrap of the compiled kernels and of the hot paths
    "core.geometry.wrap_scalar": "plain math code that box_kernels and particle_kernels compile "
                            "(numba): no checks inside; geometry.normalize_angle is the checked "
                            "form",
    "core.geometry.wrap_angle": "the unchecked vectorised wrap of the hot paths (documented so); "
                           "geometry.normalize_angle is the checked form",
    "localization.constraint_locator.point_filter_reference": "the numpy reference of the "
        "compiled point filter on its raw arrays (unchecked by design, as the kernel); "
        "test_box_kernels.py compares the two frame by frame",
    "core.geometry.cos_range": "the unchecked vectorised cosine range of the hot paths "
                               "(documented so); its callers validate the intervals",
    "core.geometry.cos_range_scalar": "plain math code the compiled kernels take (numba): no "
                                      "checks inside",
    "localization.percept_constraints.line_side_ranges": "the unchecked (4.28)-(4.30) step "
        "of line_boxes and of further.refinement, which validate the percept first",
    "localization.percept_constraints.line_rectangle_corners": "the unchecked corner map of "
        "line_boxes and of further.refinement, which validate first",
    "constraints.intervals.as_box_union": "an argument check itself (its ValueError naming "
                                          "the argument is its result; test_intervals.py)",
    # callables that take callables: their arguments are functions of the caller's; the
    # registry gives valid ones, but a bad *function* cannot be told from a good one before
    # it is called -- the returned closures are walked through the functions that use them
    "constraints.propagation.select_round_robin": "a selection function handed to bscp "
                                                  "(walked through bscp)",
    "constraints.propagation.stop_when_unchanged": "a stop function handed to bscp (walked "
                                                   "through bscp)",
}

#: callables whose documented result may hold +-inf (never NaN), and why
ALLOW_INF = {
    "constraints.intervals.BoxUnion.universe": "the universe U may be unbounded (Algorithm 2's D <- U)",
    "localization.constraint_locator.idr": "(4.35) with no consistent percept: inf by definition",
}
for _c in ("HalfPlaneConstraint", "HyperplaneConstraint"):
    ALLOW_INF[f"constraints.sets.{_c}.bounding_box"] = "an unbounded set's bounding box"

#: callables whose documented result may hold NaN (never inf), and why
ALLOW_NAN = {
    **{f"vision.experiments.{n}": "NaN marks a frame whose ray misses the ground "
       "(documented)" for n in ("size_and_bearing", "corner_run", "robot_distances",
                                "neck_play_distances", "grid_cells")},
    "further.inconsistency.inconsistency_run": "NaN shares where a log has no frame before "
                                               "or after the kidnapping (documented)",
    "further.inconsistency.summarize_inconsistency": "NaN where no run recovered or had no "
                                                     "such percepts (documented)",
}

#: (callable, parameter) -> the names its messages use for the parameter
ALIASES = {
    ("vision.camera.pixel_to_camera", "vv"): ("v",),
    ("vision.camera.pixel_to_camera_printed", "vv"): ("v",),
    ("vision.reference.corner_decomposition", "vv"): ("v",),
}

#: seconds a single call may take before it counts as a hang
TIMEOUT = 20.0


def _public_modules() -> list[str]:
    names = []
    for info in pkgutil.walk_packages(worldmodel.__path__, "worldmodel."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue
        if not any(info.name == m or info.name.startswith(m + ".") for m in EXEMPT_MODULES):
            names.append(info.name)
    return sorted(names)


def _short(obj: Any) -> str:
    return f"{obj.__module__}.{obj.__qualname__}".removeprefix("worldmodel.")


@dataclasses.dataclass
class Target:
    """One callable to walk: ``key`` names it, ``make`` returns the callable itself (a fresh
    bound method for instance methods), ``sig`` its signature (``self`` dropped)."""

    key: str
    make: Callable[[], Callable[..., Any]]
    sig: inspect.Signature | None
    kind: str                      # "function", "class", "classmethod", "method", "property"
    owner: str | None = None       # the class key of methods and properties


def _is_package_class(obj: Any) -> bool:
    return inspect.isclass(obj) and obj.__module__.startswith("worldmodel.")


def _class_members(cls: type) -> Iterator[tuple[str, Any, type]]:
    """Public members defined by ``cls`` or its package base classes (not object's)."""
    seen: set[str] = set()
    for base in cls.__mro__:
        if not base.__module__.startswith("worldmodel."):
            continue
        for name, attr in vars(base).items():
            if name.startswith("_") or name in seen:
                continue
            seen.add(name)
            yield name, attr, base


@functools.cache
def targets() -> tuple[Target, ...]:
    out: list[Target] = []
    seen: set[str] = set()
    for modname in _public_modules():
        mod = importlib.import_module(modname)
        assert hasattr(mod, "__all__"), f"{modname} has no __all__"
        for name in mod.__all__:
            obj = getattr(mod, name)
            if isinstance(obj, type(typing.Union[int, str])) or typing.get_origin(obj) is not None:
                key = f"{modname.removeprefix('worldmodel.')}.{name}"
                if key not in seen:
                    seen.add(key)
                    out.append(Target(key, lambda: None, None, "alias"))
                continue
            if not callable(obj) or not hasattr(obj, "__qualname__"):
                continue                                  # constants, data
            key = _short(obj)
            if key in seen:
                continue                                  # re-exported elsewhere
            seen.add(key)
            if inspect.isclass(obj):
                if issubclass(obj, BaseException):
                    continue                              # the documented errors themselves
                out.append(Target(key, lambda obj=obj: obj, _signature(obj), "class"))
                for mname, attr, base in _class_members(obj):
                    mkey = f"{key}.{mname}"
                    if isinstance(attr, (classmethod, staticmethod)):
                        out.append(Target(mkey, lambda obj=obj, m=mname: getattr(obj, m),
                                          _signature(getattr(obj, mname)), "classmethod", key))
                    elif inspect.isfunction(attr):
                        out.append(Target(mkey, lambda key=key, m=mname: getattr(instance(key), m),
                                          _signature(attr, drop_self=True), "method", key))
                    elif isinstance(attr, property):
                        out.append(Target(mkey, lambda key=key, m=mname:
                                          (lambda: getattr(instance(key), m)),
                                          inspect.Signature(), "property", key))
            else:
                out.append(Target(key, lambda obj=obj: obj, _signature(obj), "function"))
    return tuple(out)


def _signature(obj: Any, drop_self: bool = False) -> inspect.Signature | None:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return None
    if drop_self:
        params = list(sig.parameters.values())[1:]
        sig = sig.replace(parameters=params)
    return sig


# =========================================================================== the registry

from worldmodel import constraints as cs
from worldmodel.core import validation, field as fld, geometry as geo
from worldmodel.localization import (
    constraint_locator as loc, particle_filter as pt, percept_constraints as pc, percepts as pp,
)
from worldmodel.simulation import harness as ex, simulator as sim
from worldmodel.vision import (
    camera as cam_mod, error_analysis as ea, detection, measurements, reference as ref, render as rnd, robots, walk as wk,
)
from worldmodel.constraints.intervals import BoxUnion

SPL = fld.SPL_2010
NAO = robots.NAO_V3
AIBO = robots.AIBO_ERS7


@functools.cache
def _scene() -> Any:
    """The Aibo at the centre spot of its field facing the blue goal, a grid, a ball and a
    robot before it (robot frame = field frame turned by pi)."""
    import dataclasses as dc
    base = rnd.Scene.from_field(fld.AIBO_2005, goal_height=300.0, post_width=50.0)
    return dc.replace(base, balls=(rnd.Ball(-1100.0, 50.0, 45.0),),
                      robots=(rnd.Robot(-1400.0, 420.0, heading=-0.29),),
                      grids=(rnd.Grid(-350.0, 400.0, nx=3, ny=4, heading=math.pi),))


@functools.cache
def _rendering() -> Any:
    return rnd.render(AIBO.camera(tilt=0.14), _scene(), rng=np.random.default_rng(3),
                      pose=geo.Pose2D(0.0, 0.0, math.pi), noise=4.0)


def _image() -> np.ndarray:
    return _rendering().image.copy()


def _trace() -> Any:
    return wk.walk(wk.AIBO, wk.AIBO_WALKING, duration=1.0, fps=10.0,
                   rng=np.random.default_rng(4))


def _camera() -> Any:
    return NAO.camera(tilt=0.3)


def _box3() -> BoxUnion:
    return BoxUnion.box([-500.0, -400.0, -0.5], [500.0, 400.0, 0.5])


def _box2() -> BoxUnion:
    return BoxUnion(np.array([[[0.0, 1.0], [0.0, 1.0]], [[0.5, 2.0], [0.25, 1.5]]]))


def _line_percept() -> Any:
    return pp.LinePercept(800.0, 0.3, -400.0, 300.0)


def _landmark_percept() -> Any:
    return pp.LandmarkPercept("yellow", 2500.0, 0.2)


def _percepts() -> list[Any]:
    return [_line_percept(), _landmark_percept()]


def _corner_pixels() -> np.ndarray:
    """A right-angled corner at (1000, 0) seen by the Nao at tilt 0.4 (the book's example)."""
    cam = NAO.camera(tilt=0.4)
    p1, p2, p3 = ref.order_corner_points([1000.0, 0.0], [800.0, 200.0], [800.0, -200.0])
    return cam.project(np.array([[*p1, 0.0], [*p2, 0.0], [*p3, 0.0]]))


def _log() -> Any:
    return sim.circle_scenario(np.random.default_rng(1), 3)


def _replay() -> Any:
    return ex.replay(_log(), ex.DeadReckoning(geo.Pose2D(-1500.0, -1000.0, 0.0)))


def _net() -> Any:
    return cs.ConstraintNet([cs.DiscConstraint((0.0, 0.0), 1.0),
                             cs.BoxConstraint([0.0, -0.5], [2.0, 0.5])])


def _locator() -> Any:
    return loc.ConstraintLocator(SPL)


def _filter() -> Any:
    return pt.ParticleFilter(SPL, 30, rng=np.random.default_rng(2))


def _world() -> Any:
    return sim.World()


def _ball_grid() -> Any:
    from worldmodel.further import joint_models as jm
    return jm.BallGrid((-1000.0, 1000.0), (-500.0, 500.0), 50.0)


#: examples by parameter name (a factory each: mutable arguments are made afresh)
EXAMPLES: dict[str, Callable[[], Any]] = {
    "rng": lambda: np.random.default_rng(0),
    "camera": _camera,
    "intrinsics": lambda: NAO.intrinsics(),
    "field": lambda: SPL,
    "tol": lambda: pp.Tolerances(),
    "world": _world,
    "perception": lambda: sim.SensorModel(),
    "odometry": lambda: geo.Pose2D(50.0, 5.0, 0.05),
    "odometry_noise": lambda: sim.OdometryNoise(),
    "noise": lambda: sim.OdometryNoise(),
    "true_increment": lambda: geo.Pose2D(50.0, 5.0, 0.05),
    "percepts": _percepts,
    "percept": _line_percept,
    "pose": lambda: geo.Pose2D(100.0, -200.0, 0.3),
    "p": lambda: geo.Pose2D(100.0, -200.0, 0.3),
    "q": lambda: geo.Pose2D(150.0, -180.0, 0.4),
    "boxes": _box3,
    "prediction": _box3,
    "constraints": lambda: [BoxUnion.box([-100.0, -100.0, -0.2], [100.0, 100.0, 0.2])],
    "domain": lambda: SPL.domain,
    "angle": lambda: 0.3,
    "alpha": lambda: 0.3,
    "beta": lambda: 0.2,
    "gamma": lambda: 0.1,
    "delta": lambda: 0.2,
    "x": lambda: 1.0,
    "y": lambda: 2.0,
    "h": lambda: 460.0,
    "H": lambda: 800.0,
    "d": lambda: 2000.0,
    "f": lambda: 3.5,
    "fx": lambda: 500.0,
    "fy": lambda: 500.0,
    "rho": lambda: 32.5,
    "height": lambda: 460.0,
    "tilt": lambda: 0.3,
    "roll": lambda: 0.05,
    "pixels": lambda: np.array([[320.0, 400.0], [100.0, 300.0]]),
    "points": lambda: np.array([[1.0, 2.0], [3.0, 4.0]]),
    "points_robot": lambda: np.array([[1000.0, 100.0, 0.0], [2000.0, -300.0, 50.0]]),
    "points_camera": lambda: np.array([[1.0, 0.1, -0.2], [2.0, 0.0, 0.3]]),
    "weights": lambda: np.array([0.2, 0.3, 0.5]),
    "angles": lambda: np.array([0.1, 0.2, -0.1]),
    "net": _net,
    "log": _log,
    "locator": lambda: ex.DeadReckoning(geo.Pose2D(-1500.0, -1000.0, 0.0)),
    "n_frames": lambda: 3,
    "key": lambda: "nao",
    "measure": lambda: "area",
    "image": _image,
}

#: examples for one callable, by parameter (override EXAMPLES)
OVERRIDES: dict[str, dict[str, Callable[[], Any]]] = {
    # the helpers the modules share (public: no module imports another's private names)
    "constraints.sets.net_bounds": {"bounds": lambda: [[-3.0, 3.0], [-3.0, 3.0]]},
    # camera
    "vision.camera.CameraIntrinsics": {"width": lambda: 640, "height": lambda: 480, "fx": lambda: 500.0,
                                "fy": lambda: 500.0, "cx": lambda: 320.0, "cy": lambda: 240.0},
    "vision.camera.CameraIntrinsics.from_fov": {"width": lambda: 640, "height": lambda: 480,
                                         "fov_h": lambda: 0.8, "fov_v": lambda: 0.6},
    "vision.camera.Camera": {"pose": lambda: cam_mod.CameraPose(460.0, 0.3)},
    "vision.camera.Camera.with_pose": {"**": lambda: {"tilt": 0.2, "height": 400.0}},
    "vision.camera.pinhole_project": {"point_camera": lambda: np.array([[1.0, 0.2, -0.1]])},
    "vision.camera.pixel_to_camera": {"u": lambda: 100.0, "vv": lambda: 200.0, "cx": lambda: 320.0,
                               "cy": lambda: 240.0, "dx": lambda: 0.002, "dy": lambda: 0.002},
    "vision.camera.pixel_to_camera_printed": {"u": lambda: 100.0, "vv": lambda: 200.0,
                                       "cx": lambda: 320.0, "cy": lambda: 240.0,
                                       "dx": lambda: 0.002, "dy": lambda: 0.002},
    "vision.camera.ground_intersection": {"omega": lambda: np.array([0.0, 0.0, 460.0]),
                                   "rotation": lambda: _camera().rotation,
                                   "p_tilde": lambda: np.array([[1.0, 0.0, -0.3]])},
    "vision.camera.horizon_plane": {"origin": lambda: np.array([0.0, 0.0, 460.0])},
    # geometry
    "core.geometry.rotation_xyz": {"alpha": lambda: 0.1, "beta": lambda: 0.2, "gamma": lambda: 0.3},
    "core.geometry.homogeneous": {"rotation": lambda: np.eye(3),
                             "translation": lambda: np.array([1.0, 2.0, 3.0])},
    "core.geometry.camera_transform_printed": {"rotation": lambda: np.eye(3),
                                          "omega": lambda: np.array([0.0, 0.0, 460.0])},
    "core.geometry.camera_transform": {"rotation_camera_to_robot": lambda: np.eye(3),
                                  "omega": lambda: np.array([0.0, 0.0, 460.0])},
    "core.geometry.transform_points": {"matrix": lambda: np.eye(4),
                                  "points": lambda: np.array([[1.0, 2.0, 3.0]])},
    "core.geometry.Pose2D": {"x": lambda: 1.0, "y": lambda: 2.0, "alpha": lambda: 0.3},
    "core.geometry.Pose2D.from_matrix": {"matrix": lambda: geo.Pose2D(1.0, 2.0, 0.3).matrix()},
    "core.geometry.Pose2D.isclose": {"other": lambda: geo.Pose2D(1.0, 2.0, 0.3)},
    # intervals
    "constraints.intervals.BoxUnion": {"bounds": lambda: _box2().bounds.copy()},
    "constraints.intervals.BoxUnion.box": {"lower": lambda: [0.0, 0.0], "upper": lambda: [1.0, 2.0]},
    "constraints.intervals.BoxUnion.universe": {"lower": lambda: [-np.inf, 0.0], "upper": lambda: [np.inf, 1.0]},
    "constraints.intervals.BoxUnion.empty": {"k": lambda: 2},
    "constraints.intervals.BoxUnion.from_boxes": {"boxes": lambda: [([0.0, 0.0], [1.0, 1.0]), _box2()]},
    "constraints.intervals.BoxUnion.contains": {"points": lambda: np.array([[0.5, 0.5], [3.0, 3.0]])},
    "constraints.intervals.BoxUnion.intersect": {"other": _box2},
    "constraints.intervals.BoxUnion.union": {"other": _box2},
    "constraints.intervals.BoxUnion.soft_cut": {"other": _box2, "lam": lambda: 0.3},
    "constraints.intervals.BoxUnion.project": {"var": lambda: 1},
    "constraints.intervals.BoxUnion.translate": {"offset": lambda: [1.0, -2.0]},
    "constraints.intervals.BoxUnion.scale_about_centre": {"factor": lambda: 1.5},
    "constraints.intervals.BoxUnion.enlarge": {"margin": lambda: 0.1},
    "constraints.intervals.BoxUnion.merge": {"delta": lambda: 1.2},
    "constraints.intervals.hull_union": {"a": _box2, "b": _box2},
    "constraints.intervals.merge_condition": {"a": _box2, "b": _box2, "delta": lambda: 1.2},
    "constraints.intervals.enlargement_factor": {"a": _box2, "b": _box2},
    "constraints.intervals.caption_factor": {"a": _box2, "b": _box2},
    "constraints.intervals.algorithm3_printed": {"boxes": _box2, "delta": lambda: 1.2},
    # constraints
    "constraints.sets.UnionConstraint": {"boxes": _box2},
    "constraints.sets.BoxConstraint": {"lower": lambda: [0.0, 0.0], "upper": lambda: [1.0, 2.0]},
    "constraints.sets.RingConstraint": {"centre": lambda: [0.0, 0.0], "r_in": lambda: 1.0,
                                        "r_out": lambda: 2.0},
    "constraints.sets.DiscConstraint": {"centre": lambda: [0.0, 0.0], "radius": lambda: 1.0},
    "constraints.sets.HalfPlaneConstraint": {"normal": lambda: [1.0, 1.0], "offset": lambda: 1.0},
    "constraints.sets.HyperplaneConstraint": {"normal": lambda: [1.0, 2.0], "offset": lambda: 1.0},
    "constraints.sets.SegmentConstraint": {"a": lambda: [0.0, 0.0], "b": lambda: [1.0, 2.0]},
    "constraints.sets.PointConstraint": {"p": lambda: [1.0, 2.0]},
    "constraints.sets.SetConstraint": {
        "predicate": lambda: (lambda x: np.hypot(x[:, 0], x[:, 1]) <= 1.0),
        "bounds": lambda: [[-1.5, 1.5], [-1.5, 1.5]], "resolution": lambda: 0.25},
    "constraints.sets.ConstraintNet": {"constraints": lambda: list(_net())},
    "constraints.sets.ConstraintNet.in_P": {"s": lambda: 0.5},
    "constraints.sets.ConstraintNet.subnet": {"indices": lambda: [1]},
    "constraints.measures.set_distance": {"C": lambda: cs.DiscConstraint((0.0, 0.0), 1.0),
                                          "D": lambda: cs.PointConstraint([3.0, 0.0])},
    "constraints.measures.hausdorff": {"C": lambda: cs.DiscConstraint((0.0, 0.0), 1.0),
                                       "D": lambda: cs.PointConstraint([3.0, 0.0])},
    "constraints.measures.ambiguity": {"P": _box2},
    "constraints.measures.solution_sample": {"s": lambda: 0.5, "bounds": lambda: [[-2, 3], [-2, 2]],
                                             "n": lambda: 50},
    "constraints.propagation.bscp": {
        "D0": lambda: BoxUnion.box([-2.0, -2.0], [2.0, 2.0]),
        "select": lambda: cs.select_round_robin, "propagate": lambda: cs.propagate_minc,
        "stop": lambda: cs.stop_when_unchanged, "max_steps": lambda: 50},
    "constraints.propagation.propagate_intersection": {
        "D": lambda: BoxUnion.box([-2.0, -2.0], [2.0, 2.0]),
        "C": lambda: cs.BoxConstraint([0.0, -0.5], [2.0, 0.5])},
    "constraints.propagation.propagate_minc": {
        "D": lambda: BoxUnion.box([-2.0, -2.0], [2.0, 2.0]),
        "C": lambda: cs.DiscConstraint((0.0, 0.0), 1.0)},
    "constraints.propagation.propagate_soft": {"lam": lambda: 0.5},
    "constraints.propagation.stop_after": {"n": lambda: 3},
    "constraints.propagation.stop_when_stationary": {"steps": lambda: 2},
    "constraints.propagation.mci": {"domain": lambda: BoxUnion.box([-2.0, -2.0], [2.0, 2.0])},
    "constraints.propagation.simplify": {"D": _box2},
    "constraints.propagation.is_locally_consistent": {
        "D": lambda: BoxUnion.box([-1.0, -1.0], [1.0, 1.0]),
        "C": lambda: cs.DiscConstraint((0.0, 0.0), 1.0), "samples": lambda: 9,
        "slice_samples": lambda: 33},
    "constraints.propagation.is_conservative": {
        "propagate": lambda: cs.propagate_minc,
        "D": lambda: BoxUnion.box([-2.0, -2.0], [2.0, 2.0]),
        "C": lambda: cs.DiscConstraint((0.0, 0.0), 1.0),
        "points": lambda: np.array([[0.0, 0.5], [1.5, 1.5]])},
    # reference
    "vision.reference.distance_from_angular_radius": {"alpha": lambda: 0.05},
    "vision.reference.tilt_from_distance": {"q": lambda: 1000.0, "h_object": lambda: 32.5},
    "vision.reference.tilt_from_distance_printed": {"q": lambda: 1000.0, "h_object": lambda: 32.5},
    "vision.reference.tilt_from_ball": {"alpha": lambda: 0.03},
    "vision.reference.tilt_from_ball_printed": {"alpha": lambda: 0.03},
    "vision.reference.ball_observation": {"centre_robot": lambda: np.array([1500.0, 0.0, 32.5])},
    "vision.reference.measured_image_height": {"x": lambda: 0.1, "y": lambda: 0.2},
    "vision.reference.tilt_from_ball_ignoring_roll": {"alpha": lambda: 0.03, "x": lambda: 0.1,
                                               "y": lambda: -0.2},
    "vision.reference.tilt_from_ball_ignoring_roll_printed": {"alpha": lambda: 0.03, "x": lambda: 0.1,
                                                       "y": lambda: -0.2},
    **{f"vision.reference.{n}": {"pixels": _corner_pixels, "tilt": lambda: 0.4}
       for n in ("corner_vectors", "corner_cosine", "corner_dot", "corner_angle_oriented",
                 "corner_residual_oriented")},
    "vision.reference.corner_profile": {"pixels": _corner_pixels, "tilts": lambda: np.array([0.3, 0.4])},
    "vision.reference.corner_admissible_tilts": {"pixels": _corner_pixels},
    "vision.reference.tilt_from_corner": {"pixels": _corner_pixels, "tilt0": lambda: 0.4,
                                   "bracket": lambda: (0.3, 0.5), "samples": lambda: 40},
    "vision.reference.corner_decomposition": {"vv": lambda: [1.0, 2.0], "w": lambda: [2.0, -1.0]},
    "vision.reference.order_corner_points": {"p1": lambda: [0.0, 0.0], "p2": lambda: [1.0, 0.2],
                                      "p3": lambda: [0.1, 1.0]},
    "vision.reference.horizon_height_intercept": {"h_image": lambda: 100.0},
    "vision.reference.tilt_intercept_image": {"h_image": lambda: 100.0, "delta": lambda: 0.2},
    "vision.reference.landmark_angles": {"d": lambda: 2000.0},
    "vision.reference.landmark_angles_from_tilt": {"beta_true": lambda: 0.1},
    "vision.reference.landmark_distance_from_top": {"beta": lambda: 0.1, "gamma": lambda: 0.2},
    "vision.reference.horizon_point_on_post": {"pixels_top": lambda: [320.0, 100.0],
                                        "pixels_foot": lambda: [322.0, 300.0]},
    "vision.reference.roll_from_horizon_points": {"p_left": lambda: [10.0, 200.0],
                                           "p_right": lambda: [600.0, 190.0]},
    "vision.reference.aibo_camera_height": {"phi": lambda: -0.3, "H": lambda: 200.0,
                                     "l1": lambda: 80.0, "l2": lambda: 50.0, "theta": lambda: 1.0},
    "vision.reference.aibo_tilt": {"phi": lambda: -0.3, "theta": lambda: 1.0},
    **{f"vision.reference.{n}": {"beta": lambda: 0.4, "alpha": lambda: 0.05, "gamma": lambda: 0.0,
                          "H": lambda: 200.0, "l1": lambda: 80.0, "l2": lambda: 50.0,
                          "theta": lambda: 1.0, "rho": lambda: 45.0}
       for n in ("neck_residual", "neck_residual_printed", "tilt_from_neck")},
    # error analysis
    "vision.error_analysis.horizon_tilt_error": {"h_error": lambda: np.array([10.0, -30.0]),
                                          "d": lambda: 1000.0},
    **{f"vision.error_analysis.{n}": {"beta_true": lambda: np.array([0.0, 0.1]), "d": lambda: 2000.0,
                               "h": lambda: 150.0, "H": lambda: 350.0}
       for n in ("landmark_angles_from_tilt_printed", "intercept_deviation",
                 "intercept_deviation_printed")},
    **{f"vision.error_analysis.{n}": {"d": lambda: np.array([1500.0, 2500.0]), "h": lambda: 150.0,
                               "H": lambda: 350.0, "fov_v": lambda: 0.77}
       for n in ("landmark_angular_size", "landmark_fit_distance", "visible_tilt_range",
                 "visible_tilt_range_printed", "visible_tilt_range_literal",
                 "visible_tilt_range_literal_at_tilt", "max_intercept_deviation")},
    "vision.error_analysis.max_intercept_deviation": {
        "d": lambda: np.array([1500.0, 2500.0]), "h": lambda: 150.0, "H": lambda: 350.0,
        "fov_v": lambda: 0.77, "samples": lambda: 21},
    "vision.error_analysis.roll_tilt_error": {"x": lambda: np.array([-1.0, 1.0]), "roll": lambda: 0.1},
    "vision.error_analysis.pixel_sensitivity": {"method": lambda: "ball", "robot": lambda: "nao",
                                         "d": lambda: 2000.0},
    "vision.error_analysis.sensitivity_table": {"robots": lambda: ("aibo",),
                                         "distances": lambda: (2000.0,),
                                         "methods": lambda: ("ball", "intercept")},
    # field, percepts, percept constraints
    "core.field.eta": {"beta": lambda: 0.3},
    "core.field.nu": {"beta": lambda: 0.3},
    "core.field.local_line_points": {"d": lambda: 500.0, "beta": lambda: 0.3,
                                "t": lambda: np.array([-100.0, 100.0])},
    "core.field.LineLandmark": {"d": lambda: 100.0, "beta": lambda: 0.3, "t_min": lambda: -50.0,
                           "t_max": lambda: 50.0},
    "core.field.LineLandmark.from_endpoints": {"p1": lambda: [0.0, 0.0], "p2": lambda: [100.0, 50.0]},
    "core.field.LineLandmark.point": {"t": lambda: np.array([-10.0, 0.0, 10.0])},
    "core.field.PointLandmark": {"name": lambda: "pylon", "x": lambda: 100.0, "y": lambda: 200.0,
                            "kind": lambda: "pylon", "colour": lambda: "pink",
                            "height": lambda: 400.0},
    "core.field.Field": {f.name: (lambda f=f: getattr(SPL, f.name)) for f in dataclasses.fields(fld.Field)},
    "core.field.Field.landmark": {"name": lambda: "blue post left"},
    "core.field.Field.landmarks_of_colour": {"colour": lambda: "blue"},
    "core.field.get_field": {"key": lambda: "spl"},
    "localization.percepts.LinePercept": {"d": lambda: 800.0, "beta": lambda: 0.3, "t_min": lambda: -400.0,
                             "t_max": lambda: 300.0},
    "localization.percepts.LinePercept.from_points": {"q1": lambda: [1000.0, -200.0],
                                         "q2": lambda: [900.0, 400.0]},
    "localization.percepts.LandmarkPercept": {"colour": lambda: "yellow", "distance": lambda: 2500.0,
                                 "bearing": lambda: 0.2},
    "localization.percepts.Tolerances.for_noise": {"noise": lambda: sim.SensorNoise()},
    "localization.percepts.Tolerances.landmark_distance": {"distance": lambda: 2000.0},
    "localization.percepts.Tolerances.line_distance": {"d": lambda: 1000.0},
    "localization.percepts.Tolerances.scaled": {"factor": lambda: 2.0},
    "localization.percepts.pack_percepts": {"colours": lambda: SPL.colours},
    "localization.percept_constraints.percept_residual": {
        "g": lambda: (lambda x: np.hypot(x[:, 0], x[:, 1])), "measured": lambda: 1.0,
        "points": lambda: np.array([[1.0, 2.0], [0.5, 0.5]])},
    "localization.percept_constraints.sensor_model_constraint": {
        "g": lambda: (lambda x: np.hypot(x[:, 0], x[:, 1])), "measured": lambda: 1.0,
        "eps": lambda: 0.2, "bounds": lambda: [[-2.0, 2.0], [-2.0, 2.0]],
        "resolution": lambda: 0.25},
    **{f"localization.percept_constraints.{n}": {"x": lambda: 0.0, "y": lambda: 0.0, "alpha": lambda: 0.1,
                                    "landmark": lambda: SPL.landmarks[2], "bearing": lambda: 0.2}
       for n in ("landmark_distance", "landmark_bearing", "landmark_bearing_printed",
                 "bearing_residual")},
    "localization.percept_constraints.distance_constraint": {"landmark": lambda: SPL.landmarks[2],
                                                "distance": lambda: 2500.0, "eps": lambda: 100.0},
    "localization.percept_constraints.bearing_predicate": {"landmark": lambda: SPL.landmarks[2],
                                              "bearing": lambda: 0.2, "eps": lambda: 0.1},
    "localization.percept_constraints.in_landmark_constraint": {
        "percept": _landmark_percept, "landmark": lambda: SPL.landmarks[2],
        "poses": lambda: np.array([[500.0, 0.0, 0.0], [0.0, 0.0, 0.1]])},
    "localization.percept_constraints.landmark_boxes": {"percept": _landmark_percept, "cell": lambda: 500.0},
    "localization.percept_constraints.in_line_constraint": {
        "landmark": lambda: SPL.lines[0],
        "poses": lambda: np.array([[500.0, 0.0, 0.0], [0.0, -1200.0, -1.3]])},
    "localization.percept_constraints.line_boxes": {"landmark": lambda: SPL.lines[0]},
    "localization.percept_constraints.line_position_region": {"landmark": lambda: SPL.lines[0]},
    "localization.percept_constraints.wrap_alpha_boxes": {
        "bounds": lambda: np.array([[[0.0, 1.0], [0.0, 1.0], [3.0, 3.5]]])},
    # pixel-level ball entry (§2.2.1 from pixels)
    "vision.measurements.ball_from_pixels": {"intrinsics": lambda: AIBO.intrinsics(),
                                             "centre": lambda: (200.0, 150.0),
                                             "radius": lambda: 12.0},
    "vision.measurements.tilt_from_ball_pixels": {"intrinsics": lambda: AIBO.intrinsics(),
                                                  "centre": lambda: (200.0, 150.0),
                                                  "radius": lambda: 12.0, "h": lambda: 150.0,
                                                  "rho": lambda: 45.0},
    # runs and the recovery time
    "core.sequences.true_runs": {"mask": lambda: np.array([True, True, False, True])},
    "core.sequences.longest_true_run": {"mask": lambda: np.array([True, True, False, True])},
    "simulation.harness.recovery_time": {"position_errors": lambda: [900.0, 100.0, 100.0],
                                         "start": lambda: 0, "hold": lambda: 2},
    # localization
    "localization.constraint_locator.enlarge_boxes": {"lam": lambda: 1.2},
    "localization.constraint_locator.enlarge_boxes_printed": {"lam": lambda: 1.2},
    "localization.constraint_locator.idr": {"n_inconsistent": lambda: 1, "n_consistent": lambda: 2},
    "localization.constraint_locator.reduce_boxes": {"boxes": lambda: loc.predict(_box3(), geo.Pose2D(0, 0, 0)),
                                  "max_boxes": lambda: 1},
    "localization.constraint_locator.ConstraintLocator.contains": {"pose": lambda: geo.Pose2D(0.0, 0.0, 0.0)},
    "localization.constraint_locator.ConstraintLocator.percept_constraint": {"percept": _landmark_percept},
    # refinement (chapter 5.4, beyond the thesis)
    "further.refinement.landmark_box_test": {"percept": _landmark_percept},
    "further.refinement.refine_frame": {"percepts": lambda: [_landmark_percept()],
                                "width": lambda: 400.0},
    "further.refinement.pull_back": {"bound": lambda: (40.0, 40.0, 0.05)},
    "further.refinement.odometry_box_test": {"previous": _box3,
                                     "previous_percepts": lambda: [_landmark_percept()],
                                     "bound": lambda: (40.0, 40.0, 0.05)},
    "further.refinement.refine_odometry": {"percepts": lambda: [_landmark_percept()],
                                   "previous": _box3,
                                   "previous_percepts": lambda: [_landmark_percept()],
                                   "bound": lambda: (40.0, 40.0, 0.05),
                                   "width": lambda: 400.0},
    # particles
    "localization.particle_filter.systematic_resample": {"n": lambda: 5},
    "localization.particle_filter.ParticleFilter": {"n_particles": lambda: 30},
    "localization.particle_filter.ParticleFilter.log_likelihood": {"poses": lambda: np.array([[0.0, 0.0, 0.0]])},
    "localization.particle_filter.ParticleFilter.set_state": {
        "particles": lambda: np.array([[0.0, 0.0, 0.0], [100.0, 200.0, 1.0]]),
        "weights": lambda: np.array([0.5, 0.5])},
    "localization.particle_filter.ParticleFilter.reset": {"pose": lambda: geo.Pose2D(0.0, 0.0, 0.0),
                                       "spread": lambda: [100.0, 100.0, 0.1]},
    # simulator
    "simulation.simulator.World.occluded": {"points_world": lambda: np.array([[1000.0, 0.0], [0.0, 500.0]])},
    "simulation.simulator.PathFrame": {"pan": lambda: 0.1},
    "simulation.simulator.head_scan": {"amplitude": lambda: 0.5, "period": lambda: 10.0},
    "simulation.simulator.circle_path": {"centre": lambda: (-1500.0, 0.0), "radius": lambda: 1000.0},
    "simulation.simulator.waypoint_path": {"waypoints": lambda: np.array([[0.0, 0.0], [500.0, 0.0]]),
                                "step": lambda: 100.0},
    "simulation.simulator.scan_on_the_spot": {"pan_amplitude": lambda: 0.5},
    "simulation.simulator.ViewModel": {"fov_h": lambda: 0.8, "near": lambda: 200.0, "far": lambda: 3000.0},
    "simulation.simulator.ViewModel.from_camera": {"max_range": lambda: 4000.0},
    "simulation.simulator.ViewModel.relative_bearing": {"points": lambda: np.array([[1000.0, 100.0]])},
    "simulation.simulator.ViewModel.visible": {"points": lambda: np.array([[1000.0, 100.0]])},
    "simulation.simulator.ViewModel.with_pan": {"pan": lambda: 0.2},
    "simulation.simulator.SensorNoise.apply_landmark": {"p": _landmark_percept},
    "simulation.simulator.SensorNoise.apply_line": {"p": _line_percept},
    "simulation.simulator.SensorNoise.landmark_d_scale": {"distance": lambda: 2000.0},
    "simulation.simulator.SensorNoise.line_d_scale": {"d": lambda: 1000.0},
    "simulation.simulator.SensorModel.exact": {"**": lambda: {"sample_step": 40.0}},
    "simulation.simulator.OdometryNoise.exact": {"**": lambda: {"drift_scale": 0.01}},
    "simulation.simulator.Kidnap": {"frame": lambda: 2},
    "simulation.simulator.perceive": {"pose": lambda: geo.Pose2D(-1500.0, -1000.0, 0.0), "pan": lambda: 0.2},
    "simulation.simulator.simulate": {
        "path": lambda: sim.circle_path((-1500.0, 0.0), 1000.0, 3)},
    "simulation.simulator.circle_scenario": {"n_frames": lambda: 3},
    "simulation.simulator.nao_goal_scan_scenario": {"n_frames": lambda: 3},
    "simulation.simulator.kidnap_scenario": {"n_frames": lambda: 4, "kidnap_frame": lambda: 2},
    # robots
    "vision.robots.RobotSpec": {f.name: (lambda f=f: getattr(NAO, f.name))
                         for f in dataclasses.fields(robots.RobotSpec)},
    "vision.robots.RobotSpec.camera": {"**": lambda: {"fov_h_deg": 40.0}},
    # experiments
    "simulation.harness.DeadReckoning": {"start": lambda: geo.Pose2D(0.0, 0.0, 0.0)},
    "simulation.harness.compare": {"locators": lambda: {"dr": ex.DeadReckoning(geo.Pose2D(0, 0, 0))}},
    "simulation.harness.time_stats": {"step_times": lambda: np.array([0.001, 0.002, 0.004])},
    "simulation.harness.mean_ci": {"values": lambda: np.array([1.0, 2.0, 4.0])},
    "simulation.harness.summarize": {"runs": lambda: [_replay(), _replay()], "skip": lambda: 1},
    "simulation.harness.Replay.summary": {"skip": lambda: 1},
    "simulation.harness.step_cost_scaling": {"percepts": lambda: (1,), "boxes": lambda: (2,),
                                      "frames": lambda: 1, "reps": lambda: 1},
    "simulation.harness.speed_coverage": {"speeds": lambda: (300.0,), "turns": lambda: (0.1,),
                                          "n_frames": lambda: 2, "runs": lambda: 1},
    "simulation.harness.speed_path": {"speed": lambda: 300.0, "turn": lambda: 0.1,
                                      "n_frames": lambda: 3},
    # roots
    "core.roots.newton_iterates": {"f": lambda: (lambda x: x * x - 2.0),
                              "fprime": lambda: (lambda x: 2.0 * x), "x0": lambda: 1.0,
                              "steps": lambda: 4},
    "core.roots.find_root": {"f": lambda: (lambda x: x * x - 2.0), "bracket": lambda: (0.0, 2.0)},
    # render
    "vision.render.Strip": {"start": lambda: (0.0, 0.0), "end": lambda: (1000.0, 0.0)},
    "vision.render.Goal": {"width": lambda: 800.0, "height": lambda: 300.0},
    "vision.render.Scene.from_field": {"field": lambda: SPL},
    "vision.render.render": {"camera": lambda: AIBO.camera(tilt=0.14), "scene": _scene,
                      "pose": lambda: geo.Pose2D(0.0, 0.0, math.pi)},
    "vision.render.ground_to_robot": {"points": lambda: np.array([[1000.0, 200.0], [-50.0, 3.0]])},
    # walk
    "vision.walk.NeckChain.camera": {"phi": lambda: -1.3},
    "vision.walk.Body": {"head_tilt": lambda: 0.1},
    "vision.walk.walk": {"body": lambda: wk.AIBO, "gait": lambda: wk.AIBO_WALKING,
                  "duration": lambda: 1.0, "fps": lambda: 10.0},
    "vision.walk.pose_from_rotation": {"rotation": lambda: geo.rot_y_righthanded(0.3),
                                "height": lambda: 150.0},
    # joint models (chapter 5.1)
    "further.joint_models.BallGrid": {"x_range": lambda: (-1000.0, 1000.0),
                              "y_range": lambda: (-500.0, 500.0), "cell": lambda: 50.0},
    "further.joint_models.ball_percept": {"ball": lambda: np.array([1000.0, 500.0])},
    "further.joint_models.percept_ranges": {"distance": lambda: 1000.0, "bearing": lambda: 0.2},
    "further.joint_models.sector_bounds": {"r_range": lambda: (500.0, 700.0),
                                   "t_range": lambda: (0.1, 0.4)},
    "further.joint_models.ball_set": {"poses": _box3, "distance": lambda: (500.0, 700.0),
                              "bearing": lambda: (0.1, 0.3)},
    "further.joint_models.contract_poses": {
        "poses": _box3, "ball": lambda: BoxUnion.box([300.0, -200.0], [600.0, 200.0]),
        "distance": lambda: (400.0, 600.0), "bearing": lambda: (-0.2, 0.2)},
    "further.joint_models.window_models": {
        "pose_sets": lambda: [_box3(), _box3()],
        "ranges": lambda: [((400.0, 600.0), (-0.2, 0.2)), ((500.0, 700.0), (0.0, 0.3))],
        "grid": _ball_grid},
    "further.joint_models.angle_below_axis": {"distance": lambda: 1000.0},
    "further.joint_models.distance_interval_from_tilt": {"tilt": lambda: (0.25, 0.35),
                                                 "delta": lambda: (0.1, 0.12)},
    "further.joint_models.walk_error_bounds": {"body": lambda: wk.HUMANOID,
                                       "gait": lambda: wk.HUMANOID_WALKING},
    "further.joint_models.ball_in_view": {"pan": lambda: 0.2, "ball": lambda: (1500.0, 0.0)},
    "further.joint_models.log_ball_percepts": {"ball": lambda: (-1500.0, 0.0)},
    "further.joint_models.joint_run": {
        "locator": _locator, "grid": _ball_grid,
        "ball_percepts": lambda: [((900.0, 1100.0), (-0.1, 0.1)), None, None]},
    # perception
    "vision.detection.colour_mask": {"colour": lambda: "orange"},
    "vision.detection.detect_posts": {"colour": lambda: "blue"},
    "vision.measurements.ball_measurement": {"intrinsics": lambda: AIBO.intrinsics(),
                                    "detection": lambda: detection.detect_ball(_image())},
    "vision.measurements.size_distance": {"alpha": lambda: 0.05, "h": lambda: 150.0,
                                 "rho": lambda: 45.0},
    "vision.measurements.bearing_distance": {"pixel": lambda: np.array([320.0, 400.0])},
    "vision.measurements.post_angles": {"intrinsics": lambda: AIBO.intrinsics(),
                               "post": lambda: detection.detect_posts(_image(), "blue")[0]},
    "vision.measurements.horizon_from_posts": {"intrinsics": lambda: AIBO.intrinsics(),
                                      "posts": lambda: list(detection.detect_posts(_image(), "blue")),
                                      "h": lambda: 150.0, "H": lambda: 300.0},
    "vision.detection.ground_image": {"camera": lambda: AIBO.camera(tilt=0.14),
                                "x_range": lambda: (300.0, 1200.0),
                                "y_range": lambda: (-500.0, 500.0), "step": lambda: 20.0},
}

#: a valid instance of a class, for its methods and properties (default: the constructor
#: called with the registry's arguments)
INSTANCES: dict[str, Callable[[], Any]] = {
    "core.field.Field": lambda: SPL,
    "vision.robots.RobotSpec": lambda: NAO,
    "localization.constraint_locator.ConstraintLocator": _locator,
    "localization.particle_filter.ParticleFilter": _filter,
    "vision.reference.BallObservation": lambda: ref.ball_observation(_camera(), [1500.0, 0.0, 32.5], 32.5),
    "vision.reference.NeckSolution": lambda: ref.tilt_from_neck(0.05, 0.0, 200.0, 80.0, 50.0, 1.0, 45.0),
    "constraints.measures.IKResult": lambda: cs.inconsistency(_net(), rng=np.random.default_rng(0)),
    "constraints.propagation.MCIResult": lambda: cs.mci(_net(), BoxUnion.box([-2, -2], [2, 2])),
    "vision.error_analysis.MaxDeviation": lambda: ea.max_intercept_deviation(
        [1500.0, 2500.0], 150.0, 350.0, 0.77, samples=21),
    "vision.error_analysis.PixelSensitivity": lambda: ea.pixel_sensitivity("ball", "nao", 2000.0)[0],
    "simulation.harness.Replay": _replay,
    "simulation.harness.SpeedCoverage": lambda: ex.speed_coverage(
        np.random.default_rng(0), speeds=(300.0,), turns=(0.1,), n_frames=2, runs=1),
    "simulation.harness.Summary": lambda: ex.summarize([_replay(), _replay()], skip=1),
    "localization.constraint_locator.IntegrationResult": lambda: loc.consistent_integration(
        _box3(), [BoxUnion.box([-100.0, -100.0, -0.2], [100.0, 100.0, 0.2])]),
    "localization.constraint_locator.StepInfo": lambda: _stepped_locator().info,
    "localization.percept_constraints.LineRegionSide": lambda: pc.line_position_region(
        _line_percept(), SPL.lines[0], pp.Tolerances())[0],
    "vision.detection.DetectedLine": lambda: detection.detect_lines(_image())[0],
    "vision.detection.DetectedCorner": lambda: detection.detect_corners(_image())[0],
    "vision.detection.PostDetection": lambda: detection.detect_posts(_image(), "blue")[0],
    "vision.detection.BallDetection": lambda: detection.detect_ball(_image()),
    "vision.detection.GridDetection": lambda: detection.detect_grid(_image()),
    "vision.detection.RobotDetection": lambda: detection.detect_robot(_image()),
    "vision.measurements.HorizonEstimate": lambda: measurements.horizon_from_posts(
        AIBO.intrinsics(), detection.detect_posts(_image(), "blue"), 150.0, 300.0),
    "vision.walk.WalkTrace": _trace,
    "further.joint_models.BallGrid": lambda: _ball_grid(),
    "constraints.sets.SetConstraint": lambda: cs.SetConstraint(
        lambda x: np.hypot(x[:, 0], x[:, 1]) <= 1.0, [[-1.5, 1.5], [-1.5, 1.5]], 0.25),
}


def _stepped_locator() -> Any:
    lc = _locator()
    lc.step(geo.Pose2D(50.0, 0.0, 0.0), _percepts())
    return lc


#: per-class examples of the method arguments of its instances
CLASS_OVERRIDES: dict[str, dict[str, Callable[[], Any]]] = {
    "constraints.sets": {"points": lambda: np.array([[0.5, 0.5], [3.0, -1.0]]),
                         "box": lambda: BoxUnion.box([-2.0, -2.0], [2.0, 2.0]),
                         "spacing": lambda: 0.5, "bounds": lambda: [[-3.0, 3.0], [-3.0, 3.0]]},
    "core.field.LineLandmark": {"x": lambda: np.array([0.0, 100.0]), "y": lambda: 200.0,
                           "alpha": lambda: 0.1},
    "core.field.Field": {"x": lambda: np.array([0.0, 5000.0]), "y": lambda: 100.0},
    "vision.camera.Camera": {"pixels": lambda: np.array([[320.0, 400.0], [100.0, 300.0]])},
    "constraints.intervals.BoxUnion": {"points": lambda: np.array([[0.5, 0.5]])},
    "vision.walk.WalkTrace": {"i": lambda: 2},
    "further.joint_models.BallGrid": {"mask": lambda: _ball_grid().rasterize(_box2()),
                              "boxes": _box2, "point": lambda: np.array([0.5, 0.5]),
                              "tile": lambda: 2},
    "vision.detection.DetectedLine": {"other": lambda: detection.detect_lines(_image())[1]},
}



# ---------------------------------------------------------------- §2.4 and chapter 5 (issue 25)
#
# The experiments of §2.4 (vision.experiments) and the studies of chapter 5 (further.*) are
# walked too, with the same bad values -- on runs of one or two frames, so that a valid call
# (and a bad value that slips through to the computation) takes milliseconds, not seconds.

def _still_trace() -> Any:
    """One frame of an Aibo standing still (the experiments' shortest trace)."""
    return wk.walk(wk.AIBO, wk.AIBO_STANDING, duration=0.1, fps=10.0,
                   rng=np.random.default_rng(5))


def _ball_observation() -> Any:
    return ref.ball_observation(AIBO.camera(tilt=0.2), [900.0, 0.0, 45.0], 45.0)


def _aibo_field() -> Any:
    return rnd.Scene.from_field(fld.AIBO_2005, goal_height=300.0, post_width=50.0)


def _crossing_line() -> Any:
    """A detected line across the image's central column, low in the humanoid's image."""
    return detection.DetectedLine((0.0, 1.0, -400.0), np.array([[0.0, 400.0], [640.0, 400.0]]),
                                  4.0, 600)


def _l_corner() -> Any:
    return next(c for c in detection.detect_corners(_image()) if c.kind == "L")


def _tiny_log() -> Any:
    from worldmodel.further import inconsistency as inc
    return inc.inconsistency_log(np.random.default_rng(6), 3)


def _inconsistency_rows() -> Any:
    from worldmodel.further import inconsistency as inc
    return [inc.inconsistency_run(_tiny_log(), "maximal")]


_X_AIBO = {"intrinsics": lambda: AIBO.intrinsics(), "scene": _scene,
           "pose": lambda: geo.Pose2D(0.0, 0.0, math.pi), "noise": lambda: 4.0,
           "rho": lambda: 45.0, "trace": _still_trace}
_X_CORNER = {"inside": lambda: True, "gait": lambda: wk.AIBO_STANDING, "lift": lambda: 0.0,
             "head_tilt": lambda: 0.0, "distance": lambda: 400.0,
             "corner": lambda: np.array([-2700.0, 2000.0]), "scene": _aibo_field,
             "intrinsics": lambda: AIBO.intrinsics(), "noise": lambda: 6.0,
             "duration": lambda: 0.2, "fps": lambda: 10.0}
_K_HUM = robots.A_SERIES.intrinsics(fov_h_deg=60.0, fov_v_deg=46.8)
OVERRIDES.update({
    # §2.4: the experiments on synthetic images
    "vision.experiments.ball_pixel": {"intrinsics": lambda: AIBO.intrinsics(),
                                      "observation": _ball_observation},
    "vision.experiments.size_and_bearing": dict(_X_AIBO),
    "vision.experiments.horizon_frames": {**_X_AIBO, "goal_height": lambda: 300.0},
    "vision.experiments.grid_cells": {"camera": lambda: AIBO.camera(tilt=0.14),
                                      "grid": lambda: detection.detect_grid(_image())},
    "vision.experiments.corner_pose": {"corner": lambda: np.array([-2700.0, 2000.0]),
                                       "inside": lambda: True, "distance": lambda: 400.0},
    "vision.experiments.corner_tilt": {"intrinsics": lambda: AIBO.intrinsics(),
                                       "corner": _l_corner,
                                       "joint": lambda: AIBO.camera(tilt=0.14)},
    "vision.experiments.corner_run": {**_X_CORNER, "duration": lambda: 0.1},
    "vision.experiments.corner_views": {**_X_CORNER, "at_time": lambda: 0.0},
    "vision.experiments.robot_distances": {**_X_AIBO, "goal_height": lambda: 300.0,
                                           "neck": lambda: wk.AIBO.neck},
    "vision.experiments.neck_play_distances": {
        **_X_AIBO, "play": lambda: 0.05, "goal_height": lambda: 300.0,
        "gait": lambda: wk.AIBO_STANDING, "duration": lambda: 0.1, "fps": lambda: 10.0},
    "vision.experiments.approach": {"intrinsics": lambda: _K_HUM, "noise": lambda: 4.0,
                                    "rho": lambda: 45.0, "n": lambda: 2},
    "vision.experiments.nearest_crossing_line": {"lines": lambda: [_crossing_line()],
                                                 "intrinsics": lambda: _K_HUM},
    "vision.experiments.line_point_distance": {
        "camera": lambda: robots.A_SERIES.camera(tilt=0.4, height=500.0, fov_h_deg=60.0,
                                                 fov_v_deg=46.8),
        "line": _crossing_line, "intrinsics": lambda: _K_HUM},
    # chapter 5.3: inconsistencies
    "further.inconsistency.soft_cut_circular": {
        "a": _box3, "b": lambda: BoxUnion.box([0.0, 0.0, 0.2], [900.0, 700.0, 3.0]),
        "lam": lambda: 0.5},
    "further.inconsistency.inconsistency_locator": {"method": lambda: "maximal+soft-cut"},
    "further.inconsistency.inconsistency_log": {"n_frames": lambda: 3},
    "further.inconsistency.inconsistency_run": {"log": _tiny_log, "method": lambda: "maximal"},
    "further.inconsistency.summarize_inconsistency": {"rows": _inconsistency_rows},
    "further.inconsistency.inconsistency_runs": {"logs": lambda: [_tiny_log()],
                                                 "methods": lambda: ("maximal",)},
    # issue 26: the studies' parallel map (in this process without an executor)
    "core.parallel.map_tasks": {"fn": lambda: (lambda task: 0),
                                "tasks": lambda: [(0, "a"), (1, "b")]},
    # chapter 5.2: parameters
    "further.tuning.parameter_log": {"n_frames": lambda: 3},
    **{f"further.tuning.{n}": {"kind": lambda: "constraint",
                               "x": lambda: [1.0, 1.0, 15.0, 0.02],
                               "logs": lambda: [_tiny_log()], "skip": lambda: 1}
       for n in ("make_locator", "evaluate", "objective")},
    "further.tuning.tune": {"kind": lambda: "constraint", "logs": lambda: [_tiny_log()],
                            "maxiter": lambda: 1, "popsize": lambda: 2, "skip": lambda: 1},
    "further.tuning.SearchSpace": {"kind": lambda: "constraint", "names": lambda: ("a", "b"),
                                   "lower": lambda: (0.0, 1.0), "upper": lambda: (1.0, 2.0),
                                   "default": lambda: (0.5, 1.5)},
    "further.tuning.SearchSpace.check": {"name": lambda: "x", "x": lambda: [0.5, 1.5]},
})
@functools.cache
def _sc() -> Any:
    from worldmodel.further import solver_comparison
    return solver_comparison


@functools.cache
def _problem() -> Any:
    """Problem (d) of chapter 5.5: two frames and the odometry between them."""
    return _sc().make_problem("d", np.random.default_rng(7))


def _sc_boxes() -> Any:
    return _sc().package_solve(_problem(), 0)


@functools.cache
def _sc_exact() -> Any:
    return _sc().exact_samples(_problem(), _sc_boxes(), 50, np.random.default_rng(8))


def _sc_summary() -> Any:
    return _sc().summarize_study(_sc().compare_solvers(
        _problem(), np.random.default_rng(9), package_levels=(0,), codac_eps=(400.0,),
        n_samples=50))


_SC_FAST = {"package_levels": lambda: (0,), "codac_eps": lambda: (400.0,),
            "n_samples": lambda: 50}
OVERRIDES.update({
    # chapter 5.5: the solvers compared, on one problem and the coarsest pavings
    "further.solver_comparison.Problem": {
        f.name: (lambda f=f: getattr(_problem(), f.name))
        for f in dataclasses.fields(__import__("worldmodel.further.solver_comparison",
                                               fromlist=["x"]).Problem)},
    "further.solver_comparison.make_problem": {"kind": lambda: "a", "max_tries": lambda: 100},
    "further.solver_comparison.exact_member": {"problem": _problem,
                                               "poses": lambda: np.array([[0.0, 0.0, 0.0]])},
    "further.solver_comparison.package_solve": {"problem": _problem, "level": lambda: 0},
    "further.solver_comparison.codac_solve": {"problem": _problem, "eps": lambda: 400.0},
    "further.solver_comparison.exact_samples": {"problem": _problem, "outer": _sc_boxes,
                                                "n": lambda: 20},
    "further.solver_comparison.measure": {"problem": _problem, "boxes": _sc_boxes,
                                          "exact": _sc_exact, "n_volume": lambda: 100},
    "further.solver_comparison.compare_solvers": {"problem": _problem, **_SC_FAST},
    "further.solver_comparison.study": {"kinds": lambda: ("a",), "n_truths": lambda: 1,
                                        **_SC_FAST},
    "further.solver_comparison.summarize_study": {"rows": lambda: _sc().compare_solvers(
        _problem(), np.random.default_rng(9), package_levels=(0,), codac_eps=(400.0,),
        n_samples=50)},
    "further.solver_comparison.format_table": {"summary": _sc_summary},
    "further.solver_comparison.package_resolution": {"level": lambda: 1},
    "further.solver_comparison.refined_solve": {"problem": _problem, "width": lambda: 400.0},
    "further.solver_comparison.locator_solve": {"problem": _problem, "level": lambda: 0},
    "further.solver_comparison.codac_separator_solve": {
        "problem": lambda: _sc().make_problem("a", np.random.default_rng(7)),
        "eps": lambda: 400.0},
    "further.solver_comparison.verdicts": {"summary": _sc_summary},
    "further.solver_comparison.finest_verdicts": {"summary": _sc_summary},
})
INSTANCES["further.solver_comparison.Problem"] = _problem

for _m in ("contains", "percept_constraint"):
    OVERRIDES[f"further.inconsistency.SoftCutLocator.{_m}"] = OVERRIDES[
        f"localization.constraint_locator.ConstraintLocator.{_m}"]
INSTANCES["further.inconsistency.SoftCutLocator"] = lambda: __import__(
    "worldmodel.further.inconsistency", fromlist=["x"]).SoftCutLocator(SPL)


def _example(t: Target, name: str) -> Any:
    """A valid value for parameter ``name`` of ``t`` (KeyError if the registry has none)."""
    for table in (OVERRIDES.get(t.key, {}),):
        if name in table:
            return table[name]()
    if t.owner is not None:
        for prefix, table in CLASS_OVERRIDES.items():
            if (t.owner == prefix or t.owner.startswith(prefix + ".")) and name in table:
                return table[name]()
    return EXAMPLES[name]()


def _class_instance_factory(key: str) -> Callable[[], Any]:
    if key in INSTANCES:
        return INSTANCES[key]
    t = next(x for x in targets() if x.key == key)
    return lambda: t.make()(**valid_kwargs(t))


def instance(key: str) -> Any:
    return _class_instance_factory(key)()


def fuzzable(t: Target) -> list[inspect.Parameter]:
    if t.sig is None:
        return []
    return [p for p in t.sig.parameters.values()
            if not p.name.startswith("_") and p.kind is not p.VAR_POSITIONAL]


def valid_kwargs(t: Target) -> dict[str, Any]:
    """The registry's valid call: required parameters from the registry, parameters with a
    default keep it unless the callable's overrides name them."""
    kwargs: dict[str, Any] = {}
    for p in fuzzable(t):
        if p.kind is p.VAR_KEYWORD:
            kwargs.update(OVERRIDES.get(t.key, {}).get("**", dict)())
        elif p.default is p.empty or p.name in OVERRIDES.get(t.key, {}) or (
                t.owner is not None and any(
                    (t.owner == pre or t.owner.startswith(pre + ".")) and p.name in table
                    for pre, table in CLASS_OVERRIDES.items())):
            kwargs[p.name] = _example(t, p.name)
    return kwargs


def walked() -> list[Target]:
    """The targets not exempt (methods of an exempt abstract class or protocol are walked on
    the concrete classes that inherit them)."""
    return [t for t in targets() if t.key not in EXEMPT and t.kind != "alias"
            and not (t.owner in EXEMPT and t.owner in ("constraints.sets.Constraint",
                                                        "simulation.harness.Locator"))]


# =========================================================================== the bad values

HUGE = 1.7e308
BAD: list[tuple[str, Any]] = [
    ("nan", math.nan), ("inf", math.inf), ("-inf", -math.inf),
    ("1.7e308", HUGE), ("-1.7e308", -HUGE), ("5e-324", 5e-324), ("1e155", 1e155),
    ("True", True), ("np.True_", np.True_), ("numeric str", "1.5"), ("bytes", b"2"),
    ("10**400", 10**400), ("-10**400", -(10**400)), ("2**64", 2**64),
    ("-1", -1), ("0", 0), ("-1.0", -1.0), ("None", None), ("object()", object()),
    ("complex", 1 + 2j), ("ragged", [[1.0, 2.0, 3.0], [4.0, 5.0]]), ("[]", []),
    ("empty array", np.empty((0,))), ("empty (0, 3)", np.empty((0, 3))),
    ("4-d", np.zeros((2, 2, 2, 2))), ("nan array", np.array([np.nan, 1.0, 2.0])),
    ("mixed list", [1.0, "2", 3.0]), ("bool array", np.array([True, False, True])),
    ("str array", np.array(["1", "2", "3"])), ("{}", {}),
]


def derived_bad(example: Any) -> list[tuple[str, Any]]:
    """Bad values made from a valid example: wrong shapes, a NaN entry, huge entries."""
    try:
        arr = np.asarray(example, dtype=float)
    except (TypeError, ValueError):
        return []
    with np.errstate(over="ignore", invalid="ignore"):
        return _derived(arr)


def _derived(arr: np.ndarray) -> list[tuple[str, Any]]:
    if arr.ndim == 0:
        x = float(arr)
        return [("example scaled to 1.7e308", math.copysign(HUGE, x) if x else HUGE),
                ("example * 1e-300", x * 1e-300 if x else 5e-324)]
    big = float(np.max(np.abs(arr))) if arr.size else 0.0
    out = [("extra axis", arr[None]),
           ("example scaled to 1.7e308", arr * (HUGE / big) if big else arr + HUGE),
           ("example scaled to 1e155", arr * (1e155 / big) if big else arr + 1e155),
           ("every entry +-1.7e308", np.where(np.indices(arr.shape).sum(axis=0) % 2, -HUGE,
                                              HUGE))]
    if arr.shape[-1] > 1:
        out.append(("one entry short", arr[..., :-1]))
    if arr.size:
        nan = arr.copy()
        nan.flat[-1] = math.nan
        out.append(("NaN entry", nan))
        out.append(("-1e308 entry", np.where(np.arange(arr.size).reshape(arr.shape) == 0,
                                             -HUGE, arr)))
    return out


# =========================================================================== the checks

#: the documented domain errors (all subclass ValueError; they need not name an argument)
DOMAIN_ERRORS = tuple(getattr(exceptions, n) for n in exceptions.__all__)


class Hang(Exception):
    pass


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    def handler(signum: int, frame: Any) -> None:
        raise Hang(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def non_finite(value: Any, depth: int = 0, seen: set[int] | None = None,
               allow_inf: bool = False) -> str | None:
    """Where ``value`` holds a non-finite float (a path), or None."""
    seen = set() if seen is None else seen
    if depth > 6 or id(value) in seen:
        return None
    bad = (lambda x: math.isnan(x)) if allow_inf else (lambda x: not math.isfinite(x))
    if isinstance(value, (bool, np.bool_, int, np.integer, str, bytes)) or value is None:
        return None
    if isinstance(value, (float, np.floating)):
        return repr(value) if bad(float(value)) else None
    if isinstance(value, (complex, np.complexfloating)):
        return repr(value) if bad(abs(value)) else None
    seen.add(id(value))
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc":
            flat = np.abs(value).ravel()
            hit = np.isnan(flat) if allow_inf else ~np.isfinite(flat)
            return f"array entry {value.ravel()[np.flatnonzero(hit)[0]]!r}" if hit.any() else None
        if value.dtype == object:
            value = value.tolist()
        else:
            return None
    if isinstance(value, dict):
        items = list(value.items())
    elif isinstance(value, (list, tuple, set, frozenset)):
        items = list(enumerate(value))
    elif isinstance(value, BoxUnion):
        items = [("bounds", value.bounds)]
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        items = [(f.name, getattr(value, f.name)) for f in dataclasses.fields(value)]
    elif type(value).__module__.startswith("worldmodel.") and hasattr(value, "__dict__"):
        # the public state of a package object (private attributes may hold e.g. -inf for
        # "unbounded", or scratch buffers)
        items = [(k, x) for k, x in vars(value).items()
                 if not k.startswith("_") and not callable(x)]
    else:
        return None
    for k, x in items:
        where = non_finite(x, depth + 1, seen, allow_inf)
        if where is not None:
            return f"[{k!r}] {where}"
    return None


def _nan_to_zero(value: Any, depth: int = 0) -> Any:
    """``value`` with its NaN floats (arrays, lists, tuples, dicts) replaced by 0, for the
    callables of :data:`ALLOW_NAN` (an inf still counts)."""
    if depth > 6:
        return value
    if isinstance(value, float) and math.isnan(value):
        return 0.0
    if isinstance(value, np.ndarray) and value.dtype.kind == "f":
        return np.where(np.isnan(value), 0.0, value)
    if isinstance(value, dict):
        return {k: _nan_to_zero(x, depth + 1) for k, x in value.items()}
    if isinstance(value, (list, tuple)) and not hasattr(value, "_fields"):
        return type(value)(_nan_to_zero(x, depth + 1) for x in value)
    return value


def names(message: str, name: str, aliases: tuple[str, ...] = ()) -> bool:
    for n in (name, *aliases):
        if re.search(rf"(?<![A-Za-z0-9_]){re.escape(n)}(?![A-Za-z0-9_])", message):
            return True
    return False


def kind_of(example: Any, annotation: Any) -> str | None:
    """What a parameter takes, judged from its valid example (or, for a default of None, its
    annotation): ``"generator"`` (a numpy Generator: the one rng policy), ``"object"`` (an
    instance of one package class), ``"number"`` (real numbers or arrays of them), ``"flag"``,
    ``"text"``, or None (unions, sequences of objects: no judgement)."""
    if isinstance(example, np.random.Generator):
        return "generator"
    if type(example).__module__.startswith("worldmodel.") and isinstance(annotation, str) \
            and re.fullmatch(r"'?[A-Za-z_][A-Za-z_.]*'?", annotation):
        return "object"                       # one package type, nothing else
    if isinstance(example, (bool, np.bool_)):
        return "flag"
    if isinstance(example, str):
        return "text"
    if isinstance(example, (int, float, np.integer, np.floating)):
        return "number"
    if isinstance(example, (list, tuple, np.ndarray)):
        try:
            arr = np.asarray(example)
        except ValueError:
            return None
        return "number" if arr.dtype.kind in "iuf" and arr.size else None
    if example is None and isinstance(annotation, str):
        words = set(re.findall(r"[A-Za-z_]+", annotation))
        if words & {"float", "int", "ArrayLike"} and not words & {"bool", "str", "Any"}:
            return "number"
    return None


def never_valid(kind: str | None, bad: Any, label: str) -> bool:
    """Bad values that a parameter of this kind must refuse (returning a result is a failure):
    a number never takes a bool, a string, bytes, a complex number or NaN; a flag never takes
    a number or a string; a text never takes a bool or a number."""
    if kind == "number":
        if isinstance(bad, (bool, np.bool_, str, bytes, complex)):
            return True
        if isinstance(bad, float) and math.isnan(bad):
            return True
        return label in ("nan array", "NaN entry", "bool array", "str array", "mixed list")
    if kind == "flag":
        return isinstance(bad, (int, float, str, bytes, np.ndarray)) and not isinstance(
            bad, (bool, np.bool_))
    if kind == "text":
        return isinstance(bad, (bool, np.bool_, int, float))
    return kind in ("generator", "object")     # no bad value is a Generator or such an object


def outcome(t: Target, kwargs: dict[str, Any], param: str | None, label: str,
            refuse: bool = False) -> str | None:
    """None if the call behaves (see the module docs), else what went wrong; ``refuse``:
    the value must be refused (a result is wrong even if finite)."""
    func = t.make()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            with time_limit(TIMEOUT):
                result = func(**kwargs)
        except Hang as exc:
            return f"{label}: hangs ({exc})"
        except DOMAIN_ERRORS:
            return None                                      # a documented domain error
        except ValueError as exc:
            if param is None:
                return f"{label}: the valid call raises {type(exc).__name__}: {exc}"
            if names(str(exc), param, ALIASES.get((t.key, param), ())):
                return None
            return f"{label}: ValueError does not name {param!r}: {exc}"
        except TypeError as exc:
            if param is not None and names(str(exc), param, ALIASES.get((t.key, param), ())):
                return None
            return f"{label}: TypeError{'' if param else ' (valid call)'}: {exc}"
        except Exception as exc:                             # noqa: BLE001
            return f"{label}: {type(exc).__name__}: {exc}"
    if refuse:
        return f"{label}: accepted (returned {type(result).__name__}), but it is no valid value"
    if t.key in ALLOW_NAN:
        result = _nan_to_zero(result)
    where = non_finite(result, allow_inf=t.key in ALLOW_INF)
    if where is not None:
        return f"{label}: returns a non-finite float {where}"
    return None


# =========================================================================== the tests

PARAM_IDS = [t.key for t in walked()]


def test_registry_covers_every_callable():
    """Every public callable gets a valid call from the registry (or is exempt, with the
    reason) -- so that a new public function is walked as soon as it is added."""
    missing = []
    for t in walked():
        if t.sig is None and t.kind != "property":
            missing.append(f"{t.key}: no signature")
            continue
        try:
            valid_kwargs(t)
            if t.owner is not None:
                _class_instance_factory(t.owner)
        except KeyError as exc:
            missing.append(f"{t.key}: no example for parameter {exc}")
    assert not missing, "add examples to the registry or exempt:\n" + "\n".join(missing)
    stale = [k for k in (*EXEMPT, *OVERRIDES, *INSTANCES)
             if k not in {t.key for t in targets()}]
    assert not stale, f"registry entries for callables that do not exist (any more): {stale}"


FLOATS = st.floats(allow_nan=True, allow_infinity=True) | st.integers(-(10**400), 10**400)
#: for a count (an integer example): floats, and integers that are no count (<= 0) or beyond
#: every cap (>= 10**7) -- a valid count such as 267 frames of a benchmark is slow, not wrong
COUNTS = (st.floats(allow_nan=True, allow_infinity=True) | st.integers(-(10**400), 0)
          | st.integers(10**7, 10**400))


@pytest.mark.parametrize("key", PARAM_IDS)
def test_bad_input_is_refused_by_name(key):
    t = next(x for x in targets() if x.key == key)
    try:
        base = valid_kwargs(t)
    except KeyError as exc:
        pytest.fail(f"no example for {exc} (see test_registry_covers_every_callable)")
    problems = []
    err = outcome(t, base, None, "valid call")
    if err is not None:
        pytest.fail(err)
    params = fuzzable(t)
    slots: list[tuple[str, str | None]] = []           # (parameter, **-key)
    for p in params:
        if p.kind is p.VAR_KEYWORD:
            slots.extend((k, k) for k in OVERRIDES.get(t.key, {}).get("**", dict)())
        else:
            slots.append((p.name, None))
    for name, _ in slots:
        example = base[name] if name in base else next(
            p.default for p in params if p.name == name)
        ann = next((p.annotation for p in params if p.name == name), None)
        kind = kind_of(example, ann)
        for label, bad in BAD + derived_bad(example):
            kwargs = dict(base)
            kwargs[name] = copy.deepcopy(bad)           # a callee may append to a list
            err = outcome(t, kwargs, name, f"{name} = {label}", never_valid(kind, bad, label))
            if err is not None:
                problems.append(err)
        base = valid_kwargs(t)                          # fresh mutable examples
    assert not problems, f"{key}:\n" + "\n".join(problems[:25])
    if not slots:
        return

    def example_of(n: str) -> Any:
        return base[n] if n in base else next((p.default for p in params if p.name == n), None)

    counts = {n for n, _ in slots if isinstance(example_of(n), (int, np.integer))
              and not isinstance(example_of(n), (bool, np.bool_))}

    @settings(max_examples=min(40, 10 * len(slots)), deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(st.sampled_from([s for s, _ in slots]), st.data())
    def fuzz(name: str, data: Any) -> None:
        x = data.draw(COUNTS if name in counts else FLOATS, label="x")
        kwargs = valid_kwargs(t)
        kwargs[name] = x
        err = outcome(t, kwargs, name, f"{name} = {x!r}")
        assert err is None, err

    fuzz()


# =========================================================================== issue 10's cases
#
# The cases the issue lists, each once by hand (the walk above finds them too, among many).

_CAM = NAO.camera(tilt=0.3)
_PIXELS = [[320.0, 400.0], [200.0, 450.0], [440.0, 450.0]]
_B3 = BoxUnion.box([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
_B10 = BoxUnion.box([0.0, 0.0], [10.0, 10.0])


@pytest.mark.parametrize("call, name", [
    # 3. not numbers: bools, numeric strings, huge ints, ragged input
    (lambda: cam_mod.CameraPose("460", True), "height"),
    (lambda: cam_mod.CameraPose(460.0, True), "tilt"),
    (lambda: cam_mod.CameraPose(10**400), "height"),
    (lambda: _CAM.project([[1, 2, 3], [4, 5]]), "points_robot"),
    # 4. no silent non-finite results from finite input
    (lambda: _CAM.project([[1.7e308, 0.0, -1.7e308]]), "points_robot"),
    (lambda: _B10.scale_about_centre(1e308), "factor"),
    (lambda: _B10.translate(1.7e308).translate(1.7e308), "offset"),
    (lambda: _B10.enlarge(1.7e308).enlarge(1.7e308), "margin"),
    (lambda: ref.distance_from_angular_radius(5e-324, 32.5), "alpha"),
    (lambda: cam_mod.pixel_to_camera(1e300, 0.0, 1.0, 0.0, 0.0, 1e308, 1.0), "dx"),
    (lambda: pp.LinePercept(1e155, 0.1, -10.0, 10.0), "d"),
    # 5. unnamed errors to name
    (lambda: loc.clip_to_domain(_B3, ()), "domain"),
    (lambda: loc.predict(_B3, geo.Pose2D(0, 0, 0), domain=()), "domain"),
    (lambda: loc.consistent_integration(_B3, [BoxUnion.box([2, 2, 2], [3, 3, 3])], budget="x"),
     "budget"),
    (lambda: sim.World(others=None), "others"),
    (lambda: loc.ConstraintLocator(SPL).step(geo.Pose2D(0, 0, 0), None), "percepts"),
    (lambda: pt.ParticleFilter(SPL, 20, rng=np.random.default_rng(0)).step(
        geo.Pose2D(0, 0, 0), None), "percepts"),
    (lambda: cam_mod.CameraIntrinsics.from_fov("640", 480, 1.0, 0.8), "width"),
    (lambda: cam_mod.CameraIntrinsics.from_fov(640, 480, 5e-324, 0.8), "fov_h"),
    # 2. one rng policy: a Generator, never an int seed
    (lambda: pt.ParticleFilter(SPL, 20, rng=7), "rng"),
    (lambda: pt.ParticleFilter(SPL, 20, rng=np.random.default_rng(0)).reset(rng=7), "rng"),
])
def test_issue_10_cases_raise_a_named_value_error(call, name):
    with pytest.raises(ValueError, match=rf"(?<![A-Za-z0-9_]){name}(?![A-Za-z0-9_])"):
        call()


def test_issue_10_finite_where_the_maths_allows():
    """The corner's angle does not depend on the camera height (the ground points scale with
    it): a height of 1e308 mm gives the angle of 460 mm, not NaN. numpy scalars and 0-d
    arrays stay numbers."""
    at = ref.corner_cosine(NAO.intrinsics(), _PIXELS, 0.3, 460.0)
    for h in (1e308, 1e155, 5e-324):
        assert math.isclose(ref.corner_cosine(NAO.intrinsics(), _PIXELS, 0.3, h), at,
                            rel_tol=1e-9)
    pose = cam_mod.CameraPose(np.float32(460.0), np.array(0.3), np.int64(0))
    assert (pose.height, pose.tilt, pose.roll) == (460.0, 0.3, 0.0)


class _BrokenRepr:
    def __repr__(self) -> str:
        raise RuntimeError("no repr")


@pytest.mark.parametrize("make", [
    lambda: [[1, 2, 3], [4, 5]], lambda: 10**5000, lambda: -(10**400), _BrokenRepr,
    lambda: np.array([[1.0, 2.0], [3.0, 4.0]]) * 1e300, lambda: np.array(["a", "b"]),
    lambda: {"a": [1, 2]}, lambda: b"\xff", object, lambda: np.array(5),
    lambda: [np.nan] * 1000, lambda: np.empty((0, 3)),
], ids=["ragged", "10**5000", "-10**400", "broken repr", "array", "str array", "dict", "bytes",
        "object", "0-d", "long list", "empty"])
def test_show_never_raises(make):
    text = validation.show(make())
    assert isinstance(text, str) and 0 < len(text) <= 120
