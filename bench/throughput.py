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

With --model hertz the same states run under Hertz-Mindlin (contact.py) at the
parameters HERTZ below, balls and walls of one material, and --peers runs LIGGGHTS
3.8 on bench/liggghts/in.bench_hertz (1 and 2 ranks, as run_peers.sh runs in.bench)
instead of run_peers.sh. Every case then also reports the state after its timed
steps, taken from its positions with one formula for both codes (bed_state):
ball-ball contacts per ball (overlap > 0), their mean overlap and mean normal spring
force 4/3 E* sqrt(R*) delta^1.5 (the dashpot part left out: it needs the half-step
velocities), and wall contacts per ball. Files: throughput_hertz_rounds.csv,
throughput_hertz.csv, throughput_hertz_ratios.csv and hertz_side_by_side.csv (per
state and N: ours against LIGGGHTS, throughput 1 v 1 and 2 v 2 and the state,
with the difference in %). LIGGGHTS runs its timed steps with 'pre no' (no setup
after the warm-up, as ours runs on; in.bench_hertz says why). With friction 0 the two
codes' settled beds are then bit-identical after the 2,010 steps (same positions to
the last digit): the normal law, the walls and the integration agree, and what
differs at friction 0.37 (< 1 % here) comes from the tangential laws (ours
incremental, capped on the spring force; LIGGGHTS's stored displacement, capped on
|F_n| with its dashpot, shear dashpot while sliding too). LIGGGHTS's own counter
(compute contact/atom/gran, contacts_per_particle) matches the count of overlaps > 0
at a run's setup but reads more during a run (4.07 against 3.91 here): compare
contacts_per_ball, counted from positions for both.

    python bench/throughput.py --model hertz --data /tmp/peer_bench/data --ns 2000 --peers --rounds 3 --out bench/results
"""
import argparse
import json
import math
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
# Hertz-Mindlin (--model hertz), balls and walls alike. E is chosen for the contact scale of
# the linear case at the settled bed's overlaps (mean 1.07e-10 m at N = 2,000, from kn =
# 7e8 N/m under gravity): with E* = E / (2 (1 - nu^2)) = 7.47e14 Pa the tangent stiffness
# S_n = 2 E* sqrt(R* delta) is 7.7e8 N/m at the mean overlap and the bed's spring forces sum
# to 0.99 x the linear ones, so the bed stays near equilibrium (it rearranges a little: 3.48
# contacts per ball at the start, 3.92 after the 2,010 steps). An E of rock (7e10 Pa) or of
# LIGGGHTS's default range (<= 1e9 Pa) gives S_n ~ 4e4 or 5e2 N/m there and the bed would
# fall by micrometres. This E is far above any real material (LIGGGHTS needs
# hard_particles yes). e and mu as the linear case (its damping ratio 0.11 gives e = 0.706).
HERTZ = dict(E=1.4e15, nu=0.25, e=0.706, mu=0.37)
# our critical_dt takes each contact's Hertz stiffness at no less than the overlap of an impact
# at this speed (m/s) (Contact.reference_speed, default 5 m/s, which would forbid dt = 2.8e-7 s
# at this E). At 1e-4 m/s the limit is that of the bed's own overlaps: 3.9e-7 s at the start of
# the settled bed, 4.0e-7 s at the end (critical_dt_*_s in the output), so dt = 2.8e-7 s is
# 0.7 of it; at 1 mm/s it would be 2.8e-7 s, at 1 cm/s 1.8e-7 s. The fastest ball ends at
# 3.5 mm/s (settled) and 5.5 mm/s (dilute: free fall, no contact) (max_speed_m_s).
HERTZ_SPEED = 1e-4
MPI = ["mpirun", "--allow-run-as-root", "--bind-to", "none"]     # as run_peers.sh
LIGGGHTS_HERTZ = os.path.join(HERE, "liggghts", "in.bench_hertz")


def hertz_beta(e):
    """Damping ratio of restitution e, -ln e / sqrt(ln^2 e + pi^2) (LIGGGHTS's betaeff)."""
    return -math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)


