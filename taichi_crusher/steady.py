"""Steady state of a choke-fed run, measured from its time series (docs/choke.md).

A choke-fed crusher starts empty, fills, and after a transient its exit mass
flow and hold-up fluctuate about constant means. The rule used here, stated
once and tested on synthetic series:

1. **Batches of whole gyrations.** The exit mass flow of batch k is the mass
   that left during it over its length; the hold-up its time average. Whole
   gyrations remove the periodic part of both.
2. **The transient, cut by MSER** (White 1997, the marginal standard error
   rule): the warm-up end d minimises the squared standard error of the mean of
   the batches after d, sum((x_i - mean_d)^2) / (n - d)^2, over d <= n / 2. A
   minimum past the first half means the series has not settled yet.
3. **Stationary from there**: for both series the batches after the cut show
   no linear trend (the slope's t-statistic within the two-sided 95 % quantile)
   and at least ``min_batches`` remain. The later of the two cuts is the start.
4. **Means with their confidence interval** from the batch means (Student t),
   after merging neighbouring batches down to at most 20, and further while
   their lag-1 autocorrelation r is significant (|r| > 2 / sqrt(n)), keeping
   at least 10; what correlation is left widens the interval by
   sqrt((1 + r) / (1 - r)).
"""
import math
from dataclasses import dataclass
from statistics import NormalDist

import numpy as np


