"""How a reaction policy does on simulated outcome tables (episodes.py): the anticipation paper's
success rates (Sec. IV: a fixed pose, the pose from the prediction at a fixed time, the learned
policy, the oracle) from the same per-(step, pose, repetition) outcomes.

A policy is walked through an episode's decision steps t = 0..T-1; the first step whose action
is a pose p (action p + 1) ends the episode with outcomes[t, p, r]; an episode without a move
is a failure (the window ended, episodes.py). Every function returns the success of each
(episode, repetition), (E, R) float 0/1, so that callers can average or bootstrap over rallies.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ttbot.anticipation.episodes import N_ACTIONS, N_POSES, Episode, check_episodes
from ttbot.anticipation.lstdq import check_weights
from ttbot.anticipation.rbf_basis import RbfBasis, greedy


def first_move_success(episodes: Sequence[Episode], actions: Sequence[np.ndarray]) -> np.ndarray:
    """Success (E, R) of taking actions[e][t] (0 wait, 1..3 pose) at each step of episode e."""
    _, R = check_episodes(episodes)
    if len(actions) != len(episodes):
        raise ValueError(f"{len(actions)} action sequences for {len(episodes)} episodes")
    out = np.zeros((len(episodes), R))
    for i, (e, a) in enumerate(zip(episodes, actions)):
        a = np.asarray(a)
        if a.shape != (e.T,):
            raise ValueError(f"episode {i}: actions have shape {a.shape}, the episode has {e.T} steps")
        if not np.isin(a, np.arange(N_ACTIONS)).all():
            raise ValueError(f"episode {i}: actions must be in 0..{N_ACTIONS - 1}")
        moves = np.flatnonzero(a)
        if len(moves):
            t = moves[0]
            out[i] = np.asarray(e.outcomes)[t, a[t] - 1] > 0
    return out


def greedy_actions(basis: RbfBasis, w: np.ndarray, episodes: Sequence[Episode]) -> list:
    """argmax_a Q^(s_t, a) at every step of every episode (ties to the lowest action)."""
    w = check_weights(basis, w)
    lengths = [e.T for e in episodes]
    q = basis.q(basis.psi(np.concatenate([np.asarray(e.states, float) for e in episodes])), w)
    return np.split(greedy(q), np.cumsum(lengths)[:-1])


def greedy_success(basis: RbfBasis, w: np.ndarray, episodes: Sequence[Episode]) -> np.ndarray:
    """Success (E, R) of the greedy policy of Q^(.; w)."""
    return first_move_success(episodes, greedy_actions(basis, w, episodes))


def fixed_success(episodes: Sequence[Episode], pose: int, step: int) -> np.ndarray:
    """Success (E, R) of moving to pose p (0..2) at step `step`; an episode shorter than that
    never moves (failure)."""
    if pose not in range(N_POSES):
        raise ValueError(f"pose {pose} is not one of 0..{N_POSES - 1}")
    if step < 0:
        raise ValueError(f"step {step} must be >= 0")
    return choice_success(episodes, [np.full(e.T, pose) for e in episodes], step)


def choice_success(episodes: Sequence[Episode], poses: Sequence[np.ndarray], step: int) -> np.ndarray:
    """Success (E, R) of moving at step `step` to the pose poses[e][step] (0..2) given per step
    (e.g. the region of the target prediction at that step, or of the true hitting point)."""
    actions = []
    for i, (e, p) in enumerate(zip(episodes, poses)):
        p = np.asarray(p)
        if p.shape != (e.T,) or not np.isin(p, np.arange(N_POSES)).all():
            raise ValueError(f"episode {i}: poses must be ({e.T},) in 0..{N_POSES - 1}")
        a = np.zeros(e.T, np.int64)
        if step < e.T:
            a[step] = p[step] + 1
        actions.append(a)
    return first_move_success(episodes, actions)
