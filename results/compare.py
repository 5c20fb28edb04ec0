"""Check the sweeps in results/ against the paper's findings (physics.md §7).

Reads results/<sweep>/summary.csv and psd.csv for the sweeps that exist and
writes results/paper_checks.md: per setting the mean and the range over the
replicate seeds of P50, P80, breakage events and fines, and for each finding
of the paper whether the effect is there and whether it is larger than the
scatter between seeds (the sum of the seed ranges of the two settings
compared), and whether the three strength parameters rank as the paper says
(b > sigma0 > m in their effect on the product).

    python results/compare.py
"""
import os
import re
import subprocess

import numpy as np
import pandas as pd

from taichi_crusher import sweep
from taichi_crusher.findings import FINDINGS, RANKING, rank_verdict, ranking, sized, verdict

HERE = os.path.dirname(os.path.abspath(__file__))
#: the fidelity folder the sweeps' preset was chosen in (bench/fidelity.py): fragments at
#: full size (relaxation memory), the one rerun of issue 30 item 5
FIDELITY = "fidelity_memory"


def load(name):
    folder = os.path.join(HERE, name)
    if not os.path.exists(os.path.join(folder, "summary.csv")):
        return None
    s = pd.read_csv(os.path.join(folder, "summary.csv"))
    psd = pd.read_csv(os.path.join(folder, "psd.csv"))
    return s, psd


def made_at(name, results=HERE):
    """The commit a results folder's README names (None if it names none)."""
    path = os.path.join(results, name, "README.md")
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        m = re.search(r"[Cc]ommit:?\s+`?([0-9a-f]{7,40})", fh.read())
    return m.group(1) if m else None


#: package changes shown to change no output (results/output_identical.csv: a commit, what
#: it changed, and the evidence: whole cases of results/ run again by it, every table but
#: the timings identical byte for byte). staleness() lets a folder made before them stand.
OUTPUT_IDENTICAL = "output_identical.csv"


def output_identical(results=HERE):
    """The commits results/output_identical.csv records (full or abbreviated hashes)."""
    path = os.path.join(results, OUTPUT_IDENTICAL)
    if not os.path.exists(path):
        return []
    table = pd.read_csv(path, dtype=str)
    missing = {"commit", "change", "evidence"} - set(table.columns)
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(sorted(missing))}")
    empty = table[["commit", "evidence"]].isna().any(axis=1)
    if empty.any():
        raise ValueError(f"{path}: row(s) {list(table.index[empty] + 2)} name no commit "
                         f"or no evidence")
    return [c.strip() for c in table["commit"]]


def _git(root, *args):
    return subprocess.run(["git", *args], cwd=root, capture_output=True, text=True)


def staleness(name, results=HERE):
    """A line saying the folder was made by another package than the checkout's, or ''.

    A folder stands when taichi_crusher/ is unchanged since the commit its README names,
    or when every commit since that touched taichi_crusher/ is recorded in
    results/output_identical.csv."""
    commit = made_at(name, results)
    if commit is None:
        return f"**Stale?** results/{name}/README.md names no commit."
    root = os.path.dirname(results)
    try:
        changed = _git(root, "diff", "--quiet", commit, "--", "taichi_crusher").returncode
    except OSError:
        return ""
    if changed == 0:
        return ""
    if changed != 1:
        return f"**Stale?** commit {commit} is not in this checkout."
    since = _git(root, "rev-list", f"{commit}..HEAD", "--", "taichi_crusher").stdout.split()
    recorded = output_identical(results)
    unrecorded = [c for c in since if not any(c.startswith(r) for r in recorded)]
    if since and not unrecorded:
        return ""
    return (f"**Stale:** made at commit {commit}; taichi_crusher/ has changed since "
            f"(`git diff {commit} -- taichi_crusher`), so these numbers are not what the "
            f"package in this checkout produces.")


def markdown(df):
    head = [df.index.name or ""] + list(df.columns)
    rows = [[str(i)] + [str(v) for v in r] for i, r in zip(df.index, df.to_numpy())]
    return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] +
                     ["| " + " | ".join(r) + " |" for r in rows])


