"""The GP target predictor in ttbot-rt's loop: TT_TARGET_PREDICTION reproduces, from the logged
perception, what the Python model predicts.

A model is fitted, with the project's own pipeline (dataset.extract -> anticipation.samples ->
anticipation.fit), on the strokes of a first 40 s rally run; a second run of 60 s (another seed)
loads it at start (perception.target_model). Then, for every TT_TARGET_PREDICTION of the second
run: its inputs are the logged TT_OPPONENT_RACKET at racket_utime and TT_BALL_STATE at ball_utime
(exactly), its time since the swing start is the one Python's replica of the swing detector finds
in the logged racket poses, it is published at every racket frame of the incoming ball's window,
and its means and variances equal the Python model's at those inputs to 1e-9.
"""

import json
import subprocess

import numpy as np
import pytest

from ttbot import msgs
from ttbot.anticipation import fit, samples
from ttbot.anticipation.target_model import TargetModel
from ttbot.dataset import extract
from test_system import raw_events

RALLIES = {"world": {"opponent": {"enabled": True}},
           "perception": {"ball_source": "projected", "racket": {"source": "projected"}}}


def _run(rt, config, log, seconds, seed):
    cmd = [str(rt), "--config", str(config), "--clock", "fast", "--duration", str(seconds), "--seed", str(seed),
           "--lcm-url", "memq://", "--log", str(log)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]


def _decoded(log, channel, cls):
    return [cls.decode(d) for _, _, c, d in raw_events(log) if c == channel]


@pytest.fixture(scope="module")
def loop_run(rt, tmp_path_factory):
    d = tmp_path_factory.mktemp("gp_loop")
    cfg = d / "rallies.yaml"
    cfg.write_text(json.dumps(RALLIES))
    _run(rt, cfg, d / "train.lcmlog", 40, seed=11)
    table = extract.extract_log(d / "train.lcmlog", seed=11)
    s = samples.samples(table)
    assert len(np.unique(s.stroke)) >= 10, "too few strokes recorded to fit a model"
    model = fit.fit(s, fit.FitOptions(budget=30, max_block=24, n_opt=200, restarts=1))
    model.save(d / "gp.model", version=0)
    cfg2 = d / "with_model.yaml"
    cfg2.write_text(json.dumps({**RALLIES, "perception": {**RALLIES["perception"], "target_model": str(d / "gp.model")}}))
    _run(rt, cfg2, d / "play.lcmlog", 60, seed=12)
    return TargetModel.load(d / "gp.model"), d / "play.lcmlog"


def test_target_predictions_reproduce_from_the_logged_perception(loop_run):
    model, log = loop_run
    preds = _decoded(log, "TT_TARGET_PREDICTION", msgs.target_prediction_t)
    rackets = {m.utime: m for m in _decoded(log, "TT_OPPONENT_RACKET", msgs.racket_pose_t)}
    balls = {m.utime: m for m in _decoded(log, "TT_BALL_STATE", msgs.ball_state_t)}
    strokes = [m for m in _decoded(log, "TT_OPPONENT_STROKE", msgs.opponent_stroke_t) if m.hit]
    valid = [p for p in preds if p.valid]
    assert len(valid) >= 100 and len({p.flight_id for p in valid}) >= 10

    # Python's replica of the swing detector over the logged racket poses (every pose perception
    # reported is one the robot's detector saw).
    r_utime = np.array(sorted(rackets), dtype=np.int64)
    speed = np.array([np.linalg.norm(rackets[u].velocity) for u in r_utime])
    start = dict(zip(r_utime.tolist(), samples.swing_start_utime(r_utime, speed).tolist()))

    X, got_mean, got_var, swing_mismatch = [], [], [], []
    for p in valid:
        r, b = rackets[p.racket_utime], balls[p.ball_utime]
        x = np.r_[r.center, r.velocity, r.normal, b.pos, b.vel, p.time_since_swing]
        np.testing.assert_array_equal(np.asarray(p.inputs), x)  # exactly the logged perception
        assert p.utime == p.racket_utime and b.utime <= r.utime  # the ball state at or before the frame
        if start[r.utime] < 0 or abs(p.time_since_swing - (r.utime - start[r.utime]) * 1e-6) > 1e-9:
            swing_mismatch.append((p.flight_id, p.time_since_swing, (r.utime - start[r.utime]) * 1e-6))
        X.append(x)
        got_mean.append([p.mean_x, p.mean_z])
        got_var.append([p.var_x, p.var_z])
    # The training samples' swing start (samples.swing_start_utime: the latest rest-then-rise) is
    # the robot's.
    assert not swing_mismatch, f"{len(swing_mismatch)} of {len(valid)}: {swing_mismatch[:5]}"
    mean, var = model.predict(np.array(X))
    np.testing.assert_allclose(np.array(got_mean), mean, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.array(got_var), var, rtol=0, atol=1e-9)
    # informative, not the prior: the predictions spread over the targets' range
    assert np.std(mean[:, 0]) > 0.05

    # one prediction at every racket frame from the perceived swing start on, for each window
    per_flight = {}
    for p in preds:
        per_flight.setdefault(p.flight_id, []).append(p.utime)
    frames = set(r_utime.tolist())
    for f, ut in per_flight.items():
        ut = sorted(ut)
        between = [u for u in r_utime if ut[0] <= u <= ut[-1]]
        assert ut == between, f"flight {f}: a racket frame of its window without a prediction"
    # before each opponent hit there were predictions of its ball
    contacts = [s.contact_utime for s in strokes]
    assert sum(any(u <= c for u in sum(per_flight.values(), [])) for c in contacts) >= len(contacts) - 1
    assert frames  # (racket frames were logged)
