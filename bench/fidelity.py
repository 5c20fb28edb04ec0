"""The paper's findings at its fidelity and with each preset candidate (issue 14).

For each of the paper's six sweeps (CSS, speed, split, sigma0, b, m) its two
extreme settings run over the same replicate seeds from configs/paper.yaml
(E = 70 GPa, dt safety 0.2, the default relaxation), once per preset:
'paper' (no change) and each candidate (E and dt safety changed, e.g. the fast
preset's E = 5 GPa, dt 0.5); the strength findings also with the paper's freeze
('paper_freeze'). An effect is the change of a statistic from the first to the
second setting (means over seeds); it counts only when it exceeds the combined
seed range (range at the first setting + range at the second). A preset keeps a
finding when every effect has the same sign as at the paper's fidelity, or both
are within their scatter, and the sizes agree within the combined ranges; a
candidate of another contact law (Hertz-Mindlin) need only not contradict the
paper's fidelity's fines effects in sign (verdicts: keeps_law).

    python bench/fidelity.py --out results/fidelity_memory --jobs 2
    python bench/fidelity.py --out results/fidelity_memory --presets paper fast --findings css

Each setting of each finding and preset is its own case set (folder
<preset>_<finding>_lo or _hi), so that two processes can share the work
(--settings lo / hi); every case goes through the sweep runner (--resume is
implied: rerun the same command to finish an interrupted table). --compare-only
writes effects.csv, cases.csv and a README generated from them into --out, over the
presets it names (a run writes them too with --tables: a run of one preset's case
sets would otherwise replace tables made over several, and the README's package
commit that results/reuse_cases.py reads).
"""
import argparse
import functools
import os
import subprocess
import time

import numpy as np
import pandas as pd
import yaml

from taichi_crusher import findings, psd as stats, sweep
from taichi_crusher.io import write_csv, write_text
import mechanism
import relaxation
from relaxation import md
from throughput import commit as this_commit
from throughput import machine

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
#: finding: (key, first setting, second setting, what the paper reports), from the one
#: list of the paper's findings (taichi_crusher/findings.py)
FINDINGS = {n: (f.key, f.first, f.second, f.paper) for n, f in findings.FINDINGS.items()}
STRENGTH = findings.STRENGTH
PRESETS = {
    "paper": {},
    "paper_freeze": {"breakage.relaxation": "freeze", "breakage.max_events": 5000},
    # the strength findings again with fragments at full size from birth (issue 30 item 4;
    # the same cases as 'paper' since memory is the default, eeb2c58)
    "paper_memory": {"breakage.relaxation": "memory"},
    # the rock's own elasticity: Hertz-Mindlin at the same E (issue 29 item 7)
    "paper_hertz": {"contact.model": "hertz_mindlin"},
    # Hertz-Mindlin at the sweep preset's step (dt 0.5 of the critical one): the cheapest
    # candidate once fragments are at full size (issue 30 item 5's rerun)
    "hertz_dt05": {"contact.model": "hertz_mindlin", "numerics.dt_safety": 0.5},
    "fast": {"material.youngs_modulus_gpa": 5, "numerics.dt_safety": 0.5},
    "E70_dt05": {"numerics.dt_safety": 0.5},
    "E10_dt05": {"material.youngs_modulus_gpa": 10, "numerics.dt_safety": 0.5},
    "E20_dt05": {"material.youngs_modulus_gpa": 20, "numerics.dt_safety": 0.5},
    "E40_dt05": {"material.youngs_modulus_gpa": 40, "numerics.dt_safety": 0.5},
}
#: presets that change the relaxation, not the speed: they run the strength findings only
#: and are no candidate for the sweeps' preset
RELAXATIONS = ("paper_freeze", "paper_memory")
STATS = ("P50_mm", "P80_mm", "passing_8mm", "passing_finest", "events")
MECH_COLS = ["folder", "setting", "seeds", "events", "nip_pct", "one_wall_pct", "bed_pct",
             "settling_pct", "closing_pct", "q_over_threshold_median", "q_over_threshold_gt2_pct",
             "compression_needed_um_median", "local_stroke_mm_median",
             "needed_over_stroke_median", "needed_over_stroke_max", "height_mm_median"]


SETTINGS = ("lo", "hi")


