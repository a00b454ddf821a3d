"""The ball's truth physics (cpp/world/ball_*.h, launcher.h) against physics and independent
references: the analytic parabola, SciPy's DOP853 on the same ODE written here in NumPy,
restitution and energy in contacts, the direction of Magnus and spin-kick effects, and no
tunnelling through rackets or the net at up to 25 m/s.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ttbot import _core as c

TABLE_TOP = 0.76
R = 0.020


def coeffs(**kw):
    k = c.BallCoefficients()
    for name, value in kw.items():
        setattr(k, name, value)
    return k


def no_air(**kw):
    return coeffs(k_drag=0.0, k_magnus=0.0, **kw)


def run(sim, n_steps, dt=1e-3, rackets_at=None):
    """Steps the simulator; rackets_at(k) gives the RacketMotion list of step k."""
    events, states = [], []
    for k in range(n_steps):
        rackets = rackets_at(k) if rackets_at else []
        for e in sim.step(dt, rackets):
            events.append((k, e))
        states.append(sim.state().copy())
    return events, states


# ---------------------------------------------------------------- flight

def test_flight_without_air_is_the_parabola():
    p0, v0 = np.array([1.2, -0.3, 1.0]), np.array([-5.0, 0.7, 2.5])
    traj = c.integrate_flight(no_air(), 1e-3, 1000, c.BallState(pos=p0, vel=v0))
    t = np.arange(1001)[:, None] * 1e-3
    g = np.array([0, 0, -9.81])
    err_pos = np.abs(traj[:, :3] - (p0 + v0 * t + 0.5 * g * t**2)).max()
    err_vel = np.abs(traj[:, 3:6] - (v0 + g * t)).max()
    print(f"parabola: max position error {err_pos:.2e} m, velocity {err_vel:.2e} m/s")
    assert err_pos <= 1e-9 and err_vel <= 1e-9


def _reference_rhs(k_drag, k_magnus, spin, gravity=9.81):
    def rhs(_t, y):
        v = y[3:]
        a = -k_drag * np.linalg.norm(v) * v + k_magnus * np.cross(spin, v)
        a[2] -= gravity
        return np.concatenate([v, a])
    return rhs


@pytest.mark.parametrize("spin", [(0.0, -150.0, 0.0), (30.0, 120.0, -60.0), (0.0, 0.0, 190.0)])
def test_flight_with_drag_and_spin_matches_dop853(spin):
    k = coeffs()
    spin = np.array(spin)
    p0, v0 = np.array([1.5, 0.2, 1.0]), np.array([-6.0, -0.5, 2.0])
    traj = c.integrate_flight(k, 1e-3, 1000, c.BallState(pos=p0, vel=v0, spin=spin))
    t = np.arange(1001) * 1e-3
    ref = solve_ivp(_reference_rhs(k.k_drag, k.k_magnus, spin), (0, 1), np.concatenate([p0, v0]),
                    method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t)
    err = np.linalg.norm(traj[:, :3] - ref.y[:3].T, axis=1).max()
    print(f"spin {spin}: max position error vs DOP853 over 1 s: {err:.2e} m")
    assert err <= 1e-3
    assert np.all(traj[:, 6:] == spin)  # spin is constant in flight


def test_topspin_dives_and_backspin_floats_in_flight():
    def z_at_half_second(spin_y):
        s = c.BallState(pos=[1.5, 0, 1.0], vel=[-5.0, 0, 1.5], spin=[0, spin_y, 0])
        return c.integrate_flight(coeffs(), 1e-3, 500, s)[-1, 2]
    # For a ball flying towards -x, spin along -y is topspin: w x v points down.
    top, none, back = z_at_half_second(-150.0), z_at_half_second(0.0), z_at_half_second(150.0)
    print(f"z after 0.5 s: topspin {top:.3f}, none {none:.3f}, backspin {back:.3f}")
    assert top < none - 0.05 and back > none + 0.05


# ---------------------------------------------------------------- contact

def _bounce(vel, spin, **kw):
    """Ball just above the table at (-0.6, 0) moving down; returns (event, velocity, spin) right
    after the first table contact (no air so that only the contact changes the state)."""
    sim = c.BallSimulator()
    sim.set_coefficients(no_air(gravity=0.0, **kw))
    sim.reset(c.BallState(pos=[-0.6, 0.0, TABLE_TOP + R + 0.0021], vel=vel, spin=spin))
    for _ in range(20):
        events = sim.step(1e-3)
        if events:
            return events[0], np.array(sim.state().vel), np.array(sim.state().spin)
    raise AssertionError("no bounce")


@pytest.mark.parametrize("vel", [(0.0, 0.0, -3.0), (-4.0, 1.0, -2.5), (-8.0, 0.0, -1.0)])
def test_table_bounce_normal_speed_ratio_is_restitution(vel):
    ev, v_out, _ = _bounce(vel, (0, 0, 0))
    assert ev.kind == c.ContactEvent.kTable
    assert v_out[2] / -vel[2] == pytest.approx(c.BallCoefficients().table_restitution, rel=1e-12)
    assert ev.normal_speed_in == pytest.approx(-vel[2], rel=1e-12)


def _spin_bounces(vel):
    out = {name: _bounce(vel, (0, w, 0))[1] for name, w in [("top", -150.0), ("none", 0.0), ("back", 150.0)]}
    speed = {k: -v[0] for k, v in out.items()}  # horizontal speed towards the robot
    angle = {k: math.degrees(math.atan2(v[2], -v[0])) for k, v in out.items()}
    print(f"v_in {vel}: outgoing horizontal speed {speed}, angle [deg] {angle}")
    return speed, angle


def test_topspin_kicks_forward_and_backspin_checks():
    # Steep incidence: without spin the ball leaves rolling (|v_t| <= 2.5 mu (1 + e) |v_z|), so
    # topspin and backspin both change the outcome.
    speed, angle = _spin_bounces((-2.0, 0.0, -3.0))
    assert speed["top"] > speed["none"] > speed["back"]
    assert angle["top"] < angle["none"] < angle["back"]
    # Shallow incidence: without spin the ball already slides, and in Nakashima's sliding case
    # the tangential change mu (1 + e) |v_z| does not depend on spin, so backspin equals no
    # spin while topspin (which reduces the slip until the ball rolls) still kicks.
    speed, angle = _spin_bounces((-4.0, 0.0, -3.0))
    assert speed["top"] > speed["none"] and angle["top"] < angle["none"]
    assert speed["back"] == pytest.approx(speed["none"], rel=1e-12)


def _energy(s, m=0.0027, r=R, frame_vel=np.zeros(3)):
    v = np.array(s.vel) - frame_vel
    return 0.5 * m * v @ v + 0.5 * (2 / 3) * m * r * r * np.array(s.spin) @ np.array(s.spin)


def test_contact_never_adds_energy_and_rolls_or_slides_as_nakashima():
    rng = np.random.default_rng(3)
    n_roll = n_slide = 0
    for _ in range(2000):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        v_s = rng.normal(size=3) * 5.0  # a translating surface (racket); energy in its frame
        s = c.BallState(pos=[0, 0, 0], vel=rng.normal(size=3) * 10.0, spin=rng.normal(size=3) * 150.0)
        surf = c.ContactSurface(normal=n, point_velocity=v_s, restitution=rng.uniform(0, 1),
                                friction=rng.uniform(0, 1))
        before = _energy(s, frame_vel=v_s)
        u = np.array(s.vel) + np.cross(np.array(s.spin), -R * n) - v_s
        res = c.apply_ball_contact(surf, 0.0027, R, s)
        assert res.applied == (u @ n < 0)
        assert _energy(s, frame_vel=v_s) <= before * (1 + 1e-12) + 1e-15
        if not res.applied:
            continue
        u_after = np.array(s.vel) + np.cross(np.array(s.spin), -R * n) - v_s
        assert u_after @ n == pytest.approx(-surf.restitution * (u @ n), rel=1e-9, abs=1e-12)
        slip_after = u_after - (u_after @ n) * n
        if res.sliding:
            n_slide += 1
            assert res.tangential_impulse == pytest.approx(surf.friction * res.normal_impulse, rel=1e-9)
        else:
            n_roll += 1
            assert np.linalg.norm(slip_after) < 1e-9  # leaves rolling
            assert res.tangential_impulse <= surf.friction * res.normal_impulse * (1 + 1e-12)
    assert n_roll > 100 and n_slide > 100


def test_racket_without_friction_is_the_mirror_law():
    rng = np.random.default_rng(5)
    for _ in range(100):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        v, v_r = rng.normal(size=3) * 8, rng.normal(size=3) * 5
        if n @ (v - v_r) >= 0:
            continue
        s = c.BallState(vel=v, spin=rng.normal(size=3) * 100)
        c.apply_ball_contact(c.ContactSurface(normal=n, point_velocity=v_r, restitution=0.78, friction=0.0), 0.0027, R, s)
        np.testing.assert_allclose(s.vel, v + (1 + 0.78) * (n @ (v_r - v)) * n, atol=1e-12)


def test_simulated_contacts_never_add_energy():
    """A spinning ball left to bounce on the table and floor: energy (kinetic + potential) never
    rises across a contact."""
    k = no_air()
    sim = c.BallSimulator()
    sim.set_coefficients(k)
    sim.reset(c.BallState(pos=[-0.3, 0.1, 1.3], vel=[-2.0, 0.5, 0.0], spin=[40, -120, 30]))
    m, g = k.mass, k.gravity
    prev = None
    n_contacts = 0
    for _ in range(3000):
        events = sim.step(1e-3)
        s = sim.state()
        e = _energy(s) + m * g * s.pos[2]
        if prev is not None:
            assert e <= prev * (1 + 1e-9)
        n_contacts += len(events)
        prev = e
    assert n_contacts >= 3
    assert sim.deep_penetrations() == 0


# ---------------------------------------------------------------- no tunnelling

SPEEDS = [5.0, 10.0, 15.0, 20.0, 25.0]
ANGLES = [90.0, 45.0, 15.0, 5.0]  # incidence above the surface plane [deg]


def _racket_quat_for_normal(n):
    """(w, x, y, z) turning local +z onto n."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, n)
    s, cth = np.linalg.norm(axis), z @ n
    if s < 1e-12:
        return np.array([1.0, 0, 0, 0]) if cth > 0 else np.array([0.0, 1, 0, 0])
    half = 0.5 * math.atan2(s, cth)
    return np.concatenate([[math.cos(half)], math.sin(half) * axis / s])


