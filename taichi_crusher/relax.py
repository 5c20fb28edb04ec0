"""Relaxing the overlaps of new fragments (physics.md §4).

``freeze``: the paper's freeze state. Velocities are recorded and zeroed,
walls stop, gravity is off, every ball's density becomes 3e9 kg/m^3, the new
fragments get kn = ks = 1e3 N/m (against balls and walls), viscous damping is
replaced by local damping 0.9, and the system cycles (with the dt those masses
and stiffnesses allow; simulated time does not advance) until the largest
overlap of a new fragment is below ``tolerance`` x its radius, or the kinetic
energy has died out (past its peak, below ``energy_tolerance`` x the strain
energy at the start: the paper's "until the artificial energy ... is released and
dissipated"), or ``max_cycles`` pass. Then densities, stiffnesses, damping,
gravity and wall motion are restored, unbroken balls get their recorded
velocities back and fragments their parent's.

What it cannot do (measured, docs/breakage.md): three fragments of the
parent's volume do not fit in the parent's place, so in a jammed bed the soft
(1e3 N/m) fragments cannot push their stiff neighbours away, and while the
bed's own strain relaxes its balls move into the soft fragments. The freeze
then ends with overlaps of about the radius (``freezes_unrelaxed``), and
restoring the real stiffness releases them explosively: in the crusher,
fragments leave at tens of m/s and the run stops. Use relaxation 'grow'
there; 'freeze' stays for comparison with the paper and for loose scenes.

Bound: local damping only removes energy and the freeze's kinetic energy is
thrown away (velocities are reset to the recorded ones), so what the fragments
carry out of it is the strain energy of the overlaps left, at the real
stiffness: at most 1/2 K_real (tolerance r)^2 per contact when the overlap
tolerance was met.

``none``: fragments start with their full overlaps (for comparison: that
energy is released into the flow).
"""
import math

import numpy as np

FREEZE_DENSITY = 3e9        # kg/m^3 (paper)
FREEZE_STIFFNESS = 1e3      # N/m (paper)
FREEZE_LOCAL_DAMPING = 0.9  # (paper, Itasca 2008)


def fresh_overlaps(sim, fresh):
    """Largest overlap / radius of the balls ``fresh`` with any active ball (numpy)."""
    data = sim.engine.p.to_numpy(sim.n)
    pairs = sim.engine.pairs()
    if len(pairs) == 0:
        return 0.0
    mark = np.zeros(sim.n, bool)
    mark[fresh] = True
    sel = (mark[pairs[:, 0]] | mark[pairs[:, 1]]) & (data["active"][pairs[:, 0]] == 1) & \
        (data["active"][pairs[:, 1]] == 1)
    p = pairs[sel]
    if len(p) == 0:
        return 0.0
    x, r = data["x"], data["radius"]
    overlap = r[p[:, 0]] + r[p[:, 1]] - np.linalg.norm(x[p[:, 0]] - x[p[:, 1]], axis=1)
    return float(np.max(np.maximum(overlap, 0.0) / np.minimum(r[p[:, 0]], r[p[:, 1]])))


def freeze(sim, fresh, tolerance=0.01, max_cycles=5000, chunk=25, dt_safety=0.2,
           energy_tolerance=1e-4, min_cycles=100):
    """Run the freeze state for the new fragments in slots ``fresh`` (all born at
    the current time); returns (cycles, largest overlap / radius left).

    Ends when that overlap is below ``tolerance``, or (after ``min_cycles``) when
    the kinetic energy, past its peak (below half of it), has fallen below
    ``energy_tolerance`` x the strain energy at the start (nothing moves any
    more: the fragments are jammed), or at ``max_cycles``. Without the peak the
    energy rule fired at 100 cycles before the fragments had moved (with every
    ball at 3e9 kg/m^3 the step is set by the stiff unbroken balls;
    bed.relaxation_energy at E = 70 GPa: the freeze left the full overlap
    energy). With it they still do not relax there within the 5,000-cycle cap
    (docs/performance.md). The rule is a heuristic: any burst of motion that
    dies down (unbroken balls springing back as gravity and wall loads go)
    also passes it.
    """
    e = sim.engine
    saved = e.p.to_numpy(sim.n)
    scalars = dict(time=sim.time, steps=int(e.steps_done[None]),
                   gravity=e.gravity[None].to_numpy(), beta_n=float(e.beta_n[None]),
                   beta_s=float(e.beta_s[None]), alpha=float(e.alpha[None]))
    frozen = {k: v.copy() for k, v in saved.items()}
    volume = 4.0 / 3.0 * math.pi * frozen["radius"] ** 3
    frozen["mass"] = FREEZE_DENSITY * volume
    frozen["inertia"] = 0.4 * frozen["mass"] * frozen["radius"] ** 2
    for name in ("kn", "ks", "kn_wall", "ks_wall"):
        frozen[name][fresh] = FREEZE_STIFFNESS
    frozen["v"][:] = 0.0
    frozen["w"][:] = 0.0
    e.p.from_numpy(frozen)
    e.walls.frozen_time[None] = scalars["time"]
    e.walls.frozen[None] = 1
    e.gravity[None] = [0.0, 0.0, 0.0]
    e.beta_n[None] = 0.0
    e.beta_s[None] = 0.0
    e.alpha[None] = FREEZE_LOCAL_DAMPING
    e.check_breakage[None] = 0
    act = frozen["active"] == 1
    stiffest = np.maximum.reduce([frozen[k] for k in ("kn", "ks", "kn_wall", "ks_wall")])
    e.set_clock(dt=dt_safety * float(np.min(np.sqrt(frozen["mass"][act] / stiffest[act]))))
    cycles, residual = 0, float("nan")
    try:
        sim._primed = False          # a pair overflow in prime() grows the engine and re-primes
        e.prime()
        sim._check()
        birth = float(saved["birth_time"][fresh[0]])
        residual = sim.engine.max_fresh_overlap(birth)
        start = sim.energy()
        strain0 = start["strain_pairs"] + start["strain_walls"]
        peak = 0.0
        while cycles < max_cycles and residual > tolerance:
            e = sim.engine           # may have grown
            e.advance(chunk, sim.serial())
            sim._check()
            cycles += chunk
            residual = sim.engine.max_fresh_overlap(birth)
            if cycles >= min_cycles:
                now = sim.energy()
                ke = now["kinetic"] + now["rotational"]
                peak = max(peak, ke)
                if ke <= energy_tolerance * strain0 and ke < 0.5 * peak:
                    break
    finally:
        # restore (also when a check fails mid-freeze, so the tables stay true):
        # positions stay relaxed, everything else as before
        e = sim.engine
        relaxed = e.p.to_numpy(sim.n)
        for name in ("mass", "inertia", "kn", "ks", "kn_wall", "ks_wall", "v", "w"):
            relaxed[name] = saved[name]
        e.p.from_numpy(relaxed)
        e.walls.frozen[None] = 0
        e.set_clock(time=scalars["time"], steps=scalars["steps"])
        e.gravity[None] = scalars["gravity"].tolist()
        e.beta_n[None] = scalars["beta_n"]
        e.beta_s[None] = scalars["beta_s"]
        e.alpha[None] = scalars["alpha"]
        e.check_breakage[None] = 1
        sim._primed = False
    return cycles, residual
