"""`ttbot watch`, the terminal dashboard (ttbot.watch):

- the state on constructed messages, against answers computed here: stroke counts, the success
  rate and its Wilson interval (scipy's binomtest, an independent implementation), the last
  outcome and reward, the loop's measured rates, the model table, the decision, a restart;
- one frame rendered into a 120 x 40 recording console: waiting, then the numbers, and it fits;
- the command over a recorded log (file://): the strokes it shows are the log's;
- the command under tmux, in a private network namespace beside ttbot-rt on the fast clock with
  a model pushed: the captured screen shows the run's own totals (its summary and its log), the
  configured loop rates, and ttbot-rt's answers to the pushes; Ctrl-C exits 0.
"""

import io
import os
import re
import secrets
import shlex
import shutil
import subprocess
import sys
import time

import pytest
from rich.console import Console
from scipy.stats import binomtest

from ttbot import _core, msgs, netns
from ttbot.anticipation.in_play import returned, stroke_results
from ttbot.watch import loop, view
from ttbot.watch.state import CHANNELS, RATE_WINDOW, WatchState, outcome
from test_netns import _child_env
from test_system import start_in_namespace

URL = netns.UDPM_URL
KIND = msgs.model_status_t


def stroke(hit=True, over_net=True, on_half=True, reward=None, flight=1):
    r = msgs.stroke_result_t()
    r.flight_id = r.truth_flight_id = flight
    r.hit, r.over_net, r.on_opponent_half, r.landed = hit, over_net, on_half, on_half
    r.landing = [0.5, 0.1]
    if reward is not None:
        r.reward_valid, r.reward, r.reward_pos, r.reward_vel, r.reward_samples = True, reward, 0.5, 0.9, 40
    return r


def loop_stats(sim, wall, ticks, rates=(500.0, 200.0), inputs=()):
    m = msgs.loop_stats_t()
    m.sim_time_s, m.wall_time_s, m.utime = sim, wall, int(sim * 1e6)
    m.clock_mode = m.CLOCK_MODE_FAST
    m.n_tasks = len(rates)
    m.name = ["control", "ball_cameras"][:len(rates)]
    m.rate_hz = list(rates)
    m.ticks = list(ticks)
    m.period_error_mean_ms = [0.0] * len(rates)
    m.period_error_p99_ms = [0.25, 0.5][:len(rates)]
    m.period_error_max_ms = [1.0, 2.0][:len(rates)]
    m.exec_time_mean_ms = [0.0] * len(rates)
    m.exec_time_max_ms = [0.1, 3.0][:len(rates)]
    m.missed = [0, 2][:len(rates)]
    m.n_inputs = len(inputs)
    m.input_channel = [c for c, _, _ in inputs]
    m.input_received = [r for _, r, _ in inputs]
    m.input_refused = [f for _, _, f in inputs]
    return m


def status(kind, version, accepted, active, reason=""):
    s = KIND()
    s.kind, s.version, s.accepted, s.active_version, s.reason = kind, version, accepted, active, reason
    return s


def decision(action, applied, flight=3, policy_version=0):
    d = msgs.decision_t()
    d.flight_id, d.action, d.applied, d.policy_version = flight, action, applied, policy_version
    d.n_state, d.state = 27, [0.0] * 27
    return d


# --- the state ---------------------------------------------------------------------------------

def test_strokes_success_rate_and_wilson_interval():
    # 10 strokes: 7 returned, one missed, one into the net, one out; rewards on 4 of them.
    pattern = [dict()] * 5 + [dict(hit=False), dict(over_net=False), dict(on_half=False)] + [dict()] * 2
    rewards = [0.8, None, 0.6, None, None, None, 0.1, None, 0.5, None]
    st = WatchState()
    for i, (p, w) in enumerate(zip(pattern, rewards)):
        st.on_message("TT_STROKE_RESULT", stroke(reward=w, flight=i + 1, **p), now=float(i))
    assert (st.strokes, st.returned, st.hits) == (10, 7, 9)
    assert st.success_rate == pytest.approx(0.7)
    ci = binomtest(7, 10).proportion_ci(confidence_level=0.95, method="wilson")
    assert st.success_ci95 == pytest.approx([ci.low, ci.high], abs=1e-9)
    assert st.success_ci95 == pytest.approx([0.3968, 0.8922], abs=1e-4)  # the textbook value for 7/10
    assert st.rewards == 4 and st.mean_reward == pytest.approx((0.8 + 0.6 + 0.1 + 0.5) / 4)
    assert st.last_stroke.flight_id == 10 and outcome(st.last_stroke) == "returned"


