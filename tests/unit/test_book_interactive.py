"""book.explorer: one interactive figure, live in Jupyter and kernel-free on the static site.

The book's interactive figures (fig-2-6, fig-2-9, fig-2-12, fig-3-1, fig-3-5, fig-3-6, the camera
explorer of chapter 2.1 and the log explorer of chapter 4.3) are explorers; the site test
(tests/site) moves their sliders in Chromium. This checks the helper itself: the mime bundle,
the HTML control, the calls of ``draw`` and the validation of the slider specs.
"""

from __future__ import annotations

import base64
import io
import json
import re

import matplotlib

matplotlib.use("Agg")

import ipywidgets as widgets  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from worldmodel import book, plotting
from worldmodel.book import Slider

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


class Recorder:
    """A draw function that records its calls and draws something that depends on them."""

    def __init__(self):
        self.calls: list[dict] = []

    def __call__(self, fig, **values):
        self.calls.append(dict(values))
        ax = fig.subplots()
        ax.set_title(", ".join(f"{k}={v}" for k, v in sorted(values.items())))
        ax.plot([0, 1], [0, hash(tuple(sorted(values.items()))) % 97])


def _ranges(html: str) -> list[str]:
    return re.findall(r'<input type="range"[^>]*>', html)


def _data(html: str) -> dict:
    blob = re.search(r'<script type="application/json" class="wm-explorer-data">(.*?)</script>',
                     html, flags=re.DOTALL).group(1)
    return json.loads(blob)


def test_mimebundle_has_widget_view_html_and_png():
    e = book.explorer(Recorder(), figsize=(3, 2), a=Slider("a", [1, 2, 3], 2))
    bundle = e._repr_mimebundle_()
    assert {"text/plain", "text/html", "image/png", WIDGET_VIEW} <= set(bundle)
    view = bundle[WIDGET_VIEW]
    assert view["model_id"] == e.widget.model_id and view["version_major"] == 2
    png = base64.b64decode(bundle["image/png"])
    assert png == e.png
    w, h = Image.open(io.BytesIO(png)).size
    assert 100 < w <= 300 and 100 < h <= 200                  # within figsize x dpi
    assert {"explorer", "Slider", "Explorer"} <= set(book.__all__)


def test_html_one_range_per_slider_one_image_per_position_axes():
    draw = Recorder()
    e = book.explorer(draw, figsize=(3, 2),
                          a=Slider("alpha [°]", [1, 2, 3, 4], 2),
                          b=Slider("b", ["x", "y", "z"], "x"))
    html = e.html
    ranges = _ranges(html)
    assert len(ranges) == 2
    assert 'max="3"' in ranges[0] and 'value="1"' in ranges[0]     # 4 positions, default 2
    assert 'max="2"' in ranges[1] and 'value="0"' in ranges[1]     # 3 positions, default "x"
    assert "alpha [°]" in html and ">b</label>" in html
    # axes: the defaults, then each slider's other positions with the others at their defaults
    n_images = 1 + (4 - 1) + (3 - 1)
    assert len(re.findall(r"data:image/png;base64,", html)) == n_images + 1   # + the <img> src
    data = _data(html)
    assert data["mode"] == "axes" and data["defaults"] == [1, 0]
    assert len(data["images"]) == n_images and len(data["index"]) == n_images
    assert data["readouts"] == [["1", "2", "3", "4"], ["x", "y", "z"]]
    assert "moving one slider resets the others" in html


def test_html_is_self_contained():
    e = book.explorer(Recorder(), figsize=(3, 2), a=Slider("a <b>", [1, 2], 1))
    html = e.html
    assert not re.search(r"https?://", html)
    assert "://" not in html
    assert "<link" not in html and "src=\"http" not in html
    assert "a &lt;b&gt;" in html and "<b>" not in html  # labels are escaped, also in the JSON
    assert _data(html)["labels"] == ["a <b>"]
    assert html.count("<script") == 2                    # the data and the few lines of code
    assert "Kernel-free view" in html


