"""Contacts per ball on the settled benchmark bed: LIGGGHTS's two counters beside ours (issue 32
item 3: "explain the contacts-per-ball difference: a counting convention, or contacts the list
misses").

On the settled beds of ../shared/bench (N = 2,000 and 20,000, the linear law of in.bench)
LIGGGHTS 3.8 runs bench/liggghts/in.contacts, which is in.bench with two counters printed at
the setup, after the 10 warm-up steps and after the timed steps:
  ngran   compute contact/atom/gran (what run_peers.sh reports): pairs of the pair style's list
          that overlap now or whose contact-history flag is still set
  nplain  compute contact/atom: pairs closer than their radius sum now
once with in.bench's neighbour settings (every 1 check yes: no rebuild in a settled bed) and
once with a rebuild every step (every 1 check no). Each run's final atoms are also counted from
their positions (bench/throughput.py's bed_state: overlap > 0). Ours: bench/throughput.py's
serial worker on the same positions and steps (Simulation.contact_count: overlaps > 0).

    python bench/contact_count.py --data /tmp/peer_bench/data --out bench/results

The data folder is what ../shared/bench/peers/run_peers.sh writes (REPS=0 only makes it).
Writes contact_count.csv: code, N, neighbour (the list setting), step, counter,
contacts_per_ball, commit, machine.
"""
import argparse
import os
import subprocess
import sys
import types

import numpy as np
import pandas as pd

import throughput as tp
from taichi_crusher.io import write_csv

HERE = os.path.dirname(os.path.abspath(__file__))
INPUT = os.path.join(HERE, "liggghts", "in.contacts")
NEIGHBOUR = {"every 1 check yes": ("1", "yes"), "every 1 check no": ("1", "no")}


def liggghts(data, steps, every, check, dump):
    """One LIGGGHTS run of in.contacts on 1 rank: rows (step, ngran, nplain) of its thermo."""
    cmd = ["liggghts", "-in", INPUT, "-log", "none"]
    for k, v in dict(DATA=data, STEPS=steps, SKIN=0.001, EVERY=every, CHECK=check,
                     OUT=dump).items():
        cmd += ["-var", k, str(v)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode:
        print(res.stdout[-3000:], res.stderr[-2000:], file=sys.stderr)
        raise SystemExit(f"LIGGGHTS failed: {' '.join(cmd)}")
    rows, lines = [], res.stdout.splitlines()
    for k, line in enumerate(lines):
        if line.split()[:2] == ["Step", "Atoms"]:       # a thermo block: its rows follow
            for row in lines[k + 1:]:
                f = row.split()
                if len(f) != 4 or not f[0].isdigit():
                    break
                rows.append((int(f[0]), int(f[2]), int(f[3])))
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--data", required=True, help="run_peers.sh's data folder (settled beds)")
    p.add_argument("--ns", default="2000,20000")
    p.add_argument("--out", required=True)
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    out = []
    for n in map(int, args.ns.split(",")):
        steps = tp.STEPS.get(n, 100)
        data = os.path.abspath(os.path.join(args.data, f"data_settled_{n}.lmp"))
        L = tp.bed_side(os.path.join(args.data, f"pos_settled_{n}.txt"))
        for name, (every, check) in NEIGHBOUR.items():
            dump = os.path.join(os.path.abspath(args.out), f".contacts_{n}_{check}.dump")
            seen = set()
            for step, ngran, nplain in liggghts(data, steps, every, check, dump):
                if step in seen:       # the setup of the next run prints its first step again
                    continue
                seen.add(step)
                for counter, c in (("contact/atom/gran", ngran), ("contact/atom", nplain)):
                    out.append(dict(code="LIGGGHTS", N=n, neighbour=name, step=step,
                                    counter=counter, contacts_per_ball=c / n))
            atoms = np.loadtxt(dump, skiprows=9)
            os.remove(dump)
            x = atoms[np.argsort(atoms[:, 0])][:, 1:4]
            out.append(dict(code="LIGGGHTS", N=n, neighbour=name, step=steps + tp.WARMUP,
                            counter="overlap > 0 from positions",
                            contacts_per_ball=tp.bed_state(x, L)["contacts_per_ball"]))
        mine = tp.run_worker(types.SimpleNamespace(data=args.data, model="linear"), n,
                             "settled", "serial", 1, "file")
        out.append(dict(code="taichi_crusher", N=n,
                        neighbour="skin 1 mm, rebuilt when a ball has moved half of it",
                        step=steps + tp.WARMUP, counter="Simulation.contact_count",
                        contacts_per_ball=mine["contacts_per_particle"]))
    table = pd.DataFrame(out)
    table["commit"] = tp.commit()
    table["machine"] = tp.machine()
    print(table.drop(columns=["commit", "machine"]).to_string(index=False))
    write_csv(table, os.path.join(args.out, "contact_count.csv"))


if __name__ == "__main__":
    main()
