"""BallFilter (cpp/perception/ball_filter.h) against a plain NumPy EKF written here from the
header's equations: same drag (and, with estimate_spin, Magnus) model and RK4 discretisation
(Jacobian stage by stage), same white-acceleration (and spin random-walk) Q, R, quadratic-fit
initialisation with the spin prior, Mahalanobis gate, bounce with the Nakashima impulse (zero
spin for the 6-state filter, the estimated spin for the 9-state one; its Jacobian written here
in 3D vector form) and its saltation matrix, and Joseph-form update. States and covariances
must agree to 1e-9 on every frame of a simulated flight with a table bounce and an injected
outlier, for both state sizes; the polyfit estimator against np.polyfit; the config round trip.
"""

import math

import numpy as np
import pytest

from ttbot import _core as c

FRAME = 0.005
SIGMA = 0.002


def simulate(seed, spin=(0.0, -40.0, 0.0), duration=0.55, outlier_frame=None):
    sim = c.BallSimulator()
    sim.reset(c.BallState(pos=[1.3, 0.1, 0.95], vel=[-6.0, -0.2, 1.5], spin=list(spin)))
    rng = np.random.default_rng(seed)
    ts, zs, truth = [], [], []
    bounce_t = None
    for k in range(int(round(duration / FRAME)) + 1):
        if k > 0:
            for i in range(5):
                for e in sim.step(FRAME / 5, [], 4):
                    if e.kind == c.ContactEvent.kTable and bounce_t is None:
                        bounce_t = (k - 1) * FRAME + i * FRAME / 5 + e.time_in_step
        s = sim.state()
        z = np.array(s.pos) + rng.normal(0.0, SIGMA, 3)
        if k == outlier_frame:
            z[1] += 0.3
        ts.append(k * FRAME)
        zs.append(z)
        truth.append(np.r_[s.pos, s.vel, s.spin])
    return np.array(ts), np.array(zs), np.array(truth), bounce_t


def skew(u):
    """[u]x with [u]x w = u x w."""
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


def state_of(e, spin):
    """(p, v[, w]) and its covariance from an estimate dict."""
    if not spin:
        return np.r_[e["pos"], e["vel"]], np.asarray(e["cov"])
    P = np.block([[e["cov"], np.asarray(e["spin_pv_cov"]).T], [e["spin_pv_cov"], e["spin_cov"]]])
    return np.r_[e["pos"], e["vel"], e["spin"]], P


