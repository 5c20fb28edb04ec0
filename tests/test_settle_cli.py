"""The main job end to end through the CLI on a tiny case."""
import pandas as pd
import yaml

from taichi_crusher import cli


def test_settle_run_writes_tables(tmp_path):
    """A few balls fall into a box: files exist, columns are there, mass is the feed's."""
    conf = {"scene": "settle", "box_mm": [80, 80, 120], "feed": {"n": 12, "seed": 3},
            "stop": {"time_s": 0.03}, "output": {"every_s": 0.01},
            "material": {"youngs_modulus_gpa": 0.5}}
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(conf))
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    ts = pd.read_csv(out / "timeseries.csv")
    assert {"time_s", "kinetic_j", "floor_load_n", "weight_n", "contacts"} <= set(ts.columns)
    assert ts["time_s"].iloc[-1] >= 0.03 - 1e-9
    balls = pd.read_csv(out / "balls.csv")
    assert len(balls) == 12
    assert (balls["diameter_m"].between(0.014, 0.028)).all()
    resolved = yaml.safe_load((out / "config_resolved.yaml").read_text())
    assert resolved["feed"]["n"] == 12


def test_geometry_command(capsys):
    """`taichi-crusher geometry` prints Table 2 and the measured CSS; bad input -> exit 2."""
    assert cli.main(["geometry", "--css", "18", "--bite-angle", "22"]) == 0
    out = capsys.readouterr().out
    assert "CSS measured           18.000" in out and "OSS measured" in out
    assert cli.main(["geometry", "--css", "60"]) == 2
    assert "geometry.css_mm = 60.0 mm is out of range" in capsys.readouterr().err
