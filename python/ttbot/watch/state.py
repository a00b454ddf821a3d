"""What ``ttbot watch`` knows about a running ttbot-rt: counters and the latest messages.

A pure class fed with decoded messages and the receiving time (any monotonic clock, seconds):
no terminal, no LCM, so its numbers are tested on constructed messages. The view reads it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from collections import deque
from typing import Deque, Dict, List, Optional

from ttbot import models, msgs
from ttbot.anticipation import in_play

#: The channels the dashboard reads; their types come from ttbot._core.CHANNELS (the loop fails
#: at start if one is not there, so a renamed channel cannot go unnoticed).
CHANNELS = ("TT_STROKE_RESULT", "TT_LOOP_STATS", "TT_MODEL_STATUS", "TT_DECISION", "TT_STRIKE_PLAN")

#: Loop statistics messages (1 per simulated second) over which the task rates are measured.
RATE_WINDOW = 5

ACTIONS = {msgs.decision_t.ACTION_WAIT: "wait", msgs.decision_t.ACTION_FOREHAND: "forehand",
           msgs.decision_t.ACTION_MIDDLE: "middle", msgs.decision_t.ACTION_BACKHAND: "backhand"}
POSES = {msgs.strike_plan_t.POSE_NONE: "none", msgs.strike_plan_t.POSE_FOREHAND: "forehand",
         msgs.strike_plan_t.POSE_MIDDLE: "middle", msgs.strike_plan_t.POSE_BACKHAND: "backhand"}
SOURCES = {msgs.decision_t.SOURCE_RACKET_FRAME: "racket frame", msgs.decision_t.SOURCE_BALL_STATE: "ball state"}


def outcome(r) -> str:
    """One word or two for a stroke_result_t, the judge's order of failures."""
    if not r.hit:
        return "missed"
    if not r.over_net:
        return "hit, into the net"
    if not r.on_opponent_half:
        return "hit, out"
    return "returned"


@dataclass
class TaskRow:
    """One task of TT_LOOP_STATS, with its rate measured over the last two messages."""
    name: str
    rate_hz: float  # configured
    ticks: int
    sim_rate_hz: float  # ticks per simulated second
    wall_rate_hz: float  # ticks per wall second (fast clock: above the configured rate)
    p99_ms: float
    max_ms: float
    exec_max_ms: float
    missed: int


@dataclass
class ModelRow:
    """One model kind: what TT_LOOP_STATS counts on its channel and ttbot-rt's last answer."""
    kind: int
    name: str
    channel: str
    received: int = 0
    refused: int = 0
    accepted_answers: int = 0
    refused_answers: int = 0
    last: Optional[object] = None  # model_status_t
    in_use: Optional[int] = None  # version seen in use (TT_DECISION's policy_version)


