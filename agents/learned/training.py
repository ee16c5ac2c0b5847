"""Training PPO / SAC gimbal controllers as a library: :func:`train` runs one
:class:`TrainSettings` into its run folder (RL-Zoo hyperparameter files, schedules, the
validation callback, imitation first if asked); ``monopile-cmg train`` parses its flags
into the settings and calls it, and campaigns call it directly.

Hyperparameters come in RL Zoo's YAML format (the env id as the top key; ``n_envs``,
``n_timesteps``, ``policy``, ``normalize``, ``policy_kwargs``, ``env_kwargs``, ``lin_<x>``
schedules; the rest go to the algorithm), so RL Zoo's own trainer reads the same files.
RL Zoo evaluates its string entries (``"dict(net_arch=[64, 64])"``) as Python; here they
are parsed as literals by :func:`parse_python_literal` -- ``dict(...)``, lists, tuples,
numbers, strings and ``nn.<Activation>`` names only -- so a YAML file runs no code.
"""

from __future__ import annotations

import hashlib
import importlib.resources
import functools
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from gyro_env._util.optional import require
from gyro_env.envs import registration
from gyro_env.params import (check_bool, check_choice, check_fields, check_instance, check_int, check_number,
    check_positive, optional)
from gyro_env.envs.registration import NAMESPACE, canonical_env_id, physics_of
from gyro_env.seeds import VALIDATION_SEED_BASE
from gyro_env.agents.learned.zoo import parse_python_literal, read_yaml
from gyro_env.agents.learned.callbacks import (CHECKPOINTS, EvalOnGrid, VALIDATION_TPS, json_safe,  # noqa: F401
                                               latest_checkpoint, learning_curve, make_callbacks,
                                               save_checkpoint, write_json)

__all__ = ["ENV_ID", "ZOO_KEYS", "VALIDATION_SEED_BASE", "VALIDATION_TPS", "TRAINABLE",
           "TrainSettings", "prepare", "train", "hyperparams_file", "load_hyperparams",
           "parse_python_literal", "schedule", "resolve", "EvalOnGrid", "make_callbacks",
           "learning_curve"]

ENV_ID = f"{NAMESPACE}/{registration.ENV_ID}"   # RL Zoo's form of the default env id
ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "policy_kwargs", "env_kwargs",
            "env_wrapper", "frame_stack", "callback", "vec_env_wrapper", "monitor_kwargs")

def hyperparams_file(algo: str) -> Path:
    """The shipped RL-Zoo YAML for ``algo`` (package data: ``gyro_env/agents/hyperparams``)."""
    f = importlib.resources.files("gyro_env.agents") / "hyperparams" / f"{algo.lower()}.yml"
    if not f.is_file():
        raise FileNotFoundError(f"no shipped hyperparameters for {algo!r}")
    return Path(str(f))


def load_hyperparams(path: str | Path, env_id: str = ENV_ID) -> dict:
    """The entry for ``env_id`` of an RL-Zoo YAML file (a ``ValueError`` if absent)."""
    data = read_yaml(Path(path))
    if env_id not in data:
        raise ValueError(f"{path} has no entry for {env_id!r} ({len(data)} other top-level "
                         "keys): not a hyperparameter file for this env")
    entry = data[env_id]
    if not isinstance(entry, dict):
        raise ValueError(f"{path}: the entry for {env_id!r} must be a mapping")
    return dict(entry)


def schedule(value):
    """RL Zoo's ``lin_<x>``: a learning rate or clip range falling linearly from x to 0."""
    if isinstance(value, str) and value.startswith("lin_"):
        try:
            start = float(value.split("_", 1)[1])
        except ValueError:
            raise ValueError(f"bad schedule {value!r}: expected lin_<number>") from None
        return lambda progress: progress * start
    return value


