"""Typed, strict configuration: YAML -> frozen dataclasses, SI units inside.

Each section is a frozen dataclass whose fields carry their unit, allowed range
and meaning in ``metadata``. The loader rejects unknown keys, wrong types and
out-of-range values with a message that names the dotted key and the allowed
range, before any simulation starts. Config files use mm, GPa, MPa, rpm and
degrees where the key name says so (``d_min_mm``, ``youngs_modulus_gpa``); the
dataclasses keep those names and give the SI values as properties without the
suffix (``feed.d_min`` in m, ``material.youngs_modulus`` in Pa, ``motion.w_ecc`` in
rad/s), each conversion written once with the factors of units.py.

Modules: schema.py (spec, the loader, build and its refusals, the ranges'
reasons), sections.py (the sections both scenes use and the settling box),
crusher.py (the crusher's sections and their checks). The checks build what they
check once per config in a process and the scene takes it from them:
crusher_geometry (the chamber and its feed bin) and placed_feed (the batch feed).
"""
from .crusher import (BIN_KEYS, FEED_MODES, FINE_SIEVES_MM, MAX_BIN_HEIGHT_M, BreakageConfig,  # noqa: F401
                      CrusherConfig, CrusherFeedConfig, CrusherOutputConfig, CrusherSettleConfig,
                      CrusherSteadyConfig, CrusherStopConfig, GeometryConfig, MotionConfig,
                      crusher_geometry, placed_feed)
from .schema import (MAX_SEED, ConfigError, _check_number, _Loader, _range_text, build,  # noqa: F401
                     describe, load_yaml, numeric_fields, spec, to_dict)
from .sections import (FEED_FILL_LIMIT, BallFeedConfig, ContactConfig, MaterialConfig,  # noqa: F401
                       NumericsConfig, OutputConfig, SettleConfig, SettleStopConfig)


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
