"""Training campaigns: configurations x training seeds, one ``monopile-cmg train`` run each.

A campaign file (YAML) names the configurations and the seeds::

    seeds: [0, 1, 2, 3, 4]
    timesteps: 2e6                 # default budget per run (a configuration may override it)
    configs:
      ppo_preview:                 # the shipped agents' settings: wave sensor, 1-4 s preview
        algo: ppo
      ppo_blind:                   # the same without the wave sensor
        algo: ppo
        env_kwargs: {wave_sensor: false}
      ppo_mpc_teacher:             # DAgger from the preview MPC, then PPO fine-tuning
        algo: ppo
        imitation: {teacher: mpc, episodes: 32, rounds: 3}

Each (configuration, seed) is one run folder ``<root>/<config>/seed<k>``, written as a whole
when its training ends (:func:`gyro_env._util.output_folders.output_dir`), so a folder that exists is
a finished run: after a kill the campaign resumes by skipping them. Runs go to local worker
processes or to Ray (:func:`gyro_env.agents._pool.run_tasks`); every run is seeded and uses
one torch thread, so both backends train the same policies. ``<root>/campaign.json`` lists
the runs, their status and their training figures.
"""

from __future__ import annotations

import importlib.resources
import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from gyro_env.params import check_int

__all__ = ["TrainingRun", "RunSpec", "Campaign", "load_campaign", "campaign_file", "train_run", "run_campaign",
           "check_runs",
           "run_records", "learning_curves", "plot_learning_curves"]

_RUN_KEYS = {"algo", "conf_file", "timesteps", "env_kwargs", "n_envs", "eval_every", "imitation",
             "residual"}
#: a configuration's ``imitation`` mapping -> TrainSettings fields (PPO only)
_IMITATION_KEYS = {"teacher": "teacher", "episodes": "teacher_episodes",
                   "rounds": "dagger_rounds", "critic_warmup": "critic_warmup",
                   "student_log_std": "student_log_std",
                   "fine_tune_lr_scale": "fine_tune_lr_scale"}


@dataclass(frozen=True)
class TrainingRun:
    """One training run of a campaign."""
    config: str
    seed: int
    algo: str
    timesteps: int
    env_kwargs: dict = field(default_factory=dict)
    conf_file: str | None = None
    n_envs: int | None = None
    eval_every: int = 50_000
    imitation: dict = field(default_factory=dict)
    residual: dict = field(default_factory=dict)

    @property
    def folder(self) -> str:
        return f"{self.config}/seed{self.seed}"

    def settings(self, root: Path):
        """This run's :class:`~gyro_env.agents.learned.training.TrainSettings`."""
        from gyro_env.agents.learned.training import TrainSettings
        return TrainSettings(algo=self.algo, seed=self.seed, timesteps=self.timesteps,
                             out=str(root / self.folder), eval_every=self.eval_every,
                             progress=False, conf_file=self.conf_file, n_envs=self.n_envs,
                             env_kwargs=dict(self.env_kwargs),
                             residual=self.residual.get("base"),
                             residual_scale=self.residual.get("scale", 1.0),
                             **{_IMITATION_KEYS[k]: v for k, v in self.imitation.items()})


RunSpec = TrainingRun         # its name before 0.3.0 (gyro_env.runs.simulation.RunSpec is a whole run's)


@dataclass(frozen=True)
class Campaign:
    path: str
    runs: tuple[TrainingRun, ...]

    def configs(self) -> list[str]:
        return list(dict.fromkeys(r.config for r in self.runs))


def campaign_file(name: str) -> Path:
    """A shipped campaign (package data ``gyro_env/agents/campaigns/<name>.yml``)."""
    f = importlib.resources.files("gyro_env.agents") / "campaigns" / f"{name}.yml"
    if not f.is_file():
        raise FileNotFoundError(f"no shipped campaign {name!r}")
    return Path(str(f))


def _steps(name: str, v) -> int:
    from gyro_env._util.files import show
    try:
        f = float(v)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be a number of steps; got {show(v)}") from None
    if not f >= 1 or f != int(f) or f > 1e9:
        raise ValueError(f"{name} must be a whole number of steps in [1, 1e9]; got {show(v)}")
    return int(f)


