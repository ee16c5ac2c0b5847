"""Sea states: JONSWAP, dispersion, wave trains, kinematics tables."""

import math

import numpy as np
import pytest

from gyro_env.sea import waves
from gyro_env.runs.statistics import hs_estimate, tz_estimate

THESIS_TABLE_4_1_CORRECTED = {5.0: 5.00, 5.5: 3.59, 6.0: 2.39, 6.5: 1.59, 7.0: 1.06,
                              7.5: 1.00, 8.0: 1.00}


def test_dnv_gamma_reproduces_corrected_table_4_1():
    for tp, g in THESIS_TABLE_4_1_CORRECTED.items():
        assert waves.dnv_gamma(2.0, tp) == pytest.approx(g, abs=0.005)


def test_tp_range_for_hs_2m():
    lo, hi = waves.tp_range(2.0)
    assert lo == pytest.approx(5.10, abs=0.005) and hi == pytest.approx(7.75, abs=0.005)


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0])
@pytest.mark.parametrize("tp", [5.0, 8.0])
def test_spectrum_m0_and_peak(gamma, tp):
    hs = 2.0
    w = np.linspace(1e-3, 40.0, 400_001)
    s = waves.jonswap(w, hs, tp, gamma)
    assert waves.spectral_moment(w, s, 0) == pytest.approx(hs ** 2 / 16, rel=0.005)
    assert 2 * math.pi / w[np.argmax(s)] == pytest.approx(tp, rel=1e-3)


def test_dispersion_limits_and_residual():
    w = np.linspace(0.05, 6.0, 500)
    for h in (5.0, 40.0, 300.0):
        k = waves.wave_number(w, h)
        res = np.abs(w ** 2 - 9.81 * k * np.tanh(k * h)) / w ** 2
        assert res.max() < 1e-10
    deep = waves.wave_number(np.array([3.0]), 40.0)            # kh ~ 37
    assert deep[0] == pytest.approx(9.0 / 9.81, rel=1e-12)
    shallow = waves.wave_number(np.array([0.01]), 10.0)        # kh ~ 1e-3
    assert shallow[0] == pytest.approx(0.01 / math.sqrt(9.81 * 10.0), rel=3e-5)  # (kh)^2/6
    assert np.array_equal(waves.wave_number(w, math.inf), w ** 2 / 9.81)
    with pytest.raises(ValueError, match="omega"):
        waves.wave_number(np.array([-1.0]))


@pytest.fixture(scope="module")
def record():
    train = waves.irregular_waves(2.0, 6.5, np.random.default_rng(7), ramp_s=0.0)
    dt = 0.1
    eta, _, _ = train.tables(0.0, dt, 108_000, np.array([-1.0]))
    return train, eta, dt


def test_three_hour_record_statistics(record):
    train, eta, dt = record
    assert hs_estimate(eta, dt) == pytest.approx(2.0, rel=0.03)
    wp = 2 * math.pi / 6.5
    w = np.linspace(0.5 * wp, 6.0 * wp, 400_001)             # the synthesized band
    s = waves.jonswap(w, 2.0, 6.5)
    tz_spec = 2 * math.pi * math.sqrt(waves.spectral_moment(w, s, 0) / waves.spectral_moment(w, s, 2))
    assert tz_estimate(eta, dt) == pytest.approx(tz_spec, rel=0.03)


