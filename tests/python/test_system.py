"""The whole of ttbot-rt: determinism, configuration errors, the closed loop, ball truth,
loop statistics, shutdown (signals and TT_CONTROL) and the in-process face (_core.run_system).

Every number is checked against physics or an independent reference: the flight ODE integrated
by SciPy, a NumPy DH forward kinematics written from shared/PHYSICS.md, tick counts computed from
the task rates, the configuration limits. Runs use the fast clock for a few simulated seconds
(ttbot-rt does ~x80-x180 real time), except the shutdown tests, which need the wall clock.
"""

import json
import math
import re
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import lcm
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ttbot import _core, logs, msgs, netns, paths
from test_netns import _child_env
from test_wam_kinematics import reference_frames

MEMQ = "memq://"
SEED = 7
TRUTH = "TT_BALL_TRUTH"
STATS = "TT_LOOP_STATS"
CONTACT_NONE, CONTACT_TABLE = 0, 1
# Executive tasks in their tie-break order (cpp/rt/system.h).
TASKS = ["control", "ball_cameras", "racket_cameras", "stats", "physics"]


# --- helpers ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def config_path():
    return paths.default_config()


@pytest.fixture(scope="module")
def config(config_path):
    return _core.load_config(str(config_path))


def run_fast(rt, config_path, out_dir, name, duration, seed=SEED, extra=(), timeout=60):
    """Runs ttbot-rt on the fast clock over memq://; returns (log, summary dict, stdout)."""
    log, summary = Path(out_dir) / f"{name}.lcmlog", Path(out_dir) / f"{name}.summary.json"
    cmd = [str(rt), "--config", str(config_path), "--clock", "fast", "--duration", str(duration),
           "--seed", str(seed), "--lcm-url", MEMQ, "--log", str(log), "--summary", str(summary),
           *extra]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    assert res.returncode == 0, f"{' '.join(cmd)}\n{res.stderr}"
    return log, json.loads(summary.read_text()), res.stdout


def raw_events(path):
    """Every event of an LCM log as (eventnum, timestamp, channel, data), read with lcm.EventLog."""
    log = lcm.EventLog(str(path), "r")
    out = []
    try:
        while True:
            e = log.read_next_event()
            if e is None:
                return out
            out.append((e.eventnum, e.timestamp, e.channel, bytes(e.data)))
    finally:
        log.close()


def truth_events(path):
    return [(t, d) for _, t, c, d in raw_events(path) if c == TRUTH]


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def pose(position, rpy):
    """4x4 pose with R = Rz(yaw) Ry(pitch) Rx(roll) (the config's convention)."""
    t = np.eye(4)
    t[:3, :3] = rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0])
    t[:3, 3] = position
    return t


def flight_rhs(k_drag, k_magnus, spin, g=9.81):
    """The flight ODE of shared/PHYSICS.md: p' = v, v' = -g e_z - k_D |v| v + k_M (w x v)."""
    spin = np.asarray(spin, dtype=float)

    def f(_, y):
        v = y[3:]
        a = -k_drag * np.linalg.norm(v) * v + k_magnus * np.cross(spin, v)
        a[2] -= g
        return np.concatenate([v, a])
    return f


def start_in_namespace(ns, cmd):
    """Starts ttbot-rt in `ns` (it must print status lines) and returns once it is in its loop,
    i.e. after its first status line: its TT_CONTROL subscription exists by then."""
    proc = ns.popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stderr], [], [], 0.2)
        if ready:
            line = proc.stderr.readline()
            if line.startswith("[ttbot-rt] sim"):
                return proc
            if not line and proc.poll() is not None:
                break
    proc.kill()
    out, err = proc.communicate()
    pytest.fail(f"ttbot-rt did not start in {ns.name}: rc={proc.returncode}\n{out}\n{err}")


# Publishes control_command_t commands (argv[2:], by name) on TT_CONTROL, 0.2 s apart.
COMMANDER = r"""
import sys, time
import lcm
from ttbot import auth, msgs
lc = lcm.LCM(sys.argv[1])
for i, name in enumerate(sys.argv[2:]):
    if i:
        time.sleep(0.2)
    m = msgs.control_command_t()
    m.utime = int(time.time() * 1e6)
    m.command = getattr(msgs.control_command_t, name)
    auth.publish(lc, "TT_CONTROL", m.encode())  # signed: SHUTDOWN must be
"""


def send_commands(ns, *names):
    res = ns.run([sys.executable, "-c", COMMANDER, netns.UDPM_URL, *names], capture_output=True,
                 text=True, env=_child_env(), timeout=30)
    assert res.returncode == 0, res.stderr
    return time.monotonic()


