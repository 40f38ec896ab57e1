"""The chapters' code as a reader meets it: it fits the code column, and only the computation
is shown (the rule stated on the package page, "How the chapters show code").

* every line of every code cell is at most ``CODE_COLUMN`` characters: the code column of the
  HTML pages at a 1280 px viewport holds 77 characters of the theme's monospace font
  (measured with Chromium), so a longer line scrolls sideways;
* the setup cell (imports, the chapter's seed, print options) is folded (``hide-input``);
* a cell that is shown contains no plotting: no ``plt.``, no ``plotting.``, no figure or axes
  variable (``fig``, ``ax``...). Plotting code is folded behind "show code" (``hide-input``) or
  removed (``remove-input``), so that the computation the thesis describes is what is shown;
* a cell that is shown is not only checks: cells of nothing but ``assert``/``glue`` are folded.

These read the MyST sources; they need no build.
"""

from __future__ import annotations

import ast
import pathlib
import re

import jupytext
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CODE_COLUMN = 77
FOLDED = {"hide-input", "remove-input", "remove-cell"}
PLOT_NAMES = {"fig", "ax", "ax0", "ax1", "ax2", "ax3", "axes", "plt", "axs"}


def _chapters() -> list[pathlib.Path]:
    out = []
    for d in ("book", "exercises"):
        for p in sorted((ROOT / d).glob("*.md")):
            head = p.read_text(encoding="utf-8")[:400]
            if head.startswith("---") and "jupytext:" in head:
                out.append(p)
    return out


CHAPTERS = _chapters()


def _cells(path: pathlib.Path):
    nb = jupytext.read(path)
    return [c for c in nb.cells if c.cell_type == "code"]


def _tree(source: str) -> ast.Module:
    # IPython magics and shell escapes are not Python
    return ast.parse(re.sub(r"^(\s*)[%!].*$", r"\1pass", source, flags=re.M))


def _is_folded(cell) -> bool:
    return bool(FOLDED & set(cell.metadata.get("tags", [])))


def _plots(stmt: ast.stmt) -> bool:
    for node in ast.walk(stmt):
        if isinstance(node, ast.Name) and node.id in PLOT_NAMES:
            return True
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in ("plt", "plotting")):
            return True
    return False


def _is_check(stmt: ast.stmt) -> bool:
    if isinstance(stmt, ast.Assert):
        return True
    return (isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Call)
            and isinstance(stmt.value.func, ast.Name)
            and stmt.value.func.id in ("glue", "Markdown"))


def test_chapters_found():
    assert len(CHAPTERS) >= 12


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_code_fits_the_column(path):
    wide = [(i, len(line), line) for i, c in enumerate(_cells(path))
            for line in c.source.split("\n") if len(line) > CODE_COLUMN]
    assert not wide, (f"{path.name}: {len(wide)} code lines wider than {CODE_COLUMN} "
                      f"characters, e.g. cell {wide[0][0]}: {wide[0][2]!r}")


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_setup_cell_is_folded(path):
    cells = _cells(path)
    assert cells, f"{path.name} has no code cells"
    first = cells[0]
    if any(isinstance(s, (ast.Import, ast.ImportFrom)) for s in _tree(first.source).body):
        assert _is_folded(first), f"{path.name}: the setup cell (imports) is not folded"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_shown_cells_compute(path):
    bad = []
    for i, cell in enumerate(_cells(path)):
        if _is_folded(cell) or not cell.source.strip():
            continue
        body = _tree(cell.source).body
        if any(_plots(s) for s in body):
            bad.append(f"cell {i} plots but is shown: {cell.source.strip()[:60]!r}")
        elif body and all(_is_check(s) for s in body) and len(body) > 1:
            bad.append(f"cell {i} only checks but is shown: {cell.source.strip()[:60]!r}")
    assert not bad, f"{path.name}: " + "; ".join(bad)


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_a_figure_is_finished_in_the_cell_that_opens_it(path):
    """Jupyter's inline backend shows every open figure under the cell that ran: a figure
    opened in one cell and drawn on in the next appears twice, once half-drawn (empty axes)."""
    bad = [i for i, c in enumerate(_cells(path))
           if re.search(r"\bplt\.(?:subplots|figure)\(", c.source)
           and not re.search(r"\bplt\.(?:close|show)\(", c.source)]
    assert not bad, f"{path.name}: cells {bad} open a figure and neither close nor show it"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_glued_explorers_remove_their_output(path):
    # plotting.glue_figure displays an explorer's live widget as well (for JupyterLab); in the
    # book the figure is shown where it is glued, so that cell's own output is removed
    bad = [f"cell {i}: {cell.source.strip()[:60]!r}" for i, cell in enumerate(_cells(path))
           if "glue_figure(" in cell.source and "explorer(" in cell.source
           and not {"remove-output", "remove-cell"} & set(cell.metadata.get("tags", []))]
    assert not bad, (f"{path.name}: glue_figure(explorer) in a cell not tagged remove-output "
                     "(the live widget would show beside the glued figure): " + "; ".join(bad))
