"""A model-based teacher for a learned policy: behaviour cloning and DAgger from the preview
MPC (or the LQR), before reinforcement learning fine-tunes the policy.

The teacher (:class:`gyro_env.agents.baselines.mpc.PreviewMPC`) acts from the same observation the
policy gets, plus the sea state (Hs, Tp) an operator has from the forecast, which the
policy is not told. DAgger (Ross, Gordon & Bagnell 2011) in rounds:

* round 0 -- the teacher drives every episode; its actions label the observations it meets;
* round k > 0 -- each episode is driven by the teacher with probability ``beta**k`` and
  by the current student otherwise, and the teacher labels every observation either way,
  so the data cover the states the student itself reaches;
* after each round the student is fitted to all the data so far (mean-squared error of its
  deterministic action, the Gaussian's mean, to the teacher's action in the env's units)
  and scored on the validation sea states (:class:`gyro_env.agents.learned.training.EvalOnGrid`).

The observation normalization the policy sees is fixed from round 0's data (the teacher's
states) and handed to the RL fine-tuning with the weights. Collection runs episodes in a
:class:`gyro_env.envs.vector.MonopileCMGVectorEnv` on the training distribution of the env
arguments, seeded per batch, on worker processes when asked
(:func:`gyro_env.agents._pool.map_tasks`).
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gyro_env._util.optional import require
from gyro_env.params import check_choice, check_int, check_number

__all__ = ["TEACHERS", "ImitationSettings", "make_teacher", "collect", "fit_policy",
           "dagger"]

TEACHERS = ("mpc", "lqr")


@dataclass(frozen=True)
class ImitationSettings:
    """How much the teacher is asked: ``episodes`` per round of ``episode_s`` each
    (``envs`` at a time), ``rounds`` (1 = behaviour cloning only), the teacher's share
    ``beta`` (per episode, ``beta**k`` in round k), ``epochs`` over the data after each
    round with ``batch_size`` and ``learning_rate``."""

    teacher: str = "mpc"
    episodes: int = 32
    episode_s: float = 300.0
    envs: int = 16
    rounds: int = 3
    beta: float = 0.5
    epochs: int = 30
    batch_size: int = 2048
    learning_rate: float = 1e-3
    workers: int = 1

    def __post_init__(self) -> None:
        check_choice("teacher", self.teacher, TEACHERS)
        check_int("episodes", self.episodes, low=1)
        check_number("episode_s", self.episode_s, low=1.0)
        check_int("envs", self.envs, low=1)
        check_int("rounds", self.rounds, low=1)
        check_number("beta", self.beta, low=0.0, high=1.0, strict=False)
        check_int("epochs", self.epochs, low=1)
        check_int("batch_size", self.batch_size, low=1)
        check_number("learning_rate", self.learning_rate, low=0.0)
        check_int("workers", self.workers, low=1)


def make_teacher(kind: str, venv):
    """The teacher controller for ``venv`` (its observation layout and preview)."""
    from gyro_env.agents.baselines.mpc import PreviewMPC, StateFeedback
    check_choice("teacher", kind, TEACHERS)
    return PreviewMPC(venv) if kind == "mpc" else StateFeedback(venv)


def collect(env_kwargs: dict, *, teacher: str, seed: int, n_envs: int, episode_s: float,
            student: str | None = None, beta: float = 1.0) -> tuple[np.ndarray, np.ndarray, dict]:
    """One batch of ``n_envs`` episodes: the observations met and the teacher's actions on
    them. Each episode is driven by the teacher with probability ``beta``, else by the
    ``student`` (a saved agent's folder, deterministic). Returns ``(obs, actions, stats)``
    with ``stats`` the mean MPM wire angle of the teacher-driven and student-driven
    episodes."""
    from gyro_env.envs.vector import MonopileCMGVectorEnv

    from gyro_env.agents.episodes import _start_episodes
    from gyro_env.agents.learned.saved import load_agent
    kw = {k: v for k, v in env_kwargs.items() if k != "episode_s"}
    venv = MonopileCMGVectorEnv(n_envs, episode_s=episode_s, **kw)
    tch = make_teacher(teacher, venv)
    pupil = load_agent(student) if student is not None else None
    rng = np.random.default_rng([seed, 7])
    by_teacher = rng.random(n_envs) < beta if pupil is not None else np.ones(n_envs, bool)
    obs, info = venv.reset(seed=seed)
    _start_episodes(tch, info)
    steps = venv.cfg.max_steps
    xs = np.zeros((steps, n_envs, obs.shape[1]), np.float32)
    ys = np.zeros((steps, n_envs), np.float32)
    wire = np.zeros((steps, n_envs))
    alive = np.ones(n_envs, bool)
    valid = np.zeros((steps, n_envs), bool)
    for j in range(steps):
        a, _ = tch.predict(obs)
        xs[j], ys[j], valid[j] = obs, a[:, 0], alive
        if pupil is not None and not by_teacher.all():
            s, _ = pupil.predict(obs, deterministic=True)
            a = np.where(by_teacher[:, None], a, np.clip(s, -1.0, 1.0))
        obs, _, te, tr, info = venv.step(a)
        wire[j] = info["wire_angle_deg"]
        alive &= ~(te | tr)                 # no labels from an autoreset step
    venv.close()
    from gyro_env.runs import statistics as st
    skip = min(int(round(2 * venv.cfg.ramp_s / venv.cfg.control_dt)), steps // 2)
    mpm = np.array([st.mpm(wire[skip:, i], venv.cfg.control_dt) for i in range(n_envs)])
    out = {"teacher_mpm_wire_deg": float(mpm[by_teacher].mean()) if by_teacher.any() else math.nan,
           "student_mpm_wire_deg": float(mpm[~by_teacher].mean()) if (~by_teacher).any()
           else math.nan, "teacher_episodes": int(by_teacher.sum()),
           "failures": int(getattr(tch, "failures", 0))}
    return xs[valid], ys[valid], out


def fit_policy(policy, normalizer, obs: np.ndarray, actions: np.ndarray, *, epochs: int,
               batch_size: int, learning_rate: float, seed: int) -> list[float]:
    """Fit an SB3 actor-critic policy's deterministic action (its Gaussian's mean) to the
    teacher's ``actions`` (clipped to the action box) on normalized observations; the
    critic and the log-std are left alone. Returns the mean loss per epoch."""
    th = require("torch", "behaviour cloning")
    gen = th.Generator().manual_seed(int(seed))
    x = th.as_tensor(normalizer.normalize_obs(obs).astype(np.float32))
    y = th.as_tensor(np.clip(actions, -1.0, 1.0).astype(np.float32))[:, None]
    params = [p for n, p in policy.named_parameters()
              if "value" not in n and n != "log_std"]
    opt = th.optim.Adam(params, lr=learning_rate)
    policy.set_training_mode(True)
    losses = []
    n = x.shape[0]
    for _ in range(epochs):
        perm = th.randperm(n, generator=gen)
        tot = 0.0
        for k in range(0, n, batch_size):
            idx = perm[k:k + batch_size]
            mean = policy.get_distribution(x[idx]).distribution.mean
            loss = th.mean((mean - y[idx]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
            tot += loss.item() * idx.numel()
        losses.append(tot / n)
    policy.set_training_mode(False)
    return losses


@dataclass
class DaggerResult:
    """What the imitation did: per round the data size, the losses, the teacher's and the
    student's MPM in the collected episodes and the validation figures."""

    normalizer: object
    rounds: list = field(default_factory=list)
    best_round: int = 0
    samples: int = 0
    elapsed_s: float = 0.0


