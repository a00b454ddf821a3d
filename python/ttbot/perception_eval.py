"""``ttbot eval perception``: the perception issue's figures, measured against the simulator's truth.

Five independent runs of the C++ core in-process (``ttbot._core.run_system``, fast clock), through
the sweep executor (local processes, or a Dask cluster), each reading its figures from its own log
in a temporary directory:

- **ball** (launcher serves over the whole table): every TT_BALL_POSITION against TT_BALL_TRUTH at
  the same frame time. A point within ``FALSE_POINT_M`` of the true ball is a true point (its error
  goes into ``ball_rms_mm`` inside the play volume ``PLAY_X``/``PLAY_Z_MIN``, and into
  ``ball_rms_mm_everywhere``); any other point — far from the ball, or while no ball is in play — is
  a false point (``false_point_rate`` = false points / frame sets). ``ball_detection_rate`` = frame
  sets with a true point / frame sets in which the live ball, inside the play volume, projects into
  at least two cameras that delivered a frame (``*_everywhere``: also outside it). The same with one ball camera dead from the start: ``ball_rms_mm_one_camera_dead``.
- **filter**: TT_BALL_STATE velocity against the truth, in the play volume, over states at least 50 ms after the start
  of their flight segment (serve, racket contact or table bounce: a bounce changes the velocity
  abruptly, the filter needs its new points as after a serve): ``velocity_rms_mps_after_50ms``; the
  same without restarting at bounces is reported as ``velocity_rms_mps_after_50ms_through_bounces``.
- **hitting point**: for every state of a ball coming to the robot, the nominal-model prediction
  (``ttbot._core.FlightPredictor``, the planner's, with the state's estimated spin) of where it crosses the virtual hitting plane,
  against the true crossing (the truth samples interpolated at x = x_h): the mean error over states
  binned by time to the hit (``hit_point_curve``); ``hit_point_error_cm_at_150ms`` is the bin
  centred on 150 ms.
- **racket** (rallies against player A): TT_OPPONENT_RACKET against TT_OPPONENT_RACKET_TRUTH at the
  same frame: median centre distance and median angle between the normals; the same over the frames
  in which some opponent camera sees the blade within ``EDGE_ON_DEG`` of edge-on (``*_edge_on``).
- **closed loop**: the launcher return rate (forehand serves, forehand pose) with perception and with
  the truth-plus-noise feed, on the same serves.
- **latency**: ``ttbot-bench`` stages ``ball_frameset`` and ``racket_frameset`` (p99), when present.

Beside the figures, the curves of ``--plot`` (binned, so the JSON stays small; they change no
figure): ``ball_error_hist_mm`` (and ``_one_camera_dead``) and ``ball_error_by_x`` over the true
points in the play volume, ``velocity_error_curve`` (RMS against the time into the flight segment,
split at bounces), and ``racket_center_error_hist_cm`` / ``racket_normal_error_hist_deg``. A
histogram is ``{edges, counts, over}``; ``over`` counts the values beyond the last edge.
"""

from __future__ import annotations

import json
import logging
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from . import evaluate, logs, paths
from . import overrides as ov
from .executor import make_executor

logger = logging.getLogger(__name__)

FALSE_POINT_M = 0.02
#: The play volume over which the ball's 3-D accuracy counts: from behind the robot's hitting plane to
#: beyond the opponent's end line, above the table (returned balls falling behind the opponent,
#: seen by the two far cameras only, are not the ball the system has to get right).
PLAY_X = (-1.9, 1.9)
PLAY_Z_MIN = 0.76
SEGMENT_SETTLE_S = 0.05
CURVE_BIN_S = 0.025
CURVE_MAX_S = 0.5
CONTACT_RACKETS = (2, 3)  # ball_truth_t.last_contact: robot racket, opponent racket
CONTACT_TABLE = 1
EDGE_ON_DEG = 10.0  # a camera sees the blade "edge-on" when its ray lies within this of the blade plane
BALL_HIST_MM = np.round(np.arange(0.0, 1e3 * FALSE_POINT_M + 1e-9, 0.1), 6)  # up to the true-point bound
BALL_X_BIN_M = 0.2
VELOCITY_BIN_S = 0.01
RACKET_CENTER_HIST_CM = np.round(np.arange(0.0, 2.0 + 1e-9, 0.01), 6)  # fine against the ~0.1 cm median
RACKET_NORMAL_HIST_DEG = np.round(np.arange(0.0, 20.0 + 1e-9, 0.1), 6)


