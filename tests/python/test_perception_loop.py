"""Perception in ttbot-rt's loop, on rendered images (the default): the ball's 3-D points, the
filter's states and the opponent racket's pose against the simulator's truth, and the cameras'
calibrations read from OpenCV FileStorage files (a wrong one shows)."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from ttbot import _core, logs, msgs, perception_eval

MEMQ = "memq://"


def _run(rt, tmp, name, overrides, duration, seed=3):
    cfg = Path(tmp) / f"{name}.yaml"
    cfg.write_text(json.dumps(overrides))  # JSON is YAML
    log = Path(tmp) / f"{name}.lcmlog"
    res = subprocess.run([str(rt), "--config", str(cfg), "--clock", "fast", "--duration", str(duration),
                          "--seed", str(seed), "--lcm-url", MEMQ, "--log", str(log)],
                         capture_output=True, text=True, timeout=300)
    return res, log


LAUNCHER = {"world": {"launcher": {"first_serve_time": 0.3, "serve_interval": 1.6, "serve_interval_spread": 0.0}}}


@pytest.fixture(scope="module")
def launcher_log(rt, tmp_path_factory):
    res, log = _run(rt, tmp_path_factory.mktemp("perc"), "launcher", LAUNCHER, 5.0)
    assert res.returncode == 0, res.stderr
    return log


def test_ball_points_from_images_are_millimetre_accurate_and_false_points_rare(launcher_log):
    cfg = _core.load_config("", json.dumps(LAUNCHER))
    f = perception_eval.ball_figures(launcher_log, cfg)
    print(f"\n[ball, images] {f['points']} points of {f['frame_sets']} frame sets: RMS {f['ball_rms_mm']:.2f} mm, "
          f"detection rate {f['ball_detection_rate']:.4f}, false {f['false_points']}")
    assert f["ball_rms_mm"] <= 3.0
    assert f["ball_detection_rate"] >= 0.97
    assert f["false_point_rate"] <= 0.01
    # The curves of --plot hold the same points as the figure: the binned RMS pools back to it.
    h, by_x = f["ball_error_hist_mm"], f["ball_error_by_x"]
    n = np.array([b["n"] for b in by_x])
    assert sum(h["counts"]) + h["over"] == n.sum() > 100
    assert np.sqrt(np.sum(n * np.array([b["rms_mm"] for b in by_x]) ** 2) / n.sum()) == pytest.approx(f["ball_rms_mm"])


def test_ball_state_is_the_kalman_filter_and_follows_the_truth(launcher_log):
    st = logs.read_channel(launcher_log, "TT_BALL_STATE")
    assert len(st["utime"]) > 300
    assert np.all(st["source"] == msgs.ball_state_t.SOURCE_KALMAN)
    f = perception_eval.filter_figures(launcher_log)
    print(f"\n[filter] velocity RMS after 50 ms {f['velocity_rms_mps_after_50ms']:.3f} m/s, "
          f"position RMS {f['position_rms_mm_filtered']:.2f} mm")
    assert f["velocity_rms_mps_after_50ms"] <= 0.15
    # The curve of --plot: bins of 10 ms; those from 50 ms on pool back to the figure (a state
    # exactly at 50 ms may fall on either side of a bin edge).
    later = [b for b in f["velocity_error_curve"] if b["age_s"] > perception_eval.SEGMENT_SETTLE_S]
    n = np.array([b["n"] for b in later])
    pooled = np.sqrt(np.sum(n * np.array([b["rms_mps"] for b in later]) ** 2) / n.sum())
    assert pooled == pytest.approx(f["velocity_rms_mps_after_50ms"], rel=0.05)
    assert f["velocity_error_curve"][0]["rms_mps"] > pooled  # the filter settles after a segment starts
    # Three serves in 5 s: the perceived flights count the served balls and the robot's returns.
    truth = logs.read_channel(launcher_log, "TT_BALL_TRUTH")
    served = len(set(truth["flight_id"][truth["in_play"] == 1]))
    perceived = len(set(st["flight_id"]))
    assert served <= perceived <= 2 * served


def test_racket_pose_from_images_within_a_centimetre_and_five_degrees(rt, tmp_path):
    rally = {"world": {"opponent": {"enabled": True, "player": "A"}}, "strike": {"policy": "fixed", "pose": "middle"}}
    res, log = _run(rt, tmp_path, "rally", rally, 6.0)
    assert res.returncode == 0, res.stderr
    f = perception_eval.racket_figures(log)
    print(f"\n[racket, images] {f['racket_frames']} estimates: centre median {f['racket_center_error_cm_median']:.2f} cm, "
          f"normal median {f['racket_normal_error_deg_median']:.2f} deg")
    assert f["racket_source"] == "vision"
    assert f["racket_estimates_per_frame"] >= 0.95
    assert f["racket_center_error_cm_median"] <= 1.0
    assert f["racket_normal_error_deg_median"] <= 5.0
    for key in ("racket_center_error_hist_cm", "racket_normal_error_hist_deg"):
        assert sum(f[key]["counts"]) + f[key]["over"] == f["racket_frames"]


def test_calibrations_are_read_from_files_and_a_wrong_one_shows(rt, tmp_path):
    calib = tmp_path / "calib"
    _core.write_rig_calibrations(str(calib))
    base = {**LAUNCHER, "perception": {"calibration_dir": str(calib)}}
    res, good = _run(rt, tmp_path, "good", base, 3.0)
    assert res.returncode == 0, res.stderr
    # Ball camera 1 believed 3 cm off where it is: its rays miss the others'.
    path = calib / "ball_cam_1.yaml"
    text = path.read_text()
    c = _core.read_calibration(str(path))
    t = np.array(c["t"]).ravel()
    start = text.index("translation_vector")
    block = text[start:]
    old = block[block.index("data: [") + 7:block.index("]")]
    new = ", ".join(repr(float(v)) for v in t + np.array([0.03, 0.0, 0.0]))
    path.write_text(text[:start] + block.replace(old, new, 1))
    res, bad = _run(rt, tmp_path, "bad", base, 3.0)
    assert res.returncode == 0, res.stderr
    cfg = _core.load_config("", json.dumps(LAUNCHER))
    g, b = perception_eval.ball_figures(good, cfg), perception_eval.ball_figures(bad, cfg)
    pg = logs.read_channel(good, "TT_BALL_POSITION")
    pb = logs.read_channel(bad, "TT_BALL_POSITION")
    with_cam1 = lambda p: float(np.mean((p["camera_mask"] & 2) != 0))  # noqa: E731
    print(f"\n[calibration] RMS {g['ball_rms_mm']:.2f} -> {b['ball_rms_mm']:.2f} mm; camera 1 used in "
          f"{with_cam1(pg):.2f} -> {with_cam1(pb):.2f} of the points")
    assert with_cam1(pg) > 0.8
    assert with_cam1(pb) < 0.5 * with_cam1(pg) or b["ball_rms_mm"] > 2 * g["ball_rms_mm"]
    # A missing file names itself.
    path.unlink()
    res, _ = _run(rt, tmp_path, "missing", base, 1.0)
    assert res.returncode != 0
    assert "ball_cam_1.yaml" in res.stderr
