"""Where and how balls break: the mechanism behind a finding (issue 14, item 4).

For every breakage event of every case of the given sweep folders (their
events.csv, summary.csv and each case's config_resolved.yaml), from the
event's time, position, diameter, q and strength and the case's geometry:

* where: radius and height (above the exit plane) of the ball's centre, its
  azimuth from the closed side at that instant, and its distances to the mantle (posed at that time)
  and to the concave. A ball is *nipped* when it touches both walls
  (each distance within NIP_TOL x its radius), *on one wall*, or *in the bed*
  (broken by other balls only);
* how: q at breakage over the criterion's threshold Q_OVER_SIGMA x strength (a
  ball loaded gently to its strength reads near 1; one crushed in a closing gap
  within a step, or a fragment born overloaded, can read far above);
  whether the mantle was closing on it (its distance falling);
* how much: the compression the ball needs to reach its strength between two
  walls, both of its contacts counted: the failure load F = sigma_s d^2 (q =
  0.9003 F / d^2 at q = 0.9 sigma_s) closes each contact by F / (4 R E) under the
  linear law (2 F / k = strength x d / E in all) and by (3 F / (4 E* sqrt(R)))^(2/3),
  E* = E / (1 - nu^2), under Hertz; against the local stroke, the range of the
  mantle's distance from that point over a gyration. A ratio far below 1 means every ball the stroke reaches breaks
  whatever its strength; near or above 1, strength decides.

Per case (one row: seed and setting) and per setting (mean and range over
seeds) into mechanism_cases.csv, mechanism.csv and mechanism.md in --out.

    python bench/mechanism.py results/fidelity_memory/paper_sigma0_lo \\
        results/fidelity_memory/hertz_dt05_sigma0_lo --out /tmp/mechanism
"""
import argparse
import math
import os

import numpy as np
import pandas as pd

from taichi_crusher import config as cfg, geometry
from taichi_crusher.engine import Q_OVER_SIGMA
from taichi_crusher.io import write_csv, write_text

#: a ball touches a wall when its centre is within (1 + NIP_TOL) radii of it
NIP_TOL = 0.02
#: phases sampled over one gyration for the local stroke
STROKE_PHASES = 72
RPM = 2.0 * math.pi / 60.0


def event_features(ev, conf, settled_at):
    """One row per event of a case: where it broke, q / strength, nip class,
    compression needed over the local stroke."""
    geo = geometry.build_geometry(conf.geometry.params())
    model = geometry._GapModel(geo.mantle_profile, geo.gamma, geo.h, geo.pivot,
                               geo.concave_profile)
    w_ecc = conf.motion.speed_rpm * RPM
    E = conf.material.youngs_modulus_gpa * 1e9
    X = ev[["x_m", "y_m", "z_m"]].to_numpy(float)
    t = ev["time_s"].to_numpy(float)
    phi = w_ecc * np.maximum(t - settled_at, 0.0)
    R = 0.5e-3 * ev["diameter_mm"].to_numpy(float)
    rho = np.hypot(X[:, 0], X[:, 1])
    d_concave = geometry._polyline_distance(rho, X[:, 2], geo.concave_profile)
    ring = 2.0 * math.pi * np.arange(STROKE_PHASES) / STROKE_PHASES
    d_mantle, stroke, closing = (np.empty(len(ev)) for _ in range(3))
    for k in range(len(ev)):
        dphi = 1e-3
        d = model.distance(X[k:k + 1], np.concatenate([[phi[k], phi[k] + dphi], ring]))[:, 0]
        d_mantle[k] = d[0]
        closing[k] = d[1] < d[0]
        stroke[k] = d[2:].max() - d[2:].min()
    on_mantle = d_mantle <= (1 + NIP_TOL) * R
    on_concave = d_concave <= (1 + NIP_TOL) * R
    where = np.where(on_mantle & on_concave, "nip",
                     np.where(on_mantle | on_concave, "one_wall", "bed"))
    closed_azimuth = phi + math.pi
    psi = np.mod(np.arctan2(X[:, 1], X[:, 0]) - closed_azimuth + math.pi, 2 * math.pi) - math.pi
    strength = ev["strength_pa"].to_numpy(float)
    force = strength * (2 * R) ** 2
    if conf.contact.model == "linear":
        per_contact = force / (4 * R * E)
    else:
        estar = E / (1 - conf.material.poisson_ratio ** 2)
        per_contact = (3 * force / (4 * estar * np.sqrt(R))) ** (2 / 3)
    need = 2 * per_contact                       # both of a nipped ball's contacts
    return pd.DataFrame(dict(
        time_s=t, settling=t < settled_at, diameter_mm=2e3 * R, generation=ev["generation"],
        radius_mm=1e3 * rho, height_mm=1e3 * (X[:, 2] - geo.exit_z),
        azimuth_from_closed_deg=np.degrees(psi),
        mantle_gap_mm=1e3 * (d_mantle - R), concave_gap_mm=1e3 * (d_concave - R), where=where,
        mantle_closing=closing.astype(bool),
        q_over_threshold=ev["q_pa"].to_numpy(float) / (Q_OVER_SIGMA * strength),
        compression_needed_um=1e6 * need, local_stroke_mm=1e3 * stroke,
        needed_over_stroke=need / np.maximum(stroke, 1e-12)))


