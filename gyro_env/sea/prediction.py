"""Waves as an instrument measures and predicts them: a wave radar or buoys up-wave of the
pile, and the deterministic sea-wave prediction (DSWP) of the elevation at the pile.

Until this module the environments' preview was exact: the synthesized sea itself at
``t + tau``. Here the preview is what a deterministic wave prediction can know. Two parts,
kept apart so that the prediction cannot cheat:

* :class:`Instrument` -- the measurement: the synthesized sea (the truth, with its own
  components) sampled where and when the sensor looks, plus the sensor's errors.
* :class:`WavePredictor` -- the prediction: it is given the noisy samples, the finite-depth
  dispersion relation, the sensor's geometry and error statistics, and -- as its prior --
  the sea state's spectrum (JONSWAP of Hs and Tp, the DNV peak enhancement: what an operator
  has from the wave forecast). It is *not* given the synthesis' component frequencies or
  phases.

Sensors (one validated configuration each, :func:`gyro_env.params.check_fields`)
------------------------------------------------------------------------------------
:class:`RadarConfig` -- an X-band navigation radar's wave image: the surface elevation in
range cells every ``cell_m`` from ``r_min_m`` to ``r_max_m`` up-wave of the pile, along the
waves' mean direction, one scan every ``scan_period_s``; the last ``n_scans`` are kept.

===================  ==========  ====================================================
field                default     source
===================  ==========  ====================================================
``scan_period_s``    1.5 s       a typical X-band scan ("a scan every ~1.5 s")
``r_min_m``          100 m       assumed: the near range beside the vessel, whose own
                                 motion and shadow disturb the wave field and image
``r_max_m``          700 m       assumed; the sea must be seen ~375 m up-wave for 60 s
                                 at Tp 8 s; X-band sea clutter carries wave
                                 signatures out to about 3 nautical miles (Coastal Wiki,
                                 "Waves and currents by X-band radar")
``cell_m``           7.5 m       assumed: a short radar pulse's range resolution
``n_scans``          30          assumed (45 s: the waves now in the near range were seen
                                 when still in view)
``noise_std``        0.3         assumed: the white part of the inversion error, per cell
                                 and scan, as a fraction of the sea's std ``Hs / 4``
``coherent_std``     0.5         assumed: the part of the error that moves with the waves
                                 (shadowing, the modulation transfer) and does not average
                                 out over scans, as a fraction of ``Hs / 4``; set so the
                                 default radar's correlation tens of seconds ahead lies in
                                 the 0.8-0.9 that a ship's navigation radar achieved in
                                 the North Sea (Naaijen et al., OMAE2016)
===================  ==========  ====================================================

:class:`BuoyConfig` -- wave buoys (point heave records) at ``distances_m`` up-wave, sampled
every ``sample_period_s``, the last ``record_s`` kept (defaults 100/200/300 m, 0.5 s --
assumed -- and 80 s: ten peak periods at Tp 8 s, the measurement interval of Fisher et al.
(2021), whose sparse buoy arrays predicted 1-3 wave periods ahead), ``noise_std`` 0.05 of
``Hs / 4`` (assumed: buoys measure heave directly).

The measurement (:class:`Instrument`)
-------------------------------------
Each sample is the unramped synthesized elevation at its point (``eta = sum a cos(omega t -
k (x cos b + y sin b) + eps)``, the sensor on the mean direction up-wave: ``x = -r``), plus
``coherent_std`` times an independent sea of the same spectrum (its own random components,
propagating like waves: the error that follows the wave pattern), plus white noise of std
``noise_std Hs / 4``, drawn from a generator seeded by the episode's wave seed (so the same
seed gives the same readings, in the single and in the vector env alike). The sensor has
been running before the episode starts (the sea, not the pile's build-up ramp, is what it
sees): its history is full from the first step; the prediction of the unramped sea is
multiplied by the build-up ramp at ``t + tau``, as the exact preview is.

The prediction (:class:`WavePredictor`)
---------------------------------------
A linear Gaussian sea is a Gaussian process with covariance
``C(dx, dt) = int S(omega) <cos(omega dt - k(omega) dx cos b)>_D d omega`` (``k`` from the
finite-depth dispersion relation, ``< >_D`` the average over the spreading, 1 for a
long-crested sea). The best prediction of the elevation at the pile at ``t + tau`` from
the samples ``y`` is the conditional mean ``k_*^T (K + R)^-1 y`` (``K`` the samples'
covariance, ``R`` the errors': white noise plus ``coherent_std^2 K``), and its error's
standard deviation, stated with it, is the conditional one,
``sqrt(C(0, 0) - k_*^T (K + R)^-1 k_*)``: Gaussian-process regression, the "spectrum-based
prediction" of Mérigaud et al. (IFAC-PapersOnLine, "Incorporating wave spectrum information
in real-time free-surface elevation forecasting: real-sea experiments"). Equivalently:
Bayesian linear regression of the surface on a fine grid of frequencies (1000, uniform over
0.3-6 peak frequencies: independent of the synthesis' components), with the spectrum's
variance per frequency as the prior. No model-error term is needed: the synthesis is a
finite sum of components with random phases, whose covariance is the spectrum's, and the
linear predictor's error depends on the covariance alone: on seas of 200 components the
stated std matches the empirical RMS error within 9 % at every horizon (radar, buoys, long-
and short-crested; ``monopile-cmg prediction``, the tests ask 25 %). On the envs' default
100 components the synthesis' widest (top) equal-energy bin spreads the spectrum's tail
flat to 6 peak frequencies, and where the error is only a few cm (buoys, 2 s) it is up to
28 % below the stated std: the statement is then conservative.

The predictable zone (Naaijen, Trulsen & Blondel-Couprie 2014: the group velocity sets it)
comes out by itself. Energy of frequency ``omega`` seen at range ``r`` reaches the pile
after ``r / c_g(omega)``; scans kept over ``T_h`` seconds therefore inform lead times from
``r_min / c_g - T_h`` to ``r_max / c_g`` (:func:`predictable_zone` gives them for the sea's
significant band). A frequency whose waves the sensor cannot have seen reach the pile at
``t + tau`` is uncorrelated with every sample: its share of the prediction relaxes to the
prior's mean (zero) and its share of the stated variance to the prior's -- the documented
behaviour for a horizon longer than any observed wave can reach (no error is raised; at
such a horizon the preview is zero and its std ``Hs / 4``). Short-crested seas shrink the
zone: a radar line along the mean direction sees the waves from other directions pass
obliquely (the covariance above with the cos-2s spreading is the prior of the short-crested
validation; the 2-D envs' seas are long-crested).

Why this formulation. A regression on a coarse frequency basis fitted over the radar's
whole space-time window would be periodic in its "group-line" lag ``dt - dx / c_g``, which
reaches ``r_max / c_g`` of the slowest waves (~300 s here): it needs thousands of basis
frequencies before it stops inventing correlations between far samples. Building the
samples' covariance from the spectrum by quadrature (a table over the distinct separations
and frame lags) and conditioning in the samples' space is exact at every lag and costs one
Cholesky factor per sea state.

Cost. The samples used are those whose waves reach the pile, at their group speed, within
the span the previews need (a peak period's margin), and, of the older scans, the range
cells within a peak wavelength of ``r_min``: a wave now in the unobserved near range was
seen nearest to the pile by the scan in which it crossed ``r_min``, and the rest of the old
scans is seen again in newer ones (only its white noise would average; any subset of the
samples keeps the stated std exact). One solve per sea state (300-750 samples for the
default radar at Tp 6-10 s, ~20-30 ms; cached per sea state), then per scan one
matrix-vector product per episode; between scans the last scan's predictions are served
(its data are ``delta`` s old at ``delta`` into the scan interval: the weights are computed
for each such ``delta``). The elevation now and its rate (observation entries 9-10) stay
exact: a wave gauge at the pile; the sensor kind changes the preview entries only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from gyro_env.params import check_number, check_numbers
from gyro_env._util.cache import bytes_lru
from gyro_env._util.jit import njit
from gyro_env.sea.synthesis import ramp_factor
from gyro_env.sea.spectra import JONSWAP, Spectrum, sea_spectrum
from gyro_env.sea.waves import irregular_waves, wave_number
from gyro_env.sea.sensors import (BUOY_CHECKS, MAX_SENSOR_SAMPLES, RADAR_CHECKS, BuoyConfig,  # noqa: F401
                                  RadarConfig, SENSOR_KINDS, sensor_config, sensor_kind)
from gyro_env.sea.propagation import (BAND, MAX_SPREAD_CACHE_BYTES, N_FREQ, _TRIM_SHARE, _band, _phase_factors, _prior, _times,
                                      group_velocity, predictable_zone)

__all__ = ["RadarConfig", "BuoyConfig", "SENSOR_KINDS", "sensor_kind", "sensor_config",
           "WavePredictor", "Prediction", "Instrument", "SensorBank", "predictable_zone",
           "group_velocity", "skill", "BAND", "N_FREQ", "SENSOR_SEED_TAG"]

SENSOR_SEED_TAG = 22       #: the measurement errors' generator: SeedSequence([seed, 22])

#: memory the predictors of the sea states met so far may hold (each: its weights); and the
#: spreading averages' tables
MAX_PREDICTOR_CACHE_BYTES = 256 << 20


                                       # interpolation, error ~1e-7 of the factor



# ------------------------------------------------------------------------------ prediction

@dataclass
class Prediction:
    """A sensor's linear predictor for one sea state: ``weights`` (n_sub, n_h, n_used) map
    the used samples of the last ``n_frames`` frames (``mask`` (n_frames, n_points), newest
    frame first) to the elevation at the pile ``j * step_s + tau_h`` after the newest frame;
    ``std`` (n_sub, n_h) their stated errors' standard deviations (m), ``prior_std`` the
    sea's own (m)."""

    hs: float
    tp: float
    weights: np.ndarray
    std: np.ndarray
    prior_std: float
    mask: np.ndarray
    predictor: "WavePredictor" = field(repr=False)

    @property
    def n_used(self) -> int:
        return int(self.mask.sum())

    def __post_init__(self) -> None:
        self._flat = np.flatnonzero(self.mask)
        self._w2 = self.weights.reshape(-1, self._flat.size)

    def predict(self, window: np.ndarray) -> np.ndarray:
        """Predictions (n_sub, n_h) from the frames ``window`` (n_frames, n_points)."""
        y = np.asarray(window, float).reshape(-1).take(self._flat)
        return (self._w2 @ y).reshape(self.weights.shape[:2])

    # -- what a load forecast needs to condition on the predictions (agents' MPC) --------
    def transfer(self, omega: np.ndarray, j: int) -> np.ndarray:
        """The predictions' (at sub-step ``j``) linear response to the sea, relative to the
        elevation at the pile now: ``(n_h, n_omega)`` complex, so that a prediction's
        covariance with any linear functional ``B`` of the sea is ``int S Re[H conj(H_B)
        ...]`` (:mod:`gyro_env.sea.forecast`'s convention; long-crested)."""
        p = self.predictor
        if p.spreading_s is not None:
            raise NotImplementedError("the predictions' transfer is for a long-crested sea "
                                      "(the 2-D envs' MPC); this predictor's prior is "
                                      f"short-crested (spreading_s={p.spreading_s:g})")
        m_idx, p_idx = np.nonzero(self.mask)
        r = p.points[p_idx]
        age = m_idx * p.period_s + j * p.step_s
        omega = np.asarray(omega, float)
        k = wave_number(omega, p.depth_m)
        ph = np.exp(1j * (np.outer(r, k) - np.outer(age, omega)))      # (n_used, n_omega)
        return self.weights[j] @ ph

    def preview_model(self, j: int):
        """For :meth:`gyro_env.sea.forecast.LoadForecast.build`: ``(omega, s) -> (transfer,
        error covariance)`` of the predictions at sub-step ``j`` (``s``: the spectrum times
        d omega on ``omega``)."""
        def model(omega, s):
            h = self.transfer(omega, j)
            return h, self.error_cov(omega, s, j, transfer=h)
        return model

    def error_cov(self, omega: np.ndarray, s: np.ndarray, j: int,
                  transfer: np.ndarray | None = None) -> np.ndarray:
        """The covariance (n_h, n_h) of the predictions' measurement-error part at
        sub-step ``j``: white noise ``sigma^2 W W^T`` plus the wave-coherent error, which is
        ``coherent_std^2`` times the truth part's (``s``: the spectrum times d omega on
        ``omega``)."""
        p = self.predictor
        w = self.weights[j]
        sig = p.config.noise_std * self.hs / 4.0
        out = sig * sig * (w @ w.T)
        eps = p.config.coherent_std
        if eps > 0.0:
            h = self.transfer(omega, j) if transfer is None else transfer
            out = out + eps * eps * np.real((h * s) @ h.conj().T)
        return out


