"""Sphinx extension: the book's repository address is one setting, and nothing pretends one.

``repository.url`` in ``_config.yml`` is the published repository of the book. While it is
empty (the book has not been published yet):

* the repository button and the launch buttons (Binder) do not appear -- they would point to
  an address that does not exist;
* sphinx-thebe writes no Thebe configuration into the pages: without one of its own it names
  another project's Binder repository (``binder-examples/jupyter-stacks-datascience``).

When the address is set, the repository button is shown and the launch buttons start the
book's own repository on Binder (``launch_buttons`` in ``_config.yml``). jupyter-book refuses a
repository button without an address, so ``_config.yml`` leaves ``use_repository_button``
off and this extension turns it on.
"""

from __future__ import annotations

from typing import Any

from sphinx.application import Sphinx
from sphinx.config import Config


def repository_url(config: Config) -> str:
    """The book's repository address from ``_config.yml`` (``""`` while unset)."""
    return str((config.html_theme_options or {}).get("repository_url") or "").strip()


def configure(app: Sphinx, config: Config) -> None:
    options = dict(config.html_theme_options or {})
    if repository_url(config):
        options["use_repository_button"] = True
    else:
        options["use_repository_button"] = False
        options["launch_buttons"] = {}
        options.pop("repository_url", None)
        # sphinx-thebe: no configuration in the pages, no Thebe script (its style sheet, which
        # every page links, is still copied by its builder-inited handler)
        import sphinx_thebe

        unwanted = {sphinx_thebe.init_thebe_core, sphinx_thebe.update_thebe_context}
        for listeners in app.events.listeners.values():
            for listener in list(listeners):
                if listener.handler in unwanted:
                    app.disconnect(listener.id)
    config.html_theme_options = options


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("config-inited", configure, priority=900)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
