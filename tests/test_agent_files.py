"""Saved agents: every field of agent.json and the weights checked before anything is built,
refusals as one line naming the file and the field; names that mean one thing."""

import json
import math
import resource
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("safetensors")

from gyro_env import cli  # noqa: E402
from gyro_env.agents.learned import saved  # noqa: E402
from gyro_env.agents.learned.saved import (AgentFileError, ObsNormalizer, UnsafeAgentError, agent_folder,
    load_agent, shipped_agents)

SHIPPED = "ppo_thesis_cmg"


def _copy(tmp_path: Path, name: str = SHIPPED, to: str = "agent") -> Path:
    folder = tmp_path / to
    shutil.copytree(agent_folder(name), folder)
    return folder


def _doc(folder: Path) -> dict:
    return json.loads((folder / "agent.json").read_text())


def _write(folder: Path, doc) -> None:
    (folder / "agent.json").write_text(json.dumps(doc))


def _at(doc: dict, dotted: str):
    """(the dict holding the last key, the last key) of a dotted path into doc."""
    *parents, last = dotted.split(".")
    for k in parents:
        doc = doc[k]
    return doc, last


def setting(dotted: str, value):
    def mutate(doc):
        d, k = _at(doc, dotted)
        d[k] = value
        return doc
    return mutate


def removing(dotted: str):
    def mutate(doc):
        d, k = _at(doc, dotted)
        del d[k]
        return doc
    return mutate


def _refused(folder: Path, file: str = "agent.json", **kw) -> str:
    """load_agent's AgentFileError: one line that starts with the file."""
    with pytest.raises(AgentFileError) as info:
        load_agent(folder, **kw)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(str(folder / file)), msg
    return msg


