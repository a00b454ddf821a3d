"""Exact Gaussian-process regression of one axis, and its hyperparameters by maximum marginal
likelihood (Rasmussen and Williams 2006, Algorithm 2.1 and Sec. 5.4.1).

    K = k(U, U) + sigma2 I = L L^T,   alpha = K^-1 y
    mean(u*) = k(u*, U) alpha,   var(u*) = s2 - v^T v + sigma2,   v = L^-1 k(U, u*)      (the target's variance)
    log p(y | theta) = -1/2 y^T alpha - sum_i log L_ii - n/2 log 2 pi                     (R&W eq. 5.8)
    d log p / d theta_j = 1/2 tr((alpha alpha^T - K^-1) dK/dtheta_j)                      (R&W eq. 5.9)

with theta = (log l_1..d, log s2, log sigma2) (kernel.py): dK/dlog l_i = K_f o D_i / l_i^2
(D_i the squared differences of input i), dK/dlog s2 = K_f, dK/dlog sigma2 = sigma2 I.

:func:`optimise` maximises log p with scipy's L-BFGS-B from several starts (:func:`starts_for`),
each run on all the samples, in worker processes when asked. The targets are centred by their mean
(the GP's constant mean).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack
import scipy.optimize as sopt

from ttbot.anticipation.kernel import Hyper, se_ard

logger = logging.getLogger(__name__)

# Bounds of the search in standardised units: length scales from 0.3 of an input's
# spread to effectively irrelevant; the noise at least 1e-8 of var(y) so K stays well conditioned.
LOG_LENGTH_BOUNDS = (np.log(0.3), np.log(200.0))
# The signal variance at most twice var(y): with more, the fit found s2 = 15 m^2 for targets of
# var(y) ~ 0.1 m^2 (a near-linear trend), whose mean runs metres off on strokes unlike the
# knowledge base's (other players: 77 cm mean |X error|, 7.6 m at worst).
LOG_SIGNAL_BOUNDS_REL = (np.log(1e-3), np.log(2.0))  # times var(y)
LOG_NOISE_BOUNDS_REL = (np.log(1e-8), np.log(2.0))


def log_marginal_likelihood(U: np.ndarray, y: np.ndarray, theta: np.ndarray,
                            gradient: bool = True) -> Tuple[float, Optional[np.ndarray]]:
    """log p(y | U, theta) and its gradient in theta (R&W eqs. 5.8, 5.9); y already centred."""
    h = Hyper.from_theta(theta)
    n, d = U.shape
    Kf = se_ard(U, U, h)
    K = Kf + h.noise_var * np.eye(n)
    # LAPACK directly: K^-1 from the factor by potri costs half of cho_solve(L, I), and the
    # gradient needs K^-1 at every step of the search.
    L, info = lapack.dpotrf(K, lower=1, clean=1)
    if info != 0:
        return -np.inf, (np.zeros_like(theta) if gradient else None)
    alpha, _ = lapack.dpotrs(L, y, lower=1)
    lml = -0.5 * y @ alpha - np.log(np.diag(L)).sum() - 0.5 * n * np.log(2 * np.pi)
    if not gradient:
        return float(lml), None
    Kinv, info = lapack.dpotri(L, lower=1)  # its lower triangle
    if info != 0:
        return -np.inf, np.zeros_like(theta)
    Kinv = np.tril(Kinv) + np.tril(Kinv, -1).T
    W = np.outer(alpha, alpha) - Kinv
    WK = W * Kf
    grad = np.empty(d + 2)
    # 1/2 sum_jk WK_jk (u_ji - u_ki)^2 / l_i^2 = (sum_j u_ji^2 r_j - u_i^T WK u_i) / l_i^2, r = rowsum(WK)
    r = WK.sum(axis=1)
    grad[:d] = ((U * U).T @ r - np.einsum("ji,ji->i", U, WK @ U)) / h.length_scale ** 2
    grad[d] = 0.5 * WK.sum()
    grad[d + 1] = 0.5 * h.noise_var * np.trace(W)
    return float(lml), grad


def bounds(d: int, y_var: float):
    return ([LOG_LENGTH_BOUNDS] * d
            + [(np.log(y_var) + LOG_SIGNAL_BOUNDS_REL[0], np.log(y_var) + LOG_SIGNAL_BOUNDS_REL[1])]
            + [(np.log(y_var) + LOG_NOISE_BOUNDS_REL[0], np.log(y_var) + LOG_NOISE_BOUNDS_REL[1])])


def _run(U, y, theta0, b, max_iter):
    def f(t):
        v, g = log_marginal_likelihood(U, y, t)
        return (np.inf, np.zeros_like(t)) if not np.isfinite(v) else (-v, -g)

    res = sopt.minimize(f, theta0, jac=True, method="L-BFGS-B", bounds=b, options={"maxiter": max_iter})
    return (-res.fun if np.isfinite(res.fun) else -np.inf), res.x, res.nit


@dataclass(frozen=True)
class SearchJob:
    """One L-BFGS-B run of the search (picklable: the runs go to worker processes)."""

    U: np.ndarray
    y: np.ndarray  # centred
    theta0: np.ndarray
    max_iter: int = 200


def run_job(job: SearchJob) -> Tuple[float, np.ndarray, int]:
    """(log p, theta, iterations) of one start, on one BLAS thread: the runs are the parallel
    part, and a fixed thread count keeps the result the same however many workers run them."""
    with _one_blas_thread():
        return _run(job.U, job.y, job.theta0, bounds(job.U.shape[1], float(max(np.var(job.y), 1e-12))), job.max_iter)


def _one_blas_thread():
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


def starts_for(d: int, y_var: float, restarts: int = 1, seed: int = 0, starts: Sequence[np.ndarray] = ()):
    """The search's starts: the default one (unit length scales, s2 = var(y), sigma2 = var(y) / 10),
    the given `starts` (theta vectors, clipped to the bounds), and `restarts` random ones drawn
    around the default in log space (N(0, 1) per parameter, seeded)."""
    b = bounds(d, y_var)
    lo, hi = np.array([x[0] for x in b]), np.array([x[1] for x in b])
    start = np.r_[np.zeros(d), np.log(y_var), np.log(0.1 * y_var)]
    rng = np.random.default_rng(seed)
    return ([start] + [np.clip(np.asarray(s, float), lo, hi) for s in starts]
            + [np.clip(start + rng.normal(0.0, 1.0, d + 2), lo, hi) for _ in range(max(0, restarts))])


def jobs_for(U: np.ndarray, y: np.ndarray, restarts: int = 1, seed: int = 0, max_iter: int = 200,
             starts: Sequence[np.ndarray] = ()) -> List[SearchJob]:
    n, d = U.shape
    if n < 2:
        raise ValueError(f"need at least 2 samples to fit hyperparameters, got {n}")
    y_var = float(max(np.var(y), 1e-12))
    return [SearchJob(U, y, th, max_iter) for th in starts_for(d, y_var, restarts, seed, starts)]


def best_of(results) -> Hyper:
    """The hyperparameters of the run with the highest log p."""
    v, theta, _ = max(results, key=lambda r: r[0])
    if not np.isfinite(v):
        raise RuntimeError("the marginal likelihood could not be evaluated at any start (K not positive definite)")
    return Hyper.from_theta(theta)


def search(job_lists: Sequence[List[SearchJob]], workers: int = 1):
    """Runs every start of every problem (one list of jobs each) as one map over `workers`
    processes, so several axes share the cores; per problem, its best hyperparameters and every
    start's (log p, theta, iterations)."""
    from ttbot.executor import LocalExecutor

    flat = [j for jobs in job_lists for j in jobs]
    with LocalExecutor(max(1, min(workers, len(flat)))) as ex:
        results = ex.map(run_job, flat)
    out, k = [], 0
    for jobs in job_lists:
        mine = results[k:k + len(jobs)]
        k += len(jobs)
        out.append((best_of(mine), mine))
    return out


