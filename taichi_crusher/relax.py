"""Relaxing the overlaps of new fragments (physics.md §4).

``freeze``: the paper's freeze state. Velocities are recorded and zeroed,
walls stop, gravity is off, the new fragments get density 3e9 kg/m^3 and
kn = ks = 1e3 N/m (against balls and walls), viscous damping is replaced by
local damping 0.9, and the system cycles (simulated time does not advance)
until the fragments' own overlap energy, taken at their real stiffness, is at
most ``energy_tolerance`` x the strain energy their parents held when they
failed (the bar every relaxation is judged by, docs/breakage.md): the freeze
ends relaxed. Then densities, stiffnesses, damping, gravity and wall motion
are restored, unbroken balls get their recorded velocities back and
fragments their parent's.

Departure from the paper, stated: the unbroken balls are held still during the
freeze (mass 1e30 kg), so that the step can follow the soft, heavy fragments
(dt = dt_safety x 2 / omega_max of the frozen contacts, Simulation.critical_dt).
With every ball at 3e9 kg/m^3, as the paper has it, the step is set by the stiff
unbroken balls, about 1,000x shorter than the fragments' own, and the fragments
barely move within any cycle cap (measured: every freeze of the paper case
ended unrelaxed, docs/breakage.md). Held still, the bed cannot relax its own
strain into the fragments either.

A freeze that cannot reach its tolerance, because the fragments have no room
(three spheres of the parent's volume do not fit in its place, and the held
neighbours do not give way), ends ``jammed`` once the overlap energy falls by
less than 1 % over ``stall_cycles``, or at ``max_cycles``; what is left is
released at the real stiffness when it ends. Each freeze returns a FreezeLog.

``none``: fragments start with their full overlaps (for comparison: that
energy is released into the flow).
"""
from dataclasses import dataclass
import math
import time

import numpy as np

FREEZE_DENSITY = 3e9        # kg/m^3 (paper)
FREEZE_STIFFNESS = 1e3      # N/m (paper)
FREEZE_LOCAL_DAMPING = 0.9  # (paper, Itasca 2008)


def fresh_overlaps(sim, fresh):
    """Largest overlap / radius of the balls ``fresh`` with any active ball (numpy)."""
    data = sim.all_balls()
    pairs = sim.neighbour_pairs()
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


HELD_MASS = 1e30            # kg: an unbroken ball during a freeze (held still)


@dataclass
class FreezeLog:
    """One freeze: cycles run, how it ended ('relaxed', 'jammed' or 'cycle cap'),
    the fragments' largest overlap / radius and overlap energy (J, at the real
    stiffness) at its start and end, the target energy, its step and wall time (s)."""
    cycles: int = 0
    end: str = ""
    overlap_start: float = math.nan
    overlap_end: float = math.nan
    energy_start_j: float = math.nan
    energy_end_j: float = math.nan
    target_j: float = math.nan
    dt_s: float = math.nan
    wall_s: float = 0.0


def freeze(sim, fresh, parents_energy, energy_tolerance=1.0, max_cycles=5000, chunk=25,
           stall_cycles=500):
    """Run the freeze state for the new fragments in slots ``fresh`` (all born at
    the current time), whose parents held ``parents_energy`` J of strain energy
    when they failed; returns a FreezeLog.

    Ends relaxed when the fragments' overlap energy at their real stiffness
    (Engine.fresh_contacts) is at most ``energy_tolerance`` x ``parents_energy``,
    jammed when it fell by less than 1 % over the last ``stall_cycles``, or at
    ``max_cycles``.
    """
    started = time.perf_counter()
    now = sim.time
    saved = sim.all_balls()
    frozen = {k: v.copy() for k, v in saved.items()}
    frozen["mass"][:] = HELD_MASS
    frozen["mass"][fresh] = FREEZE_DENSITY * 4.0 / 3.0 * math.pi * frozen["radius"][fresh] ** 3
    frozen["inertia"] = 0.4 * frozen["mass"] * frozen["radius"] ** 2
    for name in ("kn", "ks", "kn_wall", "ks_wall"):
        frozen[name][fresh] = FREEZE_STIFFNESS
    frozen["v"][:] = 0.0
    frozen["w"][:] = 0.0
    birth = float(saved["birth_time"][fresh[0]])
    log = FreezeLog(target_j=energy_tolerance * parents_energy)
    with sim.paused(local_damping=FREEZE_LOCAL_DAMPING):
        sim.set_balls(frozen)
        try:
            sim.prime()              # dt = dt_safety x the frozen contacts' limit
            log.dt_s = sim.dt
            log.overlap_start, log.energy_start_j = sim.fresh_contacts(birth)
            log.overlap_end, log.energy_end_j = log.overlap_start, log.energy_start_j
            history = [log.energy_start_j]
            while log.energy_end_j > log.target_j:
                if log.cycles >= max_cycles:
                    log.end = "cycle cap"
                    break
                back = stall_cycles // chunk
                if len(history) > back and log.energy_end_j > 0.99 * history[-1 - back]:
                    log.end = "jammed"
                    break
                sim.run(steps=chunk)
                log.cycles += chunk
                log.overlap_end, log.energy_end_j = sim.fresh_contacts(birth)
                history.append(log.energy_end_j)
            else:
                log.end = "relaxed"
        finally:
            # restore (also when a check fails mid-freeze, so the tables stay true):
            # positions stay relaxed, everything else as before
            relaxed = sim.all_balls()
            for name in ("mass", "inertia", "kn", "ks", "kn_wall", "ks_wall", "v", "w"):
                relaxed[name] = saved[name]
            left = (saved["active"] == 1) & (relaxed["active"] == 0)
            relaxed["exit_time"][left] = now        # exited during the freeze: now
            sim.set_balls(relaxed)
            log.wall_s = time.perf_counter() - started
    return log
