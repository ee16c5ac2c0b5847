"""Model-based gimbal controllers on the linear pile model: optimal state feedback (LQR) and
a preview model-predictive controller with the agent's wave information.

Both command the *moment on the pile* and turn it into a gimbal torque with the same rate
loop as the clairvoyant bound's re-simulation (:func:`gyro_env.physics.dynamics.moment_tracking_torque`):
so the three differ only in what they know and how they plan.

* :class:`StateFeedback` -- ``M = -K (x, theta, xdot, thetadot, gimbal offset)`` from a
  discrete LQR on the locked pile model with the drag's equivalent damping (wire angle
  squared against a gimbal-centring term and the moment), gains scheduled by submergence,
  the moment clipped to what the CMG can give (``H_s x rate limit x |sin phi|``).
* :class:`PreviewMPC` -- every ``replan_s`` the CMG-moment programme of the bound
  (:class:`gyro_env.control.linear.MomentQP`: the moment and end-stop limits, a receding horizon)
  with the wave loads over the horizon forecast from the sensor readings the agent observes
  (:class:`gyro_env.sea.forecast.LoadForecast`: the conditional mean given the elevation, its
  rate and the preview; beyond the preview the loads relax to zero as the waves'
  correlation does). Without a wave sensor the forecast is zero: a constrained LQR. With a
  radar or buoys (``wave_sensor="radar"``/``"buoy"``) the preview entries are predictions:
  the forecast conditions on them with their errors (their transfer from the sea and the
  errors' covariance, :meth:`gyro_env.sea.prediction.Prediction.preview_model`), not on
  the truth; it counts the steps from :meth:`start_episodes` to know how old the last
  frame is.

What they are told. The pile's state comes from the observation (as the agent's does); the
submergence from the observation too; the sea state's spectrum (Hs, Tp) -- which an
operator has from the wave forecast -- at the start of each episode, through
:meth:`start_episodes` (called by :func:`gyro_env.agents.episodes.rollout` and
``run_episode``). The agent is not told Hs and Tp; it sees them only through its sensor.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from gyro_env.engine.config import EngineConfig
from gyro_env.physics.dynamics import HALF_PI, P_HS, equilibrium_state, make_plant, moment_tracking_torque

from gyro_env.agents.baselines.controllers import Controller, _config

__all__ = ["MomentController", "StateFeedback", "PreviewMPC", "DEPTH_STEP_M", "TUNED"]

DEPTH_STEP_M = 1.0            # models are rebuilt per metre of submergence (lowering)
#: The cost weights, tuned on the validation sea states (never the test seeds) by
#: :func:`gyro_env.agents.studies.fair_benchmark.tune_weights` (``monopile-cmg fair-benchmark --tune``):
#: the MPC's optimum is flat (reg 0.001-0.003, centring 0.1-0.5 within 0.2 %).
TUNED = {"lqr": {"reg": 0.3, "centring": 0.3}, "mpc": {"reg": 0.003, "centring": 0.1}}
_NOMINAL_SEA = (2.0, 6.5)     # (Hs, Tp) when no sea state was given


@dataclass
class _Model:
    plant: object
    s_eq: np.ndarray
    hs_Nms: float
    ad: np.ndarray
    bm: np.ndarray
    bq: np.ndarray
    c: np.ndarray


class MomentController(Controller):
    """Base of the controllers that command the CMG's moment on the pile: the state from
    the observation, per-submergence linear models, the moment's limits and the torque."""

    name = "moment"

    def __init__(self, env, *, model_dt: float):
        cfg = _config(env)
        if cfg.gimbal_only_obs:
            raise ValueError(f"{type(self).__name__} needs the pile's state: an env without "
                             "gimbal_only_obs")
        self.cfg: EngineConfig = cfg
        self.layout = cfg.obs_layout                 # the observation, read by name
        self.model_dt = float(model_dt)
        self._models: dict = {}
        self.seas: list[tuple[float, float]] | None = None
        self.solve_times: list[float] = []

    # -- what the controller is told at the start of each episode ---------------------------
    def start_episodes(self, info: dict) -> None:
        """Take the sea state of each (sub-)episode from a reset's ``info``."""
        hs = np.atleast_1d(info["hs_m"]).astype(float)
        tp = np.atleast_1d(info["tp_s"]).astype(float)
        self.seas = list(zip(hs.tolist(), tp.tolist()))
        self._reset_plans(len(self.seas))

    def _reset_plans(self, n: int) -> None:
        pass

    def sea(self, i: int) -> tuple[float, float]:
        return self.seas[i] if self.seas is not None and i < len(self.seas) else _NOMINAL_SEA

    # -- models ------------------------------------------------------------------------------
    def model(self, submergence_m: float, sea: tuple[float, float]) -> _Model:
        """The discrete locked-pile model at the nearest model depth, with the drag's
        equivalent damping for the sea state (cached)."""
        from gyro_env.control.linear import pile_model
        from gyro_env.sea.forecast import velocity_std
        from gyro_env.physics.hydro import drag_damping, equivalent_drag, strips
        depth = round(submergence_m / DEPTH_STEP_M) * DEPTH_STEP_M
        key = (depth, round(sea[0], 2), round(sea[1], 2))
        m = self._models.get(key)
        if m is None:
            cfg = self.cfg
            plant = make_plant(cfg.params, submergence_m=depth, cmg=cfg.cmg)
            st = strips(plant.scenario, cfg.hydro)
            damping = None
            if st.s_m.size:
                sig = velocity_std(sea[0], sea[1], st.depth_m, cfg.params.water_depth_m,
                                   cfg.wave_spectrum)
                damping = drag_damping(equivalent_drag(st.drag_coef, sig),
                                       st.s_m - plant.scenario.cg_from_top_m)
            ad, bm, bq, c = pile_model(plant, self.model_dt, damping)
            m = _Model(plant, equilibrium_state(plant), float(plant.vector[P_HS]), ad, bm, bq, c)
            self._models[key] = m
        return m

    # -- observation -> state, moment -> action -----------------------------------------------
    def pile_state(self, o: np.ndarray, m: _Model) -> np.ndarray:
        """``(x, theta, xdot, thetadot)`` relative to equilibrium from one observation."""
        d = self.layout.decode
        return np.array([d(o, "x") - m.s_eq[0], d(o, "pile_angle") - m.s_eq[2],
                         d(o, "xdot"), d(o, "pile_rate")])

    def gimbal(self, o: np.ndarray) -> tuple[float, float]:
        """Gimbal offset from pi/2 (rad) and rate (rad/s)."""
        return (float(self.layout.decode(o, "gimbal_offset")),
                float(self.layout.decode(o, "gimbal_rate")))

    def moment_bound_Nm(self, m: _Model, offset: float) -> float:
        cmg = self.cfg.cmg
        rate = self.cfg.rate_limit
        b = m.hs_Nms * (rate if math.isfinite(rate) else 10.0) * abs(math.sin(HALF_PI + offset))
        return min(b, cmg.moment_cap_Nm)

    def torque_action(self, o: np.ndarray, m: _Model, moment_Nm: float) -> float:
        """The env action that makes the CMG put ``moment_Nm`` on the pile."""
        s = m.s_eq.copy()
        off, rate = self.gimbal(o)
        s[3] = HALF_PI + off
        s[6] = self.layout.decode(o, "pile_rate")
        s[7] = rate
        tq = moment_tracking_torque(s, m.plant.vector, moment_Nm, self.cfg.control_dt)
        return float(np.clip(tq / self.cfg.max_torque_Nm, -1.0, 1.0))

    def submergence(self, o: np.ndarray) -> float:
        return float(self.layout.decode(o, "submergence"))


