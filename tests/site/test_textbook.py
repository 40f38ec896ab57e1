"""The built pages read as a textbook, not a lab notebook (issue 23).

Static checks on the HTML of every page of the book and the exercises (no browser):

* **visible code is the computation** -- a shown code cell (not folded behind "Show code cell
  source", not inside a folded solution) has at most ``MAX_SHOWN_LINES`` lines, and at most
  ``MAX_SHOWN_SHARE`` of a page's code lines are shown (the quickstart, whose subject is the
  code, excepted); ``tests/book/test_sources.py`` checks the same on the sources;
* **outputs a reader reads** -- no cell output prints ``array(``, ``np.float64(``, a dataclass
  repr (``CameraIntrinsics(width=208, …)``) or a float with more than 6 significant digits;
* **sentences a person writes** -- no "ray(s)", "box(es)", "1 frames", "e+00", "0.0 %",
  "times lower" in the prose (``worldmodel.book.phrases`` writes those phrases);
* **labels** -- no doubled label word ("Theorem Theorem 3.3.1", "figures Figure 2.1"), no German
  label (Satz, Korollar) outside the glossary, and every "Figure X" names a figure the book has;
* **figures** -- every figure image and every interactive figure is in a numbered, captioned
  figure.

In the browser (Chromium, 1280 px): no output wider than its box; no displayed equation cut at
pixel level (its rendered box against its container and the page, solutions opened); captions
with a contrast of at least 4.5:1 against their background (WCAG AA); no page that scrolls
sideways; no table cell that wraps to five lines or more.
"""

from __future__ import annotations

import pathlib
import re

import pytest
from bs4 import BeautifulSoup

ROOT = pathlib.Path(__file__).resolve().parents[2]
SITE = ROOT / "_build" / "html"

MAX_SHOWN_LINES = 25
MAX_SHOWN_SHARE = 0.30
CODE_PAGES = {"quickstart.html"}
#: pages that print a double's digits on purpose (appendix A's Newton table shows round-off)
DIGITS_ON_PURPOSE = {"appendix_a.html"}
GLOSSARY = "glossary.html"


def _pages() -> list[pathlib.Path]:
    if not SITE.is_dir():
        return []
    return sorted(p for d in ("book", "exercises") if (SITE / d).is_dir()
                  for p in (SITE / d).rglob("*.html") if "_static" not in p.parts)


PAGES = _pages()
CHAPTERS = [p for p in PAGES if "api" not in p.relative_to(SITE).parts]
_SOUPS: dict[pathlib.Path, BeautifulSoup] = {}


def article(path: pathlib.Path):
    if path not in _SOUPS:
        _SOUPS[path] = BeautifulSoup(path.read_text(encoding="utf-8"), "html.parser")
    s = _SOUPS[path]
    return s.find("article") or s.find("main") or s


def _need_build():
    if not PAGES:
        pytest.fail("_build/html is missing: run `make book` first", pytrace=False)


def _rel(p: pathlib.Path) -> str:
    return p.relative_to(SITE).as_posix()


# ----------------------------------------------------------------------- visible code


def shown_code(path: pathlib.Path) -> list[tuple[int, bool]]:
    """``(lines, shown)`` of each code cell's input on a built page."""
    out = []
    for cell in article(path).select("div.cell"):
        inp = cell.find("div", class_="cell_input")   # inside <details> when folded
        if inp is None:                       # remove-input: no source on the page
            continue
        lines = sum(1 for line in inp.get_text().split("\n") if line.strip())
        classes = set(cell.get("class") or [])
        folded = "tag_hide-input" in classes or any(
            "solution" in (parent.get("class") or []) for parent in cell.parents)
        out.append((lines, not folded))
    return out


def test_shown_code_counts_folded_cells_and_solutions():
    html = ('<article><div class="cell"><div class="cell_input"><pre>a = 1\nb = 2\n</pre>'
            '</div></div><div class="cell tag_hide-input"><details><div class="cell_input">'
            '<pre>c = 3</pre></div></details></div><div class="solution"><div class="cell"><div class="cell_input">'
            '<pre>d = 4</pre></div></div></div></article>')
    path = SITE / "__probe__.html"
    _SOUPS[path] = BeautifulSoup(html, "html.parser")
    try:
        assert shown_code(path) == [(2, True), (1, False), (1, False)]
    finally:
        del _SOUPS[path]


@pytest.mark.parametrize("path", CHAPTERS, ids=_rel)
def test_visible_code_is_short(path):
    cells = shown_code(path)
    long = [n for n, shown in cells if shown and n > MAX_SHOWN_LINES]
    assert not long, f"{_rel(path)}: shown cells of {long} lines (at most {MAX_SHOWN_LINES})"
    total = sum(n for n, _ in cells)
    shown = sum(n for n, s in cells if s)
    if total and path.name not in CODE_PAGES:
        assert shown <= MAX_SHOWN_SHARE * total, (
            f"{_rel(path)}: {shown} of {total} code lines shown ({shown / total:.0%})")


