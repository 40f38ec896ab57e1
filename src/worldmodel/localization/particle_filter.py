r"""A Monte Carlo particle filter (MCPF) for self-localization -- the competitor of §4.3.2.

Chapter 4 of the thesis compares the constraint-based localization with a Monte Carlo
particle filter of 100 particles (figures 4.8 and 4.9: a robot walking a circle on the
field). This module is that competitor, written to be a fair one: the sensor model works in
the angles a camera measures, lines are matched against the nearest fitting field line,
every likelihood has a robust floor, resampling is low-variance and only done when needed,
and the filter recovers from kidnapping by Augmented-MCL injection with sensor resetting.

The filter, per frame (:meth:`ParticleFilter.step`)
---------------------------------------------------

1. **Predict** (:meth:`~ParticleFilter.predict`): the odometry increment ``(dx, dy, da)``,
   measured in the robot frame (:func:`worldmodel.core.geometry.relative_motion`), is applied to
   every particle as the composition ``p @ o``:
   ``x' = x + cos(a) dx - sin(a) dy``, ``y' = y + sin(a) dx + cos(a) dy``, ``a' = a + da``,
   with noise added to the increment (:class:`MotionNoise`): a constant uniform part -- the
   2011 HU (Nao Team Humboldt) filter used about +-5 mm and +-0.005 rad per step -- plus a
   Gaussian slip part proportional to the motion (10 % of the distance and of the turn, and
   0.1 mrad of heading per mm walked). Positions are clipped to the carpet.
2. **Update** (:meth:`~ParticleFilter.update`): each percept gives a per-particle likelihood
   ``floor + (1 - floor) exp(-cost / 2)`` (:class:`SensorModel`); the likelihoods of all
   percepts of the frame are multiplied (summed in log space) into the weights.

   * *Landmarks* (posts, pylons): the cost is
     ``(e_bearing / sigma_bearing)^2 + (e_elevation / sigma_elevation)^2`` with the bearing
     error wrapped to (-pi, pi] and the distance error expressed as an angle: the
     difference of the angles under which the landmark's foot point is seen from a camera
     at height ``h``, ``atan2(h, d_measured) - atan2(h, d_expected)`` (a camera measures
     angles; a distance error of 10 % costs much less at 3 m than at 0.5 m). The two posts
     of a goal share a colour: the cost is the minimum (the likelihood the maximum) over
     the landmarks of the percept's colour.
   * *Lines*: the percept's two end points and its midpoint are mapped to world coordinates
     for every particle, and their distances to every field segment are computed
     (particles x 3 points x segments, one compiled loop). Per particle the
     best-fitting segment is picked by the point distances (each scaled by the bearing
     tolerance at the point's range) plus the direction mismatch modulo pi. Its residuals
     are then expressed as angles, as for a landmark: bearing and elevation of each seen
     point against those of its nearest point on the segment; the cost is the mean of the
     three point costs (they are not independent measurements) plus
     ``(e_dir / sigma_direction)^2``.

   The floor makes a false percept cost every particle at most the factor ``1/floor``
   instead of wiping out the particle set.
3. **Resample** (:meth:`~ParticleFilter.resample`): low-variance (systematic) resampling of
   the weights plus a small floor (:class:`Resampling`), done only when the effective sample
   size ``1 / sum(w^2)`` falls below ``ess_threshold * n``.
   *Injection*, after every frame with percepts: the prior-weighted mean per-percept
   likelihood ``w_avg`` (geometric mean over the frame's percepts, so that frames with few
   and many percepts compare) feeds a slow and a fast average (Augmented MCL, Thrun,
   Burgard, Fox: *Probabilistic Robotics*, table 8.3), ``w_slow += alpha_slow (w_avg -
   w_slow)``, ``w_fast += alpha_fast (w_avg - w_fast)``; a fraction
   ``max(mixture, min(max_inject, max(0, 1 - w_fast / w_slow)))`` of the particles is
   replaced by new ones (``mixture`` = 3 % always, as in Mixture MCL). Most are drawn by
   *sensor resetting*: candidate poses consistent with a seen landmark (on the ring of the
   measured distance around a landmark of that colour, heading from the bearing) or,
   without a landmark, uniform candidates, are scored with the full likelihood of the frame
   and distinct ones drawn in proportion to it (successive sampling without replacement),
   then jittered; a share ``uniform_share`` is drawn uniformly over the carpet. New particles
   replace the lightest ones (or part of the resampled set) at a reduced weight ``inject_weight /
   n``. *Guard*: if even the best particle explains the frame with a per-percept likelihood below
   ``guard_likelihood`` (possible only with ``floor`` = 0) or the weights are not finite, the
   weights are reset to uniform and ``guard_inject`` of the particles are re-drawn -- no division by
   zero, no NaN.
4. **Estimate** (:meth:`~ParticleFilter.estimate`): the dominant cluster, found by a
   weighted kernel density (Gaussian kernel of ``bandwidth = (300 mm, 0.4 rad)``) at the
   particles and a mean shift from the densest one; the heading is a weighted circular
   mean. A minority cluster (a mirrored hypothesis, fresh injections) does not pull the
   estimate between the modes, as the plain weighted mean would. With hysteresis: the mode
   tracked from the last estimate (moved by the odometry) is kept unless another is
   ``switch_ratio`` (2) times denser.

Cost per step
-------------
With ``n`` particles, ``L`` field segments (27 on :data:`~worldmodel.core.field.SPL_2010`: 11
lines and the 16 chords of the centre circle), ``k_l`` line and ``k_p`` landmark percepts,
the update is ``O(n (3 L k_l + c k_p))`` (``c`` <= 2 landmarks per colour); prediction and
resampling are ``O(n)``; sensor resetting scores ``max(100, candidate_factor * k)``
candidates for ``k`` injected particles with the same sensor model; the estimate is
``O(n^2 / s)`` (the density at every ``s``-th particle, ``s = max(1, n // 256)``).

The hot paths -- prediction, sensor model and weight update, sensor resetting, resampling,
the estimate -- are numba-compiled kernels (:mod:`worldmodel.localization.particle_kernels`),
compiled with the same options as the constraint locator's (:mod:`worldmodel.core.jit`), so that the
timing comparison of figure 4.8 is between equally optimised programs; :meth:`~ParticleFilter.step`
validates its input once and then works on arrays. The numpy implementations the kernels replaced
are kept (``_loglik_reference``, ``_density_reference``, ``_mean_shift_reference``,
``_estimate_reference``) as the tests' cross-check. Measured on one thread of an Intel Xeon (Rocket
Lake) virtual machine (``OMP_NUM_THREADS=OPENBLAS_NUM_THREADS=1``), as the median over the 300 steps
of a replay (:func:`worldmodel.simulation.harness.replay`) of
:func:`~worldmodel.simulation.simulator.circle_scenario` (world seed 1000, 4.8 percepts a frame;
filter seeds 2000-2004), compile time excluded by a warm-up replay: 0.21 ms per step for n = 100
(90th percentile 0.55 ms; on average per step the update takes 0.08 ms, sensor resetting 0.09 ms,
the estimate 0.05 ms, one line percept 0.017 ms for 100 poses, the rest is numpy's random draws and
Python), 0.65 ms for n = 300 and 3.3 ms for n = 1000. The numpy version of the same filter took 1.65
ms (90th percentile 5.0 ms), 4.3 ms and 13 ms.

Randomness: every draw goes through the :class:`numpy.random.Generator` given to the
constructor (or to :meth:`~ParticleFilter.reset`); the global RNG is never used, so the
same seed gives the same particles.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.localization import particle_kernels as pk
from worldmodel.core.field import MAX_FIELD_SIZE, Field
from worldmodel.core.geometry import MAX_STEP, Pose2D, wrap_angle
from worldmodel.localization.percepts import (
    LandmarkPercept, LinePercept, pack_percepts,
)

__all__ = [
    "MotionNoise", "SensorModel", "Resampling", "ParticleFilter",
    "systematic_resample", "effective_sample_size", "circular_mean",
]

Array = NDArray[np.float64]
TWO_PI = 2.0 * math.pi


# ======================================================================= small helpers




def _fold(a: Array, period: float) -> Array:
    """``a`` minus the nearest multiple of ``period``: in [-period/2, period/2] (fast; for
    differences whose square is all that matters)."""
    return a - period * np.rint(a * (1.0 / period))


def circular_mean(angles: ArrayLike, weights: ArrayLike | None = None) -> float:
    """The weighted circular mean ``atan2(sum w sin a, sum w cos a)`` of ``angles``.

    Raises ``ValueError`` naming the argument at fault if the weights are negative or all 0,
    or the resultant of the angles vanishes (no mean).

    Parameters
    ----------
    angles : array_like, shape (n,)
        The angles, rad, finite.
    weights : array_like, shape (n,), optional
        Their weights, finite and >= 0 (default None: equal weights).

    Returns
    -------
    float
        The mean direction, rad, in [-pi, pi].

    Raises
    ------
    ValueError
        Naming ``angles`` if they are not a finite non-empty 1-d array, or their resultant
        vanishes (no mean); naming ``weights`` if they are not a finite 1-d array of the shape
        of ``angles``, a weight is negative, or all are 0.
    """
    a = v.finite_array("angles", angles, ndim=(1,))
    if a.size == 0:
        raise ValueError("angles must hold at least one angle (no mean of none), got an empty "
                         "array")
    if weights is None:
        w = np.ones_like(a)
    else:
        w = v.finite_array("weights", weights, ndim=(1,))
        if w.shape != a.shape:
            raise ValueError(f"weights must have one weight per angle (shape {a.shape}, as "
                             f"angles), got shape {w.shape}")
    if np.any(w < 0):
        raise ValueError(f"weights must be >= 0, got {v.show(w)}")
    if not np.any(w > 0):
        raise ValueError(f"weights must not all be 0 (no mean without weight), got {v.show(w)}")
    if float(w.max()) > 1e150:                   # huge weights: scale, so the sums do not overflow
        w = w / float(w.max())
    s, c = float(w @ np.sin(a)), float(w @ np.cos(a))
    if math.hypot(s, c) <= 1e-12 * max(float(w.sum()), 1e-300):
        raise ValueError(f"angles have no circular mean (the resultant vanishes), got {v.show(a)}")
    return math.atan2(s, c)


def effective_sample_size(weights: ArrayLike) -> float:
    """``1 / sum(w_i^2)`` of the normalised ``weights`` (n for equal weights, 1 for one).

    Parameters
    ----------
    weights : array_like, shape (n,)
        The weights, finite and >= 0 with a positive sum (need not be normalised).

    Returns
    -------
    float
        The effective sample size, in ``[1, n]``.

    Raises
    ------
    ValueError
        If ``weights`` is not a finite non-empty 1-d array, has a negative entry, or sums
        to 0.
    """
    w = v.finite_array("weights", weights, ndim=(1,))
    if w.size == 0 or np.any(w < 0) or w.sum() <= 0:
        raise ValueError(f"weights must be >= 0 with a positive sum, got {v.show(w)}")
    w = w / w.sum()
    return float(1.0 / (w @ w))


def systematic_resample(weights: ArrayLike, rng: np.random.Generator,
                        n: int | None = None) -> NDArray[np.intp]:
    """Low-variance (systematic) resampling: ``n`` indices drawn with one uniform number.

    The pointers ``(u + i) / n``, ``u ~ U[0, 1)``, ``i = 0..n-1``, are looked up in the
    cumulative normalised weights (*Probabilistic Robotics*, table 4.4). Every index ``j``
    is drawn ``floor(n w_j)`` or ``ceil(n w_j)`` times; with equal weights each particle is
    kept exactly once (the returned indices are ``0..n-1``). ``n`` defaults to
    ``len(weights)``.

    Parameters
    ----------
    weights : array_like, shape (m,)
        The weights, finite and >= 0 with a positive sum (need not be normalised).
    rng : numpy.random.Generator
        The generator of the one uniform number (an ``int`` seed is refused).
    n : int, optional
        Number of indices to draw, in ``[1, MAX_PARTICLES]`` (default None:
        ``len(weights)``).

    Returns
    -------
    numpy.ndarray of numpy.intp, shape (n,)
        The drawn indices into ``weights``, in non-decreasing order.

    Raises
    ------
    ValueError
        If ``weights`` is not a finite non-empty 1-d array with entries >= 0 and a positive
        sum, ``rng`` is not a Generator, or ``n`` is out of range.
    """
    w = v.finite_array("weights", weights, ndim=(1,))
    if w.size == 0 or np.any(w < 0) or not w.sum() > 0:
        raise ValueError(f"weights must be >= 0 with a positive sum, got {v.show(w)}")
    v.generator("rng", rng)
    m = w.size if n is None else v.integer("n", n, minimum=1, maximum=MAX_PARTICLES)
    # cumulative weights scaled to [0, m]; the last one is m exactly, so no pointer falls off
    w = w / w.max()                            # no overflow for tiny (subnormal) weights
    c = np.cumsum(w) * (m / w.sum())
    c[-1] = m
    u = rng.uniform(0.0, 1.0)
    idx = np.searchsorted(c, u + np.arange(m), side="right")
    return np.minimum(idx, w.size - 1)


#: The largest particle count (and resampling size) the filter takes.
MAX_PARTICLES = 1_000_000


# ======================================================================= parameters


@dataclass(frozen=True)
class MotionNoise:
    """Noise added to the odometry increment ``(dx, dy, da)`` of each particle per step.

    The increment of each particle is ``(dx + n_x, dy + n_y, da + n_a)`` in the robot frame:

    * a constant **uniform** part: ``n_x, n_y ~ U[-xy, xy]``, ``n_a ~ U[-angle, angle]`` --
      the defaults, 5 mm and 0.005 rad per step, are those of the 2011 HU filter; they keep
      the cloud alive when the robot stands;
    * a **Gaussian slip** part proportional to the motion: standard deviations
      ``slip_translation * |(dx, dy)|`` for ``n_x`` and ``n_y`` and
      ``slip_rotation * |da| + slip_drift * |(dx, dy)|`` (rad per mm walked) for ``n_a``.
      The defaults (10 %, 10 %, 0.1 mrad/mm) cover a walking robot's odometry, which is off
      by several per cent and drifts in heading when walking straight.

    All parameters are finite and >= 0; all zero gives the exact composition ``p @ o``.

    Parameters
    ----------
    xy : float, optional
        Half-width of the uniform noise of ``n_x`` and ``n_y``, mm per step (default 5).
    angle : float, optional
        Half-width of the uniform noise of ``n_a``, rad per step (default 0.005).
    slip_translation : float, optional
        Standard deviation of ``n_x`` and ``n_y`` as a fraction of the distance walked
        ``|(dx, dy)|`` (default 0.10).
    slip_rotation : float, optional
        Standard deviation of ``n_a`` as a fraction of the turn ``|da|`` (default 0.10).
    slip_drift : float, optional
        Standard deviation of ``n_a`` per mm walked, rad/mm (default 1e-4).

    Raises
    ------
    ValueError
        If a parameter is negative or not finite.
    """

    xy: float = 5.0
    angle: float = 0.005
    slip_translation: float = 0.10
    slip_rotation: float = 0.10
    slip_drift: float = 1.0e-4

    def __post_init__(self) -> None:
        for name in ("xy", "angle", "slip_translation", "slip_rotation", "slip_drift"):
            object.__setattr__(self, name,
                               v.positive_scalar(name, getattr(self, name), allow_zero=True))


@dataclass(frozen=True)
class SensorModel:
    """Gaussian percept likelihoods in the angles a camera measures (module docstring).

    Parameters
    ----------
    camera_height : float, optional
        ``h`` of the distance-as-angle error ``atan2(h, d_measured) - atan2(h, d_expected)``,
        mm, > 0 (460 mm: the Nao's camera above the ground).
    landmark_bearing, landmark_elevation : float, optional
        Standard deviations of a landmark's bearing and of its distance expressed as an
        angle, rad (0.10 and 0.05; 0.05 rad of elevation is about +-130 mm at 1 m, and 2.3 to
        4.5 m for a post seen at 3 m); > 0.
    line_bearing, line_elevation : float, optional
        The same for each of the three points (end points and midpoint) of a seen line, rad
        (0.08 and 0.04: +-105 mm at 1 m, 1.7 to 2.4 m at 2 m); > 0.

        The defaults are 2-3 times the percept noise of the unit tests' simulator (0.03 rad
        bearing, 0.02 rad elevation). Looser models (0.15/0.08/0.12/0.06) localized *worse*
        in the circle walk even with noisier percepts: on the point-symmetric SPL field
        loose line likelihoods leave too many poses plausible and the estimate jumps between
        them. Percept noise close to these sigmas (0.05/0.04) does lose track now and then:
        pass a :class:`SensorModel` with larger sigmas for a noisier simulator.
    line_direction : float, optional
        Standard deviation of the direction mismatch between seen and field line, modulo pi,
        rad, > 0 (0.2).
    floor : float, optional
        Robust floor in [0, 1): each percept's likelihood is ``floor + (1 - floor) g`` with
        the unnormalised Gaussian ``g = exp(-cost/2)`` in (0, 1]; 0.05 means one false percept
        costs a particle at most a factor 20.

    Raises
    ------
    ValueError
        If a standard deviation or ``camera_height`` is not a finite number > 0, or
        ``floor`` is not in [0, 1).
    """

    camera_height: float = 460.0
    landmark_bearing: float = 0.10
    landmark_elevation: float = 0.05
    line_bearing: float = 0.08
    line_elevation: float = 0.04
    line_direction: float = 0.20
    floor: float = 0.05

    def __post_init__(self) -> None:
        for name in ("camera_height", "landmark_bearing", "landmark_elevation",
                     "line_bearing", "line_elevation", "line_direction"):
            object.__setattr__(self, name, v.positive_scalar(name, getattr(self, name)))
        f = v.finite_scalar("floor", self.floor)
        if not 0.0 <= f < 1.0:
            raise ValueError(f"floor must lie in [0, 1), got {f!r}")
        object.__setattr__(self, "floor", f)


@dataclass(frozen=True)
class Resampling:
    """When and how the particles are resampled and re-injected.

    Parameters
    ----------
    ess_threshold : float, optional
        Resample when the effective sample size falls below ``ess_threshold * n``, in [0, 1]
        (0.5).
    weight_floor : float, optional
        Added to the normalised weights before resampling, as a fraction of the uniform
        weight ``1/n``, >= 0 (0.01): every particle keeps a small chance to survive.
    alpha_slow, alpha_fast : float, optional
        Rates of the long- and short-term averages of the per-percept likelihood (Augmented
        MCL, 0 < alpha_slow < alpha_fast <= 1; 0.02 and 0.3: the slow one remembers about 50
        frames, the fast one 3).
    max_inject : float, optional
        Upper bound of the Augmented-MCL fraction injected per frame, in [0, 1] (0.1): a
        short run of
        bad percepts does not replace the cloud by single-frame guesses (with 0.3 the
        estimate was hijacked now and then at moderate percept noise; recovery from
        kidnapping was no faster).
    mixture : float, optional
        Fraction injected by sensor resetting in *every* frame with percepts, in [0, 1]
        (0.03, as in
        Mixture MCL): with 100 particles and the symmetric field, Augmented MCL alone
        cannot leave a wrong but self-consistent mode (the mirrored pose), because its
        likelihood is as high as the slow average that was learnt on it.
    uniform_share : float, optional
        Share of the injected particles drawn uniformly over the carpet, the rest by sensor
        resetting, in [0, 1] (0.2).
    candidate_factor : int, optional
        Sensor resetting scores ``candidate_factor`` candidate poses per injected particle
        (at least 100) and draws distinct ones in proportion to their likelihood; an integer
        in ``[1, MAX_PARTICLES]`` (8).
    jitter : tuple of float, optional
        Standard deviations ``(mm, mm, rad)`` of the Gaussian jitter added to the drawn
        candidates, each >= 0 ((50, 50, 0.05)), so that injections do not form clusters of
        copies.
    inject_weight : float, optional
        Weight of an injected particle relative to the uniform weight ``1/n``, in [0, 1]
        (0.05). New
        particles fit the *current* frame by construction; at full weight a single noisy
        frame let ten of them outweigh a correct cloud (two-lap circle walks with an
        estimate jump > 500 mm: 10 of 30 at weight 1, 6 of 30 at 0.2, 1 of 36 at 0.05).
        A correct injection still takes over within a few frames (each frame it fits
        better multiplies its weight by e^2 to e^5), so recovery from kidnapping was as
        fast.
    guard_likelihood : float, optional
        The all-zero guard fires when the best particle's per-percept likelihood (the
        geometric mean over the percepts of a frame) is below this, in (0, 1) (1e-6).
    guard_inject : float, optional
        Fraction of particles re-drawn when the guard fires, in [0, 1] (0.5).

    Raises
    ------
    ValueError
        If a parameter is not finite or out of its range, or not
        ``0 < alpha_slow < alpha_fast <= 1``.
    """

    ess_threshold: float = 0.5
    weight_floor: float = 0.01
    alpha_slow: float = 0.02
    alpha_fast: float = 0.3
    max_inject: float = 0.1
    mixture: float = 0.03
    uniform_share: float = 0.2
    candidate_factor: int = 8
    jitter: tuple[float, float, float] = (50.0, 50.0, 0.05)
    inject_weight: float = 0.05
    guard_likelihood: float = 1e-6
    guard_inject: float = 0.5

    def __post_init__(self) -> None:
        for name in ("ess_threshold", "max_inject", "mixture", "uniform_share", "guard_inject",
                     "inject_weight"):
            object.__setattr__(self, name, v.in_range(name, getattr(self, name), 0.0, 1.0))
        object.__setattr__(self, "weight_floor",
                           v.positive_scalar("weight_floor", self.weight_floor, allow_zero=True))
        object.__setattr__(self, "alpha_slow", v.in_range("alpha_slow", self.alpha_slow, 0, 1))
        object.__setattr__(self, "alpha_fast", v.in_range("alpha_fast", self.alpha_fast, 0, 1))
        if not 0.0 < self.alpha_slow < self.alpha_fast:
            raise ValueError("alpha_slow and alpha_fast must satisfy 0 < alpha_slow < "
                             f"alpha_fast <= 1, got alpha_slow={self.alpha_slow!r}, "
                             f"alpha_fast={self.alpha_fast!r}")
        object.__setattr__(self, "candidate_factor",
                           v.integer("candidate_factor", self.candidate_factor, minimum=1, maximum=MAX_PARTICLES))
        j = v.finite_array("jitter", self.jitter, ndim=(1,), last=3)
        if np.any(j < 0):
            raise ValueError(f"jitter must be >= 0 (mm, mm, rad), got {v.show(j)}")
        object.__setattr__(self, "jitter", tuple(float(x) for x in j))
        g = v.finite_scalar("guard_likelihood", self.guard_likelihood)
        if not 0.0 < g < 1.0:
            raise ValueError(f"guard_likelihood must lie in (0, 1), got {g!r}")
        object.__setattr__(self, "guard_likelihood", g)


# ======================================================================= numpy references
#
# The numpy implementations of the sensor model and of the estimate, as they were before the
# compiled kernels (worldmodel.localization.particle_kernels) took over. The filter does not call them;
# they are the independent cross-check of the tests (same formulas, vectorised).


def _landmark_cost_reference(poses: Array, q: LandmarkPercept, lm: Array,
                             s: SensorModel) -> Array:
    """Landmark cost per pose (module docstring), ``lm`` the ``(c, 2)`` landmarks of the
    percept's colour: the minimum over them."""
    h = s.camera_height
    dx = lm[None, :, 0] - poses[:, None, 0]
    dy = lm[None, :, 1] - poses[:, None, 1]
    e_b = wrap_angle(q.bearing - (np.arctan2(dy, dx) - poses[:, None, 2]))
    e_d = math.atan2(h, q.distance) - np.arctan2(h, np.hypot(dx, dy))
    cost = (e_b / s.landmark_bearing) ** 2 + (e_d / s.landmark_elevation) ** 2
    return cost.min(axis=1)