class WavePredictor:
    """The prediction of a sensor (``config``: :class:`RadarConfig` / :class:`BuoyConfig`)
    at the pile for the horizons ``preview_s`` (s), served every ``step_s`` between frames
    (the env's control step; the frame period must be a multiple of it), in water of
    ``depth_m``; ``spreading_s`` (None: long-crested) the cos-2s spreading the prior assumes.
    :meth:`solve` gives the :class:`Prediction` of a sea state (cached)."""

    def __init__(self, config, *, depth_m: float, preview_s, step_s: float,
                 spreading_s: float | None = None):
        if not isinstance(config, (RadarConfig, BuoyConfig)):
            raise TypeError(f"config must be a RadarConfig or a BuoyConfig; got {config!r}")
        self.config = config
        self.depth_m = check_number("depth_m", depth_m, finite=True)
        self.preview_s = check_numbers("preview_s", tuple(preview_s), strict=False,
                                       finite=True, high=3600.0)
        self.step_s = check_number("step_s", step_s, finite=True)
        self.spreading_s = None if spreading_s is None else check_number(
            "spreading_s", spreading_s, finite=True)
        period = config.period_s
        n_sub = round(period / self.step_s)
        name = "scan_period_s" if config.kind == "radar" else "sample_period_s"
        if n_sub < 1 or abs(n_sub * self.step_s - period) > 1e-9 * max(1.0, period):
            raise ValueError(f"{name}={period!r} must be a multiple of the control step "
                             f"{self.step_s:g} s (predictions are served every step between "
                             f"frames)")
        self.n_sub = int(n_sub)
        self.period_s = float(period)
        self.points = config.points_m()
        self.n_frames = config.n_frames

    def _key(self):
        return (self.config, self.depth_m, self.preview_s, self.step_s, self.spreading_s)

    def solve(self, hs: float, tp: float, gamma: float | None = None, *,
              spectrum: Spectrum | str | None = None) -> Prediction:
        """The :class:`Prediction` for the sea state ``hs``, ``tp`` of ``spectrum`` (None:
        JONSWAP with ``gamma``, default the DNV rule); cached per predictor, spectrum and
        sea state."""
        hs = check_number("hs", hs, finite=True)
        tp = check_number("tp", tp, finite=True)
        spec = sea_spectrum(spectrum, gamma)
        if type(spec) is JONSWAP:         # one key per gamma, given or by the rule
            spec = JONSWAP(spec.peak_enhancement(hs, tp))
        return _solve(self._key(), hs, tp, spec)

    def used_mask(self, hs: float, tp: float, spec: Spectrum) -> np.ndarray:
        """The samples used (n_frames, n_points): those whose waves, at their group
        velocity over the 99 % band, reach the pile within the span the previews need
        (one peak period's margin); of an image's older scans only the cells within a
        peak wavelength (plus a scan's travel) of ``r_min``: a wave now in the unobserved
        near range was seen nearest to the pile by the scan in which it crossed ``r_min``,
        and every other view of it is older and farther (newer scans see again what older
        ones saw in view; only the white noise would average)."""
        lo, hi = _band(hs, tp, spec, _TRIM_SHARE)
        c_hi, c_lo = (float(c) for c in group_velocity(np.array([lo, hi]), self.depth_m))
        lam = 2.0 * math.pi / float(wave_number(np.array([2.0 * math.pi / tp]),
                                                self.depth_m)[0])
        span = (max(self.preview_s) if self.preview_s else 0.0) \
            + (self.n_sub - 1) * self.step_s
        age = np.arange(self.n_frames)[:, None] * self.period_s
        r = self.points[None, :]
        reach = (r / c_hi - age <= span + tp) & (r / c_lo - age >= -tp)
        if self.config.continuous:
            # a wave now in the near range was last seen, nearest to the pile, by the scan
            # in which it crossed r_min: older scans add it only there
            near = self.points[0] + lam + c_hi * self.period_s
            reach &= (age == 0.0) | (r <= near)
        if not reach.any():
            reach[0, 0] = True
        return reach


