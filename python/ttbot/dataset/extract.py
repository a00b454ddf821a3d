"""One recording's LCM log -> a :mod:`ttbot.dataset.table` of its usable opponent strokes and
its rallies.

A stroke is usable for learning when its racket met the ball (``hit``) and the ball then
crosses the robot's virtual hitting plane (``has_true_hit``); its target is the true hitting
point ``true_hit`` (world x, y, z on the plane). Its observed series is what perception
reported around the stroke, as the anticipation paper's predictor and reaction policy see it:

- every TT_OPPONENT_RACKET message (60 Hz) with
  ``start_utime - SERIES_LEAD_US <= utime <= contact_utime + SERIES_TAIL_US`` (the predictor
  uses the samples up to the contact; the reaction policy's decision window goes on after it),
- with each racket sample, the latest TT_BALL_STATE at or before its utime (before contact the
  ball on its way to the opponent, after it the incoming ball); ``ball_utime`` says which one
  (-1 and NaN when none precedes the sample).

Times are the messages' own ``utime`` (not the log's receive time), so a replay gives the same
series. Rallies come from TT_RALLY (one per finished rally); a rally still running when the log
ends has no message and is left out.

The log is read in one pass (:func:`ttbot.logs.iter_events`); a truncated or corrupt log raises
:class:`ttbot.logs.LogCorruptError` naming the file and byte offset.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Dict, List, Union

import numpy as np

from ttbot import logs
from ttbot.dataset import table as tbl

SERIES_LEAD_US = 200_000  # the series starts 0.2 s before the swing does
SERIES_TAIL_US = 300_000  # and ends 0.3 s after the contact (the reaction policy's window, issue 11)

RACKET_CHANNEL = "TT_OPPONENT_RACKET"
BALL_CHANNEL = "TT_BALL_STATE"
STROKE_CHANNEL = "TT_OPPONENT_STROKE"
RALLY_CHANNEL = "TT_RALLY"
_TYPES = {RACKET_CHANNEL: "racket_pose_t", BALL_CHANNEL: "ball_state_t",
          STROKE_CHANNEL: "opponent_stroke_t", RALLY_CHANNEL: "rally_t"}


def _read(path: Union[str, Path]) -> Dict[str, list]:
    """The decoded messages of the four channels, in log order."""
    classes = {ch: logs.message_class(t) for ch, t in _TYPES.items()}
    msgs: Dict[str, list] = {ch: [] for ch in _TYPES}
    for offset, event in logs.iter_events(path, strict=True):
        cls = classes.get(event.channel)
        if cls is None:
            continue
        try:
            msgs[event.channel].append(cls.decode(event.data))
        except (ValueError, struct.error) as e:  # a fingerprint mismatch, a short message
            raise logs.LogCorruptError(path, offset, f"event {event.eventnum} on {event.channel} "
                                       f"does not decode as ttbot_msgs.{_TYPES[event.channel]}: {e}") from None
    return msgs


def _by_utime(items: list) -> list:
    return sorted(items, key=lambda m: m.utime)  # stable: equal times keep log order


def extract_log(path: Union[str, Path], seed: int) -> tbl.Table:
    """The usable strokes (with series) and finished rallies of one log; `seed` is the run's
    seed, stored with every row as half of its key."""
    msgs = _read(path)
    rackets = _by_utime(msgs[RACKET_CHANNEL])
    balls = _by_utime(msgs[BALL_CHANNEL])
    r_utime = np.asarray([m.utime for m in rackets], dtype=np.int64)
    b_utime = np.asarray([m.utime for m in balls], dtype=np.int64)
    b_pos = np.asarray([m.pos for m in balls], dtype=float).reshape(-1, 3)
    b_vel = np.asarray([m.vel for m in balls], dtype=float).reshape(-1, 3)

    strokes = sorted((m for m in msgs[STROKE_CHANNEL] if m.hit and m.has_true_hit),
                     key=lambda m: m.stroke_id)
    srows: Dict[str, list] = {name: [] for name in tbl.STROKE_FIELDS}
    xrows: Dict[str, list] = {name: [] for name in tbl.SAMPLE_FIELDS}
    start = 0
    for s in strokes:
        lo = int(np.searchsorted(r_utime, s.start_utime - SERIES_LEAD_US, side="left"))
        hi = int(np.searchsorted(r_utime, s.contact_utime + SERIES_TAIL_US, side="right"))
        for name in tbl.STROKE_FIELDS:
            if name not in ("seed", "series_start", "series_len"):
                srows[name].append(getattr(s, name))
        srows["seed"].append(seed)
        srows["series_start"].append(start)
        srows["series_len"].append(hi - lo)
        start += hi - lo
        for m in rackets[lo:hi]:
            j = int(np.searchsorted(b_utime, m.utime, side="right")) - 1
            xrows["utime"].append(m.utime)
            xrows["center"].append(m.center)
            xrows["normal"].append(m.normal)
            xrows["velocity"].append(m.velocity)
            xrows["confidence"].append(m.confidence)
            xrows["ball_utime"].append(int(b_utime[j]) if j >= 0 else -1)
            xrows["ball_pos"].append(b_pos[j] if j >= 0 else [np.nan] * 3)
            xrows["ball_vel"].append(b_vel[j] if j >= 0 else [np.nan] * 3)

    rallies = sorted(msgs[RALLY_CHANNEL], key=lambda m: m.rally_id)
    rrows: Dict[str, List] = {name: [] for name in tbl.RALLY_FIELDS}
    for r in rallies:
        for name in tbl.RALLY_FIELDS:
            if name not in ("seed", "end_utime", "first_stroke"):
                rrows[name].append(getattr(r, name))
        rrows["seed"].append(seed)
        rrows["end_utime"].append(r.utime)
        rrows["first_stroke"].append(-1)  # linked below

    out = tbl.columns("stroke", srows)
    out.update(tbl.columns("sample", xrows))
    out.update(tbl.columns("rally", rrows))
    return tbl.concat([out])  # links rally_first_stroke


def usable_rallies(table: tbl.Table) -> np.ndarray:
    """Rows of the rallies that count for a rally set: finished, first stroke usable."""
    return np.flatnonzero(table["rally_first_stroke"] >= 0)


def rally_strokes(table: tbl.Table, rallies: np.ndarray) -> np.ndarray:
    """Stroke rows belonging to the given rally rows, in stroke order."""
    keys = set(zip(table["rally_seed"][rallies].tolist(), table["rally_rally_id"][rallies].tolist()))
    return np.asarray([i for i, k in enumerate(zip(table["stroke_seed"].tolist(),
                                                   table["stroke_rally_id"].tolist())) if k in keys],
                      dtype=np.int64)
