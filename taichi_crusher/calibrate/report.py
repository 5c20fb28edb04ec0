"""The calibration's outputs: the Weibull table, the survival and size-effect figures,
strength.yaml for a run config, the report printed, and the ``calibrate`` command
(calibrate/fit.py reads the tests and fits the laws)."""
from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path
from typing import Dict, List

import numpy as np
import pandas as pd

from ..io import write_bytes
from .fit import (DEFAULT_D0_MM, DEFAULT_OUT_DIR, EXIT_BAD_INPUT, FIGURE_DPI, FRACTION_COLUMN,
                  SIZE_PLOT_FILE, STRENGTH_YAML_FILE, SURVIVAL_PLOT_FILE, TABLE_FILE,
                  YAML_SECTION, YAML_SIGNIFICANT_DIGITS, CalibrationError, CalibrationResult,
                  calibrate, power_law, read_tests)


# --- outputs ---------------------------------------------------------------------

def write_outputs(result: CalibrationResult, df: pd.DataFrame, out_dir,
                  source: str = "") -> List[Path]:
    """Write the calibration outputs into ``out_dir`` (created if needed).

    ``weibull_table.csv`` (Table 3 style, ``TABLE_COLUMNS``),
    ``weibull_survival.png`` (Fig. 6: ln(ln(1/P_s)) vs ln(sigma), points and
    fitted line per fraction), and when there is a size-effect fit
    ``strength_size.png`` (Fig. 7, log-log average strength vs size with the
    fitted law) and ``strength.yaml`` (``breakage:`` keys ``YAML_KEYS`` under a
    comment header naming ``source``).  Everything is rendered in memory first,
    then each file is written atomically (taichi_crusher.io.write_bytes: a temporary file in ``out_dir``
    moved into place).  ``df`` is the frame :func:`calibrate` was given
    (its fraction labels select the plotted points).  Returns the paths written.
    """
    payloads: Dict[str, bytes] = {TABLE_FILE: _table_csv(result).encode()}
    payloads[SURVIVAL_PLOT_FILE] = _survival_png(result, df)
    if result.has_size_effect:
        payloads[SIZE_PLOT_FILE] = _size_png(result)
        payloads[STRENGTH_YAML_FILE] = strength_yaml(result, source).encode()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, data in payloads.items():
        target = out / name
        write_bytes(data, target)
        written.append(target)
    return written


def _table_csv(result: CalibrationResult) -> str:
    return result.table.to_csv(index=False)


def strength_yaml(result: CalibrationResult, source: str = "") -> str:
    """The ``strength.yaml`` text: comment header, then ``breakage:`` keys."""
    import yaml

    values = {key: _round_significant(value)
              for key, value in result.strength_parameters().items()}
    table = result.table
    header = [
        "# Particle strength parameters calibrated by `taichi-crusher calibrate`",
        f"# from diametrical compression tests{': ' + source if source else ''}.",
        "# Method: paper 'Experimental calibration' (Table 3, Figs 6-7): sigma = F/d^2,",
        "# mean-rank Weibull fit per fraction, sigma_av = A d^b over fractions.",
        f"# Fractions: {', '.join(f'{f} ({n} tests)' for f, n in zip(table['fraction'], table['n_tests']))}",
        f"# sigma_av = {result.size_effect_a_mpa:.6g} d^{result.size_exponent_b:.6g} (MPa, d in mm)",
        "# sigma0_ref_mpa: 37 % strength at d0_mm, least-squares level of the fractions'",
        "# sigma0 along sigma0(d) = sigma0_ref (d/d0)^b; weibull_modulus: mean of fractions.",
    ]
    body = yaml.safe_dump({YAML_SECTION: values}, sort_keys=False, default_flow_style=False)
    return "\n".join(header) + "\n" + body


def _round_significant(value: float, digits: int = YAML_SIGNIFICANT_DIGITS) -> float:
    return float(f"{value:.{digits}g}")


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _figure_bytes(plt, figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=FIGURE_DPI)
    plt.close(figure)
    return buffer.getvalue()


def _survival_png(result: CalibrationResult, df: pd.DataFrame) -> bytes:
    """Fig. 6: ln(ln(1/P_s)) against ln(sigma) per fraction, points and fit."""
    plt = _pyplot()
    figure, axes = plt.subplots(figsize=(6.4, 4.8))
    labels = set(str(v).strip() for v in df[FRACTION_COLUMN]) if FRACTION_COLUMN in df else None
    for fraction in result.table["fraction"]:
        if labels is not None and fraction not in labels:
            continue
        fit = result.fits[fraction]
        points = axes.plot(fit["x"], fit["y"], "o", markersize=4,
                           label=(f"{fraction} mm: m = {fit['weibull_modulus']:.3g}, "
                                  f"$\\sigma_0$ = {fit['sigma0']:.3g} MPa, "
                                  f"$R^2$ = {fit['r2']:.3f}"))[0]
        x_line = np.array([fit["x"][0], fit["x"][-1]])
        axes.plot(x_line, fit["weibull_modulus"] * x_line + fit["intercept"],
                  "-", color=points.get_color())
    axes.axhline(0.0, color="grey", linewidth=0.6)
    axes.set_xlabel(r"$\ln\sigma$ ($\sigma$ in MPa)")
    axes.set_ylabel(r"$\ln(\ln(1/P_s))$")
    axes.set_title("Weibull survival plot (mean rank)")
    axes.legend(fontsize="small")
    figure.tight_layout()
    return _figure_bytes(plt, figure)


