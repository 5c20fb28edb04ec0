"""ParaView snapshots: written with meshio, read back with meshio, checked against the engine."""
import math
import os
import shutil
import subprocess

import meshio
import numpy as np
import pandas as pd
import pytest

from taichi_crusher import config as cfg
from taichi_crusher import crusher, geometry, scene, snapshot
from taichi_crusher.units import RPM


def small_config(**sections):
    """Three (or n) small soft balls with breakage on: one compiled scene shape for all."""
    base = {"scene": "crusher", "material": {"youngs_modulus_gpa": 0.1},
            "feed": {"n": 3, "d_min_mm": 6, "d_max_mm": 8},
            "settle": {"max_time_s": 0.05}, "stop": {"time_s": 0.1},
            "output": {"every_s": 0.05}}
    for key, value in sections.items():
        base[key] = {**base.get(key, {}), **value}
    return cfg.build(cfg.CrusherConfig, base)


def test_snapshot_fields_and_mantle_pose_are_the_engines(tmp_path):
    """One ball pressed onto wall 2 by a known overlap: the balls file holds its
    position, velocity, spin, id, generation, diameter, strength and q with
    q = sqrt(2)/3 |arm| F / V for a single contact force F = K overlap; after the
    mantle has gyrated for a while the mantle surface lies on its profile in the
    engine's frame at that time, whose axis and origin are geometry.mantle_pose."""
    conf = small_config(feed={"n": 1})
    sim, geo, _, _ = scene.build(conf)
    data = sim.engine.state.p.to_numpy(sim.n)
    r = float(data["radius"][0])
    overlap = 1e-5
    data["x"][0] = (0.05, 0.0, geo.z_top + r - overlap)
    sim.engine.state.p.from_numpy(data)
    k = sim.wall_index("mantle")
    sim.engine.walls.set_gyration(k, t_start=0.0)
    sim.prime()
    snaps = snapshot.Snapshots(tmp_path, 0.05)
    assert snaps.take(sim)

    balls = meshio.read(tmp_path / "snapshots" / "balls_0000.vtu")
    b = sim.balls()
    np.testing.assert_allclose(balls.points, b["x"], rtol=0, atol=0)
    pd_ = balls.point_data
    assert sorted(pd_) == ["diameter_m", "generation", "id", "q_over_strength", "q_pa",
                           "spin_rad_s", "strength_pa", "velocity_m_s"]
    assert balls.cells_dict["vertex"].shape == (1, 1)
    assert pd_["diameter_m"][0] == 2 * r and pd_["id"][0] == 0 and pd_["generation"][0] == 0
    assert pd_["strength_pa"][0] == b["strength"][0] > 0
    K = 1.0 / (1.0 / (4 * r * 0.1e9) + 1.0 / conf.contact.wall_stiffness)
    arm = r - overlap / 2                      # the contact point is mid-overlap
    q = math.sqrt(2) / 3 * arm * K * overlap / (4 / 3 * math.pi * r ** 3)
    assert pd_["q_pa"][0] == pytest.approx(q, rel=1e-9)
    assert pd_["q_over_strength"][0] == pytest.approx(q / b["strength"][0], rel=1e-9)

    sim.run(duration=0.03)
    t = sim.time
    assert snaps.take(sim, force=True)
    b = sim.balls()
    balls = meshio.read(tmp_path / "snapshots" / "balls_0001.vtu")
    np.testing.assert_allclose(balls.point_data["velocity_m_s"], b["v"], rtol=0, atol=0)
    np.testing.assert_allclose(balls.point_data["spin_rad_s"], b["w"], rtol=0, atol=0)
    assert np.linalg.norm(b["v"]) > 0

    w_spin = float(sim.engine.walls.gyration[k].w_spin)
    poses = []
    for frame_no, time in ((0, 0.0), (1, t)):
        mesh = meshio.read(tmp_path / "snapshots" / f"mantle_{frame_no:04d}.vtu")
        origin, frame, _ = sim.wall_pose("mantle", time)
        np.testing.assert_allclose(frame, geo.mantle_frame(time, 300 * RPM, w_spin),
                                   atol=1e-12)
        c, a = geo.mantle_pose(time, 300 * RPM)
        np.testing.assert_allclose(origin, c, atol=1e-12)
        np.testing.assert_allclose(frame[:, 2], a, atol=1e-12)
        local = (mesh.points - origin) @ frame
        dist = geometry._polyline_distance(np.hypot(local[:, 0], local[:, 1]), local[:, 2],
                                           geo.mantle_profile)
        assert dist.max() < 1e-12
        assert len(mesh.points) == len(geo.mantle_profile) * snapshot.AROUND
        assert len(mesh.cells_dict["triangle"]) > 0
        poses.append(mesh.points)
    assert np.abs(poses[1] - poses[0]).max() > 1e-3       # the mantle moved (and spun)
    balls_series = snapshot.read_pvd(tmp_path / "balls.pvd")
    assert [(n, os.path.basename(p)) for _, n, p in balls_series] == [
        ("balls", "balls_0000.vtu"), ("balls", "balls_0001.vtu")]
    names = {name for _, name, _ in snapshot.read_pvd(tmp_path / "walls.pvd")}
    assert names == {"mantle", "concave", "housing", "wall2"}


