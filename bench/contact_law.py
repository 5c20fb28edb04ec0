"""The paper's case with the linear law and with Hertz-Mindlin, side by side (issue 29).

Reads a sweep folder of configs/sweeps/contact_law.yaml (or any sweep with a
contact.model axis) and writes, per case and per law (mean, min, max over the
seeds): P50, P80, % passing 8 mm, breakage events, the last dt, steps, CPU time,
mantle kWh/t, and Bond's kWh/t for the same reduction, W = 10 Wi (1/sqrt(P80) -
1/sqrt(F80)) with sizes in um and Wi = 15 kWh/t (granite; Bond 1961), from each
run's own F80 and P80, with the ratio simulated / Bond.

    taichi-crusher sweep configs/sweeps/contact_law.yaml --out results/contact_law --jobs 2
    python bench/contact_law.py results/contact_law --readme --commit SHA

writes contact_law.csv (per law) and contact_law_cases.csv (per case) into the
folder and, with --readme, its README.md (the tables, the sweep's command, the
commit of the package that ran it, the machine and the CPU time).
"""
import argparse
import os

import numpy as np
import pandas as pd

WI = 15.0                      # Bond work index of granite, kWh/t
COLUMNS = ["P50_mm", "P80_mm", "passing_8mm_pct", "breakage_events", "dt_s", "steps",
           "cpu_time_s", "specific_energy_kwh_t", "bond_kwh_t", "ratio_to_bond"]


def bond_kwh_t(f80_mm, p80_mm, wi=WI):
    """Bond's specific energy (kWh/t) from F80 to P80 (mm)."""
    return 10.0 * wi * (1.0 / np.sqrt(1e3 * p80_mm) - 1.0 / np.sqrt(1e3 * f80_mm))


def table(folder):
    s = pd.read_csv(os.path.join(folder, "summary.csv"))
    psd = pd.read_csv(os.path.join(folder, "psd.csv"))
    at8 = psd[np.isclose(psd.sieve_mm, 8.0)].set_index("case").product_passing_pct
    s["passing_8mm_pct"] = s.case.map(at8)
    s["bond_kwh_t"] = bond_kwh_t(s.F80_mm, s.P80_mm)
    s["ratio_to_bond"] = s.specific_energy_kwh_t / s.bond_kwh_t
    return s


def statistics(cases, by, columns):
    """Per value of ``by``: seeds, and mean, min and max of each column (printed too)."""
    stats = cases.groupby(by)[columns].agg(["mean", "min", "max"])
    stats.insert(0, ("seeds", ""), cases.groupby(by).size())
    for value, row in stats.iterrows():
        print(f"\n{value} ({int(row[('seeds', '')])} seeds): mean [min, max]")
        for c in columns:
            print(f"  {c:24s} {row[(c, 'mean')]:.4g}  [{row[(c, 'min')]:.4g}, {row[(c, 'max')]:.4g}]")
    return stats


def flat(stats):
    """statistics() with one level of column names (name_mean, name_min, ...), for CSV."""
    out = stats.copy()
    out.columns = [f"{c}_{k}" if k else c for c, k in out.columns]
    return out


def markdown(stats, columns, first="statistic"):
    """statistics() as a Markdown table: a row per column, mean [min, max] per value."""
    lines = [f"| {first} | " + " | ".join(f"{m} (mean [min, max], {int(r[('seeds', '')])} seeds)"
                                         for m, r in stats.iterrows()) + " |",
             "|---|" + "---|" * len(stats)]
    for c in columns:
        lines.append(f"| {c} | " + " | ".join(
            f"{r[(c, 'mean')]:.4g} [{r[(c, 'min')]:.4g}, {r[(c, 'max')]:.4g}]"
            for _, r in stats.iterrows()) + " |")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", help="sweep output folder (summary.csv, psd.csv)")
    p.add_argument("--readme", action="store_true", help="write the folder's README.md")
    p.add_argument("--commit", default=None, help="commit of the package the sweep ran")
    p.add_argument("--by", default="contact.model",
                   help="the sweep's axis to group by (default contact.model)")
    p.add_argument("--sweep", default="configs/sweeps/contact_law.yaml",
                   help="the sweep file that made the folder (for the README)")
    p.add_argument("--about", default=None, help="the README's first paragraph (default: "
                   "the contact_law sweep's)")
    a = p.parse_args()
    a.out = os.path.join(a.folder, "contact_law.csv")
    s = table(a.folder)
    done = s[s.stop_reason == "all feed exited"]
    if len(done) < len(s):
        print(f"{len(s) - len(done)} case(s) did not finish: {sorted(set(s.stop_reason))}")
    stats = statistics(done, a.by, COLUMNS)
    flat(stats).to_csv(a.out)
    keep = ["case", a.by, "seed", "stop_reason", "F80_mm"] + COLUMNS
    s[keep].to_csv(os.path.splitext(a.out)[0] + "_cases.csv", index=False)
    print(f"wrote {a.out}")
    if a.readme:
        write_readme(a.folder, stats, s, a.commit, a.sweep, a.by, a.about)


ABOUT = """configs/paper.yaml (its full fidelity: E = 70 GPa, dt 0.2 of the critical step) with
`contact.model` linear and hertz_mindlin (nu 0.25, steel walls 210 GPa / 0.3), seeds 1-5."""


def left_out(cases, by):
    """The README's line on the cases the statistics leave out (not 'all feed exited')."""
    left = cases[cases.stop_reason != "all feed exited"]
    if left.empty:
        return "Every case ended with all feed exited."
    return ("Left out of the statistics (a stop other than all feed exited; contact_law_cases.csv "
            "has them): " + "; ".join(
                f"{r['case']} ({by} {r[by]}, seed {r['seed']}): {r['stop_reason']}, "
                f"{1e3 * r['retained_mass_kg']:.1f} g of {r['feed_mass_kg']:.2f} kg fed retained"
                for _, r in left.iterrows()) + ".")


def write_readme(folder, stats, cases, commit, sweep_file, by, about):
    from throughput import machine
    text = f"""# {os.path.basename(os.path.normpath(folder))}: {by} side by side

Made by `taichi-crusher sweep {sweep_file} --out {folder} --jobs 2`
with the package at commit {commit or 'unknown'} on {machine()} ({cases.cpu_time_s.sum():.0f} s
of CPU over {len(cases)} cases), then `python bench/contact_law.py {folder} --readme
--by {by}`. {about or ABOUT}
bond_kwh_t: Bond's law for the run's own F80 and P80, Wi = {WI:g} kWh/t (granite);
ratio_to_bond: the mantle's kWh/t over it. dt_s: the last step of the run.
{left_out(cases, by)}

{markdown(stats, COLUMNS)}

contact_law.csv: these statistics; contact_law_cases.csv: one row per case; each case's
tables in cases/.
"""
    with open(os.path.join(folder, "README.md"), "w") as fh:
        fh.write(text)


if __name__ == "__main__":
    main()
