r"""Compiled kernels of the constraint locator (thesis §4.1-§4.2) on plain box arrays.

:class:`worldmodel.localization.constraint_locator.ConstraintLocator` runs one localization step as
a single call of :func:`constraint_step`; the functions it calls are the compiled counterparts of
the reference implementations in :mod:`worldmodel.localization.percept_constraints` and
:mod:`worldmodel.localization.constraint_locator` (the tests check that both give the same boxes).
Everything here works on float arrays ``(n, 3, 2)`` of box bounds -- the layout of
:attr:`worldmodel.constraints.intervals.BoxUnion.bounds` -- and does no input validation: the public
API validates before it calls in.

What is compiled, and which thesis formula it computes:

* :func:`predict_boxes` -- (4.31)/(4.32) with the exact bounding box of a moved box (the
  robot-frame increment), rounded outwards, then the enlargement (4.33)/(4.34) about each
  box's centre plus a margin, clipped to the carpet, headings wrapped into [-pi, pi];
* :func:`line_cover`, :func:`landmark_cover` -- the percept constraints (4.28)-(4.30) and
  (4.12)/(4.13) as box covers, for one percept in one pass over the field's precomputed
  line table (:func:`line_table`) or landmark table, restricted to a region of interest
  (the prediction's hull: cells outside it cannot meet the prediction);
* :func:`intersect`, :func:`meets` -- (3.28) for two unions, and the test for a non-empty
  intersection with early exit;
* :func:`reduce_box_array` -- the box budget: boxes inside another are dropped, then the pair
  whose interval hull (3.40) adds the least volume is merged, until the budget holds;
* :func:`component_labels`, :func:`centre_estimate` -- connected components and the estimate of
  §4.2.4 (centre of the largest component);
* :func:`constraint_step` -- one whole step: prediction, percept constraints, greedy
  (Algorithm 4) or consistent integration (Algorithm 5, as printed or with a maximal
  consistent subset), ``increaseBoundaries``, the IDR switch (4.35), the box budget, the
  thesis' estimate and the point filter (:func:`point_filter`, beyond the thesis).

Outward rounding: every box built from floating-point formulas is widened by
:data:`PAD_ULPS` units in the last place of the problem's scale, so that rounding never
removes a true pose from a box (the property tests use exact data and zero margins).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from worldmodel.core.jit import cos_range_scalar, njit, wrap_scalar

__all__ = [
    "constraint_step", "predict_boxes", "step_margin", "enlarge_box_array", "line_table", "line_cover",
    "landmark_cover", "intersect", "meets", "sum_volume", "remove_contained", "reduce_box_array",
    "component_labels", "centre_estimate", "contains_pose", "point_filter", "PAD_ULPS",
    "STEP_PARAMS", "step_params", "POINT_FILTER_GATE", "POINT_FILTER_RESTART_WIDTH", "MODE_GREEDY", "MODE_ALL",
    "MODE_MAXIMAL",
]

Array = NDArray[np.float64]

PI = math.pi
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
SQRT2 = math.sqrt(2.0)
EPS = float(np.finfo(float).eps)
#: outward rounding of every computed box, in units of eps * (problem scale)
PAD_ULPS = 64.0
#: regularisation (mm, mm, rad) of the volumes the budget compares, so that degenerate boxes
#: (zero width on an axis) still have a size
REG = (1.0, 1.0, 1e-3)

#: the chi^2 gate of the point filter's association: a residual (distance, direction) whose
#: squared Mahalanobis length exceeds it is an outlier (chi^2 with 2 degrees of freedom:
#: 16 leaves out 0.03 % of correct associations)
POINT_FILTER_GATE = 16.0
#: the belief's width (x and y in mm, heading in rad) above which the point filter restarts
#: at the thesis' estimate instead of tracking: a belief wider than 2 m or 2 rad holds no pose
#: worth tracking
POINT_FILTER_RESTART_WIDTH = (2000.0, 2.0)


#: The parameters of :func:`constraint_step`: a named, typed record (a numpy structured
#: dtype) that the compiled code reads by field -- ``params.lam``, ``params.max_boxes`` --
#: and that crosses into the compiled step as one small array (a named tuple of arrays costs
#: about 10 us per call to unbox, a record about 1 us). :func:`step_params` makes one;
#: :class:`~worldmodel.localization.constraint_locator.ConstraintLocator` fills it from its
#: own, validated, parameters. The fields:
#:
#: ``lam`` (3) the enlargement factor per axis of the prediction (4.33); ``margin`` (3) the
#: additive enlargement per step (mm, mm, rad); ``odometry_bound`` (3) the enlargement per
#: unit of motion (per mm walked in x and y, per rad turned and per mm walked in the heading;
#: :func:`step_margin`); ``grow``, ``grow_margin`` (3 each) the factor
#: and margin of increaseBoundaries (Algorithms 4/5); ``domain_lo``, ``domain_hi`` (3 each)
#: the domain (carpet x [-pi, pi]); ``idr_threshold`` the IDR (4.35) above which the belief is
#: re-seeded; ``landmark_cell`` the cell size (mm) of the landmark covers (4.12)/(4.13);
#: ``tolerances`` (7) line_d, line_d_rel, line_beta, line_t, lm_d, lm_d_rel, lm_beta;
#: ``k_sigma`` the tolerance factor k (eps = k sigma) of the point filter; ``motion`` (5) its
#: motion noise (xy, angle, slip_translation, slip_rotation, slip_drift); ``gate``
#: (:data:`POINT_FILTER_GATE`); ``restart_width`` (2, :data:`POINT_FILTER_RESTART_WIDTH`);
#: ``mode`` the integration (:data:`MODE_GREEDY`, :data:`MODE_ALL`, :data:`MODE_MAXIMAL`);
#: ``max_boxes`` the belief's box budget; ``pieces`` boxes per line-constraint cover;
#: ``window`` frames of the IDR window; ``budget`` intersections the maximal-subset search
#: may try; ``chain_cap`` boxes at which a running intersection is reduced.
STEP_PARAMS = np.dtype([
    ("lam", np.float64, (3,)), ("margin", np.float64, (3,)),
    ("odometry_bound", np.float64, (3,)), ("grow", np.float64, (3,)),
    ("grow_margin", np.float64, (3,)), ("domain_lo", np.float64, (3,)),
    ("domain_hi", np.float64, (3,)), ("idr_threshold", np.float64),
    ("landmark_cell", np.float64), ("tolerances", np.float64, (7,)),
    ("k_sigma", np.float64), ("motion", np.float64, (5,)), ("gate", np.float64),
    ("restart_width", np.float64, (2,)), ("mode", np.int64), ("max_boxes", np.int64),
    ("pieces", np.int64), ("window", np.int64), ("budget", np.int64),
    ("chain_cap", np.int64),
], align=True)


def step_params(**fields: Any) -> NDArray[np.void]:
    """A :data:`STEP_PARAMS` record (an array of one), every field given by name.

    Parameters
    ----------
    **fields
        One value per field of :data:`STEP_PARAMS` (numbers, or sequences of the field's
        length); unchecked, as the compiled step that reads them -- the constraint locator
        validates first.

    Returns
    -------
    numpy.ndarray
        Shape ``(1,)``, dtype :data:`STEP_PARAMS`.

    Raises
    ------
    ValueError
        If a field is missing or unknown.
    """
    names = set(STEP_PARAMS.names)
    if set(fields) != names:
        raise ValueError(f"fields must be exactly the fields of STEP_PARAMS; missing "
                         f"{sorted(names - set(fields))}, unknown {sorted(set(fields) - names)}")
    rec = np.zeros(1, dtype=STEP_PARAMS)
    for name, value in fields.items():
        rec[name][0] = value
    return rec


#: the integration modes of the ``mode`` field of :data:`STEP_PARAMS`
MODE_GREEDY, MODE_ALL, MODE_MAXIMAL = 0, 1, 2


# indices of the info vector returned by constraint_step
O_N_CONS = 0
O_N_INC = 1
O_ACCEPTED = 2
O_SWITCHED = 3
O_RECOVERED = 4
O_N_PRE = 5
O_ADDED = 6
O_CX = 7             # 3: the thesis' estimate
O_N_USED = 10
O_BEST = 11          # 3: the point filter's estimate
N_INFO = 14          # then one "used" flag and one "consistent" flag per percept


# ====================================================================== scalar helpers




@njit
def _grow(buf: Array, need: int) -> Array:
    """``buf`` itself if it holds ``need`` boxes, else a larger copy."""
    if need <= buf.shape[0]:
        return buf
    cap = max(need, 2 * buf.shape[0] + 16)
    out = np.empty((cap, 3, 2))
    out[:buf.shape[0]] = buf
    return out


@njit
def _push_wrapped(out: Array, n: int, x0: float, x1: float, y0: float, y1: float,
                  a0: float, a1: float) -> tuple[Array, int]:
    """Append the box ``[x0,x1] x [y0,y1] x [a0,a1]`` with its heading brought into
    [-pi, pi] (one box, or two if it crosses +-pi; the full circle if it is 2 pi wide) --
    :func:`worldmodel.localization.percept_constraints.wrap_alpha_boxes` for one box."""
    out = _grow(out, n + 2)
    if a1 - a0 >= TWO_PI:
        lo, hi, second = -PI, PI, False
        hi2 = 0.0
    else:
        shift = TWO_PI * math.floor((a0 + PI) / TWO_PI)
        lo1 = a0 - shift
        hi1 = a1 - shift
        lo = min(max(lo1, -PI), PI)
        hi = max(min(hi1, PI), lo)
        second = hi1 > PI
        hi2 = min(max(hi1 - TWO_PI, -PI), PI)
    out[n, 0, 0], out[n, 0, 1] = x0, x1
    out[n, 1, 0], out[n, 1, 1] = y0, y1
    out[n, 2, 0], out[n, 2, 1] = lo, hi
    n += 1
    if second:
        out[n, 0, 0], out[n, 0, 1] = x0, x1
        out[n, 1, 0], out[n, 1, 1] = y0, y1
        out[n, 2, 0], out[n, 2, 1] = -PI, hi2
        n += 1
    return out, n


@njit
def _vol(b: Array, i: int) -> float:
    return ((b[i, 0, 1] - b[i, 0, 0]) * (b[i, 1, 1] - b[i, 1, 0])
            * (b[i, 2, 1] - b[i, 2, 0]))


@njit
def _vol_reg(x0: float, x1: float, y0: float, y1: float, a0: float, a1: float) -> float:
    return (x1 - x0 + REG[0]) * (y1 - y0 + REG[1]) * (a1 - a0 + REG[2])


# ====================================================================== prediction


@njit
def predict_boxes(boxes: Array, n: int, dx: float, dy: float, da: float, lam: Array,
                  margin: Array, dlo: Array, dhi: Array) -> tuple[Array, int]:
    r"""The prediction of §4.2.1 for ``boxes[:n]``: move, enlarge, clip, wrap.

    Each box is moved with the robot-frame increment ``(dx, dy, da)`` by adding the exact
    ranges of ``r cos(alpha + phi)`` and ``r sin(alpha + phi)`` over its headings (the
    smallest box containing the moved box, (4.31)), rounded outwards; then enlarged about its
    centre by ``lam`` and ``margin`` ((4.33)/(4.34) corrected: never smaller than before),
    clipped to the carpet ``[dlo, dhi]`` in x and y (boxes that leave it are dropped) and
    brought into [-pi, pi] in the heading (boxes that cross +-pi are split).
    """
    out = np.empty((n + 8, 3, 2))
    m = 0
    r = math.hypot(dx, dy)
    phi = math.atan2(dy, dx)
    for i in range(n):
        x0, x1 = boxes[i, 0, 0], boxes[i, 0, 1]
        y0, y1 = boxes[i, 1, 0], boxes[i, 1, 1]
        a0, a1 = boxes[i, 2, 0], boxes[i, 2, 1]
        cmin, cmax = cos_range_scalar(a0 + phi, a1 + phi)
        smin, smax = cos_range_scalar(a0 + phi - HALF_PI, a1 + phi - HALF_PI)
        pad = PAD_ULPS * EPS * (abs(x0) + abs(x1) + abs(y0) + abs(y1) + r)
        pad_a = PAD_ULPS * EPS * (PI + abs(a0) + abs(a1) + abs(da))
        nx0 = x0 + r * cmin - pad
        nx1 = x1 + r * cmax + pad
        ny0 = y0 + r * smin - pad
        ny1 = y1 + r * smax + pad
        na0 = a0 + da - pad_a
        na1 = a1 + da + pad_a
        # enlarge about the centre (never below the moved box), plus the margin
        c, h = 0.5 * (nx0 + nx1), 0.5 * (nx1 - nx0) * lam[0]
        nx0, nx1 = min(nx0, c - h) - margin[0], max(nx1, c + h) + margin[0]
        c, h = 0.5 * (ny0 + ny1), 0.5 * (ny1 - ny0) * lam[1]
        ny0, ny1 = min(ny0, c - h) - margin[1], max(ny1, c + h) + margin[1]
        c, h = 0.5 * (na0 + na1), 0.5 * (na1 - na0) * lam[2]
        na0, na1 = min(na0, c - h) - margin[2], max(na1, c + h) + margin[2]
        nx0, nx1 = max(nx0, dlo[0]), min(nx1, dhi[0])
        ny0, ny1 = max(ny0, dlo[1]), min(ny1, dhi[1])
        if nx0 > nx1 or ny0 > ny1:
            continue
        out, m = _push_wrapped(out, m, nx0, nx1, ny0, ny1, na0, na1)
    return out, m


@njit
def step_margin(margin: Array, bound: Array, dx: float, dy: float, da: float) -> Array:
    r"""The prediction's additive enlargement for one odometry step, per axis (mm, mm, rad).

    ``margin`` plus a part that grows with the motion, as an odometry error does: with
    ``L = |(dx, dy)|`` and ``bound = (b_t, b_r, b_d)``, a robot-frame translation error of
    at most ``b_t L`` per axis is at most ``sqrt(2) b_t L`` per world axis whatever the
    heading, and the heading error is at most ``b_r |da| + b_d L``. (The Python twin is
    :func:`worldmodel.localization.constraint_locator.odometry_margin`.)
    """
    L = math.hypot(dx, dy)
    out = np.empty(3)
    out[0] = margin[0] + SQRT2 * bound[0] * L
    out[1] = margin[1] + SQRT2 * bound[0] * L
    out[2] = margin[2] + bound[1] * abs(da) + bound[2] * L
    return out


@njit
def enlarge_box_array(boxes: Array, n: int, lam: Array, margin: Array, dlo: Array, dhi: Array
                  ) -> tuple[Array, int]:
    """``increaseBoundaries`` of Algorithm 5: :func:`predict_boxes` without a motion."""
    return predict_boxes(boxes, n, 0.0, 0.0, 0.0, lam, margin, dlo, dhi)


# ====================================================================== percept covers


def line_table(field: object) -> Array:
    """The field's lines as one ``(L, 9)`` array for :func:`line_cover`.

    The columns are ``d, beta, t_min, t_max, nu_x, nu_y, eta_x, eta_y, axis_parallel``
    (exact unit axes for axis-parallel lines, as
    :func:`worldmodel.localization.percept_constraints.line_boxes` uses).

    Parameters
    ----------
    field : Field
        The field (:class:`worldmodel.core.field.Field`) whose ``lines`` are tabled; not
        validated.

    Returns
    -------
    numpy.ndarray, shape (L, 9)
        One C-contiguous float64 row per field line: ``d`` (mm), ``beta`` (rad), ``t_min``,
        ``t_max`` (mm), the unit vectors ``nu`` and ``eta``, and 1.0 for an axis-parallel
        line (else 0.0).
    """
    rows = []
    for ln in field.lines:  # type: ignore[attr-defined]
        nu, eta = np.asarray(ln.nu, float), np.asarray(ln.eta, float)
        straight = ln.is_axis_parallel
        if straight:
            nu, eta = np.round(nu), np.round(eta)
        rows.append([ln.d, ln.beta, ln.t_min, ln.t_max, nu[0], nu[1], eta[0], eta[1],
                     1.0 if straight else 0.0])
    return np.ascontiguousarray(np.array(rows, dtype=float).reshape(-1, 9))


@njit
def line_cover(d: float, beta: float, t_min: float, t_max: float, table: Array, pieces: int,
               eps_d: float, eps_b: float, eps_t: float, dlo: Array, dhi: Array,
               roi: Array, out: Array, n: int) -> tuple[Array, int, bool]:
    r"""Append the boxes of the line constraint (4.28)-(4.30) of the percept ``(d, beta,
    t_min, t_max)`` over all field lines (the union of
    :func:`worldmodel.localization.percept_constraints.line_boxes`), keeping only boxes that meet
    the region of interest ``roi`` (``[[x0, x1], [y0, y1]]``). The flag returned last says whether
    the full cover (without ``roi``) is non-empty.

    On side ``s = +-1`` of line ``L`` the positions form the rectangle ``s g_0 in [max(0,
    d - eps_d), d + eps_d]``, ``u in [t^L_min - t_min - eps_t, t^L_max - t_max + eps_t]``
    (``s = +1``) or ``[t_max + t^L_min - eps_t, t_min + t^L_max + eps_t]`` (``s = -1``); the
    heading is ``beta_L + s pi/2 - beta +- eps_b``. Oblique lines are cut into ``pieces``
    parts along the line, each replaced by its bounding box.
    """
    L = table.shape[0]
    smax = max(max(abs(dlo[0]), abs(dlo[1])), max(abs(dhi[0]), abs(dhi[1])))
    tmax_abs = 0.0
    dmax = 0.0
    for l in range(L):
        dmax = max(dmax, abs(table[l, 0]))
        tmax_abs = max(tmax_abs, max(abs(table[l, 2]), abs(table[l, 3])))
    scale = smax + dmax + tmax_abs + d + eps_d + abs(t_min) + abs(t_max) + eps_t
    pad = PAD_ULPS * EPS * scale
    pad_a = PAD_ULPS * EPS * PI
    g_hi = d + eps_d
    g_lo = max(0.0, d - eps_d)
    full_nonempty = False
    for si in range(2):
        s = 1.0 if si == 0 else -1.0
        if si == 0:
            ga, gb = g_lo, g_hi
        else:
            ga, gb = -g_hi, -g_lo
        for l in range(L):
            ld, lb, ltmin, ltmax = table[l, 0], table[l, 1], table[l, 2], table[l, 3]
            nux, nuy, etx, ety = table[l, 4], table[l, 5], table[l, 6], table[l, 7]
            if si == 0:
                u_lo = ltmin - t_min - eps_t
                u_hi = ltmax - t_max + eps_t
            else:
                u_lo = t_max + ltmin - eps_t
                u_hi = t_min + ltmax + eps_t
            if u_lo > u_hi:
                continue
            k = 1 if table[l, 8] > 0.5 else pieces
            c = lb + s * HALF_PI - beta
            a0 = c - eps_b - pad_a
            a1 = c + eps_b + pad_a
            for j in range(k):
                step = 1.0 / k                      # as numpy.linspace(0, 1, k + 1)
                ua = u_lo + (u_hi - u_lo) * (j * step) if j > 0 else u_lo
                ub = u_lo + (u_hi - u_lo) * ((j + 1) * step) if j + 1 < k else u_hi
                x0 = math.inf
                x1 = -math.inf
                y0 = math.inf
                y1 = -math.inf
                for gi in range(2):
                    g = ga if gi == 0 else gb
                    for ui in range(2):
                        u = ua if ui == 0 else ub
                        px = u * nux + (ld - g) * etx
                        py = u * nuy + (ld - g) * ety
                        x0, x1 = min(x0, px), max(x1, px)
                        y0, y1 = min(y0, py), max(y1, py)
                x0 = max(x0 - pad, dlo[0])
                x1 = min(x1 + pad, dhi[0])
                y0 = max(y0 - pad, dlo[1])
                y1 = min(y1 + pad, dhi[1])
                if x0 > x1 or y0 > y1:
                    continue
                full_nonempty = True
                if x0 > roi[0, 1] or roi[0, 0] > x1 or y0 > roi[1, 1] or roi[1, 0] > y1:
                    continue
                out, n = _push_wrapped(out, n, x0, x1, y0, y1, a0, a1)
    return out, n, full_nonempty


@njit
def landmark_cover(distance: float, bearing: float, colour: float, landmarks: Array,
                   eps_d: float, eps_b: float, cell: float, dlo: Array, dhi: Array,
                   roi: Array, out: Array, n: int) -> tuple[Array, int, bool]:
    r"""Append the cells covering the landmark constraint (4.12) ∩ (4.13) over every landmark
    of the percept's colour (:func:`worldmodel.localization.percept_constraints.landmark_boxes`),
    keeping only cells that meet ``roi``.

    The ring's bounding square, clipped to the carpet, is tiled into cells of side ``cell``
    (anchored at the square's corner, so the cells are those of the full cover); a cell is
    kept if its exact distance range to the landmark meets ``[d - eps_d, d + eps_d]``, and
    gets the heading interval ``[phi_min, phi_max] - beta +- eps_b`` of the directions from
    its points to the landmark (the full circle if it contains the landmark).

    Returns the buffer, the new count and whether the *full* cover (without ``roi``) is
    non-empty -- exactly when the ring meets the clipped square.
    """
    r_in = max(0.0, distance - eps_d)
    r_out = distance + eps_d
    pad_a = PAD_ULPS * EPS * PI
    hmax = max(abs(dhi[0]), abs(dhi[1]))
    full_nonempty = False
    for q in range(landmarks.shape[0]):
        if landmarks[q, 2] != colour:
            continue
        xp, yp = landmarks[q, 0], landmarks[q, 1]
        X0, X1 = max(xp - r_out, dlo[0]), min(xp + r_out, dhi[0])
        Y0, Y1 = max(yp - r_out, dlo[1]), min(yp + r_out, dhi[1])
        if X0 > X1 or Y0 > Y1:
            continue
        pad = PAD_ULPS * EPS * (r_out + abs(xp) + abs(yp) + hmax)
        # does the ring meet the clipped square at all (the full cover is then non-empty)?
        dxm = max(max(X0 - xp, xp - X1), 0.0)
        dym = max(max(Y0 - yp, yp - Y1), 0.0)
        dxM = max(abs(X0 - xp), abs(X1 - xp))
        dyM = max(abs(Y0 - yp), abs(Y1 - yp))
        if math.hypot(dxm, dym) <= r_out + pad and math.hypot(dxM, dyM) >= r_in - pad:
            full_nonempty = True
        else:
            continue
        nx = max(1, int(math.ceil((X1 - X0) / cell)))
        ny = max(1, int(math.ceil((Y1 - Y0) / cell)))
        # the cells that can meet the region of interest (checked exactly below)
        i0 = max(0, int(math.floor((roi[0, 0] - X0) / cell)) - 1)
        i1 = min(nx - 1, int(math.floor((roi[0, 1] - X0) / cell)) + 1)
        j0 = max(0, int(math.floor((roi[1, 0] - Y0) / cell)) - 1)
        j1 = min(ny - 1, int(math.floor((roi[1, 1] - Y0) / cell)) + 1)
        for j in range(j0, j1 + 1):
            yl = min(Y0 + cell * j, Y1)
            yh = Y1 if j == ny - 1 else min(Y0 + cell * (j + 1), Y1)
            if yl > roi[1, 1] or roi[1, 0] > yh:
                continue
            for i in range(i0, i1 + 1):
                xl = min(X0 + cell * i, X1)
                xh = X1 if i == nx - 1 else min(X0 + cell * (i + 1), X1)
                if xl > roi[0, 1] or roi[0, 0] > xh:
                    continue
                dx_min = max(max(xl - xp, xp - xh), 0.0)
                dy_min = max(max(yl - yp, yp - yh), 0.0)
                dx_max = max(abs(xl - xp), abs(xh - xp))
                dy_max = max(abs(yl - yp), abs(yh - yp))
                if math.hypot(dx_min, dy_min) > r_out + pad:
                    continue
                if math.hypot(dx_max, dy_max) < r_in - pad:
                    continue
                if xl <= xp <= xh and yl <= yp <= yh:
                    a0, a1 = -PI, PI
                else:
                    phi_c = math.atan2(yp - 0.5 * (yl + yh), xp - 0.5 * (xl + xh))
                    dmin = math.inf
                    dmax = -math.inf
                    for cx in (xl, xh):
                        for cy in (yl, yh):
                            dd = wrap_scalar(math.atan2(yp - cy, xp - cx) - phi_c)
                            dmin = min(dmin, dd)
                            dmax = max(dmax, dd)
                    a0 = phi_c + dmin - bearing - eps_b - pad_a
                    a1 = phi_c + dmax - bearing + eps_b + pad_a
                out, n = _push_wrapped(out, n, xl, xh, yl, yh, a0, a1)
    return out, n, full_nonempty


# ====================================================================== set operations


@njit
def meets(a: Array, na: int, b: Array, nb: int) -> bool:
    """Whether ``a[:na]`` and ``b[:nb]`` (closed boxes) intersect (early exit)."""
    for i in range(na):
        for j in range(nb):
            if (a[i, 0, 0] <= b[j, 0, 1] and b[j, 0, 0] <= a[i, 0, 1]
                    and a[i, 1, 0] <= b[j, 1, 1] and b[j, 1, 0] <= a[i, 1, 1]
                    and a[i, 2, 0] <= b[j, 2, 1] and b[j, 2, 0] <= a[i, 2, 1]):
                return True
    return False


@njit
def intersect(a: Array, na: int, b: Array, nb: int) -> tuple[Array, int]:
    """(3.28): the non-empty pairwise intersections of ``a[:na]`` and ``b[:nb]``, pairs in
    row-major order (as :meth:`worldmodel.constraints.intervals.BoxUnion.intersect`)."""
    m = 0
    for i in range(na):
        for j in range(nb):
            if (a[i, 0, 0] <= b[j, 0, 1] and b[j, 0, 0] <= a[i, 0, 1]
                    and a[i, 1, 0] <= b[j, 1, 1] and b[j, 1, 0] <= a[i, 1, 1]
                    and a[i, 2, 0] <= b[j, 2, 1] and b[j, 2, 0] <= a[i, 2, 1]):
                m += 1
    out = np.empty((max(m, 1), 3, 2))
    k = 0
    for i in range(na):
        for j in range(nb):
            lo0, hi0 = max(a[i, 0, 0], b[j, 0, 0]), min(a[i, 0, 1], b[j, 0, 1])
            if lo0 > hi0:
                continue
            lo1, hi1 = max(a[i, 1, 0], b[j, 1, 0]), min(a[i, 1, 1], b[j, 1, 1])
            if lo1 > hi1:
                continue
            lo2, hi2 = max(a[i, 2, 0], b[j, 2, 0]), min(a[i, 2, 1], b[j, 2, 1])
            if lo2 > hi2:
                continue
            out[k, 0, 0], out[k, 0, 1] = lo0, hi0
            out[k, 1, 0], out[k, 1, 1] = lo1, hi1
            out[k, 2, 0], out[k, 2, 1] = lo2, hi2
            k += 1
    return out, k


@njit
def _concat(a: Array, na: int, b: Array, nb: int) -> tuple[Array, int]:
    out = np.empty((max(na + nb, 1), 3, 2))
    out[:na] = a[:na]
    out[na:na + nb] = b[:nb]
    return out, na + nb


@njit
def sum_volume(b: Array, n: int) -> float:
    """Sum of the box volumes (overlaps counted repeatedly), ``BoxUnion.volume()``."""
    s = 0.0
    for i in range(n):
        s += _vol(b, i)
    return s


# ====================================================================== the box budget


@njit
def remove_contained(b: Array, n: int) -> tuple[Array, int]:
    """Drop boxes that lie inside another (of equal boxes the first is kept); the union is
    unchanged and the order of the kept boxes is kept.

    A sweep along x: boxes are visited by increasing lower x bound (ties: the wider, then the
    larger first, so a container is always kept before what it contains), and each is compared only
    with the kept boxes whose lower x bound is within the widest x extent of it -- the only ones
    that can contain it. O(n log n + n w) with w the number of boxes in such a window."""
    if n == 0:
        return b[:0].copy(), 0
    wmax = 0.0
    key = np.empty(n)
    for i in range(n):
        wmax = max(wmax, b[i, 0, 1] - b[i, 0, 0])
        key[i] = -_vol_reg(b[i, 0, 0], b[i, 0, 1], b[i, 1, 0], b[i, 1, 1], b[i, 2, 0],
                           b[i, 2, 1])
    # a container comes before what it contains: by lower x, then upper x (descending),
    # then volume (descending); stable sorts, so equal boxes keep their order
    order = np.argsort(key, kind="mergesort")
    for q in range(n):
        key[q] = -b[order[q], 0, 1]
    order = order[np.argsort(key, kind="mergesort")]
    for q in range(n):
        key[q] = b[order[q], 0, 0]
    order = order[np.argsort(key, kind="mergesort")]
    keep = np.empty(n, dtype=np.int64)
    nk = 0
    for oi in range(n):
        i = order[oi]
        inside = False
        reach = b[i, 0, 1] - wmax
        for kj in range(nk - 1, -1, -1):
            j = keep[kj]
            if b[j, 0, 0] < reach:
                break
            if (b[j, 0, 0] <= b[i, 0, 0] and b[i, 0, 1] <= b[j, 0, 1]
                    and b[j, 1, 0] <= b[i, 1, 0] and b[i, 1, 1] <= b[j, 1, 1]
                    and b[j, 2, 0] <= b[i, 2, 0] and b[i, 2, 1] <= b[j, 2, 1]):
                inside = True
                break
        if not inside:
            keep[nk] = i
            nk += 1
    keep_sorted = np.sort(keep[:nk])            # keep the original order
    out = np.empty((max(nk, 1), 3, 2))
    for k in range(nk):
        out[k] = b[keep_sorted[k]]
    return out, nk


@njit
def _merge_cost(b: Array, i: int, j: int) -> float:
    """Volume (regularised) that replacing boxes i and j by their hull adds to their union."""
    h = _vol_reg(min(b[i, 0, 0], b[j, 0, 0]), max(b[i, 0, 1], b[j, 0, 1]),
                 min(b[i, 1, 0], b[j, 1, 0]), max(b[i, 1, 1], b[j, 1, 1]),
                 min(b[i, 2, 0], b[j, 2, 0]), max(b[i, 2, 1], b[j, 2, 1]))
    vi = _vol_reg(b[i, 0, 0], b[i, 0, 1], b[i, 1, 0], b[i, 1, 1], b[i, 2, 0], b[i, 2, 1])
    vj = _vol_reg(b[j, 0, 0], b[j, 0, 1], b[j, 1, 0], b[j, 1, 1], b[j, 2, 0], b[j, 2, 1])
    x0, x1 = max(b[i, 0, 0], b[j, 0, 0]), min(b[i, 0, 1], b[j, 0, 1])
    y0, y1 = max(b[i, 1, 0], b[j, 1, 0]), min(b[i, 1, 1], b[j, 1, 1])
    a0, a1 = max(b[i, 2, 0], b[j, 2, 0]), min(b[i, 2, 1], b[j, 2, 1])
    inter = _vol_reg(x0, x1, y0, y1, a0, a1) if (x0 <= x1 and y0 <= y1 and a0 <= a1) else 0.0
    return h - vi - vj + inter


@njit
def _merge_cost_v(b: Array, i: int, j: int, vi: float, vj: float) -> float:
    """:func:`_merge_cost` with the two boxes' regularised volumes given."""
    h = _vol_reg(min(b[i, 0, 0], b[j, 0, 0]), max(b[i, 0, 1], b[j, 0, 1]),
                 min(b[i, 1, 0], b[j, 1, 0]), max(b[i, 1, 1], b[j, 1, 1]),
                 min(b[i, 2, 0], b[j, 2, 0]), max(b[i, 2, 1], b[j, 2, 1]))
    x0, x1 = max(b[i, 0, 0], b[j, 0, 0]), min(b[i, 0, 1], b[j, 0, 1])
    if x0 > x1:
        return h - vi - vj
    y0, y1 = max(b[i, 1, 0], b[j, 1, 0]), min(b[i, 1, 1], b[j, 1, 1])
    if y0 > y1:
        return h - vi - vj
    a0, a1 = max(b[i, 2, 0], b[j, 2, 0]), min(b[i, 2, 1], b[j, 2, 1])
    if a0 > a1:
        return h - vi - vj
    return h - vi - vj + _vol_reg(x0, x1, y0, y1, a0, a1)


@njit
def _absorb(b: Array, i: int, j: int) -> None:
    """Box ``i`` becomes the interval hull (3.40) of boxes ``i`` and ``j``."""
    for ax in range(3):
        b[i, ax, 0] = min(b[i, ax, 0], b[j, ax, 0])
        b[i, ax, 1] = max(b[i, ax, 1], b[j, ax, 1])


@njit
def _plain_added(b: Array, i: int, j: int) -> float:
    """The same in plain volume: ``|H(C, D)| - |C| - |D| + |C n D|``, an upper bound of what
    the merge adds to the union."""
    h = ((max(b[i, 0, 1], b[j, 0, 1]) - min(b[i, 0, 0], b[j, 0, 0]))
         * (max(b[i, 1, 1], b[j, 1, 1]) - min(b[i, 1, 0], b[j, 1, 0]))
         * (max(b[i, 2, 1], b[j, 2, 1]) - min(b[i, 2, 0], b[j, 2, 0])))
    x = max(0.0, min(b[i, 0, 1], b[j, 0, 1]) - max(b[i, 0, 0], b[j, 0, 0]))
    y = max(0.0, min(b[i, 1, 1], b[j, 1, 1]) - max(b[i, 1, 0], b[j, 1, 0]))
    a = max(0.0, min(b[i, 2, 1], b[j, 2, 1]) - max(b[i, 2, 0], b[j, 2, 0]))
    return max(0.0, h - _vol(b, i) - _vol(b, j) + x * y * a)


@njit
def _morton(x: float, y: float, x0: float, y0: float, sx: float, sy: float) -> int:
    """Interleaved bits of the 16-bit grid coordinates of ``(x, y)`` (a Z-order key: boxes
    whose keys are close are mostly close on the field)."""
    ix = int(min(max((x - x0) * sx, 0.0), 65535.0))
    iy = int(min(max((y - y0) * sy, 0.0), 65535.0))
    key = 0
    for bit in range(16):
        key |= ((ix >> bit) & 1) << (2 * bit)
        key |= ((iy >> bit) & 1) << (2 * bit + 1)
    return key


@njit
def _merge_round(b: Array, m: int, target: int, window: int) -> tuple[Array, int, float]:
    """One coarse round of the budget for large unions: every box finds its cheapest partner
    among its ``window`` neighbours on each side in Z-order of the box centres, and pairs of
    boxes that are each other's cheapest partner are merged (cheapest first, down to
    ``target`` boxes). Mutual cheapest pairs are what exact agglomeration would merge first;
    a round costs O(m window) plus a sort of the keys."""
    x0 = y0 = math.inf
    x1 = y1 = -math.inf
    for i in range(m):
        cx, cy = 0.5 * (b[i, 0, 0] + b[i, 0, 1]), 0.5 * (b[i, 1, 0] + b[i, 1, 1])
        x0, x1, y0, y1 = min(x0, cx), max(x1, cx), min(y0, cy), max(y1, cy)
    sx = 65535.0 / max(x1 - x0, 1e-9)
    sy = 65535.0 / max(y1 - y0, 1e-9)
    keys = np.empty(m, dtype=np.int64)
    for i in range(m):
        keys[i] = _morton(0.5 * (b[i, 0, 0] + b[i, 0, 1]), 0.5 * (b[i, 1, 0] + b[i, 1, 1]),
                          x0, y0, sx, sy)
    order = np.argsort(keys)
    best = np.full(m, -1, dtype=np.int64)
    bestc = np.full(m, math.inf)
    for a in range(m):
        i = order[a]
        for c in range(a + 1, min(a + 1 + window, m)):
            j = order[c]
            cost = _merge_cost(b, i, j)
            if cost < bestc[i]:
                bestc[i], best[i] = cost, j
            if cost < bestc[j]:
                bestc[j], best[j] = cost, i
    # mutual cheapest pairs, cheapest first
    pairs = np.empty(m, dtype=np.int64)
    npairs = 0
    for i in range(m):
        j = best[i]
        if j > i and best[j] == i:
            pairs[npairs] = i
            npairs += 1
    if m - npairs < target:                       # more than needed: keep the cheapest
        sel = np.argsort(bestc[pairs[:npairs]])
        keep = m - target
        chosen = np.empty(keep, dtype=np.int64)
        for q in range(keep):
            chosen[q] = pairs[sel[q]]
        pairs, npairs = chosen, keep
    alive = np.ones(m, dtype=np.bool_)
    added = 0.0
    for q in range(npairs):
        i = pairs[q]
        j = best[i]
        added += _plain_added(b, i, j)
        _absorb(b, i, j)
        alive[j] = False
    count = m - npairs
    out = np.empty((max(count, 1), 3, 2))
    k = 0
    for i in range(m):
        if alive[i]:
            out[k] = b[i]
            k += 1
    return out, count, added


@njit
def reduce_box_array(boxes: Array, n: int, max_boxes: int) -> tuple[Array, int, float]:
    r"""Keep a union within ``max_boxes`` boxes, conservatively, adding little volume.

    Boxes contained in others are dropped (the union is unchanged). Then, while there are
    too many, the two boxes whose interval hull ``H_I(C, D)`` (3.40) adds the least
    (regularised) volume ``|H| - |C| - |D| + |C n D|`` are replaced by the hull -- merges are
    ranked by what they *add*, measured on the boxes as they are, so one merge never licenses
    the next (the cascade of a growing hull checked against (3.41)). Nearest partners are
    kept per box in a cost matrix, so a merge costs O(n). A union of more than ``1.5 max_boxes``
    boxes is first brought down to that size by coarse rounds (``_merge_round``: the same cost,
    partners among the Z-order neighbours), so that large unions cost O(n log n), not O(n^2).

    Returns the boxes, their number and the plain volume the merges added (an upper bound of
    the growth of the union).
    """
    added = 0.0
    coarse = max(max_boxes + 8, (3 * max_boxes) // 2)
    boxes, n = remove_contained(boxes, n)
    if n <= max_boxes:
        return boxes, n, added
    if n > coarse:
        b = boxes[:n].copy()
        m = n
        while m > coarse:
            b, m2, a = _merge_round(b, m, coarse, 16)
            added += a
            if m2 == m:
                break
            m = m2
        boxes, n = b, m
    b, m = remove_contained(boxes, n)
    if m <= max_boxes:
        return b, m, added
    # exact agglomeration on a cost matrix: C[i, j] is what merging i and j adds
    vr = np.empty(m)
    for i in range(m):
        vr[i] = _vol_reg(b[i, 0, 0], b[i, 0, 1], b[i, 1, 0], b[i, 1, 1], b[i, 2, 0], b[i, 2, 1])
    C = np.empty((m, m))
    for i in range(m):
        C[i, i] = math.inf
        for j in range(i + 1, m):
            C[i, j] = C[j, i] = _merge_cost_v(b, i, j, vr[i], vr[j])
    alive = np.ones(m, dtype=np.bool_)
    rowmin = np.empty(m)
    rowarg = np.empty(m, dtype=np.int64)
    for i in range(m):
        k = np.argmin(C[i])
        rowmin[i], rowarg[i] = C[i, k], k
    count = m
    while count > max_boxes:
        i = -1
        ci = math.inf
        for k in range(m):
            if alive[k] and rowmin[k] < ci:
                ci, i = rowmin[k], k
        j = rowarg[i]
        added += _plain_added(b, i, j)
        _absorb(b, i, j)
        vr[i] = _vol_reg(b[i, 0, 0], b[i, 0, 1], b[i, 1, 0], b[i, 1, 1], b[i, 2, 0], b[i, 2, 1])
        alive[j] = False
        count -= 1
        for k in range(m):
            C[j, k] = C[k, j] = math.inf
        rowmin[i], rowarg[i] = math.inf, i
        for k in range(m):
            if not alive[k] or k == i:
                continue
            c = _merge_cost_v(b, i, k, vr[i], vr[k])
            C[i, k] = C[k, i] = c
            if c < rowmin[i]:
                rowmin[i], rowarg[i] = c, k
        for k in range(m):
            if not alive[k] or k == i:
                continue
            if rowarg[k] == i or rowarg[k] == j:
                q = np.argmin(C[k])                  # rescan the stored row, no new costs
                rowmin[k], rowarg[k] = C[k, q], q
            elif C[k, i] < rowmin[k]:
                rowmin[k], rowarg[k] = C[k, i], i
    out = np.empty((max_boxes, 3, 2))
    k = 0
    for i in range(m):
        if alive[i]:
            out[k] = b[i]
            k += 1
    return out, k, added


# ====================================================================== components, estimate


@njit
def _find(parent: NDArray[np.int64], i: int) -> int:
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit
def component_labels(b: Array, n: int) -> NDArray[np.int64]:
    """Component label (the smallest box index of its component) of each of ``b[:n]``:
    closed boxes that touch are connected, and headings are periodic (a box ending at +pi
    touches one starting at -pi)."""
    parent = np.arange(n)
    tol = 1e-9
    for i in range(n):
        for j in range(i + 1, n):
            if not (b[i, 0, 0] <= b[j, 0, 1] and b[j, 0, 0] <= b[i, 0, 1]
                    and b[i, 1, 0] <= b[j, 1, 1] and b[j, 1, 0] <= b[i, 1, 1]):
                continue
            ov = b[i, 2, 0] <= b[j, 2, 1] and b[j, 2, 0] <= b[i, 2, 1]
            wrap = ((b[i, 2, 1] >= PI - tol and b[j, 2, 0] <= -PI + tol)
                    or (b[j, 2, 1] >= PI - tol and b[i, 2, 0] <= -PI + tol))
            if ov or wrap:
                ri, rj = _find(parent, i), _find(parent, j)
                if ri != rj:
                    parent[max(ri, rj)] = min(ri, rj)
    for i in range(n):
        parent[i] = _find(parent, i)
    return parent


@njit
def _circular_hull_centre(b: Array, idx: NDArray[np.int64], w: Array) -> float:
    """Centre of the heading interval covered by the boxes ``idx`` (a connected set on the
    circle), as :func:`worldmodel.localization.constraint_locator._circular_hull_centre`."""
    m = idx.shape[0]
    wmax = -1.0
    kmax = 0
    full = False
    for q in range(m):
        wd = b[idx[q], 2, 1] - b[idx[q], 2, 0]
        if wd >= TWO_PI - 1e-9:
            full = True
        if wd > wmax:
            wmax, kmax = wd, q
    if full:
        s = 0.0
        sw = 0.0
        for q in range(m):
            s += w[q] * 0.5 * (b[idx[q], 2, 0] + b[idx[q], 2, 1])
            sw += w[q]
        return wrap_scalar(s / sw)
    ref = 0.5 * (b[idx[kmax], 2, 0] + b[idx[kmax], 2, 1])
    lo = math.inf
    hi = -math.inf
    for q in range(m):
        mid = 0.5 * (b[idx[q], 2, 0] + b[idx[q], 2, 1])
        shift = float(round((mid - ref) / TWO_PI)) * TWO_PI
        lo = min(lo, b[idx[q], 2, 0] - shift)
        hi = max(hi, b[idx[q], 2, 1] - shift)
    if hi - lo >= TWO_PI:
        return wrap_scalar(ref)
    return wrap_scalar(0.5 * (lo + hi))


@njit
def centre_estimate(b: Array, n: int) -> tuple[float, float, float, Array]:
    r"""The estimate of §4.2.4: the centre of the bounding box of the largest connected
    component (by the sum of its boxes' volumes, widths floored at 1e-12), the heading taken
    on the circle. Also returns that component's ``(3, 2)`` hull (heading unwrapped about
    the centre)."""
    lab = component_labels(b, n)
    vol = np.empty(n)
    for i in range(n):
        vol[i] = (max(b[i, 0, 1] - b[i, 0, 0], 1e-12) * max(b[i, 1, 1] - b[i, 1, 0], 1e-12)
                  * max(b[i, 2, 1] - b[i, 2, 0], 1e-12))
    tot = np.zeros(n)
    for i in range(n):
        tot[lab[i]] += vol[i]
    best = 0
    for i in range(n):
        if tot[i] > tot[best]:
            best = i
    cnt = 0
    for i in range(n):
        if lab[i] == best:
            cnt += 1
    idx = np.empty(cnt, dtype=np.int64)
    w = np.empty(cnt)
    k = 0
    hull = np.empty((3, 2))
    hull[:, 0] = math.inf
    hull[:, 1] = -math.inf
    for i in range(n):
        if lab[i] == best:
            idx[k] = i
            w[k] = vol[i]
            k += 1
            for ax in range(2):
                hull[ax, 0] = min(hull[ax, 0], b[i, ax, 0])
                hull[ax, 1] = max(hull[ax, 1], b[i, ax, 1])
    a = _circular_hull_centre(b, idx, w)
    # heading extent about the centre (unwrapped)
    alo = math.inf
    ahi = -math.inf
    for q in range(cnt):
        i = idx[q]
        mid = 0.5 * (b[i, 2, 0] + b[i, 2, 1])
        shift = float(round((mid - a) / TWO_PI)) * TWO_PI
        alo = min(alo, b[i, 2, 0] - shift)
        ahi = max(ahi, b[i, 2, 1] - shift)
    hull[2, 0], hull[2, 1] = alo, ahi
    return 0.5 * (hull[0, 0] + hull[0, 1]), 0.5 * (hull[1, 0] + hull[1, 1]), a, hull


@njit
def contains_pose(b: Array, n: int, x: float, y: float, a: float) -> bool:
    """Whether the union contains the pose, the heading taken modulo 2 pi."""
    for i in range(n):
        if not (b[i, 0, 0] <= x <= b[i, 0, 1] and b[i, 1, 0] <= y <= b[i, 1, 1]):
            continue
        for k in range(-1, 2):
            aa = a + k * TWO_PI
            if b[i, 2, 0] <= aa <= b[i, 2, 1]:
                return True
    return False


# ====================================================================== the point filter


@njit
def _mat3_inv(P: Array) -> Array:
    a, b, c = P[0, 0], P[0, 1], P[0, 2]
    d, e, f = P[1, 0], P[1, 1], P[1, 2]
    g, h, i = P[2, 0], P[2, 1], P[2, 2]
    A = e * i - f * h
    B = -(d * i - f * g)
    C = d * h - e * g
    det = a * A + b * B + c * C
    out = np.empty((3, 3))
    out[0, 0], out[1, 0], out[2, 0] = A / det, B / det, C / det
    out[0, 1] = -(b * i - c * h) / det
    out[1, 1] = (a * i - c * g) / det
    out[2, 1] = -(a * h - b * g) / det
    out[0, 2] = (b * f - c * e) / det
    out[1, 2] = -(a * f - c * d) / det
    out[2, 2] = (a * e - b * d) / det
    return out


@njit
def _quad3(v0: float, v1: float, v2: float, M: Array) -> float:
    """``v^T M v`` for a 3-vector."""
    return (v0 * (M[0, 0] * v0 + M[0, 1] * v1 + M[0, 2] * v2)
            + v1 * (M[1, 0] * v0 + M[1, 1] * v1 + M[1, 2] * v2)
            + v2 * (M[2, 0] * v0 + M[2, 1] * v1 + M[2, 2] * v2))


@njit
def _ekf_update(m: Array, P: Array, H: Array, r: Array, R: Array) -> float:
    """One EKF update with a 2-d measurement (``H`` 2x3, residual ``r``, noise ``R`` 2x2),
    in place (Joseph form, so ``P`` stays symmetric and positive semi-definite); returns the
    squared Mahalanobis norm of the residual."""
    PH = np.zeros((3, 2))
    for a in range(3):
        for c in range(2):
            PH[a, c] = P[a, 0] * H[c, 0] + P[a, 1] * H[c, 1] + P[a, 2] * H[c, 2]
    S = np.empty((2, 2))
    for a in range(2):
        for c in range(2):
            S[a, c] = H[a, 0] * PH[0, c] + H[a, 1] * PH[1, c] + H[a, 2] * PH[2, c] + R[a, c]
    det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
    if not det > 0.0:
        return math.inf
    Si = np.empty((2, 2))
    Si[0, 0], Si[1, 1] = S[1, 1] / det, S[0, 0] / det
    Si[0, 1], Si[1, 0] = -S[0, 1] / det, -S[1, 0] / det
    K = np.empty((3, 2))
    for a in range(3):
        for c in range(2):
            K[a, c] = PH[a, 0] * Si[0, c] + PH[a, 1] * Si[1, c]
    d2 = r[0] * (Si[0, 0] * r[0] + Si[0, 1] * r[1]) + r[1] * (Si[1, 0] * r[0] + Si[1, 1] * r[1])
    m[0] += K[0, 0] * r[0] + K[0, 1] * r[1]
    m[1] += K[1, 0] * r[0] + K[1, 1] * r[1]
    m[2] = wrap_scalar(m[2] + K[2, 0] * r[0] + K[2, 1] * r[1])
    A = np.eye(3)                                  # I - K H
    for a in range(3):
        for c in range(3):
            A[a, c] -= K[a, 0] * H[0, c] + K[a, 1] * H[1, c]
    AP = np.zeros((3, 3))
    for a in range(3):
        for c in range(3):
            AP[a, c] = A[a, 0] * P[0, c] + A[a, 1] * P[1, c] + A[a, 2] * P[2, c]
    for a in range(3):
        for c in range(a, 3):
            v = AP[a, 0] * A[c, 0] + AP[a, 1] * A[c, 1] + AP[a, 2] * A[c, 2]
            for e in range(2):
                for f in range(2):
                    v += K[a, e] * R[e, f] * K[c, f]
            P[a, c] = v
            P[c, a] = v
    return d2


@njit
def _line_residual(m: Array, row: Array, table: Array, sig_d: float, sig_b: float,
                   eps_t: float, sig_t: float) -> tuple[float, int, float]:
    """The field line that explains the line percept ``row`` best at pose ``m``: returns its
    normalised squared residual (distance, direction, and how far the seen ends stick out
    of the line by more than ``eps_t``), its index and its side ``s``."""
    d, beta, t0, t1 = row[1], row[2], row[3], row[4]
    best = math.inf
    bl = -1
    bs = 1.0
    for l in range(table.shape[0]):
        ld, lb = table[l, 0], table[l, 1]
        nux, nuy, etx, ety = table[l, 4], table[l, 5], table[l, 6], table[l, 7]
        g0 = ld - (etx * m[0] + ety * m[1])
        s = 1.0 if g0 >= 0 else -1.0
        u = nux * m[0] + nuy * m[1]
        a_ = s * (table[l, 2] - u)
        b_ = s * (table[l, 3] - u)
        tl0, tl1 = min(a_, b_), max(a_, b_)
        rd = (d - abs(g0)) / sig_d
        rb = wrap_scalar(beta - (lb + s * HALF_PI - m[2])) / sig_b
        out0 = max(0.0, (tl0 - eps_t) - t0) / sig_t
        out1 = max(0.0, t1 - (tl1 + eps_t)) / sig_t
        c = rd * rd + rb * rb + out0 * out0 + out1 * out1
        if c < best:
            best, bl, bs = c, l, s
    return best, bl, bs


@njit
def point_filter(state: Array, boxes: Array, nb: int, dx: float, dy: float, da: float,
                 percepts: Array, used: NDArray[np.bool_], table: Array, landmarks: Array,
                 params: Any, restart: bool, centre: Array, hull: Array
                 ) -> tuple[float, float, float]:
    r"""A best point inside the constraint (beyond the thesis, which leaves this open, §4.4).

    ``state`` holds ``(initialised, m_x, m_y, m_alpha, P (9 entries))``: a pose and its
    covariance, updated in place. Per step:

    1. *predict* the pose with the odometry (the composition ``m @ o`` and its Jacobian;
       motion noise as the particle filter's
       :class:`~worldmodel.localization.particle_filter.MotionNoise`);
    2. *restart* at the thesis' estimate (covariance from the component's size) if the
       belief was reset or the predicted pose lies outside the belief by more than the gate,
       or the belief is still wide;
    3. *update* with every percept the constraint integration used: a line is matched to the
       field line that explains it best (``_line_residual``), a landmark to the nearest
       landmark of its colour; the residuals of distance and direction are weighted with
       ``sigma = eps / k`` (``k`` the tolerance factor), outliers beyond the chi^2 gate are
       skipped (an extended Kalman filter, sequential updates, Joseph form);
    4. *project* the pose into the constraint: if it left the belief, it is moved to the
       nearest point of the nearest box (Mahalanobis distance).

    ``centre`` and ``hull`` are the thesis' estimate and its component's hull
    (:func:`centre_estimate`). Returns the estimate ``(x, y, alpha)``.
    """
    k_sig = params.k_sigma
    tol = params.tolerances
    sig_d_a, sig_d_b = tol[0] / k_sig, tol[1] / k_sig
    sig_b = tol[2] / k_sig
    eps_t = tol[3]
    sig_t = eps_t / k_sig
    sig_ld_a, sig_ld_b = tol[4] / k_sig, tol[5] / k_sig
    sig_lb = tol[6] / k_sig
    gate = params.gate
    m = state[1:4].copy()
    P = state[4:13].copy().reshape(3, 3)
    cx, cy, ca = centre[0], centre[1], centre[2]
    width = params.restart_width
    wide = ((hull[0, 1] - hull[0, 0]) > width[0] or (hull[1, 1] - hull[1, 0]) > width[0]
            or (hull[2, 1] - hull[2, 0]) > width[1])
    init = state[0] > 0.5 and not restart and not wide
    if init:
        # 1. predict: m @ o, P <- F P F^T + G Q G^T
        c, s = math.cos(m[2]), math.sin(m[2])
        F = np.eye(3)
        F[0, 2] = -s * dx - c * dy
        F[1, 2] = c * dx - s * dy
        m[0] += c * dx - s * dy
        m[1] += s * dx + c * dy
        m[2] = wrap_scalar(m[2] + da)
        dist = math.hypot(dx, dy)
        mo = params.motion
        q_xy = mo[0] / math.sqrt(3.0) + mo[2] * dist
        q_a = mo[1] / math.sqrt(3.0) + mo[3] * abs(da) + mo[4] * dist
        FP = np.zeros((3, 3))
        for a in range(3):
            for b_ in range(3):
                FP[a, b_] = F[a, 0] * P[0, b_] + F[a, 1] * P[1, b_] + F[a, 2] * P[2, b_]
        Pn = np.zeros((3, 3))
        for a in range(3):
            for b_ in range(3):
                Pn[a, b_] = FP[a, 0] * F[b_, 0] + FP[a, 1] * F[b_, 1] + FP[a, 2] * F[b_, 2]
        Pn[0, 0] += q_xy * q_xy
        Pn[1, 1] += q_xy * q_xy
        Pn[2, 2] += q_a * q_a
        P = Pn
        # 2. outside the belief by more than the gate?
        Pi = _mat3_inv(P)
        dmin = math.inf
        for i in range(nb):
            v0 = min(max(m[0], boxes[i, 0, 0]), boxes[i, 0, 1]) - m[0]
            v1 = min(max(m[1], boxes[i, 1, 0]), boxes[i, 1, 1]) - m[1]
            best_a = math.inf
            for k in range(-1, 2):
                aa = m[2] + k * TWO_PI
                da_ = min(max(aa, boxes[i, 2, 0]), boxes[i, 2, 1]) - aa
                if abs(da_) < abs(best_a):
                    best_a = da_
            dmin = min(dmin, _quad3(v0, v1, best_a, Pi))
        if dmin > 3.0 * gate:
            init = False
    if not init:
        m[0], m[1], m[2] = cx, cy, ca
        P = np.zeros((3, 3))
        for ax in range(3):
            half = 0.5 * (hull[ax, 1] - hull[ax, 0])
            P[ax, ax] = max(half, 10.0 if ax < 2 else 0.01) ** 2 / 3.0
        state[0] = 1.0
    # 3. update with the percepts the integration used
    H = np.zeros((2, 3))
    r = np.zeros(2)
    R = np.zeros((2, 2))
    for q in range(percepts.shape[0]):
        if not used[q]:
            continue
        row = percepts[q]
        if row[0] < 0.5:                             # a line
            sd = sig_d_a + sig_d_b * row[1]
            c2, l, s = _line_residual(m, row, table, sd, sig_b, eps_t, sig_t)
            if l < 0 or c2 > gate:
                continue
            etx, ety = table[l, 6], table[l, 7]
            g0 = table[l, 0] - (etx * m[0] + ety * m[1])
            H[0, 0], H[0, 1], H[0, 2] = -s * etx, -s * ety, 0.0
            H[1, 0], H[1, 1], H[1, 2] = 0.0, 0.0, -1.0
            r[0] = row[1] - abs(g0)
            r[1] = wrap_scalar(row[2] - (table[l, 1] + s * HALF_PI - m[2]))
            R[0, 0], R[1, 1] = sd * sd, sig_b * sig_b
        else:                                        # a landmark
            sd = sig_ld_a + sig_ld_b * row[1]
            best = math.inf
            bx, by = 0.0, 0.0
            for j in range(landmarks.shape[0]):
                if landmarks[j, 2] != row[3]:
                    continue
                ddx, ddy = landmarks[j, 0] - m[0], landmarks[j, 1] - m[1]
                rr = math.hypot(ddx, ddy)
                e_d = (row[1] - rr) / sd
                e_b = wrap_scalar(row[2] - (math.atan2(ddy, ddx) - m[2])) / sig_lb
                c2 = e_d * e_d + e_b * e_b
                if c2 < best:
                    best, bx, by = c2, landmarks[j, 0], landmarks[j, 1]
            if best > gate:
                continue
            ddx, ddy = bx - m[0], by - m[1]
            rr2 = max(ddx * ddx + ddy * ddy, 1.0)
            rr = math.sqrt(rr2)
            H[0, 0], H[0, 1], H[0, 2] = -ddx / rr, -ddy / rr, 0.0
            H[1, 0], H[1, 1], H[1, 2] = ddy / rr2, -ddx / rr2, -1.0
            r[0] = row[1] - rr
            r[1] = wrap_scalar(row[2] - (math.atan2(ddy, ddx) - m[2]))
            R[0, 0], R[1, 1] = sd * sd, sig_lb * sig_lb
        _ekf_update(m, P, H, r, R)
    # 4. project into the belief
    if not contains_pose(boxes, nb, m[0], m[1], m[2]):
        Pi = _mat3_inv(P)
        dmin = math.inf
        best_p = np.empty(3)
        for i in range(nb):
            p = np.empty(3)
            p[0] = min(max(m[0], boxes[i, 0, 0]), boxes[i, 0, 1])
            p[1] = min(max(m[1], boxes[i, 1, 0]), boxes[i, 1, 1])
            best_a = math.inf
            pa = m[2]
            for k in range(-1, 2):
                aa = m[2] + k * TWO_PI
                ca_ = min(max(aa, boxes[i, 2, 0]), boxes[i, 2, 1])
                if abs(ca_ - aa) < abs(best_a):
                    best_a, pa = ca_ - aa, ca_
            p[2] = pa
            dd = _quad3(p[0] - m[0], p[1] - m[1], best_a, Pi)
            if dd < dmin:
                dmin = dd
                best_p[:] = p
        m[0], m[1], m[2] = best_p[0], best_p[1], wrap_scalar(best_p[2])
    state[1:4] = m
    state[4:13] = P.reshape(9)
    return m[0], m[1], m[2]


# ====================================================================== one locator step


@njit
def _percept_cover(row: Array, table: Array, landmarks: Array, params: Any,
                   roi: Array) -> tuple[Array, int, bool]:
    """The box cover of one packed percept (line or landmark) within ``roi``; the flag says
    whether the full cover is non-empty."""
    dlo, dhi, tol = params.domain_lo, params.domain_hi, params.tolerances
    buf = np.empty((64, 3, 2))
    if row[0] < 0.5:
        eps_d = tol[0] + tol[1] * row[1]
        return line_cover(row[1], row[2], row[3], row[4], table, params.pieces, eps_d,
                          tol[2], tol[3], dlo, dhi, roi, buf, 0)
    eps_d = tol[4] + tol[5] * row[1]
    return landmark_cover(row[1], row[2], row[3], landmarks, eps_d, tol[6],
                          params.landmark_cell, dlo, dhi, roi, buf, 0)


@njit
def _chain(s: Array, ns: int, c: Array, nc: int, cap: int, keep: int) -> tuple[Array, int]:
    """``s n c``, reduced to ``keep`` boxes when it has more than ``cap`` (conservative)."""
    t, nt = intersect(s, ns, c, nc)
    if nt > cap:
        t, nt, _ = reduce_box_array(t, nt, keep)
    return t, nt


@njit
def _integrate_greedy(pred: Array, npred: int, cov: Array, start: NDArray[np.int64],
                      counts: NDArray[np.int64], nonempty: NDArray[np.bool_],
                      used: NDArray[np.bool_], cap: int, keep: int) -> tuple[Array, int, bool]:
    """Algorithm 4 (greedy): intersect the percepts in turn, each one that leaves the running
    intersection non-empty; ``used`` marks them. Returns the belief and whether any percept
    (or none was non-empty) was taken."""
    new, nnew = pred, npred
    any_used, n_ne = False, 0
    for q in range(start.shape[0]):
        if not nonempty[q]:
            continue
        n_ne += 1
        t, nt = _chain(new, nnew, cov[start[q]:start[q] + counts[q]], counts[q], cap, keep)
        if nt > 0:
            new, nnew = t, nt
            used[q] = True
            any_used = True
    return new, nnew, any_used or n_ne == 0


@njit
def _integrate_all(pred: Array, npred: int, cov: Array, start: NDArray[np.int64],
                   counts: NDArray[np.int64], nonempty: NDArray[np.bool_],
                   used: NDArray[np.bool_], cap: int, keep: int) -> tuple[Array, int, bool]:
    """Algorithm 5 as printed: the intersection of all non-empty percepts, or nothing (found
    False) if it is empty."""
    s, ns = pred, npred
    for q in range(start.shape[0]):
        if not nonempty[q]:
            continue
        s, ns = _chain(s, ns, cov[start[q]:start[q] + counts[q]], counts[q], cap, keep)
        if ns == 0:
            return pred, npred, False
    for q in range(start.shape[0]):
        used[q] = nonempty[q]
    return s, ns, True


@njit
def _integrate_maximal(pred: Array, npred: int, cov: Array, start: NDArray[np.int64],
                       counts: NDArray[np.int64], consistent: NDArray[np.bool_],
                       used: NDArray[np.bool_], cap: int, keep: int, budget: int
                       ) -> tuple[Array, int, bool]:
    """Algorithm 5 with the maximal consistent subset: of the largest subsets of the
    consistent percepts whose intersection is non-empty, the one of least volume; past the
    ``budget`` of intersections, greedy over the consistent percepts."""
    P = start.shape[0]
    idx = np.empty(P, dtype=np.int64)
    ni = 0
    for q in range(P):
        if consistent[q]:
            idx[ni] = q
            ni += 1
    calls = 0
    over = False
    for size in range(ni, 0, -1):
        best_vol = math.inf
        best_mask = np.zeros(P, dtype=np.bool_)
        best_s = pred
        best_n = 0
        have = False
        comb = np.arange(size)               # subsets of `size` of idx[:ni], lexicographic
        while True:
            s, ns = pred, npred
            for t in range(size):
                q = idx[comb[t]]
                s, ns = _chain(s, ns, cov[start[q]:start[q] + counts[q]], counts[q], cap, keep)
                calls += 1
                if ns == 0:
                    break
            if ns > 0:
                vol = sum_volume(s, ns)
                if not have or vol < best_vol:
                    have = True
                    best_vol, best_s, best_n = vol, s, ns
                    best_mask[:] = False
                    for t in range(size):
                        best_mask[idx[comb[t]]] = True
            if calls > budget:
                over = True
                break
            t = size - 1                     # the next combination
            while t >= 0 and comb[t] == ni - size + t:
                t -= 1
            if t < 0:
                break
            comb[t] += 1
            for u in range(t + 1, size):
                comb[u] = comb[u - 1] + 1
        if have:
            used[:] = best_mask
            return best_s, best_n, True
        if over:
            break
    s, ns = pred, npred                      # greedy over the consistent ones
    anyu = False
    for t in range(ni):
        q = idx[t]
        tt, nt = _chain(s, ns, cov[start[q]:start[q] + counts[q]], counts[q], cap, keep)
        if nt > 0:
            s, ns = tt, nt
            used[q] = True
            anyu = True
    return s, ns, anyu


@njit
def _idr_switch(new: Array, nnew: int, percepts: Array, table: Array, landmarks: Array,
                params: Any, nonempty: NDArray[np.bool_],
                consistent: NDArray[np.bool_], history: NDArray[np.int64], cap: int,
                keep: int) -> tuple[Array, int, bool, int, int]:
    """The inconsistent data ratio (4.35) over the window, and the switch of §4.2.3: if it
    exceeds the threshold, the place the inconsistent percepts point to is added to the
    belief (and the window cleared). Returns the belief, whether it switched and the frame's
    counts (consistent, inconsistent)."""
    P = percepts.shape[0]
    dlo, dhi = params.domain_lo, params.domain_hi
    n_c = 0
    n_i = 0
    for q in range(P):
        if nonempty[q]:
            if consistent[q]:
                n_c += 1
            else:
                n_i += 1
    W = history.shape[0]
    for w in range(W - 1):
        history[w, 0], history[w, 1] = history[w + 1, 0], history[w + 1, 1]
    history[W - 1, 0], history[W - 1, 1] = n_i, n_c
    si = 0
    sc = 0
    for w in range(W):
        if history[w, 0] >= 0:
            si += history[w, 0]
            sc += history[w, 1]
    if sc == 0:
        widr = math.inf if si > 0 else 0.0
    else:
        widr = si / sc
    switched = False
    if widr > params.idr_threshold and n_i > 0:
        full_roi = np.empty((2, 2))
        full_roi[0, 0], full_roi[0, 1] = dlo[0], dhi[0]
        full_roi[1, 0], full_roi[1, 1] = dlo[1], dhi[1]
        s = np.empty((1, 3, 2))
        for ax in range(3):
            s[0, ax, 0], s[0, ax, 1] = dlo[ax], dhi[ax]
        ns = 1
        for q in range(P):
            if nonempty[q] and not consistent[q]:
                cb, nc, _ = _percept_cover(percepts[q], table, landmarks, params, full_roi)
                t, nt = _chain(s, ns, cb, nc, cap, keep)
                if nt > 0:
                    s, ns = t, nt
        dom_vol = (dhi[0] - dlo[0]) * (dhi[1] - dlo[1]) * (dhi[2] - dlo[2])
        if ns > 0 and sum_volume(s, ns) < 0.5 * dom_vol:
            s, ns, _ = reduce_box_array(s, ns, params.max_boxes)
            new, nnew = _concat(new, nnew, s, ns)
            switched = True
            for w in range(W):
                history[w, 0], history[w, 1] = -1, -1
    return new, nnew, switched, n_c, n_i


@njit
def constraint_step(boxes: Array, n: int, dx: float, dy: float, da: float, percepts: Array,
                    table: Array, landmarks: Array, param_record: NDArray[np.void],
                    history: NDArray[np.int64], pf_state: Array
                    ) -> tuple[Array, int, Array, int, Array]:
    r"""One step of the constraint locator (§4.2) on arrays.

    Parameters
    ----------
    boxes, n
        The belief :math:`C^B_{t-1}` (``boxes[:n]``).
    dx, dy, da
        The odometry increment in the robot frame.
    percepts
        The frame's percepts, packed by :func:`worldmodel.localization.percepts.pack_percepts`.
    table, landmarks
        The field's :func:`line_table` and :meth:`~worldmodel.core.field.Field.landmark_table`.
    param_record
        The step's parameters, a :data:`STEP_PARAMS` record (:func:`step_params`).
    history
        ``(window, 2)`` counts (inconsistent, consistent) of the last frames, oldest first,
        rows of ``-1`` unused; updated in place (the IDR window of §4.2.3).
    pf_state
        State of :func:`point_filter`, updated in place.

    Returns
    -------
    boxes, n
        The new belief :math:`C^B_t`.
    prediction, n_prediction
        The prediction :math:`\hat C^B_t`.
    info
        ``N_INFO + 2 P`` numbers: at the ``O_*`` indices counts, flags, the box budget's
        added volume, the thesis' estimate and the point filter's; then per percept whether
        it was intersected into the belief (``used``), then whether it meets the prediction
        (``consistent``), as 0/1.
    """
    params = param_record[0]
    dlo, dhi = params.domain_lo, params.domain_hi
    info = np.zeros(N_INFO + 2 * percepts.shape[0])
    # ---- prediction (4.31)-(4.34); a belief that left the carpet restarts from all of it
    margin = step_margin(params.margin, params.odometry_bound, dx, dy, da)
    pred, npred = predict_boxes(boxes, n, dx, dy, da, params.lam, margin, dlo, dhi)
    if npred == 0:
        pred = np.empty((1, 3, 2))
        for ax in range(3):
            pred[0, ax, 0], pred[0, ax, 1] = dlo[ax], dhi[ax]
        npred = 1
        info[O_RECOVERED] = 1.0
    # ---- percept constraints within the prediction's hull
    roi = np.empty((2, 2))
    roi[0, 0] = roi[1, 0] = math.inf
    roi[0, 1] = roi[1, 1] = -math.inf
    for i in range(npred):
        for ax in range(2):
            roi[ax, 0] = min(roi[ax, 0], pred[i, ax, 0])
            roi[ax, 1] = max(roi[ax, 1], pred[i, ax, 1])
    P = percepts.shape[0]
    # every percept's cover in one buffer: percept q owns cov[start[q]:start[q] + counts[q]]
    cov = np.empty((64 * max(P, 1), 3, 2))
    start = np.zeros(P, dtype=np.int64)
    counts = np.zeros(P, dtype=np.int64)
    nonempty = np.zeros(P, dtype=np.bool_)
    consistent = np.zeros(P, dtype=np.bool_)
    total = 0
    for q in range(P):
        cb, nc, ne = _percept_cover(percepts[q], table, landmarks, params, roi)
        cov = _grow(cov, total + nc)
        cov[total:total + nc] = cb[:nc]
        start[q], counts[q], nonempty[q] = total, nc, ne
        total += nc
        consistent[q] = ne and meets(pred, npred, cb, nc)
    used = np.zeros(P, dtype=np.bool_)
    # a running intersection is cut back when it outgrows the cap and twice the prediction
    # (an intersection that keeps a large prediction's size is left alone)
    cap = max(params.chain_cap, 2 * npred)
    keep = max(params.max_boxes, params.chain_cap // 2, npred)
    # ---- integration: Algorithm 4, or Algorithm 5 (all percepts, or the maximal subset)
    n_ne = 0
    for q in range(P):
        if nonempty[q]:
            n_ne += 1
    new, nnew, accepted = pred, npred, True
    if params.mode == MODE_GREEDY:
        new, nnew, accepted = _integrate_greedy(pred, npred, cov, start, counts, nonempty,
                                                used, cap, keep)
    elif n_ne > 0:
        if params.mode == MODE_ALL:
            new, nnew, found = _integrate_all(pred, npred, cov, start, counts, nonempty,
                                              used, cap, keep)
        else:
            new, nnew, found = _integrate_maximal(pred, npred, cov, start, counts,
                                                  consistent, used, cap, keep,
                                                  params.budget)
        if not found:                                # increaseBoundaries
            new, nnew = enlarge_box_array(pred, npred, params.grow, params.grow_margin,
                                          dlo, dhi)
            used[:] = False
            accepted = False
    # ---- the inconsistent data ratio (4.35) and the switch of §4.2.3
    new, nnew, switched, n_c, n_i = _idr_switch(new, nnew, percepts, table, landmarks, params,
                                                nonempty, consistent, history, cap, keep)
    # ---- the box budget
    info[O_N_PRE] = nnew
    out, nout, added = reduce_box_array(new, nnew, params.max_boxes)
    info[O_ADDED] = added
    # ---- estimates
    cx, cy, ca, hull = centre_estimate(out, nout)
    info[O_CX], info[O_CX + 1], info[O_CX + 2] = cx, cy, ca
    bx, by, ba = point_filter(pf_state, out, nout, dx, dy, da, percepts, used, table,
                              landmarks, params, switched or info[O_RECOVERED] > 0.5,
                              info[O_CX:O_CX + 3], hull)
    info[O_BEST], info[O_BEST + 1], info[O_BEST + 2] = bx, by, ba
    info[O_N_CONS], info[O_N_INC] = n_c, n_i
    info[O_ACCEPTED] = 1.0 if accepted else 0.0
    info[O_SWITCHED] = 1.0 if switched else 0.0
    nu = 0
    for q in range(P):
        if used[q]:
            nu += 1
        info[N_INFO + q] = 1.0 if used[q] else 0.0
        info[N_INFO + P + q] = 1.0 if consistent[q] else 0.0
    info[O_N_USED] = nu
    return out, nout, pred, npred, info
