"""Analytic checks of the linear contact law (physics.md §1).

References: the damped linear oscillator (any vibrations text); Chung & Ooi,
"Benchmark tests for verifying discrete element modelling codes at particle
level", Granular Matter 13 (2011) 643-656, test 4 (oblique impact with a plane).
"""
import functools
import math

import numpy as np
import pytest

from taichi_crusher import walls
from taichi_crusher.simulation import Contact, Material, Simulation

R = 0.01            # m
RHO = 2650.0        # kg/m^3
E = 70e9            # Pa
NO_GRAVITY = (0.0, 0.0, 0.0)


def restitution(beta):
    """e = exp(-pi beta / sqrt(1 - beta^2)) for a linear spring-dashpot."""
    return math.exp(-math.pi * beta / math.sqrt(1.0 - beta * beta))


def beta_for(e):
    """Damping ratio giving restitution e: beta = -ln e / sqrt(pi^2 + ln^2 e)."""
    return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)


def two_ball_impact(beta, v=1.0, dt_safety=0.01):
    """Head-on impact of two equal balls closing at relative speed 2v.

    Returns (restitution, contact duration, peak overlap) measured with
    sub-step linear interpolation of the overlap's sign changes.
    """
    sim = Simulation(domain=([-0.1, -0.1, -0.1], [0.1, 0.1, 0.1]), max_radius=R, gravity=NO_GRAVITY,
                     material=Material(RHO, E), contact=Contact(damping_ratio=beta, friction=0.0),
                     dt_safety=dt_safety, kernel_mode="serial")
    gap = 1e-7
    sim.add_balls([[-R - gap / 2, 0, 0], [R + gap / 2, 0, 0]], R, v=[[v, 0, 0], [-v, 0, 0]])
    sim.prime()
    times, overlaps = [0.0], [-gap]
    for _ in range(200000):
        sim.run(steps=1)
        x = sim.engine.state.p.x.to_numpy()
        times.append(sim.time)
        overlaps.append(2 * R - (x[1, 0] - x[0, 0]))
        if overlaps[-1] < 0 < overlaps[-2]:
            break
    t, d = np.array(times), np.array(overlaps)
    k0 = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))[0]
    k1 = np.flatnonzero((d[:-1] > 0) & (d[1:] <= 0))[0]
    t_in = t[k0] - d[k0] * (t[k0 + 1] - t[k0]) / (d[k0 + 1] - d[k0])
    t_out = t[k1] - d[k1] * (t[k1 + 1] - t[k1]) / (d[k1 + 1] - d[k1])
    b = sim.balls()
    e = (b["v"][1, 0] - b["v"][0, 0]) / (2 * v)
    return e, t_out - t_in, d.max(), sim


@pytest.mark.parametrize("beta", [0.05, 0.11, 0.3])
def test_normal_restitution(beta):
    """e = exp(-pi beta / sqrt(1 - beta^2)) within 0.5 % (damped linear oscillator)."""
    e, _, _, _ = two_ball_impact(beta)
    assert e == pytest.approx(restitution(beta), rel=5e-3)


def test_contact_duration_and_peak_overlap():
    """Undamped: duration pi sqrt(m_c / K), peak overlap v_rel sqrt(m_c / K), within 1 %.

    m_c = m / 2 (equal balls), K = (4 R E) / 2 (springs in series), v_rel = 2 v.
    """
    v = 1.0
    e, duration, peak, sim = two_ball_impact(0.0, v=v)
    m = RHO * 4 / 3 * math.pi * R ** 3
    mc, K = m / 2, 4 * R * E / 2
    assert duration == pytest.approx(math.pi * math.sqrt(mc / K), rel=1e-2)
    assert peak == pytest.approx(2 * v * math.sqrt(mc / K), rel=1e-2)
    assert e == pytest.approx(1.0, abs=1e-3)


