"""The package's layers (the subpackages by the thesis' parts) point down only, and no import
closes a cycle -- read from the code's own imports, lazy ones inside functions included.

The order is the one ``worldmodel/__init__.py`` documents and the package page draws:
``core`` at the bottom; ``vision`` (chapter 2) and ``constraints`` (chapter 3) on it, side by
side and independent; ``localization`` (chapter 4); ``simulation``; ``further`` (chapter 5);
``plotting`` (drawing, which nothing computational imports); ``book`` (the chapters' tooling).
"""
from __future__ import annotations

import ast
import importlib
import pathlib

import pytest

import worldmodel

PACKAGE = pathlib.Path(worldmodel.__file__).parent
#: rank of each top-level part; a module may import its own part and parts of lower rank
RANK = {"core": 0, "vision": 1, "constraints": 1, "localization": 2, "simulation": 3,
        "further": 4, "plotting": 5, "book": 6}


def _modules() -> dict[str, pathlib.Path]:
    mods = {}
    for p in PACKAGE.rglob("*.py"):
        parts = p.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mods[name] = p
    return mods


MODULES = _modules()


def imports_of(name: str) -> set[str]:
    """The worldmodel modules ``name`` imports (at top level or inside a function)."""
    path = MODULES[name]
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            base = (".".join(package[:len(package) - node.level + 1] + [node.module or ""])
                    .rstrip(".") if node.level else node.module or "")
            if base.split(".")[0] == "worldmodel":
                for a in node.names:
                    full = f"{base}.{a.name}"
                    found.add(full if full in MODULES else base)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "worldmodel"}
    return found - {name}


def part(name: str) -> str | None:
    """The top-level part of a module (None for the package's own ``__init__``)."""
    bits = name.split(".")
    return bits[1] if len(bits) > 1 else None


def test_every_module_is_in_a_part():
    assert {part(m) for m in MODULES} - {None} == set(RANK)


def test_imports_point_down():
    upward = []
    for name in MODULES:
        for target in imports_of(name):
            src, dst = part(name), part(target)
            if src is None or dst is None or src == dst:
                continue
            if RANK[dst] >= RANK[src]:
                upward.append(f"{name} imports {target} ({src} may not use {dst})")
    assert not upward, "\n".join(upward)


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the directed graph ``edges`` as a list of nodes, or None (depth-first)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(edges.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (c := visit(m)):
                return c
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(edges):
        if n not in state and (c := visit(n)):
            return c
    return None


def test_find_cycle_finds_one():
    # the check itself can fail: a two-module cycle and a self-contained chain
    assert find_cycle({"a": {"b"}, "b": {"a"}}) == ["a", "b", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_closes_a_cycle():
    # a package imports its modules for its public names, and a module its package's
    # __init__ only through those; the edge package -> module is what a cycle would use
    edges = {name: {t for t in imports_of(name) if t in MODULES} for name in MODULES}
    cycle = find_cycle(edges)
    assert cycle is None, " -> ".join(cycle)


@pytest.mark.parametrize("name", sorted(MODULES))
def test_every_module_says_what_it_holds(name):
    module = importlib.import_module(name)
    assert module.__doc__ and len(module.__doc__.split()) >= 8, f"{name} has no docstring"


def private_imports(name: str, source: str, modules=None) -> list[str]:
    """The underscore names module ``name`` takes from another worldmodel module.

    Two forms count: ``from worldmodel.X import _name`` (relative forms resolved), and an
    attribute ``m._name`` of a worldmodel module bound by ``import worldmodel.X [as m]`` or
    ``from worldmodel.P import X [as m]``. Importing a public name under a private alias
    (``import ... cv2_module as _cv2``) is fine, and so is a subpackage's own private module
    (``constraints._common``): a module whose name starts with an underscore holds helpers
    shared inside its subpackage, and its underscore names are that subpackage's own.
    """
    modules = MODULES if modules is None else modules
    is_package = name in modules and modules[name].name == "__init__.py"
    package = name.split(".") if is_package else name.split(".")[:-1]
    tree = ast.parse(source)
    found, bound = [], {}

    def private_module(target: str) -> bool:
        bits = target.split(".")
        return bits[-1].startswith("_") and bits[:-1] == package

    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = (".".join(package[:len(package) - node.level + 1] + [node.module or ""])
                    .rstrip(".") if node.level else node.module or "")
            if base.split(".")[0] != "worldmodel":
                continue
            for a in node.names:
                full = f"{base}.{a.name}"
                if full in modules:
                    bound[a.asname or a.name] = full
                elif a.name.startswith("_") and base != name and not private_module(base):
                    found.append(f"{name}:{node.lineno} imports {a.name} from {base}")
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "worldmodel":
                    bound[a.asname or "worldmodel"] = a.name if a.asname else "worldmodel"
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            continue
        chain, x = [], node.value
        while isinstance(x, ast.Attribute):
            chain.append(x.attr)
            x = x.value
        if isinstance(x, ast.Name) and x.id in bound:
            target = ".".join([bound[x.id], *reversed(chain)])
            if target in modules and target != name and not private_module(target):
                found.append(f"{name}:{node.lineno} uses {target}.{node.attr}")
    return found


def test_private_import_detector_finds_one():
    # the check itself can fail: each planted form is found, the allowed forms are not
    mods = {"worldmodel.a.b": pathlib.Path("b.py"), "worldmodel.a.c": pathlib.Path("c.py"),
            "worldmodel.a._common": pathlib.Path("_common.py")}
    planted = ("from worldmodel.a.c import public, _hidden\n"
               "from .c import _also\n"
               "import worldmodel.a.c\n"
               "from worldmodel.a import c as cc\n"
               "x = worldmodel.a.c._secret + cc._other\n")
    found = private_imports("worldmodel.a.b", planted, mods)
    assert len(found) == 4 and all(s in "\n".join(found)
                                   for s in ("_hidden", "_also", "_secret", "_other")), found
    allowed = ("from worldmodel.a.c import public as _public\n"
               "from worldmodel.a._common import _shared\n"
               "from worldmodel.a.b import _own\n"
               "import worldmodel.a.c as m\n"
               "y = m.public + m.__name__\n")
    assert private_imports("worldmodel.a.b", allowed, mods) == []


def test_no_module_imports_another_modules_private_names():
    found = [hit for name, path in sorted(MODULES.items())
             for hit in private_imports(name, path.read_text(encoding="utf-8"))]
    assert not found, "\n".join(found)
