"""A stress scene: a bed of balls in a box crushed by a descending platen.

Used to check breakage at scale (events, growth of the ball count, exact mass
balance) away from the crusher's geometry: balls placed at random in a box
(seeded), gravity on, the top wall (the platen) moving down at a constant
speed; the run stops at ``max_events`` breakage events, ``max_balls`` balls,
when the platen has travelled ``max_strain`` of the column height, or at
``max_time``. The column (base ``box`` x ``box``) is as tall as placing the
balls loosely needs; the platen first compacts them, then crushes.
"""
import math
import time as wallclock

import numpy as np

from . import breakage, feed, walls
from .simulation import Contact, Material, Simulation


def crush_bed(n=300, d_range=(0.010, 0.016), box=0.1, youngs_modulus=1e8, platen_speed=0.5,
              sigma0_ref=1e6, d0=0.028, b=-1.1, m=2.65, d_min=0.002, split="triple",
              relaxation="grow", grow_speed=0.5, seed=1, max_events=None, max_balls=None,
              max_strain=0.85, max_time=5.0, report_every=0.005, progress=None,
              kernel_mode="auto", solids=0.25):
    """Run the bed; returns a dict of what happened (counts, masses, timings).

    ``first_step_breaks``: events whose parent was itself born less than 1.5
    steps before (a fragment breaking from its birth overlap alone).
    """
    started = wallclock.time()
    rng = np.random.default_rng(seed)
    d = feed.uniform_diameters(n, d_range[0], d_range[1], rng)
    # a column tall enough to place the balls loosely (``solids`` volume fraction)
    height = max(box, float(np.sum(math.pi / 6 * d ** 3)) / (solids * box * box))
    x = feed.place_in_box(d, [0.0, 0.0, 0.0], [box, box, height], rng)
    wall_list = [w for w in walls.box([0.0] * 3, [box, box, height]) if w.name != "zhi"]
    wall_list.append(walls.Plane(name="platen", point=(0.0, 0.0, height),
                                 normal=(0.0, 0.0, -1.0), velocity=(0.0, 0.0, -platen_speed)))
    margin = 2 * d_range[1]
    sim = Simulation(domain=([-margin] * 3, [box + margin, box + margin, height + margin]),
                     walls=wall_list,
                     max_radius=d_range[1] / 2, material=Material(youngs_modulus=youngs_modulus),
                     contact=Contact(), capacity=max(8 * n, 4096), kernel_mode=kernel_mode,
                     **breakage.engine_switches(relaxation))
    breaker = breakage.Breaker(kind=split, sigma0_ref=sigma0_ref, d0=d0, b=b, m=m, d_min=d_min,
                               relaxation=relaxation, grow_speed=grow_speed,
                               rng=np.random.default_rng(seed + 1))
    sim.add_balls(x, d / 2, strength=breaker.strengths(d))
    feed_mass = float(np.sum(sim.balls()["mass"]))
    t_end = min(max_time, max_strain * height / platen_speed)
    stop = "time limit"
    dts = []
    while sim.time < t_end - 1e-12:
        sim.run(duration=min(report_every, t_end - sim.time), on_breakage=breaker)
        dts.append(sim.dt)
        balls = len(sim.balls()["mass"])
        if progress:
            progress(f"t = {sim.time:.4f} s  balls {balls}  events {len(breaker.events)}")
        if max_events is not None and len(breaker.events) >= max_events:
            stop = "max_events"
            break
        if max_balls is not None and balls >= max_balls:
            stop = "max_balls"
            break
    else:
        stop = "platen travel" if t_end < max_time else "time limit"
    final = sim.balls()
    born = {}
    for ev in breaker.events:
        for ident in ev["fragment_ids"].split():
            born[int(ident)] = ev["time_s"]
    dt_min = min(dts) if dts else sim.dt
    first_step = sum(1 for ev in breaker.events
                     if ev["parent_id"] in born and ev["time_s"] - born[ev["parent_id"]]
                     < 1.5 * dt_min)
    mass = float(np.sum(final["mass"]))
    return dict(stop_reason=stop, feed_balls=n, balls=len(final["mass"]),
                events=len(breaker.events), feed_mass_kg=feed_mass, final_mass_kg=mass,
                mass_error=(mass - feed_mass) / feed_mass, first_step_breaks=first_step,
                smallest_d_mm=2e3 * float(np.min(final["radius"])), time_s=sim.time,
                steps=sim.steps, dt_s=sim.dt, freezes=breaker.freezes,
                freeze_cycles=breaker.freeze_cycles, freezes_unrelaxed=breaker.freezes_unrelaxed,
                wall_time_s=wallclock.time() - started, generations=int(np.max(final["generation"])))


