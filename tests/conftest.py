import math

import pytest

from gyro_env import CMGConfig, SystemParams, make_plant


@pytest.fixture(scope="session")
def params():
    return SystemParams()


def unlimited(model: str, mode: str) -> CMGConfig:
    """A CMG with no rate limit and no end stops (for linear-model comparisons)."""
    return CMGConfig(model=model, mode=mode, rate_limit=math.inf, end_stop_deg=math.inf)


def plant_at(sub: float = 15.0, model: str = "nonlinear", mode: str = "active", **kw):
    return make_plant(SystemParams(), submergence_m=sub, cmg=unlimited(model, mode), **kw)
