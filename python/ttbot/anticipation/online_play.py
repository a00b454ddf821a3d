"""``ttbot anticipation online``: online LSTD-Q (the anticipation paper's Algorithm 2;
ALGORITHMS.md part A) while ttbot-rt plays rallies.

ttbot-rt runs the learned policy (strike.policy learned) with the GP target predictor against a
player profile. A learner process, in the same private network namespace (udpm, the project's
network rule), subscribes to ``TT_DECISION`` and ``TT_STROKE_RESULT``, joined on the robot's
flight id. When an incoming ball's result arrives, its transitions are those of the MDP
(episodes.py):

- each racket-frame step that did not start a move: (s_k, wait, 0, s_{k+1}); the last one of a
  window that ended without a move leads to s_0 (failure);
- the step whose move the arm started (``applied``): (s_m, pose, 0, s_1 if the ball was returned
  else s_0);

:class:`OnlineLearner` adds them to A~ and b~ (online_lstdq.OnlineLstdq: rank-one updates), solves,
and the learner pushes the new weights (``TT_MODEL_POLICY``, the next version) at once, before
the next incoming ball's window in practice (ttbot-rt answers within milliseconds on
TT_MODEL_STATUS, counted; each ball's record says which policy version decided it). Every `lspi_every` balls it re-runs LSPI
(Algorithm 1) on the grown sample set D, as the paper suggests, and restarts the online sums
from its result.

With ``--frozen`` the learner only records: the same run with the starting policy, on the same
seeds, is the comparison. The learning curve (per ball: returned, moved, pose, policy version)
goes to JSON and PNG.

The policy's exploration (``--epsilon``) is the model's epsilon: ttbot-rt draws it from its own
seeded RNG (decision/lspi_policy.h).
"""

from __future__ import annotations

import json
import logging
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from ttbot import atomic_io
from ttbot.anticipation import lspi, lstdq
from ttbot.anticipation.episodes import CONTINUOUS, S0, S1, WAIT, Samples
from ttbot.anticipation.in_play import difference_points, learned_overrides, rally_overrides, rate_row, returned, wilson
from ttbot.anticipation.online_lstdq import OnlineLstdq
from ttbot.anticipation.policy_model import PolicyModel

logger = logging.getLogger(__name__)

DEFAULT_LSPI_EVERY = 50


def flight_transitions(decisions: List, ok: bool):
    """The MDP samples [(s27, a, r, s27' or None, next kind)] of one incoming ball's racket-frame
    decisions (chronological decision_t) and its outcome (module doc)."""
    out = []
    for k, d in enumerate(decisions):
        s = np.asarray(d.state, float)
        if d.action != WAIT and d.applied:
            out.append((s, int(d.action), 0.0, None, S1 if ok else S0))
            return out
        if k + 1 < len(decisions):
            out.append((s, WAIT, 0.0, np.asarray(decisions[k + 1].state, float), CONTINUOUS))
        else:
            out.append((s, WAIT, 0.0, None, S0))  # the window ended without a move
    return out


@dataclass
class BallRecord:
    flight_id: int
    utime: int
    returned: bool
    moved: bool
    pose: int  # 0 none, 1..3 the action that moved
    policy_version: int  # of the decision that moved (or of the last decision)
    n_decisions: int


