"""Online LSTD-Q in play (python/ttbot/anticipation/online_play.py): the MDP transitions a ball's
decisions and result give, and what the learner does with them."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from ttbot.anticipation import mdp_states, policy_cv
from ttbot.anticipation import online_play as op
from ttbot.anticipation.episodes import CONTINUOUS, S0, S1, WAIT, from_episodes
from ttbot.anticipation.policy_model import PolicyModel
from test_reaction_table import _world


_STATES = _world(n=3, R=1, seed=9).decision_states[2]  # states like the training ones


def _d(flight, k, action=0, applied=False, version=7, source=0):
    state = _STATES[4 + 3 * k]
    return SimpleNamespace(flight_id=flight, step_source=source, state=state, action=action, applied=applied,
                           policy_version=version)


def _result(flight, ok):
    return SimpleNamespace(flight_id=flight, utime=1000 * flight, hit=ok, over_net=ok, on_opponent_half=ok)


def test_a_balls_transitions_are_the_mdps():
    waits_then_move = [_d(1, 0), _d(1, 1), _d(1, 2, action=2, applied=True), _d(1, 3)]
    t = op.flight_transitions(waits_then_move, ok=True)
    assert [(a, kind) for _, a, _, _, kind in t] == [(WAIT, CONTINUOUS), (WAIT, CONTINUOUS), (2, S1)]
    np.testing.assert_array_equal(t[0][3], waits_then_move[1].state)  # wait leads to the next frame
    assert op.flight_transitions(waits_then_move, ok=False)[-1][4] == S0
    # No move: the window's end is a failure. A move the arm did not start counts as a wait.
    t = op.flight_transitions([_d(1, 0), _d(1, 1, action=3, applied=False), _d(1, 2)], ok=True)
    assert [(a, kind) for _, a, _, _, kind in t] == [(WAIT, CONTINUOUS), (WAIT, CONTINUOUS), (WAIT, S0)]
    assert all(r == 0.0 for _, _, r, _, _ in t)


def _learner(frozen):
    train = _world(n=60, R=2, seed=4)
    basis, res = policy_cv.fit(train.episodes, 20, 1.0, 1e-5)
    policy = PolicyModel(np.asarray(mdp_states.STATE_INDEX), basis, res.weights, epsilon=0.1)
    samples = from_episodes(train.episodes)
    online = None if frozen else op.initial_online(policy, samples, 1e-5)
    return op.OnlineLearner(policy, online, version=7, lspi_every=2), len(samples)


def test_the_learner_adds_each_balls_transitions_solves_and_versions_the_policy():
    learner, L0 = _learner(frozen=False)
    w0 = learner.policy.weights.copy()
    for d in (_d(5, 0), _d(5, 1), _d(5, 2, action=1, applied=True), _d(5, 0, source=1)):  # a ball-state step: ignored
        learner.on_decision(d)
    p = learner.on_result(_result(5, ok=False))
    assert learner.online.L == L0 + 3 and learner.version == 8 and p.epsilon == 0.1
    assert np.abs(p.weights - w0).max() > 1e-6
    np.testing.assert_allclose(p.weights, learner.online.direct_solve(), atol=1e-8)
    rec = learner.records[-1]
    assert (rec.returned, rec.moved, rec.pose, rec.policy_version, rec.n_decisions) == (False, True, 1, 7, 3)
    # The second ball triggers the LSPI re-run on the grown D (lspi_every = 2).
    for d in (_d(6, 0), _d(6, 1)):
        learner.on_decision(d)
    learner.on_result(_result(6, ok=True))
    assert learner.lspi_runs and learner.lspi_runs[0]["samples"] == L0 + 5 and learner.version == 9
    # A result without decisions (a ball it never followed) changes nothing.
    assert learner.on_result(_result(99, ok=True)) is None and len(learner.records) == 2


def test_online_every_result_is_answered_and_timings_stay_out_of_the_summary():
    """A held result (executive.result_hold) waits for a push after it, so the online learner
    answers every result: what it learned, or the unchanged policy under the next version; frozen,
    none. The summary holds no wall-clock figure (a rerun's summary is byte-identical)."""
    learner, L0 = _learner(frozen=False)
    for d in (_d(5, 0), _d(5, 1)):
        learner.on_decision(d)
    p = learner.answer(_result(5, ok=True))
    assert learner.version == 8 and learner.online.L == L0 + 2
    w = p.weights.copy()
    q = learner.answer(_result(99, ok=True))  # no decisions: nothing learned, answered all the same
    assert q is not None and learner.version == 9 and learner.online.L == L0 + 2
    np.testing.assert_array_equal(q.weights, w)
    assert len(learner.update_ms) == 1 and set(learner.timings()) == {"update_ms_p50", "update_ms_max", "lspi_run_s"}
    assert not {"update_ms_p50", "update_ms_max"} & set(learner.summary())
    frozen, _ = _learner(frozen=True)
    assert frozen.answer(_result(3, ok=True)) is None and frozen.version == 7
    from ttbot.dataset import table as tbl

    assert tbl.timings_path(Path("/x/online.json")) == Path("/x/online.timings.json")


def test_the_online_run_holds_each_result_and_the_frozen_run_does_not(tmp_path):
    """ttbot-rt's config of the two runs, read by ttbot-rt's own loader: executive.result_hold
    online (the learner answers every result), not frozen (nothing answers)."""
    from ttbot import _core, paths
    from ttbot import overrides as ov

    base = dict(player="A", duration_s=10.0, policy=Path("p"), gp=Path("g"), data=Path("d"), outcomes=Path("o"),
                out=Path("x"))
    for frozen in (False, True):
        o = op.play_overrides(op.OnlineRun(**base, frozen=frozen), Path("p.policy"), "udpm://239.255.76.67:7667?ttl=0")
        o["strike"].pop("policy_model", None)  # the test has no policy file; the hold does not need one
        o.get("perception", {}).pop("target_model", None)
        f = tmp_path / f"{frozen}.yaml"
        f.write_text(_core.config_yaml(str(paths.default_config()), ov.dump(o)))
        assert _core.load_config(str(f))["executive"]["result_hold"] is (not frozen)


def test_ttbot_rt_refuses_a_result_hold_it_could_not_keep(rt, tmp_path):
    """executive.result_hold waits with the world's clock still: on the realtime clock it cannot;
    ttbot-rt exits 2 naming the key (and accepts it on the fast clock)."""
    import subprocess

    cfg = tmp_path / "hold.yaml"
    for clock, code in (("realtime", 2), ("fast", 0)):
        cfg.write_text(f"executive: {{clock: {clock}, duration_s: 0.05, result_hold: true}}\n")
        p = subprocess.run([str(rt), "--config", str(cfg), "--lcm-url", "memq://"], capture_output=True, text=True,
                           timeout=120)
        assert p.returncode == code, p.stderr
        assert (code == 0) or ("executive.result_hold: only with clock fast" in p.stderr), p.stderr


def test_the_log_check_hears_what_a_learner_hearing_everything_would(tmp_path):
    """heard_in_log reads TT_DECISION and TT_STROKE_RESULT back from an LCM log and keeps the ball
    records a learner fed every message keeps; a learner that missed one decision differs (the run
    is then played again)."""
    import lcm

    from ttbot import msgs

    def decision(flight, k, action=0, applied=False):
        m = msgs.decision_t()
        m.utime, m.flight_id, m.step_source = 1000 * flight + k, flight, 0
        m.state = list(_STATES[4 + 3 * k])
        m.n_state = len(m.state)
        m.action, m.applied, m.policy_version = action, applied, 7
        return m

    def result(flight, ok):
        m = msgs.stroke_result_t()
        m.utime, m.flight_id, m.hit, m.over_net, m.on_opponent_half = 1000 * flight + 99, flight, ok, ok, ok
        return m

    stream = [("TT_DECISION", decision(5, 0)), ("TT_DECISION", decision(5, 1, action=2, applied=True)),
              ("TT_STROKE_RESULT", result(5, True)), ("TT_DECISION", decision(6, 0)),
              ("TT_DECISION", decision(6, 1)), ("TT_STROKE_RESULT", result(6, False))]
    log = lcm.EventLog(str(tmp_path / "run.lcmlog"), "w", overwrite=True)
    for k, (channel, m) in enumerate(stream):
        log.write_event(k, channel, m.encode())
    log.close()
    everything, missing_one = _learner(frozen=True)[0], _learner(frozen=True)[0]
    for k, (channel, m) in enumerate(stream):
        for ear in (everything, missing_one) if k != 3 else (everything,):  # one lost decision
            (ear.on_decision if channel == "TT_DECISION" else ear.on_result)(m)
    logged = op.heard_in_log(tmp_path / "run.lcmlog")
    assert logged == [b.__dict__ for b in everything.records] and len(logged) == 2
    assert logged[0]["moved"] and logged[0]["pose"] == 2 and logged[1]["n_decisions"] == 2
    assert logged != [b.__dict__ for b in missing_one.records]


def test_a_frozen_learner_records_and_never_pushes():
    learner, _ = _learner(frozen=True)
    learner.on_decision(_d(3, 0, action=2, applied=True))
    assert learner.on_result(_result(3, ok=True)) is None
    assert learner.version == 7 and learner.records[0].returned
    s = learner.summary()
    assert s["balls"] == 1 and s["success"] == 1.0


def test_wilson_interval():
    lo, hi = op.wilson(80, 100)
    assert lo == pytest.approx(0.7112, abs=1e-3) and hi == pytest.approx(0.8666, abs=1e-3)
    assert op.wilson(0, 0) == [0.0, 1.0]


def test_newcombe_interval_of_a_difference_matches_his_example():
    """Newcombe (1998), Stat. Med. 17:873, Table II, example (a): 56/70 - 48/80, method 10."""
    from ttbot.anticipation.in_play import newcombe

    lo, hi = newcombe(56, 70, 48, 80)
    assert lo == pytest.approx(0.0524, abs=5e-4) and hi == pytest.approx(0.3339, abs=5e-4)


def _summary(returned):
    return {"balls_detail": [{"returned": bool(v)} for v in returned]}


def test_seeds_pool_each_runs_last_balls_with_wilson_and_newcombe_intervals():
    """Two seeds' last 100 balls pooled: the counts by hand, Wilson's interval of 175/200 from its
    formula, and the difference's interval from Newcombe's method 10 on the two Wilson intervals."""
    runs = [{"seed": 3, "online": _summary([0] * 40 + [1] * 90 + [0] * 10), "frozen": _summary([1] * 95 + [0] * 5)},
            {"seed": 4, "online": _summary([1] * 85 + [0] * 15), "frozen": _summary([0] * 7 + [1] * 92 + [0] * 1)}]
    p = op.pooled(runs, last=100)
    assert p["seeds"] == [3, 4]
    assert (p["online"]["returned"], p["online"]["balls"]) == (175, 200)  # the first 40 of seed 3 are not among the last
    assert (p["frozen"]["returned"], p["frozen"]["balls"]) == (187, 200)
    z, n, ph = 1.959963984540054, 200, 175 / 200
    centre, half = (ph + z * z / (2 * n)) / (1 + z * z / n), z * np.sqrt(ph * (1 - ph) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    np.testing.assert_allclose(p["online"]["ci95"], [centre - half, centre + half], rtol=1e-12)
    assert p["difference_points"] == pytest.approx(-6.0)
    (l1, u1), (l2, u2) = p["online"]["ci95"], p["frozen"]["ci95"]
    d = 0.875 - 0.935
    lo, hi = d - np.hypot(0.875 - l1, u2 - 0.935), d + np.hypot(u1 - 0.875, 0.935 - l2)
    np.testing.assert_allclose(p["difference_ci95_points"], [100 * lo, 100 * hi], rtol=1e-12)
    assert p["difference_ci95_points"][0] < -6.0 < p["difference_ci95_points"][1] < 0.5

