"""`ttbot model push gp FILE` against a running ttbot-rt (udpm inside a private network namespace,
realtime clock, rallies, the racket from truth plus noise), and a model loaded at start:

- the pushed file is accepted (exit 0); a version not newer is refused (exit 1, the reason on
  stderr) and the model stays; from the accepting tick on the robot publishes TT_TARGET_PREDICTION
  with the pushed version, and each message replays: the same model in Python
  (_core.GpTargetPredictor.from_file) gives the same answer for the inputs it carries;
- ttbot-rt started with perception.target_model = that file predicts from the start, with the
  file's version; a bad file is a configuration error (exit 2) naming the reason.
"""

import json
import subprocess
import sys
import time

import numpy as np
import pytest

from ttbot import _core, models, msgs, netns
from test_gp_core import fitted  # noqa: F401 (the fixture: a PIC model fitted in Python)
from test_netns import _child_env
from test_system import raw_events, start_in_namespace

URL = netns.UDPM_URL
CONFIG = {"world": {"opponent": {"enabled": True}},
          "perception": {"ball_source": "projected", "racket": {"source": "truth_plus_noise"}}}

needs_netns = pytest.mark.usefixtures("netns_required")


def predictions(log):
    return [msgs.target_prediction_t.decode(d) for _, _, c, d in raw_events(log) if c == "TT_TARGET_PREDICTION"]


def assert_replays(preds, model_file, version):
    p = _core.GpTargetPredictor.from_file(str(model_file))
    valid = [m for m in preds if m.valid]
    assert len(valid) > 20, len(valid)
    assert all(m.model_version == version for m in preds)
    X = np.array([m.inputs for m in valid])
    mean, var = p.predict(X)
    np.testing.assert_array_equal(mean, [[m.mean_x, m.mean_z] for m in valid])
    np.testing.assert_array_equal(var, [[m.var_x, m.var_z] for m in valid])


def push_during_run(rt, config, log, kind, model_file, version):
    """Starts ttbot-rt on the realtime clock in a private namespace with `config` (a dict), pushes
    `model_file` as `kind` with `version` through the CLI, then again with version - 1, lets it run
    4 s with the model and stops it; checks that it exited cleanly, that the first push was
    accepted (exit 0) and the second refused as not newer (exit 1, the reason on stderr)."""
    path = log.with_suffix(".yaml")
    path.write_text(json.dumps(config))
    cmd = [str(rt), "--config", str(path), "--clock", "realtime", "--duration", "0", "--lcm-url", URL,
           "--log", str(log), "--status-interval", "0.2", "--seed", "4"]

    def cli(v):
        return ns.run([sys.executable, "-m", "ttbot", "model", "push", kind, str(model_file), "--lcm-url", URL,
                       "--version", str(v)], capture_output=True, text=True, env=_child_env(), timeout=60)

    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, cmd)
        try:
            time.sleep(1.0)
            accepted = cli(version)
            older = cli(version - 1)
            time.sleep(4.0)  # strokes with the model in use
            proc.terminate()
            _, err = proc.communicate(timeout=20)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0, err
    assert accepted.returncode == 0, accepted.stderr
    assert "accepted" in accepted.stdout
    assert older.returncode == 1
    assert f"version {version - 1} is not newer than {version}" in older.stderr, older.stderr


@needs_netns
def test_push_a_gp_model_file_and_start_with_one(rt, fitted, tmp_path):  # noqa: F811
    v = 2_000_000
    model_file = tmp_path / "target.gp"
    model_file.write_bytes(models.encode("gp", {"message": fitted["message"]}, version=v - 10))
    log = tmp_path / "push.lcmlog"
    push_during_run(rt, CONFIG, log, "gp", model_file, v)
    statuses = [msgs.model_status_t.decode(d) for _, _, c, d in raw_events(log) if c == "TT_MODEL_STATUS"]
    accept = next(s for s in statuses if s.accepted)
    assert accept.kind == msgs.model_status_t.KIND_GP and accept.version == v
    preds = predictions(log)
    assert preds and min(m.utime for m in preds) >= accept.utime - 20_000  # none before the model
    assert_replays(preds, model_file, v)

    # The same file loaded at start: predictions from the first stroke on, with the file's version.
    start_cfg = tmp_path / "start.yaml"
    start_cfg.write_text(json.dumps({**CONFIG, "perception": {**CONFIG["perception"],
                                                              "target_model": str(model_file)}}))
    start_log = tmp_path / "start.lcmlog"
    res = subprocess.run([str(rt), "--config", str(start_cfg), "--clock", "fast", "--duration", "6",
                          "--lcm-url", "memq://", "--log", str(start_log)], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    assert_replays(predictions(start_log), model_file, v - 10)

    bad = msgs.gp_target_model_t.decode(model_file.read_bytes())
    bad.noise_var = [0.0, 1e-3]
    bad.checksum = models.checksum(models.gp_payload(bad))
    model_file.write_bytes(bad.encode())
    res = subprocess.run([str(rt), "--config", str(start_cfg), "--clock", "fast", "--duration", "1",
                          "--lcm-url", "memq://"], capture_output=True, text=True, timeout=60)
    assert res.returncode == 2, res.stderr
    assert f"perception.target_model: {model_file}: noise_var[0] is 0, must be > 0" in res.stderr
