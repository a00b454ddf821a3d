"""``ttbot eval faults``: faults of the world's cameras and what they cost the robot (issue 13, part 3).

The faults are the simulated hardware's (the config section ``faults``, documented in
``cpp/sim/imaging/camera_faults.h``); the robot's code never reads them. :data:`FAULTS` names the
issue's cases; ``ttbot run --fault NAME`` injects one (or several), and every sweep takes their
overrides. For the clean world and each fault, on the same seeds (so the differences are paired):

- **launcher**: the return rate of forehand serves against the forehand pose (``evaluate``'s
  launcher sweep with the fault's overrides), with its 95 % Wilson interval;
- **rally**: the robot's returns / the opponent's strokes in rallies against player A at the fixed
  middle pose (``rallies``' survey run);
- **racket** (clean and the opponent-camera fault, when that is evaluated): the racket normal's median error against the
  truth in rallies against player A, the racket seen through rendered images and the CRF trackers
  (``perception_eval``'s racket figures).

The ball is seen in the fast vision mode (``perception.ball_source: projected``) as every sweep is,
unless ``ball_source`` says ``images``. Goals (issue 13): two of four ball cameras dead ≥ 85 % of
forehand launcher balls returned; one of three opponent cameras dead: the racket normal's median
error ≤ 5°; 5 % false blobs within 3 points of the clean figure (both the launcher and the rally rate).
"""

from __future__ import annotations

import json
from typing import Dict, List, Optional, Sequence, Tuple

from ttbot import evaluate, paths, perception_eval, rallies
from ttbot import overrides as ov
from ttbot.executor import make_executor

#: name -> (what it is, its config overrides). Which cameras: ball cameras 0 and 1 stand at the
#: robot's end (sim/world/camera_rig.h), so "two dead" leaves only the far pair to see the hitting
#: region; opponent camera 0 is the middle one behind the robot, so the two left are the side ones.
FAULTS: Dict[str, Tuple[str, dict]] = {
    "one_ball_camera_dead": ("ball camera 0 dead from the start",
                             {"faults": {"dead_ball_cameras": [0], "dead_from_s": 0.0}}),
    "two_ball_cameras_dead": ("ball cameras 0 and 1 (the robot's end) dead from the start",
                              {"faults": {"dead_ball_cameras": [0, 1], "dead_from_s": 0.0}}),
    "opponent_camera_dead": ("opponent camera 0 (the middle one) dead from the start",
                             {"faults": {"dead_opponent_cameras": [0], "dead_from_s": 0.0}}),
    "false_blobs": ("a false ball-like blob in 5 % of each ball camera's frames",
                    {"faults": {"false_blob_probability": 0.05}}),
    "drop_bursts": ("each ball camera drops bursts of 10 frames (50 ms), one per 2 s on average",
                    {"faults": {"drop_burst_interval_s": 2.0, "drop_burst_frames": 10}}),
    "miscalibrated": ("ball camera 0's calibration 1 cm / 0.5 deg off (to the camera's right)",
                      {"faults": {"miscalibrated_ball_camera": 0, "miscalibration_offset_m": [0.01, 0.0, 0.0],
                                  "miscalibration_rotation_deg": [0.0, 0.5, 0.0]}}),
    "frozen": ("ball camera 0 repeats its last frame from 10 s on",
               {"faults": {"frozen_ball_cameras": [0], "frozen_from_s": 10.0}}),
}
CLEAN = "clean"
#: fault -> [(figure, op, goal)]; "points of clean": |figure − clean's| ≤ goal, in points.
GOALS: Dict[str, List[Tuple[str, str, float]]] = {
    "two_ball_cameras_dead": [("launcher_rate", ">=", 0.85)],
    "opponent_camera_dead": [("racket_normal_error_deg_median", "<=", 5.0)],
    "false_blobs": [("launcher_rate", "points of clean", 3.0), ("rally_rate", "points of clean", 3.0)],
}
RACKET_FAULTS = (CLEAN, "opponent_camera_dead")


def overrides(*names: str) -> dict:
    """The config overrides of the named faults, merged (lists of cameras are the last one's)."""
    out: dict = {}
    for name in names:
        if name not in FAULTS:
            raise ValueError(f"unknown fault {name!r}; one of {', '.join(FAULTS)}")
        out = ov.merge(out, FAULTS[name][1])
    return out


def _fault_overrides(name: str, ball_source: str) -> dict:
    base = {} if name == CLEAN else FAULTS[name][1]
    return ov.merge(base, {"perception": {"ball_source": ball_source}})


def _racket_overrides(seconds: float, seed: int, fault: dict) -> dict:
    # perception_eval's racket run (rallies against A, racket through images and the CRF trackers),
    # the ball through the fast vision mode: the racket figures do not depend on how the ball is seen.
    run = next(r for r in perception_eval._runs(1, 1, seconds, seed, 0) if r["name"] == "rally")
    return ov.merge(ov.merge(run["overrides"], ov.fast_vision("projected", "images")), fault)


def _job(job: dict) -> dict:
    """Worker: one run of any kind (module-level, so that a process pool or Dask can pickle it)."""
    if job["kind"] == "launcher":
        return evaluate._run_chunk(job)
    if job["kind"] == "rally":
        return rallies._record(job)
    return perception_eval._figures_of_run(job)


