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
    if not (isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Call)):
        return False
    func = stmt.value.func
    return ((isinstance(func, ast.Name) and func.id in ("glue", "Markdown"))
            or (isinstance(func, ast.Attribute) and func.attr == "glue_text"))


def test_chapters_found():
    assert len(CHAPTERS) >= 12


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_code_fits_the_column(path):
    wide = [(i, len(line), line) for i, c in enumerate(_cells(path))
            for line in c.source.split("\n") if len(line) > CODE_COLUMN]
    assert not wide, (f"{path.name}: {len(wide)} code lines wider than {CODE_COLUMN} "
                      f"characters, e.g. cell {wide[0][0]}: {wide[0][2]!r}")


#: the longest function a chapter or exercise cell may define (def line to last line): longer
#: experiment or drawing code belongs in the package, with its tests
MAX_FUNCTION_LINES = 15


def long_functions(source: str) -> list[tuple[str, int]]:
    """``(name, lines)`` of each function in ``source`` longer than MAX_FUNCTION_LINES."""
    return [(n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(_tree(source))
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            and n.end_lineno - n.lineno + 1 > MAX_FUNCTION_LINES]


def test_long_functions_are_found():
    body = "\n".join(f"    x{i} = {i}" for i in range(15))
    assert long_functions(f"def f():\n{body}\n") == [("f", 16)]
    assert long_functions("def g():\n    return 1\n") == []


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_chapter_functions_are_short(path):
    """No chapter or exercise cell defines a function over 15 lines: the chapters call the
    package, where experiment code lives with its tests."""
    long = [f"cell {i}: {name} ({n} lines)" for i, c in enumerate(_cells(path))
            for name, n in long_functions(c.source)]
    assert not long, f"{path.name}: " + "; ".join(long)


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
def test_figure_cells_remove_their_output(path):
    """book.glue_figure shows the figure in the cell's output (for JupyterLab) and glues it for
    the site's {figure} directive; on the site the figure shows once, where the directive is,
    so a figure cell's own output is removed (tests/notebooks checks that it holds nothing
    else)."""
    bad = [f"cell {i}: {cell.source.strip()[:60]!r}" for i, cell in enumerate(_cells(path))
           if "glue_figure(" in cell.source
           and not {"remove-output", "remove-cell"} & set(cell.metadata.get("tags", []))]
    assert not bad, (f"{path.name}: glue_figure in a cell not tagged remove-output (the "
                     "figure would show twice on the site): " + "; ".join(bad))


# --------------------------------------------------------------------------- rerunning a cell

class _Names(ast.NodeVisitor):
    """The top-level names a cell binds, and the names it reads before binding them (in its
    own code or in the functions, lambdas and comprehensions it defines)."""

    def __init__(self):
        self.binds: dict[str, tuple[int, int]] = {}
        self.loads: list[tuple[tuple[int, int], str]] = []
        self._depth = 0

    def _bind(self, name, node):
        if self._depth == 0:
            self.binds.setdefault(name, (node.lineno, node.col_offset))

    def visit_Name(self, node):
        if isinstance(node.ctx, ast.Load):
            self.loads.append(((node.lineno, node.col_offset), node.id))
        else:
            self._bind(node.id, node)

    def visit_AugAssign(self, node):
        if isinstance(node.target, ast.Name):  # reads the old value
            self.loads.append(((node.lineno, node.col_offset - 1), node.target.id))
        self.generic_visit(node)

    def _scope(self, node, params, body):
        before = len(self.loads)
        local = set(params)
        for sub in ast.walk(node):
            if isinstance(sub, ast.Name) and isinstance(sub.ctx, ast.Store):
                local.add(sub.id)
            elif isinstance(sub, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) \
                    and sub is not node:
                local.add(sub.name)
        self._depth += 1
        for b in body:
            self.visit(b)
        self._depth -= 1
        self.loads[before:] = [(p, n) for p, n in self.loads[before:] if n not in local]

    def visit_FunctionDef(self, node):
        for d in [*node.decorator_list, *node.args.defaults,
                  *[d for d in node.args.kw_defaults if d]]:
            self.visit(d)
        self._bind(node.name, node)
        a = node.args
        params = [x.arg for x in [*a.posonlyargs, *a.args, *a.kwonlyargs]]
        params += [x.arg for x in (a.vararg, a.kwarg) if x]
        self._scope(node, params, node.body)

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_Lambda(self, node):
        self._scope(node, [x.arg for x in node.args.args], [node.body])

    def visit_ClassDef(self, node):
        self._bind(node.name, node)
        self._depth += 1
        self.generic_visit(node)
        self._depth -= 1

    def _comprehension(self, node):
        targets = {n.id for g in node.generators for n in ast.walk(g.target)
                   if isinstance(n, ast.Name)}
        before = len(self.loads)
        self._depth += 1
        self.generic_visit(node)
        self._depth -= 1
        self.loads[before:] = [(p, n) for p, n in self.loads[before:] if n not in targets]

    visit_ListComp = visit_SetComp = visit_GeneratorExp = visit_DictComp = _comprehension

    def visit_Import(self, node):
        for a in node.names:
            self._bind((a.asname or a.name).split(".")[0], node)

    visit_ImportFrom = visit_Import

    def reads(self) -> set[str]:
        return {n for pos, n in self.loads if n not in self.binds or pos <= self.binds[n]}


def _cell_names(source: str) -> _Names:
    v = _Names()
    v.visit(_tree(source))
    return v


#: deliberate exceptions to "no name read by a cell is rebound by a later cell": none yet
REBIND_EXCEPTIONS: dict[str, set[str]] = {}


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_no_cell_reads_a_name_a_later_cell_rebinds(path):
    """After Run All, rerunning a cell must give what it gave: so no name that a cell reads
    from the cells above may be bound again further down (a student who edits and reruns the
    figure cell would otherwise draw with the later value)."""
    import builtins

    cells = [_cell_names(c.source) for c in _cells(path)]
    allowed = REBIND_EXCEPTIONS.get(path.name, set())
    bad = []
    for i, cell in enumerate(cells):
        for name in sorted(cell.reads() - allowed):
            if hasattr(builtins, name):
                continue
            later = [j for j in range(i + 1, len(cells)) if name in cells[j].binds]
            if later and any(name in cells[j].binds for j in range(i)):
                bad.append(f"cell {i} reads {name!r}, which cell {later[0]} binds again")
    assert not bad, f"{path.name}: " + "; ".join(bad)


EVAL_ROLE = re.compile(r"(?<!`)\{eval\}`([^`]+)`")


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_inline_values_are_computed_above_their_text(path):
    """JupyterLab evaluates a Markdown cell's ``{eval}`` when Run All reaches the cell: every
    name an expression reads must be bound by a code cell above it (and, for the site, glued
    there with book.glue_text)."""
    import sys

    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    import shared_forms

    nb = jupytext.read(path)
    bound: set[str] = set()
    glued: set[str] = set()
    bad = []
    for cell in nb.cells:
        if cell.cell_type == "code":
            names = _cell_names(cell.source)
            bound |= set(names.binds)
            for node in ast.walk(_tree(cell.source)):
                if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                        and node.func.attr == "glue_text"):
                    glued |= {k.arg for k in node.keywords if k.arg}
            continue
        for expression in EVAL_ROLE.findall(cell.source):
            try:
                names = shared_forms.expression_names(expression)
            except shared_forms.EvalError as err:
                bad.append(str(err))
                continue
            for name in names:
                if name not in bound:
                    bad.append(f"{{eval}}`{expression}` reads {name!r} before a cell binds it")
                elif name != shared_forms.REGISTRY and name not in glued:
                    bad.append(f"{{eval}}`{expression}`: {name!r} is bound but not glued "
                               f"(book.glue_text({name}={name}))")
    assert not bad, f"{path.name}: " + "; ".join(bad[:40])


