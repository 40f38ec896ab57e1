"""Input validation shared by the public API.

Every public function of :mod:`worldmodel` checks its arguments here, so that bad input
fails early with a :class:`ValueError` that names the argument, the value that was passed and
what is allowed -- never with a silent NaN further down.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray


def _show(value: Any) -> str:
    text = np.array2string(np.asarray(value), threshold=6) if np.ndim(value) else repr(value)
    return text if len(text) < 120 else text[:117] + "..."


def finite_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a float; raise ``ValueError`` unless it is a finite real scalar."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite real number, got {_show(value)}") from None
    if np.ndim(value) != 0:
        raise ValueError(f"{name} must be a scalar, got an array of shape {np.shape(value)}")
    if not np.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out!r}")
    return out


def positive_scalar(name: str, value: Any, *, allow_zero: bool = False) -> float:
    """A finite scalar > 0 (or >= 0 with ``allow_zero``)."""
    out = finite_scalar(name, value)
    if out < 0 or (out == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be {bound}, got {out!r}")
    return out


def in_range(name: str, value: Any, lo: float, hi: float, *, closed: bool = True) -> float:
    """A finite scalar in [lo, hi] (or the open interval (lo, hi) with ``closed=False``)."""
    out = finite_scalar(name, value)
    ok = lo <= out <= hi if closed else lo < out < hi
    if not ok:
        brackets = ("[", "]") if closed else ("(", ")")
        raise ValueError(
            f"{name} must lie in {brackets[0]}{lo:g}, {hi:g}{brackets[1]}, got {out!r}"
        )
    return out


def finite_array(name: str, value: ArrayLike, *, last: int | None = None,
                 ndim: tuple[int, ...] | None = None) -> NDArray[np.float64]:
    """Return a float array; raise unless every entry is finite and the shape fits.

    Parameters
    ----------
    last
        Required length of the last axis (e.g. 3 for points in space).
    ndim
        Allowed numbers of dimensions.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of real numbers, got {_show(value)}") from None
    if ndim is not None and arr.ndim not in ndim:
        raise ValueError(
            f"{name} must have {' or '.join(map(str, ndim))} dimension(s), got shape {arr.shape}"
        )
    if last is not None and (arr.ndim == 0 or arr.shape[-1] != last):
        raise ValueError(f"{name} must have last axis of length {last}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers, got {_show(arr)}")
    return arr


def rotation_matrix(name: str, value: ArrayLike, *, dim: int = 3,
                    atol: float = 1e-9) -> NDArray[np.float64]:
    """A ``dim x dim`` orthonormal matrix with determinant +1."""
    arr = finite_array(name, value, ndim=(2,))
    if arr.shape != (dim, dim):
        raise ValueError(f"{name} must have shape ({dim}, {dim}), got {arr.shape}")
    if not np.allclose(arr @ arr.T, np.eye(dim), atol=atol) or np.linalg.det(arr) < 0:
        raise ValueError(f"{name} must be a rotation (orthonormal, det +1), got {_show(arr)}")
    return arr


def ordered_pair(lo_name: str, lo: Any, hi_name: str, hi: Any) -> tuple[float, float]:
    """Two finite scalars with ``lo <= hi`` (e.g. the ends ``t_min``, ``t_max`` of a segment)."""
    a, b = finite_scalar(lo_name, lo), finite_scalar(hi_name, hi)
    if a > b:
        raise ValueError(f"{lo_name} must be <= {hi_name}, got {lo_name}={a!r}, {hi_name}={b!r}")
    return a, b


def positive_array(name: str, value: ArrayLike, *, unit: str = "") -> NDArray[np.float64]:
    """A finite float array whose entries are all > 0 (``unit`` is named in the message)."""
    arr = finite_array(name, value)
    if np.any(arr <= 0):
        suffix = f" ({unit})" if unit else ""
        raise ValueError(f"{name} must be > 0{suffix}, got {_show(arr)}")
    return arr


def broadcast(**arrays: ArrayLike) -> tuple[NDArray[np.float64], ...]:
    """The arrays broadcast against each other; a ValueError naming them and their shapes if
    they cannot be."""
    try:
        return tuple(np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in arrays.values())))
    except ValueError:
        shapes = ", ".join(f"{k} {np.shape(a)}" for k, a in arrays.items())
        raise ValueError(f"{' and '.join(arrays)} must have broadcastable shapes, got "
                         f"{shapes}") from None


def float_or_array(x: Any) -> "float | NDArray[np.float64]":
    """A 0-d result as a Python float, anything else as a float array."""
    arr = np.asarray(x, dtype=float)
    return float(arr) if arr.ndim == 0 else arr
