"""The training campaign: configurations x seeds on local processes or Ray, resumable."""

import json

import numpy as np
import pytest

from gyro_env.agents.learned.campaign import campaign_file, load_campaign, run_campaign

TINY = """
seeds: [0]
timesteps: 512
eval_every: 100000
configs:
  blind:
    algo: ppo
    n_envs: 2
    env_kwargs: {wave_sensor: false, wave_preview_s: [], episode_s: 30.0}
"""


def _tensors(folder):
    from safetensors.numpy import load_file
    return load_file(str(folder / "policy.safetensors"))


@pytest.mark.slow                  # Ray's start-up: ~100 s on 2 cores
def test_campaign_trains_identically_on_both_backends(tmp_path):
    """One tiny run on local processes and on Ray gives bit-identical policies (a seed not
    passed through, or a thread count left to torch, breaks it)."""
    pytest.importorskip("ray")
    conf = tmp_path / "tiny.yml"
    conf.write_text(TINY)
    camp = load_campaign(conf)
    local = run_campaign(camp, tmp_path / "local", backend="local", workers=1, progress=False)
    ray_ = run_campaign(camp, tmp_path / "ray", backend="ray", workers=1, progress=False)
    assert local["runs"]["blind/seed0"]["status"] == ray_["runs"]["blind/seed0"]["status"] \
        == "finished"
    a, b = _tensors(tmp_path / "local/blind/seed0"), _tensors(tmp_path / "ray/blind/seed0")
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def test_campaign_trains_and_resumes(tmp_path):
    """A tiny run on local processes; a second call after the run finished trains nothing
    (its files are untouched) and reports it resumed; a later configuration keeps the
    finished run in the manifest."""
    conf = tmp_path / "tiny.yml"
    conf.write_text(TINY)
    camp = load_campaign(conf)
    assert [r.folder for r in camp.runs] == ["blind/seed0"]
    local = run_campaign(camp, tmp_path / "local", backend="local", workers=1, progress=False)
    assert local["runs"]["blind/seed0"]["status"] == "finished"
    weights = tmp_path / "local/blind/seed0/policy.safetensors"
    stamp = weights.stat().st_mtime_ns
    again = run_campaign(camp, tmp_path / "local", backend="local", workers=1, progress=False)
    assert again["runs"]["blind/seed0"]["resumed"] is True
    assert weights.stat().st_mtime_ns == stamp
    manifest = json.loads((tmp_path / "local/campaign.json").read_text())
    assert manifest["runs"]["blind/seed0"]["training"]["executed_timesteps"] >= 512
    # a later call for another configuration keeps the finished run in the manifest
    conf.write_text(TINY.replace("blind:", "other:"))
    load_campaign(conf)                        # (not trained here: only the listing)
    from gyro_env.agents.learned import campaign as campaign_mod
    calls = []
    monkey = campaign_mod.train_run
    try:
        campaign_mod.train_run = lambda spec, root: calls.append(spec) or {}
        run_campaign(load_campaign(conf), tmp_path / "local", workers=1, progress=False)
    finally:
        campaign_mod.train_run = monkey
    runs = json.loads((tmp_path / "local/campaign.json").read_text())["runs"]
    assert set(runs) == {"blind/seed0", "other/seed0"} and len(calls) == 1


def test_shipped_campaign_and_bad_files(tmp_path):
    camp = load_campaign(campaign_file("benchmark"))
    assert len({r.seed for r in camp.runs}) >= 5           # the benchmark's five seeds
    assert {"ppo_preview", "ppo_blind"} <= set(camp.configs())
    narrow = load_campaign(campaign_file("benchmark"), only=["ppo_blind"], seeds=[3],
                           timesteps=1000)
    assert [(r.config, r.seed, r.timesteps) for r in narrow.runs] == [("ppo_blind", 3, 1000)]
    bad = tmp_path / "bad.yml"
    for text, msg in (("configs: {}", "non-empty"),
                      ("configs: {a: {algo: dqn}}", "algo must be"),
                      ("configs: {a: {algo: ppo, lr: 1}}", "unknown key .lr."),
                      ("seeds: [0, 0]\nconfigs: {a: {algo: ppo}}", "repeated seeds"),
                      ("configs: {'a/b': {algo: ppo}}", "plain name"),
                      ("colors: 1\nconfigs: {a: {algo: ppo}}", "unknown top-level"),
                      ("configs: {a: {algo: ppo, imitation: {rounds: 2}}}", "needs a teacher"),
                      ("configs: {a: {algo: ppo, imitation: {teacher: mpc, beta: 1}}}",
                       "imitation must be")):
        bad.write_text(text)
        with pytest.raises((ValueError, TypeError), match=msg):
            load_campaign(bad)
    with pytest.raises(ValueError, match="no configuration"):
        load_campaign(campaign_file("benchmark"), only=["nope"])
    # the MPC-teacher configuration becomes train's imitation options, checked by train
    teach = load_campaign(campaign_file("benchmark"), only=["dagger_mpc_wide"], seeds=[1])
    settings = teach.runs[0].settings(tmp_path)
    assert settings.teacher == "mpc" and settings.dagger_rounds == 4
    from gyro_env.agents.learned.training import prepare
    assert prepare(settings)["imitation"].episodes == 64
    # the run's command line is the same run (command.txt records it)
    from gyro_env.scripts import train as train_script
    argv = settings.argv()
    assert argv[argv.index("--teacher") + 1] == "mpc"
    assert train_script.settings(train_script.parse(argv)) == settings


@pytest.mark.parametrize("imitation, field", [
    ({"teacher": "mpc", "critic_warmup": -500}, "critic_warmup"),
    ({"teacher": "mpc", "fine_tune_lr_scale": -2.0}, "fine_tune_lr_scale"),
    ({"teacher": "mpc", "student_log_std": float("nan")}, "student_log_std"),
    ({"teacher": "mpc", "critic_warmup": 2.5}, "critic_warmup"),
    ({"teacher": "oracle"}, "teacher"),
])
def test_a_campaigns_training_settings_get_the_command_lines_checks(imitation, field, tmp_path):
    """Settings given to the library (a campaign's YAML) skipped argparse's checks: a
    negative learning-rate scale trained by gradient ascent, a negative warm-up ran longer."""
    from gyro_env.agents.learned.campaign import TrainingRun as RunSpec
    spec = RunSpec(config="c", seed=0, algo="ppo", timesteps=1000, imitation=imitation)
    with pytest.raises((ValueError, TypeError), match=field):
        spec.settings(tmp_path)


@pytest.mark.parametrize("kw, field", [({"seed": -3}, "seed"), ({"threads": 0}, "threads"),
                                       ({"eval_every": 0}, "eval_every"),
                                       ({"env": "MonopileCMG-v7"}, "env_id"),
                                       ({"name": "../x"}, "name"), ({"progress": 1}, "progress")])
def test_train_settings_refuse_what_the_command_line_refuses(kw, field):
    from gyro_env.agents.learned.training import TrainSettings
    with pytest.raises((ValueError, TypeError), match=field):
        TrainSettings(algo="ppo", **kw)
