"""Contact forces and ball stress (a mixin of Engine): gravity and wall contacts,
ball pairs from the neighbour list, each ball's stress sum and its breakage
criterion. The contact law itself is contact.py's: linear springs in series,
incremental shear spring with a Coulomb cap, dashpots; an engine built with
``law`` Hertz-Mindlin compiles in, at the two contact sites, the step from the
bodies' moduli to Hertz's secant stiffnesses (contact.hertz_secant), and the
same spring-dashpot then gives Hertz-Mindlin's forces. Everything else (stress,
criterion, shear history) is the same whatever the law. An engine built with
``memory`` (relaxation 'memory') gives the law each contact's overlap beyond the
one it was born with (Forces.remembered).
"""
import taichi as ti

from ..contact import LINEAR, dashpot, friction_work, hertz_secant, linear_law, series
from .status import FORCE_CRITERION, Q_CRITERION, Q_OVER_SIGMA


@ti.func
def undamped_within(delta, cn, cs):
    """Dashpots (cn, cs) of a remembered contact at ``delta``, its overlap beyond its
    birth overlap (relaxation 'memory'): none while it is within it (delta <= 0: no
    spring force, no cap, no contact yet), the law's beyond. Without this the linear
    law's dashpot, which does not depend on the overlap, would hold parting siblings
    together (Hertz's vanishes there by itself)."""
    on = 1.0 if delta > 0.0 else 0.0
    return cn * on, cs * on