def passing_at(psd, case, size):
    row = psd[(psd["case"] == case) & (np.isclose(psd["sieve_mm"], size))]
    return float(row["product_passing_pct"].iloc[0]) if len(row) else np.nan


def table(s, psd, axis, fines_mm=8.0):
    """Per setting: mean [min, max] over the seeds whose run completed (failed
    runs' partial products are left out and counted)."""
    failed = sweep.failed(s)
    n_failed = s[failed].groupby(axis).size()
    s = s[~failed].copy()
    s[f"passing_{fines_mm:g}mm"] = [passing_at(psd, c, fines_mm) for c in s["case"]]
    cols = ["P50_mm", "P80_mm", "breakage_events", f"passing_{fines_mm:g}mm"]
    g = s.groupby(axis)[cols]
    mean, lo, hi = g.mean(), g.min(), g.max()
    out = pd.DataFrame(index=mean.index)
    for c in cols:
        out[c] = [f"{m:.2f} [{a:.2f}, {b:.2f}]" for m, a, b in zip(mean[c], lo[c], hi[c])]
    out["seeds"] = g.size()
    out = out.reindex(sorted(set(out.index) | set(n_failed.index)))
    out = out.fillna({c: "-" for c in cols}).fillna({"seeds": 0})
    out["seeds"] = out["seeds"].astype(int)
    out["failed"] = n_failed.reindex(out.index, fill_value=0)
    return out, mean, hi - lo


def trend(mean, scatter, col, a, b):
    """Difference mean[b] - mean[a] of column col, and the scatter it is set against
    (NaN when every run of a or b failed)."""
    if a not in mean.index or b not in mean.index:
        return np.nan, np.nan
    diff = float(mean.loc[b, col] - mean.loc[a, col])
    noise = float(scatter.loc[a, col] + scatter.loc[b, col])
    return diff, noise


def weak_rock_note(summary):
    """Why configs/sweeps/sigma0.yaml has no 0.8 MPa, from what bench/weak_rock.py logged
    of one such case (empty when it has not run), beside the simulated time the sweep's
    own cases (summary) took."""
    path = os.path.join(os.path.dirname(HERE), "bench", "results",
                        "weak_rock_case_000.csv")
    if not os.path.exists(path):
        return ""
    w = pd.read_csv(path)
    if w.empty:
        return ""
    first, last = w.iloc[0], w.iloc[-1]
    fed = int(first["balls"])
    return (f" (its cost, bench/results/weak_rock_case_000.csv: at 0.8 MPa and the sweep "
            f"preset, one case had after {last['cpu_s']:.0f} s of CPU simulated "
            f"{last['sim_time_s']:.3f} s, still in phase '{last['phase']}', where the {fed} "
            f"fed balls had become {int(last['balls'])} after {int(last['breakage_events'])} "
            f"breakage events, and its time step had fallen "
            f"{first['dt_s'] / last['dt_s']:.0f}x; the sweep's cases simulated "
            f"{summary['simulated_time_s'].min():.2f}-{summary['simulated_time_s'].max():.2f} s "
            f"each)")


#: why a paper setting is not in its sweep (section lines)
NOT_RUN = {("sigma0", 0.8): weak_rock_note}


#: the paper's strength parameters, strongest first: (name, sweep, key, first, second)
PAPER_RANKING = tuple((n, FINDINGS[n].sweep, FINDINGS[n].key, FINDINGS[n].first,
                       FINDINGS[n].second) for n in RANKING)
RANK_STATS = ("P50_mm", "P80_mm", "breakage_events", "psd_shift_pct")


def psd_shift(psd, s, axis, a, b):
    """Largest difference of the mean % passing between settings a and b over the
    sieves, and the sum of the two seed ranges at that sieve."""
    done = psd.merge(s[["case", axis]], on="case")
    g = done.groupby([axis, "sieve_mm"])["product_passing_pct"]
    mean = g.mean().unstack(0)
    rng = (g.max() - g.min()).unstack(0)
    if a not in mean.columns or b not in mean.columns:
        return np.nan, np.nan
    diff = (mean[b] - mean[a]).to_numpy()
    k = int(np.nanargmax(np.abs(diff)))
    return float(abs(diff[k])), float(rng[a].to_numpy()[k] + rng[b].to_numpy()[k])


