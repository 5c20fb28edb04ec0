"""Property-based input checks (hypothesis): random configs are either accepted or
refused with a clean message naming the key, and random valid runs either complete
(with an exact mass balance) or stop with a diagnostic; nothing crashes Taichi or
leaks a Python traceback to the user.

Examples are drawn with a fixed seed (derandomize) so CI sees the same cases
every time; run with --hypothesis-seed=random to explore.
"""
import contextlib
import copy
import dataclasses
import io
import os
import tempfile
import typing

import numpy as np
import pandas as pd
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from taichi_crusher import cli, feed, geometry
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


def _leaf_fields(cls, prefix=""):
    hints = typing.get_type_hints(cls)
    out = {}
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(hints[f.name]):
            out.update(_leaf_fields(hints[f.name], f"{prefix}{f.name}."))
        else:
            out[prefix + f.name] = f
    return out


QUICK_CONF = cfg.to_dict(cfg.build(cfg.CrusherConfig, QUICK))


def near(key):
    """Plausible values of a key: its choices, or its quick-config value times 0 to 4
    (the edges of the geometry, the feed and the numerics, where a config is
    close to being refused)."""
    node = QUICK_CONF
    for part in key.split("."):
        node = node[part]
    f = _leaf_fields(cfg.CrusherConfig)[key]
    if f.metadata.get("choices"):
        return st.sampled_from(f.metadata["choices"])
    if isinstance(node, bool):
        return st.booleans()
    if isinstance(node, int):
        return st.floats(0, 4).map(lambda u: int(node * u))
    if isinstance(node, float):
        return st.floats(0, 4).map(lambda u: node * u)
    return st.floats(1e-7, 1.0) if node is None else st.just(node)


PLAUSIBLE = st.sampled_from(KEYS).flatmap(lambda k: st.tuples(st.just(k), near(k)))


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


@settings(max_examples=200, deadline=None, derandomize=True)
@given(changes=st.lists(st.one_of(
    st.tuples(st.one_of(st.sampled_from(KEYS), st.sampled_from(["feed.nn", "geometry.css",
                                                                 "bogus", "numerics.dtt"])),
              VALUES),
    PLAUSIBLE), min_size=1, max_size=3))
def test_random_configs_are_accepted_or_refused_naming_the_key(changes):
    """Up to three keys of the quick config set to arbitrary YAML values (any
    type, NaN, inf, huge, negative, unknown keys) or to plausible ones (0 to 4
    times the quick config's value: near the edges of what the geometry, the
    feed bin and the time step allow). Refused: `taichi-crusher run`
    exits 2 with one 'error: ...' line naming one of the changed keys, no
    traceback, and writes nothing. Accepted: the scene can be set up, the chamber
    builds and the feed lies in the feed bin without overlaps (what the run
    starts from; a run that then stops for a physical reason has its own test
    below)."""
    data = QUICK
    for key, value in changes:
        data = with_key(data, key, value)
    with tempfile.TemporaryDirectory() as tmp:
        path = write(data, tmp)
        try:
            conf = cfg.load_run_config(path)
        except cfg.ConfigError:
            out = os.path.join(tmp, "out")
            err, std = io.StringIO(), io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std):
                code = cli.main(["run", path, "--out", out])
            lines = err.getvalue().splitlines()
            assert code == 2, err.getvalue()
            assert len(lines) == 1 and lines[0].startswith("error: "), err.getvalue()
            assert any(names_key(lines[0], key) for key, _ in changes), lines[0]
            assert "Traceback" not in err.getvalue() + std.getvalue()
            assert sorted(os.listdir(tmp)) == ["run.yaml"]
            event("refused")
            return
    event("accepted")
    geo = cfg.crusher_geometry(conf)
    f = conf.feed
    if f.mode == "choke":         # starts empty; its top-ups are test_choke.py's
        assert geo.bin_height > 0
        return
    d, x = feed.crusher_feed(f.n, f.d_min_mm * 1e-3, f.d_max_mm * 1e-3, f.seed, geo)
    assert d.max() < geo.feed_gap_measured
    assert np.all(np.hypot(x[:, 0], x[:, 1]) + d / 2 <= geo.bin_radius)
    assert np.all(x[:, 2] - d / 2 >= geo.z_top) and \
        np.all(x[:, 2] + d / 2 <= geo.z_top + geo.bin_height)
    gaps = np.linalg.norm(x[:, None] - x[None], axis=-1) - (d[:, None] + d[None]) / 2
    assert np.all(gaps[~np.eye(len(d), dtype=bool)] > 0)


