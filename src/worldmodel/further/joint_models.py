r"""More variables in one constraint net: the ball with the pose, the tilt as a variable.

Chapter 5.1 of the book, **beyond the thesis**: its §5.1 names "the simultaneous modelling of
the robot's and the ball's position" and "the tilt angle modelled as one of the variables"
as further work; this module implements both for the constraint locator of chapter 4, with
the ball's percept simulated (not detected in an image).

* A ball percept -- a distance (by the ball's size, thesis (2.17)) and a bearing, each with a
  tolerance -- constrains the ball's world position *given* the robot's pose, in the form of
  the landmark constraints (4.12)/(4.13) with the unknown ball in place of the known landmark.
  :func:`ball_set` propagates a pose set (a :class:`~worldmodel.constraints.intervals.BoxUnion` of
  ``(x, y, alpha)`` boxes) through the percept's ring sector to an outer box cover of the
  ball's position; :func:`contract_poses` runs the same constraint backwards, from a ball
  set to the poses.
* :func:`window_models` compares, over a window of frames that see the same (resting) ball,
  the sequential model (pose first, then ball: the ball set is the intersection of the
  frames' ball sets) with the joint one (the ball set also contracts the pose sets, which
  give a smaller ball set again, to a fixed point). Areas are measured on a grid
  (:class:`BallGrid`), an outer cover again.
* :func:`joint_run` is the joint loop over a whole log: per frame the locator's step, then
  the ball's constraint on the ball's set and on the pose set; with ``feedback`` the
  contracted pose set is what the next prediction starts from
  (:meth:`~worldmodel.localization.constraint_locator.ConstraintLocator.set_belief`). The ball is
  perceived only where the simulator's view model sees it (:func:`ball_in_view`,
  :func:`log_ball_percepts`).
* :func:`distance_interval_from_tilt` is chapter 2's ground distance from the angle below
  the optical axis, (2.33) with the camera height taken above the ball's centre, evaluated
  for an *interval* of tilts (and heights): the tilt as a variable gives a distance interval
  instead of a number. :func:`walk_error_bounds` bounds the tilt and height errors of the
  walk model of chapter 2.4 (:mod:`worldmodel.vision.walk`) from the gait's parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.core.geometry import Pose2D, cos_range_scalar
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.constraint_locator import ConstraintLocator, xy_area
from worldmodel.simulation.logs import Log
from worldmodel.simulation.simulator import World
from worldmodel.vision.walk import Body, Gait

__all__ = [
    "MAX_DISTANCE", "BallGrid", "WindowResult", "ball_percept", "percept_ranges",
    "sector_bounds", "ball_set", "contract_poses", "window_models", "distance_from_tilt",
    "distance_interval_from_tilt", "angle_below_axis", "walk_error_bounds", "ball_in_view",
    "log_ball_percepts", "JointRun", "joint_run",
]

Array = NDArray[np.float64]

#: The farthest ball (mm) a percept may report: 10**12 mm, far beyond any field, so that
#: the tolerances' intervals stay finite.
MAX_DISTANCE = 1e12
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
    pose : Pose2D
        The robot's true pose.
    ball : array_like
        The ball's true position ``(x, y)``, mm; not at the robot's position and within
        :data:`MAX_DISTANCE` of it.
    rng : numpy.random.Generator
        The source of the noise.
    distance_tol : float, optional
        Relative tolerance of the distance (by the ball's size, thesis (2.17)): the measured
        distance is the true one times ``1 + u``, ``|u| <= fraction * distance_tol``; in
        ``[0, 0.9]`` (default 0.15).
    bearing_tol : float, optional
        Tolerance of the bearing, rad; the noise is uniform within ``fraction`` of it; in
        ``[0, pi]`` (default 0.08).
    fraction : float, optional
        Share of the tolerances the noise uses, in ``[0, 1]``; below 1 the true ball always
        satisfies the constraints of :func:`percept_ranges` (default 0.9).

    Returns
    -------
    distance : float
        Measured ground distance (mm).
    bearing : float
        Measured bearing relative to the heading (rad), wrapped to ``[-pi, pi]``.

    Raises
    ------
    ValueError
        If an argument is out of its range, or the ball lies at the robot's position or
        beyond :data:`MAX_DISTANCE`.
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
    if not d <= MAX_DISTANCE:
        raise ValueError(f"ball must lie within MAX_DISTANCE = {MAX_DISTANCE:g} mm of the "
                         f"robot, got a distance of {d!r} mm")
    d_hat = d * (1.0 + fr * et * rng.uniform(-1.0, 1.0))
    b_hat = bearing + fr * eb * rng.uniform(-1.0, 1.0)
    b_hat = math.atan2(math.sin(b_hat), math.cos(b_hat))
    return d_hat, b_hat


def percept_ranges(distance: float, bearing: float, *, distance_tol: float = 0.15,
                   bearing_tol: float = 0.08) -> tuple[tuple[float, float], tuple[float, float]]:
    r"""The intervals a ball percept allows: distance and bearing (constraints like (4.12)/(4.13)).

    With ``|d_hat - d| <= distance_tol * d`` the true distance lies in
    ``[d_hat / (1 + tol), d_hat / (1 - tol)]``; the bearing in ``bearing +- bearing_tol``.

    Parameters
    ----------
    distance : float
        The measured ground distance ``d_hat`` (mm), in ``(0, MAX_DISTANCE]``.
    bearing : float
        The measured bearing relative to the heading (rad), finite.
    distance_tol : float, optional
        Relative tolerance of the distance, in ``[0, 0.9]`` (default 0.15).
    bearing_tol : float, optional
        Tolerance of the bearing (rad), in ``[0, pi]`` (default 0.08).

    Returns
    -------
    distance_range : tuple of float
        ``(lower, upper)`` of the true distance (mm).
    bearing_range : tuple of float
        ``(lower, upper)`` of the true bearing (rad), not wrapped.

    Raises
    ------
    ValueError
        If an argument is out of its range.
    """
    d = v.positive_scalar("distance", distance)
    if d > MAX_DISTANCE:
        raise ValueError(f"distance must be <= MAX_DISTANCE = {MAX_DISTANCE:g} mm, got {d!r}")
    b = v.finite_scalar("bearing", bearing)
    et = v.in_range("distance_tol", distance_tol, 0.0, 0.9)
    eb = v.in_range("bearing_tol", bearing_tol, 0.0, math.pi)
    return (d / (1.0 + et), d / (1.0 - et)), (b - eb, b + eb)


# ====================================================================== sector covers


def _cos_sin_range(t_lo: float, t_hi: float) -> tuple[float, float, float, float]:
    """Exact ranges of cos and sin over the angle interval ``[t_lo, t_hi]``."""
    c0, c1 = cos_range_scalar(t_lo, t_hi)
    s0, s1 = cos_range_scalar(t_lo - HALF_PI, t_hi - HALF_PI)
    return c0, c1, s0, s1


def sector_bounds(r_range: tuple[float, float], t_range: tuple[float, float],
                  n: int = 4) -> Array:
    r"""Outer box cover of the ring sector ``{r (cos t, sin t)}``, ``r``, ``t`` in the ranges.

    The angle interval is cut into ``n`` equal pieces; each piece's box is exact (the ranges
    of ``r cos t`` and ``r sin t`` over the piece), so the union is an outer cover that
    converges to the sector as ``n`` grows -- the landmark ring of (4.12) cut by the bearing
    condition (4.13), seen from the robot.

    Parameters
    ----------
    r_range : tuple of float
        ``(lower, upper)`` of the radius (mm), ``0 <= lower <= upper``.
    t_range : tuple of float
        ``(lower, upper)`` of the angle (rad), ``lower <= upper``; a range of ``2 pi`` or more
        is the full circle (then at least 4 pieces).
    n : int, optional
        Number of pieces, in ``[1, 10000]`` (default 4).

    Returns
    -------
    bounds : numpy.ndarray
        ``(n, 2, 2)`` bounds ``[box, axis, (lower, upper)]`` (mm).

    Raises
    ------
    ValueError
        If a range is not an ordered pair, the radius is negative, or ``n`` is out of range.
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
    poses : BoxUnion
        The pose set, ``k = 3``.
    distance, bearing : tuple of float
        The intervals of :func:`percept_ranges` (mm, ``>= 0``; rad relative to the heading).
    n_sectors : int, optional
        Pieces per pose box, in ``[1, 10000]`` (default 4).

    Returns
    -------
    ball : BoxUnion
        ``k = 2``, ``n_sectors`` boxes per pose box (mm); empty for an empty pose set.

    Raises
    ------
    ValueError
        If ``poses`` is not a ``k = 3`` :class:`BoxUnion`, an interval is not an ordered pair
        (or the distance is negative), or ``n_sectors`` is out of range.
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

    Parameters
    ----------
    poses : BoxUnion
        The pose set, ``k = 3`` (mm, mm, rad).
    ball : BoxUnion
        The set the ball lies in, ``k = 2`` (mm).
    distance, bearing : tuple of float
        The intervals of :func:`percept_ranges` (mm, ``>= 0``; rad relative to the heading).
    n_split : int, optional
        Heading pieces per pose box, in ``[1, 10000]`` (default 4).
    n_sectors : int, optional
        Sector pieces per heading piece (:func:`sector_bounds`), in ``[1, 10000]``
        (default 2).

    Returns
    -------
    contracted : BoxUnion
        ``k = 3``, at most ``n_split`` boxes per pose box; empty where no pose is consistent.

    Raises
    ------
    ValueError
        If ``poses`` or ``ball`` has the wrong type or number of axes, an interval is not an
        ordered pair (or the distance is negative), or a count is out of range.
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
    x_range, y_range : tuple of float
        The rectangle, mm: ``(lower, upper)`` with ``lower < upper`` (defaults
        ``(-4000, 4000)`` and ``(-3000, 3000)``).
    cell : float
        Cell width, mm, positive (default 25); at most 4000 cells a side.

    Raises
    ------
    ValueError
        If a range is not ordered, ``cell`` is not positive, or a side has more than 4000
        cells.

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
        for name, r in (("x_range", xr), ("y_range", yr)):
            if not (r[1] - r[0]) / c <= 4000:
                raise ValueError(f"{name} = {r!r} with cell = {c!r} gives more than 4000 "
                                 "cells a side; widen the cell or narrow the range")
        if xr[1] <= xr[0] or yr[1] <= yr[0]:
            raise ValueError("x_range and y_range must have lower < upper")
        object.__setattr__(self, "x_range", xr)
        object.__setattr__(self, "y_range", yr)
        object.__setattr__(self, "cell", c)

    def _mask(self, mask: object) -> NDArray[np.bool_]:
        try:
            m = np.asarray(mask)
        except (ValueError, TypeError) as exc:
            raise ValueError(f"mask must be a boolean array of shape {self.shape}: {exc}") \
                from None
        if m.dtype != np.bool_ or m.shape != self.shape:
            raise ValueError(f"mask must be a boolean array of shape {self.shape}, got "
                             f"dtype {m.dtype}, shape {m.shape}")
        return m

    @property
    def shape(self) -> tuple[int, int]:
        """``(nx, ny)``."""
        return (math.ceil((self.x_range[1] - self.x_range[0]) / self.cell),
                math.ceil((self.y_range[1] - self.y_range[0]) / self.cell))

    def rasterize(self, boxes: BoxUnion) -> NDArray[np.bool_]:
        """The ``(nx, ny)`` mask of the cells that meet a box of ``boxes`` (``k = 2``).

        Parameters
        ----------
        boxes : BoxUnion
            The set, ``k = 2`` (mm); parts outside the rectangle are clipped.

        Returns
        -------
        mask : numpy.ndarray of bool
            ``(nx, ny)``, True for every cell whose closed square meets a box.

        Raises
        ------
        ValueError
            If ``boxes`` is not a ``k = 2`` :class:`BoxUnion`.
        """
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
        """Area of the marked cells, mm².

        Parameters
        ----------
        mask : numpy.ndarray of bool
            A mask of this grid, shape :attr:`shape`.

        Returns
        -------
        area : float
            Number of marked cells times the cell's area (mm²).

        Raises
        ------
        ValueError
            If ``mask`` is not a boolean array of shape :attr:`shape`.
        """
        m = self._mask(mask)
        return float(m.sum()) * self.cell ** 2

    def contains(self, mask: NDArray[np.bool_], point: ArrayLike) -> bool:
        """Whether the cell of ``point`` (or a neighbour it touches) is marked.

        Parameters
        ----------
        mask : numpy.ndarray of bool
            A mask of this grid, shape :attr:`shape`.
        point : array_like
            ``(x, y)``, mm, finite.

        Returns
        -------
        inside : bool
            True if a cell whose closed square holds ``point`` is marked; False outside the
            rectangle.

        Raises
        ------
        ValueError
            If ``mask`` is not a boolean array of shape :attr:`shape` or ``point`` is not a
            finite pair.
        """
        m = self._mask(mask)
        p = v.finite_array("point", point, ndim=(1,), last=2)
        nx, ny = self.shape
        fx = (p[0] - self.x_range[0]) / self.cell
        fy = (p[1] - self.y_range[0]) / self.cell
        ii = {math.floor(fx), math.ceil(fx) - 1}
        jj = {math.floor(fy), math.ceil(fy) - 1}
        return any(0 <= i < nx and 0 <= j < ny and bool(m[i, j]) for i in ii for j in jj)

    def tiles(self, mask: NDArray[np.bool_], tile: int = 8) -> BoxUnion:
        """An outer box cover of the mask: the ``tile x tile``-cell squares that hold a cell.

        In row-major order of the squares.

        Parameters
        ----------
        mask : numpy.ndarray of bool
            A mask of this grid, shape :attr:`shape`.
        tile : int, optional
            Side of a square in cells, in ``[1, 4000]`` (default 8).

        Returns
        -------
        boxes : BoxUnion
            ``k = 2`` (mm), one box per square holding a marked cell; empty for an empty mask.

        Raises
        ------
        ValueError
            If ``mask`` is not a boolean array of shape :attr:`shape` or ``tile`` is out of
            range.
        """
        m = self._mask(mask)
        t = v.integer("tile", tile, minimum=1, maximum=4000)
        nx, ny = self.shape
        px, py = -nx % t, -ny % t
        padded = np.pad(m, ((0, px), (0, py)))
        blocks = padded.reshape((nx + px) // t, t, (ny + py) // t, t).any(axis=(1, 3))
        ii, jj = np.nonzero(blocks)
        if len(ii) == 0:
            return BoxUnion.empty(2)
        x0 = self.x_range[0] + ii * t * self.cell
        y0 = self.y_range[0] + jj * t * self.cell
        w = t * self.cell
        return BoxUnion(np.stack([np.stack([x0, x0 + w], -1), np.stack([y0, y0 + w], -1)], 1))


# ====================================================================== the window models


@dataclass(frozen=True)
class WindowResult:
    """The result of :func:`window_models`.

    Parameters
    ----------
    ball_sequential, ball_joint : numpy.ndarray of bool
        Grid masks of the ball's set: pose first, then ball; and joint.
    poses_joint : tuple of BoxUnion
        The pose sets after the joint contraction (one per frame).
    area_sequential, area_joint : float
        The masks' areas, mm².
    pose_area_before, pose_area_after : float
        Summed ``(x, y)`` areas (union, mm²) of the pose sets before and after.
    iterations : int
        Rounds of the joint fixed point that were run.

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
    pose_sets : sequence of BoxUnion
        One pose set (``k = 3``) per frame, from any locator; not empty.
    ranges : sequence of tuple
        Per frame, the ``(distance, bearing)`` intervals of :func:`percept_ranges`; one per
        pose set.
    grid : BallGrid
        Where areas are measured.
    iterations, n_sectors, n_split, tile : int, optional
        Rounds of the joint propagation, in ``[0, 100]`` (default 3); sector pieces of
        :func:`ball_set`, in ``[1, 10000]`` (default 4); heading pieces of
        :func:`contract_poses`, in ``[1, 10000]`` (default 4); tile size (cells) of the ball
        boxes used to contract, in ``[1, 4000]`` (default 4).

    Returns
    -------
    result : WindowResult
        Both models' ball masks and areas, the contracted pose sets, their areas and the
        rounds run.

    Raises
    ------
    ValueError
        If ``pose_sets`` is empty or not of ``k = 3`` pose sets, ``ranges`` does not have one
        pair of ordered intervals per pose set, or a count is out of range.
    """
    pose_sets = v.sequence("pose_sets", pose_sets, "a sequence of BoxUnion")
    ranges = v.sequence("ranges", ranges, "a sequence of (distance, bearing) pairs")
    if not pose_sets:
        raise ValueError("pose_sets must not be empty")
    poses = [_pose_set(f"pose_sets[{i}]", p) for i, p in enumerate(pose_sets)]
    if len(ranges) != len(pose_sets):
        raise ValueError(f"ranges must have one entry per pose set ({len(pose_sets)}), got "
                         f"{len(ranges)}")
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
                        sum(xy_area(p) for p in poses), sum(xy_area(p) for p in cur),
                        done)


