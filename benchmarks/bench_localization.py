"""Constraint localization vs the Monte Carlo particle filter on the same logs (thesis §4.3.2).

Part 1 replays the same simulated logs into three locators -- the constraint locator with the
thesis' estimate (centre of the largest component), the same locator with the point filter
(beyond the thesis) and the MCPF with 100 particles -- for several scenarios and seeds, and
prints per scenario and locator: step-time mean and percentiles (median, p90, p99, max), the
ratios MCPF / constraints of the median and of the mean step times (per log; the thesis: the
constraint method was 5-10 times faster), the constraint step's p99 over the MCPF's median,
the mean position and heading errors after the first ``SKIP`` frames as mean and 95 %
interval over the seeds, and the share of frames whose true pose lies inside the constraint.

Part 2 measures how the constraint step's cost grows with the number of percepts per frame
and with the number of boxes of the belief, with the box budget and without it.

Everything goes through :mod:`worldmodel.simulation.harness` (the harness the book uses); both
locators are compiled before anything is timed. Results are also written as JSON to
``_build/bench/localization.json``. Nothing here is asserted; compare machines by the ratios.

Run on demand: ``make bench`` or ``.venv/bin/python benchmarks/bench_localization.py [n_seeds]``.
"""

from __future__ import annotations

import json
import os
import pathlib
import platform
import sys
import time

import numpy as np

from worldmodel.simulation import harness as ex
from worldmodel.localization import constraint_locator as loc
from worldmodel.simulation import simulator
from worldmodel.core.field import SPL_2010
from worldmodel.constraints.intervals import BoxUnion
from worldmodel.localization.particle_filter import ParticleFilter
from worldmodel.localization.percepts import Tolerances

SKIP = 30
TOL = Tolerances()
OUT = pathlib.Path(__file__).resolve().parents[1] / "_build" / "bench" / "localization.json"


def scenarios() -> dict:
    scan = simulator.SensorModel(line_detection=0.5, landmark_detection=0.7)
    return {
        "circle, global start": (lambda r: simulator.circle_scenario(r), False),
        "circle, tracking": (lambda r: simulator.circle_scenario(r), True),
        "nao goal scan": (lambda r: simulator.nao_goal_scan_scenario(r, perception=scan), False),
        "kidnap": (lambda r: simulator.kidnap_scenario(r), False),
    }


def locators(log, seed: int, tracking: bool) -> dict:
    start = log.frames[0].truth
    init_box = None
    pf_kw = {}
    if tracking:
        s0 = np.array(start.as_tuple())
        init_box = BoxUnion.box(s0 - [200, 200, 0.2], s0 + [200, 200, 0.2])
        pf_kw = dict(initial=start, initial_spread=(100.0, 100.0, 0.1))
    return {
        "constraints (centre)": loc.ConstraintLocator(SPL_2010, TOL, estimator="centre",
                                                      initial=init_box),
        "constraints (point)": loc.ConstraintLocator(SPL_2010, TOL, estimator="point",
                                                     initial=init_box),
        "MCPF 100": ParticleFilter(SPL_2010, 100, rng=np.random.default_rng(seed), **pf_kw),
    }