def folder_name(preset, finding, which):
    """The case set of one setting ('lo': the first, 'hi': the second) of a finding."""
    return f"{preset}_{finding}_{which}"


@functools.lru_cache(maxsize=None)
def base_value(key):
    """The value of a dotted key in configs/paper.yaml (None where it is not there; read
    once per key: every case folder's name asks)."""
    with open(os.path.join(ROOT, "configs", "paper.yaml")) as fh:
        node = yaml.safe_load(fh)
    for part in key.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return node


def setting_value(finding, which):
    _, lo, hi, _ = FINDINGS[finding]
    return lo if which == "lo" else hi


def is_reference(finding, which):
    """True when the setting is configs/paper.yaml's own value (its reference case)."""
    base = base_value(FINDINGS[finding][0])
    value = setting_value(finding, which)
    if isinstance(value, str) or base is None:
        return value == base
    return bool(np.isclose(float(value), float(base)))


def canonical(preset, finding, which):
    """The (finding, setting) whose case set holds this setting's cases. The reference
    case is the same case for every finding that has it as a setting (split triple and
    m 2.65): it runs once, under the first such finding the preset runs."""
    if not is_reference(finding, which):
        return finding, which
    for f in FINDINGS:
        if preset in RELAXATIONS and f not in STRENGTH:
            continue
        for w in SETTINGS:
            if is_reference(f, w):
                return f, w
    return finding, which


def case_folder(out, preset, finding, which):
    return os.path.join(out, folder_name(preset, *canonical(preset, finding, which)))


def run_case_set(preset, finding, which, seeds, out, jobs):
    finding, which = canonical(preset, finding, which)
    key, lo, hi, _ = FINDINGS[finding]
    name = folder_name(preset, finding, which)
    path = os.path.join(out, f"{name}.sweep.yaml")
    spec = {"base": os.path.relpath(os.path.join(ROOT, "configs", "paper.yaml"), out),
            "axes": {key: [lo if which == "lo" else hi]}, "seeds": list(seeds),
            "set": {"numerics.kernel_mode": "serial", **PRESETS[preset]}}
    os.makedirs(out, exist_ok=True)
    with open(path, "w") as fh:
        yaml.safe_dump(spec, fh, sort_keys=False)
    sweep.run(sweep.Sweep(path), os.path.join(out, name), jobs=jobs, resume=True, progress=False)


def cases(out, preset, finding, which, finest):
    """One row per case: setting, seed, outcome and the statistics from product.csv."""
    folder = case_folder(out, preset, finding, which)
    s, _ = mechanism.finished_cases(folder)
    rows = []
    for _, r in s.iterrows():
        prod = pd.read_csv(os.path.join(folder, "cases", r["case"], "product.csv"))
        d, m = prod["diameter_mm"].to_numpy(), prod["mass_kg"].to_numpy()
        ok = not str(r["stop_reason"]).startswith("error")
        rows.append(dict(preset=preset, finding=finding, setting=setting_value(finding, which),
                         seed=r["seed"],
                         finished=ok, P50_mm=r["P50_mm"], P80_mm=r["P80_mm"],
                         passing_8mm=float(stats.passing(d, m, [8.0])[0]) if len(d) else np.nan,
                         passing_finest=float(stats.passing(d, m, [finest])[0])
                         if len(d) else np.nan,
                         events=r["breakage_events"], cpu_s=r["cpu_time_s"],
                         wall_s=r["wall_time_s"]))
    return pd.DataFrame(rows)


FREEZE_COLS = ["set", "seed", "outcome", "simulated_s", "mantle_s", "events", "freezes",
               "relaxed", "jammed", "cycle_cap", "first_unrelaxed_s",
               "stop_after_first_unrelaxed_s", "median_left_over_parents_jammed",
               "freeze_wall_share", "cpu_s"]


def freeze_table(out, done):
    """One row per case of the paper_freeze case sets (bench/relaxation.py freeze_cases:
    when it stopped, how long after the mantle started, what its freezes did), with how
    it ended: 'cascade' when it stopped at breakage.max_events."""
    frames = []
    for name in dict.fromkeys(os.path.basename(case_folder(out, pr, f, w))
                              for pr, f, w in done if pr == "paper_freeze"):
        t = relaxation.freeze_cases(out, name)
        stop = t["stop_reason"]
        t["outcome"] = np.where(stop.str.contains("breakage cascade"), "cascade",
                                np.where(stop.str.startswith("error"), stop.str[:60],
                                         "finished"))
        t["stop_after_first_unrelaxed_s"] = t["simulated_s"] - t["first_unrelaxed_s"]
        frames.append(t.assign(set=name))
    return pd.concat(frames, ignore_index=True)[FREEZE_COLS] if frames else pd.DataFrame()


