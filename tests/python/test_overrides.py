"""Config overrides built as dicts (ttbot.overrides) merge over the config exactly as the YAML
texts each job used to write by hand: the references below are those texts, verbatim, and the
merged configuration (``_core.config_yaml``, every field as C++ holds it, and the dict of
``_core.load_config``) must be the same for each caller."""

import json

import numpy as np
import pytest
import yaml

from ttbot import _core, evaluate, paths, perception_eval, rallies, run
from ttbot import overrides as ov
from ttbot.dataset import record

CONFIG = str(paths.default_config())

LAUNCHER = ("executive:\n  clock: fast\n  duration_s: {duration}\n  seed: {seed}\nworld:\n  launcher:\n"
            "    azimuth_mean_deg: {az}\n    azimuth_spread_deg: {spread}\n    serve_interval: 2.5\n"
            "    serve_interval_spread: 0.0\n    first_serve_time: 0.5\nstrike:\n{strike}")
FAST_VISION = "perception:\n  ball_source: projected\n  racket:\n    source: {racket}\n"
MEMQ = "lcm:\n  url: memq://\n"  # the sweeps keep their wire in the process (added with the outcome episodes)

CASES = {
    # ttbot eval launcher / reaction-curve: a reaction time of exactly 0.0 must stay a float
    "eval oracle react 0.0": (
        evaluate.overrides("backhand", "oracle", 3, 7, 0.0),
        LAUNCHER.format(duration=7.95, seed=7, az=7.5, spread=1.5, strike="  policy: oracle\n  react_after_s: 0.0\n")
        + FAST_VISION.format(racket="projected") + MEMQ),
    "eval fixed pose": (
        evaluate.overrides("forehand", "forehand", 30, 1001, None),
        LAUNCHER.format(duration=75.45, seed=1001, az=-7.5, spread=1.5, strike="  policy: fixed\n  pose: forehand\n")
        + FAST_VISION.format(racket="projected") + MEMQ),
    "rallies": (
        rallies.overrides("B", 60.0, 1),
        "executive:\n  clock: fast\n  duration_s: 60.0\n  seed: 1\nworld:\n  opponent:\n    enabled: true\n"
        "    player: B\nstrike:\n  policy: fixed\n  pose: middle\n" + FAST_VISION.format(racket="projected") + MEMQ),
    "dataset base": (
        record.SimRecorder(racket_source="images").base_overrides(),
        "executive:\n  clock: fast\nworld:\n  opponent:\n    enabled: true\n" + FAST_VISION.format(racket="images") + MEMQ),
    "dataset job": (
        record.SimRecorder().overrides(record.Job("train", "C", 123, 60.0, 0, "unused.lcmlog")),
        "executive:\n  clock: fast\n  duration_s: 60.0\n  seed: 123\nworld:\n  opponent:\n    enabled: true\n"
        "    player: C\n" + FAST_VISION.format(racket="projected") + MEMQ),
    "run opponent and pose": (
        run._overrides(run.RunOptions(opponent="A", pose="backhand")),
        "world:\n  opponent:\n    enabled: true\n    player: A\nstrike:\n  policy: fixed\n  pose: backhand\n"),
    "run pose": (run._overrides(run.RunOptions(pose="middle")), "strike:\n  policy: fixed\n  pose: middle\n"),
}

# ttbot eval perception wrote its dicts as JSON; the references are those dicts.
_BALL = {"executive": {"clock": "fast", "duration_s": 10.45, "seed": 2}, "lcm": {"url": "memq://"},
         "world": {"launcher": {"azimuth_mean_deg": 0.0, "azimuth_spread_deg": 12.0, "serve_interval": 2.5,
                                "serve_interval_spread": 0.0, "first_serve_time": 0.5}},
         "strike": {"policy": "oracle"}}
_LOOP = {"executive": {"clock": "fast", "duration_s": 12.95, "seed": 2}, "lcm": {"url": "memq://"},
         "world": {"launcher": {"azimuth_mean_deg": -7.5, "azimuth_spread_deg": 1.5, "serve_interval": 2.5,
                                "serve_interval_spread": 0.0, "first_serve_time": 0.5}},
         "strike": {"policy": "fixed", "pose": "forehand"}}
_PERCEPTION_REFS = {
    "ball": _BALL,
    "dead_camera": {**_BALL, "faults": {"dead_ball_cameras": [1], "dead_from_s": 0.0}},
    "rally": {"executive": {"clock": "fast", "duration_s": 8.0, "seed": 2},
              "world": {"opponent": {"enabled": True, "player": "A"}}, "strike": {"policy": "fixed", "pose": "middle"}},
    "loop_perception": _LOOP,
    "loop_truth_plus_noise": {**_LOOP, "perception": {"ball_source": "truth_plus_noise"}},
}
for _run in perception_eval._runs(serves=4, loop_serves=5, rally_seconds=8.0, seed=2, dead_camera=1):
    CASES[f"perception {_run['name']}"] = (_run["overrides"], json.dumps(_PERCEPTION_REFS.pop(_run["name"])))
assert not _PERCEPTION_REFS, f"runs of eval perception without a reference: {sorted(_PERCEPTION_REFS)}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_dict_overrides_merge_like_the_old_text(name):
    built, old_text = CASES[name]
    new_text = ov.dump(built)
    assert _core.config_yaml(CONFIG, new_text) == _core.config_yaml(CONFIG, old_text)
    merged = _core.load_config(CONFIG, new_text)
    assert merged == _core.load_config(CONFIG, old_text)
    assert merged != _core.load_config(CONFIG), "the overrides change nothing: the comparison proves nothing"


def test_run_without_options_has_no_overrides():
    assert ov.dump(run._overrides(run.RunOptions())) == ""


def test_dump_keeps_yaml_types():
    d = {"a": {"zero": 0.0, "int": 0, "flag": False, "word": "no", "small": 1e-5, "list": [1.0, 2]}}
    assert "zero: 0.0\n" in ov.dump(d)
    back = yaml.safe_load(ov.dump(d))
    assert back == d
    assert [type(v) for v in back["a"].values()] == [float, int, bool, str, float, list]
    assert [type(v) for v in back["a"]["list"]] == [float, int]


def test_merge_is_recursive_and_leaves_its_arguments_alone():
    base = {"executive": {"clock": "fast", "seed": 1}, "strike": {"policy": "oracle"}}
    extra = {"executive": {"seed": 2}, "strike": "replaced", "world": {"launcher": {"speed_mean": 7.0}}}
    merged = ov.merge(base, extra)
    assert merged == {"executive": {"clock": "fast", "seed": 2}, "strike": "replaced",
                      "world": {"launcher": {"speed_mean": 7.0}}}
    assert base == {"executive": {"clock": "fast", "seed": 1}, "strike": {"policy": "oracle"}}
    merged["world"]["launcher"]["speed_mean"] = 1.0
    assert extra["world"]["launcher"]["speed_mean"] == 7.0


def test_a_numpy_scalar_is_refused_not_tagged():
    with pytest.raises(yaml.representer.RepresenterError):
        ov.dump({"executive": {"seed": np.int64(3)}})
