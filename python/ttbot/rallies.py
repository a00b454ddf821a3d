"""Rallies against the simulated opponent: figures from a log, and a survey of every player.

- :func:`rally_figures` reads TT_RALLY and TT_OPPONENT_STROKE of one log: the rally length
  distribution (opponent strokes per rally), how rallies ended, the robot's returns, the
  late-change fraction, and the per-region histogram of targets and of true hitting points.
- :func:`survey` records a short rally run per player (in-process, fast clock, in parallel) and
  gives each player's figures: ``ttbot rallies`` prints them (part of ``make demo``).

Regions are the robot's (``strike.regions``): forehand y < -0.25 m, backhand y > 0.25 m.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import Dict, Optional, Sequence

import numpy as np

from ttbot import logs, paths
from ttbot import overrides as ov
from ttbot.executor import make_executor
from ttbot.regions import REGIONS, region_of

ENDS = ("robot_miss", "opponent_miss", "opponent_out", "timeout")


def rally_figures(log_path) -> dict:
    rallies = logs.read_channel(log_path, "TT_RALLY")
    strokes = logs.read_channel(log_path, "TT_OPPONENT_STROKE")
    n = len(rallies.get("utime", []))
    if n == 0 and len(strokes.get("utime", [])) == 0:
        return {}
    lengths = rallies["opponent_strokes"] if n else np.zeros(0, int)
    hits = strokes["hit"] & strokes["has_true_hit"] if len(strokes.get("utime", [])) else np.zeros(0, bool)
    targets = np.bincount(strokes["target_region"], minlength=3) if len(hits) else np.zeros(3, int)
    true_regions = np.bincount(region_of(strokes["true_hit"][hits, 1]), minlength=3) if hits.any() else np.zeros(3, int)
    err = (np.hypot(strokes["true_hit"][hits, 1] - strokes["target"][hits, 0],
                    strokes["true_hit"][hits, 2] - strokes["target"][hits, 1]) if hits.any() else np.zeros(0))
    return {
        "rallies": int(n),
        "length_histogram": {int(k): int(v) for k, v in zip(*np.unique(lengths, return_counts=True))},
        "mean_length": float(lengths.mean()) if n else 0.0,
        "ended_by": {ENDS[k]: int((rallies["ended_by"] == k).sum()) for k in range(4)} if n else {},
        "robot_returns": int(rallies["robot_returns"].sum()) if n else 0,
        "opponent_strokes": int(strokes["hit"].sum()) if len(hits) else 0,  # that met the ball
        "opponent_swings": int(len(hits)),
        "late_change_fraction": float(strokes["late_change"][strokes["hit"]].mean()) if len(hits) and strokes["hit"].any() else 0.0,
        "target_regions": {REGIONS[k]: int(targets[k]) for k in range(3)},
        "true_hit_regions": {REGIONS[k]: int(true_regions[k]) for k in range(3)},
        "aim_error_m_mean": float(err.mean()) if len(err) else 0.0,
    }


def format_rally_figures(f: dict, title: str = "rallies") -> str:
    if not f:
        return f"{title}: none"
    hist = ", ".join(f"{k}: {v}" for k, v in sorted(f["length_histogram"].items()))
    ends = ", ".join(f"{k} {v}" for k, v in f["ended_by"].items())
    regions = ", ".join(f"{k} {v}" for k, v in f["true_hit_regions"].items())
    targets = ", ".join(f"{k} {v}" for k, v in f["target_regions"].items())
    return "\n".join([
        f"{title}: {f['rallies']}, mean length {f['mean_length']:.2f} opponent strokes, robot returns {f['robot_returns']}",
        f"  length distribution (opponent strokes: rallies) {hist}",
        f"  ended by            {ends}",
        f"  opponent strokes {f['opponent_strokes']}, late changes {100 * f['late_change_fraction']:.1f} %, "
        f"aim error {100 * f['aim_error_m_mean']:.1f} cm",
        f"  target regions      {targets}",
        f"  true hitting points {regions}",
    ])


def overrides(player: str, duration: float, seed: int, pose: str = "middle", extra: Optional[dict] = None) -> dict:
    """Config overrides of one survey run; a survey is a sweep: the fast vision modes. `extra`: more
    overrides on top (a fault of the world, say)."""
    return ov.merge(ov.merge(ov.merge({"executive": {"clock": "fast", "duration_s": duration, "seed": seed},
                                       "world": {"opponent": {"enabled": True, "player": player}},
                                       "strike": {"policy": "fixed", "pose": pose}}, ov.fast_vision()),
                             ov.in_process_wire()), extra or {})


def _record(job: dict) -> dict:
    from ttbot import _core

    with tempfile.TemporaryDirectory() as d:
        log = Path(d) / "survey.lcmlog"
        _core.run_system(job["config"], ov.dump(overrides(job["player"], job["duration"], job["seed"],
                                                          extra=job.get("extra"))), str(log))
        return rally_figures(log)


def survey(players: Sequence[str] = ("A", "B", "C", "D", "E"), duration: float = 60.0, seed: int = 1,
           workers: Optional[int] = None, scheduler: Optional[str] = None) -> Dict[str, dict]:
    found = paths.find_default_config()
    config = str(found) if found else ""
    jobs = [{"player": p, "duration": duration, "seed": seed, "config": config} for p in players]
    with make_executor(workers, scheduler) as ex:
        figs = ex.map(_record, jobs, desc="players")
    return dict(zip(players, figs))


def format_survey(s: Dict[str, dict]) -> str:
    lines = ["true hitting points per robot region, per player (fixed middle pose)",
             f"{'player':<8}{'strokes':>9}{'forehand':>10}{'middle':>8}{'backhand':>10}"
             f"{'late [%]':>10}{'rallies':>9}{'mean len':>10}"]
    for p, f in s.items():
        r = f.get("true_hit_regions", {})
        lines.append(f"{p:<8}{f.get('opponent_strokes', 0):>9}{r.get('forehand', 0):>10}{r.get('middle', 0):>8}"
                     f"{r.get('backhand', 0):>10}{100 * f.get('late_change_fraction', 0):>10.1f}"
                     f"{f.get('rallies', 0):>9}{f.get('mean_length', 0):>10.2f}")
    return "\n".join(lines)


def to_json(obj) -> str:
    return json.dumps(obj, indent=2)