@dataclass
class WatchState:
    """Counters of the strokes, the last message of each kind, per-task loop figures."""

    strokes: int = 0
    returned: int = 0
    hits: int = 0
    rewards: int = 0  # strokes with reward_valid
    reward_sum: float = 0.0
    last_stroke: Optional[object] = None
    loop: Optional[object] = None  # the last loop_stats_t
    tasks: List[TaskRow] = field(default_factory=list)
    realtime_factor: float = float("nan")
    decision: Optional[object] = None  # the last decision_t
    chosen: Optional[object] = None  # the last applied decision_t (the pose the arm went to)
    plan: Optional[object] = None  # the last strike_plan_t
    restarts: int = 0  # ttbot-rt's clock went back: a new run, counters restarted
    messages: int = 0
    undecodable: int = 0  # messages on a watched channel that did not decode as its type
    last_message_at: Optional[float] = None
    models: Dict[int, ModelRow] = field(default_factory=dict)
    _history: Deque[tuple] = field(default_factory=lambda: deque(maxlen=RATE_WINDOW), repr=False)

    def __post_init__(self):
        # One row per kind of the registry `ttbot model push` uses, before any answer arrives.
        self.models = {k.kind: ModelRow(k.kind, name, k.channel) for name, k in models.KINDS.items()}

    # --- input -------------------------------------------------------------------------------

    def on_message(self, channel: str, msg, now: float) -> None:
        """A decoded message of one of CHANNELS, received at `now`."""
        if self._clock_went_back(msg):
            self._restart()
        self.messages += 1
        self.last_message_at = now
        handler = {"TT_STROKE_RESULT": self._stroke, "TT_LOOP_STATS": self._loop_stats,
                   "TT_MODEL_STATUS": self._model_status, "TT_DECISION": self._decision,
                   "TT_STRIKE_PLAN": self._plan}.get(channel)
        if handler is None:
            raise ValueError(f"ttbot watch does not read {channel}")
        handler(msg)

    def on_undecodable(self, channel: str, now: float) -> None:
        """A message on `channel` that did not decode: counted (and shown), never fatal."""
        self.undecodable += 1
        self.last_message_at = now

    def _clock_went_back(self, msg) -> bool:
        # Every message carries ttbot-rt's clock; only the loop stats come steadily enough to tell
        # a restart from out-of-order channels (a plan may be stamped after the next loop stats).
        return (self.loop is not None and hasattr(msg, "sim_time_s")
                and msg.sim_time_s + 1e-9 < self.loop.sim_time_s)

    def _restart(self) -> None:
        restarts = self.restarts + 1
        self.__dict__.update(WatchState().__dict__)
        self.restarts = restarts

    def _stroke(self, r) -> None:
        self.strokes += 1
        self.returned += in_play.returned(r)
        self.hits += bool(r.hit)
        if r.reward_valid:
            self.rewards += 1
            self.reward_sum += r.reward
        self.last_stroke = r

    def _loop_stats(self, m) -> None:
        prev = {t.name: t for t in self.tasks}
        # Rates over the last RATE_WINDOW intervals (from the run's start before that): a task
        # ticking before or after the stats task in the same step is off by one tick per window.
        since_sim, since_wall, since_ticks = self._history[0] if self._history else (0.0, 0.0, {})
        d_sim, d_wall = m.sim_time_s - since_sim, m.wall_time_s - since_wall
        rows = []
        for i in range(m.n_tasks):
            name, ticks = m.name[i], m.ticks[i]
            old = prev.get(name)
            d_ticks = ticks - since_ticks.get(name, 0)
            # The closing message may repeat the last tick's time: keep the rates measured before.
            sim_rate = d_ticks / d_sim if d_sim > 0 else (old.sim_rate_hz if old else float("nan"))
            wall_rate = d_ticks / d_wall if d_wall > 0 and d_sim > 0 else (old.wall_rate_hz if old else float("nan"))
            rows.append(TaskRow(name, m.rate_hz[i], ticks, sim_rate, wall_rate, m.period_error_p99_ms[i],
                                m.period_error_max_ms[i], m.exec_time_max_ms[i], m.missed[i]))
        if not self._history or m.sim_time_s > self._history[-1][0]:
            self._history.append((m.sim_time_s, m.wall_time_s, dict(zip(m.name, m.ticks))))
        if d_sim > 0 and d_wall > 0:
            self.realtime_factor = d_sim / d_wall
        self.tasks = rows
        self.loop = m
        by_channel = {row.channel: row for row in self.models.values()}
        for i in range(m.n_inputs):
            row = by_channel.get(m.input_channel[i])
            if row is not None:
                row.received, row.refused = m.input_received[i], m.input_refused[i]

    def _model_status(self, s) -> None:
        row = self.models.get(s.kind)
        if row is None:  # a kind newer than this package: show it rather than drop it
            row = self.models[s.kind] = ModelRow(s.kind, f"kind {s.kind}", "?")
        row.last = s
        if s.accepted:
            row.accepted_answers += 1
        else:
            row.refused_answers += 1
        row.in_use = s.active_version

    def _decision(self, d) -> None:
        self.decision = d
        if d.applied:
            self.chosen = d
        policy = self.models.get(msgs.model_status_t.KIND_POLICY)
        if policy is not None:
            policy.in_use = d.policy_version

    def _plan(self, p) -> None:
        self.plan = p

    # --- figures -----------------------------------------------------------------------------

    @property
    def success_rate(self) -> float:
        return self.returned / self.strokes if self.strokes else float("nan")

    @property
    def success_ci95(self) -> List[float]:
        """Wilson score 95 % interval of the success rate ([0, 1] before the first stroke)."""
        return in_play.wilson(self.returned, self.strokes)

    @property
    def mean_reward(self) -> float:
        return self.reward_sum / self.rewards if self.rewards else float("nan")

    def status(self, now: float, stale_after_s: float) -> str:
        """"waiting" before the first message, "stale" when none came for `stale_after_s`, else "live"."""
        if self.last_message_at is None:
            return "waiting"
        return "stale" if now - self.last_message_at > stale_after_s else "live"

    def age(self, now: float) -> float:
        """Seconds since the last message (inf before the first)."""
        return math.inf if self.last_message_at is None else now - self.last_message_at
