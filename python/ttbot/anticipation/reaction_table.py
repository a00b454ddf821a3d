"""The anticipation paper's table and its Fig. 6 and Fig. 8 (Wang et al. 2011, Sec. IV;
ALGORITHMS.md part A, Experiments), from the outcome tables (outcomes.py) and the MDP episodes
(mdp_states.py).

Reaction times. A fixed-time rule moves at the reaction time tau* relative to the opponent's
contact, on the grid :data:`TAU_GRID` (-0.4 s to +0.3 s every 1/30 s, the outcome files' default
step): in an episode it moves at the first decision step whose tau >= tau* (the earliest step when
tau* comes before the window opens: the robot cannot decide before it has seen the swing; no move,
a failure, when tau* comes after the window). The paper's Fig. 8 has the same axis, "the time left
to move". Placing a move by the contact time uses the simulator's truth: that is what the paper's
baselines do, and it is only for these baselines (the learned policy decides from its state).

Rows (each chosen on the training set, then scored once on the test set):

- ``fixed``: the best single pose at its best reaction time;
- ``prediction``: the pose of the region of the target prediction's mean X at the best reaction time;
- ``learned``: the learned policy (greedy, lspi.py) on its own states;
- ``oracle``: the pose of the true hitting point's region, at its best reaction time;
- ``other_fixed``, ``other_learned``: the fixed row's (pose, tau*) and the learned policy on the
  other players' set.

Each row is the success over every (incoming ball, repetition), with a 95 % percentile bootstrap
interval over rallies (:func:`bootstrap_ci`: rallies are drawn with replacement, all of a rally's
balls and repetitions together, 2000 draws, seeded).
"""

from __future__ import annotations

from typing import Callable, List, Optional

import numpy as np

from ttbot.anticipation import policy_eval
from ttbot.anticipation.episodes import Episode
from ttbot.anticipation.mdp_states import SetEpisodes
from ttbot.anticipation.policy_model import PolicyModel
from ttbot.regions import REGIONS

TAU_GRID = np.round(np.arange(-0.4, 0.3 + 1e-9, 1.0 / 30.0), 6)
BOOTSTRAP_DRAWS = 2000


def step_at(tau: np.ndarray, tau_star: float) -> Optional[int]:
    """The decision step of a move at tau* (module doc): None when the window ends before it."""
    later = np.flatnonzero(np.asarray(tau) >= tau_star - 1e-9)
    return int(later[0]) if len(later) else None


def rule_success(se: SetEpisodes, pose_at: Callable[[int, int], int], tau_star: float) -> np.ndarray:
    """Success (E, R) of moving at tau* to pose_at(e, step) (0..2) in each episode e."""
    R = se.episodes[0].outcomes.shape[2]
    out = np.zeros((len(se), R))
    for e, (ep, tau) in enumerate(zip(se.episodes, se.tau_s)):
        k = step_at(tau, tau_star)
        if k is not None:
            out[e] = ep.outcomes[k, int(pose_at(e, k))] > 0
    return out


def fixed_pose(pose: int) -> Callable[[int, int], int]:
    return lambda e, k: pose


def prediction_poses(se: SetEpisodes) -> Callable[[int, int], int]:
    regions = se.predicted_region()
    return lambda e, k: regions[e][k]


def oracle_poses(se: SetEpisodes) -> Callable[[int, int], int]:
    return lambda e, k: se.true_region[e]


def _policy_episodes(policy: PolicyModel, se: SetEpisodes) -> List[Episode]:
    """The set's episodes on the policy's own state entries."""
    return [Episode(policy.states(d), ep.outcomes) for ep, d in zip(se.episodes, se.decision_states)]


def learned_success(policy: PolicyModel, se: SetEpisodes) -> np.ndarray:
    """Success (E, R) of the policy, greedy, on the episodes' states."""
    return policy_eval.greedy_success(policy.basis, policy.weights, _policy_episodes(policy, se))


def bootstrap_ci(success: np.ndarray, groups: np.ndarray, draws: int = BOOTSTRAP_DRAWS, seed: int = 0) -> list:
    """95 % percentile interval of the mean success, rallies (groups) drawn with replacement."""
    success = np.asarray(success, float)
    uniq, inv = np.unique(groups, return_inverse=True)
    hits = np.bincount(inv, weights=success.sum(1), minlength=len(uniq))
    counts = np.bincount(inv, minlength=len(uniq)) * success.shape[1]
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, len(uniq), size=(draws, len(uniq)))
    rates = hits[pick].sum(1) / counts[pick].sum(1)
    return [float(np.percentile(rates, 2.5)), float(np.percentile(rates, 97.5))]


