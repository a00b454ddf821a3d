"""The striking-point database learned in play (the striking-point paper, Sec. II-B;
ALGORITHMS.md part B): the learner's side of ``ttbot striking learn``.

ttbot-rt runs the learned selector (``strike.selector: learned``) against the launcher. The
learner subscribes to ``TT_STRIKE_PLAN`` and ``TT_STROKE_RESULT`` and joins them on the robot's
flight id: the stroke's striking point h* is that flight's last plan whose predicted striking time
is the result's ``reward_utime`` (the t_h the robot's reward was centred on), and R* is the
result's reward, which ttbot-rt computes from its own data (eqs. 10-15; robot/own_stroke_reward.h).
A plan the arm could not carry out (too late, unreachable, unsafe) is a trial too: its striking
point was chosen, and its reward (what the racket did there, typically ~0) is stored with it.
Then Sec. II-B (:meth:`Database.update`: append below U_N, else the replacement test of eqs. 8-9),
the database and the trial list saved atomically, and the new database pushed on
``TT_MODEL_STRIKING``.

A result that does not join (no plan for its flight, no plan with its t_h, or no reward: the
robot did not strike) is counted and skipped, never mixed with another stroke's plan; the learner
pushes the unchanged database anyway, so that a held serve (``executive.serve_hold``: each serve
waits until every stroke so far has its answer) goes on. Every push gets the version
``trials done + 1``, so a resumed run continues the versions and the draw streams they seed.

The state lives in one directory and is rewritten atomically after every stroke, so a killed run
resumes from its last stroke (:class:`LearnerState`): ``trials.json`` holds the trials and the
database's entries and is the one commit point; ``database.striking`` (a striking_model_t file,
``ttbot model push striking`` takes it) is written from it right after.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from ttbot import file_manifest
from ttbot.anticipation.in_play import returned
from ttbot.striking.database import Database

DATABASE_FILE = "database.striking"
RESEND_S = 0.25  # an unanswered push is sent again after this long [s]
TRIALS_FILE = "trials.json"


@dataclass
class Trial:
    """One launcher serve: the stroke's plan and result as the learner saw them."""
    flight_id: int
    joined: bool
    reward: float  # R* (robot's own data; 0 when the robot did not strike)
    truth_reward: float  # the same equations on the simulator's truth (comparison only)
    returned: bool
    hit: bool
    position: Optional[List[float]]  # h*'s striking position [m], when joined
    update: str  # "appended", "replaced <i>", "not stored" or why it was skipped
    update_ms: float = 0.0  # wall time of the update, the saves and the push's encoding
    answer_ms: Optional[float] = None  # wall time from the result to ttbot-rt's answer to the push


