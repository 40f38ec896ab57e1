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


def export(cache_dir: pathlib.Path, out: pathlib.Path) -> int:
    """Write every executed notebook of the table of contents to ``out``; return how many."""
    import nbformat
    from jupyter_cache import get_cache

    cache = get_cache(str(cache_dir))
    notebooks = toc_notebooks()
    for path in notebooks:
        cache.add_nb_to_project(str(path), read_data=READER)
        try:
            nb = executed_notebook(cache, path)
        except KeyError:
            sys.exit(f"execute_chapters.py --export: {path.relative_to(ROOT)} is not in "
                     f"{cache_dir}: build first")
        target = out / path.relative_to(ROOT).with_suffix(".ipynb")
        target.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, target)
    return len(notebooks)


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
        print(f"execute_chapters: {n} executed notebooks, with their outputs, in {args.out}")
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
