"""Models pushed to a running ttbot-rt over LCM (ttbot.models, `ttbot model push`), and the wire's
robustness against bad input.

- The checksum and the encoding: Python's (ttbot.models, struct + zlib) equal C++'s
  (wire/model_checksum.h, racket_tracker_model_message.h) byte for byte, for random models; the
  shipped model is found inside the package (ttbot/config/), not in the source tree.
- Hot swap on udpm inside a private network namespace, realtime clock, during rallies with the
  racket seen through rendered images: a valid CRF model is accepted and the frame set exposed at
  the accepting tick already uses it (TT_OPPONENT_RACKET.model_version); NaN, wrong sizes, a bad
  checksum, an older version, 1 MiB of payload and a declared bin count of 2^31 - 1 are refused
  with their reasons and the old model stays in use; `ttbot model push` exits 1 with the reason.
- Fast clock (deterministic per seed): a re-push of the same model during a run leaves every
  stroke result identical to a run without it (and every racket pose, but for model_version);
  10^5 malformed messages on each subscribed channel (random bytes, the right fingerprint with a
  truncated body, unknown command or kind values) neither crash ttbot-rt nor change its strokes,
  are all counted in TT_LOOP_STATS, and give at most about one stderr line per channel per second.
"""

import json
import random
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import pytest

from ttbot import _core, models, msgs, netns, paths
from test_netns import _child_env
from test_system import raw_events, start_in_namespace

URL = netns.UDPM_URL
KIND = msgs.model_status_t.KIND_RACKET_TRACKER
CHANNEL = "TT_MODEL_RACKET_TRACKER"
# Rallies; the ball through its fast vision mode, the racket through images and the CRF trackers.
RALLIES = {"world": {"opponent": {"enabled": True}}, "perception": {"ball_source": "projected"}}
N_BINS_OFFSET = 8 + 8 + 1 + 8 + 8  # fingerprint, utime, kind, version, checksum (wire/model_header.h)
LARGE = [60_000, 256 * 1024, 1 << 20, 4 << 20, 16 << 20, 100_000_000]  # bytes

needs_netns = pytest.mark.usefixtures("netns_required")  # conftest.py: fails when unavailable


@pytest.fixture(scope="module")
def shipped():
    return _core.load_racket_tracker_model(_core.default_racket_tracker_model_path())


@pytest.fixture(scope="module")
def rally_config(tmp_path_factory):
    # Anywhere: the shipped model is found beside the binary, not beside the config.
    path = tmp_path_factory.mktemp("cfg") / "rallies.yaml"
    path.write_text(json.dumps(RALLIES))
    return path


def random_model(rng, n):
    return {"palette": [[rng.uniform(0, 360), rng.random(), rng.random()] for _ in range(n)],
            "alpha": [rng.uniform(-20, 20) for _ in range(n)], "beta": [-rng.random(), -rng.random()],
            "window_px": 32, "step_px": 4, "max_displacement_px": 32,
            "colour_threshold": rng.uniform(-5, 5), "confidence_radius_px": 8.0}


def resealed(m):
    """The message encoded with the checksum of its (maybe bad) payload."""
    m.checksum = models.checksum(models.racket_tracker_payload(m))
    return m.encode()


def with_n_bins(data, n):
    """The encoded message with its declared bin count replaced (LCM: big-endian int32)."""
    return data[:N_BINS_OFFSET] + struct.pack(">i", n) + data[N_BINS_OFFSET + 4:]


# --- 1. the checksum and the encoding, Python against C++ -------------------------------------

