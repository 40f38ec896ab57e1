"""Sphinx extension: number equations, figures and tables with the thesis' own numbers.

Sphinx numbers displayed equations and figures by their position in the book, which cannot
reproduce the thesis' numbering (the book shows (2.28) where the thesis has (2.28), and a page
may hold (2.1)-(2.14) next to (A.6)). This extension derives the number from the ledger label:

=================  =================  ================================
label              number shown       where
=================  =================  ================================
``eq-C-N``         (C.N)              ``$$ ... $$`` followed by the label
``fig-C-N``        Figure C.N         ``:name:`` of a (glue) figure
``tab-C-N``        Table C.N          ``:name:`` of a table
``def-C-S-N``      Definition C.S.N   ``:label:`` of a sphinx-proof directive
``thm-``, ``cor-`` Theorem, Corollary likewise (the thesis' Satz, Korollar)
``alg-N``          Algorithm N        ``:label:`` of ``{prf:algorithm}``
=================  =================  ================================

C is a chapter number or an appendix letter, N the item's number (``eq-2-28`` shows (2.28),
``eq-A-6`` shows (A.6)).

An *equation* label may carry a suffix that starts with a letter, ``eq-2-7--printed`` or
``eq-2-7-corrected``: it shows the same number (2.7) and is used for "as printed" forms next to
corrected ones on the errata page. Figures and tables carry no suffix: a thesis figure appears
exactly once.

The book's own figures (those without a thesis label) are numbered by the book section they
are in and a letter, so that they can never be mistaken for a thesis figure: the first one of
chapter 4.3 is "Figure 4.3a", then "4.3b"; in chapter 3 "3a"; in the appendices "Aa", "Ba";
on the errata page "Ea", the package page "Pa", the exercises "Xa".

Reference proofs (definitions, theorems, algorithms) with ``{prf:ref}``, equations with
``{eq}``, figures and tables with ``{numref}``.

Exercises (sphinx-exercise) are numbered by the thesis section they practise and their place
in it: the third exercise of ``exercises/ex_2_1_geometry`` is "Exercise 2.1.3"; a page for a
whole chapter or appendix numbers by its section headings, so the second exercise under "3.2
Optimality criteria" of ``exercises/ex_3_constraints`` is "Exercise 3.2.2" (see
:func:`exercise_section` and :func:`exercise_numbers`).

A displayed equation may instead carry ``\\tag{...}``; the tag is taken out of the LaTeX and
becomes that equation's number (for equations without a ledger label).

It works by overriding the numbers Sphinx assigns (``env.toc_fignumbers``) once they are
assigned, so ``{eq}``, ``{numref}`` and the rendered numbers all agree.
"""

from __future__ import annotations

import copy
import re
from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.environment import BuildEnvironment
from sphinx.util import logging

logger = logging.getLogger(__name__)

LABEL = re.compile(
    r"(?:^|-)(eq|fig|tab|def|thm|cor|lem|alg)-((?:[0-9]+|[A-Z])(?:-[0-9]+)*)(-+[a-z][a-z0-9-]*)?$",
    re.IGNORECASE,
)
#: the section a page's own figures are numbered by: ch4_3_experiments -> 4.3, appendix_a -> A
SECTION = [(re.compile(r"(?:^|/)ch(\d)_(\d)_[^/]*$"), r"\1.\2"), (re.compile(r"(?:^|/)ch(\d)_[^/]*$"), r"\1"),
           (re.compile(r"(?:^|/)appendix_([a-z])$"), None), (re.compile(r"(?:^|/)errata$"), "E"),
           (re.compile(r"(?:^|/)package$"), "P"), (re.compile(r"^exercises/"), "X")]
#: how many parts each kind of ledger number has: (2.28), Definition 3.1.1, Algorithm 2
PARTS = {"eq": 2, "fig": 2, "tab": 2, "def": 3, "thm": 3, "cor": 3, "lem": 3, "alg": 1}
#: Sphinx's figure types whose numbers are replaced; sphinx-proof's directives add theirs.
SKIP_TYPES = {"section", "code-block"}
TAG = re.compile(r"\\tag\{([^}]*)\}")
#: an exercise page and the section it practises: exercises/ex_2_1_geometry -> 2.1
EXERCISE_PAGE = re.compile(r"^exercises/ex_([0-9]+|[a-z])(?:_([0-9]+))?(?:_[^/]*)?$")