def test_outcome_words_follow_the_judge():
    cases = {"missed": stroke(hit=False), "hit, into the net": stroke(over_net=False),
             "hit, out": stroke(on_half=False), "returned": stroke()}
    for word, r in cases.items():
        assert outcome(r) == word
        assert (word == "returned") == returned(r)


def test_no_stroke_yet():
    st = WatchState()
    assert st.strokes == 0 and st.success_ci95 == [0.0, 1.0]
    assert st.status(now=100.0, stale_after_s=3.0) == "waiting"


def test_live_then_stale():
    st = WatchState()
    st.on_message("TT_LOOP_STATS", loop_stats(1.0, 0.5, (500, 200)), now=10.0)
    assert st.status(12.9, 3.0) == "live" and st.status(13.1, 3.0) == "stale"
    assert st.age(12.0) == pytest.approx(2.0)


def test_loop_rates_measured_over_the_last_intervals():
    st = WatchState()
    st.on_message("TT_LOOP_STATS", loop_stats(1.0, 0.5, (500, 200)), now=0.0)
    assert [t.sim_rate_hz for t in st.tasks] == pytest.approx([500.0, 200.0])  # since the start
    st.on_message("TT_LOOP_STATS", loop_stats(3.0, 1.0, (1490, 598)), now=1.0)
    assert [t.sim_rate_hz for t in st.tasks] == pytest.approx([495.0, 199.0])  # 990 / 2 s, 398 / 2 s
    assert [t.wall_rate_hz for t in st.tasks] == pytest.approx([1980.0, 796.0])  # per 0.5 s of wall time
    assert st.realtime_factor == pytest.approx(4.0)
    assert [(t.rate_hz, t.p99_ms, t.missed) for t in st.tasks] == [(500.0, 0.25, 0), (200.0, 0.5, 2)]
    # Later on, over the last RATE_WINDOW intervals: irregular ticks, so that neither the last
    # interval alone nor the whole run gives the same answer.
    sims = list(range(4, 4 + RATE_WINDOW + 3))
    ticks = {k: (500 * k + k * k % 7, 200 * k - k % 3) for k in sims}
    for k in sims:
        st.on_message("TT_LOOP_STATS", loop_stats(float(k), k / 2.0, ticks[k]), now=float(k))
    last, base = sims[-1], sims[-1] - RATE_WINDOW
    expected = [(ticks[last][i] - ticks[base][i]) / RATE_WINDOW for i in range(2)]
    assert [t.sim_rate_hz for t in st.tasks] == pytest.approx(expected)
    assert [t.wall_rate_hz for t in st.tasks] == pytest.approx([2 * e for e in expected])
    assert st.realtime_factor == pytest.approx(2.0)
    # The closing message may repeat the last tick's time: measured from the oldest of the
    # RATE_WINDOW messages before it, and not kept as a new interval's end.
    closing = (ticks[last][0] + 1, ticks[last][1])
    st.on_message("TT_LOOP_STATS", loop_stats(float(last), last / 2.0 + 0.1, closing), now=99.0)
    assert st.tasks[0].ticks == closing[0]
    assert st.tasks[0].sim_rate_hz == pytest.approx((closing[0] - ticks[base + 1][0]) / (RATE_WINDOW - 1))
    st.on_message("TT_LOOP_STATS", loop_stats(last + 1.0, last / 2.0 + 0.5, (closing[0] + 500, 0)), now=100.0)
    assert st.tasks[0].sim_rate_hz == pytest.approx((closing[0] + 500 - ticks[base + 1][0]) / RATE_WINDOW)


def test_a_restart_counts_anew():
    st = WatchState()
    st.on_message("TT_LOOP_STATS", loop_stats(5.0, 2.0, (2500, 1000)), now=0.0)
    st.on_message("TT_STROKE_RESULT", stroke(), now=0.1)
    st.on_message("TT_LOOP_STATS", loop_stats(1.0, 0.3, (500, 200)), now=1.0)  # a new run's clock
    assert st.restarts == 1 and st.strokes == 0 and st.tasks[0].ticks == 500 and st.messages == 1


