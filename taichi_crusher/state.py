"""Particle store: structure-of-arrays Taichi fields with a capacity.

Balls ``0 .. n-1`` are allocated; ``active[i] == 0`` marks a slot whose ball has
left (exited, replaced by fragments) and is skipped by every kernel. Fields
cannot be resized, so growing past the capacity means a new store (and a new
engine, whose kernels compile for the new fields); :meth:`to_numpy` and
:meth:`from_numpy` make that copy, and are also the test and output path.
"""
import math

import numpy as np
import taichi as ti
from taichi.lang.util import to_numpy_type

#: Per-ball arrays by kind (each a field of the same name).
VECTORS = ("x", "v", "w", "f", "t", "x_build")
SCALARS = ("radius", "mass", "inertia", "kn", "ks", "kn_wall", "ks_wall", "strength", "exit_time",
           "grow0", "birth_time", "relax_until", "shrink")
INTEGERS = ("generation", "active", "ident", "born")


def ball_columns(x, radius, v, w, mass, material, model, strength, generation, ident0):
    """The store's columns of k new balls (centres x (k, 3) m, radii (k,) m; velocities,
    masses (default density x volume), strengths and generations None: zero / default),
    with material's stiffnesses for the contact model, idents from ident0."""
    k = len(x)
    new = {
        "x": x, "v": np.zeros((k, 3)) if v is None else np.asarray(v, float).reshape(k, 3),
        "w": np.zeros((k, 3)) if w is None else np.asarray(w, float).reshape(k, 3),
        "x_build": x, "radius": radius,
        "mass": material.density * 4.0 / 3.0 * math.pi * radius ** 3 if mass is None
        else np.asarray(mass, float).reshape(k),
        **dict(zip(("kn", "ks"), material.moduli(radius, model))),
        "strength": np.zeros(k) if strength is None else np.asarray(strength, float),
        "generation": np.zeros(k, np.int32) if generation is None
        else np.asarray(generation, np.int32).reshape(k),
        "active": np.ones(k, np.int32),
        "ident": np.arange(ident0, ident0 + k, dtype=np.int32),
    }
    new["inertia"] = 0.4 * new["mass"] * radius ** 2
    new["kn_wall"], new["ks_wall"] = new["kn"], new["ks"]
    return new


def appended(old, new):
    """The store's arrays ``old`` (to_numpy) with the balls of ``new`` (some columns) after
    them; a column new lacks is zero for them."""
    k = len(new["x"])

    def column(name):
        shape = (k,) + old[name].shape[1:]
        extra = new[name] if name in new else np.zeros(shape, old[name].dtype)
        return np.concatenate([old[name], np.broadcast_to(extra, shape)])
    return {name: column(name) for name in old}


