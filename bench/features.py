"""What switching a feature off saves (issue 7: skip what a scene doesn't need).

The settled bed of the benchmark case (../shared/bench/README.md: N balls of
R = 5 mm in a box, the settled positions its peers script writes, pair
stiffness 7e8 N/m, friction 0.37, beta 0.11, dt 2.8e-7 s, 1 mm skin; as
bench/throughput.py) is stepped from the same state by engines
compiled with different features: the baseline (rotation on, no local damping,
no breakage), rotation compiled out, local damping compiled in (coefficient 0,
so the motion is the baseline's and only the code differs), the breakage
stress sums and criterion compiled in (strengths too high to break), breakage
with the 'grow' contact radius, and the Verlet skin at 1e-6 of the radius (the
neighbour grid rebuilt every step) against the 1 mm skin. Each is timed over
--steps steps in CPU time of this process (serial kernels, one thread),
--repeats times interleaved; the best time counts.

Prints and writes features.csv: variant, us_per_step, ratio to the baseline,
rebuilds per step, commit, machine.

    python bench/features.py --data /work/peer_bench/data --out bench/results
"""
import argparse
import os
import time

import numpy as np
import pandas as pd

from taichi_crusher import io, walls
from taichi_crusher.engine import Q_CRITERION
from taichi_crusher.simulation import Contact, Material, Simulation
from throughput import DT, KN_PAIR, KT_PAIR, R, RHO, commit, load_bed, machine

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VARIANTS = {
    "baseline": {},
    "rotation compiled out": dict(rotation=False),
    "local damping compiled in (alpha 0)": dict(local_damping=True),
    "breakage compiled in (q)": dict(breakage=Q_CRITERION),
    "breakage + grow compiled in": dict(breakage=Q_CRITERION, grow=True),
    "skin 1e-6 R: rebuild every step": dict(skin_ratio=1e-6),
}


def scene(x, L, **kw):
    kw.setdefault("contact", Contact(damping_ratio=0.11, friction=0.37))
    kw.setdefault("skin_ratio", 0.001 / R)
    kn_ball = 2 * KN_PAIR      # two equal springs in series give the pair value
    mat = Material(density=RHO, youngs_modulus=kn_ball / (4 * R), stiffness_ratio=KT_PAIR / KN_PAIR)
    sim = Simulation(domain=([-0.002] * 3, [L + 0.002] * 3),
                     walls=walls.box([0] * 3, [L] * 3, kn=kn_ball, ks=2 * KT_PAIR),
                     max_radius=R, material=mat, dt=DT, kernel_mode="serial",
                     capacity=len(x), chunk_steps=10 ** 9, **kw)
    sim.add_balls(x, R, strength=np.full(len(x), 1e15) if kw.get("breakage") else None)
    return sim


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--data", default="/work/peer_bench/data",
                   help="folder of pos_settled_N.txt (../shared/bench/peers/run_peers.sh)")
    p.add_argument("--n", type=int, default=2000)
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--repeats", type=int, default=3, help="interleaved repeats (the best counts)")
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "out"))
    args = p.parse_args()
    path = os.path.join(args.data, f"pos_settled_{args.n}.txt")
    if not os.path.exists(path):
        raise SystemExit(f"{path} not found: run ../shared/bench/peers/run_peers.sh first")
    x, L = load_bed(path)
    sims = {}
    for name, kw in VARIANTS.items():
        sims[name] = scene(x, L, **kw)
        sims[name].run(steps=10)                            # compile, build the list
    best = {name: np.inf for name in VARIANTS}
    rebuilds = {name: 0 for name in VARIANTS}
    for _ in range(args.repeats):                           # interleaved: the machine drifts
        for name, sim in sims.items():
            r0 = sim.rebuilds
            t0 = time.process_time()
            sim.run(steps=args.steps)
            best[name] = min(best[name], time.process_time() - t0)
            rebuilds[name] += sim.rebuilds - r0
    rows = [dict(variant=name, n=args.n, steps=args.steps, repeats=args.repeats,
                 us_per_step=1e6 * best[name] / args.steps,
                 rebuilds_per_step=rebuilds[name] / (args.repeats * args.steps),
                 contacts_per_ball=2 * sim.contact_count() / args.n)
            for name, sim in sims.items()]
    table = pd.DataFrame(rows)
    table["ratio_to_baseline"] = table["us_per_step"] / table["us_per_step"].iloc[0]
    table["commit"] = commit()
    table["machine"] = machine()
    print(table.to_string(index=False))
    os.makedirs(args.out, exist_ok=True)
    io.write_csv(table, os.path.join(args.out, "features.csv"))


if __name__ == "__main__":
    main()
