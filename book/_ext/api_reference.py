"""Sphinx extension: the API reference pages, generated from the installed package's docstrings.

``book/api/<part>.md`` holds one directive, ``{api-modules} worldmodel.<part>``: it lists the
part's modules as the package has them at build time (:mod:`pkgutil`, private modules left
out) and documents each with ``automodule`` (``:members:`` by the module's ``__all__``), so the
reference cannot drift from the code (in the web edition; the PDF says where to find it).
The docstrings are numpydoc (``numpydoc`` renders their
Parameters / Returns / Raises sections).

The docstrings cite the thesis as the chapters do -- "(2.28)", "Figure 3.2", "Algorithm 2",
"Theorem 3.3.1" -- and this extension makes each citation of an item the book holds a link to
it (``autodoc-process-docstring``): ``:eq:``, ``:numref:`` and ``:prf:ref:`` with the thesis'
number as the text. Items the book does not label stay plain text.
"""

from __future__ import annotations

import importlib
import pathlib
import pkgutil
import re
from typing import Any

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

ROOT = pathlib.Path(__file__).resolve().parents[2]
ITEM = r"(?:(?:eq|fig|tab)-(?:[1-4]|A|B)-\d+|(?:def|thm|cor)-\d-\d-\d|alg-\d)"
LABEL_RES = [re.compile(rf"^\(({ITEM})\)=\s*$", re.M),
             re.compile(rf"^:(?:label|name): ({ITEM})\s*$", re.M),
             re.compile(rf"^\$\$ \(({ITEM})\)\s*$", re.M)]
NUM = r"(?:[1-4]|A|B)\.\d+"


def held_labels(root: pathlib.Path = ROOT) -> set[str]:
    """The thesis items the book labels (in its chapters and exercises)."""
    out: set[str] = set()
    for md in [*root.glob("book/*.md"), *root.glob("exercises/*.md")]:
        text = md.read_text(encoding="utf-8")
        for rx in LABEL_RES:
            out.update(rx.findall(text))
    return out


def public_modules(package: str) -> list[str]:
    """``package`` and its public modules, in the package's order (walk order, sorted)."""
    pkg = importlib.import_module(package)
    names = [package]
    if hasattr(pkg, "__path__"):
        names += sorted(info.name for info in pkgutil.walk_packages(pkg.__path__, package + ".")
                        if not any(p.startswith("_") for p in info.name.split(".")))
    return names


#: the options of every documented module: its members by its ``__all__``, in source order
MEMBER_OPTIONS = ["   :members:", "   :undoc-members:", "   :member-order: bysource"]


def api_page_lines(package: str) -> list[str]:
    """The MyST text of the API page of ``package``: what ``{api-modules}`` expands to.

    A package gets its docstring (``:no-members:``: its names are its modules') and then one
    section per public module with that module's members. A plain module (``worldmodel.plotting``,
    no ``__path__``) is its own only module: its docstring and its members, in one block.
    """
    names = public_modules(package)
    if len(names) == 1 and not hasattr(importlib.import_module(package), "__path__"):
        return ["```{eval-rst}", ".. automodule:: " + package, *MEMBER_OPTIONS, "```", ""]
    # MyST markdown (the pages are MyST): each module a section, its reference by autodoc
    lines = ["```{eval-rst}", ".. automodule:: " + package, "   :no-members:", "```", ""]
    for name in names[1:]:
        lines += [f"## `{name}`", "", "```{eval-rst}", ".. automodule:: " + name,
                  *MEMBER_OPTIONS, "```", ""]
    return lines


