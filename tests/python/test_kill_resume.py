"""Issue 13, part 4: nothing lost on disk. Files are written atomically (ttbot.atomic_io), long
jobs keep manifests of their complete files (ttbot.file_manifest), and the long jobs killed with
SIGKILL at random moments leave complete files and, resumed, end with the results of an
uninterrupted run (ttbot.kill_resume, ttbot.kill_jobs; `ttbot kill-test` is the full run).

The harness is first shown to catch what it is for: a writer that is not atomic, a resume that
does not give the same result."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ttbot import atomic_io, file_manifest, kill_jobs, kill_resume

# --- atomic writes ----------------------------------------------------------------------------

_SLOW_WRITER = """
import sys, time
from ttbot import atomic_io
path, atomic = sys.argv[1], sys.argv[2] == "1"
class Slow:
    def __init__(self, f): self.f = f
    def write(self, b):
        for i in range(0, len(b), 4096):
            self.f.write(b[i:i + 4096]); self.f.flush(); time.sleep(0.002)
data = bytes(range(256)) * 4096   # 1 MiB, ~0.5 s to write
if atomic:
    with atomic_io.replacing(path) as tmp:
        with open(tmp, "wb") as f:
            open(sys.argv[3], "w").close()   # started
            Slow(f).write(data)
else:
    with open(path, "wb") as f:
        open(sys.argv[3], "w").close()
        Slow(f).write(data)
