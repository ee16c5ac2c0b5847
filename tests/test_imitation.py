"""The MPC as a teacher: DAgger's data, the fit, and train.py's imitation path."""

import json

import numpy as np
import pytest

from gyro_env.agents.learned import imitation
from gyro_env.agents.learned.saved import ObsNormalizer, load_agent
from gyro_env.agents.learned.training import prepare
from gyro_env.scripts import train as train_script

KW = dict(hs_range=[2.0, 2.0], submergence_range=[15.0, 15.0], wave_sensor=True,
          wave_preview_s=[1.0, 2.0], max_torque_Nm=400000.0)


def test_collected_labels_are_the_teachers_actions_on_those_observations():
    """Each label is the teacher's action on the observation stored beside it (not the next
    one): replaying the observations through a fresh teacher gives the labels. Breaks with
    the labels shifted by a step or the student's actions stored instead."""
    from gyro_env.agents.baselines.mpc import PreviewMPC
    from gyro_env.envs.vector import MonopileCMGVectorEnv
    obs, act, st = imitation.collect(KW, teacher="mpc", seed=3, n_envs=2, episode_s=20.0)
    assert obs.shape == (2 * 200, 13) and act.shape == (400,)
    assert st["teacher_episodes"] == 2 and st["failures"] == 0
    venv = MonopileCMGVectorEnv(2, episode_s=20.0, **{k: v for k, v in KW.items()})
    tch = PreviewMPC(venv)
    _, info = venv.reset(seed=3)
    tch.start_episodes(info)
    o = obs.reshape(200, 2, -1)
    a = act.reshape(200, 2)
    for j in range(200):
        got, _ = tch.predict(o[j])
        assert np.allclose(got[:, 0], a[j], atol=1e-6), j
    assert np.std(a) > 0.01


def test_fit_policy_learns_the_teacher():
    """Behaviour cloning fits the policy's mean action to the labels on normalized
    observations (R^2 > 0.9 on its data) and leaves the critic and the log-std alone."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from gyro_env.agents.learned.sb3 import make_sb3_vec_env
    obs, act, _ = imitation.collect(KW, teacher="mpc", seed=1, n_envs=4, episode_s=30.0)
    venv = make_sb3_vec_env(1, **KW)
    model = PPO("MlpPolicy", venv, seed=0, policy_kwargs=dict(net_arch=dict(pi=[64, 64],
                                                                            vf=[64, 64])))
    norm = ObsNormalizer(obs.mean(0), obs.var(0))
    critic = {k: v.clone() for k, v in model.policy.state_dict().items()
              if "value" in k or k == "log_std"}
    losses = imitation.fit_policy(model.policy, norm, obs, act, epochs=150, batch_size=256,
                                  learning_rate=3e-3, seed=0)
    assert losses[-1] < 0.2 * losses[0]
    import torch
    with torch.no_grad():
        x = torch.as_tensor(norm.normalize_obs(obs).astype(np.float32))
        pred = model.policy.get_distribution(x).distribution.mean.numpy()[:, 0]
    y = np.clip(act, -1, 1)
    assert 1 - np.mean((pred - y) ** 2) / np.var(y) > 0.9
    for k, v in model.policy.state_dict().items():
        if k in critic:
            assert torch.equal(v, critic[k]), k


def test_train_with_the_mpc_as_teacher(tmp_path):
    """monopile-cmg train --teacher mpc: DAgger rounds, the student kept, the critic warm-up,
    then PPO; the student's normalization reaches the saved agent; and --student starts a
    second run from it."""
    out = tmp_path / "bc"
    argv = ["--algo", "ppo", "--out", str(out), "--timesteps", "2048", "--n-envs", "4",
            "--eval-every", "1024", "--no-progress", "--teacher", "mpc",
            "--teacher-episodes", "2", "--teacher-episode-s", "20", "--dagger-rounds", "2",
            "--critic-warmup", "1024", "--env-kwargs", json.dumps({"episode_s": 20.0})]
    train_script.main(argv)
    im = json.loads((out / "imitation.json").read_text())
    assert [r["round"] for r in im["rounds"]] == [0, 1]
    assert im["rounds"][1]["samples"] == 2 * im["rounds"][0]["samples"]
    assert im["rounds"][1]["beta"] == 0.5
    student = load_agent(out / "student")
    assert student.obs_normalizer is not None
    info = json.loads((out / "training.json").read_text())
    assert info["imitation"]["teacher"] == "mpc"
    out2 = tmp_path / "ft"
    train_script.main(["--algo", "ppo", "--out", str(out2), "--timesteps", "1024",
                       "--n-envs", "4", "--no-progress", "--student", str(out / "student"),
                       "--env-kwargs", json.dumps({"episode_s": 20.0})])
    assert json.loads((out2 / "imitation.json").read_text())["student"] == str(out / "student")


@pytest.mark.parametrize("argv, match", [
    (["--algo", "sac", "--teacher", "mpc"], "ppo"),
    (["--algo", "ppo", "--critic-warmup", "100"], "teacher"),
    (["--algo", "ppo", "--teacher", "mpc", "--student", "x"], "not both"),
    (["--algo", "ppo", "--teacher", "mpc", "--critic-warmup", "10000000"], "below"),
])
def test_imitation_arguments_are_checked_before_training(argv, match, tmp_path):
    with pytest.raises(ValueError, match=match):
        prepare(train_script.settings(train_script.parse(argv + ["--out", str(tmp_path / "x")])))
