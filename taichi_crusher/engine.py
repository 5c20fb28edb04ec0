"""The DEM engine: fields, neighbour list, contact forces and time stepping.

One :class:`Engine` owns the Taichi fields of one scene at a fixed capacity;
growing past it takes a larger engine and copies the state over
(:meth:`Engine.copy_from`); its kernels compile for the new fields. Engines are
pooled by shape (:func:`acquire`), so scenes of the same shape in one process
reuse compiled kernels.

Step (velocity Verlet, Allen & Tildesley 1987, as in most DEM codes):

1. kick + drift, for every active ball: v += dt/2 F/m, w += dt/2 T/I, x += v dt;
2. rebuild the neighbour list if some ball moved more than half the skin
   since the last build (dense-grid counting sort, Verlet list);
3. forces at the new positions with the half-step velocities (dashpots and
   the shear-spring increment v_t dt): gravity, walls, ball pairs, then
   local (Cundall) damping F_k -= alpha |F_k| sign(v_k) where enabled;
4. kick: v += dt/2 F/m, w += dt/2 T/I.

Three ways to run steps (``advance``), the same per-ball physics functions in each:

* ``advance_serial``: many steps in one launch on one thread (no atomics,
  bitwise reproducible); best for small scenes, where starting a parallel task
  (tens of microseconds here) costs more than a whole step.
* ``advance_threads`` (CPU, 2+ threads): one launch, one worker per CPU thread,
  each owning a contiguous range of slots and running the steps for its own
  balls between spin barriers; it writes only its own balls (no atomic sums):
  a contact whose partner belongs to a later worker leaves the partner's share
  in a cross slot that the partner's owner adds after the pair pass.
  Deterministic for a given thread count; agrees with serial to round-off.
* ``advance_parallel``: each phase of the step a parallel task over all balls
  with atomic sums (the GPU path; on the CPU slower than serial).

Slot order matters for speed: ``Simulation.sort_balls`` renumbers the slots in
grid-cell order (:meth:`Engine.permute`), so that neighbours lie close in memory
and each worker's range is a compact region with few cross contacts.

Neighbour list: half list (j > i) in CSR form, two buffers selected by a
parity flag. A rebuild counts rows into the spare buffer, checks the pair
capacity (on overflow it stops with the current list intact, the host grows
the engine and finishes the pending step), fills rows carrying each pair's
shear-spring history over from the old buffer, then flips the parity.
"""
import weakref

import numpy as np
import taichi as ti
from taichi.lang.util import to_numpy_type

from .breakage import Q_OVER_SIGMA
from .contact import dashpot, linear_law, series
from .state import ParticleStore
from .walls import WallSet

OK, PAIR_OVERFLOW, OUT_OF_DOMAIN, NON_FINITE, ESCAPED, TOO_FAST, STALLED = 0, 1, 2, 3, 4, 5, 6
STEP, PRIME, COMPLETE = 0, 1, 2   # cycle modes
NO_BREAKAGE, Q_CRITERION, FORCE_CRITERION = 0, 1, 2   # breakage criteria (compiled in)
#: 0-d fields a grown engine takes over (the list state is rebuilt, not copied)
CARRIED_SCALARS = ("n_alloc", "time", "epoch_time", "epoch_step", "dt", "beta_n", "beta_s", "mu",
                   "alpha", "steps_done", "rebuilds", "exit_z", "exit_r2", "exited",
                   "check_breakage", "max_speed2", "regrow")
MAX_CELLS_PER_BALL, MIN_CELL_CAP = 64, 1 << 18   # grid size cap (cells per ball slot, floor)
STATUS_TEXT = {OK: "ok", PAIR_OVERFLOW: "neighbour pair capacity exceeded",
               OUT_OF_DOMAIN: "ball left the simulation domain",
               NON_FINITE: "non-finite position or velocity",
               ESCAPED: "ball fell below the exit plane outside the discharge opening (lost)",
               TOO_FAST: "ball faster than the speed bound ({bound:.4g} m/s, "
                         "numerics.max_speed_m_s) (an energy blow-up: check dt, stiffness "
                         "and the relaxation of fragment overlaps; or a bound below the "
                         "flow's speeds)",
               STALLED: "parallel workers did not all run at once (a spin barrier gave up: "
                        "the CPU threads are busy or fewer than numerics.threads; use "
                        "numerics.kernel_mode: serial)"}
#: Taichi (1.7, CPU) runs a range-for as one contiguous chunk of iterations per thread,
#: of at least 512 (its IR: max(ceil(n / threads), 512)); a loop of n_workers x
#: THREAD_CHUNK iterations, THREAD_CHUNK >= that floor, thus gives each worker a chunk
#: of its own, started on its own thread. (Were the floor ever larger, workers would
#: share a chunk and the first barrier would give up with STALLED: an error, not a hang.)
THREAD_CHUNK = 4096
#: Spins (atomic reads, ~10 ns each) after which a barrier gives up (status STALLED).
SPIN_LIMIT = 1 << 30


