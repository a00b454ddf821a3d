"""The target predictor's variance calibration: a scale of each axis's predictive variance that
depends on the phase of the opponent's stroke (beyond the paper; msgs/gp_target_model_t.lcm
carries it, cpp/prediction/gp_target_predictor.h applies it the same way).

Why. The kernel is the paper's, squared exponential ARD plus one noise level, and that one level
serves the whole stroke. The target's real uncertainty given the observation falls about fourfold
from the backswing to the hit, so X's 95 % intervals were too narrow early (coverage 0.87 at
0.38 s before the hit) and too wide late (1.00 from 0.12 s). The time since the perceived swing
start does not tell the phase well enough to fix it: a swing start found again near the hit (a
second rise of the racket's speed) puts a quarter of the late instants back at "just started".

What.
- The phase p: a ridge regression of the time to the hit on the standardised inputs (racket,
  ball and time since the swing), fitted on the training samples, whose time before the hit the
  data set records. In the loop p is computed from the observation only; the truth is used for
  learning, as the targets are.
- Bins: ``bins`` equal-count bins of p over the training samples (bin_starts; var_bin_start
  holds each bin's lower edge, the first one taking everything below).
- Per bin and axis, the scale s = (q95 / 1.96)^2, with q95 the 95th percentile of
  |y - mean| / sd over cross-fitted predictions: the training strokes in ``folds`` folds, each
  fold predicted by the PIC model of the other folds (same hyperparameters, same partition rule).
  Then the bin's 95 % interval, mean +- 1.96 sd sqrt(s), holds 95 % of those held-out residuals.

Chosen on a split of the knowledge base (500 training, 100 held-out strokes; training data only),
before any cross-validated figure: the time since the swing as the phase (coverage still 0.84-0.89
from 0.35 to 0.25 s), the mean of z^2 instead of the quantile (over-wide early: 0.98-1.00), two
folds instead of five (over-wide early).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Z95 = 1.959963984540054
RIDGE = 1e-3  # the phase regression's ridge, on standardised inputs
MAX_BINS = 64  # wire/gp_model_message.h kMaxGpVarBins
MIN_EDGE_GAP_S = 1e-9  # bin edges closer than this to the one before are dropped (a near-constant phase)


def check_options(folds: int, bins: int) -> None:
    """folds 0 (no calibration) or >= 2; bins 1..MAX_BINS."""
    if folds != 0 and folds < 2:
        raise ValueError(f"var_folds {folds}: 0 (no calibration) or at least 2")
    if not 1 <= bins <= MAX_BINS:
        raise ValueError(f"var_bins {bins}: 1 to {MAX_BINS}")


@dataclass
class Calibration:
    bias: float
    weights: np.ndarray  # (d,): p = bias + u . weights [s]
    starts: np.ndarray  # (k,) strictly increasing: bin lower edges
    scale: np.ndarray  # (2, k) > 0

    @property
    def n_bins(self) -> int:
        return len(self.starts)

    def phase(self, U: np.ndarray) -> np.ndarray:
        return self.bias + np.asarray(U, float) @ self.weights

    def bin_of(self, U: np.ndarray) -> np.ndarray:
        """The bin of each standardised input row: the last whose start is <= p (0 below the first)."""
        return np.maximum(np.searchsorted(self.starts, self.phase(U), side="right") - 1, 0)

    def factors(self, U: np.ndarray) -> np.ndarray:
        """(q, 2): the variance scale of each row, per axis."""
        return self.scale[:, self.bin_of(U)].T

    def check(self, d: int) -> None:
        if self.weights.shape != (d,) or self.scale.shape != (2, len(self.starts)):
            raise ValueError(f"calibration sizes: weights {self.weights.shape}, starts {self.starts.shape}, "
                             f"scale {self.scale.shape} for {d} inputs")
        if not (np.isfinite(self.bias) and np.isfinite(self.weights).all() and np.isfinite(self.starts).all()):
            raise ValueError("calibration phase_bias, phase_weights and bin starts must be finite")
        if not 1 <= len(self.starts) <= MAX_BINS:
            raise ValueError(f"calibration has {len(self.starts)} bins, not 1 to {MAX_BINS}")
        if len(self.starts) > 1 and not (np.diff(self.starts) > 0).all():
            raise ValueError("calibration bin starts must increase strictly")
        if not (np.isfinite(self.scale).all() and (self.scale > 0).all()):
            raise ValueError("calibration scales must be finite and > 0")


def phase_regression(U: np.ndarray, t_before_hit: np.ndarray):
    """(bias, weights) of the ridge regression of the time to the hit on the standardised inputs."""
    A = np.c_[np.ones(len(U)), U]
    reg = RIDGE * np.eye(A.shape[1])
    reg[0, 0] = 0.0  # the intercept is not shrunk
    w = np.linalg.solve(A.T @ A + reg, A.T @ np.asarray(t_before_hit, float))
    return float(w[0]), w[1:]


def bin_starts(p: np.ndarray, bins: int) -> np.ndarray:
    """Lower edges of `bins` equal-count bins of p: the smallest p, then midpoints between
    neighbouring sorted values (so that no sample lies on an inner edge, where C++'s and
    Python's last-bit differences could part them); fewer bins where values repeat."""
    ps = np.sort(np.asarray(p, float))
    starts = [ps[0]]
    for k in range(1, bins):
        i = int(round(k * len(ps) / bins))
        if 0 < i < len(ps) and ps[i - 1] < ps[i]:
            edge = 0.5 * (ps[i - 1] + ps[i])
            if edge > starts[-1] + MIN_EDGE_GAP_S:
                starts.append(edge)
    return np.asarray(starts)


def quantile_scale(z: np.ndarray) -> float:
    """(q95 of |z| / 1.96)^2: the variance factor whose 95 % interval holds 95 % of z."""
    return float((np.quantile(np.abs(z), 0.95) / Z95) ** 2)


def fit(model, s, build_sub, folds: int = 5, bins: int = 8, seed: int = 0) -> Calibration:
    """The calibration of `model` from its training samples `s` (model.U are s's standardised
    inputs, in order). build_sub(rows) returns the uncalibrated model of those sample rows (the
    same hyperparameters and partition rule); each fold of strokes is predicted by the model of
    the others."""
    check_options(folds, bins)
    if folds == 0:
        raise ValueError("folds 0 means no calibration")
    strokes = np.unique(s.stroke)
    if len(strokes) < folds:
        raise ValueError(f"{len(strokes)} strokes cannot make {folds} folds")
    fold_of_stroke = np.empty(len(strokes), dtype=np.int64)
    fold_of_stroke[np.random.default_rng(seed).permutation(len(strokes))] = np.arange(len(strokes)) % folds
    fold = fold_of_stroke[np.searchsorted(strokes, s.stroke)]
    z = np.full((len(s), 2), np.nan)
    for k in range(folds):
        held = np.flatnonzero(fold == k)
        mean, var = build_sub(np.flatnonzero(fold != k)).predict(s.X[held])
        z[held] = (s.Y[held] - mean) / np.sqrt(var)
    bias, weights = phase_regression(model.U, s.t_before_hit)
    cal = Calibration(bias, weights, np.empty(0), np.empty((2, 0)))
    p = cal.phase(model.U)
    cal.starts = bin_starts(p, bins)
    b = cal.bin_of(model.U)
    cal.scale = np.array([[quantile_scale(z[b == i, a]) for i in range(cal.n_bins)] for a in range(2)])
    cal.check(model.U.shape[1])
    return cal