def _hist(values: np.ndarray, edges: np.ndarray) -> dict:
    counts, _ = np.histogram(values, edges)
    return {"edges": edges.tolist(), "counts": counts.tolist(), "over": int((values > edges[-1]).sum())}


def _binned_rms(key: np.ndarray, values: np.ndarray, origin: float, width: float, key_name: str,
                rms_name: str) -> List[dict]:
    """RMS of `values` in bins [origin + k width, origin + (k + 1) width) of `key`: one row per
    non-empty bin, {key_name: the bin's centre, rms_name: the RMS, n: the count}."""
    b = np.floor((key - origin) / width).astype(int)
    return [{key_name: float(origin + (k + 0.5) * width), rms_name: float(np.sqrt(np.mean(values[b == k] ** 2))),
             "n": int((b == k).sum())} for k in np.unique(b)]


def _run(config: str, overrides: dict, log: Optional[Path]) -> dict:
    from ttbot import _core

    overrides = ov.merge(overrides, ov.in_process_wire())
    return json.loads(_core.run_system(config, ov.dump(overrides), str(log) if log else ""))


def _config_dict(config: str, overrides: dict) -> dict:
    from ttbot import _core

    return _core.load_config(config, ov.dump(overrides))


# --- ball -----------------------------------------------------------------------------------

def _visible_views(truth: dict, config: dict, frames: Dict[int, int]) -> np.ndarray:
    """Per truth sample: the number of ball cameras that delivered a frame and see the ball."""
    from ttbot import _core

    cams = config["world"]["cameras"]["ball_cameras"]
    n = len(truth["utime"])
    views = np.zeros(n, dtype=int)
    for c, cam in enumerate(cams):
        px, ok = _core.project_points(cam, np.ascontiguousarray(truth["pos"], dtype=float))
        inside = ok & (px[:, 0] >= 2) & (px[:, 1] >= 2) & (px[:, 0] <= cam["width"] - 3) & (px[:, 1] <= cam["height"] - 3)
        delivered = np.array([frames.get((c, int(u)), 0) for u in truth["utime"]], dtype=bool)
        views += inside & delivered
    return views


def ball_figures(log: Path, config: dict) -> dict:
    truth = logs.read_channel(log, "TT_BALL_TRUTH")
    pts = logs.read_channel(log, "TT_BALL_POSITION")
    det = logs.read_channel(log, "TT_BALL_DETECTIONS")
    by_time = {int(u): i for i, u in enumerate(truth["utime"])}
    frames = {(int(c), int(u)): 1 for c, u in zip(det["camera_id"], det["utime"])}
    idx = np.array([by_time[int(u)] for u in pts["utime"]], dtype=int)
    live = truth["in_play"][idx].astype(bool)
    err = np.linalg.norm(pts["pos"] - truth["pos"][idx], axis=1)
    true_pt = live & (err <= FALSE_POINT_M)
    p = truth["pos"][idx]
    in_volume = (p[:, 0] >= PLAY_X[0]) & (p[:, 0] <= PLAY_X[1]) & (p[:, 2] >= PLAY_Z_MIN)
    views = _visible_views(truth, config, frames)
    tp = truth["pos"]
    truth_in_volume = (tp[:, 0] >= PLAY_X[0]) & (tp[:, 0] <= PLAY_X[1]) & (tp[:, 2] >= PLAY_Z_MIN)
    eligible = truth["in_play"].astype(bool) & (views >= 2) & truth_in_volume
    eligible_all = truth["in_play"].astype(bool) & (views >= 2)
    found = np.zeros(len(truth["utime"]), dtype=bool)
    found[idx[true_pt]] = True
    return {
        "frame_sets": int(len(truth["utime"])),
        "points": int(len(idx)),
        "ball_rms_mm": float(1e3 * np.sqrt(np.mean(err[true_pt & in_volume] ** 2))) if (true_pt & in_volume).any() else float("nan"),
        "ball_rms_mm_everywhere": float(1e3 * np.sqrt(np.mean(err[true_pt] ** 2))) if true_pt.any() else float("nan"),
        "ball_detection_rate": float(found[eligible].mean()) if eligible.any() else float("nan"),
        "ball_detection_rate_everywhere": float(found[eligible_all].mean()) if eligible_all.any() else float("nan"),
        "false_point_rate": float((~true_pt).sum() / len(truth["utime"])),
        "false_points": int((~true_pt).sum()),
        "ball_error_hist_mm": _hist(1e3 * err[true_pt & in_volume], BALL_HIST_MM),
        "ball_error_by_x": _binned_rms(p[true_pt & in_volume, 0], 1e3 * err[true_pt & in_volume], PLAY_X[0],
                                       BALL_X_BIN_M, "x_m", "rms_mm"),
    }


