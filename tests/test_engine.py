"""Engine invariants: neighbour search, energy conservation, statics, growth, dt."""
import math

import numpy as np
import pytest

from taichi_crusher import feed, walls
from taichi_crusher.simulation import Contact, Material, Simulation, SimulationError

NO_GRAVITY = (0.0, 0.0, 0.0)


def brute_pairs(x, r, extra):
    """All pairs i < j with |x_i - x_j| < r_i + r_j + extra (O(n^2) reference)."""
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
    cut = r[:, None] + r[None, :] + extra
    i, j = np.nonzero(np.triu(d < cut, k=1))
    return set(zip(i.tolist(), j.tolist()))


def polydisperse_bed(rng, n_big=150, n_small=600, size=0.2):
    """Balls of 14-28 mm with 2 mm fragments among them, at random (overlaps allowed)."""
    r = np.concatenate([rng.uniform(0.007, 0.014, n_big), np.full(n_small, 0.001)])
    x = rng.uniform(0.0, size, (len(r), 3))
    return x, r


def test_broadphase_matches_brute_force_on_polydisperse_packing():
    """Verlet list = brute-force set of pairs within r_i + r_j + skin, exactly."""
    rng = np.random.default_rng(7)
    x, r = polydisperse_bed(rng)
    sim = Simulation(domain=([-0.01] * 3, [0.21] * 3), max_radius=0.014, gravity=NO_GRAVITY,
                     capacity=len(r), kernel_mode="serial")
    sim.add_balls(x, r)
    sim.prime()
    listed = set(map(tuple, sim.engine.pairs().tolist()))
    assert listed == brute_pairs(x, r, sim.engine.shape.skin)
    assert len(listed) > 150


def test_each_ball_tests_the_static_walls_within_its_radius_and_skin():
    """The force pass skips a static wall farther than a ball's radius plus the skin at
    the last rebuild (no ball moves half the skin before the next): the bits match the
    distances, a moving wall is always tested, and a loaded checkpoint state sets them
    again from where the balls are."""
    L, r = 0.1, 0.005
    sim = Simulation(domain=([-0.01] * 3, [L + 0.01] * 3), walls=walls.box([0] * 3, [L] * 3),
                     max_radius=r, gravity=NO_GRAVITY, capacity=8, kernel_mode="serial")
    skin = sim.engine.shape.skin
    gaps = [0.5 * skin, 0.99 * skin, 1.01 * skin, 3 * skin]       # beyond the radius
    x = [[r + g, 0.5 * L, 0.5 * L] for g in gaps] + [[0.5 * L] * 3]
    sim.add_balls(np.array(x), r)
    sim.prime()
    xlo = sim.wall_index("xlo")
    near = sim.engine.scratch.wall_near.to_numpy()[:len(x)]
    assert [(m >> xlo) & 1 for m in near] == [1, 1, 0, 0, 0]
    assert all(m & ~(1 << xlo) == 0 for m in near)   # every other wall is 4 cm away
    saved = near.copy()
    sim.engine.scratch.wall_near.fill(0)
    host, arrays = sim.checkpoint_state()
    sim.restore_state(host, arrays)
    assert np.array_equal(sim.engine.scratch.wall_near.to_numpy()[:len(x)], saved)


def test_a_moving_wall_reaches_a_ball_at_rest_without_a_rebuild():
    """A ball at rest never triggers a list rebuild, so the walls that come to it must
    be tested every step: a platen moving in from 4 skins away meets it and pushes."""
    r, v = 0.005, 0.5
    platen = walls.Plane(name="platen", point=(0.0, 0.0, 0.0), normal=(1.0, 0.0, 0.0),
                         velocity=(v, 0.0, 0.0))
    sim = Simulation(domain=([-0.05] * 3, [0.05] * 3), walls=[platen], max_radius=r,
                     gravity=NO_GRAVITY, capacity=2, kernel_mode="serial")
    skin = sim.engine.shape.skin
    sim.add_balls(np.array([[r + 4 * skin, 0.0, 0.0]]), r)
    sim.prime()
    rebuilds = sim.engine.state.rebuilds[None]
    sim.run(duration=4 * skin / v * 0.999)        # the platen just short of the ball
    assert sim.engine.state.p.to_numpy(1)["v"][0, 0] == 0.0
    sim.run(duration=0.1 * skin / v)
    assert sim.engine.state.p.to_numpy(1)["v"][0, 0] > 0.0
    assert sim.engine.state.rebuilds[None] == rebuilds


