"""Figures of a simulated session, computed from its LCM log alone (what `make demo` prints).

- Serves: how many, where each first bounced, how high it crossed the net, and its speed and
  height when it reached the robot's end of the table; from ``TT_BALL_TRUTH`` (200 Hz).
- Arm: the worst posture error |q - q_des| and the largest torque as a fraction of the motor
  limit, over every ``TT_ROBOT_STATE`` message (500 Hz).

The figures are read off the recorded samples, so positions carry the 5 ms sampling of the
truth channel (a few cm at serve speeds); they describe the session, they are no reference.
"""

from __future__ import annotations

from typing import Dict, List

import numpy as np

from ttbot import logs

CONTACT_TABLE = 1


def _crossing(x: np.ndarray, level: float) -> int:
    """Index of the first sample at or past `level` moving towards -x, or -1."""
    idx = np.nonzero((x[:-1] > level) & (x[1:] <= level))[0]
    return int(idx[0]) + 1 if idx.size else -1


def serve_figures(truth: Dict[str, np.ndarray], table: dict) -> List[dict]:
    """One dict per flight: first bounce (x, y), net clearance, speed/height at the table end."""
    out = []
    net_top = table["height"] + table["net_height"]
    end_x = -0.5 * table["length"]
    for fid in np.unique(truth["flight_id"]):
        if fid <= 0:
            continue
        sel = truth["flight_id"] == fid
        pos, vel, contact = truth["pos"][sel], truth["vel"][sel], truth["last_contact"][sel]
        f = {"flight_id": int(fid), "samples": int(sel.sum())}
        hit = np.nonzero(contact == CONTACT_TABLE)[0]
        if hit.size:
            k = int(hit[0])
            low = max(k - 1, 0) + int(np.argmin(pos[max(k - 1, 0):k + 1, 2]))
            f["bounce_xy"] = pos[low, :2].tolist()
        i = _crossing(pos[:, 0], 0.0)
        if i > 0:
            f["net_clearance"] = float(pos[i, 2] - net_top)
        j = _crossing(pos[:, 0], end_x)
        if j > 0:
            f["speed_at_end"] = float(np.linalg.norm(vel[j]))
            f["height_at_end"] = float(pos[j, 2])
        out.append(f)
    return out


def arm_figures(state: Dict[str, np.ndarray], torque_limit: np.ndarray) -> dict:
    if state["q"].shape[0] == 0:
        return {}
    return {
        "max_tracking_error_rad": float(np.abs(state["q"] - state["q_des"]).max()),
        "max_torque_ratio": float((np.abs(state["torque"]) / torque_limit).max()),
        "torque_limit_exceeded": int((np.abs(state["torque"]) > torque_limit + 1e-9).sum()),
    }


def stroke_figures(results: Dict[str, np.ndarray], plans: Dict[str, np.ndarray], target) -> dict:
    """The robot's strokes: one TT_STROKE_RESULT per incoming ball, plans from TT_STRIKE_PLAN."""
    n = len(results.get("utime", []))
    if n == 0:
        return {}
    returned = results["hit"] & results["over_net"] & results["on_opponent_half"]
    landing = results["landing"][returned]
    err = np.linalg.norm(landing - np.asarray(target, dtype=float), axis=1) if len(landing) else np.zeros(0)
    reasons: Dict[str, int] = {}
    for r in plans.get("reason", []):
        if r:
            reasons[str(r)] = reasons.get(str(r), 0) + 1
    return {
        "strokes": n, "hit": int(results["hit"].sum()), "returned": int(returned.sum()),
        "return_rate": float(returned.mean()), "mean_reward": float(results["reward"].mean()),
        "landing_error_m": [float(e) for e in err],
        "min_distance_m": [float(d) for d in results["min_distance"] if np.isfinite(d)],
        "plans": int(len(plans.get("utime", []))), "plan_issues": reasons,
    }


def session_figures(log_path, config: dict) -> dict:
    """All figures of a session log; `config` is the run's merged configuration dict."""
    truth = logs.read_channel(log_path, "TT_BALL_TRUTH")
    state = logs.read_channel(log_path, "TT_ROBOT_STATE")
    limit = np.asarray(config["world"]["wam"]["torque_limit"], dtype=float)
    strokes = stroke_figures(logs.read_channel(log_path, "TT_STROKE_RESULT"),
                             logs.read_channel(log_path, "TT_STRIKE_PLAN"), config["strike"]["hitting"]["target"])
    from ttbot import rallies

    # In rallies the flights start with a feed to the opponent, not a launcher serve.
    rally_mode = bool(config["world"].get("opponent", {}).get("enabled"))
    return {"serves": [] if rally_mode else serve_figures(truth, config["world"]["table"]),
            "arm": arm_figures(state, limit), "strokes": strokes,
            "rallies": rallies.rally_figures(log_path)}


def _stat(values: List[float], unit: str, scale: float = 1.0) -> str:
    if not values:
        return "n/a"
    v = np.asarray(values) * scale
    return f"{v.mean():.2f} ± {v.std():.2f} {unit} (min {v.min():.2f}, max {v.max():.2f})"


def format_figures(fig: dict) -> str:
    s = fig["serves"]
    lines = [f"serves: {len(s)}"] if s else []
    if s:
        bx = [f["bounce_xy"][0] for f in s if "bounce_xy" in f]
        by = [f["bounce_xy"][1] for f in s if "bounce_xy" in f]
        lines += [
            f"  first bounce x      {_stat(bx, 'm')}",
            f"  first bounce y      {_stat(by, 'm')}",
            f"  net clearance       {_stat([f['net_clearance'] for f in s if 'net_clearance' in f], 'cm', 100)}",
            f"  speed at table end  {_stat([f['speed_at_end'] for f in s if 'speed_at_end' in f], 'm/s')}",
            f"  height at table end {_stat([f['height_at_end'] for f in s if 'height_at_end' in f], 'm')}",
        ]
    a = fig["arm"]
    if a:
        lines += [f"arm: max |q - q_des| {a['max_tracking_error_rad']:.2e} rad, "
                  f"max |torque|/limit {a['max_torque_ratio']:.3f}, "
                  f"ticks over the limit {a['torque_limit_exceeded']}"]
    k = fig.get("strokes") or {}
    if k:
        issues = ", ".join(f"{r} {c}" for r, c in sorted(k["plan_issues"].items())) or "none"
        lines += [f"strokes: {k['strokes']}, hit {k['hit']}, returned {k['returned']} "
                  f"({100 * k['return_rate']:.0f} %), mean reward {k['mean_reward']:.3f}",
                  f"  landing error       {_stat(k['landing_error_m'], 'cm', 100)}",
                  f"  ball-racket min     {_stat(k['min_distance_m'], 'cm', 100)}",
                  f"  plans {k['plans']}; plans with an issue: {issues}"]
    if fig.get("rallies"):
        from ttbot import rallies

        lines.append(rallies.format_rally_figures(fig["rallies"]))
    return "\n".join(lines)
