"""The ``ttbot`` command line. Each subcommand is a thin shell over one module:

    ttbot run        ttbot.run      launch ttbot-rt, show status, summary and log info
    ttbot spy        ttbot.spy      lcm-spy with ttbot's message types
    ttbot log info   ttbot.logs     what an LCM log holds, per channel
    ttbot config     ttbot.paths    where the default config is, and what a config says
    ttbot netns run  ttbot.netns    run a command in a fresh private network namespace
    ttbot bench      ttbot.bench    benchmarks of the realtime core and the loop's timing goals
    ttbot dataset    ttbot.dataset  build the anticipation data sets from recordings; their stats
    ttbot train-racket  ttbot.perception.train_racket  learn the opponent-racket CRF tracker's model
    ttbot model push ttbot.models   push a model to a running ttbot-rt; exits 1 with the reason if refused
    ttbot key init   ttbot.auth     make the key (mode 0600) that signs commands and model pushes
    ttbot figures    ttbot.plots    redraw every PNG of docs/figures from its saved JSON (--plot PNG: one figure)
    ttbot watch      ttbot.watch    terminal dashboard of a running ttbot-rt (strokes, loop, models, decision)
    ttbot fuzz       ttbot.fuzz     the libFuzzer targets for a nightly count; `ttbot config fuzz`: mutated configs
    ttbot manifest check  ttbot.file_manifest  every file a long job's manifest lists, against its SHA-256
    ttbot kill-test  ttbot.kill_jobs  SIGKILL each long job at random moments; files complete, resumed results identical
    ttbot soak       ttbot.soak     long run on the fast clock (memory trend, drops, NaN, missed deadlines, swaps)

Results (tables, JSON, figures) go to stdout; messages go through `logging` to stderr (INFO, or
DEBUG with ``--debug``), and the long jobs draw a progress bar there when it is a terminal.
Ctrl-C ends a job with exit status 130, its workers stopped and no half-written file left.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from pathlib import Path
from typing import List, Optional

logger = logging.getLogger("ttbot")

EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, what a shell reports for a job ended by Ctrl-C


def _write_json(path: Optional[Path], text: str) -> None:
    """Writes `text` to `path` (if given), creating its folder; atomically, so an interrupted
    command never leaves a truncated result behind."""
    if path:
        from ttbot import atomic_io

        atomic_io.write_text(path, text + "\n")


def _plot(png: Optional[Path], module: str, text: str) -> None:
    """Draws the command's JSON `text` with ttbot.plots.<module>.draw into `png` (if given): the
    same figure as `ttbot figures` redraws from the saved JSON."""
    if png:
        import importlib

        importlib.import_module(f"ttbot.plots.{module}").draw(json.loads(text), png)
        print(f"{png}: figure")


def _cmd_run(args) -> int:
    from ttbot import run

    return run.run(run.RunOptions(
        config=args.config, clock=args.clock, duration=args.duration, seed=args.seed,
        lcm_url=args.lcm_url, log=args.log, summary=args.summary,
        status_interval=args.status_interval, netns=args.netns, opponent=args.opponent, pose=args.pose,
        faults=tuple(args.fault or ())))


def _cmd_spy(args) -> int:
    from ttbot import spy

    return spy.run_spy(args.lcm_url, args.netns, args.print_command)


def _cmd_log_info(args) -> int:
    from ttbot import logs

    info = logs.log_info(args.file, strict=False)  # show what is readable, then fail
    print(logs.format_info(info))
    if args.json:
        _write_json(Path(args.json), json.dumps(info, indent=2))
    return 1 if info["error"] else 0


def _cmd_config_path(args) -> int:
    from ttbot import paths

    print(paths.default_config())
    return 0


def _cmd_config_show(args) -> int:
    import yaml

    from ttbot import paths

    path = Path(args.file) if args.file else paths.default_config()
    text = path.read_text()
    try:
        yaml.safe_load(text)  # a syntax error is worth saying before anything runs it
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: not valid YAML: {e}") from None
    print(f"# {path}")
    print(text, end="" if text.endswith("\n") else "\n")
    return 0


def _cmd_netns_run(args) -> int:
    from ttbot import netns

    cmd = args.cmd[1:] if args.cmd[:1] == ["--"] else args.cmd
    if not cmd:
        raise ValueError("ttbot netns run: give the command after --, e.g. ttbot netns run -- ip link")
    return netns.run_in_private_namespace(cmd, prefix=args.prefix)


def _cmd_bench(args) -> int:
    from ttbot import bench

    return bench.run_cli(bench.BenchOptions(
        fast_seconds=args.fast_seconds, fast_repeats=args.fast_repeats,
        realtime_seconds=args.realtime_seconds,
        timer_seconds=args.timer_seconds, json=args.json, skip_realtime=args.skip_realtime, skip_gp=args.skip_gp))


def _cmd_eval_launcher(args) -> int:
    from ttbot import evaluate

    if args.matrix:
        m = evaluate.matrix(args.serves, args.seed, args.react_at, args.workers, args.scheduler)
        print(evaluate.format_matrix(m))
        payload = m
    else:
        r = evaluate.evaluate(args.region, args.pose, args.serves, args.seed, args.react_at, args.workers,
                              args.scheduler)
        print(evaluate.format_result(r))
        payload = r
    _write_json(args.json, evaluate.to_json(payload))
    _plot(args.plot, "launcher_plot", evaluate.to_json(payload))
    return 0


def _cmd_eval_reaction(args) -> int:
    from ttbot import evaluate

    times = args.times or [round(0.05 * k, 3) for k in range(0, 9)]
    res = evaluate.reaction_curve(times, args.serves, args.region, args.seed, args.workers, args.scheduler)
    print(evaluate.format_curve(res))
    _write_json(args.json, evaluate.to_json(res))
    _plot(args.plot, "reaction_curve_plot", evaluate.to_json(res))
    return 0


def _cmd_eval_perception(args) -> int:
    from ttbot import perception_eval

    res = perception_eval.evaluate_perception(serves=args.serves, loop_serves=args.loop_serves,
                                              rally_seconds=args.rally_seconds, seed=args.seed,
                                              bench=not args.no_bench, workers=args.workers,
                                              scheduler=args.scheduler)
    print(perception_eval.format_figures(res))
    _write_json(args.json, json.dumps(res, indent=2) + "\n")
    _plot(args.plot, "perception_plot", json.dumps(res))
    return 0


def _cmd_eval_faults(args) -> int:
    from ttbot import faults

    res = faults.evaluate_faults(args.fault, serves=args.serves, rally_seconds=args.rally_seconds,
                                 racket_seconds=args.racket_seconds, seed=args.seed, ball_source=args.ball_source,
                                 workers=args.workers, scheduler=args.scheduler)
    print(faults.format_faults(res))
    _write_json(args.json, faults.to_json(res))
    _plot(args.plot, "faults_plot", faults.to_json(res))
    return 0


def _cmd_rallies(args) -> int:
    from ttbot import rallies

    s = rallies.survey(args.players, args.duration, args.seed, args.workers, args.scheduler)
    print(rallies.format_survey(s))
    for p, f in s.items():
        print(rallies.format_rally_figures(f, f"player {p}"))
    _write_json(args.json, rallies.to_json(s))
    _plot(args.plot, "rallies_plot", rallies.to_json(s))
    return 0


def _cmd_dataset_build(args) -> int:
    import time

    from ttbot import paths
    from ttbot.dataset import build, record

    t0 = time.monotonic()
    cfg = paths.find_default_config()
    recorder = record.SimRecorder(str(cfg) if cfg else "", racket_source=args.racket_source)
    from ttbot.dataset import sets

    m = build.build(args.out, seed=args.seed, workers=args.workers, scheduler=args.scheduler,
                    keep_logs=args.keep_logs, recorder=recorder, specs=sets.default_sets(args.more_strokes))
    counts = ", ".join(f"{k} {v}" for k, v in m["counts"].items())
    print(f"{args.out}/manifest.json: {counts}; {time.monotonic() - t0:.1f} s")
    return 0


def _cmd_dataset_stats(args) -> int:
    from ttbot.dataset import stats

    st = stats.stats(args.dir)
    print(stats.format_stats(st))
    _write_json(args.json, stats.to_json(st))
    return 0


def _cmd_dataset_verify(args) -> int:
    from ttbot.dataset import manifest

    m = manifest.verify(args.dir)
    print(f"{args.dir}: {len(m['files'])} files match the manifest")
    return 0


def _cmd_dataset_cues(args) -> int:
    from ttbot.dataset import cues

    rows = cues.curve(args.dir)
    print(cues.format_curve(rows, forward_s=0.16))
    _write_json(args.json, cues.to_json(rows))
    _plot(args.plot, "cue_plot", cues.to_json(rows))
    return 0


def _cmd_calib_write(args) -> int:
    from ttbot import _core, atomic_io, file_manifest

    args.dir.mkdir(parents=True, exist_ok=True)
    atomic_io.clean_temps(args.dir)  # a killed run's
    with file_manifest.updating(args.dir) as written:  # DIR/manifest.json
        written += _core.write_rig_calibrations(str(args.dir))
    for path in written:
        print(path)
    return 0


def _cmd_calib_show(args) -> int:
    from ttbot import _core

    d = _core.read_calibration(str(args.file))
    print(f"{d['camera_name']}: {d['image_size'][0]}x{d['image_size'][1]}, fx {d['fx']:.2f} fy {d['fy']:.2f} "
          f"cx {d['cx']:.2f} cy {d['cy']:.2f}, distortion {list(d['distortion'])}, "
          f"centre {[round(float(v), 4) for v in d['center']]}")
    return 0


def _cmd_train_racket(args) -> int:
    from ttbot.perception import train_racket

    args.out.parent.mkdir(parents=True, exist_ok=True)
    return train_racket.run_cli(args.out, args.strokes, args.seed)


def _cmd_model_push(args) -> int:
    from ttbot import models

    try:
        status = models.push(args.kind, args.file, args.lcm_url, version=args.version, timeout=args.timeout)
    except models.NoAnswer as e:
        print(f"ttbot: {e}", file=sys.stderr)
        return 3
    if not status.accepted:
        print(f"ttbot: {args.kind} model version {status.version} refused: {status.reason} "
              f"(version {status.active_version} stays in use)", file=sys.stderr)
        return 1
    print(f"{args.kind} model version {status.version} accepted, in use from t = {status.utime * 1e-6:.3f} s")
    return 0


def _parser() -> argparse.ArgumentParser:
    from ttbot import __version__

    p = argparse.ArgumentParser(prog="ttbot", description="ttbot: a robot table tennis player")
    p.add_argument("--version", action="version", version=f"ttbot {__version__}")
    p.add_argument("--debug", action="store_true",
                   help="DEBUG log messages, and the full traceback of an error")
    p.add_argument("--no-progress", action="store_true",
                   help="no progress bars (they show only when stderr is a terminal anyway)")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    r = sub.add_parser("run", help="run ttbot-rt; show live status, then summary and log info")
    r.add_argument("--config", type=Path, help="YAML config (default: the package's default.yaml)")
    r.add_argument("--clock", choices=["realtime", "fast"])
    r.add_argument("--duration", type=float, metavar="SECONDS")
    r.add_argument("--seed", type=int)
    r.add_argument("--lcm-url", help="LCM URL (default memq://, in-process only; "
                                     "with --netns udpm://239.255.76.67:7667?ttl=0)")
    r.add_argument("--log", type=Path, help="LCM log to write (default out/ttbot-<time>.lcmlog)")
    r.add_argument("--summary", type=Path, help="summary JSON (default: next to the log)")
    r.add_argument("--status-interval", type=float, default=1.0, metavar="SECONDS")
    r.add_argument("--opponent", metavar="PLAYER",
                   help="rallies against this simulated player (A..E) instead of the launcher")
    r.add_argument("--pose", choices=["forehand", "middle", "backhand"],
                   help="fixed preparation pose of the robot (default: the config's)")
    r.add_argument("--netns", action="store_true",
                   help="run inside a fresh private network namespace (needs root)")
    r.add_argument("--fault", action="append", choices=_fault_names(), metavar="NAME",
                   help="inject a fault of the world's cameras (repeatable): " + ", ".join(_fault_names()))
    r.set_defaults(func=_cmd_run)

    s = sub.add_parser("spy", help="start lcm-spy with ttbot's message types (needs a display)")
    s.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0")
    s.add_argument("--netns", metavar="NAME", help="join this running network namespace "
                                                   "(the one `ttbot run --netns` prints)")
    s.add_argument("--print-command", action="store_true", help="print the java command, don't run")
    s.set_defaults(func=_cmd_spy)

    lg = sub.add_parser("log", help="LCM logs").add_subparsers(dest="log_command", required=True,
                                                              metavar="LOGCOMMAND")
    li = lg.add_parser("info", help="events per channel, rates, time span")
    li.add_argument("file", type=Path)
    li.add_argument("--json", type=Path, metavar="PATH", help="also write the info as JSON")
    li.set_defaults(func=_cmd_log_info)

    c = sub.add_parser("config", help="configs").add_subparsers(dest="config_command", required=True,
                                                               metavar="CONFIGCOMMAND")
    c.add_parser("path", help="print the default config's path").set_defaults(func=_cmd_config_path)
    cs = c.add_parser("show", help="print a config (default: the default config)")
    cs.add_argument("file", nargs="?", type=Path)
    cs.set_defaults(func=_cmd_config_show)
    from ttbot import config_fuzz

    config_fuzz.add_parser(c)  # ttbot config fuzz

    n = sub.add_parser("netns", help="private network namespaces").add_subparsers(
        dest="netns_command", required=True, metavar="NETNSCOMMAND")
    nr = n.add_parser("run", help="run CMD in a fresh private namespace (deleted afterwards)")
    nr.add_argument("--prefix", default="ttbot", help="namespace name prefix")
    nr.add_argument("cmd", nargs=argparse.REMAINDER, metavar="-- CMD")
    nr.set_defaults(func=_cmd_netns_run)

    ev = sub.add_parser("eval", help="evaluations on the simulated world").add_subparsers(
        dest="eval_command", required=True, metavar="EVALCOMMAND")
    el = ev.add_parser("launcher", help="launcher serves against the arm: return rate (or --matrix)")
    el.add_argument("--serves", type=int, default=100)
    el.add_argument("--region", choices=["forehand", "middle", "backhand", "spread"], default="forehand")
    el.add_argument("--pose", choices=["forehand", "middle", "backhand", "oracle"], default="forehand")
    el.add_argument("--react-at", type=float, metavar="SECONDS",
                    help="start of the move to the preparation pose after the serve (default: config)")
    el.add_argument("--seed", type=int, default=1)
    el.add_argument("--matrix", action="store_true", help="every pose x every region (Fig. 6)")
    el.add_argument("--json", type=Path, metavar="PATH")
    el.add_argument("--plot", type=Path, metavar="PNG", help="the run's rates, or with --matrix Fig. 6 as a heat map")
    el.add_argument("--workers", type=int, help="parallel runs (default: CPU count)")
    el.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    el.set_defaults(func=_cmd_eval_launcher)
    er = ev.add_parser("reaction-curve", help="success against the start of the move to the correct pose")
    er.add_argument("--serves", type=int, default=60)
    er.add_argument("--region", choices=["forehand", "middle", "backhand", "spread"], default="spread")
    er.add_argument("--times", type=float, nargs="+", metavar="SECONDS",
                    help="reaction times after the serve (default 0, 0.05, ..., 0.4)")
    er.add_argument("--seed", type=int, default=1)
    er.add_argument("--json", type=Path, metavar="PATH")
    er.add_argument("--plot", type=Path, metavar="PNG", help="Fig. 8: success against reaction time, Wilson band")
    er.add_argument("--workers", type=int, help="parallel runs (default: CPU count)")
    er.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    er.set_defaults(func=_cmd_eval_reaction)
    ep = ev.add_parser("perception", help="perception against the truth: ball, filter, hitting point, racket, loop, latency")
    ep.add_argument("--serves", type=int, default=40, help="launcher serves over the whole table (ball figures)")
    ep.add_argument("--loop-serves", type=int, default=100, help="forehand serves for the closed-loop return rates")
    ep.add_argument("--rally-seconds", type=float, default=30.0, help="rallies against player A (racket figures)")
    ep.add_argument("--seed", type=int, default=1)
    ep.add_argument("--no-bench", action="store_true", help="skip the ttbot-bench latency stages")
    ep.add_argument("--workers", type=int, help="parallel runs (default: CPU count; there are five)")
    ep.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    ep.add_argument("--json", type=Path, metavar="PATH")
    ep.add_argument("--plot", type=Path, metavar="PNG", help="the error curves: ball, filter, hitting point, racket")
    ep.set_defaults(func=_cmd_eval_perception)
    ef = ev.add_parser("faults", help="launcher and rally return rates (and the racket error) under each camera fault")
    ef.add_argument("--fault", action="append", choices=_fault_names(), metavar="NAME",
                    help="only this fault (repeatable; default: all, and always the clean world): "
                    + ", ".join(_fault_names()))
    ef.add_argument("--serves", type=int, default=100, help="forehand launcher serves per fault")
    ef.add_argument("--rally-seconds", type=float, default=60.0, help="rallies against player A per fault")
    ef.add_argument("--racket-seconds", type=float, default=30.0,
                    help="rallies against player A for the racket error (clean and opponent_camera_dead)")
    ef.add_argument("--seed", type=int, default=1)
    ef.add_argument("--ball-source", choices=["projected", "images"], default="projected",
                    help="how the ball cameras are seen (default: the fast vision mode, as every sweep)")
    ef.add_argument("--workers", type=int, help="parallel runs (default: CPU count)")
    ef.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    ef.add_argument("--json", type=Path, metavar="PATH")
    ef.add_argument("--plot", type=Path, metavar="PNG", help="return rates per fault with 95 % Wilson intervals")
    ef.set_defaults(func=_cmd_eval_faults)

    ca = sub.add_parser("calib", help="camera calibrations (OpenCV FileStorage YAML)").add_subparsers(
        dest="calib_command", required=True, metavar="CALIBCOMMAND")
    cw = ca.add_parser("write", help="write the simulated cameras' calibrations into DIR")
    cw.add_argument("dir", type=Path, metavar="DIR")
    cw.set_defaults(func=_cmd_calib_write)
    csh = ca.add_parser("show", help="print one calibration file")
    csh.add_argument("file", type=Path)
    csh.set_defaults(func=_cmd_calib_show)

    ra = sub.add_parser("rallies", help="rallies of every simulated player against the robot: figures per player")
    ra.add_argument("--players", nargs="+", default=["A", "B", "C", "D", "E"])
    ra.add_argument("--duration", type=float, default=60.0, metavar="SECONDS", help="simulated per player")
    ra.add_argument("--seed", type=int, default=1)
    ra.add_argument("--workers", type=int, help="parallel runs (default: CPU count)")
    ra.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    ra.add_argument("--json", type=Path, metavar="PATH")
    ra.add_argument("--plot", type=Path, metavar="PNG", help="return rates, rally lengths, regions per player")
    ra.set_defaults(func=_cmd_rallies)

    b = sub.add_parser("bench", help="benchmarks: every stage, then the loop on both clocks vs its goals")
    b.add_argument("--fast-seconds", type=float, default=60.0, metavar="SECONDS",
                   help="simulated seconds of the fast-clock run (default 60)")
    b.add_argument("--fast-repeats", type=int, default=5, metavar="N",
                   help="fast-clock runs; the median one is reported (default 5)")
    b.add_argument("--realtime-seconds", type=float, default=30.0, metavar="SECONDS",
                   help="length of the realtime run (default 30)")
    b.add_argument("--timer-seconds", type=float, default=10.0, metavar="SECONDS",
                   help="per variant of the machine's timer baseline (default 10)")
    b.add_argument("--json", type=Path, metavar="PATH",
                   help="combined results (default out/bench-<time>.json)")
    b.add_argument("--skip-realtime", action="store_true",
                   help="skip the timer baseline and the realtime run")
    b.add_argument("--skip-gp", action="store_true",
                   help="skip the GP fit and the comparison with scikit-learn (about 2 minutes)")
    b.set_defaults(func=_cmd_bench)

    d = sub.add_parser("dataset", help="anticipation data sets from recorded rallies").add_subparsers(
        dest="dataset_command", required=True, metavar="DATASETCOMMAND")
    db = d.add_parser("build", help="record and build knowledge base, train, test, other players")
    db.add_argument("--out", type=Path, required=True, metavar="DIR")
    db.add_argument("--seed", type=int, default=1, help="build seed; the same seed gives the same data")
    db.add_argument("--workers", type=int, help="parallel recordings (default: CPU count)")
    db.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    db.add_argument("--keep-logs", action="store_true", help="keep the LCM logs under DIR/logs")
    db.add_argument("--more-strokes", type=int, default=0, metavar="N",
                    help="also record a set more_strokes of N further strokes of player A (ttbot gp update)")
    db.add_argument("--racket-source", choices=["projected", "images"], default="projected",
                    help="the opponent racket's perception: its fast vision mode (default) or rendered images (~15x slower)")
    db.set_defaults(func=_cmd_dataset_build)
    ds = d.add_parser("stats", help="target distribution per region and per player")
    ds.add_argument("dir", type=Path, metavar="DIR")
    ds.add_argument("--json", type=Path, metavar="PATH", help="also write the stats as JSON")
    ds.set_defaults(func=_cmd_dataset_stats)
    dv = d.add_parser("verify", help="check every file against the manifest's checksums")
    dv.add_argument("dir", type=Path, metavar="DIR")
    dv.set_defaults(func=_cmd_dataset_verify)
    dc = d.add_parser("cues", help="how informative the opponent's stroke is vs time to its hit (ridge reference)")
    dc.add_argument("dir", type=Path, metavar="DIR")
    dc.add_argument("--json", type=Path, metavar="PATH")
    dc.add_argument("--plot", type=Path, metavar="PNG", help="the cue curve beside the middle pose's error")
    dc.set_defaults(func=_cmd_dataset_cues)

    tr = sub.add_parser("train-racket", help="learn the racket CRF tracker (palette, alpha, beta) from simulated strokes")
    tr.add_argument("--out", type=Path, required=True, metavar="PATH", help="model file to write (YAML)")
    tr.add_argument("--strokes", type=int, default=10, help="labelled strokes (default 10, as the paper)")
    tr.add_argument("--seed", type=int, default=1)
    tr.set_defaults(func=_cmd_train_racket)

    from ttbot import control as control_commands

    control_commands.add_parser(sub)
    from ttbot import auth as key_commands

    key_commands.add_parser(sub)  # ttbot key init
    from ttbot.replay import commands as replay_commands

    replay_commands.add_parser(sub)
    from ttbot.anticipation import commands as gp_commands

    gp_commands.add_parser(sub)
    from ttbot.anticipation import reaction_commands

    reaction_commands.add_parser(sub)
    from ttbot.striking import commands as striking_commands

    striking_commands.add_parser(sub)
    from ttbot.plots import figures as figures_commands

    figures_commands.add_parser(sub)
    from ttbot import fuzz as fuzz_commands

    fuzz_commands.add_parser(sub)
    from ttbot.watch import commands as watch_commands

    watch_commands.add_parser(sub)
    from ttbot import file_manifest, kill_jobs

    file_manifest.add_parser(sub)  # ttbot manifest check
    kill_jobs.add_parser(sub)  # ttbot kill-test
    from ttbot.soak import commands as soak_commands

    soak_commands.add_parser(sub)

    mo = sub.add_parser("model", help="models of a running ttbot-rt").add_subparsers(
        dest="model_command", required=True, metavar="COMMAND")
    mp = mo.add_parser("push", help="push a model file; waits for TT_MODEL_STATUS (exit 0 accepted, "
                                    "1 refused, 2 bad file, 3 no answer)")
    mp.add_argument("kind", metavar="KIND", choices=_model_kinds(), help="model kind: " + ", ".join(_model_kinds()))
    mp.add_argument("file", type=Path, metavar="FILE",
                    help="model file (racket_tracker: train-racket's YAML; gp: an encoded gp_target_model_t; "
                         "policy: an encoded policy_model_t; striking: an encoded striking_model_t)")
    mp.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0",
                    help="LCM URL of the running ttbot-rt (default: its default config's)")
    mp.add_argument("--version", type=int, help="model version (default: wall-clock microseconds)")
    mp.add_argument("--timeout", type=float, default=5.0, metavar="SECONDS", help="wait this long for the answer")
    mp.set_defaults(func=_cmd_model_push)
    return p


class _StderrHandler(logging.StreamHandler):
    """A handler on whatever sys.stderr is when a message is written (a test's capture swaps it)."""

    def __init__(self):
        super().__init__(sys.stderr)

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, _value):
        pass


