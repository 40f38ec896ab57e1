"""Let nbval test the book's chapters, which are MyST Markdown text notebooks.

nbval only collects ``.ipynb`` files. With ``--nbval`` or ``--nbval-lax`` this hook also
collects every ``.md`` file under ``book/`` and ``exercises/`` that carries jupytext front
matter, reads it with jupytext and hands it to nbval's own collector. The chapters carry no
outputs in git, so the suite runs with ``--nbval-lax``: every cell must run without error, and
the cells' own ``assert`` statements check the thesis' numbers.
"""

from __future__ import annotations

import pathlib

import pytest

NOTEBOOK_DIRS = ("book", "exercises")


def _is_text_notebook(path: pathlib.Path) -> bool:
    if path.suffix != ".md" or "_build" in path.parts:
        return False
    head = path.read_text(encoding="utf-8")[:400]
    return head.startswith("---") and "jupytext:" in head


def pytest_collect_file(file_path: pathlib.Path, parent: pytest.Collector):
    opt = parent.config.option
    if not (getattr(opt, "nbval", False) or getattr(opt, "nbval_lax", False)):
        return None
    root = pathlib.Path(parent.config.rootpath)
    try:
        top = file_path.relative_to(root).parts[0]
    except ValueError:
        return None
    if top in NOTEBOOK_DIRS and _is_text_notebook(file_path):
        return MystNotebookFile.from_parent(parent, path=file_path)
    return None


from nbval.plugin import IPyNbFile  # noqa: E402  (after the hook, as nbval is a plugin)


class MystNotebookFile(IPyNbFile):
    """nbval's notebook collector, fed by jupytext instead of nbformat."""

    def collect(self):
        import jupytext
        import nbval.plugin as plugin

        nb = jupytext.read(self.path)
        original = plugin.nbformat.read
        plugin.nbformat.read = lambda *args, **kwargs: nb
        try:
            yield from super().collect()
        finally:
            plugin.nbformat.read = original
