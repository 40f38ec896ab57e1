"""The README's "Use the library" script runs as printed, against the installed package, and
prints what the tasks claim (the ball's tilt near the camera's, both locators near the
truth, the set operations of chapter 3)."""
from __future__ import annotations

import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def readme_script() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## Use the library"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readme_script_runs_and_prints_the_claims(tmp_path):
    got = subprocess.run([sys.executable, "-c", readme_script()], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    assert got.returncode == 0, got.stderr[-3000:]
    out = got.stdout.splitlines()
    assert out[1].startswith("HorizonError:")
    tilt, true = re.match(r"([\d.]+) deg; true ([\d.]+)", out[2]).groups()
    assert abs(float(tilt) - float(true)) < 0.2
    for line, name in zip(out[3:5], ("constraints", "particles")):
        assert line.startswith(name) and int(line.split()[1]) < 300      # mm
    assert out[6] == "[[[1.0, 2.0], [0.5, 1.0]]] 2 [[[0.0, 3.0], [0.0, 2.0]]]"
