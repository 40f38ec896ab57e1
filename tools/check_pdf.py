"""Check the PDF edition: thesis numbers, figure captions, references, page count.

    python tools/check_pdf.py [_build/latex]

Reads ``worldmodel.pdf`` with poppler's ``pdftotext`` and ``pdfinfo`` and LaTeX's
``worldmodel.log`` in the given directory, and checks against the book's sources (the pages of
_toc.yml):

* every numbered equation the book holds appears with its thesis number, "(2.28)", "(A.6)";
* every thesis figure the book holds has its caption, "Figure 2.9:" (and every thesis table
  "Table B.1:"), and the PDF holds at least as many raster images (the executed figures) as
  figure captions (poppler's ``pdfimages``);
* every definition, theorem, corollary and algorithm the book holds appears with its thesis
  number, "Definition 3.1.1", "Algorithm 5";
* every exercise appears with its number ("Exercise 2.1.3"), and the errata page and the
  bibliography (every entry of references.bib, by its author-year label) are there;
* the text has no "??" (LaTeX's mark of an unresolved reference), and LaTeX's log reports no
  undefined reference or citation, no multiply-defined label, no missing character and no
  pending rerun;
* LaTeX's overfull boxes wider than ``OVERFULL_PT`` (20 pt) -- outputs, tables or equations
  into the margin -- are counted and listed; with ``--strict`` they fail the check (see
  ``OVERFULL_KNOWN``);
* the page count lies in PAGES (a sanity bound: far fewer pages mean missing chapters or
  outputs, far more runaway outputs).

With ../shared/thesis-map.yml beside the repository it also lists the ledger's figures the
book does not hold (yet). Prints a summary; exits 1 if a check fails.
"""

from __future__ import annotations

import argparse
import collections
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: 204 pages with the exercises' solutions, 178 without (SOLUTIONS=0), December 2026
PAGES = (170, 320)
PROOF_TITLES = {"def": "Definition", "thm": "Theorem", "cor": "Corollary", "lem": "Lemma",
                "alg": "Algorithm"}
LOG_PROBLEMS = [
    (re.compile(r"LaTeX Warning: Reference `[^']*' on page \d+ undefined"), "undefined reference"),
    (re.compile(r"LaTeX Warning: Citation `[^']*' on page \d+ undefined"), "undefined citation"),
    (re.compile(r"LaTeX Warning: There were undefined references"), "undefined references"),
    (re.compile(r"Hyper reference `[^']*' on page \d+ undefined"), "undefined hyper reference"),
    (re.compile(r"LaTeX Warning: Label `[^']*' multiply defined"), "multiply-defined label"),
    (re.compile(r"Missing character: There is no .*"), "missing character"),
    (re.compile(r"Rerun to get (?:cross-references|outlines) right"), "rerun pending"),
]


#: an overfull box wider than this runs visibly into the margin (a long output line, a wide
#: table or equation): the PDF check fails on it (issue 23)
OVERFULL_PT = 20.0
OVERFULL = re.compile(r"^Overfull \\hbox \((\d+(?:\.\d+)?)pt too wide\)([^\n]*)", re.M)


#: set to True while the PDF is known to have overfull boxes wider than OVERFULL_PT: they are
#: then reported and fail the check only with --strict. The book has none (issue 23: 130 when
#: the API reference was printed, 85 without it, 0 after the fixes), so they fail it.
OVERFULL_KNOWN = False


def overfull_boxes(log_text: str, limit: float = OVERFULL_PT) -> list[str]:
    """LaTeX's overfull horizontal boxes wider than ``limit`` pt: "25.3pt: in paragraph at
    lines 4101--4104"."""
    return [f"{float(w):.1f}pt:{where}" for w, where in OVERFULL.findall(log_text)
            if float(w) > limit]