@dataclass
class OnlineLearner:
    """Algorithm 2 on the decisions and results of a run (no I/O: :func:`learner_loop` feeds it)."""

    policy: PolicyModel
    online: Optional[OnlineLstdq]  # None: frozen (records only)
    version: int
    lspi_every: int = DEFAULT_LSPI_EVERY
    ridge: float = lspi.DEFAULT_RIDGE
    pending: Dict[int, List] = field(default_factory=dict)
    records: List[BallRecord] = field(default_factory=list)
    update_ms: List[float] = field(default_factory=list)
    lspi_runs: List[dict] = field(default_factory=list)

    def on_decision(self, d) -> None:
        if d.step_source == 0 and d.flight_id > 0:  # SOURCE_RACKET_FRAME, a ball it follows
            self.pending.setdefault(d.flight_id, []).append(d)

    def on_result(self, r) -> Optional[PolicyModel]:
        """Books the ball; returns the new policy to push (None when frozen or nothing was learned)."""
        decisions = self.pending.pop(r.flight_id, [])
        # Older flights that never got a result (not judged) are dropped.
        for f in [f for f in self.pending if f < r.flight_id]:
            del self.pending[f]
        if not decisions:
            return None
        ok = returned(r)
        mover = next((d for d in decisions if d.action != WAIT and d.applied), None)
        self.records.append(BallRecord(int(r.flight_id), int(r.utime), ok, mover is not None,
                                       int(mover.action) if mover else 0,
                                       int((mover or decisions[-1]).policy_version), len(decisions)))
        if self.online is None:
            return None
        t0 = time.perf_counter()
        for s, a, rew, s_next, kind in flight_transitions(decisions, ok):
            sn = None if s_next is None else self.policy.states(s_next[None, :])[0]
            self.online.add(self.policy.states(s[None, :])[0], a, rew, sn, kind)
        w = self.online.solve()
        if len(self.records) % self.lspi_every == 0:
            t1 = time.perf_counter()
            D = self.online.samples
            res = lspi.lspi(self.policy.basis, D, self.online.batch_ridge, w0=w)
            self.lspi_runs.append({"ball": len(self.records), "samples": len(D), "iterations": res.iterations,
                                   "converged": res.converged, "s": time.perf_counter() - t1})
            self.online = OnlineLstdq(self.policy.basis, D, res.weights, self.online.batch_ridge)
            w = self.online.weights
        self.update_ms.append(1e3 * (time.perf_counter() - t0))
        self.version += 1
        self.policy = PolicyModel(self.policy.state_index, self.policy.basis, w.copy(), self.policy.epsilon,
                                  self.online.L)
        return self.policy

    def answer(self, r) -> Optional[PolicyModel]:
        """The policy to push for result `r`: what :meth:`on_result` learned or, online, the
        unchanged policy under the next version (a held result waits for a push after it: ttbot-rt's
        executive.result_hold); None when frozen."""
        p = self.on_result(r)
        if p is None and self.online is not None:
            self.version += 1
            p = self.policy
        return p

    def summary(self, last: int = 100) -> dict:
        ok = np.array([b.returned for b in self.records], bool)
        tail = ok[-last:]
        return {"balls": len(ok), "success": float(ok.mean()) if len(ok) else None,
                "last": last, "last_success": float(tail.mean()) if len(tail) else None,
                "last_ci95": wilson(int(tail.sum()), len(tail)),
                "lspi_runs": [{k: v for k, v in r.items() if k != "s"} for r in self.lspi_runs],
                "balls_detail": [b.__dict__ for b in self.records]}

    def timings(self) -> dict:
        """The wall-clock figures (not results: they differ from run to run)."""
        return {"update_ms_p50": float(np.median(self.update_ms)) if self.update_ms else None,
                "update_ms_max": float(np.max(self.update_ms)) if self.update_ms else None,
                "lspi_run_s": [r["s"] for r in self.lspi_runs]}


def initial_online(policy: PolicyModel, samples: Samples, ridge: float) -> OnlineLstdq:
    """Step 1 of Algorithm 2: A~, b~ of the training samples under the starting policy's w."""
    return OnlineLstdq(policy.basis, samples, policy.weights, ridge)


