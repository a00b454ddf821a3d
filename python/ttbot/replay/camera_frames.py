"""Frames of a simulated camera's view: the image re-rendered from the log through the run's C++
renderers (``_core.CameraReplay``), with what perception found in it drawn over it.

- Ball camera N (200 fps): each video frame shows the camera's exposure nearest to t. If the run
  delivered that frame, its detections (``TT_BALL_DETECTIONS`` of camera N: the detector's blobs,
  as the robot saw them) are drawn as rings with their scores; otherwise the frame is marked as
  one the run did not get (dropped, or a dead camera).
- Opponent camera N (60 fps): the racket CRF tracker (the run's model) is run over every 60 Hz
  frame up to t, in order (it is a temporal filter), and its window and the pixels it gives to the
  racket (the colour test inside the window: what the 3-D part is given) are drawn. Sensor noise is re-drawn, so these are the replay's own
  tracker results on images like the run's, not the run's.

The scene (ball, opponent racket and body) comes from the truth channels: drawing, not the robot.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from ttbot.replay.log_tracks import LogTracks, TruthScene
from ttbot.replay.overlays import CYAN, GREEN, MAGENTA, RED, YELLOW, _text

BALL_FPS = 200.0
OPPONENT_FPS = 60.0


class CameraFrames:
    def __init__(self, tracks: LogTracks, config_path: Path, kind: str, index: int, seed: int = 1):
        from ttbot import _core

        self.tracks, self.index = tracks, index
        self.kind = "ball" if kind == "ball-camera" else "opponent"
        self.camera = _core.CameraReplay(str(config_path), self.kind, index, seed)
        self.scene = TruthScene(tracks)
        if self.kind == "ball":
            det = tracks["TT_BALL_DETECTIONS"]
            mine = np.asarray(det["camera_id"]) == index
            self._det_t = det.t[mine]
            self._det = {k: det[k][mine] for k in ("u", "v", "radius_px", "score")}
        else:
            config = _core.load_config(str(config_path))
            model = config["perception"]["racket"]["tracker_model"] or _core.default_racket_tracker_model_path()
            self.tracker = _core.RacketCrfTracker(model, self.camera.width, self.camera.height)
            self._tracked_k = None  # index of the last 60 Hz frame fed to the tracker

    def __call__(self, t: float) -> np.ndarray:
        return self._ball(t) if self.kind == "ball" else self._opponent(t)

    def _ball(self, t: float) -> np.ndarray:
        k = int(round(t * BALL_FPS))
        te = k / BALL_FPS
        img = np.ascontiguousarray(self.camera.render(te, **self.scene.at(te)))
        i = int(np.searchsorted(self._det_t, te))
        near = [j for j in (i - 1, i) if 0 <= j < len(self._det_t) and abs(self._det_t[j] - te) < 0.5 / BALL_FPS]
        if near:
            j = near[0]
            for u, v, r, s in zip(self._det["u"][j], self._det["v"][j], self._det["radius_px"][j], self._det["score"][j]):
                cv2.circle(img, (int(round(u * 16)), int(round(v * 16))), int(round((r + 4) * 16)), CYAN, 1,
                           cv2.LINE_AA, shift=4)
                _text(img, f"{s:.2f}", (int(u + r + 6), int(v - r - 4)), CYAN, 0.4)
            _text(img, f"ball camera {self.index}  t = {te:6.3f} s  blobs {len(self._det['u'][j])}", (8, 18))
        else:
            _text(img, f"ball camera {self.index}  t = {te:6.3f} s  no frame in the run (dropped or dead)", (8, 18),
                  RED)
        return img

    def _opponent(self, t: float) -> np.ndarray:
        k_now = int(round(t * OPPONENT_FPS))
        # Feed the tracker every frame since the last one it saw (from scratch on a jump back).
        if self._tracked_k is None or k_now < self._tracked_k or k_now - self._tracked_k > 120:
            self.tracker.reset()
            self._tracked_k = k_now - 1
        img = None
        for k in range(self._tracked_k + 1, k_now + 1):
            img = self.camera.render(k / OPPONENT_FPS, **self.scene.at(k / OPPONENT_FPS))
            self.tracker.update(img)
        if img is None:  # same 60 Hz frame as the last video frame
            img = self.camera.render(k_now / OPPONENT_FPS, **self.scene.at(k_now / OPPONENT_FPS))
        self._tracked_k = k_now
        img = np.ascontiguousarray(img)
        x, y, w, h = self.tracker.window
        conf = float(self.tracker.confidence)
        if w > 0 and h > 0:
            mask = self.tracker.racket_mask
            sub = img[y:y + h, x:x + w]
            if mask.shape == sub.shape[:2]:
                racket = mask > 0
                sub[racket] = (0.5 * sub[racket] + 0.5 * np.array(MAGENTA)).astype(np.uint8)
            cv2.rectangle(img, (x, y), (x + w - 1, y + h - 1), GREEN if conf >= 0.05 else YELLOW, 1)
        _text(img, f"opponent camera {self.index}  t = {k_now / OPPONENT_FPS:6.3f} s  CRF confidence {conf:.2f}", (8, 18))
        return img
