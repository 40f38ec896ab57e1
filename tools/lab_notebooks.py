"""The chapters as JupyterLab notebooks: the working copy `make lab` opens.

A student who reruns a chapter edits it; those edits must not change the book's sources. So
`make lab` does not serve ``book/*.md`` and ``exercises/*.md`` themselves but a working copy,
``notebooks/`` (ignored by git): one ``.ipynb`` per page of the book, in the table of contents'
order, written by this tool. The copy holds the chapter's cells as they are, in the forms
jupyterlab-myst renders, with what jupyterlab-myst cannot work out alone written in:

* **numbers** -- jupyterlab-myst numbers equations, figures, definitions and exercises 1, 2,
  3 ... per notebook; the book uses the thesis' numbers ((2.28), Figure 3.2, Theorem 3.3.1)
  and its own (Figure 4.3a, Exercise 2.1.3). Each labelled equation becomes a ``{math}``
  directive and each figure, proof box and exercise gets an ``:enumerator:``, computed by the
  same rules as the site's (``book/_ext/thesis_numbers.py``); unlabelled equations are
  unnumbered, as on the site;
* **links between pages** -- a reference to an equation, figure, theorem, exercise or page of
  another chapter (``{eq}`eq-2-2``` in an exercise) becomes a link to that notebook with the
  number as its text; citations become "[Göhring et al., 2008]" linked to the bibliography;
* **folding** -- a code cell the site folds (``hide-input``) starts with its source collapsed;
  a worked solution (``{solution-start}`` ... ``{solution-end}``, whose cells Jupyter cannot
  put into a dropdown) starts as a collapsed heading "Solution to Exercise 2.1.1" whose cells
  open with a click, and Run All runs them all the same.

Inline values (``{eval}``) and figures (``{figure}`` with ``:name:``, shown by the figure
cell's own output) need nothing: the chapters use forms that render in both
(``book/_ext/shared_forms.py``).

Syncing (``sync``): a page whose copy is missing is written; a copy whose cells are as this
tool wrote them is rewritten when the book's page changed; a copy the student edited is kept
(and listed), so that ``make lab`` never discards work. ``make lab-reset`` moves the whole copy
to ``notebooks.bak/`` and writes it afresh from the book. A notebook's outputs (a rerun saved
by autosave) do not count as an edit.

Usage: ``python tools/lab_notebooks.py sync [--root DIR] [--out DIR]`` or ``... reset``.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import json
import os
import pathlib
import re
import shutil
import sys
from dataclasses import dataclass, field

import jupytext
import nbformat
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))
import thesis_numbers as tn  # noqa: E402 - the site's numbering rules, one home

OUT = "notebooks"
MANIFEST = ".worldmodel-lab.json"
#: the heading level of a folded solution (deeper than any heading of a page)
SOLUTION_LEVEL = 5
#: ends a folded solution: an empty heading of the same level (a zero-width space)
SOLUTION_END = "#" * SOLUTION_LEVEL + " \u200b"
PRF_KINDS = {"definition": "Definition", "theorem": "Theorem", "corollary": "Corollary",
             "lemma": "Lemma", "algorithm": "Algorithm", "proof": "Proof"}
HIDDEN_INPUT = {"hide-input", "remove-input", "remove-cell"}

FENCE = re.compile(r"^(`{3,}|~{3,})(.*)$")
DIRECTIVE = re.compile(r"^(`{3,})\{([a-z:-]+)\}\s*(.*)$")
OPTION = re.compile(r"^:([a-z-]+):\s*(.*)$")
ROLE = re.compile(r"\{(eq|numref|prf:ref|ref|doc|cite|cite:p|cite:t)\}`([^`]*)`")
EXPLICIT = re.compile(r"^(.*?)\s*<([^<>]+)>$", re.S)


# --------------------------------------------------------------------------- the book's labels

@dataclass
class Target:
    page: str          # docname, e.g. "book/ch2_1_geometry"
    kind: str          # eq, figure, table, prf, exercise, section, page
    number: str = ""   # "2.28", "3.2", "4.3a", "2.1.3"
    word: str = ""     # "Figure", "Theorem", "Exercise"
    title: str = ""


@dataclass
class Book:
    pages: list[str]                                   # docnames, toc order
    titles: dict[str, str] = field(default_factory=dict)
    targets: dict[str, Target] = field(default_factory=dict)
    bib: dict[str, str] = field(default_factory=dict)   # key -> "Göhring et al., 2008"


def toc_pages(root: pathlib.Path) -> list[str]:
    toc = yaml.safe_load((root / "_toc.yml").read_text(encoding="utf-8"))
    pages = [toc["root"]]
    for part in toc.get("parts", []):
        pages += [c["file"] for c in part.get("chapters", [])]
    # the API reference is generated from the docstrings by Sphinx (book/_ext/api_reference):
    # no notebook, nothing to rerun
    return [p for p in pages if not p.startswith("book/api/")]


def _blocks(text: str):
    """The lines of a Markdown text, each with the directive it opens (name, argument) or
    None, and whether it lies inside a plain code fence (whose lines are not Markdown).
    Directives nest by their fences: a directive's closing fence closes only it."""
    fences: list[str] = []     # the open directives' fences, innermost last
    code: str | None = None    # the fence of an open plain code block
    for i, line in enumerate(text.split("\n")):
        if code is not None:
            if line.strip() == code:
                code = None
            yield i, line, None, True
            continue
        d = DIRECTIVE.match(line)
        if d:
            fences.append(d.group(1))
            yield i, line, (d.group(2), d.group(3).strip()), False
            continue
        if fences and line.strip() == fences[-1]:
            fences.pop()
            yield i, line, None, False
            continue
        f = FENCE.match(line)
        if f:
            code = f.group(1)
            yield i, line, None, True
            continue
        yield i, line, None, False