def test_model_table():
    st = WatchState()
    assert {r.name: r.channel for r in st.models.values()} == {
        "racket_tracker": "TT_MODEL_RACKET_TRACKER", "gp": "TT_MODEL_GP", "policy": "TT_MODEL_POLICY",
        "striking": "TT_MODEL_STRIKING"}
    st.on_message("TT_MODEL_STATUS", status(KIND.KIND_RACKET_TRACKER, 7, True, 7), now=0.0)
    st.on_message("TT_MODEL_STATUS", status(KIND.KIND_RACKET_TRACKER, 5, False, 7, "not newer"), now=0.1)
    st.on_message("TT_MODEL_STATUS", status(KIND.KIND_GP, -1, False, 0, "undecodable"), now=0.2)
    st.on_message("TT_LOOP_STATS", loop_stats(1.0, 1.0, (500, 200), inputs=[
        ("TT_CONTROL", 1, 0), ("TT_MODEL_RACKET_TRACKER", 2, 1), ("TT_MODEL_GP", 1, 1)]), now=0.3)
    rt, gp, policy = (st.models[k] for k in (KIND.KIND_RACKET_TRACKER, KIND.KIND_GP, KIND.KIND_POLICY))
    assert (rt.accepted_answers, rt.refused_answers, rt.last.version, rt.last.reason, rt.in_use) == (1, 1, 5, "not newer", 7)
    assert (rt.received, rt.refused) == (2, 1)
    assert (gp.received, gp.refused, gp.last.accepted, gp.in_use) == (1, 1, False, 0)
    assert policy.last is None and policy.in_use is None
    st.on_message("TT_DECISION", decision(KIND.KIND_POLICY, True, policy_version=42), now=0.4)
    assert policy.in_use == 42
    st.on_message("TT_MODEL_STATUS", status(9, 1, True, 1), now=0.5)  # a kind this package does not know
    assert st.models[9].name == "kind 9" and st.models[9].in_use == 1


def test_decision_keeps_the_chosen_pose():
    st = WatchState()
    st.on_message("TT_DECISION", decision(msgs.decision_t.ACTION_WAIT, False), now=0.0)
    assert st.chosen is None
    st.on_message("TT_DECISION", decision(msgs.decision_t.ACTION_BACKHAND, True), now=0.1)
    st.on_message("TT_DECISION", decision(msgs.decision_t.ACTION_WAIT, False, flight=4), now=0.2)
    assert st.decision.flight_id == 4 and st.chosen.action == msgs.decision_t.ACTION_BACKHAND


def test_unknown_channel_is_refused_and_undecodable_counted():
    st = WatchState()
    with pytest.raises(ValueError, match="TT_BALL_STATE"):
        st.on_message("TT_BALL_STATE", msgs.ball_state_t(), now=0.0)
    st.on_undecodable("TT_DECISION", now=1.0)
    assert st.undecodable == 1 and st.status(1.5, 3.0) == "live"


def test_watched_channels_exist_with_their_types():
    types = loop.decoders()
    assert set(types) == set(CHANNELS)
    for c, cls in types.items():
        assert cls.__name__ == _core.CHANNELS[c][0]


# --- the view ----------------------------------------------------------------------------------

def frame_text(state, now=0.0, **kw) -> str:
    console = Console(record=True, width=120, height=40, color_system=None, file=io.StringIO())
    console.print(view.render(state, now, URL, **kw))
    return console.export_text()