# (id, mutation of the parsed agent.json, the field the message must name)
MALFORMED = [
    ("missing algo", removing("algo"), "algo is missing"),
    ("missing clip_obs", removing("obs_normalization.clip_obs"),
     "obs_normalization.clip_obs is missing"),
    ("missing policy_kwargs", removing("policy_kwargs"), "policy_kwargs is missing"),
    ("class is a number", setting("policy_kwargs.activation_fn", {"class": 5}),
     "policy_kwargs.activation_fn.class"),
    ("class is not a class spec", setting("policy_kwargs.activation_fn", "Tanh"),
     "policy_kwargs.activation_fn"),
    ("top-level list", lambda doc: [doc], "top level"),
    ("top-level number", lambda doc: 5, "top level"),
    ("format", setting("format", "other-format"), "format"),
    ("format_version one", setting("format_version", "one"), "format_version"),
    ("format_version 0", setting("format_version", 0), "format_version"),
    ("format_version true", setting("format_version", True), "format_version"),
    ("format_version 2", setting("format_version", 2), "format_version is 2"),
    ("algo unknown", setting("algo", "dqn"), "algo"),
    ("algo a number", setting("algo", 3), "algo"),
    ("policy unknown", setting("policy", "NopePolicy"), "policy"),
    ("shape [0]", setting("observation_space.shape", [0]), "observation_space.shape"),
    ("shape [1e9]", setting("observation_space.shape", [1e9]), "observation_space.shape"),
    ("shape [10**9]", setting("observation_space.shape", [10 ** 9]), "observation_space.shape"),
    ("shape [NaN]", setting("observation_space.shape", [math.nan]), "observation_space.shape"),
    ("shape []", setting("action_space.shape", []), "action_space.shape"),
    ("space type", setting("action_space.type", "Discrete"), "action_space.type"),
    ("space dtype", setting("observation_space.dtype", "object"), "observation_space.dtype"),
    ("low NaN", setting("action_space.low", [math.nan]), "action_space.low"),
    ("low above high", setting("action_space.low", [2.0]), "action_space.low"),
    ("high wrong length", setting("action_space.high", [1.0, 1.0]), "action_space.high"),
    ("net_arch -5", setting("policy_kwargs.net_arch", -5), "policy_kwargs.net_arch"),
    ("net_arch 6000", setting("policy_kwargs.net_arch", 6000), "policy_kwargs.net_arch"),
    ("net_arch width 6000", setting("policy_kwargs.net_arch", {"pi": [6000], "vf": [64]}),
     "policy_kwargs.net_arch.pi"),
    ("net_arch width 0", setting("policy_kwargs.net_arch", [64, 0]), "policy_kwargs.net_arch"),
    ("net_arch 17 layers", setting("policy_kwargs.net_arch", [8] * 17), "policy_kwargs.net_arch"),
    ("net_arch other network", setting("policy_kwargs.net_arch", {"xx": [8]}),
     "policy_kwargs.net_arch.xx"),
    ("ortho_init a string", setting("policy_kwargs.ortho_init", "yes"),
     "policy_kwargs.ortho_init"),
    ("log_std_init NaN", setting("policy_kwargs.log_std_init", math.nan),
     "policy_kwargs.log_std_init"),
    ("unknown policy kwarg", setting("policy_kwargs.no_such_argument", 1), "policy_kwargs"),
    ("epsilon 0", setting("obs_normalization.epsilon", 0.0), "obs_normalization.epsilon"),
    ("epsilon NaN", setting("obs_normalization.epsilon", math.nan), "obs_normalization.epsilon"),
    ("epsilon -1", setting("obs_normalization.epsilon", -1.0), "obs_normalization.epsilon"),
    ("clip_obs 0", setting("obs_normalization.clip_obs", 0.0), "obs_normalization.clip_obs"),
    ("clip_obs NaN", setting("obs_normalization.clip_obs", math.nan),
     "obs_normalization.clip_obs"),
    ("clip_obs a string", setting("obs_normalization.clip_obs", "10"),
     "obs_normalization.clip_obs"),
    ("mean wrong length", setting("obs_normalization.mean", [0.0] * 14),
     "obs_normalization.mean"),
    ("mean NaN", setting("obs_normalization.mean", [math.nan] * 15), "obs_normalization.mean"),
    ("mean inf", setting("obs_normalization.mean", [math.inf] * 15), "obs_normalization.mean"),
    ("var negative", setting("obs_normalization.var", [-1.0] * 15), "obs_normalization.var"),
    ("count negative", setting("obs_normalization.count", -3.0), "obs_normalization.count"),
    ("Counter as optimizer",
     setting("policy_kwargs.optimizer_class", {"class": "torch.optim.lr_scheduler.Counter"}),
     "policy_kwargs.optimizer_class"),
    ("functools.partial as activation",
     setting("policy_kwargs.activation_fn", {"class": "torch.optim.lr_scheduler.partial"}),
     "policy_kwargs.activation_fn"),
    ("weakref.ref as activation",
     setting("policy_kwargs.activation_fn", {"class": "torch.optim.lr_scheduler.ref"}),
     "policy_kwargs.activation_fn"),
    ("optimizer as activation", setting("policy_kwargs.activation_fn",
                                        {"class": "torch.optim.adam.Adam"}),
     "policy_kwargs.activation_fn"),
    ("activation as optimizer", setting("policy_kwargs.optimizer_class",
                                        {"class": "torch.nn.modules.activation.Tanh"}),
     "policy_kwargs.optimizer_class"),
    ("activation as features extractor",
     setting("policy_kwargs.features_extractor_class",
             {"class": "torch.nn.modules.activation.Tanh"}),
     "policy_kwargs.features_extractor_class"),
    ("module outside the allow-list", setting("policy_kwargs.activation_fn",
                                              {"class": "os.system"}),
     "policy_kwargs.activation_fn"),
    ("missing module", setting("policy_kwargs.activation_fn", {"class": "torch.nn.nope.Tanh"}),
     "policy_kwargs.activation_fn"),
    ("env_kwargs a list", setting("env_kwargs", [1]), "env_kwargs"),
    ("env_id unknown", setting("env_id", "MonopileCMG-v9"), "env_id"),
    ("env_id the 3-D env", setting("env_id", "MonopileCMG3D-v0"), "env_id"),
    ("env_id a number", setting("env_id", 1), "env_id"),
    ("env_id against the physics", setting("env_id", "MonopileCMG-v0"), "env_id"),
    ("metadata a string", setting("metadata", "x"), "metadata"),
]


@pytest.mark.parametrize("mutate, field", [m[1:] for m in MALFORMED],
                         ids=[m[0] for m in MALFORMED])
