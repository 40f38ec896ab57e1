"""The built site works offline, as a reader sees it in Chromium.

For every page of the book (index.html and _build/html/book/*.html): no console or page
errors, no request to a host other than 127.0.0.1 (such requests are also blocked), no failed
or 4xx/5xx local request, every font a stylesheet declares is served, every image loaded,
math typeset by the site's own MathJax 3, and any ipywidgets view rendered from the vendored
html-manager. Chapter 2.1 is checked in detail (equations (2.1)-(2.14), the five sliders of its
camera explorer) and screenshotted to _build/screenshots/ch2_1_geometry.png. The interactive
figures (book.explorer) are driven in test_explorers.py.

Run `make book` first; `make site` (or `make test`) runs this after the build.
"""

from __future__ import annotations

import json
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SITE = ROOT / "_build" / "html"  # the same as conftest.SITE
SCREENSHOTS = ROOT / "_build" / "screenshots"

# Console messages of type "error" and uncaught page errors that come from the pinned
# toolchain, not from the book, each with its cause. Anything not matched here fails the
# test; drop an entry once its cause is fixed.
KNOWN_PAGE_ERRORS: dict[str, str] = {}
# (the duplicated inline scripts of Sphinx 7.4.7 are removed by book/_ext/site_fixes.py, and
# the theme's "invalid theme mode" message by html_context.default_mode in _config.yml)
KNOWN_CONSOLE_ERRORS: dict[str, str] = {}


def known(message: str, table: dict[str, str]) -> bool:
    return any(re.fullmatch(pattern, message.strip()) for pattern in table)


def site_pages() -> list[str]:
    """The pages to check, relative to the site root: index.html and every book page."""
    if not SITE.is_dir():
        return []
    pages = sorted(p.relative_to(SITE).as_posix() for p in (SITE / "book").rglob("*.html"))
    return ["index.html", *pages]


def page_html(path: str) -> str:
    return (SITE / path).read_text(encoding="utf-8", errors="replace")


PAGES = site_pages() or ["index.html"]  # without a build the fixtures fail with a hint
MATH_PAGES = [p for p in PAGES if (SITE / p).is_file() and 'class="math' in page_html(p)]
WIDGET_PAGES = [
    p for p in PAGES
    if (SITE / p).is_file() and "application/vnd.jupyter.widget-view+json" in page_html(p)
    and not p.startswith("book/api/")       # the reference names the MIME type, has no widget
]
GEOMETRY = "book/ch2_1_geometry.html"
GEOMETRY_EQUATIONS = [f"(2.{n})" for n in range(1, 15)]
# the modules embed-amd.js bundles; any other model module would be fetched from the
# `data-jupyter-widgets-cdn` folder, which holds nothing
BUNDLED_WIDGET_MODULES = {
    "@jupyter-widgets/base",
    "@jupyter-widgets/controls",
    "@jupyter-widgets/output",
}
VENDORED = [
    "vendor/require.min.js",
    "vendor/widgets-shim.js",
    "vendor/html-manager/dist/embed-amd.js",
]

pages = pytest.mark.parametrize("path", PAGES)


def widget_states(html: str) -> list[dict]:
    scripts = re.findall(
        r'<script type="application/vnd\.jupyter\.widget-state\+json">(.*?)</script>',
        html,
        flags=re.DOTALL,
    )
    return [json.loads(s) for s in scripts]


@pages
def test_page_settles(visit, path):
    """MathJax finished, every widget view rendered, every image complete."""
    v = visit(path)
    assert not v.timeouts, f"{path}: never ready: " + "; ".join(v.timeouts)


@pages
def test_no_console_errors(visit, path):
    v = visit(path)
    errors = [f"{text} (at {where})" for text, where in v.console_errors
              if not known(text, KNOWN_CONSOLE_ERRORS)]
    assert not errors, f"{path}: console errors:\n" + "\n".join(errors)


@pages
def test_no_page_errors(visit, path):
    v = visit(path)
    errors = [e for e in v.page_errors if not known(e, KNOWN_PAGE_ERRORS)]
    assert not errors, f"{path}: uncaught JavaScript errors:\n" + "\n".join(errors)


@pages
def test_no_request_leaves_localhost(visit, path):
    v = visit(path)
    assert not v.external_requests, f"{path}: requests to other hosts (blocked):\n" + "\n".join(
        v.external_requests
    )


@pages
def test_local_resources_load(visit, path):
    v = visit(path)
    problems = v.failed_requests + v.bad_responses
    assert not problems, f"{path}: local requests that failed:\n" + "\n".join(problems)


@pages
def test_fonts_are_served(visit, path):
    """Every url() of every @font-face rule resolves to a local file (also unused ones)."""
    v = visit(path)
    results = v.js(
        """async () => {
            const urls = new Set();
            for (const sheet of document.styleSheets) {
                let rules;
                try { rules = sheet.cssRules; } catch (e) { continue; }
                const base = sheet.href || document.baseURI;
                for (const rule of rules) {
                    if (!(rule instanceof CSSFontFaceRule)) continue;
                    const src = rule.style.getPropertyValue('src');
                    for (const m of src.matchAll(/url\\(\\s*["']?([^"')]+)["']?\\s*\\)/g)) {
                        if (!m[1].startsWith('data:')) urls.add(new URL(m[1], base).href);
                    }
                }
            }
            const out = [];
            for (const url of urls) {
                let status;
                try { status = (await fetch(url, {method: 'HEAD'})).status; }
                catch (e) { status = String(e); }
                out.push([url, status]);
            }
            return out;
        }"""
    )
    bad = [f"{status} {url}" for url, status in results if status != 200]
    assert not bad, f"{path}: fonts that are not served:\n" + "\n".join(bad)