def _options(lines: list[str], start: int) -> dict[str, tuple[int, str]]:
    """The ``:key: value`` lines right after line ``start`` (a directive's first line)."""
    out = {}
    for j in range(start + 1, len(lines)):
        m = OPTION.match(lines[j])
        if not m:
            break
        out[m.group(1)] = (j, m.group(2).strip())
    return out


MATH = re.compile(r"^\$\$(?P<body>.*?)\$\$(?:[ \t]*\((?P<label>[^)\s]+)\))?[ \t]*$",
                  re.S | re.M)


def _markdown(page_text: str, notebook: bool) -> list[str]:
    if not notebook:
        return [page_text]
    nb = jupytext.reads(page_text, fmt="md:myst")
    return [c.source for c in nb.cells if c.cell_type == "markdown"]


def _page_text(root: pathlib.Path, page: str) -> tuple[str, bool]:
    text = (root / f"{page}.md").read_text(encoding="utf-8")
    return text, text.startswith("---") and "jupytext:" in text[:400]


def index_book(root: pathlib.Path) -> Book:
    book = Book(pages=toc_pages(root))
    for page in book.pages:
        text, is_nb = _page_text(root, page)
        own_figures: list[str] = []
        exercises: list[tuple[str, str | None, str]] = []   # (label, heading above, title)
        heading: str | None = None
        for md in _markdown(text, is_nb):
            if page not in book.titles:
                m = re.search(r"^# (.+)$", md, re.M)
                if m:
                    book.titles[page] = m.group(1).strip()
            for m in MATH.finditer(md):
                label = m.group("label")
                if label:
                    tag = tn.TAG.search(m.group("body"))
                    number = (tag.group(1) if tag else
                              ".".join(tn.thesis_number("equation-" + label) or ()))
                    book.targets[label] = Target(page, "eq", number)
            lines = md.split("\n")
            prev = ""
            for i, line, directive, in_code in _blocks(md):
                if in_code:
                    continue
                sec = re.match(r"^\(([^)]+)\)=\s*$", prev)
                head = re.match(r"^#+ (.+)$", line)
                if sec and head:
                    book.targets[sec.group(1)] = Target(page, "section", title=head.group(1))
                if head and line.startswith("## "):
                    heading = head.group(1).strip()
                prev = line
                if not directive:
                    continue
                name, arg = directive
                opts = _options(lines, i)
                if name == "figure":
                    label = opts.get("name", (0, ""))[1]
                    number = tn.thesis_number(label)
                    kind = "table" if label.lower().startswith("tab-") else "figure"
                    if number:
                        book.targets[label] = Target(page, kind, ".".join(number),
                                                     kind.capitalize())
                    elif label:
                        own_figures.append(label)
                elif name.startswith("prf:"):
                    label = opts.get("label", (0, ""))[1]
                    word = PRF_KINDS.get(name[4:], name[4:].capitalize())
                    number = tn.thesis_number(label) if label else None
                    if label:
                        book.targets[label] = Target(page, "prf", ".".join(number or ()),
                                                     word, arg)
                elif name == "exercise":
                    exercises.append((opts.get("label", (0, ""))[1], heading, arg))
        page_section = tn.exercise_section(page)
        if page_section is not None and exercises:
            numbers = tn.exercise_numbers(page_section, [h for _, h, _ in exercises])
            for (label, _, arg), number in zip(exercises, numbers):
                if label:
                    book.targets[label] = Target(page, "exercise", ".".join(number),
                                                 "Exercise", arg)
        section = tn.book_section(page)
        for k, label in enumerate(own_figures):
            if section is not None:
                book.targets[label] = Target(page, "figure", f"{section}{'abcdefghijklmnopqrstuvwxyz'[k]}",
                                             "Figure")
        book.titles.setdefault(page, page.rsplit("/", 1)[-1])
    book.bib = bibliography_labels(root / "book" / "references.bib")
    return book


