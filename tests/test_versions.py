"""Versioned environments: MonopileCMG-v1 is today's physics, MonopileCMG-v0 the thesis'
model; agents record the env they were trained in; the package's version and changelog."""

import json
import re
import shutil
import tomllib
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import gyro_env
from gyro_env.envs import registration
from gyro_env.control.linear import linear_model_of, numerical_jacobian
from gyro_env.envs.registration import ENV_VERSIONS, canonical_env_id, env_id_for, physics_of

ROOT = Path(__file__).resolve().parents[1]
# the locked pile's first natural frequency at 15 m (thesis model: 0.1302 Hz)
FIRST_MODE_HZ = {"MonopileCMG-v1": 0.1152, "MonopileCMG-v0": 0.1302}


def _first_mode_hz(plant, numerical: bool) -> float:
    a = numerical_jacobian(plant)[0] if numerical else np.asarray(linear_model_of(plant).A)
    lam = np.linalg.eigvals(a)
    w = np.abs(lam.imag[lam.imag > 1e-6])
    return float(w.min() / (2 * np.pi))


@pytest.mark.parametrize("env_id", [*FIRST_MODE_HZ, *(f"gyro_env/{i}" for i in FIRST_MODE_HZ)])
@pytest.mark.parametrize("form", ["make", "make_vec"])
def test_each_id_has_its_own_gravity_model(env_id, form):
    """Breaks if both ids ran one physics (the registered kwargs lost, e.g. by make_vec)
    or the lever acted somewhere else: the first mode is the simulator's own (its numerical
    Jacobian) and the analytic model's."""
    env = (gym.make(env_id, cmg_mode="locked") if form == "make"
           else gym.make_vec(env_id, num_envs=2, cmg_mode="locked"))
    env.reset(seed=0, options={"submergence_m": 15.0} if form == "make"
              else {"submergence_m": [15.0, 15.0]})
    plant = (env.unwrapped.plant if form == "make" else env.engine.plants[1])
    want = FIRST_MODE_HZ[canonical_env_id(env_id)]
    assert _first_mode_hz(plant, numerical=False) == pytest.approx(want, abs=5e-5)
    assert _first_mode_hz(plant, numerical=True) == pytest.approx(want, abs=5e-4)
    env.close()


def test_ids_and_physics_map_both_ways():
    assert set(ENV_VERSIONS) == {"MonopileCMG-v0", "MonopileCMG-v1", "MonopileCMGFloating-v0"}
    for env_id, physics in ENV_VERSIONS.items():
        if "vessel" not in physics:              # the lever names a jack-up id
            assert env_id_for(physics["gravity_lever"]) == env_id
        assert gym.spec(env_id).kwargs == physics == gym.spec(f"gyro_env/{env_id}").kwargs
        assert physics_of(f"gyro_env/{env_id}") == physics
    assert env_id_for(None) == registration.ENV_ID == "MonopileCMG-v1"
    assert gyro_env.SystemParams().gravity_lever == physics_of("MonopileCMG-v1")["gravity_lever"]
    for bad in ("MonopileCMG-v2", "MonopileCMG3D-v0", "gyro_env/", ""):
        with pytest.raises(ValueError, match="env_id must be one of"):
            canonical_env_id(bad)
    with pytest.raises(ValueError, match="gravity_lever='moon'"):
        env_id_for("moon")


def test_a_keyword_overrides_the_ids_lever():
    env = gym.make("MonopileCMG-v0", gravity_lever="steel_cg")
    assert env.unwrapped.cfg.params.gravity_lever == "steel_cg"


@pytest.mark.parametrize("cls, ids", [("gyro_env.envs.monopile:MonopileCMGEnv", list(ENV_VERSIONS)),
                                      ("gyro_env.envs.monopile3d:MonopileCMG3DEnv", ["MonopileCMG3D-v0"])])
def test_env_cards_have_a_version_history_naming_each_id(cls, ids):
    import importlib
    mod, name = cls.split(":")
    doc = getattr(importlib.import_module(mod), name).__doc__
    assert "## Version History" in doc
    history = doc.split("## Version History", 1)[1]
    for env_id in ids:
        assert f"``{env_id}``" in history, env_id


# ---------------------------------------------------------------- agents

pytest.importorskip("torch")
from gyro_env.agents.learned.saved import AgentFileError, agent_folder, load_agent, shipped_agents


@pytest.mark.parametrize("name", shipped_agents())
def test_every_shipped_agent_records_its_env_and_builds_it(name):
    doc = json.loads((agent_folder(name) / "agent.json").read_text())
    assert doc["env_id"] in ENV_VERSIONS
    assert physics_of(doc["env_id"])["gravity_lever"] == doc["env_kwargs"]["gravity_lever"]
    agent = load_agent(name)
    assert agent.env_id == doc["env_id"]
    env = agent.make_env()
    assert env.spec.id == doc["env_id"]
    assert env.unwrapped.cfg.params.gravity_lever == doc["env_kwargs"]["gravity_lever"]
    assert env.observation_space.shape == agent.policy.observation_space.shape


def test_the_3x_agent_is_a_thesis_model_agent():
    assert load_agent("ppo_3x_cmg").env_id == "MonopileCMG-v0"


@pytest.mark.parametrize("lever, env_id", [("reference_point", "MonopileCMG-v0"),
                                           ("steel_cg", "MonopileCMG-v1"),
                                           (None, "MonopileCMG-v0")])
