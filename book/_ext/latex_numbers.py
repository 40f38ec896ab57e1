"""Sphinx extension: the PDF edition (LaTeX builder) shows the thesis' numbers too.

``thesis_numbers`` replaces the numbers Sphinx assigns (``env.toc_fignumbers``) by the thesis'
numbers, and every HTML page prints them. The LaTeX writer does not print those numbers: it
writes ``\\label``/``\\ref`` pairs and lets LaTeX count, so equations, figures and tables would
come out as (14.3), Figure 14.2 -- LaTeX's counters per LaTeX chapter. This extension makes
the LaTeX output carry the numbers of ``env.toc_fignumbers``:

* a numbered displayed equation gets ``\\tag{2.28}`` (amsmath: its ``\\label`` and every
  ``{eq}`` reference, ``(\\ref{...})``, then read "2.28");
* a numbered figure sets ``\\thefigure`` to its number inside its float, a numbered table
  ``\\thetable`` around the table (the caption, the list of figures and ``\\ref`` agree);
* a ``{numref}`` reference prints the number Sphinx resolved (the thesis number) instead of
  ``\\ref`` to LaTeX's counter; sphinx-proof's ``{prf:ref}`` already prints its number;
* every exercise gets the ``\\label`` that ``{ref}`` points at (sphinx-exercise writes only
  ``exercise:<label>``, which the reference does not use; sphinx-proof's own labels are the
  ones ``{prf:ref}`` uses).

It also sets what the PDF build needs from the toolchain: Sphinx's ``manual`` class instead
of sphinx-jupyterbook-latex's ``jupyterBook`` class (which loads ``bbm.sty``, found only in
Debian's 1.4 GB ``texlive-fonts-extra``, and tikz/pgfplots, which the book never uses; the two
environments of that class the cells need are defined in :data:`PREAMBLE`), ``makeindex``
instead of ``xindy`` (the book has no index entries), no domain index (sphinx-proof's lists
raw labels), no ``ucharclasses``, no LaTeX section numbers (the headings carry the thesis'
numbers). Only the LaTeX builder is affected.
"""

from __future__ import annotations

from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.config import Config
from sphinx.util import logging
from sphinx.writers.latex import LaTeXTranslator

logger = logging.getLogger(__name__)

#: a figure's float and a table's caption use these counters
COUNTER = {"figure": r"\thefigure", "table": r"\thetable"}


def _number(env: Any, docname: str | None, figtype: str, node_id: str) -> str | None:
    """The number ``thesis_numbers`` (or Sphinx) gave ``node_id`` in ``docname``, as text."""
    if not docname:
        return None
    number = env.toc_fignumbers.get(docname, {}).get(figtype, {}).get(node_id)
    return ".".join(map(str, number)) if number else None


def _source(node: nodes.Node) -> str | None:
    """The document a node of the assembled LaTeX doctree came from (its own ``docname``,
    else that of the ``start_of_file`` node the LaTeX builder wraps each document in)."""
    while node is not None:
        if isinstance(node, nodes.Element) and node.get("docname"):
            return node["docname"]
        node = node.parent
    return None


def _docname(translator: LaTeXTranslator, node: nodes.Node) -> str | None:
    return _source(node) or (translator.curfilestack[-1] if translator.curfilestack else None)


class ThesisLaTeXTranslator(LaTeXTranslator):
    """The LaTeX writer with the thesis' numbers written into the output."""

    # -- equations: \tag{2.28}
    def visit_math_block(self, node: nodes.Element) -> None:
        number = None
        if node.get("label") and node.get("ids"):
            number = _number(self.builder.env, node.get("docname"), "displaymath",
                             node["ids"][0])
        if number is None or node.get("nowrap"):
            super().visit_math_block(node)
            return
        from sphinx.util.math import wrap_displaymath

        label = f"equation:{node['docname']}:{node['label']}"
        text = wrap_displaymath(node.astext(), label, self.config.math_number_all)
        labeldef = r"\label{%s}" % label
        self.body.append(text.replace(labeldef, labeldef + r"\tag{%s}" % number, 1))
        raise nodes.SkipNode

    # -- figures: \thefigure inside the float
    def visit_caption(self, node: nodes.Element) -> None:
        parent = node.parent
        if isinstance(parent, nodes.figure) and parent.get("ids"):
            number = _number(self.builder.env, _docname(self, parent), "figure",
                             parent["ids"][0])
            if number is not None:
                self.body.append(r"\renewcommand{\thefigure}{%s}" % self.encode(number))
        super().visit_caption(node)

    # -- tables: \thetable around the table
    def visit_table(self, node: nodes.Element) -> None:
        number = None
        if node.get("ids"):
            number = _number(self.builder.env, _docname(self, node), "table", node["ids"][0])
        node["latex_numbers_group"] = number is not None
        if number is not None:
            self.body.append(r"\begingroup\renewcommand{\thetable}{%s}" % self.encode(number))
        super().visit_table(node)

    def depart_table(self, node: nodes.Element) -> None:
        super().depart_table(node)
        if node.get("latex_numbers_group"):
            self.body.append(r"\endgroup" + "\n")

    # -- {numref}: the number Sphinx resolved, not LaTeX's counter
    def visit_number_reference(self, node: nodes.Element) -> None:
        if node.get("refid"):
            target = self.curfilestack[-1] + ":" + node["refid"]
        else:
            target = node.get("refuri", "")[1:].replace("#", ":")
        text = self.encode(node.astext())
        self.body.append(r"\hyperref[%s]{%s}" % (self.idescape(target), text))
        raise nodes.SkipNode


