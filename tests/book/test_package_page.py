"""The package page (book/package.md): its module table ("Which module holds which part of the
thesis") names only what exists -- every name of a row is public in one of the modules that row
names --, and its thesis index counts the tests that name each item as the project's ledger
check does, in tables that fit the page's column."""
from __future__ import annotations

import importlib
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]


def table_rows() -> list[tuple[list[str], list[str]]]:
    """The rows of the module table as (the row's modules, its names): a row's second cell lists
    its modules (without the package's name), a colon, then its names."""
    text = (ROOT / "book" / "package.md").read_text(encoding="utf-8")
    start = text.index("| thesis | modules of `worldmodel`: a few of their names |")
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        modules, names = re.split(r"(?<=`):\s", line.split("|")[2], maxsplit=1)
        rows.append(([f"worldmodel.{m}" for m in re.findall(r"`([\w.]+)`", modules)],
                     [n.split(".")[0] for n in re.findall(r"`([\w.]+)`", names)]))
    return rows


def test_the_table_has_rows():
    rows = table_rows()
    assert len(rows) > 20 and all(mods and names for mods, names in rows)


def test_every_name_of_the_table_exists_in_its_row_modules():
    missing = []
    for mods, names in table_rows():
        loaded = [importlib.import_module(m) for m in mods]
        for n in names:
            if not any(n in getattr(m, "__all__", ()) for m in loaded):
                missing.append(f"{n} (row of {', '.join(mods)})")
    assert not missing, missing


# ------------------------------------------------------------------------ the thesis index
# The index (book/package.md, "Thesis index") counts the tests that name each thesis item.
# It must find them as the project's ledger check, ../shared/tools/thesis-coverage, does: an
# item is named in the tests when its label occurs as a whole word (regex \bLABEL\b) anywhere
# in the *.py files under tests/ (none below a _build folder). The labels these tests make up
# are built at run time or use a chapter the thesis does not have (9), so that this file names
# no real item itself.

import subprocess  # noqa: E402
import sys  # noqa: E402
import textwrap  # noqa: E402

import pytest  # noqa: E402

from worldmodel.book import package_map  # noqa: E402

LEDGER_TOOL = ROOT.parent / "shared" / "tools" / "thesis-coverage"
LEDGER = ROOT.parent / "shared" / "thesis-map.yml"
TESTABLE = ("formula", "statement", "algorithm")     # the kinds the ledger check counts


def named_by_the_ledger_rule(root: pathlib.Path, labels) -> set[str]:
    """The ledger check's rule, written out again: every *.py file under tests/ (outside
    _build) read as one text, each label searched as a whole word."""
    text = "\n".join(p.read_text(encoding="utf-8", errors="replace")
                     for p in sorted((root / "tests").rglob("*"))
                     if p.suffix == ".py" and "_build" not in p.parts and p.is_file())
    return {i for i in labels if re.search(rf"\b{re.escape(i)}\b", text)}


@pytest.fixture(scope="module")
def index():
    pages = package_map.chapter_labels(ROOT)
    return pages, package_map.naming_tests(ROOT, pages)


def test_the_index_finds_the_tests_the_ledger_check_finds(index):
    pages, tested = index
    expected = named_by_the_ledger_rule(ROOT, pages)
    assert len(expected) > 150, len(expected)
    assert set(tested) == expected, (sorted(expected - set(tested)),
                                     sorted(set(tested) - expected))
    assert all(len(tested[i]) >= 1 for i in expected)


def ledger_items() -> dict[str, str]:
    """Ledger id -> how the book reproduces it (the ledger check's own reading of the file)."""
    out = {}
    for line in LEDGER.read_text(encoding="utf-8").splitlines():
        m = re.match(r"^\s*-\s*\{id:\s*([A-Za-z0-9-]+),.*how:\s*([a-z]+)", line)
        if m:
            out[m[1]] = m[2]
    return out


@pytest.mark.skipif(not LEDGER.is_file(), reason="the thesis ledger is not beside the project")
def test_every_testable_ledger_item_the_check_finds_has_a_test_in_the_index(index):
    pages, tested = index
    testable = {i for i, how in ledger_items().items() if how in TESTABLE}
    assert testable <= set(pages), sorted(testable - set(pages))
    found = named_by_the_ledger_rule(ROOT, testable)
    assert {i for i in testable if tested.get(i)} == found
    assert all(len(tested[i]) >= 1 for i in found)


@pytest.mark.skipif(not LEDGER_TOOL.is_file(), reason="the ledger check is not beside the project")
def test_the_index_counts_what_the_ledger_check_reports(index):
    pages, tested = index
    out = subprocess.run([sys.executable, str(LEDGER_TOOL), str(ROOT)], capture_output=True,
                         text=True, check=True).stdout
    named, testable = map(int, re.search(r"^total .*named in tests\s+(\d+)/(\d+)", out,
                                         re.M).groups())
    items = {i for i, how in ledger_items().items() if how in TESTABLE}
    assert len(items) == testable
    assert sum(bool(tested.get(i)) for i in items) == named


