"""Offline datasets of the classical controllers' episodes, in Minari's format (Farama's
standard for offline RL and imitation learning; the optional ``dataset`` extra).

:func:`export_dataset` runs a controller -- the preview MPC (the DAgger students' teacher)
or the scheduled PD -- for ``episodes`` episodes of ``MonopileCMG-v1`` with the given
environment settings (by default the shipped agents' training distribution with the
radar's 4 s preview: Hs 1.5-2.5 m at 15 m, Tp over the DNV range, training wave seeds) and
writes them with Minari's ``create_dataset_from_buffers`` (HDF5): observations, actions,
rewards, terminations, truncations and the environment's spec (so ``dataset.recover_environment()``
rebuilds the env). One dataset per controller, ids ``monopile-cmg/<sensor>-<controller>-v0``,
in the folder ``root`` (Minari's ``MINARI_DATASETS_PATH``)::

    import os, minari
    os.environ["MINARI_DATASETS_PATH"] = "results/dataset"
    ds = minari.load_dataset("monopile-cmg/radar4-mpc-v0")
    for ep in ds.iterate_episodes():
        ep.observations, ep.actions, ep.rewards
"""

from __future__ import annotations

import os
import time
from contextlib import contextmanager
from pathlib import Path

__all__ = ["DATASET_CONTROLLERS", "default_env_kwargs", "dataset_id", "export_dataset"]

#: controllers a dataset can be made of (the MPC with the env's own sensor)
DATASET_CONTROLLERS = ("mpc", "pd_scheduled")


def default_env_kwargs() -> dict:
    """The shipped agents' training settings (``agents/hyperparams/ppo.yml``) with the
    radar's 4 s preview: what a realistic learned agent is trained on."""
    from gyro_env.agents.learned.training import hyperparams_file, load_hyperparams
    kw = dict(load_hyperparams(hyperparams_file("ppo"))["env_kwargs"])
    kw["wave_sensor"] = "radar"
    return kw


def dataset_id(env_kwargs: dict, controller: str) -> str:
    """``monopile-cmg/<sensor><preview>-<controller>-v0``, e.g. ``radar4-mpc``."""
    sensor = env_kwargs.get("wave_sensor", False)
    name = {False: "blind", True: "exact"}.get(sensor, sensor)
    preview = env_kwargs.get("wave_preview_s") or []
    if preview:
        name += f"{max(preview):g}"
    return f"monopile-cmg/{name}-{controller.replace('_', '')}-v0"


@contextmanager
def _datasets_root(root: Path):
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(root)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def _controller(kind: str, cfg):
    from gyro_env.agents.baselines.controllers import ScheduledPD
    from gyro_env.agents.baselines.mpc import PreviewMPC
    return {"mpc": PreviewMPC, "pd_scheduled": ScheduledPD}[kind](cfg)


def export_dataset(root: str | Path, *, controllers=DATASET_CONTROLLERS, episodes: int = 8,
                   episode_s: float = 300.0, env_kwargs: dict | None = None, seed: int = 0,
                   progress: bool = True) -> dict:
    """Write one Minari dataset per controller into ``root``; returns, per dataset id, the
    episodes, steps, mean return and seconds taken. Episode ``k`` is reset with seed
    ``seed + k`` (its sea state and wave seed drawn from the env's training ranges), the
    same for every controller, so the datasets pair episode by episode."""
    from gyro_env._util.optional import require
    require("minari", "exporting a dataset (pip install 'monopile-cmg[dataset]')")
    import gymnasium as gym
    import numpy as np
    from minari import create_dataset_from_buffers
    from minari.data_collector import EpisodeBuffer

    import gyro_env  # noqa: F401  (registers the ids)

    from gyro_env.agents.episodes import _start_episodes
    kw = default_env_kwargs() if env_kwargs is None else dict(env_kwargs)
    kw["episode_s"] = float(episode_s)
    bad = [c for c in controllers if c not in DATASET_CONTROLLERS]
    if bad or not controllers:
        raise ValueError(f"controllers must be among {list(DATASET_CONTROLLERS)}; got "
                         f"{list(controllers)}")
    root = Path(root)
    summary = {}
    bar = None
    if progress:
        try:
            from tqdm.auto import tqdm
            bar = tqdm(total=len(controllers) * episodes, desc="export-dataset", unit="episode")
        except ImportError:
            bar = None
    with _datasets_root(root):
        for kind in controllers:
            t0 = time.perf_counter()
            env = gym.make("MonopileCMG-v1", **kw)
            ctrl = _controller(kind, env.unwrapped.cfg)
            buffers, returns, steps = [], [], 0
            for k in range(episodes):
                obs, info = env.reset(seed=seed + k)
                _start_episodes(ctrl, info)
                o, a, r, te, tr = [obs], [], [], [], []
                done = False
                while not done:
                    action, _ = ctrl.predict(obs)
                    obs, rew, term, trunc, info = env.step(action)
                    o.append(obs)
                    a.append(np.asarray(action, np.float32))
                    r.append(float(rew))
                    te.append(bool(term))
                    tr.append(bool(trunc))
                    done = term or trunc
                # Minari's episode: observations one longer than the steps
                buffers.append(EpisodeBuffer(
                    id=k, seed=seed + k, observations=np.asarray(o, np.float32),
                    actions=np.asarray(a, np.float32), rewards=np.asarray(r),
                    terminations=np.asarray(te), truncations=np.asarray(tr), infos={}))
                returns.append(float(np.sum(r)))
                steps += len(r)
                if bar is not None:
                    bar.update()
            did = dataset_id(kw, kind)
            create_dataset_from_buffers(
                dataset_id=did, buffer=buffers, env=env.spec, eval_env=env.spec,
                algorithm_name=_ALGORITHM[kind],
                author="MonopileCMG", code_permalink="agents/learned/dataset.py",
                description=f"{episodes} episodes of {episode_s:g} s of MonopileCMG-v1 "
                            f"under the {_ALGORITHM[kind]} with env settings {kw}; reset "
                            f"seeds {seed}..{seed + episodes - 1}",
                data_format="hdf5")
            env.close()
            summary[did] = {"controller": kind, "episodes": episodes, "steps": steps,
                            "mean_return": float(np.mean(returns)),
                            "seconds": time.perf_counter() - t0}
    if bar is not None:
        bar.close()
    return summary


_ALGORITHM = {"mpc": "preview MPC (gyro_env.agents.baselines.mpc.PreviewMPC)",
              "pd_scheduled": "scheduled PD (gyro_env.agents.baselines.controllers.ScheduledPD)"}
