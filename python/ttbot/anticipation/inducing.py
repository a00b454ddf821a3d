"""The inducing inputs of the sparse predictor (sparse_gp.py), placed by Titsias's variational
bound (Titsias 2009, "Variational learning of inducing variables in sparse Gaussian processes").

With the hyperparameters fixed, the B inducing inputs Z (shared by both axes) move to maximise
the sum over the axes of the collapsed bound on log p(y)

    F = log N(y | 0, Q + sigma2 I) - tr(K_ff - Q) / (2 sigma2),   Q = K_fu K_uu^-1 K_uf

from the k-means centres (sparse_gp.partition), with L-BFGS-B for a few iterations. Why this
objective: its trace term is the prior's approximation error, so maximising F brings the low-rank
part of the PIC predictor towards the exact GP, and F rises to the exact log likelihood as Z
covers the data. The PITC likelihood itself (what Snelson and Ghahramani optimise) was tried
first: at B = 100 on the seed-1 knowledge base it took the sparse X mean from 10.1 to 6.9 cm RMS
from the exact GP's, but further from it than the k-means centres at B >= 200 (its optimum is
not the exact GP; Bauer, van der Wilk and Rasmussen 2016). With F and 25 iterations: 3.9 cm at
B = 100 and 2.6 cm at B = 200 (k-means 5.5), Z 0.39 cm at B = 100 (k-means 0.58), and the mean
|X error| nearer the exact GP's.

Gradient. With C = Q + sigma2 I, alpha = C^-1 y and G = C^-1 - alpha alpha^T,
d(-F) = 1/2 tr((G - I / sigma2) dQ); with P = K_uu^-1 K_uf,

    d(-F)/dK_uf = P (G - I / sigma2),   d(-F)/dK_uu = -1/2 P (G - I / sigma2) P^T,

then the chain rule through k(z, x) = s2 exp(-1/2 sum_d (z_d - x_d)^2 / l_d^2). Computed
whitened (L = chol(K_uu), V = L^-1 K_uf, A = I + V V^T / sigma2): P (G - I / sigma2) = L^-T N,
N = A^-1 V / sigma2 - V / sigma2 - (V alpha) alpha^T; O(n B^2) per evaluation.
"""

from __future__ import annotations

import logging
import time
from typing import Sequence, Tuple

import numpy as np
import scipy.linalg as sla
import scipy.optimize as sopt

from ttbot.anticipation.kernel import Hyper, se_ard

logger = logging.getLogger(__name__)


def neg_bound(Z: np.ndarray, U: np.ndarray, y: np.ndarray, h: Hyper, jitter: float) -> Tuple[float, np.ndarray]:
    """-F for centred targets y (module doc) and its gradient in Z (B, d)."""
    B, n = len(Z), len(U)
    s2n = h.noise_var
    Kuu = se_ard(Z, Z, h)
    L = np.linalg.cholesky(Kuu + jitter * h.signal_var * np.eye(B))
    Kuf = se_ard(Z, U, h)
    V = sla.solve_triangular(L, Kuf, lower=True)
    ca = sla.cho_factor(np.eye(B) + V @ V.T / s2n, lower=True)
    alpha = y / s2n - V.T @ sla.cho_solve(ca, V @ y) / s2n ** 2  # C^-1 y (Woodbury)
    logdet = n * np.log(s2n) + 2.0 * np.log(np.diag(ca[0])).sum()
    trace = n * h.signal_var - (V * V).sum()  # tr(K_ff - Q)
    value = 0.5 * y @ alpha + 0.5 * logdet + 0.5 * n * np.log(2.0 * np.pi) + 0.5 * trace / s2n
    N = sla.cho_solve(ca, V) / s2n - V / s2n - np.outer(V @ alpha, alpha)
    M = sla.solve_triangular(L, N, lower=True, trans="T")  # d(-F)/dK_uf
    W = sla.solve_triangular(L, N @ V.T, lower=True, trans="T")  # L^-T N V^T
    G = -0.5 * sla.solve_triangular(L, W.T, lower=True, trans="T").T  # d(-F)/dK_uu
    G = 0.5 * (G + G.T)
    l2 = h.length_scale ** 2
    MK, GK = M * Kuf, G * Kuu
    grad = -(Z * MK.sum(1)[:, None] - MK @ U) / l2 - 2.0 * (Z * GK.sum(1)[:, None] - GK @ Z) / l2
    return float(value), grad


def optimise(Z0: np.ndarray, U: np.ndarray, Y: np.ndarray, y_mean: np.ndarray, hypers: Sequence[Hyper],
             jitter: float, iters: int) -> np.ndarray:
    """The inducing inputs after `iters` L-BFGS-B iterations on the sum of the axes' -F (module
    doc); Z0 if iters is 0 or the search makes nothing better."""
    if iters <= 0:
        return Z0
    B, d = Z0.shape
    yc = [Y[:, a] - y_mean[a] for a in range(len(hypers))]

    def f(z):
        Z = z.reshape(B, d)
        total, grad = 0.0, np.zeros_like(Z)
        for y, h in zip(yc, hypers):
            try:
                v, g = neg_bound(Z, U, y, h, jitter)
            except np.linalg.LinAlgError:  # a step that makes K_uu singular: refuse it
                return np.inf, np.zeros_like(z)
            total += v
            grad += g
        return total, grad.ravel()

    t0 = time.monotonic()
    v0, _ = f(Z0.ravel())
    res = sopt.minimize(f, Z0.ravel(), jac=True, method="L-BFGS-B", options={"maxiter": int(iters)})
    logger.info("inducing inputs: -F %.1f -> %.1f in %d iterations (%.1f s)", v0, res.fun, res.nit,
                time.monotonic() - t0)
    return res.x.reshape(B, d) if np.isfinite(res.fun) and res.fun < v0 else Z0
