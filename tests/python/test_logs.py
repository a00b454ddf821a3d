"""ttbot.logs against event logs written here with lcm.EventLog: known messages at known times."""

import json
import shutil

import lcm
import numpy as np
import pytest

from ttbot import cli, logs
from ttbot.msgs import ball_detections_t, ball_truth_t, robot_state_t, strike_plan_t

T0 = 1_700_000_000_000_000  # [us]
N_BALL, BALL_DT = 100, 5_000  # 200 Hz
N_ROBOT, ROBOT_DT = 250, 2_000  # 500 Hz
N_PLAN = 3


def _ball(i):
    m = ball_truth_t()
    m.utime = T0 + i * BALL_DT + 7  # message time differs from log time on purpose
    m.pos = [0.01 * i, -0.02 * i, 0.76 + 0.001 * i]
    m.vel = [4.0, 0.1 * i, -1.0]
    m.spin = [0.0, 100.0 + i, 0.0]
    m.flight_id = i // 10
    m.in_play = i % 3 != 0
    m.last_contact = i % 6
    m.k_drag, m.k_magnus = 0.1 + 1e-4 * i, 0.05
    return m


def _robot(i):
    m = robot_state_t()
    m.utime = T0 + i * ROBOT_DT
    m.q = [0.1 * j + 1e-3 * i for j in range(7)]
    m.qd = [-0.2 * j for j in range(7)]
    m.torque = [float(i + j) for j in range(7)]
    m.q_des, m.qd_des = list(m.q), list(m.qd)
    m.phase = i % 6
    m.fault_flags = 16 if i == 5 else 0
    m.racket_pos = [-1.5, 0.2, 1.0 + 1e-3 * i]
    m.racket_normal = [1.0, 0.0, 0.0]
    return m


def _detections(i):
    m = ball_detections_t()
    m.utime, m.camera_id, m.frame_seq = T0 + i, i % 4, i
    m.n = i  # 0, 1, 2 candidates: a ragged field
    m.u = [100.0 + k for k in range(i)]
    m.v = [200.0 + k for k in range(i)]
    m.radius_px = [5.0] * i
    m.score = [0.5] * i
    return m


def _plan(i):
    m = strike_plan_t()
    m.utime, m.plan_id, m.flight_id = T0 + i, i, i
    m.preparation_pose, m.hit_utime = i - 1, T0 + 400_000
    m.hit_pos = [-1.2, 0.1 * i, 1.0]
    m.feasible, m.safe = True, i != 2
    m.reason = "" if i != 2 else "joint 4 over limit"
    return m


@pytest.fixture
def log_path(tmp_path):
    """A log of four ttbot channels interleaved in time order, plus a foreign channel."""
    events = [(T0 + i * BALL_DT, "TT_BALL_TRUTH", _ball(i).encode()) for i in range(N_BALL)]
    events += [(T0 + i * ROBOT_DT + 1, "TT_ROBOT_STATE", _robot(i).encode()) for i in range(N_ROBOT)]
    events += [(T0 + 10 * i + 3, "TT_BALL_DETECTIONS", _detections(i).encode()) for i in range(3)]
    events += [(T0 + 100_000 * i + 2, "TT_STRIKE_PLAN", _plan(i).encode()) for i in range(N_PLAN)]
    events += [(T0 + 4, "SOMEONE_ELSE", b"\x01\x02\x03")]
    events.sort()
    path = tmp_path / "known.lcmlog"
    log = lcm.EventLog(str(path), "w")
    for utime, channel, data in events:
        log.write_event(utime, channel, data)
    log.close()
    return path, events


def test_read_channel_arrays_exact(log_path):
    path, _ = log_path
    d = logs.read_channel(path, "TT_BALL_TRUTH")
    balls = [_ball(i) for i in range(N_BALL)]
    assert d["pos"].shape == (N_BALL, 3) and d["pos"].dtype == np.float64
    np.testing.assert_array_equal(d["pos"], [b.pos for b in balls])
    np.testing.assert_array_equal(d["spin"], [b.spin for b in balls])
    np.testing.assert_array_equal(d["utime"], [b.utime for b in balls])
    np.testing.assert_array_equal(d["log_utime"], T0 + BALL_DT * np.arange(N_BALL))
    assert d["in_play"].dtype == bool
    np.testing.assert_array_equal(d["in_play"], [b.in_play for b in balls])
    np.testing.assert_array_equal(d["last_contact"], [b.last_contact for b in balls])
    np.testing.assert_array_equal(d["k_drag"], [b.k_drag for b in balls])

    r = logs.read_channel(path, "TT_ROBOT_STATE")
    assert r["q"].shape == (N_ROBOT, 7)
    np.testing.assert_array_equal(r["torque"], [_robot(i).torque for i in range(N_ROBOT)])
    np.testing.assert_array_equal(r["fault_flags"].nonzero()[0], [5])