@bytes_lru(MAX_PREDICTOR_CACHE_BYTES,
           lambda p: p.weights.nbytes + p.std.nbytes + p.mask.nbytes)
def _solve(key, hs: float, tp: float, spec: Spectrum) -> Prediction:
    config, depth_m, preview_s, step_s, spreading_s = key
    p = WavePredictor(config, depth_m=depth_m, preview_s=preview_s, step_s=step_s,
                      spreading_s=spreading_s)
    cfg = p.config
    w, s = _prior(hs, tp, spec)
    k = wave_number(w, p.depth_m)
    mask = p.used_mask(hs, tp, spec)
    m_idx, p_idx = np.nonzero(mask)
    r = p.points
    prior_var = float(s.sum())
    # C(dx, dt) = sum s <cos(w dt - k dx cos b)> = sum Re(B) cos w dt + Im(B) sin w dt,
    # B = s <e^{i k dx cos b}>
    # samples' covariance: dx = x_a - x_b, dt = t_a - t_b (x = -r, t = -age): a table over
    # the distinct separations of the sensor's points and the frame lags, then gathered
    dx_u, dx_inv = np.unique(np.round(-(r[:, None] - r[None, :]), 9), return_inverse=True)
    dx_inv = dx_inv.reshape(r.size, r.size)[p_idx[:, None], p_idx[None, :]]
    lags = np.arange(-(p.n_frames - 1), p.n_frames) * p.period_s
    table = (_phase_factors(k, dx_u, p.spreading_s) * s).view(np.float64) @ _times(w, lags)
    lag_idx = (-(m_idx[:, None] - m_idx[None, :])) + p.n_frames - 1
    cov = table.reshape(-1)[dx_inv * lags.size + lag_idx]
    cov *= 1.0 + cfg.coherent_std ** 2
    sig = cfg.noise_std * hs / 4.0
    cov[np.diag_indices_from(cov)] += sig * sig + 1e-10 * prior_var
    # cross-covariances with the targets at the pile (x = 0) at u after the newest frame:
    # dx = r, dt = u + age: B = s <e^{i k r cos b}> e^{-i w age} per sample
    u = (np.arange(p.n_sub)[:, None] * p.step_s + np.asarray(p.preview_s)[None, :])
    n_h = len(p.preview_s)
    if n_h == 0:
        return Prediction(hs, tp, np.zeros((p.n_sub, 0, mask.sum())),
                          np.zeros((p.n_sub, 0)), math.sqrt(prior_var), mask, p)
    r_u, r_inv = np.unique(r[p_idx], return_inverse=True)
    fr = _phase_factors(k, r_u, p.spreading_s) * s                       # (n_r, n_w)
    fa = np.exp(-1j * np.outer(np.arange(p.n_frames) * p.period_s, w))  # (n_frames, n_w)
    feat = fr[r_inv] * fa[m_idx]                                         # (n_used, n_w)
    kstar = feat.view(np.float64) @ _times(w, u.reshape(-1))            # (n_used, n_t)
    cf = sla.cho_factor(cov, lower=True, check_finite=False)
    wts = sla.cho_solve(cf, kstar, check_finite=False)                  # (n_used, n_t)
    var = prior_var - np.einsum("nt,nt->t", kstar, wts)
    std = np.sqrt(np.clip(var, 0.0, None)).reshape(p.n_sub, n_h)
    weights = np.ascontiguousarray(wts.T.reshape(p.n_sub, n_h, -1))
    for a in (weights, std, mask):
        a.flags.writeable = False
    return Prediction(hs, tp, weights, std, math.sqrt(prior_var), mask, p)


