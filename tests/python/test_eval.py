"""``ttbot eval``: the launcher against the arm in the closed loop (fast clock, in-process).

Small runs (a few serves each) of what the issue's figures measure at scale: the pose designed
for a region returns its balls, a pose far from the ball's region does not (the limitation the
anticipation paper is about), a late move to the right pose costs returns, and the command's
JSON holds the fields it promises.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from ttbot import _core, evaluate, logs, paths
from ttbot import overrides as ov


def test_bad_arguments_are_clear_errors():
    with pytest.raises(ValueError, match="unknown region 'left'"):
        evaluate.overrides("left", "forehand", 3, 1, None)
    with pytest.raises(ValueError, match="unknown pose 'lob'"):
        evaluate.overrides("forehand", "lob", 3, 1, None)
    with pytest.raises(ValueError, match="serves must be >= 1"):
        evaluate.overrides("forehand", "forehand", 0, 1, None)


def _plane_crossing_y(log, plane_x):
    """Per flight of TT_BALL_TRUTH: y where the ball first crosses x = plane_x towards the robot
    (linear interpolation between the two truth samples around it)."""
    t = logs.read_channel(log, "TT_BALL_TRUTH")
    x, y, fid = t["pos"][:, 0], t["pos"][:, 1], t["flight_id"]
    cross = (x[:-1] > plane_x) & (x[1:] <= plane_x) & (fid[:-1] == fid[1:]) & (t["vel"][1:, 0] < 0) \
        & t["in_play"][1:].astype(bool)
    out = {}
    for i in np.flatnonzero(cross):
        if int(fid[i]) not in out:
            a = (x[i] - plane_x) / (x[i] - x[i + 1])
            out[int(fid[i])] = float(y[i] + a * (y[i + 1] - y[i]))
    return np.array(list(out.values()))


SERVES_PER_PRESET = {"forehand": 4, "middle": 4, "backhand": 4, "spread": 12}


def test_region_presets_reach_their_regions(tmp_path):
    """Every launcher preset's balls cross the robot's hitting plane inside the region it is
    named after (strike.regions of the default config), the spread preset's in all three. The
    robot does not strike and its arm hangs straight down below its base (q = 0, 0.4 m behind the
    plane), since even a resting racket would deflect balls before they cross."""
    config = str(paths.default_config())
    c = _core.load_config(config)
    plane_x = c["strike"]["prediction"]["hitting_plane_x"]
    lo, hi = c["strike"]["regions"]["forehand_below_y"], c["strike"]["regions"]["backhand_above_y"]
    for region, serves in SERVES_PER_PRESET.items():
        log = tmp_path / f"{region}.lcmlog"
        text = ov.dump(ov.merge(evaluate.overrides(region, "middle", serves, seed=5, react_at=None),
                                {"strike": {"enabled": False}, "world": {"wam": {"awaiting_q": [0.0] * 7}}}))
        _core.run_system(config, text, str(log))
        y = _plane_crossing_y(log, plane_x)
        print(f"\n[eval] {region}: y at x = {plane_x} m: {np.round(y, 3).tolist()}")
        assert len(y) == serves, f"{region}: {len(y)} of {serves} serves reached the hitting plane"
        counts = {"forehand": int((y < lo).sum()), "middle": int(((y >= lo) & (y <= hi)).sum()),
                  "backhand": int((y > hi).sum())}
        if region == "spread":
            assert min(counts.values()) >= 2, counts
        else:
            assert counts[region] == serves, counts


def test_forehand_pose_returns_forehand_serves():
    r = evaluate.evaluate("forehand", "forehand", serves=8, seed=3, workers=1)
    print(f"\n[eval] {evaluate.format_result(r)}")
    assert r.serves == 8
    assert r.success_rate >= 0.75 and r.hit_rate >= r.success_rate
    assert r.max_torque_ratio <= 1.0  # saturated at most, never above the motor limit


def test_a_pose_far_from_the_ball_misses_and_the_oracle_does_not():
    far = evaluate.evaluate("backhand", "middle", serves=8, seed=3, workers=1)
    oracle = evaluate.evaluate("backhand", "oracle", serves=8, seed=3, workers=1)
    print(f"\n[eval] {evaluate.format_result(far)}\n[eval] {evaluate.format_result(oracle)}")
    assert far.success_rate <= 0.5
    assert oracle.success_rate >= far.success_rate + 0.4


def test_a_late_reaction_costs_returns():
    early, late = evaluate.reaction_curve([0.0, 0.4], serves=8, region="spread", seed=2, workers=1)
    print(f"\n[eval] reaction 0.0 s: {early.success_rate:.2f}, 0.4 s: {late.success_rate:.2f}")
    assert early.success_rate >= 0.75
    assert late.success_rate <= early.success_rate - 0.5


def test_cli_writes_the_json_it_promises(tmp_path):
    out = tmp_path / "eval.json"
    res = subprocess.run([sys.executable, "-m", "ttbot", "eval", "launcher", "--serves", "3", "--region", "middle",
                          "--pose", "middle", "--workers", "1", "--json", str(out)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "region middle, pose middle" in res.stdout
    d = json.loads(out.read_text())
    assert {"success_rate", "hit_rate", "serves", "mean_reward", "landing_error_mean_m"} <= set(d)
    assert d["serves"] == 3 and 0.0 <= d["success_rate"] <= d["hit_rate"] <= 1.0
