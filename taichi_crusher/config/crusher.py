"""The crusher's config: geometry (with the checks that the chamber can be built),
motion, feed (batch or choke), breakage, steady state, and the config as a whole."""
from dataclasses import dataclass, field
import functools
import math
import typing

import numpy as np

from .. import feed, geometry
from ..breakage import CRITERIA, DEFAULT_SEED, RELAXATIONS, SPLITS, Breaker, engine_switches
from ..geometry import ECCENTRIC_OFFSETS, SPIN_MODES, CrusherParams
from ..units import MM, MPA, RPM
from .schema import (MAX_SEED, WHY_GYRATIONS, WHY_KINETIC, WHY_RPM, WHY_SEED, WHY_SIZE,
                     WHY_SPEED, WHY_TIME, WHY_WALL, ConfigError, _join, spec)
from .sections import (FEED_FILL_LIMIT, BallFeedConfig, ContactConfig, MaterialConfig,
                       NumericsConfig, _check_dt, _mean_ball_volume)


@dataclass(frozen=True)
class GeometryConfig:
    """Table 1 of the paper (mm, degrees)."""
    feed_opening_mm: float = spec(55.0, "mm", lo=0, lo_open=True, hi=2000,
                                  doc="F, width of the feed entrance",
                                  why="cone crushers open 50-600 mm at the feed, the largest "
                                      "primary gyratories (60-113 class) 60 in = 1524 mm")
    css_mm: float = spec(15.0, "mm", lo=1, hi=300, doc="closed side setting (< F)",
                         why="fine cone crushers close to about 5 mm, primary gyratories open "
                             "to 150-250 mm")
    throw_mm: float = spec(4.5, "mm", lo=0, hi=100, doc="throw s",
                           why="cone and gyratory crushers throw 10-70 mm (the paper's lab "
                               "crusher: 4.5)")
    bite_angle_deg: float = spec(20.0, "deg", lo=0, hi=90, lo_open=True, hi_open=True,
                                 doc="bite angle beta between concave and mantle",
                                 why="an angle between two surfaces; crushers nip at about "
                                     "20-27 deg")
    cone_angle_deg: float = spec(45.0, "deg", lo=0, hi=90, lo_open=True, hi_open=True,
                                 doc="cone angle alpha at the mantle base",
                                 why="a cone's half-angle from its base; mantles 35-55 deg")
    eccentric_angle_deg: float = spec(2.0, "deg", lo=0, hi=90, hi_open=True,
                                      why="a tilt of the mantle axis; crushers tilt 1-3 deg",
                                      doc="eccentric angle gamma of the mantle axis (a "
                                          "chamber needs 0 < gamma < min(bite angle / 2, "
                                          "cone angle): docs/geometry.md)")
    parallel_length_mm: float = spec(50.0, "mm", lo=0, lo_open=True, hi=1000,
                                     doc="parallel zone length",
                                     why="parallel zones are tens to a few hundred mm long "
                                         "(the paper's: 50 mm)")
    mantle_bottom_diameter_mm: float = spec(300.0, "mm", lo=0, lo_open=True, hi=5000, doc="Dc",
                                            why="mantles are 0.3-3 m across (the largest cone "
                                                "crushers: 10 ft = 3.05 m; the paper's lab "
                                                "crusher: 300 mm)")
    eccentric_offset: str = spec("s", choices=ECCENTRIC_OFFSETS,
                                 doc="offset of the mantle bottom centre: s (Table 2) or s/2 (text)")

    def params(self):
        """The geometry module's CrusherParams (SI) for these values."""
        return CrusherParams.from_mm_deg(
            F=self.feed_opening_mm, css=self.css_mm, throw=self.throw_mm,
            bite_angle=self.bite_angle_deg, cone_angle=self.cone_angle_deg,
            eccentric_angle=self.eccentric_angle_deg, parallel_length=self.parallel_length_mm,
            mantle_bottom_diameter=self.mantle_bottom_diameter_mm,
            eccentric_offset=self.eccentric_offset)

    def validate(self, where):
        """Refuse a chamber the construction cannot build or that is degenerate, naming
        the key and the range the other values allow (geometry/, docs/geometry.md)."""
        key = lambda name: _join(where, name)
        if not self.css_mm < self.feed_opening_mm:
            raise ConfigError(f"{key('css_mm')} = {self.css_mm} mm is out of range: "
                              f"allowed (0, feed_opening_mm = {self.feed_opening_mm}) mm")
        D = math.degrees
        a, b, g = (math.radians(v) for v in (self.cone_angle_deg, self.bite_angle_deg,
                                             self.eccentric_angle_deg))
        R = self.mantle_bottom_diameter_mm / 2
        gap = self.feed_opening_mm - self.css_mm
        # a tilted mantle is what crushes: gamma = 0 never opens the chamber (OSS = CSS);
        # the open side's narrowest gap is the top of the parallel zone only while
        # beta > 2 gamma (above, OSS = CSS again), and the closed-side generator must rise
        # inwards (gamma < alpha)
        g_max = min(D(b) / 2, self.cone_angle_deg)
        if not 0 < g < math.radians(g_max):
            raise ConfigError(
                f"{key('eccentric_angle_deg')} = {self.eccentric_angle_deg} deg is out of range: "
                f"allowed (0, {g_max:.4g}) deg for this geometry (0: no gyration, the chamber "
                f"never opens; the bound is min(bite_angle_deg / 2, cone_angle_deg))")
        # the frustum (F - CSS) / sin(beta) must end below the cone apex, and the upper
        # concave must rise inwards from the parallel zone to the feed opening
        b_lo = D(math.asin(min(1.0, gap * math.cos(a) / R)))
        b_hi = 90.0 - self.cone_angle_deg + self.eccentric_angle_deg
        if not b_lo < b_hi:
            raise ConfigError(
                f"{key('bite_angle_deg')}: no bite angle fits feed_opening_mm - css_mm = "
                f"{gap:g} mm on a mantle of mantle_bottom_diameter_mm = "
                f"{self.mantle_bottom_diameter_mm} mm at cone_angle_deg = {self.cone_angle_deg}")
        if not b_lo < self.bite_angle_deg < b_hi:
            raise ConfigError(
                f"{key('bite_angle_deg')} = {self.bite_angle_deg} deg is out of range: allowed "
                f"({b_lo:.4g}, {b_hi:.4g}) deg for this geometry (below: the mantle frustum "
                f"(feed_opening_mm - css_mm = {gap:g} mm) / sin(bite angle) passes the cone "
                f"apex of mantle_bottom_diameter_mm = {self.mantle_bottom_diameter_mm} mm; "
                f"above: the upper concave no longer rises inwards, 90 - cone_angle_deg + "
                f"eccentric_angle_deg)")
        # the concave top (its radius R_top_c, the feed bin's) must stay off the axis
        p = self.params()
        dl_max = geometry.parallel_length_limit(p) / MM
        if not self.parallel_length_mm < dl_max:
            raise ConfigError(
                f"{key('parallel_length_mm')} = {self.parallel_length_mm} mm is out of range: "
                f"allowed (0, {max(dl_max, 0):.4g}) mm for this geometry (longer, the concave "
                f"reaches the crusher axis): the bound is set by cone_angle_deg = "
                f"{self.cone_angle_deg}, bite_angle_deg = {self.bite_angle_deg}, "
                f"eccentric_angle_deg = {self.eccentric_angle_deg}, feed_opening_mm = "
                f"{self.feed_opening_mm}, css_mm = {self.css_mm}, throw_mm = {self.throw_mm} "
                f"(eccentric_offset {self.eccentric_offset}) and mantle_bottom_diameter_mm = "
                f"{self.mantle_bottom_diameter_mm}")
        try:
            geo = _built_geometry(p)
        except (ValueError, RuntimeError) as exc:
            raise ConfigError(f"{where or 'geometry'}: this chamber cannot be built: {exc}") \
                from None
        if geometry.concave_crosses_mantle(geo):
            raise ConfigError(f"{where or 'geometry'}: the concave crosses the mantle during "
                              f"a revolution; change css_mm, cone_angle_deg, bite_angle_deg or "
                              f"eccentric_angle_deg")
        if not geo.oss_measured > geo.css_measured + 1e-6:
            raise ConfigError(
                f"{where or 'geometry'}: the chamber never opens (OSS {geo.oss_measured * 1e3:.3f} "
                f"mm = CSS): the mantle's tilt swings its lower part into the parallel zone on "
                f"the open side; increase throw_mm or shorten parallel_length_mm")


