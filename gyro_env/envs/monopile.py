"""The Gymnasium environment ``MonopileCMG-v1`` / ``-v0`` (single form; the vector form is
:mod:`gyro_env.envs.vector`, both on the compiled engine of :mod:`gyro_env.engine.engine`)."""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
from collections.abc import Mapping

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from gyro_env.engine.engine import Engine
from gyro_env.engine.config import (DEFAULT_LOWERING_TO_M, ENGINE_CHECKS, EngineConfig, EpisodeSpec,
                                    check_lowering_to, draw_episode, _range)
from gyro_env.defaults import CONTROL_DT_S, DT_S, ENV_COMPONENTS, ENV_RAMP_S, MAX_TORQUE_NM, SUBMERGENCE_M
from gyro_env.physics.dynamics import CMG_MODELS, CMG_MODES, CMGConfig, DEFAULT_END_STOP_DEG
from gyro_env.physics.floating import FloatingSetup
from gyro_env.physics.hydro import HydroConfig
from gyro_env.params import (SystemParams, check_choice, check_instance, check_int, check_number, check_seed,
    depth_note, max_submergence_m, scale_spin)
from gyro_env.sea.spectra import spectrum as get_spectrum
from gyro_env.sea.sensors import (sensor_config, sensor_kind)

__all__ = ["MonopileCMGEnv", "engine_config", "action_space", "check_action"]

RENDER_FPS = 10


MIN_DT_S = 1e-3      # below this an episode costs > 3e5 RK4 steps per 300 s for no accuracy:
MAX_DT_S = 0.1       # the fastest mode (heave, ~1 Hz) is resolved 1000 times over; above
                     # 0.1 s RK4 loses the gripper mode (~0.8 Hz) and the wave band's top


