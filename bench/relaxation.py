"""Fragment relaxation methods judged by measurement (issue 13, docs/breakage.md).

For one base case (configs/paper.yaml, or it with --set overrides such as the
fast preset's E and dt), each method runs over the same replicate seeds through
the sweep runner (so it resumes): 'grow' at its growth speed halved, as set and
doubled; 'expand', 'inscribed' and 'memory' (no knob). Per method: the product's
P50, P80, % passing 8 and 5.6 mm, the smallest product ball, the breakage
events, the mantle's work per event (J) and the share of the product's mass that left
with a contact diameter below 0.95 of its size (mean and range over seeds), CPU time per case, and the energy one
breakage injects into a packing at the base stiffness (bed.relaxation_energy:
a conservative bed, so the change of total energy is what the split and its
relaxation add) against the parent's strain energy at failure. A knob matters
when halving or doubling it moves a statistic by more than the seed range.

    python bench/relaxation.py --out results/relaxation/paper --jobs 2
    python bench/relaxation.py --out results/relaxation/fast \\
        --set material.youngs_modulus_gpa=5 numerics.dt_safety=0.5

Writes relaxation.csv, energy.csv and a README generated from them into --out.
"""
import argparse
import os
import time

import numpy as np
import pandas as pd
import yaml

from taichi_crusher import bed, psd as stats, sweep
from taichi_crusher.io import write_csv, write_text
from throughput import commit as this_commit
from throughput import machine

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
GROW_SPEED = 0.5
METHODS = {
    "grow_0.25": {"breakage.relaxation": "grow", "breakage.grow_speed_m_s": GROW_SPEED / 2},
    "grow_0.5": {"breakage.relaxation": "grow", "breakage.grow_speed_m_s": GROW_SPEED},
    "grow_1.0": {"breakage.relaxation": "grow", "breakage.grow_speed_m_s": GROW_SPEED * 2},
    "expand": {"breakage.relaxation": "expand"},
    "inscribed": {"breakage.relaxation": "inscribed"},
    "freeze": {"breakage.relaxation": "freeze"},
    "memory": {"breakage.relaxation": "memory"},
}


def value(text):
    return yaml.safe_load(text)


def run_method(name, base_set, seeds, out, jobs):
    path = os.path.join(out, f"{name}.sweep.yaml")
    spec = {"base": os.path.relpath(os.path.join(ROOT, "configs", "paper.yaml"), out),
            "seeds": list(seeds), "set": {**base_set, **METHODS[name]}}
    os.makedirs(out, exist_ok=True)
    with open(path, "w") as fh:
        yaml.safe_dump(spec, fh, sort_keys=False)
    sweep.run(sweep.Sweep(path), os.path.join(out, name), jobs=jobs, resume=True, progress=False)


def load_summary(out, name):
    """The method's sweep summary; for a sweep stopped before its end (no summary.csv),
    the summaries of the cases that finished (seed from each case's config), else None."""
    folder = os.path.join(out, name)
    path = os.path.join(folder, "summary.csv")
    if os.path.exists(path):
        return pd.read_csv(path)
    rows = []
    for case in sorted(os.listdir(os.path.join(folder, "cases"))
                       if os.path.isdir(os.path.join(folder, "cases")) else []):
        one = os.path.join(folder, "cases", case, "summary.csv")
        if os.path.exists(one):
            with open(os.path.join(folder, "cases", case, "config_resolved.yaml")) as fh:
                seed = yaml.safe_load(fh)["feed"]["seed"]
            rows.append(pd.read_csv(one).assign(case=case, seed=seed))
    return pd.concat(rows, ignore_index=True) if rows else None


def per_case(out, name):
    """One row per finished case: the summary's statistics and the fines from product.csv;
    the number of failed cases, of all cases, and the mean CPU time of all cases."""
    folder = os.path.join(out, name)
    s = load_summary(out, name)
    rows = []
    for _, r in s[~sweep.failed(s)].iterrows():
        prod = pd.read_csv(os.path.join(folder, "cases", r["case"], "product.csv"))
        d, m = prod["diameter_mm"].to_numpy(), prod["mass_kg"].to_numpy()
        rows.append(dict(case=r["case"], P50_mm=r["P50_mm"], P80_mm=r["P80_mm"],
                         passing_8mm=float(stats.passing(d, m, [8.0])[0]),
                         passing_5p6mm=float(stats.passing(d, m, [5.6])[0]),
                         smallest_mm=float(d.min()), events=r["breakage_events"],
                         shrunk_mass_pct=100.0 * float(
                             m[prod["contact_diameter_mm"].to_numpy() < 0.95 * d].sum() / m.sum()),
                         mantle_j_per_event=r["mantle_work_j"] / r["breakage_events"]
                         if r["breakage_events"] else np.nan,
                         cpu_s=r["cpu_time_s"], wall_s=r["wall_time_s"]))
    columns = ["case", *STATS, "cpu_s", "wall_s"]
    return pd.DataFrame(rows, columns=columns), int(sweep.failed(s).sum()), len(s), \
        float(s["cpu_time_s"].mean())


