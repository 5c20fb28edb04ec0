"""Host-side operations on an engine's state (a mixin of Engine): the clock,
reuse by a new scene, the pair list for tests, renumbering the slots, copying
a smaller engine's state into a grown one, and the whole state as arrays (checkpoints).
"""
import math

import numpy as np
import taichi as ti
from taichi.lang.util import to_numpy_type

from .fields import fields_of
from .status import NON_FINITE, STALLED, STATUS_TEXT


class Host:
    def set_clock(self, time=None, dt=None, steps=None):
        """Set the time, the step and / or the step count from the host; starts a new epoch."""
        if time is not None:
            self.state.time[None] = time
        if dt is not None:
            self.state.dt[None] = dt
        if steps is not None:
            self.state.steps_done[None] = steps
        self.state.epoch_time[None] = self.state.time[None]
        self.state.epoch_step[None] = self.state.steps_done[None]

    @ti.kernel
    def _clear_lists(self):
        for b, i in self.state.row_start:
            self.state.row_start[b, i] = 0
        for i, k in self.state.wall_fs:
            self.state.wall_fs[i, k] = ti.Vector([0.0, 0.0, 0.0])
        for i, k in self.state.wall_d0:
            self.state.wall_d0[i, k] = 0.0

    def reset(self, walls):
        """Empty the engine for a new scene with walls of the same shape."""
        self.walls.load(walls)
        self.wall_specs = list(walls)
        self.state.p.from_numpy({"x": np.zeros((0, 3))})
        self._clear_lists()
        self.state.start()
        self.model.defaults()
        self.walls.frozen[None] = 0

    # ------------------------------------------------------------------ host side
    def pairs(self):
        """Current neighbour pairs (i, j), i < j, as an (P, 2) int array (for tests)."""
        cur = int(self.state.parity[None])
        n = int(self.state.n_alloc[None])
        start = self.state.row_start.to_numpy()[cur, : n + 1]
        nbj = self.state.nb_j.to_numpy()[cur, : start[-1]]
        rows = np.repeat(np.arange(n), np.diff(start))
        return np.column_stack([rows, nbj])

    def cell_order(self):
        """Allocated slots ordered by grid cell (x-major, as the grid numbers its
        cells), inactive slots last; a stable sort, so balls of one cell keep
        their relative order."""
        n = int(self.state.n_alloc[None])
        data = self.state.p.to_numpy(n)
        lo = np.asarray(self.shape.domain_lo)
        ix = np.floor((data["x"] - lo) / self.cell_size).astype(np.int64)
        ix = np.clip(ix, 0, np.asarray(self.dims) - 1)
        cid = (ix[:, 0] * self.dims[1] + ix[:, 1]) * self.dims[2] + ix[:, 2]
        cid[data["active"] == 0] = self.n_cells
        return np.argsort(cid, kind="stable")

    def permute(self, order):
        """Renumber the allocated slots: new slot k holds old slot order[k].

        Ball data, wall contact history and the pair list (with its shear
        history, re-oriented where a pair's lower slot changes) move with the
        balls; pairs with a ball that has left (inactive) are dropped, so a slot
        freed by Simulation.compact starts without history. The list is rebuilt
        at the next step. Idents do not change.
        """
        n = int(self.state.n_alloc[None])
        order = np.asarray(order, np.int64)
        if not np.array_equal(np.sort(order), np.arange(n)):
            raise ValueError("permute: order must be a permutation of the allocated slots")
        if int(self.state.broken_count[None]):
            raise RuntimeError("permute: broken balls are pending (handle them first)")
        data = self.state.p.to_numpy(n)
        self.state.p.from_numpy({name: values[order] for name, values in data.items()})
        wfs = self.state.wall_fs.to_numpy()
        wfs[:n] = wfs[order]
        self.state.wall_fs.from_numpy(wfs)
        if self.shape.memory:
            wd0 = self.state.wall_d0.to_numpy()
            wd0[:n] = wd0[order]
            self.state.wall_d0.from_numpy(wd0)
        new_of = np.empty(n, np.int64)
        new_of[order] = np.arange(n)
        cur = int(self.state.parity[None])
        start = self.state.row_start.to_numpy()[cur, : n + 1]
        npairs = int(start[-1])
        rows = np.repeat(np.arange(n), np.diff(start))
        cols = self.state.nb_j.to_numpy()[cur, :npairs]
        live = (data["active"][rows] == 1) & (data["active"][cols] == 1)
        rows, cols = new_of[rows[live]], new_of[cols[live]]
        fs = self.state.nb_fs.to_numpy()[cur, :npairs][live]
        d0 = self.state.nb_d0.to_numpy()[cur, :npairs][live] if self.shape.memory else None
        npairs = len(rows)
        flip = rows > cols                      # the history is stored as the force on the row ball
        rows, cols = np.where(flip, cols, rows), np.where(flip, rows, cols)
        fs = np.where(flip[:, None], -fs, fs)
        by_row = np.lexsort((cols, rows))
        rs = self.state.row_start.to_numpy()
        rs[cur, 0] = 0
        rs[cur, 1: n + 1] = np.cumsum(np.bincount(rows, minlength=n))
        rs[cur, n + 1:] = npairs
        nbj = self.state.nb_j.to_numpy()
        nbj[cur, :npairs] = cols[by_row]
        nbf = self.state.nb_fs.to_numpy()
        nbf[cur, :npairs] = fs[by_row]
        self.state.row_start.from_numpy(rs)
        self.state.nb_j.from_numpy(nbj)
        self.state.nb_fs.from_numpy(nbf)
        if self.shape.memory:                         # a birth overlap has no direction
            nbd = self.state.nb_d0.to_numpy()
            nbd[cur, :npairs] = d0[by_row]
            self.state.nb_d0.from_numpy(nbd)
        self.state.need_rebuild[None] = 1

    def free_slots(self, keep):
        """Free the slots from ``keep`` on (balls that left, which sort_balls put last):
        the allocation ends at keep and their wall contact histories are cleared."""
        n = int(self.state.n_alloc[None])
        wfs = self.state.wall_fs.to_numpy()
        wfs[keep:n] = 0.0
        self.state.wall_fs.from_numpy(wfs)
        if self.shape.memory:
            wd0 = self.state.wall_d0.to_numpy()
            wd0[keep:n] = 0.0
            self.state.wall_d0.from_numpy(wd0)
        self.state.n_alloc[None] = keep

    def empty_rows(self, lo, hi):
        """Slots lo..hi-1 are new since the pair list was built: their rows of the
        current list hold no pairs (the next rebuild finds no history for them;
        without this a row beyond the last build's ball count would read what an
        older build, with more balls, left there)."""
        cur = int(self.state.parity[None])
        rs = self.state.row_start.to_numpy()
        rs[cur, lo + 1: hi + 1] = rs[cur, lo]
        self.state.row_start.from_numpy(rs)

    def copy_from(self, other):
        """Copy balls, scalars, wall state and contact history from ``other``."""
        n = int(other.state.n_alloc[None])
        self.state.p.from_numpy(other.state.p.to_numpy(n))
        self.model.set(other.model.values())
        for name in self.state.CARRIED:
            getattr(self.state, name)[None] = getattr(other.state, name)[None]
        for name in ("active", "force", "torque", "power", "work", "impulse", "gyration",
                     "frozen", "frozen_time"):
            getattr(self.walls, name).copy_from(getattr(other.walls, name))
        self.walls.pose_valid[None] = 0
        real = to_numpy_type(self.state.wall_fs.dtype)
        wfs = np.zeros((self.shape.capacity, max(self.n_walls, 1), 3), real)
        wfs[:n] = other.state.wall_fs.to_numpy()[:n]
        self.state.wall_fs.from_numpy(wfs)
        if self.shape.memory:
            wd0 = np.zeros((self.shape.capacity, max(self.n_walls, 1)), real)
            wd0[:n] = other.state.wall_d0.to_numpy()[:n]
            self.state.wall_d0.from_numpy(wd0)
        # carry the current neighbour list into buffer 0 (so a rebuild finds its history)
        cur = int(other.state.parity[None])
        start = other.state.row_start.to_numpy()[cur, : n + 1]
        npairs = int(start[-1])
        if npairs <= self.shape.pair_capacity:
            rs = np.zeros((2, self.shape.capacity + 1), np.int32)
            rs[0, : n + 1] = start
            rs[0, n + 1:] = npairs
            nbj = np.zeros((2, self.shape.pair_capacity), np.int32)
            nbj[0, :npairs] = other.state.nb_j.to_numpy()[cur, :npairs]
            nbf = np.zeros((2, self.shape.pair_capacity, 3), real)
            nbf[0, :npairs] = other.state.nb_fs.to_numpy()[cur, :npairs]
            self.state.row_start.from_numpy(rs)
            self.state.nb_j.from_numpy(nbj)
            self.state.nb_fs.from_numpy(nbf)
            if self.shape.memory:
                nbd = np.zeros((2, self.shape.pair_capacity), real)
                nbd[0, :npairs] = other.state.nb_d0.to_numpy()[cur, :npairs]
                self.state.nb_d0.from_numpy(nbd)
            self.state.parity[None] = 0
        self.state.need_rebuild[None] = 1

    def state_fields(self):
        """{'model.<name>' | 'state.<name>' | 'walls.<name>': field}: every Taichi field
        of the engine's Model and State and of its wall set; the particle store is packed
        apart and Scratch is never saved (fields.py)."""
        return {f"{prefix}.{name}": f
                for prefix, obj in (("model", self.model), ("state", self.state),
                                    ("walls", self.walls))
                for name, f in fields_of(obj).items()}

    def state_arrays(self):
        """The engine's whole state as {name: array}: 'p.<name>' (the store's packed
        copy), 'model.<name>', 'state.<name>', 'walls.<name>' and '<owner>.<name>.<member>'
        for struct fields. Per-ball arrays stop at the allocated slots and neighbour-list arrays at
        the longest list built: the parts a run can read (load_state_arrays puts zeros
        beyond, where the engine writes before it reads)."""
        n, rows = int(self.state.n_alloc[None]), int(self.state.row_start.to_numpy().max())
        p = self.state.p
        arrays = {f"p.{name}": values for name, values in p.to_numpy(p.n).items()}
        for key, f in self.state_fields().items():
            data = f.to_numpy()
            if isinstance(data, dict):                 # a struct field: its members
                for member, values in data.items():
                    arrays[f"{key}.{member}"] = values
            elif data.ndim and data.shape[0] == self.shape.capacity:
                arrays[key] = data[:n]
            elif data.ndim and data.shape[0] == self.shape.pair_capacity:
                arrays[key] = data[:rows]
            elif data.ndim > 1 and data.shape[:2] == (2, self.shape.pair_capacity):
                arrays[key] = data[:, :rows]
            else:
                arrays[key] = data
        return arrays

    def load_state_arrays(self, arrays, store_n):
        """Load ``state_arrays()`` of an engine of the same capacities back; KeyError
        naming a field the arrays lack."""
        self.state.p.from_numpy({name[2:]: v for name, v in arrays.items()
                                 if name.startswith("p.")})
        for key, f in self.state_fields().items():
            members = [k for k in arrays if k.startswith(key + ".")]
            if key in arrays:
                saved = arrays[key]
                full = np.zeros(tuple(f.shape) + saved.shape[len(f.shape):], saved.dtype)
                full[tuple(slice(0, k) for k in saved.shape)] = saved
                f.from_numpy(full)
            elif members:                                   # a struct field
                f.from_numpy({k[len(key) + 1:]: arrays[k] for k in members})
            else:
                raise KeyError(key)
        self.state.p.n = int(store_n)
        self.note_near_walls_all()

    def stop_text(self, status):
        """What stopped the step with ``status`` (an error: not OK, not a pair overflow):
        its STATUS_TEXT, with the ball that caused it."""
        if status == STALLED:
            return STATUS_TEXT[STALLED]
        i = int(self.state.bad_ball[None])
        p = self.state.p
        x, v = p.x[i].to_numpy(), p.v[i].to_numpy()
        hint = ""
        if self.shape.breakage and float(p.strength[i]) == 0.0 and status != NON_FINITE:
            hint = ("; this ball cannot break (below the comminution limit d_min): one nipped "
                    "by rigid walls in a gap smaller than itself, alone or in a bridge of "
                    "such balls, is squeezed out at the speed the closing gap forces on it")
        bound = math.sqrt(float(self.model.max_speed2[None]))
        return (f"ball {int(p.ident[i])} (slot {i}, radius {p.radius[i]:.4g} m) at x = {x}, "
                f"v = {v}: " + str(STATUS_TEXT.get(status, status)).format(bound=bound) + hint)

    def ejected_rows(self, seen):
        """A row (exit time, ident, diameter in mm, mass, speed, position) for each ball
        taken out past the speed bound (Model.eject_unbreakable) whose ident is not in
        ``seen``."""
        b = self.state.p.to_numpy(int(self.state.n_alloc[None]))
        fast = np.sum(b["v"] ** 2, axis=1) > float(self.model.max_speed2[None])
        return [dict(time_s=float(b["exit_time"][i]), ident=int(b["ident"][i]),
                     diameter_mm=2e3 * float(b["radius"][i]), mass_kg=float(b["mass"][i]),
                     speed_m_s=float(np.linalg.norm(b["v"][i])), x_m=float(b["x"][i][0]),
                     y_m=float(b["x"][i][1]), z_m=float(b["x"][i][2]))
                for i in np.flatnonzero((b["active"] == 0) & (b["exit_time"] > 0) & fast &
                                        (b["strength"] == 0.0))
                if int(b["ident"][i]) not in seen]

    def take_broken(self):
        """The slots that reached their strength in the last step (sorted), cleared."""
        count = int(self.state.broken_count[None])
        if not count:
            return np.zeros(0, np.int32)
        slots = np.unique(self.state.broken.to_numpy()[:count])
        self.state.broken_count[None] = 0
        return slots