def strength_effects(loaded):
    """{parameter: {stat: (|effect|, scatter)}} between the extreme settings of each
    strength sweep; ``loaded``: {sweep name: (summary, psd)} (failed runs left out)."""
    out = {}
    for name, sweep_name, axis, a, b in PAPER_RANKING:
        if loaded.get(sweep_name) is None:
            continue
        s, psd = loaded[sweep_name]
        s = s[~sweep.failed(s)]
        _, mean, scatter = table(s, psd, axis)
        eff = {}
        for col in RANK_STATS[:3]:
            diff, noise = trend(mean, scatter, col, a, b)
            eff[col] = (abs(diff), noise)
        eff["psd_shift_pct"] = psd_shift(psd, s, axis, a, b)
        out[name] = eff
    return out


def ranking_lines(loaded):
    effects = strength_effects(loaded)
    lines = ["## Ranking of the strength parameters: b > sigma0 > m", "",
             "The paper: 'size effect factor b has the greatest influence to the product size "
             "distribution and Weibull modulus m has the least'. Effect of each parameter: the "
             "change between the extreme settings of its sweep (b -0.5 / -1.7, sigma0 10 / 80 "
             "MPa, as at the paper's fidelity; "
             "m 2.65 / 5), in absolute value; psd_shift_pct: the largest difference in % "
             "passing over the sieves. Scatter in brackets (sum of the two settings' seed "
             "ranges). Reproduced when each step of the order exceeds the two scatters.", ""]
    if not effects:
        return lines + ["(no strength sweep run)", ""]
    stale = [sweep_name for _, sweep_name, *_ in PAPER_RANKING
             if sweep_name in loaded and loaded[sweep_name] is not None and staleness(sweep_name)]
    if stale:
        lines += [f"**Mixed commits:** made by another package than this checkout's: "
                  f"results/{', results/'.join(stale)} (see their sections). This ranking is "
                  f"provisional until they are rerun.", ""]
    head = "| statistic | " + " | ".join(n for n, *_ in PAPER_RANKING) + " | order found | verdict |"
    lines += [head, "|" + "---|" * (len(PAPER_RANKING) + 3)]
    for stat in RANK_STATS:
        cells = [f"{effects[n][stat][0]:.2f} ({effects[n][stat][1]:.2f})" if n in effects
                 else "-" for n, *_ in PAPER_RANKING]
        found, text = rank_verdict(effects, stat)
        lines.append(f"| {stat} | " + " | ".join(cells) + f" | {found} | **{text}** |")
    return lines + [""]


#: per finding of results/fidelity_memory (bench/fidelity.py, first setting -> second): the
#: statistics judged and the paper's sign (0: the paper finds little or no effect)
FIDELITY_CHECKS = {n: f.signs for n, f in FINDINGS.items()}


