"""The anticipation table's rules and intervals (python/ttbot/anticipation/reaction_table.py) on
episodes whose answers are known by construction."""

from __future__ import annotations

import numpy as np
import pytest

from ttbot.anticipation import mdp_states, policy_cv
from ttbot.anticipation import reaction_table as rt
from ttbot.anticipation.episodes import Episode
from ttbot.anticipation.policy_model import PolicyModel


def _world(n=120, R=3, seed=0):
    """Balls with a true region; the decision steps cover tau = -0.4 .. +0.3 s every 1/30 s. A
    move to the ball's own pose succeeds until tau = +0.05 s, any other pose only before
    tau = -0.2 s (time enough to reach every region from anywhere); the prediction's region
    (state entry 3, through region_of) is right from tau = -0.1 s on, before that it says middle."""
    rng = np.random.default_rng(seed)
    tau = np.round(np.arange(-0.4, 0.3 + 1e-9, 1 / 30), 6)
    T = len(tau)
    region = rng.integers(0, 3, n)
    y_of = np.array([-0.5, 0.0, 0.5])
    eps, states, taus = [], [], []
    for e in range(n):
        out = -np.ones((T, 3, R), np.int8)
        for p in range(3):
            ok = tau <= (0.05 if p == region[e] else -0.2)
            out[ok, p, :] = 1
        d = np.zeros((T, 27))
        d[:, 0] = tau + 0.45
        d[:, 1] = d[:, 2] = 1
        d[:, 3] = np.where(tau >= -0.1, y_of[region[e]], 0.0)
        d[:, 4] = 1.0
        d[:, 5] = np.where(tau >= -0.1, 0.01, 0.2)
        d[:, 6] = 0.01
        states.append(d)
        eps.append(Episode(d[:, list(mdp_states.STATE_INDEX)], out))
        taus.append(tau.copy())
    return mdp_states.SetEpisodes(eps, states, taus, np.arange(n) // 3, region)


def test_step_at_moves_at_the_first_step_at_or_after_tau_and_never_after_the_window():
    tau = np.array([-0.3, -0.2, 0.0, 0.2])
    assert rt.step_at(tau, -0.5) == 0  # before the window opens: its first step
    assert rt.step_at(tau, -0.2) == 1
    assert rt.step_at(tau, -0.1) == 2
    assert rt.step_at(tau, 0.25) is None  # the window ended: no move


def test_each_rule_scores_what_the_construction_says():
    se = _world()
    n = len(se)
    # Early, every pose works; at -0.1 s only the ball's own pose: a fixed pose then gets its share.
    assert rt.rule_success(se, rt.fixed_pose(1), -0.3).mean() == 1.0
    share = np.mean(se.true_region == 1)
    assert rt.rule_success(se, rt.fixed_pose(1), -0.1).mean() == pytest.approx(share)
    # The prediction is right from -0.1 s to +0.05 s, the oracle always (until +0.05 s).
    assert rt.rule_success(se, rt.prediction_poses(se), 0.0).mean() == 1.0
    assert rt.rule_success(se, rt.prediction_poses(se), -0.15).mean() == pytest.approx(share)  # says middle
    assert rt.rule_success(se, rt.oracle_poses(se), 0.03).mean() == 1.0  # moves at +1/30 s
    assert rt.rule_success(se, rt.oracle_poses(se), 0.1).mean() == 0.0
    assert n == 120


def test_the_table_chooses_on_train_and_the_learned_policy_learns_to_move_in_time():
    train, test = _world(seed=1), _world(seed=2)
    basis, res = policy_cv.fit(train.episodes, 25, 1.0, 1e-7)
    assert res.converged
    policy = PolicyModel(np.asarray(mdp_states.STATE_INDEX), basis, res.weights)
    r = rt.table(train, test, test, policy)
    rows = r["rows"]
    assert rows["fixed"]["success"] == 1.0 and rows["fixed"]["tau_s"] <= -0.2 + 1e-9  # early enough
    assert rows["oracle"]["success"] == 1.0
    assert rows["learned"]["success"] >= 0.95
    for k, v in rows.items():
        assert v["ci95"][0] <= v["success"] <= v["ci95"][1], k
        assert v["n"] == len(test) and v["repetitions"] == 3
    # Fig. 8: the truth curve is flat at 1 up to +0.05 s, the prediction curve reaches it at -0.1 s.
    f8 = r["fig8"]
    tau = np.asarray(f8["tau_s"])
    assert np.all(np.asarray(f8["truth"])[tau <= 0.05] == 1.0)
    assert np.all(np.asarray(f8["truth"])[tau > 0.06] == 0.0)
    assert np.asarray(f8["prediction"])[np.argmin(np.abs(tau + 0.1))] == 1.0


def test_the_bootstrap_interval_is_over_rallies():
    """All of a rally's balls move together: with one rally all successes and one all failures the
    interval spans 0..1; with every rally alike it is a point."""
    s = np.r_[np.ones((5, 2)), np.zeros((5, 2))]
    groups = np.r_[np.zeros(5), np.ones(5)]
    lo, hi = rt.bootstrap_ci(s, groups, draws=500)
    assert lo == 0.0 and hi == 1.0
    same = np.tile([[1.0, 0.0]], (10, 1))
    assert rt.bootstrap_ci(same, np.arange(10)) == [0.5, 0.5]
    # Wider over 10 rallies than over the same 50 balls as independent groups.
    rng = np.random.default_rng(3)
    rally_rate = rng.uniform(0, 1, 10)
    s = (rng.uniform(size=(50, 5)) < np.repeat(rally_rate, 5)[:, None]).astype(float)
    w_rally = np.diff(rt.bootstrap_ci(s, np.repeat(np.arange(10), 5)))[0]
    w_ball = np.diff(rt.bootstrap_ci(s, np.arange(50)))[0]
    assert w_rally > w_ball
