"""Typed, strict configuration: YAML -> frozen dataclasses, SI units inside.

Each section is a frozen dataclass whose fields carry their unit, allowed range
and meaning in ``metadata``. The loader rejects unknown keys, wrong types and
out-of-range values with a message that names the dotted key and the allowed
range, before any simulation starts. Units are converted once, here: config
files use mm, GPa, MPa, rpm and degrees where the key name says so
(``d_min_mm``, ``youngs_modulus_gpa``); the dataclasses keep those names and
expose SI values through properties.
"""
from dataclasses import MISSING, dataclass, field, fields, is_dataclass
import math
import typing

import yaml


class ConfigError(ValueError):
    """A configuration problem; the message names the key."""


def spec(default, unit="", lo=None, hi=None, lo_open=False, hi_open=False, choices=None, doc=""):
    """A config field with unit, range [lo, hi] (open ends if asked) and choices."""
    meta = dict(unit=unit, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, choices=choices, doc=doc)
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: type(default)(default), metadata=meta)
    return field(default=default, metadata=meta)


def _range_text(m):
    if m["choices"]:
        return "one of " + ", ".join(map(str, m["choices"]))
    lo = "-inf" if m["lo"] is None else m["lo"]
    hi = "inf" if m["hi"] is None else m["hi"]
    return f"{'(' if m['lo_open'] or m['lo'] is None else '['}{lo}, {hi}" \
           f"{')' if m['hi_open'] or m['hi'] is None else ']'}"


def _check_number(value, m, where):
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{where} = {value} must be finite")
    lo, hi = m["lo"], m["hi"]
    bad = (lo is not None and (value < lo or (m["lo_open"] and value == lo))) or \
          (hi is not None and (value > hi or (m["hi_open"] and value == hi)))
    if bad:
        unit = f" {m['unit']}" if m["unit"] else ""
        raise ConfigError(f"{where} = {value}{unit} is out of range: allowed {_range_text(m)}{unit}")


def _coerce(tp, value, m, where):
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin is typing.Union:                       # Optional[X]
        if value is None:
            return None
        tp = next(a for a in args if a is not type(None))
        return _coerce(tp, value, m, where)
    if is_dataclass(tp):
        return build(tp, value, where)
    if origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {type(value).__name__} {value!r}")
        item = args[0] if args else float
        out = [_coerce(item, v, m, f"{where}[{k}]") for k, v in enumerate(value)]
        return tuple(out) if origin is tuple else out
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {type(value).__name__} {value!r}")
        _check_number(value, m, where)
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {type(value).__name__} {value!r}")
        value = float(value)
        _check_number(value, m, where)
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {type(value).__name__} {value!r}")
        if m.get("choices") and value not in m["choices"]:
            raise ConfigError(f"{where} = {value!r}: allowed {_range_text(m)}")
        return value
    raise TypeError(f"unsupported config type {tp} at {where}")


def _join(where, key):
    return f"{where}.{key}" if where else str(key)