# ----------------------------------------------------------------------- outputs

REPRS = [
    ("a numpy array repr", re.compile(r"\barray\(")),
    ("a numpy scalar repr", re.compile(r"\bnp\.(?:float|int|uint|bool|complex|str)\w*\(")),
    ("a dataclass repr", re.compile(r"\b[A-Z][A-Za-z0-9]+\((?:[a-z_][a-z0-9_]*=)")),
]
NUMBER = re.compile(r"(?<![\w.])-?(\d+)\.(\d+)(?:e[-+]?\d+)?(?![\w.])")


def significant_digits(int_part: str, frac: str) -> int:
    """Significant digits of a printed decimal ``int_part.frac``."""
    digits = (int_part + frac).lstrip("0")
    return len(digits)


def test_significant_digits():
    assert significant_digits("3", "567008437852465") == 16
    assert significant_digits("0", "000123") == 3
    assert significant_digits("12", "5") == 3


def output_problems(path: pathlib.Path) -> list[str]:
    bad = []
    for out in article(path).select(".cell_output"):
        if out.find_parent(class_="wm-explorer") is not None:
            continue
        for block in out.select("pre"):
            text = block.get_text()
            for what, rx in REPRS:
                for m in rx.finditer(text):
                    bad.append(f"{what}: …{text[max(0, m.start() - 30):m.end() + 30]!r}…")
            if path.name in DIGITS_ON_PURPOSE:
                continue
            for m in NUMBER.finditer(text):
                if significant_digits(m.group(1), m.group(2)) > 6:
                    bad.append(f"{m.group(0)} has more than 6 significant digits: "
                               f"…{text[max(0, m.start() - 30):m.end() + 10]!r}…")
    return bad


@pytest.mark.parametrize("path", CHAPTERS, ids=_rel)
def test_outputs_print_short_numbers_not_reprs(path):
    bad = output_problems(path)
    assert not bad, f"{_rel(path)}: {len(bad)} outputs a reader cannot read:\n" + "\n".join(
        bad[:15])


# ----------------------------------------------------------------------- prose

SKIP = {"code", "pre", "script", "style", "title"}
SKIP_CLASSES = {"math", "highlight", "cell_input", "cell_output", "MathJax", "headerlink"}


BLOCKS = ["p", "h1", "h2", "h3", "h4", "h5", "h6", "li", "td", "th", "dt", "dd", "figcaption",
          "summary", "div", "section", "table", "tr", "caption", "blockquote"]
#: ends a block in :func:`prose`: a phrase never runs from a heading into the next paragraph
END = " ¶ "


def prose(path: pathlib.Path) -> str:
    """The page's text outside code, math and outputs (link texts included); each block
    (paragraph, heading, list item, cell, ...) ends with ``END``."""
    root = BeautifulSoup(str(article(path)), "html.parser")
    for tag in root.find_all(SKIP):
        tag.decompose()
    for tag in [t for t in root.find_all(class_=True)
                if set(t.get("class") or []) & SKIP_CLASSES]:
        if not tag.decomposed:
            tag.decompose()
    for tag in root.find_all(BLOCKS):
        tag.append(END)
    return re.sub(r"\s+", " ", root.get_text(" "))


MACHINE_PHRASES = [
    ("a plural left to the reader", re.compile(r"[A-Za-z]\((?:s|es)\)")),
    ("a singular count with a plural noun",
     re.compile(r"(?<![\d.,])\b1 (?:frames|boxes|rays|times|seeds|steps|cells|percepts|runs|"
                r"poses|degrees|pixels|particles|logs|tests|items|roots|corners|lines)\b")),
    ("a computer exponent", re.compile(r"\de[+-]\d\d\b")),
    ("a share that rounds to zero", re.compile(r"(?<![\d.])0\.0 ?%")),
    ("'times lower'", re.compile(r"\btimes lower\b")),
]


@pytest.mark.parametrize("path", CHAPTERS, ids=_rel)
def test_prose_has_no_machine_made_phrases(path):
    """(The API reference is left out: its docstrings say "the angle(s)" of an array_like
    argument and show defaults such as ``rtol=1e-12``, as numpy's do.)"""
    text = prose(path)
    bad = [f"{what}: …{text[max(0, m.start() - 40):m.end() + 20]}…"
           for what, rx in MACHINE_PHRASES for m in rx.finditer(text)]
    assert not bad, f"{_rel(path)}:\n" + "\n".join(bad[:15])


