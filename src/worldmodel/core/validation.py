"""Input validation shared by the public API.

Every public function of :mod:`worldmodel` checks its arguments here, so that bad input
fails early with a :class:`ValueError` that names the argument, the value that was passed and
what is allowed -- never with a silent NaN further down, and never with an error from deep
inside numpy.

What counts as a number
-----------------------
A *real number* is a Python ``int`` or ``float``, a numpy integer or floating scalar, a 0-d
numpy array of such a dtype, or any other object that converts with ``float()`` (e.g. a
:class:`fractions.Fraction`). Not numbers, although Python or numpy would convert them:
``bool`` and ``numpy.bool_`` (``True`` is not a tilt of 1 rad), strings and bytes (``"460"``
is not a height), complex numbers. An integer too large for a float (``10**400``) is not a
finite real number. An *array of real numbers* is a numpy array of an integer or floating
dtype, or a (nested) sequence of real numbers with a rectangular shape -- a ragged sequence
``[[1, 2, 3], [4, 5]]`` is refused with a ``ValueError`` naming the argument.

The checks
----------
* :func:`finite_scalar`, :func:`positive_scalar`, :func:`in_range`, :func:`ordered_pair` --
  finite real scalars;
* :func:`integer` -- integers (``bool`` refused, no floats), optionally bounded;
* :func:`generator` -- a :class:`numpy.random.Generator` (the one rng policy of the package:
  every random function takes one; an ``int`` seed is refused);
* :func:`finite_array`, :func:`positive_array`, :func:`rotation_matrix` -- arrays of finite
  reals, optionally of a given shape (``shape=(None, 3)``: any number of rows of 3);
* :func:`flag`, :func:`choice`, :func:`text` -- a ``True``/``False`` switch, one of a few
  option strings, a string;
* :func:`instance`, :func:`function`, :func:`sequence`, :func:`pair` -- an object of a given
  type, a callable, the items of a sequence (not of a string), a pair such as
  ``(lower, upper)``;
* :func:`executor` -- ``None`` or an executor (``submit``/``map``: a process pool, a dask
  client) for :func:`worldmodel.core.parallel.map_tasks`;
* :func:`finite_result` and the decorator :func:`returns_finite` -- the result of a
  computation: a ``ValueError`` naming the arguments if finite input overflowed to
  ``inf``/``NaN`` (``1.7e308`` squared, a division by ``5e-324``);
* :func:`broadcast`, :func:`float_or_array` -- shape helpers.

Every message names the argument, shows the value (:func:`show`) and says what is allowed.
:func:`show` formats any value for a message and never raises, whatever it is given.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import reprlib
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "executor",
    "pose_domain",
    "show",
    "real_array",
    "is_bool",
    "finite_scalar",
    "positive_scalar",
    "in_range",
    "integer",
    "flag",
    "choice",
    "text",
    "instance",
    "function",
    "sequence",
    "generator",
    "finite_array",
    "rotation_matrix",
    "ordered_pair",
    "pair",
    "positive_array",
    "finite_result",
    "returns_finite",
    "broadcast",
    "float_or_array",
]

_REPR = reprlib.Repr()
_REPR.maxlist = _REPR.maxtuple = 6
_REPR.maxlevel = 3
_REPR.maxstring = 40
_REPR.maxother = 60
_REPR.maxlong = 40


def show(value: Any) -> str:
    """A short text for ``value`` in an error message (at most 120 characters); never raises.

    Parameters
    ----------
    value : object
        Any value, including one whose ``repr`` fails.

    Returns
    -------
    str
        A short representation of ``value``, fewer than 120 characters (long ones are cut and
        end in ``"..."``).
    """
    try:
        text = _show_unchecked(value)
    except Exception:            # a broken __repr__, a recursion, anything: say what it is
        try:
            text = f"<{type(value).__name__} object>"
        except Exception:        # pragma: no cover - type() always works
            text = "<object>"
    return text if len(text) < 120 else text[:117] + "..."


def _show_unchecked(value: Any) -> str:
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 128:
        digits = int(value.bit_length() * math.log10(2)) + 1
        if digits < 4000:          # exact below Python's limit of int -> str conversions
            return f"{'-' if value < 0 else ''}<an integer of {len(str(abs(value)))} digits>"
        return f"{'-' if value < 0 else ''}<an integer of about {digits} digits>"
    if isinstance(value, np.ndarray):
        if value.dtype == object or value.ndim == 0:
            return _REPR.repr(value.tolist() if value.ndim else value.item())
        return np.array2string(value, threshold=6)
    if isinstance(value, (list, tuple)):
        try:
            arr = np.asarray(value)
        except Exception:        # ragged, or anything else numpy cannot take
            return _REPR.repr(value)
        if arr.dtype.kind in "iufb" and arr.ndim > 0:
            return np.array2string(arr, threshold=6)
        return _REPR.repr(value)
    if isinstance(value, (str, bytes)):
        return _REPR.repr(value)
    return repr(value) if isinstance(value, (float, np.generic)) else _REPR.repr(value)


def is_bool(value: Any) -> bool:
    """True for ``bool`` and ``numpy.bool_`` (never numbers here).

    Parameters
    ----------
    value : object
        Any value.

    Returns
    -------
    bool
        Whether ``value`` is a ``bool`` or a ``numpy.bool_``.
    """
    return isinstance(value, (bool, np.bool_))


def _not_a_number(name: str, value: Any) -> str | None:
    """Why ``value`` is no real number (before any conversion), or None."""
    if isinstance(value, (bool, np.bool_)):
        return f"{name} must be a real number, not a bool, got {value!r}"
    if isinstance(value, (str, bytes, np.str_, np.bytes_)):
        return f"{name} must be a real number, not a string, got {show(value)}"
    if isinstance(value, (complex, np.complexfloating)):
        return f"{name} must be a real number, not a complex one, got {show(value)}"
    return None


def _real(name: str, value: Any) -> float:
    """``value`` as a float (possibly inf or NaN); ValueError naming ``name`` unless it is a
    real number (see the module docs)."""
    if type(value) is float:
        return value
    why = _not_a_number(name, value)
    if why is not None:
        raise ValueError(why)
    if isinstance(value, np.ndarray):
        if value.ndim != 0:
            raise ValueError(f"{name} must be a scalar, got an array of shape {value.shape}")
        if value.dtype.kind not in "iuf":
            if value.dtype == object:
                return _real(name, value.item())
            raise ValueError(f"{name} must be a real number, got an array of dtype "
                             f"{value.dtype} ({show(value)})")
        return float(value)
    if isinstance(value, (list, tuple, set, dict)):
        raise ValueError(f"{name} must be a scalar (a real number), got a "
                         f"{type(value).__name__} {show(value)}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"{name} must be a finite real number (within the float range, "
                         f"|x| < 1.8e308), got {show(value)}") from None
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite real number, got {show(value)}") from None


def finite_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a float; raise ``ValueError`` unless it is a finite real scalar.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check: a real number (see the module docs).

    Returns
    -------
    float
        ``value`` as a finite float.

    Raises
    ------
    ValueError
        If ``value`` is not a real scalar (a bool, a string, a complex number, an array of
        more than 0 dimensions, ...) or is not finite.
    """
    out = _real(name, value)
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out!r}")
    return out