def test_frame_waiting_then_numbers_and_it_fits_120x40():
    st = WatchState()
    assert "waiting for ttbot-rt…" in frame_text(st)
    st.on_message("TT_LOOP_STATS", loop_stats(2.0, 1.0, (1000, 400)), now=0.0)
    for i, w in enumerate([0.8, 0.6, None]):
        st.on_message("TT_STROKE_RESULT", stroke(hit=i < 2, reward=w, flight=i + 1), now=0.0)
    st.on_message("TT_MODEL_STATUS", status(KIND.KIND_POLICY, 1778000000000000, False, 1777000000000000,
                                            "version 1778000000000000 is not newer than 1777000000000000"), now=0.0)
    st.on_message("TT_DECISION", decision(msgs.decision_t.ACTION_MIDDLE, True, policy_version=1777000000000000),
                  now=0.0)
    plan = msgs.strike_plan_t()
    plan.plan_id, plan.flight_id, plan.preparation_pose, plan.feasible, plan.safe = 9, 3, 1, True, False
    plan.reason = "joint 4 limit"
    st.on_message("TT_STRIKE_PLAN", plan, now=0.0)
    text = frame_text(st, now=0.5)
    lines = text.rstrip("\n").split("\n")
    assert len(lines) <= 40, text
    assert "● live" in text and "waiting" not in text
    assert re.search(r"strokes\s+3\b", text) and re.search(r"returned\s+2\b", text)
    lo, hi = binomtest(2, 3).proportion_ci(method="wilson")
    assert f"66.7 %  95 % CI [{100 * lo:.1f}, {100 * hi:.1f}] %" in text
    assert re.search(r"outcome\s+missed", text) and "no plan for this ball" in text
    assert re.search(r"control\s+500\.0\s+500\.0\s+1000\.0\s+1000", text)
    assert re.search(r"policy\s+0\s+0\s+0/1\s+refused\s+1778000000000000\s+1777000000000000", text)
    assert "policy refused: version 1778000000000000 is not newer than 1777000000000000" in text
    assert re.search(r"chosen pose\s+middle", text) and "pose middle" in text and "(joint 4 limit)" in text
    assert "STALE: no message for 5.0 s" in frame_text(st, now=5.0, stale_after_s=3.0)


# --- the command -------------------------------------------------------------------------------

def _watch_cli(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "ttbot", "watch", *args], capture_output=True, text=True,
                          env=_child_env(), timeout=timeout)


def test_a_udpm_url_gets_a_larger_receive_buffer():
    assert netns.with_receive_buffer(URL) == f"{URL}&recv_buf_size={netns.RECV_BUF_SIZE}"
    assert netns.with_receive_buffer("udpm://239.255.76.67:7667") == \
        f"udpm://239.255.76.67:7667?recv_buf_size={netns.RECV_BUF_SIZE}"
    assert netns.with_receive_buffer(f"{URL}&recv_buf_size=1000") == f"{URL}&recv_buf_size=1000"
    assert netns.with_receive_buffer("file:///a.lcmlog?speed=0") == "file:///a.lcmlog?speed=0"


def test_bad_urls_are_one_clear_line():
    res = _watch_cli("--lcm-url", "nosuchprovider://x", "--once")
    assert res.returncode == 2
    assert "cannot open LCM URL 'nosuchprovider://x'" in res.stderr, res.stderr
    res = _watch_cli("--lcm-url", "memq://", "--once")
    assert res.returncode == 2 and "memq:// is in-process only" in res.stderr, res.stderr


