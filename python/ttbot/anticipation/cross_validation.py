"""The anticipation paper's Fig. 7 and the predictor's calibration, by k-fold cross validation.

The pool is the knowledge base plus the other players' strokes (every usable stroke of the
``other_players`` set), as the paper validates "on a larger set with several players". Folds
are by stroke (all instants of a stroke in one fold; seeded permutation). Leave-one-out would
mean one fit per stroke (~760 fits, each with its hyperparameter search): 10-fold is used.

Per fold, everything is learned from the training folds only — the GP (hyperparameters, inducing
inputs, blocks: fit.fit), and, per time, the ridge reference of ``ttbot dataset cues`` with its
constant variance (the residual variance on the training folds at that time). Each held-out
stroke is then predicted at every time of samples.EVAL_TIMES (0.4 s to 0 s before the hit,
every 1/60 s). Reported per time:

- x_error_cm, z_error_cm: mean |prediction - true hitting point| of the GP;
- ridge_x_error_cm, ridge_z_error_cm: the same of the ridge;
- middle_pose_x_error_cm: mean |X| (the distance from the middle preparation pose, X = 0);
- coverage_95 (X), coverage_95_z: share of targets within mean +- 1.96 sd, and its Wilson 95 %
  interval over the held-out strokes (coverage_95_interval, coverage_95_z_interval);
- nlpd, ridge_nlpd: mean negative log predictive density per axis (X and Z averaged) [nats];
- ridge_est_time_x_error_cm, pooled_ridge_x_error_cm (and _z_): the references that, like the GP,
  are not told the time to the hit (timing_references.py).
"""

from __future__ import annotations

import logging
from typing import Callable, Dict, List, Optional, Sequence

import numpy as np

from ttbot.anticipation import fit as gp_fit
from ttbot.anticipation import samples as smp
from ttbot.anticipation import timing_references
from ttbot.dataset import loader
from ttbot.dataset import table as tbl

logger = logging.getLogger(__name__)

Z95 = 1.959963984540054
POOL_SETS = ("knowledge_base", "other_players")


