"""Fixtures for the site test: serve the built book on 127.0.0.1 and open it in Chromium.

The book must be built first (`make book`, which also vendors the widget JavaScript with
tools/vendor_web.sh); Debian's Chromium must be at /usr/bin/chromium
(tools/ensure_chromium.sh). Playwright drives that browser through `executable_path`: its
own browser download is never used.

Every page is opened once, in a fresh browser context (a first visit: empty cache and
storage), and everything the checks need is recorded while it loads: console errors, page
errors, every request, and the responses. A request to any host but 127.0.0.1 is recorded
and aborted, so nothing leaves the machine.
"""

from __future__ import annotations

import dataclasses
import functools
import http.server
import os
import pathlib
import posixpath
import re
import threading
import time
from urllib.parse import urlsplit

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

ROOT = pathlib.Path(__file__).resolve().parents[2]
SITE = ROOT / "_build" / "html"
CHROMIUM = os.environ.get("WORLDMODEL_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--headless",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
LOCAL_HOST = "127.0.0.1"
VIEWPORT = {"width": 1280, "height": 900}
# generous per-step timeouts (ms); a page normally settles in 1-3 s
LOAD_TIMEOUT = 30_000
STEP_TIMEOUT = 20_000

_REFRESH = re.compile(
    r"""<meta\s+http-equiv=["']?refresh["']?\s+content=["']?\s*\d+\s*;\s*url=([^"'>\s]+)""",
    re.IGNORECASE,
)


def redirect_target(path: str) -> str | None:
    """The page a <meta http-equiv="Refresh"> page forwards to, relative to the site root."""
    match = _REFRESH.search((SITE / path).read_text(encoding="utf-8", errors="replace"))
    if not match:
        return None
    return posixpath.normpath(posixpath.join(posixpath.dirname(path), match.group(1)))


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002 - signature of the base class
        pass

    def send_head(self):
        # Chromium asks every server for /favicon.ico by itself. The book declares no icon,
        # and under a path prefix that URL is not the book's anyway: answer "no content"
        # instead of a 404 that would show up as a console error on every page.
        if urlsplit(self.path).path == "/favicon.ico" and not (SITE / "favicon.ico").exists():
            self.send_response(204)
            self.end_headers()
            return None
        return super().send_head()


@pytest.fixture(scope="session")
def site_url():
    """Serve _build/html on 127.0.0.1 on a free port for the whole session."""
    if not (SITE / "index.html").is_file() or not (SITE / "book").is_dir():
        pytest.fail(
            f"{SITE.relative_to(ROOT)} is missing or incomplete: build the book first with "
            "`make book` (it vendors the widget JavaScript and runs jupyter-book build)",
            pytrace=False,
        )
    if not (SITE / "vendor" / "html-manager" / "dist" / "embed-amd.js").is_file():
        pytest.fail(
            f"{SITE.relative_to(ROOT)}/vendor/ is missing: run `make book` (its `vendor` step "
            "runs tools/vendor_web.sh before the build)",
            pytrace=False,
        )
    handler = functools.partial(_QuietHandler, directory=str(SITE))
    server = http.server.ThreadingHTTPServer((LOCAL_HOST, 0), handler)
    server.daemon_threads = True
    thread = threading.Thread(target=server.serve_forever, name="site-server", daemon=True)
    thread.start()
    try:
        yield f"http://{LOCAL_HOST}:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)


@pytest.fixture(scope="session")
def browser():
    if not os.access(CHROMIUM, os.X_OK):
        pytest.fail(
            f"{CHROMIUM} is missing: run `bash tools/ensure_chromium.sh` (installs Debian's "
            "chromium)",
            pytrace=False,
        )
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            yield chromium
        finally:
            chromium.close()


@dataclasses.dataclass
class Visit:
    """One page, opened and settled, with what happened while it loaded."""

    path: str
    url: str
    page: object  # playwright.sync_api.Page
    console_errors: list[tuple[str, str]] = dataclasses.field(default_factory=list)  # text, url
    page_errors: list[str] = dataclasses.field(default_factory=list)
    external_requests: list[str] = dataclasses.field(default_factory=list)
    failed_requests: list[str] = dataclasses.field(default_factory=list)
    bad_responses: list[str] = dataclasses.field(default_factory=list)
    responses: dict[str, int] = dataclasses.field(default_factory=dict)
    timeouts: list[str] = dataclasses.field(default_factory=list)  # what never got ready
    load_seconds: float = 0.0

    def js(self, expression: str, arg=None):
        return self.page.evaluate(expression, arg)


def _is_local(url: str) -> bool:
    parts = urlsplit(url)
    if parts.scheme in ("data", "blob", "about"):
        return True
    return parts.scheme in ("http", "https", "ws", "wss") and parts.hostname == LOCAL_HOST


def _wait(visit: Visit, what: str, expression: str, arg=None) -> bool:
    """Wait until `expression` is truthy in the page; on a timeout note `what` and go on."""
    try:
        visit.page.wait_for_function(expression, arg=arg, timeout=STEP_TIMEOUT)
        return True
    except PlaywrightTimeoutError:
        visit.timeouts.append(f"{what} (not within {STEP_TIMEOUT / 1000:.0f} s)")
        return False


def _settle(visit: Visit) -> None:
    """Wait for MathJax, the widgets and every image, scrolling through the page once."""
    page = visit.page
    if page.locator(".math").count():
        if _wait(visit, "MathJax 3 started",
                 "() => window.MathJax && MathJax.startup && MathJax.startup.promise"):
            page.evaluate("async () => { await MathJax.startup.promise; }")
    views = page.locator('script[type="application/vnd.jupyter.widget-view+json"]').count()
    if views:
        # embed-amd.js puts a .widget-subarea before each view script and fills it
        _wait(
            visit,
            f"{views} widget views rendered",
            """(n) => {
                const areas = document.querySelectorAll('.widget-subarea');
                return areas.length >= n &&
                    [...areas].every((a) => a.querySelector('.jupyter-widgets'));
            }""",
            views,
        )
    # scroll through the page so that lazy images load, then back to the top
    page.evaluate(
        """async () => {
            const step = Math.max(200, window.innerHeight - 100);
            for (let y = 0; y < document.documentElement.scrollHeight; y += step) {
                window.scrollTo(0, y);
                await new Promise((r) => setTimeout(r, 30));
            }
            window.scrollTo(0, document.documentElement.scrollHeight);
            await new Promise((r) => setTimeout(r, 30));
            window.scrollTo(0, 0);
        }"""
    )
    _wait(visit, "every image loaded", "() => [...document.images].every((img) => img.complete)")
    try:
        page.wait_for_load_state("networkidle", timeout=5_000)
    except PlaywrightTimeoutError:  # a page that keeps polling is judged by the checks
        pass


@pytest.fixture(scope="session")
def visit(browser, site_url):
    """visit(path) -> Visit: the page opened and settled, once per session."""
    cache: dict[str, Visit | Exception] = {}
    contexts = []

    def open_page(path: str) -> Visit:
        if path in cache:
            cached = cache[path]
            if isinstance(cached, Exception):
                pytest.fail(f"{path} did not load: {cached}", pytrace=False)
            return cached
        context = browser.new_context(
            viewport=VIEWPORT, color_scheme="light", service_workers="block"
        )
        contexts.append(context)
        url = f"{site_url}/{path}"
        page = context.new_page()
        v = Visit(path=path, url=url, page=page)

        def route(route_, request):
            if _is_local(request.url):
                route_.continue_()
            else:
                v.external_requests.append(f"{request.method} {request.url}")
                route_.abort("blockedbyclient")

        context.route("**/*", route)
        page.on(
            "console",
            lambda msg: v.console_errors.append((msg.text, msg.location.get("url", "")))
            if msg.type == "error"
            else None,
        )
        page.on("pageerror", lambda err: v.page_errors.append(str(err.message or err)))
        page.on(
            "websocket",
            lambda ws: None if _is_local(ws.url) else v.external_requests.append(f"WS {ws.url}"),
        )

        def on_failed(request):
            if _is_local(request.url):
                v.failed_requests.append(f"{request.url}: {request.failure}")

        def on_response(response):
            v.responses[response.url] = response.status
            if response.status >= 400 and _is_local(response.url):
                v.bad_responses.append(f"{response.status} {response.url}")

        page.on("requestfailed", on_failed)
        page.on("response", on_response)

        start = time.monotonic()
        try:
            page.goto(url, wait_until="load", timeout=LOAD_TIMEOUT)
            target = redirect_target(path)
            if target is not None:  # the root index.html forwards to book/index.html
                page.wait_for_url(f"{site_url}/{target}", timeout=LOAD_TIMEOUT)
                page.wait_for_load_state("load", timeout=LOAD_TIMEOUT)
            _settle(v)
        except Exception as err:  # noqa: BLE001 - reported by every test of this page
            cache[path] = err
            raise
        v.load_seconds = time.monotonic() - start
        cache[path] = v
        return v

    yield open_page
    for context in contexts:
        context.close()