@functools.lru_cache(maxsize=64)
def _built_geometry(params, bin_feed=None, bin_height=None):
    """geometry.build_geometry, once per parameter set and bin in a process (about 0.3 s
    each; the config's checks and the scene share it)."""
    return geometry.build_geometry(params, bin_feed=bin_feed, bin_height=bin_height)


def crusher_geometry(conf):
    """The crusher's geometry for a config: its feed bin sized for the batch feed
    (feed.n balls of d_min_mm - d_max_mm at a loose packing, geometry.feed_bin_height)
    or, in choke mode, for the choke level (feed.choke_bin_height)."""
    f = conf.feed
    if f.mode == "choke":
        return _built_geometry(conf.geometry.params(), bin_height=feed.choke_bin_height(
            f.choke_level, f.d_max))
    return _built_geometry(conf.geometry.params(), bin_feed=(f.n, f.d_min, f.d_max))


@dataclass(frozen=True)
class MotionConfig:
    speed_rpm: float = spec(300.0, "rpm", lo=0, hi=3000, doc="eccentric speed", why=WHY_RPM)
    spin: str = spec("paper", choices=SPIN_MODES,
                     doc="mantle spin: Eq. 1 (paper), none, spin_rpm (given), or a head "
                         "rolling without slip at the eccentric_offset in use (rolling)")
    spin_rpm: float = spec(0.0, "rpm", lo=-3000, hi=3000, why=WHY_RPM + ", either way round",
                           doc="spin relative to the gyrating frame when spin = given")

    @property
    def w_ecc(self):
        """Eccentric speed (rad/s)."""
        return self.speed_rpm * RPM

    @property
    def w_spin_given(self):
        """spin_rpm (rad/s)."""
        return self.spin_rpm * RPM


