"""Hertz-Mindlin contacts (contact.model: hertz_mindlin) against the published
benchmarks of Chung & Ooi (2011), "Benchmark tests for verifying discrete element
modelling codes at particle impact level", Granular Matter 13:643-656, tests 1-6,
with the input values of their tables (as the open implementations of the
benchmark code them: LIGGGHTS-PFM's tests/contact_models/chung, Kratos'
DEM3D_chung_ooi_tests, yade's Test1-4, the PySPH fork dineshadepu/pysph's
examples/dem/discontinuous_dem/test_chung_paper). Tests 1-2 are elastic normal
impacts, with Hertz's solution (Johnson, Contact Mechanics, 1985, 11.2):
    delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),
    F_max = 4/3 E* sqrt(R*) delta_max^(3/2),   t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5);
the paper's own maximum forces, as Kratos digitised them, are 7,108 N (test 1,
limestone) and 7,233 N (test 2, magnesium alloy). Test 3 is the restitution of a
damped normal impact, tests 4-6 oblique impacts, asserted where the rigid-body
limit of gross sliding is exact (Maw, Barber & Fawcett 1976; Thornton et al. 2013)
and, below it, where rigid-body mechanics still binds any tangential law (test 4 at
small angles). 1 % on every analytic quantity.
"""
import math

import numpy as np
import pytest

from taichi_crusher import walls
from taichi_crusher.contact import hertz_moduli
from taichi_crusher.simulation import Contact, Material, Simulation

NO_GRAVITY = (0.0, 0.0, 0.0)
RIGID = 1e6          # a "rigid" plane: moduli this many times the ball's


def hertz_impact(estar, rstar, mc, v):
    """(largest overlap m, largest force N, duration s) of an elastic Hertz impact."""
    dmax = (15 * mc * v ** 2 / (16 * estar * math.sqrt(rstar))) ** 0.4
    return dmax, 4 / 3 * estar * math.sqrt(rstar) * dmax ** 1.5, \
        2.868 * (mc ** 2 / (rstar * estar ** 2 * v)) ** 0.2


def beta_for(e):
    return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)


def crossing(t, d, rising):
    """Time at which d changes sign (upwards if rising), linearly interpolated."""
    k = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0) if rising else (d[:-1] > 0) & (d[1:] <= 0))[0]
    return t[k] - d[k] * (t[k + 1] - t[k]) / (d[k + 1] - d[k])


def record(sim, overlap, force, max_steps=100_000):
    """Step one at a time from just before contact until it ends: times, overlaps, forces."""
    ts, ds, fs = [sim.time], [overlap(sim)], [0.0]
    for _ in range(max_steps):
        sim.run(steps=1)
        ts.append(sim.time)
        ds.append(overlap(sim))
        fs.append(force(sim))
        if ds[-1] < 0 < ds[-2]:
            break
    return np.array(ts), np.array(ds), np.array(fs)


# --------------------------------------------------------------- test 1
@pytest.mark.parametrize("E, nu, rho", [(4.8e10, 0.20, 2800.0),    # glass
                                        (2.0e10, 0.25, 2500.0)])   # limestone
def test_chung_ooi_1_two_spheres_head_on(E, nu, rho):
    """Two identical spheres (R = 10 mm) at +-10 m/s, no damping: duration, largest
    overlap and force within 1 % of Hertz; they leave at their incoming speed."""
    R, v = 0.01, 10.0
    sim = Simulation(domain=([-0.1] * 3, [0.1] * 3), max_radius=R, gravity=NO_GRAVITY,
                     material=Material(rho, E, poisson_ratio=nu),
                     contact=Contact(damping_ratio=0.0, friction=0.35, model="hertz_mindlin",
                                     reference_speed=2 * v),
                     dt_safety=0.05, kernel_mode="serial")
    gap = 1e-7
    sim.add_balls([[-R - gap / 2, 0, 0], [R + gap / 2, 0, 0]], R, v=[[v, 0, 0], [-v, 0, 0]])
    sim.prime()
    t, d, f = record(sim, lambda s: 2 * R - np.diff(s.engine.state.p.x.to_numpy()[:2, 0])[0],
                     lambda s: abs(float(s.engine.state.p.f[0][0])))
    m = rho * 4 / 3 * math.pi * R ** 3
    en = hertz_moduli(E, nu)[0]
    dmax, fmax, tc = hertz_impact(en / 2, R / 2, m / 2, 2 * v)      # E* = E / (2 (1 - nu^2))
    assert d.max() == pytest.approx(dmax, rel=1e-2)
    assert f.max() == pytest.approx(fmax, rel=1e-2)
    assert crossing(t, d, False) - crossing(t, d, True) == pytest.approx(tc, rel=1e-2)
    if E == 2.0e10:
        assert f.max() == pytest.approx(7108.0, rel=1e-2)           # the paper's figure
    b = sim.balls()
    assert b["v"][1, 0] - b["v"][0, 0] == pytest.approx(2 * v, rel=1e-3)