def positive_scalar(name: str, value: Any, *, allow_zero: bool = False) -> float:
    """A finite scalar > 0 (or >= 0 with ``allow_zero``).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check: a real number.
    allow_zero : bool, optional
        Accept 0 as well (default False).

    Returns
    -------
    float
        ``value`` as a finite float, > 0 (>= 0 with ``allow_zero``).

    Raises
    ------
    ValueError
        If ``value`` is not a finite real scalar or is out of range.
    """
    out = finite_scalar(name, value)
    if out < 0 or (out == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be {bound}, got {out!r}")
    return out


def in_range(name: str, value: Any, lo: float, hi: float, *, closed: bool = True) -> float:
    """A finite scalar in [lo, hi] (or the open interval (lo, hi) with ``closed=False``).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check: a real number.
    lo, hi : float
        The ends of the allowed interval.
    closed : bool, optional
        Whether the interval includes its ends (default True).

    Returns
    -------
    float
        ``value`` as a finite float in the interval.

    Raises
    ------
    ValueError
        If ``value`` is not a finite real scalar or lies outside the interval.
    """
    out = finite_scalar(name, value)
    ok = lo <= out <= hi if closed else lo < out < hi
    if not ok:
        brackets = ("[", "]") if closed else ("(", ")")
        raise ValueError(
            f"{name} must lie in {brackets[0]}{lo:g}, {hi:g}{brackets[1]}, got {out!r}"
        )
    return out


def integer(name: str, value: Any, *, minimum: int | None = None,
            maximum: int | None = None) -> int:
    """An integer (Python ``int`` or numpy integer, not ``bool``, not a float) in a range.

    The range is ``[minimum, maximum]`` (either bound optional); the value is returned as
    ``int``. The message reads e.g. ``"n must be an integer >= 1, got 0"``.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check: a Python ``int``, a numpy integer or a 0-d integer array.
    minimum : int, optional
        The smallest allowed value (default None: no lower bound).
    maximum : int, optional
        The largest allowed value (default None: no upper bound).

    Returns
    -------
    int
        ``value`` as a Python ``int``.

    Raises
    ------
    ValueError
        If ``value`` is not an integer (a bool or a float included) or lies outside
        ``[minimum, maximum]``.
    """
    if minimum is not None and maximum is not None:
        want = f"an integer in [{minimum}, {maximum}]"
    elif minimum is not None:
        want = f"an integer >= {minimum}"
    elif maximum is not None:
        want = f"an integer <= {maximum}"
    else:
        want = "an integer"
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iu":
        value = value.item()
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be {want}, got {show(value)}"
                         + (" (a bool)" if is_bool(value) else ""))
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        raise ValueError(f"{name} must be {want}, got {show(value)}")
    return int(value)


