"""WAM kinematics against an independent NumPy DH implementation written from shared/PHYSICS.md.

The MuJoCo scene's body frames, the C++ DH forward kinematics and the C++ Jacobian are all
checked against this reference, at random configurations within the joint limits.
"""
import numpy as np
import pytest

from ttbot import _core

# PHYSICS.md, "Barrett WAM 7-DoF": (alpha, a, d), Spong convention.
DH = [(-np.pi / 2, 0.0, 0.0), (np.pi / 2, 0.0, 0.0), (-np.pi / 2, 0.045, 0.55), (np.pi / 2, -0.045, 0.0),
      (-np.pi / 2, 0.0, 0.30), (np.pi / 2, 0.0, 0.0), (0.0, 0.0, 0.0609)]
LOWER = np.array([-2.6, -2.0, -2.8, -0.9, -4.76, -1.6, -3.0])
UPPER = np.array([2.6, 2.0, 2.8, 3.1, 1.24, 1.6, 3.0])
TOL = 1e-9


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    t = np.eye(4)
    t[:3, 3] = [x, y, z]
    return t


def reference_frames(q, base):
    """world_T_i for i = 0..7: A_i = Rot_z(q_i) Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i)."""
    frames = [base]
    for (alpha, a, d), qi in zip(DH, q):
        frames.append(frames[-1] @ rot_z(qi) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha))
    return frames


def rotation_error(r1, r2):
    """Angle [rad] of r1^T r2."""
    c = np.clip((np.trace(r1.T @ r2) - 1.0) / 2.0, -1.0, 1.0)
    # arccos is ill-conditioned near 0: use the skew part instead.
    skew = r1.T @ r2 - r2.T @ r1
    return max(np.arccos(c) if c < 1 - 1e-6 else 0.0, 0.5 * np.linalg.norm([skew[2, 1], skew[0, 2], skew[1, 0]]))


def random_configurations(n, seed):
    return np.random.default_rng(seed).uniform(LOWER, UPPER, size=(n, 7))


@pytest.fixture(scope="module")
def base_tool():
    base, tool = _core.wam_config_base_and_tool()
    return np.asarray(base), np.asarray(tool)


@pytest.fixture(scope="module")
def arm():
    return _core.MujocoArm()


def test_mujoco_body_frames_follow_the_dh_table(arm, base_tool):
    base, tool = base_tool
    worst_p = worst_r = 0.0
    for q in random_configurations(200, seed=1):
        arm.set_q(q)
        ref = reference_frames(q, base)
        # Body wam_link{i} is frame i-1 turned by q_i; the flange is frame 7.
        expected = {f"wam_link{i}": ref[i - 1] @ rot_z(q[i - 1]) for i in range(1, 8)}
        expected["wam_flange"] = ref[7]
        expected["wam_base"] = ref[0]
        for name, t in expected.items():
            got = arm.body_pose(name)
            worst_p = max(worst_p, np.abs(got[:3, 3] - t[:3, 3]).max())
            worst_r = max(worst_r, rotation_error(got[:3, :3], t[:3, :3]))
        site = arm.site_pose("racket_centre")
        t = ref[7] @ tool
        worst_p = max(worst_p, np.abs(site[:3, 3] - t[:3, 3]).max())
        worst_r = max(worst_r, rotation_error(site[:3, :3], t[:3, :3]))
    print(f"MuJoCo vs NumPy DH over 200 configurations: {worst_p:.2e} m, {worst_r:.2e} rad")
    assert worst_p <= TOL and worst_r <= TOL


def test_cpp_forward_kinematics_matches_reference(base_tool):
    base, tool = base_tool
    worst = 0.0
    for q in random_configurations(200, seed=2):
        frames = _core.wam_forward_kinematics(q, base, tool)
        ref = reference_frames(q, base)
        assert len(frames) == 9
        for got, t in zip(frames, ref + [ref[7] @ tool]):
            worst = max(worst, np.abs(got[:3, 3] - t[:3, 3]).max(), rotation_error(got[:3, :3], t[:3, :3]))
    print(f"C++ DH FK vs NumPy DH: {worst:.2e}")
    assert worst <= TOL


def test_forward_kinematics_defaults_to_identity_base_and_tool():
    q = random_configurations(1, seed=3)[0]
    frames = _core.wam_forward_kinematics(q)
    np.testing.assert_allclose(frames[0], np.eye(4), atol=0)
    np.testing.assert_allclose(frames[8], frames[7], atol=0)
    # Straight arm (q = 0) in the base frame: flange at d3 + d5 + d7 above the shoulder,
    # the a3 / a4 offsets cancelling.
    flange = _core.wam_forward_kinematics(np.zeros(7))[7]
    np.testing.assert_allclose(flange[:3, 3], [0.0, 0.0, 0.55 + 0.30 + 0.0609], atol=1e-12)


def test_jacobian_matches_finite_differences(base_tool):
    base, tool = base_tool
    h = 1e-6
    worst = 0.0
    for q in random_configurations(50, seed=4):
        jac = np.asarray(_core.wam_tool_jacobian(q, base, tool))
        assert jac.shape == (6, 7)
        t0 = reference_frames(q, base)[7] @ tool
        for k in range(7):
            dq = np.zeros(7)
            dq[k] = h
            tp = reference_frames(q + dq, base)[7] @ tool
            tm = reference_frames(q - dq, base)[7] @ tool
            v = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            dr = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ t0[:3, :3].T  # = [omega]x
            w = np.array([dr[2, 1], dr[0, 2], dr[1, 0]])
            worst = max(worst, np.abs(jac[:3, k] - v).max(), np.abs(jac[3:, k] - w).max())
    print(f"Jacobian vs central differences: {worst:.2e}")
    assert worst <= 1e-7


def test_awaiting_pose_puts_the_racket_in_front_of_the_robot(arm):
    cfg = _core.wam_config_defaults()
    q = np.array(cfg["awaiting_q"])
    assert np.all(q > LOWER) and np.all(q < UPPER)
    arm.set_q(q)
    racket = arm.site_pose("racket_centre")
    x, y, z = racket[:3, 3]
    assert -1.7 < x < -1.3 and abs(y) < 0.1 and 0.9 < z < 1.1
    assert racket[0, 2] > 0.99  # blade normal towards the opponent (+x)
    assert x > cfg["base_position"][0]


def test_link_masses_are_the_barrett_spec(arm):
    spec = [10.768, 3.8749, 1.8023, 2.4007, 0.12376, 0.41797, 0.068648]  # PHYSICS.md
    for i, m in enumerate(spec, start=1):
        assert arm.body_mass(f"wam_link{i}") == pytest.approx(m, abs=1e-12)


def test_closed_loop_hold_from_python():
    q = np.array(_core.wam_config_defaults()["awaiting_q"])
    arm = _core.MujocoArm()
    arm.set_q(q)
    out = arm.step_controlled(q, np.zeros(7), np.zeros(7), n_ticks=500)
    assert out["q"].shape == (500, 7) and out["torque"].shape == (500, 7)
    assert np.abs(out["q"] - q).max() < 1e-2