# Chung & Ooi (2011) test 4: alumina sphere on an aluminium-alloy plane.
CO_R, CO_RHO, CO_E, CO_MU, CO_E_N, CO_V = 0.0025, 4000.0, 380e9, 0.092, 0.98, 3.9


def oblique_impact(theta_deg, dt_safety=0.02, friction=CO_MU, shear_damping_ratio=None):
    """Sphere hits the plane z = 0 at speed CO_V, theta from the normal.

    Returns (tangential restitution v_t'/v_t, spin w_y after, normal restitution).
    shear_damping_ratio None: the shear dashpot has the normal one's ratio.
    """
    sim = oblique_simulation(theta_deg, dt_safety, friction, shear_damping_ratio)
    th = math.radians(theta_deg)
    vt, vn = CO_V * math.sin(th), CO_V * math.cos(th)
    t_contact = math.pi * math.sqrt(sim.balls()["mass"][0] / (4 * CO_R * CO_E))
    sim.run(duration=1e-6 / vn + 3 * t_contact)
    b = sim.balls()
    assert b["x"][0, 2] > CO_R, "ball must have left the plane"
    return b["v"][0, 0] / vt, b["w"][0, 1], b["v"][0, 2] / vn


def oblique_simulation(theta_deg, dt_safety=0.02, friction=CO_MU, shear_damping_ratio=None):
    """The primed scene of :func:`oblique_impact`, the ball 1 um above the plane."""
    beta = beta_for(CO_E_N)
    sim = Simulation(domain=([-0.05, -0.05, -0.01], [0.05, 0.05, 0.05]),
                     walls=[walls.Plane(friction=friction)],
                     max_radius=CO_R, gravity=NO_GRAVITY, material=Material(CO_RHO, CO_E),
                     contact=Contact(damping_ratio=beta, shear_damping_ratio=shear_damping_ratio,
                                     friction=friction),
                     dt_safety=dt_safety, kernel_mode="serial")
    th = math.radians(theta_deg)
    vt, vn = CO_V * math.sin(th), CO_V * math.cos(th)
    sim.add_balls([[0, 0, CO_R + 1e-6]], CO_R, v=[[vt, 0, -vn]])
    sim.prime()
    return sim


WALL_STIFFNESS = 1e13       # N/m, walls.Plane's default kn = ks


def co_contact_constants():
    """(m, I, K) of the Chung & Ooi sphere on the plane: K = 4 R E in series with the
    wall's 1e13 N/m, the same for the normal and the shear spring (ks = kn)."""
    m = CO_RHO * 4 / 3 * math.pi * CO_R ** 3
    kb = 4 * CO_R * CO_E
    return m, 0.4 * m * CO_R ** 2, kb * WALL_STIFFNESS / (kb + WALL_STIFFNESS)


