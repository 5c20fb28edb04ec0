"""The choke-fed crusher (docs/choke.md): feed drawing and top-up, compaction of
exited slots, and a short choke-fed run's mass balance, feed level and steady-state
measures (capacity, its CI, power, kWh/t)."""
import math

import numpy as np
import pandas as pd
import pytest

from taichi_crusher import choke, config as cfg, crusher, feed, psd as stats
from taichi_crusher.simulation import Material, Simulation, SimulationError


def test_a_feed_psd_table_is_drawn_by_mass():
    sizes, passing = [14.0, 18.0, 22.0, 28.0], [0.0, 20.0, 50.0, 100.0]
    d = feed.psd_diameters(40000, sizes, passing, np.random.default_rng(2))
    assert d.min() >= 14e-3 and d.max() <= 28e-3
    got = stats.passing(1e3 * d, d ** 3, sizes)
    assert np.allclose(got, passing, atol=1.0)


def test_top_up_places_clear_of_the_balls_already_there():
    rng = np.random.default_rng(5)
    others = (rng.uniform([-0.05, -0.05, 0.0], [0.05, 0.05, 0.05], (30, 3)), np.full(30, 0.01))
    d = np.full(60, 0.02)
    x, placed = feed.top_up(d, (0, 0), 0.07, 0.0, 0.08, others, rng, gap=0.0)
    assert 0 < placed.sum() < 60                 # some found room, the rest wait
    x = x[placed]
    gaps = np.linalg.norm(x[:, None] - others[0][None], axis=-1) - 0.01 - 0.01
    assert gaps.min() >= 0
    own = np.linalg.norm(x[:, None] - x[None], axis=-1) + 0.04 * np.eye(len(x)) - 0.02
    assert own.min() >= 0
    assert np.all(np.hypot(x[:, 0], x[:, 1]) <= 0.07 - 0.01 + 1e-12)


@pytest.mark.parametrize("scene", ["top-up", "box"])
def test_placing_in_batches_makes_the_choices_of_one_candidate_at_a_time(scene):
    """feed._place draws and tests candidate centres in batches and sets the generator
    back to just after the one it takes: the centres, the balls left out and the
    generator's state after are bit for bit those of one candidate at a time."""
    def place(max_batch):
        rng = np.random.default_rng(11)
        if scene == "box":
            d = feed.uniform_diameters(300, 0.005, 0.01, rng)
            x = feed._place(d, lambda r, k: rng.uniform(r, 0.08 - r, size=(k, 3)), rng, 5e-4,
                            300, "box", max_batch=max_batch)
            placed = np.ones(len(d), bool)
        else:
            others = (rng.uniform([-0.1, -0.1, 0.0], [0.1, 0.1, 0.15], (500, 3)),
                      rng.uniform(0.007, 0.014, 500))
            d = feed.uniform_diameters(400, 0.014, 0.028, rng)
            x, placed = feed._place(d, feed._cylinder_draw((0, 0), 0.15, 0.1, 0.16, rng), rng,
                                    7e-4, 200, "bin", obstacles=others, partial=True,
                                    max_batch=max_batch)
        return x, placed, rng.random(4)
    one, batched = place(1), place(feed.MAX_BATCH)
    assert 0 < one[1].sum()
    if scene == "top-up":
        assert one[1].sum() < len(one[1])           # a crowded bin: some balls wait
    for a, b in zip(one, batched):
        assert np.array_equal(a, b)


def test_compact_frees_the_slots_of_exited_balls_and_keeps_the_rest():
    sim = Simulation(domain=([-0.1] * 3, [0.1] * 3), max_radius=0.005,
                     material=Material(youngs_modulus=1e8), kernel_mode="serial")
    x = np.column_stack([np.linspace(-0.08, 0.08, 9), np.zeros(9), np.linspace(-0.06, 0.06, 9)])
    sim.add_balls(x, 0.004)
    sim.set_exit(-0.03, 1.0)
    sim.run(duration=0.05)
    before = sim.balls()
    assert 0 < len(before["x"]) < 9
    assert sim.compact() == 9 - len(before["x"]) and sim.n == len(before["x"])
    after = sim.balls()
    order = np.argsort(after["ident"])
    ref = np.argsort(before["ident"])
    assert np.array_equal(after["ident"][order], before["ident"][ref])
    assert np.array_equal(after["x"][order], before["x"][ref])
    sim.add_balls([[0.0, 0.05, 0.05]], 0.004)           # new balls take the freed slots
    sim.run(duration=0.01)
    assert sim.n == len(before["x"]) + 1


