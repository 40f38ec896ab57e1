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
which solver is tighter and which faster, and Codac's finest paving against the package's
finest cells (:func:`worldmodel.further.solver_comparison.verdicts`). The chapter prints the
same table for a reduced set of truths and resolutions.

Two more solvers (chapter 5.4): ``"locator"``, the package's covers run through chapter 4's
``ConstraintLocator`` with its box budget and running-intersection cap
(:func:`~worldmodel.further.solver_comparison.locator_solve`, cells 400/200/100/50 mm), and
``"separator"``, Codac's separators paved as one paving per candidate line
(:func:`~worldmodel.further.solver_comparison.codac_separator_solve`, widths 400/200/100; on
problem (b) only, the problem with a union of candidate lines).
``--separator-truths N`` runs the separators on the first N truths only (they take
seconds per truth at width 100). ``--single SECONDS`` also times the single paving over the
union of all lines on the first truth of (b) at widths 400, 200 and 100, each stopped after
SECONDS, and records whether it finished; with ``--single-only --record`` only that entry of
the record is replaced.

Every truth has its own generator, seeded by ``(SEED, problem, index)``, which draws the
problem and then the dense sample of the exact set. The exact set is sampled inside the
package's coarsest result (level 0, always an outer approximation), so it does not depend on
which solvers run: a row of one run and a row of another run are measured against the same
estimate. Rows are written to ``_build/bench/codac.json``; with ``--resume`` a run keeps the
rows of that file and computes only the missing ones (e.g. ``--solvers refined`` after a run
of the other two).

Soundness is asserted: every result must contain its truth and every exact sample point.

Run on demand (``make bench``, or ``.venv/bin/python benchmarks/bench_codac.py [N] [kinds]
[--jobs J | --scheduler ADDRESS] [--solvers package,codac,refined] [--resume]``, e.g.
``bench_codac.py 50 ad``; ``--scheduler`` runs the truths on a dask cluster, see
benchmarks/README.md -- the same rows, as every truth has its own seed).
The full run takes about 50 minutes on 2 cores: Codac's paving of (b) at width 100 and the
package's fixed 50 mm cells in (d) take seconds per truth. ``--solvers locator,separator
--record`` adds the two newer solvers' rows to the record without recomputing the
others (their summary lines are kept from the record).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import time
from typing import Any

import numpy as np

import _executor
from worldmodel.core.parallel import map_tasks
from worldmodel.further import solver_comparison as sc

SEED = 20110516
#: dense sample of the exact set per truth (inside the package's level-0 result)
N_SAMPLES = 8000
ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "_build" / "bench" / "codac.json"
RECORD = ROOT / "benchmarks" / "results" / "codac.json"
REFINED_WIDTHS = (400.0, 200.0, 100.0, 50.0)
#: the problems the separator solver runs on (the split formulation of problem (b))
SEPARATOR_KINDS = ("b",)
ALL_SOLVERS = ("package", "codac", "refined", "locator", "separator")


def _truth_rng(kind: str, i: int) -> np.random.Generator:
    return np.random.default_rng([SEED, ord(kind), i])


def _solvers(names: list[str], kind: str = "a") -> list[tuple[str, float, Any]]:
    """(solver, resolution, solve(problem)) for every requested solver and resolution of
    problem ``kind``."""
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
    if "locator" in names:
        for lv in sc.PACKAGE_LEVELS:
            out.append(("locator", sc.package_resolution(lv)[0],
                        lambda pr, lv=lv: sc.locator_solve(pr, lv)))
    if "separator" in names and kind in SEPARATOR_KINDS:
        for e in sc.CODAC_EPS:
            out.append(("separator", float(e),
                        lambda pr, e=e: sc.codac_separator_solve(pr, e)))
    return out


_WARM: set = set()


def _warm_up(names: list[str]) -> None:
    """Compile (or load) the locator's kernels once per process, outside the timing."""
    if "locator" in names and "locator" not in _WARM:
        sc.locator_solve(sc.make_problem("d", np.random.default_rng(0)), 0)
        _WARM.add("locator")


