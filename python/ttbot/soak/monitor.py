"""What the soak counts in everything ttbot-rt publishes: a pure class fed with decoded messages.

Per channel: messages received, undecodable ones, non-finite numbers (NaN/Inf in any field,
:mod:`ttbot.soak.nonfinite`). From TT_LOOP_STATS: per task ticks and missed deadlines, the
publisher's queue overflows (``dropped_messages``) and per input channel received/refused.
From TT_MODEL_STATUS: answers, accepted or refused (with the reasons). Rallies (TT_RALLY) and
the robot's strokes (TT_STROKE_RESULT).

Receive-side losses the soak can see: gaps in TT_ROBOT_STATE's ``utime`` (published every
control tick, so consecutive stamps are one control period apart) and in each camera's
``frame_seq`` on TT_BALL_DETECTIONS, plus, at the end, the total received against the
publisher's own count in ttbot-rt's summary (``messages.published``). Kernel socket-buffer
overflows are not visible to an LCM subscriber by themselves; they show up as those gaps.
"""

from __future__ import annotations

from collections import Counter, defaultdict
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from ttbot import msgs

#: The channels ttbot-rt only receives (operator commands, model pushes): not counted as its output.
INPUT_PREFIXES = ("TT_CONTROL", "TT_MODEL_RACKET_TRACKER", "TT_MODEL_GP", "TT_MODEL_POLICY", "TT_MODEL_STRIKING")


def output_channels() -> Dict[str, type]:
    """channel -> msgs class of every channel ttbot-rt publishes (ttbot._core.CHANNELS, the one list)."""
    from ttbot import _core

    return {c: getattr(msgs, t) for c, (t, _) in _core.CHANNELS.items() if c not in INPUT_PREFIXES}


@dataclass
class SequenceGaps:
    """Missing members of a sequence expected to grow by `step` (a utime series, a frame_seq)."""
    step: int
    last: Optional[int] = None
    missing: int = 0
    out_of_order: int = 0
    examples: List[tuple] = field(default_factory=list)  # the first few gaps: (before, after)

    def add(self, value: int) -> None:
        if self.last is not None:
            d = value - self.last
            if d <= 0:
                self.out_of_order += 1
                return
            n = max(0, round(d / self.step) - 1)
            if n and len(self.examples) < 5:
                self.examples.append((self.last, value))
            self.missing += n
        self.last = value


@dataclass
class SoakMonitor:
    control_period_us: int = 2000
    received: Counter = field(default_factory=Counter)
    undecodable: Counter = field(default_factory=Counter)
    nonfinite: Counter = field(default_factory=Counter)
    nonfinite_examples: List[str] = field(default_factory=list)  # first few: channel and utime
    loop: Optional[object] = None  # the last loop_stats_t
    loop_messages: int = 0
    statuses: List[object] = field(default_factory=list)  # every model_status_t
    rallies: int = 0
    robot_returns_in_rallies: int = 0
    strokes: int = 0
    returned: int = 0
    faults: int = 0  # TT_FAULT messages that enter a fault
    robot_state_gaps: SequenceGaps = field(default_factory=lambda: SequenceGaps(2000))
    camera_gaps: Dict[int, SequenceGaps] = field(default_factory=lambda: defaultdict(lambda: SequenceGaps(1)))

    def __post_init__(self):
        self.robot_state_gaps = SequenceGaps(self.control_period_us)

    def on_undecodable(self, channel: str) -> None:
        self.received[channel] += 1
        self.undecodable[channel] += 1

    def on_message(self, channel: str, m) -> None:
        from ttbot.soak.nonfinite import count_nonfinite

        self.received[channel] += 1
        bad = count_nonfinite(m)
        if bad:
            self.nonfinite[channel] += bad
            if len(self.nonfinite_examples) < 10:
                self.nonfinite_examples.append(f"{channel} utime {getattr(m, 'utime', '?')}: {bad} non-finite")
        if channel == "TT_ROBOT_STATE":
            self.robot_state_gaps.add(m.utime)
        elif channel == "TT_BALL_DETECTIONS":
            self.camera_gaps[m.camera_id].add(m.frame_seq)
        elif channel == "TT_LOOP_STATS":
            self.loop = m
            self.loop_messages += 1
        elif channel == "TT_MODEL_STATUS":
            self.statuses.append(m)
        elif channel == "TT_RALLY":
            self.rallies += 1
            self.robot_returns_in_rallies += int(m.robot_returns)
        elif channel == "TT_STROKE_RESULT":
            self.strokes += 1
            self.returned += int(bool(m.hit and m.over_net and m.on_opponent_half))
        elif channel == "TT_FAULT":
            self.faults += int(bool(m.active))

    # --- figures ---------------------------------------------------------------------------------

    @property
    def nonfinite_total(self) -> int:
        return sum(self.nonfinite.values())

    @property
    def received_total(self) -> int:
        return sum(self.received.values())

    @property
    def gaps_total(self) -> int:
        return self.robot_state_gaps.missing + sum(g.missing for g in self.camera_gaps.values())

    def tasks(self) -> Dict[str, dict]:
        """Per task of the last TT_LOOP_STATS: ticks, missed, period error p99/max [ms]."""
        m = self.loop
        if m is None:
            return {}
        return {m.name[i]: {"rate_hz": m.rate_hz[i], "ticks": int(m.ticks[i]), "missed": int(m.missed[i]),
                            "period_error_p99_ms": m.period_error_p99_ms[i],
                            "period_error_max_ms": m.period_error_max_ms[i]} for i in range(m.n_tasks)}

    def inputs(self) -> Dict[str, dict]:
        m = self.loop
        if m is None:
            return {}
        return {m.input_channel[i]: {"received": int(m.input_received[i]), "refused": int(m.input_refused[i])}
                for i in range(m.n_inputs)}

    def publisher_dropped(self) -> Optional[int]:
        return None if self.loop is None else int(self.loop.dropped_messages)
