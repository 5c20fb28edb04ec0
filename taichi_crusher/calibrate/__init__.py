"""Weibull calibration of particle strength from diametrical compression tests: fit.py
reads and checks the tests and fits the Weibull and size-effect laws (the method is in
its docstring), report.py writes the table, the figures and strength.yaml and runs the
``calibrate`` command."""
from .fit import (DEFAULT_D0_MM, DEFAULT_OUT_DIR, DIAMETER_COLUMN, EXIT_BAD_INPUT, FIGURE_DPI,
                  FIRST_DATA_ROW, FORCE_COLUMN, FRACTION_COLUMN, MAX_ROW_ERRORS_LISTED,
                  MIN_FRACTIONS_FOR_SIZE_EFFECT, MIN_TESTS_PER_FRACTION, NUMERIC_COLUMNS,
                  REQUIRED_COLUMNS, ROW_COLUMN, SIGMA_COLUMN, SIZE_PLOT_FILE, STRENGTH_YAML_FILE,
                  SURVIVAL_PLOT_FILE, TABLE_COLUMNS, TABLE_FILE, YAML_KEYS, YAML_SECTION,
                  YAML_SIGNIFICANT_DIGITS, CalibrationError, CalibrationResult, calibrate,
                  check_tests, mean_rank_survival, power_law, read_tests, sigma0_at_reference,
                  size_effect_fit, tensile_strength_mpa, weibull_fit)
from .report import (add_arguments, format_report, run, strength_yaml, write_outputs)

__all__ = [
    "DEFAULT_D0_MM", "DEFAULT_OUT_DIR", "DIAMETER_COLUMN", "EXIT_BAD_INPUT", "FIGURE_DPI",
    "FIRST_DATA_ROW", "FORCE_COLUMN", "FRACTION_COLUMN", "MAX_ROW_ERRORS_LISTED",
    "MIN_FRACTIONS_FOR_SIZE_EFFECT", "MIN_TESTS_PER_FRACTION", "NUMERIC_COLUMNS",
    "REQUIRED_COLUMNS", "ROW_COLUMN", "SIGMA_COLUMN", "SIZE_PLOT_FILE", "STRENGTH_YAML_FILE",
    "SURVIVAL_PLOT_FILE", "TABLE_COLUMNS", "TABLE_FILE", "YAML_KEYS", "YAML_SECTION",
    "YAML_SIGNIFICANT_DIGITS", "CalibrationError", "CalibrationResult", "calibrate", "check_tests",
    "mean_rank_survival", "power_law", "read_tests", "sigma0_at_reference", "size_effect_fit",
    "tensile_strength_mpa", "weibull_fit", "add_arguments", "format_report", "run",
    "strength_yaml", "write_outputs",
]
