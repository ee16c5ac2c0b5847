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


def assert_single_infos_match_vector_rows(venv, envs, options, n_steps, action_shape,
                                          same_keys=False):
    """Reset ``venv`` and the single ``envs`` (seeds 7, 8, ...) on ``options``, step them with
    the same random actions, and hold every single env's info equal to its row of the vector
    env's info, value by value, at every step (``spreading_s``: None in the single env is
    NaN in the vector env); ``same_keys``: the two infos also have the same keys. Returns
    the last vector info."""
    import numpy as np
    _, vi = venv.reset(seed=7, options=options)
    infos = [e.reset(seed=7 + i, options=options)[1] for i, e in enumerate(envs)]
    rng = np.random.default_rng(0)
    for step in range(n_steps):
        if step:
            a = rng.uniform(-1, 1, (len(envs),) + tuple(action_shape)).astype(np.float32)
            *_, vi = venv.step(a)
            infos = [e.step(a[i])[4] for i, e in enumerate(envs)]
        for i, info in enumerate(infos):
            if same_keys:
                assert set(info) == set(vi), set(info) ^ set(vi)
            for key, value in info.items():
                if key == "reward_terms":
                    for q, w in value.items():
                        assert w == vi[key][q][i], (key, q)
                elif key == "spreading_s" and value is None:
                    assert np.isnan(vi[key][i])
                else:
                    np.testing.assert_array_equal(value, vi[key][i], err_msg=key)
    return vi
