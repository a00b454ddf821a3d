"""LSTD-Q of one policy: the sums of the anticipation paper's eqs. (1) and (2) (Wang et al. 2011,
Algorithm 1; ALGORITHMS.md part A), and the regularised solve.

    eq. (1): A~ = (1/L) sum_l phi(s_l, a_l) (phi(s_l, a_l) - phi(s'_l, pi(s'_l)))^T
    eq. (2): b~ = (1/L) sum_l phi(s_l, a_l) r_l
    w' = (A~ + lambda P)^-1 b~

The ridge lambda P is not in the paper: A~ is singular when an RBF is never (or barely) active
at a sampled state-action pair (e.g. the wait block's RBFs far from any state), so it is needed
for a unique w. P is the identity on the 4K RBF weights and 0 on the two terminal indicators:
their rows of A~ hold only the terminal states' own samples (episodes.py), so they are never
singular, and leaving them out of the ridge keeps Q(s_0) = -1 and Q(s_1) = +1 exact whatever
lambda is (with 1/L normalisation a ridge on them would pull them towards 0 by ~lambda L).

Because phi(s, a) is non-zero only in the block of a (rbf_basis.py), the sums are built per
block from the state table's features psi (N, K) instead of per sample: the parts that do not
depend on pi (phi phi^T, the transitions into terminal states, b~) once per sample set
(:class:`Prepared`), and per policy only the wait samples' continuous next states, grouped by
pi(s'). This is the same as precomputing phi(s, a) of every sample and phi(s', .) of every
next state for all 4 actions, in ~1/15 of the memory.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ttbot.anticipation.episodes import CONTINUOUS, N_ACTIONS, S0, S1, Samples, check_finite
from ttbot.anticipation.rbf_basis import RbfBasis, greedy


def ridge_diagonal(basis: RbfBasis) -> np.ndarray:
    """P's diagonal: 1 on the RBF weights, 0 on the terminal indicators."""
    p = np.ones(basis.dim)
    p[[basis.s0_index, basis.s1_index]] = 0.0
    return p


def check_weights(basis: RbfBasis, w, name: str = "w") -> np.ndarray:
    w = np.asarray(w, float)
    if w.shape != (basis.dim,):
        raise ValueError(f"{name} has shape {w.shape}, the basis has dim phi = 4K + 2 = {basis.dim}")
    check_finite(w, name)
    return w


def _terminal_index(basis: RbfBasis, kind: int) -> int:
    return basis.s0_index if kind == S0 else basis.s1_index


@dataclass
class Prepared:
    """A sample set's features under a basis and the policy-independent parts of the sums
    (unnormalised: sum_l, not (1/L) sum_l)."""

    basis: RbfBasis
    L: int
    psi: np.ndarray  # (N, K) features of the state table
    A_fixed: np.ndarray  # (d, d) sum phi phi^T - sum over transitions into s_0 / s_1 of phi e_T^T
    b: np.ndarray  # (d,) sum phi r
    pair_action: np.ndarray  # (M,) a of the samples with continuous s and s'
    pair_psi: np.ndarray  # (M, K) psi(s) of those samples
    pair_psi_next: np.ndarray  # (M, K) psi(s')

    @classmethod
    def build(cls, basis: RbfBasis, samples: Samples) -> "Prepared":
        basis.check()
        samples.check()
        if samples.table.shape[1] != basis.n:
            raise ValueError(f"samples have {samples.table.shape[1]}-dimensional states, the basis {basis.n}")
        K, d, N = basis.K, basis.dim, len(samples.table)
        psi = basis.psi(samples.table)
        A, b = np.zeros((d, d)), np.zeros(d)
        cont = samples.kind == CONTINUOUS
        for a in range(N_ACTIONS):
            blk = basis.block(a)
            sel = cont & (samples.action == a)
            rows = samples.state[sel]
            count = np.bincount(rows, minlength=N).astype(float)
            used = np.flatnonzero(count)
            A[blk, blk] += psi[used].T @ (psi[used] * count[used, None])
            b[blk] += psi.T @ np.bincount(rows, weights=samples.reward[sel], minlength=N)
            for t in (S0, S1):
                into = np.bincount(samples.state[sel & (samples.next_kind == t)], minlength=N).astype(float)
                A[blk, _terminal_index(basis, t)] -= psi.T @ into
        for t in (S0, S1):
            own = samples.kind == t  # (s_t, ., r, end): phi = e_T, phi' = 0
            A[_terminal_index(basis, t), _terminal_index(basis, t)] += own.sum()
            b[_terminal_index(basis, t)] += samples.reward[own].sum()
        pair = cont & (samples.next_kind == CONTINUOUS)
        return cls(basis, len(samples), psi, A, b, samples.action[pair].astype(np.int64),
                   psi[samples.state[pair]], psi[samples.next_state[pair]])

    def next_policy(self, w: np.ndarray) -> np.ndarray:
        """pi(s') of the continuous next states (M,) under the greedy policy of w."""
        return greedy(self.basis.q(self.pair_psi_next, w))

    def sums(self, pi_next: np.ndarray):
        """(sum phi (phi - phi')^T, sum phi r), unnormalised, for the policy that takes pi_next
        at the continuous next states."""
        A = self.A_fixed.copy()
        group = self.pair_action * N_ACTIONS + pi_next
        order = np.argsort(group, kind="stable")
        bounds = np.searchsorted(group[order], np.arange(N_ACTIONS * N_ACTIONS + 1))
        for g in range(N_ACTIONS * N_ACTIONS):
            idx = order[bounds[g]:bounds[g + 1]]
            if len(idx):
                a, a_next = divmod(g, N_ACTIONS)
                A[self.basis.block(a), self.basis.block(a_next)] -= self.pair_psi[idx].T @ self.pair_psi_next[idx]
        return A, self.b.copy()

    def normalised(self, w: np.ndarray):
        """A~, b~ of eqs. (1) and (2) under the greedy policy of w."""
        A, b = self.sums(self.next_policy(check_weights(self.basis, w)))
        return A / self.L, b / self.L


def solve(A: np.ndarray, b: np.ndarray, ridge: np.ndarray) -> np.ndarray:
    """(A + diag(ridge))^-1 b; ValueError when that is singular."""
    try:
        w = np.linalg.solve(A + np.diag(ridge), b)
    except np.linalg.LinAlgError:
        raise ValueError("A~ + lambda P is singular: increase the ridge lambda") from None
    if not np.isfinite(w).all():
        raise ValueError("the LSTD-Q solve gave non-finite weights: increase the ridge lambda")
    return w


def check_ridge(ridge: float) -> float:
    if not (np.isfinite(ridge) and ridge >= 0):
        raise ValueError(f"ridge lambda must be finite and >= 0, got {ridge}")
    return float(ridge)


def lstdq(prep: Prepared, w_policy: np.ndarray, ridge: float) -> np.ndarray:
    """One LSTD-Q step: w' = (A~ + lambda P)^-1 b~ with A~, b~ of the greedy policy of w_policy."""
    A, b = prep.normalised(w_policy)
    return solve(A, b, check_ridge(ridge) * ridge_diagonal(prep.basis))
