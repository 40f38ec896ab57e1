"""Tests of worldmodel.core.roots: Newton's method (A.1) and the scipy-based root finder.

Reference roots: the Dottie number (cos x = x), pi and 2 pi for sin, closed-form roots of
polynomials, and scipy.optimize.brentq run directly by the test.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import optimize

from worldmodel.core.roots import find_root, newton_iterates
from worldmodel.core.exceptions import NoRootError

from ._refs import CHEAP


DOTTIE = 0.7390851332151607          # the fixed point of cos, cos x* = x*


def f_cos(x):
    return math.cos(x) - x


def df_cos(x):
    return -math.sin(x) - 1.0


def test_dottie_reference_eq_A_1():
    """eq-A-1: the reference root of cos x - x, checked against scipy.optimize.brentq."""
    ref = optimize.brentq(f_cos, 0.0, 1.0, xtol=1e-15)
    assert ref == pytest.approx(DOTTIE, abs=1e-15)
    assert math.cos(DOTTIE) == pytest.approx(DOTTIE, abs=1e-15)


def test_newton_iterates_follow_the_rule_eq_A_1():
    """eq-A-1: x_{j+1} = x_j + z_j with f'(x_j) z_j = -f(x_j); returns x_0 .. x_steps."""
    xs = newton_iterates(f_cos, df_cos, 1.0, steps=6)
    assert len(xs) == 7
    assert xs[0] == 1.0
    for a, b in zip(xs, xs[1:]):
        z = b - a
        assert df_cos(a) * z == pytest.approx(-f_cos(a), rel=1e-12, abs=1e-16)
    # first step by hand: x1 = 1 - (cos 1 - 1) / (-sin 1 - 1)
    assert xs[1] == pytest.approx(1.0 - (math.cos(1.0) - 1.0) / (-math.sin(1.0) - 1.0),
                                  rel=1e-15)
    assert newton_iterates(f_cos, df_cos, 1.0, steps=0) == [1.0]


def test_newton_converges_quadratically_eq_A_1():
    """eq-A-1: |x_{j+1} - x*| <= C |x_j - x*|^2 with a modest C (footnote 1 of A.1).

    Theory: C ~ |f''(x*)| / (2 |f'(x*)|) = cos x* / (2 (1 + sin x*)) ~ 0.22.
    """
    x_star = optimize.brentq(f_cos, 0.0, 1.0, xtol=1e-15)
    xs = newton_iterates(f_cos, df_cos, 1.0, steps=8)
    errors = [abs(x - x_star) for x in xs]
    c_theory = math.cos(x_star) / (2.0 * (1.0 + math.sin(x_star)))
    checked = 0
    for e, e_next in zip(errors, errors[1:]):
        if e > 1e-7:                      # above round-off
            assert e_next <= 0.5 * e * e
            assert e_next / (e * e) == pytest.approx(c_theory, rel=0.3)
            checked += 1
    assert checked >= 2
    assert errors[-1] <= 1e-15
    # quadratic, not merely linear: the exponent of the error doubles
    assert errors[2] < errors[1] ** 1.8


def test_newton_start_value_decides_the_root_eq_A_1():
    """eq-A-1: sin has many roots; from 3.0 Newton finds pi, from 6.0 it finds 2 pi."""
    assert newton_iterates(math.sin, math.cos, 3.0, steps=6)[-1] == pytest.approx(math.pi,
                                                                                abs=1e-14)
    assert newton_iterates(math.sin, math.cos, 6.0, steps=6)[-1] == pytest.approx(2 * math.pi,
                                                                                abs=1e-14)
    assert find_root(math.sin, x0=3.0) == pytest.approx(math.pi, abs=1e-10)
    assert find_root(math.sin, x0=6.0) == pytest.approx(2 * math.pi, abs=1e-10)
    assert find_root(math.sin, x0=3.0, fprime=math.cos) == pytest.approx(math.pi, abs=1e-12)
    assert find_root(math.sin, x0=6.0, fprime=math.cos) == pytest.approx(2 * math.pi, abs=1e-12)


def test_newton_zero_derivative_raises_eq_A_1():
    """eq-A-1: f'(x_j) = 0 makes the step undefined: NoRootError (a ValueError)."""
    with pytest.raises(NoRootError, match="f'"):
        newton_iterates(lambda x: x * x - 1.0, lambda x: 2.0 * x, 0.0, steps=3)
    assert issubclass(NoRootError, ValueError)


