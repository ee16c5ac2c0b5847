"""Saved agents: a file format that runs no code when loaded, the shipped agents by name,
and (only on request) the pickle-based folders of SB3 and RL Zoo.

The format (``FORMAT``, version ``FORMAT_VERSION``) is a folder with two files:

* ``policy.safetensors`` -- the policy's weights, tensors only (the safetensors format has no
  code in it: it is a JSON header and raw little-endian arrays);
* ``agent.json`` -- the algorithm (``ppo``, ``sac``), the policy class by its SB3 alias
  (``MlpPolicy``) and its constructor arguments (classes such as ``activation_fn`` by name,
  resolved against an allow-list of torch and SB3 modules), the observation and action
  spaces, the environment keyword arguments the agent was trained with (they fix its
  observation layout, action scale and physics), the observation normalization's statistics
  as plain arrays, and free-form training metadata.

Loading it never unpickles anything. SB3's ``model.zip`` and ``vecnormalize.pkl`` (which
``pickle`` loads: a crafted file runs code on load) are opened only with
``trust_pickle=True`` -- *only for files you trust* -- and then RL Zoo's layout is
understood too (``<env>.zip`` / ``best_model.zip`` with ``<env>/config.yml`` and
``<env>/vecnormalize.pkl``). A model trained with normalization but missing its statistics
is an error, not a silently un-normalized run. :func:`convert_pickled_agent` turns a trusted
pickle-based folder into the safe format.

Shipped agents are package data (``gyro_env/agents/trained/<name>``), found by name::

    from gyro_env.agents import load_agent, shipped_agents
    shipped_agents()                      # ['ppo_3x_cmg', 'ppo_thesis_cmg']
    agent = load_agent("ppo_thesis_cmg")  # or a path to any agent folder
    env = agent.make_env()                # MonopileCMG-v0 as the agent was trained
"""

from __future__ import annotations

import importlib
import importlib.resources
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gyro_env._optional import require

__all__ = ["Agent", "ObsNormalizer", "UnsafeAgentError", "load_agent", "save_agent",
           "shipped_agents", "agent_folder", "convert_pickled_agent", "OBS_KWARGS",
           "PHYSICS_KWARGS",
           "FORMAT", "FORMAT_VERSION", "AGENT_FILE", "WEIGHTS_FILE", "PICKLE_FILES"]

FORMAT = "monopile-cmg-agent"
FORMAT_VERSION = 1
AGENT_FILE = "agent.json"
WEIGHTS_FILE = "policy.safetensors"
PICKLE_FILES = ("model.zip", "vecnormalize.pkl", "best_model.zip")

# the agent's interface to the env: its observation layout and its action scaling
OBS_KWARGS = ("gimbal_only_obs", "wave_sensor", "wave_preview_s", "max_torque_Nm")
# the model physics an agent was trained in, run with it wherever it goes
PHYSICS_KWARGS = ("gravity_lever",)

# algorithm name -> (module, class); the policy class is the algorithm's alias for it
ALGORITHMS = {"ppo": ("stable_baselines3", "PPO"), "sac": ("stable_baselines3", "SAC"),
              "td3": ("stable_baselines3", "TD3"), "a2c": ("stable_baselines3", "A2C"),
              "recurrentppo": ("sb3_contrib", "RecurrentPPO"),
              "tqc": ("sb3_contrib", "TQC")}
# classes named in agent.json (activation functions, optimizers, feature extractors) come
# only from these modules
_CLASS_MODULES = ("torch.nn.modules.activation", "torch.optim", "torch.nn",
                  "stable_baselines3.common.torch_layers")
_SKIP_CTOR = ("observation_space", "action_space", "lr_schedule")


class UnsafeAgentError(ValueError):
    """The folder holds only pickle-based files, which can run code when loaded."""