def test_a_malformed_agent_json_is_refused_naming_the_file_and_the_field(mutate, field,
                                                                          tmp_path):
    folder = _copy(tmp_path)
    _write(folder, mutate(_doc(folder)))
    assert field in _refused(folder)


def test_the_class_cases_are_what_they_claim():
    """The allow-list cases above name objects that really are reachable from an allowed
    module (the defect: any attribute of one was admitted)."""
    import collections
    import functools
    import weakref

    import torch.optim.lr_scheduler as sched
    assert sched.Counter is collections.Counter and sched.partial is functools.partial
    assert sched.ref is weakref.ref


@pytest.mark.parametrize("kw, field", [
    ({"wave_preview_s": [100]}, "wave_preview_s"),
    ({"gravity_lever": "moon"}, "gravity_lever"),
    ({"hs_range": [3.0, 1.0]}, "hs_range"),
    ({"no_such_setting": 1}, "no_such_setting"),
    ({"wave_preview_s": [1.0, 2.0]}, "observation_space.shape"),   # 13 observations, not 15
])
def test_env_kwargs_are_validated_at_load_naming_the_agent(kw, field, tmp_path):
    folder = _copy(tmp_path, to="my_agent")
    doc = _doc(folder)
    doc["env_kwargs"].update(kw)
    _write(folder, doc)
    msg = _refused(folder)
    assert field in msg and "'my_agent'" in msg, msg
    assert "'labelled'" in _refused(folder, name="labelled")


def test_deep_nesting_is_refused_without_recursion(tmp_path):
    folder = _copy(tmp_path)
    text = json.dumps(_doc(folder))
    for depth in (100_000, 40):
        deep = text[:-1] + ', "extra": ' + "[" * depth + "]" * depth + "}"
        (folder / "agent.json").write_text(deep)
        assert "nested deeper" in _refused(folder)


def test_an_oversized_agent_json_is_refused_before_it_is_parsed(tmp_path, monkeypatch):
    folder = _copy(tmp_path)
    doc = _doc(folder)
    doc["metadata"]["note"] = "x" * 2_000_000
    _write(folder, doc)
    parsed = []
    monkeypatch.setattr(saved.json, "loads", lambda *a, **k: parsed.append(1))
    assert "limit" in _refused(folder)
    assert not parsed


def test_invalid_json_is_refused(tmp_path):
    folder = _copy(tmp_path)
    (folder / "agent.json").write_text("{not json")
    assert "not valid JSON" in _refused(folder)
    (folder / "agent.json").write_bytes(b'{"a": "\xff"}')
    assert "not valid JSON" in _refused(folder)


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@pytest.mark.parametrize("net_arch", [6000, {"pi": [6000, 6000], "vf": [6000, 6000]},
                                      {"pi": [4096] * 16, "vf": [4096] * 16}],
                         ids=["int", "too wide", "in bounds, 0.5 G parameters"])
def test_a_huge_network_is_refused_fast_and_before_allocating(net_arch, tmp_path):
    """The last one passes the schema (each width within bounds) but would be 0.5 G
    parameters (2 GB): it is built on the meta device, compared with the weights' header and
    refused without allocating."""
    load_agent(_copy(tmp_path, to="warm"))                  # imports, numba, first env
    folder = _copy(tmp_path)
    doc = _doc(folder)
    doc["policy_kwargs"]["net_arch"] = net_arch
    _write(folder, doc)
    rss0, t0 = _peak_rss_mb(), time.perf_counter()
    with pytest.raises(AgentFileError, match="net_arch|does not fit the policy"):
        load_agent(folder)
    assert time.perf_counter() - t0 < 2.0
    assert _peak_rss_mb() - rss0 < 200


def _save_weights(folder: Path, change) -> None:
    from safetensors.torch import load_file, save_file
    state = load_file(str(folder / "policy.safetensors"))
    change(state)
    save_file(state, str(folder / "policy.safetensors"))


@pytest.mark.parametrize("value", [math.nan, math.inf], ids=["NaN", "inf"])
def test_non_finite_weights_are_refused(value, tmp_path):
    folder = _copy(tmp_path)
    _save_weights(folder, lambda s: s["action_net.weight"].fill_(value))
    msg = _refused(folder, "policy.safetensors")
    assert "action_net.weight" in msg and "non-finite" in msg


