"""Every chapter rerun as a notebook, as a student does it in JupyterLab (no Sphinx).

For each page of the book that has code, its working-copy notebook (tools/lab_notebooks.py, what
``make lab`` opens) is run with Run All in one kernel (nbclient), and then:

* **every numbered figure is in the notebook**: each ``{figure}`` the page defines was glued by
  a cell whose own output shows it -- an image, a live widget, or (a table) Markdown/HTML -- so
  that JupyterLab shows what the site shows;
* **figure cells rerun**: each figure cell, executed once more after Run All, raises nothing and
  prints and glues the same text as the first time (a later cell that rebinds a name the figure
  cell reads, or a random generator shared with other cells, would change it;
  tests/book/test_sources.py checks the names statically). A cell that measures times is
  tagged ``timing``, and its numbers are not compared;
* **inline values agree**: every ``{eval}`` expression of the text shows the same in the kernel
  (what jupyterlab-myst displays) as on the site (what book/_ext/shared_forms.py makes of the
  glued values), and the expression is defined above the Markdown cell that shows it (Run All
  evaluates a Markdown cell when it reaches it).

The run also reports the chapter's slowest cells.
"""

from __future__ import annotations

import pytest

from _notebooks import FIGURE_DIRECTIVE, TIMING_TAG, pages, run_all, shown, text_of

PAGES = pages()


@pytest.fixture(scope="module", params=PAGES)
def run(request, tmp_path_factory):
    with run_all(request.param, tmp_path_factory.mktemp("notebooks")) as r:
        slow = sorted(((s, i) for i, s in enumerate(r.seconds) if s > 5), reverse=True)[:3]
        if slow:
            print(f"\n{r.page}: slowest cells " +
                  ", ".join(f"{i} ({s:.0f} s)" for s, i in slow))
        yield r


def _no_error(run):
    if run.error:
        pytest.fail(f"{run.page}: Run All stopped: {run.error}", pytrace=False)


def test_every_figure_shows_in_the_notebook(run):
    _no_error(run)
    names = run.figure_names()
    cells = run.figure_cells()
    missing, hidden = [], []
    for name in names:
        if name not in cells:
            missing.append(name)
            continue
        kinds = {k for o in shown(run.outputs(cells[name])) for k in o.get("data", {})}
        if not kinds & {"image/png", "image/svg+xml", "application/vnd.jupyter.widget-view+json",
                        "text/markdown", "text/html"}:
            hidden.append(f"{name} (cell {cells[name]} shows {sorted(kinds) or 'nothing'})")
    assert not missing, f"{run.page}: no cell glued the figures {missing}"
    # in JupyterLab the caption follows the figure: the figure cell is the last code cell
    # before the Markdown cell that holds the {figure} directive
    apart = []
    for i, cell in enumerate(run.cells):
        if cell.cell_type != "markdown":
            continue
        for name in FIGURE_DIRECTIVE.findall(cell.source + "\n"):
            before = [j for j in run.code_cells() if j < i]
            if name in cells and before and before[-1] != cells[name]:
                apart.append(f"{name} (glued in cell {cells[name]}, cell {before[-1]} "
                             "comes between)")
    assert not apart, (f"{run.page}: a figure's caption does not follow its figure: "
                       + "; ".join(apart))
    assert not hidden, (f"{run.page}: figures glued but not shown in the cell's output, "
                        f"so JupyterLab shows nothing where the site has them: {hidden}")


def test_figure_cells_rerun(run):
    _no_error(run)
    changed = []
    cells: dict[int, list[str]] = {}
    for name, index in run.figure_cells().items():
        cells.setdefault(index, []).append(name)
    for index, names in sorted(cells.items()):
        timing = TIMING_TAG in run.cells[index].metadata.get("tags", [])
        before = text_of(run.outputs(index), timing=timing)
        after = text_of(run.rerun(index), timing=timing)
        if after != before:
            diff = [(a, b) for a, b in zip(before, after) if a != b] or [(before, after)]
            changed.append(f"cell {index} ({', '.join(names)}): {str(diff[0][0])[:200]!r} "
                           f"-> {str(diff[0][1])[:200]!r}")
    assert not changed, (f"{run.page}: rerunning a figure cell after Run All changes its "
                         "outputs: " + "; ".join(changed))


def test_inline_values_agree(run):
    _no_error(run)
    if not run.lab_values:
        pytest.skip(f"{run.page} shows no inline values")
    expressions = sorted({e for values in run.lab_values.values() for e in values})
    site = run.site_text(expressions)
    differ = [f"cell {i}: {e}: JupyterLab {lab!r}, site {site[e]!r}"
              for i, values in sorted(run.lab_values.items())
              for e, lab in values.items() if lab != site[e]]
    assert not differ, (f"{run.page}: {len(differ)} inline values differ (JupyterLab "
                        "evaluates them when Run All reaches their cell): "
                        + "; ".join(differ[:10]))


def test_removed_outputs_are_only_figures(run):
    """The site drops the outputs of a cell tagged ``remove-output`` (a figure cell: the site
    shows its figure where the ``{figure}`` directive is); so such a cell must print nothing
    else, or the site would lose it."""
    _no_error(run)
    lost = []
    for i in run.code_cells():
        if "remove-output" not in run.cells[i].metadata.get("tags", []):
            continue
        for o in shown(run.outputs(i)):
            kinds = set(o.get("data", {}))
            if o.get("output_type") == "stream" or not kinds & {
                    "image/png", "application/vnd.jupyter.widget-view+json",
                    "text/markdown", "text/html"}:
                lost.append(f"cell {i}: {text_of([o])}")
    assert not lost, f"{run.page}: outputs the site removes: " + "; ".join(lost[:5])
