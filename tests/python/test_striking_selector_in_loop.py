"""strike.selector learned (prediction/learned_striking_selector.h) in ttbot-rt: with its empty
database every candidate's estimate is 1 and its draw N(1, gamma), so the robot strikes at points
spread along H, where the virtual plane strikes at x = x_h every time; the launcher's balls are
still returned."""

from __future__ import annotations

import numpy as np
import pytest

from ttbot import msgs, overrides as ov, paths
from ttbot.logs import iter_events


def _run(tmp_path, selector, extra=None):
    from ttbot import _core

    o = ov.merge({"executive": {"clock": "fast", "duration_s": 16.0, "seed": 3}, "strike": {"selector": selector}},
                 ov.merge(ov.fast_vision(), ov.in_process_wire()))
    if extra:
        o = ov.merge(o, extra)
    log = tmp_path / f"{selector}.lcmlog"
    _core.run_system(str(paths.default_config()), ov.dump(o), str(log))
    events = [(e.channel, e.data) for _, e in iter_events(log)]
    results = [msgs.stroke_result_t.decode(d) for c, d in events if c == "TT_STROKE_RESULT"]
    plans = [msgs.strike_plan_t.decode(d) for c, d in events if c == "TT_STRIKE_PLAN"]
    x = np.array([p.hit_pos[0] for p in plans if p.safe and not p.reason])
    return results, x, plans


def test_the_learned_selector_strikes_along_h_and_the_virtual_plane_at_the_plane(tmp_path):
    res_v, x_v, plans_v = _run(tmp_path, "virtual_plane")
    res_l, x_l, plans_l = _run(tmp_path, "learned")
    plane = -1.6
    assert np.abs(x_v - plane).max() < 1e-9
    assert np.percentile(x_l, 95) - np.percentile(x_l, 5) > 0.1  # drawn along H, not at the plane
    assert len(res_l) >= 5
    returned = sum(r.hit and r.over_net and r.on_opponent_half for r in res_l)
    assert returned >= 0.7 * len(res_l), (returned, len(res_l))
    # TT_STRIKE_PLAN carries what was behind each choice: with the empty database mu = 1, c = 0,
    # sigma^2 = gamma (0.25 by default), and the winning draw is the largest of |H| normals.
    assert not any(p.learned_selector for p in plans_v)
    assert all(p.learned_selector and p.selector_mu == 1.0 and p.selector_confidence == 0.0
               and p.selector_var == 0.25 for p in plans_l)
    draws = np.array([p.selector_draw for p in plans_l])
    assert np.median(draws) > 1.0 + 0.5 * 1.5  # the max of ~100+ draws of N(1, 0.5^2) is ~2.3


def test_a_bad_striking_config_names_its_key():
    from ttbot import _core

    with pytest.raises(_core.ConfigError, match="strike.striking.gamma"):
        _core.load_config(str(paths.default_config()), ov.dump({"strike": {"striking": {"gamma": -1}}}))
    with pytest.raises(_core.ConfigError, match="strike.selector"):
        _core.load_config(str(paths.default_config()), ov.dump({"strike": {"selector": "sideways"}}))
