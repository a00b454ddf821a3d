"""``ttbot soak --realtime``: the control task on the realtime clock next to a bare timer loop,
both on this machine at the same time.

ttbot-rt plays rallies on the realtime clock (in-process wire, ``memq://``: nothing leaves it)
for `duration` seconds while ``ttbot-bare-loop`` (cpp/app/ttbot_bare_loop_main.cc) runs the
executive itself with one task that does nothing: the control task's rate (``executive.control_hz``),
the same absolute releases and wait (clock_nanosleep to ``executive.spin_us`` before the release,
then a busy wait: rt/clock.h), the same counting of period errors and missed deadlines
(rt/executive.cc, rt/period_stats.h), the same scheduling as ttbot-rt's loop (mlockall, and with
``--rt-priority N`` SCHED_FIFO N for both: ``executive.rt_priority`` for ttbot-rt; 0: normal
scheduling for both). Whatever the host does to a sleeping, waking thread shows in both; what the
control task shows beyond the bare loop is what the loop itself adds (its other tasks sharing the
thread, its execution time, anything it blocks on).

Each loop also reports when it missed (CLOCK_MONOTONIC, one clock for both processes), and the
misses are matched in time (:func:`coincidence`). On a virtual machine the host stalls one vCPU
at a time, and two unpinned loops sit on different ones. With ``--cpu C`` both are pinned to CPU C
and the bare loop runs one SCHED_FIFO priority above ttbot-rt's loop: a stall of that CPU falls on
both, nothing of ttbot-rt's can delay the bare loop, and the bare loop delays the control task by
at most its spin and empty tick (~0.3 ms, a seventh of a period: never a miss by itself). Then the
bare loop's misses are the host's on that CPU, and the control task's beyond them the loop's own
(or a stall of one to two periods, which makes a loop miss or not by where it falls in the period).

Which loop sits on the grid and which half a period into it matters: two bare loops swapped
their miss rates when their phases were swapped (docs/reliability.md). ``--swap-phase`` puts
ttbot-rt half-way and the bare loop on the grid, so that runs of both arrangements can be pooled.

``--control-thread`` sets ``executive.control_thread``: the control task runs on a thread of its
own, one priority above the rest of ttbot-rt's loop, and with ``--cpu C`` alone on CPU C beside the
bare loop (then one priority above it), while the loop's other tasks run on the other CPUs.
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
BARE_LOOP_ENV = "TTBOT_BARE_LOOP"  # overrides where ttbot-bare-loop is looked for


def bare_loop_binary(rt: Path) -> Path:
    """$TTBOT_BARE_LOOP, else ttbot-bare-loop beside ttbot-rt (both are built and installed together),
    else on PATH."""
    import shutil

    env = os.environ.get(BARE_LOOP_ENV)
    if env:
        if not Path(env).is_file():
            raise FileNotFoundError(f"${BARE_LOOP_ENV} = {env} does not exist")
        return Path(env)
    for p in (rt.parent / "ttbot-bare-loop", shutil.which("ttbot-bare-loop")):
        if p and Path(p).is_file():
            return Path(p)
    raise FileNotFoundError(f"ttbot-bare-loop not found beside {rt} nor on PATH (build its target, or set "
                            f"${BARE_LOOP_ENV})")


@dataclass
class RealtimeOptions:
    duration: float = 300.0  # [s] wall, both
    player: str = "A"
    rt_priority: int = 0  # SCHED_FIFO priority of both loops; 0: normal scheduling
    cpu: Optional[int] = None  # pin both loops to this CPU (the bare loop one priority above)
    control_thread: bool = False  # executive.control_thread: the control task on its own thread
    swap_phase: bool = False  # pinned: ttbot-rt's releases half a period into the grid, the bare loop's on it
    seed: int = 1
    config: Optional[Path] = None
    json: Optional[Path] = None


def coincidence(a: list, b: list, window_s: float) -> dict:
    """Misses of loop A against those of loop B in time: events [[t, n], ...] (CLOCK_MONOTONIC
    seconds, both processes' clock) of A's misses with a B miss within `window_s`, and without.
    A host stall that holds the whole machine makes both loops miss within a period of each other;
    a miss of one loop alone is its own, or a stall of the one CPU it ran on."""
    import bisect

    tb = [float(t) for t, _ in b]
    shared = alone = 0
    for t, n in a:
        i = bisect.bisect_left(tb, float(t) - window_s)
        if i < len(tb) and tb[i] <= float(t) + window_s:
            shared += int(n)
        else:
            alone += int(n)
    return {"with_the_other": shared, "alone": alone}


def rate_ratio(c: int, t_c: float, b: int, t_b: float) -> dict:
    """The ratio of two Poisson rates, c misses in t_c against b in t_b, with its 95 % interval:
    given the c + b misses, c is binomial with p = rho t_c / (rho t_c + t_b); Wilson's interval of
    p, mapped to rho."""
    from ttbot.anticipation.cross_validation import wilson95

    n = c + b
    if n == 0:
        return {"ratio": float("nan"), "ci95": [0.0, float("inf")]}

    def rho(p: float) -> float:
        return float("inf") if p >= 1.0 else (p / (1.0 - p)) * (t_b / t_c)

    lo, hi = wilson95(c, n)
    return {"ratio": rho(c / n), "ci95": [rho(lo), rho(hi)]}


def phases_us(opts: RealtimeOptions, control_hz: float) -> tuple:
    """(ttbot-rt's executive.phase_us, the bare loop's --phase-us): pinned, one on CLOCK_MONOTONIC's
    grid of control periods and the other half a period into it (ttbot-rt on the grid unless
    swap_phase); not pinned, -1 for both (each from its start)."""
    if opts.cpu is None:
        return -1.0, -1.0
    half = 0.5e6 / control_hz
    return (half, 0.0) if opts.swap_phase else (0.0, half)


def _highest_priority_thread(pid: int) -> int:
    """The thread of process `pid` with the highest SCHED_FIFO priority (pid itself if none is)."""
    best, best_prio = pid, -1
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            prio = os.sched_getparam(int(tid)).sched_priority
        except OSError:
            continue
        if prio > best_prio:
            best, best_prio = int(tid), prio
    return best


def _policy(pid: int) -> str:
    try:
        policy = os.sched_getscheduler(pid)
        prio = os.sched_getparam(pid).sched_priority
    except OSError:
        return "gone"
    return {os.SCHED_OTHER: "SCHED_OTHER", os.SCHED_FIFO: f"SCHED_FIFO {prio}",
            os.SCHED_RR: f"SCHED_RR {prio}"}.get(policy, f"policy {policy}")


def _wait_for_loop(proc: subprocess.Popen, err_path: Path, timeout_s: float) -> None:
    """Returns once ttbot-rt has printed its first status line (its loop runs)."""
    deadline = time.monotonic() + timeout_s
    while "[ttbot-rt] sim" not in err_path.read_text():
        if proc.poll() is not None:
            raise RuntimeError(f"ttbot-rt exited with {proc.returncode} before its loop: {err_path.read_text()[-2000:]}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"ttbot-rt's loop did not start within {timeout_s:g} s")
        time.sleep(0.05)


def side_by_side(opts: RealtimeOptions, rt: Optional[Path] = None, bare: Optional[Path] = None) -> dict:
    from ttbot import _core

    if not opts.duration > 0:
        raise ValueError(f"--duration must be > 0, got {opts.duration}")
    if not 0 <= opts.rt_priority <= 99:
        raise ValueError(f"--rt-priority must be in [0, 99], got {opts.rt_priority}")
    if opts.cpu is not None:
        if not 0 <= opts.cpu < (os.cpu_count() or 1):
            raise ValueError(f"--cpu must name one of this machine's CPUs (0..{(os.cpu_count() or 1) - 1}), got {opts.cpu}")
        top = 97 if opts.control_thread else 98
        if not 0 < opts.rt_priority <= top:
            raise ValueError(f"--cpu needs --rt-priority N in [1, {top}] (the bare loop runs at N + "
                             f"{99 - top}), got {opts.rt_priority}")

    rt = Path(rt or paths.ttbot_rt())
    bare = Path(bare or bare_loop_binary(rt))
    base = Path(opts.config) if opts.config else paths.default_config()
    with tempfile.TemporaryDirectory(prefix="ttbot-soak-rt-") as tmp:
        tmp = Path(tmp)
        cfg = tmp / "realtime.yaml"
        rt_phase, bare_phase = phases_us(opts, float(_core.load_config(str(base))["executive"]["control_hz"]))
        over = {"executive": {"clock": "realtime", "duration_s": opts.duration, "seed": opts.seed,
                              "rt_priority": opts.rt_priority, "cpu": -1 if opts.cpu is None else opts.cpu,
                              # Pinned together, the two loops keep half a control period apart
                              # (their busy waits never fall in each other's ticks): ttbot-rt's
                              # releases on CLOCK_MONOTONIC's grid, the bare loop's half-way.
                              "phase_us": rt_phase,
                              "control_thread": opts.control_thread},
                "world": {"opponent": {"enabled": True, "player": opts.player}}}
        cfg.write_text(_core.config_yaml(str(base), ov.dump(over)))
        config = _core.load_config(str(cfg))
        spin_us = float(config["executive"]["spin_us"])
        rt_cmd = [str(rt), "--config", str(cfg), "--lcm-url", "memq://", "--summary", str(tmp / "summary.json"),
                  "--status-interval", "1"]
        err_path = tmp / "ttbot-rt.stderr"
        with open(err_path, "w") as err:
            p_rt = subprocess.Popen(rt_cmd, stdout=subprocess.DEVNULL, stderr=err)
            try:
                # The bare loop starts with ttbot-rt's loop (its first status line, 1 s in) and ends
                # with it, so that both see the same minutes of the host.
                _wait_for_loop(p_rt, err_path, timeout_s=300.0)
                rt_policy = _policy(p_rt.pid)  # System::Run applied it on the loop's thread
                if opts.control_thread:  # the control thread: the one of ttbot-rt's on the highest priority
                    rt_policy += "; control thread " + _policy(_highest_priority_thread(p_rt.pid))
                bare_cmd = [str(bare), "--seconds", f"{max(opts.duration - 1.0, 1.0):g}",
                            "--rate-hz", f"{config['executive']['control_hz']:g}", "--spin-us", f"{spin_us:g}",
                            # pinned: above whatever of ttbot-rt's shares the CPU (the control
                            # thread runs one above the loop's priority)
                            "--rt-priority", str(opts.rt_priority + (0 if opts.cpu is None else
                                                                     2 if opts.control_thread else 1)),
                            "--json", str(tmp / "bare.json")]
                if opts.cpu is not None:
                    bare_cmd += ["--cpu", str(opts.cpu), "--phase-us", f"{bare_phase:g}"]
                if not config["executive"]["lock_memory"]:
                    bare_cmd.append("--no-lock-memory")
                t0 = time.monotonic()
                bare_run = subprocess.run(bare_cmd, capture_output=True, text=True, timeout=opts.duration + 300)
                wall = time.monotonic() - t0
                p_rt.wait(timeout=opts.duration + 300)
            finally:
                if p_rt.poll() is None:
                    p_rt.kill()
                    p_rt.wait()
        err_rt = err_path.read_text()
        if p_rt.returncode != 0:
            raise RuntimeError(f"ttbot-rt exited with {p_rt.returncode}: {err_rt[-2000:]}")
        if bare_run.returncode != 0:
            raise RuntimeError(f"ttbot-bare-loop exited with {bare_run.returncode}: {bare_run.stderr[-2000:]}")
        summary = json.loads((tmp / "summary.json").read_text())
        loop = json.loads((tmp / "bare.json").read_text())
    task = summary["tasks"][CONTROL_TASK]
    result = {
        "options": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(opts).items()},
        "wall_time_s": wall, "spin_us": spin_us,
        "scheduling": {"ttbot-rt": rt_policy, "bare loop": loop["scheduling"]},
        "mlockall": {"ttbot-rt": "mlockall not permitted" not in err_rt, "bare loop": loop["mlockall"]},
        "control": {"rate_hz": task["rate_hz"], "ticks": task["ticks"], "missed": task["missed"],
                    "period_error_mean_ms": task["period_error_mean_ms"],
                    "period_error_p99_ms": task["period_error_p99_ms"],
                    "period_error_max_ms": task["period_error_max_ms"],
                    "exec_time_mean_ms": task["exec_time_mean_ms"], "exec_time_max_ms": task["exec_time_max_ms"]},
        "bare_loop": loop,
        "other_tasks": {n: {"missed": t["missed"], "ticks": t["ticks"], "period_error_p99_ms": t["period_error_p99_ms"],
                            "exec_time_mean_ms": t["exec_time_mean_ms"], "exec_time_max_ms": t["exec_time_max_ms"]}
                        for n, t in summary["tasks"].items() if n != CONTROL_TASK},
        "strokes": summary.get("strokes", {}),
        "load_average": os.getloadavg(),
    }
    c, b = result["control"], result["bare_loop"]
    # In time: a miss of one loop within two control periods of a miss of the other is the host's
    # (both were held); the rest are each loop's alone.
    window = 2.0 / task["rate_hz"]
    ev_c, ev_b = task.get("missed_events_monotonic_s", []), loop.pop("missed_events_monotonic_s", [])
    result["in_time"] = {"window_s": window, "events_kept": {"control": len(ev_c), "bare_loop": len(ev_b)},
                         "control": coincidence(ev_c, ev_b, window), "bare_loop": coincidence(ev_b, ev_c, window),
                         "events": {"control": ev_c, "bare_loop": ev_b},
                         # what stood before each missed tick: its lateness, the part spent on the
                         # loop's other ticks after the release, the task that ran last (period_stats.h)
                         "causes": {"control": task.get("missed_events_cause", []),
                                    "bare_loop_lateness_ms": loop.pop("missed_events_lateness_ms", [])}}
    # Per minute of each loop's own run: the bare loop's is 1 s shorter.
    c["missed_per_min"] = c["missed"] / (summary["sim_time_s"] / 60.0)
    b["missed_per_min"] = b["missed"] / (b["seconds"] / 60.0)
    result["missed_per_min_beyond_host"] = c["missed_per_min"] - b["missed_per_min"]
    # The goal, none beyond the host's, holds when the rates' ratio is not above 1 at 95 %.
    result["missed_rate_ratio"] = rate_ratio(c["missed"], summary["sim_time_s"], b["missed"], b["seconds"])
    if opts.json:
        from ttbot.dataset.table import write_atomic

        write_atomic(Path(opts.json), (json.dumps(result, indent=2) + "\n").encode())
    return result


def format_result(r: dict) -> str:
    c, b = r["control"], r["bare_loop"]
    rows = [("control task (ttbot-rt)", c), ("bare loop (ttbot-bare-loop)", b)]
    lines = [f"realtime, side by side: {r['options']['duration']:g} s of ttbot-rt's loop (rallies vs "
             f"{r['options']['player']}), the bare loop over the same time from its second 1 on; "
             f"scheduling ttbot-rt {r['scheduling']['ttbot-rt']}, bare loop {r['scheduling']['bare loop']}; "
             f"{'' if r['options'].get('cpu') is None else 'both pinned to CPU ' + str(r['options']['cpu']) + ', releases half a period apart; '}"
             f"spin {r['spin_us']:g} us; load average {', '.join(f'{x:.2f}' for x in r['load_average'])}",
             f"  {'':<24} {'ticks':>8} {'missed':>7} {'mean [ms]':>10} {'p99 [ms]':>9} {'max [ms]':>9}"]
    for label, t in rows:
        lines.append(f"  {label:<24} {t['ticks']:>8} {t['missed']:>7} {t['period_error_mean_ms']:>10.3f} "
                     f"{t['period_error_p99_ms']:>9.3f} {t['period_error_max_ms']:>9.3f}")
    lines.append(f"  bare loop p50 {b['period_error_p50_ms']:.3f} ms, p999 {b['period_error_p999_ms']:.3f} ms; "
                 f"control exec mean {c['exec_time_mean_ms']:.3f} ms, max {c['exec_time_max_ms']:.3f} ms")
    # One verdict, the ratio's below: a difference of per-minute counts has no spread of its own.
    lines.append(f"  missed per minute: control {c['missed_per_min']:.2f}, bare loop {b['missed_per_min']:.2f}; "
                 f"difference {r['missed_per_min_beyond_host']:+.2f}")
    if "missed_rate_ratio" in r:
        q = r["missed_rate_ratio"]
        lo, hi = q["ci95"]
        lines.append(f"  rate ratio control / bare loop {q['ratio']:.2f} (95 % {lo:.2f}-{hi:.2f}): "
                     f"{'no excess beyond the host at 95 % (goal: none) -> met' if lo <= 1.0 else 'an excess beyond the host at 95 % (goal: none) -> NOT met'}")
    if "in_time" in r:
        it = r["in_time"]
        lines.append(f"  in time (within {it['window_s'] * 1e3:g} ms of the other loop's): control's misses "
                     f"{it['control']['with_the_other']} with the bare loop's, {it['control']['alone']} alone; the bare "
                     f"loop's {it['bare_loop']['with_the_other']} with control's, {it['bare_loop']['alone']} alone")
    others = ", ".join(f"{n} {t['missed']}/{t['ticks']}" for n, t in r["other_tasks"].items())
    lines.append(f"  other tasks missed: {others}")
    return "\n".join(lines)