# ====================================================================== the tilt as a variable


def distance_from_tilt(tilt: float, delta: float, height: float, rho: float = 0.0) -> float:
    r"""Ground distance to an object's point from the angle below the optical axis, (2.33).

    :math:`\tan(\beta + \delta) = (h - \rho) / d`: camera height ``h`` above the ground,
    the point ``rho`` above the ground (the ball's centre: its radius), ``beta`` the tilt,
    ``delta`` the measured angle of the point below the optical axis.

    Parameters
    ----------
    tilt : float
        The camera tilt ``beta`` (rad), finite.
    delta : float
        The angle of the point below the optical axis (rad), finite.
    height : float
        The camera height above the ground (mm), positive.
    rho : float, optional
        The point's height above the ground (mm), in ``[0, height)`` (default 0).

    Returns
    -------
    distance : float
        The ground distance ``d`` (mm).

    Raises
    ------
    ValueError
        If ``rho >= height`` or ``tilt + delta`` is not in ``(0, pi/2)`` (above the horizon),
        or the distance exceeds the float range.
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
    d = (h - r) / math.tan(b + dl)
    if not math.isfinite(d):
        raise ValueError(f"height = {h!r} with tilt + delta = {b + dl!r} gives a distance "
                         "beyond the float range")
    return d


def angle_below_axis(tilt: float, distance: float, height: float, rho: float = 0.0) -> float:
    r"""The angle ``delta`` below the optical axis at which a point at ``distance`` is seen.

    The inverse of :func:`distance_from_tilt`: :math:`\delta = \arctan((h - \rho)/d) - \beta`.

    Parameters
    ----------
    tilt : float
        The camera tilt ``beta`` (rad), finite.
    distance : float
        The point's ground distance ``d`` (mm), positive.
    height : float
        The camera height above the ground (mm), positive.
    rho : float, optional
        The point's height above the ground (mm), in ``[0, height)`` (default 0).

    Returns
    -------
    delta : float
        The angle below the optical axis (rad).

    Raises
    ------
    ValueError
        If an argument is out of its range or ``rho >= height``.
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
                                max_distance: float = 10_000.0,
                                height_error: float = 0.0) -> tuple[float, float]:
    r"""The distance interval of (2.33) for a tilt *interval* and an angle interval.

    :math:`d = (h - \rho) / \tan(\beta + \delta)` falls monotonically in
    :math:`\beta + \delta` on :math:`(0, \pi/2)` and grows with :math:`h`, so for
    :math:`h \in [h_0 - e, h_0 + e]` (``height`` and ``height_error``) the interval is
    :math:`[(h_0-e-\rho)/\tan(\bar\beta + \bar\delta),\ (h_0+e-\rho)/\tan(\underline\beta +
    \underline\delta)]`; where the lower sum reaches the horizon (``<= 0``) the upper end is
    ``max_distance`` (the detection range). A tilt interval that holds the true tilt (and a
    height interval that holds the true height) gives a distance interval that holds the
    true distance.

    Parameters
    ----------
    tilt : tuple of float
        ``(lower, upper)`` of the camera tilt (rad).
    delta : tuple of float
        ``(lower, upper)`` of the angle below the optical axis (rad).
    height : float
        The nominal camera height ``h_0`` above the ground (mm), positive.
    rho : float, optional
        The point's height above the ground (mm), ``>= 0`` (default 0).
    max_distance : float, optional
        The detection range (mm), positive (default 10000): both ends are clipped to it.
    height_error : float, optional
        The height's tolerance ``e`` (mm), ``>= 0`` (default 0).

    Returns
    -------
    d_lo, d_hi : float
        The distance interval (mm), ``d_lo <= d_hi <= max_distance``.

    Raises
    ------
    ValueError
        If the upper sum is not in ``(0, pi/2)`` (the point would lie above the horizon for
        every tilt of the interval), or ``rho >= height - height_error``, or an argument is
        out of its range.
    """
    t = _range("tilt", tilt)
    dl = _range("delta", delta)
    h = v.positive_scalar("height", height)
    r = v.positive_scalar("rho", rho, allow_zero=True)
    mx = v.positive_scalar("max_distance", max_distance)
    e = v.positive_scalar("height_error", height_error, allow_zero=True)
    if r >= h - e:
        raise ValueError(f"rho must be < height - height_error, got rho={r!r}, "
                         f"height={h!r}, height_error={e!r}")
    lo_sum, hi_sum = t[0] + dl[0], t[1] + dl[1]
    if not 0.0 < hi_sum < HALF_PI:
        raise ValueError(f"tilt[1] + delta[1] must lie in (0, pi/2), got {hi_sum!r}")
    d_lo = min((h - e - r) / math.tan(hi_sum), mx)
    d_hi = mx if lo_sum <= 0.0 else min((h + e - r) / math.tan(lo_sum), mx)
    return d_lo, max(d_lo, d_hi)