def engine_config(*, params: SystemParams | None = None, gravity_lever: str | None = None,
                  cmg_model: str = "nonlinear",
                  cmg_mode: str = "active", rate_limit: float | None = None,
                  end_stop_deg: float = DEFAULT_END_STOP_DEG, moment_cap_Nm: float = math.inf,
                  spin_momentum_scale: float = 1.0, max_torque_Nm: float = MAX_TORQUE_NM,
                  control_dt: float = CONTROL_DT_S, dt: float = DT_S, episode_s: float = 300.0,
                  wire_angle_limit_deg: float = 10.0, reward_weights=(1.0, 0.5, 0.05, 0.0),
                  gimbal_only_obs: bool = False, wave_sensor: bool | str = False,
                  wave_sensor_config=None,
                  wave_preview_s=(), n_wave_components: int = ENV_COMPONENTS,
                  ramp_s: float = ENV_RAMP_S,
                  hydro: HydroConfig | None = None, lowering_speed_m_s: float = 0.0,
                  lowering_to_m: float | None = None, lowering_accel_m_s2: float = 0.1,
                  lowering_delay_s: float = 0.0, max_episode_steps: int | None = None,
                  reward_baseline: str | None = None, wave_spectrum=None,
                  vessel=None) -> EngineConfig:
    """Validate the environment's keyword arguments and build its :class:`EngineConfig`
    (shared by the single and the vector form); a bad value raises ``ValueError`` (out of
    range) or ``TypeError`` (wrong kind) naming the argument and its valid range. The
    arguments that become fields of :class:`CMGConfig` or :class:`EngineConfig` unchanged
    are checked there; ``lowering_to_m`` (default 30 m) only where it is given or there is a
    lowering. ``wave_sensor``: ``False``, ``True``/``"perfect"``, ``"radar"`` or ``"buoy"``
    (:func:`gyro_env.sea.prediction.sensor_kind`); ``wave_sensor_config`` the radar's or
    buoys' configuration (a RadarConfig / BuoyConfig or a dict of its fields);
    ``wave_spectrum`` a name in :data:`gyro_env.sea.spectra.SPECTRA` or a Spectrum (None:
    JONSWAP with the DNV gamma); ``vessel`` the floating vessel (None: a jack-up; a
    :class:`gyro_env.physics.floating.FloatingSetup` or a dict of its fields, ``{}`` the
    default vessel in head seas)."""
    kind = sensor_kind(wave_sensor)
    prediction = sensor_config(kind, wave_sensor_config)
    if prediction is not None and len(tuple(wave_preview_s or ())) == 0:
        raise ValueError(f"wave_sensor={kind!r} predicts the preview, and wave_preview_s is "
                         "empty: the elevation and its rate at the pile come from a gauge "
                         "there (give wave_preview_s, or use wave_sensor=True)")
    params = check_instance("params", SystemParams() if params is None else params,
                            SystemParams)
    if gravity_lever is not None:             # the physics by name (JSON-friendly)
        params = dataclasses.replace(params, gravity_lever=gravity_lever)
    check_choice("cmg_model", cmg_model, CMG_MODELS)
    check_choice("cmg_mode", cmg_mode, CMG_MODES)
    cmg = CMGConfig(model=cmg_model, mode=cmg_mode, rate_limit=rate_limit,
                    end_stop_deg=end_stop_deg, moment_cap_Nm=moment_cap_Nm)
    check_number("dt", dt, low=MIN_DT_S, strict=False, high=MAX_DT_S,
                 what=f" s (below {MIN_DT_S:g} s the RK4 step only costs time: the fastest "
                      "mode, heave at ~1 Hz, is resolved a thousand times over)")
    check_number("control_dt", control_dt, low=dt, strict=False, high=1.0,
                 what=" s (a multiple of dt)")
    n_sub = round(control_dt / dt)
    if n_sub < 1 or abs(n_sub * dt - control_dt) > 1e-9:
        raise ValueError(f"control_dt must be a multiple of dt={dt}; got {control_dt!r}")
    params = scale_spin(params, spin_momentum_scale, dt)
    check_number("episode_s", episode_s, low=control_dt, strict=False, high=1e6,
                 what=" s")
    check_number("wire_angle_limit_deg", wire_angle_limit_deg, high=90.0)
    if lowering_to_m is None:
        lowering_to_m = DEFAULT_LOWERING_TO_M     # EngineConfig checks it if there is a lowering
    else:
        check_lowering_to(lowering_to_m, params)
    max_steps = int(round(episode_s / control_dt))
    if max_episode_steps is not None:
        max_steps = min(max_steps, check_int("max_episode_steps", max_episode_steps, low=1))
    gains = None
    if reward_baseline == "pd":
        from gyro_env.control.linear import tune_pd
        # the thesis' tuning case, 15 m, or the deepest the pile goes if that is shallower
        g = tune_pd(params, submergence_m=min(SUBMERGENCE_M, max_submergence_m(params)))
        gains = (float(g["kp"]), float(g["kd"]))
    return EngineConfig(
        params=params, cmg=cmg, hydro=HydroConfig() if hydro is None else hydro, dt=dt,
        n_sub=n_sub, max_torque_Nm=max_torque_Nm, max_steps=max_steps,
        wire_limit_rad=math.radians(wire_angle_limit_deg), reward_weights=reward_weights,
        gimbal_only_obs=gimbal_only_obs, wave_sensor=kind is not None,
        wave_prediction=prediction,
        preview_s=ENGINE_CHECKS["preview_s"]("wave_preview_s", wave_preview_s),
        n_components=ENGINE_CHECKS["n_components"]("n_wave_components", n_wave_components),
        ramp_s=ramp_s, lowering_speed_m_s=lowering_speed_m_s, lowering_to_m=lowering_to_m,
        lowering_accel_m_s2=lowering_accel_m_s2, lowering_delay_s=lowering_delay_s,
        reward_baseline=reward_baseline, pd_gains=gains,
        wave_spectrum=get_spectrum(wave_spectrum), vessel=floating_setup(vessel))