def part1(n_seeds: int) -> dict:
    print(f"Part 1: the same logs into every locator ({n_seeds} seeds per scenario, errors "
          f"after frame {SKIP}, mean ± 95 % interval over the seeds)")
    head = (f"{'locator':22s} {'mean':>7s} {'median':>7s} {'p90':>7s} {'p99':>7s} {'max':>7s}  "
            f"{'pos err mm':>14s} {'head err °':>12s} {'in set':>7s}")
    report = {}
    for scen, (make, tracking) in scenarios().items():
        runs: dict[str, list] = {}
        for k in range(n_seeds):
            log = make(np.random.default_rng(1000 + k))
            for name, r in ex.compare(log, locators(log, 2000 + k, tracking)).items():
                runs.setdefault(name, []).append(r)
        print(f"\n== {scen}  (step times in ms)")
        print(head)
        rep = {}
        for name, rs in runs.items():
            s = ex.summarize(rs, SKIP)
            t = s.times_ms
            cov = f"{s.coverage[0]:7.1%}" if s.coverage else " " * 7
            print(f"{name:22s} {t['mean_ms']:7.3f} {t['median_ms']:7.3f} {t['p90_ms']:7.3f} "
                  f"{t['p99_ms']:7.3f} "
                  f"{t['max_ms']:7.2f}  {s.position_error_mm[0]:7.1f} ± {s.position_error_mm[1]:4.1f} "
                  f"{s.heading_error_deg[0]:6.2f} ± {s.heading_error_deg[1]:3.1f} {cov}")
            if name == "MCPF 100":
                t_m = t
            elif name == "constraints (point)":
                t_c = t
            rep[name] = {"times_ms": t, "position_error_mm": s.position_error_mm,
                         "heading_error_deg": s.heading_error_deg, "coverage": s.coverage}
        pairs = list(zip(runs["MCPF 100"], runs["constraints (point)"]))
        ratios = [np.median(m.step_times) / np.median(c.step_times) for m, c in pairs]
        means = [np.mean(m.step_times) / np.mean(c.step_times) for m, c in pairs]
        print(f"ratio MCPF / constraints of the median step times, per log: median "
              f"{np.median(ratios):.1f}, range {min(ratios):.1f}-{max(ratios):.1f} "
              f"(thesis: 5-10)")
        print(f"ratio MCPF / constraints of the mean step times, per log: median "
              f"{np.median(means):.1f}, range {min(means):.1f}-{max(means):.1f}; constraint "
              f"p99 / MCPF median: {t_c['p99_ms'] / t_m['median_ms']:.2f}")
        rep["ratio_median"] = float(np.median(ratios))
        rep["ratio_range"] = (float(min(ratios)), float(max(ratios)))
        rep["ratio_mean"] = float(np.median(means))
        rep["ratio_mean_range"] = (float(min(means)), float(max(means)))
        report[scen] = rep
    return report


def part2() -> dict:
    print("\nPart 2: constraint step time (µs) vs percepts per frame and vs boxes of the "
          "belief (tracking, bounded noise; best of 5 per frame, median over 20 frames)")
    out = ex.step_cost_scaling(np.random.default_rng(5))
    for key, label in (("percepts", "percepts"), ("boxes", "boxes in")):
        print(f"{label:>8s} {'budget 60':>10s} {'boxes':>6s} {'no budget':>10s} {'boxes':>6s}")
        for x, r in out[key].items():
            print(f"{x:8d} {r['budget_us']:10.1f} {r['boxes_budget']:6.0f} "
                  f"{r['no_budget_us']:10.1f} {r['boxes_no_budget']:6.0f}")
    return out


def part3(n_seeds: int) -> dict:
    """The volume the box budget adds per step, relative to the belief before the budget."""
    print("\nPart 3: what the box budget adds (exact volumes of the belief before and after "
          "the budget of 60 boxes, in the steps where it had to merge)")
    scan = simulator.SensorModel(line_detection=0.5, landmark_detection=0.7)
    out = {}
    for name, make in (("circle, global start", lambda r: simulator.circle_scenario(r)),
                       ("nao goal scan", lambda r: simulator.nao_goal_scan_scenario(
                           r, perception=scan))):
        ratios = []
        for k in range(n_seeds):
            log = make(np.random.default_rng(1000 + k))
            lc = loc.ConstraintLocator(SPL_2010, TOL, max_boxes=10**9, chain_cap=10**9)
            lc.reset()
            for f in log.frames:
                lc.step(f.odometry, f.percepts)
                before = lc.boxes
                after, _ = loc.reduce_boxes(before, 60)
                if before.n > 60 and before.n < 400:
                    ratios.append(after.union_volume() / before.union_volume())
                lc.reset(after)
        if ratios:
            r = np.array(ratios)
            print(f"{name:22s} {len(r):4d} steps: volume after / before: median "
                  f"{np.median(r):.3f}, p90 {np.percentile(r, 90):.3f}, max {r.max():.3f}")
            out[name] = {"steps": len(r), "median": float(np.median(r)),
                         "p90": float(np.percentile(r, 90)), "max": float(r.max())}
        else:
            print(f"{name:22s} the budget never had to merge")
            out[name] = {"steps": 0}
    return out


if __name__ == "__main__":
    n_seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    t0 = time.perf_counter()
    ex.warm_up()
    report = {"machine": {"python": platform.python_version(), "processor": platform.processor(),
                          "machine": platform.machine(), "cpus": os.cpu_count(),
                          "threads": os.environ.get("OMP_NUM_THREADS")},
              "n_seeds": n_seeds, "skip": SKIP}
    report["part1"] = part1(n_seeds)
    report["part2"] = part2()
    report["part3"] = part3(min(n_seeds, 5))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(report, indent=1))
    print(f"\nwritten to {OUT} ({time.perf_counter() - t0:.0f} s)")
