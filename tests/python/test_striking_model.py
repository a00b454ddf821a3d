"""The striking-point database on the wire and on disk (msgs/striking_model_t.lcm,
cpp/wire/striking_model_message.h, python/ttbot/striking/database.py): Python and C++ agree on
the encoding and checksum; a database with NaN, a wrong dimension or more than U_N entries is
refused with the reason; a pushed database is swapped into a running ttbot-rt, whose plans then
carry the pushed database's estimate at the chosen striking point, and a refused one changes
nothing."""

from __future__ import annotations

import json
import struct
import sys
import time

import numpy as np
import pytest

from ttbot import _core, models, msgs, netns, paths
from ttbot.striking.database import Database
from test_netns import _child_env
from test_system import raw_events, start_in_namespace

SIZES_AT = 8 + 8 + 1 + 8 + 8  # fingerprint, utime, kind, version, checksum (wire/model_header.h)
needs_netns = pytest.mark.usefixtures("netns_required")


def _db(n, rng, capacity=100):
    P = np.c_[rng.uniform(-1.9, -1.3, n), rng.uniform(-0.8, 0.8, n), rng.uniform(0.8, 1.3, n)]
    return Database(capacity, np.array([60.0, 120.0, 200.0]), 0.4, P, rng.uniform(-0.5, 1.0, n))


def _resealed(m) -> bytes:
    m.checksum = models.checksum(models.striking_payload(m))
    return m.encode()


@pytest.mark.parametrize("n", [0, 1, 57, 100])
def test_encoding_and_checksum_equal_the_cpp_ones_and_round_trip(n, tmp_path):
    db = _db(n, np.random.default_rng(n))
    data = db.message(version=12, utime=5).encode()
    m = msgs.striking_model_t.decode(data)
    assert m.checksum == _core.striking_model_checksum(data)
    back = Database.decode(data)
    np.testing.assert_array_equal(back.positions, db.positions)
    np.testing.assert_array_equal(back.rewards, db.rewards)
    assert back.capacity == 100 and back.gamma == 0.4 and list(back.sigma_h_inv2) == [60.0, 120.0, 200.0]
    # The file: the same bytes (utime 0), written atomically, read back with ttbot-rt's checks.
    path = db.save(tmp_path / "d.striking", version=3)
    assert not list(tmp_path.glob(".*tmp*"))
    again = Database.load(path)
    np.testing.assert_array_equal(again.positions, db.positions)
    assert models.kind("striking").channel == "TT_MODEL_STRIKING"


def test_bad_databases_are_refused_with_the_reason():
    rng = np.random.default_rng(2)
    good = _db(5, rng, capacity=5).message(version=1)
    cases = {}
    nan = msgs.striking_model_t.decode(good.encode())
    nan.rewards = [float("nan") if i == 3 else r for i, r in enumerate(nan.rewards)]
    cases["rewards\\[3\\] is nan"] = _resealed(nan)
    inf = msgs.striking_model_t.decode(good.encode())
    inf.positions = [list(row) for row in inf.positions]
    inf.positions[1][2] = float("inf")
    cases["positions\\[1\\]\\[2\\] is inf"] = _resealed(inf)
    flat = msgs.striking_model_t.decode(good.encode())
    flat.dim = 2
    flat.positions = [list(row[:2]) for row in flat.positions]
    cases["dim 2"] = _resealed(flat)
    over = msgs.striking_model_t.decode(good.encode())
    over.capacity = 4  # five entries
    cases["n_entries 5 is more than U_N = capacity 4"] = _resealed(over)
    neg = msgs.striking_model_t.decode(good.encode())
    neg.gamma = -0.25
    cases["gamma is -0.25, must be >= 0"] = _resealed(neg)
    sealed = bytearray(good.encode())
    sealed[-3] ^= 1
    cases["checksum"] = bytes(sealed)
    cases["truncated"] = good.encode()[:-8]
    wrong_size = good.encode()
    cases["n_entries 9 is more"] = wrong_size[:SIZES_AT + 4] + struct.pack(">i", 9) + wrong_size[SIZES_AT + 8:]
    for reason, data in cases.items():
        with pytest.raises(ValueError, match=reason):
            Database.decode(data)
    Database.decode(good.encode())  # and the good one passes


