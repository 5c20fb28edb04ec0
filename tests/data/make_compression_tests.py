"""Write tests/data/compression_tests.csv: SYNTHETIC diametrical compression tests.

These are NOT measured data.  They are drawn, at a fixed seed, from the Weibull
laws of the paper's Table 3 ("Experimental calibration", Glensanda ballast):

    fraction    sigma0 (37 % strength)   Weibull modulus m
    14-28 mm    20.12 MPa                3.0895
    30-37.5 mm  12.61 MPa                3.2859
    40-60 mm     9.49 MPa                2.4398

For each fraction, TESTS_PER_FRACTION tests (30, as in the paper):

* diameter d uniform within the fraction's bounds, mm;
* strength by inverse transform of P_s = exp(-(sigma/sigma0)^m):
  sigma = sigma0 * (-ln U)^(1/m), U uniform in (0, 1), MPa;
* force at failure from the paper's sigma = F / d^2: F = sigma * d^2
  (MPa = N/mm^2 and d in mm give F in N).

Values are rounded to a lab-like resolution (0.01 mm, 0.1 N).  A ``specimen``
column is included as an example of an extra column, which the reader ignores.

Run:  python tests/data/make_compression_tests.py   (rewrites the CSV in place)
"""
from pathlib import Path

import numpy as np
import pandas as pd

SEED = 20240606
TESTS_PER_FRACTION = 30
DIAMETER_DECIMALS = 2   # 0.01 mm
FORCE_DECIMALS = 1      # 0.1 N
OUTPUT = Path(__file__).with_name("compression_tests.csv")

#: (label, d_min_mm, d_max_mm, sigma0_mpa, weibull_modulus) from paper Table 3.
TABLE3_FRACTIONS = (
    ("14-28", 14.0, 28.0, 20.12, 3.0895),
    ("30-37.5", 30.0, 37.5, 12.61, 3.2859),
    ("40-60", 40.0, 60.0, 9.49, 2.4398),
)


def make_tests(seed: int = SEED, tests_per_fraction: int = TESTS_PER_FRACTION) -> pd.DataFrame:
    """Draw the synthetic tests (columns specimen, fraction, diameter_mm, force_n)."""
    rng = np.random.default_rng(seed)
    frames = []
    for label, d_min, d_max, sigma0, modulus in TABLE3_FRACTIONS:
        diameter = rng.uniform(d_min, d_max, tests_per_fraction)
        uniform = 1.0 - rng.random(tests_per_fraction)          # in (0, 1]
        sigma = sigma0 * (-np.log(uniform)) ** (1.0 / modulus)
        force = sigma * diameter ** 2
        frames.append(pd.DataFrame({
            "specimen": [f"{label}/{k + 1:02d}" for k in range(tests_per_fraction)],
            "fraction": label,
            "diameter_mm": np.round(diameter, DIAMETER_DECIMALS),
            "force_n": np.round(force, FORCE_DECIMALS),
        }))
    return pd.concat(frames, ignore_index=True)


def main() -> None:
    make_tests().to_csv(OUTPUT, index=False)
    print(f"wrote {OUTPUT}")


if __name__ == "__main__":
    main()
