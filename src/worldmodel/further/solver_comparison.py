r"""The constraint method against a modern interval solver (chapter 5.4, beyond the thesis).

The thesis (§4.2) covers each percept constraint by boxes built for the purpose and
propagates them by intersecting unions of boxes. Today a researcher would state the same
constraints as equations and let an interval constraint-programming library contract and
pave them: `Codac <https://codac.io>`_ (contractors, separators, pavings; pinned to 2.1.2).
This module poses four problems identically for both and measures the results:

* ``"a"`` -- a pylon seen at a distance and a bearing on the four-legged field: the ring
  (4.12) intersected with the bearing condition (4.13);
* ``"b"`` -- one line percept on the SPL field, (4.28)-(4.30): any of the field's lines may
  have been seen, so the set has many parts;
* ``"c"`` -- a goal post and two line percepts in one frame (the intersection);
* ``"d"`` -- frame, odometry, frame: a goal post seen before and after a step whose error is
  bounded by a box in world coordinates (the package's additive margin: (4.33) itself only
  scales by λ); the result is the set at the
  second frame.

Both solvers get the same pose domain (the carpet times [-pi, pi]), the same tolerances
:class:`~worldmodel.localization.percepts.Tolerances` and the same percepts:

* the package (:func:`package_solve`):
  :func:`~worldmodel.localization.percept_constraints.percept_boxes` with landmark cells of
  side ``400 / 2**level`` mm and ``2**level`` pieces per oblique line, intersected with
  :meth:`~worldmodel.constraints.intervals.BoxUnion.intersect`, and for ``"d"``
  :func:`~worldmodel.localization.constraint_locator.predict` with the odometry bound as its
  margin;
* Codac (:func:`codac_solve`): one :class:`codac.CtcInverse` per landmark or line and side
  of the line (the exact relations, angles compared through ``atan2(sin, cos)`` so that no
  wrapping is needed), joined by :class:`codac.CtcUnion` (which landmark / which line) and
  :class:`codac.CtcInter` (the percepts of a frame), and paved by :func:`codac.pave` down to
  boxes of width ``eps`` (mm in x and y, mrad in the heading). For ``"d"`` the first frame's
  constraints are pulled back through the odometry with an interval constant for the error.

The exact set is estimated by dense sampling (:func:`exact_samples`): points drawn uniformly
from the tightest result, kept where the exact predicates
(:func:`~worldmodel.localization.percept_constraints.in_landmark_constraint`,
:func:`~worldmodel.localization.percept_constraints.in_line_constraint`) hold; for ``"d"`` the
existence of an odometry error is tested on a grid of errors, so the estimate there is slightly
too small.
:func:`measure` gives the truth's containment, the volume against the exact estimate, the
connected components and how many of them hold exact points; :func:`compare_solvers` does it
for one problem at every resolution of each solver, :func:`study` for many random truths,
:func:`summarize_study` and :func:`format_table` make the table of chapter 5.4.

Beyond both, :func:`refined_solve` is the package learning from Codac
(:mod:`worldmodel.further.refinement`): it starts from the package's coarsest covers and refines
only where the constraint's border runs, and for ``"d"`` it pulls each box of the second frame
back through the odometry and cuts it to what the refined first frame's set allows there.
:func:`compare_solvers` and :func:`study` add its rows (solver ``"refined"``) for the widths
``refined_widths``.

:func:`package_solve` is the raw covers; :func:`locator_solve` runs the same covers through
chapter 4's :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`, whose box
budget and running-intersection cap add volume (``locator_levels`` of :func:`compare_solvers`,
solver ``"locator"``). :func:`codac_separator_solve` paves Codac's separators instead of its
contractors, as one paving per candidate landmark or line (the default) or one over their
union (``separator_eps``, solver ``"separator"``). :func:`verdicts` and
:func:`finest_verdicts` put a study's comparisons into words computed from its numbers.

Codac is imported only when :func:`codac_solve` or :func:`codac_separator_solve` runs, so the
rest of the package does not need it. Importing Codac switches the whole process to upward
rounding (its interval library sets the FPU so and leaves it); the package's import
(``_codac``) restores the caller's rounding mode at once and sets Codac's only while Codac
computes. A bare ``import codac`` -- in a notebook, say -- changes every float operation after
it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import parallel
from worldmodel.core import validation as v
from worldmodel.localization import constraint_kernels as bk
from worldmodel.core.jit import njit
from worldmodel.core.field import AIBO_2005, SPL_2010, Field, LineLandmark
from worldmodel.core.geometry import Pose2D, wrap_angle
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.constraint_locator import ConstraintLocator, predict
from worldmodel.localization.percept_constraints import (
    in_landmark_constraint, in_line_constraint, percept_boxes,
)
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, Percept, Tolerances,
)
from worldmodel.further.refinement import refine_frame, refine_odometry

__all__ = [
    "KINDS", "PROBLEM_NAMES", "PACKAGE_LEVELS", "CODAC_EPS", "MIN_CODAC_EPS", "Problem", "make_problem",
    "exact_member", "package_solve", "codac_solve", "exact_samples", "measure",
    "compare_solvers", "study", "summarize_study", "format_table", "package_resolution",
    "ExactEstimate", "plot_summary", "REFINED_WIDTHS", "MIN_REFINED_WIDTH", "refined_solve",
    "locator_solve",
    "codac_separator_solve", "SEPARATOR_KINDS", "verdicts", "finest_verdicts",
]

Array = NDArray[np.float64]

#: the four problems of chapter 5.4
KINDS = ("a", "b", "c", "d")
#: what each problem is
PROBLEM_NAMES = {
    "a": "pylon distance ring plus bearing",
    "b": "one line percept on the SPL field",
    "c": "a goal post and two lines in one frame",
    "d": "frame, odometry, frame",
}
#: the package's resolution levels: landmark cell 400 / 2**level mm, 2**level line pieces
PACKAGE_LEVELS = (0, 1, 2, 3)
#: Codac's paving widths (mm in x and y, mrad in the heading)
CODAC_EPS = (400.0, 200.0, 100.0)
#: the finest paving width :func:`codac_solve` and :func:`codac_separator_solve` accept (mm,
#: mrad); measured on a one-frame problem: 2,800 boxes in 1 s at 100, 14,000 in 3 s at 50,
#: 58,000 in 11 s at 25
MIN_CODAC_EPS = 50.0
#: widths of the package's boundary-refining solver (:func:`refined_solve`; same units)
REFINED_WIDTHS = (200.0, 100.0, 50.0)
#: the finest width :func:`refined_solve` accepts (mm, mrad), the finest the chapter uses;
#: measured on ``make_problem("d", np.random.default_rng(7))``: 0.1 s at 50, 2 s at 20 and
#: 9 s at 10 with the default ``alpha_scale = 0``, and with the heading bisected
#: (``alpha_scale = ALPHA_SCALE``) 0.8 s at 50, 3 s at 40, 16 s at 25; other truths of
#: problem "d" take 16-33 s at 20 (0.3-0.6 s at 50)
MIN_REFINED_WIDTH = 50.0
#: heading slices of the refined solver's coupled prediction and pull-back (problem "d")
HEADING_PIECES = 4
#: the odometry error bound of problem "d" (world frame: mm, mm, rad)
ODOMETRY_BOUND = (40.0, 40.0, 0.05)
#: the share of each tolerance the random noise uses (the truth lies strictly inside)
NOISE_SHARE = 0.9
#: grid points per axis of the odometry error in the exact test of problem "d"
ERROR_GRID = 5
#: the problems :func:`codac_separator_solve` poses (one frame; no odometry)
SEPARATOR_KINDS = ("a", "b", "c")
#: the solvers of :func:`compare_solvers` (the ``solver`` of its rows)
_SOLVERS = ("package", "locator", "codac", "separator", "sep-union", "sep-centred", "refined")
#: the largest odometry step and error bound of a :class:`Problem` in x and y (mm)
_MAX_STEP = 1e6


@dataclass(frozen=True)
class Problem:
    """One localization problem posed to both solvers.

    Parameters
    ----------
    kind : str
        ``"a"``, ``"b"``, ``"c"`` or ``"d"`` (:data:`PROBLEM_NAMES`).
    field : Field
        The field; the pose domain is ``field.domain``.
    tol : Tolerances
        The tolerances epsilon of every constraint.
    truth : Pose2D
        The true pose (at the last frame).
    percepts : tuple of LandmarkPercept or LinePercept
        The (last) frame's percepts.
    previous : tuple of LandmarkPercept or LinePercept, optional
        For ``"d"``: the first frame's percepts (default empty).
    odometry : Pose2D or None, optional
        For ``"d"``: the measured step (robot frame); default None.
    odometry_bound : tuple of float, optional
        For ``"d"``: the error bound ``(e_x, e_y, e_alpha)`` (mm, mm, rad, world frame);
        default zeros.
    previous_truth : Pose2D or None, optional
        For ``"d"``: the true pose at the first frame; default None.

    Raises
    ------
    ValueError
        Naming the field: if ``kind`` is not one of :data:`KINDS`, ``field`` is not a
        :class:`~worldmodel.core.field.Field`, ``tol`` not a
        :class:`~worldmodel.localization.percepts.Tolerances`, ``truth`` not a
        :class:`~worldmodel.core.geometry.Pose2D`, ``percepts`` not a non-empty sequence of
        :class:`~worldmodel.localization.percepts.LandmarkPercept` or
        :class:`~worldmodel.localization.percepts.LinePercept` (nor ``previous`` a sequence
        of them), ``odometry`` and ``previous_truth`` neither None nor a Pose2D (the step at
        most 1e6 mm), ``odometry_bound`` not three finite numbers >= 0 (at most 1e6 mm in x
        and y and 2 pi rad in the heading); for ``"d"`` if ``previous`` is empty or
        ``odometry`` is None, for the one-frame problems ``"a"``, ``"b"``, ``"c"`` if
        ``previous``, ``odometry``, ``odometry_bound`` or ``previous_truth`` is not its
        default.

    Attributes
    ----------
    kind
        ``"a"``, ``"b"``, ``"c"`` or ``"d"`` (:data:`PROBLEM_NAMES`).
    field
        The :class:`~worldmodel.core.field.Field`; the pose domain is ``field.domain``.
    tol
        The tolerances epsilon of every constraint.
    truth
        The true pose (at the last frame); it satisfies every constraint.
    percepts
        The (last) frame's percepts.
    previous
        For ``"d"``: the first frame's percepts (else empty).
    odometry
        For ``"d"``: the measured step (robot frame) between the frames.
    odometry_bound
        For ``"d"``: the error bound ``(e_x, e_y, e_alpha)``: the pose at the second frame is
        ``p @ odometry + e`` with ``|e| <= odometry_bound`` (world frame).
    previous_truth
        For ``"d"``: the true pose at the first frame.
    """

    kind: str
    field: Field
    tol: Tolerances
    truth: Pose2D
    percepts: tuple[Percept, ...]
    previous: tuple[Percept, ...] = ()
    odometry: Pose2D | None = None
    odometry_bound: tuple[float, float, float] = (0.0, 0.0, 0.0)
    previous_truth: Pose2D | None = None

    def __post_init__(self) -> None:
        kind = _kind(self.kind)
        v.instance("field", self.field, Field)
        v.instance("tol", self.tol, Tolerances)
        v.instance("truth", self.truth, Pose2D)
        percepts = _percepts("percepts", self.percepts)
        if not percepts:
            raise ValueError("percepts must hold the (last) frame's percepts, got none")
        previous = _percepts("previous", self.previous)
        odometry = None if self.odometry is None else v.instance(
            "odometry", self.odometry, Pose2D, "None or a Pose2D")
        if odometry is not None and not math.hypot(odometry.x, odometry.y) <= _MAX_STEP:
            raise ValueError(f"odometry must be a step of at most {_MAX_STEP:g} mm, got "
                             f"{odometry!r}")
        b = v.finite_array("odometry_bound", self.odometry_bound, shape=(3,))
        if not (np.all(b >= 0.0) and b[0] <= _MAX_STEP and b[1] <= _MAX_STEP
                and b[2] <= 2 * math.pi):
            raise ValueError("odometry_bound must be (e_x, e_y, e_alpha) >= 0, at most "
                             f"{_MAX_STEP:g} mm in x and y and 2 pi rad in the heading, got "
                             f"{v.show(b)}")
        bound = (float(b[0]), float(b[1]), float(b[2]))
        if self.previous_truth is not None:
            v.instance("previous_truth", self.previous_truth, Pose2D, "None or a Pose2D")
        if kind == "d":
            if not previous:
                raise ValueError("previous must hold the first frame's percepts for problem "
                                 "'d', got none")
            if odometry is None:
                raise ValueError("odometry must be the measured step (a Pose2D) for problem "
                                 "'d', got None")
        else:
            for name, value, default in (("previous", previous, []),
                                         ("odometry", odometry, None),
                                         ("odometry_bound", bound, (0.0, 0.0, 0.0)),
                                         ("previous_truth", self.previous_truth, None)):
                if value != default:
                    raise ValueError(f"{name} is for problem 'd' (two frames) only: it must "
                                     f"keep its default for problem {kind!r}, got "
                                     f"{v.show(value)}")
        object.__setattr__(self, "percepts", tuple(percepts))
        object.__setattr__(self, "previous", tuple(previous))
        object.__setattr__(self, "odometry_bound", bound)


def _kind(kind: Any) -> str:
    return v.choice("kind", kind, KINDS)


def _problem(problem: Any) -> Problem:
    return v.instance("problem", problem, Problem)


def _percepts(name: str, percepts: Any) -> list[Percept]:
    """The items of ``percepts``, each a LandmarkPercept or LinePercept (ValueError naming
    ``name[i]`` otherwise)."""
    return [v.instance(f"{name}[{i}]", pc, (LandmarkPercept, LinePercept),
                       "a LandmarkPercept or LinePercept")
            for i, pc in enumerate(v.sequence(name, percepts,
                                              "a sequence of LandmarkPercept or LinePercept"))]


# ---------------------------------------------------------------- random problems


def _landmark_percept(field: Field, lm: Any, pose: Pose2D, tol: Tolerances,
                      rng: np.random.Generator) -> LandmarkPercept | None:
    d = math.hypot(lm.x - pose.x, lm.y - pose.y)
    b = float(wrap_angle(math.atan2(lm.y - pose.y, lm.x - pose.x) - pose.alpha))
    e_d = NOISE_SHARE * (tol.landmark_d + tol.landmark_d_relative * d) / (
        1.0 + tol.landmark_d_relative)
    e_b = NOISE_SHARE * tol.landmark_beta
    p = LandmarkPercept(lm.colour, max(1.0, d + rng.uniform(-e_d, e_d)),
                        b + rng.uniform(-e_b, e_b))
    ok = bool(in_landmark_constraint(p, (lm.x, lm.y), np.array(pose.as_tuple()), tol))
    return p if ok else None


def _line_percept(line: LineLandmark, pose: Pose2D, tol: Tolerances,
                  rng: np.random.Generator, max_distance: float = 2500.0
                  ) -> LinePercept | None:
    d, b, t0, t1 = (float(np.asarray(q).ravel()[0])
                    for q in line.local(pose.x, pose.y, pose.alpha))
    if d > max_distance or t1 - t0 < 400.0:
        return None
    seen = rng.uniform(300.0, min(1500.0, t1 - t0))
    s0 = rng.uniform(t0, t1 - seen)
    e_d = NOISE_SHARE * (tol.line_d + tol.line_d_relative * d) / (
        1.0 + tol.line_d_relative)
    e_b, e_t = NOISE_SHARE * tol.line_beta, NOISE_SHARE * tol.line_t
    a0, a1 = sorted((s0 + rng.uniform(-e_t, e_t), s0 + seen + rng.uniform(-e_t, e_t)))
    p = LinePercept(max(0.0, d + rng.uniform(-e_d, e_d)), b + rng.uniform(-e_b, e_b),
                    a0, a1)
    ok = bool(in_line_constraint(p, line, np.array(pose.as_tuple()), tol))
    return p if ok else None


def _random_pose(field: Field, rng: np.random.Generator, inset: float = 200.0) -> Pose2D:
    hx, hy = field.length / 2 - inset, field.width / 2 - inset
    return Pose2D(rng.uniform(-hx, hx), rng.uniform(-hy, hy), rng.uniform(-math.pi, math.pi))


def _facing(field: Field, lm: Any, rng: np.random.Generator, d_range: tuple[float, float]
            ) -> Pose2D | None:
    """A random pose that sees ``lm`` at a distance in ``d_range``, bearing within 1 rad."""
    p = _random_pose(field, rng)
    d = math.hypot(lm.x - p.x, lm.y - p.y)
    if not d_range[0] <= d <= d_range[1]:
        return None
    a = math.atan2(lm.y - p.y, lm.x - p.x) - rng.uniform(-1.0, 1.0)
    return Pose2D(p.x, p.y, float(wrap_angle(a)))


def _lines_seen(field: Field, pose: Pose2D, tol: Tolerances, rng: np.random.Generator,
                n: int) -> list[LinePercept] | None:
    order = rng.permutation(len(field.lines))
    out: list[LinePercept] = []
    for i in order:
        p = _line_percept(field.lines[int(i)], pose, tol, rng)
        if p is not None:
            out.append(p)
            if len(out) == n:
                return out
    return None


def make_problem(kind: str, rng: np.random.Generator, *, tol: Tolerances | None = None,
                 max_tries: int = 10_000) -> Problem:
    """A random problem of ``kind`` whose true pose satisfies every constraint.

    The truth is drawn uniformly on the field (headings such that the landmark is within
    1 rad of the view); each measurement is the exact one plus uniform noise within
    :data:`NOISE_SHARE` of its tolerance, and is kept only if the exact predicate holds for
    the truth (so the noise is within the bounds by construction).

    Parameters
    ----------
    kind : str
        ``"a"``, ``"b"``, ``"c"`` or ``"d"``.
    rng : numpy.random.Generator
        The random generator.
    tol : Tolerances or None, optional
        Tolerances (default :class:`~worldmodel.localization.percepts.Tolerances`).
    max_tries : int, optional
        Random draws before giving up (1 .. 10**7, default 10000).

    Returns
    -------
    problem : Problem
        The random problem; its truth satisfies every constraint.

    Raises
    ------
    ValueError
        For a bad argument, or if no problem was found within ``max_tries`` draws.
    """
    kind = _kind(kind)
    rng = v.generator("rng", rng)
    tol = Tolerances() if tol is None else v.instance("tol", tol, Tolerances)
    max_tries = v.integer("max_tries", max_tries, minimum=1, maximum=10**7)
    for _ in range(max_tries):
        if kind == "a":
            lm = AIBO_2005.landmarks[int(rng.integers(len(AIBO_2005.landmarks)))]
            pose = _facing(AIBO_2005, lm, rng, (500.0, 3500.0))
            if pose is None:
                continue
            p = _landmark_percept(AIBO_2005, lm, pose, tol, rng)
            if p is not None:
                return Problem("a", AIBO_2005, tol, pose, (p,))
        elif kind == "b":
            pose = _random_pose(SPL_2010, rng)
            lines = _lines_seen(SPL_2010, pose, tol, rng, 1)
            if lines is not None:
                return Problem("b", SPL_2010, tol, pose, tuple(lines))
        elif kind == "c":
            lm = SPL_2010.landmarks_of_colour("yellow")[int(rng.integers(2))]
            pose = _facing(SPL_2010, lm, rng, (500.0, 4000.0))
            if pose is None:
                continue
            post = _landmark_percept(SPL_2010, lm, pose, tol, rng)
            lines = _lines_seen(SPL_2010, pose, tol, rng, 2)
            if post is not None and lines is not None:
                return Problem("c", SPL_2010, tol, pose, (post, *lines))
        else:
            problem = _odometry_problem(tol, rng)
            if problem is not None:
                return problem
    raise ValueError(f"max_tries = {max_tries}: no problem of kind {kind!r} found")


def _odometry_problem(tol: Tolerances, rng: np.random.Generator) -> Problem | None:
    posts = SPL_2010.landmarks_of_colour("yellow")
    lm1 = posts[int(rng.integers(2))]
    p1 = _facing(SPL_2010, lm1, rng, (800.0, 4000.0))
    if p1 is None:
        return None
    o = Pose2D(rng.uniform(150.0, 400.0), rng.uniform(-80.0, 80.0), rng.uniform(-0.3, 0.3))
    moved = p1 @ o
    bound = np.array(ODOMETRY_BOUND)
    e = rng.uniform(-NOISE_SHARE * bound, NOISE_SHARE * bound)
    q = Pose2D(moved.x + e[0], moved.y + e[1], float(wrap_angle(moved.alpha + e[2])))
    lo, hi = SPL_2010.domain
    if not (lo[0] <= q.x <= hi[0] and lo[1] <= q.y <= hi[1]):
        return None
    lm2 = min(posts, key=lambda lm: abs(wrap_angle(
        math.atan2(lm.y - q.y, lm.x - q.x) - q.alpha)))
    if abs(wrap_angle(math.atan2(lm2.y - q.y, lm2.x - q.x) - q.alpha)) > 1.2:
        return None
    f1 = _landmark_percept(SPL_2010, lm1, p1, tol, rng)
    f2 = _landmark_percept(SPL_2010, lm2, q, tol, rng)
    if f1 is None or f2 is None:
        return None
    return Problem("d", SPL_2010, tol, q, (f2,), (f1,), o,
                   (float(bound[0]), float(bound[1]), float(bound[2])), p1)


# ---------------------------------------------------------------- exact predicates


def _frame_member(field: Field, tol: Tolerances, percepts: Sequence[Percept], p: Array
                  ) -> NDArray[np.bool_]:
    ok = np.ones(p.shape[0], dtype=bool)
    for pc in percepts:
        hit = np.zeros(p.shape[0], dtype=bool)
        if isinstance(pc, LandmarkPercept):
            for lm in field.landmarks_of_colour(pc.colour):
                hit |= np.asarray(in_landmark_constraint(pc, (lm.x, lm.y), p, tol))
        else:
            for ln in field.lines:
                hit |= np.asarray(in_line_constraint(pc, ln, p, tol))
        ok &= hit
    return ok


def _pull_back(q: Array, o: Pose2D, e: Array) -> Array:
    """Poses ``p`` with ``p @ o + e = q`` (world-frame error ``e``), for each row of ``q``."""
    pa = q[:, 2] - e[2] - o.alpha
    c, s = np.cos(pa), np.sin(pa)
    px = q[:, 0] - e[0] - (c * o.x - s * o.y)
    py = q[:, 1] - e[1] - (s * o.x + c * o.y)
    return np.stack((px, py, np.asarray(wrap_angle(pa), dtype=float)), axis=-1)


def exact_member(problem: Problem, poses: ArrayLike) -> NDArray[np.bool_]:
    """Whether poses lie in the exact set of ``problem`` (thesis (4.12), (4.13), (4.28)-(4.30)).

    Every percept of the frame must be explained by some landmark of its colour or some field
    line; for ``"d"`` the pose must also come from a pose of the first frame's set through
    the odometry with an error in the bound, standing on the carpet (the domain) then too --
    tested on a grid of
    :data:`ERROR_GRID` errors per axis (an inner approximation of the existence).

    Parameters
    ----------
    problem : Problem
        The :class:`Problem`.
    poses : array_like
        ``(m, 3)`` poses ``(x, y, alpha)`` (mm, mm, rad), finite.

    Returns
    -------
    member : numpy.ndarray of bool
        ``(m,)``, True where the pose lies in the exact set.

    Raises
    ------
    ValueError
        If ``problem`` is not a :class:`Problem` or ``poses`` is not a finite ``(m, 3)``
        array.
    """
    pr = _problem(problem)
    p = v.finite_array("poses", poses, shape=(None, 3))
    ok = _frame_member(pr.field, pr.tol, pr.percepts, p)
    if pr.kind == "d" and pr.odometry is not None:
        prev = np.zeros(p.shape[0], dtype=bool)
        b = np.array(pr.odometry_bound)
        axes = [np.linspace(-b[j], b[j], ERROR_GRID) for j in range(3)]
        for ex in axes[0]:
            for ey in axes[1]:
                for ea in axes[2]:
                    todo = ok & ~prev
                    if not todo.any():
                        break
                    pb = _pull_back(p[todo], pr.odometry, np.array([ex, ey, ea]))
                    on = pr.field.contains(pb[:, 0], pb[:, 1])
                    prev[np.flatnonzero(todo)] |= on & _frame_member(
                        pr.field, pr.tol, pr.previous, pb)
        ok &= prev
    return ok


# ---------------------------------------------------------------- the package


def package_resolution(level: int) -> tuple[float, int]:
    """``(cell, pieces)`` of a package resolution level.

    Landmark cells of ``400 / 2**level`` mm, ``2**level`` pieces per oblique line
    (level 0 .. 6).

    Parameters
    ----------
    level : int
        The resolution level, 0 .. 6.

    Returns
    -------
    cell : float
        The landmark cell's side (mm).
    pieces : int
        Pieces per oblique line.

    Raises
    ------
    ValueError
        If ``level`` is not an integer in 0 .. 6.
    """
    lv = v.integer("level", level, minimum=0, maximum=6)
    return 400.0 / 2 ** lv, 2 ** lv


def _package_frame(pr: Problem, percepts: Sequence[Percept], cell: float, pieces: int,
                   start: BoxUnion | None) -> BoxUnion:
    out = start
    for pc in percepts:
        boxes = percept_boxes(pc, pr.field, pr.tol, pieces=pieces, cell=cell)
        out = boxes if out is None else out.intersect(boxes)
        if out.is_empty:
            break
    assert out is not None
    return out


def package_solve(problem: Problem, level: int, *, heading_pieces: int = 1) -> BoxUnion:
    """The package's outer approximation of the problem's set (boxes in ``(x, y, alpha)``).

    Percept covers (:func:`~worldmodel.localization.percept_constraints.percept_boxes`) at the
    resolution :func:`package_resolution` of ``level``, intersected; for ``"d"`` the first
    frame's set is moved with :func:`~worldmodel.localization.constraint_locator.predict`
    (``lam = 1``, the odometry bound as the margin, clipped to the domain) and intersected
    with the second frame's covers.
    ``heading_pieces > 1`` (beyond the thesis) moves each box in that many heading slices
    (the coupled prediction of :func:`~worldmodel.localization.constraint_locator.predict`);
    the default 1 is the corrected prediction of (4.32)/(4.33) (the errata).

    Parameters
    ----------
    problem : Problem
        The :class:`Problem`.
    level : int
        The resolution level (0 .. 6, :func:`package_resolution`).
    heading_pieces : int, optional
        Heading slices of the prediction (problem "d"; 1 .. 1024, default 1).

    Returns
    -------
    boxes : BoxUnion
        ``k = 3``, the outer approximation.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    pr = _problem(problem)
    cell, pieces = package_resolution(level)
    k = v.integer("heading_pieces", heading_pieces, minimum=1, maximum=1024)
    if pr.kind == "d" and pr.odometry is not None:
        first = _package_frame(pr, pr.previous, cell, pieces, None)
        pred = predict(first, pr.odometry, 1.0, np.array(pr.odometry_bound),
                       pr.field.domain, heading_pieces=k)
        return _package_frame(pr, pr.percepts, cell, pieces, pred)
    return _package_frame(pr, pr.percepts, cell, pieces, None)