def test_read_channel_ragged_and_strings(log_path):
    path, _ = log_path
    d = logs.read_channel(path, "TT_BALL_DETECTIONS")
    assert d["u"].dtype == object and d["u"].shape == (3,)
    for i in range(3):
        np.testing.assert_array_equal(d["u"][i], [100.0 + k for k in range(i)])
    np.testing.assert_array_equal(d["n"], [0, 1, 2])

    p = logs.read_channel(path, "TT_STRIKE_PLAN")
    assert list(p["reason"]) == ["", "", "joint 4 over limit"]
    np.testing.assert_array_equal(p["safe"], [True, True, False])
    np.testing.assert_array_equal(p["preparation_pose"], [-1, 0, 1])
    assert p["hit_pos"].shape == (N_PLAN, 3)


def test_read_channel_absent_and_unknown(log_path):
    path, _ = log_path
    d = logs.read_channel(path, "TT_BALL_STATE")  # a ttbot channel with no events
    assert d["pos"].shape == (0, 3) and d["cov"].shape == (0, 36) and d["log_utime"].shape == (0,)
    with pytest.raises(KeyError, match="SOMEONE_ELSE: not a ttbot channel"):
        logs.read_channel(path, "SOMEONE_ELSE")


def test_log_info_counts_and_rates(log_path):
    path, events = log_path
    info = logs.log_info(path)
    ch = info["channels"]
    assert info["total"] == len(events) == N_BALL + N_ROBOT + 3 + N_PLAN + 1
    assert ch["TT_BALL_TRUTH"]["count"] == N_BALL and ch["TT_BALL_TRUTH"]["type"] == "ball_truth_t"
    assert ch["TT_BALL_TRUTH"]["rate_hz"] == pytest.approx(200.0, rel=1e-12)
    assert ch["TT_ROBOT_STATE"]["rate_hz"] == pytest.approx(500.0, rel=1e-12)
    assert ch["TT_ROBOT_STATE"]["first_utime"] == T0 + 1
    assert ch["TT_ROBOT_STATE"]["last_utime"] == T0 + (N_ROBOT - 1) * ROBOT_DT + 1
    assert ch["SOMEONE_ELSE"] == {"type": None, "count": 1, "first_utime": T0 + 4,
                                  "last_utime": T0 + 4, "rate_hz": None}
    assert info["first_utime"] == T0
    assert info["span_s"] == pytest.approx((N_ROBOT - 1) * ROBOT_DT * 1e-6 + 1e-6)
    assert info["error"] is None
    json.dumps(info)  # `ttbot log info --json` writes it


def _truncate(src, dst, cut):
    shutil.copy(src, dst)
    with open(dst, "r+b") as f:
        f.truncate(dst.stat().st_size - cut)


def test_truncated_log_is_a_clear_error_and_keeps_earlier_events(log_path, tmp_path):
    path, events = log_path
    last_utime, last_channel, last_data = events[-1]
    last_start = path.stat().st_size - (28 + len(last_channel) + len(last_data))
    bad = tmp_path / "cut.lcmlog"
    _truncate(path, bad, 10)

    with pytest.raises(logs.LogCorruptError) as err:
        logs.read_channel(bad, last_channel)
    assert err.value.offset == last_start
    assert str(bad) in str(err.value) and f"byte offset {last_start}" in str(err.value)
    assert "truncated" in str(err.value)

    with pytest.warns(UserWarning, match="truncated"):
        kept = logs.read_channel(bad, last_channel, strict=False)
    full = logs.read_channel(path, last_channel)
    assert len(kept["log_utime"]) == len(full["log_utime"]) - 1
    np.testing.assert_array_equal(kept["q"], full["q"][:-1])

    with pytest.raises(logs.LogCorruptError):
        logs.log_info(bad)
    info = logs.log_info(bad, strict=False)
    assert info["total"] == len(events) - 1
    assert f"byte offset {last_start}" in info["error"]


def test_truncated_header_and_not_a_log(tmp_path, log_path):
    path, events = log_path
    bad = tmp_path / "cut_header.lcmlog"
    _, last_channel, last_data = events[-1]
    _truncate(path, bad, 28 + len(last_channel) + len(last_data) - 5)  # 5 bytes of a header
    with pytest.raises(logs.LogCorruptError, match="truncated event header"):
        logs.log_info(bad)

    junk = tmp_path / "junk.lcmlog"
    junk.write_bytes(b"this is not an LCM log, just text\n")
    with pytest.raises(logs.LogCorruptError, match="byte offset 0: not an LCM event log"):
        logs.log_info(junk)
    with pytest.raises(FileNotFoundError, match="missing.lcmlog"):
        logs.log_info(tmp_path / "missing.lcmlog")


def test_cli_log_info(log_path, tmp_path, capsys):
    path, events = log_path
    out_json = tmp_path / "info.json"
    assert cli.main(["log", "info", str(path), "--json", str(out_json)]) == 0
    text = capsys.readouterr().out
    assert "TT_ROBOT_STATE" in text and "500.0" in text
    assert json.loads(out_json.read_text())["total"] == len(events)

    bad = tmp_path / "cut.lcmlog"
    _truncate(path, bad, 3)
    assert cli.main(["log", "info", str(bad)]) == 1
    assert "ERROR" in capsys.readouterr().out