def _line_cost_reference(poses: Array, q: LinePercept, segments: Array,
                         s: SensorModel) -> Array:
    """Line cost per pose (module docstring) against the field lines ``segments``
    ``(L, 2, 2)``: one vectorised expression over poses x 3 points x segments."""
    h = s.camera_height
    a = segments[:, 0, :]
    ab = segments[:, 1, :] - segments[:, 0, :]
    l2 = np.einsum("ij,ij->i", ab, ab)
    seg_dir = np.arctan2(ab[:, 1], ab[:, 0])
    cb, sb = math.cos(q.beta), math.sin(q.beta)
    tt = np.array([q.t_min, q.t_max, 0.5 * (q.t_min + q.t_max)])
    # end points and midpoint in robot coordinates (LinePercept.points): (3, 2)
    pts = np.column_stack((q.d * cb + tt * sb, q.d * sb - tt * cb))
    r_seen = np.sqrt(pts[:, 0] ** 2 + pts[:, 1] ** 2)          # (3,)
    c, sn = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    # seen points relative to the robot, rotated into world axes: (m, 3)
    vx = c[:, None] * pts[None, :, 0] - sn[:, None] * pts[None, :, 1]
    vy = sn[:, None] * pts[None, :, 0] + c[:, None] * pts[None, :, 1]
    wx = poses[:, 0, None] + vx
    wy = poses[:, 1, None] + vy
    # 1. the best-fitting segment per particle: nearest points on every segment
    #    (m, 3, L), point distances scaled by the bearing tolerance at the point's range,
    #    plus the direction mismatch modulo pi
    px = wx[..., None] - a[:, 0]
    py = wy[..., None] - a[:, 1]
    t = (px * ab[:, 0] + py * ab[:, 1]) / l2
    np.clip(t, 0.0, 1.0, out=t)
    ex = px - t * ab[:, 0]
    ey = py - t * ab[:, 1]
    scale = 1.0 / (3.0 * (np.maximum(r_seen, h) * s.line_bearing) ** 2)   # (3,)
    sel = np.einsum("mkl,k->ml", ex * ex + ey * ey, scale)
    seen_dir = q.beta - math.pi / 2                            # local line direction
    e_dir = _fold(seen_dir + poses[:, 2, None] - seg_dir[None, :], math.pi)  # (m, L)
    sel += (e_dir / s.line_direction) ** 2
    best = np.argmin(sel, axis=1)                              # (m,)
    rows = np.arange(poses.shape[0])
    # 2. its residuals as angles: bearing and elevation of each seen point against those
    #    of its nearest point on the chosen segment, seen from the particle
    tb = t[rows, :, best]                                      # (m, 3)
    rx = a[best, 0, None] + tb * ab[best, 0, None] - poses[:, 0, None]
    ry = a[best, 1, None] + tb * ab[best, 1, None] - poses[:, 1, None]
    r_q = np.sqrt(rx * rx + ry * ry)
    # atan2(h, r_seen) - atan2(h, r_q) as one arctan (both angles lie in (0, pi/2])
    e_d = np.arctan(h * (r_q - r_seen) / (r_seen * r_q + h * h))
    e_b = np.arctan2(vx * ry - vy * rx, vx * rx + vy * ry)
    point_cost = ((e_d / s.line_elevation) ** 2 + (e_b / s.line_bearing) ** 2).mean(axis=1)
    return point_cost + (e_dir[rows, best] / s.line_direction) ** 2


