"""The choke-fed capacity sweeps (issue 17): figure and README from their tables.

Reads DIR/speed/summary.csv and DIR/css/summary.csv (configs/sweeps/choke_speed.yaml
and choke_css.yaml, made by results/run_choke.sh: the preset, Hertz-Mindlin at the rock's
E), DIR/linear (choke_linear.yaml: the speed sweep's extreme speeds under the paper's
linear law at the same E) and, for the comparison with the batch runs,
results/speed/summary.csv and results/css/summary.csv. Writes DIR/choke.png (capacity and P80
against speed and CSS: seed means, bars = seed range), DIR/settings.csv (one row
per setting: mean, min and max over the seeds of each statistic, how many seeds
reached steady state) and DIR/README.md, whose statements about the shapes
(a capacity maximum in speed, the product finer with speed and with a smaller
CSS) are computed from those tables: a change counts only where it exceeds the
sum of the two settings' seed ranges.

    python results/choke_report.py results/choke
"""
import os
import sys

import numpy as np
import pandas as pd

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "bench"))
from contact_law import bond_kwh_t  # noqa: E402  (Bond's law, Wi = 15 kWh/t for granite)
from relaxation import md  # noqa: E402  (the markdown table writer of the benchmarks)

from taichi_crusher.io import write_csv, write_text  # noqa: E402

STATS = ("capacity_t_h", "capacity_ci_t_h", "P80_mm", "P50_mm", "mantle_power_kw",
         "specific_energy_kwh_t", "ratio_to_bond", "holdup_kg", "events_per_t",
         "strain_power_share", "wall_time_s", "cpu_time_s")
SWEEPS = (("speed", "motion.speed_rpm", "eccentric speed (rpm)"),
          ("css", "geometry.css_mm", "CSS (mm)"))
# What a check sweep (configs/sweeps/choke_linear.yaml: the linear law) is held against
# the speed sweep's cases on: (column, label)
CHECK_STATS = (("capacity_t_h", "capacity (t/h)"), ("mantle_power_kw", "power (kW)"),
               ("specific_energy_kwh_t", "kWh/t"), ("holdup_kg", "hold-up (kg)"),
               ("P80_mm", "P80 (mm)"), ("P50_mm", "P50 (mm)"),
               ("events_per_t", "events per t"),
               ("strain_power_share", "share of the power in breakage strain"))


def strain_power_share(case_dir):
    """The strain energy the balls broken in the measuring window held when they failed
    (events.csv parent_strain_j: replacement takes it out of the system), per second,
    over the mantle power of the window. NaN for a case that measured no window."""
    s = pd.read_csv(os.path.join(case_dir, "summary.csv")).iloc[0]
    if not np.isfinite(s.get("window_end_s", np.nan)) or not s.get("mantle_power_kw"):
        return np.nan
    ev = pd.read_csv(os.path.join(case_dir, "events.csv"))
    w = ev[(ev["time_s"] > s["window_start_s"]) & (ev["time_s"] <= s["window_end_s"])]
    span = s["window_end_s"] - s["window_start_s"]
    return float(w["parent_strain_j"].sum() / span / (1e3 * s["mantle_power_kw"]))


def with_case_stats(summary, folder):
    """The sweep's summary with strain_power_share of each case (folder/cases/<case>) and
    ratio_to_bond: its kWh/t over Bond's law's from its own F80 and P80."""
    return summary.assign(strain_power_share=[
        strain_power_share(os.path.join(folder, "cases", c)) for c in summary["case"]],
        ratio_to_bond=summary["specific_energy_kwh_t"]
        / bond_kwh_t(summary["F80_mm"], summary["P80_mm"]))


def first_case_config(folder):
    """A sweep's first case's resolved config (cases/case_000/config_resolved.yaml) as a
    dict; None where the file is missing."""
    import yaml
    path = os.path.join(folder, "cases", "case_000", "config_resolved.yaml")
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        return yaml.safe_load(fh)


def youngs_gpa(config):
    """Young's modulus (GPa) of a resolved config (first_case_config)."""
    return float(config["material"]["youngs_modulus_gpa"])


def law_of(folder):
    """What a sweep's first case ran: its contact law, Young's modulus and relaxation, in
    words; '' where its resolved config is missing."""
    c = first_case_config(folder)
    if c is None:
        return ""
    model = c["contact"].get("model", "linear")   # a package before contact.model: linear
    return (f"{model} contacts at E = "
            f"{youngs_gpa(c):g} GPa, relaxation "
            f"{c['breakage']['relaxation']}")