# --------------------------------------------------------------- tests 2, 3, 4, 6: a plane
def on_plane(R, rho, E, nu, v, w=(0.0, 0.0, 0.0), e=1.0, mu=0.0, plane=None, dt_safety=0.05):
    """A sphere (radius R) launched at velocity v (3,) and spin w onto the plane z = 0
    (rigid unless plane = (E, nu) of the plate), from 1e-7 m above it."""
    pn, ps = (RIGID * m for m in hertz_moduli(E, nu)) if plane is None else hertz_moduli(*plane)
    sim = Simulation(domain=([-10 * R] * 2 + [-R], [10 * R] * 3),
                     walls=[walls.Plane(kn=pn, ks=ps, friction=mu)], max_radius=R,
                     gravity=NO_GRAVITY, material=Material(rho, E, poisson_ratio=nu),
                     contact=Contact(damping_ratio=beta_for(e) if e < 1 else 0.0, friction=mu,
                                     model="hertz_mindlin",
                                     reference_speed=float(np.linalg.norm(v))),
                     dt_safety=dt_safety, kernel_mode="serial")
    sim.add_balls([[0, 0, R + 1e-7]], R, v=[v], w=[w])
    sim.prime()
    return sim


@pytest.mark.parametrize("E, nu, rho, plate", [(7.0e10, 0.30, 2699.0, None),    # Al alloy
                                               (4.0e10, 0.35, 1800.0, None),    # Mg alloy
                                               (7.0e10, 0.30, 2699.0, (2.08e11, 0.30))])
def test_chung_ooi_2_sphere_on_a_plane(E, nu, rho, plate):
    """A sphere (R = 0.1 m) hits a rigid plane at 0.2 m/s (and, beyond the paper, a
    steel plate: E* from both materials): duration, overlap and force within 1 %."""
    R, v = 0.1, 0.2
    sim = on_plane(R, rho, E, nu, (0.0, 0.0, -v), plane=plate)
    t, d, f = record(sim, lambda s: R - s.engine.state.p.x[0][2],
                     lambda s: float(s.engine.state.p.f[0][2]))
    m = rho * 4 / 3 * math.pi * R ** 3
    ball = hertz_moduli(E, nu)[0]
    estar = ball if plate is None else 1 / (1 / ball + 1 / hertz_moduli(*plate)[0])
    dmax, fmax, tc = hertz_impact(estar, R, m, v)
    assert d.max() == pytest.approx(dmax, rel=1e-2)
    assert f.max() == pytest.approx(fmax, rel=1e-2)
    assert crossing(t, d, False) - crossing(t, d, True) == pytest.approx(tc, rel=1e-2)
    if E == 4.0e10:
        assert f.max() == pytest.approx(7233.0, rel=1e-2)           # the paper's figure
    assert sim.balls()["v"][0, 2] == pytest.approx(v, rel=1e-3)


def damped_hertz_restitution(beta, n=200_000):
    """Restitution of x'' = -(x^1.5 + 2 sqrt(5/6) beta sqrt(1.5) x^0.25 x') in units where
    4/3 E* sqrt(R*) / m* = 1 and v_in = 1 (the LIGGGHTS / EDEM damped Hertz law: its
    restitution depends on beta only), by classical Runge-Kutta on a fine step."""
    c = 2 * math.sqrt(5 / 6) * beta * math.sqrt(1.5)
    def acc(x, u):
        return -(x ** 1.5 + c * x ** 0.25 * u) if x > 0 else 0.0
    h = 3.5 / n * 2
    x, u = 0.0, 1.0
    for _ in range(4 * n):
        k1x, k1u = u, acc(x, u)
        k2x, k2u = u + h / 2 * k1u, acc(x + h / 2 * k1x, u + h / 2 * k1u)
        k3x, k3u = u + h / 2 * k2u, acc(x + h / 2 * k2x, u + h / 2 * k2u)
        k4x, k4u = u + h * k3u, acc(x + h * k3x, u + h * k3u)
        x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u)
        if x < 0:
            return -u
    raise AssertionError("no rebound")


