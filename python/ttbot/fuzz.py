"""``ttbot fuzz [--runs N] [--seconds S] [--jobs N] [--json PATH] [--build DIR] [--target NAME]``:
the nightly run of the libFuzzer targets (tests/fuzz/: every LCM message the robot decodes, the
model payloads, the config file, a camera calibration).

It configures (once) and builds the fuzz build — clang, ASan + UBSan, ``TTBOT_FUZZ=ON`` — then
runs every target from its seed corpus and the corpus earlier runs left (kept in the build folder,
so coverage accumulates night after night) for ``--runs`` executions each, ``--jobs`` targets at a
time. It reports per target the executions (libFuzzer's ``stat::number_of_executed_units``), the
time and executions per second, the crash artifacts written and the sanitizer reports printed, and
exits 1 if any target crashed, printed a sanitizer report, stopped short of ``--runs`` without a
``--seconds`` limit, or failed to run.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Sequence

from ttbot import atomic_io

_REPO_ROOT = Path(__file__).resolve().parents[2]  # python/ttbot/fuzz.py -> repository
DEFAULT_BUILD = _REPO_ROOT / "build" / "fuzz"  # the Makefile's fuzz-test build

#: The targets, as tests/fuzz/CMakeLists.txt lists them (fuzz_<name>).
TARGETS = ("control_command", "model_listener", "gp_model", "policy_model", "racket_tracker_model",
           "striking_model", "system_config", "calibration")

# What a sanitizer or libFuzzer prints when it finds something (one line per report).
_REPORT = re.compile(r"ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)"
                     r"|runtime error: ")
_UNITS = re.compile(r"^stat::number_of_executed_units:\s*(\d+)", re.M)
_DONE = re.compile(r"^Done (\d+) runs in (\d+) second", re.M)
_RSS = re.compile(r"^stat::peak_rss_mb:\s*(\d+)", re.M)
_ARTIFACT = re.compile(r"^(crash|leak|timeout|oom|slow-unit)-")


@dataclass
class TargetResult:
    target: str
    executions: int = 0
    seconds: float = 0.0
    exec_per_s: float = 0.0
    peak_rss_mb: int = 0
    returncode: int = 0
    artifacts: List[str] = field(default_factory=list)
    sanitizer_reports: List[str] = field(default_factory=list)
    log: str = ""

    def failed(self, runs: int, seconds: Optional[float]) -> bool:
        short = seconds is None and self.executions < runs
        return bool(self.returncode or self.artifacts or self.sanitizer_reports or short)


def configure_and_build(build: Path, jobs: int) -> None:
    """Configures `build` with clang and TTBOT_FUZZ=ON if it is not a build folder yet, then
    builds the fuzz targets and their seeds (incremental)."""
    if not (build / "CMakeCache.txt").is_file():
        for tool in ("clang++", "clang", "cmake", "ninja"):
            if shutil.which(tool) is None:
                raise FileNotFoundError(f"{tool} not found (Debian: apt-get install clang libclang-rt-14-dev "
                                        "cmake ninja-build)")
        subprocess.run(["cmake", "-S", str(_REPO_ROOT), "-B", str(build), "-G", "Ninja", "-DTTBOT_FUZZ=ON",
                        "-DCMAKE_CXX_COMPILER=clang++", "-DCMAKE_C_COMPILER=clang", "-DTTBOT_BUILD_PYTHON=OFF",
                        "-DCMAKE_BUILD_TYPE=RelWithDebInfo"], check=True)
    subprocess.run(["cmake", "--build", str(build), "--target", "ttbot_fuzz", "-j", str(jobs)], check=True)


def parse_output(target: str, text: str) -> TargetResult:
    """libFuzzer's output of one run: its final stats (-print_final_stats=1) and any reports."""
    r = TargetResult(target=target)
    units = _UNITS.findall(text)
    done = _DONE.findall(text)
    if units:
        r.executions = int(units[-1])
    elif done:
        r.executions = int(done[-1][0])
    if done:
        r.seconds = float(done[-1][1])
    rss = _RSS.findall(text)
    if rss:
        r.peak_rss_mb = int(rss[-1])
    r.sanitizer_reports = [line.strip() for line in text.splitlines() if _REPORT.search(line)]
    return r


