"""Flight prediction and striking points through the bindings (cpp/prediction/*.h) against
references written here: the drag-free parabola with the table bounce in NumPy, and SciPy's
DOP853 with events on the full drag + Magnus model; the validity flags, the set H and the
virtual-plane selector, and the config round trip.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ttbot import _core as c

G, R = 9.81, 0.020
TOP = 0.76 + R  # ball centre height at a table contact
HALF_LENGTH, HALF_WIDTH = 1.37, 0.7625
X_H = -1.7
# The plane and box these serves were chosen for (the defaults move with calibration).
PINNED = {"hitting_plane_x": X_H, "workspace": {"box_min": [-1.8, -0.75, 0.85], "box_max": [-1.6, 0.75, 1.3]}}


def _predictor(**over):
    cfg = {**PINNED, **over}
    return c.FlightPredictor(cfg)
E_TABLE, MU_TABLE = 0.93, 0.25

# Opponent-end serves that bounce once on the robot's half and then cross x = -1.7.
SERVES = [
    ([1.2, 0.1, 1.10], [-5.5, -0.2, 0.8], [0.0, 0.0, 0.0]),
    ([1.2, -0.2, 1.2], [-7.0, 0.4, -0.5], [0.0, 100.0, 0.0]),
    ([1.2, 0.0, 1.1], [-6.5, 0.0, 0.3], [0.0, 0.0, 60.0]),
    ([1.2, 0.1, 1.00], [-6.0, 0.2, -2.5], [0.0, -100.0, 0.0]),
]


def table_bounce(v, w):
    """Nakashima's bounce on the static table (normal +z), thin shell I = 2/3 m r^2."""
    v, w = np.asarray(v, float), np.asarray(w, float)
    slip = np.array([v[0] - R * w[1], v[1] + R * w[0]])
    jn = (1.0 + E_TABLE) * -v[2]  # normal impulse per mass
    dv = -0.4 * slip
    if np.linalg.norm(dv) > MU_TABLE * jn:
        dv = -MU_TABLE * jn * slip / np.linalg.norm(slip)
    v_out = np.array([v[0] + dv[0], v[1] + dv[1], -E_TABLE * v[2]])
    w_out = np.array([w[0] + 1.5 * dv[1] / R, w[1] - 1.5 * dv[0] / R, w[2]])
    return v_out, w_out


def parabola_crossing(p, v, w):
    """Drag- and Magnus-free flight through table bounces to x = X_H: (t, pos, vel, bounce times)."""
    p, v, w = (np.asarray(a, float) for a in (p, v, w))
    t, bounces = 0.0, []
    for _ in range(10):
        tb = (v[2] + np.sqrt(v[2] ** 2 + 2 * G * (p[2] - TOP))) / G
        tx = (X_H - p[0]) / v[0]
        at = lambda tau: p + tau * v - 0.5 * G * tau**2 * np.array([0, 0, 1.0])  # noqa: E731
        pb = at(tb)
        on_table = abs(pb[0]) <= HALF_LENGTH and abs(pb[1]) <= HALF_WIDTH
        if 0 < tx and (tx < tb or not on_table):
            return t + tx, at(tx), v - G * tx * np.array([0, 0, 1.0]), bounces
        vin = v - G * tb * np.array([0, 0, 1.0])
        v, w = table_bounce(vin, w)
        p, t = pb, t + tb
        bounces.append(t)
    raise AssertionError("no crossing")


def dop853_crossing(p, v, w, k_drag=0.14, k_magnus=0.004):
    """Full model integrated by DOP853 with events for the table top and the plane."""
    y = np.concatenate([p, v]).astype(float)
    w = np.asarray(w, float)
    t, bounces = 0.0, []

    def rhs(_, s):
        vel = s[3:]
        acc = -k_drag * np.linalg.norm(vel) * vel + k_magnus * np.cross(w, vel) - np.array([0, 0, G])
        return np.concatenate([vel, acc])

    def hit_table(_, s):  # only the top face; beside the table the ball falls past it
        over = abs(s[0]) <= HALF_LENGTH and abs(s[1]) <= HALF_WIDTH
        return s[2] - TOP if over else 1.0

    def hit_plane(_, s):
        return s[0] - X_H

    hit_table.terminal = hit_plane.terminal = True
    hit_table.direction = hit_plane.direction = -1
    for _ in range(10):
        sol = solve_ivp(rhs, (t, t + 2.0), y, method="DOP853", rtol=1e-12, atol=1e-13,
                        events=(hit_table, hit_plane))
        if sol.t_events[1].size:
            return sol.t_events[1][0], sol.y_events[1][0][:3], bounces
        assert sol.t_events[0].size, "neither table nor plane"
        t, y = sol.t_events[0][0], sol.y_events[0][0].copy()
        y[3:], w = table_bounce(y[3:], w)
        bounces.append(t)
    raise AssertionError("no crossing")


def drag_free():
    return _predictor(ball={"k_drag": 0.0}, use_magnus=False)