def test_checksum_and_encoding_equal_the_cpp_ones(shipped):
    assert models.checksum(b"123456789") == _core.crc32(b"123456789") == 0xCBF43926
    rng = random.Random(3)
    for n, model in [(len(shipped["palette"]), shipped)] + [(n, random_model(rng, n)) for n in (1, 2, 17, 255)]:
        version = rng.randrange(1, 2**62)
        py = models.encode("racket_tracker", model, version=version, utime=123)
        cpp = _core.racket_tracker_model_message(model, version, 123)
        assert py == cpp, f"{n} bins: Python and C++ encodings differ"
        m = msgs.racket_tracker_model_t.decode(py)
        payload = models.racket_tracker_payload(m)
        assert len(payload) == 4 + 32 * n + 16 + 12 + 16
        assert m.checksum == _core.crc32(payload) == zlib.crc32(payload)
        back = _core.decode_racket_tracker_model(py)
        assert back["alpha"] == model["alpha"] and back["palette"] == model["palette"]
    # The canonical form spelled out for one bin: little-endian, the length field included.
    m = models.message("racket_tracker", random_model(rng, 1), version=1, utime=0)
    spelled = (struct.pack("<i", 1) + struct.pack("<3d", *m.palette[0]) + struct.pack("<d", m.alpha[0])
               + struct.pack("<2d", *m.beta) + struct.pack("<3i", m.window_px, m.step_px, m.max_displacement_px)
               + struct.pack("<2d", m.colour_threshold, m.confidence_radius_px))
    assert models.racket_tracker_payload(m) == spelled
    # Any payload byte changed: C++ refuses it as a checksum mismatch.
    data = bytearray(m.encode())
    data[N_BINS_OFFSET + 4 + 9] ^= 0x01
    with pytest.raises(ValueError, match="checksum"):
        _core.decode_racket_tracker_model(bytes(data))


def test_the_shipped_model_is_found_inside_the_package():
    # Beside the extension (ttbot/config/, where the wheel installs it), not in the source tree.
    path = Path(_core.default_racket_tracker_model_path())
    assert path.parent == Path(_core.__file__).resolve().parent / "config", path
    repo_model = Path(__file__).resolve().parents[2] / "config" / "racket_tracker.yaml"
    assert path != repo_model and path.read_bytes() == repo_model.read_bytes()


# --- 2. hot swap over udpm, realtime clock --------------------------------------------------

# Runs inside the namespace: publishes each planned message, waits for its TT_MODEL_STATUS and
# prints one JSON line per push (the status, or null, and the wall time to the answer).
PUSHER = r"""
import json, sys, time
import lcm
from ttbot import auth, models
lc = lcm.LCM(sys.argv[1])
for p in json.load(open(sys.argv[2])):
    with models.StatusListener(lc) as answers:
        t0 = time.monotonic()
        auth.publish(lc, p["channel"], bytes.fromhex(p["hex"]))
        try:
            s = answers.wait(p["kind"], p["version"], p["timeout"])
            out = {"name": p["name"], "status": s.__dict__, "latency_s": time.monotonic() - t0}
        except models.NoAnswer:
            out = {"name": p["name"], "status": None, "latency_s": None}
    print(json.dumps(out), flush=True)
"""


def run_pushes(ns, plan, tmp_path, name="plan"):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(plan))
    res = ns.run([sys.executable, "-c", PUSHER, URL, str(path)], capture_output=True, text=True,
                 env=_child_env(), timeout=120)
    assert res.returncode == 0, res.stderr
    return {r["name"]: r for r in map(json.loads, res.stdout.splitlines())}


def planned(name, data, version, timeout=3.0):
    return {"name": name, "hex": data.hex(), "version": version, "kind": KIND, "channel": CHANNEL,
            "timeout": timeout}


def cli_push(ns, model_file, version):
    return ns.run([sys.executable, "-m", "ttbot", "model", "push", "racket_tracker", str(model_file),
                   "--lcm-url", URL, "--version", str(version)],
                  capture_output=True, text=True, env=_child_env(), timeout=60)


def decode_log(log, channel, cls):
    return [cls.decode(d) for _, _, c, d in raw_events(log) if c == channel]


