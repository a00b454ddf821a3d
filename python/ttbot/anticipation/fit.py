"""Fitting the target predictor from a knowledge base, and growing it with new strokes.

``fit``: samples of every stroke at the training instants (samples.py) -> standardise the inputs
-> each axis's hyperparameters by maximum marginal likelihood of the exact GP (exact_gp.optimise)
on a seeded random subset of `n_opt` samples (the exact likelihood of all samples is cubic in
their number; see _subset) -> the partition (inducing inputs and blocks, sparse_gp.partition) in the inputs scaled by
the axes' geometric-mean length scales -> the inducing inputs moved to maximise Titsias's
variational bound (inducing.py) -> the PIC predictor of each axis -> the phase-dependent variance
calibration (calibration.py; beyond the paper).

``update``: the new strokes' samples join the knowledge base. The standardisation, the
hyperparameters and the B inducing inputs stay; each new sample joins its nearest block and
blocks that outgrow the bound are halved, so a prediction costs the same however many strokes
the knowledge base holds (the budget). The variance calibration is kept as it was. ``refit=True``
re-optimises the hyperparameters too, and drops the calibration (its scales were measured
against the old ones).
"""

from __future__ import annotations

import logging
import os
import time
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ttbot.anticipation import calibration, exact_gp, inducing
from ttbot.anticipation.kernel import Standardiser
from ttbot.anticipation.samples import Samples
from ttbot.anticipation.sparse_gp import DEFAULT_JITTER, Partition, partition
from ttbot.anticipation.target_model import TargetModel

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class FitOptions:
    budget: int = 100  # B, global inducing inputs
    max_block: int = 64  # most samples in a local block
    n_opt: int = 1000  # samples of the hyperparameter fit
    restarts: int = 1  # random L-BFGS-B starts per axis, besides the default and the phase-local one
    workers: int = 0  # processes of the hyperparameter search (0: one per core)
    seed: int = 0
    jitter: float = DEFAULT_JITTER
    inducing_iters: int = 25  # L-BFGS-B iterations on the inducing inputs (inducing.py); 0: k-means centres
    var_bins: int = 8  # phase bins of the variance calibration (calibration.py)
    var_folds: int = 5  # its cross-fitting folds; 0, or fewer than 2 strokes per fold: no calibration


def _subset(n: int, k: int, seed: int) -> np.ndarray:
    """Rows for the hyperparameter fit: k of the n samples at random (seeded). Samples of one
    stroke share their target, so two of them are not independent as the likelihood assumes;
    a subset of one instant per stroke was tried and chose worse X hyperparameters (on a split
    of the knowledge base: 28-30 cm mean |X error| 0.2-0.16 s before the hit against 20-21 cm),
    and the length scales' lower bound (exact_gp.LOG_LENGTH_BOUNDS) keeps the fit from
    explaining the shared part by a kernel narrower than the instants' spacing."""
    rng = np.random.default_rng(seed)
    return np.sort(rng.choice(n, size=min(k, n), replace=False))


def _phase_local_starts(d: int, y_var: float):
    """A start where the last input (the time since the swing start) has a short length scale:
    the model then compares observations at the same phase of the stroke, as a per-time
    predictor would; the likelihood decides whether that is better."""
    theta = np.r_[np.zeros(d), np.log(y_var), np.log(0.1 * y_var)]
    theta[d - 1] = np.log(0.2)
    return [theta]


def hyperparameters(U: np.ndarray, Y: np.ndarray, opt: FitOptions):
    """Both axes' hyperparameters, fitted on the same subset (_subset). Every start of both axes
    is one job of one search, so the two cores share the work (exact_gp.search)."""
    rows = _subset(len(U), opt.n_opt, opt.seed)
    jobs = []
    for a in range(2):
        y = Y[rows, a]
        jobs.append(exact_gp.jobs_for(U[rows], y - y.mean(), restarts=opt.restarts, seed=opt.seed + a,
                                      starts=_phase_local_starts(U.shape[1], float(np.var(y)))))
    t0 = time.monotonic()
    found = exact_gp.search(jobs, opt.workers or os.cpu_count() or 1)
    for a, (h, runs) in enumerate(found):
        logger.info("axis %s: l = %s, s2 = %.3g, sigma2 = %.3g (log p per start %s)", "XZ"[a],
                    np.array2string(h.length_scale, precision=2), h.signal_var, h.noise_var,
                    " ".join(f"{v:.1f}" for v, _, _ in runs))
    logger.info("hyperparameters: %d L-BFGS-B runs in %.1f s", sum(len(j) for j in jobs), time.monotonic() - t0)
    return tuple(h for h, _ in found)