def _segment_starts(truth: dict, split_at_bounce: bool) -> np.ndarray:
    """Per truth sample: the time its flight segment started (serve, racket contact, [bounce])."""
    t = truth["utime"] * 1e-6
    fid, contact = truth["flight_id"], truth["last_contact"]
    kinds = CONTACT_RACKETS + ((CONTACT_TABLE,) if split_at_bounce else ())
    start = np.empty(len(t))
    s = t[0]
    for i in range(len(t)):
        if i > 0:
            new_flight = fid[i] != fid[i - 1]
            # a new contact: last_contact changes, or the same kind again with a velocity kink
            changed = contact[i] != contact[i - 1] and contact[i] in kinds
            bounced_again = (split_at_bounce and contact[i] == CONTACT_TABLE and truth["vel"][i - 1, 2] < 0
                             < truth["vel"][i, 2])
            if new_flight or changed or bounced_again:
                s = t[i]
        start[i] = s
    return start


def filter_figures(log: Path) -> dict:
    truth = logs.read_channel(log, "TT_BALL_TRUTH")
    st = logs.read_channel(log, "TT_BALL_STATE")
    by_time = {int(u): i for i, u in enumerate(truth["utime"])}
    idx = np.array([by_time[int(u)] for u in st["utime"]], dtype=int)
    p = truth["pos"][idx]
    live = truth["in_play"][idx].astype(bool) & (p[:, 0] >= PLAY_X[0]) & (p[:, 0] <= PLAY_X[1]) & (p[:, 2] >= PLAY_Z_MIN)
    t = st["utime"] * 1e-6
    out = {}
    for key, split in (("velocity_rms_mps_after_50ms", True), ("velocity_rms_mps_after_50ms_through_bounces", False)):
        age = t - _segment_starts(truth, split)[idx]
        sel = live & (age >= SEGMENT_SETTLE_S)
        dv = np.linalg.norm(st["vel"][sel] - truth["vel"][idx[sel]], axis=1)
        out[key] = float(np.sqrt(np.mean(dv ** 2))) if sel.any() else float("nan")
        if split:
            all_dv = np.linalg.norm(st["vel"][live] - truth["vel"][idx[live]], axis=1)
            out["velocity_error_curve"] = _binned_rms(age[live], all_dv, 0.0, VELOCITY_BIN_S, "age_s", "rms_mps")
    sel = live
    out["position_rms_mm_filtered"] = float(1e3 * np.sqrt(np.mean(
        np.sum((st["pos"][sel] - truth["pos"][idx[sel]]) ** 2, axis=1)))) if sel.any() else float("nan")
    return out


