"""Wave spectra as objects: the published formulas, and one spectrum reaching the synthesis,
the wave predictor and the controllers' forecasts.

The bugs each test would catch: a Pierson-Moskowitz with the wrong constant (its m0 is
Hs^2/16 only with 5/16) or peak; a Torsethaugen whose systems split the energy wrongly
(H1^2 + H2^2 != Hs^2), swap the wind-sea and swell branches at Tf, miss the 1/(2 pi) of
the conversion to rad/s (m0 off by 6.3x) or drop A_gamma; a spectrum that never reaches
the synthesis (an env with wave_spectrum="torsethaugen" still drawing JONSWAP components),
or reaches it but not the sensor's prior; the default path changing (JONSWAP trains no
longer bit for bit)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pytest
from scipy import integrate
from scipy.special import gamma as gamma_fn

import gyro_env  # noqa: F401
from gyro_env.sea import spectra
from gyro_env.sea.spectra import JONSWAP, PiersonMoskowitz, Spectrum, Torsethaugen
from gyro_env.sea.waves import irregular_waves, jonswap


def _moment(spec, hs, tp, n, lo=1e-3, hi=None):
    f = lambda w: float(w ** n * spec.density(np.array([w]), hs, tp)[0])  # noqa: E731
    wp = 2 * math.pi / tp
    pts = [lo, 0.5 * wp, 0.9 * wp, wp, 1.1 * wp, 3 * wp, 20 * wp]
    inner = sum(integrate.quad(f, a, b, limit=400, epsabs=0, epsrel=1e-12)[0]
                for a, b in zip(pts[:-1], pts[1:]))
    return inner + integrate.quad(f, pts[-1], np.inf, limit=400, epsabs=0, epsrel=1e-12)[0]


@pytest.mark.parametrize("hs, tp", [(2.0, 6.5), (4.0, 11.0)])
def test_pierson_moskowitz_equals_its_closed_forms(hs, tp):
    pm = PiersonMoskowitz()
    wp = 2 * math.pi / tp
    a, b = 5.0 / 16.0 * hs ** 2 * wp ** 4, 1.25 * wp ** 4
    # m_n = (A / 4) B^((n - 4) / 4) Gamma((4 - n) / 4)
    for n in (0, 1, 2):
        want = a / 4.0 * b ** ((n - 4) / 4.0) * gamma_fn((4 - n) / 4.0)
        assert _moment(pm, hs, tp, n) == pytest.approx(want, rel=1e-9)
    assert _moment(pm, hs, tp, 0) == pytest.approx(hs * hs / 16.0, rel=1e-9)
    # the peak: dS/dw = 0 at wp exactly, and it is JONSWAP at gamma 1
    peak = _argmax(lambda w: pm.density(np.array([w]), hs, tp)[0], 0.5 * wp, 2 * wp)
    assert peak == pytest.approx(wp, rel=1e-9)
    w = np.linspace(0.2, 5.0, 97)
    np.testing.assert_allclose(pm.density(w, hs, tp), jonswap(w, hs, tp, 1.0), rtol=1e-9)


def _argmax(f, lo, hi):
    """Where a unimodal positive f peaks on [lo, hi]: the root of d ln f / dw (central
    differences; brentq to 1e-14), which, unlike a search on f's flat top, resolves the
    peak to far better than 1e-9."""
    from scipy.optimize import brentq

    def slope(w):
        h = 1e-6 * w
        return (math.log(f(w + h)) - math.log(f(w - h))) / (2 * h)
    return brentq(slope, lo, hi, xtol=1e-14, rtol=1e-14)


def _torsethaugen_by_hand(w, hs, tp):
    """DNV-RP-C205 3.5.7's simplified Torsethaugen spectrum, written out again from the
    document's equations (not from the package)."""
    tf = 6.6 * hs ** (1 / 3)
    if tp <= tf:
        el = min((tf - tp) / (tf - 2.0 * math.sqrt(hs)), 1.0)
        rw = 0.7 + 0.3 * math.exp(-(2 * el) ** 2)
        sys_ = [(rw * hs, tp, 35 * (2 * math.pi / 9.81 * rw * hs / tp ** 2) ** 0.857),
                (math.sqrt(1 - rw ** 2) * hs, tf + 2.0, 1.0)]
    else:
        eu = min((tp - tf) / (25.0 - tf), 1.0)
        rs = 0.6 + 0.4 * math.exp(-(eu / 0.3) ** 2)
        h2 = math.sqrt(1 - rs ** 2) * hs
        sys_ = [(rs * hs, tp, 35 * (2 * math.pi / 9.81 * hs / tf ** 2) ** 0.857 * (1 + 6 * eu)),
                (h2, 6.6 * h2 ** (1 / 3), 1.0)]
    total = np.zeros_like(w)
    for h, t, g in sys_:
        g = max(g, 1.0)
        e = h * h * t / 16.0                               # E_j (m^2 s), per Hz
        wn = w * t / (2 * math.pi)
        sig = np.where(wn <= 1.0, 0.07, 0.09)
        a_g = (1 + 1.1 * math.log(g) ** 1.19) / g
        s_n = 3.26 * a_g * wn ** -4 * np.exp(-wn ** -4) * g ** np.exp(-(wn - 1) ** 2 / (2 * sig ** 2))
        total += e * s_n / (2 * math.pi)                   # per Hz -> per rad/s
    return total, sys_