def _add_labels(app: Sphinx, doctree: nodes.document, docname: str) -> None:
    """Give exercise nodes the label Sphinx's ``{ref}`` points at."""
    if app.builder.name != "latex":
        return
    # (sphinx-exercise labels a solution as {docname}:{label} itself)
    kinds = ("exercise_node", "exercise_enumerable_node")
    for node in list(doctree.findall(nodes.Element)):
        if type(node).__name__ not in kinds or not node.get("ids"):
            continue
        doc = _source(node) or docname
        labels = "".join(r"\phantomsection\label{\detokenize{%s:%s}}" % (doc, i)
                         for i in node["ids"])
        # before the node: the admonition's title is the argument right after its \begin
        node.parent.insert(node.parent.index(node), nodes.raw("", labels, format="latex"))


#: what the ``jupyterBook`` class defines and the cells' LaTeX uses: the frames of code cell
#: inputs and outputs (without its bbm, tikz and pgfplots)
PREAMBLE = r"""
% Start of book/_ext/latex_numbers.py %
\usepackage[strict]{changepage}
% the headings carry the thesis' numbers ("2.2.3 Objects higher than the horizon"):
% LaTeX numbers no chapter or section of its own
\setcounter{secnumdepth}{-1}
% the math font in the preamble, not at \begin{document} (unicode-math's default): setting it
% turns the catcode of non-ASCII math letters (β, ε) from 11 to 12, and after the .aux has been
% read every label whose caption holds one would look changed -- a rerun request forever
\setmathfont{Latin Modern Math}
% unicode-math maps \setminus to U+29F5, which Latin Modern Math lacks
\AtBeginDocument{\renewcommand{\setminus}{\mathbin{\backslash}}}
\definecolor{CodeBlockInputBorderColor}{RGB}{204,204,204}
\definecolor{CodeBlockInputColor}{RGB}{247,247,247}
\definecolor{CodeBlockOutputBorderColor}{RGB}{247,247,247}
\definecolor{CodeBlockOutputColor}{RGB}{252,252,252}
\newenvironment{sphinxVerbatimInput}
  {\colorlet{VerbatimBorderColor}{CodeBlockInputBorderColor}%
   \colorlet{VerbatimColor}{CodeBlockInputColor}%
   \begin{adjustwidth}{5pt}{}}
  {\end{adjustwidth}}
\newenvironment{sphinxVerbatimOutput}
  {\colorlet{VerbatimBorderColor}{CodeBlockOutputBorderColor}%
   \colorlet{VerbatimColor}{CodeBlockOutputColor}%
   \begin{adjustwidth}{20pt}{}}
  {\end{adjustwidth}}
% names in running text break after their underscores (the package page's thesis index lists
% test functions such as test_bad_input_is_refused_by_name): no line runs into the margin
\AtBeginDocument{\DeclareRobustCommand{\_}{\textunderscore\allowbreak}}
% End of book/_ext/latex_numbers.py %
"""


def configure(app: Sphinx, config: Config) -> None:
    """After sphinx-jupyterbook-latex set its LaTeX options: the ones this book needs."""
    config["latex_theme"] = "manual"
    config["latex_use_xindy"] = False
    # sphinx-proof's domain index lists raw labels ("alg-1 (book/ch3_constraints)"): not a
    # reader's index; the list of figures and the contents remain
    config["latex_domain_indices"] = False
    elements = config["latex_elements"]
    # ucharclasses (Greek text in a font of its own) is not needed with FreeSerif, which has
    # the Greek letters, and it makes every label whose caption holds one (β, ε) "change"
    # between the reading and the writing of the .aux, so that LaTeX always asks for a rerun
    preamble = elements.get("preamble", "").replace(r"\usepackage[Latin,Greek]{ucharclasses}", "")
    elements["preamble"] = preamble + PREAMBLE + math_macros_latex(config)


def math_macros(config: Config) -> dict[str, str]:
    """The book's math macros (``mathjax3_config.tex.macros`` in _config.yml): name -> body."""
    mj = config["mathjax3_config"] or {}
    return dict((mj.get("tex") or {}).get("macros") or {})


def math_macros_latex(config: Config) -> str:
    r"""The same macros for LaTeX: ``\providecommand{\Amb}{\operatorname{Amb}}`` each."""
    lines = [r"\providecommand{\%s}{%s}" % (name, body)
             for name, body in sorted(math_macros(config).items())]
    return "% the book's math macros (_config.yml)\n" + "\n".join(lines) + "\n"


def setup(app: Sphinx) -> dict[str, Any]:
    app.set_translator("latex", ThesisLaTeXTranslator, override=True)
    # sphinx-jupyterbook-latex sets latex_theme at the default priority (500)
    app.connect("config-inited", configure, priority=900)
    app.connect("doctree-resolved", _add_labels)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