def test_weights_that_do_not_fit_the_policy_are_refused_naming_the_tensor(tmp_path):
    folder = _copy(tmp_path)
    _save_weights(folder, lambda s: s.pop("value_net.bias"))
    assert "value_net.bias" in _refused(folder, "policy.safetensors")


def test_a_weights_header_is_bounded_before_the_data_is_read(tmp_path):
    folder = _copy(tmp_path)
    weights = folder / "policy.safetensors"
    weights.write_bytes((10 ** 12).to_bytes(8, "little") + b"{}")
    assert "header" in _refused(folder, "policy.safetensors")
    header = json.dumps({"w": {"dtype": "F32", "shape": [100_000, 100_000],
                               "data_offsets": [0, 4 * 10 ** 10]}}).encode()
    weights.write_bytes(len(header).to_bytes(8, "little") + header)
    assert "parameters" in _refused(folder, "policy.safetensors")
    header = json.dumps({"w": {"dtype": "F32", "shape": [-1]}}).encode()
    weights.write_bytes(len(header).to_bytes(8, "little") + header)
    assert "'w'" in _refused(folder, "policy.safetensors")


@pytest.mark.parametrize("field, value", [("epsilon", 0.0), ("epsilon", math.nan),
                                          ("clip_obs", 0.0), ("clip_obs", math.nan),
                                          ("count", -1.0), ("mean", [math.nan] * 3),
                                          ("var", [-1.0] * 3)])
def test_obs_normalizer_refuses_statistics_that_give_nan_or_a_constant(field, value):
    kw = {"mean": np.zeros(3), "var": np.ones(3), field: value}
    with pytest.raises(ValueError, match=f"^{field}"):
        ObsNormalizer(**kw)
    assert ObsNormalizer(np.zeros(3), np.zeros(3), clip_obs=math.inf).clip_obs == math.inf


@pytest.mark.parametrize("algo", ["sac", "td3", "a2c", "recurrentppo", "ppo_sde"])
def test_other_algorithms_round_trip_through_the_checks(algo, tmp_path):
    """The meta-device comparison with the weights' header holds for the off-policy and
    recurrent policies too (twin critics, target networks, LSTMs), and for gSDE's
    exploration (it samples a matrix while the policy is built, which a meta tensor's
    argument check refused: a gSDE-trained agent did not load)."""
    sde = algo == "ppo_sde"
    algo = "ppo" if sde else algo
    from gymnasium import spaces
    from gyro_env.agents.learned.saved import ALGORITHMS, save_agent
    if algo == "recurrentppo":
        pytest.importorskip("sb3_contrib")
    env_kwargs = dict(_doc(agent_folder(SHIPPED))["env_kwargs"])
    cls = saved._algorithm(algo)
    policy_cls = cls.policy_aliases["MlpLstmPolicy" if algo == "recurrentppo" else "MlpPolicy"]
    policy = policy_cls(spaces.Box(-np.inf, np.inf, (15,), np.float32),
                        spaces.Box(-1.0, 1.0, (1,), np.float32), lambda _: 1e-3,
                        net_arch=[8, 8], **({"lstm_hidden_size": 8}
                                            if algo == "recurrentppo" else {}),
                        **({"use_sde": True, "log_std_init": -5.0} if sde else {}))
    name = "MlpLstmPolicy" if algo == "recurrentppo" else "MlpPolicy"
    assert algo in ALGORITHMS
    folder = save_agent(tmp_path / algo, policy, ObsNormalizer(np.zeros(15), np.ones(15)),
                        algo=algo, env_kwargs=env_kwargs, policy_name=name)
    agent = load_agent(folder)
    obs = np.random.default_rng(0).normal(size=(4, 15)).astype(np.float32)
    a, _ = agent.predict(obs, episode_start=np.ones(4, bool))
    assert a.shape == (4, 1) and np.all(np.isfinite(a))


def test_the_shipped_agents_pass_the_checks():
    assert len(shipped_agents()) == len([p for p in (Path(saved.__file__).parents[1] / "trained")
                                         .iterdir() if (p / "agent.json").is_file()])
    for name in shipped_agents():
        agent = load_agent(name)
        assert np.all(np.isfinite(agent.predict(np.zeros(15, np.float32))[0]))