def one_truth(args: tuple[str, int, list[str], set]) -> list[dict[str, Any]]:
    """All requested solves of truth ``i`` of problem ``kind`` (rows already present in
    ``done`` as (solver, resolution) are skipped)."""
    kind, i, names, done = args
    _warm_up(names)
    rng = _truth_rng(kind, i)
    pr = sc.make_problem(kind, rng)
    coarse = sc.package_solve(pr, 0)
    exact = sc.exact_samples(pr, coarse, N_SAMPLES, rng)
    rows = []
    for solver, res, solve in _solvers(names, kind):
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


#: the verdicts in words, computed from the summary (the package's function)
verdicts = sc.verdicts


def single_attempt(seconds: float, eps: float = 400.0) -> dict[str, Any]:
    """Time the single separator paving (one over the union of all lines) on truth 0 of (b),
    in a child process stopped after ``seconds``."""
    import multiprocessing as mp

    def run(q: Any) -> None:
        pr = sc.make_problem("b", _truth_rng("b", 0))
        t0 = time.perf_counter()
        out = sc.codac_separator_solve(pr, eps, split=False)
        q.put((time.perf_counter() - t0, out.n))

    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=run, args=(q,))
    t0 = time.perf_counter()
    p.start()
    p.join(seconds)
    if p.is_alive():
        p.terminate()
        p.join()
        return {"eps": eps, "finished": False, "limit_s": seconds,
                "seconds": round(time.perf_counter() - t0, 1)}
    sec, n = q.get()
    return {"eps": eps, "finished": True, "limit_s": seconds, "seconds": round(sec, 2),
            "boxes": n}


#: the widths at which the single separator paving of (b) is timed
SINGLE_WIDTHS = (400.0, 200.0, 100.0)


def single_widths(seconds: float) -> list[dict[str, Any]]:
    """The single separator paving of (b), truth 0, timed at each of SINGLE_WIDTHS."""
    out = []
    for eps in SINGLE_WIDTHS:
        one = single_attempt(seconds, eps)
        print(f"single separator paving of (b), truth 0, width {eps:.0f}: {one}",
              flush=True)
        out.append(one)
    return out


