"""What the robot perceived, predicted and decided, drawn over a rendered frame (OpenCV, BGR).

All of it comes from the robot's own channels at or before the frame's time t:
- the perceived ball (``TT_BALL_POSITION``, the triangulated point, ≤ 20 ms old): a cyan ring;
- the filtered track (``TT_BALL_STATE`` of the current flight, the last 0.4 s): a yellow line;
- the predicted hitting point (the newest ``TT_STRIKE_PLAN`` of the flight): a magenta cross,
  until its predicted hitting time has passed by 0.1 s;
- the target prediction (``TT_TARGET_PREDICTION``): its mean on the hitting plane x = x_h and the
  2σ ellipse (2 sqrt(var) along the plane's X = world y and Z = world z), green;
- the chosen pose (the flight's applied ``TT_DECISION``, else its plans' preparation pose);
- each stroke's outcome (``TT_STROKE_RESULT``) for 1.5 s after it is judged, and the running
  count of returned strokes.
"""

from __future__ import annotations

from typing import Callable, Optional, Tuple

import cv2
import numpy as np

from ttbot.replay.log_tracks import LogTracks

ACTION_NAMES = {1: "forehand", 2: "middle", 3: "backhand"}
POSE_NAMES = {0: "forehand", 1: "middle", 2: "backhand"}

CYAN, YELLOW, MAGENTA, GREEN, WHITE, RED = (255, 255, 0), (0, 230, 255), (255, 0, 255), (60, 220, 60), (255, 255, 255), (60, 60, 255)
PERCEIVED_MAX_AGE = 0.02  # [s]
TRACK_SECONDS = 0.4
PLAN_AFTER_HIT = 0.1  # [s]
OUTCOME_SECONDS = 1.5

Project = Callable[[np.ndarray], Tuple[np.ndarray, np.ndarray]]


def _pt(uv) -> Tuple[int, int]:
    # cv2 draws with 4 fractional bits: sub-pixel positions, so a slow ball does not jitter.
    return int(round(uv[0] * 16)), int(round(uv[1] * 16))


def _text(img, text, org, colour=WHITE, scale=0.5):
    # A dark outline from offset copies: a thicker stroke would advance the glyphs differently.
    x, y = org
    for dx, dy in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        cv2.putText(img, text, (x + dx, y + dy), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv2.LINE_AA)