def _jobs(names: Sequence[str], serves: int, rally_seconds: float, racket_seconds: float, seed: int,
          ball_source: str, config: str) -> List[dict]:
    jobs = []
    for name in names:
        fault = _fault_overrides(name, ball_source)
        for j in evaluate._jobs("forehand", "forehand", serves, seed, None, config, fault):
            jobs.append({**j, "kind": "launcher", "fault": name})
        jobs.append({"kind": "rally", "fault": name, "player": "A", "duration": rally_seconds, "seed": seed,
                     "config": config, "extra": fault})
        if name in RACKET_FAULTS and RACKET_FAULTS[1] in names:
            jobs.append({"kind": "racket", "fault": name, "name": "rally", "config": config,
                         "overrides": _racket_overrides(racket_seconds, seed, {} if name == CLEAN else FAULTS[name][1])})
    return jobs


def _rate(k: int, n: int) -> dict:
    from ttbot.plots import wilson95

    lo, hi = wilson95(k, n)
    return {"k": int(k), "n": int(n), "rate": k / n if n else float("nan"), "lo": float(lo), "hi": float(hi)}


def _verdicts(res: Dict[str, dict]) -> List[dict]:
    out = []
    for name, goals in GOALS.items():
        if name not in res:
            continue
        for figure, op, goal in goals:
            v = res[name].get(figure, float("nan"))
            if op == "points of clean":
                clean = res.get(CLEAN, {}).get(figure, float("nan"))
                value = 100 * (v - clean)
                met = abs(value) <= goal
            else:
                value = v
                met = v >= goal if op == ">=" else v <= goal
            out.append({"fault": name, "figure": figure, "op": op, "goal": goal, "value": value,
                        "met": bool(met) if value == value else None})
    return out


def evaluate_faults(names: Optional[Sequence[str]] = None, serves: int = 100, rally_seconds: float = 60.0,
                    racket_seconds: float = 30.0, seed: int = 1, ball_source: str = "projected",
                    workers: Optional[int] = None, scheduler: Optional[str] = None) -> dict:
    """Every figure of the module's docstring for the clean world and each named fault (default all)."""
    names = [CLEAN] + [n for n in (names or FAULTS) if n != CLEAN]
    for n in names[1:]:
        if n not in FAULTS:
            raise ValueError(f"unknown fault {n!r}; one of {', '.join(FAULTS)}")
    found = paths.find_default_config()
    jobs = _jobs(names, serves, rally_seconds, racket_seconds, seed, ball_source, str(found) if found else "")
    with make_executor(workers, scheduler) as ex:
        outs = ex.map(_job, jobs, desc="fault runs")
    res: Dict[str, dict] = {}
    for name in names:
        mine = [(j, o) for j, o in zip(jobs, outs) if j["fault"] == name]
        launcher = evaluate._combine("forehand", "forehand", None, seed, [o for j, o in mine if j["kind"] == "launcher"])
        rally = next(o for j, o in mine if j["kind"] == "rally")
        r = {"description": "no fault" if name == CLEAN else FAULTS[name][0],
             "overrides": {} if name == CLEAN else FAULTS[name][1],
             "launcher": _rate(launcher.returned, launcher.serves),
             "rally": _rate(rally.get("robot_returns", 0), rally.get("opponent_strokes", 0))}
        r["launcher_rate"], r["rally_rate"] = r["launcher"]["rate"], r["rally"]["rate"]
        racket = next((o for j, o in mine if j["kind"] == "racket"), None)
        if racket:
            r["racket_normal_error_deg_median"] = racket["racket_normal_error_deg_median"]
            r["racket_center_error_cm_median"] = racket["racket_center_error_cm_median"]
            r["racket_estimates_per_frame"] = racket["racket_estimates_per_frame"]
        res[name] = r
    return {"serves": serves, "rally_seconds": rally_seconds, "racket_seconds": racket_seconds, "seed": seed,
            "ball_source": ball_source, "faults": res, "goals": _verdicts(res)}


def format_faults(r: dict) -> str:
    lines = [f"faults of the world: {r['serves']} forehand serves (forehand pose), {r['rally_seconds']:g} s of "
             f"rallies vs A (middle pose), ball cameras {r['ball_source']}, seed {r['seed']}",
             f"{'fault':<24}{'launcher returned [%] (95 % CI)':>34}{'rally returns [%] (95 % CI)':>34}"
             f"{'racket normal [deg]':>21}"]
    for name, f in r["faults"].items():
        la, ra = f["launcher"], f["rally"]
        racket = f.get("racket_normal_error_deg_median")
        lines.append(f"{name:<24}{la['k']:>5}/{la['n']:<4}{100 * la['rate']:6.1f} [{100 * la['lo']:5.1f}, {100 * la['hi']:5.1f}]"
                     f"{ra['k']:>7}/{ra['n']:<4}{100 * ra['rate']:6.1f} [{100 * ra['lo']:5.1f}, {100 * ra['hi']:5.1f}]"
                     + (f"{racket:>17.2f}" if racket is not None else ""))
    lines.append("goals:")
    for g in r["goals"]:
        verdict = "n/a" if g["met"] is None else ("met" if g["met"] else "NOT met")
        if g["op"] == "points of clean":
            lines.append(f"  {g['fault']}: {g['figure']} {g['value']:+.1f} points from clean (goal within {g['goal']:g}): {verdict}")
        else:
            scale = 100 if g["figure"].endswith("_rate") else 1
            lines.append(f"  {g['fault']}: {g['figure']} {scale * g['value']:.2f} (goal {g['op']} {scale * g['goal']:g}): {verdict}")
    return "\n".join(lines)


def to_json(r: dict) -> str:
    return json.dumps(r, indent=2)