def _refined_width(name: str, width: Any) -> float:
    w = v.positive_scalar(name, width)
    if w < MIN_REFINED_WIDTH:
        raise ValueError(f"{name} must be >= MIN_REFINED_WIDTH = {MIN_REFINED_WIDTH:g} "
                         "(mm / mrad): the boxes and the time grow fast below it (a problem "
                         f"'d' takes 2-30 s at 20, minutes below); got {w!r}")
    return w


def refined_solve(problem: Problem, width: float, *,
                  heading_pieces: int = HEADING_PIECES, alpha_scale: float = 0.0
                  ) -> BoxUnion:
    """The package's boundary-refining outer approximation (beyond the thesis).

    Start from :func:`package_solve` at level 0 (cells of 400 mm, one piece per oblique
    line) and refine it with :func:`~worldmodel.further.refinement.refine_frame` down to ``width``
    (mm in x and y, mrad in the heading, as Codac's ``eps``): boxes certainly inside the
    constraints are kept whole, boxes certainly outside dropped, the others contracted and
    bisected. For ``"d"`` the first frame's level-0 set is refined the same way, and the
    level-0 result is refined with :func:`~worldmodel.further.refinement.refine_odometry`, which
    pulls each box back through the odometry (in ``heading_pieces`` heading slices) and
    cuts it to what the refined first frame's set allows. The result lies inside
    ``package_solve(problem, 0)``.

    Parameters
    ----------
    problem : Problem
        The :class:`Problem`.
    width : float
        The resolution, at least :data:`MIN_REFINED_WIDTH` (50): mm in x and y, mrad in the
        heading. The boxes and the time grow fast below it (a problem "d" takes 2-30 s at
        20, minutes below).
    heading_pieces : int, optional
        Heading slices of the pull-back (problem "d"; 1 .. 1024, default
        :data:`HEADING_PIECES`).
    alpha_scale : float, optional
        The heading's weight in the widths (:func:`~worldmodel.further.refinement.refine_frame`):
        0 (the default) contracts the headings and bisects the positions only,
        :data:`ALPHA_SCALE` bisects the heading too, in mrad, as Codac (slower: up to about
        10 s per solve at the minimum width on problem "d").

    Returns
    -------
    boxes : BoxUnion
        ``k = 3``, the refined outer approximation, inside ``package_solve(problem, 0)``.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range (``width`` below
        :data:`MIN_REFINED_WIDTH`).
    """
    pr = _problem(problem)
    w = _refined_width("width", width)
    k = v.integer("heading_pieces", heading_pieces, minimum=1, maximum=1024)
    start = package_solve(pr, 0)
    if start.is_empty:
        return start
    if pr.kind == "d" and pr.odometry is not None:
        cell, pieces = package_resolution(0)
        first = refine_frame(_package_frame(pr, pr.previous, cell, pieces, None),
                             pr.previous, pr.field, pr.tol, w, alpha_scale=alpha_scale)
        bound = np.array(pr.odometry_bound)
        if first.is_empty:
            return first
        return refine_odometry(start, pr.percepts, first, pr.previous, pr.odometry, bound,
                               pr.field, pr.tol, w, heading_pieces=k,
                               alpha_scale=alpha_scale)
    return refine_frame(start, pr.percepts, pr.field, pr.tol, w, alpha_scale=alpha_scale)


