"""The config loader refuses bad input with a message naming the key, before any work."""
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
    ({"box_mm": [100, 100]}, "box_mm needs three edge lengths"),
    ({"box_mm": [20, 100, 100]}, "must exceed feed.d_max_mm"),
    ({"stop": {"time_s": float("inf")}}, "stop.time_s = inf must be finite"),
    ({"stop": 3}, "stop: expected a mapping"),
    ({"scene": "crusherx"}, "scene = 'crusherx'"),
]


@pytest.mark.parametrize("data, message", BAD)
def test_bad_config_names_the_key(tmp_path, data, message, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(cfg.ConfigError) as err:
        cfg.load_run_config(path)
    assert message in str(err.value)
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(cfg.ConfigError, match="config file not found"):
        cfg.load_run_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("feed: [1, 2\n")
    with pytest.raises(cfg.ConfigError, match="not valid YAML"):
        cfg.load_run_config(bad)


def test_defaults_round_trip(tmp_path):
    conf = cfg.load_run_config(_write(tmp_path, {"feed": {"n": 10}}))
    assert conf.feed.n == 10 and conf.material.youngs_modulus_gpa == 70.0
    again = cfg.build(cfg.SettleConfig, cfg.to_dict(conf))
    assert again == conf


def _write(tmp_path, data):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    return path