def case_row(f):
    """The mechanism of one case in a row (shares in % of its events)."""
    n = len(f)
    if n == 0:
        return dict(events=0)
    crushing = f[~f["settling"]]
    pct = lambda m: 100.0 * float(np.mean(m)) if len(m) else np.nan
    return dict(
        events=n, settling_pct=pct(f["settling"]),
        nip_pct=pct(crushing["where"] == "nip"), one_wall_pct=pct(crushing["where"] == "one_wall"),
        bed_pct=pct(crushing["where"] == "bed"),
        closing_pct=pct(crushing["mantle_closing"]),
        feed_balls_pct=pct(f["generation"] == 0),
        q_over_threshold_median=float(np.median(f["q_over_threshold"])),
        q_over_threshold_gt2_pct=pct(f["q_over_threshold"] > 2.0),
        height_mm_median=float(np.median(f["height_mm"])),
        radius_mm_median=float(np.median(f["radius_mm"])),
        azimuth_abs_deg_median=float(np.median(np.abs(crushing["azimuth_from_closed_deg"])))
        if len(crushing) else np.nan,
        compression_needed_um_median=float(np.median(f["compression_needed_um"])),
        local_stroke_mm_median=float(np.median(f["local_stroke_mm"])),
        needed_over_stroke_median=float(np.median(f["needed_over_stroke"])),
        # the largest over crushing events (a settling event's stroke means nothing)
        needed_over_stroke_max=float(np.max(crushing["needed_over_stroke"]))
        if len(crushing) else np.nan)


def finished_cases(folder):
    """(summary rows of the cases of a sweep folder that have finished writing, its
    axis): like the sweep's summary.csv, but also for a sweep still running or
    stopped part-way (a case counts once its events.csv, written last, exists)."""
    import yaml
    with open(os.path.join(folder, "sweep_resolved.yaml")) as fh:
        spec = yaml.safe_load(fh) or {}
    axes = list((spec.get("sweep") or {}).get("axes") or {})
    rows = []
    for c in spec.get("cases") or []:
        case = os.path.join(folder, "cases", c["case"])
        if os.path.exists(os.path.join(case, "events.csv")):
            rows.append({**c, **pd.read_csv(os.path.join(case, "summary.csv")).iloc[0].to_dict()})
    return pd.DataFrame(rows), (axes[0] if axes else None)


