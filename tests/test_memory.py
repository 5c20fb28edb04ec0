"""Relaxation 'memory' (breakage.relaxation: memory): fragments at full size where the
split puts them, and every contact they are born with remembers its birth overlap
delta0 and pushes only beyond it (F = law(max(0, delta - delta0)), delta0 <- min(delta0,
delta), dropped when the contact ends; Forces.remembered)."""
import math

import numpy as np
import pytest

from taichi_crusher import breakage, walls
from taichi_crusher.engine import Q_CRITERION
from taichi_crusher.simulation import Contact, Material, Simulation

R = 0.01
NO_GRAVITY = (0.0, 0.0, 0.0)
E = 1e8


def scene(kind="equal", platens=None, model="linear", beta=0.0):
    sim = Simulation(domain=([-0.05] * 3, [0.05] * 3), walls=platens or [], max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", breakage=Q_CRITERION, memory=True,
                     material=Material(youngs_modulus=E), dt_safety=0.1,
                     contact=Contact(damping_ratio=beta, friction=0.5, model=model))
    breaker = breakage.Breaker(kind=kind, rng=np.random.default_rng(2), relaxation="memory",
                               sigma0_ref=1e12)           # fragments never break again
    return sim, breaker


def split_at_rest(kind="equal", model="linear", beta=0.0):
    """A ball at rest in free space, loaded along z (stress sum set by hand), split."""
    sim, b = scene(kind, model=model, beta=beta)
    sim.add_balls([[0, 0, 0]], R)
    sim.prime()
    sim.engine.state.stress_sum[0] = np.diag([0.0, 0.0, -1.0]).tolist()
    b(sim, np.array([0]))
    sim.prime()
    frag = np.flatnonzero(sim.all_balls()["generation"] == 1)
    return sim, b, frag


def pair_d0(sim, a, b):
    """Stored birth overlap of the pair (a, b): 0 once the pair has left the list."""
    e = sim.engine
    pairs = e.pairs()
    k = np.flatnonzero((pairs[:, 0] == min(a, b)) & (pairs[:, 1] == max(a, b)))
    return float(e.state.nb_d0.to_numpy()[int(e.state.parity[None]), k[0]]) if len(k) else 0.0


@pytest.mark.parametrize("kind", ["triple", "equal"])
def test_a_split_at_rest_injects_no_energy_and_keeps_full_size(kind):
    """Siblings born overlapping (the paper's arrangement, full mass-equivalent radii)
    feel no force: after 5,000 undamped steps their kinetic plus strain energy is
    below 1e-6 of what their birth overlaps would store at the law's stiffness;
    the mass and the volume are the parent's exactly."""
    sim, b, frag = split_at_rest(kind)
    data = sim.all_balls()
    assert np.sum(data["mass"][frag]) == data["mass"][0]
    assert np.sum(data["radius"][frag] ** 3) == pytest.approx(R ** 3, rel=1e-12)
    x, r = data["x"][frag], data["radius"][frag]
    kn = 4 * r * E
    stored = 0.0
    for i in range(len(frag)):
        for j in range(i + 1, len(frag)):
            delta = r[i] + r[j] - np.linalg.norm(x[i] - x[j])
            if delta > 0:
                stored += 0.5 * kn[i] * kn[j] / (kn[i] + kn[j]) * delta ** 2
    assert stored > 0                             # they are born overlapping
    sim.run(steps=5000)
    e = sim.energy()
    assert e["kinetic"] + e["rotational"] + e["strain_pairs"] <= 1e-6 * stored
    assert np.allclose(sim.balls()["radius"], r)