def _true_crossings(truth: dict, plane_x: float) -> Dict[int, tuple]:
    """Per true flight: (t, pos) where the ball's centre crosses x = plane_x moving to the robot."""
    out = {}
    t, p, v, fid = truth["utime"] * 1e-6, truth["pos"], truth["vel"], truth["flight_id"]
    for i in range(1, len(t)):
        if fid[i] != fid[i - 1] or fid[i] in out or not truth["in_play"][i]:
            continue
        if p[i - 1, 0] > plane_x >= p[i, 0] and v[i, 0] < 0:
            a = (p[i - 1, 0] - plane_x) / (p[i - 1, 0] - p[i, 0])
            out[int(fid[i])] = (t[i - 1] + a * (t[i] - t[i - 1]), p[i - 1] + a * (p[i] - p[i - 1]))
    return out


def hit_point_curve(log: Path, config: dict) -> dict:
    from ttbot import _core

    truth = logs.read_channel(log, "TT_BALL_TRUTH")
    st = logs.read_channel(log, "TT_BALL_STATE")
    pred_cfg = config["strike"]["prediction"]
    predictor = _core.FlightPredictor(pred_cfg)
    crossings = _true_crossings(truth, pred_cfg["hitting_plane_x"])
    by_time = {int(u): i for i, u in enumerate(truth["utime"])}
    edges = np.arange(0.0, CURVE_MAX_S + 1e-9, CURVE_BIN_S)
    sums, counts = np.zeros(len(edges)), np.zeros(len(edges), dtype=int)
    for k in range(len(st["utime"])):
        i = by_time[int(st["utime"][k])]
        f = int(truth["flight_id"][i])
        if f not in crossings or not truth["in_play"][i] or st["vel"][k, 0] >= 0:
            continue
        t_hit, p_hit = crossings[f]
        tt = t_hit - st["utime"][k] * 1e-6
        if not (0 <= tt <= CURVE_MAX_S + CURVE_BIN_S / 2):
            continue
        spin = st["spin"][k] if "spin" in st else np.zeros(3)  # zeros when the filter does not estimate it
        r = predictor.predict(st["utime"][k] * 1e-6, st["pos"][k], st["vel"][k], spin)
        c = r["plane_crossing"]
        if c is None:
            continue
        b = int(round(tt / CURVE_BIN_S))
        sums[b] += float(np.linalg.norm(np.asarray(c["pos"]) - p_hit))
        counts[b] += 1
    curve = [{"time_to_hit_s": float(edges[b]), "error_cm": float(100 * sums[b] / counts[b]), "n": int(counts[b])}
             for b in range(len(edges)) if counts[b]]
    at = next((c["error_cm"] for c in curve if abs(c["time_to_hit_s"] - 0.15) < 1e-9), float("nan"))
    return {"hit_point_error_cm_at_150ms": at, "hit_point_curve": curve}


# --- racket ---------------------------------------------------------------------------------

def racket_figures(log: Path) -> dict:
    est = logs.read_channel(log, "TT_OPPONENT_RACKET")
    truth = logs.read_channel(log, "TT_OPPONENT_RACKET_TRUTH")
    by_time = {int(u): i for i, u in enumerate(truth["utime"])}
    keep = np.array([int(u) in by_time for u in est["utime"]])
    idx = np.array([by_time[int(u)] for u in est["utime"][keep]], dtype=int)
    dc = np.linalg.norm(est["center"][keep] - truth["center"][idx], axis=1)
    cosang = np.clip(np.sum(est["normal"][keep] * truth["normal"][idx], axis=1), -1, 1)
    ang = np.degrees(np.arccos(cosang))
    source = int(np.bincount(est["source"]).argmax()) if len(est["source"]) else -1
    # Frames in which some opponent camera sees the blade within EDGE_ON_DEG of edge-on.
    from ttbot import _core

    cams = np.array([c["position"] for c in _core.load_config("", "{}")["world"]["cameras"]["opponent_cameras"]])
    c, n = truth["center"][idx], truth["normal"][idx]
    rays = cams[None, :, :] - c[:, None, :]
    view = np.degrees(np.arcsin(np.abs(np.sum(rays * n[:, None, :], axis=2)) / np.linalg.norm(rays, axis=2)))
    edge = view.min(axis=1) < EDGE_ON_DEG
    out_edge = {"racket_edge_on_frames": int(edge.sum()),
                "racket_center_error_cm_median_edge_on": float(100 * np.median(dc[edge])) if edge.any() else float("nan"),
                "racket_normal_error_deg_median_edge_on": float(np.median(ang[edge])) if edge.any() else float("nan")}
    return {**out_edge, "racket_frames": int(keep.sum()), "racket_estimates_per_frame": float(keep.sum() / max(len(truth["utime"]), 1)),
            "racket_center_error_cm_median": float(100 * np.median(dc)) if len(dc) else float("nan"),
            "racket_normal_error_deg_median": float(np.median(ang)) if len(ang) else float("nan"),
            "racket_center_error_cm_p90": float(100 * np.percentile(dc, 90)) if len(dc) else float("nan"),
            "racket_center_error_hist_cm": _hist(100 * dc, RACKET_CENTER_HIST_CM),
            "racket_normal_error_hist_deg": _hist(ang, RACKET_NORMAL_HIST_DEG),
            "racket_source": {0: "truth", 1: "truth_plus_noise", 2: "vision"}.get(source, "none")}


