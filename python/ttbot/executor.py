"""One executor interface for embarrassingly parallel sweeps (DESIGN.md, "Scale beyond one
machine"): a local process pool by default, Dask distributed when a scheduler address is given.

    with make_executor(workers=2) as ex:               # local processes
        results = ex.map(run_one, jobs, desc="launcher runs")
    with make_executor(scheduler="tcp://host:8786") as ex:   # a Dask cluster
        results = ex.map(run_one, jobs)

`map` keeps the order of `jobs` and, with `desc`, shows a progress bar of finished jobs
(:mod:`ttbot.progress`); `on_result` is called in the caller's process with each job's result
as it finishes (a job's manifest records each file then, ttbot.file_manifest). Functions and jobs must be picklable (module-level functions).

Ctrl-C: the local workers ignore SIGINT (the terminal sends it to the whole process group), so
only the caller sees KeyboardInterrupt; leaving the ``with`` block on it cancels the jobs not
started and ends the workers at once, rather than waiting for the runs under way. A Dask
executor cancels its futures and closes its client. With one local worker the jobs run in the
caller's process, and a C++ run there finishes before Ctrl-C takes effect.
"""

from __future__ import annotations

import logging
import os
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Iterable, List, Optional

from ttbot import progress

logger = logging.getLogger(__name__)


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalExecutor:
    def __init__(self, workers: Optional[int] = None):
        self.workers = workers or os.cpu_count() or 1
        self._pool: Optional[ProcessPoolExecutor] = None

    def __enter__(self) -> "LocalExecutor":
        if self.workers > 1:
            self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=_ignore_sigint)
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if self._pool is None:
            return
        if exc_type is None:
            self._pool.shutdown(wait=True)
            return
        # Interrupted or failed: the results are not wanted; do not wait for the runs under way.
        if hasattr(self._pool, "terminate_workers"):  # Python >= 3.14
            self._pool.terminate_workers()
        else:  # no public way before: end the processes, and the pool notices they are gone
            for proc in list((self._pool._processes or {}).values()):
                proc.terminate()
        self._pool.shutdown(wait=True, cancel_futures=True)

    def map(self, fn: Callable, jobs: Iterable, desc: Optional[str] = None,
            on_result: Optional[Callable] = None) -> List:
        jobs = list(jobs)
        done = on_result or (lambda r: None)
        with progress.bar(len(jobs), desc, unit="job") as bar:
            if self._pool is None:  # one worker: no process start-up cost, easier to debug
                results = []
                for j in jobs:
                    results.append(fn(j))
                    done(results[-1])
                    bar.update()
                return results
            futures = [self._pool.submit(fn, j) for j in jobs]
            for f in as_completed(futures):
                done(f.result())  # the first failure ends the sweep
                bar.update()
            return [f.result() for f in futures]


class DaskExecutor:
    def __init__(self, scheduler: str):
        try:
            from dask.distributed import Client
        except ImportError as e:  # dask is optional: only clusters need it
            raise RuntimeError("a scheduler address needs dask.distributed: pip install 'ttbot[distributed]'") from e
        logger.info("Dask scheduler %s", scheduler)
        self._client = Client(scheduler)
        self._futures: List = []

    def __enter__(self) -> "DaskExecutor":
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is not None and self._futures:
            self._client.cancel(self._futures)
        self._client.close()

    def map(self, fn: Callable, jobs: Iterable, desc: Optional[str] = None,
            on_result: Optional[Callable] = None) -> List:
        from dask.distributed import as_completed as dask_completed

        jobs = list(jobs)
        done = on_result or (lambda r: None)
        self._futures = self._client.map(fn, jobs, pure=False)
        with progress.bar(len(jobs), desc, unit="job") as bar:
            for f in dask_completed(self._futures):
                done(f.result())  # raises the job's exception here, with its traceback
                bar.update()
        results = self._client.gather(self._futures)
        self._futures = []
        return results


def make_executor(workers: Optional[int] = None, scheduler: Optional[str] = None):
    """A Dask executor when `scheduler` is given, else a local process pool of `workers`."""
    return DaskExecutor(scheduler) if scheduler else LocalExecutor(workers)
