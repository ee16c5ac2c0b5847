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

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gyro_env.defaults import CONTROL_DT_S, DT_S, ENV_COMPONENTS, ENV_RAMP_S, MAX_TORQUE_NM
from gyro_env.physics.dynamics import CMGConfig
from gyro_env.physics.hydro import HydroConfig, strips
from gyro_env.physics.lowering import winch_payout, winch_profile
from gyro_env.physics.model3d import Model3DConfig
from gyro_env.engine.observation import (GRIPPER_SCALE_N, OBS_BASE, PILE_ONLY, WIRE_SCALE_RAD, ObsLayout,
    obs_layout, obs_names)
from gyro_env.engine import kernels3d as core3d  # noqa: F401  (the 3-D kernels: gyro_env.engine.models uses them)
from gyro_env.engine.models import REWARD_TERMS, Model, episode_directions, model_for  # noqa: F401
from gyro_env.params import (SystemParams, check_bool, check_choice, check_fields, check_instance, check_int,
    check_nonnegative, check_number, check_numbers, check_positive, check_seed, check_sequence, depth_note,
    max_submergence_m, optional, wire_length_for)
from gyro_env.seeds import HELD_OUT_SEED_BASE, TRAINING_SEEDS
from gyro_env.sea.synthesis import ANCHOR_EVERY, anchor
from gyro_env.sea.spectra import Spectrum, spectrum as get_spectrum
from gyro_env.sea.waves import irregular_waves, spreading_directions, tp_range
from gyro_env.sea.prediction import BuoyConfig, RadarConfig, SensorBank, WavePredictor

__all__ = ["Engine", "EngineConfig", "ENGINE_CHECKS", "EpisodeSpec", "draw_episode",
           "check_reset_options", "check_lowering_to", "DEFAULT_LOWERING_TO_M",
           "REWARD_WEIGHT_MAX", "episode_train", "pd_action", "PARALLEL_FROM",
           "RESET_OPTIONS", "RUN_SERIES",
           "CTRL_ZERO", "CTRL_PD", "CTRL_MOMENT",
           # re-exported from the modules they live in
           "OBS_BASE", "PILE_ONLY", "obs_names", "WIRE_SCALE_RAD", "GRIPPER_SCALE_N",
           "TRAINING_SEEDS", "HELD_OUT_SEED_BASE", "ANCHOR_EVERY", "winch_payout",
           "winch_profile"]

PUBLIC_ROWS = ("state", "k", "sub", "sea", "seed", "obs", "reward", "terms", "terminated", "outs",
               "eta")
PARALLEL_FROM = 64                      # prange pays from about this many episodes
RESET_OPTIONS = ("hs", "tp", "wave_seed", "submergence_m")


@dataclass(frozen=True)
class EpisodeSpec:
    """What a reset draws: sea state, wave seed and (initial) submergence; for the 3-D model
    also the sea's mean heading (deg from the gripper's axis ``x``) and its cos-2s
    spreading exponent (``None``: long-crested)."""

    hs: float
    tp: float
    wave_seed: int
    submergence_m: float
    heading_deg: float = 0.0
    spreading_s: float | None = None


def _range(name: str, v, lo: float, hi: float, what: str = "") -> tuple[float, float]:
    a, b = check_sequence(name, v, length=2, what=" (low, high)")
    if not (math.isfinite(a) and math.isfinite(b) and lo <= a <= b <= hi):
        raise ValueError(f"{name} must satisfy {lo:g} <= low <= high <= {hi:g}{what}; "
                         f"got {v!r}")
    return a, b


#: the largest cos-2s exponent: the spreading is sampled on a grid of 2 pi / 20000, which
#: resolves a spread of ~2 / sqrt(s) rad up to about this (beyond it every direction is the
#: grid's nearest to the heading; at 1e308 the spreading's normalization is NaN)
SPREADING_S_MAX = 1e6
#: the sea's direction (3-D): its checks, for the env's arguments, reset options and Sea3D
DIRECTION_CHECKS = {
    "heading_deg": functools.partial(check_number, low=-360.0, strict=False, high=360.0,
                                     finite=True, what=" (deg from the gripper's axis x)"),
    "spreading_s": optional(functools.partial(
        check_number, high=SPREADING_S_MAX,
        what=" (the cos-2s exponent; None: long-crested)"))}
RESET_OPTIONS_3D = RESET_OPTIONS + tuple(DIRECTION_CHECKS)


