"""Training and test samples of the target predictor from a data set (ttbot.dataset.loader).

One model serves the whole stroke, so its training samples come from many instants of each
stroke: the inputs at every ``t`` of `times` before the opponent's hit, each paired with the
stroke's true hitting point (X, Z). The inputs (gp_target_model_t.FEATURES_STROKE_SWING) are the
15 of loader.FEATURES — what perception reported at the last racket frame at or before the
instant — and the time since perception saw the swing start at that frame. The time to the hit
is not an input: in the loop the robot does not know it (the contact time is the simulator's
truth); the time since the perceived swing start is what it knows of the stroke's phase.

The swing start is found as the robot finds it (perception/swing_detector.h, its default
config): the first racket frame whose perceived speed reaches 0.5 m/s after at least 3 frames
below 0.25 m/s; a later such rise replaces it. An instant before the stroke's first racket
sample, without a ball state yet, or before a swing start was seen, gives no training sample;
at such an instant the evaluation uses the model's prior (what ttbot-rt answers then).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from ttbot.dataset import loader

FRAME_S = 1.0 / 60.0  # the opponent cameras' frame period
# Fig. 7's times: 0.4 s to 0 s before the hit, every frame (25 instants).
EVAL_TIMES = tuple(round(0.4 - k * FRAME_S, 10) for k in range(25))[:-1] + (0.0,)
# Training instants: every other frame over the same span (13), so the evaluation's odd frames
# fall between training instants.
TRAIN_TIMES = tuple(round(0.4 - k * 2 * FRAME_S, 10) for k in range(12)) + (0.0,)


# perception/swing_detector.h, SwingDetectorConfig defaults (tests/python/test_gp.py holds them
# equal to the default config's perception.swing).
SWING_START_SPEED = 0.5  # [m/s]
SWING_REST_SPEED = 0.25  # [m/s]
SWING_REST_FRAMES = 3
FEATURE_NAMES = tuple(loader.FEATURES) + ("time_since_swing",)


def swing_start_utime(utime: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Per racket frame of one series: the latest perceived swing start at or before it [us]
    (-1: none yet), as perception/swing_detector.h finds it."""
    out = np.full(len(utime), -1, dtype=np.int64)
    rest, start = 0, -1
    for j, (t, v) in enumerate(zip(utime, speed)):
        if v < SWING_REST_SPEED:
            rest += 1
        else:
            if v >= SWING_START_SPEED:
                if rest >= SWING_REST_FRAMES:
                    start = int(t)
                rest = 0
        out[j] = start
    return out


def swing_since(table) -> np.ndarray:
    """Per sample row: the time since the latest perceived swing start in its stroke's series [s]
    (NaN: none yet). The detector at a sample sees only the samples before it, so one pass per
    series serves every instant."""
    out = np.full(len(table["sample_utime"]), np.nan)
    for lo, m in zip(table["stroke_series_start"].astype(int), table["stroke_series_len"].astype(int)):
        ut = table["sample_utime"][lo:lo + m]
        start = swing_start_utime(ut, np.linalg.norm(table["sample_velocity"][lo:lo + m], axis=1))
        seen = start >= 0
        out[lo:lo + m][seen] = (ut[seen] - start[seen]) * 1e-6
    return out


def features(table, t_before_hit: float, strokes: Optional[Sequence[int]] = None,
             since: Optional[np.ndarray] = None) -> np.ndarray:
    """Inputs (n, 16) of the strokes at `t_before_hit` [s]: loader.design_matrix's 15 and the
    time since the perceived swing start [s] (NaN: no swing seen yet, or no racket sample).
    `since`: swing_since(table), when the caller asks for many instants of one table."""
    idx = np.arange(len(table["stroke_contact_utime"])) if strokes is None else np.asarray(strokes, dtype=np.int64)
    if since is None:
        since = swing_since(table)
    X15, _ = loader.design_matrix(table, t_before_hit, idx)
    out = np.full(len(idx), np.nan)
    cut = loader._cut_utime(table["stroke_contact_utime"][idx], t_before_hit)  # as design_matrix cuts
    for k, i in enumerate(idx):
        lo = int(table["stroke_series_start"][i])
        ut = table["sample_utime"][lo:lo + int(table["stroke_series_len"][i])]
        j = int(np.searchsorted(ut, cut[k], side="right")) - 1
        if j >= 0:
            out[k] = since[lo + j]
    return np.c_[X15, out]


@dataclass
class Samples:
    X: np.ndarray  # (n, 15) features
    Y: np.ndarray  # (n, 2) targets (X, Z) [m]
    stroke: np.ndarray  # (n,) stroke row in its table (plus `offset` of the set, see stack)
    t_before_hit: np.ndarray  # (n,) [s]

    def __len__(self) -> int:
        return len(self.X)

    def take(self, rows) -> "Samples":
        return Samples(self.X[rows], self.Y[rows], self.stroke[rows], self.t_before_hit[rows])


def samples(table, times: Sequence[float] = TRAIN_TIMES, strokes: Optional[Sequence[int]] = None,
            stroke_offset: int = 0) -> Samples:
    """Every (stroke, time) sample with complete features, stroke-major then by time."""
    idx = np.arange(len(table["stroke_contact_utime"])) if strokes is None else np.asarray(strokes, dtype=np.int64)
    Xs, Ys, S, T = [], [], [], []
    Y_all = table["stroke_true_hit"][idx][:, 1:3].astype(float)
    since = swing_since(table)
    for t in times:
        X, Y = features(table, t, idx, since), Y_all
        ok = np.isfinite(X).all(axis=1)
        Xs.append(X[ok])
        Ys.append(Y[ok])
        S.append(idx[ok] + stroke_offset)
        T.append(np.full(int(ok.sum()), float(t)))
    X, Y, S, T = (np.concatenate(a) for a in (Xs, Ys, S, T))
    order = np.lexsort((-T, S))
    return Samples(X[order], Y[order], S[order], T[order])


def stack(parts: Sequence[Samples]) -> Samples:
    return Samples(*(np.concatenate([getattr(p, f) for p in parts]) for f in ("X", "Y", "stroke", "t_before_hit")))