def _setup_logging(debug: bool) -> None:
    """The one logging setup of the command: ttbot's messages to stderr, INFO (DEBUG with
    --debug) and up. Idempotent, so main() can run more than once in a process."""
    log = logging.getLogger("ttbot")
    for h in [h for h in log.handlers if isinstance(h, _StderrHandler)]:
        log.removeHandler(h)
    handler = _StderrHandler()
    handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s: %(message)s" if debug
                                           else "%(message)s"))
    log.addHandler(handler)
    log.setLevel(logging.DEBUG if debug else logging.INFO)


def _fault_names() -> List[str]:
    from ttbot import faults

    return list(faults.FAULTS)


def _model_kinds() -> List[str]:
    from ttbot import models

    return sorted(models.KINDS)


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    _setup_logging(args.debug)
    from ttbot import logs, netns, progress  # the error types a user can cause
    from ttbot.dataset.record import DatasetError

    progress.set_enabled(not args.no_progress)
    try:
        return args.func(args)
    except KeyboardInterrupt:
        logger.warning("ttbot: interrupted", exc_info=args.debug)
        return EXIT_INTERRUPTED
    except (FileNotFoundError, ValueError, KeyError, netns.NetnsError, logs.LogCorruptError, DatasetError) as e:
        # One line for an error the user can fix; the traceback too with --debug.
        logger.error("ttbot: error: %s", e.args[0] if isinstance(e, KeyError) else e, exc_info=args.debug)
        return EXIT_USER_ERROR


if __name__ == "__main__":
    sys.exit(main())
