"""Where the time of a crusher run goes (issue 7).

Runs a config (default configs/quick.yaml: the paper case at E = 1 GPa) once
short to compile the kernels, then once in full with timers around the parts of
a run, in CPU time of this process (time.process_time: less sensitive than wall
time to other jobs on a shared machine). Each part's time is exclusive (a
kernel launched from the breakage pass counts as a kernel):

  stepping kernels   Engine.advance_serial / advance_threads / advance_parallel (prime and complete
                     a step through them)
  energies           Engine.energies (the time series' kinetic energy)
  breakage pass      Breaker.__call__ on the host (axes, fragments, event log)
  freeze             relax.freeze on the host (its cycles are stepping kernels)
  store round trips  ParticleStore.to_numpy / from_numpy (fields <-> numpy)
  setup              scene.build (geometry, feed placement, fields)
  feed top-ups       feed.top_up (choke-fed runs: placing new balls in the feed bin)
  writing tables     io.write_csv / write_yaml
  other host         the rest: the run loop, output rows, checks

Prints the table with the stepping kernels' microseconds per step and writes a
CSV row per part (with --label, commit and machine) to --out. To compare two
commits side by side, run it once per checkout with PYTHONPATH pointing at each
(bench/results/profile.csv holds such a pair).

    python bench/profile.py --label after --out bench/results/profile.csv
    python bench/profile.py --kernel-mode parallel --threads 2 --time-s 0.3 --label parallel2

Kernel mode and threads are process settings here, so compare modes in
separate invocations, one after another on a quiet machine; with 2 threads,
CPU time counts both, so compare wall_s there.
"""
import argparse
import dataclasses
import os
import subprocess
import time

import pandas as pd

import taichi_crusher
from taichi_crusher import breakage, crusher, engine, feed, io, relax, scene, state
from taichi_crusher import config as cfg

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (owner, attribute) wrapped in place, and kernel methods wrapped on each engine
HOST_PARTS = {
    "breakage pass": [(breakage.Breaker, "__call__")],
    "freeze": [(relax, "freeze")],
    "store round trips": [(state.ParticleStore, "to_numpy"), (state.ParticleStore, "from_numpy")],
    "setup": [(scene, "build")],
    "feed top-ups": [(feed, "top_up")],
    "writing tables": [(io, "write_csv"), (io, "write_yaml")],
}
KERNEL_PARTS = {"stepping kernels": ["advance_serial", "advance_threads", "advance_parallel"],
                "energies": ["energies"]}
PARTS = [*KERNEL_PARTS, *HOST_PARTS]


class Timers:
    """Exclusive CPU time per part: nested timed calls are subtracted from their caller."""

    def __init__(self):
        self.total = {part: 0.0 for part in PARTS}
        self.calls = {part: 0 for part in PARTS}
        self.stack = []
        self.saved = []
        self.engines = []

    def install(self):
        for part, targets in HOST_PARTS.items():
            for owner, name in targets:
                original = owner.__dict__[name]
                self.saved.append((owner, name, original))
                setattr(owner, name, self.wrap(part, original))
        # kernels are bound to each engine (a Taichi kernel method cannot be
        # called unbound): wrap them on every engine the pool hands out
        acquire = engine.acquire

        def acquire_timed(*args, **kwargs):
            e = acquire(*args, **kwargs)
            if not getattr(e, "_timed", False):
                for part, names in KERNEL_PARTS.items():
                    for name in names:
                        setattr(e, name, self.wrap(part, getattr(e, name)))
                e._timed = True
                self.engines.append(e)
            return e
        self.saved.append((engine, "acquire", acquire))
        engine.acquire = acquire_timed

    def remove(self):
        for owner, name, original in reversed(self.saved):
            setattr(owner, name, original)
        for e in self.engines:
            for names in KERNEL_PARTS.values():
                for name in names:
                    delattr(e, name)
            e._timed = False
        self.saved, self.engines = [], []

    def wrap(self, part, fn):
        timers = self

        def timed(*args, **kwargs):
            t0 = time.process_time()
            timers.stack.append(0.0)
            try:
                return fn(*args, **kwargs)
            finally:
                inner = timers.stack.pop()
                spent = time.process_time() - t0
                timers.total[part] += spent - inner
                timers.calls[part] += 1
                if timers.stack:
                    timers.stack[-1] += spent
        return timed


