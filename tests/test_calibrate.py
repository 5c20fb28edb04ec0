"""Tests of taichi_crusher.calibrate (Weibull calibration, issue 6).

Source of the method: the paper's section "Experimental calibration" (eqs. 4,
6-8, Table 3, Figs 6-7) and physics.md section 8.
"""
import argparse
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from taichi_crusher import calibrate as cal

DATA_DIR = Path(__file__).parent / "data"
EXAMPLE_CSV = DATA_DIR / "compression_tests.csv"

#: Paper Table 3: (sigma0 MPa, Weibull modulus m) per fraction.
TABLE3_LAWS = ((20.12, 3.0895), (12.61, 3.2859), (9.49, 2.4398))
TESTS_PER_FRACTION = 30          # as in the paper
REPEATS = 400                    # seeds for the sampling spread
BAND_PERCENT = (2.5, 97.5)       # central 95 % of the fitted values
FIXED_SEED = 12345
PAPER_A, PAPER_B = 480.03, -1.1  # paper: sigma_av = 480.03 d^-1.1
EXACT = 1e-12


def draw_weibull(rng, sigma0, modulus, n=TESTS_PER_FRACTION):
    """Strengths with P_s = exp(-(sigma/sigma0)^m): numpy's Weibull(m) scaled by sigma0."""
    return sigma0 * rng.weibull(modulus, n)


def parser():
    return cal.add_arguments(argparse.ArgumentParser(prog="taichi-crusher calibrate"))


def run_cli(*argv):
    return cal.run(parser().parse_args([str(a) for a in argv]))


def write_csv(path, text):
    path.write_text(text)
    return path


# --- the Weibull fit ---------------------------------------------------------------

def test_mean_rank_of_weakest_and_strongest_of_30():
    """Paper eq. 6, P_s,i = 1 - i/(N+1): for N = 30 the weakest test has 30/31, the
    strongest 1/31, and weibull_fit gives the weakest strength the largest P_s."""
    survival = cal.mean_rank_survival(30)
    assert survival[0] == pytest.approx(30 / 31, abs=EXACT)
    assert survival[-1] == pytest.approx(1 / 31, abs=EXACT)
    assert np.all(np.diff(survival) < 0)
    fit = cal.weibull_fit(np.random.default_rng(0).permutation(np.arange(1.0, 31.0)))
    assert fit["sigma_sorted"][0] == 1.0 and fit["survival"][0] == pytest.approx(30 / 31)
    assert fit["sigma_sorted"][-1] == 30.0 and fit["survival"][-1] == pytest.approx(1 / 31)


@pytest.mark.parametrize("sigma0, modulus", TABLE3_LAWS)
def test_weibull_fit_exact_on_plotting_positions(sigma0, modulus):
    """Strengths placed exactly on the Weibull law at the mean ranks,
    sigma_i = sigma0 (ln(1/P_s,i))^(1/m), lie on the line
    ln(ln(1/P_s)) = m ln(sigma) - m ln(sigma0) (paper eq. 8): the fit returns m
    and sigma0 to rounding and R^2 = 1, whatever the input order."""
    survival = cal.mean_rank_survival(TESTS_PER_FRACTION)
    sigma = sigma0 * np.log(1.0 / survival) ** (1.0 / modulus)
    fit = cal.weibull_fit(sigma[::-1])
    assert fit["weibull_modulus"] == pytest.approx(modulus, rel=EXACT)
    assert fit["sigma0"] == pytest.approx(sigma0, rel=EXACT)
    assert fit["r2"] == pytest.approx(1.0, abs=EXACT)
    assert fit["n"] == TESTS_PER_FRACTION
    assert fit["mean_strength"] == pytest.approx(sigma.mean(), rel=EXACT)


