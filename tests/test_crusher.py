"""The cone crusher scene: mantle kinematics, a ball on the cone, flow-through, choke."""
import math
import os

import numpy as np
import pandas as pd
import pytest

from taichi_crusher import config as cfg
from taichi_crusher import crusher, geometry, scene, walls
from taichi_crusher.simulation import Contact, Material, Simulation
from taichi_crusher.units import RPM


def crusher_config(**sections):
    base = {"scene": "crusher", "material": {"youngs_modulus_gpa": 0.1},
            "breakage": {"enabled": False},
            "settle": {"max_time_s": 0.25}, "output": {"every_s": 0.05}}
    for key, value in sections.items():
        base[key] = {**base.get(key, {}), **value}
    return cfg.build(cfg.CrusherConfig, base)


@pytest.mark.parametrize("spin", ["paper", "none", "given"])
def test_mantle_surface_velocity_is_the_derivative_of_its_motion(spin):
    """v(x) = (w_ecc e_z + w_spin a) x (x - P) equals the central difference of a
    material point x(t) = C(t) + Q(t) b, within 1e-6 relative; and the in-kernel
    pose equals geometry.mantle_frame (the pose the CSS measurement uses)."""
    conf = crusher_config(motion={"spin": spin, "spin_rpm": 40.0, "speed_rpm": 300.0},
                          feed={"n": 3, "d_min_mm": 6, "d_max_mm": 8})
    sim, geo, _, _ = scene.build(conf)
    k = sim.wall_index("mantle")
    sim.engine.walls.set_gyration(k, t_start=0.0)
    w_ecc = 300 * RPM
    w_spin = float(sim.engine.walls.gyration[k].w_spin)
    body = np.array([0.12, 0.05, 0.04])

    def point(t):
        origin, frame, _ = sim.wall_pose("mantle", t)
        return origin + frame @ body, frame

    for t in (0.0123, 0.05, 0.1777):
        h = 1e-6
        x, frame = point(t)
        np.testing.assert_allclose(frame, geo.mantle_frame(t, w_ecc, w_spin), atol=1e-12)
        v = sim.wall_pose("mantle", t, x)[2]
        fd = (point(t + h)[0] - point(t - h)[0]) / (2 * h)
        assert np.linalg.norm(v - fd) <= 1e-6 * np.linalg.norm(fd)
        np.testing.assert_allclose(v, geo.mantle_point_velocity(x, t, w_ecc, w_spin), rtol=1e-9)


def test_cached_mantle_pose_is_the_pose_and_follows_a_speed_change():
    """The force pass caches each gyrating wall's pose at the pass time
    (walls.cache_poses): the pose read at that time equals geometry.mantle_frame,
    and after set_gyration changes the speed the next read at the same time is
    the new motion's pose, not the cached one."""
    conf = crusher_config(feed={"n": 3, "d_min_mm": 6, "d_max_mm": 8})
    sim, geo, _, _ = scene.build(conf)
    k = sim.wall_index("mantle")
    w = sim.engine.walls
    w.set_gyration(k, t_start=0.0)
    w_spin = float(w.gyration[k].w_spin)
    sim.run(steps=500)                       # the last force pass cached the pose at sim.time
    t = sim.time
    assert w.pose_valid[None] == 1 and w.pose_time[None] == t
    frame = sim.wall_pose("mantle", t)[1]
    np.testing.assert_allclose(frame, geo.mantle_frame(t, 300 * RPM, w_spin), atol=1e-12)
    w.set_gyration(k, w_ecc=600 * RPM)
    frame = sim.wall_pose("mantle", t)[1]
    np.testing.assert_allclose(frame, geo.mantle_frame(t, 600 * RPM, w_spin), atol=1e-12)