@pytest.mark.parametrize("model", ["linear", "hertz_mindlin"])
def test_pressed_beyond_its_birth_overlap_a_pair_pushes_with_the_laws_force(model):
    """The two halves of an equal split, moved eps closer than they were born: the
    force between them is the law's at overlap eps (linear K eps, Hertz
    4/3 E* sqrt(R*) eps^1.5), to 1e-9."""
    sim, b, frag = split_at_rest("equal", model)
    i, j = frag
    d0 = pair_d0(sim, i, j)
    data = sim.all_balls()
    n = (data["x"][j] - data["x"][i]) / np.linalg.norm(data["x"][j] - data["x"][i])
    eps = 1e-6
    assert d0 == pytest.approx(2 * data["radius"][i] - np.linalg.norm(data["x"][j] - data["x"][i]),
                               rel=1e-12)
    data["x"][j] -= eps * n
    sim.set_balls(data)
    sim.prime()
    f = sim.engine.state.p.f.to_numpy()[i]
    r = data["radius"][i]
    if model == "linear":
        law = 0.5 * 4 * r * E * eps                                     # springs in series
    else:
        from taichi_crusher.contact import hertz_moduli
        estar = hertz_moduli(E, 0.25)[0] / 2
        law = 4 / 3 * estar * math.sqrt(r / 2) * eps ** 1.5
    assert np.linalg.norm(f) == pytest.approx(law, rel=1e-9)
    assert np.dot(f, n) < 0                                           # pushed apart
    assert pair_d0(sim, i, j) == pytest.approx(d0, rel=1e-12)


@pytest.mark.parametrize("model", ["linear", "hertz_mindlin"])
def test_damped_siblings_part_freely_within_their_birth_overlap(model):
    """Within its birth overlap a remembered contact has no spring force and no
    dashpot either (the linear law's dashpot does not depend on the overlap, and once
    held the siblings together): the two halves of an equal split, given opposite
    speeds of 0.01 m/s along their line of centres with a damping ratio of 0.11,
    part at exactly that speed."""
    sim, b, (i, j) = split_at_rest("equal", model, beta=0.11)
    data = sim.all_balls()
    n = (data["x"][j] - data["x"][i]) / np.linalg.norm(data["x"][j] - data["x"][i])
    data["v"][i], data["v"][j] = -0.01 * n, 0.01 * n
    sim.set_balls(data)
    sim.run(steps=200)
    data = sim.all_balls()
    assert 0 < pair_d0(sim, i, j) < 2 * R             # still within their birth overlap
    assert np.dot(data["v"][j] - data["v"][i], n) == pytest.approx(0.02, rel=1e-9)


def test_hertz_siblings_within_their_birth_overlap_hold_no_energy_and_set_no_step():
    """Under Hertz a remembered contact within its birth overlap has zero stiffness:
    the energies are finite (no 0/0 shear term) with no strain energy, and the time
    step is the one the two halves would have just apart (the overlap the law sees
    is what the stiffness modes see), not that of a contact one radius deep."""
    sim, b, (i, j) = split_at_rest("equal", "hertz_mindlin")
    e = sim.energy()
    assert all(math.isfinite(v) for v in e.values())
    assert e["strain_pairs"] == 0.0
    born = sim.critical_dt()
    data = sim.all_balls()
    n = (data["x"][j] - data["x"][i]) / np.linalg.norm(data["x"][j] - data["x"][i])
    gap = 2 * data["radius"][i] - np.linalg.norm(data["x"][j] - data["x"][i])
    data["x"][j] += (gap + 1e-6) * n                   # 1 um apart: a near contact
    sim.set_balls(data)
    sim.prime()
    assert born == pytest.approx(sim.critical_dt(), rel=1e-9)


def test_memory_survives_a_rebuild_and_a_renumbering_and_is_lost_on_parting():
    """The birth overlap is carried by a list rebuild and by sort_balls (a permute),
    as the shear history is; once the siblings part it is gone, and pressed together
    again they push with the full law."""
    sim, b, frag = split_at_rest("equal")
    i, j = frag
    d0 = pair_d0(sim, i, j)
    assert d0 > 0
    sim.engine.state.need_rebuild[None] = 1
    sim.run(steps=1)
    assert pair_d0(sim, i, j) == d0
    ident = sim.all_balls()["ident"]
    order = sim.sort_balls()
    new_of = np.argsort(order)
    sim.prime()
    assert pair_d0(sim, new_of[i], new_of[j]) == d0
    i, j = new_of[i], new_of[j]
    # part them: opposite velocities along the line of centres, until apart
    data = sim.all_balls()
    n = (data["x"][j] - data["x"][i]) / np.linalg.norm(data["x"][j] - data["x"][i])
    data["v"][i], data["v"][j] = -0.01 * n, 0.01 * n
    sim.set_balls(data)
    sim.run(duration=2 * d0 / 0.02)
    data = sim.all_balls()
    assert np.linalg.norm(data["x"][j] - data["x"][i]) > 2 * data["radius"][i]
    assert pair_d0(sim, i, j) == 0.0
    # back together to an overlap eps: the full law, no memory left
    eps = 1e-6
    gap = np.linalg.norm(data["x"][j] - data["x"][i]) - 2 * data["radius"][i]
    data["x"][j] -= (gap + eps) * n
    data["v"][:] = 0.0
    sim.set_balls(data)
    sim.prime()
    f = sim.engine.state.p.f.to_numpy()[i]
    assert np.linalg.norm(f) == pytest.approx(0.5 * 4 * data["radius"][i] * E * eps, rel=1e-6)
    assert sorted(ident) == sorted(sim.all_balls()["ident"])


