"""Throughput benchmark on the settling-box case of ../shared/bench/README.md.

N monodisperse spheres (R = 5 mm, 2650 kg/m^3) in a box of six planes, linear
spring-dashpot with shear history and Coulomb friction 0.37, rotation on,
contact kn = 7e8 N/m, kt = 2e8 N/m, dt = 2.8e-7 s, 1 mm skin. Loads the
position files that ../shared/bench/peers/run_peers.sh writes, so every code
steps the same balls, and (with --peers) runs that script in the same
invocation so the ratios come from one run on one machine.

    python bench/throughput.py --data /work/peer_bench/data --peers --rounds 3 --out bench/out

With --rounds R, ours and the peers alternate R times and throughput.csv keeps
each case's best round (throughput_rounds.csv has them all; the ratios in
throughput_ratios.csv set our best mode at up to T threads against LIGGGHTS on T
ranks, 1 vs 1 and 2 vs 2).

Each of our cases runs in its own process (threads are a process setting in
Taichi). Ball order: 'file' steps the balls in the order of the position file
(random in space: LIGGGHTS numbers atoms as it inserted them), 'sorted' renumbers
them by grid cell first (Simulation.sort_balls; LIGGGHTS, built on LAMMPS, keeps its
atoms sorted in space by default: order 'own' in the table), so
that neighbours lie close in memory and each thread owns a compact region.
Mode 'parallel' with 1 thread runs the atomic task kernels (the GPU path), with
more the threaded workers. Prints a table and writes throughput.csv: code,
state, N, mode, threads, order, us_per_step, Mparticle_steps_per_s,
contacts_per_particle, commit, machine.
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PEERS = os.path.join(ROOT, "..", "shared", "bench", "peers", "run_peers.sh")
R, RHO, DT = 0.005, 2650.0, 2.8e-7
KN_PAIR, KT_PAIR = 7e8, 2e8          # contact stiffness of two equal balls (springs in series)
STEPS = {2000: 2000, 20000: 500, 200000: 100}
WARMUP = 10
SUBSET_STEPS = 10000


def worker(args):
    import numpy as np
    from taichi_crusher import runtime, walls
    from taichi_crusher.simulation import Contact, Material, Simulation
    runtime.init(threads=args.threads)
    name = "pos_settled_%d.txt" if args.state == "settled" else "pos_%d.txt"
    path = os.path.join(args.data, name % (args.n if args.subset is None else 2000))
    with open(path) as fh:
        L = float(fh.readline().strip("# \n"))
    x = np.loadtxt(path)
    if args.subset is not None:      # the lowest balls of the 2,000 bed (a smaller bed)
        x = x[np.argsort(x[:, 2])[:args.subset]]
    # per-ball stiffness twice the pair value: two equal springs in series give the pair value
    kn_ball = 2 * KN_PAIR
    mat = Material(density=RHO, youngs_modulus=kn_ball / (4 * R), stiffness_ratio=KT_PAIR / KN_PAIR)
    sim = Simulation(domain=([-0.002] * 3, [L + 0.002] * 3),
                     walls=walls.box([0] * 3, [L] * 3, kn=kn_ball, ks=2 * KT_PAIR),
                     max_radius=R, material=mat, contact=Contact(damping_ratio=0.11, friction=0.37),
                     dt=DT, skin_ratio=0.001 / R, kernel_mode=args.mode, capacity=len(x),
                     chunk_steps=10**9)
    sim.add_balls(x, R)
    if args.order == "sorted":
        sim.sort_balls()
    sim.run(steps=WARMUP)
    steps = STEPS.get(args.n, 100) if args.subset is None else SUBSET_STEPS
    t0 = time.perf_counter()
    sim.run(steps=steps)
    wall = time.perf_counter() - t0
    print(json.dumps(dict(us_per_step=wall / steps * 1e6, Mps=args.n * steps / wall / 1e6,
                          contacts_per_particle=2 * sim.contact_count() / args.n,
                          rebuilds=sim.rebuilds)))


def run_worker(args, n, state, mode, threads, order, subset=None):
    """One of our cases in a fresh process; its figures as a dict."""
    cmd = [sys.executable, __file__, "--worker", "--data", args.data, "--n", str(n),
           "--state", state, "--mode", mode, "--threads", str(threads), "--order", order]
    if subset is not None:
        cmd += ["--subset", str(subset)]
    res = subprocess.run(cmd, capture_output=True, text=True)
    line = [l for l in res.stdout.splitlines() if l.startswith("{")]
    if res.returncode or not line:
        print(res.stderr[-2000:], file=sys.stderr)
        raise SystemExit(f"worker failed: {' '.join(cmd)}")
    r = json.loads(line[-1])
    return dict(us_per_step=r["us_per_step"], Mparticle_steps_per_s=r["Mps"],
                contacts_per_particle=r["contacts_per_particle"])


def commit():
    try:
        return subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                       text=True).strip()
    except Exception:
        return "unknown"


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            cpu = next(l.split(":", 1)[1].strip() for l in fh if l.startswith("model name"))
    except Exception:
        pass
    return f"{cpu}, {os.cpu_count()} cores"


def run_peers(args, work):
    """One pass of run_peers.sh (LIGGGHTS only, REPS=1) over --ns; its rows."""
    env = dict(os.environ, REPS="1", NS=" ".join(args.ns.split(",")), DO_YADE="0")
    os.makedirs(work, exist_ok=True)
    link = os.path.join(work, "data")          # reuse the beds already in --data
    if os.path.abspath(link) != os.path.abspath(args.data):
        if os.path.islink(link):
            os.unlink(link)
        if not os.path.exists(link):
            os.symlink(os.path.abspath(args.data), link)
    subprocess.run(["bash", PEERS, work], env=env, check=True)
    rows = []
    for line in open(os.path.join(work, "peers.tsv")):
        code, state, n, ranks, rep, us, mps, cpp = line.split("\t")
        if state in args.states.split(","):
            rows.append(dict(code=code, state=state, N=int(n), mode="mpi", threads=int(ranks),
                             order="own", us_per_step=float(us), Mparticle_steps_per_s=float(mps),
                             contacts_per_particle=float(cpp)))
    return rows


def best_round(table, keys):
    """Each case's (rows equal in ``keys``) fastest round."""
    return table.loc[table.groupby(keys)["us_per_step"].idxmin()].drop(columns="round")


