"""Prepare the build's executed notebooks for nbval's comparing run (`make test`, `make nbval`).

    python tools/nbval_notebooks.py [--out _build/nbval]

nbval reruns a notebook cell by cell in a fresh kernel and compares each cell's new outputs
with the stored ones. The stored ones here are the book build's: every notebook of the table
of contents as myst-nb executed it (``_build/jupyter_execute/<page>.ipynb``), copied to
``_build/nbval/<page>.ipynb``, so that the rerun checks that a chapter reproduces -- every
printed result and every glued number -- what the site shows. Two edits on the copies:

* a cell tagged ``timing`` (it measures wall-clock times, e.g. chapter 4.3's step times) also
  gets nbval's tag ``nbval-ignore-output``: it must run, its numbers may differ;
* nothing else: what else may legitimately differ between two runs (memory addresses) is
  replaced by tools/nbval_sanitize.cfg's patterns before nbval compares.

Images are not compared (nbval's default); their glued text and every text output are.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import pathlib
import shutil
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXECUTED = ROOT / "_build" / "jupyter_execute"
TIMING_TAG = "timing"
IGNORE_TAG = "nbval-ignore-output"

_spec = importlib.util.spec_from_file_location("execute_chapters",
                                               ROOT / "tools" / "execute_chapters.py")
_execute_chapters = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_execute_chapters)


def prepare(out: pathlib.Path) -> list[pathlib.Path]:
    """Copy the executed notebooks to ``out``, timing cells tagged; return the copies."""
    if out.exists():
        shutil.rmtree(out)
    copies = []
    for page in _execute_chapters.toc_notebooks(ROOT):
        rel = page.relative_to(ROOT).with_suffix(".ipynb")
        source = EXECUTED / rel
        if not source.exists():
            sys.exit(f"nbval_notebooks.py: no executed notebook {source}: run `make book` first")
        nb = json.loads(source.read_text(encoding="utf-8"))
        for cell in nb["cells"]:
            tags = cell.get("metadata", {}).get("tags", [])
            if TIMING_TAG in tags and IGNORE_TAG not in tags:
                cell["metadata"]["tags"] = [*tags, IGNORE_TAG]
        target = out / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(nb, indent=1, ensure_ascii=False), encoding="utf-8")
        copies.append(target)
    return copies


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(ROOT / "_build" / "nbval"))
    args = ap.parse_args(argv)
    copies = prepare(pathlib.Path(args.out))
    print(f"nbval_notebooks: {len(copies)} executed notebooks in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