def mixed_banner(laws):
    """The README's warning lines when the sweeps ({name: law_of}) ran different
    configurations (a rerun that lands sweep by sweep); [] when they agree."""
    if len(set(laws.values())) < 2:
        return []
    return ["**The sweeps ran different configurations** (" + "; ".join(
        f"{name}: {law or 'unknown'}" for name, law in laws.items()) + "): read each "
        "sweep's statements on their own.", ""]


def by_setting(summary, axis):
    """Mean, min and max over the seeds of each statistic, per setting; only cases
    whose stop reason says the steady state was measured count."""
    steady = summary["stop_reason"].astype(str).eq("steady state measured")
    rows = []
    for value, g in summary.groupby(axis):
        ok = g[steady.loc[g.index]]
        row = {axis: value, "seeds": len(g), "steady_seeds": len(ok)}
        for stat in STATS:
            col = ok[stat] if stat in ok else pd.Series(dtype=float)
            row[stat] = col.mean()
            row[f"{stat}_min"] = col.min()
            row[f"{stat}_max"] = col.max()
        rows.append(row)
    return pd.DataFrame(rows).sort_values(axis).reset_index(drop=True)


def scatter(t, stat, i, j):
    """Sum of the seed ranges of settings i and j."""
    return sum(t[f"{stat}_max"][k] - t[f"{stat}_min"][k] for k in (i, j))


def change(t, stat, i, j):
    """(difference j - i, beyond the summed seed ranges?)"""
    d = t[stat][j] - t[stat][i]
    return d, bool(abs(d) > scatter(t, stat, i, j))


def capacity_shape(t, axis):
    """Where the mean capacity peaks and whether it is an interior maximum beyond
    the scatter (higher than both ends by more than their summed ranges)."""
    cap = t["capacity_t_h"].to_numpy(float)
    if np.sum(np.isfinite(cap)) < 2:
        return "fewer than two settings reached steady state"
    have = np.flatnonzero(np.isfinite(cap))
    first, last = int(have[0]), int(have[-1])
    k = int(np.nanargmax(cap))
    peak = t[axis][k]
    if k in (first, last):
        end = "lowest" if k == first else "highest"
        rise = trend_with_unit(t, "capacity_t_h", axis, "it", "t/h")
        return (f"the mean capacity is largest at the {end} setting ({peak:g}): no interior "
                f"maximum in this range; {rise}")
    left, lbeyond = change(t, "capacity_t_h", first, k)
    right, rbeyond = change(t, "capacity_t_h", last, k)
    beyond = lbeyond and rbeyond
    return (f"the mean capacity peaks at {peak:g} ({cap[k]:.1f} t/h), {left:+.1f} t/h above "
            f"the lowest setting and {right:+.1f} t/h above the highest: "
            + ("an interior maximum beyond the seed scatter" if beyond else
               "within the seed scatter of an end, so not a resolved maximum"))


def trend(t, stat, axis, what):
    """Change of a statistic from the lowest to the highest setting that measured it."""
    have = np.flatnonzero(np.isfinite(t[stat].to_numpy(float)))
    if len(have) < 2:
        return f"{what}: fewer than two settings reached steady state"
    i, j = int(have[0]), int(have[-1])
    d, beyond = change(t, stat, i, j)
    lo, hi = t[axis].iloc[i], t[axis].iloc[j]
    word = "falls" if d < 0 else "rises"
    return (f"{what} {word} by {abs(d):.3g} from {lo:g} to {hi:g} "
            + ("(beyond the seed scatter)" if beyond else "(within the seed scatter)"))


def trend_with_unit(t, stat, axis, what, unit):
    text = trend(t, stat, axis, what)
    return text if "fewer than" in text else text.replace(" from ", f" {unit} from ", 1)