@needs_netns
def test_hot_swap_over_udpm_during_rallies(rt, rally_config, shipped, tmp_path):
    v1 = 1_000_000
    v2 = v1 + 100
    good = models.message("racket_tracker", shipped, version=v1 + 1, utime=0)
    nan = models.message("racket_tracker", shipped, version=v1 + 1, utime=0)
    nan.alpha[5] = float("nan")
    odd_grid = models.message("racket_tracker", dict(shipped, step_px=8, window_px=36, max_displacement_px=32),
                              version=v1 + 2, utime=0)
    bad_sum = models.message("racket_tracker", shipped, version=v1 + 3, utime=0)
    bad_sum.checksum ^= 1
    retrained = dict(shipped, colour_threshold=shipped["colour_threshold"] + 0.25)
    plan = [
        planned("nan", resealed(nan), v1 + 1),
        planned("bins_declared_more", with_n_bins(good.encode(), len(shipped["palette"]) + 1), v1 + 1),
        planned("window_off_grid", resealed(odd_grid), v1 + 2),
        planned("bad_checksum", bad_sum.encode(), v1 + 3),
        planned("older", models.encode("racket_tracker", shipped, version=v1 - 1), v1 - 1),
        # Over the bound (8241 bytes): in one datagram, then fragmented ones up to 100 MB.
        *[planned(f"large_{size}", good.encode() + bytes(size - len(good.encode())), -1, timeout=2.0)
          for size in LARGE],
        planned("huge_declared", with_n_bins(good.encode(), 2**31 - 1)[:200], v1 + 1),
        planned("retrained", models.encode("racket_tracker", retrained, version=v2), v2),
    ]
    log = tmp_path / "rt.lcmlog"
    cmd = [str(rt), "--config", str(rally_config), "--clock", "realtime", "--duration", "0",
           "--lcm-url", URL, "--log", str(log), "--status-interval", "0.2", "--seed", "3"]
    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, cmd)
        try:
            time.sleep(1.0)  # rallies under way
            t0 = time.monotonic()
            first = cli_push(ns, _core.default_racket_tracker_model_path(), v1)
            cli_latency = time.monotonic() - t0
            results = run_pushes(ns, plan, tmp_path)
            older_cli = cli_push(ns, _core.default_racket_tracker_model_path(), v1 - 5)
            time.sleep(0.5)
            proc.terminate()
            out, err = proc.communicate(timeout=20)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0, err
    # The CLI: accepted (exit 0); a version not newer refused (exit 1, the reason on stderr).
    assert first.returncode == 0, first.stderr
    assert "accepted" in first.stdout
    assert older_cli.returncode == 1
    assert f"version {v1 - 5} is not newer than {v2}" in older_cli.stderr, older_cli.stderr

    reasons = {n: (r["status"] or {}).get("reason") for n, r in results.items()}
    print("\n" + "\n".join(f"  {n:20s} {reasons[n]!r}" for n in reasons))
    expected = {
        "nan": "invalid model: alpha[5]: nan is not finite",
        "bins_declared_more": "undecodable",
        "window_off_grid": "invalid model: window_px: must be a multiple of step_px",
        "bad_checksum": "does not match the payload's",
        "older": f"version {v1 - 1} is not newer than {v1}",
        f"large_{LARGE[0]}": f"too large: {LARGE[0]} bytes, a racket_tracker model has at most 8241",
        "huge_declared": "n_bins 2147483647 is out of range [1, 255]",
    }
    for name, text in expected.items():
        s = results[name]["status"]
        assert s is not None, f"{name}: no answer"
        assert not s["accepted"] and text in s["reason"], (name, s)
        assert s["active_version"] == v1, (name, s)  # the old one stays
    # Larger messages travel in 64 kB fragments; under load the kernel's UDP receive buffer
    # (~208 kB by default) drops some and LCM never reassembles more than 16 MB: those never
    # arrive. Every one that does is refused for its size.
    arrived = [size for size in LARGE[1:] if results[f"large_{size}"]["status"] is not None]
    for size in arrived:
        st = results[f"large_{size}"]["status"]
        assert not st["accepted"] and st["reason"].startswith(f"too large: {size} bytes"), st
    assert 100_000_000 not in arrived
    print(f"  large messages answered (refused for size): {[LARGE[0]] + arrived}; never arrived: "
          f"{[x for x in LARGE[1:] if x not in arrived]}")
    assert results["retrained"]["status"]["accepted"], results["retrained"]

    # What the log shows: each accepted model is in use from the frame set of the accepting tick.
    statuses = decode_log(log, "TT_MODEL_STATUS", msgs.model_status_t)
    accepts = [s for s in statuses if s.accepted]
    assert [s.version for s in accepts] == [v1, v2]
    poses = decode_log(log, "TT_OPPONENT_RACKET", msgs.racket_pose_t)
    assert all(p.source == msgs.racket_pose_t.SOURCE_VISION for p in poses)
    frame_us = 1e6 / 60
    ends = [a.utime for a in accepts[1:]] + [float("inf")]
    lags = []
    for s, before, end in zip(accepts, [0, v1], ends):
        earlier = [p.model_version for p in poses if p.utime < s.utime]
        during = [p for p in poses if s.utime <= p.utime < end]
        assert earlier and earlier[-1] == before, (s.version, earlier[-3:])
        assert during and all(p.model_version == s.version for p in during), s
        # The frame set exposed at the accepting tick is the first with the new model (its pose
        # is missing only when that frame set gave no estimate).
        lags.append((during[0].utime - s.utime) / frame_us)
        assert lags[-1] < 2.5, (s, during[0])
    versions_in_use = sorted({p.model_version for p in poses})
    assert versions_in_use == [0, v1, v2], versions_in_use  # no refused model was ever used
    # Refusals counted in TT_LOOP_STATS.
    stats = decode_log(log, "TT_LOOP_STATS", msgs.loop_stats_t)[-1]
    inputs = dict(zip(stats.input_channel, zip(stats.input_received, stats.input_refused)))
    received, refused = inputs[CHANNEL]
    assert refused == len(expected) + 1 + len(arrived), inputs
    assert received == refused + 2, inputs
    missed = dict(zip(stats.name, stats.missed))
    print(f"  accept latency (wall, push to answer): CLI {cli_latency * 1e3:.0f} ms (incl. Python start-up), "
          f"retrained {results['retrained']['latency_s'] * 1e3:.1f} ms; first pose by the new model "
          f"{lags} racket frames after the accepting tick's exposure; racket_cameras missed "
          f"{missed['racket_cameras']} of {dict(zip(stats.name, stats.ticks))['racket_cameras']} ticks")