# ------------------------------------------------------------------------------ measurement

class Instrument:
    """The measurements of a sensor (``config``) on the sea ``train`` (the synthesized
    truth): :meth:`frame` gives one frame's samples at time ``t`` (s). ``rng`` draws the
    errors (the wave-coherent error field at construction, then the white noise frame by
    frame); ``directions`` (rad, one per component; None: all along ``heading_rad``) and
    ``heading_rad`` (the sensor looks up-wave along it) for a short-crested sea."""

    def __init__(self, config, train, rng: np.random.Generator, *, directions=None,
                 heading_rad: float = 0.0):
        self.config = config
        r = config.points_m()
        cosb = np.ones_like(train.omega) if directions is None else \
            np.cos(np.asarray(directions, float) - heading_rad)
        # eta(-r) = sum a cos(w t + k r cos b + eps) = Re[(a e^{i k r cos b}) e^{i(w t + eps)}]
        #         = [Re f, -Im f] @ [cos(w t + eps), sin(w t + eps)]
        f = train.amplitude[None, :] * np.exp(1j * np.outer(r, train.k * cosb))
        w, ph = [train.omega], [train.phase]
        mats = [f]
        eps = config.coherent_std
        if eps > 0.0:
            err = irregular_waves(train.hs, train.tp, rng, n_components=train.omega.size,
                                  depth=train.depth, ramp_s=0.0,
                                  spectrum=train.sea_spectrum())
            # the error field borrows the components' directions (its own frequencies and
            # phases): a sea of the same directional spectrum
            mats.append(eps * err.amplitude[None, :] * np.exp(1j * np.outer(r, err.k * cosb)))
            w.append(err.omega)
            ph.append(err.phase)
        f = np.concatenate(mats, axis=1)
        self._m = np.ascontiguousarray(np.concatenate([f.real, -f.imag], axis=1))
        self._w, self._ph = np.concatenate(w), np.concatenate(ph)
        self._z = np.empty(2 * self._w.size)
        self._sig = config.noise_std * train.hs / 4.0
        self.rng = rng

    def frame(self, t: float) -> np.ndarray:
        a = self._w * t + self._ph
        n = a.size
        np.cos(a, out=self._z[:n])
        np.sin(a, out=self._z[n:])
        y = self._m @ self._z
        if self._sig > 0.0:
            y += self._sig * self.rng.standard_normal(y.size)
        return y