def check_reset_options(options, known: tuple = RESET_OPTIONS) -> dict:
    """The reset ``options`` checked for kind: a mapping with keys from ``known``
    (:data:`RESET_OPTIONS`, or :data:`RESET_OPTIONS_3D`), ``hs``/``tp``/``submergence_m``
    finite real numbers, ``wave_seed`` an integer in ``[0, 2^63)`` (ranges are checked by
    :func:`draw_episode`), ``heading_deg`` and ``spreading_s`` by :data:`DIRECTION_CHECKS`."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise TypeError(f"options must be a dict such as {{'hs': 2.0, 'tp': 7.5}}; "
                        f"got {options!r}")
    unknown = set(options) - set(known)
    if unknown:
        raise ValueError(f"unknown reset options {sorted(map(str, unknown))}; "
                         f"known: {list(known)}")
    out = {}
    for key, value in options.items():
        if key == "wave_seed":
            out[key] = check_seed("reset option wave_seed", value)
        elif key in DIRECTION_CHECKS:
            out[key] = DIRECTION_CHECKS[key](f"reset option {key}", value)
        else:
            if isinstance(value, (bool, np.bool_)) or not isinstance(
                    value, (int, float, np.integer, np.floating)):
                raise TypeError(f"reset option {key} must be a real number; got {value!r}")
            out[key] = check_number(f"reset option {key}", value, low=-math.inf,
                                    finite=True)
    return out


def draw_episode(rng: np.random.Generator, hs_range: tuple[float, float],
                 submergence_range: tuple[float, float], options: dict | None = None,
                 seed_range: tuple[int, int] = TRAINING_SEEDS,
                 max_submergence: float = math.inf,
                 directional: tuple | None = None) -> EpisodeSpec:
    """Draw Hs, Tp (uniform in the DNV range for that Hs), a wave seed (from ``seed_range``,
    by default ``[0, 2^30)``: the seeds from :data:`HELD_OUT_SEED_BASE` on are never drawn,
    which keeps evaluation sea states out of training) and the submergence; for the 3-D
    model (``directional = (heading_range_deg, spreading_s)``) then the mean heading, the
    spreading being the env's unless fixed. ``options`` (keys :data:`RESET_OPTIONS`, and
    :data:`RESET_OPTIONS_3D` when ``directional``) fix any of them. The draws are made in
    a fixed order whatever is fixed, so fixing one leaves the others' values unchanged."""
    options = check_reset_options(options, RESET_OPTIONS_3D if directional else RESET_OPTIONS)
    u_hs, u_tp = rng.random(), rng.random()
    seed = int(rng.integers(seed_range[0], seed_range[1]))
    u_sub = rng.random()
    hs = float(options.get("hs", hs_range[0] + u_hs * (hs_range[1] - hs_range[0])))
    if not 0.0 < hs <= 10.0:
        raise ValueError(f"hs must be within (0, 10] m; got {hs!r}")
    lo, hi = tp_range(hs)
    tp = float(options.get("tp", lo + u_tp * (hi - lo)))
    # a fixed Tp may lie outside the DNV range (a workability search holds Tp and varies Hs)
    # but not in breaking-steep seas (below half the range's lower end) nor beyond 30 s
    if not (0.5 * lo <= tp <= 30.0):
        raise ValueError(f"tp must be within [{0.5 * lo:.2f}, 30] s for hs={hs:g} (steeper "
                         f"seas break); got {tp!r}")
    wave_seed = options.get("wave_seed", seed)
    s_lo, s_hi = submergence_range
    sub = float(options.get("submergence_m", s_lo + u_sub * (s_hi - s_lo)))
    if not 0.0 <= sub <= max_submergence:
        raise ValueError(f"submergence_m must be within [0, {max_submergence:g}] m (the "
                         f"deepest the pile can go: params.max_submergence_m); got {sub!r}")
    if directional is None:
        return EpisodeSpec(hs, tp, wave_seed, sub)
    (lo, hi), spread = directional
    u_head = rng.random()
    head = options.get("heading_deg", lo + u_head * (hi - lo))
    spread = options.get("spreading_s", spread)
    return EpisodeSpec(hs, tp, wave_seed, sub, float(head),
                       None if spread is None else float(spread))


