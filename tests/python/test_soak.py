"""`ttbot soak` (issue 13, part 6), two minutes of it, and the parts it counts with.

The 2-minute soak: ttbot-rt plays rallies on the fast clock in a private namespace while the soak
pushes a model every 4 s (each kind in turn, two variants each) and decodes everything published.
It must show 0 NaN/Inf, 0 publisher drops, nothing lost on the way (ttbot-rt's own published
count = received + what the kernel dropped at the soak's socket, and any gap in the 500 Hz robot
state or a camera's frame numbers among those), every push accepted (one may go unanswered only
when the kernel dropped datagrams at ttbot-rt's own sockets), 0 missed deadlines on the fast
clock, and the robot state at the control rate of the simulated time covered (the independent
check that the counts are the loop's).

Memory: ttbot-rt locks its memory (mlockall), so RSS follows its allocations. The bound here is on
the rise after a 40 s warm-up over the remaining ~80 s: 8 MB. RSS moves in steps of an allocator's
arena growth (~3 MB steps seen in the first minute), so a slope fitted over 80 s carries an error
of tens of MB/h and cannot test the 1 MB/h goal (80 s at 1 MB/h is 0.02 MB); that is the 1-hour
command's job (README). What 8 MB in 80 s catches is a leak per message or per frame (a few
hundred bytes a message at ~8000 messages a second is > 100 MB), or a model per swap kept alive
at scale.
"""

import json
import math
import subprocess
import sys
import time

import numpy as np
import pytest

from ttbot import msgs
from ttbot.soak import memory
from ttbot.soak.monitor import SequenceGaps, SoakMonitor
from ttbot.soak.nonfinite import count_nonfinite
from test_netns import _child_env

needs_netns = pytest.mark.usefixtures("netns_required")

DURATION_S = 120
WARMUP_S = 40
SWAP_EVERY_S = 4
RSS_RISE_BOUND_MB = 8.0


# --- the parts ---------------------------------------------------------------------------------

def test_nonfinite_counts_every_nan_and_inf_in_a_message():
    m = msgs.loop_stats_t()
    m.n_tasks = 3
    m.name = ["a", "b", "c"]
    m.rate_hz = [1.0, math.nan, 2.0]
    m.ticks = [1, 2, 3]
    m.period_error_mean_ms = [math.inf, -math.inf, 0.0]  # fsum of inf and -inf raises: counted one by one
    m.period_error_p99_ms = [1e308, 1e308, 0.0]  # finite values whose sum overflows: none counted
    m.period_error_max_ms = m.exec_time_mean_ms = m.exec_time_max_ms = [0.0] * 3
    m.missed = [0, 0, 0]
    m.n_inputs, m.input_channel, m.input_received, m.input_refused = 0, [], [], []
    m.sim_time_s, m.wall_time_s = math.nan, 1.0
    assert count_nonfinite(m) == 4
    r = msgs.robot_state_t()
    assert count_nonfinite(r) == 0
    r.q = [0.0] * 6 + [math.nan]
    r.racket_normal = [math.inf, 0.0, 1.0]
    assert count_nonfinite(r) == 2
    # Decoding keeps NaN: what the soak counts is what came over the wire.
    assert count_nonfinite(msgs.robot_state_t.decode(r.encode())) == 2


def test_slope_and_its_error_against_scipy():
    from scipy import stats

    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0, 3600, 400))
    y = 170.0 + 0.5 / 3600 * t + rng.normal(0, 0.2, len(t))
    b, se = memory.slope(t.tolist(), y.tolist())
    ref = stats.linregress(t, y)
    assert b == pytest.approx(ref.slope, rel=1e-9) and se == pytest.approx(ref.stderr, rel=1e-9)
    # The trend in MB/h finds the 0.5 MB/h put in, within 3 standard errors.
    tr = memory.trend(list(zip(t, y)), warmup_s=360.0)
    assert abs(tr["slope_mb_per_h"] - 0.5) < 3 * tr["slope_se_mb_per_h"] < 0.5
    assert tr["samples_after_warmup"] == int((t >= 360).sum())


def test_sequence_gaps_count_the_missing_members():
    g = SequenceGaps(2000)
    for u in [0, 2000, 4000, 10000, 12000, 12000, 14000]:  # 6000 and 8000 missing, 12000 twice
        g.add(u)
    assert (g.missing, g.out_of_order) == (2, 1)


def test_monitor_reads_the_loop_and_the_answers():
    mon = SoakMonitor()
    s = msgs.model_status_t()
    s.kind, s.version, s.accepted, s.reason = 2, 7, True, ""
    mon.on_message("TT_MODEL_STATUS", s)
    res = msgs.stroke_result_t()
    res.hit, res.over_net, res.on_opponent_half = True, True, False
    mon.on_message("TT_STROKE_RESULT", res)
    assert (mon.strokes, mon.returned, len(mon.statuses)) == (1, 0, 1)


