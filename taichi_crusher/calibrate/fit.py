"""Weibull calibration of particle strength from diametrical compression tests.

Source: the paper's section "Experimental calibration" (Table 3, Figures 6 and 7)
and ``physics.md`` sections 2 and 8.  Pure numpy/pandas/matplotlib: nothing here
imports Taichi, so the calibration runs on any machine.

Method, per test and per size fraction:

* tensile stress at failure (McDowell & Bolton 1998, the paper's eq. 4)
  ``sigma = F / d**2``, with F in N and d in mm, so sigma is in N/mm^2 = MPa;
* strengths of a fraction sorted ascending, mean-rank survival probability
  ``P_s,i = 1 - i / (N + 1)``, i = 1..N (Davidge 1979, the paper's eq. 6);
* Weibull survival ``P_s = exp(-(sigma / sigma0)**m)`` recast as
  ``ln(ln(1 / P_s)) = m ln(sigma) - m ln(sigma0)`` and fitted by least squares
  of y = ln(ln(1/P_s)) on x = ln(sigma): the Weibull modulus ``m`` is the slope,
  the 37 % strength ``sigma0`` the zero crossing ``exp(-intercept / m)``, and
  ``R^2`` the coefficient of determination of that line;
* size effect ``sigma_av = A d**b`` (the paper's ``sigma_av = 480.03 d^-1.1``,
  Fig. 7) by least squares of ln(sigma_av) on ln(d_mean) over the fractions.

Strength parameters handed to the model (``physics.md`` section 2,
``sigma0(d) = sigma0_ref (d / d0)**b``, sigma0 the 37 % strength):

* ``size_exponent_b``: the slope b of the average-strength law above, as in the
  paper ("b was determined as -1.1 based on Figure 7");
* ``sigma0_ref_mpa``: the 37 % strength at ``d0``, the least-squares intercept of
  ln(sigma0_fraction) = ln(sigma0_ref) + b ln(d_mean / d0) with the slope held
  at that b, i.e. the geometric mean of the fractions' sigma0 values each scaled
  to d0 along the size law: ``exp(mean(ln(sigma0_k) + b ln(d0 / d_k)))``.
  Justification: the paper assumes one Weibull modulus for all sizes, under
  which sigma0 and sigma_av are proportional (mean = sigma0 Gamma(1 + 1/m)),
  so both follow d**b with the same b; using the average-strength slope keeps
  the one b the model has, while the level comes from the 37 % strengths
  themselves (not from the averages, which differ from sigma0 by a factor);
* ``weibull_modulus``: the arithmetic mean of the fractions' moduli, as the
  paper does ("set as the average value of the three size fractions").

With fewer than two distinct fraction sizes there is no size effect to fit:
:func:`calibrate` then records a note, leaves A, b and sigma0_ref as ``None``,
and :func:`write_outputs` writes the Weibull table and survival plot only (no
``strength_size.png``, no ``strength.yaml``).
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

# --- CSV schema -------------------------------------------------------------
FRACTION_COLUMN = "fraction"        #: size fraction label, e.g. "14-28"
DIAMETER_COLUMN = "diameter_mm"     #: particle diameter d between the platens, mm
FORCE_COLUMN = "force_n"            #: platen force F at failure, N
REQUIRED_COLUMNS = (FRACTION_COLUMN, DIAMETER_COLUMN, FORCE_COLUMN)
NUMERIC_COLUMNS = (DIAMETER_COLUMN, FORCE_COLUMN)
ROW_COLUMN = "csv_row"              #: added by read_tests: spreadsheet row number
SIGMA_COLUMN = "sigma_mpa"          #: added by calibrate's helpers: F / d^2, MPa

#: Spreadsheet row of the first data row: the header is row 1.
FIRST_DATA_ROW = 2
#: Fewest tests a fraction may have: a line through ln(ln(1/P_s)) vs ln(sigma)
#: needs more points than parameters (2) to have any residual at all.
MIN_TESTS_PER_FRACTION = 3
#: Fewest distinct fraction sizes for the size-effect fit sigma_av = A d^b.
MIN_FRACTIONS_FOR_SIZE_EFFECT = 2
#: The model's reference size d0 (paper Table 4), mm.
DEFAULT_D0_MM = 28.0
DEFAULT_OUT_DIR = "calibration_out"
#: At most this many bad rows are listed in one error message.
MAX_ROW_ERRORS_LISTED = 10
#: Significant digits of the numbers written to strength.yaml.
YAML_SIGNIFICANT_DIGITS = 6
#: Exit code of ``run`` on bad input (argparse's own usage-error code).
EXIT_BAD_INPUT = 2
#: Resolution of the PNG figures, dots per inch.
FIGURE_DPI = 120

# --- output files -----------------------------------------------------------
TABLE_FILE = "weibull_table.csv"
SURVIVAL_PLOT_FILE = "weibull_survival.png"
SIZE_PLOT_FILE = "strength_size.png"
STRENGTH_YAML_FILE = "strength.yaml"
#: Keys written under ``breakage:`` in strength.yaml (read by the run config).
YAML_SECTION = "breakage"
YAML_KEYS = ("sigma0_ref_mpa", "d0_mm", "size_exponent_b", "weibull_modulus")

TABLE_COLUMNS = (
    "fraction", "n_tests", "d_mean_mm", "sigma0_mpa", "sigma_mean_mpa",
    "r2", "weibull_modulus",
)


class CalibrationError(ValueError):
    """Bad calibration input; the message names the file, row or column."""


# --- reading and checking the tests ------------------------------------------

def read_tests(path) -> pd.DataFrame:
    """Read and check a CSV of diametrical compression tests.

    Columns (header row required, names case-sensitive, surrounding spaces
    ignored): ``fraction`` (label such as ``14-28``), ``diameter_mm`` (particle
    diameter d, mm, > 0) and ``force_n`` (force at failure F, N, > 0).  Any other
    column is allowed and ignored.  Every fraction needs at least
    ``MIN_TESTS_PER_FRACTION`` tests.

    Returns a frame with ``fraction`` (str), ``diameter_mm`` and ``force_n``
    (float) and ``csv_row``, the spreadsheet row of each test (header = row 1,
    blank lines count as rows and are skipped), in file order.  Raises :class:`CalibrationError` naming the file, column or
    row(s) on a missing/unreadable file, missing columns, empty, non-numeric,
    non-finite or non-positive values, or a fraction with too few tests.
    """
    path = Path(path)
    if not path.is_file():
        raise CalibrationError(f"{path}: no such file")
    try:
        raw = pd.read_csv(path, dtype=str, keep_default_na=False,
                          skipinitialspace=True, skip_blank_lines=False)
    except pd.errors.EmptyDataError:
        raise CalibrationError(f"{path}: file is empty (expected a header row "
                               f"with columns {', '.join(REQUIRED_COLUMNS)})") from None
    except (pd.errors.ParserError, UnicodeDecodeError, OSError) as exc:
        raise CalibrationError(f"{path}: cannot read as CSV: {exc}") from None
    raw.columns = [str(name).strip() for name in raw.columns]
    rows = np.arange(FIRST_DATA_ROW, FIRST_DATA_ROW + len(raw))
    blank = (raw == "").all(axis=1).to_numpy()
    try:
        return check_tests(raw[~blank].reset_index(drop=True), rows=rows[~blank])
    except CalibrationError as exc:
        raise CalibrationError(f"{path}: {exc}") from None


def check_tests(frame: pd.DataFrame, rows: Optional[Sequence[int]] = None) -> pd.DataFrame:
    """Check a frame of tests (text or numbers) and return it cleaned.

    Same rules and return value as :func:`read_tests`.  Row numbers for the
    messages: ``rows`` if given, else the frame's ``csv_row`` column if present,
    else the position (first row = row 2).
    """
    missing = [name for name in REQUIRED_COLUMNS if name not in frame.columns]
    if missing:
        raise CalibrationError(
            f"missing column(s) {', '.join(repr(m) for m in missing)}; "
            f"required columns are {', '.join(REQUIRED_COLUMNS)}")
    if len(frame) == 0:
        raise CalibrationError("no data rows")
    if rows is not None:
        rows = np.asarray(rows, dtype=int)
    elif ROW_COLUMN in frame.columns:
        rows = frame[ROW_COLUMN].to_numpy(dtype=int)
    else:
        rows = np.arange(FIRST_DATA_ROW, FIRST_DATA_ROW + len(frame))
    if rows.shape != (len(frame),):
        raise CalibrationError(f"{len(frame)} tests but {rows.size} row numbers")

    problems: List[Tuple[int, str]] = []
    fractions = []
    for row, value in zip(rows, frame[FRACTION_COLUMN].tolist()):
        label = "" if _is_missing(value) else str(value).strip()
        if not label:
            problems.append((row, f"row {row}: column '{FRACTION_COLUMN}' is empty"))
        fractions.append(label)
    numbers: Dict[str, np.ndarray] = {}
    for column in NUMERIC_COLUMNS:
        parsed = np.empty(len(frame))
        for k, (row, value) in enumerate(zip(rows, frame[column].tolist())):
            parsed[k], problem = _parse_positive(value)
            if problem:
                problems.append((row, f"row {row}: column '{column}' {problem}"))
        numbers[column] = parsed
    if problems:
        problems.sort(key=lambda item: item[0])
        raise CalibrationError(_list_problems([text for _, text in problems]))

    clean = pd.DataFrame({
        FRACTION_COLUMN: fractions,
        DIAMETER_COLUMN: numbers[DIAMETER_COLUMN],
        FORCE_COLUMN: numbers[FORCE_COLUMN],
        ROW_COLUMN: rows,
    })
    small = []
    for label, group in clean.groupby(FRACTION_COLUMN, sort=False):
        if len(group) < MIN_TESTS_PER_FRACTION:
            listed = ", ".join(str(r) for r in group[ROW_COLUMN])
            small.append(f"fraction '{label}' has {len(group)} test(s) "
                         f"(row(s) {listed}); at least "
                         f"{MIN_TESTS_PER_FRACTION} are needed")
    if small:
        raise CalibrationError("; ".join(small))
    return clean


def _is_missing(value) -> bool:
    return value is None or (isinstance(value, float) and math.isnan(value))


def _parse_positive(value) -> Tuple[float, str]:
    """Return (number, "") or (nan, what is wrong with ``value``)."""
    if _is_missing(value) or (isinstance(value, str) and not value.strip()):
        return math.nan, "is empty"
    try:
        number = float(value.strip() if isinstance(value, str) else value)
    except (TypeError, ValueError):
        return math.nan, f"is not a number: {value!r}"
    if not math.isfinite(number):
        return math.nan, f"is not a finite number: {value!r}"
    if number <= 0.0:
        return math.nan, f"must be positive, got {value!r}"
    return number, ""


def _list_problems(problems: Sequence[str]) -> str:
    shown = list(problems[:MAX_ROW_ERRORS_LISTED])
    if len(problems) > MAX_ROW_ERRORS_LISTED:
        shown.append(f"... and {len(problems) - MAX_ROW_ERRORS_LISTED} more")
    return "; ".join(shown)


# --- the fits -----------------------------------------------------------------

def tensile_strength_mpa(force_n, diameter_mm) -> np.ndarray:
    """Tensile stress at failure ``sigma = F / d**2`` (paper eq. 4), in MPa.

    F in N and d in mm give N/mm^2 = MPa.
    """
    return np.asarray(force_n, dtype=float) / np.asarray(diameter_mm, dtype=float) ** 2


def mean_rank_survival(n: int) -> np.ndarray:
    """Mean-rank survival probabilities ``P_s,i = 1 - i / (N + 1)``, i = 1..N.

    Paper eq. 6 (Davidge 1979): for the i-th weakest of N tests.  For N = 30 the
    weakest has 30/31 and the strongest 1/31.  Decreasing in i.
    """
    if n < 1:
        raise CalibrationError(f"need at least one test, got {n}")
    rank = np.arange(1, n + 1, dtype=float)
    return 1.0 - rank / (n + 1)


def weibull_fit(sigma) -> dict:
    """Fit a two-parameter Weibull law to the strengths of one size fraction.

    Sorts ``sigma`` ascending, assigns ``P_s,i = 1 - i/(N+1)``
    (:func:`mean_rank_survival`) and fits ``y = ln(ln(1/P_s))`` against
    ``x = ln(sigma)`` by ordinary least squares (paper eqs. 6-8, Fig. 6).

    Returns a dict with ``weibull_modulus`` (m, the slope), ``sigma0`` (37 %
    strength, the zero crossing ``exp(-intercept/m)``, same unit as ``sigma``),
    ``intercept``, ``r2`` (coefficient of determination of the line),
    ``mean_strength`` (arithmetic mean of sigma, the paper's sigma_f), ``n``,
    and for plotting ``sigma_sorted``, ``survival`` (P_s), ``x`` and ``y``.
    """
    values = np.sort(np.asarray(sigma, dtype=float).ravel())
    if values.size < MIN_TESTS_PER_FRACTION:
        raise CalibrationError(f"a Weibull fit needs at least "
                               f"{MIN_TESTS_PER_FRACTION} strengths, got {values.size}")
    if not np.all(np.isfinite(values)) or np.any(values <= 0.0):
        raise CalibrationError("strengths must be finite and positive")
    survival = mean_rank_survival(values.size)
    x = np.log(values)
    y = np.log(np.log(1.0 / survival))
    slope, intercept, r2 = _line_fit(x, y, what="Weibull fit: all strengths are equal")
    return {
        "weibull_modulus": slope,
        "sigma0": math.exp(-intercept / slope),
        "intercept": intercept,
        "r2": r2,
        "mean_strength": float(np.mean(values)),
        "n": int(values.size),
        "sigma_sorted": values,
        "survival": survival,
        "x": x,
        "y": y,
    }


def size_effect_fit(d_mm, sigma_av_mpa) -> Tuple[float, float]:
    """Fit the size effect ``sigma_av = A * d**b`` (paper Fig. 7).

    Least squares of ln(sigma_av) on ln(d), d the fractions' mean diameters in
    mm and sigma_av their average strengths in MPa; returns ``(A, b)`` with A in
    MPa mm^-b (the paper finds A = 480.03, b = -1.1).  Needs at least
    ``MIN_FRACTIONS_FOR_SIZE_EFFECT`` distinct sizes.
    """
    d = np.asarray(d_mm, dtype=float).ravel()
    sigma = np.asarray(sigma_av_mpa, dtype=float).ravel()
    if d.shape != sigma.shape:
        raise CalibrationError(f"size-effect fit: {d.size} sizes but {sigma.size} strengths")
    if np.unique(d).size < MIN_FRACTIONS_FOR_SIZE_EFFECT:
        raise CalibrationError(f"size-effect fit needs at least "
                               f"{MIN_FRACTIONS_FOR_SIZE_EFFECT} distinct sizes")
    if np.any(~np.isfinite(d) | (d <= 0)) or np.any(~np.isfinite(sigma) | (sigma <= 0)):
        raise CalibrationError("size-effect fit: sizes and strengths must be finite and positive")
    b, ln_a, _ = _line_fit(np.log(d), np.log(sigma), what="size-effect fit: sizes are equal")
    return math.exp(ln_a), b


def power_law(a: float, b: float, d_mm) -> np.ndarray:
    """Evaluate ``A * d**b`` (d in mm)."""
    return a * np.asarray(d_mm, dtype=float) ** b


def sigma0_at_reference(d_mean_mm, sigma0_mpa, b: float,
                        d0_mm: float = DEFAULT_D0_MM) -> float:
    """37 % strength at the reference size d0 for a size exponent b, MPa.

    Least-squares intercept of ``ln(sigma0_k) = ln(sigma0_ref) + b ln(d_k/d0)``
    with the slope fixed at b: ``exp(mean_k(ln(sigma0_k) + b ln(d0/d_k)))``, the
    geometric mean of each fraction's sigma0 scaled to d0 along the model law
    ``sigma0(d) = sigma0_ref (d/d0)**b`` (physics.md section 2).
    """
    d = np.asarray(d_mean_mm, dtype=float)
    s0 = np.asarray(sigma0_mpa, dtype=float)
    return float(np.exp(np.mean(np.log(s0) + b * np.log(d0_mm / d))))


def _line_fit(x: np.ndarray, y: np.ndarray, what: str) -> Tuple[float, float, float]:
    """Ordinary least squares y = slope x + intercept; returns (slope, intercept, R^2)."""
    x_mean, y_mean = float(np.mean(x)), float(np.mean(y))
    dx, dy = x - x_mean, y - y_mean
    sxx, syy = float(dx @ dx), float(dy @ dy)
    if sxx == 0.0:
        raise CalibrationError(what)
    slope = float(dx @ dy) / sxx
    intercept = y_mean - slope * x_mean
    residual = y - (slope * x + intercept)
    r2 = 1.0 - float(residual @ residual) / syy if syy > 0.0 else 1.0
    return slope, intercept, r2


# --- the whole calibration -------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class CalibrationResult:
    """Outcome of :func:`calibrate`.

    ``table``: one row per fraction, sorted by mean size, columns
    ``TABLE_COLUMNS`` (the paper's Table 3 plus n_tests and d_mean_mm).
    ``size_effect_a_mpa``, ``size_exponent_b``: sigma_av = A d^b (MPa, d in mm).
    ``sigma0_ref_mpa``: 37 % strength at ``d0_mm`` (see the module docstring).
    ``weibull_modulus``: mean of the fractions' moduli.
    ``sigma0_size_exponent``: diagnostic only, the free log-log slope of the
    fractions' sigma0 against d_mean (equals b when the moduli agree).
    The size-effect fields are ``None`` when there is one fraction size only;
    ``notes`` then says so.
    """

    table: pd.DataFrame
    fits: Dict[str, dict]
    d0_mm: float
    weibull_modulus: float
    size_effect_a_mpa: Optional[float]
    size_exponent_b: Optional[float]
    sigma0_ref_mpa: Optional[float]
    sigma0_size_exponent: Optional[float]
    notes: Tuple[str, ...] = ()

    @property
    def has_size_effect(self) -> bool:
        return self.size_exponent_b is not None

    def strength_parameters(self) -> Dict[str, float]:
        """The ``breakage:`` values for the run config (keys ``YAML_KEYS``)."""
        if not self.has_size_effect:
            raise CalibrationError("no size-effect fit: strength parameters unavailable")
        return {
            "sigma0_ref_mpa": self.sigma0_ref_mpa,
            "d0_mm": self.d0_mm,
            "size_exponent_b": self.size_exponent_b,
            "weibull_modulus": self.weibull_modulus,
        }


def calibrate(df: pd.DataFrame, d0_mm: float = DEFAULT_D0_MM) -> CalibrationResult:
    """Calibrate the model's strength parameters from compression tests.

    ``df``: tests as returned by :func:`read_tests` (checked again here).  Per
    fraction: sigma = F/d^2 and :func:`weibull_fit`; over fractions:
    :func:`size_effect_fit` of the average strengths, :func:`sigma0_at_reference`
    at ``d0_mm`` with that b, and the mean Weibull modulus.  See the module
    docstring for the definitions and the one-fraction case.
    """
    if not (isinstance(d0_mm, (int, float)) and math.isfinite(d0_mm) and d0_mm > 0):
        raise CalibrationError(f"d0 must be a positive number of mm, got {d0_mm!r}")
    tests = check_tests(df).copy()
    tests[SIGMA_COLUMN] = tensile_strength_mpa(tests[FORCE_COLUMN], tests[DIAMETER_COLUMN])

    rows, fits = [], {}
    for label, group in tests.groupby(FRACTION_COLUMN, sort=False):
        fit = weibull_fit(group[SIGMA_COLUMN].to_numpy())
        fits[label] = fit
        rows.append({
            "fraction": label,
            "n_tests": fit["n"],
            "d_mean_mm": float(group[DIAMETER_COLUMN].mean()),
            "sigma0_mpa": fit["sigma0"],
            "sigma_mean_mpa": fit["mean_strength"],
            "r2": fit["r2"],
            "weibull_modulus": fit["weibull_modulus"],
        })
    table = (pd.DataFrame(rows, columns=list(TABLE_COLUMNS))
             .sort_values("d_mean_mm", kind="stable").reset_index(drop=True))
    modulus = float(table["weibull_modulus"].mean())

    notes: List[str] = []
    a = b = sigma0_ref = sigma0_slope = None
    if table["d_mean_mm"].nunique() >= MIN_FRACTIONS_FOR_SIZE_EFFECT:
        a, b = size_effect_fit(table["d_mean_mm"], table["sigma_mean_mpa"])
        sigma0_ref = sigma0_at_reference(table["d_mean_mm"], table["sigma0_mpa"], b, d0_mm)
        _, sigma0_slope = size_effect_fit(table["d_mean_mm"], table["sigma0_mpa"])
        if len(table) == MIN_FRACTIONS_FOR_SIZE_EFFECT:
            notes.append("only two fractions: the size-effect line passes exactly "
                         "through both points (no check of the power law)")
    else:
        notes.append(f"fewer than {MIN_FRACTIONS_FOR_SIZE_EFFECT} fraction sizes: "
                     "size-effect fit skipped, so no b, no sigma0 at d0 and no "
                     f"{STRENGTH_YAML_FILE} / {SIZE_PLOT_FILE}")
    return CalibrationResult(
        table=table, fits=fits, d0_mm=float(d0_mm), weibull_modulus=modulus,
        size_effect_a_mpa=a, size_exponent_b=b, sigma0_ref_mpa=sigma0_ref,
        sigma0_size_exponent=sigma0_slope, notes=tuple(notes))
