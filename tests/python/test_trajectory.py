"""Quintic joint plans, plan checks and the stroke judge from Python, against NumPy.

The quintic is sampled through the bindings and refitted with np.polyfit: a degree-5 fit must
reproduce the samples exactly (it is a quintic) and its derivatives at the ends must be the
boundary states the plan was built from.
"""
import numpy as np
import pytest

from ttbot import _core

RNG = np.random.default_rng(4)


def random_state():
    return _core.JointState(RNG.uniform(-1, 1, 7), RNG.uniform(-2, 2, 7), RNG.uniform(-20, 20, 7))


def test_polyfit_of_sampled_quintic_meets_boundary_values():
    a, b, T = random_state(), random_state(), 0.4
    plan = _core.Quintic(a, b, T)
    t = np.linspace(0.0, T, 41)
    q, qd, qdd = plan.evaluate(t)
    assert q.shape == (41, 7) and qd.shape == (41, 7) and qdd.shape == (41, 7)
    for j in range(7):
        c = np.polyfit(t, q[:, j], 5)
        np.testing.assert_allclose(np.polyval(c, t), q[:, j], atol=1e-9)
        d1, d2 = np.polyder(c, 1), np.polyder(c, 2)
        np.testing.assert_allclose([np.polyval(c, 0), np.polyval(d1, 0), np.polyval(d2, 0)],
                                   [a.q[j], a.qd[j], a.qdd[j]], rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose([np.polyval(c, T), np.polyval(d1, T), np.polyval(d2, T)],
                                   [b.q[j], b.qd[j], b.qdd[j]], rtol=1e-6, atol=1e-6)
        # The velocities and accelerations returned are the fit's derivatives.
        np.testing.assert_allclose(qd[:, j], np.polyval(d1, t), rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(qdd[:, j], np.polyval(d2, t), rtol=1e-6, atol=1e-5)
    # The monomial coefficients in tau = t / T are the fit's, rescaled.
    c_tau = plan.coefficients
    assert c_tau.shape == (7, 6)
    fit = np.array([np.polyfit(t / T, q[:, j], 5)[::-1] for j in range(7)])
    np.testing.assert_allclose(c_tau, fit, atol=1e-7)


def test_at_outside_the_interval_and_peaks():
    a, b = random_state(), random_state()
    plan = _core.Quintic(a, b, 0.5)
    late = plan.at(1.0)
    np.testing.assert_array_equal(late.q, b.q)
    np.testing.assert_array_equal(late.qd, np.zeros(7))
    p = plan.peaks()
    _, qd, qdd = plan.evaluate(np.linspace(0, 0.5, 20001))
    assert np.all(p["velocity"] >= np.abs(qd).max(axis=0))
    assert np.all(p["acceleration"] >= np.abs(qdd).max(axis=0))
    np.testing.assert_allclose(p["velocity"], np.abs(qd).max(axis=0), rtol=1e-6)
    with pytest.raises(ValueError):
        _core.Quintic(a, b, 0.0)


def test_check_plan():
    awaiting = np.array(_core.wam_config_defaults()["awaiting_q"])
    end = awaiting + np.array([0.1, -0.1, 0.1, -0.1, 0.1, -0.1, 0.1])
    ok = _core.check_plan(_core.Quintic(_core.JointState(awaiting), _core.JointState(end), 0.8))
    assert ok == {"feasible": True, "safe": True, "reason": "", "index": -1, "time": 0.0, "value": 0.0}
    near_limit = awaiting.copy()
    near_limit[6] = 2.99
    bad = _core.check_plan(_core.Quintic(_core.JointState(awaiting), _core.JointState(near_limit), 1.0))
    assert not bad["safe"] and bad["reason"] == "joint_limit" and bad["index"] == 6
    # Limits through a config dict: a tiny velocity fraction makes the slow plan infeasible.
    slow = _core.check_plan(_core.Quintic(_core.JointState(awaiting), _core.JointState(end), 0.8),
                            limits={"velocity_fraction": 0.01})
    assert slow["safe"] and not slow["feasible"] and slow["reason"] == "velocity_limit"
    assert set(_core.plan_limits_config_defaults()) >= {"joint_margin", "sample_step"}


def test_stroke_judge_reward_of_a_single_sample():
    judge = _core.StrokeJudge(config={"c_w": 50.0, "alpha": 0.3, "beta": 0.7, "sigma_p_inv2": [100.0, 100.0, 100.0]})
    judge.set_strike_time(0.0)
    # One sample at t_h: weight 1, d = (0.05, 0, 0), racket velocity (3, 0, 4) towards the incoming ball.
    judge.add_sample(0.0, [-1.5, 0, 1], [-5, 0, 0], [-1.55, 0, 1], [3, 0, 4])
    judge.on_contact(0.0, "robot_racket", [-1.5, 0, 1])
    o = judge.finish()
    assert o["hit"] and o["reward_samples"] == 1 and o["reward_time"] == 0.0
    assert o["reward_pos"] == pytest.approx(np.exp(-0.5 * 100 * 0.05**2), abs=1e-12)  # eq. 12
    assert o["reward_vel"] == pytest.approx(15 / 25, abs=1e-12)  # eq. 13: -(-5, 0, 0).(3, 0, 4) / (5 * 5)
    assert o["reward"] == pytest.approx(0.3 * np.exp(-0.125) + 0.7 * 0.6, abs=1e-12)
    with pytest.raises(ValueError):
        judge.on_contact(0.1, "wall", [0, 0, 1])


def _reward_by_numpy(t, pb, vb, pr, vr, t_h, c):
    """Eqs. 10-15 written out: the sums over the samples where the racket moves towards the incoming ball."""
    keep = (vr[:, 0] > 0) & (vb[:, 0] < 0)
    w = np.exp(-c["c_w"] * np.abs(t - t_h))
    keep &= w >= c["weight_floor"]
    d = pb - pr
    fp = np.exp(-0.5 * np.einsum("ij,j,ij->i", d, np.asarray(c["sigma_p_inv2"]), d))
    fv = -np.einsum("ij,ij->i", vb, vr) / np.sqrt(np.einsum("ij,ij->i", vb, vb) * np.einsum("ij,ij->i", vr, vr))
    w, fp, fv = w[keep], fp[keep], fv[keep]
    rp, rv = (fp * w).sum() / w.sum(), (fv * w).sum() / w.sum()
    return c["alpha"] * rp + c["beta"] * rv, rp, rv, int(keep.sum())


def test_striking_reward_equals_a_numpy_transcription_of_eqs_10_to_15():
    rng = np.random.default_rng(11)
    for trial in range(5):
        c = {"alpha": rng.uniform(0.1, 1), "beta": rng.uniform(0.1, 1), "c_w": rng.uniform(10, 100),
             "sigma_p_inv2": list(rng.uniform(10, 500, 3)), "weight_floor": 1e-4}
        reward = _core.StrikingReward(c)
        n = 300
        t = np.arange(n) * 0.002
        pb = rng.normal([-1.5, 0, 1], 0.1, (n, 3))
        pr = rng.normal([-1.5, 0, 1], 0.1, (n, 3))
        vb = rng.normal([-3, 0, 0], 3, (n, 3))
        vr = rng.normal([1, 0, 0], 2, (n, 3))
        for k in range(n):
            reward.add_sample(t[k], pb[k], vb[k], pr[k], vr[k])
        t_h = rng.uniform(0.1, 0.5)
        r, rp, rv, m = _reward_by_numpy(t, pb, vb, pr, vr, t_h, c)
        got = reward.evaluate(t_h)
        assert got["samples"] == m and 10 < m < n
        assert got["reward_pos"] == pytest.approx(rp, abs=1e-12)
        assert got["reward_vel"] == pytest.approx(rv, abs=1e-12)
        assert got["reward"] == pytest.approx(r, abs=1e-12)
    assert _core.striking_reward_config_defaults()["c_w"] == 50.0