@dataclass(frozen=True)
class CrusherSettleConfig:
    max_time_s: float = spec(0.6, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
                             doc="longest settling on wall 2")
    kinetic_ratio: float = spec(1e-3, "", lo=0, hi=1, why=WHY_KINETIC,
                                doc="settled once kinetic energy < this x gravity energy released")


@dataclass(frozen=True)
class CrusherStopConfig:
    time_s: float = spec(10.0, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
                         doc="simulated time limit after the mantle starts")
    stall_s: float = spec(1.0, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
                          doc="no exit for this long: the chamber is choked, the run stops")


SQRT2_SIEVES_MM = (1.0, 1.4, 2.0, 2.8, 4.0, 5.6, 8.0, 11.2, 16.0, 22.4, 31.5)
#: ISO 565's R40/3 series (ratio 2^(1/4)) from 1 to 31.5 mm: twice as fine as the
#: sqrt(2) series, and below 1.86 mm, the smallest piece a triple split of a ball at
#: the 4 mm comminution limit makes
FINE_SIEVES_MM = (1.0, 1.18, 1.4, 1.7, 2.0, 2.36, 2.8, 3.35, 4.0, 4.75, 5.6, 6.7, 8.0, 9.5, 11.2,
                  13.2, 16.0, 19.0, 22.4, 26.5, 31.5)


