"""Interactive figures: sliders over precomputed positions, live in a notebook, static on the site.

An :func:`explorer` draws a figure for every combination of its :class:`Slider` positions.
On the site (no kernel) the reader moves the sliders over the precomputed images; rerun in
JupyterLab the figure is an ipywidget that redraws on every move. The chapters build their
explorable figures (Figure 2.6, the tolerance and coverage studies of chapter 4, ...) with it.
"""

from __future__ import annotations

import base64
import dataclasses
import functools
import hashlib
import html as html_lib
import io
import itertools
import json
import math
import time
from collections.abc import Callable, Iterable

import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from worldmodel.book.progress import progress

__all__ = ["Slider", "Explorer", "explorer", "MAX_POSITIONS", "WIDGET_VIEW_MIME"]


#: the MIME type of a live ipywidget in a notebook output
WIDGET_VIEW_MIME = "application/vnd.jupyter.widget-view+json"
#: the most positions one slider may have: every position is a precomputed image on the site
MAX_POSITIONS = 24
_STATIC_MODES = ("axes", "grid")


def _decimals(step: float) -> int:
    """The decimals a multiple of ``step`` needs: 0 for 1 or 50, 2 for 0.05, 1 for 2.5."""
    text = f"{float(step):.10f}".rstrip("0")
    return len(text.split(".")[1])


def _fmt_value(value) -> str:
    if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool):
        return f"{float(value):g}"
    return str(value)


