"""The Engine: one scene's Taichi fields at a fixed capacity, and the mixins that
work on them (one job each):

    grid.py         dense-grid broadphase, Verlet neighbour list (CSR, two buffers)
    forces.py       gravity, wall and pair contacts, ball stress, breakage criterion
    step.py         THE step: its phases in order, run by every driver
    drivers.py      serial / threaded / parallel-task drivers of the step
    diagnostics.py  energies, stresses, stiffness modes, fragment queries
    host.py         clock, reset, renumbering, copying into a grown engine

Growing past the capacity takes a larger engine and copies the state over
(Host.copy_from); its kernels compile for the new fields. pool.py reuses
engines of one shape.
"""
import numpy as np
import taichi as ti

from ..state import ParticleStore
from ..walls import WallSet
from .diagnostics import Diagnostics
from .drivers import SPIN_LIMIT, Drivers
from .forces import Forces
from .grid import Grid
from .host import Host
from .step import Step

MAX_CELLS_PER_BALL, MIN_CELL_CAP = 64, 1 << 18   # grid size cap (cells per ball slot, floor)


@ti.data_oriented
class Engine(Grid, Forces, Step, Drivers, Diagnostics, Host):
    """Fields and kernels for one scene.

    shape: what the compiled kernels depend on (shape.py: capacity, pair capacity, the
    walls' rows, domain, grid, skin, switches, workers, contact law, memory); walls: the
    wall specs, of that shape.
    """

    def __init__(self, shape, walls):
        if WallSet.shape_of(walls) != shape.walls:
            raise ValueError(f"walls of shape {WallSet.shape_of(walls)} for an engine of "
                             f"shape {shape.walls}")
        self.shape = shape
        self.capacity = shape.capacity
        self.pair_capacity = shape.pair_capacity
        self.wall_specs = list(walls)
        self.domain_lo = shape.domain_lo
        self.domain_hi = shape.domain_hi
        self.skin = shape.skin
        # A dense grid over a large domain with small balls would hold more cells
        # than balls by orders of magnitude; coarser cells stay correct (any cell
        # >= 2 r_max + skin is), so cap the count.
        extent = np.subtract(self.domain_hi, self.domain_lo)
        max_cells = max(MAX_CELLS_PER_BALL * self.capacity, MIN_CELL_CAP)
        self.cell_size = max(shape.cell_size, float(np.cbrt(np.prod(extent) / max_cells)))
        self.rotation = shape.rotation
        self.local_damping = shape.local_damping
        self.breakage = shape.breakage
        self.grow = shape.grow
        self.law = shape.law
        self.memory = shape.memory
        dims = np.maximum(np.ceil((np.subtract(self.domain_hi, self.domain_lo)) / self.cell_size), 1).astype(int)
        self.dims = tuple(int(d) for d in dims)
        self.n_cells = int(np.prod(dims))

        c = self.capacity
        self.p = ParticleStore(c)
        self.walls = WallSet(self.wall_specs)
        self.n_walls = self.walls.count
        self.wall_fs = ti.Vector.field(3, float, (c, max(self.n_walls, 1)))
        # birth overlap of each contact (memory: a ball's with each wall, each listed pair's)
        self.wall_d0 = ti.field(float, (c if self.memory else 1, max(self.n_walls, 1)))

        # scalars the host sets (0-d fields, so changing them needs no recompile)
        self.n_alloc = ti.field(ti.i32, ())
        self.time = ti.field(float, ())
        self.dt = ti.field(float, ())
        # the clock: time = epoch_time + (steps_done - epoch_step) dt, one product per
        # step instead of a running sum (which drifts: in f32 at dt = 3.7e-8 s a sum
        # ran 61 % fast by 0.6 s and stopped at 1 s); the host moves the epoch
        # whenever it changes dt or the time (set_clock)
        self.epoch_time = ti.field(float, ())
        self.epoch_step = ti.field(ti.i64, ())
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
        self.exited = ti.field(ti.i32, ())      # balls that left through the exit
        self.max_speed2 = ti.field(float, ())   # squared speed bound (m^2/s^2): TOO_FAST
        # 1: a ball of strength 0 (unbreakable) past the speed bound leaves (exit time
        # stamped, counted in ejected) instead of stopping the run (Simulation.set_eject_unbreakable)
        self.eject_unbreakable = ti.field(ti.i32, ())
        self.ejected = ti.field(ti.i32, ())
        # breakage: stress sums, candidates (only used when compiled with a criterion)
        nb = c if self.breakage else 1
        # contact radius of each ball in this force pass (grow: set by the wall loop,
        # read by the pair loop, so a neighbour's growth is evaluated once, not per pair)
        self.rc = ti.field(float, c if self.grow else 1)
        # relaxation 'expand': 1 lets inscribed fragments (shrink > 0) regrow into the
        # free space around them; gap: each ball's smallest gap in this force pass
        self.regrow = ti.field(ti.i32, ())
        self.gap = ti.field(float, c if self.grow else 1)
        self.stress_sum = ti.Matrix.field(3, 3, float, nb)   # sum (x_c - x_p) (x) F (N m)
        self.max_force = ti.field(float, nb)                 # largest contact force (N)
        self.check_breakage = ti.field(ti.i32, ())           # 0 during a freeze
        self.broken_count = ti.field(ti.i32, ())
        self.broken = ti.field(ti.i32, nb)                   # slots that reached their strength
        # bookkeeping
        self.status = ti.field(ti.i32, ())
        self.bad_ball = ti.field(ti.i32, ())
        self.steps_done = ti.field(ti.i64, ())
        self.need_rebuild = ti.field(ti.i32, ())
        self.rebuilds = ti.field(ti.i32, ())
        self.parity = ti.field(ti.i32, ())
        # threaded workers (advance_threads): one per CPU thread of the runtime
        self.n_workers = shape.workers
        self.on_cpu = ti.lang.impl.current_cfg().arch == ti.cpu
        nw, ncross = self.n_workers, self.pair_capacity if self.n_workers > 1 else 1
        self.bar_count = ti.field(ti.i32, ())     # arrivals at the current barrier
        self.bar_gen = ti.field(ti.i32, ())       # barriers completed
        self.spin_limit = ti.field(ti.i32, ())    # spins after which a barrier gives up
        self.disp_part = ti.field(float, nw)      # each worker's largest squared displacement
        # each worker's row of what the balls exert on each wall (finish_once sums them)
        nwall = max(self.n_walls, 1)
        self.acc_force = ti.Vector.field(3, float, (nw, nwall))
        self.acc_torque = ti.Vector.field(3, float, (nw, nwall))   # about the wall's reference
        self.acc_power = ti.field(float, (nw, nwall))               # force . wall velocity (W)
        self.cross_end = ti.field(ti.i32, nw)     # end of each worker's cross slots
        # shares of contacts whose two balls belong to different workers
        self.cross_j = ti.field(ti.i32, ncross)
        self.cross_fc = ti.Vector.field(3, float, ncross)
        self.cross_arm = ti.Vector.field(3, float, ncross)

        # dense grid (counting sort)
        self.cell_count = ti.field(ti.i32, self.n_cells)
        self.cell_start = ti.field(ti.i32, self.n_cells + 1)
        self.cell_items = ti.field(ti.i32, c)
        # CSR half neighbour list, two buffers
        self.row_start = ti.field(ti.i32, (2, c + 1))
        self.nb_j = ti.field(ti.i32, (2, self.pair_capacity))
        self.nb_fs = ti.Vector.field(3, float, (2, self.pair_capacity))
        self.nb_d0 = ti.field(float, (2, self.pair_capacity if self.memory else 1))

        self.gravity[None] = [0.0, 0.0, -9.81]
        self.need_rebuild[None] = 1
        self.exit_z[None] = -np.inf
        self.max_speed2[None] = np.inf
        self.check_breakage[None] = 1
        self.spin_limit[None] = SPIN_LIMIT