@pytest.mark.parametrize("mode", ["serial", "parallel"])
def test_broadphase_after_moving_past_the_skin(mode):
    """After several rebuilds the list holds every overlapping pair, and equals the
    brute-force cutoff set at the positions of its last build."""
    rng = np.random.default_rng(11)
    d = np.concatenate([rng.uniform(0.014, 0.028, 60), np.full(200, 0.002)])
    x = feed.place_in_box(d, [0, 0, 0], [0.15, 0.15, 0.15], rng)
    v = rng.normal(0, 2.0, (len(d), 3))
    sim = Simulation(domain=([-0.01] * 3, [0.16] * 3), walls=walls.box([0] * 3, [0.15] * 3),
                     max_radius=0.014, gravity=NO_GRAVITY, material=Material(youngs_modulus=1e8),
                     capacity=len(d), kernel_mode=mode)
    sim.add_balls(x, d / 2, v=v)
    sim.run(duration=0.02)
    assert sim.engine.state.rebuilds[None] >= 5
    for _ in range(100):            # stop at a moment when some balls touch
        b = sim.engine.state.p.to_numpy(sim.n)
        touching = brute_pairs(b["x"], b["radius"], 0.0)
        if touching:
            break
        sim.run(steps=7)
    listed = set(map(tuple, sim.engine.pairs().tolist()))
    assert listed == brute_pairs(b["x_build"], b["radius"], sim.engine.shape.skin)
    assert touching and touching <= listed
    assert sim.engine.contact_count() == len(touching)


