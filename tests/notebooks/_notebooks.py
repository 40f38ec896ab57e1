"""Run a chapter as a student does in JupyterLab: its working-copy notebook, Run All in one
kernel, then single cells again (nbclient; no Sphinx, no browser).

The notebook is the one ``make lab`` writes (tools/lab_notebooks.py), run in a scratch copy of
the working copy so that the kernel's working directory is the notebook's own folder, as in
JupyterLab. What a test needs from the run:

* every cell's outputs after Run All (:attr:`Run.outputs`), with per-cell times;
* :meth:`Run.rerun` -- one cell executed again, its outputs returned (or the error it raised);
* :meth:`Run.kernel_text` -- what an ``{eval}`` expression shows in JupyterLab, computed in the
  kernel the way jupyterlab-myst does (the expression's ``text/plain``, a string without its
  quotes).
"""

from __future__ import annotations

import dataclasses
import json
import pathlib
import re
import sys
import time

import nbformat

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import lab_notebooks  # noqa: E402
import shared_forms  # noqa: E402

GLUE_PREFIX = "application/papermill.record/"
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
FIGURE_DIRECTIVE = re.compile(r"^`{3,}\{figure\}\s*\n(?::[a-z-]+:.*\n)*?:name: (\S+)", re.M)
EVAL_ROLE = re.compile(r"(?<!`)\{eval\}`([^`]+)`")
CELL_TIMEOUT = 300


def pages() -> list[str]:
    """The book's pages that are notebooks (they have code), in the table of contents' order."""
    out = []
    for page in lab_notebooks.toc_pages(ROOT):
        text = (ROOT / f"{page}.md").read_text(encoding="utf-8")
        if text.startswith("---") and "jupytext:" in text[:400] and "```{code-cell}" in text:
            out.append(page)
    return out


def glue_names(outputs: list[dict]) -> list[str]:
    return [o["metadata"]["scrapbook"]["name"] for o in outputs
            if o.get("output_type") == "display_data"
            and "scrapbook" in (o.get("metadata") or {})]


def shown(outputs: list[dict]) -> list[dict]:
    """The outputs JupyterLab shows (not the glue records, whose mime types are prefixed)."""
    return [o for o in outputs if not (o.get("output_type") == "display_data"
                                       and "scrapbook" in (o.get("metadata") or {}))]


#: a cell whose outputs include measured times (wall clock) carries this tag; comparing two
#: runs of it, its numbers are masked
TIMING_TAG = "timing"


def text_of(outputs: list[dict], *, timing: bool = False) -> list[str]:
    """The text of the outputs, glue records included, for comparing two runs of a cell:
    streams, ``text/plain`` of results and displays, error names. Object addresses
    (``at 0x7f...``) vary between runs and are masked; with ``timing`` (a cell tagged
    ``timing``, which measures times) every number is."""
    out = []
    for o in outputs:
        kind = o.get("output_type")
        if kind == "stream":
            out.append(f"{o['name']}: {o['text']}")
        elif kind in ("execute_result", "display_data"):
            data = o.get("data", {})
            text = data.get("text/plain") or data.get(GLUE_PREFIX + "text/plain") or ""
            out.append(f"{kind}: {text}")
        elif kind == "error":
            out.append(f"error: {o['ename']}: {o['evalue']}")
    out = [re.sub(r" at 0x[0-9a-f]+", " at 0x…", t) for t in out]
    if timing:
        out = [re.sub(r"\d+(?:\.\d+)?(?:e[+-]?\d+)?", "#", t) for t in out]
    return out


