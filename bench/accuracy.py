"""Accuracy against run time (issue 7): the paper case at full fidelity and cheaper variants.

Each variant is the paper case (configs/paper.yaml: E = 70 GPa, dt safety 0.2,
f64, grow relaxation) with some keys changed, run over the same replicate
seeds through the sweep runner (so it resumes: rerun the command to finish).
For each variant: mean wall and CPU time per case, speed-up against the
reference (by wall time, by CPU time: the process's own, less sensitive to
other jobs on a shared machine, and the ratio of steps), and
the error of its mean product PSD against the reference's mean: the largest
difference in cumulative % passing over the sieve series, and the P50 and P80
differences; set beside the scatter between reference seeds (the largest
difference in % passing between two reference seeds' curves). Writes
accuracy.csv and accuracy.png into --out (default results/accuracy).

    python bench/accuracy.py --jobs 2 --variants reference E1 E10 E5_dt05 ...

Serial-fused against parallel kernels and threads are not variants here: the
physics is the same (tests/test_engine.py::test_serial_and_parallel_agree) and
at 200-1,000 balls a parallel step costs far more than a serial one (a paper
case at E = 1 GPa had not finished after 4 minutes of parallel kernels, against
25 s of serial ones), so they are timed on short runs with bench/profile.py
--kernel-mode/--threads.
"""
import argparse
import itertools
import os
import time

import numpy as np
import pandas as pd
import yaml

from taichi_crusher import sweep
from taichi_crusher.io import write_csv
from throughput import commit as this_commit
from throughput import machine

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
VARIANTS = {
    "reference": {},
    "E10": {"material.youngs_modulus_gpa": 10.0},
    "E1": {"material.youngs_modulus_gpa": 1.0},
    "E1_dt04": {"material.youngs_modulus_gpa": 1.0, "numerics.dt_safety": 0.4},
    "E1_f32": {"material.youngs_modulus_gpa": 1.0, "numerics.precision": "f32"},
    "rho10": {"material.density": 26500.0},
    "E1_grow1": {"material.youngs_modulus_gpa": 1.0, "breakage.grow_speed_m_s": 1.0},
    "dt04": {"numerics.dt_safety": 0.4},
    "E10_dt04": {"material.youngs_modulus_gpa": 10.0, "numerics.dt_safety": 0.4},
    "E5_dt05": {"material.youngs_modulus_gpa": 5.0, "numerics.dt_safety": 0.5},
    "E3_dt04": {"material.youngs_modulus_gpa": 3.0, "numerics.dt_safety": 0.4},
    "E3_dt05": {"material.youngs_modulus_gpa": 3.0, "numerics.dt_safety": 0.5},
    "E5_dt05_grow025": {"material.youngs_modulus_gpa": 5.0, "numerics.dt_safety": 0.5,
                        "breakage.grow_speed_m_s": 0.25},
    "E5_dt05_grow1": {"material.youngs_modulus_gpa": 5.0, "numerics.dt_safety": 0.5,
                      "breakage.grow_speed_m_s": 1.0},
    "E1_freeze": {"material.youngs_modulus_gpa": 1.0, "breakage.relaxation": "freeze"},
}


def run_variant(name, seeds, out, jobs):
    path = os.path.join(out, f"{name}.sweep.yaml")
    spec = {"base": os.path.relpath(os.path.join(ROOT, "configs", "paper.yaml"), out),
            "seeds": list(seeds), "set": VARIANTS[name]}
    os.makedirs(out, exist_ok=True)
    with open(path, "w") as fh:
        yaml.safe_dump(spec, fh, sort_keys=False)
    s = sweep.Sweep(path)
    t0 = time.perf_counter()
    sweep.run(s, os.path.join(out, name), jobs=jobs, resume=True, progress=False)
    return time.perf_counter() - t0


