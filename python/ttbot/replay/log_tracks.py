"""What a replay draws, read from an LCM log in one pass and looked up by time.

Every track is indexed by its messages' own ``utime`` (the simulated clock of the run), not by
the log's receive time: on the fast clock the two differ. The replay's time axis starts at the
first robot state (t = 0 is the first control tick).

The truth channels (``TT_BALL_TRUTH``, ``TT_OPPONENT_RACKET_TRUTH``) are read here to *draw* the
scene only; overlays of what the robot perceived and decided come from its own channels.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Optional

import numpy as np

from ttbot import logs

#: Channels a replay reads; the first one must have events (it defines the time axis).
CHANNELS = (
    "TT_ROBOT_STATE", "TT_BALL_TRUTH", "TT_OPPONENT_RACKET_TRUTH", "TT_BALL_POSITION", "TT_BALL_STATE",
    "TT_STRIKE_PLAN", "TT_TARGET_PREDICTION", "TT_DECISION", "TT_STROKE_RESULT", "TT_BALL_DETECTIONS",
)


class ReplayLogError(ValueError):
    """A log a replay cannot use; the message names the channel or byte offset at fault."""


@dataclass
class Track:
    """One channel's decoded columns, sorted by message time ``t`` [s since the replay's zero]."""

    channel: str
    t: np.ndarray
    columns: Dict[str, np.ndarray]

    def __len__(self) -> int:
        return len(self.t)

    def __getitem__(self, field: str) -> np.ndarray:
        return self.columns[field]

    def last_index(self, t: float) -> int:
        """Index of the last message at or before `t`, −1 when there is none."""
        return int(np.searchsorted(self.t, t, side="right")) - 1

    def window(self, t0: float, t1: float) -> slice:
        """Messages with t0 < t ≤ t1."""
        return slice(int(np.searchsorted(self.t, t0, side="right")), int(np.searchsorted(self.t, t1, side="right")))

    def interpolate(self, field: str, t: float) -> Optional[np.ndarray]:
        """Linear interpolation of a numeric field at t; None outside the track's span."""
        i = self.last_index(t)
        if i < 0 or (i == len(self.t) - 1 and t > self.t[i]):
            return None
        v0 = np.asarray(self.columns[field][i], dtype=float)
        if i + 1 >= len(self.t) or self.t[i + 1] <= self.t[i]:
            return v0
        w = (t - self.t[i]) / (self.t[i + 1] - self.t[i])
        return (1 - w) * v0 + w * np.asarray(self.columns[field][i + 1], dtype=float)


@dataclass
class LogTracks:
    path: Path
    zero_utime: int  # the first robot state's utime: t = 0
    duration: float  # [s] from t = 0 to the last robot state
    tracks: Dict[str, Track]

    def __getitem__(self, channel: str) -> Track:
        return self.tracks[channel]


def read_log_tracks(path: Path) -> LogTracks:
    """All replay channels of `path`. Raises FileNotFoundError, ReplayLogError (a truncated or
    corrupt log: its byte offset; a foreign log: what is missing and which channels it holds)."""
    path = Path(path)
    try:
        raw = logs.read_channels(path, CHANNELS)
    except logs.LogCorruptError as e:
        raise ReplayLogError(f"{e.path}: unreadable at byte offset {e.offset}: {e.reason}") from None
    state = raw["TT_ROBOT_STATE"]
    if len(state["utime"]) == 0:
        info = logs.log_info(path, strict=False)
        found = ", ".join(f"{c} ({v['count']})" for c, v in info["channels"].items()) or "no events"
        raise ReplayLogError(f"{path}: no TT_ROBOT_STATE events, so nothing to replay (not a ttbot-rt log?); "
                             f"channels in it: {found}")
    zero = int(state["utime"].min())
    tracks = {}
    for channel, cols in raw.items():
        utime = np.asarray(cols["utime"], dtype=np.int64)
        order = np.argsort(utime, kind="stable")
        tracks[channel] = Track(channel, (utime[order] - zero) * 1e-6,
                                {k: v[order] for k, v in cols.items()})
    return LogTracks(path, zero, float(tracks["TT_ROBOT_STATE"].t[-1]), tracks)


class TruthScene:
    """The logged truth at a time, as the renderers draw it (drawing only, never the robot): the
    ball in play (not blended across a change of flight) and the opponent's racket."""

    def __init__(self, tracks: LogTracks):
        self.balls = tracks["TT_BALL_TRUTH"]
        self.rackets = tracks["TT_OPPONENT_RACKET_TRUTH"]

    def at(self, t: float) -> dict:
        j = self.balls.last_index(t)
        ball = vel = None
        if j >= 0 and self.balls["in_play"][j]:
            ball, vel = self.balls.interpolate("pos", t), self.balls.interpolate("vel", t)
            if ball is None or (j + 1 < len(self.balls) and self.balls["flight_id"][j + 1] != self.balls["flight_id"][j]):
                ball, vel = np.asarray(self.balls["pos"][j], float), np.asarray(self.balls["vel"][j], float)
        c = self.rackets.interpolate("center", t)
        return {"ball_pos": ball, "ball_vel": vel, "racket_center": c, "racket_normal": self.rackets.interpolate("normal", t),
                "racket_velocity": self.rackets.interpolate("velocity", t)}