# ---------------------------------------------------------------- where an agent is looked for

def test_the_root_folder_is_answered_at_once(tmp_path):
    t0 = time.perf_counter()
    with pytest.raises(FileNotFoundError, match="no agent in /: expected agent.json"):
        load_agent("/")
    assert time.perf_counter() - t0 < 1.0


def test_pickles_are_looked_for_only_where_the_layouts_put_them(tmp_path):
    deep = tmp_path / "run" / "a" / "b" / "c"
    deep.mkdir(parents=True)
    (deep / "model.zip").write_bytes(b"x")                 # no layout puts it there
    with pytest.raises(FileNotFoundError, match="no agent in"):
        load_agent(tmp_path / "run")
    zoo = tmp_path / "run" / "MonopileCMG-v0"               # RL Zoo's <env>/vecnormalize.pkl
    zoo.mkdir()
    (zoo / "vecnormalize.pkl").write_bytes(b"x")
    with pytest.raises(UnsafeAgentError, match="MonopileCMG-v0/vecnormalize.pkl"):
        load_agent(tmp_path / "run")


def test_a_path_to_agent_json_loads_its_folder(tmp_path):
    folder = _copy(tmp_path)
    assert load_agent(folder / "agent.json").path == str(folder)


# ---------------------------------------------------------------- names that mean one thing

def test_a_bare_name_is_the_shipped_agent_and_a_local_namesake_is_refused(tmp_path,
                                                                         monkeypatch):
    shipped = agent_folder(SHIPPED)
    monkeypatch.chdir(tmp_path)
    assert load_agent(SHIPPED).path == str(shipped)          # a clean folder: the shipped one
    _copy(tmp_path, "ppo_3x_cmg", to=SHIPPED)               # a different agent, same name
    with pytest.raises(ValueError, match="ambiguous") as info:
        load_agent(SHIPPED)
    msg = str(info.value)
    assert str(shipped) in msg and f"./{SHIPPED}" in msg
    assert str((tmp_path / SHIPPED).resolve()) in msg
    for local in (f"./{SHIPPED}", Path(SHIPPED), str(tmp_path / SHIPPED)):
        agent = load_agent(local)
        assert agent.env_kwargs.get("spin_momentum_scale") == 3.0, local   # the local one
        assert Path(agent.path).resolve() == (tmp_path / SHIPPED).resolve()


def test_a_bare_name_that_is_only_local_asks_for_a_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _copy(tmp_path, to="mine")
    with pytest.raises(ValueError, match=r"not a shipped agent .*write \./mine"):
        load_agent("mine")
    assert load_agent("./mine").name == "mine"
    with pytest.raises(FileNotFoundError, match=f"neither a path nor a shipped agent.*{SHIPPED}"):
        load_agent("nope")
    with pytest.raises(FileNotFoundError, match="no such file or folder"):
        load_agent("./nope")


# ---------------------------------------------------------------- the command line

def test_the_cli_prints_a_malformed_agent_as_one_line_with_status_2(tmp_path, capsys):
    folder = _copy(tmp_path)
    _write(folder, setting("obs_normalization.epsilon", 0.0)(_doc(folder)))
    assert cli.run(lambda argv: load_agent(folder), []) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(folder / "agent.json") in err
    assert "obs_normalization.epsilon" in err


def test_evaluate_refuses_a_bad_agent_before_simulating(tmp_path, capsys, monkeypatch):
    folder = _copy(tmp_path, to="bad_env")
    doc = _doc(folder)
    doc["env_kwargs"]["gravity_lever"] = "moon"
    _write(folder, doc)
    out = tmp_path / "out"
    status = cli.main(["evaluate", "--agent", str(folder), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert status == 2 and len(err.splitlines()) == 1, err
    assert "gravity_lever" in err and "'bad_env'" in err and not out.exists()
    monkeypatch.chdir(tmp_path)
    _copy(tmp_path, to=SHIPPED)                               # a local namesake
    status = cli.main(["evaluate", "--agent", SHIPPED, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert status == 2 and "ambiguous" in err and not out.exists(), err