def toc_pages() -> list[pathlib.Path]:
    toc = (ROOT / "_toc.yml").read_text(encoding="utf-8")
    names = re.findall(r"^\s*(?:-\s*)?(?:file|root):\s*(\S+)", toc, flags=re.M)
    return [ROOT / f"{n}.md" for n in names if (ROOT / f"{n}.md").exists()]


def held_items(pages: list[pathlib.Path]) -> dict[str, list[str]]:
    """What the sources hold, as the strings the PDF must show."""
    items: dict[str, list[str]] = collections.defaultdict(list)
    for page in pages:
        src = page.read_text(encoding="utf-8")
        for c, n in re.findall(r"^\$\$\s*\((?:eq)-([0-9A-Z]+)-([0-9]+)(?:-+[a-z][a-z0-9-]*)?\)",
                               src, flags=re.M):
            items["equation"].append(f"({c}.{n})")
        for kind, c, n in re.findall(r"^:name:\s*(fig|tab)-([0-9A-Z]+)-([0-9]+)\s*$", src,
                                     flags=re.M):
            items["figure" if kind == "fig" else "table"].append(
                f"{'Figure' if kind == 'fig' else 'Table'} {c}.{n}:")
        for kind, nums in re.findall(r"^:label:\s*(def|thm|cor|lem|alg)-([0-9-]+)\s*$", src,
                                     flags=re.M):
            items["proof"].append(f"{PROOF_TITLES[kind]} {nums.replace('-', '.')}")
        figures = re.findall(r"^(?:```|:::)\{(?:glue:)?figure\}[^\n]*\n(?::[^\n]*\n)*?"
                             r":name:\s*(\S+)", src, flags=re.M)
        items["figures with an image"] += [n for n in figures if not n.startswith("tab-")]
        m = re.match(r"ex_([0-9]+|[a-z])(?:_([0-9]+))?(?:_|$)", page.stem)
        if page.parent.name == "exercises" and m:
            # numbered as the site numbers them (book/_ext/thesis_numbers.exercise_numbers):
            # by the page's section, or on a chapter's page by the "## 3.2 ..." heading above
            section = tuple(p.upper() for p in m.groups() if p)
            headings, heading = [], None
            for line in src.split("\n"):
                if line.startswith("## "):
                    heading = line[3:].strip()
                elif line.startswith("```{exercise}"):
                    headings.append(heading)
            items["exercise"] += [f"Exercise {'.'.join(n)}"
                                  for n in _thesis_numbers().exercise_numbers(section, headings)]
    out = {k: sorted(set(v)) for k, v in items.items()}
    out["figures with an image"] = len(out.get("figures with an image", []))
    return out


def _thesis_numbers():
    """book/_ext/thesis_numbers.py, the rules the site numbers by (needs Sphinx: run with the
    book's Python)."""
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    import thesis_numbers

    return thesis_numbers


def bib_labels() -> list[str]:
    """The author-year labels of references.bib's entries, by the book's own label style
    (book/_ext/bibstyle.py, which needs pybtex: run with the book's Python)."""
    from pybtex.database import parse_file

    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    import bibstyle

    entries = list(parse_file(str(ROOT / "book" / "references.bib")).entries.values())
    return list(bibstyle.AuthorYearLabels().format_labels(entries))


def ledger_figures() -> list[str]:
    ledger = ROOT.parent / "shared" / "thesis-map.yml"
    if not ledger.exists():
        return []
    return sorted(set(re.findall(r"\bid:\s*fig-([0-9A-Z]+-[0-9]+)", ledger.read_text())))