def episode_train(cfg: "EngineConfig", spec: EpisodeSpec):
    """The wave train of an episode: the same for the env, the evaluation and the bound
    (and, in 3-D, the same components as in 2-D for the same seed)."""
    return irregular_waves(spec.hs, spec.tp, np.random.default_rng(spec.wave_seed),
                           n_components=cfg.n_components, depth=cfg.params.water_depth_m,
                           ramp_s=cfg.ramp_s, spectrum=cfg.wave_spectrum)


DEFAULT_LOWERING_TO_M = 30.0
#: the largest reward weight: a weight of 1e308 made the reward -inf; with 1e6 a term
#: overflows only where its scaled output passes 1e151, which no finite episode reaches
REWARD_WEIGHT_MAX = 1e6


@dataclass(frozen=True)
class EngineConfig:
    """Fixed settings of an engine; every field is checked on construction
    (:data:`ENGINE_CHECKS`; the environment checks its own arguments before it builds one).
    ``lowering_to_m`` must be reachable (``params.max_submergence_m``) when there is a
    lowering (``lowering_speed_m_s > 0``); a reward baseline needs ``pd_gains``."""

    params: SystemParams = field(default_factory=SystemParams)
    cmg: CMGConfig = field(default_factory=CMGConfig)
    hydro: HydroConfig = field(default_factory=HydroConfig)
    dt: float = DT_S
    n_sub: int = round(CONTROL_DT_S / DT_S)
    max_torque_Nm: float = MAX_TORQUE_NM
    max_steps: int = 3000
    wire_limit_rad: float = math.radians(10.0)
    reward_weights: tuple = (1.0, 0.5, 0.05, 0.0)
    gimbal_only_obs: bool = False
    wave_sensor: bool = False
    preview_s: tuple = ()
    n_components: int = ENV_COMPONENTS
    ramp_s: float = ENV_RAMP_S
    lowering_speed_m_s: float = 0.0
    lowering_to_m: float = DEFAULT_LOWERING_TO_M
    lowering_accel_m_s2: float = 0.1
    lowering_delay_s: float = 0.0
    lowering_update_m: float = 0.05
    reward_baseline: str | None = None
    pd_gains: tuple | None = None
    #: the preview's sensor (:mod:`gyro_env.sea.prediction`): None, the exact preview; a
    #: RadarConfig or BuoyConfig, the preview entries predicted from that sensor's readings
    wave_prediction: RadarConfig | BuoyConfig | None = None
    #: the physics model: None, the 2-D pile (:mod:`gyro_env.physics.dynamics`); a Model3DConfig,
    #: the 3-D pile (:mod:`gyro_env.physics.model3d`, stepped by :mod:`gyro_env.engine.kernels3d`)
    model3d: Model3DConfig | None = None
    #: the sea's spectrum (:mod:`gyro_env.sea.spectra`): the synthesis, the sensors' prior and
    #: the controllers' forecasts all take it from here
    wave_spectrum: Spectrum = field(default_factory=lambda: get_spectrum(None))
    #: a model class of the user's (a subclass of :class:`gyro_env.engine.models.PlanarPile` or
    #: :class:`gyro_env.engine.models.SpatialPile`); None: the physics ``model3d`` selects
    model_class: type | None = None

    def __post_init__(self) -> None:
        check_fields(self, ENGINE_CHECKS)
        self.physics.check()                 # what the model cannot do, refused by name
        object.__setattr__(self, "_n_actions", self.physics.n_actions)   # the hot path's
        if self.lowering_speed_m_s > 0.0:
            check_lowering_to(self.lowering_to_m, self.params)
        if self.reward_baseline == "pd" and self.pd_gains is None:
            raise ValueError("a PD reward baseline needs pd_gains (kp, kd)")
        if self.wave_prediction is not None:
            if not self.wave_sensor:
                raise ValueError("a wave_prediction (radar or buoy) needs wave_sensor=True")
            WavePredictor(self.wave_prediction, depth_m=self.params.water_depth_m,
                          preview_s=self.preview_s, step_s=self.control_dt)   # checks

    @property
    def physics(self) -> Model:
        """The model object (:mod:`gyro_env.engine.models`): what the engine asks instead of
        branching on the physics."""
        m = self.__dict__.get("_physics")
        if m is None:
            m = model_for(self)
            object.__setattr__(self, "_physics", m)
        return m

    @property
    def model(self) -> str:
        """``"2d"`` or ``"3d"``."""
        return "2d" if self.model3d is None else "3d"

    @property
    def n_actions(self) -> int:
        """One gimbal torque per ring."""
        return self.__dict__["_n_actions"]

    @property
    def sensor_kind(self) -> str | None:
        """``None`` (no wave sensor), ``"perfect"``, ``"radar"`` or ``"buoy"``."""
        if self.wave_prediction is not None:
            return self.wave_prediction.kind
        return "perfect" if self.wave_sensor else None

    @property
    def control_dt(self) -> float:
        return self.dt * self.n_sub

    @property
    def n_obs(self) -> int:
        return len(self.obs_layout)

    @property
    def rate_limit(self) -> float:
        return self.cmg.rate_limit or self.params.nutation_rate_limit

    @property
    def rate_scale(self) -> float:
        """The gimbal rate's scale in the observation and reward: the rate limit, or the
        drive's nominal limit (``params.nutation_rate_limit``) where there is none."""
        r = self.rate_limit
        return r if math.isfinite(r) else self.params.nutation_rate_limit

    @property
    def end_stop_rad(self) -> float:
        e = math.radians(self.cmg.end_stop_deg)
        return e if math.isfinite(e) else math.pi / 3

    @property
    def obs_layout(self) -> ObsLayout:
        """The observation's entries, their scales and units (:class:`ObsLayout`)."""
        return self.physics.obs_layout()


