"""Subpackages whose modules are imported when first used (PEP 562): the one home of the
``__getattr__``/``__dir__`` pair every part's ``__init__`` has.

``import worldmodel.vision`` imports no module of the part; ``worldmodel.vision.camera``
imports that one module on first access. So ``import worldmodel`` stays light (no numba,
no OpenCV) until a module that needs them is used.
"""
from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from types import ModuleType

__all__ = ["lazy_modules"]


def lazy_modules(package: str, names: Sequence[str]
                 ) -> tuple[Callable[[str], ModuleType], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of a package whose modules load on demand.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    names : sequence of str
        Its modules (the package's ``__all__``).

    Returns
    -------
    getattr : callable
        ``__getattr__(name)``: the module ``package.name`` (imported on first use); an
        ``AttributeError`` for any other name.
    dir : callable
        ``__dir__()``: the sorted module names.
    """
    known = tuple(names)

    def __getattr__(name: str) -> ModuleType:
        if name in known:
            return importlib.import_module(f"{package}.{name}")
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(known)

    return __getattr__, __dir__
