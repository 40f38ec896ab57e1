"""tools/lab_notebooks.py: the working copy `make lab` opens -- the thesis' numbers written in,
links between chapters, folded solutions, and a sync that never discards a student's edit.
These read the sources (no build, no kernel); tests/lab checks the copy in JupyterLab."""

from __future__ import annotations

import json
import pathlib
import re
import shutil
import sys

import nbformat
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import lab_notebooks as ln  # noqa: E402
import thesis_numbers as tn  # noqa: E402


@pytest.fixture(scope="module")
def book():
    return ln.index_book(ROOT)


@pytest.fixture(scope="module")
def copies(book):
    return {page: ln.lab_notebook(ROOT, page, book) for page in book.pages}


def _markdown(nb) -> str:
    return "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")


def test_every_page_of_the_toc_has_a_notebook(book, copies):
    assert len(book.pages) >= 28 and set(copies) == set(book.pages)
    for page, nb in copies.items():
        nbformat.validate(nb)
        assert nb.metadata["kernelspec"]["name"] == "python3", page


def test_labelled_equations_carry_the_thesis_numbers(book, copies):
    """Every ledger equation of a chapter is a {math} directive whose enumerator is the
    number the site shows, (2.28) for eq-2-28; unlabelled displays are unnumbered."""
    seen = 0
    for page, nb in copies.items():
        md = _markdown(nb)
        assert not re.search(r"^\$\$", md, re.M), f"{page}: a $$ display left unconverted"
        for m in re.finditer(r":label: (eq-[^\s]+)\n:enumerator: ([^\n]+)\n", md):
            label, number = m.groups()
            source = (ROOT / f"{page}.md").read_text(encoding="utf-8")
            display = re.search(r"^\$\$((?:(?!\$\$).)*)\$\$ \(" + re.escape(label) + r"\)",
                                source, re.S | re.M)
            tag = tn.TAG.search(display.group(1)) if display else None
            expected = tag.group(1) if tag else ".".join(
                tn.thesis_number("equation-" + label) or ())
            assert number == expected, f"{page}: {label} numbered {number}, not {expected}"
            seen += 1
        for block in re.findall(r":::\{math\}\n((?::[a-z]+:.*\n)+)", md):
            assert ":enumerator:" in block or ":enumerated: false" in block, (page, block)
    assert seen >= 160


def test_proofs_figures_and_exercises_carry_their_numbers(book, copies):
    nb = copies["book/ch3_constraints"]
    md = _markdown(nb)
    assert ":label: thm-3-3-1\n:enumerator: 3.3.1" in md
    assert ":name: fig-3-2\n:enumerator: 3.2" in md
    assert ":label: alg-2\n:enumerator: 2" in md
    ex = _markdown(copies["exercises/ex_2_1_geometry"])
    assert ":label: ex-horizon-row\n:enumerator: 2.1.1" in ex
    # the book's own figures: section and letter (Figure 4.3a), as on the site
    own = [t.number for t in book.targets.values()
           if t.kind == "figure" and t.page == "book/ch4_3_experiments"
           and t.number[-1].isalpha()]
    assert own and own == sorted(own) and own[0] == "4.3a"
    assert ":kind: table" in _markdown(copies["book/appendix_b"])


def test_references_to_other_pages_become_links_with_their_numbers(copies):
    ex = _markdown(copies["exercises/ex_2_1_geometry"])
    assert "[(2.2)](../book/ch2_1_geometry.ipynb#eq-2-2)" in ex
    ch3 = _markdown(copies["book/ch3_constraints"])
    assert "[Exercise 3.1.1](../exercises/ex_3_constraints.ipynb#ex-net-segment)" in ch3
    # a reference within the page stays a role (jupyterlab-myst resolves it)
    assert "{eq}`eq-3-12`" in ch3
    # citations as author and year, linked to the bibliography
    assert "[[Göhring et al., 2008, Göhring et al., 2009]](bibliography.ipynb)" in ch3
    for page, nb in copies.items():
        for target in re.findall(r"\]\(([^)#]+\.ipynb)", _markdown(nb)):
            linked = (pathlib.PurePosixPath(page).parent / target).as_posix()
            linked = pathlib.PurePosixPath(*[p for p in linked.split("/")])
            assert (str(linked).replace("../", "").replace(".ipynb", "") in copies
                    or re.sub(r"^[^/]+/\.\./", "", str(linked)).replace(".ipynb", "")
                    in copies), f"{page}: a link to {target}, which the copy lacks"


def test_solutions_are_folded_under_a_collapsed_heading(copies):
    for page in ("exercises/ex_2_1_geometry", "exercises/ex_3_constraints"):
        nb = copies[page]
        md = _markdown(nb)
        assert "{solution-start}" not in md and "{solution-end}" not in md
        heads = [i for i, c in enumerate(nb.cells) if c.cell_type == "markdown"
                 and c.source.startswith("##### Solution to Exercise")]
        ends = [i for i, c in enumerate(nb.cells) if c.cell_type == "markdown"
                and c.source.startswith(ln.SOLUTION_END)]
        source = (ROOT / f"{page}.md").read_text(encoding="utf-8")
        assert len(heads) == len(ends) == source.count("{solution-start}")
        for h, e in zip(heads, ends):
            assert nb.cells[h].metadata.get("jp-MarkdownHeadingCollapsed") is True
            assert h < e and any(c.cell_type == "code" for c in nb.cells[h + 1:e]), (
                f"{page}: the solution at cell {h} holds no code")


