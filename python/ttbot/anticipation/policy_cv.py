"""Choosing the reaction policy's basis size K, RBF width sigma_s and ridge lambda on the
training set only, by k-fold cross validation over episodes grouped by rally (all episodes of a
rally in one fold, so that a rally's correlated balls never sit on both sides).

Per fold and grid point: the basis (standardisation, k-means centres) and LSPI (lspi.py) on the
training folds; the score is the greedy policy's success on the held-out folds
(policy_eval.greedy_success), averaged over every held-out (episode, repetition). The grid point
with the highest mean over the folds wins; ties go to the first in grid order (smaller K, then
narrower, then smaller ridge). Then :func:`select_and_fit` refits on the whole training set.

Grid (:class:`Grid`, defaults), 27 points: K in {25, 50, 100}; sigma_s = f x the median spacing
of the centres (rbf_basis.centre_spacing, so that the width follows K and the state's
dimension), f in {0.5, 1, 2}; lambda in {1e-7, 1e-5, 1e-3} (A~ is normalised by 1/L, so its
entries are means of products of RBFs, ~1e-2 and below: 1e-2 already biased the policy of
lspi_bench's toy problem by ~10 points). The centres depend only on K and the features only on
(K, sigma_s), so a fold costs 3 k-means and 9 feature builds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ttbot.anticipation import episodes as eps
from ttbot.anticipation import lspi, lstdq, policy_eval
from ttbot.anticipation.rbf_basis import RbfBasis, centre_spacing


@dataclass(frozen=True)
class Grid:
    K: tuple = (25, 50, 100)
    sigma_factor: tuple = (0.5, 1.0, 2.0)  # x centre_spacing
    ridge: tuple = (1e-7, 1e-5, 1e-3)


def fold_of_groups(groups: np.ndarray, folds: int, seed: int) -> np.ndarray:
    """Each episode's fold (E,): groups in a seeded random order, dealt round-robin."""
    groups = np.asarray(groups)
    uniq, inverse = np.unique(groups, return_inverse=True)
    if not 2 <= folds <= len(uniq):
        raise ValueError(f"{folds} folds need 2 <= folds <= the {len(uniq)} groups")
    fold = np.empty(len(uniq), np.int64)
    fold[np.random.default_rng(seed).permutation(len(uniq))] = np.arange(len(uniq)) % folds
    return fold[inverse]


def fit(episodes: Sequence[eps.Episode], K: int, sigma_factor: float, ridge: float, seed: int = 0,
        max_iter: int = lspi.DEFAULT_MAX_ITER):
    """(basis, LSPI result) on `episodes`, sigma_s = sigma_factor x the centres' spacing."""
    samples = eps.from_episodes(episodes)
    b = RbfBasis.fit(samples.table, K, 1.0, seed)
    basis = RbfBasis(b.offset, b.scale, b.centres, sigma_factor * centre_spacing(b.centres))
    return basis, lspi.lspi(basis, samples, ridge, max_iter=max_iter)


def cross_validate(episodes: Sequence[eps.Episode], groups: np.ndarray, grid: Grid = Grid(), folds: int = 5,
                   seed: int = 0, max_iter: int = lspi.DEFAULT_MAX_ITER) -> dict:
    eps.check_episodes(episodes)
    groups = np.asarray(groups)
    if groups.shape != (len(episodes),):
        raise ValueError(f"groups has shape {groups.shape}, there are {len(episodes)} episodes")
    fold = fold_of_groups(groups, folds, seed)
    points = [(k, f, r) for k in grid.K for f in grid.sigma_factor for r in grid.ridge]
    score = np.full((len(points), folds), np.nan)
    converged = np.zeros((len(points), folds), bool)
    for j in range(folds):
        train = [e for e, f in zip(episodes, fold) if f != j]
        test = [e for e, f in zip(episodes, fold) if f == j]
        samples = eps.from_episodes(train)
        for K in grid.K:
            b = RbfBasis.fit(samples.table, K, 1.0, seed)
            spacing = centre_spacing(b.centres)
            for factor in grid.sigma_factor:
                basis = RbfBasis(b.offset, b.scale, b.centres, factor * spacing)
                prep = lstdq.Prepared.build(basis, samples)
                for ridge in grid.ridge:
                    i = points.index((K, factor, ridge))
                    res = lspi.lspi(basis, samples, ridge, max_iter=max_iter, prepared=prep)
                    score[i, j] = policy_eval.greedy_success(basis, res.weights, test).mean()
                    converged[i, j] = res.converged
    mean = score.mean(1)
    best = int(np.argmax(mean))
    return {"protocol": f"{folds}-fold cross validation over {len(np.unique(groups))} groups (seed {seed}); "
                        "score: greedy success on the held-out folds",
            "points": [{"K": k, "sigma_factor": f, "ridge": r, "success": float(m), "per_fold": s.tolist(),
                        "converged_folds": int(c.sum())}
                       for (k, f, r), m, s, c in zip(points, mean, score, converged)],
            "best": {"K": points[best][0], "sigma_factor": points[best][1], "ridge": points[best][2],
                     "success": float(mean[best])}}


def select_and_fit(episodes: Sequence[eps.Episode], groups: np.ndarray, grid: Grid = Grid(), folds: int = 5,
                   seed: int = 0, max_iter: int = lspi.DEFAULT_MAX_ITER):
    """(basis, LSPI result, cross-validation report): the grid's best point refitted on every episode."""
    cv = cross_validate(episodes, groups, grid, folds, seed, max_iter)
    b = cv["best"]
    basis, res = fit(episodes, b["K"], b["sigma_factor"], b["ridge"], seed, max_iter)
    return basis, res, cv
