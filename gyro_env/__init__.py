"""MonopileCMG: a gyroscopically stabilized monopile hanging in the waves, as a simulator
and a Gymnasium environment."""

from .params import Scenario, SystemParams, scenario
from .dynamics import CMGConfig, Plant, make_plant

__all__ = ["SystemParams", "Scenario", "scenario", "CMGConfig", "Plant", "make_plant"]
__version__ = "0.1.0"
