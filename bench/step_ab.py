"""One engine's step on a benchmark-sized lattice bed, for A/B runs of two checkouts.

Loads WORKDIR/data/pos_settled_N.txt (a header '# L', then x y z per ball: the
benchmark case's box, ../shared/bench/README.md; without LIGGGHTS's settled
files, a simple cubic lattice at 0.9999 of contact spacing in that format stands
in), builds the benchmark's scene (R = 5 mm, pair kn 7e8 N/m, kt 2e8 N/m,
friction 0.37, dt 2.8e-7 s, 1 mm skin), sorts the balls, steps 50 steps, then
times 2,000 (N <= 2,000) or 300 steps and prints one JSON line: CPU and wall
microseconds per step. Run it from each checkout's root, alternating, e.g.

    for v in /path/old /path/new; do (cd $v && python /path/new/bench/step_ab.py 2000 serial 1); done

(the restructure of issue 15 was measured this way: bench/results/restructure_ab.csv).
"""
import json, os, sys, time
import numpy as np
sys.path.insert(0, '.')
from taichi_crusher import runtime, walls
from taichi_crusher.simulation import Contact, Material, Simulation
n, mode, threads = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
runtime.init(threads=threads)
R, RHO, DT, KN, KT = 0.005, 2650.0, 2.8e-7, 7e8, 2e8
path = os.path.join(os.environ.get("BENCH_DATA", "/work/peer_bench/data"), f"pos_settled_{n}.txt")
L = float(open(path).readline().strip("# \n"))
x = np.loadtxt(path)
mat = Material(density=RHO, youngs_modulus=2 * KN / (4 * R), stiffness_ratio=KT / KN)
sim = Simulation(domain=([-0.002] * 3, [L + 0.002] * 3), walls=walls.box([0] * 3, [L] * 3, kn=2 * KN, ks=2 * KT),
                 max_radius=R, material=mat, contact=Contact(damping_ratio=0.11, friction=0.37),
                 dt=DT, skin_ratio=0.001 / R, kernel_mode=mode, capacity=len(x), chunk_steps=10**9)
sim.add_balls(x, R)
sim.sort_balls()
sim.run(steps=50)
steps = 2000 if n <= 2000 else 300
c0, w0 = time.process_time(), time.perf_counter()
sim.run(steps=steps)
cpu, wall = time.process_time() - c0, time.perf_counter() - w0
# sim.engine.contact_count: older checkouts lack Simulation.contact_count
print(json.dumps(dict(n=n, mode=mode, threads=threads, cpu_us_per_step=cpu / steps * 1e6,
                      wall_us_per_step=wall / steps * 1e6, contacts=2 * int(sim.engine.contact_count()) / n)))
