"""The energy ledger (taichi_crusher/ledger.py, Simulation(ledger=True), output.energy_ledger):
each term against what the physics says it must be, and the ledger closing.

References: the damped linear oscillator (an impact loses 1/2 m_c v^2 (1 - e^2)); a block
sliding down an incline (friction does mu m g cos(theta) per metre); the Chung & Ooi (2011)
oblique impact of test_contact.py (what the impact takes from the sphere's kinetic and
rotational energy is what the dashpots and friction took).
"""
import math

import numpy as np
import pytest

from taichi_crusher import breakage, ledger, walls
from taichi_crusher import config as cfg
from taichi_crusher import scene
from taichi_crusher.engine import Q_CRITERION
from taichi_crusher.simulation import Contact, Material, Simulation

R = 0.01
RHO = 2650.0
E = 70e9
NO_GRAVITY = (0.0, 0.0, 0.0)
LAWS = ["linear", "hertz_mindlin"]


def friction_work(ks, cap, fs_old, vt, dt):
    """contact.friction_work in a kernel (normal +z)."""
    import taichi as ti
    from taichi_crusher import contact, runtime
    if not runtime.active():
        runtime.init()

    @ti.kernel
    def work(ks: float, cap: float, fs: ti.types.vector(3, float),
             vt: ti.types.vector(3, float), dt: float) -> float:
        return contact.friction_work(ti.Vector([0.0, 0.0, 1.0]), vt, ks, cap, fs, dt)
    return work(ks, cap, fs_old, vt, dt)


def test_friction_work_is_cap_times_slip_and_nothing_at_a_zero_overlap():
    """A sliding step's work: cap x (|trial| - cap) / ks; a Hertz pair whose overlap
    rounds to 0 (ks = 0, cap = 0, a shear force left from the step before) does none
    (the ledger once read 0 / 0 there and turned NaN for the rest of a run)."""
    ks, cap, dt = 2e6, 3.0, 1e-6
    fs, vt = [4.0, 0.0, 0.0], [1.0, 0.0, 0.0]
    trial = 4.0 + ks * dt * 1.0
    assert friction_work(ks, cap, fs, vt, dt) == pytest.approx(cap * (trial - cap) / ks,
                                                               rel=1e-12)
    assert friction_work(0.0, 0.0, [2e-18, 0.0, 0.0], vt, dt) == 0.0


def kinetic(sim):
    e = sim.energy()
    return e["kinetic"] + e["rotational"]


@pytest.mark.parametrize("model", LAWS)
def test_the_dashpots_take_what_a_head_on_impact_loses(model):
    """Two balls closing at 2 m/s, frictionless, damping ratio 0.11: the dashpots' loss is
    the kinetic energy the impact took (1/2 m_c v^2 (1 - e^2)) within 0.3 % at dt 0.01 of
    the critical step (the loss is integrated with the step's half-kicked velocities:
    first order in dt, 0.6 % at 0.05), and the ledger closes to 1e-3 of what came in."""
    sim = Simulation(domain=([-0.1] * 3, [0.1] * 3), max_radius=R, gravity=NO_GRAVITY,
                     material=Material(RHO, E), dt_safety=0.01, kernel_mode="serial",
                     contact=Contact(damping_ratio=0.11, friction=0.0, model=model), ledger=True)
    sim.add_balls([[-R - 5e-8, 0, 0], [R + 5e-8, 0, 0]], R, v=[[1.0, 0, 0], [-1.0, 0, 0]])
    e0 = kinetic(sim)
    sim.run(duration=2e-4)
    b = sim.balls()
    assert b["v"][0, 0] < 0 < b["v"][1, 0] and b["x"][1, 0] - b["x"][0, 0] > 2 * R   # parted
    t = sim.ledger()
    assert t["brought_in"] == pytest.approx(e0, rel=1e-12)
    assert t["lost_dashpot"] == pytest.approx(e0 - kinetic(sim), rel=3e-3)
    assert t["lost_friction"] == t["lost_local"] == t["lost_breakage"] == 0.0
    assert abs(t["residual"]) < 1e-3 * e0