@pytest.mark.parametrize("sigma0, modulus", TABLE3_LAWS)
def test_weibull_fit_recovers_known_law_within_sampling_spread(sigma0, modulus):
    """30 strengths from P_s = exp(-(sigma/sigma0)^m) (Table 3 laws), fitted by the
    mean-rank least-squares line (paper eqs. 6-8) for REPEATS seeds: the true m
    and sigma0 lie in the central 95 % band of the fitted values, the fit at one
    fixed seed lies in that band too (its error is a typical sampling error), and
    the band is narrow enough to exclude m off by a factor 2 or sigma0 by 25 %."""
    fits = [cal.weibull_fit(draw_weibull(np.random.default_rng(seed), sigma0, modulus))
            for seed in range(REPEATS)]
    moduli = np.array([f["weibull_modulus"] for f in fits])
    sigma0s = np.array([f["sigma0"] for f in fits])
    m_low, m_high = np.percentile(moduli, BAND_PERCENT)
    s_low, s_high = np.percentile(sigma0s, BAND_PERCENT)
    assert m_low < modulus < m_high
    assert s_low < sigma0 < s_high
    assert m_high < 2 * modulus and m_low > modulus / 2
    assert s_high < 1.25 * sigma0 and s_low > sigma0 / 1.25

    one = cal.weibull_fit(draw_weibull(np.random.default_rng(FIXED_SEED), sigma0, modulus))
    assert m_low < one["weibull_modulus"] < m_high
    assert s_low < one["sigma0"] < s_high
    assert 0.8 < one["r2"] <= 1.0


def test_weibull_fit_rejects_too_few_or_bad_strengths():
    """A line needs more than 2 points (MIN_TESTS_PER_FRACTION = 3) and ln(sigma)
    needs sigma > 0 with some spread."""
    with pytest.raises(cal.CalibrationError, match="at least 3"):
        cal.weibull_fit([1.0, 2.0])
    with pytest.raises(cal.CalibrationError, match="positive"):
        cal.weibull_fit([1.0, 2.0, -3.0])
    with pytest.raises(cal.CalibrationError, match="equal"):
        cal.weibull_fit([2.0, 2.0, 2.0])


# --- the size effect ---------------------------------------------------------------

def test_size_effect_fit_exact_for_noise_free_power_law():
    """sigma_av = A d^b (paper Fig. 7, A = 480.03, b = -1.1): a log-log least-squares
    fit of noise-free points returns A and b to rounding."""
    d = np.array([21.0, 33.75, 50.0, 80.0])
    a, b = cal.size_effect_fit(d, PAPER_A * d ** PAPER_B)
    assert b == pytest.approx(PAPER_B, rel=EXACT)
    assert a == pytest.approx(PAPER_A, rel=EXACT)
    assert cal.power_law(a, b, 28.0) == pytest.approx(PAPER_A * 28.0 ** PAPER_B, rel=EXACT)


def test_sigma0_at_reference_exact_on_model_law():
    """Fractions on the model law sigma0(d) = sigma0_ref (d/d0)^b (physics.md 2;
    Table 4: 18.2 MPa at d0 = 28 mm, b = -1.1) give back sigma0_ref exactly; the
    paper's 14 mm value 18.2 * 0.5^-1.1 = 39.2 MPa (text: 38.6) follows."""
    d = np.array([21.0, 33.75, 50.0])
    sigma0 = 18.2 * (d / 28.0) ** PAPER_B
    assert cal.sigma0_at_reference(d, sigma0, PAPER_B, 28.0) == pytest.approx(18.2, rel=EXACT)
    assert cal.sigma0_at_reference([14.0], [18.2 * 0.5 ** PAPER_B], PAPER_B) == pytest.approx(18.2)


def test_size_effect_fit_needs_two_sizes():
    """One size cannot give a slope b."""
    with pytest.raises(cal.CalibrationError, match="distinct sizes"):
        cal.size_effect_fit([20.0, 20.0], [10.0, 11.0])


def test_calibrate_on_noise_free_fractions():
    """Three fractions with strengths on their Weibull plotting positions and
    sigma0_k = 18.2 (d_k/28)^-1.1, common m = 2.65 (Table 4): sigma_av = sigma0
    * const, so b = -1.1 from the averages, sigma0_ref = 18.2 MPa, m = 2.65."""
    modulus, survival = 2.65, cal.mean_rank_survival(TESTS_PER_FRACTION)
    frames = []
    for label, d in (("a", 21.0), ("b", 33.75), ("c", 50.0)):
        sigma = 18.2 * (d / 28.0) ** PAPER_B * np.log(1 / survival) ** (1 / modulus)
        frames.append(pd.DataFrame({"fraction": label, "diameter_mm": d,
                                    "force_n": sigma * d ** 2}))
    result = cal.calibrate(pd.concat(frames, ignore_index=True))
    assert list(result.table.columns) == list(cal.TABLE_COLUMNS)
    assert result.size_exponent_b == pytest.approx(PAPER_B, rel=1e-9)
    assert result.sigma0_ref_mpa == pytest.approx(18.2, rel=1e-9)
    assert result.sigma0_size_exponent == pytest.approx(PAPER_B, rel=1e-9)
    assert result.weibull_modulus == pytest.approx(modulus, rel=1e-9)
    assert result.strength_parameters()["d0_mm"] == 28.0


