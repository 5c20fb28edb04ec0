"""Threaded workers (Engine.advance_threads) and slot sorting (Simulation.sort_balls).

The threaded kernel runs the serial code's steps with each worker owning a
contiguous share of the slots; only the order of force sums differs, so it must
agree with the serial kernel to round-off, be bitwise deterministic for a given
thread count, and stop on the same events. Sorting slots by grid cell renumbers
the balls, not the physics.
"""
import dataclasses
import os
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from taichi_crusher import engine as engine_pool, feed, walls
from taichi_crusher.engine import Q_CRITERION, STALLED
from taichi_crusher.simulation import Contact, Material, Simulation, SimulationError


def box_scene(mode, n=300, seed=5, capacity=None, pair_capacity=None, exit_hole=False):
    """Polydisperse balls thrown about a box with friction (several list rebuilds)."""
    rng = np.random.default_rng(seed)
    d = np.concatenate([rng.uniform(0.01, 0.02, n // 3), rng.uniform(0.003, 0.006, n - n // 3)])
    x = feed.place_in_box(d, [0, 0, 0], [0.12] * 3, rng)
    sim = Simulation(domain=([-0.01, -0.01, -0.2], [0.13] * 3), walls=walls.box([0] * 3, [0.12] * 3),
                     max_radius=0.01, material=Material(youngs_modulus=1e8),
                     contact=Contact(damping_ratio=0.05, friction=0.5), kernel_mode=mode,
                     capacity=capacity or n, pair_capacity=pair_capacity)
    sim.add_balls(x, d / 2, v=rng.normal(0, 1.0, (n, 3)), w=rng.normal(0, 50.0, (n, 3)))
    if exit_hole:      # no floor: balls falling below z = 0 leave the scene
        sim.delete_wall("zlo")
        sim.engine.model.exit_z[None] = 0.0
        sim.engine.model.exit_r2[None] = 1.0
    return sim


def by_ident(sim, name):
    b = sim.balls()
    return b[name][np.argsort(b["ident"])]


TWO_THREADS = textwrap.dedent("""
    import sys
    import numpy as np
    from taichi_crusher import runtime
    runtime.init(arch="cpu", precision="f64", threads=2)
    sys.path.insert(0, sys.argv[1])
    from test_threads import box_scene, by_ident
    a, b = box_scene("serial", n=120), box_scene("parallel", n=120)
    for sim in (a, b):
        sim.run(steps=1500)
    assert b.engine.shape.workers == 2 and not b.serial(), "not the threaded driver"
    assert a.steps == b.steps == 1500
    assert a.engine.state.rebuilds[None] == b.engine.state.rebuilds[None] >= 2
    for name in ("x", "v", "w"):
        scale = np.max(np.abs(by_ident(a, name)))
        assert np.max(np.abs(by_ident(a, name) - by_ident(b, name))) < 1e-9 * scale, name
    fa, fb = a.wall_load("zlo")[0], b.wall_load("zlo")[0]
    assert np.allclose(fa, fb, rtol=1e-6, atol=1e-9 * max(1.0, np.abs(fa).max()))
    print("threaded workers: 2, agree")
""")


def test_two_threaded_workers_agree_with_serial_on_any_machine():
    """The default run's check of the threaded driver, whatever this machine's core count
    (with one CPU thread 'parallel' maps to the task kernels, and the slow tests below
    use the runtime's own thread count): a fresh process with 2 CPU threads runs a
    frictional gas of 120 balls through 1,500 steps in the serial and the threaded driver,
    which must agree to round-off."""
    here = Path(__file__).resolve().parent
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(here.parent)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    done = subprocess.run([sys.executable, "-c", TWO_THREADS, str(here)], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "threaded workers: 2, agree" in done.stdout


@pytest.mark.slow
def test_threaded_workers_agree_with_serial_and_are_deterministic():
    """Same steps, rebuilds, wall loads and trajectories as the serial kernel to
    round-off over 3,000 steps of a frictional polydisperse gas; bitwise the same
    in two threaded runs."""
    a, b, c = box_scene("serial"), box_scene("parallel"), box_scene("parallel")
    for sim in (a, b, c):
        sim.run(steps=3000)
    assert a.steps == b.steps == 3000
    assert a.engine.state.rebuilds[None] == b.engine.state.rebuilds[None] >= 5
    for name in ("x", "v", "w"):
        scale = np.max(np.abs(by_ident(a, name)))
        assert np.max(np.abs(by_ident(a, name) - by_ident(b, name))) < 1e-9 * scale
        np.testing.assert_array_equal(by_ident(b, name), by_ident(c, name))
    for wall in ("xlo", "zlo", "zhi"):
        fa, fb = a.wall_load(wall)[0], b.wall_load(wall)[0]
        assert np.allclose(fa, fb, rtol=1e-6, atol=1e-9 * max(1.0, np.abs(fa).max()))
    assert abs(a.energy()["total"] - b.energy()["total"]) < 1e-9 * abs(a.energy()["total"])


@pytest.mark.slow
def test_threaded_exits_and_pair_overflow_growth():
    """Balls leave through the open floor at the same steps; a pair capacity that
    overflows mid-run grows and the run goes on to the same state as a roomy one."""
    a = box_scene("serial", exit_hole=True)
    b = box_scene("parallel", exit_hole=True, pair_capacity=8)
    a.run(steps=4000)
    b.run(steps=4000)
    assert b.engine.shape.pair_capacity > 8
    assert a.engine.state.exited[None] == b.engine.state.exited[None] > 0
    ea = a.engine.state.p.to_numpy(a.n)
    eb = b.engine.state.p.to_numpy(b.n)
    left_a = np.sort(ea["ident"][ea["active"] == 0])
    left_b = np.sort(eb["ident"][eb["active"] == 0])
    np.testing.assert_array_equal(left_a, left_b)
    ta = ea["exit_time"][np.argsort(ea["ident"])]
    tb = eb["exit_time"][np.argsort(eb["ident"])]
    np.testing.assert_allclose(ta, tb, rtol=0, atol=1e-12)
    assert np.max(np.abs(by_ident(a, "x") - by_ident(b, "x"))) < 1e-9


@pytest.mark.slow
def test_threaded_breakage_stops_on_the_same_step():
    """A platen crushing a bed: the first breakage events come on the same steps
    with the same balls in both kernel modes."""
    def crush(mode):
        rng = np.random.default_rng(3)
        d = rng.uniform(0.01, 0.02, 120)
        x = feed.place_in_box(d, [0, 0, 0], [0.1, 0.1, 0.1], rng)
        platen = walls.Plane(name="platen", point=(0, 0, 0.1), normal=(0, 0, -1), velocity=(0, 0, -2.0))
        sim = Simulation(domain=([-0.01] * 3, [0.11] * 3),
                         walls=list(walls.box([0] * 3, [0.1] * 3)) + [platen], max_radius=0.01,
                         material=Material(youngs_modulus=1e9), kernel_mode=mode,
                         breakage=Q_CRITERION, capacity=120)
        sim.add_balls(x, d / 2, strength=np.full(len(d), 2e5))
        events = []

        def record(s, slots):
            idents = s.engine.state.p.to_numpy(s.n)["ident"][slots]
            events.append((s.steps, sorted(idents.tolist())))
            if len(events) < 3:
                data = s.engine.state.p.to_numpy(s.n)
                data["strength"][slots] = 0.0     # no split: just go on to the next event
                s.engine.state.p.from_numpy(data)
        sim.run(duration=0.012, on_breakage=record)
        return events
    serial, parallel = crush("serial"), crush("parallel")
    assert len(serial) >= 3
    assert parallel[:3] == serial[:3]


@pytest.mark.slow
def test_task_kernels_agree_with_serial():
    """The parallel-task driver (advance_parallel: the GPU path, here with one
    worker on the CPU) runs the same step: 300 steps of the gas agree with the
    serial kernel to round-off (atomic sums change only the order of additions),
    wall loads included."""
    a, b = box_scene("serial", n=60), box_scene("parallel", n=60)
    e = b.engine
    b.engine = engine_pool.acquire(b, dataclasses.replace(e.shape, workers=1), e.wall_specs)
    b.engine.copy_from(e)
    assert b.engine.shape.workers == 1
    for sim in (a, b):
        sim.run(steps=300)
    assert a.steps == b.steps == 300
    for name in ("x", "v", "w"):
        scale = np.max(np.abs(by_ident(a, name)))
        assert np.max(np.abs(by_ident(a, name) - by_ident(b, name))) < 1e-9 * scale
    fa, fb = a.wall_load("zlo")[0], b.wall_load("zlo")[0]
    assert np.allclose(fa, fb, rtol=1e-6, atol=1e-9 * max(1.0, np.abs(fa).max()))


@pytest.mark.slow
def test_a_barrier_that_waits_in_vain_stops_with_a_diagnostic():
    """More workers than CPU threads cannot all run at once: the barrier gives up
    (status STALLED) after its spin limit instead of hanging, and the run stops
    naming the cause."""
    sim = box_scene("parallel", n=60)
    e = sim.engine
    sim.engine = engine_pool.acquire(   # one more worker than the pool's threads
        sim, dataclasses.replace(e.shape, workers=e.shape.workers + 1), e.wall_specs)
    sim.engine.copy_from(e)
    sim.engine.model.spin_limit[None] = 200_000
    with pytest.raises(SimulationError, match="parallel workers did not all run at once"):
        sim.run(steps=100)
    assert int(sim.engine.state.status[None]) == STALLED


@pytest.mark.slow
def test_sorting_slots_keeps_the_physics():
    """sort_balls() mid-run renumbers slots in cell order; ball data, wall history
    and shear-spring history move with the balls, so the run goes on as an
    unsorted twin does (to round-off: only the order of force sums changes)."""
    a, b = box_scene("serial"), box_scene("serial")
    a.run(steps=1500)
    b.run(steps=1500)
    order = b.sort_balls()
    assert sorted(order.tolist()) == list(range(b.n))
    assert not np.array_equal(order, np.arange(b.n))
    ident = b.engine.state.p.to_numpy(b.n)["ident"]
    x = b.engine.state.p.to_numpy(b.n)["x"]
    cells = np.floor((x - np.asarray(b.engine.shape.domain_lo)) / b.engine.cell_size).astype(int)
    cid = (cells[:, 0] * b.engine.dims[1] + cells[:, 1]) * b.engine.dims[2] + cells[:, 2]
    assert np.all(np.diff(cid) >= 0)
    assert len(set(ident.tolist())) == b.n
    np.testing.assert_array_equal(by_ident(a, "x"), by_ident(b, "x"))
    a.run(steps=1500)
    b.run(steps=1500)
    for name in ("x", "w"):
        scale = np.max(np.abs(by_ident(a, name)))
        assert np.max(np.abs(by_ident(a, name) - by_ident(b, name))) < 1e-9 * scale
    assert abs(a.energy()["strain_pairs"] - b.energy()["strain_pairs"]) \
        <= 1e-6 * a.energy()["strain_pairs"]


def test_permute_rejects_a_non_permutation():
    sim = box_scene("serial", n=30)
    with pytest.raises(ValueError, match="permutation"):
        sim.engine.permute(np.zeros(sim.n, int))


def test_the_driver_choice_keeps_the_faster_driver_and_probes_the_other():
    """DriverChoice on made-up timings (a fake clock): the first chunk of each driver
    compiles and is not counted; while the threads are faster they keep running, with a
    short probe of the serial driver ever more rarely; when they turn 20x slower (the
    other core busy) the next probe switches to serial, and back once they win again."""
    from taichi_crusher.engine import drivers
    now = [0.0]
    choice = drivers.DriverChoice(clock=lambda: now[0])
    engine = object()
    cost = {False: 1e-4, True: 2e-4}             # s per step: threads twice as fast

    def chunk(todo=2000):
        serial, steps = choice.plan(engine, todo)
        now[0] += cost[serial] * steps
        choice.done(serial, steps, cost[serial] * steps)
        return serial, steps

    assert chunk() == (False, drivers.PROBE_STEPS)   # threads compile
    assert chunk() == (False, drivers.PROBE_STEPS)   # threads timed
    assert chunk() == (True, drivers.PROBE_STEPS)    # serial compiles (a probe)
    assert chunk() == (True, drivers.PROBE_STEPS)    # serial timed: threads stay
    assert not choice.serial
    runs = [chunk() for _ in range(200)]
    probes = [r for r in runs if r[0]]
    assert probes and all(steps == drivers.PROBE_STEPS for _, steps in probes)
    assert len(probes) <= 8                     # 40 s: at 5, 10, 20 and 40 s after the first
    assert choice.interval > drivers.PROBE_EVERY_S[0]
    cost[False] = 2e-3                           # the other core turns busy
    for _ in range(200):
        chunk()
    assert choice.serial and choice.switches == 1
    cost[False] = 1e-4                           # and quiet again
    for _ in range(200):
        chunk()
    assert not choice.serial and choice.switches == 2
    choice.plan(object(), 10)                    # a grown engine: measured afresh
    assert choice.per_step == {} and choice.warm == set()


@pytest.mark.slow
def test_auto_falls_back_to_serial_when_the_other_cores_are_busy():
    """Threads that never lose (bench/threads_busy.py): with a process spinning on every
    core but one, the threaded workers lose to the serial driver (3.7x on the 2-core VM);
    auto, on 2,000 balls of a frictional gas through 60,000 steps in a fresh process of 2
    threads, switches to serial and ends within 1.5x of the serial run under the same
    load, after a one-off cost of at most 10 s: compiling the serial kernel when it is
    first probed, and the threaded probes (measured 1.13x all told over 300,000 steps,
    bench/results/threads_busy.csv; 1.4-2.2x over these 60,000, 7-9 s serial)."""
    import importlib.util
    path = Path(__file__).resolve().parent.parent / "bench" / "threads_busy.py"
    spec = importlib.util.spec_from_file_location("threads_busy", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    args = SimpleNamespace(n=2000, threads=2, steps=60000, chunk=2000)
    busy = max(1, (os.cpu_count() or 2) - 1)
    serial = bench.case(args, "serial", busy)
    auto = bench.case(args, "auto", busy)
    assert auto["final_driver"] == "serial" and auto["switches"] >= 1
    assert auto["wall_s"] <= 1.5 * serial["wall_s"] + 10.0