#: a shown cell holds the computation a section explains, the package call with its
#: parameters: at most this many non-blank lines (issue 23); checks, glue and plotting go in
#: folded cells after it
MAX_SHOWN_LINES = 25
#: the share of a chapter's code lines (outside folded solutions) a reader sees
MAX_SHOWN_SHARE = 0.30
#: pages whose code *is* the subject: the quickstart teaches the package by its calls
CODE_PAGES = {"quickstart.md"}


def _shown_lines(path: pathlib.Path) -> list[tuple[int, int, bool]]:
    """``(cell index, non-blank lines, shown)`` of each code cell; a cell inside an exercise's
    solution (``solution-start`` … ``solution-end``, folded on the site) counts as folded."""
    nb = jupytext.read(path)
    out, in_solution, k = [], False, 0
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for m in re.finditer(r"\{solution-(start|end)\}", cell.source):
                in_solution = m.group(1) == "start"
            continue
        if cell.cell_type != "code":
            continue
        n = sum(1 for line in cell.source.split("\n") if line.strip())
        out.append((k, n, not (_is_folded(cell) or in_solution)))
        k += 1
    return out


def test_shown_lines_count_solutions_as_folded(tmp_path):
    p = tmp_path / "x.md"
    p.write_text("---\njupytext:\n  text_representation:\n    extension: .md\n"
                 "    format_name: myst\nkernelspec:\n  name: python3\n  language: python\n"
                 "  display_name: Python 3\n---\n"
                 "```{code-cell} ipython3\na = 1\n```\n\n```{solution-start} s\n```\n\n"
                 "```{code-cell} ipython3\nb = 2\nc = 3\n```\n\n```{solution-end}\n```\n\n"
                 "```{code-cell} ipython3\n:tags: [hide-input]\n\nd = 4\n```\n", encoding="utf-8")
    assert _shown_lines(p) == [(0, 1, True), (1, 2, False), (2, 1, False)]


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.name)
def test_shown_cells_are_short(path):
    """Visible code is the computation: no shown cell over MAX_SHOWN_LINES lines (issue 23)."""
    long = [f"cell {i} ({n} lines)" for i, n, shown in _shown_lines(path)
            if shown and n > MAX_SHOWN_LINES]
    assert not long, (f"{path.name}: shown cells longer than {MAX_SHOWN_LINES} lines: "
                      + ", ".join(long) + " - fold the checks, glue and plotting after it")


@pytest.mark.parametrize("path", [p for p in CHAPTERS if p.name not in CODE_PAGES],
                         ids=lambda p: p.name)
def test_most_code_is_folded(path):
    """At most MAX_SHOWN_SHARE of a page's code lines are shown (issue 23): the reader sees
    explanation, a short computation and the figure, the checks are folded."""
    cells = _shown_lines(path)
    total = sum(n for _, n, _ in cells)
    shown = sum(n for _, n, s in cells if s)
    assert shown <= MAX_SHOWN_SHARE * total, (
        f"{path.name}: {shown} of {total} code lines shown ({shown / total:.0%}), at most "
        f"{MAX_SHOWN_SHARE:.0%} allowed")