def freeze_text(t):
    """What the freeze cases did, in one paragraph computed from freeze_table."""
    if not len(t):
        return "not run"
    casc = t[t["outcome"] == "cascade"]
    text = (f"{len(casc)} of {len(t)} cases stopped in a breakage cascade, more than "
            f"breakage.max_events = {PRESETS['paper_freeze']['breakage.max_events']} events")
    if len(casc):
        early = casc["mantle_s"] == 0            # the mantle had not started: settling
        late = casc[~early]
        text += f" ({int(early.sum())} during settling in the feed bin"
        if len(late):
            text += (f", {len(late)} {late['mantle_s'].min():.3f}-{late['mantle_s'].max():.3f}"
                     f" s after the mantle started")
        lag = np.nanmax(casc["stop_after_first_unrelaxed_s"])
        text += (f"), {int(casc['events'].min())}-{int(casc['events'].max())} events, each "
                 + ("in the same instant as its first freeze that did not relax (the freezes "
                    "of a cascade follow one another without advancing time)" if lag < 1e-9
                    else f"within {lag:.4f} s of simulated time after its first freeze that "
                         f"did not relax"))
    done = t[t["outcome"] == "finished"]
    text += f"; {len(done)} finished" + (
        f" ({', '.join(sorted(set(done['set'])))})" if len(done) else "") + "."
    return text


def spread(values):
    """Seed range (max - min); NaN from a single seed (its scatter is unknown)."""
    return float(np.ptp(values)) if len(values) > 1 else np.nan


def at_setting(column, value):
    """Rows whose setting is value (numbers compared as numbers: 12 == 12.0)."""
    if isinstance(value, str):
        return column.astype(str) == value
    return np.isclose(pd.to_numeric(column, errors="coerce"), float(value))


def effects(table):
    """Per preset and finding: each statistic's change from the first setting to
    the second (means over finished seeds) and the combined seed range."""
    rows = []
    for (preset, finding), g in table.groupby(["preset", "finding"], sort=False):
        key, lo, hi, _ = FINDINGS[finding]
        a = g[at_setting(g["setting"], lo) & g["finished"]]
        b = g[at_setting(g["setting"], hi) & g["finished"]]
        row = dict(preset=preset, finding=finding, change=f"{key} {lo} -> {hi}",
                   seeds=f"{len(a)}+{len(b)}", failed=int((~g["finished"]).sum()),
                   cpu_s_per_case=g["cpu_s"].mean())
        for col in STATS:
            row[col] = b[col].mean() - a[col].mean()
            row[f"{col}_scatter"] = spread(a[col]) + spread(b[col]) if len(a) and len(b) \
                else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


#: the fines statistics: under another contact law their effects are read by sign alone
#: (keeps_law): the law changes how much fine product a setting makes, not the finding
FINES = ("passing_8mm", "passing_finest")


def verdicts(eff):
    """Per candidate preset and finding: does it keep every effect of 'paper'?

    keeps_all, the strict reading: every statistic's effect has the reference's sign (or
    both lie within their scatter) and a size within the two scatters summed. keeps_law,
    the reading for a candidate of another contact law (issue 29 item 7: its fines are
    reported, not required): P50, P80 and events as strictly; a fines effect only must not
    contradict the reference's, that is, not lie beyond both scatters with the other
    sign."""
    rows = []
    ref = eff[eff["preset"] == "paper"].set_index("finding")
    for _, r in eff[eff["preset"] != "paper"].iterrows():
        if r["finding"] not in ref.index:
            continue
        p = ref.loc[r["finding"]]
        if any(np.isnan(x[c]) or np.isnan(x[f"{c}_scatter"]) for x in (p, r) for c in STATS):
            continue                 # not measured yet: a setting not run, or one seed of it
        keeps, law = [], []
        for col in STATS:
            real_p = abs(p[col]) > p[f"{col}_scatter"]
            real_c = abs(r[col]) > r[f"{col}_scatter"]
            same_sign = np.sign(p[col]) == np.sign(r[col]) or not (real_p or real_c)
            size = abs(r[col] - p[col]) <= p[f"{col}_scatter"] + r[f"{col}_scatter"]
            keeps.append(bool(same_sign and size))
            contradicts = real_p and real_c and np.sign(p[col]) != np.sign(r[col])
            law.append(not contradicts if col in FINES else keeps[-1])
        rows.append(dict(preset=r["preset"], finding=r["finding"],
                         **{f"keeps_{c}": k for c, k in zip(STATS, keeps)},
                         keeps_all=all(keeps), keeps_law=all(law)))
    return pd.DataFrame(rows)


