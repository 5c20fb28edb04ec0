"""The time step, written once (a mixin of Engine).

Velocity Verlet (Allen & Tildesley 1987, as in most DEM codes), as the phases of
:meth:`Step.step_phases`, which every driver runs (drivers.py):

    phase   every ball of the worker              then once (every worker, the same)
    -----   ------------------------------------  ----------------------------------
    move    kick v += dt/2 F/m, w += dt/2 T/I;    clock to the step's end; a list
            drift x += v dt; domain, speed and    rebuild if a ball moved more than
            exit checks                           half the skin since the last
    grid                                          (rebuild, worker 0) counting sort
    count   (rebuild) count its neighbour row     (rebuild, worker 0) row starts;
                                                  pair capacity
    fill    (rebuild) fill its row, carrying      (rebuild, worker 0) flip the list
            shear histories over
    walls   gravity and wall contacts (sets F, T)
    pairs   ball-ball contacts from its row
            (adds to both balls)
    gather  (threaded) the shares other workers
            left for its balls
    finish  local damping, kick, breakage test    (worker 0) wall loads from the
                                                  workers' rows; step count; wall
                                                  work and impulse

Every phase reads the Model's constants (fields.py) and the Shape's switches; move
advances the State's balls and clock; grid writes the Scratch's cells, count and fill
the State's spare list buffer (shear histories carried over); walls and pairs write the
balls' forces, the contacts' histories and stress sums in the State and their shares in
the Scratch (the workers' wall rows, cross slots); gather adds the cross slots to the
balls; finish completes the balls and, from the wall rows, the walls' loads and work.

A driver hands each worker a range of slots; the serial and parallel drivers
have one worker (0) owning every slot. Between phases the threaded driver waits
at a barrier where the next phase reads what other workers wrote (``sync``:
after the moves, after the pair contacts, at the step's end, and between the
rebuild's parts; between wall and pair contacts when contact radii are scaled); in
the serial and parallel drivers phases simply follow each other. PRIME (forces
for the current state, no spring loading, no kick) and COMPLETE (finish a step
that a pair overflow stopped after its move) run the phases from grid on.
"""
import taichi as ti

from .status import ESCAPED, NON_FINITE, OK, OUT_OF_DOMAIN, PRIME, STEP, TOO_FAST


