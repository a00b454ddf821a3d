"""`ttbot model push policy FILE` against a running ttbot-rt (udpm inside a private network
namespace, realtime clock, rallies, the racket from truth plus noise):

- the pushed file is accepted (exit 0); a version not newer is refused (exit 1, the reason on
  stderr) and the policy stays; from the accepting tick on every TT_DECISION carries the pushed
  version, and each racket-frame step replays: the same model in Python
  (ttbot.anticipation.policy_model) takes the same greedy action at the state it carries.
  The policy: test_policy_core's hand-made one, which waits for a while before each move.
"""

import json
import sys
import time

import numpy as np
import pytest

from ttbot import msgs, netns
from test_netns import _child_env
from test_policy_core import RALLIES, timed  # noqa: F401 (the fixture: a policy that waits, then moves)
from test_system import raw_events, start_in_namespace

URL = netns.UDPM_URL

needs_netns = pytest.mark.usefixtures("netns_required")


@needs_netns
def test_push_a_policy_file(rt, timed, tmp_path):  # noqa: F811
    v = 3_000_000
    model_file = timed.save(tmp_path / "reaction.policy", version=v - 10)
    config = tmp_path / "cfg.yaml"
    config.write_text(json.dumps(RALLIES))
    log = tmp_path / "push.lcmlog"
    cmd = [str(rt), "--config", str(config), "--clock", "realtime", "--duration", "0", "--lcm-url", URL,
           "--log", str(log), "--status-interval", "0.2", "--seed", "4"]

    def cli(version):
        return ns.run([sys.executable, "-m", "ttbot", "model", "push", "policy", str(model_file), "--lcm-url", URL,
                       "--version", str(version)], capture_output=True, text=True, env=_child_env(), timeout=60)

    with netns.private_namespace() as ns:
        proc = start_in_namespace(ns, cmd)
        try:
            time.sleep(1.0)
            accepted = cli(v)
            older = cli(v - 1)
            time.sleep(4.0)  # strokes with the policy in use
            proc.terminate()
            out, err = proc.communicate(timeout=20)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0, err
    assert accepted.returncode == 0, accepted.stderr
    assert "accepted" in accepted.stdout
    assert older.returncode == 1
    assert f"version {v - 1} is not newer than {v}" in older.stderr, older.stderr
    events = raw_events(log)
    statuses = [msgs.model_status_t.decode(d) for _, _, c, d in events if c == "TT_MODEL_STATUS"]
    accept = next(s for s in statuses if s.accepted)
    assert accept.kind == msgs.model_status_t.KIND_POLICY and accept.version == v
    decisions = [msgs.decision_t.decode(d) for _, _, c, d in events if c == "TT_DECISION"]
    after = [d for d in decisions if d.utime > accept.utime]
    assert all(d.policy_version == 0 for d in decisions if d.utime < accept.utime)
    assert all(d.policy_version == v for d in after)
    racket = [d for d in after if d.step_source == msgs.decision_t.SOURCE_RACKET_FRAME]
    assert len(racket) > 5, len(racket)
    np.testing.assert_array_equal([d.action for d in racket], timed.greedy(np.array([d.state for d in racket])))
