"""Checkpoints and restarts (checkpoint.py, docs/checkpoint.md): a run stopped after a
checkpoint and resumed from it ends with tables byte-identical to one run straight
through (serial mode), for the batch crusher, the choke-fed crusher and the settling
box; a checkpoint of another package or configuration is refused naming what differs;
a truncated one is skipped for the one before it."""
import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
import yaml

from taichi_crusher import checkpoint, config as cfg, crusher, settle

#: summary.csv columns that measure the machine, not the run
CLOCKS = ("wall_time_s", "cpu_time_s", "freeze_wall_share", "particle_steps_per_s")


class Stop(Exception):
    """Stands in for a kill right after a checkpoint was written."""


BATCH = {"scene": "crusher", "feed": {"n": 30, "d_min_mm": 12, "d_max_mm": 24, "seed": 3},
         "material": {"youngs_modulus_gpa": 1.0}, "breakage": {"sigma0_ref_mpa": 2.0},
         "numerics": {"kernel_mode": "serial", "dt_safety": 0.5},
         "settle": {"max_time_s": 0.2}, "stop": {"time_s": 0.3, "stall_s": 1.0},
         "output": {"every_s": 0.02, "checkpoint_every_s": 0.1, "checkpoint_every_wall_s": None}}
CHOKE = {"scene": "crusher", "geometry": {"css_mm": 30}, "motion": {"speed_rpm": 600},
         "feed": {"mode": "choke", "choke_level_mm": 30, "d_min_mm": 20, "d_max_mm": 28},
         "material": {"youngs_modulus_gpa": 1.0}, "breakage": {"sigma0_ref_mpa": 2.0},
         "numerics": {"dt_safety": 0.5, "kernel_mode": "serial"},
         "stop": {"time_s": 0.3, "stall_s": 1.0},
         "steady": {"min_batches": 3, "window_gyrations": 3},
         "output": {"checkpoint_every_s": 0.1, "checkpoint_every_wall_s": None}}
SETTLE = {"scene": "settle", "box_mm": [60, 60, 120],
          "feed": {"n": 40, "d_min_mm": 8, "d_max_mm": 12, "seed": 2},
          "material": {"youngs_modulus_gpa": 0.05}, "numerics": {"kernel_mode": "serial"},
          "stop": {"time_s": 0.1, "kinetic_ratio": 1e-9},
          "output": {"every_s": 0.01, "checkpoint_every_s": 0.03,
                     "checkpoint_every_wall_s": None}}


def with_(data, **sections):
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    for key, value in sections.items():
        out[key] = {**out.get(key, {}), **value}
    return out


def build(data):
    return cfg.build(cfg.SettleConfig if data["scene"] == "settle" else cfg.CrusherConfig, data)


def scene(data):
    return settle if data["scene"] == "settle" else crusher


def tables(folder):
    """{file: bytes} of a run's CSV tables, summary.csv without the clock columns."""
    out = {}
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if name == "summary.csv":
            s = pd.read_csv(path)
            out[name] = s.drop(columns=[c for c in CLOCKS if c in s]).to_csv(index=False)
        elif name.endswith(".csv"):
            with open(path, "rb") as fh:
                out[name] = fh.read()
    return out


def run_straight(data, folder):
    scene(data).run(build(data), str(folder), progress=lambda m: None)
    return tables(folder)


def run_stopped(data, folder, after, monkeypatch):
    """Run until the ``after``-th checkpoint is written, then stop as a kill would."""
    write = checkpoint.Checkpointer.write

    def write_then_stop(self, sim, host):
        path = write(self, sim, host)
        if self.written == after:
            raise Stop(path)
        return path
    monkeypatch.setattr(checkpoint.Checkpointer, "write", write_then_stop)
    with pytest.raises(Stop):
        scene(data).run(build(data), str(folder), progress=lambda m: None)
    monkeypatch.setattr(checkpoint.Checkpointer, "write", write)


@pytest.mark.parametrize("data,after", [
    (BATCH, 1), (BATCH, 3),
    pytest.param(CHOKE, 2, marks=pytest.mark.slow),   # 56 s and 32 s of the default run's
    pytest.param(SETTLE, 2, marks=pytest.mark.slow)],  # 610: in the slow set (issue 35)
    ids=["batch-settling", "batch-crushing", "choke", "settle"])
