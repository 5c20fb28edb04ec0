"""The config loader refuses bad input with a message naming the key, before any work."""
import dataclasses
import os

import pytest
import yaml

from taichi_crusher import cli
from taichi_crusher import config as cfg

BAD = [
    ({"feeed": {"n": 3}}, "feeed: unknown key"),
    ({"feed": {"n": -3}}, "feed.n = -3 is out of range"),
    ({"feed": {"n": 2.5}}, "feed.n: expected an integer"),
    ({"feed": {"n": "ten"}}, "feed.n: expected an integer"),
    ({"feed": {"d_min_mm": 0}}, "feed.d_min_mm = 0.0 mm is out of range"),
    ({"feed": {"d_min_mm": 20, "d_max_mm": 10}}, "feed.d_max_mm = 10.0 must be >= d_min_mm"),
    ({"material": {"youngs_modulus_gpa": -70}}, "material.youngs_modulus_gpa = -70.0 GPa"),
    ({"contact": {"damping_ratio": 1.0}}, "contact.damping_ratio = 1.0 is out of range"),
    ({"contact": {"friction": True}}, "contact.friction: expected a number"),
    ({"numerics": {"kernel_mode": "fast"}}, "numerics.kernel_mode = 'fast': allowed one of auto"),
    ({"numerics": {"dt_safety": 1.5}}, "numerics.dt_safety = 1.5 is out of range"),
    ({"numerics": {"dt": -1e-7}}, "numerics.dt = -1e-07 s is out of range"),
    ({"numerics": {"arch": "tpu"}}, "numerics.arch = 'tpu'"),
    ({"numerics": {"dt": 1e-3}}, "numerics.dt = 0.001 s is out of range: allowed (0, "),
    ({"box_mm": [100, 100]}, "box_mm needs three edge lengths"),
    ({"box_mm": [20, 100, 100]}, "must exceed feed.d_max_mm"),
    ({"stop": {"time_s": float("inf")}}, "stop.time_s = inf must be finite"),
    ({"stop": 3}, "stop: expected a mapping"),
    ({"scene": "crusherx"}, "scene = 'crusherx'"),
]
SETTLE = [({"scene": "settle", **data}, message) for data, message in BAD] + [
    ({"scene": "settle", "feed": {"n": 5000}}, "feed.n = 5000 balls of feed.d_min_mm - d_max_mm "
                                               "= 14.0 - 28.0 mm cannot be placed in box_mm"),
    ({"scene": "settle", "box_mm": [40, 40, 40], "feed": {"n": 40}}, "feed.n = 40 balls"),
]
CRUSHER = [
    ({"geometry": {"css_mm": 0}}, "geometry.css_mm = 0.0 mm is out of range"),
    ({"geometry": {"css_mm": -3}}, "geometry.css_mm = -3.0 mm is out of range"),
    ({"geometry": {"css_mm": 60}}, "geometry.css_mm = 60.0 mm is out of range: allowed (0, "
                                   "feed_opening_mm = 55.0)"),
    ({"geometry": {"bite_angle_deg": 90}}, "geometry.bite_angle_deg = 90.0 deg is out of range"),
    ({"geometry": {"bite_angle_deg": 0}}, "geometry.bite_angle_deg = 0.0 deg is out of range"),
    ({"geometry": {"eccentric_offset": "2s"}}, "geometry.eccentric_offset = '2s'"),
    ({"motion": {"speed_rpm": -300}}, "motion.speed_rpm = -300.0 rpm is out of range"),
    ({"motion": {"spin": "backwards"}}, "motion.spin = 'backwards'"),
    ({"stop": {"stall_s": 0}}, "stop.stall_s = 0.0 s is out of range"),
    ({"output": {"sieves_mm": [4, 2]}}, "output.sieves_mm must be a non-empty increasing list"),
    ({"geometry": {"css": 15}}, "geometry.css: unknown key"),
    # geometries the construction cannot build or that are degenerate: the key and
    # the range the other values allow
    ({"geometry": {"bite_angle_deg": 89}}, "geometry.bite_angle_deg = 89.0 deg is out of range: "
                                           "allowed (10.87, 47) deg"),
    ({"geometry": {"bite_angle_deg": 8}}, "geometry.bite_angle_deg = 8.0 deg is out of range"),
    ({"geometry": {"eccentric_angle_deg": 0}}, "geometry.eccentric_angle_deg = 0.0 deg is out of "
                                               "range: allowed (0, 10) deg"),
    ({"geometry": {"eccentric_angle_deg": 12}}, "geometry.eccentric_angle_deg = 12.0 deg"),
    ({"geometry": {"parallel_length_mm": 300}}, "geometry.parallel_length_mm = 300.0 mm is out "
                                                "of range: allowed (0, 152.5) mm"),
    ({"geometry": {"mantle_bottom_diameter_mm": 20}}, "geometry.bite_angle_deg: no bite angle "
                                                      "fits"),
    ({"geometry": {"throw_mm": 0, "parallel_length_mm": 140}}, "geometry: the chamber never "
                                                               "opens"),
    # feeds that cannot enter the feed opening or be placed in the bin
    ({"feed": {"d_max_mm": 400}}, "feed.d_max_mm = 400.0 mm is out of range: allowed (0, 55) mm"),
    ({"feed": {"n": 1000}}, "feed.n = 1000 balls of 14.0 - 28.0 mm need a feed bin 1.25 m "
                            "tall (radius 75.0 mm, set by geometry.feed_opening_mm"),
    ({"feed": {"mode": "choke", "choke_level_mm": 2000}}, "feed.choke_level_mm = 2000.0 mm need "
                                                         "a feed bin"),
    ({"feed": {"mode": "batched"}}, "feed.mode"),
    ({"feed": {"psd_sizes_mm": [14, 28], "psd_passing_pct": [0, 100]}},
     "a feed PSD table is for feed.mode = choke"),
    ({"feed": {"n": 200, "d_min_mm": 50, "d_max_mm": 54}}, "need a feed bin 3.40 m tall"),
    ({"geometry": {"cone_angle_deg": 10}}, "feed.d_max_mm = 28.0 mm is out of range: allowed "
                                           "(0, 7.44) mm"),
]


