"""Frames of the scene view: the MuJoCo render of the logged state, with the robot's overlays."""

from __future__ import annotations

import cv2
import numpy as np

from ttbot.replay.log_tracks import LogTracks, TruthScene
from ttbot.replay.overlays import SceneOverlay
from ttbot.replay.scene_view import SceneView


class SceneFrames:
    def __init__(self, tracks: LogTracks, config: dict, width: int, height: int):
        self.tracks = tracks
        self.truth = TruthScene(tracks)
        self.view = SceneView(config, width, height)
        self.overlay = SceneOverlay(tracks, float(config["strike"]["prediction"]["hitting_plane_x"]))

    def pose_at(self, t: float) -> None:
        """Poses the scene from the log at t (truth channels: this is drawing, not the robot)."""
        state = self.tracks["TT_ROBOT_STATE"]
        i = state.last_index(t)
        q = state["q"][max(i, 0)]
        scene = self.truth.at(t)
        self.view.pose(q, scene["ball_pos"], scene["racket_center"], scene["racket_normal"])

    def __call__(self, t: float) -> np.ndarray:
        self.pose_at(t)
        img = cv2.cvtColor(self.view.render(), cv2.COLOR_RGB2BGR)
        self.overlay.draw(img, t, self.view.projection())
        return img