def paper_verdicts(eff):
    """Per preset, finding and judged statistic: the effect against the paper's sign
    (taichi_crusher/findings.py: reproduced only beyond the seed scatter)."""
    rows = []
    for _, r in eff.iterrows():
        for col, sign in findings.FINDINGS[r["finding"]].signs:
            rows.append(dict(preset=r["preset"], finding=r["finding"], change=r["change"],
                             seeds=r["seeds"], statistic=col, effect=r[col],
                             scatter=r[f"{col}_scatter"],
                             verdict=findings.verdict(r[col], r[f"{col}_scatter"], sign)))
    return pd.DataFrame(rows)


RANK_STATS = ("P50_mm", "P80_mm", "events", "passing_8mm")


def rankings(eff):
    """Per preset that ran all three strength findings: |effect| (scatter) of b, sigma0
    and m per statistic, the order found and whether it is the paper's (b > sigma0 > m,
    each step beyond the two scatters)."""
    return pd.DataFrame([dict(preset=preset, statistic=r["statistic"],
                              **{n: findings.sized(v) for n, v in r["sizes"].items()},
                              order_found=r["order_found"], verdict=r["verdict"])
                         for preset, g in eff.groupby("preset", sort=False)
                         for r in findings.ranking(g, RANK_STATS)])


def levels(table):
    """Per candidate preset, finding and setting: each statistic's mean minus the mean
    at the paper's fidelity, and whether it lies within the two seed ranges summed
    (the fines test of issue 14: a preset's fines within the reference's scatter)."""
    rows = []
    done = table[table["finished"]]
    ref = done[done["preset"] == "paper"]
    for (preset, finding), g in done[done["preset"] != "paper"].groupby(["preset", "finding"],
                                                                          sort=False):
        r = ref[ref["finding"] == finding]
        if r.empty:
            continue
        for value in FINDINGS[finding][1:3]:
            a, b = g[at_setting(g["setting"], value)], r[at_setting(r["setting"], value)]
            if a.empty or b.empty:
                continue
            row = dict(preset=preset, finding=finding, setting=value)
            for col in STATS:
                diff = a[col].mean() - b[col].mean()
                row[f"{col}_diff"] = diff
                row[f"{col}_within"] = bool(abs(diff) <= spread(a[col]) + spread(b[col]))
            rows.append(row)
    return pd.DataFrame(rows)


def changes_law(preset):
    """True for a candidate that changes the contact law (Hertz-Mindlin for the paper's
    linear springs): other physics, not an approximation of the paper's fidelity."""
    return "contact.model" in PRESETS.get(preset, {})