@pytest.mark.parametrize("model", LAWS)
def test_a_ball_sliding_down_an_incline_loses_mu_m_g_cos_theta_per_metre(model):
    """75 degrees, mu 0.37 (it slides, spinning up at a constant rate): over 0.1 s friction's
    loss is mu m g cos(theta) x the distance the contact point slipped (the centre's
    distance less R x the angle turned) within 1 %, and the gravity energy released is the
    kinetic energy gained plus that loss (the ledger's residual below 1e-3 of it)."""
    mu, g, th = 0.37, 9.81, math.radians(75)
    sim = Simulation(domain=([-0.1, -0.1, -0.1], [0.6, 0.1, 0.1]),
                     walls=[walls.Plane(friction=mu)], max_radius=R,
                     gravity=(g * math.sin(th), 0.0, -g * math.cos(th)),
                     material=Material(RHO, E), dt_safety=0.1, kernel_mode="serial",
                     contact=Contact(damping_ratio=0.11, friction=mu, model=model), ledger=True)
    m = RHO * 4 / 3 * math.pi * R ** 3
    sim.add_balls([[0, 0, R - m * g * math.cos(th) / (4 * R * E)]], R)   # at rest on it
    sim.run(duration=0.02)                       # the contact settles, the ball slides
    b0, before = sim.balls(), sim.ledger()
    sim.run(duration=0.1)
    b1, after = sim.balls(), sim.ledger()
    x0, x1 = b0["x"][0, 0], b1["x"][0, 0]
    turned = 0.5 * (b0["w"][0, 1] + b1["w"][0, 1]) * 0.1        # the spin grows linearly
    friction = after["lost_friction"] - before["lost_friction"]
    assert x1 - x0 > 0.01 and x1 - x0 - R * turned > 0.5 * (x1 - x0)     # it slides
    assert friction == pytest.approx(mu * m * g * math.cos(th) * (x1 - x0 - R * turned),
                                     rel=1e-2)
    released = m * g * math.sin(th) * (x1 - x0)
    assert abs(after["residual"] - before["residual"]) < 1e-3 * released


@pytest.mark.parametrize("model", LAWS)
def test_an_oblique_impact_loses_to_dashpots_and_friction_what_the_sphere_loses(model):
    """Chung & Ooi's test 4 sphere (aluminium oxide, 3.9 m/s) at 30 and 60 degrees from
    the normal, damped (e = 0.98 as theirs is not: their test is elastic) and with
    friction 0.092 (gross sliding at 60): the kinetic and rotational energy it loses is
    the dashpots' plus friction's loss within 1 %; both are positive."""
    from test_contact import CO_E, CO_R, CO_RHO, CO_V
    for theta in (30, 60):
        sim = Simulation(domain=([-0.05, -0.05, -0.01], [0.05, 0.05, 0.05]),
                         walls=[walls.Plane(friction=0.092)], max_radius=CO_R,
                         gravity=NO_GRAVITY, material=Material(CO_RHO, CO_E), dt_safety=0.02,
                         kernel_mode="serial", ledger=True,
                         contact=Contact(damping_ratio=0.0064, friction=0.092, model=model))
        th = math.radians(theta)
        sim.add_balls([[0, 0, CO_R + 1e-6]], CO_R,
                      v=[[CO_V * math.sin(th), 0, -CO_V * math.cos(th)]])
        e0 = kinetic(sim)
        sim.run(duration=2e-4)
        assert sim.balls()["x"][0, 2] > CO_R
        t = sim.ledger()
        assert t["lost_dashpot"] > 0 and t["lost_friction"] > 0
        assert t["lost_dashpot"] + t["lost_friction"] == pytest.approx(e0 - kinetic(sim),
                                                                       rel=1e-2)


