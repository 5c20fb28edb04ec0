"""The sections both scenes use (material, contact, numerics, feed, output) and the
settling box's config."""
from dataclasses import dataclass, field
import functools
import math
import typing

from .. import feed
from ..contact import LAWS, Contact, Material, hertz_moduli, hertz_wall_stiffness
from ..engine import KERNEL_MODES
from ..units import GPA, MM
from .schema import (MAX_SEED, WHY_E, WHY_FRICTION, WHY_KINETIC, WHY_NU, WHY_SEED, WHY_SIZE,
                     WHY_SPEED, WHY_TIME, WHY_WALL, ConfigError, _join, spec)


#: solid fraction of the feed bin beyond which random placement is refused outright
FEED_FILL_LIMIT = 0.35


@dataclass(frozen=True)
class MaterialConfig:
    density: float = spec(2650.0, "kg/m^3", lo=100, hi=100_000, doc="ball density (Table 4)",
                          why="rocks and ores are 1,300 (coal) to 7,500 (galena) kg/m^3, pumice "
                              "down to about 250, the densest element (osmium) 22,590; up to "
                              "1e5 for DEM mass scaling (bench/accuracy.py's rho10: 10 x granite)")
    youngs_modulus_gpa: float = spec(70.0, "GPa", lo=1e-3, hi=1200, why=WHY_E,
                                     doc="Young's modulus E; linear law: ball kn = 4 R E "
                                         "(Table 4); Hertz-Mindlin: E* and G* from E and nu")
    stiffness_ratio: float = spec(1.0, "", lo=0, lo_open=True, hi=10,
                                  doc="ks / kn of a ball (linear law only)",
                                  why="PFC's default is 1 and elastic spheres have 2(1 - nu) / "
                                      "(2 - nu) = 0.67-1; 10 leaves room for calibration")
    poisson_ratio: float = spec(0.25, "", lo=0, hi=0.5, hi_open=True, why=WHY_NU,
                                doc="Poisson's ratio nu (Hertz-Mindlin only); granite 0.25, "
                                    "range 0.2-0.3 (Gercek 2007, Int. J. Rock Mech. Min. Sci. "
                                    "44:1-13)")

    @property
    def youngs_modulus(self):
        """E (Pa)."""
        return self.youngs_modulus_gpa * GPA

    def model(self):
        """The simulation's Material (SI: kg/m^3, Pa)."""
        return Material(self.density, self.youngs_modulus, self.stiffness_ratio,
                        self.poisson_ratio)


@dataclass(frozen=True)
class ContactConfig:
    damping_ratio: float = spec(0.11, "", lo=0, hi=1, hi_open=True,
                                doc="critical damping ratio beta of the dashpots (Table 4)",
                                why="a fraction of critical damping: 1 is critical, no rebound "
                                    "at all; rock impacts 0.05-0.5")
    friction: float = spec(0.37, "", lo=0, hi=2, doc="ball-ball friction coefficient (Table 4)",
                           why=WHY_FRICTION)
    wall_friction: float = spec(0.37, "", lo=0, hi=2,
                                doc="ball-wall friction coefficient (Table 4)", why=WHY_FRICTION)
    wall_stiffness: float = spec(1e13, "N/m", lo=0, lo_open=True, hi=1e16,
                                 doc="wall kn = ks (Table 4; linear law only)",
                                 why="walls are rigid once far stiffer than a ball, kn = 4 R E: "
                                     "3.9e9 N/m for the paper's 28 mm granite ball, 2.4e12 for "
                                     "a 1 m ball of diamond; Table 4: 1e13")
    local_damping: float = spec(0.0, "", lo=0, hi=1, hi_open=True,
                                doc="Cundall local damping alpha (0: off)",
                                why="the fraction of a ball's unbalanced force removed; at 1 "
                                    "nothing moves (PFC's default for quasi-static work: 0.7)")
    model: str = spec("linear", choices=LAWS,
                      doc="contact law: PFC's linear springs (the paper's) or Hertz-Mindlin "
                          "(F = 4/3 E* sqrt(R*) delta^1.5, k_t = 8 G* sqrt(R* delta), "
                          "damping from e as LIGGGHTS and EDEM do; docs/engine.md)")
    wall_youngs_modulus_gpa: float = spec(210.0, "GPa", lo=1e-3, hi=1200, why=WHY_E,
                                          doc="walls' Young's modulus (Hertz-Mindlin only; "
                                              "steel liners, Chung & Ooi 2011 test 5: 208)")
    wall_poisson_ratio: float = spec(0.3, "", lo=0, hi=0.5, hi_open=True, why=WHY_NU,
                                     doc="walls' Poisson's ratio (Hertz-Mindlin only; steel)")
    reference_speed_m_s: float = spec(5.0, "m/s", lo=0, lo_open=True, hi=1000, why=WHY_SPEED,
                                      doc="Hertz-Mindlin: the time step counts every contact "
                                          "at least as deep as an impact at this speed")

    def to_contact(self):
        """The simulation's Contact (law, ball-ball damping, friction, local damping)."""
        return Contact(damping_ratio=self.damping_ratio, friction=self.friction,
                       local_damping=self.local_damping, model=self.model,
                       reference_speed=self.reference_speed_m_s)

    @property
    def wall_youngs_modulus(self):
        """The walls' E (Pa)."""
        return self.wall_youngs_modulus_gpa * GPA

    def wall_moduli(self):
        """Keyword arguments of the walls' contact moduli in this law (walls.Wall)."""
        if self.model == "linear":
            return dict(kn=self.wall_stiffness)
        kn, ks = hertz_moduli(self.wall_youngs_modulus, self.wall_poisson_ratio)
        return dict(kn=kn, ks=ks)


