r"""Sentences from numbers: the phrases the chapters build around a computed value.

A number the book quotes is computed in a cell and glued into the prose (``{glue:text}``). The
words around it often depend on the value: "1 frame" but "3 frames", "less than 0.1 %" rather
than "0.0 %", "4.2 times faster" or "1.2 times slower" rather than "0.83 times faster". These
functions write such phrases the way a person would, so that no page says "ray(s)", "1 box(es)",
"after a median of 1 frames", "(to 0.0e+00°)" or "1.21 times lower". The site test
(``tests/site/test_reading.py``) scans the built pages for those machine-made forms.

>>> count(1, "frame")
'1 frame'
>>> count(3, "box", "boxes")
'3 boxes'
>>> percent(0.0004)
'less than 0.1 %'
>>> ratio(0.25, 1.0, "faster", "slower")
'4.0 times slower'
"""

from __future__ import annotations

import math
from collections.abc import Iterable

__all__ = ["count", "plural", "number", "percent", "ratio", "span", "at_most", "compare",
           "listing"]


def _finite(name: str, value: float) -> float:
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{name} = {value!r} must be a finite number")
    return x


def plural(n: float, word: str, many: str | None = None) -> str:
    """``word`` or its plural for the count ``n`` (without the number).

    Parameters
    ----------
    n : float
        The count; exactly 1 takes the singular.
    word : str
        The singular.
    many : str, optional
        The plural; by default ``word + "s"`` (``word + "es"`` after s, x, z, ch, sh).

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``n`` is not finite.
    """
    if _finite("n", n) == 1:
        return word
    if many is not None:
        return many
    return word + ("es" if word.endswith(("s", "x", "z", "ch", "sh")) else "s")


def count(n: int, word: str, many: str | None = None) -> str:
    """``"1 frame"``, ``"3 frames"``: a count with its noun in the right number.

    Parameters
    ----------
    n : int
        The count, a whole number >= 0.
    word, many : str
        Singular and (optional) plural, as in :func:`plural`.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``n`` is negative or not a whole number.
    """
    x = _finite("n", n)
    if x < 0 or x != int(x):
        raise ValueError(f"n = {n!r} must be a whole number >= 0")
    return f"{int(x)} {plural(x, word, many)}"


def number(x: float, digits: int = 3) -> str:
    """``x`` with ``digits`` significant digits, without an exponent for everyday sizes.

    Values that round to zero are written ``"0"``; magnitudes below 1e-3 or from 1e6 on are
    written as ``"2.3 × 10⁻⁷"`` (never ``"2.3e-07"``).

    Parameters
    ----------
    x : float
        A finite number.
    digits : int
        Significant digits, 1 to 6.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``x`` is not finite, or ``digits`` does not lie in [1, 6].
    """
    x = _finite("x", x)
    if not 1 <= int(digits) <= 6:
        raise ValueError(f"digits = {digits!r} must lie in [1, 6]")
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e6:
        s = f"{x:.{digits}g}"
        if "e" not in s:
            return s
        return f"{x:.0f}"
    mant, exp = f"{x:.{digits - 1}e}".split("e")
    sup = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")
    mant = mant.rstrip("0").rstrip(".") if "." in mant else mant
    return f"{mant} × 10{str(int(exp)).translate(sup)}"


def percent(share: float, decimals: int = 1) -> str:
    """A share (0.123) as a percentage (``"12.3 %"``); one that rounds to zero is said as
    ``"less than 0.1 %"``, a share just under one as ``"more than 99.9 %"``, and exactly 0 and
    1 as ``"0 %"`` and ``"100 %"``.

    Parameters
    ----------
    share : float
        The share, in [0, 1].
    decimals : int
        Decimals of the percentage, 0 to 3.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``share`` is not finite or does not lie in [0, 1], or ``decimals`` does not lie
        in [0, 3].
    """
    s = _finite("share", share)
    if not 0.0 <= s <= 1.0:
        raise ValueError(f"share = {share!r} must lie in [0, 1]")
    if not 0 <= int(decimals) <= 3:
        raise ValueError(f"decimals = {decimals!r} must lie in [0, 3]")
    step = 10.0 ** -decimals
    p = 100.0 * s
    if p in (0.0, 100.0):
        return f"{p:.0f} %"
    if 0 < p < 0.5 * step:
        return f"less than {step:.{decimals}f} %"
    if 100 - 0.5 * step < p < 100:
        return f"more than {100 - step:.{decimals}f} %"
    return f"{p:.{decimals}f} %"