def relaxation_energy(relaxation, youngs_modulus=70e9, n=60, d_range=(0.012, 0.018), box=0.05,
                      grow_speed=0.5, split="triple", seed=1, settle_time=0.15, after=0.01):
    """Energy a relaxation method injects when one ball breaks inside a packing.

    The scene is conservative, so what changes the energy is the breakage alone:
    ``n`` frictionless balls settle in a closed box (dashpots on, gravity on),
    gravity is switched off and the bed comes to rest (dashpots on), then the
    dashpots are switched off. The ball nearest the bed's centre is split (its
    stress set to a compression along z, fragments unbreakable) with
    ``relaxation``, and the bed runs for the relaxation (a grow fragment's
    relax_until) plus ``after`` seconds. With no dashpots, no friction and no
    gravity the total energy (kinetic + rotational + strain) is conserved by
    the integrator to ~1e-4 relative (tests/test_engine.py), so
    ``injected_j`` = total energy at the end - total energy before the split is
    what the split and its relaxation added (the parent's own strain energy is
    ~0 in a bed at rest). 'none' injects the overlap energy of fragments placed
    inside their parent, 'freeze' the overlaps it leaves at the real stiffness
    (its own kinetic energy is discarded), 'grow' the work of growing fragments
    against their neighbours. ``reference_j`` sets a scale: the strain energy the
    parent held when it failed between platens (two wall contacts, force
    sigma0(d) d^2 with Table 4's sigma0 at the parent's size, the 37 %
    survival strength; physics.md §3).
    """
    rng = np.random.default_rng(seed)
    d = feed.uniform_diameters(n, d_range[0], d_range[1], rng)
    height = float(np.sum(math.pi / 6 * d ** 3)) / (0.3 * box * box)
    x = feed.place_in_box(d, [0.0, 0.0, 0.0], [box, box, height], rng)
    margin = 2 * d_range[1]
    sim = Simulation(domain=([-margin] * 3, [box + margin, box + margin, height + margin]),
                     walls=walls.box([0.0] * 3, [box, box, height], friction=0.0),
                     max_radius=d_range[1] / 2, material=Material(youngs_modulus=youngs_modulus),
                     contact=Contact(damping_ratio=0.5, friction=0.0), capacity=4 * n,
                     kernel_mode="serial", **breakage.engine_switches(relaxation))
    breaker = breakage.Breaker(kind=split, relaxation=relaxation, grow_speed=grow_speed,
                               sigma0_ref=1e15, rng=np.random.default_rng(seed + 1))
    sim.add_balls(x, d / 2)                      # strength 0: nothing breaks by itself
    sim.run(duration=settle_time)
    sim.set_gravity((0.0, 0.0, 0.0))
    sim.run(duration=settle_time / 3)
    sim.set_damping(normal=0.0, shear=0.0)
    sim.prime()
    e0 = sim.energy()
    balls = sim.balls()
    centre = balls["x"].mean(axis=0)
    slot = int(np.argmin(np.linalg.norm(balls["x"] - centre, axis=1)))
    r = float(balls["radius"][slot])
    sim.set_stress_sum(slot, np.diag([0.0, 0.0, -1.0]))
    breaker(sim, np.array([slot]))
    sim.prime()
    e_split = sim.energy()
    relax_end = float(np.max(sim.balls()["relax_until"])) if relaxation == "grow" else sim.time
    sim.run(duration=max(relax_end - sim.time, 0.0) + after)
    e_end = sim.energy()
    parent_d = 2 * r
    table4 = breakage.Breaker().params       # the default (Table 4) strengths
    force = breakage.size_scaled_sigma0(parent_d, table4["sigma0_ref"], table4["d0"],
                                        table4["b"]) * parent_d ** 2
    k_ball = 4.0 * r * youngs_modulus        # series with a 1e13 N/m wall: ~ the ball's own
    return dict(relaxation=relaxation, youngs_modulus_gpa=youngs_modulus / 1e9, balls=n,
                parent_d_mm=1e3 * parent_d, energy_before_j=e0["total"],
                energy_after_split_j=e_split["total"], energy_end_j=e_end["total"],
                injected_j=e_end["total"] - e0["total"],
                kinetic_end_j=e_end["kinetic"] + e_end["rotational"],
                reference_j=force ** 2 / k_ball,
                freeze_cycles=breaker.freeze_cycles, steps=sim.steps, dt_s=sim.dt)