def learner_loop(learner: OnlineLearner, url: str, stop_after_s: float,
                 ready_file: Optional[Path] = None) -> dict:
    """Subscribes, feeds the learner, publishes what it learns on TT_MODEL_POLICY at once (no
    waiting: ttbot-rt's answers on TT_MODEL_STATUS arrive on the same LCM instance and are
    counted); returns after `stop_after_s` seconds without any message (the run ended). Returns
    the push counts: sent, accepted, refused (with the first reasons)."""
    import select

    import lcm

    from ttbot import auth, models, msgs

    from ttbot import netns

    lc = lcm.LCM(netns.with_receive_buffer(url))  # liblcm's default buffer loses datagrams under load
    lc.subscribe("TT_DECISION", lambda ch, data: learner.on_decision(msgs.decision_t.decode(data)))
    new: List[PolicyModel] = []
    lc.subscribe("TT_STROKE_RESULT",
                 lambda ch, data: new.append(learner.answer(msgs.stroke_result_t.decode(data))))
    pushes = {"sent": 0, "accepted": 0, "refused": 0, "reasons": []}

    def on_status(_c, data):
        st = models.Status.decode(data)
        if st.kind != msgs.model_status_t.KIND_POLICY:
            return
        if st.accepted:
            pushes["accepted"] += 1
        else:
            pushes["refused"] += 1
            if len(pushes["reasons"]) < 5:
                pushes["reasons"].append(f"version {st.version}: {st.reason}")

    lc.subscribe(models.STATUS_CHANNEL, on_status)
    channel = models.kind("policy").channel
    if ready_file:
        ready_file.write_text("ready\n")
    quiet_since = time.monotonic()
    seen_any = False
    while True:
        r, _, _ = select.select([lc.fileno()], [], [], 0.1)
        if r:
            lc.handle()
            seen_any = True
            quiet_since = time.monotonic()
        elif time.monotonic() - quiet_since > (stop_after_s if seen_any else 60.0):
            return pushes
        while new:
            p = new.pop(0)
            if p is not None:
                auth.publish(lc, channel, p.message(version=learner.version).encode())
                pushes["sent"] += 1


def _load_training_samples(data: Path, outcomes: Path, gp: Path):
    from ttbot.anticipation import cross_validation as cv
    from ttbot.anticipation import mdp_states
    from ttbot.anticipation import outcomes as oc
    from ttbot.anticipation.episodes import from_episodes
    from ttbot.anticipation.target_model import TargetModel

    t = cv.load_sets(data, ["train"])["train"]
    se = mdp_states.set_episodes(t, oc.load_set(outcomes, "train", t), TargetModel.load(gp))
    return from_episodes(se.episodes)


def worker_main(argv: List[str]) -> int:
    """The learner process (started inside the namespace by :func:`run`)."""
    import argparse

    p = argparse.ArgumentParser()
    p.add_argument("--policy", type=Path, required=True)
    p.add_argument("--url", required=True)
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--ready", type=Path, required=True)
    p.add_argument("--frozen", action="store_true")
    p.add_argument("--data", type=Path)
    p.add_argument("--outcomes", type=Path)
    p.add_argument("--gp", type=Path)
    p.add_argument("--ridge", type=float, default=lspi.DEFAULT_RIDGE)
    p.add_argument("--lspi-every", type=int, default=DEFAULT_LSPI_EVERY)
    a = p.parse_args(argv)
    from ttbot.anticipation import policy_model
    from ttbot.dataset import table as tbl

    policy = policy_model.PolicyModel.load(a.policy)
    version = policy_model.read_message(a.policy).version
    online = None
    if not a.frozen:
        online = initial_online(policy, _load_training_samples(a.data, a.outcomes, a.gp), a.ridge)
    learner = OnlineLearner(policy, online, version, a.lspi_every, a.ridge)
    pushes = learner_loop(learner, a.url, stop_after_s=5.0, ready_file=a.ready)
    out = learner.summary()
    out["frozen"] = bool(a.frozen)
    # The push counts depend on which answers arrived (UDP): with the timings, beside the result.
    tbl.write_json(tbl.timings_path(a.out), dict(learner.timings(), pushes=pushes))
    tbl.write_json(a.out, out)
    return 0


@dataclass
class OnlineRun:
    player: str
    duration_s: float
    policy: Path  # the starting policy (e.g. `ttbot anticipation learn` on player A)
    gp: Path
    data: Path
    outcomes: Path
    out: Path  # a directory: config, logs, JSON, PNG
    epsilon: float = 0.05
    seed: int = 1
    frozen: bool = False
    vision: str = "projected"  # the racket's and ball's perception: fast vision modes, or "images"
    lspi_every: int = DEFAULT_LSPI_EVERY


