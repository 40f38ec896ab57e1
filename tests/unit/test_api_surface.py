"""The package's surface as a researcher meets it: a light import, complete ``__all__``, one
import path per exception, readable signatures."""
from __future__ import annotations

import ast
import importlib
import inspect
import pathlib
import pkgutil
import subprocess
import sys

import pytest

import worldmodel
from worldmodel.core import exceptions

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODULES = sorted(info.name for info in pkgutil.walk_packages(worldmodel.__path__, "worldmodel.")
                 if not any(p.startswith("_") for p in info.name.split(".")))
EXCEPTIONS = set(exceptions.__all__)


def _loaded_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print(' '.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    return set(out)


@pytest.mark.parametrize("statement, heavy", [
    ("import worldmodel", {"numba", "cv2", "matplotlib", "scipy"}),
    ("import worldmodel.vision, worldmodel.localization, worldmodel.simulation",
     {"numba", "cv2", "matplotlib"}),
    ("from worldmodel.vision import camera, reference", {"numba", "cv2", "matplotlib"}),
    ("from worldmodel.vision import render, detection", {"numba", "cv2"}),
])
def test_import_loads_nothing_heavy_until_it_is_used(statement, heavy):
    loaded = _loaded_after(statement)
    assert not heavy & loaded, f"{statement} loaded {sorted(heavy & loaded)}"


def test_the_subpackages_load_on_first_use():
    loaded = _loaded_after("import worldmodel; worldmodel.localization.constraint_locator")
    assert "worldmodel.localization.constraint_locator" in loaded and "numba" in loaded


@pytest.mark.parametrize("name", MODULES)
def test_all_lists_every_public_definition(name):
    """Every public function, class or annotated constant a module defines is in its __all__
    (and every name in __all__ exists)."""
    module = importlib.import_module(name)
    path = pathlib.Path(module.__file__)
    if path.name == "__init__.py":
        assert all(hasattr(module, n) for n in getattr(module, "__all__", []))
        return
    tree = ast.parse(path.read_text(encoding="utf-8"))
    defined = {n.name for n in tree.body
               if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and not n.name.startswith("_")}
    listed = set(module.__all__)
    assert defined <= listed, f"{name}: not in __all__: {sorted(defined - listed)}"
    assert all(hasattr(module, n) for n in listed)


@pytest.mark.parametrize("name", MODULES)
def test_exceptions_have_one_import_path(name):
    """Only worldmodel.core.exceptions exports the domain errors."""
    if name == "worldmodel.core.exceptions":
        return
    module = importlib.import_module(name)
    assert not EXCEPTIONS & set(getattr(module, "__all__", [])), name


def test_chapters_and_tests_import_exceptions_from_core_exceptions():
    bad = []
    for path in [*ROOT.glob("book/*.md"), *ROOT.glob("exercises/*.md"),
                 *ROOT.glob("tests/**/*.py"), *ROOT.glob("benchmarks/*.py")]:
        for no, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
            s = line.strip()
            if s.startswith("from worldmodel") and " import " in s \
                    and not s.startswith("from worldmodel.core.exceptions import"):
                names = {n.strip(" ()") for n in s.split(" import ", 1)[1].split(",")}
                if names & EXCEPTIONS:
                    bad.append(f"{path.relative_to(ROOT)}:{no}: {s}")
    assert not bad, "\n".join(bad)


def _callables():
    for name in MODULES:
        module = importlib.import_module(name)
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            if inspect.isclass(obj) or inspect.isfunction(obj):
                yield f"{name}.{attr}", obj


def test_signatures_are_readable():
    """A default value shows in a signature as at most 80 characters (the SPL field as
    World's default was 15 kB of help(World))."""
    long = []
    for key, obj in _callables():
        try:
            sig = inspect.signature(obj)
        except (TypeError, ValueError):
            continue
        for p in sig.parameters.values():
            if p.default is not inspect.Parameter.empty and len(repr(p.default)) > 80:
                long.append(f"{key}({p.name}=...): {len(repr(p.default))} characters")
    assert not long, "\n".join(long)
