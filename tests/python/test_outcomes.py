"""The anticipation outcomes (python/ttbot/anticipation/outcomes.py, rt/outcome_episode.h): a
recorded ball flown again, every pose x reaction time, files that survive a kill."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ttbot import overrides as ov
from ttbot import paths
from ttbot.anticipation import outcomes as oc
from ttbot.dataset import extract, record
from ttbot.dataset import table as tbl


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """A 25 s rally recording of player A (the data sets' recorder), extracted."""
    from ttbot import _core

    d = tmp_path_factory.mktemp("rec")
    cfg = str(paths.find_default_config())
    r = record.SimRecorder(config=cfg)
    o = ov.merge(r.base_overrides(), {"executive": {"duration_s": 25.0, "seed": 4242}, "world": {"opponent": {"player": "A"}}})
    _core.run_system(cfg, ov.dump(o), str(d / "rec.lcmlog"))
    t = extract.extract_log(d / "rec.lcmlog", 4242)
    assert tbl.n_rows(t, "stroke") >= 4
    return t


def test_the_replayed_ball_crosses_the_plane_at_the_recorded_true_hit(recording):
    """Issue 11's replay check: with the robot out of the way the ball flown again from its
    recorded state after the contact crosses the hitting plane within 1 mm of true_hit, at the
    recorded time (shifted by the episode's whole phase periods)."""
    jobs = oc.stroke_jobs(recording, "train", oc.Settings(), str(paths.find_default_config()), Path("/nonexistent"))
    errors = []
    for job, t_true in zip(jobs, recording["stroke_true_hit_utime"]):
        ball_t = oc._ball_t_us(job["contact_us"], 300_000)
        r = oc.replay_check(job, ball_t, 7, oc.Settings())
        assert r["crossed"], job["true_hit"]
        errors.append(np.linalg.norm(np.asarray(r["cross_pos"]) - np.asarray(job["true_hit"])))
        # The recorded crossing time, on the episode's clock.
        assert r["cross_t"] == pytest.approx((int(t_true) - job["contact_us"] + ball_t) * 1e-6, abs=2e-6)
    assert max(errors) < 1e-3


def test_a_ball_in_play_is_judged_and_an_early_move_to_its_own_pose_returns_it(recording):
    """A stroke to the middle region, the middle pose started 0.3 s before the contact: the arm is
    ready long before the ball comes, the judge decides, and the ball goes back (the launcher's
    matrix has the middle pose on middle balls at 100 %, README)."""
    from ttbot import _core

    middle = [i for i in range(tbl.n_rows(recording, "stroke"))
              if abs(recording["stroke_true_hit"][i][1]) < 0.15 and 0.85 < recording["stroke_true_hit"][i][2] < 1.2]
    assert middle
    jobs = oc.stroke_jobs(tbl.select(recording, middle, np.arange(0)), "train", oc.Settings(),
                          str(paths.find_default_config()), Path("/nonexistent"))
    results = []
    for job in jobs:
        ball_t = oc._ball_t_us(job["contact_us"], 400_000)
        text = ov.dump(ov.merge(oc.overrides(oc.Settings()), {"executive": {"duration_s": ball_t * 1e-6 + 2.5}}))
        r = _core.simulate_episodes(str(paths.find_default_config()), text,
                                    [oc._episode(job, ball_t, 7, "middle", ball_t - 300_000)])[0]
        assert r["judged"] and r["end_t"] < ball_t * 1e-6 + 2.5  # ended at the verdict
        results.append(r)
    assert sum(r["returned"] for r in results) >= 0.8 * len(results)


def test_the_ball_flying_alone_after_the_stroke_gives_the_verdict_of_the_whole_loop(recording):
    """An episode hands the ball's last flight to the ball alone once nothing the robot does can
    change the verdict (rt/outcome_episode.h, fly_alone). Every field of the verdict must be what
    the whole loop (arm, control, perception to the end) gives, for hits and misses alike."""
    from ttbot import _core

    cfg = str(paths.find_default_config())
    jobs = oc.stroke_jobs(recording, "train", oc.Settings(), cfg, Path("/nonexistent"))[:3]
    keys = ("judged", "hit", "over_net", "returned", "landed", "landing", "reward", "min_distance", "refused")
    n_hit = n_miss = 0
    for job in jobs:
        ball_t = oc._ball_t_us(job["contact_us"], 400_000)
        text = ov.dump(ov.merge(oc.overrides(oc.Settings()), {"executive": {"duration_s": ball_t * 1e-6 + 2.5}}))
        taus = np.asarray(job["tau_us"])[::6]
        eps = [oc._episode(job, ball_t, 11, p, ball_t + int(t)) for t in taus for p in oc.POSES]
        fast = _core.simulate_episodes(cfg, text, eps)
        whole = _core.simulate_episodes(cfg, text, [{**e, "fly_alone": False} for e in eps])
        for a, b in zip(fast, whole):
            assert {k: a[k] for k in keys} == {k: b[k] for k in keys}
            # Decided at the same moment: the whole loop stops at the executive's next check after
            # the verdict, up to a control period later.
            assert a["end_t"] == pytest.approx(b["end_t"], abs=2.5e-3)
            n_hit += a["hit"]
            n_miss += not a["hit"]
    assert n_hit > 0 and n_miss > 0, (n_hit, n_miss)


def test_episodes_refuse_bad_input():
    from ttbot import _core

    cfg = str(paths.find_default_config())
    text = ov.dump(ov.merge(oc.overrides(oc.Settings()), {"executive": {"duration_s": 1.0}}))
    good = {"ball_t": 0.1, "pos": [1.6, 0, 0.95], "vel": [-5, 0, 2], "spin": [0, 0, 0], "coefficients": [0.1] * 13,
            "pose": "middle", "move_t": 0.05, "seed": 1}
    with pytest.raises(ValueError, match="coefficients has 12 values, expected 13"):
        _core.simulate_episodes(cfg, text, [{**good, "coefficients": [0.1] * 12}])
    with pytest.raises(ValueError, match="missing spin"):
        _core.simulate_episodes(cfg, text, [{k: v for k, v in good.items() if k != "spin"}])
    with pytest.raises(ValueError, match="not finite"):
        _core.simulate_episodes(cfg, text, [{**good, "pos": [float("nan"), 0, 1]}])
    with pytest.raises(ValueError, match="sideways"):
        _core.simulate_episodes(cfg, text, [{**good, "pose": "sideways"}])
    slow = ov.dump(ov.merge(oc.overrides(oc.Settings()), {"executive": {"duration_s": 1.0, "clock": "realtime"}}))
    with pytest.raises(ValueError, match="clock must be fast"):
        _core.simulate_episodes(cfg, slow, [good])


def _files(d: Path) -> dict:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*.npz"))}


def test_outcome_files_survive_a_kill_and_the_resume_gives_the_same_table(recording, tmp_path):
    """Issue 11: results are written per stroke, atomically; a run killed with SIGKILL and
    resumed ends with the same files as one that was not interrupted, and the loader names the
    files still missing in between."""
    table = tbl.select(recording, np.arange(4), np.arange(0))
    np.savez(tmp_path / "table.npz", **table)
    settings = oc.Settings(reps=1, step=8)
    whole = tmp_path / "whole"
    oc.compute_tables({"train": table}, whole, settings, workers=1)
    want = _files(whole)
    assert len(want) == 4
    # Every stroke's outcomes: one row per reaction time, three poses, one repetition.
    so = oc.load_stroke(whole / next(iter(want)))
    assert so.returned.shape == (len(so.tau_s), 3, 1) and so.replay_error_m < 1e-3
    assert np.all(np.diff(so.tau_s) > 0) and so.tau_s[-1] <= oc.WINDOW_AFTER_S + oc.DECISION_LATENCY_S + 1e-9

    killed = tmp_path / "killed"
    script = (f"import numpy as np; from ttbot.anticipation import outcomes as oc; "
              f"t = dict(np.load({str(tmp_path / 'table.npz')!r})); "
              f"oc.compute_tables({{'train': t}}, {str(killed)!r}, oc.Settings(reps=1, step=8), workers=1)")
    p = subprocess.Popen([sys.executable, "-c", script], env=os.environ.copy())
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list((killed / "train").glob("*.npz")) if (killed / "train").is_dir() else []) < 1:
        time.sleep(0.05)
    p.send_signal(signal.SIGKILL)
    p.wait()
    partial = _files(killed)
    assert 1 <= len(partial) < 4, "the kill came too late to test a resume"
    for name, data in partial.items():  # what is on disk is complete and final
        assert data == want[name]
    with pytest.raises(FileNotFoundError, match="outcome files of set 'train' are missing"):
        oc.load_set(killed, "train", table)
    oc.compute_tables({"train": table}, killed, settings, workers=1)
    assert _files(killed) == want
    with pytest.raises(ValueError, match="other settings"):
        oc.compute_tables({"train": table}, killed, oc.Settings(reps=2, step=8), workers=1)