def test_a_stopped_run_resumed_gives_the_tables_of_one_run_straight_through(
        tmp_path, monkeypatch, data, after):
    straight = run_straight(data, tmp_path / "a")
    assert not os.path.exists(tmp_path / "a" / checkpoint.FOLDER)   # gone when it ends
    run_stopped(data, tmp_path / "b", after, monkeypatch)
    listed = checkpoint.listed(tmp_path / "b")
    assert len(listed) == min(after, checkpoint.KEEP)
    if data is BATCH:             # stopped while settling on wall 2, and while crushing
        phase = checkpoint.open_checkpoint(listed[-1]).host["phase"]
        assert phase == ("settling" if after == 1 else "crushing")
    messages = []
    scene(data).run(build(data), str(tmp_path / "b"), progress=messages.append, resume=True)
    assert any(m.startswith("resumed from") for m in messages)
    assert tables(tmp_path / "b") == straight
    assert "timeseries.csv" in straight


def test_the_batch_case_breaks_balls_in_both_phases(tmp_path):
    """The batch case above exercises the breakage state (events, strengths drawn for
    fragments) before and after its checkpoints."""
    run_straight(BATCH, tmp_path)
    ev = pd.read_csv(tmp_path / "events.csv")
    s = pd.read_csv(tmp_path / "summary.csv").iloc[0]
    assert len(ev) > 3 and (ev["time_s"] > s["settled_at_s"]).any()


def test_a_checkpoint_of_another_config_or_package_is_refused_naming_what_differs(
        tmp_path, monkeypatch):
    run_stopped(BATCH, tmp_path, 1, monkeypatch)
    other = with_(BATCH, stop={"time_s": 0.4}, feed={"seed": 4})
    with pytest.raises(checkpoint.CheckpointError, match=r"feed\.seed: 3 in the checkpoint, 4 "
                                                         r"now.*stop\.time_s: 0\.3"):
        crusher.run(build(other), str(tmp_path), progress=lambda m: None, resume=True)
    monkeypatch.setattr(checkpoint, "source_hash", lambda: "0123456789abcdef")
    with pytest.raises(checkpoint.CheckpointError, match="source 0123456789abcdef"):
        crusher.run(build(BATCH), str(tmp_path), progress=lambda m: None, resume=True)
    monkeypatch.undo()
    with pytest.raises(checkpoint.CheckpointError, match="no checkpoint to resume from"):
        crusher.run(build(BATCH), str(tmp_path / "empty"), progress=lambda m: None, resume=True)
    # the checkpoint interval may change between the stop and the resume
    free = with_(BATCH, output={"checkpoint_every_s": 0.05})
    checkpoint.latest(str(tmp_path), cfg.to_dict(build(free)), "crusher")