@njit(cache=True)
def _write(rows, k, n_sub, dt, tau, ramp_s, pred, pred_std, preview, std, obs, j0):
    """The predictions at the current steps ``k`` of ``rows`` (the sub-step ``k % n_sub``
    after their newest frame), times the build-up ramp at ``t + tau`` (the exact preview's
    :func:`gyro_env.sea.synthesis.ramp_factor`), into ``preview``, ``std`` and the observation."""
    for a in range(rows.shape[0]):
        i = rows[a]
        j = k[i] % n_sub
        t = k[i] * dt
        for h in range(tau.shape[0]):
            r, _ = ramp_factor(t + tau[h], ramp_s)
            v = pred[i, j, h] * r
            preview[i, h] = v
            std[i, h] = pred_std[i, j, h] * r
            obs[i, j0 + h] = v


class SensorBank:
    """The sensor of ``n`` engine episodes (:class:`gyro_env.engine.engine.Engine`): per episode an
    :class:`Instrument`, its frames (newest first) and the :class:`Prediction` of its sea
    state. :meth:`load` starts an episode (its history filled with frames at ``t = 0,
    -period, ...``); :meth:`update` after each step takes a frame where one is due
    (``k % n_sub == 0``) and writes the predictions, times the build-up ramp at ``t +
    tau``, into the observation's preview entries; ``preview`` and ``std`` (n, n_h) hold
    what went in and its stated standard deviation (m)."""

    def __init__(self, config, *, depth_m: float, preview_s, control_dt: float,
                 ramp_s: float, n: int, obs_start: int):
        self.predictor = WavePredictor(config, depth_m=depth_m, preview_s=preview_s,
                                       step_s=control_dt)
        self._predictors = {None: self.predictor}      # by the prior's spreading
        self.n = int(n)
        self.control_dt = float(control_dt)
        self.ramp_s = float(ramp_s)
        self.tau = np.asarray(preview_s, float)
        self.j0 = int(obs_start)
        p = self.predictor
        self.window = np.zeros((n, p.n_frames, p.points.size))
        self.pred = np.zeros((n, p.n_sub, self.tau.size))
        self.pred_std = np.zeros((n, p.n_sub, self.tau.size))
        self.preview = np.zeros((n, self.tau.size))
        self.std = np.zeros((n, self.tau.size))
        self.solutions: list = [None] * n
        self.instruments: list = [None] * n

    def predictor_for(self, spreading_s: float | None) -> WavePredictor:
        """The predictor whose prior has the cos-2s ``spreading_s`` (None: long-crested);
        the sensor's geometry, frames and sub-steps are the same for every one."""
        p = self._predictors.get(spreading_s)
        if p is None:
            base = self.predictor
            p = self._predictors[spreading_s] = WavePredictor(
                base.config, depth_m=base.depth_m, preview_s=base.preview_s,
                step_s=base.step_s, spreading_s=spreading_s)
        return p

    def load(self, i: int, train, wave_seed: int, k: int, obs: np.ndarray, *,
             directions=None, heading_rad: float = 0.0,
             spreading_s: float | None = None) -> None:
        """Start episode ``i`` on the sea ``train`` (a short-crested one: each component's
        ``directions``, rad, about the mean ``heading_rad``, along which the sensor looks
        up-wave; the prior's ``spreading_s`` is the sea state's, as the wave forecast
        gives it)."""
        p = self.predictor_for(spreading_s)
        rng = np.random.default_rng(np.random.SeedSequence([int(wave_seed),
                                                            SENSOR_SEED_TAG]))
        inst = Instrument(p.config, train, rng, directions=directions,
                          heading_rad=heading_rad)
        t0 = k * self.control_dt
        for m in range(p.n_frames - 1, -1, -1):            # oldest first
            self.window[i, m] = inst.frame(t0 - m * p.period_s)
        self.instruments[i] = inst
        sol = p.solve(train.hs, train.tp, spectrum=train.sea_spectrum())
        self.solutions[i] = sol
        self.pred_std[i] = sol.std
        self.pred[i] = sol.predict(self.window[i])
        kk = np.zeros(self.n, np.int64)
        kk[i] = k
        self.write(np.array([i], np.int64), kk, obs)

    def update(self, rows: np.ndarray, k: np.ndarray, obs: np.ndarray) -> None:
        """After a step of the episodes ``rows`` (now at steps ``k[rows]``): a frame where
        one is due, then the predictions into ``obs``."""
        n_sub = self.predictor.n_sub
        due = rows if n_sub == 1 else (
            (rows if k[rows[0]] % n_sub == 0 else rows[:0]) if rows.size == 1
            else rows[k[rows] % n_sub == 0])
        for i in due:
            w = self.window[i]
            w[1:] = w[:-1].copy()
            w[0] = self.instruments[i].frame(k[i] * self.control_dt)
            self.pred[i] = self.solutions[i].predict(w)
        self.write(rows, k, obs)

    def write(self, rows: np.ndarray, k: np.ndarray, obs: np.ndarray) -> None:
        """The predictions at the steps ``k[rows]`` into ``obs`` (no new frame)."""
        if self.tau.size and rows.size:
            _write(rows, k, self.predictor.n_sub, self.control_dt, self.tau, self.ramp_s,
                   self.pred, self.pred_std, self.preview, self.std, obs, self.j0)