def locator_solve(problem: Problem, level: int, *, max_boxes: int | None = None,
                  chain_cap: int | None = None) -> BoxUnion:
    """The set chapter 4's :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`
    keeps for the problem: the raw covers of :func:`package_solve` as the locator runs them.

    A locator with the problem's tolerances and the covers of :func:`package_resolution`
    (``cell``, ``line_pieces``) starts from the whole field and takes one step with zero
    odometry and the (first) frame's percepts; for ``"d"`` a second step with the measured
    odometry and the second frame's percepts, the odometry bound as its additive margin
    (``lam = 1``). Unlike :func:`package_solve` it keeps its box budget (``max_boxes``,
    :func:`~worldmodel.localization.constraint_locator.reduce_boxes`) and the cap on the
    running intersection (``chain_cap``), both conservative: the result covers the
    package's, with the volume they add. Its integration is the locator's default
    (Algorithm 5 with the maximal consistent subset), which for these consistent percepts
    intersects all of them.

    Parameters
    ----------
    problem : Problem
        The :class:`Problem`.
    level : int
        The resolution level of the covers (0 .. 6, :func:`package_resolution`).
    max_boxes : int or None, optional
        The locator's box budget (default None: the locator's default, 60).
    chain_cap : int or None, optional
        The cap of its running intersection (default None: the locator's default,
        ``4 max_boxes``).

    Returns
    -------
    boxes : BoxUnion
        ``k = 3``, the locator's belief after the last step.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    pr = _problem(problem)
    cell, pieces = package_resolution(level)
    kw: dict[str, Any] = {}
    if max_boxes is not None:
        kw["max_boxes"] = max_boxes
    if chain_cap is not None:
        kw["chain_cap"] = chain_cap
    two = pr.kind == "d" and pr.odometry is not None
    margin = pr.odometry_bound if two else (0.0, 0.0, 0.0)
    # the problem states its own odometry bound: the locator adds no enlargement of its own
    loc = ConstraintLocator(pr.field, pr.tol, lam=1.0, margin=margin, odometry_k=0.0,
                            line_pieces=pieces,
                            cell=cell, **kw)
    zero = Pose2D(0.0, 0.0, 0.0)
    if two:
        assert pr.odometry is not None
        loc.step(zero, list(pr.previous))
        loc.step(pr.odometry, list(pr.percepts))
    else:
        loc.step(zero, list(pr.percepts))
    return loc.boxes


# ---------------------------------------------------------------- Codac

#: heading scale of the Codac variables: alpha is paved in mrad, so that one width ``eps``
#: means mm in x and y and mrad in the heading
ALPHA_SCALE = 1000.0


def _libm() -> Any:
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("m")
    return ctypes.CDLL(name) if name else None


_LIBM = _libm()
#: The floating-point rounding mode Codac's interval library sets when it is imported
#: (upward, for its outward rounding), or None before the first import.
_CODAC_ROUNDING: list[int] = []


def _codac() -> Any:
    """Import Codac without letting it change the process's rounding mode.

    Codac's interval arithmetic (gaol) switches the FPU to round *upward* when it is imported
    and leaves it so: every float operation of the process -- numpy, the package's kernels,
    the tests -- would then round upward. The mode it sets is recorded and the caller's mode
    restored; :func:`_codac_rounding` sets Codac's mode only while Codac computes."""
    if _CODAC_ROUNDING:
        import codac
        return codac
    before = _LIBM.fegetround() if _LIBM is not None else None
    try:
        import codac
    except ImportError as exc:  # pragma: no cover - codac is a pinned requirement
        raise ImportError("codac_solve needs codac (pip install codac==2.1.2)") from exc
    if _LIBM is not None:
        _CODAC_ROUNDING.append(int(_LIBM.fegetround()))
        _LIBM.fesetround(before)
    return codac