def oblique_oracle(thetas, friction, beta_n, beta_s, steps=1000):
    """Independent numpy integration of the oblique impact (the oracle of the rolling
    regime, where partial slip leaves no closed form).

    The same equations as taichi_crusher/contact.py's docstring states them, written out
    in the x-z plane for spin w_y: overlap delta = R - z; normal force K delta -
    c_n v_z (dashpot in tension too, contact while delta > 0); the contact point at
    R - delta/2 below the centre, slipping at v_c = v_x - (R - delta/2) w_y; shear
    spring F_s <- F_s - K v_c dt, capped at mu K delta (then no shear dashpot), else
    F_x = F_s - c_s v_c; torque -(R - delta/2) F_x; c = 2 beta sqrt(m K). Velocity
    Verlet with ``steps`` steps per contact duration (the engine takes about 150),
    vectorised over the angles. Returns arrays (e_t, w_y R / v_n, e_n).
    """
    th = np.radians(np.asarray(thetas, dtype=float))
    m, inertia, k = co_contact_constants()
    cn, cs = 2 * beta_n * math.sqrt(m * k), 2 * beta_s * math.sqrt(m * k)
    dt = math.pi / (math.sqrt(k / m) * math.sqrt(1 - beta_n ** 2)) / steps
    vt0, vn0 = CO_V * np.sin(th), CO_V * np.cos(th)
    vx, vz, w = vt0.copy(), -vn0, np.zeros_like(th)
    z, fs = np.full_like(th, CO_R), np.zeros_like(th)
    fx, fz, arm = np.zeros_like(th), np.zeros_like(th), np.full_like(th, CO_R)
    for _ in range(20 * steps):
        vx, vz = vx + 0.5 * dt * fx / m, vz + 0.5 * dt * fz / m
        w = w - 0.5 * dt * arm * fx / inertia
        z = z + dt * vz
        delta = CO_R - z
        inside = delta > 0
        arm = CO_R - 0.5 * np.maximum(delta, 0.0)
        vc = vx - arm * w
        fs = np.where(inside, fs - k * dt * vc, 0.0)
        cap = friction * k * np.maximum(delta, 0.0)
        sliding = np.abs(fs) > cap
        fs = np.where(sliding, np.sign(fs) * cap, fs)
        fx = np.where(inside, np.where(sliding, fs, fs - cs * vc), 0.0)
        fz = np.where(inside, k * delta - cn * vz, 0.0)
        vx, vz = vx + 0.5 * dt * fx / m, vz + 0.5 * dt * fz / m
        w = w - 0.5 * dt * arm * fx / inertia
        if np.all(~inside & (vz > 0)):
            break
    else:
        raise AssertionError("oracle: the sphere did not leave the plane")
    return vx / vt0, w * CO_R / vn0, vz / vn0


@pytest.mark.parametrize("theta", [40, 50, 60, 70, 85])
def test_oblique_impact_gross_sliding(theta):
    """Gross sliding (tan theta > 3.5 mu (1 + e)): rigid-body limit within 2 %.

    Coulomb impulse mu (1 + e) m v_n opposes the tangential velocity:
    e_t = 1 - mu (1 + e) / tan(theta), spin w = 5 mu (1 + e) v_n / (2 R).
    """
    th = math.radians(theta)
    assert math.tan(th) > 3.5 * CO_MU * (1 + CO_E_N)
    e_t, w, e_n = oblique_impact(theta)
    vn = CO_V * math.cos(th)
    assert e_n == pytest.approx(CO_E_N, rel=5e-3)
    assert e_t == pytest.approx(1 - CO_MU * (1 + CO_E_N) / math.tan(th), rel=2e-2)
    assert w == pytest.approx(5 * CO_MU * (1 + CO_E_N) * vn / (2 * CO_R), rel=2e-2)


