"""Every notebook is executed once per build: by tools/execute_chapters.py, two at a time.

The Makefile runs ``tools/execute_chapters.py`` before ``jupyter-book build`` and keeps the
build's log in ``_build/book-build.log``. If the pre-execution and the build computed different
cache keys for a chapter (another reader, other metadata), the build would execute that chapter
a second time ("Executed notebook" in its log) and the PDF build a third; these tests fail then.
"""

from __future__ import annotations

import importlib.util
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
LOG = ROOT / "_build" / "book-build.log"

_spec = importlib.util.spec_from_file_location("execute_chapters",
                                               ROOT / "tools" / "execute_chapters.py")
execute_chapters = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(execute_chapters)


def _log() -> str:
    if not LOG.exists():
        pytest.fail(f"no build log at {LOG}: run `make book` first")
    return re.sub(r"\x1b\[[0-9;]*m", "", LOG.read_text(encoding="utf-8", errors="replace"))


def test_the_toc_notebooks_are_the_chapters_and_exercises():
    """The pre-execution registers every page with code: each chapter, appendix and exercise
    page of the table of contents (those tests/book/test_chapters.py checks cell by cell)."""
    names = {p.relative_to(ROOT).as_posix() for p in execute_chapters.toc_notebooks()}
    for must in ("book/ch3_constraints.md", "book/ch5_further_work.md", "book/errata.md",
                 "exercises/ex_a_foundations.md", "book/quickstart.md"):
        assert must in names, must
    assert not any(n.startswith(("tests/", "src/")) for n in names)


def test_the_build_executed_no_notebook_itself():
    """The build took every notebook from jupyter-cache: none was executed twice."""
    log = _log()
    executed = re.findall(r"^.*Executed notebook.*$", log, flags=re.M)
    assert not executed, ("the build executed notebooks the pre-execution had run: "
                          + "; ".join(executed[:3]))


def test_the_build_took_what_it_read_from_the_cache():
    """Every notebook the build read came from jupyter-cache (after `make test`, all of them;
    after a plain `make book` that re-read one edited chapter, that one; with nothing
    changed, none was read)."""
    log = _log()
    notebooks = {p.relative_to(ROOT).with_suffix("").as_posix()
                 for p in execute_chapters.toc_notebooks()}
    read = {m for m in re.findall(r"reading sources\.\.\. \[\s*\d+%\] (\S+)", log)
            if m in notebooks}
    cached = {pathlib.Path(m).resolve().relative_to(ROOT).with_suffix("").as_posix()
              for m in re.findall(r"^(\S+\.md): Using cached notebook", log, flags=re.M)}
    assert read == cached, (f"read but not from the cache: {sorted(read - cached)}; "
                            f"cached but not read: {sorted(cached - read)}")


def test_the_executed_notebooks_hold_the_outputs():
    """``_build/jupyter_execute`` holds what the site shows: every page with code has its
    cells' outputs there and every code cell an execution count (``execute_chapters.py
    --export``; myst-nb's own copy there, in cache mode, has neither, and tests/book and
    nbval's rerun, which read it, would compare nothing)."""
    import nbformat

    empty = []
    for path in execute_chapters.toc_notebooks():
        if "```{code-cell}" not in path.read_text(encoding="utf-8"):
            continue
        rel = path.relative_to(ROOT).with_suffix(".ipynb")
        target = ROOT / "_build" / "jupyter_execute" / rel
        if not target.exists():
            pytest.fail(f"no executed notebook {target}: run `make book` first")
        code = [c for c in nbformat.read(target, 4).cells if c.cell_type == "code"]
        if not any(c.outputs for c in code) or any(c.execution_count is None for c in code):
            empty.append(rel.as_posix())
    assert not empty, f"executed notebooks without outputs or counts: {empty}"


def test_an_export_is_reused_only_if_it_is_of_the_current_source(tmp_path):
    """`make book` with nothing changed writes no executed notebook again (issue 26: about
    10 s); a stale export -- another source, a newer execution, myst-nb's copy without the
    mark, no cache -- is written again."""
    import json
    import os

    cache = tmp_path / "cache"
    (cache / "executed").mkdir(parents=True)
    target = tmp_path / "page.ipynb"
    mark = execute_chapters.EXPORT_KEY
    target.write_text(json.dumps({"metadata": {mark: "abc"}, "cells": []}))
    old = target.stat().st_mtime - 100
    os.utime(cache / "executed", (old, old))
    assert execute_chapters._exported_already(target, "abc", cache)
    assert not execute_chapters._exported_already(target, "abd", cache)  # source changed
    target.write_text(json.dumps({"metadata": {}, "cells": []}))  # myst-nb's own copy
    assert not execute_chapters._exported_already(target, "abc", cache)
    target.write_text(json.dumps({"metadata": {mark: "abc"}, "cells": []}))
    new = target.stat().st_mtime + 100
    os.utime(cache / "executed", (new, new))  # executed since the export
    assert not execute_chapters._exported_already(target, "abc", cache)
    assert not execute_chapters._exported_already(target, "abc", tmp_path / "none")
    assert not execute_chapters._exported_already(tmp_path / "missing.ipynb", "abc", cache)