def row(success: np.ndarray, se: SetEpisodes, **extra) -> dict:
    return {"success": float(np.mean(success)), "ci95": bootstrap_ci(success, se.rally), "n": int(len(se)),
            "rallies": int(len(np.unique(se.rally))), "repetitions": int(success.shape[1]), **extra}


def curve(se: SetEpisodes, pose_at) -> np.ndarray:
    """Mean success at every tau* of TAU_GRID."""
    return np.array([rule_success(se, pose_at, t).mean() for t in TAU_GRID])


def table(train: SetEpisodes, test: SetEpisodes, other: Optional[SetEpisodes], policy: PolicyModel) -> dict:
    """The table's rows, Fig. 6 and Fig. 8 (module doc) as one JSON-ready dict."""
    # Choices on the training set only.
    fixed_train = np.array([curve(train, fixed_pose(p)) for p in range(3)])
    p_best, k_best = np.unravel_index(int(np.argmax(fixed_train)), fixed_train.shape)
    pred_train, oracle_train = curve(train, prediction_poses(train)), curve(train, oracle_poses(train))
    k_pred, k_oracle = int(np.argmax(pred_train)), int(np.argmax(oracle_train))
    t_fixed, t_pred, t_oracle = float(TAU_GRID[k_best]), float(TAU_GRID[k_pred]), float(TAU_GRID[k_oracle])

    rows = {
        "fixed": row(rule_success(test, fixed_pose(int(p_best)), t_fixed), test, pose=REGIONS[p_best], tau_s=t_fixed),
        "prediction": row(rule_success(test, prediction_poses(test), t_pred), test, tau_s=t_pred),
        "learned": row(learned_success(policy, test), test),
        "oracle": row(rule_success(test, oracle_poses(test), t_oracle), test, tau_s=t_oracle),
    }
    if other is not None:
        rows["other_fixed"] = row(rule_success(other, fixed_pose(int(p_best)), t_fixed), other,
                                  pose=REGIONS[p_best], tau_s=t_fixed)
        rows["other_learned"] = row(learned_success(policy, other), other)

    # Fig. 6: each pose at the fixed row's reaction time, on its own region and on the whole test set.
    fig6 = {}
    for p, name in enumerate(REGIONS):
        s = rule_success(test, fixed_pose(p), t_fixed)
        own = test.true_region == p
        fig6[name] = {"own_region": float(s[own].mean()) if own.any() else None, "n_own": int(own.sum()),
                      "all": float(s.mean()), "ci95_all": bootstrap_ci(s, test.rally)}
    # Fig. 8: success against the reaction time on the test set.
    fig8 = {"tau_s": TAU_GRID.tolist(), "prediction": curve(test, prediction_poses(test)).tolist(),
            "truth": curve(test, oracle_poses(test)).tolist(),
            "train_prediction": pred_train.tolist(), "train_truth": oracle_train.tolist()}
    learned_moves = _move_taus(policy, test)
    return {"rows": rows, "fig6": {"tau_s": t_fixed, **fig6}, "fig8": fig8,
            "train_choice": {"fixed": {"pose": REGIONS[p_best], "tau_s": t_fixed, "success": float(fixed_train.max())},
                             "prediction": {"tau_s": t_pred, "success": float(pred_train.max())},
                             "oracle": {"tau_s": t_oracle, "success": float(oracle_train.max())}},
            "learned_moves": learned_moves}


def _move_taus(policy: PolicyModel, se: SetEpisodes) -> dict:
    """When and where the learned policy moves on a set: its reaction times and poses."""
    actions = policy_eval.greedy_actions(policy.basis, policy.weights, _policy_episodes(policy, se))
    taus, poses, never = [], [0, 0, 0], 0
    for a, tau in zip(actions, se.tau_s):
        m = np.flatnonzero(a)
        if not len(m):
            never += 1
            continue
        taus.append(float(tau[m[0]]))
        poses[int(a[m[0]]) - 1] += 1
    q = np.percentile(taus, [10, 50, 90]).tolist() if taus else [None] * 3
    return {"tau_s_p10_p50_p90": q, "poses": dict(zip(REGIONS, poses)), "never_moved": never}