class ApiModules(SphinxDirective):
    """``{api-modules} worldmodel.core``: the part's docstring, then one section per module."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        package = self.arguments[0]
        if self.env.app.builder.format != "html":
            # the PDF edition is the book; the reference of every parameter is the web's
            para = nodes.paragraph(text=f"The reference of {package}, generated from its "
                                        "docstrings, is part of the web edition of the book.")
            return [para]
        lines = api_page_lines(package)
        node = nodes.section()
        node.document = self.state.document
        nested_parse_with_titles(self.state, StringList(lines, source=self.get_source_info()[0]),
                                 node)
        return node.children


#: the mentions of thesis items in prose (as tests/site/test_reading.py finds them): a word,
#: then one number or a list ("figs. 2.1, 2.7", "algorithms 4 and 5", "tables B.1-B.3")
_LIST = rf"(?:{NUM}|\d\.\d\.\d|\d)(?:\s*(?:,|and|–|-|or)\s*(?:{NUM}|\d\.\d\.\d|\d))*"
MENTIONS = [
    ("fig", re.compile(rf"\b([Ff]ig(?:ure|s?\.|ures)\s+)({_LIST})")),
    ("tab", re.compile(rf"\b([Tt]ables?\s+)({_LIST})")),
    ("alg", re.compile(rf"\b([Aa]lgorithms?\s+)({_LIST})")),
    ("def", re.compile(rf"\b((?:Definition|Def\.)\s+)({_LIST})")),
    ("thm", re.compile(rf"\b((?:Theorem|Satz)\s+)({_LIST})")),
    ("cor", re.compile(rf"\b((?:Corollary|Korollar)\s+)({_LIST})")),
]
_NUMBER = re.compile(rf"{NUM}|\d\.\d\.\d|\b\d\b")


def _link(labels: set[str]):
    def eq(m: re.Match) -> str:
        item = f"eq-{m[1].replace('.', '-')}"
        return f":eq:`{item}`" if item in labels else m[0]

    def numbers(kind: str):
        def one(n: re.Match) -> str:
            item = f"{kind}-{n[0].replace('.', '-')}"
            if item not in labels:
                return n[0]
            if kind in ("fig", "tab"):
                return f":numref:`%s <{item}>`"           # shows the number, a link
            return f":prf:ref:`{n[0]} <{item}>`"

        def sub(m: re.Match) -> str:
            return m[1] + _NUMBER.sub(one, m[2])
        return sub

    rules = [(re.compile(rf"(?<![`\w])\(({NUM})\)"), eq)]
    rules += [(rx, numbers(kind)) for kind, rx in MENTIONS]
    literal = re.compile(r"(``.*?``|:[\w:]+:`[^`]*`|`[^`]*`)", re.S)

    def link(text: str) -> str:
        parts = literal.split(text)
        for i in range(0, len(parts), 2):          # outside literals, roles and math
            for rx, sub in rules:
                parts[i] = rx.sub(sub, parts[i])
        return "".join(parts)
    return link


def link_thesis_items(app: Sphinx, what: str, name: str, obj: Any, options: Any,
                      lines: list[str]) -> None:
    """Link the thesis items a docstring cites -- in its prose, not in math, code examples,
    section titles or simple tables (where a longer text would break the layout). A mention
    may run over a line break ("figs.\\n2.1"): the lines of a paragraph are linked together."""
    link = _LINK[0]
    rule = re.compile(r"^\s*([=\-~^\"'`#*+]{3,})\s*$")
    skip = [False] * len(lines)
    in_math = in_table = False
    for i, line in enumerate(lines):
        stripped = line.strip()
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if stripped.startswith("=" * 3) and set(stripped) <= {"=", " "}:
            in_table = not in_table if not in_table else not (nxt.strip() == "")
            skip[i] = True
            continue
        if stripped.startswith(".. math::"):
            in_math = True
            skip[i] = True
            continue
        if in_math and stripped and not line.startswith((" ", "\t")):
            in_math = False
        skip[i] = (in_math or in_table or stripped.startswith(">>>") or bool(rule.match(line))
                   or bool(stripped and rule.match(nxt)))
    i = 0
    while i < len(lines):                         # runs of linkable lines, up to a blank one
        if skip[i] or not lines[i].strip():
            i += 1
            continue
        j = i
        while j < len(lines) and not skip[j] and lines[j].strip():
            j += 1
        joined = link("\n".join(lines[i:j])).split("\n")
        lines[i:j] = joined
        i = j


#: the linker of this build (a closure: not kept in the pickled environment)
_LINK: list = []


def always_reread(app: Sphinx, env: Any, added: set[str], changed: set[str],
                  removed: set[str]) -> list[str]:
    """The reference pages are read afresh when the builder's format changed since they were
    last read: what they hold depends on it (HTML: the reference; LaTeX: one sentence), and
    the HTML and LaTeX builds share one doctree cache, so a page read for one would otherwise
    be reused by the other. The format they were read for is kept in the environment (a
    second HTML build reads none of them; the Makefile empties the cache when src/ changed)."""
    fmt = app.builder.format
    if getattr(env, "worldmodel_api_format", None) == fmt:
        return []
    env.worldmodel_api_format = fmt
    return [d for d in env.found_docs if d.startswith("book/api/") and d != "book/api/index"]


def builder_inited(app: Sphinx) -> None:
    _LINK[:] = [_link(held_labels())]


#: references outside the package the book does not link (no network: no intersphinx)
EXTERNAL = re.compile(r"^~?(numpy|scipy|codac|matplotlib|time|itertools|math|typing|"
                      r"collections|dataclasses|pathlib|json|io|ipywidgets|IPython|cv2|numba|"
                      r"myst_nb|np)\b")


def _exists(target: str, module: str | None) -> bool:
    """True if ``target`` (dotted, or a name in ``module``) is an attribute of a package
    module or class."""
    for base in ([module] if module else []) + [""]:
        full = f"{base}.{target}" if base else target
        parts = full.split(".")
        for cut in range(len(parts) - 1, 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:cut]))
            except ImportError:
                continue
            try:
                for attr in parts[cut:]:
                    obj = getattr(obj, attr)
            except AttributeError:
                break
            return True
    return False


def resolve_short_names(app: Sphinx, env: Any, node: Any, contnode: nodes.Node):
    """A docstring's ``:class:`BoxUnion``` where the name lives in another module of the
    package: resolve it by its unique suffix (the package's own objects only, nearest module
    first); a name outside the package renders as code, unlinked, without a warning."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip("~.")
    if EXTERNAL.match(target):
        return contnode
    py = env.get_domain("py")
    matches = [(name, obj) for name, obj in py.objects.items()
               if name.startswith("worldmodel.") and (name == target or name.endswith("." + target))]
    if not matches and target.startswith("worldmodel.") and "." in target:
        # a name re-exported by a package: worldmodel.book.glue_figure is documented as
        # worldmodel.book.glue.glue_figure
        prefix, last = target.rsplit(".", 1)
        matches = [(name, obj) for name, obj in py.objects.items()
                   if name.startswith(prefix + ".") and name.endswith("." + last)]
    if not matches:
        # a module constant outside __all__ (documented in its module's source): shown as
        # code, not linked -- if it exists; else the warning stands
        return contnode if _exists(target, node.get("py:module")) else None
    here = node.get("py:module") or ""
    # nearest first: the longest common module prefix with the referring module
    def nearness(match):
        common = 0
        for a, b in zip(match[0].split("."), here.split(".")):
            if a != b:
                break
            common += 1
        return (-common, len(match[0]))
    name, obj = sorted(matches, key=nearness)[0]
    from sphinx.util.nodes import make_refnode
    return make_refnode(app.builder, node["refdoc"], obj.docname, obj.node_id, contnode, name)


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("missing-reference", resolve_short_names)
    app.add_directive("api-modules", ApiModules)
    app.connect("builder-inited", builder_inited)
    app.connect("env-get-outdated", always_reread)
    # after numpydoc (priority 500) has turned the sections into reST
    app.connect("autodoc-process-docstring", link_thesis_items, priority=600)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
