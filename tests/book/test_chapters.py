"""Every chapter and exercise ran, cell by cell, in the book build that this test run checks.

`make book` executes each MyST notebook once (jupyter-book, myst-nb, `allow_errors: false`) and
writes the executed notebook to ``_build/jupyter_execute/``. Executing every chapter a second
time with nbval would only repeat that: the chapters carry no stored outputs, so nbval's
``--nbval-lax`` checks are exactly "every cell runs without an error" -- and the cells' own
``assert`` statements check the thesis' numbers. This test makes those checks on the executed
notebooks of the build instead, one test item per code cell (``make nbval`` still runs nbval
itself, for a chapter edited without a build):

* the executed notebook belongs to the current source: the same code cells, in order;
* every code cell of the notebook the build executed whole produced no error output.

If ``_build/jupyter_execute`` is missing, the tests fail and say to build first. ``make test``
(``make book FORCE=1``) empties jupyter-cache first, so every notebook checked here was
executed for this build.
"""

from __future__ import annotations

import json
import pathlib

import jupytext
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXECUTED = ROOT / "_build" / "jupyter_execute"
NOTEBOOK_DIRS = ("book", "exercises")


def _is_text_notebook(path: pathlib.Path) -> bool:
    head = path.read_text(encoding="utf-8")[:400]
    return head.startswith("---") and "jupytext:" in head


def _chapters() -> list[pathlib.Path]:
    out = []
    for d in NOTEBOOK_DIRS:
        for p in sorted((ROOT / d).glob("*.md")):
            if _is_text_notebook(p):
                out.append(p)
    return out


def _code_cells(path: pathlib.Path) -> list[str]:
    nb = jupytext.read(path)
    return [c.source for c in nb.cells if c.cell_type == "code"]


CASES = [(p, i) for p in _chapters() for i in range(len(_code_cells(p)))]


def _executed(path: pathlib.Path) -> list[dict]:
    rel = path.relative_to(ROOT).with_suffix(".ipynb")
    target = EXECUTED / rel
    if not target.exists():
        pytest.fail(f"{rel.with_suffix('.md')}: no executed notebook at {target} -- run "
                    "`make book` first (this test checks the build's execution)")
    nb = json.loads(target.read_text(encoding="utf-8"))
    return [c for c in nb["cells"] if c["cell_type"] == "code"]


_CACHE: dict[pathlib.Path, list[dict]] = {}


@pytest.mark.parametrize("path, index", CASES,
                         ids=[f"{p.relative_to(ROOT)}::cell{i}" for p, i in CASES])
def test_cell_ran_without_error(path: pathlib.Path, index: int) -> None:
    """The code cell ``index`` of the chapter ran in the build, from the current source, with
    no error output (its asserts held)."""
    if path not in _CACHE:
        _CACHE[path] = _executed(path)
    cells = _CACHE[path]
    source = _code_cells(path)
    rel = path.relative_to(ROOT)
    assert len(cells) == len(source), (
        f"{rel}: the build executed {len(cells)} code cells, the source has {len(source)} -- "
        "the build is out of date; run `make book`")
    cell = cells[index]
    executed_source = "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
    assert executed_source.strip() == source[index].strip(), (
        f"{rel} cell {index}: the executed source differs from the chapter -- run `make book`")
    # jupyter-cache stores executed notebooks without execution counts, so a count cannot show
    # that the cell ran: the build ran every notebook whole (allow_errors: false -- a notebook
    # that stops is neither cached nor built), and nbval reruns every cell after it
    errors = [o for o in cell.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, (f"{rel} cell {index} raised {errors[0].get('ename')}: "
                        f"{errors[0].get('evalue')}")
