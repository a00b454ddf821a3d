"""``ttbot striking learn`` end to end (python/ttbot/striking/: experiment, learning, learner, log_check): ttbot-rt
and the learner in a private namespace, each serve held until the database updated from the last
stroke is in. What the learner stored is what ttbot-rt planned and judged (joined on the flight id
and t_h), the database is Sec. II-B replayed over the trials, every push was accepted before its
serve, two uninterrupted runs of the same seed give the same trials (the determinism the resume
relies on), and a run killed with SIGKILL resumes, replaying its saved trials, and ends with the
uninterrupted run's state byte for byte."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from ttbot import msgs
from ttbot.striking import experiment as ex
from ttbot.striking import learner as lrn
from ttbot.striking import log_check
from ttbot.striking.database import Database
from test_netns import _child_env
from test_system import raw_events

needs_netns = pytest.mark.usefixtures("netns_required")
SETTINGS = dict(runs=1, trials=8, capacity=5, gamma=0.25, seed=3)


def _replay(trials, capacity):
    db = Database(capacity=capacity)
    for t in trials:
        if t.joined:
            db.update(np.asarray(t.position), t.reward)
    return db


@pytest.fixture(scope="module")
def uninterrupted(rt, netns_required, tmp_path_factory):
    """One run of SETTINGS, uninterrupted: (its folder, learn's summary)."""
    out = tmp_path_factory.mktemp("uninterrupted")
    return out, ex.learn(ex.LearnSettings(**SETTINGS), 0, out)


@needs_netns
def test_the_learner_stores_what_ttbot_rt_planned_and_judged(uninterrupted):
    tmp_path, summary = uninterrupted
    state = lrn.LearnerState.open(tmp_path / "state", None)
    # (More than one segment when the learner lost a datagram: the last played the run again.)
    assert state.done == 8 and summary["segments"][-1]["done"] == 8
    seg = summary["segments"][-1]
    # One accepted per stroke, and the first (the last stroke's may come after ttbot-rt's end);
    # refused only re-sends of an answered one ("not newer").
    assert seg["pushes"]["accepted"] in (8, 9)
    assert seg["pushes"]["refused"] <= seg["pushes"]["resent"]
    assert all("not newer" in why for why in seg["pushes"]["reasons"]), seg["pushes"]
    assert "waited" not in (tmp_path / "learn.rt.txt").read_text()  # no serve timed out
    events = list(raw_events(tmp_path / "learn.lcmlog"))
    plans = [msgs.strike_plan_t.decode(d) for _, _, c, d in events if c == "TT_STRIKE_PLAN"]
    results = [msgs.stroke_result_t.decode(d) for _, _, c, d in events if c == "TT_STROKE_RESULT"]
    assert len(results) == 8
    joined = 0
    for t, r in zip(state.trials, results):
        assert t.flight_id == r.flight_id and t.reward == r.reward and t.returned == lrn.returned(r)
        if t.joined:
            joined += 1
            p = [p for p in plans if p.flight_id == r.flight_id and p.hit_utime == r.reward_utime][-1]
            assert t.position == list(p.hit_pos)
    assert joined >= 6
    db = _replay(state.trials, 5)
    np.testing.assert_array_equal(state.database.positions, db.positions)
    np.testing.assert_array_equal(state.database.rewards, db.rewards)
    assert state.database.N == 5 and any(t.update.startswith(("replaced", "not stored")) for t in state.trials)
    # Each push was in before the next serve: the plans of flight k+1 come after the answer to stroke k.
    statuses = [(u, msgs.model_status_t.decode(d)) for u, _, c, d in events if c == "TT_MODEL_STATUS"]
    accepted = [m.utime for _, m in statuses if m.kind == msgs.model_status_t.KIND_STRIKING and m.accepted]
    firsts = {}
    for p in plans:
        firsts.setdefault(p.flight_id, p.utime)
    for k, r in enumerate(results[:-1]):
        answer = min(u for u in accepted if u >= r.utime)
        assert answer < firsts[results[k + 1].flight_id]


KILLED = r"""
import sys
from pathlib import Path
from ttbot.striking import experiment as ex
ex.learn(ex.LearnSettings(runs=1, trials=8, capacity=5, gamma=0.25, seed=3), 0, Path(sys.argv[1]))
"""


@needs_netns
def test_two_uninterrupted_runs_of_one_seed_give_the_same_trials(uninterrupted, tmp_path):
    ex.learn(ex.LearnSettings(**SETTINGS), 0, tmp_path)
    again = json.loads((tmp_path / "state" / lrn.TRIALS_FILE).read_text())
    first = json.loads((uninterrupted[0] / "state" / lrn.TRIALS_FILE).read_text())
    assert again == first
    assert any(t["update"].startswith(("replaced", "not stored")) for t in first["trials"])  # U_N reached


@needs_netns
def test_a_killed_run_resumes_with_the_uninterrupted_results(uninterrupted, tmp_path):
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-c", KILLED, str(out)], env=_child_env(), start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    trials_file = out / "state" / lrn.TRIALS_FILE
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if trials_file.is_file() and len(json.loads(trials_file.read_text())["trials"]) >= 3:
            break
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    subprocess.run(["pkill", "-9", "-f", str(out)], check=False)  # ttbot-rt and the learner, in the namespace
    saved = lrn.LearnerState.open(out / "state", None)
    k = saved.done
    assert 3 <= k < 8
    # The database on disk is the saved trials' (Sec. II-B replayed), file and JSON alike.
    db = _replay(saved.trials, 5)
    np.testing.assert_array_equal(saved.database.rewards, db.rewards)
    np.testing.assert_array_equal(Database.load(out / "state" / lrn.DATABASE_FILE).positions, db.positions)
    # Resumed: ttbot-rt from the first serve, the k saved trials replayed (each checked), the rest
    # learned; the state is the uninterrupted run's, byte for byte.
    # (A trial the killed learner heard wrongly, a lost datagram, is played again in a second segment.)
    summary = ex.learn(ex.LearnSettings(**SETTINGS), 0, out)
    assert summary["segments"][0]["replayed"] == k and summary["segments"][-1]["done"] == 8
    assert summary["segments"][-1]["pushes"]["accepted"] >= 8  # each serve's database (the last: maybe after the end)
    for name in (lrn.TRIALS_FILE, lrn.DATABASE_FILE):
        assert (out / "state" / name).read_bytes() == (uninterrupted[0] / "state" / name).read_bytes(), name


def _save_prefix(uninterrupted, folder, k, change):
    """The uninterrupted run's first k trials, `change`d, and the database they make, as the
    state a killed run left."""
    saved = json.loads((uninterrupted[0] / "state" / lrn.TRIALS_FILE).read_text())
    saved["trials"] = saved["trials"][:k]
    change(saved["trials"])
    db = _replay([lrn.Trial(**t) for t in saved["trials"]], 5)
    saved["database"] |= {"positions": db.positions.tolist(), "rewards": db.rewards.tolist()}
    (folder / "state").mkdir()
    (folder / "state" / lrn.TRIALS_FILE).write_text(json.dumps(saved))


@needs_netns
def test_ttbot_rts_log_has_the_trials_the_learner_saved(uninterrupted):
    state = lrn.LearnerState.open(uninterrupted[0] / "state", None)
    logged = log_check.logged_trials(uninterrupted[0] / "learn.lcmlog", Database(capacity=5))
    assert logged == state.trials and log_check.first_unheard(state.trials, logged) is None
    wrong = [lrn.Trial(**(asdict(t) | {"position": [0.0, 0.0, 1.0]})) if k == 5 else t for k, t in enumerate(logged)]
    assert log_check.first_unheard(wrong, logged) == (5, "position")


@needs_netns
def test_a_saved_trial_ttbot_rt_plays_otherwise_stops_the_run_naming_it(uninterrupted, tmp_path):
    _save_prefix(uninterrupted, tmp_path, 4, lambda t: t[2].update(reward=t[2]["reward"] + 1e-9))  # not serve 3's
    before = json.loads((tmp_path / "state" / lrn.TRIALS_FILE).read_text())
    with pytest.raises(RuntimeError, match=r"trial 2 of .*: reward in ttbot-rt's log .* not deterministic"):
        ex.learn(ex.LearnSettings(**SETTINGS), 0, tmp_path)
    assert json.loads((tmp_path / "state" / lrn.TRIALS_FILE).read_text()) == before  # put back as it was
    assert json.loads((tmp_path / "learner.json").read_text())["replay_differences"][0]["field"] == "reward"


@needs_netns
def test_a_trial_the_learner_joined_wrongly_is_played_again_to_the_uninterrupted_results(uninterrupted, tmp_path):
    # A lost replan: trial 3 saved with another striking point than ttbot-rt's last plan (the
    # database built from it), as a learner that missed the datagram saves it before a kill.
    _save_prefix(uninterrupted, tmp_path, 5, lambda t: t[3].update(position=[p + 0.004 for p in t[3]["position"]]))
    summary = ex.learn(ex.LearnSettings(**SETTINGS), 0, tmp_path)
    # The replay hears trial 3 otherwise, and ttbot-rt's log has it as heard: trials 3-7 dropped,
    # the next segment replays 0-2 and plays 3-7.
    first, second = summary["segments"][:2]
    assert first["replayed"] == 5 and (3, "position") in [(d["trial"], d["field"]) for d in first["replay_differences"]]
    assert second["replayed"] == 3
    for name in (lrn.TRIALS_FILE, lrn.DATABASE_FILE):
        assert (tmp_path / "state" / name).read_bytes() == (uninterrupted[0] / "state" / name).read_bytes(), name
