"""MonopileCMG3D-v0: the Gymnasium contract, reproducibility, the wiring to the 3-D model,
the reward and the errors."""

import math

import gymnasium as gym
import numpy as np
import pytest

import gyro_env  # noqa: F401
from gyro_env.runs import statistics as stats
from gyro_env.agents.baselines.controllers import PDPerCMG
from gyro_env.physics.plant3d import CONFIGURATIONS
from gyro_env.control.linear import ring_pd_gains
from gyro_env.runs.simulation3d import Sea3D, run3d

SEA = dict(hs=2.0, tp=6.5, heading_deg=30.0, spreading_s=8.0, wave_seed=11)


@pytest.mark.parametrize("configuration", list(CONFIGURATIONS))
def test_check_env_gymnasium_and_sb3(configuration):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check
    env = gym.make("MonopileCMG3D-v0", configuration=configuration, episode_s=5.0)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check(env.unwrapped)
    n = 2 if configuration in ("scissored", "orthogonal") else 1
    assert env.action_space.shape == (n,)
    assert env.observation_space.shape == (15 + 2 * n,)


def _episode(env, pd, seed, options=None, steps=400):
    obs, _ = env.reset(seed=seed, options=options)
    out = [obs]
    for _ in range(steps):
        a, _ = pd.predict(obs)
        obs, *_ = env.step(a)
        out.append(obs)
    return np.array(out)


def test_seeds_reproduce_bit_for_bit():
    """The same seed gives the same episode bit for bit (sea state, heading, waves); another
    seed another one. Breaks with an unseeded draw (a global RNG) anywhere in the reset."""
    env = gym.make("MonopileCMG3D-v0", configuration="orthogonal")
    pd = PDPerCMG(env)
    a, b = _episode(env, pd, 7), _episode(env, pd, 7)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, _episode(env, pd, 8))


def test_env_episode_is_the_model_run():
    """Stepping the env with the PD per ring gives the compiled run of the same plant, sea
    and gains (to float32 actions): the env adds nothing to the physics. Breaks with the
    tables' rows or the torque scale wired wrongly, or an observation that is not the state."""
    env = gym.make("MonopileCMG3D-v0", configuration="orthogonal", ring_scale=0.5)
    pd = PDPerCMG(env)
    obs, _ = env.reset(seed=0, options=SEA)
    wires = []
    for _ in range(3000):
        a, _ = pd.predict(obs)
        obs, r, te, tr, info = env.step(a)
        wires.append(info["wire_angle_deg"])
        if te or tr:
            break
    assert tr and not te and len(wires) == 3000
    u = env.unwrapped
    run = run3d(u.plant, Sea3D(**{k if k != "wave_seed" else "seed": v for k, v in SEA.items()}),
                duration_s=300.0, pd_gains=ring_pd_gains(u.plant), n_components=100,
                ramp_s=20.0)
    assert np.abs(np.array(wires) - run["wire_angle_deg"][1:]).max() < 1e-6
    assert stats.mpm(np.array(wires[400:]), 0.1) > 0.5


def test_reward_is_minus_the_weighted_terms():
    """The reward is minus the weighted squared wire angle, gripper force, gimbal rates and
    actions of the info's own numbers, the terms under the 2-D env's names. Breaks with a
    term dropped or scaled twice, or the rate scaled by a constant instead of the rate
    limit."""
    w = (1.0, 0.5, 0.05, 0.2)
    env = gym.make("MonopileCMG3D-v0", configuration="scissored", reward_weights=w,
                   rate_limit=0.2)
    env.reset(seed=3, options=SEA)
    for _ in range(300):
        a = env.action_space.sample()
        _, r, _, _, info = env.step(a)
    t = info["reward_terms"]
    assert set(t) == {"wire", "gripper", "rate", "torque"}
    assert r == pytest.approx(-(t["wire"] + t["gripper"] + t["rate"] + t["torque"]),
                              rel=1e-12)
    assert t["wire"] == pytest.approx(w[0] * (info["wire_angle_deg"] / 2.0) ** 2, rel=1e-9)
    assert t["gripper"] == pytest.approx(w[1] * (info["gripper_force_kN"] / 5000.0) ** 2,
                                         rel=1e-9)
    assert t["rate"] == pytest.approx(
        w[2] * float(np.sum((info["gimbal_rate_rad_s"] / 0.2) ** 2)), rel=1e-9)
    assert t["rate"] > 0.0
    assert t["torque"] == pytest.approx(w[3] * float(np.sum(a.astype(float) ** 2)), rel=1e-6)
    # three weights: no torque term (the weights of 0.2.0)
    env3 = gym.make("MonopileCMG3D-v0", reward_weights=w[:3])
    env3.reset(seed=3, options=SEA)
    assert env3.step(np.ones(1))[4]["reward_terms"]["torque"] == 0.0


