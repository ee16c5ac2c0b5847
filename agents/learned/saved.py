"""Saved agents: a file format that runs no code when loaded, the shipped agents by name,
and (only on request) the pickle-based folders of SB3 and RL Zoo.

The format (``FORMAT``, version ``FORMAT_VERSION``) is a folder with two files:

* ``policy.safetensors`` -- the policy's weights, tensors only (the safetensors format has no
  code in it: it is a JSON header and raw little-endian arrays);
* ``agent.json`` -- the algorithm (``ppo``, ``sac``), the policy class by its SB3 alias
  (``MlpPolicy``) and its constructor arguments (classes such as ``activation_fn`` by name,
  resolved against an allow-list of torch and SB3 modules), the observation and action
  spaces, the id of the environment it was trained in (``env_id``: ``MonopileCMG-v1`` or the
  thesis' ``MonopileCMG-v0``, :mod:`gyro_env.envs.registration`; inferred from the gravity lever
  in files that predate it), the environment keyword arguments the agent was trained with
  (they fix its observation layout, action scale and physics), the observation
  normalization's statistics as plain arrays, and free-form training metadata.

Loading it never unpickles anything. SB3's ``model.zip`` and ``vecnormalize.pkl`` (which
``pickle`` loads: a crafted file runs code on load) are opened only with
``trust_pickle=True`` -- *only for files you trust* -- and then RL Zoo's layout is
understood too (``<env>.zip`` / ``best_model.zip`` with ``<env>/config.yml`` and
``<env>/vecnormalize.pkl``). A model trained with normalization but missing its statistics
is an error, not a silently un-normalized run. :func:`convert_pickled_agent` turns a trusted
pickle-based folder into the safe format.

Loading checks ``agent.json`` against its schema before anything is built (every field's
kind and range, the spaces' shapes, the network's widths, the size of the file and its
nesting, the normalization's statistics; the classes it names must be *defined* in the
allowed torch / SB3 modules and be of the kind the argument takes; the environment keyword
arguments are validated by the environment), then the weights file's header: the policy is
built on PyTorch's ``meta`` device first (shapes, no memory) and must match the header's
tensors, at most ``MAX_PARAMETERS`` of them, before it is built for real. A refusal is an
:class:`AgentFileError` (a ``ValueError``), one line that starts with the file and names the
field.

Shipped agents are package data (``gyro_env/agents/trained/<name>``), found by name. A bare
name (``ppo_thesis_cmg``) is always a shipped agent, a path (a ``pathlib.Path``, or text with
a separator or a leading ``.``: ``./ppo_thesis_cmg``) always a path; a bare name that is also
a file or folder in the working directory is refused as ambiguous::

    from gyro_env.agents import load_agent, shipped_agents
    shipped_agents()          # ['mpc_student_thesis_cmg', 'ppo_3x_cmg', 'ppo_thesis_cmg']
    agent = load_agent("ppo_thesis_cmg")  # or a path to any agent folder
    agent.env_id                          # 'MonopileCMG-v1': the env it was trained in
    env = agent.make_env()                # that env, with the agent's training settings
"""

from __future__ import annotations

import copy
import importlib
import importlib.resources
import json
import math
import os
import re
import reprlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gyro_env._util.optional import require
from gyro_env.envs.registration import ENV_ID, canonical_env_id, env_id_for, physics_of

from gyro_env.agents.learned.zoo import parse_python_literal, read_yaml  # noqa: F401 (read_yaml: API)

__all__ = ["Agent", "ObsNormalizer", "UnsafeAgentError", "AgentFileError", "load_agent",
           "save_agent", "shipped_agents", "shipped_folder", "agent_folder", "convert_pickled_agent",
           "OBS_KWARGS", "PHYSICS_KWARGS", "FORMAT", "FORMAT_VERSION", "AGENT_FILE",
           "WEIGHTS_FILE", "PICKLE_FILES", "MAX_PARAMETERS"]

FORMAT = "monopile-cmg-agent"
FORMAT_VERSION = 1
AGENT_FILE = "agent.json"
WEIGHTS_FILE = "policy.safetensors"
PICKLE_FILES = ("model.zip", "vecnormalize.pkl", "best_model.zip")

# the agent's interface to the env: its observation layout and its action scaling
OBS_KWARGS = ("gimbal_only_obs", "wave_sensor", "wave_sensor_config", "wave_preview_s",
              "max_torque_Nm")
# the model physics an agent was trained in, run with it wherever it goes
PHYSICS_KWARGS = ("gravity_lever",)

