"""The sparse GP with a budget: the partially independent conditional (PIC) approximation, the
"local and global" GP of Snelson and Ghahramani (2007), that the anticipation paper uses to keep
prediction at O(B^2) as the knowledge base grows (ALGORITHMS.md part A, "Target prediction").

Global part: B inducing inputs Z, shared by all data. Local part: the training set split in
blocks; within a block the exact covariance is kept. With Q_ab = K_au K_uu^-1 K_ub:

    training prior   K_ff ~ Q_ff + blockdiag(K_ff - Q_ff)                (PITC)
    test covariance  K_*f ~ Q_*f + [block of *](K_*f - Q_*f)             (PIC: * joins its block)

A query joins the block whose centre is nearest (:func:`assign_blocks`); it is then predicted
as if it were one more member of that block. Precomputed, per axis (Lambda_b = K_bb - Q_bb +
sigma2 I, A = K_uu + sum_b K_ub Lambda_b^-1 K_bu, t = sum_b K_ub Lambda_b^-1 y_b):

    beta = A^-1 t,   w_b = Lambda_b^-1 (y_b - K_bu beta),   C_b = K_bu K_uu^-1

and for a query u in block b, with k_u = k(Z, u) (B), k_b = k(U_b, u) (n_b):

    c = k_b - C_b k_u,   g = Lambda_b^-1 c,   h = K_ub g
    mean = y_mean + k_u^T beta + c^T w_b
    var  = s2 - k_u^T K_uu^-1 k_u - c^T g + (k_u - h)^T A^-1 (k_u - h) + sigma2

(the PIC predictive of Snelson and Ghahramani's eq. 8, rewritten with the Woodbury identity so
that the only per-query work is these products: O(B^2 + B n_b + n_b^2); the variance is the
target's, noise included). As computed, everything is whitened by L = chol(K_uu), because A's
condition number reaches ~1e10 here: V_b = L^-1 K_ub, M = L^-1 A L^-T = I + sum V_b Lambda_b^-1
V_b^T, and with a = L^-1 k_u, beta' = L^T beta = M^-1 sum V_b Lambda_b^-1 y_b:

    c = k_b - V_b^T a,   g = Lambda_b^-1 c,   r = a - V_b g
    mean = y_mean + a^T beta' + c^T w_b,   var = s2 - a^T a - c^T g + r^T M^-1 r + sigma2

(cpp/prediction/gp_target_predictor.h does the same steps; its sums are reassociated, so the two agree to 1e-9, not bit for bit). Two limits give the exact GP, and the tests hold them: one block
holding every sample (then K_*f and K_ff are exact), and Z = the training inputs (then Q = K).

How the inducing inputs and blocks are chosen (:func:`partition`): in the standardised inputs
scaled by the two axes' geometric-mean length scale (distances as both kernels see them),
- the inducing inputs are the B centres of k-means (k-means++ start, seeded) over the samples;
  with B >= n they are the samples themselves. The fit then moves them by Titsias's variational
  bound (inducing.py, fit.sparse_partition);
- the blocks are k-means clusters of mean size max_block / 2; a cluster larger than max_block
  is halved at the median of its widest scaled input until none is. A block's centre is the mean
  of its members. :meth:`Partition.grow` adds samples to the nearest block and halves blocks
  that outgrow max_block, so the per-query cost stays bounded as the data grow.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Optional, Sequence

import numpy as np
import scipy.linalg as sla
from scipy.cluster.vq import kmeans2

from ttbot.anticipation.kernel import Hyper, se_ard_direct

DEFAULT_JITTER = 1e-6  # K_uu += jitter * s2 * I (cond(K_uu) <~ 1e6: C++ and Python agree to 1e-9)


@dataclass
class Partition:
    """Inducing inputs and blocks, shared by both axes (all in standardised inputs)."""

    inducing: np.ndarray  # (B, d)
    block_of: np.ndarray  # (n,) int, every block non-empty
    centers: np.ndarray  # (n_blocks, d)
    scale: np.ndarray  # (d,) > 0: the metric of block assignment
    max_block: int

    @property
    def n_blocks(self) -> int:
        return len(self.centers)

    def members(self) -> List[np.ndarray]:
        order = np.argsort(self.block_of, kind="stable")
        counts = np.bincount(self.block_of, minlength=self.n_blocks)
        return np.split(order, np.cumsum(counts)[:-1])

    def grow(self, U_all: np.ndarray) -> "Partition":
        """The partition of U_all, whose first len(block_of) rows are the samples partitioned so
        far: new samples join their nearest block, and blocks over max_block are halved."""
        n_old = len(self.block_of)
        new = assign_blocks(U_all[n_old:], self.centers, self.scale)
        block_of = np.r_[self.block_of, new].astype(np.int64)
        block_of, centers = _split_large(U_all / self.scale, block_of, self.max_block)
        return Partition(self.inducing, block_of, centers * self.scale, self.scale, self.max_block)


def assign_blocks(U: np.ndarray, centers: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Index of the nearest centre for each row (sum of ((u - c) / scale)^2; the lowest on a tie)."""
    if len(U) == 0:
        return np.empty(0, dtype=np.int64)
    diff = (U[:, None, :] - centers[None, :, :]) / scale
    return np.argmin((diff * diff).sum(-1), axis=1).astype(np.int64)


