"""Runs in boolean sequences: the one home of the run-finding the detectors and the simulator use.

A *run* is a maximal stretch of consecutive True entries, given as ``(start, stop)`` with
``mask[start:stop]`` all True (Python's half-open convention). The goal-post detector of §2.4
(:mod:`worldmodel.vision.detection`) finds posts as runs of tall columns, and the simulator
(:mod:`worldmodel.simulation.simulator`) keeps the longest visible run of a field line's samples.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["true_runs", "longest_true_run"]


def _mask(mask: ArrayLike) -> np.ndarray:
    m = np.asarray(mask)
    if m.ndim != 1 or m.dtype != np.bool_:
        raise ValueError(f"mask must be a 1-d boolean array, got {m.dtype} array of shape "
                         f"{m.shape}")
    return m


def true_runs(mask: ArrayLike) -> list[tuple[int, int]]:
    """Every run of True in a 1-d boolean mask, in order.

    Parameters
    ----------
    mask : array_like of bool, shape (n,)
        The sequence.

    Returns
    -------
    list of (int, int)
        ``(start, stop)`` of each maximal run, ``mask[start:stop]`` all True; empty if no entry
        is True.

    Raises
    ------
    ValueError
        If `mask` is not a 1-d boolean array.
    """
    m = _mask(mask).astype(np.int8)
    d = np.diff(np.concatenate(([0], m, [0])))
    return [(int(a), int(b)) for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1))]


def longest_true_run(mask: ArrayLike) -> tuple[int, int] | None:
    """The longest run of True in a 1-d boolean mask (the first of equally long ones).

    Parameters
    ----------
    mask : array_like of bool, shape (n,)
        The sequence.

    Returns
    -------
    (int, int) or None
        ``(start, stop)`` of the longest run, or None if no entry is True.

    Raises
    ------
    ValueError
        If `mask` is not a 1-d boolean array.
    """
    runs = true_runs(mask)
    if not runs:
        return None
    return max(runs, key=lambda r: r[1] - r[0])