@pytest.mark.parametrize("mu, rolls", [(0.37, True), (0.0, False)])
def test_ball_on_the_static_mantle_cone(mu, rolls):
    """On the cone (generator at alpha = 45 deg): rolls with a = 5/7 g sin(alpha)
    (tan alpha <= 3.5 mu) or slides with a = g sin(alpha) for mu = 0, within 1 %."""
    geo = geometry.build_geometry(geometry.CrusherParams.from_mm_deg())
    alpha = math.radians(45.0)
    cone = walls.Revolution(name="mantle", profile=[tuple(p) for p in geo.mantle_frustum],
                            friction=mu)
    R_ball = 0.005
    rho0, z0 = geo.mantle_frustum[0]
    s_along = 0.07                                  # metres up the generator from the rim
    surface = np.array([rho0 - s_along * math.cos(alpha), 0.0, z0 + s_along * math.sin(alpha)])
    normal = np.array([math.sin(alpha), 0.0, math.cos(alpha)])
    down = np.array([math.cos(alpha), 0.0, -math.sin(alpha)])
    sim = Simulation(domain=([-0.2, -0.2, -0.05], [0.2, 0.2, 0.2]), walls=[cone],
                     max_radius=R_ball, material=Material(youngs_modulus=70e9),
                     contact=Contact(friction=mu), dt_safety=0.2, kernel_mode="serial")
    m = 2650 * 4 / 3 * math.pi * R_ball ** 3
    overlap = m * 9.81 * math.cos(alpha) / (4 * R_ball * 70e9)
    sim.add_balls([surface + (R_ball - overlap) * normal], R_ball)
    sim.run(duration=0.005)
    ts, ss = [], []
    for _ in range(30):
        sim.run(duration=0.002)
        ts.append(sim.time)
        ss.append(sim.balls()["x"][0] @ down)
    a = 2 * np.polyfit(ts, ss, 2)[0]
    g = 9.81
    expected = 5 / 7 * g * math.sin(alpha) if rolls else g * math.sin(alpha)
    assert a == pytest.approx(expected, rel=1e-2)


def test_flow_through_of_a_feed_finer_than_css(tmp_path):
    """Breakage off, feed 6-10 mm through CSS 15 mm: every ball exits, none is lost,
    the product PSD equals the feed PSD to round-off and the mass balance closes."""
    conf = crusher_config(feed={"n": 60, "d_min_mm": 6, "d_max_mm": 10, "seed": 4},
                          stop={"time_s": 3.0, "stall_s": 0.5})
    s = crusher.run(conf, tmp_path, progress=lambda m: None)
    assert s["stop_reason"] == "all feed exited"
    assert s["product_balls"] == 60 and s["retained_balls"] == 0
    assert abs(s["mass_balance_error"]) <= 1e-12
    psd = pd.read_csv(tmp_path / "psd.csv")
    np.testing.assert_allclose(psd["product_passing_pct"], psd["feed_passing_pct"], rtol=1e-12,
                               atol=1e-12)          # sums in another order: round-off
    product = pd.read_csv(tmp_path / "product.csv")
    assert sorted(product["id"]) == list(range(60))
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    assert ts["mass_exited_kg"].is_monotonic_increasing
    assert ts["mass_exited_kg"].iloc[-1] == pytest.approx(s["feed_mass_kg"], rel=1e-12)
    for name in ("summary.csv", "retained.csv", "config_resolved.yaml"):
        assert (tmp_path / name).exists()


@pytest.mark.slow
def test_paper_feed_without_breakage_chokes(tmp_path):
    """Breakage off, the paper's feed (14-28 mm, coarser than the OSS): the run stops
    as a choked chamber, and product + retained mass equals the feed mass exactly."""
    conf = crusher_config(feed={"n": 120, "seed": 1}, material={"youngs_modulus_gpa": 1.0},
                          stop={"time_s": 4.0, "stall_s": 0.4})
    s = crusher.run(conf, tmp_path, progress=lambda m: None)
    assert s["stop_reason"] == "choked chamber"
    assert s["retained_balls"] > 0
    assert s["product_mass_kg"] + s["retained_mass_kg"] == pytest.approx(s["feed_mass_kg"],
                                                                        rel=1e-13)
    assert abs(s["mass_balance_error"]) <= 1e-12
    # power is measured, not sampled: the interval means times their intervals add
    # up to the mantle's total work, which is the summary's mean power x time
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    spans = np.diff(ts["time_s"].to_numpy())
    work = np.sum(ts["mantle_power_w"].to_numpy()[1:] * spans)
    assert s["mantle_work_j"] > 0
    assert work == pytest.approx(s["mantle_work_j"], rel=1e-9)
    assert s["mantle_power_w"] == pytest.approx(s["mantle_work_j"] / s["mantle_time_s"],
                                                rel=1e-12)


