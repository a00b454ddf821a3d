"""One run's learning for ``ttbot striking learn`` (experiment.py): ttbot-rt with the learned
selector and the learner (learner.py) in a private network namespace, segment by segment, until
the run's trials are done.

A killed run resumes with the results of an uninterrupted one (deterministic replay,
learner.py): its ttbot-rt starts again from the first serve with the run's seed and config
(RUN/learn.config.yaml), the learner replays the trials saved in RUN/state, checking each against
its record and pushing the database as it stood after it, then learns from trial `done` on.

The learner hears ttbot-rt over UDP multicast, which drops datagrams when it is starved of CPU for
a few tenths of a second (a lost replan: a trial joined with another striking point; a lost
result: a serve whose hold runs out, the trials after it shifted). ttbot-rt's own log of the
segment has every message, so after each segment the saved trials are held against it
(log_check.py): from the first trial the learner heard wrongly on, the trials are dropped and the
next segment replays the rest and plays them again (at most 10 segments). A replayed trial the
learner heard otherwise than recorded while ttbot-rt's log agrees with the record was a datagram
lost in the replay (the learner pushed the recorded databases all the same); a saved trial that
ttbot-rt itself played otherwise (its reward, flight, hit) is the run's non-determinism: the
state is put back as it was before the segment and the error names the trial and the field.
"""

from __future__ import annotations

import json
import logging
import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ttbot import atomic_io, netns
from ttbot.striking import learner as lrn
from ttbot.striking.database import Database

if TYPE_CHECKING:  # experiment.py imports this module
    from ttbot.striking.experiment import LearnSettings

logger = logging.getLogger(__name__)

MAX_SEGMENTS = 10
NAMESPACE_FILE = "learn.netns"  # the name of the namespace a segment runs in, while it runs
#: A trial's fields that ttbot-rt decides (the rest are the learner's join and update).
ROBOT_FIELDS = ("flight_id", "reward", "truth_reward", "returned", "hit")


def _done(state_dir: Path) -> int:
    return lrn.LearnerState.open(state_dir, None).done if (state_dir / lrn.TRIALS_FILE).is_file() else 0


def learn(s: LearnSettings, r: int, out: Path) -> dict:
    """Run r's learning (module doc); resumes from OUT/state (a replay, then learning), and plays
    segments until `trials` trials are done, each checked against ttbot-rt's log (a datagram the
    learner lost costs a segment). Returns the learner's summaries, one per segment this call played."""
    out.mkdir(parents=True, exist_ok=True)
    netns.delete_recorded(out / NAMESPACE_FILE)  # a killed start's, whatever it was doing
    segments = []
    for _ in range(MAX_SEGMENTS):
        done = _done(out / "state")
        if done >= s.trials:
            break
        segments.append(_segment(s, r, out))
        _hold_against_log(s, r, out, done, segments[-1])
    else:
        raise RuntimeError(f"run {r}: {_done(out / 'state')} of {s.trials} trials after {MAX_SEGMENTS} segments")
    return {"segments": segments}


def _empty_database(s: LearnSettings) -> Database:
    return Database(s.capacity, np.asarray(s.sigma_h_inv2, float), s.gamma)


def _hold_against_log(s: LearnSettings, r: int, out: Path, done_before: int, segment: dict) -> None:
    """The saved trials against ttbot-rt's log of the segment (log_check.py): from the first one
    the learner heard wrongly, the trials are dropped (the next segment plays them again); a trial
    saved before the segment that ttbot-rt played otherwise this time is the run's
    non-determinism: the state is put back as it was and the error names the trial and field."""
    from ttbot.striking import log_check

    state_dir = out / "state"
    saved = lrn.LearnerState.open(state_dir, None)
    bad = log_check.first_unheard(saved.trials, log_check.logged_trials(out / "learn.lcmlog", _empty_database(s)))
    heard = segment.get("replay_differences", [])
    if bad is None:
        if heard:
            logger.warning("run %d: the replaying learner heard %d trials otherwise than recorded (first: trial %d, "
                           "%s); ttbot-rt's log has them as recorded: datagrams the learner lost", r, len(heard),
                           heard[0]["trial"], heard[0]["field"])
        return
    j, field = bad
    if j < done_before and field in ROBOT_FIELDS:
        _keep(s, saved, done_before)
        raise RuntimeError(f"run {r}: trial {j} of {state_dir / lrn.TRIALS_FILE}: {field} in ttbot-rt's log of the "
                           f"resumed run ({out / 'learn.lcmlog'}) differs from the record. The run is not deterministic "
                           "(or a result the learner never received shifted the record before a kill), so it cannot "
                           "be resumed exactly; remove the state to play it again")
    logger.warning("run %d: trial %d: the learner's %s differs from ttbot-rt's log (a datagram it lost); "
                   "trials %d-%d dropped, played again", r, j, field, j, saved.done - 1)
    _keep(s, saved, j)


