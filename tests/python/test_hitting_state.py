"""Racket hitting state (cpp/planning/racket_hitting_state.h) from Python, against a reference
written here: the racket contact of shared/PHYSICS.md with the thin-shell friction impulse
(world/ball_contact.h) in NumPy, and the drag + Magnus flight integrated by SciPy's DOP853.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ttbot import _core as c

TABLE_TOP = 0.76
NET_TOP = 0.76 + 0.1525


def racket_contact(v, w, n, v_r, k):
    """Impulsive contact of a thin spherical shell with a rubber surface moving with v_r."""
    r, m = k["radius"], k["mass"]
    u = v + np.cross(w, -r * n) - v_r
    u_n = n @ u
    assert u_n < 0, "ball must approach the racket"
    u_t = u - u_n * n
    j_n = -(1 + k["racket_restitution"]) * m * u_n
    j_t = -0.4 * m * u_t
    if np.linalg.norm(j_t) > k["racket_friction"] * j_n:
        j_t *= k["racket_friction"] * j_n / np.linalg.norm(j_t)
    return v + (j_n * n + j_t) / m, w + np.cross(-r * n, j_t) / ((2 / 3) * m * r * r)


def fly(v0, w, p0, k):
    """Landing (x, y) on the table top and the gap over the net, by DOP853 with events."""
    def f(_, y):
        vel = y[3:]
        a = -k["k_drag"] * np.linalg.norm(vel) * vel + k["k_magnus"] * np.cross(w, vel)
        a[2] -= k["gravity"]
        return np.concatenate([vel, a])

    def land(_, y):
        return y[2] - (TABLE_TOP + k["radius"])
    land.terminal, land.direction = True, -1

    def net(_, y):
        return y[0]
    net.direction = 1

    sol = solve_ivp(f, (0, 3), np.concatenate([p0, v0]), method="DOP853", events=(land, net),
                    rtol=1e-10, atol=1e-12)
    assert sol.y_events[0].size, "the ball does not come down to the table"
    landing = sol.y_events[0][0][:2]
    clearance = sol.y_events[1][0][2] - k["radius"] - NET_TOP
    return landing, clearance


@pytest.mark.parametrize("spin", [(0, 0, 0), (0, 120, 0), (0, -120, 0), (30, -50, 80)])
@pytest.mark.parametrize("target", [(0.4, -0.4), (0.8, 0.0), (1.2, 0.5)])
def test_returned_ball_lands_on_target(spin, target):
    solver = c.RacketHittingState()
    k = solver.config()["nominal"]
    p, v = np.array([-1.7, 0.2, 1.0]), np.array([-5.5, -0.3, 0.8])
    s = solver.compute(p, v, np.array(spin, float), np.array(target, float))
    assert s["status"] == "ok" and s["converged"]
    n, v_r = s["normal"], s["racket_velocity"]
    assert np.linalg.norm(n) == pytest.approx(1.0)
    assert np.linalg.norm(np.cross(v_r, n)) < 1e-9
    v_out, w_out = racket_contact(v, np.array(spin, float), n, v_r, k)
    np.testing.assert_allclose(v_out, s["ball_velocity_out"], atol=1e-5)
    np.testing.assert_allclose(w_out, s["ball_spin_out"], atol=1e-3)
    landing, clearance = fly(v_out, w_out, p, k)
    assert np.linalg.norm(landing - np.array(target)) < 0.02
    assert clearance >= solver.config()["net_clearance"] - 1e-3
    np.testing.assert_allclose(s["racket_center"], p - (k["radius"] + 0.006) * n, atol=1e-12)


def test_config_dict_and_statuses():
    solver = c.RacketHittingState({"net_clearance": 0.5, "max_flight_time": 0.5})
    assert solver.config()["net_clearance"] == 0.5
    low = solver.compute([-1.6, 0, 0.84], [-5, 0, -0.5], target=[0.35, 0])
    assert low["status"] == "net_not_cleared" and not low["converged"]
    bad = c.RacketHittingState().compute([-1.7, 0, 1.0], [-5, 0, 0.5], target=[-0.5, 0])
    assert bad["status"] == "bad_input"
    with pytest.raises(Exception):
        c.RacketHittingState({"no_such_field": 1})
    assert "net_clearance" in c.hitting_state_config_fields()
    assert c.hitting_state_config_defaults()["target"] == [0.8, 0.0]
