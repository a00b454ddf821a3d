"""``ttbot soak --realtime``: the control task on the realtime clock next to a bare timer loop,
both on this machine at the same time.

ttbot-rt plays rallies on the realtime clock (in-process wire, ``memq://``: nothing leaves it)
for `duration` seconds while ``ttbot-bench --only timer_sleep_spin`` runs a loop that does no
work: the same 500 Hz release on absolute deadlines with the executive's own wait
(rt::ExecutiveClock: clock_nanosleep to ``spin_us`` before the release, then a busy wait, with
the config's ``executive.spin_us``), under the same scheduling policy and priority as ttbot-rt's
loop thread (``--rt-priority N``: SCHED_FIFO N for both, ``executive.rt_priority`` for ttbot-rt and
``chrt --fifo N`` for the loop; 0: normal scheduling for both). Whatever the host does to a
sleeping, waking thread shows in both; what the control task shows beyond the bare loop is what
the loop itself adds (its other tasks, its execution time, its own allocations or locks).

Missed deadlines: the executive counts a tick that ends after the next release (and the releases
it skips after an overrun, rt/executive.cc); the bare loop does no work, so its count is the
wake-ups later than one period (``over_one_period``). Period error = start lateness against the
absolute release, both.
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from ttbot import paths
from ttbot import overrides as ov

CONTROL_TASK = "control"
BARE_LOOP = "timer_sleep_spin"


@dataclass
class RealtimeOptions:
    duration: float = 300.0  # [s] wall, both
    player: str = "A"
    rt_priority: int = 0  # SCHED_FIFO priority of both loops; 0: normal scheduling
    seed: int = 1
    config: Optional[Path] = None
    json: Optional[Path] = None


def _policy(pid: int) -> str:
    try:
        policy = os.sched_getscheduler(pid)
        prio = os.sched_getparam(pid).sched_priority
    except OSError:
        return "gone"
    return {os.SCHED_OTHER: "SCHED_OTHER", os.SCHED_FIFO: f"SCHED_FIFO {prio}",
            os.SCHED_RR: f"SCHED_RR {prio}"}.get(policy, f"policy {policy}")


def side_by_side(opts: RealtimeOptions, rt: Optional[Path] = None, bench: Optional[Path] = None) -> dict:
    from ttbot import _core

    if not opts.duration > 0:
        raise ValueError(f"--duration must be > 0, got {opts.duration}")
    if not 0 <= opts.rt_priority <= 99:
        raise ValueError(f"--rt-priority must be in [0, 99], got {opts.rt_priority}")
    rt = Path(rt or paths.ttbot_rt())
    bench = Path(bench or paths.ttbot_bench())
    base = Path(opts.config) if opts.config else paths.default_config()
    with tempfile.TemporaryDirectory(prefix="ttbot-soak-rt-") as tmp:
        tmp = Path(tmp)
        cfg = tmp / "realtime.yaml"
        over = {"executive": {"clock": "realtime", "duration_s": opts.duration, "seed": opts.seed,
                              "rt_priority": opts.rt_priority},
                "world": {"opponent": {"enabled": True, "player": opts.player}}}
        cfg.write_text(_core.config_yaml(str(base), ov.dump(over)))
        config = _core.load_config(str(cfg))
        spin_us = float(config["executive"]["spin_us"])
        chrt = ["chrt", "--fifo", str(opts.rt_priority)] if opts.rt_priority > 0 else []
        rt_cmd = [str(rt), "--config", str(cfg), "--lcm-url", "memq://", "--summary", str(tmp / "summary.json"),
                  "--status-interval", "0"]
        bench_cmd = chrt + [str(bench), "--only", BARE_LOOP, "--seconds", f"{opts.duration:g}",
                            "--spin-us", f"{spin_us:g}", "--json", str(tmp / "bench.json")]
        t0 = time.monotonic()
        p_rt = subprocess.Popen(rt_cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        p_bench = subprocess.Popen(bench_cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(min(2.0, opts.duration / 2))
        policies = {"ttbot-rt": _policy(p_rt.pid), "bare loop": _policy(p_bench.pid)}
        out_rt, err_rt = p_rt.communicate(timeout=opts.duration + 300)
        out_b, err_b = p_bench.communicate(timeout=opts.duration + 300)
        wall = time.monotonic() - t0
        if p_rt.returncode != 0:
            raise RuntimeError(f"ttbot-rt exited with {p_rt.returncode}: {err_rt[-2000:]}")
        if p_bench.returncode != 0:
            raise RuntimeError(f"ttbot-bench exited with {p_bench.returncode}: {err_b[-2000:]}")
        summary = json.loads((tmp / "summary.json").read_text())
        loop = json.loads((tmp / "bench.json").read_text())["benchmarks"][0]
    task = summary["tasks"][CONTROL_TASK]
    result = {
        "options": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(opts).items()},
        "wall_time_s": wall, "spin_us": spin_us, "scheduling": policies,
        "mlockall": "mlockall not permitted" not in err_rt,
        "control": {"rate_hz": task["rate_hz"], "ticks": task["ticks"], "missed": task["missed"],
                    "period_error_mean_ms": task["period_error_mean_ms"],
                    "period_error_p99_ms": task["period_error_p99_ms"],
                    "period_error_max_ms": task["period_error_max_ms"],
                    "exec_time_mean_ms": task["exec_time_mean_ms"], "exec_time_max_ms": task["exec_time_max_ms"]},
        "bare_loop": {"rate_hz": 1e6 / loop["period_us"], "ticks": loop["n"], "missed": loop["over_one_period"],
                      "period_error_mean_ms": loop["mean"] * 1e-3, "period_error_p50_ms": loop["p50"] * 1e-3,
                      "period_error_p99_ms": loop["p99"] * 1e-3, "period_error_p999_ms": loop["p999"] * 1e-3,
                      "period_error_max_ms": loop["max"] * 1e-3},
        "other_tasks": {n: {"missed": t["missed"], "ticks": t["ticks"], "period_error_p99_ms": t["period_error_p99_ms"]}
                        for n, t in summary["tasks"].items() if n != CONTROL_TASK},
        "strokes": summary.get("strokes", {}),
        "load_average": os.getloadavg(),
    }
    c, b = result["control"], result["bare_loop"]
    result["missed_beyond_host"] = c["missed"] - b["missed"]
    if opts.json:
        from ttbot.dataset.table import write_atomic

        write_atomic(Path(opts.json), (json.dumps(result, indent=2) + "\n").encode())
    return result


def format_result(r: dict) -> str:
    c, b = r["control"], r["bare_loop"]
    rows = [("control task (ttbot-rt)", c), ("bare timer loop", b)]
    lines = [f"realtime, side by side: {r['options']['duration']:g} s each, at the same time; "
             f"scheduling ttbot-rt {r['scheduling']['ttbot-rt']}, bare loop {r['scheduling']['bare loop']}; "
             f"spin {r['spin_us']:g} us; load average {', '.join(f'{x:.2f}' for x in r['load_average'])}",
             f"  {'':<24} {'ticks':>8} {'missed':>7} {'mean [ms]':>10} {'p99 [ms]':>9} {'max [ms]':>9}"]
    for label, t in rows:
        lines.append(f"  {label:<24} {t['ticks']:>8} {t['missed']:>7} {t['period_error_mean_ms']:>10.3f} "
                     f"{t['period_error_p99_ms']:>9.3f} {t['period_error_max_ms']:>9.3f}")
    lines.append(f"  bare loop p50 {b['period_error_p50_ms']:.4f} ms, p999 {b['period_error_p999_ms']:.3f} ms; "
                 f"control exec mean {c['exec_time_mean_ms']:.3f} ms, max {c['exec_time_max_ms']:.3f} ms")
    lines.append(f"  missed beyond the host's: {r['missed_beyond_host']:+d} "
                 f"(goal: none, i.e. <= 0) -> {'met' if r['missed_beyond_host'] <= 0 else 'NOT met'}")
    others = ", ".join(f"{n} {t['missed']}/{t['ticks']}" for n, t in r["other_tasks"].items())
    lines.append(f"  other tasks missed: {others}")
    return "\n".join(lines)
