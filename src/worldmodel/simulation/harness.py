r"""The experiments harness of chapter 4: replay logs into locators and compare them (§4.3.2).

The thesis compares the constraint locator with a Monte Carlo particle filter "on a given
path": in every step both estimates are compared with the true pose and both computation
times are recorded (figures 4.8 and 4.9). This module is that procedure, used by the book's
chapter 4.3, by ``benchmarks/bench_localization.py`` and by the tests, so that all of them cut
errors, coverage and times the same way:

* :class:`Locator` -- what a localization method must offer (``reset``, ``step``), and
  :class:`DeadReckoning`, the trivial one;
* :func:`replay` -- play a :class:`~worldmodel.simulation.logs.Log` into a locator, timing each
  step, recording the estimates and, for a locator that represents a set (``contains``), whether
  the true pose lies inside it: a :class:`Replay`;
* :func:`compare` -- the same log into several locators;
* :func:`summarize` -- statistics over many runs (seeds): mean and 95 % interval of the
  errors after the first ``skip`` frames, the truth coverage, and step-time percentiles
  (:func:`time_stats`), the figures of §4.3.2;
* :func:`step_cost_scaling` -- the constraint step's cost against percepts per frame and
  boxes of the belief, with and without the box budget;
* :func:`speed_coverage` -- the share of frames whose belief keeps the true pose, against
  the robot's speed and turn rate per frame (beyond the thesis).

Timing: :func:`replay` times ``locator.step`` alone with :func:`time.perf_counter`. The
compiled kernels of both locators are compiled (or loaded from numba's cache) by
:func:`warm_up` before the first timed step, so compile time is never charged to a step.
Times depend on the machine; the book and the benchmark report them as measured.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.geometry import Pose2D, normalize_angle
from worldmodel.simulation.logs import MAX_TIME, Frame, Log
from worldmodel.localization.percepts import Percept

__all__ = [
    "Locator", "DeadReckoning", "Replay", "replay", "compare", "warm_up", "time_stats",
    "mean_ci", "summarize", "Summary", "step_cost_scaling", "recovery_time",
    "speed_coverage", "SpeedCoverage", "speed_path", "kernels_cached", "COMPILE_SECONDS",
]

Array = NDArray[np.float64]


@runtime_checkable
class Locator(Protocol):
    """What :func:`replay` drives: a localization method.

    ``reset()`` forgets everything (called once before the first frame); ``step(odometry,
    percepts)`` takes the measured increment and the frame's percepts and returns the pose
    estimate. A locator that represents a *set* of poses may also offer ``contains(pose)``;
    :func:`replay` then records the truth coverage.

    Parameters
    ----------
    *args
        None: a protocol is not instantiated; any class with these methods is a locator.
    **kwargs
        None, as ``*args``.
    """

    def reset(self) -> None:
        """Forget everything; called once before the first frame."""
        ...

    def step(self, odometry: Pose2D, percepts: Sequence[Percept]) -> Pose2D:
        """Take one frame and return the pose estimate.

        Parameters
        ----------
        odometry : Pose2D
            The measured increment since the previous frame, in the robot frame (mm, rad).
        percepts : sequence of Percept
            The frame's percepts.

        Returns
        -------
        Pose2D
            The pose estimate after this frame (mm, rad).
        """
        ...


class DeadReckoning:
    """The trivial locator: compose the odometry onto a known start, ignore the percepts.

    Parameters
    ----------
    start : Pose2D
        The known start pose (mm, rad).

    Raises
    ------
    ValueError
        If ``start`` is not a :class:`Pose2D`.
    """

    def __init__(self, start: Pose2D) -> None:
        self.start = v.instance("start", start, Pose2D)
        self.pose = start

    def reset(self) -> None:
        """Go back to the start pose."""
        self.pose = self.start

    def step(self, odometry: Pose2D, percepts: Sequence[Percept]) -> Pose2D:
        """Compose ``odometry`` onto the current pose; the percepts are ignored.

        Parameters
        ----------
        odometry : Pose2D
            The measured increment in the robot frame (mm, rad).
        percepts : sequence of Percept
            Ignored.

        Returns
        -------
        Pose2D
            The new estimate ``pose @ odometry`` (mm, rad), also kept as ``self.pose``.

        Raises
        ------
        ValueError
            If ``odometry`` is not a :class:`Pose2D` or moves the pose beyond the float range.
        """
        v.instance("odometry", odometry, Pose2D)
        try:
            out = self.pose @ odometry
        except ValueError:
            raise ValueError(f"odometry = {odometry!r} moves the pose {self.pose!r} beyond the "
                             "float range") from None
        assert isinstance(out, Pose2D)
        self.pose = out
        return out


@dataclass(frozen=True)
class Replay:
    """The result of :func:`replay`.

    Parameters
    ----------
    estimates, truth : numpy.ndarray
        ``(n, 3)`` poses ``(x, y, alpha)`` (mm, mm, rad).
    step_times : numpy.ndarray
        ``(n,)`` wall-clock seconds of each ``locator.step`` (``time.perf_counter``).
    position_errors : numpy.ndarray
        ``(n,)`` Euclidean distance estimate-truth, mm.
    heading_errors : numpy.ndarray
        ``(n,)`` estimate minus truth heading, wrapped to (-pi, pi], rad.
    coverage : numpy.ndarray of bool or None, optional
        ``(n,)`` whether the locator's set contains the true pose after each step, or None
        for a locator without ``contains``.
    name : str, optional
        The locator's name (its class name unless given).
    metadata : dict, optional
        The replayed log's metadata (a copy); not compared by ``==``.
    """

    estimates: Array
    truth: Array
    step_times: Array
    position_errors: Array
    heading_errors: Array
    coverage: NDArray[np.bool_] | None = None
    name: str = ""
    metadata: dict[str, Any] = field(default_factory=dict, compare=False)

    __hash__ = None  # type: ignore[assignment]

    def __len__(self) -> int:
        return len(self.step_times)

    def summary(self, skip: int = 0) -> dict[str, float]:
        """Errors and times of this run after the first ``skip`` frames.

        The units are in the keys, as in :func:`time_stats` and :class:`Summary`:
        ``mean_position_error_mm``, ``median_position_error_mm``, ``max_position_error_mm``;
        ``mean_heading_error_deg`` (of the absolute heading error); ``mean_step_ms``,
        ``median_step_ms``, ``max_step_ms``; and, for a set-valued locator, ``coverage`` (the
        share of frames whose set contains the truth).

        Parameters
        ----------
        skip : int, optional
            Frames left out at the start (the locator settling), ``0 <= skip < len(self)``.

        Returns
        -------
        dict of str to float
            The statistics above.

        Raises
        ------
        ValueError
            If ``skip`` is negative or not smaller than the number of frames.
        """
        skip = v.integer("skip", skip, minimum=0)
        if len(self) <= skip:
            raise ValueError(f"skip must be smaller than the number of frames ({len(self)}), "
                             f"got {skip}")
        pe, he = self.position_errors[skip:], np.abs(self.heading_errors[skip:])
        st = self.step_times[skip:]
        ms = 1e3 * st
        out = {"mean_position_error_mm": float(pe.mean()),
               "median_position_error_mm": float(np.median(pe)),
               "max_position_error_mm": float(pe.max()),
               "mean_heading_error_deg": math.degrees(float(he.mean())),
               "mean_step_ms": float(ms.mean()), "median_step_ms": float(np.median(ms)),
               "max_step_ms": float(ms.max())}
        if self.coverage is not None:
            out["coverage"] = float(np.mean(self.coverage[skip:]))
        return out


_WARM = {"done": False}

#: about how long the first compile of both locators' kernels takes on a 2-core machine, s
#: (measured with an empty numba cache; README "How long it takes")
COMPILE_SECONDS = 110


def _dispatchers() -> list[Any]:
    """The numba dispatchers of both locators' kernel modules."""
    from numba.core.registry import CPUDispatcher
    from worldmodel.localization import constraint_kernels, particle_kernels
    return [obj for mod in (constraint_kernels, particle_kernels) for obj in vars(mod).values()
            if isinstance(obj, CPUDispatcher)]