def _size_png(result: CalibrationResult) -> bytes:
    """Fig. 7: average strength vs average size, log-log, with sigma_av = A d^b."""
    plt = _pyplot()
    table = result.table
    figure, axes = plt.subplots(figsize=(6.4, 4.8))
    d = table["d_mean_mm"].to_numpy()
    d_line = np.geomspace(min(d.min(), result.d0_mm), max(d.max(), result.d0_mm))
    a, b = result.size_effect_a_mpa, result.size_exponent_b
    axes.loglog(d, table["sigma_mean_mpa"], "o", color="C0", label=r"average strength $\sigma_{av}$")
    axes.loglog(d_line, power_law(a, b, d_line), "-", color="C0",
                label=rf"$\sigma_{{av}}$ = {a:.5g} $d^{{{b:.4g}}}$")
    axes.loglog(d, table["sigma0_mpa"], "s", color="C1", label=r"37 % strength $\sigma_0$")
    axes.loglog(d_line, result.sigma0_ref_mpa * (d_line / result.d0_mm) ** b, "--", color="C1",
                label=(rf"$\sigma_0$ = {result.sigma0_ref_mpa:.4g} $(d/{result.d0_mm:g})^{{{b:.4g}}}$"))
    axes.axvline(result.d0_mm, color="grey", linewidth=0.6, linestyle=":")
    from matplotlib.ticker import LogFormatter
    for axis in (axes.xaxis, axes.yaxis):
        axis.set_major_formatter(LogFormatter(labelOnlyBase=False))
        axis.set_minor_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(2, 1)))
    axes.set_xlabel("average particle size d (mm)")
    axes.set_ylabel("tensile strength (MPa)")
    axes.set_title("Strength against size")
    axes.legend(fontsize="small")
    figure.tight_layout()
    return _figure_bytes(plt, figure)


# --- command line ------------------------------------------------------------------

def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Set up the ``calibrate`` (sub)command: TESTS.csv, --out DIR, --d0-mm."""
    parser.add_argument("tests", metavar="TESTS.csv",
                        help="CSV of diametrical compression tests with columns "
                             "fraction, diameter_mm, force_n (other columns ignored)")
    parser.add_argument("--out", default=DEFAULT_OUT_DIR, metavar="DIR",
                        help=f"output folder (default: {DEFAULT_OUT_DIR})")
    parser.add_argument("--d0-mm", type=float, default=DEFAULT_D0_MM, metavar="D0",
                        help=f"reference size d0 of the model, mm (default: {DEFAULT_D0_MM:g})")
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the calibration for parsed ``args``; returns the exit code.

    Prints the per-fraction table, the fitted parameters and the files written.
    On bad input prints ``error: <message>`` to stderr, writes nothing and
    returns ``EXIT_BAD_INPUT``.
    """
    try:
        tests = read_tests(args.tests)
        result = calibrate(tests, d0_mm=args.d0_mm)
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise CalibrationError(f"{out}: exists and is not a folder")
        written = write_outputs(result, tests, out, source=str(args.tests))
    except (CalibrationError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(format_report(result))
    for note in result.notes:
        print(f"note: {note}", file=sys.stderr)
    print("wrote:")
    for path in written:
        print(f"  {path}")
    return 0


def format_report(result: CalibrationResult) -> str:
    """Human-readable table and fitted parameters."""
    lines = [result.table.to_string(index=False, float_format=lambda v: f"{v:.4f}"), ""]
    if result.has_size_effect:
        lines += [
            f"size effect: sigma_av = {result.size_effect_a_mpa:.4f} d^{result.size_exponent_b:.4f} "
            "(MPa, d in mm)",
            f"sigma0 size slope (diagnostic): {result.sigma0_size_exponent:.4f}",
            f"sigma0_ref_mpa  = {result.sigma0_ref_mpa:.4f}  (37 % strength at d0)",
            f"d0_mm           = {result.d0_mm:g}",
            f"size_exponent_b = {result.size_exponent_b:.4f}",
        ]
    lines.append(f"weibull_modulus = {result.weibull_modulus:.4f}  (mean of fractions)")
    return "\n".join(lines)