@ti.data_oriented
class Engine:
    """Fields and kernels for one scene.

    capacity: ball slots; pair_capacity: neighbour pairs; walls: list of wall
    specs; domain_lo/hi: box (m) that every ball centre must stay in;
    cell_size: grid cell edge (>= 2 max radius + skin, m); skin: Verlet skin (m);
    rotation, local_damping, breakage, grow: structural switches compiled in
    or out (grow: the 'grow' relaxation, see contact_radius).
    """

    def __init__(self, capacity, pair_capacity, walls, domain_lo, domain_hi, cell_size, skin,
                 rotation=True, local_damping=False, breakage=NO_BREAKAGE, grow=False,
                 workers=None):
        self.capacity = int(capacity)
        self.pair_capacity = int(pair_capacity)
        self.wall_specs = list(walls)
        self.domain_lo = tuple(float(v) for v in domain_lo)
        self.domain_hi = tuple(float(v) for v in domain_hi)
        self.skin = float(skin)
        # A dense grid over a large domain with small balls would hold more cells
        # than balls by orders of magnitude; coarser cells stay correct (any cell
        # >= 2 r_max + skin is), so cap the count.
        extent = np.subtract(self.domain_hi, self.domain_lo)
        max_cells = max(MAX_CELLS_PER_BALL * self.capacity, MIN_CELL_CAP)
        self.cell_size = max(float(cell_size), float(np.cbrt(np.prod(extent) / max_cells)))
        self.rotation = bool(rotation)
        self.local_damping = bool(local_damping)
        self.breakage = int(breakage)
        self.grow = bool(grow)
        dims = np.maximum(np.ceil((np.subtract(self.domain_hi, self.domain_lo)) / self.cell_size), 1).astype(int)
        self.dims = tuple(int(d) for d in dims)
        self.n_cells = int(np.prod(dims))

        c = self.capacity
        self.p = ParticleStore(c)
        self.walls = WallSet(self.wall_specs)
        self.n_walls = self.walls.count
        self.wall_fs = ti.Vector.field(3, float, (c, max(self.n_walls, 1)))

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
        self.exit_z = ti.field(float, ())       # balls whose centre falls below leave (m)
        self.exit_r2 = ti.field(float, ())      # ... if within this squared radius of the z axis
        self.exited = ti.field(ti.i32, ())      # balls that left through the exit
        self.max_speed2 = ti.field(float, ())   # squared speed bound (m^2/s^2): TOO_FAST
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
        self.max_disp2 = ti.field(float, ())
        self.rebuilds = ti.field(ti.i32, ())
        self.parity = ti.field(ti.i32, ())
        # threaded workers (advance_threads): one per CPU thread of the runtime
        self.n_workers = default_workers() if workers is None else int(workers)
        self.on_cpu = ti.lang.impl.current_cfg().arch == ti.cpu
        nw, ncross = self.n_workers, self.pair_capacity if self.n_workers > 1 else 1
        self.bar_count = ti.field(ti.i32, ())     # arrivals at the current barrier
        self.bar_gen = ti.field(ti.i32, ())       # barriers completed
        self.spin_limit = ti.field(ti.i32, ())    # spins after which a barrier gives up
        self.disp_part = ti.field(float, nw)      # each worker's largest squared displacement
        self.wall_acc = ti.Vector.field(7, float, (nw, max(self.n_walls, 1)))  # force, torque, power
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

        self.gravity[None] = [0.0, 0.0, -9.81]
        self.need_rebuild[None] = 1
        self.exit_z[None] = -np.inf
        self.max_speed2[None] = np.inf
        self.check_breakage[None] = 1
        self.spin_limit[None] = SPIN_LIMIT

    # ------------------------------------------------------------------ grid
    @ti.func
    def cell_of(self, x):
        lo = ti.Vector(self.domain_lo)
        ix = ti.cast(ti.floor((x - lo) / self.cell_size), ti.i32)
        for d in ti.static(range(3)):
            ix[d] = ti.math.clamp(ix[d], 0, self.dims[d] - 1)
        return ix

    @ti.func
    def cell_id(self, ix):
        return (ix[0] * self.dims[1] + ix[1]) * self.dims[2] + ix[2]

    @ti.func
    def build_grid(self):
        """Counting sort of active balls into cells (serial: call inside a serial scope)."""
        for cidx in range(self.n_cells):
            self.cell_count[cidx] = 0
        n = self.n_alloc[None]
        for i in range(n):
            if self.p.active[i]:
                cid = self.cell_id(self.cell_of(self.p.x[i]))
                self.cell_count[cid] = self.cell_count[cid] + 1   # plain: one thread builds
        running = 0
        for cidx in range(self.n_cells):
            self.cell_start[cidx] = running
            running += self.cell_count[cidx]
            self.cell_count[cidx] = 0
        self.cell_start[self.n_cells] = running
        for i in range(n):
            if self.p.active[i]:
                cid = self.cell_id(self.cell_of(self.p.x[i]))
                self.cell_items[self.cell_start[cid] + self.cell_count[cid]] = i
                self.cell_count[cid] = self.cell_count[cid] + 1   # plain: one thread builds

    @ti.func
    def scan_row(self, i, fill: ti.template(), new, old):
        """Visit neighbours j > i within r_i + r_j + skin; count them or fill row i."""
        xi = self.p.x[i]
        ri = self.p.radius[i]
        base = self.cell_of(xi)
        count = 0
        k = self.row_start[new, i]
        for o in range(27):
            nb = base + ti.Vector([o // 9 - 1, (o // 3) % 3 - 1, o % 3 - 1])
            inside = 1
            for d in ti.static(range(3)):
                if nb[d] < 0 or nb[d] >= self.dims[d]:
                    inside = 0
            if inside:
                cid = self.cell_id(nb)
                for s in range(self.cell_start[cid], self.cell_start[cid + 1]):
                    j = self.cell_items[s]
                    if j > i:
                        cut = ri + self.p.radius[j] + self.skin
                        if (self.p.x[j] - xi).norm_sqr() < cut * cut:
                            if ti.static(fill):
                                self.nb_j[new, k] = j
                                fs = ti.Vector([0.0, 0.0, 0.0])
                                for m in range(self.row_start[old, i], self.row_start[old, i + 1]):
                                    if self.nb_j[old, m] == j:
                                        fs = self.nb_fs[old, m]
                                self.nb_fs[new, k] = fs
                                k += 1
                            else:
                                count += 1
        return count

    @ti.func
    def count_row(self, i, new, old):
        """Rebuild step 1, per row: the pair count of row i into row_start[new, i + 1]."""
        count = 0
        if self.p.active[i]:
            count = self.scan_row(i, False, new, old)
        self.row_start[new, i + 1] = count

    @ti.func
    def sum_row_starts(self, new, n):
        """Rebuild step 2 (serial): row counts -> row starts; PAIR_OVERFLOW if the
        pairs exceed the capacity (the current list stays intact)."""
        self.row_start[new, 0] = 0
        for i in range(n):
            self.row_start[new, i + 1] = self.row_start[new, i + 1] + self.row_start[new, i]
        if self.row_start[new, n] > self.pair_capacity:
            self.status[None] = PAIR_OVERFLOW

    @ti.func
    def fill_row(self, i, new, old):
        """Rebuild step 3, per row: the pairs of row i with their history; x_build."""
        if self.p.active[i]:
            self.scan_row(i, True, new, old)
        self.p.x_build[i] = self.p.x[i]

    @ti.func
    def flip_list(self, new):
        """Rebuild step 4 (serial): the new buffer becomes the current list."""
        self.parity[None] = new
        self.need_rebuild[None] = 0
        self.rebuilds[None] += 1

    @ti.func
    def rebuild_phases(self):
        """Rebuild the Verlet list if flagged (grid already built)."""
        n = self.n_alloc[None]
        old = self.parity[None]
        new = 1 - old
        for i in range(n):
            if self.status[None] == OK and self.need_rebuild[None]:
                self.count_row(i, new, old)
        # top-level statements: one serial task (a parallel loop of 1 costs tens of us)
        if self.status[None] == OK and self.need_rebuild[None]:
            self.sum_row_starts(new, n)
        for i in range(n):
            if self.status[None] == OK and self.need_rebuild[None]:
                self.fill_row(i, new, old)
        # top-level statements: one serial task (a parallel loop of 1 costs tens of us)
        if self.status[None] == OK and self.need_rebuild[None]:
            self.flip_list(new)

    # ------------------------------------------------------------------ motion
    @ti.func
    def clock(self, step):
        """Simulated time after ``step`` steps (the epoch's time plus whole steps of dt)."""
        return self.epoch_time[None] + ti.cast(step - self.epoch_step[None], float) * self.dt[None]

    def set_clock(self, time=None, dt=None, steps=None):
        """Set the time, the step and / or the step count from the host; starts a new epoch."""
        if time is not None:
            self.time[None] = time
        if dt is not None:
            self.dt[None] = dt
        if steps is not None:
            self.steps_done[None] = steps
        self.epoch_time[None] = self.time[None]
        self.epoch_step[None] = self.steps_done[None]

    @ti.func
    def kick(self, i, h):
        # plain read-modify-write (no atomics): ball i belongs to one thread
        self.p.v[i] = self.p.v[i] + h * self.p.f[i] / self.p.mass[i]
        if ti.static(self.rotation):
            self.p.w[i] = self.p.w[i] + h * self.p.t[i] / self.p.inertia[i]

    @ti.func
    def kick_drift_ball(self, i, dt, time):
        """Kick and drift active ball i over the step from ``time``; checks it
        (domain, speed bound, exit). Returns its squared displacement since the
        last list build."""
        self.kick(i, 0.5 * dt)
        self.p.x[i] = self.p.x[i] + dt * self.p.v[i]
        x = self.p.x[i]
        out = 0
        for d in ti.static(range(3)):
            if not (x[d] >= self.domain_lo[d] and x[d] <= self.domain_hi[d]):
                out = 1
        if out:
            code = OUT_OF_DOMAIN
            if ti.math.isnan(x).any() or ti.math.isinf(x).any():
                code = NON_FINITE
            self.status[None] = code
            self.bad_ball[None] = i
        elif self.p.v[i].norm_sqr() > self.max_speed2[None]:
            self.status[None] = TOO_FAST
            self.bad_ball[None] = i
        elif x[2] < self.exit_z[None]:
            if x[0] * x[0] + x[1] * x[1] < self.exit_r2[None]:
                self.p.active[i] = 0
                self.p.exit_time[i] = time + dt
                ti.atomic_add(self.exited[None], 1)
            else:
                self.status[None] = ESCAPED
                self.bad_ball[None] = i
        return (x - self.p.x_build[i]).norm_sqr()

    @ti.func
    def kick_drift_phase(self, dt):
        n = self.n_alloc[None]
        time = self.time[None]
        for i in range(n):
            if self.status[None] == OK and self.p.active[i]:
                ti.atomic_max(self.max_disp2[None], self.kick_drift_ball(i, dt, time))
        # top-level statements: one serial task (a parallel loop of 1 costs tens of us)
        if self.status[None] == OK:
            self.time[None] = self.clock(self.steps_done[None] + 1)
            if self.max_disp2[None] > 0.25 * self.skin * self.skin:
                self.need_rebuild[None] = 1
            self.max_disp2[None] = 0.0
            if self.need_rebuild[None]:
                self.build_grid()

    # ------------------------------------------------------------------ forces
    @ti.func
    def wall_forces(self, i, dt_inc, time, threaded: ti.template(), tid):
        """Gravity and wall contacts of ball i at ``time`` (sets f, t of ball i).

        The walls' totals go to walls.force/torque/power, or with ``threaded``
        to worker ``tid``'s row of wall_acc (summed once all workers are done).
        """
        m = self.p.mass[i]
        xi = self.p.x[i]
        ri = self.contact_radius(i, time)
        expanding = 0
        if ti.static(self.grow):
            self.rc[i] = ri
            self.gap[i] = self.p.radius[i] - ri      # room it may regrow by, at most
            expanding = self.regrow[None] and self.p.shrink[i] > 0.0
        f = m * self.gravity[None]
        tq = ti.Vector([0.0, 0.0, 0.0])
        stress = ti.Matrix.zero(float, 3, 3)
        fmax = 0.0
        for k in range(self.n_walls):
            touching = 0
            if ti.static(self.grow):
                if expanding and self.walls.active[k]:
                    near, _n, gdist, _p = self.walls.closest(k, xi, self.p.radius[i], time)
                    if near:
                        self.gap[i] = ti.min(self.gap[i], gdist - ri)
            if self.walls.active[k]:
                hit, nrm, dist, wp = self.walls.closest(k, xi, ri, time)
                if hit:
                    touching = 1
                    delta = ri - dist
                    xc = xi + (ri - 0.5 * delta) * nrm
                    vwall = self.walls.point_velocity(k, xc, time)
                    vball = self.p.v[i] + self.p.w[i].cross(xc - xi)
                    kn = series(self.p.kn_wall[i], self.walls.kn[k])
                    ks = series(self.p.ks_wall[i], self.walls.ks[k])
                    fc, fs, slide = linear_law(nrm, delta, vwall - vball, kn, ks,
                                               dashpot(self.beta_n[None], m, kn),
                                               dashpot(self.beta_s[None], m, ks),
                                               self.walls.mu[k], self.wall_fs[i, k], dt_inc)
                    self.wall_fs[i, k] = fs
                    f += fc
                    tq += (xc - xi).cross(fc)
                    if ti.static(self.breakage):
                        stress += (xc - xi).outer_product(fc)
                        fmax = ti.max(fmax, fc.norm())
                    arm = xc - self.walls.reference(k, time)
                    if ti.static(threaded):   # plain stores: only worker tid writes its row
                        tw = arm.cross(fc)
                        self.wall_acc[tid, k] = self.wall_acc[tid, k] + ti.Vector(
                            [-fc[0], -fc[1], -fc[2], -tw[0], -tw[1], -tw[2], fc.dot(vwall)])
                    else:
                        self.walls.force[k] -= fc
                        self.walls.torque[k] -= arm.cross(fc)
                        self.walls.power[k] += fc.dot(vwall)
            if not touching:
                self.wall_fs[i, k] = ti.Vector([0.0, 0.0, 0.0])
        self.p.f[i] = f
        self.p.t[i] = tq
        if ti.static(self.breakage):
            self.stress_sum[i] = stress
            self.max_force[i] = fmax

    @ti.func
    def contact_radius(self, i, time):
        """Radius ball i has in its contacts: its radius (the mass-equivalent one),
        except, when the engine is compiled with scaled contacts (``grow``), for a
        fragment of relaxation 'inscribed', whose contact sphere is (1 - shrink) x
        its radius for good, and one still growing into place (relaxation 'grow',
        physics.md §4), whose contact radius grows linearly from grow0 x that at its
        birth_time to all of it at relax_until. Its mass is the full fragment's
        from birth."""
        r = self.p.radius[i]
        if ti.static(self.grow):
            r *= 1.0 - self.p.shrink[i]
            t = time
            t1 = self.p.relax_until[i]
            if t < t1:
                g0 = self.p.grow0[i]
                r *= 1.0 - (1.0 - g0) * (t1 - t) / (t1 - self.p.birth_time[i])
        return r

    @ti.func
    def pass_radius(self, i):
        """contact_radius(i) as the wall loop of this force pass stored it."""
        r = self.p.radius[i]
        if ti.static(self.grow):
            r = self.rc[i]
        return r

    @ti.func
    def pair_forces(self, i, dt_inc, cur, threaded: ti.template(), hi, c):
        """Contacts of the pairs (i, j > i) in row i of list buffer ``cur``: adds to both balls.

        threaded: row i belongs to a worker that owns balls up to ``hi`` (excl.);
        a partner j >= hi belongs to a later worker, so its share (force on i,
        lever arm from j) goes to cross slot c, c + 1, ... for its owner to
        gather. Returns the next free cross slot.
        """
        xi = self.p.x[i]
        ri = self.pass_radius(i)
        mi = self.p.mass[i]
        fi = ti.Vector([0.0, 0.0, 0.0])
        ti_ = ti.Vector([0.0, 0.0, 0.0])
        si = ti.Matrix.zero(float, 3, 3)
        fmi = 0.0
        for kk in range(self.row_start[cur, i], self.row_start[cur, i + 1]):
            j = self.nb_j[cur, kk]
            d = self.p.x[j] - xi
            dist2 = d.norm_sqr()
            rsum = ri + self.pass_radius(j)
            if ti.static(self.grow):
                if self.regrow[None] and self.p.active[j] and \
                        (self.p.shrink[i] > 0.0 or self.p.shrink[j] > 0.0):
                    gap = ti.sqrt(dist2) - rsum          # order-free: atomic min is exact
                    ti.atomic_min(self.gap[i], gap)
                    ti.atomic_min(self.gap[j], gap)
            fs_new = ti.Vector([0.0, 0.0, 0.0])
            fc = ti.Vector([0.0, 0.0, 0.0])
            arm_j = ti.Vector([0.0, 0.0, 0.0])
            if self.p.active[j] and dist2 < rsum * rsum:
                dist = ti.sqrt(dist2)
                nrm = d / dist
                delta = rsum - dist
                xc = xi + (ri - 0.5 * delta) * nrm
                arm_j = xc - self.p.x[j]
                vi = self.p.v[i] + self.p.w[i].cross(xc - xi)
                vj = self.p.v[j] + self.p.w[j].cross(arm_j)
                mj = self.p.mass[j]
                mc = mi * mj / (mi + mj)
                kn = series(self.p.kn[i], self.p.kn[j])
                ks = series(self.p.ks[i], self.p.ks[j])
                fc, fs, slide = linear_law(nrm, delta, vj - vi, kn, ks,
                                           dashpot(self.beta_n[None], mc, kn),
                                           dashpot(self.beta_s[None], mc, ks),
                                           self.mu[None], self.nb_fs[cur, kk], dt_inc)
                fs_new = fs
                fi += fc
                ti_ += (xc - xi).cross(fc)
                if ti.static(self.breakage):
                    si += (xc - xi).outer_product(fc)
                    fmi = ti.max(fmi, fc.norm())
                if ti.static(not threaded):
                    self.apply_share(j, fc, arm_j, False)
                elif j < hi:
                    self.apply_share(j, fc, arm_j, True)
            if ti.static(threaded):
                if j >= hi:
                    self.cross_j[c] = j
                    self.cross_fc[c] = fc
                    self.cross_arm[c] = arm_j
                    c += 1
            self.nb_fs[cur, kk] = fs_new
        if ti.static(threaded):   # the worker owns ball i: plain read-modify-write
            self.p.f[i] = self.p.f[i] + fi
            if ti.static(self.rotation):
                self.p.t[i] = self.p.t[i] + ti_
            if ti.static(self.breakage):
                self.stress_sum[i] = self.stress_sum[i] + si
                self.max_force[i] = ti.max(self.max_force[i], fmi)
        else:                     # atomic in parallel tasks (demoted in serial code)
            self.p.f[i] += fi
            if ti.static(self.rotation):
                self.p.t[i] += ti_
            if ti.static(self.breakage):
                self.stress_sum[i] += si
                ti.atomic_max(self.max_force[i], fmi)
        return c

    @ti.func
    def apply_share(self, j, fc, arm_j, plain: ti.template()):
        """Ball j's share of a contact whose force on its partner is fc (lever arm
        from j): plain read-modify-write when one worker owns j, else atomic."""
        if ti.static(plain):
            self.p.f[j] = self.p.f[j] - fc
            if ti.static(self.rotation):
                self.p.t[j] = self.p.t[j] - arm_j.cross(fc)
            if ti.static(self.breakage):
                self.stress_sum[j] = self.stress_sum[j] - arm_j.outer_product(fc)
                self.max_force[j] = ti.max(self.max_force[j], fc.norm())
        else:
            self.p.f[j] -= fc
            if ti.static(self.rotation):
                self.p.t[j] -= arm_j.cross(fc)
            if ti.static(self.breakage):
                self.stress_sum[j] -= arm_j.outer_product(fc)
                ti.atomic_max(self.max_force[j], fc.norm())

    @ti.func
    def stress(self, i):
        """Average stress of ball i from its last force pass (compression positive),
        sigma = -(1/V) sym(sum_c (x_c - x_p) (x) F_c), taken for the ball's own size:
        volume from its radius and lever arms scaled from its contact radius to it,
        so a ball whose contact sphere is smaller (a growing or inscribed fragment)
        under a platen load F reads q = 0.9003 F / d^2 with its own d, whatever its
        contact radius (the arms are radial: x_c - x_p = (r_c - delta/2) n)."""
        r = self.p.radius[i]
        arm = 1.0
        if ti.static(self.grow):
            arm = r / self.rc[i]
        S = self.stress_sum[i]
        return -(S + S.transpose()) * (0.5 * arm / (4.0 / 3.0 * ti.math.pi * r ** 3))

    @ti.kernel
    def stress_of(self, i: ti.i32) -> ti.types.matrix(3, 3, float):
        """stress(i) for the host (the breakage pass reads it for the balls that broke)."""
        return self.stress(i)

    @ti.kernel
    def stresses(self, out: ti.types.ndarray()):
        """stress(i) of every allocated slot into out (n, 3, 3) (snapshots)."""
        for i in range(self.n_alloc[None]):
            sigma = self.stress(i)
            for a in ti.static(range(3)):
                for b in ti.static(range(3)):
                    out[i, a, b] = sigma[a, b]

    @ti.kernel
    def contact_radius_of(self, i: ti.i32) -> float:
        """Contact radius of ball i in its last force pass (the host's view of it)."""
        return self.pass_radius(i)

    @ti.kernel
    def free_radius_of(self, i: ti.i32) -> float:
        """Radius of the largest sphere about ball i's centre, at most its contact
        radius, that overlaps no other active ball's contact sphere and no wall, from
        the current neighbour list (a ball not listed lies beyond i's full radius):
        the room a split's fragments may take without inheriting an overlap."""
        xi = self.p.x[i]
        free = self.pass_radius(i)
        cur = self.parity[None]
        for a in range(self.n_alloc[None]):
            for kk in range(self.row_start[cur, a], self.row_start[cur, a + 1]):
                b = self.nb_j[cur, kk]
                j = -1
                if a == i:
                    j = b
                elif b == i:
                    j = a
                if j >= 0 and self.p.active[j]:
                    ti.atomic_min(free, (self.p.x[j] - xi).norm() - self.pass_radius(j))
        time = self.time[None]
        ti.loop_config(serialize=True)
        for k in range(self.n_walls):
            if self.walls.active[k]:
                hit, _n, dist, _p = self.walls.closest(k, xi, free, time)
                if hit:
                    free = ti.min(free, dist)
        return free

    @ti.func
    def reaches_strength(self, i):
        """Criterion of ball i: q >= 0.9 sigma_s, or max contact force >= sigma_s d^2."""
        hit = 0
        if ti.static(self.breakage == Q_CRITERION):
            sigma = self.stress(i)
            dev = sigma - sigma.trace() / 3.0 * ti.Matrix.identity(float, 3)
            q = ti.sqrt((dev * dev).sum() / 3.0)
            hit = q >= Q_OVER_SIGMA * self.p.strength[i]
        if ti.static(self.breakage == FORCE_CRITERION):
            d = 2.0 * self.p.radius[i]
            hit = self.max_force[i] >= self.p.strength[i] * d * d
        return hit

    @ti.func
    def force_phases(self, dt_inc, kick):
        """Forces at the current state, then (if ``kick``) the closing half kick."""
        n = self.n_alloc[None]
        time = self.time[None]
        cur = self.parity[None]
        if self.status[None] == OK:   # serial task
            self.walls.cache_poses(time)
            for k in range(self.n_walls):
                if self.status[None] == OK:
                    self.walls.force[k] = ti.Vector([0.0, 0.0, 0.0])
                    self.walls.torque[k] = ti.Vector([0.0, 0.0, 0.0])
                    self.walls.power[k] = 0.0
        for i in range(n):
            if self.status[None] == OK and self.p.active[i]:
                self.wall_forces(i, dt_inc, time, False, 0)
        for i in range(n):
            if self.status[None] == OK and self.p.active[i]:
                self.pair_forces(i, dt_inc, cur, False, n, 0)
        for i in range(n):
            if self.status[None] == OK and self.p.active[i]:
                self.finish_ball(i, kick)
        # top-level statements: one serial task (a parallel loop of 1 costs tens of us)
        if self.status[None] == OK and kick:
            self.steps_done[None] += 1
            self.integrate_wall_loads()

    @ti.func
    def integrate_wall_loads(self):
        """Work and angular impulse of every wall over the step just taken (serial).

        The force pass of a step evaluates the contacts at the new positions with
        the wall's velocity at the step's end; power x dt is the work over that
        step (a rectangle rule: exact for a wall at constant force), so the sum
        over steps is the wall's work, not a sample of its instantaneous power."""
        dt = self.dt[None]
        for k in range(self.n_walls):
            self.walls.work[k] += self.walls.power[k] * dt
            self.walls.impulse[k] += self.walls.torque[k] * dt

    @ti.func
    def finish_ball(self, i, kick):
        """Local damping, the closing half kick (if ``kick``), the breakage test of ball i."""
        if ti.static(self.local_damping):
            a = self.alpha[None]
            f = self.p.f[i]
            v = self.p.v[i]
            tq = self.p.t[i]
            w = self.p.w[i]
            for d in ti.static(range(3)):
                f[d] -= a * ti.abs(f[d]) * ti.math.sign(v[d])
                tq[d] -= a * ti.abs(tq[d]) * ti.math.sign(w[d])
            self.p.f[i] = f
            self.p.t[i] = tq
        if kick:
            self.kick(i, 0.5 * self.dt[None])
        if ti.static(self.grow):
            if kick and self.regrow[None] and self.p.shrink[i] > 0.0:
                # regrow into half the smallest gap (a neighbour may grow into the
                # other half): no new overlap, so no energy is injected
                r = self.p.radius[i]
                rc = ti.min(r, self.rc[i] + 0.5 * ti.max(self.gap[i], 0.0))
                self.p.shrink[i] = ti.max(1.0 - rc / r, 0.0)
        if ti.static(self.breakage):
            if self.check_breakage[None] and self.p.strength[i] > 0.0:
                if self.reaches_strength(i):
                    slot = ti.atomic_add(self.broken_count[None], 1)
                    self.broken[slot] = i

    @ti.func
    def cycle(self, mode):
        """One cycle: a full step (STEP), or from the list rebuild on (PRIME: no
        spring loading and no kick; COMPLETE: finish a step stopped by a pair overflow)."""
        dt = self.dt[None]
        if mode == STEP:
            self.kick_drift_phase(dt)
        else:
            if self.status[None] == OK:   # serial task
                self.need_rebuild[None] = 1
                self.build_grid()
        self.rebuild_phases()
        self.force_phases(0.0 if mode == PRIME else dt, mode != PRIME)

    # ------------------------------------------------------------------ kernels
    @ti.kernel
    def advance_serial(self, nsteps: ti.i32, mode: ti.i32):
        """``nsteps`` cycles in one launch on one thread (stops early on a status).

        Also serves PRIME and COMPLETE (nsteps = 1), serially so that serial runs
        stay bitwise reproducible.
        """
        ti.loop_config(serialize=True)
        for _ in range(nsteps):
            if self.status[None] == OK and self.broken_count[None] == 0:
                self.cycle(mode)

    @ti.kernel
    def parallel_kick_drift(self) -> ti.i32:
        """Step part 1 in parallel tasks; returns 1 when the list must be rebuilt."""
        self.kick_drift_phase(self.dt[None])
        return self.need_rebuild[None] * (self.status[None] == OK)

    @ti.kernel
    def parallel_rebuild(self):
        """Step part 2 (only launched when needed: each parallel task costs tens of us)."""
        self.rebuild_phases()

    @ti.kernel
    def parallel_forces(self) -> ti.i32:
        """Step part 3: forces and the closing half kick; returns 1 on a stop event."""
        self.force_phases(self.dt[None], True)
        return (self.status[None] != OK) + (self.broken_count[None] > 0)

    def advance_parallel(self, nsteps):
        """``nsteps`` steps, each phase a parallel task (atomic sums: the GPU path)."""
        for _ in range(nsteps):
            if self.parallel_kick_drift():
                self.parallel_rebuild()
            if self.parallel_forces():
                break

    def advance(self, nsteps, serial):
        """``nsteps`` steps: serial-fused, or in parallel (CPU: threaded workers)."""
        if serial:
            self.advance_serial(nsteps, STEP)
        elif self.n_workers > 1:
            self.advance_threads(nsteps)
        else:
            self.advance_parallel(nsteps)

    # ------------------------------------------------------------------ threads
    @ti.func
    def barrier(self, g):
        """Spin barrier of the workers of advance_threads (g: barriers this worker
        has passed; returns g + 1). A spinning worker leaves when the status is no
        longer OK, and gives up with STALLED after SPIN_LIMIT spins (a worker that
        never started would otherwise hang the process)."""
        if ti.atomic_add(self.bar_count[None], 1) == self.n_workers - 1:
            ti.atomic_sub(self.bar_count[None], self.n_workers)
            ti.atomic_add(self.bar_gen[None], 1)
        else:
            spins = 0
            while ti.atomic_or(self.bar_gen[None], 0) == g:
                spins += 1
                if ti.atomic_or(self.status[None], 0) != OK:
                    break
                if spins > self.spin_limit[None]:
                    self.status[None] = STALLED
        return g + 1

    @ti.func
    def share(self, tid):
        """Slots [lo, hi) of worker tid (contiguous, equal counts)."""
        n = self.n_alloc[None]
        per = (n + self.n_workers - 1) // self.n_workers
        lo = ti.min(tid * per, n)
        return lo, ti.min(lo + per, n)

    @ti.func
    def worker(self, tid, nsteps):
        """Worker tid of advance_threads: the steps of the serial code for its own
        balls, between barriers. It writes only its own balls (plain stores, no
        atomics): a contact whose partner j belongs to a later worker leaves j's
        share in a cross slot, which j's owner adds after the pair pass."""
        lo, hi = self.share(tid)
        g = self.bar_gen[None]
        dt = self.dt[None]
        time = self.time[None]
        cur = self.parity[None]
        n = self.n_alloc[None]
        done = 0
        while done < nsteps:
            if ti.atomic_or(self.status[None], 0) != OK or \
                    ti.atomic_or(self.broken_count[None], 0) != 0:
                break
            disp2 = 0.0
            for i in range(lo, hi):
                if self.p.active[i]:
                    disp2 = ti.max(disp2, self.kick_drift_ball(i, dt, time))
            self.disp_part[tid] = disp2
            g = self.barrier(g)                           # every ball has moved
            if ti.atomic_or(self.status[None], 0) != OK:
                break
            time = self.clock(self.steps_done[None] + done + 1)
            if tid == 0:
                self.time[None] = time
            rebuild = self.need_rebuild[None]
            for t in range(self.n_workers):
                if self.disp_part[t] > 0.25 * self.skin * self.skin:
                    rebuild = 1
            if rebuild:
                if tid == 0:
                    self.build_grid()
                g = self.barrier(g)                       # grid built
                new = 1 - cur
                for i in range(lo, hi):
                    self.count_row(i, new, cur)
                g = self.barrier(g)                       # rows counted
                if tid == 0:
                    self.sum_row_starts(new, n)
                g = self.barrier(g)                       # row starts summed
                if ti.atomic_or(self.status[None], 0) != OK:
                    break                                 # list intact: the host grows
                for i in range(lo, hi):
                    self.fill_row(i, new, cur)
                cur = new
                if tid == 0:
                    self.flip_list(new)
            self.walls.cache_poses(time)                  # every worker: the same values
            for k in range(self.n_walls):
                self.wall_acc[tid, k] = ti.Vector.zero(float, 7)
            for i in range(lo, hi):
                if self.p.active[i]:
                    self.wall_forces(i, dt, time, True, tid)
            if ti.static(self.grow):
                g = self.barrier(g)                       # every contact radius stored
            c = self.row_start[cur, lo]
            for i in range(lo, hi):
                if self.p.active[i]:
                    c = self.pair_forces(i, dt, cur, True, hi, c)
            self.cross_end[tid] = c
            g = self.barrier(g)                           # every share computed
            for t in range(tid):
                lo_t, _ = self.share(t)
                for cc in range(self.row_start[cur, lo_t], self.cross_end[t]):
                    j = self.cross_j[cc]
                    if j >= lo and j < hi:
                        self.apply_share(j, self.cross_fc[cc], self.cross_arm[cc], True)
            if tid == 0:
                for k in range(self.n_walls):
                    total = ti.Vector.zero(float, 7)
                    for t in range(self.n_workers):
                        total += self.wall_acc[t, k]
                    self.walls.force[k] = ti.Vector([total[0], total[1], total[2]])
                    self.walls.torque[k] = ti.Vector([total[3], total[4], total[5]])
                    self.walls.power[k] = total[6]
                self.integrate_wall_loads()
            for i in range(lo, hi):
                if self.p.active[i]:
                    self.finish_ball(i, True)
            done += 1
            g = self.barrier(g)                           # step complete
        if tid == 0:
            self.steps_done[None] += done

    @ti.kernel
    def advance_threads(self, nsteps: ti.i32):
        """``nsteps`` steps by n_workers workers in one launch, one per CPU thread,
        synchronised by spin barriers (a parallel task costs tens of microseconds
        to start on these CPUs; a barrier well under one). Stops early on a status
        or a breakage like advance_serial. Deterministic for a given thread count
        (no atomic sums); agrees with the serial kernel to round-off."""
        self.bar_count[None] = 0      # serial task: a worker that left early may have arrived
        ti.loop_config(parallelize=self.n_workers)
        for slot in range(self.n_workers * THREAD_CHUNK):
            if slot % THREAD_CHUNK == 0:
                self.worker(slot // THREAD_CHUNK, nsteps)

    def prime(self):
        """Grid, list and forces for the current state (no time passes)."""
        self.advance_serial(1, PRIME)

    def complete_step(self):
        """Finish a step that stopped for a pair overflow (after the host grew the engine)."""
        self.advance_serial(1, COMPLETE)

    @ti.kernel
    def energies(self) -> ti.types.vector(5, ti.f64):
        """(translational KE, rotational KE, gravity PE, pair strain, wall strain) in J.

        Strain energy of a linear contact: K_n delta^2 / 2 + |F_s|^2 / (2 K_s).
        Gravity PE is -m g . x (zero at the origin).
        """
        ek = ti.f64(0.0)
        er = 0.0
        eg = 0.0
        ep = 0.0
        ew = 0.0
        cur = self.parity[None]
        time = self.time[None]
        for i in range(self.n_alloc[None]):
            if self.p.active[i]:
                m = self.p.mass[i]
                xi = self.p.x[i]
                ri = self.contact_radius(i, time)
                ek += 0.5 * m * self.p.v[i].norm_sqr()
                er += 0.5 * self.p.inertia[i] * self.p.w[i].norm_sqr()
                eg -= m * self.gravity[None].dot(xi)
                for kk in range(self.row_start[cur, i], self.row_start[cur, i + 1]):
                    j = self.nb_j[cur, kk]
                    rsum = ri + self.contact_radius(j, time)
                    dist = (self.p.x[j] - xi).norm()
                    if self.p.active[j] and dist < rsum:
                        kn = series(self.p.kn[i], self.p.kn[j])
                        ks = series(self.p.ks[i], self.p.ks[j])
                        ep += 0.5 * kn * (rsum - dist) ** 2 + 0.5 * self.nb_fs[cur, kk].norm_sqr() / ks
                for k in range(self.n_walls):
                    if self.walls.active[k]:
                        hit, nrm, dist, wp = self.walls.closest(k, xi, ri, time)
                        if hit:
                            kn = series(self.p.kn_wall[i], self.walls.kn[k])
                            ks = series(self.p.ks_wall[i], self.walls.ks[k])
                            ew += 0.5 * kn * (ri - dist) ** 2 + 0.5 * self.wall_fs[i, k].norm_sqr() / ks
        return ti.Vector([ek, er, eg, ep, ew])

    @ti.kernel
    def wall_kinematics(self, k: ti.i32, time: float, point: ti.types.vector(3, ti.f64)) \
            -> ti.types.vector(15, ti.f64):
        """(origin, frame row-major, velocity of the material point at ``point``) of wall k."""
        origin, frame = self.walls.pose(k, time)
        v = self.walls.point_velocity(k, point, time)
        return ti.Vector([origin[0], origin[1], origin[2],
                          frame[0, 0], frame[0, 1], frame[0, 2], frame[1, 0], frame[1, 1],
                          frame[1, 2], frame[2, 0], frame[2, 1], frame[2, 2], v[0], v[1], v[2]])

    @ti.func
    def is_fresh(self, i, birth):
        return self.p.generation[i] > 0 and self.p.birth_time[i] == birth

    @ti.kernel
    def fresh_contacts(self, birth: float, youngs: float) -> ti.types.vector(2, ti.f64):
        """(largest overlap / smaller radius, normal strain energy (J)) of the
        contacts, with balls and walls, of the fragments born at time ``birth``
        (generation > 0, birth_time == birth), the energy at their real stiffness
        kn = 4 R E (E = ``youngs``; a freeze has softened them) in series with
        the partner's: what the overlaps would release once the freeze ends."""
        worst = 0.0
        energy = 0.0
        cur = self.parity[None]
        time = self.time[None]
        for i in range(self.n_alloc[None]):
            if self.p.active[i]:
                fi = self.is_fresh(i, birth)
                ki = self.p.kn[i]
                if fi:
                    ki = 4.0 * self.p.radius[i] * youngs
                for kk in range(self.row_start[cur, i], self.row_start[cur, i + 1]):
                    j = self.nb_j[cur, kk]
                    fj = self.is_fresh(j, birth)
                    if self.p.active[j] and (fi or fj):
                        delta = self.pass_radius(i) + self.pass_radius(j) \
                            - (self.p.x[j] - self.p.x[i]).norm()
                        if delta > 0.0:
                            kj = self.p.kn[j]
                            if fj:
                                kj = 4.0 * self.p.radius[j] * youngs
                            ti.atomic_max(worst, delta / ti.min(self.p.radius[i],
                                                                self.p.radius[j]))
                            energy += 0.5 * series(ki, kj) * delta * delta
                if fi:
                    for k in range(self.n_walls):
                        if self.walls.active[k]:
                            hit, _n, dist, _p = self.walls.closest(k, self.p.x[i],
                                                                   self.pass_radius(i), time)
                            if hit:
                                delta = self.pass_radius(i) - dist
                                ti.atomic_max(worst, delta / self.p.radius[i])
                                energy += 0.5 * series(ki, self.walls.kn[k]) * delta * delta
        return ti.Vector([worst, energy])

    @ti.kernel
    def strain_energy_of(self, i: ti.i32) -> float:
        """Normal strain energy 1/2 kn delta^2 (J) of ball i's contacts with balls and
        walls (the energy a parent holds when it fails)."""
        energy = 0.0
        cur = self.parity[None]
        xi = self.p.x[i]
        ri = self.pass_radius(i)
        for a in range(self.n_alloc[None]):
            for kk in range(self.row_start[cur, a], self.row_start[cur, a + 1]):
                b = self.nb_j[cur, kk]
                j = -1
                if a == i:
                    j = b
                elif b == i:
                    j = a
                if j >= 0 and self.p.active[j]:
                    delta = ri + self.pass_radius(j) - (self.p.x[j] - xi).norm()
                    if delta > 0.0:
                        energy += 0.5 * series(self.p.kn[i], self.p.kn[j]) * delta * delta
        time = self.time[None]
        ti.loop_config(serialize=True)
        for k in range(self.n_walls):
            if self.walls.active[k]:
                hit, _n, dist, _p = self.walls.closest(k, xi, ri, time)
                if hit:
                    energy += 0.5 * series(self.p.kn_wall[i], self.walls.kn[k]) * (ri - dist) ** 2
        return energy

    @ti.kernel
    def stiffness_modes(self, out: ti.types.ndarray()):
        """Per active ball i, into out[i] (6 x 6): the mass-weighted stiffness matrix
        M^-1/2 K M^-1/2 of its translation and rotation, neighbours held still, over
        its contacts and near contacts (gap below the skin) with balls and walls.

        A contact with normal n at arm a = r_c n loads the displacement of the
        contact point, d = x + theta x a, with D = K_s I + (K_n - K_s) n n^T
        (the engine's series stiffnesses), so it adds J^T D J, J = [I, -[a]x].
        A ball-ball contact counts with K (1 + m_i / m_j): the relative mode of
        the pair has K / m_c, m_c = m_i m_j / (m_i + m_j), not K / m_i. The largest
        eigenvalue omega^2 of out[i] bounds the fastest mode of ball i
        (Simulation.critical_dt: PFC sums each ball's stiffness over its contacts
        the same way, its rotation included)."""
        ti.loop_config(serialize=True)
        for i in range(self.n_alloc[None]):
            for a in range(6):
                for b in range(6):
                    out[i, a, b] = 0.0
        cur = self.parity[None]
        time = self.time[None]
        eye = ti.Matrix.identity(float, 3)
        ti.loop_config(serialize=True)
        for i in range(self.n_alloc[None]):
            if self.p.active[i]:
                xi = self.p.x[i]
                ri = self.contact_radius(i, time)
                for kk in range(self.row_start[cur, i], self.row_start[cur, i + 1]):
                    j = self.nb_j[cur, kk]
                    rj = self.contact_radius(j, time)
                    d = self.p.x[j] - xi
                    dist = d.norm()
                    if self.p.active[j] and dist < ri + rj + self.skin and dist > 0.0:
                        n = d / dist
                        kn = series(self.p.kn[i], self.p.kn[j])
                        ks = series(self.p.ks[i], self.p.ks[j])
                        mi = self.p.mass[i]
                        mj = self.p.mass[j]
                        self.add_mode(out, i, n * ri, n, kn * (1.0 + mi / mj),
                                      ks * (1.0 + mi / mj), eye)
                        self.add_mode(out, j, -n * rj, -n, kn * (1.0 + mj / mi),
                                      ks * (1.0 + mj / mi), eye)
                for k in range(self.n_walls):
                    if self.walls.active[k]:
                        hit, nrm, dist, wp = self.walls.closest(k, xi, ri + self.skin, time)
                        if hit:
                            self.add_mode(out, i, nrm * ri, nrm,
                                          series(self.p.kn_wall[i], self.walls.kn[k]),
                                          series(self.p.ks_wall[i], self.walls.ks[k]), eye)

    @ti.func
    def add_mode(self, out: ti.template(), i, a, n, kn, ks, eye):
        """Add one contact's J^T D J, mass-weighted, to out[i] (stiffness_modes)."""
        D = ks * eye + (kn - ks) * n.outer_product(n)
        S = ti.Matrix([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        DS = -D @ S                           # translation-rotation block
        SDS = S.transpose() @ D @ S           # rotation block
        m = self.p.mass[i]
        inertia = self.p.inertia[i]
        wt = 1.0 / m
        wx = 1.0 / ti.sqrt(m * inertia)
        wr = 1.0 / inertia
        for r in ti.static(range(3)):
            for c in ti.static(range(3)):
                out[i, r, c] += wt * D[r, c]
                out[i, r, c + 3] += wx * DS[r, c]
                out[i, c + 3, r] += wx * DS[r, c]
                out[i, r + 3, c + 3] += wr * SDS[r, c]

    @ti.kernel
    def contact_count(self) -> ti.i32:
        """Ball-ball contacts (overlap > 0) in the current list."""
        total = 0
        cur = self.parity[None]
        for i in range(self.n_alloc[None]):
            if self.p.active[i]:
                for kk in range(self.row_start[cur, i], self.row_start[cur, i + 1]):
                    j = self.nb_j[cur, kk]
                    rsum = self.p.radius[i] + self.p.radius[j]
                    if self.p.active[j] and (self.p.x[j] - self.p.x[i]).norm_sqr() < rsum * rsum:
                        total += 1
        return total

    # ------------------------------------------------------------------ reuse
    @staticmethod
    def key(capacity, pair_capacity, walls, domain_lo, domain_hi, cell_size, skin, rotation=True,
            local_damping=False, breakage=NO_BREAKAGE, grow=False, workers=None):
        """Everything the compiled kernels depend on: equal keys can share an engine."""
        return (int(capacity), int(pair_capacity), WallSet.shape_of(walls),
                tuple(map(float, domain_lo)), tuple(map(float, domain_hi)), float(cell_size),
                float(skin), bool(rotation), bool(local_damping), int(breakage),
                bool(grow), default_workers() if workers is None else int(workers))

    @ti.kernel
    def _clear_lists(self):
        for b, i in self.row_start:
            self.row_start[b, i] = 0
        for i, k in self.wall_fs:
            self.wall_fs[i, k] = ti.Vector([0.0, 0.0, 0.0])

    def reset(self, walls):
        """Empty the engine for a new scene with walls of the same shape."""
        self.walls.load(walls)
        self.wall_specs = list(walls)
        self.p.from_numpy({"x": np.zeros((0, 3))})
        self._clear_lists()
        for name in ("n_alloc", "status", "bad_ball", "steps_done", "epoch_step", "rebuilds",
                     "parity", "exited", "broken_count", "regrow"):
            getattr(self, name)[None] = 0
        self.exit_z[None] = -np.inf
        self.max_speed2[None] = np.inf
        self.exit_r2[None] = 0.0
        self.check_breakage[None] = 1
        self.walls.frozen[None] = 0
        for name in ("time", "epoch_time", "dt", "max_disp2", "beta_n", "beta_s", "mu", "alpha"):
            getattr(self, name)[None] = 0.0
        self.need_rebuild[None] = 1
        self.gravity[None] = [0.0, 0.0, -9.81]

    # ------------------------------------------------------------------ host side
    def pairs(self):
        """Current neighbour pairs (i, j), i < j, as an (P, 2) int array (for tests)."""
        cur = int(self.parity[None])
        n = int(self.n_alloc[None])
        start = self.row_start.to_numpy()[cur, : n + 1]
        nbj = self.nb_j.to_numpy()[cur, : start[-1]]
        rows = np.repeat(np.arange(n), np.diff(start))
        return np.column_stack([rows, nbj])

    def cell_order(self):
        """Allocated slots ordered by grid cell (x-major, as the grid numbers its
        cells), inactive slots last; a stable sort, so balls of one cell keep
        their relative order."""
        n = int(self.n_alloc[None])
        data = self.p.to_numpy(n)
        ix = np.floor((data["x"] - np.asarray(self.domain_lo)) / self.cell_size).astype(np.int64)
        ix = np.clip(ix, 0, np.asarray(self.dims) - 1)
        cid = (ix[:, 0] * self.dims[1] + ix[:, 1]) * self.dims[2] + ix[:, 2]
        cid[data["active"] == 0] = self.n_cells
        return np.argsort(cid, kind="stable")

    def permute(self, order):
        """Renumber the allocated slots: new slot k holds old slot order[k].

        Ball data, wall contact history and the pair list (with its shear
        history, re-oriented where a pair's lower slot changes) move with the
        balls; the list is rebuilt at the next step. Idents do not change.
        """
        n = int(self.n_alloc[None])
        order = np.asarray(order, np.int64)
        if not np.array_equal(np.sort(order), np.arange(n)):
            raise ValueError("permute: order must be a permutation of the allocated slots")
        if int(self.broken_count[None]):
            raise RuntimeError("permute: broken balls are pending (handle them first)")
        data = self.p.to_numpy(n)
        self.p.from_numpy({name: values[order] for name, values in data.items()})
        wfs = self.wall_fs.to_numpy()
        wfs[:n] = wfs[order]
        self.wall_fs.from_numpy(wfs)
        new_of = np.empty(n, np.int64)
        new_of[order] = np.arange(n)
        cur = int(self.parity[None])
        start = self.row_start.to_numpy()[cur, : n + 1]
        npairs = int(start[-1])
        rows = new_of[np.repeat(np.arange(n), np.diff(start))]
        cols = new_of[self.nb_j.to_numpy()[cur, :npairs]]
        fs = self.nb_fs.to_numpy()[cur, :npairs]
        flip = rows > cols                      # the history is stored as the force on the row ball
        rows, cols = np.where(flip, cols, rows), np.where(flip, rows, cols)
        fs = np.where(flip[:, None], -fs, fs)
        by_row = np.lexsort((cols, rows))
        rs = self.row_start.to_numpy()
        rs[cur, 0] = 0
        rs[cur, 1: n + 1] = np.cumsum(np.bincount(rows, minlength=n))
        rs[cur, n + 1:] = npairs
        nbj = self.nb_j.to_numpy()
        nbj[cur, :npairs] = cols[by_row]
        nbf = self.nb_fs.to_numpy()
        nbf[cur, :npairs] = fs[by_row]
        self.row_start.from_numpy(rs)
        self.nb_j.from_numpy(nbj)
        self.nb_fs.from_numpy(nbf)
        self.need_rebuild[None] = 1

    def copy_from(self, other):
        """Copy balls, scalars, wall state and contact history from ``other``."""
        n = int(other.n_alloc[None])
        self.p.from_numpy(other.p.to_numpy(n))
        for name in CARRIED_SCALARS:
            getattr(self, name)[None] = getattr(other, name)[None]
        self.gravity[None] = other.gravity[None].to_numpy().tolist()
        for name in ("active", "force", "torque", "power", "work", "impulse", "gyration",
                     "frozen", "frozen_time"):
            getattr(self.walls, name).copy_from(getattr(other.walls, name))
        self.walls.pose_valid[None] = 0
        real = to_numpy_type(self.wall_fs.dtype)
        wfs = np.zeros((self.capacity, max(self.n_walls, 1), 3), real)
        wfs[:n] = other.wall_fs.to_numpy()[:n]
        self.wall_fs.from_numpy(wfs)
        # carry the current neighbour list into buffer 0 (so a rebuild finds its history)
        cur = int(other.parity[None])
        start = other.row_start.to_numpy()[cur, : n + 1]
        npairs = int(start[-1])
        if npairs <= self.pair_capacity:
            rs = np.zeros((2, self.capacity + 1), np.int32)
            rs[0, : n + 1] = start
            rs[0, n + 1:] = npairs
            nbj = np.zeros((2, self.pair_capacity), np.int32)
            nbj[0, :npairs] = other.nb_j.to_numpy()[cur, :npairs]
            nbf = np.zeros((2, self.pair_capacity, 3), real)
            nbf[0, :npairs] = other.nb_fs.to_numpy()[cur, :npairs]
            self.row_start.from_numpy(rs)
            self.nb_j.from_numpy(nbj)
            self.nb_fs.from_numpy(nbf)
            self.parity[None] = 0
        self.need_rebuild[None] = 1


_POOL = {}


def default_workers():
    """Workers of the threaded kernel: the runtime's CPU threads (1 on a GPU)."""
    cfg = ti.lang.impl.current_cfg()
    return int(cfg.cpu_max_num_threads) if cfg.arch == ti.cpu else 1


def acquire(owner, capacity, pair_capacity, walls, domain_lo, domain_hi, cell_size, skin,
            rotation=True, local_damping=False, breakage=NO_BREAKAGE, grow=False, workers=None):
    """An engine for ``owner``: a free pooled one with the same key (reset), or a new one.

    Compiling the step kernel for a new engine takes seconds (its fields are new),
    so engines whose owner has been garbage collected are kept and reused by
    later scenes of the same shape (test suites, sweep cases in one process).
    """
    key = Engine.key(capacity, pair_capacity, walls, domain_lo, domain_hi, cell_size, skin,
                     rotation, local_damping, breakage, grow, workers)
    for engine, ref in _POOL.get(key, []):
        if ref() is None:
            engine.reset(walls)
            _POOL[key] = [(e, r) for e, r in _POOL[key] if e is not engine] + \
                         [(engine, weakref.ref(owner))]
            return engine
    engine = Engine(capacity, pair_capacity, walls, domain_lo, domain_hi, cell_size, skin,
                    rotation, local_damping, breakage, grow, workers)
    _POOL.setdefault(key, []).append((engine, weakref.ref(owner)))
    return engine