@dataclass(frozen=True)
class NumericsConfig:
    dt: typing.Optional[float] = spec(None, "s", lo=0, lo_open=True, hi=1,
                                      doc="fixed time step; null: dt_safety x the stability limit",
                                      why="DEM steps are 1e-8 to 1e-4 s; a fixed dt is also "
                                          "held to the stability limit of the smallest feed ball")
    dt_safety: float = spec(0.2, "", lo=0, hi=1, lo_open=True,
                            why="1 is velocity Verlet's stability limit itself",
                            doc="fraction of velocity Verlet's stability limit 2 / omega_max, "
                                "omega_max from every ball's contacts, rotation included")
    skin_ratio: float = spec(0.2, "", lo=0, lo_open=True, hi=2,
                             doc="Verlet skin as a fraction of the largest radius",
                             why="skins are 0.1-0.5 radii; past 2 the neighbour lists hold "
                                 "neighbours' neighbours for nothing")
    kernel_mode: str = spec("auto", choices=KERNEL_MODES,
                            doc="serial-fused launches, parallel ones, or auto: serial below 500 "
                                "active balls, else the faster as measured (docs/engine.md)")
    arch: str = spec("cpu", choices=("cpu", "cuda", "vulkan", "metal", "gpu"), doc="Taichi backend")
    precision: str = spec("f64", choices=("f64", "f32"), doc="floating point precision")
    threads: typing.Optional[int] = spec(None, "", lo=1, hi=4096,
                                         doc="CPU threads (null: all cores)",
                                         why="no machine has more hardware threads (two AMD EPYC "
                                             "9965: 768)")
    max_speed_m_s: float = spec(50.0, "m/s", lo=0, lo_open=True, hi=10_000,
                                doc="a ball faster than this stops the run with a diagnostic",
                                why="balls in a crusher move a few m/s; 1e4 m/s is above "
                                    "rock's P-wave speed (granite: about 6 km/s)")


@dataclass(frozen=True)
class BallFeedConfig:
    n: int = spec(300, "", lo=1, hi=1_000_000, doc="number of balls",
                  why="a million balls is far beyond what a run of this engine finishes "
                      "(the paper: 200)")
    d_min_mm: float = spec(14.0, "mm", lo=0, lo_open=True, hi=2000, doc="smallest diameter",
                           why=WHY_SIZE)
    d_max_mm: float = spec(28.0, "mm", lo=0, lo_open=True, hi=2000, doc="largest diameter",
                           why=WHY_SIZE)
    seed: int = spec(1, "", lo=0, hi=MAX_SEED, doc="random seed of sizes and positions",
                     why=WHY_SEED)

    @property
    def d_min(self):
        """Smallest diameter (m)."""
        return self.d_min_mm * MM

    @property
    def d_max(self):
        """Largest diameter (m)."""
        return self.d_max_mm * MM

    def validate(self, where):
        if self.d_max_mm < self.d_min_mm:
            raise ConfigError(f"{_join(where, 'd_max_mm')} = {self.d_max_mm} must be >= "
                              f"d_min_mm = {self.d_min_mm}")


@dataclass(frozen=True)
class SettleStopConfig:
    time_s: float = spec(0.5, "s", lo=0, lo_open=True, hi=10_000, doc="simulated time limit",
                         why=WHY_TIME)
    kinetic_ratio: float = spec(1e-6, "", lo=0, hi=1, why=WHY_KINETIC,
                                doc="stop once kinetic energy < this x gravity energy released")