# Inside the namespace: pushes each planned message, waits for its answer, prints one JSON line.
PUSHER = r"""
import json, sys, time
import lcm
from ttbot import auth, models
lc = lcm.LCM(sys.argv[1])
for p in json.load(open(sys.argv[2])):
    with models.StatusListener(lc) as answers:
        auth.publish(lc, "TT_MODEL_STRIKING", bytes.fromhex(p["hex"]))
        s = answers.wait(models.kind("striking").kind, p["version"], 5.0)
    print(json.dumps({"name": p["name"], "accepted": s.accepted, "reason": s.reason, "utime": s.utime}), flush=True)
    time.sleep(p.get("then", 0.0))
"""


@needs_netns
def test_a_pushed_database_is_swapped_in_and_a_refused_one_changes_nothing(rt, tmp_path):
    rng = np.random.default_rng(9)
    # Dense over the forehand's striking region: mu varies along H, far from the empty value 1.
    db = Database(100, np.array([100.0, 100.0, 100.0]), 0.25,
                  np.c_[rng.uniform(-2.0, -1.2, 80), rng.uniform(-0.9, 0.3, 80), rng.uniform(0.75, 1.4, 80)],
                  rng.uniform(-0.6, 0.4, 80))
    bad = db.message(version=5)
    bad.rewards = [float("nan")] + list(bad.rewards[1:])
    plan = [{"name": "nan", "hex": _resealed(bad).hex(), "version": 5},
            {"name": "good", "hex": db.message(version=6).encode().hex(), "version": 6, "then": 5.0}]
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    cfg = tmp_path / "learned.yaml"
    # On the realtime clock a loaded host stalls the loop; the supervisor's watchdog would stop the
    # arm at every stall (loop_overrun) and no plan would be made. This test is about the swap, so
    # the watchdog waits its longest here (the supervisor's own tests trip it).
    cfg.write_text(json.dumps({"strike": {"selector": "learned"}, "perception": {"ball_source": "projected"},
                               "safety": {"overrun_periods": 1000}}))
    log = tmp_path / "rt.lcmlog"
    cmd = [str(rt), "--config", str(cfg), "--clock", "realtime", "--duration", "0", "--lcm-url", netns.UDPM_URL,
           "--log", str(log), "--status-interval", "0.5", "--seed", "4"]
    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, cmd)
        try:
            res = ns.run([sys.executable, "-c", PUSHER, netns.UDPM_URL, str(tmp_path / "plan.json")],
                         capture_output=True, text=True, env=_child_env(), timeout=60)
            proc.terminate()
            proc.communicate(timeout=20)
        finally:
            if proc.poll() is None:
                proc.kill()
    assert res.returncode == 0, res.stderr
    answers = {a["name"]: a for a in map(json.loads, res.stdout.splitlines())}
    assert not answers["nan"]["accepted"] and "rewards[0] is nan" in answers["nan"]["reason"]
    assert answers["good"]["accepted"], answers["good"]
    swapped = answers["good"]["utime"]
    plans = [msgs.strike_plan_t.decode(d) for _, _, c, d in raw_events(log) if c == "TT_STRIKE_PLAN"]
    before = [p for p in plans if p.utime < swapped and p.learned_selector]
    after = [p for p in plans if p.utime > swapped + 5000 and p.learned_selector]
    assert len(after) >= 20, (len(before), len(after))
    # Before the swap (the nan push refused): the empty database, mu = 1 everywhere.
    assert all(p.selector_mu == 1.0 for p in before)
    # After: each plan's mu, c, sigma^2 are the pushed database's at its striking point.
    mu, c, var = db.estimate(np.array([p.hit_pos for p in after]))
    # mu's kernel ratios are single precision in ttbot-rt (prediction/kernel_ratio_sums.h).
    np.testing.assert_allclose([p.selector_mu for p in after], mu, atol=2e-6 * np.ptp(db.rewards) + 1e-9)
    np.testing.assert_allclose([p.selector_confidence for p in after], c, atol=1e-9)
    np.testing.assert_allclose([p.selector_var for p in after], var, atol=1e-9)
    assert np.ptp(mu) > 0.05
