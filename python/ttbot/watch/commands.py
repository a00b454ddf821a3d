"""The ``ttbot watch`` subcommand: its options, then ttbot.watch.loop.watch."""

from __future__ import annotations

# The project's udpm URL (ttbot.netns.UDPM_URL), spelled out as the other subcommands do, so that
# building the parser imports nothing.
DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"


def _positive(text: str) -> float:
    import argparse

    v = float(text)
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def _cmd_watch(args) -> int:
    from ttbot.watch.loop import WatchOptions, watch

    return watch(WatchOptions(lcm_url=args.lcm_url, netns=args.netns, duration=args.duration, once=args.once,
                              refresh_hz=args.refresh, stale_after_s=args.stale))


def add_parser(sub) -> None:
    w = sub.add_parser("watch", help="terminal dashboard of a running ttbot-rt: strokes, loop, models, decision")
    w.add_argument("--lcm-url", default=DEFAULT_URL,
                   help=f"LCM URL of the running ttbot-rt (default {DEFAULT_URL}; "
                        "file:///path/to.lcmlog?speed=1 replays a log)")
    w.add_argument("--netns", metavar="NAME", help="join this running network namespace "
                                                   "(the one `ttbot run --netns` prints; needs root)")
    w.add_argument("--duration", type=_positive, metavar="SECONDS", help="exit 0 after this long (default: at Ctrl-C)")
    w.add_argument("--once", action="store_true",
                   help="no live view: listen for --duration (default 2 s), print one frame, exit")
    w.add_argument("--refresh", type=_positive, default=4.0, metavar="HZ", help="redraws per second (default 4)")
    w.add_argument("--stale", type=_positive, default=3.0, metavar="SECONDS",
                   help="mark the view stale after this long without a message (default 3)")
    w.set_defaults(func=_cmd_watch)
