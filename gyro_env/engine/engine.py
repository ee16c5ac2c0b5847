"""The compiled episode engine behind both forms of ``MonopileCMG-v1`` and ``-v0``.

One :class:`Engine` holds ``n`` episodes side by side in flat arrays (state, plant vector,
strips, wave phasors) and advances all of them by one control step in a single compiled
call; the single environment is an engine with ``n = 1``, the vector environment one with
``n = num_envs`` (``prange`` over the episodes from :data:`PARALLEL_FROM` on). Every
episode runs the same compiled arithmetic whichever form holds it, so a vector env and
``n`` single envs with the same seeds agree bit for bit.

What one control step does, in the order of :func:`_step_one`: the wave phasors are advanced
to the end of the step and the strip kinematics filled in at the RK4 stage times
(:mod:`gyro_env.sea.synthesis`); the clipped action times ``max_torque_Nm`` is held over
``n_sub`` RK4 steps of :func:`gyro_env.physics.dynamics.advance` (the limits applied inside); a
non-finite state is rolled back and terminates the episode; then :func:`_finish` evaluates
the outputs (:func:`gyro_env.physics.dynamics.outputs`), the observation
(:func:`gyro_env.engine.observation.observe`), the reward terms
``w_wire (wire / 2 deg)^2 + w_gripper (F_g / 5000 kN)^2 + w_rate (phidot / rate scale)^2 +
w_torque a^2`` and termination. The lowering's winch (:mod:`gyro_env.physics.lowering`) and the
reward baseline's PD shadow are handled by :class:`Engine` around that call; the seed policy
is :mod:`gyro_env.seeds`.
"""

from __future__ import annotations

import math

import numpy as np

from gyro_env.physics.hydro import HydroConfig, strips
from gyro_env.physics.lowering import winch_payout, winch_profile
from gyro_env.physics.plant3d import Model3DConfig
from gyro_env.engine.observation import GRIPPER_SCALE_N, OBS_BASE, PILE_ONLY, WIRE_SCALE_RAD, obs_names
from gyro_env.params import wire_length_for
from gyro_env.seeds import HELD_OUT_SEED_BASE, TRAINING_SEEDS
from gyro_env.sea.synthesis import ANCHOR_EVERY, anchor
from gyro_env.sea.prediction import SensorBank

__all__ = ["Engine", "EngineConfig", "ENGINE_CHECKS", "EpisodeSpec", "draw_episode",
           "check_reset_options", "check_lowering_to", "DEFAULT_LOWERING_TO_M",
           "REWARD_WEIGHT_MAX", "episode_train", "pd_action", "PARALLEL_FROM",
           "RESET_OPTIONS", "RESET_OPTIONS_3D", "DIRECTION_CHECKS", "RUN_SERIES",
           "CTRL_ZERO", "CTRL_PD", "CTRL_MOMENT",
           # re-exported from the modules they live in
           "OBS_BASE", "PILE_ONLY", "obs_names", "WIRE_SCALE_RAD", "GRIPPER_SCALE_N",
           "TRAINING_SEEDS", "HELD_OUT_SEED_BASE", "ANCHOR_EVERY", "winch_payout",
           "winch_profile"]

PUBLIC_ROWS = ("state", "k", "sub", "sea", "seed", "obs", "reward", "terms", "terminated", "outs",
               "eta")
PARALLEL_FROM = 64                      # prange pays from about this many episodes

# the 2-D model's compiled kernels live in gyro_env.engine.kernels2d (the 3-D model's in core3d)
from gyro_env.engine.kernels2d import CTRL_MOMENT, CTRL_PD, CTRL_ZERO, RUN_SERIES, pd_action  # noqa: E402
# the configuration and the episode draws live in gyro_env.engine.config; the models in
# gyro_env.engine.models (both re-exported: their 0.2.0 home was gyro_env.core)
from gyro_env.engine.models import REWARD_TERMS, Model, episode_directions, model_for  # noqa: F401, E402
from gyro_env.engine.config import (DEFAULT_LOWERING_TO_M, DIRECTION_CHECKS, ENGINE_CHECKS,  # noqa: F401, E402
    RESET_OPTIONS, RESET_OPTIONS_3D, REWARD_WEIGHT_MAX, SPREADING_S_MAX, EngineConfig, EpisodeSpec, check_lowering_to,
    check_reset_options, draw_episode, episode_train)