def block_scale(hypers) -> np.ndarray:
    return np.sqrt(hypers[0].length_scale * hypers[1].length_scale)


def sparse_partition(U: np.ndarray, Y: np.ndarray, y_mean: np.ndarray, hypers, opt: FitOptions,
                     budget: Optional[int] = None) -> Partition:
    """The blocks and the inducing inputs of the standardised samples U: k-means (sparse_gp.partition),
    then the inducing inputs moved by Titsias's bound (inducing.py). `budget`: B, if not opt's."""
    part = partition(U, opt.budget if budget is None else budget, opt.max_block, block_scale(hypers), opt.seed)
    if len(part.inducing) >= len(U):  # B = N: the inducing inputs are the samples, nothing to move
        return part
    Z = inducing.optimise(part.inducing, U, Y, y_mean, hypers, opt.jitter, opt.inducing_iters)
    return Partition(Z, part.block_of, part.centers, part.scale, part.max_block)


def fit(s: Samples, opt: FitOptions = FitOptions(), hypers: Optional[tuple] = None) -> TargetModel:
    """The target model of the samples `s` (`hypers`: given, instead of fitted)."""
    calibration.check_options(opt.var_folds, opt.var_bins)  # before the long part
    if len(s) < 2:
        raise ValueError(f"need at least 2 training samples, got {len(s)}")
    st = Standardiser.fit(s.X)
    U = st(s.X)
    if hypers is None:
        hypers = hyperparameters(U, s.Y, opt)
    y_mean = s.Y.mean(0)

    part = sparse_partition(U, s.Y, y_mean, hypers, opt)
    Z = part.inducing

    def pic(rows, n_strokes=0):
        """The model of these sample rows (all of them, or a calibration fold's): their own blocks,
        and the inducing inputs found on all the samples, which like the hyperparameters belong
        to the fit (a fold's model does not search them again: 5 searches would double the time)."""
        if len(rows) == len(U):
            p = part
        else:  # a fold: its own blocks; the fit's inducing inputs unless B covers the fold's samples
            p = partition(U[rows], opt.budget, opt.max_block, block_scale(hypers), opt.seed,
                          inducing=Z if len(Z) < len(rows) else None)
        return TargetModel(st, p, U[rows], s.Y[rows], y_mean, tuple(hypers), opt.jitter, n_strokes)

    model = pic(np.arange(len(s)), int(len(np.unique(s.stroke))))
    if opt.var_folds and model.n_strokes < 2 * opt.var_folds:
        logger.warning("no variance calibration: %d strokes, it needs at least %d (2 per fold)", model.n_strokes,
                       2 * opt.var_folds)
    elif opt.var_folds:
        t0 = time.monotonic()
        model.calibration = calibration.fit(model, s, pic, opt.var_folds, opt.var_bins, opt.seed)
        logger.info("variance calibration: %d bins, scales X %s, Z %s (%.1f s)", model.calibration.n_bins,
                    np.array2string(model.calibration.scale[0], precision=2),
                    np.array2string(model.calibration.scale[1], precision=2), time.monotonic() - t0)
    return model


def update(model: TargetModel, s: Samples, refit: bool = False, opt: FitOptions = FitOptions()) -> TargetModel:
    """The model with the samples `s` added (module doc)."""
    U_new = model.standardiser(s.X)
    U_all = np.vstack([model.U, U_new])
    Y_all = np.vstack([model.Y, s.Y])
    hypers = hyperparameters(U_all, Y_all, opt) if refit else model.hypers
    part = model.part.grow(U_all)
    # The calibration's scales are residuals over the old hyperparameters' variances: kept as they
    # are when those stay, dropped when they are refitted (the old samples' times before the hit,
    # which a new calibration needs, are not in the model).
    cal = None if refit else model.calibration
    if refit and model.calibration is not None:
        logger.warning("--refit: the variance calibration is dropped (fit the model again to have one)")
    return TargetModel(model.standardiser, part, U_all, Y_all, model.y_mean, tuple(hypers), model.jitter,
                       model.n_strokes + int(len(np.unique(s.stroke))), calibration=cal)
