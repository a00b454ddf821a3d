"""One executor interface for embarrassingly parallel sweeps (DESIGN.md, "Scale beyond one
machine"): a local process pool by default, Dask distributed when a scheduler address is given.

    with make_executor(workers=2) as ex:               # local processes
        results = ex.map(run_one, jobs)
    with make_executor(scheduler="tcp://host:8786") as ex:   # a Dask cluster
        results = ex.map(run_one, jobs)

`map` keeps the order of `jobs`. Functions and jobs must be picklable (module-level functions).
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from typing import Callable, Iterable, List, Optional


class LocalExecutor:
    def __init__(self, workers: Optional[int] = None):
        self.workers = workers or os.cpu_count() or 1
        self._pool: Optional[ProcessPoolExecutor] = None

    def __enter__(self) -> "LocalExecutor":
        if self.workers > 1:
            self._pool = ProcessPoolExecutor(max_workers=self.workers)
        return self

    def __exit__(self, *exc) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)

    def map(self, fn: Callable, jobs: Iterable) -> List:
        jobs = list(jobs)
        if self._pool is None:  # one worker: no process start-up cost, easier to debug
            return [fn(j) for j in jobs]
        return list(self._pool.map(fn, jobs))


class DaskExecutor:
    def __init__(self, scheduler: str):
        try:
            from dask.distributed import Client
        except ImportError as e:  # dask is optional: only clusters need it
            raise RuntimeError("a scheduler address needs dask.distributed: pip install 'dask[distributed]'") from e
        self._client = Client(scheduler)

    def __enter__(self) -> "DaskExecutor":
        return self

    def __exit__(self, *exc) -> None:
        self._client.close()

    def map(self, fn: Callable, jobs: Iterable) -> List:
        futures = self._client.map(fn, list(jobs), pure=False)
        return self._client.gather(futures)


def make_executor(workers: Optional[int] = None, scheduler: Optional[str] = None):
    """A Dask executor when `scheduler` is given, else a local process pool of `workers`."""
    return DaskExecutor(scheduler) if scheduler else LocalExecutor(workers)
