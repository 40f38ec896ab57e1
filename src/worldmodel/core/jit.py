"""The one place where the package's compiled kernels get their numba options.

Both locators of chapter 4 -- the constraint locator
(:mod:`worldmodel.localization.constraint_kernels`) and the particle filter
(:mod:`worldmodel.localization.particle_kernels`) -- run their inner loops as numba-compiled
functions, compiled with the same options so that neither is favoured:

* ``cache=True``: the machine code is written next to the module (``__pycache__``) on the
  first call and loaded from there by every later process, so the compile time (seconds) is
  paid once per machine and never inside a timed step;
* ``error_model="numpy"``: a float division by zero gives ``inf``/``nan`` as in numpy instead
  of raising (the kernels test for it where it matters), which spares a branch per division;
* no ``fastmath``: the interval code rounds outwards and relies on IEEE semantics.

Set the environment variable ``NUMBA_DISABLE_JIT=1`` to run every kernel as plain Python
(slow, but debuggable); the results are the same.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numba

__all__ = ["JIT_OPTIONS", "njit", "wrap_scalar", "cos_range_scalar"]

F = TypeVar("F", bound=Callable[..., Any])

#: the numba options of every kernel of the package
JIT_OPTIONS: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}


def njit(func: F) -> F:
    """``numba.njit`` with :data:`JIT_OPTIONS` (used as a plain decorator).

    Parameters
    ----------
    func : callable
        The function to compile: plain Python that numba's nopython mode accepts.

    Returns
    -------
    callable
        The numba dispatcher of ``func``, compiled lazily on its first call (or run as plain
        Python with ``NUMBA_DISABLE_JIT=1``).
    """
    return numba.njit(**JIT_OPTIONS)(func)  # type: ignore[no-any-return]


# the compiled twins of core.geometry's scalar helpers, one per process for all kernels
from worldmodel.core import geometry as _geometry  # noqa: E402 - after njit

#: :func:`worldmodel.core.geometry.wrap_scalar`, compiled: an angle to (-pi, pi]
wrap_scalar = njit(_geometry.wrap_scalar)
#: :func:`worldmodel.core.geometry.cos_range_scalar`, compiled
cos_range_scalar = njit(_geometry.cos_range_scalar)