def bed_state(x, L):
    """The state of a bed of equal balls (radius R) in the box [0, L]^3 from its positions
    (n, 3), the same formulas for both codes: ball-ball contacts (centre distance < 2R) per
    ball, counted twice as the codes' counters do; their mean overlap (m); their mean normal
    spring force 4/3 E* sqrt(R*) delta^1.5 (N), R* = R/2; wall contacts per ball."""
    import numpy as np
    x = np.asarray(x, float)
    n = len(x)
    deltas = []
    for a in range(0, n, 1000):           # chunks of rows against the later balls
        d = np.linalg.norm(x[a:a + 1000, None, :] - x[None, :, :], axis=2)
        i, j = np.nonzero(d < 2 * R)
        keep = j > i + a
        deltas.append(2 * R - d[i[keep], j[keep]])
    delta = np.concatenate(deltas)
    estar = HERTZ["E"] / (2.0 * (1.0 - HERTZ["nu"] ** 2))
    force = 4.0 / 3.0 * estar * math.sqrt(R / 2) * delta ** 1.5
    walls = int(np.sum(x < R) + np.sum(x > L - R))
    return dict(contacts_per_ball=2 * len(delta) / n,
                mean_overlap_m=float(delta.mean()) if len(delta) else 0.0,
                mean_Fn_N=float(force.mean()) if len(delta) else 0.0,
                wall_contacts_per_ball=walls / n)


def bed_side(path):
    """The box side L (m) of a bed file (run_peers.sh's pos_N.txt / pos_settled_N.txt:
    a header '# L', then x y z per ball)."""
    with open(path) as fh:
        return float(fh.readline().strip("# \n"))


def load_bed(path):
    """A bed file's centres (n, 3) and box side L (bed_side)."""
    import numpy as np
    return np.loadtxt(path), bed_side(path)


def bench_sim(x, L, model="linear", mode="serial"):
    """The benchmark's scene with balls of radius R at x (n, 3) in the box [0, L]^3: the
    linear law at the pair stiffnesses KN_PAIR / KT_PAIR, or (model 'hertz') Hertz-Mindlin
    at HERTZ, balls and walls of one material; dt DT, a 1 mm skin, in file order."""
    from taichi_crusher import walls
    from taichi_crusher.simulation import Contact, Material, Simulation
    if model == "hertz":             # one material for balls and walls (HERTZ)
        from taichi_crusher.contact import hertz_moduli
        mat = Material(density=RHO, youngs_modulus=HERTZ["E"], poisson_ratio=HERTZ["nu"])
        kn_w, ks_w = hertz_moduli(HERTZ["E"], HERTZ["nu"])
        box = walls.box([0] * 3, [L] * 3, kn=kn_w, ks=ks_w, friction=HERTZ["mu"])
        contact = Contact(model="hertz_mindlin", damping_ratio=hertz_beta(HERTZ["e"]),
                          friction=HERTZ["mu"], reference_speed=HERTZ_SPEED)
    else:
        # per-ball stiffness twice the pair value: two equal springs in series give the pair value
        kn_ball = 2 * KN_PAIR
        mat = Material(density=RHO, youngs_modulus=kn_ball / (4 * R),
                       stiffness_ratio=KT_PAIR / KN_PAIR)
        box = walls.box([0] * 3, [L] * 3, kn=kn_ball, ks=2 * KT_PAIR)
        contact = Contact(damping_ratio=0.11, friction=0.37)
    sim = Simulation(domain=([-0.002] * 3, [L + 0.002] * 3), walls=box,
                     max_radius=R, material=mat, contact=contact,
                     dt=DT, skin_ratio=0.001 / R, kernel_mode=mode, capacity=len(x),
                     chunk_steps=10**9)
    sim.add_balls(x, R)
    return sim


def worker(args):
    import numpy as np
    from taichi_crusher import runtime
    runtime.init(threads=args.threads)
    name = "pos_settled_%d.txt" if args.state == "settled" else "pos_%d.txt"
    x, L = load_bed(os.path.join(args.data, name % (args.n if args.subset is None else 2000)))
    if args.subset is not None:      # the lowest balls of the 2,000 bed (a smaller bed)
        x = x[np.argsort(x[:, 2])[:args.subset]]
    sim = bench_sim(x, L, args.model, args.mode)
    if args.order == "sorted":
        sim.sort_balls()
    extra = {}
    if args.model == "hertz":        # the stability limit at the start (prime raises if dt > it)
        sim.prime()
        extra["critical_dt_start_s"] = sim.critical_dt()
    sim.run(steps=WARMUP)
    steps = STEPS.get(args.n, 100) if args.subset is None else SUBSET_STEPS
    t0 = time.perf_counter()
    sim.run(steps=steps)
    wall = time.perf_counter() - t0
    if args.model == "hertz":        # the state after the timed steps (not timed)
        extra["critical_dt_end_s"] = sim.critical_dt()
        b = sim.balls()
        extra["max_speed_m_s"] = float(np.sqrt(np.max(np.sum(b["v"] ** 2, axis=1))))
        extra.update(bed_state(b["x"], L))
        extra["engine_sha"] = engine_sha()
    print(json.dumps(dict(us_per_step=wall / steps * 1e6, Mps=args.n * steps / wall / 1e6,
                          contacts_per_particle=2 * sim.contact_count() / args.n,
                          rebuilds=sim.rebuilds, **extra)))


