"""The readability check every figure of the book passes before it is glued.

:func:`readability` measures a matplotlib figure as the site shows it (scaled into the text
column, :data:`COLUMN_PX`): the smallest text at display size, axis labels with units
(:data:`UNITS`), overlapping texts. :func:`check_figure` raises on a problem, so the build fails
on an unreadable figure (:func:`worldmodel.book.glue_figure` calls it).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import re

import matplotlib.pyplot as plt

from worldmodel.book.interactive import Explorer
from worldmodel.plotting import is_diagram

__all__ = ["COLUMN_PX", "MIN_TEXT_PX", "MIN_PANEL_PX", "UNITS", "Readability", "readability", "check_figure"]


# --------------------------------------------------------------------------- readability check

#: Display geometry of the book's HTML pages, measured with Chromium at a 1280 px wide viewport
#: (pydata/sphinx-book theme of jupyter-book 1.x): the content column is 688 px wide and the
#: ``<img>`` of a figure wider than the column is shown 672 px wide (``max-width: 100%`` of
#: the figure); narrower images are shown at their natural size, never enlarged.
COLUMN_PX = 672.0
#: The smallest text a figure may have at display size (CSS px, the font's em size as for
#: CSS ``font-size``). Measured on the same pages: body text 16 px; the theme's small print
#: (``<small>``, the navigation and table of contents, the explorers' slider labels) 14.4 px;
#: code and the footer 14 px; the smallest text the pages set in the content column is the
#: explorers' note (``.wm-explorer-note``, 0.8 em) at 12.8 px. A figure's text may not be
#: smaller than that: in matplotlib's DejaVu Sans, whose x-height (0.55 em) is larger than
#: the theme's sans-serif (about 0.5 em), 12.8 px reads about as large as 14 px of the page.
MIN_TEXT_PX = 12.8
#: Two texts whose boxes overlap by more than this (display px) collide.
OVERLAP_TOLERANCE_PX = 1.0
#: The narrowest a plot panel may be at display size (px, the axes' box without its tick
#: labels): two panels side by side in the 672 px column leave each about 290 px, so a row of
#: panels that narrow is stacked instead. Colour bars and insets (axes placed inside another
#: axes, :meth:`matplotlib.axes.Axes.inset_axes`) are parts of a panel and exempt.
MIN_PANEL_PX = 300.0

#: The units an axis label may end with, in brackets or parentheses: ``x (mm)``,
#: ``tilt β [°]``, ``time per step (ms)``, ``area (m²)``, ``speed (mm/s)``; a dimensionless
#: quantity says so: ``[–]``, ``(–)``, ``(dimensionless)``, ``(1)``; an index or a count
#: names what it counts: ``(frame)``, ``(count)``. A unit may carry a power of ten
#: (``(10³ mm)``, ``(1e3 mm)``). See :func:`readability`.
UNITS = frozenset({
    "mm", "cm", "m", "km", "µm", "μm", "px", "pixel", "pixels", "°", "deg", "degree", "degrees",
    "rad", "arcmin", "arcsec", "ns", "µs", "μs", "us", "ms", "s", "min", "h", "hz", "khz",
    "%", "‰", "ppm", "–", "-", "—", "1", "dimensionless", "count", "counts", "frame",
    "frames", "index", "step", "steps", "db", "mm²", "m²", "m^2", "mm^2", "cm²", "px²",
})
_UNIT_GROUP = re.compile(r"[\(\[]([^\(\)\[\]]+)[\)\]]\s*$")
_UNIT_TERM = re.compile(r"^(?:10(?:\^\{?-?\d+\}?|[⁻¹²³⁴⁵⁶⁷⁸⁹⁰]+)|1e-?\d+|\d+(?:\.\d+)?)?"
                        r"\s*([^\d\s⁻¹²³⁴⁵⁶⁷⁸⁹⁰^]+?)(?:\^?\{?-?\d\}?|[⁻¹²³]{1,2})?$")


def _unit_of(label: str) -> str | None:
    """The unit a label ends with, or None: the bracketed group at its end, if every term of
    it (split at ``/``, ``·`` and ``*``) is one of :data:`UNITS`, optionally with a power."""
    text = re.sub(r"\\mathrm\{([^}]*)\}", r"\1", label).replace("$", "").strip()
    match = _UNIT_GROUP.search(text)
    if not match:
        return None
    unit = match.group(1).strip()
    for term in re.split(r"\s*(?:/|·|⋅|\*|\bper\b)\s*", unit):
        term = term.strip()
        if term.lower() in UNITS:
            continue
        m = _UNIT_TERM.match(term)
        if not m or m.group(1).strip().lower() not in UNITS:
            return None
    return unit


def _is_categorical(tick_texts: list[str]) -> bool:
    """True if the tick labels name categories (words), not numbers."""
    for s in tick_texts:
        s = re.sub(r"\\[A-Za-z]+", "", s)
        if re.search(r"[^\W\d_]{2,}", s):
            return True
    return False


@dataclasses.dataclass
class Readability:
    """What :func:`readability` found: the display scale, the smallest text and the problems.

    Parameters
    ----------
    png_width : float
        Width of the figure's PNG (px), as the book saves it.
    scale : float
        Display width / PNG width (at most 1).
    min_text_px : float
        The smallest text at display size (px); inf without text.
    smallest : str
        Which text that is (its kind and its text).
    problems : list of str
        The problems found; empty if the figure is readable (then :attr:`ok` is True).
    """

    png_width: float            #: width of the figure's PNG (px), as the book saves it
    scale: float                #: display width / PNG width (at most 1)
    min_text_px: float          #: the smallest text at display size (px); inf without text
    smallest: str               #: which text that is
    problems: list[str]         #: empty if the figure is readable

    @property
    def ok(self) -> bool:
        return not self.problems


def _text_kinds(fig: plt.Figure) -> dict[int, str]:
    """id(text) -> what the text is (title, axis label, tick label, legend, ...)."""
    kinds: dict[int, str] = {}
    for t in (getattr(fig, "_suptitle", None), getattr(fig, "_supxlabel", None),
              getattr(fig, "_supylabel", None)):
        if t is not None:
            kinds[id(t)] = "figure title"
    for i, ax in enumerate(fig.axes):
        for t in (ax.title, getattr(ax, "_left_title", None), getattr(ax, "_right_title", None)):
            if t is not None:
                kinds[id(t)] = "title"
        for name in ("xaxis", "yaxis", "zaxis"):
            axis = getattr(ax, name, None)
            if axis is None:
                continue
            kinds[id(axis.label)] = f"{name[0]} label"
            kinds[id(axis.get_offset_text())] = f"{name[0]} offset"
            for tick in [*axis.majorTicks, *axis.minorTicks]:
                kinds[id(tick.label1)] = kinds[id(tick.label2)] = f"{name[0]} tick label"
        legend = ax.get_legend()
        if legend is not None:
            for t in [*legend.get_texts(), legend.get_title()]:
                kinds[id(t)] = "legend"
    for legend in fig.legends:
        for t in [*legend.get_texts(), legend.get_title()]:
            kinds[id(t)] = "legend"
    return kinds


def _drawn_texts(fig: plt.Figure):
    """Draw ``fig`` with Agg and return the renderer and, for every text that was drawn (visible,
    not empty), ``(text, centre (x, y), width, height, rotation)`` in figure pixels: the text's
    rotated box, measured while it is drawn (3-D texts are placed only then)."""
    from matplotlib import text as mtext
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if hasattr(fig.canvas, "get_renderer") else FigureCanvasAgg(fig)
    drawn: dict[int, tuple] = {}
    original = mtext.Text.draw

    def draw(self, renderer):
        original(self, renderer)
        if not self.get_visible() or not self.get_text().strip() or renderer is not current[0]:
            return
        bb = self.get_window_extent(renderer)
        rot = self.get_rotation() % 180.0
        if rot in (0.0, 90.0):
            w, h = (bb.width, bb.height) if rot == 0.0 else (bb.height, bb.width)
        else:
            with _attr(self, "_rotation", 0.0):
                flat = self.get_window_extent(renderer)
            w, h = flat.width, flat.height
        drawn[id(self)] = (self, ((bb.x0 + bb.x1) / 2, (bb.y0 + bb.y1) / 2), w, h, rot)

    current = [canvas.get_renderer()]
    mtext.Text.draw = draw
    try:
        canvas.draw()
    finally:
        mtext.Text.draw = original
    return canvas.get_renderer(), list(drawn.values())


class _attr:
    """Set an attribute for a ``with`` block (restores it after)."""

    def __init__(self, obj, name, value):
        self.obj, self.name, self.value = obj, name, value

    def __enter__(self):
        self.old = getattr(self.obj, self.name)
        setattr(self.obj, self.name, self.value)

    def __exit__(self, *exc):
        setattr(self.obj, self.name, self.old)


def _overlap(a, b) -> float:
    """How deep two rotated text boxes overlap (px, <= 0: apart): separating axis test."""
    (_, ca, wa, ha, ra), (_, cb, wb, hb, rb) = a, b
    axes = []
    for r in (ra, rb):
        t = math.radians(r)
        axes += [(math.cos(t), math.sin(t)), (-math.sin(t), math.cos(t))]
    depth = math.inf
    for ux, uy in axes:
        def radius(w, h, r):
            t = math.radians(r)
            return (w / 2 * abs(math.cos(t) * ux + math.sin(t) * uy)
                    + h / 2 * abs(-math.sin(t) * ux + math.cos(t) * uy))
        gap = abs((ca[0] - cb[0]) * ux + (ca[1] - cb[1]) * uy)
        depth = min(depth, radius(wa, ha, ra) + radius(wb, hb, rb) - gap)
    return depth


def _short(text: str, n: int = 40) -> str:
    s = " ".join(text.split())
    return s if len(s) <= n else s[: n - 1] + "…"


def _is_part_of_a_panel(ax) -> bool:
    """A colour bar or an inset: drawn inside or beside a panel, not a panel of its own."""
    if ax.get_label() == "<colorbar>" or getattr(ax, "_colorbar", None) is not None:
        return True
    locator = ax.get_axes_locator()
    return locator is not None and type(locator).__name__ == "_TransformedBoundsLocator"


def readability(fig: plt.Figure, *, png_width: float | None = None,
                column_px: float = COLUMN_PX, min_text_px: float = MIN_TEXT_PX,
                min_panel_px: float = MIN_PANEL_PX) -> Readability:
    """Check that ``fig`` is readable when the book shows it in its content column.

    The figure is drawn once (Agg). Its PNG is as wide as the book saves it -- the tight
    bounding box plus ``savefig.pad_inches`` at the figure's dpi, or ``png_width`` (px) for an
    image cropped otherwise (an :class:`Explorer`'s) -- and is shown
    ``scale = min(1, column_px / png_width)`` of that (:data:`COLUMN_PX`). The rules:

    1. **Text size.** Every drawn text -- titles, axis and tick labels, legends, annotations,
       texts -- is at least ``min_text_px`` (:data:`MIN_TEXT_PX`) at display size: a text of
       ``s`` pt is ``s * dpi / 72 * scale`` px.
    2. **Axis labels.** Every axis (x, y, and z of a 3-D axes) that shows tick labels has a
       label. Axes drawn with ``set_axis_off()`` and axes marked with
       :func:`~worldmodel.plotting.mark_diagram` are drawings and exempt; an axis without tick
       labels (a shared axis, ticks removed) needs none.
    3. **Units.** The label of a numeric axis ends with its unit in parentheses or brackets,
       one of :data:`UNITS` or a product/quotient/power of them: ``x (mm)``, ``tilt β [°]``,
       ``time (ms)``, ``share of frames (%)``, ``area (m²)``; a dimensionless quantity is
       marked ``[–]`` or ``(dimensionless)``; an index names what it counts, ``(frame)``.
       An axis whose tick labels are words (categories) needs a label but no unit.
    4. **Collisions.** No two drawn texts overlap by more than
       :data:`OVERLAP_TOLERANCE_PX` display px (rotated boxes; e.g. crowded tick labels).
    5. **Panel width.** Every visible axes -- a plot, an image, a drawing -- is at least
       ``min_panel_px`` (:data:`MIN_PANEL_PX`) wide at display size; colour bars and insets
       are exempt. Panels that would be narrower are stacked.

    Returns a :class:`Readability`; :func:`check_figure` raises on its problems.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to check; it is drawn once with Agg.
    png_width : float or None, optional
        Width of the figure's PNG (px) for an image cropped otherwise than the book saves a
        figure (an :class:`Explorer`'s); None (default) takes the tight bounding box plus
        ``savefig.pad_inches`` at the figure's dpi.
    column_px : float, optional
        Width of the content column (display px), default :data:`COLUMN_PX`.
    min_text_px : float, optional
        The smallest text allowed at display size (px), default :data:`MIN_TEXT_PX`.
    min_panel_px : float, optional
        The narrowest panel allowed at display size (px), default :data:`MIN_PANEL_PX`.

    Returns
    -------
    report : Readability
        The display scale, the smallest text and the problems found (empty if readable).
    """
    renderer, drawn = _drawn_texts(fig)
    dpi = fig.dpi
    if png_width is None:
        bb = fig.get_tightbbox(renderer)
        png_width = (bb.width + 2 * float(plt.rcParams["savefig.pad_inches"])) * dpi
    scale = min(1.0, column_px / png_width)
    kinds = _text_kinds(fig)
    problems: list[str] = []

    def kind(t) -> str:
        return kinds.get(id(t), "annotation" if hasattr(t, "xyann") else "text")

    # 1. text size
    small: dict[tuple[str, float], list[str]] = {}
    min_px, smallest = math.inf, ""
    for t, *_ in drawn:
        px = t.get_fontsize() * dpi / 72.0 * scale
        if px < min_px:
            min_px, smallest = px, f"{kind(t)} {_short(t.get_text(), 30)!r}"
        if px < min_text_px - 1e-6:
            small.setdefault((kind(t), round(px, 1)), []).append(_short(t.get_text(), 24))
    for (k, px), texts in sorted(small.items(), key=lambda kv: kv[0][1]):
        more = f" and {len(texts) - 2} more" if len(texts) > 2 else ""
        problems.append(f"{k} {', '.join(repr(s) for s in texts[:2])}{more} is {px:.1f} px "
                        f"at display size (< {min_text_px:g} px)")
    # 2./3. labels and units
    drawn_ids = {id(t) for t, *_ in drawn}
    for i, ax in enumerate(fig.axes):
        # an axis needs a label where it shows tick labels: axes drawn with set_axis_off()
        # (2-D or 3-D) draw none, and neither do shared axes with their tick labels hidden
        if not ax.get_visible() or is_diagram(ax):
            continue
        where = f"axes {i + 1}" + (f" ({_short(ax.get_title(), 30)!r})" if ax.get_title() else "")
        for name in ("xaxis", "yaxis", "zaxis"):
            axis = getattr(ax, name, None)
            if axis is None or not axis.get_visible():
                continue
            ticks = [tk for tick in [*axis.majorTicks, *axis.minorTicks]
                     for tk in (tick.label1, tick.label2) if id(tk) in drawn_ids]
            if not ticks:
                continue
            label = axis.label.get_text().strip() if id(axis.label) in drawn_ids else ""
            if not label:
                problems.append(f"{where}: the {name[0]} axis has no label")
            elif not _is_categorical([tk.get_text() for tk in ticks]) and _unit_of(label) is None:
                problems.append(f"{where}: the {name[0]} label {label!r} names no unit: end it "
                                f"with one in brackets, e.g. '(mm)', '(°)', '(ms)', '(%)', '[–]'")
    # 4. collisions
    for a, b in itertools.combinations(drawn, 2):
        depth = _overlap(a, b) * scale
        if depth > OVERLAP_TOLERANCE_PX:
            problems.append(f"{kind(a[0])} {_short(a[0].get_text(), 24)!r} and {kind(b[0])} "
                            f"{_short(b[0].get_text(), 24)!r} overlap ({depth:.0f} px)")
    # 5. panel width
    for i, ax in enumerate(fig.axes):
        if not ax.get_visible() or _is_part_of_a_panel(ax):
            continue
        width = ax.get_window_extent(renderer).width * scale
        if width < min_panel_px - 0.5:
            where = f"axes {i + 1}" + (f" ({_short(ax.get_title(), 30)!r})"
                                       if ax.get_title() else "")
            problems.append(f"{where} is {width:.0f} px wide at display size "
                            f"(< {min_panel_px:g} px): stack the panels")
    return Readability(png_width=float(png_width), scale=scale, min_text_px=min_px,
                       smallest=smallest, problems=problems)


def _explorer_readability(e: Explorer) -> Readability:
    """:func:`readability` of an explorer's default image (drawn anew, cropped like the
    precomputed images)."""
    fig = plt.figure(figsize=e.figsize, dpi=e.dpi)
    try:
        e.draw(fig, **e.values_at(e.default_key))
        return readability(fig, png_width=e.box[2] - e.box[0])
    finally:
        plt.close(fig)


def check_figure(figure, name: str):
    """Raise a ValueError naming ``name`` unless ``figure`` passes :func:`readability`.

    ``figure`` is a matplotlib figure, or an :class:`Explorer`, whose default image is
    checked; it is returned (so that ``check_figure(explorer(...), "name")`` can end a cell).

    Parameters
    ----------
    figure : matplotlib.figure.Figure or Explorer
        The figure to check.
    name : str
        The figure's name, for the error message.

    Returns
    -------
    figure : matplotlib.figure.Figure or Explorer
        ``figure`` itself, unchanged.

    Raises
    ------
    ValueError
        If ``figure`` is not a matplotlib figure or an explorer, or is not readable at the
        book's column width (the message lists the problems).
    """
    if isinstance(figure, Explorer):
        report = _explorer_readability(figure)
    elif isinstance(figure, plt.Figure):
        report = readability(figure)
    else:
        raise ValueError(f"check_figure({name!r}): not a matplotlib figure or an explorer: "
                         f"{type(figure).__name__}")
    if report.problems:
        raise ValueError(
            f"figure {name!r} is not readable at the book's column width ({COLUMN_PX:g} px; "
            f"its {report.png_width:.0f} px PNG is shown at {report.scale:.2f}): "
            + "; ".join(report.problems))
    return figure