class Step:
    # ------------------------------------------------------------ the step
    @ti.func
    def step_phases(self, mode, tid, lo, hi, threaded: ti.template(), g):
        """One step (mode STEP), or PRIME / COMPLETE, for worker ``tid``'s slots
        [lo, hi); ``g``: barriers this worker has passed (returned updated)."""
        dt = self.state.dt[None]
        dt_inc = dt
        if mode == PRIME:
            dt_inc = 0.0
        kick = mode != PRIME
        # Loops that a phase may skip end at upto(go, hi): empty when skipped, with
        # no test per ball, and still the kernel's top-level loop, which the
        # parallel driver runs as a parallel task.
        # move (a plain read of the status in the loop: it only skips work). The
        # largest squared displacement since the list build: threaded, a maximum
        # in a local stored once (a store per ball would bounce the cache line
        # the workers' entries share); otherwise an atomic maximum in entry 0 (a
        # parallel task), the other entries zero (a threaded launch filled them).
        if ti.static(threaded):
            disp = 0.0
            for i in range(lo, self.upto(mode == STEP, hi)):
                if self.state.status[None] == OK and self.state.p.active[i]:
                    disp = ti.max(disp, self.move_ball(i, dt))
            self.scratch.disp_part[tid] = disp
        else:
            for t in range(self.shape.workers):
                self.scratch.disp_part[t] = 0.0
            for i in range(lo, self.upto(mode == STEP, hi)):
                if self.state.status[None] == OK and self.state.p.active[i]:
                    ti.atomic_max(self.scratch.disp_part[0], self.move_ball(i, dt))
        g = self.sync(g, threaded, True)
        # every worker takes the same decision from the same values (no barrier)
        rebuild, time = self.move_decision(mode)
        if tid == 0 and self.ok():
            self.state.time[None] = time
        # grid, count, fill: rebuild the neighbour list if flagged
        new = 1 - self.state.parity[None]
        if tid == 0 and rebuild and self.ok():
            self.build_grid()
        g = self.sync(g, threaded, rebuild)
        for i in range(lo, self.upto(rebuild and self.ok(), hi)):
            self.count_row(i, new, 1 - new)
        g = self.sync(g, threaded, rebuild)
        if tid == 0 and rebuild and self.ok():
            self.sum_row_starts(new, self.state.n_alloc[None])
        g = self.sync(g, threaded, rebuild)
        for i in range(lo, self.upto(rebuild and self.ok(), hi)):   # not past a pair overflow
            self.fill_row(i, new, 1 - new)
        g = self.sync(g, threaded, rebuild)
        if tid == 0 and rebuild and self.ok():
            self.flip_list(new)
        g = self.sync(g, threaded, rebuild)
        # walls
        self.clear_wall_rows(tid, threaded, time)
        go = self.ok()
        for i in range(lo, hi):
            if go and self.state.p.active[i]:
                self.wall_forces(i, dt_inc, time, threaded, tid)
        g = self.sync(g, threaded, ti.static(self.shape.grow))   # pairs read every contact radius
        # pairs
        cur = self.state.parity[None]
        go = self.ok()
        if ti.static(threaded):      # cross slots: a running cursor over the worker's rows
            c = self.state.row_start[cur, lo]
            for i in range(lo, hi):
                if go and self.state.p.active[i]:
                    c = self.pair_forces(i, dt_inc, cur, True, tid, hi, c)
            self.scratch.cross_end[tid] = c
        else:
            for i in range(lo, hi):
                if go and self.state.p.active[i]:
                    self.pair_forces(i, dt_inc, cur, False, tid, hi, 0)
        g = self.sync(g, threaded, True)
        # gather
        if ti.static(threaded):
            self.gather_shares(tid, lo, hi)
        # finish
        go = self.ok()
        for i in range(lo, hi):
            if go and self.state.p.active[i]:
                self.finish_ball(i, kick)
        if tid == 0 and self.ok():        # reads the wall rows, complete since the pairs
            self.finish_once(kick)
        g = self.sync(g, threaded, True)
        return g

    @ti.func
    def upto(self, go, hi):
        """The end of a slot loop from lo >= 0 that runs only if ``go``: hi, else 0."""
        end = hi
        if not go:
            end = 0
        return end

    @ti.func
    def ok(self):
        return ti.atomic_or(self.state.status[None], 0) == OK

    @ti.func
    def sync(self, g, threaded: ti.template(), needed):
        """Barrier of the threaded driver where ``needed`` (the same for every worker)."""
        if ti.static(threaded):
            if needed:
                g = self.barrier(g)
        return g

    # ------------------------------------------------------------ move
    @ti.func
    def clock(self, step):
        """Simulated time after ``step`` steps (the epoch's time plus whole steps of dt)."""
        return (self.state.epoch_time[None]
                + ti.cast(step - self.state.epoch_step[None], float) * self.state.dt[None])

    @ti.func
    def kick(self, i, h):
        # plain read-modify-write (no atomics): ball i belongs to one thread
        self.state.p.v[i] = self.state.p.v[i] + h * self.state.p.f[i] / self.state.p.mass[i]
        if ti.static(self.shape.rotation):
            self.state.p.w[i] = self.state.p.w[i] + h * self.state.p.t[i] / self.state.p.inertia[i]

    @ti.func
    def move_ball(self, i, dt):
        """Kick and drift active ball i over the step from the current time; check
        it (domain, speed bound, exit); returns its squared displacement since
        the last list build."""
        time = self.state.time[None]
        self.kick(i, 0.5 * dt)
        self.state.p.x[i] = self.state.p.x[i] + dt * self.state.p.v[i]
        x = self.state.p.x[i]
        out = 0
        for d in ti.static(range(3)):
            if not (x[d] >= self.shape.domain_lo[d] and x[d] <= self.shape.domain_hi[d]):
                out = 1
        if out:
            code = OUT_OF_DOMAIN
            if ti.math.isnan(x).any() or ti.math.isinf(x).any():
                code = NON_FINITE
            self.state.status[None] = code
            self.state.bad_ball[None] = i
        elif self.state.p.v[i].norm_sqr() > self.model.max_speed2[None]:
            if self.model.eject_unbreakable[None] and self.state.p.strength[i] == 0.0:
                self.carry_out(i)
                self.state.p.active[i] = 0
                self.state.p.exit_time[i] = time + dt
                ti.atomic_add(self.state.ejected[None], 1)
            else:
                self.state.status[None] = TOO_FAST
                self.state.bad_ball[None] = i
        elif x[2] < self.model.exit_z[None]:
            if x[0] * x[0] + x[1] * x[1] < self.model.exit_r2[None]:
                self.carry_out(i)
                self.state.p.active[i] = 0
                self.state.p.exit_time[i] = time + dt
                ti.atomic_add(self.state.exited[None], 1)
            else:
                self.state.status[None] = ESCAPED
                self.state.bad_ball[None] = i
        return (x - self.state.p.x_build[i]).norm_sqr()

    @ti.func
    def carry_out(self, i):
        """The energy ledger: ball i leaves with its kinetic and gravity energy."""
        if ti.static(self.shape.ledger):
            m = self.state.p.mass[i]
            e = 0.5 * m * self.state.p.v[i].norm_sqr() - m * self.model.gravity[None].dot(
                self.state.p.x[i])
            if ti.static(self.shape.rotation):
                e += 0.5 * self.state.p.inertia[i] * self.state.p.w[i].norm_sqr()
            ti.atomic_add(self.state.carried_out[None], e)

    @ti.func
    def move_decision(self, mode):
        """(rebuild the list?, the time at the step's end): a rebuild when the host
        flagged one or some ball moved more than half the skin since the last build
        (PRIME, COMPLETE: always, at the current time)."""
        rebuild = self.state.need_rebuild[None] == 1
        time = self.state.time[None]
        if mode == STEP:
            time = self.clock(self.state.steps_done[None] + 1)
            for t in range(self.shape.workers):
                if self.scratch.disp_part[t] > 0.25 * self.shape.skin * self.shape.skin:
                    rebuild = True
        else:
            rebuild = True
        return rebuild, time

    # ------------------------------------------------------------ walls, gather
    @ti.func
    def clear_wall_rows(self, tid, threaded: ti.template(), time):
        """Worker tid's wall accumulators to zero (one worker: every row, so that rows
        a threaded launch filled earlier do not count) and the walls' poses at
        ``time`` (every worker stores the same poses)."""
        if ti.static(threaded):
            self.walls.cache_poses(time)
            for k in range(self.n_walls):
                self.clear_wall_row(tid, k)
            if ti.static(self.shape.ledger):
                for c in ti.static(range(2)):
                    self.scratch.acc_loss[tid, c] = 0.0
        else:
            if self.ok():
                self.walls.cache_poses(time)
                for t in range(self.shape.workers):
                    for k in range(self.n_walls):
                        self.clear_wall_row(t, k)
                    if ti.static(self.shape.ledger):
                        for c in ti.static(range(2)):
                            self.scratch.acc_loss[t, c] = 0.0

    @ti.func
    def clear_wall_row(self, tid, k):
        self.scratch.acc_force[tid, k] = ti.Vector([0.0, 0.0, 0.0])
        self.scratch.acc_torque[tid, k] = ti.Vector([0.0, 0.0, 0.0])
        self.scratch.acc_power[tid, k] = 0.0

    @ti.func
    def gather_shares(self, tid, lo, hi):
        """Threaded: add the contact shares that earlier workers left in their cross
        slots for this worker's balls (a later worker's partners are never earlier)."""
        cur = self.state.parity[None]
        for t in range(tid):
            lo_t, _ = self.share(t)
            for cc in range(self.state.row_start[cur, lo_t], self.scratch.cross_end[t]):
                j = self.scratch.cross_j[cc]
                if j >= lo and j < hi:
                    self.apply_share(j, self.scratch.cross_fc[cc], self.scratch.cross_arm[cc], True)

    # ------------------------------------------------------------ finish
    @ti.func
    def finish_ball(self, i, kick):
        """Local damping, the closing half kick (if ``kick``), the breakage test of ball i."""
        if ti.static(self.shape.local_damping):
            a = self.model.alpha[None]
            f = self.state.p.f[i]
            v = self.state.p.v[i]
            tq = self.state.p.t[i]
            w = self.state.p.w[i]
            if ti.static(self.shape.ledger):   # the damping's work over the step
                if kick:
                    lost = 0.0
                    for d in ti.static(range(3)):
                        lost += ti.abs(f[d] * v[d]) + ti.abs(tq[d] * w[d])
                    ti.atomic_add(self.state.lost_local[None], a * lost * self.state.dt[None])
            for d in ti.static(range(3)):
                f[d] -= a * ti.abs(f[d]) * ti.math.sign(v[d])
                tq[d] -= a * ti.abs(tq[d]) * ti.math.sign(w[d])
            self.state.p.f[i] = f
            self.state.p.t[i] = tq
        if kick:
            self.kick(i, 0.5 * self.state.dt[None])
        if ti.static(self.shape.grow):
            if kick and self.model.regrow[None] and self.state.p.shrink[i] > 0.0:
                # regrow into half the smallest gap (a neighbour may grow into the
                # other half): no new overlap, so no energy is injected
                r = self.state.p.radius[i]
                rc = ti.min(r, self.scratch.rc[i] + 0.5 * ti.max(self.scratch.gap[i], 0.0))
                self.state.p.shrink[i] = ti.max(1.0 - rc / r, 0.0)
        if ti.static(self.shape.breakage):
            if self.model.check_breakage[None] and self.state.p.strength[i] > 0.0:
                if self.reaches_strength(i):
                    slot = ti.atomic_add(self.state.broken_count[None], 1)
                    self.state.broken[slot] = i

    @ti.func
    def finish_once(self, kick):
        """The walls' loads from the workers' rows; with ``kick`` the step is done:
        count it and integrate the walls' work and angular impulse over it.

        The force pass of a step evaluates the contacts at the new positions with
        the wall's velocity at the step's end; power x dt is the work over that
        step (a rectangle rule: exact for a wall at constant force), so the sum
        over steps is the wall's work, not a sample of its instantaneous power."""
        dt = self.state.dt[None]
        for k in range(self.n_walls):
            force = ti.Vector([0.0, 0.0, 0.0])
            torque = ti.Vector([0.0, 0.0, 0.0])
            power = 0.0
            for t in range(self.shape.workers):
                force += self.scratch.acc_force[t, k]
                torque += self.scratch.acc_torque[t, k]
                power += self.scratch.acc_power[t, k]
            self.walls.force[k] = force
            self.walls.torque[k] = torque
            self.walls.power[k] = power
            if kick:
                self.walls.work[k] += power * dt
                self.walls.impulse[k] += torque * dt
        if ti.static(self.shape.ledger):
            if kick:
                for t in range(self.shape.workers):
                    self.state.lost_dashpot[None] += self.scratch.acc_loss[t, 0]
                    self.state.lost_friction[None] += self.scratch.acc_loss[t, 1]
        if kick:
            self.state.steps_done[None] += 1