def law_check(runs, preset, axis="motion.speed_rpm",
              labels=("the linear law", "Hertz-Mindlin")):
    """The runs of another contact law (configs/sweeps/choke_linear.yaml: the paper's
    linear law at the rock's E, one seed a setting) against the choke preset's seeds
    (its by_setting table) at the same settings. A run's value agrees when it lies within
    the preset seeds' span widened by that span's width on each side (the combined-range
    rule of results/fidelity_memory, taking the run to scatter as the seeds do). The trend
    from the lowest to the highest setting is kept when it has the same sign under both
    laws, and its size agrees when the two changes differ by at most twice the preset's
    ranges at both settings summed (the runs again taken to scatter as its seeds). labels:
    the two laws' names for the text. Returns (table, lines); the table's columns
    <stat>_run, <stat>_preset_mean, _min, _max, <stat>_agrees, cpu_ratio."""
    runs = runs[runs["stop_reason"].astype(str).eq("steady state measured")]
    run_at = runs.groupby(axis).mean(numeric_only=True)
    preset_at = preset.set_index(axis)
    rows = []
    for value in sorted(set(run_at.index) & set(preset_at.index)):
        run, pr = run_at.loc[value], preset_at.loc[value]
        row = {axis: value}
        for stat, _ in CHECK_STATS:
            lo, hi = pr[f"{stat}_min"], pr[f"{stat}_max"]
            row[f"{stat}_run"] = float(run[stat])
            row[f"{stat}_preset_mean"] = pr[stat]
            row[f"{stat}_preset_min"], row[f"{stat}_preset_max"] = lo, hi
            row[f"{stat}_agrees"] = bool(lo - (hi - lo) <= run[stat] <= hi + (hi - lo))
        row["cpu_ratio"] = float(run["cpu_time_s"]) / pr["cpu_time_s"]
        rows.append(row)
    table = pd.DataFrame(rows)
    if len(table) < 1:
        return table, ["(no steady run at a setting the preset's sweep measured)"]
    lines = []
    for _, r in table.iterrows():
        parts = [f"{label} {r[f'{stat}_run']:.4g} against {r[f'{stat}_preset_mean']:.4g} "
                 f"[{r[f'{stat}_preset_min']:.4g}, {r[f'{stat}_preset_max']:.4g}]"
                 + ("" if r[f"{stat}_agrees"] else " (DIFFERS)")
                 for stat, label in CHECK_STATS]
        lines.append(f"- {r[axis]:g}: " + "; ".join(parts)
                     + f"; CPU time {r['cpu_ratio']:.2f}x.")
    if len(table) >= 2:
        first, last = table.iloc[0], table.iloc[-1]
        for stat, label in CHECK_STATS:
            moved = last[f"{stat}_run"] - first[f"{stat}_run"]
            preset_d = last[f"{stat}_preset_mean"] - first[f"{stat}_preset_mean"]
            same = np.sign(moved) == np.sign(preset_d)
            # the combined scatter of the two changes, the runs taken to scatter as the
            # preset's seeds do: twice the preset's ranges at both settings
            noise = 2 * sum(r[f"{stat}_preset_max"] - r[f"{stat}_preset_min"]
                            for r in (first, last))
            lines.append(f"- {label} from {first[axis]:g} to {last[axis]:g}: {moved:+.3g} "
                         f"under {labels[0]}, {preset_d:+.3g} under {labels[1]}: "
                         + ("same sign" if same else "OPPOSITE SIGN")
                         + (", sizes within" if abs(moved - preset_d) <= noise else
                            ", sizes apart by more than")
                         + f" the combined scatter {noise:.3g}")
    return table, lines


def repo_path(path):
    return os.path.relpath(path, os.path.dirname(HERE))


