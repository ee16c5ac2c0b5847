"""The offline dataset (``monopile-cmg export-dataset``, Minari's format).

The bugs each test would catch: observations and actions out of step by one (a transition
``(o_t, a_t, r_t)`` paired with ``o_{t+1}``), an episode cut short, rewards of another
controller, a dataset Minari cannot load or whose env it cannot rebuild, a folder written
where the user did not ask."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gyro_env import cli

minari = pytest.importorskip("minari")
pytest.importorskip("h5py")


def test_the_exported_episodes_are_the_controllers_own_and_load_in_minari(tmp_path,
                                                                         monkeypatch):
    import gymnasium as gym

    from gyro_env.agents.baselines.controllers import ScheduledPD
    out = tmp_path / "ds"
    monkeypatch.chdir(tmp_path)
    assert cli.main(["export-dataset", "--controllers", "pd_scheduled", "mpc", "--episodes",
                     "2", "--episode-s", "20", "--seed", "7", "--out", str(out),
                     "--no-progress"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == {"monopile-cmg/radar4-pdscheduled-v0", "monopile-cmg/radar4-mpc-v0"}
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(out))
    pd_ds = minari.load_dataset("monopile-cmg/radar4-pdscheduled-v0")
    mpc_ds = minari.load_dataset("monopile-cmg/radar4-mpc-v0")
    assert pd_ds.total_episodes == 2 and pd_ds.total_steps == 400       # 2 x 200 steps
    env = pd_ds.recover_environment()
    assert env.spec.id == "MonopileCMG-v1" and env.spec.kwargs["wave_sensor"] == "radar"
    # replay the first episode: same observations, the PD's actions, the env's rewards
    ep = next(pd_ds.iterate_episodes())
    replay = gym.make("MonopileCMG-v1", **env.spec.kwargs)
    pd = ScheduledPD(replay)
    obs, _ = replay.reset(seed=7)
    np.testing.assert_array_equal(ep.observations[0], obs)
    for t in range(len(ep.actions)):
        a, _ = pd.predict(obs)
        np.testing.assert_array_equal(ep.actions[t], a)
        obs, r, term, trunc, _ = replay.step(a)
        np.testing.assert_array_equal(ep.observations[t + 1], obs)
        assert ep.rewards[t] == r and ep.truncations[t] == trunc
    assert ep.truncations[-1] and not ep.terminations.any()
    # the MPC's episodes start from the same resets and act otherwise
    mep = next(mpc_ds.iterate_episodes())
    np.testing.assert_array_equal(mep.observations[0], ep.observations[0])
    assert not np.array_equal(mep.actions, ep.actions)
    assert mep.rewards.sum() > ep.rewards.sum()          # the teacher beats the PD shadow


def test_a_bad_dataset_request_is_refused_before_any_work(tmp_path, capsys):
    for argv, match in ((["--episodes", "0"], "must be an integer in"),
                        (["--env-kwargs", '{"wave_sensor": "sonar"}'], "wave_sensor must be"),
                        (["--controllers", "ppo"], "invalid choice")):
        try:
            code = cli.main(["export-dataset", *argv, "--out", str(tmp_path / "o")])
        except SystemExit as e:
            code = e.code
        err = capsys.readouterr().err
        assert code == 2 and match in err, err
    assert not (tmp_path / "o").exists()