def _loglik_reference(poses: Array, percepts: Sequence[LinePercept | LandmarkPercept],
                      field: Field, sensor: SensorModel) -> Array:
    """``log p(percepts | pose)`` of ``poses`` ``(m, 3)`` in numpy: the reference of
    :func:`worldmodel.localization.particle_kernels.loglik` (log of ``floor + (1 - floor)
    exp(-cost/2)`` summed over the percepts, by :func:`numpy.logaddexp`)."""
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    segments = field.segments
    out = np.zeros(poses.shape[0])
    f = sensor.floor
    log_f, log_g = (math.log(f) if f > 0 else -math.inf), math.log1p(-f)
    for q in percepts:
        if isinstance(q, LinePercept):
            cost = _line_cost_reference(poses, q, segments, sensor)
        else:
            lm = np.array([[p.x, p.y] for p in field.landmarks_of_colour(q.colour)])
            cost = _landmark_cost_reference(poses, q, lm, sensor)
        # log(floor + (1 - floor) exp(-cost/2)), exact also where exp underflows
        out += np.logaddexp(log_f, log_g - 0.5 * cost)
    return out


def _kernel_reference(centres: Array, p: Array, bandwidth: tuple[float, float]) -> Array:
    """The Gaussian kernel ``(c, n)`` between ``centres`` and particles ``p``."""
    bx, ba = bandwidth
    d2 = ((centres[:, None, 0] - p[None, :, 0]) ** 2
          + (centres[:, None, 1] - p[None, :, 1]) ** 2) / bx ** 2 \
        + (_fold(centres[:, None, 2] - p[None, :, 2], TWO_PI) / ba) ** 2
    return np.exp(-0.5 * d2)