def load_campaign(path: str | Path, *, only: list[str] | None = None,
                  seeds: list[int] | None = None, timesteps: int | None = None) -> Campaign:
    """Read and check a campaign file; ``only``/``seeds``/``timesteps`` narrow or override it
    (a smoke test of a campaign on a tiny budget)."""
    from gyro_env._util.files import show
    from gyro_env._util.output_folders import check_plain_name

    from gyro_env.agents.learned.training import TRAINABLE
    from gyro_env.agents.learned.zoo import read_yaml
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no campaign file {path}")
    data = read_yaml(path)
    if not isinstance(data, dict) or not isinstance(data.get("configs"), dict) \
            or not data["configs"]:
        raise ValueError(f"{path}: a campaign needs a non-empty 'configs' mapping")
    unknown = set(data) - {"seeds", "timesteps", "configs", "eval_every"}
    if unknown:
        raise ValueError(f"{path}: unknown top-level key {show(sorted(map(str, unknown))[0])}"
                         f" ({len(unknown)} unknown; allowed: seeds, timesteps, eval_every, "
                         "configs)")
    run_seeds = seeds if seeds is not None else data.get("seeds", [0])
    if not isinstance(run_seeds, list) or not run_seeds:
        raise ValueError(f"{path}: seeds must be a non-empty list")
    run_seeds = [check_int("seed", s, low=0) for s in run_seeds]
    if len(set(run_seeds)) != len(run_seeds):
        raise ValueError(f"{path}: repeated seeds {run_seeds}")
    names = list(data["configs"])
    if only:
        missing = [n for n in only if n not in names]
        if missing:
            raise ValueError(f"{path} has no configuration {missing[0]!r} (has: {names})")
        names = [n for n in names if n in only]
    runs = []
    for name in names:
        try:
            check_plain_name(name)
        except ValueError:
            raise ValueError(f"{path}: configuration name {name!r} is not a plain name") from None
        cfg = data["configs"][name] or {}
        if not isinstance(cfg, dict):
            raise ValueError(f"{path}: configuration {name!r} must be a mapping")
        bad = set(cfg) - _RUN_KEYS
        if bad:
            raise ValueError(f"{path}: configuration {show(name)}: unknown key "
                             f"{show(sorted(map(str, bad))[0])} "
                             f"(allowed: {sorted(_RUN_KEYS)})")
        algo = cfg.get("algo")
        if algo not in TRAINABLE:
            raise ValueError(f"{path}: configuration {name!r}: algo must be one of {TRAINABLE}")
        steps = timesteps if timesteps is not None else \
            _steps(f"{path}: {name}.timesteps",
                   cfg.get("timesteps", data.get("timesteps", 2e6)))
        env_kwargs = cfg.get("env_kwargs") or {}
        if not isinstance(env_kwargs, dict):
            raise ValueError(f"{path}: configuration {name!r}: env_kwargs must be a mapping")
        imitation = cfg.get("imitation") or {}
        if not isinstance(imitation, dict) or set(imitation) - set(_IMITATION_KEYS):
            raise ValueError(f"{path}: configuration {name!r}: imitation must be a mapping "
                             f"with keys among {sorted(_IMITATION_KEYS)}")
        if imitation and "teacher" not in imitation:
            raise ValueError(f"{path}: configuration {name!r}: imitation needs a teacher")
        residual = cfg.get("residual") or {}
        if not isinstance(residual, dict) or set(residual) - {"base", "scale"} \
                or (residual and "base" not in residual):
            raise ValueError(f"{path}: configuration {name!r}: residual must be a mapping "
                             "with a 'base' (pd or pd_scheduled) and optionally a 'scale'")
        conf = cfg.get("conf_file")
        if conf is not None:
            conf = str((path.parent / conf).resolve()) if not Path(conf).is_absolute() else conf
        for seed in run_seeds:
            runs.append(TrainingRun(config=name, seed=seed, algo=algo, timesteps=steps,
                                env_kwargs=dict(env_kwargs), conf_file=conf,
                                n_envs=cfg.get("n_envs"), imitation=dict(imitation),
                                residual=dict(residual),
                                eval_every=_steps(f"{path}: eval_every",
                                                  cfg.get("eval_every",
                                                          data.get("eval_every", 50_000)))))
    return Campaign(str(path), tuple(runs))


def train_run(spec: TrainingRun, root: str) -> dict:
    """Train one run (in a worker); returns its ``training.json`` figures and wall time."""
    from gyro_env.agents.learned.training import train
    t0 = time.time()
    _, info = train(spec.settings(Path(root)))
    return {**info, "wall_s": time.time() - t0}


def _is_finished(root: Path, spec: TrainingRun) -> bool:
    return (root / spec.folder / "training.json").is_file()


def check_runs(campaign: Campaign, root) -> None:
    """Every run's settings checked before training any (a bad configuration fails now, not
    in an hour): a refusal names the campaign file and the configuration."""
    from gyro_env.agents.learned.training import prepare
    for spec in campaign.runs:
        try:
            prepare(spec.settings(Path(root)))
        except (ValueError, TypeError) as exc:
            msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ValueError(f"{campaign.path}: configuration {spec.config!r}: {msg}") from None


def _check_new_root(root) -> None:
    from gyro_env._util.output_folders import OutputError, check_output_dir
    target = check_output_dir(root, flag="--root", command="campaign")
    if target.is_dir() and any(target.iterdir()):
        raise OutputError(f"--root {root} is not empty and not a campaign's root: a campaign "
                          "starts in a new or empty folder")


