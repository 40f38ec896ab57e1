"""book/_ext/shared_forms.py: the site's reading of ``{eval}``, checked against what
JupyterLab shows for the same expression and against MyST-NB's ``{glue:text}``, which it
replaced (the migration kept every page's text: a glued number shows as it did)."""

from __future__ import annotations

import pathlib
import sys

import pytest
from IPython.core.formatters import PlainTextFormatter
from myst_nb.core.variables import format_plain_text

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import shared_forms as sf  # noqa: E402


def _plain(value) -> str:
    """The ``text/plain`` IPython makes of a value (what glue stores, what Lab shows)."""
    return PlainTextFormatter()(value)


def _lab(value) -> str:
    """What jupyterlab-myst shows for an expression's value: its text/plain, a string
    without its quotes (components/inlineExpression.tsx, PlainTextRenderer)."""
    import re

    return re.sub(r"^([\"'])(.*)\1$", r"\2", _plain(value), flags=re.S)


VALUES = {"ratio": 12.125, "n": 3, "word": "tighter than", "rows": {"a": 0.5, "b": 2},
          "big": 1234567.0, "tiny": 7.1e-15}


def lookup(key):
    if key in VALUES:
        return _plain(VALUES[key])
    raise KeyError(key)


@pytest.mark.parametrize("expression", ["ratio", "n", "word", "big", "tiny", 'rows["a"]',
                                        'f"{ratio:.1f}"', 'f"{n} of {big:.0f}"',
                                        "f\"{rows['b']:d} %\"", 'f"{tiny:.1e}"'])
def test_the_site_shows_what_jupyterlab_shows(expression):
    shown = sf.evaluate(expression, lookup)
    assert shown == _lab(eval(expression, {}, dict(VALUES)))  # noqa: S307 - test values


@pytest.mark.parametrize("value, spec", [(12.125, ".1f"), (3, "d"), (0.4567, ".0%"),
                                         ("tighter than", "s"), (7.1e-15, ".1e")])
def test_an_f_string_formats_as_glue_text_did(value, spec):
    # {glue:text}`key:spec` -> {eval}`f"{key:spec}"`: the same text
    assert sf.evaluate(f'f"{{key:{spec}}}"', lambda k: _plain(value)) == format_plain_text(
        _plain(value), spec)


def test_the_registry_reads_a_key_made_in_a_loop():
    glued = {"err_global": _plain(41.5), "word_cons": _plain("lower")}
    assert sf.evaluate('glued["err_global"]', glued.__getitem__) == "41.5"
    assert sf.evaluate('glued["word_cons"]', glued.__getitem__) == "lower"
    assert sf.evaluate("f\"{glued['err_global']:.0f} mm\"", glued.__getitem__) == "42 mm"


@pytest.mark.parametrize("expression", ["len(x)", "x.y", "x + 1", "x[i]", "f'{x:{w}}'",
                                        "__import__('os')", "lambda: 1"])
def test_anything_but_names_subscripts_and_f_strings_is_refused(expression):
    with pytest.raises(sf.EvalError):
        sf.expression_names(expression)


def test_names_are_those_the_expression_reads():
    assert sf.expression_names("f\"{a:.1f} {b['k']} {c}\"") == ["a", "b", "c"]
    assert sf.expression_names("x") == ["x"]


def test_a_missing_value_is_an_error_not_a_blank():
    with pytest.raises(KeyError):
        sf.evaluate("missing", lookup)
