"""Sweeps end to end: tables and columns, determinism, kill + resume, bad inputs, Dask."""
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from taichi_crusher import cli, sweep
from taichi_crusher.scene import EVENT_COLUMNS

DATA = os.path.join(os.path.dirname(__file__), "data")
SWEEP = os.path.join(DATA, "tiny_sweep.yaml")
SUMMARY_COLUMNS = ["case", "geometry.css_mm", "seed", "stop_reason", "feed_mass_kg",
                   "product_mass_kg", "retained_mass_kg", "mass_balance_error", "breakage_events",
                   "final_balls", "P10_mm", "P50_mm", "P80_mm", "reduction_ratio",
                   "throughput_t_h", "mantle_power_w", "simulated_time_s", "steps", "dt_s",
                   "freeze_cycles", "wall_time_s", "cpu_time_s"]
CASE_FILES = ["product.csv", "psd.csv", "events.csv", "timeseries.csv", "retained.csv",
              "summary.csv", "config_resolved.yaml"]


def tables(folder):
    """The sweep's tables, wall-clock columns dropped (they differ run to run)."""
    out = {name: pd.read_csv(os.path.join(folder, name))
           for name in ("summary.csv", "psd.csv", "psd_wide.csv", "events.csv")}
    out["summary.csv"] = out["summary.csv"].drop(columns=["wall_time_s", "cpu_time_s"])
    return out


def assert_same_tables(a, b):
    ta, tb = tables(a), tables(b)
    for name in ta:
        pd.testing.assert_frame_equal(ta[name], tb[name], check_exact=True, obj=name)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("sweep") / "ref")
    assert cli.main(["sweep", SWEEP, "--out", out, "--quiet"]) == 0
    return out


def test_sweep_writes_every_table_with_the_documented_columns(reference):
    summary = pd.read_csv(os.path.join(reference, "summary.csv"))
    assert list(summary["case"]) == ["case_000", "case_001"]
    assert list(summary["geometry.css_mm"]) == [14, 16]
    for col in SUMMARY_COLUMNS:
        assert col in summary.columns, col
    assert (summary["mass_balance_error"].abs() <= 1e-12).all()
    assert (summary["breakage_events"] > 0).all()
    psd = pd.read_csv(os.path.join(reference, "psd.csv"))
    assert list(psd.columns) == ["case", "sieve_mm", "product_passing_pct", "feed_passing_pct"]
    wide = pd.read_csv(os.path.join(reference, "psd_wide.csv"))
    assert list(wide.columns) == ["sieve_mm", "feed", "case_000", "case_001"]
    assert len(wide) == len(psd) / 2
    events = pd.read_csv(os.path.join(reference, "events.csv"))
    assert list(events.columns) == ["case"] + EVENT_COLUMNS
    assert len(events) == summary["breakage_events"].sum()
    for case in summary["case"]:
        for name in CASE_FILES:
            assert os.path.exists(os.path.join(reference, "cases", case, name)), (case, name)
    # every case can be rerun from its resolved config: the seed is in it
    conf = open(os.path.join(reference, "cases", "case_001", "config_resolved.yaml")).read()
    assert "seed: 3" in conf and "css_mm: 16" in conf
    from taichi_crusher import plot
    paths = plot.plot_sweep(reference)
    assert [os.path.basename(p) for p in paths] == ["psd.png", "p50_p80.png", "timeseries.png"]
    assert all(os.path.getsize(p) > 1000 for p in paths)
    # the time-series figure: a line per case in each panel, the case's own table
    fig = plot.timeseries_figure(reference, summary, ["geometry.css_mm"])
    mass, balls, power = fig.axes
    for k, case in enumerate(summary["case"]):
        ts = pd.read_csv(os.path.join(reference, "cases", case, "timeseries.csv"))
        t = ts["time_s"] - summary["settled_at_s"].iloc[k]
        for ax, col, scale in ((mass, "mass_exited_kg", 1), (balls, "balls_in_chamber", 1),
                               (power, "mantle_power_w", 1e-3)):
            line = ax.get_lines()[k]
            assert list(line.get_xdata()) == list(t)
            # (the first power row is NaN: a mean over an interval, none before it)
            np.testing.assert_allclose(line.get_ydata(), ts[col] * scale, rtol=1e-12)