needs_netns = pytest.mark.usefixtures("netns_required")  # conftest.py: fails when unavailable


# --- one shared 5 s run (hold, torque limits, FK, ball truth, loop statistics) -------------

RUN_S = 5.0


@pytest.fixture(scope="module")
def run5(rt, config_path, tmp_path_factory):
    return run_fast(rt, config_path, tmp_path_factory.mktemp("run5"), "run5", RUN_S)


# --- 1. determinism -------------------------------------------------------------------------

def test_fast_clock_is_deterministic_per_seed(rt, config_path, config, tmp_path):
    a, _, _ = run_fast(rt, config_path, tmp_path, "a", 4, seed=SEED)
    b, _, _ = run_fast(rt, config_path, tmp_path, "b", 4, seed=SEED)
    c, _, _ = run_fast(rt, config_path, tmp_path, "c", 4, seed=SEED + 1)
    ta, tb, tc = truth_events(a), truth_events(b), truth_events(c)

    assert len(ta) == 4 * 200
    # The window holds serves (launcher: first at 1 s, then every 2 s): flights 0 -> 1 -> 2.
    flights = logs.read_channel(a, TRUTH)["flight_id"]
    assert set(flights) == {0, 1, 2}, set(flights)
    assert ta == tb, "same seed: TT_BALL_TRUTH timestamps and payloads must be byte-identical"
    differ = sum(x != y for x, y in zip(ta, tc))
    assert [t for t, _ in ta] == [t for t, _ in tc]
    assert differ == len(ta), f"another seed: only {differ}/{len(ta)} truth payloads differ"

    # Whole log. Every event but TT_LOOP_STATS is byte-identical (eventnum, utime stamp,
    # channel, payload). TT_LOOP_STATS carries wall-clock measurements (wall_time_s,
    # exec_time_*), which no seed can fix, so the files as a whole cannot be equal; its other
    # fields are deterministic and must agree.
    ea, eb = raw_events(a), raw_events(b)
    assert [e[:3] for e in ea] == [e[:3] for e in eb], "event order, stamps or channels differ"
    bad = [e[0] for e, f in zip(ea, eb) if e[2] != STATS and e[3] != f[3]]
    assert bad == [], f"{len(bad)} non-stats events differ, first eventnum {bad[:5]}"
    stats_differ = 0
    for e, f in zip(ea, eb):
        if e[2] != STATS:
            continue
        sa, sb = msgs.loop_stats_t.decode(e[3]), msgs.loop_stats_t.decode(f[3])
        stats_differ += e[3] != f[3]
        for field in ("utime", "sim_time_s", "clock_mode", "n_tasks", "name", "rate_hz", "ticks",
                      "period_error_mean_ms", "period_error_p99_ms", "period_error_max_ms",
                      "missed", "dropped_messages"):
            assert getattr(sa, field) == getattr(sb, field), field
    print(f"\n[determinism] {len(ta)} truth events identical for seed {SEED}, "
          f"{differ}/{len(tc)} differ for seed {SEED + 1}; whole log: {len(ea)} events, all "
          f"non-stats identical, {stats_differ}/{sum(e[2] == STATS for e in ea)} TT_LOOP_STATS "
          f"payloads differ (wall-clock fields only); files identical: "
          f"{a.read_bytes() == b.read_bytes()}")


# --- 2. configuration errors ------------------------------------------------------------------

BAD_CONFIGS = [
    # (id, YAML text, dotted key, words of the reason)
    ("unknown_nested_key", "world: {ball: {nominal: {k_dragg: 1}}}\n",
     "world.ball.nominal.k_dragg", "unknown key"),
    ("wrong_type", "world: {ball: {nominal: {k_drag: fast}}}\n",
     "world.ball.nominal.k_drag", "'fast' is not a number"),
    ("out_of_range", "world: {ball: {nominal: {k_drag: 7}}}\n",
     "world.ball.nominal.k_drag", "7 is out of range [0, 1]"),
    ("bad_clock", "executive: {clock: slow}\n",
     "executive.clock", "'slow' is not one of {realtime, fast}"),
    ("not_an_integer", "executive: {seed: 1.5}\n", "executive.seed", "is not an integer"),
    ("list_length", "world: {wam: {torque_limit: [60, 60, 45]}}\n",
     "world.wam.torque_limit", "expected a list of 7 values"),
    ("list_element", "world: {wam: {torque_limit: [60, 60, -45, 30, 10, 10, 10]}}\n",
     "world.wam.torque_limit[2]", "out of range"),
    ("mapping_expected", "world: {launcher: 3}\n", "world.launcher", "expected a mapping"),
]


