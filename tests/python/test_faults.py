"""Faults of the world's cameras in the closed loop (``faults`` config section, ``ttbot.faults``).

Each fault against an independent reference read from the run's log: the same run without the
fault (same seed; the robot does not strike where its strokes would change the world), or the
frame times the cameras must deliver at 200 Hz. Small runs (seconds of simulated time each).
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from ttbot import _core, evaluate, faults, logs, paths, run
from ttbot import overrides as ov

FRAME_US = 5000  # ball cameras at 200 Hz


def _config():
    return str(paths.default_config())


def _launcher_log(tmp_path, name, extra, seconds=6.0, ball_source="projected", strike=False):
    """A launcher run of `seconds` with `extra` overrides; the robot does not strike unless asked
    (its arm hangs below its base), so a fault cannot change the balls' flights."""
    base = ov.merge(evaluate.overrides("spread", "middle", 3, seed=4, react_at=None),
                    {"executive": {"duration_s": seconds}, "perception": {"ball_source": ball_source}})
    if not strike:
        base = ov.merge(base, {"strike": {"enabled": False}, "world": {"wam": {"awaiting_q": [0.0] * 7}}})
    log = tmp_path / f"{name}.lcmlog"
    _core.run_system(_config(), ov.dump(ov.merge(base, extra)), str(log))
    return logs.read_channel(log, "TT_BALL_DETECTIONS"), log


def _frame_times(det, camera):
    return det["utime"][det["camera_id"] == camera]


def test_every_named_fault_is_a_config_change_and_run_takes_them():
    default = _core.load_config(_config())
    for name in faults.FAULTS:
        merged = _core.load_config(_config(), ov.dump(faults.overrides(name)))
        assert merged["faults"] != default["faults"], name
        assert {k: v for k, v in merged.items() if k != "faults"} == {k: v for k, v in default.items() if k != "faults"}
    o = run._overrides(run.RunOptions(faults=("two_ball_cameras_dead", "false_blobs")))
    assert o["faults"]["dead_ball_cameras"] == [0, 1] and o["faults"]["false_blob_probability"] == 0.05
    with pytest.raises(ValueError, match="unknown fault 'smoke'"):
        faults.overrides("smoke")


def test_a_camera_index_beyond_the_rig_is_a_config_error():
    with pytest.raises(Exception, match="dead_ball_cameras: camera 4 does not exist"):
        _core.run_system(_config(), ov.dump(ov.merge(evaluate.overrides("forehand", "middle", 1, 1, None),
                                                     {"faults": {"dead_ball_cameras": [4]}})), "")


@pytest.mark.parametrize("ball_source", ["projected", "images"])
def test_dead_ball_cameras_vanish_from_the_detections(tmp_path, ball_source):
    det, _ = _launcher_log(tmp_path, "dead", {"faults": {"dead_ball_cameras": [0, 2], "dead_from_s": 1.0}},
                           seconds=2.0, ball_source=ball_source)
    for c in range(4):
        t = _frame_times(det, c)
        before, after = (t < 1_000_000).sum(), (t >= 1_000_000).sum()
        assert before > 150, (c, before)  # ~200 frames a second (a few dropped)
        if c in (0, 2):
            assert after == 0, (c, after)
        else:
            assert after > 150, (c, after)


def test_frozen_camera_repeats_its_last_detections(tmp_path):
    det, _ = _launcher_log(tmp_path, "frozen", {"faults": {"frozen_ball_cameras": [1], "frozen_from_s": 1.0}},
                           seconds=2.5)
    pixels = lambda i: (list(det["u"][i]), list(det["v"][i]))
    rows = np.flatnonzero(det["camera_id"] == 1)
    before = [i for i in rows if det["utime"][i] < 1_000_000]
    after = [i for i in rows if det["utime"][i] >= 1_000_000]
    assert len(after) > 250, "a frozen camera still delivers, with new timestamps"
    assert len(set(int(det["utime"][i]) for i in after)) == len(after)
    ref = pixels(before[-1])
    assert len(ref[0]) >= 1, "the repeated frame holds the ball (the serve is in flight at 1 s)"
    assert all(pixels(i) == ref for i in after)
    # A live camera's detections move on (the comparison could fail).
    live = [i for i in np.flatnonzero(det["camera_id"] == 0) if det["utime"][i] >= 1_000_000 and det["n"][i] > 0]
    assert len({float(det["u"][i][0]) for i in live}) > 50


