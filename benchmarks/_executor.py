"""Where a benchmark's study runs: a local process pool (``--jobs``) or a dask cluster
(``--scheduler ADDRESS``), as one executor for :func:`worldmodel.core.parallel.map_tasks`.

The studies' tasks carry their own seeds, so the numbers do not depend on the choice; see
benchmarks/README.md ("Running a study on a cluster").
"""

from __future__ import annotations

import argparse
import contextlib
import os
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any


def add_options(ap: argparse.ArgumentParser, default_jobs: int | None = None) -> None:
    """Add ``--jobs J`` (default ``default_jobs``, else the number of cores) and
    ``--scheduler ADDRESS`` to a benchmark's argument parser."""
    jobs = default_jobs if default_jobs is not None else os.cpu_count() or 1
    ap.add_argument("--jobs", type=int, default=jobs,
                    help=f"local worker processes (default {jobs})")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="run the tasks on the dask cluster of this scheduler, e.g. "
                         "tcp://10.0.0.1:8786 (needs the extra: pip install -e '.[cluster]')")


def where(a: argparse.Namespace) -> str:
    """The executor of :func:`executor` in words, for the printed report."""
    return f"the dask cluster at {a.scheduler}" if a.scheduler else f"{a.jobs} processes"


@contextlib.contextmanager
def executor(a: argparse.Namespace, *, serial_if_one: bool = False) -> Iterator[Any]:
    """The executor of the options: a ``dask.distributed.Client`` of ``--scheduler``, else a
    ``ProcessPoolExecutor`` of ``--jobs`` workers (``None``, this process, for one job when
    ``serial_if_one``)."""
    if a.scheduler:
        from distributed import Client     # the optional extra "cluster"
        with Client(a.scheduler) as client:
            # every worker must have the package installed (benchmarks/README.md)
            yield client
        return
    if serial_if_one and a.jobs <= 1:
        yield None
        return
    with ProcessPoolExecutor(max_workers=max(1, a.jobs)) as pool:
        yield pool