# ----------------------------------------------------------------------- labels

LABEL_WORDS = r"(?:Definition|Theorem|Corollary|Figure|Table|Algorithm|Equation|Exercise)"
DOUBLED = re.compile(
    r"\b(?:[Dd]efinitions?|[Tt]heorems?|[Cc]orollar(?:y|ies)|[Ff]igures?|[Tt]ables?|"
    r"[Aa]lgorithms?|[Ee]quations?|[Ee]xercises?|Satz|Korollar)\s+" + LABEL_WORDS
    + r"\s+[\dA-Z]")
GERMAN_LABEL = re.compile(r"\b(?:Satz|Korollar|Abbildung|Tabelle)\s+\d")


@pytest.mark.parametrize("path", PAGES, ids=_rel)
def test_labels_are_said_once_and_in_english(path):
    text = prose(path)
    bad = [f"doubled label: …{text[max(0, m.start() - 30):m.end() + 15]}…"
           for m in DOUBLED.finditer(text)]
    if path.name != GLOSSARY:
        bad += [f"German label: …{text[max(0, m.start() - 30):m.end() + 15]}…"
                for m in GERMAN_LABEL.finditer(text)]
    assert not bad, f"{_rel(path)}:\n" + "\n".join(bad[:15])


def figure_numbers() -> set[str]:
    nums = set()
    for p in PAGES:
        for n in article(p).select("figure .caption-number"):
            m = re.fullmatch(r"Figure\s+(\S+)", n.get_text(" ", strip=True))
            if m:
                nums.add(m.group(1))
    return nums


FIGURE_MENTION = re.compile(r"\bFigures?\s+((?:\d\.\d+|\d|[A-Z])[a-z]?)(?![\w.]*\d)")


def test_every_figure_mentioned_exists():
    """"Figure Ea" on a page whose errata have no figure: every mention names a figure."""
    _need_build()
    have = figure_numbers()
    assert len(have) > 40, f"only {len(have)} figure numbers found"
    bad = []
    for p in PAGES:
        text = prose(p)
        for m in FIGURE_MENTION.finditer(text):
            if m.group(1) not in have:
                bad.append(f"{_rel(p)}: '{m.group(0)}' in …{text[max(0, m.start() - 40):m.end() + 20]}…")
    assert not bad, "\n".join(bad[:20])


# ----------------------------------------------------------------------- figures


@pytest.mark.parametrize("path", CHAPTERS, ids=_rel)
def test_every_figure_is_numbered_and_captioned(path):
    bad = []
    art = article(path)
    for img in art.select(".cell_output img"):
        fig = img.find_parent("figure")
        if fig is None or fig.select_one(".caption-number") is None:
            bad.append(f"a figure image outside a numbered figure: {img.get('src', '')[:60]}")
    for exp in art.select(".wm-explorer"):
        fig = exp.find_parent("figure")
        if fig is None or fig.select_one(".caption-number") is None:
            bad.append("an interactive figure outside a numbered figure")
    for fig in art.find_all("figure"):
        text = fig.select_one(".caption-text")
        if fig.select_one(".caption-number") is None or text is None or not text.get_text(
                strip=True):
            bad.append(f"a figure without number or caption: id={fig.get('id')}")
    assert not bad, f"{_rel(path)}: " + "; ".join(bad)


# ----------------------------------------------------------------------- in the browser

_OPEN_EVERYTHING = """() => {
    document.querySelectorAll('details').forEach((d) => { d.open = true; });
    document.querySelectorAll('.toggle-hidden').forEach((e) => e.classList.remove('toggle-hidden'));
    document.querySelectorAll('.solution.dropdown, .dropdown').forEach((e) => {
        e.classList.add('toggle-shown');
    });
    document.querySelectorAll('[hidden]').forEach((e) => e.removeAttribute('hidden'));
}"""


def _browser_pages() -> list[str]:
    return [_rel(p) for p in CHAPTERS] or ["book/index.html"]