# ------------------------------------------------------------------------------ validation

def skill(config, *, hs: float, tp: float, depth_m: float, preview_s, seeds,
          duration_s: float = 600.0, spreading_s: float | None = None,
          prior_spreading_s: float | None = "same", step_s: float = 0.1,
          n_components: int = 100) -> dict:
    """The prediction's skill against the truth on synthesized seas: for each wave seed a
    ``duration_s`` record of frames (the history full from the start), the predictions at
    every frame (at the sub-steps in turn: ``delta`` = 0, 0.1, ... s after the frame) and
    the elevation at the pile ``tau`` later. ``spreading_s``: the sea's cos-2s spreading
    (None: long-crested; the sensor looks up-wave along the mean direction);
    ``prior_spreading_s`` the one the predictor assumes ("same": the sea's). Returns per
    horizon the correlation, the RMS error, the RMS of the stated std (m), and the sea's
    standard deviation, the samples' count and the sub-steps."""
    from gyro_env.sea.waves import spreading_directions
    prior = spreading_s if prior_spreading_s == "same" else prior_spreading_s
    pred = WavePredictor(config, depth_m=depth_m, preview_s=preview_s, step_s=step_s,
                         spreading_s=prior)
    sol = pred.solve(hs, tp)
    tau = np.asarray(pred.preview_s, float)
    p_all, t_all, s_all = [], [], []
    n_frames = int(duration_s / pred.period_s)
    for seed in seeds:
        rng = np.random.default_rng(seed)
        train = irregular_waves(hs, tp, rng, n_components=n_components, depth=depth_m,
                                ramp_s=0.0)
        dirs = None if spreading_s is None else spreading_directions(
            n_components, 0.0, spreading_s, rng)
        inst = Instrument(config, train, np.random.default_rng(
            np.random.SeedSequence([int(seed), SENSOR_SEED_TAG])), directions=dirs)
        win = np.stack([inst.frame(-m * pred.period_s) for m in range(pred.n_frames)])
        for f in range(n_frames):
            if f:
                win[1:] = win[:-1].copy()
                win[0] = inst.frame(f * pred.period_s)
            j = f % pred.n_sub
            p_all.append(sol.predict(win)[j])
            t_all.append(train.elevation(f * pred.period_s + j * step_s + tau))
            s_all.append(sol.std[j])
    p, t, s = (np.array(a) for a in (p_all, t_all, s_all))
    err = p - t
    corr = np.array([np.corrcoef(p[:, h], t[:, h])[0, 1] if np.std(p[:, h]) > 0 else 0.0
                     for h in range(tau.size)])
    return {"horizons_s": tau.tolist(), "correlation": corr.tolist(),
            "rms_error_m": np.sqrt((err ** 2).mean(axis=0)).tolist(),
            "stated_std_m": np.sqrt((s ** 2).mean(axis=0)).tolist(),
            "prior_std_m": sol.prior_std, "sea_std_m": float(np.std(t)),
            "n_samples": int(p.shape[0]), "n_used": sol.n_used}
