"""Shared helpers of the constraints package: argument checks, grids, distances of boxes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from worldmodel.core import validation as v
from worldmodel.constraints.intervals import BoxUnion

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: elements per chunk of the (points x boxes x k) broadcasts
_CHUNK = 1 << 21
#: largest number of sample points a sampling routine builds
MAX_SAMPLES = 4_000_000
#: outward rounding of curved propagation results, in units of eps * (problem scale)
_PAD_ULPS = 16.0
_EPS = float(np.finfo(float).eps)


# ====================================================================== helpers


def _points(name: str, points: ArrayLike, k: int) -> tuple[Array, bool]:
    """Validate ``(m, k)`` (or one ``(k,)``) points; return the 2-D array and the single flag."""
    pts = v.finite_array(name, points, ndim=(1, 2))
    single = pts.ndim == 1
    if single:
        pts = pts[None, :]
    if pts.shape[1] != k:
        raise ValueError(f"{name} must have shape (m, {k}) (or ({k},) for one point), "
                         f"got shape {np.shape(points)}")
    return pts, single


def _out(arr: np.ndarray, single: bool) -> Any:
    return arr[0] if single else arr


def _vector(name: str, value: ArrayLike, k: int | None = None) -> Array:
    arr = v.finite_array(name, value, ndim=(1,))
    if k is not None and arr.size != k:
        raise ValueError(f"{name} must have length {k}, got length {arr.size}")
    if arr.size < 1:
        raise ValueError(f"{name} must have at least one entry")
    return arr


def _check_box(name: str, box: Any, k: int) -> BoxUnion:
    v.instance(name, box, BoxUnion)
    if box.k != k:
        raise ValueError(f"{name} must have dimension k = {k}, got k = {box.k}")
    return box


def _union(lo: Array, hi: Array, keep: BoolArray | None = None) -> BoxUnion:
    """A BoxUnion from ``(n, k)`` corner arrays (rows with ``keep`` False dropped)."""
    if keep is not None:
        lo, hi = lo[keep], hi[keep]
    # + 0.0 turns -0.0 into 0.0 (cosmetic); the BoxUnion constructor rejects NaN and lo > hi,
    # so an internal error can never pass silently.
    return BoxUnion(np.stack((lo + 0.0, hi + 0.0), axis=-1), allow_unbounded=True)


def _pad_clip(lo: Array, hi: Array, blo: Array, bhi: Array, scale: float | Array
              ) -> tuple[Array, Array]:
    """Round ``[lo, hi]`` outwards by a few ulps of ``scale`` and clip it to ``[blo, bhi]``."""
    pad = _PAD_ULPS * _EPS * np.asarray(scale)
    lo2 = np.maximum(lo - pad, blo)
    hi2 = np.minimum(hi + pad, bhi)
    return np.minimum(lo2, hi2), np.maximum(lo2, hi2)


def _box_bounds(name: str, bounds: Any, k: int | None = None) -> tuple[Array, Array]:
    """``bounds`` as a BoxUnion (its hull is used) or an array-like ``(k, 2)`` of (lo, hi)."""
    if isinstance(bounds, BoxUnion):
        if k is not None and bounds.k != k:
            raise ValueError(f"{name} must have dimension k = {k}, got k = {bounds.k}")
        if bounds.is_empty:
            raise ValueError(f"{name} must not be empty")
        pb = bounds.projection_box()
        assert pb is not None
        lo, hi = pb[:, 0].copy(), pb[:, 1].copy()
    else:
        arr = v.finite_array(name, bounds, ndim=(2,))
        if arr.shape[1] != 2 or arr.shape[0] < 1:
            raise ValueError(f"{name} must have shape (k, 2) of (lower, upper) pairs, "
                             f"got shape {arr.shape}")
        if k is not None and arr.shape[0] != k:
            raise ValueError(f"{name} must have k = {k} rows, got shape {arr.shape}")
        lo, hi = arr[:, 0].copy(), arr[:, 1].copy()
        bad = np.flatnonzero(lo > hi)
        if bad.size:
            j = bad[0]
            raise ValueError(f"{name}: lower > upper on axis {j} ({lo[j]!r} > {hi[j]!r})")
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError(f"{name} must be bounded (finite), got {v.show(np.stack((lo, hi), -1))}")
    return lo, hi


def _grid_nodes(lo: Array, hi: Array, counts: Sequence[int]) -> Array:
    axes = [np.linspace(a, b, int(c)) if c > 1 else np.array([0.5 * (a + b)])
            for a, b, c in zip(lo, hi, counts)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in mesh], axis=-1)


def _grid_by_spacing(lo: Array, hi: Array, h: float, what: str = "spacing") -> Array:
    """Grid nodes over ``[lo, hi]`` (faces included) with spacing at most ``h`` per axis."""
    with np.errstate(over="ignore", invalid="ignore"):
        w = hi - lo
        counts_f = np.where(w > 0, np.ceil(w / h) + 1.0, 1.0)
        total = float(np.prod(counts_f))
    if not total <= MAX_SAMPLES:                     # also for inf (a huge region, a tiny h)
        raise ValueError(f"{what} = {h!r} gives {total:.3g} grid nodes over the region "
                         f"{v.show(np.stack((lo, hi), -1))} (the set within bounds), more than "
                         f"MAX_SAMPLES = {MAX_SAMPLES}; use a larger {what}")
    return _grid_nodes(lo, hi, counts_f.astype(np.int64).tolist())


def _circle_points(c: Array, r: float, h: float) -> Array:
    if r <= 0:
        return c[None, :].copy()
    nf = 2 * math.pi * r / h
    if not nf <= MAX_SAMPLES:                        # also for inf
        raise ValueError(f"spacing = {h!r} gives {nf:.3g} circle samples; use a larger spacing")
    n = max(8, int(math.ceil(nf)))
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    return c + r * np.stack((np.cos(t), np.sin(t)), axis=-1)


def _rownorm(d: Array) -> Array:
    """Euclidean norm over the last axis without under-/overflow, so that ``|p - q| = 0`` iff
    ``p = q`` even for tiny differences: the plain sum of squares, recomputed with scaling
    (``hypot`` for k = 2) only where the squares leave the safe range."""
    if d.shape[-1] == 1:
        return np.abs(d[..., 0])
    sq = np.einsum("...k,...k->...", d, d)
    out = np.sqrt(sq)
    bad = (sq < 1e-290) | (sq > 1e290)
    if bad.any():
        db = d[bad]
        if d.shape[-1] == 2:
            out[bad] = np.hypot(db[:, 0], db[:, 1])
        else:
            scale = np.abs(db).max(axis=-1)
            safe = np.where(scale > 0, scale, 1.0)
            q = db / safe[:, None]
            out[bad] = scale * np.sqrt(np.einsum("ik,ik->i", q, q))
    return out


def _pairwise_box_gap(lo1: Array, hi1: Array, lo2: Array, hi2: Array) -> Array:
    """``(n1, n2)`` Euclidean distances between the boxes of two unions."""
    g = np.maximum(np.maximum(lo2[None] - hi1[:, None], lo1[:, None] - hi2[None]), 0.0)
    return _rownorm(g)
