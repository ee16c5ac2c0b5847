"""The environment's contract, each test written against a slip it would have caught:
an episode length cut by a registration default, an infinite rate limit that zeroes an
observation, a rollout reporting the next episode's sea, info keys that differ between the
forms, a "mean" that was a maximum, a leaked observation, a reward off its formula, draws
outside their ranges."""

import math

import gymnasium as gym
import numpy as np
import pytest

import gyro_env  # noqa: F401
from conftest import assert_single_infos_match_vector_rows
from gyro_env.agents.baselines.controllers import PDController, ZeroTorque
from gyro_env.agents.episodes import rollout
from gyro_env.engine.observation import GRIPPER_SCALE_N, PILE_ONLY, WIRE_SCALE_RAD
from gyro_env.envs.monopile import MonopileCMGEnv
from gyro_env.envs.vector import MonopileCMGVectorEnv

FIXED = {"hs": 2.0, "tp": 7.0, "wave_seed": 3, "submergence_m": 15.0}


def test_episode_s_is_honoured_by_gym_make_and_make_vec():
    env = gym.make("MonopileCMG-v1", episode_s=400.0)
    env.reset(seed=0, options=FIXED)
    n = 0
    while True:
        *_, term, trunc, _ = env.step(np.zeros(1, np.float32))
        n += 1
        if term or trunc:
            break
    assert n == 4000 and trunc
    venv = gym.make_vec("MonopileCMG-v1", num_envs=2, episode_s=450.0)
    assert venv.unwrapped.cfg.max_steps == 4500


def test_infinite_rate_limit_keeps_rate_observation_and_reward():
    env = MonopileCMGEnv(rate_limit=math.inf, end_stop_deg=math.inf,
                         reward_weights=(0, 0, 1.0, 0))
    pd = PDController.thesis(env)                  # used to raise on the infinite limit
    env.reset(seed=0, options=FIXED)
    for _ in range(5):
        obs, r, *_, info = env.step(np.array([0.01]))
    rate = info["gimbal_rate_rad_s"]
    assert abs(rate) > 0
    assert obs[5] == pytest.approx(rate / 0.3, rel=1e-6)            # scaled by 0.3 rad/s
    assert r == pytest.approx(-(rate / 0.3) ** 2, rel=1e-6)
    assert np.isfinite(pd.predict(obs)[0]).all()


def test_rollout_reports_the_episode_that_ran_not_the_autoreset_one():
    venv = MonopileCMGVectorEnv(2, wire_angle_limit_deg=0.5, episode_s=60.0)
    eps = rollout(venv, ZeroTorque(), seed=0,
                  options={"hs": [3.0, 0.5], "tp": [7.5, 7.0], "wave_seed": [11, 12],
                           "submergence_m": 15.0, })
    assert eps[0].terminated and eps[0].length < 600          # ended early, autoreset after
    assert eps[0].meta["hs_m"] == 3.0 and eps[0].meta["wave_seed"] == 11
    assert eps[0].meta["tp_s"] == 7.5


def test_single_and_vector_info_have_the_same_keys():
    env = MonopileCMGEnv(reward_baseline="pd")
    _, info1 = env.reset(seed=0, options=FIXED)
    *_, info1 = env.step(np.zeros(1))
    venv = MonopileCMGVectorEnv(2, reward_baseline="pd")
    venv.reset(seed=0, options=FIXED)
    *_, info2 = venv.step(np.zeros(2))
    assert set(info1) == set(k for k in info2 if not k.startswith("_") and "final" not in k)
    assert set(info1["reward_terms"]) == set(info2["reward_terms"])
    assert info1["wire_tension_kN"] > 1000 and np.all(info2["wire_tension_kN"] > 1000)
    assert info1["baseline_reward"] == pytest.approx(info2["baseline_reward"][0])


def test_huge_wave_seed_is_stored_and_reported_exactly():
    seed = 2 ** 62 + 12345
    env = MonopileCMGEnv()
    _, info = env.reset(seed=0, options={**FIXED, "wave_seed": seed})
    assert info["wave_seed"] == seed and type(info["wave_seed"]) is int
    venv = MonopileCMGVectorEnv(2)
    _, vinfo = venv.reset(seed=0, options={**FIXED, "wave_seed": [seed, seed + 1]})
    assert vinfo["wave_seed"].tolist() == [seed, seed + 1]