@pytest.mark.parametrize("e_in", [0.2, 0.5, 0.8, 1.0])
def test_chung_ooi_3_restitution(e_in):
    """Alumina (R = 2.5 mm) on a rigid plane at 3.9 m/s with damping from e_in: the
    rebound speed within 0.5 % of the damped Hertz law's own solution (an independent
    fine integration; at dt_safety 0.005: velocity Verlet feeds the dashpot a half-step
    velocity, 1 % low at e = 0.2 and dt_safety 0.05), and that within 0.1 % of e_in itself: with the LIGGGHTS / EDEM
    form, beta = -ln e / sqrt(ln^2 e + pi^2) (the linear spring's) and the factor
    2 sqrt(5/6), the damped Hertz impact gives back e (here to 1e-6)."""
    v = 3.9
    sim = on_plane(0.0025, 4000.0, 3.8e11, 0.23, (0.0, 0.0, -v), e=e_in, dt_safety=0.005)
    sim.run(duration=3e-5)
    e_out = sim.balls()["v"][0, 2] / v
    exact = 1.0 if e_in == 1.0 else damped_hertz_restitution(beta_for(e_in))
    assert e_out == pytest.approx(exact, rel=5e-3)
    assert exact == pytest.approx(e_in, rel=1e-3)


@pytest.mark.parametrize("theta", [40, 60, 80])
def test_chung_ooi_4_oblique_impact_gross_sliding(theta):
    """Alumina (R = 2.5 mm) on an aluminium-alloy plate (E* of both), 3.9 m/s at theta
    from the normal, mu 0.092, e 0.98: past tan theta = 3.5 mu (1 + e) it slides
    throughout, so e_t = 1 - mu (1 + e) / tan theta and the spin 2.5 mu (1 + e) v_n / R
    (rigid-body limit, the paper's figure 7), within 1 %."""
    mu, e, v = 0.092, 0.98, 3.9
    th = math.radians(theta)
    assert math.tan(th) > 3.5 * mu * (1 + e)
    vt, vn = v * math.sin(th), v * math.cos(th)
    R = 0.0025
    sim = on_plane(R, 4000.0, 3.8e11, 0.23, (vt, 0.0, -vn), e=e, mu=mu, plane=(7.0e10, 0.33))
    sim.run(duration=3e-5)
    b = sim.balls()
    assert b["v"][0, 2] / vn == pytest.approx(e, rel=1e-2)
    assert b["v"][0, 0] / vt == pytest.approx(1 - mu * (1 + e) / math.tan(th), rel=1e-2)
    assert b["w"][0, 1] == pytest.approx(2.5 * mu * (1 + e) * vn / R, rel=1e-2)


@pytest.mark.parametrize("theta", [5, 10, 20])
def test_chung_ooi_4_oblique_impact_sticking(theta):
    """Test 4's impact (alumina on a rigid plane, as the paper has it) below gross
    sliding, tan theta < 3.5 mu (1 + e), where the contact sticks and microslips and
    e_t has no closed form (the paper's figure for alumina, as Kratos digitised it in
    test4_data/paper_data/benchmark4_graph1.dat: 0.948, 0.687, 0.616 at 5, 10, 20 deg;
    here 0.904, 0.715, 0.610, not asserted). What binds any tangential law is asserted:
    the normal restitution e within 1 %; the angular momentum about the contact point,
    where the contact force acts, R w = 2.5 (v_t - v_t') within 1 % (the lever arm
    R - delta/2 takes 0.2 % off); Coulomb, a tangential impulse of at most
    mu (1 + e) m v_n; and no energy made: with that spin the rebound keeps at most the
    incoming tangential energy, so 3/7 <= e_t <= 1 (3/7: the contact point's velocity
    reversed, 5/7: rolling, 1: untouched)."""
    mu, e, v, R = 0.092, 0.98, 3.9, 0.0025
    th = math.radians(theta)
    assert math.tan(th) < 3.5 * mu * (1 + e)
    vt, vn = v * math.sin(th), v * math.cos(th)
    sim = on_plane(R, 4000.0, 3.8e11, 0.23, (vt, 0.0, -vn), e=e, mu=mu)
    sim.run(duration=3e-5)
    b = sim.balls()
    vt1, w1 = b["v"][0, 0], b["w"][0, 1]
    assert b["v"][0, 2] / vn == pytest.approx(e, rel=1e-2)
    assert R * w1 == pytest.approx(2.5 * (vt - vt1), rel=1e-2)
    assert vt - vt1 <= mu * (1 + e) * vn * (1 + 1e-2)
    assert 3 / 7 <= vt1 / vt <= 1.0