def test_oblique_impact_rolling_regime_table():
    """Rolling regime (tan theta <= 3.5 mu (1 + e)): against a numpy oracle.

    A rigid sphere that sticks leaves with v_t' = 5/7 v_t. With a tangential
    spring (k_s = k_n here) the contact point stores tangential elastic energy
    and the tangential oscillation (effective mass 2/7 m) runs sqrt(7/2) times
    faster than the normal one, so at the end of the contact the tangential
    spring may be anywhere in its cycle: e_t oscillates about 5/7 with the
    angle, above it where the spring gives its energy back, below where it
    still holds it or has reversed (Maw, Barber & Fawcett 1976; Thornton et
    al. 2013). The table (printed with ``pytest -s``) is quoted in
    docs/validation.md.

    With mu = 0.092 every one of these impacts slips for part of the contact
    (at its start where tan theta > mu, and at its end, where the normal force
    vanishes before the shear spring has unloaded), so there is no closed form:
    the reference is :func:`oblique_oracle`, an independent numpy integration of
    the same law at 1000 steps per contact (checked converged here: 4000 steps
    agree to 1e-4). Asserted: e_t and w R / v_n within 2e-3 of the oracle (the
    engine takes about 150 steps per contact, and 2e-3 is a third of 1/150, one
    step's share of it; far below the table's spread: e_t runs from 0.61 to 0.90
    and the rigid 5/7 is off by up to 0.19; measured: within 4e-4); no energy is
    created (translational plus rotational kinetic energy after <= before); and
    the spin matches the tangential impulse, w R = 5/2 (v_t - v_t'), to 0.2 %
    (the lever arm is R - delta/2: the contact point sits mid-overlap).
    """
    thetas = (5, 10, 15, 20, 25, 30)
    beta = beta_for(CO_E_N)
    ref_et, ref_spin, ref_en = oblique_oracle(thetas, CO_MU, beta, beta)
    fine_et, fine_spin, _ = oblique_oracle(thetas, CO_MU, beta, beta, steps=4000)
    np.testing.assert_allclose(ref_et, fine_et, atol=1e-4)
    np.testing.assert_allclose(ref_spin, fine_spin, atol=1e-4)
    rows = []
    for k, theta in enumerate(thetas):
        e_t, w, e_n = oblique_impact(theta)
        th = math.radians(theta)
        vt, vn = CO_V * math.sin(th), CO_V * math.cos(th)
        rows.append((theta, e_t, e_t / (5 / 7), w * CO_R / vn, ref_et[k], ref_spin[k]))
        before = vt ** 2 + vn ** 2
        after = (e_t * vt) ** 2 + (e_n * vn) ** 2 + 0.4 * (w * CO_R) ** 2
        assert after <= before
        assert w * CO_R == pytest.approx(2.5 * (vt - e_t * vt), rel=2e-3)
        assert e_n == pytest.approx(ref_en[k], abs=2e-3)
    print("\ntheta_deg  e_t  e_t/(5/7)  w R / v_n  oracle: e_t  w R / v_n")
    for r in rows:
        print("%5d  %.4f  %.4f  %.4f  %.4f  %.4f" % r)
    for theta, e_t, _, spin, o_et, o_spin in rows:
        assert e_t == pytest.approx(o_et, abs=2e-3), theta
        assert spin == pytest.approx(o_spin, abs=2e-3), theta


STICKING_ANGLES = (5, 30, 60, 80)
STICKING_FRICTION = 1000.0


@functools.lru_cache(maxsize=None)
def sticking_oracle():
    """{theta: e_t} of :func:`oblique_oracle` for the sticking test, at 8000 steps per
    contact: a sticking contact ends with its spring loaded, so e_t follows the
    contact's end to within a step (1000 steps leave 2.5e-4, 8000 about 3e-5)."""
    e_t, _, _ = oblique_oracle(STICKING_ANGLES, STICKING_FRICTION, beta_for(CO_E_N), 0.0,
                               steps=8000)
    return dict(zip(STICKING_ANGLES, e_t))


