#!/usr/bin/env python
"""Train a PPO or SAC gimbal controller on MonopileCMG-v0 (Stable-Baselines3).

Hyperparameters come from an RL-Zoo-style YAML file (``agents/hyperparams/{algo}.yml`` by
default; the top-level key is the env id), which RL Zoo's own ``train.py`` also reads::

    python -m rl_zoo3.train --algo ppo --gym-packages gyro_env \\
        --env gyro_env/MonopileCMG-v0 --conf-file agents/hyperparams/ppo.yml

Keys understood here as RL Zoo does: ``n_envs``, ``n_timesteps``, ``policy``,
``normalize`` (bool, dict or a dict-string), ``policy_kwargs`` (a string evaluated with
``dict`` and ``torch.nn`` as ``nn``), ``env_kwargs``, ``lin_<x>`` schedules for
``learning_rate`` / ``clip_range``; the rest go to the algorithm. Training runs on the
native vector env through :mod:`agents.sb3` (``VecMonitor``, ``VecNormalize`` when
``normalize``), with an evaluation callback on a fixed validation set of sea states
(Hs 2 m, 15 m, Tp 5.0-8.0 s, validation wave seeds, 300 s), checkpoints, a progress bar,
TensorBoard logs when tensorboard is installed, and ``torch.set_num_threads(1)`` unless
``--threads``.

The run folder (``--out``, default ``results/train/<algo>_<name>``) holds ``model.zip``,
``vecnormalize.pkl``, ``config.yaml`` (the resolved settings), ``command.txt``,
``evaluations.npz``, ``learning_curve.png``, ``checkpoints/`` and ``best/``.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

ENV_ID = "gyro_env/MonopileCMG-v0"
ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "policy_kwargs", "env_kwargs",
            "env_wrapper", "frame_stack", "callback", "vec_env_wrapper", "monitor_kwargs")
VALIDATION_SEED_BASE = 2 ** 30 + 10_000        # held out from training, apart from the test seeds
VALIDATION_TPS = (5.0, 6.5, 8.0)


def load_hyperparams(path: Path, env_id: str = ENV_ID) -> dict:
    data = yaml.safe_load(Path(path).read_text())
    if env_id not in data:
        raise SystemExit(f"{path} has no entry for {env_id!r} (keys: {list(data)})")
    return dict(data[env_id])


def _schedule(v):
    if isinstance(v, str) and v.startswith("lin_"):
        start = float(v.split("_", 1)[1])
        return lambda progress: progress * start
    return v


def resolve(hp: dict, overrides: dict) -> tuple[dict, dict]:
    """Split the YAML entry into (run settings, algorithm kwargs)."""
    import torch.nn as nn
    hp = {**hp, **overrides}
    run = {k: hp.pop(k) for k in list(hp) if k in ZOO_KEYS}
    for unsupported in ("env_wrapper", "frame_stack", "callback", "vec_env_wrapper"):
        if unsupported in run:
            raise SystemExit(f"{unsupported} is RL-Zoo-only; not supported by scripts/train.py")
    norm = run.get("normalize", False)
    if isinstance(norm, str):
        norm = eval(norm, {"dict": dict})                    # noqa: S307 (RL Zoo's format)
    if norm is True:
        norm = {}
    run["normalize"] = norm
    pk = run.get("policy_kwargs")
    if isinstance(pk, str):
        run["policy_kwargs"] = eval(pk, {"dict": dict, "nn": nn})   # noqa: S307
    for k in ("learning_rate", "clip_range"):
        if k in hp:
            hp[k] = _schedule(hp[k])
    if "train_freq" in hp and isinstance(hp["train_freq"], list):
        hp["train_freq"] = tuple(hp["train_freq"])
    return run, hp


class EvalOnGrid:
    """Mean episode reward and MPM wire angle of the policy on the validation sea states."""

    def __init__(self, env_kwargs: dict, episode_s: float = 300.0):
        from agents.evaluation import sea_state_grid
        self.cases = sea_state_grid(VALIDATION_TPS, n_seeds=1, seed_base=VALIDATION_SEED_BASE)
        self.env_kwargs = {k: v for k, v in env_kwargs.items()
                           if k not in ("hs_range", "submergence_range", "episode_s")}
        self.episode_s = episode_s

    def __call__(self, predictor) -> tuple[float, float]:
        from agents.episodes import rollout
        from gyro_env.vector import MonopileCMGVectorEnv
        venv = MonopileCMGVectorEnv(len(self.cases), episode_s=self.episode_s, **self.env_kwargs)
        opts = {"hs": [c.hs for c in self.cases], "tp": [c.tp for c in self.cases],
                "wave_seed": [c.seed for c in self.cases],
                "submergence_m": [c.submergence_m for c in self.cases]}
        eps = rollout(venv, predictor, seed=0, options=opts)
        return (float(np.mean([e.total_reward for e in eps])),
                float(np.mean([e.mpm("wire_angle_deg") for e in eps])))


def make_callbacks(out: Path, env_kwargs: dict, eval_every: int, ckpt_every: int, n_envs: int,
                   venv_norm):
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback
    from agents.sb3 import Agent

    evaluator = EvalOnGrid(env_kwargs)

    class GridEval(BaseCallback):
        def __init__(self):
            super().__init__()
            self.records = []
            self.best = -np.inf
            self.t0 = time.time()

        def _evaluate(self):
            agent = Agent(self.model, venv_norm, env_kwargs)
            r, mpm = evaluator(agent)
            self.records.append((self.num_timesteps, r, mpm, time.time() - self.t0))
            self.logger.record("eval/mean_reward", r)
            self.logger.record("eval/mpm_wire_deg", mpm)
            if r > self.best:
                self.best = r
                (out / "best").mkdir(exist_ok=True)
                self.model.save(out / "best" / "model.zip")
                if venv_norm is not None:
                    venv_norm.save(str(out / "best" / "vecnormalize.pkl"))
            np.savez(out / "evaluations.npz", records=np.array(self.records))

        def _on_training_start(self):
            self._evaluate()

        def _on_step(self) -> bool:
            if self.n_calls % max(1, eval_every // n_envs) == 0:
                self._evaluate()
            return True

    grid = GridEval()
    ckpt = CheckpointCallback(max(1, ckpt_every // n_envs), str(out / "checkpoints"),
                              name_prefix="model", save_vecnormalize=True)
    return grid, ckpt


def learning_curve(out: Path, records: np.ndarray, pd_reward: float, pd_mpm: float, title: str):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if records.size == 0:
        return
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


def parse(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--algo", choices=["ppo", "sac"], required=True)
    ap.add_argument("--conf-file", default=None, help="YAML (default agents/hyperparams/<algo>.yml)")
    ap.add_argument("--name", default="thesis_cmg")
    ap.add_argument("--out", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timesteps", type=float, default=None, help="override n_timesteps")
    ap.add_argument("--n-envs", type=int, default=None)
    ap.add_argument("--env-kwargs", default=None,
                    help="JSON dict merged over the YAML's env_kwargs, e.g. '{\"spin_momentum_scale\": 3}'")
    ap.add_argument("--eval-every", type=int, default=50_000, help="env steps between evaluations")
    ap.add_argument("--checkpoint-every", type=int, default=200_000)
    ap.add_argument("--threads", type=int, default=1, help="torch threads")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--no-progress", action="store_true")
    return ap.parse_args(argv)


def main(argv=None) -> Path:
    args = parse(argv)
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.controllers import PDController
    from agents.sb3 import make_sb3_vec_env

    torch.set_num_threads(args.threads)
    root = Path(__file__).resolve().parents[1]
    conf = Path(args.conf_file) if args.conf_file else root / "agents" / "hyperparams" / f"{args.algo}.yml"
    hp = load_hyperparams(conf)
    overrides = {}
    if args.timesteps is not None:
        overrides["n_timesteps"] = int(args.timesteps)
    if args.n_envs is not None:
        overrides["n_envs"] = args.n_envs
    run, algo_kwargs = resolve(hp, overrides)
    env_kwargs = dict(run.get("env_kwargs") or {})
    if args.env_kwargs:
        env_kwargs.update(json.loads(args.env_kwargs))
    for k in ("hs_range", "submergence_range", "wave_preview_s"):
        if k in env_kwargs:
            env_kwargs[k] = list(env_kwargs[k])
    n_envs = int(run.get("n_envs", 1))
    total = int(run["n_timesteps"])
    out = Path(args.out) if args.out else root / "results" / "train" / f"{args.algo}_{args.name}"
    out.mkdir(parents=True, exist_ok=True)

    set_random_seed(args.seed)
    venv = make_sb3_vec_env(n_envs, **env_kwargs)
    venv.seed(args.seed)
    norm = None
    if run["normalize"] is not False:
        nk = dict(run["normalize"])
        if "gamma" in algo_kwargs:
            nk.setdefault("gamma", algo_kwargs["gamma"])
        venv = norm = VecNormalize(venv, **nk)
    tb = None
    try:
        import tensorboard  # noqa: F401
        tb = str(out / "tb")
    except ImportError:
        pass
    cls = {"ppo": PPO, "sac": SAC}[args.algo]
    model = cls(run.get("policy", "MlpPolicy"), venv, seed=args.seed, verbose=0,
                tensorboard_log=tb, device=args.device,
                policy_kwargs=run.get("policy_kwargs"), **algo_kwargs)
    resolved = {"algo": args.algo, "env_id": ENV_ID, "seed": args.seed, "n_envs": n_envs,
                "n_timesteps": total, "normalize": run["normalize"],
                "policy": run.get("policy", "MlpPolicy"),
                "policy_kwargs": hp.get("policy_kwargs"), "env_kwargs": env_kwargs,
                "hyperparams": {k: (v if not callable(v) else hp.get(k)) for k, v in algo_kwargs.items()},
                "conf_file": str(conf.relative_to(root)) if conf.is_relative_to(root) else str(conf),
                "validation": {"tps": list(VALIDATION_TPS), "seed_base": VALIDATION_SEED_BASE,
                               "hs": 2.0, "submergence_m": 15.0, "episode_s": 300.0}}
    (out / "config.yaml").write_text(yaml.safe_dump(resolved, sort_keys=False))
    (out / "command.txt").write_text("python " + " ".join(shlex.quote(a) for a in sys.argv) + "\n")
    grid, ckpt = make_callbacks(out, env_kwargs, args.eval_every, args.checkpoint_every,
                                n_envs, norm)
    t0 = time.time()
    model.learn(total, callback=[grid, ckpt], progress_bar=not args.no_progress)
    grid._evaluate()
    model.save(out / "model.zip")
    if norm is not None:
        norm.save(str(out / "vecnormalize.pkl"))
    elapsed = time.time() - t0
    pd = PDController.thesis(venv.get_attr("cfg")[0])
    pd_r, pd_mpm = EvalOnGrid(env_kwargs)(pd)
    records = np.array(grid.records)
    learning_curve(out, records, pd_r, pd_mpm,
                   f"{args.algo.upper()} {args.name}: {total:,} steps in {elapsed / 60:.1f} min")
    info = {"elapsed_s": elapsed, "fps": total / elapsed, "final_validation_reward": records[-1, 1],
            "final_validation_mpm_wire_deg": records[-1, 2], "pd_validation_reward": pd_r,
            "pd_validation_mpm_wire_deg": pd_mpm, "best_validation_reward": grid.best}
    (out / "training.json").write_text(json.dumps(info, indent=1))
    print(json.dumps(info, indent=1))
    print(f"run folder: {out}")
    return out


if __name__ == "__main__":
    main()
