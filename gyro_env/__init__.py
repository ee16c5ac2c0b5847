"""MonopileCMG: a gyroscopically stabilized monopile hanging in the waves, as a simulator
and Gymnasium environments (``MonopileCMG-v1``, the thesis' model ``MonopileCMG-v0`` and the
3-D ``MonopileCMG3D-v0``; :mod:`gyro_env.envs.registration` says what each id means).

The package's layers, each a subpackage: :mod:`gyro_env.params` (parameters) ->
:mod:`gyro_env.physics` and :mod:`gyro_env.sea` -> :mod:`gyro_env.control` (design on the
linear models) -> :mod:`gyro_env.engine` -> :mod:`gyro_env.envs` and :mod:`gyro_env.runs` ->
:mod:`gyro_env.agents` (baselines, learned, studies) -> :mod:`gyro_env.scripts` and
:mod:`gyro_env.cli`. The 0.2.0 module paths (``gyro_env.core``, ``gyro_env.env``, ...) still
import, with a ``DeprecationWarning``, until 0.4.0 (:mod:`gyro_env._util.moved`)."""

from gyro_env._util import moved as _moved

_moved.install()

from gyro_env.params import Scenario, SystemParams, scenario
from gyro_env.physics.dynamics import CMGConfig, Plant, make_plant
from gyro_env.envs.registration import ENV_ID, register_envs

__all__ = ["SystemParams", "Scenario", "scenario", "CMGConfig", "Plant", "make_plant", "ENV_ID"]
__version__ = "0.3.0"

register_envs()


def __getattr__(name):          # gyro_env.core and the other 0.2.0 names, with the warning
    return _moved.attribute(__name__, name)