def test_a_breakage_between_platens_is_counted_once_and_the_ledger_closes():
    """A ball crushed between two closing platens (relaxation memory, no damping): the
    split takes the strain energy the ball held (lost_breakage at least its normal
    strain energy, the event's parent_strain_j, and within 10 % of it: the rest is the
    shear springs' and the kinetic energy); the platens' work, nearly all of which the
    ball held when it failed, is what the fragments hold, what the breakage took and
    what friction took, to 1 % of the work."""
    speed = 0.01
    platens = [walls.Plane(name="bottom", point=(0, 0, -R), normal=(0, 0, 1),
                           velocity=(0, 0, speed)),
               walls.Plane(name="top", point=(0, 0, R), normal=(0, 0, -1),
                           velocity=(0, 0, -speed))]
    sim = Simulation(domain=([-0.05] * 3, [0.05] * 3), walls=platens, max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", breakage=Q_CRITERION, memory=True,
                     material=Material(youngs_modulus=1e8), dt_safety=0.1, ledger=True,
                     contact=Contact(damping_ratio=0.0, friction=0.5))
    b = breakage.Breaker(kind="triple", rng=np.random.default_rng(2), relaxation="memory",
                         sigma0_ref=1e12)
    sim.add_balls([[0, 0, 0]], R, strength=[1e6])
    while not b.events and sim.time < 0.05:
        sim.run(steps=200, on_breakage=b)
    assert len(b.events) == 1
    sim.run(duration=5e-3, on_breakage=b)
    t = sim.ledger()
    strain = b.events[0]["parent_strain_j"]
    assert t["lost_breakage"] >= strain
    assert t["lost_breakage"] == pytest.approx(strain, rel=0.1)
    assert t["wall_work"] >= t["lost_breakage"]        # the platens' work: all of it went in
    assert abs(t["residual"]) < 1e-2 * t["wall_work"]


def test_the_crushers_ledger_closes_and_a_run_without_one_has_no_columns(tmp_path):
    """The paper's feed (200 balls, E = 1 GPa) through the gyrating chamber with dashpots,
    friction and exits, no breakage, 0.6 s: the mantle's work and the feed's energy are
    what the balls hold, what the dashpots and friction took and what left through the
    exit, to 2 % of the work (the rectangle rules over the step); the engine without a
    ledger gives none (Simulation.ledger() None, no summary column)."""
    conf = cfg.build(cfg.CrusherConfig, {
        "scene": "crusher", "feed": {"n": 200, "seed": 1},
        "material": {"youngs_modulus_gpa": 1.0}, "breakage": {"enabled": False},
        "numerics": {"dt_safety": 0.25, "kernel_mode": "serial"},
        "output": {"energy_ledger": True}})
    sim, _, _, _ = scene.build(conf)
    sim.delete_wall("wall2")
    sim.start_gyration("mantle", t_start=0.0)
    sim.run(duration=0.6)
    t = sim.ledger()
    assert t["wall_work"] > 1.0 and t["carried_out"] != 0.0
    assert t["lost_dashpot"] > 0.1 and t["lost_friction"] > 0.1
    assert abs(t["residual"]) < 2e-2 * t["wall_work"]
    cols = ledger.columns(sim)
    assert cols["energy_residual_j"] == t["residual"] and len(cols) == len(t)
    plain, _, _, _ = scene.build(cfg.build(cfg.CrusherConfig, {
        "scene": "crusher", "feed": {"n": 20, "seed": 1}, "breakage": {"enabled": False}}))
    assert plain.ledger() is None and ledger.columns(plain) == {}


def test_a_grown_engine_keeps_the_ledger_and_a_new_ball_brings_its_energy_in():
    """Adding a ball past the capacity moves the scene to a larger engine: the ledger's
    totals go with it, and the new ball's kinetic and gravity energy is brought in."""
    sim = Simulation(domain=([-0.1] * 3, [0.1] * 3), max_radius=R, gravity=(0, 0, -9.81),
                     material=Material(RHO, E), dt_safety=0.05, kernel_mode="serial",
                     capacity=2, ledger=True,
                     contact=Contact(damping_ratio=0.11, friction=0.0))
    sim.add_balls([[-R - 5e-8, 0, 0], [R + 5e-8, 0, 0]], R, v=[[1.0, 0, 0], [-1.0, 0, 0]])
    sim.run(duration=1e-4)
    before = sim.ledger()
    assert before["lost_dashpot"] > 0
    sim.add_balls([[0, 0, 0.05]], R, v=[[0, 0, 2.0]])
    assert sim.engine.shape.capacity > 2
    after = sim.ledger()
    m = RHO * 4 / 3 * math.pi * R ** 3
    assert after["lost_dashpot"] == before["lost_dashpot"]
    assert after["brought_in"] - before["brought_in"] == pytest.approx(
        0.5 * m * 4.0 + m * 9.81 * 0.05, rel=1e-12)