class Engine:
    """``n`` episodes of the environment in flat arrays, stepped by one compiled call.

    ``load(i, spec)`` starts episode ``i`` (static equilibrium at rest, waves ramping up);
    everything that can fail is computed before anything is changed, so a refused spec
    leaves the engine as it was. ``step(actions)`` advances the episodes marked ``active``;
    the results are left in ``obs``, ``reward``, ``terms`` (the four weighted reward terms),
    ``terminated``, ``outs`` (wire angle rad, gripper force N, tension N, CMG moment N m)
    and ``eta`` (elevation m, its rate m/s).

    ``cfg.reward_baseline = "pd"`` runs a shadow episode beside each one -- the same sea
    state and wave train, the PD of ``cfg.pd_gains`` at the controls -- and rewards the
    difference: ``reward = r(agent) - r(PD shadow)`` (the shadow's in ``baseline_reward``).
    The shadow does not depend on the agent's actions, so the optimal policy is unchanged,
    but the wave-driven part of the reward, the same in both, largely cancels: common
    random numbers, a variance reduction for learning a few per cent better than the PD.

    Lowering (``cfg.lowering_speed_m_s > 0``): the winch pays the wire out from
    ``cfg.lowering_delay_s`` into the episode to ``cfg.lowering_to_m`` (:func:`winch_payout`:
    a raised-cosine speed ramp with peak acceleration ``cfg.lowering_accel_m_s2`` at both
    ends). The unstretched
    wire length grows continuously inside the integrator (``P_L0DOT``); the hydrodynamic
    masses, the centre of the horizontal mass, the buoyancy and the Morison strips follow
    the nominal submergence in steps of ``cfg.lowering_update_m``, the state re-expressed
    about the new reference point so that the pile itself does not move.
    """

    def __init__(self, cfg: EngineConfig, n: int):
        self.cfg = cfg
        self.n = int(n)
        self._has_stops = math.isfinite(cfg.cmg.end_stop_deg)   # info's at_end_stop
        # with a PD reward baseline, rows n..2n-1 are the shadow episodes
        self.m = n = self.n * (2 if cfg.reward_baseline == "pd" else 1)
        ns = cfg.hydro.n_strips
        nc = cfg.n_components
        nh = len(cfg.preview_s)
        rows = 2 * cfg.n_sub + 1
        f8 = np.float64
        self.model = model = cfg.physics
        self._step_kernel = model.step_kernel          # looked up once (the hot path)
        self.parallel_from = PARALLEL_FROM
        # the model's state, plant vector, scratch, kinematics rows and outputs
        model.allocate(self, n, nc, ns, rows)
        # strips: zero coefficients stand for "no strip" (a shallower submergence than
        # n_strips needs none, and in air there are none)
        self.s_m = np.zeros((n, ns))
        self.ci = np.zeros((n, ns))
        self.cd = np.zeros((n, ns))
        self.pre = np.zeros((n, nc))
        self.pim = np.zeros((n, nc))
        self.rre = np.ones((n, nc))
        self.rim = np.zeros((n, nc))
        self.amp = np.zeros((n, nc))
        self.omega = np.zeros((n, nc))
        self.phase = np.zeros((n, nc))
        self.wk = np.zeros((n, 4, nc))
        self.pvr = np.zeros((n, nc, nh))
        self.pvi = np.zeros((n, nc, nh))
        self.cu = np.zeros((n, nc, ns))
        self.k = np.zeros(n, np.int64)
        self.sub = np.zeros(n)
        self.sub0 = np.zeros(n)
        # lowering per episode: target submergence, wire to pay out, cruise speed, ramp time
        self.low = np.zeros((n, 4))
        self.preview = np.asarray(cfg.preview_s, f8)
        self.weights = np.asarray(cfg.reward_weights, f8)
        self.scal = np.array([cfg.dt, cfg.max_torque_Nm, cfg.ramp_s, cfg.wire_limit_rad,
                              cfg.rate_scale, cfg.end_stop_rad])
        self.iscal = np.array([cfg.n_sub, cfg.gimbal_only_obs, cfg.wave_sensor], np.int64)
        self.obs = np.zeros((n, cfg.n_obs))
        self.reward = np.zeros(n)
        self.terms = np.zeros((n, 4))
        self.terminated = np.zeros(n, np.bool_)
        self.eta = np.zeros((n, 2))
        self.sea = np.zeros((n, 2))              # hs, tp per episode
        self.heading = np.zeros(n)               # the sea's heading (deg) and spreading
        self.spreading = np.full(n, np.nan)      # (NaN: long-crested) per episode, 3-D
        self.seed = np.zeros(n, np.int64)        # wave seed per episode (exact)
        self.trains = [None] * n
        self.plants = [None] * n
        self._all = np.ones(n, np.bool_)
        for name in PUBLIC_ROWS:                # full arrays for the kernels, views of the
            full = getattr(self, name)          # agent's episodes for everyone else
            setattr(self, "_" + name, full)
            setattr(self, name, full[: self.n])
        self._pd = cfg.pd_gains
        self.baseline_reward = np.zeros(self.n)
        # a radar's or buoys' predicted preview (gyro_env.sea.prediction), written over the
        # compiled code's exact preview entries after each step; the agent's rows only
        self.sensor = None
        self._preview_at = cfg.n_obs - len(cfg.preview_s)     # last, in either model
        self._n_preview = len(cfg.preview_s)
        self._preview_slice = slice(self._preview_at, self._preview_at + self._n_preview)
        self._zero_std = np.zeros(self._n_preview)
        self._rows = np.arange(self.n)
        if cfg.wave_prediction is not None and cfg.preview_s:
            self.sensor = SensorBank(cfg.wave_prediction, depth_m=cfg.params.water_depth_m,
                                     preview_s=cfg.preview_s, control_dt=cfg.control_dt,
                                     ramp_s=cfg.ramp_s, n=self.n, obs_start=self._preview_at)

    # -- episode set-up (Python; once per reset) ---------------------------------------
    def _hydro_rows(self, plant, train) -> dict:
        """Plant vector, strips and wave coefficients at the plant's submergence."""
        cfg = self.cfg
        st = strips(plant.scenario, cfg.hydro)
        m = st.s_m.size
        radius = plant.params.pile_diameter_m / 2.0 if cfg.hydro.diffraction else None
        depth = st.depth_m if m else np.zeros(0)
        _, wu, _, _ = train.coefficients(depth)
        gain, lag = train.diffraction(radius)
        w = train.omega
        wk = np.stack([w * gain * np.cos(lag), w * gain * np.sin(lag),
                       w * w * gain * np.cos(lag), w * w * gain * np.sin(lag)])
        return {"plant": plant, "m": m, "s_m": st.s_m, "ci": st.inertia_coef,
                "cd": st.drag_coef, "wk": wk, "wu": wu}

    def _commit_hydro(self, i: int, h: dict, sub: float) -> None:
        m = h["m"]
        self.pvec[i] = h["plant"].vector
        for name, key in (("s_m", "s_m"), ("ci", "ci"), ("cd", "cd")):
            arr = getattr(self, name)
            arr[i] = 0.0
            arr[i, :m] = h[key]
        self.wk[i] = h["wk"]
        self.cu[i] = 0.0
        self.cu[i, :, :m] = h["wu"]
        self._sub[i] = sub
        self.plants[i] = h["plant"]

    def _observe_row(self, i: int) -> None:
        self.model.observe_row(self, i)

    def set_state(self, i: int, state: np.ndarray) -> None:
        """Put episode ``i`` in ``state`` (its model's layout) at its current time and
        observe it there (a whole run from a displaced state)."""
        self._state[i] = state
        self._observe_row(i)

    def plant_at(self, submergence_m: float):
        """The configuration's plant at a submergence (the model's)."""
        return self.model.plant(submergence_m)

    def prepare(self, spec: EpisodeSpec, *, plant=None, train=None) -> dict:
        """Everything an episode on ``spec`` needs, computed without touching the engine
        (raises ``ValueError`` for a spec the model cannot take). ``plant`` and ``train``
        replace the ones the configuration would build (whole runs of other plants or
        wave trains on the same engine: :func:`gyro_env.runs.simulation.run`)."""
        cfg = self.cfg
        train = episode_train(cfg, spec) if train is None else train
        if train.omega.size != cfg.n_components:
            raise ValueError(f"the wave train has {train.omega.size} components; this engine "
                             f"holds {cfg.n_components}")
        if plant is None:
            plant = self.plant_at(spec.submergence_m)
        prep = {"spec": spec, "train": train, "hydro": self._hydro_rows(plant, train),
                "state": self.model.initial_state(self, plant)}
        self.model.prepare(spec, prep)
        target = cfg.lowering_to_m
        if cfg.lowering_speed_m_s > 0.0 and target < spec.submergence_m:
            raise ValueError(f"lowering_to_m={target:g} is shallower than this reset's "
                             f"submergence_m={spec.submergence_m:g}: the winch only pays out "
                             "(start no deeper than lowering_to_m)")
        if cfg.lowering_speed_m_s > 0.0 and target > spec.submergence_m:
            self.plant_at(target)                                         # reachable
            l_start, _ = wire_length_for(cfg.params, spec.submergence_m)
            l_end, _ = wire_length_for(cfg.params, target)
            v, ta = winch_profile(l_end - l_start, cfg.lowering_speed_m_s,
                                  cfg.lowering_accel_m_s2)
            prep["low"] = (target, l_end - l_start, v, ta)
        else:
            prep["low"] = (spec.submergence_m, 0.0, 0.0, 0.0)
        return prep

    def load(self, i: int, spec: EpisodeSpec, prep: dict | None = None) -> None:
        """Start episode ``i`` (and its PD shadow, with a reward baseline) on ``spec``."""
        prep = self.prepare(spec) if prep is None else prep
        self._load_row(i, prep)
        if self.m > self.n:
            self._load_row(self.n + i, prep)
            self.baseline_reward[i] = self._reward[self.n + i]
            self._reward[i] -= self._reward[self.n + i]

    def _load_row(self, i: int, prep: dict) -> None:
        cfg = self.cfg
        spec, train = prep["spec"], prep["train"]
        self.trains[i] = train
        self.model.load(self, i, prep)
        self.amp[i] = train.amplitude
        self.omega[i] = train.omega
        self.phase[i] = train.phase
        turn = cfg.control_dt * train.omega
        self.rre[i] = np.cos(turn)
        self.rim[i] = np.sin(turn)
        tau = self.preview
        self.pvr[i] = train.amplitude[:, None] * np.cos(np.outer(train.omega, tau))
        self.pvi[i] = train.amplitude[:, None] * np.sin(np.outer(train.omega, tau))
        self._k[i] = 0
        anchor(self.pre[i], self.pim[i], self.omega[i], self.phase[i], 0.0)
        self.sub0[i] = spec.submergence_m
        self.low[i] = prep["low"]
        self._state[i] = prep["state"]
        self._sea[i] = (spec.hs, spec.tp)
        self.heading[i] = spec.heading_deg
        self.spreading[i] = math.nan if spec.spreading_s is None else spec.spreading_s
        self._seed[i] = spec.wave_seed
        self._commit_hydro(i, prep["hydro"], spec.submergence_m)
        self._observe_row(i)
        if self.sensor is not None and i < self.n:   # up-wave along the mean heading
            self.sensor.load(i, train, spec.wave_seed, 0, self._obs,
                             directions=prep.get("directions"),
                             heading_rad=math.radians(spec.heading_deg),
                             spreading_s=spec.spreading_s)

    def _resubmerge(self, i: int, sub: float) -> None:
        """Move episode ``i``'s plant to the nominal submergence ``sub`` during a lowering,
        keeping the pile where it is (the state re-expressed about the new reference point)
        and the wire's unstretched length and pay-out rate as integrated."""
        plant = self.plant_at(sub)
        self.model.resubmerge(self, i, plant, self._hydro_rows(plant, self.trains[i]), sub)

    @property
    def _flat(self) -> tuple:
        """The records' arrays in one flat tuple (built once: the arrays only change in
        place) for the step kernels' entry points."""
        flat = self.__dict__.get("_flat_cache")
        if flat is None:
            flat = self.__dict__["_flat_cache"] = tuple(a for r in self._records() for a in r)
        return flat

    def _records(self) -> tuple:
        """The arrays as the model's kernels take them: (body, sea, setup, out), all rows
        (:meth:`gyro_env.engine.models.Model.records`)."""
        return self.model.records(self)

    # -- stepping -----------------------------------------------------------------------
    def step(self, actions: np.ndarray, active: np.ndarray | None = None) -> None:
        """Advance the episodes marked ``active`` (all by default) by one control step;
        ``actions``: one per episode (2-D) or ``(n, n_cmg)`` (3-D), as fractions of
        ``max_torque_Nm`` (clipped to [-1, 1] inside)."""
        n = self.n
        act_mask = self._all if active is None else np.asarray(active, np.bool_)
        lowering = self.cfg.lowering_speed_m_s > 0.0
        act, act_mask, kernel = self._step_kernel(self, actions, act_mask, active)
        if lowering:
            self._winch(act_mask)
        kernel(act_mask, act, *self._flat)
        if lowering:
            self._follow(act_mask)
        if self.sensor is not None:
            self.sensor.update(self._rows if active is None else np.flatnonzero(act_mask[:n]),
                               self._k, self._obs)
        if self.m > n:
            self.baseline_reward[:] = self._reward[n:]
            self._reward[:n] -= self._reward[n:]

    def run(self, n_steps: int, *, kind: np.ndarray, kp: np.ndarray | None = None,
            kd: np.ndarray | None = None, moment_Nm: np.ndarray | None = None,
            moment_every: int = 1, record_every: int = 1, states: bool = False) -> tuple:
        """Every loaded episode for ``n_steps`` control steps in one compiled call, each with
        its controller inside the loop (``kind`` ``CTRL_ZERO``/``CTRL_PD`` per episode, PD
        gains ``kp``, ``kd``; ``CTRL_MOMENT``: the moment history ``moment_Nm`` (n, m), one
        value per ``moment_every`` steps, 2-D only), in parallel over the episodes. Returns
        the records ``(n, n_rec, len(RUN_SERIES))`` (3-D: :data:`gyro_env.engine.kernels3d.SERIES_3D`,
        the PD per ring with ``kp``, ``kd`` of shape ``(n, n_cmg)`` or ``(n,)``), the steps
        each episode completed and, with ``states`` (3-D), the states ``(n, n_rec, 2 nq)``."""
        if self.m != self.n or self.cfg.lowering_speed_m_s > 0.0 \
                or math.isfinite(self.cfg.wire_limit_rad):
            raise ValueError("whole runs take no reward baseline, no lowering and no wire "
                             "limit (wire_limit_rad=inf)")
        n_rec = n_steps // record_every + 1
        if moment_Nm is not None and "moment_runs" not in self.model.capabilities:
            raise ValueError(f"the {self.model.name} model's whole runs take no moment "
                             "history (CTRL_MOMENT)")
        return self.model.run(self, n_steps, n_rec, kind, kp, kd, moment_Nm, moment_every,
                              record_every, states)

    @classmethod
    def for_runs(cls, plants: list, trains: list, *, dt: float, n_sub: int,
                 hydro: HydroConfig, n_components: int, ramp_s: float) -> "Engine":
        """An engine for whole runs (:meth:`run`), episode ``i`` loaded with ``plants[i]`` and
        ``trains[i]``: torques pass through unscaled (``max_torque_Nm`` 1e15: the action is
        the torque over it, never clipped), no wire limit, no reward."""
        cfg = EngineConfig(params=plants[0].params, cmg=plants[0].cmg, hydro=hydro, dt=dt,
                           n_sub=n_sub, max_torque_Nm=1e15, wire_limit_rad=math.inf,
                           n_components=n_components, ramp_s=ramp_s,
                           reward_weights=(0.0, 0.0, 0.0, 0.0))
        eng = cls(cfg, len(plants))
        for i, (plant, train) in enumerate(zip(plants, trains)):
            spec = EpisodeSpec(0.0, 0.0, 0, plant.scenario.submergence_m)
            eng.load(i, spec, eng.prepare(spec, plant=plant, train=train))
        return eng

    @classmethod
    def for_runs3d(cls, plants: list, trains: list, directions: list, *, dt: float,
                   n_sub: int, hydro: HydroConfig, n_components: int, ramp_s: float
                   ) -> "Engine":
        """:meth:`for_runs` for 3-D plants (:class:`gyro_env.physics.model3d.Plant3D`, all with as
        many rings), episode ``i`` with ``trains[i]`` and one direction per component
        ``directions[i]``. The plants bring their own mode, limits and yaw restraint."""
        n_cmg = {p.n_cmg for p in plants}
        if len(n_cmg) != 1:
            raise ValueError("3-D whole runs in one engine need plants with as many rings")
        config = "single" if n_cmg.pop() == 1 else "scissored"      # sizes the arrays
        cfg = EngineConfig(params=plants[0].params, hydro=hydro, dt=dt, n_sub=n_sub,
                           max_torque_Nm=1e15, wire_limit_rad=math.inf,
                           n_components=n_components, ramp_s=ramp_s,
                           reward_weights=(0.0, 0.0, 0.0, 0.0),
                           model3d=Model3DConfig(configuration=config))
        eng = cls(cfg, len(plants))
        for i, (plant, train, d) in enumerate(zip(plants, trains, directions)):
            d = np.asarray(d, np.float64)
            if d.shape != train.omega.shape:
                raise ValueError(f"one direction per component: {train.omega.size}, got "
                                 f"{d.shape}")
            spec = EpisodeSpec(0.0, 0.0, 0, plant.scenario.submergence_m)
            prep = eng.prepare(spec, plant=plant, train=train)
            prep["directions"] = d
            eng.load(i, spec, prep)
        return eng

    def _winch(self, mask: np.ndarray) -> None:
        """The pay-out rate over the coming step (exact wire length at the step's end)."""
        h = self.cfg.control_dt
        t = self._k * h - self.cfg.lowering_delay_s
        d, v, ta = self.low[:, 1], self.low[:, 2], self.low[:, 3]
        rate = (winch_payout(t + h, d, v, ta) - winch_payout(t, d, v, ta)) / h
        self.pvec[:, self.model.p_l0dot] = np.where(mask, rate, 0.0)

    def _follow(self, mask: np.ndarray) -> None:
        """Plants follow the nominal submergence in steps of ``lowering_update_m``."""
        cfg = self.cfg
        h = cfg.control_dt
        d, v, ta = self.low[:, 1], self.low[:, 2], self.low[:, 3]
        frac = np.divide(winch_payout(self._k * h - cfg.lowering_delay_s, d, v, ta), d,
                         out=np.zeros(self.m), where=d > 0)
        nominal = self.sub0 + frac * (self.low[:, 0] - self.sub0)
        due = mask & (d > 0) & ((np.abs(nominal - self._sub) >= cfg.lowering_update_m)
                                | ((frac >= 1.0) & (self._sub != self.low[:, 0])))
        for i in np.flatnonzero(due):
            self._resubmerge(int(i), float(nominal[i]))
            self._observe_row(int(i))        # the outputs at the new reference point

    def __getstate__(self):
        d = self.__dict__.copy()
        d.pop("_flat_cache", None)
        for name in PUBLIC_ROWS:                # views do not survive pickling: rebuild
            d.pop(name, None)
        return d

    def __setstate__(self, d):
        self.__dict__.update(d)
        for name in PUBLIC_ROWS:
            setattr(self, name, getattr(self, "_" + name)[: self.n])

    def time_s(self, i: int) -> float:
        return float(self.k[i]) * self.cfg.control_dt

    def info(self, i: int) -> dict:
        """The single environment's ``info`` for episode ``i`` (plain Python numbers; the
        model's table, :meth:`gyro_env.engine.models.Model.info_one`)."""
        return self.model.info_one(self, i)

    def termination_reason(self, i: int) -> str | None:
        """Why episode ``i`` terminated: ``"wire_angle_limit"`` (the wire passed the env's
        limit) or ``"diverged"`` (the state stopped being finite: the integration is unstable
        at this step for the model's stiffness, e.g. an extreme spring; the last finite state
        is kept); ``None`` while it runs."""
        if not self.terminated[i]:
            return None
        wire = self.outs[i, self.model.wire_out]      # where the model's kernel has it
        return "wire_angle_limit" if abs(wire) > self.cfg.wire_limit_rad else "diverged"

    def _preview_info(self, i: int) -> dict:
        """Episode ``i``'s ``preview_elevation_m`` and ``preview_std_m`` (copies)."""
        sensor = self.sensor
        if sensor is None:
            return {"preview_elevation_m": self.obs[i, self._preview_slice].copy(),
                    "preview_std_m": self._zero_std.copy()}
        return {"preview_elevation_m": sensor.preview[i].copy(),
                "preview_std_m": sensor.std[i].copy()}

    def preview_elevation(self) -> np.ndarray:
        """The preview entries of every episode's observation (m, float64): the wave
        elevation at the pile ``tau`` s ahead per horizon, exact or predicted by the
        sensor; (n, n_horizons)."""
        if self.sensor is not None:
            return self.sensor.preview
        return self.obs[:, self._preview_slice]

    def preview_std(self) -> np.ndarray:
        """The stated standard deviation of each preview entry's error (m; zero for the
        exact preview); (n, n_horizons)."""
        if self.sensor is not None:
            return self.sensor.std
        return np.zeros((self.n, len(self.cfg.preview_s)))

    def info_arrays(self) -> dict:
        """Per-episode arrays of the main ``info`` quantities (the vector env's ``info``;
        the model's table, :meth:`gyro_env.engine.models.Model.info_arrays`)."""
        return self.model.info_arrays(self)