def test_an_agent_file_without_env_id_gets_the_one_its_physics_names(lever, env_id, tmp_path):
    """Files written before 0.2.0 recorded only the gravity lever; files that record neither
    predate the lever's recording, when the weight acted at the reference point (v0)."""
    folder = tmp_path / "old"
    shutil.copytree(agent_folder("ppo_thesis_cmg"), folder)
    doc = json.loads((folder / "agent.json").read_text())
    del doc["env_id"]
    if lever is None:
        del doc["env_kwargs"]["gravity_lever"]
    else:
        doc["env_kwargs"]["gravity_lever"] = lever
    (folder / "agent.json").write_text(json.dumps(doc))
    assert load_agent(folder).env_id == env_id


def test_an_env_id_against_the_agents_physics_is_refused(tmp_path):
    folder = tmp_path / "mixed"
    shutil.copytree(agent_folder("ppo_thesis_cmg"), folder)
    doc = json.loads((folder / "agent.json").read_text())
    doc["env_id"] = "MonopileCMG-v0"                 # but gravity_lever steel_cg
    (folder / "agent.json").write_text(json.dumps(doc))
    with pytest.raises(AgentFileError, match="env_id.*gravity_lever"):
        load_agent(folder)


def test_make_env_with_another_id_runs_that_ids_physics():
    agent = load_agent("ppo_3x_cmg")                          # a v0 agent
    assert agent.make_env().unwrapped.cfg.params.gravity_lever == "reference_point"
    env = agent.make_env("MonopileCMG-v1")
    assert env.unwrapped.cfg.params.gravity_lever == "steel_cg"


def test_save_agent_records_the_env_id(tmp_path):
    from gyro_env.agents.learned.saved import save_agent
    agent = load_agent("ppo_3x_cmg")
    folder = save_agent(tmp_path / "copy", agent.policy, agent.obs_normalizer, algo="ppo",
                        env_kwargs=agent.env_kwargs)
    assert json.loads((folder / "agent.json").read_text())["env_id"] == "MonopileCMG-v0"
    with pytest.raises(ValueError, match="gravity_lever"):
        save_agent(tmp_path / "bad", agent.policy, algo="ppo", env_kwargs=agent.env_kwargs,
                   env_id="MonopileCMG-v1")
    assert not (tmp_path / "bad" / "agent.json").exists()


# ---------------------------------------------------------------- release

def test_version_is_one_and_the_changelog_names_it():
    """The version is written once (gyro_env.__version__, read by setuptools) and the
    installed distribution reports it."""
    from importlib.metadata import version
    toml = tomllib.loads((ROOT / "pyproject.toml").read_text())
    project = toml["project"]
    assert "version" not in project and project["dynamic"] == ["version"]
    assert toml["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "gyro_env.__version__"}
    assert re.fullmatch(r"\d+\.\d+\.\d+", gyro_env.__version__)
    assert version("monopile-cmg") == gyro_env.__version__
    log = (ROOT / "CHANGELOG.md").read_text()
    releases = re.findall(r"^## \[(\d+\.\d+\.\d+)\] - (\d{4}-\d{2}-\d{2})$", log, re.M)
    assert releases and releases[0][0] == gyro_env.__version__, releases
    assert [r[0] for r in releases] == sorted((r[0] for r in releases),
                                              key=lambda v: tuple(map(int, v.split("."))),
                                              reverse=True)
    assert "## [Unreleased]" in log


# ---------------------------------------------------------------- commands

def test_evaluate_labels_its_rows_with_the_env_they_ran_in(tmp_path):
    """--env picks the baselines' physics (the locked pile responds differently in the two
    models), and every row, the settings and the report name the env id."""
    from gyro_env.scripts import evaluate as ev
    common = ["--baselines", "locked", "--tp", "7.5", "--seeds", "1", "--duration", "150",
              "--workers", "1"]
    runs = {env_id: ev.main(common + ["--env", env_id, "--out", str(tmp_path / env_id)])
            for env_id in ("MonopileCMG-v0", "MonopileCMG-v1")}
    for env_id, s in runs.items():
        assert s["settings"]["env_id"] == env_id
        assert s["settings"]["env_kwargs"]["gravity_lever"] == physics_of(env_id)["gravity_lever"]
        assert [c["env_id"] for c in s["controllers"]] == [env_id]
        assert f"`{env_id}`" in (tmp_path / env_id / "report.md").read_text()
    wire = {k: s["controllers"][0]["cases"][0]["mpm_wire_deg"] for k, s in runs.items()}
    assert abs(wire["MonopileCMG-v0"] / wire["MonopileCMG-v1"] - 1) > 5e-3, wire   # 1.4 %


def test_an_agents_row_names_its_own_env(tmp_path):
    from gyro_env.scripts import evaluate as ev
    s = ev.main(["--baselines", "locked", "--agent", "ppo_3x_cmg", "--tp", "6.5", "--seeds", "1",
                 "--duration", "100", "--workers", "1", "--out", str(tmp_path / "e")])
    assert s["settings"]["env_id"] == "MonopileCMG-v0"     # the baselines follow the agent
    assert {c["label"]: c["env_id"] for c in s["controllers"]} == {
        "locked": "MonopileCMG-v0", "ppo_3x_cmg": "MonopileCMG-v0"}