@dataclass(frozen=True)
class CrusherOutputConfig:
    every_s: float = spec(0.01, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
                          doc="time between time-series rows")
    sieves_mm: typing.Tuple[float, ...] = spec(FINE_SIEVES_MM, "mm", lo=0, lo_open=True, hi=2000,
                                               why="sieves for the feed and the product: "
                                                   + WHY_SIZE,
                                               doc="sieve series for the PSD table (increasing); "
                                                   "P10/P50/P80 come from the balls themselves")
    snapshot_every_s: typing.Optional[float] = spec(
        None, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
        doc="ParaView snapshots (balls.pvd, walls.pvd) every this much simulated "
            "time, at least every_s; null: none")
    checkpoint_every_s: typing.Optional[float] = spec(
        None, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
        doc="a checkpoint of the whole state (checkpoints/, docs/checkpoint.md) every this "
            "much simulated time, taken at the next time-series row; null: none by "
            "simulated time")
    checkpoint_every_wall_s: typing.Optional[float] = spec(
        600.0, "s", lo=0, lo_open=True, hi=604_800, why=WHY_WALL,
        doc="a checkpoint every this much wall-clock time, taken at the next time-series "
            "row; null: none by the wall clock (a finished run deletes its checkpoints)")
    energy_ledger: bool = spec(
        False, doc="integrate where the walls' work goes (the dashpots, sliding friction, "
                   "breakages, the exit: summary.csv's energy_*_j columns, docs/engine.md); "
                   "compiled into the kernels only when true")

    def validate(self, where):
        if self.snapshot_every_s is not None and self.snapshot_every_s < self.every_s:
            raise ConfigError(f"{_join(where, 'snapshot_every_s')} = {self.snapshot_every_s} s is "
                              f"out of range: allowed [every_s = {self.every_s}, inf) s, or null "
                              f"(no snapshots)")
        if list(self.sieves_mm) != sorted(set(self.sieves_mm)) or not self.sieves_mm:
            raise ConfigError(f"{_join(where, 'sieves_mm')} must be a non-empty increasing list")


#: feed modes of the crusher scene
FEED_MODES = ("batch", "choke")


@dataclass(frozen=True)
class CrusherFeedConfig(BallFeedConfig):
    n: int = spec(200, "", lo=1, hi=1_000_000, doc="number of feed balls (paper: 200; batch "
                                                    "mode only)",
                  why="a million balls is far beyond what a run of this engine finishes "
                      "(the paper: 200)")
    mode: str = spec("batch", choices=FEED_MODES,
                     doc="batch: feed.n balls once (paper); choke: the feed bin kept filled to "
                         "choke_level_mm (docs/choke.md)")
    choke_level_mm: float = spec(80.0, "mm", lo=0, lo_open=True, hi=5000,
                                 why="a crusher's feed hopper holds a few metres of rock at most "
                                     "(the feed bin this level needs is checked as well)",
                                 doc="choke mode: feed level held in the bin, above the concave "
                                     "top (volume of the balls there / (0.6 x bin area))")
    top_up_every_s: float = spec(0.01, "s", lo=0, lo_open=True, hi=10_000, why=WHY_TIME,
                                 doc="choke mode: time between feed top-ups (rounded to a whole "
                                     "fraction of a gyration)")
    psd_sizes_mm: typing.Optional[typing.Tuple[float, ...]] = spec(
        None, "mm", lo=0, lo_open=True, hi=2000, why=WHY_SIZE,
        doc="choke mode: sieve sizes of a feed PSD table (null: d uniform in [d_min, d_max])")
    psd_passing_pct: typing.Optional[typing.Tuple[float, ...]] = spec(
        None, "%", lo=0, hi=100, why="a percentage of the feed's mass",
        doc="choke mode: cumulative % passing by mass at psd_sizes_mm")

    @property
    def choke_level(self):
        """choke_level_mm (m)."""
        return self.choke_level_mm * MM

    def validate(self, where):
        super().validate(where)
        sizes, passing = self.psd_sizes_mm, self.psd_passing_pct
        if (sizes is None) != (passing is None):
            raise ConfigError(f"{_join(where, 'psd_sizes_mm')} and psd_passing_pct go together: "
                              f"give both or neither")
        if sizes is not None:
            if len(sizes) != len(passing) or len(sizes) < 2:
                raise ConfigError(f"{_join(where, 'psd_passing_pct')} needs one value per size "
                                  f"of psd_sizes_mm (at least 2), got {len(passing)} for "
                                  f"{len(sizes)}")
            if list(sizes) != sorted(set(sizes)) or list(passing) != sorted(passing) or \
                    passing[-1] <= passing[0]:
                raise ConfigError(f"{_join(where, 'psd_sizes_mm')} must increase and "
                                  f"psd_passing_pct rise with it")
            if self.mode != "choke":
                raise ConfigError(f"{_join(where, 'psd_sizes_mm')}: a feed PSD table is for "
                                  f"feed.mode = choke (batch mode draws feed.n balls uniform in "
                                  f"[d_min_mm, d_max_mm])")
            if sizes[0] < self.d_min_mm - 1e-9 or sizes[-1] > self.d_max_mm + 1e-9:
                raise ConfigError(f"{_join(where, 'psd_sizes_mm')} must lie within [d_min_mm, "
                                  f"d_max_mm] = [{self.d_min_mm}, {self.d_max_mm}] mm")


