"""Who may command the robot (wire/message_auth.h, ttbot.auth), end to end: in a private network
namespace, while ttbot-rt plays rallies on the fast clock, an unsigned SHUTDOWN, a model signed
with a wrong key, a replayed signed START, a SHUTDOWN signed before it (older counter) and one
signed long before ttbot-rt started are all refused and counted (TT_LOOP_STATS, TT_MODEL_STATUS,
rate-limited stderr), and play goes on; then a model and a SHUTDOWN signed with the key are
accepted (the Python signer and the C++ verifier agree; the SHUTDOWN is ``ttbot control
shutdown``'s). Also: ``ttbot key init`` makes a key of mode 0600 and will not overwrite one, and
every default LCM URL keeps ttl=0."""

import json
import os
import stat
import subprocess
import sys
import time

import pytest

from ttbot import _core, auth, cli, msgs, netns
from test_netns import _child_env
from test_system import raw_events, start_in_namespace

URL = netns.UDPM_URL
CHANNEL = "TT_MODEL_RACKET_TRACKER"
RALLIES = {"world": {"opponent": {"enabled": True}}, "perception": {"ball_source": "projected"}}
BAD_VERSION, GOOD_VERSION = 41, 42

# Inside the namespace, beside ttbot-rt: each attack, then the signed model and SHUTDOWN; prints
# one JSON line with the answers and the robot's time (TT_ROBOT_STATE utime) at each step. The
# socket buffer is raised (ttbot-rt on the fast clock sends thousands of datagrams a second, which
# a busy machine's kernel drops otherwise). A datagram lost on a loaded machine is not a refusal:
# the signed model is pushed again under a newer version until one is answered, and the signed
# SHUTDOWN sent again (a new counter) while ttbot-rt still runs.
SENDER = r"""
import json, struct, subprocess, sys, time
import lcm
from ttbot import auth, models, msgs
url, model_file, bad_v, good_v = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
channel = "TT_MODEL_RACKET_TRACKER"
lc = lcm.LCM(url + "&recv_buf_size=4194304")
key = auth.load_key()
wrong = bytes(b ^ 0x5A for b in key)
seen = {"now": 0, "results": 0}
def on_state(_c, d):
    seen["now"] = msgs.robot_state_t.decode(d).utime
def on_result(_c, d):
    seen["results"] += 1
lc.subscribe("TT_ROBOT_STATE", on_state)
lc.subscribe("TT_STROKE_RESULT", on_result)
answers = models.StatusListener(lc)
def results_after(n, timeout=240):
    goal, deadline = seen["results"] + n, time.monotonic() + timeout
    while seen["results"] < goal and time.monotonic() < deadline:
        lc.handle_timeout(50)
    return seen["results"] >= goal
def command(name):
    c = msgs.control_command_t(); c.utime = seen["now"]; c.command = getattr(msgs.control_command_t, name)
    return c.encode()
out = {"play_before": results_after(1)}
out["t_attacks"] = seen["now"]
signed_earlier = auth.sign("TT_CONTROL", command("SHUTDOWN"), key)  # sent after a newer one
stale = auth.sign("TT_CONTROL", command("SHUTDOWN"), key, counter=time.time_ns() - 3600 * 10**9)
start = auth.sign("TT_CONTROL", command("START"), key)
lc.publish("TT_CONTROL", command("SHUTDOWN"))  # unsigned
lc.publish("TT_CONTROL", start)           # accepted (START needs no signature, and this one is right)
lc.publish("TT_CONTROL", start)           # the same bytes again: replayed
lc.publish("TT_CONTROL", signed_earlier)  # signed right, counter older than START's: replayed
lc.publish("TT_CONTROL", stale)           # signed right, an hour before ttbot-rt started: stale
model = models.encode("racket_tracker", json.load(open(model_file)), version=bad_v)
lc.publish(channel, auth.sign(channel, model, wrong))
out["bad_model"] = answers.wait(models.kind("racket_tracker").kind, bad_v, 30).__dict__
out["play_after"] = results_after(2)
out["t_after"] = seen["now"]
for v in range(good_v, good_v + 5):
    auth.publish(lc, channel, models.encode("racket_tracker", json.load(open(model_file)), version=v))
    try:
        out["good_model"] = answers.wait(models.kind("racket_tracker").kind, v, 10).__dict__
        break
    except models.NoAnswer:
        pass
out["t_shutdown"] = seen["now"]
out["shutdowns_sent"] = 0
while out["shutdowns_sent"] < 5:
    sent = subprocess.run([sys.executable, "-m", "ttbot", "control", "shutdown", "--lcm-url", url],
                          capture_output=True, text=True)  # the operator's command, signed by the CLI
    assert sent.returncode == 0, sent.stderr
    out["shutdowns_sent"] += 1
    last, quiet_since, deadline = seen["now"], time.monotonic(), time.monotonic() + 4
    while time.monotonic() < deadline and time.monotonic() - quiet_since < 1.5:
        lc.handle_timeout(50)
        if seen["now"] != last:  # the states it published before it stopped may still come
            last, quiet_since = seen["now"], time.monotonic()
    if time.monotonic() - quiet_since >= 1.5:  # no robot state for 1.5 s: ttbot-rt has stopped
        break
print(json.dumps(out), flush=True)
"""

