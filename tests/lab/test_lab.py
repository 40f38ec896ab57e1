"""Rerunning chapters in JupyterLab, as a reader does after `make lab`, in Chromium.

This starts JupyterLab the way `make lab` does (tools/lab.sh: the working copy of the chapters
written by tools/lab_notebooks.py -- here into a scratch directory, not the developer's own
notebooks/ --, the server options in lab/jupyter_server_config.py, the settings overrides in
lab/settings/overrides.json) on a free port, with empty user settings, workspaces and config
dirs, and reads the URL with its token from what the server prints. In Debian's Chromium
(driven by Playwright, as tests/site does) it then opens chapters by double-click in the file
browser and checks, for each:

* it opens as a notebook with the chapters' kernel running ("Python 3 (worldmodel)", idle),
  and the tab is not marked modified;
* Run All runs every code cell (those of folded solutions too), and no cell has an error;
* **every numbered figure shows**: each figure caption the page renders ("Figure 3.2: ...")
  follows a code cell whose output shows the figure (an image, a live widget, a table);
* **the text renders as on the site** (jupyterlab-myst): no raw MyST is left (``{eval}``,
  ``{eq}``, a directive fence, "Unknown Directive"), no reference is unresolved (a bare label
  such as ``eq-2-2``), and the inline values are filled in;
* in chapter 3, every interactive figure (figs. 3.1, 3.5 and 3.6) is a live widget, and
  moving its first slider redraws it (screenshots before and after);
* screenshots of a theorem box, an equation reference, a glued number and an exercise with
  its folded solution, each checked for what it renders (in _build/screenshots/lab/).

Then a student's edit: the semilogy figure cell of chapter 3 is edited and run again (no
error, the figure still shows), and after the autosave interval the edit is in the working
copy while `git status` shows book/ and exercises/ as before. Throughout, no request leaves
127.0.0.1, no "Jupyter news" notification shows up, the browser logs no "Exception opening new
comm" and no uncaught error, and the kernel logs no "No such comm target registered".

Needs `make install` (.venv with JupyterLab, jupyterlab-myst, ipywidgets) and /usr/bin/chromium
(tools/ensure_chromium.sh). WORLDMODEL_JUPYTER names another jupyter executable than
.venv/bin/jupyter, WORLDMODEL_CHROMIUM another Chromium.
"""

from __future__ import annotations

import dataclasses
import io
import json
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

#: the pages opened, in order (paths in the working copy); each runs in about a minute
CHAPTERS = ["book/ch3_constraints.ipynb", "exercises/ex_2_1_geometry.ipynb",
            "book/ch2_2_methods.ipynb", "book/ch4_3_experiments.ipynb"]
#: the chapter whose interactive figures are moved, and how many it has (figs. 3.1, 3.5, 3.6)
INTERACTIVE = "book/ch3_constraints.ipynb"
N_EXPLORERS = 3
#: the chapter a student edits, and the cell (found by its source)
EDITED, EDITED_CELL = "book/ch3_constraints.ipynb", "semilogy"
WATCHED = ["book", "exercises"]
#: seconds JupyterLab waits before it autosaves (lab/settings/overrides.json)
AUTOSAVE = json.loads((ROOT / "lab" / "settings" / "overrides.json").read_text())[
    "@jupyterlab/docmanager-extension:plugin"]["autosaveInterval"]