"""


def _kill_mid_write(tmp_path: Path, atomic: bool) -> Path:
    target = tmp_path / "result.bin"
    target.write_bytes(b"the previous complete result")
    started = tmp_path / "started"
    p = subprocess.Popen([sys.executable, "-c", _SLOW_WRITER, str(target), "1" if atomic else "0", str(started)])
    deadline = time.monotonic() + 30
    while not started.exists() and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.1)  # well inside the 0.5 s write
    p.send_signal(signal.SIGKILL)
    p.wait()
    assert started.exists()
    return target


def test_a_writer_killed_mid_write_leaves_the_old_file_and_a_temporary_one(tmp_path):
    target = _kill_mid_write(tmp_path, atomic=True)
    assert target.read_bytes() == b"the previous complete result"
    temps = [p for p in tmp_path.iterdir() if atomic_io.is_temp(p)]
    assert len(temps) == 1 and temps[0].name.startswith(".result.bin.")  # hidden: no glob for results takes it
    assert 0 < temps[0].stat().st_size < 1 << 20  # it was cut short
    # The next write of that path removes the dead writer's file; so does a job's clean_temps.
    atomic_io.write_bytes(target, b"new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.bin", "started"]
    assert target.read_bytes() == b"new"


def test_the_check_catches_a_writer_that_is_not_atomic(tmp_path):
    """The same kill with a plain open(path, 'wb'): the final name holds a partial file."""
    target = _kill_mid_write(tmp_path, atomic=False)
    assert 0 < target.stat().st_size < 1 << 20


def test_clean_temps_leaves_a_live_writers_file(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    (tmp_path / "sub").mkdir()
    stale = atomic_io.temp_name(tmp_path / "sub" / "a.npz", dead_pid)
    live = atomic_io.temp_name(tmp_path / "b.npz", os.getpid())
    stale.write_bytes(b"x")
    live.write_bytes(b"y")
    assert atomic_io.clean_temps(tmp_path) == [stale]
    assert live.exists() and not stale.exists()


def test_json_npz_and_text_round_trip(tmp_path):
    import numpy as np

    atomic_io.write_json(tmp_path / "d" / "a.json", {"x": [1, 2]})
    atomic_io.write_npz(tmp_path / "d" / "b.npz", v=np.arange(3.0))
    atomic_io.write_text(tmp_path / "d" / "c.txt", "hi\n")
    assert (tmp_path / "d" / "a.json").read_text() == '{\n  "x": [\n    1,\n    2\n  ]\n}\n'
    assert np.load(tmp_path / "d" / "b.npz")["v"].tolist() == [0.0, 1.0, 2.0]
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["a.json", "b.npz", "c.txt"]


# --- manifests --------------------------------------------------------------------------------

def test_the_manifest_names_a_missing_resized_or_changed_file(tmp_path, capsys):
    from ttbot import cli

    for name, text in [("a.npz", "aaaa"), ("b.npz", "bbbb"), ("c.npz", "cccc")]:
        atomic_io.write_text(tmp_path / name, text)
    file_manifest.record(tmp_path, [tmp_path / "a.npz", tmp_path / "b.npz", tmp_path / "c.npz"])
    assert file_manifest.problems(tmp_path) == []
    assert cli.main(["manifest", "check", str(tmp_path)]) == 0
    (tmp_path / "a.npz").unlink()
    (tmp_path / "b.npz").write_text("bbbbb")
    (tmp_path / "c.npz").write_text("cccC")  # same size, other bytes
    found = file_manifest.problems(tmp_path)
    assert len(found) == 3
    assert "a.npz: missing" in found[0] and "b.npz: 5 bytes" in found[1] and "c.npz: sha256 differs" in found[2]
    assert cli.main(["manifest", "check", str(tmp_path)]) == 1
    assert "c.npz" in capsys.readouterr().err


def test_resume_drops_a_bad_file_and_lists_complete_unlisted_ones(tmp_path):
    atomic_io.write_text(tmp_path / "s" / "1.npz", "one")
    file_manifest.record(tmp_path, [tmp_path / "s" / "1.npz"])
    (tmp_path / "s" / "1.npz").write_text("tampered")
    atomic_io.write_text(tmp_path / "s" / "2.npz", "two")  # killed before the manifest listed it
    dead = atomic_io.temp_name(tmp_path / "s" / "3.npz", 2 ** 22 + 12345)  # no such pid (pid_max is 2^22)
    dead.write_text("thr")
    dropped = file_manifest.resume(tmp_path, sorted((tmp_path / "s").glob("*.npz")))
    assert len(dropped) == 1 and "1.npz" in dropped[0]
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == ["2.npz"]
    assert list(file_manifest.read(file_manifest.manifest_path(tmp_path))["files"]) == ["s/2.npz"]
    assert file_manifest.problems(tmp_path) == []


def test_a_single_output_is_never_listed_while_it_is_replaced(tmp_path):
    out = tmp_path / "gp.model"
    with file_manifest.updating(out):
        atomic_io.write_bytes(out, b"first")
    assert file_manifest.manifest_path(out).name == "gp.model.manifest.json"
    with file_manifest.updating(out):
        # Inside the block (a kill here): the old entry is gone, so the manifest lists nothing
        # that does not match.
        assert file_manifest.read(file_manifest.manifest_path(out))["files"] == {}
        atomic_io.write_bytes(out, b"second")
    assert file_manifest.check(out)["files"]["gp.model"]["size"] == 6


# --- the harness catches what it is for -------------------------------------------------------

_JOB = """
import sys, time, random
from pathlib import Path
from ttbot import atomic_io, file_manifest
out, mode = Path(sys.argv[1]), sys.argv[2]
out.mkdir(exist_ok=True)
file_manifest.resume(out, sorted(out.glob("*.bin")))
for k in range(6):
    f = out / f"{k}.bin"
    if f.exists():
        continue
    data = (str(random.random()) if mode == "random" else str(k)).encode() * 200000
    if mode == "plain":  # 0.2 s to write each part, under its final name
        with open(f, "wb") as h:
            for i in range(0, len(data), 8192):
                h.write(data[i:i + 8192]); h.flush(); time.sleep(0.008)
    else:
        time.sleep(0.2)
        atomic_io.write_bytes(f, data)
    file_manifest.record(out, [f])