# --- 3. fast clock: a re-push and a flood change no stroke -----------------------------------

# Long enough that the flood below (10^5 messages per channel, ~8 s on an idle machine) ends
# well before the run does, also when the machine is busy (20 s of play was too short once).
DURATION = 40.0
SEED = 5


def fast_cmd(rt, config, log, url):
    return [str(rt), "--config", str(config), "--clock", "fast", "--duration", str(DURATION),
            "--seed", str(SEED), "--lcm-url", url, "--log", str(log), "--status-interval", "0.2"]


def by_channel(log):
    out = {}
    for _, t, c, d in raw_events(log):
        out.setdefault(c, []).append((t, d))
    return out


@pytest.fixture(scope="module")
def plain_run(rt, rally_config, tmp_path_factory):
    log = tmp_path_factory.mktemp("plain") / "plain.lcmlog"
    res = subprocess.run(fast_cmd(rt, rally_config, log, "memq://"), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    events = by_channel(log)
    assert len(events["TT_STROKE_RESULT"]) >= 4, "too few strokes to compare"
    return events


def assert_same_play(plain, other, allow_model_version=False):
    for channel in ("TT_STROKE_RESULT", "TT_BALL_TRUTH", "TT_STRIKE_PLAN", "TT_ROBOT_STATE"):
        assert other[channel] == plain[channel], f"{channel} differs"
    a, b = plain["TT_OPPONENT_RACKET"], other["TT_OPPONENT_RACKET"]
    assert [t for t, _ in a] == [t for t, _ in b]
    for (_, x), (_, y) in zip(a, b):
        if x != y:
            px, py = msgs.racket_pose_t.decode(x), msgs.racket_pose_t.decode(y)
            assert allow_model_version, f"racket pose at {px.utime} differs"
            py.model_version = px.model_version
            assert py.encode() == x, f"racket pose at {px.utime} differs beyond model_version"


@needs_netns
def test_a_re_push_of_the_same_model_changes_no_stroke(rt, rally_config, plain_run, tmp_path):
    log = tmp_path / "repush.lcmlog"
    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, fast_cmd(rt, rally_config, log, URL))
        try:
            time.sleep(0.5)
            pushed = cli_push(ns, _core.default_racket_tracker_model_path(), 7)
            out, err = proc.communicate(timeout=300)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0, err
    assert pushed.returncode == 0, pushed.stderr + pushed.stdout
    run = by_channel(log)
    (accept,) = [msgs.model_status_t.decode(d) for _, d in run["TT_MODEL_STATUS"]]
    assert accept.accepted and accept.version == 7
    assert accept.utime < DURATION * 1e6 - 2e6, "the push came too late in the run to show anything"
    assert_same_play(plain_run, run, allow_model_version=True)
    after = [msgs.racket_pose_t.decode(d) for t, d in run["TT_OPPONENT_RACKET"] if t >= accept.utime]
    assert after and all(p.model_version == 7 for p in after)
    print(f"\n  re-pushed at {accept.utime * 1e-6:.2f} s simulated; {len(run['TT_STROKE_RESULT'])} stroke results "
          f"and {len(run['TT_OPPONENT_RACKET'])} racket poses equal the run without it "
          f"({len(after)} of them by the re-pushed model)")


