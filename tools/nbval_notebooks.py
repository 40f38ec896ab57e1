"""Prepare the chapters for nbval's comparing rerun (`make test`, `make nbval`): the one second
execution of every chapter that CI makes.

    python tools/nbval_notebooks.py [--out _build/nbval]

nbval reruns a notebook cell by cell in a fresh kernel and compares each cell's new outputs
with the stored ones. What it reruns here is each page's **working-copy notebook**, the one
``make lab`` opens (tools/lab_notebooks.py: its code cells are the page's, in its order), with
the **book build's outputs** stored in it (``_build/jupyter_execute/<page>.ipynb``: what the site
shows). So the rerun checks that a student's Run All reproduces every printed result and glued
number of the site. Into the copy ``_build/nbval/<page>.ipynb`` go three more things, each a
check of what a student sees in JupyterLab:

* **inline values** -- after each Markdown cell with ``{eval}`` expressions, a cell that prints
  what JupyterLab (jupyterlab-myst) shows for them when Run All reaches that cell (the value's
  ``text/plain``, a string without its quotes); its stored output is what the site shows for
  them (book/_ext/shared_forms.py, from the build's glued values);
* **figure cells rerun** -- at the end, each cell that glues a numbered figure once more, its
  stored outputs the build's: a later cell that rebinds a name the figure cell reads, or a
  random generator shared with other cells, would change them (tests/book/test_sources.py
  checks the names statically too);
* a cell tagged ``timing`` (it measures wall-clock times) also gets nbval's tag
  ``nbval-ignore-output``: it must run, its numbers may differ.

Images are compared by their presence, not their pixels: nbval skips ``image/png`` by
default, and the copies' conftest.py puts it back (the pattern ``png-image`` of
tools/nbval_sanitize.cfg reads every PNG as the word PNG), so a cell, a glued figure or a
figure-cell rerun that shows no figure, or one more, fails; the conftest skips glued
widgets' random model ids. Every other glued value and every text output is compared. What
else legitimately differs between two runs (memory addresses) is replaced by
tools/nbval_sanitize.cfg's patterns before nbval compares. tests/notebooks checks
the same copies without a kernel: every figure is in its cell's output, every figure and
``{eval}`` has its check cell.
"""

from __future__ import annotations

import argparse
import copy
import importlib.util
import json
import pathlib
import re
import shutil
import sys

import nbformat

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXECUTED = ROOT / "_build" / "jupyter_execute"
TIMING_TAG = "timing"
IGNORE_TAG = "nbval-ignore-output"
GLUE_PREFIX = "application/papermill.record/"
#: a ``{figure}`` directive with its name (the page's numbered figures)
FIGURE_DIRECTIVE = re.compile(r"^`{3,}\{figure\}\s*\n(?::[a-z-]+:.*\n)*?:name: (\S+)", re.M)
#: an inline expression of the text (jupyterlab-myst evaluates it in the kernel)
EVAL_ROLE = re.compile(r"(?<!`)\{eval\}`([^`]+)`")
#: the metadata key that marks the cells this tool adds (``{"check": ..., ...}``)
CHECK_KEY = "worldmodel_check"


def _load(name: str, path: pathlib.Path):
    if name in sys.modules:             # loaded already (by a test, by another tool)
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


_execute_chapters = _load("execute_chapters", ROOT / "tools" / "execute_chapters.py")
lab_notebooks = _load("lab_notebooks", ROOT / "tools" / "lab_notebooks.py")
shared_forms = _load("shared_forms", ROOT / "book" / "_ext" / "shared_forms.py")


def _is_glue(output: dict) -> bool:
    """Whether an output is a myst-nb ``glue`` record (mime types under GLUE_PREFIX)."""
    return (output.get("output_type") == "display_data"
            and "scrapbook" in (output.get("metadata") or {}))


def glue_names(outputs: list[dict]) -> list[str]:
    """The names a cell's outputs glue."""
    return [o["metadata"]["scrapbook"]["name"] for o in outputs if _is_glue(o)]


def shown(outputs: list[dict]) -> list[dict]:
    """The outputs JupyterLab shows (not the glue records)."""
    return [o for o in outputs if not _is_glue(o)]