def test_same_seeds_give_identical_tables(reference, tmp_path):
    out = str(tmp_path / "again")
    assert cli.main(["sweep", SWEEP, "--out", out, "--quiet"]) == 0
    assert_same_tables(reference, out)


def test_a_run_writes_its_summary_last(tmp_path, monkeypatch):
    """summary.csv marks a case finished (sweep.is_done), so scene.finish writes it after
    every other file: a kill between two writes must not leave a 'finished' case whose
    events.csv or config_resolved.yaml is missing (the resume would then fail to collect)."""
    from taichi_crusher import config as cfg, io, scene
    written = []
    for name in ("write_csv", "write_yaml"):
        real = getattr(io, name)
        monkeypatch.setattr(io, name, lambda obj, path, _real=real, **kw:
                            (written.append(os.path.basename(path)), _real(obj, path, **kw)))
    conf = cfg.build(cfg.CrusherConfig, {})
    tables = {"product": pd.DataFrame({"id": [1]}), "psd": pd.DataFrame({"size_mm": [1.0]})}
    scene.finish(conf, str(tmp_path), tables, {"stop_reason": "time limit"}, None, None)
    assert written[-1] == "summary.csv"
    assert sorted(written) == sorted(["product.csv", "psd.csv", "events.csv",
                                      "config_resolved.yaml", "summary.csv"])


