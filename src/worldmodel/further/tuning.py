r"""Parameters found by an evolutionary search in simulation (chapter 5.2, beyond the thesis).

The thesis' §5.1 ("Weitere Arbeit") suggests "evolutionary methods in simulation" to choose
the tolerances ε and the enlargement factor δ of the interval hull (3.41). This module runs
such a search, used by chapter 5.2 of the book and by ``benchmarks/bench_parameters.py``:
:func:`tune` runs :func:`scipy.optimize.differential_evolution` over a :class:`SearchSpace` --
the constraint locator's ε scale, the prediction's enlargement λ of (4.33) and the package's
additive margins, or the particle filter's motion and sensor noise -- with the mean position
error over training logs as the objective; :func:`evaluate` measures a parameter vector on
other (held-out) logs.

δ itself is not searched: the constraint locator has none. It keeps its belief within a box
budget by merging the pairs whose hull adds the least volume
(:func:`worldmodel.localization.constraint_locator.reduce_boxes`) instead of Algorithm 3's
test (3.41), whose merges cascade. λ, the factor by which the prediction grows a set, is
tuned in its place; the thesis leaves it to experiment too (§4.2.1).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from worldmodel.core import parallel
from worldmodel.core import validation as v
from worldmodel.core.field import SPL_2010
from worldmodel.further.inconsistency import MAX_STUDY_FRAMES
from worldmodel.localization.constraint_locator import ConstraintLocator
from worldmodel.localization.percepts import Tolerances
from worldmodel.simulation import harness as ex
from worldmodel.simulation.logs import Log

__all__ = [
    "SearchSpace", "CONSTRAINT_SPACE", "PARTICLE_SPACE", "parameter_log", "make_locator",
    "evaluate", "objective", "TuneResult", "tune",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SearchSpace:
    """The parameters a :func:`tune` search varies: their names, bounds and defaults.

    The defaults are the package's (the start of the search).

    Parameters
    ----------
    kind : {"constraint", "particle"}
        The locator the parameters are of.
    names : tuple of str
        The parameters' names, non-empty strings, at least one.
    lower, upper : tuple of float
        The bounds of each parameter, ``lower <= upper``, in the unit of the parameter.
    default : tuple of float
        The package's default of each parameter, within its bounds.

    Raises
    ------
    ValueError
        If ``kind`` is neither kind, ``names`` is not a sequence or ``lower``, ``upper``,
        ``default`` not finite numbers, the tuples are empty or of different lengths, a name
        is empty, a lower bound exceeds its upper one or a default lies outside its bounds.
    """

    kind: str
    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    default: tuple[float, ...]

    def __post_init__(self) -> None:
        v.choice("kind", self.kind, ("constraint", "particle"))
        names = tuple(v.sequence("names", self.names, "a sequence of parameter names"))
        cols = {f: v.finite_array(f, getattr(self, f), ndim=(1,))
                for f in ("lower", "upper", "default")}
        n = len(names)
        if n == 0 or any(len(c) != n for c in cols.values()):
            raise ValueError("names, lower, upper and default must have the same length > 0, "
                             f"got {n}, {len(cols['lower'])}, {len(cols['upper'])} and "
                             f"{len(cols['default'])}")
        for name, lo, hi, d in zip(names, cols["lower"], cols["upper"], cols["default"]):
            v.text("names", name, nonempty=True)
            lo, hi = v.ordered_pair(f"lower of {name}", lo, f"upper of {name}", hi)
            if not lo <= v.finite_scalar(f"default of {name}", d) <= hi:
                raise ValueError(f"default of {name} must lie in [{lo:g}, {hi:g}], got {d!r}")

    @property
    def bounds(self) -> list[tuple[float, float]]:
        """The ``(lower, upper)`` bounds of each parameter."""
        return list(zip(self.lower, self.upper))

    def check(self, name: str, x: Sequence[float] | Array) -> Array:
        """``x`` as a vector of this space, inside the bounds (ValueError naming ``name``).

        Parameters
        ----------
        name : str
            The argument's name, for the error message.
        x : array_like
            One value per parameter, in the order of ``names``.

        Returns
        -------
        numpy.ndarray
            ``x`` as a float vector.

        Raises
        ------
        ValueError
            If ``name`` is not a non-empty string, or ``x`` is not a finite vector of the
            space's length or lies outside the bounds.
        """
        name = v.text("name", name, nonempty=True)
        arr = v.finite_array(name, x, ndim=(1,), last=len(self.names))
        if np.any(arr < self.lower) or np.any(arr > self.upper):
            raise ValueError(f"{name} must lie within the bounds {self.bounds} of "
                             f"{self.names}, got {v.show(arr)}")
        return arr


#: the constraint locator's parameters: a factor on all tolerances ε, the enlargement λ of
#: the prediction (4.33) (tuned in place of the hull's δ of (3.41), which the locator does not
#: use), the package's additive margins per step (mm, rad)
CONSTRAINT_SPACE = SearchSpace("constraint", ("eps_scale", "lam", "margin_xy", "margin_alpha"),
                               (0.5, 1.0, 0.0, 0.0), (2.0, 1.3, 60.0, 0.08),
                               (1.0, 1.0, 5.0 * math.sqrt(2.0), 0.005))
#: the particle filter's noise parameters: the uniform motion noise per step (mm, rad), the
#: slip share (translation and rotation alike) and a factor on all sensor-model sigmas
PARTICLE_SPACE = SearchSpace("particle", ("motion_xy", "motion_angle", "slip", "sensor_scale"),
                             (0.0, 0.0, 0.0, 0.5), (20.0, 0.02, 0.3, 2.0),
                             (5.0, 0.005, 0.10, 1.0))
_SPACES = {"constraint": CONSTRAINT_SPACE, "particle": PARTICLE_SPACE}


def parameter_log(rng: np.random.Generator, n_frames: int = 100, *,
                  false_line_rate: float = 0.15) -> Log:
    """A log of §5.2: the circle walk of figure 4.9 with spurious lines.

    Default gaussian percept and odometry noise, so percepts outside the tolerances occur,
    with ``false_line_rate`` spurious lines per frame; the locators start from the whole field.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness.
    n_frames : int, optional
        Number of frames of the lap, 2 to ``MAX_STUDY_FRAMES`` (100000; default 100).
    false_line_rate : float, optional
        Expected spurious lines per frame, >= 0 (at most 1000; default 0.15).

    Returns
    -------
    Log
        The run of :func:`~worldmodel.simulation.simulator.circle_scenario`.

    Raises
    ------
    ValueError
        If an argument has the wrong type or lies out of range.
    """
    from worldmodel.simulation import simulator
    rng = v.generator("rng", rng)
    n = v.integer("n_frames", n_frames, minimum=2, maximum=MAX_STUDY_FRAMES)
    rate = v.positive_scalar("false_line_rate", false_line_rate, allow_zero=True)
    return simulator.circle_scenario(rng, n, perception=simulator.SensorModel(
        false_line_rate=rate))


def make_locator(kind: Literal["constraint", "particle"], x: Sequence[float] | Array, *,
                 seed: int = 0, n_particles: int = 100) -> Any:
    """The locator of ``kind`` with parameters ``x`` of its :class:`SearchSpace`.

    ``"constraint"``: :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`
    with ``Tolerances().scaled(eps_scale)``, ``lam`` and ``margin = (margin_xy, margin_xy,
    margin_alpha)``. ``"particle"``:
    :class:`~worldmodel.localization.particle_filter.ParticleFilter` with ``n_particles``,
    ``MotionNoise(xy, angle, slip, slip)`` (other fields default) and the default
    :class:`~worldmodel.localization.particle_filter.SensorModel` with every sigma
    times ``sensor_scale``; its random numbers come from ``numpy.random.default_rng(seed)``.

    Parameters
    ----------
    kind : {"constraint", "particle"}
        The locator: the constraint locator or the particle filter.
    x : array_like
        A parameter vector of the kind's :class:`SearchSpace` (:data:`CONSTRAINT_SPACE`,
        :data:`PARTICLE_SPACE`), inside its bounds.
    seed : int, optional
        Seed of the particle filter, in [0, 2**63 - 1] (default 0; unused by the constraint
        locator).
    n_particles : int, optional
        Number of particles, in [1, 100000] (default 100; unused by the constraint locator).

    Returns
    -------
    ConstraintLocator or ParticleFilter
        The locator on the SPL field.

    Raises
    ------
    ValueError
        If ``kind`` is neither kind, ``x`` lies outside the space's bounds, or ``seed`` or
        ``n_particles`` is out of range.
    """
    from dataclasses import replace

    from worldmodel.localization.particle_filter import (
        MotionNoise, ParticleFilter, SensorModel,
    )
    kind = v.choice("kind", kind, tuple(_SPACES))  # type: ignore[assignment]
    p = _SPACES[kind].check("x", x)
    seed = v.integer("seed", seed, minimum=0, maximum=2 ** 63 - 1)
    n_particles = v.integer("n_particles", n_particles, minimum=1, maximum=100_000)
    if kind == "constraint":
        return ConstraintLocator(SPL_2010, Tolerances().scaled(float(p[0])), lam=float(p[1]),
                                 margin=(float(p[2]), float(p[2]), float(p[3])))
    s = SensorModel()
    f = float(p[3])
    sensor = replace(s, landmark_bearing=s.landmark_bearing * f,
                     landmark_elevation=s.landmark_elevation * f,
                     line_bearing=s.line_bearing * f, line_elevation=s.line_elevation * f,
                     line_direction=s.line_direction * f)
    motion = MotionNoise(xy=float(p[0]), angle=float(p[1]), slip_translation=float(p[2]),
                         slip_rotation=float(p[2]))
    return ParticleFilter(SPL_2010, n_particles, rng=np.random.default_rng(seed),
                          motion=motion, sensor=sensor)


def _logs(name: str, logs: Sequence[Log]) -> list[Log]:
    out = v.sequence(name, logs, "a non-empty sequence of Log")
    if not out or not all(isinstance(lg, Log) for lg in out):
        raise ValueError(f"{name} must be a non-empty sequence of Log")
    return out


def _seeds(name: str, seeds: Sequence[int], n: int) -> list[int]:
    out = v.sequence(name, seeds, "a sequence of seeds, one per log")
    if len(out) != n:
        raise ValueError(f"{name} must have one seed per log ({n}), got {len(out)}")
    return [v.integer(f"{name}[{i}]", s, minimum=0, maximum=2 ** 63 - 1)
            for i, s in enumerate(out)]


def _replay_task(task: tuple[str, tuple[float, ...], Log, int, int]
                 ) -> tuple[float, float, Array]:
    # one log of evaluate: (error, coverage, step times after skip); module level to pickle
    kind, x, lg, seed, skip = task
    run = ex.replay(lg, make_locator(kind, x, seed=seed))  # type: ignore[arg-type]
    summ = run.summary(skip)
    return (summ["mean_position_error_mm"], summ.get("coverage", math.nan),
            run.step_times[skip:])


def evaluate(kind: Literal["constraint", "particle"], x: Sequence[float] | Array,
             logs: Sequence[Log], seeds: Sequence[int] | None = None, *,
             skip: int = 30, executor: Any = None) -> dict[str, float]:
    """Replay each of ``logs`` into :func:`make_locator` ``(kind, x, seed=seeds[i])`` and pool.

    Returns the mean over the logs of each run's mean position error after ``skip`` frames
    (``error``, mm), the mean share of frames whose set holds the truth (``coverage``, %; NaN
    for the particle filter) and the median step time over all steps (``step_ms``).

    Parameters
    ----------
    kind : {"constraint", "particle"}
        The locator: the constraint locator or the particle filter.
    x : array_like
        A parameter vector of the kind's :class:`SearchSpace` (:data:`CONSTRAINT_SPACE`,
        :data:`PARTICLE_SPACE`), inside its bounds.
    logs : sequence of Log
        The logs to replay, at least one.
    seeds : sequence of int or None, optional
        The particle filter's seed per log (each in [0, 2**63 - 1]); ``None`` (default):
        0, 1, 2, ...
    skip : int, optional
        Frames left out at the start of each run, ``>= 0`` and smaller than every log's
        number of frames (default 30).
    executor : object or None, optional
        Where the logs are replayed: ``None`` (default, one after the other in this process)
        or an executor with ``submit`` and ``map`` (a
        :class:`concurrent.futures.ProcessPoolExecutor`, a ``dask.distributed.Client`` or its
        ``get_executor()``; :func:`worldmodel.core.parallel.map_tasks`). The ``error`` and
        ``coverage`` are the same on every executor; ``step_ms`` is measured where a log runs.

    Returns
    -------
    dict of str to float
        ``error`` (mm), ``coverage`` (%, NaN for the particle filter) and ``step_ms`` (ms),
        the steps after ``skip`` frames.

    Raises
    ------
    ValueError
        If ``kind`` is neither kind, ``x`` lies outside the space's bounds, ``logs`` is empty
        or holds something other than a :class:`Log`, ``seeds`` has not one seed per log,
        ``skip`` is negative or not smaller than a log's number of frames, or ``executor`` is
        not ``None`` or an executor.
    """
    kind = v.choice("kind", kind, tuple(_SPACES))  # type: ignore[assignment]
    x = _SPACES[kind].check("x", x)
    logs = _logs("logs", logs)
    seeds = list(range(len(logs))) if seeds is None else _seeds("seeds", seeds, len(logs))
    skip = v.integer("skip", skip, minimum=0)
    if any(len(lg.frames) <= skip for lg in logs):
        raise ValueError(f"skip must be smaller than every log's number of frames, got {skip}")
    executor = v.executor("executor", executor)
    xs = tuple(float(t) for t in x)
    out = parallel.map_tasks(_replay_task, [(kind, xs, lg, s, skip)
                                            for lg, s in zip(logs, seeds)], executor)
    errs = [o[0] for o in out]
    covs = [o[1] for o in out]
    times = [o[2] for o in out]
    return {"error": float(np.mean(errs)),
            "coverage": 100.0 * float(np.mean(covs)) if kind == "constraint" else math.nan,
            "step_ms": 1000.0 * float(np.median(np.concatenate(times)))}


def objective(kind: Literal["constraint", "particle"], x: Sequence[float] | Array,
              logs: Sequence[Log], seeds: Sequence[int] | None = None, *,
              skip: int = 30) -> float:
    """The training objective of :func:`tune`: the ``error`` of :func:`evaluate` (mm).

    Deterministic for given seeds (the particle filter's random numbers are fixed).

    Parameters
    ----------
    kind : {"constraint", "particle"}
        The locator: the constraint locator or the particle filter.
    x : array_like
        A parameter vector of the kind's :class:`SearchSpace` (:data:`CONSTRAINT_SPACE`,
        :data:`PARTICLE_SPACE`), inside its bounds.
    logs : sequence of Log
        The logs to replay, at least one.
    seeds : sequence of int or None, optional
        The particle filter's seed per log (each in [0, 2**63 - 1]); ``None`` (default):
        0, 1, 2, ...
    skip : int, optional
        Frames left out at the start of each run, ``>= 0`` and smaller than every log's
        number of frames (default 30).

    Returns
    -------
    float
        The mean over the logs of each run's mean position error after ``skip`` frames, mm.

    Raises
    ------
    ValueError
        If ``kind`` is neither kind, ``x`` lies outside the space's bounds, ``logs`` is empty
        or holds something other than a :class:`Log`, ``seeds`` has not one seed per log, or
        ``skip`` is negative or not smaller than a log's number of frames.
    """
    return evaluate(kind, x, logs, seeds, skip=skip)["error"]


def _objective_task(task: tuple[str, tuple[float, ...], list[Log], tuple[int, ...], int]
                    ) -> float:
    # one member of a generation of tune (with an executor); module level, so that it pickles
    kind, x, logs, seeds, skip = task
    return objective(kind, x, logs, seeds, skip=skip)  # type: ignore[arg-type]


@dataclass(frozen=True)
class TuneResult:
    """The outcome of :func:`tune`.

    The space, the best ``x`` and its training objective ``fun``, the start ``x0`` (the
    defaults) and its objective ``fun0``, the number of objective evaluations ``nfev``, and
    the seeds the particle filter used per training log.

    Parameters
    ----------
    space : SearchSpace
        The space searched.
    x : tuple of float
        The best parameter vector found.
    fun : float
        Its training objective (:func:`objective`), mm.
    x0 : tuple of float
        The start: the space's defaults.
    fun0 : float
        The training objective of ``x0``, mm.
    nfev : int
        The number of objective evaluations of the search (cached repeats included; the
        evaluation of ``x0`` before it not).
    seeds : tuple of int
        The particle filter's seed per training log.
    """

    space: SearchSpace
    x: tuple[float, ...]
    fun: float
    x0: tuple[float, ...]
    fun0: float
    nfev: int
    seeds: tuple[int, ...]


def tune(kind: Literal["constraint", "particle"], logs: Sequence[Log],
         rng: np.random.Generator, *, maxiter: int = 2, popsize: int = 2,
         skip: int = 30, executor: Any = None) -> TuneResult:
    """Differential evolution of the parameters of ``kind`` on the training ``logs``.

    :func:`scipy.optimize.differential_evolution`: minimise :func:`objective`.

    The population has ``popsize * 4`` members (latin hypercube; its first member is the
    package's default, ``x0``), ``maxiter`` generations, no polishing and no early stop, so
    a search costs exactly ``popsize * 4 * (maxiter + 1)`` evaluations for both kinds -- the
    same budget. Because DE keeps the best member, ``fun <= fun0`` on the training logs.
    ``rng`` seeds the search and draws the particle filter's seeds, one per log, fixed for
    the whole search.

    Without an ``executor`` the search updates the population member by member
    (``updating="immediate"``, the search chapter 5.2 shows). With one, each generation's
    members are evaluated together on it -- ``differential_evolution``'s ``workers``, a map
    over :func:`worldmodel.core.parallel.map_tasks` -- and the population is updated per
    generation (``updating="deferred"``, which ``workers`` requires): another search than
    without an executor, but the same one on every executor and worker (an evaluation draws
    no random numbers).

    Parameters
    ----------
    kind : {"constraint", "particle"}
        The locator whose :class:`SearchSpace` is searched.
    logs : sequence of Log
        The training logs, at least one.
    rng : numpy.random.Generator
        Seeds the search and draws the particle filter's seeds.
    maxiter : int, optional
        Generations, in [0, 10000] (default 2).
    popsize : int, optional
        Population size factor, in [2, 1000]: ``popsize * 4`` members (default 2).
    skip : int, optional
        Frames left out at the start of each run, ``>= 0`` and smaller than every log's
        number of frames (default 30).
    executor : object or None, optional
        ``None`` (default: the serial search) or an executor with ``submit`` and ``map`` (a
        :class:`concurrent.futures.ProcessPoolExecutor`, a ``dask.distributed.Client`` or its
        ``get_executor()``) that evaluates each generation (see above).

    Returns
    -------
    TuneResult
        The best parameters and their objective, the defaults and theirs, the evaluations
        and the seeds.

    Raises
    ------
    ValueError
        If ``kind`` is neither kind, ``logs`` is empty or holds something other than a
        :class:`Log`, ``rng`` is not a :class:`numpy.random.Generator`, ``maxiter``,
        ``popsize`` or ``skip`` is out of range, or ``executor`` is not ``None`` or an
        executor.
    """
    from scipy.optimize import differential_evolution
    kind = v.choice("kind", kind, tuple(_SPACES))  # type: ignore[assignment]
    logs = _logs("logs", logs)
    rng = v.generator("rng", rng)
    maxiter = v.integer("maxiter", maxiter, minimum=0, maximum=10_000)
    popsize = v.integer("popsize", popsize, minimum=2, maximum=1_000)
    skip = v.integer("skip", skip, minimum=0)
    if any(len(lg.frames) <= skip for lg in logs):
        raise ValueError(f"skip must be smaller than every log's number of frames, got {skip}")
    executor = v.executor("executor", executor)
    space = _SPACES[kind]
    seeds = tuple(int(s) for s in rng.integers(0, 2 ** 31, size=len(logs)))
    x0 = np.array(space.default)
    cache: dict[tuple[float, ...], float] = {}
    calls = {"n": 0}

    def key_of(x: Array) -> tuple[float, ...]:
        return tuple(float(t) for t in np.clip(x, space.lower, space.upper))

    def f(x: Array) -> float:
        calls["n"] += 1
        key = key_of(x)
        if key not in cache:
            cache[key] = objective(kind, key, logs, seeds, skip=skip)
        return cache[key]

    def generation(_func: Any, population: Any) -> list[float]:
        # differential_evolution's ``workers``: the members not yet seen, on the executor
        keys = [key_of(x) for x in population]
        calls["n"] += len(keys)
        todo = list(dict.fromkeys(k for k in keys if k not in cache))
        cache.update(zip(todo, parallel.map_tasks(
            _objective_task, [(kind, k, logs, seeds, skip) for k in todo], executor)))
        return [cache[k] for k in keys]

    fun0 = f(x0)
    calls["n"] = 0
    res = differential_evolution(f, space.bounds, maxiter=maxiter, popsize=popsize,
                                 rng=rng, polish=False, tol=0.0, atol=0.0, x0=x0,
                                 init="latinhypercube",
                                 **({"updating": "immediate"} if executor is None else
                                    {"updating": "deferred", "workers": generation}))
    x = tuple(float(t) for t in np.clip(res.x, space.lower, space.upper))
    return TuneResult(space, x, float(res.fun), tuple(space.default), float(fun0),
                      int(calls["n"]), seeds)
