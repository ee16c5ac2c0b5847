"""The best any controller could do with this CMG: a clairvoyant bound.

For one sea state, wave seed and CMG, :func:`clairvoyant_bound` finds the CMG moment history
that a controller knowing the waves in advance would apply, under the physical limits:

* the moment on the pile at most ``H_s * rate_limit * sin(phi)`` (the drive's rate limit and
  the moment's ``sin(phi)`` fall-off, taken along the previous iterate's gimbal angle), and
  at most the moment cap if one is set;
* the gimbal within its end stops: ``|phi - pi/2| = |int M / H_s dt| <= end stop``.

Method. The pile is linearized at the scenario's equilibrium (:mod:`gyro_env.control.linear`; the
states ``x, theta`` and their rates, the CMG as a moment source on the pile with its pitch
inertia: a gimbal whose rate is commanded puts ``H_s phidot`` on the pile and the drive
absorbs the gyroscopic reaction) and discretized at the control step (0.1 s, zero-order
hold, the loads sampled at the interval midpoints). The waves' generalized forces come from
the Morison model of :mod:`gyro_env.physics.hydro` on the same wave train as the environment's
episode. The moment history minimizes the sum of squared crane-wire angles over the whole
record, a quadratic programme in states, moments and gimbal angle
(:class:`gyro_env.control.linear.MomentQP`) solved by the stage-wise interior-point method of
:mod:`gyro_env.control.riccati_qp`. The drag depends on the pile's motion: the loads are
recomputed along the optimized trajectory and the programme solved again until the MPM
settles (a few iterations). The result is checked by re-simulating the moment history in
the nonlinear simulator: a rate-tracking gimbal torque (feedforward of the gyroscopic
reaction plus a rate loop) commands ``phidot = M / (H_s sin phi)``, and the simulator's own
rate limit and end stops apply.

:func:`gyro_env.control.linear.lq_reference` is the unconstrained problem's closed-form solution (a Riccati recursion
with the known disturbance), for the tests.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np
from gyro_env._util.jit import njit

from gyro_env.runs import statistics as stats
from gyro_env.defaults import CONTROL_DT_S, DT_S, ENV_COMPONENTS, ENV_MPM_SKIP_S, ENV_RAMP_S
from gyro_env.engine.config import EngineConfig, EpisodeSpec, episode_train
from gyro_env.physics.dynamics import CMGConfig, HALF_PI, P_HS, P_LCG, make_plant
from gyro_env.physics.hydro import HydroConfig, drag_damping, equivalent_drag, morison_loads
from gyro_env.control.linear import MNM, STATE_SCALE, MomentQP, pile_model
from gyro_env.params import SystemParams, check_number, scale_spin
from gyro_env.runs.simulation import wave_tables

__all__ = ["BoundResult", "clairvoyant_bound"]

@dataclass
class BoundResult:
    """A clairvoyant moment history and what it does.

    ``moment_kNm`` per control step; ``wire_linear_deg`` the linear prediction at the step
    times; ``mpm_linear_deg`` its MPM; ``resim`` the nonlinear re-simulation's series
    (``wire_angle_deg``, ``gimbal_angle_deg``, ``cmg_moment_kNm``, ``gripper_force_kN``,
    ``pile_angle_deg`` at the control steps) and ``mpm_resim_deg``; ``history`` the MPM
    after each drag iteration."""

    t: np.ndarray
    moment_kNm: np.ndarray
    gimbal_deg: np.ndarray
    wire_linear_deg: np.ndarray
    mpm_linear_deg: float
    resim: dict
    mpm_resim_deg: float
    history: list = field(default_factory=list)
    meta: dict = field(default_factory=dict)

    def mpm(self, name: str, skip_s: float | None = None) -> float:
        skip = self.meta["skip_s"] if skip_s is None else skip_s
        x = np.asarray(self.resim[name])[int(round(skip / self.meta["dt"])):]
        return stats.mpm(x, self.meta["dt"])


@njit(cache=True)
def _loads_along(xd, th, thd, lcg, tab_u, tab_a, rows, s_m, ci, cd, out):
    """Morison generalized loads at the given table rows for the trajectory's velocities."""
    for k in range(xd.shape[0]):
        qx, qt = morison_loads(xd[k], th[k], thd[k], lcg, tab_u[rows[k]], tab_a[rows[k]],
                               s_m, ci, cd)
        out[k, 0] = qx
        out[k, 1] = qt


def _qp(ad, bm, w, c, x0, g0, hs, dt, m_bound, stop, reg):
    """Solve the programme once; returns (moments MN m (N,), states (N+1, 4), gimbal (N+1,))."""
    n_x = ad.shape[0]
    N = w.shape[0]
    if not float(np.max(m_bound)) > 1e-12:     # no moment at all: the locked CMG's response
        x = np.zeros((N + 1, n_x))
        x[0] = x0
        for k in range(N):
            x[k + 1] = ad @ x[k] + w[k]
        return np.zeros(N), x, np.full(N + 1, g0)
    return MomentQP(ad, bm, c, N, hs, dt, reg).solve(x0, w, g0, m_bound, stop)