@dataclass
class LearnerState:
    """The database and trials of one run, on disk in `directory`."""
    directory: Path
    database: Database
    trials: List[Trial] = field(default_factory=list)

    @classmethod
    def open(cls, directory: Path, fresh: Database) -> "LearnerState":
        """The saved state in `directory`, or `fresh` (an empty database) when there is none."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        db_file, trials_file = directory / DATABASE_FILE, directory / TRIALS_FILE
        if trials_file.is_file():
            saved = json.loads(trials_file.read_text())
            d = saved["database"]
            db = Database(int(d["capacity"]), np.asarray(d["sigma_h_inv2"]), float(d["gamma"]),
                          np.asarray(d["positions"], float).reshape(-1, 3), np.asarray(d["rewards"], float))
            state = cls(directory, db, [Trial(**t) for t in saved["trials"]])
            with file_manifest.updating(directory, [db_file]):
                state.database.save(db_file, version=state.done)  # the export may be one stroke behind
            return state
        return cls(directory, fresh)

    @property
    def done(self) -> int:
        return len(self.trials)

    def save(self) -> None:
        """trials.json (trials and entries: the commit), then the database file from it."""
        from ttbot.dataset import table as tbl

        db = self.database
        files = [self.directory / TRIALS_FILE, self.directory / DATABASE_FILE]
        with file_manifest.updating(self.directory, files):  # DIR/manifest.json lists both after
            tbl.write_json(files[0], {
                "trials": [asdict(t) for t in self.trials],
                "database": {"capacity": int(db.capacity), "sigma_h_inv2": db.sigma_h_inv2.tolist(),
                             "gamma": float(db.gamma), "positions": db.positions.tolist(),
                             "rewards": db.rewards.tolist()}})
            db.save(files[1], version=self.done)


class StrikingLearner:
    """Joins plans and results and updates the database (module doc)."""

    def __init__(self, state: LearnerState):
        self.state = state
        self.plans: Dict[int, list] = {}  # flight id -> its plans (strike_plan_t), in order
        self.unjoined = 0

    def on_plan(self, p) -> None:
        self.plans.setdefault(int(p.flight_id), []).append(p)

    def join(self, r):
        """The plan of result `r` (module doc), or None with the reason."""
        if not r.reward_valid:
            return None, "skipped: no reward (no plan for the ball)"
        plans = self.plans.get(int(r.flight_id))
        if not plans:
            return None, "skipped: no plan of its flight"
        matching = [p for p in plans if p.hit_utime == r.reward_utime]
        if not matching:
            return None, "skipped: no plan with its striking time"
        return matching[-1], ""

    def on_result(self, r) -> Trial:
        t0 = time.perf_counter()
        plan, why = self.join(r)
        self.plans.pop(int(r.flight_id), None)
        if plan is None:
            self.unjoined += 1
            update, position = why, None
        else:
            position = [float(x) for x in plan.hit_pos]
            update = self.state.database.update(np.asarray(position), float(r.reward))
        trial = Trial(int(r.flight_id), plan is not None, float(r.reward), float(r.truth_reward), returned(r),
                      bool(r.hit), position, update)
        self.state.trials.append(trial)
        self.state.save()
        trial.update_ms = 1e3 * (time.perf_counter() - t0)
        return trial

    def message(self):
        """The database to push now: version = trials done + 1."""
        return self.state.database.message(version=self.state.done + 1)


def learner_loop(learner: StrikingLearner, url: str, trials: int, ready_file: Optional[Path] = None,
                 quiet_s: float = 120.0, stop_requested=None) -> dict:
    """Pushes the database, then answers every result with the updated one, until `trials`
    trials are done, nothing arrives for `quiet_s`, or `stop_requested` (a threading.Event) is set.
    Returns the push counts.

    A reader thread drains the socket all the time (ttbot-rt on the fast clock sends thousands of
    datagrams a second, which a learner busy with an update would otherwise let the kernel drop,
    results among them); the receive buffer is raised to netns.RECV_BUF_SIZE as well."""
    import collections
    import threading

    import lcm

    from ttbot import auth, models, msgs, netns

    lc = lcm.LCM(netns.with_receive_buffer(url))
    plans: collections.deque = collections.deque()
    results: collections.deque = collections.deque()
    statuses: collections.deque = collections.deque()
    lc.subscribe("TT_STRIKE_PLAN", lambda _c, data: plans.append(data))
    lc.subscribe("TT_STROKE_RESULT", lambda _c, data: results.append((time.perf_counter(), data)))
    lc.subscribe(models.STATUS_CHANNEL, lambda _c, data: statuses.append(data))
    stop = threading.Event()
    last_seen = [time.monotonic()]

    def read():
        while not stop.is_set():
            if lc.handle_timeout(50) > 0:
                last_seen[0] = time.monotonic()

    reader = threading.Thread(target=read, name="striking-learner-lcm", daemon=True)
    reader.start()
    pushes = {"sent": 0, "resent": 0, "accepted": 0, "refused": 0, "reasons": []}
    sent_at: Dict[int, tuple] = {}  # version -> (wall time of the result, trial)
    pending: dict = {}  # the push not yet answered: re-sent until it is (ttbot-rt may not listen yet)
    channel = models.kind("striking").channel

    def on_status(data):
        st = models.Status.decode(data)
        if st.kind != msgs.model_status_t.KIND_STRIKING:
            return
        pushes["accepted" if st.accepted else "refused"] += 1
        if not st.accepted and len(pushes["reasons"]) < 5:
            pushes["reasons"].append(f"version {st.version}: {st.reason}")
        if st.version in sent_at and (st.accepted or "not newer" not in st.reason):
            t_result, trial = sent_at.pop(st.version)
            if trial is not None:
                trial.answer_ms = 1e3 * (time.perf_counter() - t_result)

    def push(t_result, trial):
        m = learner.message()
        sent_at[m.version] = (t_result, trial)
        pending.clear()
        pending.update(version=m.version, data=m.encode(), at=time.monotonic())
        auth.publish(lc, channel, pending["data"])  # signed anew: a re-send is no replay
        pushes["sent"] += 1

    def drain():
        while plans:
            learner.on_plan(msgs.strike_plan_t.decode(plans.popleft()))
        while statuses:
            on_status(statuses.popleft())

    try:
        if ready_file:
            Path(ready_file).write_text("ready\n")
        push(time.perf_counter(), None)  # the database the first serve waits for
        while learner.state.done < trials and not (stop_requested and stop_requested.is_set()):
            time.sleep(0.002)
            drain()
            if pending and pending["version"] not in sent_at:
                pending.clear()  # answered
            elif pending and time.monotonic() - pending["at"] > RESEND_S:
                pending["at"] = time.monotonic()
                auth.publish(lc, channel, pending["data"])  # signed anew: a re-send is no replay
                pushes["resent"] += 1
            while results and learner.state.done < trials:
                drain()  # every plan published before the result
                t_result, data = results.popleft()
                push(t_result, learner.on_result(msgs.stroke_result_t.decode(data)))
            if time.monotonic() - last_seen[0] > quiet_s:
                break
        # The last answers, then the trials with their answer times.
        deadline = time.monotonic() + 2.0
        while sent_at and time.monotonic() < deadline:
            time.sleep(0.01)
            drain()
    finally:
        stop.set()
        reader.join(timeout=1.0)
    learner.state.save()
    return pushes


def worker_main(argv: List[str]) -> int:
    """The learner process, started inside the run's network namespace (experiment.py)."""
    import argparse

    from ttbot.dataset import table as tbl

    p = argparse.ArgumentParser()
    p.add_argument("--state", type=Path, required=True)
    p.add_argument("--url", required=True)
    p.add_argument("--trials", type=int, required=True)
    p.add_argument("--capacity", type=int, required=True)
    p.add_argument("--gamma", type=float, required=True)
    p.add_argument("--sigma-h-inv2", type=float, nargs=3, required=True)
    p.add_argument("--ready", type=Path, required=True)
    p.add_argument("--out", type=Path, required=True)
    a = p.parse_args(argv)
    import signal
    import threading

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())  # the driver's "ttbot-rt is done"
    fresh = Database(a.capacity, np.asarray(a.sigma_h_inv2), a.gamma)
    learner = StrikingLearner(LearnerState.open(a.state, fresh))
    pushes = learner_loop(learner, a.url, a.trials, a.ready, stop_requested=stop)
    ms = [t.update_ms for t in learner.state.trials if t.update_ms]
    answers = [t.answer_ms for t in learner.state.trials if t.answer_ms is not None]
    tbl.write_json(a.out, {"pushes": pushes, "unjoined": learner.unjoined, "done": learner.state.done,
                           "update_ms_max": max(ms) if ms else math.nan,
                           "answer_ms_median": float(np.median(answers)) if answers else math.nan,
                           "answer_ms_max": max(answers) if answers else math.nan})
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(worker_main(sys.argv[1:]))