#: the longest wait for an autosave: JupyterLab stretches the interval to 10 x the duration of
#: the last save (docmanager's SaveHandler), so a save of 20 s on a loaded machine waits 200 s
AUTOSAVE_WAIT = 240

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
    notebooks: pathlib.Path  # the working copy it serves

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
        # a working copy of its own: the developer's notebooks/ stays as it is
        WORLDMODEL_NOTEBOOKS=str(home / "notebooks"),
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
    lab_ = Lab(url="", log=log, notebooks=home / "notebooks")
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
    """Double-click `path` in the file browser, shown at its folder (the file browser starts in
    book/; another folder is opened through JupyterLab's own command)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

    folder, name = path.rsplit("/", 1)
    crumbs = page.locator(".jp-FileBrowser .jp-BreadCrumbs")
    if not crumbs.inner_text().replace(" ", "").rstrip("/").endswith(folder):
        page.evaluate("(p) => jupyterapp.commands.execute('filebrowser:go-to-path', {path: p})",
                      f"/{folder}/")
    try:
        page.wait_for_function(
            """(folder) => {
                const crumbs = document.querySelector('.jp-FileBrowser .jp-BreadCrumbs');
                return crumbs && crumbs.textContent.replace(/\\s/g, '').endsWith(folder + '/');
            }""", arg=folder)
    except PlaywrightTimeoutError:
        pytest.fail(f"the file browser does not show {folder}/ (breadcrumbs "
                    f"{crumbs.inner_text()!r})", pytrace=False)
    item = page.locator(".jp-DirListing-item").filter(has=page.locator(
        ".jp-DirListing-itemText", has_text=re.compile(rf"^{re.escape(name)}$")))
    item.wait_for()
    page.wait_for_timeout(500)  # the listing of the folder settles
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
    handle.scroll_into_view_if_needed()
    page.wait_for_timeout(300)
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
    from playwright.sync_api import TimeoutError as PlaywrightTimeoutError

    try:
        page.wait_for_function(
            "([img, src]) => img.getAttribute('src') !== src && img.complete",
            arg=[image.element_handle(), before_src], timeout=UI_TIMEOUT)
    except PlaywrightTimeoutError:
        page.screenshot(path=str(SCREENSHOTS / f"{shot}-stuck.png"))
        pytest.fail(f"{shot}: the figure did not change {UI_TIMEOUT / 1000:.0f} s after the "
                    f"slider moved from {before_value} to {readout.inner_text()} (page in "
                    f"{shot}-stuck.png)", pytrace=False)
    page.wait_for_timeout(300)  # the new image painted
    after = image.screenshot(path=str(SCREENSHOTS / f"{shot}-after.png"))
    a, b = _pixels(before), _pixels(after)
    if a.shape != b.shape:
        return before_value, readout.inner_text(), 1.0
    return before_value, readout.inner_text(), float((abs(a - b).sum(axis=2) > 30).mean())


#: what the rendered text of a page must not show: raw MyST, or a label no reference resolved
RAW_MYST = re.compile(r"\{(?:eval|eq|numref|prf:ref|ref|doc|cite|glue[a-z:]*)\}|^`{3,}\{|"
                      r"Unknown Directive", re.M)
BARE_LABEL = re.compile(r"(?<![\w/#.-])(?:eq|fig|tab|def|thm|cor|alg|ex)-[0-9A-Za-z]+(?:-[0-9A-Za-z]+)*\b")


def _rendered(page, path: str) -> dict:
    """The page's rendered Markdown (jupyterlab-myst) and, per figure caption, whether the
    code cell before it shows a figure."""
    return page.evaluate(
        """(path) => {
            const w = (FIND)(path);
            const cells = [...w.content.widgets];
            const text = [], figures = [];
            let lastCode = null;
            for (const [i, cell] of cells.entries()) {
                if (cell.model.type === 'code') { lastCode = i; continue; }
                if (cell.model.type !== 'markdown') continue;
                const node = cell.node.querySelector('.jp-MarkdownOutput, .myst') || cell.node;
                text.push(node.innerText);
                for (const cap of node.querySelectorAll('figcaption')) {
                    const out = lastCode === null ? null : cells[lastCode];
                    const data = out ? out.model.outputs.toJSON().flatMap(
                        (o) => Object.keys(o.data || {})) : [];
                    figures.push({cell: i, caption: cap.innerText.slice(0, 60),
                                  shown: data.some((k) => ['image/png',
                                      'application/vnd.jupyter.widget-view+json',
                                      'text/markdown', 'text/html'].includes(k))});
                }
            }
            return {text: text.join('\\n'), figures};
        }""".replace("FIND", _FIND), path)


def _scroll_to(page, path: str, selector: str, text: str | None = None):
    """The first element matching `selector` (containing `text`) in the page, scrolled into
    view (the notebook draws cells near the viewport only)."""
    panel = _panel(page, path)
    loc = panel.locator(selector)
    if text is not None:
        loc = loc.filter(has_text=text)
    loc = loc.first
    loc.scroll_into_view_if_needed()
    page.wait_for_timeout(300)
    return loc


def _sources() -> dict[str, bytes]:
    """The book's sources as they are now (every file under book/ and exercises/)."""
    return {str(p.relative_to(ROOT)): p.read_bytes() for d in WATCHED
            for p in sorted((ROOT / d).rglob("*")) if p.is_file()}


def _changed(before: dict[str, bytes]) -> list[str]:
    after = _sources()
    return sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))


# --------------------------------------------------------------------------- the test