@dataclass(frozen=True)
class CrusherSteadyConfig:
    """Choke mode: steady state detection and the measuring window (steady.py)."""
    batch_gyrations: int = spec(1, "", lo=1, hi=500_000, why=WHY_GYRATIONS,
                                doc="gyrations per batch of the series")
    min_batches: int = spec(10, "", lo=3, hi=500_000, why=WHY_GYRATIONS,
                            doc="batches the steady part must hold")
    window_gyrations: int = spec(20, "", lo=2, hi=500_000, why=WHY_GYRATIONS,
                                 doc="gyrations measured once steady")


@dataclass(frozen=True)
class BreakageConfig:
    """Particle replacement (physics.md §2-4; Table 4 defaults)."""
    enabled: bool = spec(True, doc="break balls that reach their strength")
    criterion: str = spec("q", choices=tuple(CRITERIA),
                          doc="q >= 0.9 sigma_s (paper) or max contact force >= sigma_s d^2")
    split: str = spec("triple", choices=SPLITS, doc="breakage function")
    sigma0_ref_mpa: float = spec(18.2, "MPa", lo=0, lo_open=True, hi=10_000,
                                 doc="37 % strength at d0",
                                 why="rock particles break at 0.1-100 MPa (Table 4: 18.2); 1e4 "
                                     "MPa is above the tensile strength of any bulk solid (the "
                                     "strongest steels: about 2.5e3)")
    d0_mm: float = spec(28.0, "mm", lo=0, lo_open=True, hi=2000, why=WHY_SIZE,
                        doc="reference size of sigma0_ref")
    size_exponent_b: float = spec(-1.1, "", lo=-10, hi=10, doc="size effect sigma0 ~ d^b",
                                  why="measured b lie within -1.5 to 0.5 (Table 4: -1.1); at "
                                      "|b| = 10 a 2x larger piece is 1000x weaker or stronger")
    weibull_modulus: float = spec(2.65, "", lo=0, lo_open=True, hi=100,
                                  doc="Weibull modulus m (Table 4: 2.65; text: 2.95)",
                                  why="rocks have m of 2-15; at 100 the strength is all but "
                                      "deterministic")
    d_min_mm: float = spec(4.0, "mm", lo=0, hi=2000, why=WHY_SIZE,
                           doc="comminution limit: smaller balls never break")
    relaxation: str = spec("memory", choices=RELAXATIONS,
                           doc="how fragment overlaps are relaxed: fragments inscribed in "
                               "their parent without overlap (mass kept, contact sphere "
                               "smaller) that regrow into free space (expand) or stay "
                               "small (inscribed), fragments that grow into place, the paper's freeze "
                               "state, fragments at full size whose birth overlaps are "
                               "remembered (memory: each contact pushes only beyond its "
                               "birth overlap), or not at all")
    freeze_max_cycles: int = spec(5000, "", lo=1, hi=100_000_000, doc="cycle cap of one freeze",
                                  why="1e8 cycles outlast a whole run (the paper's 10 s at "
                                      "1e-7 s a step is 1e8 steps)")
    freeze_energy_tolerance: float = spec(1.0, "", lo=0, hi=100,
                                          why="a multiple of the energy the parents held: past "
                                              "100 x, fragments would end the freeze pushing "
                                              "apart with far more energy than breakage "
                                              "released",
                                          doc="a freeze ends relaxed when its fragments' "
                                              "overlap energy at their real stiffness is at "
                                              "most this x the strain energy their parents "
                                              "held when they failed")
    grow_speed_m_s: float = spec(0.5, "m/s", lo=0, lo_open=True, hi=1000, why=WHY_SPEED,
                                 doc="relaxation grow: speed at which a fragment's contact "
                                     "radius grows to its radius")
    seed: int = spec(DEFAULT_SEED, "", lo=0, hi=MAX_SEED, why=WHY_SEED,
                     doc="random seed of strengths and split axes")
    max_events: typing.Optional[int] = spec(
        None, "", lo=1, hi=1_000_000_000,
        why="each event is a row of events.csv; 1e9 rows is beyond any run (the paper's case "
            "has about 1e3)",
        doc="stop the run (error: breakage cascade) past this many breakage "
                            "events, e.g. a freeze whose jams re-break fragments at once; "
                            "null: no cap")

    def engine_switches(self):
        """Simulation keyword arguments compiling in what this model needs."""
        return engine_switches(self.relaxation, self.criterion, self.enabled)

    def breaker(self):
        """The Breaker of this model (SI: Pa, m), or None when breakage is off."""
        if not self.enabled:
            return None
        return Breaker(kind=self.split, sigma0_ref=self.sigma0_ref_mpa * MPA, d0=self.d0_mm * MM,
                       b=self.size_exponent_b, m=self.weibull_modulus, d_min=self.d_min_mm * MM,
                       relaxation=self.relaxation, rng=np.random.default_rng(self.seed),
                       freeze_max_cycles=self.freeze_max_cycles, grow_speed=self.grow_speed_m_s,
                       freeze_energy_tolerance=self.freeze_energy_tolerance,
                       max_events=self.max_events)