PHYSICAL = st.fixed_dictionaries({
    "geometry.css_mm": st.floats(8, 25), "geometry.throw_mm": st.floats(0, 8),
    "motion.speed_rpm": st.floats(0, 600), "feed.n": st.integers(1, 25),
    "feed.d_min_mm": st.floats(10, 20), "feed.seed": st.integers(0, 99),
    "material.youngs_modulus_gpa": st.floats(0.1, 1.0), "contact.friction": st.floats(0, 1),
    "contact.damping_ratio": st.floats(0, 0.95), "breakage.enabled": st.booleans(),
    "breakage.relaxation": st.sampled_from(["memory", "expand", "inscribed", "grow", "freeze",
                                                    "none"]),
    "breakage.split": st.sampled_from(["triple", "equal"]),
    "contact.model": st.sampled_from(["linear", "hertz_mindlin"]),
    "breakage.sigma0_ref_mpa": st.floats(0.3, 30), "numerics.dt_safety": st.floats(0.05, 1.0),
    "numerics.max_speed_m_s": st.floats(0.5, 50),
})


@pytest.mark.slow
@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(values=PHYSICAL, d_span=st.floats(0, 10))
def test_random_valid_runs_complete_or_stop_with_a_diagnostic(values, d_span, capsys):
    """Short crusher runs (0.05 s settling, 0.25 s of mantle motion: the feed
    falls into the chamber, soft rock breaks) of random valid settings, dt safety
    up to 1 (the stability limit), every relaxation, both contact laws (the freeze
    under the linear law, the only one it takes), and speed bounds from 0.5
    m/s (below a ball's falling speed, so some runs stop):
    `taichi-crusher run` exits 0 with the mass balance closed to 1e-12, or 1 with
    one 'error: ...' line naming the cause; a run stopped by the engine names
    the step and the ball and has still written its tables (summary stop_reason
    "error: ..."). Never an uncaught exception."""
    data = copy.deepcopy(QUICK)
    values = dict(values)
    values["feed.d_max_mm"] = values["feed.d_min_mm"] + d_span
    if values["breakage.relaxation"] == "freeze":
        values["contact.model"] = "linear"      # the freeze softens linear springs only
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


# ------------------------------------------------ every number has a range (issue 34)
#: (scene dataclass, dotted key, field, number type, list?) of every int and float key
NUMERIC = [(cls, key, *spec) for cls in (cfg.CrusherConfig, cfg.SettleConfig)
           for key, spec in cfg.numeric_fields(cls).items()]


def outside(value, m):
    """True when ``value`` lies outside the field's range (NaN and inf always do)."""
    if isinstance(value, float) and not np.isfinite(value):
        return True
    return value < m["lo"] or (m["lo_open"] and value == m["lo"]) or \
        value > m["hi"] or (m["hi_open"] and value == m["hi"])


def out_of_range(m, tp):
    """Values outside a field's range: just past either end (the end itself where it
    is open), anywhere beyond, and absurd ones (1e7, -1, NaN, inf) where they are out."""
    lo, hi = m["lo"], m["hi"]
    absurd = [10 ** 7, -1, 2 ** 64, -(10 ** 7)]
    if tp is int:
        return st.one_of(st.sampled_from([lo - 1, hi + 1]), st.integers(max_value=lo - 1),
                         st.integers(min_value=hi + 1),
                         st.sampled_from([v for v in absurd if outside(v, m)]))
    edges = [lo if m["lo_open"] else float(np.nextafter(lo, -np.inf)),
             hi if m["hi_open"] else float(np.nextafter(hi, np.inf))]
    absurd = [float(v) for v in absurd] + [1e300, float("nan"), float("inf"), float("-inf")]
    return st.one_of(st.sampled_from(edges),
                     st.floats(max_value=lo, exclude_max=not m["lo_open"]),
                     st.floats(min_value=hi, exclude_min=not m["hi_open"]),
                     st.sampled_from([v for v in absurd if outside(v, m)]))


@pytest.mark.parametrize("scene, key, f, tp, many", NUMERIC,
                         ids=[f"{c.__name__}-{k}" for c, k, *_ in NUMERIC])
@settings(max_examples=15, deadline=None, derandomize=True)
@given(data=st.data())
def test_every_number_out_of_its_range_is_refused_naming_the_key(scene, key, f, tp, many, data):
    """Every int and float key of every section, of both scenes (its list items too),
    has a finite range, and a value just past either end, far beyond it, or absurd
    (1e7, -1, NaN, inf) is refused with a ConfigError naming the full dotted key, the
    allowed range and why it is that range. Built from a minimal dict: the value is
    refused where it is read, before the scene's slower checks."""
    m = f.metadata
    assert m["lo"] is not None and m["hi"] is not None and m["why"], key
    value = data.draw(out_of_range(m, tp), label=key)
    assert outside(value, m)
    with pytest.raises(cfg.ConfigError) as err:
        cfg.build(scene, with_key({}, key, [value] if many else value))
    text = str(err.value)
    assert text.startswith(key + ("[0] = " if many else " = ")), text
    assert f"allowed {cfg._range_text(m)}" in text and m["why"] in text, text
    assert "is out of range" in text or "must be finite" in text, text
