"""Controllers for ``MonopileCMG-v1`` (and ``-v0``) behind one interface, the SB3 ``predict`` shape.

``predict(obs, state=None, episode_start=None, deterministic=True) -> (action, state)``,
``obs`` one observation ``(n_obs,)`` or a batch ``(n, n_obs)``, ``action`` of shape
``(1,)`` or ``(n, 1)`` in the env's action units (torque / ``max_torque_Nm``). Trained SB3
models have this method already (:func:`gyro_env.agents.learned.sb3.load_agent` adds the normalization);
the baselines here implement it from the observation alone:

* :class:`PDController` -- the thesis' gimbal PD ``M_phi = K_p (pi/2 - phi) - K_d phidot``
  (thesis section 2.2.5), from the gimbal entries of the observation (it needs no pile
  sensor, so it runs with ``gimbal_only_obs`` too). Gains from :func:`gyro_env.control.linear.tune_pd`
  (:meth:`PDController.thesis`) or given.
* :class:`ScheduledPD` -- the same PD law with its gains re-tuned (the same loop shaping)
  at the submergence it reads from the observation: the PD tuned at the current depth.
* :class:`ZeroTorque` -- no gimbal torque: the passive CMG in an ``active`` env (or any
  action in ``locked`` and ``passive`` envs, which ignore it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gyro_env.engine.config import EngineConfig
from gyro_env.defaults import MAX_TORQUE_NM
from gyro_env.physics.dynamics import HALF_PI, pd_torque
from gyro_env.engine.observation import obs_layout
from gyro_env.params import SystemParams, check_number

__all__ = ["Controller", "PDController", "ScheduledPD", "ZeroTorque", "PDPerCMG"]


class Controller:
    """Base of the controllers: ``predict`` maps observations to actions (SB3's shape) from
    :meth:`action`, which a subclass implements (``(n, n_obs) -> (n,)``, or ``(n, n_cmg)``
    in 3-D); :meth:`start_episodes` is told each reset's ``info`` (the sea state, as an
    operator's wave forecast has it) before the first action. Registered by name for the
    evaluation and the fair benchmark in :mod:`gyro_env.agents.registry`."""

    name = "controller"

    def start_episodes(self, info: dict) -> None:
        """Called after every reset with its ``info`` (vector envs: each entry an array over
        the episodes); the base ignores it."""

    def action(self, obs: np.ndarray) -> np.ndarray:  # (n, n_obs) -> (n,)
        raise NotImplementedError

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        o = np.asarray(obs, dtype=np.float64)
        single = o.ndim == 1
        a = self.action(np.atleast_2d(o)).astype(np.float32)[:, None]
        return (a[0] if single else a), state

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name})"


class ZeroTorque(Controller):
    """No gimbal torque."""

    name = "passive"

    def action(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros(obs.shape[0])


@dataclass(repr=False)
class PDController(Controller):
    """``M_phi = kp (pi/2 - phi) - kd phidot`` (N m/rad, N m s/rad) as an env action.

    ``end_stop_rad``, ``rate_limit`` (the observation's rate scale: the env's rate limit, or
    the drive's nominal 0.3 rad/s where the limit is infinite) and ``max_torque_Nm`` undo the
    observation's scaling and the action's; take them from the env with :meth:`for_env` /
    :meth:`thesis`.
    """

    kp: float
    kd: float
    end_stop_rad: float = math.pi / 3
    rate_limit: float = 0.3
    max_torque_Nm: float = MAX_TORQUE_NM
    name: str = "PD"

    def __post_init__(self) -> None:
        for n in ("kp", "kd"):
            check_number(n, getattr(self, n), strict=False, finite=True)
        for n in ("end_stop_rad", "rate_limit", "max_torque_Nm"):
            check_number(n, getattr(self, n), finite=True)
        # the gimbal entries are where every 2-D layout has them (the wave entries follow)
        self.layout = obs_layout(end_stop_rad=self.end_stop_rad, rate_scale=self.rate_limit)

    def action(self, obs: np.ndarray) -> np.ndarray:
        return self.action_with(obs, self.kp, self.kd)

    def action_with(self, obs: np.ndarray, kp, kd) -> np.ndarray:
        """The PD law's action for ``obs`` with gains ``kp``, ``kd`` (numbers, or one per
        observation row), in this controller's scales."""
        phi = HALF_PI + self.layout.decode(obs, "gimbal_offset")
        rate = self.layout.decode(obs, "gimbal_rate")
        return pd_torque(np.ascontiguousarray(phi), np.ascontiguousarray(rate), kp,
                         kd) / self.max_torque_Nm

    @classmethod
    def for_env(cls, env, kp: float, kd: float, name: str = "PD") -> "PDController":
        """Given gains, with the scales of ``env`` (a single or vector env, or its config)."""
        cfg = _config(env)
        return cls(kp, kd, cfg.end_stop_rad, cfg.rate_scale, cfg.max_torque_Nm, name)

    @classmethod
    def thesis(cls, env, *, submergence_m: float = 15.0, crossover_hz: float = 0.3,
               params: SystemParams | None = None, name: str = "PD") -> "PDController":
        """Gains by the thesis' loop shaping (:func:`gyro_env.control.linear.tune_pd`) at
        ``submergence_m`` and ``crossover_hz`` for the env's CMG (its spin momentum included)
        unless ``params`` are given: K_p 7.99e3 N m/rad, K_d 1.27e4 N m s/rad for the thesis
        CMG at 15 m and 0.3 Hz."""
        from gyro_env.control.linear import tune_pd
        cfg = _config(env)
        g = tune_pd(params or cfg.params, submergence_m=submergence_m, crossover_hz=crossover_hz)
        return cls.for_env(env, g["kp"], g["kd"], name)


class ScheduledPD(Controller):
    """The thesis' PD with gains scheduled by submergence: the loop shaping of
    :func:`gyro_env.control.linear.tune_pd` at each depth of a grid (``depth_step_m``, 2.5 m, over
    0 to the deepest submergence), interpolated linearly at the submergence in the
    observation. At 15 m it is the thesis PD (where the water is deep enough for 15 m)."""

    def __init__(self, env, *, crossover_hz: float = 0.3, depth_step_m: float = 2.5,
                 name: str = "PD scheduled"):
        from gyro_env.control.linear import tune_pd
        from gyro_env.params import max_submergence_m
        cfg = _config(env)
        check_number("depth_step_m", depth_step_m, finite=True)
        deepest = max_submergence_m(cfg.params)
        thesis = [15.0] if deepest >= 15.0 else []        # in shallow water: its own grid
        self.depths = np.unique(np.r_[np.arange(0.0, deepest, depth_step_m), thesis, deepest])
        gains = [tune_pd(cfg.params, submergence_m=float(d), crossover_hz=crossover_hz)
                 for d in self.depths]
        self.kp = np.array([g["kp"] for g in gains])
        self.kd = np.array([g["kd"] for g in gains])
        self.base = PDController.for_env(cfg, 0.0, 0.0)      # the scales; gains per row
        self.name = name

    def gains(self, submergence_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (np.interp(submergence_m, self.depths, self.kp),
                np.interp(submergence_m, self.depths, self.kd))

    def action(self, obs: np.ndarray) -> np.ndarray:
        kp, kd = self.gains(self.base.layout.decode(obs, "submergence"))
        return self.base.action_with(obs, kp, kd)


def _config(env) -> EngineConfig:
    if isinstance(env, EngineConfig):
        return env
    u = getattr(env, "unwrapped", env)
    cfg = getattr(u, "cfg", None)
    if not isinstance(cfg, EngineConfig):
        raise ValueError(f"expected a MonopileCMG env or its EngineConfig; got {type(env).__name__}")
    return cfg


class PDPerCMG:
    """The thesis' gimbal PD on every ring of ``MonopileCMG3D-v0``: ring ``k`` gets
    ``M_k = K_p,k (pi/2 - phi_k) - K_d,k phidot_k`` from its own gimbal entries; gains
    ``(n_cmg, 2)`` or, by default, each ring's loop shaping as if alone in the plane
    (:func:`gyro_env.control.linear.ring_pd_gains`). The SB3 ``predict`` interface, actions
    ``(n_cmg,)`` or ``(n, n_cmg)``."""

    name = "PD per CMG"

    def __init__(self, env, gains=None, name: str = "PD per CMG"):
        from gyro_env.control.linear import ring_pd_gains
        u = getattr(env, "unwrapped", env)
        cfg = getattr(u, "cfg", None)
        if not isinstance(cfg, EngineConfig) or cfg.model3d is None:
            raise ValueError(f"expected a MonopileCMG3D env; got {type(env).__name__}")
        plant = getattr(u, "plant", None)            # the vector env: its default plant
        if plant is None:
            plant = cfg.model3d.plant(cfg.params, cfg.cmg, u.submergence_range[0])
        self.n_cmg = plant.n_cmg
        g = ring_pd_gains(plant) if gains is None else np.asarray(gains, float)
        if g.shape != (self.n_cmg, 2) or not np.all(np.isfinite(g)):
            raise ValueError(f"gains must be finite, shape ({self.n_cmg}, 2); got {g!r}")
        self.gains = g
        self.layout, self.max_torque = cfg.obs_layout, cfg.max_torque_Nm
        self.name = name

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        o = np.atleast_2d(np.asarray(obs, float))
        d = self.layout.decode
        phi = HALF_PI + np.stack([d(o, f"gimbal{k + 1}_offset") for k in range(self.n_cmg)], 1)
        rate = np.stack([d(o, f"gimbal{k + 1}_rate") for k in range(self.n_cmg)], 1)
        a = pd_torque(phi, rate, self.gains[:, 0], self.gains[:, 1]) / self.max_torque
        a = a.astype(np.float32)
        return (a[0] if np.ndim(obs) == 1 else a), state