needs_netns = pytest.mark.usefixtures("netns_required")


@pytest.fixture(scope="module")
def attacked_run(rt, netns_required, tmp_path_factory):
    d = tmp_path_factory.mktemp("auth")
    cfg = d / "rallies.yaml"
    cfg.write_text(json.dumps(RALLIES))
    model = d / "model.json"
    model.write_text(json.dumps(_core.load_racket_tracker_model(_core.default_racket_tracker_model_path())))
    log = d / "auth.lcmlog"
    cmd = [str(rt), "--config", str(cfg), "--clock", "fast", "--duration", "0", "--seed", "5", "--lcm-url", URL,
           "--log", str(log), "--status-interval", "0.5"]
    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, cmd)
        try:
            sender = ns.run([sys.executable, "-c", SENDER, URL, str(model), str(BAD_VERSION), str(GOOD_VERSION)],
                            capture_output=True, text=True, env=_child_env(), timeout=600)
            if sender.returncode != 0:
                proc.kill()
            _, err = proc.communicate(timeout=60)  # the signed SHUTDOWN ends it
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert sender.returncode == 0, sender.stderr + err[-3000:]
    assert proc.returncode == 0, err[-3000:]
    return json.loads(sender.stdout), err, list(raw_events(log))


@needs_netns
def test_unsigned_wrongly_signed_and_replayed_messages_are_refused_and_play_goes_on(attacked_run):
    out, err, events = attacked_run
    assert out["play_before"] and out["play_after"], out
    # The model signed with another key: refused for its signature, the shipped model stays.
    bad = out["bad_model"]
    assert not bad["accepted"] and bad["reason"] == "bad signature" and bad["active_version"] == 0, bad
    stats = [msgs.loop_stats_t.decode(d) for _, _, c, d in events if c == "TT_LOOP_STATS"]
    after = [s for s in stats if s.utime > out["t_after"]]
    assert after, "no TT_LOOP_STATS after the attacks"
    inputs = {c: (r, f) for c, r, f in zip(after[-1].input_channel, after[-1].input_received, after[-1].input_refused)}
    # TT_CONTROL: unsigned SHUTDOWN, replayed START, the older SHUTDOWN, the stale one refused;
    # the signed START accepted (the final SHUTDOWN may come before this message).
    assert inputs["TT_CONTROL"][1] == 4 and inputs["TT_CONTROL"][0] >= 5, inputs
    assert inputs[CHANNEL][1] == 1, inputs
    for channel, (received, refused) in inputs.items():
        if channel not in ("TT_CONTROL", CHANNEL):
            assert (received, refused) == (0, 0), (channel, inputs)
    # stderr names the first refusal; the rest of the burst is counted, not one line each.
    lines = [l for l in err.splitlines() if l.startswith("ttbot-rt: TT_CONTROL: refused")]
    assert lines and lines[0] == "ttbot-rt: TT_CONTROL: refused: SHUTDOWN: unsigned", lines
    assert len(lines) < 4 and "3 more" in " ".join(lines), lines
    assert f"ttbot-rt: {CHANNEL}: refused: bad signature" in err
    # Play went on: strokes judged after the attacks, nothing stopped until the signed SHUTDOWN.
    results = [msgs.stroke_result_t.decode(d).utime for _, _, c, d in events if c == "TT_STROKE_RESULT"]
    assert sum(t > out["t_attacks"] for t in results) >= 2, (out, results[-5:])
    states = [msgs.robot_state_t.decode(d).utime for _, _, c, d in events if c == "TT_ROBOT_STATE"]
    assert states[-1] >= out["t_shutdown"] > out["t_after"] > out["t_attacks"], out
    refused_cmds = inputs["TT_CONTROL"][1]
    print(f"\n  attacks at t = {out['t_attacks'] * 1e-6:.2f} s: TT_CONTROL (received, refused) {inputs['TT_CONTROL']}, "
          f"{CHANNEL} {inputs[CHANNEL]}; {sum(t > out['t_attacks'] for t in results)} strokes judged after them; "
          f"stderr lines for TT_CONTROL: {len(lines)} for {refused_cmds} refusals; "
          f"shut down at t = {states[-1] * 1e-6:.2f} s by the signed SHUTDOWN (sent {out['shutdowns_sent']}x)")


