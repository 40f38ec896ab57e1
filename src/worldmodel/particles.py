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
   measured in the robot frame (:func:`worldmodel.geometry.relative_motion`), is applied to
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
     error wrapped to [-pi, pi) and the distance error expressed as an angle: the
     difference of the angles under which the landmark's foot point is seen from a camera
     at height ``h``, ``atan2(h, d_measured) - atan2(h, d_expected)`` (a camera measures
     angles; a distance error of 10 % costs much less at 3 m than at 0.5 m). The two posts
     of a goal share a colour: the cost is the minimum (the likelihood the maximum) over
     the landmarks of the percept's colour.
   * *Lines*: the percept's two end points and its midpoint are mapped to world coordinates
     for every particle, and their distances to every field segment are computed
     (particles x 3 points x segments, one vectorised expression). Per particle the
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
   and distinct ones drawn in proportion to it, then jittered; a share ``uniform_share`` is
   drawn uniformly over the carpet. New particles replace the lightest ones (or part of
   the resampled set) at a reduced weight ``inject_weight / n``.
   *Guard*: if even the best particle explains the frame with a per-percept likelihood
   below ``guard_likelihood`` (possible only with ``floor`` = 0) or the weights are not
   finite, the weights are reset to uniform and ``guard_inject`` of the particles are
   re-drawn -- no division by zero, no NaN.
4. **Estimate** (:meth:`~ParticleFilter.estimate`): the dominant cluster, found by a
   weighted kernel density (Gaussian kernel of ``bandwidth = (300 mm, 0.4 rad)``) at the
   particles and a mean shift from the densest one; the heading is a weighted circular
   mean. A minority cluster (a mirrored hypothesis, fresh injections) does not pull the
   estimate between the modes, as the plain weighted mean would. With hysteresis: the mode
   tracked from the last estimate (moved by the odometry) is kept unless another is
   ``switch_ratio`` (2) times denser.

Cost per step
-------------
With ``n`` particles, ``L`` field segments (25 on :data:`~worldmodel.field.SPL_2010`), ``k_l``
line and ``k_p`` landmark percepts, the update is ``O(n (3 L k_l + c k_p))`` (``c`` <= 2
landmarks per colour), each percept one vectorised numpy expression over particles x field
segments (about 0.25 ms for a line percept, n = 100); prediction is ``O(n)``, resampling
``O(n log n)``; sensor resetting scores ``max(100, candidate_factor * k)`` candidates for
``k`` injected particles; the estimate is ``O(n min(n, 256))`` (the density at up to 256
particles). Measured on one core in the circle walk of the tests (about 3.5 percepts a
frame): 3.0 ms per step for n = 100 (update 1.1, injection 1.4, estimate 0.45 ms),
8.3 ms for n = 300 and 19 ms for n = 1000.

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

from . import _validate as v
from .field import Field
from .geometry import Pose2D
from .percepts import LandmarkPercept, LinePercept

__all__ = [
    "MotionNoise", "SensorModel", "Resampling", "ParticleFilter",
    "systematic_resample", "effective_sample_size", "circular_mean", "wrap_angle",
]

Array = NDArray[np.float64]
TWO_PI = 2.0 * math.pi


# ======================================================================= small helpers


def wrap_angle(a: ArrayLike) -> Array:
    """Angles mapped to [-pi, pi) (vectorised, no validation: internal hot path)."""
    out = (np.asarray(a, dtype=float) + math.pi) % TWO_PI - math.pi
    # the modulo can round up to 2 pi for tiny negative arguments: keep the half-open range
    return np.where(out >= math.pi, out - TWO_PI, out)


def _fold(a: Array, period: float) -> Array:
    """``a`` minus the nearest multiple of ``period``: in [-period/2, period/2] (fast; for
    differences whose square is all that matters)."""
    return a - period * np.rint(a * (1.0 / period))