def _split_large(S: np.ndarray, block_of: np.ndarray, max_block: int):
    """Halves every block of more than max_block rows (scaled inputs S) at the median of its widest
    input, until none is; returns the relabelled blocks (empty ones dropped) and their centres."""
    groups = [np.flatnonzero(block_of == b) for b in range(int(block_of.max()) + 1)] if len(block_of) else []
    out: List[np.ndarray] = []
    while groups:
        g = groups.pop()
        if len(g) == 0:
            continue
        if len(g) <= max_block:
            out.append(g)
            continue
        axis = int(np.argmax(S[g].max(0) - S[g].min(0)))
        order = g[np.argsort(S[g, axis], kind="stable")]
        half = len(order) // 2
        groups += [order[:half], order[half:]]
    out.sort(key=lambda g: int(g[0]))  # a deterministic order: by first member
    labels = np.empty(len(block_of), dtype=np.int64)
    for b, g in enumerate(out):
        labels[g] = b
    centers = np.stack([S[g].mean(0) for g in out]) if out else np.empty((0, S.shape[1]))
    return labels, centers


def _kmeans(S: np.ndarray, k: int, seed: int) -> np.ndarray:
    """k-means centres of the rows of S (k-means++ start); k <= len(S)."""
    centers, _ = kmeans2(S, k, iter=20, minit="++", seed=np.random.default_rng(seed))
    return centers


def partition(U: np.ndarray, n_inducing: int, max_block: int, scale: np.ndarray, seed: int = 0,
              inducing: Optional[np.ndarray] = None) -> Partition:
    """Chooses the inducing inputs and blocks (module doc); `inducing`: given inducing inputs
    instead (then n_inducing is not used)."""
    n = len(U)
    if n_inducing < 1 or max_block < 1:
        raise ValueError(f"need n_inducing >= 1 and max_block >= 1, got {n_inducing}, {max_block}")
    S = U / scale
    if inducing is None:
        inducing = U.copy() if n_inducing >= n else _kmeans(S, n_inducing, seed) * scale
    k = max(1, int(np.ceil(2 * n / max_block)))
    if k >= n:
        block_of = np.arange(n, dtype=np.int64)
    elif k == 1:
        block_of = np.zeros(n, dtype=np.int64)
    else:
        block_of = assign_blocks(S, _kmeans(S, k, seed + 1), np.ones(S.shape[1]))
    block_of, centers = _split_large(S, block_of, max_block)
    return Partition(inducing, block_of, centers * scale, np.asarray(scale, dtype=float), int(max_block))


def single_block(U: np.ndarray, inducing: np.ndarray) -> Partition:
    """Every sample in one block (then PIC is the exact GP)."""
    return Partition(inducing, np.zeros(len(U), dtype=np.int64), U.mean(0, keepdims=True),
                     np.ones(U.shape[1]), len(U))


