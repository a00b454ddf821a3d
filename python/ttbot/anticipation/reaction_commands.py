"""``ttbot anticipation``: the reaction half of the anticipation paper (which pose, and when).

    ttbot anticipation outcomes DATA --out DIR [--reps 5] [--step 2] [--quick] [--scheduler ADDRESS]
        every preparation pose x reaction time of every incoming ball of the train, test and
        other players' sets, simulated (anticipation/outcomes.py)
    ttbot anticipation learn DATA --out POLICY [--outcomes DIR] [--gp MODEL] [--json PATH] [--folds N] [--centres K ...]
        LSPI (Algorithm 1) on the training set's episodes, its basis chosen by cross validation
        on the training set (policy_cv.py); writes a policy_model_t file
    ttbot anticipation table DATA [--outcomes DIR] [--gp MODEL] [--policy POLICY] [--json PATH] [--plot PNG]
        the paper's table, Fig. 6 and Fig. 8 (reaction_table.py)

    ttbot anticipation online DATA --player P --duration S [--epsilon E] [--seeds S ...] [--policy POLICY] [--out DIR]
        online LSTD-Q (Algorithm 2) in ttbot-rt's rallies, and the same seeds with the policy frozen
        (online_play.py)

    ttbot anticipation play DATA [--player A] [--duration 300] [--seeds 1] [--vision images] [--json PATH]
        the learned policy with the GP in ttbot-rt's rallies against the fixed middle pose, same seeds
        (in_play.py)

Defaults: --outcomes DATA/outcomes, --gp DATA/gp.model, --policy DATA/policy.model.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path

import numpy as np

from ttbot import file_manifest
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


def load_set_episodes(data: Path, outcomes: Path, gp: Path, sets):
    from ttbot.anticipation import cross_validation as cv
    from ttbot.anticipation import mdp_states
    from ttbot.anticipation.target_model import TargetModel

    model = TargetModel.load(gp)
    tables = cv.load_sets(data, list(sets))
    return {name: mdp_states.set_episodes(t, oc.load_set(outcomes, name, t), model) for name, t in tables.items()}


def _default_centres():
    """The default grid's centre counts (policy_cv.Grid), read when the parser is built."""
    from ttbot.anticipation.policy_cv import Grid

    return Grid.K


def _paths(args):
    """(outcomes, gp, policy) with the DATA/ defaults (the policy only for commands that take one)."""
    out = args.outcomes or args.data / "outcomes"
    gp = args.gp or args.data / "gp.model"
    policy = getattr(args, "policy", None) or args.data / "policy.model"
    return out, gp, policy


def cmd_learn(args) -> int:

    from ttbot.anticipation import mdp_states, policy_cv
    from ttbot.anticipation.episodes import from_episodes
    from ttbot.anticipation.policy_model import PolicyModel
    from ttbot.dataset import table as tbl

    outcomes, gp, _ = _paths(args)
    train = load_set_episodes(args.data, outcomes, gp, ["train"])["train"]
    t0 = time.monotonic()
    if any(k < 1 for k in args.centres):
        raise ValueError(f"--centres: {args.centres}, each K must be >= 1")
    grid = policy_cv.Grid(K=tuple(args.centres))
    report = policy_cv.cross_validate(train.episodes, train.rally, grid=grid, folds=args.folds, seed=args.seed)
    t1 = time.monotonic()
    best = report["best"]
    basis, res = policy_cv.fit(train.episodes, best["K"], best["sigma_factor"], best["ridge"], args.seed)
    lspi_s = time.monotonic() - t1  # LSPI to convergence on the training samples (with its basis)
    wall = time.monotonic() - t0
    samples = from_episodes(train.episodes)
    policy = PolicyModel(np.asarray(mdp_states.STATE_INDEX), basis, res.weights, 0.0, len(samples))
    with file_manifest.updating(args.out):  # OUT.manifest.json
        policy.save(args.out)
    summary = {"policy": str(args.out), "episodes": len(train), "samples": len(samples),
               "state": [mdp_states.STATE_NAMES[i] for i in mdp_states.STATE_INDEX],
               "K": basis.K, "sigma_s": basis.sigma, "ridge": report["best"]["ridge"],
               "iterations": res.iterations, "delta": res.delta, "converged": res.converged,
               "tolerance": policy_cv.lspi.DEFAULT_TOL, "max_iterations": policy_cv.lspi.DEFAULT_MAX_ITER,
               "policy_changes": res.policy_changes, "lspi_s": lspi_s, "cv_and_fit_s": wall,
               "train_greedy_success": float(policy_cv.policy_eval.greedy_success(basis, res.weights, train.episodes).mean()),
               "cross_validation": report}
    print(f"{args.out}: LSPI on {len(samples)} samples of {len(train)} training balls; K = {basis.K}, "
          f"sigma_s = {basis.sigma:.3g}, ridge = {report['best']['ridge']:g} (cross validation: "
          f"{report['best']['success']:.3f}); {res.iterations} iterations, |w - w'| = {res.delta:.2e} "
          f"({'converged' if res.converged else 'NOT converged'}, tol {policy_cv.lspi.DEFAULT_TOL:g}, "
          f"cap {policy_cv.lspi.DEFAULT_MAX_ITER}); LSPI {lspi_s:.1f} s, with the cross validation {wall:.1f} s")
    if args.json:
        tbl.write_json(args.json, summary)
    return 0 if res.converged else 1


