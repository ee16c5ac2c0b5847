"""Wave spectra: the one-sided frequency spectra ``S(omega; Hs, Tp)`` (m^2 s/rad) that the
synthesis, the load forecast and the wave predictor draw the sea from (``docs/model.md``,
Waves).

A spectrum is an object (:class:`Spectrum`): the package's code never calls a formula by
name, it asks the sea state's spectrum. Three ship, each its published formula:

* :class:`JONSWAP` (the default; the thesis' 2.72-2.73): ``alpha w^-5 exp(-1.25 (wp/w)^4)
  gamma^r``, sigma 0.07 / 0.09, the peak enhancement by the DNV rule (:func:`dnv_gamma`)
  unless given, normalized numerically so that ``m0 = Hs^2 / 16`` exactly;
* :class:`PiersonMoskowitz` (fully developed sea; DNV-RP-C205 3.5.1): ``5/16 Hs^2 wp^4
  w^-5 exp(-1.25 (wp/w)^4)``, whose ``m0`` is ``Hs^2 / 16`` in closed form (JONSWAP at
  gamma 1);
* :class:`Torsethaugen` (two peaks, wind sea and swell; the simplified form of
  DNV-RP-C205 3.5.7, Torsethaugen & Haver 2004): the sum of a primary and a secondary
  system, each ``E_j G0 A_gamma w_n^-4 exp(-w_n^-4) gamma^r`` in the normalized frequency
  ``w_n = w / wp_j``, with the published constants (``G0 = 3.26``, ``A_gamma = (1 + 1.1
  ln(gamma)^1.19) / gamma``); its ``m0`` is ``Hs^2 / 16`` to the formula's own
  approximation (within 3.5 %; the synthesis, the predictor and the forecasts give the sea
  exactly ``Hs^2 / 16``).

A new spectrum subclasses :class:`Spectrum` (a frozen dataclass: it keys the predictor's
cache) and implements :meth:`Spectrum.density`; :meth:`Spectrum.band` says where its variance
lies if not within 0.5-6 ``wp``. :func:`register_spectrum` names it for the environments'
``wave_spectrum`` argument (``docs/development.md``, Extending).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import integrate

from gyro_env.params import check_number

__all__ = ["Spectrum", "JONSWAP", "PiersonMoskowitz", "Torsethaugen", "SPECTRA",
           "spectrum", "register_spectrum", "dnv_gamma", "tp_range", "jonswap",
           "tp_over_tz", "tp_from_tz", "SYNTHESIS_BAND"]

#: the synthesis' default band, as multiples of the peak frequency (all but about 0.2 % of a
#: JONSWAP's variance)
SYNTHESIS_BAND = (0.5, 6.0)
_GRID_POINTS = 20_001


def _positive(name: str, v: float) -> float:
    return check_number(name, v, finite=True)


# ------------------------------------------------------------------------------- JONSWAP

def dnv_gamma(hs: float, tp: float) -> float:
    """Peak enhancement factor by the DNV rule (thesis 2.73 / 4.2)."""
    r = _positive("tp", tp) / math.sqrt(_positive("hs", hs))
    if r <= 3.6:
        return 5.0
    if r < 5.0:
        return math.exp(5.75 - 1.15 * r)
    return 1.0


def tp_range(hs: float) -> tuple[float, float]:
    """Range of peak periods in s for which JONSWAP applies: ``sqrt(13 Hs) < Tp < sqrt(30 Hs)``."""
    hs = _positive("hs", hs)
    return math.sqrt(13.0 * hs), math.sqrt(30.0 * hs)


def _shape(omega, wp, gamma):
    omega = np.asarray(omega, float)
    out = np.zeros_like(omega)
    pos = omega > 0
    w = omega[pos]
    sigma = np.where(w <= wp, 0.07, 0.09)
    r = np.exp(-((w - wp) ** 2) / (2.0 * sigma ** 2 * wp ** 2))
    out[pos] = w ** -5.0 * np.exp(-1.25 * (wp / w) ** 4) * gamma ** r
    return out


def _norm(wp: float, gamma: float) -> float:
    """``int S_shape d omega``: ``wp^-4`` times the integral in ``x = omega / wp`` (which
    depends on gamma alone, and is cached per gamma)."""
    return wp ** -4.0 * _unit_norm(float(gamma))


def _quad_unit(f) -> float:
    """``int_0^inf f(x) dx`` for a spectrum's shape in ``x = omega / wp``, split at the
    peak's flanks, to 1e-12."""
    pts = [0.2, 0.93, 1.0, 1.09, 20.0]
    inner = sum(integrate.quad(f, a, b, limit=200, epsabs=0, epsrel=1e-12)[0]
                for a, b in zip(pts[:-1], pts[1:]))
    return inner + integrate.quad(f, 20.0, np.inf, epsabs=0, epsrel=1e-12)[0]