def optimise(U: np.ndarray, y: np.ndarray, restarts: int = 1, seed: int = 0, max_iter: int = 200,
             starts: Sequence[np.ndarray] = (), workers: int = 1) -> Hyper:
    """The hyperparameters of the best of several L-BFGS-B runs on all of (U, y) (y centred); the
    starts are :func:`starts_for`'s. The log likelihood has several local optima here (which
    inputs matter is a discrete choice). Every start runs on all the samples: screening them on
    a subset of 300 and refining the best two, as done before, was tried. On the seed-1
    knowledge base it led X to a log p of -303 on the 1000 samples fitted, where the default
    start run on the 1000 reaches -240 (with the racket's lateral position relevant instead of
    ignored); the optimum of a random start that beat the others on the subset lost on the whole."""
    [(h, results)] = search([jobs_for(U, y, restarts, seed, max_iter, starts)], workers)
    for i, (v, _, it) in enumerate(results):
        logger.debug("start %d: log p = %.3f after %d iterations", i, v, it)
    return h


@dataclass
class ExactGP:
    """A fitted exact GP of one axis (inputs standardised, y centred by `y_mean`)."""

    U: np.ndarray
    y_mean: float
    hyper: Hyper
    L: np.ndarray
    alpha: np.ndarray

    @classmethod
    def fit(cls, U: np.ndarray, y: np.ndarray, hyper: Hyper, y_mean: Optional[float] = None) -> "ExactGP":
        U = np.asarray(U, dtype=float)
        y = np.asarray(y, dtype=float)
        hyper.check(U.shape[1])
        m = float(y.mean()) if y_mean is None else float(y_mean)
        K = se_ard(U, U, hyper) + hyper.noise_var * np.eye(len(U))
        L = np.linalg.cholesky(K)
        return cls(U, m, hyper, L, sla.cho_solve((L, True), y - m))

    def predict(self, Uq: np.ndarray, return_var: bool = True):
        """Mean (and variance of the target, noise included) at the rows of Uq."""
        Ks = se_ard(np.asarray(Uq, dtype=float), self.U, self.hyper)
        mean = self.y_mean + Ks @ self.alpha
        if not return_var:
            return mean
        V = sla.solve_triangular(self.L, Ks.T, lower=True)
        var = self.hyper.signal_var - (V * V).sum(axis=0) + self.hyper.noise_var
        return mean, np.maximum(var, 0.0)