class StateFeedback(MomentController):
    """Discrete LQR on ``(x, theta, xdot, thetadot, gimbal offset)`` with the moment (MN m)
    as input: cost ``DEG2 (C x)^2 + centring g^2 + reg M^2`` per step; the moment clipped to
    the CMG's; gains per submergence and sea state (the drag's damping)."""

    name = "LQR"

    def __init__(self, env, *, reg: float = TUNED["lqr"]["reg"],
                 centring: float = TUNED["lqr"]["centring"], name: str = "LQR"):
        super().__init__(env, model_dt=_config(env).control_dt)
        self.reg, self.centring, self.name = float(reg), float(centring), name
        self._gains: dict = {}

    def gain(self, m: _Model) -> np.ndarray:
        k = self._gains.get(id(m))
        if k is None:
            import control

            from gyro_env.control.linear import DEG2, MNM
            a = np.zeros((5, 5))
            a[:4, :4] = m.ad
            a[4, 4] = 1.0
            b = np.zeros((5, 1))
            b[:4] = m.bm
            b[4, 0] = self.model_dt * MNM / m.hs_Nms
            q = np.zeros((5, 5))
            q[:4, :4] = DEG2 * np.outer(m.c, m.c)
            q[4, 4] = self.centring
            k, _, _ = control.dlqr(a, b, q, np.array([[self.reg]]))
            k = np.asarray(k)[0] * MNM                       # N m per unit state
            self._gains[id(m)] = k
        return k

    def action(self, obs: np.ndarray) -> np.ndarray:
        out = np.zeros(obs.shape[0])
        for i, o in enumerate(obs):
            m = self.model(self.submergence(o), self.sea(i))
            off, _ = self.gimbal(o)
            x = np.r_[self.pile_state(o, m), off]
            bound = self.moment_bound_Nm(m, off)
            out[i] = self.torque_action(o, m, float(np.clip(-self.gain(m) @ x, -bound, bound)))
        return out