def test_bursts_are_ten_consecutive_missing_frames(tmp_path):
    extra = {"faults": {"drop_burst_interval_s": 0.5},
             "perception": {"projected": {"drop_probability": 0.0}}}  # only the bursts drop frames
    det, _ = _launcher_log(tmp_path, "bursts", extra, seconds=10.0)
    runs = []
    for c in range(4):
        t = _frame_times(det, c)
        gaps = np.diff(np.sort(t)) // FRAME_US - 1  # missing frames between two delivered ones
        runs += list(gaps[gaps > 0])
    assert runs, "no burst in 40 camera-seconds at one per 0.5 s"
    assert set(runs) == {10}, sorted(set(runs))
    # ~4 x 10 s / (0.5 s + the bursts' own 55 ms); Poisson, 4 sigma.
    expected = 4 * 10.0 / (0.5 + 0.055)
    assert abs(len(runs) - expected) < 4 * np.sqrt(expected), (len(runs), expected)


def test_false_blobs_add_a_detection_to_five_percent_of_frames(tmp_path):
    no_own = {"perception": {"projected": {"false_blob_rate": 0.0}}}  # the mode's own false blobs off
    clean, _ = _launcher_log(tmp_path, "clean", no_own, seconds=10.0)
    blobs, _ = _launcher_log(tmp_path, "blobs", ov.merge(no_own, {"faults": {"false_blob_probability": 0.05}}),
                             seconds=10.0)
    key = lambda d: {(int(c), int(u)): int(n) for c, u, n in zip(d["camera_id"], d["utime"], d["n"])}
    a, b = key(clean), key(blobs)
    assert a.keys() == b.keys(), "the fault drops no frame"
    extra = np.array([b[k] - a[k] for k in a])
    assert set(extra) <= {0, 1}
    n, k = len(extra), int(extra.sum())
    sd = np.sqrt(0.05 * 0.95 / n)
    assert abs(k / n - 0.05) < 4 * sd, (k, n)


def _ball_error_mm(log):
    truth = logs.read_channel(log, "TT_BALL_TRUTH")
    pts = logs.read_channel(log, "TT_BALL_POSITION")
    by_time = {int(u): i for i, u in enumerate(truth["utime"])}
    idx = np.array([by_time[int(u)] for u in pts["utime"]])
    err = np.linalg.norm(pts["pos"] - truth["pos"][idx], axis=1)
    live = truth["in_play"][idx].astype(bool) & (err < 0.05)
    return 1e3 * np.median(err[live])


def test_miscalibration_reaches_perception_and_not_the_renderer(tmp_path):
    """Camera 0's calibration 1 cm / 0.5 deg off: its detections are where the true camera images
    the ball (the same pixels as without the fault), while the triangulated points move away from
    the truth (perception believes the wrong camera)."""
    det_clean, log_clean = _launcher_log(tmp_path, "clean", {}, seconds=6.0)
    det_bad, log_bad = _launcher_log(tmp_path, "miscal", faults.overrides("miscalibrated"), seconds=6.0)
    assert len(det_clean["u"]) == len(det_bad["u"])
    assert all(np.array_equal(a, b) for a, b in zip(det_clean["u"], det_bad["u"]))
    clean_mm, bad_mm = _ball_error_mm(log_clean), _ball_error_mm(log_bad)
    # A 0.5 deg turn is ~26 mm at the 3 m from camera 0 to the table, but the triangulation's
    # reprojection gate (3.6 px of turn) drops that view from most points: the median error grows
    # by a fraction of a millimetre only (measured +0.35 mm on this seed). The points must be worse.
    assert bad_mm > clean_mm + 0.1, (clean_mm, bad_mm)


def test_robot_returns_forehand_balls_with_two_ball_cameras_dead():
    """Goal 85 %: with 12 serves, P(at most 7 returned | p = 0.85) = 2.4 %, so >= 8 is the bound."""
    r = evaluate.evaluate_many([("forehand", "forehand", None, faults.overrides("two_ball_cameras_dead"))],
                               serves=12, seed=3, workers=1)[0]
    assert r.serves == 12
    assert r.returned >= 8, r


def test_eval_faults_command_writes_its_json(tmp_path):
    out = tmp_path / "faults.json"
    p = subprocess.run([sys.executable, "-m", "ttbot", "--no-progress", "eval", "faults", "--fault", "false_blobs",
                        "--serves", "2", "--rally-seconds", "4", "--workers", "1", "--json", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    r = json.loads(out.read_text())
    assert list(r["faults"]) == ["clean", "false_blobs"]
    for f in r["faults"].values():
        assert f["launcher"]["n"] == 2 and 0 <= f["launcher"]["lo"] <= f["launcher"]["rate"] <= f["launcher"]["hi"] <= 1
    assert [g["figure"] for g in r["goals"]] == ["launcher_rate", "rally_rate"]
    assert "false_blobs" in p.stdout