class _codac_rounding:
    """``with _codac_rounding():`` Codac's rounding mode inside, the caller's restored after."""

    def __enter__(self) -> None:
        self.before = _LIBM.fegetround() if _LIBM is not None else None
        if _LIBM is not None and _CODAC_ROUNDING:
            _LIBM.fesetround(_CODAC_ROUNDING[0])

    def __exit__(self, *exc: Any) -> None:
        if _LIBM is not None:
            _LIBM.fesetround(self.before)


def _union(c: Any, ctcs: list[Any]) -> Any:
    if len(ctcs) == 1:
        return ctcs[0]
    u = c.CtcUnion(ctcs[0], ctcs[1])
    for k in ctcs[2:]:
        u |= k
    return u


def _codac_alternatives(c: Any, pr: Problem, pc: Percept, var: Any, px: Any, py: Any,
                        pa: Any, make: Any) -> list[list[Any]]:
    """One list per landmark of the percept's colour or per field line, of ``make(f, y)`` for
    the relation ``f(pose) in y`` of each side of it (pose expression ``(px, py, pa)``, pa in
    rad); lines no side of which fits are left out."""
    tol = pr.tol
    out: list[list[Any]] = []
    if isinstance(pc, LandmarkPercept):
        e_d = tol.landmark_distance(pc.distance)
        for lm in pr.field.landmarks_of_colour(pc.colour):
            dx, dy = lm.x - px, lm.y - py
            th = pa + pc.bearing
            f = c.AnalyticFunction([var], c.vec(
                c.sqrt(c.sqr(dx) + c.sqr(dy)),
                c.atan2(-dx * c.sin(th) + dy * c.cos(th), dx * c.cos(th) + dy * c.sin(th))))
            y = c.IntervalVector([[max(0.0, pc.distance - e_d), pc.distance + e_d],
                                  [-tol.landmark_beta, tol.landmark_beta]])
            out.append([make(f, y)])
    else:
        e_d = tol.line_distance(pc.d)
        e_t = tol.line_t
        for ln in pr.field.lines:
            sb, cb = math.sin(ln.beta), math.cos(ln.beta)
            g0 = ln.d + sb * px - cb * py
            u = cb * px + sb * py
            sides = []
            for s in (1, -1):
                ang0 = ln.beta + s * math.pi / 2 - pc.beta
                if s > 0:
                    ur = (ln.t_min - pc.t_min - e_t, ln.t_max - pc.t_max + e_t)
                else:
                    ur = (pc.t_max + ln.t_min - e_t, pc.t_min + ln.t_max + e_t)
                if ur[0] > ur[1]:
                    continue
                f = c.AnalyticFunction([var], c.vec(
                    s * g0, u, c.atan2(c.sin(ang0 - pa), c.cos(ang0 - pa))))
                y = c.IntervalVector([[max(0.0, pc.d - e_d), pc.d + e_d], list(ur),
                                      [-tol.line_beta, tol.line_beta]])
                sides.append(make(f, y))
            if sides:
                out.append(sides)
    return out


def _codac_percept(c: Any, pr: Problem, pc: Percept, var: Any, px: Any, py: Any, pa: Any
                   ) -> Any | None:
    """A contractor for one percept on the pose expression ``(px, py, pa)`` (pa in rad)."""
    groups = _codac_alternatives(c, pr, pc, var, px, py, pa, c.CtcInverse)
    ctcs = [k for g in groups for k in g]
    return _union(c, ctcs) if ctcs else None


def _codac_contractor(c: Any, pr: Problem) -> Any | None:
    var = c.VectorVar(3)
    qa = var[2] / ALPHA_SCALE
    parts = []
    for pc in pr.percepts:
        k = _codac_percept(c, pr, pc, var, var[0], var[1], qa)
        if k is None:
            return None
        parts.append(k)
    if pr.kind == "d" and pr.odometry is not None:
        o, b = pr.odometry, pr.odometry_bound
        pa = qa - c.Interval(-b[2], b[2]) - o.alpha
        px = var[0] - c.Interval(-b[0], b[0]) - (c.cos(pa) * o.x - c.sin(pa) * o.y)
        py = var[1] - c.Interval(-b[1], b[1]) - (c.sin(pa) * o.x + c.cos(pa) * o.y)
        lo, hi = pr.field.domain
        # the robot stood on the carpet at the first frame too
        parts.append(c.CtcInverse(c.AnalyticFunction([var], c.vec(px, py)),
                                  c.IntervalVector([[lo[0], hi[0]], [lo[1], hi[1]]])))
        for pc in pr.previous:
            k = _codac_percept(c, pr, pc, var, px, py, pa)
            if k is None:
                return None
            parts.append(k)
    out = parts[0]
    for k in parts[1:]:
        out = c.CtcInter(out, k)
    return out


