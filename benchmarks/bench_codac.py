"""The constraint method against Codac (chapter 5.4, beyond the thesis): the full study.

For each of the four problems of :mod:`worldmodel.solver_comparison` ((a) pylon ring plus
bearing, (b) one line percept on the SPL field, (c) a goal post and two lines, (d) frame ->
odometry -> frame), ``N`` random truths inside the noise bounds (default 200), every
resolution of both solvers (package landmark cells 400/200/100/50 mm with 1/2/4/8 pieces per
oblique line; Codac paving widths 400/200/100 mm and mrad): truth contained (%), volume
against the exact set (median ratio; exact set by dense sampling), connected components
(those holding exact points in parentheses), boxes, median time per solve. The chapter
prints the same table for a reduced set.

Run on demand: ``.venv/bin/python benchmarks/bench_codac.py [N] [problems]``, e.g.
``bench_codac.py 50 abd``. The full default run takes long (Codac's paving of problem (b)
at 100 mm takes seconds per truth).
"""

from __future__ import annotations

import sys
import time

import numpy as np

from worldmodel import solver_comparison as sc


def main(n: int = 200, kinds: str = "abcd") -> None:
    rng = np.random.default_rng(20110516)
    for k in kinds:
        t0 = time.perf_counter()
        rows = sc.study([k], n, rng, n_samples=8000)
        summ = sc.summarize_study(rows)
        assert all(r["truth"] == 1.0 and r["exact_inside"] == 1.0 for r in rows), \
            "a solver lost the truth or an exact point"
        print(f"== problem ({k}) {sc.PROBLEM_NAMES[k]}: {n} truths, "
              f"{time.perf_counter() - t0:.0f} s")
        print(sc.format_table(summ))
        print(flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200,
         sys.argv[2] if len(sys.argv) > 2 else "abcd")
