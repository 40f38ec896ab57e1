"""worldmodel.book.phrases: the phrases the chapters build around computed numbers (issue 23).

The expected strings are written from the rule each function states (English number
agreement, "n times" with n >= 1, shares that round to zero), not copied from its output.
"""

from __future__ import annotations

import math
import re

import pytest
from hypothesis import given, settings, strategies as st

from worldmodel.book import phrases as ph


@pytest.mark.parametrize("n, word, many, want", [
    (1, "frame", None, "1 frame"), (0, "frame", None, "0 frames"), (2, "box", None, "2 boxes"),
    (1, "box", None, "1 box"), (5, "ray", None, "5 rays"), (3, "match", None, "3 matches"),
    (2, "time", None, "2 times"), (2, "vertex", "vertices", "2 vertices"),
])
def test_count_agrees_in_number(n, word, many, want):
    assert ph.count(n, word, many) == want


@pytest.mark.parametrize("bad", [-1, 1.5, math.nan, math.inf])
def test_count_refuses_what_is_no_count(bad):
    with pytest.raises(ValueError, match="n = "):
        ph.count(bad, "frame")


@pytest.mark.parametrize("share, want", [
    (0.0, "0 %"), (0.0004, "less than 0.1 %"), (0.123, "12.3 %"), (1.0, "100 %"),
    (0.99996, "more than 99.9 %"), (0.5, "50.0 %"),
])
def test_percent_never_says_zero_for_a_nonzero_share(share, want):
    assert ph.percent(share) == want


@given(st.floats(1e-9, 1.0))
@settings(max_examples=200, deadline=None, derandomize=True, database=None)
def test_a_positive_share_never_reads_as_zero(share):
    assert ph.percent(share) != "0.0 %"


@pytest.mark.parametrize("a, b, want", [
    (8.0, 2.0, "4.0 times faster"), (2.0, 8.0, "4.0 times slower"),
    (1.0, 1.001, "about the same"), (25.0, 1.0, "25 times faster"),
])
def test_ratio_states_a_factor_of_at_least_one(a, b, want):
    assert ph.ratio(a, b, "faster", "slower") == want


@given(st.floats(1e-3, 1e3), st.floats(1e-3, 1e3))
@settings(max_examples=200, deadline=None, derandomize=True, database=None)
def test_ratio_factor_is_never_below_one(a, b):
    m = re.match(r"([\d.]+) times", ph.ratio(a, b))
    if m:
        assert float(m.group(1)) >= 1.0
        # the factor is the larger over the smaller, to the digits printed
        assert float(m.group(1)) == pytest.approx(max(a, b) / min(a, b), rel=0.06)


@pytest.mark.parametrize("x, want", [
    (0.0, "0"), (0.4213, "0.421"), (12.3456, "12.3"), (2.3e-7, "2.3 × 10⁻⁷"), (-3.5e8, "-3.5 × 10⁸"),
])
def test_number_has_no_computer_exponent(x, want):
    assert ph.number(x) == want


def test_at_most_says_exactly_zero():
    assert ph.at_most(0.0, "°") == "exactly 0°"
    assert ph.at_most(4.2e-10, "mm") == "at most 4.2 × 10⁻¹⁰ mm"


def test_span_and_listing():
    assert ph.span(2.14, 4.71, "mm") == "2.14–4.71 mm"
    assert ph.span(3.0, 3.0, "°") == "3°"
    assert ph.listing(["a"]) == "a" and ph.listing(["a", "b", "c"]) == "a, b and c"
    with pytest.raises(ValueError, match="lo = "):
        ph.span(2.0, 1.0)


def test_compare_within_tolerance():
    assert ph.compare(1.03, 1.0) == "as tight as"
    assert ph.compare(0.5, 1.0) == "tighter than"
    assert ph.compare(2.0, 1.0) == "looser than"
