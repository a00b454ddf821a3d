"""``ttbot replay LOG --video FILE.mp4``: a video of a logged run.

Frame k of the video shows the log at t = from + k · speed / fps (so --speed 0.25 is a 4x slow
motion), k = 0 … round((to − from) / speed · fps) − 1: the frame count is the video's duration
times its frame rate. The MP4 (``cv2.VideoWriter``, MPEG-4 part 2) is written to a temporary
file and renamed when complete, so an interrupted replay leaves no truncated video behind.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import cv2
import numpy as np

from ttbot import atomic_io, progress
from ttbot.replay.log_tracks import LogTracks, ReplayLogError, read_log_tracks

VIEW_KINDS = ("scene", "ball-camera", "opponent-camera")


class ReplayError(ValueError):
    """Bad replay options (the message says what is valid)."""


@dataclass
class View:
    kind: str
    index: int = 0

    def __str__(self) -> str:
        return self.kind if self.kind == "scene" else f"{self.kind}:{self.index}"


def valid_views(config: dict) -> list:
    cams = config["world"]["cameras"]
    return (["scene"] + [f"ball-camera:{i}" for i in range(len(cams["ball_cameras"]))]
            + [f"opponent-camera:{i}" for i in range(len(cams["opponent_cameras"]))])


def parse_view(text: str, config: dict) -> View:
    valid = valid_views(config)
    m = re.fullmatch(r"(scene|ball-camera|opponent-camera)(?::(\d+))?", text)
    if not m or str(View(m.group(1), int(m.group(2) or 0))) not in valid or (m.group(1) != "scene") != bool(m.group(2)):
        raise ReplayError(f"unknown view {text!r}; valid views: {', '.join(valid)}")
    return View(m.group(1), int(m.group(2) or 0))


@dataclass
class ReplayOptions:
    log: Path
    video: Path
    view: str = "scene"
    start: float = 0.0  # --from [s after the first robot state]
    stop: Optional[float] = None  # --to; None: the end of the log
    speed: float = 1.0
    fps: float = 30.0
    width: int = 640
    height: int = 360
    config: Optional[Path] = None  # None: the log's .config.yaml if there, else the default config


def log_config_path(log: Path, given: Optional[Path]) -> Path:
    """The config a log was run with: `given`, else ``<log>.config.yaml`` (``ttbot run`` writes it
    for an opponent or a pose), else the package's default config."""
    from ttbot import paths

    if given:
        return Path(given)
    beside = Path(log).with_suffix(".config.yaml")
    return beside if beside.is_file() else paths.default_config()


def frame_times(tracks: LogTracks, opts: ReplayOptions) -> np.ndarray:
    stop = tracks.duration if opts.stop is None else opts.stop
    if not (opts.speed > 0 and opts.fps > 0):
        raise ReplayError("--speed and --fps must be > 0")
    if not (0 <= opts.start < stop <= tracks.duration + 1e-9):
        raise ReplayError(f"--from {opts.start} --to {stop}: the log spans 0 to {tracks.duration:.3f} s")
    n = int(round((stop - opts.start) / opts.speed * opts.fps))
    if n < 1:
        raise ReplayError("the interval is shorter than one video frame")
    return opts.start + np.arange(n) * opts.speed / opts.fps


def make_renderer(view: View, tracks: LogTracks, config: dict, config_path: Path, opts: ReplayOptions):
    """A callable t -> BGR frame for the view."""
    if view.kind == "scene":
        from ttbot.replay.scene_frames import SceneFrames

        return SceneFrames(tracks, config, opts.width, opts.height)
    from ttbot.replay.camera_frames import CameraFrames

    return CameraFrames(tracks, config_path, view.kind, view.index)


def replay(opts: ReplayOptions, out=None) -> dict:
    """Writes the video; returns {path, frames, fps, seconds, view, wall_s}."""
    from ttbot import _core

    t_wall = time.monotonic()
    config_path = log_config_path(opts.log, opts.config)
    config = _core.load_config(str(config_path))
    view = parse_view(opts.view, config)
    if opts.video.suffix.lower() != ".mp4":
        raise ReplayError(f"{opts.video}: the video must be an .mp4 file")
    tracks = read_log_tracks(opts.log)
    times = frame_times(tracks, opts)
    render = make_renderer(view, tracks, config, config_path, opts)

    opts.video.parent.mkdir(parents=True, exist_ok=True)
    writer = None
    with atomic_io.replacing(opts.video, suffix=".mp4") as tmp:
        try:
            with progress.bar(len(times), f"replay {view}", unit="frame") as bar:
                for t in times:
                    frame = render(float(t))
                    if writer is None:
                        h, w = frame.shape[:2]
                        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), opts.fps, (w, h))
                        if not writer.isOpened():
                            raise ReplayError(f"{tmp}: OpenCV cannot write MPEG-4 video here")
                    writer.write(frame)
                    bar.update(1)
        finally:
            if writer is not None:
                writer.release()  # the file is complete only once released
    return {"path": str(opts.video), "frames": len(times), "fps": opts.fps, "seconds": len(times) / opts.fps,
            "view": str(view), "from": float(times[0]), "config": str(config_path),
            "wall_s": time.monotonic() - t_wall}


__all__ = ["ReplayError", "ReplayLogError", "ReplayOptions", "replay", "parse_view", "valid_views"]