@pytest.mark.parametrize("text,key,reason", [c[1:] for c in BAD_CONFIGS],
                         ids=[c[0] for c in BAD_CONFIGS])
def test_bad_config_names_file_and_key(rt, tmp_path, text, key, reason):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    res = subprocess.run([str(rt), "--config", str(path), "--clock", "fast", "--duration", "0.1",
                          "--lcm-url", MEMQ], capture_output=True, text=True, timeout=30)
    assert res.returncode == 2, res.stderr
    want = f"{path}: {key}: "
    assert want in res.stderr and reason in res.stderr, res.stderr
    # The extension loads through the same code and says the same.
    with pytest.raises(_core.ConfigError) as err:
        _core.load_config(str(path))
    assert isinstance(err.value, ValueError)
    assert res.stderr.strip() == f"ttbot-rt: configuration error: {err.value}"


def test_yaml_syntax_error_and_missing_file_name_the_file(rt, tmp_path):
    bad = tmp_path / "syntax.yaml"
    bad.write_text("executive: {clock: fast\n")
    missing = tmp_path / "no_such.yaml"
    for path, reason in ((bad, "YAML syntax error"), (missing, "cannot open the file")):
        res = subprocess.run([str(rt), "--config", str(path), "--lcm-url", MEMQ],
                             capture_output=True, text=True, timeout=30)
        assert res.returncode == 2, res.stderr
        assert f"{path}: {reason}" in res.stderr, res.stderr
        with pytest.raises(_core.ConfigError, match=reason) as err:
            _core.load_config(str(path))
        assert str(path) in str(err.value)
        assert res.stderr.strip() == f"ttbot-rt: configuration error: {err.value}"


def test_overrides_text_errors_name_the_source_and_key():
    with pytest.raises(_core.ConfigError, match=r"^<overrides>: executive\.clock: 'slow' is not one of"):
        _core.load_config("", "executive: {clock: slow}")


@pytest.mark.parametrize("args,message", [
    (["--clock", "slow"], "command line: executive.clock: 'slow' is not one of {realtime, fast}"),
    (["--duration", "abc"], "--duration expects a number, got 'abc'"),
    (["--seed", "x7"], "--seed expects an integer, got 'x7'"),
    (["--seed", "7.5"], "--seed expects an integer, got '7.5'"),
    (["--duration", "-1"], "command line: executive.duration_s: -1 is out of range"),
    (["--seed", "-3"], "command line: executive.seed: -3 is out of range"),
    (["--duration"], "--duration needs a value"),
    (["--bogus"], "unknown argument '--bogus'"),
], ids=["clock", "duration_nan", "seed_nan", "seed_fraction", "duration_negative", "seed_negative",
        "missing_value", "unknown_flag"])
def test_bad_command_line_exits_2_with_a_message(rt, config_path, args, message):
    cmd = [str(rt), "--config", str(config_path), "--lcm-url", MEMQ, "--clock", "fast",
           "--duration", "0.1", *args]
    # A bad value that is ignored instead of rejected may leave a run without end.
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=10)
    assert res.returncode == 2, f"{args}: rc {res.returncode}\n{res.stdout}{res.stderr}"
    assert message in res.stderr, res.stderr


def test_command_line_duration_keeps_its_precision(rt, config_path, tmp_path):
    # 1.0000004 s: the physics task releases 1001 ticks (k * 1 ms < 1.0000004 s for k <= 1000).
    _, summary, _ = run_fast(rt, config_path, tmp_path, "precise", "1.0000004")
    assert summary["tasks"]["physics"]["ticks"] == 1001
    assert summary["sim_time_s"] == pytest.approx(1.001, abs=1e-12)
    # 1e-7 s is a run of one physics tick, not 0 (= until stopped).
    _, summary, _ = run_fast(rt, config_path, tmp_path, "tiny", "1e-7", timeout=10)
    assert summary["tasks"]["physics"]["ticks"] == 1


# Invariants across fields (Check() of a struct) are checked when the file is loaded and name
# the struct's path and the field.
@pytest.mark.parametrize("text,struct,field", [
    ("world: {launcher: {speed_spread: 7}}\n", "world.launcher", "speed_spread"),
    ("world: {wam: {awaiting_q: [3, 0, 0, 1, 0, 0, 0]}}\n", "world.wam", "awaiting_q[0]"),
], ids=["launcher_spread_above_mean", "awaiting_q_outside_limits"])
def test_cross_field_config_errors_name_file_and_key(rt, tmp_path, text, struct, field):
    path = tmp_path / "cross.yaml"
    path.write_text(text)
    res = subprocess.run([str(rt), "--config", str(path), "--clock", "fast", "--duration", "0.1",
                          "--lcm-url", MEMQ], capture_output=True, text=True, timeout=30)
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert f"{path}: {struct}: {field}" in res.stderr, res.stderr
    with pytest.raises(_core.ConfigError, match=re.escape(f"{path}: {struct}: {field}")):
        _core.load_config(str(path))