@needs_netns
def test_a_correctly_signed_model_and_shutdown_are_accepted(attacked_run):
    out, err, events = attacked_run
    good = out["good_model"]
    assert good["accepted"] and GOOD_VERSION <= good["version"] < GOOD_VERSION + 5, good
    poses = [msgs.racket_pose_t.decode(d) for _, _, c, d in events if c == "TT_OPPONENT_RACKET"]
    assert any(p.model_version == good["version"] for p in poses)
    assert not any(p.model_version == BAD_VERSION for p in poses)
    # The run ended by the SHUTDOWN (duration 0: nothing else ends it), soon after it was sent.
    last = max(t for _, t, _, _ in events)
    assert last - out["t_shutdown"] < 10e6, (last, out["t_shutdown"])


def _key_init(*args, umask=0o022):
    return subprocess.run([sys.executable, "-m", "ttbot", "key", "init", *args], capture_output=True, text=True,
                          env=_child_env(), timeout=60, preexec_fn=lambda: os.umask(umask))


def test_key_init_makes_a_private_key_and_refuses_to_overwrite_it(tmp_path):
    p = tmp_path / "sub" / "key"
    res = _key_init("--path", str(p), umask=0)  # the mode comes from the open, not from the umask
    assert res.returncode == 0, res.stderr
    assert stat.S_IMODE(p.stat().st_mode) == 0o600
    key = auth.read_key(p)
    assert len(key) == 32 and len(set(key)) > 8
    res = _key_init("--path", str(p))
    assert res.returncode == 1 and "exists" in res.stderr and auth.read_key(p) == key
    p.chmod(0o644)
    with pytest.raises(auth.KeyFileError, match="readable by group or others"):
        auth.read_key(p)
    res = _key_init("--path", str(p), "--force")
    assert res.returncode == 0, res.stderr
    assert stat.S_IMODE(p.stat().st_mode) == 0o600 and auth.read_key(p) != key


def test_key_init_interrupted_leaves_no_key_file(tmp_path, monkeypatch):
    # The key is put in place whole: a failure while it is made (here: drawing the random bytes)
    # leaves no file under the key's name, so no sender or ttbot-rt ever reads an empty key, and no
    # temporary is left beside it. With --force the old key stays until the new one is complete.
    key = tmp_path / "k" / "key"

    def fail(_n):
        raise KeyboardInterrupt

    monkeypatch.setattr(auth.secrets, "token_hex", fail)
    with pytest.raises(KeyboardInterrupt):
        auth.init_key(key)
    assert not key.exists() and list(key.parent.iterdir()) == []
    monkeypatch.undo()
    auth.init_key(key)
    old = key.read_text()
    monkeypatch.setattr(auth.secrets, "token_hex", fail)
    with pytest.raises(KeyboardInterrupt):
        auth.init_key(key, force=True)
    assert key.read_text() == old and [p.name for p in key.parent.iterdir()] == ["key"]


