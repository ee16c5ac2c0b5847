"""Statistics of response records (``docs/evaluation.md``).

* :func:`mpm` -- most probable maximum ``mu + sigma sqrt(2 ln(T / T_z))`` (thesis 4.3) with
  ``T_z`` the mean zero up-crossing period of the record (about its mean).
* :func:`mpm_spectral` -- the same with ``T_z = 2 pi sqrt(m0 / m2)`` from the Welch spectrum.
* :func:`hs_estimate`, :func:`tz_estimate` -- ``4 sqrt(m0)`` and the up-crossing period.
* :func:`spectral_density` -- one-sided Welch estimate (scipy), per Hz.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal

__all__ = ["zero_upcrossing_period", "mpm", "mpm_spectral", "hs_estimate", "tz_estimate",
           "spectral_density", "spectral_moments"]


def _record(x, dt: float) -> np.ndarray:
    x = np.asarray(x, float)
    if x.ndim != 1 or x.size < 4:
        raise ValueError("a record must be a 1-D array of at least 4 samples")
    if not np.all(np.isfinite(x)):
        raise ValueError("the record contains NaN or inf")
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"dt must be positive; got {dt!r}")
    return x


def zero_upcrossing_period(x, dt: float) -> float:
    """Mean period between up-crossings of the record's mean, s (interpolated crossings)."""
    x = _record(x, dt)
    y = x - x.mean()
    i = np.flatnonzero((y[:-1] < 0.0) & (y[1:] >= 0.0))
    if i.size < 2:
        return math.nan
    tc = (i - y[i] / (y[i + 1] - y[i])) * dt
    return float((tc[-1] - tc[0]) / (i.size - 1))


def mpm(x, dt: float, duration_s: float | None = None) -> float:
    """Most probable maximum of a record (thesis 4.3); ``T`` defaults to its length."""
    x = _record(x, dt)
    t = x.size * dt if duration_s is None else float(duration_s)
    tz = zero_upcrossing_period(x, dt)
    if not math.isfinite(tz):
        return float(x.max())
    return float(x.mean() + x.std() * math.sqrt(2.0 * math.log(max(t / tz, 1.0))))


def spectral_density(x, dt: float, *, segment_s: float = 600.0) -> tuple[np.ndarray, np.ndarray]:
    """Welch one-sided spectral density: frequencies (Hz) and density (unit^2 / Hz)."""
    x = _record(x, dt)
    nper = int(min(x.size, max(16, round(segment_s / dt))))
    f, s = signal.welch(x - x.mean(), fs=1.0 / dt, nperseg=nper, detrend=False)
    return f, s


def spectral_moments(x, dt: float, **kw) -> tuple[float, float, float]:
    """``(m0, m1, m2)`` of the record's Welch spectrum, in angular frequency (rad/s)."""
    f, s = spectral_density(x, dt, **kw)
    w = 2.0 * math.pi * f
    sw = s / (2.0 * math.pi)
    return tuple(float(np.trapezoid(w ** n * sw, w)) for n in (0, 1, 2))


def mpm_spectral(x, dt: float, duration_s: float | None = None, **kw) -> float:
    """MPM with ``T_z = 2 pi sqrt(m0 / m2)`` from the spectrum instead of counted crossings."""
    x = _record(x, dt)
    t = x.size * dt if duration_s is None else float(duration_s)
    m0, _, m2 = spectral_moments(x, dt, **kw)
    tz = 2.0 * math.pi * math.sqrt(m0 / m2)
    return float(x.mean() + x.std() * math.sqrt(2.0 * math.log(max(t / tz, 1.0))))


def hs_estimate(eta, dt: float) -> float:
    """Significant wave height ``4 sqrt(m0)`` of a surface-elevation record, m."""
    return 4.0 * float(np.std(_record(eta, dt)))


def tz_estimate(eta, dt: float) -> float:
    """Mean zero up-crossing period of a surface-elevation record, s."""
    return zero_upcrossing_period(eta, dt)
