"""The book's own tooling: what the chapters call to publish a figure or a number, to show
progress, and to find the repository. Nothing computational imports this module.

A chapter is read twice -- by Sphinx for the site and the PDF, and by jupyterlab-myst when a
student reruns it (``make lab``) -- and shows the same in both:

* :func:`glue_figure` glues a figure for the site's ``{figure}`` directive (with ``:name:``,
  no image) and shows it in the cell's own output for JupyterLab;
* :func:`glue_text` glues the values the text shows with ``{eval}`` (a name the chapter binds,
  or ``glued["key"]`` for a key made in a loop, :data:`glued`); JupyterLab evaluates the same
  expression in the kernel (``book/_ext/shared_forms.py`` is the site's side);
* :func:`progress` shows how far a long loop is, in a notebook;
* :func:`repository_root` finds the repository's files from a chapter, wherever it runs.
"""

from __future__ import annotations

import os
import pathlib
from collections.abc import Iterable, Iterator, Sized
from typing import TypeVar

import matplotlib.pyplot as plt

__all__ = ["glue_figure", "glue_text", "glued", "progress", "repository_root"]

T = TypeVar("T")


def glue_figure(name: str, figure) -> None:
    """Glue a figure of the book under ``name`` and show it in the cell's own output.

    ``figure`` is a matplotlib figure or an :class:`~worldmodel.plotting.Explorer` (checked by
    :func:`~worldmodel.plotting.check_figure`, so the build fails on an unreadable one), or a rich display object
    such as ``IPython.display.Markdown`` (a table shown as a numbered figure).

    The chapter's ``{figure}`` directive with ``:name: <name>`` and no image pastes the glued
    output on the site (``book/_ext/shared_forms.py``). Rerun in Jupyter, the cell shows the
    figure itself: a static figure as its image, an explorer as its live widget. The site
    shows a figure once, where the directive is: the chapters tag a figure cell
    ``remove-output`` (``tests/book`` checks that such a cell outputs nothing else). The
    matplotlib figure is closed afterwards, so that the inline backend does not show it a
    second time."""
    from IPython.display import display
    from myst_nb import glue

    from worldmodel.plotting import _WIDGET_VIEW, Explorer, check_figure

    is_display_object = any(hasattr(figure, f"_repr_{kind}_")
                            for kind in ("markdown", "html", "latex"))
    if not (is_display_object and not isinstance(figure, (plt.Figure, Explorer))):
        check_figure(figure, name)
    glue(name, figure, display=False)
    if isinstance(figure, Explorer):
        view = figure._repr_mimebundle_(include={_WIDGET_VIEW, "text/plain"})
        if _WIDGET_VIEW in view:  # ipywidgets installed
            display(view, raw=True)
        else:
            display(figure)
    else:
        display(figure)
    if isinstance(figure, plt.Figure):
        plt.close(figure)


#: every value :func:`glue_text` glued in this kernel, by key: the text's
#: ``{eval}`glued["key"]``` reads a value whose key a loop made (``f"err_{mode}"``)
glued: dict[str, object] = {}


def glue_text(**values: object) -> None:
    """Glue each value under its keyword, for the text's ``{eval}`` roles on the site.

    Either the chapter binds the same name at top level (``ratio = f"{r:.1f}"`` then
    ``glue_text(ratio=ratio)``, and the text says ``{eval}`ratio```), or the key is made in a
    loop (``glue_text(**{f"err_{mode}": e})``) and the text reads it from the registry
    :data:`glued` (``{eval}`glued["err_global"]```). In JupyterLab, jupyterlab-myst evaluates
    the expression in the kernel; on the site, ``book/_ext/shared_forms.py`` evaluates it
    against what was glued here. A string shows without its quotes in both, so a value is best
    formatted where it is computed."""
    from myst_nb import glue

    for key, value in values.items():
        glued[key] = value
        glue(key, value, display=False)


def repository_root() -> pathlib.Path:
    """The book's repository (the directory holding ``_toc.yml``), for a chapter that reads
    the repository's files (the recorded studies, the tests it indexes).

    Found from the working directory upwards -- a chapter runs in ``book/``, its JupyterLab
    copy in ``notebooks/book/`` -- and else from this package's own location (an editable
    install, ``src/worldmodel``). Raises ``FileNotFoundError`` outside a checkout."""
    here = pathlib.Path.cwd().resolve()
    package = pathlib.Path(__file__).resolve().parent
    for start in (here, package):
        for p in (start, *start.parents):
            if (p / "_toc.yml").is_file() and (p / "src" / "worldmodel").is_dir():
                return p
    raise FileNotFoundError(
        f"no book repository (a directory with _toc.yml and src/worldmodel) above {here} "
        f"or {package}")



def _in_kernel() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def progress(items: Iterable[T], what: str, *, total: int | None = None,
             min_items: int = 2) -> Iterator[T]:
    """``items``, one by one, with a progress bar in a notebook ("what: 3 of 20").

    For a loop of a chapter that takes more than a few seconds (seeds of an experiment, the
    positions an interactive figure precomputes). Outside a Jupyter kernel, while the book is
    built (``WORLDMODEL_BOOK_BUILD`` set, as `make book` does: the site has no use for a
    bar), with fewer than ``min_items`` items, or without ipywidgets, it only passes ``items``
    through. The bar ends as "what: 20 of 20" (no times: a rerun shows the same)."""
    n = total if total is not None else (len(items) if isinstance(items, Sized) else None)
    bar = None
    if (n is not None and n >= min_items and _in_kernel()
            and not os.environ.get("WORLDMODEL_BOOK_BUILD")):
        try:
            import ipywidgets as widgets
            from IPython.display import display
        except ImportError:
            pass
        else:
            bar = widgets.IntProgress(value=0, min=0, max=n, description=f"{what}: 0 of {n}",
                                      style={"description_width": "initial"},
                                      layout=widgets.Layout(width="28em"))
            display(bar)
    for k, item in enumerate(items, start=1):
        yield item
        if bar is not None:
            bar.value = k
            bar.description = f"{what}: {k} of {n}"
    if bar is not None:
        bar.bar_style = "success"