def glued_text(nb) -> dict[str, str]:
    """Every glued name of an executed notebook -> its ``text/plain``."""
    return {o["metadata"]["scrapbook"]["name"]: o["data"].get(GLUE_PREFIX + "text/plain", "")
            for cell in nb.cells if cell.cell_type == "code"
            for o in cell.get("outputs", []) if _is_glue(o)}


def figure_names(nb) -> list[str]:
    """The numbered figures the page defines (``{figure}`` with ``:name:``)."""
    return [m for c in nb.cells if c.cell_type == "markdown"
            for m in FIGURE_DIRECTIVE.findall(c.source + "\n")]


def figure_cells(nb) -> dict[str, int]:
    """Each numbered figure of the page -> the index of the code cell that glued it."""
    names = set(figure_names(nb))
    out: dict[str, int] = {}
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and not cell.metadata.get(CHECK_KEY):
            for name in glue_names(cell.get("outputs", [])):
                if name in names:
                    out.setdefault(name, i)
    return out


def site_text(expressions: list[str], glued: dict[str, str]) -> dict[str, str]:
    """What the site shows for each ``{eval}`` expression (book/_ext/shared_forms.py)."""
    out = {}
    for e in expressions:
        try:
            out[e] = shared_forms.evaluate(e, lambda k: glued[k])
        except Exception as x:  # noqa: BLE001 - the comparison reports it
            out[e] = f"ERROR {type(x).__name__}: {x}"
    return out


def _lines(values: dict[str, str]) -> str:
    return "".join(f"{{eval}}`{e}` -> {v}\n" for e, v in values.items())


#: the inline-value check's cell: what JupyterLab shows for each expression
_PROBE = '''\
# nbval check (tools/nbval_notebooks.py): the inline values of the Markdown cell above as
# JupyterLab shows them when Run All reaches it; stored: what the site shows.
def _wm_inline(expressions):
    import re
    from IPython import get_ipython
    shell = get_ipython()
    for e in expressions:
        try:
            v = eval(e, shell.user_ns)
            v = shell.display_formatter.format(v)[0].get("text/plain", "")
            v = re.sub(r"^([\\"'])(.*)\\1$", r"\\2", v, flags=re.S)
        except Exception as x:
            v = f"ERROR {type(x).__name__}: {x}"
        print(f"{{eval}}`{e}` -> {v}")
_wm_inline(EXPRESSIONS); del _wm_inline'''


def probe_cell(expressions: list[str], glued: dict[str, str], after: int):
    """The inline-value check for the Markdown cell ``after``."""
    cell = nbformat.v4.new_code_cell(_PROBE.replace("EXPRESSIONS", json.dumps(expressions)))
    cell.metadata[CHECK_KEY] = {"check": "inline values", "markdown_cell": after}
    cell.execution_count = 1  # nbval: a cell with stored outputs and no count "was not run"
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout",
                                           text=_lines(site_text(expressions, glued)))]
    return cell


def rerun_cell(cell, index: int, names: list[str]):
    """A figure cell once more after Run All; stored outputs: the build's."""
    again = copy.deepcopy(cell)
    again["id"] = f"rerun-{index:03d}"
    again.metadata[CHECK_KEY] = {"check": "figure cell rerun", "cell": index,
                                 "figures": names}
    header = (f"# nbval check: cell {index} ({', '.join(names)}) once more after Run All;"
              " stored: the build's outputs\n")
    if not again.source.startswith("%%"):
        again.source = header + again.source
    return again


