#!/usr/bin/env python
"""The environment figures of the docs (docs/img): a rendered frame and one episode of the baselines.

Runs ``MonopileCMG-v1`` at the issue's fixed sea state (Hs 2 m, Tp 7.5 s, 15 m, wave seed
1, 600 s) with the locked CMG, the passive gimbal and the thesis PD under the physical
limits, and writes ``docs/img/env_frame.png`` (``render_mode="rgb_array"`` at t = 120 s,
PD), ``docs/img/env_episode.png`` (wire angle, gimbal angle and rate, CMG moment) and
``docs/img/env3d_frame.png`` (``MonopileCMG3D-v0`` from the side and the front at t = 120 s,
the thesis ring under its PD, waves from 40 deg, cos-2s spreading s = 8).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np

import gyro_env  # noqa: F401
from gyro_env import cli
from gyro_env.agents.baselines.controllers import PDController, ZeroTorque
from gyro_env.agents.episodes import run_episode

FIXED = {"hs": 2.0, "tp": 7.5, "wave_seed": 1, "submergence_m": 15.0}


def main(argv=None) -> dict:
    ap = cli.ArgumentParser(prog="monopile-cmg env-figures", description=__doc__)
    cli.add_output_args(ap, "results/env_figures")
    args = ap.parse_args(argv)
    cli.check_out(args, command="env-figures")
    with cli.output_dir(args, "env-figures") as out:
        return _figures(out)


def _figures(out: Path) -> dict:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kw = dict(episode_s=600.0, max_episode_steps=6000)
    env = gym.make("MonopileCMG-v1", render_mode="rgb_array", **kw)
    pd = PDController.thesis(env)
    env.reset(seed=0, options=FIXED)
    obs = None
    for _ in range(1200):
        a = pd.predict(obs)[0] if obs is not None else np.zeros(1, np.float32)
        obs, *_ = env.step(a)
    plt.imsave(out / "env_frame.png", env.render())
    # the 3-D env: the single thesis ring under its PD in an oblique short-crested sea
    from gyro_env.agents.baselines.controllers import PDPerCMG
    env3 = gym.make("MonopileCMG3D-v0", render_mode="rgb_array")
    pd3 = PDPerCMG(env3)
    obs3, _ = env3.reset(seed=0, options={"hs": 2.0, "tp": 7.5, "heading_deg": 40.0,
                                          "spreading_s": 8.0, "wave_seed": 1})
    for _ in range(1200):
        obs3, *_ = env3.step(pd3.predict(obs3)[0])
    plt.imsave(out / "env3d_frame.png", env3.render())

    runs = {"locked": run_episode(gym.make("MonopileCMG-v1", cmg_mode="locked", **kw),
                                  ZeroTorque(), options=FIXED),
            "passive": run_episode(gym.make("MonopileCMG-v1", **kw), ZeroTorque(),
                                   options=FIXED),
            "PD": run_episode(gym.make("MonopileCMG-v1", **kw), pd, options=FIXED)}
    fig, ax = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    t = np.arange(6001) * runs["PD"].dt
    sl = slice(2000, 3201)
    for name, ep in runs.items():
        s = ep.series
        lab = f"{name} (MPM {ep.mpm('wire_angle_deg'):.2f} deg)"
        ax[0].plot(t[sl], s["wire_angle_deg"][sl], lw=1, label=lab)
        if name != "locked":
            ax[1].plot(t[sl], s["gimbal_angle_deg"][sl], lw=1, label=name)
            ax[2].plot(t[sl], s["gimbal_rate_rad_s"][sl], lw=1, label=name)
            ax[3].plot(t[sl], s["cmg_moment_kNm"][sl], lw=1, label=name)
    ax[0].set_ylabel("wire angle (deg)")
    ax[0].legend(fontsize=8, loc="upper right")
    ax[1].set_ylabel("gimbal offset (deg)")
    for y in (-60, 60):
        ax[1].axhline(y, color="r", lw=0.8, ls="--")
    ax[2].set_ylabel("gimbal rate (rad/s)")
    for y in (-0.3, 0.3):
        ax[2].axhline(y, color="r", lw=0.8, ls="--")
    ax[3].set_ylabel("CMG moment (kNm)")
    for y in (-1158, 1158):
        ax[3].axhline(y, color="r", lw=0.8, ls="--")
    ax[3].set_xlabel("time (s)")
    ax[1].legend(fontsize=8, loc="upper right")
    fig.suptitle("MonopileCMG-v1, Hs 2 m, Tp 7.5 s, 15 m submerged: 200-320 s of a 600 s episode "
                 "(red: the physical limits)", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "env_episode.png", dpi=110)
    res = {k: {"mpm_wire_deg": v.mpm("wire_angle_deg"),
               "time_at_rate_limit": v.fraction("at_rate_limit")} for k, v in runs.items()}
    for k, v in res.items():
        print(f"{k:8s} MPM wire {v['mpm_wire_deg']:.3f} deg, at rate limit {v['time_at_rate_limit']:.0%}")
    return res


if __name__ == "__main__":
    from gyro_env import cli
    cli.script_main(main)
