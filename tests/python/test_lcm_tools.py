"""The stock LCM tools on ttbot's data: lcm-logplayer and lcm-logger round-trip a ttbot log, and
`ttbot spy` (lcm-spy with ttbot_msgs.jar) decodes a live ttbot-rt under Xvfb.

Both run inside private network namespaces (multicast never leaves them). A missing program is
a broken test environment and fails (the Makefile installs liblcm-bin, a JDK with jcmd, the
X11 JRE and xvfb); the tests skip only when the kernel has no network namespaces or when an
installed Xvfb cannot start a server here, and say so.
"""

import collections
import os
import re
import select
import shutil
import signal
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest

import ttbot
from ttbot import _core, logs, msgs, netns, paths

pytestmark = pytest.mark.usefixtures("netns_required")  # conftest.py: root/CAP_NET_ADMIN and ip

URL = netns.UDPM_URL
LCM_PORT = int(re.search(r":(\d+)", URL.split("//", 1)[1]).group(1))


@pytest.fixture(autouse=True)
def _kernel_has_network_namespaces():
    if not Path("/proc/self/ns/net").exists():
        pytest.skip("the kernel has no network namespaces (CONFIG_NET_NS): /proc/self/ns/net is missing")


# The system's programs, not the PyPI lcm wheel's own lcm-logger/lcm-logplayer in a venv's bin/.
SYSTEM_PATH = "/usr/local/bin:/usr/bin:/bin"


def _program(name, package):
    found = shutil.which(name, path=SYSTEM_PATH)
    if found is None:
        pytest.fail(f"`{name}` is not installed (Debian package {package})")
    return found


def _realtime_priority():
    """`chrt --fifo 10` when this process may use it, else nothing.

    liblcm 1.3.1 queues at most 30 messages per subscription and lcm-logger never raises that,
    so a logger descheduled for ~10 ms (2 shared cores) silently drops events at the log's
    2800 messages/s; the kernel's socket buffer is not what overflows (Udp RcvbufErrors stays
    0). The logger sleeps most of the time, so a realtime priority costs the machine nothing.
    """
    chrt = ["chrt", "--fifo", "10"]
    ok = subprocess.run(chrt + ["true"], capture_output=True).returncode == 0
    return chrt if ok else []