# Inside the namespace: 10^5 malformed messages on each channel given, a third of each kind,
# interleaved; prints how many went out per channel and the wall time.
FLOODER = r"""
import json, random, struct, sys, time
import lcm
from ttbot import models, msgs
lc = lcm.LCM(sys.argv[1])
n = int(sys.argv[2])
rng = random.Random(11)
cmd = msgs.control_command_t(); cmd.utime = 1; cmd.command = msgs.control_command_t.SERVE
control = cmd.encode()
model = models.encode("racket_tracker", json.load(open(sys.argv[3])), version=5, utime=1)
def random_bytes():
    return bytes(rng.getrandbits(8) for _ in range(rng.randrange(0, 120)))
def control_message(i):
    k = i % 3
    if k == 0:
        return random_bytes()
    if k == 1:
        return control[:rng.randrange(8, len(control))]  # the right fingerprint, the body cut
    c = msgs.control_command_t(); c.utime = i
    c.command = rng.choice([0, 6, 7, 42, 127, -1, -128])  # not START, STOP, SERVE, SHUTDOWN or RESET
    return c.encode()
def model_message(i):
    k = i % 3
    if k == 0:
        return random_bytes()
    if k == 1:
        return model[:rng.randrange(8, len(model))]
    return model[:16] + struct.pack("b", rng.choice([0, 2, 3, 4, 99, -1])) + model[17:]  # unknown kind
sent = {"TT_CONTROL": 0, "TT_MODEL_RACKET_TRACKER": 0}
t0 = time.monotonic()
for i in range(n):
    lc.publish("TT_CONTROL", control_message(i)); sent["TT_CONTROL"] += 1
    lc.publish("TT_MODEL_RACKET_TRACKER", model_message(i)); sent["TT_MODEL_RACKET_TRACKER"] += 1
    if i % 100 == 99:
        time.sleep(0.004)  # paced: the flood is for ttbot-rt, not for the kernel's socket buffer
print(json.dumps({"sent": sent, "wall_s": time.monotonic() - t0}))
"""


@needs_netns
def test_a_flood_of_malformed_messages_changes_no_stroke(rt, rally_config, plain_run, shipped, tmp_path):
    n = 100_000
    model_file = tmp_path / "model.json"
    model_file.write_text(json.dumps(shipped))
    log = tmp_path / "flood.lcmlog"
    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, fast_cmd(rt, rally_config, log, URL))
        try:
            res = ns.run([sys.executable, "-c", FLOODER, URL, str(n), str(model_file)], capture_output=True,
                         text=True, env=_child_env(), timeout=600)
            still_running = proc.poll() is None
            udp = ns.run(["cat", "/proc/net/udp"], capture_output=True, text=True).stdout
            out, err = proc.communicate(timeout=600)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert res.returncode == 0, res.stderr
    flood = json.loads(res.stdout)
    assert proc.returncode == 0, err[-3000:]
    assert still_running, "the run ended before the flood did: lengthen it"
    run = by_channel(log)
    assert_same_play(plain_run, run)
    stats = msgs.loop_stats_t.decode(run["TT_LOOP_STATS"][-1][1])
    inputs = dict(zip(stats.input_channel, zip(stats.input_received, stats.input_refused)))
    lines = {c: err.count(f"ttbot-rt: {c}: refused") for c in inputs}
    # Packets the kernel dropped at ttbot-rt's sockets (its two LCM instances each get every
    # packet of the group): the flood outruns their receive buffers when the machine is busy.
    kernel_drops = [int(row.split()[-1]) for row in udp.splitlines()[1:] if row.split()[1].endswith(":1DF3")]
    print(f"\n  flood: {flood['sent']} in {flood['wall_s']:.1f} s; ttbot-rt counted (received, refused) {inputs}; "
          f"dropped by the kernel per socket {kernel_drops}; stderr lines {lines}; "
          f"statuses published {len(run.get('TT_MODEL_STATUS', []))}")
    for channel, count in flood["sent"].items():
        received, refused = inputs[channel]
        assert received == refused, (channel, inputs[channel])  # every one refused
        assert received >= 0.5 * count, (channel, received, count)  # see kernel_drops
        assert lines[channel] <= flood["wall_s"] + 3, (channel, lines[channel])
    assert all(not msgs.model_status_t.decode(d).accepted for _, d in run.get("TT_MODEL_STATUS", []))
