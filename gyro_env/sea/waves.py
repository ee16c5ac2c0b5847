"""Sea states: irregular linear wave trains and their kinematics (``docs/model.md``, Equations).

* The spectra (JONSWAP, the default; Pierson-Moskowitz; Torsethaugen) are objects of
  :mod:`gyro_env.sea.spectra`; :func:`jonswap`, :func:`dnv_gamma`, :func:`tp_over_tz` and
  :func:`tp_from_tz` are re-exported here from there.
* :func:`wave_number` -- finite-depth dispersion ``omega^2 = g k tanh(k h)`` by Newton's method
  from Guo's explicit approximation, vectorized, to machine precision.
* :class:`WaveTrain` -- a sum of linear (Airy) components with random phases. The band
  ``0.5-6 omega_p`` is split into bins of equal spectral energy and each component sits at a
  random frequency inside its bin ("equal-energy, random within bin"): the record has no
  common period and does not repeat within any duration, every component carries the same
  share ``Hs^2/16 / N`` of the variance (so ``sum a_i^2 / 2 = Hs^2/16`` exactly), and the
  components crowd where the energy is. (Equal-width bands would waste components in the
  tails and give a quasi-period ``2 pi / d_omega`` of a few hundred seconds, visible as
  a revival in the autocorrelation.)
* Kinematics below the mean water level (MWL): ``u = sum a w cosh(k(z+h))/sinh(k h) cos(.)``
  and ``du/dt``; above the MWL the value at ``z = 0`` is held (constant extrapolation).
  The load model integrates up to the MWL only (linear theory); the wetted-length change
  with the free surface is a second-order effect.
* A smooth build-up ramp ``(1 - cos(pi t / T_ramp)) / 2`` multiplies the kinematics.

Component count: with random-within-band frequencies the statistics of a 3-hour record
(``Hs`` from ``4 sqrt(m0)``, ``T_z``, response MPMs) settle within about 1 % from about 150
components (``tests/test_waves.py::test_component_convergence``); the default is 200.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gyro_env.defaults import RUN_COMPONENTS, RUN_RAMP_S
from gyro_env.params import check_number
from gyro_env.sea.spectra import (SYNTHESIS_BAND, JONSWAP, Spectrum, _shape, dnv_gamma, jonswap, sea_spectrum,  # noqa: F401
    tp_from_tz, tp_over_tz, tp_range)

__all__ = ["dnv_gamma", "tp_range", "jonswap", "Spectrum", "spectral_moment", "wave_number", "WaveTrain",
           "irregular_waves", "regular_wave", "cos2s_spreading", "spreading_directions",
           "directional_tables", "tp_over_tz", "tp_from_tz", "GRAVITY",
           "DEFAULT_COMPONENTS"]

GRAVITY = 9.81
#: the structural damping ratio assumed for the response-resolving bins (the locked pile's
#: hydrodynamic damping is a few per cent of critical)
RESONANCE_DAMPING = 0.05
DEFAULT_COMPONENTS = RUN_COMPONENTS     #: whole runs' (gyro_env.defaults)


def _positive(name: str, v: float) -> float:
    return check_number(name, v, finite=True)


def spectral_moment(omega: np.ndarray, s: np.ndarray, n: int) -> float:
    """``m_n = int omega^n S(omega) d omega`` by the trapezoidal rule."""
    return float(np.trapezoid(np.asarray(omega) ** n * s, omega))


def wave_number(omega, depth: float = 40.0, g: float = GRAVITY) -> np.ndarray:
    """Wave number k (rad/m) from ``omega^2 = g k tanh(k h)``, to machine precision.

    ``depth = inf`` gives the deep-water ``omega^2 / g``.
    """
    w = np.asarray(omega, float)
    if np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega must be positive and finite")
    if not math.isinf(depth):
        _positive("depth", depth)
    k0 = w ** 2 / g
    if math.isinf(depth):
        return k0
    x0 = k0 * depth
    # Guo (2002) explicit approximation, then Newton on f(x) = x tanh x - x0 (x = k h)
    x = x0 / (1.0 - np.exp(-x0 ** 1.25)) ** 0.4
    for _ in range(50):
        t = np.tanh(x)
        f = x * t - x0
        dx = f / (t + x * (1.0 - t * t))
        x = x - dx
        if np.all(np.abs(dx) <= 4e-16 * np.abs(x)):
            break
    return x / depth


@dataclass(frozen=True)
class WaveTrain:
    """A sum of linear wave components ``eta = sum a_i cos(omega_i t - k_i x + eps_i)``.

    Arrays of equal length: amplitudes (m), angular frequencies (rad/s), wave numbers
    (rad/m), phases (rad). ``depth`` in m; ``ramp_s`` the build-up duration.
    """

    amplitude: np.ndarray
    omega: np.ndarray
    k: np.ndarray
    phase: np.ndarray
    depth: float = 40.0
    ramp_s: float = 50.0
    hs: float = math.nan
    tp: float = math.nan
    gamma: float = math.nan
    #: the spectrum the components were drawn from (:mod:`gyro_env.sea.spectra`); None: JONSWAP
    #: with ``gamma`` (a train built by hand)
    spectrum: Spectrum | None = None

    def sea_spectrum(self) -> Spectrum:
        """The spectrum of the sea the train samples (JONSWAP with ``gamma`` for a train
        without one; a NaN gamma is refused there)."""
        return self.spectrum if self.spectrum is not None else JONSWAP(self.gamma)

    def ramp(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, float)
        if self.ramp_s <= 0:
            return np.ones_like(t)
        return np.where(t >= self.ramp_s, 1.0,
                        0.5 * (1.0 - np.cos(math.pi * np.clip(t, 0, None) / self.ramp_s)))

    def depth_factors(self, z: np.ndarray) -> np.ndarray:
        """``cosh(k (z + h)) / sinh(k h)`` for ``z <= 0`` (held at ``z = 0`` above), (n_z, n_comp)."""
        z = np.minimum(np.atleast_1d(np.asarray(z, float)), 0.0)
        kh = self.k * self.depth
        # overflow-safe: cosh(k(z+h))/sinh(kh) = (e^{kz} + e^{-k(z+2h)}) / (1 - e^{-2kh})
        num = np.exp(np.outer(z, self.k)) + np.exp(-np.outer(z + 2.0 * self.depth, self.k))
        return num / (1.0 - np.exp(-2.0 * kh))

    def coefficients(self, z: np.ndarray, *, diffraction_radius: float | None = None
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Per-component amplitudes of the kinematics at depths ``z`` (m, negative below MWL).

        Returns ``(a, cu, ca, lag)``: the elevation amplitudes (n_c,), the velocity
        amplitudes ``a omega f(z)`` and acceleration amplitudes ``a omega^2 f(z)`` (n_c, n_z),
        and the acceleration's phase lag (n_c,; zero without diffraction), so that with
        ``theta = omega t - k x + eps``::

            eta = sum a cos(theta),  u = sum cu cos(theta),  du/dt = -sum ca sin(theta - lag)

        ``diffraction_radius`` (m) applies the MacCamy-Fuchs correction to the acceleration
        (the inertia load): each component is scaled by ``2 / (pi (kR)^2 |H1'(kR)|)`` and
        lags by ``atan(J1'/Y1')``. The single source of these formulas for the tables here
        and the environment's running synthesis (:mod:`gyro_env.engine.engine`).
        """
        z = np.atleast_1d(np.asarray(z, float))
        f = self.depth_factors(z)                               # (n_z, n_c)
        a, w = self.amplitude, self.omega
        cu = (a * w)[:, None] * f.T                             # (n_c, n_z)
        ca = (a * w * w)[:, None] * f.T
        gain, lag = self.diffraction(diffraction_radius)
        if diffraction_radius is not None:
            ca = ca * gain[:, None]
        return a, np.ascontiguousarray(cu), np.ascontiguousarray(ca), lag

    def diffraction(self, radius: float | None) -> tuple[np.ndarray, np.ndarray]:
        """MacCamy-Fuchs gain ``2 / (pi (kR)^2 |H1'(kR)|)`` and phase lag ``atan(J1'/Y1')``
        of the inertia load per component for a cylinder of ``radius`` (m); ones and zeros
        for ``None`` (plain Morison)."""
        if radius is None:
            return np.ones_like(self.omega), np.zeros_like(self.omega)
        from scipy.special import jvp, yvp
        kr = self.k * float(radius)
        j1, y1 = jvp(1, kr), yvp(1, kr)
        return 2.0 / (math.pi * kr ** 2 * np.hypot(j1, y1)), np.arctan(j1 / y1)

    def tables(self, t0: float, dt: float, n: int, z: np.ndarray, *, x: float = 0.0,
               diffraction_radius: float | None = None, chunk: int = 2048
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Elevation ``eta (n,)``, velocity ``u (n, n_z)`` and acceleration ``du/dt (n, n_z)``
        at times ``t0 + i dt`` and depths ``z`` (m, negative below the MWL), at position ``x``.

        Built chunk by chunk with complex phase rotation (one matrix product per chunk)
        instead of a cosine per element. ``diffraction_radius`` (m) applies the
        MacCamy-Fuchs correction to the acceleration (the inertia load): each component is
        scaled by ``2 / (pi (kR)^2 |H1'(kR)|)`` and shifted by its phase ``atan(J1'/Y1')``.
        The ramp is applied.
        """
        z = np.atleast_1d(np.asarray(z, float))
        a, w = self.amplitude, self.omega
        _, wu, wa, lag = self.coefficients(z, diffraction_radius=diffraction_radius)
        base_phase = self.phase - self.k * x
        phase_a = base_phase - lag
        # sum_i W_i Re/Im(e^{i(w_i t + p_i)}) for a chunk t = t_c + j dt is
        # Re/Im of R @ (diag(e^{i(w t_c + p)}) W) with R_ji = e^{i w_i j dt}, fixed per chunk
        nz = z.size
        m = min(chunk, n)
        rot = np.exp(1j * np.outer(np.arange(m) * dt, w))       # (m, n_c)
        rot_re, rot_im = np.ascontiguousarray(rot.real), np.ascontiguousarray(rot.imag)
        # columns: eta (cos), u (cos), du/dt (-sin of the possibly shifted phase)
        wcos = np.concatenate([a[:, None], wu], axis=1)          # (n_c, 1 + n_z)
        shift = np.exp(1j * (phase_a - base_phase))[:, None]
        out = np.empty((n, 1 + 2 * nz))
        for start in range(0, n, m):
            stop = min(start + m, n)
            p = np.exp(1j * (w * (t0 + start * dt) + base_phase))[:, None]
            wc = np.concatenate([p * wcos, 1j * p * shift * wa], axis=1)   # -Im(x) = Re(i x)
            out[start:stop] = rot_re[: stop - start] @ wc.real - rot_im[: stop - start] @ wc.imag
        eta, u, acc = out[:, 0], out[:, 1:1 + nz], out[:, 1 + nz:]
        r = self.ramp(t0 + np.arange(n) * dt)
        return (eta * r, np.ascontiguousarray(u * r[:, None]),
                np.ascontiguousarray(acc * r[:, None]))

    def elevation(self, t: np.ndarray, x: float = 0.0) -> np.ndarray:
        """Surface elevation at times ``t`` (direct sum; for checks and plots)."""
        t = np.atleast_1d(np.asarray(t, float))
        ph = np.outer(t, self.omega) - self.k * x + self.phase
        return np.cos(ph) @ self.amplitude * self.ramp(t)


def irregular_waves(hs: float, tp: float, rng: np.random.Generator, *,
                    gamma: float | None = None, n_components: int = DEFAULT_COMPONENTS,
                    depth: float = 40.0, band: tuple[float, float] | None = None,
                    ramp_s: float = RUN_RAMP_S, g: float = GRAVITY,
                    resonance_hz: float | tuple | None = None,
                    resonance_damping: float = RESONANCE_DAMPING,
                    spectrum: Spectrum | str | None = None) -> WaveTrain:
    """An irregular wave train with random phases and random-within-band frequencies.

    ``spectrum``: a :class:`gyro_env.sea.spectra.Spectrum` or its name (None: JONSWAP with
    ``gamma``, by default the DNV rule); ``gamma`` is for the default JONSWAP only.
    ``band`` is the frequency range as multiples of the peak frequency (None: the
    spectrum's own, for JONSWAP 0.5-6, which holds all but about 0.2 % of the variance,
    given to the components). The same ``rng`` state gives the same train bit for bit.

    The bins: by default of equal energy (each component carries ``1/n`` of the variance).
    With ``resonance_hz`` (the structure's modes, e.g. the locked pile's 0.115, 0.333 and
    0.994 Hz at 15 m) they are equal shares of a mixture: half the wave spectrum's CDF, half
    the modes' resonance curves ``R = 1 / ((1 - w^2/w_r^2)^2 + (2 zeta w / w_r)^2)``
    (``zeta = resonance_damping``, each mode an equal share), so that half the components
    resolve the sea and half the narrow bands the structure amplifies -- where equal-energy
    bins put few or none (at Tp 5 s none of 200 lies within 0.01 Hz of the first mode); each
    component carries the wave variance of its bin (amplitudes unequal, the variance still
    exactly ``Hs^2/16``). The same random draws in the same order: a seed gives the same
    phases either way. On the locked pile at Tp 5 and 6 s, 200 such components give the MPM
    that 800 equal-energy ones do, with a seed-to-seed spread of 1-3 % instead of 17-19 %.
    """
    hs, tp = _positive("hs", hs), _positive("tp", tp)
    if not isinstance(rng, np.random.Generator):
        raise ValueError("rng must be a numpy.random.Generator (np.random.default_rng(seed))")
    if int(n_components) != n_components or n_components < 1:
        raise ValueError(f"n_components must be a positive integer; got {n_components!r}")
    spec = sea_spectrum(spectrum, gamma)
    if band is None:
        band = spec.band(hs, tp)
    wp = 2.0 * math.pi / tp
    n = int(n_components)
    # equal-energy bins of the spectrum over the band; one component at a random frequency
    # inside each bin (no common period), each carrying its bin's energy. The CDF is built
    # in x = omega / wp (for JONSWAP the gamma-free factors of its shape are computed once
    # per band); the normalization cancels.
    x, dens = spec.synthesis_density(hs, tp, band)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]))])
    cdf /= cdf[-1]
    if resonance_hz is None:
        omega = wp * np.interp((np.arange(n) + rng.random(n)) / n, cdf, x)
        phase = rng.uniform(0.0, 2.0 * math.pi, n)
        amp = np.full(n, math.sqrt(2.0 * hs ** 2 / 16.0 / n))
    else:
        zeta = _positive("resonance_damping", resonance_damping)
        modes = np.atleast_1d(np.asarray(resonance_hz, float))
        cdf_r = np.zeros_like(cdf)
        for fr in modes:                                    # each mode an equal share
            xr = 2.0 * math.pi * _positive("resonance_hz", float(fr)) / wp
            resp = 1.0 / ((1.0 - (x / xr) ** 2) ** 2 + (2.0 * zeta * x / xr) ** 2)
            c = np.concatenate([[0.0], np.cumsum(0.5 * (resp[1:] + resp[:-1]))])
            cdf_r += c / c[-1] / modes.size
        cdf_q = 0.5 * (cdf + cdf_r)                         # the mixture's shares
        omega = wp * np.interp((np.arange(n) + rng.random(n)) / n, cdf_q, x)
        phase = rng.uniform(0.0, 2.0 * math.pi, n)
        edges = np.interp(np.arange(n + 1) / n, cdf_q, cdf)    # the bins' wave variance
        amp = np.sqrt(2.0 * hs ** 2 / 16.0 * np.diff(edges))
    return WaveTrain(amp, omega, wave_number(omega, depth, g), phase, depth, ramp_s, hs, tp,
                     spec.peak_enhancement(hs, tp), spec)


def regular_wave(height_m: float, period_s: float, *, depth: float = 40.0, phase: float = 0.0,
                 ramp_s: float = 0.0, g: float = GRAVITY) -> WaveTrain:
    """A single regular (Airy) wave of height ``H`` (crest to trough) and period ``T``."""
    w = 2.0 * math.pi / _positive("period_s", period_s)
    om = np.array([w])
    return WaveTrain(np.array([_positive("height_m", height_m) / 2.0]), om,
                     wave_number(om, depth, g), np.array([phase]), depth, ramp_s)


# ---------------------------------------------------------------- short-crested seas

def cos2s_spreading(beta, s: float) -> np.ndarray:
    """The cos-2s directional spreading function of DNV-RP-C205 (3.5.8):
    ``D(beta) = Gamma(s + 1) / (2 sqrt(pi) Gamma(s + 1/2)) cos^(2s)(beta / 2)`` for
    ``|beta| <= pi`` (rad from the mean heading); it integrates to one."""
    from scipy.special import gammaln
    s = check_number("s", s)
    beta = np.asarray(beta, float)
    c = math.exp(gammaln(s + 1.0) - gammaln(s + 0.5)) / (2.0 * math.sqrt(math.pi))
    return np.where(np.abs(beta) <= math.pi, c * np.abs(np.cos(beta / 2.0)) ** (2.0 * s), 0.0)


def spreading_directions(n: int, heading_deg: float, s: float | None,
                         rng: np.random.Generator) -> np.ndarray:
    """One direction (rad, from ``+x`` towards ``+y``) per wave component: all
    ``heading_deg`` for a long-crested sea (``s=None``), else drawn from the cos-2s
    spreading about the heading -- stratified over ``n`` equal-probability bins and shuffled,
    so each frequency band's energy goes one way and the sea's directional distribution is
    the spreading's (the single-direction-per-component method, which cannot phase-lock)."""
    head = math.radians(check_number("heading_deg", heading_deg, low=-360.0, high=360.0,
                                     strict=False, finite=True))
    if s is None:
        return np.full(int(n), head)
    grid = np.linspace(-math.pi, math.pi, 20_001)
    dens = cos2s_spreading(grid, s)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (dens[1:] + dens[:-1]) * np.diff(grid))])
    cdf /= cdf[-1]
    u = (np.arange(n) + rng.random(n)) / n
    return head + rng.permutation(np.interp(u, cdf, grid))


def directional_tables(train: WaveTrain, directions: np.ndarray, t0: float, dt: float,
                       n: int, z: np.ndarray, *, diffraction_radius: float | None = None
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The kinematics of a short-crested sea at the undisplaced pile axis (``x = y = 0``,
    where a component's phase does not depend on its direction): the elevation ``(n,)``
    and ``(4, n, n_z)`` = ``u_x, u_y, du_x/dt, du_y/dt`` at times ``t0 + i dt`` (each
    component's horizontal kinematics split along its direction)."""
    from dataclasses import replace
    directions = np.asarray(directions, float)
    if directions.shape != train.omega.shape:
        raise ValueError(f"one direction per component: {train.omega.size}, got "
                         f"{directions.shape}")
    eta, _, _ = train.tables(t0, dt, n, np.zeros(1))
    out = np.empty((4, n, np.atleast_1d(z).size))
    for i, w in enumerate((np.cos(directions), np.sin(directions))):
        _, u, a = replace(train, amplitude=train.amplitude * w).tables(
            t0, dt, n, z, diffraction_radius=diffraction_radius)
        out[i], out[2 + i] = u, a
    return eta, out