# --- latency --------------------------------------------------------------------------------

def latency_figures(seconds: float = 2.0) -> dict:
    found = paths.find_ttbot_bench()
    bench = str(found) if found else shutil.which("ttbot-bench")
    out = {"ball_frameset_latency_p99_ms": float("nan"), "racket_frameset_latency_p99_ms": float("nan")}
    if not bench:
        return out
    names = subprocess.run([bench, "--list"], capture_output=True, text=True).stdout.split()
    stages = [n for n in ("ball_frameset", "racket_frameset") if n in names]
    if not stages:
        return out
    with tempfile.TemporaryDirectory() as d:
        j = Path(d) / "bench.json"
        subprocess.run([bench, "--only", ",".join(stages), "--seconds", str(seconds), "--json", str(j)],
                       check=True, capture_output=True, text=True)
        data = json.loads(j.read_text())
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    for r in data["benchmarks"]:
        if r.get("name") in stages:
            out[f"{r['name']}_latency_p99_ms"] = float(r["p99"]) * scale.get(r.get("unit", "us"), 1e-3)
    return out


# --- all ------------------------------------------------------------------------------------

def _runs(serves: int, loop_serves: int, rally_seconds: float, seed: int, dead_camera: int) -> List[dict]:
    """The evaluation's simulator runs, independent of each other: {name, overrides}."""
    ball = evaluate.launcher_overrides("spread", "oracle", serves, seed)
    loop = evaluate.launcher_overrides("forehand", "forehand", loop_serves, seed)
    return [
        {"name": "ball", "overrides": ball},
        {"name": "dead_camera", "overrides": ov.merge(ball, {"faults": {"dead_ball_cameras": [dead_camera],
                                                                         "dead_from_s": 0.0}})},
        {"name": "rally", "overrides": {"executive": {"clock": "fast", "duration_s": rally_seconds, "seed": seed},
                                        "world": {"opponent": {"enabled": True, "player": "A"}},
                                        "strike": {"policy": "fixed", "pose": "middle"}}},
        {"name": "loop_perception", "overrides": loop},
        {"name": "loop_truth_plus_noise", "overrides": ov.merge(loop, {"perception": {"ball_source": "truth_plus_noise"}})},
    ]


def _figures_of_run(job: dict) -> dict:
    """Worker: one run, its log in a temporary directory, and the figures read from it (a worker
    of a Dask cluster need not share a file system with the caller)."""
    config, name, overrides = job["config"], job["name"], job["overrides"]
    if name.startswith("loop_"):  # the return rate is in the summary: no log to write
        summary = _run(config, overrides, None)
        return {"return_rate": summary["strokes"]["returned"] / max(summary["strokes"]["judged"], 1)}
    with tempfile.TemporaryDirectory() as d:
        log = Path(d) / f"{name}.lcmlog"
        _run(config, overrides, log)
        cfg = _config_dict(config, overrides)
        if name == "ball":
            return {**ball_figures(log, cfg), **filter_figures(log), **hit_point_curve(log, cfg),
                    "ball_source": cfg["perception"]["ball_source"]}
        if name == "dead_camera":
            b = ball_figures(log, cfg)
            return {"ball_rms_mm_one_camera_dead": b["ball_rms_mm"],
                    "ball_detection_rate_one_camera_dead": b["ball_detection_rate"],
                    "ball_error_hist_mm_one_camera_dead": b["ball_error_hist_mm"]}
        return racket_figures(log)


