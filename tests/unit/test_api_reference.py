"""The API reference pages (book/api) document every module's members.

The extension lives in book/_ext (it is part of the book, not of the package), so it is loaded
here from its file; its page text (what ``{api-modules}`` expands to) is checked without
building the book.
"""
from __future__ import annotations

import importlib
import importlib.util
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXT = ROOT / "book" / "_ext" / "api_reference.py"
#: the targets of the book's API pages, as their ``{api-modules}`` directives name them
TARGETS = sorted(m for page in (ROOT / "book" / "api").glob("*.md")
                 for m in re.findall(r"^```\{api-modules\}\s+(\S+)", page.read_text("utf-8"),
                                     re.M))


@pytest.fixture(scope="module")
def ext():
    pytest.importorskip("sphinx")
    spec = importlib.util.spec_from_file_location("api_reference", EXT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def documented(lines: list[str]) -> dict[str, list[str]]:
    """Each ``automodule`` of the page text and its options."""
    out: dict[str, list[str]] = {}
    current = None
    for line in lines:
        if line.startswith(".. automodule:: "):
            current = line.split()[-1]
            out[current] = []
        elif current and line.startswith("   :"):
            out[current].append(line.strip())
        elif line.startswith("```"):
            current = None
    return out


def test_every_part_has_a_page():
    assert "worldmodel.plotting" in TARGETS and "worldmodel.core" in TARGETS, TARGETS


@pytest.mark.parametrize("target", TARGETS)
def test_the_page_documents_the_members_of_every_module(ext, target):
    """Every module of the page with an ``__all__`` gets ``:members:`` (autodoc then documents
    the names of its ``__all__``); only a package's own block may be ``:no-members:``, and then
    its public modules each have a block of their own."""
    blocks = documented(ext.api_page_lines(target))
    assert target in blocks
    modules = ext.public_modules(target)
    assert set(blocks) == set(modules)
    for name, options in blocks.items():
        module = importlib.import_module(name)
        if ":no-members:" in options:
            assert hasattr(module, "__path__") and len(modules) > 1, \
                f"{name}: a plain module documented without its members"
        elif getattr(module, "__all__", None):
            assert ":members:" in options, f"{name}: {options}"


def test_the_plotting_page_lists_its_members(ext):
    # the plain module worldmodel.plotting: no submodules, its members on its own page
    import worldmodel.plotting as plotting
    assert len(plotting.__all__) > 10
    assert documented(ext.api_page_lines("worldmodel.plotting")) == {
        "worldmodel.plotting": [":members:", ":undoc-members:", ":member-order: bysource"]}