@pytest.mark.slow
def test_unbreakable_balls_larger_than_the_css_pass_safely(tmp_path):
    """The worst case for a rigid mantle: balls below the comminution limit (they
    cannot break) and larger than the CSS (3.5-3.9 mm through 3 mm) at the paper's
    stiffness. Nipped alone or in bridges they are squeezed out of the closing gap;
    the run must neither blow up (speed bound 50 m/s) nor lose a ball."""
    conf = cfg.build(cfg.CrusherConfig, {
        "geometry": {"css_mm": 3}, "feed": {"n": 60, "d_min_mm": 3.5, "d_max_mm": 3.9, "seed": 2},
        "breakage": {"enabled": True}, "numerics": {"dt_safety": 0.5, "kernel_mode": "serial"},
        "settle": {"max_time_s": 0.2}, "stop": {"time_s": 1.5, "stall_s": 0.5},
        "output": {"every_s": 0.05}})
    s = crusher.run(conf, tmp_path, progress=lambda m: None)
    assert s["stop_reason"] == "all feed exited"
    assert s["breakage_events"] == 0 and s["product_balls"] == 60
    assert abs(s["mass_balance_error"]) <= 1e-12


def test_a_ball_that_cannot_break_says_so_when_squeezed_out(tmp_path):
    """Three unbreakable balls stacked between platens that close past them: the
    middle one is squeezed out; the error names the cause."""
    from taichi_crusher.engine import Q_CRITERION
    from taichi_crusher.simulation import SimulationError
    r, v = 0.0019, 0.2
    platens = [walls.Plane(name="bottom", point=(0, 0, -3 * r), normal=(0, 0, 1),
                           velocity=(0, 0, v)),
               walls.Plane(name="top", point=(0, 0, 3 * r), normal=(0, 0, -1),
                           velocity=(0, 0, -v))]
    sim = Simulation(domain=([-0.02] * 3, [0.02] * 3), walls=platens, max_radius=r,
                     gravity=(0, 0, 0), kernel_mode="serial", breakage=Q_CRITERION,
                     material=Material(youngs_modulus=70e9), dt_safety=0.5)
    sim.add_balls([[0, 0, -2 * r], [1e-5, 0, 0], [0, 1e-5, 2 * r]], r, strength=[0, 0, 0])
    with pytest.raises(SimulationError, match="cannot break .* squeezed out"):
        sim.run(duration=0.01)


def test_same_seed_same_product_table(tmp_path):
    conf = crusher_config(feed={"n": 25, "d_min_mm": 6, "d_max_mm": 10, "seed": 9},
                          stop={"time_s": 2.0, "stall_s": 0.5})
    crusher.run(conf, tmp_path / "a", progress=lambda m: None)
    crusher.run(conf, tmp_path / "b", progress=lambda m: None)
    a = (tmp_path / "a" / "product.csv").read_bytes()
    assert a == (tmp_path / "b" / "product.csv").read_bytes()
    assert len(a.splitlines()) == 26