@pytest.mark.parametrize("hs, tp", [(2.0, 4.0), (2.0, 6.5), (2.0, 8.3), (2.0, 12.0),
                                    (4.0, 15.0), (1.0, 24.0)])
def test_torsethaugen_equals_the_published_formula(hs, tp):
    t = Torsethaugen()
    w = np.linspace(0.05, 6.0, 2001)
    want, sys_ = _torsethaugen_by_hand(w, hs, tp)
    np.testing.assert_allclose(t.density(w, hs, tp), want, rtol=1e-12, atol=1e-300)
    (h1, t1, _), (h2, t2, _) = t.systems(hs, tp)
    assert h1 ** 2 + h2 ** 2 == pytest.approx(hs * hs, rel=1e-12)   # the energy is split
    assert t1 == tp
    wind = tp <= 6.6 * hs ** (1 / 3)
    assert (t2 > tp) == wind                       # the swell is slower, the wind sea faster
    # each system alone peaks at its own period; the published normalization (G0 = 3.26,
    # A_gamma) gives m0 = Hs^2/16 to its own approximation (a few per cent)
    m0 = _moment(t, hs, tp, 0)
    assert m0 == pytest.approx(hs * hs / 16.0, rel=0.03)
    assert m0 != pytest.approx(hs * hs / 16.0 / (2 * math.pi), rel=0.5)


def test_torsethaugen_peaks_at_tp():
    # at Tp = Tf (the fully developed sea) the secondary system has no energy: the package's
    # density is the primary alone, whose peak is at wp. Its slope, by one-sided differences
    # that stay on one side of the sigma switch, rises just below wp and falls just above.
    t = Torsethaugen()
    hs = 2.0
    tp = 6.6 * hs ** (1 / 3)
    (h1, _, _), (h2, _, _) = t.systems(hs, tp)
    assert h1 == pytest.approx(hs, rel=1e-12) and h2 == pytest.approx(0.0, abs=1e-6)
    wp = 2 * math.pi / tp
    s = lambda w: math.log(t.density(np.array([w]), hs, tp)[0])    # noqa: E731
    for side in (-1, 1):
        w = wp * (1 + side * 1e-7)
        h = 1e-10 * wp * side                     # away from wp: the same side throughout
        slope = (s(w + h) - s(w)) / h
        assert slope * side < 0, side             # rising below wp, falling above it