@pytest.mark.parametrize("racket_speed", [0.0, 5.0, 10.0])
@pytest.mark.parametrize("angle", ANGLES)
@pytest.mark.parametrize("speed", SPEEDS)
def test_ball_never_passes_through_a_racket(speed, angle, racket_speed):
    n = np.array([-1.0, 0.3, 0.2])
    n /= np.linalg.norm(n)  # face normal, towards the incoming ball
    tangent = np.cross(n, [0, 0, 1.0])
    tangent /= np.linalg.norm(tangent)
    center = np.array([-1.4, 0.1, 1.3])
    a = math.radians(angle)
    direction = -math.sin(a) * n + math.cos(a) * tangent  # towards the face
    touch = center + (0.006 + R) * n  # ball centre touching the face centre
    start = touch - 0.25 * direction
    sim = c.BallSimulator()
    sim.set_coefficients(no_air(gravity=0.0))
    sim.reset(c.BallState(pos=start, vel=speed * direction))
    q = _racket_quat_for_normal(n)
    dt = 1e-3

    t_meet = 0.25 / speed

    def racket_center(k):  # moving along +n towards the ball, at `center` when the ball touches
        return center + racket_speed * (k * dt - t_meet) * n

    def rackets_at(k):
        return [c.RacketMotion(center0=racket_center(k), center1=racket_center(k + 1), orient0=q, orient1=q,
                               velocity=racket_speed * n, id=3)]

    n_steps = int(0.25 / speed / dt) + 40
    events, states = run(sim, n_steps, dt, rackets_at)
    side = [n @ (np.array(s.pos) - racket_center(k + 1)) for k, s in enumerate(states)]
    hits = [(k, e) for k, e in events if e.kind == c.ContactEvent.kRacket and e.racket_id == 3]
    assert hits
    assert min(side) > 0.0, f"ball reached the far side: min signed distance {min(side):.4f} m"
    # Swept contact: the impact is found where the ball touches the face, not inside the blade.
    k, e = hits[0]
    c_hit = racket_center(k) + e.time_in_step / dt * (racket_center(k + 1) - racket_center(k))
    assert n @ (np.array(e.pos) - c_hit) == pytest.approx(0.006 + R, abs=1e-6)
    assert sim.deep_penetrations() == 0