def test_parallel_jobs_that_both_find_no_key_share_the_one_made_first(tmp_path):
    # Runs of one sweep start side by side (the striking experiment's process pool). On a machine
    # without a key each finds none; the one that links its key second must use the first one's,
    # not fail. Here the other job links its key in the window between the check and the link.
    key = tmp_path / "k" / "key"
    real_link = auth.os.link

    def racing_link(src, dst):
        auth.os.link = real_link
        other = tmp_path / "other"
        other.write_text("ab" * 32 + "\n")
        other.chmod(0o600)
        real_link(other, dst)  # the other job wins
        real_link(src, dst)    # raises FileExistsError, as the loser's link does

    auth.os.link = racing_link
    try:
        env = auth.launcher_env({auth.KEY_ENV: str(key)})
    finally:
        auth.os.link = real_link
    assert env[auth.KEY_ENV] == str(key)
    assert auth.read_key(key) == bytes.fromhex("ab" * 32)
    assert [p.name for p in key.parent.iterdir()] == ["key"]  # the loser's temporary is gone


def test_ttbot_rt_refuses_a_key_others_can_read(rt, tmp_path):
    p = tmp_path / "key"
    auth.init_key(p)
    cfg = tmp_path / "c.yaml"
    cfg.write_text(json.dumps({"security": {"key_file": str(p)}, "lcm": {"url": "memq://"}}))
    env = {k: v for k, v in os.environ.items() if k != auth.KEY_ENV}
    ok = subprocess.run([str(rt), "--config", str(cfg), "--check-config"], capture_output=True, text=True, env=env,
                        timeout=120)
    assert ok.returncode == 0, ok.stderr
    p.chmod(0o640)
    res = subprocess.run([str(rt), "--config", str(cfg), "--check-config"], capture_output=True, text=True, env=env,
                         timeout=120)
    assert res.returncode == 2 and "security.key_file" in res.stderr and "0640" in res.stderr, res.stderr


def test_python_signature_layout():
    key = bytes(range(32))
    m = auth.sign("TT_CONTROL", b"\x01\x02", key, counter=0x0102030405060708)
    assert m[:2] == b"\x01\x02" and m[2:6] == b"TTA1" and m[6:14] == bytes([8, 7, 6, 5, 4, 3, 2, 1])
    assert len(m) == 2 + auth.TRAILER_BYTES
    counters = [auth.next_counter() for _ in range(1000)]
    assert all(b > a for a, b in zip(counters, counters[1:]))


def _lcm_url_defaults(parser, where="ttbot"):
    import argparse

    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _lcm_url_defaults(sub, f"{where} {name}")
        elif "url" in action.dest and isinstance(action.default, str) and "://" in action.default:
            yield where, action.default


def test_every_default_url_keeps_multicast_on_the_host_and_a_given_one_is_kept(rt):
    defaults = list(_lcm_url_defaults(cli._parser()))
    assert len(defaults) >= 4, defaults
    defaults += [("netns.UDPM_URL", netns.UDPM_URL),
                 ("ttbot-rt lcm.url", _core.default_config()["lcm"]["url"])]
    for where, url in defaults:
        if url.startswith("udpm://"):
            assert "ttl=0" in url.split("?", 1)[1].split("&"), (where, url)
    given = "udpm://239.255.76.67:7667?ttl=1"
    res = subprocess.run([str(rt), "--print-config", "--lcm-url", given], capture_output=True, text=True, timeout=60)
    assert f'url: "{given}"' in res.stdout or f"url: {given}" in res.stdout, res.stdout[:2000]
