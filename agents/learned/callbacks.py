"""What a training run does besides learning: the validation on fixed sea states
(:class:`EvalOnGrid`: Hs 2 m, 15 m, Tp :data:`VALIDATION_TPS` on validation seeds), the
callbacks that keep the validation-best policy and the checkpoints a killed run continues
from (:func:`make_callbacks`, :func:`save_checkpoint`, :func:`latest_checkpoint`), and the
learning curve's plot."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from gyro_env._util.optional import require
from gyro_env.seeds import VALIDATION_SEED_BASE


VALIDATION_TPS = (5.0, 6.5, 8.0)


class EvalOnGrid:
    """Mean episode reward and MPM wire angle of a policy on the validation sea states
    (Hs 2 m, 15 m, Tp 5.0 / 6.5 / 8.0 s, seeds apart from training and test, 300 s)."""

    def __init__(self, env_kwargs: dict, episode_s: float = 300.0):
        from gyro_env.agents.studies.evaluation import sea_state_grid
        self.cases = sea_state_grid(VALIDATION_TPS, n_seeds=1, seed_base=VALIDATION_SEED_BASE)
        self.env_kwargs = {k: v for k, v in env_kwargs.items()
                           if k not in ("hs_range", "submergence_range", "episode_s")}
        self.episode_s = episode_s

    def __call__(self, predictor) -> tuple[float, float]:
        from gyro_env.envs.vector import MonopileCMGVectorEnv

        from gyro_env.agents.episodes import rollout
        venv = MonopileCMGVectorEnv(len(self.cases), episode_s=self.episode_s, **self.env_kwargs)
        opts = {"hs": [c.hs for c in self.cases], "tp": [c.tp for c in self.cases],
                "wave_seed": [c.seed for c in self.cases],
                "submergence_m": [c.submergence_m for c in self.cases]}
        eps = rollout(venv, predictor, seed=0, options=opts)
        return (float(np.mean([e.total_reward for e in eps])),
                float(np.mean([e.mpm("wire_angle_deg") for e in eps])))


def make_callbacks(out: Path, env_kwargs: dict, eval_every: int, ckpt_every: int, n_envs: int,
                   venv_norm, algo: str, policy_name: str = "MlpPolicy", residual=None,
                   resumed: dict | None = None, elapsed_s: float = 0.0):
    """The validation callback (keeps the validation-best policy in ``out/best`` in the safe
    agent format) and the checkpoint callback (``out/checkpoints/step-<n>``: SB3's
    pickle-based model file, the normalization's statistics and the validation records so
    far, for resuming only). ``resumed``: a checkpoint's state to continue from."""
    from stable_baselines3.common.callbacks import BaseCallback

    from gyro_env.agents.learned.saved import Agent, save_agent

    evaluator = EvalOnGrid(env_kwargs)
    resumed = resumed or {}

    class GridEval(BaseCallback):
        def __init__(self):
            super().__init__()
            self.records: list[tuple] = [tuple(r) for r in resumed.get("records", [])]
            self.best = resumed.get("best", -np.inf)
            self.t0 = time.time() - elapsed_s

        def _evaluate(self):
            agent = Agent(self.model.policy, venv_norm, env_kwargs, residual=residual)
            r, mpm = evaluator(agent)
            self.records.append((self.num_timesteps, r, mpm, time.time() - self.t0))
            self.logger.record("eval/mean_reward", r)
            self.logger.record("eval/mpm_wire_deg", mpm)
            if r > self.best:
                self.best = r
                save_agent(out / "best", self.model, venv_norm, algo=algo, env_kwargs=env_kwargs,
                           policy_name=policy_name, residual=residual,
                           metadata={"num_timesteps": int(self.num_timesteps),
                                     "validation_reward": r, "validation_mpm_wire_deg": mpm})
            np.savez(out / "evaluations.npz", records=np.array(self.records))

        def _on_training_start(self):
            if not resumed:
                self._evaluate()

        def _on_step(self) -> bool:
            if self.n_calls % max(1, eval_every // n_envs) == 0:
                self._evaluate()
            return True

    class Checkpoint(BaseCallback):
        def _on_step(self) -> bool:
            if self.n_calls % max(1, ckpt_every // n_envs) == 0:
                save_checkpoint(out, self.model, venv_norm,
                                {"num_timesteps": int(self.model.num_timesteps),
                                 "elapsed_s": time.time() - grid.t0,
                                 "records": [list(map(float, r)) for r in grid.records],
                                 "best": float(grid.best)})
            return True

    grid = GridEval()
    return grid, Checkpoint()


CHECKPOINTS = "checkpoints"


def save_checkpoint(out: Path, model, norm, state: dict) -> Path:
    """``out/checkpoints/step-<n>``: the model (SB3's own file), the normalization's running
    statistics and ``state.json`` (written last: a folder without it is incomplete), then the
    older checkpoints removed."""
    folder = out / CHECKPOINTS / f"step-{state['num_timesteps']:012d}"
    folder.mkdir(parents=True, exist_ok=True)
    model.save(folder / "model.zip")
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        model.save_replay_buffer(folder / "replay_buffer.pkl")
    if norm is not None:
        np.savez(folder / "normalization.npz", obs_mean=norm.obs_rms.mean,
                 obs_var=norm.obs_rms.var, obs_count=norm.obs_rms.count,
                 ret_mean=norm.ret_rms.mean, ret_var=norm.ret_rms.var,
                 ret_count=norm.ret_rms.count)
    tmp = folder / "state.json.tmp"
    tmp.write_text(json.dumps(state) + "\n")
    tmp.replace(folder / "state.json")
    import shutil
    for old in (out / CHECKPOINTS).iterdir():
        if old != folder and old.name.startswith("step-"):
            shutil.rmtree(old, ignore_errors=True)
    return folder


def latest_checkpoint(out: Path) -> Path | None:
    """The newest complete checkpoint in a run folder (``state.json`` present), or None."""
    found = sorted(d for d in (out / CHECKPOINTS).glob("step-*")
                   if (d / "state.json").is_file() and (d / "model.zip").is_file()) \
        if (out / CHECKPOINTS).is_dir() else []
    return found[-1] if found else None


def learning_curve(out: Path, records: np.ndarray, pd_reward: float, pd_mpm: float,
                   title: str) -> None:
    """``learning_curve.png``: validation reward and MPM wire angle against steps."""
    if records.size == 0:
        return
    matplotlib = require("matplotlib", "the learning-curve plot")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ax[0].plot(records[:, 0], records[:, 1], "o-", ms=3, label="agent")
    ax[0].axhline(pd_reward, color="k", ls="--", lw=1, label="thesis PD")
    ax[0].set_ylabel("mean episode reward (validation)")
    ax[1].plot(records[:, 0], records[:, 2], "o-", ms=3, label="agent")
    ax[1].axhline(pd_mpm, color="k", ls="--", lw=1, label="thesis PD")
    ax[1].set_ylabel("MPM wire angle (deg, validation)")
    for a in ax:
        a.set_xlabel("environment steps")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "learning_curve.png", dpi=110)
    plt.close(fig)


def json_safe(obj):
    """Settings for config files: callables (schedules) by their YAML value, tuples as lists."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, type):
        return f"{obj.__module__}.{obj.__qualname__}"
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


def write_json(path: Path, data: dict) -> None:
    path.write_text(json.dumps(json_safe(data), indent=1) + "\n")