def freeze_cases(out, name):
    """One row per case of a freeze method, finished or not: how far it got and
    what its freezes did."""
    folder = os.path.join(out, name)
    s = load_summary(out, name)
    rows = []
    for _, r in s.iterrows():
        ev = pd.read_csv(os.path.join(folder, "cases", r["case"], "events.csv"))
        # one freeze per breakage pass; several passes can share a time (fragments that
        # reach their strength when the pass re-primes break at once): the freeze's
        # starting energy tells them apart
        per = ev.groupby(["time_s", "freeze_energy_start_j"]).agg(end=("freeze_end", "first"),
                                       cycles=("freeze_cycles", "first"),
                                       start_j=("freeze_energy_start_j", "first"),
                                       left_j=("freeze_energy_end_j", "first"),
                                       parents_j=("parent_strain_j", "sum"),
                                       parents=("parent_id", "size"))
        unrelaxed = per[per["end"] != "relaxed"]
        first = unrelaxed.index.get_level_values(0).min() if len(unrelaxed) else np.nan
        stop = str(r["stop_reason"])
        mantle = float(r.get("mantle_time_s", np.nan))
        rows.append(dict(
            case=r["case"], seed=r["seed"], stop_reason=stop,
            outcome="finished" if not stop.startswith("error") else stop.split(":")[0]
            + ": " + ("speed bound" if "speed bound" in stop else stop[:60]),
            simulated_s=r["simulated_time_s"],
            # after the mantle started; 0 for a case that stopped while settling
            mantle_s=0.0 if mantle < 1e-9 else mantle,
            events=r["breakage_events"], freezes=len(per),
            relaxed=int((per["end"] == "relaxed").sum()),
            jammed=int((per["end"] == "jammed").sum()),
            cycle_cap=int((per["end"] == "cycle cap").sum()),
            cycles_per_freeze=per["cycles"].mean(),
            freeze_wall_share=r["freeze_wall_share"],
            first_unrelaxed_s=first,
            events_before_first_unrelaxed=int((ev["time_s"] < first).sum())
            if len(unrelaxed) else len(ev),
            median_left_over_parents_jammed=float(np.median(unrelaxed["left_j"]
                                                            / unrelaxed["parents_j"]))
            if len(unrelaxed) else np.nan,
            cpu_s=r["cpu_time_s"]))
    return pd.DataFrame(rows)


STATS = ("P50_mm", "P80_mm", "passing_8mm", "passing_5p6mm", "smallest_mm", "events",
         "mantle_j_per_event", "shrunk_mass_pct")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", required=True)
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="overrides of configs/paper.yaml for every case")
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=list(METHODS))
    p.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--compare-only", action="store_true")
    p.add_argument("--note", default="", help="a paragraph for the README (how the runs went)")
    args = p.parse_args()
    base_set = dict((k, value(v)) for k, v in (kv.split("=", 1) for kv in args.set))
    started = time.time()
    if not args.compare_only:
        for name in args.methods:
            run_method(name, base_set, args.seeds, args.out, args.jobs)
            print(f"{name}: done", flush=True)
    rows, cases = [], {}
    for name in args.methods:
        if load_summary(args.out, name) is None:
            continue
        c, failed, n, cpu = per_case(args.out, name)
        cases[name] = c
        row = dict(method=name, settings=", ".join(f"{k}={v}" for k, v in METHODS[name].items()),
                   seeds=n, failed=failed, cpu_s_per_case=cpu)
        for col in STATS:
            row[col] = c[col].mean()
            row[f"{col}_range"] = np.ptp(c[col]) if len(c) else np.nan
        rows.append(row)
    table = pd.DataFrame(rows)
    # the knob: grow's statistics at half and double speed against its own seed range
    knob = []
    if {"grow_0.25", "grow_0.5", "grow_1.0"} <= set(cases):
        mid = table.set_index("method").loc["grow_0.5"]
        for other in ("grow_0.25", "grow_1.0"):
            o = table.set_index("method").loc[other]
            for col in STATS:
                scatter = max(mid[f"{col}_range"], o[f"{col}_range"])
                knob.append(dict(change=f"grow_0.5 -> {other}", statistic=col,
                                 delta=o[col] - mid[col], seed_range=scatter,
                                 beyond_scatter=abs(o[col] - mid[col]) > scatter))
    knob = pd.DataFrame(knob)
    trend = grow_trend(table)
    freezes = pd.concat([freeze_cases(args.out, name).assign(method=name)
                         for name in args.methods
                         if METHODS[name]["breakage.relaxation"] == "freeze"
                         and load_summary(args.out, name) is not None]
                        or [pd.DataFrame()], ignore_index=True)
    E = float(base_set.get("material.youngs_modulus_gpa", 70.0)) * 1e9
    energy = []
    for name in args.methods:
        m = METHODS[name]
        e = bed.relaxation_energy(m["breakage.relaxation"], youngs_modulus=E,
                                  grow_speed=m.get("breakage.grow_speed_m_s", GROW_SPEED))
        energy.append(dict(method=name, injected_j=e["injected_j"],
                           parent_strain_at_failure_j=e["reference_j"],
                           ratio=e["injected_j"] / e["reference_j"]))
    energy = pd.DataFrame(energy)
    write_csv(table, os.path.join(args.out, "relaxation.csv"))
    write_csv(knob, os.path.join(args.out, "knob.csv"))
    write_csv(trend, os.path.join(args.out, "grow_trend.csv"))
    write_csv(energy, os.path.join(args.out, "energy.csv"))
    if len(freezes):
        write_csv(freezes, os.path.join(args.out, "freeze.csv"))
        print(freezes.to_string(index=False))
    print(table.to_string(index=False))
    print(knob.to_string(index=False))
    print(energy.to_string(index=False))
    write_readme(args, base_set, table, knob, energy, freezes, time.time() - started, trend)