@pytest.mark.parametrize("theta", STICKING_ANGLES)
def test_oblique_impact_sticking_tangential_restitution(theta):
    """Sticking (no slip), k_s = k_n, no shear dashpot: the analytic e_t, within the
    timing error of one step.

    Derivation. While the contact sticks, the shear spring force is F = -K u, u the
    tangential displacement of the contact point, whose velocity v_c = v_x - R w_y
    changes as dv_c/dt = F/m + R^2 F/I = 7 F / (2 m) (I = 2/5 m R^2), so
    u'' = -omega_t^2 u with omega_t = sqrt(7 K / (2 m)) = sqrt(7/2) omega_n
    (omega_n = sqrt(K / m), K the same for both springs). From u(0) = 0,
    v_c(0) = v_t: v_c(t) = v_t cos(omega_t t), and the tangential impulse is
    m (v_c(T) - v_t) 2/7, so e_t = v_t'/v_t = 5/7 + 2/7 cos(omega_t T), the same at
    every angle; w R = 5/2 (v_t - v_t'). The contact lasts T = pi / (omega_n
    sqrt(1 - beta^2)) (normal dashpot over the whole contact, e_n = 0.98), so
    omega_t T = pi sqrt(7/2) / sqrt(1 - beta^2) = 5.8775 and e_t = 0.97681 (the rigid
    sticking sphere: 5/7 = 0.714).

    Sticking needs |F| <= mu K delta: at the start the ratio is tan theta, so mu =
    1000 here (C&O's 0.092 leaves every angle partly slipping: the oracle test
    above). No finite mu sticks to the very end (the normal force goes to 0 while
    the spring still holds K v_t sin(omega_t T) / omega_t); the slip there lowers e_t
    by about (2/7) sin^2(omega_t T) tan(theta) / (2 mu) <= 1.3e-4 (theta = 80); the
    contact point at R - delta/2 slows omega_t by < 1e-4 of itself, moving e_t by
    < 1e-4 (the oracle, run with these settings, gives 0.97664-0.97668: asserted
    within 3e-4 of the analytic value).
    Tolerance: the engine's contact starts and ends within a step dt of the exact
    one, which moves e_t by up to (2/7) |sin(omega_t T)| omega_t dt (4.5e-3 at the
    dt of dt_safety 0.02), plus the 3e-4 above.
    """
    beta = beta_for(CO_E_N)
    e_t, w, e_n = oblique_impact(theta, friction=STICKING_FRICTION, shear_damping_ratio=0.0)
    phase = math.pi * math.sqrt(3.5) / math.sqrt(1 - beta ** 2)
    expected = 5 / 7 + 2 / 7 * math.cos(phase)
    m, _, k = co_contact_constants()
    dt = oblique_simulation(theta, friction=STICKING_FRICTION, shear_damping_ratio=0.0).dt
    tolerance = 2 / 7 * abs(math.sin(phase)) * math.sqrt(3.5 * k / m) * dt + 3e-4
    assert tolerance < 6e-3
    assert e_t == pytest.approx(expected, abs=tolerance)
    # the oracle integrates the same equations (lever arm R - delta/2, end slip included)
    assert sticking_oracle()[theta] == pytest.approx(expected, abs=3e-4)
    vt, vn = CO_V * math.sin(math.radians(theta)), CO_V * math.cos(math.radians(theta))
    assert w * CO_R == pytest.approx(2.5 * (vt - e_t * vt), rel=2e-3)
    assert e_n == pytest.approx(CO_E_N, rel=5e-3)


@pytest.mark.parametrize("theta_deg, rolls", [(10, True), (20, True), (60, False), (75, False)])
def test_incline(theta_deg, rolls):
    """Sphere on an incline (gravity tilted, plane z = 0), within 1 %.

    tan(theta) <= 3.5 mu: rolls without slip, a = 5/7 g sin(theta);
    otherwise it slides, a = g (sin(theta) - mu cos(theta)).
    """
    mu, g = 0.37, 9.81
    th = math.radians(theta_deg)
    assert (math.tan(th) <= 3.5 * mu) == rolls
    gravity = (g * math.sin(th), 0.0, -g * math.cos(th))
    sim = Simulation(domain=([-0.1, -0.1, -0.1], [0.6, 0.1, 0.1]), walls=[walls.Plane(friction=mu)],
                     max_radius=R, gravity=gravity, material=Material(RHO, E),
                     contact=Contact(damping_ratio=0.11, friction=mu), kernel_mode="serial",
                     dt_safety=0.1)
    m = RHO * 4 / 3 * math.pi * R ** 3
    static_overlap = m * g * math.cos(th) / (4 * R * E)   # wall stiffness ~ 1e13 in series
    sim.add_balls([[0, 0, R - static_overlap]], R)
    sim.run(duration=0.02)           # let the contact settle
    ts, xs = [], []
    for _ in range(40):
        sim.run(duration=0.005)
        ts.append(sim.time)
        xs.append(sim.balls()["x"][0, 0])
    a = 2 * np.polyfit(ts, xs, 2)[0]
    expected = 5 / 7 * g * math.sin(th) if rolls else g * (math.sin(th) - mu * math.cos(th))
    assert a == pytest.approx(expected, rel=1e-2)