def run_worker(args, n, state, mode, threads, order, subset=None):
    """One of our cases in a fresh process; its figures as a dict."""
    cmd = [sys.executable, __file__, "--worker", "--data", args.data, "--n", str(n),
           "--state", state, "--mode", mode, "--threads", str(threads), "--order", order]
    if subset is not None:
        cmd += ["--subset", str(subset)]
    if args.model != "linear":
        cmd += ["--model", args.model]
    res = subprocess.run(cmd, capture_output=True, text=True)
    line = [l for l in res.stdout.splitlines() if l.startswith("{")]
    if res.returncode or not line:
        print(res.stderr[-2000:], file=sys.stderr)
        raise SystemExit(f"worker failed: {' '.join(cmd)}")
    r = json.loads(line[-1])
    out = dict(us_per_step=r["us_per_step"], Mparticle_steps_per_s=r["Mps"],
               contacts_per_particle=r["contacts_per_particle"])
    if args.model != "linear":       # critical dt and the state after the timed steps
        out.update({k: v for k, v in r.items() if k not in ("us_per_step", "Mps",
                                                            "contacts_per_particle")})
    return out


def commit():
    try:
        return subprocess.check_output(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                                       text=True).strip()
    except Exception:
        return "unknown"


def engine_sha():
    """Short SHA-1 of the taichi_crusher sources that this process imported (every .py
    file under the package, in path order): names the engine that ran when the working
    tree differs from the commit."""
    import glob
    import hashlib
    import taichi_crusher
    root = os.path.dirname(taichi_crusher.__file__)
    h = hashlib.sha1()
    for f in sorted(glob.glob(os.path.join(root, "**", "*.py"), recursive=True)):
        h.update(os.path.relpath(f, root).encode())
        with open(f, "rb") as fh:
            h.update(fh.read())
    return h.hexdigest()[:10]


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


def run_peers_hertz(args, work):
    """LIGGGHTS 3.8 under Hertz-Mindlin (bench/liggghts/in.bench_hertz) on the beds in
    --data, 1 and 2 ranks, as run_peers.sh runs in.bench (REPS=1, same warm-up and timed
    steps, loop time from the log); its rows, with the state after the timed steps from
    the atoms it dumps (bed_state)."""
    import numpy as np
    work = os.path.abspath(work)        # LIGGGHTS runs in it: absolute paths throughout
    os.makedirs(work, exist_ok=True)
    rows = []
    for n in map(int, args.ns.split(",")):
        steps = STEPS.get(n, 100)
        for ranks in (1, 2):
            for state in ("dilute", "settled"):
                if state not in args.states.split(","):
                    continue
                data = os.path.join(os.path.abspath(args.data),
                                    f"data_settled_{n}.lmp" if state == "settled" else f"data_{n}.lmp")
                dump = os.path.join(work, f"hertz_{state}_{n}_np{ranks}.dump")
                cmd = (["liggghts"] if ranks == 1 else MPI + ["-np", str(ranks), "liggghts"])
                cmd += ["-in", LIGGGHTS_HERTZ, "-log", "none"]
                for k, v in dict(DATA=data, STEPS=steps, SKIN=0.001, E=HERTZ["E"], NU=HERTZ["nu"],
                                 REST=HERTZ["e"], MU=HERTZ["mu"], OUT=dump).items():
                    cmd += ["-var", k, str(v)]
                res = subprocess.run(cmd, cwd=work, capture_output=True, text=True)
                log = res.stdout.splitlines()
                with open(os.path.join(work, f"lig_hertz_{state}_{n}_np{ranks}.out"), "w") as fh:
                    fh.write(res.stdout + res.stderr)
                loops = [k for k, l in enumerate(log) if l.startswith("Loop time of")]
                if res.returncode or not loops:
                    print(res.stdout[-3000:], res.stderr[-2000:], file=sys.stderr)
                    raise SystemExit(f"LIGGGHTS failed: {' '.join(cmd)}")
                loop = float(log[loops[-1]].split()[3])
                ncont = float(log[loops[-1] - 1].split()[4])     # c_ncont of the last thermo line
                with open(data) as fh:
                    L = next(float(l.split()[1]) for l in fh if l.rstrip().endswith("xhi"))
                atoms = np.loadtxt(dump, skiprows=9)
                x = atoms[np.argsort(atoms[:, 0])][:, 1:4]
                rows.append(dict(code="LIGGGHTS", state=state, N=n, mode="mpi", threads=ranks,
                                 order="own", us_per_step=loop / steps * 1e6,
                                 Mparticle_steps_per_s=n * steps / loop / 1e6,
                                 contacts_per_particle=ncont / n, **bed_state(x, L)))
                print(rows[-1], flush=True)
    return rows


