"""Wave-load forecasts from an elevation preview: what a controller can know of the next
seconds' loads from the wave sensor the agent observes.

The sea is a stationary Gaussian process with a known spectrum (the sea state's JONSWAP,
as an operator has it from the wave forecast). The generalized Morison loads on the pile at
rest, linearized (inertia on the fluid acceleration; drag by Borgman's equivalent linear
coefficient, :func:`gyro_env.physics.hydro.equivalent_drag`), are linear filters of the elevation:

    Q(omega) = sum_j (i omega^2 c_I,j + omega c_L,j) f_j(omega) (1, l_j) eta(omega)

with ``f_j`` the Airy depth factor of strip ``j`` and ``l_j`` its lever about the reference
point. Loads and observations are then jointly Gaussian with covariances
``Cov(A(t + a), B(t + b)) = int S Re[H_A conj(H_B) e^{i omega (a - b)}] d omega``, and the
best forecast of the loads given what the sensor reads -- the elevation and its rate now,
and the elevation ``tau_1 .. tau_m`` seconds ahead (the preview) -- is the conditional mean,
a fixed gain matrix per sea state (:class:`LoadForecast`): exact where the preview covers
the time, a smooth interpolation between its samples, and decaying to zero (the mean)
beyond it as the waves' correlation does. This is the forecast "beyond the preview":
nothing is invented; what the sensor cannot tell is left at its expectation.

The transfer is the same linearized Morison model as the clairvoyant bound's
(:mod:`gyro_env.runs.bound`) on the same strips; its depth factors are
:meth:`gyro_env.sea.waves.WaveTrain.depth_factors`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gyro_env.physics.hydro import HydroConfig, equivalent_drag, strips
from gyro_env.sea.spectra import Spectrum, spectrum as get_spectrum
from gyro_env.sea.waves import WaveTrain, wave_number

__all__ = ["LoadForecast", "load_transfer", "velocity_std"]

BAND = (0.3, 6.0)                 # multiples of the peak frequency held by the covariances
N_FREQ = 3000


def _grid(hs: float, tp: float, spec: Spectrum) -> np.ndarray:
    wp = 2.0 * math.pi / tp
    lo, hi = spec.covering(hs, tp, BAND)
    return np.linspace(lo * wp, hi * wp, N_FREQ)


def _depth_factors(omega: np.ndarray, z: np.ndarray, depth: float) -> np.ndarray:
    """Airy depth factors ``f_j(omega)`` (n_omega, n_strips)."""
    k = wave_number(omega, depth)
    unit = WaveTrain(np.ones_like(omega), omega, k, np.zeros_like(omega), depth)
    return unit.depth_factors(z).T


def _variance_density(spec: Spectrum, w: np.ndarray, hs: float, tp: float) -> np.ndarray:
    """The spectrum's density on the uniform grid ``w``, rescaled to ``Hs^2 / 16`` on it where
    the formula only approximates that (``Spectrum.exact_m0`` false: Torsethaugen): the
    forecast's sea is then the simulated one."""
    s = spec.density(w, hs, tp)
    if not spec.exact_m0:
        s = s * (hs * hs / 16.0 / (s.sum() * (w[1] - w[0])))
    return s


def velocity_std(hs: float, tp: float, z: np.ndarray, depth: float,
                 spectrum: Spectrum | str | None = None) -> np.ndarray:
    """Standard deviation of the horizontal fluid velocity at depths ``z`` (m/s) in the sea
    of ``spectrum`` (:func:`gyro_env.sea.spectra.spectrum`; None: JONSWAP, the DNV gamma)."""
    spec = get_spectrum(spectrum)
    w = _grid(hs, tp, spec)
    s = _variance_density(spec, w, hs, tp)
    f = _depth_factors(w, np.asarray(z, float), depth)
    dw = w[1] - w[0]
    return np.sqrt(((s * w * w)[:, None] * f * f).sum(axis=0) * dw)


def load_transfer(plant, hydro: HydroConfig, omega: np.ndarray, drag_lin: np.ndarray
                  ) -> np.ndarray:
    """Complex transfer ``(Q_x, Q_theta)`` per metre of elevation amplitude at ``omega``
    (n_omega, 2): the Morison loads on the pile at rest with the linearized drag
    coefficients ``drag_lin`` (kg/s per strip)."""
    st = strips(plant.scenario, hydro)
    if st.s_m.size == 0:
        return np.zeros((omega.size, 2), complex)
    f = _depth_factors(omega, st.depth_m, plant.params.water_depth_m)
    lever = st.s_m - plant.scenario.cg_from_top_m
    per_strip = (1j * omega[:, None] ** 2 * st.inertia_coef + omega[:, None] * drag_lin) * f
    return np.column_stack([per_strip.sum(axis=1), (per_strip * lever).sum(axis=1)])


