"""The book's interactive figures work on the static site, without a kernel.

Every interactive figure is one ``book.explorer`` output: in Jupyter a live widget, on the
site a kernel-free control -- range inputs with labels and readouts, and the precomputed image
of each position (``nb_mime_priority_overrides`` in _config.yml makes the HTML builder take
that over the widget view). For every explorer on the built site this moves each slider over
all its positions (setting the range input's value and dispatching ``input`` and ``change``,
as a browser does, and once with the keyboard) and checks that the displayed image changes,
loads, and matches the readout; and that no explorer page carries a dead ipywidgets slider or a
matplotlib animation player beside it. Screenshots of each explorer go to _build/screenshots/.

Run `make book` first; the fixtures are in conftest.py.
"""

from __future__ import annotations

import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SITE = ROOT / "_build" / "html"
SCREENSHOTS = ROOT / "_build" / "screenshots"

#: page -> the explorers it must show, in page order: the id of the numbered figure the explorer
#: is (a thesis label), or of the section it sits in, and the number of sliders
EXPLORERS: dict[str, list[tuple[str, int]]] = {
    "book/ch2_1_geometry.html": [("explorer-camera-height-tilt-and-roll", 5)],
    "book/ch2_2_methods.html": [("fig-2-6", 2), ("fig-2-9", 4)],
    "book/ch2_3_errors.html": [("fig-2-12", 4)],
    "book/ch2_4_experiments.html": [("fig-explorer-true-pose", 1)],
    "book/ch3_constraints.html": [("fig-3-1", 1), ("fig-3-5", 2), ("fig-3-6", 1)],
    "book/ch4_3_experiments.html": [("log-explorer", 3)],
}
EXPLORER_PAGES = list(EXPLORERS)
CASES = [(page, i) for page, items in EXPLORERS.items() for i in range(len(items))]


def _page_html(path: str) -> str:
    file = SITE / path
    return file.read_text(encoding="utf-8", errors="replace") if file.is_file() else ""


def _state(v, index: int) -> dict:
    """What explorer `index` of the page shows: slider values, readouts, the image."""
    return v.js(
        """(i) => {
            const root = document.querySelectorAll('.wm-explorer')[i];
            const img = root.querySelector('img.wm-explorer-image');
            return {
                values: [...root.querySelectorAll('input.wm-explorer-range')].map((r) => r.value),
                readouts: [...root.querySelectorAll('output.wm-explorer-readout')]
                    .map((o) => o.textContent),
                src: img.getAttribute('src'),
                alt: img.alt,
                complete: img.complete,
                width: img.naturalWidth,
            };
        }""",
        index,
    )


def _move(v, index: int, slider: int, position: int) -> None:
    """Set a range input as a script would, and fire the events a browser fires."""
    v.js(
        """([i, k, j]) => {
            const root = document.querySelectorAll('.wm-explorer')[i];
            const input = root.querySelectorAll('input.wm-explorer-range')[k];
            input.value = String(j);
            input.dispatchEvent(new Event('input', {bubbles: true}));
            input.dispatchEvent(new Event('change', {bubbles: true}));
        }""",
        [index, slider, position],
    )


def _data(v, index: int) -> dict:
    return json.loads(v.js(
        """(i) => document.querySelectorAll('.wm-explorer')[i]
                    .querySelector('script.wm-explorer-data').textContent""",
        index,
    ))


def test_every_explorer_page_is_built():
    """The interactive figures exist on the site as explorers (and nowhere else is expected)."""
    for page, items in EXPLORERS.items():
        html = _page_html(page)
        assert html, f"{page} is missing: build the book first (`make book`)"
        found = html.count('<div class="wm-explorer"')
        assert found == len(items), f"{page}: {found} explorers, expected {len(items)}"
    others = [p.relative_to(SITE).as_posix() for p in (SITE / "book").rglob("*.html")
              if p.relative_to(SITE).as_posix() not in EXPLORERS
              and 'class="wm-explorer"' in p.read_text(encoding="utf-8", errors="replace")]
    assert not others, f"explorers on pages this test does not know: {others} (add them above)"


@pytest.mark.parametrize("path", EXPLORER_PAGES)
def test_no_dead_widgets_or_players(visit, path):
    """An explorer page shows no ipywidgets view (a dead slider without a kernel), no
    matplotlib animation player, no "needs a running kernel" hint, and loads no widget JS."""
    v = visit(path)
    found = v.js(
        """() => ({
            widget_views: document.querySelectorAll(
                'script[type="application/vnd.jupyter.widget-view+json"]').length,
            widget_state: document.querySelectorAll(
                'script[type="application/vnd.jupyter.widget-state+json"]').length,
            widgets: document.querySelectorAll('.jupyter-widgets, .widget-slider').length,
            players: document.querySelectorAll('.animation, .anim-controls, .anim-slider').length,
            hints: /Move a slider|needs a running kernel/.test(document.body.innerText),
        })"""
    )
    assert found == {"widget_views": 0, "widget_state": 0, "widgets": 0, "players": 0,
                     "hints": False}, f"{path}: {found}"
    widget_js = [u for u in v.responses if "/vendor/html-manager/" in u or "require.min.js" in u]
    assert not widget_js, f"{path}: widget JavaScript loaded for no widget: {widget_js}"