def thesis_number(node_id: str) -> tuple[str, ...] | None:
    """``'equation-eq-2-28'`` -> ``('2', '28')``, ``'def-3-1-1'`` -> ``('3', '1', '1')``,
    ``'alg-2'`` -> ``('2',)``; ``None`` for ids that are not ledger labels."""
    m = LABEL.search(node_id)
    if not m or (m.group(3) and m.group(1).lower() != "eq"):
        return None
    # docutils lower-cases ids ('equation-eq-a-6'); appendix letters are capitals
    parts = tuple(part.upper() for part in m.group(2).split("-"))
    return parts if len(parts) == PARTS[m.group(1).lower()] else None


def take_tags(app: Sphinx, doctree: nodes.document) -> None:
    r"""Move ``\tag{X}`` out of labelled display math; remember X for the number override."""
    env = app.env
    tags = env.domaindata.setdefault("thesis_numbers", {}).setdefault("tags", {})
    for node in doctree.findall(nodes.math_block):
        text = node.astext()
        m = TAG.search(text)
        if not m:
            continue
        if not node.get("ids"):
            logger.warning("\\tag{%s} on an unlabelled equation: give it a label", m.group(1),
                           location=node)
            continue
        new = TAG.sub("", text)
        node.children = [nodes.Text(new)]
        tags[node["ids"][0]] = tuple(m.group(1).split("."))


def book_section(docname: str) -> str | None:
    """The section prefix of a page's own figures (``book/ch4_3_experiments`` -> ``4.3``)."""
    for rx, repl in SECTION:
        m = rx.search(docname)
        if m:
            return m.group(1).upper() if repl is None else m.expand(repl)
    return None


def exercise_section(docname: str) -> tuple[str, ...] | None:
    """The section an exercise page practises (``exercises/ex_2_1_geometry`` -> ``('2', '1')``,
    ``exercises/ex_3_constraints`` -> ``('3',)``, ``exercises/ex_a_foundations`` -> ``('A',)``);
    ``None`` for other pages."""
    m = EXERCISE_PAGE.match(docname)
    if not m:
        return None
    return tuple(part.upper() for part in m.groups() if part is not None)


#: a section heading that carries a thesis section number: "3.2 Optimality criteria"
SECTION_HEADING = re.compile(r"^((?:[0-9]+|[A-Z])\.[0-9]+)\s")


def exercise_numbers(page_section: tuple[str, ...],
                     headings: list[str | None]) -> list[tuple[str, ...]]:
    """The numbers of a page's exercises: thesis section and place, ``(2, 1, 3)`` = 2.1.3.

    A page that practises one section (``ex_2_1_geometry``, section 2.1) numbers its exercises
    2.1.1, 2.1.2, ...; a page that practises a whole chapter or appendix (``ex_3_constraints``,
    ``ex_a_foundations``) numbers each exercise by the section heading above it ("3.2
    Optimality criteria" -> 3.2.1, 3.2.2, ...), so that every exercise number has the same
    form: section, then place. ``headings`` holds, for each exercise in page order, the title
    of the section it is in (or ``None``).
    """
    counts: dict[tuple[str, ...], int] = {}
    out = []
    for heading in headings:
        section = page_section
        m = SECTION_HEADING.match(heading or "")
        if len(page_section) == 1 and m and m.group(1).split(".")[0] == page_section[0]:
            section = tuple(m.group(1).split("."))
        counts[section] = counts.get(section, 0) + 1
        out.append((*section, str(counts[section])))
    return out


def _section_title(node: nodes.Node) -> str | None:
    n = node.parent
    while n is not None and not isinstance(n, nodes.section):
        n = n.parent
    if n is None or not len(n) or not isinstance(n[0], nodes.title):
        return None
    return n[0].astext()