def _codac_eps(name: str, eps: Any) -> float:
    e = v.positive_scalar(name, eps)
    if e < MIN_CODAC_EPS:
        raise ValueError(f"{name} must be >= MIN_CODAC_EPS = {MIN_CODAC_EPS:g} (mm / mrad): a "
                         f"paving's box count grows fourfold with each halving of {name} "
                         "(about 14,000 boxes at 50 for one frame), finer ones take minutes to "
                         f"hours; got {e!r}")
    return e


def codac_solve(problem: Problem, eps: float) -> BoxUnion:
    """Codac's outer approximation of the problem's set, as boxes in ``(x, y, alpha)``.

    The constraints as :class:`codac.CtcInverse` contractors (unions over landmarks of the
    colour and over field lines and sides, intersections over the percepts; for ``"d"`` the
    first frame's constraints on the pulled-back pose ``(q - e) @ odometry^-1`` with ``e``
    an interval constant, and that pose on the carpet), paved by :func:`codac.pave` over the
    field's domain down to boxes of width ``eps`` (mm in x, y; mrad in alpha). The outer
    boxes of the paving are returned with alpha in rad.

    Parameters
    ----------
    problem : Problem
        The :class:`Problem`.
    eps : float
        Paving width (at least :data:`MIN_CODAC_EPS`, 50): mm in x and y, mrad in the heading.

    Returns
    -------
    boxes : BoxUnion
        ``k = 3``, the paving's outer boxes (alpha in rad, widened outward by a few ulps);
        possibly empty.

    Raises
    ------
    ValueError
        If ``problem`` is not a :class:`Problem` or ``eps`` is not a number >= MIN_CODAC_EPS.
    ImportError
        If Codac is not installed.
    """
    pr = _problem(problem)
    e = _codac_eps("eps", eps)
    c = _codac()
    with _codac_rounding():
        ctc = _codac_contractor(c, pr)
        if ctc is None:
            return BoxUnion.empty(3)
        lo, hi = pr.field.domain
        x0 = c.IntervalVector([[lo[0], hi[0]], [lo[1], hi[1]],
                               [lo[2] * ALPHA_SCALE, hi[2] * ALPHA_SCALE]])
        paving = c.pave(x0, ctc, e)
        boxes = paving.boxes(c.PavingOut.outer)
        if not boxes:
            return BoxUnion.empty(3)
        arr = np.array([[[bx[j].lb(), bx[j].ub()] for j in range(3)] for bx in boxes])
    return _from_codac(arr)


def _from_codac(arr: Array) -> BoxUnion:
    """Codac's boxes ``(m, 3, 2)`` (alpha in mrad) as a BoxUnion, alpha in rad."""
    arr = np.array(arr, dtype=float)
    arr[:, 2, :] /= ALPHA_SCALE
    # outward by the rounding of the division (a few ulps of pi)
    arr[:, 2, 0] = np.maximum(arr[:, 2, 0] - 8 * bk.EPS * math.pi, -math.pi)
    arr[:, 2, 1] = np.minimum(arr[:, 2, 1] + 8 * bk.EPS * math.pi, math.pi)
    return BoxUnion(arr)


def _chain(ctor: Any, parts: list[Any]) -> Any:
    out = parts[0]
    for k in parts[1:]:
        out = ctor(out, k)
    return out


def codac_separator_solve(problem: Problem, eps: float, *, split: bool = True,
                          centered_form: bool = False) -> BoxUnion:
    """Codac's separators paved into inner and outer boxes (problems a, b, c).

    Each relation of :func:`codac_solve` becomes a :class:`codac.SepInverse` (``f(pose) in
    y`` and its complement), joined by :class:`codac.SepUnion` (which landmark, which line
    and side) and :class:`codac.SepInter` (the percepts of the frame), and :func:`codac.pave`
    with a separator stops bisecting boxes proven inside the set. Two formulations:

    * ``split=True`` (the default): one paving per candidate of the frame's first percept
      (each landmark of its colour, each field line with its sides), intersected with the
      other percepts; the result is the union of the pavings' outer boxes;
    * ``split=False``: one paving of the union over all candidates.

    ``centered_form`` is passed to every :class:`codac.SepInverse` (Codac's default is
    True). With the centred form Codac 2.1.2's separators of these relations prove poses
    *inside* the complement of a line's constraint that are not (their inner contraction
    cuts the heading wrongly near the branch of ``atan2``), and the union then drops true
    poses; the default here is therefore False, which is sound on every problem tried
    (tests/unit/test_solver_comparison.py).

    Parameters
    ----------
    problem : Problem
        The :class:`Problem`, of kind ``"a"``, ``"b"`` or ``"c"`` (:data:`SEPARATOR_KINDS`).
    eps : float
        Paving width (at least :data:`MIN_CODAC_EPS`, 50): mm in x and y, mrad in the heading.
    split : bool, optional
        One paving per candidate (default True) or one over their union.
    centered_form : bool, optional
        Codac's centred form in the separators (default False; see above).

    Returns
    -------
    boxes : BoxUnion
        ``k = 3``, the outer boxes of the paving(s) (inner and boundary boxes; alpha in rad,
        widened outward by a few ulps); possibly empty.

    Raises
    ------
    ValueError
        If ``problem`` is not a :class:`Problem` of kind a, b or c, or ``eps`` is not a
        number >= MIN_CODAC_EPS.
    ImportError
        If Codac is not installed.
    """
    pr = _problem(problem)
    if pr.kind not in SEPARATOR_KINDS:
        raise ValueError(f"problem must be of kind {SEPARATOR_KINDS} (one frame), "
                         f"got kind {pr.kind!r}")
    e = _codac_eps("eps", eps)
    split = v.flag("split", split)
    cf = v.flag("centered_form", centered_form)
    c = _codac()
    with _codac_rounding():
        var = c.VectorVar(3)
        qa = var[2] / ALPHA_SCALE

        def make(f: Any, y: Any) -> Any:
            return c.SepInverse(f, y, cf)

        groups = [_codac_alternatives(c, pr, pc, var, var[0], var[1], qa, make)
                  for pc in pr.percepts]
        if not groups or any(not g for g in groups):
            return BoxUnion.empty(3)
        rest = [_chain(c.SepUnion, [k for g in gs for k in g]) for gs in groups[1:]]
        firsts = ([_chain(c.SepUnion, g) for g in groups[0]] if split
                  else [_chain(c.SepUnion, [k for g in groups[0] for k in g])])
        lo, hi = pr.field.domain
        x0 = c.IntervalVector([[lo[0], hi[0]], [lo[1], hi[1]],
                               [lo[2] * ALPHA_SCALE, hi[2] * ALPHA_SCALE]])
        rows = []
        for first in firsts:
            paving = c.pave(x0, _chain(c.SepInter, [first, *rest]), e)
            rows += [[[bx[j].lb(), bx[j].ub()] for j in range(3)]
                     for bx in paving.boxes(c.PavingInOut.outer) if not bx.is_empty()]
    if not rows:
        return BoxUnion.empty(3)
    return _from_codac(np.array(rows))


# ---------------------------------------------------------------- measures


@njit
def _cover_count(b: Array, pts: Array) -> NDArray[np.int64]:
    """How many of the boxes ``b`` contain each point (closed boxes)."""
    m, n = pts.shape[0], b.shape[0]
    out = np.zeros(m, dtype=np.int64)
    for i in range(m):
        x, y, a = pts[i, 0], pts[i, 1], pts[i, 2]
        k = 0
        for j in range(n):
            if (b[j, 0, 0] <= x <= b[j, 0, 1] and b[j, 1, 0] <= y <= b[j, 1, 1]
                    and b[j, 2, 0] <= a <= b[j, 2, 1]):
                k += 1
        out[i] = k
    return out


@njit
def _first_box(b: Array, pts: Array) -> NDArray[np.int64]:
    """Index of the first box containing each point, -1 if none."""
    m, n = pts.shape[0], b.shape[0]
    out = np.full(m, -1, dtype=np.int64)
    for i in range(m):
        x, y, a = pts[i, 0], pts[i, 1], pts[i, 2]
        for j in range(n):
            if (b[j, 0, 0] <= x <= b[j, 0, 1] and b[j, 1, 0] <= y <= b[j, 1, 1]
                    and b[j, 2, 0] <= a <= b[j, 2, 1]):
                out[i] = j
                break
    return out


def _sample_boxes(boxes: BoxUnion, n: int, rng: np.random.Generator
                  ) -> tuple[Array, Array]:
    """``n`` points drawn from the boxes in proportion to their volumes, and the weight
    ``1 / (boxes containing the point)`` of each (their mean times the summed volume is the
    union's volume)."""
    lo, hi = boxes.lower, boxes.upper
    vol = np.prod(hi - lo, axis=1)
    idx = rng.choice(boxes.n, size=n, p=vol / vol.sum())
    pts = lo[idx] + rng.random((n, 3)) * (hi[idx] - lo[idx])
    count = _cover_count(np.ascontiguousarray(boxes.bounds), pts)
    return pts, 1.0 / np.maximum(count, 1)



@dataclass(frozen=True)
class ExactEstimate:
    """The exact set of a problem estimated by sampling (:func:`exact_samples`).

    ``points``: ``(m, 3)`` poses of the exact set (drawn from the tightest outer result);
    ``volume``: the estimated volume of the exact set (mm^2 rad); ``n_samples``: the number
    of points drawn.

    Parameters
    ----------
    points : numpy.ndarray
        ``(m, 3)`` poses ``(x, y, alpha)`` of the exact set (mm, mm, rad).
    volume : float
        The estimated volume of the exact set (mm^2 rad).
    n_samples : int
        The number of points drawn.
    """

    points: Array
    volume: float
    n_samples: int