def fidelity_lines():
    """Each finding at the paper's fidelity and with each preset candidate, from
    results/fidelity_memory/effects.csv, and the ranking at the paper's fidelity."""
    path = os.path.join(HERE, FIDELITY, "effects.csv")
    lines = ["## Every finding at the paper's fidelity and with each preset candidate", ""]
    if not os.path.exists(path):
        return lines + ["(results/fidelity_memory not run)", ""]
    eff = pd.read_csv(path)
    note = staleness(FIDELITY)
    lines += [note, ""] if note else []
    lines += ["From results/fidelity_memory/effects.csv (`bench/fidelity.py`; its README has the "
              "command and commit): the two extreme settings of each sweep, 3 seeds, at "
              "configs/paper.yaml (E = 70 GPa, dt safety 0.2) and with each candidate preset. "
              "Effect = mean at the second setting - mean at the first; scatter = sum of the "
              "two seed ranges.", "",
              "| finding | change | preset | seeds | statistic | effect | scatter | verdict |",
              "|---|---|---|---|---|---|---|---|"]
    for finding, checks in FIDELITY_CHECKS.items():
        for _, r in eff[eff["finding"] == finding].iterrows():
            for col, sign in checks:
                if np.isnan(r[col]):
                    failed = int(r.get("failed", 0))
                    cells = "- | - |"
                    text = (f"no finished case at one of the settings{'' if failed else ' yet'} "
                            f"(seeds {r['seeds']}" + (f", {failed} failed)" if failed else ")"))
                else:
                    cells = f"{r[col]:+.2f} | {r[col + '_scatter']:.2f} |"
                    text = verdict(r[col], r[col + '_scatter'], sign)
                lines.append(f"| {finding} | {r['change']} | {r['preset']} | {r['seeds']} | "
                             f"{col} | {cells} {text} |")
    lines.append("")
    rows = ranking(eff[eff["preset"] == "paper"], ("P50_mm", "P80_mm", "events", "passing_8mm"))
    if rows:
        lines += ["Ranking b > sigma0 > m at the paper's fidelity (|effect| (scatter)):", "",
                  "| statistic | b | sigma0 | m | order found | verdict |", "|---|---|---|---|---|---|"]
        lines += [f"| {r['statistic']} | " + " | ".join(map(sized, r["sizes"].values())) +
                  f" | {r['order_found']} | **{r['verdict']}** |" for r in rows]
        lines.append("")
    return lines


def mechanism_lines():
    """Where and how the balls broke at each fidelity case set (results/fidelity_memory/mechanism.csv,
    bench/mechanism.py) and what that says about the strength findings."""
    path = os.path.join(HERE, FIDELITY, "mechanism.csv")
    lines = ["## Mechanism: where and how the balls break", ""]
    if not os.path.exists(path):
        return lines + ["(results/fidelity_memory not run)", ""]
    m = pd.read_csv(path)
    cols = ["folder", "setting", "seeds", "events", "nip_pct", "one_wall_pct", "bed_pct",
            "settling_pct", "q_over_threshold_median", "q_over_threshold_gt2_pct",
            "needed_over_stroke_median", "needed_over_stroke_max", "height_mm_median"]
    shown = m[[c for c in cols if c in m.columns]].copy()
    for c in shown.columns[3:]:
        shown[c] = [f"{v:.3g}" for v in shown[c]]
    lines += ["From the events.csv of every case of results/fidelity_memory (bench/mechanism.py): "
              "shares in % of the breakages after settling (nip: touching mantle and concave; "
              "one_wall; bed: other balls only), % during settling, q at breakage over the "
              "criterion's threshold 0.9 x strength (median, % above 2), the compression a ball "
              "needs to reach its strength, strength x d / (2 E), over the local stroke of the "
              "mantle (median, largest), and the median height above the exit plane.", "",
              markdown(shown.set_index("folder")), ""]
    paper = m[m["folder"].str.contains("/paper_")]
    if len(paper):
        nip = paper["nip_pct"]
        need_med, need_max = paper["needed_over_stroke_median"].max(), \
            paper["needed_over_stroke_max"].max()
        q = paper["q_over_threshold_median"]
        lines += [f"At the paper's fidelity {nip.min():.0f}-{nip.max():.0f} % of the breakages "
                  f"after settling are of balls gripped by mantle and concave, and q at breakage "
                  f"is the threshold itself (median q / threshold {q.min():.4f}-{q.max():.4f}): "
                  f"balls reach their strength gradually as the gap closes on them. The "
                  f"compression that takes a ball to its strength is at most "
                  f"{need_med:.2g} of the local stroke in the median case and {need_max:.2g} at "
                  f"the largest, so a gripped ball breaks whatever its strength within a few "
                  f"micrometres of the closing gap. What the strength parameters can change is "
                  f"how many fragments break again and how many fines they leave, not the size "
                  f"the gap lets through; an effect of strength on P50 and P80 would need a "
                  f"compression comparable to the stroke: a strength-to-stiffness ratio "
                  f"sigma / E about {1 / max(need_max, 1e-12):.0f} times the largest here.", ""]
    lines += stiffness_lines(m, os.path.join(HERE, FIDELITY, "mechanism_events.csv"))
    return lines


