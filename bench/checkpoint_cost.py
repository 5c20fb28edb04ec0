"""What a checkpoint costs (issue 33): write and read time and file size of a scene of
10,000 balls settled in a box, at the store capacity a settle scene has (the balls)
and at the one a crusher scene with breakage gets (8 x the feed: room for fragments),
and the overhead at the default interval (output.checkpoint_every_wall_s). The first
write of an engine compiles the copies of its fields (once per process and engine).

    python bench/checkpoint_cost.py [--n 10000] [--out bench/results/checkpoint_cost.csv]
"""
import argparse
import os
import sys
import tempfile
import time

import numpy as np
import pandas as pd

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from taichi_crusher import checkpoint, config as cfg, feed, runtime, walls  # noqa: E402
from taichi_crusher.simulation import Simulation  # noqa: E402


def machine():
    with open("/proc/cpuinfo") as fh:
        cpu = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), "?")
    return f"{cpu}, {os.cpu_count()} cores"


def scene(n, capacity):
    size = np.array([0.3, 0.3, 0.6])
    d, x = feed.box_feed(n, 0.008, 0.012, 1, size)
    sim = Simulation(domain=(-0.01 * size, 1.01 * size), walls=walls.box([0, 0, 0], size),
                     max_radius=d.max() / 2, kernel_mode="serial", capacity=capacity)
    sim.add_balls(x, d / 2)
    sim.run(steps=2000)                 # a few contacts and a shear history to carry
    return sim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default="bench/results/checkpoint_cost.csv")
    args = ap.parse_args()
    runtime.init("cpu", "f64")
    interval = cfg.CrusherOutputConfig().checkpoint_every_wall_s
    rows = []
    for label, capacity in (("settle (capacity = balls)", args.n),
                            ("crusher with breakage (capacity = 8 x balls)", 8 * args.n)):
        sim = scene(args.n, capacity)
        with tempfile.TemporaryDirectory() as folder:
            saver = checkpoint.Checkpointer(folder, {}, "bench")
            write, read = [], []
            for _ in range(args.repeats + 1):
                t0 = time.perf_counter()
                path = saver.write(sim, {})
                write.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                ck = checkpoint.open_checkpoint(path)
                checkpoint.restore(sim, ck)
                read.append(time.perf_counter() - t0)
                sim.run(steps=10)
            size = os.path.getsize(path)
        rows.append(dict(scene=label, balls=args.n, capacity=sim.engine.shape.capacity,
                         pair_capacity=sim.engine.shape.pair_capacity, file_mb=size / 1e6,
                         first_write_s=write[0],     # compiles the field copies
                         write_s_median=float(np.median(write[1:])),
                         read_restore_s_median=float(np.median(read)),
                         default_interval_s=interval,
                         overhead_pct_at_default=100 * float(np.median(write[1:])) / interval,
                         machine=machine()))
        print(rows[-1])
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    pd.DataFrame(rows).to_csv(args.out, index=False)
    print(pd.DataFrame(rows).to_string(index=False))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