@pytest.mark.slow
def test_killed_sweep_resumes_to_the_same_tables(reference, tmp_path):
    """Kill the sweep process (SIGKILL) once its first case is finished, resume."""
    out = str(tmp_path / "killed")
    proc = subprocess.Popen([sys.executable, "-m", "taichi_crusher.cli", "sweep", SWEEP,
                             "--out", out, "--quiet"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    first = os.path.join(out, "cases", "case_000", "summary.csv")
    deadline = time.time() + 300
    while not os.path.exists(first) and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert os.path.exists(first)
    assert not os.path.exists(os.path.join(out, "summary.csv"))
    # without --resume the folder is refused and left as it is
    assert cli.main(["sweep", SWEEP, "--out", out, "--quiet"]) == 2
    assert not os.path.exists(os.path.join(out, "summary.csv"))
    before = os.path.getmtime(first)
    assert cli.main(["sweep", SWEEP, "--out", out, "--quiet", "--resume"]) == 0
    assert os.path.getmtime(first) == before            # the finished case was kept
    assert_same_tables(reference, out)


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_tables(reference, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    out = str(tmp_path / "dask")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        assert cli.main(["sweep", SWEEP, "--out", out, "--quiet",
                         "--scheduler", cluster.scheduler_address]) == 0
    assert_same_tables(reference, out)


BASE = "tiny_base.yaml"
BAD_SWEEPS = [
    ("unknown sweep key", {"base": BASE, "axis": {}}, "axis: unknown sweep key"),
    ("no base", {"axes": {"geometry.css_mm": [12]}}, "base: the base run config"),
    ("missing base file", {"base": "nope.yaml", "axes": {"geometry.css_mm": [12]}},
     "no such file"),
    ("empty sweep", {"base": BASE}, "empty sweep"),
    ("empty axis", {"base": BASE, "axes": {"geometry.css_mm": []}}, "non-empty list"),
    ("axis not a list", {"base": BASE, "axes": {"geometry.css_mm": 12}}, "non-empty list"),
    ("bad mode", {"base": BASE, "mode": "grid", "axes": {"geometry.css_mm": [12]}},
     "allowed product, zip"),
    ("zip lengths", {"base": BASE, "mode": "zip",
                     "axes": {"geometry.css_mm": [12, 14], "motion.speed_rpm": [300]}},
     "equal length"),
    ("unknown config key", {"base": BASE, "axes": {"geometry.css": [12]}},
     "geometry.css: unknown key"),
    ("unknown section", {"base": BASE, "axes": {"geomtry.css_mm": [12]}},
     "geomtry: unknown key"),
    ("css negative", {"base": BASE, "axes": {"geometry.css_mm": [-3]}}, "geometry.css_mm = -3"),
    ("css zero", {"base": BASE, "axes": {"geometry.css_mm": [0]}}, "geometry.css_mm = 0"),
    ("css >= F", {"base": BASE, "axes": {"geometry.css_mm": [60]}}, "feed_opening_mm = 55"),
    ("negative speed", {"base": BASE, "axes": {"motion.speed_rpm": [-300]}},
     "motion.speed_rpm = -300"),
    ("bite angle 0", {"base": BASE, "axes": {"geometry.bite_angle_deg": [0]}},
     "bite_angle_deg = 0"),
    ("bite angle 90", {"base": BASE, "axes": {"geometry.bite_angle_deg": [90]}},
     "bite_angle_deg = 90"),
    ("wrong type", {"base": BASE, "axes": {"geometry.css_mm": ["wide"]}}, "expected a number"),
    ("bad choice", {"base": BASE, "axes": {"breakage.split": ["quad"]}}, "breakage.split"),
    ("bad seeds", {"base": BASE, "seeds": [1, -2]}, "seeds"),
    ("seeds not ints", {"base": BASE, "seeds": ["a"]}, "seeds"),
    ("set unknown key", {"base": BASE, "set": {"stop.time": 1}, "seeds": [1]},
     "stop.time: unknown key"),
    ("dotted into a value", {"base": BASE, "axes": {"feed.n.x": [1]}}, "feed.n.x"),
    ("second case bad", {"base": BASE, "axes": {"geometry.css_mm": [12, 99]}}, "case 1"),
    ("d_max below d_min", {"base": BASE, "axes": {"feed.d_max_mm": [2]}}, "d_max_mm"),
]


@pytest.mark.parametrize("label, spec, message", BAD_SWEEPS, ids=[b[0] for b in BAD_SWEEPS])
def test_bad_sweeps_fail_before_any_work_and_write_nothing(label, spec, message, tmp_path,
                                                           capsys):
    import yaml
    path = tmp_path / "sweep.yaml"
    shutil.copy(os.path.join(DATA, BASE), tmp_path / BASE)
    path.write_text(yaml.safe_dump(spec))
    out = tmp_path / "out"
    assert cli.main(["sweep", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert not out.exists()


def test_missing_sweep_file_and_bad_jobs(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["sweep", str(tmp_path / "none.yaml"), "--out", str(out)]) == 2
    assert "not found" in capsys.readouterr().err
    assert cli.main(["sweep", SWEEP, "--out", str(out), "--jobs", "0"]) == 2
    assert "--jobs" in capsys.readouterr().err
    assert not out.exists()


def test_plot_of_a_folder_that_is_not_a_sweep(tmp_path, capsys):
    assert cli.main(["plot", str(tmp_path)]) == 2
    assert "summary.csv" in capsys.readouterr().err


def test_sweep_cases_are_the_product_or_zip_of_the_axes(tmp_path):
    import yaml
    shutil.copy(os.path.join(DATA, BASE), tmp_path / BASE)
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"base": BASE, "seeds": [1, 2], "axes": {
        "geometry.css_mm": [12, 15], "motion.speed_rpm": [250, 350]}}))
    s = sweep.Sweep(str(path))
    assert len(s.cases) == 8
    assert s.cases[3]["values"] == {"geometry.css_mm": 12, "motion.speed_rpm": 350}
    assert s.cases[3]["seed"] == 2 and s.cases[3]["data"]["breakage"]["seed"] == 2
    path.write_text(yaml.safe_dump({"base": BASE, "mode": "zip", "axes": {
        "geometry.css_mm": [12, 15], "motion.speed_rpm": [250, 350]}}))
    s = sweep.Sweep(str(path))
    assert [c["values"]["motion.speed_rpm"] for c in s.cases] == [250, 350]


def test_local_jobs_share_the_cores():
    """Cases run side by side get cores // jobs threads each, unless they set threads:
    more spinning workers than cores would stall the threaded kernel's barriers."""
    data = {"feed": {"n": 10}, "numerics": {"dt_safety": 0.5}}
    shared = sweep.share_cores(data, jobs=2)
    assert shared["numerics"] == {"dt_safety": 0.5, "threads": max(1, (os.cpu_count() or 1) // 2)}
    assert data["numerics"] == {"dt_safety": 0.5}          # the case's own mapping is untouched
    assert sweep.share_cores({}, jobs=10**6)["numerics"]["threads"] == 1
    own = {"numerics": {"threads": 3}}
    assert sweep.share_cores(own, jobs=2) is own
