"""Write a benchmark's results to ``benchmarks/results/`` with where and when they were run.

The chapters that reduce a study to fit the build (chapter 5) show the last recorded full
run from there; ``--record`` on a benchmark's command line writes it.
"""

from __future__ import annotations

import json
import os
import pathlib
import platform
import subprocess
import time
from typing import Any

ROOT = pathlib.Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def record(name: str, what: str, results: Any, seconds: float, **meta: Any) -> pathlib.Path:
    """Write ``results`` (JSON-serialisable) as ``benchmarks/results/<name>.json``."""
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    path = RESULTS / f"{name}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({
        "what": what, "date": time.strftime("%Y-%m-%d"), "commit": commit,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "seconds": round(seconds), **meta, "results": results}, indent=1, default=float)
        + "\n")
    print(f"recorded in {path.relative_to(ROOT)}")
    return path