@dataclasses.dataclass
class Run:
    page: str
    notebook: nbformat.NotebookNode
    client: object
    seconds: list[float]
    error: str | None = None
    #: every cell's outputs as Run All left them (a rerun does not change these)
    first: dict[int, list[dict]] = dataclasses.field(default_factory=dict)
    #: per Markdown cell, what its ``{eval}`` expressions showed when Run All reached it
    lab_values: dict[int, dict[str, str]] = dataclasses.field(default_factory=dict)

    @property
    def cells(self):
        return self.notebook.cells

    def outputs(self, index: int) -> list[dict]:
        """The outputs Run All gave cell ``index``."""
        return self.first.get(index, [])

    def code_cells(self) -> list[int]:
        return [i for i, c in enumerate(self.cells) if c.cell_type == "code"]

    def figure_names(self) -> list[str]:
        """The numbered figures the page defines (``{figure}`` with ``:name:``)."""
        return [m for c in self.cells if c.cell_type == "markdown"
                for m in FIGURE_DIRECTIVE.findall(c.source + "\n")]

    def figure_cells(self) -> dict[str, int]:
        """Each numbered figure of the page -> the code cell that glued it."""
        names = set(self.figure_names())
        out = {}
        for i in self.code_cells():
            for name in glue_names(self.outputs(i)):
                if name in names:
                    out.setdefault(name, i)
        return out

    def rerun(self, index: int) -> list[dict]:
        """Execute cell ``index`` once more; its new outputs (an error output if it raised)."""
        cell = nbformat.from_dict(json.loads(json.dumps(self.cells[index])))
        cell.outputs = []
        from nbclient.exceptions import CellExecutionError

        try:
            self.client.execute_cell(cell, index)
        except CellExecutionError:
            pass  # the error is in the cell's outputs
        return [dict(o) for o in cell.outputs]

    def kernel_text(self, expressions: list[str]) -> dict[str, str]:
        """What JupyterLab shows for each ``{eval}`` expression (jupyterlab-myst: the value's
        ``text/plain``, a string without its quotes)."""
        probe = nbformat.v4.new_code_cell(
            "def _wm_probe(exprs):\n"
            "    import json\n"
            "    from IPython import get_ipython\n"
            "    ip = get_ipython()\n"
            "    out = {}\n"
            "    for e in exprs:\n"
            "        try:\n"
            "            v = eval(e, ip.user_ns)\n"
            "            out[e] = ip.display_formatter.format(v)[0].get('text/plain', '')\n"
            "        except Exception as x:\n"
            "            out[e] = f'ERROR {type(x).__name__}: {x}'\n"
            "    print(json.dumps(out))\n"
            f"_wm_probe({json.dumps(expressions)}); del _wm_probe")
        self.cells.append(probe)
        try:
            self.client.execute_cell(probe, len(self.cells) - 1)
        finally:
            self.cells.pop()
        text = "".join(o.get("text", "") for o in probe.outputs if o.get("name") == "stdout")
        values = json.loads(text)
        return {e: re.sub(r"^([\"'])(.*)\1$", r"\2", v, flags=re.S) for e, v in values.items()}

    def site_text(self, expressions: list[str]) -> dict[str, str]:
        """What the site shows for each expression (book/_ext/shared_forms.py, from the values
        the page glued in this run)."""
        glued = {}
        for i in self.code_cells():
            for o in self.outputs(i):
                if o.get("output_type") == "display_data" and "scrapbook" in (
                        o.get("metadata") or {}):
                    name = o["metadata"]["scrapbook"]["name"]
                    glued[name] = o["data"].get(GLUE_PREFIX + "text/plain", "")
        out = {}
        for e in expressions:
            try:
                out[e] = shared_forms.evaluate(e, lambda k: glued[k])
            except Exception as x:  # noqa: BLE001
                out[e] = f"ERROR {type(x).__name__}: {x}"
        return out

    def eval_expressions(self) -> list[tuple[int, str]]:
        return [(i, e) for i, c in enumerate(self.cells) if c.cell_type == "markdown"
                for e in EVAL_ROLE.findall(c.source)]


def run_all(page: str, workdir: pathlib.Path):
    """A context manager: ``page`` Run All in its working-copy notebook, kernel kept alive."""
    import contextlib

    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError

    @contextlib.contextmanager
    def cm():
        book = lab_notebooks.index_book(ROOT)
        nb = lab_notebooks.lab_notebook(ROOT, page, book)
        path = workdir / f"{page}.ipynb"
        path.parent.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, path)
        client = NotebookClient(nb, kernel_name="python3", timeout=CELL_TIMEOUT,
                                resources={"metadata": {"path": str(path.parent)}},
                                record_timing=True)
        seconds = [0.0] * len(nb.cells)
        run = Run(page, nb, client, seconds)
        with client.setup_kernel():
            for i, cell in enumerate(nb.cells):
                if cell.cell_type == "markdown":
                    # JupyterLab (jupyterlab-myst) evaluates a Markdown cell's expressions
                    # when Run All reaches it
                    expressions = EVAL_ROLE.findall(cell.source)
                    if expressions:
                        run.lab_values[i] = run.kernel_text(sorted(set(expressions)))
                    continue
                if cell.cell_type != "code":
                    continue
                t0 = time.perf_counter()
                try:
                    client.execute_cell(cell, i)
                except CellExecutionError as err:
                    run.error = f"cell {i}: {str(err)[-2000:]}"
                    break
                finally:
                    seconds[i] = time.perf_counter() - t0
            run.first = {i: json.loads(json.dumps(c.get("outputs", [])))
                         for i, c in enumerate(nb.cells) if c.cell_type == "code"}
            yield run

    return cm()
