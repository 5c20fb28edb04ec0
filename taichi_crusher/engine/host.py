"""Host-side operations on an engine's state (a mixin of Engine): the clock,
reuse by a new scene, the pair list for tests, renumbering the slots, copying
a smaller engine's state into a grown one, and the whole state as arrays (checkpoints).
"""
import numpy as np
import taichi as ti
from taichi.lang.field import Field
from taichi.lang.util import to_numpy_type


#: 0-d fields a grown engine takes over (the list state is rebuilt, not copied)
CARRIED_SCALARS = ("n_alloc", "time", "epoch_time", "epoch_step", "dt", "beta_n", "beta_s", "mu",
                   "alpha", "hertz_speed", "steps_done", "rebuilds", "exit_z", "exit_r2", "exited",
                   "check_breakage", "max_speed2", "regrow", "eject_unbreakable", "ejected")

#: scratch fields of the grid that every neighbour-list build writes before it reads them
SCRATCH = ("cell_count", "cell_start", "cell_items")


class Host:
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

    @ti.kernel
    def _clear_lists(self):
        for b, i in self.row_start:
            self.row_start[b, i] = 0
        for i, k in self.wall_fs:
            self.wall_fs[i, k] = ti.Vector([0.0, 0.0, 0.0])
        for i, k in self.wall_d0:
            self.wall_d0[i, k] = 0.0

    def reset(self, walls):
        """Empty the engine for a new scene with walls of the same shape."""
        self.walls.load(walls)
        self.wall_specs = list(walls)
        self.p.from_numpy({"x": np.zeros((0, 3))})
        self._clear_lists()
        for name in ("n_alloc", "status", "bad_ball", "steps_done", "epoch_step", "rebuilds",
                     "parity", "exited", "broken_count", "regrow", "eject_unbreakable",
                     "ejected"):
            getattr(self, name)[None] = 0
        self.exit_z[None] = -np.inf
        self.max_speed2[None] = np.inf
        self.exit_r2[None] = 0.0
        self.check_breakage[None] = 1
        self.walls.frozen[None] = 0
        for name in ("time", "epoch_time", "dt", "beta_n", "beta_s", "mu", "alpha", "hertz_speed"):
            getattr(self, name)[None] = 0.0
        self.disp_part.fill(0.0)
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
        balls; pairs with a ball that has left (inactive) are dropped, so a slot
        freed by Simulation.compact starts without history. The list is rebuilt
        at the next step. Idents do not change.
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
        if self.memory:
            wd0 = self.wall_d0.to_numpy()
            wd0[:n] = wd0[order]
            self.wall_d0.from_numpy(wd0)
        new_of = np.empty(n, np.int64)
        new_of[order] = np.arange(n)
        cur = int(self.parity[None])
        start = self.row_start.to_numpy()[cur, : n + 1]
        npairs = int(start[-1])
        rows = np.repeat(np.arange(n), np.diff(start))
        cols = self.nb_j.to_numpy()[cur, :npairs]
        live = (data["active"][rows] == 1) & (data["active"][cols] == 1)
        rows, cols = new_of[rows[live]], new_of[cols[live]]
        fs = self.nb_fs.to_numpy()[cur, :npairs][live]
        d0 = self.nb_d0.to_numpy()[cur, :npairs][live] if self.memory else None
        npairs = len(rows)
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
        if self.memory:                         # a birth overlap has no direction
            nbd = self.nb_d0.to_numpy()
            nbd[cur, :npairs] = d0[by_row]
            self.nb_d0.from_numpy(nbd)
        self.need_rebuild[None] = 1

    def empty_rows(self, lo, hi):
        """Slots lo..hi-1 are new since the pair list was built: their rows of the
        current list hold no pairs (the next rebuild finds no history for them;
        without this a row beyond the last build's ball count would read what an
        older build, with more balls, left there)."""
        cur = int(self.parity[None])
        rs = self.row_start.to_numpy()
        rs[cur, lo + 1: hi + 1] = rs[cur, lo]
        self.row_start.from_numpy(rs)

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
        if self.memory:
            wd0 = np.zeros((self.capacity, max(self.n_walls, 1)), real)
            wd0[:n] = other.wall_d0.to_numpy()[:n]
            self.wall_d0.from_numpy(wd0)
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
            if self.memory:
                nbd = np.zeros((2, self.pair_capacity), real)
                nbd[0, :npairs] = other.nb_d0.to_numpy()[cur, :npairs]
                self.nb_d0.from_numpy(nbd)
            self.parity[None] = 0
        self.need_rebuild[None] = 1

    def state_fields(self):
        """{'engine.<name>' | 'walls.<name>': field}: every Taichi field of the engine and
        its wall set but the particle store (packed apart) and the grid's scratch."""
        out = {}
        for prefix, obj, skip in (("engine", self, SCRATCH), ("walls", self.walls, ())):
            for name, value in vars(obj).items():
                if isinstance(value, Field) and name not in skip:
                    out[f"{prefix}.{name}"] = value
        return out

    def state_arrays(self):
        """The engine's whole state as {name: array}: 'p.<name>' (the store's packed
        copy), 'engine.<name>', 'walls.<name>' and '<owner>.<name>.<member>' for struct
        fields. Per-ball arrays stop at the allocated slots and neighbour-list arrays at
        the longest list built: the parts a run can read (load_state_arrays puts zeros
        beyond, where the engine writes before it reads)."""
        n, rows = int(self.n_alloc[None]), int(self.row_start.to_numpy().max())
        arrays = {f"p.{name}": values for name, values in self.p.to_numpy(self.p.n).items()}
        for key, f in self.state_fields().items():
            data = f.to_numpy()
            if isinstance(data, dict):                 # a struct field: its members
                for member, values in data.items():
                    arrays[f"{key}.{member}"] = values
            elif data.ndim and data.shape[0] == self.capacity:
                arrays[key] = data[:n]
            elif data.ndim and data.shape[0] == self.pair_capacity:
                arrays[key] = data[:rows]
            elif data.ndim > 1 and data.shape[:2] == (2, self.pair_capacity):
                arrays[key] = data[:, :rows]
            else:
                arrays[key] = data
        return arrays

    def load_state_arrays(self, arrays, store_n):
        """Load ``state_arrays()`` of an engine of the same capacities back; KeyError
        naming a field the arrays lack."""
        self.p.from_numpy({name[2:]: v for name, v in arrays.items() if name.startswith("p.")})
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
        self.p.n = int(store_n)
