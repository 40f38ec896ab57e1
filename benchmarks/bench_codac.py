"""The constraint method against Codac (chapter 5.4, beyond the thesis): the full study.

For each of the four problems of :mod:`worldmodel.further.solver_comparison` ((a) pylon ring plus
bearing, (b) one line percept on the SPL field, (c) a goal post and two lines, (d) frame ->
odometry -> frame), ``N`` random truths inside the noise bounds (default 200) and every
resolution of each solver -- the package's fixed landmark cells 400/200/100/50 mm (1/2/4/8
pieces per oblique line), Codac's paving widths 400/200/100 (mm in x and y, mrad in the
heading) and, where the package has it, the boundary-refining solver ``"refined"`` at
400/200/100/50 -- it prints per problem: truth contained (%), the median over the truths of
the volume against the exact set, connected components (those holding exact points in
parentheses), boxes and the median time per solve; then, per problem and equal resolution,
which solver is tighter and which faster. The chapter prints the same table for a reduced
set of truths and resolutions.

Every truth has its own generator, seeded by ``(SEED, problem, index)``, which draws the
problem and then the dense sample of the exact set. The exact set is sampled inside the
package's coarsest result (level 0, always an outer approximation), so it does not depend on
which solvers run: a row of one run and a row of another run are measured against the same
estimate. Rows are written to ``_build/bench/codac.json``; with ``--resume`` a run keeps the
rows of that file and computes only the missing ones (e.g. ``--solvers refined`` after a run
of the other two).

Soundness is asserted: every result must contain its truth and every exact sample point.

Run on demand (``make bench``, or ``.venv/bin/python benchmarks/bench_codac.py [N] [kinds]
[--jobs J] [--solvers package,codac,refined] [--resume]``, e.g. ``bench_codac.py 50 ad``).
The full run takes about 50 minutes on 2 cores: Codac's paving of (b) at width 100 and the
package's fixed 50 mm cells in (d) take seconds per truth.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from worldmodel.further import solver_comparison as sc

SEED = 20110516
#: dense sample of the exact set per truth (inside the package's level-0 result)
N_SAMPLES = 8000
ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "_build" / "bench" / "codac.json"
RECORD = ROOT / "benchmarks" / "results" / "codac.json"
REFINED_WIDTHS = (400.0, 200.0, 100.0, 50.0)


def _truth_rng(kind: str, i: int) -> np.random.Generator:
    return np.random.default_rng([SEED, ord(kind), i])


def _solvers(names: list[str]) -> list[tuple[str, float, Any]]:
    """(solver, resolution, solve(problem)) for every requested solver and resolution."""
    out: list[tuple[str, float, Any]] = []
    if "package" in names:
        for lv in sc.PACKAGE_LEVELS:
            out.append(("package", sc.package_resolution(lv)[0],
                        lambda pr, lv=lv: sc.package_solve(pr, lv)))
    if "codac" in names:
        for e in sc.CODAC_EPS:
            out.append(("codac", float(e), lambda pr, e=e: sc.codac_solve(pr, e)))
    if "refined" in names:
        solve = getattr(sc, "refined_solve", None)
        if solve is None:
            raise SystemExit("this version of the package has no refined solver "
                             "(solver_comparison.refined_solve)")
        for w in REFINED_WIDTHS:
            out.append(("refined", w, lambda pr, w=w, s=solve: s(pr, w)))
    return out


def one_truth(args: tuple[str, int, list[str], set]) -> list[dict[str, Any]]:
    """All requested solves of truth ``i`` of problem ``kind`` (rows already present in
    ``done`` as (solver, resolution) are skipped)."""
    kind, i, names, done = args
    rng = _truth_rng(kind, i)
    pr = sc.make_problem(kind, rng)
    coarse = sc.package_solve(pr, 0)
    exact = sc.exact_samples(pr, coarse, N_SAMPLES, rng)
    rows = []
    for solver, res, solve in _solvers(names):
        if (solver, res) in done:
            continue
        t0 = time.perf_counter()
        boxes = solve(pr)
        ms = 1000.0 * (time.perf_counter() - t0)
        row: dict[str, Any] = {"kind": kind, "truth_index": i, "solver": solver,
                               "resolution": res, "time_ms": ms}
        row.update(sc.measure(pr, boxes, exact, np.random.default_rng([SEED, i, 7])))
        row["exact_volume"] = exact.volume
        row["exact_points"] = float(len(exact.points))
        rows.append(row)
    return rows


def verdicts(summary: list[dict[str, Any]]) -> list[str]:
    """Per problem and resolution held by two or more solvers: which is tighter (a
    difference of the median volume ratios below 5 % is not called one) and which faster."""
    by: dict[tuple[str, float], list[dict[str, Any]]] = {}
    for s in summary:
        by.setdefault((s["kind"], s["resolution"]), []).append(s)
    lines = []
    for (k, res), g in sorted(by.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        if len(g) < 2:
            continue
        best = min(g, key=lambda s: s["volume_ratio"])
        close = [s["solver"] for s in g
                 if s["volume_ratio"] <= 1.05 * best["volume_ratio"]]
        tight = best["solver"] if len(close) == 1 else " and ".join(close) + " (within 5 %)"
        fast = sorted(g, key=lambda s: s["time_ms"])
        f = fast[1]["time_ms"] / max(fast[0]["time_ms"], 1e-9)
        by_f = f"{f:.1f}x" if f < 10 else f"{f:.0f}x"
        lines.append(f"({k}) at {res:.0f}: tighter {tight}; fastest {fast[0]['solver']}, "
                     f"{by_f} faster than {fast[1]['solver']}")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("n", nargs="?", type=int, default=200, help="truths per problem")
    ap.add_argument("kinds", nargs="?", default="abcd")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--solvers", default=None,
                    help="comma-separated: package, codac, refined (default: all there are)")
    ap.add_argument("--resume", action="store_true",
                    help="keep the rows of _build/bench/codac.json, compute the missing ones")
    ap.add_argument("--record", action="store_true",
                    help=f"also write the summary to {RECORD.relative_to(ROOT)} (the "
                         "full study the chapter shows)")
    a = ap.parse_args()
    t_start = time.perf_counter()
    names = (a.solvers.split(",") if a.solvers else
             ["package", "codac"] + (["refined"] if hasattr(sc, "refined_solve") else []))
    old: list[dict[str, Any]] = []
    if a.resume and OUT.exists():
        old = json.loads(OUT.read_text())["rows"]
    done: dict[tuple[str, int], set] = {}
    for r in old:
        done.setdefault((r["kind"], r["truth_index"]), set()).add(
            (r["solver"], float(r["resolution"])))
    rows = list(old)
    for k in a.kinds:
        t0 = time.perf_counter()
        tasks = [(k, i, names, done.get((k, i), set())) for i in range(a.n)]
        with ProcessPoolExecutor(max_workers=max(1, a.jobs)) as pool:
            for part in pool.map(one_truth, tasks, chunksize=4):
                rows.extend(part)
        kr = [r for r in rows if r["kind"] == k and r["truth_index"] < a.n]
        bad = [r for r in kr if r["truth"] != 1.0 or r["exact_inside"] != 1.0]
        assert not bad, f"a solver lost the truth or an exact point: {bad[:3]}"
        summ = sc.summarize_study(kr)
        print(f"== problem ({k}) {sc.PROBLEM_NAMES[k]}: {a.n} truths, "
              f"{time.perf_counter() - t0:.0f} s on {a.jobs} processes")
        print(sc.format_table(summ))
        for line in verdicts(summ):
            print("  " + line)
        print(flush=True)
        OUT.parent.mkdir(parents=True, exist_ok=True)
        OUT.write_text(json.dumps({"seed": SEED, "n_samples": N_SAMPLES, "rows": rows}))
    if a.record:
        record(rows, a, time.perf_counter() - t_start)


def record(rows: list[dict[str, Any]], a: argparse.Namespace, seconds: float) -> None:
    """Write the full study's summary, with where and when it was run, to RECORD."""
    import platform
    import subprocess

    kr = [r for r in rows if r["kind"] in a.kinds and r["truth_index"] < a.n]
    summ = sc.summarize_study(kr)
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    RECORD.parent.mkdir(parents=True, exist_ok=True)
    RECORD.write_text(json.dumps({
        "what": "benchmarks/bench_codac.py: the full study of chapter 5.4",
        "date": time.strftime("%Y-%m-%d"), "commit": commit, "truths": a.n,
        "kinds": a.kinds, "seed": SEED, "n_samples": N_SAMPLES,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {a.jobs} processes",
        "seconds_last_run": round(seconds), "rows": len(kr),
        "sound": all(r["truth"] == 1.0 and r["exact_inside"] == 1.0 for r in kr),
        "summary": summ, "verdicts": verdicts(summ)}, indent=1) + "\n")
    print(f"recorded in {RECORD.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