@functools.lru_cache(maxsize=1024)
def _unit_norm(gamma: float) -> float:
    return _quad_unit(lambda x: float(_shape(np.array([x]), 1.0, gamma)[0]))


def jonswap(omega, hs: float, tp: float, gamma: float | None = None) -> np.ndarray:
    """JONSWAP spectral density in m^2 s/rad at angular frequencies ``omega`` (rad/s).

    Normalized so that ``int_0^inf S d omega = Hs^2 / 16``. ``gamma`` defaults to the DNV rule.
    """
    hs, tp = _positive("hs", hs), _positive("tp", tp)
    if gamma is None:
        gamma = dnv_gamma(hs, tp)
    gamma = _positive("gamma", gamma)
    if gamma < 1.0:
        raise ValueError(f"gamma must be >= 1; got {gamma!r}")
    wp = 2.0 * math.pi / tp
    return hs ** 2 / 16.0 * _shape(omega, wp, gamma) / _norm(wp, gamma)


@functools.lru_cache(maxsize=1024)
def tp_over_tz(gamma: float) -> float:
    """``Tp / Tz`` of the JONSWAP spectrum with peak enhancement ``gamma`` (the shape is
    scale-free, so the ratio depends on gamma alone): ``Tz = 2 pi sqrt(m0 / m2)`` from the
    spectral moments, integrated in ``x = omega / omega_p`` to 1e-12. 1.408 for
    Pierson-Moskowitz (gamma 1), 1.286 at gamma 3.3."""
    gamma = _positive("gamma", gamma)
    m0, m2 = _unit_moments(float(gamma))
    # omega_p = 1: Tp = 2 pi, Tz = 2 pi sqrt(m0 / m2)
    return math.sqrt(m2 / m0)


_GL = np.polynomial.legendre.leggauss(200)
#: the quadrature's segments in x = omega / wp: split at the peak and its flanks (sigma
#: switches at 1), finer where the shape changes fastest
_SEGMENTS = (0.2, 0.6, 0.93, 1.0, 1.09, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0)


def _unit_moments(gamma: float) -> tuple[float, float]:
    """``m0`` and ``m2`` of the unnormalized JONSWAP shape at ``wp = 1``: 200-point
    Gauss-Legendre on each segment (the shape is smooth within them) and the tail beyond
    x = 20, where ``gamma^r = 1`` to double precision, in closed form (``int x^-5
    exp(-a x^-4) = (1 - e^-t0) / 4a``, ``int x^-3 exp(-a x^-4) = Gamma(1/2) P(1/2, t0) /
    (4 sqrt a)``, ``t0 = a 20^-4``). Equal to adaptive quadrature to 1e-14, a thousand
    times faster (the site tables convert hundreds of cells)."""
    from scipy.special import gamma as gamma_fn, gammainc
    x, w = _GL
    xs = np.concatenate([0.5 * (b - a) * x + 0.5 * (b + a)
                         for a, b in zip(_SEGMENTS[:-1], _SEGMENTS[1:])])
    ws = np.concatenate([0.5 * (b - a) * w for a, b in zip(_SEGMENTS[:-1], _SEGMENTS[1:])])
    f = _shape(xs, 1.0, gamma)
    a = 1.25
    t0 = a * _SEGMENTS[-1] ** -4
    m0 = float(ws @ f) + (1.0 - math.exp(-t0)) / (4.0 * a)
    m2 = float(ws @ (xs * xs * f)) + gamma_fn(0.5) * gammainc(0.5, t0) / (4.0 * math.sqrt(a))
    return m0, m2


