"""Dense-grid broadphase and the Verlet neighbour list (a mixin of Engine).

Grid: a counting sort of the active balls into cells of edge >= 2 r_max + skin,
so a ball's neighbours lie in its own and the 26 adjacent cells.

Neighbour list: half list (j > i) in CSR form, two buffers selected by a parity
flag. A rebuild counts rows into the spare buffer, sums them into row starts and
checks the pair capacity (on overflow it stops with the current list intact: the
host grows the engine and finishes the pending step), fills rows carrying each
pair's shear-spring history (and, relaxation 'memory', its birth overlap) over
from the old buffer, then flips the parity.
The step (step.py) runs these as its grid, count and fill phases.

Static walls get a list too: at each fill, every ball notes which static walls lie
within its radius plus the skin (Scratch.wall_near, a bit per wall); until the next
rebuild no ball moves more than half the skin, so the wall loop of the force pass
skips the others, which it would find out of reach. Moving walls are always tested.
"""
import taichi as ti

from ..walls import STATIC
from .status import PAIR_OVERFLOW

#: walls a ball's bit mask can hold; with more, every wall is tested every step
WALL_MASK_BITS = 31


class Grid:
    @ti.func
    def cell_of(self, x):
        lo = ti.Vector(self.shape.domain_lo)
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
            self.scratch.cell_count[cidx] = 0
        n = self.state.n_alloc[None]
        for i in range(n):
            if self.state.p.active[i]:
                cid = self.cell_id(self.cell_of(self.state.p.x[i]))
                # plain: one thread builds
                self.scratch.cell_count[cid] = self.scratch.cell_count[cid] + 1
        running = 0
        for cidx in range(self.n_cells):
            self.scratch.cell_start[cidx] = running
            running += self.scratch.cell_count[cidx]
            self.scratch.cell_count[cidx] = 0
        self.scratch.cell_start[self.n_cells] = running
        for i in range(n):
            if self.state.p.active[i]:
                cid = self.cell_id(self.cell_of(self.state.p.x[i]))
                slot = self.scratch.cell_start[cid] + self.scratch.cell_count[cid]
                self.scratch.cell_items[slot] = i
                # plain: one thread builds
                self.scratch.cell_count[cid] = self.scratch.cell_count[cid] + 1

    @ti.func
    def scan_row(self, i, fill: ti.template(), new, old):
        """Visit neighbours j > i within r_i + r_j + skin; count them or fill row i."""
        xi = self.state.p.x[i]
        ri = self.state.p.radius[i]
        base = self.cell_of(xi)
        count = 0
        k = self.state.row_start[new, i]
        for o in range(27):
            nb = base + ti.Vector([o // 9 - 1, (o // 3) % 3 - 1, o % 3 - 1])
            inside = 1
            for d in ti.static(range(3)):
                if nb[d] < 0 or nb[d] >= self.dims[d]:
                    inside = 0
            if inside:
                cid = self.cell_id(nb)
                for s in range(self.scratch.cell_start[cid], self.scratch.cell_start[cid + 1]):
                    j = self.scratch.cell_items[s]
                    if j > i:
                        cut = ri + self.state.p.radius[j] + self.shape.skin
                        if (self.state.p.x[j] - xi).norm_sqr() < cut * cut:
                            if ti.static(fill):
                                self.state.nb_j[new, k] = j
                                fs = ti.Vector([0.0, 0.0, 0.0])
                                d0 = 0.0
                                for m in range(self.state.row_start[old, i],
                                               self.state.row_start[old, i + 1]):
                                    if self.state.nb_j[old, m] == j:
                                        fs = self.state.nb_fs[old, m]
                                        if ti.static(self.shape.memory):
                                            d0 = self.state.nb_d0[old, m]
                                self.state.nb_fs[new, k] = fs
                                if ti.static(self.shape.memory):
                                    self.state.nb_d0[new, k] = d0
                                k += 1
                            else:
                                count += 1
        return count

    @ti.func
    def count_row(self, i, new, old):
        """Rebuild step 1, per row: the pair count of row i into row_start[new, i + 1]."""
        count = 0
        if self.state.p.active[i]:
            count = self.scan_row(i, False, new, old)
        self.state.row_start[new, i + 1] = count

    @ti.func
    def sum_row_starts(self, new, n):
        """Rebuild step 2 (serial): row counts -> row starts; PAIR_OVERFLOW if the
        pairs exceed the capacity (the current list stays intact)."""
        self.state.row_start[new, 0] = 0
        for i in range(n):
            self.state.row_start[new, i + 1] = (self.state.row_start[new, i + 1]
                                                + self.state.row_start[new, i])
        if self.state.row_start[new, n] > self.shape.pair_capacity:
            self.state.status[None] = PAIR_OVERFLOW

    @ti.func
    def fill_row(self, i, new, old):
        """Rebuild step 3, per row: the pairs of row i with their history; x_build;
        the static walls within reach."""
        if self.state.p.active[i]:
            self.scan_row(i, True, new, old)
        self.state.p.x_build[i] = self.state.p.x[i]
        self.note_near_walls(i)

    @ti.func
    def note_near_walls(self, i):
        """Scratch.wall_near[i]: bit k set when static wall k lies within ball i's
        radius plus the skin (it may touch it before the next rebuild)."""
        if ti.static(self.n_walls <= WALL_MASK_BITS):
            near = 0
            if self.state.p.active[i]:
                xi = self.state.p.x[i]
                reach = self.state.p.radius[i] + self.shape.skin
                for k in range(self.n_walls):
                    if self.walls.motion[k] == STATIC:
                        hit, _n, _d, _p = self.walls.closest(k, xi, reach, self.state.time[None])
                        if hit:
                            near |= 1 << k
            self.scratch.wall_near[i] = near

    @ti.kernel
    def note_near_walls_all(self):
        """note_near_walls for every allocated slot from where the balls are now (after a
        checkpoint's state is loaded: the list it saved has no wall masks)."""
        for i in range(self.state.n_alloc[None]):
            self.note_near_walls(i)

    @ti.func
    def may_touch(self, i, k):
        """Whether the force pass tests ball i against wall k: moving walls always, a
        static one when the last rebuild found it within reach."""
        ok = 1
        if ti.static(self.n_walls <= WALL_MASK_BITS):
            ok = self.walls.motion[k] != STATIC or (self.scratch.wall_near[i] >> k) & 1
        return ok

    @ti.func
    def flip_list(self, new):
        """Rebuild step 4 (serial): the new buffer becomes the current list."""
        self.state.parity[None] = new
        self.state.need_rebuild[None] = 0
        self.state.rebuilds[None] += 1
