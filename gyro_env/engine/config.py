"""What an engine runs: its configuration (:class:`EngineConfig`, every keyword checked by
:data:`ENGINE_CHECKS`), an episode's draw (:class:`EpisodeSpec`, :func:`draw_episode`)
and the reset options an env accepts (:func:`check_reset_options`)."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gyro_env.defaults import CONTROL_DT_S, DT_S, ENV_COMPONENTS, ENV_RAMP_S, MAX_TORQUE_NM
from gyro_env.engine.models import REWARD_TERMS, Model, model_for
from gyro_env.engine.observation import ObsLayout
from gyro_env.params import (SystemParams, check_bool, check_choice, check_fields, check_instance,
                             check_int, check_nonnegative, check_number, check_numbers, check_positive,
                             check_seed, check_sequence, depth_note, max_submergence_m, optional)
from gyro_env.physics.dynamics import CMGConfig
from gyro_env.physics.floating import FloatingSetup
from gyro_env.physics.hydro import HydroConfig
from gyro_env.physics.plant3d import Model3DConfig
from gyro_env.sea.prediction import WavePredictor
from gyro_env.sea.sensors import (BuoyConfig, RadarConfig)
from gyro_env.sea.spectra import Spectrum, spectrum as get_spectrum
from gyro_env.sea.waves import irregular_waves, tp_range
from gyro_env.seeds import TRAINING_SEEDS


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


#: the sea's direction (3-D): its checks, for the env's arguments, reset options and Sea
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
    #: the floating vessel (:class:`gyro_env.physics.floating.FloatingSetup`): the crane tip
    #: and the gripper move with it; None, a jack-up (still supports)
    vessel: FloatingSetup | None = None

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
    "vessel": optional(functools.partial(check_instance, cls=FloatingSetup)),
}