@pytest.mark.parametrize("angle", ANGLES + [2.0])
@pytest.mark.parametrize("speed", SPEEDS)
def test_ball_never_passes_through_the_net(speed, angle):
    a = math.radians(angle)
    direction = np.array([math.sin(a), math.cos(a), 0.0])  # towards +x, grazing along y
    target = np.array([-0.002 - R, 0.0, TABLE_TOP + 0.08])  # touching the net's robot-side face
    sim = c.BallSimulator()
    sim.set_coefficients(no_air(gravity=0.0))
    sim.reset(c.BallState(pos=target - 0.5 * direction, vel=speed * direction))
    events, states = run(sim, int(0.5 / speed / 1e-3) + 40)
    hits = [e for _, e in events if e.kind == c.ContactEvent.kNet]
    assert hits and hits[0].pos[0] == pytest.approx(-0.002 - R, abs=1e-6)
    assert max(s.pos[0] for s in states) < 0.0


@pytest.mark.parametrize("clearance", [0.005, 0.012, 0.017, 0.0195])
@pytest.mark.parametrize("speed", SPEEDS)
def test_net_cord_clips_are_never_missed(speed, clearance):
    """A ball skimming the net's top edge with its centre `clearance` above it must touch it:
    near r the ball overlaps the edge over less than one step's travel, which a check of
    positions only at the step ends misses."""
    net_top = TABLE_TOP + 0.1525
    for phase in np.linspace(0.0, 1.0, 7, endpoint=False):  # where in a step the edge is reached
        sim = c.BallSimulator()
        sim.set_coefficients(no_air(gravity=0.0))
        sim.reset(c.BallState(pos=[-0.2 - phase * speed * 1e-3, 0.3, net_top + clearance], vel=[speed, 0, 0]))
        events, _ = run(sim, int(0.4 / speed / 1e-3) + 5)
        net = [e for _, e in events if e.kind == c.ContactEvent.kNet]
        assert net, f"missed the net cord at {speed} m/s, phase {phase:.2f}"
        assert sim.state().vel[2] > 0.0  # deflected upwards off the edge