def floating_setup(vessel) -> FloatingSetup | None:
    """The ``vessel`` argument as a :class:`FloatingSetup`: None (a jack-up), a
    FloatingSetup, or a dict of its fields (JSON-friendly: what ``gym.make`` and an agent's
    file carry); unknown fields are refused by name."""
    if vessel is None or isinstance(vessel, FloatingSetup):
        return vessel
    if not isinstance(vessel, Mapping):
        raise TypeError(f"vessel must be None, a FloatingSetup or a dict of its fields; got "
                        f"{type(vessel).__name__}")
    known = {f.name for f in dataclasses.fields(FloatingSetup)}
    unknown = sorted(set(vessel) - known)
    if unknown:
        raise ValueError(f"vessel: unknown fields {unknown} (known: {sorted(known)})")
    return FloatingSetup(**vessel)


DEFAULT_HS_RANGE = (1.0, 3.0)
DEFAULT_SUBMERGENCE_RANGE = (5.0, 25.0)


def episode_ranges(cfg: EngineConfig, hs_range, submergence_range) -> tuple:
    """The ranges a reset draws from, checked (both forms): Hs within 0.1-10 m, the
    submergence within ``params.max_submergence_m`` and, with a lowering, no deeper than
    ``lowering_to_m`` (the winch only pays out). ``submergence_range=None``: 5-25 m, with a
    lowering capped at ``lowering_to_m``."""
    hs = _range("hs_range", hs_range, 0.1, 10.0)
    lowering = cfg.lowering_speed_m_s > 0.0
    default = ""
    if submergence_range is None:
        top = cfg.lowering_to_m if lowering else math.inf
        submergence_range = tuple(min(x, top) for x in DEFAULT_SUBMERGENCE_RANGE)
        default = f", the default being {submergence_range}"
    sub = _range("submergence_range", submergence_range, 0.0, max_submergence_m(cfg.params),
                 what=depth_note(cfg.params) + default)
    if lowering and sub[1] > cfg.lowering_to_m:
        raise ValueError(f"submergence_range={submergence_range!r} reaches below "
                         f"lowering_to_m={cfg.lowering_to_m:g}: a lowering starts no deeper "
                         "than its target")
    return hs, sub


def observation_space(cfg: EngineConfig) -> spaces.Box:
    return spaces.Box(-np.inf, np.inf, (cfg.n_obs,), np.float32)


ACTION_SPACE = spaces.Box(-1.0, 1.0, (1,), np.float32)


def action_space(cfg: EngineConfig) -> spaces.Box:
    """One gimbal torque per ring, as a fraction of ``max_torque_Nm``."""
    return ACTION_SPACE if cfg.n_actions == 1 else \
        spaces.Box(-1.0, 1.0, (cfg.n_actions,), np.float32)


def check_action(action, n: int, what: str | None = None) -> np.ndarray:
    """Actions as ``n`` finite float64 numbers; ``TypeError`` for strings, booleans, complex
    or object values, ``ValueError`` for the wrong count (``what`` says what they are) or
    NaN/inf."""
    a = action if type(action) is np.ndarray else np.asarray(action)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"actions must be real numbers (floats or integers); got {action!r} "
                        f"(dtype {a.dtype})")
    a = a.reshape(-1)
    if a.size != n:
        what = what or ("one per env" if n > 1 else "the gimbal torque")
        raise ValueError(f"expected {n} action value{'s' if n > 1 else ''} ({what}); "
                         f"got shape {np.shape(action)}")
    if n == 1:                                   # the single env's hot path
        if not math.isfinite(a[0]):
            raise ValueError(f"actions must be finite; got {action!r}")
    elif not np.all(np.isfinite(a)):
        raise ValueError(f"actions must be finite; got {action!r}")
    return a


@contextlib.contextmanager
def seeded_transaction(env: gym.Env, seed: int | None):
    """``gym.Env.reset(seed=seed)`` for ``env``, undone if the block raises: the env's random
    generator (and its seed) is put back exactly as it was, so that a refused reset changes
    nothing (both envs' ``reset``)."""
    if seed is not None:
        check_seed("seed", seed)
    saved = (env._np_random, env._np_random_seed,
             None if env._np_random is None
             else copy.deepcopy(env._np_random.bit_generator.state))
    try:
        gym.Env.reset(env, seed=seed)
        yield
    except BaseException:
        env._np_random, env._np_random_seed, state = saved
        if state is not None:
            env._np_random.bit_generator.state = state
        raise


