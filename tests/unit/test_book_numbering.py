"""The book's numbering extension maps ledger labels to the thesis' numbers.

The extension lives in book/_ext (it is part of the book, not of the package), so it is loaded
here from its file. The site test checks the rendered numbers (2.1)-(2.14) in the browser.
"""

import importlib.util
import pathlib

import pytest

EXT = pathlib.Path(__file__).resolve().parents[2] / "book" / "_ext" / "thesis_numbers.py"


@pytest.fixture(scope="module")
def ext():
    spec = importlib.util.spec_from_file_location("thesis_numbers", EXT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("node_id, number", [
    ("equation-eq-2-28", ("2", "28")),        # eq-2-28: as Sphinx writes the id of (2.28)
    ("equation-eq-2-1", ("2", "1")),          # eq-2-1
    ("equation-eq-a-6", ("A", "6")),          # eq-A-6: ids are lower-cased, the letter is not
    ("equation-eq-2-7-printed", ("2", "7")),  # eq-2-7 as printed on the errata page
    ("equation-eq-a-6-corrected", ("A", "6")),
    ("fig-2-3", ("2", "3")),                  # fig-2-3
    ("tab-b-1", ("B", "1")),                  # tab-B-1
    # sphinx-proof labels (invented numbers: chapter 3's items are tested where they are built)
    ("def-9-1-1", ("9", "1", "1")),
    ("proof-thm-9-3-1", ("9", "3", "1")),
    ("alg-9", ("9",)),
])
def test_ledger_labels_give_thesis_numbers(ext, node_id, number):
    """Ledger-style labels (eq-2-28, eq-A-6, fig-2-3, tab-B-1, definitions, algorithms) -> numbers."""
    assert ext.thesis_number(node_id) == number


@pytest.mark.parametrize("node_id", ["equation-foo", "figure-1", "ex-2-1-horizon", "id1", "eq-2"])
def test_other_ids_keep_sphinx_numbers(ext, node_id):
    """Ids that are not ledger labels (eq-2-1 style) are left alone."""
    assert ext.thesis_number(node_id) is None


@pytest.mark.parametrize("docname, section", [
    ("exercises/ex_2_1_geometry", ("2", "1")),
    ("exercises/ex_3_constraints", ("3",)),
    ("exercises/ex_4_3_experiments", ("4", "3")),
    ("exercises/ex_a_foundations", ("A",)),
    ("book/ch2_1_geometry", None),
    ("exercises/notes", None),
])
def test_exercise_pages_number_by_their_section(ext, docname, section):
    """Exercises are numbered by the section their page practises: Exercise 2.1.3, A.2."""
    assert ext.exercise_section(docname) == section


def test_exercises_are_numbered_by_section_and_place(ext):
    """One scheme for every exercise: thesis section, then place in it (issue 23). A page for
    one section counts through; a page for a chapter counts within each "## 3.2 ..." heading."""
    assert ext.exercise_numbers(("2", "1"), [None, "whatever", None]) == [
        ("2", "1", "1"), ("2", "1", "2"), ("2", "1", "3")]
    headings = ["3.1 Formal definition", "3.1 Formal definition", "3.2 Optimality criteria",
                "3.4 Interval constraints", "3.4 Interval constraints"]
    assert ext.exercise_numbers(("3",), headings) == [
        ("3", "1", "1"), ("3", "1", "2"), ("3", "2", "1"), ("3", "4", "1"), ("3", "4", "2")]
    assert ext.exercise_numbers(("A",), ["A.2 Odometry", "A.3 The arc tangent"]) == [
        ("A", "2", "1"), ("A", "3", "1")]
    # a heading of another chapter does not renumber the page's exercises
    assert ext.exercise_numbers(("3",), ["2.1 Something", None]) == [("3", "1"), ("3", "2")]
