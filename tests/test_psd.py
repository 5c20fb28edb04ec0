"""Product statistics from the exact ball list (taichi_crusher/psd.py)."""
import numpy as np
import pytest

from taichi_crusher import psd


def test_quantiles_of_a_hand_made_ball_list():
    # four balls of 10, 20, 30, 40 mm carrying 10, 20, 30, 40 % of the mass: the
    # cumulative curve passes (10, 10), (20, 30), (30, 60), (40, 100)
    d = np.array([30.0, 10.0, 40.0, 20.0])
    m = np.array([3.0, 1.0, 4.0, 2.0])
    assert psd.quantile_size(d, m, 10.0) == pytest.approx(10.0)
    assert psd.quantile_size(d, m, 30.0) == pytest.approx(20.0)
    assert psd.quantile_size(d, m, 50.0) == pytest.approx(20.0 + 10.0 * 20.0 / 30.0)
    assert psd.quantile_size(d, m, 80.0) == pytest.approx(35.0)
    assert psd.quantile_size(d, m, 100.0) == pytest.approx(40.0)
    assert psd.quantile_size(d, m, 5.0) == pytest.approx(10.0)     # below the first point
    assert np.isnan(psd.quantile_size(d[:0], m[:0], 50.0))


def test_quantiles_never_leave_the_balls_and_ignore_the_sieves():
    rng = np.random.default_rng(3)
    d = rng.uniform(14.0, 28.0, 200)
    m = d ** 3
    for x in (10.0, 50.0, 80.0, 99.9):
        q = psd.quantile_size(d, m, x)
        assert d.min() <= q <= d.max()
    # F80 of a uniform 14-28 mm feed by mass: the mass density of d is ~ d^3 on
    # [14, 28], so F80 solves (x^4 - 14^4) / (28^4 - 14^4) = 0.8 (within sampling error)
    exact = (0.8 * (28.0 ** 4 - 14.0 ** 4) + 14.0 ** 4) ** 0.25
    assert psd.quantile_size(d, m, 80.0) == pytest.approx(exact, abs=0.5)
    assert psd.quantile_size(d, m, 80.0) < 28.0


def test_passing_table():
    d = np.array([1.5, 3.0, 3.0, 9.0])
    m = np.array([1.0, 1.0, 2.0, 4.0])
    np.testing.assert_allclose(psd.passing(d, m, [1.0, 3.0, 3.01, 10.0]),
                               [0.0, 12.5, 50.0, 100.0])
    assert psd.finest_sieve_with_mass([1.0, 2.0, 4.0], psd.passing(d, m, [1.0, 2.0, 4.0])) == 2.0