def tp_from_tz(hs: float, tz: float) -> float:
    """The peak period of the JONSWAP sea with significant height ``hs`` and zero-crossing
    period ``tz`` under the DNV peak-enhancement rule (:func:`dnv_gamma`, which depends on
    ``Tp / sqrt(Hs)``): the root of ``Tp = tp_over_tz(dnv_gamma(hs, Tp)) Tz`` (unique: the
    ratio falls from 1.408 to 1.25 as gamma rises), by bisection to 1e-12 s."""
    hs, tz = _positive("hs", hs), _positive("tz", tz)
    lo, hi = 1.0 * tz, 1.5 * tz                 # the ratio lies within [1.2, 1.41]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid - tp_over_tz(dnv_gamma(hs, mid)) * tz < 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12:
            break
    return 0.5 * (lo + hi)


@functools.lru_cache(maxsize=8)
def unit_grid(lo: float, hi: float, n: int = _GRID_POINTS):
    """Uniform grid in ``x = omega / wp`` over a band with the gamma-free parts of the
    JONSWAP shape and the peak-enhancement exponent ``r(x)`` (read-only, cached)."""
    x = np.linspace(lo, hi, n)
    sigma = np.where(x <= 1.0, 0.07, 0.09)
    base = x ** -5.0 * np.exp(-1.25 * x ** -4.0)
    r = np.exp(-((x - 1.0) ** 2) / (2.0 * sigma ** 2))
    for a in (x, base, r):
        a.flags.writeable = False
    return x, base, r


# ------------------------------------------------------------------------------- objects

class Spectrum:
    """A one-sided wave frequency spectrum of a sea state ``(Hs, Tp)``: the extension point
    of the sea. Subclasses are frozen dataclasses (hashable: the wave predictor caches its
    solutions per spectrum and sea state) and implement :meth:`density`.

    * :meth:`density` -- ``S(omega)`` in m^2 s/rad at ``omega`` (rad/s);
    * :meth:`band` -- the band, as multiples of ``wp = 2 pi / Tp``, that holds all but a
      few thousandths of the variance (the synthesis and the predictor's prior span it);
    * :meth:`synthesis_density` -- the density on a grid of ``x = omega / wp`` over the
      band, to any positive scale (the synthesis draws its components from its CDF);
    * :meth:`peak_enhancement` -- the JONSWAP ``gamma`` of the sea state where the
      spectrum is a JONSWAP, else NaN (reports and the wave train's record)."""

    name = "spectrum"
    #: the density integrates to ``Hs^2 / 16`` exactly (by construction); where it does only
    #: to the formula's approximation (Torsethaugen), the forecasts rescale it on their grid
    exact_m0 = True

    def density(self, omega, hs: float, tp: float) -> np.ndarray:
        raise NotImplementedError(f"{type(self).__name__} must implement density(omega, hs, tp)")

    def band(self, hs: float, tp: float) -> tuple[float, float]:
        return SYNTHESIS_BAND

    def covering(self, hs: float, tp: float, at_least: tuple[float, float]
                 ) -> tuple[float, float]:
        """A band (multiples of ``wp``) that holds ``at_least`` and the spectrum's own
        :meth:`band` (the forecast's and the predictor's quadrature grids)."""
        lo, hi = self.band(hs, tp)
        return min(float(at_least[0]), lo), max(float(at_least[1]), hi)

    def synthesis_density(self, hs: float, tp: float, band: tuple[float, float]
                          ) -> tuple[np.ndarray, np.ndarray]:
        x = unit_grid(float(band[0]), float(band[1]))[0]
        return x, self.density(x * (2.0 * math.pi / tp), hs, tp)

    def peak_enhancement(self, hs: float, tp: float) -> float:
        return math.nan

    def check(self, hs: float, tp: float) -> tuple[float, float]:
        """``(hs, tp)`` checked (finite, positive)."""
        return _positive("hs", hs), _positive("tp", tp)


@dataclass(frozen=True)
class JONSWAP(Spectrum):
    """The JONSWAP spectrum (:func:`jonswap`); ``gamma`` None: the DNV rule per sea state
    (:func:`dnv_gamma`)."""

    gamma: float | None = None
    name = "jonswap"

    def __post_init__(self):
        if self.gamma is not None:
            g = _positive("gamma", self.gamma)
            if g < 1.0:
                raise ValueError(f"gamma (the JONSWAP peak enhancement) must be >= 1; "
                                 f"got {self.gamma!r}")

    def peak_enhancement(self, hs: float, tp: float) -> float:
        return dnv_gamma(hs, tp) if self.gamma is None else float(self.gamma)

    def density(self, omega, hs: float, tp: float) -> np.ndarray:
        return jonswap(omega, hs, tp, self.peak_enhancement(hs, tp))

    def synthesis_density(self, hs, tp, band):
        if type(self) is not JONSWAP:            # a subclass with its own formula
            return Spectrum.synthesis_density(self, hs, tp, band)
        # the gamma-free factors computed once per band (the resets' hot path)
        x, base, r = unit_grid(float(band[0]), float(band[1]))
        gamma = self.peak_enhancement(hs, tp)
        return x, (base * np.exp(r * math.log(gamma)) if gamma != 1.0 else base)