def resolve(hp: dict, overrides: dict | None = None) -> tuple[dict, dict]:
    """Split a YAML entry into (run settings, algorithm keyword arguments)."""
    hp = {**hp, **(overrides or {})}
    run = {k: hp.pop(k) for k in list(hp) if k in ZOO_KEYS}
    for unsupported in ("env_wrapper", "frame_stack", "callback", "vec_env_wrapper"):
        if unsupported in run:
            raise ValueError(f"{unsupported} is RL-Zoo-only; not supported by monopile-cmg train")
    norm = run.get("normalize", False)
    if isinstance(norm, str):
        norm = parse_python_literal(norm)
    if norm is True:
        norm = {}
    if norm is not False and not isinstance(norm, dict):
        raise ValueError(f"normalize must be a bool or a dict, not {norm!r}")
    run["normalize"] = norm
    pk = run.get("policy_kwargs")
    if isinstance(pk, str):
        pk = parse_python_literal(pk)
    if pk is not None and not isinstance(pk, dict):
        raise ValueError(f"policy_kwargs must be a dict, not {pk!r}")
    run["policy_kwargs"] = pk
    for k in ("learning_rate", "clip_range"):
        if k in hp:
            hp[k] = schedule(hp[k])
    if "train_freq" in hp and isinstance(hp["train_freq"], list):
        hp["train_freq"] = tuple(hp["train_freq"])
    return run, hp



# ---------------------------------------------------------------- training as a library

TRAINABLE = ("ppo", "sac", "recurrentppo")      # each has a shipped YAML
#: the settings that a command line (``monopile-cmg train``) gives as flags
_FLAGS = {"algo": "--algo", "conf_file": "--conf-file", "name": "--name", "out": "--out",
          "seed": "--seed", "timesteps": "--timesteps", "n_envs": "--n-envs", "env": "--env",
          "eval_every": "--eval-every", "checkpoint_every": "--checkpoint-every",
          "threads": "--threads", "device": "--device", "teacher": "--teacher",
          "student": "--student", "teacher_episodes": "--teacher-episodes",
          "teacher_episode_s": "--teacher-episode-s", "dagger_rounds": "--dagger-rounds",
          "teacher_workers": "--teacher-workers", "student_log_std": "--student-log-std",
          "fine_tune_lr_scale": "--fine-tune-lr-scale", "critic_warmup": "--critic-warmup",
          "residual": "--residual", "residual_scale": "--residual-scale"}


@dataclass(frozen=True)
class TrainSettings:
    """One training run: what ``monopile-cmg train`` takes as flags (same names, same
    defaults; ``env_kwargs`` a dict merged over the YAML's; ``progress`` is the opposite of
    ``--no-progress``). ``out`` ``None``: ``results/train/<algo>_<name>``."""

    algo: str
    conf_file: str | None = None
    name: str = "thesis_cmg"
    out: str | None = None
    overwrite: bool = False
    seed: int = 0
    timesteps: int | None = None
    n_envs: int | None = None
    env: str = registration.ENV_ID
    env_kwargs: dict = field(default_factory=dict)
    eval_every: int = 50_000
    checkpoint_every: int = 200_000
    threads: int = 1
    device: str = "cpu"
    progress: bool = True
    teacher: str | None = None
    student: str | None = None
    teacher_episodes: int = 32
    teacher_episode_s: float = 300.0
    dagger_rounds: int = 3
    teacher_workers: int = 1
    student_log_std: float = -3.0
    fine_tune_lr_scale: float = 0.1
    critic_warmup: int = 0
    residual: str | None = None
    residual_scale: float = 1.0

    def __post_init__(self) -> None:
        check_fields(self, _SETTINGS_CHECKS)      # the command line's ranges, for every caller

    def identity(self, conf: Path) -> list[str]:
        """What makes two trainings the same run for a resume: :meth:`argv` with the
        hyperparameter file named by its content (``sha256:...``) instead of its path, so
        that the same campaign from another checkout or install continues the run."""
        a = self.argv()
        if "--conf-file" in a:
            i = a.index("--conf-file") + 1
            a[i] = "sha256:" + hashlib.sha256(Path(conf).read_bytes()).hexdigest()
        return a

    def argv(self) -> list[str]:
        """The ``monopile-cmg train`` arguments of these settings (defaults left out)."""
        default = TrainSettings(algo=self.algo)
        a = []
        for key, flag in _FLAGS.items():
            v = getattr(self, key)
            if key == "algo" or v != getattr(default, key):
                a += [flag, str(v)]
        if self.env_kwargs:
            a += ["--env-kwargs", json.dumps(self.env_kwargs, sort_keys=True)]
        if self.overwrite:
            a.append("--overwrite")
        if not self.progress:
            a.append("--no-progress")
        return a


