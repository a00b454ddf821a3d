"""One flight id per incoming ball, and decisions during the opponent's stroke (issue 9, items 2-3).

60 s of rallies against player A (fixed middle pose, the default image path, as `make demo` runs
them): every robot-side message about one incoming ball carries the robot's flight id, and
TT_DECISION, TT_STRIKE_PLAN and TT_STROKE_RESULT join on it one to one; each ball that came
towards the robot is judged once; the preparation policy is asked from the opponent's perceived
swing start, before the opponent has hit.
"""

import collections

import numpy as np
import pytest

from ttbot import _core, logs, msgs, overrides, paths

RALLY_S = 60.0


@pytest.fixture(scope="module")
def rally_log(tmp_path_factory):
    log = tmp_path_factory.mktemp("flight_ids") / "rallies.lcmlog"
    ov = {"executive": {"clock": "fast", "duration_s": RALLY_S, "seed": 1},
          "world": {"opponent": {"enabled": True, "player": "A"}},
          "strike": {"policy": "fixed", "pose": "middle"}}
    summary = _core.run_system(str(paths.default_config()), overrides.dump(ov), str(log))
    return log, summary


def test_each_ball_towards_the_robot_is_judged_once(rally_log):
    import json

    log, summary = rally_log
    s = json.loads(summary)
    strokes = logs.read_channel(log, "TT_OPPONENT_STROKE")
    results = logs.read_channel(log, "TT_STROKE_RESULT")
    hit = int(np.count_nonzero(strokes["hit"]))
    print(f"\n[flight ids] opponent strokes {len(strokes['hit'])} (hit {hit}), results {len(results['flight_id'])}, "
          f"rallies {s['rallies']['count']}, robot returns {s['rallies']['robot_returns']}")
    # Every ball the opponent hit came towards the robot; a result for each, the last maybe still in the air.
    assert hit - 1 <= len(results["flight_id"]) <= hit
    assert s["strokes"]["judged"] == len(results["flight_id"])
    assert s["strokes"]["returned"] == s["rallies"]["robot_returns"]  # the two blocks agree now
    assert len(set(results["truth_flight_id"].tolist())) == len(results["truth_flight_id"])


def test_decision_plan_and_result_join_one_to_one(rally_log):
    log, _ = rally_log
    d = logs.read_channel(log, "TT_DECISION")
    p = logs.read_channel(log, "TT_STRIKE_PLAN")
    r = logs.read_channel(log, "TT_STROKE_RESULT")
    results = collections.Counter(r["flight_id"].tolist())
    moves = collections.Counter(d["flight_id"][d["applied"]].tolist())
    planned = set(p["flight_id"].tolist())
    print(f"\n[flight ids] results {len(results)}, flights with a move {len(moves)}, flights with plans {len(planned)}")
    assert 0 not in results, "a judged ball the robot never perceived"
    assert max(results.values()) == 1, "two results for one flight id"
    assert max(moves.values()) == 1, "two preparation moves for one incoming ball"
    assert set(results) == set(moves) == planned
    # The robot's ball states carry the same ids.
    states = set(logs.read_channel(log, "TT_BALL_STATE")["flight_id"].tolist())
    assert set(results) <= states


def test_the_policy_is_asked_during_the_opponents_swing(rally_log):
    log, _ = rally_log
    d = logs.read_channel(log, "TT_DECISION")
    strokes = logs.read_channel(log, "TT_OPPONENT_STROKE")
    state = np.stack(d["state"])
    assert state.shape[1] == msgs.decision_t.STATE_SIZE
    racket_steps = d["step_source"] == msgs.decision_t.SOURCE_RACKET_FRAME
    # For each opponent stroke: a racket-frame decision step before its contact, in a window
    # that perception opened at the swing's start (state[1] = swing seen, state[0] = time since).
    asked_before_contact, swing_errors = 0, []
    for start, contact in zip(strokes["start_utime"], strokes["contact_utime"]):
        t = d["observation_utime"]
        m = racket_steps & (t < contact) & (t > start) & (state[:, 1] > 0)
        if not m.any():
            continue
        asked_before_contact += 1
        k = np.flatnonzero(m)[0]
        swing_errors.append(t[k] / 1e6 - state[k, 0] - start / 1e6)
    n = len(strokes["start_utime"])
    err_ms = 1e3 * np.asarray(swing_errors)
    print(f"\n[decisions] asked before the opponent's contact for {asked_before_contact}/{n} strokes; perceived swing "
          f"start after the true one: median {np.median(err_ms):.0f} ms, max {err_ms.max():.0f} ms")
    assert asked_before_contact >= 0.9 * n
    # The swing is seen once the racket passes 0.5 m/s (~40 ms into the backswing) plus the
    # racket frame's latency: well before the forward swing (0.30 s after the start).
    assert 0.0 < np.median(err_ms) < 120.0 and err_ms.max() < 200.0
    # The fixed policy waits through the swing and moves only on the incoming ball.
    moves = d["applied"]
    assert not (racket_steps & moves & (state[:, 25] == 0)).any()
