"""Product size statistics from the exact ball list.

``quantile_size`` reads P10/P50/P80 (and the feed's F80) off the exact
mass-weighted cumulative curve of the balls themselves, not off a sieve table:
sort the balls by diameter d_1 <= ... <= d_n, let C_k be the % of the mass in
balls 1..k (so C_n = 100), and join the points (d_k, C_k) by straight lines.
The size at which the curve reaches x % is read off that polyline; below the
first point (x <= C_1) it is the smallest ball. It therefore never exceeds
the largest ball and never falls below the smallest, and it does not move when
the sieve series changes. (Sieve interpolation put F80 of a 14-28 mm feed at
28.27 mm and P50 / P80 up to 0.76 / 1.08 mm off these values.)

``passing`` keeps the sieve table (mass % below each sieve opening) for the
PSD curves; the default series (config.FINE_SIEVES_MM, the 2^(1/4) series
from 1 mm) reaches below the smallest piece the comminution limit allows
(a triple split of a 4 mm ball gives 1.86 mm).
"""
import math

import numpy as np
import pandas as pd


def passing(diameters, masses, sieves):
    """Cumulative mass % passing each sieve (a ball passes if d < sieve size)."""
    diameters = np.asarray(diameters, float)
    masses = np.asarray(masses, float)
    total = np.sum(masses)
    if total == 0:
        return np.full(len(sieves), np.nan)
    order = np.argsort(diameters, kind="stable")
    cum = np.concatenate([[0.0], np.cumsum(masses[order])])
    below = np.searchsorted(diameters[order], np.asarray(sieves, float), side="left")
    return 100.0 * cum[below] / total


def cumulative_curve(diameters, masses):
    """(d sorted, % of the mass in balls up to and including each one)."""
    diameters = np.asarray(diameters, float)
    masses = np.asarray(masses, float)
    order = np.argsort(diameters, kind="stable")
    d = diameters[order]
    cum = np.cumsum(masses[order])
    return d, 100.0 * cum / cum[-1]


def quantile_size(diameters, masses, target):
    """Size at which the exact cumulative mass curve reaches ``target`` % (module doc);
    NaN for an empty list or a target outside [0, 100]."""
    if len(diameters) == 0 or not 0.0 <= target <= 100.0 or np.sum(masses) <= 0:
        return float("nan")
    d, c = cumulative_curve(diameters, masses)
    k = int(np.searchsorted(c, target, side="left"))
    k = min(k, len(d) - 1)
    if k == 0:
        return float(d[0])
    span = c[k] - c[k - 1]
    u = 1.0 if span <= 0 else (target - c[k - 1]) / span
    return float(d[k - 1] + u * (d[k] - d[k - 1]))


def finest_sieve_with_mass(sieves, pct):
    """The smallest sieve whose % passing is above zero (NaN if none)."""
    pct = np.asarray(pct, float)
    carrying = np.flatnonzero(pct > 0)
    return float(np.asarray(sieves, float)[carrying[0]]) if len(carrying) else float("nan")


def product_statistics(d_product, m_product, d_feed, m_feed, sieves):
    """The product's size statistics against its feed (diameters in mm, masses in kg).

    Returns (psd, sizes): psd a table of sieve_mm, product_passing_pct and
    feed_passing_pct; sizes a dict of P10_mm, P50_mm, P80_mm (product), F80_mm
    (feed), reduction_ratio F80 / P80, smallest_product_mm and
    finest_sieve_with_mass_mm (NaN where the product is empty).
    """
    sieves = np.asarray(sieves, float)
    d_product, m_product = np.asarray(d_product, float), np.asarray(m_product, float)
    product = passing(d_product, m_product, sieves)
    psd = pd.DataFrame(dict(sieve_mm=sieves, product_passing_pct=product,
                            feed_passing_pct=passing(d_feed, m_feed, sieves)))
    p80 = quantile_size(d_product, m_product, 80.0)
    f80 = quantile_size(d_feed, m_feed, 80.0)
    sizes = dict(P10_mm=quantile_size(d_product, m_product, 10.0),
                 P50_mm=quantile_size(d_product, m_product, 50.0), P80_mm=p80, F80_mm=f80,
                 reduction_ratio=f80 / p80 if p80 and not math.isnan(p80) else np.nan,
                 smallest_product_mm=float(d_product.min()) if len(d_product) else np.nan,
                 finest_sieve_with_mass_mm=finest_sieve_with_mass(sieves, product))
    return psd, sizes