def test_record_does_not_repeat(record):
    _, eta, dt = record
    x = eta - eta.mean()
    n = x.size
    f = np.fft.rfft(x, 2 * n)
    ac = np.fft.irfft(f * np.conj(f))[:n] / (x.var() * n)
    lag0 = int(100 / dt)                                    # beyond 100 s of lag
    # a repeating record returns to ~1 (next test); N random components leave a noise floor
    # of std 1/sqrt(2N) = 0.05, so the largest of ~1000 independent lags is about 0.15
    assert np.abs(ac[lag0:n // 2]).max() < 0.25


def test_equal_spaced_frequencies_would_repeat():
    # the check above can fail: a train on a 1/600 Hz grid repeats every 600 s
    n = 200
    w = 2 * math.pi * (np.arange(n) + 60) / 600.0
    tr = waves.WaveTrain(np.full(n, 0.05), w, waves.wave_number(w), np.random.default_rng(0).uniform(0, 6.3, n), ramp_s=0)
    eta = tr.elevation(np.arange(0, 3000, 0.5))
    x = eta - eta.mean()
    assert np.corrcoef(x[:1200], x[1200:2400])[0, 1] > 0.99


def test_same_seed_same_train_different_seed_differs():
    a = waves.irregular_waves(2.0, 6.0, np.random.default_rng(3))
    b = waves.irregular_waves(2.0, 6.0, np.random.default_rng(3))
    c = waves.irregular_waves(2.0, 6.0, np.random.default_rng(4))
    ea = a.tables(0, 0.05, 2000, np.array([-3.0]))[1]
    eb = b.tables(0, 0.05, 2000, np.array([-3.0]))[1]
    ec = c.tables(0, 0.05, 2000, np.array([-3.0]))[1]
    assert ea.tobytes() == eb.tobytes()
    assert not np.allclose(ea, ec)


def test_tables_match_direct_sums():
    tr = waves.irregular_waves(2.0, 6.0, np.random.default_rng(1), ramp_s=20.0)
    z = np.array([-14.0, -5.0, -0.5])
    eta, u, a = tr.tables(0.0, 0.025, 10_000, z, chunk=777)
    t = np.array([0.0, 10.0, 123.45, 249.975])
    i = np.round(t / 0.025).astype(int)
    ph = np.outer(t, tr.omega) + tr.phase
    f = tr.depth_factors(z)
    r = tr.ramp(t)[:, None]
    np.testing.assert_allclose(eta[i], tr.elevation(t), atol=1e-12)
    np.testing.assert_allclose(u[i], (np.cos(ph) * tr.amplitude * tr.omega) @ f.T * r, atol=1e-12)
    np.testing.assert_allclose(a[i], -(np.sin(ph) * tr.amplitude * tr.omega ** 2) @ f.T * r, atol=1e-12)


def test_ramp_is_smooth_and_complete():
    tr = waves.regular_wave(1.0, 6.0, ramp_s=30.0)
    r = tr.ramp(np.array([0.0, 15.0, 30.0, 100.0]))
    np.testing.assert_allclose(r, [0.0, 0.5, 1.0, 1.0])


def test_component_convergence():
    """The documented choice of 200 components: Hs and Tz settle within 1 %."""
    res = {}
    for n in (100, 200, 400):
        hs, tz = [], []
        for seed in range(3):
            tr = waves.irregular_waves(2.0, 6.5, np.random.default_rng(seed), n_components=n, ramp_s=0)
            eta = tr.tables(0, 0.2, 54_000, np.array([-1.0]))[0]
            hs.append(hs_estimate(eta, 0.2))
            tz.append(tz_estimate(eta, 0.2))
        res[n] = (np.mean(hs), np.mean(tz))
    assert res[200][0] == pytest.approx(res[400][0], rel=0.01)
    assert res[200][1] == pytest.approx(res[400][1], rel=0.01)


@pytest.mark.parametrize("kw,match", [({"hs": -1.0}, "hs"), ({"tp": 0.0}, "tp"),
                                      ({"hs": float("nan")}, "hs")])
def test_bad_sea_state_raises(kw, match):
    args = {"hs": 2.0, "tp": 6.0} | kw
    with pytest.raises(ValueError, match=match):
        waves.irregular_waves(args["hs"], args["tp"], np.random.default_rng(0))
    with pytest.raises(ValueError, match="rng"):
        waves.irregular_waves(2.0, 6.0, 42)


def test_mode_resolving_bins_keep_the_sea_and_resolve_the_mode():
    """With resonance_hz the bins are equal shares of the wave spectrum mixed with the
    modes' resonance curves: the variance is still exactly Hs^2/16, the elevation's spectrum
    is still the JONSWAP's (Hs and Tz of a 3-hour record within 3 %), the record does not
    repeat, and the band around the first mode gets many components where the equal-energy
    bins put none. Breaks with amplitudes from the wrong CDF (the variance or the spectrum
    shifts), or the bins placed on the resonances alone (the peak under-resolved)."""
    hs, tp, fr = 2.0, 5.0, 0.1152
    plain = waves.irregular_waves(hs, tp, np.random.default_rng(3))
    tr = waves.irregular_waves(hs, tp, np.random.default_rng(3), resonance_hz=(fr, 0.3328, 0.9935))
    assert np.sum(tr.amplitude ** 2 / 2) == pytest.approx(hs ** 2 / 16, rel=1e-12)
    near = [int(np.sum(np.abs(t.omega / (2 * math.pi) - fr) < 0.01)) for t in (plain, tr)]
    assert near[0] == 0 and near[1] >= 15, near
    assert np.array_equal(tr.phase, plain.phase)        # the same draws, in the same order
    dt = 0.25
    eta = tr.elevation(np.arange(0.0, 10800.0, dt))
    assert hs_estimate(eta, dt) == pytest.approx(hs, rel=0.03)
    assert tz_estimate(eta, dt) == pytest.approx(tz_estimate(plain.elevation(
        np.arange(0.0, 10800.0, dt)), dt), rel=0.03)
    x = eta - eta.mean()
    f = np.fft.rfft(x, 2 * x.size)
    ac = np.fft.irfft(f * np.conj(f))[:x.size] / (x.var() * x.size)
    assert np.abs(ac[int(100 / dt):x.size // 2]).max() < 0.25
    with pytest.raises(ValueError, match="resonance_hz"):
        waves.irregular_waves(hs, tp, np.random.default_rng(3), resonance_hz=-0.1)
