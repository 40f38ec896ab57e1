"""Every chapter rerun as a notebook, as a student does it in JupyterLab (no Sphinx).

For each page of the book that has code, its working-copy notebook (tools/lab_notebooks.py, what
``make lab`` opens) is run with Run All in one kernel (nbclient), and then:

* **every numbered figure is in the notebook**: each ``{figure}`` the page defines was glued by
  a cell whose own output shows it -- an image, a live widget, or (a table) Markdown/HTML -- so
  that JupyterLab shows what the site shows;
* **figure cells rerun**: each figure cell, executed once more after Run All, raises nothing and
  prints and glues the same text as the first time (a later cell that rebinds a name the figure
  cell reads, or a shared random generator, would change it; tests/book/test_sources.py checks
  the names statically);
* **inline values agree**: every ``{eval}`` expression of the text shows the same in the kernel
  (what jupyterlab-myst displays) as on the site (what book/_ext/shared_forms.py makes of the
  glued values), and the expression is defined above the Markdown cell that shows it (Run All
  evaluates a Markdown cell when it reaches it).

The run also reports the chapter's slowest cells.
"""

from __future__ import annotations

import pytest

from _notebooks import pages, run_all, shown, text_of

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
    assert not hidden, (f"{run.page}: figures glued but not shown in the cell's output, "
                        f"so JupyterLab shows nothing where the site has them: {hidden}")


def test_figure_cells_rerun(run):
    _no_error(run)
    changed = []
    for name, index in sorted(run.figure_cells().items(), key=lambda kv: kv[1]):
        before = text_of(run.outputs(index))
        after = text_of(run.rerun(index))
        if after != before:
            diff = [(a, b) for a, b in zip(before, after) if a != b] or [(before, after)]
            changed.append(f"cell {index} ({name}): {str(diff[0][0])[:200]!r} -> "
                           f"{str(diff[0][1])[:200]!r}")
    assert not changed, (f"{run.page}: rerunning a figure cell after Run All changes its "
                         "outputs: " + "; ".join(changed))


def test_inline_values_agree(run):
    _no_error(run)
    found = run.eval_expressions()
    if not found:
        pytest.skip(f"{run.page} shows no inline values")
    expressions = sorted({e for _, e in found})
    lab, site = run.kernel_text(expressions), run.site_text(expressions)
    differ = [f"{e}: JupyterLab {lab[e]!r}, site {site[e]!r}" for e in expressions
              if lab[e] != site[e]]
    assert not differ, f"{run.page}: inline values differ: " + "; ".join(differ[:10])
