"""Every public function, class and method of the package has a numpydoc docstring with the
sections its signature calls for -- Parameters (each parameter documented, none that does
not exist), Returns where it returns a value -- checked with numpydoc's own validator, the
standard the package is written in (book/api renders these sections).

Run ``python -m tests.unit.test_docstrings worldmodel.core`` for a report of one part.
"""
from __future__ import annotations

import importlib
import inspect
import pkgutil
import sys

import pytest
from numpydoc.validate import validate

import worldmodel

#: numpydoc's checks held: GL08 no docstring, PR01 a parameter not documented, PR02 a
#: documented parameter that does not exist, RT01 no Returns section for a value returned
CHECKS = {"GL08", "PR01", "PR02", "RT01"}


def public_callables(prefix: str = "worldmodel") -> list[str]:
    """Dotted names of the public functions and classes (by each module's ``__all__``,
    defined in that module) and of their public methods."""
    out = []
    for info in pkgutil.walk_packages(worldmodel.__path__, "worldmodel."):
        name = info.name
        if any(p.startswith("_") for p in name.split(".")) or not name.startswith(prefix):
            continue
        mod = importlib.import_module(name)
        for attr in getattr(mod, "__all__", []):
            obj = getattr(mod, attr)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) \
                    or getattr(obj, "__module__", None) != name:
                continue
            out.append(f"{name}.{attr}")
            if inspect.isclass(obj):
                out += [f"{name}.{attr}.{k}" for k, f in vars(obj).items()
                        if not k.startswith("_") and inspect.isfunction(f)]
    return sorted(out)


def problems(name: str) -> list[str]:
    """numpydoc's findings of :data:`CHECKS` for one callable."""
    return [f"{code}: {msg}" for code, msg in validate(name)["errors"] if code in CHECKS]


def report(prefix: str) -> int:
    """Print the problems of every callable under ``prefix``; return their number."""
    n = 0
    for name in public_callables(prefix):
        for p in problems(name):
            print(f"{name}: {p}")
            n += 1
    print(f"{n} problems in {len(public_callables(prefix))} callables under {prefix}")
    return n


CALLABLES = public_callables()


def test_the_walk_finds_the_package():
    assert len(CALLABLES) > 500
    assert "worldmodel.vision.reference.tilt_from_ball" in CALLABLES


def test_the_validator_finds_a_missing_section(tmp_path, monkeypatch):
    # the check itself can fail: a function that documents nothing of its signature
    source = 'def f(x):\n    """Half of x."""\n    return x / 2\n'
    (tmp_path / "bare_module_for_numpydoc.py").write_text(source, encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.import_module("bare_module_for_numpydoc")
    found = {p.split(":")[0] for p in problems("bare_module_for_numpydoc.f")}
    assert found == {"PR01", "RT01"}


@pytest.mark.parametrize("name", CALLABLES)
def test_docstring_has_its_sections(name):
    found = problems(name)
    assert not found, f"{name}:\n" + "\n".join(found)


if __name__ == "__main__":
    sys.exit(1 if report(sys.argv[1] if len(sys.argv) > 1 else "worldmodel") else 0)