def preset_choice(table, ver, lev):
    """Per candidate preset: the findings judged against the paper's fidelity and those
    it keeps (every statistic, verdicts), the settings whose fines (% passing 8 mm and
    the finest sieve) agree with the paper's within the two seed ranges summed (levels),
    and its speed-up: the paper's CPU time over the candidate's on the cases both ran
    (same finding, setting and seed).

    Chosen, among the candidates that keep the paper's linear law: the fastest judged on
    every finding that keeps them all with its fines in agreement at every setting. A
    candidate that changes the law (Hertz-Mindlin, changes_law) is another physics, whose
    fines may differ from the linear law's by that physics: it is chosen over that linear
    preset when it is judged on every finding, keeps every finding the linear preset
    keeps, and is faster (issue 29 item 7); its fines are reported, not required (its
    findings read by verdicts' keeps_law: fines effects by sign alone). While
    no linear candidate qualifies, the law is held against the linear candidate judged on
    every finding that keeps the most; None while no candidate qualifies so."""
    done = table[table["finished"]]
    ref = done[done["preset"] == "paper"].set_index(["finding", "setting", "seed"])["cpu_s"]
    rows, kept = [], {}
    for preset in [p for p in PRESETS if p not in ("paper",) + RELAXATIONS]:
        mine = done[done["preset"] == preset].set_index(["finding", "setting", "seed"])["cpu_s"]
        if mine.empty:
            continue
        both = mine.index.intersection(ref.index)
        v = ver[ver["preset"] == preset] if len(ver) else ver
        lv = lev[lev["preset"] == preset] if len(lev) else lev
        lost = [f"{r['finding']}: {c[6:]}" for _, r in v.iterrows()
                for c in (f"keeps_{s}" for s in STATS) if not r[c]]
        fines = (lv["passing_8mm_within"] & lv["passing_finest_within"]) if len(lv) else []
        # what a candidate keeps: strictly for a linear one; for another law its fines
        # by sign alone (verdicts: keeps_law)
        rule = "keeps_law" if changes_law(preset) else "keeps_all"
        kept[preset] = set(v.loc[v[rule], "finding"]) if len(v) else set()
        strict = set(v.loc[v["keeps_all"], "finding"]) if len(v) else set()
        rows.append(dict(preset=preset, settings=", ".join(f"{k}={x}" for k, x in
                                                           PRESETS[preset].items()),
                         law="changed" if changes_law(preset) else "linear",
                         findings_judged=len(v), findings_kept=len(kept[preset]),
                         kept="; ".join(f for f in FINDINGS if f in kept[preset]),
                         kept_strictly="; ".join(f for f in FINDINGS if f in strict),
                         not_kept="; ".join(lost),
                         fines_settings=len(lv), fines_within=int(np.sum(fines)),
                         fines_outside="; ".join(f"{r['finding']} {r['setting']}" for
                                                 (_, r), ok in zip(lv.iterrows(), fines)
                                                 if not ok),
                         common_cases=len(both),
                         speedup_cpu=float(ref[both].sum() / mine[both].sum())
                         if len(both) else np.nan))
    choice = pd.DataFrame(rows)
    if choice.empty:
        return choice, None
    judged = choice["findings_judged"] == len(FINDINGS)
    linear = choice["law"] == "linear"
    ok = choice[linear & judged & (choice["findings_kept"] == len(FINDINGS))
                & (choice["fines_within"] == choice["fines_settings"])]
    chosen = ok.sort_values("speedup_cpu").iloc[-1]["preset"] if len(ok) else None
    # the linear preset another law is held against: the chosen one, else (none keeps every
    # finding with its fines) the linear candidate judged on every finding that keeps the
    # most of them, the fastest among those
    full = choice[linear & judged].sort_values(["findings_kept", "speedup_cpu"])
    against = chosen if chosen is not None else (full.iloc[-1]["preset"] if len(full) else None)
    if against is not None:
        lin = choice.set_index("preset").loc[against]
        laws = choice[~linear & judged & (choice["speedup_cpu"] > lin["speedup_cpu"])]
        laws = laws[[kept[against] <= kept[p] for p in laws["preset"]]]
        if len(laws):
            chosen = laws.sort_values("speedup_cpu").iloc[-1]["preset"]
    choice["chosen"] = choice["preset"] == chosen
    return choice, chosen


def choice_text(choice, chosen):
    if choice.empty:
        return "No candidate preset has run yet."
    if chosen is not None:
        r = choice.set_index("preset").loc[chosen]
        if r["law"] == "changed":
            return (f"Chosen: **{chosen}** ({r['settings']}): another contact law, judged on "
                    f"all {len(FINDINGS)} findings; it keeps every finding the "
                    f"linear preset it is held against keeps (it keeps {r['kept']}, its "
                    f"fines effects read by sign; strictly: {r['kept_strictly'] or 'none'}) and is "
                    f"{r['speedup_cpu']:.1f}x faster than the paper's fidelity in CPU time "
                    f"({r['common_cases']} cases run by both); its fines agree with the "
                    f"paper's fidelity's at {r['fines_within']} of {r['fines_settings']} settings "
                    f"(outside: {r['fines_outside'] or 'none'}), a difference of the law, "
                    f"reported, not required.")
        return (f"Chosen: **{chosen}** ({r['settings']}): it keeps all {len(FINDINGS)} "
                f"findings, its fines agree with the paper's fidelity within the seed ranges at "
                f"all {r['fines_settings']} settings compared, and it is {r['speedup_cpu']:.1f}x "
                f"faster than the paper's fidelity in CPU time ({r['common_cases']} cases "
                f"run by both).")
    return ("No linear candidate yet keeps every finding with its fines in agreement with "
            "the paper's fidelity (or the paper's fidelity, or the candidate, has not run every "
            "finding yet: findings_judged): see the columns not_kept and fines_outside. A "
            "candidate of another contact law is judged against the chosen linear preset, "
            "or without one against the linear candidate judged on every finding that keeps "
            "the most.")


