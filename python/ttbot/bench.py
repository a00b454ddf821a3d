"""``ttbot bench``: the benchmarks of the realtime core, then the whole loop against its goals.

Steps, in this order (all in-process LCM, ``memq://``):

1. ``ttbot-bench`` without its timer baseline: latency and throughput of every stage, and the GP
   target predictor's query (stage ``gp_query``, one core) against its goal (p99 <= 20 us) and the
   learned reaction policy's decision step (stage ``policy_step``) against its (p99 <= 10 us);
2. ``ttbot-rt --clock fast --duration FAST``, a few times: the realtime factor (goal: at least
   150x), judged on the median run, since one 60 s run lasts well under a second of wall time and
   on this kind of machine (a shared VM) its factor varies by ±20 % from run to run;
3. ``ttbot-bench --only timer_sleep,timer_sleep_spin``: the machine's own wake-up lateness for a
   500 Hz loop, without and with the executive's busy-wait margin, right before step 4;
4. ``ttbot-rt --clock realtime --duration REALTIME``: period error p99 / max and missed
   deadlines per task (goal for the 500 Hz control task: p99 < 0.3 ms, no missed deadline),
   printed next to step 3 so that the reader sees how much of the error is the machine's.

The goals are printed with the figures; they do not set the exit code (non-zero only when a
command fails): realtime figures are a property of the machine as much as of the code.
Everything measured goes into one JSON file.
"""

from __future__ import annotations

import json
import logging
import shlex
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional

import yaml

from ttbot import paths, run

logger = logging.getLogger(__name__)

REALTIME_FACTOR_GOAL = 150.0  # fast clock: simulated seconds per wall second
CONTROL_TASK = "control"  # the 500 Hz task the realtime goal is about
CONTROL_P99_GOAL_MS = 0.3
TIMER_BENCHES = ("timer_sleep", "timer_sleep_spin")
GP_QUERY = "gp_query"  # one GP target prediction: X and Z, mean and variance
GP_QUERY_P99_GOAL_US = 20.0
POLICY_STEP = "policy_step"  # one decision step of the learned reaction policy
POLICY_STEP_P99_GOAL_US = 10.0
#: Stages with a goal of their own: name -> (what it is, p99 goal [us]).
STAGE_GOALS = {GP_QUERY: ("GP target query", GP_QUERY_P99_GOAL_US),
               POLICY_STEP: ("learned policy step", POLICY_STEP_P99_GOAL_US)}


@dataclass
class BenchOptions:
    fast_seconds: float = 60.0  # simulated seconds of the fast run
    fast_repeats: int = 5  # fast runs; the median one is reported
    realtime_seconds: float = 30.0  # of the realtime run
    timer_seconds: float = 10.0  # per timer-baseline variant
    json: Optional[Path] = None  # None: out/bench-<time>.json
    skip_realtime: bool = False
    skip_gp: bool = False  # the GP fit and scikit-learn comparison (step 1b)
    config: Optional[Path] = None  # None: the package's default config


class BenchStepError(RuntimeError):
    """A command of the benchmark failed."""


def _call(cmd: List[str]) -> str:
    """Runs cmd with stdout captured (returned) and stderr to the terminal."""
    logger.info("$ %s", shlex.join(cmd))
    p = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.stdout.write(p.stdout)
        raise BenchStepError(f"{Path(cmd[0]).name} exited with code {p.returncode}")
    return p.stdout


def micro_names(bench: Path) -> List[str]:
    """The benchmarks of ``ttbot-bench --list`` except the timer baseline."""
    names = [line.split()[0] for line in _call([str(bench), "--list"]).splitlines() if line.strip()]
    return [n for n in names if n not in TIMER_BENCHES]


def run_ttbot_bench(bench: Path, args: List[str], json_path: Path) -> dict:
    out = _call([str(bench), *args, "--json", str(json_path)])
    print(out, end="", flush=True)
    return json.loads(json_path.read_text())


