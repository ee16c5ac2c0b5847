"""The agent file format, checked: ``agent.json`` (the policy's class and arguments, the spaces,
the observation normalizer, the env it was trained in) and the safetensors weights' header,
each field refused in one line naming the file and the field (:class:`AgentFileError`)
before anything is built; the bounds of such a file (:data:`MAX_AGENT_FILE_BYTES` and the
others). :mod:`gyro_env.agents.learned.saved` loads and writes agents on top of it."""

from __future__ import annotations

import importlib
import importlib.resources
import math
import re
import reprlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gyro_env._util.optional import require
from gyro_env.envs.registration import canonical_env_id, env_id_for, physics_of


FORMAT = "monopile-cmg-agent"
FORMAT_VERSION = 1
AGENT_FILE = "agent.json"
WEIGHTS_FILE = "policy.safetensors"
PICKLE_FILES = ("model.zip", "vecnormalize.pkl", "best_model.zip")

# the agent's interface to the env: its observation layout and its action scaling
OBS_KWARGS = ("gimbal_only_obs", "wave_sensor", "wave_sensor_config", "wave_preview_s",
              "max_torque_Nm")
# the model physics an agent was trained in, run with it wherever it goes
PHYSICS_KWARGS = ("gravity_lever", "vessel")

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


def _env_kwargs_for_make(kw: dict) -> dict:
    out = dict(kw)
    for k in ("hs_range", "submergence_range", "wave_preview_s", "reward_weights"):
        if isinstance(out.get(k), list):
            out[k] = tuple(out[k])
    return out


def _algorithm(algo: str):
    algo = algo.lower()
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; known: {sorted(ALGORITHMS)}")
    mod, cls = ALGORITHMS[algo]
    return getattr(require(mod, f"an agent trained with {cls}"), cls)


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

    # a meta tensor has no values: the distributions' argument checks (gSDE samples its
    # exploration matrix while the policy is built) would ask for them
    validate = torch.distributions.Distribution._validate_args
    torch.distributions.Distribution.set_default_validate_args(False)
    try:
        with torch.device("meta"), StayOnMeta():
            return {k: tuple(v.shape) for k, v in build().state_dict().items()}
    finally:
        torch.distributions.Distribution.set_default_validate_args(validate)