@pytest.mark.parametrize("serve", SERVES[:3])
def test_drag_free_crossing_matches_numpy_parabola(serve):
    p0, v0, w0 = serve
    t_ref, pos_ref, vel_ref, bounces_ref = parabola_crossing(p0, v0, w0)
    r = drag_free().predict(0.0, p0, v0, w0)
    assert r["valid"]
    x = r["plane_crossing"]
    assert x["t"] == pytest.approx(t_ref, abs=1e-10)
    np.testing.assert_allclose(x["pos"], pos_ref, atol=1e-10)
    np.testing.assert_allclose(x["vel"], vel_ref, atol=1e-9)
    np.testing.assert_allclose([b["in"]["t"] for b in r["bounces"]], bounces_ref, atol=1e-10)
    # Samples before the first bounce lie on the parabola, on the 2 ms grid.
    s = r["samples"]
    before = s[: r["bounces"][0]["next_sample"]]
    t = before[:, 0]
    np.testing.assert_allclose(t, 0.002 * np.arange(len(t)), atol=1e-14)
    expect = np.asarray(p0) + np.outer(t, v0) - 0.5 * G * np.outer(t**2, [0, 0, 1])
    np.testing.assert_allclose(before[:, 1:4], expect, atol=1e-11)


@pytest.mark.parametrize("serve", SERVES)
def test_full_model_crossing_matches_dop853(serve):
    p0, v0, w0 = serve
    t_ref, pos_ref, bounces_ref = dop853_crossing(p0, v0, w0)
    r = _predictor().predict(0.0, p0, v0, w0)
    assert r["valid"] and r["stop"] == "passed"
    x = r["plane_crossing"]
    assert x["t"] == pytest.approx(t_ref, abs=1e-9)
    np.testing.assert_allclose(x["pos"], pos_ref, atol=1e-9)
    np.testing.assert_allclose([b["in"]["t"] for b in r["bounces"]], bounces_ref, atol=1e-9)
    assert r["robot_bounce"] == r["bounces"][-1]
    assert r["robot_bounce"]["robot_half"]


def test_flags_and_stops():
    pred = _predictor()
    away = pred.predict(0.0, [-1.0, 0.0, 1.0], [5.0, 0.0, 1.0])
    assert not away["towards_robot"] and not away["valid"]
    assert away["plane_crossing"] is None and away["robot_bounce"] is None
    net = pred.predict(0.0, [1.2, 0.1, 0.95], [-6.0, 0.0, 0.0])
    assert net["stop"] == "net" and not net["valid"]
    assert (net["samples"][:, 1] > 0).all()
    floor = pred.predict(0.0, [-1.0, 1.0, 1.0], [-0.5, 0.0, 0.0])
    assert floor["stop"] == "floor" and floor["bounces"] == []
    short = _predictor(horizon=0.1).predict(1.0, *SERVES[0])
    assert short["stop"] == "horizon" and short["samples"].shape == (51, 10)
    assert short["samples"][-1, 0] == pytest.approx(1.1, abs=1e-12)
    rest = pred.predict(0.0, [-0.5, 0.0, 1.0], [0.0, 0.0, 0.0])
    assert rest["stop"] == "too_many_bounces" and len(rest["bounces"]) == 4


def test_striking_point_set_and_selector():
    pred = _predictor()
    cfg = pred.config()
    lo, hi = np.array(cfg["workspace"]["box_min"]), np.array(cfg["workspace"]["box_max"])
    r = pred.predict(2.0, *SERVES[1])
    H = pred.striking_point_set(2.0)
    pts = H.points
    assert len(H) == pts.shape[0] > 0 and pts.shape[1] == 7
    assert ((pts[:, 1:4] >= lo) & (pts[:, 1:4] <= hi)).all()
    assert (np.diff(pts[:, 0]) > 0).all()
    t_b = r["robot_bounce"]["in"]["t"]
    assert (pts[:, 0] > t_b).all() and (pts[:, 0] >= 2.0 + cfg["min_reaction_time"]).all()
    x = r["plane_crossing"]
    k = H.plane_crossing_index
    assert k >= 0 and H.plane_x == X_H and not H.truncated
    np.testing.assert_array_equal(pts[k], np.concatenate([[x["t"]], x["pos"], x["vel"]]))
    h = c.VirtualPlaneSelector().select(H)
    assert h["t"] == x["t"]
    np.testing.assert_array_equal(h["pos"], x["pos"])
    # Too late for the crossing: the nearest later point beyond the plane.
    H = pred.striking_point_set(x["t"] - 0.01)
    assert H.plane_crossing_index == -1 and len(H) > 0
    h = c.VirtualPlaneSelector().select(H)
    i = np.argmin(np.abs(H.points[:, 1] - X_H))
    assert h["t"] == H.points[i, 0] and h["pos"][0] < X_H
    # Nothing to strike.
    pred.predict(0.0, [-1.0, 0.0, 1.0], [5.0, 0.0, 1.0])
    H = pred.striking_point_set(0.0)
    assert len(H) == 0 and H.points.shape == (0, 7)
    assert c.VirtualPlaneSelector().select(H) is None


def test_config_round_trip_and_errors():
    defaults = c.prediction_config_defaults()
    assert defaults["hitting_plane_x"] == c.default_config()["strike"]["prediction"]["hitting_plane_x"] and defaults["workspace"]["shape"] == "box"
    a = c.FlightPredictor({"hitting_plane_x": -1.5, "workspace": {"shape": "sphere"}}).config()
    b = c.FlightPredictor("hitting_plane_x: -1.5\nworkspace: {shape: sphere}\n").config()
    assert a == b and a["hitting_plane_x"] == -1.5 and a["workspace"]["shape"] == "sphere"
    assert a["dt"] == defaults["dt"]
    assert "hitting_plane_x" in c.prediction_config_fields()
    with pytest.raises(c.ConfigError):
        c.FlightPredictor({"horizon": 100.0})
    with pytest.raises(c.ConfigError):
        c.FlightPredictor({"dt": 0.0001, "horizon": 1.0})  # more samples than the buffer
    with pytest.raises(c.ConfigError):
        c.FlightPredictor({"workspace": {"shape": "cube"}})
