"""Python-level owner of a scene: adds balls and walls, picks dt and the kernel
mode, runs the engine in chunks that return to Python only on an event.

Example::

    from taichi_crusher import runtime, walls
    from taichi_crusher.simulation import Simulation, Material, Contact
    runtime.init()
    sim = Simulation(domain=([0, 0, 0], [0.1, 0.1, 0.1]), walls=walls.box([0, 0, 0], [0.1] * 3),
                     max_radius=0.005)
    sim.add_balls(x, radius)          # metres
    sim.run(duration=0.01)            # seconds
"""
import contextlib
import dataclasses
import math
import time as wallclock

import numpy as np

from . import runtime
from .ledger import Ledger
from .contact import (HERTZ_BETA_SCALE, HERTZ_MINDLIN, Contact, Material,  # noqa: F401
                      rayleigh_time)
from . import engine as engine_pool
from .state import appended, ball_columns
from .engine import (KERNEL_MODES, OK, PAIR_OVERFLOW, SERIAL_BELOW, THREADS_FROM,  # noqa: F401
                     SimulationError)  # (Material, Contact, SimulationError: public here)

class Simulation(Ledger):
    """A DEM scene: balls in a domain box bounded by walls.

    domain: (lo, hi) corners (m) the ball centres must stay inside;
    walls: wall specs (see :mod:`taichi_crusher.walls`);
    max_radius: largest radius the scene will hold (sets the grid cell);
    dt: time step (s) or None for dt_safety * the critical step;
    kernel_mode: 'auto', 'serial' or 'parallel'; ledger: an energy ledger (ledger.py).
    """

    def __init__(self, domain, walls=(), max_radius=0.014, material=Material(), contact=Contact(),
                 gravity=(0.0, 0.0, -9.81), dt=None, dt_safety=0.2, skin_ratio=0.2,
                 kernel_mode="auto", rotation=True, capacity=256, pair_capacity=None,
                 chunk_steps=2000, breakage=engine_pool.NO_BREAKAGE, local_damping=False,
                 grow=False, memory=False, ledger=False):
        if not runtime.active():
            runtime.init()
        if kernel_mode not in KERNEL_MODES:
            raise ValueError(f"kernel_mode must be auto, serial or parallel, got {kernel_mode!r}")
        if not 0 < dt_safety <= 1:
            raise ValueError(f"dt_safety must be in (0, 1], got {dt_safety}")
        if not max_radius > 0:
            raise ValueError(f"max_radius must be > 0 m, got {max_radius}")
        if dt is not None and not dt > 0:
            raise ValueError(f"dt must be > 0 s, got {dt}")
        self.material = material
        self.contact = contact
        self.requested_dt = dt
        self.dt_safety = float(dt_safety)
        self.kernel_mode = kernel_mode
        self.chunk_steps = int(chunk_steps)
        self.driver_choice = engine_pool.DriverChoice()
        self.max_radius = float(max_radius)
        skin = skin_ratio * max_radius
        lo, hi = (np.asarray(c, float) for c in domain)
        if not np.all(hi > lo):
            raise ValueError(f"domain hi {hi} must exceed lo {lo} in every axis")
        shape = engine_pool.Shape.of(
            capacity, pair_capacity or 8 * capacity, walls, lo, hi, 2.0 * max_radius + skin, skin,
            rotation, local_damping or contact.local_damping > 0, breakage, grow, law=contact.law,
            memory=memory, ledger=ledger)
        self.engine = engine_pool.acquire(self, shape, walls)
        e = self.engine
        e.model.gravity[None] = list(map(float, gravity))
        self.set_damping(contact.damping_ratio, contact.damping_ratio
                         if contact.shear_damping_ratio is None else contact.shear_damping_ratio)
        e.model.mu[None] = contact.friction
        e.model.alpha[None] = contact.local_damping
        e.model.hertz_speed[None] = contact.reference_speed
        self._primed = False
        self._next_ident = 0
        self.ejected = []

    # ------------------------------------------------------------ balls
    @property
    def n(self):
        """Allocated ball slots (active or not)."""
        return int(self.engine.state.n_alloc[None])

    @property
    def time(self):
        return float(self.engine.state.time[None])

    @property
    def steps(self):
        return int(self.engine.state.steps_done[None])

    @property
    def dt(self):
        return float(self.engine.state.dt[None])

    def add_balls(self, x, radius, v=None, w=None, material=None, strength=None, mass=None,
                  generation=None, extra=None, replace=None):
        """Append balls (centres x (n, 3) m, radii (n,) m, optional velocities).

        mass: given masses (kg; default density x volume), so that fragments carry
        exactly their share of the parent's mass. extra: further per-ball columns
        of the store by name (e.g. grow0, relax_until). replace: slots taken out of
        the scene in the same pass (parents replaced by these fragments; they are
        not product). Returns the new slots.
        """
        x = np.atleast_2d(np.asarray(x, float))
        radius = np.broadcast_to(np.asarray(radius, float), (len(x),)).copy()
        if x.shape[1] != 3 or not np.all(np.isfinite(x)):
            raise ValueError("ball centres must be finite (n, 3) coordinates in metres")
        if not np.all(radius > 0):
            raise ValueError("ball radii must be > 0 m")
        if radius.max() > self.max_radius * (1 + 1e-12):
            raise ValueError(f"radius {radius.max()} m exceeds the scene's max_radius "
                             f"{self.max_radius} m")
        mat = material or self.material
        old = self.engine.state.p.to_numpy(self.n)
        if replace is not None:
            old["active"][np.asarray(replace, int)] = 0
        k = len(x)
        new = ball_columns(x, radius, v, w, mass, mat, self.contact.model, strength, generation,
                           self._next_ident)
        for name, values in (extra or {}).items():
            if name not in old or name in new:
                raise ValueError(f"add_balls: {name!r} is not an extra particle column")
            new[name] = np.asarray(values).reshape((k,) + old[name].shape[1:])
        self._next_ident += k
        if replace is None:
            self._bring_in(new)
        merged = appended(old, new)
        total = len(merged["x"])
        if total > self.engine.shape.capacity:
            self._grow(capacity=max(total, 2 * self.engine.shape.capacity))
        self.engine.state.p.from_numpy(merged)
        self.engine.empty_rows(total - k, total)
        self.engine.state.n_alloc[None] = total
        self._primed = False
        return np.arange(total - k, total)

    def sort_balls(self):
        """Renumber the slots in grid-cell order, so that neighbours lie close in memory
        (and each thread's share is a compact region); only the order of the force sums
        changes (round-off). Slots held before no longer name the same balls (idents
        do). Returns the order (new slot k = old slot order[k])."""
        order = self.engine.cell_order()
        self.engine.permute(order)
        return order

    def compact(self):
        """Drop the slots of balls that left the scene (exited or replaced): the active
        balls are renumbered in grid-cell order (sort_balls) and the inactive slots
        freed, with their wall contact history cleared. Slot numbers held before change
        (idents do not). Returns the number of slots freed."""
        self.sort_balls()
        n = self.n
        keep = int(np.sum(self.engine.state.p.active.to_numpy()[:n] == 1))
        if keep < n:
            self.engine.free_slots(keep)
            self._primed = False
        return n - keep

    def balls(self):
        """Active balls as a dict of numpy arrays."""
        data = self.engine.state.p.to_numpy(self.n)
        keep = data["active"] == 1
        return {k: v[keep] for k, v in data.items()}

    # ------------------------------------------------------------ time step
    def critical_dt(self):
        """The stability limit of velocity Verlet, 2 / omega_max (s), for the balls'
        contacts now (the neighbour list must be current: call after a prime;
        Engine.verlet_limit says how it is found)."""
        return self.engine.verlet_limit(self.contact.reference_speed)

    def rayleigh_dt(self):
        """The Rayleigh time step (s) of the smallest active ball (contact.rayleigh_time),
        reported beside critical_dt."""
        r = self.balls()["radius"]
        return rayleigh_time(float(np.min(r)), self.material) if len(r) else math.inf

    def _set_dt(self):
        limit = self.critical_dt()
        if math.isinf(limit) and self.dt > 0:
            return                  # no ball left: keep the step the last ones had
        if self.requested_dt is not None:
            if self.requested_dt > limit:
                raise ValueError(f"numerics.dt = {self.requested_dt:.4g} s exceeds the stability "
                                 f"limit 2 / omega_max = {limit:.4g} s of the balls' contacts")
            self.engine.set_clock(dt=self.requested_dt)
        else:
            self.engine.set_clock(dt=self.dt_safety * limit)

    def all_balls(self):
        """Every allocated slot (active or not: exited and replaced balls keep theirs)
        as a dict of numpy arrays, indexed by slot."""
        return self.engine.state.p.to_numpy(self.n)

    def set_balls(self, data):
        """Load ``all_balls()``-style arrays back (same slots; the next run re-primes)."""
        self.engine.state.p.from_numpy(data)
        self._primed = False

    def checkpoint_state(self):
        """(host state, arrays): everything a run needs to go on exactly as it would have
        (checkpoint.py writes both; restore_state loads them)."""
        e = self.engine
        host = dict(next_ident=self._next_ident, primed=self._primed, ejected=self.ejected,
                    store_n=e.state.p.n, capacity=e.shape.capacity,
                    pair_capacity=e.shape.pair_capacity)
        return host, e.state_arrays()

    def restore_state(self, host, arrays):
        """Load a ``checkpoint_state()`` into this scene, built from the same
        configuration (the engine first grows to the saved capacities)."""
        e = self.engine
        saved = (host["capacity"], host["pair_capacity"])
        if (e.shape.capacity, e.shape.pair_capacity) != saved:
            self._grow(*saved)
        self.engine.load_state_arrays(arrays, host["store_n"])
        self._next_ident = int(host["next_ident"])
        self._primed = bool(host["primed"])
        self.ejected = list(host["ejected"])

    # ------------------------------------------------------------ scene settings
    def set_exit(self, z, radius):
        """Balls whose centre falls below z (m) within ``radius`` (m) of the z axis
        leave the scene (they keep their slot with their exit time); one below z
        farther out is an error (lost)."""
        self.engine.model.exit_z[None] = float(z)
        self.engine.model.exit_r2[None] = float(radius) ** 2

    def set_eject_unbreakable(self, on=True):
        """A ball that cannot break (strength 0) and passes the speed bound leaves as
        product instead of stopping the run (nipped by rigid walls in a gap smaller than
        itself it is squeezed out: docs/breakage.md), its exit time stamped as the exit
        plane does; each is logged in ``ejected`` (Engine.ejected_rows) after the chunk."""
        self.engine.model.eject_unbreakable[None] = int(bool(on))

    def set_speed_bound(self, speed):
        """A ball faster than ``speed`` (m/s) stops the run with an error."""
        self.engine.model.max_speed2[None] = float(speed) ** 2

    def set_gravity(self, g):
        self.engine.model.gravity[None] = list(map(float, g))

    def set_damping(self, normal=None, shear=None, local=None):
        """Critical damping ratios of the dashpots (normal, shear) and the local
        damping coefficient (needs a scene built with local_damping); None: keep.
        Under Hertz-Mindlin the engine keeps the ratios scaled to its secant
        stiffnesses (contact.HERTZ_BETA_SCALE)."""
        e = self.engine
        sn, ss = HERTZ_BETA_SCALE if e.shape.law == HERTZ_MINDLIN else (1.0, 1.0)
        for field, value, scale in ((e.model.beta_n, normal, sn), (e.model.beta_s, shear, ss),
                                    (e.model.alpha, local, 1.0)):
            if value is not None:
                field[None] = float(value) * scale

    def set_regrow(self, on=True):
        """Let inscribed fragments (shrink > 0) regrow into free space (relaxation 'expand')."""
        self.engine.model.regrow[None] = int(bool(on))

    scaled_contacts = property(lambda self: self.engine.shape.grow,
                               doc="True when built with scaled contact radii (grow=True).")
    remembers_overlap = property(lambda self: self.engine.shape.memory,
                                 doc="True when built with birth-overlap memory (memory=True).")

    @property
    def breakage_criterion(self):
        return self.engine.shape.breakage

    @property
    def rebuilds(self):
        """Neighbour-list rebuilds so far."""
        return int(self.engine.state.rebuilds[None])

    def neighbour_pairs(self):
        """Current neighbour-list pairs (i, j), i < j, as a (P, 2) slot array."""
        return self.engine.pairs()

    def contact_count(self):
        """Ball-ball contacts (overlap > 0) now."""
        return int(self.engine.contact_count())

    # ------------------------------------------------------------ ball queries
    def ball_stress(self, slot):
        """Average stress (Pa, 3 x 3, compression positive) of the ball in ``slot``
        from the last force pass, taken for its own size (Engine.stress)."""
        return self.engine.stress_of(int(slot)).to_numpy()

    def stresses(self):
        """ball_stress of every allocated slot, (n, 3, 3)."""
        out = np.zeros((self.n, 3, 3))
        self.engine.stresses(out)
        return out

    def set_stress_sum(self, slot, s):
        """Impose a ball's stress sum sum (x_c - x_p) (x) F (N m, 3 x 3) until the next
        force pass (scenes that split a ball under a chosen load: tests, bed.py)."""
        self.engine.state.stress_sum[int(slot)] = np.asarray(s, float).tolist()

    def contact_radius(self, slot):
        """Radius (m) the ball in ``slot`` had in its contacts in the last force pass."""
        return float(self.engine.contact_radius_of(int(slot)))

    def free_radius(self, slot):
        """Largest sphere (m) about the ball's centre, within its contact sphere, clear
        of every other ball and wall (Engine.free_radius_of)."""
        return float(self.engine.free_radius_of(int(slot)))

    def strain_energy(self, slot):
        """Normal strain energy (J) of the ball's contacts with balls and walls."""
        return float(self.engine.strain_energy_of(int(slot)))

    def fresh_contacts(self, birth):
        """(largest overlap / radius, overlap energy (J) at their real stiffness
        4 R E) of the contacts of the fragments born at time ``birth``."""
        c = self.engine.fresh_contacts(float(birth), self.material.youngs_modulus)
        return float(c.worst_overlap), float(c.energy)

    @contextlib.contextmanager
    def paused(self, local_damping):
        """A pause of the scene's physics in which the host may cycle the balls (a
        relaxation: relax.freeze) with ``run(steps=...)``: walls stop at their
        current pose, gravity and dashpots are off, local damping is
        ``local_damping`` (a scene built with local_damping), breakage is not
        tested, and dt follows the balls' contacts (dt_safety x the limit)
        whatever a fixed dt says. On leaving, the clock (time, step count, dt), wall
        motion and every constant of the engine's Model (gravity, damping, breakage
        tests) are back as they were: the simulated time has not moved."""
        e = self.engine
        saved = dict(time=self.time, steps=self.steps, dt=self.dt, requested=self.requested_dt,
                     model=e.model.values())
        e.walls.frozen_time[None] = saved["time"]
        e.walls.frozen[None] = 1
        self.set_gravity((0.0, 0.0, 0.0))
        self.set_damping(0.0, 0.0, local_damping)
        e.model.check_breakage[None] = 0
        self.requested_dt = None
        self._primed = False
        try:
            yield
        finally:
            e = self.engine                  # may have grown
            e.walls.frozen[None] = 0
            e.set_clock(time=saved["time"], dt=saved["dt"], steps=saved["steps"])
            e.model.set(saved["model"])      # gravity, damping, breakage tests as they were
            self.requested_dt = saved["requested"]
            self._primed = False

    # ------------------------------------------------------------ walls
    def wall_index(self, name):
        return self.engine.walls.index(name)

    def delete_wall(self, name):
        k = self.wall_index(name)
        self.engine.walls.active[k] = 0

    def start_gyration(self, name, t_start, w_ecc=None, w_spin=None):
        """A gyrating wall starts moving at ``t_start`` (s); speeds (rad/s) None: keep."""
        self.engine.walls.set_gyration(self.wall_index(name), w_ecc=w_ecc, w_spin=w_spin,
                                       t_start=t_start)

    def wall_pose(self, name, time, point=(0.0, 0.0, 0.0)):
        """(origin (3,), frame (3, 3): columns are the wall's axes in the world,
        velocity (3,) of the wall's material point at ``point``) at ``time``."""
        s = self.engine.wall_kinematics(self.wall_index(name), float(time),
                                        list(map(float, point)))
        return s.origin.to_numpy(), s.frame.to_numpy(), s.velocity.to_numpy()

    def wall_specs(self):
        """The wall specs of the scene, in index order."""
        return list(self.engine.walls.specs)

    def wall_active(self, name):
        return bool(self.engine.walls.active[self.wall_index(name)])

    def wall_load(self, name):
        """(force, torque, power) the balls exert on / the wall delivers, last evaluation."""
        k = self.wall_index(name)
        w = self.engine.walls
        return w.force[k].to_numpy(), w.torque[k].to_numpy(), float(w.power[k])

    def wall_work(self, name):
        """(work the wall has done on the balls (J), angular impulse of the balls'
        torque on it about its reference point (N m s, 3-vector)), integrated over
        every step since the scene was built."""
        k = self.wall_index(name)
        w = self.engine.walls
        return float(w.work[k]), w.impulse[k].to_numpy()

    # ------------------------------------------------------------ running
    def serial(self):
        """True when this scene runs in the serial-fused mode (auto: by its size, in
        active balls; on a CPU with threads from THREADS_FROM balls the driver measured
        faster, see adaptive())."""
        if self.kernel_mode == "auto":
            e = self.engine
            if e.on_cpu:
                if e.shape.workers == 1 or self.active_count() < THREADS_FROM:
                    return True
                return self.driver_choice.serial
            return self.n < SERIAL_BELOW
        return self.kernel_mode == "serial"

    def adaptive(self):
        """True when the next chunk's driver is chosen by measurement (DriverChoice):
        auto, on a CPU with threaded workers, from THREADS_FROM active balls."""
        e = self.engine
        return (self.kernel_mode == "auto" and e.on_cpu and e.shape.workers > 1
                and self.active_count() >= THREADS_FROM)

    def active_count(self):
        """Balls in the scene (allocated slots less those exited or replaced)."""
        if self.n < THREADS_FROM:           # no fewer active than that: no readback
            return self.n
        return int(np.count_nonzero(self.engine.state.p.active.to_numpy()[:self.n]))

    def prime(self):
        """Build the neighbour list, evaluate forces and set dt (no time passes)."""
        self.engine.prime()
        self._check()
        if self.engine.shape.memory:
            self.engine.state.p.born.fill(0)   # the birth overlaps are stored (Forces.remembered)
        self._set_dt()
        self._primed = True

    def run(self, duration=None, steps=None, on_breakage=None):
        """Advance by ``duration`` seconds or by ``steps`` steps.

        When balls reach their strength the engine stops after that step and
        ``on_breakage(sim, slots)`` replaces them (dt may change), then the run
        goes on; without a handler, reaching a strength is ignored.
        """
        if not self._primed:
            self.prime()
        if (duration is None) == (steps is None):
            raise ValueError("run() needs exactly one of duration or steps")
        t_end = None if duration is None else self.time + duration
        target = None if steps is None else self.steps + steps
        while True:
            if target is not None:
                todo = target - self.steps
            else:
                todo = int(math.ceil((t_end - self.time) / self.dt - 1e-6))
            if todo <= 0:
                return
            todo = min(todo, self.chunk_steps)
            if self.adaptive():
                serial, todo = self.driver_choice.plan(self.engine, todo)
                before, started = self.steps, wallclock.perf_counter()
                self.engine.advance(todo, serial)
                self.driver_choice.done(serial, self.steps - before,
                                        wallclock.perf_counter() - started)
            else:
                self.engine.advance(todo, self.serial())
            self._check()
            if int(self.engine.state.ejected[None]) > len(self.ejected):   # log the new ones
                self.ejected += self.engine.ejected_rows({e["ident"] for e in self.ejected})
            if self.requested_dt is None:
                self._set_dt()      # the contacts have changed: so may the limit
            slots = self.engine.take_broken()
            if len(slots) and on_breakage is not None:   # (and a prime; ledger.py counts it)
                self._replace(on_breakage, slots)

    def _grow(self, capacity=None, pair_capacity=None):
        e = old = self.engine
        shape = dataclasses.replace(
            e.shape, capacity=e.shape.capacity if capacity is None else int(capacity),
            pair_capacity=e.shape.pair_capacity if pair_capacity is None else int(pair_capacity))
        self.engine = engine_pool.acquire(self, shape, e.wall_specs)
        self.engine.copy_from(old)

    def _check(self):
        """Handle the engine status: grow on pair overflow, raise on errors."""
        e = self.engine
        status = int(e.state.status[None])
        if status == OK:
            return
        if status == PAIR_OVERFLOW:
            cur = int(e.state.parity[None])
            needed = int(e.state.row_start[1 - cur, self.n])
            e.state.status[None] = OK
            self._grow(pair_capacity=int(1.5 * needed) + 64)
            if self._primed:
                self.engine.complete_step()
            else:
                self.engine.prime()
            self._check()
            return
        raise SimulationError(f"step {self.steps}, t = {self.time:.6g} s: " + e.stop_text(status))

    def energy(self):
        """Dict of energies (J): kinetic, rotational, gravity, strain_pairs, strain_walls, total."""
        out = {name: float(v) for name, v in self.engine.energies().to_dict().items()}
        out["total"] = float(np.sum(list(out.values())))
        return out
