"""The Engine: one scene's Taichi fields at a fixed capacity, in three objects
(fields.py: the Model of constants, the State the step evolves, the Scratch it works
in), and the mixins that work on them (one job each):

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
from .drivers import Drivers
from .fields import Model, Scratch, State
from .forces import Forces
from .grid import Grid
from .host import Host
from .step import Step

MAX_CELLS_PER_BALL, MIN_CELL_CAP = 64, 1 << 18   # grid size cap (cells per ball slot, floor)


@ti.data_oriented
class Engine(Grid, Forces, Step, Drivers, Diagnostics, Host):
    """Fields and kernels for one scene.

    shape: what the compiled kernels depend on (shape.py: capacity, pair capacity, the
    walls' rows, domain, grid, skin, switches, workers, contact law, memory); the kernels
    read it as self.shape, compile-time constants. walls: the wall specs, of that shape.
    The grid's cell size (the shape's, coarsened to cap the cell count), dims and cell
    count are derived here.
    """

    def __init__(self, shape, walls):
        if WallSet.shape_of(walls) != shape.walls:
            raise ValueError(f"walls of shape {WallSet.shape_of(walls)} for an engine of "
                             f"shape {shape.walls}")
        self.shape = shape
        self.wall_specs = list(walls)
        # A dense grid over a large domain with small balls would hold more cells
        # than balls by orders of magnitude; coarser cells stay correct (any cell
        # >= 2 r_max + skin is), so cap the count.
        extent = np.subtract(shape.domain_hi, shape.domain_lo)
        max_cells = max(MAX_CELLS_PER_BALL * shape.capacity, MIN_CELL_CAP)
        self.cell_size = max(shape.cell_size, float(np.cbrt(np.prod(extent) / max_cells)))
        self.dims = tuple(int(d) for d in np.maximum(np.ceil(extent / self.cell_size), 1))
        self.n_cells = int(np.prod(self.dims))
        self.on_cpu = ti.lang.impl.current_cfg().arch == ti.cpu

        # The balls' store first, then the wall set, then the rest, in the order the
        # fields had before they were grouped: Taichi closes a tree of fields when one of
        # them is first written (WallSet writes its specs), and which fields share a
        # tree changes what LLVM may assume of their aliasing, and with it the last bits
        # of the wall-power sums (fused multiply-adds); in this order every output is
        # the same bit for bit.
        p = ParticleStore(shape.capacity)
        self.walls = WallSet(self.wall_specs)
        self.n_walls = self.walls.count
        self.model = Model()
        self.state = State(shape, self.n_walls, p)
        self.scratch = Scratch(shape, self.n_walls, self.n_cells)
        self.model.defaults()
        self.state.start()
