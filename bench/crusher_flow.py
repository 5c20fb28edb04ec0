"""Crusher flow benchmark (issue 3): the paper's feed through the chamber, breakage off.

200 balls of 14-28 mm, CSS 15 mm, 300 rpm, E = 70 GPa (paper fidelity), default
dt safety 0.2. Settles on wall 2, then runs the mantle for --mantle-s seconds
(the feed is coarser than the OSS, so without breakage it chokes: this times
the flow, not a product). Prints and writes crusher_flow.csv: simulated time,
steps, wall time, wall seconds per simulated second, steps per second.

    python bench/crusher_flow.py --out bench/results
"""
import argparse
import os
import subprocess
import time

import pandas as pd

from taichi_crusher import config as cfg
from taichi_crusher import crusher
from taichi_crusher.io import write_csv


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--mantle-s", type=float, default=0.1, help="simulated seconds of gyration")
    p.add_argument("--settle-s", type=float, default=0.3, help="longest settling time")
    p.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "out"))
    args = p.parse_args()
    conf = cfg.build(cfg.CrusherConfig, {
        "breakage": {"enabled": False}, "settle": {"max_time_s": args.settle_s},
        "stop": {"time_s": args.mantle_s, "stall_s": 10.0}, "output": {"every_s": 0.01}})
    t0 = time.perf_counter()
    s = crusher.run(conf, os.path.join(args.out, "crusher_flow_run"), progress=lambda m: None)
    wall = time.perf_counter() - t0
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    row = dict(simulated_s=s["simulated_time_s"], mantle_s=s["mantle_time_s"], steps=s["steps"],
               dt_s=s["dt_s"], wall_s=wall, wall_s_per_simulated_s=wall / s["simulated_time_s"],
               steps_per_s=s["steps"] / wall, balls=conf.feed.n, stop_reason=s["stop_reason"],
               commit=commit, machine=f"{os.cpu_count()} cores")
    write_csv(pd.DataFrame([row]), os.path.join(args.out, "crusher_flow.csv"))
    print(pd.DataFrame([row]).to_string(index=False))


if __name__ == "__main__":
    main()
