"""The built pages read as a course text: numbered items are unique and linked, outputs print
numbers, and no displayed equation is cut off.

Static checks on the HTML of every chapter (no browser):

* **figure numbers** -- every figure caption number appears once on the whole site; a thesis
  number ("Figure 4.8") only on the figure labelled with it (``fig-4-8``), the book's own
  figures carry the book's scheme (section and a letter, "Figure 4.3a");
* **links** -- every mention in the prose of a thesis figure, equation, table, definition,
  theorem, corollary or algorithm that the book holds is a link (not counted: headings and
  the titles of admonition boxes, code, math, captions' own numbers, the equation numbers
  themselves);
* **outputs** -- no cell output prints a numpy repr such as ``np.float64(6.14)``, nor a
  floating-point round-off tail such as ``20.000000000000004``, ``5.9999999999999964``,
  ``0.04999999999999982`` or ``7.105427357601002e-15`` (0 up to round-off, printed with
  all its digits; a rounded ``9.1e-13`` stating an error is fine): outputs round
  to the digits that mean something. A page may show such digits on purpose (the Newton
  iteration's table in appendix A shows round-off); it says so in ``ROUNDOFF_ON_PURPOSE``.

In the browser (Chromium, 1280 px): no displayed equation is wider than its box
(test_no_clipped_equation); on narrower screens they scroll (book/_web/static/worldmodel.css).
"""

from __future__ import annotations

import pathlib
import re
from collections import Counter, defaultdict

import pytest
from bs4 import BeautifulSoup, NavigableString

ROOT = pathlib.Path(__file__).resolve().parents[2]
SITE = ROOT / "_build" / "html"


def _pages() -> list[pathlib.Path]:
    if not SITE.is_dir():
        return []
    return sorted(p for p in (SITE / "book").rglob("*.html") if "_static" not in p.parts)


PAGES = _pages()
_SOUPS: dict[pathlib.Path, BeautifulSoup] = {}


def soup(path: pathlib.Path) -> BeautifulSoup:
    if path not in _SOUPS:
        _SOUPS[path] = BeautifulSoup(path.read_text(encoding="utf-8"), "html.parser")
    return _SOUPS[path]


def article(path: pathlib.Path):
    s = soup(path)
    return s.find("article") or s.find("main") or s


def _need_build():
    if not PAGES:
        pytest.fail("_build/html is missing: run `make book` first", pytrace=False)


# ----------------------------------------------------------------------- the items the book holds


def held_items() -> dict[str, str]:
    """Ledger-style ids held by the site (``eq-2-28``, ``fig-4-8``, ``alg-5``, ...) -> page."""
    out: dict[str, str] = {}
    for p in PAGES:
        for tag in soup(p).find_all(id=True):
            i = tag["id"].removeprefix("equation-")
            if re.fullmatch(r"(?:eq|fig|tab)-(?:[1-4]|[a-b])-\d+|(?:def|thm|cor)-\d-\d-\d|alg-\d", i):
                out.setdefault(i.replace("-a-", "-A-").replace("-b-", "-B-"), p.name)
    return out


# ----------------------------------------------------------------------- figure numbers


def test_figure_numbers_are_unique_and_thesis_numbers_only_on_thesis_figures():
    """Each caption number once on the site; "Figure C.N" only for the figure labelled fig-C-N;
    the book's own figures numbered by section and letter."""
    _need_build()
    seen: Counter[str] = Counter()
    wrong = []
    for p in PAGES:
        for fig in article(p).find_all("figure"):
            num = fig.find(class_="caption-number")
            if num is None:
                continue
            text = num.get_text(" ", strip=True)
            seen[text] += 1
            m = re.fullmatch(r"Figure ([1-4AB])\.(\d+)", text)
            ids = [fig.get("id", "")] + [t.get("id", "") for t in fig.find_all(id=True)]
            if m:
                want = f"fig-{m.group(1).lower()}-{m.group(2)}"
                if want not in ids:
                    wrong.append(f"{p.name}: '{text}' on a figure labelled {ids}")
            elif not re.fullmatch(r"Figure ([1-5]|[1-5]\.[1-5]|[A-B]|E|P|X)[a-z]", text):
                wrong.append(f"{p.name}: '{text}' is neither a thesis number nor the book's "
                             "scheme (section and letter, e.g. 'Figure 4.3a')")
    dupes = {k: n for k, n in seen.items() if n > 1}
    assert not dupes, f"figure numbers used more than once: {dupes}"
    assert not wrong, "\n".join(wrong)


# ----------------------------------------------------------------------- unlinked mentions

SKIP = {"a", "code", "pre", "script", "style", "h1", "h2", "h3", "h4", "h5", "h6", "title"}
SKIP_CLASSES = {"math", "eqno", "caption-number", "headerlink", "highlight", "cell_output",
                "admonition-title",
                "output", "toctree-wrapper", "prev-next-area", "bd-toc", "footnote", "citation"}