#: the statistics the plain summary judges per finding (first setting -> second) and the
#: paper's sign: its figures are PSD curves, so sizes and fines; events say how
SUMMARY_CHECKS = {
    "css": [("P50_mm", +1), ("P80_mm", +1), ("passing_8mm", -1), ("events", -1)],
    "speed": [("P50_mm", -1), ("P80_mm", -1), ("passing_8mm", +1), ("events", +1)],
    "split": [("passing_8mm", -1), ("passing_finest", -1)],
    "sigma0": [("P50_mm", +1), ("P80_mm", +1), ("passing_8mm", -1), ("events", -1)],
    "b": [("P50_mm", +1), ("P80_mm", +1), ("passing_8mm", -1), ("events", -1)],
    "m": [("P50_mm", 0), ("P80_mm", 0), ("passing_8mm", 0), ("events", 0)],
}
PAPER_SAYS = {"css": "larger CSS, coarser product (Fig. 13)",
              "speed": "faster, finer product (Fig. 14)",
              "split": "equal split, far fewer fines (Fig. 15)",
              "sigma0": "stronger rock, coarser product (Fig. 17)",
              "b": "b from -0.5 to -1.7: less breakage, coarser (Fig. 19)",
              "m": "m barely matters (Fig. 20)"}


def plain_verdict(row, checks):
    """One finding's verdict from its effects row: 'reproduced' when every statistic
    checked is (has the paper's sign beyond the seed scatter; for a no-effect finding: does
    not move beyond it), 'partly' naming those that are, 'not reproduced' when none is,
    'not run' without data at both settings."""
    got = {c: verdict(row[c], row[c + "_scatter"], s) for c, s in checks}
    if any(t.startswith("no data") or t.startswith("not judged") for t in got.values()):
        return "not run at both settings yet", got
    yes = [c for c, t in got.items() if t.startswith("reproduced")]
    if len(yes) == len(got):
        return "reproduced", got
    if not yes:
        return "not reproduced", got
    return "partly: as the paper on " + ", ".join(yes) + "; not on " + \
        ", ".join(c for c in got if c not in yes), got


def summary_lines(eff, mech=None, notes=()):
    """The plain account at the top of paper_checks.md: each finding at the paper's
    fidelity (results/fidelity_memory, preset paper), judged on sizes, fines and events; notes:
    sentences from the sweeps' sections that qualify a verdict."""
    lines = ["## Which findings this model reproduces", ""]
    paper = eff[eff["preset"] == "paper"].set_index("finding") if eff is not None else None
    if paper is None or paper.empty:
        return lines + ["(results/fidelity_memory has no case set at the paper's fidelity)", ""]
    lines += ["At the paper's fidelity (configs/paper.yaml: E = 70 GPa, dt safety 0.2), the two "
              "extreme settings of each sweep (results/fidelity_memory/effects.csv; seeds: finished "
              "seeds at each setting). Effect (scatter) per statistic; a statistic counts when "
              "it moves in the paper's direction (for events: more breakage where the paper's "
              "product is finer) beyond the scatter; for m, when it does not move beyond it.", "",
              "| finding | the paper | change | seeds | P50_mm | P80_mm | passing_8mm | "
              "passing_finest | events | verdict |", "|---|---|---|---|---|---|---|---|---|---|"]
    partly = []
    for f, checks in SUMMARY_CHECKS.items():
        if f not in paper.index:
            lines.append(f"| {f} | {PAPER_SAYS[f]} | - | - | - | - | - | - | - | not run |")
            continue
        r = paper.loc[f]
        text, got = plain_verdict(r, checks)
        cells = [f"{r[c]:+.2f} ({r[c + '_scatter']:.2f})" if not np.isnan(r[c]) else "-"
                 for c in ("P50_mm", "P80_mm", "passing_8mm", "passing_finest", "events")]
        lines.append(f"| {f} | {PAPER_SAYS[f]} | {r['change']} | {r['seeds']} | " +
                     " | ".join(cells) +
                     f" | **{text}** |")
        kept = {c for c, t in got.items() if t.startswith("reproduced")}
        if f in ("sigma0", "b") and kept and kept <= {"passing_8mm", "events"}:
            partly.append(f)
    lines.append("")
    lines += [f"- {n}" for n in notes] + ([""] if notes else [])
    if partly and mech is not None and len(mech):
        m = mech[mech["folder"].str.contains("/paper_") & ~mech["folder"].str.contains("freeze")]
        lines += [f"Why {' and '.join(partly)} move{'s' if len(partly) == 1 else ''} the breakage and the fines but not P50 and "
                  f"P80 (section Mechanism): at the paper's fidelity "
                  f"{m['nip_pct'].min():.0f}-{m['nip_pct'].max():.0f} % of the breakages after "
                  f"settling are of balls gripped between mantle and concave. Such a ball reaches "
                  f"its strength after a compression of at most "
                  f"{m['needed_over_stroke_max'].max():.4f} of the local stroke (largest over "
                  f"the case sets), so it breaks whatever its strength, and the gap, not the "
                  f"rock, sets the product's coarse end. The strength decides how many fragments "
                  f"break again outside the nip, which is the fines.", ""]
    return lines