@dataclass(frozen=True)
class PiersonMoskowitz(Spectrum):
    """The Pierson-Moskowitz spectrum of a fully developed sea (DNV-RP-C205 3.5.1):
    ``S = 5/16 Hs^2 wp^4 w^-5 exp(-5/4 (wp/w)^4)``; ``m0 = Hs^2 / 16`` in closed form."""

    name = "pierson-moskowitz"

    def density(self, omega, hs, tp):
        hs, tp = self.check(hs, tp)
        wp = 2.0 * math.pi / tp
        w = np.asarray(omega, float)
        out = np.zeros_like(w)
        pos = w > 0
        out[pos] = 5.0 / 16.0 * hs * hs * wp ** 4 * w[pos] ** -5.0 \
            * np.exp(-1.25 * (wp / w[pos]) ** 4)
        return out

    def synthesis_density(self, hs, tp, band):
        if type(self) is not PiersonMoskowitz:   # a subclass with its own formula
            return Spectrum.synthesis_density(self, hs, tp, band)
        x, base, _ = unit_grid(float(band[0]), float(band[1]))
        return x, base

    def peak_enhancement(self, hs, tp):
        return 1.0


#: the simplified Torsethaugen model's constants (DNV-RP-C205 3.5.7)
_AF, _AE, _TU = 6.6, 2.0, 25.0        # Tf = af Hs^(1/3) (s), Tl = ae sqrt(Hs) (s), Tu (s)
_G0 = 3.26


@dataclass(frozen=True)
class Torsethaugen(Spectrum):
    """The two-peak Torsethaugen spectrum, the simplified form of DNV-RP-C205 3.5.7
    (Torsethaugen & Haver 2004): a wind sea and a swell, each a JONSWAP-like system in
    the normalized frequency ``w_n = w Tp_j / (2 pi)`` with an ``w^-4`` tail::

        S(w) = sum_j (Hj^2 / 16) G0 A_gamma_j wp_j^3 w^-4 exp(-(wp_j / w)^4) gamma_j^r_j

    The sea is wind-dominated where ``Tp <= Tf = 6.6 Hs^(1/3)`` (the fully developed
    sea's peak period); :meth:`systems` gives each system's ``(Hj, Tpj, gamma_j)``."""

    name = "torsethaugen"
    exact_m0 = False          # G0 and A_gamma approximate the normalization (within 3.5 %)

    def systems(self, hs: float, tp: float) -> tuple[tuple[float, float, float], ...]:
        """``((H1, Tp1, gamma1), (H2, Tp2, gamma2))``: the primary system (at ``Tp``) and
        the secondary one (the swell of a wind-dominated sea, the wind sea of a swell-
        dominated one), ``H1^2 + H2^2 = Hs^2``."""
        hs, tp = self.check(hs, tp)
        tf = _AF * hs ** (1.0 / 3.0)
        k = 2.0 * math.pi / 9.81
        if tp <= tf:                                          # wind-dominated
            eps = min((tf - tp) / (tf - _AE * math.sqrt(hs)), 1.0)
            r = 0.7 + 0.3 * math.exp(-(2.0 * eps) ** 2)
            h1 = r * hs
            g1 = 35.0 * (k * h1 / tp ** 2) ** 0.857
            h2 = math.sqrt(1.0 - r * r) * hs
            return (h1, tp, max(g1, 1.0)), (h2, tf + 2.0, 1.0)
        eps = min((tp - tf) / (_TU - tf), 1.0)                 # swell-dominated
        r = 0.6 + 0.4 * math.exp(-(eps / 0.3) ** 2)
        h1 = r * hs
        g1 = 35.0 * (k * hs / tf ** 2) ** 0.857 * (1.0 + 6.0 * eps)
        h2 = math.sqrt(1.0 - r * r) * hs
        return (h1, tp, max(g1, 1.0)), (h2, _AF * h2 ** (1.0 / 3.0), 1.0)

    def density(self, omega, hs, tp):
        w = np.asarray(omega, float)
        out = np.zeros_like(w)
        pos = w > 0
        wv = w[pos]
        for h, tpj, g in self.systems(hs, tp):
            if h <= 0.0:
                continue
            wp = 2.0 * math.pi / tpj
            a_gamma = (1.0 + 1.1 * math.log(g) ** 1.19) / g
            sigma = np.where(wv <= wp, 0.07, 0.09)
            r = np.exp(-((wv - wp) ** 2) / (2.0 * sigma ** 2 * wp ** 2))
            out[pos] += h * h / 16.0 * _G0 * a_gamma * wp ** 3 * wv ** -4.0 \
                * np.exp(-((wp / wv) ** 4)) * g ** r
        return out

    def band(self, hs, tp):
        """Both systems' peaks and the slower ``w^-4`` tail (8 ``wp_j`` holds all but ~0.2 %
        of a system), for the systems that carry at least 0.5 % of the variance (the weak one
        near ``Tf`` has a vanishing ``Tp_j``: its peak far out would only thin the grids),
        within 0.05-20 ``wp``."""
        hs, tp = self.check(hs, tp)
        ratios = [tp / tpj for h, tpj, _ in self.systems(hs, tp)
                  if (h / hs) ** 2 >= 5e-3 and tpj > 0]
        lo = 0.5 * min(min(ratios), 1.0)
        hi = 8.0 * max(max(ratios), 1.0)
        return max(lo, 0.05), min(hi, 20.0)


