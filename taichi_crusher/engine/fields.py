"""An engine's Taichi fields in three objects, after Warp's Model / State split:

    Model    the scene's constants the host sets (gravity, damping, friction, exit,
             speed bound, switches a run toggles); no kernel writes them
    State    what the step evolves: the balls (ParticleStore), the contacts (the
             neighbour list in two buffers with each pair's shear history, the wall
             contacts' histories), the clock, the counters, the status, and the last
             force pass's stress sums and broken slots that the breakage pass reads
    Scratch  working space every step writes before it reads (the grid's cells, the
             contact radii and gaps of a force pass, the threaded workers' rows,
             cross slots and barrier), and the static walls near each ball, which
             each list rebuild writes

The three are the rules the host follows: a checkpoint saves Model and State (and the
walls), a grown engine takes over the Model and State's balls, lists, clock and counters,
reset() sets both to a new scene's start; Scratch is never saved, copied or reset. The
kernels reach them as self.model, self.state and self.scratch (Taichi resolves the
attributes when it compiles); step.py's table says what each phase reads and writes.
"""
import numpy as np
import taichi as ti
from taichi.lang.field import Field
from taichi.lang.matrix import MatrixField

from .drivers import SPIN_LIMIT


def fields_of(obj):
    """{name: field} of the Taichi fields held by ``obj`` (a Model, State or Scratch)."""
    return {name: f for name, f in vars(obj).items() if isinstance(f, Field)}


@ti.data_oriented
class Model:
    """The scene's constants (0-d fields, so changing one needs no recompile)."""

    def __init__(self):
        self.gravity = ti.Vector.field(3, float, ())
        self.beta_n = ti.field(float, ())       # normal critical damping ratio
        self.beta_s = ti.field(float, ())       # shear critical damping ratio
        self.mu = ti.field(float, ())           # ball-ball friction
        self.alpha = ti.field(float, ())        # local damping coefficient
        # Hertz: the impact speed (m/s) whose overlap the time step's stiffness
        # modes assume for a contact that is not yet that deep (Simulation.critical_dt)
        self.hertz_speed = ti.field(float, ())
        self.exit_z = ti.field(float, ())       # balls whose centre falls below leave (m)
        self.exit_r2 = ti.field(float, ())      # ... if within this squared radius of the z axis
        self.max_speed2 = ti.field(float, ())   # squared speed bound (m^2/s^2): TOO_FAST
        # 1: a ball of strength 0 (unbreakable) past the speed bound leaves (exit time
        # stamped, counted in ejected) instead of stopping the run
        # (Simulation.set_eject_unbreakable)
        self.eject_unbreakable = ti.field(ti.i32, ())
        # relaxation 'expand': 1 lets inscribed fragments (shrink > 0) regrow into the
        # free space around them
        self.regrow = ti.field(ti.i32, ())
        self.check_breakage = ti.field(ti.i32, ())   # 0 during a freeze
        self.spin_limit = ti.field(ti.i32, ())       # spins after which a barrier gives up

    def defaults(self):
        """A new scene's constants: gravity down, no damping or friction, no exit, no
        speed bound, breakage checked."""
        for f in fields_of(self).values():
            if not isinstance(f, MatrixField):
                f[None] = 0
        self.gravity[None] = [0.0, 0.0, -9.81]
        self.exit_z[None] = -np.inf
        self.max_speed2[None] = np.inf
        self.check_breakage[None] = 1
        self.spin_limit[None] = SPIN_LIMIT

    def values(self):
        """{name: value} of every constant (a vector as a list)."""
        return {name: f[None].to_numpy().tolist() if isinstance(f, MatrixField) else f[None]
                for name, f in fields_of(self).items()}

    def set(self, values):
        """Set the constants named in ``values`` (a values() dict)."""
        for name, value in values.items():
            getattr(self, name)[None] = value


#: the energy ledger's totals (State, engines built with ``ledger``): what the contacts'
#: dashpots, their sliding and the local damping dissipated, what breakages took out of
#: the balls' kinetic and strain energy, what the balls carried out through the exit (or
#: ejected: kinetic and gravity energy), and what the host's new balls brought in
LEDGER = ("lost_dashpot", "lost_friction", "lost_local", "lost_breakage", "carried_out",
          "brought_in")