def test_a_truncated_checkpoint_is_skipped_for_the_one_before(tmp_path, monkeypatch):
    straight = run_straight(BATCH, tmp_path / "a")
    run_stopped(BATCH, tmp_path / "b", 3, monkeypatch)
    old, new = checkpoint.listed(tmp_path / "b")
    with open(new, "r+b") as fh:
        fh.truncate(os.path.getsize(new) // 2)
    with pytest.raises(checkpoint.CheckpointError, match="unreadable"):
        checkpoint.open_checkpoint(new)
    warnings = []
    ck = checkpoint.latest(str(tmp_path / "b"), cfg.to_dict(build(BATCH)), "crusher",
                           warn=warnings.append)
    assert ck.path == old and "unreadable" in warnings[0]
    crusher.run(build(BATCH), str(tmp_path / "b"), progress=lambda m: None, resume=True)
    assert tables(tmp_path / "b") == straight


def test_a_checkpoint_opens_from_python(tmp_path, monkeypatch):
    run_stopped(BATCH, tmp_path, 2, monkeypatch)
    ck = checkpoint.open_checkpoint(checkpoint.listed(tmp_path)[-1])
    assert ck.meta["format"] == checkpoint.FORMAT and ck.meta["scene"] == "crusher"
    assert ck.meta["config"]["feed"]["seed"] == 3
    assert ck.host["phase"] in ("settling", "crushing")
    n = ck.host["sim"]["store_n"]
    assert ck.fields["p.x"].shape[1] == 3 and n <= len(ck.fields["p.x"])
    assert ck.fields["state.time"] == pytest.approx(ck.meta["time_s"], abs=0)
    assert "walls.gyration.w_ecc" in ck.fields


def test_a_sweep_resumes_an_unfinished_case_from_its_checkpoint(tmp_path, monkeypatch):
    from taichi_crusher import sweep
    base = tmp_path / "base.yaml"
    base.write_text(yaml.safe_dump(BATCH))
    path = tmp_path / "sw.yaml"
    path.write_text(yaml.safe_dump({"base": "base.yaml", "axes": {"geometry.css_mm": [15]}}))
    sw = sweep.Sweep(str(path))
    straight = run_straight(sw.cases[0]["data"], tmp_path / "a")
    case = tmp_path / "out" / "cases" / "case_000"
    write = checkpoint.Checkpointer.write

    def write_then_stop(self, sim, host):
        p = write(self, sim, host)
        if self.written == 2:
            raise KeyboardInterrupt        # what a stop does to a sweep in this process
        return p
    monkeypatch.setattr(checkpoint.Checkpointer, "write", write_then_stop)
    with pytest.raises(KeyboardInterrupt):
        sweep.run(sw, str(tmp_path / "out"), progress=False)
    monkeypatch.undo()
    assert len(checkpoint.listed(case)) == 2
    resumed = []
    monkeypatch.setattr(checkpoint, "restore",
                        lambda sim, ck, f=checkpoint.restore: resumed.append(ck.path) or f(sim, ck))
    sweep.run(sw, str(tmp_path / "out"), resume=True, progress=False)
    assert len(resumed) == 1
    assert tables(case) == straight


# ---------------------------------------------------------------- killed processes
def cli_run(config, out, resume=False):
    cmd = [sys.executable, "-m", "taichi_crusher.cli", "run", str(config), "--quiet"]
    cmd += ["--resume", str(out)] if resume else ["--out", str(out)]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
@pytest.mark.parametrize("data", [BATCH, CHOKE, SETTLE], ids=["batch", "choke", "settle"])
def test_a_run_killed_at_a_random_moment_and_resumed_is_byte_identical(tmp_path, data):
    """taichi-crusher run in a subprocess, SIGKILLed at a random moment after its first
    checkpoint, then ``run --resume``: the tables are those of one run straight through."""
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(data))
    started = time.time()
    straight = cli_run(config, tmp_path / "a")
    assert straight.wait() == 0, straight.stderr.read()
    whole = time.time() - started
    started = time.time()
    proc = cli_run(config, tmp_path / "b")
    while not checkpoint.listed(tmp_path / "b"):
        assert proc.poll() is None, "the run ended before its first checkpoint"
        time.sleep(0.02)
    # a moment in what is left of the run (its start-up measured by the straight run)
    time.sleep(random.Random().uniform(0.0, 0.8 * max(whole - (time.time() - started), 0.1)))
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    if checkpoint.listed(tmp_path / "b"):
        resumed = cli_run(config, tmp_path / "b", resume=True)
        assert resumed.wait() == 0, resumed.stderr.read()
    # else the kill came after the run had written its tables and deleted its checkpoints
    assert tables(tmp_path / "b") == tables(tmp_path / "a")


def test_cli_resume_refusals_exit_2_and_write_nothing(tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text(yaml.safe_dump(SETTLE))
    (tmp_path / "empty").mkdir()
    p = subprocess.run([sys.executable, "-m", "taichi_crusher.cli", "run", str(config),
                        "--resume", str(tmp_path / "empty")], capture_output=True, text=True)
    assert p.returncode == 2 and "no checkpoint to resume from" in p.stderr
    assert os.listdir(tmp_path / "empty") == []
    p = subprocess.run([sys.executable, "-m", "taichi_crusher.cli", "run", str(config),
                        "--resume", str(tmp_path / "empty"), "--out", str(tmp_path / "x")],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "names another" in p.stderr