def play_overrides(run: OnlineRun, policy_file: Path, url: str) -> dict:
    """The run's ttbot-rt config; online, each stroke result waits for the learner's answer
    (executive.result_hold), so that the run is deterministic given its seed."""
    from ttbot import overrides as ov

    o = ov.merge(ov.merge(rally_overrides(run.player, run.vision), learned_overrides(policy_file, run.gp)),
                 {"lcm": {"url": url}})
    return o if run.frozen else ov.merge(o, {"executive": {"result_hold": True}})


#: Plays of a run whose learner missed messages, before giving up.
MAX_PLAYS = 3


def heard_in_log(log: Path) -> List[dict]:
    """The ball records a learner hearing every message would keep: TT_DECISION and
    TT_STROKE_RESULT read back from ttbot-rt's own log (complete: its publisher logs all it sends)."""
    from ttbot import msgs
    from ttbot.logs import iter_events

    ear = OnlineLearner(policy=None, online=None, version=0)  # records only
    for _, e in iter_events(log):
        if e.channel == "TT_DECISION":
            ear.on_decision(msgs.decision_t.decode(e.data))
        elif e.channel == "TT_STROKE_RESULT":
            ear.on_result(msgs.stroke_result_t.decode(e.data))
    return [b.__dict__ for b in ear.records]


def run(r: OnlineRun) -> dict:
    """One run (module doc): ttbot-rt and the learner in a private namespace, the learner's ball
    records then held against ttbot-rt's log: a learner that missed a datagram (UDP, a starved
    process) learned from other transitions, so the run is played again (at most MAX_PLAYS). Returns
    the learner's summary (also in OUT/online.json or OUT/frozen.json), with the wall clock's figures
    (OUT/online.learner.timings.json) under "timings"."""
    out = Path(r.out)
    tag = "frozen" if r.frozen else "online"
    for play in range(1, MAX_PLAYS + 1):
        heard = _play(r)
        logged = heard_in_log(out / f"{tag}.lcmlog")
        if heard["balls_detail"] == logged:
            break
        first = next((k for k, (a, b) in enumerate(zip(heard["balls_detail"], logged)) if a != b),
                     min(len(heard["balls_detail"]), len(logged)))
        logger.warning("%s run, play %d: the learner heard ball %d otherwise than ttbot-rt's log has it "
                       "(%d balls heard, %d logged): a lost datagram; playing the run again", tag, play, first,
                       len(heard["balls_detail"]), len(logged))
    else:
        raise RuntimeError(f"{tag} run: the learner missed messages in {MAX_PLAYS} plays (see the warnings)")
    from ttbot.dataset import table as tbl

    timings = heard.pop("timings")
    tbl.write_json(out / f"{tag}.json", heard)
    return dict(heard, timings=timings)


def _play(r: OnlineRun) -> dict:
    """One play of run `r`: the learner's summary as it heard the run (OUT/<tag>.learner.json)."""
    import os
    import subprocess

    from ttbot import _core, auth, netns, paths
    from ttbot import overrides as ov
    from ttbot.anticipation import policy_model

    out = Path(r.out)
    out.mkdir(parents=True, exist_ok=True)
    tag = "frozen" if r.frozen else "online"
    start = policy_model.PolicyModel.load(r.policy)
    version = policy_model.read_message(r.policy).version
    start.epsilon = 0.0 if r.frozen else float(r.epsilon)
    start_file = start.save(out / f"{tag}_start.policy", version=version)
    url = netns.UDPM_URL
    cfg = out / f"{tag}.config.yaml"
    atomic_io.write_text(cfg, _core.config_yaml(str(paths.default_config()), ov.dump(play_overrides(r, start_file, url))))
    env = auth.launcher_env(dict(os.environ))  # the key ttbot-rt and the learner share
    env["OPENBLAS_NUM_THREADS"] = "1"  # the learner's d x d updates: BLAS threads only slow them (online_lstdq.py)
    ready = out / f"{tag}.ready"
    ready.unlink(missing_ok=True)
    summary = out / f"{tag}.learner.json"
    worker = [sys.executable, "-m", "ttbot.anticipation.online_play", "--policy", str(start_file), "--url", url,
              "--out", str(summary), "--ready", str(ready), "--lspi-every", str(r.lspi_every)]
    worker += ["--frozen"] if r.frozen else ["--data", str(r.data), "--outcomes", str(r.outcomes), "--gp", str(r.gp)]
    rt_cmd = [str(paths.ttbot_rt()), "--config", str(cfg), "--clock", "fast", "--duration", str(r.duration_s),
              "--seed", str(r.seed), "--lcm-url", url, "--log", str(out / f"{tag}.lcmlog"), "--status-interval", "0"]
    # A killed start's namespace is deleted by the next (its record names it).
    with netns.private_namespace(record=out / f"{tag}.netns") as ns:
        w = ns.popen_ready(worker, ready, 300, "the learner", poll_s=0.1, env=env)
        with open(out / f"{tag}.rt.txt", "w") as rt_out:  # its task table
            rc = ns.run(rt_cmd, env=env, stdout=rt_out).returncode
        if rc != 0:
            raise RuntimeError(f"ttbot-rt exited with {rc}")
        if w.wait(timeout=120) != 0:
            raise RuntimeError(f"the learner exited with {w.returncode}")
    from ttbot.dataset import table as tbl

    return dict(json.loads(summary.read_text()), timings=json.loads(tbl.timings_path(summary).read_text()))