def circular_mean(angles: ArrayLike, weights: ArrayLike | None = None) -> float:
    """The weighted circular mean ``atan2(sum w sin a, sum w cos a)`` of ``angles``.

    Raises ``ValueError`` if the weights are negative or the resultant vanishes (no mean).
    """
    a = v.finite_array("angles", angles, ndim=(1,))
    w = np.ones_like(a) if weights is None else v.finite_array("weights", weights, ndim=(1,))
    if w.shape != a.shape:
        raise ValueError(f"weights must have the shape of angles {a.shape}, got {w.shape}")
    if np.any(w < 0):
        raise ValueError(f"weights must be >= 0, got {v._show(w)}")
    s, c = float(w @ np.sin(a)), float(w @ np.cos(a))
    if math.hypot(s, c) <= 1e-12 * max(float(w.sum()), 1e-300):
        raise ValueError(f"angles have no circular mean (the resultant vanishes), got {v._show(a)}")
    return math.atan2(s, c)


def effective_sample_size(weights: ArrayLike) -> float:
    """``1 / sum(w_i^2)`` of the normalised ``weights`` (n for equal weights, 1 for one)."""
    w = v.finite_array("weights", weights, ndim=(1,))
    if w.size == 0 or np.any(w < 0) or w.sum() <= 0:
        raise ValueError(f"weights must be >= 0 with a positive sum, got {v._show(w)}")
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
    """
    w = v.finite_array("weights", weights, ndim=(1,))
    if w.size == 0 or np.any(w < 0) or not w.sum() > 0:
        raise ValueError(f"weights must be >= 0 with a positive sum, got {v._show(w)}")
    _check_rng(rng)
    m = w.size if n is None else _count("n", n, 1)
    # cumulative weights scaled to [0, m]; the last one is m exactly, so no pointer falls off
    w = w / w.max()                            # no overflow for tiny (subnormal) weights
    c = np.cumsum(w) * (m / w.sum())
    c[-1] = m
    u = rng.uniform(0.0, 1.0)
    idx = np.searchsorted(c, u + np.arange(m), side="right")
    return np.minimum(idx, w.size - 1)


def _check_rng(rng: Any) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise ValueError("rng must be a numpy.random.Generator (e.g. "
                         f"numpy.random.default_rng(seed)), got {type(rng).__name__}")
    return rng


def _as_rng(rng: Any) -> np.random.Generator:
    """A Generator, or an ``int`` seed turned into ``numpy.random.default_rng(seed)``."""
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool):
        if rng < 0:
            raise ValueError(f"rng must be a Generator or a seed >= 0, got {int(rng)!r}")
        return np.random.default_rng(int(rng))
    return _check_rng(rng)


def _count(name: str, value: Any, lo: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer >= {lo}, got {v._show(value)}")
    if value < lo:
        raise ValueError(f"{name} must be an integer >= {lo}, got {int(value)!r}")
    return int(value)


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

    Attributes
    ----------
    camera_height
        ``h`` of the distance-as-angle error ``atan2(h, d_measured) - atan2(h, d_expected)``,
        mm (460 mm: the Nao's camera above the ground).
    landmark_bearing, landmark_elevation
        Standard deviations of a landmark's bearing and of its distance expressed as an
        angle, rad (0.10 and 0.05; 0.05 rad of elevation is about +-130 mm at 1 m, and 2.3 to
        4.5 m for a post seen at 3 m).
    line_bearing, line_elevation
        The same for each of the three points (end points and midpoint) of a seen line, rad
        (0.08 and 0.04: +-105 mm at 1 m, 1.7 to 2.4 m at 2 m).

        The defaults are 2-3 times the percept noise of the unit tests' simulator (0.03 rad
        bearing, 0.02 rad elevation). Looser models (0.15/0.08/0.12/0.06) localized *worse*
        in the circle walk even with noisier percepts: on the point-symmetric SPL field
        loose line likelihoods leave too many poses plausible and the estimate jumps between
        them. Percept noise close to these sigmas (0.05/0.04) does lose track now and then:
        pass a :class:`SensorModel` with larger sigmas for a noisier simulator.
    line_direction
        Standard deviation of the direction mismatch between seen and field line, modulo pi,
        rad (0.2).
    floor
        Robust floor in [0, 1): each percept's likelihood is ``floor + (1 - floor) g`` with
        the unnormalised Gaussian ``g = exp(-cost/2)`` in (0, 1]; 0.05 means one false percept
        costs a particle at most a factor 20.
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

    Attributes
    ----------
    ess_threshold
        Resample when the effective sample size falls below ``ess_threshold * n`` (0.5).
    weight_floor
        Added to the normalised weights before resampling, as a fraction of the uniform
        weight ``1/n`` (0.01): every particle keeps a small chance to survive.
    alpha_slow, alpha_fast
        Rates of the long- and short-term averages of the per-percept likelihood (Augmented
        MCL, 0 < alpha_slow < alpha_fast <= 1; 0.02 and 0.3: the slow one remembers about 50
        frames, the fast one 3).
    max_inject
        Upper bound of the Augmented-MCL fraction injected per frame (0.1): a short run of
        bad percepts does not replace the cloud by single-frame guesses (with 0.3 the
        estimate was hijacked now and then at moderate percept noise; recovery from
        kidnapping was no faster).
    mixture
        Fraction injected by sensor resetting in *every* frame with percepts (0.03, as in
        Mixture MCL): with 100 particles and the symmetric field, Augmented MCL alone
        cannot leave a wrong but self-consistent mode (the mirrored pose), because its
        likelihood is as high as the slow average that was learnt on it.
    uniform_share
        Share of the injected particles drawn uniformly over the carpet, the rest by sensor
        resetting (0.2).
    candidate_factor
        Sensor resetting scores ``candidate_factor`` candidate poses per injected particle
        (at least 100) and draws distinct ones in proportion to their likelihood (8).
    jitter
        Standard deviations ``(mm, mm, rad)`` of the Gaussian jitter added to the drawn
        candidates ((50, 50, 0.05)), so that injections do not form clusters of copies.
    inject_weight
        Weight of an injected particle relative to the uniform weight ``1/n`` (0.05). New
        particles fit the *current* frame by construction; at full weight a single noisy
        frame let ten of them outweigh a correct cloud (two-lap circle walks with an
        estimate jump > 500 mm: 10 of 30 at weight 1, 6 of 30 at 0.2, 1 of 36 at 0.05).
        A correct injection still takes over within a few frames (each frame it fits
        better multiplies its weight by e^2 to e^5), so recovery from kidnapping was as
        fast.
    guard_likelihood
        The all-zero guard fires when the best particle's per-percept likelihood (the
        geometric mean over the percepts of a frame) is below this (1e-6).
    guard_inject
        Fraction of particles re-drawn when the guard fires (0.5).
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
                           _count("candidate_factor", self.candidate_factor, 1))
        j = v.finite_array("jitter", self.jitter, ndim=(1,), last=3)
        if np.any(j < 0):
            raise ValueError(f"jitter must be >= 0 (mm, mm, rad), got {v._show(j)}")
        object.__setattr__(self, "jitter", tuple(float(x) for x in j))
        g = v.finite_scalar("guard_likelihood", self.guard_likelihood)
        if not 0.0 < g < 1.0:
            raise ValueError(f"guard_likelihood must lie in (0, 1), got {g!r}")
        object.__setattr__(self, "guard_likelihood", g)


# ======================================================================= the filter


class ParticleFilter:
    """Monte Carlo localization on a :class:`~worldmodel.field.Field` (module docstring).

    Parameters
    ----------
    field
        The field (its carpet is the pose domain, its lines and landmarks the map).
    n_particles
        Number of particles (100, as the MCPF of the thesis' §4.3.2).
    rng
        The :class:`numpy.random.Generator` of every random draw (or an ``int`` seed).
    motion, sensor, resampling
        :class:`MotionNoise`, :class:`SensorModel`, :class:`Resampling` (defaults documented
        there).
    bandwidth
        ``(mm, rad)``: kernel widths of the cluster estimate (300 mm, 0.4 rad).
    switch_ratio
        Hysteresis of the estimate (>= 1; 2): another mode must be this much denser than the
        tracked one to take over.

    The particles start uniform over the carpet x [-pi, pi] (:meth:`reset`). The locator
    interface is :meth:`reset` and :meth:`step`.

    Attributes set by the last frame (for plots and tests): ``cluster_weight`` (weight within
    two kernel widths of the estimate), ``last_injected`` (particles injected),
    ``last_resampled``, ``last_guard`` (the all-zero guard fired).
    """

    def __init__(self, field: Field, n_particles: int = 100, *,
                 rng: np.random.Generator | int, motion: MotionNoise | None = None,
                 sensor: SensorModel | None = None, resampling: Resampling | None = None,
                 bandwidth: tuple[float, float] = (300.0, 0.4),
                 switch_ratio: float = 2.0, initial: Pose2D | None = None,
                 initial_spread: ArrayLike | None = None) -> None:
        if initial is not None and not isinstance(initial, Pose2D):
            raise ValueError(f"initial must be a Pose2D or None, got {type(initial).__name__}")
        if initial is None and initial_spread is not None:
            raise ValueError("initial_spread needs an initial pose")
        self._initial = initial
        self._initial_spread = initial_spread
        if not isinstance(field, Field):
            raise ValueError(f"field must be a worldmodel.field.Field, got {type(field).__name__}")
        self.field = field
        self.n = _count("n_particles", n_particles, 1)
        self._rng = _as_rng(rng)
        self.motion = self._param("motion", motion, MotionNoise)
        self.sensor = self._param("sensor", sensor, SensorModel)
        self.resampling = self._param("resampling", resampling, Resampling)
        bw = v.finite_array("bandwidth", bandwidth, ndim=(1,), last=2)
        if np.any(bw <= 0):
            raise ValueError(f"bandwidth must be two positive numbers (mm, rad), got {v._show(bw)}")
        self.bandwidth = (float(bw[0]), float(bw[1]))
        self.switch_ratio = v.finite_scalar("switch_ratio", switch_ratio)
        if self.switch_ratio < 1.0:
            raise ValueError(f"switch_ratio must be >= 1, got {self.switch_ratio!r}")

        segs = field.segments
        self._seg_a = segs[:, 0, :]
        self._seg_ab = segs[:, 1, :] - segs[:, 0, :]
        self._seg_len2 = np.einsum("ij,ij->i", self._seg_ab, self._seg_ab)
        self._seg_dir = np.arctan2(self._seg_ab[:, 1], self._seg_ab[:, 0])
        self._lo, self._hi = field.domain
        self._colour_xy: dict[str, Array] = {}
        self.reset()

    @staticmethod
    def _param(name: str, value: Any, cls: type) -> Any:
        if value is None:
            return cls()
        if not isinstance(value, cls):
            raise ValueError(f"{name} must be a {cls.__name__}, got {type(value).__name__}")
        return value

    # ------------------------------------------------------------------ state

    @property
    def particles(self) -> Array:
        """The particles ``(n, 3)``: x, y (mm), alpha (rad, in [-pi, pi)) -- a copy."""
        return self._p.copy()

    @property
    def weights(self) -> Array:
        """The normalised weights ``(n,)`` (finite, >= 0, summing to 1) -- a copy."""
        return self._w.copy()

    @property
    def n_particles(self) -> int:
        return self.n

    @property
    def rng(self) -> np.random.Generator:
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
        """Replace the particles (``(n, 3)``, any n >= 1; n becomes the filter's particle
        count) and optionally the weights.

        Weights must be finite and >= 0; they are normalised. All-zero weights are the
        degenerate case of the guard: they become uniform (never a division by zero).
        """
        p = v.finite_array("particles", particles, ndim=(2,), last=3)
        if p.shape[0] < 1:
            raise ValueError(f"particles must hold at least one particle, got shape {p.shape}")
        if weights is None:
            w = np.full(p.shape[0], 1.0 / p.shape[0])
        else:
            w = v.finite_array("weights", weights, ndim=(1,))
            if w.shape != (p.shape[0],):
                raise ValueError(f"weights must have shape ({p.shape[0]},), got {w.shape}")
            if np.any(w < 0):
                raise ValueError(f"weights must be >= 0, got {v._show(w)}")
            s = w.sum()
            w = w / s if s > 0 and np.isfinite(s) else np.full(p.shape[0], 1.0 / p.shape[0])
        p = p.copy()
        p[:, 2] = wrap_angle(p[:, 2])
        self.n = p.shape[0]
        self._p, self._w = p, w
        self._estimate = None
        self._track = None

    def reset(self, rng: np.random.Generator | int | None = None, pose: Pose2D | None = None,
              spread: ArrayLike | None = None) -> None:
        """Re-initialise: uniform over the carpet x [-pi, pi], or around ``pose`` (default: the
        constructor's ``initial`` pose with ``initial_spread``, if given -- so that a log
        player's plain ``reset()`` starts a tracking run there).

        ``rng`` (a Generator or an ``int`` seed) replaces the filter's generator (to replay a
        run); ``spread = (sigma_x, sigma_y, sigma_alpha)`` (mm, mm, rad, each >= 0; default
        (200, 200, 0.2)) are the standard deviations of a Gaussian around ``pose`` (positions
        clipped to the carpet). The averages ``w_slow``, ``w_fast`` and the tracked estimate
        are forgotten.
        """
        if rng is not None:
            self._rng = _as_rng(rng)
        if pose is None and spread is None and self._initial is not None:
            pose, spread = self._initial, self._initial_spread       # the constructor's start
        if pose is None:
            if spread is not None:
                raise ValueError("spread needs a pose: reset(pose=Pose2D(...), spread=...), "
                                 f"got spread={v._show(spread)} without a pose")
            p = self._uniform(self.n)
        else:
            if not isinstance(pose, Pose2D):
                raise ValueError(f"pose must be a Pose2D or None, got {type(pose).__name__}")
            s = np.array([200.0, 200.0, 0.2]) if spread is None else \
                v.finite_array("spread", spread, ndim=(1,), last=3)
            if np.any(s < 0):
                raise ValueError(f"spread must be >= 0 (mm, mm, rad), got {v._show(s)}")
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
        self._pending: list[LinePercept | LandmarkPercept] = []

    def _uniform(self, m: int) -> Array:
        return self._rng.uniform(self._lo, self._hi, size=(m, 3))

    def _clip(self, p: Array) -> None:
        np.clip(p[:, 0], self._lo[0], self._hi[0], out=p[:, 0])
        np.clip(p[:, 1], self._lo[1], self._hi[1], out=p[:, 1])
        p[:, 2] = wrap_angle(p[:, 2])

    # ------------------------------------------------------------------ predict

    def predict(self, odometry: Pose2D) -> None:
        """Move every particle by the robot-frame increment ``odometry`` plus noise."""
        if not isinstance(odometry, Pose2D):
            raise ValueError("odometry must be a Pose2D (the increment in the robot frame, "
                             f"relative_motion(p, q)), got {type(odometry).__name__}")
        m, n, rng = self.motion, self.n, self._rng
        dx, dy, da = odometry.x, odometry.y, odometry.alpha
        dist = math.hypot(dx, dy)
        ux = np.full(n, dx)
        uy = np.full(n, dy)
        ua = np.full(n, da)
        if m.xy > 0:
            ux += rng.uniform(-m.xy, m.xy, n)
            uy += rng.uniform(-m.xy, m.xy, n)
        if m.angle > 0:
            ua += rng.uniform(-m.angle, m.angle, n)
        st = m.slip_translation * dist
        sa = m.slip_rotation * abs(da) + m.slip_drift * dist
        if st > 0:
            ux += rng.normal(0.0, st, n)
            uy += rng.normal(0.0, st, n)
        if sa > 0:
            ua += rng.normal(0.0, sa, n)
        p = self._p
        c, s = np.cos(p[:, 2]), np.sin(p[:, 2])
        p[:, 0] += c * ux - s * uy
        p[:, 1] += s * ux + c * uy
        p[:, 2] += ua
        self._clip(p)
        if self._track is not None:                 # the tracked mode moves with the robot
            t = self._track
            ct, st_ = math.cos(t[2]), math.sin(t[2])
            t[0] += ct * dx - st_ * dy
            t[1] += st_ * dx + ct * dy
            t[2] = float(wrap_angle(t[2] + da))
        self._estimate = None

    # ------------------------------------------------------------------ likelihoods

    @staticmethod
    def _check_percepts(percepts: Any) -> list[LinePercept | LandmarkPercept]:
        if isinstance(percepts, (LinePercept, LandmarkPercept)):
            return [percepts]
        if isinstance(percepts, (str, bytes)) or not isinstance(percepts, Sequence):
            raise ValueError("percepts must be a sequence of LinePercept/LandmarkPercept, got "
                             f"{type(percepts).__name__}")
        out = list(percepts)
        for i, q in enumerate(out):
            if not isinstance(q, (LinePercept, LandmarkPercept)):
                raise ValueError(f"percepts[{i}] must be a LinePercept or LandmarkPercept, got "
                                 f"{type(q).__name__}")
        return out

    def _landmarks_xy(self, colour: str) -> Array:
        if colour not in self._colour_xy:
            lms = self.field.landmarks_of_colour(colour)   # ValueError naming the colour
            self._colour_xy[colour] = np.array([[lm.x, lm.y] for lm in lms])
        return self._colour_xy[colour]

    def _landmark_cost(self, poses: Array, q: LandmarkPercept) -> Array:
        s, h = self.sensor, self.sensor.camera_height
        lm = self._landmarks_xy(q.colour)                          # (c, 2)
        dx = lm[None, :, 0] - poses[:, None, 0]
        dy = lm[None, :, 1] - poses[:, None, 1]
        e_b = wrap_angle(q.bearing - (np.arctan2(dy, dx) - poses[:, None, 2]))
        e_d = math.atan2(h, q.distance) - np.arctan2(h, np.hypot(dx, dy))
        cost = (e_b / s.landmark_bearing) ** 2 + (e_d / s.landmark_elevation) ** 2
        return cost.min(axis=1)

    def _line_cost(self, poses: Array, q: LinePercept) -> Array:
        s, h = self.sensor, self.sensor.camera_height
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
        a, ab, l2 = self._seg_a, self._seg_ab, self._seg_len2
        px = wx[..., None] - a[:, 0]
        py = wy[..., None] - a[:, 1]
        t = (px * ab[:, 0] + py * ab[:, 1]) / l2
        np.clip(t, 0.0, 1.0, out=t)
        ex = px - t * ab[:, 0]
        ey = py - t * ab[:, 1]
        scale = 1.0 / (3.0 * (np.maximum(r_seen, h) * s.line_bearing) ** 2)   # (3,)
        sel = np.einsum("mkl,k->ml", ex * ex + ey * ey, scale)
        seen_dir = q.beta - math.pi / 2                            # local line direction
        e_dir = _fold(seen_dir + poses[:, 2, None] - self._seg_dir[None, :], math.pi)  # (m, L)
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

    def _loglik(self, poses: Array, percepts: list[LinePercept | LandmarkPercept]) -> Array:
        out = np.zeros(poses.shape[0])
        f = self.sensor.floor
        log_f, log_g = (math.log(f) if f > 0 else -math.inf), math.log1p(-f)
        for q in percepts:
            cost = self._line_cost(poses, q) if isinstance(q, LinePercept) \
                else self._landmark_cost(poses, q)
            # log(floor + (1 - floor) exp(-cost/2)), exact also where exp underflows
            out += np.logaddexp(log_f, log_g - 0.5 * cost)
        return out

    def log_likelihood(self, percepts: Sequence[LinePercept | LandmarkPercept],
                       poses: ArrayLike | Pose2D | None = None) -> Array:
        """``log p(percepts | pose)`` (up to a constant) for ``poses`` ``(m, 3)`` or a Pose2D.

        Defaults to the current particles. Always finite and <= 0 (each percept's likelihood
        lies in ``[floor, 1]``, or (0, 1] for floor = 0).
        """
        qs = self._check_percepts(percepts)
        if poses is None:
            arr = self._p
        elif isinstance(poses, Pose2D):
            arr = np.array([poses.as_tuple()])
        else:
            arr = v.finite_array("poses", poses, ndim=(1, 2), last=3).reshape(-1, 3)
        return self._loglik(arr, qs)

    # ------------------------------------------------------------------ update

    def update(self, percepts: Sequence[LinePercept | LandmarkPercept]) -> None:
        """Weight the particles by the likelihood of ``percepts`` (no-op without percepts)."""
        qs = self._check_percepts(percepts)
        self.last_guard = False
        self._pending = qs
        self._estimate = None
        if not qs:
            return
        ll = self._loglik(self._p, qs)
        m = len(qs)
        with np.errstate(divide="ignore"):
            logw = np.log(self._w) + ll
        best = float(np.max(ll)) / m
        if not np.isfinite(best) or best < math.log(self.resampling.guard_likelihood) \
                or not np.isfinite(np.max(logw)):
            self._guard(qs)
            return
        # Augmented MCL: the prior-weighted mean of the per-percept (geometric mean) likelihood
        w_avg = float(self._w @ np.exp(ll / m))
        w = np.exp(logw - np.max(logw))
        self._w = w / w.sum()
        r = self.resampling
        if self._w_slow is None or self._w_fast is None:
            self._w_slow = self._w_fast = w_avg
        else:
            self._w_slow += r.alpha_slow * (w_avg - self._w_slow)
            self._w_fast += r.alpha_fast * (w_avg - self._w_fast)
        self._estimate = None

    def _guard(self, qs: list[LinePercept | LandmarkPercept]) -> None:
        """Every weight (near) zero: uniform weights and re-drawn particles, no division."""
        self.last_guard = True
        k = int(round(self.resampling.guard_inject * self.n))
        if k > 0:
            idx = self._rng.choice(self.n, size=k, replace=False)
            self._p[idx] = self._inject(k, qs)
        self._w = np.full(self.n, 1.0 / self.n)
        self._estimate = None

    # ------------------------------------------------------------------ injection

    def _inject(self, k: int, qs: list[LinePercept | LandmarkPercept]) -> Array:
        """``k`` new particles: a share uniform, the rest by sensor resetting."""
        r, rng = self.resampling, self._rng
        n_uni = int(rng.binomial(k, r.uniform_share)) if qs else k
        out = [self._uniform(n_uni)]
        n_sr = k - n_uni
        if n_sr > 0:
            m = max(100, r.candidate_factor * n_sr)
            cand = self._candidates(m, qs)
            ll = self._loglik(cand, qs)
            # distinct candidates, drawn in proportion to their likelihood (plus a floor so
            # that there are always enough), then jittered: no delta-like clusters of copies
            w = np.exp(ll - ll.max()) + 1e-3
            pick = rng.choice(m, size=n_sr, replace=False, p=w / w.sum())
            new = cand[pick] + rng.normal(size=(n_sr, 3)) * r.jitter
            self._clip(new)
            out.append(new)
        return np.vstack(out)

    def _candidates(self, m: int, qs: list[LinePercept | LandmarkPercept]) -> Array:
        """Candidate poses consistent with a seen landmark (or uniform without one)."""
        rng, s = self._rng, self.sensor
        lms = [q for q in qs if isinstance(q, LandmarkPercept)]
        if not lms:
            return self._uniform(m)
        which = rng.integers(len(lms), size=m)
        cand = np.empty((m, 3))
        for j, q in enumerate(lms):
            sel = np.flatnonzero(which == j)
            if sel.size == 0:
                continue
            lm = self._landmarks_xy(q.colour)
            pos = lm[rng.integers(len(lm), size=sel.size)]
            elev = math.atan2(s.camera_height, q.distance) + \
                rng.normal(0.0, s.landmark_elevation, sel.size)
            elev = np.clip(elev, 1e-3, math.pi / 2 - 1e-3)
            d = s.camera_height / np.tan(elev)
            phi = rng.uniform(-math.pi, math.pi, sel.size)         # world direction to it
            cand[sel, 0] = pos[:, 0] - d * np.cos(phi)
            cand[sel, 1] = pos[:, 1] - d * np.sin(phi)
            cand[sel, 2] = phi - q.bearing + rng.normal(0.0, s.landmark_bearing, sel.size)
        off = ~self.field.contains(cand[:, 0], cand[:, 1])
        if np.any(off):
            cand[off] = self._uniform(int(off.sum()))
        cand[:, 2] = wrap_angle(cand[:, 2])
        return cand

    # ------------------------------------------------------------------ resample

    def resample(self, force: bool = False) -> bool:
        """Inject (Augmented/Mixture MCL) and resample systematically if the ESS is low.

        ``k ~ Binomial(n, injection_probability)`` particles are injected after a frame with
        percepts. If the effective sample size is below ``ess_threshold * n`` (or ``force``),
        ``n - k`` particles are drawn by systematic resampling, the ``k`` new ones are added
        and all weights become ``1/n``. Otherwise the ``k`` lightest particles are replaced
        by the new ones at weight ``1/n`` each and the weights renormalised -- resampling
        only when needed keeps the diversity of 100 particles. Returns whether it resampled.
        """
        r = self.resampling
        p_inj = self.injection_probability if self._pending else 0.0
        k = int(self._rng.binomial(self.n, p_inj)) if p_inj > 0 else 0
        ess = 1.0 / float(self._w @ self._w)
        self.last_injected = k
        self.last_resampled = bool(force or ess < r.ess_threshold * self.n)
        self._estimate = None
        if self.last_resampled:
            w = self._w + r.weight_floor / self.n
            keep = self.n - k
            parts = [self._p[systematic_resample(w, self._rng, keep)]] if keep > 0 else []
            if k > 0:
                parts.append(self._inject(k, self._pending))
            self._p = np.vstack(parts)
            self._w = np.full(self.n, 1.0 / self.n)
            new = slice(keep, self.n)
        elif k > 0:
            new = np.argsort(self._w, kind="stable")[:k]         # the lightest particles
            self._p[new] = self._inject(k, self._pending)
        if k > 0:
            self._w[new] = r.inject_weight / self.n
            self._w /= self._w.sum()
        self._pending = []
        return self.last_resampled

    # ------------------------------------------------------------------ estimate

    def _kernel(self, centres: Array, p: Array) -> Array:
        bx, ba = self.bandwidth
        d2 = ((centres[:, None, 0] - p[None, :, 0]) ** 2
              + (centres[:, None, 1] - p[None, :, 1]) ** 2) / bx ** 2 \
            + (_fold(centres[:, None, 2] - p[None, :, 2], TWO_PI) / ba) ** 2
        return np.exp(-0.5 * d2)

    def _mean_shift(self, m: Array, iters: int = 8) -> Array:
        p, w = self._p, self._w
        m = m.copy()
        for _ in range(iters):
            k = self._kernel(m[None, :], p)[0] * w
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

    def _density(self, centres: Array) -> Array:
        out = np.empty(centres.shape[0])
        for i in range(0, centres.shape[0], 512):
            out[i:i + 512] = self._kernel(centres[i:i + 512], self._p) @ self._w
        return out

    def estimate(self) -> Pose2D:
        """The pose of the dominant cluster (kernel density maximum + mean shift).

        The kernel density of the weighted particles is evaluated at every particle and a
        mean shift is run from the densest one. With hysteresis: the mode tracked from the
        previous estimate (moved by the odometry) is kept unless the densest mode is
        ``switch_ratio`` times denser, so a few fresh injections do not make the estimate
        jump. :attr:`cluster_weight` is the weight within two kernel widths of the result.
        """
        if self._estimate is not None:
            return self._estimate
        stride = max(1, self.n // 256)            # O(n^2) -> O(256 n) for large sets
        centres = self._p[::stride]
        best = self._mean_shift(centres[int(np.argmax(self._density(centres)))])
        m = best
        if self._track is not None:
            tracked = self._mean_shift(self._track)
            d_t, d_b = self._density(np.vstack((tracked, best)))
            if d_t > 0 and d_b <= self.switch_ratio * d_t:
                m = tracked
        self.cluster_weight = float((self._kernel(m[None, :], self._p)[0] > math.exp(-2.0))
                                    @ self._w)
        self._track = m.copy()
        self._estimate = Pose2D(float(m[0]), float(m[1]), float(m[2]))
        return self._estimate

    # ------------------------------------------------------------------ locator interface

    def step(self, odometry: Pose2D,
             percepts: Sequence[LinePercept | LandmarkPercept] = ()) -> Pose2D:
        """One frame: :meth:`predict`, :meth:`update`, :meth:`resample`, :meth:`estimate`."""
        qs = self._check_percepts(percepts)
        self.predict(odometry)
        self.update(qs)
        self.resample()
        return self.estimate()
