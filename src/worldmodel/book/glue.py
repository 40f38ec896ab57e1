"""Publishing a figure or a number of a chapter: glued for the site, shown in the notebook."""

from __future__ import annotations

import pathlib

import matplotlib.pyplot as plt

from worldmodel.book.figure_check import check_figure
from worldmodel.book.interactive import WIDGET_VIEW_MIME, Explorer

__all__ = ["glue_figure", "glue_text", "glued", "repository_root"]


def glue_figure(name: str, figure) -> None:
    """Glue a figure of the book under ``name`` and show it in the cell's own output.

    ``figure`` is a matplotlib figure or an :class:`~worldmodel.book.interactive.Explorer`
    (checked by :func:`~worldmodel.book.figure_check.check_figure`, so the build fails on an
    unreadable one), or a rich display object such as ``IPython.display.Markdown`` (a table
    shown as a numbered figure).

    The chapter's ``{figure}`` directive with ``:name: <name>`` and no image pastes the glued
    output on the site (``book/_ext/shared_forms.py``). Rerun in Jupyter, the cell shows the
    figure itself: a static figure as its image, an explorer as its live widget. The site
    shows a figure once, where the directive is: the chapters tag a figure cell
    ``remove-output`` (``tests/book`` checks that such a cell outputs nothing else). The
    matplotlib figure is closed afterwards, so that the inline backend does not show it a
    second time.

    Parameters
    ----------
    name : str
        The key the figure is glued under, the ``:name:`` of the chapter's ``{figure}``
        directive.
    figure : matplotlib.figure.Figure or worldmodel.book.interactive.Explorer or object
        The figure, an explorer, or a rich display object (one with a ``_repr_markdown_``,
        ``_repr_html_`` or ``_repr_latex_`` method).

    Raises
    ------
    ValueError
        If ``figure`` is neither a display object nor a matplotlib figure or an explorer, or
        is not readable (:func:`~worldmodel.book.figure_check.check_figure`).
    """
    from IPython.display import display
    from myst_nb import glue

    is_display_object = any(hasattr(figure, f"_repr_{kind}_")
                            for kind in ("markdown", "html", "latex"))
    if not (is_display_object and not isinstance(figure, (plt.Figure, Explorer))):
        check_figure(figure, name)
    glue(name, figure, display=False)
    if isinstance(figure, Explorer):
        view = figure._repr_mimebundle_(include={WIDGET_VIEW_MIME, "text/plain"})
        if WIDGET_VIEW_MIME in view:  # ipywidgets installed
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
    formatted where it is computed.

    Parameters
    ----------
    **values : object
        The values to glue, each under its keyword; each is also stored in :data:`glued`.
    """
    from myst_nb import glue

    for key, value in values.items():
        glued[key] = value
        glue(key, value, display=False)


def repository_root() -> pathlib.Path:
    """The book's repository (the directory holding ``_toc.yml``).

    For a chapter that reads the repository's files (the recorded studies, the tests it
    indexes). Found from the working directory upwards -- a chapter runs in ``book/``, its
    JupyterLab copy in ``notebooks/book/`` -- and else from this package's own location (an
    editable install, ``src/worldmodel``). Raises ``FileNotFoundError`` outside a checkout.

    Returns
    -------
    root : pathlib.Path
        The first directory found that holds both ``_toc.yml`` and ``src/worldmodel``
        (resolved, absolute).

    Raises
    ------
    FileNotFoundError
        If no such directory is above the working directory or this package.
    """
    here = pathlib.Path.cwd().resolve()
    package = pathlib.Path(__file__).resolve().parent
    for start in (here, package):
        for p in (start, *start.parents):
            if (p / "_toc.yml").is_file() and (p / "src" / "worldmodel").is_dir():
                return p
    raise FileNotFoundError(
        f"no book repository (a directory with _toc.yml and src/worldmodel) above {here} "
        f"or {package}")
