"""ttbot replay: the scene render agrees with the logged truth through MuJoCo's camera, the camera
views agree with the run's own detections, the video has duration x fps frames, and bad input
gets a message that says what is wrong."""

import os
import struct
import subprocess
import sys
from pathlib import Path

import cv2
import lcm
import numpy as np
import pytest

from ttbot import _core, overrides, paths
from ttbot.replay import gl_backend
from ttbot.replay.log_tracks import ReplayLogError, read_log_tracks
from ttbot.replay.video import ReplayError, ReplayOptions, parse_view, replay

RALLY_S = 6.0


@pytest.fixture(scope="module")
def rally_log(tmp_path_factory):
    log = tmp_path_factory.mktemp("replay") / "rallies.lcmlog"
    ov = {"executive": {"clock": "fast", "duration_s": RALLY_S, "seed": 3},
          "world": {"opponent": {"enabled": True, "player": "A"}},
          "strike": {"policy": "fixed", "pose": "middle"}}
    _core.run_system(str(paths.default_config()), overrides.dump(ov), str(log))
    return log


@pytest.fixture(scope="module")
def tracks(rally_log):
    return read_log_tracks(rally_log)


@pytest.fixture(scope="module")
def scene(tracks):
    from ttbot.replay.scene_frames import SceneFrames

    return SceneFrames(tracks, _core.load_config(str(paths.default_config())), 640, 360)


def _ball_times(tracks, n):
    """n instants with the ball in play and well inside the picture."""
    balls = tracks["TT_BALL_TRUTH"]
    live = np.nonzero(balls["in_play"].astype(bool) & (balls["pos"][:, 2] > 0.85))[0]
    assert len(live) > 100, "the rallies should keep a ball in play"
    return [float(balls.t[i]) for i in live[np.linspace(10, len(live) - 10, n).astype(int)]]


def test_ball_pixel_matches_projection_of_truth(tracks, scene):
    """MuJoCo's own rasterisation of the ball geom (segmentation render) against the pinhole that
    the overlays use, on the logged truth: within 2 px (the issue's check)."""
    import mujoco

    view = scene.view
    ball_geom = view.model.geom("ball").id
    checked = 0
    for t in _ball_times(tracks, 8):
        scene.pose_at(t)
        view.renderer.update_scene(view.data, camera=view.camera)
        view.renderer.enable_segmentation_rendering()
        try:
            seg = view.renderer.render()
        finally:
            view.renderer.disable_segmentation_rendering()
        ys, xs = np.nonzero((seg[..., 0] == ball_geom) & (seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM))
        if len(xs) < 4:  # hidden behind the arm or the net
            continue
        truth = tracks["TT_BALL_TRUTH"].interpolate("pos", t)
        uv, front = view.projection()(truth)
        assert front[0]
        err = np.hypot(xs.mean() + 0.5 - uv[0, 0], ys.mean() + 0.5 - uv[0, 1])
        assert err < 2.0, f"t={t:.3f}: ball pixel {err:.2f} px from the projection of the truth"
        checked += 1
    assert checked >= 5


def test_rendered_ball_is_the_ball_colour_where_projected(tracks, scene):
    """The RGB frame (not only the segmentation) shows the orange ball at the projected pixel."""
    t = _ball_times(tracks, 3)[1]
    scene.pose_at(t)
    rgb = scene.view.render()
    uv, _ = scene.view.projection()(tracks["TT_BALL_TRUTH"].interpolate("pos", t))
    u, v = np.round(uv[0]).astype(int)
    patch = rgb[v - 1:v + 2, u - 1:u + 2].reshape(-1, 3).astype(int)
    r, g, b = patch.mean(axis=0)
    assert r > g > b and r - b > 60, f"pixel ({u}, {v}) is {patch.mean(axis=0)}, not the ball's orange"


def test_video_frame_count_is_duration_times_fps(rally_log, tmp_path):
    out = tmp_path / "clip.mp4"
    r = replay(ReplayOptions(rally_log, out, start=1.0, stop=2.0, speed=0.5, fps=24, width=320, height=180))
    assert r["frames"] == round(1.0 / 0.5 * 24) == 48
    cap = cv2.VideoCapture(str(out))
    n, shape = 0, None
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        n, shape = n + 1, frame.shape
    assert n == 48 and shape == (180, 320, 3)
    assert abs(cap.get(cv2.CAP_PROP_FPS) - 24) < 1e-6
    assert not list(tmp_path.glob(".*partial*")), "the temporary file must be gone"