# --- 3. hold pose, torque limits and racket forward kinematics in the closed loop -------------

def test_closed_loop_holds_pose_within_torque_limits_and_racket_is_dh_fk(run5, config):
    log, summary, _ = run5
    st = logs.read_channel(log, "TT_ROBOT_STATE")
    wam = config["world"]["wam"]
    n = len(st["utime"])
    assert n == int(RUN_S * 500)
    assert np.array_equal(st["utime"], np.arange(n) * 2000)

    limit = np.asarray(wam["torque_limit"])
    ratio = np.abs(st["torque"]) / limit
    assert ratio.max() <= 1.0 + 1e-12, f"torque above its limit: {ratio.max()}"
    assert summary["world"]["max_torque_ratio"] == pytest.approx(ratio.max(), rel=1e-7)
    # The arm strikes at the serves; between them it holds the awaiting pose.
    awaiting = st["phase"] == msgs.robot_state_t.PHASE_AWAITING
    assert awaiting[:250].all() and awaiting.mean() > 0.2
    assert (st["phase"] == msgs.robot_state_t.PHASE_HITTING).any(), "no stroke in 5 s of serves"
    q_des = np.asarray(wam["awaiting_q"])
    assert np.array_equal(st["q_des"][awaiting], np.broadcast_to(q_des, st["q"][awaiting].shape))
    hold = np.abs(st["q"][:250] - st["q_des"][:250]).max()
    assert hold <= 1e-2
    # Holding takes real torque (gravity): a loop that sent none would let the arm fall.
    assert ratio.max() > 0.1

    base = pose(wam["base_position"], wam["base_rpy"])
    tool = pose(wam["racket_offset"], wam["racket_rpy"])
    pos_err = normal_err = 0.0
    for q, p, nrm in zip(st["q"], st["racket_pos"], st["racket_normal"]):
        t = reference_frames(q, base)[-1] @ tool
        pos_err = max(pos_err, np.abs(t[:3, 3] - p).max())
        normal_err = max(normal_err, np.abs(t[:3, 2] - nrm).max())
    assert pos_err <= 1e-9 and normal_err <= 1e-9, (pos_err, normal_err)

    # TT_ROBOT_RACKET (the simulator's truth: MuJoCo's racket site) agrees with the robot's own FK
    # in TT_ROBOT_STATE at the same instants, to rounding.
    rr = logs.read_channel(log, "TT_ROBOT_RACKET")
    assert np.array_equal(rr["utime"], st["utime"])
    assert np.abs(rr["center"] - st["racket_pos"]).max() <= 1e-12
    print(f"\n[hold] {n} ticks: max |q - q_des| = {hold:.3e} rad, max |tau|/limit = "
          f"{ratio.max():.3f} (saturated ticks {int(np.count_nonzero(st['fault_flags'] & 1))}), "
          f"racket FK error {pos_err:.2e} m, normal error {normal_err:.2e}")


# --- 4. ball truth is physics ---------------------------------------------------------------