class MonopileCMGEnv(gym.Env):
    """A monopile hanging from a crane wire in irregular waves, steadied by a CMG.

    ## Description
    A steel monopile (80 m, 8 m diameter) hangs from a crane wire through the wave zone, held
    horizontally by a gripper on the vessel 10 m above the sea. A control moment gyroscope
    (a 10 t steel ring spinning at 2000 rpm in a gimbal) sits on its top. The agent sets the
    gimbal (nutation) torque; the ring's gyroscopic moment ``~ H_s sin(phi) phidot`` acts on
    the pile. The physics is the nonlinear simulator of :mod:`gyro_env.physics.dynamics` with
    JONSWAP waves and Morison loads (:mod:`gyro_env.sea.waves`, :mod:`gyro_env.physics.hydro`). The
    default CMG is the physical one: the gimbal drive saturates at 0.3 rad/s (so the moment
    on the pile is at most 1158 kNm), end stops at +-60 deg. The aim: keep the crane-wire
    angle and the gripper force small with that limited moment.

    ## Action Space
    ``Box(-1, 1, (1,), float32)``: the gimbal torque as a fraction of ``max_torque_Nm``
    (default 4e5 N m), held over the control step. The drive is modelled as rate-limited,
    not torque-limited (``docs/model.md``, The CMG), so the scale must let a controller hold any gimbal rate
    against the gyroscopic reaction ``H_s thetadot sin(phi)`` -- 6.7e4 N m per deg/s of pile
    rate; the clairvoyant bound's moment history needs 6e4 N m typically and 3.6e5 N m at
    most in a 2 m sea. (The PD's torques stay below 1.3e4 N m.) Finite values
    outside the box saturate like an actuator (counted in ``info["n_action_saturated"]``);
    NaN or inf raise ``ValueError``.

    ## Observation Space
    ``Box(-inf, inf, (n,), float32)``, each entry scaled to order one:

    | idx | observation | scale |
    |---|---|---|
    | 0 | pile tilt theta | 2 deg |
    | 1 | pile tilt rate | 1 deg/s |
    | 2 | horizontal position x of the reference point | 1 m |
    | 3 | its velocity | 0.5 m/s |
    | 4 | gimbal angle offset phi - pi/2 | end stop (60 deg) |
    | 5 | gimbal rate | rate limit (0.3 rad/s) |
    | 6 | crane-wire angle from vertical | 2 deg |
    | 7 | gripper force | 5000 kN |
    | 8 | submergence | 30 m |
    | 9-13 | (floating, ``vessel``) the vessel's horizontal and vertical motion at the gripper and their rates (its motion reference unit; in the wave plane, the gripper's stroke not included), then the gripper's stroke | 1 m, 1 m/s, 1 m |
    | 9, 10 | (``wave_sensor``; 14, 15 when floating) surface elevation at the pile and its rate | 1 m, 1 m/s |
    | 11... | (``wave_preview_s``; last: 9... without the wave sensor, 14... or 16... when floating) elevation ``tau`` s ahead per horizon (exact or predicted) | 1 m |

    ``env.unwrapped.obs_layout`` (:class:`gyro_env.engine.observation.ObsLayout`) names the
    entries with their scales and units and decodes an observation into SI units
    (``obs_layout.decode(obs, "gimbal_offset")``, rad); the controllers read it that way.
    With ``gimbal_only_obs=True`` (the thesis' controller has no pile sensor) entries 0-3
    and 6-7 are zero. The wave sensor reads the incident, undisturbed sea. Entries 9 and
    10 are the elevation at the pile now and its rate, exactly (a wave gauge at the pile).
    The preview, per ``wave_sensor``:

    * ``True`` or ``"perfect"``: the exact elevation ``tau`` s ahead (an idealized wave
      radar with a perfect prediction; the behaviour of every earlier version, unchanged);
      ``wave_sensor=False`` with ``wave_preview_s`` the same preview without entries 9-10.
    * ``"radar"``: predicted from an X-band radar's scans of the sea 100-700 m up-wave
      (7.5 m range cells, a scan every 1.5 s, 30 kept, white and wave-coherent errors):
      deterministic sea-wave prediction, the conditional mean given the scans under the sea
      state's spectrum with finite-depth dispersion (:mod:`gyro_env.sea.prediction`).
      Correlation with the truth ~0.88 from 2 to 60 s ahead at Tp 8 s (the published
      0.8-0.9 of a ship's radar), falling where the predictable zone ends; a horizon no
      observed wave can reach relaxes to the mean (zero) with the sea's std ``Hs/4``.
    * ``"buoy"``: predicted the same way from wave buoys' heave records (100, 200, 300 m
      up-wave, 0.5 s samples, 80 s kept).

    ``wave_sensor_config`` sets the radar or buoys (a ``RadarConfig`` / ``BuoyConfig`` of
    :mod:`gyro_env.sea.prediction`, or a dict of its fields: range, cells, scan period,
    scans kept, errors). The scans are taken at the episode's steps 0, 15, 30, ... (the
    scan period a multiple of ``control_dt``; the sensor has been running before the
    episode, so its history is full from the first step); between scans the last scan's
    predictions are served. ``info`` reports, for every sensor kind,
    ``preview_elevation_m`` (the preview entries in metres, exactly what went into the
    observation), ``preview_std_m`` (the prediction's stated standard deviation per
    horizon, zero for the exact preview) and ``surface_elevation_m`` (the true elevation
    now). Cost: a reset on a new sea state solves the predictor (~20-30 ms, cached per sea
    state), and the single env steps ~30 % slower with a 1-4 s radar preview (31k vs 45k
    steps/s on the development machine; ``monopile-cmg prediction`` measures it). The
    radar is 2-D (a range line on the waves' direction): the 3-D env gets it with the
    one-engine redesign.

    ## Rewards
    ``r = -(w_wire (wire / 2 deg)^2 + w_gripper (F_g / 5000 kN)^2 + w_rate (phidot / 0.3)^2
    + w_torque a^2)`` per control step, defaults ``w = (1.0, 0.5, 0.05, 0.0)``; each term is
    in ``info["reward_terms"]``. ``reward_baseline="pd"`` (for training) subtracts the
    reward of a shadow episode on the same waves with the thesis PD at the controls (tuned
    at 15 m, or at ``max_submergence_m`` if shallower; ``info["baseline_reward"]``):
    policy-invariant, and far less noisy.

    ## Starting State
    Static equilibrium at rest; the waves build up over ``ramp_s`` (20 s). Each reset draws
    Hs from ``hs_range`` (default 1-3 m), Tp uniformly within the DNV range
    ``sqrt(13 Hs) - sqrt(30 Hs)``, a wave seed and the submergence from
    ``submergence_range`` (default 5-25 m); ``options`` (``hs``, ``tp``, ``wave_seed``,
    ``submergence_m``) fix any of them. With ``lowering_speed_m_s > 0`` the winch pays the
    wire out during the episode (from ``lowering_delay_s`` on), down to ``lowering_to_m``
    (default 30 m): the unstretched wire grows continuously inside the integrator, reaching
    its speed (and stopping) with a raised-cosine speed ramp of peak acceleration
    ``lowering_accel_m_s2`` (0.1 m/s^2, a heavy-lift winch's; a speed step would ring the
    ~1 Hz heave mode, which almost nothing damps), and the hydrodynamic masses, buoyancy and
    strips follow the submergence in 5 cm steps. A lowering starts no deeper than its
    target: the default ``submergence_range`` is then capped at ``lowering_to_m``, and a
    deeper range or reset is refused. The deepest submergence anywhere is
    ``gyro_env.params.max_submergence_m(params)`` (40 m with the default 40 m water depth).

    ## Episode End
    Terminated when the wire angle passes ``wire_angle_limit_deg`` (default 10 deg) or the
    state is not finite (the last finite observation is returned); ``info["termination"]``
    then says which (``"wire_angle_limit"`` or ``"diverged"``). Truncated after
    ``episode_s`` (default 300 s = 3000 control steps of 0.1 s: long enough for ~40 wave
    periods and the slow gimbal drift, short enough for RL); the env truncates itself, so
    ``gym.make(..., episode_s=1200)`` runs 1200 s. ``step()`` after the end raises
    ``RuntimeError`` until ``reset()``.

    ## Arguments
    ``params`` (SystemParams), ``gravity_lever`` ("steel_cg", the physical lever, or
    "reference_point", the thesis' MATLAB model; overrides ``params``'; the env id sets it:
    see Version History), ``cmg_model``
    ("nonlinear"/"linear"), ``cmg_mode``
    ("locked"/"passive"/"active"), ``rate_limit`` (rad/s, None: params'), ``end_stop_deg``,
    ``moment_cap_Nm``, ``spin_momentum_scale`` (multiplies the spin rate and so ``H_s``;
    at most 1.25 s / ``dt``, 25 at the default ``dt``),
    ``max_torque_Nm``, ``control_dt`` (0.1 s), ``dt`` (0.05 s, RK4), ``episode_s``,
    ``hs_range``, ``submergence_range``, ``wire_angle_limit_deg``, ``reward_weights``
    (each in [0, 1e6]), ``gimbal_only_obs``, ``wave_sensor`` (False, True/"perfect",
    "radar", "buoy"), ``wave_sensor_config`` (RadarConfig, BuoyConfig or a dict of its
    fields; None: the defaults), ``wave_preview_s`` (tuple of horizons, s),
    ``n_wave_components`` (100), ``ramp_s``, ``hydro`` (HydroConfig), ``lowering_speed_m_s``,
    ``lowering_to_m``, ``lowering_accel_m_s2``, ``lowering_delay_s``, ``max_episode_steps``,
    ``reward_baseline`` (None, "pd"), ``wave_spectrum`` ("jonswap", the default with the DNV
    gamma; "pierson-moskowitz", "torsethaugen", a registered name or a
    ``gyro_env.sea.spectra.Spectrum``), ``vessel`` (None: a jack-up, still supports; a
    ``gyro_env.physics.floating.FloatingSetup`` or a dict of its fields: the RAO table, the
    waves' direction to the bow, the pile's position on the vessel, ``motion_scale``, the
    gripper ``"fixed"``, ``"compensated"`` or ``"actuated"`` with its stroke, rate and
    bandwidth; an actuated gripper's stroke command is a second action, ``Box(-1, 1, (2,))``
    then holding the torque and the stroke as a fraction of ``stroke_m``; the id
    ``MonopileCMGFloating-v0`` sets ``{}``, the shipped box hull in head seas), ``render_mode``
    (None, "rgb_array", "human").

    **Floating** (``vessel``): the crane tip (150 m above the sea) and the gripper point move
    with the vessel's first-order motions, synthesized per wave component from the RAO table
    with the loads' components (:mod:`gyro_env.physics.floating`; one-way coupling, the
    vessel's motion prescribed). ``info`` adds ``crane_tip_x_m``, ``crane_tip_z_m`` (the
    tip's displacement), ``vessel_gripper_x_m``, ``vessel_gripper_z_m`` (the vessel's at the
    gripper), ``gripper_stroke_m`` (the compensator's) and the vessel's six motions at its
    reference point (``vessel_surge_m`` ... ``vessel_yaw_deg``); the gripper force is
    between the pile and the (moving) contact point, the wire angle from the moving tip.

    ## Version History
    * ``MonopileCMGFloating-v0`` (package 0.3.0): ``MonopileCMG-v1`` installed from a
      floating vessel (``vessel={}``); with ``vessel={"motion_scale": 0}`` it is
      ``MonopileCMG-v1`` bit for bit, five observation entries longer.
    * ``MonopileCMG-v1`` (package 0.2.0): the pile's weight acts at the steel's centre of
      gravity (``gravity_lever="steel_cg"``), the physical lever: the locked pile's first
      natural frequency at 15 m submergence is 0.1152 Hz. Everything else as in v0.
    * ``MonopileCMG-v0`` (package 0.1.0): the thesis' MATLAB model, the weight acting at the
      pile's reference point (``gravity_lever="reference_point"``; 0.1302 Hz at 15 m). Between
      0.1.0's change of the default lever and 0.2.0 this id ran the steel's centre of gravity;
      since 0.2.0 it is the thesis' model again, and that physics is v1.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": RENDER_FPS}

    def __init__(self, *, render_mode: str | None = None, **kwargs):
        self._configure(**kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of "
                             f"{self.metadata['render_modes']}; got {render_mode!r}")
        self.render_mode = render_mode
        self.action_space = action_space(self.cfg)
        self.observation_space = observation_space(self.cfg)
        self.obs_layout = self.cfg.obs_layout          # names, scales, units of the entries
        self.obs_names = self.obs_layout.names
        self.engine = Engine(self.cfg, 1)
        self._act = np.zeros(self.cfg.n_actions)
        self._started = False
        self._done = False
        self._renderer = None

    # -- the model's side (the 3-D env overrides these) ------------------------------------
    def _configure(self, *, hs_range=DEFAULT_HS_RANGE, submergence_range=None,
                   **kwargs) -> None:
        """Check the arguments; set ``cfg`` and what a reset draws from."""
        self.cfg = engine_config(**kwargs)
        self.hs_range, self.submergence_range = episode_ranges(self.cfg, hs_range,
                                                               submergence_range)

    def _draw(self, rng: np.random.Generator, options: dict | None) -> EpisodeSpec:
        """The next episode (:func:`gyro_env.engine.engine.draw_episode`), checked."""
        return draw_episode(rng, self.hs_range, self.submergence_range, options,
                            max_submergence=max_submergence_m(self.cfg.params))

    _action_what = None              # what the actions are, for check_action's message

    def _renderer_class(self):
        from gyro_env.envs.rendering import Renderer
        return Renderer

    # convenient read-only views
    @property
    def state(self) -> np.ndarray:
        return self.engine.state[0].copy()

    @property
    def plant(self):
        return self.engine.plants[0]

    def check_options(self, options: dict | None) -> EpisodeSpec:
        """The episode that ``reset(options=options)`` would start when its options fix
        everything it draws, checked (``ValueError``/``TypeError`` as reset would raise);
        the env is not changed."""
        spec = self._draw(np.random.default_rng(0), options)
        self.engine.prepare(spec)
        return spec

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode. A refused reset (bad ``seed`` or ``options``) raises and leaves
        the env exactly as it was, its random generator included."""
        with seeded_transaction(self, seed):
            spec = self._draw(self.np_random, options)
            prep = self.engine.prepare(spec)
        self.engine.load(0, spec, prep)
        self._started = True
        self._done = False
        self._n_sat = 0
        info = self.engine.info(0)
        info.update(action_saturated=False, n_action_saturated=0)
        if self.render_mode == "human":
            self.render()
        return self.engine.obs[0].astype(np.float32), info

    def step(self, action):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._done:
            raise RuntimeError("the episode has ended (terminated or truncated): call "
                               "reset() before step()")
        a = check_action(action, self._act.size, self._action_what)
        saturated = bool(abs(a[0]) > 1.0) if a.size == 1 else bool(np.any(np.abs(a) > 1.0))
        self._n_sat += saturated
        self._act[:] = a
        eng = self.engine
        eng.step(self._act)
        info = eng.info(0)
        info.update(action_saturated=saturated, n_action_saturated=self._n_sat)
        terminated = bool(eng.terminated[0])
        if terminated:
            info["termination"] = eng.termination_reason(0)
        truncated = bool(eng.k[0] >= self.cfg.max_steps)
        self._done = terminated or truncated
        if self.render_mode == "human":
            self.render()
        return eng.obs[0].astype(np.float32), float(eng.reward[0]), terminated, truncated, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() without a render_mode: pass render_mode='rgb_array' "
                            "or 'human' to the constructor (or gym.make)")
            return None
        if not self._started:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None:
            self._renderer = self._renderer_class()(self.render_mode,
                                                    self.metadata["render_fps"])
        return self._renderer.draw(self.engine, 0)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __getstate__(self):
        d = self.__dict__.copy()
        d["_renderer"] = None
        return d