def assert_refused(path, message, tmp_path, capsys):
    """The config at ``path`` is refused with ``message`` by the loader and by the CLI
    (exit 2, the message on stderr, no output folder)."""
    with pytest.raises(cfg.ConfigError) as err:
        cfg.load_run_config(path)
    assert message in str(err.value)
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("data, message", SETTLE + CRUSHER)
def test_bad_config_names_the_key(tmp_path, data, message, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    assert_refused(path, message, tmp_path, capsys)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(cfg.ConfigError, match="config file not found"):
        cfg.load_run_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("feed: [1, 2\n")
    with pytest.raises(cfg.ConfigError, match="not valid YAML"):
        cfg.load_run_config(bad)


def test_defaults_round_trip(tmp_path):
    conf = cfg.load_run_config(_write(tmp_path, {"scene": "settle", "feed": {"n": 10}}))
    assert conf.feed.n == 10 and conf.material.youngs_modulus_gpa == 70.0
    again = cfg.build(cfg.SettleConfig, cfg.to_dict(conf))
    assert again == conf


def test_crusher_defaults_are_the_paper_case(tmp_path):
    conf = cfg.load_run_config(_write(tmp_path, {"scene": "crusher"}))
    assert conf.geometry.css_mm == 15.0 and conf.motion.speed_rpm == 300.0
    assert conf.feed.n == 200 and (conf.feed.d_min_mm, conf.feed.d_max_mm) == (14.0, 28.0)


def _write(tmp_path, data):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_key_given_twice_is_refused_with_both_lines(tmp_path, capsys):
    path = tmp_path / "twice.yaml"
    path.write_text("scene: crusher\ngeometry:\n  css_mm: 12\n  throw_mm: 4\n  css_mm: 18\n"
                    "feed: {n: 20}\n")
    with pytest.raises(cfg.ConfigError, match=r"geometry.css_mm: key given twice, on lines 3 "
                                              r"and 5"):
        cfg.load_run_config(path)
    path.write_text("feed: {n: 20}\nstop: {time_s: 1}\nfeed: {n: 30}\n")
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "feed: key given twice, on lines 1 and 3" in err
    assert not out.exists()


def test_exponent_floats_without_a_dot_are_numbers(tmp_path):
    """YAML 1.1 (PyYAML) reads 1e9 as a string; the loader reads it as the number."""
    path = tmp_path / "exp.yaml"
    path.write_text("scene: crusher\ngeometry: {css_mm: 1.2e1}\nmaterial: {youngs_modulus_gpa: 7e1}\n"
                    "contact: {wall_stiffness: 1e13, friction: 37E-2}\nnumerics: {dt: 2e-7}\n")
    conf = cfg.load_run_config(path)
    assert conf.geometry.css_mm == 12.0 and conf.material.youngs_modulus_gpa == 70.0
    assert conf.contact.wall_stiffness == 1e13 and conf.contact.friction == 0.37
    assert conf.numerics.dt == 2e-7
    path.write_text("geometry: {css_mm: 1e9}\n")
    with pytest.raises(cfg.ConfigError, match=r"geometry.css_mm = 1000000000.0 mm is out of "
                                              r"range"):
        cfg.load_run_config(path)
    path.write_text("scene: crusher\nfeed: {n: 1e1}\n")         # a float where an int goes
    with pytest.raises(cfg.ConfigError, match="feed.n: expected an integer, got float 10.0"):
        cfg.load_run_config(path)


def test_a_sweep_case_with_a_geometry_that_cannot_be_built_is_refused(tmp_path):
    from taichi_crusher import sweep
    base = tmp_path / "base.yaml"
    base.write_text("scene: crusher\nfeed: {n: 20}\n")
    sw = tmp_path / "sw.yaml"
    sw.write_text("base: base.yaml\naxes: {geometry.bite_angle_deg: [20, 60]}\n")
    with pytest.raises(cfg.ConfigError, match=r"case 1 \(geometry.bite_angle_deg=60\): "
                                              r"geometry.bite_angle_deg = 60.0 deg is out of range"):
        sweep.Sweep(sw)


def test_library_defaults_are_the_configs():
    """One set of defaults: the library's Breaker, Material and Contact built with no
    arguments equal what the config sections' defaults build (Table 4), and the
    config's lists of choices are the library's own."""
    from taichi_crusher import breakage, geometry
    from taichi_crusher.simulation import Contact, Material
    conf = cfg.BreakageConfig().breaker()
    lib = breakage.Breaker()
    assert conf.params == pytest.approx(lib.params)
    assert (conf.kind, conf.relaxation, conf.grow_speed, conf.freeze_max_cycles,
            conf.freeze_energy_tolerance) == (lib.kind, lib.relaxation, lib.grow_speed,
                                              lib.freeze_max_cycles, lib.freeze_energy_tolerance)
    assert conf.rng.uniform() == lib.rng.uniform()            # the same seed
    assert cfg.MaterialConfig().model() == Material()
    assert cfg.ContactConfig().to_contact() == Contact()
    meta = {f.name: f.metadata for f in dataclasses.fields(cfg.BreakageConfig)}
    assert meta["relaxation"]["choices"] == breakage.RELAXATIONS
    assert meta["split"]["choices"] == breakage.SPLITS
    spin = {f.name: f.metadata for f in dataclasses.fields(cfg.MotionConfig)}["spin"]
    assert spin["choices"] == geometry.SPIN_MODES


@pytest.mark.parametrize("name", sorted(os.listdir(os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "configs", "sweeps"))))
def test_every_shipped_sweep_file_builds_every_case(name):
    """A key the config refuses, in any shipped sweep, fails here and not hours into a run."""
    from taichi_crusher import sweep
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    s = sweep.Sweep(os.path.join(root, "configs", "sweeps", name))
    assert s.cases and all(c["data"]["scene"] == "crusher" for c in s.cases)