def run_campaign(campaign: Campaign, root: str | Path, *, backend: str = "local",
                 workers: int = 2, ray_address: str | None = None,
                 progress: bool = True) -> dict:
    """Train every run of ``campaign`` not yet finished under ``root``; returns (and writes
    to ``root/campaign.json``) the manifest of all runs."""
    from gyro_env._util.output_folders import read_manifest, write_manifest
    m = read_manifest(root) if Path(root).is_dir() else None
    if m is None or m.get("command") != "campaign":
        # new or empty (an earlier campaign's root is recognized by its manifest, never by a
        # campaign.json that anyone may have written)
        _check_new_root(root)
    root = Path(root).resolve()
    check_runs(campaign, root)
    root.mkdir(parents=True, exist_ok=True)
    if read_manifest(root) is None:
        write_manifest(root, "campaign")
    manifest_path = root / "campaign.json"
    # runs of earlier calls on this folder (other configurations or seeds) stay listed
    earlier = {}
    if manifest_path.is_file():
        try:
            earlier = json.loads(manifest_path.read_text()).get("runs", {})
        except json.JSONDecodeError:
            earlier = {}
    manifest = {"campaign": campaign.path, "backend": backend,
                "runs": {**{k: v for k, v in earlier.items()
                            if (root / k / "training.json").is_file()},
                         **{s.folder: {"spec": asdict(s), "status": "pending"}
                            for s in campaign.runs}}}
    todo = []
    for s in campaign.runs:
        if _is_finished(root, s):
            info = json.loads((root / s.folder / "training.json").read_text())
            manifest["runs"][s.folder].update(status="finished", resumed=True, training=info)
        else:
            todo.append(s)

    def write():
        tmp = manifest_path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(manifest, indent=1, default=str) + "\n")
        tmp.replace(manifest_path)

    def finished(j: int, info: dict) -> None:
        manifest["runs"][todo[j].folder].update(status="finished", resumed=False,
                                                training=info)
        write()

    write()
    from gyro_env.agents._pool import run_tasks
    run_tasks(train_run, [(s, str(root)) for s in todo], backend=backend, workers=workers,
              ray_address=ray_address, progress=progress, desc=f"campaign ({backend})",
              unit="run", on_result=finished)
    write()
    return manifest


# ---------------------------------------------------------------- learning curves

def run_records(root: str | Path, spec: TrainingRun) -> dict | None:
    """A run's validation records so far, ``(steps, reward, MPM wire deg, wall s)`` rows:
    a finished run's ``evaluations.npz``, or an unfinished one's last checkpoint (in the
    partial folder it left beside its target); None before its first checkpoint."""
    import numpy as np

    from gyro_env._util.files import read_json
    from gyro_env._util.output_folders import _leftovers, read_manifest
    folder = Path(root) / spec.folder
    if (folder / "training.json").is_file():
        with np.load(folder / "evaluations.npz") as z:
            return {"records": z["records"].tolist(), "finished": True}
    best = None
    for p in _leftovers(folder.parent, folder.name):
        m = read_manifest(p)
        if m is None or m.get("command") != "train":
            continue
        for s in sorted((p / "checkpoints").glob("step-*/state.json")):
            state = read_json(s, "checkpoint")
            if best is None or state["num_timesteps"] > best["num_timesteps"]:
                best = state
    return None if best is None else {"records": best["records"], "finished": False}


def learning_curves(campaign: Campaign, root: str | Path) -> dict:
    """Every run's validation records (:func:`run_records`) by configuration and seed."""
    out: dict[str, dict] = {}
    for spec in campaign.runs:
        rec = run_records(root, spec)
        if rec is not None:
            out.setdefault(spec.config, {})[spec.seed] = rec
    return out


def plot_learning_curves(curves: dict, references: dict, path: str | Path,
                         title: str = "") -> None:
    """Validation MPM wire angle against environment steps and against wall time, one line
    per run, with the references (label -> MPM, e.g. the PD's and the MPC's with the same
    sensor) as horizontal lines."""
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the learning-curve plot")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for j, (cfg, runs) in enumerate(sorted(curves.items())):
        for k, (seed, rec) in enumerate(sorted(runs.items())):
            r = np.asarray(rec["records"], float)
            if r.size == 0:
                continue
            lab = cfg if k == 0 else None
            style = "-" if rec["finished"] else "--"
            ax[0].plot(r[:, 0] / 1e6, r[:, 2], style, color=colours[j % len(colours)],
                       lw=1.2, label=lab)
            ax[1].plot(r[:, 3] / 3600.0, r[:, 2], style, color=colours[j % len(colours)],
                       lw=1.2, label=lab)
    for i, (lab, v) in enumerate(references.items()):
        for a in ax:
            a.axhline(v, color="k", ls=[":", "-."][i % 2], lw=1, label=lab)
    ax[0].set_xlabel("environment steps (millions)")
    ax[1].set_xlabel("wall time (hours, one core)")
    ax[0].set_ylabel("validation MPM wire angle (deg)")
    for a in ax:
        a.grid(alpha=0.3)
    ax[1].legend(fontsize=7, loc="upper right")
    fig.suptitle(title or "learning curves (dashed: run still in progress)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
