"""``ttbot striking both``: both papers in one player. Rallies against a player with the
anticipation paper's learned reaction policy (its GP and LSPI policy) and the striking-point
paper's learned database, against each alone and against neither (the fixed middle pose and the
virtual plane), on the same seeds: return rates with Wilson intervals, and each row's difference
from neither with Newcombe's interval.

The database is frozen (``strike.striking_model``): one learned by ``ttbot striking learn`` (the
launcher's spread region covers the forehand to the backhand, as rallies do).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Optional, Tuple

import numpy as np

ROWS = ("neither", "policy", "striking", "both")


@dataclass
class BothSettings:
    policy: Path
    gp: Path
    striking: Path
    player: str = "A"
    duration_s: float = 300.0
    seeds: Tuple[int, ...] = (1, 2, 3)
    vision: str = "images"


def row_overrides(s: BothSettings, row: str, seed: int) -> dict:
    from ttbot import overrides as ov
    from ttbot.anticipation import in_play

    play = in_play.PlaySettings(player=s.player, duration_s=s.duration_s, seeds=(seed,), vision=s.vision)
    learned_policy = row in ("policy", "both")
    o = in_play.overrides(play, seed, s.policy if learned_policy else None, s.gp if learned_policy else None)
    if row in ("striking", "both"):
        o = ov.merge(o, {"strike": {"selector": "learned", "striking_model": str(s.striking)}})
    return o


def _job(job) -> dict:
    from ttbot import _core, paths
    from ttbot import overrides as ov
    from ttbot.anticipation import in_play

    s, row, seed, out = job
    log = Path(out) / f"{row}_{seed}.lcmlog"
    t0 = time.monotonic()
    _core.run_system(str(paths.default_config()), ov.dump(row_overrides(s, row, seed)), str(log))
    ok = in_play.results_of_log(log)
    return {"row": row, "seed": seed, "returned": int(np.sum(ok)), "balls": len(ok), "wall_s": time.monotonic() - t0}


def compare(s: BothSettings, out: Path, workers: Optional[int] = None, scheduler: Optional[str] = None) -> dict:
    from ttbot.anticipation.in_play import newcombe, wilson
    from ttbot.executor import make_executor

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [(s, row, seed, str(out)) for seed in s.seeds for row in ROWS]
    with make_executor(workers, scheduler) as ex:
        parts = ex.map(_job, jobs, desc="rallies")
    rows = {}
    for row in ROWS:
        k = sum(p["returned"] for p in parts if p["row"] == row)
        n = sum(p["balls"] for p in parts if p["row"] == row)
        rows[row] = {"returned": k, "balls": n, "rate": k / n if n else None, "ci95": wilson(k, n),
                     "wall_s": sum(p["wall_s"] for p in parts if p["row"] == row)}
    base = rows["neither"]
    for row in ROWS[1:]:
        r = rows[row]
        r["vs_neither_points"] = 100 * (r["rate"] - base["rate"])
        r["vs_neither_ci95_points"] = [100 * v for v in newcombe(r["returned"], r["balls"], base["returned"], base["balls"])]
    settings = {k: (str(v) if isinstance(v, Path) else v) for k, v in asdict(s).items()}
    return {"settings": settings, "rows": rows, "per_seed": parts}