def test_compacting_after_a_top_up_keeps_a_consistent_pair_list():
    """Top-ups add balls between list builds, and compaction shrinks the slot count,
    so an older build in the other list buffer covered more slots than the current
    one. The rows of the new slots hold no pairs, the list stays sorted by row and
    within the slots, and compaction after a top-up goes through (it once stopped a
    choke-fed run: the stale rows read as negative pair counts)."""
    sim = Simulation(domain=([-0.1] * 3, [0.1] * 3), max_radius=0.005,
                     material=Material(youngs_modulus=1e8), kernel_mode="serial")

    def row(z, k):                  # k balls touching along x at height z (pairs)
        return np.column_stack([(np.arange(k) - (k - 1) / 2) * 0.008, np.zeros(k),
                                np.full(k, z)])
    sim.add_balls(np.vstack([row(-0.027, 12), row(0.05, 6)]), 0.004)
    sim.set_exit(-0.03, 1.0)
    sim.run(duration=0.03)                        # the low row leaves
    assert sim.compact() == 12
    for k, z in ((1, 0.0), (1, 0.02), (2, -0.01)):
        sim.run(steps=k)                          # a list over the slots of the moment
        n0 = sim.n
        sim.add_balls(row(z, 12), 0.004)          # a top-up ...
        pairs = sim.engine.pairs()
        assert np.all(pairs < n0)                 # ... whose balls have no pairs yet
        sim.compact()                             # ... then a compaction
        pairs = sim.engine.pairs()
        assert np.all(np.diff(pairs[:, 0]) >= 0) and np.all(pairs < sim.n)
    sim.run(steps=10)
    assert sim.n == 42 and len(sim.engine.pairs()) > 0


def test_a_ball_below_the_exit_plane_outside_the_opening_stops_the_run():
    """The exit plane lets out only what falls within its radius: a ball that drops
    through the plane farther out has left the machine somewhere else (a leak in
    the walls), an error naming it, not product."""
    sim = Simulation(domain=([-0.1] * 3, [0.1] * 3), max_radius=0.005,
                     material=Material(youngs_modulus=1e8), kernel_mode="serial")
    sim.add_balls([[0.0, 0.0, 0.0], [0.06, 0.0, 0.0]], 0.004)
    sim.set_exit(-0.03, 0.03)
    with pytest.raises(SimulationError, match="outside the discharge opening"):
        sim.run(duration=0.2)


def small_choke(tmp_path, **extra):
    data = {"scene": "crusher", "geometry": {"css_mm": 30}, "motion": {"speed_rpm": 600},
            "feed": {"mode": "choke", "choke_level_mm": 30, "d_min_mm": 20, "d_max_mm": 28},
            "material": {"youngs_modulus_gpa": 1.0}, "breakage": {"enabled": False},
            "numerics": {"dt_safety": 0.5, "kernel_mode": "serial"},
            "stop": {"time_s": 1.2, "stall_s": 1.0},
            "steady": {"min_batches": 3, "window_gyrations": 3}}
    for key, value in extra.items():
        data[key] = {**data.get(key, {}), **value}
    conf = cfg.build(cfg.CrusherConfig, data)
    return conf, crusher.run(conf, str(tmp_path), progress=lambda msg: None)