class RefEkf:
    """Independent NumPy implementation of the filter's EKF path (no re-initialisation)."""

    def __init__(self, cfg):
        b, tab = cfg["ball"], cfg["table"]
        self.g, self.k, self.r = b["gravity"], b["k_drag"], b["radius"]
        self.e, self.mu = b["table_restitution"], b["table_friction"]
        self.floor = tab["height"] + self.r
        self.hl, self.hw = 0.5 * tab["length"], 0.5 * tab["width"]
        self.q = cfg["accel_noise"] ** 2
        self.sig = cfg["measurement_sigma"]
        self.R = self.sig**2 * np.eye(3)
        self.gate = cfg["gate_chi2"]
        self.n_init = cfg["init_points"]
        self.max_step = cfg["max_step"]
        self.bv_t, self.bv_n = cfg["bounce_vel_sigma_t"], cfg["bounce_vel_sigma_n"]
        self.spin = bool(cfg["estimate_spin"]) and cfg["estimator"] == "ekf"
        self.n = 9 if self.spin else 6
        self.km = b["k_magnus"] if self.spin else 0.0
        self.qw = cfg["spin_noise"] ** 2
        self.w0 = cfg["spin_prior_sigma"]
        self.bw = cfg["bounce_spin_sigma"]
        self.pts, self.x, self.P, self.t = [], None, None, None
        self.rejected = self.bounces = 0

    def accel(self, v, w=np.zeros(3)):
        s = np.linalg.norm(v)
        a = -self.k * s * v - np.array([0.0, 0.0, self.g]) + self.km * np.cross(w, v)
        A = -self.k * (s * np.eye(3) + (np.outer(v, v) / s if s > 0 else 0.0)) + self.km * skew(w)
        return a, A

    def rk4_spin(self, x, h):
        """One RK4 step of (p, v, w); Jacobian by the chain rule on the stacked (v, w) stages."""
        p, v1, w = x[:3], x[3:6], x[6:]
        I, Z = np.eye(3), np.zeros((3, 3))
        vs, dvs, acs, das = [v1], [np.hstack([I, Z])], [], []
        for c in (0.5, 0.5, 1.0, None):
            a, A = self.accel(vs[-1], w)
            da = A @ dvs[-1] + np.hstack([Z, -self.km * skew(vs[-1])])  # d a_i / d(v, w)
            acs.append(a)
            das.append(da)
            if c is not None:
                vs.append(v1 + c * h * a)
                dvs.append(np.hstack([I, Z]) + c * h * da)
        wts = (1.0, 2.0, 2.0, 1.0)
        xn = np.r_[p + h / 6 * sum(k * v for k, v in zip(wts, vs)), v1 + h / 6 * sum(k * a for k, a in zip(wts, acs)), w]
        F = np.eye(9)
        F[:3, 3:] = h / 6 * sum(k * d for k, d in zip(wts, dvs))
        F[3:6, 3:] = np.hstack([I, Z]) + h / 6 * sum(k * d for k, d in zip(wts, das))
        return xn, F

    def rebound_spin(self, v, w):
        """Nakashima impulse on the static table in 3D vector form, and d(v+, w+)/d(v, w)."""
        n = np.array([0.0, 0.0, 1.0])
        L = -self.r * n
        Pt = np.eye(3) - np.outer(n, n)
        u = v + np.cross(w, L)
        du = np.hstack([np.eye(3), -skew(L)])  # d u / d(v, w)
        un = n @ u
        ut = Pt @ u
        jn = -(1 + self.e) * un  # J_n / m
        djn = -(1 + self.e) * n @ du
        if 0.4 * np.linalg.norm(ut) <= self.mu * jn:
            jt, djt = -0.4 * ut, -0.4 * Pt @ du
        else:
            m = np.linalg.norm(ut)
            uh = ut / m
            jt = -self.mu * jn * uh
            djt = -self.mu * (np.outer(uh, djn) + jn * (Pt - np.outer(uh, uh)) @ Pt @ du / m)
        k = 1.5 / self.r  # m / I * (one r of the lever is in L)
        vo = v + jn * n + jt
        wo = w + k / self.r * np.cross(L, jt)
        J = np.zeros((6, 6))
        J[:3] = np.hstack([np.eye(3), np.zeros((3, 3))]) + np.outer(n, djn) + djt
        J[3:] = np.hstack([np.zeros((3, 3)), np.eye(3)]) + k / self.r * skew(L) @ djt
        return vo, wo, J

    def rk4(self, x, h):
        p, v1 = x[:3], x[3:]
        a1, A1 = self.accel(v1)
        v2 = v1 + 0.5 * h * a1
        a2, A2 = self.accel(v2)
        v3 = v1 + 0.5 * h * a2
        a3, A3 = self.accel(v3)
        v4 = v1 + h * a3
        a4, A4 = self.accel(v4)
        I = np.eye(3)
        dv2 = I + 0.5 * h * A1
        da2 = A2 @ dv2
        dv3 = I + 0.5 * h * da2
        da3 = A3 @ dv3
        dv4 = I + h * da3
        da4 = A4 @ dv4
        F = np.eye(6)
        F[:3, 3:] = h / 6 * (I + 2 * dv2 + 2 * dv3 + dv4)
        F[3:, 3:] = I + h / 6 * (A1 + 2 * da2 + 2 * da3 + da4)
        xn = np.r_[p + h / 6 * (v1 + 2 * v2 + 2 * v3 + v4), v1 + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)]
        return xn, F

    def Q(self, h):
        q = self.q
        Q = np.block([[q * h**3 / 3 * np.eye(3), q * h**2 / 2 * np.eye(3)],
                      [q * h**2 / 2 * np.eye(3), q * h * np.eye(3)]])
        if self.spin:
            Q = np.block([[Q, np.zeros((6, 3))], [np.zeros((3, 6)), self.qw * h * np.eye(3)]])
        return Q

    def step(self, x, h):
        return self.rk4_spin(x, h) if self.spin else self.rk4(x, h)

    def deriv(self, x):
        if self.spin:
            return np.r_[x[3:6], self.accel(x[3:6], x[6:])[0], np.zeros(3)]
        return np.r_[x[3:], self.accel(x[3:])[0]]

    def rebound(self, v):
        # Zero spin, static table: slip u_t = v_t; rolling if 0.4 |u_t| <= mu (1 + e) |v_z|.
        ut = v[:2]
        jn = (1 + self.e) * -v[2]
        J = np.zeros((3, 3))
        J[2, 2] = -self.e
        if 0.4 * np.linalg.norm(ut) <= self.mu * jn:
            J[0, 0] = J[1, 1] = 0.6
            return np.r_[0.6 * ut, -self.e * v[2]], J
        un = np.linalg.norm(ut)
        uh = ut / un
        s = self.mu * jn
        J[:2, :2] = np.eye(2) - s / un * (np.eye(2) - np.outer(uh, uh))
        J[:2, 2] = self.mu * (1 + self.e) * uh
        return np.r_[ut - s * uh, -self.e * v[2]], J

    def substep(self, x, P, h):
        x1, F = self.step(x, h)
        g0, g1 = x[2] - self.floor, x1[2] - self.floor
        if not (g0 > 0 and g1 <= 0):
            return x1, F @ P @ F.T + self.Q(h)
        lo, hi, tau = 0.0, h, h * g0 / (g0 - g1)
        for _ in range(50):
            xc, _ = self.step(x, tau)
            g = xc[2] - self.floor
            if abs(g) <= 1e-12:
                break
            if g > 0:
                lo = tau
            else:
                hi = tau
            nxt = tau - g / xc[5]
            tau = nxt if lo < nxt < hi else 0.5 * (lo + hi)
        if abs(xc[0]) > self.hl or abs(xc[1]) > self.hw:
            return x1, F @ P @ F.T + self.Q(h)
        self.bounces += 1
        xc, Fa = self.step(x, tau)
        P = Fa @ P @ Fa.T + self.Q(tau)
        fin = self.deriv(xc)
        DR = np.eye(self.n)
        if self.spin:
            vo, wo, DR[3:, 3:] = self.rebound_spin(xc[3:6], xc[6:])
            xc = np.r_[xc[:3], vo, wo]
        else:
            vout, DR[3:, 3:] = self.rebound(xc[3:])
            xc = np.r_[xc[:3], vout]
        fout = self.deriv(xc)
        Xi = DR + np.outer(fout - DR @ fin, np.eye(self.n)[2]) / fin[2]
        Qb = [0, 0, 0, self.bv_t**2, self.bv_t**2, self.bv_n**2] + ([self.bw**2] * 3 if self.spin else [])
        P = Xi @ P @ Xi.T + np.diag(Qb)
        rest = h - tau
        if rest > 0:
            xc, Fb = self.step(xc, rest)
            P = Fb @ P @ Fb.T + self.Q(rest)
        return xc, P

    def propagate(self, x, P, dt):
        n = max(1, math.ceil(dt / self.max_step - 1e-9))
        for _ in range(n):
            x, P = self.substep(x, P, dt / n)
        return x, 0.5 * (P + P.T)

    def fit(self, ts, zs):
        ts, zs = np.asarray(ts), np.asarray(zs)
        T = ts[-1] - ts[0]
        s = (ts - ts[-1]) / T
        B = np.c_[np.ones_like(s), s, 0.5 * s * s]
        inv = np.linalg.inv(B.T @ B)
        d = inv @ B.T @ zs
        x = np.r_[d[0], d[1] / T]
        P = np.zeros((6, 6))
        for k in range(3):
            P[k, k] = self.sig**2 * inv[0, 0]
            P[k, k + 3] = P[k + 3, k] = self.sig**2 * inv[0, 1] / T
            P[k + 3, k + 3] = self.sig**2 * inv[1, 1] / T**2
        return x, P

    def update(self, t, z):
        if self.x is None:
            self.pts.append((t, z))
            if len(self.pts) == self.n_init:
                self.x, self.P = self.fit(*zip(*self.pts))
                if self.spin:
                    self.x = np.r_[self.x, np.zeros(3)]
                    self.P = np.block([[self.P, np.zeros((6, 3))], [np.zeros((3, 6)), self.w0**2 * np.eye(3)]])
                self.t = t
            return
        x, P = self.propagate(self.x, self.P, t - self.t)
        self.t = t
        y = z - x[:3]
        S = P[:3, :3] + self.R
        if y @ np.linalg.solve(S, y) > self.gate:
            self.rejected += 1
            self.x, self.P = x, P
            return
        K = P[:, :3] @ np.linalg.inv(S)
        IKH = np.eye(self.n)
        IKH[:, :3] -= K
        self.x = x + K @ y
        P = IKH @ P @ IKH.T + K @ self.R @ K.T
        self.P = 0.5 * (P + P.T)


