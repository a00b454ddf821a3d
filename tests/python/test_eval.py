"""``ttbot eval``: the launcher against the arm in the closed loop (fast clock, in-process).

Small runs (a few serves each) of what the issue's figures measure at scale: the pose designed
for a region returns its balls, a pose far from the ball's region does not (the limitation the
anticipation paper is about), a late move to the right pose costs returns, and the command's
JSON holds the fields it promises.
"""

import json
import subprocess
import sys

import pytest

from ttbot import evaluate


def test_bad_arguments_are_clear_errors():
    with pytest.raises(ValueError, match="unknown region 'left'"):
        evaluate.overrides("left", "forehand", 3, 1, None)
    with pytest.raises(ValueError, match="unknown pose 'lob'"):
        evaluate.overrides("forehand", "lob", 3, 1, None)
    with pytest.raises(ValueError, match="serves must be >= 1"):
        evaluate.overrides("forehand", "forehand", 0, 1, None)


def test_region_presets_reach_their_regions():
    # The launcher presets are calibrated against the robot's regions (strike.regions).
    for region, (az, spread) in evaluate.REGION_AZIMUTH.items():
        text = evaluate.overrides(region, "oracle", 2, 1, 0.1)
        assert f"azimuth_mean_deg: {az}" in text and f"azimuth_spread_deg: {spread}" in text
        assert "policy: oracle" in text and "react_after_s: 0.1" in text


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
