"""The observation's layout: names, scales and units that decode the observation into the
pile's physical state, on both 2-D forms and in 3-D; the controllers read through it."""

import math

import numpy as np
import pytest

from gyro_env.envs.monopile import MonopileCMGEnv
from gyro_env.envs.monopile3d import MonopileCMG3DEnv
from gyro_env.envs.vector import MonopileCMGVectorEnv

OPTS = {"hs": 2.0, "tp": 7.0, "wave_seed": 3, "submergence_m": 12.0}


@pytest.mark.parametrize("kw", [{}, {"end_stop_deg": 45.0, "rate_limit": 0.5},
                                {"wave_sensor": True, "wave_preview_s": (2.0, 4.0)}])
def test_the_2d_layout_decodes_the_state(kw):
    """A wrong scale or a shifted index (a leaked or mis-scaled observation) breaks this:
    every decoded entry must equal the simulator's own quantity."""
    env = MonopileCMGEnv(**kw)
    obs, info = env.reset(seed=0, options=OPTS)
    for _ in range(80):
        obs, _, _, _, info = env.step(np.array([0.3]))
    L, s = env.obs_layout, env.state
    assert L.names == env.obs_names and len(L) == obs.shape[0] == len(L.units)
    for name, want in (("pile_angle", s[2]), ("pile_rate", s[6]), ("x", s[0]),
                       ("xdot", s[4]), ("gimbal_offset", s[3] - math.pi / 2),
                       ("gimbal_rate", s[7]), ("wire_angle", math.radians(info["wire_angle_deg"])),
                       ("gripper_force", info["gripper_force_kN"] * 1e3),
                       ("submergence", 12.0)):
        assert L.decode(obs, name) == pytest.approx(want, rel=1e-6, abs=1e-6), name
        assert L.encode(L.decode(obs, name), name) == pytest.approx(obs[L.index(name)])
    if kw.get("wave_sensor"):
        assert L.decode(obs, "wave_elevation") == pytest.approx(info["surface_elevation_m"],
                                                                abs=1e-6)
        np.testing.assert_allclose([L.decode(obs, f"wave_preview_{t:g}s") for t in (2, 4)],
                                   info["preview_elevation_m"], rtol=1e-6)
    with pytest.raises(ValueError, match="no observation entry 'nope'"):
        L.index("nope")


def test_the_vector_env_has_the_single_envs_layout():
    kw = {"wave_sensor": True, "wave_preview_s": (1.0,), "end_stop_deg": 50.0}
    assert MonopileCMGVectorEnv(2, **kw).obs_layout == MonopileCMGEnv(**kw).obs_layout


@pytest.mark.parametrize("configuration", ["single", "orthogonal"])
def test_the_3d_layout_decodes_the_gimbals(configuration):
    env = MonopileCMG3DEnv(configuration=configuration, end_stop_deg=50.0)
    obs, _ = env.reset(seed=0, options={"hs": 2.0, "tp": 7.0})
    for _ in range(60):
        obs, *_ = env.step(np.full(env.plant.n_cmg, 0.5, np.float32))
    n = env.plant.nq
    for k in range(env.plant.n_cmg):
        assert env.obs_layout.decode(obs, f"gimbal{k + 1}_offset") == pytest.approx(
            env.state[6 + k] - math.pi / 2, abs=1e-6)
        assert env.obs_layout.decode(obs, f"gimbal{k + 1}_rate") == pytest.approx(
            env.state[n + 6 + k], abs=1e-6)
    assert env.obs_layout.decode(obs, "submergence") == pytest.approx(15.0)
