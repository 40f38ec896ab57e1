"""The rerun's check cells (tools/nbval_notebooks.py) can fail: nbval, run on a small notebook
that has each fault, reports it -- and passes the same notebook without the fault."""

from __future__ import annotations

import subprocess
import sys

import nbformat
import pytest

from test_rerun import nbval_notebooks


def _code(source: str, text: str):
    cell = nbformat.v4.new_code_cell(source)
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text=text)] if text else []
    cell.execution_count = 1
    return cell


def _nbval(tmp_path, cells, *options: str) -> subprocess.CompletedProcess:
    nb = nbformat.v4.new_notebook(cells=cells)
    for i, cell in enumerate(nb.cells):
        cell["id"] = f"cell-{i}"
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    path = tmp_path / "check.ipynb"
    nbformat.write(nb, path)
    return subprocess.run([sys.executable, "-m", "pytest", "--nbval", str(path), "-q",
                           "-p", "no:cacheprovider", "-p", "no:xdist", *options],
                          capture_output=True, text=True, cwd=tmp_path, timeout=300)


@pytest.mark.parametrize("later", ["x = 2", "x = 1"], ids=["rebound", "unchanged"])
def test_a_figure_cell_rerun_sees_a_later_rebinding(tmp_path, later):
    figure = _code("print(f'x = {x}')", "x = 1\n")
    cells = [_code("x = 1", ""), figure, _code(later, ""),
             nbval_notebooks.rerun_cell(figure, 1, ["fig-x"])]
    run = _nbval(tmp_path, cells)
    if later == "x = 2":
        assert run.returncode != 0 and "1 failed" in run.stdout, run.stdout[-2000:]
        assert "x = 2" in run.stdout
    else:
        assert run.returncode == 0, run.stdout[-2000:]


@pytest.mark.parametrize("value", ["'0.5 mm'", "'0.6 mm'"], ids=["differs", "agrees"])
def test_an_inline_value_that_differs_from_the_site_fails(tmp_path, value):
    # the site shows the glued text of `width`: "0.5 mm"; JupyterLab shows the kernel's value
    probe = nbval_notebooks.probe_cell(["width"], {"width": "'0.6 mm'"}, after=0)
    run = _nbval(tmp_path, [nbformat.v4.new_markdown_cell("{eval}`width`"),
                            _code(f"width = {value}", ""), probe])
    if value == "'0.5 mm'":
        assert run.returncode != 0 and "1 failed" in run.stdout, run.stdout[-2000:]
    else:
        assert run.returncode == 0, run.stdout[-2000:]


def _png(colour: tuple[int, int, int]) -> bytes:
    """A 1 x 1 PNG of one colour (zlib and struct only)."""
    import struct
    import zlib

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    raw = b"\x00" + bytes(colour)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


@pytest.mark.parametrize("later", ["shown = False", "shown = True"],
                         ids=["figure-lost", "figure-shown"])
def test_a_figure_cell_rerun_that_shows_no_figure_fails(tmp_path, later):
    # the stored output is a red pixel, the rerun draws a blue one: pixels are not compared
    # (tools/nbval_sanitize.cfg reads a PNG as "PNG"), a missing figure is
    import base64

    stored = base64.b64encode(_png((255, 0, 0))).decode()
    blue = base64.b64encode(_png((0, 0, 255))).decode()
    # not shown: the same text/plain without the image (what the text comparison alone
    # would let pass)
    figure = _code("from IPython.display import Image, display\n"
                   f"if shown:\n    display(Image(data=__import__('base64').b64decode('{blue}')))"
                   "\nelse:\n    display({'text/plain': '<IPython.core.display.Image object>'},"
                   " raw=True)", "")
    figure.outputs = [nbformat.v4.new_output(
        "display_data", data={"image/png": stored,
                              "text/plain": "<IPython.core.display.Image object>"})]
    cells = [_code("shown = True", ""), figure, _code(later, ""),
             nbval_notebooks.rerun_cell(figure, 1, ["fig-x"])]
    (tmp_path / "conftest.py").write_text(nbval_notebooks._CONFTEST, encoding="utf-8")
    sanitize = nbval_notebooks.ROOT / "tools" / "nbval_sanitize.cfg"
    run = _nbval(tmp_path, cells, "--nbval-sanitize-with", str(sanitize))
    if later == "shown = False":
        assert run.returncode != 0 and "1 failed" in run.stdout, run.stdout[-2000:]
    else:
        assert run.returncode == 0, run.stdout[-2000:]
