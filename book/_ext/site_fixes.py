"""Sphinx extension: small fixes to the pages the pinned toolchain writes.

* Sphinx 7.4.7 writes some inline scripts twice: ``StandaloneHTMLBuilder.prepare_writing``
  re-adds the registry's js files with ``filename=''`` instead of ``None``, which defeats its
  de-duplication, and sphinx-thebe's inline ``const THEBE_JS_URL = ...`` then throws
  "Identifier 'THEBE_JS_URL' has already been declared" on every page. We drop exact
  duplicates from each page's script list.
* The book's own style sheet, ``book/_web/static/worldmodel.css`` (wide displayed equations
  scroll instead of being cut off under their number), is added to every page.
* MyST-NB adds the ipywidgets state and JavaScript (``nb_ipywidgets_js``) to every page whose
  notebook created a widget. The book's interactive figures (``book.explorer``) render as
  kernel-free HTML on the site (``nb_mime_priority_overrides``), so a page may carry widget
  state without showing a single widget view: there the state and the widget scripts (the
  3.6 MB html-manager bundle, which would render nothing) are dropped.
"""

from __future__ import annotations

import pathlib
import posixpath
from typing import Any

from sphinx.application import Sphinx


def _key(js: Any) -> tuple:
    filename = getattr(js, "filename", js)
    attributes = getattr(js, "attributes", {}) or {}
    return (filename or "", tuple(sorted((k, str(v)) for k, v in attributes.items())))


def dedupe_scripts(app: Sphinx, pagename: str, templatename: str, context: dict, doctree: Any) -> None:
    scripts = context.get("script_files")
    if not scripts:
        return
    seen: set[tuple] = set()
    unique = []
    for js in scripts:
        key = _key(js)
        if key in seen:
            continue
        seen.add(key)
        unique.append(js)
    context["script_files"] = unique


WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"


def drop_unused_widget_scripts(app: Sphinx, pagename: str, templatename: str, context: dict,
                               doctree: Any) -> None:
    scripts = context.get("script_files")
    if not scripts or WIDGET_VIEW in context.get("body", ""):
        return
    # Sphinx stores a relative script path under _static/ ("_static/../vendor/...")
    widget_js = {f for path in getattr(app.config, "nb_ipywidgets_js", None) or {}
                 for f in (path, posixpath.join("_static", path))}

    def is_widget_script(js: Any) -> bool:
        attributes = getattr(js, "attributes", {}) or {}
        return attributes.get("type") == WIDGET_STATE or getattr(js, "filename", js) in widget_js

    context["script_files"] = [js for js in scripts if not is_widget_script(js)]


#: the book's own style sheet (book/_web/worldmodel.css)
WEB = pathlib.Path(__file__).resolve().parents[1] / "_web"


def add_style(app: Sphinx) -> None:
    """Serve book/_web/worldmodel.css as _static/worldmodel.css on every page."""
    app.config.html_static_path.append(str(WEB / "static"))


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("builder-inited", add_style)
    app.add_css_file("worldmodel.css")
    # late, after every extension has added its scripts for the page
    app.connect("html-page-context", dedupe_scripts, priority=999)
    app.connect("html-page-context", drop_unused_widget_scripts, priority=999)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