def _inv_spd(K: np.ndarray) -> np.ndarray:
    L = np.linalg.cholesky(K)
    Kinv = sla.cho_solve((L, True), np.eye(len(K)))
    return 0.5 * (Kinv + Kinv.T)


@dataclass
class PicAxis:
    """One axis's PIC predictor, precomputed in the whitened form (module doc)."""

    hyper: Hyper
    y_mean: float
    part: Partition
    blocks: List[np.ndarray]  # sample indices per block
    U_blocks: List[np.ndarray]
    L_inv: np.ndarray  # (B, B): L^-1, L = chol(K_uu)
    M_inv: np.ndarray  # (B, B): (I + sum V_b Lambda_b^-1 V_b^T)^-1
    beta: np.ndarray  # (B,)
    Vt: List[np.ndarray]  # V_b^T = K_bu L^-T, (n_b, B)
    Lam_inv: List[np.ndarray]  # (n_b, n_b)
    w: List[np.ndarray]  # (n_b,)

    @classmethod
    def fit(cls, U: np.ndarray, y: np.ndarray, hyper: Hyper, part: Partition, y_mean: float,
            jitter: float = DEFAULT_JITTER) -> "PicAxis":
        U = np.asarray(U, dtype=float)
        yc = np.asarray(y, dtype=float) - y_mean
        hyper.check(U.shape[1])
        Z = part.inducing
        B = len(Z)
        Kuu = se_ard_direct(Z, Z, hyper) + jitter * hyper.signal_var * np.eye(B)
        L_inv = sla.solve_triangular(np.linalg.cholesky(Kuu), np.eye(B), lower=True)
        blocks = part.members()
        M = np.eye(B)
        t = np.zeros(B)
        Ub, Vt, Lam_inv = [], [], []
        for idx in blocks:
            Xb = U[idx]
            V = se_ard_direct(Xb, Z, hyper) @ L_inv.T
            Lam = se_ard_direct(Xb, Xb, hyper) - V @ V.T + hyper.noise_var * np.eye(len(idx))
            Li = _inv_spd(0.5 * (Lam + Lam.T))
            M += V.T @ Li @ V
            t += V.T @ (Li @ yc[idx])
            Ub.append(Xb)
            Vt.append(V)
            Lam_inv.append(Li)
        M_inv = _inv_spd(0.5 * (M + M.T))
        beta = M_inv @ t
        w = [Li @ (yc[idx] - V @ beta) for idx, Li, V in zip(blocks, Lam_inv, Vt)]
        return cls(hyper, float(y_mean), part, blocks, Ub, L_inv, M_inv, beta, Vt, Lam_inv, w)

    def predict(self, Uq: np.ndarray, return_var: bool = True):
        """Mean and variance (of the target) at the rows of Uq, each in its nearest block."""
        Uq = np.atleast_2d(np.asarray(Uq, dtype=float))
        q = len(Uq)
        mean, var = np.empty(q), np.empty(q)
        which = assign_blocks(Uq, self.part.centers, self.part.scale)
        a_all = se_ard_direct(Uq, self.part.inducing, self.hyper) @ self.L_inv.T  # (q, B): L^-1 k_u
        h = self.hyper
        for b in np.unique(which):
            sel = np.flatnonzero(which == b)
            a = a_all[sel]
            c = se_ard_direct(Uq[sel], self.U_blocks[b], h) - a @ self.Vt[b].T  # (q_b, n_b)
            mean[sel] = self.y_mean + a @ self.beta + c @ self.w[b]
            if return_var:
                g = c @ self.Lam_inv[b]
                r = a - g @ self.Vt[b]
                var[sel] = (h.signal_var - np.einsum("ij,ij->i", a, a) - np.einsum("ij,ij->i", c, g)
                            + np.einsum("ij,jk,ik->i", r, self.M_inv, r) + h.noise_var)
        return (mean, np.maximum(var, 0.0)) if return_var else mean

    @property
    def max_block(self) -> int:
        return max(len(b) for b in self.blocks)