# algorithm name -> (module, class); the policy class is the algorithm's alias for it
ALGORITHMS = {"ppo": ("stable_baselines3", "PPO"), "sac": ("stable_baselines3", "SAC"),
              "td3": ("stable_baselines3", "TD3"), "a2c": ("stable_baselines3", "A2C"),
              "recurrentppo": ("sb3_contrib", "RecurrentPPO"),
              "tqc": ("sb3_contrib", "TQC")}
# classes named in agent.json (activation functions, optimizers, feature extractors) must be
# defined in these modules (and of the kind the argument takes)
_CLASS_MODULES = ("torch.nn", "torch.optim", "stable_baselines3.common.torch_layers")
_SKIP_CTOR = ("observation_space", "action_space", "lr_schedule")

# bounds of an agent file, checked before anything is built
MAX_AGENT_FILE_BYTES = 1 << 20         # agent.json (the shipped ones: 3 KB)
MAX_HEADER_BYTES = 1 << 22             # the safetensors header, JSON
MAX_DEPTH = 32                         # nesting of JSON objects and lists
MAX_PARAMETERS = 50_000_000            # values in the weights (the shipped agents: 37 k)
MAX_WIDTH, MAX_LAYERS = 4096, 16       # net_arch: the width of a layer, layers per network
MAX_SPACE_SIZE = 4096                  # values in the observation or the action


class UnsafeAgentError(ValueError):
    """The folder holds only pickle-based files, which can run code when loaded."""