def test_draw_is_called_with_the_documented_values_axes():
    draw = Recorder()
    book.explorer(draw, figsize=(3, 2), a=Slider("a", [1, 2, 3], 2), b=Slider("b", [10, 20], 20))
    assert draw.calls == [
        {"a": 2, "b": 20},                               # the defaults first
        {"a": 1, "b": 20}, {"a": 3, "b": 20},            # a's other positions, b at its default
        {"a": 2, "b": 10},                               # b's other position, a at its default
    ]


def test_grid_mode_draws_every_combination():
    draw = Recorder()
    e = book.explorer(draw, figsize=(3, 2), static="grid",
                          a=Slider("a", [1, 2, 3], 2), b=Slider("b", [10, 20], 20))
    assert draw.calls == [{"a": a, "b": b} for a in (1, 2, 3) for b in (10, 20)]
    data = _data(e.html)
    assert data["mode"] == "grid" and len(data["images"]) == 6
    assert set(data["index"]) == {f"{i},{j}" for i in range(3) for j in range(2)}
    assert "every combination" in e.html


def test_every_image_has_one_size_cropped_to_the_drawn_area():
    def draw(fig, n):
        ax = fig.subplots()
        ax.plot([0, 1], [0, n])
        ax.set_title("x" * n)                            # wider titles at larger n
        ax.set_aspect("equal")                           # leaves blank space that is cropped

    e = book.explorer(draw, figsize=(6, 3), n=book.Slider("n", [1, 5, 40], 1))
    sizes = {Image.open(io.BytesIO(p)).size for p in e.images}
    assert len(sizes) == 1
    (w, h), = sizes
    assert (w, h) == (e.box[2] - e.box[0], e.box[3] - e.box[1])
    assert w < 600 or h < 300                            # something was cropped
    assert f'width="{w}" height="{h}"' in e.html


def test_identical_images_are_stored_once():
    e = book.explorer(lambda fig, a: fig.subplots().plot([0, 1]), figsize=(3, 2),
                          a=Slider("a", [1, 2, 3], 1))
    assert len(e.images) == 1 and set(e.index.values()) == {0}
    assert len(e.index) == 3


def test_static_image_is_the_default_position():
    e = book.explorer(Recorder(), figsize=(3, 2), a=Slider("a", [1, 2, 3], 3))
    src = re.search(r'<img class="wm-explorer-image" src="([^"]+)"', e.html).group(1)
    assert src == "data:image/png;base64," + base64.b64encode(e.png).decode()
    assert e.png == e.render(a=3)


def test_live_widget_redraws_on_change():
    draw = Recorder()
    e = book.explorer(draw, figsize=(3, 2), a=Slider("a", [1, 2, 3], 2, live=(0, 5, 1)),
                          b=Slider("b", [0.5, 1.5], 0.5))
    box = e.widget
    row, image, status = box.children
    a, b = row.children
    assert isinstance(a, widgets.IntSlider) and (a.min, a.max, a.value) == (0, 5, 2)
    assert isinstance(b, widgets.SelectionSlider) and b.value == 0.5
    assert image.value == e.png
    n = len(draw.calls)
    a.value = 4                                          # not a precomputed position
    assert draw.calls[n:] == [{"a": 4, "b": 0.5}]
    assert image.value == e.render(a=4, b=0.5) and status.value == ""


def test_live_widget_shows_draw_errors():
    def draw(fig, a):
        if a > 2:
            raise RuntimeError("no figure for a > 2")
        fig.subplots().plot([0, a])

    e = book.explorer(draw, figsize=(3, 2), a=Slider("a", [1, 2], 1, live=(0, 5, 0.5)))
    slider = e.widget.children[0].children[0]
    assert isinstance(slider, widgets.FloatSlider) and slider.readout_format == ".1f"
    slider.value = 3.0
    assert "no figure for a &gt; 2" in e.widget.children[2].value