def _child_env(**extra):
    """This process's environment, with the ttbot package importable from its folders."""
    env = dict(os.environ, **extra)
    roots = [str(Path(p).parent) for p in ttbot.__path__]
    env["PYTHONPATH"] = os.pathsep.join(roots + [env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _wait_until(what, ok, timeout_s, proc=None, poll_s=0.05, detail=lambda: ""):
    deadline = time.monotonic() + timeout_s
    while not ok():
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"{what}: the process exited ({proc.returncode}) first. {detail()}")
        if time.monotonic() > deadline:
            pytest.fail(f"{what}: not within {timeout_s} s. {detail()}")
        time.sleep(poll_s)


def _udp_sockets(ns, port, program):
    """ss's lines (State Recv-Q Send-Q ...) of `program`'s UDP sockets on `port` in the namespace."""
    out = ns.run(["ss", "-H", "-u", "-a", "-n", "-p"], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if f":{port} " in line and f'"{program}"' in line]


def _udp_port_bound(ns, port, program):
    """Whether `program` holds a UDP socket on `port` in the namespace (lcm subscribes there)."""
    return bool(_udp_sockets(ns, port, program))


def _udp_recv_queue(ns, port, program):
    """Bytes waiting in `program`'s UDP sockets on `port` (ss's Recv-Q)."""
    return sum(int(line.split()[1]) for line in _udp_sockets(ns, port, program))


def _udp_counters(ns):
    """The namespace's Udp counters of /proc/net/snmp (InDatagrams, RcvbufErrors, ...)."""
    text = ns.run(["cat", "/proc/net/snmp"], capture_output=True, text=True, check=True).stdout
    names, values = [line.split()[1:] for line in text.splitlines() if line.startswith("Udp:")]
    return dict(zip(names, map(int, values)))


def _events(path):
    """{channel: [payload bytes, ...]} in log order."""
    out = collections.defaultdict(list)
    for _, event in logs.iter_events(path):
        out[event.channel].append(bytes(event.data))
    return out


# ---------------------------------------------------------------------------------------
# lcm-logplayer -> lcm-logger
# ---------------------------------------------------------------------------------------

# Half the log's rate (1400 messages/s): lcm-logger's 30-message queue (see _realtime_priority)
# then outlasts a 21 ms stall instead of 11 ms. At speed 1 a CI run lost 2.2 % of the events with
# the logger at chrt --fifo 10 and every datagram in its socket (no RcvbufErrors).
REPLAY_SPEED = 0.5


def test_logplayer_replay_recorded_by_lcm_logger_keeps_every_channel(rt, tmp_path):
    player = _program("lcm-logplayer", "liblcm-bin")
    logger = _program("lcm-logger", "liblcm-bin")
    original, rerecorded = tmp_path / "rt.lcmlog", tmp_path / "replayed.lcmlog"

    # A fast-clock run stamps its log with simulated time, so 3 s of play replay in 3 s / SPEED.
    # memq:// keeps ttbot-rt's own publishing inside its process.
    run = subprocess.run([str(rt), "--config", str(paths.default_config()), "--clock", "fast",
                          "--duration", "3", "--lcm-url", "memq://", "--log", str(original)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    before = logs.log_info(original)

    with netns.private_namespace() as ns:
        # lcm-logger 1.3.1 lists -l but only parses --lcm-url; both tools get the URL explicitly
        # (ttl=0), never liblcm's default.
        priority = _realtime_priority()
        rec = ns.popen(priority + [logger, "-f", f"--lcm-url={URL}", str(rerecorded)],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        _wait_until("lcm-logger subscribing", lambda: _udp_port_bound(ns, LCM_PORT, "lcm-logger"),
                    10, rec)
        time.sleep(0.2)  # bound; let it reach its dispatch loop
        udp_before = _udp_counters(ns)
        t0 = time.monotonic()
        play = ns.run([player, f"--speed={REPLAY_SPEED}", f"--lcm-url={URL}", str(original)],
                      capture_output=True, text=True, timeout=60)
        replay_s = time.monotonic() - t0
        time.sleep(0.3)  # the last datagrams are still in flight
        # Under load the logger may still be reading: SIGINT only once its socket is drained.
        _wait_until("lcm-logger draining its socket", lambda: _udp_recv_queue(ns, LCM_PORT, "lcm-logger") == 0,
                    10, rec)
        udp = {k: v - udp_before[k] for k, v in _udp_counters(ns).items()}
        rec.send_signal(signal.SIGINT)  # lcm-logger flushes and closes its log on SIGINT
        rec_out, _ = rec.communicate(timeout=10)
    assert play.returncode == 0, play.stdout + play.stderr
    assert rec.returncode == 0, rec_out

    after = logs.log_info(rerecorded)
    orig_counts = {c: i["count"] for c, i in before["channels"].items()}
    new_counts = {c: i["count"] for c, i in after["channels"].items()}
    print(f"\nreplay {replay_s:.2f} s of a {before['span_s']:.2f} s log; events "
          f"{before['total']} -> {after['total']}; lcm-logger {' '.join(priority) or 'at normal priority'}; "
          f"kernel UDP in the namespace: {udp['InDatagrams']} in, {udp['RcvbufErrors']} buffer drops")
    for c in sorted(orig_counts):
        print(f"  {c:26s} {orig_counts[c]:6d} {new_counts.get(c, 0):6d}")

    assert {"TT_ROBOT_STATE", "TT_BALL_DETECTIONS", "TT_BALL_TRUTH"} <= set(orig_counts)
    assert set(new_counts) == set(orig_counts), "the re-recorded log has other channels"
    for c, n in orig_counts.items():
        assert abs(new_counts[c] - n) <= 0.01 * n, (c, n, new_counts[c], udp, priority)

    # The player keeps the log's timing, stretched by 1 / SPEED (it may run late under load, never early).
    span = before["span_s"] / REPLAY_SPEED
    assert replay_s >= 0.97 * span, (replay_s, span)
    assert 0.97 * span <= after["span_s"] <= 1.5 * span + 0.5

    # Every re-recorded event is an original one, byte for byte, and decodes with its type.
    orig_events, new_events = _events(original), _events(rerecorded)
    for c, payloads in new_events.items():
        extra = collections.Counter(payloads) - collections.Counter(orig_events[c])
        assert not extra, f"{c}: {sum(extra.values())} events not in the original log"
        cls = getattr(msgs, _core.CHANNELS[c][0])
        for data in payloads:
            cls.decode(data)  # raises on a fingerprint or length mismatch
    for c in new_events:  # and the log reader decodes the whole channel as the project reads it
        assert len(logs.read_channel(rerecorded, c)["utime"]) == new_counts[c]


# ---------------------------------------------------------------------------------------
# ttbot spy under Xvfb
# ---------------------------------------------------------------------------------------

@pytest.fixture
def xvfb(tmp_path):
    """A private X server: (DISPLAY, path of its framebuffer as an XWD file)."""
    _program("Xvfb", "xvfb")
    fbdir = tmp_path / "xvfb"
    fbdir.mkdir()
    read_fd, write_fd = os.pipe()
    err = (tmp_path / "xvfb.err").open("w")
    # -displayfd: Xvfb takes the first free display and writes its number when it accepts
    # connections, so parallel runs never race for a display. -fbdir: the screen is a file.
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1024x768x24",
                               "-nolisten", "tcp", "-fbdir", str(fbdir)],
                              pass_fds=(write_fd,), stdout=err, stderr=err)
    os.close(write_fd)
    number = b""
    deadline = time.monotonic() + 15
    while not number.endswith(b"\n") and time.monotonic() < deadline:
        if not select.select([read_fd], [], [], 0.2)[0]:
            if server.poll() is not None:
                break
            continue
        chunk = os.read(read_fd, 16)
        if not chunk:
            break
        number += chunk
    os.close(read_fd)
    if not number.strip().isdigit():
        server.kill()
        server.wait()
        err.close()
        pytest.skip(f"Xvfb is installed but cannot start a server here (exit {server.returncode}): "
                    f"{(tmp_path / 'xvfb.err').read_text().strip()[-500:]}")
    try:
        yield f":{number.decode().strip()}", fbdir / "Xvfb_screen0"
    finally:
        server.terminate()
        try:
            server.wait(timeout=5)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
        err.close()


def read_xwd(path):
    """The RGB pixels (H, W, 3) of an XWD ZPixmap file of 24/32-bit TrueColor (what Xvfb writes)."""
    data = Path(path).read_bytes()
    (header_size, version, fmt, _, width, height, _, byte_order, _, _, _, bpp, stride,
     _, red, green, blue, _, _, ncolors) = struct.unpack(">20I", data[:80])
    assert version == 7 and fmt == 2 and bpp == 32, "not a 32-bit ZPixmap XWD"
    assert (red, green, blue) == (0xFF0000, 0xFF00, 0xFF), "unexpected colour masks"
    offset = header_size + 12 * ncolors  # header (with the window name), then the colour map
    rows = np.frombuffer(data, np.uint8, stride * height, offset).reshape(height, stride)
    px = rows[:, :4 * width].reshape(height, width, 4)
    return np.ascontiguousarray(px[..., [2, 1, 0]] if byte_order == 0 else px[..., [1, 2, 3]])


def write_png(path, rgb):
    """A minimal 8-bit RGB PNG (no dependency beyond zlib)."""
    h, w, _ = rgb.shape
    raw = b"".join(b"\0" + rgb[y].tobytes() for y in range(h))  # filter 0 on every row

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    Path(path).write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                           + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def text_lines(rgb, x0, x1, min_height=5):
    """Bands of rows holding dark (text) pixels between columns x0 and x1: [(top, bottom), ...].
    Bands lower than `min_height` are the underscores of the line above, not lines."""
    dark = (rgb[:, x0:x1].max(axis=2) < 80).any(axis=1)
    bands, top = [], None
    for y, d in enumerate(dark):
        if d and top is None:
            top = y
        elif not d and top is not None:
            if y - top >= min_height:
                bands.append((top, y))
            top = None
    return bands


def class_histogram(pid):
    """Live instances per class of a running JVM (jcmd GC.class_histogram)."""
    jcmd = _program("jcmd", "default-jdk-headless")
    out = subprocess.run([jcmd, str(pid), "GC.class_histogram"], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr
    counts = {}
    for m in re.finditer(r"^\s*\d+:\s+(\d+)\s+\d+\s+(\S+)", out.stdout, re.M):
        counts[m.group(2)] = int(m.group(1))
    return counts


# What lcm-spy prints when it cannot load a class or decode a message.
CLASS_ERRORS = re.compile(r"ClassNotFoundException|NoClassDefFoundError|Bad LCM Type|"
                          r"Spy\.messageReceived ex|Class changed for channel|Exception in thread")


def classdiscoverer_errors(text):
    """(error, jar, class) of each class lcm.util.ClassDiscoverer could not load."""
    return re.findall(r"^ClassDiscoverer: (.*)\n\s+jar: (.*)\n\s+class: (.*)$", text, re.M)


def test_ttbot_spy_decodes_live_ttbot_channels_under_xvfb(rt, tmp_path, xvfb):
    _program("java", "default-jre")
    display, framebuffer = xvfb
    spy_out = tmp_path / "spy.out"
    rt_log = tmp_path / "rt.lcmlog"
    shot = tmp_path / "spy.png"
    out_file = spy_out.open("w")

    with netns.private_namespace() as ns:
        t0 = time.monotonic()
        spy = subprocess.Popen([sys.executable, "-m", "ttbot", "spy", "--netns", ns.name],
                               env=_child_env(DISPLAY=display), stdout=out_file, stderr=subprocess.STDOUT)
        # lcm-spy subscribes, then scans the classpath for plugins and prints their number last.
        _wait_until("lcm-spy starting", lambda: "plugins" in spy_out.read_text(), 40, spy,
                    detail=lambda: spy_out.read_text() + "\n(libawt_xawt.so missing: a headless JRE "
                    "cannot open windows; Debian package default-jre)")
        spy_start_s = time.monotonic() - t0
        java = [p for p in ns.pids() if b"lcm.spy.Spy" in Path(f"/proc/{p}/cmdline").read_bytes()]
        assert len(java) == 1, ns.pids()

        t_rt = time.monotonic()
        run = ns.popen([str(rt), "--config", str(paths.default_config()), "--clock", "realtime",
                        "--duration", "5", "--lcm-url", URL, "--log", str(rt_log)],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        time.sleep(3)  # lcm-spy recomputes its rates once a second: shoot while they are live
        # ttbot-rt's log clock starts at 0; allow 1 s for its start-up and the datagrams' way.
        shot_utime = (time.monotonic() - t_rt - 1.0) * 1e6
        write_png(shot, read_xwd(framebuffer))
        live = class_histogram(java[0])  # after the shot, so it has seen at least as much
        _, rt_err = run.communicate(timeout=60)
        assert run.returncode == 0, rt_err
        os.kill(java[0], signal.SIGTERM)
        spy.wait(timeout=10)
    out_file.close()
    text = spy_out.read_text()
    print(f"\nlcm-spy ready after {spy_start_s:.1f} s; screenshot {shot}\n{text}")

    # Start-up: lcm-spy registered every ttbot type of the jar, and no ttbot class failed.
    ttbot_types = sorted(n for n in dir(msgs) if n.endswith("_t"))
    found = re.search(r"^Found (\d+) LCM types$", text, re.M)
    assert found, "lcm-spy did not report the LCM types it found"
    assert int(found.group(1)) >= len(ttbot_types), (found.group(1), ttbot_types)
    failed = classdiscoverer_errors(text)
    for error, jar, cls in failed:  # jide-oss's macOS/Windows look-and-feels and the like
        assert "ttbot" not in jar + cls and Path(jar) != paths.lcm_jar(), (error, jar, cls)
    other_lines = re.sub(r"^ClassDiscoverer: .*\n\s+jar: .*\n\s+class: .*\n", "", text, flags=re.M)
    assert not CLASS_ERRORS.search(other_lines), other_lines
    assert "ttbot_msgs" not in text.replace(str(paths.msgs_jar()), ""), text

    # Decoding: lcm-spy keeps the last decoded message of each channel (ChannelData.last), so
    # the live heap holds one ttbot_msgs object per decoded channel. A channel of only a few
    # messages may lose them to the spy's queue; one with >= 10 before the screenshot may not.
    published = logs.log_info(rt_log)["channels"]
    early = collections.Counter(e.channel for _, e in logs.iter_events(rt_log) if e.timestamp <= shot_utime)
    steady = {c for c, n in early.items() if n >= 10}
    assert {"TT_ROBOT_STATE", "TT_BALL_TRUTH", "TT_ROBOT_RACKET"} <= steady, early
    per_type = collections.Counter(_core.CHANNELS[c][0] for c in steady)
    decoded = {t: live.get(f"ttbot_msgs.{t}", 0) for t in per_type}
    print("decoded objects per type:", decoded, "steady channels per type:", dict(per_type))
    for t, n in per_type.items():
        assert decoded[t] >= n, f"ttbot_msgs.{t}: {decoded[t]} decoded, {n} channels published"

    # The screenshot: lcm-spy's window on the black root, its channel column one text line per
    # channel plus the header. LCM_SELF_TEST (liblcm's start-up check in ttbot-rt, no ttbot type)
    # may have a row too.
    img = _read_png_back(shot)  # the saved file is what is checked
    background = img[-1, -1]
    window = np.argwhere((img != background).any(axis=2))
    assert len(window), "the screenshot is blank"
    (y0, x0), (y1, x1) = window.min(axis=0), window.max(axis=0)
    assert x1 - x0 > 400 and y1 - y0 > 300, f"no window on the screen: {(x0, y0, x1, y1)}"
    lines = text_lines(img[y0:y1], x0 + 2, x0 + 140)  # the Channel column
    print(f"channel column: {len(lines)} text lines; {len(steady)} steady channels of "
          f"{len(published)} published")
    assert len(steady) + 1 <= len(lines) <= len(published) + 2, (lines, sorted(published))


def _read_png_back(path):
    """Decodes the PNG that write_png wrote (8-bit RGB, filter 0), to check the saved file."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, (w, h) = 8, b"", (0, 0)
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h = struct.unpack(">II", body[:8])
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 3 * w)
    assert (raw[:, 0] == 0).all()
    return raw[:, 1:].reshape(h, w, 3)