#: A known strength law for whole calibrations: Table 4's sigma0_ref = 18.2 MPa at
#: d0 = 28 mm, b = -1.1, m = 2.65, over the paper's three fractions (Table 3 bounds).
LAW_SIGMA0_REF, LAW_D0, LAW_B, LAW_M = 18.2, 28.0, -1.1, 2.65
LAW_FRACTIONS = (("14-28", 14.0, 28.0), ("30-37.5", 30.0, 37.5), ("40-60", 40.0, 60.0))
CALIBRATION_REPEATS = 300


def law_sigma0(d_mm):
    """The law's 37 % strength at size d (mm): sigma0_ref (d / d0)^b, MPa."""
    return LAW_SIGMA0_REF * (d_mm / LAW_D0) ** LAW_B


def draw_compression_tests(seed):
    """Synthetic tests from the known law: per fraction, 30 diameters uniform in its
    bounds and strengths from P_s = exp(-(sigma / sigma0)^m) with sigma0 the law's at
    the fraction's middle size (one Weibull law per fraction, as the paper assumes and
    tests/data/make_compression_tests.py draws), force F = sigma d^2."""
    rng = np.random.default_rng(seed)
    frames = []
    for label, lo, hi in LAW_FRACTIONS:
        d = rng.uniform(lo, hi, TESTS_PER_FRACTION)
        sigma = draw_weibull(rng, law_sigma0((lo + hi) / 2), LAW_M)
        frames.append(pd.DataFrame({"fraction": label, "diameter_mm": d,
                                    "force_n": sigma * d ** 2}))
    return pd.concat(frames, ignore_index=True)


def test_calibration_recovers_the_generating_law_within_its_sampling_band(tmp_path, capsys):
    """The whole calibration (Weibull fit per fraction, size law, sigma0 at d0, mean
    modulus) on tests drawn from a known law, against that law's sampling band.

    The band: calibrate() itself on CALIBRATION_REPEATS independent draws (a numpy
    Monte Carlo of the estimator), central 95 % of each fitted value. Asserted: the
    law's sigma0_ref, b and m (and each fraction's sigma0 and m) lie inside their
    bands, so the estimator targets the law (the least-squares mean-rank m runs about
    10 % low for 30 tests, its known bias, which the band still holds); the band is
    narrow enough to mean something (sigma0_ref within 20 %, b within 0.5, m within
    40 %); and one fixed-seed draw, written as a CSV and run through the calibrate
    command, gives a strength.yaml and weibull_table.csv whose values lie inside the
    bands (its error is a typical sampling error)."""
    fits = [cal.calibrate(draw_compression_tests(seed)) for seed in range(CALIBRATION_REPEATS)]
    overall = {"sigma0_ref_mpa": (LAW_SIGMA0_REF, [f.sigma0_ref_mpa for f in fits]),
               "size_exponent_b": (LAW_B, [f.size_exponent_b for f in fits]),
               "weibull_modulus": (LAW_M, [f.weibull_modulus for f in fits])}
    bands = {key: np.percentile(values, BAND_PERCENT) for key, (_, values) in overall.items()}
    for key, (truth, _) in overall.items():
        low, high = bands[key]
        assert low < truth < high, (key, truth, low, high)
    s_low, s_high = bands["sigma0_ref_mpa"]
    assert s_low > LAW_SIGMA0_REF / 1.2 and s_high < 1.2 * LAW_SIGMA0_REF
    b_low, b_high = bands["size_exponent_b"]
    assert b_low > LAW_B - 0.5 and b_high < LAW_B + 0.5
    m_low, m_high = bands["weibull_modulus"]
    assert m_low > 0.6 * LAW_M and m_high < 1.4 * LAW_M
    fraction_bands = {}
    for k, (label, lo, hi) in enumerate(LAW_FRACTIONS):
        for column, truth in (("sigma0_mpa", law_sigma0((lo + hi) / 2)),
                              ("weibull_modulus", LAW_M)):
            values = [f.table[column].iloc[k] for f in fits]
            low, high = np.percentile(values, BAND_PERCENT)
            assert low < truth < high, (label, column, truth, low, high)
            fraction_bands[label, column] = (low, high)

    csv = tmp_path / "tests.csv"
    draw_compression_tests(FIXED_SEED).to_csv(csv, index=False)
    out = tmp_path / "out"
    assert run_cli(csv, "--out", out, "--d0-mm", LAW_D0) == 0
    capsys.readouterr()
    fitted = yaml.safe_load((out / cal.STRENGTH_YAML_FILE).read_text())["breakage"]
    assert fitted["d0_mm"] == LAW_D0
    for key, (low, high) in bands.items():
        assert low < fitted[key] < high, (key, fitted[key], low, high)
    table = pd.read_csv(out / cal.TABLE_FILE, dtype={"fraction": str})
    assert table["fraction"].tolist() == [f[0] for f in LAW_FRACTIONS]
    for _, row in table.iterrows():
        for column in ("sigma0_mpa", "weibull_modulus"):
            low, high = fraction_bands[row["fraction"], column]
            assert low < row[column] < high, (row["fraction"], column, row[column], low, high)


