"""book.readability / check_figure: the check every glued figure of the book passes.

Each rule is shown to fail on a figure that breaks it and to pass on one that keeps it; the
display scale is cross-checked against the PNG matplotlib actually writes.
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from worldmodel import book, plotting


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _good(width=7.0):
    fig, ax = plt.subplots(figsize=(width, 3.0), dpi=100)
    ax.plot([0, 1000], [0, 2])
    ax.set_xlabel("distance d (mm)")
    ax.set_ylabel("tilt error [°]")
    ax.set_title("a column-wide figure")
    return fig


def test_column_wide_figure_passes():
    r = book.readability(_good())
    assert r.ok, r.problems
    assert r.min_text_px >= book.MIN_TEXT_PX


def test_wide_figure_is_shrunk_and_fails():
    # 12 in at 100 dpi, cropped to its tight box, is ~1000 px: shown at about 0.67, the
    # 10 pt tick labels (13.9 px at full size) become ~9.3 px
    r = book.readability(_good(width=12.0))
    assert r.scale < 0.7
    assert not r.ok and any("display size" in p for p in r.problems)
    with pytest.raises(ValueError, match="not readable"):
        book.check_figure(_good(width=12.0), "wide")


def test_scale_matches_the_saved_png():
    fig = _good(width=11.0)
    r = book.readability(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")
    width = Image.open(io.BytesIO(buf.getvalue())).size[0]
    assert abs(r.png_width - width) <= 3
    assert r.scale == pytest.approx(book.COLUMN_PX / width, rel=0.01)


def test_small_text_fails():
    fig = _good()
    fig.axes[0].legend(["curve"], fontsize=6)
    r = book.readability(fig)
    assert any("legend" in p for p in r.problems)


def test_axis_without_label_fails():
    fig = _good()
    fig.axes[0].set_ylabel("")
    assert any("y axis has no label" in p for p in book.readability(fig).problems)


def test_label_without_unit_fails_and_units_pass():
    fig = _good()
    ax = fig.axes[0]
    ax.set_xlabel("distance")
    assert any("names no unit" in p for p in book.readability(fig).problems)
    for label in ("x (mm)", "tilt β [°]", "time per step (ms)", "area (m²)", "share (%)",
                  r"$\cos\varphi$ [–]", "speed (mm/s)", "time (frame)"):
        ax.set_xlabel(label)
        assert book.readability(fig).ok, label


def test_categorical_axis_needs_label_not_unit():
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.bar(["ball", "corner", "horizon"], [1, 2, 3])
    ax.set_ylabel("error (mm)")
    assert any("x axis has no label" in p for p in book.readability(fig).problems)
    ax.set_xlabel("method")
    assert book.readability(fig).ok


def test_drawings_are_exempt_from_labels_but_not_from_size():
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.plot([0, 1], [0, 1])
    plotting.mark_diagram(ax)
    assert book.readability(fig).ok
    ax.text(0.5, 0.5, "tiny", fontsize=5)
    assert not book.readability(fig).ok
    fig2, ax2 = plt.subplots(figsize=(7, 3))
    ax2.set_axis_off()
    ax2.text(0.1, 0.1, "a sketch")
    assert book.readability(fig2).ok


def test_colliding_texts_fail():
    fig = _good()
    ax = fig.axes[0]
    ax.text(500, 1.0, "first label", fontsize=12)
    ax.text(520, 1.0, "second label", fontsize=12)
    assert any("overlap" in p for p in book.readability(fig).problems)


def test_explorer_default_image_is_checked():
    def draw(fig, a=1.0):
        ax = fig.subplots()
        ax.plot(np.arange(3), a * np.arange(3))
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")

    ok = book.explorer(draw, figsize=(7.0, 3.0), a=book.Slider("a", [1.0, 2.0], 1.0))
    assert book.check_figure(ok, "ok") is ok
    wide = book.explorer(draw, figsize=(13.0, 3.0), a=book.Slider("a", [1.0, 2.0], 1.0))
    with pytest.raises(ValueError, match="'wide'"):
        book.check_figure(wide, "wide")


def test_check_figure_rejects_other_objects():
    with pytest.raises(ValueError, match="not a matplotlib figure"):
        book.check_figure("figure.png", "name")


def _row(n, width=7.0, **kw):
    fig, axes = plt.subplots(1, n, figsize=(width, 3.0), dpi=100, **kw)
    for ax in np.atleast_1d(axes):
        ax.plot([0, 1000], [0, 2])
        ax.set_xlabel("d (mm)")
        ax.set_ylabel("tilt [°]")
    fig.tight_layout()
    return fig, np.atleast_1d(axes)


def test_a_row_of_three_panels_is_too_narrow():
    """Rule 5: three panels in the 672 px column are each well under 300 px."""
    fig, _ = _row(3)
    problems = [p for p in book.readability(fig).problems if "px wide" in p]
    assert len(problems) == 3 and all("stack the panels" in p for p in problems)


def test_stacked_panels_are_wide_enough():
    fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.0), dpi=100)
    for ax in axes:
        ax.plot([0, 1000], [0, 2])
        ax.set_xlabel("d (mm)")
        ax.set_ylabel("tilt [°]")
    fig.tight_layout()
    assert book.readability(fig).ok


def test_two_panels_side_by_side_are_too_narrow():
    """Rule 5 at the column's width: two panels in a row of a 7-inch figure get about 290 px
    each, measured independently from the PNG matplotlib writes (its width gives the display
    scale, the axes' share of the figure their width)."""
    fig, axes = _row(2)
    r = book.readability(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")
    png_px = Image.open(io.BytesIO(buf.getvalue())).size[0]
    scale = min(1.0, book.COLUMN_PX / png_px)
    widths = [ax.get_position().width * fig.get_figwidth() * fig.dpi * scale for ax in axes]
    assert all(250 < w < book.MIN_PANEL_PX for w in widths), widths
    assert sum("px wide" in p for p in r.problems) == 2


def test_colour_bars_and_insets_are_not_panels():
    fig, ax = plt.subplots(figsize=(7.0, 4.0), dpi=100)
    im = ax.imshow(np.arange(12.0).reshape(3, 4))
    ax.set_xlabel("column (px)")
    ax.set_ylabel("row (px)")
    fig.colorbar(im, ax=ax, label="value [–]")
    inset = ax.inset_axes([0.6, 0.6, 0.3, 0.3])
    inset.set_axis_off()
    fig.tight_layout()
    assert not [p for p in book.readability(fig).problems if "px wide" in p]