def load_sets(directory, names: Sequence[str]) -> Dict[str, tbl.Table]:
    """The named sets; a missing one is an error naming every set that is missing."""
    from ttbot.dataset import manifest as mf

    try:
        m = mf.read(directory)
    except FileNotFoundError:
        raise FileNotFoundError(f"{directory}: no data set here (no manifest.json); build one with "
                                f"`ttbot dataset build --out {directory}`") from None
    missing = [n for n in names if n not in m["sets"]]
    if missing:
        raise KeyError(f"{directory}: missing set{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                       f"(has: {', '.join(m['sets']) or 'none'}); run `ttbot dataset build --out {directory}`")
    return {n: loader.load_set(directory, n) for n in names}


def pool(directory):
    """(tables in pool order, stroke offset per table, stroke player per pooled stroke)."""
    sets = load_sets(directory, POOL_SETS)
    tables = [sets[n] for n in POOL_SETS]
    offsets = np.cumsum([0] + [tbl.n_rows(t, "stroke") for t in tables])[:-1]
    players = np.concatenate([t["stroke_player"].astype(str) for t in tables])
    return tables, offsets, players


def _gauss_nlpd(err: np.ndarray, var: np.ndarray) -> np.ndarray:
    return 0.5 * np.log(2 * np.pi * var) + 0.5 * err ** 2 / var


def cross_validate(directory, folds: int = 10, seed: int = 0, opt: gp_fit.FitOptions = gp_fit.FitOptions(),
                   times: Sequence[float] = smp.EVAL_TIMES, progress: Optional[Callable[[int], None]] = None) -> dict:
    tables, offsets, players = pool(directory)
    train_all = smp.stack([smp.samples(t, smp.TRAIN_TIMES, stroke_offset=o) for t, o in zip(tables, offsets)])
    n_strokes = len(players)
    fold_of = np.empty(n_strokes, dtype=np.int64)
    fold_of[np.random.default_rng(seed).permutation(n_strokes)] = np.arange(n_strokes) % folds
    # Per time: features and targets of every pooled stroke (NaN rows: no observation yet).
    per_time = []
    since = [smp.swing_since(tb) for tb in tables]
    for t in times:
        F = np.concatenate([smp.features(tb, t, since=sn) for tb, sn in zip(tables, since)])
        Y = np.concatenate([tb["stroke_true_hit"][:, 1:3].astype(float) for tb in tables])
        per_time.append((F, Y))
    shape = (len(times), n_strokes, 2)
    mean, var = np.full(shape, np.nan), np.full(shape, np.nan)
    rmean, rvar = np.full(shape, np.nan), np.full(shape, np.nan)
    emean, pmean = np.full(shape, np.nan), np.full(shape, np.nan)  # timing_references
    for f in range(folds):
        train_strokes = np.flatnonzero(fold_of != f)
        test = np.flatnonzero(fold_of == f)
        model = gp_fit.fit(train_all.take(np.isin(train_all.stroke, train_strokes)), opt)
        refs = timing_references.fit([F for F, _ in per_time], per_time[0][1], times, train_strokes)
        for i, (F, Y) in enumerate(per_time):
            X = F[:, :15]  # the ridge's inputs: loader.FEATURES (an instant with these has an observation)
            ok_tr = train_strokes[np.isfinite(X[train_strokes]).all(1)]
            ok_te = test[np.isfinite(X[test]).all(1)]
            if len(ok_te) == 0:
                continue
            mean[i, ok_te], var[i, ok_te] = model.predict(F[ok_te])  # the prior before a swing is seen
            ridge = refs.per_time[i]  # the reference: cues.ridge_fit on this time's training instants (ok_tr)
            rmean[i, ok_te] = ridge(X[ok_te])
            rvar[i, ok_te] = (ridge(X[ok_tr]) - Y[ok_tr]).var(0)
            emean[i, ok_te], pmean[i, ok_te], _ = refs.predict(F[ok_te])
        logger.info("fold %d/%d: %d held-out strokes", f + 1, folds, len(test))
        if progress:
            progress(1)
    Y = np.stack([y for _, y in per_time])  # (times, strokes, 2)
    out = summarise(times, Y, mean, var, rmean, rvar, players, folds, seed, opt)
    ok = np.isfinite(mean[..., 0])
    for key, m in (("ridge_est_time", emean), ("pooled_ridge", pmean)):
        e = np.abs(m - Y)
        out[f"{key}_x_error_cm"] = [100 * v for v in _curve(e[..., 0], ok)]
        out[f"{key}_z_error_cm"] = [100 * v for v in _curve(e[..., 1], ok)]
    return out


def wilson95(k: int, n: int):
    """Wilson score 95 % interval of a rate of k in n."""
    if n == 0:
        return [float("nan"), float("nan")]
    p, z2 = k / n, Z95 ** 2
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = Z95 * np.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return [float(centre - half), float(centre + half)]


def _curve(values: np.ndarray, ok: np.ndarray) -> List[float]:
    return [float(np.mean(v[o])) if o.any() else float("nan") for v, o in zip(values, ok)]


def summarise(times, Y, mean, var, rmean, rvar, players, folds, seed, opt) -> dict:
    ok = np.isfinite(mean[..., 0])
    err, rerr = np.abs(mean - Y), np.abs(rmean - Y)
    inside = err <= Z95 * np.sqrt(var)
    nlpd = _gauss_nlpd(mean - Y, var).mean(-1)
    rnlpd = _gauss_nlpd(rmean - Y, rvar).mean(-1)
    out = {
        "protocol": f"{folds}-fold cross validation by stroke over knowledge_base + other_players (seed {seed}); "
                    f"GP and ridge learned on the training folds only",
        "options": {k: getattr(opt, k) for k in ("budget", "max_block", "n_opt", "restarts", "inducing_iters", "seed",
                                                 "jitter", "var_bins", "var_folds")},
        "t_before_hit_s": [float(t) for t in times],
        "strokes": [int(o.sum()) for o in ok],
        "x_error_cm": [100 * v for v in _curve(err[..., 0], ok)],
        "z_error_cm": [100 * v for v in _curve(err[..., 1], ok)],
        "ridge_x_error_cm": [100 * v for v in _curve(rerr[..., 0], ok)],
        "ridge_z_error_cm": [100 * v for v in _curve(rerr[..., 1], ok)],
        "middle_pose_x_error_cm": [100 * v for v in _curve(np.abs(Y[..., 0]), ok)],
        "coverage_95": _curve(inside[..., 0], ok),
        "coverage_95_z": _curve(inside[..., 1], ok),
        "coverage_95_interval": [wilson95(int(i[o, 0].sum()), int(o.sum())) for i, o in zip(inside, ok)],
        "coverage_95_z_interval": [wilson95(int(i[o, 1].sum()), int(o.sum())) for i, o in zip(inside, ok)],
        "nlpd": _curve(nlpd, ok),
        "ridge_nlpd": _curve(rnlpd, ok),
        "nlpd_overall": float(nlpd[ok].mean()),
        "ridge_nlpd_overall": float(rnlpd[ok].mean()),
    }
    out["by_player"] = {}
    for p in sorted(set(players)):
        sel = ok & (players == p)[None, :]
        out["by_player"][p] = {"strokes": int((players == p).sum()),
                               "x_error_cm": [100 * v for v in _curve(err[..., 0], sel)],
                               "ridge_x_error_cm": [100 * v for v in _curve(rerr[..., 0], sel)]}
    return out


def format_curve(r: dict) -> str:
    lines = [r["protocol"],
             " t before hit [s]  GP |X| [cm]  ridge |X| [cm]  GP/ridge  middle pose [cm]  GP |Z| [cm]  ridge |Z|"
             "  cover95 X  cover95 Z   NLPD  ridge NLPD"]
    for i, t in enumerate(r["t_before_hit_s"]):
        lines.append(f"{t:>17.3f}  {r['x_error_cm'][i]:>11.2f}  {r['ridge_x_error_cm'][i]:>14.2f}"
                     f"  {r['x_error_cm'][i] / r['ridge_x_error_cm'][i]:>8.2f}  {r['middle_pose_x_error_cm'][i]:>16.2f}"
                     f"  {r['z_error_cm'][i]:>11.2f}  {r['ridge_z_error_cm'][i]:>9.2f}  {r['coverage_95'][i]:>9.3f}"
                     f"  {r['coverage_95_z'][i]:>9.3f}  {r['nlpd'][i]:>5.2f}  {r['ridge_nlpd'][i]:>10.2f}")
    lines.append(f"NLPD over all times: GP {r['nlpd_overall']:.3f}, ridge {r['ridge_nlpd_overall']:.3f} nats per axis")
    if "ridge_est_time_x_error_cm" in r:  # runs before timing_references lack them
        lines.append(" references not told the time to the hit: t [s], |X| [cm] of the ridge at the estimated time,"
                     " GP / it, the pooled ridge, GP / it")
        for i, t in enumerate(r["t_before_hit_s"]):
            e, p = r["ridge_est_time_x_error_cm"][i], r["pooled_ridge_x_error_cm"][i]
            lines.append(f"{t:>17.3f}  {e:>11.2f}  {r['x_error_cm'][i] / e:>5.2f}  {p:>11.2f}  {r['x_error_cm'][i] / p:>5.2f}")
    return "\n".join(lines)
