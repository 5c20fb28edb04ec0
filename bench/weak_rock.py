"""What a sweep case costs as it runs: one case of a sweep, its cost logged against
simulated time, stopped after a CPU budget (issue 14: the paper's weakest rock,
sigma0 = 0.8 MPa, bench/weak_rock.yaml, which breaks into thousands of fragments and
which the linear sweep preset therefore left out of configs/sweeps/sigma0.yaml; under
Hertz-Mindlin, the preset since the one rerun, the sweep runs it).

    python bench/weak_rock.py bench/weak_rock.yaml case_000 --cpu-s 3600

Runs the case as `taichi-crusher sweep --jobs 2` would (sweep.share_cores: one thread
on this 2-core machine) into a scratch folder, and at every point the run reports
(each 0.02 s of settling, each output interval after) appends a row to
bench/results/<sweep>_<case>.csv: wall and CPU seconds so far, simulated
time, steps, the time step, balls in the scene, breakage events, phase. The rows are
written as they come, so a run stopped from outside keeps them. Stops at --cpu-s of
CPU or when the case ends; prints the last row and the rates.
"""
import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np

from taichi_crusher import config as cfg
from taichi_crusher import crusher, progress, scene, sweep

HERE = os.path.dirname(os.path.abspath(__file__))
COLUMNS = ["wall_s", "cpu_s", "sim_time_s", "steps", "dt_s", "balls", "breakage_events",
           "phase", "commit", "machine"]


class OverBudget(Exception):
    pass


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("sweep", help="a sweep YAML (bench/weak_rock.yaml, configs/sweeps/...)")
    p.add_argument("case", help="its case name (case_000, ...)")
    p.add_argument("--cpu-s", type=float, default=3600.0, help="CPU seconds before stopping")
    p.add_argument("--out", default=os.path.join(HERE, "results"))
    args = p.parse_args()
    s = sweep.Sweep(args.sweep)
    cases = {c["case"]: c for c in s.cases}
    if args.case not in cases:
        sys.exit(f"{args.case}: not a case of {args.sweep} (it has {', '.join(cases)})")
    conf = cfg.build(cfg.CrusherConfig, sweep.share_cores(cases[args.case]["data"], 2))
    commit = subprocess.run(["git", "-C", HERE, "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    model = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo")
                  if ln.startswith("model name")), "?")
    machine = f"{os.cpu_count()} cores, {model}"
    name = os.path.splitext(os.path.basename(args.sweep))[0]
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, f"{name}_{args.case}.csv")
    fh = open(path, "w", newline="")
    out = csv.DictWriter(fh, COLUMNS)
    out.writeheader()
    held = {}
    build = scene.build

    def build_and_keep(c):              # the run's Simulation, to read its state
        made = build(c)
        held["sim"] = made[0]
        return made

    wall0, cpu0 = time.perf_counter(), time.process_time()
    last = {}

    class Recorder:                      # stands in for the progress bar: one row per report
        def __init__(self, total_s, desc="run"):
            pass

        def set_total(self, total_s):
            pass

        def update(self, t, text):
            sim = held["sim"]
            events = re.search(r"(\d+) breakage events", text)
            row = dict(wall_s=round(time.perf_counter() - wall0, 2),
                       cpu_s=round(time.process_time() - cpu0, 2), sim_time_s=sim.time,
                       steps=sim.steps, dt_s=sim.dt,
                       balls=int(np.sum(sim.engine.state.p.active.to_numpy()[:sim.n] == 1)),
                       breakage_events=int(events.group(1)) if events else "",
                       phase=text.split(",")[0], commit=commit, machine=machine)
            out.writerow(row)
            fh.flush()
            last.update(row)
            if row["cpu_s"] > args.cpu_s:
                raise OverBudget(f"stopped after {row['cpu_s']:.0f} s of CPU")

        def close(self, stop=None):
            pass

    scene.build, progress.RunBar = build_and_keep, Recorder
    try:
        with tempfile.TemporaryDirectory() as scratch:
            summary = crusher.run(conf, scratch, progress=lambda m: None, bar=True)
            stop = summary["stop_reason"]
    except OverBudget as exc:
        stop = str(exc)
    fh.close()
    print(f"{args.sweep} {args.case}: {stop}; wrote {path}")
    if last:
        print(", ".join(f"{k} {last[k]}" for k in COLUMNS[:7]))
        print(f"{last['cpu_s'] / max(last['sim_time_s'], 1e-12):.0f} CPU s per simulated s "
              f"so far ({machine}, commit {commit})")


if __name__ == "__main__":
    main()
