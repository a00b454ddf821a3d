"""The linear Q function of the reaction policy, Q^(s, a; w) = phi(s, a)^T w, over Gaussian RBFs
of the state (Wang et al. 2011, Sec. IV-B; ALGORITHMS.md part A, "Basis functions over the
preparation poses").

The paper's basis is exp{-|a - a_k|^2 / (2 sigma_a^2) - |s - s_k|^2 / (2 sigma_s^2)} with sigma_a
small, i.e. one block of state RBFs per pre-defined action. Layout of phi (dim 4K + 2):

    phi[a K : (a+1) K] = psi(s) = exp(-|u - c_k|^2 / (2 sigma_s^2)), k = 1..K,  for action a, else 0
    phi[4K]     = I(s = s_0)      phi[4K + 1] = I(s = s_1)     (the terminal indicators phi_1, phi_2)

with u = (s - offset) / scale the standardised state and c_k the centres (standardised).

Reading / departures:
- A block for *wait* (a = 0) besides the paper's three poses: Q(s, wait) is the target of every
  wait sample (r + Q(s', pi(s'))), so it must be representable; the paper names only the poses
  in A_0 but its policy does wait, so it needs Q(s, 0) too.
- No constant (bias) feature per block: the paper has none, and far from every centre Q^ falls
  to 0, half-way between failure (-1) and success (+1); the greedy policy then waits (ties go to
  the lowest action). A bias would make a one-hot (tabular) basis over-complete.
- sigma_s is one width shared by every dimension, in standardised units (each state entry in
  units of its spread over the training states).
- Centres: k-means (scipy's kmeans2, k-means++ start, seeded) over the distinct standardised
  training states; when K equals their number, the states themselves (a tabular basis when
  sigma_s is small).

Everything a model needs to be evaluated later is here: offset, scale, centres, sigma_s (and,
with the weights, policy_model.py's file).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.cluster.vq import kmeans2

from ttbot.anticipation.episodes import CONTINUOUS, N_ACTIONS, S0, S1, check_finite


@dataclass(frozen=True)
class RbfBasis:
    offset: np.ndarray  # (n,) u = (s - offset) / scale
    scale: np.ndarray  # (n,) > 0
    centres: np.ndarray  # (K, n) standardised
    sigma: float  # sigma_s, standardised units

    @property
    def n(self) -> int:
        return self.centres.shape[1]

    @property
    def K(self) -> int:
        return len(self.centres)

    @property
    def dim(self) -> int:
        return N_ACTIONS * self.K + 2

    @property
    def s0_index(self) -> int:
        return N_ACTIONS * self.K

    @property
    def s1_index(self) -> int:
        return N_ACTIONS * self.K + 1

    def block(self, a: int) -> slice:
        return slice(a * self.K, (a + 1) * self.K)

    def check(self) -> None:
        c = np.asarray(self.centres)
        if c.ndim != 2 or len(c) < 1:
            raise ValueError(f"centres must be (K >= 1, n), got shape {c.shape}")
        for name in ("offset", "scale"):
            v = np.asarray(getattr(self, name))
            if v.shape != (c.shape[1],):
                raise ValueError(f"{name} has shape {v.shape}, the state has {c.shape[1]} dimensions")
        for name in ("offset", "scale", "centres"):
            check_finite(getattr(self, name), name)
        if (np.asarray(self.scale) <= 0).any():
            raise ValueError("scale must be > 0")
        if not (np.isfinite(self.sigma) and self.sigma > 0):
            raise ValueError(f"sigma_s must be finite and > 0, got {self.sigma}")

    def psi(self, states: np.ndarray) -> np.ndarray:
        """(N, K) state RBFs of raw states (N, n), by explicit differences (no cancellation, so
        that ttbot-rt's evaluation agrees to rounding), in row chunks of ~64 MB."""
        states = np.asarray(states, float)
        if states.ndim != 2 or states.shape[1] != self.n:
            raise ValueError(f"states must be (N, {self.n}), got shape {states.shape}")
        check_finite(states, "states")
        u = (states - self.offset) / self.scale
        out = np.empty((len(u), self.K))
        step = max(1, 8_000_000 // (self.K * self.n))
        for i in range(0, len(u), step):
            d = u[i:i + step, None, :] - self.centres[None, :, :]
            out[i:i + step] = np.exp(-(d * d).sum(-1) / (2.0 * self.sigma ** 2))
        return out

    def phi(self, kind: np.ndarray, psi: np.ndarray, action: np.ndarray) -> np.ndarray:
        """Dense phi (L, dim) of L state-action pairs: kind (L,) CONTINUOUS/S0/S1/END, psi (L, K)
        (ignored unless CONTINUOUS), action (L,). For tests and single online updates."""
        kind, action = np.asarray(kind), np.asarray(action)
        out = np.zeros((len(kind), self.dim))
        c = np.flatnonzero(kind == CONTINUOUS)
        cols = action[c, None] * self.K + np.arange(self.K)[None, :]
        out[c[:, None], cols] = psi[c]
        out[kind == S0, self.s0_index] = 1.0
        out[kind == S1, self.s1_index] = 1.0
        return out

    def q(self, psi: np.ndarray, w: np.ndarray) -> np.ndarray:
        """(N, 4) Q^(s, a) of continuous states given their psi (N, K)."""
        return psi @ np.asarray(w)[:N_ACTIONS * self.K].reshape(N_ACTIONS, self.K).T

    @classmethod
    def fit(cls, states: np.ndarray, K: int, sigma: float, seed: int = 0) -> "RbfBasis":
        """Standardisation from `states` (N, n) (mean and standard deviation; a constant entry
        keeps scale 1), K centres by k-means over the distinct standardised states."""
        states = np.asarray(states, float)
        if states.ndim != 2 or not np.isfinite(states).all():
            raise ValueError("states must be a finite (N, n) array")
        offset, scale = states.mean(0), states.std(0)
        scale[~(scale > 1e-12)] = 1.0
        u = np.unique((states - offset) / scale, axis=0)
        if not 1 <= K <= len(u):
            raise ValueError(f"K = {K} centres, but the training states have {len(u)} distinct rows")
        if K == len(u):
            centres = u
        else:
            centres, _ = kmeans2(u, K, iter=30, minit="++", seed=np.random.default_rng(seed))
        basis = cls(offset, scale, np.ascontiguousarray(centres), float(sigma))
        basis.check()
        return basis


def centre_spacing(centres: np.ndarray) -> float:
    """Median distance from a centre to its nearest other centre (standardised units): the scale
    the width grid of policy_cv.py is relative to."""
    c = np.asarray(centres, float)
    if len(c) < 2:
        return 1.0
    d2 = ((c[:, None, :] - c[None, :, :]) ** 2).sum(-1)
    np.fill_diagonal(d2, np.inf)
    return float(np.sqrt(np.median(d2.min(1))))


def greedy(q: np.ndarray) -> np.ndarray:
    """argmax_a of Q rows (N, 4); a tie goes to the lowest action (wait before any pose)."""
    return np.argmax(q, axis=1)