def check_notebook(page: str, executed, book) -> nbformat.NotebookNode:
    """The nbval copy of ``page``: its working-copy notebook with the build's outputs
    (``executed``) and the check cells. Raises SystemExit when the two have different code
    (a build older than the page: run ``make book``)."""
    nb = lab_notebooks.lab_notebook(ROOT, page, book)
    built = [c for c in executed.cells if c.cell_type == "code"]
    lab = [c for c in nb.cells if c.cell_type == "code"]
    if len(built) != len(lab) or any(a.source != b.source for a, b in zip(lab, built)):
        sys.exit(f"nbval_notebooks.py: {page}: the build's notebook is not the page's "
                 "(code cells differ): run `make book` first")
    for a, b in zip(lab, built):
        a.outputs = b.get("outputs", [])
        a.execution_count = b.get("execution_count")
    glued = glued_text(executed)
    # the names glued by cells that measure times: an inline value that reads one is checked
    # to evaluate, not to agree
    timed = {name for c in lab if TIMING_TAG in c.metadata.get("tags", [])
             for name in glue_names(c.outputs)}
    cells = []
    for cell in nb.cells:
        cells.append(cell)
        if cell.cell_type == "markdown":
            expressions = sorted(set(EVAL_ROLE.findall(cell.source)))
            if expressions:
                probe = probe_cell(expressions, glued, len(cells) - 1)
                if timed & set(re.findall(r"\w+", " ".join(expressions))):
                    probe.metadata["tags"] = [TIMING_TAG]
                cells.append(probe)
    nb.cells = cells
    by_cell: dict[int, list[str]] = {}
    for name, index in figure_cells(nb).items():
        by_cell.setdefault(index, []).append(name)
    nb.cells += [rerun_cell(nb.cells[i], i, names) for i, names in sorted(by_cell.items())]
    for cell in nb.cells:
        tags = cell.get("metadata", {}).get("tags", [])
        if TIMING_TAG in tags and IGNORE_TAG not in tags:
            cell.metadata["tags"] = [*tags, IGNORE_TAG]
    for i, c in enumerate(nb.cells):
        c["id"] = f"cell-{i:03d}"
    return nb


#: glued records nbval must not compare, written to the copies' conftest.py: a glued widget's
#: model id is random (nbval skips it in a cell's own outputs, not under the glue prefix)
SKIP_GLUED = (GLUE_PREFIX + "application/vnd.jupyter.widget-view+json",)
#: what the conftest compares although nbval skips it by default: a PNG, as the word PNG
#: (tools/nbval_sanitize.cfg), so that a figure that is not shown fails
COMPARED = ("image/png",)

_CONFTEST = f'''"""nbval in this folder (written by tools/nbval_notebooks.py): glued records it
skips, and images it compares (by presence: tools/nbval_sanitize.cfg reads a PNG as "PNG")."""
import nbval.plugin

_init = nbval.plugin.IPyNbFile.__init__


def _skip_glued(self, *args, **kwargs):
    _init(self, *args, **kwargs)
    self.skip_compare = tuple(k for k in self.skip_compare
                              if k not in {COMPARED!r}) + {SKIP_GLUED!r}


nbval.plugin.IPyNbFile.__init__ = _skip_glued
'''


def prepare(out: pathlib.Path, executed: pathlib.Path = EXECUTED) -> list[pathlib.Path]:
    """Write the nbval copy of every notebook of the table of contents, and the folder's
    conftest.py (:data:`SKIP_GLUED`); return the copies."""
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    (out / "conftest.py").write_text(_CONFTEST, encoding="utf-8")
    book = lab_notebooks.index_book(ROOT)
    copies = []
    for page in _execute_chapters.toc_notebooks(ROOT):
        rel = page.relative_to(ROOT).with_suffix(".ipynb")
        source = executed / rel
        if not source.exists():
            sys.exit(f"nbval_notebooks.py: no executed notebook {source}: run `make book` first")
        nb = check_notebook(rel.with_suffix("").as_posix(), nbformat.read(source, 4), book)
        target = out / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, target)
        copies.append(target)
    return copies


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(ROOT / "_build" / "nbval"))
    args = ap.parse_args(argv)
    copies = prepare(pathlib.Path(args.out))
    checks = [c.metadata[CHECK_KEY]["check"] for p in copies for c in nbformat.read(p, 4).cells
              if CHECK_KEY in c.metadata]
    print(f"nbval_notebooks: {len(copies)} working-copy notebooks with the build's outputs in "
          f"{args.out}; {checks.count('inline values')} inline-value checks, "
          f"{checks.count('figure cell rerun')} figure cells rerun")
    return 0


if __name__ == "__main__":
    sys.exit(main())
