"""Rerunning chapters in JupyterLab, as a reader does after `make lab`, in Chromium.

This starts JupyterLab the way `make lab` does (tools/lab.sh: the server options in
lab/jupyter_server_config.py, the settings overrides in lab/settings/overrides.json) on a free
port, with empty user settings, workspaces and config dirs, and reads the URL with its token
from what the server prints. In Debian's Chromium (driven by Playwright, as tests/site does) it
then opens two chapters by double-click in the file browser and checks, for each:

* it opens as a notebook (not as Markdown text) with the chapters' kernel running ("Python 3
  (worldmodel)", idle -- not "No Kernel"), and the tab is not marked modified;
* Run All runs every code cell, and no cell has an error output;
* in chapter 3, every interactive figure (figs. 3.1, 3.5 and 3.6) is a live widget that has
  loaded (no "Loading widget..."), and moving its first slider redraws it: the pixels of the
  figure change (screenshots before and after, in _build/screenshots/lab/);
* saving the executed chapter (what autosave does) writes exactly the file in git -- no
  outputs, no header change -- and the tab closes without asking to save.

Afterwards `git status` shows book/ and exercises/ as before. Throughout, no request leaves
127.0.0.1, no "Jupyter news" notification shows up, and the browser logs no "Exception opening
new comm" (widgets whose comm failed to open) and no uncaught error.

Needs `make install` (.venv with JupyterLab, jupytext, ipywidgets) and /usr/bin/chromium
(tools/ensure_chromium.sh). WORLDMODEL_JUPYTER names another jupyter executable than
.venv/bin/jupyter, WORLDMODEL_CHROMIUM another Chromium.
"""

from __future__ import annotations

import dataclasses
import difflib
import io
import itertools
import os
import pathlib
import re
import signal
import socket
import subprocess
import time
from urllib.parse import urlsplit

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
JUPYTER = os.environ.get("WORLDMODEL_JUPYTER", str(ROOT / ".venv" / "bin" / "jupyter"))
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
VIEWPORT = {"width": 1400, "height": 1000}
SCREENSHOTS = ROOT / "_build" / "screenshots" / "lab"

#: the chapters opened, in order; each runs in well under a minute
CHAPTERS = ["book/ch2_1_geometry.md", "book/ch3_constraints.md"]
#: the chapter whose interactive figures are moved, and how many it has (figs. 3.1, 3.5, 3.6)
INTERACTIVE = "book/ch3_constraints.md"
N_EXPLORERS = 3
WATCHED = ["book", "exercises"]

# generous timeouts (ms); on 2 cores the server starts in ~5 s, a kernel in ~2 s
START_TIMEOUT = 90
UI_TIMEOUT = 60_000
RUN_TIMEOUT = 180_000


def kernel_display_name() -> str:
    """The name `make install` registers the chapters' kernel "python3" under (Makefile)."""
    match = re.search(r"^KERNEL_DISPLAY_NAME := (.+)$",
                      (ROOT / "Makefile").read_text(encoding="utf-8"), flags=re.M)
    assert match, "Makefile: no `KERNEL_DISPLAY_NAME := ...` line"
    return match.group(1).strip()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _git_status() -> str:
    return subprocess.run(["git", "status", "--porcelain", "--", *WATCHED], cwd=ROOT,
                          capture_output=True, text=True, check=True).stdout


@dataclasses.dataclass
class Lab:
    url: str  # as printed, with the token
    log: pathlib.Path

    def log_text(self) -> str:
        return self.log.read_text(encoding="utf-8", errors="replace")


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    """JupyterLab started by tools/lab.sh (as `make lab` does) on a free port."""
    if not os.access(JUPYTER, os.X_OK):
        pytest.fail(f"{JUPYTER} is missing: run `make install`", pytrace=False)
    home = tmp_path_factory.mktemp("lab")
    env = dict(os.environ)
    env.update(
        WORLDMODEL_JUPYTER=JUPYTER,
        # a first start: no user config, settings or saved workspace of this machine
        JUPYTER_CONFIG_DIR=str(home / "config"),
        JUPYTERLAB_SETTINGS_DIR=str(home / "user-settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(home / "workspaces"),
        JUPYTER_RUNTIME_DIR=str(home / "runtime"),
    )
    env.pop("JUPYTER_CONFIG_PATH", None)
    port = _free_port()
    log = home / "server.log"
    with open(log, "w", encoding="utf-8") as out:
        proc = subprocess.Popen(
            ["bash", str(ROOT / "tools" / "lab.sh"), f"--port={port}",
             "--ServerApp.port_retries=0",
             # window.jupyterapp, to read the cells' outputs and the kernel's state
             "--LabApp.expose_app_in_browser=True"],
            cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            start_new_session=True)
    lab_ = Lab(url="", log=log)
    try:
        printed = re.compile(rf"http://127\.0\.0\.1:{port}/lab/tree/book\?token=[0-9a-f]+")
        deadline = time.monotonic() + START_TIMEOUT
        while not lab_.url:
            match = printed.search(lab_.log_text())
            if match:
                lab_.url = match.group(0)
            elif proc.poll() is not None:
                pytest.fail(f"JupyterLab exited with {proc.returncode}:\n{lab_.log_text()}",
                            pytrace=False)
            elif time.monotonic() > deadline:
                pytest.fail(f"JupyterLab printed no URL with a token within {START_TIMEOUT} s:"
                            f"\n{lab_.log_text()}", pytrace=False)
            else:
                time.sleep(0.2)
        yield lab_
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)  # the server shuts its kernels down
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=10)


