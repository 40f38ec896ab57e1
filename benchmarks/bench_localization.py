"""Constraint localization (MCI) vs the Monte Carlo particle filter on the same logs (thesis §4.3.2).

Part 1 replays the same simulated logs into both locators and prints, per log and locator,
the step time (median and the 10th-90th percentile spread), the ratio MCPF / constraints of the
median step times (the thesis: the constraint method was 5-10 times faster), the mean position
and heading errors after the first ``SKIP`` frames, and the fraction of frames whose true pose
lies inside the constraint.

Part 2 measures how the constraint locator's step cost grows with the number of percepts per
frame, with the box budget (hull merging, Algorithm 3) and without it.

Run on demand: ``.venv/bin/python benchmarks/bench_localization.py [n_seeds]``. Nothing here is
asserted; compare machines by the ratios.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from worldmodel import localization as loc
from worldmodel import logs, simulator
from worldmodel.field import SPL_2010
from worldmodel.geometry import Pose2D, relative_motion
from worldmodel.intervals import BoxUnion
from worldmodel.particles import ParticleFilter
from worldmodel.percepts import Tolerances

SKIP = 30
TOL = Tolerances()


def run_pair(log: logs.Log, seed: int) -> dict[str, dict[str, float]]:
    inside: list[bool] = []
    rc = logs.replay(log, loc.ConstraintLocator(SPL_2010, TOL),
                     observe=lambda f, l, e: inside.append(l.contains(f.truth)))
    rm = logs.replay(log, ParticleFilter(SPL_2010, n_particles=100,
                                         rng=np.random.default_rng(seed)))
    out = {}
    for name, r in (("constraints", rc), ("mcpf", rm)):
        st = 1000 * r.step_times
        out[name] = {
            "median_ms": float(np.median(st)),
            "p10_ms": float(np.percentile(st, 10)), "p90_ms": float(np.percentile(st, 90)),
            "pos_err_mm": float(r.position_errors[SKIP:].mean()),
            "head_err_deg": float(np.degrees(np.abs(r.heading_errors[SKIP:])).mean()),
        }
    out["constraints"]["inside"] = float(np.mean(inside[SKIP:]))
    return out


def part1(n_seeds: int) -> None:
    print("Part 1: the same logs into both locators")
    print(f"{'log':22s} {'locator':12s} {'median ms':>9s} {'p10-p90 ms':>13s} "
          f"{'pos err mm':>10s} {'head err °':>10s} {'inside':>7s}")
    ratios = []
    for k in range(n_seeds):
        for name, make in (
            ("circle", lambda r: simulator.circle_scenario(r)),
            ("nao goal scan", lambda r: simulator.nao_goal_scan_scenario(
                r, perception=simulator.Perception(line_detection=0.5, landmark_detection=0.7))),
            ("kidnap", lambda r: simulator.kidnap_scenario(r)),
        ):
            log = make(np.random.default_rng(1000 + k))
            res = run_pair(log, 2000 + k)
            for loc_name, m in res.items():
                inside = f"{m['inside']:7.1%}" if "inside" in m else " " * 7
                print(f"{name + f' #{k}':22s} {loc_name:12s} {m['median_ms']:9.2f} "
                      f"{m['p10_ms']:6.2f}-{m['p90_ms']:6.2f} {m['pos_err_mm']:10.0f} "
                      f"{m['head_err_deg']:10.1f} {inside}")
            ratio = res["mcpf"]["median_ms"] / res["constraints"]["median_ms"]
            ratios.append(ratio)
            print(f"{'':22s} ratio MCPF / constraints (median step time): {ratio:.2f}")
    print(f"\nratio over all logs: median {np.median(ratios):.2f}, "
          f"range {min(ratios):.2f}-{max(ratios):.2f} (thesis: 5-10)\n")


def part2(reps: int = 20) -> None:
    print("Part 2: constraint step time vs percepts per frame (tracking, bounded noise)")
    print(f"{'percepts':>8s} {'budget 60 ms':>13s} {'boxes':>6s} {'no budget ms':>13s} {'boxes':>6s}")
    rng = np.random.default_rng(5)
    world = simulator.World(SPL_2010)
    per = simulator.Perception(noise=simulator.SensorNoise(model="uniform"), false_line_rate=0.0)
    for n in (1, 2, 4, 6, 8, 12):
        times = {True: [], False: []}
        boxes = {True: [], False: []}
        for _ in range(reps):
            # a pose and n percepts seen from it (several head pans, merged)
            pose = Pose2D(*rng.uniform([-2500, -1500, -np.pi], [2500, 1500, np.pi]))
            pool = []
            for pan in np.linspace(-1.5, 1.5, 7):
                pool.extend(simulator.perceive(world, pose, float(pan), per, rng))
            if len(pool) < n:
                continue
            chosen = [pool[i] for i in rng.choice(len(pool), n, replace=False)]
            start = pose @ Pose2D(-80.0, 0.0, 0.0)
            for budget in (True, False):
                lc = loc.ConstraintLocator(SPL_2010, TOL, max_boxes=60 if budget else 10**9)
                lc.reset(BoxUnion.box(np.array(start.as_tuple()) - [300, 300, 0.3],
                                      np.array(start.as_tuple()) + [300, 300, 0.3]))
                t0 = time.perf_counter()
                lc.step(relative_motion(start, pose), chosen)
                times[budget].append(time.perf_counter() - t0)
                boxes[budget].append(lc.boxes.n)
        print(f"{n:8d} {1000 * np.median(times[True]):13.2f} {np.median(boxes[True]):6.0f} "
              f"{1000 * np.median(times[False]):13.2f} {np.median(boxes[False]):6.0f}")


if __name__ == "__main__":
    n_seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    part1(n_seeds)
    part2()
