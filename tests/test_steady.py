"""Steady-state detection and confidence intervals on synthetic series with known answers."""
import math

import numpy as np
import pytest

from taichi_crusher import steady


@pytest.mark.parametrize("p, dof, ref", [(0.975, 1, 12.7062), (0.975, 2, 4.3027),
                                         (0.975, 3, 3.1824), (0.975, 4, 2.7764),
                                         (0.975, 10, 2.2281), (0.975, 30, 2.0423),
                                         (0.995, 5, 4.0321), (0.95, 20, 1.7247)])
def test_t_quantiles_match_the_tables(p, dof, ref):
    assert steady.t_quantile(p, dof) == pytest.approx(ref, rel=1.5e-3)


def test_batches_of_whole_periods_give_the_rate_and_the_mean_exactly():
    t = np.linspace(0.0, 2.0, 2001)
    period = 0.2
    edges = steady.batch_edges(0.0, 2.0, period)
    assert len(edges) == 11
    mass = 3.0 * t + 0.01 * np.sin(2 * np.pi * t / period)     # kg: 3 kg/s and a ripple
    assert np.allclose(steady.batch_rates(t, mass, edges), 3.0, rtol=1e-9)
    level = 5.0 + np.sin(2 * np.pi * t / period)               # kg: mean 5 over whole periods
    assert np.allclose(steady.batch_averages(t, level, edges), 5.0, atol=1e-5)


def transient(n, tau, rng, mean=10.0, jump=-8.0, noise=0.3):
    """A series that starts at mean + jump and relaxes to mean with time constant tau
    (batches), plus white noise."""
    k = np.arange(n)
    return mean + jump * np.exp(-k / tau) + rng.normal(0.0, noise, n)


def test_the_transient_is_cut_where_it_falls_into_the_noise():
    rng = np.random.default_rng(3)
    flow = transient(60, 4.0, rng)
    hold = transient(60, 6.0, rng, mean=50.0, jump=-50.0, noise=1.0)
    s = steady.detect(flow, hold)
    assert s.steady, s.reason
    # the hold-up's transient (8 % of its jump... 1 noise sigma at k = 6 ln(50) = 23)
    # must be cut; a cut far past it would waste the steady part
    assert 12 <= s.start <= 30
    ci = steady.mean_ci(flow[s.start:])
    assert ci.low < 10.0 < ci.high


def test_a_series_still_filling_is_not_steady():
    rng = np.random.default_rng(4)
    n = 40
    flow = 10.0 + rng.normal(0.0, 0.3, n)
    ramp = np.linspace(0.0, 40.0, n) + rng.normal(0.0, 1.0, n)     # hold-up still rising
    s = steady.detect(flow, ramp)
    assert not s.steady and "hold-up" in s.reason


def test_too_few_batches_say_so():
    s = steady.detect(np.ones(8), np.ones(8))
    assert not s.steady and "at least 20" in s.reason


@pytest.mark.parametrize("phi", [0.0, 0.5])
def test_the_interval_covers_the_known_mean_as_often_as_it_says(phi):
    """AR(1) batch means (correlation phi) about a known mean: the 95 % interval covers
    it in 92-98 % of 400 replications."""
    rng = np.random.default_rng(11)
    hits, n = 0, 64
    for _ in range(400):
        e = rng.normal(0.0, 1.0, n)
        x = np.empty(n)
        x[0] = e[0] / math.sqrt(1 - phi ** 2)
        for k in range(1, n):
            x[k] = phi * x[k - 1] + e[k]
        ci = steady.mean_ci(7.0 + x)
        hits += ci.low <= 7.0 <= ci.high
    assert 0.92 <= hits / 400 <= 0.98