def gas(dt_safety, steps, seed=5):
    """500 balls, beta = mu = 0, no gravity, in a box of frictionless planes, at a
    fixed dt = dt_safety x sqrt(m / k) of the smallest ball (the automatic dt follows
    the contacts, which would mix dt changes into the convergence)."""
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.008, 0.012, 500)
    r = d.min() / 2
    dt = dt_safety * math.sqrt(2650.0 * 4.0 / 3.0 * math.pi * r ** 3 / (4.0 * r * 1e8))
    L = 0.2
    x = feed.place_in_box(d, [0, 0, 0], [L] * 3, rng)
    sim = Simulation(domain=([-0.01] * 3, [L + 0.01] * 3),
                     walls=walls.box([0] * 3, [L] * 3, friction=0.0), max_radius=0.006,
                     gravity=NO_GRAVITY, material=Material(youngs_modulus=1e8),
                     contact=Contact(damping_ratio=0.0, friction=0.0), dt=dt,
                     capacity=500, kernel_mode="serial", chunk_steps=steps // 100)
    sim.add_balls(x, d / 2, v=rng.normal(0, 1.0, (500, 3)))
    sim.prime()
    e0 = sim.energy()["total"]
    worst = 0.0
    while sim.steps < steps:
        sim.run(steps=steps // 100)
        worst = max(worst, abs(sim.energy()["total"] - e0) / e0)
    return worst, sim


def test_energy_conservation_and_convergence():
    """NVE gas: |E - E0| / E0 < 1e-4 over 1e5 steps; error falls >= 3x when dt halves.

    Velocity Verlet is second order: halving dt should divide the energy error
    by about 4 (Allen & Tildesley, Computer Simulation of Liquids, §3.2).
    E = kinetic + rotational + elastic (K delta^2 / 2 per contact).
    """
    err, sim = gas(0.04, 100_000)
    collisions = sim.engine.state.rebuilds[None]
    assert err < 1e-4
    assert collisions > 10
    err_half, _ = gas(0.02, 200_000)
    assert err / err_half >= 3.0


@pytest.mark.slow
def test_settled_pile_floor_carries_its_weight():
    """2,000 balls settle in a box; once kinetic energy < 1e-6 of the gravity energy
    released, the floor's reaction equals the weight within 0.5 % (statics).

    Side walls are frictionless so they carry no vertical load (no Janssen effect).
    """
    rng = np.random.default_rng(3)
    n, L, H = 2000, 0.15, 0.3
    d = rng.uniform(0.008, 0.012, n)
    x = feed.place_in_box(d, [0, 0, 0], [L, L, H], rng)
    box = walls.box([0] * 3, [L, L, H], friction=0.0)
    box[4] = walls.Plane(name="zlo", point=(0, 0, 0), normal=(0, 0, 1), friction=0.37)
    sim = Simulation(domain=([-0.01] * 3, [L + 0.01, L + 0.01, H + 0.01]), walls=box,
                     max_radius=0.006, material=Material(youngs_modulus=1e7),
                     contact=Contact(local_damping=0.3), capacity=n)
    sim.add_balls(x, d / 2)
    sim.prime()
    g0 = sim.energy()["gravity"]
    for _ in range(200):
        sim.run(duration=0.02)
        e = sim.energy()
        if e["kinetic"] + e["rotational"] < 1e-6 * (g0 - e["gravity"]):
            break
    else:
        pytest.fail("pile did not come to rest")
    weight = np.sum(sim.balls()["mass"]) * 9.81
    force, _, _ = sim.wall_load("zlo")
    assert -force[2] == pytest.approx(weight, rel=5e-3)


def small_scene(capacity=64, pair_capacity=None, mode="serial", n=40, seed=2):
    rng = np.random.default_rng(seed)
    d = rng.uniform(0.01, 0.02, n)
    x = feed.place_in_box(d, [0, 0, 0], [0.1] * 3, rng)
    sim = Simulation(domain=([-0.01] * 3, [0.11] * 3), walls=walls.box([0] * 3, [0.1] * 3),
                     max_radius=0.01, material=Material(youngs_modulus=1e8), capacity=capacity,
                     pair_capacity=pair_capacity, kernel_mode=mode)
    sim.add_balls(x, d / 2, v=rng.normal(0, 0.5, (n, 3)))
    return sim


def test_numpy_round_trip_and_capacity_growth():
    """Adding balls past the capacity grows the store and keeps every ball's state."""
    sim = small_scene(capacity=16, n=10)
    sim.run(steps=50)
    before = sim.engine.state.p.to_numpy(sim.n)
    sim.add_balls([[0.05, 0.05, 0.09]], 0.005)
    assert sim.engine.shape.capacity >= 11 and sim.n == 11
    after = sim.engine.state.p.to_numpy(sim.n)
    for name in ("x", "v", "w", "radius", "mass", "ident"):
        np.testing.assert_array_equal(after[name][:10], before[name])
    assert after["ident"][10] == 10
    sim.run(steps=50)


@pytest.mark.slow
def test_pair_overflow_growth_is_exact():
    """A tiny pair capacity grows mid-run and gives the bitwise same trajectory."""
    ample = small_scene(pair_capacity=4096)
    tight = small_scene(pair_capacity=2)
    ample.run(steps=3000)
    tight.run(steps=3000)
    assert tight.engine.shape.pair_capacity > 2
    np.testing.assert_array_equal(tight.balls()["x"], ample.balls()["x"])
    np.testing.assert_array_equal(tight.balls()["w"], ample.balls()["w"])


@pytest.mark.slow
def test_serial_and_parallel_agree():
    """Both kernel modes integrate the same physics (to round-off). Slow set: compiling
    the parallel kernels costs 50 s; the default run has test_broadphase_after_moving_past_
    the_skin[parallel] and tests/test_threads.py's two threaded workers."""
    a = small_scene(mode="serial")
    b = small_scene(mode="parallel")
    a.run(steps=500)
    b.run(steps=500)
    assert np.max(np.abs(a.balls()["x"] - b.balls()["x"])) < 1e-9
    assert b.steps == a.steps == 500


def test_same_seed_same_result():
    a = small_scene()
    b = small_scene()
    a.run(steps=1000)
    b.run(steps=1000)
    np.testing.assert_array_equal(a.balls()["x"], b.balls()["x"])


def test_dt_above_the_stability_limit_is_refused():
    """A requested dt above the stability limit fails before any step, giving the limit."""
    sim = small_scene()
    limit = sim.critical_dt()
    bad = Simulation(domain=([-0.01] * 3, [0.11] * 3), max_radius=0.01, dt=2 * limit,
                     material=Material(youngs_modulus=1e8))
    bad.add_balls(sim.balls()["x"], sim.balls()["radius"])
    with pytest.raises(ValueError, match=f"stability limit 2 / omega_max = {limit:.4g} s"):
        bad.run(steps=1)
    assert bad.steps == 0


def test_dt_follows_the_smallest_ball():
    """dt = safety x 2 / omega_max; a small free ball that enters sets it through its
    single-contact mode, omega^2 = 3.5 k / m (a contact point that slides moves and
    turns the ball: 1/m + r^2/I = 3.5/m), so dt = 0.2 x 2 sqrt(m / (3.5 k))."""
    sim = small_scene()
    sim.run(steps=10)
    assert sim.dt == pytest.approx(0.2 * sim.critical_dt(), rel=1e-12)
    b = sim.balls()
    k = np.argmin(b["radius"])
    assert sim.dt <= 0.2 * 2.0 * math.sqrt(b["mass"][k] / (3.5 * b["kn"][k])) * (1 + 1e-12)
    sim.add_balls([[0.05, 0.05, 0.095]], 0.002)
    sim.run(steps=10)
    new = sim.balls()
    k = np.argmin(new["radius"])
    assert new["radius"][k] == 0.002
    assert sim.dt == pytest.approx(0.2 * 2.0 * math.sqrt(new["mass"][k] / (3.5 * new["kn"][k])),
                                   rel=1e-9)


def test_ball_leaving_the_domain_stops_with_a_diagnostic():
    sim = Simulation(domain=([-0.01] * 3, [0.11] * 3), max_radius=0.01,
                     material=Material(youngs_modulus=1e8))
    sim.add_balls([[0.05, 0.05, 0.05]], 0.005, v=[[0, 0, -50.0]])
    with pytest.raises(SimulationError, match=r"ball 0 .* left the simulation domain"):
        sim.run(duration=0.01)


@pytest.mark.parametrize("side, depth", [(1, 0.3), (1, -0.4), (1, 1.5), (0, 0.3), (0, -0.4)])
def test_one_sided_revolution_wall_pushes_back_into_the_domain(side, depth):
    """A ball whose centre lies ``depth`` r beyond a cylinder wall (outside it; negative:
    inside at distance |depth| r). One-sided (side = +1, the inside is the domain):
    the wall pushes it towards the axis with F = kn (r + depth r), also past the surface
    (overlap > r). Two-sided: F = kn (r - |depth| r) along the outward normal of the
    nearer face, i.e. a ball past the surface is pushed further out (expelled)."""
    R, r = 0.05, 0.004
    wall = walls.cylinder((0, 0, 0), (0, 0, 1), R, 0.1, side=side, kn=1e13)
    sim = Simulation(domain=([-0.1] * 3, [0.1] * 3), walls=[wall], max_radius=r,
                     gravity=NO_GRAVITY, material=Material(youngs_modulus=1e9))
    sim.add_balls([[R + depth * r, 0.0, 0.05]], r)
    sim.prime()
    fx = sim.engine.state.p.f.to_numpy()[0, 0]
    kn = 1.0 / (1.0 / (4 * r * 1e9) + 1.0 / 1e13)
    if side == 1:
        expected = -kn * (r + depth * r) if depth > -1 else 0.0
    else:
        expected = -np.sign(-depth) * kn * (r - abs(depth) * r)
    assert fx == pytest.approx(expected, rel=1e-9)


def test_a_ball_faster_than_the_bound_stops_with_a_diagnostic():
    """numerics.max_speed_m_s: a ball thrown at 80 m/s against a 50 m/s bound stops
    the run in its first step, naming the ball, the step and the cause."""
    sim = Simulation(domain=([-1.0] * 3, [1.0] * 3), max_radius=0.01, gravity=NO_GRAVITY)
    sim.engine.model.max_speed2[None] = 50.0 ** 2
    sim.add_balls([[0, 0, 0], [0.5, 0, 0]], 0.005, v=[[0, 0, 0], [80.0, 0, 0]])
    with pytest.raises(SimulationError, match=r"step 0, .*ball 1 .*faster than the speed bound"):
        sim.run(steps=10)


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_a_non_finite_value_stops_with_a_diagnostic(bad):
    """A NaN or infinite velocity (what a blown-up contact produces) stops the
    run in the step it appears, naming the ball, the step and the cause, instead
    of writing garbage into the tables."""
    sim = Simulation(domain=([-1.0] * 3, [1.0] * 3), max_radius=0.01, gravity=NO_GRAVITY)
    sim.add_balls([[0, 0, 0], [0.5, 0, 0]], 0.005, v=[[0, 0, 0], [bad, 0, 0]])
    with pytest.raises(SimulationError, match=r"step 0, .*ball 1 .*non-finite position or velocity"):
        sim.run(steps=10)


def test_a_pooled_engine_reset_for_a_new_scene_holds_a_new_engines_model_and_state():
    """engine/fields.py's rules: reset() returns Model and State to a fresh engine's values
    (constants, clock, counters, status); the checkpoint's fields are Model's and State's
    and the walls', never Scratch's; a grown engine takes over the Model whole."""
    from taichi_crusher import engine as engine_pool
    from taichi_crusher.engine.fields import fields_of

    def scalars(obj):
        return {n: (f[None].to_numpy().tolist() if hasattr(f[None], "to_numpy") else f[None])
                for n, f in fields_of(obj).items() if f.shape == ()}

    box = walls.box([0, 0, 0], [0.1] * 3)
    sim = Simulation(domain=([0, 0, 0], [0.1] * 3), walls=box, max_radius=0.005,
                     contact=Contact(friction=0.4), kernel_mode="serial", capacity=8)
    sim.add_balls([[0.05, 0.05, 0.02], [0.05, 0.05, 0.031]], 0.005)
    sim.set_exit(0.001, 0.02)
    sim.set_speed_bound(5.0)
    sim.run(steps=200)
    e = sim.engine
    assert sim.steps == 200 and e.state.time[None] > 0 and e.model.mu[None] == 0.4
    fresh = engine_pool.Engine(e.shape, e.wall_specs)
    e.reset(box)
    assert scalars(e.model) == scalars(fresh.model)
    assert scalars(e.state) == scalars(fresh.state)
    saved = set(e.state_fields())
    assert {f"model.{n}" for n in fields_of(e.model)} | {f"state.{n}" for n in fields_of(e.state)} \
        <= saved
    assert not {n.split(".", 1)[1] for n in saved} & set(fields_of(e.scratch))
    e.model.mu[None] = 0.3
    e.model.gravity[None] = [0.0, 1.0, 0.0]
    fresh.copy_from(e)
    assert fresh.model.values() == e.model.values()


def test_no_kernel_writes_the_model():
    """The Model is the host's: no line of the engine's kernels assigns to one of its fields."""
    import pathlib
    import re
    src = pathlib.Path(__file__).parents[1] / "taichi_crusher" / "engine"
    writes = [f"{p.name}: {line.strip()}" for p in src.glob("*.py") if p.name != "fields.py"
              for line in p.read_text().splitlines()
              if re.search(r"self\.model\.\w+\[[^]]*\]\s*[-+*/]?=(?!=)|atomic_\w+\(self\.model",
                           line)]
    assert not writes, writes