def walk_error_bounds(body: Body, gait: Gait, *, k_sigma: float = 4.0) -> tuple[float, float]:
    r"""Bounds on the walk model's camera tilt and height errors, from the gait's parameters.

    For a body without a neck chain (the humanoid of §2.4.2; :mod:`worldmodel.vision.walk`) and no
    lift, the kinematic chain's tilt :math:`\beta_j` and height :math:`h_j` differ from the
    true ones by at most

    .. math::
        |\beta - \beta_j| &\le |o| + (1 - s) A_p + k\sqrt{\sigma_c^2 + \sigma_n^2}
                              + \tan(\beta_0 + P)(1 - \cos A_r),\\
        |h - h_j| &\le h_0 (1 - \cos P \cos A_r) + (1 - s) A_h + s A_h (1 - \cos A_r)
                       + 2 a \sin P,

    with the neck play :math:`o`, the seen fraction :math:`s`, the sway amplitudes
    :math:`A_p, A_r, A_h`, the contact and neck noises :math:`\sigma_c, \sigma_n`, the pivot
    :math:`a`, the head tilt :math:`\beta_0`, the level height :math:`h_0` and
    :math:`P = A_p + k\sigma_c` (the largest body pitch). The sway terms are exact bounds;
    the Gaussian terms (contact and neck noise, whose difference is normal with variance
    :math:`\sigma_c^2 + \sigma_n^2`) are bounded by ``k_sigma`` standard deviations (4:
    exceeded with probability about 6e-5 per frame); the roll term bounds how much a roll
    shortens the tilt, :math:`\arcsin(\cos r \sin\theta) \ge \theta - \tan\theta(1-\cos r)`.

    Parameters
    ----------
    body : Body
        The robot's body, without a neck chain (e.g. ``walk.HUMANOID``).
    gait : Gait
        The walk's parameters.
    k_sigma : float, optional
        Standard deviations the Gaussian terms are bounded by, in ``[0, 10]`` (default 4).

    Returns
    -------
    tilt_bound : float
        Bound on the tilt error (rad).
    height_bound : float
        Bound on the height error (mm).

    Raises
    ------
    ValueError
        If ``body`` has a neck chain (its height depends on the neck angle; not covered) or
        ``k_sigma`` is not in [0, 10], or the head tilt plus the largest pitch reaches
        ``pi/2``.
    """
    body = v.instance("body", body, Body)
    gait = v.instance("gait", gait, Gait)
    k = v.in_range("k_sigma", k_sigma, 0.0, 10.0)
    if body.neck is not None:
        raise ValueError("body must have no neck chain (neck=None, e.g. walk.HUMANOID); the "
                         "Aibo's neck is not covered by these bounds")
    g = gait
    p_max = g.tilt_amplitude + k * g.contact_noise
    theta = abs(body.head_tilt) + abs(g.neck_offset) + p_max + k * g.neck_noise
    if not theta < 0.5 * math.pi - 1e-3:
        raise ValueError(f"body's head_tilt plus the gait's largest pitch must stay below "
                         f"pi/2, got {theta!r} rad")
    roll = 1.0 - math.cos(g.roll_amplitude)
    tilt = (abs(g.neck_offset) + (1.0 - g.seen_fraction) * g.tilt_amplitude
            + k * math.hypot(g.contact_noise, g.neck_noise) + math.tan(theta) * roll)
    height = (body.height * (1.0 - math.cos(p_max) * math.cos(g.roll_amplitude))
              + (1.0 - g.seen_fraction) * g.bob_amplitude
              + g.seen_fraction * g.bob_amplitude * roll + 2.0 * body.pivot * math.sin(p_max))
    return tilt, height


