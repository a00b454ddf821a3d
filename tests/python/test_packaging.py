"""`pip install` of the wheel into a fresh venv outside the repository gives a working `ttbot` and
`ttbot-rt`, with the default config and the shipped models found without the source tree.

The wheel is the one `make wheel` builds (``$TTBOT_WHEEL_DIR``, default build/wheel); `make test`
builds it first. Its dependencies come from the package index (pip's cache after `make`).
"""

import json
import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

import ttbot

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    wheels = sorted(Path(os.environ.get("TTBOT_WHEEL_DIR", REPO / "build" / "wheel")).glob("ttbot-*.whl"))
    if not wheels:
        pytest.fail("no ttbot wheel: run `make wheel` (make test does), or set $TTBOT_WHEEL_DIR")
    root = tmp_path_factory.mktemp("fresh")
    env_dir = root / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(env_dir)
    py = env_dir / "bin" / "python"
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", str(wheels[-1])], capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    work = root / "elsewhere"  # not the repository, nor below it
    work.mkdir()
    # Nothing of the development tree may leak in.
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "TTBOT_RT", "TTBOT_BENCH", "VIRTUAL_ENV")}
    env["PATH"] = f"{env_dir / 'bin'}:/usr/bin:/bin"
    return env_dir, work, env


def _run(installed, *args, timeout=120):
    env_dir, work, env = installed
    return subprocess.run([str(env_dir / "bin" / "ttbot"), *map(str, args)], cwd=work, env=env, capture_output=True,
                          text=True, timeout=timeout)


def test_version(installed):
    r = _run(installed, "--version")
    assert r.returncode == 0 and r.stdout.strip() == f"ttbot {ttbot.__version__}", r.stdout + r.stderr


def test_config_and_binary_come_from_the_installed_package(installed):
    env_dir, work, env = installed
    r = _run(installed, "config", "path")
    assert r.returncode == 0, r.stderr
    config = Path(r.stdout.strip()).resolve()
    assert config.is_file() and env_dir.resolve() in config.parents and REPO not in config.parents
    code = ("import ttbot, ttbot._core; from ttbot import paths; "
            "print(paths.ttbot_rt()); print(ttbot._core.__file__); print(ttbot._core.default_racket_tracker_model_path())")
    r = subprocess.run([str(env_dir / "bin" / "python"), "-c", code], cwd=work, env=env, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for line in r.stdout.split():
        p = Path(line).resolve()
        assert p.is_file() and env_dir.resolve() in p.parents, f"{p} is not inside the fresh venv"


def test_fast_run_from_outside_the_repository(installed):
    env_dir, work, env = installed
    r = _run(installed, "run", "--clock", "fast", "--duration", "5", "--log", "run.lcmlog")
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    summary = json.loads((work / "run.summary.json").read_text())
    assert summary["sim_time_s"] == pytest.approx(5.0, abs=0.01)
    assert (work / "run.lcmlog").stat().st_size > 100_000
    # 5 simulated seconds of launcher serves (one every ~2 s): the arm judges and returns balls.
    assert summary["strokes"]["judged"] >= 1 and summary["strokes"]["returned"] >= 1, summary["strokes"]
    assert summary["messages"]["dropped"] == 0