@dataclass(frozen=True)
class CrusherConfig:
    """A cone crusher run (physics.md §5-6)."""
    scene: str = spec("crusher", choices=("crusher",), doc="scene kind")
    geometry: GeometryConfig = field(default_factory=GeometryConfig)
    motion: MotionConfig = field(default_factory=MotionConfig)
    feed: CrusherFeedConfig = field(default_factory=CrusherFeedConfig)
    material: MaterialConfig = field(default_factory=MaterialConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    breakage: BreakageConfig = field(default_factory=BreakageConfig)
    numerics: NumericsConfig = field(default_factory=NumericsConfig)
    settle: CrusherSettleConfig = field(default_factory=CrusherSettleConfig)
    stop: CrusherStopConfig = field(default_factory=CrusherStopConfig)
    output: CrusherOutputConfig = field(default_factory=CrusherOutputConfig)
    steady: CrusherSteadyConfig = field(default_factory=CrusherSteadyConfig)

    def validate(self, where):
        """f64 only; a fixed dt must be stable for the feed; the feed must enter the feed
        opening and (batch mode) fit in the geometry's feed bin."""
        if self.numerics.precision == "f32":
            raise ConfigError(f"{_join(where, 'numerics.precision')} = f32 is refused for the "
                              "crusher: at the paper case's dt once fragments form (3.7e-8 s) a "
                              "ball 0.2 m from the axis moving 0.1 m/s advances 3.7e-9 m a "
                              "step, below f32's rounding there (1.5e-8 m), so slow balls "
                              "would not move; use f64")
        if self.contact.model != "linear" and self.breakage.enabled and \
                self.breakage.relaxation == "freeze":
            raise ConfigError(f"{_join(where, 'breakage.relaxation')} = freeze needs "
                              "contact.model: linear (the freeze softens the fragments' linear "
                              "springs to 1e3 N/m, a stiffness Hertz-Mindlin has no place for)")
        _check_dt(self, where)
        f = self.feed
        geo = crusher_geometry(self)
        key = lambda name: _join(where, f"feed.{name}")
        opening = geo.feed_gap_measured * 1e3
        fit = min(opening, 2e3 * geo.bin_radius, 1e3 * geo.bin_height - 2.0)
        if not f.d_max_mm < fit:
            raise ConfigError(
                f"{key('d_max_mm')} = {f.d_max_mm} mm is out of range: allowed (0, {fit:.4g}) mm, "
                f"balls no larger than the feed opening (geometry.feed_opening_mm = "
                f"{self.geometry.feed_opening_mm} mm) and the feed bin (radius "
                f"{geo.bin_radius * 1e3:.1f} mm, height {geo.bin_height * 1e3:.0f} mm, {BIN_KEYS})")
        if geo.bin_height > MAX_BIN_HEIGHT_M:
            what = (f"{key('choke_level_mm')} = {f.choke_level_mm} mm" if f.mode == "choke" else
                    f"{key('n')} = {f.n} balls of {f.d_min_mm} - {f.d_max_mm} mm")
            raise ConfigError(f"{what} need a feed bin {geo.bin_height:.2f} m tall (radius "
                              f"{geo.bin_radius * 1e3:.1f} mm, {BIN_KEYS}), above the "
                              f"{MAX_BIN_HEIGHT_M} m the scene's dense grid is sized for"
                              + ("" if f.mode == "choke" else
                                 "; for a continuous feed use feed.mode: choke"))
        if f.mode == "choke":
            return      # the bin is sized from the choke level (choke.py); feed.n is not used
        # random placement stalls long before a third of the bin is solid
        dmin, dmax = f.d_min, f.d_max
        room = math.pi * geo.bin_radius ** 2 * (geo.bin_height - 0.002)
        most = int(FEED_FILL_LIMIT * room / _mean_ball_volume(f))
        refuse = ConfigError(
            f"{key('n')} = {f.n} balls of feed.d_min_mm - d_max_mm = {f.d_min_mm} - "
            f"{f.d_max_mm} mm cannot be placed in the feed bin of this geometry (radius "
            f"{geo.bin_radius * 1e3:.1f} mm, height {geo.bin_height * 1e3:.0f} mm, {BIN_KEYS}): "
            f"allowed about [1, {most}] balls of that size")
        if f.n > most:
            raise refuse
        try:
            _placed_feed(f.n, dmin, dmax, f.seed, self)
        except feed.PlacementError:
            raise refuse from None


#: what sets the feed bin: its radius is the concave top's (R_top_c)
BIN_KEYS = ("set by geometry.feed_opening_mm, css_mm, throw_mm, bite_angle_deg, cone_angle_deg, "
            "eccentric_angle_deg, parallel_length_mm, mantle_bottom_diameter_mm")
#: tallest feed bin (m): the domain, and so the dense grid, reaches above it
MAX_BIN_HEIGHT_M = 1.0


@functools.lru_cache(maxsize=64)
def _placed_feed(n, d_min, d_max, seed, conf):
    return feed.crusher_feed(n, d_min, d_max, seed, crusher_geometry(conf))


def placed_feed(conf):
    """The batch feed of a config: (diameters, centres), placed in the feed bin once per
    config in a process (CrusherConfig.validate and scene.build share it); copies."""
    f = conf.feed
    d, x = _placed_feed(f.n, f.d_min, f.d_max, f.seed, conf)
    return d.copy(), x.copy()