def stiffness_lines(m, events_path=None):
    """What a softer preset changes: events per case in the nip and at one wall, per
    setting, for the paper's fidelity and every candidate that ran the same setting."""
    m = m.copy()
    # folders are <preset>_<finding>_<lo|hi> (bench/fidelity.py); findings have no "_"
    parts = m["folder"].str.split("/").str[-1].str.rsplit("_", n=2)
    m["preset"] = parts.str[0]
    m["set"] = parts.str[1] + "_" + parts.str[2]
    m = m[m["preset"] != "paper_freeze"]
    m["nip_events"] = m["events"] * m["nip_pct"] / 100.0
    m["one_wall_events"] = m["events"] * m["one_wall_pct"] / 100.0
    rows, nip_rel, wall_rel = [], [], []
    for key, g in m.groupby("set", sort=False):
        ref = g[g["preset"] == "paper"]
        if ref.empty or len(g) < 2:
            continue
        r = ref.iloc[0]
        for _, c in g.iterrows():
            rows.append({"setting": f"{key} ({c['setting']})", "preset": c["preset"],
                         "events": f"{c['events']:.0f}", "nip_events": f"{c['nip_events']:.0f}",
                         "one_wall_events": f"{c['one_wall_events']:.0f}"})
            if c["preset"] != "paper":
                nip_rel.append(c["nip_events"] / r["nip_events"] - 1.0)
                if r["one_wall_events"] >= 10:
                    wall_rel.append(c["one_wall_events"] / r["one_wall_events"] - 1.0)
    if not rows:
        return []
    lines = ["**What a softer preset changes.** Events per case (means over seeds) split into "
             "those in the nip and those at one wall, for each setting that the paper's fidelity "
             "and a candidate both ran:", "", markdown(pd.DataFrame(rows).set_index("setting")), ""]
    if nip_rel and wall_rel:
        lines += [f"Against the paper's fidelity, the candidates' nip breakages differ by "
                  f"{100 * min(nip_rel):+.0f} to {100 * max(nip_rel):+.0f} %, their one-wall "
                  f"breakages (where the paper's fidelity has 10 or more) by "
                  f"{100 * min(wall_rel):+.0f} to {100 * max(wall_rel):+.0f} %. A gripped ball "
                  f"breaks at any stiffness once the gap has closed a few micrometres on it; a "
                  f"ball pressed on one wall by its neighbours' momentum is loaded by a contact "
                  f"force that grows with the contact stiffness (a collision's peak force goes as "
                  f"the square root of the stiffness), so a softer rock breaks fewer of them."]
        if events_path and os.path.exists(events_path):
            e = pd.read_csv(events_path, low_memory=False)
            e = e[~e["settling"].astype(bool)]
            nip, wall = e[e["where"] == "nip"], e[e["where"] == "one_wall"]
            small = e[e["diameter_mm"] < 10.0]
            lines[-1] += (f" They are the breakages of fragments: over every case set, the balls "
                          f"broken in the nip have a median diameter of "
                          f"{nip['diameter_mm'].median():.1f} mm (smallest "
                          f"{nip['diameter_mm'].min():.1f}), those broken at one wall "
                          f"{wall['diameter_mm'].median():.1f} mm (mean generation "
                          f"{wall['generation'].mean():.1f}), and "
                          f"{100 * (small['where'] != 'nip').mean():.0f} % of the breakages of "
                          f"balls under 10 mm happen outside the nip: the fines that a softer "
                          f"preset lacks are these second and third breakages.")
        lines.append("")
    return lines


