"""The time step and the clock: stability for dense packings, work of a moving
wall, time as whole steps."""
import math

import numpy as np
import pytest

from taichi_crusher import feed, walls
from taichi_crusher.contact import hertz_moduli
from taichi_crusher.simulation import Contact, Material, Simulation, SimulationError

NO_GRAVITY = (0.0, 0.0, 0.0)
PHI = (1 + math.sqrt(5)) / 2
#: the 12 vertex directions of an icosahedron (face normals of a dodecahedron)
CAGE = np.array([(0, s1, s2 * PHI) for s1 in (1, -1) for s2 in (1, -1)]
                + [(s1, s2 * PHI, 0) for s1 in (1, -1) for s2 in (1, -1)]
                + [(s2 * PHI, 0, s1) for s1 in (1, -1) for s2 in (1, -1)], float)
CAGE /= np.linalg.norm(CAGE, axis=1)[:, None]
R = 0.005
STEEL = dict(zip(("kn", "ks"), hertz_moduli(210e9, 0.3)))   # walls' moduli under Hertz


def caged_ball(dt=None, dt_safety=0.5, model="linear"):
    """A ball pressed by 12 rigid planes (a dodecahedron), sticking friction, no
    damping, spinning slowly: with ks = kn its rotational mode has omega^2 =
    2.5 sum(1 - (n.a)^2) k / m = 20 k / m, so the old rule dt = 0.5 sqrt(m / k)
    gives omega dt = 2.24, past velocity Verlet's limit of 2."""
    hertz = STEEL if model == "hertz_mindlin" else {}
    planes = [walls.Plane(name=f"p{k}", point=tuple(-(R - 1e-5) * n), normal=tuple(n),
                          friction=1e6, **hertz) for k, n in enumerate(CAGE)]
    sim = Simulation(domain=([-0.02] * 3, [0.02] * 3), walls=planes, max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", dt=dt, dt_safety=dt_safety,
                     contact=Contact(damping_ratio=0.0, friction=1e6, model=model),
                     material=Material(youngs_modulus=1e9))
    sim.add_balls([[0.0, 0.0, 0.0]], R, w=[[0.0, 0.0, 0.1]])
    return sim


@pytest.mark.slow
def test_the_old_rule_is_unstable_for_a_caged_ball_and_the_new_one_is_not():
    sim = caged_ball()
    b = sim.balls()
    old = 0.5 * math.sqrt(b["mass"][0] / b["kn"][0])
    sim.prime()
    assert sim.dt == pytest.approx(0.5 * 2.0 / math.sqrt(20.0 * b["kn"][0] / b["mass"][0]),
                                   rel=1e-3)    # K = series(k, 1e13) = k (1 - 4e-5)
    e0 = sim.energy()["total"]
    sim.run(steps=20_000)
    assert abs(sim.energy()["total"] - e0) <= 1e-3 * e0
    # the old rule, forced in: the spin grows without bound
    old_sim = caged_ball()
    old_sim.prime()
    old_sim.engine.set_clock(dt=old)
    e0 = old_sim.energy()["total"]
    try:
        old_sim.run(steps=2_000)
        grown = old_sim.energy()["total"] / e0
    except SimulationError:
        grown = math.inf
    assert grown > 1e3
    # and a fixed dt at the old rule is refused before any step
    with pytest.raises(ValueError, match="stability limit 2 / omega_max"):
        caged_ball(dt=old).run(steps=1)


def test_a_caged_ball_keeps_its_energy_under_hertz():
    """The caged ball under Hertz-Mindlin (its tangent stiffnesses at the cage's
    overlap, steel planes): the step from the stiffness modes keeps its energy to
    1e-3 over 20,000 steps, as under the linear law."""
    sim = caged_ball(model="hertz_mindlin")
    sim.prime()
    assert sim.dt < sim.rayleigh_dt()
    e0 = sim.energy()["total"]
    sim.run(steps=20_000)
    assert abs(sim.energy()["total"] - e0) <= 1e-3 * e0


@pytest.mark.parametrize("model", ["linear", "hertz_mindlin"])
@pytest.mark.parametrize("dt_safety", [pytest.param(0.2, marks=pytest.mark.slow), 0.5])
def test_dense_polydisperse_packing_keeps_its_energy(dt_safety, model):
    """A settled, compressed polydisperse pack (sizes 1:3, ks = kn, sticking
    friction), then damping off: the total energy must not grow over 10^5 steps
    (the slow set runs 10^6), under either contact law."""
    energy_bounded(dt_safety, 100_000, model)


