"""One engine's step on a benchmark-sized bed, for A/B runs of two or more checkouts.

Loads DATA/pos_settled_N.txt (a header '# L', then x y z per ball: the benchmark
case's box, ../shared/bench/README.md, as ../shared/bench/peers/run_peers.sh writes
it), builds the benchmark's scene (R = 5 mm, pair kn 7e8 N/m, kt 2e8 N/m, friction
0.37, dt 2.8e-7 s, 1 mm skin; or with --model hertz the Hertz-Mindlin case of
bench/throughput.py), sorts the balls and steps 50 steps.

Worker (one engine, the package found on sys.path from the current directory):

    python bench/step_ab.py N MODE THREADS

times 2,000 (N <= 2,000) or 300 steps and prints one JSON line: CPU and wall
microseconds per step (the restructure of issue 15 was measured so, from each
checkout's root in turn: bench/results/restructure_ab.csv).

Driver (several packages, alternated, side by side in one run):

    python bench/step_ab.py --package main=. --package arith=/tmp/arith \\
        --ns 2000,20000 --rounds 3 --out bench/results

runs, for each round, each N and each package in turn, one worker process whose
PYTHONPATH is the package's checkout (NAME=DIR, optionally NAME=DIR:VAR=VALUE,... for
environment switches). A worker times --blocks blocks of --ball-steps ball-steps each
in CPU time (time.process_time) and keeps the fastest block, so that another job on
the machine inflates only some blocks; it also digests the balls' positions and
velocities after its last block (SHA-1 of the float64 bytes), so two packages whose
digests agree stepped the bed bit for bit alike. Writes step_ab_rounds.csv (every
worker) and step_ab.csv (per package and N: the fastest of the rounds, its ratio to
the first package's, whether the digest is the first package's), and prints the table.
"""
import argparse
import csv
import hashlib
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def scene(n, mode, data, model="linear"):
    """The benchmark's bed of n balls (settled positions) as a Simulation
    (throughput.bench_sim), sorted, 50 steps in."""
    sys.path.insert(0, HERE)
    from throughput import bench_sim, load_bed
    sim = bench_sim(*load_bed(os.path.join(data, f"pos_settled_{n}.txt")), model, mode)
    sim.sort_balls()
    sim.run(steps=50)
    return sim


def legacy_worker(argv):
    """python bench/step_ab.py N MODE THREADS: the one-shot timing of issue 15."""
    sys.path.insert(0, '.')
    from taichi_crusher import runtime
    n, mode, threads = int(argv[0]), argv[1], int(argv[2])
    runtime.init(threads=threads)
    sim = scene(n, mode, os.environ.get("BENCH_DATA", "/work/peer_bench/data"))
    steps = 2000 if n <= 2000 else 300
    c0, w0 = time.process_time(), time.perf_counter()
    sim.run(steps=steps)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    # sim.engine.contact_count: older checkouts lack Simulation.contact_count
    print(json.dumps(dict(n=n, mode=mode, threads=threads, cpu_us_per_step=cpu / steps * 1e6,
                          wall_us_per_step=wall / steps * 1e6,
                          contacts=2 * int(sim.engine.contact_count()) / n)))


def block_worker(args):
    """The fastest of --blocks timed blocks, CPU ns per ball-step, and the state's digest."""
    from taichi_crusher import runtime
    runtime.init(threads=1)
    sim = scene(args.n, "serial", args.data, args.model)
    steps = max(1, int(args.ball_steps / args.n))
    best = float("inf")
    for _ in range(args.blocks):
        c0 = time.process_time()
        sim.run(steps=steps)
        best = min(best, (time.process_time() - c0) / (steps * args.n) * 1e9)
    b = sim.balls()
    digest = hashlib.sha1(b["x"].astype("<f8").tobytes() + b["v"].astype("<f8").tobytes())
    import taichi_crusher
    print(json.dumps(dict(ns_per_ball_step=best, steps=50 + steps * args.blocks,
                          digest=digest.hexdigest()[:12], package=taichi_crusher.__file__)))


def package(spec):
    """NAME=DIR[:VAR=VALUE,...] -> (name, absolute dir, {VAR: VALUE})."""
    name, _, rest = spec.partition("=")
    path, _, env = rest.partition(":")
    if not name or not path:
        raise argparse.ArgumentTypeError(f"--package wants NAME=DIR[:VAR=VALUE,...], got {spec!r}")
    if not os.path.isdir(os.path.join(path, "taichi_crusher")):
        raise argparse.ArgumentTypeError(f"--package {name}: {path} holds no taichi_crusher/")
    extra = dict(kv.split("=", 1) for kv in env.split(",") if kv)
    return name, os.path.abspath(path), extra


