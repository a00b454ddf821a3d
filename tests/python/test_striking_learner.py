"""The striking-point learner (python/ttbot/striking/learner.py): the join of plans and results
on the flight id and t_h, Sec. II-B applied to the joined pairs only, the state saved after every
stroke and reopened as it was."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ttbot import msgs
from ttbot.striking import learner as lrn
from ttbot.striking.database import Database


def _plan(flight, t_us, pos, safe=True):
    p = msgs.strike_plan_t()
    p.flight_id, p.hit_utime, p.hit_pos = flight, t_us, list(pos)
    p.safe, p.feasible, p.reason = safe, True, "" if safe else "joint_limit"
    return p


def _result(flight, t_us, reward, valid=True, returned=True):
    r = msgs.stroke_result_t()
    r.flight_id, r.reward_utime, r.reward, r.reward_valid = flight, t_us, reward, valid
    r.truth_reward = reward - 0.01
    r.hit = r.over_net = r.on_opponent_half = returned
    return r


def test_results_join_their_flights_plan_at_their_striking_time_and_nothing_else(tmp_path):
    state = lrn.LearnerState.open(tmp_path / "s", Database(capacity=3))
    L = lrn.StrikingLearner(state)
    # Flight 1: two plans; the result's t_h is the first one's (a replan was not used).
    L.on_plan(_plan(1, 1_000_000, [-1.6, -0.4, 1.0]))
    L.on_plan(_plan(1, 1_002_000, [-1.7, -0.4, 1.0]))
    t = L.on_result(_result(1, 1_000_000, 0.8))
    assert t.joined and t.position == [-1.6, -0.4, 1.0] and t.update == "appended"
    # A result without a plan of its flight, one whose t_h no plan has, one without a reward:
    # counted, skipped, the database unchanged.
    L.on_plan(_plan(3, 3_000_000, [-1.6, -0.3, 1.0]))
    for r in (_result(2, 2_000_000, 0.5), _result(3, 3_000_001, 0.5), _result(5, 5_000_000, 0.0, valid=False)):
        t = L.on_result(r)
        assert not t.joined and t.update.startswith("skipped") and t.position is None
    assert L.unjoined == 3 and state.database.N == 1
    # A plan the arm could not carry out is a trial: its point and (small) reward are stored.
    L.on_plan(_plan(4, 4_000_000, [-1.45, -0.3, 1.0], safe=False))
    t = L.on_result(_result(4, 4_000_000, 0.02))
    assert t.joined and t.position == [-1.45, -0.3, 1.0] and state.database.N == 2
    # Below U_N appended, then the replacement rule of eqs. (8)-(9) as Database.update applies it.
    for k, y in enumerate([-0.2, 0.6]):
        L.on_plan(_plan(10 + k, 10_000_000 + k, [-1.6, y, 1.0]))
        L.on_result(_result(10 + k, 10_000_000 + k, 0.1 * k))
    reference = Database(capacity=3)
    for t in state.trials:
        if t.joined:
            reference.update(np.asarray(t.position), t.reward)
    np.testing.assert_array_equal(state.database.positions, reference.positions)
    np.testing.assert_array_equal(state.database.rewards, reference.rewards)
    assert state.trials[-2].update == "appended"
    assert state.trials[-1].update in ("not stored", "replaced 0", "replaced 1", "replaced 2")
    # The message to push: version = trials done + 1, the database as it is.
    m = L.message()
    assert m.version == len(state.trials) + 1 and m.n_entries == 3


def test_the_saved_state_reopens_as_it_was_and_the_file_is_its_database(tmp_path):
    state = lrn.LearnerState.open(tmp_path, Database(capacity=50, gamma=0.3))
    L = lrn.StrikingLearner(state)
    rng = np.random.default_rng(4)
    for k in range(7):
        L.on_plan(_plan(k + 1, k, [-1.6 + 0.1 * rng.random(), -0.4 + 0.1 * rng.random(), 1.0]))
        L.on_result(_result(k + 1, k, float(rng.random())))
    again = lrn.LearnerState.open(tmp_path, None)
    assert again.done == 7 and [t.reward for t in again.trials] == [t.reward for t in state.trials]
    np.testing.assert_array_equal(again.database.positions, state.database.positions)
    assert again.database.gamma == 0.3 and again.database.capacity == 50
    on_disk = Database.load(tmp_path / lrn.DATABASE_FILE)
    np.testing.assert_array_equal(on_disk.rewards, state.database.rewards)
    assert json.loads((tmp_path / lrn.TRIALS_FILE).read_text())["database"]["capacity"] == 50
    # A database file one stroke behind its trials (a kill between the two writes) is rewritten.
    Database(capacity=50, gamma=0.3).save(tmp_path / lrn.DATABASE_FILE)
    lrn.LearnerState.open(tmp_path, None)
    assert Database.load(tmp_path / lrn.DATABASE_FILE).N == 7


def _strokes(n, seed=4):
    rng = np.random.default_rng(seed)
    return [(_plan(k + 1, k, [-1.6 + 0.1 * rng.random(), -0.4 + 0.1 * rng.random(), 1.0]),
             _result(k + 1, k, float(rng.random()), valid=k != 2)) for k in range(n)]


def test_a_resumed_learner_replays_its_trials_pushing_each_database_then_learns_on(tmp_path):
    strokes = _strokes(6)
    first = lrn.StrikingLearner(lrn.LearnerState.open(tmp_path / "a", Database(capacity=3)))
    pushed = [first.message()]
    for p, r in strokes:
        first.on_plan(p)
        first.on_result(r)
        pushed.append(first.message())
    # Killed after 4 strokes: the state on disk is the first 4 trials'.
    killed = lrn.StrikingLearner(lrn.LearnerState.open(tmp_path / "b", Database(capacity=3)))
    for p, r in strokes[:4]:
        killed.on_plan(p)
        killed.on_result(r)
    saved = (tmp_path / "b" / lrn.TRIALS_FILE).read_bytes()
    resumed = lrn.StrikingLearner(lrn.LearnerState.open(tmp_path / "b", Database(capacity=3)))
    assert resumed.replaying and resumed.message().n_entries == 0  # the empty database, version 1
    again = [resumed.message()]
    for k, (p, r) in enumerate(strokes):
        resumed.on_plan(p)
        resumed.on_result(r)
        again.append(resumed.message())
        if k < 3:  # still replaying: nothing saved, the database as it stood after trial k
            assert (tmp_path / "b" / lrn.TRIALS_FILE).read_bytes() == saved
    # Every push (version, entries) is the uninterrupted learner's; the state ends the same.
    assert [(m.version, m.positions, m.rewards) for m in again] == [(m.version, m.positions, m.rewards) for m in pushed]
    assert (tmp_path / "b" / lrn.TRIALS_FILE).read_bytes() == (tmp_path / "a" / lrn.TRIALS_FILE).read_bytes()
    assert resumed.unjoined == first.unjoined == 1 and len(resumed.timings) == 6


def test_a_replayed_trial_heard_otherwise_is_reported_and_the_recorded_database_pushed(tmp_path):
    strokes = _strokes(4)
    L = lrn.StrikingLearner(lrn.LearnerState.open(tmp_path, Database(capacity=3)))
    pushed = [L.message()]
    for p, r in strokes:
        L.on_plan(p)
        L.on_result(r)
        pushed.append(L.message())
    resumed = lrn.StrikingLearner(lrn.LearnerState.open(tmp_path, Database(capacity=3)))
    for k, (p, r) in enumerate(strokes[:3]):
        if k == 1:  # another striking point than recorded (a lost replan, or another run)
            p.hit_pos = [p.hit_pos[0] + 1e-12, p.hit_pos[1], p.hit_pos[2]]
        resumed.on_plan(p)
        resumed.on_result(r)
        assert resumed.message().positions == pushed[k + 1].positions  # the record's database all the same
    assert [(d["trial"], d["field"]) for d in resumed.replay_differences] == [(1, "position")]
    # A saved database that is not its trials' is an error once the replay is over.
    state = lrn.LearnerState.open(tmp_path, Database(capacity=3))
    state.database.rewards[0] += 0.5
    broken = lrn.StrikingLearner(state)
    for p, r in strokes:
        broken.on_plan(p)
        if r is strokes[-1][1]:
            with pytest.raises(lrn.ReplayMismatch, match="rebuilt from the 4 recorded trials differs"):
                broken.on_result(r)
        else:
            broken.on_result(r)
    # And a resumed run with other settings than the saved state's is refused, naming the key.
    with pytest.raises(ValueError, match="saved with capacity 3, this run has 4"):
        lrn.LearnerState.open(tmp_path, Database(capacity=4))
