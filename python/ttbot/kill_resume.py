"""The kill test of the long jobs (issue 13, part 4): nothing a job has written is lost or left
half written by a SIGKILL, and the job resumed ends with the results of an uninterrupted run.

For one job (:class:`Job`: a command that writes into a folder it is given):

1. the reference: the command run once, uninterrupted, into ``ROOT/<job>/reference``; it takes
   T seconds;
2. rounds in ``ROOT/<job>/round<k>``: the command started, its whole process group (pool
   workers, ttbot-rt) SIGKILLed after a seeded random delay drawn uniformly in (0, T), the folder
   checked (:func:`check_after_kill`), the same command started again (the resume), killed again,
   ... until a start runs to its end; then the folder is compared with the reference
   (:func:`compare_with_reference`). New rounds start from an empty folder until `kills` kills
   have landed. A delay longer than what a resume has left to do lets it finish: that attempt is
   no kill and ends the round.

After each kill: every file a manifest lists (``manifest.json``, ``*.manifest.json``) has its
size and SHA-256; every other file under a final name (not an atomic_io temporary file) is
byte-identical to the reference run's file of that name, so it is complete, not a partial write.
At the end of a round: the same files as the reference, each byte-identical; manifests are
compared without their ``code_version`` (the data sets' names the git commit, which moves while
others commit); no temporary file is left (the resume cleaned the killed runs' ones). A job's
`volatile` files (logs, wall-clock figures) are left out of both comparisons, and named as such.
A job's `rewritten` files are state it replaces (atomically) as it goes, each version a resumption
point: one a kill caught inside its replacement (dropped from its manifest, not yet listed again)
must pass the job's `complete` check instead of equalling the reference's final version.

    ttbot kill-test [--kills 20] [--jobs dataset gp-fit ...] [--root DIR] [--json PATH]
"""

from __future__ import annotations

import fnmatch
import json
import logging
import os
import random
import shutil
import signal
import subprocess
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, List, Optional, Sequence, Tuple

from ttbot import atomic_io, file_manifest

logger = logging.getLogger(__name__)


@dataclass
class Job:
    """A long job as the kill test runs it: `argv(folder)` is its command writing into `folder`
    (which exists, empty at a round's start); run with that folder as its working directory."""
    name: str
    argv: Callable[[Path], List[str]]
    volatile: Tuple[str, ...] = ()  # globs (relative paths) of files not compared: logs, timings
    timeout_s: float = 900.0
    rewritten: Tuple[str, ...] = ()  # globs of state files replaced as the job goes (module doc)
    complete: Optional[Callable[[Path], Optional[str]]] = None  # what is wrong with one, or None


@dataclass
class KillReport:
    job: str
    kills: int = 0
    rounds: int = 0  # rounds that ran to their end and were compared with the reference
    resumes: int = 0  # starts after a kill
    reference_s: float = 0.0
    delays_s: List[float] = field(default_factory=list)  # of the kills that landed
    problems: List[str] = field(default_factory=list)  # every check that failed, named
    compared_files: int = 0  # files compared with the reference at the end of the last round
    identical: bool = False  # every round's results equal to the reference's

    @property
    def ok(self) -> bool:
        return self.identical and not self.problems


def _files(folder: Path) -> List[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


def _is_temp(name: str) -> bool:
    return atomic_io.TEMP_SUFFIX in Path(name).name


def _is_manifest(name: str) -> bool:
    n = Path(name).name
    return n == file_manifest.DIR_NAME or n.endswith(file_manifest.FILE_SUFFIX)


def _volatile(job: Job, name: str) -> bool:
    return any(fnmatch.fnmatch(name, g) for g in job.volatile)


def _rewritten(job: Job, name: str) -> bool:
    return any(fnmatch.fnmatch(name, g) for g in job.rewritten)


def _without_code_version(obj):
    if isinstance(obj, dict):
        return {k: _without_code_version(v) for k, v in obj.items() if k != "code_version"}
    if isinstance(obj, list):
        return [_without_code_version(v) for v in obj]
    return obj


def _same_manifest(a: Path, b: Path) -> bool:
    try:
        return _without_code_version(json.loads(a.read_text())) == _without_code_version(json.loads(b.read_text()))
    except (json.JSONDecodeError, UnicodeDecodeError):
        return False


def check_after_kill(job: Job, folder: Path, reference: Path) -> List[str]:
    """What is wrong on disk right after a kill (module doc); empty when all is complete."""
    out: List[str] = []
    listed = set()
    for name in _files(folder):
        if _is_manifest(name) and not _is_temp(name):
            m = folder / name
            try:
                out += file_manifest.problems(m)
                listed |= {(m.parent / f).relative_to(folder).as_posix() for f in file_manifest.read(m)["files"]}
            except (ValueError, OSError) as e:
                out.append(f"{m}: {e}")
    for name in _files(folder):
        if _is_temp(name) or _is_manifest(name) or name in listed or _volatile(job, name):
            continue
        ref = reference / name
        if _rewritten(job, name):
            why = job.complete(folder / name) if job.complete else "no check of the job's state files"
            if why:
                out.append(f"{folder / name}: unlisted and not complete: {why} (a partial write?)")
        elif not ref.is_file():
            out.append(f"{folder / name}: not a file of the reference run")
        elif (folder / name).read_bytes() != ref.read_bytes():
            out.append(f"{folder / name}: differs from the reference run's (a partial write?)")
    return out


def compare_with_reference(job: Job, folder: Path, reference: Path) -> Tuple[List[str], int]:
    """(what differs from the reference at the end of a round, how many files were compared)."""
    out: List[str] = []
    mine = [n for n in _files(folder) if not _volatile(job, n)]
    theirs = [n for n in _files(reference) if not _volatile(job, n)]
    temps = [n for n in mine if _is_temp(n)]
    if temps:
        out.append(f"{folder}: temporary files left after the resumed run ended: {', '.join(temps)}")
    mine = [n for n in mine if not _is_temp(n)]
    if set(mine) != set(theirs):
        out.append(f"{folder}: files {sorted(set(mine) ^ set(theirs))} are in one run only (reference {reference})")
    for name in sorted(set(mine) & set(theirs)):
        a, b = folder / name, reference / name
        same = _same_manifest(a, b) if _is_manifest(name) else a.read_bytes() == b.read_bytes()
        if not same:
            out.append(f"{a}: differs from the uninterrupted run's {b}")
    return out, len(set(mine) & set(theirs))


def _group_gone(pgid: int, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.01)


class _Run:
    """One start of a job's command in its own process group (session)."""

    def __init__(self, job: Job, folder: Path, log: Path):
        self.job = job
        log.parent.mkdir(parents=True, exist_ok=True)
        self._log = open(log, "ab")
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
        self.proc = subprocess.Popen(job.argv(folder), cwd=folder, env=env, stdin=subprocess.DEVNULL,
                                     stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)

    def wait(self, timeout_s: float) -> Optional[int]:
        """The exit status, or None when still running after `timeout_s`."""
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def kill(self) -> None:
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)  # the whole group: pool workers, ttbot-rt
        except ProcessLookupError:
            pass
        self.proc.wait()
        _group_gone(self.proc.pid)

    def close(self) -> None:
        self._log.close()


