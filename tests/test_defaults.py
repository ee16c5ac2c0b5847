"""One defaults module (gyro_env.defaults): every entry point takes its time steps, wave
components, ramp and statistics' start from it, so the envs agree with each other and the
runs with each other. Breaks if a signature gets a literal that disagrees (200 vs 100
components, a 50 vs 20 s ramp: the kind of drift this module removed)."""

import inspect

import gymnasium as gym
import pytest

import gyro_env  # noqa: F401
from gyro_env import defaults as D
from gyro_env.engine.config import EngineConfig
from gyro_env.envs.monopile import engine_config
from gyro_env.runs.simulation import run, run_batch
from gyro_env.runs.simulation3d import Sea3D, run3d, run3d_batch
from gyro_env.sea.waves import irregular_waves


def _default(fn, name):
    return inspect.signature(fn).parameters[name].default


@pytest.mark.parametrize("env_id", ["MonopileCMG-v1", "MonopileCMG-v0", "MonopileCMG3D-v0"])
def test_every_env_has_the_env_defaults(env_id):
    cfg = gym.make(env_id).unwrapped.cfg
    assert cfg.n_components == D.ENV_COMPONENTS and cfg.ramp_s == D.ENV_RAMP_S
    assert cfg.dt == D.DT_S and cfg.control_dt == pytest.approx(D.CONTROL_DT_S, abs=1e-15)


def test_the_engine_config_is_the_envs():
    c = EngineConfig()
    assert (c.n_components, c.ramp_s, c.dt) == (D.ENV_COMPONENTS, D.ENV_RAMP_S, D.DT_S)
    assert _default(engine_config, "n_wave_components") == D.ENV_COMPONENTS
    assert _default(engine_config, "ramp_s") == D.ENV_RAMP_S


@pytest.mark.parametrize("fn", [run, run_batch, run3d, run3d_batch, irregular_waves])
def test_every_whole_run_has_the_run_defaults(fn):
    assert _default(fn, "n_components") == D.RUN_COMPONENTS
    assert _default(fn, "ramp_s") == D.RUN_RAMP_S
    assert _default(Sea3D.train, "n_components") == D.RUN_COMPONENTS


def test_the_statistics_leave_out_twice_the_ramp():
    from gyro_env.agents.episodes import Episode
    from gyro_env.agents.studies.evaluation import run_controller
    assert _default(Episode.mpm, "skip_s") == D.ENV_MPM_SKIP_S == 2 * D.ENV_RAMP_S
    assert _default(run_controller, "skip_s") == D.ENV_MPM_SKIP_S
    assert D.RUN_MPM_SKIP_S == 2 * D.RUN_RAMP_S