def test_a_run_writes_a_time_series_that_opens_frame_by_frame(tmp_path):
    """output.snapshot_every_s: balls.pvd and walls.pvd list a frame per interval
    in time order; every file reads back; balls.pvd holds the balls files only,
    each with diameter_m (the README's Glyph recipe), walls.pvd the surfaces
    only; wall 2 is there until the feed has settled and gone after; the last
    frame's balls are the retained table's."""
    conf = small_config(output={"snapshot_every_s": 0.05})
    s = crusher.run(conf, tmp_path, progress=lambda m: None)
    assert not (tmp_path / "snapshots.pvd").exists()
    ball_entries = snapshot.read_pvd(tmp_path / "balls.pvd")
    wall_entries = snapshot.read_pvd(tmp_path / "walls.pvd")
    assert {n for _, n, _ in ball_entries} == {"balls"}
    assert "balls" not in {n for _, n, _ in wall_entries}
    for _, _, path in ball_entries:
        mesh = meshio.read(path)
        assert list(mesh.cells_dict) == ["vertex"] and "diameter_m" in mesh.point_data
    for _, _, path in wall_entries:
        mesh = meshio.read(path)
        assert list(mesh.cells_dict) == ["triangle"] and not mesh.point_data
    entries = ball_entries + wall_entries
    times = sorted({t for t, _, _ in entries})
    assert times == pytest.approx([0.0, 0.05, 0.1, 0.15], abs=1e-4)
    for t, name, path in entries:
        mesh = meshio.read(path)
        assert len(mesh.points) > 0
    walls2 = [t for t, name, _ in entries if name == "wall2"]
    assert walls2 and max(walls2) <= s["settled_at_s"] + 1e-12
    assert all(any(n == "mantle" and tt == t for tt, n, _ in entries) for t in times)
    last = [p for t, n, p in entries if n == "balls" and t == max(times)][0]
    balls = meshio.read(last)
    retained = pd.read_csv(tmp_path / "retained.csv").sort_values("id")
    order = np.argsort(balls.point_data["id"])
    np.testing.assert_array_equal(balls.point_data["id"][order], retained["id"])
    np.testing.assert_allclose(balls.points[order], retained[["x_m", "y_m", "z_m"]], rtol=1e-12)
    np.testing.assert_allclose(balls.point_data["diameter_m"][order] * 1e3,
                               retained["diameter_mm"], rtol=1e-12)


def pvbatch_command():
    """pvbatch, under xvfb-run when there is no display; skip when either is missing."""
    if shutil.which("pvbatch") is None:
        pytest.skip("ParaView's pvbatch is not installed (Debian: apt-get install paraview)")
    if os.environ.get("DISPLAY"):
        return ["pvbatch"]
    if shutil.which("xvfb-run") is None:
        pytest.skip("no DISPLAY and xvfb-run is not installed (Debian: apt-get install xvfb)")
    return ["xvfb-run", "-a", "pvbatch"]


@pytest.mark.slow
def test_paraview_renders_the_readmes_recipe(tmp_path):
    """bench/paraview_render.py under pvbatch on a tiny run's balls.pvd and
    walls.pvd (Glyph, Sphere, scale by diameter_m, factor 1; the walls as
    surfaces) at t = 0 (the feed in the bin) writes a PNG that is not blank:
    many colours, a good share of it not the background, the balls there in the
    colour map's blue or red ends (the walls are grey)."""
    import matplotlib.image
    command = pvbatch_command()
    crusher.run(small_config(output={"snapshot_every_s": 0.05}), tmp_path / "run",
                progress=lambda m: None)
    script = os.path.join(os.path.dirname(__file__), "..", "bench", "paraview_render.py")
    png = tmp_path / "frame.png"
    done = subprocess.run(command + [script, str(tmp_path / "run"), str(png), "0"],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    rgb = matplotlib.image.imread(png)[..., :3].reshape(-1, 3)
    assert len(np.unique(rgb, axis=0)) > 20
    assert np.any(rgb != rgb[0], axis=1).mean() > 0.05          # rgb[0]: a corner, background
    assert (np.abs(rgb[:, 0] - rgb[:, 2]) > 0.3).sum() > 20      # the balls


def test_snapshots_are_off_by_default_and_refused_below_the_output_interval(tmp_path):
    assert small_config().output.snapshot_every_s is None
    with pytest.raises(cfg.ConfigError, match=r"output.snapshot_every_s = 0.01 s is out of "
                                              r"range: allowed \[every_s = 0.05, inf\) s"):
        small_config(output={"snapshot_every_s": 0.01})