def exact_samples(problem: Problem, outer: BoxUnion, n: int, rng: np.random.Generator
                  ) -> ExactEstimate:
    """Estimate the exact set by dense sampling inside an outer approximation ``outer``.

    ``n`` points are drawn uniformly from the union of ``outer``'s boxes (volume-weighted
    with a ``1/count`` correction for overlapping boxes); those in the exact set
    (:func:`exact_member`) are returned and the exact volume is the union's volume times
    their weighted share. The estimate is unbiased when ``outer`` contains the exact set.

    Parameters
    ----------
    problem : Problem
        The :class:`Problem`.
    outer : BoxUnion
        A BoxUnion (k = 3) containing the exact set, e.g. the tightest solver result.
    n : int
        Number of sample points (1 .. 10**7).
    rng : numpy.random.Generator
        The random generator.

    Returns
    -------
    estimate : ExactEstimate
        The sample points in the exact set, the estimated exact volume and ``n``; no points
        and volume 0 for an empty ``outer``.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    pr = _problem(problem)
    if not isinstance(outer, BoxUnion) or outer.k != 3:
        raise ValueError(f"outer must be a BoxUnion over (x, y, alpha), got {v.show(outer)}")
    n = v.integer("n", n, minimum=1, maximum=10**7)
    rng = v.generator("rng", rng)
    if outer.is_empty:
        return ExactEstimate(np.zeros((0, 3)), 0.0, n)
    pts, w = _sample_boxes(outer, n, rng)
    inside = exact_member(pr, pts)
    vol = outer.volume("sum") * float(np.mean(w * inside))
    return ExactEstimate(pts[inside], vol, n)


def measure(problem: Problem, boxes: BoxUnion, exact: ExactEstimate,
            rng: np.random.Generator, n_volume: int = 4000) -> dict[str, float]:
    """Quality of one solver's result against the truth and the exact set.

    Returns a dict: ``truth`` (1.0 if the result contains the true pose, else 0.0),
    ``exact_inside`` (share of the exact-set points inside the result; 1.0 for a sound
    solver), ``volume`` (of the union of the boxes, mm^2 rad, by ``n_volume`` samples unless
    the boxes are disjoint), ``volume_ratio`` (volume / exact volume), ``boxes``,
    ``components`` (connected components,
    :func:`worldmodel.localization.constraint_kernels.component_labels`: touching
    boxes connected, headings periodic) and ``components_exact`` (those holding exact points).

    Parameters
    ----------
    problem : Problem
        The :class:`Problem` (its truth).
    boxes : BoxUnion
        The solver's result, ``k = 3``.
    exact : ExactEstimate
        The exact set's estimate (:func:`exact_samples`).
    rng : numpy.random.Generator
        The random generator of the volume's samples.
    n_volume : int, optional
        Sample points of the union's volume (1 .. 10**7, default 4000).

    Returns
    -------
    quality : dict of str to float
        The entries named above; all 0 for an empty result (``exact_inside`` 1.0 if the
        estimate has no points either); ``volume_ratio`` is inf for an exact volume of 0.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    pr = _problem(problem)
    if not isinstance(boxes, BoxUnion) or boxes.k != 3:
        raise ValueError(f"boxes must be a BoxUnion over (x, y, alpha), got {v.show(boxes)}")
    v.instance("exact", exact, ExactEstimate)
    rng = v.generator("rng", rng)
    n_volume = v.integer("n_volume", n_volume, minimum=1, maximum=10**7)
    if boxes.is_empty:
        return {"truth": 0.0, "exact_inside": 0.0 if len(exact.points) else 1.0,
                "volume": 0.0, "volume_ratio": 0.0, "boxes": 0.0, "components": 0.0,
                "components_exact": 0.0}
    b = np.ascontiguousarray(boxes.bounds)
    t = pr.truth
    truth = float(bk.contains_pose(b, boxes.n, t.x, t.y, t.alpha))
    vsum = boxes.volume("sum")
    _, w = _sample_boxes(boxes, n_volume, rng)
    vol = vsum * float(np.mean(w))
    labels = bk.component_labels(b, boxes.n)
    first = _first_box(b, np.ascontiguousarray(exact.points)) if len(exact.points) else (
        np.zeros(0, dtype=np.int64))
    held = np.unique(labels[first[first >= 0]]) if first.size else np.zeros(0)
    inside = float(np.mean(first >= 0)) if first.size else 1.0
    return {"truth": truth, "exact_inside": inside, "volume": vol,
            "volume_ratio": vol / exact.volume if exact.volume > 0 else math.inf,
            "boxes": float(boxes.n), "components": float(np.unique(labels).size),
            "components_exact": float(held.size)}


def compare_solvers(problem: Problem, rng: np.random.Generator, *,
                    package_levels: Sequence[int] = PACKAGE_LEVELS,
                    codac_eps: Sequence[float] = CODAC_EPS,
                    n_samples: int = 4000,
                    refined_widths: Sequence[float] = (),
                    locator_levels: Sequence[int] = (),
                    separator_eps: Sequence[float] = (),
                    separator_union_eps: Sequence[float] = (),
                    separator_centred_eps: Sequence[float] = ()) -> list[dict[str, Any]]:
    """The solvers on one problem at every resolution, measured against one exact estimate.

    Each solve is timed (:func:`time.perf_counter`, building the covers or contractors
    included). The exact set is sampled (``n_samples`` points) inside the result with the
    smallest summed box volume. Returns one row per solver and resolution: ``solver``
    (``"package"``, ``"codac"``, for each of ``refined_widths`` ``"refined"``
    (:func:`refined_solve`), for each of ``locator_levels`` ``"locator"``
    (:func:`locator_solve`) and for each of ``separator_eps`` ``"separator"``
    (:func:`codac_separator_solve`, split; problems a, b, c only; ``"sep-union"`` for
    ``separator_union_eps``: one paving over the union, ``"sep-centred"`` for
    ``separator_centred_eps``: split, with Codac's centred form)), ``resolution`` (mm: the
    package's and the locator's landmark cell, Codac's and the refined solver's width),
    ``time_ms`` and the entries of :func:`measure`, plus ``kind``.

    Parameters
    ----------
    problem : Problem
        The :class:`Problem`.
    rng : numpy.random.Generator
        The random generator (exact samples and volumes).
    package_levels : sequence of int, optional
        The package's resolution levels, each 0 .. 6 (default :data:`PACKAGE_LEVELS`).
    codac_eps : sequence of float, optional
        Codac's paving widths, each >= :data:`MIN_CODAC_EPS` (default :data:`CODAC_EPS`).
    n_samples : int, optional
        Sample points of the exact estimate (1 .. 10**7, default 4000).
    refined_widths : sequence of float, optional
        Widths of :func:`refined_solve`, each >= :data:`MIN_REFINED_WIDTH` (default none).
    locator_levels : sequence of int, optional
        Resolution levels of :func:`locator_solve`, each 0 .. 6 (default none).
    separator_eps : sequence of float, optional
        Widths of :func:`codac_separator_solve`, each >= :data:`MIN_CODAC_EPS` (default
        none; not for problem "d").
    separator_union_eps, separator_centred_eps : sequence of float, optional
        Widths of :func:`codac_separator_solve` with ``split=False``, and with
        ``centered_form=True``, each >= :data:`MIN_CODAC_EPS` (default none; not for
        problem "d").

    Returns
    -------
    rows : list of dict
        One row per solver and resolution, with the keys named above and
        ``exact_volume`` (mm^2 rad) and ``exact_points`` of the exact estimate.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range, or no resolution is given;
        or if none of the ``n_samples`` points drawn in the tightest (non-empty) result lies
        in the exact set: the exact volume is then unknown, and its ratios would be infinite
        (raise ``n_samples`` or add a finer resolution).
    """
    pr = _problem(problem)
    rng = v.generator("rng", rng)
    levels = [v.integer(f"package_levels[{i}]", x, minimum=0, maximum=6)
              for i, x in enumerate(v.sequence("package_levels", package_levels))]
    epss = [_codac_eps(f"codac_eps[{i}]", x)
            for i, x in enumerate(v.sequence("codac_eps", codac_eps))]
    n_samples = v.integer("n_samples", n_samples, minimum=1, maximum=10**7)
    widths = [_refined_width(f"refined_widths[{i}]", x)
              for i, x in enumerate(v.sequence("refined_widths", refined_widths))]
    loc_levels = [v.integer(f"locator_levels[{i}]", x, minimum=0, maximum=6)
                  for i, x in enumerate(v.sequence("locator_levels", locator_levels))]
    sep_runs: list[tuple[str, float, dict[str, bool]]] = []
    for name, solver, arg, kw in (
            ("separator_eps", "separator", separator_eps, {}),
            ("separator_union_eps", "sep-union", separator_union_eps, {"split": False}),
            ("separator_centred_eps", "sep-centred", separator_centred_eps,
             {"centered_form": True})):
        xs = [_codac_eps(f"{name}[{i}]", x) for i, x in enumerate(v.sequence(name, arg))]
        if xs and pr.kind not in SEPARATOR_KINDS:
            raise ValueError(f"{name} must be empty for problem {pr.kind!r} (separators "
                             f"are posed for {SEPARATOR_KINDS})")
        sep_runs += [(solver, x, kw) for x in xs]
    if not levels and not epss and not widths and not loc_levels and not sep_runs:
        raise ValueError("package_levels, codac_eps, refined_widths, locator_levels and "
                         "separator_eps must not all be empty")
    results: list[tuple[str, float, BoxUnion, float]] = []
    for lv in levels:
        t0 = time.perf_counter()
        out = package_solve(pr, lv)
        results.append(("package", package_resolution(lv)[0], out,
                        1000.0 * (time.perf_counter() - t0)))
    for e in epss:
        t0 = time.perf_counter()
        out = codac_solve(pr, e)
        results.append(("codac", float(e), out, 1000.0 * (time.perf_counter() - t0)))
    for w in widths:
        t0 = time.perf_counter()
        out = refined_solve(pr, w)
        results.append(("refined", float(w), out, 1000.0 * (time.perf_counter() - t0)))
    for lv in loc_levels:
        t0 = time.perf_counter()
        out = locator_solve(pr, lv)
        results.append(("locator", package_resolution(lv)[0], out,
                        1000.0 * (time.perf_counter() - t0)))
    for solver, e, kw in sep_runs:
        t0 = time.perf_counter()
        out = codac_separator_solve(pr, e, **kw)
        results.append((solver, float(e), out, 1000.0 * (time.perf_counter() - t0)))
    # the exact set is sampled inside the tightest sound result (the centred-form
    # separators can lose true poses)
    nonempty = [r for r in results if not r[2].is_empty and r[0] != "sep-centred"]
    best = min(nonempty, key=lambda r: r[2].volume("sum")) if nonempty else None
    tight = best[2] if best is not None else BoxUnion.empty(3)
    exact = exact_samples(pr, tight, n_samples, rng)
    if best is not None and exact.volume <= 0.0:
        raise ValueError(f"n_samples = {n_samples}: no point drawn in the tightest result "
                         f"({best[0]} at {best[1]:g}) lies in the exact set, so the volume "
                         "ratios would be infinite; raise n_samples or add a finer resolution "
                         "(package_levels, codac_eps, refined_widths, locator_levels, "
                         "separator_eps)")
    rows = []
    for solver, res, out, ms in results:
        row: dict[str, Any] = {"kind": pr.kind, "solver": solver, "resolution": res,
                               "time_ms": ms}
        row.update(measure(pr, out, exact, rng))
        row["exact_volume"] = exact.volume
        row["exact_points"] = float(len(exact.points))
        rows.append(row)
    return rows