@dataclasses.dataclass(frozen=True)
class Slider:
    """One slider of an :func:`explorer`: its label, its positions and its default position.

    ``values`` are the positions the static site precomputes (2 to :data:`MAX_POSITIONS`
    distinct values, numbers or strings; about 5-12 keep the build fast); ``default`` must be
    one of them. With a running kernel the slider moves over the same positions, unless
    ``live=(min, max, step)`` makes it a continuous slider over that range (numeric values
    only, all inside the range). ``fmt`` formats a value for the readout: a format string
    such as ``"{:.0f}"``, a callable, or None for ``{:g}`` (numbers) and ``str`` (others).

    Parameters
    ----------
    label : str
        The slider's label, a non-empty string.
    values : sequence of float or str
        The positions: 2 to :data:`MAX_POSITIONS` distinct finite numbers or strings (stored
        as a tuple).
    default : float or str
        The default position, one of ``values``.
    live : tuple of float or None, optional
        ``(min, max, step)`` of a continuous live slider, with ``min < max`` and
        ``0 < step <= max - min``, containing every value (numeric values only); None
        (default) moves the live slider over ``values``.
    fmt : str or callable or None, optional
        The readout's format: a format string, a callable of a value, or None (default).

    Raises
    ------
    ValueError
        If any of these is out of its range, or ``fmt`` fails on one of the values.
    """

    label: str
    values: tuple
    default: object
    live: tuple[float, float, float] | None = None
    fmt: str | Callable[[object], str] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.label, str) or not self.label.strip():
            raise ValueError(f"Slider label must be a non-empty string, got {self.label!r}")
        where = f"Slider {self.label!r}"
        if isinstance(self.values, (str, bytes)) or not isinstance(self.values, Iterable):
            raise ValueError(f"{where}: values must be a sequence of positions, got {self.values!r}")
        values = tuple(v.item() if isinstance(v, np.generic) else v for v in self.values)
        if not 2 <= len(values) <= MAX_POSITIONS:
            raise ValueError(f"{where}: values must have 2 to {MAX_POSITIONS} positions, "
                             f"got {len(values)}")
        numeric = [isinstance(v, (int, float)) and not isinstance(v, bool) for v in values]
        for v, num in zip(values, numeric):
            if not (num or isinstance(v, str)):
                raise ValueError(f"{where}: values must be numbers or strings, got {v!r}")
            if num and not math.isfinite(v):
                raise ValueError(f"{where}: values must be finite, got {v!r}")
        if len(set(values)) != len(values):
            raise ValueError(f"{where}: values must be distinct, got {list(values)}")
        object.__setattr__(self, "values", values)
        if isinstance(self.default, np.generic):
            object.__setattr__(self, "default", self.default.item())
        if self.default not in values:
            raise ValueError(f"{where}: default {self.default!r} is not one of its values "
                             f"{list(values)}")
        if self.live is not None:
            try:
                lo, hi, step = (float(x) for x in self.live)
            except (TypeError, ValueError):
                raise ValueError(f"{where}: live must be (min, max, step), got {self.live!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and 0 < step <= hi - lo):
                raise ValueError(f"{where}: live must be (min, max, step) with min < max and "
                                 f"0 < step <= max - min, got {self.live!r}")
            if not all(numeric) or not all(lo <= v <= hi for v in values):
                raise ValueError(f"{where}: live range {self.live!r} must contain every value "
                                 f"{list(values)}")
            object.__setattr__(self, "live", tuple(self.live))
        if self.fmt is not None and not (isinstance(self.fmt, str) or callable(self.fmt)):
            raise ValueError(f"{where}: fmt must be a format string, a callable or None, "
                             f"got {self.fmt!r}")
        for v in values:  # a broken fmt fails here, not in the page
            try:
                self.text(v)
            except Exception as err:  # noqa: BLE001 - any failure of the user's formatter
                raise ValueError(f"{where}: fmt {self.fmt!r} fails on {v!r}: {err}") from None

    @property
    def index(self) -> int:
        """The position of the default among the values."""
        return self.values.index(self.default)

    def text(self, value) -> str:
        """The readout of ``value``.

        Parameters
        ----------
        value : float or str
            A position of the slider.

        Returns
        -------
        text : str
            ``value`` formatted by ``fmt`` (``{:g}`` for a number and ``str`` otherwise
            without one).
        """
        if self.fmt is None:
            return _fmt_value(value)
        if isinstance(self.fmt, str):
            return self.fmt.format(value)
        return str(self.fmt(value))

    @classmethod
    def from_widget(cls, widget, positions: int = 7) -> Slider:
        """The static positions of an ipywidgets slider.

        The options of a SelectionSlider, or ``positions`` evenly spaced steps of an
        IntSlider / FloatSlider plus its value.

        Parameters
        ----------
        widget : ipywidgets.SelectionSlider or ipywidgets.IntSlider or ipywidgets.FloatSlider
            The widget; its description is the label (``"value"`` without one).
        positions : int, optional
            How many evenly spaced steps of an IntSlider / FloatSlider to take (default 7).

        Returns
        -------
        slider : Slider
            The slider with the widget's positions and its value as default (live over the
            widget's range for an IntSlider / FloatSlider).

        Raises
        ------
        ValueError
            If ``widget`` is not one of these sliders.
        """
        import ipywidgets as widgets

        label = widget.description or "value"
        if isinstance(widget, widgets.SelectionSlider):
            labels = dict(zip(widget._options_values, widget._options_labels))
            return cls(label, tuple(widget._options_values), widget.value,
                       fmt=lambda v: labels[v])
        if isinstance(widget, (widgets.IntSlider, widgets.FloatSlider)):
            lo, hi, step = widget.min, widget.max, widget.step
            n_steps = int(round((hi - lo) / step))
            picks = {int(round(k)) for k in np.linspace(0, n_steps, min(positions, n_steps + 1))}
            vals = {lo + k * step for k in picks} | {widget.value}
            if isinstance(widget, widgets.IntSlider):
                vals = {int(v) for v in vals}
            else:
                vals = {round(float(v), _decimals(step) + 1) for v in vals}
            return cls(label, tuple(sorted(vals)), widget.value, live=(lo, hi, step))
        raise ValueError(f"not a slider widget: {type(widget).__name__}")


#: margin (inches) around the drawn area, as savefig(bbox_inches="tight") leaves
_PAD_INCHES = 0.08

Box = tuple[int, int, int, int]  # left, top, right, bottom in pixels


def _rasterise(fig: plt.Figure) -> tuple[NDArray[np.uint8], Box]:
    """The figure's pixels (RGB on white) and the pixel box of what is drawn (its tight bbox)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if hasattr(fig.canvas, "buffer_rgba") else FigureCanvasAgg(fig)
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba(), dtype=np.float64) / 255.0
    alpha = rgba[..., 3:4]
    rgb = np.round(255.0 * (rgba[..., :3] * alpha + (1.0 - alpha))).astype(np.uint8)
    height, width = rgb.shape[:2]
    dpi = fig.dpi
    bb = fig.get_tightbbox(canvas.get_renderer())
    box = (max(0, math.floor((bb.x0 - _PAD_INCHES) * dpi)),
           max(0, height - math.ceil((bb.y1 + _PAD_INCHES) * dpi)),
           min(width, math.ceil((bb.x1 + _PAD_INCHES) * dpi)),
           min(height, height - math.floor((bb.y0 - _PAD_INCHES) * dpi)))
    return rgb, box


def _union(a: Box, b: Box) -> Box:
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


def _encode_png(rgb: NDArray[np.uint8], box: Box) -> bytes:
    """``rgb`` cropped to ``box`` as a compact PNG: quantised to a 256-colour palette (plots
    keep their look; the file is about a third of a true-colour PNG)."""
    from PIL import Image

    im = Image.fromarray(rgb).crop(box)
    out = io.BytesIO()
    im.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(
        out, format="png", optimize=True)
    return out.getvalue()


class Explorer:
    """An interactive figure: built by :func:`explorer`, see there.

    Display it (last expression of a cell, ``display(...)`` or ``glue(...)``): its mime bundle
    holds the live widget, the kernel-free HTML control and the PNG of the default position.
    Constructing it draws every static position.

    Parameters
    ----------
    draw : callable
        ``draw(fig, **values)`` draws into a matplotlib figure for one value per slider.
    sliders : dict of str to Slider
        The sliders, by keyword name.
    widgets_ : dict of str to object
        The ipywidgets sliders given to :func:`explorer`, by name, used as the live controls.
    figsize : tuple of float
        The figure's (width, height) in inches.
    dpi : float
        The figure's resolution (dots per inch).
    static : str
        Which positions are precomputed: ``"axes"`` or ``"grid"`` (see :func:`explorer`).
    alt : str or None
        The images' alternative text; None for ``"Figure"``.
    """

    def __init__(self, draw, sliders: dict[str, Slider], widgets_: dict[str, object], *,
                 figsize: tuple[float, float], dpi: float, static: str, alt: str | None):
        self.draw = draw
        self.sliders = sliders
        self.figsize = figsize
        self.dpi = dpi
        self.static = static
        self.alt = alt
        self._given_widgets = widgets_
        self._widget = None
        start = time.perf_counter()
        self.keys = self._static_keys()

        drawn = [self._draw(**self.values_at(key))
                 for key in progress(self.keys, "drawing the figure for each slider position")]
        #: the pixel box every image is cropped to: the union of the drawn areas, so that all
        #: positions have one size and the figure does not jump when a slider moves
        self.box: Box = functools.reduce(_union, (box for _, box in drawn))
        self.images: list[bytes] = []          # distinct PNGs
        self.index: dict[tuple[int, ...], int] = {}   # position indices -> image
        seen: dict[bytes, int] = {}
        for key, (rgb, _) in zip(self.keys, drawn):
            png = _encode_png(rgb, self.box)
            self.index[key] = seen.setdefault(png, len(seen))
            if self.index[key] == len(self.images):
                self.images.append(png)
        #: seconds spent drawing the static positions
        self.seconds = time.perf_counter() - start

    # -- the static positions ----------------------------------------------------------
    @property
    def default_key(self) -> tuple[int, ...]:
        return tuple(s.index for s in self.sliders.values())

    def _static_keys(self) -> list[tuple[int, ...]]:
        if self.static == "grid":
            return list(itertools.product(*(range(len(s.values)) for s in self.sliders.values())))
        keys = [self.default_key]
        for i, s in enumerate(self.sliders.values()):
            for j in range(len(s.values)):
                if j != s.index:
                    keys.append(self.default_key[:i] + (j,) + self.default_key[i + 1:])
        return keys

    def values_at(self, key: tuple[int, ...]) -> dict[str, object]:
        """The slider values at a key of position indices.

        Parameters
        ----------
        key : tuple of int
            One position index per slider, in the sliders' order.

        Returns
        -------
        values : dict of str to object
            The value of each slider at its index, by slider name.
        """
        return {n: s.values[j] for (n, s), j in zip(self.sliders.items(), key)}

    def _draw(self, **values) -> tuple[NDArray[np.uint8], Box]:
        fig = plt.figure(figsize=self.figsize, dpi=self.dpi)
        try:
            self.draw(fig, **values)
            return _rasterise(fig)
        finally:
            plt.close(fig)

    def render(self, **values) -> bytes:
        """``draw(fig, **values)`` into a new figure of the explorer's size, as PNG bytes.

        Cropped like the precomputed images (grown if this figure draws outside them).

        Parameters
        ----------
        **values : object
            One value per slider, by slider name, passed to ``draw``.

        Returns
        -------
        png : bytes
            The drawn figure as a palette PNG.
        """
        rgb, box = self._draw(**values)
        return _encode_png(rgb, _union(self.box, box))

    @property
    def png(self) -> bytes:
        """The figure at the default position (the static figure)."""
        return self.images[self.index[self.default_key]]

    # -- the kernel-free control ---------------------------------------------------------
    def _describe(self, key: tuple[int, ...]) -> str:
        return ", ".join(f"{s.label} = {s.text(s.values[j])}"
                         for s, j in zip(self.sliders.values(), key))

    @property
    def html(self) -> str:
        """The kernel-free control: range inputs, the precomputed images, a little JavaScript."""
        esc = html_lib.escape
        digest = hashlib.sha1(b"".join(self.images)).hexdigest()[:10]
        uri = [f"data:image/png;base64,{base64.b64encode(p).decode('ascii')}" for p in self.images]
        key = self.default_key
        rows = []
        for i, (name, s) in enumerate(self.sliders.items()):
            ticks = "".join(f'<option value="{j}"></option>' for j in range(len(s.values)))
            ident = f"wm-{digest}-{i}"
            rows.append(
                f'<div class="wm-explorer-slider">'
                f'<label class="wm-explorer-label" for="{ident}">{esc(s.label)}</label>'
                f'<input type="range" class="wm-explorer-range" id="{ident}" '
                f'data-name="{esc(name)}" min="0" max="{len(s.values) - 1}" step="1" '
                f'value="{s.index}" list="{ident}-ticks" '
                f'aria-valuetext="{esc(s.text(s.default))}">'
                f'<datalist id="{ident}-ticks">{ticks}</datalist>'
                f'<output class="wm-explorer-readout" for="{ident}">{esc(s.text(s.default))}'
                f"</output></div>")
        data = {
            "mode": self.static,
            "defaults": list(key),
            "readouts": [[s.text(v) for v in s.values] for s in self.sliders.values()],
            "labels": [s.label for s in self.sliders.values()],
            "images": uri,
            "index": {",".join(map(str, k)): v for k, v in self.index.items()},
            "alt": self.alt or "Figure",
        }
        blob = json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")
        w, h = self.box[2] - self.box[0], self.box[3] - self.box[1]
        if self.static == "grid":
            note = ("Kernel-free view: the figure is precomputed for every combination of the "
                    "slider positions.")
        elif len(self.sliders) > 1:
            note = ("Kernel-free view: the figure is precomputed for each slider's positions "
                    "with the other sliders at their defaults; moving one slider resets the "
                    "others.")
        else:
            note = "Kernel-free view: the figure is precomputed for each slider position."
        note += " Run the notebook for the live figure."
        return (
            f'<div class="wm-explorer" data-wm-mode="{self.static}">'
            f"<style>{_EXPLORER_CSS}</style>"
            f'<div class="wm-explorer-controls{" wm-two" if len(rows) > 1 else ""}">'
            f'{"".join(rows)}</div>'
            f'<img class="wm-explorer-image" src="{uri[self.index[key]]}" width="{w}" '
            f'height="{h}" alt="{esc((self.alt or "Figure") + ": " + self._describe(key))}">'
            f'<p class="wm-explorer-note">{esc(note)}</p>'
            f'<script type="application/json" class="wm-explorer-data">{blob}</script>'
            f"<script>{_EXPLORER_JS}</script></div>")

    # -- the live widget -----------------------------------------------------------------
    @property
    def widget(self):
        """The ipywidgets view: the sliders and an Image widget that ``draw`` refills on every
        change (needs a kernel). Built on first use."""
        if self._widget is None:
            self._widget = self._build_widget()
        return self._widget

    def _build_widget(self):
        import ipywidgets as widgets

        controls = {}
        for name, s in self.sliders.items():
            given = self._given_widgets.get(name)
            if given is not None:
                controls[name] = given
                continue
            common = dict(description=s.label, continuous_update=False,
                          style={"description_width": "initial"})
            if s.live is None:
                controls[name] = widgets.SelectionSlider(
                    options=[(s.text(v), v) for v in s.values], value=s.default, **common)
            else:
                lo, hi, step = s.live
                if all(isinstance(x, int) for x in (*s.live, *s.values)):
                    controls[name] = widgets.IntSlider(value=s.default, min=lo, max=hi,
                                                       step=step, **common)
                else:
                    controls[name] = widgets.FloatSlider(
                        value=s.default, min=lo, max=hi, step=step,
                        readout_format=f".{_decimals(step)}f", **common)
        # natural size (a flex child would be stretched to the output's width), at most 100 %
        image = widgets.Image(value=self.png, format="png",
                              layout=widgets.Layout(align_self="flex-start", max_width="100%",
                                                    height="auto"))
        status = widgets.HTML()

        def redraw(_change=None):
            values = {n: c.value for n, c in controls.items()}
            try:
                image.value = self.render(**values)
                status.value = ""
            except Exception as err:  # noqa: BLE001 - shown beside the figure, not lost in a log
                status.value = (f'<span style="color:#b00020">{html_lib.escape(type(err).__name__)}: '
                                f"{html_lib.escape(str(err))}</span>")

        for c in controls.values():
            c.observe(redraw, names="value")
        row = widgets.HBox(list(controls.values()),
                           layout=widgets.Layout(flex_flow="row wrap"))
        return widgets.VBox([row, image, status])

    # -- display ------------------------------------------------------------------------
    def _repr_mimebundle_(self, include=None, exclude=None):
        bundle = {
            "text/plain": repr(self),
            "text/html": self.html,
            "image/png": base64.b64encode(self.png).decode("ascii"),
        }
        try:
            view = self.widget._repr_mimebundle_()
        except ImportError:  # no ipywidgets: the kernel-free control only
            view = None
        if view:
            bundle[WIDGET_VIEW_MIME] = view[WIDGET_VIEW_MIME]
        if include:
            bundle = {k: v for k, v in bundle.items() if k in include}
        if exclude:
            bundle = {k: v for k, v in bundle.items() if k not in exclude}
        return bundle

    def __repr__(self) -> str:
        sliders = ", ".join(f"{n}: {len(s.values)} positions" for n, s in self.sliders.items())
        return f"<explorer ({sliders}); {len(self.images)} precomputed images, static={self.static!r}>"



# one grid of label | slider | readout, two sliders a row where the explorer is wide enough
_EXPLORER_CSS = (
    ".wm-explorer{margin:.5em 0 1em;container-type:inline-size}"
    ".wm-explorer-controls{display:grid;grid-template-columns:max-content minmax(7em,14em) 4.5em;"
    "justify-content:start;align-items:center;gap:.25em .6em;margin:0 0 .5em;font-size:.9em;"
    "text-align:left}"
    "@container (min-width:620px){.wm-explorer-controls.wm-two{grid-template-columns:"
    "repeat(2,max-content minmax(7em,11em) 4.5em)}}"
    ".wm-explorer-slider{display:contents}"
    ".wm-explorer-label{text-align:right;white-space:nowrap}"
    ".wm-explorer-range{width:100%;margin:0;accent-color:#2196f3;cursor:pointer}"
    ".wm-explorer-readout{font-variant-numeric:tabular-nums;white-space:nowrap}"
    ".wm-explorer-image{display:block;max-width:100%;height:auto;margin:0 auto}"
    ".wm-explorer-note{font-size:.8em;color:#666;margin:.3em 0 0}"
)

#: swaps the image of every .wm-explorer on the page that is not wired yet (idempotent, so
#: several explorers, each carrying this script, are fine)
_EXPLORER_JS = """(function () {
  function wire(root) {
    if (root.getAttribute("data-wm-ready")) return;
    root.setAttribute("data-wm-ready", "1");
    var data = JSON.parse(root.querySelector("script.wm-explorer-data").textContent);
    var img = root.querySelector("img.wm-explorer-image");
    var inputs = [].slice.call(root.querySelectorAll("input.wm-explorer-range"));
    var outs = [].slice.call(root.querySelectorAll("output.wm-explorer-readout"));
    function show(moved) {
      var key = inputs.map(function (input, i) {
        if (data.mode === "axes" && i !== moved) input.value = data.defaults[i];
        return Number(input.value);
      });
      key.forEach(function (j, i) {
        outs[i].textContent = data.readouts[i][j];
        inputs[i].setAttribute("aria-valuetext", data.readouts[i][j]);
      });
      var k = data.index[key.join(",")];
      if (k === undefined) return;
      img.src = data.images[k];
      img.alt = data.alt + ": " + key.map(function (j, i) {
        return data.labels[i] + " = " + data.readouts[i][j];
      }).join(", ");
    }
    inputs.forEach(function (input, i) {
      input.addEventListener("input", function () { show(i); });
      input.addEventListener("change", function () { show(i); });
    });
  }
  [].forEach.call(document.querySelectorAll(".wm-explorer"), wire);
})();"""


def explorer(draw: Callable[..., object], *, figsize: tuple[float, float] = (8.0, 4.0),
             dpi: float = 100.0, static: str = "axes", max_images: int = 64,
             alt: str | None = None, **sliders) -> Explorer:
    """An interactive figure: one cell, one output; live in Jupyter, kernel-free on the site.

    ``draw(fig, **values)`` draws into the given matplotlib figure (``figsize`` inches at
    ``dpi``) for one value per slider. Each keyword argument is a slider: a :class:`Slider`
    (label, positions, default) or an ipywidgets ``IntSlider`` / ``FloatSlider`` /
    ``SelectionSlider`` (see :meth:`Slider.from_widget` for its positions).

    The returned :class:`Explorer` is displayed with one mime bundle holding

    * ``application/vnd.jupyter.widget-view+json``: the live widget -- the sliders and the
      figure, redrawn by ``draw`` on every change (JupyterLab, Notebook, VS Code);
    * ``text/html``: a kernel-free control for the static site -- an ``<input type="range">``
      per slider with the same label and positions, the precomputed PNGs as data URIs, and a
      few lines of inline JavaScript that swap the image. Nothing is loaded from anywhere: it
      works on a ``file://`` page. The book's ``nb_mime_priority_overrides`` makes the HTML
      builder prefer it to the widget view;
    * ``image/png``: the figure at the defaults, for other builders (LaTeX) and viewers.

    Which positions are precomputed (``static``):

    * ``"axes"`` (default): the figure at the defaults, and for each slider the figure at each
      of its positions with every other slider at its default -- ``1 + sum(n_i - 1)`` images.
      On the static page, moving a slider puts the others back to their defaults, so the
      sliders always show what the figure shows.
    * ``"grid"``: every combination -- ``prod(n_i)`` images; the sliders move independently.

    ``draw`` is called once per precomputed position, in that order (the defaults first;
    ``"grid"`` in :func:`itertools.product` order), with the slider values as keyword
    arguments; identical images are stored once. More than ``max_images`` positions is a
    ValueError. ``alt`` is the images' alternative text (the slider values are appended).

    Parameters
    ----------
    draw : callable
        ``draw(fig, **values)``, drawing into the given matplotlib figure.
    figsize : tuple of float, optional
        The figure's (width, height), each in (0, 30] inches (default (8, 4)).
    dpi : float, optional
        The figure's resolution, in [10, 400] dots per inch (default 100).
    static : {"axes", "grid"}, optional
        Which positions are precomputed (default ``"axes"``).
    max_images : int, optional
        The most precomputed positions allowed (default 64).
    alt : str or None, optional
        The images' alternative text; None (default) for ``"Figure"``.
    **sliders : Slider or ipywidgets slider
        The sliders, at least one, by the keyword ``draw`` receives their values under: each
        a :class:`Slider` or an ipywidgets ``IntSlider``, ``FloatSlider`` or
        ``SelectionSlider``.

    Returns
    -------
    explorer : Explorer
        The interactive figure, its static positions drawn.

    Raises
    ------
    ValueError
        If ``draw`` is not callable, ``figsize``, ``dpi`` or ``static`` is out of its range,
        no slider is given, a slider is not a :class:`Slider` or a slider widget, or more than
        ``max_images`` positions would be precomputed.
    """
    if not callable(draw):
        raise ValueError(f"explorer(): draw must be callable, got {draw!r}")
    try:
        w, h = (float(x) for x in figsize)
    except (TypeError, ValueError):
        raise ValueError(f"explorer(): figsize must be (width, height), got {figsize!r}") from None
    if not (0 < w <= 30 and 0 < h <= 30):
        raise ValueError(f"explorer(): figsize must be two sizes in (0, 30] inches, got {figsize!r}")
    if not (isinstance(dpi, (int, float)) and 10 <= dpi <= 400):
        raise ValueError(f"explorer(): dpi must be a number in [10, 400], got {dpi!r}")
    if static not in _STATIC_MODES:
        raise ValueError(f"explorer(): static must be one of {_STATIC_MODES}, got {static!r}")
    if not sliders:
        raise ValueError("explorer(): give at least one slider as a keyword argument")
    specs: dict[str, Slider] = {}
    given: dict[str, object] = {}
    for name, spec in sliders.items():
        if isinstance(spec, Slider):
            specs[name] = spec
            continue
        try:
            import ipywidgets as widgets
            is_widget = isinstance(spec, (widgets.IntSlider, widgets.FloatSlider,
                                          widgets.SelectionSlider))
        except ImportError:
            is_widget = False
        if not is_widget:
            raise ValueError(f"explorer(): slider {name!r} must be a worldmodel.book.Slider or an "
                             f"ipywidgets IntSlider/FloatSlider/SelectionSlider, got "
                             f"{type(spec).__name__} {spec!r}")
        try:
            specs[name] = Slider.from_widget(spec)
        except ValueError as err:
            raise ValueError(f"explorer(): slider {name!r}: {err}") from None
        given[name] = spec
    counts = [len(s.values) for s in specs.values()]
    n_images = math.prod(counts) if static == "grid" else 1 + sum(n - 1 for n in counts)
    if n_images > max_images:
        raise ValueError(f"explorer(): static={static!r} needs {n_images} images for the sliders "
                         f"{', '.join(f'{n} ({c})' for n, c in zip(specs, counts))}; more than "
                         f"max_images={max_images}: use fewer positions"
                         + (" or static='axes'" if static == "grid" else ""))
    return Explorer(draw, specs, given, figsize=(w, h), dpi=float(dpi), static=static, alt=alt)
