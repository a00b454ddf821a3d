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
``results handled + 1`` (``trials done + 1``), the seed of the selector's draw stream in ttbot-rt,
so that a replay (below) pushes the uninterrupted run's versions.

The state lives in one directory and is rewritten atomically after every stroke
(:class:`LearnerState`): ``trials.json`` holds the trials and the database's entries and is the one
commit point; ``database.striking`` (a striking_model_t file, ``ttbot model push striking`` takes
it) is written from it right after. The wall-clock figures (:class:`Timing`: the update's and the
answer's milliseconds) are not in it: they go to the worker's summary (``--out``), so that the
state of a run is the same whenever and however often it ran.

Resuming is a deterministic replay. A killed run's ttbot-rt starts again from its first serve
with the run's seed and config, and the learner, opened on the saved state, replays the recorded
trials: for each result j < done it joins plan and result as usual, checks the trial it heard
against the recorded one field by field (:data:`REPLAYED_FIELDS`) and pushes the database as it
stood after trial j, rebuilt from empty by Sec. II-B over the records, version j + 2, as the
uninterrupted run did. A difference is reported (``replay_differences`` in the summary, and on
stderr), not decided here: the learner hears ttbot-rt over UDP, which can lose a datagram, and the
driver holds every trial against ttbot-rt's complete log after the segment (log_check.py,
learning.py), which tells a lost datagram from a run that is not deterministic (an error there).
After the last recorded trial the rebuilt database must equal the saved one
(:class:`ReplayMismatch`); from trial ``done`` on it learns and saves as in a fresh run. The
replay saves nothing, so a kill during it loses nothing either.
"""

from __future__ import annotations

import copy
import json
import math
import sys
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
#: What a replayed trial must equal in its record (everything a trial holds).
REPLAYED_FIELDS = ("flight_id", "joined", "reward", "truth_reward", "returned", "hit", "position", "update")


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


@dataclass
class Timing:
    """Wall-clock figures of one trial, kept out of the state (module doc)."""
    update_ms: float = 0.0  # the update, the saves and the push's encoding (a replayed trial: no saves)
    answer_ms: Optional[float] = None  # from the result to ttbot-rt's answer to the push


def first_difference(a: Trial, b: Trial) -> Optional[str]:
    """The first of REPLAYED_FIELDS in which `a` and `b` differ (exactly; NaN equals NaN), or None."""
    for name in REPLAYED_FIELDS:
        if json.dumps(getattr(a, name)) != json.dumps(getattr(b, name)):
            return name
    return None


class ReplayMismatch(RuntimeError):
    """The database rebuilt from the recorded trials is not the one saved with them."""


@dataclass
class LearnerState:
    """The database and trials of one run, on disk in `directory`."""
    directory: Path
    database: Database
    trials: List[Trial] = field(default_factory=list)

    @classmethod
    def open(cls, directory: Path, fresh: Optional[Database]) -> "LearnerState":
        """The saved state in `directory`, or `fresh` (an empty database) when there is none. A
        saved state must have `fresh`'s U_N, Sigma_h and gamma (a resumed run keeps its settings)."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        db_file, trials_file = directory / DATABASE_FILE, directory / TRIALS_FILE
        if trials_file.is_file():
            saved = json.loads(trials_file.read_text())
            d = saved["database"]
            db = Database(int(d["capacity"]), np.asarray(d["sigma_h_inv2"]), float(d["gamma"]),
                          np.asarray(d["positions"], float).reshape(-1, 3), np.asarray(d["rewards"], float))
            if fresh is not None:
                _same_settings(trials_file, db, fresh)
            # States written before the timings left trials.json still carry them: dropped.
            state = cls(directory, db, [Trial(**{k: t[k] for k in REPLAYED_FIELDS}) for t in saved["trials"]])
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


def join(plans: Optional[list], r):
    """Of `plans` (the plans of result `r`'s flight, in order), the one the reward was centred on:
    the last whose striking time is the result's t_h; or None with the reason (module doc)."""
    if not r.reward_valid:
        return None, "skipped: no reward (no plan for the ball)"
    if not plans:
        return None, "skipped: no plan of its flight"
    matching = [p for p in plans if p.hit_utime == r.reward_utime]
    if not matching:
        return None, "skipped: no plan with its striking time"
    return matching[-1], ""


def trial_of(plan, why: str, r, db: Database) -> Trial:
    """The trial of result `r` joined with `plan` (None: skipped for `why`), `db` updated with it."""
    if plan is None:
        update, position = why, None
    else:
        position = [float(x) for x in plan.hit_pos]
        update = db.update(np.asarray(position), float(r.reward))
    return Trial(int(r.flight_id), plan is not None, float(r.reward), float(r.truth_reward), returned(r),
                 bool(r.hit), position, update)


def _same_settings(trials_file: Path, saved: Database, fresh: Database) -> None:
    for key, a, b in (("capacity", saved.capacity, fresh.capacity), ("gamma", saved.gamma, fresh.gamma),
                      ("sigma_h_inv2", saved.sigma_h_inv2.tolist(), fresh.sigma_h_inv2.tolist())):
        if a != b:
            raise ValueError(f"{trials_file}: saved with {key} {a}, this run has {b} (a resumed run keeps its "
                             "settings: give the same, or another output folder)")