@dataclasses.dataclass
class Browser:
    page: object  # playwright.sync_api.Page
    console_errors: list[str] = dataclasses.field(default_factory=list)
    page_errors: list[str] = dataclasses.field(default_factory=list)
    external_requests: list[str] = dataclasses.field(default_factory=list)


@pytest.fixture(scope="module")
def browser(lab):
    """JupyterLab opened in Chromium at the printed URL, the file browser listed."""
    if not os.access(CHROMIUM, os.X_OK):
        pytest.fail(f"{CHROMIUM} is missing: run `bash tools/ensure_chromium.sh`",
                    pytrace=False)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            context = chromium.new_context(viewport=VIEWPORT, color_scheme="light")
            page = context.new_page()
            b = Browser(page=page)

            def route(route_, request):
                host = urlsplit(request.url).hostname
                if urlsplit(request.url).scheme in ("data", "blob") or host == "127.0.0.1":
                    route_.continue_()
                else:
                    b.external_requests.append(request.url)
                    route_.abort("blockedbyclient")

            context.route("**/*", route)
            page.on("console", lambda m: b.console_errors.append(m.text)
                    if m.type == "error" else None)
            page.on("pageerror", lambda err: b.page_errors.append(str(err)))
            page.set_default_timeout(UI_TIMEOUT)
            page.goto(lab.url, wait_until="load")
            page.wait_for_function("() => window.jupyterapp && "
                                   "document.querySelector('.jp-DirListing-item')")
            yield b
        finally:
            chromium.close()


# --------------------------------------------------------------------------- the page

_FIND = """(path) => [...jupyterapp.shell.widgets('main')].find(
    (w) => w.context && w.context.path === path)"""


def _widget_id(page, path: str) -> str | None:
    return page.evaluate(f"(path) => {{ const w = ({_FIND})(path); return w ? w.id : null; }}",
                         path)


def _tab(page, path: str):
    return page.locator(f'.lm-DockPanel .lm-TabBar-tab[data-id="{_widget_id(page, path)}"]')


def _panel(page, path: str):
    """The main-area widget showing `path`."""
    return page.locator(f'[id="{_widget_id(page, path)}"]')


def _widget_state(page, path: str) -> dict:
    """What JupyterLab holds for the document at `path`: the kernel and the cells' outputs."""
    return page.evaluate(
        """(path) => {
            const w = (FIND)(path);
            if (!w) return null;
            const s = w.sessionContext;
            const isNotebook = !!(w.content && w.content.model && w.content.model.cells);
            const cells = isNotebook ? [...w.content.model.cells] : [];
            return {
                isNotebook,
                widget: (w.content && w.content.node.className) || w.node.className,
                dirty: w.context.model.dirty,
                kernel: s ? s.kernelDisplayName : null,
                status: s ? s.kernelDisplayStatus : null,
                nCode: cells.filter((c) => c.type === 'code').length,
                nRun: cells.filter((c) => c.type === 'code' && c.executionCount !== null).length,
                errors: cells.flatMap((c, i) => c.type !== 'code' ? [] :
                    c.outputs.toJSON().filter((o) => o.output_type === 'error')
                        .map((o) => `cell ${i}: ${o.ename}: ${o.evalue}`)),
            };
        }""".replace("FIND", _FIND),
        path,
    )


