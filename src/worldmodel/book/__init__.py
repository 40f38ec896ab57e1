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
* :func:`repository_root` finds the repository's files from a chapter, wherever it runs;
* :func:`explorer` and :class:`Slider` make an interactive figure (:mod:`.interactive`), and
  :func:`check_figure` / :func:`readability` check that a figure reads at the site's size
  (:mod:`.figure_check`).

Modules: :mod:`.glue` (glue_figure, glue_text, glued, repository_root), :mod:`.interactive`,
:mod:`.figure_check`, :mod:`.progress`. This subpackage sits on top: it imports
:mod:`worldmodel.plotting`, nothing imports it but the chapters.
"""

from worldmodel.book.figure_check import (
    COLUMN_PX, MIN_PANEL_PX, MIN_TEXT_PX, UNITS, Readability, check_figure, readability)
from worldmodel.book.glue import glue_figure, glue_text, glued, repository_root
from worldmodel.book.interactive import MAX_POSITIONS, WIDGET_VIEW_MIME, Explorer, Slider, explorer
from worldmodel.book.progress import progress

__all__ = ["glue_figure", "glue_text", "glued", "progress", "repository_root", "Slider",
           "Explorer", "explorer", "MAX_POSITIONS", "WIDGET_VIEW_MIME", "Readability",
           "readability", "check_figure", "COLUMN_PX", "MIN_TEXT_PX", "MIN_PANEL_PX", "UNITS"]
