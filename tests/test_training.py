"""Training, saving, reloading and evaluating agents; the evaluation report's reproducibility."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gyro_env.agents.learned import training
from gyro_env.agents.studies.evaluation import BASELINES, ControllerSpec, evaluate, sea_state_grid, summarize
from gyro_env.agents.learned.saved import UnsafeAgentError, load_agent
from gyro_env.scripts import evaluate as evaluate_script
from gyro_env.scripts import train as train_script


# recurrent PPO shares the code paths with PPO and costs the most: kept out of the default run
@pytest.mark.parametrize("algo", ["ppo", "sac",
                                  pytest.param("recurrentppo", marks=pytest.mark.slow)])
def test_tiny_training_saves_reloads_and_evaluates(algo, tmp_path):
    """A few hundred steps of PPO, SAC and recurrent PPO through scripts/train.py (the YAML,
    the native vector env, normalization, callbacks, run folder), then reload (the LSTM's
    size recorded: sb3-contrib leaves it out of the constructor parameters) and evaluate."""
    overrides = {"ppo": ["--timesteps", "512", "--n-envs", "4"],
                 "sac": ["--timesteps", "300", "--n-envs", "2"],
                 "recurrentppo": ["--timesteps", "256", "--n-envs", "2"]}[algo]
    extra = '{"learning_starts": 100}' if algo == "sac" else None
    out = tmp_path / algo
    argv = ["--algo", algo, "--out", str(out), "--eval-every", "256", "--no-progress",
            "--env-kwargs", '{"episode_s": 20.0}'] + overrides
    if extra:
        hp = training.load_hyperparams(training.hyperparams_file("sac"))
        hp.update(json.loads(extra), buffer_size=1000)
        conf = tmp_path / "sac.yml"
        import yaml
        conf.write_text(yaml.safe_dump({training.ENV_ID: hp}))
        argv += ["--conf-file", str(conf)]
    train_script.main(argv)
    for f in ("agent.json", "policy.safetensors", "config.yaml", "command.txt",
              "learning_curve.png", "evaluations.npz", "training.json", "best/agent.json"):
        assert (out / f).exists(), f
    assert not list(out.glob("*.pkl")) and not (out / "model.zip").exists()
    info = json.loads((out / "training.json").read_text())
    # the steps SB3 executed (PPO rounds up to whole rollouts), not the requested number
    assert info["executed_timesteps"] >= info["requested_timesteps"]
    assert info["fps"] == pytest.approx(info["executed_timesteps"] / info["elapsed_s"])
    assert not list(tmp_path.glob(".*partial*"))          # written as a whole
    agent = load_agent(out)
    assert agent.obs_normalizer is not None
    obs = np.zeros((3, 15), np.float32)          # wave sensor + 4 preview horizons: 15 entries
    action, _ = agent.predict(obs)
    assert action.shape == (3, 1)
    cases = sea_state_grid((6.5,), n_seeds=2)
    res = evaluate([BASELINES[2], ControllerSpec("agent", algo, str(out))], cases,
                   duration_s=100.0, workers=1, progress=False)
    agent_res = res["controllers"][1]
    assert agent_res["trained_env_kwargs"]["wave_sensor"] is True
    assert all(np.isfinite(c["mpm_wire_deg"]) for c in agent_res["cases"])


def test_evaluation_reproduces_summary_exactly(tmp_path):
    args = ["--tp", "5.0", "8.0", "--seeds", "2", "--duration", "120", "--workers", "2",
            "--baselines", "locked,passive,PD"]
    a = evaluate_script.main(args + ["--out", str(tmp_path / "a")])
    assert evaluate_script.main(args + ["--out", str(tmp_path / "b")]) == a
    ja = (tmp_path / "a" / "summary.json").read_text()
    assert ja == (tmp_path / "b" / "summary.json").read_text()
    for f in ("report.md", "mpm_vs_tp.png", "timeseries.png", "spectra.png"):
        assert (tmp_path / "a" / f).exists()
    avg = a["average"]
    assert avg["PD"]["mpm_wire_deg_vs_locked"] < 1.0
    assert avg["locked"]["time_at_rate_limit"] == 0.0


def test_summary_reductions_are_ratios_of_the_per_tp_means():
    cases = sea_state_grid((6.0,), n_seeds=2)
    res = evaluate(BASELINES[:3], cases, duration_s=100.0, workers=1, progress=False)
    s = summarize(res)
    pd = np.mean([c["mpm_wire_deg"] for c in res["controllers"][2]["cases"]])
    locked = np.mean([c["mpm_wire_deg"] for c in res["controllers"][0]["cases"]])
    assert s["per_tp"]["PD"]["6"]["mpm_wire_deg_vs_locked"] == pytest.approx(pd / locked)


def test_hyperparameter_files_parse_like_rl_zoo():
    for algo in ("ppo", "sac", "recurrentppo"):
        hp = training.load_hyperparams(training.hyperparams_file(algo))
        run, kwargs = training.resolve(hp, {})
        assert run["n_envs"] >= 1 and run["n_timesteps"] > 0
        assert isinstance(run["policy_kwargs"], dict)
        assert run["normalize"]["norm_obs"] is True
        from gyro_env.envs.monopile import engine_config
        engine_config(**{k: v for k, v in run["env_kwargs"].items()
                         if k not in ("hs_range", "submergence_range")})


def test_yaml_strings_are_parsed_as_literals_not_evaluated(tmp_path):
    """RL Zoo evaluates its string entries; we parse them: a YAML file runs no code."""
    import torch.nn as nn
    v = training.parse_python_literal(
        "dict(log_std_init=-1.5, net_arch=dict(pi=[64, 64], vf=[64]), activation_fn=nn.ReLU)")
    assert v == {"log_std_init": -1.5, "net_arch": {"pi": [64, 64], "vf": [64]},
                 "activation_fn": nn.ReLU}
    marker = tmp_path / "ran"
    for bad in (f"__import__('pathlib').Path('{marker}').touch()", "dict(a=open('x'))",
                "nn.Module.__subclasses__()", "[x for x in range(3)]"):
        with pytest.raises(ValueError):
            training.parse_python_literal(bad)
    assert not marker.exists()
    hp = {"normalize": "dict(norm_obs=True)", "policy_kwargs": "dict(net_arch=[8])",
          "n_timesteps": 10, "learning_rate": "lin_3e-4"}
    run, kw = training.resolve(hp)
    assert run["normalize"] == {"norm_obs": True} and kw["learning_rate"](0.5) == 1.5e-4


def test_rl_zoo_reads_our_yaml_and_its_run_loads_only_on_trust(tmp_path):
    """RL Zoo's own train.py trains from our YAML (skipped without it); its pickle-based
    output loads only with trust_pickle=True, with its normalization and env settings."""
    pytest.importorskip("rl_zoo3")
    conf = training.hyperparams_file("ppo")
    ROOT = Path(__file__).resolve().parents[1]
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--gym-packages", "gyro_env",
           "--env", "gyro_env/MonopileCMG-v0", "--conf-file", str(conf),
           "-n", "256", "--n-eval-envs", "1", "--eval-freq", "-1", "-f", str(tmp_path),
           "--hyperparams", "n_envs:2", "n_steps:128", "batch_size:128", "--seed", "0",
           "--vec-env", "dummy", "--log-interval", "-1"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    assert list(tmp_path.rglob("*.zip"))
    run = next(p for p in (tmp_path / "ppo").iterdir() if p.is_dir())
    with pytest.raises(UnsafeAgentError, match="trust_pickle"):
        load_agent(run)
    agent = load_agent(run, trust_pickle=True)
    assert agent.obs_normalizer is not None and agent.env_kwargs["wave_sensor"] is True
    # RL Zoo records the id only as its --env: a v0 run must not come back as v1 physics
    assert agent.env_id == "MonopileCMG-v0"
    assert agent.physics_kwargs == {"gravity_lever": "reference_point"}
    env = agent.make_env(episode_s=5.0)          # the README's recipe: the agent's own layout
    assert env.unwrapped.cfg.params.gravity_lever == "reference_point"
    obs, _ = env.reset(seed=0)
    action, _ = agent.predict(obs)
    assert env.step(action)[0].shape == obs.shape
    # without its normalization statistics the trusted load is an error, not a silent run
    next(run.rglob("vecnormalize.pkl")).unlink()
    with pytest.raises(FileNotFoundError, match="normalization"):
        load_agent(run, trust_pickle=True)
