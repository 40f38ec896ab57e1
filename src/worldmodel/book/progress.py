"""Progress bars for the chapters' long loops, in a notebook only."""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sized
from typing import TypeVar

__all__ = ["progress"]

T = TypeVar("T")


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
    through. The bar ends as "what: 20 of 20" (no times: a rerun shows the same).

    Parameters
    ----------
    items : Iterable
        The items to pass through, in their order.
    what : str
        What the items are, the bar's label ("what: 3 of 20").
    total : int or None, optional
        The number of items, for an iterable without a length; None (default) takes
        ``len(items)``, and without either no bar is shown.
    min_items : int, optional
        The fewest items for which a bar is shown (default 2).

    Yields
    ------
    item : object
        Each item of ``items``, unchanged.
    """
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
