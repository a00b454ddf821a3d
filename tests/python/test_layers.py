"""The layer rule of the C++ core (cmake/layers.cmake): the robot's folders never include sim/.

Every build runs cmake/check_layer_includes.cmake on each layer; here the same check runs on the
tree as it is (it must pass) and on copies with one forbidden include planted (it must fail and
name the file), so the rule is known to bite.
"""

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHECK = ROOT / "cmake" / "check_layer_includes.cmake"
ROBOT_FILES = ["perception/ball_filter.h", "planning/strike_planner.cc", "models/ball_flight.h", "robot/robot.h",
               "control/inverse_dynamics_controller.h", "wire/publisher.h", "common/random.h"]


def _check(cpp: Path, layer: str = "") -> subprocess.CompletedProcess:
    cmd = ["cmake", f"-DROOT={cpp}"] + ([f"-DLAYER={layer}"] if layer else []) + ["-P", str(CHECK)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def test_the_tree_keeps_the_layer_rule():
    r = _check(ROOT / "cpp")
    assert r.returncode == 0, r.stderr


def _copy_cpp(tmp_path: Path) -> Path:
    dst = tmp_path / "cpp"
    shutil.copytree(ROOT / "cpp", dst)
    return dst


@pytest.mark.parametrize("robot_file", ROBOT_FILES)
def test_a_robot_file_including_sim_fails(tmp_path, robot_file):
    cpp = _copy_cpp(tmp_path)
    with open(cpp / robot_file, "a") as f:
        f.write('\n#include "sim/world/world.h"\n')
    r = _check(cpp)
    assert r.returncode != 0
    layer = robot_file.split("/")[0]
    assert f"{robot_file}: includes sim/, which layer {layer} may not include" in r.stderr


def test_an_include_against_the_arrows_fails(tmp_path):
    # models sits below perception: the shared physics may not reach up into the robot's layers.
    cpp = _copy_cpp(tmp_path)
    with open(cpp / "models/table.h", "a") as f:
        f.write('\n#include "perception/ball_filter.h"\n')
    r = _check(cpp, "models")
    assert r.returncode != 0 and "models/table.h: includes perception/" in r.stderr


def test_the_wiring_may_include_sim(tmp_path):
    cpp = _copy_cpp(tmp_path)
    with open(cpp / "rt/clock.h", "a") as f:
        f.write('\n#include "sim/world/world.h"\n')
    assert _check(cpp, "rt").returncode == 0