def test_ball_truth_obeys_the_flight_ode_bounces_on_the_robot_half_and_counts_flights(run5, config):
    log, summary, _ = run5
    b = logs.read_channel(log, TRUTH)
    t = b["utime"] * 1e-6
    launcher, table = config["world"]["launcher"], config["world"]["table"]
    radius = config["world"]["ball"]["nominal"]["radius"]
    assert np.array_equal(b["utime"], np.arange(len(t)) * 5000)

    # flight_id increments by one at each serve time and nowhere else.
    serves = launcher["first_serve_time"] + launcher["serve_interval"] * np.arange(10)
    serves = serves[serves < RUN_S]
    jumps = np.flatnonzero(np.diff(b["flight_id"])) + 1
    assert np.allclose(t[jumps], serves, atol=1e-9), (t[jumps], serves)
    assert np.all(np.diff(b["flight_id"])[jumps - 1] == 1)
    assert b["flight_id"][0] == 0 and b["flight_id"][-1] == len(serves)
    assert summary["world"]["flights"] >= len(serves)

    worst, worst_v, span = 0.0, 0.0, []
    for k, i0 in enumerate(jumps, start=1):
        idx = np.flatnonzero(b["flight_id"] == k)
        assert idx[0] == i0 and b["in_play"][i0] and b["last_contact"][i0] == CONTACT_NONE
        free = idx[: np.argmax(b["last_contact"][idx] != CONTACT_NONE)]
        assert t[free[-1]] - t[i0] >= 0.2, "less than 0.2 s of free flight before the first contact"
        # The message's own coefficients and spin hold over the whole flight.
        for f in ("k_drag", "k_magnus"):
            assert np.all(b[f][idx] == b[f][i0])
        assert np.all(b["spin"][free] == b["spin"][i0])
        kd, km = b["k_drag"][i0], b["k_magnus"][i0]
        assert kd != config["world"]["ball"]["nominal"]["k_drag"], "coefficients are drawn per serve"

        # Integrate from the first in-flight sample; compare every later contact-free sample.
        rhs = flight_rhs(kd, km, b["spin"][i0])
        y0 = np.concatenate([b["pos"][i0], b["vel"][i0]])
        surface = table["height"] + radius

        def hits_table(_, y):
            return y[2] - surface
        hits_table.terminal, hits_table.direction = True, -1
        sol = solve_ivp(rhs, (t[i0], t[i0] + 2.0), y0, method="DOP853", rtol=1e-12, atol=1e-12,
                        dense_output=True, events=hits_table)
        ref = sol.sol(t[free]).T
        worst = max(worst, np.abs(ref[:, :3] - b["pos"][free]).max())
        worst_v = max(worst_v, np.abs(ref[:, 3:] - b["vel"][free]).max())
        span.append(t[free[-1]] - t[i0])

        # The first contact is the table, on the robot's half, when the ODE says the ball
        # reaches the table top: between the last free sample and the first contact sample.
        first = free[-1] + 1
        assert b["last_contact"][first] == CONTACT_TABLE
        t_hit = sol.t_events[0][0]
        x_hit, y_hit = sol.y_events[0][0][:2]
        assert t[free[-1]] < t_hit <= t[first] + 1e-9, (t[free[-1]], t_hit, t[first])
        assert -table["length"] / 2 < x_hit < 0 and abs(y_hit) < table["width"] / 2, (x_hit, y_hit)
        assert b["pos"][free[-1], 0] < 0  # already over the robot's half before the bounce
        assert b["vel"][first, 2] > 0  # and rising after it
    assert worst <= 1e-6, f"ball truth departs from the flight ODE by {worst} m"
    print(f"\n[ball] {len(jumps)} flights, free flight {min(span):.3f}-{max(span):.3f} s checked: "
          f"max |p - p_ode| = {worst:.2e} m, max |v - v_ode| = {worst_v:.2e} m/s; "
          f"first bounce at x = {x_hit:.3f} m (last flight)")


# --- 5. loop statistics ------------------------------------------------------------------------

def expected_ticks(rate_hz, duration_s):
    """Releases round(k 1e9 / f) ns with k >= 0 that fall before the end: ceil(f T), exact for
    rates dividing 1 s (f T integral)."""
    end = round(duration_s * 1e9)
    k = math.ceil(rate_hz * duration_s) + 1
    while k > 0 and round((k - 1) * 1e9 / rate_hz) >= end:
        k -= 1
    return k