def commit_of(path):
    try:
        sha = subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], cwd=path,
                                      text=True, stderr=subprocess.DEVNULL).strip()
        dirty = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", "taichi_crusher"],
                               cwd=path).returncode
        return sha + ("+diff" if dirty else "")
    except Exception:
        return "unknown"


def summarise(rows, names, machine=""):
    """Per N and package (in the order of ``names``, the first the reference): the
    fastest round, its speed-up over the first package's fastest, and whether every
    round ended in the first package's state (its first round's digest)."""
    best = []
    for n in sorted({r["N"] for r in rows}):
        of_n = [r for r in rows if r["N"] == n]
        ref = [r for r in of_n if r["package"] == names[0]]
        base = min(r["ns_per_ball_step"] for r in ref)
        for name in names:
            mine = [r for r in of_n if r["package"] == name]
            t = min(r["ns_per_ball_step"] for r in mine)
            best.append(dict(package=name, commit=mine[0]["commit"], env=mine[0]["env"], N=n,
                             model=mine[0]["model"], best_ns_per_ball_step=t,
                             rounds_ns=" ".join(str(r["ns_per_ball_step"]) for r in mine),
                             speedup_vs_first=round(base / t, 3),
                             same_state_as_first=all(r["digest"] == ref[0]["digest"]
                                                     for r in mine),
                             machine=machine))
    return best


def drive(args):
    sys.path.insert(0, HERE)
    from throughput import machine
    ns = [int(v) for v in args.ns.split(",")]
    rows = []
    for rnd in range(1, args.rounds + 1):
        for n in ns:
            for name, path, extra in args.package:
                env = dict(os.environ, PYTHONPATH=path, **extra)
                cmd = [sys.executable, os.path.abspath(__file__), "--block-worker", "--n", str(n),
                       "--data", os.path.abspath(args.data), "--model", args.model, "--blocks", str(args.blocks),
                       "--ball-steps", str(args.ball_steps)]
                res = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd="/")
                line = [l for l in res.stdout.splitlines() if l.startswith("{")]
                if res.returncode or not line:
                    sys.exit(f"worker for {name} (N = {n}) failed:\n{res.stderr[-2000:]}")
                r = json.loads(line[-1])
                if not r["package"].startswith(path + os.sep):
                    sys.exit(f"worker for {name} imported {r['package']}, not the one in {path}")
                rows.append(dict(round=rnd, package=name, commit=commit_of(path),
                                 env=" ".join(f"{k}={v}" for k, v in extra.items()), N=n,
                                 model=args.model, ns_per_ball_step=round(r["ns_per_ball_step"], 2),
                                 steps=r["steps"], digest=r["digest"]))
                print(f"round {rnd} N {n:6d} {name:12s} {r['ns_per_ball_step']:8.1f} ns "
                      f"per ball-step  {r['digest']}", flush=True)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "step_ab_rounds.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    best = summarise(rows, [name for name, _, _ in args.package], machine())
    with open(os.path.join(args.out, "step_ab.csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(best[0]))
        w.writeheader()
        w.writerows(best)
    print(f"\n{'package':12s} {'N':>6s} {'best ns':>8s} {'x first':>8s}  same state")
    for b in best:
        print(f"{b['package']:12s} {b['N']:6d} {b['best_ns_per_ball_step']:8.1f} "
              f"{b['speedup_vs_first']:8.3f}  {b['same_state_as_first']}")


def main():
    if len(sys.argv) == 4 and sys.argv[1].isdigit():
        return legacy_worker(sys.argv[1:])
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--package", action="append", type=package, default=[],
                   help="NAME=DIR[:VAR=VALUE,...]; the first is the reference")
    p.add_argument("--data", default="/work/peer_bench/data", help="folder of pos_settled_N.txt")
    p.add_argument("--ns", default="2000,20000")
    p.add_argument("--model", default="linear", choices=("linear", "hertz"))
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--blocks", type=int, default=5)
    p.add_argument("--ball-steps", type=float, default=4e6, help="ball-steps per timed block")
    p.add_argument("--out", default=os.path.join(HERE, "out"))
    p.add_argument("--block-worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--n", type=int, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.block_worker:
        return block_worker(args)
    if not args.package:
        p.error("give at least one --package NAME=DIR")
    for n in args.ns.split(","):
        path = os.path.join(args.data, f"pos_settled_{int(n)}.txt")
        if not os.path.exists(path):
            p.error(f"no bed {path}: make the beds with ../shared/bench/peers/run_peers.sh")
    drive(args)


if __name__ == "__main__":
    main()
