"""Particle store: structure-of-arrays Taichi fields with a capacity.

Balls ``0 .. n-1`` are allocated; ``active[i] == 0`` marks a slot whose ball has
left (exited, replaced by fragments) and is skipped by every kernel. Fields
cannot be resized, so growing past the capacity means a new store (and a new
engine, whose kernels compile for the new fields); :meth:`to_numpy` and
:meth:`from_numpy` make that copy, and are also the test and output path.
"""
import numpy as np
import taichi as ti
from taichi.lang.util import to_numpy_type

vec3 = ti.types.vector(3, float)

#: Per-ball arrays and their trailing shape (besides the ball index).
BALL_ARRAYS = {
    "x": (3,), "v": (3,), "w": (3,), "f": (3,), "t": (3,),
    "x_build": (3,), "radius": (), "mass": (), "inertia": (), "kn": (), "ks": (),
    "strength": (), "generation": (), "active": (), "ident": (),
}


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
        self.strength = ti.field(float, c)             # drawn Weibull strength (Pa), 0: unbreakable
        self.generation = ti.field(ti.i32, c)          # 0 feed, +1 per split
        self.active = ti.field(ti.i32, c)
        self.ident = ti.field(ti.i32, c)               # stable id for logs and output
        self.n = 0                                     # allocated slots (host side)

    def to_numpy(self, n=None):
        """Dict of numpy arrays for slots 0..n-1 (default: all allocated)."""
        n = self.n if n is None else n
        return {name: getattr(self, name).to_numpy()[:n] for name in BALL_ARRAYS}

    def from_numpy(self, arrays):
        """Load arrays of equal length n <= capacity (missing ones are zero)."""
        n = len(arrays["x"])
        if n > self.capacity:
            raise ValueError(f"{n} balls exceed the store capacity {self.capacity}")
        for name, trailing in BALL_ARRAYS.items():
            field = getattr(self, name)
            full = np.zeros((self.capacity,) + trailing, dtype=to_numpy_type(field.dtype))
            if name in arrays:
                full[:n] = arrays[name]
            field.from_numpy(full)
        self.n = n
