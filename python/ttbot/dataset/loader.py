"""Features and targets of the anticipation paper (Wang et al., IROS 2011, Sec. IV-A) from a set.

At a time t before the opponent's hit, the predictor sees the stroke so far; its input is the
latest observation at or before ``contact_utime - t``:

    x = (racket position c (3), racket velocity v (3), racket orientation n (3, the face's
         unit normal), ball position p (3), ball velocity u (3))            -> 15 values

and its target is the true hitting point on the robot's virtual hitting plane, in the plane's
coordinates ``(X, Z) = (world y, world z)`` of ``true_hit``. The paper regresses X and Z with
one Gaussian process each.

A stroke with no racket sample at or before that time (t earlier than its series) gets a row of
NaN; the ball columns are NaN when no ball state preceded the racket sample.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from ttbot.dataset import manifest as mf
from ttbot.dataset import table as tbl

FEATURES = tuple(f"{group}_{axis}" for group in ("racket_pos", "racket_vel", "racket_normal", "ball_pos", "ball_vel")
                 for axis in "xyz")
TARGETS = ("X", "Z")  # world y and z of the true hitting point
_SAMPLE_COLUMNS = ("center", "velocity", "normal", "ball_pos", "ball_vel")  # in FEATURES order


def load_set(directory: Union[str, Path], name: str, verify: bool = True) -> tbl.Table:
    """The table of set `name` in a built directory; checks its checksum against the manifest."""
    directory = Path(directory)
    m = mf.read(directory)
    entry = m["sets"].get(name)
    if entry is None:
        raise KeyError(f"{directory}: no complete set {name!r} (has: {', '.join(m['sets']) or 'none'})")
    f = directory / entry["file"]
    if verify:
        digest = mf.sha256_file(f) if f.is_file() else None
        if digest != m["files"].get(entry["file"]):
            raise mf.ManifestError(f"{f}: {'missing' if digest is None else 'changed'} "
                                   f"(sha256 does not match the manifest)")
    return tbl.load(f)


@dataclass(frozen=True)
class Stroke:
    """One stroke's series (m samples) and target, as views into its table."""

    utime: np.ndarray  # (m,) [us]
    center: np.ndarray  # (m, 3) [m]
    velocity: np.ndarray  # (m, 3) [m/s]
    normal: np.ndarray  # (m, 3)
    ball_pos: np.ndarray  # (m, 3) [m]
    ball_vel: np.ndarray  # (m, 3) [m/s]
    contact_utime: int  # [us]
    true_hit: np.ndarray  # (3,) [m]
    player: str
    late_change: bool


def stroke(table: tbl.Table, i: int) -> Stroke:
    rows = tbl.series(table, i)
    return Stroke(utime=table["sample_utime"][rows], center=table["sample_center"][rows],
                  velocity=table["sample_velocity"][rows], normal=table["sample_normal"][rows],
                  ball_pos=table["sample_ball_pos"][rows], ball_vel=table["sample_ball_vel"][rows],
                  contact_utime=int(table["stroke_contact_utime"][i]), true_hit=table["stroke_true_hit"][i],
                  player=str(table["stroke_player"][i]), late_change=bool(table["stroke_late_change"][i]))


def _cut_utime(contact_utime, t_before_hit) -> np.ndarray:
    return np.asarray(contact_utime, dtype=np.int64) - np.round(np.asarray(t_before_hit) * 1e6).astype(np.int64)


def features_at(s: Stroke, t_before_hit: float) -> np.ndarray:
    """x (15,) from the last sample at or before ``contact - t_before_hit`` [s]; NaN if none."""
    j = int(np.searchsorted(s.utime, _cut_utime(s.contact_utime, t_before_hit), side="right")) - 1
    if j < 0:
        return np.full(len(FEATURES), np.nan)
    return np.concatenate([s.center[j], s.velocity[j], s.normal[j], s.ball_pos[j], s.ball_vel[j]])


def target(s: Stroke) -> np.ndarray:
    """(X, Z) = world (y, z) of the true hitting point [m]."""
    return np.asarray(s.true_hit[1:3], dtype=float)


def design_matrix(table: tbl.Table, t_before_hit: Union[float, Sequence[float]],
                  strokes: Optional[Sequence[int]] = None) -> Tuple[np.ndarray, np.ndarray]:
    """X (n, 15) and Y (n, 2) for the stroke rows `strokes` (default all, in order).

    `t_before_hit` [s] is one time for all or one per selected stroke. Row i of X equals
    ``features_at(stroke(table, strokes[i]), t)``.
    """
    idx = np.arange(tbl.n_rows(table, "stroke")) if strokes is None else np.asarray(strokes, dtype=np.int64)
    n = len(idx)
    start = table["stroke_series_start"][idx]
    length = table["stroke_series_len"][idx]
    cut = np.broadcast_to(_cut_utime(table["stroke_contact_utime"][idx], t_before_hit), (n,))
    # Rows of every selected series, each tagged with its stroke; a series is sorted by time, so
    # the samples at or before the cut are its first `count` rows and the last of them is wanted.
    owner = np.repeat(np.arange(n), length)
    rows = (np.repeat(start - np.concatenate([[0], np.cumsum(length)[:-1]]), length) + np.arange(owner.size)) \
        if n else np.empty(0, dtype=np.int64)
    count = np.bincount(owner, weights=table["sample_utime"][rows] <= cut[owner], minlength=n).astype(np.int64)
    last = start + count - 1
    X = np.full((n, len(FEATURES)), np.nan)
    ok = count > 0
    X[ok] = np.concatenate([table[f"sample_{c}"][last[ok]] for c in _SAMPLE_COLUMNS], axis=1)
    Y = table["stroke_true_hit"][idx][:, 1:3].astype(float)
    return X, Y


def rally_first_strokes(table: tbl.Table) -> np.ndarray:
    """Stroke rows of each rally's first stroke (what the robot anticipates), in rally order."""
    first = table["rally_first_stroke"]
    return first[first >= 0]