def test_overlay_marks_perceived_ball(tracks, scene):
    """The cyan ring is drawn around the projection of the perceived (not the true) ball."""
    from ttbot.replay.overlays import CYAN

    pos = tracks["TT_BALL_POSITION"]
    t = float(pos.t[len(pos) // 2])
    img = scene(t)
    uv, _ = scene.view.projection()(pos["pos"][pos.last_index(t)])
    ys, xs = np.nonzero(np.all(np.abs(img.astype(int) - CYAN) < 60, axis=2))
    near = np.hypot(xs - uv[0, 0], ys - uv[0, 1])
    ring = near[near < 12]
    assert len(ring) > 10 and abs(np.median(ring) - 7) < 2, "a ring of radius 7 px around the perceived ball"


def test_ball_camera_view_agrees_with_the_runs_detections(tracks):
    """The re-rendered ball camera shows the ball where the run's own detector found it."""
    from ttbot.replay.camera_frames import CameraFrames

    frames = CameraFrames(tracks, paths.default_config(), "ball-camera", 0)
    det = tracks["TT_BALL_DETECTIONS"]
    mine = np.nonzero((det["camera_id"] == 0) & (det["n"] == 1))[0]
    assert len(mine) > 50
    errs = []
    for i in mine[np.linspace(0, len(mine) - 1, 12).astype(int)]:
        te = float(det.t[i])
        truth = tracks["TT_BALL_TRUTH"].interpolate("pos", te)
        if truth is None:
            continue
        img = frames(te)
        assert img.shape == (frames.camera.height, frames.camera.width, 3)
        uv = frames.camera.project(truth)
        if uv is None:
            continue
        errs.append(np.hypot(det["u"][i][0] - uv[0], det["v"][i][0] - uv[1]))
    assert len(errs) >= 8 and np.median(errs) < 2.0, f"run's blobs vs the replayed projection: {errs}"


def test_opponent_camera_tracker_window_holds_the_racket(tracks):
    from ttbot.replay.camera_frames import OPPONENT_FPS, CameraFrames

    frames = CameraFrames(tracks, paths.default_config(), "opponent-camera", 1)
    rackets = tracks["TT_OPPONENT_RACKET_TRUTH"]
    inside = total = 0
    for k in range(int(1.0 * OPPONENT_FPS), int((RALLY_S - 0.5) * OPPONENT_FPS), 7):
        t = k / OPPONENT_FPS
        frames(t)
        x, y, w, h = frames.tracker.window
        c = rackets.interpolate("center", t)
        uv = frames.camera.project(c) if c is not None else None
        if uv is None or not (0 <= uv[0] < frames.camera.width and 0 <= uv[1] < frames.camera.height):
            continue
        total += 1
        inside += (x - 4 <= uv[0] <= x + w + 4) and (y - 4 <= uv[1] <= y + h + 4)
    assert total > 20 and inside / total > 0.9, f"racket centre in the CRF window {inside}/{total}"


# --- bad input ---------------------------------------------------------------------------

def _cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "ttbot", *map(str, args)], capture_output=True, text=True,
                          env=env or os.environ.copy(), timeout=120)


def test_unknown_view_lists_the_valid_ones():
    config = _core.load_config(str(paths.default_config()))
    with pytest.raises(ReplayError) as e:
        parse_view("ball-camera:7", config)
    assert "ball-camera:0" in str(e.value) and "opponent-camera:2" in str(e.value) and "scene" in str(e.value)
    for bad in ("scene:1", "ball-camera", "top"):
        with pytest.raises(ReplayError):
            parse_view(bad, config)
    assert str(parse_view("opponent-camera:2", config)) == "opponent-camera:2"