#: the spectra by name (the environments' ``wave_spectrum``); :func:`register_spectrum` adds
SPECTRA: dict[str, Spectrum] = {"jonswap": JONSWAP(), "pierson-moskowitz": PiersonMoskowitz(),
                                "torsethaugen": Torsethaugen()}
DEFAULT = SPECTRA["jonswap"]
_BUILTIN = frozenset(SPECTRA)


def register_spectrum(name: str, spec: Spectrum, *, replace: bool = False) -> None:
    """Name a spectrum (an instance of a :class:`Spectrum` subclass) for ``wave_spectrum``;
    a name taken needs ``replace=True``, and the shipped three are never replaced. (Spawned
    worker processes know the names registered at a module's import only.)"""
    if str(name) in _BUILTIN:
        raise ValueError(f"spectrum {name!r} is a shipped one; register yours under its own "
                         "name")
    if str(name) in SPECTRA and not replace:
        raise ValueError(f"spectrum {name!r} is registered already (replace=True to replace "
                         "it)")
    if not isinstance(spec, Spectrum):
        raise TypeError(f"register_spectrum: {name!r} must be a Spectrum instance; got "
                        f"{type(spec).__name__}")
    hash(spec)                                   # the predictor's cache keys on it
    SPECTRA[str(name)] = spec


def sea_spectrum(spectrum_or_name, gamma: float | None = None) -> Spectrum:
    """The sea's spectrum from the two ways a caller can give it: a spectrum (a name or an
    object), or None and the default JONSWAP's ``gamma`` (None: the DNV rule); both at once
    is a ``ValueError``."""
    if spectrum_or_name is None:
        return JONSWAP(gamma)
    if gamma is not None:
        raise ValueError("gamma is the default JONSWAP's: give it in the spectrum "
                         "(gyro_env.sea.spectra.JONSWAP(gamma)) or leave it out")
    return spectrum(spectrum_or_name)


def spectrum(value) -> Spectrum:
    """A spectrum from a name in :data:`SPECTRA` or a :class:`Spectrum` instance; None: the
    default (JONSWAP, the DNV gamma). ``ValueError`` naming the choices otherwise."""
    if value is None:
        return DEFAULT
    if isinstance(value, Spectrum):
        hash(value)
        return value
    if isinstance(value, str) and value in SPECTRA:
        return SPECTRA[value]
    shown = value if isinstance(value, str) and len(value) <= 40 else type(value).__name__
    raise ValueError(f"wave_spectrum must be one of {sorted(SPECTRA)} or a "
                     f"gyro_env.sea.spectra.Spectrum; got {shown!r}")
