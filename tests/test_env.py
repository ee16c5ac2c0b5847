"""MonopileCMG-v0: API checks, reproducibility, robustness, bad arguments, physics sanity."""

import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import gyro_env  # noqa: F401  (registers the ids)
from gyro_env.env import MonopileCMGEnv


def test_gymnasium_and_sb3_check_env():
    env = gym.make("MonopileCMG-v0")
    check_env(env.unwrapped, skip_render_check=True)
    from stable_baselines3.common.env_checker import check_env as sb3_check
    sb3_check(MonopileCMGEnv(), warn=True)
    assert env.spec.max_episode_steps == 3000


def test_namespaced_id_from_a_fresh_interpreter():
    code = ("import gymnasium as gym; e = gym.make('gyro_env:gyro_env/MonopileCMG-v0'); "
            "o, _ = e.reset(seed=0); print(o.shape)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "(9,)" in out.stdout


def _rollout(env, seed, n=200):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    traj = [obs]
    for _ in range(n):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        traj.append(obs)
        if term or trunc:
            break
    return np.array(traj)


def test_same_seed_same_trajectory_and_pickle():
    a = _rollout(MonopileCMGEnv(), 3)
    b = _rollout(MonopileCMGEnv(), 3)
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a, _rollout(MonopileCMGEnv(), 4))
    env = pickle.loads(pickle.dumps(MonopileCMGEnv()))
    assert _rollout(env, 3).tobytes() == a.tobytes()


def test_random_actions_never_give_non_finite_values():
    env = MonopileCMGEnv(hs_range=(0.5, 4.0))
    rng = np.random.default_rng(0)
    steps = 0
    for ep in range(8):
        env.reset(seed=ep)
        for _ in range(1250):
            obs, r, term, trunc, _ = env.step(rng.uniform(-3, 3, 1))
            steps += 1
            assert np.all(np.isfinite(obs)) and np.isfinite(r)
            if term or trunc:
                break
    assert steps >= 5000


def test_bad_actions_and_arguments():
    env = MonopileCMGEnv()
    env.reset(seed=0)
    for bad in (np.array([np.nan]), np.array([np.inf])):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)
    _, _, _, _, info = env.step(np.array([5.0]))
    assert info["action_saturated"] and info["n_action_saturated"] == 1
    for kw, match in (({"max_torque_Nm": -1}, "max_torque_Nm"), ({"hs_range": (3, 1)}, "hs_range"),
                      ({"cmg_mode": "on"}, "mode"), ({"control_dt": 0.07}, "control_dt"),
                      ({"reward_weights": (1, 2)}, "reward_weights")):
        with pytest.raises(ValueError, match=match):
            MonopileCMGEnv(**kw)
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"Hs": 2.0})


def test_options_fix_the_sea_state_and_info_reports_it():
    env = MonopileCMGEnv()
    _, info = env.reset(seed=1, options={"hs": 2.0, "tp": 7.5, "wave_seed": 9, "submergence_m": 15.0})
    assert (info["hs_m"], info["tp_s"], info["wave_seed"], info["submergence_m"]) == (2.0, 7.5, 9, 15.0)
    _, _, _, _, info = env.step(np.zeros(1))
    for key in ("wire_angle_deg", "gripper_force_kN", "cmg_moment_kNm", "reward_terms", "at_rate_limit"):
        assert key in info


def _episode_mpm(env, policy, seconds=600):
    from gyro_env.stats import mpm
    obs, info = env.reset(seed=0, options={"hs": 2.0, "tp": 7.5, "wave_seed": 1, "submergence_m": 15.0})
    wire = []
    for _ in range(int(seconds / env.control_dt)):
        obs, r, term, trunc, info = env.step(policy(info))
        wire.append(info["wire_angle_deg"])
    return mpm(np.array(wire[1000:]), env.control_dt)


def test_pd_below_locked_on_a_fixed_sea_state():
    from gyro_env.linear import tune_pd
    g = tune_pd()
    kw = dict(episode_s=600)
    env = MonopileCMGEnv(**kw)
    pd = lambda info: np.array([(g["kp"] * np.radians(-info["gimbal_angle_deg"])
                                 - g["kd"] * info["gimbal_rate_rad_s"]) / env.max_torque_Nm])
    locked = _episode_mpm(MonopileCMGEnv(cmg_mode="locked", **kw), lambda i: np.zeros(1))
    assert _episode_mpm(env, pd) < locked