def dagger(policy, env_kwargs: dict, settings: ImitationSettings, *, seed: int,
           evaluator=None, algo: str = "ppo", log=print) -> DaggerResult:
    """Train ``policy`` (an SB3 actor-critic policy, in place) by DAgger from the teacher.
    ``evaluator(agent) -> (reward, mpm)`` scores each round's student (validation seeds);
    the policy is left with the weights of the best round (highest validation reward)."""
    from gyro_env.agents._pool import map_tasks
    from gyro_env.agents.learned.saved import Agent, ObsNormalizer, save_agent
    t0 = time.time()
    batches = math.ceil(settings.episodes / settings.envs)
    sizes = [len(b) for b in np.array_split(np.arange(settings.episodes), batches)]
    obs_all: list[np.ndarray] = []
    act_all: list[np.ndarray] = []
    res = DaggerResult(normalizer=None)
    best_r, best_state = -np.inf, None
    with tempfile.TemporaryDirectory(prefix="dagger_") as tmp:
        student = None
        for k in range(settings.rounds):
            beta = settings.beta ** k
            tasks = [(env_kwargs, settings.teacher, int(seed) * 100_003 + 1000 * k + b,
                      sizes[b], settings.episode_s, student, beta) for b in range(batches)]
            t1 = time.time()
            got = map_tasks(_collect_task, tasks, workers=settings.workers)
            obs_all += [g[0] for g in got]
            act_all += [g[1] for g in got]
            if res.normalizer is None:
                x0 = np.concatenate(obs_all)
                res.normalizer = ObsNormalizer(x0.mean(0).astype(np.float64),
                                               x0.var(0).astype(np.float64), float(len(x0)))
            x, y = np.concatenate(obs_all), np.concatenate(act_all)
            t2 = time.time()
            losses = fit_policy(policy, res.normalizer, x, y, epochs=settings.epochs,
                                batch_size=settings.batch_size,
                                learning_rate=settings.learning_rate, seed=seed + k)
            rec = {"round": k, "beta": beta, "samples": int(len(x)),
                   "collect_s": t2 - t1, "fit_s": time.time() - t2, "loss": losses[-1],
                   "teacher_mpm_wire_deg": _nanmean([g[2]["teacher_mpm_wire_deg"] for g in got]),
                   "student_mpm_wire_deg": _nanmean([g[2]["student_mpm_wire_deg"] for g in got]),
                   "teacher_failures": int(sum(g[2]["failures"] for g in got))}
            if evaluator is not None:
                r, mpm = evaluator(Agent(policy, res.normalizer, env_kwargs))
                rec.update(validation_reward=r, validation_mpm_wire_deg=mpm)
                if r > best_r:
                    best_r, res.best_round = r, k
                    best_state = {n: v.detach().clone() for n, v in policy.state_dict().items()}
            res.rounds.append(rec)
            log(f"DAgger round {k}: {rec['samples']:,} samples, loss {rec['loss']:.4f}, "
                f"validation MPM {rec.get('validation_mpm_wire_deg', math.nan):.3f} deg "
                f"(teacher in its episodes {rec['teacher_mpm_wire_deg']:.3f}), "
                f"{rec['collect_s']:.0f} s + {rec['fit_s']:.0f} s")
            if k + 1 < settings.rounds:
                student = str(save_agent(Path(tmp) / f"round{k}", policy, res.normalizer,
                                         algo=algo, env_kwargs=env_kwargs))
    if best_state is not None:
        policy.load_state_dict(best_state)
    res.samples = int(sum(len(a) for a in act_all))
    res.elapsed_s = time.time() - t0
    return res


def _collect_task(env_kwargs, teacher, seed, n_envs, episode_s, student, beta):
    return collect(env_kwargs, teacher=teacher, seed=seed, n_envs=n_envs, episode_s=episode_s,
                   student=student, beta=beta)


def _nanmean(v) -> float:
    v = [x for x in v if not math.isnan(x)]
    return float(np.mean(v)) if v else math.nan
