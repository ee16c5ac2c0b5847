"""The native vector form of ``MonopileCMG-v1`` and ``-v0``: ``num_envs`` episodes in one compiled engine.

``gym.make_vec("MonopileCMG-v1", num_envs=N)`` builds it (the id's ``vector_entry_point``);
it takes the single environment's keyword arguments. Sub-environment ``i`` draws its
episodes from its own generator, seeded with ``seed + i`` by ``reset(seed=seed)`` as
Gymnasium's ``SyncVectorEnv`` does, so ``N`` single environments reset with seeds
``seed, seed + 1, ...`` see the same sea states and give the same observations bit for bit.

``reset(options=...)`` takes the single env's options (``hs``, ``tp``, ``wave_seed``,
``submergence_m``), each a number for all sub-environments or a sequence of one per
sub-environment, and ``reset_mask`` to reset only some (never one that has not had an
episode yet: the first reset resets them all).

Autoreset: ``autoreset_mode="next_step"`` (Gymnasium's default: the step after an episode
ends resets that sub-environment and returns its first observation with reward 0) or
``"same_step"`` (the finished episode's last observation and info go to
``info["final_obs"]`` / ``info["final_info"]`` and the new episode's first observation is
returned at once; what Stable-Baselines3 expects, see :class:`gyro_env.agents.learned.sb3.SB3VecEnv`).
"""

from __future__ import annotations

import copy

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from gyro_env.engine.engine import Engine
from gyro_env.engine.config import check_reset_options, draw_episode
from gyro_env.envs.monopile import (DEFAULT_HS_RANGE, action_space, check_action, engine_config,
    episode_ranges, observation_space)
from gyro_env.params import MAX_NUM_ENVS, check_int, check_seed, max_submergence_m

#: episodes one vector env with a predicting sensor (radar, buoys) steps together: a reset
#: of all of them solves up to that many predictors (~0.1-0.2 s each)
MAX_SENSOR_ENVS = 128

__all__ = ["MonopileCMGVectorEnv"]

_MODES = {"next_step": AutoresetMode.NEXT_STEP, "same_step": AutoresetMode.SAME_STEP,
          AutoresetMode.NEXT_STEP: AutoresetMode.NEXT_STEP,
          AutoresetMode.SAME_STEP: AutoresetMode.SAME_STEP}


class MonopileCMGVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`gyro_env.envs.monopile.MonopileCMGEnv` stepped together in
    compiled code (``prange`` over the episodes from 64 on). ``info`` holds per-episode
    arrays: time, wire angle, gripper force, pile and gimbal angles, gimbal rate, CMG
    moment, surface elevation, submergence, the rate-limit and end-stop flags, the reward
    terms, the saturation flags, and the preview (``preview_elevation_m``, what went into
    the observation) with its stated std (``preview_std_m``), ``(num_envs, n_horizons)``;
    ``wave_sensor="radar"``/``"buoy"`` as in the single env."""

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, *, autoreset_mode="next_step",
                 render_mode: str | None = None, **kwargs):
        n = check_int("num_envs", num_envs, low=1, high=MAX_NUM_ENVS + 1)
        if autoreset_mode not in _MODES:
            raise ValueError(f"autoreset_mode must be 'next_step' or 'same_step'; "
                             f"got {autoreset_mode!r}")
        if render_mode is not None:
            raise ValueError("the vector env does not render; render a single env "
                             "(render_mode='rgb_array')")
        self._configure(**kwargs)
        if self.cfg.wave_prediction is not None and n > MAX_SENSOR_ENVS:
            raise ValueError(f"num_envs must be at most {MAX_SENSOR_ENVS} with a radar or buoys "
                             f"(each episode's sea state costs its predictor a solve at reset); "
                             f"got {n}")
        self.num_envs = n
        self.autoreset_mode = _MODES[autoreset_mode]
        self.metadata = dict(self.metadata, autoreset_mode=self.autoreset_mode)
        self.render_mode = None
        self.single_action_space = action_space(self.cfg)
        self.single_observation_space = observation_space(self.cfg)
        self.action_space = batch_space(self.single_action_space, n)
        self.observation_space = batch_space(self.single_observation_space, n)
        self.obs_layout = self.cfg.obs_layout          # names, scales, units of the entries
        self.obs_names = self.obs_layout.names
        self.engine = Engine(self.cfg, n)
        self._rngs = [seeding.np_random(None)[0] for _ in range(n)]
        self._needs_reset = np.zeros(n, np.bool_)
        self._ever_reset = np.zeros(n, np.bool_)        # an env never reset has no episode
        self._n_sat = np.zeros(n, np.int64)
        self._started = False
        self._act = np.zeros((n, self.cfg.n_actions))

    # -- the model's side (the 3-D vector env overrides these) ---------------------------
    def _configure(self, *, hs_range=DEFAULT_HS_RANGE, submergence_range=None,
                   **kwargs) -> None:
        """Check the arguments; set ``cfg`` and what a reset draws from."""
        self.cfg = engine_config(**kwargs)
        self.hs_range, self.submergence_range = episode_ranges(self.cfg, hs_range,
                                                               submergence_range)

    def _draw_spec(self, rng: np.random.Generator, options: dict | None):
        return draw_episode(rng, self.hs_range, self.submergence_range, options,
                            max_submergence=max_submergence_m(self.cfg.params))

    _action_what = None              # what the actions are, for check_action's message

    # -- helpers -------------------------------------------------------------------------
    def _draw(self, i: int, options: dict | None, rng: np.random.Generator):
        """Sub-env ``i``'s next episode drawn with ``rng`` and prepared; nothing changes."""
        if options:
            options = {k: (v[i] if isinstance(v, (list, tuple, np.ndarray)) else v)
                       for k, v in options.items()}
        spec = self._draw_spec(rng, options)
        return spec, self.engine.prepare(spec)

    def _load(self, i: int, options: dict | None) -> None:
        spec, prep = self._draw(i, options, self._rngs[i])
        self.engine.load(i, spec, prep)
        self._n_sat[i] = 0

    def _infos(self, saturated: np.ndarray) -> dict:
        eng = self.engine
        info = eng.info_arrays()
        info["action_saturated"] = saturated
        info["n_action_saturated"] = self._n_sat.copy()
        return info

    # -- VectorEnv API ---------------------------------------------------------------------
    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        """Reset all sub-environments (or those in ``options["reset_mask"]``). A refused
        reset raises before any sub-environment changes."""
        n = self.num_envs
        rngs = self._rngs
        if seed is not None:
            if isinstance(seed, (list, tuple, np.ndarray)):
                seeds = [check_seed(f"seed[{i}]", s) for i, s in enumerate(seed)]
                if len(seeds) != n:
                    raise ValueError(f"seed must be an int or {n} seeds; got {len(seeds)}")
            else:
                base = check_seed("seed", seed)
                seeds = [base + i for i in range(n)]
            rngs = [seeding.np_random(s)[0] for s in seeds]
        if options is not None and not isinstance(options, dict):
            check_reset_options(options)            # raises the TypeError
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is not None:
            m = np.asarray(mask)
            if m.dtype != np.bool_ or m.shape != (n,):
                raise ValueError(f"reset_mask must be {n} booleans (one per env); got {mask!r}")
            never = np.flatnonzero(~m & ~self._ever_reset)
            if never.size:
                raise ValueError(f"reset_mask leaves envs {never.tolist()} without an episode: "
                                 "they were never reset, and a step would run them "
                                 "uninitialized (the first reset must reset every env)")
            idx = np.flatnonzero(m)
        else:
            idx = np.arange(n)
        for key, v in options.items():
            if isinstance(v, (list, tuple, np.ndarray)) and len(v) != n:
                raise ValueError(f"reset option {key} holds {len(v)} values for {n} envs")
        # draw and prepare every episode first (on copies of the generators), then commit
        trial = list(rngs)
        for i in idx:
            trial[i] = copy.deepcopy(rngs[i])
        drawn = {int(i): self._draw(int(i), options, trial[i]) for i in idx}
        self._rngs = trial
        for i, (spec, prep) in drawn.items():
            self.engine.load(i, spec, prep)
            self._n_sat[i] = 0
        self._needs_reset[idx] = False
        self._ever_reset[idx] = True
        self._started = True
        return self.engine.obs.astype(np.float32), self._infos(np.zeros(n, np.bool_))

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = check_action(actions, self._act.size, self._action_what).reshape(self._act.shape)
        eng = self.engine
        saturated = np.any(np.abs(a) > 1.0, axis=1)
        self._n_sat += saturated
        self._act[:] = a
        if self.autoreset_mode == AutoresetMode.NEXT_STEP and self._needs_reset.any():
            active = ~self._needs_reset
            eng.step(self._act, active)
            restart = np.flatnonzero(self._needs_reset)
            for i in restart:
                self._load(int(i), None)
            saturated[restart] = False
        else:
            eng.step(self._act)
            restart = np.zeros(0, np.int64)
        terminated = eng.terminated.copy()
        truncated = eng.k >= self.cfg.max_steps
        reward = eng.reward.copy()
        terminated[restart] = False
        truncated[restart] = False
        reward[restart] = 0.0
        done = terminated | truncated
        obs = eng.obs.astype(np.float32)
        infos = self._infos(saturated)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            self._needs_reset = done
        elif done.any():
            final_obs, final_info = obs, infos
            for i in np.flatnonzero(done):
                self._load(int(i), None)
            obs = eng.obs.astype(np.float32)
            infos = self._infos(saturated)
            infos["final_obs"] = np.where(done[:, None], final_obs, 0.0).astype(np.float32)
            infos["_final_obs"] = done
            infos["final_info"] = final_info
            infos["_final_info"] = done
        return obs, reward, terminated, truncated, infos

    def close_extras(self, **kwargs):
        pass