def test_truncated_log_names_the_byte_offset(rally_log, tmp_path):
    data = rally_log.read_bytes()
    cut = tmp_path / "cut.lcmlog"
    cut.write_bytes(data[:200_000])
    with pytest.raises(ReplayLogError, match=r"byte offset \d+"):
        read_log_tracks(cut)
    r = _cli("replay", cut, "--video", tmp_path / "x.mp4")
    assert r.returncode == 2 and "byte offset" in r.stderr and not (tmp_path / "x.mp4").exists()


def test_foreign_log_names_its_channels(tmp_path):
    log = tmp_path / "foreign.lcmlog"
    w = lcm.EventLog(str(log), "w", overwrite=True)
    for k in range(5):
        w.write_event(1000 * k, "POSE_ESTIMATE", struct.pack(">d", k))
    w.close()
    with pytest.raises(ReplayLogError, match=r"no TT_ROBOT_STATE.*POSE_ESTIMATE \(5\)"):
        read_log_tracks(log)


def test_wrong_type_on_a_ttbot_channel_names_the_channel(tmp_path):
    log = tmp_path / "wrong.lcmlog"
    w = lcm.EventLog(str(log), "w", overwrite=True)
    w.write_event(0, "TT_ROBOT_STATE", b"\x00" * 64)
    w.close()
    with pytest.raises(ReplayLogError, match="TT_ROBOT_STATE"):
        read_log_tracks(log)


def test_no_gl_backend_is_one_line_naming_what_was_tried(rally_log, tmp_path):
    env = dict(os.environ, MUJOCO_GL="nosuchgl")
    r = _cli("replay", rally_log, "--video", tmp_path / "x.mp4", "--to", "0.5", env=env)
    assert r.returncode == 2
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "tried nosuchgl" in lines[0], r.stderr


def test_backend_probe_finds_a_working_one():
    """On this machine (Mesa) EGL renders; the probe must not report it broken."""
    ok, why = gl_backend._probe("egl")
    assert ok, why


def test_osmesa_fallback_renders_the_scene(tracks, rally_log, tmp_path):
    """With EGL unusable the next backend, OSMesa (the Makefile installs libosmesa6), renders the
    same scene: the ball lands on the same pixels as through EGL, within 1 px."""
    code = (
        "import sys, numpy as np\n"
        "from ttbot.replay import gl_backend\n"
        "print(gl_backend.choose(['nosuchgl', 'osmesa']))\n"
        "from ttbot import _core, paths\n"
        "from ttbot.replay.log_tracks import read_log_tracks\n"
        "from ttbot.replay.scene_frames import SceneFrames\n"
        "tr = read_log_tracks(sys.argv[1])\n"
        "sf = SceneFrames(tr, _core.load_config(str(paths.default_config())), 640, 360)\n"
        "sf.pose_at(float(sys.argv[2]))\n"
        "rgb = sf.view.render()\n"
        "np.save(sys.argv[3], rgb)\n")
    t = _ball_times(tracks, 3)[1]
    out = tmp_path / "osmesa.npy"
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    r = subprocess.run([sys.executable, "-c", code, str(rally_log), str(t), str(out)], capture_output=True, text=True,
                       env=env, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split()[0] == "osmesa"
    rgb = np.load(out)

    def ball_centre(img):
        r_, g, b = (img[..., k].astype(int) for k in range(3))
        ys, xs = np.nonzero((r_ - b > 80) & (g > 40) & (r_ > 120))  # the ball's orange
        return np.array([xs.mean(), ys.mean()]), len(xs)

    from ttbot.replay.scene_frames import SceneFrames

    egl = SceneFrames(tracks, _core.load_config(str(paths.default_config())), 640, 360)
    egl.pose_at(t)
    (c_os, n_os), (c_egl, n_egl) = ball_centre(rgb), ball_centre(egl.view.render())
    assert n_os >= 4 and n_egl >= 4
    assert np.hypot(*(c_os - c_egl)) < 1.0


def test_mujoco_imported_first_without_a_backend_is_a_clear_error():
    code = ("import mujoco\n"
            "from ttbot.replay import gl_backend\n"
            "try:\n    gl_backend.choose()\nexcept gl_backend.NoGlBackendError as e:\n    print('refused:', e)\n")
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY")}
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 0 and r.stdout.startswith("refused:") and "MUJOCO_GL=egl" in r.stdout, r.stdout + r.stderr
