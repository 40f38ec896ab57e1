"""Every public function, class and method of the package has a numpydoc docstring with the
sections its signature calls for -- Parameters (each parameter documented, none that does
not exist), Returns where it returns a value -- checked with numpydoc's own validator, the
standard the package is written in (book/api renders these sections); and a Raises section
where its own code raises.

Run ``python -m tests.unit.test_docstrings worldmodel.core`` for a report of one part.
"""
from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import sys
import textwrap

import pytest
from numpydoc.docscrape import NumpyDocString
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


def resolve(name: str) -> object:
    """The function, class or method of a dotted name of :func:`public_callables`."""
    parts = name.split(".")
    for i in range(len(parts) - 1, 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
            break
        except ImportError:
            continue
    for attr in parts[i:]:
        obj = vars(obj)[attr] if inspect.isclass(obj) else getattr(obj, attr)
    return obj


#: the methods whose raising a class documents in its own docstring (numpydoc's convention:
#: the class docstring is the constructor's)
CONSTRUCTORS = ("__init__", "__new__", "__post_init__")


def own_raises(node: ast.AST) -> list[ast.Raise]:
    """The ``raise`` statements of a function's own body: not those of the functions, lambdas
    and classes nested in it, and not a bare ``raise`` that re-raises inside ``except``."""
    found = []

    def visit(n: ast.AST, in_except: bool) -> None:
        for child in ast.iter_child_nodes(n):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef,
                                  ast.Lambda)):
                continue
            if isinstance(child, ast.Raise) and not (child.exc is None and in_except):
                found.append(child)
            visit(child, in_except or isinstance(child, ast.ExceptHandler))

    visit(node, False)
    return found


def raises_itself(source: str) -> bool:
    """Whether the function (or the constructor of the class) defined in ``source`` raises in
    its own body (:func:`own_raises`)."""
    top = next(n for n in ast.parse(textwrap.dedent(source)).body
               if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)))
    if isinstance(top, ast.ClassDef):
        return any(own_raises(f) for f in top.body
                   if isinstance(f, ast.FunctionDef) and f.name in CONSTRUCTORS)
    return bool(own_raises(top))


def missing_raises(name: str) -> bool:
    """A callable that raises in its own body (a class: in its constructor) but whose
    docstring has no Raises section."""
    obj = resolve(name)
    source = inspect.getsource(obj if inspect.isclass(obj) else inspect.unwrap(obj))
    return raises_itself(source) and not NumpyDocString(inspect.getdoc(obj) or "")["Raises"]


def report(prefix: str) -> int:
    """Print the problems of every callable under ``prefix``; return their number."""
    n = 0
    for name in public_callables(prefix):
        for p in problems(name) + (["no Raises section"] if missing_raises(name) else []):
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


def test_the_raise_finder_finds_a_raise_and_only_its_own():
    # the check itself can fail: which raises are the function's own
    assert raises_itself("def f(x):\n    if x:\n        raise ValueError('x')\n")
    assert raises_itself("class C:\n    def __init__(self, x):\n        raise TypeError\n")
    assert not raises_itself("class C:\n    def m(self):\n        raise TypeError\n")
    assert not raises_itself("def f(x):\n    def g():\n        raise ValueError\n"
                             "    h = lambda: g()\n    return g\n")
    assert not raises_itself("def f(x):\n    try:\n        return 1 / x\n"
                             "    except ZeroDivisionError:\n        raise\n")
    assert raises_itself("def f(x):\n    try:\n        return 1 / x\n"
                         "    except ZeroDivisionError:\n        raise ValueError('x') from None\n")


def test_the_raises_check_finds_a_missing_section(tmp_path, monkeypatch):
    source = ('def f(x):\n    """Half of x.\n\n    Parameters\n    ----------\n'
              '    x : float\n        A number.\n    """\n'
              '    if x < 0:\n        raise ValueError("x < 0")\n    return x / 2\n')
    (tmp_path / "raising_module_for_numpydoc.py").write_text(source, encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.import_module("raising_module_for_numpydoc")
    assert missing_raises("raising_module_for_numpydoc.f")


@pytest.mark.parametrize("name", CALLABLES)
def test_a_callable_that_raises_says_so(name):
    """A public callable whose own code has a ``raise`` (not in a nested function; a class:
    in its constructor) documents it in a numpydoc Raises section."""
    assert not missing_raises(name), f"{name}: raises, but its docstring has no Raises section"


if __name__ == "__main__":
    sys.exit(1 if report(sys.argv[1] if len(sys.argv) > 1 else "worldmodel") else 0)