class AgentFileError(ValueError):
    """A malformed agent file: the message starts with the file and names the field."""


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
        """Refuses (``ValueError``, the message starting with the field) statistics that
        would give NaN or a constant controller at the first ``predict``."""
        mean = np.asarray(self.mean, np.float64)
        var = np.asarray(self.var, np.float64)
        if mean.ndim != 1 or mean.shape != var.shape:
            raise ValueError(f"mean {mean.shape} and var {var.shape} must be equal 1-D shapes")
        if not np.all(np.isfinite(mean)):
            raise ValueError("mean must hold finite numbers")
        if not (np.all(np.isfinite(var)) and np.all(var >= 0)):
            raise ValueError("var must hold finite numbers >= 0")
        count, clip, eps = float(self.count), float(self.clip_obs), float(self.epsilon)
        for name, v, ok, what in (
                ("count", count, math.isfinite(count) and count >= 0, "a finite number >= 0"),
                ("clip_obs", clip, clip > 0, "a number > 0 (inf: no clipping)"),
                ("epsilon", eps, math.isfinite(eps) and eps > 0, "a finite number > 0")):
            if not ok:
                raise ValueError(f"{name} must be {what}; got {v!r}")
        for name, v in (("mean", mean), ("var", var), ("count", count), ("clip_obs", clip),
                        ("epsilon", eps)):
            object.__setattr__(self, name, v)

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
    normalization. ``env_id`` is the environment it was trained in and ``env_kwargs`` its
    settings there (its observation layout, action scale and physics); :meth:`make_env`
    builds that env."""

    policy: Any
    obs_normalizer: Any = None
    env_kwargs: dict = field(default_factory=dict)
    name: str = "agent"
    path: str | None = None
    algo: str = "ppo"
    policy_name: str = "MlpPolicy"
    metadata: dict = field(default_factory=dict)
    env_id: str = ENV_ID
    #: a residual policy's base controller and scale (:mod:`gyro_env.agents.learned.residual`):
    #: the action is ``clip(base(obs) + scale * policy(obs), -1, 1)``
    residual: Any = None

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = True):
        raw = np.asarray(obs, dtype=np.float32)
        o = raw
        if self.obs_normalizer is not None:
            o = self.obs_normalizer.normalize_obs(o).astype(np.float32)
        action, state = self.policy.predict(o, state=state, episode_start=episode_start,
                                            deterministic=deterministic)
        if self.residual is not None:
            base, _ = self._base_controller().predict(raw)
            action = self.residual.combine(base, action)
        return action, state

    def _base_controller(self):
        base = self.__dict__.get("_base")
        if base is None:
            from gyro_env.envs.monopile import MonopileCMGEnv
            env = MonopileCMGEnv(**_env_kwargs_for_make(self.env_kwargs))
            base = self.__dict__["_base"] = self.residual.controller(env.cfg)
            env.close()
        return base

    @property
    def physics_kwargs(self) -> dict:
        """The model physics it was trained in (``gravity_lever``: its env id's, unless its
        ``env_kwargs`` name it)."""
        return {"gravity_lever": self.env_kwargs.get(
            "gravity_lever", physics_of(self.env_id)["gravity_lever"])}

    @property
    def obs_kwargs(self) -> dict:
        """The env keyword arguments that fix the observation layout and action scale."""
        return {k: self.env_kwargs[k] for k in OBS_KWARGS if k in self.env_kwargs}

    def make_env(self, env_id: str | None = None, **overrides):
        """``gym.make`` of the env it was trained in (``env_id``: another one, whose
        physics then replace the agent's) with the agent's training settings, ``overrides``
        on top."""
        import gymnasium as gym

        import gyro_env  # noqa: F401  (registers the ids)
        kw = _env_kwargs_for_make(self.env_kwargs)
        if env_id is not None:
            for k in PHYSICS_KWARGS:                 # the requested env's physics, not ours
                kw.pop(k, None)
        return gym.make(env_id or self.env_id, **{**kw, **overrides})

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


def shipped_folder(name: str) -> Path:
    """Where the shipped agent ``name`` is (whatever lies in the working directory)."""
    if name not in shipped_agents():
        raise FileNotFoundError(f"{name!r} is not a shipped agent (shipped: {shipped_agents()})")
    return Path(str(_trained_root() / name))


def shipped_agents() -> list[str]:
    """Names of the agents shipped with the package (loadable by name)."""
    root = _trained_root()
    return sorted(p.name for p in root.iterdir()
                  if p.is_dir() and (p / AGENT_FILE).is_file())


_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")


def _is_path(name_or_path) -> bool:
    """A ``pathlib.Path`` (any ``os.PathLike``), or text with a separator, a leading ``.``
    or a drive: a path. Anything else is a bare name, which means a shipped agent."""
    if isinstance(name_or_path, os.PathLike):
        return True
    s = str(name_or_path)
    return ("/" in s or os.sep in s or bool(os.altsep and os.altsep in s)
            or s.startswith(".") or Path(s).is_absolute() or bool(Path(s).drive))


def agent_folder(name_or_path: str | Path) -> Path:
    """The folder of an agent given by path, or by the bare name of a shipped agent.

    A bare name never means a local folder: ``"ppo_thesis_cmg"`` is the shipped agent and
    ``"./ppo_thesis_cmg"`` the folder here; a bare name that is also a file or folder in the
    working directory is refused as ambiguous (``ValueError``), as is a bare name that is
    only local."""
    if _is_path(name_or_path):
        p = Path(name_or_path)
        if not p.exists():
            raise FileNotFoundError(f"no agent at {str(p)!r}: no such file or folder")
        return p
    name = str(name_or_path)
    shipped = shipped_agents()
    listing = f"shipped: {', '.join(shipped) or 'none'}"
    local = bool(_NAME.match(name)) and Path(name).exists()
    if name in shipped:
        folder = shipped_folder(name)
        if local:
            raise ValueError(
                f"{name!r} is ambiguous: the shipped agent {name} ({folder}) and the local "
                f"{'folder' if Path(name).is_dir() else 'file'} {Path(name).resolve()}; write "
                f"./{name} for the local one, or the shipped one's full path")
        return folder
    if local:
        raise ValueError(f"{name!r} is not a shipped agent ({listing}); a bare name means a "
                         f"shipped agent: write ./{name} for the local folder")
    raise FileNotFoundError(
        f"no agent at {name!r}: neither a path nor a shipped agent ({listing})")


# ---------------------------------------------------------------- the safe format

def _class_name(obj) -> Any:
    if isinstance(obj, type):
        return {"class": f"{obj.__module__}.{obj.__qualname__}"}
    return obj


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
               metadata: dict | None = None, env_id: str | None = None,
               residual=None) -> Path:
    """Write ``policy`` (an SB3 policy, or a model with ``.policy``) and its normalization
    (an :class:`ObsNormalizer` or SB3 ``VecNormalize``) into ``folder`` in the safe format.
    ``env_id``: the env it was trained in (default: the one whose physics ``env_kwargs``
    name, :func:`gyro_env.envs.registration.env_id_for`). ``residual``: a residual policy's
    :class:`~gyro_env.agents.learned.residual.Residual` (recorded; loading adds its base again)."""
    from gyro_env.agents.learned.residual import residual_from_json
    st = require("safetensors.torch", "saving an agent")
    residual = residual_from_json(residual)
    policy = getattr(policy, "policy", policy)
    if obs_normalizer is not None and not isinstance(obs_normalizer, ObsNormalizer):
        obs_normalizer = ObsNormalizer.from_vecnormalize(obs_normalizer)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    ctor = {k: _to_json_value(v) for k, v in policy._get_constructor_parameters().items()
            if k not in _SKIP_CTOR}
    ctor.update(_lstm_arguments(policy))
    _algorithm(algo)                                          # a known algorithm
    env_id = _trained_env_id(env_id, env_kwargs)
    doc = {"format": FORMAT, "format_version": FORMAT_VERSION, "algo": algo.lower(),
           "env_id": env_id,
           "policy": policy_name, "policy_class": f"{type(policy).__module__}."
           f"{type(policy).__qualname__}", "policy_kwargs": ctor,
           "observation_space": _space_to_json(policy.observation_space),
           "action_space": _space_to_json(policy.action_space),
           "env_kwargs": _to_json_value(dict(env_kwargs)),
           "obs_normalization": None if obs_normalizer is None else obs_normalizer.to_json(),
           "metadata": _to_json_value(dict(metadata or {}))}
    if residual is not None:
        doc["residual"] = residual.to_json()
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


# ---------------------------------------------------------------- agent files, checked

_KINDS = {str: "a string", int: "an integer", float: "a number", bool: "true or false",
          dict: "an object", list: "a list"}
_repr = reprlib.Repr()                     # short reprs of values in messages
_repr.maxstring = _repr.maxother = 40
_repr.maxlist = _repr.maxdict = 4
_show = _repr.repr


def _is(v, kind) -> bool:
    """``v`` is a JSON value of ``kind`` (``float``: any number; a bool is no number)."""
    if kind in (int, float):
        return isinstance(v, (int, float) if kind is float else int) and not isinstance(v, bool)
    return isinstance(v, kind)


def _int_in(v, low: int, high: int) -> bool:
    return _is(v, int) and low <= v <= high


def _error(path, field: str, what: str) -> AgentFileError:
    return AgentFileError(f"{path}: {field} {what}")


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _require(d: dict, key: str, kind, path, where: str = "", *, optional: bool = False):
    """``d[key]``, which must be of ``kind``; missing or null is an error unless
    ``optional`` (then ``None``). ``where`` prefixes the field's name in messages."""
    v = d.get(key)
    if v is None and optional:
        return None
    if key not in d:
        raise _error(path, where + key, "is missing")
    if not _is(v, kind):
        raise _error(path, where + key, f"must be {_KINDS[kind]}; got {_show(v)}")
    return v


def _read_json(path: Path, limit: int, data: bytes | None = None):
    """The JSON document in ``path`` (or ``data`` read from it), at most ``limit`` bytes and
    ``MAX_DEPTH`` levels deep: checked without recursion, so any nesting is refused cleanly."""
    from gyro_env._util.files import read_json
    try:
        return read_json(path, max_bytes=limit, max_depth=MAX_DEPTH, data=data,
                         allow_nan=True)       # the schema names the field that holds one
    except ValueError as exc:                              # one line, naming the file
        raise AgentFileError(str(exc)) from None


def _resolve_class(spec: dict, base: type, field: str, path):
    """The class that ``{"class": "module.Name"}`` names: defined in the allowed modules
    (not merely reachable from one) and a subclass of ``base``."""
    def allowed(module: str) -> bool:
        return any(module == m or module.startswith(m + ".") for m in _CLASS_MODULES)

    dotted = spec["class"]
    if not (isinstance(dotted, str) and re.fullmatch(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)+", dotted)):
        raise _error(path, field + ".class", f"must be a dotted class name such as "
                     f"'torch.nn.Tanh'; got {_show(dotted)}")
    mod, _, name = dotted.rpartition(".")
    if not allowed(mod):
        raise _error(path, field, f"names the class {dotted!r}, which is not from the allowed "
                     f"modules {_CLASS_MODULES}")
    try:
        cls = getattr(importlib.import_module(mod), name, None)
    except ImportError:
        cls = None
    if not (isinstance(cls, type) and allowed(cls.__module__) and issubclass(cls, base)):
        raise _error(path, field, f"names {dotted!r}, which is not a {base.__qualname__} "
                     f"subclass defined in the allowed modules {_CLASS_MODULES}")
    return cls


def _from_json_value(v, field: str, path, base: type):
    """A constructor argument from JSON: ``{"class": ...}`` resolved (a ``base``)."""
    if isinstance(v, dict):
        if set(v) == {"class"}:
            return _resolve_class(v, base, field, path)
        return {k: _from_json_value(x, f"{field}.{k}", path, base) for k, x in v.items()}
    if isinstance(v, list):
        return [_from_json_value(x, f"{field}[{i}]", path, base) for i, x in enumerate(v)]
    return v


# policy_kwargs with a fixed kind: sizes (their upper bound), flags (or null), numbers
_POLICY_SIZES = {"lstm_hidden_size": MAX_WIDTH, "n_lstm_layers": MAX_LAYERS,
                 "n_critics": MAX_LAYERS, "n_quantiles": MAX_WIDTH}
_POLICY_FLAGS = ("normalize_images", "use_sde", "ortho_init", "squash_output", "full_std",
                 "use_expln", "share_features_extractor", "shared_lstm", "enable_critic_lstm")
_POLICY_NUMBERS = ("log_std_init", "clip_mean")


def _check_net_arch(v, field: str, path) -> None:
    """SB3's ``net_arch``: null, a list of layer widths, or a dict of them (pi, vf, qf)."""
    for key, layers in (v.items() if isinstance(v, dict) else [(None, v)]):
        f = field if key is None else f"{field}.{key}"
        if key not in (None, "pi", "vf", "qf"):
            raise _error(path, f, "is not one of net_arch's networks (pi, vf, qf)")
        if not (layers is None and key is None or isinstance(layers, list)
                and len(layers) <= MAX_LAYERS
                and all(_int_in(w, 1, MAX_WIDTH) for w in layers)):
            raise _error(path, f, f"must be a list of at most {MAX_LAYERS} layer widths, each "
                         f"an integer in 1..{MAX_WIDTH}; got {_show(layers)}")


def _policy_kwargs(kw: dict, path) -> dict:
    """``policy_kwargs`` checked and with its classes resolved: activations and feature
    extractors ``nn.Module`` subclasses, the optimizer a ``torch.optim.Optimizer``."""
    import torch
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
    bases = {"activation_fn": torch.nn.Module, "features_extractor_class": BaseFeaturesExtractor,
             "optimizer_class": torch.optim.Optimizer}
    for key, v in kw.items():
        field = f"policy_kwargs.{key}"
        if key == "net_arch":
            _check_net_arch(v, field, path)
        elif key in _POLICY_SIZES and not _int_in(v, 1, _POLICY_SIZES[key]):
            raise _error(path, field, f"must be an integer in 1..{_POLICY_SIZES[key]}; "
                         f"got {_show(v)}")
        elif key in _POLICY_FLAGS and not (v is None or isinstance(v, bool)):
            raise _error(path, field, f"must be true, false or null; got {_show(v)}")
        elif key in _POLICY_NUMBERS and not (_is(v, float) and math.isfinite(v)):
            raise _error(path, field, f"must be a finite number; got {_show(v)}")
        elif key in bases and not (isinstance(v, dict) and set(v) == {"class"}):
            raise _error(path, field, f'must name a class, {{"class": "module.Name"}}; '
                         f"got {_show(v)}")
    return {k: _from_json_value(v, f"policy_kwargs.{k}", path, bases.get(k, torch.nn.Module))
            for k, v in kw.items()}


def _check_space(doc: dict, key: str, path) -> tuple[int, ...]:
    """A ``Box`` space's description checked; returns its shape."""
    d = _require(doc, key, dict, path)
    where = key + "."
    if d.get("type") != "Box":
        raise _error(path, where + "type", f"must be 'Box'; got {_show(d.get('type'))}")
    shape = _require(d, "shape", list, path, where)
    if not (1 <= len(shape) <= 4 and all(_int_in(n, 1, MAX_SPACE_SIZE) for n in shape)
            and math.prod(shape) <= MAX_SPACE_SIZE):
        raise _error(path, where + "shape", f"must be 1 to 4 integers >= 1, at most "
                     f"{MAX_SPACE_SIZE} values in all; got {_show(shape)}")
    if _require(d, "dtype", str, path, where) not in ("float32", "float64"):
        raise _error(path, where + "dtype", f"must be 'float32' or 'float64'; "
                     f"got {_show(d['dtype'])}")
    bounds = []
    for b in ("low", "high"):
        v = _require(d, b, list, path, where)
        if len(v) != math.prod(shape) or not all(
                x in ("inf", "-inf") or _is(x, float) and not math.isnan(x) for x in v):
            raise _error(path, where + b, f"must hold {math.prod(shape)} numbers (or 'inf', "
                         f"'-inf'), none NaN; got {_show(v)}")
        bounds.append([float(x) for x in v])
    if any(lo > hi for lo, hi in zip(*bounds)):
        raise _error(path, where + "low", "must not exceed high")
    return tuple(shape)


def _normalizer(d: dict, shape: tuple, path) -> ObsNormalizer:
    where = "obs_normalization."
    for key in ("mean", "var"):
        v = _require(d, key, list, path, where)
        if len(v) != math.prod(shape) or not all(_is(x, float) for x in v):
            raise _error(path, where + key, f"must hold {math.prod(shape)} numbers, one per "
                         f"value of the observation space {list(shape)}; got {len(v)} values")
    for key in ("clip_obs", "epsilon"):
        _require(d, key, float, path, where)
    _require(d, "count", float, path, where, optional=True)
    try:
        return ObsNormalizer.from_json(d)
    except ValueError as exc:                      # the message starts with the field
        raise AgentFileError(f"{path}: {where}{exc}") from None


@dataclass
class _AgentDoc:
    """An ``agent.json`` after its schema check."""
    algo: str
    policy_name: str
    policy_kwargs: dict
    observation_shape: tuple
    action_shape: tuple
    normalizer: ObsNormalizer | None
    doc: dict
    residual: Any = None


#: the env of a file that records neither an env id nor a gravity lever: the package's
#: writers record the lever since the physical lever became the default (0.1.0), so such a
#: file was trained with the weight at the reference point, the thesis' model
UNRECORDED_ENV_ID = "MonopileCMG-v0"


def _trained_env_id(env_id: str | None, env_kwargs: dict, *,
                    unrecorded: str | None = None) -> str:
    """The env id an agent was trained in: ``env_id`` (checked to agree with a gravity lever
    in ``env_kwargs``), or the one whose physics ``env_kwargs`` name, or, where they name
    none, ``unrecorded`` (files: :data:`UNRECORDED_ENV_ID`; new agents: the default)."""
    lever = env_kwargs.get("gravity_lever")
    if env_id is None:
        return env_id_for(lever) if lever is not None or unrecorded is None else unrecorded
    env_id = canonical_env_id(env_id)
    if lever is not None and lever != physics_of(env_id)["gravity_lever"]:
        raise ValueError(f"env_id {env_id!r} has gravity_lever="
                         f"{physics_of(env_id)['gravity_lever']!r}, but env_kwargs say {lever!r}")
    return env_id


def _check_doc(doc, path) -> _AgentDoc:
    """Every field of ``agent.json`` checked for kind and range (classes resolved)."""
    if not isinstance(doc, dict):
        raise AgentFileError(f"{path}: the top level must be a JSON object; got a "
                             f"{type(doc).__name__}")
    if _require(doc, "format", str, path) != FORMAT:
        raise _error(path, "format", f"must be {FORMAT!r}; got {_show(doc['format'])}")
    version = _require(doc, "format_version", int, path)
    if version < 1:
        raise _error(path, "format_version", f"must be an integer >= 1; got {version}")
    if version > FORMAT_VERSION:
        raise _error(path, "format_version", f"is {version}; this package reads up to "
                     f"{FORMAT_VERSION}: upgrade monopile-cmg")
    algo = _require(doc, "algo", str, path).lower()
    if algo not in ALGORITHMS:
        raise _error(path, "algo", f"must be one of {sorted(ALGORITHMS)}; got {_show(algo)}")
    policy_name = _require(doc, "policy", str, path)
    if policy_name not in _algorithm(algo).policy_aliases:
        raise _error(path, "policy", f"must be one of {algo}'s policies "
                     f"{sorted(_algorithm(algo).policy_aliases)}; got {_show(policy_name)}")
    _require(doc, "policy_class", str, path, optional=True)
    kwargs = _policy_kwargs(_require(doc, "policy_kwargs", dict, path), path)
    obs_shape = _check_space(doc, "observation_space", path)
    act_shape = _check_space(doc, "action_space", path)
    norm = _require(doc, "obs_normalization", dict, path, optional=True)
    normalizer = None if norm is None else _normalizer(norm, obs_shape, path)
    for key in ("env_kwargs", "metadata"):
        _require(doc, key, dict, path, optional=True)
    _require(doc, "package_version", str, path, optional=True)
    env_id = _require(doc, "env_id", str, path, optional=True)
    if env_id is not None:
        try:
            canonical_env_id(env_id)
        except ValueError as exc:
            raise _error(path, "env_id", str(exc).removeprefix("env_id ")) from None
    from gyro_env.agents.learned.residual import residual_from_json
    try:
        residual = residual_from_json(_require(doc, "residual", dict, path, optional=True))
    except ValueError as exc:
        raise _error(path, "residual", str(exc).removeprefix("residual ")) from None
    return _AgentDoc(algo, policy_name, kwargs, obs_shape, act_shape, normalizer, doc,
                     residual)


def _check_env_kwargs(a: _AgentDoc, path, label: str) -> dict:
    """The agent's environment keyword arguments, validated by building its env (cheap: no
    episode is started), which must also have the policy's observation and action shapes."""
    from gyro_env.envs.monopile import MonopileCMGEnv
    kw = dict(a.doc.get("env_kwargs") or {})
    try:
        env = MonopileCMGEnv(**_env_kwargs_for_make(kw))
    except (ValueError, TypeError) as exc:
        raise _error(path, "env_kwargs", f"of agent {label!r} are refused by the "
                     f"environment: {_first_line(exc)}") from None
    env.close()
    try:
        _trained_env_id(a.doc.get("env_id"), kw)
    except ValueError as exc:
        raise _error(path, "env_id", f"of agent {label!r}: {exc}") from None
    for key, have, want in (("observation_space", a.observation_shape,
                             env.observation_space.shape),
                            ("action_space", a.action_shape, env.action_space.shape)):
        if tuple(have) != tuple(want):
            raise _error(path, f"{key}.shape", f"{list(have)} does not fit agent {label!r}'s "
                         f"env_kwargs, whose environment has {list(want)}")
    return kw


def _weights_shapes(wpath: Path) -> dict[str, tuple]:
    """The tensors' shapes in a safetensors file's header (8 bytes, little-endian: the
    length of a JSON header with each tensor's dtype and shape), read without the data; at
    most ``MAX_PARAMETERS`` values in all."""
    with open(wpath, "rb") as fh:
        head = fh.read(8)
        size = int.from_bytes(head, "little")
        if len(head) < 8 or size > MAX_HEADER_BYTES:
            raise AgentFileError(f"{wpath}: not a readable safetensors file (its header "
                                 f"claims {size} bytes; at most {MAX_HEADER_BYTES})")
        header = _read_json(wpath, MAX_HEADER_BYTES, fh.read(size))
    if not isinstance(header, dict):
        raise AgentFileError(f"{wpath}: not a readable safetensors file (no header object)")
    shapes = {}
    for key, t in header.items():
        shape = t.get("shape") if isinstance(t, dict) else None
        if key == "__metadata__":
            continue
        if not (isinstance(shape, list) and all(_int_in(n, 0, MAX_PARAMETERS) for n in shape)):
            raise _error(wpath, f"tensor {key!r}", f"has no valid shape; got {_show(shape)}")
        shapes[key] = tuple(shape)
    total = sum(math.prod(s) for s in shapes.values())
    if total > MAX_PARAMETERS:
        raise AgentFileError(f"{wpath}: {total} parameters, more than the {MAX_PARAMETERS} "
                             "an agent may have")
    return shapes


def _shapes_on_meta(build) -> dict[str, tuple]:
    """The state dict's shapes of the module ``build()`` makes, built on PyTorch's ``meta``
    device: no memory is allocated, whatever the sizes (``Tensor.to`` keeps a meta tensor
    on meta: SB3 moves its networks ``.to(device)`` while building them)."""
    import torch
    from torch.overrides import TorchFunctionMode

    class StayOnMeta(TorchFunctionMode):
        def __torch_function__(self, func, types, args=(), kwargs=None):
            if func is torch.Tensor.to and args and getattr(args[0], "is_meta", False):
                return args[0]
            return func(*args, **(kwargs or {}))

    with torch.device("meta"), StayOnMeta():
        return {k: tuple(v.shape) for k, v in build().state_dict().items()}


def _load_safe(folder: Path, name: str | None, device: str) -> Agent:
    st = require("safetensors.torch", "loading an agent")
    import torch
    path, wpath = folder / AGENT_FILE, folder / WEIGHTS_FILE
    label = name or folder.name
    a = _check_doc(_read_json(path, MAX_AGENT_FILE_BYTES), path)
    env_kwargs = _check_env_kwargs(a, path, label)
    if not wpath.is_file():
        raise FileNotFoundError(f"{folder} has {AGENT_FILE} but no {WEIGHTS_FILE}")
    policy_cls = _algorithm(a.algo).policy_aliases[a.policy_name]

    def build():
        return policy_cls(_space_from_json(a.doc["observation_space"]),
                          _space_from_json(a.doc["action_space"]), lambda _: 0.0,
                          **copy.deepcopy(a.policy_kwargs))

    stored = _weights_shapes(wpath)
    try:
        shapes = _shapes_on_meta(build)
    except Exception as exc:                 # whatever SB3 raises on arguments it refuses
        raise _error(path, "policy_kwargs", f"do not build {a.algo}'s {a.policy_name} "
                     f"({type(exc).__name__}: {_first_line(exc)})") from None
    if shapes != stored:
        key = next(k for k in sorted({*shapes, *stored}) if shapes.get(k) != stored.get(k))
        raise AgentFileError(f"{wpath} does not fit the policy in {AGENT_FILE}: tensor "
                             f"{key!r} is {shapes.get(key, 'absent')} in the policy, "
                             f"{stored.get(key, 'absent')} in the file")
    try:
        state = st.load_file(str(wpath), device="cpu")
    except Exception as exc:                 # safetensors' own error type: a corrupt file
        raise AgentFileError(f"{wpath}: not a readable safetensors file ({exc})") from None
    bad = [k for k, t in state.items() if t.is_floating_point() and not torch.isfinite(t).all()]
    if bad:
        raise _error(wpath, f"tensor {bad[0]!r}", "holds non-finite values (NaN or inf)")
    policy = build()
    try:
        policy.load_state_dict(state, strict=True)
    except RuntimeError as exc:
        raise AgentFileError(f"{wpath} does not fit the policy in {AGENT_FILE}: "
                             f"{_first_line(exc)}") from None
    policy.to(device)
    policy.set_training_mode(False)
    return Agent(policy, a.normalizer, env_kwargs, label, str(folder), a.algo,
                 a.policy_name, dict(a.doc.get("metadata") or {}),
                 _trained_env_id(a.doc.get("env_id"), env_kwargs,
                                 unrecorded=UNRECORDED_ENV_ID), a.residual)


def _pickle_files(p: Path) -> list[Path]:
    """SB3's and RL Zoo's pickle-based files where their layouts put them, and nowhere
    else: ``p`` itself, the ``.zip`` / ``.pkl`` files in it, and the fixed names one folder
    down (``best/model.zip``, RL Zoo's ``<env>/vecnormalize.pkl``); no deeper search."""
    if not p.is_dir():
        return [p] if p.suffix in (".zip", ".pkl") else []
    found = []
    try:
        for f in sorted(p.iterdir()):
            if f.is_dir():
                found += [g for g in (f / n for n in PICKLE_FILES) if g.is_file()]
            elif f.suffix in (".zip", ".pkl"):
                found.insert(0, f)
    except OSError:                            # unreadable: what was found so far
        pass
    return found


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
    if p.is_file() and p.name == AGENT_FILE:
        p = p.parent
    if p.is_dir() and (p / AGENT_FILE).is_file():
        return _load_safe(p, name, device)
    if not trust_pickle:
        found = [f.relative_to(p).as_posix() if p.is_dir() else f.name
                 for f in _pickle_files(p)]
        if found:
            raise UnsafeAgentError(
                f"{p} holds pickle-based files ({', '.join(found[:4])}) and no {AGENT_FILE}. "
                "Loading a pickle can run arbitrary code: pass trust_pickle=True only for "
                "files you trust (or convert them once with convert_pickled_agent).")
        raise FileNotFoundError(f"no agent in {p}: expected {AGENT_FILE} and {WEIGHTS_FILE}")
    return _load_pickled(p, name, device)


# ---------------------------------------------------------------- pickle-based (trusted)

def _wants_normalization(normalize) -> bool:
    if isinstance(normalize, str):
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
                zoo_args = read_yaml(stats / "args.yml")
                algo = zoo_args.get("algo")
                if isinstance(zoo_args.get("env"), str):     # RL Zoo's --env: the id trained in
                    cfg.setdefault("env_id", zoo_args["env"])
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


def _pickled_env_id(recorded, env_kwargs: dict) -> str:
    """A pickle-based run's env: its recorded gravity lever decides; else the env id it
    records (RL Zoo's ``--env``, our ``config.yaml``) if it is one of ours; else
    :data:`UNRECORDED_ENV_ID`."""
    if env_kwargs.get("gravity_lever") is not None:
        return env_id_for(env_kwargs["gravity_lever"])
    try:
        return canonical_env_id(recorded)
    except (TypeError, ValueError):
        return UNRECORDED_ENV_ID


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
                 str(algo).lower(), policy_name, {"converted_from": model_file.name},
                 _pickled_env_id(cfg.get("env_id"), env_kwargs))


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
                      metadata=meta, env_id=agent.env_id)