def flag(name: str, value: Any) -> bool:
    """A switch: ``True``/``False`` (or a ``numpy.bool_``), returned as ``bool``.

    Anything else -- ``1``, ``"yes"``, an array -- is a ValueError naming ``name``.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check.

    Returns
    -------
    bool
        ``value`` as a Python ``bool``.

    Raises
    ------
    ValueError
        If ``value`` is neither a ``bool`` nor a ``numpy.bool_``.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {show(value)}")
    return bool(value)


def choice(name: str, value: Any, options: Sequence[str]) -> str:
    """One of the strings ``options`` (e.g. a ``method`` or ``measure`` keyword).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check.
    options : sequence of str
        The allowed strings (at least one).

    Returns
    -------
    str
        ``value``, one of ``options``.

    Raises
    ------
    ValueError
        If ``value`` is not a string among ``options``.
    """
    if not isinstance(value, str) or value not in options:
        allowed = ", ".join(map(repr, options[:-1])) + f" or {options[-1]!r}" \
            if len(options) > 1 else repr(options[0])
        raise ValueError(f"{name} must be {allowed}, got {show(value)}")
    return value


def text(name: str, value: Any, *, nonempty: bool = False) -> str:
    """A string (a name, a colour, a description); ``nonempty`` refuses ``""``.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check.
    nonempty : bool, optional
        Refuse the empty string (default False).

    Returns
    -------
    str
        ``value``.

    Raises
    ------
    ValueError
        If ``value`` is not a ``str``, or is empty with ``nonempty``.
    """
    if not isinstance(value, str):
        raise ValueError(f"{name} must be a {'non-empty ' if nonempty else ''}string, got "
                         f"{type(value).__name__} {show(value)}")
    if nonempty and not value:
        raise ValueError(f"{name} must be a non-empty string, got {value!r}")
    return value


def instance(name: str, value: Any, cls: type | tuple[type, ...], what: str | None = None) -> Any:
    """``value`` if it is an instance of ``cls``; a ValueError naming ``name`` otherwise.

    The message names ``name`` and the type that was passed (``what`` describes the expected
    type, default its name).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check.
    cls : type or tuple of type
        The accepted type(s), as for the built-in ``isinstance``.
    what : str, optional
        The expected type in words, e.g. ``"a Field"`` (default: ``"a "`` and the name(s) of
        ``cls``).

    Returns
    -------
    object
        ``value``, unchanged.

    Raises
    ------
    ValueError
        If ``value`` is not an instance of ``cls``.
    """
    if not isinstance(value, cls):
        if what is None:
            what = "a " + (cls.__name__ if isinstance(cls, type)
                           else " or ".join(c.__name__ for c in cls))
        raise ValueError(f"{name} must be {what}, got {type(value).__name__}")
    return value


def function(name: str, value: Any) -> Any:
    """``value`` if it is callable (a function, a model, a predicate).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check.

    Returns
    -------
    callable
        ``value``, unchanged.

    Raises
    ------
    ValueError
        If ``value`` is not callable.
    """
    if not callable(value):
        raise ValueError(f"{name} must be callable, got {type(value).__name__} {show(value)}")
    return value


def executor(name: str, value: Any) -> Any:
    """``value`` if it is ``None`` or an executor (with callable ``submit`` and ``map``).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check: ``None`` (run in this process) or an executor: a
        :class:`concurrent.futures.Executor`, a ``dask.distributed.Client`` or its
        ``get_executor()``.

    Returns
    -------
    object
        ``value``, unchanged.

    Raises
    ------
    ValueError
        If ``value`` is neither ``None`` nor an object with callable ``submit`` and
        ``map`` methods.
    """
    if value is not None and not (callable(getattr(value, "submit", None))
                                  and callable(getattr(value, "map", None))):
        raise ValueError(f"{name} must be None or an executor (with submit and map, e.g. a "
                         f"concurrent.futures.ProcessPoolExecutor or a dask Client), got "
                         f"{type(value).__name__} {show(value)}")
    return value


def sequence(name: str, value: Any, what: str = "a sequence") -> list[Any]:
    """The items of a list, tuple or other iterable as a list.

    Not of a string, bytes, a mapping or a scalar (``robots="aibo"`` is a ValueError naming
    ``robots``, not a sequence of the letters).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check: an iterable that is not a string, bytes, a mapping or a 0-d array.
    what : str, optional
        The expected value in words, for the message (default ``"a sequence"``).

    Returns
    -------
    list
        The items of ``value``.

    Raises
    ------
    ValueError
        If ``value`` is not such an iterable, or iterating it fails.
    """
    from collections.abc import Iterable, Mapping
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable) or (
            isinstance(value, np.ndarray) and value.ndim == 0):
        raise ValueError(f"{name} must be {what}, got {type(value).__name__} {show(value)}")
    try:
        return list(value)
    except Exception as exc:        # an iterator that fails: say so, by name
        raise ValueError(f"{name} must be {what}; iterating it failed: {exc}") from None


def generator(name: str, value: Any) -> np.random.Generator:
    """``value`` if it is a :class:`numpy.random.Generator`; a ValueError naming ``name`` otherwise.

    Also for an int seed, a ``RandomState`` or None (every random function of the package
    takes a Generator, so that runs are reproducible by construction).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : object
        The value to check.

    Returns
    -------
    numpy.random.Generator
        ``value``, unchanged.

    Raises
    ------
    ValueError
        If ``value`` is not a :class:`numpy.random.Generator`.
    """
    if not isinstance(value, np.random.Generator):
        raise ValueError(f"{name} must be a numpy.random.Generator (e.g. "
                         f"numpy.random.default_rng(seed)), got {type(value).__name__} "
                         f"{show(value)}")
    return value


def _scan_non_numbers(name: str, value: Any, depth: int = 0) -> None:
    """Refuse bools and strings inside (nested) lists/tuples, which numpy would convert."""
    if depth > 32:
        return
    for item in value:
        if isinstance(item, (list, tuple)):
            _scan_non_numbers(name, item, depth + 1)
        elif isinstance(item, (bool, np.bool_, str, bytes, np.str_, np.bytes_, complex,
                               np.complexfloating)):
            raise ValueError(f"{name} must be an array of real numbers, got an entry "
                             f"{show(item)} in {show(value)}")


def real_array(name: str, value: Any) -> NDArray[np.float64]:
    """``value`` as a float array (entries possibly inf/NaN).

    A ValueError naming ``name`` unless it is an array of real numbers (see the module docs).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : array_like
        The value to check: a numpy array of integer or floating dtype, or a rectangular
        (nested) sequence of real numbers.

    Returns
    -------
    numpy.ndarray
        ``value`` as an array of dtype float64, of the same shape (an input float64 array is
        returned as is, not copied).

    Raises
    ------
    ValueError
        If ``value`` is not an array of real numbers (bools, strings, complex numbers, a
        ragged sequence, ...).
    """
    if isinstance(value, np.ndarray):
        raw = value
    else:
        why = _not_a_number(name, value)
        if why is not None:
            raise ValueError(why.replace("a real number", "an array of real numbers"))
        if isinstance(value, (list, tuple)):
            _scan_non_numbers(name, value)
        try:
            raw = np.asarray(value)
        except (ValueError, TypeError, OverflowError):
            raise ValueError(f"{name} must be a rectangular array of real numbers, got a "
                             f"ragged or unconvertible {type(value).__name__} "
                             f"{show(value)}") from None
    kind = raw.dtype.kind
    if kind == "f" and raw.dtype == np.float64:
        return raw
    if kind in "iuf":
        return raw.astype(np.float64)
    if kind == "b":
        raise ValueError(f"{name} must be an array of real numbers, not of bools, got "
                         f"{show(raw)}")
    if kind == "O":
        for item in raw.flat:
            why = _not_a_number(name, item)
            if why is not None:
                raise ValueError(f"{name} must be an array of real numbers, got an entry "
                                 f"{show(item)}")
        try:
            return raw.astype(np.float64)
        except OverflowError:
            raise ValueError(f"{name} must contain only finite numbers (within the float "
                             f"range), got {show(raw)}") from None
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be an array of real numbers, got "
                             f"{show(raw)}") from None
    raise ValueError(f"{name} must be an array of real numbers, got dtype {raw.dtype} "
                     f"({show(raw)})")


def _shape_text(shape: tuple[int | None, ...]) -> str:
    parts = ["n" if s is None else str(s) for s in shape]
    return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"


def finite_array(name: str, value: ArrayLike, *, last: int | None = None,
                 ndim: tuple[int, ...] | None = None,
                 shape: tuple[int | None, ...] | None = None,
                 nonempty: bool = False) -> NDArray[np.float64]:
    """Return a float array; raise unless every entry is finite and the shape fits.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : array_like
        The value to check: an array of real numbers (see :func:`real_array`).
    last : int, optional
        Required length of the last axis (e.g. 3 for points in space).
    ndim : tuple of int, optional
        Allowed numbers of dimensions.
    shape : tuple of (int or None), optional
        Required shape; ``None`` entries match any length (``(None, 3)``: rows of 3).
    nonempty : bool, optional
        Refuse an array without entries (default False).

    Returns
    -------
    numpy.ndarray
        ``value`` as a float64 array of finite entries.

    Raises
    ------
    ValueError
        If ``value`` is not an array of real numbers, its shape does not fit, it is empty
        with ``nonempty``, or an entry is not finite.
    """
    arr = real_array(name, value)
    if ndim is not None and arr.ndim not in ndim:
        raise ValueError(
            f"{name} must have {' or '.join(map(str, ndim))} dimension(s), got shape {arr.shape}"
        )
    if shape is not None and (arr.ndim != len(shape) or any(
            s is not None and s != a for s, a in zip(shape, arr.shape))):
        raise ValueError(f"{name} must have shape {_shape_text(shape)}, got shape {arr.shape}")
    if last is not None and (arr.ndim == 0 or arr.shape[-1] != last):
        raise ValueError(f"{name} must have last axis of length {last}, got shape {arr.shape}")
    if nonempty and arr.size == 0:
        raise ValueError(f"{name} must not be empty, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must contain only finite numbers, got {show(arr)}")
    return arr


def rotation_matrix(name: str, value: ArrayLike, *, dim: int = 3,
                    atol: float = 1e-9) -> NDArray[np.float64]:
    """A ``dim x dim`` orthonormal matrix with determinant +1.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : array_like, shape (dim, dim)
        The matrix to check.
    dim : int, optional
        The matrix size (default 3).
    atol : float, optional
        Absolute tolerance of the check ``R @ R.T == I`` (default 1e-9).

    Returns
    -------
    numpy.ndarray, shape (dim, dim)
        ``value`` as a float64 array.

    Raises
    ------
    ValueError
        If ``value`` is not a finite ``dim x dim`` array, not orthonormal within ``atol``, or
        has a negative determinant.
    """
    arr = finite_array(name, value, shape=(dim, dim))
    if not np.allclose(arr @ arr.T, np.eye(dim), atol=atol) or np.linalg.det(arr) < 0:
        raise ValueError(f"{name} must be a rotation (orthonormal, det +1), got {show(arr)}")
    return arr


def ordered_pair(lo_name: str, lo: Any, hi_name: str, hi: Any) -> tuple[float, float]:
    """Two finite scalars with ``lo <= hi`` (e.g. the ends ``t_min``, ``t_max`` of a segment).

    Parameters
    ----------
    lo_name : str
        The name of the lower value, used in the error message.
    lo : object
        The lower value: a real number.
    hi_name : str
        The name of the upper value, used in the error message.
    hi : object
        The upper value: a real number.

    Returns
    -------
    lo, hi : float
        The two values as finite floats.

    Raises
    ------
    ValueError
        If either is not a finite real scalar, or ``lo > hi``.
    """
    a, b = finite_scalar(lo_name, lo), finite_scalar(hi_name, hi)
    if a > b:
        raise ValueError(f"{lo_name} must be <= {hi_name}, got {lo_name}={a!r}, {hi_name}={b!r}")
    return a, b


def pair(name: str, value: Any, what: str = "a pair") -> tuple[Any, Any]:
    """The two items of ``value`` (a pair such as ``(lower, upper)`` or a bracket ``(a, b)``).

    The items are unchecked; a ValueError naming ``name`` if it is not a sequence of exactly
    two items.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : sequence or numpy.ndarray
        The value to check: a sequence (not a string or bytes) or an array of two items.
    what : str, optional
        The expected value in words, for the message (default ``"a pair"``).

    Returns
    -------
    a, b : object
        The two items of ``value``.

    Raises
    ------
    ValueError
        If ``value`` is a string, not a sequence or array, or does not have exactly two items.
    """
    if isinstance(value, (str, bytes, np.str_, np.bytes_)) or not isinstance(
            value, (Sequence, np.ndarray)):
        raise ValueError(f"{name} must be {what}, got {show(value)}")
    try:
        a, b = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {what}, got {show(value)}") from None
    return a, b


def positive_array(name: str, value: ArrayLike, *, unit: str = "") -> NDArray[np.float64]:
    """A finite float array whose entries are all > 0 (``unit`` is named in the message).

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    value : array_like
        The value to check: an array of real numbers.
    unit : str, optional
        The unit of the entries, for the message (default ``""``: none).

    Returns
    -------
    numpy.ndarray
        ``value`` as a float64 array of finite entries > 0.

    Raises
    ------
    ValueError
        If ``value`` is not an array of finite real numbers, or an entry is <= 0.
    """
    arr = finite_array(name, value)
    if np.any(arr <= 0):
        suffix = f" ({unit})" if unit else ""
        raise ValueError(f"{name} must be > 0{suffix}, got {show(arr)}")
    return arr


def _all_finite(value: Any) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, np.ndarray):
        return value.dtype.kind not in "fc" or bool(np.all(np.isfinite(value)))
    if isinstance(value, np.floating):
        return bool(np.isfinite(value))
    if isinstance(value, (tuple, list)):
        return all(_all_finite(x) for x in value)
    if isinstance(value, dict):
        return all(_all_finite(x) for x in value.values())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return all(_all_finite(getattr(value, f.name)) for f in dataclasses.fields(value))
    return True


def finite_result(value: Any, what: str, **arguments: Any) -> Any:
    """``value`` (a float, an array, or a tuple/list of them) if every float in it is finite.

    Otherwise finite arguments overflowed inside the computation (``1.7e308`` squared, a
    division by ``5e-324``): a ValueError that names ``what`` was computed and every argument
    in ``arguments`` with its value -- never a silent ``inf`` or ``NaN``.

    Parameters
    ----------
    value : object
        The result to check: a float, an array, or a tuple, list, dict or dataclass of them
        (other objects count as finite).
    what : str
        What was computed, for the message.
    **arguments : object
        The arguments of the computation, by name, shown with their values in the message.

    Returns
    -------
    object
        ``value``, unchanged.

    Raises
    ------
    ValueError
        If a float in ``value`` is ``inf`` or ``NaN``.
    """
    if _all_finite(value):
        return value
    args = ", ".join(f"{k} = {show(a)}" for k, a in arguments.items())
    raise ValueError(f"{what}: not finite (floating-point overflow) for {args}: the "
                     f"arguments are too large or too small for this computation")


def returns_finite(func: Callable[..., Any]) -> Callable[..., Any]:
    """Decorator: the public function's result must be finite (:func:`finite_result`).

    The function runs with numpy's overflow warnings silenced; if finite arguments overflow
    inside it -- a float result of ``inf``/``NaN``, or Python's ``OverflowError`` / "math
    domain error" of an intermediate -- the caller gets a ValueError naming the function and
    every argument with its value instead.

    Parameters
    ----------
    func : callable
        The function to wrap.

    Returns
    -------
    callable
        The wrapped function, with the signature and metadata of ``func``
        (:func:`functools.wraps`); it raises ``ValueError`` where the result is not finite.
    """
    sig = inspect.signature(func)

    def fail(args: tuple[Any, ...], kwargs: dict[str, Any], why: str) -> ValueError:
        try:
            bound = sig.bind(*args, **kwargs)
            bound.apply_defaults()
            shown = {k: a for k, a in bound.arguments.items() if k != "self"}
        except TypeError:                                  # pragma: no cover - bad call
            shown = dict(enumerate(args))
        text = ", ".join(f"{k} = {show(a)}" for k, a in shown.items())
        return ValueError(f"{func.__name__}: {why} for {text}: the arguments are too large or "
                          f"too small for this computation")

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                out = func(*args, **kwargs)
        except OverflowError:
            raise fail(args, kwargs, "an intermediate overflows") from None
        except ValueError as exc:
            if str(exc) != "math domain error":
                raise
            raise fail(args, kwargs, "an intermediate leaves its domain (overflow)") from None
        if not _all_finite(out):
            raise fail(args, kwargs, "the result is not finite (floating-point overflow)")
        return out

    return wrapper


def broadcast(**arrays: ArrayLike) -> tuple[NDArray[np.float64], ...]:
    """The arrays broadcast against each other.

    A ValueError naming them and their shapes if they cannot be.

    Parameters
    ----------
    **arrays : array_like
        The arrays of real numbers, by argument name (the names are used in the messages).

    Returns
    -------
    tuple of numpy.ndarray
        The float64 arrays broadcast to their common shape, in the order given (read-only
        views, as from :func:`numpy.broadcast_arrays`).

    Raises
    ------
    ValueError
        If an array is not an array of real numbers, or the shapes do not broadcast.
    """
    arrs = [real_array(k, a) for k, a in arrays.items()]
    try:
        return tuple(np.broadcast_arrays(*arrs))
    except ValueError:
        shapes = ", ".join(f"{k} {a.shape}" for k, a in zip(arrays, arrs))
        raise ValueError(f"{' and '.join(arrays)} must have broadcastable shapes, got "
                         f"{shapes}") from None


def float_or_array(x: Any) -> "float | NDArray[np.float64]":
    """A 0-d result as a Python float, anything else as a float array.

    Parameters
    ----------
    x : array_like
        A number or an array convertible to float (not checked).

    Returns
    -------
    float or numpy.ndarray
        ``x`` as a ``float`` if it has 0 dimensions, else as a float array.
    """
    arr = np.asarray(x, dtype=float)
    return float(arr) if arr.ndim == 0 else arr


def pose_domain(name: str, domain: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(lower, upper)`` of a pose domain: two length-3 vectors ``(x, y, alpha)``.

    With ``lower <= upper`` (such as ``Field.domain``); else a ``ValueError`` naming ``name``.

    Parameters
    ----------
    name : str
        The argument's name, used in the error message.
    domain : pair of array_like, shape (3,)
        The bounds ``(lower, upper)``, each ``(x, y, alpha)`` (mm, mm, rad).

    Returns
    -------
    lower, upper : numpy.ndarray, shape (3,)
        The two bounds as float64 arrays, ``lower <= upper`` on every axis.

    Raises
    ------
    ValueError
        If ``domain`` is not a pair of finite length-3 vectors, or ``lower > upper`` on an
        axis.
    """
    lower, upper = pair(name, domain, "a pair (lower, upper) of (x, y, alpha) bounds, e.g. "
                                      "Field.domain")
    lo = finite_array(f"{name}[0]", lower, ndim=(1,), last=3)
    hi = finite_array(f"{name}[1]", upper, ndim=(1,), last=3)
    if np.any(lo > hi):
        j = int(np.flatnonzero(lo > hi)[0])
        raise ValueError(f"{name}: lower > upper on axis {j} ({lo[j]!r} > {hi[j]!r})")
    return lo, hi
