r"""Compiled kernels of the Monte Carlo particle filter (MCPF) of §4.3.2 (figures 4.8/4.9).

:class:`worldmodel.localization.particle_filter.ParticleFilter` -- the competitor the thesis
compares the constraint-based localization with -- runs its hot paths here, compiled with the same
numba options as the constraint locator's kernels (:mod:`worldmodel.core.jit`), so that the timing
comparison of figure 4.8 compares two equally optimised programs. The algorithm and its parameters
are those documented in :mod:`worldmodel.localization.particle_filter`; the numpy implementations
kept there (``_loglik_reference``, ``_density_reference``, ``_mean_shift_reference``,
``_estimate_reference``) are the independent cross-check of the tests.

What is compiled:

* :func:`predict` -- the motion model: the odometry increment plus the noise drawn by the
  caller is composed with every particle (``p @ o``), positions are clipped to the carpet,
  headings wrapped into (-pi, pi];
* :func:`loglik` -- the sensor model: ``sum log(floor + (1 - floor) exp(-cost / 2))`` over
  the packed percepts of a frame (:func:`worldmodel.localization.percepts.pack_percepts`), with the
  line cost (best-fitting field segment, residuals as angles) and the landmark cost (minimum over
  the landmarks of the colour); :func:`update_weights` multiplies it into the weights;
* :func:`reset_candidates`, :func:`draw_distinct`, :func:`sensor_reset` -- sensor resetting:
  candidate poses on the ring around a landmark of a seen colour, scored with the full
  likelihood, distinct ones drawn in proportion to it (successive sampling, by
  Efraimidis-Spirakis keys) and jittered;
* :func:`systematic_indices` -- low-variance resampling; :func:`replace_lightest` -- the
  injection into the lightest particles when the filter does not resample;
* :func:`density`, :func:`self_density`, :func:`mean_shift`, :func:`estimate` -- the
  cluster estimate: kernel density at the (strided) particles, mean shift from the densest,
  hysteresis against the tracked mode, the cluster weight.

Everything here works on float64 C-contiguous arrays and does no input validation: the
public API of :mod:`worldmodel.localization.particle_filter` validates before it calls in. All
random numbers are drawn by the caller from its :class:`numpy.random.Generator` and passed in, so
the kernels are deterministic functions of their arguments.

Array layouts
-------------
* poses / particles ``(n, 3)``: ``x, y`` (mm), ``alpha`` (rad);
* packed percepts ``(k, 5)``: ``(LINE, d, beta, t_min, t_max)`` or ``(LANDMARK, distance,
  bearing, colour index, 0)`` (:func:`worldmodel.localization.percepts.pack_percepts`);
* segment table ``(L, 6)``: ``a_x, a_y, (b - a)_x, (b - a)_y, |b - a|^2, direction``
  (:func:`segment_table` of :attr:`worldmodel.core.field.Field.segments`);
* landmark table ``(c, 3)``: ``x, y, colour index``
  (:meth:`worldmodel.core.field.Field.landmark_table`);
* sensor parameters ``(7,)``: indexed by the ``S_*`` constants (:func:`sensor_params`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from worldmodel.core.jit import njit, wrap_scalar
from worldmodel.localization.percepts import LANDMARK, LINE

Array = NDArray[np.float64]

__all__ = [
    "sensor_params", "segment_table", "fold", "log_add_exp", "predict", "loglik",
    "update_weights", "reset_candidates", "k_smallest", "draw_distinct", "sensor_reset",
    "systematic_indices", "replace_lightest", "density", "self_density", "mean_shift",
    "estimate", "S_HEIGHT", "S_LM_BEARING", "S_LM_ELEVATION", "S_LINE_BEARING",
    "S_LINE_ELEVATION", "S_LINE_DIRECTION", "S_FLOOR", "N_SPARAMS", "CANDIDATE_WEIGHT_FLOOR",
]

PI = math.pi
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
LOG2 = math.log(2.0)

# indices of the sensor parameter vector (sensor_params)
S_HEIGHT = 0           # camera height h, mm
S_LM_BEARING = 1       # landmark bearing sigma, rad
S_LM_ELEVATION = 2     # landmark elevation sigma, rad
S_LINE_BEARING = 3     # line point bearing sigma, rad
S_LINE_ELEVATION = 4   # line point elevation sigma, rad
S_LINE_DIRECTION = 5   # line direction sigma, rad
S_FLOOR = 6            # robust floor in [0, 1)
N_SPARAMS = 7

#: a candidate's likelihood weight in sensor resetting is exp(ll - max ll) plus this
CANDIDATE_WEIGHT_FLOOR = 1e-3


# ======================================================================= table builders
# (plain numpy: called once per filter, not per step)


def sensor_params(camera_height: float, landmark_bearing: float, landmark_elevation: float,
                  line_bearing: float, line_elevation: float, line_direction: float,
                  floor: float) -> Array:
    """The ``(7,)`` float vector of a sensor model read by :func:`loglik` (indices ``S_*``).

    The parameters are those of a
    :class:`~worldmodel.localization.particle_filter.SensorModel`; they are not validated
    here.

    Parameters
    ----------
    camera_height : float
        Camera height ``h``, mm (index ``S_HEIGHT``).
    landmark_bearing : float
        Landmark bearing sigma, rad (``S_LM_BEARING``).
    landmark_elevation : float
        Landmark elevation sigma, rad (``S_LM_ELEVATION``).
    line_bearing : float
        Line point bearing sigma, rad (``S_LINE_BEARING``).
    line_elevation : float
        Line point elevation sigma, rad (``S_LINE_ELEVATION``).
    line_direction : float
        Line direction sigma, rad (``S_LINE_DIRECTION``).
    floor : float
        Robust floor in [0, 1) (``S_FLOOR``).

    Returns
    -------
    numpy.ndarray, shape (7,)
        The parameters as float64, in the order of the arguments.
    """
    return np.array([camera_height, landmark_bearing, landmark_elevation, line_bearing,
                     line_elevation, line_direction, floor], dtype=np.float64)


def segment_table(segments: Array) -> Array:
    """The field lines ``(L, 2, 2)`` as the ``(L, 6)`` table of :func:`loglik`.

    Each line has the end points ``a``, ``b``; the table's columns are ``a_x, a_y,
    (b - a)_x, (b - a)_y, |b - a|^2, atan2((b - a)_y, (b - a)_x)``.

    Parameters
    ----------
    segments : array_like, shape (L, 2, 2)
        The segments' end points ``a``, ``b`` (mm), such as
        :attr:`worldmodel.core.field.Field.segments`; reshaped to ``(-1, 2, 2)``, not
        validated.

    Returns
    -------
    numpy.ndarray, shape (L, 6)
        The C-contiguous float64 table: ``a`` (mm), ``b - a`` (mm), its squared length
        (mm²) and its direction (rad).
    """
    s = np.asarray(segments, dtype=np.float64).reshape(-1, 2, 2)
    a = s[:, 0, :]
    ab = s[:, 1, :] - s[:, 0, :]
    out = np.empty((s.shape[0], 6))
    out[:, 0:2] = a
    out[:, 2:4] = ab
    out[:, 4] = np.einsum("ij,ij->i", ab, ab)
    out[:, 5] = np.arctan2(ab[:, 1], ab[:, 0])
    return np.ascontiguousarray(out)


# ======================================================================= scalar helpers




@njit
def fold(a: float, period: float) -> float:
    """``a`` minus the nearest multiple of ``period`` (in [-period/2, period/2]); only its
    square is used (the direction mismatch of a line modulo pi, a heading difference)."""
    return a - period * np.rint(a * (1.0 / period))


@njit
def log_add_exp(x: float, y: float) -> float:
    """``log(exp(x) + exp(y))`` exactly as :func:`numpy.logaddexp` computes it (exact also
    where the exponentials underflow; ``x = -inf`` gives ``y``)."""
    if x == y:
        return x + LOG2
    tmp = x - y
    if tmp > 0:
        return x + math.log1p(math.exp(-tmp))
    if tmp <= 0:
        return y + math.log1p(math.exp(tmp))
    return tmp                                   # nan


# ======================================================================= prediction


@njit
def predict(p: Array, dx: float, dy: float, da: float, uni: Array, gauss: Array,
            xy: float, angle: float, sigma_xy: float, sigma_angle: float, lo: Array,
            hi: Array, track: Array, has_track: bool) -> None:
    """The motion model of the MCPF (§4.3.2, step 1 of
    :mod:`worldmodel.localization.particle_filter`), in place.

    Every particle ``p[i] = (x, y, a)`` is composed with its noisy robot-frame increment
    ``(ux, uy, ua) = (dx, dy, da) + (xy, xy, angle) * (2 uni[:, i] - 1) + (sigma_xy,
    sigma_xy, sigma_angle) * gauss[:, i]`` (uniform noise in ``[-xy, xy]``, ``[-angle,
    angle]``, Gaussian slip)::

        x' = x + cos(a) ux - sin(a) uy,   y' = y + sin(a) ux + cos(a) uy,   a' = a + ua,

    the composition ``Pose2D(x, y, a) @ Pose2D(ux, uy, ua)`` of (A.3); positions are clipped
    to ``[lo, hi]`` (the carpet), headings wrapped into (-pi, pi].

    Parameters
    ----------
    p
        Particles ``(n, 3)``, modified in place.
    dx, dy, da
        The odometry increment in the robot frame (mm, mm, rad).
    uni
        ``(3, n)`` uniform numbers in [0, 1) (the constant uniform noise).
    gauss
        ``(3, n)`` standard normal numbers (the slip noise, scaled by ``sigma_xy``,
        ``sigma_xy``, ``sigma_angle``).
    lo, hi
        The pose domain ``(3,)``; only the position bounds are used.
    track, has_track
        The tracked mode ``(3,)`` of the estimate's hysteresis; if ``has_track`` it is moved
        by the noise-free increment (composition, heading wrapped) in place.
    """
    n = p.shape[0]
    for i in range(n):
        ux = (dx + xy * (2.0 * uni[0, i] - 1.0)) + sigma_xy * gauss[0, i]
        uy = (dy + xy * (2.0 * uni[1, i] - 1.0)) + sigma_xy * gauss[1, i]
        ua = (da + angle * (2.0 * uni[2, i] - 1.0)) + sigma_angle * gauss[2, i]
        a = p[i, 2]
        c = math.cos(a)
        s = math.sin(a)
        x = p[i, 0] + (c * ux - s * uy)
        y = p[i, 1] + (s * ux + c * uy)
        p[i, 0] = min(max(x, lo[0]), hi[0])
        p[i, 1] = min(max(y, lo[1]), hi[1])
        p[i, 2] = wrap_scalar(a + ua)
    if has_track:
        a = track[2]
        c = math.cos(a)
        s = math.sin(a)
        track[0] += c * dx - s * dy
        track[1] += s * dx + c * dy
        track[2] = wrap_scalar(a + da)


# ======================================================================= sensor model


@njit
def loglik(poses: Array, packed: Array, segs: Array, lms: Array, sp: Array) -> Array:
    """``log p(percepts | pose)`` (up to a constant) of every pose: the MCPF's sensor model
    (§4.3.2, step 2 of :mod:`worldmodel.localization.particle_filter`).

    Per percept the likelihood is ``floor + (1 - floor) exp(-cost / 2)``, summed in log space
    (in percept order) with :func:`log_add_exp` (exact where the exponential underflows):

    * a landmark row ``(LANDMARK, distance, bearing, colour, 0)``: the minimum over the
      landmarks of that colour of ``(e_bearing / sigma_b)^2 + (e_elevation / sigma_e)^2``,
      ``e_bearing`` the bearing error modulo 2 pi (folded into [-pi, pi]), ``e_elevation =
      atan2(h, distance) - atan2(h, expected distance)`` (computed as the one arctan
      ``atan(h (r - distance) / (distance r + h^2))``, ``r`` the expected distance);
    * a line row ``(LINE, d, beta, t_min, t_max)``: its end points and midpoint are mapped to
      the world; the best-fitting segment minimises the point distances (each scaled by
      ``1 / (3 (max(r, h) sigma_b)^2)``, ``r`` the point's range) plus the squared direction
      mismatch modulo pi (the first minimum, as :func:`numpy.argmin`); the cost is the mean
      over the three points of the squared bearing and elevation residuals against their
      nearest points on that segment, plus the direction term. (The bearing residual
      ``atan2(cross, dot)`` of seen and nearest point is evaluated as ``atan(cross / dot)``
      where ``dot > 0``: the same angle, to rounding.)

    The segment search runs over all poses at once per segment (a loop the compiler
    vectorises); a segment whose direction term alone is not below the best selection value
    of any pose cannot be selected and is skipped, so the result is that of the full argmin.

    Parameters
    ----------
    poses
        ``(m, 3)`` poses.
    packed
        ``(k, 5)`` percepts of one frame (:func:`worldmodel.localization.percepts.pack_percepts`).
    segs
        ``(L, 6)`` segment table (:func:`segment_table`), ``L >= 1`` if there are lines.
    lms
        ``(c, 3)`` landmark table; every colour index of ``packed`` must occur in it.
    sp
        ``(7,)`` sensor parameters (:func:`sensor_params`).

    Returns
    -------
    ``(m,)`` log-likelihoods, finite and <= 0 for finite input (``floor > 0``:
    >= ``k log(floor)``).
    """
    m = poses.shape[0]
    k = packed.shape[0]
    n_seg = segs.shape[0]
    n_lm = lms.shape[0]
    h = sp[S_HEIGHT]
    lm_b, lm_e = sp[S_LM_BEARING], sp[S_LM_ELEVATION]
    ln_b, ln_e, ln_d = sp[S_LINE_BEARING], sp[S_LINE_ELEVATION], sp[S_LINE_DIRECTION]
    f = sp[S_FLOOR]
    log_f = math.log(f) if f > 0 else -math.inf
    log_g = math.log1p(-f)
    out = np.zeros(m)
    cos_a = np.empty(m)
    sin_a = np.empty(m)
    for i in range(m):
        cos_a[i] = math.cos(poses[i, 2])
        sin_a[i] = math.sin(poses[i, 2])
    # per-pose scratch of a line percept: seen points in world axes, the segment search
    vx = np.empty((3, m))
    vy = np.empty((3, m))
    wx = np.empty((3, m))
    wy = np.empty((3, m))
    base = np.empty(m)
    best_sel = np.empty(m)
    best_seg = np.empty(m, dtype=np.int64)
    best_dir = np.empty(m)
    ptx = np.empty(3)
    pty = np.empty(3)
    r_seen = np.empty(3)
    scale = np.empty(3)
    inv_pi = 1.0 / PI
    for q in range(k):
        if packed[q, 0] == LINE:
            # the seen end points and midpoint (robot frame), ranges, selection scales
            d, beta = packed[q, 1], packed[q, 2]
            t0, t1 = packed[q, 3], packed[q, 4]
            cb, sb = math.cos(beta), math.sin(beta)
            for j in range(3):
                t = t0 if j == 0 else (t1 if j == 1 else 0.5 * (t0 + t1))
                x = d * cb + t * sb
                y = d * sb - t * cb
                ptx[j] = x
                pty[j] = y
                r = math.sqrt(x * x + y * y)
                r_seen[j] = r
                z = max(r, h) * ln_b
                scale[j] = 1.0 / (3.0 * (z * z))
            seen_dir = beta - HALF_PI
            for j in range(3):
                for i in range(m):
                    ux = cos_a[i] * ptx[j] - sin_a[i] * pty[j]
                    uy = sin_a[i] * ptx[j] + cos_a[i] * pty[j]
                    vx[j, i] = ux
                    vy[j, i] = uy
                    wx[j, i] = poses[i, 0] + ux
                    wy[j, i] = poses[i, 1] + uy
            for i in range(m):
                base[i] = seen_dir + poses[i, 2]
                best_sel[i] = math.inf
                best_seg[i] = 0
                best_dir[i] = 0.0
            s0, s1, s2 = scale[0], scale[1], scale[2]
            # 1. the best-fitting segment of every pose
            for l in range(n_seg):
                ax, ay, abx, aby = segs[l, 0], segs[l, 1], segs[l, 2], segs[l, 3]
                l2, sdir = segs[l, 4], segs[l, 5]
                if l > 0:
                    need = False
                    for i in range(m):
                        e = base[i] - sdir
                        g = (e - PI * np.rint(e * inv_pi)) / ln_d
                        if g * g < best_sel[i]:
                            need = True
                            break
                    if not need:
                        continue                 # sel >= direction term >= best: no change
                for i in range(m):
                    e = base[i] - sdir
                    e = e - PI * np.rint(e * inv_pi)
                    g = e / ln_d
                    px = wx[0, i] - ax
                    py = wy[0, i] - ay
                    t = min(max((px * abx + py * aby) / l2, 0.0), 1.0)
                    ex = px - t * abx
                    ey = py - t * aby
                    sel = (ex * ex + ey * ey) * s0
                    px = wx[1, i] - ax
                    py = wy[1, i] - ay
                    t = min(max((px * abx + py * aby) / l2, 0.0), 1.0)
                    ex = px - t * abx
                    ey = py - t * aby
                    sel += (ex * ex + ey * ey) * s1
                    px = wx[2, i] - ax
                    py = wy[2, i] - ay
                    t = min(max((px * abx + py * aby) / l2, 0.0), 1.0)
                    ex = px - t * abx
                    ey = py - t * aby
                    sel += (ex * ex + ey * ey) * s2
                    sel += g * g
                    better = sel < best_sel[i]
                    best_sel[i] = sel if better else best_sel[i]
                    best_seg[i] = l if better else best_seg[i]
                    best_dir[i] = e if better else best_dir[i]
            # 2. residuals as angles against the nearest points on the chosen segment
            for i in range(m):
                b = best_seg[i]
                ax, ay, abx, aby, l2 = segs[b, 0], segs[b, 1], segs[b, 2], segs[b, 3], \
                    segs[b, 4]
                x0, y0 = poses[i, 0], poses[i, 1]
                pc = 0.0
                for j in range(3):
                    px = wx[j, i] - ax
                    py = wy[j, i] - ay
                    t = min(max((px * abx + py * aby) / l2, 0.0), 1.0)
                    rx = (ax + t * abx) - x0
                    ry = (ay + t * aby) - y0
                    r_q = math.sqrt(rx * rx + ry * ry)
                    r_s = r_seen[j]
                    e_d = math.atan(h * (r_q - r_s) / (r_s * r_q + h * h))
                    # the angle between seen and nearest point, atan2(cross, dot); as
                    # atan(cross / dot) where dot > 0 (the same angle, a cheaper call)
                    cr = vx[j, i] * ry - vy[j, i] * rx
                    dt = vx[j, i] * rx + vy[j, i] * ry
                    e_b = math.atan(cr / dt) if dt > 0 else math.atan2(cr, dt)
                    g1 = e_d / ln_e
                    g2 = e_b / ln_b
                    pc += g1 * g1 + g2 * g2
                g = best_dir[i] / ln_d
                cost = pc / 3.0 + g * g
                out[i] += log_add_exp(log_f, log_g - 0.5 * cost)
        else:
            col = int(packed[q, 3])
            dist = packed[q, 1]
            bearing = packed[q, 2]
            for i in range(m):
                x0, y0, a0 = poses[i, 0], poses[i, 1], poses[i, 2]
                cost = math.inf
                for l in range(n_lm):
                    if int(lms[l, 2]) != col:
                        continue
                    dx = lms[l, 0] - x0
                    dy = lms[l, 1] - y0
                    # bearing error, only its square is used: folded into [-pi, pi]
                    e_b = fold(bearing - (math.atan2(dy, dx) - a0), TWO_PI)
                    # atan2(h, dist) - atan2(h, r) as one arctan (both in (0, pi/2])
                    r = math.sqrt(dx * dx + dy * dy)
                    e_d = math.atan(h * (r - dist) / (dist * r + h * h))
                    g1 = e_b / lm_b
                    g2 = e_d / lm_e
                    cst = g1 * g1 + g2 * g2
                    if cst < cost or cst != cst:
                        cost = cst
                out[i] += log_add_exp(log_f, log_g - 0.5 * cost)
    return out


@njit
def update_weights(p: Array, w: Array, packed: Array, segs: Array, lms: Array, sp: Array,
                   w_out: Array) -> tuple[float, float, float]:
    """The measurement update of the MCPF (§4.3.2, step 2): the weights times the likelihood
    of the frame, normalised, and the numbers the caller's guard and Augmented MCL need.

    ``ll = loglik(p, packed, ...)``; ``w_out = exp(log w + ll - max) / sum`` (``log 0 =
    -inf``). Returns ``(best, max_logw, w_avg)``: ``best = max(ll) / k`` (the best
    per-percept log-likelihood, ``k`` the number of percepts, >= 1), ``max(log w + ll)``,
    and ``w_avg = sum w exp(ll / k)``, the prior-weighted geometric-mean per-percept
    likelihood of Augmented MCL. ``best`` or ``max_logw`` are nan if any value was; the
    caller keeps ``w_out`` only if both are finite (the guard of
    :meth:`~worldmodel.localization.particle_filter.ParticleFilter.update`).
    """
    n = p.shape[0]
    k = packed.shape[0]
    ll = loglik(p, packed, segs, lms, sp)
    logw = np.empty(n)
    best = -math.inf
    mx = -math.inf
    w_avg = 0.0
    nan = False
    for i in range(n):
        li = ll[i]
        lw = (math.log(w[i]) if w[i] > 0 else -math.inf) + li
        logw[i] = lw
        if li != li or lw != lw:
            nan = True
        if li > best:
            best = li
        if lw > mx:
            mx = lw
        w_avg += w[i] * math.exp(li / k)
    if nan:
        return math.nan, math.nan, w_avg
    tot = 0.0
    for i in range(n):
        e = math.exp(logw[i] - mx)
        w_out[i] = e
        tot += e
    for i in range(n):
        w_out[i] /= tot
    return best / k, mx, w_avg


# ======================================================================= sensor resetting


@njit
def reset_candidates(packed: Array, lms: Array, sp: Array, uni: Array, gauss_e: Array,
                     gauss_b: Array, lo: Array, hi: Array) -> Array:
    """Candidate poses of sensor resetting (§4.3.2, the injection of step 3): ``m`` poses
    consistent with a landmark seen in the frame, or uniform ones.

    Candidate ``i`` takes the landmark percept ``floor(uni[0, i] * n_landmark_percepts)``
    of the frame and, of the landmarks of its colour, number ``floor(uni[1, i] *
    count)``; the distance follows from the seen elevation plus noise, ``e = atan2(h,
    distance) + sigma_e gauss_e[i]`` clipped to [1e-3, pi/2 - 1e-3], ``d = h / tan(e)``;
    the world direction to the landmark is ``phi = -pi + 2 pi uni[2, i]``; the pose is
    ``landmark - d (cos phi, sin phi)`` with heading ``phi - bearing + sigma_b gauss_b[i]``
    (wrapped). Candidates off the carpet ``[lo, hi]`` -- and all of them when the frame
    has no landmark percept -- are the uniform pose ``lo + (hi - lo) uni[3:6, i]``.

    Parameters
    ----------
    packed
        ``(k, 5)`` percepts of the frame.
    lms, sp
        Landmark table and sensor parameters (as :func:`loglik`).
    uni
        ``(6, m)`` uniform numbers in [0, 1).
    gauss_e, gauss_b
        ``(m,)`` standard normal numbers each.
    lo, hi
        The pose domain ``(3,)`` (carpet x [-pi, pi]).

    Returns
    -------
    ``(m, 3)`` candidate poses.
    """
    m = uni.shape[1]
    h = sp[S_HEIGHT]
    k = packed.shape[0]
    rows = np.empty(k, dtype=np.int64)
    n_rows = 0
    for q in range(k):
        if packed[q, 0] == LANDMARK:
            rows[n_rows] = q
            n_rows += 1
    out = np.empty((m, 3))
    for i in range(m):
        ok = False
        if n_rows > 0:
            q = rows[min(int(uni[0, i] * n_rows), n_rows - 1)]
            col = int(packed[q, 3])
            count = 0
            for l in range(lms.shape[0]):
                if int(lms[l, 2]) == col:
                    count += 1
            pick = min(int(uni[1, i] * count), count - 1)
            lx = 0.0
            ly = 0.0
            for l in range(lms.shape[0]):
                if int(lms[l, 2]) == col:
                    if pick == 0:
                        lx, ly = lms[l, 0], lms[l, 1]
                        break
                    pick -= 1
            elev = math.atan2(h, packed[q, 1]) + sp[S_LM_ELEVATION] * gauss_e[i]
            elev = min(max(elev, 1e-3), HALF_PI - 1e-3)
            d = h / math.tan(elev)
            phi = -PI + TWO_PI * uni[2, i]
            x = lx - d * math.cos(phi)
            y = ly - d * math.sin(phi)
            if lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]:
                out[i, 0] = x
                out[i, 1] = y
                out[i, 2] = wrap_scalar(phi - packed[q, 2] + sp[S_LM_BEARING] * gauss_b[i])
                ok = True
        if not ok:
            for j in range(3):
                out[i, j] = lo[j] + (hi[j] - lo[j]) * uni[3 + j, i]
            out[i, 2] = wrap_scalar(out[i, 2])
    return out


@njit
def k_smallest(keys: Array, k: int) -> NDArray[np.int64]:
    """The indices of the ``k`` smallest ``keys`` in increasing order of the key (equal keys
    in index order), by insertion into a sorted list of ``k``: O(n k), fast for small ``k``."""
    idx = np.empty(k, dtype=np.int64)
    key = np.empty(k)
    cnt = 0
    for i in range(keys.shape[0]):
        kv = keys[i]
        if cnt < k:
            j = cnt
            cnt += 1
        elif kv < key[k - 1]:
            j = k - 1
        else:
            continue
        while j > 0 and key[j - 1] > kv:
            key[j] = key[j - 1]
            idx[j] = idx[j - 1]
            j -= 1
        key[j] = kv
        idx[j] = i
    return idx


@njit
def draw_distinct(w: Array, race: Array, k: int) -> NDArray[np.int64]:
    """``k`` distinct indices drawn with probability proportional to ``w`` without
    replacement (successive sampling), as ``rng.choice(m, k, replace=False, p=w / w.sum())``
    -- used by sensor resetting (§4.3.2) to pick candidates.

    Efraimidis-Spirakis: with ``race[i] ~ Exp(1)`` independent, the keys ``race[i] / w[i]``
    are exponential with rates ``w[i]``; the smallest is index ``i`` with probability
    ``w[i] / sum w`` and, by memorylessness, the order of the keys is the order of
    successive sampling. The ``k`` smallest keys are returned in increasing order (the draw
    order). ``w > 0``, ``1 <= k <= len(w)``; equal keys keep the index order.
    """
    keys = np.empty(w.shape[0])
    for i in range(w.shape[0]):
        keys[i] = race[i] / w[i]
    return k_smallest(keys, k)


@njit
def sensor_reset(packed: Array, segs: Array, lms: Array, sp: Array, uni: Array,
                 gauss: Array, k: int, jitter: Array, lo: Array, hi: Array) -> Array:
    """``k`` new particles by sensor resetting (§4.3.2, step 3 of
    :mod:`worldmodel.localization.particle_filter`).

    ``m = uni.shape[1]`` candidates (:func:`reset_candidates` with ``uni[:6]`` and the normal
    numbers ``gauss[:m]``, ``gauss[m:2m]``) are scored with the full likelihood of the frame
    (:func:`loglik`); ``k`` distinct ones are drawn with weights ``exp(ll - max ll) + 1e-3``
    (:func:`draw_distinct`, the exponential race ``-log(1 - uni[6])``), then jittered by
    ``jitter * gauss[2m:].reshape(k, 3)``, clipped to the carpet and their headings wrapped.

    Returns ``(k, 3)`` poses; ``uni`` is ``(7, m)`` uniform in [0, 1), ``gauss`` ``(2m +
    3k,)`` standard normal, ``1 <= k <= m``.
    """
    m = uni.shape[1]
    cand = reset_candidates(packed, lms, sp, uni[:6], gauss[:m], gauss[m:2 * m], lo, hi)
    ll = loglik(cand, packed, segs, lms, sp)
    top = -math.inf
    for i in range(m):
        if ll[i] > top:
            top = ll[i]
    w = np.empty(m)
    race = np.empty(m)
    for i in range(m):
        w[i] = math.exp(ll[i] - top) + CANDIDATE_WEIGHT_FLOOR
        race[i] = -math.log1p(-uni[6, i])
    pick = draw_distinct(w, race, k)
    out = np.empty((k, 3))
    for i in range(k):
        for j in range(3):
            out[i, j] = cand[pick[i], j] + gauss[2 * m + 3 * i + j] * jitter[j]
        out[i, 0] = min(max(out[i, 0], lo[0]), hi[0])
        out[i, 1] = min(max(out[i, 1], lo[1]), hi[1])
        out[i, 2] = wrap_scalar(out[i, 2])
    return out


# ======================================================================= resampling


@njit
def systematic_indices(w: Array, u: float, m: int) -> NDArray[np.int64]:
    """Low-variance (systematic) resampling (§4.3.2, step 3; *Probabilistic Robotics*, table
    4.4): ``m`` indices for the pointers ``u + i``, ``i = 0..m-1``, ``u`` in [0, 1), in the
    cumulative weights scaled to [0, m], as
    :func:`worldmodel.localization.particle_filter.systematic_resample` (``searchsorted(...,
    side="right")``, the last cumulative weight set to ``m`` exactly). ``w >= 0`` with a positive
    sum. """
    n = w.shape[0]
    wmax = 0.0
    for i in range(n):
        if w[i] > wmax:
            wmax = w[i]
    c = np.empty(n)
    tot = 0.0
    for i in range(n):
        tot += w[i] / wmax
        c[i] = tot
    f = m / tot
    for i in range(n):
        c[i] = min(c[i] * f, float(m))             # monotone, <= m: pointers stay inside
    c[n - 1] = m
    out = np.empty(m, dtype=np.int64)
    j = 0
    for i in range(m):
        v = u + i
        while j < n and c[j] <= v:
            j += 1
        out[i] = min(j, n - 1)
    return out


@njit
def replace_lightest(p: Array, w: Array, new: Array, w_new: float) -> None:
    """Injection without resampling (§4.3.2, step 3 of
    :mod:`worldmodel.localization.particle_filter`), in place: the ``k = len(new)`` lightest
    particles -- the first ``k`` of a stable sort of ``w``, ``numpy.argsort(w, kind="stable")[:k]``
    -- become the rows of ``new`` with weight ``w_new`` each, and the weights are renormalised to
    sum 1. """
    n = w.shape[0]
    k = new.shape[0]
    idx = k_smallest(w, k)
    for r in range(k):
        i = idx[r]
        p[i, 0] = new[r, 0]
        p[i, 1] = new[r, 1]
        p[i, 2] = new[r, 2]
        w[i] = w_new
    tot = 0.0
    for i in range(n):
        tot += w[i]
    for i in range(n):
        w[i] /= tot


# ======================================================================= estimate


@njit
def _d2(x: float, y: float, a: float, px: float, py: float, pa: float, bx2: float,
        ba: float) -> float:
    """The squared kernel distance of ``(x, y, a)`` and ``(px, py, pa)``: ``((x - px)^2 +
    (y - py)^2) / bx2 + (fold(a - pa, 2 pi) / ba)^2``."""
    g = fold(a - pa, TWO_PI) / ba
    ex = x - px
    ey = y - py
    return (ex * ex + ey * ey) / bx2 + g * g


@njit
def density(p: Array, w: Array, centres: Array, bx: float, ba: float) -> Array:
    """The weighted kernel density of the particles at ``centres`` (the MCPF estimate of
    §4.3.2, step 4): ``sum_j w_j exp(-d2 / 2)``, ``d2 = ((dx^2 + dy^2) / bx^2 + (da / ba)^2``
    with the heading difference folded into [-pi, pi].

    ``p`` ``(n, 3)``, ``w`` ``(n,)``, ``centres`` ``(c, 3)``; returns ``(c,)``.
    """
    n = p.shape[0]
    bx2 = bx * bx
    out = np.empty(centres.shape[0])
    arg = np.empty(n)
    for i in range(centres.shape[0]):
        x, y, a = centres[i, 0], centres[i, 1], centres[i, 2]
        for j in range(n):                    # the exponents first: a vectorised loop
            arg[j] = -0.5 * _d2(x, y, a, p[j, 0], p[j, 1], p[j, 2], bx2, ba)
        acc = 0.0
        for j in range(n):
            acc += w[j] * math.exp(arg[j])
        out[i] = acc
    return out


@njit
def self_density(p: Array, w: Array, stride: int, bx: float, ba: float) -> Array:
    """:func:`density` at the particles ``p[::stride]`` (step 4 of the MCPF, §4.3.2); with
    ``stride = 1`` each kernel value is computed once for the pair (the kernel is
    symmetric and 1 on the diagonal)."""
    n = p.shape[0]
    if stride != 1:
        return density(p, w, np.ascontiguousarray(p[::stride]), bx, ba)
    bx2 = bx * bx
    out = np.empty(n)
    for i in range(n):
        out[i] = w[i]
    arg = np.empty(n)
    for i in range(n):
        x, y, a = p[i, 0], p[i, 1], p[i, 2]
        for j in range(i + 1, n):             # the exponents first: a vectorised loop
            arg[j] = -0.5 * _d2(x, y, a, p[j, 0], p[j, 1], p[j, 2], bx2, ba)
        acc = 0.0
        wi = w[i]
        for j in range(i + 1, n):
            kv = math.exp(arg[j])
            acc += w[j] * kv
            out[j] += wi * kv
        out[i] += acc
    return out


@njit
def mean_shift(p: Array, w: Array, sin_a: Array, cos_a: Array, start: Array, bx: float,
               ba: float, iters: int) -> Array:
    """Mean shift of the weighted particle density from ``start`` (the MCPF estimate of
    §4.3.2, step 4): at most ``iters`` steps to the kernel-weighted mean position and
    circular-mean heading ``atan2(sum k sin a, sum k cos a)``; stops when the position moves
    less than 1 mm or the kernel weight vanishes (<= 1e-300). ``sin_a``, ``cos_a`` are the
    particles' ``sin``/``cos`` of the heading. Returns the mode ``(3,)`` (a new array).
    """
    n = p.shape[0]
    bx2 = bx * bx
    m = start.copy()
    kv = np.empty(n)
    for _ in range(iters):
        tot = 0.0
        for j in range(n):
            kv[j] = math.exp(-0.5 * _d2(m[0], m[1], m[2], p[j, 0], p[j, 1], p[j, 2], bx2,
                                         ba)) * w[j]
            tot += kv[j]
        if not tot > 1e-300:
            break
        sx = 0.0
        sy = 0.0
        ss = 0.0
        sc = 0.0
        for j in range(n):
            sx += kv[j] * p[j, 0]
            sy += kv[j] * p[j, 1]
            ss += kv[j] * sin_a[j]
            sc += kv[j] * cos_a[j]
        nx = sx / tot
        ny = sy / tot
        shift = math.hypot(nx - m[0], ny - m[1])
        m[0] = nx
        m[1] = ny
        m[2] = math.atan2(ss, sc)
        if shift < 1.0:
            break
    return m


@njit
def estimate(p: Array, w: Array, stride: int, track: Array, has_track: bool, bx: float,
             ba: float, switch_ratio: float, out: Array) -> float:
    """The MCPF's pose estimate (§4.3.2, step 4 of :mod:`worldmodel.localization.particle_filter`):
    the dominant cluster.

    The kernel density (:func:`self_density`) at ``p[::stride]``; a mean shift
    (:func:`mean_shift`, 8 steps) from the densest of them. With hysteresis (``has_track``):
    the mean shift from the tracked mode ``track`` is kept unless the density at the other
    mode exceeds ``switch_ratio`` times the density there (or the tracked density is 0).
    Writes the mode into ``out`` ``(3,)`` and returns the cluster weight: the weight of the
    particles whose kernel value at the mode exceeds ``exp(-2)`` (within two kernel widths).
    """
    n = p.shape[0]
    sin_a = np.empty(n)
    cos_a = np.empty(n)
    for j in range(n):
        sin_a[j] = math.sin(p[j, 2])
        cos_a[j] = math.cos(p[j, 2])
    dens = self_density(p, w, stride, bx, ba)
    ib = 0
    for i in range(dens.shape[0]):
        if dens[i] > dens[ib]:
            ib = i
    best = mean_shift(p, w, sin_a, cos_a, np.ascontiguousarray(p[ib * stride]), bx, ba, 8)
    mode = best
    if has_track:
        tracked = mean_shift(p, w, sin_a, cos_a, track, bx, ba, 8)
        two = np.empty((2, 3))
        two[0] = tracked
        two[1] = best
        d = density(p, w, two, bx, ba)
        if d[0] > 0 and d[1] <= switch_ratio * d[0]:
            mode = tracked
    bx2 = bx * bx
    lim = math.exp(-2.0)
    cw = 0.0
    for j in range(n):
        if math.exp(-0.5 * _d2(mode[0], mode[1], mode[2], p[j, 0], p[j, 1], p[j, 2], bx2,
                               ba)) > lim:
            cw += w[j]
    out[0] = mode[0]
    out[1] = mode[1]
    out[2] = mode[2]
    return cw