def _density_reference(p: Array, w: Array, centres: Array,
                       bandwidth: tuple[float, float]) -> Array:
    """The weighted kernel density of the particles at ``centres`` in numpy (the reference
    of :func:`worldmodel.localization.particle_kernels.density` / ``self_density``)."""
    out = np.empty(centres.shape[0])
    for i in range(0, centres.shape[0], 512):
        out[i:i + 512] = _kernel_reference(centres[i:i + 512], p, bandwidth) @ w
    return out


def _mean_shift_reference(p: Array, w: Array, start: Array, bandwidth: tuple[float, float],
                          iters: int = 8) -> Array:
    """Mean shift from ``start`` in numpy (the reference of
    :func:`worldmodel.localization.particle_kernels.mean_shift`)."""
    m = np.array(start, dtype=float)
    for _ in range(iters):
        k = _kernel_reference(m[None, :], p, bandwidth)[0] * w
        tot = k.sum()
        if not tot > 1e-300:
            break
        new_xy = (k @ p[:, :2]) / tot
        new_a = math.atan2(float(k @ np.sin(p[:, 2])), float(k @ np.cos(p[:, 2])))
        shift = math.hypot(*(new_xy - m[:2]))
        m[:2], m[2] = new_xy, new_a
        if shift < 1.0:
            break
    return m