def crossover(args):
    """Serial against threaded workers (2 threads) on small settled beds, alternating
    --rounds times; the best round per case and the speed-up."""
    import pandas as pd
    from taichi_crusher.io import write_csv
    rows = []
    for rnd in range(1, args.rounds + 1):
        for n in map(int, args.crossover.split(",")):
            for mode, threads in (("serial", 1), ("parallel", 2)):
                rows.append(dict(N=n, mode=mode, threads=threads, round=rnd,
                                 **run_worker(args, 2000, "settled", mode, threads, "sorted", n)))
                print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    best = best_round(table, ["N", "mode"])
    wide = best.pivot(index="N", columns="mode", values="us_per_step")
    best["speedup_threads_vs_serial"] = best["N"].map(wide["serial"] / wide["parallel"])
    best["rounds"] = args.rounds
    best["commit"] = commit()
    best["machine"] = machine()
    os.makedirs(args.out, exist_ok=True)
    write_csv(best, os.path.join(args.out, "throughput_crossover.csv"))
    print(best.to_string(index=False))


def ratios(best):
    """Per state and N: our best mode against LIGGGHTS, 1 thread vs 1 rank, 2 vs 2."""
    out = []
    ours = best[best.code == "taichi_crusher"]
    peer = best[best.code == "LIGGGHTS"]
    for (state, n), group in ours.groupby(["state", "N"]):
        for t in sorted(group.threads.unique()):
            mine = group[group.threads <= t].sort_values("Mparticle_steps_per_s").iloc[-1]
            theirs = peer[(peer.state == state) & (peer.N == n) & (peer.threads == t)]
            if len(theirs):
                lig = float(theirs.Mparticle_steps_per_s.iloc[0])
                out.append(dict(state=state, N=n, threads=t, ours_mode=mine["mode"],
                                ours_threads=int(mine.threads), ours_order=mine["order"],
                                ours_Mps=mine.Mparticle_steps_per_s, LIGGGHTS_Mps=lig,
                                ratio=mine.Mparticle_steps_per_s / lig))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--data", default="/work/peer_bench/data", help="folder of pos_*.txt files")
    p.add_argument("--ns", default="2000,20000", help="ball counts")
    p.add_argument("--states", default="settled,dilute")
    p.add_argument("--modes", default="serial,parallel")
    p.add_argument("--threads", default="1,2")
    p.add_argument("--orders", default="sorted", help="ball orders: sorted, file or both")
    p.add_argument("--peers", action="store_true", help="also run run_peers.sh in this run")
    p.add_argument("--rounds", type=int, default=1,
                   help="interleaved rounds (ours, then the peers); the table keeps each "
                        "case's best round (shared machines are noisy)")
    p.add_argument("--out", default=os.path.join(HERE, "out"))
    p.add_argument("--crossover", default=None,
                   help="ball counts (e.g. 100,300,1000): serial against threaded workers on the "
                        "lowest balls of the settled 2,000 bed, to throughput_crossover.csv")
    p.add_argument("--subset", type=int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--n", type=int)
    p.add_argument("--state")
    p.add_argument("--mode")
    p.add_argument("--order")
    args, _ = p.parse_known_args()
    if args.worker:
        args.threads = int(args.threads)
        return worker(args)
    import pandas as pd
    from taichi_crusher.io import write_csv
    if args.crossover:
        return crossover(args)
    rows = []
    for rnd in range(1, args.rounds + 1):
        for n in map(int, args.ns.split(",")):
            for state in args.states.split(","):
                for order in args.orders.split(","):
                    for mode in args.modes.split(","):
                        for threads in map(int, args.threads.split(",")):
                            if mode == "serial" and threads != 1:
                                continue
                            rows.append(dict(code="taichi_crusher", state=state, N=n, mode=mode,
                                             threads=threads, order=order, round=rnd,
                                             **run_worker(args, n, state, mode, threads, order)))
                            print(rows[-1], flush=True)
        if args.peers:
            rows += [dict(r, round=rnd) for r in run_peers(args, os.path.join(args.out, "peers"))]
    table = pd.DataFrame(rows)
    table["commit"] = commit()
    table["machine"] = machine()
    os.makedirs(args.out, exist_ok=True)
    write_csv(table, os.path.join(args.out, "throughput_rounds.csv"))
    keys = ["code", "state", "N", "mode", "threads", "order"]
    best = best_round(table, keys)
    best.insert(len(keys), "rounds", args.rounds)
    best = best.sort_values(["code", "N", "state", "order", "mode", "threads"],
                            ascending=[False, True, True, True, False, True])
    write_csv(best, os.path.join(args.out, "throughput.csv"))
    print(best.to_string(index=False))
    if args.peers:
        summary = pd.DataFrame(ratios(best))
        summary["commit"] = commit()
        summary["machine"] = machine()
        write_csv(summary, os.path.join(args.out, "throughput_ratios.csv"))
        print(summary.to_string(index=False))


if __name__ == "__main__":
    main()