def _wait_state(page, path: str, condition: str, timeout: int = UI_TIMEOUT):
    """Wait until `condition` (JS, over the state `s` of _widget_state) holds."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

    try:
        page.wait_for_function(
            f"""(path) => {{
                const w = ({_FIND})(path);
                if (!w || !w.content || !w.content.model || !w.content.model.cells) return false;
                const sc = w.sessionContext, cells = [...w.content.model.cells];
                const s = {{
                    kernel: sc.kernelDisplayName, status: sc.kernelDisplayStatus,
                    dirty: w.context.model.dirty,
                    nCode: cells.filter((c) => c.type === 'code').length,
                    nRun: cells.filter((c) => c.type === 'code' && c.executionCount !== null)
                        .length,
                }};
                return {condition};
            }}""",
            arg=path, timeout=timeout)
    except PlaywrightTimeoutError:
        pytest.fail(f"{path}: not within {timeout / 1000:.0f} s: {condition}; JupyterLab "
                    f"shows {_widget_state(page, path)}", pytrace=False)


def _open_by_double_click(page, path: str) -> None:
    """Double-click `path` in the file browser, which starts in its folder (book/)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

    folder, name = path.rsplit("/", 1)
    try:
        page.wait_for_function(
            """(folder) => {
                const crumbs = document.querySelector('.jp-FileBrowser .jp-BreadCrumbs');
                return crumbs && crumbs.textContent.replace(/\\s/g, '').endsWith(folder + '/');
            }""", arg=folder)
    except PlaywrightTimeoutError:
        crumbs = page.locator(".jp-FileBrowser .jp-BreadCrumbs").inner_text()
        pytest.fail(f"the file browser does not show {folder}/ (breadcrumbs {crumbs!r})",
                    pytrace=False)
    item = page.locator(".jp-DirListing-item").filter(
        has=page.locator(".jp-DirListing-itemText", has_text=re.compile(rf"^{re.escape(name)}$")))
    item.dblclick()
    page.wait_for_function(f"(path) => !!({_FIND})(path)", arg=path)


def _menu(page, menu: str, item: str) -> None:
    page.locator(".lm-MenuBar-itemLabel").get_by_text(menu, exact=True).click()
    page.locator(".lm-Menu-itemLabel").get_by_text(item, exact=True).click()


def _pixels(png: bytes):
    import numpy as np
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def _move_first_slider(page, explorer, shot: str) -> tuple[str, str, float]:
    """Drag the explorer's first slider; return the readouts before and after and the share
    of the figure's pixels that changed."""
    image = explorer.locator("img").first
    readout = explorer.locator(".widget-readout").first
    handle = explorer.locator(".noUi-handle").first
    image.scroll_into_view_if_needed()
    before_src = image.get_attribute("src")
    before_value = readout.inner_text()
    before = image.screenshot(path=str(SCREENSHOTS / f"{shot}-before.png"))
    box = handle.bounding_box()
    track = explorer.locator(".noUi-target").first.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    # a third of the track, towards the side with room
    dx = track["width"] / 3 if x < track["x"] + track["width"] / 2 else -track["width"] / 3
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + dx / 2, y, steps=5)
    page.mouse.move(x + dx, y, steps=5)
    page.mouse.up()
    page.wait_for_function("([img, src]) => img.getAttribute('src') !== src && img.complete",
                           arg=[image.element_handle(), before_src], timeout=UI_TIMEOUT)
    page.wait_for_timeout(300)  # the new image painted
    after = image.screenshot(path=str(SCREENSHOTS / f"{shot}-after.png"))
    a, b = _pixels(before), _pixels(after)
    if a.shape != b.shape:
        return before_value, readout.inner_text(), 1.0
    return before_value, readout.inner_text(), float((abs(a - b).sum(axis=2) > 30).mean())


def _diff(path: str, before: bytes) -> str:
    """How the file at `path` differs from `before` (a unified diff; empty: not at all)."""
    after = (ROOT / path).read_bytes()
    if after == before:
        return ""
    lines = difflib.unified_diff(before.decode().splitlines(), after.decode().splitlines(),
                                 "in git", "saved by JupyterLab", lineterm="", n=1)
    return "\n".join(itertools.islice(lines, 40))


# --------------------------------------------------------------------------- the test

@pytest.fixture
def files_before():
    """The chapters as they are before the test; one that the test saw rewritten is put back
    afterwards."""
    before = {p: (ROOT / p).read_bytes() for p in CHAPTERS}
    yield before
    for p, data in before.items():
        if (ROOT / p).read_bytes() != data:
            (ROOT / p).write_bytes(data)


