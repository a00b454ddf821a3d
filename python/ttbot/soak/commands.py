"""The ``ttbot soak`` subcommand: its options, then ttbot.soak.run.soak or, with --realtime,
ttbot.soak.realtime.side_by_side."""

from __future__ import annotations

import sys


def _positive(text: str) -> float:
    import argparse

    v = float(text)
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def _cmd_soak(args) -> int:
    from pathlib import Path

    if args.realtime:
        from ttbot.soak import realtime

        r = realtime.side_by_side(realtime.RealtimeOptions(
            duration=args.duration or 300.0, player=args.player, rt_priority=args.rt_priority, seed=args.seed,
            config=args.config, json=args.json, cpu=args.cpu, control_thread=args.control_thread,
            swap_phase=args.swap_phase))
        print(realtime.format_result(r))
        return 0
    from ttbot.soak.run import SoakOptions, format_result, soak

    opts = SoakOptions(duration=args.duration or 3600.0, player=args.player, swap_every=args.swap_every,
                       sample_every=args.sample_every, warmup=args.warmup, seed=args.seed, config=args.config,
                       fast_vision=args.fast_vision, progress_every=args.progress_every,
                       json=Path(args.json) if args.json else None, plot=Path(args.plot) if args.plot else None)
    r = soak(opts)
    print(format_result(r))
    if r["ttbot_rt"]["exit_code"] != 0:
        print(f"ttbot soak: ttbot-rt exited with {r['ttbot_rt']['exit_code']}:\n{r['ttbot_rt']['stderr_tail']}",
              file=sys.stderr)
        return 1
    return 0


def add_parser(sub) -> None:
    s = sub.add_parser("soak", help="long run of ttbot-rt on the fast clock: memory trend, drops, NaN, missed "
                                    "deadlines, model swaps (--realtime: control task next to a bare timer loop)")
    s.add_argument("--duration", type=_positive, metavar="SECONDS",
                   help="wall time (default 3600; --realtime: 300); the simulated time it covers is reported")
    s.add_argument("--player", default="A", help="the simulated opponent's profile (default A)")
    s.add_argument("--swap-every", type=_positive, default=10.0, metavar="SECONDS",
                   help="wall time between model pushes, one kind per push in turn (default 10)")
    s.add_argument("--sample-every", type=_positive, default=2.0, metavar="SECONDS",
                   help="wall time between resident-memory samples (default 2)")
    s.add_argument("--warmup", type=float, metavar="SECONDS",
                   help="wall time left out of the memory trend (default 10 %% of --duration, at least 30 s)")
    s.add_argument("--seed", type=int, default=1, help="seed of the simulated world (default 1)")
    s.add_argument("--config", help="YAML merged over the package's default config")
    s.add_argument("--fast-vision", action="store_true",
                   help="the fast vision modes (projected detections) instead of rendered camera images")
    s.add_argument("--progress-every", type=_positive, default=60.0, metavar="SECONDS",
                   help="wall time between progress lines on stderr (default 60)")
    s.add_argument("--json", metavar="PATH", help="write every figure and the RSS samples here")
    s.add_argument("--plot", metavar="PNG", help="resident memory over time, with the trend after the warm-up")
    s.add_argument("--realtime", action="store_true",
                   help="instead: ttbot-rt on the realtime clock (rallies) and ttbot-bare-loop (the executive, one empty task) at the same time; "
                        "missed deadlines and period errors side by side (default 300 s)")
    s.add_argument("--rt-priority", type=int, default=0, metavar="N",
                   help="--realtime: SCHED_FIFO priority of both loops (ttbot-rt's executive.rt_priority, chrt for "
                        "the bare loop); 0: normal scheduling (default)")
    s.add_argument("--cpu", type=int, default=None, metavar="C",
                   help="--realtime: pin ttbot-rt's loop and the bare loop to CPU C, the bare loop one SCHED_FIFO "
                        "priority above (nothing of ttbot-rt's delays it): a stall of that CPU falls on both")
    s.add_argument("--control-thread", action="store_true",
                   help="--realtime: ttbot-rt's control task on its own thread (executive.control_thread), one priority "
                        "above the rest of its loop; with --cpu alone on CPU C beside the bare loop")
    s.add_argument("--swap-phase", action="store_true",
                   help="--realtime --cpu: ttbot-rt's releases half a period into CLOCK_MONOTONIC's grid and the bare loop's "
                        "on it (the default is the other way round); pool runs of both")
    s.set_defaults(func=_cmd_soak)
