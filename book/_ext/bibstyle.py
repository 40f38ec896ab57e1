"""The bibliography's style: author-year labels, titles as written, the thesis' own type.

sphinxcontrib-bibtex formats the list with a pybtex style. Pybtex's ``plain`` style numbers
the entries ([1]-[10]) although the text cites author-year, turns every title into sentence
case ("Ein anderes modell der welt"), and calls every ``@mastersthesis`` a "Master's thesis".
This extension registers the style ``worldmodel`` (selected in ``_config.yml`` with
``bibtex_default_style``): the label of an entry is its author-year citation ("Mellmann 2011",
"Göhring et al. 2009"), titles keep the capitalisation of the .bib file (German nouns stay
capitalised), and a thesis is described by its ``type`` field (a *Diplomarbeit*) when it has
one.
"""

from __future__ import annotations

from pybtex.plugin import register_plugin
from pybtex.style.formatting import toplevel
from pybtex.style.formatting.plain import Style as PlainStyle
from pybtex.style.formatting.unsrt import date
from pybtex.style.labels import BaseLabelStyle
from pybtex.style.template import field, first_of, optional, optional_field, sentence


def _last(person) -> str:
    """The last name(s) as plain text (LaTeX accents decoded: G{\\"o}hring -> Göhring)."""
    return " ".join(n.render_as("text") for n in person.rich_last_names)


class AuthorYearLabels(BaseLabelStyle):
    """``Last year``, ``Last and Last year``, ``Last et al. year``; a, b, ... for clashes."""

    def format_labels(self, sorted_entries):
        labels = []
        for entry in sorted_entries:
            people = entry.persons.get("author") or entry.persons.get("editor") or []
            names = [_last(p) for p in people]
            if not names:
                who = entry.fields.get("title", entry.key)[:20]
            elif len(names) == 1:
                who = names[0]
            elif len(names) == 2:
                who = f"{names[0]} and {names[1]}"
            else:
                who = f"{names[0]} et al."
            labels.append(f"{who} {entry.fields.get('year', 'n.d.')}")
        seen: dict[str, int] = {}
        for lab in labels:
            seen[lab] = seen.get(lab, 0) + 1
        count: dict[str, int] = {}
        out = []
        for lab in labels:
            if seen[lab] > 1:
                count[lab] = count.get(lab, 0) + 1
                out.append(lab + "abcdefghijklmnopqrstuvwxyz"[count[lab] - 1])
            else:
                out.append(lab)
        yield from out


class WorldmodelStyle(PlainStyle):
    """pybtex's plain style with author-year labels, titles as written and thesis types."""

    default_label_style = "authoryear"

    def format_title(self, e, which_field, as_sentence=True):
        title = field(which_field)
        return sentence[title] if as_sentence else title

    def get_mastersthesis_template(self, e):
        return toplevel[
            sentence[self.format_names("author")],
            self.format_title(e, "title"),
            sentence[
                first_of[optional[field("type")], "Master's thesis"],
                field("school"),
                optional_field("address"),
                date,
            ],
            sentence[optional_field("note")],
            self.format_web_refs(e),
        ]


def setup(app):
    register_plugin("pybtex.style.labels", "authoryear", AuthorYearLabels)
    register_plugin("pybtex.style.formatting", "worldmodel", WorldmodelStyle)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
