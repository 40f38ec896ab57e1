"""Camera throughput: vectorised projection / ground points vs a per-point loop (§2.1).

Prints, for several N, the time per point of ``Camera.project`` and ``Camera.ground_point``
called once on N points and called N times on one point, and their ratio.
"""

from __future__ import annotations

import math
import time

import numpy as np

from worldmodel.vision import robots


def best_of(fn, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    rng = np.random.default_rng(0)
    cam = robots.NAO_V3.camera(tilt=math.radians(15))
    print(f"{'N':>7} {'project vec':>14} {'project loop':>14} {'ratio':>7} "
          f"{'ground vec':>14} {'ground loop':>14} {'ratio':>7}   (µs per point)")
    for n in (100, 1_000, 10_000):
        pts = np.column_stack([rng.uniform(500, 4000, n), rng.uniform(-1000, 1000, n), np.zeros(n)])
        px = cam.project(pts)
        loop_n = min(n, 1000)
        pv = best_of(lambda: cam.project(pts)) / n
        pl = best_of(lambda: [cam.project(p) for p in pts[:loop_n]], 3) / loop_n
        gv = best_of(lambda: cam.ground_point(px)) / n
        gl = best_of(lambda: [cam.ground_point(p) for p in px[:loop_n]], 3) / loop_n
        print(f"{n:7d} {pv * 1e6:14.3f} {pl * 1e6:14.3f} {pl / pv:7.0f} "
              f"{gv * 1e6:14.3f} {gl * 1e6:14.3f} {gl / gv:7.0f}")


if __name__ == "__main__":
    main()