@ti.data_oriented
class State:
    """What the step evolves, for an engine of this shape (shape.py)."""

    #: the scalars a grown engine takes over; the list's parity is set by its copy, a
    #: rebuild is asked for, and the status and broken slots are the stop that the host
    #: handles before it grows the engine
    CARRIED = ("n_alloc", "time", "epoch_time", "epoch_step", "dt", "steps_done", "rebuilds",
               "exited", "ejected")

    def __init__(self, shape, n_walls, p):
        """p: the balls' ParticleStore of shape.capacity slots (Engine makes it first)."""
        c, nwall, memory = shape.capacity, max(n_walls, 1), shape.memory
        nb = c if shape.breakage else 1
        self.p = p
        self.wall_fs = ti.Vector.field(3, float, (c, nwall))
        # birth overlap of each contact (memory: a ball's with each wall, each listed pair's)
        self.wall_d0 = ti.field(float, (c if memory else 1, nwall))
        # the CSR half neighbour list, two buffers (parity: the current one), with each
        # pair's shear force and (memory) birth overlap
        self.row_start = ti.field(ti.i32, (2, c + 1))
        self.nb_j = ti.field(ti.i32, (2, shape.pair_capacity))
        self.nb_fs = ti.Vector.field(3, float, (2, shape.pair_capacity))
        self.nb_d0 = ti.field(float, (2, shape.pair_capacity if memory else 1))
        self.parity = ti.field(ti.i32, ())
        self.need_rebuild = ti.field(ti.i32, ())
        self.rebuilds = ti.field(ti.i32, ())
        self.n_alloc = ti.field(ti.i32, ())
        # the clock: time = epoch_time + (steps_done - epoch_step) dt, one product per
        # step instead of a running sum (which drifts: in f32 at dt = 3.7e-8 s a sum
        # ran 61 % fast by 0.6 s and stopped at 1 s); the host moves the epoch
        # whenever it changes dt or the time (set_clock)
        self.time = ti.field(float, ())
        self.dt = ti.field(float, ())
        self.epoch_time = ti.field(float, ())
        self.epoch_step = ti.field(ti.i64, ())
        self.steps_done = ti.field(ti.i64, ())
        self.status = ti.field(ti.i32, ())
        self.bad_ball = ti.field(ti.i32, ())
        self.exited = ti.field(ti.i32, ())      # balls that left through the exit
        self.ejected = ti.field(ti.i32, ())     # unbreakable balls ejected past the speed bound
        # the last force pass's results, which the breakage pass reads (breakage only)
        self.stress_sum = ti.Matrix.field(3, 3, float, nb)   # sum (x_c - x_p) (x) F (N m)
        self.max_force = ti.field(float, nb)                 # largest contact force (N)
        self.broken_count = ti.field(ti.i32, ())
        self.broken = ti.field(ti.i32, nb)                   # slots that reached their strength
        if shape.ledger:   # the energy ledger (J since the scene's start); made only when on
            for name in LEDGER:
                setattr(self, name, ti.field(float, ()))
            self.CARRIED = State.CARRIED + LEDGER

    def start(self):
        """A new scene's start: every scalar 0 (no balls, no steps, time 0, status OK), a
        list rebuild asked for (the balls' arrays and lists are the engine's to empty)."""
        for f in fields_of(self).values():
            if f.shape == ():
                f[None] = 0
        self.need_rebuild[None] = 1


@ti.data_oriented
class Scratch:
    """Working space a step writes before it reads, for an engine of this shape with
    n_walls walls and a grid of n_cells cells."""

    def __init__(self, shape, n_walls, n_cells):
        c, nw, nwall = shape.capacity, shape.workers, max(n_walls, 1)
        ncross = shape.pair_capacity if nw > 1 else 1
        # the dense grid's counting sort
        self.cell_count = ti.field(ti.i32, n_cells)
        self.cell_start = ti.field(ti.i32, n_cells + 1)
        self.cell_items = ti.field(ti.i32, c)
        # grow: each ball's contact radius in this force pass (set by the wall loop, read
        # by the pair loop, so a neighbour's growth is evaluated once, not per pair) and
        # its smallest gap (room to regrow into)
        self.rc = ti.field(float, c if shape.grow else 1)
        self.gap = ti.field(float, c if shape.grow else 1)
        # threaded workers (advance_threads)
        self.bar_count = ti.field(ti.i32, ())     # arrivals at the current barrier
        self.bar_gen = ti.field(ti.i32, ())       # barriers completed
        self.disp_part = ti.field(float, nw)      # each worker's largest squared displacement
        # each worker's row of what the balls exert on each wall (finish_once sums them)
        self.acc_force = ti.Vector.field(3, float, (nw, nwall))
        self.acc_torque = ti.Vector.field(3, float, (nw, nwall))   # about the wall's reference
        self.acc_power = ti.field(float, (nw, nwall))               # force . wall velocity (W)
        self.cross_end = ti.field(ti.i32, nw)     # end of each worker's cross slots
        # shares of contacts whose two balls belong to different workers
        self.cross_j = ti.field(ti.i32, ncross)
        self.cross_fc = ti.Vector.field(3, float, ncross)
        self.cross_arm = ti.Vector.field(3, float, ncross)
        if shape.ledger:   # each worker's row of a step's dashpot and friction losses (J)
            self.acc_loss = ti.field(float, (nw, 2))
        # each ball's static walls within reach (grid.py: a bit per wall), written at each
        # list rebuild (and after a checkpoint is loaded), read by every force pass
        self.wall_near = ti.field(ti.i32, c)