def check_loop_stats(log, summary, duration, config):
    ex = config["executive"]
    rates = {"control": ex["control_hz"], "ball_cameras": ex["ball_camera_hz"],
             "racket_cameras": ex["racket_camera_hz"], "stats": ex["stats_hz"],
             "physics": ex["physics_hz"]}
    want = {name: expected_ticks(r, duration) for name, r in rates.items()}
    # Independent of the helper: rates that divide 1 s give duration x rate exactly, and the
    # 60 Hz task ceil(60 T).
    for name in ("control", "ball_cameras", "physics"):
        if float(duration * rates[name]).is_integer():
            assert want[name] == int(duration * rates[name])
    assert want["racket_cameras"] == math.ceil(60 * duration - 1e-9)

    assert set(summary) >= {"sim_time_s", "wall_time_s", "tasks", "messages"}
    assert summary["sim_time_s"] == pytest.approx(duration, abs=1e-9)
    assert summary["wall_time_s"] > 0
    assert list(summary["tasks"]) == TASKS
    for name, task in summary["tasks"].items():
        assert set(task) >= {"rate_hz", "ticks", "period_error_p99_ms", "period_error_max_ms", "missed"}
        assert task["rate_hz"] == rates[name]
        assert task["ticks"] == want[name], (name, task["ticks"], want[name])
        # The fast clock jumps to every release: no lateness, no miss.
        assert task["missed"] == 0 and task["period_error_p99_ms"] == 0 and task["period_error_max_ms"] == 0
    assert summary["messages"]["dropped"] == 0

    st = logs.read_channel(log, STATS)
    # One message per stats tick plus the final totals.
    assert len(st["utime"]) == want["stats"] + 1
    assert np.all(st["clock_mode"] == msgs.loop_stats_t.CLOCK_MODE_FAST)
    assert np.all(st["dropped_messages"] == 0)
    for i in range(len(st["utime"])):
        names = list(st["name"][i])
        assert names == TASKS
        ticks = dict(zip(names, st["ticks"][i]))
        assert list(st["missed"][i]) == [0] * len(TASKS)
        if i == len(st["utime"]) - 1:  # the last message holds the totals of the summary
            assert ticks == {n: t["ticks"] for n, t in summary["tasks"].items()}
            assert st["sim_time_s"][i] == pytest.approx(summary["sim_time_s"], abs=1e-12)
            continue
        # A periodic message at t = i s (stats at 1 Hz) is published by the stats tick at t:
        # control, ball and racket cameras have run their tick at t (they come first), the
        # stats task counts its own tick after it, physics still has its tick at t to run.
        t = st["utime"][i] * 1e-6
        assert t == pytest.approx(i / rates["stats"], abs=1e-9)
        assert st["sim_time_s"][i] == pytest.approx(t, abs=1e-12)
        for name in ("control", "ball_cameras", "racket_cameras"):
            assert ticks[name] == expected_ticks(rates[name], t) + 1, (i, name)
        assert ticks["stats"] == i
        assert ticks["physics"] == expected_ticks(rates["physics"], t)

    # Every message published is in the log, none dropped, per channel as many as ticks say.
    info = logs.log_info(log)
    assert info["total"] == summary["messages"]["published"]
    per_channel = {ch: c["count"] for ch, c in info["channels"].items()}
    # One plan per replan (at most one per ball state), one result per judged stroke.
    plans = per_channel.pop("TT_STRIKE_PLAN", 0)
    results = per_channel.pop("TT_STROKE_RESULT", 0)
    assert 0 < plans <= per_channel["TT_BALL_STATE"]  # (popped below)
    assert results == summary["strokes"]["judged"]
    # Perception: every ball camera's delivered frame has its candidates (a few frames drop),
    # a 3-D point and a filtered state come with (nearly) every frame set while the ball is in
    # play; a state may outlive the ball by the filter's lost_timeout (20 frames) per flight.
    in_play = int(np.count_nonzero(logs.read_channel(log, TRUTH)["in_play"]))
    flights = int(summary["world"]["flights"])
    detections = per_channel.pop("TT_BALL_DETECTIONS")
    points = per_channel.pop("TT_BALL_POSITION")
    states = per_channel.pop("TT_BALL_STATE")
    assert 0.98 * 4 * want["ball_cameras"] <= detections <= 4 * want["ball_cameras"]
    assert 0.97 * in_play <= points <= in_play + 1
    # (the first state of a flight comes with its init_points-th point)
    assert 0.97 * in_play - 4 * flights <= states <= in_play + 20 * flights
    # The racket estimate of each frame set comes one racket tick later (none for the last one).
    # Decision steps: from each incoming ball's first state until the fixed policy moves.
    assert per_channel.pop("TT_DECISION") > 0
    rackets = per_channel.pop("TT_OPPONENT_RACKET")
    assert 0.98 * want["racket_cameras"] - 1 <= rackets <= want["racket_cameras"] - 1
    assert per_channel == {
        "TT_ROBOT_STATE": want["control"], "TT_ROBOT_RACKET": want["control"], "TT_ROBOT_COMMAND": want["control"],
        TRUTH: want["ball_cameras"],
        "TT_OPPONENT_RACKET_TRUTH": want["racket_cameras"], STATS: want["stats"] + 1}
    return want


def test_loop_statistics_match_the_task_rates(run5, config, rt, config_path, tmp_path):
    log, summary, stdout = run5
    want = check_loop_stats(log, summary, RUN_S, config)
    assert want == {"control": 2500, "ball_cameras": 1000, "racket_cameras": 300, "stats": 5,
                    "physics": 5000}
    assert f"{RUN_S:.3f} s simulated" in stdout and "0 dropped" in stdout
    # A duration that no rate divides: 1.23 s -> racket cameras ceil(73.8) = 74, stats 2.
    log2, summary2, _ = run_fast(rt, config_path, tmp_path, "odd", 1.23)
    want2 = check_loop_stats(log2, summary2, 1.23, config)
    assert want2 == {"control": 615, "ball_cameras": 246, "racket_cameras": 74, "stats": 2,
                     "physics": 1230}
    print(f"\n[stats] T = {RUN_S} s: {want}, {summary['messages']['published']} messages, 0 dropped, "
          f"x{summary['realtime_factor']:.0f} real time; T = 1.23 s: {want2}")


