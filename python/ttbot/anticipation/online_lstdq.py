"""Online LSTD-Q, the anticipation paper's Algorithm 2 (Wang et al. 2011; ALGORITHMS.md part A):

    1. initialise w, pi, A~, b~ by Algorithm 1 (LSPI, lspi.py) on a sample set D
    2. for each encountered state s: take a = pi(s) (epsilon-greedy, on the robot); observe s', r;
       D <- D u {(s, a, r, s')}; a' = argmax_a' phi(s', a')^T w;
       A~ <- A~ + phi(s, a) (phi(s, a) - phi(s', a'))^T;  b~ <- b~ + phi(s, a) r;  w <- A~^-1 b~

:meth:`OnlineLstdq.add` is the rank-one update of A~, b~ (a' from the current w), :meth:`solve`
the w <- A~^-1 b~ that also moves the policy to the new w; :meth:`step` is both, one sample of
Algorithm 2. The grown D is kept (:attr:`samples`) so that LSPI can be re-run on it.

A~ and b~ are kept unnormalised (sum_l, not (1/L) sum_l). The ridge (lstdq.py: P, the identity on
the RBF weights) is rho = lambda L_0 with L_0 the size of the initial D, i.e. the batch ridge at
the start, and it stays fixed as samples arrive, like the prior of recursive least squares: then
(A~ + rho P)^-1 changes by a rank-one term per sample and is kept by Sherman-Morrison in O(d^2)
instead of a new O(d^3) solve. The batch form on the grown D gives the same w with
lambda = rho / L (:attr:`batch_ridge`). Sherman-Morrison accumulates rounding on a non-symmetric
matrix, so the inverse is recomputed directly every `refresh_every` updates (and when the
update's denominator is near zero); :meth:`check` compares with a direct solve.

Initialisation (step 1): A~ and b~ are those of D under the greedy policy of the given w (the
LSPI result), so the first :meth:`solve` is LSPI's next iterate: w itself once LSPI converged.

Speed: an update and a solve are a few d x d matrix-vector products, ~0.6 ms at d = 802 with one
BLAS thread; on a 2-core machine busy with simulations OpenBLAS's own threads made them ~10x
slower (lspi_bench.py), so online jobs there run with OPENBLAS_NUM_THREADS=1.
"""

from __future__ import annotations

from typing import List, Optional

import numpy as np

from ttbot.anticipation import lstdq
from ttbot.anticipation.episodes import CONTINUOUS, END, N_ACTIONS, S0, S1, Samples, concat
from ttbot.anticipation.lspi import DEFAULT_RIDGE, LspiResult
from ttbot.anticipation.rbf_basis import RbfBasis, greedy

DEFAULT_REFRESH = 1000
_TINY_DENOMINATOR = 1e-10


