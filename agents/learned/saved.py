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
from gyro_env.agents.learned.agent_file import (AGENT_FILE, ALGORITHMS, AgentFileError, FORMAT,  # noqa: F401
                                                FORMAT_VERSION, MAX_AGENT_FILE_BYTES, MAX_DEPTH,
                                                MAX_HEADER_BYTES, MAX_SPACE_SIZE, MAX_WIDTH, MAX_LAYERS,
                                                MAX_PARAMETERS, OBS_KWARGS, ObsNormalizer,
                                                PHYSICS_KWARGS, PICKLE_FILES, UnsafeAgentError,
                                                WEIGHTS_FILE, _SKIP_CTOR, _algorithm, _check_doc,
                                                _check_env_kwargs, _env_kwargs_for_make, _error,
                                                _first_line, _read_json, _shapes_on_meta,
                                                _trained_env_id, _weights_shapes)

__all__ = ["Agent", "ObsNormalizer", "UnsafeAgentError", "AgentFileError", "load_agent",
           "save_agent", "shipped_agents", "shipped_folder", "agent_folder", "convert_pickled_agent",
           "OBS_KWARGS", "PHYSICS_KWARGS", "FORMAT", "FORMAT_VERSION", "AGENT_FILE",
           "WEIGHTS_FILE", "PICKLE_FILES", "MAX_PARAMETERS"]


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
        """The model physics it was trained in (``gravity_lever`` and, from a floating
        vessel, ``vessel``: its env id's, unless its ``env_kwargs`` name them)."""
        registered = physics_of(self.env_id)
        out = {k: self.env_kwargs.get(k, registered.get(k)) for k in PHYSICS_KWARGS}
        if out["vessel"] is None:
            del out["vessel"]                       # a jack-up
        return out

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


#: the env of a file that records neither an env id nor a gravity lever: the package's
#: writers record the lever since the physical lever became the default (0.1.0), so such a
#: file was trained with the weight at the reference point, the thesis' model
UNRECORDED_ENV_ID = "MonopileCMG-v0"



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
    if env_kwargs.get("vessel") is not None:
        from gyro_env.envs.registration import ENV_FLOATING_ID
        return ENV_FLOATING_ID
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