def _run_to_end(job: Job, folder: Path, log: Path) -> float:
    t0 = time.monotonic()
    r = _Run(job, folder, log)
    try:
        rc = r.wait(job.timeout_s)
        if rc is None:
            r.kill()
            raise RuntimeError(f"{job.name}: no end after {job.timeout_s:.0f} s (log {log})")
        if rc != 0:
            raise RuntimeError(f"{job.name}: exited with {rc} (log {log})")
    finally:
        r.close()
    return time.monotonic() - t0


def kill_test(job: Job, root: Path, kills: int = 20, seed: int = 1) -> KillReport:
    """The module doc's procedure for one job; `kills` SIGKILLs at least."""
    root = Path(root).resolve() / job.name  # the jobs run in their own folders
    shutil.rmtree(root, ignore_errors=True)
    reference = root / "reference"
    reference.mkdir(parents=True)
    rep = KillReport(job.name)
    rep.reference_s = _run_to_end(job, reference, root / "logs" / "reference.txt")
    logger.info("%s: reference run %.1f s", job.name, rep.reference_s)
    if not any(_is_manifest(n) for n in _files(reference)):
        rep.problems.append(f"{reference}: the job wrote no manifest")
    rep.problems += [f"reference: {p}" for p in check_after_kill(job, reference, reference)]
    rng = random.Random(seed)
    identical = True
    while rep.kills < kills:
        folder = root / f"round{rep.rounds}"
        folder.mkdir()
        log = root / "logs" / f"round{rep.rounds}.txt"
        starts = 0
        while True:
            # Once the kills are done, the last resume runs to its end.
            delay = rng.uniform(0.0, rep.reference_s) if rep.kills < kills else job.timeout_s
            r = _Run(job, folder, log)
            starts += 1
            try:
                rc = r.wait(delay)
                if rc is None and rep.kills < kills:
                    r.kill()
                    rep.kills += 1
                    rep.delays_s.append(round(delay, 3))
                    rep.problems += [f"after kill {rep.kills} ({delay:.2f} s): {p}"
                                     for p in check_after_kill(job, folder, reference)]
                    continue
                if rc != 0:
                    if rc is None:
                        r.kill()
                    rep.problems.append(f"round {rep.rounds}: start {starts} "
                                        + (f"exited with {rc}" if rc is not None else "did not end") + f" (log {log})")
                    identical = False
                    break
                # Ran to its end: a kill the delay did not reach; finish the round.
                problems, rep.compared_files = compare_with_reference(job, folder, reference)
                rep.problems += [f"round {rep.rounds}: {p}" for p in problems]
                identical &= not problems
                break
            finally:
                r.close()
        rep.resumes += starts - 1
        rep.rounds += 1
        shutil.rmtree(folder)  # its results were compared; the next round starts empty
    rep.identical = identical
    return rep


def format_reports(reports: Sequence[KillReport]) -> str:
    lines = [f"{'job':<14} {'kills':>5} {'rounds':>6} {'resumes':>7} {'ref s':>6} {'files':>5}  result"]
    for r in reports:
        lines.append(f"{r.job:<14} {r.kills:>5} {r.rounds:>6} {r.resumes:>7} {r.reference_s:>6.1f} {r.compared_files:>5}  "
                     + ("every check passed, results identical to the uninterrupted run" if r.ok
                        else f"{len(r.problems)} problems: " + "; ".join(r.problems[:3])))
    return "\n".join(lines)


def to_json(reports: Sequence[KillReport]) -> dict:
    return {"jobs": [asdict(r) | {"ok": r.ok} for r in reports]}
