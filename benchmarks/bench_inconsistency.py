"""Ways of handling inconsistent data, compared on kidnap logs with false lines (chapter 5.3,
beyond the thesis).

The full version of the book's reduced study: for each of ``worldmodel.further.inconsistency.METHODS``
(algorithm 5 as printed, the maximal consistent subset, both with and without the IDR switch
(4.35), and the soft cut of §3.4 in place of ``increaseBoundaries``) on ``n_seeds`` logs of 300
frames (kidnapping at frame 150, 0.3 false lines per frame), in four settings: the
mirror-image and a random kidnapping target, uniform percept noise (bounded by the
tolerances) and gaussian noise. Printed per setting and method: false percepts rejected,
true percepts rejected, truth coverage (all frames, before and after the kidnapping), runs
recovered and the median recovery time, median error after the kidnapping and median step
time. Results are also written as JSON to ``_build/bench/inconsistency.json``. Nothing is
asserted.

Run on demand: ``make bench`` or ``.venv/bin/python benchmarks/bench_inconsistency.py
[n_seeds] [--jobs J | --scheduler ADDRESS] [--record]`` (default 40; ``--record`` also writes
``benchmarks/results/inconsistency.json``, the full study chapter 5.3 shows). The logs are
drawn in order from the setting's generator, as always; the runs
(``inconsistency.inconsistency_runs``) go to a process pool of ``--jobs`` workers (default: the
number of cores) or to the dask cluster of ``--scheduler`` (benchmarks/README.md) while the
next logs are drawn -- the same numbers on every executor (a run draws no random numbers).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import time
from typing import Any

import numpy as np

import _executor
from worldmodel.simulation import harness as ex
from worldmodel.further import inconsistency

OUT = pathlib.Path(__file__).resolve().parents[1] / "_build" / "bench" / "inconsistency.json"
FRAMES = 300


def main(n_seeds: int = 40, record: bool = False, executor: Any = None) -> dict:
    t_start = time.perf_counter()
    ex.warm_up()
    out: dict = {}
    for target in ("mirror", "random"):
        for noise in ("uniform", "gaussian"):
            rng = np.random.default_rng(16_000 + 2 * (target == "random") + (noise == "gaussian"))
            t0 = time.perf_counter()
            logs = (inconsistency.inconsistency_log(rng, FRAMES, noise=noise, target=target)
                    for _ in range(n_seeds))
            rows = inconsistency.inconsistency_runs(logs, executor=executor)
            summ = inconsistency.summarize_inconsistency(rows)
            key = f"target={target}, noise={noise}"
            out[key] = summ
            print(f"\n== {key}: {n_seeds} logs of {FRAMES} frames "
                  f"({time.perf_counter() - t0:.0f} s)")
            print(f"{'method':18}{'false rej.':>11}{'true rej.':>10}{'cov.':>7}{'before':>7}"
                  f"{'after':>7}{'recov.':>8}{'median':>7}{'err after':>10}{'step ms':>8}")
            for r in summ:
                print(f"{r['method']:18}{r['false_rejected']:10.1f}%{r['true_rejected']:9.1f}%"
                      f"{r['coverage']:6.1f}%{r['coverage_before']:6.1f}%"
                      f"{r['coverage_after']:6.1f}%{r['recovered']:4d}/{r['runs']:<3d}"
                      f"{r['recovery_median']:7.1f}{r['error_after']:10.0f}"
                      f"{r['median_step_ms']:8.3f}")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(out, indent=1, default=float))
    if record:
        from _record import record as write
        write("inconsistency", "benchmarks/bench_inconsistency.py: the full study of "
              "chapter 5.3", out, time.perf_counter() - t_start, seeds=n_seeds,
              frames=FRAMES)
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("n_seeds", nargs="?", type=int, default=40, help="logs per setting")
    ap.add_argument("--record", action="store_true",
                    help="also write benchmarks/results/inconsistency.json")
    _executor.add_options(ap)
    a = ap.parse_args()
    with _executor.executor(a, serial_if_one=True) as pool:
        main(a.n_seeds, record=a.record, executor=pool)
