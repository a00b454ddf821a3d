"""The anticipation MDP's episodes from a data set and its outcome tables (Wang et al. 2011,
Sec. II-A; ALGORITHMS.md part A, MDP): the state at each decision step as ttbot-rt computes it
in the loop, joined with the simulated outcome of every pose at that step.

State. At a racket frame the loop's decision input is the 27-entry decision state
(cpp/decision/decision_state.h, policy_model.STATE_NAMES). From a data set's sample rows (what
perception reported at each racket frame of the opponent's stroke, and the ball state it had
then) this module rebuilds the entries the policy reads:

- 0, 1: the time since perception saw the swing start, and whether it has (the swing detector,
  samples.swing_since, as perception/swing_detector.h);
- 2..6: the target predictor's answer for that frame (target_model.TargetModel.predict on the
  frame's inputs, the model ttbot-rt runs: the C++ predictor equals it to 1e-9, issue 10): valid,
  mean X, mean Z, variance X, variance Z; with no ball state yet the loop has no prediction
  (valid 0, the rest 0, as prediction::TargetPrediction{});
- 7..24: the racket and ball as perceived (racket seen 1 on every frame of a series);
- 25 (time since the incoming ball was first perceived) and 26 (the arm's phase) are not in a
  data set: NaN here, and a policy that reads them is refused (:func:`check_state_index`).

The policy's state (:data:`STATE_INDEX`) is the paper's: "the prediction of the target with
associated uncertainty", and where in the stroke the robot is: (time since the swing, mean X,
mean Z, var X, var Z). Nothing from the simulator's truth enters it. The true hitting point, the
true contact time and the outcomes are used only to score and to learn.

Decision steps are the outcome files' frames (outcomes.decision_frames: every `step`-th racket
frame from the first with a perceived swing start to 0.3 s after the contact), so an episode's
wait leads to the next of those frames.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

from ttbot.anticipation import outcomes as oc
from ttbot.anticipation import samples as smp
from ttbot.anticipation.episodes import Episode
from ttbot.anticipation.policy_model import STATE_NAMES, STATE_SIZE
from ttbot.anticipation.target_model import FEATURES_STROKE_SWING, TargetModel
from ttbot.dataset import loader
from ttbot.regions import region_of

STATE_INDEX = (0, 3, 4, 5, 6)  # time_since_swing, target_mean_x, target_mean_z, target_var_x, target_var_z
NOT_IN_DATA = (25, 26)  # time_since_incoming, phase: the loop's own, not recorded


def check_state_index(index: Sequence[int]) -> np.ndarray:
    idx = np.asarray(index, np.int64)
    bad = [STATE_NAMES[i] for i in idx if i in NOT_IN_DATA]
    if bad:
        raise ValueError(f"state entries {bad} are not in a data set (the loop's own): a policy learned from "
                         "outcome tables cannot read them")
    if ((idx < 0) | (idx >= STATE_SIZE)).any() or len(set(idx.tolist())) != len(idx):
        raise ValueError(f"state_index {idx.tolist()}: distinct entries of 0..{STATE_SIZE - 1}")
    return idx


def frame_inputs(table, rows: np.ndarray, since: np.ndarray) -> np.ndarray:
    """The target predictor's inputs (len(rows), 16) at sample rows: loader.FEATURES as the
    frame has them and the time since the perceived swing start (samples.FEATURE_NAMES)."""
    rows = np.asarray(rows, np.int64)
    return np.concatenate([table[f"sample_{c}"][rows] for c in loader._SAMPLE_COLUMNS] + [since[rows][:, None]], axis=1)


def decision_states(table, model: TargetModel, rows: np.ndarray, since: np.ndarray) -> np.ndarray:
    """The decision state (len(rows), 27) at sample rows of `table` (module doc); `since` is
    samples.swing_since(table)."""
    rows = np.asarray(rows, np.int64)
    out = np.full((len(rows), STATE_SIZE), np.nan)
    s = since[rows]
    seen = np.isfinite(s)
    out[:, 0] = np.where(seen, s, 0.0)
    out[:, 1] = seen
    X = frame_inputs(table, rows, since)
    if model.feature_set != FEATURES_STROKE_SWING:
        X = X[:, :-1]
    mean, var = model.predict(X)
    valid = np.isfinite(mean).all(1) & np.isfinite(var).all(1)
    out[:, 2] = valid
    out[:, 3:5] = np.where(valid[:, None], mean, 0.0)
    out[:, 5:7] = np.where(valid[:, None], var, 0.0)
    out[:, 7] = 1.0
    out[:, 8:11] = table["sample_center"][rows]
    out[:, 11:14] = table["sample_normal"][rows]
    out[:, 14:17] = table["sample_velocity"][rows]
    out[:, 17] = table["sample_confidence"][rows]
    ball = np.isfinite(table["sample_ball_pos"][rows]).all(1)
    out[:, 18] = ball
    out[:, 19:22] = np.where(ball[:, None], table["sample_ball_pos"][rows], 0.0)
    out[:, 22:25] = np.where(ball[:, None], table["sample_ball_vel"][rows], 0.0)
    return out


@dataclass
class SetEpisodes:
    """A set's incoming balls as MDP episodes, with what scoring them needs."""

    episodes: List[Episode]  # states (T, n) at the decision steps, outcomes (T, 3, R)
    decision_states: List[np.ndarray]  # (T, 27) each
    tau_s: List[np.ndarray]  # (T,) move start relative to the opponent's contact [s]
    rally: np.ndarray  # (E,) rally key (seed x 10^6 + rally id): the bootstrap's and CV's groups
    true_region: np.ndarray  # (E,) region of the true hitting point (0 forehand, 1 middle, 2 backhand)

    def __len__(self) -> int:
        return len(self.episodes)

    def predicted_region(self) -> List[np.ndarray]:
        """Per episode (T,): the region of the target prediction's mean X at each step (the
        middle where there is no prediction)."""
        return [np.where(d[:, 2] > 0, region_of(d[:, 3]), 1) for d in self.decision_states]