@pages
def test_images_loaded(visit, path):
    v = visit(path)
    images = v.js(
        """() => [...document.images].map((img) => ({
            src: img.currentSrc || img.src, complete: img.complete, width: img.naturalWidth,
        }))"""
    )
    broken = [i["src"][:120] for i in images if not (i["complete"] and i["width"] > 0)]
    assert not broken, f"{path}: images that did not load:\n" + "\n".join(broken)


@pytest.mark.parametrize("path", MATH_PAGES)
def test_math_typeset(visit, path):
    v = visit(path)
    math = v.js(
        """() => {
            const nodes = [...document.querySelectorAll('span.math, div.math')];
            return {
                total: nodes.length,
                untypeset: nodes.filter((n) => !n.querySelector('mjx-container'))
                                .map((n) => n.textContent.trim().slice(0, 80)),
                errors: [...document.querySelectorAll('mjx-merror')]
                            .map((n) => n.getAttribute('data-mjx-error') || n.textContent),
                version: window.MathJax && window.MathJax.version,
            };
        }"""
    )
    assert math["total"], f"{path}: no math in the DOM"
    assert str(math["version"]).startswith("3."), f"{path}: no MathJax 3: {math['version']}"
    mathjax = [u for u in v.responses if u.split("?")[0].endswith("/_static/mathjax/tex-chtml.js")]
    assert mathjax, f"{path}: MathJax was not loaded from the site's _static/mathjax/"
    assert all(v.responses[u] == 200 for u in mathjax), f"{path}: local MathJax not served"
    assert not math["untypeset"], f"{path}: math left as TeX:\n" + "\n".join(math["untypeset"])
    assert not math["errors"], f"{path}: MathJax errors: {math['errors']}"


def test_geometry_equation_numbers(visit):
    """Chapter 2.1 shows its displayed equations, numbered (2.1)-(2.14) as in the thesis."""
    v = visit(GEOMETRY)
    blocks = v.js(
        """() => [...document.querySelectorAll('div.math')].map((d) => {
            const no = d.querySelector('.eqno');
            const box = d.getBoundingClientRect();
            return {
                id: d.id,
                number: no ? no.textContent.replace('#', '').trim() : null,
                text: d.textContent,
                typeset: !!d.querySelector('mjx-container[display="true"]'),
                visible: box.width > 0 && box.height > 0 &&
                    (!no || no.getBoundingClientRect().width > 0),
            };
        })"""
    )
    for number in GEOMETRY_EQUATIONS:
        # Sphinx writes the number in a span.eqno; a \tag would be in MathJax's own output
        hits = [
            b for b in blocks
            if b["number"] == number or (b["number"] is None and number in b["text"])
        ]
        assert hits, f"equation {number} is not shown on {GEOMETRY}"
        for b in hits:
            assert b["typeset"], f"equation {number} ({b['id']}) is not typeset as display math"
            assert b["visible"], f"equation {number} ({b['id']}) or its number is not visible"


@pytest.mark.parametrize("path", WIDGET_PAGES)
def test_widgets_rendered(visit, path):
    v = visit(path)
    for url in VENDORED:
        status = [s for u, s in v.responses.items() if u.split("?")[0].endswith("/" + url)]
        assert status == [200], f"{path}: /{url} was not served from the site (got {status})"
    for state in widget_states(page_html(path)):
        modules = {m["model_module"] for m in state["state"].values()}
        assert modules <= BUNDLED_WIDGET_MODULES, (
            f"{path}: widget modules {sorted(modules - BUNDLED_WIDGET_MODULES)} are not bundled "
            "in embed-amd.js; vendor them (tools/vendor_web.sh) or they load from a CDN"
        )
    rendered = v.js(
        """() => ({
            views: document.querySelectorAll(
                'script[type="application/vnd.jupyter.widget-view+json"]').length,
            areas: [...document.querySelectorAll('.widget-subarea')]
                        .filter((a) => a.querySelector('.jupyter-widgets')).length,
            errors: [...document.querySelectorAll('.jupyter-widgets-error-widget')]
                        .map((e) => e.textContent.slice(0, 200)),
        })"""
    )
    assert rendered["areas"] == rendered["views"], f"{path}: {rendered}"
    assert not rendered["errors"], f"{path}: widgets failed to render: {rendered['errors']}"


def test_geometry_sliders(visit):
    """The camera explorer of chapter 2.1: five visible, labelled sliders with readouts and
    the figure at the default values, once, in its section (no second, static copy)."""
    v = visit(GEOMETRY)
    section = v.page.locator("#explorer-camera-height-tilt-and-roll")
    sliders = section.locator(".wm-explorer input[type=range]")
    assert sliders.count() == 5, f"{sliders.count()} sliders on {GEOMETRY}"
    labels = [t.strip() for t in section.locator(".wm-explorer label").all_inner_texts()]
    assert labels == ["height [mm]", "tilt [°]", "roll [°]", "pixel u", "pixel v"], labels
    readouts = [t.strip() for t in section.locator(".wm-explorer output").all_inner_texts()]
    assert readouts == ["150", "20", "0", "104", "120"], readouts
    for i in range(sliders.count()):
        assert sliders.nth(i).is_visible(), f"slider {i} is hidden"
    images = section.locator("img")
    assert images.count() == 1, f"{images.count()} images in the explorer's section"
    assert v.js("(img) => img.naturalWidth", images.first.element_handle()) > 0


def test_geometry_screenshot(visit):
    """Full-page screenshot of chapter 2.1 for a person to look at."""
    v = visit(GEOMETRY)
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    target = SCREENSHOTS / "ch2_1_geometry.png"
    v.page.evaluate("() => window.scrollTo(0, 0)")
    v.page.screenshot(path=str(target), full_page=True)
    assert target.stat().st_size > 50_000, f"{target} looks empty"
