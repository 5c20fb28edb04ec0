"""Where the crusher's energy goes, per contact law (issue 29 item 5's energy split).

Reads a sweep folder whose cases ran with output.energy_ledger (configs/sweeps/
energy_split.yaml) and writes, per case and per law (mean [min, max] over the seeds):
what came in (the walls' work, which is the mantle's; the feed's kinetic and gravity
energy released on its way through: brought in less carried out through the exit less
what the balls still hold) and where it went (the dashpots, sliding friction, local
damping, breakages: the strain and kinetic energy the replacements took), each as a
share of what came in, the ledger's residual, and the mantle's kWh/t against Bond's law
(bench/contact_law.py's) beside it.

    taichi-crusher sweep configs/sweeps/energy_split.yaml --out results/energy_split
    python bench/energy_split.py results/energy_split --readme --commit SHA

writes energy_split.csv (per law) and energy_split_cases.csv (per case) into the folder
and, with --readme, its README.md.
"""
import argparse
import os

from taichi_crusher import sweep

from contact_law import flat, markdown, statistics, table as law_table
from throughput import machine

SINKS = ("dashpot", "friction", "local", "breakage")
COLUMNS = (["wall_work_j", "released_j", "in_j"] + [f"{s}_j" for s in SINKS]
           + [f"{s}_share" for s in SINKS] + ["residual_share", "breakage_per_event_j",
                                              "specific_energy_kwh_t", "ratio_to_bond",
                                              "cpu_time_s"])


def gather(folder, sweep_file):
    """The sweep's summary.csv and psd.csv from the cases that have finished, when the
    sweep was stopped before the rest (the sweep runner writes them only at its end)."""
    sw = sweep.Sweep(sweep_file)
    done = [c for c in sw.cases
            if os.path.exists(os.path.join(folder, "cases", c["case"], "summary.csv"))]
    print(f"{len(done)} of {len(sw.cases)} cases finished: the tables are theirs")
    sw.cases = done
    sweep.collect(sw, folder)


def table(folder):
    """One row per case: the ledger's terms, the sources and sinks, their shares."""
    s = law_table(folder)
    if "energy_residual_j" not in s:
        raise SystemExit(f"{folder}: no energy_*_j columns (run with output.energy_ledger)")
    s["wall_work_j"] = s["energy_wall_work_j"]
    s["released_j"] = (s["energy_brought_in_j"] - s["energy_carried_out_j"]
                       - s["energy_mechanical_j"])
    s["in_j"] = s["wall_work_j"] + s["released_j"]
    for sink in SINKS:
        s[f"{sink}_j"] = s[f"energy_lost_{sink}_j"]
        s[f"{sink}_share"] = s[f"{sink}_j"] / s["in_j"]
    s["residual_share"] = s["energy_residual_j"] / s["in_j"]
    s["breakage_per_event_j"] = s["breakage_j"] / s["breakage_events"].clip(lower=1)
    return s


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", help="sweep output folder (summary.csv with energy_*_j columns)")
    p.add_argument("--readme", action="store_true", help="write the folder's README.md")
    p.add_argument("--commit", default=None, help="commit of the package the sweep ran")
    p.add_argument("--by", default="contact.model", help="the sweep's axis to group by")
    p.add_argument("--sweep", default="configs/sweeps/energy_split.yaml",
                   help="the sweep file that made the folder (for the README)")
    p.add_argument("--finished", action="store_true",
                   help="a sweep stopped before its end: gather the finished cases first")
    a = p.parse_args()
    if a.finished:
        gather(a.folder, a.sweep)
    s = table(a.folder)
    stats = statistics(s, a.by, COLUMNS)
    out = os.path.join(a.folder, "energy_split.csv")
    flat(stats).to_csv(out)
    s[["case", a.by, "seed", "stop_reason"] + COLUMNS].to_csv(
        os.path.join(a.folder, "energy_split_cases.csv"), index=False)
    print(f"wrote {out}")
    if a.readme:
        write_readme(a, stats, s)


def write_readme(a, stats, cases):
    text = f"""# {os.path.basename(os.path.normpath(a.folder))}: where the energy goes

Made by `taichi-crusher sweep {a.sweep} --out {a.folder}` with the package at commit
{a.commit or 'unknown'} on {machine()} ({cases.cpu_time_s.sum():.0f} s of CPU over
{len(cases)} cases, serial), then `python bench/energy_split.py {a.folder} --readme{' --finished' if a.finished else ''}`{' (the sweep stopped before its end: the finished cases only)' if a.finished else ''}.

The ledger (docs/engine.md, taichi_crusher/ledger.py) over the whole run, settling
included: in_j = wall_work_j (the walls' work on the balls: the mantle's; the other walls
stand still) + released_j (the feed's kinetic and gravity energy brought in, less what
left through the exit, less what the balls still hold). The sinks: the contacts'
dashpots, sliding friction, local damping (none here), breakages (the kinetic and strain
energy the replacements took away, breakage_per_event_j per event); *_share: over in_j;
residual_share: what the ledger does not account for (the rectangle rules over the
step). specific_energy_kwh_t, ratio_to_bond: the mantle's kWh/t over the crushing period
and its ratio to Bond's law from the run's own F80 and P80 (Wi 15 kWh/t,
bench/contact_law.py).

{markdown(stats, COLUMNS, first="term")}

energy_split.csv: these statistics; energy_split_cases.csv: one row per case; each case's
tables in cases/.
"""
    with open(os.path.join(a.folder, "README.md"), "w") as fh:
        fh.write(text)


if __name__ == "__main__":
    main()
