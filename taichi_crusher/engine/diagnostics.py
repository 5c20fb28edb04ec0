"""Diagnostics for the host (a mixin of Engine): energies, stresses, contact
counts, the stiffness modes behind the time step, and the geometric queries
the breakage pass and the freeze make (free room around a ball, the overlaps
and strain energy of new fragments), and the time step's stability limit from the
stiffness modes. Kernels that read state; none moves it.
"""
import math

import numpy as np
import taichi as ti

from ..contact import LINEAR, hertz_stiffness, hertz_wall_stiffness, normal_energy, series

# what the host reads back from the kernels below, by name
ENERGIES = ti.types.struct(kinetic=ti.f64, rotational=ti.f64, gravity=ti.f64,
                           strain_pairs=ti.f64, strain_walls=ti.f64)
WALL_KINEMATICS = ti.types.struct(origin=ti.types.vector(3, ti.f64),
                                  frame=ti.types.matrix(3, 3, ti.f64),
                                  velocity=ti.types.vector(3, ti.f64))
FRESH_CONTACTS = ti.types.struct(worst_overlap=ti.f64, energy=ti.f64)


class Diagnostics:
    @ti.func
    def spring_energy(self, kn_a, kn_b, ks_a, ks_b, rstar, delta, fs):
        """Strain energy (J) of a contact at overlap delta > 0 with stored shear force
        fs, in the engine's law (moduli as Forces.contact_force takes them): the
        normal spring's (contact.normal_energy) plus |F_s|^2 / (2 K_s), K_s the
        shear stiffness now (k_t at delta under Hertz)."""
        kn = series(kn_a, kn_b)
        ks = series(ks_a, ks_b)
        if ti.static(self.shape.law != LINEAR):
            _sn, ks = hertz_stiffness(kn, ks, rstar, delta)
        shear = 0.0
        if ks > 0.0:        # Hertz at no overlap (a remembered contact within its birth
            shear = 0.5 * fs.norm_sqr() / ks      # overlap): no spring, fs = 0, no energy
        return normal_energy(self.shape.law, kn, rstar, delta) + shear

    @ti.func
    def mode_stiffness(self, kn_a, kn_b, ks_a, ks_b, rstar, mc, delta):
        """(K_n, K_s) of a contact or near contact for the time step's stiffness modes:
        the series stiffnesses (linear), or Hertz's tangent stiffnesses S_n, k_t at
        the larger of its overlap and the overlap of an impact at the engine's
        hertz_speed (contact.hertz_overlap), so that a contact that is about to
        form, or is still shallow, counts as the stiffness an impact would give it."""
        kn = series(kn_a, kn_b)
        ks = series(ks_a, ks_b)
        if ti.static(self.shape.law != LINEAR):
            v = self.model.hertz_speed[None]
            ref = (15.0 * mc * v * v / (16.0 * kn * ti.sqrt(rstar))) ** 0.4   # hertz_overlap
            kn, ks = hertz_stiffness(kn, ks, rstar, ti.max(delta, ref))
        return kn, ks

    @ti.func
    def partner(self, i, a, b):
        """Ball i's partner in the list pair (a, b) (rows hold j > a only, so a ball's
        pairs are in its own row and in earlier rows); -1 if the pair is not i's."""
        j = -1
        if a == i:
            j = b
        elif b == i:
            j = a
        return j

    @ti.kernel
    def stress_of(self, i: ti.i32) -> ti.types.matrix(3, 3, float):
        """stress(i) for the host (the breakage pass reads it for the balls that broke)."""
        return self.stress(i)

    @ti.kernel
    def stresses(self, out: ti.types.ndarray()):
        """stress(i) of every allocated slot into out (n, 3, 3) (snapshots)."""
        for i in range(self.state.n_alloc[None]):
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
        xi = self.state.p.x[i]
        free = self.pass_radius(i)
        cur = self.state.parity[None]
        for a in range(self.state.n_alloc[None]):
            for kk in range(self.state.row_start[cur, a], self.state.row_start[cur, a + 1]):
                j = self.partner(i, a, self.state.nb_j[cur, kk])
                if j >= 0 and self.state.p.active[j]:
                    ti.atomic_min(free, (self.state.p.x[j] - xi).norm() - self.pass_radius(j))
        time = self.state.time[None]
        ti.loop_config(serialize=True)
        for k in range(self.n_walls):
            if self.walls.active[k]:
                hit, _n, dist, _p = self.walls.closest(k, xi, free, time)
                if hit:
                    free = ti.min(free, dist)
        return free

    @ti.kernel
    def energies(self) -> ENERGIES:
        """Translational (kinetic) and rotational KE, gravity PE, pair and wall strain (J).

        Strain energy of a linear contact: K_n delta^2 / 2 + |F_s|^2 / (2 K_s).
        Gravity PE is -m g . x (zero at the origin).
        """
        ek = ti.f64(0.0)
        er = 0.0
        eg = 0.0
        ep = 0.0
        ew = 0.0
        cur = self.state.parity[None]
        time = self.state.time[None]
        for i in range(self.state.n_alloc[None]):
            if self.state.p.active[i]:
                m = self.state.p.mass[i]
                xi = self.state.p.x[i]
                ri = self.contact_radius(i, time)
                ek += 0.5 * m * self.state.p.v[i].norm_sqr()
                er += 0.5 * self.state.p.inertia[i] * self.state.p.w[i].norm_sqr()
                eg -= m * self.model.gravity[None].dot(xi)
                for kk in range(self.state.row_start[cur, i], self.state.row_start[cur, i + 1]):
                    j = self.state.nb_j[cur, kk]
                    rsum = ri + self.contact_radius(j, time)
                    dist = (self.state.p.x[j] - xi).norm()
                    if self.state.p.active[j] and dist < rsum:
                        rj = self.contact_radius(j, time)
                        delta = rsum - dist
                        if ti.static(self.shape.memory):
                            delta = ti.max(delta - self.state.nb_d0[cur, kk], 0.0)
                        ep += self.spring_energy(self.state.p.kn[i], self.state.p.kn[j],
                                                 self.state.p.ks[i], self.state.p.ks[j],
                                                 ri * rj / rsum, delta, self.state.nb_fs[cur, kk])
                for k in range(self.n_walls):
                    if self.walls.active[k]:
                        hit, nrm, dist, wp = self.walls.closest(k, xi, ri, time)
                        if hit:
                            delta = ri - dist
                            if ti.static(self.shape.memory):
                                delta = ti.max(delta - self.state.wall_d0[i, k], 0.0)
                            ew += self.spring_energy(self.state.p.kn_wall[i], self.walls.kn[k],
                                                     self.state.p.ks_wall[i], self.walls.ks[k], ri,
                                                     delta, self.state.wall_fs[i, k])
        return ENERGIES(kinetic=ek, rotational=er, gravity=eg, strain_pairs=ep, strain_walls=ew)

    @ti.kernel
    def wall_kinematics(self, k: ti.i32, time: float, point: ti.types.vector(3, ti.f64)) \
            -> WALL_KINEMATICS:
        """Origin, frame (columns: the wall's axes in the world) and velocity of the
        material point at ``point`` of wall k at ``time``."""
        origin, frame = self.walls.pose(k, time)
        v = self.walls.point_velocity(k, point, time)
        return WALL_KINEMATICS(origin=origin, frame=frame, velocity=v)

    @ti.func
    def is_fresh(self, i, birth):
        return self.state.p.generation[i] > 0 and self.state.p.birth_time[i] == birth

    @ti.kernel
    def fresh_contacts(self, birth: float, youngs: float) -> FRESH_CONTACTS:
        """(largest overlap / smaller radius, normal strain energy (J)) of the
        contacts, with balls and walls, of the fragments born at time ``birth``
        (generation > 0, birth_time == birth), the energy at their real stiffness
        kn = 4 R E (E = ``youngs``; a freeze has softened them) in series with
        the partner's: what the overlaps would release once the freeze ends (under
        Hertz, which has no freeze, at the balls' moduli as they are)."""
        worst = 0.0
        energy = 0.0
        cur = self.state.parity[None]
        time = self.state.time[None]
        for i in range(self.state.n_alloc[None]):
            if self.state.p.active[i]:
                fi = self.is_fresh(i, birth)
                ki = self.state.p.kn[i]
                if fi and ti.static(self.shape.law == LINEAR):
                    ki = 4.0 * self.state.p.radius[i] * youngs
                for kk in range(self.state.row_start[cur, i], self.state.row_start[cur, i + 1]):
                    j = self.state.nb_j[cur, kk]
                    fj = self.is_fresh(j, birth)
                    if self.state.p.active[j] and (fi or fj):
                        delta = self.pass_radius(i) + self.pass_radius(j) \
                            - (self.state.p.x[j] - self.state.p.x[i]).norm()
                        if delta > 0.0:
                            kj = self.state.p.kn[j]
                            if fj and ti.static(self.shape.law == LINEAR):
                                kj = 4.0 * self.state.p.radius[j] * youngs
                            ti.atomic_max(worst, delta / ti.min(self.state.p.radius[i],
                                                                self.state.p.radius[j]))
                            ri = self.pass_radius(i)
                            rj = self.pass_radius(j)
                            energy += normal_energy(self.shape.law, series(ki, kj),
                                                    ri * rj / (ri + rj), delta)
                if fi:
                    for k in range(self.n_walls):
                        if self.walls.active[k]:
                            hit, _n, dist, _p = self.walls.closest(k, self.state.p.x[i],
                                                                   self.pass_radius(i), time)
                            if hit:
                                delta = self.pass_radius(i) - dist
                                ti.atomic_max(worst, delta / self.state.p.radius[i])
                                energy += normal_energy(self.shape.law,
                                                        series(ki, self.walls.kn[k]),
                                                        self.pass_radius(i), delta)
        return FRESH_CONTACTS(worst_overlap=worst, energy=energy)

    @ti.kernel
    def strain_energy_of(self, i: ti.i32) -> float:
        """Normal strain energy 1/2 kn delta^2 (J) of ball i's contacts with balls and
        walls (the energy a parent holds when it fails)."""
        energy = 0.0
        cur = self.state.parity[None]
        xi = self.state.p.x[i]
        ri = self.pass_radius(i)
        for a in range(self.state.n_alloc[None]):
            for kk in range(self.state.row_start[cur, a], self.state.row_start[cur, a + 1]):
                j = self.partner(i, a, self.state.nb_j[cur, kk])
                if j >= 0 and self.state.p.active[j]:
                    delta = ri + self.pass_radius(j) - (self.state.p.x[j] - xi).norm()
                    if ti.static(self.shape.memory):
                        delta -= self.state.nb_d0[cur, kk]
                    if delta > 0.0:
                        rj = self.pass_radius(j)
                        energy += normal_energy(self.shape.law,
                                                series(self.state.p.kn[i], self.state.p.kn[j]),
                                                ri * rj / (ri + rj), delta)
        time = self.state.time[None]
        ti.loop_config(serialize=True)
        for k in range(self.n_walls):
            if self.walls.active[k]:
                hit, _n, dist, _p = self.walls.closest(k, xi, ri, time)
                if hit:
                    delta = ri - dist
                    if ti.static(self.shape.memory):
                        delta -= self.state.wall_d0[i, k]
                    if delta > 0.0:
                        energy += normal_energy(self.shape.law,
                                                series(self.state.p.kn_wall[i], self.walls.kn[k]),
                                                ri, delta)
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
        for i in range(self.state.n_alloc[None]):
            for a in range(6):
                for b in range(6):
                    out[i, a, b] = 0.0
        cur = self.state.parity[None]
        time = self.state.time[None]
        eye = ti.Matrix.identity(float, 3)
        ti.loop_config(serialize=True)
        for i in range(self.state.n_alloc[None]):
            if self.state.p.active[i]:
                xi = self.state.p.x[i]
                ri = self.contact_radius(i, time)
                for kk in range(self.state.row_start[cur, i], self.state.row_start[cur, i + 1]):
                    j = self.state.nb_j[cur, kk]
                    rj = self.contact_radius(j, time)
                    d = self.state.p.x[j] - xi
                    dist = d.norm()
                    if self.state.p.active[j] and dist < ri + rj + self.shape.skin and dist > 0.0:
                        n = d / dist
                        mi = self.state.p.mass[i]
                        mj = self.state.p.mass[j]
                        overlap = ri + rj - dist
                        if ti.static(self.shape.memory and self.shape.law != LINEAR):
                            overlap -= self.state.nb_d0[cur, kk]    # what the law sees
                        kn, ks = self.mode_stiffness(self.state.p.kn[i], self.state.p.kn[j],
                                                     self.state.p.ks[i], self.state.p.ks[j],
                                                     ri * rj / (ri + rj),
                                                     mi * mj / (mi + mj), overlap)
                        self.add_mode(out, i, n * ri, n, kn * (1.0 + mi / mj),
                                      ks * (1.0 + mi / mj), eye)
                        self.add_mode(out, j, -n * rj, -n, kn * (1.0 + mj / mi),
                                      ks * (1.0 + mj / mi), eye)
                for k in range(self.n_walls):
                    if self.walls.active[k]:
                        hit, nrm, dist, wp = self.walls.closest(k, xi, ri + self.shape.skin, time)
                        if hit:
                            overlap = ri - dist
                            if ti.static(self.shape.memory and self.shape.law != LINEAR):
                                overlap -= self.state.wall_d0[i, k]
                            kn, ks = self.mode_stiffness(self.state.p.kn_wall[i], self.walls.kn[k],
                                                         self.state.p.ks_wall[i], self.walls.ks[k],
                                                         ri, self.state.p.mass[i], overlap)
                            self.add_mode(out, i, nrm * ri, nrm, kn, ks, eye)

    @ti.func
    def add_mode(self, out: ti.template(), i, a, n, kn, ks, eye):
        """Add one contact's J^T D J, mass-weighted, to out[i] (stiffness_modes)."""
        D = ks * eye + (kn - ks) * n.outer_product(n)
        S = ti.Matrix([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        DS = -D @ S                           # translation-rotation block
        SDS = S.transpose() @ D @ S           # rotation block
        m = self.state.p.mass[i]
        inertia = self.state.p.inertia[i]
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
        cur = self.state.parity[None]
        for i in range(self.state.n_alloc[None]):
            if self.state.p.active[i]:
                for kk in range(self.state.row_start[cur, i], self.state.row_start[cur, i + 1]):
                    j = self.state.nb_j[cur, kk]
                    rsum = self.state.p.radius[i] + self.state.p.radius[j]
                    d2 = (self.state.p.x[j] - self.state.p.x[i]).norm_sqr()
                    if self.state.p.active[j] and d2 < rsum * rsum:
                        total += 1
        return total

    # ------------------------------------------------------------ the time step
    def verlet_limit(self, reference_speed):
        """The stability limit of velocity Verlet, 2 / omega_max (s), for the active
        balls' contacts now (the neighbour list must be current); inf without a ball.

        omega_i^2 is the largest eigenvalue of ball i's mass-weighted stiffness
        matrix, translation and rotation together, summed over its contacts and
        near contacts (stiffness_modes), and at least that of one contact
        with a rigid wall (max(kn, 3.5 ks) / m: a sliding contact point moves the
        ball and turns it, 1/m + r^2/I = 3.5/m), which a ball in free flight may
        meet (Hertz: at the overlap of an impact at ``reference_speed``). With ks = kn a
        ball with N contacts has a rotational mode near sqrt(2.5 N k / m), so the old
        rule dt = safety x sqrt(m / k) was stable only while safety < 1.26 / sqrt(N)
        (0.5 at N = 6.4); this one holds for any packing (tests/test_timestep.py).
        """
        n = int(self.state.n_alloc[None])
        if n == 0:
            return math.inf
        active = self.state.p.active.to_numpy()[:n] == 1
        if not active.any():
            return math.inf
        modes = np.zeros((n, 6, 6))
        self.stiffness_modes(modes)
        modes = modes[active] if self.shape.rotation else modes[active][:, :3, :3]
        lam = np.linalg.eigvalsh(modes)[:, -1]
        mass = self.state.p.mass.to_numpy()[:n][active]
        kn = self.state.p.kn_wall.to_numpy()[:n][active]
        ks = self.state.p.ks_wall.to_numpy()[:n][active]
        if self.shape.law != LINEAR:     # Hertz on a rigid wall at the reference impact's overlap
            kn, ks = hertz_wall_stiffness(kn, ks, self.state.p.radius.to_numpy()[:n][active], mass,
                                          reference_speed)
        single = np.maximum(kn, (3.5 if self.shape.rotation else 1.0) * ks)
        lam = np.maximum(lam, single / mass)
        return float(2.0 / math.sqrt(np.max(lam)))