@pytest.mark.parametrize("path, index", CASES)
def test_explorer_controls(visit, path, index):
    """Labelled, visible sliders with readouts, the image loaded, in the right figure, and the
    figure shown once: the explorer is the numbered figure, not an extra copy of it."""
    v = visit(path)
    where, n_sliders = EXPLORERS[path][index]
    info = v.js(
        """([i, where]) => {
            const root = document.querySelectorAll('.wm-explorer')[i];
            const box = (e) => { const r = e.getBoundingClientRect();
                                 return {w: Math.round(r.width), h: Math.round(r.height)}; };
            const inputs = [...root.querySelectorAll('input.wm-explorer-range')];
            const figure = root.closest('figure');
            const section = root.closest('section');
            return {
                inside: !!(root.closest('#' + where) ||
                           (section && section.id === where)),
                figure_images: figure ? figure.querySelectorAll('img').length : null,
                caption: figure ? !!figure.querySelector('figcaption .caption-number') : null,
                sliders: inputs.map((r) => {
                    const label = root.querySelector('label[for="' + r.id + '"]');
                    const out = r.parentElement.querySelector('output.wm-explorer-readout');
                    return {type: r.type, max: Number(r.max), box: box(r),
                            label: label ? label.textContent.trim() : '',
                            label_box: label ? box(label) : null,
                            readout: out ? out.textContent.trim() : ''};
                }),
                image: box(root.querySelector('img.wm-explorer-image')),
                note: root.querySelector('.wm-explorer-note').textContent,
            };
        }""",
        [index, where],
    )
    assert info["inside"], f"{path}: explorer {index} is not in #{where}"
    assert len(info["sliders"]) == n_sliders, f"{path} #{where}: {info['sliders']}"
    for s in info["sliders"]:
        assert s["type"] == "range" and s["max"] >= 1, f"{path} #{where}: {s}"
        assert s["box"]["w"] >= 80 and s["box"]["h"] >= 10, f"{path} #{where}: slider {s}"
        assert s["label"] and s["label_box"]["w"] > 0, f"{path} #{where}: unlabelled {s}"
        assert s["readout"], f"{path} #{where}: no readout {s}"
    assert info["image"]["w"] >= 300 and info["image"]["h"] >= 150, f"{path}: {info['image']}"
    assert "Kernel-free view" in info["note"]
    if where.startswith(("fig-", "log-")):
        assert info["caption"], f"{path} #{where}: the figure lost its numbered caption"
        assert info["figure_images"] == 1, f"{path} #{where}: {info['figure_images']} images"


@pytest.mark.parametrize("path, index", CASES)
def test_explorer_sliders_change_the_figure(visit, path, index):
    """Move every slider over every position: the image changes with it (and loads), the
    readout follows, the other sliders return to their defaults ("axes" mode); back at the
    defaults the figure is the static one again."""
    v = visit(path)
    data = _data(v, index)
    start = _state(v, index)
    defaults = [str(d) for d in data["defaults"]]
    assert start["values"] == defaults and start["complete"] and start["width"] > 0
    assert start["readouts"] == [r[d] for r, d in zip(data["readouts"], data["defaults"])]
    for k, readouts in enumerate(data["readouts"]):
        seen = {start["src"]}
        previous = start["src"]
        for j in [p for p in range(len(readouts)) if p != data["defaults"][k]]:
            _move(v, index, k, j)
            now = _state(v, index)
            assert now["values"][k] == str(j)
            if data["mode"] == "axes":
                assert [x for i, x in enumerate(now["values"]) if i != k] == \
                       [x for i, x in enumerate(defaults) if i != k], "others not reset"
            assert now["readouts"][k] == readouts[j]
            assert now["src"] != previous, (
                f"{path} #{EXPLORERS[path][index][0]}: slider {k} ({data['labels'][k]}) to "
                f"{readouts[j]}: the image did not change")
            assert readouts[j] in now["alt"]
            v.page.wait_for_function(
                """(i) => { const img = document.querySelectorAll('.wm-explorer')[i]
                                .querySelector('img.wm-explorer-image');
                            return img.complete && img.naturalWidth > 0; }""",
                arg=index, timeout=5_000)
            seen.add(now["src"])
            previous = now["src"]
        assert len(seen) == len(readouts), (
            f"{path}: slider {k} ({data['labels'][k]}): {len(seen)} distinct images for "
            f"{len(readouts)} positions")
        _move(v, index, k, data["defaults"][k])
        assert _state(v, index)["src"] == start["src"], "back at the defaults: not the static figure"


@pytest.mark.parametrize("path", EXPLORER_PAGES)
def test_explorer_keyboard(visit, path):
    """A real key press on a slider (no synthetic event) changes the figure."""
    v = visit(path)
    before = _state(v, 0)
    data = _data(v, 0)
    key = "ArrowRight" if data["defaults"][0] < len(data["readouts"][0]) - 1 else "ArrowLeft"
    handle = v.page.locator(".wm-explorer").first.locator("input.wm-explorer-range").first
    handle.focus()
    v.page.keyboard.press(key)
    after = _state(v, 0)
    assert after["values"][0] != before["values"][0] and after["src"] != before["src"]
    v.page.keyboard.press("ArrowLeft" if key == "ArrowRight" else "ArrowRight")
    assert _state(v, 0)["src"] == before["src"]


@pytest.mark.parametrize("path, index", CASES)
def test_explorer_screenshot(visit, path, index):
    """A screenshot of each explorer (its figure with the caption) for a person to look at."""
    v = visit(path)
    root = v.page.locator(".wm-explorer").nth(index)
    figure = root.locator("xpath=ancestor::figure[1]")
    target = figure if figure.count() else root
    v.page.evaluate("() => document.activeElement && document.activeElement.blur()")
    target.scroll_into_view_if_needed()
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    name = re.sub(r"\W+", "-", f"explorer-{pathlib.Path(path).stem}-{EXPLORERS[path][index][0]}")
    out = SCREENSHOTS / f"{name}.png"
    target.screenshot(path=str(out))
    assert out.stat().st_size > 10_000, f"{out} looks empty"
    v.page.evaluate("() => window.scrollTo(0, 0)")
