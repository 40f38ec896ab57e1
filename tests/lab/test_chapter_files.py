"""The chapters as JupyterLab (with Jupytext) reads and saves them: nothing to rewrite.

A chapter opened in `make lab` and saved -- by the reader or by autosave, edited or only run --
is written by Jupytext's contents manager with the repository's Jupytext configuration
(``[tool.jupytext]`` in pyproject.toml). These checks, which need no browser, make sure that
writes back exactly the file in git (tests/lab/test_lab.py checks it in JupyterLab itself, for
two chapters):

* every chapter is in Jupytext's own MyST layout (e.g. the blank line after a code cell's
  ``:tags:`` option), and its header has no ``jupytext_version`` line, which would change with
  every Jupytext release;
* saved with outputs, execution counts and the metadata JupyterLab adds (``language_info``,
  widget state, cell ``execution``/``scrolled``/``trusted``), the file is unchanged: the chapters
  stay text notebooks without outputs;
* the header names the kernel `make install` registers, under its display name, so that
  starting the kernel changes nothing in the notebook (a changed kernelspec marks it modified).
"""

from __future__ import annotations

import pathlib
import re
import shutil

import jupytext
import nbformat
import pytest
from jupytext import TextFileContentsManager

ROOT = pathlib.Path(__file__).resolve().parents[2]


def kernel_display_name() -> str:
    """The name `make install` registers the chapters' kernel "python3" under (Makefile)."""
    match = re.search(r"^KERNEL_DISPLAY_NAME := (.+)$",
                      (ROOT / "Makefile").read_text(encoding="utf-8"), flags=re.M)
    assert match, "Makefile: no `KERNEL_DISPLAY_NAME := ...` line"
    return match.group(1).strip()


def _chapters() -> list[str]:
    out = []
    for d in ("book", "exercises"):
        for p in sorted((ROOT / d).glob("*.md")):
            head = p.read_text(encoding="utf-8")[:400]
            if head.startswith("---") and "jupytext:" in head:
                out.append(str(p.relative_to(ROOT)))
    return out


CHAPTERS = _chapters()


@pytest.fixture(scope="module")
def copy(tmp_path_factory) -> pathlib.Path:
    """book/, exercises/ and pyproject.toml (the Jupytext config) in a scratch directory."""
    root = tmp_path_factory.mktemp("chapters")
    for d in ("book", "exercises"):
        shutil.copytree(ROOT / d, root / d, ignore=shutil.ignore_patterns("_*"))
    shutil.copy(ROOT / "pyproject.toml", root / "pyproject.toml")
    return root


def test_chapters_found():
    assert len(CHAPTERS) >= 12


@pytest.mark.parametrize("path", CHAPTERS)
def test_saved_as_it_is(copy, path):
    cm = TextFileContentsManager(root_dir=str(copy))
    before = (copy / path).read_text(encoding="utf-8")
    nb = cm.get(path, type="notebook")["content"]
    # what a run in JupyterLab adds to the notebook it saves
    nb.metadata["language_info"] = {"name": "python", "version": "3.11.7",
                                    "pygments_lexer": "ipython3"}
    nb.metadata["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}}}
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            cell.execution_count = i + 1
            cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text="out\n")]
            cell.metadata.update(execution={"iopub.status.idle": "2026-01-01T00:00:00Z"},
                                 scrolled=True, trusted=True)
    cm.save({"type": "notebook", "content": nb}, path)
    after = (copy / path).read_text(encoding="utf-8")
    if after != before:
        line = next(i for i, (a, b) in enumerate(zip(before.splitlines() + [""],
                                                     after.splitlines() + [""])) if a != b)
        pytest.fail(f"{path}: saved from JupyterLab it would change, first at line {line + 1}: "
                    f"{before.splitlines()[line:line + 1]} -> {after.splitlines()[line:line + 1]}"
                    " -- write it in Jupytext's own layout (`jupytext --to md:myst` with the "
                    "repository's config in pyproject.toml)", pytrace=False)


@pytest.mark.parametrize("path", CHAPTERS)
def test_names_the_installed_kernel(path):
    kernelspec = dict(jupytext.read(ROOT / path).metadata.get("kernelspec", {}))
    assert kernelspec == {"name": "python3", "display_name": kernel_display_name(),
                          "language": "python"}, (
        f"{path}: the header's kernelspec is not the one `make install` registers")