# ====================================================================== the field of view


def ball_in_view(world: World, pose: Pose2D, pan: float, ball: ArrayLike) -> bool:
    r"""Whether the ball's foot point lies in the camera's view from ``pose`` with head pan ``pan``.

    Within half the horizontal opening angle of the pan and between the nearest and
    farthest visible ground distance (:class:`~worldmodel.simulation.simulator.ViewModel`, the
    simulator's approximation of the limited view, §4.3.1). Occlusion is ignored.

    Parameters
    ----------
    world : World
        The simulated world (its camera gives the view).
    pose : Pose2D
        The robot's pose.
    pan : float
        The head pan (rad), in ``[-pi, pi]``.
    ball : array_like
        The ball's position ``(x, y)``, mm, finite.

    Returns
    -------
    visible : bool
        True if the ball is in view (False beyond the float range).

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    world = v.instance("world", world, World)
    pose = v.instance("pose", pose, Pose2D)
    pn = v.in_range("pan", pan, -math.pi, math.pi)
    b = v.finite_array("ball", ball, ndim=(1,), last=2)
    c, s = math.cos(pose.alpha), math.sin(pose.alpha)
    dx, dy = float(b[0]) - pose.x, float(b[1]) - pose.y
    local = np.array([c * dx + s * dy, -s * dx + c * dy])
    if not np.all(np.isfinite(local)):
        return False                       # beyond the float range: beyond any view
    return bool(world.view(pn).visible(local))


def log_ball_percepts(log: Log, world: World, ball: ArrayLike, rng: np.random.Generator, *,
                      distance_tol: float = 0.15, bearing_tol: float = 0.08,
                      fraction: float = 0.9
                      ) -> list[tuple[tuple[float, float], tuple[float, float]] | None]:
    r"""Simulated ball percepts over a log.

    Per frame the intervals of :func:`percept_ranges` for a :func:`ball_percept` from the
    frame's true pose, or ``None`` where the resting ball is not in view (:func:`ball_in_view`
    with the frame's head pan) or lies at the robot.

    Parameters
    ----------
    log : Log
        A simulated :class:`~worldmodel.simulation.logs.Log` (its true poses and head pans
        are used).
    world : World
        The world the log was simulated in (its camera gives the view).
    ball : array_like
        The ball's true position ``(x, y)``, mm.
    rng : numpy.random.Generator
        As :func:`ball_percept`.
    distance_tol, bearing_tol, fraction : float, optional
        As :func:`ball_percept`: in ``[0, 0.9]`` (default 0.15), ``[0, pi]`` rad (default
        0.08), ``[0, 1]`` (default 0.9).

    Returns
    -------
    percepts : list of tuple or None
        One entry per frame: the ``(distance, bearing)`` intervals of :func:`percept_ranges`
        (mm; rad), or None where the ball is not seen (within 1 mm of the robot or not in
        view).

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range.
    """
    log = v.instance("log", log, Log)
    world = v.instance("world", world, World)
    b = v.finite_array("ball", ball, ndim=(1,), last=2)
    rng = v.generator("rng", rng)
    et = v.in_range("distance_tol", distance_tol, 0.0, 0.9)
    eb = v.in_range("bearing_tol", bearing_tol, 0.0, math.pi)
    fr = v.in_range("fraction", fraction, 0.0, 1.0)
    out: list[tuple[tuple[float, float], tuple[float, float]] | None] = []
    for f in log.frames:
        p = f.truth
        if math.hypot(float(b[0]) - p.x, float(b[1]) - p.y) < 1.0 or \
                not ball_in_view(world, p, f.pan, b):
            out.append(None)
            continue
        d, bb = ball_percept(p, b, rng, distance_tol=et, bearing_tol=eb, fraction=fr)
        out.append(percept_ranges(d, bb, distance_tol=et, bearing_tol=eb))
    return out


# ====================================================================== the joint loop


@dataclass(frozen=True)
class JointRun:
    """The result of :func:`joint_run`, per frame (after the frame's step and ball update).

    Parameters
    ----------
    seen : numpy.ndarray of bool
        Per frame, whether it had a ball percept.
    poses : tuple of BoxUnion
        Per frame, the locator's belief after the frame.
    contracted : tuple of BoxUnion
        Per frame, the belief contracted by the ball.
    pose_area : numpy.ndarray
        Per frame, the ``(x, y)`` area of ``poses`` (mm²).
    ball_area : numpy.ndarray
        Per frame, the area of the ball's grid mask (mm²).
    pose_in, ball_in : numpy.ndarray of bool
        Per frame, whether ``poses`` holds the true pose, the mask the true ball.
    ball_mask : numpy.ndarray of bool
        The ball's grid mask after the last frame.
    n_empty : int
        Frames whose contraction came out empty.
    n_ball_reset : int
        Frames whose ball set did not meet the mask.

    Attributes
    ----------
    seen
        Whether the frame had a ball percept.
    poses
        The locator's belief after the frame (contracted where ``feedback`` was on).
    contracted
        The belief contracted by the ball (equal to the step's belief where the frame saw
        no ball); with ``feedback`` this is ``poses``.
    pose_area
        ``(x, y)`` area of ``poses`` (mm²,
        :func:`~worldmodel.localization.constraint_locator.xy_area`).
    ball_area
        Area of the ball's grid mask (mm²); the whole grid before the first percept.
    pose_in, ball_in
        Whether ``poses`` holds the true pose, the mask the true ball (``ball`` given).
    ball_mask
        The ball's grid mask after the last frame.
    n_empty
        Frames whose contraction came out empty (the belief was then kept as it was).
    n_ball_reset
        Frames whose ball set did not meet the mask (the mask then restarted from it).
    """

    seen: NDArray[np.bool_]
    poses: tuple[BoxUnion, ...]
    contracted: tuple[BoxUnion, ...]
    pose_area: Array
    ball_area: Array
    pose_in: NDArray[np.bool_]
    ball_in: NDArray[np.bool_]
    ball_mask: NDArray[np.bool_]
    n_empty: int
    n_ball_reset: int


def joint_run(log: Log, locator: ConstraintLocator,
              ball_percepts: Sequence[tuple[tuple[float, float], tuple[float, float]] | None],
              grid: BallGrid, *, feedback: bool = True, ball: ArrayLike | None = None,
              n_sectors: int = 4, n_split: int = 4, tile: int = 2) -> JointRun:
    r"""The robot's pose and a resting ball in one loop over a log.

    Per frame: the constraint locator's step (prediction and correction, §4.2); where the
    frame has a ball percept, the ball's grid mask is intersected with the ball set of the
    belief (:func:`ball_set`, (4.12)/(4.13) solved for the ball), the belief is contracted
    by the ball percept and the mask (:func:`contract_poses`, with the mask's tiles as the
    ball's boxes), and the mask once more with the ball set of the contracted belief. With
    ``feedback`` the contracted belief replaces the locator's
    (:meth:`~worldmodel.localization.constraint_locator.ConstraintLocator.set_belief`), so that
    the next prediction starts from it; without, the locator runs as alone and the contraction is
    only recorded. The truth is never used by the model (``log``'s true poses and ``ball``
    only fill ``pose_in``/``ball_in``).

    Parameters
    ----------
    log : Log
        The log played (odometry and percepts; the true poses for ``pose_in``).
    locator : ConstraintLocator
        A :class:`~worldmodel.localization.constraint_locator.ConstraintLocator`; it is
        ``reset()`` first.
    ball_percepts : sequence of tuple or None
        One entry per frame: ``(distance, bearing)`` intervals of :func:`percept_ranges`,
        or ``None`` where the ball is not seen (:func:`log_ball_percepts`).
    grid : BallGrid
        Where the ball's set lives.
    feedback : bool, optional
        Whether the contracted belief is fed back into the locator (default True).
    ball : array_like or None, optional
        The true ball ``(x, y)`` (mm), for ``ball_in`` only; ``None`` (default) leaves
        ``ball_in`` False.
    n_sectors, n_split, tile : int, optional
        As :func:`window_models`: in ``[1, 10000]`` (default 4), ``[1, 10000]`` (default 4),
        ``[1, 4000]`` cells (default 2).

    Returns
    -------
    run : JointRun
        Per frame the beliefs, the areas and whether they hold the truth; the final ball
        mask and the counts of empty contractions and ball resets.

    Raises
    ------
    ValueError
        If an argument has the wrong type or is out of its range, or ``ball_percepts`` does
        not have one entry per frame.
    """
    log = v.instance("log", log, Log)
    locator = v.instance("locator", locator, ConstraintLocator,
                         "a worldmodel.localization.constraint_locator.ConstraintLocator")
    perc = v.sequence("ball_percepts", ball_percepts, "a sequence of (distance, bearing) "
                                                       "pairs or None, one per frame")
    n = len(log.frames)
    if len(perc) != n:
        raise ValueError(f"ball_percepts must have one entry per frame ({n}), got {len(perc)}")
    rr: list[tuple[tuple[float, float], tuple[float, float]] | None] = []
    for i, r in enumerate(perc):
        if r is None:
            rr.append(None)
            continue
        d, b = v.pair(f"ball_percepts[{i}]", r, "a pair (distance, bearing) or None")
        rr.append((_range(f"ball_percepts[{i}][0]", d, positive=True),
                   _range(f"ball_percepts[{i}][1]", b)))
    grid = v.instance("grid", grid, BallGrid)
    fb = v.flag("feedback", feedback)
    truth_ball = None if ball is None else v.finite_array("ball", ball, ndim=(1,), last=2)
    n_sectors = v.integer("n_sectors", n_sectors, minimum=1, maximum=10_000)
    n_split = v.integer("n_split", n_split, minimum=1, maximum=10_000)
    tile = v.integer("tile", tile, minimum=1, maximum=4000)

    mask = np.ones(grid.shape, dtype=bool)
    seen = np.zeros(n, dtype=bool)
    pose_area, ball_area = np.empty(n), np.empty(n)
    pose_in, ball_in = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    poses, contracted = [], []
    n_empty = n_reset = 0
    locator.reset()
    for k, frame in enumerate(log.frames):
        locator.step(frame.odometry, frame.percepts)
        belief = locator.boxes
        after = belief
        if rr[k] is not None:
            d, b = rr[k]
            seen[k] = True
            new = grid.rasterize(ball_set(belief, d, b, n_sectors=n_sectors))
            if np.any(mask & new):
                mask &= new
            else:
                mask, n_reset = new, n_reset + 1
            cut = contract_poses(belief, grid.tiles(mask, tile), d, b, n_split=n_split)
            if cut.is_empty:
                n_empty += 1
            else:
                after = cut
                again = mask & grid.rasterize(ball_set(cut, d, b, n_sectors=n_sectors))
                if again.any():
                    mask = again
                if fb:
                    locator.set_belief(cut)
        kept = locator.boxes
        poses.append(kept)
        contracted.append(kept if fb else after)
        pose_area[k] = xy_area(kept)
        pose_in[k] = locator.contains(frame.truth)
        ball_area[k] = grid.area(mask)
        if truth_ball is not None:
            ball_in[k] = grid.contains(mask, truth_ball)
    return JointRun(seen, tuple(poses), tuple(contracted), pose_area, ball_area, pose_in,
                    ball_in, mask, n_empty, n_reset)