def _study_truth(task: tuple[str, int, np.random.Generator, dict[str, Any]]
                 ) -> list[dict[str, Any]]:
    # one truth of study() on an executor: its kind, index, own generator and solver options
    k, i, g, kw = task
    rows = compare_solvers(make_problem(k, g), g, **kw)
    for row in rows:
        row["truth_index"] = i
    return rows


def study(kinds: Sequence[str], n_truths: int, rng: np.random.Generator, *,
          package_levels: Sequence[int] = PACKAGE_LEVELS,
          codac_eps: Sequence[float] = CODAC_EPS, n_samples: int = 4000,
          refined_widths: Sequence[float] = (), locator_levels: Sequence[int] = (),
          separator_eps: Sequence[float] = (), separator_union_eps: Sequence[float] = (),
          separator_centred_eps: Sequence[float] = (), executor: Any = None
          ) -> list[dict[str, Any]]:
    """:func:`compare_solvers` on ``n_truths`` random problems of each of ``kinds``.

    The problems are drawn by :func:`make_problem`; the rows of all, each with its
    ``truth_index``.

    Parameters
    ----------
    kinds : sequence of str
        The problems, each ``"a"``, ``"b"``, ``"c"`` or ``"d"``; at least one.
    n_truths : int
        Random problems per kind (1 .. 100000).
    rng : numpy.random.Generator
        The random generator.
    package_levels, codac_eps, n_samples, refined_widths, locator_levels : optional
        As :func:`compare_solvers`.
    separator_eps, separator_union_eps, separator_centred_eps : optional
        As :func:`compare_solvers`.
    executor : object or None, optional
        ``None`` (default): the truths one after the other, all drawn from ``rng`` in turn
        (the chapter's study). An executor with ``submit`` and ``map`` (a
        :class:`concurrent.futures.ProcessPoolExecutor`, a ``dask.distributed.Client`` or its
        ``get_executor()``): each truth is a task with its own generator,
        ``rng.spawn(len(kinds) * n_truths)`` in the order of the rows -- other draws than
        without an executor, but the same rows on every executor and worker (only
        ``time_ms`` is measured where a truth runs; :func:`worldmodel.core.parallel.map_tasks`).

    Returns
    -------
    rows : list of dict
        The rows of :func:`compare_solvers` for every problem, each with ``truth_index``
        (the problem's number within its kind), in the order of ``kinds`` and truths.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range (a bad item of ``kinds`` is
        named ``kinds[i]``).
    """
    ks = [v.choice(f"kinds[{i}]", k, KINDS)
          for i, k in enumerate(v.sequence("kinds", kinds, "a sequence of problem kinds"))]
    if not ks:
        raise ValueError(f"kinds must name at least one problem of {KINDS}, got none")
    n_truths = v.integer("n_truths", n_truths, minimum=1, maximum=100_000)
    rng = v.generator("rng", rng)
    if v.executor("executor", executor) is not None:
        kw = {"package_levels": package_levels, "codac_eps": codac_eps, "n_samples": n_samples,
              "refined_widths": refined_widths, "locator_levels": locator_levels,
              "separator_eps": separator_eps, "separator_union_eps": separator_union_eps,
              "separator_centred_eps": separator_centred_eps}
        keys = [(k, i) for k in ks for i in range(n_truths)]
        tasks = [(k, i, g, kw) for (k, i), g in zip(keys, rng.spawn(len(keys)))]
        return [row for part in parallel.map_tasks(_study_truth, tasks, executor)
                for row in part]
    rows: list[dict[str, Any]] = []
    for k in ks:
        for i in range(n_truths):
            pr = make_problem(k, rng)
            for row in compare_solvers(pr, rng, package_levels=package_levels,
                                       codac_eps=codac_eps, n_samples=n_samples,
                                       refined_widths=refined_widths,
                                       locator_levels=locator_levels,
                                       separator_eps=separator_eps,
                                       separator_union_eps=separator_union_eps,
                                       separator_centred_eps=separator_centred_eps):
                row["truth_index"] = i
                rows.append(row)
    return rows


