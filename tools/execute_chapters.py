"""Execute the book's notebooks two at a time into jupyter-cache, before the book build reads them.

    python tools/execute_chapters.py [--cache _build/.jupyter_cache] [--timeout 300]
    python tools/execute_chapters.py --export [--out _build/jupyter_execute]

The Makefile runs this before `jupyter-book build` (`make book`, `make pdf`). It registers every
MyST notebook of the table of contents (book/ and exercises/, the pages with a ``jupytext``
header) in the build's jupyter-cache, read by myst-nb's own reader (``myst_nb_md``, so the
cache key is the one the build computes), and executes those the cache does not hold yet with
jupyter-cache's parallel executor: one kernel per core. The build then finds every notebook in
the cache ("Using cached notebook") and executes none; the PDF build after it reuses the same
cache. An unchanged chapter is not executed again; a changed one is.

A notebook that fails here is not cached: the build then executes it itself and fails on it,
naming the chapter and the cell (``allow_errors: false``), as without this step.

Prints how many notebooks it executed, how many came from the cache, and the time.

``--export`` (the Makefile runs it after every build) writes the executed notebooks from the
cache to ``_build/jupyter_execute/<page>.ipynb``, with their outputs and execution counts 1, 2,
... (jupyter-cache stores none). myst-nb writes that folder too, but in cache mode it writes the
notebook as read, without the outputs it took from the cache (myst_nb/sphinx_.py writes the
reader's notebook, not the client's merged one). tests/book and nbval's rerun
(tools/nbval_notebooks.py) read these: the outputs the site shows.
"""

from __future__ import annotations

import argparse
import logging
import pathlib
import sys
import time

import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: jupyter-cache's reader plugin that myst-nb registers: the build reads the pages with it too
READER = {"name": "myst_nb_md", "type": "plugin"}


def toc_notebooks(root: pathlib.Path = ROOT) -> list[pathlib.Path]:
    """The MyST notebooks of the table of contents (_toc.yml), in its order."""
    toc = yaml.safe_load((root / "_toc.yml").read_text(encoding="utf-8"))
    files: list[str] = [toc["root"]]

    def walk(entries: list[dict]) -> None:
        for entry in entries:
            if "file" in entry:
                files.append(entry["file"])
            walk(entry.get("sections", []))

    for part in toc.get("parts", []):
        walk(part.get("chapters", []))
    out = []
    for name in files:
        path = root / f"{name}.md"
        if path.exists() and "jupytext:" in path.read_text(encoding="utf-8")[:400]:
            out.append(path)
    return out


def executed_notebook(cache, path: pathlib.Path):
    """The cache's execution of the notebook at ``path`` (KeyError if it holds none): the
    notebook as the build reads it, with the cached outputs and execution counts 1, 2, ..."""
    nb = cache.get_project_notebook(str(path)).nb
    _, merged = cache.merge_match_into_notebook(nb)
    count = 0
    for cell in merged.cells:
        if cell.cell_type == "code":
            count += 1
            cell.execution_count = count
    return merged


#: the metadata key of an exported notebook: the SHA-256 of the source it was exported from
EXPORT_KEY = "worldmodel_export"


def _exported_already(target: pathlib.Path, source_sha: str, cache_dir: pathlib.Path) -> bool:
    """True if ``target`` is this tool's export of the source with ``source_sha`` and nothing
    was executed into the cache since (myst-nb overwrites the file, without outputs and
    without the mark, whenever the build reads the page again)."""
    import json

    # a new execution adds a folder to executed/ (the database changes on every read)
    executed = cache_dir / "executed"
    if (not target.exists() or not executed.exists()
            or executed.stat().st_mtime > target.stat().st_mtime):
        return False
    try:
        meta = json.loads(target.read_text(encoding="utf-8")).get("metadata", {})
    except (OSError, ValueError):
        return False
    return meta.get(EXPORT_KEY) == source_sha


def not_exported(cache_dir: pathlib.Path, out: pathlib.Path
                 ) -> list[tuple[pathlib.Path, pathlib.Path, str]]:
    """The notebooks of the table of contents whose export in ``out`` is missing or stale:
    ``(source, target, SHA-256 of the source)`` each (:func:`_exported_already`)."""
    import hashlib

    todo = []
    for path in toc_notebooks():
        target = out / path.relative_to(ROOT).with_suffix(".ipynb")
        sha = hashlib.sha256(path.read_bytes()).hexdigest()
        if not _exported_already(target, sha, cache_dir):
            todo.append((path, target, sha))
    return todo


def export(cache_dir: pathlib.Path, out: pathlib.Path) -> int:
    """Write every executed notebook of the table of contents to ``out`` (those not exported
    already, :func:`_exported_already`); return how many were written."""
    todo = not_exported(cache_dir, out)
    if not todo:
        return 0
    import nbformat  # (with jupyter-cache, about 4 s to import)
    from jupyter_cache import get_cache

    cache = get_cache(str(cache_dir))
    written = 0
    for path, target, sha in todo:
        cache.add_nb_to_project(str(path), read_data=READER)
        try:
            nb = executed_notebook(cache, path)
        except KeyError:
            sys.exit(f"execute_chapters.py --export: {path.relative_to(ROOT)} is not in "
                     f"{cache_dir}: build first")
        nb.metadata[EXPORT_KEY] = sha
        target.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, target)
        written += 1
    return written


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cache", default=str(ROOT / "_build" / ".jupyter_cache"))
    ap.add_argument("--timeout", type=int, default=300, help="seconds per cell (_config.yml)")
    ap.add_argument("--export", action="store_true",
                    help="write the cache's executed notebooks to --out")
    ap.add_argument("--out", default=str(ROOT / "_build" / "jupyter_execute"))
    args = ap.parse_args(argv)
    if args.export:
        n = export(pathlib.Path(args.cache), pathlib.Path(args.out))
        total = len(toc_notebooks())
        kept = f"; the other {total - n} were there already" if n < total else ""
        print(f"execute_chapters: {n} of {total} executed notebooks written, with their "
              f"outputs, to {args.out}{kept}")
        return 0

    if not not_exported(pathlib.Path(args.cache), pathlib.Path(args.out)):
        # every notebook's export is there, of its current source, with nothing executed
        # since: the cache holds them all (and importing jupyter-cache takes about 4 s)
        n = len(toc_notebooks())
        print(f"execute_chapters: {n} notebooks, 0 to execute, {n} from the cache (each "
              f"exported from it, of its current source)", flush=True)
        return 0
    from jupyter_cache import get_cache
    from jupyter_cache.executors import load_executor

    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    logger = logging.getLogger("execute_chapters")
    logger.setLevel(logging.INFO)
    cache = get_cache(args.cache)
    notebooks = toc_notebooks()
    for path in notebooks:
        # a project record is a path and its reader: the notebook is read when executed
        cache.add_nb_to_project(str(path), read_data=READER)
    stale = cache.list_unexecuted()
    start = time.perf_counter()
    print(f"execute_chapters: {len(notebooks)} notebooks, {len(stale)} to execute, "
          f"{len(notebooks) - len(stale)} from the cache", flush=True)
    if stale:
        executor = load_executor("local-parallel", cache, logger=logger)
        result = executor.run_and_cache(filter_pks=[rec.pk for rec in stale],
                                        timeout=args.timeout, allow_errors=False)
        failed = result.excepted + result.errored
        print(f"execute_chapters: executed {len(result.succeeded)} notebooks in "
              f"{time.perf_counter() - start:.0f} s"
              + (f"; failed (the build executes and reports them): {failed}" if failed else ""),
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
