"""``ttbot dataset stats``: how the targets of each set are spread.

Per set, over the true hitting points (X = world y, Z = world z on the robot's hitting plane):
a histogram by the robot's regions (``strike.regions``: forehand y < -0.25 m, middle,
backhand y > 0.25 m) with the mean and spread of X and Z in each, the same per player, and the
fraction of strokes whose target changed during the forward swing (late change). Rally sets
are described by their rallies' first strokes (what the robot has to anticipate) and all their
strokes; the knowledge base by all its strokes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Dict, Union

import numpy as np

from ttbot.dataset import loader, sets
from ttbot.dataset import manifest as mf
from ttbot.dataset import table as tbl
from ttbot.regions import REGIONS, region_of  # noqa: F401 (re-exported for callers of stats)

def _moments(v: np.ndarray) -> dict:
    return {"mean": float(v.mean()), "std": float(v.std()), "min": float(v.min()), "max": float(v.max())} \
        if len(v) else {"mean": None, "std": None, "min": None, "max": None}


def describe(table: tbl.Table, rows: np.ndarray) -> dict:
    """Counts and target moments per region, late-change fraction, for the stroke rows `rows`."""
    hit = table["stroke_true_hit"][rows]
    late = table["stroke_late_change"][rows]
    region = region_of(hit[:, 1])
    n = len(rows)
    out = {"strokes": n, "late_change_fraction": float(late.mean()) if n else None, "regions": {}}
    for r, name in enumerate(REGIONS):
        m = region == r
        out["regions"][name] = {"count": int(m.sum()), "fraction": float(m.mean()) if n else None,
                                "X": _moments(hit[m, 1]), "Z": _moments(hit[m, 2]),
                                "late_change_fraction": float(late[m].mean()) if m.any() else None}
    return out


def set_stats(table: tbl.Table, unit: str) -> dict:
    all_rows = np.arange(tbl.n_rows(table, "stroke"))
    rows = all_rows if unit == sets.STROKES else loader.rally_first_strokes(table)
    players = table["stroke_player"]
    out = {"unit": unit, "rallies": tbl.n_rows(table, "rally"), "targets": describe(table, rows),
           "per_player": {str(p): describe(table, rows[players[rows] == p]) for p in sorted(set(players[rows].tolist()))}}
    if unit == sets.RALLIES:
        out["all_strokes"] = describe(table, all_rows)
    return out


def stats(directory: Union[str, Path]) -> Dict[str, dict]:
    """Per complete set of the directory, in build order (checksums verified first)."""
    m = mf.verify(directory)
    order = [s.name for s in sets.default_sets()]
    names = sorted(m["sets"], key=lambda n: (order.index(n) if n in order else len(order), n))
    return {name: set_stats(loader.load_set(directory, name, verify=False), m["sets"][name]["unit"])
            for name in names}


def _fmt(v, spec=".3f") -> str:
    return "-" if v is None else format(v, spec)


def format_stats(st: Dict[str, dict]) -> str:
    lines = []
    for name, s in st.items():
        t = s["targets"]
        what = "strokes" if s["unit"] == sets.STROKES else "first strokes of the rallies"
        lines.append(f"{name}: {t['strokes']} {what}, {s['rallies']} rallies, "
                     f"late change {_fmt(t['late_change_fraction'])}")
        lines.append(f"  {'':<12} {'region':<9} {'count':>6} {'frac':>6} {'X mean':>7} {'X std':>6} "
                     f"{'Z mean':>7} {'Z std':>6}")
        groups = [("all", t)] + (list(s["per_player"].items()) if len(s["per_player"]) > 1 else [])
        for who, d in groups:
            for region, r in d["regions"].items():
                lines.append(f"  {who:<12} {region:<9} {r['count']:>6} {_fmt(r['fraction'], '.2f'):>6} "
                             f"{_fmt(r['X']['mean']):>7} {_fmt(r['X']['std']):>6} "
                             f"{_fmt(r['Z']['mean']):>7} {_fmt(r['Z']['std']):>6}")
    return "\n".join(lines)


def to_json(st: Dict[str, dict]) -> str:
    return json.dumps(st, indent=2, sort_keys=True)
