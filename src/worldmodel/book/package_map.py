"""What the book's page *The package* reads from the package itself, so that it cannot drift
from the code: the public modules, the imports between the package's parts (the layer
diagram), and the thesis index -- which thesis items the chapters label, which functions cite
them in their docstrings and which tests name them.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pathlib
import pkgutil
import re
from collections import defaultdict
from collections.abc import Iterable

__all__ = ["PARTS", "public_modules", "part_of", "module_imports", "part_imports",
           "direct_imports", "layer_rows", "ITEM",
           "chapter_labels", "cited_items", "citing_callables", "names_item", "files_of_tests",
           "naming_tests", "item_order", "item_chapter", "index_markdown"]

#: the package's parts, bottom layer first: a part imports only parts before it in this tuple
#: (``vision`` and ``constraints`` side by side on ``core``; tests/unit/test_layers.py checks)
PARTS = ("core", "vision", "constraints", "localization", "simulation", "further", "plotting",
         "book")

#: a thesis item's label in the book: eq-2-28, fig-4-8, tab-B-1, def-3-4-1, thm-3-3-1, alg-2
ITEM = r"(?:(?:eq|fig|tab)-(?:[1-4]|A|B)-\d+|(?:def|thm|cor)-\d-\d-\d|alg-\d)"
_LABEL_RES = [re.compile(rf"^\(({ITEM})\)=\s*$", re.M),
              re.compile(rf"^:(?:label|name): ({ITEM})\s*$", re.M),
              re.compile(rf"^\$\$ \(({ITEM})\)\s*$", re.M)]


def public_modules() -> list[str]:
    """Every public module of ``worldmodel`` (no part of its name starts with ``_``), sorted.

    Returns
    -------
    list of str
        Dotted module names, e.g. ``"worldmodel.vision.camera"``.
    """
    import worldmodel
    return sorted(info.name for info in pkgutil.walk_packages(worldmodel.__path__, "worldmodel.")
                  if not any(p.startswith("_") for p in info.name.split(".")))


def part_of(module: str) -> str:
    """The part of the package a module belongs to (``"vision"`` for
    ``worldmodel.vision.camera``).

    Parameters
    ----------
    module : str
        A dotted module name inside ``worldmodel``.

    Returns
    -------
    str
        One of :data:`PARTS`.

    Raises
    ------
    ValueError
        If ``module`` is not inside one of the parts.
    """
    bits = str(module).split(".")
    if len(bits) < 2 or bits[0] != "worldmodel" or bits[1] not in PARTS:
        raise ValueError(f"module must be a module of one of the parts {PARTS}, got {module!r}")
    return bits[1]


def module_imports(module: str) -> set[str]:
    """The ``worldmodel`` modules ``module`` imports, at top level or inside functions.

    Parameters
    ----------
    module : str
        A dotted module name inside ``worldmodel``.

    Returns
    -------
    set of str
        Dotted names of the imported package modules (a name imported from a package that
        is itself a module counts as that module).
    """
    mod = importlib.import_module(module)
    path = pathlib.Path(inspect.getfile(mod))
    package = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    known = set(public_modules())
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = (".".join(package[:len(package) - node.level + 1] + [node.module or ""])
                    .rstrip(".") if node.level else node.module or "")
            if base.split(".")[0] == "worldmodel":
                for a in node.names:
                    full = f"{base}.{a.name}"
                    found.add(full if full in known else base)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "worldmodel"}
    return found - {module}


def part_imports() -> dict[tuple[str, str], int]:
    """How many module imports lead from one part of the package to another.

    Returns
    -------
    dict of (str, str) to int
        ``(importing part, imported part)`` -> the number of (module, module) import pairs
        between them; imports inside a part are left out.
    """
    counts: dict[tuple[str, str], set[tuple[str, str]]] = defaultdict(set)
    for m in public_modules():
        if m.count(".") < 1:
            continue
        for t in module_imports(m):
            if t.count(".") >= 1 and part_of(m) != part_of(t):
                counts[(part_of(m), part_of(t))].add((m, t))
    return {k: len(v) for k, v in sorted(counts.items())}


def direct_imports(imports: dict[tuple[str, str], int]) -> dict[tuple[str, str], int]:
    """The imports between parts that no chain of other imports implies (the transitive
    reduction): what the layer diagram draws.

    Parameters
    ----------
    imports : dict of (str, str) to int
        As :func:`part_imports` gives them.

    Returns
    -------
    dict of (str, str) to int
        The subset of ``imports`` whose imported part is not reachable through another part
        the importing part imports.
    """
    succ: dict[str, set[str]] = defaultdict(set)
    for a, b in imports:
        succ[a].add(b)

    def reachable(start: str) -> set[str]:
        seen, todo = set(), [start]
        while todo:
            for n in succ[todo.pop()]:
                if n not in seen:
                    seen.add(n)
                    todo.append(n)
        return seen

    return {(a, b): n for (a, b), n in imports.items()
            if not any(b in reachable(c) for c in succ[a] - {b})}


def layer_rows(imports: dict[tuple[str, str], int]) -> list[list[str]]:
    """The parts in rows, the top row first: a part one row above the highest part it
    imports (the longest chain of imports below it), the parts of a row in :data:`PARTS`
    order.

    Parameters
    ----------
    imports : dict of (str, str) to int
        As :func:`part_imports` gives them (it must have no cycle).

    Returns
    -------
    list of list of str
        The rows, from the top.
    """
    parts = [p for p in PARTS if any(p in e for e in imports)]
    height: dict[str, int] = {}

    def level(p: str, path: tuple[str, ...] = ()) -> int:
        if p in path:
            raise ValueError(f"imports close a cycle: {' -> '.join((*path, p))}")
        if p not in height:
            below = [b for a, b in imports if a == p]
            height[p] = 1 + max((level(b, (*path, p)) for b in below), default=-1)
        return height[p]

    top = max(level(p) for p in parts)
    return [[p for p in parts if height[p] == h] for h in range(top, -1, -1)]


def chapter_labels(root: pathlib.Path) -> dict[str, str]:
    """The thesis items the book labels, with the page that holds each.

    Parameters
    ----------
    root : pathlib.Path
        The book's repository (:func:`worldmodel.book.repository_root`).

    Returns
    -------
    dict of str to str
        Item label (``"eq-2-28"``) -> page (``"book/ch2_2_methods"``), the first page that
        labels it.
    """
    pages: dict[str, str] = {}
    root = pathlib.Path(root)
    for md in sorted([*root.glob("book/*.md"), *root.glob("exercises/*.md")]):
        text = md.read_text(encoding="utf-8")
        for rx in _LABEL_RES:
            for label in rx.findall(text):
                pages.setdefault(label, md.relative_to(root).with_suffix("").as_posix())
    return pages


_CITES = [
    (re.compile(r"[Ff]ig(?:ure|\.)\s*([1-4])\.(\d+)"), "fig-{}-{}"),
    (re.compile(r"[Tt]able\s*([1-4AB])\.(\d+)"), "tab-{}-{}"),
    (re.compile(r"Algorithm\s*(\d)"), "alg-{}"),
    (re.compile(r"Def(?:inition|\.)\s*(\d)\.(\d)\.(\d)"), "def-{}-{}-{}"),
    (re.compile(r"(?:Satz|Theorem)\s*(\d)\.(\d)\.(\d)"), "thm-{}-{}-{}"),
    (re.compile(r"(?:Korollar|Corollary)\s*(\d)\.(\d)\.(\d)"), "cor-{}-{}-{}"),
]
_EQUATIONS = re.compile(r"\(([1-4A])\.(\d+)\)(?:\s*[-–]\s*\(\1\.(\d+)\))?")


def cited_items(doc: str) -> set[str]:
    """The thesis items a docstring cites: equations ``(2.28)`` and ranges ``(2.41)-(2.52)``,
    figures, tables, algorithms, definitions, theorems and corollaries by their numbers.

    Parameters
    ----------
    doc : str
        A docstring.

    Returns
    -------
    set of str
        Item labels as the book uses them (``"eq-2-28"``, ``"fig-3-2"``, ``"alg-2"``); a range
        of equations counts every equation in it (at most 40).
    """
    out: set[str] = set()
    for m in _EQUATIONS.finditer(doc):
        lo = int(m.group(2))
        hi = int(m.group(3) or lo)
        out.update(f"eq-{m.group(1)}-{k}" for k in range(lo, min(hi, lo + 40) + 1))
    for rx, form in _CITES:
        out.update(form.format(*g) if isinstance(g, tuple) else form.format(g)
                   for g in rx.findall(doc))
    return out


def citing_callables() -> dict[str, set[str]]:
    """The public functions, classes and methods whose docstrings cite each thesis item (the
    computational parts only: not :mod:`worldmodel.plotting` nor :mod:`worldmodel.book`).

    Returns
    -------
    dict of str to set of str
        Item label -> names such as ``"vision.reference.tilt_from_ball"``.
    """
    out: dict[str, set[str]] = defaultdict(set)
    for name in public_modules():
        if name.count(".") < 1 or part_of(name) in ("plotting", "book"):
            continue
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", []):
            obj = getattr(mod, attr)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) \
                    or obj.__module__ != mod.__name__:
                continue
            members = [(attr, obj)]
            if inspect.isclass(obj):
                members += [(f"{attr}.{m}", f) for m, f in vars(obj).items()
                            if not m.startswith("_") and callable(f)]
            for qual, f in members:
                for item in cited_items(inspect.getdoc(f) or ""):
                    out[item].add(f"{name.removeprefix('worldmodel.')}.{qual}")
    return dict(out)


def names_item(text: str, item: str) -> bool:
    """Whether ``text`` names the thesis item ``item``: the label written as a whole word
    (``eq-2-2`` is named by ``"eq-2-2:"`` but not by ``"eq-2-28"``), the rule of the
    project's ledger tool ``thesis-coverage``.

    Parameters
    ----------
    text : str
        Any text, e.g. the source of a test.
    item : str
        An item label such as ``"eq-2-28"``.

    Returns
    -------
    bool
        True if ``item`` occurs in ``text`` between word boundaries (``\\b``).
    """
    # the substring test first: the same answer, much faster where the label is absent
    return item in text and re.search(rf"\b{re.escape(item)}\b", text) is not None


def files_of_tests(root: pathlib.Path) -> list[pathlib.Path]:
    """The files in which the tests name thesis items: every ``*.py`` under ``tests/`` (test
    modules, ``conftest.py``, helper modules), none below a ``_build`` folder.

    Parameters
    ----------
    root : pathlib.Path
        The book's repository.

    Returns
    -------
    list of pathlib.Path
        The files, sorted.
    """
    base = pathlib.Path(root) / "tests"
    return sorted(p for p in base.rglob("*.py")
                  if p.is_file() and "_build" not in p.relative_to(base).parts)


def _span(node: ast.AST, lines: list[str]) -> tuple[int, int]:
    """The 1-based line range of a top-level statement or method: its decorators and the
    comment lines right above it included."""
    start = min([d.lineno for d in getattr(node, "decorator_list", [])] + [node.lineno])
    while start > 1 and lines[start - 2].lstrip().startswith("#"):
        start -= 1
    return start, node.end_lineno or node.lineno


def _used_names(node: ast.AST) -> set[str]:
    """The names a statement reads, and a function's parameters (the fixtures a test asks
    for)."""
    used: set[str] = set()
    for n in ast.walk(node):
        if isinstance(n, ast.Name):
            used.add(n.id)
        elif isinstance(n, ast.arg):
            used.add(n.arg)
    return used


def _defined_names(node: ast.AST) -> set[str]:
    """The module-level names a statement binds."""
    if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        return {node.name}
    targets = (node.targets if isinstance(node, ast.Assign)
               else [node.target] if isinstance(node, (ast.AnnAssign, ast.AugAssign)) else [])
    return {n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name)}


def _is_test(node: ast.AST) -> bool:
    return isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) \
        and node.name.startswith("test")


def _module_tests(source: str) -> dict[str, str]:
    """A test module's test functions with the text each one names items by: its own source
    (the comment lines above it, its markers and ``parametrize`` ids, its docstring and body),
    the module's ``pytestmark``, its class's own lines and, followed through, the module-level
    data, helpers and fixtures it reads by name."""
    lines = source.splitlines(keepends=True)

    def text(span: tuple[int, int]) -> str:
        return "".join(lines[span[0] - 1:span[1]])

    tests: list[tuple[str, ast.AST, str]] = []       # (name, node, its class's own lines)
    defs: dict[str, list[ast.AST]] = defaultdict(list)
    marks = ""
    for node in ast.parse(source).body:
        if _is_test(node):
            tests.append((node.name, node, ""))
        elif isinstance(node, ast.ClassDef) and node.name.startswith("Test"):
            methods = [m for m in node.body if _is_test(m)]
            inside = {k for m in methods for k in range(_span(m, lines)[0],
                                                        _span(m, lines)[1] + 1)}
            a, b = _span(node, lines)
            own = "".join(lines[k - 1] for k in range(a, b + 1) if k not in inside)
            tests += [(f"{node.name}::{m.name}", m, own) for m in methods]
        elif "pytestmark" in _defined_names(node):
            marks += text(_span(node, lines))
        else:
            for name in _defined_names(node):
                defs[name].append(node)
    reads: dict[int, set[str]] = {}

    def used(node: ast.AST) -> set[str]:
        if id(node) not in reads:
            reads[id(node)] = _used_names(node)
        return reads[id(node)]

    out: dict[str, str] = {}
    for name, node, own in tests:
        parts, seen, todo = [text(_span(node, lines)), own, marks], set(), set(used(node))
        while todo:
            n = todo.pop()
            seen.add(n)
            for d in defs.get(n, []):
                parts.append(text(_span(d, lines)))
                todo |= used(d) - seen
        out[name] = "".join(parts)
    return out


def naming_tests(root: pathlib.Path, items: Iterable[str] | None = None) -> dict[str, set[str]]:
    """The tests that name each thesis item, found as the ledger tool ``thesis-coverage``
    finds them: the label written as a whole word (:func:`names_item`) anywhere in a ``*.py``
    file under ``tests/`` (:func:`files_of_tests`) -- a docstring, a ``pytest.mark.thesis``
    marker, a ``parametrize`` id, a comment.

    Each mention is credited to the test functions whose text holds it (a test's own source,
    markers and ids, the module's ``pytestmark``, and the module-level data, helpers and
    fixtures it reads by name); a file that names an item only outside its test functions (a
    module docstring, a comment between tests, a helper module such as ``conftest.py``)
    counts once, as the file. So an item has at least one test exactly when
    ``thesis-coverage`` finds it named in the tests.

    Parameters
    ----------
    root : pathlib.Path
        The book's repository.
    items : iterable of str, optional
        The item labels to look for; by default every label of the book
        (:func:`chapter_labels`).

    Returns
    -------
    dict of str to set of str
        Item label -> tests such as ``"unit/test_reference.py::test_tilt_from_ball"`` or,
        for a file, ``"unit/test_book_interactive.py"``; items no test names are left out.
    """
    root = pathlib.Path(root)
    labels = sorted(chapter_labels(root) if items is None else set(items))
    out: dict[str, set[str]] = defaultdict(set)
    for py in files_of_tests(root):
        source = py.read_text(encoding="utf-8", errors="replace")
        present = [i for i in labels if names_item(source, i)]
        if not present:
            continue
        name = py.relative_to(root / "tests").as_posix()
        try:
            tests = _module_tests(source)
        except SyntaxError:
            tests = {}
        for item in present:
            hits = {f"{name}::{t}" for t, text in tests.items() if names_item(text, item)}
            out[item] |= hits or {name}
    return dict(out)


#: the chapters of the thesis as the index heads them, in the thesis' order
_CHAPTER_NAMES = {**{str(n): f"Chapter {n}" for n in range(1, 6)},
                  **{c: f"Appendix {c}" for c in "AB"}}


def item_chapter(item: str, page: str) -> str:
    """The chapter of the thesis an item belongs to: the number in its label
    (``eq-2-28`` -> ``"2"``, ``tab-B-1`` -> ``"B"``, ``def-3-4-1`` -> ``"3"``); an algorithm,
    whose label holds no chapter, belongs to the chapter of the page that shows it.

    Parameters
    ----------
    item : str
        An item label.
    page : str
        The page that holds it, as :func:`chapter_labels` gives it (``"book/ch4_2_algorithms"``,
        ``"book/appendix_a"``).

    Returns
    -------
    str
        ``"1"`` ... ``"5"``, ``"A"`` or ``"B"``; ``""`` if neither label nor page tells.
    """
    kind, *num = str(item).split("-")
    if kind != "alg" and num and num[0] in _CHAPTER_NAMES:
        return num[0]
    m = re.search(r"(?:^|/)(?:ch(\d)|appendix_([a-z]))", str(page))
    return (m[1] or m[2].upper()) if m else ""


def _role(item: str) -> str:
    """The MyST role that writes an item's number and links it."""
    return {"eq": "eq", "fig": "numref", "tab": "numref"}.get(item.split("-")[0], "prf:ref")