def _plain(name: str, value):
    from gyro_env._util.output_folders import check_plain_name
    try:
        return check_plain_name(value)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


_POSITIVE_INT = functools.partial(check_int, low=1)
_STR = functools.partial(check_instance, cls=str)
_SETTINGS_CHECKS = {
    "algo": functools.partial(check_choice, choices=TRAINABLE),
    "conf_file": optional(_STR), "name": _plain, "out": optional(_STR), "overwrite": check_bool,
    "seed": functools.partial(check_int, low=0, high=2 ** 32),
    "timesteps": optional(_POSITIVE_INT), "n_envs": optional(_POSITIVE_INT),
    "env": lambda n, v: canonical_env_id(v),
    "env_kwargs": functools.partial(check_instance, cls=dict),
    "eval_every": _POSITIVE_INT, "checkpoint_every": _POSITIVE_INT, "threads": _POSITIVE_INT,
    "device": _STR, "progress": check_bool,
    "teacher": functools.partial(check_choice, choices=(None, "mpc", "lqr")),
    "student": optional(_STR), "teacher_episodes": _POSITIVE_INT,
    "teacher_episode_s": check_positive, "dagger_rounds": _POSITIVE_INT,
    "teacher_workers": _POSITIVE_INT,
    "student_log_std": functools.partial(check_number, low=-math.inf, finite=True),
    "fine_tune_lr_scale": check_positive,
    "critic_warmup": functools.partial(check_int, low=0),
    "residual": functools.partial(check_choice, choices=(None, "pd", "pd_scheduled")),
    "residual_scale": functools.partial(check_number, low=0.0, high=2.0, finite=True)}