@dataclass(frozen=True)
class OutputConfig:
    every_s: float = spec(0.01, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
                          doc="time between rows of the time series")
    checkpoint_every_s: typing.Optional[float] = spec(
        None, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
        doc="a checkpoint of the whole state (checkpoints/, docs/checkpoint.md) every this "
            "much simulated time, taken at the next time-series row; null: none by "
            "simulated time")
    checkpoint_every_wall_s: typing.Optional[float] = spec(
        600.0, "s", lo=0, lo_open=True, hi=604_800, why=WHY_WALL,
        doc="a checkpoint every this much wall-clock time, taken at the next time-series "
            "row; null: none by the wall clock (a finished run deletes its checkpoints)")


def _check_dt(conf, where):
    """A fixed numerics.dt must be stable for the smallest feed ball on its own: the
    stability limit Simulation checks is 2 / omega_max over the balls' contacts, and
    never above a lone ball's against a rigid wall, 2 sqrt(m / max(kn, 3.5 ks)),
    kn = 4 R E, taken at feed.d_min_mm (every feed ball is at least that large);
    a dt above that is unstable in any packing."""
    dt = conf.numerics.dt
    if dt is None:
        return
    r = conf.feed.d_min / 2
    m = conf.material
    mass = m.density * 4.0 / 3.0 * math.pi * r ** 3
    if conf.contact.model == "linear":
        kn = 4.0 * r * m.youngs_modulus
        limit = 2.0 * math.sqrt(mass / (kn * max(1.0, 3.5 * m.stiffness_ratio)))
    else:       # Hertz on a rigid wall at the reference impact's overlap (Simulation.critical_dt)
        sn, kt = hertz_wall_stiffness(*hertz_moduli(m.youngs_modulus, m.poisson_ratio),
                                      r, mass, conf.contact.reference_speed_m_s)
        limit = 2.0 * math.sqrt(mass / max(sn, 3.5 * kt))
    if dt > limit:
        raise ConfigError(f"{_join(where, 'numerics.dt')} = {dt:.4g} s is out of range: allowed "
                          f"(0, {limit:.4g}] s, the stability limit 2 / omega of a lone "
                          f"feed.d_min_mm = {conf.feed.d_min_mm} mm ball on a wall (or null: "
                          f"dt_safety x the limit of the balls' contacts)")


@dataclass(frozen=True)
class SettleConfig:
    """A box of balls settling under gravity: the engine's own job (physics.md §1)."""
    scene: str = spec("settle", choices=("settle",), doc="scene kind")
    box_mm: typing.Tuple[float, ...] = spec((150.0, 150.0, 400.0), "mm", lo=0, lo_open=True,
                                            hi=10_000, doc="box edge lengths x, y, z",
                                            why="a laboratory box to a bin; 10 m is beyond any "
                                                "settling test")
    feed: BallFeedConfig = field(default_factory=BallFeedConfig)
    material: MaterialConfig = field(default_factory=MaterialConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    numerics: NumericsConfig = field(default_factory=NumericsConfig)
    stop: SettleStopConfig = field(default_factory=SettleStopConfig)
    output: OutputConfig = field(default_factory=OutputConfig)

    @property
    def box(self):
        """Box edge lengths (m)."""
        return tuple(v * MM for v in self.box_mm)

    def validate(self, where):
        if len(self.box_mm) != 3:
            raise ConfigError(f"{_join(where, 'box_mm')} needs three edge lengths, got "
                              f"{len(self.box_mm)}")
        if min(self.box_mm) <= self.feed.d_max_mm:
            raise ConfigError(f"{_join(where, 'box_mm')} = {list(self.box_mm)} must exceed "
                              f"feed.d_max_mm = {self.feed.d_max_mm} in every axis")
        _check_dt(self, where)
        f = self.feed
        size = self.box
        most = int(FEED_FILL_LIMIT * math.prod(size) / _mean_ball_volume(f))
        if f.n > most or not _placed(f.n, f.d_min, f.d_max, f.seed, size):
            raise ConfigError(f"{_join(where, 'feed.n')} = {f.n} balls of feed.d_min_mm - "
                              f"d_max_mm = {f.d_min_mm} - {f.d_max_mm} mm cannot be placed in "
                              f"box_mm = {list(self.box_mm)}: allowed about [1, {most}] balls "
                              f"of that size")


def _mean_ball_volume(f):
    """Mean volume (m^3) of a ball with d uniform in [feed.d_min_mm, d_max_mm]."""
    dmin, dmax = f.d_min, f.d_max
    mean_d3 = (dmax ** 4 - dmin ** 4) / (4 * (dmax - dmin)) if dmax > dmin else dmin ** 3
    return math.pi / 6 * mean_d3


@functools.lru_cache(maxsize=64)
def _placed(n, d_min, d_max, seed, size):
    """True when the settling box's seeded feed can be placed (feed.box_feed)."""
    try:
        feed.box_feed(n, d_min, d_max, seed, size)
    except feed.PlacementError:
        return False
    return True
