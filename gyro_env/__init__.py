"""MonopileCMG: a gyroscopically stabilized monopile hanging in the waves, as a simulator
and a Gymnasium environment."""

from .params import Scenario, SystemParams, scenario
from .dynamics import CMGConfig, Plant, make_plant

__all__ = ["SystemParams", "Scenario", "scenario", "CMGConfig", "Plant", "make_plant"]
__version__ = "0.1.0"


def _register() -> None:
    from gymnasium.envs.registration import register, registry
    for env_id in ("MonopileCMG-v0", "gyro_env/MonopileCMG-v0"):
        if env_id not in registry:
            # no max_episode_steps: the env truncates itself after episode_s (a TimeLimit
            # wrapper would cut episode_s=1200 at 300 s, and make_vec would pass it on)
            register(id=env_id, entry_point="gyro_env.env:MonopileCMGEnv",
                     vector_entry_point="gyro_env.vector:MonopileCMGVectorEnv")
    for env_id in ("MonopileCMG3D-v0", "gyro_env/MonopileCMG3D-v0"):
        if env_id not in registry:
            # vector form: Gymnasium's sync/async vectorization of the single env
            register(id=env_id, entry_point="gyro_env.env3d:MonopileCMG3DEnv")


_register()