def _latex_text(text: str) -> str:
    """BibTeX's LaTeX as text: ``G{\\"o}hring`` -> ``Göhring``."""
    import latexcodec  # noqa: F401 - registers the "latex" codec (a pybtex dependency)

    return text.encode("latex").decode("latex").replace("{", "").replace("}", "") \
        if "\\" in text else text.replace("{", "").replace("}", "")


def bibliography_labels(path: pathlib.Path) -> dict[str, str]:
    """``key -> "Göhring et al., 2008"``: the author-year label the site shows."""
    if not path.exists():
        return {}
    from pybtex.database import parse_file

    out = {}
    for key, entry in parse_file(str(path)).entries.items():
        people = entry.persons.get("author") or entry.persons.get("editor") or []
        last = [_latex_text(" ".join(p.last_names)) for p in people]
        who = (last[0] if len(last) == 1 else f"{last[0]} and {last[1]}" if len(last) == 2
               else f"{last[0]} et al." if last else key)
        out[key] = f"{who}, {entry.fields.get('year', 'n.d.')}"
    return out


# --------------------------------------------------------------------------- one page

def _rel(from_page: str, to_page: str, anchor: str = "") -> str:
    rel = os.path.relpath(to_page + ".ipynb", os.path.dirname(from_page) or ".")
    return rel + (f"#{anchor}" if anchor else "")


def _link(text: str, href: str) -> str:
    return f"[{text}]({href})"


def rewrite_roles(md: str, page: str, book: Book) -> str:
    """Cross-page references as links with their numbers; citations as author-year links."""

    def repl(m: re.Match) -> str:
        role, body = m.group(1), m.group(2)
        explicit = EXPLICIT.match(body)
        text, label = (explicit.group(1), explicit.group(2)) if explicit else (None, body)
        if role.startswith("cite"):
            keys = [k.strip() for k in body.split(",")]
            labels = ", ".join(sorted(book.bib.get(k, k) for k in keys))
            return _link(f"[{labels}]", _rel(page, "book/bibliography"))
        if role == "doc":
            target = label.lstrip("/") if label.startswith("/") else os.path.normpath(
                os.path.join(os.path.dirname(page), label))
            return _link(text or book.titles.get(target, target), _rel(page, target))
        t = book.targets.get(label)
        if t is None or t.page == page:
            return m.group(0)  # jupyterlab-myst resolves it in the notebook (or it is broken
            # on the site too, which the site's build reports)
        if role == "eq":
            shown = f"({t.number})"
        elif role == "numref":
            shown = (text.replace("%s", t.number).replace("{number}", t.number) if text
                     else f"{t.word} {t.number}")
        elif role == "prf:ref":
            shown = text or f"{t.word} {t.number}".strip()
        else:  # ref
            shown = text or (f"{t.word} {t.number}" if t.kind == "exercise" else t.title)
        return _link(shown, _rel(page, t.page, label))

    return PY_ROLE.sub(_py_name, ROLE.sub(repl, md))