def test_watch_a_recorded_log(rt, tmp_path):
    log = tmp_path / "run.lcmlog"
    run = subprocess.run([str(rt), "--config", str(_default_config()), "--clock", "fast", "--duration", "8",
                          "--lcm-url", "memq://", "--log", str(log), "--summary", str(tmp_path / "s.json"),
                          "--status-interval", "0"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    results = stroke_results(log)
    assert results, "the run judged no stroke"
    t0 = time.monotonic()
    res = _watch_cli("--lcm-url", f"file://{log}?speed=0", "--once", "--duration", "30")
    assert res.returncode == 0, res.stderr
    assert time.monotonic() - t0 < 25, "--once did not stop at the end of the log"
    k = sum(returned(r) for r in results)
    assert re.search(rf"strokes\s+{len(results)}\b", res.stdout), res.stdout
    assert re.search(rf"returned\s+{k}\b", res.stdout), res.stdout
    assert "ENDED (end of the log)" in res.stdout


def _default_config():
    from ttbot import paths

    return paths.default_config()


# Publishes a loop_stats_t on TT_LOOP_STATS every 0.1 s for argv[2] seconds.
LOOP_STATS_PUBLISHER = r"""
import sys, time
import lcm
from ttbot import msgs
lc = lcm.LCM(sys.argv[1])
t0 = time.monotonic()
while time.monotonic() - t0 < float(sys.argv[2]):
    m = msgs.loop_stats_t()
    m.sim_time_s = m.wall_time_s = time.monotonic() - t0
    m.clock_mode = m.CLOCK_MODE_FAST
    lc.publish("TT_LOOP_STATS", m.encode())
    time.sleep(0.1)
"""


@pytest.mark.usefixtures("netns_required")
def test_watch_joins_a_namespace_by_name():
    _kernel_has_netns()
    with netns.private_namespace("ttbot-watch") as ns:
        pub = ns.popen([sys.executable, "-c", LOOP_STATS_PUBLISHER, URL, "8"], env=_child_env())
        try:
            # From outside the namespace: --netns moves the watch in before it opens a socket.
            res = _watch_cli("--netns", ns.name, "--lcm-url", URL, "--once", "--duration", "2")
        finally:
            pub.kill()
            pub.wait()
    assert res.returncode == 0, res.stderr
    assert "● live" in res.stdout and "clock fast" in res.stdout, res.stdout


# --- under tmux, beside ttbot-rt in a private namespace ---------------------------------------

def _kernel_has_netns():
    if not os.path.exists("/proc/self/ns/net"):
        pytest.skip("the kernel has no network namespaces (CONFIG_NET_NS: /proc/self/ns/net is missing)")


class Tmux:
    """A private tmux server (its own socket, no config file) holding one 120 x 40 window."""

    def __init__(self, ns, command: str, env: dict):
        self.base = ["tmux", "-L", f"ttbot-watch-{os.getpid()}-{secrets.token_hex(3)}", "-f", "/dev/null"]
        # Started through the namespace: the server, and the watch in its pane, live in it.
        ns.run(self.base + ["new-session", "-d", "-s", "watch", "-x", "120", "-y", "40", command],
               env=env, check=True, timeout=20)

    def screen(self) -> str:
        return subprocess.run(self.base + ["capture-pane", "-p", "-t", "watch"], capture_output=True, text=True,
                              check=True, timeout=10).stdout

    def wait_for(self, pattern: str, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        while True:
            text = self.screen()
            if re.search(pattern, text):
                return text
            if time.monotonic() > deadline:
                pytest.fail(f"tmux screen never showed {pattern!r} within {timeout} s:\n{text}")
            time.sleep(0.25)

    def keys(self, *keys: str) -> None:
        subprocess.run(self.base + ["send-keys", "-t", "watch", *keys], check=True, timeout=10)

    def kill(self) -> None:
        subprocess.run(self.base + ["kill-server"], capture_output=True, timeout=10)


def _push(ns, version):
    return ns.run([sys.executable, "-m", "ttbot", "model", "push", "racket_tracker",
                   str(_core.default_racket_tracker_model_path()), "--lcm-url", URL, "--version", str(version)],
                  capture_output=True, text=True, env=_child_env(), timeout=60)


def _udp_drops(ns) -> int:
    """Datagrams dropped by the UDP sockets open in `ns` (the last column of /proc/net/udp)."""
    rows = ns.run(["cat", "/proc/net/udp"], capture_output=True, text=True, check=True).stdout.splitlines()[1:]
    return sum(int(r.split()[-1]) for r in rows if r.strip())


def _number(pattern, text):
    m = re.search(pattern, text)
    assert m, f"{pattern!r} not on the screen:\n{text}"
    return m.groups()


@pytest.mark.usefixtures("netns_required")
def test_watch_under_tmux_beside_ttbot_rt(rt, tmp_path):
    import json

    _kernel_has_netns()
    if shutil.which("tmux") is None:
        pytest.fail("tmux is not installed (apt-get install tmux): the dashboard is tested in a tmux pane")
    log, summary = tmp_path / "rt.lcmlog", tmp_path / "rt.summary.json"
    exit_file = tmp_path / "watch.exit"
    env = dict(_child_env(), TERM="xterm-256color")
    # On the fast clock ttbot-rt publishes ~10000 datagrams/s flat out, every one of them reaching
    # the watch's socket; on a shared 2-core machine a starved watch loses strokes (the kernel's
    # count of its drops is in the failure message below). So it runs SCHED_FIFO when this process
    # may (it blocks on its socket between messages, so it starves nobody), else niced up.
    boost = ["chrt", "--fifo", "10"] if subprocess.run(["chrt", "--fifo", "10", "true"],
                                                        capture_output=True).returncode == 0 else ["nice", "-n", "-10"]
    watch = shlex.join([*boost, sys.executable, "-m", "ttbot", "watch", "--lcm-url", URL, "--stale", "1.5"])
    # The exit code goes to a file, and the pane stays open afterwards for the last screen.
    command = f"{watch}; echo $? > {shlex.quote(str(exit_file))}; sleep 120"
    v = 1_000_000
    with netns.private_namespace("ttbot-watch") as ns:
        tmux = Tmux(ns, command, env)
        try:
            tmux.wait_for("waiting for ttbot-rt…", timeout=30)  # subscribed before the run starts
            cmd = [str(rt), "--config", str(_default_config()), "--clock", "fast", "--duration", "40",
                   "--lcm-url", URL, "--log", str(log), "--summary", str(summary), "--status-interval", "0.5",
                   "--seed", "5"]
            proc = start_in_namespace(ns, cmd)
            try:
                tmux.wait_for("● live", timeout=20)
                accepted, older = _push(ns, v), _push(ns, v - 1)
                _, err = proc.communicate(timeout=180)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
            assert proc.returncode == 0, err
            assert accepted.returncode == 0, accepted.stderr
            assert older.returncode == 1, older.stderr
            screen = tmux.wait_for(r"STALE: no message", timeout=20)  # after ttbot-rt's closing message
            print("\n" + screen)
            drops = _udp_drops(ns)  # ttbot-rt and the pushes have exited: the watch's socket
            tmux.keys("C-c")
            deadline = time.monotonic() + 20
            while not (exit_file.is_file() and exit_file.read_text().strip()) and time.monotonic() < deadline:
                time.sleep(0.2)
            after = tmux.screen()
        finally:
            tmux.kill()
    assert exit_file.is_file(), f"the watch did not exit on Ctrl-C:\n{after}"
    assert exit_file.read_text().strip() == "0", after

    # Strokes: the run's own totals (its summary) and its log's last stroke.
    totals = json.loads(summary.read_text())
    judged, k = totals["strokes"]["judged"], totals["strokes"]["returned"]
    assert judged > 0
    assert _number(r"strokes\s+(\d+)", screen) == (str(judged),), f"the watch's socket dropped {drops} datagrams (kernel count)"
    assert _number(r"returned\s+(\d+)", screen) == (str(k),)
    assert _number(r"hit\s+(\d+)", screen) == (str(totals["strokes"]["hit"]),)
    ci = binomtest(k, judged).proportion_ci(method="wilson")
    rate, lo, hi = map(float, _number(r"success\s+([\d.]+) %\s+95 % CI \[([\d.]+), ([\d.]+)\] %", screen))
    assert rate == pytest.approx(100 * k / judged, abs=0.051)
    assert (lo, hi) == pytest.approx((100 * ci.low, 100 * ci.high), abs=0.051)
    last = stroke_results(log)[-1]
    assert _number(r"flight\s+(\d+) \(truth", screen) == (str(last.flight_id),)
    if last.reward_valid:
        assert _number(r"reward\s+R ([-\d.]+)", screen) == (f"{last.reward:.3f}",)
    assert outcome(last) in screen

    # Loop: every task's measured rate at its configured one, the missed counts the summary's.
    for name, t in totals["tasks"].items():
        configured, measured, missed = _number(
            rf"{name}\s+([\d.]+)\s+([\d.]+)\s+[\d.]+\s+\d+\s+[\d.]+\s+[\d.]+\s+[\d.]+\s+(\d+)", screen)
        assert float(configured) == pytest.approx(t["rate_hz"])
        # The fast clock is exact in simulated time: off by at most the one tick per window that a
        # task ticking before or after the stats task in the same step makes, and the display's 0.05.
        assert abs(float(measured) - t["rate_hz"]) <= 1 / RATE_WINDOW + 0.05, (name, measured)
        assert int(missed) == t["missed"]
    assert "clock fast" in screen

    # Models: both pushes arrived, the older one was refused and the pushed one stays in use.
    received, refused, answers, version, in_use = _number(
        r"racket_tracker\s+(\d+)\s+(\d+)\s+(\d+/\d+)\s+refused\s+(\d+)\s+(\d+)", screen)
    assert (received, refused, answers, version, in_use) == ("2", "1", "1/1", str(v - 1), str(v))
    assert "not newer" in screen