def prepare(s: TrainSettings) -> dict:
    """Everything checked before any training: the YAML, the settings, the environment
    arguments (an env is built from them), the output folder."""
    from gyro_env._util.output_folders import check_output_dir

    from gyro_env.agents.learned.saved import load_agent
    if s.algo not in TRAINABLE:
        raise ValueError(f"algo must be one of {TRAINABLE}; got {s.algo!r}")
    conf = Path(s.conf_file) if s.conf_file else hyperparams_file(s.algo)
    if not conf.is_file():
        raise FileNotFoundError(f"no hyperparameter file {conf}")
    env_id = canonical_env_id(s.env)
    hp = load_hyperparams(conf, f"{NAMESPACE}/{env_id}")
    overrides = {}
    if s.timesteps is not None:
        overrides["n_timesteps"] = s.timesteps
    if s.n_envs is not None:
        overrides["n_envs"] = s.n_envs
    run, algo_kwargs = resolve(hp, overrides)
    if not isinstance(s.env_kwargs, dict):
        raise TypeError(f"env_kwargs must be a dict; got {type(s.env_kwargs).__name__}")
    env_kwargs = {**physics_of(env_id), **(run.get("env_kwargs") or {}), **s.env_kwargs}
    if env_kwargs["gravity_lever"] != physics_of(env_id)["gravity_lever"]:
        raise ValueError(f"the env_kwargs' gravity_lever={env_kwargs['gravity_lever']!r} is not "
                         f"{env_id}'s ({physics_of(env_id)['gravity_lever']!r}): choose the env "
                         "with --env")
    for k in ("hs_range", "submergence_range", "wave_preview_s", "reward_weights"):
        if k in env_kwargs and isinstance(env_kwargs[k], (list, tuple)):
            env_kwargs[k] = list(env_kwargs[k])
    from gyro_env.envs.monopile import MonopileCMGEnv
    env = MonopileCMGEnv(**env_kwargs)          # every env argument checked here
    env_kwargs["gravity_lever"] = env.cfg.params.gravity_lever     # the physics, recorded
    env.close()
    n_envs = int(run.get("n_envs", 1))
    total = int(float(run["n_timesteps"]))
    if n_envs < 1 or total < 1:
        raise ValueError(f"n_envs ({n_envs}) and n_timesteps ({total}) must be positive")
    out = Path(s.out) if s.out is not None else Path("results") / "train" / f"{s.algo}_{s.name}"
    check_output_dir(out, overwrite=s.overwrite)
    imitation = None
    if s.teacher is not None:
        if s.algo != "ppo":
            raise ValueError(f"--teacher needs --algo ppo (an actor-critic policy with a "
                             f"Gaussian mean to fit); got {s.algo}")
        if run["normalize"] is False:
            raise ValueError("--teacher needs a configuration that normalizes observations")
        from gyro_env.agents.learned.imitation import ImitationSettings
        imitation = ImitationSettings(teacher=s.teacher, episodes=s.teacher_episodes,
                                      episode_s=s.teacher_episode_s, rounds=s.dagger_rounds,
                                      workers=s.teacher_workers)
    student = None
    if s.student is not None:
        if imitation is not None:
            raise ValueError("give --teacher or --student, not both")
        student = load_agent(s.student)
        if student.obs_normalizer is None:
            raise ValueError(f"--student {s.student}: the agent has no observation "
                             "normalization to start from")
    residual = None
    if s.residual is not None:
        from gyro_env.agents.learned.residual import Residual
        if imitation is not None or student is not None:
            raise ValueError("--residual learns a correction to a PD; it does not combine "
                             "with --teacher or --student (whose policies are whole actions)")
        residual = Residual(s.residual, s.residual_scale)
    if s.critic_warmup and imitation is None and student is None:
        raise ValueError("--critic-warmup only applies with --teacher or --student")
    if s.critic_warmup and s.critic_warmup >= total:
        raise ValueError(f"--critic-warmup ({s.critic_warmup}) must be below the "
                         f"timesteps ({total})")
    _check_hyperparameters(s.algo, conf, run, algo_kwargs, env_kwargs, n_envs)
    return {"env_id": env_id, "imitation": imitation, "student": student, "residual": residual,
            "critic_warmup": s.critic_warmup,
            "conf": conf, "hp": hp, "run": run, "algo_kwargs": algo_kwargs,
            "env_kwargs": env_kwargs, "n_envs": n_envs, "total": total, "out": out}


MAX_BUFFER_SIZE = 10_000_000      #: an off-policy replay buffer's transitions