def _quick_with(tmp_path, section, text):
    """configs/quick.yaml with one line of YAML added to (or replacing a key of) a section."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    data = cfg.load_yaml(os.path.join(root, "configs", "quick.yaml"))
    data.setdefault(section, {}).update(yaml.load(text, Loader=cfg._Loader))
    return _write(tmp_path, data)


def test_an_absurd_eccentric_speed_is_refused_with_its_range_and_why(tmp_path, capsys):
    """Issue 34: `speed_rpm: 1e7` (an exponent float) used to run to completion."""
    path = _quick_with(tmp_path, "motion", "speed_rpm: 1e7")
    message = ("motion.speed_rpm = 10000000.0 rpm is out of range: allowed [0, 3000] rpm "
               "(cone crushers gyrate at 200-500 rpm")
    assert_refused(path, message, tmp_path, capsys)


def test_a_geometry_bound_names_the_keys_that_set_it(tmp_path):
    """A cone angle of 3 deg leaves the quick case's 50 mm parallel zone too long: the
    refusal names parallel_length_mm and the cone angle (the key that was changed)."""
    path = _quick_with(tmp_path, "geometry", "cone_angle_deg: 3.0")
    with pytest.raises(cfg.ConfigError, match=r"geometry.parallel_length_mm = 50.0 mm is out of "
                                              r"range: allowed \(0, 45.49\) mm for this geometry "
                                              r".*: the bound is set by cone_angle_deg = 3.0, "
                                              r"bite_angle_deg = 20.0"):
        cfg.load_run_config(path)


def test_every_number_has_a_range_and_a_reason():
    """Every int and float key of both scenes has a finite lower and upper bound and
    the reason for them in its metadata (tests/test_properties.py draws values
    outside them)."""
    for scene in (cfg.CrusherConfig, cfg.SettleConfig):
        keys = cfg.numeric_fields(scene)
        assert {"motion.speed_rpm", "steady.window_gyrations", "breakage.max_events",
                "settle.max_time_s"} <= set(keys) if scene is cfg.CrusherConfig else \
            {"box_mm", "feed.n", "stop.time_s", "numerics.dt"} <= set(keys)
        for key, (f, tp, many) in keys.items():
            m = f.metadata
            assert m["lo"] is not None and m["hi"] is not None and m["lo"] < m["hi"], key
            assert len(m["why"]) > 20, key
            default = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            for v in (default or () if many else [default]):
                if v is not None:
                    cfg._check_number(v, m, key)          # the defaults lie inside


@pytest.mark.parametrize("path", ["configs/" + n for n in sorted(os.listdir(os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "configs")))
    if n.endswith(".yaml")] + ["tests/data/tiny_base.yaml"])
def test_every_shipped_run_config_loads(path):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    cfg.load_run_config(os.path.join(root, path))


@pytest.mark.parametrize("name", sorted(n for n in os.listdir(os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "bench")) if n.endswith(".yaml")))
def test_every_bench_sweep_builds_every_case(name):
    from taichi_crusher import sweep
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    assert sweep.Sweep(os.path.join(root, "bench", name)).cases


@pytest.mark.parametrize("name", ["css", "speed", "split", "sigma0", "b", "m"])
def test_each_finding_is_a_shipped_sweep_over_its_key_with_both_extremes(name):
    """taichi_crusher/findings.py lists the paper's findings once: each names the key its
    sweep varies and the two settings compared; the shipped sweep must vary that key over
    both settings (bench/fidelity.py runs them at the paper's fidelity, results/compare.py
    judges the sweep), and every statement the sweep is judged on names settings it runs."""
    from taichi_crusher import findings, sweep
    f = findings.FINDINGS[name]
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    s = sweep.Sweep(os.path.join(root, "configs", "sweeps", f"{f.sweep}.yaml"))
    values = {c["values"][f.key] for c in s.cases}
    assert {f.first, f.second} <= values
    stats = {"P50_mm", "P80_mm", "events", "passing_8mm", "passing_finest"}
    assert {stat for stat, _ in f.signs} <= stats and {sign for _, sign in f.signs} <= {-1, 0, 1}
    for text, stat, a, b, sign in f.checks:
        assert {a, b} <= values, text