def _keep(s: LearnSettings, state: lrn.LearnerState, n: int) -> None:
    """Cuts `state` to its first `n` trials, the database rebuilt from them (Sec. II-B), and saves it."""
    db = _empty_database(s)
    for t in state.trials[:n]:
        if t.joined:
            db.update(np.asarray(t.position), t.reward)
    state.trials, state.database = state.trials[:n], db
    state.save()


def _segment(s: LearnSettings, r: int, out: Path) -> dict:
    """ttbot-rt from the first serve and the learner, which replays what is saved (module doc)."""
    import signal
    import subprocess

    from ttbot import _core, auth, paths
    from ttbot import overrides as ov
    from ttbot.striking.experiment import run_overrides

    state_dir = out / "state"
    summary = out / "learner.json"
    url = netns.UDPM_URL
    cfg = out / "learn.config.yaml"
    atomic_io.write_text(cfg, _core.config_yaml(str(paths.default_config()),
                                                ov.dump(run_overrides(s, s.trials, s.run_seed(r), "learned", url=url))))
    env = auth.launcher_env(dict(os.environ, OPENBLAS_NUM_THREADS="1"))  # the key ttbot-rt and the learner share
    ready = out / "learner.ready"
    ready.unlink(missing_ok=True)
    summary.unlink(missing_ok=True)
    worker = [sys.executable, "-m", "ttbot.striking.learner", "--state", str(state_dir), "--url", url,
              "--trials", str(s.trials), "--capacity", str(s.capacity), "--gamma", repr(float(s.gamma)),
              "--sigma-h-inv2", *[repr(float(x)) for x in s.sigma_h_inv2], "--ready", str(ready),
              "--out", str(summary)]
    rt_cmd = [str(paths.ttbot_rt()), "--config", str(cfg), "--lcm-url", url, "--log", str(out / "learn.lcmlog"),
              "--status-interval", "0"]
    rt_txt, learner_txt, ns_file = out / "learn.rt.txt", out / "learner.txt", out / NAMESPACE_FILE
    with netns.private_namespace(record=ns_file) as ns, open(rt_txt, "w") as rt_out, open(learner_txt, "w") as w_out:
        w = ns.popen_ready(worker, ready, 120, "the striking learner", env=env, stderr=w_out)
        rt = ns.popen(rt_cmd, env=env, stdout=rt_out, stderr=rt_out)
        while rt.poll() is None:
            if w.poll() not in (None, 0):  # nothing left to answer ttbot-rt's held serves
                rt.kill()
                rt.wait()
                raise RuntimeError(f"run {r}: the striking learner exited with {w.returncode}: "
                                   f"{_last_line(learner_txt)}")
            time.sleep(0.05)
        if rt.returncode != 0:
            w.kill()
            raise RuntimeError(f"ttbot-rt exited with {rt.returncode} (see {rt_txt})")
        try:
            w.wait(timeout=10)  # it ends by itself once the last result is in
        except subprocess.TimeoutExpired:
            w.send_signal(signal.SIGTERM)  # a result it never received: ttbot-rt is done anyway
        if w.wait(timeout=60) != 0:
            raise RuntimeError(f"run {r}: the striking learner exited with {w.returncode}: {_last_line(learner_txt)}")
    return json.loads(summary.read_text())


def _last_line(path: Path) -> str:
    lines = [x for x in path.read_text(errors="replace").splitlines() if x.strip()]
    return lines[-1] if lines else f"nothing in {path}"