@pytest.mark.stress
@pytest.mark.parametrize("dt_safety", [0.2, 0.5])
def test_dense_polydisperse_packing_keeps_its_energy_for_a_million_steps(dt_safety):
    energy_bounded(dt_safety, 1_000_000)


def energy_bounded(dt_safety, steps, model="linear"):
    rng = np.random.default_rng(4)
    d = rng.uniform(0.004, 0.012, 80)
    L = 0.04
    x = feed.place_in_box(d, [0, 0, 0], [L, L, 3 * L], rng)
    sim = Simulation(domain=([-0.01] * 3, [L + 0.01, L + 0.01, 3 * L + 0.01]),
                     walls=walls.box([0] * 3, [L, L, 3 * L], friction=0.5,
                                     **(STEEL if model == "hertz_mindlin" else {})),
                     max_radius=0.006, material=Material(youngs_modulus=1e8),
                     dt_safety=dt_safety, kernel_mode="serial",
                     contact=Contact(damping_ratio=0.3, friction=0.5, model=model),
                     capacity=80)
    sim.add_balls(x, d / 2)
    sim.run(duration=0.3)                 # settle with dashpots (the pack under gravity)
    e = sim.engine
    e.model.beta_n[None] = 0.0
    e.model.beta_s[None] = 0.0
    sim.prime()
    e0 = sim.energy()
    contacts = e.contact_count()
    # a packing, not a gas: at least one contact per ball (the settle is chaotic, so the
    # count follows the CPU's floating-point code: 94 on AMD EPYC, 96 or more on Xeon)
    assert contacts >= 80
    top = e0["total"]
    chunk = steps // 20
    for _ in range(20):
        sim.run(steps=chunk)
        top = max(top, sim.energy()["total"])
    scale = e0["strain_pairs"] + e0["strain_walls"] + e0["kinetic"] + e0["rotational"]
    assert top - e0["total"] <= 1e-2 * scale


def test_work_of_a_moving_wall_is_the_energy_it_put_in():
    """A ball between a fixed floor and a lid moving down at v: no gravity, no
    damping, so the lid's integrated work equals the strain + kinetic energy it
    put in; the sum of the interval works equals the total."""
    v = 0.01
    lid = walls.Plane(name="lid", point=(0, 0, R), normal=(0, 0, -1), velocity=(0, 0, -v))
    floor = walls.Plane(name="floor", point=(0, 0, -R), normal=(0, 0, 1))
    sim = Simulation(domain=([-0.02] * 3, [0.02] * 3), walls=[lid, floor], max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", contact=Contact(damping_ratio=0.0),
                     material=Material(youngs_modulus=1e8), dt_safety=0.02)
    sim.add_balls([[0.0, 0.0, 0.0]], R)
    sim.prime()
    parts = []
    for _ in range(5):
        before = sim.wall_work("lid")[0]
        sim.run(duration=2e-4)
        parts.append(sim.wall_work("lid")[0] - before)
    work, impulse = sim.wall_work("lid")
    e = sim.energy()
    assert work > 0
    assert work == pytest.approx(e["strain_walls"] + e["kinetic"] + e["rotational"], rel=1e-3)
    assert sum(parts) == pytest.approx(work, rel=1e-12)
    # quasi-static check: the lid pushes a chain of two equal springs (k/2), so the
    # work is (k/2) (v t)^2 / 2 with k the ball-wall series stiffness
    k = 1.0 / (1.0 / (4 * R * 1e8) + 1.0 / walls.WALL_STIFFNESS)
    assert work == pytest.approx(0.5 * (k / 2) * (v * sim.time) ** 2, rel=2e-2)
    assert np.allclose(impulse, 0.0, atol=1e-12)      # central loads: no torque


def test_clock_is_whole_steps_of_dt():
    """After 10^7 steps the time is 10^7 x dt exactly (no running sum)."""
    sim = Simulation(domain=([-0.02] * 3, [0.02] * 3), max_radius=R, gravity=NO_GRAVITY,
                     kernel_mode="serial", dt=1.234567e-7, chunk_steps=2_000_000)
    sim.add_balls([[0.0, 0.0, 0.0]], R)
    sim.run(steps=10_000_000)
    assert sim.steps == 10_000_000
    assert sim.time == 10_000_000 * 1.234567e-7