def evaluate_perception(serves: int = 40, loop_serves: int = 100, rally_seconds: float = 30.0, seed: int = 1,
                        dead_camera: int = 0, bench: bool = True, workers: Optional[int] = None,
                        scheduler: Optional[str] = None) -> dict:
    """Every figure of the module's docstring; the runs go through the sweep executor."""
    found = paths.find_default_config()
    config = str(found) if found else ""
    runs = _runs(serves, loop_serves, rally_seconds, seed, dead_camera)
    with make_executor(workers, scheduler) as ex:
        figs = dict(zip((r["name"] for r in runs),
                        ex.map(_figures_of_run, [{**r, "config": config} for r in runs], desc="perception runs")))
    res: dict = {"serves": serves, "seed": seed, **figs["ball"], **figs["dead_camera"], "dead_camera": dead_camera,
                 **figs["rally"]}
    with_perception, truth = figs["loop_perception"]["return_rate"], figs["loop_truth_plus_noise"]["return_rate"]
    res["return_rate_perception"] = with_perception
    res["return_rate_truth_plus_noise"] = truth
    res["return_rate_difference_points"] = 100 * (with_perception - truth)
    if bench:
        logger.info("latency stages (ttbot-bench)")
        res.update(latency_figures())
    return res


GOALS = [
    ("ball_rms_mm", "<=", 3.0), ("ball_rms_mm_one_camera_dead", "<=", 6.0), ("ball_detection_rate", ">=", 0.99),
    ("false_point_rate", "<=", 0.005), ("velocity_rms_mps_after_50ms", "<=", 0.1),
    ("hit_point_error_cm_at_150ms", "<=", 2.0), ("racket_center_error_cm_median", "<=", 1.0),
    ("racket_normal_error_deg_median", "<=", 5.0), ("ball_frameset_latency_p99_ms", "<=", 1.0),
    ("racket_frameset_latency_p99_ms", "<=", 8.0),
]


def format_figures(r: dict) -> str:
    lines = [f"perception ({r['ball_source']} ball cameras, racket: {r.get('racket_source')}), {r['serves']} serves, seed {r['seed']}"]
    for key, op, goal in GOALS:
        v = r.get(key, float("nan"))
        ok = (v <= goal) if op == "<=" else (v >= goal)
        verdict = "n/a" if v != v else ("met" if ok else "NOT met")
        lines.append(f"  {key:<34} {v:10.4f}   goal {op} {goal:<6} {verdict}")
    lines.append(f"  {'velocity_rms (through bounces)':<34} {r['velocity_rms_mps_after_50ms_through_bounces']:10.4f}")
    lines.append(f"  racket with a camera edge-on ({r['racket_edge_on_frames']} frames): centre median "
                 f"{r['racket_center_error_cm_median_edge_on']:.2f} cm, normal median {r['racket_normal_error_deg_median_edge_on']:.2f} deg")
    lines.append(f"  return rate with perception {100 * r['return_rate_perception']:.1f} %, truth+noise "
                 f"{100 * r['return_rate_truth_plus_noise']:.1f} % ({r['return_rate_difference_points']:+.1f} points; "
                 f"goal within 3)")
    lines.append("  predicted hitting point error vs time to the hit:")
    for c in r["hit_point_curve"]:
        lines.append(f"    {1e3 * c['time_to_hit_s']:5.0f} ms  {c['error_cm']:6.2f} cm  (n {c['n']})")
    return "\n".join(lines)
