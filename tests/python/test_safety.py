"""The safety supervisor in ttbot-rt (control/safety_supervisor.h), end to end in a private network
namespace: a push on the arm (world.arm_push) while the launcher serves trips a joint-velocity
fault; the arm is at rest within 0.3 s without a torque above its limit, TT_FAULT says what,
which joint and the values, no plan is made while the fault holds (balls keep coming), a RESET
sent while the arm still moves is refused, and a RESET once it is at rest clears the fault: the
arm goes back to the awaiting pose and plans and returns resume."""

import subprocess
import sys
import time

import numpy as np
import pytest

from ttbot import _core, logs, netns, overrides, paths
from test_netns import _child_env
from test_system import start_in_namespace

needs_netns = pytest.mark.usefixtures("netns_required")
URL = netns.UDPM_URL
PUSH_AT = 5.0

# The operator: at the fault, RESET at once (the arm still moves: refused); 3 simulated seconds
# later RESET again (accepted). Prints what it did, with the robot's time.
OPERATOR = r"""
import sys, time
import lcm
from ttbot import auth, msgs
url = sys.argv[1]
lc = lcm.LCM(url)
state = {"fault": None, "now": 0, "sent": []}
def on_fault(ch, data):
    m = msgs.fault_t.decode(data)
    if m.active and state["fault"] is None:
        state["fault"] = m.fault_utime
def on_state(ch, data):
    state["now"] = msgs.robot_state_t.decode(data).utime
lc.subscribe("TT_FAULT", on_fault)
lc.subscribe("TT_ROBOT_STATE", on_state)
print("ready", flush=True)
def reset():
    c = msgs.control_command_t(); c.utime = state["now"]; c.command = msgs.control_command_t.RESET
    auth.publish(lc, "TT_CONTROL", c.encode()); state["sent"].append(state["now"])
    print("reset", state["now"], flush=True)
deadline = time.monotonic() + 120
while time.monotonic() < deadline:
    lc.handle_timeout(20)
    f = state["fault"]
    if f is None:
        continue
    if len(state["sent"]) == 0:
        reset()
    elif len(state["sent"]) == 1 and state["now"] >= f + 3_000_000:
        reset()
        break
"""


@pytest.fixture(scope="module")
def pushed_run(rt, netns_required, tmp_path_factory):
    d = tmp_path_factory.mktemp("safety")
    # No simulated operator: the fault holds until the test's own RESET.
    ov = {"executive": {"clock": "fast", "duration_s": 14.0, "seed": 4, "operator_reset_s": -1.0},
          "world": {"arm_push": {"at_s": PUSH_AT, "duration_s": 0.03, "joint": 4, "torque": 40.0}}}
    cfg = d / "push.yaml"
    cfg.write_text(_core.config_yaml(str(paths.default_config()), overrides.dump(ov)))
    log = d / "push.lcmlog"
    with netns.private_namespace() as ns:
        op = ns.popen([sys.executable, "-c", OPERATOR, URL], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                      text=True, env=_child_env())
        assert op.stdout.readline().strip() == "ready", op.stderr.read()
        proc = start_in_namespace(ns, [str(rt), "--config", str(cfg), "--lcm-url", URL, "--log", str(log),
                                       "--status-interval", "0.5"])
        _, err = proc.communicate(timeout=180)
        out_op, err_op = op.communicate(timeout=30)
    assert proc.returncode == 0, err
    return log, err, out_op, _core.load_config(str(cfg))


@needs_netns
def test_push_trips_a_velocity_fault_and_the_arm_stops_within_limits(pushed_run):
    log, err, out_op, config = pushed_run
    faults = logs.read_channel(log, "TT_FAULT")
    assert list(faults["active"]) == [True, False], faults
    assert faults["name"][0] == "joint_velocity" and faults["index"][0] == 4
    assert abs(faults["value"][0]) > faults["limit"][0] > 0
    t_fault = faults["fault_utime"][0] * 1e-6
    assert PUSH_AT <= t_fault < PUSH_AT + 0.05, "the fault comes with the push, not before"

    st = logs.read_channel(log, "TT_ROBOT_STATE")
    t = st["utime"] * 1e-6
    lim = np.asarray(config["world"]["wam"]["torque_limit"])
    assert (np.abs(st["torque"]) <= lim * (1 + 1e-9)).all(), "no command above the torque limits, ever"
    after = t >= t_fault
    rest_speed = config["safety"]["rest_speed"]
    at_rest = np.nonzero(after & (np.abs(st["qd"]) < rest_speed).all(axis=1))[0]
    assert len(at_rest), "the arm never came to rest"
    t_rest = t[at_rest[0]] - t_fault
    print(f"fault at {t_fault:.3f} s: {faults['name'][0]} joint {faults['index'][0]} "
          f"|qd| {abs(faults['value'][0]):.1f} > {faults['limit'][0]:.1f} rad/s; at rest {t_rest:.3f} s later")
    assert t_rest <= 0.3
    # Nothing trips in normal play before the push.
    assert not (st["fault_flags"][t < PUSH_AT] & 32).any()


@needs_netns
def test_plans_are_refused_until_a_reset_at_rest(pushed_run):
    log, err, out_op, config = pushed_run
    faults = logs.read_channel(log, "TT_FAULT")
    t_fault, t_clear = faults["fault_utime"][0] * 1e-6, faults["utime"][1] * 1e-6
    resets = [int(line.split()[1]) * 1e-6 for line in out_op.splitlines() if line.startswith("reset")]
    assert len(resets) == 2
    # The first RESET came while the arm still moved: refused, the fault stayed.
    assert "RESET refused" in err
    assert t_clear >= resets[1] - 0.01 and t_clear - t_fault >= 2.9

    plans = logs.read_channel(log, "TT_STRIKE_PLAN")
    tp = plans["utime"] * 1e-6
    assert not ((tp > t_fault) & (tp < t_clear)).any(), "a plan was made while the fault held"
    balls = logs.read_channel(log, "TT_BALL_STATE")
    tb = balls["utime"] * 1e-6
    assert ((tb > t_fault) & (tb < t_clear)).sum() > 100, "balls kept coming while faulted"
    st = logs.read_channel(log, "TT_ROBOT_STATE")
    t = st["utime"] * 1e-6
    held = (t > t_fault + 0.01) & (t < t_clear - 0.01)
    assert (st["fault_flags"][held] & 32).all() and (st["phase"][held] == 5).all()
    # After the reset: back to the awaiting pose, plans again, and balls returned.
    awaiting = np.asarray(config["world"]["wam"]["awaiting_q"])
    back = np.nonzero((t > t_clear) & (np.abs(st["q"] - awaiting).max(axis=1) < 0.02))[0]
    assert len(back), "the arm did not return to the awaiting pose after the reset"
    assert (tp > t_clear).sum() > 0
    results = logs.read_channel(log, "TT_STROKE_RESULT")
    tr = results["utime"] * 1e-6
    returned = results["hit"].astype(bool) & results["on_opponent_half"].astype(bool)
    assert returned[tr > t_clear + 0.5].sum() >= 1, "no ball returned after the reset"