# --- bad input -------------------------------------------------------------------

HEADER = "fraction,diameter_mm,force_n\n"
GOOD_ROWS = "".join(f"14-28,{d},{f}\n" for d, f in ((20, 8000), (21, 9000), (22, 7000)))
BAD_INPUTS = {
    "missing column": ("fraction,diameter_mm\n14-28,20\n14-28,21\n14-28,22\n",
                       r"missing column\(s\) 'force_n'"),
    "non-numeric": (HEADER + GOOD_ROWS + "40-60,50,abc\n40-60,51,9\n40-60,52,9\n",
                    r"row 5: column 'force_n' is not a number: 'abc'"),
    "non-positive force": (HEADER + GOOD_ROWS.replace("9000", "0"),
                           r"row 3: column 'force_n' must be positive"),
    "negative diameter": (HEADER + GOOD_ROWS.replace("22,", "-22,"),
                          r"row 4: column 'diameter_mm' must be positive"),
    "NaN": (HEADER + GOOD_ROWS.replace("20,", "nan,"),
            r"row 2: column 'diameter_mm' is not a finite number"),
    "empty cell": (HEADER + GOOD_ROWS.replace("21,9000", "21,"),
                   r"row 3: column 'force_n' is empty"),
    "too few tests": (HEADER + GOOD_ROWS + "40-60,50,9000\n40-60,51,9000\n",
                      r"fraction '40-60' has 2 test\(s\) \(row\(s\) 5, 6\); at least 3"),
    "empty file": ("", r"file is empty"),
    "header only": (HEADER, r"no data rows"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_fails_with_message_and_writes_nothing(case, tmp_path, capsys):
    """Each bad CSV makes read_tests raise CalibrationError naming the row
    (spreadsheet numbering, header = row 1) or column, and run() prints
    'error: ...' to stderr, returns 2 and creates no output folder."""
    text, message = BAD_INPUTS[case]
    csv = write_csv(tmp_path / "tests.csv", text)
    with pytest.raises(cal.CalibrationError, match=message):
        cal.read_tests(csv)
    out = tmp_path / "out"
    assert run_cli(csv, "--out", out) == cal.EXIT_BAD_INPUT
    stderr = capsys.readouterr().err
    assert stderr.startswith("error: ") and re.search(message, stderr)
    assert not out.exists()


def test_missing_file_fails_and_writes_nothing(tmp_path, capsys):
    """A missing TESTS.csv: error naming the path, exit code 2, nothing written."""
    out = tmp_path / "out"
    assert run_cli(tmp_path / "absent.csv", "--out", out) == cal.EXIT_BAD_INPUT
    assert "absent.csv: no such file" in capsys.readouterr().err
    assert not out.exists()


def test_bad_d0_fails_and_writes_nothing(tmp_path, capsys):
    """--d0-mm must be a positive length."""
    out = tmp_path / "out"
    assert run_cli(EXAMPLE_CSV, "--out", out, "--d0-mm", "-1") == cal.EXIT_BAD_INPUT
    assert "d0 must be a positive" in capsys.readouterr().err
    assert not out.exists()


def test_extra_columns_ignored_and_blank_lines_keep_row_numbers(tmp_path):
    """Unknown columns are ignored; a blank line still counts as a spreadsheet
    row, so the row named in a message is the one a spreadsheet shows."""
    csv = write_csv(tmp_path / "t.csv", "note,fraction,diameter_mm,force_n\n"
                    "x,14-28,20,8000\n\nx,14-28,21,9000\nx,14-28,22,-7\n")
    with pytest.raises(cal.CalibrationError, match=r"row 5: column 'force_n'"):
        cal.read_tests(csv)
    csv.write_text(csv.read_text().replace("-7", "7000"))
    tests = cal.read_tests(csv)
    assert list(tests.columns) == ["fraction", "diameter_mm", "force_n", "csv_row"]
    assert tests["csv_row"].tolist() == [2, 4, 5]


def test_single_fraction_skips_size_effect(tmp_path, capsys):
    """Decision: with one fraction size there is no b (size_effect_fit needs two
    sizes), so run() succeeds, notes the skip on stderr and writes the Weibull
    table and survival plot but no strength_size.png and no strength.yaml."""
    csv = write_csv(tmp_path / "one.csv", HEADER + GOOD_ROWS)
    out = tmp_path / "out"
    assert run_cli(csv, "--out", out) == 0
    assert "size-effect fit skipped" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == sorted([cal.TABLE_FILE, cal.SURVIVAL_PLOT_FILE])
    result = cal.calibrate(cal.read_tests(csv))
    assert not result.has_size_effect and result.size_exponent_b is None
    with pytest.raises(cal.CalibrationError):
        result.strength_parameters()


# --- end to end --------------------------------------------------------------------

def test_run_end_to_end_on_example_data(tmp_path, capsys):
    """run() on tests/data/compression_tests.csv (synthetic Table 3 draws) writes the
    four outputs and nothing else; strength.yaml loads with yaml.safe_load and has
    breakage: sigma0_ref_mpa, d0_mm, size_exponent_b, weibull_modulus consistent
    with calibrate(); the table has one row per fraction, sorted by size."""
    out = tmp_path / "calibration_out"
    assert run_cli(EXAMPLE_CSV, "--out", out) == 0
    stdout = capsys.readouterr().out
    assert "sigma0_ref_mpa" in stdout and str(out) in stdout
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([cal.TABLE_FILE, cal.SURVIVAL_PLOT_FILE,
                            cal.SIZE_PLOT_FILE, cal.STRENGTH_YAML_FILE])
    for png in (cal.SURVIVAL_PLOT_FILE, cal.SIZE_PLOT_FILE):
        assert (out / png).read_bytes().startswith(b"\x89PNG")

    loaded = yaml.safe_load((out / cal.STRENGTH_YAML_FILE).read_text())
    assert list(loaded) == ["breakage"]
    assert list(loaded["breakage"]) == list(cal.YAML_KEYS) == [
        "sigma0_ref_mpa", "d0_mm", "size_exponent_b", "weibull_modulus"]
    result = cal.calibrate(cal.read_tests(EXAMPLE_CSV))
    for key, value in result.strength_parameters().items():
        assert loaded["breakage"][key] == pytest.approx(value, rel=1e-5)
    assert loaded["breakage"]["d0_mm"] == 28.0

    table = pd.read_csv(out / cal.TABLE_FILE, dtype={"fraction": str})
    assert list(table.columns) == list(cal.TABLE_COLUMNS)
    assert table["fraction"].tolist() == ["14-28", "30-37.5", "40-60"]
    assert table["n_tests"].tolist() == [30, 30, 30]
    assert table["d_mean_mm"].is_monotonic_increasing
    assert result.weibull_modulus == pytest.approx(table["weibull_modulus"].mean())

    assert run_cli(EXAMPLE_CSV, "--out", out) == 0   # overwrite in place
    assert sorted(p.name for p in out.iterdir()) == names   # no temp files left


def test_example_data_is_what_the_generator_writes():
    """tests/data/compression_tests.csv is reproducible from its generator (fixed seed)."""
    sys.path.insert(0, str(DATA_DIR))
    try:
        import make_compression_tests as generator
    finally:
        sys.path.remove(str(DATA_DIR))
    expected = generator.make_tests()
    stored = pd.read_csv(EXAMPLE_CSV, dtype={"fraction": str})
    pd.testing.assert_frame_equal(stored, expected, check_dtype=False)


def test_calibrate_module_does_not_import_taichi():
    """calibrate/ is pure numpy/pandas: importing it must not load Taichi."""
    code = "import sys, taichi_crusher.calibrate; sys.exit('taichi' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
