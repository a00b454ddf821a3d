"""The in-memory and on-disk form of a data set: flat NumPy arrays in three groups.

    stroke_<field>  (n_strokes, ...)  one row per usable opponent stroke (hit and has_true_hit)
    sample_<field>  (n_samples, ...)  the observed series of every stroke, concatenated;
                                      stroke i owns rows stroke_series_start[i] + [0, series_len[i])
    rally_<field>   (n_rallies, ...)  one row per rally; rally_first_stroke indexes the stroke
                                      rows (-1 when its first stroke is not in the set)

Strokes and rallies are keyed by (seed, id): ids count from 1 in every recording run. Rows
are in job order, then id order, so a table depends only on the recordings it came from.

Files are ``.npz`` archives written with fixed zip timestamps (``np.savez`` stamps the current
time), so the same table gives the same bytes; they load with plain ``np.load``.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path
from typing import Dict, Sequence, Union

import numpy as np

Table = Dict[str, np.ndarray]
PathLike = Union[str, Path]

PLAYER_DTYPE = "<U16"

# field -> (dtype, per-row shape); the one list of the format.
STROKE_FIELDS = {
    "seed": ("i8", ()), "stroke_id": ("i4", ()), "rally_id": ("i4", ()), "flight_id": ("i4", ()),
    "player_index": ("i1", ()), "player": (PLAYER_DTYPE, ()),
    "start_utime": ("i8", ()), "forward_utime": ("i8", ()), "contact_utime": ("i8", ()),
    "late_change": ("?", ()), "change_utime": ("i8", ()),
    "first_target": ("f8", (2,)), "target": ("f8", (2,)), "target_region": ("i1", ()),
    "true_hit": ("f8", (3,)), "true_hit_vel": ("f8", (3,)), "true_hit_utime": ("i8", ()),
    "ball_pos": ("f8", (3,)), "ball_vel": ("f8", (3,)),
    # the ball's whole truth just after the contact (opponent_stroke_t): what the anticipation
    # outcomes fly again; ball_pos/ball_vel are this state at ball_utime
    "ball_utime": ("i8", ()), "ball_spin": ("f8", (3,)), "ball_coefficients": ("f8", (13,)),
    "series_start": ("i8", ()), "series_len": ("i8", ()),
}
SAMPLE_FIELDS = {
    "utime": ("i8", ()), "center": ("f8", (3,)), "normal": ("f8", (3,)), "velocity": ("f8", (3,)),
    "confidence": ("f8", ()),
    "ball_utime": ("i8", ()),  # of the ball state used; -1 when none precedes the sample
    "ball_pos": ("f8", (3,)), "ball_vel": ("f8", (3,)),  # NaN when none precedes the sample
}
RALLY_FIELDS = {
    "seed": ("i8", ()), "rally_id": ("i4", ()), "player_index": ("i1", ()), "player": (PLAYER_DTYPE, ()),
    "start_utime": ("i8", ()), "end_utime": ("i8", ()), "opponent_strokes": ("i4", ()),
    "robot_returns": ("i4", ()), "ended_by": ("i1", ()), "first_stroke_id": ("i4", ()),
    "first_stroke": ("i8", ()),
}
GROUPS = {"stroke": STROKE_FIELDS, "sample": SAMPLE_FIELDS, "rally": RALLY_FIELDS}


def columns(group: str, rows: Dict[str, list]) -> Table:
    """Lists of per-row values -> typed arrays ``<group>_<field>`` (empty lists keep the shape)."""
    out = {}
    for name, (dtype, shape) in GROUPS[group].items():
        values = rows[name]
        arr = np.asarray(values, dtype=dtype) if len(values) else np.empty((0,) + shape, dtype=dtype)
        out[f"{group}_{name}"] = arr.reshape((len(values),) + shape)
    return out


def empty() -> Table:
    out: Table = {}
    for group, fields in GROUPS.items():
        out.update(columns(group, {name: [] for name in fields}))
    return out


def n_rows(table: Table, group: str) -> int:
    return len(table[f"{group}_{next(iter(GROUPS[group]))}"])


def series(table: Table, i: int) -> slice:
    """The sample rows of stroke `i`."""
    start = int(table["stroke_series_start"][i])
    return slice(start, start + int(table["stroke_series_len"][i]))


def _link_first_strokes(table: Table) -> None:
    keys = {(int(s), int(k)): i for i, (s, k) in
            enumerate(zip(table["stroke_seed"], table["stroke_stroke_id"]))}
    table["rally_first_stroke"] = np.asarray(
        [keys.get((int(s), int(k)), -1) for s, k in zip(table["rally_seed"], table["rally_first_stroke_id"])],
        dtype=np.int64)


def select(table: Table, strokes: Sequence[int], rallies: Sequence[int]) -> Table:
    """The given stroke rows (with their series) and rally rows, in the given order."""
    strokes = np.asarray(strokes, dtype=np.int64)
    rallies = np.asarray(rallies, dtype=np.int64)
    out = {k: v[strokes] for k, v in table.items() if k.startswith("stroke_")}
    out.update({k: v[rallies] for k, v in table.items() if k.startswith("rally_")})
    rows = [np.arange(s, s + n) for s, n in zip(table["stroke_series_start"][strokes], out["stroke_series_len"])]
    rows = np.concatenate(rows).astype(np.int64) if rows else np.empty(0, dtype=np.int64)
    out.update({k: v[rows] for k, v in table.items() if k.startswith("sample_")})
    out["stroke_series_start"] = np.concatenate([[0], np.cumsum(out["stroke_series_len"])[:-1]]).astype(np.int64) \
        if len(strokes) else np.empty(0, dtype=np.int64)
    _link_first_strokes(out)
    return out


def concat(tables: Sequence[Table]) -> Table:
    """Row-wise concatenation, in the given order (series offsets and first-stroke links redone)."""
    if not tables:
        return empty()
    out = {k: np.concatenate([t[k] for t in tables]) for k in tables[0]}
    out["stroke_series_start"] = np.concatenate([[0], np.cumsum(out["stroke_series_len"])[:-1]]).astype(np.int64) \
        if len(out["stroke_series_len"]) else np.empty(0, dtype=np.int64)
    _link_first_strokes(out)
    return out


# --- files ----------------------------------------------------------------------------------

_EPOCH = (1980, 1, 1, 0, 0, 0)  # the zip format's earliest date: a constant, not "now"


def to_bytes(table: Table) -> bytes:
    """The ``.npz`` bytes of `table`: members sorted by name, fixed timestamps, no pickles."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name in sorted(table):
            arr = np.ascontiguousarray(table[name])
            if arr.dtype == object:
                raise TypeError(f"{name}: object arrays are not part of the format")
            member = io.BytesIO()
            np.lib.format.write_array(member, arr, allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            z.writestr(info, member.getvalue())
    return buf.getvalue()


def write_atomic(path: PathLike, data: bytes) -> None:
    """Writes `data` to a temporary file beside `path`, then renames it over `path`: a reader
    (or a crash) sees the old file or the new one, never half of one."""
    from ttbot import atomic_io

    atomic_io.write_bytes(path, data)


def write_json(path: PathLike, obj) -> None:
    """`obj` as indented JSON, written atomically (write_atomic)."""
    import json

    write_atomic(path, (json.dumps(obj, indent=2) + "\n").encode())


def timings_path(results_json: PathLike) -> Path:
    """Where the wall-clock figures of a results file go: NAME.timings.json beside NAME.json, so
    that the results themselves are byte-identical from run to run."""
    results_json = Path(results_json)
    return results_json.with_name(results_json.name.removesuffix(".json") + ".timings.json")


def save(table: Table, path: PathLike) -> None:
    write_atomic(path, to_bytes(table))


def load(path: PathLike) -> Table:
    with np.load(path, allow_pickle=False) as z:
        table = {k: z[k] for k in z.files}
    missing = [f"{g}_{f}" for g, fields in GROUPS.items() for f in fields if f"{g}_{f}" not in table]
    if missing:
        raise ValueError(f"{path}: not a ttbot data set file of this version (missing {', '.join(missing[:5])}; "
                         f"a set built before these fields existed must be built again)")
    return table
