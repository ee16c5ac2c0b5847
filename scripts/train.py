#!/usr/bin/env python
"""Train a PPO, SAC or recurrent PPO gimbal controller on MonopileCMG-v1 (Stable-Baselines3
and, for ``recurrentppo``, its contrib package's LSTM policy).

Hyperparameters come from an RL-Zoo-style YAML file (the shipped
``gyro_env/agents/hyperparams/{algo}.yml`` by default; the top-level key is the env id),
which RL Zoo's own trainer also reads::

    python -m rl_zoo3.train --algo ppo --gym-packages gyro_env \\
        --env gyro_env/MonopileCMG-v1 --conf-file agents/hyperparams/ppo.yml

Keys understood as RL Zoo does (:mod:`gyro_env.agents.learned.training`): ``n_envs``,
``n_timesteps``, ``policy``, ``normalize``, ``policy_kwargs`` (parsed as literals, never
evaluated), ``env_kwargs``, ``lin_<x>`` schedules; the rest go to the algorithm. Training
runs on the native vector env (``VecMonitor``, ``VecNormalize`` when ``normalize``), with an
evaluation callback on a fixed validation set (Hs 2 m, 15 m, Tp 5.0/6.5/8.0 s, validation
seeds, 300 s), checkpoints, a progress bar, TensorBoard logs when tensorboard is installed,
and ``torch.set_num_threads(1)`` unless ``--threads``.

The run folder (``--out``, default ``results/train/<algo>_<name>`` under the current
directory) is written as a whole when training ends: ``agent.json`` + ``policy.safetensors``
(the final policy, in the format that runs no code when loaded), ``best/`` (the
validation-best policy, same format), ``config.yaml`` (the resolved settings),
``command.txt``, ``training.json`` (executed steps, time, fps, validation figures),
``evaluations.npz``, ``learning_curve.png`` and ``checkpoints/`` (the last checkpoint:
SB3's pickle-based model file and the run's records, for resuming only).

A run that is killed (or whose session ends) leaves its partial folder beside ``--out``; the
same command run again continues it from its last checkpoint (``--checkpoint-every``) with
its step count, schedules, normalization and validation records intact (new episodes are
drawn, so a resumed run is not bit for bit an uninterrupted one); ``training.json`` says
from which step. DAgger runs (``--teacher``) start over.

``--residual pd_scheduled`` learns a correction to the scheduled PD
(:mod:`gyro_env.agents.learned.residual`): the env gets ``clip(PD + scale * policy, -1, 1)``, so
the first policy is the PD itself; the saved agent records it and adds the PD again when it
acts.

``--teacher mpc`` starts PPO from a student of the preview MPC (DAgger,
:mod:`gyro_env.agents.learned.imitation`; ``imitation.json`` in the run folder): the student's
weights and observation normalization are the policy's start, ``--critic-warmup`` steps of
RL with the actor frozen teach the critic its values, and the rest of ``--timesteps`` fine-
tunes both. The validation-best policy (``best/``) may be the student itself.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from gyro_env import cli
from gyro_env.agents.learned.training import (ENV_ID, TRAINABLE, TrainSettings, train)
from gyro_env.agents.learned.callbacks import json_safe


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg train", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--algo", choices=list(TRAINABLE), required=True)
    ap.add_argument("--conf-file", default=None,
                    help="RL-Zoo YAML (default: the shipped hyperparams/<algo>.yml)")
    ap.add_argument("--name", default="thesis_cmg", type=cli.plain_name,
                    help="run name (a plain name): results/train/<algo>_<name>")
    cli.add_output_args(ap, None, "run folder (overrides --name's results/train/<algo>_<name>)")
    ap.add_argument("--seed", type=cli.seed, default=0, help="0 to 2**32 - 1")
    ap.add_argument("--timesteps", type=cli.timesteps, default=None, help="override n_timesteps")
    ap.add_argument("--n-envs", type=cli.n_envs, default=None)
    ap.add_argument("--env", type=cli.env_id, default=ENV_ID, metavar="ENV_ID",
                    help="the env to train in: MonopileCMG-v1 (today's physics, default) or "
                         "MonopileCMG-v0 (the thesis' model), with or without 'gyro_env/'; "
                         "the YAML's entry of that id is used")
    ap.add_argument("--env-kwargs", default=None,
                    help="JSON dict merged over the YAML's env_kwargs, e.g. '{\"spin_momentum_scale\": 3}'")
    ap.add_argument("--eval-every", type=cli.positive_int, default=50_000,
                    help="env steps between evaluations")
    ap.add_argument("--checkpoint-every", type=cli.positive_int, default=200_000)
    ap.add_argument("--threads", type=cli.positive_int, default=1, help="torch threads")
    ap.add_argument("--device", type=cli.torch_device, default="cpu",
                    help="torch device: cpu, cuda, cuda:N, mps or auto")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--residual", choices=["pd", "pd_scheduled"], default=None,
                    help="learn a correction to this controller: the env gets "
                    "clip(base + scale * policy, -1, 1), so learning starts at the base "
                    "(gyro_env.agents.learned.residual)")
    ap.add_argument("--residual-scale", type=cli.positive_float, default=1.0,
                    help="the correction's authority in action units (0 < scale <= 2)")
    im = ap.add_argument_group(
        "imitation first", "start from a student of a model-based teacher (DAgger; "
        "gyro_env.agents.learned.imitation), then fine-tune with RL (PPO only)")
    im.add_argument("--teacher", choices=["mpc", "lqr"], default=None,
                    help="the teacher: the preview MPC with the env's wave sensor, or the LQR")
    im.add_argument("--student", default=None, metavar="AGENT",
                    help="start from this saved student (an agent folder of the same policy "
                    "shape, e.g. a run's student/) instead of running DAgger")
    im.add_argument("--teacher-episodes", type=cli.positive_int, default=32,
                    help="episodes per DAgger round")
    im.add_argument("--teacher-episode-s", type=cli.positive_float, default=300.0,
                    help="length of the teacher's episodes (s)")
    im.add_argument("--dagger-rounds", type=cli.positive_int, default=3,
                    help="rounds (1 = behaviour cloning only)")
    im.add_argument("--teacher-workers", type=cli.positive_int, default=1,
                    help="processes collecting the teacher's episodes")
    im.add_argument("--student-log-std", type=cli.finite_float, default=-3.0,
                    help="log standard deviation of the fine-tuning's exploration noise "
                    "around the student (the YAML's log_std_init is for a policy from scratch)")
    im.add_argument("--fine-tune-lr-scale", type=cli.positive_float, default=0.1,
                    help="the YAML's learning rate times this for the fine-tuning")
    im.add_argument("--critic-warmup", type=cli.nonnegative_int, default=0,
                    help="env steps of RL with the cloned actor frozen, so the critic "
                    "learns its values before the actor moves (part of --timesteps)")
    return ap.parse_args(argv)


def settings(args: argparse.Namespace) -> TrainSettings:
    """The parsed flags as the library's :class:`TrainSettings` (same names)."""
    from dataclasses import fields
    kw = {f.name: getattr(args, f.name) for f in fields(TrainSettings) if hasattr(args, f.name)}
    kw.update(env_kwargs=cli.json_object(args.env_kwargs, "--env-kwargs"), progress=not args.no_progress)
    return TrainSettings(**kw)


def main(argv=None) -> Path:
    out, info = train(settings(parse(argv)))
    print(json.dumps(json_safe(info), indent=1))
    print(f"run folder: {out}")
    return out


if __name__ == "__main__":
    cli.script_main(main)