def build(cls, data, where=""):
    """Instantiate dataclass ``cls`` from a mapping, strictly (``where``: dotted prefix)."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{where or 'config'}: expected a mapping of keys, got "
                          f"{type(data).__name__} {data!r}")
    hints = typing.get_type_hints(cls)
    known = {f.name: f for f in fields(cls)}
    for key in data:
        if key not in known:
            raise ConfigError(f"{_join(where, key)}: unknown key; allowed keys are "
                              f"{', '.join(known)}")
    kwargs = {}
    for name, f in known.items():
        if name in data:
            kwargs[name] = _coerce(hints[name], data[name], dict(f.metadata) or
                                   dict(lo=None, hi=None, choices=None, unit=""), _join(where, name))
    obj = cls(**kwargs)
    check = getattr(obj, "validate", None)
    if check:
        check(where)
    return obj


def to_dict(obj):
    """Plain dict of a config dataclass (for the resolved-config sidecar)."""
    out = {}
    for f in fields(obj):
        v = getattr(obj, f.name)
        out[f.name] = to_dict(v) if is_dataclass(v) else (list(v) if isinstance(v, tuple) else v)
    return out


def load_yaml(path):
    """Read a YAML mapping, with clear errors for a missing or malformed file."""
    try:
        with open(path) as fh:
            data = yaml.safe_load(fh)
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of sections at the top level")
    return data


def describe(cls, prefix=""):
    """Lines 'key (unit, range, default): doc' for every field, recursively."""
    lines = []
    hints = typing.get_type_hints(cls)
    for f in fields(cls):
        tp = hints[f.name]
        if is_dataclass(tp):
            lines += describe(tp, f"{prefix}{f.name}.")
            continue
        m = f.metadata or {}
        default = f.default if f.default is not MISSING else f.default_factory()
        unit = f", {m['unit']}" if m.get("unit") else ""
        rng = f", {_range_text(m)}" if m and (m.get("lo") is not None or m.get("hi") is not None
                                               or m.get("choices")) else ""
        lines.append(f"{prefix}{f.name} (default {default!r}{unit}{rng}): {m.get('doc', '')}")
    return lines


# ---------------------------------------------------------------- sections
@dataclass(frozen=True)
class MaterialConfig:
    density: float = spec(2650.0, "kg/m^3", lo=0, lo_open=True, doc="ball density (Table 4)")
    youngs_modulus_gpa: float = spec(70.0, "GPa", lo=0, lo_open=True,
                                     doc="Young's modulus E; ball kn = 4 R E (Table 4)")
    stiffness_ratio: float = spec(1.0, "", lo=0, lo_open=True, doc="ks / kn of a ball")


@dataclass(frozen=True)
class ContactConfig:
    damping_ratio: float = spec(0.11, "", lo=0, hi=1, hi_open=True,
                                doc="critical damping ratio beta of the dashpots (Table 4)")
    friction: float = spec(0.37, "", lo=0, doc="ball-ball friction coefficient (Table 4)")
    wall_friction: float = spec(0.37, "", lo=0, doc="ball-wall friction coefficient (Table 4)")
    wall_stiffness: float = spec(1e13, "N/m", lo=0, lo_open=True, doc="wall kn = ks (Table 4)")
    local_damping: float = spec(0.0, "", lo=0, hi=1, hi_open=True,
                                doc="Cundall local damping alpha (0: off)")


@dataclass(frozen=True)
class NumericsConfig:
    dt: typing.Optional[float] = spec(None, "s", lo=0, lo_open=True,
                                      doc="fixed time step; null: dt_safety x the stability limit")
    dt_safety: float = spec(0.2, "", lo=0, hi=1, lo_open=True,
                            doc="fraction of velocity Verlet's stability limit 2 / omega_max, "
                                "omega_max from every ball's contacts, rotation included")
    skin_ratio: float = spec(0.2, "", lo=0, lo_open=True,
                             doc="Verlet skin as a fraction of the largest radius")
    kernel_mode: str = spec("auto", choices=("auto", "serial", "parallel"),
                            doc="serial-fused launches, parallel ones, or pick by ball count")
    arch: str = spec("cpu", choices=("cpu", "cuda", "vulkan", "metal", "gpu"), doc="Taichi backend")
    precision: str = spec("f64", choices=("f64", "f32"), doc="floating point precision")
    threads: typing.Optional[int] = spec(None, "", lo=1, doc="CPU threads (null: all cores)")
    max_speed_m_s: float = spec(50.0, "m/s", lo=0, lo_open=True,
                                doc="a ball faster than this stops the run with a diagnostic")


@dataclass(frozen=True)
class BallFeedConfig:
    n: int = spec(300, "", lo=1, hi=1_000_000, doc="number of balls")
    d_min_mm: float = spec(14.0, "mm", lo=0, lo_open=True, doc="smallest diameter")
    d_max_mm: float = spec(28.0, "mm", lo=0, lo_open=True, doc="largest diameter")
    seed: int = spec(1, "", lo=0, doc="random seed of sizes and positions")

    def validate(self, where):
        if self.d_max_mm < self.d_min_mm:
            raise ConfigError(f"{_join(where, 'd_max_mm')} = {self.d_max_mm} must be >= "
                              f"d_min_mm = {self.d_min_mm}")


@dataclass(frozen=True)
class SettleStopConfig:
    time_s: float = spec(0.5, "s", lo=0, lo_open=True, doc="simulated time limit")
    kinetic_ratio: float = spec(1e-6, "", lo=0, doc="stop once kinetic energy < this x gravity energy released")


@dataclass(frozen=True)
class OutputConfig:
    every_s: float = spec(0.01, "s", lo=0, lo_open=True, doc="time between rows of the time series")


@dataclass(frozen=True)
class SettleConfig:
    """A box of balls settling under gravity: the engine's own job (physics.md §1)."""
    scene: str = spec("settle", choices=("settle",), doc="scene kind")
    box_mm: typing.Tuple[float, ...] = spec((150.0, 150.0, 400.0), "mm", lo=0, lo_open=True,
                                            doc="box edge lengths x, y, z")
    feed: BallFeedConfig = field(default_factory=BallFeedConfig)
    material: MaterialConfig = field(default_factory=MaterialConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    numerics: NumericsConfig = field(default_factory=NumericsConfig)
    stop: SettleStopConfig = field(default_factory=SettleStopConfig)
    output: OutputConfig = field(default_factory=OutputConfig)

    def validate(self, where):
        if len(self.box_mm) != 3:
            raise ConfigError(f"{_join(where, 'box_mm')} needs three edge lengths, got "
                              f"{len(self.box_mm)}")
        if min(self.box_mm) <= self.feed.d_max_mm:
            raise ConfigError(f"{_join(where, 'box_mm')} = {list(self.box_mm)} must exceed "
                              f"feed.d_max_mm = {self.feed.d_max_mm} in every axis")


@dataclass(frozen=True)
class GeometryConfig:
    """Table 1 of the paper (mm, degrees)."""
    feed_opening_mm: float = spec(55.0, "mm", lo=0, lo_open=True, doc="F, width of the feed entrance")
    css_mm: float = spec(15.0, "mm", lo=0, lo_open=True, doc="closed side setting (< F)")
    throw_mm: float = spec(4.5, "mm", lo=0, doc="throw s")
    bite_angle_deg: float = spec(20.0, "deg", lo=0, hi=90, lo_open=True, hi_open=True,
                                 doc="bite angle beta between concave and mantle")
    cone_angle_deg: float = spec(45.0, "deg", lo=0, hi=90, lo_open=True, hi_open=True,
                                 doc="cone angle alpha at the mantle base")
    eccentric_angle_deg: float = spec(2.0, "deg", lo=0, hi=90, hi_open=True,
                                      doc="eccentric angle gamma of the mantle axis")
    parallel_length_mm: float = spec(50.0, "mm", lo=0, lo_open=True, doc="parallel zone length")
    mantle_bottom_diameter_mm: float = spec(300.0, "mm", lo=0, lo_open=True, doc="Dc")
    eccentric_offset: str = spec("s", choices=("s", "s/2"),
                                 doc="offset of the mantle bottom centre: s (Table 2) or s/2 (text)")

    def params(self):
        """The geometry module's CrusherParams (SI) for these values."""
        from .geometry import CrusherParams
        return CrusherParams.from_mm_deg(
            F=self.feed_opening_mm, css=self.css_mm, throw=self.throw_mm,
            bite_angle=self.bite_angle_deg, cone_angle=self.cone_angle_deg,
            eccentric_angle=self.eccentric_angle_deg, parallel_length=self.parallel_length_mm,
            mantle_bottom_diameter=self.mantle_bottom_diameter_mm,
            eccentric_offset=self.eccentric_offset)

    def validate(self, where):
        if not self.css_mm < self.feed_opening_mm:
            raise ConfigError(f"{_join(where, 'css_mm')} = {self.css_mm} mm is out of range: "
                              f"allowed (0, feed_opening_mm = {self.feed_opening_mm}) mm")


@dataclass(frozen=True)
class MotionConfig:
    speed_rpm: float = spec(300.0, "rpm", lo=0, doc="eccentric speed")
    spin: str = spec("paper", choices=("paper", "none", "given"),
                     doc="mantle spin: Eq. 1 rolling head, none, or spin_rpm")
    spin_rpm: float = spec(0.0, "rpm", doc="spin relative to the gyrating frame when spin = given")


@dataclass(frozen=True)
class CrusherSettleConfig:
    max_time_s: float = spec(0.6, "s", lo=0, lo_open=True, doc="longest settling on wall 2")
    kinetic_ratio: float = spec(1e-3, "", lo=0,
                                doc="settled once kinetic energy < this x gravity energy released")


@dataclass(frozen=True)
class CrusherStopConfig:
    time_s: float = spec(10.0, "s", lo=0, lo_open=True,
                         doc="simulated time limit after the mantle starts")
    stall_s: float = spec(1.0, "s", lo=0, lo_open=True,
                          doc="no exit for this long: the chamber is choked, the run stops")


SQRT2_SIEVES_MM = (1.0, 1.4, 2.0, 2.8, 4.0, 5.6, 8.0, 11.2, 16.0, 22.4, 31.5)
#: ISO 565's R40/3 series (ratio 2^(1/4)) from 1 to 31.5 mm: twice as fine as the
#: sqrt(2) series, and below 1.86 mm, the smallest piece a triple split of a ball at
#: the 4 mm comminution limit makes
FINE_SIEVES_MM = (1.0, 1.18, 1.4, 1.7, 2.0, 2.36, 2.8, 3.35, 4.0, 4.75, 5.6, 6.7, 8.0, 9.5, 11.2,
                  13.2, 16.0, 19.0, 22.4, 26.5, 31.5)


@dataclass(frozen=True)
class CrusherOutputConfig:
    every_s: float = spec(0.01, "s", lo=0, lo_open=True, doc="time between time-series rows")
    sieves_mm: typing.Tuple[float, ...] = spec(FINE_SIEVES_MM, "mm", lo=0, lo_open=True,
                                               doc="sieve series for the PSD table (increasing); "
                                                   "P10/P50/P80 come from the balls themselves")

    def validate(self, where):
        if list(self.sieves_mm) != sorted(set(self.sieves_mm)) or not self.sieves_mm:
            raise ConfigError(f"{_join(where, 'sieves_mm')} must be a non-empty increasing list")


@dataclass(frozen=True)
class CrusherFeedConfig(BallFeedConfig):
    n: int = spec(200, "", lo=1, hi=1_000_000, doc="number of feed balls (paper: 200)")


@dataclass(frozen=True)
class BreakageConfig:
    """Particle replacement (physics.md §2-4; Table 4 defaults)."""
    enabled: bool = spec(True, doc="break balls that reach their strength")
    criterion: str = spec("q", choices=("q", "contact_force"),
                          doc="q >= 0.9 sigma_s (paper) or max contact force >= sigma_s d^2")
    split: str = spec("triple", choices=("triple", "equal"), doc="breakage function")
    sigma0_ref_mpa: float = spec(18.2, "MPa", lo=0, lo_open=True, doc="37 % strength at d0")
    d0_mm: float = spec(28.0, "mm", lo=0, lo_open=True, doc="reference size of sigma0_ref")
    size_exponent_b: float = spec(-1.1, "", lo=-10, hi=10, doc="size effect sigma0 ~ d^b")
    weibull_modulus: float = spec(2.65, "", lo=0, lo_open=True, hi=100,
                                  doc="Weibull modulus m (Table 4: 2.65; text: 2.95)")
    d_min_mm: float = spec(4.0, "mm", lo=0, doc="comminution limit: smaller balls never break")
    relaxation: str = spec("grow", choices=("expand", "inscribed", "grow", "freeze", "none"),
                           doc="how fragment overlaps are relaxed: fragments inscribed in "
                               "their parent without overlap (mass kept, contact sphere "
                               "smaller) that regrow into free space (expand) or stay "
                               "small (inscribed), fragments that grow into place, the paper's freeze "
                               "state, or not at all")
    freeze_tolerance: float = spec(0.01, "", lo=0, lo_open=True,
                                   doc="freeze ends when fragment overlaps < this x radius")
    freeze_max_cycles: int = spec(5000, "", lo=1, doc="cycle cap of one freeze")
    freeze_energy_tolerance: float = spec(1e-4, "", lo=0,
                                          doc="freeze also ends when kinetic energy < this x "
                                              "its starting strain energy")
    grow_speed_m_s: float = spec(0.5, "m/s", lo=0, lo_open=True,
                                 doc="relaxation grow: speed at which a fragment's contact "
                                     "radius grows to its radius")
    seed: int = spec(7, "", lo=0, doc="random seed of strengths and split axes")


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

    def validate(self, where):
        if self.numerics.precision == "f32":
            raise ConfigError(f"{_join(where, 'numerics.precision')} = f32 is refused for the "
                              "crusher: at the paper case's dt once fragments form (3.7e-8 s) a "
                              "ball 0.2 m from the axis moving 0.1 m/s advances 3.7e-9 m a "
                              "step, below f32's rounding there (1.5e-8 m), so slow balls "
                              "would not move; use f64")


SCENES = {"settle": SettleConfig, "crusher": CrusherConfig}


def load_run_config(path):
    """Load a run config; the ``scene`` key picks the schema (default crusher)."""
    data = load_yaml(path)
    scene = data.get("scene", "crusher")
    if not isinstance(scene, str) or scene not in SCENES:
        raise ConfigError(f"{path}: scene = {scene!r}: allowed {', '.join(SCENES)}")
    try:
        return build(SCENES[scene], data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None