def _estimate_reference(p: Array, w: Array, track: Array | None,
                        bandwidth: tuple[float, float], switch_ratio: float
                        ) -> tuple[Array, float]:
    """The estimate (mode, cluster weight) in numpy (the reference of
    :func:`worldmodel.localization.particle_kernels.estimate`)."""
    stride = max(1, p.shape[0] // 256)
    centres = p[::stride]
    best = _mean_shift_reference(
        p, w, centres[int(np.argmax(_density_reference(p, w, centres, bandwidth)))], bandwidth)
    m = best
    if track is not None:
        tracked = _mean_shift_reference(p, w, track, bandwidth)
        d_t, d_b = _density_reference(p, w, np.vstack((tracked, best)), bandwidth)
        if d_t > 0 and d_b <= switch_ratio * d_t:
            m = tracked
    cw = float((_kernel_reference(m[None, :], p, bandwidth)[0] > math.exp(-2.0)) @ w)
    return m, cw


# ======================================================================= the filter

#: the packed percepts of a frame without percepts (never written to)
_NO_PERCEPTS = np.zeros((0, 5))
#: stands in for the tracked mode before there is one (never written to)
_NO_TRACK = np.zeros(3)


def _motion(odometry: Any) -> Pose2D:
    """An odometry increment: a Pose2D whose step is at most ``MAX_STEP`` mm (1 km)."""
    if not isinstance(odometry, Pose2D):
        raise ValueError("odometry must be a Pose2D (the increment in the robot frame, "
                         f"relative_motion(p, q)), got {type(odometry).__name__}")
    if not math.hypot(odometry.x, odometry.y) <= MAX_STEP:
        raise ValueError(f"odometry must be a step of at most MAX_STEP = {MAX_STEP:g} mm, got "
                         f"{odometry!r}")
    return odometry


def _spread(name: str, value: Any) -> Array:
    """``(sigma_x, sigma_y, sigma_alpha)`` of a Gaussian start: each in [0, MAX_SPREAD] (mm,
    mm, rad; far wider than the field, and small enough that no draw overflows)."""
    s = v.finite_array(name, value, ndim=(1,), last=3)
    if np.any(s < 0) or np.any(s > MAX_SPREAD):
        raise ValueError(f"{name} must be >= 0 and <= {MAX_SPREAD:g} (mm, mm, rad), got "
                         f"{v.show(s)}")
    return s


#: The largest standard deviation of :meth:`ParticleFilter.reset`'s Gaussian start.
MAX_SPREAD = 1e12


def _pose(x: float, y: float, alpha: float) -> Pose2D:
    """A :class:`Pose2D` from trusted finite floats without the validating constructor (the
    estimate of every step, :meth:`Pose2D._unchecked`); ``alpha`` in [-pi, pi], -pi is moved
    to pi (the range of Pose2D is (-pi, pi])."""
    return Pose2D._unchecked(x, y, alpha + TWO_PI if alpha <= -math.pi else alpha)


class ParticleFilter:
    """Monte Carlo localization on a :class:`~worldmodel.core.field.Field` (module docstring).

    The particles start uniform over the carpet x [-pi, pi] (:meth:`reset`). The locator
    interface is :meth:`reset` and :meth:`step`. The hot paths run as compiled kernels
    (:mod:`worldmodel.localization.particle_kernels`) on the particle arrays.

    Attributes set by the last frame (for plots and tests): ``cluster_weight`` (weight within
    two kernel widths of the estimate), ``last_injected`` (particles injected),
    ``last_resampled``, ``last_guard`` (the all-zero guard fired).

    Parameters
    ----------
    field : Field
        The field (its carpet is the pose domain, its lines and landmarks the map).
    n_particles : int, optional
        Number of particles, in ``[1, MAX_PARTICLES]`` (100, as the MCPF of the thesis'
        §4.3.2).
    rng : numpy.random.Generator
        The :class:`numpy.random.Generator` of every random draw (required: an ``int`` seed
        is refused, as by every random function of the package -- pass
        ``numpy.random.default_rng(seed)``).
    motion : MotionNoise, optional
        :class:`MotionNoise` (defaults documented there).
    sensor : SensorModel, optional
        :class:`SensorModel` (defaults documented there).
    resampling : Resampling, optional
        :class:`Resampling` (defaults documented there).
    bandwidth : tuple of float, optional
        ``(mm, rad)``: kernel widths of the cluster estimate, each > 0 (300 mm, 0.4 rad).
    switch_ratio : float, optional
        Hysteresis of the estimate (>= 1; 2): another mode must be this much denser than the
        tracked one to take over.
    initial : Pose2D, optional
        A known start pose: the particles start around it, and every plain :meth:`reset`
        does too (default None: uniform over the carpet).
    initial_spread : array_like, shape (3,), optional
        ``(sigma_x, sigma_y, sigma_alpha)`` (mm, mm, rad, each in ``[0, MAX_SPREAD]``) of the
        Gaussian around ``initial`` (default None: (200, 200, 0.2)); needs ``initial``.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range, or ``initial_spread`` is
        given without ``initial``.
    """

    def __init__(self, field: Field, n_particles: int = 100, *,
                 rng: np.random.Generator, motion: MotionNoise | None = None,
                 sensor: SensorModel | None = None, resampling: Resampling | None = None,
                 bandwidth: tuple[float, float] = (300.0, 0.4),
                 switch_ratio: float = 2.0, initial: Pose2D | None = None,
                 initial_spread: ArrayLike | None = None) -> None:
        if initial is not None and not isinstance(initial, Pose2D):
            raise ValueError(f"initial must be a Pose2D or None, got {type(initial).__name__}")
        if initial is None and initial_spread is not None:
            raise ValueError("initial_spread needs an initial pose")
        if initial_spread is not None:
            initial_spread = _spread("initial_spread", initial_spread)
        self._initial = initial
        self._initial_spread = initial_spread
        v.instance("field", field, Field, "a worldmodel.core.field.Field")
        self.field = field
        self.n = v.integer("n_particles", n_particles, minimum=1, maximum=MAX_PARTICLES)
        self._rng = v.generator("rng", rng)
        self.motion = self._param("motion", motion, MotionNoise)
        self.sensor = self._param("sensor", sensor, SensorModel)
        self.resampling = self._param("resampling", resampling, Resampling)
        bw = v.finite_array("bandwidth", bandwidth, ndim=(1,), last=2)
        if np.any(bw <= 0):
            raise ValueError(f"bandwidth must be two positive numbers (mm, rad), got {v.show(bw)}")
        self.bandwidth = (float(bw[0]), float(bw[1]))
        self.switch_ratio = v.finite_scalar("switch_ratio", switch_ratio)
        bw2 = np.array(self.bandwidth) ** 2
        if not (np.all(np.isfinite(bw2)) and np.all(bw2 > 0)):
            raise ValueError(f"bandwidth must be two positive numbers whose squares are finite "
                             f"and non-zero (mm, rad), got {v.show(bw)}")
        if self.switch_ratio < 1.0:
            raise ValueError(f"switch_ratio must be >= 1, got {self.switch_ratio!r}")

        # the map as the kernels read it
        self._segs = pk.segment_table(field.segments)
        self._lms = np.ascontiguousarray(field.landmark_table(), dtype=np.float64)
        self._colours = field.colours
        lo, hi = field.domain
        self._lo = np.ascontiguousarray(lo, dtype=np.float64)
        self._hi = np.ascontiguousarray(hi, dtype=np.float64)
        self._sp_of: SensorModel | None = None
        self._sp = np.empty(pk.N_SPARAMS)
        self._jitter_of: Resampling | None = None
        self._jitter = np.empty(3)
        self.reset()

    @staticmethod
    def _param(name: str, value: Any, cls: type) -> Any:
        if value is None:
            return cls()
        if not isinstance(value, cls):
            raise ValueError(f"{name} must be a {cls.__name__}, got {type(value).__name__}")
        return value

    def _sensor_params(self) -> Array:
        """The sensor model as the kernels' parameter vector (rebuilt if ``sensor`` changed)."""
        s = self.sensor
        if s is not self._sp_of:
            self._sp = pk.sensor_params(s.camera_height, s.landmark_bearing,
                                        s.landmark_elevation, s.line_bearing,
                                        s.line_elevation, s.line_direction, s.floor)
            self._sp_of = s
        return self._sp

    def _jitter_sigmas(self) -> Array:
        r = self.resampling
        if r is not self._jitter_of:
            self._jitter = np.array(r.jitter, dtype=np.float64)
            self._jitter_of = r
        return self._jitter

    # ------------------------------------------------------------------ state

    @property
    def particles(self) -> Array:
        """The particles ``(n, 3)``: x, y (mm), alpha (rad, in (-pi, pi]) -- a copy."""
        return self._p.copy()

    @property
    def weights(self) -> Array:
        """The normalised weights ``(n,)`` (finite, >= 0, summing to 1) -- a copy."""
        return self._w.copy()

    @property
    def n_particles(self) -> int:
        """The number of particles ``n``."""
        return self.n

    @property
    def rng(self) -> np.random.Generator:
        """The :class:`numpy.random.Generator` of every random draw."""
        return self._rng

    @property
    def w_slow(self) -> float | None:
        """Long-term average of the per-percept likelihood (None before the first percept)."""
        return self._w_slow

    @property
    def w_fast(self) -> float | None:
        """Short-term average of the per-percept likelihood (None before the first percept)."""
        return self._w_fast

    @property
    def injection_probability(self) -> float:
        """The fraction injected at the next resampling of a frame with percepts:
        ``max(mixture, min(max_inject, max(0, 1 - w_fast / w_slow)))``."""
        r = self.resampling
        if self._w_slow is None or self._w_fast is None or self._w_slow <= 0:
            return r.mixture
        return max(r.mixture, min(r.max_inject, max(0.0, 1.0 - self._w_fast / self._w_slow)))

    def set_state(self, particles: ArrayLike, weights: ArrayLike | None = None) -> None:
        """Replace the particles and optionally the weights.

        The particles are ``(n, 3)``, any n >= 1; n becomes the filter's particle count.
        Weights must be finite and >= 0; they are normalised. All-zero weights are the
        degenerate case of the guard: they become uniform (never a division by zero).

        Parameters
        ----------
        particles : array_like, shape (n, 3)
            Poses ``(x, y, alpha)`` (mm, mm, rad), finite, ``1 <= n <= MAX_PARTICLES``,
            positions within ``MAX_FIELD_SIZE`` of the field's centre; headings are wrapped
            to (-pi, pi].
        weights : array_like, shape (n,), optional
            The weights, finite and >= 0 (default None: uniform).

        Raises
        ------
        ValueError
            If ``particles`` or ``weights`` are not finite arrays of these shapes, or out
            of range.
        """
        p = v.finite_array("particles", particles, ndim=(2,), last=3)
        if p.shape[0] < 1:
            raise ValueError(f"particles must hold at least one particle, got shape {p.shape}")
        v.integer("particles' count", p.shape[0], minimum=1, maximum=MAX_PARTICLES)
        if np.any(np.abs(p[:, :2]) > MAX_FIELD_SIZE):
            raise ValueError(f"particles must lie within MAX_FIELD_SIZE = {MAX_FIELD_SIZE:g} mm "
                             f"of the field's centre, got {v.show(p)}")
        if weights is None:
            w = np.full(p.shape[0], 1.0 / p.shape[0])
        else:
            w = v.finite_array("weights", weights, shape=(p.shape[0],))
            if np.any(w < 0):
                raise ValueError(f"weights must be >= 0, got {v.show(w)}")
            s = w.sum()
            w = w / s if s > 0 and np.isfinite(s) else np.full(p.shape[0], 1.0 / p.shape[0])
        p = np.array(p, dtype=np.float64, order="C")            # a C-contiguous copy
        p[:, 2] = wrap_angle(p[:, 2])
        self.n = p.shape[0]
        self._p, self._w = p, np.ascontiguousarray(w, dtype=np.float64)
        self._estimate = None
        self._track = None

    def reset(self, rng: np.random.Generator | None = None, pose: Pose2D | None = None,
              spread: ArrayLike | None = None) -> None:
        """Re-initialise: uniform over the carpet x [-pi, pi], or around ``pose`` (default: the
        constructor's ``initial`` pose with ``initial_spread``, if given -- so that a log
        player's plain ``reset()`` starts a tracking run there).

        ``rng`` (a :class:`numpy.random.Generator`; an ``int`` seed is refused) replaces the
        filter's generator (to replay a run); ``spread = (sigma_x, sigma_y, sigma_alpha)``
        (mm, mm, rad, each >= 0; default (200, 200, 0.2)) are the standard deviations of a
        Gaussian around ``pose`` (positions clipped to the carpet). The averages ``w_slow``,
        ``w_fast`` and the tracked estimate are forgotten.

        Parameters
        ----------
        rng : numpy.random.Generator, optional
            The new generator (default None: keep the filter's).
        pose : Pose2D, optional
            The pose to start around (default None: the constructor's ``initial``, else
            uniform).
        spread : array_like, shape (3,), optional
            ``(sigma_x, sigma_y, sigma_alpha)``, mm, mm, rad, each in ``[0, MAX_SPREAD]``;
            only with ``pose``.

        Raises
        ------
        ValueError
            If ``rng`` is not a Generator, ``pose`` is not a Pose2D, ``spread`` is out of
            range or given without a pose.
        """
        if rng is not None:
            self._rng = v.generator("rng", rng)
        if pose is None and spread is None and self._initial is not None:
            pose, spread = self._initial, self._initial_spread       # the constructor's start
        if pose is None:
            if spread is not None:
                raise ValueError("spread needs a pose: reset(pose=Pose2D(...), spread=...), "
                                 f"got spread={v.show(spread)} without a pose")
            p = self._uniform(self.n)
        else:
            if not isinstance(pose, Pose2D):
                raise ValueError(f"pose must be a Pose2D or None, got {type(pose).__name__}")
            s = np.array([200.0, 200.0, 0.2]) if spread is None else _spread("spread", spread)
            p = np.array(pose.as_tuple()) + self._rng.normal(size=(self.n, 3)) * s
            self._clip(p)
        self._p = p
        self._w = np.full(self.n, 1.0 / self.n)
        self._w_slow: float | None = None
        self._w_fast: float | None = None
        self._estimate: Pose2D | None = None
        self._track: Array | None = None
        self.cluster_weight = 0.0
        self.last_guard = False
        self.last_injected = 0
        self.last_resampled = False
        self._pending: Array = _NO_PERCEPTS

    def _uniform(self, m: int) -> Array:
        """``m`` poses uniform over the carpet x [-pi, pi) (as ``rng.uniform(lo, hi)``; the
        headings are wrapped to (-pi, pi] where the particles are stored)."""
        return self._lo + (self._hi - self._lo) * self._rng.random((m, 3))

    def _clip(self, p: Array) -> None:
        np.clip(p[:, 0], self._lo[0], self._hi[0], out=p[:, 0])
        np.clip(p[:, 1], self._lo[1], self._hi[1], out=p[:, 1])
        p[:, 2] = wrap_angle(p[:, 2])

    # ------------------------------------------------------------------ predict

    def predict(self, odometry: Pose2D) -> None:
        """Move every particle by the robot-frame increment ``odometry`` plus noise.

        Parameters
        ----------
        odometry : Pose2D
            The increment ``(dx, dy, da)`` in the robot frame (mm, mm, rad), a step of at
            most ``MAX_STEP`` mm.

        Raises
        ------
        ValueError
            If ``odometry`` is not a Pose2D or its step exceeds ``MAX_STEP``.
        """
        o = _motion(odometry)
        self._predict(o.x, o.y, o.alpha)

    def _predict(self, dx: float, dy: float, da: float) -> None:
        """:meth:`predict` of a validated increment: noise drawn here, composed in
        :func:`~worldmodel.localization.particle_kernels.predict`."""
        m, n, rng = self.motion, self.n, self._rng
        dist = math.hypot(dx, dy)
        uni = rng.random((3, n))                # the constant part: U[-xy, xy], U[-angle, angle]
        gauss = rng.standard_normal((3, n))     # the slip part
        has_track = self._track is not None
        pk.predict(self._p, dx, dy, da, uni, gauss, m.xy, m.angle,
                   m.slip_translation * dist, m.slip_rotation * abs(da) + m.slip_drift * dist,
                   self._lo, self._hi, self._track if has_track else _NO_TRACK, has_track)
        self._estimate = None

    # ------------------------------------------------------------------ likelihoods

    def _pack(self, percepts: Any) -> Array:
        """The percepts of a frame validated and packed for the kernels
        (:func:`~worldmodel.localization.percepts.pack_percepts`; ValueError naming a bad item)."""
        if type(percepts) is list or type(percepts) is tuple:
            return pack_percepts(percepts, self._colours) if percepts else _NO_PERCEPTS
        if isinstance(percepts, (LinePercept, LandmarkPercept)):
            return pack_percepts([percepts], self._colours)
        if isinstance(percepts, (str, bytes)) or not isinstance(percepts, Sequence):
            raise ValueError("percepts must be a sequence of LinePercept/LandmarkPercept, got "
                             f"{type(percepts).__name__}")
        return pack_percepts(list(percepts), self._colours)

    def _loglik(self, poses: Array, packed: Array) -> Array:
        if packed.shape[0] == 0:
            return np.zeros(poses.shape[0])
        return pk.loglik(poses, packed, self._segs, self._lms, self._sensor_params())

    def log_likelihood(self, percepts: Sequence[LinePercept | LandmarkPercept],
                       poses: ArrayLike | Pose2D | None = None) -> Array:
        """``log p(percepts | pose)`` (up to a constant) for ``poses`` ``(m, 3)`` or a Pose2D.

        Defaults to the current particles. Always finite and <= 0 (each percept's likelihood
        lies in ``[floor, 1]``, or (0, 1] for floor = 0).

        Parameters
        ----------
        percepts : sequence of LinePercept or LandmarkPercept
            The frame's percepts (one percept alone is taken as a sequence of one).
        poses : array_like, shape (m, 3) or (3,), or Pose2D, optional
            Poses ``(x, y, alpha)`` (mm, mm, rad), finite (default None: the particles).

        Returns
        -------
        numpy.ndarray, shape (m,)
            The log-likelihood of each pose (0 for every pose without percepts).

        Raises
        ------
        ValueError
            If ``percepts`` holds an item that is not a percept or a colour not on the
            field, ``poses`` is not finite of shape ``(m, 3)`` or ``(3,)``, or the result is
            not finite.
        """
        packed = self._pack(percepts)
        if poses is None:
            arr = self._p
        elif isinstance(poses, Pose2D):
            arr = np.array([poses.as_tuple()])
        else:
            arr = np.ascontiguousarray(
                v.finite_array("poses", poses, ndim=(1, 2), last=3).reshape(-1, 3))
        return v.finite_result(self._loglik(arr, packed), "the log-likelihood", poses=poses)

    # ------------------------------------------------------------------ update

    def update(self, percepts: Sequence[LinePercept | LandmarkPercept]) -> None:
        """Weight the particles by the likelihood of ``percepts`` (no-op without percepts).

        Parameters
        ----------
        percepts : sequence of LinePercept or LandmarkPercept
            The frame's percepts (one percept alone is taken as a sequence of one).

        Raises
        ------
        ValueError
            If ``percepts`` holds an item that is not a percept or a colour not on the field.
        """
        self._update(self._pack(percepts))

    def _update(self, packed: Array) -> None:
        """:meth:`update` of packed percepts
        (:func:`~worldmodel.localization.particle_kernels.update_weights`)."""
        self.last_guard = False
        self._pending = packed
        self._estimate = None
        if packed.shape[0] == 0:
            return
        w_new = np.empty(self.n)
        best, max_logw, w_avg = pk.update_weights(self._p, self._w, packed, self._segs,
                                                  self._lms, self._sensor_params(), w_new)
        if not (math.isfinite(best) and math.isfinite(max_logw)) \
                or best < math.log(self.resampling.guard_likelihood):
            self._guard(packed)
            return
        # Augmented MCL: the prior-weighted mean of the per-percept (geometric mean) likelihood
        self._w = w_new
        r = self.resampling
        if self._w_slow is None or self._w_fast is None:
            self._w_slow = self._w_fast = w_avg
        else:
            self._w_slow += r.alpha_slow * (w_avg - self._w_slow)
            self._w_fast += r.alpha_fast * (w_avg - self._w_fast)

    def _guard(self, packed: Array) -> None:
        """Every weight (near) zero: uniform weights and re-drawn particles, no division."""
        self.last_guard = True
        k = int(round(self.resampling.guard_inject * self.n))
        if k > 0:
            idx = self._rng.choice(self.n, size=k, replace=False)
            self._p[idx] = self._inject(k, packed)
        self._w = np.full(self.n, 1.0 / self.n)
        self._estimate = None

    # ------------------------------------------------------------------ injection

    def _inject(self, k: int, packed: Array) -> Array:
        """``k`` new particles: a share uniform, the rest by sensor resetting
        (:func:`~worldmodel.localization.particle_kernels.sensor_reset`)."""
        r, rng = self.resampling, self._rng
        n_uni = int(rng.binomial(k, r.uniform_share)) if packed.shape[0] else k
        n_sr = k - n_uni
        if n_sr == 0:
            return self._uniform(k)
        m = max(100, r.candidate_factor * n_sr)
        # candidates consistent with a seen landmark (or uniform without one), scored with
        # the full likelihood of the frame; distinct ones drawn in proportion to it (plus a
        # floor so that there are always enough), then jittered: no clusters of copies
        new = pk.sensor_reset(packed, self._segs, self._lms, self._sensor_params(),
                              rng.random((7, m)), rng.standard_normal(2 * m + 3 * n_sr), n_sr,
                              self._jitter_sigmas(), self._lo, self._hi)
        return new if n_uni == 0 else np.vstack((self._uniform(n_uni), new))

    # ------------------------------------------------------------------ resample

    def resample(self, force: bool = False) -> bool:
        """Inject (Augmented/Mixture MCL) and resample systematically if the ESS is low.

        ``k ~ Binomial(n, injection_probability)`` particles are injected after a frame with
        percepts. If the effective sample size is below ``ess_threshold * n`` (or ``force``),
        ``n - k`` particles are drawn by systematic resampling, the ``k`` new ones are added
        and all weights become ``1/n``. Otherwise the ``k`` lightest particles are replaced
        by the new ones at weight ``1/n`` each and the weights renormalised -- resampling
        only when needed keeps the diversity of 100 particles. Returns whether it resampled.

        Parameters
        ----------
        force : bool, optional
            Resample whatever the ESS (default False).

        Returns
        -------
        bool
            Whether it resampled (also stored as ``last_resampled``).

        Raises
        ------
        ValueError
            If ``force`` is not a bool.
        """
        force = v.flag("force", force)
        r, n, pending = self.resampling, self.n, self._pending
        p_inj = self.injection_probability if pending.shape[0] else 0.0
        k = int(self._rng.binomial(n, p_inj)) if p_inj > 0 else 0
        w = self._w
        ess = 1.0 / float(w @ w)
        self.last_injected = k
        self.last_resampled = bool(force or ess < r.ess_threshold * n)
        self._estimate = None
        if self.last_resampled:
            keep = n - k
            if keep > 0:
                idx = pk.systematic_indices(w + r.weight_floor / n,
                                            self._rng.uniform(0.0, 1.0), keep)
                kept = self._p[idx]
                self._p = kept if k == 0 else np.vstack((kept, self._inject(k, pending)))
            else:
                self._p = np.ascontiguousarray(self._inject(k, pending))
            self._w = np.full(n, 1.0 / n)
            if k > 0:
                self._w[keep:] = r.inject_weight / n
                self._w /= self._w.sum()
        elif k > 0:                               # the k lightest particles are replaced
            pk.replace_lightest(self._p, self._w, self._inject(k, pending), r.inject_weight / n)
        self._pending = _NO_PERCEPTS
        return self.last_resampled

    # ------------------------------------------------------------------ estimate

    def estimate(self) -> Pose2D:
        """The pose of the dominant cluster (kernel density maximum + mean shift).

        The kernel density of the weighted particles is evaluated at every particle and a
        mean shift is run from the densest one. With hysteresis: the mode tracked from the
        previous estimate (moved by the odometry) is kept unless the densest mode is
        ``switch_ratio`` times denser, so a few fresh injections do not make the estimate
        jump. ``cluster_weight`` is the weight within two kernel widths of the result.
        (Compiled: :func:`~worldmodel.localization.particle_kernels.estimate`.)

        Returns
        -------
        Pose2D
            The estimate ``(x, y, alpha)`` (mm, mm, rad); cached until the particles change.
        """
        if self._estimate is not None:
            return self._estimate
        stride = max(1, self.n // 256)            # O(n^2) -> O(256 n) for large sets
        has_track = self._track is not None
        mode = np.empty(3)
        bx, ba = self.bandwidth
        self.cluster_weight = float(pk.estimate(
            self._p, self._w, stride, self._track if has_track else _NO_TRACK, has_track,
            bx, ba, self.switch_ratio, mode))
        self._track = mode
        self._estimate = _pose(float(mode[0]), float(mode[1]), float(mode[2]))
        return self._estimate

    # ------------------------------------------------------------------ locator interface

    def step(self, odometry: Pose2D,
             percepts: Sequence[LinePercept | LandmarkPercept] = ()) -> Pose2D:
        """One frame: :meth:`predict`, :meth:`update`, :meth:`resample`, :meth:`estimate`.

        (Inputs validated once, then the array paths.)

        Parameters
        ----------
        odometry : Pose2D
            The increment since the last frame in the robot frame (mm, mm, rad), a step of
            at most ``MAX_STEP`` mm.
        percepts : sequence of LinePercept or LandmarkPercept, optional
            The frame's percepts (default: none).

        Returns
        -------
        Pose2D
            The estimate after the frame (:meth:`estimate`).

        Raises
        ------
        ValueError
            If ``odometry`` is not a Pose2D of a step of at most ``MAX_STEP``, or
            ``percepts`` holds an item that is not a percept or a colour not on the field.
        """
        o = _motion(odometry)
        packed = self._pack(percepts)
        self._predict(o.x, o.y, o.alpha)
        self._update(packed)
        self.resample()
        return self.estimate()
