"""Sphinx extension: small fixes to the pages the pinned toolchain writes.

* Sphinx 7.4.7 writes some inline scripts twice: ``StandaloneHTMLBuilder.prepare_writing``
  re-adds the registry's js files with ``filename=''`` instead of ``None``, which defeats its
  de-duplication, and sphinx-thebe's inline ``const THEBE_JS_URL = ...`` then throws
  "Identifier 'THEBE_JS_URL' has already been declared" on every page. We drop exact
  duplicates from each page's script list.
"""

from __future__ import annotations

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


def setup(app: Sphinx) -> dict[str, Any]:
    # late, after every extension has added its scripts for the page
    app.connect("html-page-context", dedupe_scripts, priority=999)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