# --- 6. clean shutdown ------------------------------------------------------------------------

def check_complete_log(log):
    """Readable to the end (strict reader: no truncated or corrupt event), ends with totals."""
    events = list(logs.iter_events(log, strict=True))
    assert events, "empty log"
    last = events[-1][1]
    assert last.channel == STATS, f"log ends with {last.channel}"
    return msgs.loop_stats_t.decode(last.data)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_stops_realtime_run_cleanly(rt, config_path, tmp_path, sig):
    log, summary = tmp_path / "rt.lcmlog", tmp_path / "rt.summary.json"
    cmd = [str(rt), "--config", str(config_path), "--clock", "realtime", "--duration", "0",
           "--lcm-url", MEMQ, "--log", str(log), "--summary", str(summary)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # The loop has started once the log holds its first events (a loaded host can take more
        # than a second to get there); then it runs 1 s of wall clock before the signal.
        deadline = time.monotonic() + 30
        while not (log.exists() and log.stat().st_size > 0) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(1.0)
        assert proc.poll() is None, "ttbot-rt ended on its own"
        sent = time.monotonic()
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=2.0)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, err
    assert out.startswith("ttbot-rt: realtime clock,") and "physics" in out, out
    s = json.loads(summary.read_text())
    # It ran on the wall clock until the signal (1 s after its first events) and stopped at it.
    assert s["clock"] == "realtime" and 0.9 < s["sim_time_s"] < 1.0 + took + 1.0, (s["sim_time_s"], took)
    final = check_complete_log(log)
    assert final.sim_time_s == pytest.approx(s["sim_time_s"], abs=1e-9)
    assert dict(zip(final.name, final.ticks)) == {n: t["ticks"] for n, t in s["tasks"].items()}
    assert logs.log_info(log)["total"] == s["messages"]["published"]
    print(f"\n[{sig.name}] exit 0 after {took:.3f} s, {s['sim_time_s']:.3f} s simulated, "
          f"{s['messages']['published']} messages logged, {s['messages']['dropped']} dropped, "
          f"missed {[t['missed'] for t in s['tasks'].values()]}")


@needs_netns
def test_shutdown_command_over_udpm_stops_ttbot_rt(rt, config_path, tmp_path):
    log = tmp_path / "rt.lcmlog"
    cmd = [str(rt), "--config", str(config_path), "--clock", "realtime", "--duration", "0",
           "--lcm-url", netns.UDPM_URL, "--log", str(log), "--status-interval", "0.1"]
    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, cmd)
        try:
            sent = send_commands(ns, "SHUTDOWN")
            out, err = proc.communicate(timeout=2.0)
            took = time.monotonic() - sent
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0, err
    assert out.startswith("ttbot-rt: realtime clock,"), out
    check_complete_log(log)
    assert took < 1.0, f"ttbot-rt took {took:.2f} s to stop after SHUTDOWN"
    print(f"\n[SHUTDOWN] exit 0 {took:.3f} s after the command was sent")