@dataclass
class LoadForecast:
    """Conditional-mean forecast of the loads at ``times_s`` ahead from the sensor's readings.

    ``gain`` (n_times, 2, n_obs) maps the readings ``(eta, deta/dt, eta(t + tau_1), ...)``
    (m, m/s) to ``(Q_x [N], Q_theta [N m])`` at each forecast time; ``std`` (n_times, 2) is
    the forecast error's standard deviation (the part of the loads the sensor cannot see);
    ``prior_std`` (2,) the loads' own.
    """

    times_s: np.ndarray
    preview_s: tuple
    gain: np.ndarray
    std: np.ndarray
    prior_std: np.ndarray

    @classmethod
    def build(cls, plant, *, hs: float, tp: float, times_s: np.ndarray,
              preview_s: tuple = (), wave_sensor: bool = True,
              hydro: HydroConfig = HydroConfig(), nugget: float = 1e-9,
              preview_model=None, spectrum: Spectrum | str | None = None
              ) -> "LoadForecast":
        """The forecast for a sea state (``hs``, ``tp`` of ``spectrum``; None: JONSWAP with
        the DNV peak enhancement) at the plant's submergence; without ``wave_sensor`` the
        gain is zero (the mean).

        ``preview_model`` (None: the exact preview): the preview readings are a sensor's
        predictions (:meth:`gyro_env.sea.prediction.Prediction.preview_model`): a function
        of the forecast's frequencies and spectral weights ``(omega, s)`` returning the
        predictions' transfer from the sea, relative to the elevation at the pile now
        ``(n_preview, n_omega)``, and the covariance of their measurement errors
        ``(n_preview, n_preview)``. The forecast is then the conditional mean of the loads
        given the exact elevation and rate now and those noisy predictions."""
        times_s = np.asarray(times_s, float)
        preview_s = tuple(float(t) for t in preview_s)
        spec = get_spectrum(spectrum)
        w = _grid(hs, tp, spec)
        dw = w[1] - w[0]
        s = _variance_density(spec, w, hs, tp) * dw
        st = strips(plant.scenario, hydro)
        sig = velocity_std(hs, tp, st.depth_m, plant.params.water_depth_m, spec) \
            if st.s_m.size else np.zeros(0)
        hq = load_transfer(plant, hydro, w, equivalent_drag(st.drag_coef, sig))
        # observations: (transfer, time offset)
        obs = []
        err = None
        if wave_sensor:
            obs = [(np.ones_like(w, complex), 0.0), (1j * w, 0.0)]
            if preview_model is None:
                obs += [(np.ones_like(w, complex), tau) for tau in preview_s]
            else:
                h, err = preview_model(w, s)
                obs += [(h[j], 0.0) for j in range(len(preview_s))]
        n_o, n_t = len(obs), times_s.size
        prior = np.sqrt((s[:, None] * np.abs(hq) ** 2).sum(axis=0))
        if n_o == 0:
            return cls(times_s, preview_s, np.zeros((n_t, 2, 0)), np.tile(prior, (n_t, 1)),
                       prior)

        def cov(ha, a, hb, b):
            return float(np.sum(s * np.real(ha * np.conj(hb) * np.exp(1j * w * (a - b)))))

        syy = np.array([[cov(ha, a, hb, b) for hb, b in obs] for ha, a in obs])
        if err is not None:                  # the predictions' errors (independent of the sea)
            syy[2:, 2:] += err
        syy += nugget * np.trace(syy) / n_o * np.eye(n_o)
        # cross-covariances of the loads at the forecast times with the readings
        phase = np.exp(1j * np.outer(times_s, w))                     # (n_t, n_w)
        sqy = np.empty((n_t, 2, n_o))
        for j, (hb, b) in enumerate(obs):
            z = s * np.conj(hb) * np.exp(-1j * w * b)                  # (n_w,)
            sqy[:, :, j] = np.real((phase * z) @ hq)
        gain = np.linalg.solve(syy, sqy.reshape(-1, n_o).T).T.reshape(n_t, 2, n_o)
        explained = np.einsum("tqo,tqo->tq", gain, sqy)
        std = np.sqrt(np.maximum(prior ** 2 - explained, 0.0))
        return cls(times_s, preview_s, gain, std, prior)

    def predict(self, readings: np.ndarray) -> np.ndarray:
        """Forecast loads (n_times, 2) from one set of readings (n_obs,)."""
        return self.gain @ np.asarray(readings, float)
