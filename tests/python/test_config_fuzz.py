"""Mutated configs against ttbot-rt (python/ttbot/config_fuzz.py): each runs or exits 2 naming
the key, none crashes. The nightly size is `ttbot config fuzz --n 10000`; this is its short run,
and the checks that the harness and `--check-config` can fail."""

import os
import stat
import subprocess
import textwrap
import time

import pytest

from ttbot import config_fuzz


def test_mutated_configs_run_or_exit_2_naming_the_key(rt):
    start = time.monotonic()
    r = config_fuzz.fuzz_configs(rt, n=300, seed=13, jobs=2)
    report = config_fuzz.format_report(r)
    assert not r.failures, report
    # Both outcomes occur, and every kind of mutation was tried.
    assert r.accepted > 0 and r.refused > 0, report
    assert set(r.by_kind) == set(config_fuzz.KINDS), report
    assert time.monotonic() - start < 120, report


def test_mutants_depend_only_on_seed_and_index(rt):
    base = config_fuzz.base_config(rt)
    a = [config_fuzz.make_mutant(base, 5, i).text for i in (3, 40, 41)]
    assert [config_fuzz.make_mutant(base, 5, i).text for i in (3, 40, 41)] == a
    assert config_fuzz.make_mutant(base, 6, 40).text != a[1]


def test_check_config_builds_the_system(rt, tmp_path):
    # The default loads and builds; a cross-section check that only the System makes (a learned
    # policy needs its model file) is a configuration error naming the key, as in a run.
    good = tmp_path / "good.yaml"
    good.write_text("lcm:\n  url: memq://\n")
    assert subprocess.run([str(rt), "--config", str(good), "--check-config"], timeout=60).returncode == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text("lcm:\n  url: memq://\nstrike:\n  policy: learned\n")
    p = subprocess.run([str(rt), "--config", str(bad), "--check-config"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "strike.policy_model" in p.stderr, p.stderr


@pytest.mark.parametrize("key,yaml", [
    ("perception.racket.tracker_model", "perception:\n  racket:\n    tracker_model: /nonexistent/tracker.bin\n"),
    ("perception.calibration_dir", "perception:\n  calibration_dir: /nonexistent\n"),
])
def test_a_missing_file_the_config_names_exits_2_naming_its_key(rt, tmp_path, key, yaml):
    # Files are read only when the System is built, after the YAML checks; their errors must
    # still be configuration errors that say which key named the file.
    bad = tmp_path / "bad.yaml"
    bad.write_text("lcm:\n  url: memq://\n" + yaml)
    p = subprocess.run([str(rt), "--config", str(bad), "--check-config"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and key in p.stderr, (p.returncode, p.stderr)


def test_a_refusal_not_naming_the_key_is_a_failure(rt, tmp_path):
    # A stand-in ttbot-rt that prints the real defaults but refuses every config without saying
    # where: the harness must count every mutant as a failure.
    defaults = subprocess.run([str(rt), "--print-config"], capture_output=True, text=True, check=True).stdout
    (tmp_path / "default.yaml").write_text(defaults)
    fake = tmp_path / "fake-rt"
    fake.write_text(textwrap.dedent(f"""\
        #!/bin/sh
        if [ "$1" = --print-config ]; then cat {tmp_path / 'default.yaml'}; exit 0; fi
        echo "ttbot-rt: configuration error: something is wrong" >&2
        exit 2
        """))
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    r = config_fuzz.fuzz_configs(fake, n=len(config_fuzz.KINDS), seed=1, jobs=2, keep=tmp_path / "kept")
    assert len(r.failures) == len(config_fuzz.KINDS)
    assert all(os.path.isfile(o.file) for o in r.failures)
