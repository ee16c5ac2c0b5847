"""How waves travel from a sensor to the pile: the group velocity, the sea state's prior
spectrum on the predictor's band (:data:`BAND`, :data:`N_FREQ`), the predictable zone of a
sensor (:func:`predictable_zone`: which times ahead the measured waves can tell) and the
phase factors of each component over a distance, averaged over the directional spreading
(a tabulated average over cos-2s directions)."""

from __future__ import annotations

import math

import numpy as np

from gyro_env._util.cache import bytes_lru
from gyro_env._util.jit import njit
from gyro_env.sea.spectra import JONSWAP, Spectrum, _shape, sea_spectrum
from gyro_env.sea.waves import GRAVITY, cos2s_spreading, wave_number


BAND = (0.3, 6.0)          #: the prior's frequency band, multiples of the peak frequency
N_FREQ = 1000              #: its quadrature points (uniform; the weights move by 1e-4 to 6000)
_ZONE_SHARE = 0.95         # the significant band of the zone: 95 % of the variance
_TRIM_SHARE = 0.99         # the band that selects the samples used: 99 %
MAX_SPREAD_CACHE_BYTES = 64 << 20


def group_velocity(omega, depth: float, g: float = GRAVITY) -> np.ndarray:
    """Group velocity ``d omega / dk`` (m/s) of the finite-depth dispersion relation."""
    w = np.asarray(omega, float)
    k = wave_number(w, depth, g)
    if math.isinf(depth):
        return w / (2.0 * k)
    kh = k * depth
    with np.errstate(over="ignore"):         # deep water: sinh overflows, the term -> 0
        return 0.5 * w / k * (1.0 + 2.0 * kh / np.sinh(2.0 * kh))


def _prior(hs: float, tp: float, spec: Spectrum) -> tuple[np.ndarray, np.ndarray]:
    """The prior's grid: frequencies (rad/s, :data:`N_FREQ` uniform over :data:`BAND`, or
    wider where the spectrum's own band is) and the spectrum's variance per grid point
    (m^2), normalized on the grid to ``Hs^2 / 16`` (the band holds all but ~0.1 %)."""
    wp = 2.0 * math.pi / tp
    lo, hi = spec.covering(hs, tp, BAND)
    w = np.linspace(lo * wp, hi * wp, N_FREQ)
    if type(spec) is JONSWAP:          # its unnormalized shape (the committed numbers' sums)
        shape = _shape(w, wp, spec.peak_enhancement(hs, tp))
    else:
        shape = spec.density(w, hs, tp)
    return w, shape * (hs * hs / 16.0 / shape.sum())


def _band(hs: float, tp: float, spec: Spectrum, share: float) -> tuple[float, float]:
    """The frequencies holding the central ``share`` of the spectrum's variance."""
    w, s = _prior(hs, tp, spec)
    c = np.cumsum(s)
    c /= c[-1]
    lo = float(np.interp((1.0 - share) / 2.0, c, w))
    hi = float(np.interp((1.0 + share) / 2.0, c, w))
    return lo, hi


def predictable_zone(config, *, hs: float, tp: float, depth_m: float,
                     gamma: float | None = None, share: float = _ZONE_SHARE,
                     spectrum: Spectrum | str | None = None) -> dict:
    """The lead times (s) that a sensor can predict at the pile, from the group velocities
    ``c_g`` of the sea's significant band (the frequencies holding ``share`` of its
    variance; Naaijen, Trulsen & Blondel-Couprie 2014): with samples over ranges ``r`` and a
    history ``T_h``, energy of group velocity ``c`` seen at ``r`` reaches the pile ``r / c
    - T_h`` to ``r / c`` seconds from now. ``full``: every frequency of the band is covered
    (``r_min / c_min - T_h`` to ``r_max / c_max`` for an image), ``any``: at least one is
    (``r_min / c_max - T_h`` to ``r_max / c_min``); for buoys the union over them. Also the
    band (rad/s), its group velocities (m/s) and ``T_h``."""
    lo, hi = _band(hs, tp, sea_spectrum(spectrum, gamma), share)
    c_max, c_min = (float(c) for c in group_velocity(np.array([lo, hi]), depth_m))
    r = config.points_m()
    t_h = (config.n_frames - 1) * config.period_s
    if config.continuous:
        full = (r[0] / c_min - t_h, r[-1] / c_max)
        anyz = (r[0] / c_max - t_h, r[-1] / c_min)
        full = full if full[1] > full[0] else None
        return {"full": full, "any": anyz, "band_rad_s": (lo, hi),
                "group_velocity_m_s": (c_min, c_max), "history_s": t_h}
    fulls = [(x / c_min - t_h, x / c_max) for x in r if x / c_max > x / c_min - t_h]
    return {"full": fulls or None, "any": [(x / c_max - t_h, x / c_min) for x in r],
            "band_rad_s": (lo, hi), "group_velocity_m_s": (c_min, c_max), "history_s": t_h}