class StrikingLearner:
    """Joins plans and results and updates the database; replays a resumed run's recorded
    trials first (module doc)."""

    def __init__(self, state: LearnerState):
        self.state = state
        self.plans: Dict[int, list] = {}  # flight id -> its plans (strike_plan_t), in order
        self.unjoined = 0
        self.recorded: List[Trial] = list(state.trials)  # to replay before learning on
        self.seen = 0  # results handled: replayed, then learned
        db = state.database
        self.replay_db = Database(db.capacity, db.sigma_h_inv2.copy(), db.gamma)  # rebuilt from empty
        self.replay_differences: List[dict] = []  # replayed trials heard otherwise than recorded
        self.timings: List[Timing] = []  # one per result handled

    @property
    def replaying(self) -> bool:
        return self.seen < len(self.recorded)

    def on_plan(self, p) -> None:
        self.plans.setdefault(int(p.flight_id), []).append(p)

    def join(self, r):
        """The plan of result `r` (module doc), or None with the reason."""
        return join(self.plans.get(int(r.flight_id)), r)

    def on_result(self, r) -> Trial:
        """The trial of result `r`: while there are recorded ones, the record (checked against what
        was heard), else learned (the database updated and the state saved)."""
        t0 = time.perf_counter()
        replaying = self.replaying
        plan, why = self.join(r)
        self.plans.pop(int(r.flight_id), None)
        if plan is None:
            self.unjoined += 1
        if replaying:
            trial = self._replayed(trial_of(plan, why, r, copy.deepcopy(self.replay_db)))
        else:
            trial = trial_of(plan, why, r, self.state.database)
            self.state.trials.append(trial)
            self.state.save()
        self.seen += 1
        if replaying and not self.replaying:
            self._check_rebuilt_database()
        self.timings.append(Timing(update_ms=1e3 * (time.perf_counter() - t0)))
        return trial

    def _replayed(self, heard: Trial) -> Trial:
        """Recorded trial `seen`, checked against the one `heard`; the rebuilt database updated
        from the record (what the uninterrupted run pushed)."""
        j, record = self.seen, self.recorded[self.seen]
        name = first_difference(heard, record)
        if name is not None:
            d = {"trial": j, "field": name, "heard": getattr(heard, name), "recorded": getattr(record, name)}
            self.replay_differences.append(d)
            if len(self.replay_differences) <= 3:  # the rest follow from the first
                print(f"ttbot striking learner: trial {j}: {name} replayed {d['heard']!r}, recorded "
                      f"{d['recorded']!r} (held against ttbot-rt's log after the segment)", file=sys.stderr, flush=True)
        if record.joined:
            self.replay_db.update(np.asarray(record.position), record.reward)
        return record

    def _check_rebuilt_database(self) -> None:
        saved, rebuilt = self.state.database, self.replay_db
        if not (np.array_equal(saved.positions, rebuilt.positions) and np.array_equal(saved.rewards, rebuilt.rewards)):
            raise ReplayMismatch(f"the database rebuilt from the {self.seen} recorded trials differs from the one "
                                 f"saved with them in {self.state.directory / TRIALS_FILE}")

    def message(self):
        """The database to push now (the rebuilt one while replaying): version = results handled + 1,
        which is trials done + 1 once the replay is over."""
        db = self.replay_db if self.replaying else self.state.database
        return db.message(version=self.seen + 1)


def learner_loop(learner: StrikingLearner, url: str, trials: int, ready_file: Optional[Path] = None,
                 quiet_s: float = 120.0, stop_requested=None) -> dict:
    """Pushes the database, then answers every result with the updated one, until `trials`
    trials are done, nothing arrives for `quiet_s`, or `stop_requested` (a threading.Event) is set.
    Returns the push counts.

    A reader thread drains the socket all the time (ttbot-rt on the fast clock sends thousands of
    datagrams a second, which a learner busy with an update would otherwise let the kernel drop,
    results among them); the receive buffer is raised to netns.RECV_BUF_SIZE as well. A learner
    starved of CPU loses some all the same; learning.py finds them in ttbot-rt's log."""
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
    sent_at: Dict[int, tuple] = {}  # version -> (wall time of the result, its Timing)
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
            t_result, timing = sent_at.pop(st.version)
            if timing is not None:
                timing.answer_ms = 1e3 * (time.perf_counter() - t_result)

    def push(t_result, timing):
        m = learner.message()
        sent_at[m.version] = (t_result, timing)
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
                learner.on_result(msgs.stroke_result_t.decode(data))
                push(t_result, learner.timings[-1])
            if time.monotonic() - last_seen[0] > quiet_s:
                break
        # The last answers (their times).
        deadline = time.monotonic() + 2.0
        while sent_at and time.monotonic() < deadline:
            time.sleep(0.01)
            drain()
    finally:
        stop.set()
        reader.join(timeout=1.0)
    return pushes


def worker_main(argv: List[str]) -> int:
    """The learner process, started inside the run's network namespace (learning.py)."""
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
    try:
        pushes = learner_loop(learner, a.url, a.trials, a.ready, stop_requested=stop)
    except ReplayMismatch as e:
        print(f"ttbot striking learner: {e}", file=sys.stderr, flush=True)
        return 3
    # The timings of every result this learner handled, replayed ones included: trial order.
    ms = [t.update_ms for t in learner.timings]
    answers = [t.answer_ms for t in learner.timings if t.answer_ms is not None]
    tbl.write_json(a.out, {"pushes": pushes, "unjoined": learner.unjoined, "done": learner.state.done,
                           "replayed": len(learner.recorded), "replay_differences": learner.replay_differences,
                           "update_ms": ms, "answer_ms": [t.answer_ms for t in learner.timings],
                           "update_ms_max": max(ms) if ms else math.nan,
                           "answer_ms_median": float(np.median(answers)) if answers else math.nan,
                           "answer_ms_max": max(answers) if answers else math.nan})
    return 0


if __name__ == "__main__":
    sys.exit(worker_main(sys.argv[1:]))
