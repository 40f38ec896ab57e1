"""Sphinx extension: the two MyST forms the chapters share with JupyterLab (jupyterlab-myst).

The chapters are read twice: by Sphinx (MyST-NB) for the site and the PDF, and by
jupyterlab-myst when a student reruns them in JupyterLab (``make lab``). MyST-NB's glue roles
and directives do not exist in jupyterlab-myst, so the chapters use two forms that render in
both:

``{eval}`name```
    An inline value. In JupyterLab, jupyterlab-myst evaluates the expression in the kernel
    when the Markdown cell is run. On the site, this role evaluates it against the values the
    page *glued* (``book.glue_text(name=name)`` in a cell above): the expression may be a
    name, a subscript of one with a constant (``rows["tracking"]``) or an f-string over those
    (``f"{ratio:.1f}"``); nothing else (no calls), so that what the site shows is what the
    kernel shows. MyST-NB's own ``eval`` role needs a live kernel while Sphinx parses
    (``nb_execution_mode: inline``) and is replaced here; the chapters are executed through
    jupyter-cache.

````{figure}```` without an argument, with ``:name:``
    A numbered figure whose content is the glued output of the same name
    (``book.glue_figure("fig-3-2", fig)``). jupyterlab-myst renders the caption below the
    figure cell, whose output shows the figure; here the glued output is pasted into the
    figure (MyST-NB's ``glue:figure``). With an argument, ``figure`` is the usual image figure.

Unknown names and forbidden expressions are build errors that name the page, the line and the
expression.
"""

from __future__ import annotations

import ast
from typing import Any

from docutils import nodes
from docutils.parsers.rst import directives as spec
from sphinx.application import Sphinx
from sphinx.directives.patches import Figure
from sphinx.util import logging

logger = logging.getLogger(__name__)


class EvalError(ValueError):
    """An ``{eval}`` expression the site cannot evaluate (not allowed, or not glued)."""


def expression_names(expression: str) -> list[str]:
    """The names an ``{eval}`` expression reads, after checking that it has the allowed form.

    >>> expression_names('f"{rows[\\'a\\']:.1f} and {n}"')
    ['rows', 'n']
    """
    try:
        tree = ast.parse(expression.strip(), mode="eval")
    except SyntaxError as err:
        raise EvalError(f"not a Python expression: {expression!r} ({err.msg})") from None
    names: list[str] = []

    def walk(node: ast.AST) -> None:
        if isinstance(node, ast.Name):
            names.append(node.id)
        elif isinstance(node, ast.Constant):
            pass
        elif isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant):
            walk(node.value)
        elif isinstance(node, ast.JoinedStr):
            for part in node.values:
                walk(part)
        elif isinstance(node, ast.FormattedValue):
            walk(node.value)
            if node.format_spec is not None:
                for part in node.format_spec.values:  # a JoinedStr of constants
                    if not isinstance(part, ast.Constant):
                        raise EvalError(f"a computed format spec in {expression!r}")
        else:
            raise EvalError(
                f"{expression!r}: an {{eval}} expression is a name, a subscript with a "
                f"constant or an f-string of those, not {type(node).__name__}")

    walk(tree.body)
    return names


def _value(text: str) -> Any:
    """A glued value from its ``text/plain``: the Python literal it spells, else the text."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        return text


#: the kernel's registry of glued values (``worldmodel.plotting.glued``): ``glued["key"]``
#: reads the value glued under ``key``
REGISTRY = "glued"


def evaluate(expression: str, lookup) -> str:
    """The text an ``{eval}`` expression shows, with ``lookup(key) -> text/plain``.

    A name reads the value glued under that name, ``glued["key"]`` the value glued under
    ``key``. A bare name or registry entry shows its ``text/plain`` as JupyterLab does (a
    string without its quotes); an f-string is formatted with the glued values."""
    names = expression_names(expression)
    tree = ast.parse(expression.strip(), mode="eval").body
    keys = [node.slice.value for node in ast.walk(tree)
            if isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name)
            and node.value.id == REGISTRY]
    if any(not isinstance(k, str) for k in keys):
        raise EvalError(f"{expression!r}: {REGISTRY}[...] takes a string key")
    texts = {name: lookup(name) for name in names if name != REGISTRY}
    registry = {key: lookup(key) for key in keys}
    direct = (texts.get(tree.id) if isinstance(tree, ast.Name) else
              registry.get(tree.slice.value) if keys and isinstance(tree, ast.Subscript)
              and isinstance(tree.value, ast.Name) and tree.value.id == REGISTRY else None)
    if direct is not None:
        value = _value(direct)
        return value if isinstance(value, str) else direct
    namespace = {name: _value(text) for name, text in texts.items()}
    if keys:
        namespace[REGISTRY] = {key: _value(text) for key, text in registry.items()}
    value = eval(compile(ast.Expression(tree), "<eval>", "eval"),  # noqa: S307 - checked form
                 {"__builtins__": {}}, namespace)
    return value if isinstance(value, str) else repr(value)


def _glue_lookup(document: nodes.document):
    from myst_nb.core.variables import RetrievalError
    from myst_nb.ext.glue.utils import retrieve_glue_data

    def lookup(name: str) -> str:
        try:
            data = retrieve_glue_data(document, name).data
        except RetrievalError as err:
            raise EvalError(f"{name!r} is not glued on this page ({err}): glue it in a cell "
                            f"above with plotting.glue_text({name}={name})") from None
        if "text/plain" not in data:
            raise EvalError(f"{name!r} has no text/plain output")
        return data["text/plain"]

    return lookup


def eval_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{eval}`expression```: the value the page glued, as text (see the module docstring)."""
    document = inliner.document
    try:
        value = evaluate(text, _glue_lookup(document))
    except Exception as err:  # noqa: BLE001 - any failure is the author's to fix
        msg = inliner.reporter.error(f"{{eval}}`{text}`: {err}", line=lineno)
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    return [nodes.inline(value, value, classes=["pasted-text", "eval-text"])], []


class GluedFigure(Figure):
    """``figure`` as the chapters use it: with an argument an image figure (Sphinx's own),
    without one the glued output named by ``:name:`` in a figure (MyST-NB's ``glue:figure``)."""

    required_arguments = 0
    optional_arguments = 1
    option_spec = dict(Figure.option_spec, name=spec.unchanged)

    def run(self):
        if self.arguments:
            return super().run()
        from myst_nb.ext.glue.directives import PasteFigureDirective

        name = self.options.get("name")
        if not name:
            return [self.state.document.reporter.error(
                "a figure without an image needs a :name: (the key its figure cell glued)",
                line=self.lineno)]
        paste = PasteFigureDirective(
            "glue:figure", [name], dict(self.options), self.content, self.lineno,
            self.content_offset, self.block_text, self.state, self.state_machine)
        return paste.run()


def setup(app: Sphinx) -> dict[str, Any]:
    # after myst_nb, whose own `eval` role needs a kernel at parse time
    app.setup_extension("myst_nb")
    app.add_role("eval", eval_role, override=True)
    app.add_directive("figure", GluedFigure, override=True)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