class PreviewMPC(MomentController):
    """Receding-horizon CMG-moment programme with the loads forecast from the wave sensor.

    ``horizon_s`` (default: the longest preview + 12 s, at least 20 s) at ``model_dt``
    steps (0.2 s); re-planned every ``replan_s`` (0.5 s), the plan's moments applied in
    between. ``reg`` weighs the moment (MN m)^2 against the wire angle (deg)^2 per step,
    ``centring`` the gimbal offset (rad)^2: without it a receding horizon parks the gimbal
    at an end stop, where it has no moment left for the next wave group. The programme's
    solve times are kept in ``solve_times`` (s), the programmes the solver could not solve
    (the CMG then held still until the next) in ``failures``; ``solver`` picks the QP solver
    (:class:`gyro_env.control.linear.MomentQP`: the stage-wise ``"riccati"`` by default, or
    ``"clarabel"``)."""

    name = "MPC"

    def __init__(self, env, *, horizon_s: float | None = None, model_dt: float = 0.2,
                 replan_s: float = 0.5, reg: float = TUNED["mpc"]["reg"],
                 centring: float = TUNED["mpc"]["centring"], name: str | None = None,
                 solver: str = "riccati"):
        super().__init__(env, model_dt=model_dt)
        from gyro_env.control.linear import MomentQP
        from gyro_env.params import check_choice
        check_choice("solver", solver, MomentQP.SOLVERS)
        self.solver = solver
        cfg = self.cfg
        self.preview_s = tuple(cfg.preview_s)
        self.wave_sensor = bool(cfg.wave_sensor)
        # a radar's or buoys' predicted preview: the forecast conditions on the predictions
        # with their errors (gyro_env.sea.prediction), per sub-step of the scan interval
        self.predictor = None
        if cfg.wave_prediction is not None and self.preview_s:
            from gyro_env.sea.prediction import WavePredictor
            self.predictor = WavePredictor(cfg.wave_prediction,
                                           depth_m=cfg.params.water_depth_m,
                                           preview_s=self.preview_s, step_s=cfg.control_dt)
        longest = max(self.preview_s) if self.preview_s else 0.0
        self.horizon_s = float(horizon_s) if horizon_s is not None else max(20.0, longest + 12.0)
        self.N = int(math.ceil(self.horizon_s / model_dt))
        self.replan_steps = max(1, int(round(replan_s / cfg.control_dt)))
        self.reg, self.centring = float(reg), float(centring)
        if name is None:
            info = "no sensor" if not self.wave_sensor else f"preview {longest:g} s"
            if self.predictor is not None:
                info += f", {cfg.wave_prediction.kind}"
            name = f"MPC ({info})"
        self.name = name
        self._qps: dict = {}
        self._forecasts: dict = {}
        self.failures = 0
        self._plans: list = []
        self._age: np.ndarray = np.zeros(0, int)
        self._steps: np.ndarray = np.zeros(0, int)

    def _reset_plans(self, n: int) -> None:
        self._plans = [None] * n
        self._age = np.zeros(n, int)
        self._steps = np.zeros(n, int)       # steps since the episode started (the scans)

    def _qp(self, m: _Model):
        qp = self._qps.get(id(m))
        if qp is None:
            from gyro_env.control.linear import STATE_SCALE, MomentQP
            S = np.diag(STATE_SCALE)
            Si = np.diag(1.0 / STATE_SCALE)
            qp = (MomentQP(Si @ m.ad @ S, Si @ m.bm, m.c @ S, self.N, m.hs_Nms, self.model_dt,
                           self.reg, self.centring, solver=self.solver), Si)
            self._qps[id(m)] = qp
        return qp

    def _forecast(self, m: _Model, sea: tuple[float, float], sub_step: int = 0):
        """The load forecast for a model (depth and sea state); with a radar or buoys, per
        sub-step of the frame interval (the predictions' data are that much older)."""
        j = sub_step % self.predictor.n_sub if self.predictor is not None else 0
        key = (id(m), j)                             # a model is per depth and sea state
        f = self._forecasts.get(key)
        if f is None:
            from gyro_env.sea.forecast import LoadForecast
            model = None
            if self.predictor is not None:
                model = self.predictor.solve(sea[0], sea[1], spectrum=self.cfg.wave_spectrum
                                             ).preview_model(j)
            f = LoadForecast.build(m.plant, hs=sea[0], tp=sea[1],
                                   times_s=(np.arange(self.N) + 0.5) * self.model_dt,
                                   preview_s=self.preview_s, wave_sensor=self.wave_sensor,
                                   hydro=self.cfg.hydro, preview_model=model,
                                   spectrum=self.cfg.wave_spectrum)
            self._forecasts[key] = f
        return f

    def readings(self, o: np.ndarray) -> np.ndarray:
        """The wave sensor's readings in the observation (m, m/s)."""
        if not self.wave_sensor:
            return np.zeros(0)
        j = self.layout.index("wave_elevation")          # then its rate and the preview (m)
        return np.asarray(o[j:j + 2 + len(self.preview_s)], float)

    def plan(self, o: np.ndarray, sea: tuple[float, float], step: int = 0):
        """The moment plan (N m per model step) from one observation, ``step`` control
        steps into the episode (a radar's or buoys' frames are taken every ``n_sub`` steps
        from the episode's start)."""
        from gyro_env.control.linear import MNM
        m = self.model(self.submergence(o), sea)
        qp, Si = self._qp(m)
        f = self._forecast(m, sea, step)
        q = f.predict(self.readings(o)) if self.wave_sensor else np.zeros((self.N, 2))
        w = (q @ m.bq.T) @ Si.T
        off, _ = self.gimbal(o)
        bound = self.moment_bound_Nm(m, off) / MNM
        stop = self.cfg.end_stop_rad * (1.0 - 1e-3)
        g0 = float(np.clip(off, -stop, stop))
        t0 = time.perf_counter()
        try:
            mom, _, _ = qp.solve(Si @ self.pile_state(o, m), w, g0, np.full(self.N, bound), stop)
        except RuntimeError:                       # keep the CMG still rather than fail,
            mom = np.zeros(self.N)                 # and count it (reported with the timing)
            self.failures += 1
        self.solve_times.append(time.perf_counter() - t0)
        return m, mom * MNM

    def action(self, obs: np.ndarray) -> np.ndarray:
        n = obs.shape[0]
        if len(self._plans) != n:
            self._reset_plans(n)
        out = np.zeros(n)
        for i, o in enumerate(obs):
            if self._plans[i] is None or self._age[i] >= self.replan_steps:
                self._plans[i] = self.plan(o, self.sea(i), int(self._steps[i]))
                self._age[i] = 0
            self._steps[i] += 1
            m, mom = self._plans[i]
            k = min(int(self._age[i] * self.cfg.control_dt / self.model_dt + 1e-9), self.N - 1)
            off, _ = self.gimbal(o)
            bound = self.moment_bound_Nm(m, off)
            out[i] = self.torque_action(o, m, float(np.clip(mom[k], -bound, bound)))
            self._age[i] += 1
        return out