def test_find_root_with_bracket_eq_A_1():
    """eq-A-1: a sign-changing bracket gives the root in it (cos x - x on [0, 1])."""
    r = find_root(f_cos, bracket=(0.0, 1.0))
    assert 0.0 <= r <= 1.0
    assert r == pytest.approx(DOTTIE, abs=1e-11)
    assert r == pytest.approx(optimize.brentq(f_cos, 0.0, 1.0), abs=1e-11)
    # a root exactly at an end of the bracket is returned as is
    assert find_root(lambda x: x - 2.0, bracket=(2.0, 5.0)) == 2.0
    assert find_root(lambda x: x - 5.0, bracket=(2.0, 5.0)) == 5.0


def test_find_root_with_start_value_eq_A_1():
    """eq-A-1: without a bracket, Newton (with f') or secant (without) from x0."""
    assert find_root(f_cos, x0=0.5) == pytest.approx(DOTTIE, abs=1e-11)
    assert find_root(f_cos, x0=0.5, fprime=df_cos) == pytest.approx(DOTTIE, abs=1e-12)
    assert find_root(lambda x: x ** 3 - 2.0, x0=1.0) == pytest.approx(2.0 ** (1 / 3), abs=1e-11)


def test_find_root_no_sign_change_no_x0_raises_eq_A_1():
    """eq-A-1: x^2 - 4 has no sign change on (-3, 3) (f = 5 at both ends): NoRootError."""
    with pytest.raises(NoRootError, match="sign"):
        find_root(lambda x: x * x - 4.0, bracket=(-3.0, 3.0))


def test_find_root_no_sign_change_but_x0_eq_A_1():
    """eq-A-1: the constraint (bracket) resolves the ambiguity; x0 picks the root in it."""
    r = find_root(lambda x: x * x - 4.0, bracket=(-3.0, 3.0), x0=1.5)
    assert r == pytest.approx(2.0, abs=1e-10)
    r = find_root(lambda x: x * x - 4.0, bracket=(-3.0, 3.0), x0=-1.5)
    assert r == pytest.approx(-2.0, abs=1e-10)


def test_find_root_outside_bracket_raises_eq_A_1():
    """eq-A-1: sin > 0 on [1, 2]; from x0 = 3 Newton finds pi, outside the bracket: NoRootError."""
    with pytest.raises(NoRootError, match="outside"):
        find_root(math.sin, bracket=(1.0, 2.0), x0=3.0)


def test_find_root_no_convergence_raises_eq_A_1():
    """eq-A-1: x^2 + 1 has no real root: the iteration does not converge, NoRootError."""
    with pytest.raises(NoRootError):
        find_root(lambda x: x * x + 1.0, x0=0.5, fprime=lambda x: 2.0 * x, maxiter=50)


@CHEAP
@given(r=st.floats(-100.0, 100.0), lo=st.floats(0.01, 50.0), hi=st.floats(0.01, 50.0))
def test_find_root_bracket_property_eq_A_1(r, lo, hi):
    """eq-A-1: (x - r)(x^2 + 1) has the single real root r; any bracket around it finds r."""
    def f(x):
        return (x - r) * (x * x + 1.0)

    got = find_root(f, bracket=(r - lo, r + hi))
    assert r - lo <= got <= r + hi
    assert got == pytest.approx(r, abs=1e-9)


@CHEAP
@given(r=st.floats(0.5, 50.0), dx=st.floats(-0.2, 0.2))
def test_newton_from_nearby_start_finds_sqrt_eq_A_1(r, dx):
    """eq-A-1: Newton on x^2 - r^2 from a start within 20 % of r converges to r."""
    xs = newton_iterates(lambda x: x * x - r * r, lambda x: 2.0 * x, r * (1.0 + dx), steps=10)
    assert xs[-1] == pytest.approx(r, rel=1e-14)


@pytest.mark.parametrize("call, match", [
    (lambda: newton_iterates(f_cos, df_cos, float("nan")), "x0"),
    (lambda: newton_iterates(f_cos, df_cos, 1.0, steps=-1), "steps"),
    (lambda: newton_iterates(f_cos, df_cos, 1.0, steps=2.5), "steps"),
    (lambda: find_root(f_cos), "x0"),
    (lambda: find_root(f_cos, bracket=(float("nan"), 1.0)), r"bracket\[0\]"),
    (lambda: find_root(f_cos, bracket=(0.0, float("inf"))), r"bracket\[1\]"),
    (lambda: find_root(f_cos, bracket=(1.0, 0.0)), "bracket"),
    (lambda: find_root(f_cos, bracket=(1.0, 1.0)), "bracket"),
    (lambda: find_root(f_cos, x0=float("nan")), "x0"),
])
def test_roots_bad_input_eq_A_1(call, match):
    """eq-A-1: bad start values, step counts and brackets raise ValueError naming the argument."""
    with pytest.raises(ValueError, match=match):
        call()