class Forces:
    @ti.func
    def wall_forces(self, i, dt_inc, time, threaded: ti.template(), tid):
        """Gravity and wall contacts of ball i at ``time`` (sets f, t of ball i).

        What the ball exerts on each wall goes to worker ``tid``'s row of the wall
        accumulators (acc_force, acc_torque, acc_power; one row when not threaded,
        summed into the walls' loads after the pass): plain stores when ``threaded``
        (only worker tid writes its row), atomic adds otherwise.
        """
        m = self.state.p.mass[i]
        xi = self.state.p.x[i]
        ri = self.contact_radius(i, time)
        expanding = 0
        if ti.static(self.shape.grow):
            self.scratch.rc[i] = ri
            self.scratch.gap[i] = self.state.p.radius[i] - ri      # room it may regrow by, at most
            expanding = self.model.regrow[None] and self.state.p.shrink[i] > 0.0
        f = m * self.model.gravity[None]
        tq = ti.Vector([0.0, 0.0, 0.0])
        stress = ti.Matrix.zero(float, 3, 3)
        fmax = 0.0
        for k in range(self.n_walls):
            if not self.may_touch(i, k):   # a static wall out of reach till the next rebuild
                continue
            touching = 0
            if ti.static(self.shape.grow):
                if expanding and self.walls.active[k]:
                    near, _n, gdist, _p = self.walls.closest(k, xi, self.state.p.radius[i], time)
                    if near:
                        self.scratch.gap[i] = ti.min(self.scratch.gap[i], gdist - ri)
            if self.walls.active[k]:
                hit, nrm, dist, wp = self.walls.closest(k, xi, ri, time)
                if hit:
                    touching = 1
                    delta = ri - dist
                    xc = xi + (ri - 0.5 * delta) * nrm
                    vwall = self.walls.point_velocity(k, xc, time)
                    vball = self.state.p.v[i] + self.state.p.w[i].cross(xc - xi)
                    if ti.static(self.shape.memory):
                        d0 = self.remembered(self.state.wall_d0[i, k], delta, self.state.p.born[i])
                        self.state.wall_d0[i, k] = d0
                        delta -= d0
                    kn = series(self.state.p.kn_wall[i], self.walls.kn[k])
                    ks = series(self.state.p.ks_wall[i], self.walls.ks[k])
                    if ti.static(self.shape.law != LINEAR):
                        kn, ks = hertz_secant(kn, ks, ri, delta)      # R* = r against a wall
                    cn = dashpot(self.model.beta_n[None], m, kn)
                    cs = dashpot(self.model.beta_s[None], m, ks)
                    if ti.static(self.shape.memory):
                        cn, cs = undamped_within(delta, cn, cs)
                    fc, fs, slide = linear_law(nrm, delta, vwall - vball, kn, ks, cn, cs,
                                               self.walls.mu[k], self.state.wall_fs[i, k], dt_inc)
                    if ti.static(self.shape.ledger):
                        self.add_losses(tid, threaded, nrm, vwall - vball, ks, cn, cs,
                                        self.walls.mu[k] * kn * delta, self.state.wall_fs[i, k],
                                        slide, dt_inc)
                    self.state.wall_fs[i, k] = fs
                    f += fc
                    tq += (xc - xi).cross(fc)
                    if ti.static(self.shape.breakage):
                        stress += (xc - xi).outer_product(fc)
                        fmax = ti.max(fmax, fc.norm())
                    tw = (xc - self.walls.reference(k, time)).cross(fc)
                    if ti.static(threaded):   # plain stores: only worker tid writes its row
                        self.scratch.acc_force[tid, k] = self.scratch.acc_force[tid, k] - fc
                        self.scratch.acc_torque[tid, k] = self.scratch.acc_torque[tid, k] - tw
                        self.scratch.acc_power[tid, k] = (self.scratch.acc_power[tid, k]
                                                          + fc.dot(vwall))
                    else:
                        self.scratch.acc_force[tid, k] -= fc
                        self.scratch.acc_torque[tid, k] -= tw
                        self.scratch.acc_power[tid, k] += fc.dot(vwall)
            if not touching:
                self.state.wall_fs[i, k] = ti.Vector([0.0, 0.0, 0.0])
                if ti.static(self.shape.memory):
                    self.state.wall_d0[i, k] = 0.0
        self.state.p.f[i] = f
        self.state.p.t[i] = tq
        if ti.static(self.shape.breakage):
            self.state.stress_sum[i] = stress
            self.state.max_force[i] = fmax

    @ti.func
    def add_losses(self, tid, threaded: ti.template(), n, vrel, ks, cn, cs, cap, fs_old, slide,
                   dt_inc):
        """The energy ledger's share of one contact of linear_law over the step (its
        arguments; cap: mu x the normal spring force): the dashpots' cn vn^2 + cs |vt|^2
        times dt_inc (the shear dashpot only while the contact sticks) and, while it
        slides, the work of friction (contact.friction_work). Into worker tid's row of
        the losses (the step's end adds the rows to the ledger)."""
        vn = vrel.dot(n)
        vt = vrel - vn * n
        dash = cn * vn * vn * dt_inc
        friction = 0.0
        if slide:
            friction = friction_work(n, vt, ks, cap, fs_old, dt_inc)
        else:
            dash += cs * vt.norm_sqr() * dt_inc
        if ti.static(threaded):   # plain stores: only worker tid writes its row
            self.scratch.acc_loss[tid, 0] = self.scratch.acc_loss[tid, 0] + dash
            self.scratch.acc_loss[tid, 1] = self.scratch.acc_loss[tid, 1] + friction
        else:
            self.scratch.acc_loss[tid, 0] += dash
            self.scratch.acc_loss[tid, 1] += friction

    @ti.func
    def remembered(self, d0, delta, born):
        """A contact's birth overlap after this pass (relaxation 'memory'): its overlap
        now if a ball of it was born since the last pass (``born``), else the stored
        one, and never more than the overlap now (it follows the overlap down as the
        bodies part and never grows; the caller zeroes it when the contact ends). The
        law then sees delta - d0: a contact born overlapping pushes only beyond it."""
        if born:
            d0 = delta
        return ti.min(d0, delta)

    @ti.func
    def contact_radius(self, i, time):
        """Radius ball i has in its contacts: its radius (the mass-equivalent one),
        except, when the engine is compiled with scaled contacts (``grow``), for a
        fragment of relaxation 'inscribed', whose contact sphere is (1 - shrink) x
        its radius for good, and one still growing into place (relaxation 'grow',
        physics.md §4), whose contact radius grows linearly from grow0 x that at its
        birth_time to all of it at relax_until. Its mass is the full fragment's
        from birth."""
        r = self.state.p.radius[i]
        if ti.static(self.shape.grow):
            r *= 1.0 - self.state.p.shrink[i]
            t = time
            t1 = self.state.p.relax_until[i]
            if t < t1:
                g0 = self.state.p.grow0[i]
                r *= 1.0 - (1.0 - g0) * (t1 - t) / (t1 - self.state.p.birth_time[i])
        return r

    @ti.func
    def pass_radius(self, i):
        """contact_radius(i) as the wall loop of this force pass stored it."""
        r = self.state.p.radius[i]
        if ti.static(self.shape.grow):
            r = self.scratch.rc[i]
        return r

    @ti.func
    def pair_forces(self, i, dt_inc, cur, threaded: ti.template(), tid, hi, c):
        """Contacts of the pairs (i, j > i) in row i of list buffer ``cur``: adds to both balls.

        threaded: row i belongs to worker ``tid``, which owns balls up to ``hi`` (excl.);
        a partner j >= hi belongs to a later worker, so its share (force on i,
        lever arm from j) goes to cross slot c, c + 1, ... for its owner to
        gather. Returns the next free cross slot.
        """
        xi = self.state.p.x[i]
        ri = self.pass_radius(i)
        mi = self.state.p.mass[i]
        fi = ti.Vector([0.0, 0.0, 0.0])
        ti_ = ti.Vector([0.0, 0.0, 0.0])
        si = ti.Matrix.zero(float, 3, 3)
        fmi = 0.0
        for kk in range(self.state.row_start[cur, i], self.state.row_start[cur, i + 1]):
            j = self.state.nb_j[cur, kk]
            d = self.state.p.x[j] - xi
            dist2 = d.norm_sqr()
            rsum = ri + self.pass_radius(j)
            if ti.static(self.shape.grow):
                if self.model.regrow[None] and self.state.p.active[j] and \
                        (self.state.p.shrink[i] > 0.0 or self.state.p.shrink[j] > 0.0):
                    gap = ti.sqrt(dist2) - rsum          # order-free: atomic min is exact
                    ti.atomic_min(self.scratch.gap[i], gap)
                    ti.atomic_min(self.scratch.gap[j], gap)
            fs_new = ti.Vector([0.0, 0.0, 0.0])
            d0_new = 0.0
            fc = ti.Vector([0.0, 0.0, 0.0])
            arm_j = ti.Vector([0.0, 0.0, 0.0])
            if self.state.p.active[j] and dist2 < rsum * rsum:
                dist = ti.sqrt(dist2)
                nrm = d / dist
                delta = rsum - dist
                xc = xi + (ri - 0.5 * delta) * nrm
                arm_j = xc - self.state.p.x[j]
                vi = self.state.p.v[i] + self.state.p.w[i].cross(xc - xi)
                vj = self.state.p.v[j] + self.state.p.w[j].cross(arm_j)
                mj = self.state.p.mass[j]
                mc = mi * mj / (mi + mj)
                if ti.static(self.shape.memory):
                    d0_new = self.remembered(self.state.nb_d0[cur, kk], delta,
                                             self.state.p.born[i] or self.state.p.born[j])
                    delta -= d0_new
                kn = series(self.state.p.kn[i], self.state.p.kn[j])
                ks = series(self.state.p.ks[i], self.state.p.ks[j])
                if ti.static(self.shape.law != LINEAR):
                    rj = self.pass_radius(j)
                    kn, ks = hertz_secant(kn, ks, ri * rj / rsum, delta)
                cn = dashpot(self.model.beta_n[None], mc, kn)
                cs = dashpot(self.model.beta_s[None], mc, ks)
                if ti.static(self.shape.memory):
                    cn, cs = undamped_within(delta, cn, cs)
                fc, fs, slide = linear_law(nrm, delta, vj - vi, kn, ks, cn, cs,
                                           self.model.mu[None], self.state.nb_fs[cur, kk], dt_inc)
                if ti.static(self.shape.ledger):
                    self.add_losses(tid, threaded, nrm, vj - vi, ks, cn, cs,
                                    self.model.mu[None] * kn * delta, self.state.nb_fs[cur, kk],
                                    slide, dt_inc)
                fs_new = fs
                fi += fc
                ti_ += (xc - xi).cross(fc)
                if ti.static(self.shape.breakage):
                    si += (xc - xi).outer_product(fc)
                    fmi = ti.max(fmi, fc.norm())
                if ti.static(not threaded):
                    self.apply_share(j, fc, arm_j, False)
                elif j < hi:
                    self.apply_share(j, fc, arm_j, True)
            if ti.static(threaded):
                if j >= hi:
                    self.scratch.cross_j[c] = j
                    self.scratch.cross_fc[c] = fc
                    self.scratch.cross_arm[c] = arm_j
                    c += 1
            self.state.nb_fs[cur, kk] = fs_new
            if ti.static(self.shape.memory):
                self.state.nb_d0[cur, kk] = d0_new
        if ti.static(threaded):   # the worker owns ball i: plain read-modify-write
            self.state.p.f[i] = self.state.p.f[i] + fi
            if ti.static(self.shape.rotation):
                self.state.p.t[i] = self.state.p.t[i] + ti_
            if ti.static(self.shape.breakage):
                self.state.stress_sum[i] = self.state.stress_sum[i] + si
                self.state.max_force[i] = ti.max(self.state.max_force[i], fmi)
        else:                     # atomic in parallel tasks (demoted in serial code)
            self.state.p.f[i] += fi
            if ti.static(self.shape.rotation):
                self.state.p.t[i] += ti_
            if ti.static(self.shape.breakage):
                self.state.stress_sum[i] += si
                ti.atomic_max(self.state.max_force[i], fmi)
        return c

    @ti.func
    def apply_share(self, j, fc, arm_j, plain: ti.template()):
        """Ball j's share of a contact whose force on its partner is fc (lever arm
        from j): plain read-modify-write when one worker owns j, else atomic."""
        if ti.static(plain):
            self.state.p.f[j] = self.state.p.f[j] - fc
            if ti.static(self.shape.rotation):
                self.state.p.t[j] = self.state.p.t[j] - arm_j.cross(fc)
            if ti.static(self.shape.breakage):
                self.state.stress_sum[j] = self.state.stress_sum[j] - arm_j.outer_product(fc)
                self.state.max_force[j] = ti.max(self.state.max_force[j], fc.norm())
        else:
            self.state.p.f[j] -= fc
            if ti.static(self.shape.rotation):
                self.state.p.t[j] -= arm_j.cross(fc)
            if ti.static(self.shape.breakage):
                self.state.stress_sum[j] -= arm_j.outer_product(fc)
                ti.atomic_max(self.state.max_force[j], fc.norm())

    @ti.func
    def stress(self, i):
        """Average stress of ball i from its last force pass (compression positive),
        sigma = -(1/V) sym(sum_c (x_c - x_p) (x) F_c), taken for the ball's own size:
        volume from its radius and lever arms scaled from its contact radius to it,
        so a ball whose contact sphere is smaller (a growing or inscribed fragment)
        under a platen load F reads q = 0.9003 F / d^2 with its own d, whatever its
        contact radius (the arms are radial: x_c - x_p = (r_c - delta/2) n)."""
        r = self.state.p.radius[i]
        arm = 1.0
        if ti.static(self.shape.grow):
            arm = r / self.scratch.rc[i]
        S = self.state.stress_sum[i]
        return -(S + S.transpose()) * (0.5 * arm / (4.0 / 3.0 * ti.math.pi * r ** 3))

    @ti.func
    def reaches_strength(self, i):
        """Criterion of ball i: q >= 0.9 sigma_s, or max contact force >= sigma_s d^2."""
        hit = 0
        if ti.static(self.shape.breakage == Q_CRITERION):
            sigma = self.stress(i)
            dev = sigma - sigma.trace() / 3.0 * ti.Matrix.identity(float, 3)
            q = ti.sqrt((dev * dev).sum() / 3.0)
            hit = q >= Q_OVER_SIGMA * self.state.p.strength[i]
        if ti.static(self.shape.breakage == FORCE_CRITERION):
            d = 2.0 * self.state.p.radius[i]
            hit = self.state.max_force[i] >= self.state.p.strength[i] * d * d
        return hit
