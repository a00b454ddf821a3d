"""ttbot.dataset against synthetic logs written here (known strokes, series and targets), plus
small real recordings: a build on the process pool and on a Dask cluster, and one interrupted."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass

import lcm
import numpy as np
import pytest

from ttbot import cli, logs, paths
from ttbot.dataset import build, extract, loader, manifest, record, sets, stats
from ttbot.dataset import table as tbl
from ttbot.msgs import ball_state_t, opponent_stroke_t, racket_pose_t, rally_t

T0 = 10_000_000  # [us]
RACKET_DT = 16_667  # 60 Hz
BALL_DT = 5_000  # 200 Hz
BALL_OFFSET = 3_000  # ball states fall between racket samples: "latest at or before" matters
STROKE_GAP = 1_200_000  # one stroke every 1.2 s
RALLY_GAP = 500_000


def _synthetic(seed, player="A", n_rallies=4):
    """Messages of a made-up run and the usable strokes they contain.

    Rally r has 1 + (r % 2) strokes; the first stroke of rally 2 misses the ball (so neither it
    nor its rally is usable) and the last stroke of rally 3 never reaches the robot's plane.
    """
    rng = np.random.default_rng(seed)
    strokes, rallies = [], []
    t, sid = T0 + 150_000, 0  # the first series would start before the log: it is cut
    for r in range(1, n_rallies + 1):
        first = sid + 1
        start = t
        n = 1 + (r % 2)
        for k in range(n):
            sid += 1
            m = opponent_stroke_t()
            m.stroke_id, m.rally_id, m.flight_id = sid, r, 100 + sid
            m.player_index, m.player = "ABCDE".index(player), player
            m.start_utime, m.forward_utime, m.contact_utime = t, t + 300_000, t + 500_000
            m.late_change = bool(rng.random() < 0.3)
            m.change_utime = t + 350_000 if m.late_change else 0
            m.first_target = rng.uniform(-0.6, 0.6, 2).tolist()
            m.target = rng.uniform(-0.6, 0.6, 2).tolist()
            m.hit = not (r == 2 and k == 0)
            m.has_true_hit = not (r == 3 and k == n - 1)
            m.true_hit = [-1.7, float(rng.uniform(-0.7, 0.7)), float(rng.uniform(0.8, 1.3))]
            m.target_region = int(stats.region_of(m.true_hit[1]))
            m.true_hit_vel = rng.normal(size=3).tolist()
            m.true_hit_utime = t + 1_000_000
            m.ball_pos, m.ball_vel = rng.normal(size=3).tolist(), rng.normal(size=3).tolist()
            m.ball_utime, m.ball_spin = m.contact_utime + 1_000, rng.normal(size=3).tolist()
            m.ball_coefficients = rng.uniform(0.0, 1.0, 13).tolist()
            m.utime = m.contact_utime + 1_000
            strokes.append(m)
            t += STROKE_GAP
        m = rally_t()
        m.rally_id, m.player_index, m.player = r, "ABCDE".index(player), player
        m.start_utime, m.utime = start, t - STROKE_GAP + 700_000
        m.opponent_strokes, m.robot_returns, m.ended_by, m.first_stroke_id = n, n - 1, 0, first
        rallies.append(m)
        t += RALLY_GAP
    end = t

    rackets = []
    for i in range((end - T0) // RACKET_DT):
        m = racket_pose_t()
        m.utime, m.owner, m.source = T0 + i * RACKET_DT, 1, 1
        m.center = rng.normal(size=3).tolist()
        m.normal = rng.normal(size=3).tolist()
        m.velocity = rng.normal(size=3).tolist()
        m.confidence = 1.0
        rackets.append(m)
    balls = []
    for i in range((end - T0 - BALL_OFFSET) // BALL_DT):
        m = ball_state_t()
        m.utime = T0 + BALL_OFFSET + i * BALL_DT
        m.pos, m.vel = rng.normal(size=3).tolist(), rng.normal(size=3).tolist()
        m.flight_id = i // 100
        balls.append(m)
    return strokes, rallies, rackets, balls


def write_synthetic_log(path, seed, player="A", n_rallies=4):
    strokes, rallies, rackets, balls = _synthetic(seed, player, n_rallies)
    events = ([(m.utime, 0, "TT_OPPONENT_RACKET", m) for m in rackets]
              + [(m.utime, 1, "TT_BALL_STATE", m) for m in balls]
              + [(m.utime, 2, "TT_OPPONENT_STROKE", m) for m in strokes]
              + [(m.utime, 3, "TT_RALLY", m) for m in rallies])
    log = lcm.EventLog(str(path), "w", overwrite=True)
    for utime, _, channel, m in sorted(events, key=lambda e: (e[0], e[1])):
        log.write_event(utime, channel, m.encode())
    log.close()
    return strokes, rallies, rackets, balls


@dataclass(frozen=True)
class FakeRecorder:
    """Writes a synthetic log per job; `truncate_set` cuts that set's first log mid-event."""

    n_rallies: int = 4
    truncate_set: str = ""

    def config_text(self):
        return "fake: {n_rallies: %d}\n" % self.n_rallies

    def record(self, job):
        write_synthetic_log(job.log_path, job.seed, job.player, self.n_rallies)
        if job.set_name == self.truncate_set and job.k == 0:
            size = os.path.getsize(job.log_path)
            with open(job.log_path, "r+b") as f:
                f.truncate(size * 2 // 3 + 7)  # almost surely inside an event


def small_specs():
    return [
        sets.SetSpec("knowledge_base", sets.STROKES, (sets.Part("A", 9, 0),), 10.0, 4.0),
        sets.SetSpec("train", sets.RALLIES, (sets.Part("A", 5, 1),), 10.0, 3.0),
        sets.SetSpec("test", sets.RALLIES, (sets.Part("A", 4, 2),), 10.0, 3.0),
        sets.SetSpec("other_players", sets.RALLIES, (sets.Part("B", 2, 3), sets.Part("C", 2, 4)), 10.0, 3.0),
    ]


def _build(out, recorder=FakeRecorder(), seed=7, workers=1, specs=None):
    return build.build(out, seed=seed, workers=workers, recorder=recorder, specs=specs or small_specs())


# --- extraction ---------------------------------------------------------------------------

def test_extraction_gives_exactly_the_usable_strokes_and_their_series(tmp_path):
    path = tmp_path / "run.lcmlog"
    strokes, rallies, rackets, balls = write_synthetic_log(path, seed=3)
    t = extract.extract_log(path, seed=3)

    usable = [s for s in strokes if s.hit and s.has_true_hit]
    assert len(usable) < len(strokes)  # the test covers the filter
    assert t["stroke_stroke_id"].tolist() == [s.stroke_id for s in usable]
    assert (t["stroke_seed"] == 3).all()
    r_utime = np.array([m.utime for m in rackets])
    b_utime = np.array([m.utime for m in balls])
    for i, s in enumerate(usable):
        np.testing.assert_array_equal(t["stroke_true_hit"][i], s.true_hit)
        np.testing.assert_array_equal(t["stroke_target"][i], s.target)
        assert t["stroke_late_change"][i] == s.late_change and t["stroke_player"][i] == "A"
        rows = tbl.series(t, i)
        want = [j for j, u in enumerate(r_utime)
                if s.start_utime - 200_000 <= u <= s.contact_utime + extract.SERIES_TAIL_US]
        assert len(want) in (59, 60) or i == 0  # 700 ms before the contact and 300 ms after it, at 60 Hz
        assert t["stroke_ball_utime"][i] == s.ball_utime
        np.testing.assert_array_equal(t["stroke_ball_spin"][i], s.ball_spin)
        np.testing.assert_array_equal(t["stroke_ball_coefficients"][i], s.ball_coefficients)
        np.testing.assert_array_equal(t["sample_utime"][rows], r_utime[want])
        np.testing.assert_array_equal(t["sample_center"][rows], [rackets[j].center for j in want])
        np.testing.assert_array_equal(t["sample_normal"][rows], [rackets[j].normal for j in want])
        np.testing.assert_array_equal(t["sample_velocity"][rows], [rackets[j].velocity for j in want])
        for row, j in zip(range(rows.start, rows.stop), want):
            before = [k for k, u in enumerate(b_utime) if u <= r_utime[j]]
            if not before:  # covered by the next test
                continue
            b = before[-1]
            assert t["sample_ball_utime"][row] == b_utime[b]
            np.testing.assert_array_equal(t["sample_ball_pos"][row], balls[b].pos)
            np.testing.assert_array_equal(t["sample_ball_vel"][row], balls[b].vel)

    assert t["rally_rally_id"].tolist() == [r.rally_id for r in rallies]
    # Rally 2 opens with a miss: not usable. The others link to their first stroke's row.
    first = t["rally_first_stroke"]
    assert first[1] == -1 and (first[[0, 2, 3]] >= 0).all()
    assert t["stroke_stroke_id"][first[[0, 2, 3]]].tolist() == [rallies[i].first_stroke_id for i in (0, 2, 3)]
    assert extract.usable_rallies(t).tolist() == [0, 2, 3]


def test_a_racket_sample_before_any_ball_state_has_no_ball(tmp_path):
    path = tmp_path / "run.lcmlog"
    strokes, _, rackets, _ = write_synthetic_log(path, seed=1)
    t = extract.extract_log(path, seed=1)
    before = t["sample_utime"] < T0 + BALL_OFFSET
    assert before.any()  # the first stroke's series starts at the log's first sample, T0
    assert (t["sample_ball_utime"][before] == -1).all() and np.isnan(t["sample_ball_pos"][before]).all()


def test_same_log_gives_byte_identical_files(tmp_path):
    write_synthetic_log(tmp_path / "a.lcmlog", seed=5)
    write_synthetic_log(tmp_path / "b.lcmlog", seed=5)
    a = tbl.to_bytes(extract.extract_log(tmp_path / "a.lcmlog", seed=5))
    b = tbl.to_bytes(extract.extract_log(tmp_path / "b.lcmlog", seed=5))
    assert a == b
    tbl.save(extract.extract_log(tmp_path / "a.lcmlog", seed=5), tmp_path / "a.npz")
    assert (tmp_path / "a.npz").read_bytes() == a
    loaded = tbl.load(tmp_path / "a.npz")
    assert tbl.to_bytes(loaded) == a


# --- building ------------------------------------------------------------------------------

def _files(d):
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_same_seed_same_data_whatever_the_workers(tmp_path):
    m1 = _build(tmp_path / "one", workers=1)
    m2 = _build(tmp_path / "two", workers=2)
    f1, f2 = _files(tmp_path / "one"), _files(tmp_path / "two")
    assert sorted(f1) == ["knowledge_base.npz", "manifest.json", "other_players.npz", "test.npz", "train.npz"]
    assert f1 == f2
    assert m1["counts"] == {"knowledge_base": 9, "train": 5, "test": 4, "other_players": 4}
    assert m1 == m2

    m3 = _build(tmp_path / "three", seed=8)
    assert _files(tmp_path / "three")["train.npz"] != f1["train.npz"]
    assert m3["sets"]["train"]["parts"][0]["first_seed"] != m1["sets"]["train"]["parts"][0]["first_seed"]


def test_sets_have_their_counts_players_and_disjoint_seeds(tmp_path):
    out = tmp_path / "d"
    _build(out)
    kb, train, test, other = (loader.load_set(out, n) for n in ("knowledge_base", "train", "test", "other_players"))
    assert tbl.n_rows(kb, "stroke") == 9
    assert len(extract.usable_rallies(train)) == 5 and tbl.n_rows(train, "rally") == 5
    assert len(extract.usable_rallies(test)) == 4
    assert sorted(set(other["rally_player"].tolist())) == ["B", "C"]
    assert (other["stroke_player"] == other["rally_player"][0]).sum() > 0
    seeds = [set(t["stroke_seed"].tolist()) for t in (kb, train, test, other)]
    assert all(not (a & b) for i, a in enumerate(seeds) for b in seeds[i + 1:])
    # every stroke of a rally set belongs to one of its rallies, and every rally's strokes are there
    keys = set(zip(train["rally_seed"].tolist(), train["rally_rally_id"].tolist()))
    assert set(zip(train["stroke_seed"].tolist(), train["stroke_rally_id"].tolist())) == keys


def test_default_sets_are_the_papers_with_disjoint_seeds():
    specs = {s.name: s for s in sets.default_sets()}
    assert {n: s.count for n, s in specs.items()} == {"knowledge_base": 600, "train": 220, "test": 172,
                                                      "other_players": 160}
    assert all(p.player == "A" for n in ("knowledge_base", "train", "test") for p in specs[n].parts)
    blocks = [{sets.job_seed(1, p, k) for k in (0, sets.PART_STRIDE - 1)} for s in specs.values() for p in s.parts]
    lo_hi = sorted((min(b), max(b)) for b in blocks)
    assert all(a[1] < b[0] for a, b in zip(lo_hi, lo_hi[1:]))
    with pytest.raises(ValueError, match="job index"):
        sets.job_seed(1, specs["train"].parts[0], sets.PART_STRIDE)


def test_truncated_log_is_reported_and_earlier_sets_are_kept(tmp_path, capsys, monkeypatch):
    out = tmp_path / "d"
    with pytest.raises(logs.LogCorruptError) as e:
        _build(out, recorder=FakeRecorder(truncate_set="test"))
    bad = out / "logs" / "test" / f"test-A-{sets.job_seed(7, small_specs()[2].parts[0], 0)}.lcmlog"
    assert str(e.value).startswith(f"{bad}: byte offset {e.value.offset}: truncated event")
    assert bad.is_file()  # kept for a look
    m = manifest.verify(out)
    assert m["counts"] == {"knowledge_base": 9, "train": 5}
    assert not (out / "test.npz").exists()
    assert not list(out.glob(".*tmp*"))  # no half-written file left behind

    # The CLI says the same, in one line, with exit code 2.
    shutil.rmtree(out)
    assert _cli_build(monkeypatch, out, FakeRecorder(truncate_set="test")) == 2
    err = capsys.readouterr().err
    assert f"ttbot: error: {bad}: byte offset " in err and "truncated event" in err

    # Building again keeps the finished sets and ends like a clean build.
    assert _cli_build(monkeypatch, out, FakeRecorder()) == 0
    printed = capsys.readouterr()  # messages (the log, stderr) and the result line (stdout)
    assert "knowledge_base: kept (9 strokes, checksum ok)" in printed.err and "train: kept" in printed.err
    assert "knowledge_base 9, train 5, test 4, other_players 4" in printed.out
    _build(tmp_path / "clean")
    assert _files(out) == _files(tmp_path / "clean")


_REAL_BUILD = build.build


def _cli_build(monkeypatch, out, recorder):
    """`ttbot dataset build` with a synthetic recorder and the small sets."""
    monkeypatch.setattr(build, "build", lambda *a, **k: _REAL_BUILD(*a, **{**k, "recorder": recorder,
                                                                         "specs": small_specs()}))
    return cli.main(["dataset", "build", "--out", str(out), "--seed", "7", "--workers", "1"])


def test_manifest_lists_everything_and_verify_names_a_changed_file(tmp_path, capsys):
    out = tmp_path / "d"
    m = _build(out)
    assert sorted(m["files"]) == ["knowledge_base.npz", "other_players.npz", "test.npz", "train.npz"]
    assert m["seed"] == 7 and m["code_version"].startswith("0.")
    assert m["config_hash"] == manifest.config_hash(FakeRecorder().config_text())
    assert m["sets"]["other_players"]["parts"][1]["player"] == "C"
    for name in m["counts"]:  # the seeds listed are the ones the data came from, disjoint over sets
        t = loader.load_set(out, name)
        assert set(t["stroke_seed"].tolist()) | set(t["rally_seed"].tolist()) <= set(m["seeds"][name])
        assert max(np.concatenate([t["stroke_seed"], t["rally_seed"]])) == max(m["seeds"][name])
    all_seeds = [s for v in m["seeds"].values() for s in v]
    assert len(all_seeds) == len(set(all_seeds))
    manifest.verify(out)
    assert cli.main(["dataset", "verify", str(out)]) == 0

    data = bytearray((out / "test.npz").read_bytes())
    data[len(data) // 2] ^= 0x01
    (out / "test.npz").write_bytes(bytes(data))
    with pytest.raises(manifest.ManifestError, match=r"test\.npz: changed"):
        manifest.verify(out)
    with pytest.raises(manifest.ManifestError, match=r"test\.npz"):
        loader.load_set(out, "test")
    assert cli.main(["dataset", "verify", str(out)]) == 2
    assert "test.npz: changed" in capsys.readouterr().err

    (out / "train.npz").unlink()
    with pytest.raises(manifest.ManifestError, match=r"test\.npz: changed.*train\.npz: missing"):
        manifest.verify(out)


def test_a_changed_set_is_rebuilt_not_kept(tmp_path):
    out = tmp_path / "d"
    _build(out)
    good = (out / "train.npz").read_bytes()
    (out / "train.npz").write_bytes(b"garbage")
    _build(out)
    assert (out / "train.npz").read_bytes() == good
    manifest.verify(out)


def test_another_seed_into_the_same_directory_is_refused(tmp_path):
    out = tmp_path / "d"
    _build(out)
    with pytest.raises(record.DatasetError, match="seed 7"):
        _build(out, seed=8)


def test_a_player_that_never_plays_is_reported(tmp_path):
    spec = [sets.SetSpec("train", sets.RALLIES, (sets.Part("A", 5, 1),), 10.0, 3.0)]
    with pytest.raises(record.DatasetError, match=r"train/A: 0 of 5 rallies after \d+ jobs"):
        _build(tmp_path / "d", recorder=FakeRecorder(n_rallies=0), specs=spec)


# --- loading -------------------------------------------------------------------------------

def _last_sample_before(t, i, cut):
    rows = np.arange(t["stroke_series_start"][i], t["stroke_series_start"][i] + t["stroke_series_len"][i])
    ok = rows[t["sample_utime"][rows] <= cut]
    return ok[-1] if len(ok) else None


def test_features_at_a_time_before_the_hit_are_the_last_sample_before_it(tmp_path):
    path = tmp_path / "run.lcmlog"
    write_synthetic_log(path, seed=11, n_rallies=6)
    t = extract.extract_log(path, seed=11)
    n = tbl.n_rows(t, "stroke")
    for tb in (0.0, 0.01, 0.1, 0.25, 0.3333, 0.69, 0.8):
        X, Y = loader.design_matrix(t, tb)
        assert X.shape == (n, 15) and Y.shape == (n, 2)
        for i in range(n):
            s = loader.stroke(t, i)
            x = loader.features_at(s, tb)
            np.testing.assert_array_equal(X[i], x)
            np.testing.assert_array_equal(Y[i], loader.target(s))
            np.testing.assert_array_equal(Y[i], t["stroke_true_hit"][i][[1, 2]])
            j = _last_sample_before(t, i, t["stroke_contact_utime"][i] - round(tb * 1e6))
            if j is None:  # before the series: nothing observed yet
                assert np.isnan(x).all()
                continue
            np.testing.assert_array_equal(x, np.concatenate(
                [t["sample_center"][j], t["sample_velocity"][j], t["sample_normal"][j],
                 t["sample_ball_pos"][j], t["sample_ball_vel"][j]]))
    assert np.isnan(loader.design_matrix(t, 0.8)[0]).all()  # 0.8 s > the 0.7 s series
    assert loader.FEATURES[:3] == ("racket_pos_x", "racket_pos_y", "racket_pos_z")
    assert len(loader.FEATURES) == 15

    # One time per stroke, and a subset of strokes.
    sub = np.array([2, 0])
    X, Y = loader.design_matrix(t, [0.05, 0.2], strokes=sub)
    np.testing.assert_array_equal(X[0], loader.features_at(loader.stroke(t, 2), 0.05))
    np.testing.assert_array_equal(X[1], loader.features_at(loader.stroke(t, 0), 0.2))


def test_loader_gives_rally_first_strokes(tmp_path):
    out = tmp_path / "d"
    _build(out)
    train = loader.load_set(out, "train")
    first = loader.rally_first_strokes(train)
    assert len(first) == 5
    assert train["stroke_stroke_id"][first].tolist() == train["rally_first_stroke_id"].tolist()
    X, Y = loader.design_matrix(train, 0.1, strokes=first)
    assert X.shape == (5, 15) and np.isfinite(Y).all()


# --- stats ---------------------------------------------------------------------------------

def test_stats_count_targets_per_region_and_player(tmp_path, capsys):
    out = tmp_path / "d"
    _build(out)
    st = stats.stats(out)
    kb = loader.load_set(out, "knowledge_base")
    y = kb["stroke_true_hit"][:, 1]
    regions = st["knowledge_base"]["targets"]["regions"]
    assert [regions[r]["count"] for r in stats.REGIONS] == [(y < -0.25).sum(), ((y >= -0.25) & (y <= 0.25)).sum(),
                                                             (y > 0.25).sum()]
    assert st["knowledge_base"]["targets"]["late_change_fraction"] == pytest.approx(kb["stroke_late_change"].mean())
    assert sorted(st["other_players"]["per_player"]) == ["B", "C"]
    assert st["other_players"]["targets"]["strokes"] == 4  # first strokes of 2 + 2 rallies
    assert stats.region_of([-0.3, -0.25, 0.0, 0.25, 0.26]).tolist() == [0, 1, 1, 1, 2]

    js = tmp_path / "s" / "stats.json"
    assert cli.main(["dataset", "stats", str(out), "--json", str(js)]) == 0
    assert json.loads(js.read_text()) == json.loads(stats.to_json(st))
    text = capsys.readouterr().out
    assert "knowledge_base: 9 strokes" in text and "forehand" in text


# --- a real recording ----------------------------------------------------------------------

def test_a_real_recording_builds_a_small_deterministic_set(tmp_path, dask_scheduler):
    specs = [sets.SetSpec("knowledge_base", sets.STROKES, (sets.Part("A", 6, 0),), 20.0, 4.0),
             sets.SetSpec("train", sets.RALLIES, (sets.Part("A", 3, 1),), 20.0, 2.0)]
    # The same seed gives the same files, on the local process pool and on a Dask cluster.
    build.build(tmp_path / "a", seed=3, workers=2, specs=specs)
    build.build(tmp_path / "b", seed=3, scheduler=dask_scheduler, specs=specs)
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    kb = loader.load_set(tmp_path / "a", "knowledge_base")
    assert tbl.n_rows(kb, "stroke") == 6
    assert (kb["stroke_series_len"] > 0).all() and (kb["stroke_player"] == "A").all()
    # The series ends SERIES_TAIL_US after the contact and the true hit lies on the robot's hitting plane.
    last = kb["stroke_series_start"] + kb["stroke_series_len"] - 1
    end = kb["stroke_contact_utime"] + extract.SERIES_TAIL_US
    assert (kb["sample_utime"][last] <= end).all()
    assert (end - kb["sample_utime"][last] <= 17_000).all()  # 60 Hz
    # The ball's state after the contact is the end of a physics step (1 ms), near the planned contact.
    assert (kb["stroke_ball_utime"] % 1000 == 0).all()
    assert ((kb["stroke_ball_utime"] >= kb["stroke_contact_utime"] - 10_000)
            & (kb["stroke_ball_utime"] <= kb["stroke_contact_utime"] + 20_000)).all()
    assert np.ptp(kb["stroke_true_hit"][:, 0]) < 1e-6
    X, Y = loader.design_matrix(kb, 0.05)
    assert np.isfinite(X[:, :9]).all() and np.isfinite(Y).all()


def test_cues_reveal_the_target_progressively(tmp_path):
    """The anticipation paper's Fig. 7 trend on a small real build: a ridge reference trained on
    the knowledge base predicts the test strokes' X better the closer to the hit, and at contact
    far better than not anticipating (the middle pose's distance to the true hitting point)."""
    from ttbot.dataset import cues

    specs = [sets.SetSpec("knowledge_base", sets.STROKES, (sets.Part("A", 150, 0),), 60.0, 15.0),
             sets.SetSpec("test", sets.RALLIES, (sets.Part("A", 40, 2),), 60.0, 10.0)]
    # The racket's fast vision mode (the 3-D pose from projected face pixels) keeps this test short.
    recorder = record.SimRecorder(str(paths.find_default_config() or ""), racket_source="projected")
    build.build(tmp_path / "d", seed=5, workers=2, specs=specs, recorder=recorder)
    rows = {r["t_before_hit_s"]: r for r in cues.curve(tmp_path / "d", times=(0.16, 0.08, 0.0))}
    print("\n" + cues.format_curve(list(rows.values()), forward_s=0.16))
    forward, mid, contact = rows[0.16]["x_error_mean_m"], rows[0.08]["x_error_mean_m"], rows[0.0]["x_error_mean_m"]
    assert contact < mid < forward
    assert contact < 0.5 * rows[0.0]["middle_pose_x_distance_m"]


def test_ctrl_c_during_a_build_leaves_no_partial_set(tmp_path):
    out = tmp_path / "d"
    # Its own session, so that SIGINT goes to its whole process group, as a terminal's Ctrl-C does.
    proc = subprocess.Popen([sys.executable, "-m", "ttbot", "dataset", "build", "--out", str(out), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 60
    while not list((out / "logs" / "knowledge_base").glob("*.lcmlog")) and time.monotonic() < deadline:
        time.sleep(0.2)  # until the first recordings are being written
    time.sleep(0.5)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=30)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted during knowledge_base" in stderr, stderr
    assert stdout == ""
    # What is left is a consistent empty build: no set file, no log cut short, no temporary file.
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json"]
    m = manifest.verify(out)
    assert m["sets"] == {} and m["files"] == {}