@pytest.mark.parametrize("name", ["mantle", "concave"])
@pytest.mark.parametrize("depth", [-0.5, 0.5])
def test_crusher_walls_push_balls_into_the_chamber(name, depth):
    """The one-sided mantle and concave face the chamber: a ball whose centre lies
    depth x r from the surface mid-way along the lower concave segment / the
    mantle frustum (negative: on the chamber side; positive: pushed through) is
    pushed into the chamber, along the surface normal, with kn (r + depth r)."""
    conf = crusher_config(feed={"n": 3, "d_min_mm": 6, "d_max_mm": 8})
    sim, geo, _, _ = scene.build(conf)
    k = sim.wall_index(name)
    origin, frame, _ = sim.wall_pose(name, 0.0)
    prof = np.array(sim.engine.walls.specs[k].profile)
    seg = 1                      # mantle: the frustum; concave: the lower parallel zone
    a, b = prof[seg], prof[seg + 1]
    t = (b - a) / np.linalg.norm(b - a)
    side = 1 if name == "concave" else -1
    n_in = side * np.array([-t[1], t[0]])                 # (rho, zeta) towards the chamber
    az = 0.7
    er = np.array([math.cos(az), math.sin(az), 0.0])
    mid = 0.5 * (a + b)
    surface = origin + frame @ (mid[0] * er + np.array([0, 0, mid[1]]))
    normal = frame @ (n_in[0] * er + np.array([0, 0, n_in[1]]))
    r = 0.003
    sim.add_balls([surface - depth * r * normal], r)
    sim.prime()
    force, _, _ = sim.wall_load(name)
    kn = 1.0 / (1.0 / (4 * r * conf.material.youngs_modulus_gpa * 1e9) + 1.0 / 1e13)
    np.testing.assert_allclose(-force, kn * (r + depth * r) * normal, rtol=1e-9, atol=1e-9)


@pytest.mark.stress
def test_weakest_rock_runs_to_completion(tmp_path):
    """The paper's case with sigma0 = 0.8 MPa (its weakest rock; the sweep preset
    of configs/fast.yaml, Hertz-Mindlin) runs to the end without error: more breakage
    events than 1.5 per fed ball (410-467 over 5 seeds in results/sigma0, 200 fed),
    feed = product + retained to round-off, nothing larger than the OSS leaves."""
    conf = cfg.load_run_config(os.path.join(os.path.dirname(__file__), "..", "configs",
                                            "fast.yaml"))
    conf = cfg.build(cfg.CrusherConfig, {**cfg.to_dict(conf),
                                         "breakage": {**cfg.to_dict(conf.breakage),
                                                      "sigma0_ref_mpa": 0.8}})
    s = crusher.run(conf, str(tmp_path), progress=lambda m: None)
    assert not str(s["stop_reason"]).startswith("error")
    assert s["breakage_events"] > 1.5 * conf.feed.n
    assert abs(s["mass_balance_error"]) <= 1e-12
    prod = pd.read_csv(tmp_path / "product.csv")
    assert prod["diameter_mm"].max() < s["oss_measured_mm"] + 0.5     # + elastic overlap


@pytest.mark.slow
def test_fixed_dt_too_large_after_a_breakage_ends_as_a_failed_run(tmp_path, capsys):
    """A fixed numerics.dt stable for the feed (0.3 of the smallest feed ball's
    sqrt(m/k); the limit of a few balls in contact is above 0.4 of it) but not for
    its fragments (a second-generation piece's limit is below 0.25 of it): very
    weak balls break as they land on
    wall 2, the run stops there like any failed run: exit 1, one 'error:' line,
    and every table written with the stop reason."""
    import yaml
    from taichi_crusher import cli
    E, rho, r_min = 0.1e9, 2650.0, 0.003
    dt = 0.3 * math.sqrt(rho * math.pi * r_min ** 2 / (3 * E))      # sqrt(m / (4 r E))
    data = {"scene": "crusher", "material": {"youngs_modulus_gpa": 0.1},
            "feed": {"n": 3, "d_min_mm": 6, "d_max_mm": 8},
            "breakage": {"enabled": True, "sigma0_ref_mpa": 0.01},
            "numerics": {"dt": dt}, "settle": {"max_time_s": 0.3},
            "stop": {"time_s": 0.1}, "output": {"every_s": 0.05}}
    path = tmp_path / "dt.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == 1
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("error: ")]
    assert len(err) == 1 and "numerics.dt" in err[0] and "exceeds the stability limit" in err[0]
    s = pd.read_csv(out / "summary.csv").iloc[0]
    assert s["stop_reason"].startswith("error: numerics.dt")
    assert s["breakage_events"] >= 1
    assert abs(s["mass_balance_error"]) <= 1e-12
    for name in ("product.csv", "psd.csv", "timeseries.csv", "retained.csv", "events.csv",
                 "config_resolved.yaml"):
        assert (out / name).exists()