def test_misses_are_matched_in_time():
    """The side by side's attribution: a miss of one loop within the window of the other's is
    counted as shared (the host held both), the rest as the loop's alone; counts, not events."""
    from ttbot.soak.realtime import coincidence

    control = [[10.000, 1], [10.500, 3], [11.0, 1]]
    bare = [[10.003, 2], [10.9965, 1], [20.0, 1]]
    assert coincidence(control, bare, 0.004) == {"with_the_other": 2, "alone": 3}  # 10.0 and 11.0
    assert coincidence(bare, control, 0.004) == {"with_the_other": 3, "alone": 1}
    assert coincidence(control, [], 0.004) == {"with_the_other": 0, "alone": 5}
    assert coincidence(control, bare, 0.6) == {"with_the_other": 5, "alone": 0}


def test_rate_ratio_interval_against_clopper_pearson():
    """The control/bare miss-rate ratio's 95 % interval (Wilson, conditional on the total) against
    the exact Clopper-Pearson interval of the same binomial, mapped the same way."""
    from scipy.stats import beta

    from ttbot.soak.realtime import rate_ratio

    for c, t_c, b, t_b in [(67, 180.0, 65, 179.0), (30, 180.0, 19, 179.0), (5, 60.0, 40, 60.0)]:
        q = rate_ratio(c, t_c, b, t_b)
        assert q["ratio"] == pytest.approx((c / t_c) / (b / t_b))
        n = c + b
        cp = [beta.ppf(0.025, c, n - c + 1), beta.ppf(0.975, c + 1, n - c)]
        ref = [(p / (1 - p)) * (t_b / t_c) for p in cp]
        assert q["ci95"][0] < q["ratio"] < q["ci95"][1]
        # Wilson is a little narrower than the exact interval, never by much at these counts.
        assert ref[0] <= q["ci95"][0] * 1.02 and q["ci95"][0] <= ref[0] * 1.4
        assert q["ci95"][1] <= ref[1] * 1.02 and ref[1] <= q["ci95"][1] * 1.25
    assert rate_ratio(0, 60.0, 0, 60.0)["ci95"] == [0.0, float("inf")]


def test_realtime_priorities_leave_room_above_the_control_thread():
    """Pinned, the bare loop runs above everything of ttbot-rt's on its CPU: N + 1 above the loop's
    thread, N + 2 with the control thread (at N + 1). So N may be at most 98, or 97 with the thread."""
    from ttbot.soak.realtime import RealtimeOptions, side_by_side

    with pytest.raises(ValueError, match=r"\[1, 97\]"):
        side_by_side(RealtimeOptions(duration=1.0, rt_priority=98, cpu=0, control_thread=True))
    with pytest.raises(ValueError, match=r"\[1, 98\]"):
        side_by_side(RealtimeOptions(duration=1.0, rt_priority=99, cpu=0))


def test_pinned_loops_sit_half_a_period_apart_either_way_round():
    from ttbot.soak.realtime import RealtimeOptions, phases_us

    assert phases_us(RealtimeOptions(cpu=1, rt_priority=50), 500.0) == (0.0, 1000.0)
    assert phases_us(RealtimeOptions(cpu=1, rt_priority=50, swap_phase=True), 500.0) == (1000.0, 0.0)
    assert phases_us(RealtimeOptions(), 500.0) == (-1.0, -1.0)