def test_gimbal_only_observation_leaks_no_pile_entry():
    """With the thesis' sensor set, nothing the pile does reaches the observation: two
    episodes on different waves with the gimbal held still observe the same."""
    a, b = (MonopileCMGEnv(gimbal_only_obs=True, cmg_mode="locked") for _ in range(2))
    oa, _ = a.reset(seed=0, options=FIXED)
    ob, _ = b.reset(seed=0, options={**FIXED, "hs": 3.0, "wave_seed": 99})
    for _ in range(200):
        oa, *_ = a.step(np.zeros(1))
        ob, *_ = b.step(np.zeros(1))
    assert abs(a.unwrapped.engine.info(0)["wire_angle_deg"]) > 0.01
    np.testing.assert_array_equal(oa[list(PILE_ONLY)], 0.0)
    np.testing.assert_array_equal(np.delete(oa, 8), np.delete(ob, 8))   # submergence aside
    full = MonopileCMGEnv(cmg_mode="locked")
    full.reset(seed=0, options=FIXED)
    for _ in range(200):
        of, *_ = full.step(np.zeros(1))
    assert np.all(of[list(PILE_ONLY)] != 0.0)                           # they are there


def test_reward_is_the_documented_formula():
    w = (1.0, 0.5, 0.05, 0.2)
    env = MonopileCMGEnv(reward_weights=w)
    env.reset(seed=0, options=FIXED)
    for _ in range(100):
        obs, r, *_, info = env.step(np.array([0.3]))
    wire = math.radians(info["wire_angle_deg"]) / WIRE_SCALE_RAD
    grip = info["gripper_force_kN"] * 1e3 / GRIPPER_SCALE_N
    rate = info["gimbal_rate_rad_s"] / 0.3
    expected = -(w[0] * wire ** 2 + w[1] * grip ** 2 + w[2] * rate ** 2 + w[3] * 0.3 ** 2)
    assert r == pytest.approx(expected, rel=1e-9)
    assert sum(info["reward_terms"].values()) == pytest.approx(-r, rel=1e-12)


def test_reset_draws_stay_inside_their_ranges():
    env = MonopileCMGEnv(hs_range=(1.2, 1.4), submergence_range=(7.0, 9.0))
    from gyro_env.sea.waves import tp_range
    for seed in range(60):
        _, info = env.reset(seed=seed)
        lo, hi = tp_range(info["hs_m"])
        assert 1.2 <= info["hs_m"] <= 1.4
        assert 7.0 <= info["submergence_m"] <= 9.0
        assert lo <= info["tp_s"] <= hi
        assert 0 <= info["wave_seed"] < 2 ** 30                  # never a held-out seed


def test_summary_average_is_the_mean_over_tp():
    from gyro_env.agents.studies.evaluation import summarize
    cases = [{"hs": 2.0, "tp": tp, "seed": 0, "submergence_m": 15.0} for tp in (5.0, 8.0)]
    metrics = dict.fromkeys(("mpm_gripper_kN", "mpm_pile_deg", "rms_rate_rad_s",
                             "max_rate_rad_s", "time_at_rate_limit", "time_at_end_stop",
                             "rms_moment_kNm"), 1.0)
    ctrl = lambda lab, a, b: {"label": lab, "cases": [{**metrics, "mpm_wire_deg": a},  # noqa: E731
                                                       {**metrics, "mpm_wire_deg": b}]}
    res = {"cases": cases, "controllers": [ctrl("locked", 4.0, 4.0), ctrl("PD", 3.0, 2.0),
                                           ctrl("bound", 2.0, 2.0)]}
    avg = summarize(res)["average"]["PD"]
    # position locked -> bound: 0.5 at Tp 5, 1.0 at Tp 8; the mean is 0.75, the max 1.0
    assert avg["position_locked_to_bound"] == pytest.approx(0.75)
    assert avg["mpm_wire_deg_vs_locked"] == pytest.approx(0.625)
    assert avg["mpm_wire_deg_max_vs_locked"] == pytest.approx(0.75)


def test_evaluate_takes_explicit_seeds(tmp_path):
    from gyro_env.scripts import evaluate as ev
    s = ev.main(["--baselines", "PD", "--tp", "6", "--seeds", "2", "--seed-base", "777",
                 "--duration", "100", "--workers", "1", "--out", str(tmp_path / "e")])
    assert [c["seed"] for c in s["settings"]["cases"]] == [777, 778]


def test_single_env_info_equals_the_vector_envs_row_in_2d():
    """The 2-D single env's info (plain numbers, its own builder) and the vector env's
    (arrays) are the same values for every key at every step, a radar preview and the PD
    baseline included. Breaks if one builder drops, scales or rounds an entry."""
    kw = dict(wave_sensor="radar", wave_preview_s=(2.0, 4.0), reward_baseline="pd",
              episode_s=20.0)
    assert_single_infos_match_vector_rows(MonopileCMGVectorEnv(2, **kw),
                                          [MonopileCMGEnv(**kw) for _ in range(2)], FIXED,
                                          40, (1,))