def _windows(ad, bm, w, c, hs, dt, m_bound, stop, reg, win, keep):
    """The programme over overlapping windows of ``win`` steps, keeping the first ``keep``
    of each (the rest is re-planned by the next window from the kept end state): one long
    lightly damped chain is beyond what the solver does well, and the optimum a few wave
    periods ahead barely depends on the far future."""
    N = w.shape[0]
    n_x = ad.shape[0]
    # scale the states to order one (x 1 m, theta 0.05 rad, rates 0.5 m/s, 0.01 rad/s):
    # the interior-point steps lose precision on the raw units
    S = np.diag(STATE_SCALE[:n_x])
    Si = np.diag(1.0 / STATE_SCALE[:n_x])
    ad, bm, w, c = Si @ ad @ S, Si @ bm, w @ Si.T, c @ S
    m = np.zeros(N)
    X = np.zeros((N + 1, n_x))
    g = np.zeros(N + 1)
    start = 0
    while start < N:
        end = min(start + win, N)
        g0 = float(np.clip(g[start], -stop * (1 - 1e-7), stop * (1 - 1e-7)))
        mw, Xw, gw = _qp(ad, bm, w[start:end], c, X[start], g0, hs, dt,
                         m_bound[start:end], stop, reg)
        n_keep = end - start if end == N else min(keep, end - start)
        m[start:start + n_keep] = mw[:n_keep]
        X[start:start + n_keep + 1] = Xw[:n_keep + 1]
        g[start:start + n_keep + 1] = gw[:n_keep + 1]
        start += n_keep
    return m, X * STATE_SCALE[:n_x], g


def resimulate(plant, train, moment_Nm: np.ndarray, *, control_dt: float, dt: float,
               n_components: int, ramp_s: float, hydro: HydroConfig) -> dict:
    """The moment history (one value per control step) re-simulated on the environment's
    engine with the nonlinear model: the gimbal torque tracks the rate ``M / (H_s sin phi)``
    (:func:`gyro_env.physics.dynamics.moment_tracking_torque`, updated every ``dt``). Returns the
    series at the control steps."""
    from gyro_env.engine.engine import CTRL_MOMENT, RUN_SERIES, Engine
    n_sub = int(round(control_dt / dt))
    eng = Engine.for_runs([plant], [train], dt=dt, n_sub=1, hydro=hydro,
                          n_components=n_components, ramp_s=ramp_s)
    n = moment_Nm.shape[0]
    rec, done = eng.run(n * n_sub, kind=[CTRL_MOMENT], moment_Nm=moment_Nm[None, :],
                        moment_every=n_sub, record_every=n_sub)
    if done[0] < n * n_sub:
        raise FloatingPointError(f"the re-simulation became non-finite at {done[0] * dt} s")
    return {name: rec[0, :, j].copy() for j, name in enumerate(RUN_SERIES)}


