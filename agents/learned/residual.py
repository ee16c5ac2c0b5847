"""Residual policies: the action is a classical controller's plus a learned correction.

Residual RL (Silver et al. 2018, "Residual policy learning"; Johannink et al. 2019) lets a
learner start where a good controller already is: the env receives

    action = clip(base(obs) + scale * policy(obs), -1, 1)

with ``base`` one of :data:`BASES` (the thesis PD, or the PD scheduled by submergence, both
computed from the observation's gimbal and submergence entries as in
:mod:`gyro_env.agents.baselines.controllers`) and ``scale`` the correction's authority in the env's
action units (torque / ``max_torque_Nm``). A policy whose output is zero is the base
controller, so a freshly initialized SB3 policy (its action head starts near zero) is the
PD from the first episode and exploration happens around it.

Two places apply the same rule, so that training and evaluation agree:

* :class:`ResidualVecEnv`, an SB3 ``VecEnvWrapper`` put directly over the raw vector env
  (beneath ``VecNormalize``, so that the base sees the unnormalized observation);
* :class:`~gyro_env.agents.learned.saved.Agent`, whose ``agent.json`` records the residual
  (``{"base": ..., "scale": ...}``) and whose ``predict`` adds the base again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BASES", "Residual", "ResidualVecEnv", "residual_from_json"]

#: the base controllers a residual policy can sit on
BASES = ("pd", "pd_scheduled")


@dataclass(frozen=True)
class Residual:
    """A residual's base controller (one of :data:`BASES`) and the correction's scale
    (0 < scale <= 2, in action units)."""

    base: str = "pd_scheduled"
    scale: float = 1.0

    def __post_init__(self) -> None:
        from gyro_env.params import check_choice, check_number
        check_choice("residual base", self.base, choices=BASES)
        object.__setattr__(self, "scale", check_number("residual scale", self.scale,
                                                       high=2.0, finite=True))

    def controller(self, env_or_cfg):
        """The base controller for an env (or its ``EngineConfig``)."""
        from gyro_env.agents.baselines.controllers import PDController, ScheduledPD
        if self.base == "pd":
            return PDController.thesis(env_or_cfg)
        return ScheduledPD(env_or_cfg)

    def combine(self, base_action: np.ndarray, correction: np.ndarray) -> np.ndarray:
        """``clip(base + scale * correction, -1, 1)`` (float32, the env's action dtype)."""
        a = np.asarray(base_action, np.float64) + self.scale * np.asarray(correction,
                                                                          np.float64)
        return np.clip(a, -1.0, 1.0).astype(np.float32)

    def to_json(self) -> dict:
        return {"base": self.base, "scale": float(self.scale)}


def residual_from_json(d) -> Residual | None:
    """A :class:`Residual` from its ``agent.json`` / settings form (``None`` stays
    ``None``); a ``ValueError`` naming the field for anything else."""
    if d is None:
        return None
    if isinstance(d, Residual):
        return d
    if not isinstance(d, dict) or set(d) - {"base", "scale"}:
        raise ValueError("residual must be an object with 'base' and optionally 'scale'")
    return Residual(d.get("base", "pd_scheduled"), d.get("scale", 1.0))


def _vec_env_wrapper():
    from stable_baselines3.common.vec_env import VecEnvWrapper
    return VecEnvWrapper


def ResidualVecEnv(venv, residual: Residual, cfg):
    """``venv`` (an SB3 ``VecEnv`` of raw observations) whose actions are corrections
    to ``residual``'s base controller, built for the env configuration ``cfg``."""
    base_cls = _vec_env_wrapper()

    class _ResidualVecEnv(base_cls):
        def __init__(self):
            super().__init__(venv)
            self.residual = residual
            self.base = residual.controller(cfg)
            self._obs = None

        def reset(self):
            self._obs = self.venv.reset()
            return self._obs

        def step_async(self, actions):
            base, _ = self.base.predict(self._obs)
            self.venv.step_async(self.residual.combine(base, actions))

        def step_wait(self):
            obs, rew, dones, infos = self.venv.step_wait()
            self._obs = obs                      # same-step autoreset: the next episode's
            return obs, rew, dones, infos

    return _ResidualVecEnv()