def run(*cmd: str) -> str:
    try:
        return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    except FileNotFoundError:
        sys.exit(f"check_pdf.py: {cmd[0]} not found -- install poppler-utils (README.md)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("latex_dir", nargs="?", default=str(ROOT / "_build" / "latex"))
    ap.add_argument("--strict", action="store_true",
                    help="fail on overfull boxes wider than OVERFULL_PT as well")
    args = ap.parse_args(argv)
    out = pathlib.Path(args.latex_dir)
    pdf, log = out / "worldmodel.pdf", out / "worldmodel.log"
    for f in (pdf, log):
        if not f.exists():
            print(f"check_pdf.py: {f} is missing -- run `make pdf`", file=sys.stderr)
            return 1

    raw = run("pdftotext", "-layout", str(pdf), "-")
    # one line of words: no layout columns, no hyphenation at line ends
    text = re.sub(r"-\n\s*", "", raw)
    text = re.sub(r"\s+", " ", text)
    pages = int(re.search(r"^Pages:\s+(\d+)", run("pdfinfo", str(pdf)), flags=re.M).group(1))

    failures: list[str] = []
    report: list[str] = []
    held = held_items(toc_pages())
    for kind in ("equation", "figure", "table", "proof", "exercise"):
        want = held.get(kind, [])
        missing = [w for w in want if w not in text]
        report.append(f"{kind + 's':10s} {len(want) - len(missing):3d}/{len(want):3d} present")
        if missing:
            failures.append(f"{len(missing)} {kind}s missing: {', '.join(missing[:15])}")
    for must in ("Errata", "Bibliography"):
        if must not in text:
            failures.append(f"no '{must}' in the PDF")
    labels = bib_labels()
    missing = [lab for lab in labels if lab not in text]
    report.append(f"{'bib entries':10s} {len(labels) - len(missing):3d}/{len(labels):3d} present")
    if missing:
        failures.append(f"bibliography entries missing: {', '.join(missing)}")
    if "??" in text:
        i = text.index("??")
        failures.append(f"'??' in the text (an unresolved reference): …{text[max(0, i - 60):i + 20]}…")
    log_text = log.read_text(encoding="utf-8", errors="replace")
    for rx, what in LOG_PROBLEMS:
        hits = rx.findall(log_text)
        if hits:
            failures.append(f"LaTeX log: {len(hits)} × {what}, e.g. {hits[0]!r}")
    wide = overfull_boxes(log_text)
    report.append(f"{'overfull':10s} {len(wide)} boxes wider than {OVERFULL_PT:.0f} pt"
                  + (f", e.g. {'; '.join(wide[:4])}" if wide else ""))
    if wide and (args.strict or not OVERFULL_KNOWN):
        failures.append(f"{len(wide)} overfull boxes wider than {OVERFULL_PT:.0f} pt (into the "
                        f"margin): {'; '.join(wide[:8])}")
    # every figure over an executed image: at least as many raster images (not counting their
    # alpha masks) as the sources have figures (glued tables, tab-*, have none)
    images = [line.split() for line in run("pdfimages", "-list", str(pdf)).splitlines()[2:]]
    n_images = sum(1 for cols in images if len(cols) > 2 and cols[2] == "image")
    n_figures = held.get("figures with an image", 0)
    report.append(f"{'images':10s} {n_images} for {n_figures} figures")
    if n_images < n_figures:
        failures.append(f"{n_images} images for {n_figures} figures: figures without their "
                        "executed image")
    report.append(f"{'pages':10s} {pages} (expected {PAGES[0]}-{PAGES[1]})")
    if not PAGES[0] <= pages <= PAGES[1]:
        failures.append(f"{pages} pages, outside {PAGES}")
    figs = ledger_figures()
    if figs:
        held_figs = {f.split()[1].rstrip(":").replace(".", "-") for f in held.get("figure", [])}
        absent = [f for f in figs if f not in held_figs]
        report.append(f"ledger figures not in the book (not checked): "
                      f"{', '.join('fig-' + f for f in absent) or 'none'}")

    print(f"check_pdf.py: {pdf.relative_to(ROOT) if pdf.is_relative_to(ROOT) else pdf}")
    for line in report:
        print("  " + line)
    if failures:
        print("FAILED:")
        for f in failures:
            print("  " + f)
        return 1
    print("  no '??', no undefined or multiply-defined references, no missing characters")
    print("PDF check passed")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