def test_the_default_train_is_unchanged_and_spectra_reach_the_synthesis():
    rng = lambda: np.random.default_rng(11)             # noqa: E731
    a = irregular_waves(2.0, 6.5, rng())
    b = irregular_waves(2.0, 6.5, rng(), spectrum="jonswap")
    c = irregular_waves(2.0, 6.5, rng(), spectrum=JONSWAP(3.3))
    d = irregular_waves(2.0, 6.5, rng(), gamma=3.3)
    for x, y in ((a, b), (c, d)):
        assert np.array_equal(x.omega, y.omega) and np.array_equal(x.amplitude, y.amplitude)
    assert not np.array_equal(a.omega, c.omega)
    pm = irregular_waves(2.0, 6.5, rng(), spectrum="pierson-moskowitz")
    j1 = irregular_waves(2.0, 6.5, rng(), gamma=1.0)
    assert np.array_equal(pm.omega, j1.omega)               # JONSWAP at gamma 1, bit for bit
    # a two-peak sea: components at both peaks, the variance still Hs^2/16
    ts = irregular_waves(2.0, 4.0, rng(), spectrum="torsethaugen", n_components=400)
    (_, t1, _), (_, t2, _) = Torsethaugen().systems(2.0, 4.0)
    near = lambda t: np.mean(np.abs(ts.omega - 2 * math.pi / t) < 0.1)   # noqa: E731
    assert near(t1) > 0.05 and near(t2) > 0.05
    assert (ts.amplitude ** 2 / 2).sum() == pytest.approx(2.0 ** 2 / 16, rel=1e-12)
    assert ts.spectrum is spectra.SPECTRA["torsethaugen"] and math.isnan(ts.gamma)
    with pytest.raises(ValueError, match="gamma is the default JONSWAP's"):
        irregular_waves(2.0, 6.5, rng(), gamma=2.0, spectrum="torsethaugen")


def test_the_env_takes_a_spectrum_to_the_synthesis_and_the_sensor():
    kw = dict(wave_sensor="radar", wave_preview_s=(2.0, 4.0))
    e0 = gym.make("MonopileCMG-v1", **kw).unwrapped
    e1 = gym.make("MonopileCMG-v1", wave_spectrum="torsethaugen", **kw).unwrapped
    e2 = gym.make("MonopileCMG-v1", wave_spectrum="jonswap", **kw).unwrapped
    o0, _ = e0.reset(seed=5, options={"hs": 2.0, "tp": 4.5})
    o1, _ = e1.reset(seed=5, options={"hs": 2.0, "tp": 4.5})
    o2, _ = e2.reset(seed=5, options={"hs": 2.0, "tp": 4.5})
    assert np.array_equal(o0, o2) and not np.array_equal(o0, o1)
    assert e1.cfg.wave_spectrum is spectra.SPECTRA["torsethaugen"]
    # the radar's prior is the sea's spectrum, not the default JONSWAP
    sol = e1.engine.sensor.solutions[0]
    pred = e1.engine.sensor.predictor
    want = pred.solve(2.0, 4.5, spectrum="torsethaugen")
    other = pred.solve(2.0, 4.5)
    assert np.array_equal(sol.weights, want.weights)
    assert not np.array_equal(sol.weights, other.weights)
    assert e1.engine.trains[0].spectrum is spectra.SPECTRA["torsethaugen"]
    with pytest.raises(ValueError, match="wave_spectrum must be one of"):
        gym.make("MonopileCMG-v1", wave_spectrum="bretschneider")