@needs_netns
def test_serve_command_starts_a_flight_before_the_launcher(rt, config_path, config, tmp_path):
    first_serve = 100.0
    override = tmp_path / "late_launcher.yaml"
    override.write_text(f"world:\n  launcher:\n    first_serve_time: {first_serve}\n")
    log = tmp_path / "rt.lcmlog"
    cmd = [str(rt), "--config", str(override), "--clock", "realtime", "--duration", "0",
           "--lcm-url", netns.UDPM_URL, "--log", str(log), "--status-interval", "0.1"]
    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, cmd)
        try:
            time.sleep(0.3)
            send_commands(ns, "SERVE")
            time.sleep(0.5)
            send_commands(ns, "SHUTDOWN")
            _, err = proc.communicate(timeout=2.0)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0, err
    check_complete_log(log)

    b = logs.read_channel(log, TRUTH)
    t = b["utime"] * 1e-6
    jumps = np.flatnonzero(np.diff(b["flight_id"])) + 1
    assert len(jumps) == 1 and b["flight_id"][0] == 0 and b["flight_id"][-1] == 1, \
        f"flight ids {sorted(set(b['flight_id']))}"
    i = jumps[0]
    assert 0.3 < t[i] < first_serve
    assert t[-1] - t[i] > 0.2, "the log must hold the served flight"
    assert b["in_play"][i] and b["last_contact"][i] == CONTACT_NONE
    # It is a launcher serve: the exit point and speed of the launcher's distributions (the
    # served ball has flown at most one camera period, 5 ms, when it is first seen).
    la = config["world"]["launcher"]
    margin = 0.005 * 7.0 + 1e-3
    assert np.all(np.abs(b["pos"][i] - la["position_mean"]) <= np.asarray(la["position_spread"]) + margin)
    speed = np.linalg.norm(b["vel"][i])
    assert la["speed_mean"] - la["speed_spread"] - 0.1 <= speed <= la["speed_mean"] + la["speed_spread"]
    print(f"\n[SERVE] flight 1 at t = {t[i]:.3f} s (launcher's first serve at {first_serve} s), "
          f"exit {np.round(b['pos'][i], 3)}, speed {speed:.2f} m/s")


# --- 7. in-process run --------------------------------------------------------------------

def test_in_process_run_equals_the_binary(rt, config_path, tmp_path):
    duration = 2
    binary_log, binary_summary, _ = run_fast(rt, config_path, tmp_path, "binary", duration)
    inproc_log = tmp_path / "inproc.lcmlog"
    overrides = (f"executive: {{clock: fast, duration_s: {duration}, seed: {SEED}}}\n"
                 f"lcm: {{url: \"{MEMQ}\"}}\n")
    summary = json.loads(_core.run_system(str(config_path), overrides, str(inproc_log)))

    a, b = truth_events(binary_log), truth_events(inproc_log)
    assert len(a) == duration * 200
    assert len({d for _, d in a}) > 200  # a moving ball (serve at 1 s), not a constant payload
    assert a == b, "in-process and binary runs differ in TT_BALL_TRUTH"
    ea, eb = raw_events(binary_log), raw_events(inproc_log)
    assert [e[:3] for e in ea] == [e[:3] for e in eb]
    assert all(e[3] == f[3] for e, f in zip(ea, eb) if e[2] != STATS)
    assert summary["seed"] == binary_summary["seed"] == SEED
    assert summary["world"] == binary_summary["world"]
    assert {n: t["ticks"] for n, t in summary["tasks"].items()} == \
        {n: t["ticks"] for n, t in binary_summary["tasks"].items()}
    print(f"\n[in-process] {len(a)} truth events and {len(ea)} log events identical to the binary's "
          f"(TT_LOOP_STATS compared by order only)")


def test_run_system_rejects_a_run_that_never_ends(config_path):
    with pytest.raises(ValueError, match="duration_s must be > 0"):
        _core.run_system(str(config_path), "executive: {clock: fast, duration_s: 0}\nlcm: {url: \"memq://\"}\n")


# --- the planner's ball state without perception: truth plus Gaussian noise -------------------

def test_ball_state_is_truth_plus_the_configured_noise(rt, config, tmp_path):
    # perception.ball_source truth_plus_noise: the striking issue's feed, kept for comparison runs.
    cfg = tmp_path / "truth_plus_noise.yaml"
    cfg.write_text("perception: {ball_source: truth_plus_noise}\n")
    log, _, _ = run_fast(rt, cfg, tmp_path, "tpn", RUN_S)
    truth = logs.read_channel(log, TRUTH)
    est = logs.read_channel(log, "TT_BALL_STATE")
    by_time = {int(u): i for i, u in enumerate(truth["utime"])}
    idx = np.array([by_time[int(u)] for u in est["utime"]])
    assert np.all(truth["in_play"][idx])
    assert np.array_equal(est["flight_id"], truth["flight_id"][idx])
    s = config["sensing"]
    for field, sigma in (("pos", s["ball_position_sigma"]), ("vel", s["ball_velocity_sigma"])):
        err = est[field] - truth[field][idx]
        n = err.size
        # Sample standard deviation within 4 standard errors of sigma, mean within 4 of 0.
        assert abs(err.std() / sigma - 1.0) < 4.0 / np.sqrt(2 * n), (field, err.std())
        assert np.all(np.abs(err.mean(axis=0)) < 4.0 * sigma / np.sqrt(len(idx))), field
    var = np.array([s["ball_position_sigma"] ** 2] * 3 + [s["ball_velocity_sigma"] ** 2] * 3)
    assert np.allclose(est["cov"].reshape(-1, 6, 6), np.diag(var))