def test_bare_loop_accounts_for_every_release(rt):
    """ttbot-bare-loop (the realtime side-by-side's reference loop) over 2 s at 250 Hz: 500 releases,
    each either run as a tick or skipped after an overrun and counted missed (a missed tick that
    ran is in both), and the executive's time ends at the last release before 2 s."""
    from ttbot.soak.realtime import bare_loop_binary

    p = subprocess.run([str(bare_loop_binary(rt)), "--seconds", "2", "--rate-hz", "250", "--no-lock-memory"],
                       capture_output=True, text=True, timeout=30)
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    assert r["rate_hz"] == 250 and r["scheduling"] == "SCHED_OTHER" and r["mlockall"] is False
    assert 500 - r["missed"] <= r["ticks"] <= 500
    assert r["period_error_p50_ms"] <= r["period_error_p99_ms"] <= r["period_error_p999_ms"] <= r["period_error_max_ms"]
    assert 1.99 <= r["wall_s"] < 2.5
    # Each miss is also an event [CLOCK_MONOTONIC s, count] found during the run, in time order.
    ev = r["missed_events_monotonic_s"]
    assert sum(n for _, n in ev) == r["missed"]
    assert all(n >= 1 for _, n in ev) and [t for t, _ in ev] == sorted(t for t, _ in ev)
    assert all(0 < time.monotonic() - t < 30 for t, _ in ev)
    # Beside each event, the missed tick's start lateness: a tick that starts a period late ends late.
    late = r["missed_events_lateness_ms"]
    assert len(late) == len(ev) and all(x >= 0 for x in late)
    bad = subprocess.run([str(bare_loop_binary(rt)), "--seconds", "1", "--rate-hz", "0"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--rate-hz" in bad.stderr


# --- two minutes of it ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def soaked(rt, netns_required, tmp_path_factory):
    out = tmp_path_factory.mktemp("soak") / "soak.json"
    env = _child_env()
    env["TTBOT_RT"] = str(rt)
    p = subprocess.run([sys.executable, "-m", "ttbot", "soak", "--duration", str(DURATION_S), "--warmup", str(WARMUP_S),
                        "--swap-every", str(SWAP_EVERY_S), "--sample-every", "1", "--progress-every", "30",
                        "--json", str(out)], capture_output=True, text=True, env=env, timeout=DURATION_S + 240)
    print(p.stdout)
    assert p.returncode == 0, p.stdout + p.stderr
    return json.loads(out.read_text())


@needs_netns
def test_soak_nothing_lost_no_nan(soaked):
    m = soaked["messages"]
    assert soaked["nonfinite"]["total"] == 0, soaked["nonfinite"]
    assert m["publisher_dropped"] == 0 and m["publisher_dropped_summary"] == 0
    assert m["undecodable"] == 0
    # Every message ttbot-rt published reached the soak's socket: what did not arrive, the kernel
    # dropped there for want of buffer (a stall of the machine, not of ttbot-rt; 0 on a quiet one,
    # ~1 % in one ~1 s stall seen beside a second soak and compiles), and the sequence gaps are
    # among those.
    assert m["received"] > 100_000
    assert m["lost_unexplained"] == 0, (m["published"], m["received"], m["kernel_drops"])
    lost = m["lost_on_receive"]
    assert lost <= 0.05 * m["published"], "more than 5 % dropped on receive: the soak could not keep up"
    assert m["robot_state_out_of_order"] == 0
    assert m["robot_state_gaps"] + sum(m["camera_frame_gaps"].values()) <= lost
    assert len(m["camera_frame_gaps"]) == 4
    if lost == 0:
        assert m["robot_state_gaps"] == 0 and not any(m["camera_frame_gaps"].values())
    # The robot state comes every control tick: as many as 500 Hz x the simulated time covered.
    sim = soaked["sim_time_s"]
    assert sim > 60, "the fast clock covered less than a minute in two"
    assert abs(m["per_channel"]["TT_ROBOT_STATE"] + m["robot_state_gaps"] - 500 * sim) <= 500 * 0.01 * sim
    assert soaked["tasks"]["control"]["ticks"] == pytest.approx(500 * sim, rel=0.01)


@needs_netns
def test_soak_every_swap_accepted_no_deadline_missed(soaked):
    sw = soaked["swaps"]
    assert sw["pushed"] >= DURATION_S // SWAP_EVERY_S - 3
    assert sw["refused"] == 0, sw["refusal_reasons"]
    # A push may go unanswered only if the kernel dropped datagrams on ttbot-rt's listening sockets.
    if soaked["messages"]["kernel_drops"]["ttbot_rt_sockets"] == 0:
        assert sw["unanswered"] == 0
    assert sw["accepted"] == sw["pushed"] - sw["unanswered"] >= sw["pushed"] - 2
    assert all(k["pushed"] >= 4 and k["accepted"] >= k["pushed"] - 1 for k in sw["per_kind"].values()), sw["per_kind"]
    # ttbot-rt's own input counters saw each answered push arrive once, none refused.
    pushed_per_channel = {"TT_MODEL_RACKET_TRACKER": "racket_tracker", "TT_MODEL_GP": "gp",
                          "TT_MODEL_POLICY": "policy", "TT_MODEL_STRIKING": "striking"}
    for channel, kind in pushed_per_channel.items():
        row, k = soaked["inputs"][channel], sw["per_kind"][kind]
        assert row["refused"] == 0 and row["received"] == k["accepted"], (channel, row)
    assert soaked["tasks"] and all(t["missed"] == 0 for t in soaked["tasks"].values()), soaked["tasks"]
    assert soaked["play"]["rallies"] > 5 and soaked["play"]["strokes"] > 5


@needs_netns
def test_soak_memory_bounded_after_warmup(soaked):
    mem = soaked["memory"]
    assert mem["samples_after_warmup"] >= 0.8 * (DURATION_S - WARMUP_S)
    print(f"RSS {mem['rss_after_warmup_mb']:.1f} MB after warm-up, max {mem['max_above_warmup_mb']:+.2f} MB above, "
          f"slope {mem['slope_mb_per_h']:+.1f} +- {mem['slope_se_mb_per_h']:.1f} MB/h")
    assert 50 < mem["rss_after_warmup_mb"] < 2000, "not ttbot-rt's resident memory"
    assert mem["max_above_warmup_mb"] < RSS_RISE_BOUND_MB