def side_by_side(best):
    """Per state and N, ours against LIGGGHTS in long form (quantity, ours, LIGGGHTS,
    difference in % of LIGGGHTS's): throughput with our best mode at up to T threads
    against T ranks (T = 1, 2), and the state after the timed steps (our serial run
    against LIGGGHTS on 1 rank, both from the same positions)."""
    out = []
    for r in ratios(best):
        out.append(dict(state=r["state"], N=r["N"], quantity=f"Mparticle_steps_per_s_{r['threads']}v"
                        f"{r['threads']}", ours=r["ours_Mps"], LIGGGHTS=r["LIGGGHTS_Mps"],
                        note=f"ours {r['ours_mode']} x{r['ours_threads']} {r['ours_order']}"))
    ours = best[(best.code == "taichi_crusher") & (best["mode"] == "serial")]
    peer = best[(best.code == "LIGGGHTS") & (best.threads == 1)]
    for _, mine in ours.iterrows():
        theirs = peer[(peer.state == mine.state) & (peer.N == mine.N)]
        if not len(theirs):
            continue
        theirs = theirs.iloc[0]
        for q, note in (("contacts_per_ball", "overlap > 0, from positions"),
                        ("contacts_per_particle", "each code's own counter"),
                        ("mean_overlap_m", "ball-ball contacts, from positions"),
                        ("mean_Fn_N", "spring part 4/3 E* sqrt(R*) delta^1.5, from positions"),
                        ("wall_contacts_per_ball", "from positions")):
            out.append(dict(state=mine.state, N=mine.N, quantity=q, ours=mine[q],
                            LIGGGHTS=theirs[q], note=note))
    for r in out:
        r["diff_pct"] = 100.0 * (r["ours"] / r["LIGGGHTS"] - 1.0) if r["LIGGGHTS"] else \
            (0.0 if r["ours"] == 0 else math.inf)
    return out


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
    p.add_argument("--peers", action="store_true", help="also run run_peers.sh in this run "
                   "(--model hertz: LIGGGHTS on bench/liggghts/in.bench_hertz)")
    p.add_argument("--model", default="linear", choices=("linear", "hertz"),
                   help="contact law: the linear case (default) or Hertz-Mindlin at HERTZ")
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
        if args.peers and args.model == "hertz":
            rows += [dict(r, round=rnd)
                     for r in run_peers_hertz(args, os.path.join(args.out, "peers", "hertz"))]
        elif args.peers:
            rows += [dict(r, round=rnd) for r in run_peers(args, os.path.join(args.out, "peers"))]
    tag = "" if args.model == "linear" else "_" + args.model
    table = pd.DataFrame(rows)
    table["commit"] = commit()
    table["machine"] = machine()
    os.makedirs(args.out, exist_ok=True)
    write_csv(table, os.path.join(args.out, f"throughput{tag}_rounds.csv"))
    keys = ["code", "state", "N", "mode", "threads", "order"]
    best = best_round(table, keys)
    best.insert(len(keys), "rounds", args.rounds)
    best = best.sort_values(["code", "N", "state", "order", "mode", "threads"],
                            ascending=[False, True, True, True, False, True])
    write_csv(best, os.path.join(args.out, f"throughput{tag}.csv"))
    print(best.to_string(index=False))
    if args.peers:
        summary = pd.DataFrame(ratios(best))
        summary["commit"] = commit()
        summary["machine"] = machine()
        write_csv(summary, os.path.join(args.out, f"throughput{tag}_ratios.csv"))
        print(summary.to_string(index=False))
    if args.peers and args.model == "hertz":
        sbs = pd.DataFrame(side_by_side(best))
        sbs["rounds"] = args.rounds
        sbs["engine_sha"] = ",".join(sorted(set(table["engine_sha"].dropna())))
        sbs["commit"] = commit()
        sbs["machine"] = machine()
        write_csv(sbs, os.path.join(args.out, "hertz_side_by_side.csv"))
        with pd.option_context("display.width", 200, "display.max_colwidth", 60):
            print(sbs.drop(columns=["commit", "machine", "engine_sha"]).to_string(index=False))
        print("engine (taichi_crusher sources):", sbs["engine_sha"].iloc[0])


if __name__ == "__main__":
    main()