def write(path: pathlib.Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text), encoding="utf-8")


def test_naming_tests_credits_markers_ids_data_and_files(tmp_path):
    a, b, c, d, e, f, g = (f"eq-9-{n}" for n in (28, 29, 30, 31, 32, 33, 2))
    write(tmp_path / "tests" / "unit" / "test_x.py", f'''
        """Module docstring naming {d}."""
        import pytest

        TABLE = [("{c}", 1)]

        def helper():
            return "{e}"

        @pytest.mark.thesis("{a}")
        def test_marked():
            pass

        @pytest.mark.parametrize("v", [pytest.param(1, id="{b}")])
        def test_ids(v):
            pass

        @pytest.mark.parametrize("label, n", TABLE)
        def test_table(label, n):
            assert helper()

        def test_plain():
            """{a}8 is another label; so is x{a}."""

        class TestGroup:
            pytestmark = pytest.mark.thesis("{f}")

            def test_one(self):
                pass
        ''')
    write(tmp_path / "tests" / "conftest.py", f'# {g}\n')
    write(tmp_path / "tests" / "_build" / "test_old.py", f'def test_old():\n    "{g}"\n')
    labels = [a, b, c, d, e, f, g, "eq-9-99"]
    tested = package_map.naming_tests(tmp_path, labels)
    assert tested == {
        a: {"unit/test_x.py::test_marked"},
        b: {"unit/test_x.py::test_ids"},
        c: {"unit/test_x.py::test_table"},              # the data table the test reads
        e: {"unit/test_x.py::test_table"},              # through the helper it calls
        d: {"unit/test_x.py"},                          # only the module docstring: the file
        f: {"unit/test_x.py::TestGroup::test_one"},
        g: {"conftest.py"},                             # _build/ is left out
    }
    assert tested.keys() == named_by_the_ledger_rule(tmp_path, labels)


def test_names_item_is_a_whole_word_match():
    label = "eq-9-2"
    assert package_map.names_item(f"see {label}: the horizon", label)
    assert package_map.names_item(f"({label})", label)
    assert not package_map.names_item(f"{label}8", label)
    assert not package_map.names_item(f"x{label}", label)
    assert not package_map.names_item(label.replace("-", "_"), label)


def test_item_chapter():
    # labels of chapters without ledger items, so that this file names no real item
    assert package_map.item_chapter("eq-5-28", "book/ch5_further_work") == "5"
    assert package_map.item_chapter("fig-B-9", "book/appendix_b") == "B"
    assert package_map.item_chapter("def-1-4-1", "book/ch1_introduction") == "1"
    assert package_map.item_chapter("alg-9", "book/ch4_2_algorithms") == "4"
    assert package_map.item_chapter("alg-9", "book/appendix_a") == "A"
    assert package_map.item_chapter("alg-9", "book/glossary") == ""


@pytest.fixture(scope="module")
def index_markdown(index):
    pages, tested = index
    return pages, tested, package_map.index_markdown(pages, package_map.citing_callables(),
                                                     tested)


def test_the_index_has_one_row_per_item_with_its_count(index_markdown):
    pages, tested, md = index_markdown
    rows = re.findall(r"^\| \{[a-z:]+\}`([^`]+)` \| \{doc\}`/([^`]+)` \| (\d+) \| (\d+) \|$",
                      md, re.M)
    assert sorted(r[0] for r in rows) == sorted(pages)
    for item, page, _, n in rows:
        assert page == pages[item] and int(n) == len(tested.get(item, ()))
    # each table has the four short columns, and each chapter a dropdown with the names
    assert md.count("| item | where in the book | functions | tests |") == md.count(
        ":::{dropdown}") >= 4


def test_the_index_fits_the_column(index_markdown):
    # a code literal does not wrap: at most 64 characters (about 540 px at 1280 px, where the
    # column is about 700 px wide); longer names (the tests') are plain text, which breaks
    *_, md = index_markdown
    long = [c for c in re.findall(r"`([^`]+)`", md) if len(c) > 64]
    assert not long, long[:5]
    assert all(line.count("|") in (0, 5) for line in md.splitlines())


DOUBLED = re.compile(r"\b(?:figures?|equations?|theorems?)\s+\{(?:numref|eq|prf:ref)\}",
                     re.IGNORECASE)


def test_no_doubled_item_names(index_markdown):
    # {numref} writes "Figure 2.1" itself, {eq} "(2.1)" and {prf:ref} "Theorem 3.3.1"
    *_, md = index_markdown
    page = (ROOT / "book" / "package.md").read_text(encoding="utf-8")
    assert not DOUBLED.findall(page) and not DOUBLED.findall(md)