def last_returned(summary: dict, last: int = 100) -> tuple:
    """(returned, balls) over the last `last` balls of a run summary."""
    ok = [bool(b["returned"]) for b in summary["balls_detail"]][-last:]
    return int(sum(ok)), len(ok)


def compare(online: dict, frozen: dict, last: int = 100) -> dict:
    """The last `last` balls of the online run against the frozen run on the same seeds."""
    return {"last": last, "online": {k: online[k] for k in ("balls", "success", "last_success", "last_ci95")},
            "frozen": {k: frozen[k] for k in ("balls", "success", "last_success", "last_ci95")},
            "difference_points": 100 * (online["last_success"] - frozen["last_success"])}


def pooled(runs: List[dict], last: int = 100) -> dict:
    """The last `last` balls of every seed's online run against those of its frozen run, pooled
    over the seeds (`runs`: {"seed", "online", "frozen"} summaries): each side's returned of balls
    with its Wilson interval, and the difference with Newcombe's interval (in_play.difference_points)."""
    out: dict = {"last": last, "seeds": [int(r["seed"]) for r in runs]}
    for side in ("online", "frozen"):
        counts = [last_returned(r[side], last) for r in runs]
        out[side] = rate_row(sum(k for k, _ in counts), sum(n for _, n in counts))
    if out["online"]["balls"] and out["frozen"]["balls"]:
        out["difference_points"], out["difference_ci95_points"] = difference_points(out["online"], out["frozen"])
    return out


def plot(online: dict, frozen: dict, path: Path, window: int = 50) -> None:
    """The learning curves of one seed's online and frozen runs (:func:`plot_runs`)."""
    plot_runs([{"seed": None, "online": online, "frozen": frozen}], path, window)


def plot_runs(runs: List[dict], path: Path, window: int = 50) -> None:
    """Moving means over `window` balls of each run's online (solid) and frozen (dashed) returns;
    `runs`: {"seed", "online", "frozen"} summaries, one colour per seed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    for i, run in enumerate(runs):
        tag = "" if len(runs) == 1 else f", seed {run['seed']}"
        for name, style in (("online", "-"), ("frozen", "--")):
            ok = np.array([b["returned"] for b in run[name]["balls_detail"]], float)
            if len(ok) >= window:
                m = np.convolve(ok, np.ones(window) / window, mode="valid")
                label = ("online LSTD-Q" if name == "online" else "frozen") + f" ({window}-ball mean{tag})"
                ax.plot(np.arange(window, len(ok) + 1), 100 * m, style, color=f"C{i}", label=label)
    ax.set_xlabel("incoming ball")
    ax.set_ylabel("returned [%]")
    ax.set_ylim(0, 100)
    ax.set_title("online adaptation (Algorithm 2)")
    ax.legend(fontsize=7 if len(runs) > 1 else None)
    fig.tight_layout()
    from ttbot.plots import save

    save(fig, path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(worker_main(sys.argv[1:]))
