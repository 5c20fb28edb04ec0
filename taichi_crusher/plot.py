"""Figures of a sweep folder (matplotlib, PNG): cumulative PSD curves in the style
of the paper's figures 13-20 (% passing against size, log axis), one curve per
setting, the band between the lowest and highest replicate seed where a
setting has several; and P50 / P80 against the swept value for one-axis sweeps.
Runs that stopped with an error (their product is partial) are left out."""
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
    return written