def test_cells_the_site_folds_start_collapsed(copies):
    nb = copies["book/ch3_constraints"]
    for c in nb.cells:
        if c.cell_type == "code":
            hidden = c.metadata.get("jupyter", {}).get("source_hidden", False)
            assert hidden == bool({"hide-input", "remove-input"} & set(
                c.metadata.get("tags", []))), c.source[:60]


def test_code_cells_are_the_chapters_own(copies):
    import jupytext

    for page in ("book/ch3_constraints", "exercises/ex_3_constraints"):
        source = jupytext.read(ROOT / f"{page}.md")
        assert ([c.source for c in source.cells if c.cell_type == "code"]
                == [c.source for c in copies[page].cells if c.cell_type == "code"])


# --------------------------------------------------------------------------- syncing

def _fake_book(tmp_path: pathlib.Path) -> pathlib.Path:
    """A repository with two pages and the table of contents, for the sync tests."""
    root = tmp_path / "repo"
    (root / "book").mkdir(parents=True)
    shutil.copy(ROOT / "book" / "references.bib", root / "book" / "references.bib")
    (root / "_toc.yml").write_text(
        "format: jb-book\nroot: book/index\nparts:\n  - caption: X\n    chapters:\n"
        "      - file: book/ch9\n", encoding="utf-8")
    (root / "book" / "index.md").write_text("# Index\n", encoding="utf-8")
    _write_chapter(root, "x = 1")
    return root


def _write_chapter(root: pathlib.Path, code: str) -> None:
    (root / "book" / "ch9.md").write_text(
        "---\njupytext:\n  text_representation:\n    extension: .md\n    format_name: myst\n"
        "    format_version: 0.13\nkernelspec:\n  display_name: Python 3 (worldmodel)\n"
        "  language: python\n  name: python3\n---\n\n# 9 A chapter\n\n"
        f"```{{code-cell}} ipython3\n{code}\n```\n", encoding="utf-8")


def _cell_sources(path: pathlib.Path) -> list[str]:
    return [c.source for c in nbformat.read(path, 4).cells if c.cell_type == "code"]


def test_sync_updates_untouched_copies_and_keeps_edited_ones(tmp_path):
    root = _fake_book(tmp_path)
    out = tmp_path / "notebooks"
    report = ln.sync(root, out, quiet=True)
    target = out / "book" / "ch9.ipynb"
    assert "book/ch9" in report["written"] and _cell_sources(target) == ["x = 1"]
    assert ln.sync(root, out, quiet=True)["current"] == ["book/index", "book/ch9"]

    # a run saved by autosave (outputs) is no edit: the book's change reaches the copy
    nb = nbformat.read(target, 4)
    nb.cells[-1].outputs = [nbformat.v4.new_output("stream", text="1\n")]
    nb.metadata["language_info"] = {"name": "python"}
    nbformat.write(nb, target)
    _write_chapter(root, "x = 2")
    assert "book/ch9" in ln.sync(root, out, quiet=True)["written"]
    assert _cell_sources(target) == ["x = 2"]

    # an edited cell is the student's: kept, even when the book changes again
    nb = nbformat.read(target, 4)
    nb.cells[-1].source = "x = 2  # mine"
    nbformat.write(nb, target)
    _write_chapter(root, "x = 3")
    report = ln.sync(root, out, quiet=True)
    assert report["kept"] == ["book/ch9"] and _cell_sources(target) == ["x = 2  # mine"]

    # reset: the old copy to notebooks.bak, a fresh one from the book
    ln.reset(root, out)
    assert _cell_sources(target) == ["x = 3"]
    assert _cell_sources(tmp_path / "notebooks.bak" / "book" / "ch9.ipynb") == [
        "x = 2  # mine"]
    manifest = json.loads((out / ln.MANIFEST).read_text())
    assert set(manifest) == {"book/index", "book/ch9"}


def test_sync_never_overwrites_a_file_it_did_not_write(tmp_path):
    root = _fake_book(tmp_path)
    out = tmp_path / "notebooks"
    (out / "book").mkdir(parents=True)
    mine = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("mine = True")])
    nbformat.write(mine, out / "book" / "ch9.ipynb")
    report = ln.sync(root, out, quiet=True)
    assert "book/ch9" in report["kept"]
    assert _cell_sources(out / "book" / "ch9.ipynb") == ["mine = True"]


def test_math_macros_are_written_out_for_katex():
    """The book's macros (_config.yml, issue 23) reach the Lab copy expanded: KaTeX in
    jupyterlab-myst does not know \\Amb or \\IK."""
    macros = ln.math_macros(ROOT)
    assert macros["Amb"] == r"\operatorname{Amb}" and macros["IK"] == r"\operatorname{IK}"
    assert ln.expand_macros(r"$\Amb(P) \le \IK + \Ambig$", macros) == (
        r"$\operatorname{Amb}(P) \le \operatorname{IK} + \Ambig$")
    nb = ln.lab_notebook(ROOT, "book/ch3_constraints", ln.index_book(ROOT))
    md = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    assert not re.search(r"\\(?:Amb|IK|atantwo)(?![A-Za-z])", md)