def folder_rows(folder):
    """Per finished case of a sweep folder: its setting (the sweep's one axis), seed and
    case_row."""
    s, axis = finished_cases(folder)
    name = "/".join(os.path.normpath(folder).split(os.sep)[-2:])
    rows, frames = [], []
    for _, r in s.iterrows():
        case = os.path.join(folder, "cases", r["case"])
        ev_path = os.path.join(case, "events.csv")
        if not os.path.exists(ev_path):
            continue
        conf = cfg.load_run_config(os.path.join(case, "config_resolved.yaml"))
        ev = pd.read_csv(ev_path)
        f = event_features(ev, conf, float(r["settled_at_s"]))
        setting = r[axis] if axis else ""
        f.insert(0, "seed", r["seed"])
        f.insert(0, "setting", setting)
        f.insert(0, "folder", name)
        frames.append(f)
        rows.append(dict(folder=name, axis=axis or "",
                         setting=setting, seed=r["seed"], finished=not str(r["stop_reason"])
                         .startswith("error"), E_gpa=conf.material.youngs_modulus_gpa,
                         **case_row(f)))
    return rows, frames


def by_setting(cases):
    """Mean and range over the finished seeds of each folder and setting."""
    num = [c for c in cases.columns if c not in ("folder", "axis", "setting", "seed", "finished")]
    out = []
    for (folder, setting), g in cases[cases["finished"]].groupby(["folder", "setting"],
                                                                  sort=False):
        row = dict(folder=folder, setting=setting, seeds=len(g))
        for c in num:
            if c == "needed_over_stroke_max":      # the largest over every case's events
                row[c] = g[c].max()
                continue
            row[c] = g[c].mean()
            row[f"{c}_range"] = np.ptp(g[c].to_numpy(float))
        out.append(row)
    return pd.DataFrame(out)


SHOWN = ["events", "nip_pct", "one_wall_pct", "bed_pct", "closing_pct", "q_over_threshold_median",
         "q_over_threshold_gt2_pct", "needed_over_stroke_median", "needed_over_stroke_max",
         "height_mm_median"]


def main():
    from relaxation import md          # bench/ is on the path when this runs as a script
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("folders", nargs="+", help="sweep output folders (summary.csv, cases/)")
    p.add_argument("--out", required=True)
    args = p.parse_args()
    rows, frames = [], []
    for folder in args.folders:
        r, f = folder_rows(folder)
        rows += r
        frames += f
    cases = pd.DataFrame(rows)
    per = by_setting(cases)
    os.makedirs(args.out, exist_ok=True)
    write_csv(cases, os.path.join(args.out, "mechanism_cases.csv"))
    write_csv(per, os.path.join(args.out, "mechanism.csv"))
    write_csv(pd.concat(frames, ignore_index=True), os.path.join(args.out, "mechanism_events.csv"))
    cols = ["folder", "setting", "seeds"]
    for c in SHOWN:
        cols += [c] if c == "needed_over_stroke_max" else [c, f"{c}_range"]
    text = f"""# Where and how balls break

Made by `python bench/mechanism.py {' '.join(args.folders)} --out {args.out}`
from the events.csv of each case. Means over the finished seeds of each setting,
with the range (max - min) beside. Shares in % of the events after settling:
nip (touching mantle and concave, within {NIP_TOL:g} radii), one_wall, bed (other
balls only); height_mm: the ball's centre above the exit plane; closing: the mantle's distance from the ball was falling.
q_over_threshold: q at breakage over the criterion's threshold {Q_OVER_SIGMA:g} x strength
(median; % above 2).
needed_over_stroke: the compression a ball needs to reach its strength between two
walls, both contacts counted (strength x d / E under the linear law), over the local
stroke (the range of the mantle's distance from the ball's centre over a gyration);
median over the events, and the largest over the crushing events of every seed.

{md(per, cols)}

mechanism_cases.csv: one row per case; mechanism_events.csv: one row per event.
"""
    write_text(text, os.path.join(args.out, "mechanism.md"))
    print(per[["folder", "setting"] + SHOWN].to_string(index=False))


if __name__ == "__main__":
    main()
