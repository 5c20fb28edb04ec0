"""The schema machinery: fields with unit, range and reason (spec), YAML loading that
refuses duplicate keys, the typed build with its refusals, and the reasons for the
ranges (WHY_*)."""
from dataclasses import MISSING, field, fields, is_dataclass
import math
import re
import typing

import yaml

class ConfigError(ValueError):
    """A configuration problem; the message names the key."""


def spec(default, unit="", lo=None, hi=None, lo_open=False, hi_open=False, choices=None, doc="",
         why=""):
    """A config field with unit, range [lo, hi] (open ends if asked) and choices; ``why``:
    the reason for the range (what a real machine, rock or run can have, with a source
    where there is one), given with every refusal of a value outside it."""
    meta = dict(unit=unit, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, choices=choices, doc=doc,
                why=why)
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


def _allowed_text(m):
    """'allowed [lo, hi] unit (why)' of a numeric field."""
    unit = f" {m['unit']}" if m.get("unit") else ""
    why = f" ({m['why']})" if m.get("why") else ""
    return f"allowed {_range_text(m)}{unit}{why}"


def _check_number(value, m, where):
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{where} = {value} must be finite: {_allowed_text(m)}")
    lo, hi = m["lo"], m["hi"]
    bad = (lo is not None and (value < lo or (m["lo_open"] and value == lo))) or \
          (hi is not None and (value > hi or (m["hi_open"] and value == hi)))
    if bad:
        unit = f" {m['unit']}" if m["unit"] else ""
        raise ConfigError(f"{where} = {value}{unit} is out of range: {_allowed_text(m)}")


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
                                   dict(lo=None, hi=None, choices=None, unit="", why=""),
                                   _join(where, name))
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


class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads exponent floats without a dot (1e9, 7e1, 1.5e9):
    PyYAML's YAML 1.1 resolver needs a dot and a signed exponent, so it reads
    those as strings."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def _refuse_duplicates(node, path, where=""):
    """ConfigError for a mapping key given twice (YAML would keep the last silently)."""
    if isinstance(node, yaml.SequenceNode):
        for k, item in enumerate(node.value):
            _refuse_duplicates(item, path, f"{where}[{k}]")
    if not isinstance(node, yaml.MappingNode):
        return
    seen = {}
    for key_node, value_node in node.value:
        key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
        line = key_node.start_mark.line + 1
        if key is not None:
            if key in seen:
                raise ConfigError(f"{path}: {_join(where, key)}: key given twice, on lines "
                                  f"{seen[key]} and {line}; keep one")
            seen[key] = line
        _refuse_duplicates(value_node, path, _join(where, key))


def load_yaml(path):
    """Read a YAML mapping, with clear errors for a missing or malformed file and a
    key given twice."""
    try:
        with open(path) as fh:
            loader = _Loader(fh)
            try:
                node = loader.get_single_node()
                if node is not None:
                    _refuse_duplicates(node, path)
                data = loader.construct_document(node) if node is not None else None
            finally:
                loader.dispose()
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
        why = f" (range: {m['why']})" if m.get("why") else ""
        lines.append(f"{prefix}{f.name} (default {default!r}{unit}{rng}): {m.get('doc', '')}{why}")
    return lines


def numeric_fields(cls, prefix=""):
    """{dotted key: (field, number type, is a list)} of every int and float field of
    ``cls`` and its sections (Optional and list fields included), recursively."""
    out = {}
    hints = typing.get_type_hints(cls)
    for f in fields(cls):
        tp = hints[f.name]
        if is_dataclass(tp):
            out.update(numeric_fields(tp, f"{prefix}{f.name}."))
            continue
        if typing.get_origin(tp) is typing.Union:
            tp = next(a for a in typing.get_args(tp) if a is not type(None))
        many = typing.get_origin(tp) in (list, tuple)
        if many:
            tp = typing.get_args(tp)[0]
        if tp in (int, float):
            out[prefix + f.name] = (f, tp, many)
    return out


# ------------------------------------------------ why each number has its range
#: simulated time spans (s)
WHY_TIME = ("1e4 s (2.8 h) of simulated time is beyond any DEM run: the paper's runs "
            "simulate seconds at steps of about 1e-7 s")
#: ball, fragment and sieve sizes (mm)
WHY_SIZE = ("rock pieces: cone crushers take feed below about 0.6 m and the largest primary "
            "gyratories (60-113 class: a 60 in = 1524 mm feed opening) boulders of about "
            "1.5 m; 2000 mm is above any crusher feed")
#: random seeds
WHY_WALL = ("a week of wall clock between checkpoints is longer than any run needs to "
            "survive a stop")
WHY_SEED = "a 32-bit unsigned seed, what every random generator accepts"
#: Young's moduli (GPa)
WHY_E = ("from 1 MPa (rubber, or a DEM stiffness scaled far down) to diamond's ~1,050-"
         "1,200 GPa, the stiffest solid; rocks 10-100 GPa (Table 4: 70)")
#: Poisson's ratios
WHY_NU = ("an isotropic elastic solid has nu < 0.5 (0.5: incompressible); rocks 0.1-0.35, "
          "steel 0.3")
#: Coulomb friction coefficients
WHY_FRICTION = ("rock on rock and rock on steel slide at 0.3-0.9 (Table 4: 0.37); no real "
                "pair needs more than 2")
#: speeds of impacts and growth (m/s)
WHY_SPEED = ("impacts in a crusher are a few m/s; 1e3 m/s is a rifle bullet's speed, far "
             "beyond any")
#: eccentric and spin speeds (rpm)
WHY_RPM = ("cone crushers gyrate at 200-500 rpm at the eccentric, primary gyratories at "
           "100-200 rpm; 3000 rpm, a 2-pole motor's synchronous speed at 50 Hz, is above any "
           "crusher drive")
#: energy ratios of the settling criteria
WHY_KINETIC = ("a fraction of the gravity energy released, which the kinetic energy comes from: "
               "a ratio above 1 would stop at once")
#: gyration counts of the steady-state window
WHY_GYRATIONS = ("500,000 gyrations is more than the longest run holds (stop.time_s 1e4 s at "
                 "3000 rpm)")
#: largest seed
MAX_SEED = 2 ** 32 - 1