def fmt(v):
    if isinstance(v, (float, np.floating)):
        return "" if np.isnan(v) else f"{v:.3g}"
    return str(v)


def md(df, cols):
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(fmt(r[c]) for c in cols) + " |" for _, r in df.iterrows()]
    return "\n".join(lines)


FREEZE_COLS = ["method", "seed", "outcome", "simulated_s", "events", "freezes", "relaxed",
               "jammed", "cycle_cap", "cycles_per_freeze", "freeze_wall_share",
               "first_unrelaxed_s", "events_before_first_unrelaxed",
               "median_left_over_parents_jammed", "cpu_s"]


def grow_trend(table):
    """Each statistic of grow against its speed (the means at 0.25, 0.5 and 1 m/s), a
    least-squares line through them and its value at 0 m/s, beside memory's (the
    method grow would become were its fragments born at full size with no push)."""
    t = table.set_index("method")
    names = [f"grow_{v}" for v in ("0.25", "0.5", "1.0")]
    if not set(names) <= set(t.index):
        return pd.DataFrame()
    speeds = np.array([GROW_SPEED / 2, GROW_SPEED, GROW_SPEED * 2])
    rows = []
    for col in STATS:
        y = t.loc[names, col].to_numpy(float)
        slope, at_zero = np.polyfit(speeds, y, 1)
        rows.append(dict(statistic=col, at_0p25=y[0], at_0p5=y[1], at_1p0=y[2],
                         monotone=bool(np.all(np.diff(y) > 0) or np.all(np.diff(y) < 0)),
                         slope_per_m_s=slope, line_at_0=at_zero,
                         memory=t.loc["memory", col] if "memory" in t.index else np.nan,
                         memory_range=t.loc["memory", f"{col}_range"] if "memory" in t.index
                         else np.nan))
    return pd.DataFrame(rows)


def write_readme(args, base_set, table, knob, energy, freezes, wall, trend=None):
    cols = ["method", "seeds", "failed", "cpu_s_per_case"]
    for c in STATS:
        cols += [c, f"{c}_range"]
    methods = "" if list(args.methods) == list(METHODS) else " --methods " + " ".join(args.methods)
    text = f"""# Relaxation methods at {', '.join(f'{k}={v}' for k, v in base_set.items()) or 'the paper fidelity'}

Made by `python bench/relaxation.py --out {args.out} --seeds {' '.join(map(str, args.seeds))}
--jobs {args.jobs}{' --set ' + ' '.join(args.set) if args.set else ''}{methods}` at commit {this_commit()}
({wall:.0f} s wall for this call; machine: {machine()}). Base: configs/paper.yaml (CSS 15 mm,
300 rpm, 200 balls of 14-28 mm){' with ' + ', '.join(args.set) if args.set else ''}. Means over
seeds, with the range (max - min) beside each; fines (% passing) from product.csv.

{md(table, cols)}

## grow's knob: its speed halved and doubled, against the seed range

{md(knob, ['change', 'statistic', 'delta', 'seed_range', 'beyond_scatter']) if len(knob) else 'not run'}

## grow as its speed goes to zero (grow_trend.csv: a line through the three speeds' means)

{md(trend, ['statistic', 'at_0p25', 'at_0p5', 'at_1p0', 'monotone', 'slope_per_m_s', 'line_at_0', 'memory', 'memory_range']) if trend is not None and len(trend) else 'not run'}

## The freeze, case by case (freeze.csv; events.csv of each case, one freeze per breakage pass)

{md(freezes, FREEZE_COLS) if len(freezes) else 'not run'}

A freeze ends relaxed when its fragments' overlap energy at the real stiffness is at most
the strain energy their parents held when they failed; jammed when it stops falling.
`median_left_over_parents_jammed`: the energy a jammed freeze leaves, over its parents'.

## Energy one breakage injects into a packing (bed.relaxation_energy, same E)

{md(energy, ['method', 'injected_j', 'parent_strain_at_failure_j', 'ratio'])}

relaxation.csv, knob.csv and energy.csv hold these tables; each method's sweep is in its
folder (rerun the command to resume).
{chr(10) + args.note + chr(10) if args.note else ''}"""
    write_text(text, os.path.join(args.out, "README.md"))


if __name__ == "__main__":
    main()