# the paper's figure of test 5 (R w' / (mu v_n) against v_t / (mu v_n)) at
# v_t / (mu v_n) = 10, as Kratos digitised it
# (DEM3D_chung_ooi_tests/paper_data_5_to_8/benchmark5_graph2.dat)
PAPER_5_SPIN = {"steel": 5.004, "polyethylene": 4.963}


@pytest.mark.parametrize("vt", [12.0, 15.0, 21.0])
@pytest.mark.parametrize("name, E, nu, rho", [("steel", 2.08e11, 0.30, 7850.0),
                                              ("polyethylene", 1.0e9, 0.40, 1400.0)],
                         ids=["steel", "polyethylene"])
def test_chung_ooi_5_oblique_impact_tangential_velocity(name, E, nu, rho, vt):
    """Test 5: a sphere (R = 10 um) of steel (E 208 GPa, nu 0.30, 7850 kg/m^3) or
    polyethylene (1 GPa, 0.40, 1400 kg/m^3) hits a rigid plane at v_n = 5 m/s with v_t
    out of 0.1-21 m/s, no spin, mu 0.3, e 1 (the values of LIGGGHTS-PFM's
    tests/contact_models/chung/test05, which runs 0.1-21 m/s, and of PySPH's dem example
    "test five"; Kratos' digitised figure plateaus at 5 = 2.5 (1 + e)). Past
    v_t / v_n = 3.5 mu (1 + e) it slides throughout: v_t' = v_t - mu (1 + e) v_n (its
    change within 1 %) and the normal restitution 1 within 1 %; the spin is the
    rigid-body 2.5 mu (1 + e) v_n / R less the lever arm's share (the torque acts at
    R - delta/2, mid-overlap, and over an undamped Hertz impact
    int delta F dt = B(7/5, 1/2) m v_n delta_max, which takes B(7/5, 1/2) delta_max / (4 R)
    off it: 0.27 % for steel, 1.09 % for polyethylene, whose delta_max is 2.7 % of R),
    within 1 %; and R w / (mu v_n) within 1 % of the paper's figure at v_t = 15 m/s."""
    mu, e, vn, R = 0.3, 1.0, 5.0, 1e-5
    assert vt / vn > 3.5 * mu * (1 + e)
    sim = on_plane(R, rho, E, nu, (vt, 0.0, -vn), e=e, mu=mu)
    m = rho * 4 / 3 * math.pi * R ** 3
    dmax, _fmax, tc = hertz_impact(hertz_moduli(E, nu)[0], R, m, vn)
    sim.run(duration=3 * tc)
    b = sim.balls()
    assert b["v"][0, 2] / vn == pytest.approx(e, rel=1e-2)
    assert vt - b["v"][0, 0] == pytest.approx(mu * (1 + e) * vn, rel=1e-2)   # v_t' exact
    beta = math.gamma(1.4) * math.gamma(0.5) / math.gamma(1.9)
    lever = 1 - beta * dmax / (4 * R)
    assert b["w"][0, 1] == pytest.approx(2.5 * mu * (1 + e) * vn / R * lever, rel=1e-2)
    if vt == 15.0:
        assert R * b["w"][0, 1] / (mu * vn) == pytest.approx(PAPER_5_SPIN[name], rel=1e-2)


@pytest.mark.parametrize("w0", [6.0, 12.0, 21.0])
def test_chung_ooi_6_spinning_sphere(w0):
    """An aluminium-alloy sphere (R = 0.1 m) spinning at w0 about y meets a rigid
    plane at v_n = 0.2 m/s (mu 0.4, e 0.5): for R w0 / v_n > 3.5 mu (1 + e) it slides
    throughout, so it leaves with |v_t| = mu (1 + e) v_n and w = w0 - 2.5 mu (1 + e) v_n / R,
    within 1 %."""
    mu, e, vn, R = 0.4, 0.5, 0.2, 0.1
    assert R * w0 / vn > 3.5 * mu * (1 + e)
    sim = on_plane(R, 2700.0, 7.0e10, 0.33, (0.0, 0.0, -vn), w=(0.0, w0, 0.0), e=e, mu=mu)
    sim.run(duration=2e-3)
    b = sim.balls()
    assert b["v"][0, 2] / vn == pytest.approx(e, rel=1e-2)
    assert abs(b["v"][0, 0]) == pytest.approx(mu * (1 + e) * vn, rel=1e-2)
    assert b["w"][0, 1] == pytest.approx(w0 - 2.5 * mu * (1 + e) * vn / R, rel=1e-2)
