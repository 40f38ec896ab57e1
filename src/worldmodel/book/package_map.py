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

__all__ = ["PARTS", "public_modules", "part_of", "module_imports", "part_imports",
           "direct_imports", "layer_rows", "ITEM",
           "chapter_labels", "cited_items", "citing_callables", "naming_tests", "item_order"]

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


def naming_tests(root: pathlib.Path) -> dict[str, set[str]]:
    """The tests that name each thesis item in their name or docstring (``eq-2-28`` or
    ``eq_2_28``).

    Parameters
    ----------
    root : pathlib.Path
        The book's repository.

    Returns
    -------
    dict of str to set of str
        Item label -> ``"test_module::test_name"``.
    """
    out: dict[str, set[str]] = defaultdict(set)
    rx = re.compile(rf"\b{ITEM.replace('-', '[-_]')}\b")
    for py in sorted((pathlib.Path(root) / "tests").rglob("test_*.py")):
        for node in ast.walk(ast.parse(py.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test"):
                text = node.name + " " + (ast.get_docstring(node) or "")
                for m in rx.findall(text):
                    out[m.replace("_", "-")].add(f"{py.stem}::{node.name}")
    return dict(out)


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
