"""Solving equations f(x) = 0 (thesis appendix A.1).

The thesis finds camera parameters as roots of residual functions with Newton's method (A.1).
This package solves them with :mod:`scipy.optimize` (:func:`find_root`): Brent's method when a
sign-changing bracket is known, Newton/secant from a start value otherwise -- the start value
being, as A.1 recommends, the joint-based estimate or the last frame's solution.
:func:`newton_iterates` is the plain iteration (A.1), kept for teaching and for the book's
convergence table.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy import optimize

from worldmodel.core import validation as v
from worldmodel.core.exceptions import NoRootError

__all__ = ["newton_iterates", "find_root"]

#: The largest number of iterations of :func:`newton_iterates` and :func:`find_root`.
MAX_ITER = 1_000_000


def newton_iterates(f: Callable[[float], float], fprime: Callable[[float], float], x0: float,
                    steps: int = 8) -> list[float]:
    r"""The iterates of Newton's method exactly as (A.1).

    .. math:: x_{j+1} := x_j + z_j \quad\text{with } z_j \text{ from } f'(x_j)\,z_j = -f(x_j)

    Parameters
    ----------
    f, fprime : callable
        The function and its derivative, each taking and returning a float.
    x0 : float
        Start value, finite.
    steps : int, optional
        Number of steps, >= 0 and <= :data:`MAX_ITER` (default 8).

    Returns
    -------
    list of float
        The iterates ``[x_0, x_1, ..., x_steps]``.

    Raises
    ------
    ValueError
        If ``f`` or ``fprime`` is not callable, ``x0`` is not finite or ``steps`` is not an
        integer in ``[0, MAX_ITER]``.
    NoRootError
        If the derivative vanishes (or is not finite) at an iterate (the step is undefined), or
        an iterate is not finite (the iteration diverged).
    """
    v.function("f", f)
    v.function("fprime", fprime)
    x = v.finite_scalar("x0", x0)
    steps = v.integer("steps", steps, minimum=0, maximum=MAX_ITER)
    out = [x]
    for j in range(steps):
        d = float(fprime(x))
        if d == 0.0 or not np.isfinite(d):
            raise NoRootError(f"f'(x_{j}) = {d!r} at x_{j} = {x!r}: the Newton step is undefined")
        x = x + (-float(f(x)) / d)
        if not math.isfinite(x):
            raise NoRootError(f"the Newton iteration diverged: x_{j + 1} = {x!r} (from x_{j} = "
                              f"{out[-1]!r})")
        out.append(x)
    return out


def find_root(f: Callable[[float], float], *, x0: float | None = None,
              bracket: tuple[float, float] | None = None,
              fprime: Callable[[float], float] | None = None,
              xtol: float = 1e-12, maxiter: int = 100) -> float:
    """A root of ``f`` by :mod:`scipy.optimize`.

    With ``bracket = (a, b)`` where ``f(a)`` and ``f(b)`` differ in sign, Brent's method
    (guaranteed to converge, the root lies in ``[a, b]``). Otherwise Newton's method from ``x0``
    (secant if no ``fprime`` is given); if a ``bracket`` is also given then, the root must lie in
    it.

    Parameters
    ----------
    f : callable
        The function, taking and returning a float.
    x0 : float, optional
        Start value of Newton's method (or the secant method), finite; needed unless the
        ``bracket`` changes sign.
    bracket : tuple of float, optional
        ``(a, b)``, finite, ``a < b``: the interval the root must lie in.
    fprime : callable, optional
        The derivative of ``f``, for Newton's method; without it the secant method is used.
    xtol : float, optional
        Absolute tolerance of the root, > 0 (default 1e-12).
    maxiter : int, optional
        Largest number of iterations, >= 1 and <= :data:`MAX_ITER` (default 100).

    Returns
    -------
    float
        A root of ``f``: in ``[a, b]`` if a ``bracket`` is given (``a`` or ``b`` itself if
        ``f`` vanishes there).

    Raises
    ------
    ValueError
        If an argument is invalid (``f`` or ``fprime`` not callable, ``xtol`` not > 0,
        ``maxiter`` out of range, ``x0`` or the ends of ``bracket`` not finite, ``bracket``
        not a pair with ``a < b``), or neither a ``bracket`` nor ``x0`` is given.
    NoRootError
        If ``f`` is not finite at the ends of the bracket, the bracket does not change sign
        and no ``x0`` is given, or Newton does not converge, or it converges outside the
        bracket.
    """
    v.function("f", f)
    if fprime is not None:
        v.function("fprime", fprime)
    xtol = v.positive_scalar("xtol", xtol)
    maxiter = v.integer("maxiter", maxiter, minimum=1, maximum=MAX_ITER)
    if x0 is not None:
        v.finite_scalar("x0", x0)
    if bracket is not None:
        b0, b1 = v.pair("bracket", bracket, "a pair (a, b) or None")
        a = v.finite_scalar("bracket[0]", b0)
        b = v.finite_scalar("bracket[1]", b1)
        if not a < b:
            raise ValueError(f"bracket must satisfy bracket[0] < bracket[1], got {bracket!r}")
        fa, fb = float(f(a)), float(f(b))
        if not (math.isfinite(fa) and math.isfinite(fb)):
            raise NoRootError(f"f is not finite at the ends of the bracket [{a!r}, {b!r}] "
                              f"(f = {fa!r}, {fb!r})")
        if fa == 0.0:
            return a
        if fb == 0.0:
            return b
        if np.sign(fa) != np.sign(fb):
            return float(optimize.brentq(f, a, b, xtol=xtol, maxiter=maxiter))
        if x0 is None:
            raise NoRootError(
                f"f does not change sign on the bracket [{a!r}, {b!r}] (f = {fa:.3g}, {fb:.3g}); "
                "pass a start value x0"
            )
    if x0 is None:
        raise ValueError("find_root needs a bracket with a sign change or a start value x0")
    start = v.finite_scalar("x0", x0)
    x1 = start + 1e-3
    if x1 == start or not math.isfinite(x1):      # a huge start: a relative second point
        x1 = start - math.copysign(abs(start) * 1e-8, start)
    try:
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            res = optimize.root_scalar(f, x0=start, fprime=fprime,
                                       method="newton" if fprime is not None else "secant",
                                       x1=None if fprime is not None else x1,
                                       xtol=xtol, maxiter=maxiter)
    except (ArithmeticError, RuntimeError) as exc:
        raise NoRootError(f"no convergence from x0 = {start!r}: {exc}") from None
    if not res.converged or not np.isfinite(res.root):
        raise NoRootError(f"no convergence from x0 = {start!r}: {res.flag}")
    root = float(res.root)
    if bracket is not None and not (a <= root <= b):
        raise NoRootError(f"the root found from x0 = {start!r}, {root!r}, lies outside {bracket!r}")
    return root