def summarize_study(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One line per problem, solver and resolution of the rows of :func:`study`.

    ``truth_pct`` (truth contained, %),
    ``exact_inside_pct``, ``volume_ratio`` (median over the truths of volume / exact
    volume), ``components_exact`` and ``components`` (means), ``time_ms`` (median), ``n``.

    Parameters
    ----------
    rows : sequence of dict
        Rows of :func:`compare_solvers` or :func:`study`; not empty.

    Returns
    -------
    summary : list of dict
        One line per ``(kind, solver, resolution)``, by problem, then package, locator,
        Codac, separator and refined, finest resolution last; with ``kind``, ``solver``, ``resolution``, ``n``,
        the entries named above and ``boxes`` (median). ``volume_ratio`` is the median of
        the finite ratios (inf if none is finite).

    Raises
    ------
    ValueError
        If ``rows`` is empty or holds a row without ``kind``, ``solver`` and ``resolution``.
    """
    rs = v.sequence("rows", rows, "a sequence of rows of compare_solvers")
    if not rs:
        raise ValueError("rows must not be empty")
    groups: dict[tuple[str, str, float], list[dict[str, Any]]] = {}
    for r in rs:
        if not isinstance(r, dict) or not {"kind", "solver", "resolution"} <= set(r):
            raise ValueError(f"rows must be rows of compare_solvers, got {v.show(r)}")
        groups.setdefault((r["kind"], r["solver"], float(r["resolution"])), []).append(r)
    out = []
    order = {"package": 0, "locator": 1, "codac": 2, "separator": 3, "sep-union": 4,
             "sep-centred": 5, "refined": 6}
    for (k, s, res), g in sorted(groups.items(),
                                 key=lambda kv: (kv[0][0], order.get(kv[0][1], 7),
                                                 -kv[0][2])):
        ratio = [r["volume_ratio"] for r in g if math.isfinite(r["volume_ratio"])]
        out.append({
            "kind": k, "solver": s, "resolution": res, "n": len(g),
            "truth_pct": 100.0 * float(np.mean([r["truth"] for r in g])),
            "exact_inside_pct": 100.0 * float(np.mean([r["exact_inside"] for r in g])),
            "volume_ratio": float(np.median(ratio)) if ratio else math.inf,
            "components_exact": float(np.mean([r["components_exact"] for r in g])),
            "components": float(np.mean([r["components"] for r in g])),
            "boxes": float(np.median([r["boxes"] for r in g])),
            "time_ms": float(np.median([r["time_ms"] for r in g])),
        })
    return out


#: the entries of a line of :func:`summarize_study` that :func:`format_table` prints
_TABLE_KEYS = ("kind", "solver", "resolution", "n", "truth_pct", "volume_ratio",
               "components", "components_exact", "boxes", "time_ms")
#: the entries :func:`verdicts` and :func:`finest_verdicts` compare
_VERDICT_KEYS = ("kind", "solver", "resolution", "volume_ratio", "time_ms")


def _summary(summary: Any, keys: Sequence[str]) -> list[dict[str, Any]]:
    """The lines of ``summary``: a non-empty sequence of dicts of :func:`summarize_study`,
    each with ``keys`` (``kind`` and ``solver`` strings, ``n`` a count, ``volume_ratio`` a
    number >= 0 or inf, the others finite numbers); a ValueError naming ``summary``
    otherwise."""
    what = "a sequence of lines (dicts) of summarize_study"
    rs = v.sequence("summary", summary, what)
    if not rs:
        raise ValueError(f"summary must be {what}, got none")
    for i, r in enumerate(rs):
        if not isinstance(r, dict):
            raise ValueError(f"summary[{i}] must be a line (dict) of summarize_study, got "
                             f"{type(r).__name__} {v.show(r)}")
        missing = [k for k in keys if k not in r]
        if missing:
            raise ValueError(f"summary[{i}] must be a line of summarize_study with "
                             f"{', '.join(keys)}; it has no {', '.join(missing)}")
        for k in keys:
            name = f"summary[{i}][{k!r}]"
            if k in ("kind", "solver"):
                v.text(name, r[k], nonempty=True)
            elif k == "n":
                v.integer(name, r[k], minimum=1)
            elif k == "volume_ratio":
                x = r[k]
                if v.is_bool(x) or not isinstance(x, (int, float, np.integer, np.floating)) \
                        or not x >= 0:
                    raise ValueError(f"{name} must be a number >= 0 or inf, got {v.show(x)}")
            else:
                v.finite_scalar(name, r[k])
    return rs


def format_table(summary: Sequence[dict[str, Any]]) -> str:
    """The lines of :func:`summarize_study` as a fixed-width text table.

    Parameters
    ----------
    summary : sequence of dict
        The lines of :func:`summarize_study`; not empty, each with ``kind``, ``solver``,
        ``resolution``, ``n``, ``truth_pct``, ``volume_ratio``, ``components``,
        ``components_exact``, ``boxes`` and ``time_ms``.

    Returns
    -------
    table : str
        A header, a rule and one line per entry of ``summary``, joined by newlines.

    Raises
    ------
    ValueError
        If ``summary`` is not a non-empty sequence of such dicts (``kind`` and ``solver``
        strings, ``n`` a positive count, ``volume_ratio`` a number >= 0 or inf, the other
        entries finite numbers).
    """
    rs = _summary(summary, _TABLE_KEYS)
    head = (f"{'problem':<8}{'solver':<12}{'res mm':>7}{'n':>5}{'truth %':>8}"
            f"{'vol/exact':>10}{'comp (exact)':>13}{'boxes':>8}{'ms':>9}")
    lines = [head, "-" * len(head)]
    for r in rs:
        comp = f"{r['components']:.1f} ({r['components_exact']:.1f})"
        lines.append(f"{r['kind']:<8}{r['solver']:<12}{r['resolution']:>7.0f}{r['n']:>5d}"
                     f"{r['truth_pct']:>8.1f}{r['volume_ratio']:>10.2f}{comp:>13}"
                     f"{r['boxes']:>8.0f}{r['time_ms']:>9.1f}")
    return "\n".join(lines)


def _within(a: float, b: float, share: float) -> bool:
    return abs(a - b) <= share * min(a, b)


def finest_verdicts(summary: Sequence[dict[str, Any]], solver: str = "codac",
                    against: str = "package") -> list[dict[str, Any]]:
    """Per problem: ``solver`` at its finest resolution against ``against`` at its finest.

    The finest resolution of a solver is its smallest ``resolution`` in ``summary`` for that
    problem (the package's finest cells, Codac's finest paving width). A verdict at equal
    width (:func:`verdicts`) can hide that one solver's finest result is tighter than the
    other's finest, which may be finer still: this names it.

    Parameters
    ----------
    summary : sequence of dict
        The lines of :func:`summarize_study`; not empty, each with ``kind``, ``solver``,
        ``resolution``, ``volume_ratio`` and ``time_ms``.
    solver, against : str
        The two solvers, different, each a solver of :func:`compare_solvers`
        (``"package"``, ``"locator"``, ``"codac"``, ``"separator"``, ``"sep-union"``,
        ``"sep-centred"`` or ``"refined"``; default ``"codac"`` against ``"package"``).

    Returns
    -------
    verdicts : list of dict
        One per problem that both solvers have, in the order of :data:`KINDS`: ``kind``,
        ``resolution`` and ``volume_ratio`` of ``solver``'s finest line,
        ``against_resolution`` and ``against_ratio`` of ``against``'s, ``time_ms`` and
        ``against_time_ms``, and ``tighter``: ``solver``, ``against`` or ``"neither"``
        (median volume ratios within 5 % of each other, the rule of :func:`verdicts`).

    Raises
    ------
    ValueError
        If ``summary`` is not a non-empty sequence of lines of :func:`summarize_study` with
        those entries (``kind`` and ``solver`` strings, ``volume_ratio`` a number >= 0 or
        inf, ``resolution`` and ``time_ms`` finite numbers), or ``solver`` or ``against`` is
        no solver of :func:`compare_solvers`, or they are the same.
    """
    rs = _summary(summary, _VERDICT_KEYS)
    solver = v.choice("solver", solver, _SOLVERS)
    against = v.choice("against", against, _SOLVERS)
    if solver == against:
        raise ValueError(f"solver and against must be two different solvers, got {solver!r} "
                         "for both")
    out = []
    for k in KINDS:
        a = [r for r in rs if r.get("kind") == k and r.get("solver") == solver]
        b = [r for r in rs if r.get("kind") == k and r.get("solver") == against]
        if not a or not b:
            continue
        fa = min(a, key=lambda r: r["resolution"])
        fb = min(b, key=lambda r: r["resolution"])
        ra, rb = fa["volume_ratio"], fb["volume_ratio"]
        tighter = ("neither" if _within(ra, rb, 0.05) else solver if ra < rb else against)
        out.append({"kind": k, "resolution": fa["resolution"], "volume_ratio": ra,
                    "against_resolution": fb["resolution"], "against_ratio": rb,
                    "time_ms": fa["time_ms"], "against_time_ms": fb["time_ms"],
                    "tighter": tighter})
    return out


def verdicts(summary: Sequence[dict[str, Any]]) -> list[str]:
    """The verdicts of a study, in words computed from its numbers.

    Per problem and resolution held by two or more solvers: which is tighter (a difference
    of the median volume ratios below 5 % is not called one) and which faster; then per
    problem, Codac's finest paving against the package's finest cells
    (:func:`finest_verdicts`).

    Parameters
    ----------
    summary : sequence of dict
        The lines of :func:`summarize_study`; not empty, each with ``kind``, ``solver``,
        ``resolution``, ``volume_ratio`` and ``time_ms``.

    Returns
    -------
    lines : list of str
        One sentence per verdict.

    Raises
    ------
    ValueError
        If ``summary`` is not a non-empty sequence of lines of :func:`summarize_study` with
        those entries (``kind`` and ``solver`` strings, ``volume_ratio`` a number >= 0 or
        inf, ``resolution`` and ``time_ms`` finite numbers).
    """
    rs = _summary(summary, _VERDICT_KEYS)
    by: dict[tuple[str, float], list[dict[str, Any]]] = {}
    for r in rs:
        by.setdefault((r["kind"], r["resolution"]), []).append(r)
    lines = []
    for (k, res), g in sorted(by.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        if len(g) < 2:
            continue
        best = min(g, key=lambda r: r["volume_ratio"])
        close = [r["solver"] for r in g
                 if r["volume_ratio"] <= 1.05 * best["volume_ratio"]]
        tight = best["solver"] if len(close) == 1 else " and ".join(close) + " (within 5 %)"
        fast = sorted(g, key=lambda r: r["time_ms"])
        f = fast[1]["time_ms"] / max(fast[0]["time_ms"], 1e-9)
        by_f = f"{f:.1f}x" if f < 10 else f"{f:.0f}x"
        lines.append(f"({k}) at {res:.0f}: tighter {tight}; fastest {fast[0]['solver']}, "
                     f"{by_f} faster than {fast[1]['solver']}")
    for fv in finest_verdicts(rs):
        word = {"codac": "tighter than", "package": "looser than"}.get(
            fv["tighter"], "as tight as (within 5 %)")
        lines.append(f"({fv['kind']}) finest: codac at {fv['resolution']:.0f} "
                     f"({fv['volume_ratio']:.2f}) is {word} the package's finest cells, "
                     f"{fv['against_resolution']:.0f} mm ({fv['against_ratio']:.2f})")
    return lines


# ---------------------------------------------------------------- plotting

_PROBLEM_COLOURS = {"a": "C0", "b": "C1", "c": "C2", "d": "C3"}
_SOLVER_MARKERS = {"package": "o", "codac": "s", "refined": "^", "locator": "D",
                   "separator": "v"}
_SOLVER_LINES = {"package": "-", "codac": "--", "refined": ":", "locator": "-.",
                 "separator": (0, (1, 1))}


def plot_summary(summary: Sequence[dict[str, Any]]) -> Any:
    """Figure of chapter 5.4: volume against the exact set over the time per solve.

    One line per problem and solver through its resolutions (circles and solid lines: the
    package, diamonds and dash-dotted lines: the locator, squares and dashed lines: Codac,
    downward triangles and densely dotted lines: Codac's separators, triangles and dotted
    lines: the refined solver). A new 7 x 4.2 inch figure; the caller closes it.

    Parameters
    ----------
    summary : sequence of dict
        The lines of :func:`summarize_study`; not empty.

    Returns
    -------
    figure : matplotlib.figure.Figure
        The new figure (log time axis in ms, volume ratio on the y axis).

    Raises
    ------
    ValueError
        If ``summary`` is empty or not a sequence.
    """
    import matplotlib.pyplot as plt

    rs = v.sequence("summary", summary, "rows of summarize_study")
    if not rs:
        raise ValueError("summary must not be empty")
    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rs:
        groups.setdefault((r["kind"], r["solver"]), []).append(r)
    for (k, s), g in sorted(groups.items()):
        g = sorted(g, key=lambda r: -r["resolution"])
        ax.plot([r["time_ms"] for r in g], [r["volume_ratio"] for r in g],
                color=_PROBLEM_COLOURS.get(k, "k"), marker=_SOLVER_MARKERS.get(s, "x"),
                ls=_SOLVER_LINES.get(s, "-."), label=f"({k}) {s}")
    ax.set_xscale("log")
    ax.set_xlabel("median time per solve (ms)")
    ax.set_ylabel("volume / exact volume [–]")
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.legend(ncol=2, loc="upper right")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