def split_shape_lines(psd):
    """The paper's Fig. 15 beyond the fines: the curves above 6 mm nearly overlap, and the
    equal split's curve drops to almost nothing below about 5 mm. psd: long table with a
    breakage.split column (finished cases only). Returns (lines, gap): gap is the largest
    difference above 6 mm as (|difference|, sieve, scatter, verdict), None without both."""
    g = psd.groupby(["breakage.split", "sieve_mm"])["product_passing_pct"]
    mean, rng = g.mean().unstack(0), (g.max() - g.min()).unstack(0)
    if not {"triple", "equal"} <= set(mean.columns):
        return [], None
    coarse = mean.index > 6.0
    diff = (mean["equal"] - mean["triple"])[coarse]
    at = float(diff.abs().idxmax())
    noise = float(rng.loc[at, "triple"] + rng.loc[at, "equal"])
    gap = (abs(float(diff[at])), at, noise, verdict(float(diff[at]), noise, 0))
    finest = {k: (float(mean.index[mean[k] > 0].min()) if (mean[k] > 0).any() else np.nan)
              for k in ("triple", "equal")}
    fines = (f"- finest sieve with product mass: triple {finest['triple']:g} mm, equal "
             f"{finest['equal']:g} mm")
    if 5.6 in mean.index:
        fines += (f"; % passing 5.6 mm: triple {mean.loc[5.6, 'triple']:.2f}, equal "
                  f"{mean.loc[5.6, 'equal']:.2f} (paper: the equal split's curve drops at "
                  f"about 5 mm, few fines)")
    return [f"- above 6 mm the mean curves nearly overlap (paper): they differ by at most "
            f"{gap[0]:.2f} % passing, at {at:g} mm (scatter {noise:.2f}): **{gap[3]}**",
            fines, ""], gap


def split_pieces_sentence(oss):
    """Why the split curves part above 6 mm: the pieces one split makes of the median
    ball broken in the nip (results/fidelity_memory/mechanism_events.csv), by mass fraction;
    oss: the open side setting the sweep measured (mm)."""
    path = os.path.join(HERE, FIDELITY, "mechanism_events.csv")
    if not os.path.exists(path):
        return ""
    e = pd.read_csv(path, low_memory=False)
    e = e[(e["where"] == "nip") & ~e["settling"].astype(bool)]
    if e.empty:
        return ""
    d = float(e["diameter_mm"].median())
    triple = ", ".join(f"{d * f ** (1 / 3):.1f}" for f in (0.6, 0.3, 0.1))
    return (f" One split of the median ball broken in the nip ({d:.1f} mm, over every "
            f"results/fidelity_memory case set) gives pieces of {triple} mm when triple and two of "
            f"{d * 0.5 ** (1 / 3):.1f} mm when equal: the triple split puts mass below 13 mm at "
            f"once, while the equal split's pieces need a second breakage to get there "
            f"(the open side setting measured in the split sweep is {oss:.1f} mm, so pieces of "
            f"{d * 0.5 ** (1 / 3):.0f} mm can leave without it).")


