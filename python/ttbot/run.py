"""``ttbot run``: launches ttbot-rt, shows its live status, then its summary and its log.

ttbot-rt does the work and the recording itself (``--log``: every message it publishes, from
inside the process), so a run needs no LCM traffic between processes. The LCM URL is therefore
``memq://`` by default: nothing leaves the process unless asked. With ``netns=True`` the run
goes into a fresh private network namespace and publishes over UDP multicast there, where
``ttbot spy --netns NAME`` can watch it.
"""

from __future__ import annotations

import logging
import shlex
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import List, Optional, Sequence

from ttbot import logs, netns, paths
from ttbot import overrides as ov

MEMQ_URL = "memq://"

logger = logging.getLogger(__name__)


@dataclass
class RunOptions:
    """What ``ttbot run`` passes to ttbot-rt; None means ttbot-rt's own default."""

    config: Optional[Path] = None  # None: the package's default config
    clock: Optional[str] = None  # "realtime" or "fast"
    duration: Optional[float] = None  # [s]
    seed: Optional[int] = None
    lcm_url: Optional[str] = None  # None: memq://, or udpm inside a namespace
    log: Optional[Path] = None  # None: out/ttbot-<timestamp>.lcmlog
    summary: Optional[Path] = None  # None: next to the log, .summary.json
    status_interval: Optional[float] = 1.0  # [s]
    netns: bool = False
    opponent: Optional[str] = None  # a player profile: rallies against it instead of the launcher
    pose: Optional[str] = None  # fixed preparation pose (default: the config's)
    faults: Sequence[str] = ()  # named faults of the world (ttbot.faults.FAULTS), injected together


def default_log_path(out_dir: Path = Path("out")) -> Path:
    return out_dir / f"ttbot-{time.strftime('%Y%m%d-%H%M%S')}.lcmlog"


def _overrides(opts: RunOptions) -> dict:
    out: dict = {}
    if opts.opponent:
        out["world"] = {"opponent": {"enabled": True, "player": opts.opponent}}
    if opts.pose:
        out["strike"] = {"policy": "fixed", "pose": opts.pose}
    if opts.faults:
        from ttbot import faults

        out = ov.merge(out, faults.overrides(*opts.faults))
    return out


def resolve(opts: RunOptions) -> RunOptions:
    """Fills every default, so the command and the report name the same files. With an
    opponent or a pose, the merged config is written next to the log and run."""
    log = Path(opts.log) if opts.log else default_log_path()
    config = Path(opts.config) if opts.config else paths.default_config()
    text = ov.dump(_overrides(opts))
    if text:
        from ttbot import _core

        merged = log.with_suffix(".config.yaml")
        from ttbot import atomic_io

        atomic_io.write_text(merged, _core.config_yaml(str(config), text))
        config = merged
    return RunOptions(
        config=config,
        clock=opts.clock, duration=opts.duration, seed=opts.seed,
        lcm_url=opts.lcm_url or (netns.UDPM_URL if opts.netns else MEMQ_URL),
        log=log,
        summary=Path(opts.summary) if opts.summary else log.with_suffix(".summary.json"),
        status_interval=opts.status_interval, netns=opts.netns, opponent=opts.opponent, pose=opts.pose)


def command(opts: RunOptions, rt: Optional[Path] = None) -> List[str]:
    """The ttbot-rt command line for resolved options."""
    cmd = [str(rt or paths.ttbot_rt()), "--config", str(opts.config)]
    for flag, value in (("--clock", opts.clock), ("--duration", opts.duration),
                        ("--seed", opts.seed), ("--lcm-url", opts.lcm_url), ("--log", opts.log),
                        ("--summary", opts.summary), ("--status-interval", opts.status_interval)):
        if value is not None:
            cmd += [flag, str(value)]
    return cmd


def format_summary(summary: dict) -> str:
    """The summary JSON of ttbot-rt as a table, one row per task."""
    lines = [f"sim time {summary.get('sim_time_s', float('nan')):.3f} s, "
             f"wall time {summary.get('wall_time_s', float('nan')):.3f} s"]
    tasks = summary.get("tasks", {})
    if tasks:
        width = max(len(n) for n in tasks)
        lines.append(f"  {'task':<{width}}  {'rate [Hz]':>9} {'ticks':>9} {'p99 err [ms]':>12} "
                     f"{'max err [ms]':>12} {'missed':>7}")
        for name, t in tasks.items():
            lines.append(f"  {name:<{width}}  {t.get('rate_hz', 0):>9.1f} {t.get('ticks', 0):>9} "
                         f"{t.get('period_error_p99_ms', 0):>12.3f} "
                         f"{t.get('period_error_max_ms', 0):>12.3f} {t.get('missed', 0):>7}")
    return "\n".join(lines)


def _wait(proc: subprocess.Popen) -> int:
    """Waits for ttbot-rt to end. On Ctrl-C the terminal has already sent SIGINT to it too, so
    give it time to stop cleanly (and write its log) before forwarding the signal ourselves,
    which is needed only when we alone were interrupted (e.g. `kill -INT` of this process)."""
    while True:
        try:
            return proc.wait()
        except KeyboardInterrupt:
            try:
                return proc.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                proc.send_signal(signal.SIGINT)
            except KeyboardInterrupt:
                proc.send_signal(signal.SIGINT)


def _report(opts: RunOptions, out=sys.stdout) -> None:
    """ttbot-rt has printed its task table; add what the log holds and the session's figures."""
    if not opts.summary.is_file():
        logger.warning("ttbot-rt wrote no summary at %s", opts.summary)
    if not opts.log.is_file():
        logger.warning("ttbot-rt wrote no log at %s", opts.log)
        return
    info = logs.log_info(opts.log, strict=False)
    print(logs.format_info(info), file=out)
    if not info["error"]:
        from ttbot import _core, report

        config = _core.load_config(str(opts.config))
        print(report.format_figures(report.session_figures(opts.log, config)), file=out)


def run(opts: RunOptions) -> int:
    """Runs ttbot-rt to the end (its stderr, the live status lines, goes to the terminal),
    then prints the log's contents and the session's figures (ttbot.report). Returns ttbot-rt's exit code."""
    opts = resolve(opts)
    cmd = command(opts)
    opts.log.parent.mkdir(parents=True, exist_ok=True)
    opts.summary.parent.mkdir(parents=True, exist_ok=True)
    if opts.netns:
        with netns.private_namespace() as ns:
            logger.info("network namespace %s (watch: ttbot spy --netns %s)", ns.name, ns.name)
            logger.info("$ %s", shlex.join(ns.command(cmd)))
            rc = _wait(ns.popen(cmd))
    else:
        logger.info("$ %s", shlex.join(cmd))
        rc = _wait(subprocess.Popen(cmd))
    if rc != 0:
        logger.error("ttbot-rt exited with code %d", rc)
    _report(opts)
    return rc
