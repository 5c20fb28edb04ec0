"""Property-based input checks (hypothesis): random configs are either accepted or
refused with a clean message naming the key, and random valid runs either complete
(with an exact mass balance) or stop with a diagnostic; nothing crashes Taichi or
leaks a Python traceback to the user.

Examples are drawn with a fixed seed (derandomize) so CI sees the same cases
every time; run with --hypothesis-seed=random to explore.
"""
import copy
import dataclasses
import os
import tempfile
import typing

import pandas as pd
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from taichi_crusher import cli, geometry
from taichi_crusher import config as cfg

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
with open(os.path.join(ROOT, "configs", "quick.yaml")) as fh:
    QUICK = yaml.safe_load(fh)


def leaf_keys(cls, prefix=""):
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(hints[f.name]):
            out += leaf_keys(hints[f.name], f"{prefix}{f.name}.")
        else:
            out.append(prefix + f.name)
    return out


KEYS = leaf_keys(cfg.CrusherConfig)
VALUES = st.one_of(
    st.integers(-10 ** 7, 10 ** 7), st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-1e3, 1e3), st.text(max_size=6), st.booleans(), st.none(),
    st.lists(st.integers(-5, 50), max_size=4), st.dictionaries(st.text(max_size=3),
                                                                st.integers(), max_size=2))


def with_key(data, dotted, value):
    out = copy.deepcopy(data)
    node = out
    *head, last = dotted.split(".")
    for part in head:
        if not isinstance(node.get(part), dict):
            node[part] = {}
        node = node[part]
    node[last] = value
    return out


def write(data, folder):
    path = os.path.join(folder, "run.yaml")
    with open(path, "w") as fh:
        yaml.safe_dump(data, fh)
    return path


def names_key(text, dotted):
    """The message names the dotted key, or its section and (for a check across
    two keys, e.g. d_max_mm >= d_min_mm) its own name."""
    section, leaf = dotted.split(".")[0], dotted.split(".")[-1]
    return dotted in text or (section in text and len(leaf) > 2 and leaf in text)


@settings(max_examples=300, deadline=None, derandomize=True)
@given(changes=st.lists(st.tuples(st.one_of(st.sampled_from(KEYS),
                                            st.sampled_from(["feed.nn", "geometry.css",
                                                             "bogus", "numerics.dtt"])),
                                  VALUES), min_size=1, max_size=3))
def test_random_configs_are_accepted_or_refused_naming_the_key(changes):
    """Up to three keys of the quick config set to arbitrary YAML values (any
    type, NaN, inf, huge, negative, unknown keys): loading either succeeds (and
    the chamber geometry builds or is refused with a ValueError message) or
    raises ConfigError whose message names one of the changed keys."""
    data = QUICK
    for key, value in changes:
        data = with_key(data, key, value)
    with tempfile.TemporaryDirectory() as tmp:
        path = write(data, tmp)
        try:
            conf = cfg.load_run_config(path)
        except cfg.ConfigError as exc:
            text = str(exc)
            assert any(names_key(text, key) for key, _ in changes), text
            return
    try:
        geometry.build_geometry(conf.geometry.params())
    except ValueError as exc:
        assert str(exc)


PHYSICAL = st.fixed_dictionaries({
    "geometry.css_mm": st.floats(8, 25), "geometry.throw_mm": st.floats(0, 8),
    "motion.speed_rpm": st.floats(0, 600), "feed.n": st.integers(1, 25),
    "feed.d_min_mm": st.floats(10, 20), "feed.seed": st.integers(0, 99),
    "material.youngs_modulus_gpa": st.floats(0.1, 1.0), "contact.friction": st.floats(0, 1),
    "contact.damping_ratio": st.floats(0, 0.95), "breakage.enabled": st.booleans(),
    "breakage.relaxation": st.sampled_from(["expand", "inscribed", "grow", "freeze", "none"]),
    "breakage.split": st.sampled_from(["triple", "equal"]),
    "breakage.sigma0_ref_mpa": st.floats(0.3, 30), "numerics.dt_safety": st.floats(0.05, 1.0),
    "numerics.max_speed_m_s": st.floats(0.5, 50),
})


@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(values=PHYSICAL, d_span=st.floats(0, 10))
def test_random_valid_runs_complete_or_stop_with_a_diagnostic(values, d_span, capsys):
    """Short crusher runs (0.05 s settling, 0.25 s of mantle motion: the feed
    falls into the chamber, soft rock breaks) of random valid settings, dt safety
    up to 1 (the stability limit), every relaxation, and speed bounds from 0.5
    m/s (below a ball's falling speed, so some runs stop):
    `taichi-crusher run` exits 0 with the mass balance closed to 1e-12, or 1 with
    one 'error: ...' line naming the cause; a run stopped by the engine names
    the step and the ball and has still written its tables (summary stop_reason
    "error: ..."). Never an uncaught exception."""
    data = copy.deepcopy(QUICK)
    values = dict(values)
    values["feed.d_max_mm"] = values["feed.d_min_mm"] + d_span
    values.update({"settle.max_time_s": 0.05, "stop.time_s": 0.25, "output.every_s": 0.05})
    for key, value in values.items():
        data = with_key(data, key, value)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out")
        code = cli.main(["run", write(data, tmp), "--out", out, "--quiet"])
        err = capsys.readouterr().err
        assert code in (0, 1), err
        if code == 0:
            s = pd.read_csv(os.path.join(out, "summary.csv")).iloc[0]
            assert abs(s["mass_balance_error"]) <= 1e-12
        else:
            lines = [ln for ln in err.splitlines() if ln.startswith("error: ")]
            assert len(lines) == 1 and len(lines[0]) > 20, err
            assert "Traceback" not in err
            if lines[0].startswith("error: step "):
                assert " ball " in lines[0]
                s = pd.read_csv(os.path.join(out, "summary.csv")).iloc[0]
                assert str(s["stop_reason"]).startswith("error")
