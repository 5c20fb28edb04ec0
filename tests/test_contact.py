"""Analytic checks of the linear contact law (physics.md §1).

References: the damped linear oscillator (any vibrations text); Chung & Ooi,
"Benchmark tests for verifying discrete element modelling codes at particle
level", Granular Matter 13 (2011) 643-656, test 4 (oblique impact with a plane).
"""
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
        x = sim.engine.p.x.to_numpy()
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


def oblique_impact(theta_deg, dt_safety=0.02):
    """Sphere hits the plane z = 0 at speed CO_V, theta from the normal.

    Returns (tangential restitution v_t'/v_t, spin w_y after, normal restitution).
    """
    beta = beta_for(CO_E_N)
    sim = Simulation(domain=([-0.05, -0.05, -0.01], [0.05, 0.05, 0.05]),
                     walls=[walls.Plane(friction=CO_MU)],
                     max_radius=CO_R, gravity=NO_GRAVITY, material=Material(CO_RHO, CO_E),
                     contact=Contact(damping_ratio=beta, friction=CO_MU), dt_safety=dt_safety,
                     kernel_mode="serial")
    th = math.radians(theta_deg)
    vt, vn = CO_V * math.sin(th), CO_V * math.cos(th)
    sim.add_balls([[0, 0, CO_R + 1e-6]], CO_R, v=[[vt, 0, -vn]])
    sim.prime()
    t_contact = math.pi * math.sqrt(sim.balls()["mass"][0] / (4 * CO_R * CO_E))
    sim.run(duration=1e-6 / vn + 3 * t_contact)
    b = sim.balls()
    assert b["x"][0, 2] > CO_R, "ball must have left the plane"
    return b["v"][0, 0] / vt, b["w"][0, 1], b["v"][0, 2] / vn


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
    """Rolling regime (tan theta <= 3.5 mu (1 + e)): compare with the rigid 5/7.

    A rigid sphere that sticks leaves with v_t' = 5/7 v_t. With a tangential
    spring (k_s = k_n here) the contact point stores tangential elastic energy
    and the tangential oscillation (effective mass 2/7 m) runs sqrt(7/2) times
    faster than the normal one, so at the end of the contact the tangential
    spring may be anywhere in its cycle: e_t oscillates about 5/7 with the
    angle, above it where the spring gives its energy back, below where it
    still holds it or has reversed (Maw, Barber & Fawcett 1976; Thornton et
    al. 2013). The table (printed with ``pytest -s``) is quoted in
    docs/validation.md. Asserted: no energy is created (translational plus
    rotational kinetic energy after <= before) and the spin matches the
    tangential impulse, w R = 5/2 (v_t - v_t'), to 0.2 % (the lever arm is
    R - delta/2: the contact point sits mid-overlap).
    """
    rows = []
    for theta in (5, 10, 15, 20, 25, 30):
        e_t, w, e_n = oblique_impact(theta)
        th = math.radians(theta)
        vt, vn = CO_V * math.sin(th), CO_V * math.cos(th)
        rows.append((theta, e_t, e_t / (5 / 7), w * CO_R / vn))
        before = vt ** 2 + vn ** 2
        after = (e_t * vt) ** 2 + (e_n * vn) ** 2 + 0.4 * (w * CO_R) ** 2
        assert after <= before
        assert w * CO_R == pytest.approx(2.5 * (vt - e_t * vt), rel=2e-3)
    print("\ntheta_deg  e_t  e_t/(5/7)  w R / v_n")
    for r in rows:
        print("%5d  %.4f  %.4f  %.4f" % r)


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
