r"""More variables in one constraint net: the ball with the pose, the tilt as a variable.

Chapter 5.1 of the book, **beyond the thesis**: its §5.1 names "the simultaneous modelling of
the robot's and the ball's position" and "the tilt angle modelled as one of the variables"
as further work; this module implements a reduced version of both.

* A ball percept -- a distance (by the ball's size, thesis (2.17)) and a bearing, each with a
  tolerance -- constrains the ball's world position *given* the robot's pose, in the form of
  the landmark constraints (4.12)/(4.13) with the unknown ball in place of the known landmark.
  :func:`ball_set` propagates a pose set (a :class:`~worldmodel.intervals.BoxUnion` of
  ``(x, y, alpha)`` boxes) through the percept's ring sector to an outer box cover of the
  ball's position; :func:`contract_poses` runs the same constraint backwards, from a ball
  set to the poses.
* :func:`window_models` compares, over a window of frames that see the same (resting) ball,
  the sequential model (pose first, then ball: the ball set is the intersection of the
  frames' ball sets) with the joint one (the ball set also contracts the pose sets, which
  give a smaller ball set again, to a fixed point). Areas are measured on a grid
  (:class:`BallGrid`), an outer cover again.
* :func:`distance_interval_from_tilt` is chapter 2's ground distance from the angle below
  the optical axis, (2.33) with the camera height taken above the ball's centre, evaluated
  for an *interval* of tilts: the tilt as a variable gives a distance interval instead of
  a number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate as v
from .geometry import Pose2D
from .intervals import BoxUnion

__all__ = [
    "BallGrid", "WindowResult", "ball_percept", "percept_ranges", "sector_bounds",
    "ball_set", "contract_poses", "window_models", "distance_from_tilt",
    "distance_interval_from_tilt", "angle_below_axis",
]

Array = NDArray[np.float64]
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi


def _pose_set(name: str, poses: object) -> BoxUnion:
    poses = v.instance(name, poses, BoxUnion, "a BoxUnion of (x, y, alpha) boxes")
    if poses.k != 3:
        raise ValueError(f"{name} must have k = 3 axes (x, y, alpha), got k = {poses.k}")
    return poses


def _range(name: str, value: object, *, positive: bool = False) -> tuple[float, float]:
    a, b = v.pair(name, value, "a pair (lower, upper)")
    lo, hi = v.ordered_pair(f"{name}[0]", a, f"{name}[1]", b)
    if positive and lo < 0.0:
        raise ValueError(f"{name} must be >= 0, got {name}[0] = {lo!r}")
    return lo, hi


# ====================================================================== the ball percept


def ball_percept(pose: Pose2D, ball: ArrayLike, rng: np.random.Generator, *,
                 distance_tol: float = 0.15, bearing_tol: float = 0.08,
                 fraction: float = 0.9) -> tuple[float, float]:
    r"""A simulated ball percept: distance and bearing from ``pose``, noise within tolerance.

    Parameters
    ----------
    pose
        The robot's true pose.
    ball
        The ball's true position ``(x, y)``, mm.
    rng
        The source of the noise.
    distance_tol
        Relative tolerance of the distance (by the ball's size, thesis (2.17)): the measured
        distance is the true one times ``1 + u``, ``|u| <= fraction * distance_tol``.
    bearing_tol
        Tolerance of the bearing, rad; the noise is uniform within ``fraction`` of it.
    fraction
        Share of the tolerances the noise uses, in ``[0, 1]``; below 1 the true ball always
        satisfies the constraints of :func:`percept_ranges`.

    Returns
    -------
    (distance, bearing)
        Measured ground distance (mm) and bearing relative to the heading (rad).
    """
    pose = v.instance("pose", pose, Pose2D)
    b = v.finite_array("ball", ball, ndim=(1,), last=2)
    rng = v.generator("rng", rng)
    et = v.in_range("distance_tol", distance_tol, 0.0, 0.9)
    eb = v.in_range("bearing_tol", bearing_tol, 0.0, math.pi)
    fr = v.in_range("fraction", fraction, 0.0, 1.0)
    dx, dy = float(b[0]) - pose.x, float(b[1]) - pose.y
    d = math.hypot(dx, dy)
    if d == 0.0:
        raise ValueError("ball must not lie at the robot's position")
    bearing = math.atan2(dy, dx) - pose.alpha
    d_hat = d * (1.0 + fr * et * rng.uniform(-1.0, 1.0))
    b_hat = bearing + fr * eb * rng.uniform(-1.0, 1.0)
    b_hat = math.atan2(math.sin(b_hat), math.cos(b_hat))
    return d_hat, b_hat


def percept_ranges(distance: float, bearing: float, *, distance_tol: float = 0.15,
                   bearing_tol: float = 0.08) -> tuple[tuple[float, float], tuple[float, float]]:
    r"""The intervals a ball percept allows: distance and bearing (constraints like (4.12)/(4.13)).

    With ``|d_hat - d| <= distance_tol * d`` the true distance lies in
    ``[d_hat / (1 + tol), d_hat / (1 - tol)]``; the bearing in ``bearing +- bearing_tol``.
    """
    d = v.positive_scalar("distance", distance)
    b = v.finite_scalar("bearing", bearing)
    et = v.in_range("distance_tol", distance_tol, 0.0, 0.9)
    eb = v.in_range("bearing_tol", bearing_tol, 0.0, math.pi)
    return (d / (1.0 + et), d / (1.0 - et)), (b - eb, b + eb)


# ====================================================================== sector covers


def _cos_sin_range(t_lo: float, t_hi: float) -> tuple[float, float, float, float]:
    """Exact ranges of cos and sin over the angle interval ``[t_lo, t_hi]``."""
    if t_hi - t_lo >= TWO_PI:
        return -1.0, 1.0, -1.0, 1.0
    c = [math.cos(t_lo), math.cos(t_hi)]
    s = [math.sin(t_lo), math.sin(t_hi)]
    k0 = math.ceil(t_lo / HALF_PI)
    k1 = math.floor(t_hi / HALF_PI)
    for k in range(k0, k1 + 1):
        m = k % 4
        c.append((1.0, 0.0, -1.0, 0.0)[m])
        s.append((0.0, 1.0, 0.0, -1.0)[m])
    return min(c), max(c), min(s), max(s)


def sector_bounds(r_range: tuple[float, float], t_range: tuple[float, float],
                  n: int = 4) -> Array:
    r"""Outer box cover of the ring sector ``{r (cos t, sin t)}``, ``r``, ``t`` in the ranges.

    The angle interval is cut into ``n`` equal pieces; each piece's box is exact (the ranges
    of ``r cos t`` and ``r sin t`` over the piece), so the union is an outer cover that
    converges to the sector as ``n`` grows -- the landmark ring of (4.12) cut by the bearing
    condition (4.13), seen from the robot.

    Returns
    -------
    ndarray
        ``(n, 2, 2)`` bounds ``[box, axis, (lower, upper)]``.
    """
    r_lo, r_hi = _range("r_range", r_range, positive=True)
    t_lo, t_hi = _range("t_range", t_range)
    n = v.integer("n", n, minimum=1, maximum=10_000)
    if t_hi - t_lo >= TWO_PI:
        n = max(n, 4)
        t_hi = t_lo + TWO_PI
    edges = np.linspace(t_lo, t_hi, n + 1)
    out = np.empty((n, 2, 2))
    for i in range(n):
        c0, c1, s0, s1 = _cos_sin_range(float(edges[i]), float(edges[i + 1]))
        xs = (r_lo * c0, r_lo * c1, r_hi * c0, r_hi * c1)
        ys = (r_lo * s0, r_lo * s1, r_hi * s0, r_hi * s1)
        out[i] = ((min(xs), max(xs)), (min(ys), max(ys)))
    return out


def ball_set(poses: BoxUnion, distance: tuple[float, float],
             bearing: tuple[float, float], *, n_sectors: int = 4) -> BoxUnion:
    r"""The ball's world position set given a pose set and a ball percept (outer box cover).

    A pose box ``[x] x [y] x [alpha]`` and the percept's intervals ``[d]``, ``[phi]`` put the
    ball in the Minkowski sum of ``[x] x [y]`` and the ring sector of radii ``[d]`` and world
    directions ``[alpha] + [phi]`` -- the landmark constraints (4.12)/(4.13) solved for the
    landmark instead of the robot. Each sector piece of :func:`sector_bounds` gives one box.

    Parameters
    ----------
    poses
        The pose set, ``k = 3``.
    distance, bearing
        The intervals of :func:`percept_ranges` (mm; rad relative to the heading).
    n_sectors
        Pieces per pose box.

    Returns
    -------
    BoxUnion
        ``k = 2``, ``n_sectors`` boxes per pose box.
    """
    poses = _pose_set("poses", poses)
    d = _range("distance", distance, positive=True)
    b = _range("bearing", bearing)
    n_sectors = v.integer("n_sectors", n_sectors, minimum=1, maximum=10_000)
    out = []
    for box in poses.bounds:
        s = sector_bounds(d, (box[2, 0] + b[0], box[2, 1] + b[1]), n_sectors)
        s[:, 0] += box[0]
        s[:, 1] += box[1]
        out.append(s)
    if not out:
        return BoxUnion.empty(2)
    return BoxUnion(np.concatenate(out))


def contract_poses(poses: BoxUnion, ball: BoxUnion, distance: tuple[float, float],
                   bearing: tuple[float, float], *, n_split: int = 4,
                   n_sectors: int = 2) -> BoxUnion:
    r"""Shrink a pose set by a ball percept and a set the ball is known to lie in.

    The backward direction of :func:`ball_set`: a pose ``(x, y, alpha)`` is consistent iff
    ``(x, y) = b - r (cos(alpha + phi), sin(alpha + phi))`` for some ball ``b`` in ``ball``,
    ``r`` in ``distance`` and ``phi`` in ``bearing``. Each pose box is cut into ``n_split``
    heading pieces; each piece keeps the bounding box of its position interval intersected
    with ``ball`` minus the sector pieces (a sound outer contraction; pieces with nothing
    left are dropped). The result is a subset of ``poses``.
    """
    poses = _pose_set("poses", poses)
    ball = v.instance("ball", ball, BoxUnion)
    if ball.k != 2:
        raise ValueError(f"ball must have k = 2 axes (x, y), got k = {ball.k}")
    d = _range("distance", distance, positive=True)
    b = _range("bearing", bearing)
    n_split = v.integer("n_split", n_split, minimum=1, maximum=10_000)
    n_sectors = v.integer("n_sectors", n_sectors, minimum=1, maximum=10_000)
    if ball.is_empty or poses.is_empty:
        return BoxUnion.empty(3)
    bl, bh = ball.bounds[:, :, 0], ball.bounds[:, :, 1]          # (m, 2)
    out = []
    for box in poses.bounds:
        edges = np.linspace(box[2, 0], box[2, 1], n_split + 1)
        for i in range(n_split):
            a0, a1 = float(edges[i]), float(edges[i + 1])
            s = sector_bounds(d, (a0 + b[0], a1 + b[1]), n_sectors)  # (q, 2, 2)
            # candidate positions: ball box minus sector box, per (ball, sector)
            lo = bl[:, None, :] - s[None, :, :, 1]                  # (m, q, 2)
            hi = bh[:, None, :] - s[None, :, :, 0]
            lo = np.maximum(lo, box[:2, 0])
            hi = np.minimum(hi, box[:2, 1])
            ok = np.all(lo <= hi, axis=-1)
            if not ok.any():
                continue
            lo, hi = lo[ok], hi[ok]
            out.append(((lo[:, 0].min(), hi[:, 0].max()),
                        (lo[:, 1].min(), hi[:, 1].max()), (a0, a1)))
    if not out:
        return BoxUnion.empty(3)
    return BoxUnion(np.array(out))


# ====================================================================== areas on a grid


@dataclass(frozen=True)
class BallGrid:
    r"""A square grid over a rectangle; a set of ball positions as the cells it touches.

    Parameters
    ----------
    x_range, y_range
        The rectangle, mm.
    cell
        Cell width, mm.

    Notes
    -----
    :meth:`rasterize` marks every cell whose closed square meets a box, so a mask is an outer
    cover of its boxes (inside the rectangle): a point in a box lies in a marked cell.
    """

    x_range: tuple[float, float] = (-4000.0, 4000.0)
    y_range: tuple[float, float] = (-3000.0, 3000.0)
    cell: float = 25.0

    def __post_init__(self) -> None:
        xr = _range("x_range", self.x_range)
        yr = _range("y_range", self.y_range)
        c = v.positive_scalar("cell", self.cell)
        if (xr[1] - xr[0]) / c > 4000 or (yr[1] - yr[0]) / c > 4000:
            raise ValueError("cell is too small for the ranges (more than 4000 cells a side)")
        if xr[1] <= xr[0] or yr[1] <= yr[0]:
            raise ValueError("x_range and y_range must have lower < upper")
        object.__setattr__(self, "x_range", xr)
        object.__setattr__(self, "y_range", yr)
        object.__setattr__(self, "cell", c)

    @property
    def shape(self) -> tuple[int, int]:
        """``(nx, ny)``."""
        return (math.ceil((self.x_range[1] - self.x_range[0]) / self.cell),
                math.ceil((self.y_range[1] - self.y_range[0]) / self.cell))

    def rasterize(self, boxes: BoxUnion) -> NDArray[np.bool_]:
        """The ``(nx, ny)`` mask of the cells that meet a box of ``boxes`` (``k = 2``)."""
        boxes = v.instance("boxes", boxes, BoxUnion)
        if boxes.k != 2:
            raise ValueError(f"boxes must have k = 2 axes, got k = {boxes.k}")
        nx, ny = self.shape
        mask = np.zeros((nx, ny), dtype=bool)
        if boxes.is_empty:
            return mask
        b = boxes.bounds
        def cells(x: Array, lo: float, top: int, low: int) -> NDArray[np.int64]:
            # clipped in floats first: huge boxes must not overflow the integers
            f = np.clip(np.floor((x - lo) / self.cell), low, top)
            return f.astype(np.int64)

        i0, i1 = cells(b[:, 0, 0], self.x_range[0], nx, 0), \
            cells(b[:, 0, 1], self.x_range[0], nx - 1, -1)
        j0, j1 = cells(b[:, 1, 0], self.y_range[0], ny, 0), \
            cells(b[:, 1, 1], self.y_range[0], ny - 1, -1)
        for a, bb, c, dd in zip(i0, i1, j0, j1):
            if a <= bb and c <= dd:
                mask[a:bb + 1, c:dd + 1] = True
        return mask

    def area(self, mask: NDArray[np.bool_]) -> float:
        """Area of the marked cells, mm²."""
        m = np.asarray(mask, dtype=bool)
        if m.shape != self.shape:
            raise ValueError(f"mask must have shape {self.shape}, got {m.shape}")
        return float(m.sum()) * self.cell ** 2

    def contains(self, mask: NDArray[np.bool_], point: ArrayLike) -> bool:
        """Whether the cell of ``point`` (or a neighbour it touches) is marked."""
        m = np.asarray(mask, dtype=bool)
        if m.shape != self.shape:
            raise ValueError(f"mask must have shape {self.shape}, got {m.shape}")
        p = v.finite_array("point", point, ndim=(1,), last=2)
        nx, ny = self.shape
        fx = (p[0] - self.x_range[0]) / self.cell
        fy = (p[1] - self.y_range[0]) / self.cell
        ii = {math.floor(fx), math.ceil(fx) - 1}
        jj = {math.floor(fy), math.ceil(fy) - 1}
        return any(0 <= i < nx and 0 <= j < ny and bool(m[i, j]) for i in ii for j in jj)

    def tiles(self, mask: NDArray[np.bool_], tile: int = 8) -> BoxUnion:
        """An outer box cover of the mask: the ``tile x tile``-cell squares that hold a cell."""
        m = np.asarray(mask, dtype=bool)
        if m.shape != self.shape:
            raise ValueError(f"mask must have shape {self.shape}, got {m.shape}")
        t = v.integer("tile", tile, minimum=1, maximum=4000)
        nx, ny = self.shape
        out = []
        for i in range(0, nx, t):
            for j in range(0, ny, t):
                if m[i:i + t, j:j + t].any():
                    x0 = self.x_range[0] + i * self.cell
                    y0 = self.y_range[0] + j * self.cell
                    out.append(((x0, x0 + t * self.cell), (y0, y0 + t * self.cell)))
        if not out:
            return BoxUnion.empty(2)
        return BoxUnion(np.array(out))


# ====================================================================== the window models


@dataclass(frozen=True)
class WindowResult:
    """The result of :func:`window_models`.

    Attributes
    ----------
    ball_sequential, ball_joint
        Grid masks of the ball's set: pose first, then ball; and joint.
    poses_joint
        The pose sets after the joint contraction (one per frame).
    area_sequential, area_joint
        The masks' areas, mm².
    pose_area_before, pose_area_after
        Summed ``(x, y)`` areas (union, mm²) of the pose sets before and after.
    iterations
        Rounds of the joint fixed point that were run.
    """

    ball_sequential: NDArray[np.bool_]
    ball_joint: NDArray[np.bool_]
    poses_joint: tuple[BoxUnion, ...]
    area_sequential: float
    area_joint: float
    pose_area_before: float
    pose_area_after: float
    iterations: int


def _xy_area(p: BoxUnion) -> float:
    if p.is_empty:
        return 0.0
    return BoxUnion(p.bounds[:, :2]).union_volume()


def window_models(pose_sets: Sequence[BoxUnion],
                  ranges: Sequence[tuple[tuple[float, float], tuple[float, float]]],
                  grid: BallGrid, *, iterations: int = 3, n_sectors: int = 4,
                  n_split: int = 4, tile: int = 4) -> WindowResult:
    r"""Sequential and joint models of a resting ball seen in several frames.

    *Sequential* (pose first, then ball): each frame's pose set gives a ball set
    (:func:`ball_set`); the ball's set is the intersection over the frames (on ``grid``).
    *Joint*: the ball's set also contracts each frame's pose set (:func:`contract_poses`,
    with the tiles of the current ball mask as the ball's boxes); the contracted pose sets
    give new ball sets, intersected with the current one; ``iterations`` rounds of this
    forward-backward propagation (fewer when nothing changes). Every step only intersects or
    contracts, so the joint set is a subset of the sequential one.

    Parameters
    ----------
    pose_sets
        One pose set (``k = 3``) per frame, from any locator.
    ranges
        Per frame, the ``(distance, bearing)`` intervals of :func:`percept_ranges`.
    grid
        Where areas are measured.
    iterations, n_sectors, n_split, tile
        Rounds of the joint propagation; sector pieces of :func:`ball_set`; heading pieces
        of :func:`contract_poses`; tile size (cells) of the ball boxes used to contract.
    """
    pose_sets = v.sequence("pose_sets", pose_sets, "a sequence of BoxUnion")
    ranges = v.sequence("ranges", ranges, "a sequence of (distance, bearing) pairs")
    if not pose_sets:
        raise ValueError("pose_sets must not be empty")
    if len(ranges) != len(pose_sets):
        raise ValueError(f"ranges must have one entry per pose set ({len(pose_sets)}), got "
                         f"{len(ranges)}")
    poses = [_pose_set(f"pose_sets[{i}]", p) for i, p in enumerate(pose_sets)]
    rr = []
    for i, r in enumerate(ranges):
        d, b = v.pair(f"ranges[{i}]", r, "a pair (distance, bearing)")
        rr.append((_range(f"ranges[{i}][0]", d, positive=True),
                   _range(f"ranges[{i}][1]", b)))
    grid = v.instance("grid", grid, BallGrid)
    iterations = v.integer("iterations", iterations, minimum=0, maximum=100)
    n_sectors = v.integer("n_sectors", n_sectors, minimum=1, maximum=10_000)
    n_split = v.integer("n_split", n_split, minimum=1, maximum=10_000)
    tile = v.integer("tile", tile, minimum=1, maximum=4000)

    def ball_mask(ps: Sequence[BoxUnion]) -> NDArray[np.bool_]:
        m = np.ones(grid.shape, dtype=bool)
        for p, (d, b) in zip(ps, rr):
            m &= grid.rasterize(ball_set(p, d, b, n_sectors=n_sectors))
        return m

    seq = ball_mask(poses)
    joint, cur = seq.copy(), list(poses)
    done = 0
    for _ in range(iterations):
        done += 1
        boxes = grid.tiles(joint, tile)
        new = [contract_poses(p, boxes, d, b, n_split=n_split)
               for p, (d, b) in zip(cur, rr)]
        m = joint & ball_mask(new)
        changed = not np.array_equal(m, joint)
        cur, joint = new, m
        if not changed:
            break
    return WindowResult(seq, joint, tuple(cur), grid.area(seq), grid.area(joint),
                        sum(_xy_area(p) for p in poses), sum(_xy_area(p) for p in cur),
                        done)


# ====================================================================== the tilt as a variable


def distance_from_tilt(tilt: float, delta: float, height: float, rho: float = 0.0) -> float:
    r"""Ground distance to an object's point from the angle below the optical axis, (2.33).

    :math:`\tan(\beta + \delta) = (h - \rho) / d`: camera height ``h`` above the ground,
    the point ``rho`` above the ground (the ball's centre: its radius), ``beta`` the tilt,
    ``delta`` the measured angle of the point below the optical axis.

    Raises
    ------
    ValueError
        If ``rho >= height`` or ``tilt + delta`` is not in ``(0, pi/2)`` (above the horizon).
    """
    b = v.finite_scalar("tilt", tilt)
    dl = v.finite_scalar("delta", delta)
    h = v.positive_scalar("height", height)
    r = v.positive_scalar("rho", rho, allow_zero=True)
    if r >= h:
        raise ValueError(f"rho must be < height, got rho={r!r}, height={h!r}")
    if not 0.0 < b + dl < HALF_PI:
        raise ValueError(f"tilt + delta must lie in (0, pi/2) (below the horizon), got "
                         f"{b + dl!r}")
    return (h - r) / math.tan(b + dl)


def angle_below_axis(tilt: float, distance: float, height: float, rho: float = 0.0) -> float:
    r"""The angle ``delta`` below the optical axis at which a point at ``distance`` is seen,
    the inverse of :func:`distance_from_tilt`: :math:`\delta = \arctan((h - \rho)/d) - \beta`.
    """
    b = v.finite_scalar("tilt", tilt)
    d = v.positive_scalar("distance", distance)
    h = v.positive_scalar("height", height)
    r = v.positive_scalar("rho", rho, allow_zero=True)
    if r >= h:
        raise ValueError(f"rho must be < height, got rho={r!r}, height={h!r}")
    return math.atan((h - r) / d) - b


def distance_interval_from_tilt(tilt: tuple[float, float], delta: tuple[float, float],
                                height: float, rho: float = 0.0, *,
                                max_distance: float = 10_000.0) -> tuple[float, float]:
    r"""The distance interval of (2.33) for a tilt *interval* and an angle interval.

    :math:`d = (h - \rho) / \tan(\beta + \delta)` falls monotonically in
    :math:`\beta + \delta` on :math:`(0, \pi/2)`, so the interval is
    :math:`[(h-\rho)/\tan(\bar\beta + \bar\delta),\ (h-\rho)/\tan(\underline\beta +
    \underline\delta)]`; where the lower sum reaches the horizon (``<= 0``) the upper end is
    ``max_distance`` (the detection range). A tilt interval that holds the true tilt gives a
    distance interval that holds the true distance.

    Raises
    ------
    ValueError
        If the upper sum is not in ``(0, pi/2)`` (the point would lie above the horizon for
        every tilt of the interval), or ``rho >= height``.
    """
    t = _range("tilt", tilt)
    dl = _range("delta", delta)
    h = v.positive_scalar("height", height)
    r = v.positive_scalar("rho", rho, allow_zero=True)
    mx = v.positive_scalar("max_distance", max_distance)
    if r >= h:
        raise ValueError(f"rho must be < height, got rho={r!r}, height={h!r}")
    lo_sum, hi_sum = t[0] + dl[0], t[1] + dl[1]
    if not 0.0 < hi_sum < HALF_PI:
        raise ValueError(f"tilt[1] + delta[1] must lie in (0, pi/2), got {hi_sum!r}")
    d_lo = min((h - r) / math.tan(hi_sum), mx)
    d_hi = mx if lo_sum <= 0.0 else min((h - r) / math.tan(lo_sum), mx)
    return d_lo, max(d_lo, d_hi)
