"""``ttbot anticipation play``: the learned reaction policy in play, not only in the tables.

ttbot-rt runs rallies against a player profile with the GP target predictor and the learned
policy (strike.policy learned), perception on rendered images by default; the same seeds then run
with the fixed middle pose (strike.policy fixed, pose middle, the project's default reaction).
Each incoming ball's verdict comes from the run's TT_STROKE_RESULT (the stroke judge); the rate
is the robot's return rate per incoming ball, with a 95 % Wilson interval, and the difference
with Newcombe's interval for two independent proportions (the two runs share their seeds, but
their rallies part at the first different stroke, so the balls are not paired).

The runs are on the fast clock, deterministic given their seeds, so the result is too: a killed
play started again plays every run again and ends with the same result. The wall time of each
run is not a result: it goes to the timings (``NAME.timings.json`` beside ``--json``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import List

import numpy as np



@dataclass
class PlaySettings:
    player: str = "A"
    duration_s: float = 300.0
    seeds: tuple = (1,)
    vision: str = "images"  # rendered images for the ball and the racket, or "projected" (fast vision modes)


def returned(result) -> bool:
    """stroke_result_t: hit, over the net and on the opponent's half (the judge's `returned`)."""
    return bool(result.hit and result.over_net and result.on_opponent_half)


def wilson(k: int, n: int) -> list:
    """95 % Wilson score interval of k successes in n (cross_validation.wilson95); [0, 1] for n = 0."""
    from ttbot.anticipation.cross_validation import wilson95  # here: importing this module stays light (learners)

    return [0.0, 1.0] if n == 0 else wilson95(k, n)


def rally_overrides(player: str, vision: str) -> dict:
    """Rallies against `player`, perception on rendered images or the fast vision modes."""
    from ttbot import overrides as ov

    return ov.merge({"world": {"opponent": {"enabled": True, "player": player}}}, ov.fast_vision(vision, vision))


def learned_overrides(policy: Path, gp: Path) -> dict:
    """The learned reaction policy of `policy` with the GP target predictor of `gp`."""
    return {"strike": {"policy": "learned", "policy_model": str(policy)}, "perception": {"target_model": str(gp)}}


def stroke_results(log: Path) -> list:
    """Every TT_STROKE_RESULT of a log (stroke_result_t), in order: one per judged incoming ball."""
    from ttbot import msgs
    from ttbot.logs import iter_events

    return [msgs.stroke_result_t.decode(e.data) for _, e in iter_events(log) if e.channel == "TT_STROKE_RESULT"]


def results_of_log(log: Path) -> List[bool]:
    """Returned or not, per judged incoming ball of a log (TT_STROKE_RESULT)."""
    return [returned(r) for r in stroke_results(log)]


def overrides(s: PlaySettings, seed: int, policy: Path = None, gp: Path = None) -> dict:
    """A learned run (policy and gp given) or the fixed middle pose's (neither)."""
    from ttbot import overrides as ov

    o = ov.merge(ov.merge({"executive": {"clock": "fast", "duration_s": s.duration_s, "seed": seed}},
                          rally_overrides(s.player, s.vision)), ov.in_process_wire())
    if policy is not None:
        return ov.merge(o, learned_overrides(policy, gp))
    return ov.merge(o, {"strike": {"policy": "fixed", "pose": "middle"}})


def rate_row(k: int, n: int) -> dict:
    """k returned of n balls: the rate and its Wilson interval (None and [0, 1] for n = 0)."""
    return {"returned": int(k), "balls": int(n), "rate": k / n if n else None, "ci95": wilson(k, n)}


def difference_points(a: dict, b: dict) -> tuple:
    """(points, [lo, hi]): rate_row a minus rate_row b in points, with Newcombe's 95 % interval."""
    return (100 * (a["rate"] - b["rate"]),
            [100 * v for v in newcombe(a["returned"], a["balls"], b["returned"], b["balls"])])


def newcombe(k1: int, n1: int, k2: int, n2: int) -> list:
    """95 % interval of p1 - p2 (Newcombe 1998, method 10: from the two Wilson intervals)."""
    p1, p2 = k1 / n1, k2 / n2
    l1, u1 = wilson(k1, n1)
    l2, u2 = wilson(k2, n2)
    d = p1 - p2
    return [float(d - np.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)), float(d + np.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2))]


def play(s: PlaySettings, policy: Path, gp: Path, out: Path):
    """(result, timings): the rows and their difference, and each kind's wall time [s]."""
    from ttbot import _core, paths
    from ttbot import overrides as ov

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = str(paths.default_config())
    runs = {"learned": [], "fixed_middle": []}
    wall = {"learned": 0.0, "fixed_middle": 0.0}
    for seed in s.seeds:
        for name, o in (("learned", overrides(s, seed, policy, gp)), ("fixed_middle", overrides(s, seed))):
            log = out / f"{name}_{seed}.lcmlog"
            t0 = time.monotonic()
            _core.run_system(cfg, ov.dump(o), str(log))
            wall[name] += time.monotonic() - t0
            runs[name] += results_of_log(log)
    rows = {name: rate_row(int(np.sum(ok)), len(ok)) for name, ok in runs.items()}
    points, ci = difference_points(rows["learned"], rows["fixed_middle"])
    diff = {"points": points, "ci95_points": ci}
    result = {"settings": {"player": s.player, "duration_s": s.duration_s, "seeds": list(s.seeds), "vision": s.vision},
              "rows": rows, "difference": diff}
    return result, {"wall_s": wall}