def test_a_run_shows_one_progress_bar_and_verbose_gives_the_lines(tmp_path, capsys):
    """`taichi-crusher run`: one progress bar over simulated time on stderr (phase,
    breakage events, balls exited, time left), no line per output interval;
    --verbose prints those lines instead; --quiet neither."""
    import yaml
    from taichi_crusher import cli
    data = {"scene": "crusher", "material": {"youngs_modulus_gpa": 0.1},
            "feed": {"n": 3, "d_min_mm": 6, "d_max_mm": 8},
            "settle": {"max_time_s": 0.05}, "stop": {"time_s": 0.1},
            "output": {"every_s": 0.05}}
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(data))
    assert cli.main(["run", str(path), "--out", str(tmp_path / "a")]) == 0
    out, err = capsys.readouterr()
    frames = err.replace("\r", "\n").splitlines()
    assert any("100%" in ln and "t = 0.150/0.150 s" in ln and "crushing, 0 breakage events, "
               "0 balls exited, 3 in the chamber; stopped: time limit" in ln for ln in frames), err
    assert "exited 0 balls" not in out
    assert cli.main(["run", str(path), "--out", str(tmp_path / "b"), "--verbose"]) == 0
    out, err = capsys.readouterr()
    assert "t = 0.100 s  exited 0 balls  in chamber 3  breakage events 0" in out
    assert "100%" not in err
    assert cli.main(["run", str(path), "--out", str(tmp_path / "c"), "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert "exited 0 balls" not in out and "100%" not in err


def mantle_energy_balance(dt_safety, until_s):
    """The paper's feed (200 balls of 14-28 mm, E = 1 GPa) falls into the gyrating
    chamber with no dashpots, no friction and no breakage: nothing dissipates, so the
    gyrating mantle's integrated work must equal the change of the balls' kinetic,
    rotational, gravity and strain energy, counting what the balls that left through the
    exit plane carried away (each keeps its state at its exit). Returns (work, the
    energy change, balls exited)."""
    conf = crusher_config(feed={"n": 200, "seed": 1}, material={"youngs_modulus_gpa": 1.0},
                          contact={"damping_ratio": 0.0, "friction": 0.0, "wall_friction": 0.0},
                          numerics={"dt_safety": dt_safety, "kernel_mode": "serial"})
    sim, _, _, _ = scene.build(conf)
    sim.delete_wall("wall2")
    sim.start_gyration("mantle", t_start=0.0)
    sim.prime()
    e0 = sim.energy()["total"]
    sim.run(duration=until_s)
    b = sim.all_balls()
    gone = (b["active"] == 0) & (b["exit_time"] > 0)
    m = b["mass"][gone]
    carried = np.sum(0.5 * m * np.sum(b["v"][gone] ** 2, axis=1)
                     + 0.5 * b["inertia"][gone] * np.sum(b["w"][gone] ** 2, axis=1)
                     - m * (b["x"][gone] @ sim.engine.model.gravity[None].to_numpy()))
    return sim.wall_work("mantle")[0], sim.energy()["total"] + carried - e0, int(gone.sum())


def test_the_gyrating_mantles_work_is_the_energy_it_puts_into_the_balls():
    """Energy balance of a conservative run through the chamber (mantle_energy_balance):
    after 0.6 s (three gyrations; a quarter of the feed has left) work and energy gain
    agree within 1 % at dt 0.25 of the critical step, and closer at a smaller step
    (velocity Verlet is second order: measured 1.7e-3 at 0.25 and 1.5e-4 at 0.1)."""
    work, gain, gone = mantle_energy_balance(0.25, 0.6)
    assert work > 1.0 and gone > 20              # joules: the mantle did real work
    assert gain == pytest.approx(work, rel=1e-2)
