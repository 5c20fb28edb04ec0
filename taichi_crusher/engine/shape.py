"""An engine's shape: everything its compiled kernels depend on, in one frozen object.
Equal shapes can share an engine (pool.py); growing past the capacity is the same shape
with a larger capacity (dataclasses.replace)."""
from dataclasses import dataclass

from ..contact import LINEAR
from ..walls import WallSet
from .drivers import default_workers
from .status import NO_BREAKAGE


@dataclass(frozen=True)
class Shape:
    """capacity: ball slots; pair_capacity: neighbour pairs; walls: WallSet.shape_of of the
    wall specs (how many rows and segments the wall fields hold); domain_lo/hi: the box
    (m) every ball centre must stay in; cell_size: the grid cell edge asked for (>= 2 max
    radius + skin, m; the engine may coarsen it); skin: Verlet skin (m); rotation,
    local_damping, breakage, grow: structural switches compiled in or out (grow: scaled
    contact radii); workers: threaded workers, one per CPU thread of the runtime unless
    given; law: the contact law (contact.LINEAR or contact.HERTZ_MINDLIN); memory:
    contacts remember the overlap they were born with (relaxation 'memory'); ledger: the
    energy ledger compiled in (fields.LEDGER: the contacts' losses, breakages, exits). No
    field has a default here (workers has none that is right for every machine):
    Shape.of fills them in and normalises the types."""
    capacity: int
    pair_capacity: int
    walls: tuple
    domain_lo: tuple
    domain_hi: tuple
    cell_size: float
    skin: float
    rotation: bool
    local_damping: bool
    breakage: int
    grow: bool
    workers: int
    law: int
    memory: bool
    ledger: bool

    @classmethod
    def of(cls, capacity, pair_capacity, walls, domain_lo, domain_hi, cell_size, skin,
           rotation=True, local_damping=False, breakage=NO_BREAKAGE, grow=False, workers=None,
           law=LINEAR, memory=False, ledger=False):
        """The shape of a scene with these wall specs and settings (types normalised,
        workers None: the runtime's CPU threads)."""
        return cls(int(capacity), int(pair_capacity), WallSet.shape_of(walls),
                   tuple(map(float, domain_lo)), tuple(map(float, domain_hi)), float(cell_size),
                   float(skin), bool(rotation), bool(local_damping), int(breakage), bool(grow),
                   default_workers() if workers is None else int(workers), int(law),
                   bool(memory), bool(ledger))
