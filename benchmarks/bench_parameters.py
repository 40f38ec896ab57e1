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
[maxiter] [popsize] [--record]`` (default 20 and 8; about 700 evaluations per locator;
``--record`` also writes ``benchmarks/results/parameters.json``, the search chapter 5.2
shows).
"""

from __future__ import annotations

import json
import pathlib
import sys
import time

import numpy as np

from worldmodel.simulation import harness as ex
from worldmodel.further import inconsistency, tuning

OUT = pathlib.Path(__file__).resolve().parents[1] / "_build" / "bench" / "parameters.json"
N_TRAIN, N_TEST, FRAMES = 8, 20, 300


def main(maxiter: int = 20, popsize: int = 8, record: bool = False) -> dict:
    t_start = time.perf_counter()
    ex.warm_up()
    rng = np.random.default_rng(16_002)
    train = [tuning.parameter_log(rng, FRAMES) for _ in range(N_TRAIN)]
    test = [tuning.parameter_log(rng, FRAMES) for _ in range(N_TEST)]
    test_seeds = [int(s) for s in rng.integers(0, 2**31, N_TEST)]
    out: dict = {}
    for kind in ("constraint", "particle"):
        t0 = time.perf_counter()
        res = tuning.tune(kind, train, rng, maxiter=maxiter, popsize=popsize)
        dt = time.perf_counter() - t0
        ev = {w: tuning.evaluate(kind, x, test, test_seeds)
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
              train_logs=N_TRAIN, test_logs=N_TEST, frames=FRAMES)
    return out


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:] if a != "--record"][:2]
    main(*args, record="--record" in sys.argv)
