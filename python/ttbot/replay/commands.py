"""``ttbot replay LOG --video FILE.mp4 [--view scene|ball-camera:N|opponent-camera:N] [--from S --to S]
[--speed X]``: a video of a logged run (video.py)."""

from __future__ import annotations

import logging
from pathlib import Path

logger = logging.getLogger(__name__)


def _cmd_replay(args) -> int:
    from ttbot.replay import gl_backend
    from ttbot.replay.video import ReplayOptions, replay

    opts = ReplayOptions(log=args.log, video=args.video, view=args.view, start=args.start, stop=args.stop,
                         speed=args.speed, fps=args.fps, width=args.size[0], height=args.size[1], config=args.config)
    try:
        r = replay(opts)
    except gl_backend.NoGlBackendError as e:
        logger.error("%s", e)
        return 2
    print(f"{r['path']}: {r['frames']} frames, {r['seconds']:.2f} s at {r['fps']:g} fps, view {r['view']}, "
          f"written in {r['wall_s']:.1f} s")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("replay", help="a video of a logged run: the MuJoCo scene or a simulated camera, with overlays")
    p.add_argument("log", type=Path, metavar="LOG")
    p.add_argument("--video", type=Path, required=True, metavar="FILE.mp4")
    p.add_argument("--view", default="scene", metavar="VIEW",
                   help="scene (default), ball-camera:N or opponent-camera:N")
    p.add_argument("--from", dest="start", type=float, default=0.0, metavar="S",
                   help="start, seconds after the log's first robot state (default 0)")
    p.add_argument("--to", dest="stop", type=float, metavar="S", help="end (default: the end of the log)")
    p.add_argument("--speed", type=float, default=1.0, metavar="X", help="playback speed (0.25: 4x slow motion)")
    p.add_argument("--fps", type=float, default=30.0)
    p.add_argument("--size", type=int, nargs=2, default=(640, 360), metavar=("W", "H"),
                   help="scene view's frame size (camera views have their camera's)")
    p.add_argument("--config", type=Path,
                   help="the run's config (default: LOG's .config.yaml if there, else the default config)")
    p.set_defaults(func=_cmd_replay)
