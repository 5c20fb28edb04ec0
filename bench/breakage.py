"""Breakage benchmark (issue 4): the paper case with breakage, and the 50,000-ball bed.

--crusher: the paper's case (200 balls of 14-28 mm, CSS 15 mm, 300 rpm, triple
split, Table 4 strengths) once per relaxation method given (--relaxations),
at the Young's modulus given (--youngs-gpa; the paper's is 70). For each:
wall time, steps, breakage events, freezes, freeze cycles, the share of wall
time spent in freezes, freezes that ended unrelaxed, stop reason, mass balance.
A run that fails is recorded with its error, not hidden.

--bed: taichi_crusher.bed with --bed-balls balls crushed until it holds more
than --bed-target balls: events, balls, mass error, wall time.

--energy: the energy each relaxation method injects when one ball breaks in
a packing (taichi_crusher.bed.relaxation_energy: conservative scene, so the
change of total energy is the split's), at E = 1 and 70 GPa, grow at three
speeds: injected energy, the kinetic energy left, and the scale of the parent's
strain energy at failure between platens.

Prints each row and writes breakage_crusher.csv / breakage_bed.csv /
relaxation_energy.csv into --out.

    python bench/breakage.py --crusher --youngs-gpa 1 --relaxations grow freeze --out bench/results
    python bench/breakage.py --bed --out bench/results
    python bench/breakage.py --energy --out bench/results
"""
import argparse
import os
import subprocess
import time

import pandas as pd

from taichi_crusher import bed, breakage, relax
from taichi_crusher import config as cfg
from taichi_crusher import crusher
from taichi_crusher.io import write_csv


def commit():
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True, cwd=os.path.dirname(os.path.abspath(__file__))).stdout.strip() \
        or os.environ.get("BENCH_COMMIT", "")


def timed_freeze():
    """Wrap relax.freeze to add up its wall time; returns (restore, totals)."""
    totals = {"s": 0.0}
    original = relax.freeze

    def wrapper(*a, **kw):
        t0 = time.perf_counter()
        try:
            return original(*a, **kw)
        finally:
            totals["s"] += time.perf_counter() - t0
    relax.freeze = wrapper
    return (lambda: setattr(relax, "freeze", original)), totals


def crusher_case(relaxation, youngs_gpa, out, time_s):
    conf = cfg.build(cfg.CrusherConfig, {
        "material": {"youngs_modulus_gpa": youngs_gpa},
        "breakage": {"relaxation": relaxation}, "settle": {"max_time_s": 0.3},
        "stop": {"time_s": time_s, "stall_s": 0.5}, "output": {"every_s": 0.02}})
    restore, freeze_time = timed_freeze()
    t0 = time.perf_counter()
    try:
        s = crusher.run(conf, os.path.join(out, f"breakage_run_{relaxation}_{youngs_gpa}gpa"),
                        progress=lambda m: None)
        error = ""
    except Exception as exc:                              # recorded, not hidden
        path = os.path.join(out, f"breakage_run_{relaxation}_{youngs_gpa}gpa", "summary.csv")
        s = pd.read_csv(path).iloc[0].to_dict() if os.path.exists(path) else {}
        error = str(exc)
    finally:
        restore()
    wall = time.perf_counter() - t0
    return dict(relaxation=relaxation, youngs_modulus_gpa=youngs_gpa, wall_s=wall,
                stop_reason=s.get("stop_reason", "error"), error=error,
                simulated_s=s.get("simulated_time_s"), steps=s.get("steps"),
                breakage_events=s.get("breakage_events"), freezes=s.get("freezes"),
                freeze_cycles=s.get("freeze_cycles"),
                freezes_unrelaxed=s.get("freezes_unrelaxed"),
                freeze_wall_share=freeze_time["s"] / wall,
                mass_balance_error=s.get("mass_balance_error"), P50_mm=s.get("P50_mm"),
                P80_mm=s.get("P80_mm"), final_dt_s=s.get("dt_s"), commit=commit(),
                machine=f"{os.cpu_count()} cores")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--crusher", action="store_true")
    p.add_argument("--bed", action="store_true")
    p.add_argument("--energy", action="store_true")
    p.add_argument("--relaxations", nargs="+", default=["grow", "freeze"],
                   choices=breakage.RELAXATIONS)
    p.add_argument("--youngs-gpa", type=float, default=1.0)
    p.add_argument("--time-s", type=float, default=3.0, help="mantle time limit")
    p.add_argument("--bed-balls", type=int, default=12000)
    p.add_argument("--bed-target", type=int, default=50_000)
    p.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "out"))
    args = p.parse_args()
    if args.crusher:
        rows = []
        for relaxation in args.relaxations:
            rows.append(crusher_case(relaxation, args.youngs_gpa, args.out, args.time_s))
            print(rows[-1], flush=True)
        write_csv(pd.DataFrame(rows), os.path.join(args.out, "breakage_crusher.csv"))
    if args.energy:
        rows = []
        for youngs in (1e9, 70e9):
            for relaxation, speed in (("none", 0.5), ("freeze", 0.5), ("grow", 0.25),
                                      ("grow", 0.5), ("grow", 1.0)):
                t0 = time.perf_counter()
                r = bed.relaxation_energy(relaxation, youngs_modulus=youngs, grow_speed=speed)
                r.update(grow_speed_m_s=speed if relaxation == "grow" else None,
                         injected_over_reference=r["injected_j"] / r["reference_j"],
                         wall_time_s=time.perf_counter() - t0, commit=commit())
                print(r, flush=True)
                rows.append(r)
        os.makedirs(args.out, exist_ok=True)
        write_csv(pd.DataFrame(rows), os.path.join(args.out, "relaxation_energy.csv"))
    if args.bed:
        r = bed.crush_bed(n=args.bed_balls, box=0.3, max_balls=args.bed_target,
                          platen_speed=2.0, d_min=0.004, solids=0.3, max_strain=0.9,
                          report_every=0.002, progress=lambda m: print(m, flush=True))
        r.update(commit=commit(), machine=f"{os.cpu_count()} cores")
        print(r)
        write_csv(pd.DataFrame([r]), os.path.join(args.out, "breakage_bed.csv"))


if __name__ == "__main__":
    main()
