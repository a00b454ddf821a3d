"""The inducing inputs by maximum likelihood: Snelson and Ghahramani's pseudo-inputs (2006), in
the partially independent training conditional (PITC) model their local and global paper (2007)
builds its predictor on (sparse_gp.py).

With the hyperparameters fixed, the B inducing inputs Z (shared by both axes) move to minimise
the sum over the axes of the PITC negative log marginal likelihood

    C = Q + Lambda,   Q = K_fu K_uu^-1 K_uf,   Lambda = blockdiag(K_bb - Q_bb) + sigma2 I
    NLL = 1/2 y^T C^-1 y + 1/2 log|C| + n/2 log 2 pi

from the k-means centres (sparse_gp.partition), with L-BFGS-B for a few iterations. Why: k-means
spreads Z over where the samples are, not over where the kernel needs them; on the seed-1
knowledge base (a split of its strokes) the sparse X mean was 1.6 cm worse than the exact GP's
with k-means centres (23.2 against 21.7 cm mean |X error|) and equal to it after 25 iterations.

Gradient. dC = dQ - blockdiag(dQ) (K_bb does not depend on Z), so with G = C^-1 - alpha alpha^T
and G~ = G - blockdiag(G), dNLL = 1/2 tr(G~ dQ); with P = K_uu^-1 K_uf,

    dNLL/dK_uf = P G~,   dNLL/dK_uu = -1/2 P G~ P^T,

then the chain rule through k(z, x) = s2 exp(-1/2 sum_d (z_d - x_d)^2 / l_d^2). Computed in the
whitened form of sparse_gp.py (L = chol(K_uu), V = L^-1 K_uf, A' = I + V Lambda^-1 V^T):
P G~ = L^-T N with, per block b (S_b = V_b Lambda_b^-1, R_b = A'^-1 S_b),

    N_b = R_b - S_b + S_b V_b^T R_b - (V alpha - V_b alpha_b) alpha_b^T,

so the cost is O(n B^2 + n B n_b) per evaluation, like building the predictor.
"""

from __future__ import annotations

import logging
import time
from typing import List, Sequence, Tuple

import numpy as np
import scipy.linalg as sla
import scipy.optimize as sopt

from ttbot.anticipation.kernel import Hyper, se_ard

logger = logging.getLogger(__name__)


def pitc_nll(Z: np.ndarray, U: np.ndarray, y: np.ndarray, h: Hyper, blocks: Sequence[np.ndarray],
             jitter: float) -> Tuple[float, np.ndarray]:
    """The PITC negative log marginal likelihood of centred targets y and its gradient in Z (B, d)."""
    B, n = len(Z), len(U)
    Kuu = se_ard(Z, Z, h)
    L = np.linalg.cholesky(Kuu + jitter * h.signal_var * np.eye(B))
    Kuf = se_ard(Z, U, h)
    V = sla.solve_triangular(L, Kuf, lower=True)
    S = np.empty((B, n))
    lam_y = np.empty(n)  # Lambda^-1 y
    A = np.eye(B)
    logdet = 0.0
    for idx in blocks:
        Vb = V[:, idx]
        lam = se_ard(U[idx], U[idx], h) - Vb.T @ Vb + h.noise_var * np.eye(len(idx))
        c = sla.cho_factor(lam, lower=True)
        logdet += 2.0 * np.log(np.diag(c[0])).sum()
        S[:, idx] = sla.cho_solve(c, Vb.T).T
        lam_y[idx] = sla.cho_solve(c, y[idx])
        A += S[:, idx] @ Vb.T
    ca = sla.cho_factor(0.5 * (A + A.T), lower=True)
    logdet += 2.0 * np.log(np.diag(ca[0])).sum()
    R = sla.cho_solve(ca, S)
    alpha = lam_y - S.T @ sla.cho_solve(ca, V @ lam_y)  # C^-1 y (Woodbury)
    nll = 0.5 * y @ alpha + 0.5 * logdet + 0.5 * n * np.log(2.0 * np.pi)
    Va = V @ alpha
    N = np.empty((B, n))
    for idx in blocks:
        Vb, Sb, Rb = V[:, idx], S[:, idx], R[:, idx]
        N[:, idx] = Rb - Sb + Sb @ (Vb.T @ Rb) - np.outer(Va - Vb @ alpha[idx], alpha[idx])
    M = sla.solve_triangular(L, N, lower=True, trans="T")  # dNLL/dK_uf
    W = sla.solve_triangular(L, N @ V.T, lower=True, trans="T")  # L^-T N V^T
    G = -0.5 * sla.solve_triangular(L, W.T, lower=True, trans="T").T  # dNLL/dK_uu = -1/2 L^-T N V^T L^-1
    G = 0.5 * (G + G.T)
    l2 = h.length_scale ** 2
    MK, GK = M * Kuf, G * Kuu
    grad = -(Z * MK.sum(1)[:, None] - MK @ U) / l2 - 2.0 * (Z * GK.sum(1)[:, None] - GK @ Z) / l2
    return float(nll), grad


def optimise(Z0: np.ndarray, U: np.ndarray, Y: np.ndarray, y_mean: np.ndarray, hypers: Sequence[Hyper],
             blocks: List[np.ndarray], jitter: float, iters: int) -> np.ndarray:
    """The inducing inputs after `iters` L-BFGS-B iterations on the sum of the axes' PITC NLLs
    (module doc); Z0 if iters is 0 or the search makes nothing better."""
    if iters <= 0:
        return Z0
    B, d = Z0.shape
    yc = [Y[:, a] - y_mean[a] for a in range(len(hypers))]

    def f(z):
        Z = z.reshape(B, d)
        total, grad = 0.0, np.zeros_like(Z)
        for y, h in zip(yc, hypers):
            try:
                v, g = pitc_nll(Z, U, y, h, blocks, jitter)
            except np.linalg.LinAlgError:  # a step that makes K_uu or a block singular: refuse it
                return np.inf, np.zeros_like(z)
            total += v
            grad += g
        return total, grad.ravel()

    t0 = time.monotonic()
    v0, _ = f(Z0.ravel())
    res = sopt.minimize(f, Z0.ravel(), jac=True, method="L-BFGS-B", options={"maxiter": int(iters)})
    logger.info("inducing inputs: PITC NLL %.1f -> %.1f in %d iterations (%.1f s)", v0, res.fun, res.nit,
                time.monotonic() - t0)
    return res.x.reshape(B, d) if np.isfinite(res.fun) and res.fun < v0 else Z0
