"""LCM over UDP multicast inside private network namespaces (ttbot.netns).

Every test needs to create namespaces (root or CAP_NET_ADMIN, and iproute2) and fails without:
multicast outside a private namespace is against the project's rules, so there is no fallback.
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import ttbot
from ttbot import _core, cli, logs, msgs, netns, paths

pytestmark = pytest.mark.usefixtures("netns_required")  # conftest.py: fails when unavailable

URL = netns.UDPM_URL

# Subscribes to every channel, decodes each message with its channel's type and, when stdin
# closes, prints per-channel counts, the first decoded message and any error as JSON.
SUBSCRIBER = r"""
import json, os, select, sys
import lcm
from ttbot import _core, msgs

lc = lcm.LCM(sys.argv[1])
may_go_back = json.loads(sys.argv[2]) if len(sys.argv) > 2 else {}  # channel: largest step back [us]
counts, first, last_utime, errors = {}, {}, {}, []

def on_message(channel, data):
    if channel == "LCM_SELF_TEST":  # liblcm's udpm provider checks its own socket with this
        return
    info = _core.CHANNELS.get(channel)
    if info is None:
        errors.append(f"{channel}: not in CHANNELS")
        return
    try:
        msg = getattr(msgs, info[0]).decode(data)
    except Exception as e:
        errors.append(f"{channel}: does not decode as {info[0]}: {e}")
        return
    counts[channel] = counts.get(channel, 0) + 1
    newest = last_utime.get(channel, msg.utime)
    if msg.utime < newest - may_go_back.get(channel, 0):
        errors.append(f"{channel}: utime went back from {newest} to {msg.utime}")
    last_utime[channel] = max(newest, msg.utime)
    if channel not in first:
        first[channel] = {s: (list(v) if isinstance(v, tuple) else v)
                          for s in msg.__slots__ for v in [getattr(msg, s)]}

lc.subscribe(".*", on_message)
print("ready", flush=True)
while True:
    ready, _, _ = select.select([lc.fileno(), 0], [], [], 1.0)
    if lc.fileno() in ready:
        lc.handle()
    if 0 in ready and not os.read(0, 1024):  # the test closed stdin: drain and report
        while lc.handle_timeout(200) > 0:
            pass
        break
json.dump({"counts": counts, "first": first, "last_utime": last_utime, "errors": errors},
          sys.stdout)
"""

# Publishes pre-encoded messages {channel: hex} from a JSON file, `rounds` times each.
PUBLISHER = r"""
import json, sys, time
import lcm
lc = lcm.LCM(sys.argv[1])
messages = json.load(open(sys.argv[2]))
for _ in range(int(sys.argv[3])):
    for channel, data in messages.items():
        lc.publish(channel, bytes.fromhex(data))
    time.sleep(0.05)