def fidelity_folders(source, presets):
    """{name: folder}: the reference case (configs/paper.yaml, its seeds) as
    bench/fidelity.py ran it for each preset, 'paper' first (named 'reference')."""
    import fidelity
    names = ["paper"] + [p for p in presets if p != "paper"]
    return {("reference" if p == "paper" else p): fidelity.case_folder(source, p, "split", "lo")
            for p in names}


def variant_settings(args, name):
    if args.from_fidelity:
        import fidelity
        return fidelity.PRESETS["paper" if name == "reference" else name]
    return VARIANTS[name]


def load(out, name, folders=None):
    folder = folders[name] if folders else os.path.join(out, name)
    return (pd.read_csv(os.path.join(folder, "summary.csv")),
            pd.read_csv(os.path.join(folder, "psd.csv")))


def curves(psd):
    return psd.pivot(index="case", columns="sieve_mm", values="product_passing_pct")


def fast_preset_line(chosen):
    """What configs/fast.yaml (the sweeps' base) holds, and whether it is the chosen
    preset: configs/paper.yaml with that preset's keys set."""
    import fidelity
    from taichi_crusher import config as cfg

    def resolved(path, keys=None):
        data = cfg.to_dict(cfg.load_run_config(path))
        for key, value in (keys or {}).items():
            sweep._set_dotted(data, key, value, path)
        return cfg.to_dict(cfg.build(cfg.CrusherConfig, data))

    paper = os.path.join(ROOT, "configs", "paper.yaml")
    fast = resolved(os.path.join(ROOT, "configs", "fast.yaml"))
    same = [name for name, keys in fidelity.PRESETS.items() if resolved(paper, keys) == fast]
    said = (f"configs/fast.yaml, the base of the sweeps in configs/sweeps/, is "
            f"configs/paper.yaml with preset {same[0]}'s settings"
            if same else "configs/fast.yaml is none of the candidate presets")
    if chosen is None:
        return said + "."
    return said + (": the chosen one." if chosen in same else f", not the chosen {chosen}.")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--variants", nargs="+", default=["reference", "E1"], choices=list(VARIANTS))
    p.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--out", default=os.path.join(ROOT, "results", "accuracy"))
    p.add_argument("--compare-only", action="store_true",
                   help="run nothing; compare the variants whose sweeps are complete")
    p.add_argument("--commit", default=None,
                   help="commit that ran the cases, for the README (default: this checkout's)")
    p.add_argument("--recommend", default="E5_dt05", help="variant named as the fast preset")
    p.add_argument("--from-fidelity", metavar="DIR", default=None,
                   help="run nothing: compare the reference case of each of --presets as "
                        "bench/fidelity.py ran it in DIR (the same case and seeds), and quote "
                        "the preset that DIR/preset_choice.csv chose on effects")
    p.add_argument("--presets", nargs="+", default=["fast", "E10_dt05", "E20_dt05"])
    args = p.parse_args()
    names = ["reference"] + [v for v in args.variants if v != "reference"]
    folders = None
    if args.from_fidelity:
        wanted = fidelity_folders(args.from_fidelity, args.presets)
        folders = {n: f for n, f in wanted.items()
                   if os.path.exists(os.path.join(f, "summary.csv"))}
        names = list(folders)
        if "reference" not in folders:
            raise SystemExit(f"{args.from_fidelity}: the paper's fidelity has not run its "
                             f"reference case yet ({wanted['reference']})")
    elif args.compare_only:
        names = [n for n in names if os.path.exists(os.path.join(args.out, n, "summary.csv"))]
    else:
        for name in names:
            wall = run_variant(name, args.seeds, args.out, args.jobs)
            print(f"{name}: done ({wall:.0f} s this call)", flush=True)
    ref_s, ref_psd = load(args.out, "reference", folders)
    ref = ref_s[~sweep.failed(ref_s)]
    ref_c = curves(ref_psd).loc[ref["case"]]
    ref_mean = ref_c.mean()
    scatter = max((float(np.nanmax(np.abs(ref_c.iloc[a] - ref_c.iloc[b])))
                   for a, b in itertools.combinations(range(len(ref_c)), 2)), default=np.nan)
    rows = []
    for name in names:
        s, psd = load(args.out, name, folders)
        bad = sweep.failed(s)
        g = s[~bad]                                   # finished cases only
        c = curves(psd).loc[g["case"]]
        rows.append(dict(
            variant=name, settings=", ".join(f"{k}={v}" for k, v in
                                             variant_settings(args, name).items())
            or "paper fidelity", seeds=len(s), failed=int(bad.sum()),
            wall_s_per_case=g["wall_time_s"].mean(),
            speedup=ref["wall_time_s"].mean() / g["wall_time_s"].mean(),
            cpu_s_per_case=g["cpu_time_s"].mean(),
            speedup_cpu=ref["cpu_time_s"].mean() / g["cpu_time_s"].mean(),
            steps_ratio=ref["steps"].mean() / g["steps"].mean(),
            max_passing_error_pct=float(np.nanmax(np.abs(c.mean() - ref_mean))) if len(c) else np.nan,
            P50_error_mm=g["P50_mm"].mean() - ref["P50_mm"].mean(),
            P80_error_mm=g["P80_mm"].mean() - ref["P80_mm"].mean(),
            reference_seed_scatter_pct=scatter,
            reference_P50_range_mm=np.ptp(ref["P50_mm"]),
            reference_P80_range_mm=np.ptp(ref["P80_mm"]),
            events=g["breakage_events"].mean(), steps=g["steps"].mean(),
            first_failure=brief(s["stop_reason"][bad].iloc[0]) if bad.any() else ""))
    table = pd.DataFrame(rows)
    write_csv(table, os.path.join(args.out, "accuracy.csv"))
    print(table.to_string(index=False))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in rows:
        ax.scatter(r["speedup_cpu"], r["max_passing_error_pct"], color="C0", s=18)
        ax.annotate(r["variant"], (r["speedup_cpu"], r["max_passing_error_pct"]), fontsize=6,
                    xytext=(3, 3), textcoords="offset points")
    ax.axhline(scatter, color="k", ls="--", lw=1, label="scatter between reference seeds")
    ax.axhline(2.0, color="r", ls=":", lw=1, label="2 points passing")
    ax.set_xscale("log")
    ax.set_xlabel("speed-up against the reference (CPU time per case)")
    ax.set_ylabel("largest PSD error (% passing)")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    fig.savefig(os.path.join(args.out, "accuracy.png"), dpi=120, bbox_inches="tight")
    write_readme(args, table)


