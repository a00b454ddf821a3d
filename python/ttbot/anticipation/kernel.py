"""The target predictor's covariance: a squared exponential with one length scale per input
(automatic relevance determination, ARD), plus white noise (Rasmussen and Williams 2006, eq. 5.2
with M = diag(l)^-2):

    k(u, u') = s2 * exp(-1/2 * sum_i ((u_i - u'_i) / l_i)^2),      y = f(u) + eps, eps ~ N(0, sigma2)

Inputs are standardised first (:class:`Standardiser`), so the length scales are in units of
each input's spread in the training set. Hyperparameters travel as ``theta = (log l_1..d,
log s2, log sigma2)``: the optimiser works in logs, where every value is allowed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Hyper:
    """One axis's hyperparameters."""

    length_scale: np.ndarray  # (d,) > 0, standardised units
    signal_var: float  # s2 [m^2]
    noise_var: float  # sigma2 [m^2]

    @property
    def theta(self) -> np.ndarray:
        return np.r_[np.log(self.length_scale), np.log(self.signal_var), np.log(self.noise_var)]

    @classmethod
    def from_theta(cls, theta) -> "Hyper":
        theta = np.asarray(theta, dtype=float)
        return cls(np.exp(theta[:-2]), float(np.exp(theta[-2])), float(np.exp(theta[-1])))

    def check(self, d: int) -> None:
        ls = np.asarray(self.length_scale)
        if ls.shape != (d,):
            raise ValueError(f"length_scale has shape {ls.shape}, the inputs are {d}-dimensional")
        for name, v in (("length_scale", ls), ("signal_var", self.signal_var), ("noise_var", self.noise_var)):
            if not np.all(np.isfinite(v)) or np.any(np.asarray(v) <= 0):
                raise ValueError(f"{name} must be finite and > 0, got {v}")


@dataclass(frozen=True)
class Standardiser:
    """u = (x - mean) / scale, per input."""

    mean: np.ndarray
    scale: np.ndarray

    @classmethod
    def fit(cls, X: np.ndarray) -> "Standardiser":
        X = np.asarray(X, dtype=float)
        sd = X.std(axis=0)
        sd[~(sd > 1e-12)] = 1.0  # a constant input stays as it is (centred)
        return cls(X.mean(axis=0), sd)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        return (np.asarray(X, dtype=float) - self.mean) / self.scale


def sq_dist(A: np.ndarray, B: np.ndarray, length_scale: np.ndarray) -> np.ndarray:
    """sum_i ((a_i - b_i) / l_i)^2 for every pair of rows, (len(A), len(B)), clipped at 0."""
    a, b = A / length_scale, B / length_scale
    d2 = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2.0 * a @ b.T
    return np.maximum(d2, 0.0)


def se_ard(A: np.ndarray, B: np.ndarray, h: Hyper) -> np.ndarray:
    """k(A, B) without the noise, (len(A), len(B))."""
    return h.signal_var * np.exp(-0.5 * sq_dist(A, B, h.length_scale))


def se_ard_direct(A: np.ndarray, B: np.ndarray, h: Hyper) -> np.ndarray:
    """k(A, B) by explicit differences: no cancellation in |a|^2 + |b|^2 - 2ab, for the exact
    comparisons (prediction against the C++ code, against scikit-learn). In row chunks of A, so the
    differences never take more than ~128 MB."""
    out = np.empty((len(A), len(B)))
    step = max(1, int(16_000_000 // max(1, len(B) * A.shape[1])))
    for i in range(0, len(A), step):
        diff = (A[i:i + step, None, :] - B[None, :, :]) / h.length_scale
        out[i:i + step] = h.signal_var * np.exp(-0.5 * (diff * diff).sum(-1))
    return out