class SceneOverlay:
    def __init__(self, tracks: LogTracks, hitting_plane_x: float):
        self.tracks = tracks
        self.plane_x = hitting_plane_x
        results = tracks["TT_STROKE_RESULT"]
        self._returned = (results["hit"].astype(bool) & results["on_opponent_half"].astype(bool)
                          if len(results) else np.zeros(0, bool))

    def current_flight(self, t: float) -> int:
        states = self.tracks["TT_BALL_STATE"]
        i = states.last_index(t)
        return int(states["flight_id"][i]) if i >= 0 else 0

    def draw(self, img: np.ndarray, t: float, project: Project) -> None:
        flight = self.current_flight(t)
        self._track(img, t, flight, project)
        self._perceived(img, t, project)
        self._plan(img, t, flight, project)
        self._target(img, t, flight, project)
        self._hud(img, t, flight)

    # --- parts ---------------------------------------------------------------------------

    def _perceived(self, img, t, project):
        pos = self.tracks["TT_BALL_POSITION"]
        i = pos.last_index(t)
        if i < 0 or t - pos.t[i] > PERCEIVED_MAX_AGE:
            return
        uv, front = project(pos["pos"][i])
        if front[0]:
            cv2.circle(img, _pt(uv[0]), 7 * 16, CYAN, 1, cv2.LINE_AA, shift=4)

    def _track(self, img, t, flight, project):
        states = self.tracks["TT_BALL_STATE"]
        w = states.window(t - TRACK_SECONDS, t)
        if w.stop - w.start < 2:
            return
        keep = (states["flight_id"][w] == flight) & (states["status"][w] == 2)  # STATUS_TRACKING
        pts = states["pos"][w][keep]
        if len(pts) < 2:
            return
        uv, front = project(pts)
        uv = uv[front]
        if len(uv) >= 2:
            cv2.polylines(img, [np.array([_pt(p) for p in uv], np.int32)], False, YELLOW, 1, cv2.LINE_AA, shift=4)

    def _plan(self, img, t, flight, project):
        plans = self.tracks["TT_STRIKE_PLAN"]
        i = plans.last_index(t)
        if i < 0 or int(plans["flight_id"][i]) != flight or not plans["feasible"][i]:
            return
        if t > (plans["hit_utime"][i] - self.tracks.zero_utime) * 1e-6 + PLAN_AFTER_HIT:
            return
        uv, front = project(plans["hit_pos"][i])
        if front[0]:
            u, v = uv[0]
            cv2.drawMarker(img, (int(round(u)), int(round(v))), MAGENTA, cv2.MARKER_TILTED_CROSS, 12, 2, cv2.LINE_AA)

    def _target(self, img, t, flight, project):
        pred = self.tracks["TT_TARGET_PREDICTION"]
        i = pred.last_index(t)
        if i < 0 or not pred["valid"][i] or int(pred["flight_id"][i]) != flight or t - pred.t[i] > 0.5:
            return
        mx, mz = float(pred["mean_x"][i]), float(pred["mean_z"][i])
        sx, sz = 2 * np.sqrt(max(pred["var_x"][i], 0.0)), 2 * np.sqrt(max(pred["var_z"][i], 0.0))
        a = np.linspace(0, 2 * np.pi, 48, endpoint=False)
        ring = np.column_stack([np.full_like(a, self.plane_x), mx + sx * np.cos(a), mz + sz * np.sin(a)])
        uv, front = project(ring)
        if front.all():
            cv2.polylines(img, [np.array([_pt(p) for p in uv], np.int32)], True, GREEN, 1, cv2.LINE_AA, shift=4)
        c, front = project(np.array([self.plane_x, mx, mz]))
        if front[0]:
            cv2.drawMarker(img, tuple(int(round(x)) for x in c[0]), GREEN, cv2.MARKER_CROSS, 10, 1, cv2.LINE_AA)

    def chosen_pose(self, t: float, flight: int) -> Optional[str]:
        dec = self.tracks["TT_DECISION"]
        w = dec.window(-np.inf, t)
        if w.stop > w.start:
            sel = (dec["flight_id"][w] == flight) & dec["applied"][w].astype(bool)
            if sel.any():
                return ACTION_NAMES.get(int(dec["action"][w][sel][-1]))
        plans = self.tracks["TT_STRIKE_PLAN"]
        i = plans.last_index(t)
        if i >= 0 and int(plans["flight_id"][i]) == flight:
            return POSE_NAMES.get(int(plans["preparation_pose"][i]))
        return None

    def _hud(self, img, t, flight):
        h = img.shape[0]
        _text(img, f"t = {t:6.2f} s", (8, 18))
        results = self.tracks["TT_STROKE_RESULT"]
        n = results.last_index(t) + 1
        _text(img, f"strokes {n}   returned {int(self._returned[:n].sum())}", (8, 38))
        pose = self.chosen_pose(t, flight)
        if pose:
            _text(img, f"pose: {pose}", (8, 58))
        if n > 0 and t - results.t[n - 1] <= OUTCOME_SECONDS:
            k = n - 1
            if self._returned[k]:
                what, colour = "RETURNED", GREEN
            elif results["hit"][k]:
                what, colour = "HIT, NOT ON THE TABLE" if results["over_net"][k] else "HIT, INTO THE NET", RED
            else:
                what, colour = "MISSED", RED
            reward = f"   reward {results['reward'][k]:.2f}" if results["reward_valid"][k] else ""
            _text(img, what + reward, (8, h - 14), colour, 0.6)
        for k, (label, colour) in enumerate((("o perceived ball", CYAN), ("- filtered track", YELLOW),
                                             ("x hitting point", MAGENTA), ("target, 2 sigma", GREEN))):
            _text(img, label, (img.shape[1] - 130, 16 + 16 * k), colour, 0.4)
