"""Every chapter as a student reruns it in JupyterLab: what the working-copy notebook shows,
and the checks its rerun makes (no kernel here; nbval runs them).

The notebook a student opens (``make lab``, tools/lab_notebooks.py) has the page's code cells,
so its Run All gives the outputs the book build gave (``_build/jupyter_execute``); nbval's one
rerun of every chapter (``make test``, ``make nbval``) runs exactly these notebooks with the
build's outputs stored and compares (tools/nbval_notebooks.py). Checked here, on the copies
nbval reruns:

* **every numbered figure is in the notebook**: each ``{figure}`` the page defines was glued by
  a cell whose own output shows it -- an image, a live widget, or (a table) Markdown/HTML --,
  and the caption follows its figure, so that JupyterLab shows what the site shows;
* **the rerun checks what a student sees**: every figure cell is rerun once more after Run All
  (same outputs: nothing later rebinds what it reads), and every Markdown cell with ``{eval}``
  expressions is followed by a cell that compares what JupyterLab shows for them with what the
  site shows, and those expressions are defined above the cell that shows them;
* a cell tagged ``remove-output`` (a figure cell: the site shows its figure at the ``{figure}``
  directive) prints nothing else, or the site would lose it.
"""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import nbformat
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("nbval_notebooks",
                                               ROOT / "tools" / "nbval_notebooks.py")
nbval_notebooks = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("nbval_notebooks", nbval_notebooks)
_spec.loader.exec_module(nbval_notebooks)

CHECK = nbval_notebooks.CHECK_KEY
PAGES = [path.relative_to(ROOT).with_suffix("").as_posix()
         for path in nbval_notebooks._execute_chapters.toc_notebooks(ROOT)
         if "```{code-cell}" in path.read_text(encoding="utf-8")]
BOOK = nbval_notebooks.lab_notebooks.index_book(ROOT)
SHOWN = {"image/png", "image/svg+xml", "application/vnd.jupyter.widget-view+json",
         "text/markdown", "text/html"}


@pytest.fixture(scope="module", params=PAGES)
def notebook(request):
    executed = nbval_notebooks.EXECUTED / f"{request.param}.ipynb"
    if not executed.exists():
        pytest.fail(f"no executed notebook {executed}: run `make book` first", pytrace=False)
    nb = nbval_notebooks.check_notebook(request.param, nbformat.read(executed, 4), BOOK)
    nb.page = request.param
    return nb


def _code(nb) -> list[int]:
    return [i for i, c in enumerate(nb.cells)
            if c.cell_type == "code" and CHECK not in c.metadata]


def test_every_figure_shows_in_the_notebook(notebook):
    nb = notebook
    names = nbval_notebooks.figure_names(nb)
    cells = nbval_notebooks.figure_cells(nb)
    missing = [n for n in names if n not in cells]
    assert not missing, f"{nb.page}: no cell glued the figures {missing}"
    hidden = []
    for name in names:
        kinds = {k for o in nbval_notebooks.shown(nb.cells[cells[name]].outputs)
                 for k in o.get("data", {})}
        if not kinds & SHOWN:
            hidden.append(f"{name} (cell {cells[name]} shows {sorted(kinds) or 'nothing'})")
    assert not hidden, (f"{nb.page}: figures glued but not shown in the cell's output, "
                        f"so JupyterLab shows nothing where the site has them: {hidden}")
    # in JupyterLab the caption follows the figure: the figure cell is the last code cell
    # before the Markdown cell that holds the {figure} directive
    apart = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "markdown":
            continue
        for name in nbval_notebooks.FIGURE_DIRECTIVE.findall(cell.source + "\n"):
            before = [j for j in _code(nb) if j < i]
            if before and before[-1] != cells[name]:
                apart.append(f"{name} (glued in cell {cells[name]}, cell {before[-1]} "
                             "comes between)")
    assert not apart, (f"{nb.page}: a figure's caption does not follow its figure: "
                       + "; ".join(apart))


def test_every_figure_cell_is_rerun(notebook):
    nb = notebook
    reruns = {c.metadata[CHECK]["cell"]: c for c in nb.cells
              if c.metadata.get(CHECK, {}).get("check") == "figure cell rerun"}
    cells = set(nbval_notebooks.figure_cells(nb).values())
    assert set(reruns) == cells, (f"{nb.page}: figure cells {sorted(cells)}, reruns of "
                                  f"{sorted(reruns)}")
    last = max(_code(nb), default=-1)
    for position, again in enumerate(nb.cells):
        if again.metadata.get(CHECK, {}).get("check") != "figure cell rerun":
            continue
        first = nb.cells[again.metadata[CHECK]["cell"]]
        assert position > last, f"{nb.page}: a rerun before the end of Run All"
        assert again.source.endswith(first.source) and again.outputs == first.outputs


def test_inline_values_are_checked_where_they_show(notebook):
    """Each Markdown cell with ``{eval}`` expressions is followed by its check cell; each
    expression's names are glued by a code cell above it (Run All evaluates a Markdown cell
    when it reaches it), and the site shows a value for it."""
    nb = notebook
    expressions = [(i, e) for i, c in enumerate(nb.cells) if c.cell_type == "markdown"
                   for e in nbval_notebooks.EVAL_ROLE.findall(c.source)]
    if not expressions:
        pytest.skip(f"{nb.page} shows no inline values")
    problems = []
    glued_above: set[str] = set()
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and CHECK not in cell.metadata:
            glued_above |= set(nbval_notebooks.glue_names(cell.outputs))
        if cell.cell_type != "markdown":
            continue
        mine = sorted({e for j, e in expressions if j == i})
        if not mine:
            continue
        probe = nb.cells[i + 1] if i + 1 < len(nb.cells) else None
        if probe is None or probe.metadata.get(CHECK, {}).get("markdown_cell") != i:
            problems.append(f"cell {i}: no inline-value check follows")
            continue
        stored = probe.outputs[0]["text"]
        problems += [f"cell {i}: the site shows an error for {line}"
                     for line in stored.splitlines() if " -> ERROR " in line]
        for e in mine:
            names = nbval_notebooks.shared_forms.expression_names(e)
            late = sorted(n for n in names
                          if n != nbval_notebooks.shared_forms.REGISTRY and n not in glued_above)
            if late:
                problems.append(f"cell {i}: {e!r} reads {late}, glued below it")
    assert not problems, f"{nb.page}: " + "; ".join(problems[:10])


def test_removed_outputs_are_only_figures(notebook):
    """The site drops the outputs of a cell tagged ``remove-output`` (a figure cell: the site
    shows its figure where the ``{figure}`` directive is); so such a cell must print nothing
    else, or the site would lose it."""
    nb = notebook
    lost = []
    for i in _code(nb):
        if "remove-output" not in nb.cells[i].metadata.get("tags", []):
            continue
        for o in nbval_notebooks.shown(nb.cells[i].outputs):
            kinds = set(o.get("data", {}))
            if o.get("output_type") == "stream" or not kinds & SHOWN - {"image/svg+xml"}:
                lost.append(f"cell {i}: {o.get('text') or sorted(kinds)}")
    assert not lost, f"{nb.page}: outputs the site removes: " + "; ".join(lost[:5])