def test_chapters_rerun_in_jupyterlab(lab, browser):
    page = browser.page
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    status_before = _git_status()
    sources_before = _sources()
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
            "notebook")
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

        # -- Run All: every code cell runs (folded solutions too), none fails
        _menu(page, "Run", "Run All Cells")
        _wait_state(page, path, "s.nRun === s.nCode && s.status === 'idle'",
                    timeout=RUN_TIMEOUT)
        state = _widget_state(page, path)
        assert not state["errors"], f"{path}: cells raised: {state['errors']}"
        page.wait_for_timeout(1500)  # the last Markdown cells' inline values arrive
        assert "Loading widget" not in panel.inner_text(), (
            f"{path}: a widget stayed at 'Loading widget...' (console: "
            f"{browser.console_errors[-5:]})")

        # -- every figure, and the text as on the site
        rendered = _rendered(page, path)
        import nbformat

        markdown = "\n".join(c.source for c in nbformat.read(lab.notebooks / path, 4).cells
                             if c.cell_type == "markdown")
        expected = len(re.findall(r"^`{3,}\{figure\}", markdown, flags=re.M))
        assert len(rendered["figures"]) == expected, (
            f"{path}: {len(rendered['figures'])} figure captions rendered, the page has "
            f"{expected} figures")
        not_shown = [f for f in rendered["figures"] if not f["shown"]]
        assert not not_shown, f"{path}: figure captions without their figure: {not_shown}"
        raw = sorted({m.group(0) for m in RAW_MYST.finditer(rendered["text"])})
        assert not raw, f"{path}: raw MyST in the rendered text: {raw}"
        bare = sorted({m.group(0) for m in BARE_LABEL.finditer(rendered["text"])})
        assert not bare, f"{path}: unresolved references (bare labels): {bare}"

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
            _check_rendering_chapter_3(page, path)
        if path.startswith("exercises/"):
            _check_exercise(page, path)
        page.screenshot(path=str(SCREENSHOTS / f"{shot}-run.png"))

        if path == EDITED:
            _edit_and_rerun(page, path, lab)
            assert not _changed(sources_before), (
                f"the edit changed the book's sources: {_changed(sources_before)}")
        _tab(page, path).locator(".lm-TabBar-tabCloseIcon").click()
        page.wait_for_timeout(500)
        if page.locator(".jp-Dialog").count():  # "Save your work?": into the working copy
            page.locator(".jp-Dialog .jp-mod-accept").first.click()
        page.wait_for_function(f"(path) => !({_FIND})(path)", arg=path)

    # -- the book's sources as before; nothing fetched, no news, no failed comms
    assert _git_status() == status_before, (
        f"git status changed:\n{status_before}->\n{_git_status()}")
    assert not _changed(sources_before), f"files changed: {_changed(sources_before)}"
    assert page.get_by_text(re.compile("Jupyter news", re.I)).count() == 0, (
        "a 'Jupyter news' notification showed up")
    assert not browser.external_requests, (
        f"requests left 127.0.0.1: {browser.external_requests[:5]}")
    comm = [e for e in browser.console_errors if re.search(r"\bcomm\b", e, flags=re.I)]
    assert not comm, f"the browser logged comm errors: {comm[:5]}"
    assert not browser.page_errors, f"uncaught errors in the page: {browser.page_errors[:5]}"
    noise = [ln for ln in lab.log_text().splitlines() if "No such comm target" in ln]
    assert not noise, f"the kernel logged: {noise[:3]}"


def _check_rendering_chapter_3(page, path: str) -> None:
    """Screenshots of a theorem box, an equation reference and a glued number, each checked."""
    theorem = _scroll_to(page, path, ".myst-proof", "Theorem 3.3.1")
    title = theorem.locator(".myst-proof-title").inner_text()
    assert title.startswith("Theorem 3.3.1"), f"{path}: the theorem box is titled {title!r}"
    assert theorem.locator(".katex").count() > 0, f"{path}: no typeset math in Theorem 3.3.1"
    theorem.screenshot(path=str(SCREENSHOTS / "render-theorem.png"))

    ref = _scroll_to(page, path, "a.hover-link", "(3.12)")
    assert ref.inner_text().strip() == "(3.12)", f"{path}: the reference reads {ref.inner_text()!r}"
    assert ref.get_attribute("href") == "#eq-3-12", f"{path}: it links {ref.get_attribute('href')}"
    ref.locator("xpath=ancestor::p[1]").screenshot(path=str(SCREENSHOTS / "render-eqref.png"))
    number = _scroll_to(page, path, 'a[title="Link to this Equation"]', "(3.12)")
    assert number.inner_text().strip() == "(3.12)", (
        f"{path}: equation (3.12) shows the number {number.inner_text()!r}")
    number.locator("xpath=ancestor::div[.//*[contains(@class, 'katex')]][1]").first.screenshot(
        path=str(SCREENSHOTS / "render-equation.png"))

    value = _scroll_to(page, path, "p", "The single box covers an area of")
    text = value.inner_text()
    m = re.search(r"covers an area of (\d+\.\d\d), the union of small boxes (\d+\.\d\d)",
                  text)
    assert m, f"{path}: the glued areas are not filled in: {text[:200]!r}"
    value.screenshot(path=str(SCREENSHOTS / "render-value.png"))