@pytest.mark.parametrize("path", _browser_pages())
def test_reads_at_1280px(visit, path):
    """At 1280 px: no output wider than its box, no equation cut off (solutions opened), no
    page that scrolls sideways, no table cell of five lines or more, captions readable."""
    v = visit(path)
    v.js(_OPEN_EVERYTHING)
    v.page.wait_for_timeout(300)
    found = v.js(
        """() => {
        const out = {wide: [], clipped: [], page: 0, cells: [], contrast: []};
        const visible = (e) => e.getClientRects().length > 0;
        for (const pre of document.querySelectorAll('.cell_output pre, .cell_output table')) {
            if (!visible(pre) || pre.closest('.wm-explorer')) continue;
            if (pre.scrollWidth > pre.clientWidth + 2) {
                out.wide.push(pre.textContent.trim().slice(0, 70));
            }
        }
        const article = document.querySelector('article') || document.body;
        const col = article.getBoundingClientRect();
        for (const c of document.querySelectorAll('mjx-container[display="true"]')) {
            if (!visible(c)) continue;
            const math = c.querySelector('mjx-math') || c;
            const m = math.getBoundingClientRect(), box = c.getBoundingClientRect();
            const holder = (c.closest('.math, .admonition, .proof, .solution, .exercise, li, p, div')
                            || article).getBoundingClientRect();
            if (m.width > box.width + 1 || m.right > holder.right + 1 || m.right > col.right + 1
                || m.left < holder.left - 1) {
                out.clipped.push(`${Math.round(m.width)} px in ${Math.round(box.width)} px: `
                                 + c.textContent.slice(0, 50));
            }
        }
        out.page = document.documentElement.scrollWidth;
        for (const td of article.querySelectorAll('td')) {
            if (!visible(td) || td.closest('.wm-explorer')) continue;
            // the cell's own lines of text (not the row's height): the distinct line boxes
            // of its contents
            const lh = parseFloat(getComputedStyle(td).lineHeight) || 24;
            const range = document.createRange();
            range.selectNodeContents(td);
            const bottoms = [...range.getClientRects()].filter((r) => r.width > 0)
                .map((r) => r.bottom).sort((a, b) => a - b);
            let lines = 0, last = -1e9;
            for (const b of bottoms) { if (b - last > 0.5 * lh) { lines += 1; last = b; } }
            if (lines >= 5 && !td.querySelector('img, svg, mjx-container, table, details, pre'))
                out.cells.push(`${lines} lines: ` + td.textContent.trim().slice(0, 50));
        }
        const rgb = (s) => (s.match(/[\\d.]+/g) || []).map(Number);
        const lum = ([r, g, b]) => {
            const f = (x) => { x /= 255; return x <= 0.03928 ? x / 12.92 : ((x + 0.055) / 1.055) ** 2.4; };
            return 0.2126 * f(r) + 0.7152 * f(g) + 0.0722 * f(b);
        };
        const background = (e) => {
            for (let n = e; n; n = n.parentElement) {
                const c = rgb(getComputedStyle(n).backgroundColor);
                if (c.length >= 3 && (c.length < 4 || c[3] > 0.5)) return c.slice(0, 3);
            }
            return [255, 255, 255];
        };
        for (const cap of document.querySelectorAll('figcaption, caption')) {
            if (!visible(cap)) continue;
            for (const e of [cap, ...cap.querySelectorAll('span, p')]) {
                if (!e.textContent.trim()) continue;
                const fg = rgb(getComputedStyle(e).color).slice(0, 3);
                const l1 = lum(fg), l2 = lum(background(e));
                const ratio = (Math.max(l1, l2) + 0.05) / (Math.min(l1, l2) + 0.05);
                if (ratio < 4.5) out.contrast.push(`${ratio.toFixed(2)}: ` + e.textContent.trim().slice(0, 40));
            }
        }
        return out;
    }"""
    )
    problems = []
    if found["wide"]:
        problems.append(f"outputs wider than their box: {found['wide'][:5]}")
    if found["clipped"]:
        problems.append(f"equations cut off: {found['clipped'][:5]}")
    if found["page"] > 1280:
        problems.append(f"the page scrolls sideways: {found['page']} px wide")
    if found["cells"]:
        problems.append(f"table cells of five lines or more: {found['cells'][:5]}")
    if found["contrast"]:
        problems.append(f"captions below 4.5:1 contrast: {found['contrast'][:3]}")
    assert not problems, f"{path}: " + "; ".join(problems)


# ----------------------------------------------------------------------- placeholders

PLACEHOLDERS = [
    ("another project's Binder", re.compile(r"binder-examples|jupyter-stacks-datascience")),
    ("a placeholder repository", re.compile(r"worldmodel-book/worldmodel|<this repository>")),
    ("a placeholder sentence", re.compile(r"address is a placeholder", re.I)),
]


@pytest.mark.parametrize("path", PAGES, ids=_rel)
def test_no_page_pretends_an_address(path):
    """While ``repository.url`` in _config.yml is empty, no page has a repository or launch
    button, a clone command with a made-up address, or another project's Thebe/Binder."""
    html = path.read_text(encoding="utf-8")
    bad = [what for what, rx in PLACEHOLDERS if rx.search(html)]
    s = BeautifulSoup(html, "html.parser")
    if s.select('a[href*="mybinder.org/v2"], .btn-launch, [title="Source repository"]'):
        bad.append("a launch or repository button")
    assert not bad, f"{_rel(path)}: {bad}"
