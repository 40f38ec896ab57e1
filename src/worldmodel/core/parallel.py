"""Studies that scale out: one task function over many tasks, in order, on any executor.

The one home of the package's parallel map (issue 26). :func:`map_tasks` runs ``fn(task)``
for every task -- in this process when no executor is given, else on anything with the
:class:`concurrent.futures.Executor` interface (``submit``/``map``): a
:class:`~concurrent.futures.ProcessPoolExecutor`, a ``dask.distributed.Client`` or its
``get_executor()`` to run on a cluster. The results come back in the order of the tasks.

Determinism is the caller's part and the rule of the package's studies: a task carries all it
needs -- its data and its own seed -- and the task function uses nothing else that is random,
so the results do not depend on which worker runs which task, nor on the executor. Only
measured times (e.g. a row's ``time_ms``) differ between runs.

:func:`worldmodel.core.validation.executor` is the argument check of the functions that take
an ``executor``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from worldmodel.core import validation as v

__all__ = ["map_tasks"]


def _is_dask_client(executor: Any) -> bool:
    # a dask.distributed.Client: its map returns futures (gathered here), not results
    return (type(executor).__module__.split(".")[0] == "distributed"
            and callable(getattr(executor, "gather", None)))


def map_tasks(fn: Callable[[Any], Any], tasks: Iterable[Any], executor: Any = None, *,
              chunksize: int = 1) -> list[Any]:
    """``[fn(task) for task in tasks]``, on ``executor`` if one is given, in the tasks' order.

    With ``executor=None`` the tasks run one after the other in this process. With a
    :class:`~concurrent.futures.ProcessPoolExecutor` it is ``list(executor.map(fn, tasks,
    chunksize=chunksize))``; with a ``dask.distributed.Client``, one ``submit`` per task
    (``pure=False``: every task runs) and ``gather``; with any other executor (a thread
    pool, a ``Client``'s ``get_executor()``), one ``submit`` per task and the futures'
    results. ``tasks`` may be a generator: each task is sent to the executor as it is made,
    so making the tasks (e.g. drawing logs in order from one generator) overlaps with running
    the earlier ones. ``fn`` and the tasks must pickle for a process pool (a module-level
    function; dask also takes closures).

    The results are those of the serial run whatever the executor, provided each task carries
    its own data and seed and ``fn`` draws no other random numbers (see the module).

    Parameters
    ----------
    fn : callable
        The task function, called with one task.
    tasks : iterable
        The tasks (any objects ``fn`` takes), a list, tuple or generator; not a string or
        mapping.
    executor : object or None, optional
        Where to run: ``None`` (default, this process) or an executor with ``submit`` and
        ``map`` (see above).
    chunksize : int, optional
        Tasks sent to a worker at once by a process pool, 1 to 100000 (default 1; ignored
        by the other executors).

    Returns
    -------
    list
        ``fn(task)`` for each task, in the order of ``tasks``.

    Raises
    ------
    ValueError
        If ``fn`` is not callable, ``tasks`` is not an iterable (or a string or mapping),
        ``executor`` is not ``None`` or an executor, or ``chunksize`` is out of range. An
        exception of a task is raised here as it was raised there.
    """
    from collections.abc import Iterable as _Iterable, Mapping
    fn = v.function("fn", fn)
    if isinstance(tasks, (str, bytes, Mapping)) or not isinstance(tasks, _Iterable):
        raise ValueError(f"tasks must be an iterable of tasks, got {type(tasks).__name__} "
                         f"{v.show(tasks)}")
    executor = v.executor("executor", executor)
    chunksize = v.integer("chunksize", chunksize, minimum=1, maximum=100_000)
    if executor is None:
        return [fn(t) for t in tasks]
    if isinstance(executor, ProcessPoolExecutor):
        return list(executor.map(fn, tasks, chunksize=chunksize))
    if _is_dask_client(executor):
        futures = [executor.submit(fn, t, pure=False) for t in tasks]
        return list(executor.gather(futures))
    # any other executor (a thread pool, a dask get_executor(), ...): one submit per task
    futures = [executor.submit(fn, t) for t in tasks]
    try:
        return [f.result() for f in futures]
    finally:
        for f in futures:
            f.cancel()
