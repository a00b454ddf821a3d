"""The anticipation paper's MDP as samples (Wang et al. 2011, Sec. II-A; ALGORITHMS.md part A).

An :class:`Episode` is one incoming ball: ``states`` (T, n), the continuous state at each
decision step of its window (racket frames, 60 Hz), and ``outcomes`` (T, 3, R) int8 in {+1, -1},
the simulated outcome of starting the move to pose p (0 forehand, 1 middle, 2 backhand) at
step t, in repetition r. Actions are decision_t.ACTION_*: 0 wait, 1 forehand, 2 middle,
3 backhand, so pose p is action p + 1.

Samples (s, a, r, s') of an episode (:func:`from_episodes`):

- wait at t < T-1: (s_t, 0, 0, s_{t+1}); wait at T-1: (s_{T-1}, 0, 0, s_0): a window that ends
  without a move is a failure;
- move, for every t, pose p and repetition r: (s_t, p+1, 0, s_1 if the outcome is +1 else s_0);
- the terminal states' own samples (s_0, 0, -1, end) and (s_1, 0, +1, end), once per set.

Reading of the paper: its reward is -1/+1 "in the terminal states", and Q(s_0, .) = -1,
Q(s_1, .) = +1. Here the reward is paid *on* the terminal state itself, by its own sample to
"end" (phi(end, .) = 0), so the weights of the terminal indicators phi_1, phi_2 learn exactly
-1 and +1 and every transition into a terminal state has reward 0; with no discount (the MDP is
episodic), Q(s_t, pose) is then the expected outcome 2 q - 1. phi(s_0, a) does not depend on a,
so one sample per terminal state is enough (the LSTD-Q rows of phi_1, phi_2 hold only these).

Storage (:class:`Samples`): states are rows of one table, each sample refers to its state and
next state by row, with a kind (CONTINUOUS, S0, S1, END); a set of ~500 episodes x 40 steps x
(1 + 3 x 5) samples has 300k samples but only 20k distinct states, and the LSTD-Q sums
(lstdq.py) work on the table's features.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

N_ACTIONS = 4  # decision_t.ACTION_*
WAIT = 0
N_POSES = 3
CONTINUOUS, S0, S1, END = 0, 1, 2, 3  # kinds of a sample's state / next state
KIND_NAMES = ("continuous", "s_0", "s_1", "end")


def check_finite(x, what: str) -> None:
    """ValueError naming `what` and the index of its first non-finite value."""
    bad = ~np.isfinite(np.asarray(x, float))
    if bad.any():
        raise ValueError(f"{what}: a non-finite value at {np.argwhere(bad)[0].tolist()}")


@dataclass(frozen=True)
class Episode:
    states: np.ndarray  # (T, n) float, the state at each decision step
    outcomes: np.ndarray  # (T, 3, R) int8 in {+1, -1}: moving to pose p at step t, repetition r

    @property
    def T(self) -> int:
        return len(self.states)


def check_episodes(episodes: Sequence[Episode]) -> tuple:
    """(n, R) of a list of episodes; ValueError naming the episode and what is wrong."""
    if len(episodes) == 0:
        raise ValueError("no episodes")
    n = R = None
    for i, e in enumerate(episodes):
        s, o = np.asarray(e.states), np.asarray(e.outcomes)
        if s.ndim != 2 or len(s) < 1:
            raise ValueError(f"episode {i}: states must be (T, n) with T >= 1, got shape {s.shape}")
        if o.ndim != 3 or o.shape[:2] != (len(s), N_POSES) or o.shape[2] < 1:
            raise ValueError(f"episode {i}: outcomes must be (T, 3, R) = ({len(s)}, 3, R >= 1), "
                             f"got shape {o.shape}")
        check_finite(s, f"episode {i}: states")
        if not np.isin(o, (-1, 1)).all():
            raise ValueError(f"episode {i}: outcomes must be +1 or -1, found {np.setdiff1d(o, (-1, 1))[:3].tolist()}")
        if n is None:
            n, R = s.shape[1], o.shape[2]
        if s.shape[1] != n:
            raise ValueError(f"episode {i}: states have {s.shape[1]} dimensions, episode 0 has {n}")
        if o.shape[2] != R:
            raise ValueError(f"episode {i}: {o.shape[2]} repetitions, episode 0 has {R}")
    return n, R


@dataclass
class Samples:
    """L samples (s, a, r, s') over a table of N continuous states (n dimensions)."""

    table: np.ndarray  # (N, n) float
    kind: np.ndarray  # (L,) int8: CONTINUOUS, S0 or S1
    state: np.ndarray  # (L,) int64: row of s in table (-1 unless CONTINUOUS)
    action: np.ndarray  # (L,) int8 in 0..3
    reward: np.ndarray  # (L,) float
    next_kind: np.ndarray  # (L,) int8: CONTINUOUS, S0, S1 or END
    next_state: np.ndarray  # (L,) int64: row of s' in table (-1 unless CONTINUOUS)

    def __len__(self) -> int:
        return len(self.action)

    @property
    def s(self) -> np.ndarray:
        """(L, n) states; NaN rows for a terminal state."""
        return _rows(self.table, self.state, self.kind == CONTINUOUS)

    @property
    def s_next(self) -> np.ndarray:
        """(L, n) next states; NaN rows unless continuous."""
        return _rows(self.table, self.next_state, self.next_kind == CONTINUOUS)

    def check(self) -> None:
        """ValueError naming the first field that is not a valid sample set."""
        t = np.asarray(self.table)
        if t.ndim != 2:
            raise ValueError(f"table must be (N, n), got shape {t.shape}")
        check_finite(t, "table")
        L = len(self.action)
        for name in ("kind", "state", "reward", "next_kind", "next_state"):
            if np.shape(getattr(self, name)) != (L,):
                raise ValueError(f"{name} has shape {np.shape(getattr(self, name))}, action has ({L},)")
        if not np.isin(self.action, np.arange(N_ACTIONS)).all():
            raise ValueError(f"action must be in 0..{N_ACTIONS - 1}")
        check_finite(self.reward, "reward")
        if not np.isin(self.kind, (CONTINUOUS, S0, S1)).all():
            raise ValueError("kind must be CONTINUOUS, S0 or S1")
        if not np.isin(self.next_kind, (CONTINUOUS, S0, S1, END)).all():
            raise ValueError("next_kind must be CONTINUOUS, S0, S1 or END")
        if ((self.kind != CONTINUOUS) & (self.next_kind != END)).any():
            raise ValueError("a terminal state's sample must lead to END")
        for name, kinds in (("state", self.kind), ("next_state", self.next_kind)):
            rows = np.asarray(getattr(self, name))
            c = kinds == CONTINUOUS
            if ((rows[c] < 0) | (rows[c] >= len(t))).any():
                raise ValueError(f"{name} has rows outside the table's 0..{len(t) - 1}")


def _rows(table, idx, ok):
    out = np.full((len(idx), table.shape[1]), np.nan)
    out[ok] = table[idx[ok]]
    return out


def from_episodes(episodes: Sequence[Episode]) -> Samples:
    """The MDP's samples of a list of episodes (module doc), vectorised; the table is every
    episode's states in order."""
    check_episodes(episodes)
    table = np.concatenate([np.asarray(e.states, float) for e in episodes])
    lengths = np.array([e.T for e in episodes])
    first = np.r_[0, np.cumsum(lengths)[:-1]]
    N = len(table)
    rows = np.arange(N)
    last = np.zeros(N, bool)
    last[first + lengths - 1] = True
    # Wait: to the next step's state, or to s_0 at the window's end.
    wait_next_kind = np.where(last, S0, CONTINUOUS).astype(np.int8)
    wait_next = np.where(last, -1, rows + 1)
    # Move: outcomes flattened as (N, 3, R); every (row, pose, repetition) is a sample.
    out = np.concatenate([np.asarray(e.outcomes, np.int8) for e in episodes])
    R = out.shape[2]
    move_row = np.repeat(rows, N_POSES * R)
    move_action = np.tile(np.repeat(np.arange(1, N_ACTIONS, dtype=np.int8), R), N)
    move_next_kind = np.where(out.reshape(-1) > 0, S1, S0).astype(np.int8)
    n_move = len(move_row)
    terminal = 2
    cont = np.int8(CONTINUOUS)
    return Samples(
        table=table,
        kind=np.r_[np.full(N + n_move, cont), np.int8(S0), np.int8(S1)].astype(np.int8),
        state=np.r_[rows, move_row, -1, -1].astype(np.int64),
        action=np.r_[np.zeros(N, np.int8), move_action, np.zeros(terminal, np.int8)].astype(np.int8),
        reward=np.r_[np.zeros(N + n_move), -1.0, 1.0],
        next_kind=np.r_[wait_next_kind, move_next_kind, np.int8(END), np.int8(END)].astype(np.int8),
        next_state=np.r_[wait_next, np.full(n_move, -1), -1, -1].astype(np.int64),
    )


def concat(a: Samples, b: Samples) -> Samples:
    """a's samples then b's, over one table (b's rows shifted)."""
    off = len(a.table)
    shift = lambda idx, kinds: np.where(kinds == CONTINUOUS, idx + off, -1)
    return Samples(np.concatenate([a.table, b.table]), np.r_[a.kind, b.kind].astype(np.int8),
                   np.r_[a.state, shift(b.state, b.kind)].astype(np.int64), np.r_[a.action, b.action].astype(np.int8),
                   np.r_[a.reward, b.reward], np.r_[a.next_kind, b.next_kind].astype(np.int8),
                   np.r_[a.next_state, shift(b.next_state, b.next_kind)].astype(np.int64))