NUM = r"(?:[1-4]|A|B)\.\d+"
MENTIONS = [
    ("fig", re.compile(rf"\b[Ff]ig(?:ure|s?\.|ures)\s+((?:{NUM}(?:\s*(?:,|and|–|-|or)\s*)?)+)")),
    ("tab", re.compile(rf"\b[Tt]ables?\s+((?:{NUM}(?:\s*(?:,|and|–|or)\s*)?)+)")),
    ("eq", re.compile(rf"\(({NUM})\)")),
    ("alg", re.compile(r"\b[Aa]lgorithms?\s+((?:\d(?:\s*(?:,|and|–|or)\s*)?)+)")),
    ("def", re.compile(r"\b(?:Definition|Def\.)\s+(\d\.\d\.\d)")),
    ("thm", re.compile(r"\b(?:Theorem|Satz)\s+(\d\.\d\.\d)")),
    ("cor", re.compile(r"\b(?:Corollary|Korollar)\s+(\d\.\d\.\d)")),
]


def _skipped(node) -> bool:
    for parent in node.parents:
        if parent.name in SKIP:
            return True
        classes = set(parent.get("class") or [])
        if classes & SKIP_CLASSES:
            return True
    return False


def unlinked_mentions(path: pathlib.Path, held: dict[str, str]) -> list[str]:
    out = []
    for node in article(path).find_all(string=True):
        if not isinstance(node, NavigableString) or _skipped(node):
            continue
        text = str(node)
        for kind, rx in MENTIONS:
            for m in rx.finditer(text):
                for number in re.findall(rf"{NUM}|\d\.\d\.\d|\b\d\b", m.group(1)):
                    item = f"{kind}-{number.replace('.', '-')}"
                    if item in held:
                        out.append(f"{path.name}: '{m.group(0).strip()}' ({item}) in "
                                   f"'…{text[max(0, m.start() - 30):m.end() + 10].strip()}…'")
    return out


def test_every_mention_of_a_held_item_is_a_link():
    """fig/eq/tab/def/thm/cor/alg mentions in the prose are links (zero unlinked)."""
    _need_build()
    held = held_items()
    assert len(held) > 150, f"only {len(held)} thesis items found on the site"
    found = [m for p in PAGES for m in unlinked_mentions(p, held)]
    by_page = defaultdict(int)
    for f in found:
        by_page[f.split(":")[0]] += 1
    assert not found, (f"{len(found)} unlinked mentions ({dict(by_page)}); first ones:\n"
                       + "\n".join(found[:25]))


# ----------------------------------------------------------------------- outputs

REPR = re.compile(r"\bnp\.(?:float|int|uint|bool|complex|str)\w*\(")


# 17 significant digits ending in a run of 0s or 9s and one stray digit: a printed double
# that is a short decimal up to round-off; and tiny exponents left by round-off
ROUNDOFF = re.compile(r"(?<![\d.])-?\d+\.\d*(?:0{9,}|9{9,})\d{1,3}(?![\d])|\b\d\.\d{5,}e-1[2-9]\b")
ROUNDOFF_ON_PURPOSE = {"appendix_a.html"}


def test_outputs_print_no_roundoff_tails():
    """No cell output shows a double's round-off digits (20.000000000000004, 3e-15)."""
    _need_build()
    bad = []
    for p in PAGES:
        if p.name in ROUNDOFF_ON_PURPOSE:
            continue
        for out in article(p).select(".cell_output"):
            text = out.get_text(" ", strip=True)
            for m in ROUNDOFF.finditer(text):
                bad.append(f"{p.name}: …{text[max(0, m.start() - 40):m.end() + 20]}…")
    assert not bad, f"{len(bad)} outputs print round-off digits:\n" + "\n".join(bad[:20])


def test_outputs_print_numbers_not_reprs():
    """No cell output shows np.float64(...)-style reprs of numbers."""
    _need_build()
    bad = []
    for p in PAGES:
        for out in article(p).select(".cell_output"):
            text = out.get_text(" ", strip=True)
            for m in REPR.finditer(text):
                bad.append(f"{p.name}: …{text[max(0, m.start() - 40):m.end() + 30]}…")
    assert not bad, f"{len(bad)} outputs print reprs:\n" + "\n".join(bad[:20])


# ----------------------------------------------------------------------- clipped equations


def _math_pages() -> list[str]:
    return [p.relative_to(SITE).as_posix() for p in PAGES
            if 'class="math' in p.read_text(encoding="utf-8", errors="replace")]


@pytest.mark.parametrize("path", _math_pages() or ["book/index.html"])
def test_no_clipped_equation(visit, path):
    """At 1280 px, every displayed equation fits its box (long ones are broken over lines)."""
    v = visit(path)
    clipped = v.js(
        """() => [...document.querySelectorAll('div.math mjx-container[display="true"]')]
            .map((c) => {
                // wider than its box: cut off, or at best hidden behind a scroll bar that a
                // reader may never see (the page's CSS lets it scroll on narrow screens)
                const wide = c.scrollWidth > c.clientWidth + 2;
                return wide ? (c.closest('div.math').id || c.textContent.slice(0, 60)) : null;
            }).filter((x) => x)"""
    )
    assert not clipped, f"{path}: equations wider than the column: {clipped}"