def clairvoyant_bound(*, hs: float, tp: float, seed: int, submergence_m: float = 15.0,
                      duration_s: float = 1800.0, params: SystemParams | None = None,
                      gravity_lever: str | None = None,
                      spin_momentum_scale: float = 1.0, rate_limit: float | None = None,
                      end_stop_deg: float = 60.0, moment_cap_Nm: float = math.inf,
                      n_components: int = ENV_COMPONENTS, ramp_s: float = ENV_RAMP_S,
                      control_dt: float = CONTROL_DT_S, dt: float = DT_S,
                      skip_s: float = ENV_MPM_SKIP_S, max_iterations: int = 8,
                      tol: float = 2e-3, reg: float = 1e-6, unconstrained: bool = False,
                      window_s: float = 300.0, keep_s: float = 200.0, relax: float = 0.5,
                      hydro: HydroConfig = HydroConfig()) -> BoundResult:
    """The clairvoyant optimal CMG moment for one sea state (see the module docstring).

    The wave train is the environment's for ``EpisodeSpec(hs, tp, seed, submergence_m)``
    (the same components, phases and ramp), so the bound can stand beside any controller
    evaluated on that episode. ``unconstrained=True`` drops the moment and travel limits.
    """
    for name, v in (("duration_s", duration_s), ("control_dt", control_dt), ("dt", dt)):
        check_number(name, v, finite=True)
    t_start = time.perf_counter()
    base = params or SystemParams()
    if gravity_lever is not None:
        base = dataclasses.replace(base, gravity_lever=gravity_lever)
    par = scale_spin(base, spin_momentum_scale, dt)
    cmg = CMGConfig(mode="active", rate_limit=rate_limit, end_stop_deg=end_stop_deg,
                    moment_cap_Nm=moment_cap_Nm)
    plant = make_plant(par, submergence_m=submergence_m, cmg=cmg)
    cfg = EngineConfig(params=par, cmg=cmg, hydro=hydro, dt=dt, n_sub=round(control_dt / dt),
                       n_components=n_components, ramp_s=ramp_s)
    train = episode_train(cfg, EpisodeSpec(hs, tp, seed, submergence_m))
    n_sub = cfg.n_sub
    N = int(round(duration_s / control_dt))
    eta, tab_u, tab_a, st = wave_tables(train, plant, N * n_sub, dt, hydro)
    hsm = plant.vector[P_HS]
    rate = plant.rate_limit
    stop = math.radians(end_stop_deg) if math.isfinite(end_stop_deg) else math.pi / 2
    lcg = plant.vector[P_LCG]
    # the drag's equivalent linear damping (Borgman: E|u_r| = sqrt(2/pi) sigma_u, with the
    # water's velocity spread at each strip) goes into the model, so that iterating the
    # loads along the trajectory only corrects it instead of removing the damping
    cj = equivalent_drag(st.drag_coef, tab_u[int(round(ramp_s / dt)) * 2:].std(axis=0))
    damping = drag_damping(cj, st.s_m - lcg)
    ad, bm, bq, c = pile_model(plant, control_dt, damping)
    rows_per_step = 2 * n_sub                           # table rows are every dt/2
    mid_rows = (np.arange(N) * rows_per_step + rows_per_step // 2).astype(np.int64)
    g = np.zeros(N + 1)
    X = np.zeros((N + 1, 4))
    history = []
    mpm_prev = math.inf
    loads = np.zeros((N, 2))
    stopped = None
    best = None
    for it in range(max_iterations):
        xm = 0.5 * (X[:-1] + X[1:])                     # the trajectory at the midpoints
        _loads_along(np.ascontiguousarray(xm[:, 2]), np.ascontiguousarray(xm[:, 1]),
                     np.ascontiguousarray(xm[:, 3]), lcg, tab_u, tab_a, mid_rows, st.s_m,
                     st.inertia_coef, st.drag_coef, loads)
        vel = xm[:, 2:]                                 # xdot, thetadot at the midpoints
        q_new = loads + vel @ damping.T                 # the model holds -D v: add it back
        q = q_new if it == 0 else relax * q_new + (1.0 - relax) * q
        w = q @ bq.T
        if unconstrained:
            m_bound = np.full(N, 1e6)
            stop_it = 1e6
        else:
            m_bound = hsm * rate * np.abs(np.sin(HALF_PI + 0.5 * (g[:-1] + g[1:]))) / MNM
            m_bound = np.minimum(m_bound, moment_cap_Nm / MNM)
            stop_it = stop
        try:
            m, X, g = _windows(ad, bm, w, c, hsm, control_dt, m_bound, stop_it, reg,
                               int(round(window_s / control_dt)), int(round(keep_s / control_dt)))
        except RuntimeError as exc:
            # the drag iteration can run away when the CMG adds almost no damping (tiny
            # limits: the response grows iterate by iterate until the programme breaks
            # down, reported infeasible though M = 0 is feasible); every iterate is a
            # feasible moment history, re-simulated below, so the last one is kept
            if best is None:
                raise
            stopped = f"iteration {it + 1}: {exc}; the previous iterate kept"
            break
        wire = np.degrees(X @ c)
        mpm_lin = stats.mpm(wire[int(round(skip_s / control_dt)):], control_dt)
        history.append(mpm_lin)
        best = (m, X, g, mpm_lin)
        if abs(mpm_lin - mpm_prev) <= tol * mpm_lin:
            break
        mpm_prev = mpm_lin
    m, X, g, mpm_lin = best
    series = resimulate(plant, train, m * MNM, control_dt=control_dt, dt=dt,
                        n_components=n_components, ramp_s=ramp_s, hydro=hydro)
    resim = {k: series[k] for k in ("wire_angle_deg", "gimbal_angle_deg", "cmg_moment_kNm",
                                    "gripper_force_kN", "pile_angle_deg")}
    k0 = int(round(skip_s / control_dt))
    mpm_resim = stats.mpm(resim["wire_angle_deg"][k0:], control_dt)
    meta = {"hs": hs, "tp": tp, "seed": seed, "submergence_m": submergence_m,
            "duration_s": duration_s, "dt": control_dt, "skip_s": skip_s,
            "iterations": len(history), "elapsed_s": time.perf_counter() - t_start,
            "stopped": stopped,
            "spin_momentum_scale": spin_momentum_scale, "rate_limit": rate,
            "end_stop_deg": end_stop_deg, "max_moment_kNm": hsm * rate * 1e-3}
    return BoundResult(np.arange(N + 1) * control_dt, m * MNM * 1e-3, np.degrees(g), wire,
                       mpm_lin, resim, mpm_resim, history, meta)

