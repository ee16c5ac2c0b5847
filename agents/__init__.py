"""Controllers for ``MonopileCMG-v1`` (and ``-v0``): the thesis' PD, the passive gimbal, trained agents,
and the helpers that run, evaluate and train them.

Installed as ``gyro_env.agents`` (the repository's ``agents/`` folder). Importing this
package needs no RL library; :mod:`~gyro_env.agents.learned.sb3`, :mod:`~gyro_env.agents.learned.training`
and loading an agent need the ``rl`` extra (torch, Stable-Baselines3, safetensors).

    from gyro_env.agents import PDController, run_episode, load_agent, shipped_agents
"""

from gyro_env.agents.baselines.controllers import Controller, PDController, ZeroTorque
from gyro_env.agents.episodes import rollout, run_episode
from gyro_env.agents.learned.saved import Agent, load_agent, save_agent, shipped_agents

__all__ = ["Controller", "PDController", "ZeroTorque", "rollout", "run_episode", "Agent",
           "load_agent", "save_agent", "shipped_agents"]


def __getattr__(name):          # gyro_env.agents.mpc and the other 0.2.0 names, with the warning
    from gyro_env._util import moved
    return moved.attribute(__name__, name)
