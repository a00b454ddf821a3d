"""``ttbot soak``: ttbot-rt playing rallies on the fast clock for a long time, watched from outside.

In a private network namespace (UDP multicast never leaves it), this process subscribes to every
channel ttbot-rt publishes, then starts ttbot-rt (fast clock, the opponent on, until stopped),
and for `duration` seconds of wall time:

- every `sample_every` s reads ttbot-rt's resident memory (:mod:`ttbot.soak.memory`);
- every `swap_every` s pushes the next model kind in turn, alternating each kind between its
  two variants (:mod:`ttbot.soak.swap_models`), and waits for nothing: answers are matched later;
- decodes every message and counts what :mod:`ttbot.soak.monitor` counts (NaN/Inf, drops,
  sequence gaps, missed deadlines, swaps, rallies).

Then SIGINT ends ttbot-rt (it writes its summary), and the figures are put together: memory
trend after the warm-up, messages received against those ttbot-rt says it published, NaN,
publisher drops, missed deadlines per task, swaps accepted against pushed, rallies and returns.
The duration is wall time; the simulated time it covered is reported next to it.
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import logging
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Optional

from ttbot import auth, models, netns, paths
from ttbot import overrides as ov
from ttbot.soak import memory, swap_models, udp_drops
from ttbot.soak.monitor import SoakMonitor, output_channels

logger = logging.getLogger(__name__)

#: Socket receive buffer of every socket of the soak, ttbot-rt's too (capped by
#: net.core.rmem_max): with udpm each socket joined to the group takes every channel, ~10^4
#: datagrams a second on the fast clock, and the kernel's default (~200 KB) holds ~20 ms of them.
#: ttbot-rt's listening sockets (TT_CONTROL, the models) dropped datagrams with the default on a
#: loaded machine; a model push among them would be lost.
LCM_URL = netns.with_receive_buffer(netns.UDPM_URL)
#: Messages liblcm may hold per subscription before this process takes them (its default is 30).
SUBSCRIPTION_QUEUE = 100_000
#: Wall time an answer to a push may take before it counts as unanswered [s].
ANSWER_TIMEOUT_S = 10.0


@dataclass
class SoakOptions:
    duration: float = 3600.0  # [s] wall time
    player: str = "A"  # the simulated opponent's profile
    swap_every: float = 10.0  # [s] wall time between model pushes (one kind per push, in turn)
    sample_every: float = 2.0  # [s] wall time between RSS samples
    warmup: Optional[float] = None  # [s] wall time left out of the trend; None: 10 % of duration, >= 30 s
    seed: int = 1
    config: Optional[Path] = None  # None: the package's default config
    fast_vision: bool = False  # the fast vision modes instead of rendered images
    progress_every: float = 60.0  # [s] between progress lines on stderr
    json: Optional[Path] = None
    plot: Optional[Path] = None

    def warmup_s(self) -> float:
        return self.warmup if self.warmup is not None else max(0.1 * self.duration, 30.0)


def check(opts: SoakOptions) -> None:
    for name in ("duration", "swap_every", "sample_every", "progress_every"):
        if not getattr(opts, name) > 0:
            raise ValueError(f"--{name.replace('_', '-')} must be > 0, got {getattr(opts, name)}")
    if opts.warmup is not None and not 0 <= opts.warmup < opts.duration:
        raise ValueError(f"--warmup must be in [0, --duration), got {opts.warmup}")


def config_overrides(opts: SoakOptions) -> dict:
    out = {"executive": {"clock": "fast", "duration_s": 0.0, "seed": opts.seed},
           "world": {"opponent": {"enabled": True, "player": opts.player}}}
    return ov.merge(out, ov.fast_vision()) if opts.fast_vision else out


@contextlib.contextmanager
def _inside(name: str):
    """This thread (and the threads and children it starts) in namespace `name` for the block,
    then back in its own: ``netns.delete`` ends every process left in a namespace, and this one
    must not be among them."""
    home = os.open("/proc/thread-self/ns/net", os.O_RDONLY)
    try:
        netns.enter(name)
        yield
    finally:
        if ctypes.CDLL(None, use_errno=True).setns(home, 0x40000000) != 0:  # CLONE_NEWNET
            raise OSError(ctypes.get_errno(), "setns back into the soak's own network namespace")
        os.close(home)


#: SCHED_FIFO priority of the soak's thread: it blocks on its socket between datagrams, so it takes
#: only what decoding every message costs; at normal priority on a loaded machine a wake-up late by
#: ~0.5 s (what the socket buffer holds at the fast clock's rate) loses datagrams.
FIFO_PRIORITY = 10


def _boost(thread_id: int) -> str:
    """SCHED_FIFO for this thread when permitted, else nice -10, else nothing; says which.
    Called once ttbot-rt has started, so that it does not inherit the policy."""
    try:
        os.sched_setscheduler(thread_id, os.SCHED_FIFO, os.sched_param(FIFO_PRIORITY))
        return f"SCHED_FIFO {FIFO_PRIORITY}"
    except OSError:
        pass
    try:
        os.setpriority(os.PRIO_PROCESS, thread_id, -10)
        return "nice -10"
    except OSError:
        return "normal"


class _Listener:
    """LCM on the soak's one thread: each message decoded and counted in its callback. One thread,
    not a receiver beside a decoder: with two, the receiver needs the GIL back after every
    datagram and waits up to the interpreter's switch interval (5 ms) each time the decoder holds
    it, a convoy that let the socket overflow on a loaded machine (19335 datagrams in 5 minutes)."""

    def __init__(self, lc, types: dict, monitor: SoakMonitor):
        self._lc, self._types, self._monitor = lc, types, monitor
        for c in types:
            sub = lc.subscribe(c, self._on_message)
            # liblcm queues at most 30 messages per subscription between reads and drops the rest
            # silently: 15 ms of the four cameras' detections on the fast clock.
            sub.set_queue_capacity(SUBSCRIPTION_QUEUE)

    def _on_message(self, channel: str, data: bytes) -> None:
        try:
            m = self._types[channel].decode(data)
        except Exception:
            self._monitor.on_undecodable(channel)
            return
        self._monitor.on_message(channel, m)

    def handle_for(self, seconds: float) -> int:
        """Handles messages for `seconds`; returns how many."""
        end = time.monotonic() + seconds
        n = 0
        while True:
            left = end - time.monotonic()
            if left <= 0:
                return n
            n += 1 if self._lc.handle_timeout(max(1, int(left * 1000))) > 0 else 0


class _Pusher:
    """Pushes one model per call, kinds in turn, each alternating between its two variants, with
    versions strictly increasing (wall-clock microseconds, as ttbot.models stamps them)."""

    def __init__(self, lc):
        self._lc = lc
        self._variants = swap_models.variants()
        self._n = 0
        self.pushed = []  # (kind name, kind value, version, wall time)

    def push_next(self) -> None:
        kinds = swap_models.KINDS
        name = kinds[self._n % len(kinds)]
        variant = (self._n // len(kinds)) % 2
        version = max(models.new_version(), self.pushed[-1][2] + 1 if self.pushed else 0)
        m = models.message(name, self._variants[name][variant], version=version)
        auth.publish(self._lc, models.kind(name).channel, m.encode())  # signed: ttbot-rt refuses unsigned models
        self.pushed.append((name, models.kind(name).kind, version, time.monotonic()))
        self._n += 1


def _kernel_drops(rt_pid: Optional[int], last: dict) -> dict:
    """The kernel's drop counts of the soak's subscriber socket and of ttbot-rt's sockets (its
    command and model listeners), the last known value kept once a process has gone."""
    out = dict(last)
    mine = udp_drops.drops(os.getpid())
    if mine is not None:
        out["soak_subscriber"] = sum(mine.values())
    theirs = udp_drops.drops(rt_pid) if rt_pid is not None else None
    if theirs is not None:
        out["ttbot_rt_sockets"] = sum(theirs.values())
    return out


def _swap_figures(pushed, statuses, now: float) -> dict:
    answers = {(s.kind, s.version): s for s in statuses}
    per_kind = {k: {"pushed": 0, "accepted": 0, "refused": 0, "unanswered": 0} for k in swap_models.KINDS}
    reasons = []
    for name, kind_value, version, t in pushed:
        row = per_kind[name]
        row["pushed"] += 1
        s = answers.get((kind_value, version))
        if s is None:
            row["unanswered"] += 1 if now - t > ANSWER_TIMEOUT_S else 0
        elif s.accepted:
            row["accepted"] += 1
        else:
            row["refused"] += 1
            if len(reasons) < 10:
                reasons.append(f"{name} v{version}: {s.reason}")
    total = {k: sum(r[k] for r in per_kind.values()) for k in ("pushed", "accepted", "refused", "unanswered")}
    return {**total, "per_kind": per_kind, "refusal_reasons": reasons,
            "foreign_answers": sum(1 for s in statuses if (s.kind, s.version) not in
                                   {(kv, v) for _, kv, v, _ in pushed})}


def _progress(t: float, sim: float, rss: float, mon: SoakMonitor, pusher: _Pusher, kernel_drops: dict) -> str:
    dropped = mon.publisher_dropped()
    missed = sum(r["missed"] for r in mon.tasks().values())
    accepted = sum(1 for s in mon.statuses if s.accepted)
    return (f"[soak] wall {t:7.0f} s  sim {sim:8.1f} s  RSS {rss:7.1f} MB  msgs {mon.received_total}  "
            f"NaN {mon.nonfinite_total}  dropped {dropped}  gaps {mon.gaps_total}  missed {missed}  "
            f"swaps {accepted}/{len(pusher.pushed)}  rallies {mon.rallies}  returns {mon.returned}/{mon.strokes}  "
            f"kernel drops {kernel_drops['soak_subscriber']} / ttbot-rt {kernel_drops['ttbot_rt_sockets']}")


def soak(opts: SoakOptions, rt: Optional[Path] = None) -> dict:
    """Runs the soak (module doc) and returns its figures (what --json writes)."""
    check(opts)
    import lcm

    from ttbot import _core

    rt = Path(rt or paths.ttbot_rt())
    auth.launcher_env(os.environ)  # the key this process signs its pushes with, and ttbot-rt (a child) checks them with
    base = Path(opts.config) if opts.config else paths.default_config()
    with tempfile.TemporaryDirectory(prefix="ttbot-soak-") as tmp, netns.private_namespace("soak") as ns, \
            _inside(ns.name):  # this process's sockets, and ttbot-rt (a child), live in the namespace
        tmp = Path(tmp)
        cfg = tmp / "soak.yaml"
        cfg.write_text(_core.config_yaml(str(base), ov.dump(config_overrides(opts))))
        config = _core.load_config(str(cfg))
        types = output_channels()
        monitor = SoakMonitor(control_period_us=round(1e6 / config["executive"]["control_hz"]))
        listen = lcm.LCM(LCM_URL)
        listener = _Listener(listen, types, monitor)
        pusher = _Pusher(listen)  # publishing needs no socket of its own: liblcm sends from this one's
        summary_path = tmp / "summary.json"
        cmd = [str(rt), "--config", str(cfg), "--lcm-url", LCM_URL, "--summary", str(summary_path),
               "--status-interval", "0"]
        stderr_path = tmp / "ttbot-rt.stderr"
        logger.info("network namespace %s; $ %s", ns.name, " ".join(cmd))
        samples = []  # (wall s, sim s, RSS MB)
        kernel_drops = {"soak_subscriber": 0, "ttbot_rt_sockets": 0}
        drop_samples = []  # (wall s, soak subscriber, ttbot-rt's sockets), when either changed
        with open(stderr_path, "w") as err:
            proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
            scheduling = _boost(threading.get_native_id())
            try:
                t0 = time.monotonic()
                end = t0 + opts.duration
                next_sample, next_push, next_progress = t0, t0 + opts.swap_every, t0 + opts.progress_every
                while True:
                    now = time.monotonic()
                    if now >= end or proc.poll() is not None:
                        break
                    if now >= next_sample:
                        before = kernel_drops
                        kernel_drops = _kernel_drops(proc.pid, kernel_drops)
                        if kernel_drops != before:
                            drop_samples.append((round(now - t0, 3), kernel_drops["soak_subscriber"],
                                                 kernel_drops["ttbot_rt_sockets"]))
                        kb = memory.rss_kb(proc.pid)
                        if kb is not None:
                            sim = monitor.loop.sim_time_s if monitor.loop is not None else 0.0
                            samples.append((now - t0, sim, kb / 1024.0))
                        next_sample += opts.sample_every
                    if now >= next_push and monitor.loop is not None:  # ttbot-rt is in its loop
                        pusher.push_next()
                        next_push += opts.swap_every
                    if now >= next_progress:
                        print(_progress(now - t0, samples[-1][1] if samples else 0.0,
                                        samples[-1][2] if samples else math.nan, monitor, pusher,
                                        kernel_drops), file=sys.stderr, flush=True)
                        next_progress += opts.progress_every
                    listener.handle_for(0.02)
                wall = time.monotonic() - t0
                kernel_drops = _kernel_drops(proc.pid, kernel_drops)
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)
                rc = proc.wait(timeout=120)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
        # What was still in flight: the last messages, answers to the last pushes.
        listener.handle_for(2.0)
        kernel_drops = _kernel_drops(None, kernel_drops)
        summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
        stderr_tail = stderr_path.read_text()[-4000:]
    result = _figures(opts, monitor, pusher, samples, summary, wall, rc, cmd, stderr_tail)
    result["messages"]["kernel_drops"] = kernel_drops
    # What the kernel did not drop for want of buffer, yet never arrived: a loss on the way.
    lost = result["messages"]["lost_on_receive"]
    result["messages"]["lost_unexplained"] = None if lost is None else lost - kernel_drops["soak_subscriber"]
    result["messages"]["kernel_drop_samples"] = drop_samples
    result["messages"]["soak_scheduling"] = scheduling
    result["messages"]["soak_cpu_s"] = time.process_time()
    if opts.json:
        from ttbot.dataset.table import write_atomic

        write_atomic(Path(opts.json), (json.dumps(result, indent=2) + "\n").encode())
    if opts.plot:
        from ttbot.plots import soak_plot

        soak_plot.draw(result, opts.plot)
    return result


def _figures(opts, mon: SoakMonitor, pusher: _Pusher, samples, summary: dict, wall: float, rc: int, cmd,
             stderr_tail: str) -> dict:
    published = summary.get("messages", {}).get("published")
    received = mon.received_total
    trend = memory.trend([(t, v) for t, _, v in samples], opts.warmup_s())
    return {
        "options": {k: (str(v) if isinstance(v, Path) else v) for k, v in asdict(opts).items()},
        "wall_time_s": wall,
        "sim_time_s": summary.get("sim_time_s", mon.loop.sim_time_s if mon.loop is not None else 0.0),
        "realtime_factor": summary.get("realtime_factor"),
        "ttbot_rt": {"exit_code": rc, "command": cmd, "stderr_tail": stderr_tail},
        "memory": {**trend, "samples": [[round(t, 3), round(s, 3), round(v, 3)] for t, s, v in samples]},
        "messages": {
            "received": received,
            "published": published,
            "lost_on_receive": (published - received) if published is not None else None,
            "publisher_dropped": mon.publisher_dropped(),
            "publisher_dropped_summary": summary.get("messages", {}).get("dropped"),
            "undecodable": sum(mon.undecodable.values()),
            "robot_state_gaps": mon.robot_state_gaps.missing,
            "robot_state_out_of_order": mon.robot_state_gaps.out_of_order,
            "camera_frame_gaps": {str(k): g.missing for k, g in sorted(mon.camera_gaps.items())},
            "gap_examples": {"robot_state_utime": mon.robot_state_gaps.examples,
                             **{f"camera_{k}_frame_seq": g.examples for k, g in sorted(mon.camera_gaps.items())}},
            "per_channel": dict(sorted(mon.received.items())),
        },
        "nonfinite": {"total": mon.nonfinite_total, "per_channel": dict(mon.nonfinite),
                      "examples": mon.nonfinite_examples},
        "tasks": mon.tasks(),
        "tasks_summary": summary.get("tasks", {}),
        "inputs": mon.inputs(),
        "swaps": _swap_figures(pusher.pushed, mon.statuses, math.inf),
        "play": {"rallies": mon.rallies, "robot_returns_in_rallies": mon.robot_returns_in_rallies,
                 "strokes": mon.strokes, "returned": mon.returned, "faults": mon.faults,
                 "strokes_summary": summary.get("strokes", {})},
    }


def format_result(r: dict) -> str:
    m, msg, sw, play = r["memory"], r["messages"], r["swaps"], r["play"]
    rf = r.get("realtime_factor")
    lines = [
        f"soak: {r['wall_time_s']:.0f} s wall, {r['sim_time_s']:.0f} s simulated"
        + (f" (realtime factor {rf:.2f})" if rf else "") + f", ttbot-rt exit {r['ttbot_rt']['exit_code']}",
        f"  resident memory   {m['rss_first_mb']:.1f} MB at start, {m['rss_after_warmup_mb']:.1f} MB after the "
        f"{m['warmup_s']:.0f} s warm-up, {m['rss_last_mb']:.1f} MB at the end (max {m['rss_max_mb']:.1f})",
        f"  memory slope      {m['slope_mb_per_h']:+.3f} +- {m['slope_se_mb_per_h']:.2g} MB/h after the warm-up "
        f"({m['samples_after_warmup']} samples; growth {m['growth_after_warmup_mb']:+.2f} MB)",
        f"  messages          {msg['received']} received of {msg['published']} published "
        f"(lost on receive {msg['lost_on_receive']}; publisher drops {msg['publisher_dropped']}; "
        f"undecodable {msg['undecodable']})",
        f"  kernel drops      soak subscriber {msg['kernel_drops']['soak_subscriber']} (loss not dropped by the "
        f"kernel: {msg.get('lost_unexplained')}), ttbot-rt's listening sockets {msg['kernel_drops']['ttbot_rt_sockets']}",
        f"  sequence gaps     robot state {msg['robot_state_gaps']}, camera frames "
        + ", ".join(f"cam {k}: {v}" for k, v in msg["camera_frame_gaps"].items()),
        f"  NaN / Inf         {r['nonfinite']['total']}"
        + (f" ({', '.join(f'{c} {n}' for c, n in r['nonfinite']['per_channel'].items())})" if r["nonfinite"]["total"] else ""),
        f"  model swaps       {sw['accepted']} accepted of {sw['pushed']} pushed (refused {sw['refused']}, "
        f"unanswered {sw['unanswered']}): "
        + ", ".join(f"{k} {v['accepted']}/{v['pushed']}" for k, v in sw["per_kind"].items()),
        f"  play              {play['rallies']} rallies, robot returns {play['returned']} of {play['strokes']} strokes, "
        f"{play['faults']} safety faults",
        "  missed deadlines  " + ", ".join(f"{k} {v['missed']} of {v['ticks']}" for k, v in r["tasks"].items()),
    ]
    lines += [f"    refused: {x}" for x in sw["refusal_reasons"]]
    return "\n".join(lines)
