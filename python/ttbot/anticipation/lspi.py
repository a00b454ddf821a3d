"""LSPI, the anticipation paper's Algorithm 1 (Wang et al. 2011, Sec. II-B; ALGORITHMS.md part A;
Lagoudakis and Parr 2003):

    1. w' = 0
    2. repeat: w = w'; pi(s) = argmax_a phi(s, a)^T w; A~, b~ by eqs. (1), (2); w' = (A~ + lambda P)^-1 b~
    3. until |w - w'| < tol (Euclidean norm), or max_iter iterations

lstdq.py has the sums and the ridge lambda P (not in the paper; why there). pi breaks ties to
the lowest action, so the first iteration (w = 0) evaluates "always wait". The features are
computed once (lstdq.Prepared); an iteration only re-picks pi(s') and adds the wait samples'
blocks. When pi(s') is the same as in the previous iteration, A~ and b~ are too, so w' = w and
the loop ends there without another solve.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ttbot.anticipation import lstdq
from ttbot.anticipation.episodes import Samples
from ttbot.anticipation.rbf_basis import RbfBasis

DEFAULT_RIDGE = 1e-6
DEFAULT_TOL = 1e-8
DEFAULT_MAX_ITER = 50


@dataclass
class LspiResult:
    weights: np.ndarray  # (4K + 2,) the last w'
    iterations: int  # LSTD-Q steps taken
    delta: float  # the last |w - w'|
    converged: bool  # delta < tol within max_iter
    policy_changes: list  # per iteration, how many next states changed pi(s')


def lspi(basis: RbfBasis, samples: Samples, ridge: float = DEFAULT_RIDGE, tol: float = DEFAULT_TOL,
         max_iter: int = DEFAULT_MAX_ITER, w0: Optional[np.ndarray] = None,
         prepared: Optional[lstdq.Prepared] = None) -> LspiResult:
    """Algorithm 1 from w' = w0 (default 0). `prepared` reuses a sample set's features (it must be
    lstdq.Prepared.build(basis, samples))."""
    lstdq.check_ridge(ridge)
    if not (np.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be finite and > 0, got {tol}")
    if int(max_iter) < 1:
        raise ValueError(f"max_iter must be >= 1, got {max_iter}")
    prep = prepared if prepared is not None else lstdq.Prepared.build(basis, samples)
    P = ridge * lstdq.ridge_diagonal(basis)
    w_new = np.zeros(basis.dim) if w0 is None else lstdq.check_weights(basis, w0, "w0").copy()
    pi_prev, changes = None, []
    delta, it = np.inf, 0
    while it < max_iter:
        w = w_new
        pi = prep.next_policy(w)
        it += 1
        changes.append(len(pi) if pi_prev is None else int((pi != pi_prev).sum()))
        if pi_prev is not None and changes[-1] == 0:
            delta = 0.0  # same policy, same A~ and b~: w' = w
            break
        A, b = prep.sums(pi)
        w_new = lstdq.solve(A / prep.L, b / prep.L, P)
        delta = float(np.linalg.norm(w_new - w))
        pi_prev = pi
        if delta < tol:
            break
    return LspiResult(w_new, it, delta, bool(delta < tol), changes)
