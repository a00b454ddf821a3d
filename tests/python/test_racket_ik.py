"""Racket IK through the bindings: round trips checked with the existing DH forward kinematics
binding (wam_forward_kinematics, racket tool of the default WamConfig), and the velocity map."""
import numpy as np
import pytest

from ttbot import _core


@pytest.fixture(scope="module")
def setup():
    base, tool = (np.asarray(m) for m in _core.wam_config_base_and_tool())
    awaiting = np.asarray(_core.wam_config_defaults()["awaiting_q"])
    return _core.RacketIk(), base, tool, awaiting


def racket(q, base, tool):
    t = np.asarray(_core.wam_forward_kinematics(q, base, tool)[-1])
    return t[:3, 3], t[:3, 2]


def test_round_trip_against_forward_kinematics(setup):
    ik, base, tool, awaiting = setup
    tol = _core.racket_ik_config_defaults()
    rng = np.random.default_rng(5)
    lower, upper = np.asarray(ik.lower), np.asarray(ik.upper)
    n_ok = 0
    for _ in range(100):
        q = np.clip(awaiting + rng.uniform(-0.5, 0.5, 7), lower + 0.05, upper - 0.05)
        p, n = racket(q, base, tool)
        r = ik.solve(p, n, awaiting, awaiting)
        if not r["ok"]:
            continue
        n_ok += 1
        p_sol, n_sol = racket(r["q"], base, tool)
        assert np.linalg.norm(p_sol - p) <= tol["position_tolerance"] * (1 + 1e-9)
        assert np.arccos(np.clip(n_sol @ n, -1, 1)) <= tol["normal_tolerance"] * (1 + 1e-6)
        assert np.all(r["q"] >= lower - 1e-12) and np.all(r["q"] <= upper + 1e-12)
    assert n_ok >= 95


def test_unreachable_and_config(setup):
    ik, _, _, awaiting = setup
    r = ik.solve([0.0, 0.0, 1.4], [1.0, 0.0, 0.0], awaiting, awaiting)
    assert r["status"] == "out_of_reach" and not r["ok"] and np.all(np.isfinite(r["q"]))
    assert _core.RacketIk(config={"max_iterations": 7}).config()["max_iterations"] == 7
    with pytest.raises(Exception):
        _core.RacketIk(config={"no_such_field": 1})


def test_joint_velocity_moves_blade_without_turning(setup):
    ik, base, tool, awaiting = setup
    r = ik.solve([-1.7, 0.2, 1.1], [1.0, 0.0, 0.3], awaiting, awaiting)
    assert r["ok"]
    q = r["q"]
    _, n = ik.racket_pose(q)
    v = np.array([3.0, 0.5, 1.0])
    qd = ik.joint_velocity(q, n, v)
    h = 1e-6
    (p1, n1), (p0, n0) = racket(q + h * qd, base, tool), racket(q - h * qd, base, tool)
    np.testing.assert_allclose((p1 - p0) / (2 * h), v, atol=1e-5)
    np.testing.assert_allclose((n1 - n0) / (2 * h), 0.0, atol=1e-5)
