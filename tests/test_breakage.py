"""Breakage (physics.md §2-3): ball stress, q, Weibull strengths, splits, the pass."""
import math

import numpy as np
import pytest

from taichi_crusher import bed, breakage, walls
from taichi_crusher.engine import FORCE_CRITERION, Q_CRITERION
from taichi_crusher.simulation import Contact, Material, Simulation, SimulationError

R = 0.01
NO_GRAVITY = (0.0, 0.0, 0.0)


def platen_scene(strength, speed=0.01, criterion=Q_CRITERION, half_box=0.03):
    """One ball between two platens closing at ``speed`` each (m/s)."""
    platens = [walls.Plane(name="bottom", point=(0, 0, -R), normal=(0, 0, 1), velocity=(0, 0, speed)),
               walls.Plane(name="top", point=(0, 0, R), normal=(0, 0, -1), velocity=(0, 0, -speed))]
    sim = Simulation(domain=([-half_box] * 3, [half_box] * 3), walls=platens, max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", breakage=criterion)
    sim.add_balls([[0, 0, 0]], R, strength=[strength])
    return sim


def cube_walls(speed=0.0, **kw):
    """Six planes p<axis><sign> bounding the cube [-R, R]^3, each moving inwards at ``speed``."""
    cube = []
    for axis in range(3):
        for sign in (1, -1):
            n = np.zeros(3)
            n[axis] = sign
            cube.append(walls.Plane(name=f"p{axis}{sign}", point=tuple(-R * n), normal=tuple(n),
                                    velocity=tuple(speed * n), **kw))
    return cube


def ball_stress(sim, slot=0):
    S = sim.engine.state.stress_sum.to_numpy()[slot]
    r = sim.engine.state.p.radius[slot]
    return -0.5 * (S + S.T) / (4 / 3 * math.pi * r ** 3)


def test_platen_q_and_failure_load():
    """q = 0.9003 F/d^2 within 0.5 % (2 sqrt 2 / pi, physics.md §2), and the ball
    breaks when F = 0.9 sigma_s d^2 / 0.9003 within 1 %."""
    sigma_s = 20e6
    sim = platen_scene(sigma_s)
    events = []

    def record(s, slots):
        events.append((s.time, s.wall_load("top")[0][2]))
    sim.run(duration=1e-4, on_breakage=record)
    F = sim.wall_load("top")[0][2]
    assert F > 100.0 and not events
    q = breakage.octahedral_shear(ball_stress(sim))
    assert q == pytest.approx(breakage.PLATEN_Q_FACTOR * F / (2 * R) ** 2, rel=5e-3)
    assert breakage.PLATEN_Q_FACTOR == pytest.approx(0.9003, abs=1e-4)
    sim.run(duration=1e-3, on_breakage=record)
    assert events, "the ball must break"
    expected = 0.9 * sigma_s * (2 * R) ** 2 / breakage.PLATEN_Q_FACTOR
    assert events[0][1] == pytest.approx(expected, rel=1e-2)


@pytest.mark.parametrize("relaxation", ["grow", "inscribed"])
def test_platen_q_of_a_fragment_uses_its_own_size(relaxation):
    """A fragment whose contact sphere is smaller than its radius R (growing into
    place, or inscribed for good) between two platens reads q = 0.9003 F / (2R)^2
    at every stage: its stress takes volume and lever arms from the same radius."""
    T = 0.1
    if relaxation == "grow":     # contact radius 0.25 R -> R over T; platens follow it
        extra = dict(grow0=[0.25], birth_time=[0.0], relax_until=[T])
        gap, v = 0.249 * R, 0.75 * R / T
    else:
        extra = dict(shrink=[0.4])
        gap, v = 0.599 * R, 0.0
    platens = [walls.Plane(name="bottom", point=(0, 0, -gap), normal=(0, 0, 1),
                           velocity=(0, 0, -v)),
               walls.Plane(name="top", point=(0, 0, gap), normal=(0, 0, -1), velocity=(0, 0, v))]
    sim = Simulation(domain=([-0.03] * 3, [0.03] * 3), walls=platens, max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", breakage=Q_CRITERION, grow=True,
                     material=Material(youngs_modulus=1e7), contact=Contact(damping_ratio=0.0))
    sim.add_balls([[0, 0, 0]], R, extra=extra)
    stages = []
    for t in (0.2, 0.45, 0.7, 0.95):
        sim.run(duration=t * T - sim.time)
        F = sim.wall_load("top")[0][2]
        rc = sim.engine.contact_radius_of(0)
        q = breakage.octahedral_shear(sim.engine.stress_of(0).to_numpy())
        assert F > 0
        assert q == pytest.approx(breakage.PLATEN_Q_FACTOR * F / (2 * R) ** 2, rel=5e-3)
        stages.append(rc / R)
    if relaxation == "grow":
        np.testing.assert_allclose(stages, [0.4, 0.5875, 0.775, 0.9625], rtol=1e-3)
    else:
        np.testing.assert_allclose(stages, 0.6)


def test_contact_force_criterion_breaks_at_sigma_d2():
    """de Bono & McDowell criterion: the largest contact force reaches sigma_s d^2."""
    sigma_s = 20e6
    sim = platen_scene(sigma_s, criterion=FORCE_CRITERION)
    events = []
    sim.run(duration=1e-3, on_breakage=lambda s, slots: events.append(s.wall_load("top")[0][2]))
    assert events and events[0] == pytest.approx(sigma_s * (2 * R) ** 2, rel=1e-2)


def test_hydrostatic_load_never_breaks():
    """Six equal forces along three axes: q = 0 to round-off, no breakage at any load."""
    speed = 0.01
    cube = cube_walls(speed=speed, friction=0.0)
    sim = Simulation(domain=([-0.03] * 3, [0.03] * 3), walls=cube, max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", breakage=Q_CRITERION)
    sim.add_balls([[0, 0, 0]], R, strength=[1e3])      # 1 kPa: any deviator would break it
    broke = []
    sim.run(duration=5e-4, on_breakage=lambda s, slots: broke.append(slots))
    F = sim.wall_load("p2-1")[0][2]
    sigma = ball_stress(sim)
    assert F > 1e4 and not broke
    assert breakage.octahedral_shear(sigma) <= 1e-9 * np.trace(sigma)


def test_weibull_sampler_follows_the_law():
    """Kolmogorov-Smirnov against P_f = 1 - exp(-(s/sigma0)^m) at a fixed seed, and
    the 63.2 % failure quantile (the '37 % strength') scales as d^b."""
    rng = np.random.default_rng(12)
    n, m, b = 4000, 2.65, -1.1
    s = np.sort(breakage.weibull_strengths(np.full(n, 0.028), 18.2e6, 0.028, b, m, 0.004, rng))
    cdf = 1 - np.exp(-(s / 18.2e6) ** m)
    k = np.arange(1, n + 1)
    D = max(np.max(k / n - cdf), np.max(cdf - (k - 1) / n))
    assert D < 1.628 / math.sqrt(n)          # KS critical value at 1 % significance
    q = [np.quantile(breakage.weibull_strengths(np.full(n, d), 18.2e6, 0.028, b, m, 0.004, rng),
                     1 - math.exp(-1)) for d in (0.007, 0.028)]
    assert q[0] / q[1] == pytest.approx((0.007 / 0.028) ** b, rel=0.05)
    assert np.all(breakage.weibull_strengths([0.0039, 0.002], 18.2e6, 0.028, b, m, 0.004,
                                             rng) == 0.0)


@pytest.mark.parametrize("kind, n", [("triple", 3), ("equal", 2)])
def test_split_geometry(kind, n):
    """Masses sum to the parent's to round-off, fragments inside, centres on n3."""
    rng = np.random.default_rng(1)
    c = np.array([0.1, -0.2, 0.3])
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    mass = 2650 * 4 / 3 * math.pi * R ** 3
    centres, radii, masses = breakage.split(kind, c, R, mass, axis)
    assert len(radii) == n
    assert abs(masses.sum() - mass) <= 1e-15 * mass
    np.testing.assert_allclose(np.sum(radii ** 3), R ** 3, rtol=1e-14)
    assert np.all(np.linalg.norm(centres - c, axis=1) + radii <= R * (1 + 1e-12))
    offsets = centres - c
    np.testing.assert_allclose(np.cross(offsets, axis), 0.0, atol=1e-15)
    if kind == "triple":
        np.testing.assert_allclose(radii / R, [0.8434, 0.6694, 0.4642], atol=1e-4)
    else:
        np.testing.assert_allclose(radii / R, [0.7937, 0.7937], atol=1e-4)


def test_principal_minor_axis_is_least_compressive():
    sigma = np.diag([5.0, 3.0, 1.0])
    s1, s2, s3, n3 = breakage.principal(sigma, np.random.default_rng(0))
    assert (s1, s2, s3) == (5.0, 3.0, 1.0)
    assert abs(abs(n3[2]) - 1) < 1e-12
    # platen loading: s2 == s3, axis drawn in the plane normal to the load
    s1, s2, s3, n3 = breakage.principal(np.diag([0.0, 0.0, 7.0]), np.random.default_rng(3))
    assert abs(n3[2]) < 1e-12 and abs(np.linalg.norm(n3) - 1) < 1e-12


def test_breaker_replaces_the_ball_and_relaxes_with_freeze():
    """The platen ball splits into three fragments; mass is conserved exactly; the
    freeze leaves fragment overlaps below 1 % of their radius; the event is logged."""
    sim = platen_scene(20e6, half_box=1.0)
    b = breakage.Breaker(kind="triple", rng=np.random.default_rng(5), relaxation="freeze")
    mass0 = sim.balls()["mass"].sum()
    for _ in range(100):
        sim.run(duration=2e-5, on_breakage=b)
        if b.events:
            break
    assert len(b.events) >= 1
    ev = b.events[0]
    assert ev["n_fragments"] == 3 and len(ev["fragment_ids"].split()) == 3
    assert ev["q_pa"] >= 0.9 * ev["strength_pa"]
    balls = sim.balls()
    assert abs(balls["mass"].sum() - mass0) <= 1e-15 * mass0
    assert b.freeze_cycles > 0
    from taichi_crusher.relax import fresh_overlaps
    fresh = np.flatnonzero(sim.engine.state.p.to_numpy(sim.n)["generation"] == 1)
    assert len(fresh) == 3 and fresh_overlaps(sim, fresh) <= 0.01


def freeze_split(ball_walls=(), neighbours=()):
    """A ball at rest (no gravity) loaded along z and split with the freeze among
    ``neighbours`` (centres) and ``ball_walls``; returns (sim, breaker)."""
    sim = Simulation(domain=([-0.5] * 3, [0.5] * 3), walls=list(ball_walls), max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", breakage=Q_CRITERION,
                     local_damping=True)
    sim.add_balls([[0, 0, 0]] + list(neighbours), R)
    sim.prime()
    sim.engine.state.stress_sum[0] = np.diag([0.0, 0.0, -1.0]).tolist()   # compression along z
    b = breakage.Breaker(kind="triple", rng=np.random.default_rng(2), relaxation="freeze",
                         sigma0_ref=1e12, freeze_max_cycles=20000)
    b(sim, np.array([0]))
    return sim, b


def test_freeze_holds_the_unbroken_balls_and_ends_relaxed():
    """relax.freeze holds unbroken balls still (mass 1e30 kg), so its step follows
    the soft (1e3 N/m), heavy (3e9 kg/m^3) fragments: 0.2 x their 2 / omega_max,
    far above a real ball's. A ball splitting between two neighbours 0.02 R away
    ends 'relaxed': its fragments' overlap energy at the real stiffness falls from
    tens of kJ to the parent's strain energy at failure (0 here: nothing pressed on
    it), the neighbours do not move, and the event logs cycles, energies and time."""
    neighbours = [[2.02 * R, 0, 0], [-2.02 * R, 0, 0]]
    sim, b = freeze_split(neighbours=neighbours)
    ev, log = b.events[0], b.last_freeze
    assert ev["freeze_end"] == log.end == "relaxed"
    assert ev["parent_strain_j"] == 0.0
    assert ev["freeze_energy_start_j"] > 1e4 and ev["freeze_energy_end_j"] == 0.0
    assert 0 < ev["freeze_cycles"] < 20000 and ev["freeze_wall_s"] > 0
    held = sim.balls()
    held_x = held["x"][held["generation"] == 0]
    np.testing.assert_allclose(held_x, neighbours, rtol=0, atol=1e-18)
    m = 2650 * 4 / 3 * math.pi * R ** 3
    assert log.dt_s > 1e3 * math.sqrt(m / (4 * R * 70e9))
    assert sim.dt < 1e-5                    # restored: the real step again
    from taichi_crusher.relax import fresh_overlaps
    assert fresh_overlaps(sim, np.flatnonzero(held["generation"] == 1)) <= 0.0


def test_freeze_without_room_ends_jammed_not_at_the_cap():
    """In a closed cube of its own size the split's spheres cannot be placed
    apart (the 84 % and 67 % radius pieces overlap even in opposite corners): the
    freeze stops as 'jammed' when its overlap energy stops falling, well before
    the cycle cap, and counts as unrelaxed."""
    sim, b = freeze_split(ball_walls=cube_walls())
    log = b.last_freeze
    assert log.end == "jammed" and b.freezes_unrelaxed == 1
    assert log.cycles < 20000
    assert 0 < log.energy_end_j < log.energy_start_j


def test_expand_regrows_into_free_space_and_never_overlaps():
    """Relaxation 'expand': a fragment whose contact sphere is 0.6 R regrows into
    half its smallest gap each step: one 0.8 R from a plane comes to touch it
    without overlapping, one in free space regains its whole radius."""
    plane = walls.Plane(name="floor", point=(0, 0, -0.8 * R), normal=(0, 0, 1))
    sim = Simulation(domain=([-0.1] * 3, [0.1] * 3), walls=[plane], max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", breakage=Q_CRITERION, grow=True)
    sim.add_balls([[0, 0, 0], [0.05, 0.05, 0.05]], R, extra=dict(shrink=[0.4, 0.4]))
    sim.engine.model.regrow[None] = 1
    seen = []
    for _ in range(10):
        sim.run(steps=10)
        rc = sim.engine.contact_radius_of(0)
        assert rc <= 0.8 * R * (1 + 1e-12)            # never into the plane
        seen.append(rc)
    assert seen[-1] == pytest.approx(0.8 * R, rel=1e-6) and seen[0] < seen[-1]
    assert sim.engine.contact_radius_of(1) == pytest.approx(R, rel=1e-12)
    assert np.all(sim.balls()["v"] == 0.0)            # growth pushed nothing


@pytest.mark.parametrize("relaxation", ["inscribed", "expand"])
def test_a_loaded_ball_splits_clear_of_what_it_pressed_on(relaxation):
    """A ball failing between two platens overlaps both by delta: 'inscribed' and
    'expand' place its fragments inside the sphere that clears them
    (Engine.free_radius_of), so no fragment inherits a platen overlap (the 10 %
    piece sits on the major axis, the load's) and the split leaves no strain
    energy: the parent's is released, none is added."""
    sim = Simulation(domain=([-0.03] * 3, [0.03] * 3), max_radius=R, gravity=NO_GRAVITY,
                     walls=[walls.Plane(name="bottom", point=(0, 0, -0.99 * R), normal=(0, 0, 1)),
                            walls.Plane(name="top", point=(0, 0, 0.99 * R), normal=(0, 0, -1))],
                     kernel_mode="serial", breakage=Q_CRITERION, grow=True,
                     material=Material(youngs_modulus=1e9))
    sim.add_balls([[0, 0, 0]], R)
    sim.prime()
    before = sim.energy()
    assert before["strain_walls"] > 0
    assert sim.engine.free_radius_of(0) == pytest.approx(0.99 * R, rel=1e-12)
    b = breakage.Breaker(kind="triple", rng=np.random.default_rng(2), relaxation=relaxation,
                         sigma0_ref=1e12)
    b(sim, np.array([0]))
    sim.prime()
    frag = sim.balls()
    rc = frag["radius"] * (1.0 - frag["shrink"])
    assert len(rc) == 3
    assert np.all(np.abs(frag["x"][:, 2]) + rc <= 0.99 * R * (1 + 1e-12))
    after = sim.energy()
    assert after["strain_walls"] == 0.0           # siblings touch: round-off only
    assert after["strain_pairs"] <= 1e-12 * before["strain_walls"]
    # the 10 % piece lies towards the load (major principal axis): placed in the
    # parent's whole sphere (scaled up by 1 / 0.99) it would overlap a platen
    small = int(np.argmin(frag["radius"]))
    assert (abs(frag["x"][small, 2]) + rc[small]) / 0.99 > 0.99 * R


def split_in_free_space(relaxation, grow_speed=1.0, beta=0.11):
    """A ball at rest, no walls, no gravity, loaded along z (stress sum set by hand)
    and split by the Breaker into three fragments; returns (sim, breaker, fragment slots)."""
    sim = Simulation(domain=([-0.5] * 3, [0.5] * 3), max_radius=R, gravity=NO_GRAVITY,
                     kernel_mode="serial", breakage=Q_CRITERION,
                     contact=Contact(damping_ratio=beta),
                     local_damping=relaxation == "freeze",
                     grow=relaxation in breakage.SCALED_CONTACTS)
    sim.add_balls([[0, 0, 0]], R)
    sim.prime()
    sim.engine.state.stress_sum[0] = np.diag([0.0, 0.0, -1.0]).tolist()   # compression along z
    b = breakage.Breaker(kind="triple", rng=np.random.default_rng(2), relaxation=relaxation,
                         grow_speed=grow_speed, sigma0_ref=1e12)        # fragments never break
    b(sim, np.array([0]))
    fresh = np.flatnonzero(sim.engine.state.p.to_numpy(sim.n)["generation"] == 1)
    return sim, b, fresh


def test_grow_relaxation_starts_apart_and_grows_into_place():
    """Relaxation 'grow': at birth the fragments' contact spheres (GROW_START x
    radius) are disjoint, so no strain energy is stored and no force acts; each
    grows at v = grow_speed to its radius by relax_until = t0 + (1 - g0) r / v,
    after which the siblings are apart (overlap < 0.2 % of the radius). Growing
    pushes the siblings apart at relative speeds up to about 2 v, so their kinetic
    energy stays below 1/2 M (2 v)^2. Mass is the full fragments' from birth and
    momentum (zero) is kept to round-off."""
    sim, b, fresh = split_in_free_space("grow")
    sim.prime()
    e0 = sim.energy()
    assert e0["strain_pairs"] == 0.0
    assert np.abs(sim.engine.state.p.f.to_numpy()[fresh]).max() == 0.0
    frag = sim.balls()
    assert np.all(frag["grow0"] == breakage.GROW_START)
    v = b.grow_speed
    T = frag["relax_until"] - frag["birth_time"]
    np.testing.assert_allclose(T, (1 - breakage.GROW_START) * frag["radius"] / v, rtol=1e-12)
    ke_max = 0.0
    for _ in range(12):
        sim.run(duration=T.max() / 10)
        e = sim.energy()
        ke_max = max(ke_max, e["kinetic"] + e["rotational"])
    M = frag["mass"].sum()
    assert 0.0 < ke_max <= 0.5 * M * (2 * v) ** 2
    from taichi_crusher.relax import fresh_overlaps
    assert fresh_overlaps(sim, np.arange(sim.n)) <= 2e-3
    balls = sim.balls()
    assert abs(balls["mass"].sum() - 4 / 3 * math.pi * R ** 3 * 2650) <= 1e-12 * M
    p = (balls["mass"][:, None] * balls["v"]).sum(axis=0)
    assert np.abs(p).max() <= 1e-12 * M * v


def test_a_growing_fragment_splits_inside_its_contact_sphere():
    """A fragment that breaks while it grows (contact factor g < 1) places its own
    fragments with offsets and start radii scaled by g: each new contact sphere
    lies inside the parent's current one, so the split adds no overlap."""
    sim, b, fresh = split_in_free_space("grow")
    sim.run(duration=1e-3)
    data = sim.engine.state.p.to_numpy(sim.n)
    k = fresh[0]
    t0, t1, g0 = data["birth_time"][k], data["relax_until"][k], data["grow0"][k]
    g = 1 - (1 - g0) * (t1 - sim.time) / (t1 - t0)
    assert 0.3 < g < 1
    sim.engine.state.stress_sum[k] = np.diag([-1.0, 0.0, 0.0]).tolist()
    b(sim, np.array([k]))
    after = sim.engine.state.p.to_numpy(sim.n)
    kids = np.arange(len(after["x"]))[after["birth_time"] == sim.time]
    assert len(kids) == 3
    a_parent = g * data["radius"][k]
    for c in kids:
        a = after["grow0"][c] * after["radius"][c]
        assert np.linalg.norm(after["x"][c] - data["x"][k]) + a <= a_parent * (1 + 1e-12)


def test_relaxed_fragments_do_not_explode_and_none_does():
    """After a freeze the fragments' kinetic energy over the next 2,000 steps is at
    most the strain energy the freeze left (overlaps <= 1 % r at the real stiffness;
    dashpots only remove energy); without relaxation the full sibling overlap
    (about R) is released, orders of magnitude more."""
    sim, b, fresh = split_in_free_space("freeze")
    left = sim.energy()["strain_pairs"]
    assert b.freeze_cycles > 0
    ke = 0.0
    for _ in range(20):
        sim.run(steps=100)
        e = sim.energy()
        ke = max(ke, e["kinetic"] + e["rotational"])
    none, _, _ = split_in_free_space("none")
    none.prime()
    released = none.energy()["strain_pairs"]
    assert released > 1e3                                  # J, from overlaps ~ R at E = 70 GPa
    assert ke <= left + 1e-12 * released


@pytest.mark.slow
def test_a_thousand_breakage_events_conserve_mass_exactly():
    """A bed of 300 balls crushed by a platen (taichi_crusher.bed, relaxation
    'grow') until >= 1,000 breakage events: the total mass stays equal to the
    feed's to 1e-12 relative (every split gives the last fragment the remainder),
    several generations form, and no fragment breaks in the step after its birth."""
    r = bed.crush_bed(n=300, max_events=1000, report_every=0.001)
    assert r["events"] >= 1000 and r["stop_reason"] == "max_events"
    assert abs(r["mass_error"]) <= 1e-12
    assert r["balls"] == 300 + 2 * r["events"]
    assert r["generations"] >= 3
    assert r["first_step_breaks"] == 0


@pytest.mark.stress
def test_bed_grows_past_fifty_thousand_balls():
    """Stress scene: a 12,000-ball bed crushed until it holds over 50,000 balls
    (capacity growth, pair-list growth, dt following the smallest fragment), mass
    conserved to 1e-12. Long (bench/breakage.py --bed runs the same scene and times it)."""
    r = bed.crush_bed(n=12000, box=0.3, max_balls=50_000, platen_speed=2.0, d_min=0.004,
                      solids=0.3, max_strain=0.9, report_every=0.002)
    assert r["balls"] > 50_000, r
    assert abs(r["mass_error"]) <= 1e-12


@pytest.mark.slow
def test_energy_each_relaxation_injects_into_a_packing():
    """bed.relaxation_energy: one ball of a frictionless, undamped packing at rest
    breaks; the scene is conservative, so the change of total energy is what the
    split and its relaxation inject. 'none' places fragments inside their parent:
    their overlaps (about R) store >= 100x the strain energy the parent held at
    failure between platens. 'grow' starts with disjoint contact spheres (energy
    unchanged at the split, to round-off) and injects the work of pushing the
    neighbours aside at the growth speed v, part kinetic (~ v^2), part strain:
    doubling v multiplies it by 2 to 6 (2.3 measured at the contact-aware dt).
    'inscribed' places disjoint contact spheres inside the parent's: the split
    only removes the parent's contacts, so it injects nothing (the energy can only
    fall by the parent's own strain energy, ~0 here); 'expand' then regrows them
    into free space only, so it injects nothing either."""
    kw = dict(youngs_modulus=1e9, n=40, settle_time=0.1)
    none = bed.relaxation_energy("none", **kw)
    slow = bed.relaxation_energy("grow", grow_speed=0.5, **kw)
    fast = bed.relaxation_energy("grow", grow_speed=1.0, **kw)
    inscribed = bed.relaxation_energy("inscribed", **kw)
    expand = bed.relaxation_energy("expand", **kw)
    assert none["injected_j"] >= 100 * none["reference_j"]
    assert slow["energy_after_split_j"] == pytest.approx(slow["energy_before_j"], abs=1e-9)
    assert 0 < slow["injected_j"] < 1e-3 * none["injected_j"]
    assert 2.0 <= fast["injected_j"] / slow["injected_j"] <= 6.0
    assert inscribed["energy_after_split_j"] <= inscribed["energy_before_j"] + 1e-12
    assert inscribed["injected_j"] <= 1e-4 * inscribed["energy_before_j"]
    assert inscribed["injected_j"] < 1e-2 * slow["injected_j"]
    # 'expand' regrows only into free space: no more than 'inscribed' injects
    assert expand["energy_after_split_j"] <= expand["energy_before_j"] + 1e-12
    assert expand["injected_j"] <= 1e-4 * expand["energy_before_j"]
    assert expand["injected_j"] < 1e-2 * slow["injected_j"]
    assert slow["kinetic_end_j"] >= 0.5 * slow["energy_end_j"]


def test_an_unbreakable_ball_past_the_speed_bound_leaves_as_product():
    """With set_eject_unbreakable (the crusher's scenes) a ball below the comminution
    limit (strength 0) that passes the speed bound leaves the scene, logged, with its
    exit time; a breakable one still stops the run with the diagnostic."""
    sim = Simulation(domain=([-0.05] * 3, [0.05] * 3), max_radius=R, gravity=NO_GRAVITY,
                     kernel_mode="serial", breakage=Q_CRITERION)
    sim.add_balls([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0]], R / 2, v=[[5.0, 0.0, 0.0], [0.0] * 3],
                  strength=[0.0, 1e9])
    sim.set_speed_bound(1.0)
    sim.set_eject_unbreakable(True)
    sim.run(steps=5)
    b = sim.all_balls()
    assert b["active"].tolist() == [0, 1] and b["exit_time"][0] > 0
    assert len(sim.ejected) == 1 and sim.ejected[0]["ident"] == 0
    assert sim.ejected[0]["speed_m_s"] == pytest.approx(5.0)
    sim.add_balls([[-0.03, 0.0, 0.0]], R / 2, v=[[0.0, 5.0, 0.0]], strength=[1e9])
    with pytest.raises(SimulationError, match="faster than the speed bound"):
        sim.run(steps=5)


def test_a_breakage_cascade_past_max_events_stops_the_run_with_its_count():
    """breakage.max_events: the event that takes the count past the cap raises, after
    the split itself (mass conserved, events logged)."""
    sim = platen_scene(20e6, speed=0.05)
    b = breakage.Breaker(kind="triple", rng=np.random.default_rng(2), relaxation="none",
                         max_events=0)
    mass = sim.balls()["mass"].sum()
    with pytest.raises(SimulationError, match="breakage cascade: 1 breakage events, more than "
                                              "breakage.max_events = 0"):
        sim.run(duration=2e-3, on_breakage=b)
    assert len(b.events) == 1
    assert sim.balls()["mass"].sum() == pytest.approx(mass, rel=1e-14)