"""


def _toy(mode: str) -> kill_resume.Job:
    return kill_resume.Job(f"toy-{mode}", lambda d: [sys.executable, "-c", _JOB, str(d / "out"), mode])


def test_an_atomic_resumable_toy_job_passes(tmp_path):
    rep = kill_resume.kill_test(_toy("atomic"), tmp_path, kills=6, seed=3)
    assert rep.kills >= 6 and rep.ok, rep.problems
    assert rep.compared_files == 7  # six parts and the manifest


def test_the_harness_finds_partial_files_of_a_plain_writer(tmp_path):
    rep = kill_resume.kill_test(_toy("plain"), tmp_path, kills=6, seed=3)
    assert any("differs from the reference run's (a partial write?)" in p for p in rep.problems), rep.problems


def test_the_harness_finds_a_resume_that_changes_the_result(tmp_path):
    rep = kill_resume.kill_test(_toy("random"), tmp_path, kills=3, seed=3)
    assert not rep.identical and any("differs from the uninterrupted run's" in p for p in rep.problems)


# --- the long jobs ----------------------------------------------------------------------------

# SIGKILLs per job in `make test` (the full figure, >= 20 per job, is `ttbot kill-test`).
TEST_KILLS = {"dataset": 3, "calib": 10, "gp-fit": 10, "gp-update": 5, "outcomes": 4, "anticipation-learn": 5}


@pytest.fixture(scope="module")
def kill_root(tmp_path_factory):
    """(root, reports): the jobs of TEST_KILLS killed in ORDER; their reference runs in root feed
    the anticipation play and online tests below."""
    root = tmp_path_factory.mktemp("kill")
    reports = {}
    for name in kill_jobs.ORDER:
        if name in TEST_KILLS:
            reports.update({r.job: r for r in kill_jobs.run_suite(root, [name], TEST_KILLS[name], seed=11)})
    return root, reports


@pytest.fixture(scope="module")
def kill_reports(kill_root):
    return kill_root[1]


@pytest.mark.parametrize("job", list(TEST_KILLS))
def test_a_long_job_killed_again_and_again_ends_with_the_uninterrupted_results(kill_reports, job):
    r = kill_reports[job]
    assert r.kills >= TEST_KILLS[job]
    assert r.problems == [], r.problems
    assert r.identical and r.compared_files >= 2  # a result and its manifest at least


@pytest.mark.usefixtures("rt", "netns_required")
def test_striking_learn_killed_again_and_again_replays_to_the_uninterrupted_results(tmp_path):
    # ttbot-rt and the learner in a private namespace: the kills land before, during and after
    # learning; each resume replays the saved trials (checking every one) and learns on.
    r = kill_jobs.run_suite(tmp_path, ["striking-learn"], 3, seed=11)[0]
    assert r.kills >= 3 and r.problems == [], r.problems
    # Compared: striking.json, the ttbot-rt config, trials.json, database.striking and their manifest.
    assert r.identical and r.compared_files == 5


@pytest.mark.usefixtures("rt")
def test_anticipation_play_killed_again_and_again_ends_with_the_uninterrupted_results(kill_root):
    # ttbot-rt's rallies with the policy the learn job made; a killed run starts its seed again.
    r = kill_jobs.run_suite(kill_root[0], ["anticipation-play"], 3, seed=11)[0]
    assert r.kills >= 3 and r.problems == [], r.problems
    assert r.identical and r.compared_files >= 2  # play.json and its manifest


@pytest.mark.usefixtures("rt", "netns_required")
def test_anticipation_online_killed_again_and_again_replays_to_the_uninterrupted_results(kill_root):
    # ttbot-rt and the online learner in a private namespace; each resume replays the plays it has.
    r = kill_jobs.run_suite(kill_root[0], ["anticipation-online"], 3, seed=11)[0]
    assert r.kills >= 3 and r.problems == [], r.problems
    assert r.identical and r.compared_files >= 3


def test_a_rewritten_state_file_a_kill_left_unlisted_must_be_complete(tmp_path):
    def complete(path):
        try:
            json.loads(path.read_text())
        except ValueError as e:
            return str(e)
        return None

    job = kill_resume.Job("toy-state", lambda d: [], rewritten=("state.json",), complete=complete)
    folder, reference = tmp_path / "round", tmp_path / "reference"
    folder.mkdir()
    reference.mkdir()
    (reference / "state.json").write_text(json.dumps({"trials": [1, 2, 3]}))
    (folder / "state.json").write_text(json.dumps({"trials": [1]}))  # an earlier version, whole
    assert kill_resume.check_after_kill(job, folder, reference) == []
    (folder / "state.json").write_text('{"trials": [1, 2')  # cut short
    assert any("unlisted and not complete" in p for p in kill_resume.check_after_kill(job, folder, reference))
    # Without the job's check it is compared with the reference as any other file.
    plain = kill_resume.Job("toy-plain", lambda d: [])
    assert any("partial write" in p for p in kill_resume.check_after_kill(plain, folder, reference))
