"""MonopileCMG-v1: API checks, reproducibility, robustness, bad arguments, physics sanity."""

import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings, strategies as st

import gyro_env  # noqa: F401  (registers the ids)
from gyro_env.agents.baselines.controllers import PDController, ZeroTorque
from gyro_env.agents.episodes import run_episode
from gyro_env.envs.monopile import MonopileCMGEnv

FIXED = {"hs": 2.0, "tp": 7.5, "wave_seed": 1, "submergence_m": 15.0}


def test_gymnasium_and_sb3_check_env():
    env = gym.make("MonopileCMG-v1")
    check_env(env.unwrapped, skip_render_check=True)
    from stable_baselines3.common.env_checker import check_env as sb3_check
    sb3_check(MonopileCMGEnv(), warn=True)
    assert env.spec.max_episode_steps is None      # the env truncates itself (episode_s)
    sb3_check(MonopileCMGEnv(wave_sensor=True, wave_preview_s=(2.0, 4.0)), warn=True)


def test_namespaced_id_from_a_fresh_interpreter():
    code = ("import gymnasium as gym; e = gym.make('gyro_env:gyro_env/MonopileCMG-v1'); "
            "o, _ = e.reset(seed=0); print(o.shape); "
            "v = gym.make_vec('gyro_env:gyro_env/MonopileCMG-v1', num_envs=3); "
            "print(type(v).__name__, v.reset(seed=0)[0].shape)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "(9,)" in out.stdout and "MonopileCMGVectorEnv (3, 9)" in out.stdout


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
    # an env pickled in mid-episode carries on identically
    env = MonopileCMGEnv()
    env.reset(seed=5)
    for _ in range(50):
        env.step(np.array([0.2]))
    clone = pickle.loads(pickle.dumps(env))
    assert env.step(np.array([0.1]))[0].tobytes() == clone.step(np.array([0.1]))[0].tobytes()


def test_vector_env_matches_single_envs_bit_for_bit():
    n = 5
    venv = gym.make_vec("MonopileCMG-v1", num_envs=n, episode_s=30.0)
    envs = [gym.make("MonopileCMG-v1", episode_s=30.0) for _ in range(n)]
    obs, info = venv.reset(seed=11)
    assert np.array_equal(obs, np.stack([e.reset(seed=11 + i)[0] for i, e in enumerate(envs)]))
    rng = np.random.default_rng(0)
    for k in range(320):                                  # past one episode: autoreset
        a = rng.uniform(-1.2, 1.2, (n, 1)).astype(np.float32)
        obs, r, te, tr, info = venv.step(a)
        for i, e in enumerate(envs):
            if k == 300:                                  # the step after truncation
                assert r[i] == 0.0 and not (te[i] or tr[i])
                oi, _ = e.reset()
            else:
                oi, ri, tei, tri, ii = e.step(a[i])
                assert r[i] == ri and te[i] == tei and tr[i] == tri
                assert info["wire_angle_deg"][i] == ii["wire_angle_deg"]
            assert obs[i].tobytes() == oi.tobytes(), (k, i)


def test_parallel_vector_env_matches_single_envs():
    """From PARALLEL_FROM envs on the engine runs its prange kernel: same numbers."""
    from gyro_env.engine.engine import PARALLEL_FROM
    n = PARALLEL_FROM
    venv = gym.make_vec("MonopileCMG-v1", num_envs=n)
    envs = [MonopileCMGEnv() for _ in range(n)]
    obs = venv.reset(seed=100)[0]
    singles = [e.reset(seed=100 + i)[0] for i, e in enumerate(envs)]
    acts = np.random.default_rng(1).uniform(-1, 1, (60, n, 1))
    for a in acts:
        obs = venv.step(a)[0]
        singles = [e.step(a[i])[0] for i, e in enumerate(envs)]
    assert obs.tobytes() == np.stack(singles).tobytes()


def test_vector_env_same_step_autoreset_and_options_per_env():
    from gyro_env.envs.vector import MonopileCMGVectorEnv
    venv = MonopileCMGVectorEnv(3, episode_s=1.0, autoreset_mode="same_step")
    obs, info = venv.reset(seed=0, options={"hs": [1.0, 2.0, 3.0], "submergence_m": 10.0})
    assert info["hs_m"].tolist() == [1.0, 2.0, 3.0] and np.all(info["submergence_m"] == 10.0)
    for _ in range(9):
        _, _, _, tr, info = venv.step(np.zeros((3, 1)))
        assert not tr.any()
    obs, r, te, tr, info = venv.step(np.zeros((3, 1)))
    assert tr.all() and info["_final_obs"].all()
    assert not np.array_equal(info["final_obs"], obs)     # the new episodes' first obs
    assert np.all(info["time_s"] == 0.0) and np.all(info["final_info"]["time_s"] == 1.0)
    with pytest.raises(ValueError, match="hs"):
        venv.reset(options={"hs": [1.0, 2.0]})
    with pytest.raises(ValueError, match="finite"):
        venv.step(np.array([[0.0], [np.nan], [0.0]]))


def test_sb3_adapter_trains_and_reports_terminal_observations():
    from stable_baselines3 import PPO
    from gyro_env.agents.learned.sb3 import SB3VecEnv, make_sb3_vec_env
    raw = SB3VecEnv(2, episode_s=0.5)
    raw.seed(3)
    raw.reset()
    for _ in range(4):
        raw.step_async(np.zeros((2, 1)))
        _, _, dones, infos = raw.step_wait()
        assert not dones.any()
    raw.step_async(np.zeros((2, 1)))
    _, _, dones, infos = raw.step_wait()
    assert dones.all() and infos[0]["TimeLimit.truncated"]
    assert infos[0]["terminal_observation"].shape == (9,)
    venv = make_sb3_vec_env(4, episode_s=5.0)
    PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0).learn(256)