# ---------------------------------------------------------------- launcher and RNG

def _xoshiro_reference(seed, n):
    mask = (1 << 64) - 1
    x, st = seed, []
    for _ in range(4):
        x = (x + 0x9E3779B97F4A7C15) & mask
        z = x
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        st.append(z ^ (z >> 31))
    rotl = lambda v, k: ((v << k) | (v >> (64 - k))) & mask
    out = []
    for _ in range(n):
        out.append((rotl((st[1] * 5) & mask, 7) * 9) & mask)
        t = (st[1] << 17) & mask
        st[2] ^= st[0]; st[3] ^= st[1]; st[1] ^= st[2]; st[0] ^= st[3]; st[2] ^= t
        st[3] = rotl(st[3], 45)
    return out


def test_rng_is_xoshiro256starstar_and_normal_has_unit_variance():
    rng = c.Rng(12345)
    assert [rng.next_u64() for _ in range(20)] == _xoshiro_reference(12345, 20)
    r = c.Rng(7)
    x = np.array([r.normal() for _ in range(200_000)])
    assert abs(x.mean()) < 0.01 and abs(x.std() - 1.0) < 0.01


def _serves(seed, n, config=None):
    launcher = c.BallLauncher(config or c.LauncherConfig(), seed)
    return [launcher.next_serve() for _ in range(n)]


def _flat(serve):
    s = serve.state
    return np.concatenate([[serve.time], s.pos, s.vel, s.spin, list(serve.coefficients.to_dict().values())])


def test_launcher_is_deterministic_per_seed():
    a, b, other = _serves(42, 20), _serves(42, 20), _serves(43, 20)
    assert all(np.array_equal(_flat(x), _flat(y)) for x, y in zip(a, b))
    assert all(not np.array_equal(_flat(x), _flat(y)) for x, y in zip(a, other))
    times = [s.time for s in a]
    assert np.all(np.diff(times) > 0)


def test_serves_bounce_once_on_the_robot_half():
    half_w = 1.525 / 2
    for serve in _serves(7, 60):
        speed = np.linalg.norm(serve.state.vel)
        assert 6.2 - 1e-12 <= speed <= 6.8 + 1e-12  # launcher default 6.5 +- 0.3 m/s
        sim = c.BallSimulator()
        sim.set_coefficients(serve.coefficients)
        sim.reset(serve.state)
        events, states = run(sim, 1500)
        first = events[0][1]
        assert first.kind == c.ContactEvent.kTable, first
        assert -1.37 < first.pos[0] < 0.0 and abs(first.pos[1]) < half_w
        # Only one bounce on the table before the ball passes the robot's end line.
        before_end = [e for k, e in events if e.kind == c.ContactEvent.kTable and states[k].pos[0] > -1.37]
        assert len(before_end) == 1
        passing = next(s for s in states if s.pos[0] < -1.37)
        assert passing.pos[2] > TABLE_TOP and passing.pos[1] < 0.0  # above the table, forehand side
