"""The anticipation MDP's states from a data set (python/ttbot/anticipation/mdp_states.py): the
state the policy is learned on must be the state ttbot-rt computes in the loop."""

from __future__ import annotations

import numpy as np
import pytest

from ttbot import msgs, overrides as ov
from ttbot import paths
from ttbot.anticipation import fit, mdp_states
from ttbot.anticipation import outcomes as oc
from ttbot.anticipation import samples as smp
from ttbot.dataset import extract, record
from ttbot.dataset import table as tbl
from ttbot.logs import iter_events


def _record(tmp, seed, duration, extra=None):
    from ttbot import _core

    cfg = str(paths.find_default_config())
    r = record.SimRecorder(config=cfg)
    o = ov.merge(r.base_overrides(), {"executive": {"duration_s": duration, "seed": seed},
                                      "world": {"opponent": {"player": "A"}}})
    if extra:
        o = ov.merge(o, extra)
    log = tmp / f"rec_{seed}.lcmlog"
    _core.run_system(cfg, ov.dump(o), str(log))
    return log, extract.extract_log(log, seed)


@pytest.fixture(scope="module")
def loop_run(tmp_path_factory):
    """A small GP fitted on one recording, then a second recording with that GP in the loop: its
    log's TT_DECISION states and its data set's rows, for the same racket frames."""
    d = tmp_path_factory.mktemp("mdp")
    _, first = _record(d, 5151, 30.0)
    s = smp.samples(first)
    model = fit.fit(s, fit.FitOptions(budget=20, max_block=32, n_opt=200, restarts=1))
    path = model.save(d / "gp.model", version=1)
    log, table = _record(d, 5252, 20.0, {"perception": {"target_model": str(path)}})
    decisions = []
    for _, e in iter_events(log):
        if e.channel == "TT_DECISION":
            m = msgs.decision_t.decode(e.data)
            if m.step_source == msgs.decision_t.SOURCE_RACKET_FRAME:
                decisions.append(m)
    return model, table, decisions


def test_the_states_are_those_the_loop_computes(loop_run):
    """Every racket-frame decision the loop took during a recorded stroke: the offline state of
    that frame (swing, GP mean and variance, racket) equals what TT_DECISION carried."""
    model, table, decisions = loop_run
    since = smp.swing_since(table)
    by_utime = {}
    for lo, m in zip(table["stroke_series_start"], table["stroke_series_len"]):
        for r in range(int(lo), int(lo + m)):
            by_utime[int(table["sample_utime"][r])] = r
    pairs = [(d, by_utime[d.observation_utime]) for d in decisions if d.observation_utime in by_utime]
    assert len(pairs) >= 50, len(pairs)
    offline = mdp_states.decision_states(table, model, np.array([r for _, r in pairs]), since)
    loop = np.array([d.state for d, _ in pairs])
    cols = list(range(0, 18))  # swing, target prediction, racket
    np.testing.assert_allclose(offline[:, cols], loop[:, cols], rtol=0, atol=1e-6)
    assert offline[:, 2].mean() > 0.5  # the predictions are mostly valid, not all 0 == 0
    assert np.ptp(offline[:, 3]) > 0.05  # and they move


def test_frame_inputs_are_the_gp_training_inputs(loop_run):
    """At a training instant the frame's inputs are the GP's sample inputs (samples.features):
    the model is queried on what it was trained on."""
    _, table, _ = loop_run
    since = smp.swing_since(table)
    t_before = smp.TRAIN_TIMES[3]
    X = smp.features(table, t_before, None, since)
    cut = table["stroke_contact_utime"] - int(round(t_before * 1e6))
    checked = 0
    for i in range(len(X)):
        lo, m = int(table["stroke_series_start"][i]), int(table["stroke_series_len"][i])
        j = int(np.searchsorted(table["sample_utime"][lo:lo + m], cut[i], side="right")) - 1
        if j < 0 or not np.isfinite(X[i]).all():
            continue
        np.testing.assert_array_equal(mdp_states.frame_inputs(table, [lo + j], since)[0], X[i])
        checked += 1
    assert checked >= 3


def test_episodes_join_the_outcome_tables_frame_by_frame_and_refuse_others(loop_run):
    _, table, _ = loop_run
    model = loop_run[0]
    since = smp.swing_since(table)
    sos = []
    for i in range(tbl.n_rows(table, "stroke")):
        rows = oc.decision_frames(table, i, since, 2)
        T = len(rows)
        sos.append(oc.StrokeOutcomes(tau_s=np.linspace(-0.3, 0.3, T), frame_utime=table["sample_utime"][rows],
                                     returned=np.ones((T, 3, 2), bool), replay_error_m=0.0,
                                     stroke_seed=int(table["stroke_seed"][i]), stroke_id=int(table["stroke_stroke_id"][i]),
                                     rally_id=int(table["stroke_rally_id"][i])))
    se = mdp_states.set_episodes(table, sos, model)
    assert len(se) == len(sos)
    for e, so, d in zip(se.episodes, sos, se.decision_states):
        assert e.states.shape == (len(so.tau_s), len(mdp_states.STATE_INDEX))
        np.testing.assert_array_equal(e.states, d[:, list(mdp_states.STATE_INDEX)])
        assert (e.outcomes == 1).all()
    # A table of other frames (another data set's) is refused, and so is a swapped stroke.
    bad = list(sos)
    bad[0] = oc.StrokeOutcomes(**{**sos[0].__dict__, "frame_utime": sos[0].frame_utime + 1})
    with pytest.raises(ValueError, match="frames are not the data set's"):
        mdp_states.set_episodes(table, bad, model)
    with pytest.raises(ValueError, match="the outcome table is of stroke"):
        mdp_states.set_episodes(table, sos[::-1], model)
    with pytest.raises(ValueError, match="not in a data set"):
        mdp_states.set_episodes(table, sos, model, state_index=(0, 3, 25))