@settings(max_examples=12, deadline=None)
@given(hs=st.floats(0.3, 4.5), seed=st.integers(0, 2 ** 31 - 1),
       sub=st.floats(0.0, 30.0), scale=st.floats(0.0, 4.0))
def test_random_actions_in_random_sea_states_stay_finite(hs, seed, sub, scale):
    """Property: whatever the sea state, submergence and (saturating) random actions, no
    observation or reward is ever non-finite (12 examples x 1000 steps = 1.2e4 steps)."""
    env = MonopileCMGEnv()
    env.reset(seed=seed, options={"hs": hs, "submergence_m": sub})
    rng = np.random.default_rng(seed)
    for _ in range(1000):
        obs, r, term, trunc, _ = env.step(rng.uniform(-scale, scale, 1))
        assert np.all(np.isfinite(obs)) and np.isfinite(r)
        if term or trunc:
            break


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
                      ({"reward_weights": (1, 2)}, "reward_weights"),
                      ({"spin_momentum_scale": float("inf")}, "spin_momentum_scale"),
                      ({"n_wave_components": 0}, "n_wave_components"),
                      ({"wave_preview_s": (-1.0,)}, "wave_preview_s"),
                      ({"render_mode": "ascii"}, "render_mode"),
                      ({"lowering_speed_m_s": -0.1}, "lowering_speed_m_s")):
        with pytest.raises(ValueError, match=match):
            MonopileCMGEnv(**kw)
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"Hs": 2.0})
    with pytest.raises(ValueError, match="tp"):
        env.reset(options={"hs": 2.0, "tp": 40.0})
    with pytest.raises(RuntimeError, match="reset"):
        MonopileCMGEnv().step(np.zeros(1))


def test_options_fix_the_sea_state_and_info_reports_it():
    env = MonopileCMGEnv()
    _, info = env.reset(seed=1, options={**FIXED, "wave_seed": 9})
    assert (info["hs_m"], info["tp_s"], info["wave_seed"], info["submergence_m"]) == (2.0, 7.5, 9, 15.0)
    _, _, _, _, info = env.step(np.zeros(1))
    for key in ("time_s", "wire_angle_deg", "gripper_force_kN", "pile_angle_deg",
                "gimbal_angle_deg", "gimbal_rate_rad_s", "cmg_moment_kNm",
                "surface_elevation_m", "reward_terms", "action_saturated", "at_rate_limit",
                "at_end_stop"):
        assert key in info
    assert set(info["reward_terms"]) == {"wire", "gripper", "rate", "torque"}


def test_running_wave_synthesis_matches_the_tables():
    """The env's kinematics (phasors advanced per step, Hermite between samples) against
    precomputed tables of the same train (gyro_env.runs.simulation.wave_tables) integrated by the
    same RK4: the observed elevation agrees to 1e-9 m, and a whole locked run's wire angle
    to 1e-5 of its range (measured 1e-7)."""
    from gyro_env.physics import dynamics as dyn
    from gyro_env.runs.simulation import wave_tables
    env = MonopileCMGEnv(cmg_mode="locked", episode_s=200.0)
    ep = run_episode(env, ZeroTorque(), options=FIXED)
    train = env.unwrapped.engine.trains[0]
    t = np.arange(ep.length + 1) * 0.1
    assert np.max(np.abs(ep.series["surface_elevation_m"] - train.elevation(t))) < 1e-9
    plant = env.unwrapped.plant
    n = 2 * ep.length
    _, u, a, st = wave_tables(train, plant, n, 0.05)
    s = dyn.equilibrium_state(plant)
    p = plant.vector
    work = np.empty((5, 8))
    ref = [np.degrees(dyn.outputs(s, p)[0])]
    for k in range(n):
        dyn.rk4_into(s, p, 0.0, 0.0, 0.0, 0.0, 0.05, work, s, u, a, 2 * k, st.s_m,
                     st.inertia_coef, st.drag_coef)
        if k % 2 == 1:
            ref.append(np.degrees(dyn.outputs(s, p)[0]))
    ref = np.asarray(ref)
    assert np.max(np.abs(ep.series["wire_angle_deg"] - ref)) < 1e-5 * np.ptp(ref)