class OnlineLstdq:
    def __init__(self, basis: RbfBasis, samples: Samples, w: np.ndarray, ridge: float = DEFAULT_RIDGE,
                 refresh_every: int = DEFAULT_REFRESH):
        prep = lstdq.Prepared.build(basis, samples)
        w = lstdq.check_weights(basis, w)
        lstdq.check_ridge(ridge)
        if int(refresh_every) < 1:
            raise ValueError(f"refresh_every must be >= 1, got {refresh_every}")
        self.basis = basis
        self.A, self.b = prep.sums(prep.next_policy(w))
        self.L0 = self.L = prep.L
        self.rho = ridge * prep.L
        self._P = lstdq.ridge_diagonal(basis)
        self.refresh_every = int(refresh_every)
        self._base = samples
        self._new: List[tuple] = []  # (s, a, r, s' or None, next kind) since the start
        self.weights = w.copy()
        self.refresh()
        self.solve()

    @classmethod
    def from_lspi(cls, basis: RbfBasis, samples: Samples, result: LspiResult, ridge: float = DEFAULT_RIDGE,
                  refresh_every: int = DEFAULT_REFRESH) -> "OnlineLstdq":
        return cls(basis, samples, result.weights, ridge, refresh_every)

    @property
    def batch_ridge(self) -> float:
        """The lambda of the batch form (1/L normalisation) that gives this w on :attr:`samples`."""
        return self.rho / self.L

    def refresh(self) -> None:
        """Recomputes (A~ + rho P)^-1 directly."""
        self._inv = np.linalg.inv(self.A + np.diag(self.rho * self._P))
        self._since_refresh = 0

    def _phi_next(self, s_next, next_kind) -> tuple:
        """(block or terminal index, psi' or None) of phi(s', a') with a' greedy under w."""
        if next_kind == CONTINUOUS:
            psi = self.basis.psi(np.asarray(s_next, float)[None, :])[0]
            a_next = int(greedy(self.basis.q(psi[None, :], self.weights))[0])
            return self.basis.block(a_next), psi
        if next_kind in (S0, S1):
            return (self.basis.s0_index if next_kind == S0 else self.basis.s1_index), None
        return None, None  # END: phi' = 0

    def add(self, s: np.ndarray, a: int, r: float, s_next: Optional[np.ndarray] = None,
            next_kind: int = CONTINUOUS) -> None:
        """One sample (s, a, r, s') with s continuous: the rank-one update of A~ and b~ (and of the
        inverse). s_next is the next continuous state, or None with next_kind S0, S1 or END."""
        s = np.asarray(s, float)
        if s.shape != (self.basis.n,):
            raise ValueError(f"s has shape {s.shape}, the state has {self.basis.n} dimensions")
        if a not in range(N_ACTIONS):
            raise ValueError(f"action {a} is not one of 0..{N_ACTIONS - 1}")
        if not np.isfinite(r):
            raise ValueError(f"reward {r} is not finite")
        if next_kind not in (CONTINUOUS, S0, S1, END):
            raise ValueError(f"next_kind {next_kind} is not CONTINUOUS, S0, S1 or END")
        if next_kind == CONTINUOUS and (s_next is None or np.shape(s_next) != (self.basis.n,)):
            raise ValueError(f"a continuous next state must have shape ({self.basis.n},)")
        psi = self.basis.psi(s[None, :])[0]
        blk = self.basis.block(a)
        at, psi_next = self._phi_next(s_next, next_kind)
        # u = phi(s, a) (psi in block a), v = u - phi(s', a').
        A, inv = self.A, self._inv
        A[blk, blk] += np.outer(psi, psi)
        if psi_next is not None:
            A[blk, at] -= np.outer(psi, psi_next)
        elif at is not None:
            A[blk, at] -= psi
        self.b[blk] += psi * r
        inv_u = inv[:, blk] @ psi
        v_inv = psi @ inv[blk, :]
        den = 1.0 + psi @ inv_u[blk]
        if psi_next is not None:
            v_inv -= psi_next @ inv[at, :]
            den -= psi_next @ inv_u[at]
        elif at is not None:
            v_inv -= inv[at, :]
            den -= inv_u[at]
        self._since_refresh += 1
        if abs(den) < _TINY_DENOMINATOR or self._since_refresh >= self.refresh_every:
            self.refresh()
        else:
            inv -= np.outer(inv_u / den, v_inv)
        self.L += 1
        self._new.append((s.copy(), int(a), float(r), None if s_next is None else np.asarray(s_next, float).copy(),
                          int(next_kind)))

    def solve(self) -> np.ndarray:
        """w <- (A~ + rho P)^-1 b~; the policy of the following updates is the greedy one of w."""
        self.weights = self._inv @ self.b
        return self.weights

    def step(self, s, a, r, s_next=None, next_kind=CONTINUOUS) -> np.ndarray:
        """One sample of Algorithm 2: add, then solve."""
        self.add(s, a, r, s_next, next_kind)
        return self.solve()

    def direct_solve(self) -> np.ndarray:
        """(A~ + rho P)^-1 b~ by a direct solve (the reference of the Sherman-Morrison inverse)."""
        return np.linalg.solve(self.A + np.diag(self.rho * self._P), self.b)

    def check(self) -> float:
        """max |w (kept inverse) - w (direct solve)|."""
        return float(np.abs(self._inv @ self.b - self.direct_solve()).max())

    @property
    def samples(self) -> Samples:
        """D: the initial samples and every added one."""
        if not self._new:
            return self._base
        m = len(self._new)
        nxt = [x[3] if x[4] == CONTINUOUS else np.zeros(self.basis.n) for x in self._new]
        table = np.concatenate([np.stack([x[0] for x in self._new]), np.stack(nxt)])
        kinds = np.array([x[4] for x in self._new], np.int8)
        new = Samples(table, np.zeros(m, np.int8), np.arange(m), np.array([x[1] for x in self._new], np.int8),
                      np.array([x[2] for x in self._new]), kinds,
                      np.where(kinds == CONTINUOUS, m + np.arange(m), -1).astype(np.int64))
        return concat(self._base, new)