@pytest.mark.parametrize("spin", [False, True])
def test_filter_matches_numpy_reference_through_bounce_and_outlier(spin):
    ts, zs, truth, bounce_t = simulate(seed=11, outlier_frame=30)
    assert bounce_t is not None
    cfg = c.ball_filter_config_defaults()
    cfg["estimate_spin"] = spin
    f = c.BallFilter(cfg)
    ref = RefEkf(cfg)
    compared = 0
    for t, z in zip(ts, zs):
        f.update(t, z)
        ref.update(t, z)
        if ref.x is None:
            assert f.status == "initialising"
            continue
        x, P = state_of(f.estimate, spin)
        np.testing.assert_allclose(x, ref.x, rtol=0, atol=1e-9)
        scale = np.abs(ref.P).max()
        np.testing.assert_allclose(P, ref.P, rtol=1e-9, atol=1e-9 * scale)
        if not spin:
            assert not np.any(f.estimate["spin"]) and not np.any(f.estimate["spin_cov"])
        compared += 1
    assert compared == len(ts) - cfg["init_points"] + 1
    assert f.rejected == ref.rejected >= 1
    assert ref.n == (9 if spin else 6)
    assert f.bounces == ref.bounces == 1
    assert f.status == "tracking"
    # The estimate follows the truth after the bounce too.
    assert np.linalg.norm(f.estimate["vel"] - truth[-1][3:6]) < 0.15
    if spin:  # the table turned the -40 rad/s topspin into ~-120 rad/s: the spin state was exercised
        assert np.linalg.norm(np.asarray(f.estimate["spin"]) - truth[-1][6:]) < 20.0


