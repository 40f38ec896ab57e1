r"""Inconsistent data and how the locator handles them (chapter 5.3, beyond the thesis).

The thesis' §5.1 ("Weitere Arbeit") leaves open "further study of how inconsistencies are
handled". This module is that study, used by chapter 5.3 of the book and by
``benchmarks/bench_inconsistency.py``. The ways of the thesis to handle inconsistent data, as
locators:

* ``"all"`` -- algorithm 5 as printed: all percept constraints intersected, the frame
  rejected (``increaseBoundaries``) if the result misses the prediction;
* ``"maximal"`` -- algorithm 5 as its text says: a maximal consistent subset of the percepts;
  ``increaseBoundaries`` only when no percept is consistent;
* ``"all+idr"``, ``"maximal+idr"`` -- the same with the switch of §4.2.3: when the windowed
  inconsistent data ratio (4.35) exceeds 1, the inconsistent data are added as a possible
  position (``"maximal+idr"`` is the package's default locator);
* ``"all+soft-cut"``, ``"maximal+soft-cut"`` -- the soft cut of §3.4 (3.30)-(3.33) instead
  of ``increaseBoundaries``: when algorithm 5 (as printed, or with the maximal subset)
  rejects the frame, the prediction is interpolated towards each percept's constraint,
  ``d_lambda(C^, C_z)`` (:class:`SoftCutLocator`). The thesis proposes the soft
  cut for propagation "despite inconsistency" (§3.4.2) but does not use it in the locator;
  this is one way to do so.

:func:`inconsistency_run` replays one log into one of them and counts the false percepts
rejected, the true percepts rejected, the frames whose set holds the truth and the frames
until the estimate recovers after a kidnapping
(:func:`worldmodel.simulation.harness.recovery_time`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from worldmodel.core import parallel
from worldmodel.core import validation as v
from worldmodel.localization import constraint_kernels as bk
from worldmodel.simulation import harness as ex
from worldmodel.core.field import SPL_2010, Field
from worldmodel.core.geometry import Pose2D
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.constraint_locator import (
    ConstraintLocator, clip_to_domain, reduce_boxes,
)
from worldmodel.simulation.logs import Log
from worldmodel.localization.percept_constraints import wrap_alpha_boxes
from worldmodel.localization.percepts import Percept, Tolerances

__all__ = [
    "METHODS", "NO_SWITCH", "soft_cut_circular", "SoftCutLocator", "inconsistency_locator",
    "inconsistency_log", "inconsistency_run", "inconsistency_runs", "summarize_inconsistency",
]

Array = NDArray[np.float64]
TWO_PI = 2.0 * math.pi

#: the ways of handling inconsistent data compared in §5.3 (see the module docstring)
METHODS = ("all", "maximal", "all+idr", "maximal+idr", "all+soft-cut", "maximal+soft-cut")
#: an IDR threshold (4.35) the windowed ratio never exceeds unless no percept is consistent
#: for a whole window (then it is infinite): with it the switch of §4.2.3 fires only then.
#: :func:`inconsistency_locator` uses it for the methods without the switch -- see there.
NO_SWITCH = 1e300
#: the longest log the studies take (frames)
MAX_STUDY_FRAMES = 100_000


# =========================================================================== §5.3


def soft_cut_circular(a: BoxUnion, b: BoxUnion, lam: float) -> BoxUnion:
    r"""The soft cut (3.30)-(3.33) of two unions of boxes, the heading taken on the circle.

    ``d_lambda(a, b) = a (1 - lambda) + b lambda`` of two unions of ``(x, y, alpha)`` boxes.

    As :meth:`worldmodel.constraints.intervals.BoxUnion.soft_cut` (the union of all pairwise soft
    cuts, (3.33)), except that for each pair the heading interval of ``b``'s box is first moved by
    the multiple of 2 pi that brings its centre nearest to the centre of ``a``'s box: the
    interpolation between headings 3.1 and -3.1 is near pi, not near 0. Headings of the
    result are wrapped into [-pi, pi] (a box crossing +-pi is split).

    Parameters
    ----------
    a, b : BoxUnion
        Unions of ``(x, y, alpha)`` boxes (k = 3; mm, mm, rad).
    lam : float
        The interpolation share lambda of (3.30), in [0, 1] (0 gives ``a``'s boxes, 1 those
        of ``b``).

    Returns
    -------
    BoxUnion
        The soft cut over ``(x, y, alpha)``, headings in [-pi, pi]; empty if ``a`` or ``b``
        is.

    Raises
    ------
    ValueError
        If ``a`` or ``b`` is not a union of boxes over (x, y, alpha) or ``lam`` is not in
        [0, 1], or the result overflows.
    """
    for name, u in (("a", a), ("b", b)):
        if not isinstance(u, BoxUnion) or u.k != 3:
            raise ValueError(f"{name} must be a BoxUnion over (x, y, alpha) (k = 3), got "
                             f"{v.show(u)}")
    lam = v.in_range("lam", lam, 0.0, 1.0)
    if a.is_empty or b.is_empty:
        return BoxUnion.empty(3)
    la, lb = a.bounds, b.bounds.copy()
    out = np.empty((a.n, b.n, 3, 2))
    for j in range(2):
        for s in range(2):
            out[:, :, j, s] = np.add.outer((1.0 - lam) * la[:, j, s], lam * lb[:, j, s])
    ca = 0.5 * (la[:, 2, 0] + la[:, 2, 1])
    cb = 0.5 * (lb[:, 2, 0] + lb[:, 2, 1])
    shift = np.round((ca[:, None] - cb[None, :]) / TWO_PI) * TWO_PI
    for s in range(2):
        out[:, :, 2, s] = (1.0 - lam) * la[:, None, 2, s] + lam * (lb[None, :, 2, s] + shift)
    out = v.finite_result(out.reshape(a.n * b.n, 3, 2), "the soft cut", lam=lam)
    return wrap_alpha_boxes(out)


class SoftCutLocator(ConstraintLocator):
    r"""The constraint locator with the soft cut of §3.4 in place of ``increaseBoundaries``.

    Beyond the thesis.

    Each step is that of :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`
    (algorithm 5, by default with the maximal consistent subset; no IDR switch unless
    ``idr_threshold`` is given). When algorithm 5 rejects the frame -- with the maximal subset:
    no percept meets the prediction; as printed (``integration="all"``): their intersection
    misses it -- the belief is not the enlarged prediction but, starting from the prediction
    ``D``, for each percept
    with a non-empty constraint ``C`` in turn: ``D n C`` if that is not empty, else the soft
    cut ``d_lambda(D, C)`` (:func:`soft_cut_circular`), reduced to the box budget after each
    percept and clipped to the field's domain. The percepts so used are marked in
    ``info.used``. The soft cut is conservative only where the sets meet ((3.31)); where they
    do not, it moves the belief towards the data by the share ``soft_lam``.

    Parameters
    ----------
    field : Field
        The field, as :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`.
    tol : Tolerances or None, optional
        The percept tolerances, as
        :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`.
    soft_lam : float, optional
        The interpolation share lambda of (3.30), in (0, 1] (default 0.5).
    **kwargs : Any
        As :class:`~worldmodel.localization.constraint_locator.ConstraintLocator` (``estimator``
        must be ``"centre"``; ``idr_threshold`` defaults to :data:`NO_SWITCH`).

    Raises
    ------
    ValueError
        If ``soft_lam`` is not in (0, 1] or ``estimator`` is not ``"centre"``, or as
        :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`.
    """

    def __init__(self, field: Field, tol: Tolerances | None = None, *, soft_lam: float = 0.5,
                 **kwargs: Any) -> None:
        lam = v.in_range("soft_lam", soft_lam, 0.0, 1.0)
        if lam == 0.0:
            raise ValueError("soft_lam must be in (0, 1] (0 keeps the prediction), got 0.0")
        if kwargs.get("estimator", "centre") != "centre":
            raise ValueError(f"estimator must be 'centre' for the SoftCutLocator, got "
                             f"{kwargs['estimator']!r}")
        kwargs.setdefault("idr_threshold", NO_SWITCH)
        self.soft_lam = lam
        self._soft_used: tuple[bool, ...] | None = None
        super().__init__(field, tol, **kwargs)

    def reset(self, initial: BoxUnion | Pose2D | None = None) -> None:
        """Start again, as :meth:`ConstraintLocator.reset`, forgetting the last soft cut.

        Parameters
        ----------
        initial : BoxUnion or Pose2D or None, optional
            The start belief, or a pose known exactly; ``None``: the constructor's, else the
            whole field (global localization).

        Raises
        ------
        ValueError
            If ``initial`` does not meet the field's domain.
        """
        self._soft_used = None
        super().reset(initial)

    @property
    def info(self) -> Any:
        """Diagnostics of the last step; after a soft cut ``accepted`` is False and ``used``
        marks the percepts the soft cut took."""
        info = super().info
        if self._soft_used is not None:
            info.used = self._soft_used
        return info

    def step(self, odometry: Pose2D, percepts: Sequence[Percept]) -> Pose2D:
        """One step of :meth:`ConstraintLocator.step`, the soft cut where the frame is rejected.

        Parameters
        ----------
        odometry : Pose2D
            The measured increment in the robot frame (mm, rad).
        percepts : sequence of Percept
            The frame's percepts.

        Returns
        -------
        Pose2D
            The centre estimate of the new belief (mm, rad).

        Raises
        ------
        ValueError
            As :meth:`ConstraintLocator.step` (an invalid ``odometry`` or ``percepts``).
        """
        out = super().step(odometry, percepts)
        self._soft_used = None
        raw = super().info
        if raw.accepted or raw.recovered or raw.n_percepts == 0:
            return out
        d = self.prediction
        used = []
        for p in percepts:
            c = self.percept_constraint(p)
            if c.is_empty:
                used.append(False)
                continue
            s = d.intersect(c)
            d = s if not s.is_empty else soft_cut_circular(d, c, self.soft_lam)
            d = clip_to_domain(d, self.domain)
            if d.n > self.max_boxes:
                d, _ = reduce_boxes(d, self.max_boxes)
            used.append(True)
            if d.is_empty:
                break
        if d.is_empty or not any(used):
            return out
        self._b = np.ascontiguousarray(d.bounds, dtype=float).copy()
        self._n = d.n
        self._boxes = None
        self._info = None
        self._soft_used = tuple(used) + (False,) * (len(percepts) - len(used))
        cx, cy, ca, _ = bk.centre_estimate(self._b, self._n)
        self._centre = Pose2D._unchecked(float(cx), float(cy), float(ca))
        self._point = self._centre
        return self._centre


def inconsistency_locator(method: str, field: Field = SPL_2010,
                          tol: Tolerances | None = None, **kwargs: Any) -> ConstraintLocator:
    """The constraint locator of one of :data:`METHODS`.

    ``"all"``/``"maximal"``: integration ``"all"``/``"maximal"`` with ``idr_threshold =``
    :data:`NO_SWITCH` -- the switch then fires only when *no* percept was consistent for a
    whole IDR window (the windowed ratio (4.35) is infinite), which algorithm 5 alone would
    answer by growing the belief for ever; ``"...+idr"``: the default threshold 1 of §4.2.3;
    ``"all+soft-cut"``/``"maximal+soft-cut"``: :class:`SoftCutLocator` with that
    integration (no switch). ``kwargs`` go to the locator.

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.
    field : Field, optional
        The field (default :data:`~worldmodel.core.field.SPL_2010`).
    tol : Tolerances or None, optional
        The percept tolerances; ``None``: the locator's default.
    **kwargs : Any
        Further arguments of the locator
        (:class:`~worldmodel.localization.constraint_locator.ConstraintLocator` or
        :class:`SoftCutLocator`), not ``integration``.

    Returns
    -------
    ConstraintLocator
        The locator (a :class:`SoftCutLocator` for the soft-cut methods).

    Raises
    ------
    ValueError
        If ``method`` is not one of :data:`METHODS`, ``field`` not a
        :class:`~worldmodel.core.field.Field`, or the locator refuses an argument.
    """
    method = v.choice("method", method, METHODS)
    v.instance("field", field, Field, "a worldmodel.core.field.Field")
    integration = method.split("+")[0]
    if method.endswith("+soft-cut"):
        return SoftCutLocator(field, tol, integration=integration, **kwargs)
    if not method.endswith("+idr"):
        kwargs.setdefault("idr_threshold", NO_SWITCH)
    return ConstraintLocator(field, tol, integration=integration, **kwargs)  # type: ignore[arg-type]


def inconsistency_log(rng: np.random.Generator, n_frames: int = 160, *,
                      kidnap_frame: int | None = None, false_line_rate: float = 0.3,
                      noise: Literal["uniform", "gaussian"] = "uniform",
                      target: Literal["mirror", "random"] = "mirror") -> Log:
    """A log of §5.3: the circle walk of §4.2.3 with false lines and a kidnapping.

    The Nao walks the 1 m circle in the left half of the SPL field (head scanning); spurious
    lines appear at ``false_line_rate`` per frame; at ``kidnap_frame`` (default: halfway) it is
    carried to the mirror-image place in the other half (``target="mirror"``, where the lines
    look alike) or to a random pose. ``noise="uniform"`` bounds the percept noise by the
    tolerances, so that every true percept's constraint holds the truth.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of randomness.
    n_frames : int, optional
        Number of frames, 2 to ``MAX_STUDY_FRAMES`` (100000; default 160).
    kidnap_frame : int or None, optional
        The frame of the kidnapping, in [1, ``n_frames - 1``]; ``None`` (default):
        ``n_frames // 2``.
    false_line_rate : float, optional
        Expected spurious lines per frame, >= 0 (at most 1000; default 0.3).
    noise : {"uniform", "gaussian"}, optional
        The :class:`~worldmodel.simulation.simulator.SensorNoise` model (default
        ``"uniform"``).
    target : {"mirror", "random"}, optional
        Where the robot is carried: ``Pose2D(1500, 1000, pi)`` (default) or a random pose.

    Returns
    -------
    Log
        The run of :func:`~worldmodel.simulation.simulator.kidnap_scenario`.

    Raises
    ------
    ValueError
        If an argument has the wrong type or lies out of range.
    """
    from worldmodel.simulation import simulator
    rng = v.generator("rng", rng)
    n = v.integer("n_frames", n_frames, minimum=2, maximum=MAX_STUDY_FRAMES)
    kf = n // 2 if kidnap_frame is None else v.integer("kidnap_frame", kidnap_frame,
                                                         minimum=1, maximum=n - 1)
    rate = v.positive_scalar("false_line_rate", false_line_rate, allow_zero=True)
    noise = v.choice("noise", noise, ("uniform", "gaussian"))  # type: ignore[assignment]
    target = v.choice("target", target, ("mirror", "random"))  # type: ignore[assignment]
    per = simulator.SensorModel(noise=simulator.SensorNoise(model=noise), false_line_rate=rate)
    tgt = Pose2D(1500.0, 1000.0, math.pi) if target == "mirror" else None
    return simulator.kidnap_scenario(rng, n, kidnap_frame=kf, target=tgt, perception=per)


def inconsistency_run(log: Log, method: str, **kwargs: Any) -> dict[str, Any]:
    """Replay ``log`` into the locator of ``method`` (:func:`inconsistency_locator`) and count.

    Returns a dict: ``method``; ``n_false``/``false_rejected`` (false percepts, and those not
    used in the belief); ``n_true``/``true_rejected``; ``coverage`` (share of frames whose set
    holds the truth), ``coverage_before`` (before the kidnapping) and ``coverage_after``;
    ``recovery`` (:func:`worldmodel.simulation.harness.recovery_time` from the kidnapping, or
    None; None also if the log has no kidnapping); ``switched`` (frames in which the IDR
    switch fired); ``error_after`` (median position error from the kidnapping on, mm);
    ``median_step_ms``. Percepts that the IDR switch takes in count as rejected in that frame
    (the locator marks as used only what the integration intersected).

    Parameters
    ----------
    log : Log
        The recorded run (e.g. of :func:`inconsistency_log`).
    method : str
        One of :data:`METHODS`.
    **kwargs : Any
        Passed to :func:`inconsistency_locator` (``field``, ``tol``, locator arguments).

    Returns
    -------
    dict
        The counts and shares above; ``coverage_before``/``coverage_after`` are NaN when
        there is no frame before/after the kidnapping, ``error_after`` NaN without one.

    Raises
    ------
    ValueError
        If ``log`` is not a :class:`~worldmodel.simulation.logs.Log`, or as
        :func:`inconsistency_locator` and :func:`~worldmodel.simulation.harness.replay`.
    """
    v.instance("log", log, Log)
    lc = inconsistency_locator(method, **kwargs)
    flags: list[tuple[bool, ...]] = []
    switched: list[bool] = []

    def watch(frame: Any, locator: Any, est: Any) -> None:
        flags.append(tuple(locator.info.used))
        switched.append(bool(locator.info.switched))

    run = ex.replay(log, lc, observe=watch, name=method)
    n_false = false_rej = n_true = true_rej = 0
    for f, us in zip(log.frames, flags):
        for p, u in zip(f.percepts, us):
            if getattr(p, "false_positive", False):
                n_false += 1
                false_rej += not u
            else:
                n_true += 1
                true_rej += not u
    kid = [f.index for f in log.frames if f.kidnapped]
    k = kid[0] if kid else len(log.frames)
    cov = run.coverage if run.coverage is not None else np.zeros(len(run), dtype=bool)
    return {"method": method, "n_false": n_false, "false_rejected": false_rej,
            "n_true": n_true, "true_rejected": true_rej,
            "coverage": float(cov.mean()),
            "coverage_before": float(cov[:k].mean()) if k > 0 else math.nan,
            "coverage_after": float(cov[k:].mean()) if k < len(cov) else math.nan,
            "recovery": ex.recovery_time(run.position_errors, k) if kid else None,
            "switched": int(sum(switched)),
            "error_after": float(np.median(run.position_errors[k:])) if kid else math.nan,
            "median_step_ms": 1000.0 * float(np.median(run.step_times))}


def _run_task(task: tuple[Log, str]) -> dict[str, Any]:
    # one (log, method) task of inconsistency_runs: module level, so that it pickles
    return inconsistency_run(*task)


def inconsistency_runs(logs: Iterable[Log], methods: Sequence[str] = METHODS, *,
                       executor: Any = None, chunksize: int = 1) -> list[dict[str, Any]]:
    """:func:`inconsistency_run` of every log with every method, on ``executor`` if given.

    The rows come in the order ``for log in logs for method in methods`` -- the order of the
    loops of chapter 5.3 and of ``benchmarks/bench_inconsistency.py`` -- and equal those of
    the serial loop whatever the executor or worker (a run draws no random numbers; only the
    measured ``median_step_ms`` differs). ``logs`` may be a generator: with a process pool
    the next log is drawn while the earlier ones run
    (:func:`worldmodel.core.parallel.map_tasks`).

    Parameters
    ----------
    logs : iterable of Log
        The recorded runs (e.g. of :func:`inconsistency_log`), a list or generator, at least
        one.
    methods : sequence of str, optional
        Methods of :data:`METHODS`, at least one (default: all, in :data:`METHODS` order).
    executor : object or None, optional
        ``None`` (default: one after the other in this process) or an executor with
        ``submit`` and ``map``: a :class:`concurrent.futures.ProcessPoolExecutor`, a
        ``dask.distributed.Client`` or its ``get_executor()``.
    chunksize : int, optional
        Runs sent to a process-pool worker at once, 1 to 100000 (default 1).

    Returns
    -------
    list of dict
        The rows of :func:`inconsistency_run`, ``len(logs) * len(methods)`` of them.

    Raises
    ------
    ValueError
        If ``logs`` is empty or holds something other than a
        :class:`~worldmodel.simulation.logs.Log`, ``methods`` is empty or holds a method not
        in :data:`METHODS`, ``executor`` is not ``None`` or an executor, or ``chunksize`` is
        out of range.
    """
    from collections.abc import Iterable as _Iterable, Mapping
    ms = [v.choice("methods", m, METHODS) for m in v.sequence("methods", methods)]
    if not ms:
        raise ValueError("methods must hold at least one of METHODS, got none")
    executor = v.executor("executor", executor)
    chunksize = v.integer("chunksize", chunksize, minimum=1, maximum=100_000)
    if isinstance(logs, (str, bytes, Mapping)) or not isinstance(logs, _Iterable):
        raise ValueError(f"logs must be an iterable of Log, got {type(logs).__name__} "
                         f"{v.show(logs)}")

    def tasks() -> Iterator[tuple[Log, str]]:
        n = 0
        for lg in logs:
            v.instance("logs", lg, Log)
            n += 1
            for m in ms:
                yield lg, m
        if n == 0:
            raise ValueError("logs must hold at least one Log, got none")

    return parallel.map_tasks(_run_task, tasks(), executor, chunksize=chunksize)


def summarize_inconsistency(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Pool the rows of :func:`inconsistency_run` per method (in :data:`METHODS` order).

    Per method: ``runs``; ``false_rejected`` and ``true_rejected`` as shares of all false /
    true percepts of the runs (%); ``coverage``, ``coverage_before``, ``coverage_after`` as
    means over the runs (%); ``recovered`` (runs that recovered); ``recovery_median``
    (median frames over the recovered runs, NaN if none); ``error_after`` (median over the
    runs, mm); ``median_step_ms`` (median over the runs).

    Parameters
    ----------
    rows : sequence of dict
        Results of :func:`inconsistency_run`, at least one, each with a ``method`` of
        :data:`METHODS`.

    Returns
    -------
    list of dict
        One dict per method present (with its ``method``), with the entries above;
        ``false_rejected``/``true_rejected`` NaN when the runs had no such percepts.

    Raises
    ------
    ValueError
        If ``rows`` is empty or holds something other than a dict with a ``method`` of
        :data:`METHODS`.
    """
    rows = v.sequence("rows", rows, "a non-empty sequence of inconsistency_run dicts")
    if not rows or not all(isinstance(r, dict) and r.get("method") in METHODS for r in rows):
        raise ValueError("rows must be a non-empty sequence of inconsistency_run dicts")
    out = []
    for m in METHODS:
        rs = [r for r in rows if r["method"] == m]
        if not rs:
            continue
        nf = sum(r["n_false"] for r in rs)
        nt = sum(r["n_true"] for r in rs)
        rec = [r["recovery"] for r in rs if r["recovery"] is not None]
        out.append({
            "method": m, "runs": len(rs),
            "false_rejected": 100.0 * sum(r["false_rejected"] for r in rs) / nf
            if nf else math.nan,
            "true_rejected": 100.0 * sum(r["true_rejected"] for r in rs) / nt
            if nt else math.nan,
            "coverage": 100.0 * float(np.mean([r["coverage"] for r in rs])),
            "coverage_before": 100.0 * float(np.nanmean([r["coverage_before"] for r in rs])),
            "coverage_after": 100.0 * float(np.nanmean([r["coverage_after"] for r in rs])),
            "recovered": len(rec),
            "recovery_median": float(np.median(rec)) if rec else math.nan,
            "error_after": float(np.nanmedian([r["error_after"] for r in rs])),
            "median_step_ms": float(np.median([r["median_step_ms"] for r in rs])),
        })
    return out
