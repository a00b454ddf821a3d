"""``ttbot anticipation``: the reaction half of the anticipation paper (which pose, and when).

    ttbot anticipation outcomes DATA --out DIR [--reps 5] [--step 2] [--quick] [--scheduler ADDRESS]
        every preparation pose x reaction time of every incoming ball of the train, test and
        other players' sets, simulated (anticipation/outcomes.py)
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from ttbot.anticipation import outcomes as oc

logger = logging.getLogger(__name__)

QUICK_STROKES = 3  # --quick: this many strokes per set, 1 repetition, every 6th frame


def cmd_outcomes(args) -> int:
    settings = oc.Settings(reps=1 if args.quick else args.reps, step=6 if args.quick else args.step,
                           seed=args.seed, ball_source=args.ball_source)
    t0 = time.monotonic()
    done = oc.compute(args.data, args.out, settings, sets=args.sets, workers=args.workers,
                      scheduler=args.scheduler, limit=QUICK_STROKES if args.quick else None)
    wall = time.monotonic() - t0
    episodes = sum(d["episodes"] for d in done)
    errors = np.asarray([d["replay_error_m"] for d in done])
    print(f"{args.out}: {len(done)} strokes simulated ({episodes} episodes) in {wall:.1f} s"
          + (f", {1e3 * wall / max(episodes, 1):.1f} ms per episode" if episodes else ""))
    if len(errors):
        print(f"replay check: the ball crosses the hitting plane {1e3 * np.median(errors):.3f} mm (median), "
              f"{1e3 * errors.max():.3f} mm (max) from the recorded true_hit")
    return 0


def add_parser(sub) -> None:
    a = sub.add_parser("anticipation", help="reaction policies: outcomes of every pose x reaction time").add_subparsers(
        dest="anticipation_command", required=True, metavar="ANTICIPATIONCOMMAND")
    o = a.add_parser("outcomes", help="simulate every preparation pose x reaction time of every incoming ball")
    o.add_argument("data", type=Path, metavar="DATA", help="a `ttbot dataset build` directory")
    o.add_argument("--out", type=Path, required=True, metavar="DIR")
    o.add_argument("--reps", type=int, default=oc.Settings.reps, help="repetitions per combination (default 5)")
    o.add_argument("--step", type=int, default=oc.Settings.step,
                   help="every STEP-th racket frame of the decision window is a reaction time (default 2: 30 Hz)")
    o.add_argument("--seed", type=int, default=oc.Settings.seed)
    o.add_argument("--ball-source", choices=["projected", "images"], default=oc.Settings.ball_source,
                   help="the ball cameras: fast vision mode (default) or rendered images")
    o.add_argument("--sets", nargs="+", default=list(oc.SETS), choices=list(oc.SETS))
    o.add_argument("--quick", action="store_true",
                   help=f"{QUICK_STROKES} strokes per set, 1 repetition, every 6th frame (tests)")
    o.add_argument("--workers", type=int, help="parallel strokes (default: CPU count)")
    o.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    o.set_defaults(func=cmd_outcomes)
