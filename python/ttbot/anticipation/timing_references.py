"""Fig. 7's references that, like the GP, are not told the time to the hit.

The issue's reference (``ttbot dataset cues``) is one ridge per time before the *true* hit: to
choose its ridge it is given the contact time, which the robot cannot know and the GP may not use.
Two references that see only what the GP sees (loader.FEATURES and the time since the perceived
swing start, samples.FEATURE_NAMES) show how much of its edge that knowledge is:

- ``ridge_est_time``: the same per-time ridges, each instant answered by the ridge of the time
  nearest to an *estimate* of the time to the hit, a ridge from the 16 inputs to the time before
  the hit trained on every instant of the training strokes;
- ``pooled_ridge``: one ridge over every instant of the training strokes with the 16 inputs (the
  GP's own setting, linear).

Before a swing is seen the time since it is 0, as in the robot's decision state. Everything is
learned from the training strokes only (cross_validation.py calls this per fold).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, List, Sequence, Tuple

import numpy as np

from ttbot.dataset import cues

N_STROKE = 15  # the per-time reference's inputs: loader.FEATURES


def _inputs(F: np.ndarray) -> np.ndarray:
    X = np.array(F, dtype=float, copy=True)
    X[~np.isfinite(X[:, N_STROKE]), N_STROKE] = 0.0  # no swing seen yet
    return X


@dataclass
class TimingReferences:
    times: np.ndarray
    per_time: List[Callable]
    time_estimate: Callable
    pooled: Callable

    def predict(self, F: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ridge_est_time mean (n, 2), pooled mean (n, 2), estimated time before the hit (n,)) at
        instants with features F (n, 16) whose first 15 are finite."""
        X = _inputs(F)
        tau = self.time_estimate(X)[:, 0]
        nearest = np.abs(self.times[None, :] - tau[:, None]).argmin(1)
        est = np.empty((len(X), 2))
        for j in np.unique(nearest):
            rows = nearest == j
            est[rows] = self.per_time[j](X[rows, :N_STROKE])
        return est, self.pooled(X), tau


def fit(per_time_F: Sequence[np.ndarray], Y: np.ndarray, times: Sequence[float], train: np.ndarray
        ) -> TimingReferences:
    """`per_time_F[i]`: every stroke's 16 inputs at times[i] (NaN rows: no observation); `Y`: the
    strokes' true hitting points (X, Z); `train`: the training strokes' indices."""
    per_time, stacked, tau, targets = [], [], [], []
    for F, t in zip(per_time_F, times):
        ok = train[np.isfinite(F[train, :N_STROKE]).all(1)]
        per_time.append(cues.ridge_fit(F[ok, :N_STROKE], Y[ok]))
        stacked.append(_inputs(F[ok]))
        tau.append(np.full(len(ok), float(t)))
        targets.append(Y[ok])
    A = np.concatenate(stacked)
    return TimingReferences(times=np.asarray(times, float), per_time=per_time,
                            time_estimate=cues.ridge_fit(A, np.concatenate(tau)[:, None]),
                            pooled=cues.ridge_fit(A, np.concatenate(targets)))