def test_wave_sensor_reads_the_elevation_and_its_preview():
    env = MonopileCMGEnv(wave_sensor=True, wave_preview_s=(3.0,))
    obs, info = env.reset(seed=0, options=FIXED)
    assert obs.shape == (12,) and env.obs_names[9:] == ("wave_elevation", "wave_elevation_rate",
                                                          "wave_preview_3s")
    rec = []
    for _ in range(400):
        obs, _, _, _, info = env.step(np.zeros(1))
        rec.append(obs[9:].copy())
        assert obs[9] == np.float32(info["surface_elevation_m"])
    eta, rate, ahead = np.array(rec).T
    np.testing.assert_allclose(ahead[:-30], eta[30:], atol=1e-5)        # 3 s = 30 steps
    central = (eta[2:] - eta[:-2]) / 0.2                                 # O(dt^2) derivative
    assert np.max(np.abs(central[200:] - rate[201:-1])) < 0.03 * np.max(np.abs(rate))


def test_rgb_array_rendering_and_record_video(tmp_path):
    pytest.importorskip("pygame")
    env = gym.make("MonopileCMG-v1", render_mode="rgb_array")
    env.reset(seed=0, options=FIXED)
    frame = env.render()
    assert frame.shape == (600, 600, 3) and frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 5            # not a blank canvas
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo
    env = RecordVideo(gym.make("MonopileCMG-v1", render_mode="rgb_array", episode_s=2.0),
                      str(tmp_path), episode_trigger=lambda k: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, te, tr, _ = env.step(np.zeros(1, np.float32))
        done = te or tr
    env.close()
    assert list(tmp_path.glob("*.mp4"))


def test_pd_below_locked_on_a_fixed_sea_state():
    """Issue 4: Hs 2 m, Tp 7.5 s, 15 m, fixed seed, 600 s: PD's MPM wire angle < locked's."""
    kw = dict(episode_s=600.0, max_episode_steps=6000)
    active = gym.make("MonopileCMG-v1", **kw)
    pd = PDController.thesis(active)
    # the thesis' loop shaping on the physical gravity lever (7.88e3 / 1.254e4 on the thesis')
    assert pd.kp == pytest.approx(7.99e3, rel=1e-3) and pd.kd == pytest.approx(1.272e4, rel=1e-3)
    locked = run_episode(gym.make("MonopileCMG-v1", cmg_mode="locked", **kw), ZeroTorque(),
                         options=FIXED)
    with_pd = run_episode(active, pd, options=FIXED)
    passive = run_episode(active, ZeroTorque(), options=FIXED)
    assert with_pd.length == locked.length == 6000
    assert with_pd.mpm("wire_angle_deg") < 0.9 * locked.mpm("wire_angle_deg")
    assert passive.mpm("wire_angle_deg") < locked.mpm("wire_angle_deg")
    assert with_pd.fraction("at_rate_limit") > 0.2           # the physical limit binds


def test_controllers_predict_single_and_batched():
    env = MonopileCMGEnv()
    pd = PDController.for_env(env, kp=1e4, kd=2e4)
    obs = np.zeros((3, 9), np.float32)
    obs[:, 4] = [0.5, 0.0, -0.5]
    a, state = pd.predict(obs)
    assert a.shape == (3, 1) and state is None
    np.testing.assert_allclose(a[:, 0], np.array([-1, 0, 1]) * 1e4 * np.pi / 6 / 4e5, rtol=1e-6)
    assert pd.predict(obs[0])[0].shape == (1,)
    with pytest.raises(ValueError, match="kp"):
        PDController(kp=float("nan"), kd=0.0)


def test_pd_reward_baseline_cancels_the_waves_and_keeps_the_ranking():
    """reward_baseline='pd': the PD itself scores ~0 against its shadow; other controllers
    score the difference of their raw rewards (the shadow does not see their actions)."""
    kw = dict(episode_s=100.0)
    base = MonopileCMGEnv(reward_baseline="pd", **kw)
    pd = PDController.thesis(base)
    ep = run_episode(base, pd, options=FIXED)
    assert np.max(np.abs(ep.reward)) < 1e-6
    passive_rel = run_episode(base, ZeroTorque(), options=FIXED).reward
    passive_raw = run_episode(MonopileCMGEnv(**kw), ZeroTorque(), options=FIXED).reward
    pd_raw = run_episode(MonopileCMGEnv(**kw), pd, options=FIXED).reward
    np.testing.assert_allclose(passive_rel, passive_raw - pd_raw, atol=1e-6)
    assert passive_rel.std() < 0.2 * passive_raw.std()
    venv = gym.make_vec("MonopileCMG-v1", num_envs=2, reward_baseline="pd", **kw)
    venv.reset(seed=4)
    single = MonopileCMGEnv(reward_baseline="pd", **kw)
    single.reset(seed=5)
    for _ in range(20):
        _, r, *_ = venv.step(np.full((2, 1), 0.3))
        _, r1, *_ = single.step(np.array([0.3]))
    assert r[1] == r1