def plot_effects(eff, path):
    """effects.png: each finding's effect on P50, P80, % passing 8 mm and events, one
    bar per preset, the combined seed scatter as its error bar."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cols = ("P50_mm", "P80_mm", "passing_8mm", "events")
    findings = [f for f in FINDINGS if f in set(eff["finding"])]
    presets = [p for p in PRESETS if p in set(eff["preset"])]
    fig, axes = plt.subplots(1, len(cols), figsize=(4 * len(cols), 0.6 * len(findings) + 1.8))
    width = 0.8 / max(len(presets), 1)
    for ax, col in zip(axes, cols):
        for k, preset in enumerate(presets):
            e = eff[eff["preset"] == preset].set_index("finding").reindex(findings)
            pos = np.arange(len(findings)) + (k - (len(presets) - 1) / 2) * width
            ax.barh(pos, e[col], width, xerr=e[f"{col}_scatter"], label=preset, capsize=2)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_yticks(np.arange(len(findings)))
        ax.set_yticklabels([f"{f}\n{FINDINGS[f][1]} -> {FINDINGS[f][2]}" for f in findings],
                           fontsize=7)
        ax.set_title(f"change in {col}", fontsize=9)
        ax.invert_yaxis()
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def package_note(runs_commit):
    """Where the cases ran at another commit: whether its package is this one's."""
    if not runs_commit:
        return ""
    same = subprocess.run(["git", "diff", "--quiet", runs_commit, "--", "taichi_crusher"],
                          cwd=ROOT).returncode == 0
    return (f"The cases ran with the package at commit {runs_commit}; "
            + ("taichi_crusher/ is the same at both commits." if same else
               "**taichi_crusher/ differs between the two commits: rerun the cases.**"))