def test_ipywidgets_sliders_are_accepted():
    w = widgets.FloatSlider(value=1.0, min=0.0, max=2.0, step=0.5, description="w")
    draw = Recorder()
    e = book.explorer(draw, figsize=(3, 2), w=w)
    assert e.sliders["w"].values == (0.0, 0.5, 1.0, 1.5, 2.0)
    assert e.sliders["w"].default == 1.0 and e.sliders["w"].label == "w"
    assert e.widget.children[0].children[0] is w         # the given widget is the live control
    sel = widgets.SelectionSlider(options=[("low", 1), ("high", 2)], value=2, description="s")
    e2 = book.explorer(Recorder(), figsize=(3, 2), s=sel)
    assert _data(e2.html)["readouts"] == [["low", "high"]]


def test_figures_are_closed():
    before = len(plt.get_fignums())
    e = book.explorer(Recorder(), figsize=(3, 2), a=Slider("a", [1, 2, 3], 2))
    e.render(a=1)
    assert len(plt.get_fignums()) == before


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(d=[1, 2, 3]), r"slider 'd' must be a worldmodel\.book\.Slider"),
        (dict(d=(1, 2)), r"slider 'd'"),
        (dict(tilt=widgets.Text("x")), r"slider 'tilt'"),
        (dict(), r"at least one slider"),
        (dict(d=Slider("d", [1, 2], 1), figsize=(0, 3)), r"figsize"),
        (dict(d=Slider("d", [1, 2], 1), figsize="big"), r"figsize"),
        (dict(d=Slider("d", [1, 2], 1), static="all"), r"static"),
        (dict(d=Slider("d", [1, 2], 1), dpi=0), r"dpi"),
        (dict(a=Slider("a", list(range(9)), 0), b=Slider("b", list(range(9)), 0), static="grid"),
         r"81 images .* a \(9\), b \(9\).*max_images=64"),
    ],
)
def test_bad_explorer_arguments_name_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        book.explorer(Recorder(), **kwargs)


def test_draw_must_be_callable():
    with pytest.raises(ValueError, match="draw must be callable"):
        book.explorer("not a function", a=Slider("a", [1, 2], 1))


@pytest.mark.parametrize(
    "args, kwargs, match",
    [
        (("", [1, 2], 1), {}, r"label"),
        (("d", [1], 1), {}, r"'d': values must have 2 to 24 positions, got 1"),
        (("d", list(range(25)), 1), {}, r"values must have 2 to 24"),
        (("d", 5, 5), {}, r"'d': values must be a sequence"),
        (("d", "abc", "a"), {}, r"'d': values must be a sequence"),
        (("d", [1, 1, 2], 1), {}, r"'d': values must be distinct"),
        (("d", [1, float("nan")], 1), {}, r"'d': values must be finite"),
        (("d", [1, None], 1), {}, r"'d': values must be numbers or strings"),
        (("d", [1, 2, 3], 4), {}, r"'d': default 4 is not one of its values \[1, 2, 3\]"),
        (("d", [1, 2, 3], 2), dict(live=(0, 2)), r"'d': live must be \(min, max, step\)"),
        (("d", [1, 2, 3], 2), dict(live=(0, 10, 0)), r"'d': live must be .* 0 < step"),
        (("d", [1, 2, 3], 2), dict(live=(2, 10, 1)), r"'d': live range .* must contain every value"),
        (("d", ["a", "b"], "a"), dict(live=(0, 10, 1)), r"'d': live range"),
        (("d", [1, 2], 1), dict(fmt=3), r"'d': fmt must be"),
        (("d", [1, 2], 1), dict(fmt="{:q}"), r"'d': fmt '\{:q\}' fails on 1"),  # at once
    ],
)
def test_bad_slider_specs_raise_value_error(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        Slider(*args, **kwargs)


def test_slider_readouts_and_defaults():
    s = Slider("d [mm]", [500, 1000.0, 1500], 1000, fmt="{:.0f} mm")
    assert s.index == 1 and s.text(500) == "500 mm"
    assert Slider("x", [0.25, 0.5], 0.5).text(0.25) == "0.25"
    assert Slider("x", ["aibo", "nao"], "nao", fmt=str.upper).text("aibo") == "AIBO"