def _check_hyperparameters(algo: str, conf, run: dict, algo_kwargs: dict, env_kwargs: dict,
                           n_envs: int) -> None:
    """The YAML's algorithm arguments, checked before any training: each a parameter of the
    algorithm, numbers finite, a replay buffer of at most :data:`MAX_BUFFER_SIZE`, and the
    model built once on the env (SB3's own checks); a refusal names the file and the key,
    never its value's text."""
    import inspect

    from gyro_env._util.files import show

    from gyro_env.agents.learned.saved import ALGORITHMS
    module, name = ALGORITHMS[algo]
    try:
        cls = getattr(require(module, f"training {name}"), name)
    except ImportError:
        return                                   # train() names the missing extra
    allowed = set(inspect.signature(cls.__init__).parameters) - {"self", "policy", "env"}
    for k, v in algo_kwargs.items():
        if k not in allowed:
            raise ValueError(f"{conf}: {show(k)} is not a {name} hyperparameter")
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"{conf}: {k} must be a finite number")
        if isinstance(v, int) and not isinstance(v, bool) and abs(v) > 10 ** 12:
            raise ValueError(f"{conf}: {k} is out of any sensible range")
    if int(algo_kwargs.get("buffer_size", 0) or 0) > MAX_BUFFER_SIZE:
        raise ValueError(f"{conf}: buffer_size must be at most {MAX_BUFFER_SIZE:,}")
    from gyro_env.agents.learned.sb3 import make_sb3_vec_env
    venv = make_sb3_vec_env(n_envs, monitor=False, **env_kwargs)
    try:
        cls(run.get("policy", "MlpPolicy"), venv, device="cpu", verbose=0,
            policy_kwargs=run.get("policy_kwargs"), **algo_kwargs)
    except Exception as exc:                     # whatever SB3 or torch raise on a value
        raise ValueError(f"{conf}: {name} refuses these hyperparameters "
                         f"({type(exc).__name__}); check each value's kind and range") from None
    finally:
        venv.close()


def train(s: TrainSettings, *, prepared: dict | None = None) -> tuple[Path, dict]:
    """Train one run into its folder (written whole when training ends, see
    :mod:`gyro_env._util.output_folders`); returns the folder and its ``training.json`` figures. The
    command ``monopile-cmg train`` parses its flags into :class:`TrainSettings` and calls
    this; campaigns call it directly."""
    import shlex

    from gyro_env._util.output_folders import output_dir
    p = prepare(s) if prepared is None else prepared
    torch = require("torch", "training")
    require("stable_baselines3", "training")
    from stable_baselines3.common.utils import set_random_seed

    from gyro_env.agents.baselines.controllers import PDController
    from gyro_env.agents.learned.saved import save_agent

    yaml = require("yaml", "training")
    torch.set_num_threads(s.threads)
    run, algo_kwargs, env_kwargs = p["run"], p["algo_kwargs"], p["env_kwargs"]
    n_envs, total, conf = p["n_envs"], p["total"], p["conf"]
    residual = p["residual"]
    policy_name = run.get("policy", "MlpPolicy")
    argv = s.argv()
    # an RL run killed part-way continues from its last checkpoint (imitation runs restart)
    resumable = p["imitation"] is None and p["student"] is None
    with output_dir(p["out"], "train", overwrite=s.overwrite, argv=argv,
                    resume=resumable, identity=s.identity(conf)) as out:
        ckpt = latest_checkpoint(out) if resumable else None
        state = json.loads((ckpt / "state.json").read_text()) if ckpt else None
        set_random_seed(s.seed)
        venv, norm = _training_env(s, p, state, ckpt)
        model = _model(s, p, venv, state, ckpt, out)
        resolved = {"algo": s.algo, "env_id": f"{NAMESPACE}/{p['env_id']}", "seed": s.seed,
                    "n_envs": n_envs, "n_timesteps": total, "normalize": run["normalize"],
                    "policy": policy_name, "policy_kwargs": p["hp"].get("policy_kwargs"),
                    "env_kwargs": env_kwargs,
                    "residual": None if residual is None else residual.to_json(),
                    "hyperparams": {k: (v if not callable(v) else p["hp"].get(k))
                                    for k, v in algo_kwargs.items()},
                    "conf_file": str(conf),
                    "validation": {"tps": list(VALIDATION_TPS), "seed_base": VALIDATION_SEED_BASE,
                                   "hs": 2.0, "submergence_m": 15.0, "episode_s": 300.0}}
        (out / "config.yaml").write_text(yaml.safe_dump(json_safe(resolved), sort_keys=False))
        (out / "command.txt").write_text(
            "monopile-cmg train " + " ".join(shlex.quote(a) for a in argv) + "\n")
        elapsed0 = 0.0 if state is None else float(state["elapsed_s"])
        grid, checkpoint = make_callbacks(out, env_kwargs, s.eval_every, s.checkpoint_every,
                                          n_envs, norm, s.algo, policy_name, residual,
                                          resumed=state, elapsed_s=elapsed0)
        t0 = time.time() - elapsed0
        imitation = None
        if p["imitation"] is not None or p["student"] is not None:
            imitation = _imitate(model, norm, env_kwargs, p, s, out)
            write_json(out / "imitation.json", imitation)
        done = 0 if state is None else int(model.num_timesteps)
        model.learn(max(1, total - p["critic_warmup"] - done), callback=[grid, checkpoint],
                    progress_bar=s.progress,
                    reset_num_timesteps=imitation is None and state is None)
        elapsed = time.time() - t0
        grid._evaluate()
        executed = int(model.num_timesteps)
        save_agent(out, model, norm, algo=s.algo, env_kwargs=env_kwargs,
                   policy_name=policy_name, residual=residual,
                   metadata={"num_timesteps": executed, "seed": s.seed, "run": "final"})
        pd = PDController.thesis(venv.get_attr("cfg")[0])
        pd_r, pd_mpm = EvalOnGrid(env_kwargs)(pd)
        records = np.array(grid.records)
        learning_curve(out, records, pd_r, pd_mpm,
                       f"{s.algo.upper()} {s.name}: {executed:,} steps in "
                       f"{elapsed / 60:.1f} min")
        info = {"requested_timesteps": total, "executed_timesteps": executed,
                "elapsed_s": elapsed, "fps": executed / elapsed,
                "resumed_from_step": None if state is None else int(state["num_timesteps"]),
                "final_validation_reward": records[-1, 1],
                "final_validation_mpm_wire_deg": records[-1, 2], "pd_validation_reward": pd_r,
                "pd_validation_mpm_wire_deg": pd_mpm, "best_validation_reward": grid.best}
        if imitation is not None:
            info["imitation"] = {k: imitation.get(k) for k in
                                 ("teacher", "student", "samples", "rounds", "elapsed_s",
                                  "critic_warmup")}
        info = json_safe(info)
        (out / "training.json").write_text(json.dumps(info, indent=1))
        venv.close()
    return p["out"], info


