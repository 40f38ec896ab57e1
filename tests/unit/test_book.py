"""worldmodel.book: publishing figures and values for both readers of a chapter, progress bars,
the repository's root."""

from __future__ import annotations

import pathlib

import matplotlib.pyplot as plt
import pytest

from worldmodel import book


class FakeShell:
    kernel = object()


def test_glue_text_glues_each_value_and_records_it(monkeypatch):
    import myst_nb

    calls = []
    monkeypatch.setattr(myst_nb, "glue", lambda key, value, display=True: calls.append(
        (key, value, display)))
    monkeypatch.setattr(book.glue, "glued", {})
    book.glue_text(ratio="12.1", n=3)
    # glued for the site (not displayed: the text shows it), recorded for {eval}`glued[...]`
    assert calls == [("ratio", "12.1", False), ("n", 3, False)]
    assert book.glue.glued == {"ratio": "12.1", "n": 3}


def test_glue_figure_also_shows_the_figure_in_the_cell(monkeypatch):
    # the glued output is for the site only (prefixed mime types: Jupyter shows nothing), so a
    # glued figure is displayed in the cell too, for JupyterLab: an explorer as its live
    # widget, a static figure as itself (and then closed, so the inline backend shows it once)
    import IPython.display
    import myst_nb

    glued, shown = [], []
    monkeypatch.setattr(myst_nb, "glue", lambda key, value, display=True: glued.append(
        (key, value, display)))
    monkeypatch.setattr(IPython.display, "display", lambda obj, **kw: shown.append((obj, kw)))
    monkeypatch.setattr(book.glue, "check_figure", lambda figure, name: figure)

    def draw(fig, a):
        fig.subplots().plot([0, a], [0, 1])

    e = book.explorer(draw, figsize=(3, 2), a=book.Slider("a", [1, 2, 3], 2))
    book.glue_figure("fig-test", e)
    assert glued == [("fig-test", e, False)]
    (bundle, kw), = shown
    widget_view = "application/vnd.jupyter.widget-view+json"
    assert kw == {"raw": True} and set(bundle) == {widget_view, "text/plain"}
    assert bundle[widget_view]["model_id"] == e.widget.model_id
    fig = plt.figure()
    fig.subplots().plot([0, 1])
    book.glue_figure("fig-static", fig)
    assert glued[-1] == ("fig-static", fig, False) and shown[-1][0] is fig
    assert not plt.fignum_exists(fig.number)


def test_glue_figure_refuses_an_unreadable_figure(monkeypatch):
    import myst_nb

    monkeypatch.setattr(myst_nb, "glue", lambda *a, **k: None)
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot([0, 1], [0, 1])              # no axis labels: the readability check refuses it
    with pytest.raises(ValueError, match="fig-test"):
        book.glue_figure("fig-test", fig)
    plt.close(fig)


def test_progress_passes_items_through_outside_a_kernel():
    items = list(range(7))
    assert list(book.progress(items, "seeds")) == items
    # generators too, without a length
    assert list(book.progress((i * i for i in range(4)), "squares")) == [0, 1, 4, 9]


def test_progress_shows_a_bar_in_a_kernel_and_ends_without_times(monkeypatch):
    import IPython
    import IPython.display

    shown = []
    monkeypatch.delenv("WORLDMODEL_BOOK_BUILD", raising=False)
    monkeypatch.setattr(IPython, "get_ipython", lambda: FakeShell())
    monkeypatch.setattr(IPython.display, "display", lambda obj, **kw: shown.append(obj))
    seen = []
    for i in book.progress(range(5), "logs"):
        seen.append(i)
        assert shown[0].value == i       # the bar counts the items done
    assert seen == list(range(5))
    (bar,) = shown
    assert bar.value == bar.max == 5
    assert bar.description == "logs: 5 of 5" and bar.bar_style == "success"


def test_progress_shows_nothing_during_the_book_build(monkeypatch):
    import IPython
    import IPython.display

    shown = []
    monkeypatch.setenv("WORLDMODEL_BOOK_BUILD", "1")
    monkeypatch.setattr(IPython, "get_ipython", lambda: FakeShell())
    monkeypatch.setattr(IPython.display, "display", lambda obj, **kw: shown.append(obj))
    assert list(book.progress(range(5), "logs")) == list(range(5))
    assert shown == []


def test_repository_root_is_found_from_anywhere(tmp_path, monkeypatch):
    root = pathlib.Path(__file__).resolve().parents[2]
    monkeypatch.chdir(root / "book")
    assert book.repository_root() == root
    # a working copy outside the repository (tests/lab's): found from the package instead
    monkeypatch.chdir(tmp_path)
    assert book.repository_root() == root
    assert (book.repository_root() / "_toc.yml").is_file()
