"""``ttbot gp``: fit, grow, evaluate and push the target predictor.

    ttbot gp fit DATA --out FILE [--budget B]       knowledge base -> model file
    ttbot gp update FILE DATA --out FILE [--set S]  grow a model with newly recorded strokes
    ttbot gp eval DATA [--json PATH] [--plot PNG]   Fig. 7, calibration, sparse vs exact
    ttbot gp push FILE                              into a running ttbot-rt (TT_MODEL_GP)
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import numpy as np

from ttbot import file_manifest, progress
from ttbot.anticipation import cross_validation as cv
from ttbot.anticipation import fit as gp_fit
from ttbot.anticipation import samples as smp
from ttbot.anticipation import sparse_vs_exact as sve
from ttbot.anticipation.target_model import TargetModel

logger = logging.getLogger(__name__)

MORE_STROKES_SET = "more_strokes"
HELD_OUT_SETS = ("test", "other_players")


def options(args) -> gp_fit.FitOptions:
    d = gp_fit.FitOptions()
    return gp_fit.FitOptions(budget=args.budget or d.budget, max_block=args.max_block or d.max_block,
                             n_opt=args.n_opt or d.n_opt, restarts=d.restarts if args.restarts is None else args.restarts, seed=args.seed,
                             inducing_iters=d.inducing_iters if args.inducing_iters is None else args.inducing_iters,
                             var_bins=d.var_bins if args.var_bins is None else args.var_bins,
                             var_folds=d.var_folds if args.var_folds is None else args.var_folds)


def cmd_fit(args) -> int:
    kb = cv.load_sets(args.data, ["knowledge_base"])["knowledge_base"]
    t0 = time.monotonic()
    s = smp.samples(kb)
    model = gp_fit.fit(s, options(args))
    with file_manifest.updating(args.out):  # OUT.manifest.json
        model.save(args.out)
    print(f"{args.out}: {model.n_strokes} strokes, {len(model.U)} samples, B = {model.n_inducing}, "
          f"{model.part.n_blocks} blocks (<= {model.axes[0].max_block}); fitted in {time.monotonic() - t0:.1f} s")
    return 0


def cmd_update(args) -> int:
    model = TargetModel.load(args.model)
    table = cv.load_sets(args.data, [args.set])[args.set]
    s = smp.samples(table)
    grown = gp_fit.update(model, s, refit=args.refit, opt=options(args))
    with file_manifest.updating(args.out):
        grown.save(args.out)
    print(f"{args.out}: {grown.n_strokes} strokes ({grown.n_strokes - model.n_strokes} new), {len(grown.U)} samples, "
          f"B = {grown.n_inducing}, {grown.part.n_blocks} blocks (<= {grown.axes[0].max_block})")
    return 0


def cmd_eval(args) -> int:
    opt = options(args)
    out: dict = {}
    if not args.skip_cv:
        with progress.bar(args.folds, "cross validation", unit="fold") as bar:
            out.update(cv.cross_validate(args.data, folds=args.folds, seed=args.seed, opt=opt, progress=bar.update))
        print(cv.format_curve(out))
    if not args.skip_sparse:
        sets = cv.load_sets(args.data, ["knowledge_base", *HELD_OUT_SETS])
        kb = smp.samples(sets["knowledge_base"])
        held = smp.stack([smp.samples(sets[n], smp.EVAL_TIMES) for n in HELD_OUT_SETS])
        model = gp_fit.fit(kb, opt)
        out["sparse_vs_exact"] = sve.budget_sweep(model, held, args.budgets, opt)
        scale = None
        try:
            more = smp.samples(cv.load_sets(args.data, [MORE_STROKES_SET])[MORE_STROKES_SET])
            scale = sve.scaling(model, more, held,
                                base_exact_query_us=out["sparse_vs_exact"]["exact_query_us"])
            out["scaling"] = scale
        except KeyError as e:
            logger.warning("no scaling figure: %s", e)
        print(sve.format_report(out["sparse_vs_exact"], scale))
    if args.json:
        from ttbot import atomic_io

        atomic_io.write_json(args.json, out)
    if args.plot and "x_error_cm" in out:
        from ttbot.anticipation import plot

        plot.figure7(out, args.plot)
        print(f"{args.plot}: Fig. 7")
    return 0


def cmd_push(args) -> int:
    """``ttbot gp push FILE``: ``ttbot model push gp FILE``."""
    from ttbot.cli import _cmd_model_push

    args.kind = "gp"
    return _cmd_model_push(args)


def add_parser(sub) -> None:
    g = sub.add_parser("gp", help="the GP target predictor: fit, update, eval, push").add_subparsers(
        dest="gp_command", required=True, metavar="GPCOMMAND")

    def fit_options(p):
        d = gp_fit.FitOptions()
        p.add_argument("--budget", type=int, metavar="B", help=f"global inducing inputs (default {d.budget})")
        p.add_argument("--max-block", type=int, help=f"most samples in a local block (default {d.max_block})")
        p.add_argument("--n-opt", type=int, help=f"samples of the hyperparameter fit (default {d.n_opt})")
        p.add_argument("--restarts", type=int,
                       help=f"random L-BFGS-B starts per axis, besides two fixed ones (default {d.restarts})")
        p.add_argument("--inducing-iters", type=int,
                       help=f"L-BFGS-B iterations on the inducing inputs, 0: k-means centres (default {d.inducing_iters})")
        p.add_argument("--seed", type=int, default=0)
        p.add_argument("--var-bins", type=int, help=f"phase bins of the variance calibration (default {d.var_bins})")
        p.add_argument("--var-folds", type=int,
                       help=f"cross-fitting folds of the variance calibration, 0: none (default {d.var_folds})")

    f = g.add_parser("fit", help="fit the predictor on a data set's knowledge base")
    f.add_argument("data", type=Path, metavar="DATA", help="a `ttbot dataset build` directory")
    f.add_argument("--out", type=Path, required=True, metavar="FILE")
    fit_options(f)
    f.set_defaults(func=cmd_fit)

    u = g.add_parser("update", help="grow a model with newly recorded strokes, within its budget")
    u.add_argument("model", type=Path, metavar="FILE")
    u.add_argument("data", type=Path, metavar="DATA")
    u.add_argument("--set", default=MORE_STROKES_SET, help=f"the set of new strokes (default {MORE_STROKES_SET})")
    u.add_argument("--out", type=Path, required=True, metavar="FILE")
    u.add_argument("--refit", action="store_true", help="re-optimise the hyperparameters on all samples' subset")
    fit_options(u)
    u.set_defaults(func=cmd_update)

    e = g.add_parser("eval", help="Fig. 7 (cross validation), calibration, sparse vs exact")
    e.add_argument("data", type=Path, metavar="DATA")
    e.add_argument("--json", type=Path, metavar="PATH")
    e.add_argument("--plot", type=Path, metavar="PNG")
    e.add_argument("--folds", type=int, default=10)
    e.add_argument("--budgets", type=int, nargs="+", default=[50, 100, 200, 400, 800, 1600])
    e.add_argument("--skip-sparse", action="store_true", help="only the cross validation")
    e.add_argument("--skip-cv", action="store_true", help="only sparse vs exact")
    fit_options(e)
    e.set_defaults(func=cmd_eval)

    p = g.add_parser("push", help="push a model file to a running ttbot-rt (TT_MODEL_GP)")
    p.add_argument("file", type=Path, metavar="FILE")
    p.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0",
                   help="LCM URL of the running ttbot-rt (default: its default config's)")
    p.add_argument("--version", type=int, help="model version (default: wall-clock microseconds)")
    p.add_argument("--timeout", type=float, default=5.0)
    p.set_defaults(func=cmd_push)