def restore_sphinx_numbers(app: Sphinx, env: BuildEnvironment) -> list[str]:
    """Before Sphinx numbers again: put back the numbers Sphinx gave last time.

    Sphinx's toctree collector renumbers every build and marks a page outdated when its
    numbers differ from the stored ones; the stored ones are the thesis' (put in by
    :func:`override_numbers`), so without this every page with a thesis number was written
    again by every build, changed or not. With Sphinx's own last numbers in place, only a page
    whose numbering really changed is."""
    native = getattr(env, "thesis_native_fignumbers", None)
    if native is not None:
        env.toc_fignumbers = copy.deepcopy(native)
    return []


def override_numbers(app: Sphinx, env: BuildEnvironment) -> list[str]:
    """After Sphinx numbered everything, put the thesis numbers in place, and give the book's
    own figures their section-and-letter numbers."""
    env.thesis_native_fignumbers = copy.deepcopy(env.toc_fignumbers)
    tags = env.domaindata.get("thesis_numbers", {}).get("tags", {})
    for docname, by_type in env.toc_fignumbers.items():
        for figtype, numbers in list(by_type.items()):
            if figtype in SKIP_TYPES:
                continue
            if figtype == "exercise":
                section = exercise_section(docname)
                if section is not None:
                    # Sphinx numbered them in page order
                    ids = sorted(numbers, key=numbers.get)
                    doctree = env.get_doctree(docname)
                    headings = [_section_title(doctree.ids[i]) if i in doctree.ids else None
                                for i in ids]
                    for node_id, number in zip(ids, exercise_numbers(section, headings)):
                        numbers[node_id] = number
                continue
            own = []
            for node_id in list(numbers):
                number = tags.get(node_id) or thesis_number(node_id)
                if number is not None:
                    numbers[node_id] = number
                    if figtype == "figure" and LABEL.search(node_id).group(1).lower() == "tab":
                        # a glued table shown in a figure: numbered as a table as well
                        # (tables_as_tables turns the figure into a table when writing)
                        by_type.setdefault("table", {})[node_id] = number
                elif figtype == "figure":
                    own.append(node_id)
                elif figtype == "displaymath":
                    logger.warning(
                        "equation %s in %s has no thesis label (eq-2-28) and no \\tag: "
                        "drop the label or give it one", node_id, docname)
            section = book_section(docname)
            if own and section is None:
                logger.warning("figures %s in %s: the page has no section for the book's own "
                               "figure numbers (see thesis_numbers.SECTION)", own, docname)
            elif own:
                own.sort(key=lambda i: numbers[i])           # Sphinx numbered in page order
                for k, node_id in enumerate(own):
                    numbers[node_id] = (f"{section}{'abcdefghijklmnopqrstuvwxyz'[k]}",)
    return []


def tables_as_tables(app: Sphinx, doctree: nodes.document, docname: str) -> None:
    """A thesis table (``tab-B-1``) glued as a figure (``{glue:figure}`` of a Markdown table)
    becomes a table whose title is the caption, so that it reads "Table B.1", not "Figure B.1"."""
    for fig in list(doctree.findall(nodes.figure)):
        ids = fig.get("ids", [])
        if not any((m := LABEL.search(i)) and m.group(1).lower() == "tab" for i in ids):
            continue
        table = next(iter(fig.findall(nodes.table)), None)
        caption = next(iter(fig.findall(nodes.caption)), None)
        if table is None:
            continue
        new = table.deepcopy()
        new["ids"] = list(ids) + [i for i in new.get("ids", []) if i not in ids]
        new["classes"] = list(new.get("classes", [])) + ["thesis-table"]
        if caption is not None:
            title = nodes.title("", "", *[c.deepcopy() for c in caption.children])
            new.insert(0, title)
        fig.replace_self(new)


def check_config(app: Sphinx, config: Any) -> None:
    if not (config.numfig and config.math_numfig):
        logger.warning("thesis_numbers needs numfig and math_numfig enabled")


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("config-inited", check_config)
    app.connect("doctree-read", take_tags)
    # after TocTreeCollector.assign_figure_numbers (connected at the default priority 500)
    app.connect("env-get-updated", restore_sphinx_numbers, priority=100)
    app.connect("env-get-updated", override_numbers, priority=900)
    app.connect("doctree-resolved", tables_as_tables)
    return {"version": "1.0", "parallel_read_safe": False, "parallel_write_safe": True,
            "env_version": 1}