def ratio(a: float, b: float, more: str = "larger", less: str = "smaller",
          digits: int = 2) -> str:
    """How ``a`` compares with ``b`` as "n times more" or "n times less", always with n >= 1.

    ``ratio(8, 2, "faster", "slower")`` is ``"4.0 times faster"``, ``ratio(2, 8, ...)`` is
    ``"4.0 times slower"`` (never "0.25 times faster" or "times lower"); when they differ by
    less than 0.5 % it returns ``"about the same"``.

    Parameters
    ----------
    a, b : float
        Positive values; the phrase says how ``a`` relates to ``b``.
    more, less : str
        The comparatives for a > b and a < b.
    digits : int
        Significant digits of the factor (at least 2).

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``a`` or ``b`` is not finite or not positive.
    """
    a, b = _finite("a", a), _finite("b", b)
    if a <= 0:
        raise ValueError(f"a = {a!r} must be positive")
    if b <= 0:
        raise ValueError(f"b = {b!r} must be positive")
    f = a / b
    if abs(f - 1.0) < 0.005:
        return "about the same"
    word = more if f > 1 else less
    f = f if f > 1 else 1.0 / f
    d = max(2, int(digits))
    return f"{f:.0f} times {word}" if f >= 10 ** (d - 1) else f"{f:.{d - 1}f} times {word}"


def span(lo: float, hi: float, unit: str = "", digits: int = 3) -> str:
    """A range ``"2.1–4.7 mm"`` (an en dash, the unit once); equal ends give one value.

    Parameters
    ----------
    lo, hi : float
        The ends, lo <= hi.
    unit : str
        The unit, written after the range: a degree sign is attached, every other unit is
        spaced (``"2–4 mm"``, ``"2–4°"``).
    digits : int
        Significant digits, as in :func:`number`.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``lo`` or ``hi`` is not finite, or ``lo > hi``; as :func:`number` for ``digits``
        outside [1, 6].
    """
    lo, hi = _finite("lo", lo), _finite("hi", hi)
    if lo > hi:
        raise ValueError(f"lo = {lo!r} must not exceed hi = {hi!r}")
    a, b = number(lo, digits), number(hi, digits)
    body = a if a == b else f"{a}–{b}"
    if not unit:
        return body
    return f"{body}{unit}" if unit == "°" else f"{body} {unit}"


def at_most(x: float, unit: str = "", digits: int = 2) -> str:
    """``"at most 3.2 × 10⁻⁷ mm"``, or ``"exactly 0 mm"`` when ``x`` is zero (an error that
    vanishes is said so, not printed as ``0.0e+00``).

    Parameters
    ----------
    x : float
        A bound, >= 0.
    unit : str
        Its unit (a degree sign is attached, others spaced).
    digits : int
        Significant digits.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``x`` is not finite or is negative; as :func:`number` for ``digits`` outside
        [1, 6] (when ``x`` is not zero).
    """
    x = _finite("x", x)
    if x < 0:
        raise ValueError(f"x = {x!r} must be >= 0")
    u = "" if not unit else (unit if unit == "°" else f" {unit}")
    if x == 0:
        return f"exactly 0{u}"
    return f"at most {number(x, digits)}{u}"


def compare(a: float, b: float, within: float = 0.05, better: str = "tighter than",
            worse: str = "looser than", same: str = "as tight as") -> str:
    """``"tighter than"``, ``"as tight as"`` or ``"looser than"``: ``a`` against ``b`` for a
    size where smaller is better, "as ... as" when they differ by at most ``within`` of ``b``.

    Parameters
    ----------
    a, b : float
        The sizes compared (``b`` > 0).
    within : float
        The relative tolerance for "as ... as", in [0, 1).
    better, worse, same : str
        The three phrases.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``a`` or ``b`` is not finite, ``b <= 0``, or ``within`` does not lie in [0, 1).
    """
    a, b = _finite("a", a), _finite("b", b)
    if b <= 0:
        raise ValueError(f"b = {b!r} must be positive")
    if not 0 <= within < 1:
        raise ValueError(f"within = {within!r} must lie in [0, 1)")
    if abs(a - b) <= within * b:
        return same
    return better if a < b else worse


def listing(items: Iterable[str], conjunction: str = "and") -> str:
    """``"a"``, ``"a and b"``, ``"a, b and c"``.

    Parameters
    ----------
    items : iterable of str
        At least one item.
    conjunction : str
        The word before the last item.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If ``items`` is empty.
    """
    xs = [str(i) for i in items]
    if not xs:
        raise ValueError("items = [] must hold at least one item")
    if len(xs) == 1:
        return xs[0]
    return f"{', '.join(xs[:-1])} {conjunction} {xs[-1]}"
