"""``ttbot striking learn`` end to end (python/ttbot/striking/experiment.py, learner.py): ttbot-rt
and the learner in a private namespace, each serve held until the database updated from the last
stroke is in. What the learner stored is what ttbot-rt planned and judged (joined on the flight id
and t_h), the database is Sec. II-B replayed over the trials, every push was accepted before its
serve, and a run killed with SIGKILL resumes with the database it had saved."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ttbot import msgs
from ttbot.striking import experiment as ex
from ttbot.striking import learner as lrn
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


@needs_netns
def test_the_learner_stores_what_ttbot_rt_planned_and_judged(rt, tmp_path):
    s = ex.LearnSettings(**SETTINGS)
    summary = ex.learn(s, 0, tmp_path)
    state = lrn.LearnerState.open(tmp_path / "state", None)
    assert state.done == 8 and len(summary["segments"]) == 1
    seg = summary["segments"][0]
    # One accepted per stroke, and the first; refused only re-sends of an answered one ("not newer").
    assert seg["pushes"]["accepted"] == 9
    assert seg["pushes"]["refused"] <= seg["pushes"]["resent"]
    assert all("not newer" in why for why in seg["pushes"]["reasons"]), seg["pushes"]
    assert "waited" not in (tmp_path / "learn_0.rt.txt").read_text()  # no serve timed out
    events = list(raw_events(tmp_path / "learn_0.lcmlog"))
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
def test_a_killed_run_resumes_with_its_database(rt, tmp_path):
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
    # Resumed: the first k trials are kept as they were, the rest played, the database grown from it.
    ex.learn(ex.LearnSettings(**SETTINGS), 0, out)
    final = lrn.LearnerState.open(out / "state", None)
    assert final.done == 8
    assert [t.reward for t in final.trials[:k]] == [t.reward for t in saved.trials]
    np.testing.assert_array_equal(final.database.rewards, _replay(final.trials, 5).rewards)
    assert (out / f"learn_{k}.lcmlog").is_file()  # the resumed segment, seeded for trial k