def test_head_seas_with_a_locked_cmg_stay_in_the_plane():
    """Long-crested waves along x, locked CMG: nothing moves out of the plane (to rounding:
    cos(pi/2) is 6e-17 in floating point). Breaks if a load or a coupling leaks into y, chi
    or yaw."""
    env = gym.make("MonopileCMG3D-v0", cmg_mode="locked")
    env.reset(seed=0, options=dict(hs=2.5, tp=7.0, heading_deg=0.0, spreading_s=None,
                                   wave_seed=2))
    for _ in range(1500):
        _, _, _, _, info = env.step(np.zeros(1))
    s = env.unwrapped.state
    assert abs(s[1]) < 1e-12 and abs(s[4]) < 1e-12 and abs(s[5]) < 1e-12
    assert abs(info["wire_crossplane_deg"]) < 1e-9 and abs(info["wire_inplane_deg"]) > 0.1


def test_oblique_short_crested_seas_move_both_planes():
    env = gym.make("MonopileCMG3D-v0", cmg_mode="locked")
    env.reset(seed=0, options=dict(hs=2.0, tp=7.0, heading_deg=60.0, spreading_s=2.0,
                                   wave_seed=2))
    cross = []
    for _ in range(1500):
        _, _, _, _, info = env.step(np.zeros(1))
        cross.append(info["wire_crossplane_deg"])
    assert np.max(np.abs(cross)) > 0.3


@pytest.mark.parametrize("kwargs, match", [
    (dict(configuration="triple"), "configuration"),
    (dict(cmg_mode="spinning"), "cmg_mode"),
    (dict(hs_range=(3.0, 1.0)), "hs_range"),
    (dict(heading_range_deg=(0, 400)), "heading_range_deg"),
    (dict(spreading_s=-1.0), "spreading_s"),
    (dict(submergence_m=80.0), "submergence_m"),
    (dict(control_dt=0.07), "multiple"),
    (dict(reward_weights=(1.0, 0.5)), "reward_weights"),
    (dict(ring_scale=0.0), "ring_scale"),
    (dict(render_mode="video"), "render_mode"),
])
def test_bad_arguments_get_a_clear_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("MonopileCMG3D-v0", **kwargs)


def test_bad_steps_and_options_get_a_clear_error():
    env = gym.make("MonopileCMG3D-v0", configuration="scissored")
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.step(np.zeros(2))
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"hs": 2.0, "depth": 3.0})
    with pytest.raises(ValueError, match="hs"):
        env.reset(options={"hs": -1.0})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(1))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.0, math.nan]))


def test_vector_form_through_make_vec():
    venv = gym.make_vec("MonopileCMG3D-v0", num_envs=3, vectorization_mode="sync",
                        configuration="orthogonal")
    obs, _ = venv.reset(seed=0)
    obs, r, te, tr, _ = venv.step(np.zeros((3, 2), np.float32))
    assert obs.shape == (3, 19) and r.shape == (3,)


def test_wave_sensor_reads_the_incident_elevation():
    """With the wave sensor the last two entries are the incident elevation at the pile
    (the info's) and its rate (the elevation's slope). Breaks with the sensor reading a
    stale or shifted table row."""
    env = gym.make("MonopileCMG3D-v0", wave_sensor=True)
    assert env.unwrapped.obs_names[-2:] == ("wave_elevation", "wave_elevation_rate")
    obs, info = env.reset(seed=0, options=SEA)
    eta, seen, rate = [info["surface_elevation_m"]], [obs[-2]], [obs[-1]]
    for _ in range(600):
        obs, _, _, _, info = env.step(np.zeros(1))
        eta.append(info["surface_elevation_m"])
        seen.append(obs[-2])
        rate.append(obs[-1])
    eta = np.array(eta)
    np.testing.assert_allclose(seen, eta, atol=1e-6)
    slope = np.gradient(eta, 0.1)[300:-1]
    assert np.corrcoef(np.array(rate)[300:-1], slope)[0, 1] > 0.99
    assert np.std(eta[300:]) > 0.2