def test_a_choke_fed_run_reaches_steady_state_and_measures_it(tmp_path):
    """A short choke-fed run (CSS 30 mm, 600 rpm, balls of 20-28 mm, no breakage) that
    must reach its steady state and measure a window of 3 gyrations (measured: steady
    at 2.9 s, 25 s of wall clock). fed = product + in the machine to round-off; after the
    first gyration the feed level stays within choke_level +- d_max / 2 (docs/choke.md);
    every exited ball is counted once; the window's capacity, power and kWh/t are
    recomputed here from product.csv, timeseries.csv and batches.csv."""
    conf, s = small_choke(tmp_path, stop={"time_s": 4.0})
    assert s["stop_reason"] == "steady state measured"
    assert abs(s["mass_balance_error"]) < 1e-12
    assert s["fed_mass_kg"] == pytest.approx(s["product_mass_kg"] + s["retained_mass_kg"],
                                             rel=1e-12)
    ts = pd.read_csv(tmp_path / "timeseries.csv")
    period = 60.0 / conf.motion.speed_rpm
    level = ts.loc[ts["time_s"] > period, "feed_level_mm"]
    half = conf.feed.d_max_mm / 2
    assert level.between(conf.feed.choke_level_mm - half, conf.feed.choke_level_mm + half).all()
    prod = pd.read_csv(tmp_path / "product.csv")
    assert prod["id"].is_unique and len(prod) > 100
    assert prod["mass_kg"].sum() == pytest.approx(s["product_mass_kg"], rel=1e-12)
    assert prod["mass_kg"].sum() == pytest.approx(ts["mass_exited_kg"].iloc[-1], rel=1e-12)
    assert np.all(np.diff(ts["fed_mass_kg"]) >= 0)
    bt = pd.read_csv(tmp_path / "batches.csv")
    assert len(bt) == int(round(s["simulated_time_s"] / period))
    # the window: whole gyrations, after the steady state began
    a, z = s["window_start_s"], s["window_end_s"]
    span = z - a
    assert span == pytest.approx(conf.steady.window_gyrations * period, rel=1e-3)
    assert a >= s["steady_from_s"]
    # its product: the balls that left inside it, as window_product.csv holds them
    inside = prod[(prod["exit_time_s"] > a) & (prod["exit_time_s"] <= z)]
    win = pd.read_csv(tmp_path / "window_product.csv")
    assert sorted(win["id"]) == sorted(inside["id"])
    mass = inside["mass_kg"].sum()
    assert mass == pytest.approx(s["window_product_kg"], rel=1e-12)
    at = ts.set_index("time_s")
    assert at.loc[z, "mass_exited_kg"] - at.loc[a, "mass_exited_kg"] == pytest.approx(mass,
                                                                                  rel=1e-9)
    # capacity: window mass over window time, inside the CI of the batch means
    assert s["window_capacity_t_h"] == pytest.approx(3.6 * mass / span, rel=1e-9)
    measured = bt[(bt["start_s"] >= a - 1e-9) & (bt["end_s"] <= z + 1e-9)]
    assert len(measured) == s["capacity_batches"] == conf.steady.window_gyrations
    assert measured["steady"].all()
    assert s["capacity_t_h"] == pytest.approx(3.6 * measured["exit_flow_kg_s"].mean(), rel=1e-9)
    assert 0 < s["capacity_ci_t_h"] < s["capacity_t_h"]
    assert abs(s["window_capacity_t_h"] - s["capacity_t_h"]) <= s["capacity_ci_t_h"]
    # power from the mantle's work over the window, and kWh/t = kW / (t/h)
    work = at.loc[z, "mantle_work_j"] - at.loc[a, "mantle_work_j"]
    assert work > 0
    assert s["mantle_power_kw"] == pytest.approx(work / span / 1e3, rel=1e-9)
    assert s["specific_energy_kwh_t"] == pytest.approx(
        s["mantle_power_kw"] / s["window_capacity_t_h"], rel=1e-9)
    assert s["holdup_kg"] == pytest.approx(measured["holdup_kg"].mean(), rel=1e-9)


def test_the_feed_bin_is_sized_from_the_feed():
    """Batch mode: a bin for feed.n balls of the feed's sizes (the paper's 200 balls of
    14-28 mm keep the paper's bin); choke mode: the choke level plus the top-up slab."""
    from taichi_crusher import geometry
    paper = cfg.build(cfg.CrusherConfig, {})
    geo = cfg.crusher_geometry(paper)
    assert geo.bin_height == geometry.feed_bin_height(geo.bin_radius)
    big = cfg.build(cfg.CrusherConfig, {"feed": {"n": 600}})       # refused by the old bin
    tall = cfg.crusher_geometry(big)
    assert tall.bin_height == geometry.feed_bin_height(tall.bin_radius, 600, 0.014, 0.028)
    assert tall.bin_height > 2.5 * geo.bin_height
    ch = cfg.build(cfg.CrusherConfig, {"feed": {"mode": "choke", "choke_level_mm": 50}})
    assert cfg.crusher_geometry(ch).bin_height == pytest.approx(0.050 + 3 * 0.028)
