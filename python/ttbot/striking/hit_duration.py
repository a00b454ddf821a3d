"""How short a hitting movement the arm can make: the derivation of
``strike.sequencer.min_hit_duration_s`` (the learned selector's reach bound, README "Where to
strike").

For each plan a run logged (``TT_STRIKE_PLAN``: its joint state at the hit, q and q̇), the shortest
duration T of the quintic from a preparation pose at rest to that state (zero acceleration at
both ends, planning/quintic.h) whose joint velocity and acceleration peaks stay within the WAM's
planner limits (the plan check's feasibility, planning/plan_checks.h). The peaks grow as T
shrinks, so T is found by bisection on that test.

    ttbot striking hit-durations LOG... [--pose forehand] [--every 20] [--json PATH]
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Iterable, Optional, Sequence

import numpy as np

POSES = ("forehand", "middle", "backhand")  # sequencer.preparation_q's rows; strike_plan_t's pose


def feasible_within(q0: np.ndarray, q1: np.ndarray, qd1: np.ndarray, vmax: np.ndarray, amax: np.ndarray
                    ) -> Callable[[float], bool]:
    """T -> whether the quintic from (q0, 0, 0) to (q1, qd1, 0) in T keeps every joint's peak |q̇|
    and |q̈| within vmax and amax."""
    from ttbot import _core

    start, end = _core.JointState(np.asarray(q0, float)), _core.JointState(np.asarray(q1, float), np.asarray(qd1, float))

    def ok(T: float) -> bool:
        pk = _core.Quintic(start, end, T).peaks()
        return bool((np.abs(pk["velocity"]) <= vmax).all() and (np.abs(pk["acceleration"]) <= amax).all())

    return ok


def shortest_duration(ok: Callable[[float], bool], lo: float = 1e-3, hi: float = 2.0, tol: float = 1e-5
                      ) -> Optional[float]:
    """The shortest T in [lo, hi] with ok(T), to tol, for ok monotone in T; None when ok(hi) fails."""
    if not ok(hi):
        return None
    if ok(lo):
        return lo
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


def from_logs(logs_paths: Iterable[Path], pose: str = "forehand", every: int = 20, config: Optional[dict] = None
              ) -> dict:
    """Shortest feasible hitting movements from `pose` to the hit states of the used plans made
    from that pose in the logs (every `every`-th: neighbouring replans are near copies)."""
    from ttbot import _core, logs

    c = config or _core.default_config()
    k = POSES.index(pose)
    q0 = np.asarray(c["strike"]["sequencer"]["preparation_q"][k], float)
    wam = _core.wam_config_defaults()
    vmax, amax = np.asarray(wam["velocity_limit"], float), np.asarray(wam["acceleration_limit"], float)
    durations, plans = [], 0
    for path in logs_paths:
        p = logs.read_channel(path, "TT_STRIKE_PLAN")
        used = np.flatnonzero((p["reason"] == "") & (p["preparation_pose"] == k))
        for i in used[::every]:
            plans += 1
            T = shortest_duration(feasible_within(q0, p["q_hit"][i], p["qd_hit"][i], vmax, amax))
            if T is not None:
                durations.append(T)
    d = np.asarray(durations)
    out = {"pose": pose, "plans": plans, "reachable": int(d.size)}
    if d.size:
        out["percentiles_s"] = {str(q): float(np.percentile(d, q)) for q in (0, 5, 50, 95, 99, 100)}
        out["share_within_s"] = {f"{T:.2f}": float((d <= T).mean()) for T in (0.10, 0.12, 0.15, 0.20)}
    return out


def format_result(r: dict) -> str:
    if not r["reachable"]:
        return f"{r['plans']} plans from the {r['pose']} pose: none reachable within 2 s"
    pc = r["percentiles_s"]
    lines = [f"{r['reachable']} of {r['plans']} plans from the {r['pose']} pose; shortest feasible hitting movement "
             f"[s]: min {pc['0']:.3f}, 5 % {pc['5']:.3f}, median {pc['50']:.3f}, 95 % {pc['95']:.3f}, "
             f"99 % {pc['99']:.3f}, max {pc['100']:.3f}"]
    lines += [f"  a {T} s movement reaches {100 * share:.1f} % of them" for T, share in r["share_within_s"].items()]
    return "\n".join(lines)


def cmd_hit_durations(args) -> int:
    r = from_logs(args.logs, args.pose, args.every)
    print(format_result(r))
    if args.json:
        Path(args.json).write_text(json.dumps(r, indent=2) + "\n")
    return 0


def add_parser(st) -> None:
    hd = st.add_parser("hit-durations", help="shortest feasible hitting movements to logged plans' hit states "
                                             "(the derivation of sequencer.min_hit_duration_s)")
    hd.add_argument("logs", nargs="+", type=Path, metavar="LOG", help="ttbot-rt logs with TT_STRIKE_PLAN")
    hd.add_argument("--pose", choices=POSES, default="forehand")
    hd.add_argument("--every", type=int, default=20, help="every N-th used plan (default 20)")
    hd.add_argument("--json", type=Path, metavar="PATH")
    hd.set_defaults(func=cmd_hit_durations)