def record_single(single: list[dict[str, Any]], seconds: float) -> None:
    """Replace the record's single-paving entry, keeping the rest, with a line on the run."""
    import subprocess
    import sys

    old = json.loads(RECORD.read_text())
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    old["separator_single"] = single
    old.setdefault("runs", []).append(
        f"separator_single: bench_codac.py {' '.join(sys.argv[1:])} at commit {commit}, "
        f"{round(seconds)} s on {time.strftime('%Y-%m-%d')}, load average "
        f"{os.getloadavg()[0]:.1f} at its end")
    RECORD.write_text(json.dumps(old, indent=1) + "\n")
    print(f"recorded in {RECORD.relative_to(ROOT)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("n", nargs="?", type=int, default=200, help="truths per problem")
    ap.add_argument("kinds", nargs="?", default="abcd")
    _executor.add_options(ap)
    ap.add_argument("--solvers", default=None,
                    help="comma-separated: package, codac, refined, locator, separator "
                         "(default: all)")
    ap.add_argument("--separator-truths", type=int, default=None, metavar="N",
                    help="run the separator solver on the first N truths only (default: "
                         "all)")
    ap.add_argument("--single", type=float, default=0.0, metavar="SECONDS",
                    help="also time the single separator paving of (b) at widths "
                         f"{', '.join(f'{w:.0f}' for w in SINGLE_WIDTHS)}, each stopped "
                         "after SECONDS (default: not run)")
    ap.add_argument("--single-only", action="store_true",
                    help="with --single and --record: time the single paving only and "
                         "replace just that entry of the record")
    ap.add_argument("--resume", action="store_true",
                    help="keep the rows of _build/bench/codac.json, compute the missing ones")
    ap.add_argument("--record", action="store_true",
                    help=f"also write the summary to {RECORD.relative_to(ROOT)} (the "
                         "full study the chapter shows)")
    a = ap.parse_args()
    t_start = time.perf_counter()
    if a.single_only:
        if a.single <= 0:
            ap.error("--single-only needs --single SECONDS")
        single = single_widths(a.single)
        if a.record:
            record_single(single, time.perf_counter() - t_start)
        return
    names = a.solvers.split(",") if a.solvers else list(ALL_SOLVERS)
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
        n_sep = a.n if a.separator_truths is None else a.separator_truths
        tasks = [(k, i, [s for s in names if s != "separator" or i < n_sep],
                  done.get((k, i), set())) for i in range(a.n)]
        with _executor.executor(a) as ex:
            for part in map_tasks(one_truth, tasks, ex, chunksize=4):
                rows.extend(part)
        kr = [r for r in rows if r["kind"] == k and r["truth_index"] < a.n]
        bad = [r for r in kr if r["truth"] != 1.0 or r["exact_inside"] != 1.0]
        assert not bad, f"a solver lost the truth or an exact point: {bad[:3]}"
        summ = sc.summarize_study(kr)
        print(f"== problem ({k}) {sc.PROBLEM_NAMES[k]}: {a.n} truths, "
              f"{time.perf_counter() - t0:.0f} s on {_executor.where(a)}")
        print(sc.format_table(summ))
        for line in verdicts(summ):
            print("  " + line)
        print(flush=True)
        OUT.parent.mkdir(parents=True, exist_ok=True)
        OUT.write_text(json.dumps({"seed": SEED, "n_samples": N_SAMPLES, "rows": rows}))
    single = single_widths(a.single) if a.single > 0 else None
    if a.record:
        record(rows, a, time.perf_counter() - t_start, names, single)


def record(rows: list[dict[str, Any]], a: argparse.Namespace, seconds: float,
           names: list[str] | None = None,
           single: list[dict[str, Any]] | None = None) -> None:
    """Write the full study's summary, with where and when it was run, to RECORD.

    The summary lines of solvers this run did not compute are kept from the record (same
    truths and exact estimates: one seeded generator per truth), and so are its notes on
    earlier runs; a line on this run is added."""
    import platform
    import subprocess

    kr = [r for r in rows if r["kind"] in a.kinds and r["truth_index"] < a.n]
    summ = sc.summarize_study(kr)
    old = json.loads(RECORD.read_text()) if RECORD.exists() else {}
    ran = {s["solver"] for s in summ}
    kept = [s for s in old.get("summary", []) if s["solver"] not in ran]
    order = {s: i for i, s in enumerate(ALL_SOLVERS)}
    summ = sorted(kept + summ, key=lambda s: (s["kind"], order.get(s["solver"], 9),
                                              -s["resolution"]))
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    runs = list(old.get("runs", [])) if kept else []
    import sys

    runs.append(f"{','.join(sorted(ran))} rows: bench_codac.py {' '.join(sys.argv[1:])} "
                f"at commit {commit}, "
                f"{round(seconds)} s on {time.strftime('%Y-%m-%d')}, load average "
                f"{os.getloadavg()[0]:.1f} at its end")
    out = {
        "what": "benchmarks/bench_codac.py: the full study of chapter 5.4",
        "date": time.strftime("%Y-%m-%d"), "commit": commit, "truths": a.n,
        "kinds": a.kinds, "seed": SEED, "n_samples": N_SAMPLES,
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, {a.jobs} processes",
        "seconds_last_run": round(seconds),
        "rows": len(kr) + (old.get("rows", 0) if kept else 0),
        "sound": all(r["truth"] == 1.0 and r["exact_inside"] == 1.0 for r in kr)
        and (old.get("sound", True) if kept else True),
        "summary": summ, "verdicts": verdicts(summ), "runs": runs}
    if single is not None:
        out["separator_single"] = single
    elif "separator_single" in old:
        out["separator_single"] = old["separator_single"]
    RECORD.parent.mkdir(parents=True, exist_ok=True)
    RECORD.write_text(json.dumps(out, indent=1) + "\n")
    print(f"recorded in {RECORD.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