"""


def _child_env():
    """This process's environment, with the ttbot package importable from its folders."""
    env = dict(os.environ)
    roots = [str(Path(p).parent) for p in ttbot.__path__]
    env["PYTHONPATH"] = os.pathsep.join(roots + [env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _start_subscriber(ns, may_go_back=None):
    sub = ns.popen([sys.executable, "-c", SUBSCRIBER, URL, json.dumps(may_go_back or {})], stdin=subprocess.PIPE,
                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_child_env())
    line = sub.stdout.readline()
    if line.strip() != "ready":
        sub.kill()
        pytest.fail(f"subscriber did not start: {line!r} {sub.stderr.read()}")
    return sub


def _stop_subscriber(sub):
    out, err = sub.communicate(input="", timeout=30)
    assert sub.returncode == 0, err
    return json.loads(out)


def _message_for(channel, k):
    """A ttbot message for `channel` with values distinct per channel."""
    msg = getattr(msgs, _core.CHANNELS[channel][0])()
    msg.utime = 1_700_000_000_000_000 + 1000 * k
    if hasattr(msg, "pos"):
        msg.pos = [0.5 * k, -0.25, 1.0]
    return msg


def _ttbot_namespaces():
    return {n for n in netns._ip("netns", "list").split() if n.startswith(f"ttbot-{os.getpid()}-")}


def test_namespace_has_multicast_loopback_and_is_deleted():
    with netns.private_namespace() as ns:
        assert netns.exists(ns.name)
        link = ns.run(["ip", "-o", "link", "show"], capture_output=True, text=True, check=True).stdout
        assert len(link.strip().splitlines()) == 1, f"only lo expected: {link}"
        assert "MULTICAST" in link and "UP" in link
        route = ns.run(["ip", "route", "show"], capture_output=True, text=True, check=True).stdout
        assert "224.0.0.0/4 dev lo" in route
        leftover = ns.popen(["sleep", "60"])
    assert not netns.exists(ns.name)
    assert leftover.wait(timeout=5) != 0, "a process left in the namespace must be ended"


def test_namespace_is_deleted_when_the_block_raises():
    with pytest.raises(RuntimeError, match="boom"):
        with netns.private_namespace() as ns:
            raise RuntimeError("boom")
    assert not netns.exists(ns.name)


def test_a_recorded_namespace_left_by_a_killed_start_is_deleted_by_the_next(tmp_path):
    """private_namespace(record=) names its namespace in a file while it lives; a start SIGKILLed inside
    the block leaves both (here: a namespace made and recorded the same way, never deleted), and
    delete_recorded, the next start's first step, removes them."""
    record = tmp_path / "job.netns"
    with netns.private_namespace(record=record) as ns:
        assert record.read_text().strip() == ns.name and netns.exists(ns.name)
    assert not record.exists() and not netns.exists(ns.name)
    killed = netns.create(netns.unique_name())  # what a killed start leaves
    record.write_text(killed.name + "\n")
    netns.delete_recorded(record)
    assert not netns.exists(killed.name) and not record.exists()
    netns.delete_recorded(record)  # nothing recorded: nothing to do
    killed = netns.create(netns.unique_name())
    record.write_text(killed.name + "\n")
    with netns.private_namespace(record=record) as ns:  # the next start clears it first
        assert not netns.exists(killed.name) and record.read_text().strip() == ns.name


def test_publisher_and_subscriber_exchange_every_channel_over_udpm(tmp_path):
    channels = sorted(_core.CHANNELS)
    sent = {ch: _message_for(ch, k) for k, ch in enumerate(channels)}
    payload = tmp_path / "messages.json"
    payload.write_text(json.dumps({ch: m.encode().hex() for ch, m in sent.items()}))
    rounds = 3

    with netns.private_namespace() as ns:
        sub = _start_subscriber(ns)
        pub = ns.run([sys.executable, "-c", PUBLISHER, URL, str(payload), str(rounds)],
                     capture_output=True, text=True, env=_child_env(), timeout=30)
        assert pub.returncode == 0, pub.stderr
        result = _stop_subscriber(sub)
    assert not netns.exists(ns.name)

    assert result["errors"] == []
    assert result["counts"] == {ch: rounds for ch in channels}  # lo inside a netns loses nothing
    for ch, msg in sent.items():
        want = {s: (list(v) if isinstance(v, tuple) else v)
                for s in msg.__slots__ for v in [getattr(msg, s)]}
        assert result["first"][ch] == want, ch


def test_cli_netns_run_returns_exit_code_and_cleans_up(capfd):
    before = _ttbot_namespaces()
    rc = cli.main(["netns", "run", "--", "sh", "-c", "ip -o link show | wc -l; exit 3"])
    assert rc == 3
    assert capfd.readouterr().out.strip() == "1"  # only lo inside
    assert _ttbot_namespaces() == before


# ---------------------------------------------------------------------------------------
# ttbot-rt over udpm (the `rt` fixture of conftest.py: the binary and its documented command line):
#   ttbot-rt --config FILE [--clock realtime|fast] [--duration S] [--seed N] [--lcm-url URL]
#            [--summary PATH] [--log PATH] [--status-interval S]
# ---------------------------------------------------------------------------------------

RT_REQUIRED_CHANNELS = {"TT_BALL_TRUTH", "TT_ROBOT_STATE", "TT_LOOP_STATS",
                        "TT_OPPONENT_RACKET_TRUTH", "TT_ROBOT_RACKET"}


def test_ttbot_rt_publishes_every_channel_over_udpm_in_private_namespace(rt, tmp_path):
    log, summary = tmp_path / "rt.lcmlog", tmp_path / "rt.summary.json"
    cmd = [str(rt), "--config", str(paths.default_config()), "--clock", "realtime",
           "--duration", "3", "--lcm-url", URL, "--log", str(log), "--summary", str(summary)]

    # A new track's first points are published once it is one (perception/ball_pipeline.h), after
    # the points the old track reported at once: TT_BALL_POSITION may step back, by less than the
    # filter's lost_timeout (msgs/ball_position_t.lcm). Every other channel's utime only advances.
    lost_timeout = _core.load_config(str(paths.default_config()))["perception"]["ball"]["filter"]["lost_timeout"]
    with netns.private_namespace() as ns:
        sub = _start_subscriber(ns, {"TT_BALL_POSITION": round(1e6 * lost_timeout)})
        run = ns.run(cmd, capture_output=True, text=True, timeout=120)
        time.sleep(0.3)  # the last datagrams are still in flight
        result = _stop_subscriber(sub)
    assert not netns.exists(ns.name)
    assert run.returncode == 0, f"{' '.join(cmd)}\n{run.stderr}"

    # What ttbot-rt published is what it logged (--log records every published message).
    logged = logs.log_info(log)["channels"]
    published = set(logged)
    assert published <= set(_core.CHANNELS), f"channels outside the list: {published - set(_core.CHANNELS)}"
    assert RT_REQUIRED_CHANNELS <= published, f"missing: {RT_REQUIRED_CHANNELS - published}"

    assert result["errors"] == []
    assert set(result["counts"]) == published, "every published channel must reach the subscriber"
    for ch, info in logged.items():
        # Loopback drops nothing, but a Python subscriber may lag behind a 500 Hz burst at exit.
        assert result["counts"][ch] >= 0.8 * info["count"], (ch, result["counts"][ch], info["count"])
        if result["counts"][ch] > 1:  # time comes from the message and must advance
            assert result["last_utime"][ch] > result["first"][ch]["utime"], f"{ch}: utime stuck"

    stats = logs.read_channel(log, "TT_LOOP_STATS")
    assert len(stats["utime"]) > 0
    assert json.loads(summary.read_text())["tasks"], "summary lists no task"
