"""Studies that scale out (issue 26): :func:`worldmodel.core.parallel.map_tasks` keeps the
tasks' order, and a reduced study gives the same numbers, bit for bit, in this process, on a
process pool (the benchmarks' default) and on a dask cluster (``distributed.LocalCluster``,
skipped without the extra ``cluster``).

Only measured times differ between executors; they are left out of the comparisons.
"""
from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from worldmodel.core import validation as v
from worldmodel.core.parallel import map_tasks

#: the entries of the studies' rows that are measured times, not results
TIMES = {"median_step_ms", "time_ms", "step_ms"}


def _square(task: tuple[int, int]) -> tuple[int, float]:
    i, seed = task
    return i, float(np.random.default_rng(seed).normal())


def _fails(task: int) -> int:
    if task == 2:
        raise RuntimeError("task 2 failed")
    return task


def _canon(rows) -> list[str]:
    """Each row without its times, as the exact repr of its values (repr(float) round-trips,
    so equal strings are equal bits; NaN compares equal to NaN here)."""
    return [repr(sorted((k, x) for k, x in r.items() if k not in TIMES)) for r in rows]


# ------------------------------------------------------------------------------ map_tasks

def test_map_tasks_keeps_order_and_seeds_on_any_executor():
    tasks = [(i, 100 + i) for i in range(13)]
    serial = map_tasks(_square, tasks)
    assert [r[0] for r in serial] == list(range(13))
    assert serial[3] == (3, float(np.random.default_rng(103).normal()))
    with ThreadPoolExecutor(max_workers=3) as pool:
        assert map_tasks(_square, tasks, pool, chunksize=4) == serial
    # a generator of tasks is taken as it is made
    assert map_tasks(_square, (t for t in tasks)) == serial
    assert map_tasks(_square, []) == []


def test_map_tasks_raises_a_task_error_and_refuses_by_name():
    with pytest.raises(RuntimeError, match="task 2 failed"):
        map_tasks(_fails, [0, 1, 2, 3])
    with ThreadPoolExecutor(max_workers=2) as pool, pytest.raises(RuntimeError, match="task 2"):
        map_tasks(_fails, [0, 1, 2, 3], pool)
    for kwargs, name in [({"fn": 3.0, "tasks": [1]}, "fn"),
                         ({"fn": abs, "tasks": 5}, "tasks"),
                         ({"fn": abs, "tasks": "abc"}, "tasks"),
                         ({"fn": abs, "tasks": [1], "executor": "pool"}, "executor"),
                         ({"fn": abs, "tasks": [1], "chunksize": 0}, "chunksize")]:
        with pytest.raises(ValueError, match=name):
            map_tasks(**kwargs)


def test_executor_check():
    assert v.executor("executor", None) is None
    with ThreadPoolExecutor(max_workers=1) as pool:
        assert v.executor("executor", pool) is pool
    with pytest.raises(ValueError, match="ex must be None or an executor"):
        v.executor("ex", map)


# ---------------------------------------------------------------- a reduced study on a cluster

def test_studies_are_equal_in_process_on_a_pool_and_on_a_dask_cluster():
    distributed = pytest.importorskip("distributed")
    from worldmodel.further import inconsistency, solver_comparison as sc, tuning

    # §5.3 reduced: 2 logs (seeds), every method, the logs drawn in order from one generator
    def logs():
        rng = np.random.default_rng(26)
        return (inconsistency.inconsistency_log(rng, 20, target="random") for _ in range(2))

    def tune(executor):
        return tuning.tune("constraint", train, np.random.default_rng(5), maxiter=1,
                           popsize=2, skip=2, executor=executor)

    def study(executor):
        # §5.4 reduced, without Codac: 2 truths of problem (a), the package's coarsest cells
        return sc.study(("a",), 2, np.random.default_rng(54), package_levels=(0,),
                        codac_eps=(), n_samples=200, executor=executor)

    train = [tuning.parameter_log(np.random.default_rng(3), 12)]
    # the default path: the loop of the chapter and of the benchmark, in this process
    loop = [inconsistency.inconsistency_run(lg, m) for lg in logs()
            for m in inconsistency.METHODS]
    assert [r["method"] for r in loop] == 2 * list(inconsistency.METHODS)

    # the benchmarks' default executor: a process pool (forked: the compiled kernels come along)
    with ProcessPoolExecutor(max_workers=2,
                             mp_context=multiprocessing.get_context("fork")) as pool:
        on_pool = (inconsistency.inconsistency_runs(logs(), executor=pool, chunksize=2),
                   tune(pool), study(pool))
    with distributed.LocalCluster(processes=False, n_workers=2, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        on_client = (inconsistency.inconsistency_runs(logs(), executor=client),
                     tune(client), study(client))
        study_cf = study(client.get_executor())     # its concurrent.futures face

    assert _canon(on_pool[0]) == _canon(loop)
    assert _canon(on_client[0]) == _canon(loop)
    # the search evaluated per generation: the same on every executor, and it kept the best
    t_pool, t_client = on_pool[1], on_client[1]
    assert (t_pool.x, t_pool.fun, t_pool.nfev) == (t_client.x, t_client.fun, t_client.nfev)
    assert t_pool.nfev == 2 * 4 * (1 + 1) and t_pool.fun <= t_pool.fun0
    # the package study, one generator per truth: the same rows on every executor
    s_pool = on_pool[2]
    assert [r["truth_index"] for r in s_pool] == [0, 1]
    assert all(r["truth"] == 1.0 and r["exact_inside"] == 1.0 for r in s_pool)
    assert s_pool[0]["volume"] != s_pool[1]["volume"]     # two truths, two problems
    assert _canon(on_client[2]) == _canon(s_pool)
    assert _canon(study_cf) == _canon(s_pool)