def test_a_users_spectrum_is_an_extension_point():
    """The worked example of docs/development.md (Extending: a wave spectrum)."""

    @dataclass(frozen=True)
    class Narrow(Spectrum):
        """A Gaussian peak of relative width ``width`` about ``wp`` (swell-like)."""
        width: float = 0.05
        name = "narrow"

        def density(self, omega, hs, tp):
            wp = 2 * math.pi / tp
            w = np.asarray(omega, float)
            sd = self.width * wp
            return hs * hs / 16 * np.exp(-0.5 * ((w - wp) / sd) ** 2) / (sd * math.sqrt(2 * math.pi))

    spectra.register_spectrum("narrow", Narrow())
    try:
        env = gym.make("MonopileCMG-v1", wave_spectrum="narrow").unwrapped
        env.reset(seed=1, options={"hs": 2.0, "tp": 8.0})
        train = env.engine.trains[0]
        t = irregular_waves(2.0, 8.0, np.random.default_rng(0), spectrum="narrow")
        wp = 2 * math.pi / 8.0
        assert np.all(np.abs(t.omega - wp) < 0.5 * wp)          # all within the narrow peak
        assert np.std(t.omega) == pytest.approx(0.05 * wp, rel=0.1)
        assert isinstance(train.spectrum, Narrow)
        assert np.all(np.abs(train.omega - wp) < 0.5 * wp)
    finally:
        spectra.SPECTRA.pop("narrow", None)
    with pytest.raises(TypeError, match="must be a Spectrum instance"):
        spectra.register_spectrum("bad", object())


def test_whole_runs_take_the_spectrum_too():
    from gyro_env import make_plant
    from gyro_env.params import SystemParams
    from gyro_env.runs.simulation import run
    plant = make_plant(SystemParams(), submergence_m=15.0)
    a = run(plant, hs=2.0, tp=7.0, seed=1, duration_s=120.0)
    b = run(plant, hs=2.0, tp=7.0, seed=1, duration_s=120.0, spectrum="torsethaugen")
    assert a.meta["spectrum"] == "jonswap" and b.meta["spectrum"] == "torsethaugen"
    assert not np.array_equal(a.series["wire_angle_deg"], b.series["wire_angle_deg"])


def test_torsethaugen_near_tf_and_its_forecast_variance():
    # at Tp just above Tf the weak system's Tp_j vanishes: band() divided by zero, and a
    # weak system set the band's top at hundreds of wp (grids too thin to resolve the peak)
    t = Torsethaugen()
    tf = 6.6 * 4.0 ** (1 / 3)
    for tp in (tf * (1 + 1e-10), tf * (1 + 1e-6), 10.5):
        lo, hi = t.band(4.0, tp)
        assert 0.05 <= lo < 1.0 < hi <= 20.0
        irregular_waves(4.0, tp, np.random.default_rng(0), spectrum="torsethaugen")
    # the forecasts give the sea exactly Hs^2/16 although the formula integrates to ~1.03x
    from gyro_env.sea.forecast import _grid, _variance_density
    w = _grid(8.0, 14.0, t)
    s = _variance_density(t, w, 8.0, 14.0)
    assert s.sum() * (w[1] - w[0]) == pytest.approx(8.0 ** 2 / 16, rel=1e-12)
    raw = t.density(w, 8.0, 14.0).sum() * (w[1] - w[0])
    assert abs(raw / (8.0 ** 2 / 16) - 1) > 0.01


def test_a_jonswap_subclass_keeps_its_own_formula_and_builtins_stay():
    @dataclass(frozen=True)
    class Flat(JONSWAP):
        def density(self, omega, hs, tp):
            w = np.asarray(omega, float)
            wp = 2 * math.pi / tp
            return np.where((w > 0.8 * wp) & (w < 1.2 * wp), hs * hs / 16 / (0.4 * wp), 0.0)
    tr = irregular_waves(2.0, 8.0, np.random.default_rng(0), spectrum=Flat())
    wp = 2 * math.pi / 8.0
    assert np.all((tr.omega > 0.79 * wp) & (tr.omega < 1.21 * wp))
    with pytest.raises(ValueError, match="shipped one"):
        spectra.register_spectrum("jonswap", Flat())
    spectra.register_spectrum("flat", Flat())
    try:
        with pytest.raises(ValueError, match="registered already"):
            spectra.register_spectrum("flat", Flat())
        spectra.register_spectrum("flat", Flat(), replace=True)
    finally:
        spectra.SPECTRA.pop("flat", None)
