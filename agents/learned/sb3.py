"""Stable-Baselines3 helpers: the vector-env adapter (saved agents: :mod:`gyro_env.agents.learned.saved`).

SB3 has no adapter for Gymnasium's native vector environments: :class:`SB3VecEnv` presents
:class:`gyro_env.envs.vector.MonopileCMGVectorEnv` (in same-step autoreset) as an SB3
``VecEnv``: ``dones = terminated | truncated``, the finished episode's last observation in
``info["terminal_observation"]`` and ``info["TimeLimit.truncated"]`` as SB3's own
``DummyVecEnv`` gives them. Wrap it in SB3's ``VecMonitor`` for episode statistics and in
``VecNormalize`` for normalization, as with any SB3 vector env.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gyro_env._util.optional import require
from gyro_env.envs.vector import MonopileCMGVectorEnv

require("stable_baselines3", "the SB3 adapter")
from stable_baselines3.common.vec_env.base_vec_env import VecEnv  # noqa: E402

__all__ = ["SB3VecEnv", "make_sb3_vec_env"]


class SB3VecEnv(VecEnv):
    """An SB3 ``VecEnv`` over the native vector environment (built from the single env's
    keyword arguments, or given as ``venv=``, which must use ``autoreset_mode='same_step'``)."""

    def __init__(self, num_envs: int = 1, *, venv: MonopileCMGVectorEnv | None = None,
                 **env_kwargs):
        if venv is None:
            venv = MonopileCMGVectorEnv(num_envs, autoreset_mode="same_step", **env_kwargs)
        elif env_kwargs:
            raise ValueError("give either venv or environment keyword arguments, not both")
        if venv.autoreset_mode.name != "SAME_STEP":
            raise ValueError("SB3VecEnv needs a vector env with autoreset_mode='same_step'")
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions = None
        self._next_seed: int | None = None

    def seed(self, seed: int | None = None):
        self._next_seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def reset(self):
        seed = self._next_seed
        if seed is None and self._seeds[0] is not None:
            seed = self._seeds[0]
        obs, infos = self.venv.reset(seed=seed)
        self._next_seed = None
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            final_obs = info["final_obs"]
            for i in np.flatnonzero(dones):
                infos[i]["terminal_observation"] = final_obs[i]
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    # attributes live on the one vector env; present them per sub-env as SB3 expects
    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs):
        return [getattr(self.venv, method_name)(*method_args, **method_kwargs)
                for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


def make_sb3_vec_env(num_envs: int = 8, *, monitor: bool = True, **env_kwargs) -> VecEnv:
    """The native vector env for SB3, with ``VecMonitor`` episode statistics by default."""
    from stable_baselines3.common.vec_env import VecMonitor
    venv = SB3VecEnv(num_envs, **env_kwargs)
    return VecMonitor(venv) if monitor else venv