def cmd_table(args) -> int:

    from ttbot.anticipation import reaction_table as rt
    from ttbot.anticipation.policy_model import PolicyModel
    from ttbot.dataset import table as tbl

    outcomes, gp, policy_file = _paths(args)
    policy = PolicyModel.load(policy_file)
    sets = load_set_episodes(args.data, outcomes, gp, ["train", "test", "other_players"])
    r = rt.table(sets["train"], sets["test"], sets["other_players"], policy)
    names = {"fixed": "best fixed pose, best time", "prediction": "pose from the prediction, best time",
             "learned": "learned policy (LSPI)", "oracle": "pose of the true hitting point, best time",
             "other_fixed": "other players: best fixed pose", "other_learned": "other players: learned policy"}
    print(f"{'row':<42}{'success':>9}  95 % interval (bootstrap over rallies)   n")
    for k, v in r["rows"].items():
        extra = "".join(f"  {a}={v[a]}" for a in ("pose", "tau_s") if a in v)
        print(f"{names[k]:<42}{100 * v['success']:8.1f}%  [{100 * v['ci95'][0]:.1f}, {100 * v['ci95'][1]:.1f}]"
              f"   {v['n']} balls x {v['repetitions']}{extra}")
    if args.json:
        tbl.write_json(args.json, r)
    if args.plot:
        from ttbot.anticipation import reaction_plot

        reaction_plot.figures(r, args.plot)
        print(f"figures: {args.plot}")
    return 0


def cmd_online(args) -> int:
    """One seed: OUT/online.json, OUT/frozen.json, OUT/learning_curve.{json,png}. Several seeds:
    each seed's runs in OUT/seed_<S>/ and, in OUT/learning_curve.json, each seed's comparison
    (`per_seed`) and the last balls of all seeds pooled (`pooled`, online_play.pooled)."""
    from ttbot.anticipation import online_play as op
    from ttbot.dataset import table as tbl

    outcomes, gp, policy_file = _paths(args)
    seeds = list(dict.fromkeys(args.seeds))  # in order, each once
    t0 = time.monotonic()
    runs, per_seed, timings = [], [], {}
    for seed in seeds:
        out = args.out if len(seeds) == 1 else args.out / f"seed_{seed}"
        base = dict(player=args.player, duration_s=args.duration, policy=policy_file, gp=gp,
                    data=args.data, outcomes=outcomes, out=out, epsilon=args.epsilon, seed=seed,
                    vision=args.vision, lspi_every=args.lspi_every)
        online = op.run(op.OnlineRun(**base))
        frozen = op.run(op.OnlineRun(**base, frozen=True))
        c = dict(op.compare(online, frozen), seed=seed, lspi_runs=online["lspi_runs"])
        runs.append({"seed": seed, "online": online, "frozen": frozen})
        per_seed.append(c)
        timings[str(seed)] = online["timings"]
        for name in ("online", "frozen"):
            v = c[name]
            print(f"seed {seed} {name:>7}: {v['balls']} balls, returned {100 * v['success']:.1f} %; last {c['last']}: "
                  f"{100 * v['last_success']:.1f} % [{100 * v['last_ci95'][0]:.1f}, {100 * v['last_ci95'][1]:.1f}]")
        t = online["timings"]
        print(f"seed {seed}: online - frozen over the last {c['last']} balls: {c['difference_points']:+.1f} points; "
              f"update + solve {t['update_ms_p50']:.2f} ms median per ball; pushes {t['pushes']['sent']} sent, "
              f"{t['pushes']['accepted']} accepted, {t['pushes']['refused']} refused")
    if len(seeds) == 1:
        result = per_seed[0]
        timings = dict(timings[str(seeds[0])], wall_s=time.monotonic() - t0)
    else:
        result = {"per_seed": per_seed, "pooled": op.pooled(runs)}
        timings = {"per_seed": timings, "wall_s": time.monotonic() - t0}
        pl = result["pooled"]
        if "difference_points" in pl:
            lo, hi = pl["difference_ci95_points"]
            print(f"seeds {', '.join(map(str, seeds))} pooled, the last {pl['last']} balls of each: online "
                  f"{pl['online']['returned']}/{pl['online']['balls']}, frozen {pl['frozen']['returned']}/"
                  f"{pl['frozen']['balls']}: {pl['difference_points']:+.1f} points [{lo:+.1f}, {hi:+.1f}]")
    # The wall clock's figures beside the result (a rerun's result is byte-identical: online_play.py).
    tbl.write_json(tbl.timings_path(args.out / "learning_curve.json"), timings)
    # The results in OUT/manifest.json: the runs' summaries, the curve and its figure.
    names = ["online.json", "frozen.json"] if len(seeds) == 1 else [
        f"seed_{s}/{n}" for s in seeds for n in ("online.json", "frozen.json")]
    results = [args.out / n for n in names + ["learning_curve.json", "learning_curve.png"]]
    with file_manifest.updating(args.out, results):
        tbl.write_json(args.out / "learning_curve.json", result)
        op.plot_runs(runs, args.out / "learning_curve.png")  # one seed: no seed in the legend
    print(f"{args.out}/learning_curve.json, {args.out}/learning_curve.png")
    return 0


