"""tools/check_pdf.py's rules, on made-up LaTeX logs and sources (the PDF itself is checked by
`make pdf`)."""

from __future__ import annotations

import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
import check_pdf  # noqa: E402


def test_overfull_boxes_over_the_limit_are_found():
    """An output line or table running 25 pt into the margin fails; 3 pt does not (issue 23)."""
    log = ("Overfull \\hbox (25.3pt too wide) in paragraph at lines 10--12\n"
           "[]\\T1/FreeSerif/m/n/10 x\n"
           "Overfull \\hbox (3.1pt too wide) detected at line 40\n"
           "Overfull \\vbox (80.0pt too high) has occurred while \\output is active\n")
    assert check_pdf.overfull_boxes(log) == ["25.3pt: in paragraph at lines 10--12"]
    assert check_pdf.overfull_boxes(log, limit=3.0) == [
        "25.3pt: in paragraph at lines 10--12", "3.1pt: detected at line 40"]


def test_exercise_numbers_follow_the_site():
    """The PDF check expects the exercise numbers the site gives (3.2.1 under "## 3.2 ...")."""
    held = check_pdf.held_items([ROOT / "exercises" / "ex_3_constraints.md",
                                 ROOT / "exercises" / "ex_2_1_geometry.md"])
    ex = held["exercise"]
    assert "Exercise 3.1.1" in ex and "Exercise 3.2.1" in ex and "Exercise 2.1.1" in ex
    assert not any(e.count(".") < 2 for e in ex), ex