def brief(reason, head=50, tail=200):
    """A stop reason cut to its start (step, time) and its end (the cause)."""
    reason = str(reason)
    return reason if len(reason) <= head + tail else f"{reason[:head]} ... {reason[-tail:]}"


def cell(v):
    if isinstance(v, float):
        return "" if np.isnan(v) else f"{v:.3g}" if abs(v) < 1e4 else f"{v:,.0f}"
    return str(v)


def write_readme(args, table):
    """results/accuracy/README.md from the table (nothing typed by hand)."""
    commit = args.commit or this_commit()
    cols = ["variant", "settings", "seeds", "failed", "wall_s_per_case", "cpu_s_per_case",
            "speedup", "speedup_cpu", "steps_ratio", "max_passing_error_pct", "P50_error_mm",
            "P80_error_mm", "events"]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(cell(r[c]) for c in cols) + " |" for _, r in table.iterrows()]
    ref = table.iloc[0]
    rec = table[table["variant"] == args.recommend]
    failures = [f"- {r['variant']}: {r['failed']} of {r['seeds']} failed; first: "
                f"{r['first_failure']}" for _, r in table.iterrows() if r["failed"]]
    verdict = ""
    if args.from_fidelity:
        import fidelity
        path = os.path.join(args.from_fidelity, "preset_choice.csv")
        choice = pd.read_csv(path) if os.path.exists(path) else pd.DataFrame()
        chosen = (choice.loc[choice["chosen"], "preset"].iloc[0]
                  if len(choice) and choice["chosen"].any() else None)
        verdict = ("The preset is chosen on the effects the sweeps measure, not on this one "
                   f"case ({os.path.relpath(path, ROOT)}, from "
                   f"{os.path.relpath(args.from_fidelity, ROOT)}/README.md): "
                   + fidelity.choice_text(choice, chosen) + " " + fast_preset_line(chosen))
    elif len(rec):
        r = rec.iloc[0]
        meets = (r["speedup_cpu"] >= 10 and r["max_passing_error_pct"] <= 2.0
                 and r["max_passing_error_pct"] <= ref["reference_seed_scatter_pct"])
        verdict = (f"Recommended fast preset: **{r['variant']}** ({r['settings']}; "
                   f"configs/fast.yaml): {r['speedup_cpu']:.1f}x faster in CPU time "
                   f"({r['speedup']:.1f}x in wall time), largest PSD error "
                   f"{r['max_passing_error_pct']:.2f} points passing, P50 "
                   f"{r['P50_error_mm']:+.3f} mm, P80 {r['P80_error_mm']:+.3f} mm; the target "
                   f"(>= 10x, error within the seed scatter and under 2 points) is "
                   f"{'met' if meets else 'not met'}.")
    with open(os.path.join(ROOT, "configs", "paper.yaml")) as fh:
        relaxation = yaml.safe_load(fh)["breakage"].get("relaxation", "the default")
    if args.from_fidelity:
        made = (f"Made by `python bench/accuracy.py --from-fidelity "
                f"{os.path.relpath(args.from_fidelity, ROOT)} --presets {' '.join(args.presets)}` "
                f"at commit {commit}: nothing run here; each row is the reference case as "
                f"bench/fidelity.py ran it for that preset (its folder "
                f"<preset>_split_lo there, the same seeds; its README names the commit that "
                f"ran the cases); machine: {machine()}, CPU backend, each case serial on one "
                f"core (CPU time per case, the process's own, is the fairer measure; wall "
                f"time is given too).")
    else:
        made = (f"Made by `python bench/accuracy.py --jobs 2 --seeds "
                f"{' '.join(map(str, args.seeds))} --variants ...` (each variant a sweep over "
                f"the same seeds, in its own folder here) and written by its comparison step; "
                f"commit {commit}; machine: {machine()}, CPU backend, shared with other jobs "
                f"(so CPU time per case, the process's own, is the fairer measure; wall time "
                f"is given too).")
    rerun = "" if args.from_fidelity else (
        " Each variant's sweep_resolved.yaml says where it ran (its base path is relative to "
        "that folder), so rerun into a fresh --out rather than resuming a copied folder.")
    text = f"""# accuracy/ — run time against error for the paper case

{made}

The reference is configs/paper.yaml: the paper's case (CSS 15 mm, 300 rpm, 200 balls of
14-28 mm) at its own fidelity (E = 70 GPa, dt safety 0.2, f64) with the relaxation that
file names ({relaxation}; docs/breakage.md). Each variant changes the keys in `settings`.
Errors are those of the variant's mean product PSD (over its seeds) against the
reference's mean: the largest difference in cumulative % passing over the sieve series, and
the P50 and P80 differences. The scatter between reference seeds: largest difference in %
passing between two seeds' curves {ref['reference_seed_scatter_pct']:.2f} points; P50 range
{ref['reference_P50_range_mm']:.3f} mm, P80 range {ref['reference_P80_range_mm']:.3f} mm.
A failed case (stop reason "error: ...") is counted in `failed` and left out of the means.

{chr(10).join(lines)}

{chr(10).join(failures)}

{verdict}

accuracy.csv holds every column (also the reference scatter and steps); accuracy.png plots
the error against the CPU-time speed-up with the scatter and the 2-point line.{rerun}
"""
    with open(os.path.join(args.out, "README.md"), "w") as fh:
        fh.write(text)


if __name__ == "__main__":
    main()