def commit():
    out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                         cwd=os.path.dirname(os.path.abspath(taichi_crusher.__file__)))
    return out.stdout.strip()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--config", default=os.path.join(ROOT, "configs", "quick.yaml"))
    p.add_argument("--label", default="")
    p.add_argument("--kernel-mode", choices=("auto", "serial", "parallel"), default=None)
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--time-s", type=float, default=None, help="mantle time limit (stop.time_s)")
    p.add_argument("--settle-s", type=float, default=None, help="settling limit (settle.max_time_s)")
    p.add_argument("--out", default=os.path.join(ROOT, "bench", "out", "profile.csv"))
    p.add_argument("--scratch", default=os.path.join(ROOT, "bench", "out", "profile_run"))
    args = p.parse_args()
    conf = cfg.load_run_config(args.config)
    numerics = {k: v for k, v in (("kernel_mode", args.kernel_mode), ("threads", args.threads))
                if v is not None}
    conf = dataclasses.replace(conf, numerics=dataclasses.replace(conf.numerics, **numerics))
    if args.time_s is not None:
        conf = dataclasses.replace(conf, stop=dataclasses.replace(conf.stop, time_s=args.time_s))
    if args.settle_s is not None:
        conf = dataclasses.replace(conf, settle=dataclasses.replace(conf.settle,
                                                                    max_time_s=args.settle_s))
    warm = dataclasses.replace(conf, stop=dataclasses.replace(conf.stop, time_s=0.05),
                               settle=dataclasses.replace(conf.settle, max_time_s=0.02))
    t0 = time.process_time()
    crusher.run(warm, args.scratch, progress=lambda s: None)
    warm_cpu = time.process_time() - t0
    timers = Timers()
    timers.install()
    t0, w0 = time.process_time(), time.perf_counter()
    try:
        summary = crusher.run(conf, args.scratch, progress=lambda s: None)
    finally:
        timers.remove()
    total, wall = time.process_time() - t0, time.perf_counter() - w0
    rows = [dict(part=part, cpu_s=timers.total[part], calls=timers.calls[part])
            for part in PARTS]
    rows.append(dict(part="other host", cpu_s=total - sum(timers.total.values()), calls=0))
    table = pd.DataFrame(rows)
    table["share_pct"] = 100 * table["cpu_s"] / total
    table["us_per_step"] = 1e6 * table["cpu_s"] / summary["steps"]
    table.insert(0, "label", args.label)
    for key, value in dict(config=os.path.relpath(args.config, ROOT),
                           kernel_mode=conf.numerics.kernel_mode, threads=conf.numerics.threads,
                           stop_time_s=conf.stop.time_s, total_cpu_s=total,
                           wall_s=wall, steps=summary["steps"],
                           breakage_events=summary["breakage_events"],
                           warmup_cpu_s=warm_cpu, commit=commit(),
                           machine=f"{os.cpu_count()} cores").items():
        table[key] = value
    print(table[["label", "part", "cpu_s", "share_pct", "us_per_step", "calls"]]
          .to_string(index=False))
    print(f"total {total:.1f} s CPU ({wall:.1f} s wall), {summary['steps']} steps, "
          f"{summary['breakage_events']} events; warm-up (compiling) {warm_cpu:.1f} s CPU")
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    if os.path.exists(args.out):
        table = pd.concat([pd.read_csv(args.out), table], ignore_index=True)
    io.write_csv(table, args.out)


if __name__ == "__main__":
    main()