#: Sphinx's Python roles ({py:class}`~worldmodel.vision.camera.Camera`): links into the
#: site's API reference, which the working copy does not hold -- there the name as code
PY_ROLE = re.compile(r"\{py:(?:class|func|meth|mod|attr|data|obj|exc)\}`([^`]*)`")


def _py_name(m: re.Match) -> str:
    body = m.group(1)
    explicit = re.match(r"^(.*?)\s*<([^>]*)>$", body)
    if explicit:
        return f"`{explicit.group(1)}`"
    return f"`{body.lstrip('~.').rsplit('.', 1)[-1] if body.startswith('~') else body}`"


def number_math(md: str, book: Book) -> str:
    """``$$ ... $$ (label)`` as a ``{math}`` directive with its number; unlabelled displays
    unnumbered (jupyterlab-myst would number every display)."""

    def repl(m: re.Match) -> str:
        body, label = m.group("body").strip("\n"), m.group("label")
        body = tn.TAG.sub("", body).strip("\n")
        opts = []
        if label:
            opts.append(f":label: {label}")
            number = book.targets.get(label, Target("", "eq")).number
            opts.append(f":enumerator: {number}" if number else ":enumerated: false")
        else:
            opts.append(":enumerated: false")
        # a colon fence: the display may sit inside a backtick-fenced directive (a
        # definition), whose fence a backtick fence would close
        return ":::{math}\n" + "\n".join(opts) + "\n" + body.strip() + "\n:::"

    out, pos = [], 0
    # only outside code fences
    lines = md.split("\n")
    code = {i for i, _, _, in_code in _blocks(md) if in_code}
    if not code:
        return MATH.sub(repl, md)
    chunk: list[str] = []
    for i, line in enumerate(lines):
        if i in code:
            if chunk:
                out.append(MATH.sub(repl, "\n".join(chunk)))
                chunk = []
            out.append(line)
        else:
            chunk.append(line)
    if chunk:
        out.append(MATH.sub(repl, "\n".join(chunk)))
    return "\n".join(out)


def number_directives(md: str, page: str, book: Book) -> str:
    """An ``:enumerator:`` for every figure, proof box and exercise with a label."""
    lines = md.split("\n")
    inserts = []
    for i, line, directive, in_code in _blocks(md):
        if in_code or not directive:
            continue
        name, _ = directive
        if name not in ("figure", "exercise") and not name.startswith("prf:"):
            continue
        opts = _options(lines, i)
        key = "name" if name == "figure" else "label"
        if key not in opts or "enumerator" in opts:
            continue
        t = book.targets.get(opts[key][1])
        if t is None or not t.number:
            continue
        extra = [f":enumerator: {t.number}"]
        if t.kind == "table":
            extra.append(":kind: table")
        inserts.append((opts[key][0] + 1, extra))
    for at, extra in reversed(inserts):
        lines[at:at] = extra
    return "\n".join(lines)


SOLUTION_START = re.compile(r"^(`{3,})\{solution-start\}\s*(\S+)[^\n]*\n(?::[a-z-]+:[^\n]*\n)*\1[ \t]*$",
                            re.M)
SOLUTION_STOP = re.compile(r"^(`{3,})\{solution-end\}[^\n]*\n\1[ \t]*$", re.M)


