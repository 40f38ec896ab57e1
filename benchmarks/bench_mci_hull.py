"""MCI with unions of intervals, with and without interval-hull merging (thesis §3.4.1, §3.4.3).

Each constraint is a ring around a landmark (a distance percept), approximated by a union of
boxes: the ring propagated on a tiling of the field (§3.4.1, (3.29)). Propagating the position
through n such constraints with the union intersection (3.28) multiplies the number of boxes;
merging with algorithm 3 after every step keeps it small. The thesis reports quadratic growth and
memory exhaustion without the hull.

Prints, for n = 1 .. N constraints: the number of boxes after propagation, the time of the last
propagation step, and the same with hull merging (delta by area), plus the ratio of the step times.
Run on demand: ``.venv/bin/python benchmarks/bench_mci_hull.py [N] [max_boxes]``; it runs two
enlargement factors, 1.05 and 1.5.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from worldmodel import constraints as cs
from worldmodel.constraints.intervals import BoxUnion


def ring_union(centre, r_in, r_out, tile: float) -> BoxUnion:
    lo = np.asarray(centre) - r_out
    xs = np.arange(lo[0], lo[0] + 2 * r_out, tile)
    ys = np.arange(lo[1], lo[1] + 2 * r_out, tile)
    tiles = BoxUnion.from_boxes([([x, y], [x + tile, y + tile]) for x in xs for y in ys])
    return cs.RingConstraint(centre, r_in, r_out).propagate_box(tiles)


def main(n_max: int = 7, max_boxes: int = 200_000, delta: float = 1.1) -> None:
    rng = np.random.default_rng(3)
    truth = np.array([500.0, -300.0])
    landmarks = rng.uniform([-3000, -2000], [3000, 2000], size=(n_max, 2))
    rings = []
    for lm in landmarks:
        # indistinguishable landmarks: the same distance fits a ring around lm and around -lm,
        # so each constraint is a union of two rings (several disjoint parts, as in §3.1)
        r = float(np.linalg.norm(lm - truth))
        both = ring_union(lm, max(r - 250.0, 0.0), r + 250.0, tile=250.0).union(
            ring_union(-lm, max(r - 250.0, 0.0), r + 250.0, tile=250.0))
        rings.append(both)
    field = BoxUnion.box([-3350.0, -2350.0], [3350.0, 2350.0])
    print(f"{'n':>3} {'boxes (no hull)':>16} {'step [ms]':>10} {'boxes (hull)':>13} {'step [ms]':>10} "
          f"{'ratio':>7}  truth inside (no hull / hull)")
    plain, hulled = field, field
    plain_alive = True
    for n, ring in enumerate(rings, start=1):
        if plain_alive:
            t0 = time.perf_counter()
            plain = plain.intersect(ring)
            t_plain = time.perf_counter() - t0
            if plain.n > max_boxes:
                plain_alive = False
        t0 = time.perf_counter()
        hulled = hulled.intersect(ring).merge(delta=delta, measure="area")
        t_hull = time.perf_counter() - t0
        inside_plain = bool(plain.contains(truth[None])[0]) if plain_alive else None
        inside_hull = bool(hulled.contains(truth[None])[0])
        boxes_plain = f"{plain.n:d}" if plain_alive else f"> {max_boxes} (stopped)"
        ms_plain = f"{1e3 * t_plain:10.2f}" if plain_alive else f"{'-':>10}"
        ratio = f"{t_plain / t_hull:7.2f}" if plain_alive else f"{'-':>7}"
        print(f"{n:3d} {boxes_plain:>16} {ms_plain} {hulled.n:13d} {1e3 * t_hull:10.2f} {ratio}  "
              f"{inside_plain} / {inside_hull}")


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:3]]
    for d in (1.05, 1.5):
        print(f"\nhull merging with delta = {d} (by area)")
        main(*args, delta=d)