def check_lowering_to(value, params: SystemParams) -> float:
    """``lowering_to_m``: a submergence the pile can reach (``params.max_submergence_m``)."""
    return check_number("lowering_to_m", value, strict=False, high=max_submergence_m(params),
                        what=depth_note(params))


def _check_sensor_config(name: str, value):
    if not isinstance(value, (RadarConfig, BuoyConfig)):
        raise TypeError(f"{name} must be a RadarConfig or a BuoyConfig (or None: the exact "
                        f"preview); got {value!r}")
    return value


def _check_model_class(name: str, value):
    if not (isinstance(value, type) and issubclass(value, Model)):
        raise TypeError(f"{name} must be a subclass of gyro_env.engine.models.Model (PlanarPile or "
                        f"SpatialPile); got {type(value).__name__}")
    return value


ENGINE_CHECKS = {
    "params": functools.partial(check_instance, cls=SystemParams),
    "cmg": functools.partial(check_instance, cls=CMGConfig),
    "hydro": functools.partial(check_instance, cls=HydroConfig),
    "dt": check_positive, "n_sub": functools.partial(check_int, low=1),
    "max_torque_Nm": check_positive, "max_steps": functools.partial(check_int, low=1),
    "wire_limit_rad": functools.partial(check_number, what=" (math.inf: no limit)"),
    "reward_weights": functools.partial(check_numbers, length=len(REWARD_TERMS), strict=False,
                                        high=REWARD_WEIGHT_MAX,
                                        what=" (wire, gripper, rate, torque)"),
    "gimbal_only_obs": check_bool, "wave_sensor": check_bool,
    "preview_s": functools.partial(check_numbers, high=60.0,
                                   what=" (preview horizons in s, e.g. (1.0, 2.0))"),
    "n_components": functools.partial(check_int, low=1, high=2001),
    "ramp_s": check_nonnegative,
    "lowering_speed_m_s": functools.partial(check_number, strict=False, high=1.0,
                                            what=" (the winch's pay-out speed)"),
    "lowering_to_m": check_nonnegative,
    "lowering_accel_m_s2": functools.partial(check_number, high=2.0,
                                             what=" (the winch's peak acceleration)"),
    "lowering_delay_s": functools.partial(
        check_nonnegative, what=" (the winch starts this long into the episode)"),
    "lowering_update_m": check_positive,
    "reward_baseline": functools.partial(check_choice, choices=(None, "pd")),
    "pd_gains": optional(functools.partial(check_numbers, length=2, strict=False,
                                           finite=True, what=" (kp, kd)")),
    "wave_prediction": optional(_check_sensor_config),
    "model3d": optional(functools.partial(check_instance, cls=Model3DConfig)),
    "wave_spectrum": functools.partial(check_instance, cls=Spectrum),
    "model_class": optional(lambda name, v: _check_model_class(name, v)),
}


# the 2-D model's compiled kernels live in gyro_env.engine.kernels2d (the 3-D model's in core3d)
from gyro_env.engine.kernels2d import CTRL_MOMENT, CTRL_PD, CTRL_ZERO, RUN_SERIES, pd_action  # noqa: E402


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