def kernels_cached() -> bool | None:
    """Whether numba's cache holds machine code for every kernel of both locators.

    Reads each dispatcher's cache index (numba rejects an index whose source stamp is older than
    the module, so an edited module counts as not cached). None if the cache cannot be read
    (a numba without these internals, or ``NUMBA_DISABLE_JIT=1``).

    Returns
    -------
    bool or None
    """
    try:
        disps = _dispatchers()
        if not disps:
            return None
        return all(bool(d._cache._cache_file._load_index()) for d in disps)
    except Exception:                                   # numba internals: say "unknown"
        return None


def warm_up(*, quiet: bool = False) -> None:
    """Compile (or load from numba's cache) the kernels of both chapter-4 locators.

    Once per process, by running the constraint locator on a small made-up frame and the
    particle filter through a short kidnapping (so that every kernel of both is compiled).
    :func:`replay` calls it before it times anything. When the kernels are not in numba's cache yet (a fresh machine,
    or a kernel module changed), it says so on standard error before it compiles -- about
    :data:`COMPILE_SECONDS` s, once per machine -- and how long it took after.

    Parameters
    ----------
    quiet : bool, optional
        Say nothing (default False).

    Raises
    ------
    ValueError
        If ``quiet`` is not a bool.
    """
    quiet = v.flag("quiet", quiet)
    if _WARM["done"]:
        return
    cold = not quiet and kernels_cached() is False
    if cold:
        print(f"compiling the localization kernels for this machine (numba, once; about "
              f"{COMPILE_SECONDS} s) ...", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
    from worldmodel.core.field import SPL_2010
    from worldmodel.localization.constraint_locator import ConstraintLocator
    from worldmodel.localization.particle_filter import ParticleFilter
    from worldmodel.localization.percepts import LandmarkPercept, LinePercept
    frame = [LinePercept(800.0, 0.3, -400.0, 300.0), LandmarkPercept("yellow", 2500.0, 0.2)]
    step = Pose2D(20.0, 0.0, 0.01)
    for est in ("centre", "point"):
        lc = ConstraintLocator(SPL_2010, estimator=est)
        lc.step(step, frame)
        lc.step(step, frame)
        lc.contains(Pose2D(0.0, 0.0, 0.0))
    # a short kidnapping, so that the particle filter also resamples and resets from percepts
    from worldmodel.simulation import simulator
    log = simulator.kidnap_scenario(np.random.default_rng(0), n_frames=30, kidnap_frame=15)
    pf = ParticleFilter(SPL_2010, 50, rng=np.random.default_rng(0))
    for f in log.frames:
        pf.step(f.odometry, f.percepts)
    pf.resample(force=True)
    _WARM["done"] = True
    if cold:
        print(f"compiled in {time.perf_counter() - t0:.0f} s; later processes load them from "
              "numba's cache", file=sys.stderr, flush=True)


def replay(log: Log, locator: Locator, *,
           observe: Callable[[Frame, Locator, Pose2D], None] | None = None,
           name: str | None = None, warm: bool = True) -> Replay:
    """Play ``log`` into ``locator`` (the log player of §4.3.1).

    Calls ``locator.reset()``, then for each frame ``locator.step(frame.odometry,
    frame.percepts)``, timing each step with :func:`time.perf_counter`; after each step, if
    the locator has ``contains``, whether its set holds the true pose, and
    ``observe(frame, locator, estimate)`` if given (to capture boxes or particles). Neither
    is timed. The truth is never passed to the locator.

    Parameters
    ----------
    log : Log
        The recorded run.
    locator : Locator
        The localization method (``reset`` and ``step``, optionally ``contains``).
    observe : callable or None, optional
        ``observe(frame, locator, estimate)``, called after each step, untimed (default
        None).
    name : str or None, optional
        The name of the result; ``None`` (default): the locator's class name.
    warm : bool, optional
        Call :func:`warm_up` first (default), so that no step is charged compile time.

    Returns
    -------
    Replay
        The estimates, the truth, the step times (s), the errors (mm, rad) and the coverage.

    Raises
    ------
    ValueError
        If ``locator`` lacks ``reset``/``step`` or a step returns something other than a
        :class:`~worldmodel.core.geometry.Pose2D`; if ``log`` is not a :class:`Log`,
        ``name`` not a string, ``observe`` not callable or ``warm`` not a bool.
    """
    v.instance("log", log, Log)
    if name is not None:
        v.text("name", name)
    warm = v.flag("warm", warm)
    if not callable(getattr(locator, "reset", None)) or not callable(getattr(locator, "step", None)):
        raise ValueError(f"locator must have reset() and step(odometry, percepts), got "
                         f"{type(locator).__name__}")
    if observe is not None and not callable(observe):
        raise ValueError(f"observe must be callable or None, got {type(observe).__name__}")
    if warm:
        warm_up()
    contains = getattr(locator, "contains", None)
    n = len(log.frames)
    est = np.empty((n, 3))
    times = np.empty(n)
    cover = np.zeros(n, dtype=bool) if callable(contains) else None
    clock = time.perf_counter
    locator.reset()
    for k, frame in enumerate(log.frames):
        t0 = clock()
        out = locator.step(frame.odometry, frame.percepts)
        times[k] = clock() - t0
        if not isinstance(out, Pose2D):
            raise ValueError(f"locator.step must return a Pose2D, got {type(out).__name__} at "
                             f"frame {k}")
        est[k] = out.x, out.y, out.alpha
        if cover is not None:
            cover[k] = bool(contains(frame.truth))  # type: ignore[misc]
        if observe is not None:
            observe(frame, locator, out)
    truth = log.truth
    pos_err = np.hypot(est[:, 0] - truth[:, 0], est[:, 1] - truth[:, 1])
    head_err = np.asarray(normalize_angle(est[:, 2] - truth[:, 2]), dtype=float).reshape(n)
    return Replay(est, truth, times, pos_err, head_err, cover,
                  name if name is not None else type(locator).__name__, dict(log.metadata))


def compare(log: Log, locators: Mapping[str, Locator], *, warm: bool = True
            ) -> dict[str, Replay]:
    """Replay the same ``log`` into each of ``locators`` (name -> locator), in order.

    Parameters
    ----------
    log : Log
        The recorded run.
    locators : mapping of str to Locator
        The locators by name, at least one.
    warm : bool, optional
        Call :func:`warm_up` first (default), as :func:`replay`.

    Returns
    -------
    dict of str to Replay
        The :func:`replay` of each locator, under its name.

    Raises
    ------
    ValueError
        If ``locators`` is not a non-empty mapping with string names, or as :func:`replay`.
    """
    if not isinstance(locators, Mapping) or not locators:
        raise ValueError(f"locators must be a non-empty mapping name -> locator, got "
                         f"{type(locators).__name__}")
    warm = v.flag("warm", warm)
    for name in locators:
        v.text(f"locators' name {name!r}", name)
    return {name: replay(log, lc, name=name, warm=warm) for name, lc in locators.items()}


def time_stats(step_times: Sequence[float] | Array) -> dict[str, float]:
    """Mean, median, 90th and 99th percentile and maximum of step times, in milliseconds.

    Parameters
    ----------
    step_times : array_like
        Step durations in seconds, each in [0, ``MAX_TIME``]; at least one.

    Returns
    -------
    dict of str to float
        ``mean_ms``, ``median_ms``, ``p90_ms``, ``p99_ms`` and ``max_ms``, in ms (the mean
        is what a long run costs, the median a typical step).

    Raises
    ------
    ValueError
        If ``step_times`` is empty, not finite, or holds a duration outside [0, ``MAX_TIME``].
    """
    t = v.finite_array("step_times", step_times, nonempty=True).ravel()
    if np.any(t < 0) or np.any(t > MAX_TIME):
        raise ValueError(f"step_times must be durations in [0, {MAX_TIME:g}] s, got "
                         f"{v.show(t)}")
    t = 1000.0 * t
    return {"mean_ms": float(np.mean(t)), "median_ms": float(np.median(t)),
            "p90_ms": float(np.percentile(t, 90)),
            "p99_ms": float(np.percentile(t, 99)), "max_ms": float(t.max())}


def mean_ci(values: Sequence[float] | Array, level: float = 0.95) -> tuple[float, float]:
    """Mean and the half-width of its ``level`` confidence interval.

    Student's t over the values, e.g. one per seed; the half-width is 0 for a single value.

    Parameters
    ----------
    values : array_like
        The values, finite, at least one.
    level : float, optional
        Confidence level, in the open interval (0, 1) (default 0.95).

    Returns
    -------
    mean, half_width : float
        The mean of ``values`` and the half-width of its confidence interval, in the unit of
        the values.

    Raises
    ------
    ValueError
        If ``values`` is empty or not finite, ``level`` lies outside (0, 1), or the result
        overflows.
    """
    from scipy import stats
    x = v.finite_array("values", values, nonempty=True).ravel()
    level = v.in_range("level", level, 0.0, 1.0, closed=False)
    if x.size == 1:
        return float(x[0]), 0.0
    # the mean and the spread of values near 1.8e308 overflow: scale to the largest first
    scale = float(np.max(np.abs(x))) or 1.0
    y = x / scale
    half = float(stats.t.ppf(0.5 + level / 2, x.size - 1) * y.std(ddof=1) / math.sqrt(x.size))
    return v.finite_result((float(y.mean()) * scale, half * scale),
                           "the mean and its confidence interval", values=x, level=level)


@dataclass(frozen=True)
class Summary:
    """Statistics of one locator over many runs (:func:`summarize`).

    ``position_error_mm`` and ``heading_error_deg`` are (mean, 95 % half-width) over the runs
    of each run's mean error after ``skip`` frames; ``coverage`` likewise (a share, or None);
    ``times_ms`` the percentiles of all step times pooled (:func:`time_stats`, after the skip
    as well); ``runs`` the number of runs. Units are in the names, as in
    :meth:`Replay.summary`.

    Parameters
    ----------
    position_error_mm : tuple of float
        (mean, 95 % half-width) of the runs' mean position errors, mm.
    heading_error_deg : tuple of float
        (mean, 95 % half-width) of the runs' mean absolute heading errors, degrees.
    coverage : tuple of float or None
        (mean, 95 % half-width) of the runs' truth coverage (a share), or None for a locator
        without ``contains``.
    times_ms : dict of str to float
        The pooled step-time percentiles of :func:`time_stats`, ms.
    runs : int
        The number of runs.
    skip : int
        The frames left out at the start of each run.
    """

    position_error_mm: tuple[float, float]
    heading_error_deg: tuple[float, float]
    coverage: tuple[float, float] | None
    times_ms: dict[str, float]
    runs: int
    skip: int


def summarize(runs: Sequence[Replay], skip: int = 30) -> Summary:
    """Pool replays of one locator (e.g. one per seed) into a :class:`Summary`.

    Parameters
    ----------
    runs : sequence of Replay
        The replays, at least one.
    skip : int, optional
        Frames left out at the start of each run, ``>= 0`` and smaller than every run's
        length (default 30).

    Returns
    -------
    Summary
        The errors' means and 95 % intervals over the runs, the coverage and the pooled
        step times.

    Raises
    ------
    ValueError
        If ``runs`` is empty or holds something other than a :class:`Replay`, or ``skip`` is
        negative or not smaller than a run's length.
    """
    runs = v.sequence("runs", runs, "a non-empty sequence of Replay")
    if not runs or not all(isinstance(r, Replay) for r in runs):
        raise ValueError("runs must be a non-empty sequence of Replay")
    skip = v.integer("skip", skip, minimum=0)
    sums = [r.summary(skip) for r in runs]
    pe = mean_ci([s["mean_position_error_mm"] for s in sums])
    he = mean_ci([s["mean_heading_error_deg"] for s in sums])
    cov = (mean_ci([s["coverage"] for s in sums])
           if all("coverage" in s for s in sums) else None)
    times = time_stats(np.concatenate([r.step_times[skip:] for r in runs]))
    return Summary(pe, he, cov, times, len(runs), int(skip))


#: the most percepts per frame :func:`step_cost_scaling` looks for (a robot on the SPL field
#: sees at most about 40 percepts over seven head pans)
MAX_SCALING_PERCEPTS = 32
#: the most boxes of a start belief in :func:`step_cost_scaling`
MAX_SCALING_BOXES = 100_000


def _frame_with(world: Any, per: Any, n: int, rng: np.random.Generator
                ) -> tuple[Pose2D, list[Percept]]:
    """A random pose and ``n`` percepts seen from it (several head pans merged)."""
    from worldmodel.simulation import simulator
    lo, hi = world.field.domain
    for _ in range(10_000):
        pose = Pose2D(*rng.uniform(0.75 * lo, 0.75 * hi))
        pool: list[Percept] = []
        for pan in np.linspace(-1.5, 1.5, 7):
            pool.extend(simulator.perceive(world, pose, float(pan), per, rng))
        if len(pool) >= n:
            return pose, [pool[i] for i in rng.choice(len(pool), n, replace=False)]
    raise ValueError(f"percepts: no pose of 10000 random ones sees {n} percepts")


def _best_time(locator: Any, odo: Pose2D, percepts: list[Percept], reps: int) -> float:
    best = math.inf
    for _ in range(reps):
        locator.reset()
        t0 = time.perf_counter()
        locator.step(odo, percepts)
        best = min(best, time.perf_counter() - t0)
    return best


def step_cost_scaling(rng: np.random.Generator, *, percepts: Sequence[int] = (1, 2, 4, 6, 8, 12, 16),
                      boxes: Sequence[int] = (1, 10, 30, 100, 300, 1000), frames: int = 20,
                      max_boxes: int = 60, reps: int = 5) -> dict[str, dict[int, dict[str, float]]]:
    """How the constraint step's cost grows (the thesis warns that the box count grows).

    Tracking on the SPL field with noise bounded by the tolerances: for each number of
    percepts per frame, ``frames`` random frames (pose, that many percepts, a start belief of
    600 x 600 mm x 0.6 rad 80 mm behind); for each number of boxes of the belief, a start
    belief of that many 100 x 100 mm x 0.1 rad boxes around the start and 4 percepts. Each
    step is timed ``reps`` times (best kept), with the box budget ``max_boxes`` and without a
    budget. Returns ``{"percepts": {n: stats}, "boxes": {n: stats}}`` with the medians over
    the frames: ``budget_us``, ``no_budget_us``, ``boxes_budget``, ``boxes_no_budget``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the frames and start beliefs.
    percepts : sequence of int, optional
        Numbers of percepts per frame, each in [1, ``MAX_SCALING_PERCEPTS``] (32).
    boxes : sequence of int, optional
        Numbers of boxes of the start belief, each in [1, ``MAX_SCALING_BOXES``] (100000).
    frames : int, optional
        Random frames per count, in [1, 10000] (default 20).
    max_boxes : int, optional
        The box budget of the budgeted step, in [1, 2**40] (default 60).
    reps : int, optional
        Timings of each step (the best is kept), in [1, 10000] (default 5).

    Returns
    -------
    dict
        ``{"percepts": {n: stats}, "boxes": {n: stats}}``; each ``stats`` a dict of the
        medians ``budget_us`` and ``no_budget_us`` (step times, microseconds) and
        ``boxes_budget`` and ``boxes_no_budget`` (boxes after the step).

    Raises
    ------
    ValueError
        If an argument lies out of range, or no random pose sees the number of percepts asked
        for.
    """
    from worldmodel.simulation import simulator
    from worldmodel.core.field import SPL_2010
    from worldmodel.constraints.intervals import BoxUnion
    from worldmodel.localization.constraint_locator import ConstraintLocator
    rng = v.generator("rng", rng)
    percepts = [v.integer(f"percepts[{i}]", n, minimum=1, maximum=MAX_SCALING_PERCEPTS)
                for i, n in enumerate(v.sequence("percepts", percepts, "a sequence of counts"))]
    boxes = [v.integer(f"boxes[{i}]", m, minimum=1, maximum=MAX_SCALING_BOXES)
             for i, m in enumerate(v.sequence("boxes", boxes, "a sequence of counts"))]
    frames = v.integer("frames", frames, minimum=1, maximum=10_000)
    max_boxes = v.integer("max_boxes", max_boxes, minimum=1, maximum=2 ** 40)
    reps = v.integer("reps", reps, minimum=1, maximum=10_000)
    warm_up()
    world = simulator.World(SPL_2010)
    per = simulator.SensorModel(noise=simulator.SensorNoise(model="uniform"))
    out: dict[str, dict[int, dict[str, float]]] = {"percepts": {}, "boxes": {}}

    def run(key: str, x: int, n_percepts: int, start_belief: Callable[[Array], BoxUnion]) -> None:
        t: dict[bool, list[float]] = {True: [], False: []}
        nb: dict[bool, list[int]] = {True: [], False: []}
        for _ in range(frames):
            pose, chosen = _frame_with(world, per, n_percepts, rng)
            start = pose @ Pose2D(-80.0, 0.0, 0.0)
            assert isinstance(start, Pose2D)
            init = start_belief(np.array(start.as_tuple()))
            odo = Pose2D(80.0, 0.0, 0.0)
            for budget in (True, False):
                lc = ConstraintLocator(SPL_2010, initial=init,
                                       max_boxes=max_boxes if budget else 10**9,
                                       chain_cap=None if budget else 10**9)
                t[budget].append(_best_time(lc, odo, chosen, reps))
                nb[budget].append(lc.boxes.n)
        out[key][x] = {"budget_us": 1e6 * float(np.median(t[True])),
                       "no_budget_us": 1e6 * float(np.median(t[False])),
                       "boxes_budget": float(np.median(nb[True])),
                       "boxes_no_budget": float(np.median(nb[False]))}

    for n in percepts:
        run("percepts", int(n), int(n),
            lambda s0: BoxUnion.box(s0 - [300.0, 300.0, 0.3], s0 + [300.0, 300.0, 0.3]))
    for m in boxes:
        def scattered(s0: Array, m: int = int(m)) -> BoxUnion:
            lo = s0 + rng.uniform([-400.0, -400.0, -0.3], [300.0, 300.0, 0.2], size=(m, 3))
            return BoxUnion(np.stack((lo, lo + [100.0, 100.0, 0.1]), axis=-1))
        run("boxes", int(m), 4, scattered)
    return out


#: the circle the robot of :func:`speed_path` walks on: centre (mm) and radius (mm)
SPEED_PATH_CENTRE = (-1500.0, 0.0)
SPEED_PATH_RADIUS = 1200.0
#: the longest head-scan period of :func:`speed_path`, frames
MAX_SPEED_PATH_PERIOD = 10 ** 9


def speed_path(speed: float, turn: float, n_frames: int, *, pan_amplitude: float = 0.5,
               pan_period: float = 60.0) -> tuple[Any, ...]:
    """A path with a given translation and turn per frame, independent of each other.

    The robot's positions lie on the circle of radius :data:`SPEED_PATH_RADIUS` about
    :data:`SPEED_PATH_CENTRE` (inside the SPL field's lines), consecutive ones ``speed`` mm
    apart (chords); its heading turns by ``turn`` rad per frame, whatever the direction it
    walks (a robot that turns while it walks, so that the odometry's translation takes every
    direction of the robot frame). The head scans as in the circle walk.

    Parameters
    ----------
    speed : float
        Translation per frame, mm, in (0, 2 ``SPEED_PATH_RADIUS``).
    turn : float
        Turn per frame, rad, in [0, pi].
    n_frames : int
        Frames, in [1, 100000].
    pan_amplitude, pan_period : float, optional
        The head scan (:func:`~worldmodel.simulation.simulator.head_scan`): amplitude in
        [0, pi] rad (default 0.5), period in [1, 1e9] frames (default 60).

    Returns
    -------
    tuple of PathFrame
        The frames.

    Raises
    ------
    ValueError
        If an argument lies out of range.
    """
    from worldmodel.simulation import simulator
    r = SPEED_PATH_RADIUS
    sp = v.in_range("speed", speed, 0.0, 2.0 * r)
    if not sp > 0.0 or not sp < 2.0 * r:
        raise ValueError(f"speed must lie in (0, {2 * r:g}) mm, got {speed!r}")
    tn = v.in_range("turn", turn, 0.0, math.pi)
    n = v.integer("n_frames", n_frames, minimum=1, maximum=100_000)
    amp = v.in_range("pan_amplitude", pan_amplitude, 0.0, math.pi)
    period = v.in_range("pan_period", pan_period, 1.0, float(MAX_SPEED_PATH_PERIOD))
    pans = simulator.head_scan(n, amp, period)
    step = 2.0 * math.asin(0.5 * sp / r)                  # the arc whose chord is `speed`
    cx, cy = SPEED_PATH_CENTRE
    return tuple(simulator.PathFrame(
        Pose2D(cx + r * math.cos(-0.5 * math.pi + i * step),
               cy + r * math.sin(-0.5 * math.pi + i * step),
               normalize_angle(i * tn)), float(pans[i])) for i in range(n))


@dataclass(frozen=True)
class SpeedCoverage:
    """The result of :func:`speed_coverage`.

    Parameters
    ----------
    speeds, turns : numpy.ndarray
        The grid's translations (mm per frame) and turns (rad per frame).
    kept : numpy.ndarray
        Shape ``(len(speeds), len(turns))``: the share of frames whose belief contains the
        true pose.
    silent : numpy.ndarray
        The same shape: the share of frames that lost the true pose while the step found no
        contradiction in the data (:attr:`StepInfo.contradicted
        <worldmodel.localization.constraint_locator.StepInfo>` False) -- a loss nothing
        reported.
    frames : int
        Frames per grid cell (runs times frames per run).
    """

    speeds: Array
    turns: Array
    kept: Array
    silent: Array
    frames: int

    @property
    def worst(self) -> float:
        """The smallest share of frames kept over the grid."""
        return float(np.min(self.kept))


def speed_coverage(rng: np.random.Generator, *,
                   speeds: Sequence[float] = (100.0, 250.0, 500.0, 750.0, 1000.0),
                   turns: Sequence[float] = (0.05, 0.2, 0.4, 0.7), n_frames: int = 40,
                   runs: int = 2, noise: str = "gaussian",
                   odometry_k: float = 3.0,
                   margin: ArrayLike | None = None) -> SpeedCoverage:
    """The share of frames that keep the true pose, against speed and turn (beyond §4.3).

    For every pair of a translation and a turn per frame, ``runs`` walks of ``n_frames``
    frames along :func:`speed_path` are simulated on the SPL field (a Nao, the default head
    scan) and replayed into a :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`
    started from the whole field; a frame keeps the truth if the belief after its step
    contains the true pose.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the simulated noise.
    speeds : sequence of float, optional
        Translations per frame, mm (each as :func:`speed_path` allows).
    turns : sequence of float, optional
        Turns per frame, rad, each in [0, pi].
    n_frames : int, optional
        Frames per run, in [1, 100000] (default 40).
    runs : int, optional
        Runs per grid cell, in [1, 10000] (default 2).
    noise : {"gaussian", "uniform"}, optional
        ``"gaussian"``: the simulator's default sensor and odometry noise; ``"uniform"``:
        both bounded (:class:`~worldmodel.simulation.simulator.SensorNoise` and
        :class:`~worldmodel.simulation.simulator.OdometryNoise` with ``model="uniform"``).
    odometry_k : float, optional
        The locator's ``odometry_k`` (default 3; 0: the fixed margin alone).
    margin : float or array_like, shape (3,), optional
        The locator's fixed ``margin`` (mm, mm, rad; default: the locator's default).

    Returns
    -------
    SpeedCoverage
        The shares per grid cell.

    Raises
    ------
    ValueError
        If an argument lies out of range.
    """
    from worldmodel.simulation import simulator
    from worldmodel.core.field import SPL_2010
    from worldmodel.localization.constraint_locator import ConstraintLocator
    rng = v.generator("rng", rng)
    sp = v.finite_array("speeds", speeds, ndim=(1,), nonempty=True)
    tn = v.finite_array("turns", turns, ndim=(1,), nonempty=True)
    top = 2.0 * SPEED_PATH_RADIUS
    if not np.all((sp > 0.0) & (sp < top)):
        raise ValueError(f"speeds must lie in (0, {top:g}) mm per frame, got {v.show(sp)}")
    if not np.all((tn >= 0.0) & (tn <= math.pi)):
        raise ValueError(f"turns must lie in [0, pi] rad per frame, got {v.show(tn)}")
    n = v.integer("n_frames", n_frames, minimum=1, maximum=100_000)
    runs = v.integer("runs", runs, minimum=1, maximum=10_000)
    v.choice("noise", noise, ("gaussian", "uniform"))
    odometry_k = v.positive_scalar("odometry_k", odometry_k, allow_zero=True)
    world = simulator.World(SPL_2010, simulator.NAO_V3)
    per = simulator.SensorModel(noise=simulator.SensorNoise(model=noise))
    odo = simulator.OdometryNoise(model=noise)
    kept = np.zeros((len(sp), len(tn)))
    silent = np.zeros_like(kept)
    for i, x in enumerate(sp.tolist()):
        for j, t in enumerate(tn.tolist()):
            ok = quiet = 0
            for _ in range(runs):
                log = simulator.simulate(world, speed_path(x, t, n), per, odo, rng)
                lc = ConstraintLocator(SPL_2010, odometry_k=odometry_k, margin=margin)
                for f in log.frames:
                    lc.step(f.odometry, f.percepts)
                    if lc.contains(f.truth):
                        ok += 1
                    elif not lc.info.contradicted:
                        quiet += 1
            kept[i, j] = ok / (runs * n)
            silent[i, j] = quiet / (runs * n)
    return SpeedCoverage(sp.copy(), tn.copy(), kept, silent, runs * n)


def recovery_time(position_errors: Sequence[float] | Array, start: int, *,
                  bound: float = 500.0, hold: int = 10) -> int | None:
    """Frames after ``start`` (a kidnapping) until the position error stays below ``bound``.

    Below ``bound`` for ``hold`` frames in a row: the recovery time of chapter 4.2's
    kidnapping experiment.

    Parameters
    ----------
    position_errors : array_like, shape (n,)
        The position error (mm) in each frame of a replayed log
        (:attr:`Replay.position_errors`).
    start : int
        The frame of the kidnapping, ``0 <= start < n``.
    bound : float, optional
        The error (mm) the estimate must stay below, positive.
    hold : int, optional
        For how many consecutive frames, at least 1. The last window checked is the one
        ending with the log's last frame.

    Returns
    -------
    int or None
        The first ``i >= 0`` with ``position_errors[start + i : start + i + hold] < bound``
        everywhere; None if there is none within the log.

    Raises
    ------
    ValueError
        If an argument is out of its range (errors not finite, ``start`` outside the log).
    """
    err = v.finite_array("position_errors", position_errors, ndim=(1,), nonempty=True)
    start = v.integer("start", start, minimum=0, maximum=len(err) - 1)
    bound = v.positive_scalar("bound", bound)
    hold = v.integer("hold", hold, minimum=1, maximum=10**7)
    e = err[start:] < bound
    for i in range(len(e) - hold + 1):
        if e[i:i + hold].all():
            return i
    return None


if __name__ == "__main__":          # `python -m worldmodel.simulation.harness`: compile now
    warm_up()
