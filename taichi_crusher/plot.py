"""Figures (matplotlib). Of a sweep folder (PNG): cumulative PSD curves in the style
of the paper's figures 13-20 (% passing against size, log axis), one curve per
setting, the band between the lowest and highest replicate seed where a
setting has several; P50 / P80 against the swept value for one-axis sweeps; and
the time series (mass exited, balls in the chamber, mantle power) of every case.
Runs that stopped with an error (their product is partial) are left out.
Of a geometry: the chamber cross-section (:func:`plot_chamber`)."""
import os

import numpy as np
import pandas as pd
import yaml

from .sweep import failed


def _groups(summary, axes):
    """(label, cases) per setting."""
    if not axes:
        return [("all cases", summary["case"].tolist())]
    out = []
    for values, part in summary.groupby(axes, sort=True):
        values = values if isinstance(values, tuple) else (values,)
        label = ", ".join(f"{a.split('.')[-1]} = {v}" for a, v in zip(axes, values))
        out.append((label, part["case"].tolist()))
    return out


def plot_sweep(folder):
    """Write psd.png (and p50_p80.png for a one-axis sweep) into ``folder``; returns paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for name in ("summary.csv", "psd.csv", "sweep_resolved.yaml"):
        if not os.path.exists(os.path.join(folder, name)):
            raise FileNotFoundError(f"{folder}: no {name}; is this a sweep output folder?")
    table = pd.read_csv(os.path.join(folder, "summary.csv"))
    summary = table[~failed(table)]              # completed runs only
    psd = pd.read_csv(os.path.join(folder, "psd.csv"))
    with open(os.path.join(folder, "sweep_resolved.yaml")) as fh:
        axes = list((yaml.safe_load(fh)["sweep"].get("axes") or {}).keys())
    written = []
    fig, ax = plt.subplots(figsize=(7, 5))
    for label, cases in _groups(summary, axes):
        curves = np.array([psd[psd["case"] == c]["product_passing_pct"].to_numpy() for c in cases])
        sieves = psd[psd["case"] == cases[0]]["sieve_mm"].to_numpy()
        line, = ax.semilogx(sieves, np.nanmean(curves, axis=0), marker="o", ms=3,
                            label=label + (f" ({len(cases)} seeds)" if len(cases) > 1 else ""))
        if len(cases) > 1:
            ax.fill_between(sieves, np.nanmin(curves, axis=0), np.nanmax(curves, axis=0),
                            color=line.get_color(), alpha=0.2)
    feed = psd[psd["case"] == table["case"].iloc[0]]
    ax.semilogx(feed["sieve_mm"], feed["feed_passing_pct"], "k--", lw=1, label="feed")
    ax.set_xlabel("size (mm)")
    ax.set_ylabel("cumulative passing (% by mass)")
    ax.set_ylim(0, 100)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(os.path.basename(os.path.abspath(folder)))
    path = os.path.join(folder, "psd.png")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    written.append(path)
    if len(axes) == 1 and pd.api.types.is_numeric_dtype(summary[axes[0]]):
        fig, ax = plt.subplots(figsize=(6, 4))
        g = summary.groupby(axes[0])
        for col in ("P50_mm", "P80_mm"):
            mean, lo, hi = g[col].mean(), g[col].min(), g[col].max()
            ax.errorbar(mean.index, mean, yerr=[mean - lo, hi - mean], marker="o", capsize=3,
                        label=col.replace("_mm", ""))
        ax.set_xlabel(axes[0])
        ax.set_ylabel("product size (mm)")
        ax.grid(True, alpha=0.3)
        ax.legend()
        path = os.path.join(folder, "p50_p80.png")
        fig.savefig(path, dpi=120, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    written.append(plot_timeseries(folder, summary, axes))
    return written


def plot_timeseries(folder, summary, axes):
    """timeseries.png: mass exited, balls in the chamber and mantle power against the
    time since the mantle started, a line per completed case (one colour per setting)."""
    import matplotlib.pyplot as plt
    fig = timeseries_figure(folder, summary, axes)
    path = os.path.join(folder, "timeseries.png")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def timeseries_figure(folder, summary, axes):
    """The figure of :func:`plot_timeseries` (three panels, a line per case)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, panels = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for g, (label, cases) in enumerate(_groups(summary, axes)):
        for k, case in enumerate(cases):
            ts = pd.read_csv(os.path.join(folder, "cases", case, "timeseries.csv"))
            start = float(summary.loc[summary["case"] == case, "settled_at_s"].iloc[0])
            t = ts["time_s"] - start
            values = (ts["mass_exited_kg"], ts["balls_in_chamber"], ts["mantle_power_w"] / 1e3)
            for ax, v in zip(panels, values):
                ax.plot(t, v, color=colours[g % len(colours)], lw=1,
                        alpha=1.0 if len(cases) == 1 else 0.6, label=label if k == 0 else None)
    for ax, name in zip(panels, ("mass exited (kg)", "balls in the chamber",
                                 "mantle power (kW)")):
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    panels[0].legend(fontsize=8)
    panels[0].set_title(os.path.basename(os.path.abspath(folder)))
    panels[-1].set_xlabel("time since the mantle started (s)")
    return fig