def _training_env(s: TrainSettings, p: dict, state: dict | None, ckpt: Path | None):
    """The run's vector env: SB3's adapter, the residual wrapper, the normalization (its
    statistics from the checkpoint when resuming). Returns the env and the normalization."""
    from stable_baselines3.common.vec_env import VecNormalize

    from gyro_env.agents.learned.sb3 import make_sb3_vec_env
    run, algo_kwargs = p["run"], p["algo_kwargs"]
    venv = make_sb3_vec_env(p["n_envs"], **p["env_kwargs"])
    # a resumed run draws new episodes (the seed advanced by the steps done)
    venv.seed(s.seed if state is None else s.seed + int(state["num_timesteps"]))
    if p["residual"] is not None:
        from gyro_env.agents.learned.residual import ResidualVecEnv
        venv = ResidualVecEnv(venv, p["residual"], venv.get_attr("cfg")[0])
    norm = None
    if run["normalize"] is not False:
        nk = dict(run["normalize"])
        if "gamma" in algo_kwargs:
            nk.setdefault("gamma", algo_kwargs["gamma"])
        venv = norm = VecNormalize(venv, **nk)
        if state is not None and (ckpt / "normalization.npz").is_file():
            with np.load(ckpt / "normalization.npz") as z:
                norm.obs_rms.mean, norm.obs_rms.var = z["obs_mean"], z["obs_var"]
                norm.obs_rms.count = float(z["obs_count"])
                norm.ret_rms.mean, norm.ret_rms.var = z["ret_mean"], z["ret_var"]
                norm.ret_rms.count = float(z["ret_count"])
    return venv, norm


