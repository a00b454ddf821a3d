"""Recording jobs: simulator runs of the opponent against the robot, each written to an LCM log
and extracted (:mod:`ttbot.dataset.extract`), run in parallel with :mod:`ttbot.executor`.

One job is ``(set, player, seed, duration)`` -> one log -> one table. A part of a set (one
player's share, :class:`ttbot.dataset.sets.Part`) runs jobs k = 0, 1, ... in rounds until its
units are counted, then keeps the first ``count`` units in job order (:func:`take`). Rounds are
sized in multiples of the worker count so every core stays busy; the first round (at most two
jobs per worker) measures the yield per job, later ones are planned from it with 10 % to spare. The content never
depends on the round sizes: job k's units depend only on its seed, and extra units are cut.

A recorder does the simulating. :class:`SimRecorder` calls ``_core.run_system`` in-process;
tests pass their own (anything with ``config_text()`` and ``record(job)``) that writes
synthetic logs.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import numpy as np

from ttbot import logs
from ttbot import overrides as ov
from ttbot.dataset import extract, sets
from ttbot.dataset import table as tbl

logger = logging.getLogger(__name__)

#: The first round of a part runs at most this many jobs per worker; later rounds are sized
#: from the yield it measured.
PROBE_JOBS_PER_WORKER = 2
#: Rounds in a row without a single unit before a part gives up (a config that never plays).
MAX_EMPTY_ROUNDS = 3


class DatasetError(RuntimeError):
    """A set that cannot be built as asked (its count is out of reach, a bad input)."""


@dataclass(frozen=True)
class Job:
    set_name: str
    player: str
    seed: int
    duration_s: float
    k: int  # index of the job in its part
    log_path: str


@dataclass(frozen=True)
class SimRecorder:
    """Records a job with the simulator: the opponent plays rallies back to back against the
    robot's fixed middle preparation pose, on the fast clock."""

    config: str = ""  # config file; "" = the built-in defaults
    # A build is a sweep: the racket features come from the racket pose estimator on projected
    # blade pixels and the robot's ball state from the ball pipeline on projected detections (the
    # fast vision modes: the same estimators as on images, ~15x faster); racket_source "images"
    # records the racket through rendered images and the CRF trackers.
    ball_source: str = "projected"
    racket_source: str = "projected"

    def base_overrides(self) -> dict:
        """What every job shares (its merged config's hash goes into the manifest)."""
        return ov.merge(ov.merge({"executive": {"clock": "fast"}, "world": {"opponent": {"enabled": True}}},
                                 ov.fast_vision(self.ball_source, self.racket_source)), ov.in_process_wire())

    def overrides(self, job: Job) -> dict:
        return ov.merge(self.base_overrides(), {"executive": {"duration_s": job.duration_s, "seed": job.seed},
                                                "world": {"opponent": {"player": job.player}}})

    def config_text(self) -> str:
        """The merged configuration every job shares (its hash goes into the manifest); raises
        DatasetError when the simulator has no opponent, ``_core.ConfigError`` for a bad config."""
        from ttbot import _core

        try:
            return _core.config_yaml(self.config, ov.dump(self.base_overrides()))
        except _core.ConfigError as e:
            if "world.opponent" in str(e):
                raise DatasetError(f"the simulator of this build has no opponent to record ({e}); "
                                   f"rebuild ttbot._core with world.opponent") from e
            raise

    def record(self, job: Job) -> None:
        from ttbot import _core, atomic_io

        with atomic_io.replacing(job.log_path) as tmp:  # a killed recording leaves no log cut short
            _core.run_system(self.config, ov.dump(self.overrides(job)), str(tmp))


def _run_job(task) -> tuple:
    """Worker: record, extract, delete the log (unless kept). Returns ("ok", table) or
    ("corrupt", path, offset, reason): LogCorruptError does not survive pickling back."""
    recorder, job, keep_log = task
    recorder.record(job)
    try:
        table = extract.extract_log(job.log_path, job.seed)
    except logs.LogCorruptError as e:
        return ("corrupt", e.path, e.offset, e.reason)  # the log stays, for a look at it
    if not keep_log:
        os.remove(job.log_path)
    return ("ok", table)


def n_units(table: tbl.Table, unit: str) -> int:
    if unit == sets.STROKES:
        return tbl.n_rows(table, "stroke")
    return len(extract.usable_rallies(table))


def take(table: tbl.Table, unit: str, count: int) -> tbl.Table:
    """The first `count` units of `table` in row order.

    strokes: the first `count` strokes, and the finished rallies they belong to;
    rallies: the first `count` rallies whose first stroke is usable, and all their strokes.
    """
    if unit == sets.STROKES:
        strokes = np.arange(min(count, tbl.n_rows(table, "stroke")))
        keys = set(zip(table["stroke_seed"][strokes].tolist(), table["stroke_rally_id"][strokes].tolist()))
        rallies = [i for i, k in enumerate(zip(table["rally_seed"].tolist(), table["rally_rally_id"].tolist()))
                   if k in keys]
        return tbl.select(table, strokes, rallies)
    rallies = extract.usable_rallies(table)[:count]
    return tbl.select(table, extract.rally_strokes(table, rallies), rallies)


def record_part(recorder, spec: sets.SetSpec, part: sets.Part, build_seed: int, executor, workers: int,
                log_dir: Path, keep_logs: bool = False) -> tbl.Table:
    """Exactly ``part.count`` units of `part`, from as many jobs as it takes."""
    log_dir.mkdir(parents=True, exist_ok=True)
    tables: List[tbl.Table] = []
    have, empty_rounds = 0, 0
    while have < part.count:
        per_job = have / len(tables) if have else spec.units_per_job
        need = math.ceil((part.count - have) / max(per_job, 1e-9) * 1.1)  # 10 % to spare
        if not tables:  # the guess may be far off: measure on a round of two jobs per worker
            need = min(need, PROBE_JOBS_PER_WORKER * workers)
        n = max(workers, math.ceil(need / workers) * workers)
        first = len(tables)
        jobs = [Job(spec.name, part.player, sets.job_seed(build_seed, part, k), spec.job_duration_s, k,
                    str(log_dir / f"{spec.name}-{part.player}-{sets.job_seed(build_seed, part, k)}.lcmlog"))
                for k in range(first, first + n)]
        results = executor.map(_run_job, [(recorder, j, keep_logs) for j in jobs],
                               desc=f"{spec.name}/{part.player} jobs {first}-{first + n - 1}")
        for r in results:  # in job order: the first bad log is the one reported
            if r[0] == "corrupt":
                raise logs.LogCorruptError(r[1], r[2], r[3])
            tables.append(r[1])
        got = sum(n_units(t, spec.unit) for t in tables[first:])
        have += got
        empty_rounds = 0 if got else empty_rounds + 1
        logger.info("  %s/%s: %d/%d %s after %d jobs", spec.name, part.player, have, part.count, spec.unit, len(tables))
        if empty_rounds >= MAX_EMPTY_ROUNDS:
            raise DatasetError(
                f"{spec.name}/{part.player}: {have} of {part.count} {spec.unit} after {len(tables)} jobs of "
                f"{spec.job_duration_s} s; the last {MAX_EMPTY_ROUNDS} rounds gave none (does the opponent play?)")
    return take(tbl.concat(tables), spec.unit, part.count)


def default_workers(workers: Optional[int]) -> int:
    return workers or os.cpu_count() or 1