def _test_names(tests: Iterable[str]) -> str:
    """Tests as the index lists them: by file, the file's test functions after it -- as plain
    text, which breaks where a long name does not fit the column (a code literal would not)."""
    by_file: dict[str, list[str]] = defaultdict(list)
    for t in sorted(tests):
        file, _, name = t.partition("::")
        by_file[file] += [name] if name else []
    return "; ".join(f"`{f}`: " + ", ".join(names) if names
                     else f"`{f}` (outside its test functions)" for f, names in by_file.items())


def index_markdown(pages: dict[str, str], implemented: dict[str, set[str]],
                   tested: dict[str, set[str]]) -> str:
    """The thesis index as MyST Markdown, one part per chapter of the thesis: a line of
    totals, a table of short columns (the item, the page that shows it, how many functions
    cite it, how many tests name it) and a folded dropdown that names those functions and
    tests.

    Parameters
    ----------
    pages : dict of str to str
        Item -> page, as :func:`chapter_labels` gives it; every item gets a row.
    implemented : dict of str to set of str
        Item -> citing functions, as :func:`citing_callables` gives them.
    tested : dict of str to set of str
        Item -> tests, as :func:`naming_tests` gives them.

    Returns
    -------
    str
        The Markdown.
    """
    chapters: dict[str, list[str]] = defaultdict(list)
    for item in sorted(pages, key=item_order):
        chapters[item_chapter(item, pages[item])].append(item)
    order = [*_CHAPTER_NAMES, ""]
    parts = []
    for ch in sorted(chapters, key=lambda c: order.index(c) if c in order else len(order)):
        items = chapters[ch]
        name = _CHAPTER_NAMES.get(ch, "Other items")
        n_tested = sum(bool(tested.get(i)) for i in items)
        rows = [f"| {{{_role(i)}}}`{i}` | {{doc}}`/{pages[i]}` |"
                f" {len(implemented.get(i, ()))} | {len(tested.get(i, ()))} |" for i in items]
        names = [f"* {{{_role(i)}}}`{i}` – implemented by "
                 + (", ".join(f"`{f}`" for f in sorted(implemented.get(i, ()))) or "none")
                 + "; tested by " + (_test_names(tested.get(i, ())) or "none")
                 for i in items]
        parts.append("\n".join([
            f"**{name}**: {len(items)} items, {n_tested} of them named in tests.",
            "",
            "| item | where in the book | functions | tests |",
            "|:---|:---|---:|---:|",
            *rows,
            "",
            f":::{{dropdown}} {name}: the functions and tests of each item",
            "",
            *names,
            ":::",
        ]))
    n_tests = len({t for i in pages for t in tested.get(i, ())})
    total = (f"{len(pages)} items, {sum(bool(tested.get(i)) for i in pages)} of them named in"
             f" tests ({n_tests} test functions and files in all).")
    return "\n\n".join([total, *parts]) + "\n"


def item_order(item: str) -> tuple[int, list[int]]:
    """A sort key that orders thesis items as the thesis does: equations, figures, tables,
    definitions, theorems, corollaries, algorithms, each by number.

    Parameters
    ----------
    item : str
        An item label such as ``"eq-2-28"``.

    Returns
    -------
    tuple
        The key.
    """
    kind, *num = str(item).split("-")
    kinds = ("eq", "fig", "tab", "def", "thm", "cor", "alg")
    return (kinds.index(kind) if kind in kinds else len(kinds),
            [int(n) if n.isdigit() else ord(n) - 100 for n in num])