def run_target(build: Path, target: str, runs: int, seconds: Optional[float]) -> TargetResult:
    """One target for `runs` executions (or until `seconds`), from the seeds and the kept corpus."""
    fuzz_dir = build / "tests" / "fuzz"
    binary = fuzz_dir / f"fuzz_{target}"
    corpus = fuzz_dir / "nightly" / target / "corpus"
    artifacts = fuzz_dir / "nightly" / target / "artifacts"
    corpus.mkdir(parents=True, exist_ok=True)
    shutil.rmtree(artifacts, ignore_errors=True)
    artifacts.mkdir(parents=True)
    cmd = [str(binary), f"-runs={runs}", "-timeout=25", "-print_final_stats=1", f"-artifact_prefix={artifacts}/"]
    if seconds is not None:
        cmd.append(f"-max_total_time={max(1, int(seconds))}")
    flags = fuzz_dir / "corpus" / f"{target}.flags"  # the target's own (fuzz_make_seeds writes them)
    if flags.is_file():
        cmd += flags.read_text().split()
    cmd += [str(corpus), str(fuzz_dir / "corpus" / target)]  # new inputs go to the first
    env = dict(os.environ, UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")
    start = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace", env=env)
    wall = time.monotonic() - start
    r = parse_output(target, p.stdout)
    r.returncode = p.returncode
    r.seconds = r.seconds or wall
    r.seconds = max(r.seconds, wall)  # libFuzzer's figure is whole seconds
    r.exec_per_s = r.executions / r.seconds if r.seconds > 0 else 0.0
    r.artifacts = sorted(str(a) for a in artifacts.iterdir() if _ARTIFACT.match(a.name))
    log = fuzz_dir / "nightly" / target / "fuzz.log"
    atomic_io.write_text(log, p.stdout)
    r.log = str(log)
    return r


def run_all(build: Path, targets: Sequence[str], runs: int, seconds: Optional[float], jobs: int) -> List[TargetResult]:
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        return list(pool.map(lambda t: run_target(build, t, runs, seconds), targets))


def format_results(results: Sequence[TargetResult], runs: int, seconds: Optional[float]) -> str:
    lines = [f"{'target':<22}{'executions':>12}{'seconds':>9}{'exec/s':>9}{'crashes':>9}{'reports':>9}  status"]
    for r in results:
        status = "FAIL" if r.failed(runs, seconds) else "ok"
        if r.failed(runs, seconds) and not (r.artifacts or r.sanitizer_reports or r.returncode):
            status = "FAIL (short of --runs)"
        lines.append(f"{r.target:<22}{r.executions:>12,}{r.seconds:>9.0f}{r.exec_per_s:>9,.0f}"
                     f"{len(r.artifacts):>9}{len(r.sanitizer_reports):>9}  {status}")
        for a in r.artifacts:
            lines.append(f"    artifact: {a}")
        for s in r.sanitizer_reports[:5]:
            lines.append(f"    report: {s}")
        if r.failed(runs, seconds):
            lines.append(f"    log: {r.log}")
    return "\n".join(lines)


def to_json(results: Sequence[TargetResult], runs: int, seconds: Optional[float]) -> Dict:
    return {"runs": runs, "seconds": seconds,
            "failed": any(r.failed(runs, seconds) for r in results),
            "targets": [asdict(r) for r in results]}


def _cmd_fuzz(args) -> int:
    build = Path(args.build)
    configure_and_build(build, args.jobs)
    targets = args.target or list(TARGETS)
    results = run_all(build, targets, args.runs, args.seconds, args.jobs)
    print(format_results(results, args.runs, args.seconds))
    if args.json:
        atomic_io.write_json(args.json, to_json(results, args.runs, args.seconds))
    return 1 if any(r.failed(args.runs, args.seconds) for r in results) else 0


def add_parser(sub) -> None:
    p = sub.add_parser("fuzz", help="the libFuzzer targets (clang, ASan + UBSan) for a nightly number of executions")
    p.add_argument("--runs", type=int, default=1_000_000, help="executions per target (default 10^6)")
    p.add_argument("--seconds", type=float, metavar="S",
                   help="also stop each target after S seconds (then fewer executions are not a failure)")
    p.add_argument("--jobs", type=int, default=max(1, min(2, os.cpu_count() or 1)),
                   help="targets run at a time, and build jobs (default: 2, at most the CPUs)")
    p.add_argument("--json", type=Path, metavar="PATH", help="also write the results as JSON")
    p.add_argument("--build", type=Path, default=DEFAULT_BUILD,
                   help=f"the fuzz build folder (default {DEFAULT_BUILD.relative_to(_REPO_ROOT)}; made if missing)")
    p.add_argument("--target", action="append", choices=TARGETS, metavar="NAME",
                   help="only this target (repeatable): " + ", ".join(TARGETS))
    p.set_defaults(func=_cmd_fuzz)