def t_quantile(p, dof):
    """Student t quantile t_p with ``dof`` degrees of freedom (exact for 1 and 2;
    Cornish-Fisher, Abramowitz & Stegun 26.7.5, within 0.15 % from 3 on)."""
    if dof < 1:
        raise ValueError(f"degrees of freedom {dof} < 1")
    if dof == 1:
        return math.tan(math.pi * (p - 0.5))
    if dof == 2:
        return (2 * p - 1) / math.sqrt(2 * p * (1 - p))
    z, v = NormalDist().inv_cdf(p), float(dof)
    return (z + (z ** 3 + z) / (4 * v) + (5 * z ** 5 + 16 * z ** 3 + 3 * z) / (96 * v ** 2)
            + (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / (384 * v ** 3)
            + (79 * z ** 9 + 776 * z ** 7 + 1482 * z ** 5 - 1920 * z ** 3 - 945 * z)
            / (92160 * v ** 4))


def batch_edges(t_start, t_end, period, per_batch=1):
    """Edges (s) of the batches of ``per_batch`` whole periods in [t_start, t_end]."""
    width = period * per_batch
    n = int(math.floor((t_end - t_start) / width + 1e-9))
    return t_start + width * np.arange(n + 1)


def batch_rates(t, cumulative, edges):
    """Mean rate of a cumulative series (e.g. mass exited, kg) over each batch:
    its increase across the batch over the batch's length (interpolated at the edges)."""
    c = np.interp(edges, t, cumulative)
    return np.diff(c) / np.diff(edges)


def batch_averages(t, level, edges):
    """Time average of a level series (e.g. hold-up, kg) over each batch (trapezoids
    on the samples, the edges interpolated)."""
    t, level = np.asarray(t, float), np.asarray(level, float)
    out = np.empty(len(edges) - 1)
    for k in range(len(out)):
        a, b = edges[k], edges[k + 1]
        inside = (t > a) & (t < b)
        tt = np.concatenate([[a], t[inside], [b]])
        yy = np.concatenate([[np.interp(a, t, level)], level[inside], [np.interp(b, t, level)]])
        out[k] = np.sum(0.5 * (yy[1:] + yy[:-1]) * np.diff(tt)) / (b - a)
    return out


def mser(x):
    """MSER warm-up cut: the d in [0, n // 2] minimising sum((x[d:] - mean)^2) / (n - d)^2.
    Returns (d, settled): settled is False when the minimum is at the half-way bound
    (the transient may not be over)."""
    x = np.asarray(x, float)
    n = len(x)
    if n < 4:
        return 0, False
    best, where = np.inf, 0
    for d in range(n // 2 + 1):
        tail = x[d:]
        stat = np.sum((tail - tail.mean()) ** 2) / (n - d) ** 2
        if stat < best:
            best, where = stat, d
    return where, where < n // 2


def trend_t(x):
    """t-statistic of the least-squares slope of x against its index (0 for a flat series)."""
    x = np.asarray(x, float)
    n = len(x)
    if n < 3:
        return np.inf
    i = np.arange(n, dtype=float)
    slope, icept = np.polyfit(i, x, 1)
    resid = x - (slope * i + icept)
    s2 = np.sum(resid ** 2) / (n - 2)
    se = math.sqrt(s2 / np.sum((i - i.mean()) ** 2)) if s2 > 0 else 0.0
    return 0.0 if se == 0.0 and slope == 0.0 else (slope / se if se > 0 else np.inf)


@dataclass
class MeanCI:
    mean: float
    half_width: float
    batches: int          # batches used (after merging)
    lag1: float           # lag-1 autocorrelation of those batches

    @property
    def low(self):
        return self.mean - self.half_width

    @property
    def high(self):
        return self.mean + self.half_width


def lag1(x):
    x = np.asarray(x, float) - np.mean(x)
    den = np.sum(x * x)
    return float(np.sum(x[1:] * x[:-1]) / den) if den > 0 else 0.0


def mean_ci(x, confidence=0.95, min_batches=10, max_batches=20):
    """Mean of batch means with its Student-t confidence interval. Neighbouring batches
    are merged in pairs while more than ``max_batches`` remain or their lag-1
    autocorrelation r exceeds 2 / sqrt(n), as long as ``min_batches`` would remain; the
    interval is then widened by sqrt((1 + r) / (1 - r)) for the correlation left (r > 0).
    On AR(1) batches of correlation up to 0.5 it covers the mean 94-97 % of the time
    at 95 % (tests/test_steady.py); far more correlated batches need a longer window."""
    x = np.asarray(x, float)
    if len(x) < 2:
        raise ValueError(f"a confidence interval needs at least 2 batches, got {len(x)}")
    while len(x) // 2 >= min_batches and (len(x) > max_batches or
                                          abs(lag1(x)) > 2.0 / math.sqrt(len(x))):
        m = len(x) // 2 * 2
        x = 0.5 * (x[:m:2] + x[1:m:2])
    n, r = len(x), lag1(x)
    widen = math.sqrt((1 + max(r, 0.0)) / (1 - max(r, 0.0))) if r < 1 else np.inf
    half = widen * t_quantile(0.5 + confidence / 2, n - 1) * np.std(x, ddof=1) / math.sqrt(n)
    return MeanCI(float(np.mean(x)), float(half), n, r)


@dataclass
class SteadyState:
    steady: bool
    start: int            # first batch of the steady part (index into the batches)
    reason: str


def detect(flow, holdup, min_batches=10):
    """The first batch from which both batch series are stationary (rule 2-3 above)."""
    flow, holdup = np.asarray(flow, float), np.asarray(holdup, float)
    n = len(flow)
    if n < 2 * min_batches:
        return SteadyState(False, n, f"{n} batches: at least {2 * min_batches} are needed "
                                     f"to find a transient and keep {min_batches}")
    cuts = []
    for name, x in (("exit mass flow", flow), ("hold-up", holdup)):
        d, settled = mser(x)
        if not settled:
            return SteadyState(False, n, f"{name} has not settled (MSER cut at the half-way "
                                         f"bound, batch {d} of {n})")
        cuts.append(d)
    start = max(cuts)
    if n - start < min_batches:
        return SteadyState(False, n, f"only {n - start} batches after the transient "
                                     f"(need {min_batches})")
    crit = t_quantile(0.975, n - start - 2)
    for name, x in (("exit mass flow", flow), ("hold-up", holdup)):
        t = trend_t(x[start:])
        if abs(t) > crit:
            return SteadyState(False, start, f"{name} still trends after batch {start} "
                                             f"(slope t = {t:.2f}, limit {crit:.2f})")
    return SteadyState(True, start, f"steady from batch {start} of {n}")
