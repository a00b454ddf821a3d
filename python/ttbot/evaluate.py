"""``ttbot eval``: the launcher against the arm, on the fast clock.

Each evaluation runs ttbot-rt's loop in-process (``_core.run_system``, the same code as the
binary) with the launcher aimed at one region of the robot's virtual hitting plane, and counts
the judged strokes from the run's summary (``strokes``: one judgement per serve, published on
TT_STROKE_RESULT during the run).

Regions are launcher presets: the azimuth of the serve decides where on the hitting plane
(y, at x = -1.6 m) the ball arrives. They are calibrated against the robot's regions
(``strike.regions``: forehand y < -0.25 m, backhand y > 0.25 m; see README, "Evaluations").
A run of N serves is split into chunks of 25 serves, each with its own seed derived from the given
seed (so the result does not depend on how many workers run them), run in parallel.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from typing import Dict, List, Optional, Sequence

from ttbot import overrides as ov
from ttbot import paths
from ttbot.executor import make_executor

# Launcher azimuth (mean, half-width) [deg] per region; > 0 serves towards +y (backhand).
REGION_AZIMUTH: Dict[str, tuple] = {
    "forehand": (-7.5, 1.5),
    "middle": (0.0, 2.0),
    "backhand": (7.5, 1.5),
    "spread": (0.0, 12.0),
}
REGIONS = tuple(REGION_AZIMUTH)
POSES = ("forehand", "middle", "backhand", "oracle")
SERVE_INTERVAL_S = 2.5
FIRST_SERVE_S = 0.5


@dataclass
class EvalResult:
    region: str
    pose: str
    react_at: float
    seed: int
    serves: int
    hit: int
    over_net: int
    returned: int
    refused: int
    success_rate: float
    hit_rate: float
    mean_reward: float
    landing_error_mean_m: float
    max_torque_ratio: float


def launcher_overrides(region: str, pose: str, serves: int, seed: int, react_at: Optional[float] = None) -> dict:
    """Config overrides of one launcher run: `serves` serves of a region preset against a pose,
    on the fast clock; perception as configured (rendered images by default)."""
    if region not in REGION_AZIMUTH:
        raise ValueError(f"unknown region {region!r}; one of {', '.join(REGIONS)}")
    if pose not in POSES:
        raise ValueError(f"unknown pose {pose!r}; one of {', '.join(POSES)}")
    if serves < 1:
        raise ValueError("serves must be >= 1")
    az, spread = REGION_AZIMUTH[region]
    # The last serve gets (almost) a whole interval to be judged before the run ends.
    duration = FIRST_SERVE_S + serves * SERVE_INTERVAL_S - 0.05
    strike = {"policy": "oracle"} if pose == "oracle" else {"policy": "fixed", "pose": pose}
    if react_at is not None:
        strike["react_after_s"] = react_at
    return ov.merge({"executive": {"clock": "fast", "duration_s": duration, "seed": seed},
                     "world": {"launcher": {"azimuth_mean_deg": az, "azimuth_spread_deg": spread,
                                            "serve_interval": SERVE_INTERVAL_S, "serve_interval_spread": 0.0,
                                            "first_serve_time": FIRST_SERVE_S}},
                     "strike": strike}, ov.in_process_wire())


def overrides(region: str, pose: str, serves: int, seed: int, react_at: Optional[float]) -> dict:
    """Config overrides of one evaluation run: sweeps see through the fast vision modes."""
    return ov.merge(launcher_overrides(region, pose, serves, seed, react_at), ov.fast_vision())


def _run_chunk(job: dict) -> dict:
    from ttbot import _core

    text = ov.dump(ov.merge(overrides(job["region"], job["pose"], job["serves"], job["seed"], job["react_at"]),
                            job.get("extra") or {}))
    summary = json.loads(_core.run_system(job["config"], text, ""))
    s = summary["strokes"]
    return {"judged": s["judged"], "hit": s["hit"], "over_net": s["over_net"], "returned": s["returned"],
            "refused": s["refused"], "reward_sum": s["mean_reward"] * max(s["judged"], 1),
            "landing_error_sum": s["landing_error_mean_m"] * s["returned"],
            "max_torque_ratio": summary["world"]["max_torque_ratio"]}


SERVES_PER_CHUNK = 25  # one simulator seed per block of serves: results do not depend on the worker count


def _chunks(serves: int) -> List[int]:
    full, rest = divmod(serves, SERVES_PER_CHUNK)
    return [SERVES_PER_CHUNK] * full + ([rest] if rest else [])


def _jobs(region: str, pose: str, serves: int, seed: int, react_at: Optional[float], config: str,
          extra: Optional[dict] = None) -> List[dict]:
    return [{"region": region, "pose": pose, "serves": n, "seed": seed * 1000 + k, "react_at": react_at,
             "config": config, "extra": extra or {}} for k, n in enumerate(_chunks(serves))]


def _combine(region: str, pose: str, react_at: Optional[float], seed: int, parts: Sequence[dict]) -> EvalResult:
    judged = sum(p["judged"] for p in parts)
    returned = sum(p["returned"] for p in parts)
    n = max(judged, 1)
    return EvalResult(
        region=region, pose=pose, react_at=float("nan") if react_at is None else react_at, seed=seed,
        serves=judged, hit=sum(p["hit"] for p in parts), over_net=sum(p["over_net"] for p in parts),
        returned=returned, refused=sum(p["refused"] for p in parts), success_rate=returned / n,
        hit_rate=sum(p["hit"] for p in parts) / n, mean_reward=sum(p["reward_sum"] for p in parts) / n,
        landing_error_mean_m=sum(p["landing_error_sum"] for p in parts) / max(returned, 1),
        max_torque_ratio=max(p["max_torque_ratio"] for p in parts))


def _config_path() -> str:
    found = paths.find_default_config()
    return str(found) if found else ""


def evaluate_many(cases: Sequence[tuple], serves: int, seed: int = 1, workers: Optional[int] = None,
                  scheduler: Optional[str] = None) -> List[EvalResult]:
    """Runs (region, pose, react_at[, extra overrides]) cases, each with `serves` serves; results in
    case order."""
    import os

    workers = workers or os.cpu_count() or 1
    config = _config_path()
    cases = [tuple(c) + (None,) * (4 - len(c)) for c in cases]
    per_case = [_jobs(r, p, serves, seed, t, config, x) for r, p, t, x in cases]
    flat = [j for jobs in per_case for j in jobs]
    with make_executor(workers, scheduler) as ex:
        outs = ex.map(_run_chunk, flat, desc="launcher runs")
    results, i = [], 0
    for (region, pose, react_at, _), jobs in zip(cases, per_case):
        results.append(_combine(region, pose, react_at, seed, outs[i:i + len(jobs)]))
        i += len(jobs)
    return results


def evaluate(region: str, pose: str, serves: int, seed: int = 1, react_at: Optional[float] = None,
             workers: Optional[int] = None, scheduler: Optional[str] = None) -> EvalResult:
    return evaluate_many([(region, pose, react_at)], serves, seed, workers, scheduler)[0]


def format_result(r: EvalResult) -> str:
    return (f"region {r.region}, pose {r.pose}: {r.returned}/{r.serves} returned "
            f"(success {100 * r.success_rate:.1f} %), hit {100 * r.hit_rate:.1f} %, "
            f"over the net {r.over_net}, refused {r.refused}, mean reward {r.mean_reward:.3f}, "
            f"landing error {100 * r.landing_error_mean_m:.1f} cm, max torque/limit {r.max_torque_ratio:.3f}")


def matrix(serves: int, seed: int = 1, react_at: Optional[float] = None, workers: Optional[int] = None,
           scheduler: Optional[str] = None) -> Dict[str, Dict[str, EvalResult]]:
    """The pose x region success matrix (the anticipation paper's Fig. 6)."""
    cases = [(r, p, react_at) for p in POSES for r in REGIONS]
    results = evaluate_many(cases, serves, seed, workers, scheduler)
    out: Dict[str, Dict[str, EvalResult]] = {p: {} for p in POSES}
    for (region, pose, _), res in zip(cases, results):
        out[pose][region] = res
    return out


def format_matrix(m: Dict[str, Dict[str, EvalResult]]) -> str:
    lines = ["success rate [%], preparation pose (rows) x launcher region (columns)",
             f"{'pose':<10}" + "".join(f"{r:>10}" for r in REGIONS)]
    for pose, row in m.items():
        lines.append(f"{pose:<10}" + "".join(f"{100 * row[r].success_rate:>10.1f}" for r in REGIONS))
    return "\n".join(lines)


def reaction_curve(times: Sequence[float], serves: int, region: str = "spread", seed: int = 1,
                   workers: Optional[int] = None, scheduler: Optional[str] = None) -> List[EvalResult]:
    """Success against the time (after the serve) at which the move to the correct pose starts."""
    return evaluate_many([(region, "oracle", t) for t in times], serves, seed, workers, scheduler)


def format_curve(results: Sequence[EvalResult]) -> str:
    lines = ["reaction time [s]   success [%]   hit [%]   mean reward"]
    for r in results:
        lines.append(f"{r.react_at:>17.3f}   {100 * r.success_rate:>11.1f}   {100 * r.hit_rate:>7.1f}"
                     f"   {r.mean_reward:>11.3f}")
    return "\n".join(lines)


def to_json(obj) -> str:
    def conv(o):
        if isinstance(o, EvalResult):
            return asdict(o)
        if isinstance(o, dict):
            return {k: conv(v) for k, v in o.items()}
        if isinstance(o, (list, tuple)):
            return [conv(v) for v in o]
        return o
    return json.dumps(conv(obj), indent=2)