def freeze_note(path):
    """One sentence on the paper's freeze from results/fidelity_memory/freeze_cases.csv, or None."""
    if not os.path.exists(path):
        return None
    t = pd.read_csv(path)
    casc = t[t["outcome"] == "cascade"]
    text = (f"sigma0, b and m with the paper's freeze (results/fidelity_memory, section The paper's "
            f"freeze): {len(casc)} of {len(t)} cases ({t['set'].nunique()} settings) ended in "
            f"a breakage cascade")
    if len(casc):
        left = casc["median_left_over_parents_jammed"].dropna()
        early = int((casc["mantle_s"] == 0).sum())     # 0: stopped while settling
        text += (f", {early} while settling in the feed bin and the others by "
                 f"{casc['mantle_s'].max():.2f} s after the mantle started")
        if len(left):
            text += (f": a freeze that jams releases its fragments holding "
                     f"{left.min():.3g}-{left.max():.3g} times the strain energy their "
                     f"parents broke with (median per case), and they break again")
    if len(casc) == len(t):
        text += (", so no freeze run made a product: this reading of the freeze cannot say "
                 "whether the paper's strength effects come with its relaxation method")
    return text + "."


def main():
    lines = ["# The sweeps against the paper's findings", "",
             "Written by `python results/compare.py` from the sweep tables in this folder; "
             "every number below is read from them. Cells: mean over replicate seeds "
             "[lowest, highest]. Scatter = the sum of the seed ranges (highest - lowest) of "
             "the two settings compared; an effect counts as reproduced when it has the paper's "
             "sign and is larger than that scatter. Runs that failed (stopped with an "
             "error) are counted in 'failed' and left out of the statistics.", ""]
    at, notes = len(lines), []

    def section(title, name, axis, checks):
        data = load(name)
        lines.extend([f"## {title}", ""])
        if data is None:
            lines.extend([f"(results/{name} not run)", ""])
            return
        s, psd = data
        note = staleness(name)
        if note:
            lines.extend([note, ""])
        tab, mean, scatter = table(s, psd, axis)
        lines.extend([markdown(tab), ""])
        for text, col, a, b, sign in checks:
            missing = [v for v in (a, b) if v not in mean.index and v not in s[axis].values]
            if missing:
                why = NOT_RUN.get((name, missing[0]), lambda _: "")(s)
                lines.append(f"- {text}: **not run**: {axis} = {missing[0]:g} is not in "
                             f"configs/sweeps/{name}.yaml{why}")
                continue
            diff, noise = trend(mean, scatter, col, a, b)
            lines.append(f"- {text}: {col} {a} -> {b} changes by {diff:+.2f} "
                         f"(scatter {noise:.2f}): **{verdict(diff, noise, sign)}**")
        lines.append("")

    def split_lines():
        data = load("split")
        if data is not None:
            s, psd = data
            done = s[~sweep.failed(s)]
            shape, gap = split_shape_lines(psd[psd["case"].isin(done["case"])]
                                           .merge(done[["case", "breakage.split"]], on="case"))
            lines.extend(shape)
            if gap is not None and gap[3].startswith("not reproduced"):
                notes.append(f"split, beyond the fines (5-seed sweep, section Split): the paper's "
                             f"curves above 6 mm nearly overlap; here they part by up to "
                             f"{gap[0]:.2f} % passing at {gap[1]:g} mm (scatter "
                             f"{gap[2]:.2f}): the two products differ in the middle of the curve, "
                             f"not only in the fines." +
                             split_pieces_sentence(float(done["oss_measured_mm"].mean())))

    for f in FINDINGS.values():
        section(f.title, f.sweep, f.key, f.checks)
        if f.name == "split":
            split_lines()
    lines.extend(ranking_lines({name: load(name) for _, name, *_ in PAPER_RANKING}))
    lines.extend(fidelity_lines())
    lines.extend(mechanism_lines())
    eff_path = os.path.join(HERE, FIDELITY, "effects.csv")
    mech_path = os.path.join(HERE, FIDELITY, "mechanism.csv")
    note = freeze_note(os.path.join(HERE, FIDELITY, "freeze_cases.csv"))
    notes += [note] if note else []
    lines[at:at] = summary_lines(pd.read_csv(eff_path) if os.path.exists(eff_path) else None,
                                 pd.read_csv(mech_path) if os.path.exists(mech_path) else None,
                                 notes)
    path = os.path.join(HERE, "paper_checks.md")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