def reference_cases(effects_csv, names):
    """The paper's-fidelity cases (preset 'paper') of the findings in names from the
    cases.csv beside another folder's effects.csv: its effects, levels and CPU times then
    stand beside this folder's presets as if they had run here."""
    ref = pd.read_csv(os.path.join(os.path.dirname(effects_csv), "cases.csv"))
    return ref[(ref["preset"] == "paper") & ref["finding"].isin(names)]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", required=True)
    p.add_argument("--presets", nargs="+", default=["paper", "paper_freeze", "fast"],
                   choices=list(PRESETS))
    p.add_argument("--findings", nargs="+", default=list(FINDINGS), choices=list(FINDINGS))
    p.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=SETTINGS,
                   help="which of each finding's two settings to run (each is its own case "
                        "set, so two processes can run the two at once)")
    p.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    p.add_argument("--finest-mm", type=float, default=4.0,
                   help="the fine sieve reported beside 8 mm (the finest one that carries "
                        "mass at the paper's fidelity)")
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--compare-only", action="store_true")
    p.add_argument("--tables", action="store_true",
                   help="after running, write the tables over the presets run (--compare-only "
                        "writes them without running)")
    p.add_argument("--reference", default=None, metavar="EFFECTS.csv",
                   help="another folder's effects.csv: the 'paper' rows (the paper's fidelity) "
                        "of the cases.csv beside it join this one's cases for the comparisons, "
                        "for the findings run here")
    p.add_argument("--runs-commit", default=None,
                   help="with --compare-only: the commit whose package ran the cases (the "
                        "README checks that taichi_crusher/ is the same at this commit)")
    args = p.parse_args()
    started = time.time()
    plan = [(pr, f, w) for pr in args.presets for f in args.findings for w in args.settings
            if pr not in RELAXATIONS or f in STRENGTH]
    if not args.compare_only:
        for preset, finding, which in plan:
            run_case_set(preset, finding, which, args.seeds, args.out, args.jobs)
            print(f"{preset} {finding} {which}: done", flush=True)
        if not args.tables:
            print(f"tables not written: python {os.path.relpath(__file__)} --out {args.out} "
                  f"--presets ... --compare-only --runs-commit <commit>")
            return
    done = [(pr, f, w) for pr, f, w in plan
            if os.path.exists(os.path.join(case_folder(args.out, pr, f, w), "sweep_resolved.yaml"))
            and len(mechanism.finished_cases(case_folder(args.out, pr, f, w))[0])]
    if not done:
        print("no finished case set yet")
        return
    table = pd.concat([cases(args.out, pr, f, w, args.finest_mm) for pr, f, w in done],
                      ignore_index=True)
    if args.reference and "paper" not in set(table["preset"]):
        table = pd.concat([reference_cases(args.reference, set(table["finding"])), table],
                          ignore_index=True)
    eff = effects(table)
    ver = verdicts(eff)
    judged, ranked = paper_verdicts(eff), rankings(eff)
    lev = levels(table)
    mech_cases, mech_events = [], []
    # the freeze's cascades are how those runs failed, not breakages of a run that made
    # a product: they have their own section (freeze_table)
    for folder in dict.fromkeys(case_folder(args.out, pr, f, w) for pr, f, w in done
                                if pr != "paper_freeze"):
        rows, frames = mechanism.folder_rows(folder)
        mech_cases += rows
        mech_events += frames
    mech = mechanism.by_setting(pd.DataFrame(mech_cases))
    write_csv(pd.DataFrame(mech_cases), os.path.join(args.out, "mechanism_cases.csv"))
    write_csv(mech, os.path.join(args.out, "mechanism.csv"))
    write_csv(pd.concat(mech_events, ignore_index=True),
              os.path.join(args.out, "mechanism_events.csv"))
    write_csv(table, os.path.join(args.out, "cases.csv"))
    frz = freeze_table(args.out, done)
    if len(frz):
        write_csv(frz, os.path.join(args.out, "freeze_cases.csv"))
    write_csv(eff, os.path.join(args.out, "effects.csv"))
    write_csv(ver, os.path.join(args.out, "verdicts.csv"))
    write_csv(judged, os.path.join(args.out, "paper_verdicts.csv"))
    if len(ranked):
        write_csv(ranked, os.path.join(args.out, "ranking.csv"))
    write_csv(lev, os.path.join(args.out, "levels.csv"))
    choice, chosen = preset_choice(table, ver, lev)
    write_csv(choice, os.path.join(args.out, "preset_choice.csv"))
    plot_effects(eff, os.path.join(args.out, "effects.png"))
    print(eff.to_string(index=False))
    cols = ["preset", "finding", "change", "seeds", "failed"]
    for c in STATS:
        cols += [c, f"{c}_scatter"]
    ref_note = (f" The rows of preset paper are from the cases.csv beside {args.reference} "
                f"(the paper's fidelity, run there)." if args.reference and "paper" not in args.presets else "")
    text = f"""# The paper's findings at its fidelity and with preset candidates

Made by `python bench/fidelity.py --out {args.out} --presets {' '.join(args.presets)}
--findings {' '.join(args.findings)} --settings {' '.join(args.settings)} --seeds {' '.join(map(str, args.seeds))} --jobs {args.jobs}{' --compare-only' if args.compare_only else ''}{' --reference ' + args.reference if args.reference else ''}`
at commit {this_commit()} ({time.time() - started:.0f} s wall for this call; machine: {machine()}).
{package_note(args.runs_commit)}{' The case sets were run before by the same command without --compare-only, one (preset, finding, --settings) per call, two calls side by side (each case serial on one core).' if args.compare_only else ''}
Base: configs/paper.yaml (E = 70 GPa, dt safety 0.2, default relaxation); presets:
{'; '.join(f"{k}: {v or 'none'}" for k, v in PRESETS.items() if k in args.presets)}.

Settings: {'; '.join(f"{f} {k} {lo} -> {hi}" for f, (k, lo, hi, _) in FINDINGS.items())}.
sigma0 runs from 10 MPa, not from the sweep's 0.8: one seed at 0.8 MPa and the paper's
fidelity ran 87 CPU-minutes unfinished, more than a whole finding costs here; the 0.8 MPa
setting is in the 5-seed sweep (configs/sweeps/sigma0.yaml).

A setting equal to configs/paper.yaml's own value is its reference case, the same case for
every finding that has it ({', '.join(f"{f} {setting_value(f, w)}" for f in FINDINGS for w in SETTINGS if is_reference(f, w))}): it runs once,
in the folder of the first of them, and every such finding reads it there.

Effect = mean at the second setting - mean at the first, over finished seeds; scatter =
seed range at the first + seed range at the second (blank where a setting has one
finished seed: its scatter is unknown). passing_* in % of the product mass;
passing_finest at {args.finest_mm} mm.

{md(eff, cols)}

effects.png: the same effects as bars, one per preset, error bar = scatter.{ref_note}

## Each effect against the paper

The paper's sign for each statistic (taichi_crusher/findings.py); reproduced only when
the effect has that sign and exceeds its scatter (paper_verdicts.csv).

{md(judged, list(judged.columns)) if len(judged) else ''}

## Ranking of the strength parameters: b > sigma0 > m

|effect| (scatter) per preset that ran all three (ranking.csv).

{md(ranked, list(ranked.columns)) if len(ranked) else 'no preset has run all three yet'}

## The paper's freeze (paper_freeze), case by case

configs/paper.yaml with breakage.relaxation: freeze (docs/breakage.md: time stopped, the
unbroken balls held still while the fragments' overlaps relax, then everything restored),
the strength settings only. {freeze_text(frz)}

{md(frz, FREEZE_COLS) if len(frz) else ''}

freeze_cases.csv holds this table; relaxed / jammed / cycle_cap: how each freeze ended
(bench/relaxation.py); simulated_s: simulated time at the stop; mantle_s: of it, after the mantle
started (0: the case stopped while settling); first_unrelaxed_s: simulated time of the first
freeze that did not end relaxed; median_left_over_parents_jammed: the overlap energy a
jammed freeze leaves its fragments, over the strain energy their parents held when they failed.

## Does each preset keep the paper-fidelity effect?

keeps_all: every effect with the same sign (or both within their scatter) and a size
within the combined scatter. keeps_law: the same, but a fines effect (passing_8mm,
passing_finest) need only not contradict the paper's fidelity's (not beyond both scatters
with the other sign): the reading for a candidate of another contact law.

{md(ver, list(ver.columns)) if len(ver) else 'no candidate run yet'}

## The preset for the sweeps

A candidate of the paper's linear law must keep every finding (above), and its fines (%
passing 8 mm and at the finest sieve) must agree with the paper's fidelity at every setting
within the two seed ranges summed (the table below); of those candidates, the fastest. A
candidate of another contact law (law: changed, Hertz-Mindlin) is other physics, whose fines
may differ by that physics: it replaces that linear preset when it is judged on every
finding, keeps every finding the linear preset keeps and is faster (issue 29 item 7; without
a qualifying linear preset, against the linear candidate judged on every finding that keeps
the most); its fines are reported, not required: its findings are read by keeps_law (kept;
kept_strictly: by keeps_all). not_kept: the statistics each finding loses by the strict
reading. speedup_cpu: the paper's CPU time over the candidate's, on the cases both ran.

{md(choice, list(choice.columns)) if len(choice) else ''}

{choice_text(choice, chosen)}

## Each preset's statistics against the paper's fidelity, setting by setting

Preset mean - paper mean at the same setting; within: inside the two seed ranges summed
(the fines columns are the issue's test "fines within the reference range").

{md(lev, list(lev.columns)) if len(lev) else 'no candidate run yet'}

## Where and how the balls broke (bench/mechanism.py)

Means over the finished seeds, range beside. Shares in % of the events after settling:
nip (touching mantle and concave), one_wall, bed (other balls only); closing: the
mantle was closing on the ball. q_over_threshold: q at breakage over 0.9 x strength
(median; % above 2). needed_over_stroke: the compression to strength between two
walls, both contacts counted (strength x d / E under the linear law), over the local
stroke of the mantle (median; the largest over every seed's crushing events).
height_mm: above the exit plane.

{md(mech, MECH_COLS)}

cases.csv has every case (setting, seed, finished, statistics, CPU and wall time);
mechanism_cases.csv one row per case and mechanism_events.csv one per breakage event.
"""
    write_text(text, os.path.join(args.out, "README.md"))


if __name__ == "__main__":
    main()
