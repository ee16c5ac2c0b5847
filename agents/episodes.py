"""Run a controller for whole episodes and collect the ``info`` time series.

:func:`run_episode` drives a single env; :func:`rollout` drives a vector env with one
controller call per step for all episodes together (each sub-env with its own reset
options, e.g. a grid of sea states on shared wave seeds), which is how the evaluation and
workability scripts run controllers fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gyro_env.defaults import ENV_MPM_SKIP_S

from gyro_env.runs import statistics as stats

__all__ = ["Episode", "run_episode", "rollout", "SERIES"]

SERIES = ("wire_angle_deg", "gripper_force_kN", "pile_angle_deg", "gimbal_angle_deg",
          "gimbal_rate_rad_s", "cmg_moment_kNm", "surface_elevation_m", "at_rate_limit",
          "at_end_stop")


@dataclass
class Episode:
    """Time series of one episode (``series[name]``, one value per control step after the
    reset value), its rewards and how it ended."""

    series: dict
    reward: np.ndarray
    dt: float
    terminated: bool = False
    truncated: bool = False
    meta: dict = field(default_factory=dict)

    @property
    def length(self) -> int:
        return int(self.reward.size)

    @property
    def total_reward(self) -> float:
        return float(self.reward.sum())

    def mpm(self, name: str, skip_s: float = ENV_MPM_SKIP_S) -> float:
        """Most probable maximum of a series from ``skip_s`` on (default: twice the ramp)."""
        x = np.asarray(self.series[name], float)[int(round(skip_s / self.dt)):]
        return stats.mpm(x, self.dt)

    def fraction(self, name: str, skip_s: float = ENV_MPM_SKIP_S) -> float:
        """Fraction of the time a flag series (``at_rate_limit``, ``at_end_stop``) is set."""
        x = np.asarray(self.series[name], float)[int(round(skip_s / self.dt)):]
        return float(x.mean()) if x.size else math.nan


def _start_episodes(controller, info: dict) -> None:
    """Tell a model-based controller the sea state its episodes start in (the operator's
    wave forecast: :meth:`gyro_env.agents.baselines.mpc.MomentController.start_episodes`)."""
    hook = getattr(controller, "start_episodes", None)
    if hook is not None:
        hook(info)


def run_episode(env, controller, *, seed: int | None = None, options: dict | None = None,
                max_steps: int | None = None, deterministic: bool = True) -> Episode:
    """One episode of ``controller`` (anything with an SB3-style ``predict``) in ``env``."""
    obs, info = env.reset(seed=seed, options=options)
    _start_episodes(controller, info)
    meta = {k: info[k] for k in ("hs_m", "tp_s", "wave_seed", "submergence_m")}
    rec = {k: [info[k]] for k in SERIES}
    rewards = []
    state, start = None, np.ones(1, bool)
    terminated = truncated = False
    n = 0
    while not (terminated or truncated) and (max_steps is None or n < max_steps):
        action, state = controller.predict(obs, state=state, episode_start=start,
                                           deterministic=deterministic)
        start = np.zeros(1, bool)
        obs, r, terminated, truncated, info = env.step(action)
        rewards.append(r)
        for k in SERIES:
            rec[k].append(info[k])
        n += 1
    u = env.unwrapped
    meta["final_submergence_m"] = info["submergence_m"]
    return Episode({k: np.asarray(v) for k, v in rec.items()}, np.asarray(rewards),
                   u.cfg.control_dt, bool(terminated), bool(truncated), meta)


def rollout(venv, controller, *, seed: int | None = None, options: dict | None = None,
            n_steps: int | None = None, progress: bool = False) -> list[Episode]:
    """Run every sub-env of a ``MonopileCMGVectorEnv`` (``next_step`` autoreset) for one
    episode of ``n_steps`` (default: the env's episode length) or until it ends; returns one
    :class:`Episode` per sub-env. ``options`` values may be per-env sequences."""
    n_env = venv.num_envs
    steps = n_steps or venv.cfg.max_steps
    obs, info = venv.reset(seed=seed, options=options)
    _start_episodes(controller, info)
    # the sea state as each episode started (a sub-env that ends early is autoreset, and
    # the info then describes its next episode)
    meta0 = {"hs_m": info["hs_m"].copy(), "tp_s": info["tp_s"].copy(),
             "wave_seed": np.asarray(info["wave_seed"]).copy(),
             "submergence_m": info["submergence_m"].copy()}
    final_sub = info["submergence_m"].copy()
    rec = {k: np.zeros((steps + 1, n_env)) for k in SERIES}
    for k in SERIES:
        rec[k][0] = info[k]
    rewards = np.zeros((steps, n_env))
    alive = np.ones(n_env, bool)
    length = np.full(n_env, steps)
    ended = np.zeros(n_env, bool)
    state, start = None, np.ones(n_env, bool)
    it = range(steps)
    if progress:
        from gyro_env._util.optional import progress_bar
        it = progress_bar(it, desc="rollout", unit="step", leave=False)
    for j in it:
        action, state = controller.predict(obs, state=state, episode_start=start)
        start = np.zeros(n_env, bool)
        obs, r, te, tr, info = venv.step(action)
        rewards[j] = np.where(alive, r, 0.0)
        for k in SERIES:
            rec[k][j + 1] = info[k]
        done = alive & (te | tr)
        final_sub[alive] = info["submergence_m"][alive]
        ended |= alive & te
        length[done] = j + 1
        alive &= ~done
        if not alive.any():
            break
    out = []
    dt = venv.cfg.control_dt
    for i in range(n_env):
        m = length[i]
        ser = {k: rec[k][: m + 1, i].copy() for k in SERIES}
        for k in ("at_rate_limit", "at_end_stop"):
            ser[k] = ser[k].astype(bool)
        meta = {"hs_m": float(meta0["hs_m"][i]), "tp_s": float(meta0["tp_s"][i]),
                "wave_seed": int(meta0["wave_seed"][i]),
                "submergence_m": float(meta0["submergence_m"][i]),
                "final_submergence_m": float(final_sub[i])}
        out.append(Episode(ser, rewards[:m, i].copy(), dt, bool(ended[i]),
                           bool(not ended[i] and m == venv.cfg.max_steps), meta))
    return out