def plot(tables, path, laws=None):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, len(tables), figsize=(5 * len(tables), 7), squeeze=False)
    for c, (name, axis, label, t) in enumerate(tables):
        for r, (stat, ylabel) in enumerate((("capacity_t_h", "capacity (t/h)"),
                                            ("P80_mm", "P80 of the product (mm)"))):
            ax = axes[r][c]
            y = t[stat].to_numpy(float)
            err = np.vstack([y - t[f"{stat}_min"].to_numpy(float),
                             t[f"{stat}_max"].to_numpy(float) - y])
            ax.errorbar(t[axis], y, yerr=err, marker="o", capsize=3)
            ax.set_xlabel(label)
            ax.set_ylabel(ylabel)
            ax.grid(alpha=0.3)
            if r == 0 and (laws or {}).get(name):      # each sweep's law over its column
                ax.set_title(laws[name].replace(" relaxation", "\nrelaxation"), fontsize=9)
    fig.suptitle("Choke-fed crusher at steady state (mean of the seeds, bars: seed range)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# the batch sweeps of results/ that a choke-fed sweep is held against: name -> (axis,
# unit, plural of the setting)
BATCH = {"speed": ("motion.speed_rpm", "rpm", "speeds"),
         "css": ("geometry.css_mm", "mm CSS", "CSS settings")}


def batch_comparison(batch, choke, axis="motion.speed_rpm", unit="rpm", plural="speeds"):
    """A batch sweep's summary (results/speed or results/css) against the choke-fed
    by_setting table at the settings both ran: the change of throughput / capacity and of
    P80 from the lowest to the highest common setting, each against its own seed scatter
    (the sum of the two settings' ranges), and the ratio capacity / batch throughput."""
    stats = ["throughput_t_h", "P80_mm"]
    b = batch.groupby(axis)[stats].agg(["mean", "min", "max"])
    b.columns = [s if f == "mean" else f"{s}_{f}" for s, f in b.columns]   # by_setting's
    c = choke.set_index(axis)
    common = sorted(v for v in set(b.index) & set(c.index)
                    if np.isfinite(c.loc[v, "capacity_t_h"]))
    if len(common) < 2:
        return [f"- (fewer than two {plural} in common with the batch sweep)"]
    lo, hi = common[0], common[-1]

    def move(t, stat):
        d, beyond = change(t, stat, lo, hi)
        return (f"{d:+.3g} ({'beyond' if beyond else 'within'} its seed scatter "
                f"{scatter(t, stat, lo, hi):.3g})")
    bt, bp = move(b, "throughput_t_h"), move(b, "P80_mm")
    ct, cp = move(c, "capacity_t_h"), move(c, "P80_mm")
    ratio = c.capacity_t_h[common] / b.throughput_t_h[common]
    gap = c.P80_mm[common] - b.P80_mm[common]
    return [f"- From {lo:g} to {hi:g} {unit} (the {plural} both ran) the batch throughput "
            f"moves by {bt} t/h, the choke-fed capacity by {ct} t/h; the choke-fed capacity "
            f"is {ratio.min():.2f}-{ratio.max():.2f}x the batch throughput at the same "
            f"setting (a batch's throughput is its mass over the time its last ball takes "
            f"to leave an empty chamber).",
            f"- P80 from {lo:g} to {hi:g} {unit}: batch {bp} mm, choke-fed {cp} mm; at the "
            f"same setting the choke-fed P80 is {gap.min():+.2f} to {gap.max():+.2f} mm from "
            f"the batch's."]


def batch_lines(root, chokes, laws=None):
    """The batch sweeps of results/ (BATCH) against the choke-fed by_setting tables
    ({name: table}) of the same name; laws: {name: law_of} of the choke-fed sweeps."""
    lines = []
    for name, (axis, unit, plural) in BATCH.items():
        path = os.path.join(root, name, "summary.csv")
        if not os.path.exists(path):
            lines += [f"(no batch sweep in results/{name})", ""]
            continue
        s = pd.read_csv(path)
        g = s.groupby(axis)[["throughput_t_h", "P80_mm"]].mean().reset_index()
        readme = os.path.join(root, name, "README.md")
        commit = ""
        if os.path.exists(readme):
            commit = next((ln.strip() for ln in open(readme) if ln.startswith("Commit:")), "")
        config = first_case_config(os.path.join(root, name))
        stiff = "" if config is None else \
            f"E = {youngs_gpa(config):g} GPa; "
        lines += [f"The batch runs of results/{name} (200 balls through an empty chamber; "
                  f"throughput = batch / time the last ball takes; {stiff}"
                  f"{commit or 'commit unknown'}), seed means:", "",
                  md(g, list(g.columns)), ""]
        if name in chokes:
            if (laws or {}).get(name):
                lines += [f"The choke-fed sweep ran {laws[name]}.", ""]
            lines += batch_comparison(s, chokes[name], axis, unit, plural) + [""]
    return lines


def check_lines(out, folder, tables, check):
    """The lines of a check sweep (out/folder, one seed per setting) held against the speed
    sweep's seeds by check(runs, preset) -> (table, lines); the table goes to
    out/<folder>_check.csv. A line saying what is missing when either sweep is."""
    path = os.path.join(out, folder, "summary.csv")
    preset = next((t for name, _, _, t in tables if name == "speed"), None)
    if preset is None or not os.path.exists(path):
        return [f"(not run: {repo_path(path)} or the speed sweep is missing)"]
    table, lines = check(with_case_stats(pd.read_csv(path), os.path.join(out, folder)),
                         preset)
    write_csv(table, os.path.join(out, f"{folder}_check.csv"))
    return lines


def evertsson_lines(found):
    """Evertsson's cone crusher model against what the sweeps found."""
    speed, css = found.get("speed"), found.get("css")
    return ["## Compared with Evertsson's cone crusher model", "",
            "Evertsson's model (Evertsson 2000; the shapes Quist & Evertsson 2016 compare DEM "
            "with) predicts, at a fixed CSS, a capacity that first rises with eccentric speed "
            "(more strokes per second) and then falls (a particle has less time to fall "
            "between strokes), while the product keeps getting finer with speed (more "
            "compressions on its way down); and a finer product at a smaller CSS. Here:", "",
            f"- Capacity against speed: {speed['capacity'] if speed else 'not run'}.",
            f"- Product against speed: {speed['p80'] if speed else 'not run'}.",
            f"- Product against CSS: {css['p80'] if css else 'not run'}.",
            f"- Capacity against CSS: {css['capacity'] if css else 'not run'}.", ""]


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "choke")
    tables, lines, found, laws = [], [], {}, {}
    for name, axis, label in SWEEPS:
        path = os.path.join(out, name, "summary.csv")
        if not os.path.exists(path):
            lines += [f"## Against {label}", "", f"(not run: {repo_path(path)} is missing)", ""]
            continue
        t = by_setting(with_case_stats(pd.read_csv(path), os.path.join(out, name)), axis)
        write_csv(t, os.path.join(out, f"settings_{name}.csv"))
        tables.append((name, axis, label, t))
        found[name] = dict(capacity=capacity_shape(t, axis),
                           p80=trend_with_unit(t, "P80_mm", axis, "P80", "mm"))
        cols = [axis, "seeds", "steady_seeds"] + [c for c in STATS if c != "capacity_ci_t_h"]
        laws[name] = law_of(os.path.join(out, name))
        lines += [f"## Against {label}", "", f"Its cases ran {laws[name] or 'an unknown law'} "
                  "(cases/case_000/config_resolved.yaml).", "", md(t, cols), "",
                  f"- Capacity: {found[name]['capacity']}.",
                  f"- {found[name]['p80']}.",
                  f"- {trend_with_unit(t, 'specific_energy_kwh_t', axis, 'Specific energy', 'kWh/t')}.",
                  ""]
    if tables:
        plot(tables, os.path.join(out, "choke.png"), laws)
    banner = mixed_banner(laws)
    checks = check_lines(out, "linear", tables, law_check)
    lines += ["## The choke preset's contact law", "",
              "configs/choke.yaml runs Hertz-Mindlin at the rock's own E = 70 GPa, the batch "
              "sweeps' law (configs/fast.yaml, chosen in results/fidelity_memory on every "
              "finding). configs/sweeps/choke_linear.yaml runs the speed sweep's two extreme "
              "speeds under the paper's linear law at the same E (seed 1) to measure what the "
              "law changes. Each line: the linear run's value against the preset's seeds' mean "
              "[min, max]; DIFFERS where it lies outside that span widened by its width on "
              "each side (linear_check.csv: _run is the linear run's, _preset the preset "
              "seeds').", ""] + checks + [""]
    run_md = os.path.join(out, "run.md")
    head = open(run_md).read().rstrip() + "\n\n" if os.path.exists(run_md) else ""
    text = "\n".join(
        ["# Choke-fed capacity sweeps (issue 17)", "",
         head + "Made by results/run_choke.sh (the sweeps) and "
         "`python results/choke_report.py " + os.path.relpath(out, os.path.dirname(HERE)) + "` "
         "(this README, settings_*.csv, choke.png) from the sweeps' summary.csv. Each case "
         "runs configs/choke.yaml at one setting and seed until the exit flow and hold-up are "
         "steady, then measures a window of whole gyrations (docs/choke.md); only cases that "
         "measured their window count in the means (steady_seeds). Ranges over the seeds "
         "are in settings_*.csv (columns _min, _max); a change counts only beyond the sum of "
         "the two settings' ranges.", "",
         "choke.png: capacity and P80 against speed and CSS (seed mean, bars: seed range).", ""]
        + banner + evertsson_lines(found) + lines + ["## Against the batch runs", ""]
        + batch_lines(os.path.dirname(out), {name: t for name, _, _, t in tables}, laws)) + "\n"
    write_text(text, os.path.join(out, "README.md"))
    print(text)


if __name__ == "__main__":
    main()
