import math

import numpy as np
import pytest

from gyro_env.runs import statistics as stats


def test_mpm_of_a_sine_follows_the_formula():
    dt, T, A = 0.05, 8.0, 2.0
    t = np.arange(0, 3600, dt)
    x = A * np.sin(2 * math.pi * t / T)
    assert stats.zero_upcrossing_period(x, dt) == pytest.approx(T, rel=1e-4)
    expected = A / math.sqrt(2) * math.sqrt(2 * math.log(3600 / T))
    assert stats.mpm(x, dt) == pytest.approx(expected, rel=1e-3)
    assert stats.mpm_spectral(x, dt) == pytest.approx(expected, rel=0.01)


def test_mpm_of_a_narrow_band_gaussian_process():
    rng = np.random.default_rng(0)
    dt = 0.5
    # narrow-band Gaussian process: the MPM should be close to the observed maximum
    t = np.arange(0, 10800, dt)
    w = rng.uniform(0.9, 1.1, 300)
    x = np.cos(np.outer(t, w) + rng.uniform(0, 6.3, 300)).sum(axis=1) / math.sqrt(150)
    expected = 1.0 * math.sqrt(2 * math.log(10800 / (2 * math.pi)))   # sigma = 1, Tz = 2 pi
    assert stats.mpm(x, dt) == pytest.approx(expected, rel=0.03)
    assert stats.mpm_spectral(x, dt) == pytest.approx(expected, rel=0.03)
    assert x.max() > 0.8 * expected


def test_bad_records():
    with pytest.raises(ValueError, match="NaN"):
        stats.mpm(np.array([0.0, 1.0, np.nan, 2.0, 3.0]), 0.1)
    with pytest.raises(ValueError, match="dt"):
        stats.mpm(np.zeros(10), 0.0)