@dataclass(frozen=True)
class ObsNormalizer:
    """SB3 ``VecNormalize``'s observation normalization, frozen:
    ``clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs)``."""

    mean: np.ndarray
    var: np.ndarray
    count: float = 0.0
    clip_obs: float = 10.0
    epsilon: float = 1e-8

    def __post_init__(self) -> None:
        mean = np.asarray(self.mean, np.float64)
        var = np.asarray(self.var, np.float64)
        if mean.ndim != 1 or mean.shape != var.shape:
            raise ValueError(f"normalization mean {mean.shape} and var {var.shape} must be "
                             "equal 1-D shapes")
        if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and np.all(var >= 0)):
            raise ValueError("normalization statistics must be finite, with var >= 0")
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "var", var)

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        return np.clip((obs - self.mean) / np.sqrt(self.var + self.epsilon),
                       -self.clip_obs, self.clip_obs)

    @classmethod
    def from_vecnormalize(cls, vn) -> "ObsNormalizer | None":
        """The statistics of an SB3 ``VecNormalize`` (``None`` if it does not normalize
        observations)."""
        if not getattr(vn, "norm_obs", True):
            return None
        rms = vn.obs_rms
        return cls(np.array(rms.mean, np.float64), np.array(rms.var, np.float64),
                   float(rms.count), float(vn.clip_obs), float(vn.epsilon))

    def to_json(self) -> dict:
        return {"mean": self.mean.tolist(), "var": self.var.tolist(), "count": self.count,
                "clip_obs": self.clip_obs, "epsilon": self.epsilon}

    @classmethod
    def from_json(cls, d: dict) -> "ObsNormalizer":
        return cls(d["mean"], d["var"], float(d.get("count", 0.0)), float(d["clip_obs"]),
                   float(d["epsilon"]))


@dataclass
class Agent:
    """A trained policy behind the controllers' ``predict`` interface, with its observation
    normalization. ``env_kwargs`` are the environment settings it was trained with (its
    observation layout, action scale and physics); :meth:`make_env` builds that env."""

    policy: Any
    obs_normalizer: Any = None
    env_kwargs: dict = field(default_factory=dict)
    name: str = "agent"
    path: str | None = None
    algo: str = "ppo"
    policy_name: str = "MlpPolicy"
    metadata: dict = field(default_factory=dict)

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        o = np.asarray(obs, dtype=np.float32)
        if self.obs_normalizer is not None:
            o = self.obs_normalizer.normalize_obs(o).astype(np.float32)
        return self.policy.predict(o, state=state, episode_start=episode_start,
                                   deterministic=deterministic)

    @property
    def physics_kwargs(self) -> dict:
        """The model physics it was trained in (``gravity_lever``; the package default for
        an agent that recorded none)."""
        from gyro_env.params import SystemParams
        return {"gravity_lever": self.env_kwargs.get("gravity_lever",
                                                     SystemParams().gravity_lever)}

    @property
    def obs_kwargs(self) -> dict:
        """The env keyword arguments that fix the observation layout and action scale."""
        return {k: self.env_kwargs[k] for k in OBS_KWARGS if k in self.env_kwargs}

    def make_env(self, env_id: str = "MonopileCMG-v0", **overrides):
        """``gym.make(env_id)`` with the agent's training settings, ``overrides`` on top."""
        import gymnasium as gym

        import gyro_env  # noqa: F401  (registers the ids)
        return gym.make(env_id, **{**_env_kwargs_for_make(self.env_kwargs), **overrides})

    def __repr__(self) -> str:
        return f"Agent({self.name!r}, algo={self.algo!r}, path={self.path!r})"


def _env_kwargs_for_make(kw: dict) -> dict:
    out = dict(kw)
    for k in ("hs_range", "submergence_range", "wave_preview_s", "reward_weights"):
        if isinstance(out.get(k), list):
            out[k] = tuple(out[k])
    return out


# ---------------------------------------------------------------- shipped agents, names

def _trained_root():
    return importlib.resources.files("gyro_env.agents") / "trained"


def shipped_agents() -> list[str]:
    """Names of the agents shipped with the package (loadable by name)."""
    root = _trained_root()
    return sorted(p.name for p in root.iterdir()
                  if p.is_dir() and (p / AGENT_FILE).is_file())


_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


def agent_folder(name_or_path: str | Path) -> Path:
    """The folder of an agent given by path, or by the name of a shipped agent."""
    p = Path(name_or_path)
    if p.exists():
        return p
    name = str(name_or_path)
    if _NAME.match(name) and "/" not in name:
        cand = _trained_root() / name
        if cand.is_dir():
            return Path(str(cand))
    raise FileNotFoundError(
        f"no agent at {str(name_or_path)!r}: neither a path nor a shipped agent "
        f"(shipped: {', '.join(shipped_agents()) or 'none'})")


# ---------------------------------------------------------------- the safe format

def _class_name(obj) -> Any:
    if isinstance(obj, type):
        return {"class": f"{obj.__module__}.{obj.__qualname__}"}
    return obj


def _resolve_class(spec: dict):
    dotted = spec["class"]
    mod, _, name = dotted.rpartition(".")
    if not any(mod == m or mod.startswith(m + ".") for m in _CLASS_MODULES):
        raise ValueError(f"agent.json names the class {dotted!r}, which is not from the "
                         f"allowed modules {_CLASS_MODULES}")
    cls = getattr(importlib.import_module(mod), name, None)
    if not isinstance(cls, type):
        raise ValueError(f"agent.json names {dotted!r}, which is not a class")
    return cls