def _check_exercise(page, path: str) -> None:
    """The first exercise as a box with its number and title, its solution folded."""
    box = _scroll_to(page, path, ".myst-exercise", "Exercise 2.1.1")
    title = box.locator(".myst-exercise-title").inner_text()
    assert title.startswith("Exercise 2.1.1") and "image row of the horizon" in title, (
        f"{path}: the first exercise is titled {title!r}")
    solution = _panel(page, path).locator(".jp-MarkdownCell").filter(
        has_text="Solution to Exercise 2.1.1").first
    solution.scroll_into_view_if_needed()
    hidden = solution.locator(".jp-collapseHeadingButton, .jp-showHiddenCellsButton")
    assert _panel(page, path).locator(".jp-showHiddenCellsButton").count() > 0, (
        f"{path}: no folded solution ('cells hidden' button)")
    # the solution's text is not shown while folded
    assert not _panel(page, path).locator(".jp-Cell:not(.lm-mod-hidden)").filter(
        has_text="A pixel in row").count(), f"{path}: the first solution is open"
    page.screenshot(path=str(SCREENSHOTS / "render-exercise.png"),
                    clip=_union_box([box.bounding_box(), solution.bounding_box()]))
    assert hidden.count() >= 1


def _union_box(boxes):
    x0 = min(b["x"] for b in boxes)
    y0 = min(b["y"] for b in boxes)
    x1 = max(b["x"] + b["width"] for b in boxes)
    y1 = max(b["y"] + b["height"] for b in boxes) + 60
    return {"x": x0, "y": y0, "width": x1 - x0, "height": y1 - y0}


def _edit_and_rerun(page, path: str, lab) -> None:
    """A student edits the semilogy figure cell and runs it again; autosave keeps the edit in
    the working copy, and the book's sources stay as they are."""
    index = page.evaluate(
        """([path, needle]) => {
            const w = (FIND)(path);
            return [...w.content.model.cells].findIndex(
                (c) => c.type === 'code' && c.sharedModel.getSource().includes(needle));
        }""".replace("FIND", _FIND), [path, EDITED_CELL])
    assert index >= 0, f"{path}: no cell with {EDITED_CELL!r}"
    cell = _panel(page, path).locator(".jp-Cell").nth(index)
    cell.scroll_into_view_if_needed()
    # the cell's source may be folded (hide-input on the site): open it, then type
    if cell.locator(".jp-InputPlaceholder").count():
        cell.locator(".jp-InputPlaceholder").first.click()
    cell.locator(".cm-content").first.click()
    page.keyboard.press("Control+End")
    page.keyboard.type("\n# edited by a student")
    page.keyboard.press("Shift+Enter")
    _wait_state(page, path, "s.status === 'idle'", timeout=RUN_TIMEOUT)
    outputs = page.evaluate(
        """([path, i]) => (FIND)(path).content.model.cells.get(i).outputs.toJSON()"""
        .replace("FIND", _FIND), [path, index])
    errors = [o for o in outputs if o["output_type"] == "error"]
    assert not errors, (f"{path}: the edited figure cell raised on its rerun: "
                        f"{errors[0]['ename']}: {errors[0]['evalue']}")
    kinds = {k for o in outputs for k in o.get("data", {})}
    assert "image/png" in kinds, f"{path}: the rerun figure cell shows {sorted(kinds)}"
    # JupyterLab's save handler waits max(autosaveInterval, 10 x the last save's duration)
    # between autosaves: after Run All saved a notebook of several MB on a busy machine (a
    # save of 4 s), the next autosave comes 40 s or more later. So wait for the save, up to
    # AUTOSAVE_WAIT, and say how long it took.
    waited, saved = 0, ""
    while waited <= AUTOSAVE_WAIT:
        page.wait_for_timeout(2000)
        waited += 2
        saved = (lab.notebooks / path).read_text(encoding="utf-8")
        if "# edited by a student" in saved:
            break
    print(f"\n{path}: autosaved the edit {waited} s after the rerun")
    assert "# edited by a student" in saved, (
        f"{path}: {waited} s after the edit the working copy does not hold it (autosave every "
        f"{AUTOSAVE} s, or 10 x the last save's duration)")