def markdown_cell(source: str, **metadata) -> nbformat.NotebookNode:
    cell = nbformat.v4.new_markdown_cell(source.strip("\n"))
    cell.metadata.update(metadata)
    return cell


def fold_solutions(cells: list, book: Book) -> list:
    """Gated solutions as collapsed headings: the cells between start and end fold."""
    out = []
    for cell in cells:
        if cell.cell_type != "markdown":
            out.append(cell)
            continue
        text = cell.source
        pieces = []
        while True:
            start, stop = SOLUTION_START.search(text), SOLUTION_STOP.search(text)
            first = min((m for m in (start, stop) if m), key=lambda m: m.start(), default=None)
            if first is None:
                pieces.append(("text", text))
                break
            pieces.append(("text", text[:first.start()]))
            if first is start:
                t = book.targets.get(start.group(2))
                name = f"Exercise {t.number}" if t else "the exercise"
                pieces.append(("start", name))
            else:
                pieces.append(("stop", ""))
            text = text[first.end():]
        ending = False
        for kind, value in pieces:
            if kind == "start":
                out.append(markdown_cell(
                    f"{'#' * SOLUTION_LEVEL} Solution to {value}",
                    **{"jp-MarkdownHeadingCollapsed": True}))
            elif kind == "stop":
                ending = True
            elif value.strip():
                out.append(markdown_cell((SOLUTION_END + "\n\n" if ending else "") + value,
                                         **cell.metadata))
                ending = False
        if ending:
            out.append(markdown_cell(SOLUTION_END))
    return out


@functools.lru_cache(maxsize=None)
def math_macros(root: pathlib.Path) -> dict[str, str]:
    """The book's math macros (``mathjax3_config.tex.macros`` in _config.yml): name -> body."""
    import yaml

    path = root / "_config.yml"
    if not path.is_file():
        return {}
    config = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    mj = ((config.get("sphinx") or {}).get("config") or {}).get("mathjax3_config") or {}
    return dict((mj.get("tex") or {}).get("macros") or {})


def expand_macros(md: str, macros: dict[str, str]) -> str:
    r"""``\Amb`` -> ``\operatorname{Amb}``: jupyterlab-myst's KaTeX does not know the book's
    macros, so the copy writes them out (a longer name such as ``\Ambx`` is left alone)."""
    for name, body in macros.items():
        md = re.sub(r"\\" + re.escape(name) + r"(?![A-Za-z])", lambda _m, b=body: b, md)
    return md


def lab_notebook(root: pathlib.Path, page: str, book: Book) -> nbformat.NotebookNode:
    """The notebook of one page, as the working copy holds it."""
    text, is_nb = _page_text(root, page)
    if is_nb:
        nb = jupytext.reads(text, fmt="md:myst")
    else:
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell(text)])
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (worldmodel)",
                                     "language": "python"}
    if page == "book/bibliography":
        nb.cells = [markdown_cell("# Bibliography\n\n" + "\n".join(
            f"* **[{label}]** {_bib_entry(root, key)}" for key, label in sorted(
                book.bib.items(), key=lambda kv: kv[1])))]
    cells = []
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            md = number_math(cell.source, book)
            md = number_directives(md, page, book)
            md = rewrite_roles(md, page, book)
            md = expand_macros(md, math_macros(root))
            cells.append(markdown_cell(md, **cell.metadata))
        else:
            tags = set(cell.metadata.get("tags", []))
            if tags & HIDDEN_INPUT:
                cell.metadata.setdefault("jupyter", {})["source_hidden"] = True
            cells.append(cell)
    nb.cells = fold_solutions(cells, book)
    nb.metadata.pop("jupytext", None)
    nb.metadata["worldmodel"] = {"source": f"{page}.md"}
    nb.nbformat, nb.nbformat_minor = 4, 5
    for i, c in enumerate(nb.cells):   # stable ids: the same page gives the same notebook
        c["id"] = f"cell-{i:03d}"
    return nb