def test_between_platens_the_load_drops_at_the_split_and_rises_again():
    """A ball crushed between two platens closing at 0.01 m/s each splits into
    fragments at full size; with memory no contact is born carrying load, so the
    platen force falls at the split to below 1 % of the failure load, and rises
    again past 10 % of it once the platens have closed onto the full-size
    fragments (the 60 % piece, 0.84 R, on the minor axis in the xy plane: about
    0.16 R of closing), and not before they reach it."""
    speed = 0.01
    platens = [walls.Plane(name="bottom", point=(0, 0, -R), normal=(0, 0, 1),
                           velocity=(0, 0, speed)),
               walls.Plane(name="top", point=(0, 0, R), normal=(0, 0, -1),
                           velocity=(0, 0, -speed))]
    sim, b = scene("triple", platens=platens, beta=0.11)
    sim.add_balls([[0, 0, 0]], R, strength=[1e6])
    loads = []
    while not b.events and sim.time < 0.05:
        sim.run(steps=200, on_breakage=b)
        loads.append(abs(sim.wall_load("top")[0][2]))
    assert b.events, "the ball must fail"
    peak = max(loads[:-1])
    after = abs(sim.wall_load("top")[0][2])
    assert after < 1e-2 * peak
    frag = sim.balls()
    assert np.sum(frag["radius"] ** 3) == pytest.approx(R ** 3, rel=1e-12)  # full size
    top = max(frag["x"][:, 2] + frag["radius"])             # the fragments' highest point
    t_split = sim.time
    while abs(sim.wall_load("top")[0][2]) < 0.1 * peak and sim.time < t_split + 0.2:
        sim.run(duration=1e-3, on_breakage=b)
    assert abs(sim.wall_load("top")[0][2]) >= 0.1 * peak
    gap_at_split = (R - speed * t_split) - top
    assert speed * (sim.time - t_split) > 0.9 * gap_at_split      # closed onto them first


def test_a_split_in_a_packing_at_rest_injects_no_energy():
    """bed.relaxation_energy with 'memory': a ball of a frictionless, undamped packing
    at rest breaks; the scene is conservative, so the change of total energy is what
    the split injects: below 1e-6 of the strain energy the parent held at failure
    between platens ('none', the same fragments without the memory, injects over
    100x that: test_energy_each_relaxation_injects_into_a_packing)."""
    from taichi_crusher import bed
    e = bed.relaxation_energy("memory", youngs_modulus=1e9, n=40, settle_time=0.1)
    assert e["energy_after_split_j"] <= e["energy_before_j"] + 1e-12
    assert e["injected_j"] <= 1e-6 * e["reference_j"]


@pytest.mark.parametrize("relaxation, switches", [("memory", dict(memory=False)),
                                                  ("expand", dict(memory=True)),
                                                  ("none", dict(memory=True))])
def test_a_breaker_on_a_simulation_built_for_another_relaxation_refuses(relaxation, switches):
    """Breaker's default relaxation is memory and Simulation's default is no memory: a
    handler on a Simulation built without the switches its relaxation needs would act as
    another relaxation (memory without the engine's memory is 'none', energy injected);
    it raises before it splits anything, naming both."""
    sim = Simulation(domain=([-0.05] * 3, [0.05] * 3), walls=[], max_radius=R,
                     gravity=NO_GRAVITY, kernel_mode="serial", breakage=Q_CRITERION,
                     material=Material(youngs_modulus=E), **switches)
    sim.add_balls([[0, 0, 0]], R)
    sim.prime()
    b = breakage.Breaker(relaxation=relaxation, rng=np.random.default_rng(2))
    with pytest.raises(ValueError, match=f"{relaxation!r} needs Simulation"):
        b(sim, np.array([0]))
    assert sim.n == 1 and len(b.events) == 0
