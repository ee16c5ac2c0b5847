#!/usr/bin/env python
"""What a trained agent does differently from the PD: rate limit, gimbal range, phase of its
moment, and how much it leans on the wave sensor.

On the thesis sweep's Tp 5.0, 6.5 and 8.0 s (Hs 2 m, 15 m, held-out seeds, 1800 s) it runs
the agent, the PD, and the agent with its wave-sensor entries blanked (the elevation, its
rate and the preview set to zero before normalization: an agent that still works is not
using the sensor), and prints per controller: MPM wire angle, time at the rate limit, the
99th percentile of the gimbal offset, and the correlation of the CMG moment with the pile's
tilt and tilt rate (a moment against the rate is damping; against the tilt, stiffness).

    monopile-cmg agent-analysis ppo_thesis_cmg
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from gyro_env import cli
from gyro_env.agents.baselines.controllers import PDController
from gyro_env.agents.episodes import rollout
from gyro_env.agents.studies.evaluation import sea_state_grid
from gyro_env.agents.learned.saved import OBS_KWARGS, load_agent
from gyro_env.envs.vector import MonopileCMGVectorEnv


class Blind:
    """The agent with the wave-sensor entries of its observation set to zero."""

    def __init__(self, agent, first: int = 9):
        self.agent, self.first = agent, first

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        o = np.array(obs, copy=True)
        o[..., self.first:] = 0.0
        return self.agent.predict(o, state, episode_start, deterministic)


def stats_of(eps) -> dict:
    out = {"mpm_wire_deg": [], "time_at_rate_limit": [], "gimbal_p99_deg": [],
           "corr_moment_tilt": [], "corr_moment_tilt_rate": []}
    for ep in eps:
        s = {k: np.asarray(v, float)[400:] for k, v in ep.series.items()}
        rate = np.gradient(s["pile_angle_deg"], ep.dt)
        out["mpm_wire_deg"].append(ep.mpm("wire_angle_deg"))
        out["time_at_rate_limit"].append(float(s["at_rate_limit"].mean()))
        out["gimbal_p99_deg"].append(float(np.percentile(np.abs(s["gimbal_angle_deg"]), 99)))
        out["corr_moment_tilt"].append(float(np.corrcoef(s["cmg_moment_kNm"], s["pile_angle_deg"])[0, 1]))
        out["corr_moment_tilt_rate"].append(float(np.corrcoef(s["cmg_moment_kNm"], rate)[0, 1]))
    return out


def main(argv=None) -> dict:
    ap = cli.ArgumentParser(prog="monopile-cmg agent-analysis", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("agent", help="a shipped agent's name or an agent folder")
    ap.add_argument("--duration", type=cli.duration_s, default=1800.0)
    ap.add_argument("--spin-momentum-scale", type=cli.positive_float, default=1.0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    agent = load_agent(args.agent)
    obs_kw = {k: agent.env_kwargs[k] for k in OBS_KWARGS if k in agent.env_kwargs}
    cases = sea_state_grid((5.0, 6.5, 8.0), n_seeds=1)
    opts = {"hs": [c.hs for c in cases], "tp": [c.tp for c in cases],
            "wave_seed": [c.seed for c in cases], "submergence_m": 15.0}

    physics = agent.physics_kwargs           # everyone in the physics the agent was trained in

    def run(ctrl, **kw):
        v = MonopileCMGVectorEnv(len(cases), episode_s=args.duration,
                                 spin_momentum_scale=args.spin_momentum_scale, **physics, **kw)
        return stats_of(rollout(v, ctrl, seed=0, options=opts))

    pd_env = MonopileCMGVectorEnv(1, spin_momentum_scale=args.spin_momentum_scale, **physics)
    res = {"tps": [c.tp for c in cases],
           "PD": run(PDController.thesis(pd_env)),
           "agent": run(agent, **obs_kw)}
    if obs_kw.get("wave_sensor") or obs_kw.get("wave_preview_s"):
        res["agent, wave sensor blanked"] = run(Blind(agent), **obs_kw)
    for name, r in res.items():
        if name == "tps":
            continue
        print(f"{name:28s} MPM wire {np.round(r['mpm_wire_deg'], 2)}  at rate limit "
              f"{np.round(r['time_at_rate_limit'], 2)}  |gimbal| p99 {np.round(r['gimbal_p99_deg'], 0)} deg  "
              f"corr(M, tilt) {np.round(r['corr_moment_tilt'], 2)}  corr(M, tilt rate) "
              f"{np.round(r['corr_moment_tilt_rate'], 2)}")
    if args.json:
        from pathlib import Path
        Path(args.json).write_text(json.dumps(res, indent=1))
    return res


if __name__ == "__main__":
    cli.script_main(main)