def _to_json_value(v):
    """Constructor arguments as JSON: classes by name, tuples as lists."""
    if isinstance(v, type):
        return _class_name(v)
    if isinstance(v, dict):
        return {str(k): _to_json_value(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_to_json_value(x) for x in v]
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        return v.item()
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    raise TypeError(f"cannot store {type(v).__name__} {v!r} in agent.json")


def _from_json_value(v):
    if isinstance(v, dict):
        if set(v) == {"class"}:
            return _resolve_class(v)
        return {k: _from_json_value(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_from_json_value(x) for x in v]
    return v


def _floats(a) -> list:
    """A float array as JSON (infinities as strings, which JSON lacks)."""
    return [x if math.isfinite(x) else ("inf" if x > 0 else "-inf")
            for x in np.asarray(a, np.float64).ravel().tolist()]


def _space_to_json(space) -> dict:
    from gymnasium import spaces
    if not isinstance(space, spaces.Box):
        raise TypeError(f"only Box spaces are supported, not {type(space).__name__}")
    return {"type": "Box", "shape": list(space.shape), "dtype": str(space.dtype),
            "low": _floats(space.low), "high": _floats(space.high)}


def _space_from_json(d: dict):
    from gymnasium import spaces
    if d.get("type") != "Box":
        raise ValueError(f"unsupported space {d.get('type')!r} in agent.json")
    shape = tuple(int(s) for s in d["shape"])
    dtype = np.dtype(d["dtype"])
    low = np.array([float(x) for x in d["low"]], dtype=dtype).reshape(shape)
    high = np.array([float(x) for x in d["high"]], dtype=dtype).reshape(shape)
    return spaces.Box(low, high, shape, dtype=dtype)


def _algorithm(algo: str):
    algo = algo.lower()
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; known: {sorted(ALGORITHMS)}")
    mod, cls = ALGORITHMS[algo]
    return getattr(require(mod, f"an agent trained with {cls}"), cls)


def _lstm_arguments(policy) -> dict:
    """sb3-contrib's recurrent policies leave their LSTM's size out of
    ``_get_constructor_parameters``; read it off the modules so the policy can be rebuilt."""
    lstm = getattr(policy, "lstm_actor", None)
    if lstm is None:
        return {}
    return {"lstm_hidden_size": int(lstm.hidden_size), "n_lstm_layers": int(lstm.num_layers),
            "shared_lstm": bool(policy.shared_lstm),
            "enable_critic_lstm": getattr(policy, "lstm_critic", None) is not None}


def save_agent(folder: str | Path, policy, obs_normalizer=None, *, algo: str,
               env_kwargs: dict, policy_name: str = "MlpPolicy",
               metadata: dict | None = None) -> Path:
    """Write ``policy`` (an SB3 policy, or a model with ``.policy``) and its normalization
    (an :class:`ObsNormalizer` or SB3 ``VecNormalize``) into ``folder`` in the safe format."""
    st = require("safetensors.torch", "saving an agent")
    policy = getattr(policy, "policy", policy)
    if obs_normalizer is not None and not isinstance(obs_normalizer, ObsNormalizer):
        obs_normalizer = ObsNormalizer.from_vecnormalize(obs_normalizer)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    ctor = {k: _to_json_value(v) for k, v in policy._get_constructor_parameters().items()
            if k not in _SKIP_CTOR}
    ctor.update(_lstm_arguments(policy))
    _algorithm(algo)                                          # a known algorithm
    doc = {"format": FORMAT, "format_version": FORMAT_VERSION, "algo": algo.lower(),
           "policy": policy_name, "policy_class": f"{type(policy).__module__}."
           f"{type(policy).__qualname__}", "policy_kwargs": ctor,
           "observation_space": _space_to_json(policy.observation_space),
           "action_space": _space_to_json(policy.action_space),
           "env_kwargs": _to_json_value(dict(env_kwargs)),
           "obs_normalization": None if obs_normalizer is None else obs_normalizer.to_json(),
           "metadata": _to_json_value(dict(metadata or {}))}
    from gyro_env import __version__
    doc["package_version"] = __version__
    tensors = {k: v.detach().cpu().contiguous() for k, v in policy.state_dict().items()}
    tmp_w, tmp_j = folder / (WEIGHTS_FILE + ".tmp"), folder / (AGENT_FILE + ".tmp")
    st.save_file(tensors, str(tmp_w))
    tmp_j.write_text(json.dumps(doc, indent=1) + "\n")
    tmp_w.chmod(0o644)
    tmp_w.replace(folder / WEIGHTS_FILE)
    tmp_j.replace(folder / AGENT_FILE)
    return folder


def _load_safe(folder: Path, name: str | None, device: str) -> Agent:
    st = require("safetensors.torch", "loading an agent")
    try:
        doc = json.loads((folder / AGENT_FILE).read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{folder / AGENT_FILE} is not valid JSON: {exc}") from None
    if doc.get("format") != FORMAT:
        raise ValueError(f"{folder / AGENT_FILE} is not a {FORMAT} file")
    if int(doc.get("format_version", 0)) > FORMAT_VERSION:
        raise ValueError(f"{folder / AGENT_FILE} has format version {doc['format_version']}; "
                         f"this package reads up to {FORMAT_VERSION}: upgrade monopile-cmg")
    if not (folder / WEIGHTS_FILE).is_file():
        raise FileNotFoundError(f"{folder} has {AGENT_FILE} but no {WEIGHTS_FILE}")
    algo_cls = _algorithm(doc["algo"])
    policy_cls = algo_cls.policy_aliases.get(doc["policy"])
    if policy_cls is None:
        raise ValueError(f"{doc['algo']} has no policy {doc['policy']!r}")
    try:
        kwargs = _from_json_value(doc["policy_kwargs"])
        policy = policy_cls(_space_from_json(doc["observation_space"]),
                            _space_from_json(doc["action_space"]), lambda _: 0.0, **kwargs)
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{folder / AGENT_FILE}: bad policy description ({exc})") from None
    try:
        state = st.load_file(str(folder / WEIGHTS_FILE), device="cpu")
    except Exception as exc:                 # safetensors' own error type: a corrupt file
        raise ValueError(f"{folder / WEIGHTS_FILE} is not a readable safetensors file "
                         f"({exc})") from None
    try:
        policy.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        raise ValueError(f"{folder / WEIGHTS_FILE} does not fit the policy in {AGENT_FILE}: "
                         f"{str(exc).splitlines()[0]}") from None
    policy.to(device)
    policy.set_training_mode(False)
    norm = doc.get("obs_normalization")
    return Agent(policy, None if norm is None else ObsNormalizer.from_json(norm),
                 dict(doc.get("env_kwargs") or {}), name or folder.name, str(folder),
                 doc["algo"], doc["policy"], dict(doc.get("metadata") or {}))


def load_agent(name_or_path: str | Path, name: str | None = None, device: str = "cpu", *,
               trust_pickle: bool = False) -> Agent:
    """Load an agent: a shipped one by name (:func:`shipped_agents`) or a folder.

    The default reads only the safe format (``agent.json`` + ``policy.safetensors``) and
    executes nothing from the files. ``trust_pickle=True`` -- **only for files you trust** --
    also reads SB3's pickle-based ``model.zip`` / ``vecnormalize.pkl`` (a run folder of
    earlier versions, a bare ``.zip``, or an RL Zoo experiment folder with
    ``<env>/config.yml``); a model trained with normalization whose statistics are missing
    raises ``FileNotFoundError``.
    """
    p = agent_folder(name_or_path)
    if p.is_dir() and (p / AGENT_FILE).is_file():
        return _load_safe(p, name, device)
    if not trust_pickle:
        found = [f.name for f in ([p] if p.is_file() else sorted(p.rglob("*")))
                 if f.suffix in (".zip", ".pkl")]
        if found:
            raise UnsafeAgentError(
                f"{p} holds pickle-based files ({', '.join(found[:4])}) and no {AGENT_FILE}. "
                "Loading a pickle can run arbitrary code: pass trust_pickle=True only for "
                "files you trust (or convert them once with convert_pickled_agent).")
        raise FileNotFoundError(f"no agent in {p}: expected {AGENT_FILE} and {WEIGHTS_FILE}")
    return _load_pickled(p, name, device)


# ---------------------------------------------------------------- pickle-based (trusted)

def _yaml_loader():
    """A safe YAML loader that also reads RL Zoo's ``OrderedDict`` files (as dicts) and
    refuses every other Python tag."""
    yaml = require("yaml", "reading a config file")

    class Loader(yaml.SafeLoader):
        pass

    def ordered(loader, node):
        args = loader.construct_sequence(node, deep=True)
        return dict(args[0]) if args else {}

    Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict",
                           ordered)
    return Loader


def read_yaml(path: Path) -> dict:
    """A YAML file (ours or RL Zoo's) as a dict, without running code."""
    yaml = require("yaml", "reading a config file")
    try:
        data = yaml.load(Path(path).read_text(), Loader=_yaml_loader())  # noqa: S506
    except yaml.YAMLError as exc:
        raise ValueError(f"{path} is not a readable config: {exc}".splitlines()[0]) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping, got {type(data).__name__}")
    return data


def _wants_normalization(normalize) -> bool:
    if isinstance(normalize, str):
        from gyro_env.agents.training import parse_python_literal
        normalize = parse_python_literal(normalize)
    if isinstance(normalize, dict):
        return bool(normalize.get("norm_obs", True))
    return bool(normalize)


def _find_pickled(p: Path) -> tuple[Path, Path | None, dict, str | None]:
    """(model file, its vecnormalize.pkl or None, config, algo) for our earlier run folders,
    RL Zoo experiment folders and bare zips."""
    if p.is_file():
        model, folder = p, p.parent
    else:
        folder = p
        zips = sorted(f for f in p.glob("*.zip"))
        model = p / "model.zip"
        if not model.exists():
            final = [f for f in zips if f.name != "best_model.zip"]
            model = final[0] if final else p / "best_model.zip"
        if not model.exists():
            raise FileNotFoundError(f"no model (.zip) in {p}")
    cfg, algo = {}, None
    # ours: config.yaml beside the model or one up (best/); RL Zoo: <env>/config.yml
    zoo_dirs = [d for d in folder.iterdir() if d.is_dir() and (d / "config.yml").exists()]
    norm_file = None
    for f in (folder / "config.yaml", folder.parent / "config.yaml"):
        if f.exists():
            cfg = read_yaml(f)
            algo = cfg.get("algo")
            for cand in (folder / "vecnormalize.pkl", f.parent / "vecnormalize.pkl"):
                if cand.exists():
                    norm_file = cand
                    break
            break
    else:
        if zoo_dirs:
            stats = zoo_dirs[0]
            cfg = read_yaml(stats / "config.yml")
            if (stats / "args.yml").exists():
                algo = read_yaml(stats / "args.yml").get("algo")
            if (stats / "vecnormalize.pkl").exists():
                norm_file = stats / "vecnormalize.pkl"
        elif (folder / "vecnormalize.pkl").exists():
            norm_file = folder / "vecnormalize.pkl"
    if algo is None and folder.parent.name.lower() in ALGORITHMS:     # RL Zoo: logs/<algo>/
        algo = folder.parent.name.lower()
    if _wants_normalization(cfg.get("normalize", False)) and norm_file is None:
        raise FileNotFoundError(
            f"{model} was trained with observation normalization (config 'normalize': "
            f"{cfg.get('normalize')!r}) but its vecnormalize.pkl is missing; without it the "
            "policy sees differently scaled observations and acts as a different controller")
    return model, norm_file, cfg, algo


def _load_pickled(p: Path, name: str | None, device: str) -> Agent:
    import pickle

    model_file, norm_file, cfg, algo = _find_pickled(p)
    if algo is None:
        raise ValueError(f"cannot tell the algorithm of {model_file}: no config names it")
    model = _algorithm(algo).load(str(model_file), device=device)
    norm = None
    if norm_file is not None:
        with open(norm_file, "rb") as fh:
            norm = ObsNormalizer.from_vecnormalize(pickle.load(fh))   # noqa: S301 (trusted)
    env_kwargs = dict(cfg.get("env_kwargs") or {})
    policy_name = cfg.get("policy", "MlpPolicy")
    if not isinstance(policy_name, str):
        policy_name = "MlpPolicy"
    folder = model_file.parent
    return Agent(model.policy, norm, env_kwargs, name or folder.name, str(folder),
                 str(algo).lower(), policy_name, {"converted_from": model_file.name})


def convert_pickled_agent(src: str | Path, dst: str | Path, *, trust_pickle: bool = False,
                          metadata: dict | None = None) -> Path:
    """Convert a pickle-based agent folder (SB3 / RL Zoo; **only one you trust**) into the
    safe format in ``dst``. ``trust_pickle=True`` is required, as for :func:`load_agent`."""
    if not trust_pickle:
        raise UnsafeAgentError("converting reads pickle files: pass trust_pickle=True "
                               "only for files you trust")
    agent = load_agent(src, trust_pickle=True)
    meta = {**agent.metadata, **(metadata or {})}
    return save_agent(dst, agent.policy, agent.obs_normalizer, algo=agent.algo,
                      env_kwargs=agent.env_kwargs, policy_name=agent.policy_name,
                      metadata=meta)
