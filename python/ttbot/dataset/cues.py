"""How informative the opponent's stroke is, against time to its hit (the anticipation paper's
Fig. 7 trend): a reference predictor — ridge regression on the 15 features (racket position,
velocity, normal; ball position, velocity), standardised — trained on the knowledge base at
each time before the hit and tested on the test set's strokes at the same time. Its X error
(world y on the robot's hitting plane) should fall from the start of the forward swing to
contact, and end well below the distance from the middle preparation pose (y = 0) to the true
hitting point, i.e. below the error of not anticipating at all.

``ttbot dataset cues DIR [--json PATH]`` prints the curve.
"""

from __future__ import annotations

import json
from typing import List, Optional, Sequence

import numpy as np

from ttbot.dataset import loader

DEFAULT_TIMES = (0.40, 0.32, 0.24, 0.20, 0.16, 0.12, 0.08, 0.04, 0.0)  # [s] before the hit


def ridge_fit(X: np.ndarray, Y: np.ndarray, lam: float = 1e-2):
    """Ridge regression on standardised features; returns a predict function."""
    mu, sd = X.mean(axis=0), X.std(axis=0)
    sd[sd < 1e-9] = 1.0
    Z = (X - mu) / sd
    A = np.c_[Z, np.ones(len(Z))]
    reg = lam * len(Z) * np.eye(A.shape[1])
    reg[-1, -1] = 0.0  # no penalty on the intercept
    W = np.linalg.solve(A.T @ A + reg, A.T @ Y)
    return lambda Xq: np.c_[(Xq - mu) / sd, np.ones(len(Xq))] @ W


def curve(directory, times: Sequence[float] = DEFAULT_TIMES, lam: float = 1e-2) -> List[dict]:
    kb = loader.load_set(directory, "knowledge_base")
    test = loader.load_set(directory, "test")
    out = []
    for t in times:
        Xk, Yk = loader.design_matrix(kb, t)
        Xt, Yt = loader.design_matrix(test, t)
        keep_k, keep_t = np.isfinite(Xk).all(axis=1), np.isfinite(Xt).all(axis=1)
        predict = ridge_fit(Xk[keep_k], Yk[keep_k], lam)
        err = np.abs(predict(Xt[keep_t]) - Yt[keep_t])
        out.append({"t_before_hit_s": float(t), "train": int(keep_k.sum()), "test": int(keep_t.sum()),
                    "x_error_mean_m": float(err[:, 0].mean()), "z_error_mean_m": float(err[:, 1].mean()),
                    "middle_pose_x_distance_m": float(np.abs(Yt[keep_t, 0]).mean())})
    return out


def format_curve(rows: Sequence[dict], forward_s: Optional[float] = None) -> str:
    lines = ["time before the hit [s]   X error [cm]   Z error [cm]   |X| from the middle pose [cm]   test strokes"]
    for r in rows:
        mark = "  <- forward swing starts" if forward_s is not None and abs(r["t_before_hit_s"] - forward_s) < 1e-9 else ""
        lines.append(f"{r['t_before_hit_s']:>23.2f}   {100 * r['x_error_mean_m']:>12.1f}   {100 * r['z_error_mean_m']:>12.1f}"
                     f"   {100 * r['middle_pose_x_distance_m']:>29.1f}   {r['test']:>12}{mark}")
    return "\n".join(lines)


def to_json(rows) -> str:
    return json.dumps(rows, indent=2)