def cmd_play(args) -> int:

    from ttbot.anticipation import in_play
    from ttbot.dataset import table as tbl

    _, gp, policy_file = _paths(args)
    s = in_play.PlaySettings(player=args.player, duration_s=args.duration, seeds=tuple(args.seeds), vision=args.vision)
    r, timings = in_play.play(s, policy_file, gp, args.out)
    for name, v in r["rows"].items():
        print(f"{name:>13}: returned {v['returned']} of {v['balls']} incoming balls = {100 * v['rate']:.1f} % "
              f"[{100 * v['ci95'][0]:.1f}, {100 * v['ci95'][1]:.1f}]  ({timings['wall_s'][name]:.0f} s wall)")
    d = r["difference"]
    print(f"learned - fixed middle: {d['points']:+.1f} points [{d['ci95_points'][0]:+.1f}, {d['ci95_points'][1]:+.1f}]")
    if args.json:
        # The wall times beside the result (not in it: a rerun's result is byte-identical), and the
        # result in its manifest (JSON.manifest.json).
        j = Path(args.json)
        tbl.write_json(tbl.timings_path(j), timings)
        with file_manifest.updating(j):
            tbl.write_json(j, r)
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

    def inputs(p):
        p.add_argument("data", type=Path, metavar="DATA", help="a `ttbot dataset build` directory")
        p.add_argument("--outcomes", type=Path, metavar="DIR", help="`ttbot anticipation outcomes` output (DATA/outcomes)")
        p.add_argument("--gp", type=Path, metavar="MODEL", help="the target predictor (`ttbot gp fit`; DATA/gp.model)")
        p.add_argument("--json", type=Path, metavar="PATH")

    le = a.add_parser("learn", help="LSPI on the training set's outcome episodes -> a policy_model_t file")
    inputs(le)
    le.add_argument("--out", type=Path, required=True, metavar="POLICY")
    le.add_argument("--folds", type=int, default=5, help="cross validation folds over rallies (default 5)")
    le.add_argument("--seed", type=int, default=0)
    le.add_argument("--centres", type=int, nargs="+", default=list(_default_centres()), metavar="K",
                    help="the RBF centre counts the cross validation chooses among (default 25 50 100); "
                         "each fold needs at least K distinct training states")
    le.set_defaults(func=cmd_learn)
    ta = a.add_parser("table", help="the paper's table, Fig. 6 and Fig. 8 from the outcome tables")
    inputs(ta)
    ta.add_argument("--policy", type=Path, metavar="POLICY", help="`ttbot anticipation learn` output (DATA/policy.model)")
    ta.add_argument("--plot", type=Path, metavar="PNG", help="Fig. 6 and Fig. 8 and the table's rows")
    ta.set_defaults(func=cmd_table)
    on = a.add_parser("online", help="online LSTD-Q (Algorithm 2) in ttbot-rt's rallies, against the frozen policy")
    inputs(on)
    on.add_argument("--player", required=True, help="the opponent's profile (A..E)")
    on.add_argument("--duration", type=float, required=True, metavar="S", help="simulated seconds of each run")
    on.add_argument("--epsilon", type=float, default=0.05, help="exploration of the online run (default 0.05)")
    on.add_argument("--policy", type=Path, metavar="POLICY", help="the starting policy (DATA/policy.model)")
    on.add_argument("--out", type=Path, default=Path("out/online"), metavar="DIR")
    on.add_argument("--seeds", type=int, nargs="+", default=[1],
                    help="ttbot-rt seeds: an online and a frozen run each; several are pooled (default 1)")
    on.add_argument("--vision", choices=["projected", "images"], default="projected")
    on.add_argument("--lspi-every", type=int, default=50, help="re-run LSPI on the grown D every N balls")
    on.set_defaults(func=cmd_online)
    pl = a.add_parser("play", help="the learned policy in ttbot-rt's rallies against the fixed middle pose")
    inputs(pl)
    pl.add_argument("--policy", type=Path, metavar="POLICY", help="`ttbot anticipation learn` output (DATA/policy.model)")
    pl.add_argument("--player", default="A")
    pl.add_argument("--duration", type=float, default=300.0, metavar="S", help="simulated seconds per run (default 300)")
    pl.add_argument("--seeds", type=int, nargs="+", default=[1])
    pl.add_argument("--vision", choices=["projected", "images"], default="images",
                    help="perception on rendered images (default) or the fast vision modes")
    pl.add_argument("--out", type=Path, default=Path("out/play"), metavar="DIR", help="the runs' logs")
    pl.set_defaults(func=cmd_play)