def set_episodes(table, stroke_outcomes: Sequence[oc.StrokeOutcomes], model: TargetModel,
                 state_index: Sequence[int] = STATE_INDEX) -> SetEpisodes:
    """Episodes of a set's strokes (table order, as outcomes.load_set returns them)."""
    idx = check_state_index(state_index)
    n = len(table["stroke_contact_utime"])
    if len(stroke_outcomes) != n:
        raise ValueError(f"{len(stroke_outcomes)} outcome tables for {n} strokes")
    since = smp.swing_since(table)
    episodes, states, taus, rally, region = [], [], [], [], []
    for i, so in enumerate(stroke_outcomes):
        if (so.stroke_seed, so.stroke_id) != (int(table["stroke_seed"][i]), int(table["stroke_stroke_id"][i])):
            raise ValueError(f"stroke {i}: the outcome table is of stroke {so.stroke_seed}_{so.stroke_id}")
        lo, m = int(table["stroke_series_start"][i]), int(table["stroke_series_len"][i])
        ut = table["sample_utime"][lo:lo + m]
        j = np.searchsorted(ut, so.frame_utime)
        if (j >= m).any() or (ut[np.minimum(j, m - 1)] != so.frame_utime).any():
            raise ValueError(f"stroke {so.stroke_seed}_{so.stroke_id}: the outcome table's frames are not the data "
                             "set's (outcomes of another data set?)")
        d = decision_states(table, model, lo + j, since)
        states.append(d)
        episodes.append(Episode(d[:, idx], so.outcomes))
        taus.append(np.asarray(so.tau_s, float))
        rally.append(int(table["stroke_seed"][i]) * 1_000_000 + int(table["stroke_rally_id"][i]))
        region.append(int(region_of(table["stroke_true_hit"][i][1])))
    return SetEpisodes(episodes, states, taus, np.asarray(rally, np.int64), np.asarray(region, np.int64))