_SPREAD_DIRECTIONS = 721        # the spreading average's quadrature over -pi..pi
_SPREAD_STEP = 2.0 * math.pi / 128.0   # its table's step in k dx (rad): 4-point Lagrange


def _spread_weights(spreading_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The spreading average's quadrature: directions ``b`` (rad from the mean) and
    weights (the cos-2s density, normalized over the :data:`_SPREAD_DIRECTIONS` points)."""
    b = np.linspace(-math.pi, math.pi, _SPREAD_DIRECTIONS)
    d = cos2s_spreading(b, spreading_s)
    return b, d / d.sum()


@bytes_lru(MAX_SPREAD_CACHE_BYTES, lambda a: a.nbytes)
def _spread_table(spreading_s: float, n: int) -> np.ndarray:
    """``F(a) = <e^{i a cos b}>_D`` at ``a = -h, 0, h, ..., (n - 2) h`` (``h`` =
    :data:`_SPREAD_STEP`): the cos-2s spreading's average by a
    :data:`_SPREAD_DIRECTIONS`-point quadrature (the spreading is symmetric: the pairs
    ``+-b`` share ``cos b``). A table in the one argument the average depends on, so a
    predictor's cost does not grow with the number of separations times directions."""
    b, wgt = _spread_weights(spreading_s)
    half = _SPREAD_DIRECTIONS // 2                     # b = 0 at the centre
    c = np.cos(b[half:])
    wh = wgt[half:].copy()
    wh[1:] += wgt[:half][::-1]                         # -b beside +b
    keep = wh >= 1e-12
    c, wh = c[keep], wh[keep]
    re, im = _spread_sums(_SPREAD_STEP * (np.arange(n) - 1.0), c, wh)
    out = re + 1j * im
    out.flags.writeable = False
    return out


@njit(cache=True)
def _spread_sums(a, c, w):
    """``sum_j w_j cos(a c_j)`` and ``sum_j w_j sin(a c_j)`` for each ``a``."""
    re = np.zeros(a.size)
    im = np.zeros(a.size)
    for i in range(a.size):
        x = 0.0
        y = 0.0
        for j in range(c.size):
            ph = a[i] * c[j]
            x += w[j] * math.cos(ph)
            y += w[j] * math.sin(ph)
        re[i] = x
        im[i] = y
    return re, im


def _phase_factors(k: np.ndarray, dx: np.ndarray, spreading_s: float | None) -> np.ndarray:
    """``<e^{i k dx cos b}>_D`` (n_dx, n_k), complex: the spreading's average (cos-2s,
    DNV-RP-C205) of a component's phase factor along the mean direction (``e^{i k dx}``
    for a long-crested sea), interpolated in ``a = k dx`` from :func:`_spread_table`
    (``F(-a)`` is the conjugate of ``F(a)``)."""
    arg = np.multiply.outer(dx, k)
    if spreading_s is None:
        return np.exp(1j * arg)
    x = np.abs(arg) / _SPREAD_STEP
    need = int(np.max(x, initial=0.0)) + 4
    table = _spread_table(float(spreading_s), 1 << max(10, (need - 1).bit_length()))
    i = np.floor(x).astype(np.intp)
    f = x - i
    # 4-point Lagrange on the table entries i-1, i, i+1, i+2 (offset by the table's -h)
    out = (table[i] * (-f * (f - 1.0) * (f - 2.0) / 6.0)
           + table[i + 1] * ((f + 1.0) * (f - 1.0) * (f - 2.0) / 2.0)
           + table[i + 2] * (-(f + 1.0) * f * (f - 2.0) / 2.0)
           + table[i + 3] * ((f + 1.0) * f * (f - 1.0) / 6.0))
    return np.where(arg < 0.0, out.conj(), out)


def _phase_factors_direct(k, dx, spreading_s):
    """The average by the quadrature at every ``k dx`` (slow; the tests' reference)."""
    arg = np.multiply.outer(dx, k)
    b, wgt = _spread_weights(spreading_s)
    out = np.zeros(arg.shape, complex)
    for wj, cj in zip(wgt, np.cos(b)):
        if wj >= 1e-12:
            out += wj * np.exp(1j * arg * cj)
    return out


def _times(w: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``[cos w t; sin w t]`` interleaved per frequency (2 n_w, n_t): with a complex
    ``A`` (n, n_w), ``A.view(float) @ _times(w, t)`` is ``Re[A e^{-i w t}]`` summed over the
    frequencies, ``sum Re(A) cos w t + Im(A) sin w t``."""
    out = np.empty((2 * w.size, t.size))
    ph = np.outer(w, t)
    out[0::2] = np.cos(ph)
    out[1::2] = np.sin(ph)
    return out
