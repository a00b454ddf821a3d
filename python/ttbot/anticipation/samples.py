"""Training and test samples of the target predictor from a data set (ttbot.dataset.loader).

One model serves the whole stroke, so its training samples come from many instants of each
stroke: the features (loader.FEATURES, what perception reported at the last racket frame at or
before the instant) at every ``t`` of `times` before the opponent's hit, each paired with the
stroke's true hitting point (X, Z). An instant before the stroke's first racket sample, or
without a ball state yet, gives no sample. The time itself is not an input: in the loop the
robot does not know how long it is to the hit (the contact time is the simulator's truth).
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
    for t in times:
        X, Y = loader.design_matrix(table, t, idx)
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
