"""`ttbot model push policy FILE` against a running ttbot-rt (udpm inside a private network
namespace, realtime clock, rallies, the racket from truth plus noise):

- the pushed file is accepted (exit 0); a version not newer is refused (exit 1, the reason on
  stderr) and the policy stays; from the accepting tick on every TT_DECISION carries the pushed
  version, and each racket-frame step replays: the same model in Python
  (ttbot.anticipation.policy_model) takes the same greedy action at the state it carries.
  The policy: test_policy_core's hand-made one, which waits for a while before each move.
"""

import numpy as np
import pytest

from ttbot import msgs
from test_gp_push import push_during_run
from test_policy_core import RALLIES, timed  # noqa: F401 (the fixture: a policy that waits, then moves)
from test_system import raw_events

needs_netns = pytest.mark.usefixtures("netns_required")


@needs_netns
def test_push_a_policy_file(rt, timed, tmp_path):  # noqa: F811
    v = 3_000_000
    model_file = timed.save(tmp_path / "reaction.policy", version=v - 10)
    log = tmp_path / "push.lcmlog"
    push_during_run(rt, RALLIES, log, "policy", model_file, v)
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