@pytest.mark.parametrize("spin", [False, True])
def test_predict_through_the_bounce_matches_reference(spin):
    ts, zs, _, bounce_t = simulate(seed=3, outlier_frame=None)
    cfg = c.ball_filter_config_defaults()
    cfg["estimate_spin"] = spin
    f, ref = c.BallFilter(cfg), RefEkf(cfg)
    k = int(0.2 / FRAME)
    for t, z in zip(ts[: k + 1], zs[: k + 1]):
        f.update(t, z)
        ref.update(t, z)
    horizon = bounce_t + 0.05 - ts[k]  # well past the bounce
    xp, Pp = state_of(f.predict(ts[k] + horizon), spin)
    x, P = ref.propagate(ref.x, ref.P, horizon)
    assert ref.bounces == 1
    np.testing.assert_allclose(xp, x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(Pp, P, rtol=1e-9, atol=1e-9 * np.abs(P).max())
    assert f.bounces == 0  # predict leaves the filter alone


def test_polyfit_estimator_is_the_sliding_quadratic_fit():
    ts, zs, _, bounce_t = simulate(seed=5, outlier_frame=None)
    cfg = {"estimator": "polyfit", "polyfit_window": 8}
    f = c.BallFilter(cfg)
    for k, (t, z) in enumerate(zip(ts, zs)):
        f.update(t, z)
        if k >= 8 and t < bounce_t:
            tau = ts[k - 7 : k + 1] - t
            for ax in range(3):
                c2, c1, c0 = np.polyfit(tau, zs[k - 7 : k + 1, ax], 2)
                assert f.estimate["pos"][ax] == pytest.approx(c0, abs=1e-9)
                assert f.estimate["vel"][ax] == pytest.approx(c1, abs=1e-7)
    assert f.bounces == 1


def test_config_round_trip_and_checks():
    d = c.ball_filter_config_defaults()
    assert d["estimator"] == "ekf" and d["ball"]["k_drag"] == pytest.approx(0.14)
    f = c.BallFilter({"accel_noise": 0.5, "gate_chi2": 11.34, "reinit_chi2": 100.0})
    assert f.config()["accel_noise"] == 0.5 and f.config()["gate_chi2"] == 11.34
    assert "gate_chi2" in c.ball_filter_config_fields()
    with pytest.raises(Exception):
        c.BallFilter({"estimator": "kalman"})
    with pytest.raises(Exception):
        c.BallFilter({"no_such_key": 1})
    assert c.BallFilter().status == "empty" and c.BallFilter().predict(1.0) is None