# --------------------------------------------------------------------------- chamber profile

def _closest_on_polyline(p, poly):
    """Closest point (2-D) on polyline ``poly`` to point p."""
    a, b = poly[:-1], poly[1:]
    ab = b - a
    u = np.clip(((p - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    cp = a + u[:, None] * ab
    return cp[np.argmin(((cp - p) ** 2).sum(-1))]


def chamber_sections(geo):
    """The cross-section at the closed instant in the plane through the crusher axis
    and the closed side (mm): concave and mantle polylines (x, z) on the closed side
    (x > 0) and the open side (x < 0). The plane holds the mantle axis, so the
    mantle's section is its profile, tilted."""
    import math
    g = geo.gamma
    # closed side at azimuth 0: phi + pi = 0, the axis leans towards -x
    a = np.array([-math.sin(g), math.cos(g)])
    e1 = np.array([a[1], -a[0]])                          # radial unit in the section, towards +x
    c = np.array([geo.pivot[0], geo.pivot[2]]) - geo.h * a
    prof = geo.mantle_profile
    mantle = {side: (c + np.outer(side * prof[:, 0], e1) + np.outer(prof[:, 1], a)) * 1e3
              for side in (1, -1)}
    concave = np.vstack([geo.concave_profile, [[geo.bin_radius, geo.z_top + geo.bin_height]]])
    concave = {side: np.column_stack([side * concave[:, 0], concave[:, 1]]) * 1e3
               for side in (1, -1)}
    return dict(closed_mantle=mantle[1], open_mantle=mantle[-1], closed_concave=concave[1],
                open_concave=concave[-1])


def plot_chamber(geo, path, title=None):
    """Cross-section of the chamber (mm) with CSS, OSS, feed opening, parallel zone and
    nip angle marked; written to ``path`` (format from its extension)."""
    import math
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Arc
    p = geo.params
    sec = chamber_sections(geo)
    B, M, T = (pt * 1e3 for pt in geo.concave_profile)
    fig, ax = plt.subplots(figsize=(8, 6.5))
    for side in ("closed", "open"):
        ax.plot(*sec[f"{side}_concave"].T, color="tab:brown", lw=2,
                label="concave liner and feed bin" if side == "closed" else None)
        ax.plot(*sec[f"{side}_mantle"].T, color="tab:blue", lw=2,
                label="mantle (closed instant)" if side == "closed" else None)
    r2 = geo.wall2_inner_radius * 1e3, geo.bin_radius * 1e3
    for s in (1, -1):
        ax.plot([s * r2[0], s * r2[1]], [geo.z_top * 1e3] * 2, color="grey", lw=1, ls="--",
                label="wall 2 (feed rests here, then deleted)" if s == 1 else None)
    ax.axhline(geo.exit_z * 1e3, color="grey", lw=0.8, ls=":", label="exit plane")
    ax.axvline(0.0, color="k", lw=0.6, ls="-.")

    def gap(point, mantle, label, where):
        foot = _closest_on_polyline(point, mantle)
        ax.annotate("", xy=foot, xytext=point,
                    arrowprops=dict(arrowstyle="<->", color="tab:red", lw=1.2,
                                    shrinkA=0, shrinkB=0))
        mid = 0.5 * (foot + point)
        ax.annotate(label, xy=mid, xytext=mid + where, fontsize=9, color="tab:red",
                    arrowprops=dict(arrowstyle="-", color="tab:red", lw=0.5))

    gap(B, sec["closed_mantle"], f"CSS {geo.css_measured * 1e3:.1f} mm", np.array([25, -25]))
    gap(T, sec["closed_mantle"], f"feed opening {geo.feed_gap_measured * 1e3:.1f} mm",
        np.array([30, 15]))
    Mo = np.array([-M[0], M[1]])
    gap(Mo, sec["open_mantle"], f"OSS {geo.oss_measured * 1e3:.1f} mm", np.array([-75, -30]))
    # parallel zone: a bracket beside B..M on the closed side
    t = (M - B) / np.linalg.norm(M - B)
    n = np.array([t[1], -t[0]])                         # outwards, away from the mantle
    off = 8 * n
    ax.plot(*np.array([B + off, M + off]).T, color="tab:green", lw=1.5)
    for q in (B, M):
        ax.plot(*np.array([q + 0.5 * off, q + 1.5 * off]).T, color="tab:green", lw=1.5)
    mid = 0.5 * (B + M) + off
    ax.annotate(f"parallel zone {p.parallel_length * 1e3:.0f} mm", xy=mid, xytext=mid + [22, 0],
                fontsize=9, color="tab:green",
                arrowprops=dict(arrowstyle="-", color="tab:green", lw=0.5))
    # nip angle at M: between the parallel zone's continuation (parallel to the mantle at
    # the closed instant) and the upper concave
    u = (T - M) / np.linalg.norm(T - M)
    a0, a1 = (math.degrees(math.atan2(v[1], v[0])) for v in (t, u))
    rad = 0.45 * np.linalg.norm(T - M)
    ax.plot(*np.array([M, M + rad * 1.1 * t]).T, color="tab:purple", lw=0.8, ls="--")
    ax.add_patch(Arc(M, 2 * rad, 2 * rad, theta1=min(a0, a1), theta2=max(a0, a1),
                     color="tab:purple", lw=1.2))
    mid_dir = (t + u) / np.linalg.norm(t + u)
    ax.annotate(f"nip angle {math.degrees(p.bite_angle):g}°", xy=M + rad * mid_dir,
                xytext=M + rad * mid_dir + [30, 10], fontsize=9, color="tab:purple",
                arrowprops=dict(arrowstyle="-", color="tab:purple", lw=0.5))
    ax.text(0.98, 0.97, "closed side", transform=ax.transAxes, ha="right", va="top")
    ax.text(0.02, 0.97, "open side", transform=ax.transAxes, ha="left", va="top")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm), towards the closed side")
    ax.set_ylabel("z (mm)")
    ax.set_ylim(geo.exit_z * 1e3 - 15, (geo.z_top + 0.35 * geo.bin_height) * 1e3)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper center")
    ax.set_title(title or f"chamber at the closed instant: CSS {p.css * 1e3:g} mm, "
                          f"bite angle {math.degrees(p.bite_angle):g}°, throw {p.throw * 1e3:g} mm, "
                          f"eccentric angle {math.degrees(p.eccentric_angle):g}°", fontsize=10)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