@ti.data_oriented
class ParticleStore:
    """Fields for ``capacity`` balls (SI units: m, m/s, rad/s, kg, kg m^2, N/m, Pa)."""

    def __init__(self, capacity):
        self.capacity = int(capacity)
        c = self.capacity
        self.x = ti.Vector.field(3, float, c)          # centre
        self.v = ti.Vector.field(3, float, c)          # velocity
        self.w = ti.Vector.field(3, float, c)          # angular velocity
        self.f = ti.Vector.field(3, float, c)          # force of the last evaluation
        self.t = ti.Vector.field(3, float, c)          # torque of the last evaluation
        self.x_build = ti.Vector.field(3, float, c)    # centre when the neighbour list was built
        self.radius = ti.field(float, c)
        self.mass = ti.field(float, c)
        self.inertia = ti.field(float, c)              # 2/5 m R^2
        self.kn = ti.field(float, c)                   # ball normal stiffness (4 R E)
        self.ks = ti.field(float, c)                   # ball shear stiffness
        self.kn_wall = ti.field(float, c)              # stiffness against walls (= kn, except
        self.ks_wall = ti.field(float, c)              # for fragments in a freeze)
        self.strength = ti.field(float, c)             # drawn Weibull strength (Pa), 0: unbreakable
        self.exit_time = ti.field(float, c)            # time it left through the exit (s), 0: not
        self.generation = ti.field(ti.i32, c)          # 0 feed, +1 per split
        self.active = ti.field(ti.i32, c)
        self.ident = ti.field(ti.i32, c)               # stable id for logs and output
        # relaxation 'memory': 1 from a fragment's birth to the end of the first force
        # pass after it, in which every contact it has stores its birth overlap
        self.born = ti.field(ti.i32, c)
        # fragments: birth time (s); relaxation 'grow': contact radius / radius at
        # birth and the time it reaches the full radius (s)
        self.grow0 = ti.field(float, c)
        self.birth_time = ti.field(float, c)
        self.relax_until = ti.field(float, c)
        # relaxation 'inscribed': 1 - contact radius / radius for good (0: none), so that
        # a fragment's contact sphere fits inside its parent's while it keeps its mass
        self.shrink = ti.field(float, c)
        self.n = 0                                     # allocated slots (host side)

    def to_numpy(self, n=None):
        """Dict of numpy arrays for slots 0..n-1 (default: all allocated)."""
        n = self.n if n is None else int(n)
        real = to_numpy_type(self.radius.dtype)
        vec = np.zeros((max(n, 1), len(VECTORS), 3), real)
        sca = np.zeros((max(n, 1), len(SCALARS)), real)
        ints = np.zeros((max(n, 1), len(INTEGERS)), np.int32)
        if n:
            self._dump(n, vec, sca, ints)
        out = {name: vec[:n, k] for k, name in enumerate(VECTORS)}
        out.update({name: sca[:n, k] for k, name in enumerate(SCALARS)})
        out.update({name: ints[:n, k] for k, name in enumerate(INTEGERS)})
        return out

    def from_numpy(self, arrays):
        """Load arrays of equal length n <= capacity into slots 0..n-1 (missing ones: zero).

        Slots n..capacity-1 are cleared (inactive).
        """
        n = len(arrays["x"])
        if n > self.capacity:
            raise ValueError(f"{n} balls exceed the store capacity {self.capacity}")
        real = to_numpy_type(self.radius.dtype)
        vec = np.zeros((max(n, 1), len(VECTORS), 3), real)
        sca = np.zeros((max(n, 1), len(SCALARS)), real)
        ints = np.zeros((max(n, 1), len(INTEGERS)), np.int32)
        for k, name in enumerate(VECTORS):
            if name in arrays:
                vec[:n, k] = arrays[name]
        for k, name in enumerate(SCALARS):
            if name in arrays:
                sca[:n, k] = arrays[name]
        for k, name in enumerate(INTEGERS):
            if name in arrays:
                ints[:n, k] = arrays[name]
        self._load(n, vec, sca, ints)
        self.n = n

    @ti.kernel
    def _dump(self, n: ti.i32, vec: ti.types.ndarray(), sca: ti.types.ndarray(),
              ints: ti.types.ndarray()):
        for i in range(n):
            for k in ti.static(range(len(VECTORS))):
                value = ti.static(getattr(self, VECTORS[k]))[i]
                for d in ti.static(range(3)):
                    vec[i, k, d] = value[d]
            for k in ti.static(range(len(SCALARS))):
                sca[i, k] = ti.static(getattr(self, SCALARS[k]))[i]
            for k in ti.static(range(len(INTEGERS))):
                ints[i, k] = ti.static(getattr(self, INTEGERS[k]))[i]

    @ti.kernel
    def _load(self, n: ti.i32, vec: ti.types.ndarray(), sca: ti.types.ndarray(),
              ints: ti.types.ndarray()):
        for i in range(self.capacity):
            if i < n:
                for k in ti.static(range(len(VECTORS))):
                    ti.static(getattr(self, VECTORS[k]))[i] = ti.Vector(
                        [vec[i, k, 0], vec[i, k, 1], vec[i, k, 2]])
                for k in ti.static(range(len(SCALARS))):
                    ti.static(getattr(self, SCALARS[k]))[i] = sca[i, k]
                for k in ti.static(range(len(INTEGERS))):
                    ti.static(getattr(self, INTEGERS[k]))[i] = ints[i, k]
            else:
                for k in ti.static(range(len(VECTORS))):
                    ti.static(getattr(self, VECTORS[k]))[i] = ti.Vector([0.0, 0.0, 0.0])
                for k in ti.static(range(len(SCALARS))):
                    ti.static(getattr(self, SCALARS[k]))[i] = 0.0
                for k in ti.static(range(len(INTEGERS))):
                    ti.static(getattr(self, INTEGERS[k]))[i] = 0