def _model(s: TrainSettings, p: dict, venv, state: dict | None, ckpt: Path | None, out: Path):
    """A new SB3 model of the run's algorithm, or the checkpoint's when resuming."""
    from gyro_env.agents.learned.saved import ALGORITHMS
    run, algo_kwargs = p["run"], p["algo_kwargs"]
    tb = None
    try:
        import tensorboard  # noqa: F401
        tb = str(out / "tb")
    except ImportError:
        pass
    module, name = ALGORITHMS[s.algo]
    cls = getattr(require(module, f"training {name}"), name)
    if state is None:
        return cls(run.get("policy", "MlpPolicy"), venv, seed=s.seed, verbose=0, tensorboard_log=tb,
                   device=s.device, policy_kwargs=run.get("policy_kwargs"), **algo_kwargs)
    # SB3's own file, from this run's private partial folder (output_dir checks that it is
    # this user's and writable by nobody else before continuing in it)
    schedules = {k: algo_kwargs[k] for k in ("learning_rate", "clip_range") if k in algo_kwargs}
    model = cls.load(ckpt / "model.zip", env=venv, device=s.device, custom_objects=schedules,
                     tensorboard_log=tb)
    if (ckpt / "replay_buffer.pkl").is_file():
        model.load_replay_buffer(ckpt / "replay_buffer.pkl")
    return model


def _imitate(model, norm, env_kwargs: dict, p: dict, s: TrainSettings, out: Path) -> dict:
    """The policy's start: DAgger from the teacher (the student kept in ``out/student``) or
    a saved student's weights; its observation normalization handed to the training's
    ``VecNormalize``; the exploration noise set to ``exp(student_log_std)``; then
    ``critic_warmup`` steps of RL with the actor frozen (at the configured learning rate),
    after which the fine-tuning runs at ``fine_tune_lr_scale`` times that rate."""
    import torch

    from gyro_env.agents.learned.saved import save_agent
    info: dict = {"teacher": None, "student": None}
    if p["imitation"] is not None:
        from gyro_env.agents.learned.imitation import dagger
        settings = p["imitation"]
        res = dagger(model.policy, env_kwargs, settings, seed=s.seed,
                     evaluator=EvalOnGrid(env_kwargs))
        normalizer = res.normalizer
        save_agent(out / "student", model.policy, normalizer, algo=s.algo,
                   env_kwargs=env_kwargs, metadata={"teacher": settings.teacher,
                                                    "samples": res.samples})
        info.update(teacher=settings.teacher, settings=asdict(settings), samples=res.samples,
                    rounds=res.rounds, best_round=res.best_round, elapsed_s=res.elapsed_s)
    else:
        student = p["student"]
        try:
            model.policy.load_state_dict(student.policy.state_dict(), strict=True)
        except RuntimeError as exc:
            raise ValueError(f"--student {s.student} does not fit this policy: "
                             f"{str(exc).splitlines()[0]}") from None
        normalizer = student.obs_normalizer
        info.update(student=str(s.student), elapsed_s=0.0)
    rms = norm.obs_rms
    rms.mean = normalizer.mean.copy()
    rms.var = normalizer.var.copy()
    rms.count = normalizer.count
    with torch.no_grad():
        model.policy.log_std.fill_(s.student_log_std)
    warmup = p["critic_warmup"]
    if warmup:
        actor = [q for n, q in model.policy.named_parameters() if "value" not in n]
        for q in actor:
            q.requires_grad_(False)
        model.learn(warmup, progress_bar=s.progress)
        for q in actor:
            q.requires_grad_(True)
    lr = model.learning_rate
    scale = s.fine_tune_lr_scale
    model.learning_rate = (lambda f, _lr=lr: _lr(f) * scale) if callable(lr) else float(lr) * scale
    model._setup_lr_schedule()
    info.update(critic_warmup=warmup, student_log_std=s.student_log_std,
                fine_tune_lr_scale=scale)
    return info
