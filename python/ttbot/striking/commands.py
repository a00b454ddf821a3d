"""``ttbot striking``: the striking-point paper (where to strike), learned in play.

    ttbot striking learn [--runs 3] [--trials 120] [--region forehand] [--capacity 100] [--gamma 0.25]
                         [--out DIR] [--json PATH] [--plot PNG] [--scheduler ADDRESS]
        runs of the paper's experiment, each from an empty database: ttbot-rt with the learned
        selector and the learner over LCM (learner.py), the virtual plane on the same serves, and
        the frozen database against the virtual plane on new serves (experiment.py); the results
        in DIR/striking.json (or --json), their wall-clock figures in striking.timings.json beside
        it. Run again on the same DIR, a killed run resumes (ttbot-rt from the first serve, the
        saved trials replayed and checked) and ends with the results of an uninterrupted run
    ttbot striking both --policy POLICY --gp MODEL --striking DB [--player A] [--duration 300]
                        [--seeds 1 2 3] [--vision images] [--json PATH]
        rallies with both papers' learned parts, each alone and neither (both_papers.py)
    ttbot striking hit-durations LOG... [--pose forehand] [--json PATH]
        the shortest feasible hitting movements to the logged plans' hit states, the derivation of
        sequencer.min_hit_duration_s (hit_duration.py)
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

from ttbot.striking import experiment as ex
from ttbot.striking.database import DEFAULT_CAPACITY, DEFAULT_GAMMA

logger = logging.getLogger(__name__)


def _print(r: dict, t: dict) -> None:
    f = r["frozen"]
    print(f"reward, first quarter {['%.3f' % v for v in r['first_quarter_mean']]}, "
          f"last quarter {['%.3f' % v for v in r['last_quarter_mean']]} (per run); "
          f"virtual plane on the same serves {r['vhp_mean_reward']:.3f}")
    print("blocks of %d: %s" % (r["settings"]["block"], " ".join(f"{m:.3f}±{s:.3f}" for m, s in
                                                              zip(r["block_mean"], r["block_std"]))))
    for key in ("learned", "virtual_plane"):
        k = f[key]
        print(f"frozen {key:>13}: {k['returned']}/{k['n']} returned = {100 * k['rate']:.1f} % "
              f"[{100 * k['ci95'][0]:.1f}, {100 * k['ci95'][1]:.1f}]")
    lo, hi = f["difference_ci95_points"]
    print(f"difference {f['difference_points']:+.1f} points [{lo:+.1f}, {hi:+.1f}]; reward AUC {r['reward_auc']:.3f} "
          f"(returned / not: {r['reward_auc_n']}); database sizes {r['database_size']}, unjoined {r['unjoined']}")
    print(f"update + push: update ≤ {t['update_ms_max']:.1f} ms, answer median {t['answer_ms_median']:.1f} ms, "
          f"max {t['answer_ms_max']:.1f} ms (serves every 2.5 s)")


def cmd_learn(args) -> int:
    launcher = {}
    if args.speed is not None:
        launcher["speed_mean"] = args.speed
    if args.spin is not None:
        launcher["spin_mean"] = args.spin
    if args.backspin:
        launcher["spin_axis"] = [0.0, 1.0, 0.0]
    s = ex.LearnSettings(runs=args.runs, trials=args.trials, region=args.region, capacity=args.capacity,
                         gamma=args.gamma, seed=args.seed, frozen_serves=args.frozen_serves, launcher=launcher,
                         react_at=args.react_at)
    out = args.out or Path("striking_learn")
    r, t = ex.experiment(s, out, args.workers, args.scheduler)
    _print(r, t)
    from ttbot.dataset import table as tbl

    results = args.json or out / "striking.json"
    tbl.write_json(tbl.timings_path(results), t)
    tbl.write_json(results, r)
    if args.plot:
        ex.plot(r, args.plot)
    return 0


def cmd_both(args) -> int:
    from ttbot.dataset import table as tbl
    from ttbot.striking import both_papers as bp

    s = bp.BothSettings(policy=args.policy, gp=args.gp, striking=args.striking, player=args.player,
                        duration_s=args.duration, seeds=tuple(args.seeds), vision=args.vision)
    r = bp.compare(s, args.out or Path("striking_both"), args.workers, args.scheduler)
    for row in bp.ROWS:
        x = r["rows"][row]
        extra = (f", vs neither {x['vs_neither_points']:+.1f} points [{x['vs_neither_ci95_points'][0]:+.1f}, "
                 f"{x['vs_neither_ci95_points'][1]:+.1f}]") if row != "neither" else ""
        print(f"{row:>8}: {x['returned']}/{x['balls']} returned = {100 * x['rate']:.1f} % "
              f"[{100 * x['ci95'][0]:.1f}, {100 * x['ci95'][1]:.1f}]{extra}")
    if args.json:
        tbl.write_json(args.json, r)
    return 0


def add_parser(sub) -> None:
    st = sub.add_parser("striking", help="striking points learned in play (the striking-point paper)").add_subparsers(
        dest="striking_command", required=True, metavar="STRIKINGCOMMAND")
    le = st.add_parser("learn", help="the paper's experiment: runs from an empty database, Fig. 2, frozen comparison")
    le.add_argument("--runs", type=int, default=3)
    le.add_argument("--trials", type=int, default=120, help="serves per run (default 120)")
    le.add_argument("--region", choices=list(ex.REGION_POSE), default="forehand",
                    help="launcher region (its pose: the matching one; spread: the oracle pose)")
    le.add_argument("--capacity", type=int, default=DEFAULT_CAPACITY, help="U_N (default 100)")
    le.add_argument("--gamma", type=float, default=DEFAULT_GAMMA, help="gamma of eq. (6) (default 0.25)")
    le.add_argument("--seed", type=int, default=1)
    le.add_argument("--frozen-serves", type=int, default=100, help="new serves for the frozen comparison")
    le.add_argument("--speed", type=float, help="launcher mean speed [m/s] (a harder setting; default 6.5)")
    le.add_argument("--spin", type=float, help="launcher mean spin [rad/s] (a harder setting; default 40)")
    le.add_argument("--backspin", action="store_true", help="launcher spin axis (0, 1, 0): backspin (default topspin)")
    le.add_argument("--react-at", type=float, help="strike.react_after_s [s] (a late reaction; default 0.05)")
    le.add_argument("--out", type=Path, metavar="DIR",
                    help="runs' logs and state (default ./striking_learn); a killed run resumes from it")
    le.add_argument("--json", type=Path, metavar="PATH",
                    help="the results as JSON (default DIR/striking.json; wall-clock figures: NAME.timings.json)")
    le.add_argument("--plot", type=Path, metavar="PNG", help="Fig. 2 and the return rates")
    le.add_argument("--workers", type=int, help="parallel runs (default: CPU count)")
    le.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    le.set_defaults(func=cmd_learn)
    bo = st.add_parser("both", help="rallies: both papers' learned parts, each alone, and neither")
    bo.add_argument("--policy", type=Path, required=True, help="the reaction policy (`ttbot anticipation learn`)")
    bo.add_argument("--gp", type=Path, required=True, help="the target predictor (`ttbot gp fit`)")
    bo.add_argument("--striking", type=Path, required=True,
                    help="a striking database (striking_model_t file, e.g. RUN/state/database.striking)")
    bo.add_argument("--player", default="A")
    bo.add_argument("--duration", type=float, default=300.0, help="simulated seconds per run")
    bo.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    bo.add_argument("--vision", choices=["images", "projected"], default="images")
    bo.add_argument("--out", type=Path, metavar="DIR", help="the runs' logs (default ./striking_both)")
    bo.add_argument("--json", type=Path, metavar="PATH")
    bo.add_argument("--workers", type=int)
    bo.add_argument("--scheduler", help="Dask scheduler address (default: local processes)")
    bo.set_defaults(func=cmd_both)
    from ttbot.striking import hit_duration
    hit_duration.add_parser(st)
