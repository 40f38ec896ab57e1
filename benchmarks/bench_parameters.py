"""Parameters found in simulation by differential evolution (chapter 5.2, beyond the thesis).

The full version of the book's tiny search: ``worldmodel.further.tuning.tune`` for the
constraint locator (ε scale, enlargement λ, margins) and for the particle filter (motion
noise, slip, sensor-sigma scale) with the same budget -- ``popsize * 4 * (maxiter + 1)``
evaluations each, the package's defaults in the population -- on 8 training logs of 300
frames (the circle walk of figure 4.9, unknown start, gaussian noise, 0.15 false lines per
frame); then the defaults and the found parameters on 20 held-out logs: mean position error
after 30 frames, truth coverage (constraint locator), median step time. Results are also
written as JSON to ``_build/bench/parameters.json``. Nothing is asserted.

Run on demand: ``make bench`` or ``.venv/bin/python benchmarks/bench_parameters.py
[maxiter] [popsize] [--jobs J | --scheduler ADDRESS] [--record]`` (default 20 and 8; about
700 evaluations per locator; ``--record`` also writes ``benchmarks/results/parameters.json``,
the search chapter 5.2 shows).

``--jobs 1`` (the default) is the recorded search: one evaluation after the other, the
population updated member by member. ``--jobs J`` (J > 1, a process pool) or ``--scheduler
ADDRESS`` (a dask cluster, benchmarks/README.md) evaluates each generation's members at once
on it (``tuning.tune(..., executor=...)``: differential evolution's ``workers``, the
population updated per generation) -- another search than the serial one, the same on every
executor -- and replays the held-out logs there too.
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
from worldmodel.further import tuning

OUT = pathlib.Path(__file__).resolve().parents[1] / "_build" / "bench" / "parameters.json"
N_TRAIN, N_TEST, FRAMES = 8, 20, 300


def main(maxiter: int = 20, popsize: int = 8, record: bool = False,
         executor: Any = None) -> dict:
    t_start = time.perf_counter()
    ex.warm_up()
    rng = np.random.default_rng(16_002)
    train = [tuning.parameter_log(rng, FRAMES) for _ in range(N_TRAIN)]
    test = [tuning.parameter_log(rng, FRAMES) for _ in range(N_TEST)]
    test_seeds = [int(s) for s in rng.integers(0, 2**31, N_TEST)]
    out: dict = {}
    for kind in ("constraint", "particle"):
        t0 = time.perf_counter()
        res = tuning.tune(kind, train, rng, maxiter=maxiter, popsize=popsize,
                          executor=executor)
        dt = time.perf_counter() - t0
        ev = {w: tuning.evaluate(kind, x, test, test_seeds, executor=executor)
              for w, x in (("default", res.x0), ("found", res.x))}
        out[kind] = {"names": res.space.names, "x0": res.x0, "x": res.x, "fun0": res.fun0,
                     "fun": res.fun, "nfev": res.nfev, "seconds": dt, "held_out": ev}
        print(f"\n== {kind}: {res.nfev} evaluations on {N_TRAIN} training logs ({dt:.0f} s)")
        for n, a, b in zip(res.space.names, res.x0, res.x):
            print(f"  {n:14} default {a:10.4g}   found {b:10.4g}")
        print(f"  training objective: {res.fun0:.1f} mm -> {res.fun:.1f} mm")
        print(f"  held-out ({N_TEST} logs): {'':8}{'error mm':>10}{'coverage %':>12}"
              f"{'step ms':>9}")
        for w, e in ev.items():
            print(f"  {'':26}{w:8}{e['error']:10.1f}{e['coverage']:12.1f}{e['step_ms']:9.3f}")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(out, indent=1, default=float))
    if record:
        from _record import record as write
        write("parameters", "benchmarks/bench_parameters.py: the full search of chapter 5.2",
              out, time.perf_counter() - t_start, maxiter=maxiter, popsize=popsize,
              train_logs=N_TRAIN, test_logs=N_TEST, frames=FRAMES,
              **({} if executor is None else {"updating": "deferred (per generation)"}))
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("maxiter", nargs="?", type=int, default=20, help="generations")
    ap.add_argument("popsize", nargs="?", type=int, default=8,
                    help="population factor (popsize * 4 members)")
    ap.add_argument("--record", action="store_true",
                    help="also write benchmarks/results/parameters.json")
    _executor.add_options(ap, default_jobs=1)
    a = ap.parse_args()
    with _executor.executor(a, serial_if_one=True) as pool:
        main(a.maxiter, a.popsize, record=a.record, executor=pool)