def test_chapters_rerun_in_jupyterlab(files_before, lab, browser):
    page = browser.page
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    status_before = _git_status()
    kernel = kernel_display_name()
    page.screenshot(path=str(SCREENSHOTS / "start.png"))

    for path in CHAPTERS:
        shot = pathlib.Path(path).stem
        # -- double-click: a notebook with its kernel, unmodified
        _open_by_double_click(page, path)
        panel = _panel(page, path)
        state = _widget_state(page, path)
        assert state and state["isNotebook"], (
            f"{path} opened by double-click in {state and state['widget']!r}, not as a "
            "notebook (JupyterLab's default viewer for Markdown is its text editor)")
        _wait_state(page, path, f"s.kernel === {kernel!r} && s.status === 'idle' && "
                                "s.nCode > 0")
        assert page.locator(".jp-Dialog").count() == 0, (
            f"{path}: JupyterLab asks {page.locator('.jp-Dialog').inner_text()!r}")
        toolbar_kernel = panel.locator(".jp-KernelName").inner_text().strip()
        assert toolbar_kernel == kernel, f"{path}: the toolbar shows kernel {toolbar_kernel!r}"
        page.wait_for_timeout(2000)  # kernel_info and the comm targets arrive after "idle"
        tab_class = _tab(page, path).get_attribute("class")
        assert "jp-mod-dirty" not in tab_class and not _widget_state(page, path)["dirty"], (
            f"{path} is marked modified right after opening: {_widget_state(page, path)}")
        page.screenshot(path=str(SCREENSHOTS / f"{shot}-opened.png"))

        # -- Run All: every code cell runs, none fails
        _menu(page, "Run", "Run All Cells")
        _wait_state(page, path, "s.nRun === s.nCode && s.status === 'idle'",
                    timeout=RUN_TIMEOUT)
        state = _widget_state(page, path)
        assert not state["errors"], f"{path}: cells raised: {state['errors']}"
        assert "Loading widget" not in panel.inner_text(), (
            f"{path}: a widget stayed at 'Loading widget...' (console: "
            f"{browser.console_errors[-5:]})")

        # -- the interactive figures redraw when a slider moves
        if path == INTERACTIVE:
            explorers = panel.locator(".jp-OutputArea-output").filter(
                has=page.locator(".widget-image"))
            assert explorers.count() == N_EXPLORERS, (
                f"{path}: {explorers.count()} live interactive figures, expected "
                f"{N_EXPLORERS}")
            for i in range(N_EXPLORERS):
                explorer = explorers.nth(i)
                assert explorer.locator(".widget-slider").count() >= 1
                before, after, changed = _move_first_slider(page, explorer, f"{shot}-{i}")
                assert before != after, (
                    f"{path}, interactive figure {i + 1}: the slider's readout stayed {before}")
                assert changed > 0.002, (
                    f"{path}, interactive figure {i + 1}: moving the slider {before} -> "
                    f"{after} changed {changed:.2%} of the figure's pixels")
        page.screenshot(path=str(SCREENSHOTS / f"{shot}-run.png"))

        # -- save (as autosave would): the file in git, unchanged; the tab closes quietly
        panel.locator(".jp-Notebook").first.click(position={"x": 5, "y": 5})
        page.keyboard.press("Control+s")
        _wait_state(page, path, "!s.dirty")
        diff = _diff(path, files_before[path])
        assert not diff, f"{path}: saving the executed chapter changed the file:\n{diff}"
        _tab(page, path).locator(".lm-TabBar-tabCloseIcon").click()
        page.wait_for_timeout(500)
        assert page.locator(".jp-Dialog").count() == 0, (
            f"closing {path} asked: {page.locator('.jp-Dialog').inner_text()!r}")
        page.wait_for_function(f"(path) => !({_FIND})(path)", arg=path)

    # -- nothing rewritten, nothing fetched, no news, no failed comms
    assert _git_status() == status_before, (
        f"git status changed:\n{status_before}->\n{_git_status()}")
    for path in CHAPTERS:
        assert not _diff(path, files_before[path]), f"{path} was rewritten"
    assert page.get_by_text(re.compile("Jupyter news", re.I)).count() == 0, (
        "a 'Jupyter news' notification showed up")
    assert not browser.external_requests, (
        f"requests left 127.0.0.1: {browser.external_requests[:5]}")
    comm = [e for e in browser.console_errors if re.search(r"\bcomm\b", e, flags=re.I)]
    assert not comm, f"the browser logged comm errors: {comm[:5]}"
    assert not browser.page_errors, f"uncaught errors in the page: {browser.page_errors[:5]}"