def run_ttbot_rt(config: Path, clock: str, duration: float, summary: Path,
                 first_line_only: bool = False) -> dict:
    """Runs ttbot-rt, echoes its summary table (or its first line), returns its summary JSON."""
    cmd = run.command(run.RunOptions(config=config, clock=clock, duration=duration,
                                     lcm_url=run.MEMQ_URL, summary=summary, status_interval=None))
    out = _call(cmd)
    print(out.splitlines()[0] if first_line_only and out else out.rstrip("\n"), flush=True)
    return json.loads(summary.read_text())


def _verdict(ok: bool) -> str:
    return "met" if ok else "NOT met"


def median_run(summaries: List[dict]) -> dict:
    """The run with the median realtime factor (the lower middle one for an even count)."""
    ranked = sorted(summaries, key=lambda s: s["realtime_factor"])
    return ranked[(len(ranked) - 1) // 2]


def format_fast(summaries: List[dict]) -> str:
    """Median realtime factor against its goal, and where the median run's wall time goes."""
    summary = median_run(summaries)
    factor = summary["realtime_factor"]
    wall = summary["wall_time_s"]
    factors = ", ".join(f"x{s['realtime_factor']:.1f}" for s in summaries)
    lines = [f"fast clock: x{factor:.1f} realtime, median of {len(summaries)} runs ({factors}); "
             f"goal >= x{REALTIME_FACTOR_GOAL:.0f}: {_verdict(factor >= REALTIME_FACTOR_GOAL)}",
             f"  median run: {'task':<15} {'exec mean [us]':>14} {'exec max [us]':>13} "
             f"{'wall share':>10}"]
    busy = 0.0
    for name, t in summary["tasks"].items():
        share = t["ticks"] * t["exec_time_mean_ms"] * 1e-3 / wall
        busy += share
        lines.append(f"  {'':<12}{name:<15} {t['exec_time_mean_ms'] * 1e3:>14.2f} "
                     f"{t['exec_time_max_ms'] * 1e3:>13.1f} {100 * share:>9.1f}%")
    lines.append(f"  {'':<12}{'(outside tasks)':<15} {'':>14} {'':>13} {100 * (1 - busy):>9.1f}%")
    return "\n".join(lines)


def stage_verdict(stages: dict, name: str) -> Optional[dict]:
    """A STAGE_GOALS stage's p50 / p99 against its goal (None when the stage did not run)."""
    b = next((b for b in stages.get("benchmarks", []) if b["name"] == name), None)
    if b is None:
        return None
    goal = STAGE_GOALS[name][1]
    return {"p50_us": b["p50"], "p99_us": b["p99"], "goal": f"p99 <= {goal:g} us", "met": bool(b["p99"] <= goal)}


def format_stage(name: str, v: dict) -> str:
    return (f"{STAGE_GOALS[name][0]} (one core): p50 {v['p50_us']:.2f} us, p99 {v['p99_us']:.2f} us; "
            f"goal {v['goal']}: {_verdict(v['met'])}")


def realtime_verdict(summary: dict) -> dict:
    task = summary["tasks"].get(CONTROL_TASK, {})
    p99 = task.get("period_error_p99_ms", float("nan"))
    missed = task.get("missed", -1)
    return {"task": CONTROL_TASK, "rate_hz": task.get("rate_hz"), "p99_ms": p99, "missed": missed,
            "goal": f"p99 < {CONTROL_P99_GOAL_MS} ms, missed = 0",
            "met": bool(p99 < CONTROL_P99_GOAL_MS and missed == 0),
            "missed_other_tasks": sum(t.get("missed", 0) for n, t in summary["tasks"].items()
                                      if n != CONTROL_TASK)}


def format_realtime(summary: dict, timer: Optional[dict]) -> str:
    v = realtime_verdict(summary)
    lines = ["realtime clock, period error per task:", run.format_summary(summary)]
    if timer:
        lines.append("the machine, right before (500 Hz wake-ups, ttbot-bench):")
        lines.append(f"  {'':<31} {'p99 [ms]':>9} {'p999 [ms]':>9} {'max [ms]':>9} "
                     f"{'> period':>8} {'n':>7}")
        for b in timer["benchmarks"]:
            label = f"{b['name']} (spin {b.get('spin_us', 0):.0f} us)"
            lines.append(f"  {label:<31} {b['p99'] * 1e-3:>9.3f} {b['p999'] * 1e-3:>9.3f} "
                         f"{b['max'] * 1e-3:>9.3f} {b['over_one_period']:>8} {b['n']:>7}")
    lines.append(f"goal: {v['task']} ({v['rate_hz']} Hz) {v['goal']}: p99 {v['p99_ms']:.3f} ms, "
                 f"missed {v['missed']} -> {_verdict(v['met'])}"
                 + (f"; other tasks missed {v['missed_other_tasks']}" if v["missed_other_tasks"] else ""))
    return "\n".join(lines)


def _spin_us(config: Path) -> float:
    """The busy-wait margin the realtime run will use, so the baseline measures the same wait."""
    return float(yaml.safe_load(config.read_text())["executive"]["spin_us"])


def run_bench(opts: BenchOptions) -> dict:
    bench = paths.ttbot_bench()
    paths.ttbot_rt()  # fail before the first step, not after it
    config = Path(opts.config) if opts.config else paths.default_config()
    result = {"config": str(config), "goals": {
        "realtime_factor_min": REALTIME_FACTOR_GOAL,
        "control_period_error_p99_ms_max": CONTROL_P99_GOAL_MS, "control_missed": 0,
        "gp_query_p99_us_max": GP_QUERY_P99_GOAL_US, "policy_step_p99_us_max": POLICY_STEP_P99_GOAL_US}}
    with tempfile.TemporaryDirectory(prefix="ttbot-bench-") as tmp:
        tmp = Path(tmp)
        print("== 1. stages of the realtime core (ttbot-bench)", flush=True)
        result["stages"] = run_ttbot_bench(bench, ["--only", ",".join(micro_names(bench))],
                                           tmp / "stages.json")
        for name in STAGE_GOALS:
            v = stage_verdict(result["stages"], name)
            if v is not None:
                result[name] = v
                print(format_stage(name, v), flush=True)
        if not opts.skip_gp:
            from ttbot.anticipation import bench as gp_bench

            print("\n== 1b. GP target predictor: fit, C++ query against scikit-learn's", flush=True)
            result["gp"] = gp_bench.run()
            print(gp_bench.format_result(result["gp"]), flush=True)

        print(f"\n== 2. whole loop, fast clock, {opts.fast_seconds:g} s simulated, "
              f"{opts.fast_repeats} runs", flush=True)
        fast = [run_ttbot_rt(config, "fast", opts.fast_seconds, tmp / f"fast{i}.json", True)
                for i in range(max(1, opts.fast_repeats))]
        factor = median_run(fast)["realtime_factor"]
        result["fast"] = {"runs": fast, "realtime_factors": [s["realtime_factor"] for s in fast],
                          "realtime_factor": factor, "met": factor >= REALTIME_FACTOR_GOAL}
        print(format_fast(fast), flush=True)

        if not opts.skip_realtime:
            print(f"\n== 3. timer baseline of this machine, {opts.timer_seconds:g} s per variant",
                  flush=True)
            timer = run_ttbot_bench(bench, ["--only", ",".join(TIMER_BENCHES), "--seconds",
                                            str(opts.timer_seconds), "--spin-us",
                                            str(_spin_us(config))], tmp / "timer.json")
            result["timer_baseline"] = timer
            print(f"\n== 4. whole loop, realtime clock, {opts.realtime_seconds:g} s", flush=True)
            rt = run_ttbot_rt(config, "realtime", opts.realtime_seconds, tmp / "realtime.json")
            result["realtime"] = {"summary": rt, **realtime_verdict(rt)}
            print(format_realtime(rt, timer), flush=True)
    return result


def run_cli(opts: BenchOptions) -> int:
    """``ttbot bench``: runs the steps, writes the JSON, returns the exit code."""
    out = Path(opts.json) if opts.json else Path("out") / f"bench-{time.strftime('%Y%m%d-%H%M%S')}.json"
    try:
        result = run_bench(opts)
    except BenchStepError as e:
        logger.error("ttbot bench: %s", e)
        return 1
    from ttbot import atomic_io

    atomic_io.write_json(out, result)
    logger.info("wrote %s", out)
    return 0