@functools.lru_cache(maxsize=None)
def _bib(path: str):
    from pybtex.database import parse_file

    return parse_file(path)


def _bib_entry(root: pathlib.Path, key: str) -> str:
    entry = _bib(str(root / "book" / "references.bib")).entries[key]
    people = entry.persons.get("author") or []
    authors = ", ".join(_latex_text(str(p)) for p in people)
    title = _latex_text(entry.fields.get("title", ""))
    where = entry.fields.get("journal") or entry.fields.get("booktitle") or entry.fields.get(
        "school") or entry.fields.get("publisher") or ""
    return f"{authors}: *{title}*. {where} {entry.fields.get('year', '')}".strip()


# --------------------------------------------------------------------------- the working copy

def cells_digest(nb) -> str:
    """What counts as an edit: the cells' types and sources (not outputs, not metadata)."""
    h = hashlib.sha256()
    for c in nb.cells:
        h.update(c.cell_type.encode() + b"\0" + c.source.encode() + b"\0")
    return h.hexdigest()


def sync(root: pathlib.Path, out: pathlib.Path, *, quiet: bool = False) -> dict[str, list[str]]:
    """Write the pages whose copy is missing or unedited; keep the edited ones (listed)."""
    book = index_book(root)
    manifest_path = out / MANIFEST
    manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    report: dict[str, list[str]] = {"written": [], "kept": [], "current": []}
    for page in book.pages:
        nb = lab_notebook(root, page, book)
        digest = cells_digest(nb)
        target = out / f"{page}.ipynb"
        previous = manifest.get(page)
        if target.exists() and previous:
            current = cells_digest(nbformat.read(target, as_version=4))
            if current != previous:                  # the student edited it
                if digest != previous:
                    report["kept"].append(page)
                else:
                    report["current"].append(page)
                continue
            if digest == previous:
                report["current"].append(page)
                continue
        elif target.exists() and not previous:
            report["kept"].append(page)              # not ours: never overwrite
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_suffix(".ipynb.tmp")
        nbformat.write(nb, tmp)
        os.replace(tmp, target)
        manifest[page] = digest
        report["written"].append(page)
    index = out / "index.ipynb"
    nbformat.write(_contents(book), index)
    manifest_path.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    if not quiet:
        print(f"notebooks/: {len(report['written'])} written, {len(report['current'])} "
              f"up to date, {len(report['kept'])} kept")
        for page in report["kept"]:
            print(f"  kept your edited {out.name}/{page}.ipynb: the book's page has changed "
                  f"since; `make lab-reset` starts over from the book")
    return report


def _contents(book: Book) -> nbformat.NotebookNode:
    lines = ["# Another Model of the World: the chapters as notebooks", "",
             "Your working copy of the book (`make lab` wrote it; the book's sources stay as "
             "they are). Open a chapter, *Run All*, edit and rerun. `make lab-reset` starts "
             "over from the book.", ""]
    for page in book.pages[1:]:
        lines.append(f"* [{book.titles.get(page, page)}]({page}.ipynb)")
    nb = nbformat.v4.new_notebook(cells=[markdown_cell("\n".join(lines))])
    nb.cells[0]["id"] = "cell-000"
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3 (worldmodel)",
                                 "language": "python"}
    return nb


def reset(root: pathlib.Path, out: pathlib.Path) -> None:
    """Move the working copy to ``<out>.bak`` (replacing an older one) and write it afresh."""
    if out.exists():
        bak = out.with_name(out.name + ".bak")
        if bak.exists():
            shutil.rmtree(bak)
        out.rename(bak)
        print(f"your previous working copy is in {bak.name}/")
    sync(root, out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("command", choices=("sync", "reset"))
    ap.add_argument("--root", type=pathlib.Path, default=ROOT)
    ap.add_argument("--out", type=pathlib.Path, default=None)
    args = ap.parse_args(argv)
    out = args.out or args.root / OUT
    (sync if args.command == "sync" else reset)(args.root, out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
