"""Controllers compared on identical wave trains over a grid of sea states.

A *case* is one sea state and wave seed (Hs, Tp, submergence, seed); every controller runs
every case on the same wave train, under the same CMG (size and limits), in one vector
env per controller (all cases side by side, one ``predict`` call per step for all of them).
Controllers are named by :class:`ControllerSpec` so that they can be rebuilt in worker
processes: the baselines ``locked``, ``passive``, ``PD``, ``PD capped`` (the thesis' moment
cap, 1158 kNm, on top of the physical limits) and saved agents (``agent`` with a path).

:func:`evaluate` returns plain dictionaries (JSON-ready, deterministic for given seeds): per
controller and case the MPM of wire angle, gripper force and pile angle, nutation-rate
statistics and the time at the rate limit and the end stops; :func:`summarize` adds the
per-Tp means over seeds and the reductions against locked and PD.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gyro_env.defaults import ENV_MPM_SKIP_S
from gyro_env.envs.registration import env_id_for
from gyro_env.seeds import HELD_OUT_SEED_BASE

from gyro_env.agents.studies.scores import normalized_score

__all__ = ["ControllerSpec", "CONTROLLER_KINDS", "BASELINES", "Case", "sea_state_grid",
           "evaluate", "summarize", "THESIS_TPS", "run_controller", "run_bound", "METRICS",
           "BOUND_LABEL", "controller_specs", "Task", "run_jobs"]

THESIS_TPS = (5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0)
METRICS = ("mpm_wire_deg", "mpm_gripper_kN", "mpm_pile_deg", "rms_rate_rad_s",
           "max_rate_rad_s", "time_at_rate_limit", "time_at_end_stop", "rms_moment_kNm")


#: the built-in kinds (:mod:`gyro_env.agents.registry` holds them and the users' own)
CONTROLLER_KINDS = ("locked", "passive", "pd", "pd_capped", "pd_scheduled", "lqr", "mpc",
                    "agent")


@dataclass(frozen=True)
class ControllerSpec:
    """A controller by name: ``kind`` a registered controller
    (:mod:`gyro_env.agents.registry`: the built-ins of :data:`CONTROLLER_KINDS` and any a user
    registered; ``module`` where it was, filled in from the registry) -- the baselines
    ``locked``, ``passive``, ``pd`` (the thesis PD, tuned at 15 m), ``pd_capped``,
    ``pd_scheduled`` (re-tuned at the submergence), ``lqr`` (state feedback), ``mpc`` (the
    preview MPC: ``preview_s`` ``None`` without a wave sensor, else the preview horizons it
    reads, ``()`` for the elevation alone; ``sensor`` the kind of wave sensor that gives
    them, ``"perfect"`` (the exact preview), ``"radar"`` or ``"buoy"`` with their default
    configurations, :mod:`gyro_env.sea.prediction`), or ``agent`` (``path`` to an agent
    folder, ``gravity_lever`` the physics it was trained in); ``label`` for tables and
    plots; ``options`` keyword arguments of the controller's constructor (``lqr``,
    ``mpc``)."""

    kind: str
    label: str
    path: str | None = None
    gravity_lever: str | None = None
    preview_s: tuple | None = None
    options: tuple = ()
    sensor: str = "perfect"
    module: str | None = None

    def __post_init__(self) -> None:
        if self.kind != "agent":
            from gyro_env.agents.registry import registered
            entry = registered(self.kind, self.module)     # ValueError naming the choices
            if self.module is None and entry.module not in ("gyro_env.agents.registry",):
                object.__setattr__(self, "module", entry.module)
        if (self.kind == "agent") != (self.path is not None):
            raise ValueError("an agent needs a path, and only an agent has one")
        if self.preview_s is not None and self.kind != "mpc":
            raise ValueError("only the MPC takes preview_s (an agent has its own sensor)")
        from gyro_env.sea.sensors import SENSOR_KINDS
        if self.sensor not in SENSOR_KINDS:
            raise ValueError(f"sensor must be one of {list(SENSOR_KINDS)}; got {self.sensor!r}")
        if self.sensor != "perfect" and self.preview_s is None:
            raise ValueError(f"sensor={self.sensor!r} is for an MPC with a preview (preview_s)")


BASELINES = (ControllerSpec("locked", "locked"), ControllerSpec("passive", "passive"),
             ControllerSpec("pd", "PD"), ControllerSpec("pd_capped", "PD capped"))


def controller_specs(baselines: str, agents=()) -> list[ControllerSpec]:
    """Specs from a comma-separated list of baseline labels (``"locked,passive,PD"``) or
    registered controllers' kinds (``"lqr"``, a user's: :mod:`gyro_env.agents.registry`) and
    agents (shipped names or folders); a ``ValueError`` naming a bad one, or if there is
    nothing to run. Each agent is loaded here once, so that a missing or corrupt agent fails
    before any simulation."""
    from gyro_env.agents.learned.saved import agent_folder, load_agent
    from gyro_env.agents.registry import CONTROLLERS
    by_label = {b.label: b for b in BASELINES}
    specs = []
    for name in [s.strip() for s in str(baselines).split(",") if s.strip()]:
        if name in by_label:
            specs.append(by_label[name])
        elif name in CONTROLLERS:                 # any registered controller, by its kind
            specs.append(ControllerSpec(name, name))
        else:
            raise ValueError(f"unknown baseline {name[:40]!r}; choose from {list(by_label)} or "
                             f"a registered controller {sorted(CONTROLLERS)}")
    for path in agents:
        folder = agent_folder(path)
        agent = load_agent(folder)              # fails fast on a bad agent folder
        specs.append(ControllerSpec("agent", folder.name, str(folder),
                                    agent.physics_kwargs["gravity_lever"]))
    labels = [s.label for s in specs]
    if not specs:
        raise ValueError("nothing to evaluate: give baselines and/or agents")
    if len(set(labels)) != len(labels):
        raise ValueError(f"controller labels must be unique; got {labels}")
    return specs


@dataclass(frozen=True)
class Case:
    hs: float
    tp: float
    seed: int
    submergence_m: float = 15.0


def sea_state_grid(tps=THESIS_TPS, *, hs: float = 2.0, n_seeds: int = 3,
                   submergence_m: float = 15.0, seed_base: int = HELD_OUT_SEED_BASE
                   ) -> list[Case]:
    """The thesis sweep (Tp 5-8 s at Hs 2 m, 15 m) on ``n_seeds`` wave seeds from
    ``seed_base`` (by default seeds that training never draws); the same seeds at every Tp."""
    return [Case(float(hs), float(tp), int(seed_base + k), float(submergence_m))
            for tp in tps for k in range(n_seeds)]


def check_cases(cases: list[Case], env_kwargs: dict | None = None) -> None:
    """Raise ``ValueError`` for the first case the environment would refuse (sea state,
    submergence, seed), before anything is simulated."""
    from gyro_env.envs.monopile import MonopileCMGEnv
    env = MonopileCMGEnv(**_engine_kwargs(dict(env_kwargs or {})))
    for c in dict.fromkeys(cases):
        env.check_options({"hs": c.hs, "tp": c.tp, "wave_seed": c.seed,
                           "submergence_m": c.submergence_m})
    env.close()


def _episode_metrics(ep, skip_s: float) -> dict:
    s = ep.series
    k0 = int(round(skip_s / ep.dt))
    rate = np.asarray(s["gimbal_rate_rad_s"][k0:], float)
    mom = np.asarray(s["cmg_moment_kNm"][k0:], float)
    return {"mpm_wire_deg": ep.mpm("wire_angle_deg", skip_s),
            "mpm_gripper_kN": ep.mpm("gripper_force_kN", skip_s),
            "mpm_pile_deg": ep.mpm("pile_angle_deg", skip_s),
            "rms_rate_rad_s": float(np.sqrt(np.mean(rate ** 2))),
            "max_rate_rad_s": float(np.max(np.abs(rate))),
            "time_at_rate_limit": ep.fraction("at_rate_limit", skip_s),
            "time_at_end_stop": ep.fraction("at_end_stop", skip_s),
            "rms_moment_kNm": float(np.sqrt(np.mean(mom ** 2))),
            "terminated": bool(ep.terminated), "length_steps": ep.length}


def _build(spec: ControllerSpec, env_kwargs: dict):
    """(controller, env kwargs for it, the agent's training kwargs or None) for a spec under
    the common CMG settings: a registered controller from its factory, an agent from its
    folder."""
    kw = dict(env_kwargs)
    if spec.kind != "agent":
        from gyro_env.envs.monopile import engine_config

        from gyro_env.agents.registry import registered
        entry = registered(spec.kind, spec.module)
        if entry.env_kwargs is not None:
            kw = entry.env_kwargs(kw, spec)
        return entry.make(engine_config(**_engine_kwargs(kw)), **dict(spec.options)), kw, None
    import torch
    from gyro_env.agents.learned.saved import OBS_KWARGS, load_agent
    torch.set_num_threads(1)                   # one core per worker process
    agent = load_agent(spec.path, name=spec.label)
    for k in OBS_KWARGS:                       # the agent's own observation layout
        if k in agent.env_kwargs:
            kw[k] = agent.env_kwargs[k]
    kw.update(agent.physics_kwargs)            # and the physics it was trained in
    return agent, kw, agent.env_kwargs


def _engine_kwargs(kw: dict) -> dict:
    return {k: v for k, v in kw.items() if k not in ("hs_range", "submergence_range")}


def run_controller(spec: ControllerSpec, cases: list[Case], duration_s: float,
                   env_kwargs: dict, *, skip_s: float = ENV_MPM_SKIP_S,
                   keep_series: int | None = None) -> dict:
    """Run one controller on all cases (one vector env); returns metrics per case and, for
    case index ``keep_series``, its time series (for plots)."""
    from gyro_env.agents.episodes import rollout
    from gyro_env.envs.vector import MonopileCMGVectorEnv

    controller, kw, trained_kwargs = _build(spec, env_kwargs)
    venv = MonopileCMGVectorEnv(len(cases), episode_s=duration_s, **kw)   # its control step
    options = {"hs": [c.hs for c in cases], "tp": [c.tp for c in cases],
               "wave_seed": [c.seed for c in cases],
               "submergence_m": [c.submergence_m for c in cases]}
    episodes = rollout(venv, controller, seed=0, options=options)
    out = {"label": spec.label, "kind": spec.kind, "path": spec.path,
           "env_id": env_id_for(kw.get("gravity_lever")),       # the env the row ran in
           "cases": [_episode_metrics(ep, skip_s) for ep in episodes]}
    if trained_kwargs is not None:
        out["trained_env_kwargs"] = {k: v for k, v in trained_kwargs.items()}
    solve = getattr(controller, "solve_times", None)
    if solve:
        t = np.asarray(solve)
        # the first programme of a process also compiles the solver (numba, once): it is
        # reported on its own, and the mean and max are over the others
        rest = t[1:] if t.size > 1 else t
        out["compute"] = {"solves": int(t.size), "solve_ms_mean": float(rest.mean() * 1e3),
                          "solve_ms_max": float(rest.max() * 1e3),
                          "first_solve_ms": float(t[0] * 1e3),
                          "replan_s": controller.replan_steps * venv.cfg.control_dt,
                          "failures": int(getattr(controller, "failures", 0))}
    if keep_series is not None:
        ep = episodes[keep_series]
        out["series"] = {k: np.asarray(v, float).tolist() for k, v in ep.series.items()}
    return out


BOUND_LABEL = "bound"
_BOUND_KWARGS = ("spin_momentum_scale", "rate_limit", "end_stop_deg", "moment_cap_Nm",
                 "gravity_lever")


def run_bound(case: Case, duration_s: float, env_kwargs: dict,
              skip_s: float = ENV_MPM_SKIP_S) -> dict:
    """The clairvoyant bound (:mod:`gyro_env.runs.bound`) for one case under the common CMG."""
    from gyro_env.runs.bound import clairvoyant_bound
    kw = {k: v for k, v in env_kwargs.items() if k in _BOUND_KWARGS and v is not None}
    b = clairvoyant_bound(hs=case.hs, tp=case.tp, seed=case.seed,
                          submergence_m=case.submergence_m, duration_s=duration_s,
                          skip_s=skip_s, **kw)
    dt = b.meta["dt"]                                       # the bound's control step
    mom = np.asarray(b.resim["cmg_moment_kNm"])[int(round(skip_s / dt)):]
    out = {m: math.nan for m in METRICS}
    out.update(mpm_wire_deg=b.mpm_resim_deg, mpm_wire_linear_deg=b.mpm_linear_deg,
               mpm_gripper_kN=b.mpm("gripper_force_kN"), mpm_pile_deg=b.mpm("pile_angle_deg"),
               rms_moment_kNm=float(np.sqrt(np.mean(mom ** 2))),
               iterations=b.meta["iterations"], terminated=False,
               length_steps=int(round(duration_s / dt)))
    return out


def evaluate(controllers, cases: list[Case], *, duration_s: float = 1800.0,
             env_kwargs: dict | None = None, workers: int = 2, skip_s: float = ENV_MPM_SKIP_S,
             keep_series: int | None = None, progress: bool = True, bound: bool = False
             ) -> dict:
    """Every controller on every case under ``env_kwargs`` (the common CMG: size, limits);
    with ``bound``, also the clairvoyant bound per case (a controller row labelled
    ``"bound"``): one :class:`Task` on the harness :func:`run_jobs` (one job per controller
    and per bound case, on ``workers`` processes; ``workers=1``: in this process)."""
    env_kwargs = dict(env_kwargs or {})
    task = Task("evaluate", "", tuple(cases), duration_s, env_kwargs, bound=bound,
                skip_s=skip_s, keep_series=keep_series)
    jobs = [("evaluate", "ctrl", spec) for spec in controllers]
    if bound:
        jobs += [("evaluate", "bound", i) for i in range(len(cases))]
    results = run_jobs(jobs, {"evaluate": task}, workers=workers, progress=progress,
                       desc="controllers and bounds")
    ctrl = [r for (_, kind, _), r in zip(jobs, results) if kind == "ctrl"]
    if bound:
        ctrl.append({"label": BOUND_LABEL, "kind": "bound", "path": None,
                     "env_id": env_id_for(env_kwargs.get("gravity_lever")),
                     "cases": [r for (_, kind, _), r in zip(jobs, results) if kind == "bound"]})
    return {"cases": [c.__dict__ for c in cases], "duration_s": duration_s, "skip_s": skip_s,
            "env_id": env_id_for(env_kwargs.get("gravity_lever")), "env_kwargs": env_kwargs,
            "controllers": ctrl}


# ----------------------------------------------------------------------------- the harness

@dataclass(frozen=True)
class Task:
    """Controllers and the bound on ``cases`` under ``env_kwargs``: the unit of the one
    evaluation harness (:func:`run_jobs`; ``evaluate`` is one task, the fair benchmark
    several). ``skip_s``: the statistics' start; ``keep_series``: the time series kept for
    that many cases."""

    name: str
    title: str
    cases: tuple
    duration_s: float
    env_kwargs: dict = field(default_factory=dict)
    bound: bool = True
    skip_s: float = ENV_MPM_SKIP_S
    keep_series: int | None = None

    def accepts(self, trained_env_kwargs: dict) -> bool:
        """Whether an agent trained with these env settings belongs in this task: the same
        CMG and the same model physics (an agent runs in the physics it was trained in,
        which would not be a like-for-like row here)."""
        from gyro_env.params import SystemParams
        default = SystemParams().gravity_lever
        same_cmg = float(trained_env_kwargs.get("spin_momentum_scale", 1.0)) == \
            float(self.env_kwargs.get("spin_momentum_scale", 1.0))
        same_physics = trained_env_kwargs.get("gravity_lever", default) == \
            self.env_kwargs.get("gravity_lever", default)
        return same_cmg and same_physics


def _job_key(kind, payload, task: Task) -> str:
    """A name for one job's result: a hash of everything that determines it -- the task's
    cases and settings, the controller's specification or the bound's case, the content of
    the agent's whole folder, and the source of every module that could run (the package's
    physics, engine, controllers and agents: a changed gain, weight or formula is a new key)."""
    import dataclasses
    import hashlib

    from gyro_env import __version__
    from gyro_env._util.sources import folder_hash, source_hash
    what = dataclasses.asdict(payload) if kind == "ctrl" else {"bound_case": payload}
    if kind == "ctrl" and payload.path:
        what["agent_folder_sha256"] = folder_hash(payload.path)
    doc = {"version": __version__, "source": source_hash("gyro_env", "gyro_env.agents"),
           "task": dataclasses.asdict(task), "kind": kind, "job": what}
    return hashlib.sha1(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _run(kind, payload, task: Task, cache: str | None = None):
    """One job; with ``cache`` (a folder) its result is kept there and reused."""
    f = key = None
    if cache is not None:
        key = _job_key(kind, payload, task)
        f = Path(cache) / f"{task.name}-{key}.json"
        if f.is_file():
            res = _cached(f, key)
            if res is not None:
                return res
    if kind == "ctrl":
        res = run_controller(payload, list(task.cases), task.duration_s, task.env_kwargs,
                             skip_s=task.skip_s, keep_series=task.keep_series)
    else:
        res = run_bound(task.cases[payload], task.duration_s, task.env_kwargs, task.skip_s)
    if f is not None:
        f.parent.mkdir(parents=True, exist_ok=True)
        tmp = f.with_suffix(".tmp")
        tmp.write_text(json.dumps({"key": key, "sha256": _digest(res), "result": res}))
        tmp.replace(f)
    return res


def _digest(res) -> str:
    import hashlib
    return hashlib.sha256(json.dumps(res, sort_keys=True).encode()).hexdigest()


def _cached(f: Path, key: str):
    """A cache entry's result if the entry is whole and unchanged since it was written (its
    key and the digest of its result agree), else None (the job runs again, with a note)."""
    import sys

    from gyro_env._util.files import read_json
    try:
        doc = read_json(f, "cache entry")
    except ValueError as exc:
        print(f"note: {exc}; computing it again", file=sys.stderr)
        return None
    if isinstance(doc, dict) and doc.get("key") == key and "result" in doc \
            and doc.get("sha256") == _digest(doc["result"]):
        return doc["result"]
    print(f"note: cache entry {f} was changed or is of another version; computing it again",
          file=sys.stderr)
    return None


def _cost(job, tasks) -> float:
    name, kind, payload = job
    n = len(tasks[name].cases) * tasks[name].duration_s
    if kind == "bound":
        return 3.0 * tasks[name].duration_s
    if payload.kind == "mpc":
        return 4.0 * n * (1.0 + len(payload.preview_s or ()) / 8.0)
    return 0.2 * n


def run_jobs(jobs: list[tuple], tasks: dict, *, workers: int = 2, backend: str = "local",
             ray_address: str | None = None, progress: bool = True, desc: str = "jobs",
             cache: str | Path | None = None) -> list:
    """The one evaluation harness: ``jobs`` ``(task name, "ctrl", ControllerSpec)`` or
    ``(task name, "bound", case index)`` on local processes or Ray, the long ones first (so
    that the workers finish together), each result kept in ``cache`` (a folder) when given
    and reused by later calls with the same inputs; the results in job order."""
    from gyro_env.agents._pool import run_tasks
    order = sorted(range(len(jobs)), key=lambda j: _cost(jobs[j], tasks), reverse=True)
    cache = None if cache is None else str(Path(cache).resolve())
    results = run_tasks(_run, [(jobs[j][1], jobs[j][2], tasks[jobs[j][0]], cache)
                               for j in order],
                        backend=backend, workers=workers, ray_address=ray_address,
                        progress=progress, desc=desc, unit="job")
    by_job = dict(zip(order, results))
    return [by_job[j] for j in range(len(jobs))]


def summarize(res: dict) -> dict:
    """Per controller and Tp: means over seeds of each metric; reductions of the MPM wire
    angle (and gripper force) against locked and PD; averages over the Tp sweep."""
    cases = [Case(**c) for c in res["cases"]]
    tps = sorted({c.tp for c in cases})
    table = {}
    for ctrl in res["controllers"]:
        per_tp = {}
        for tp in tps:
            idx = [i for i, c in enumerate(cases) if c.tp == tp]
            per_tp[f"{tp:g}"] = {m: float(np.mean([ctrl["cases"][i][m] for i in idx]))
                                 for m in METRICS}
            if "mpm_wire_linear_deg" in ctrl["cases"][idx[0]]:
                per_tp[f"{tp:g}"]["mpm_wire_linear_deg"] = float(
                    np.mean([ctrl["cases"][i]["mpm_wire_linear_deg"] for i in idx]))
        table[ctrl["label"]] = per_tp
    labels = list(table)
    ref_locked = table.get("locked")
    ref_pd = table.get("PD")
    for lab in labels:
        for tp in table[lab]:
            row = table[lab][tp]
            for ref_name, ref in (("locked", ref_locked), ("PD", ref_pd)):
                if ref is not None:
                    for m in ("mpm_wire_deg", "mpm_gripper_kN"):
                        row[f"{m}_vs_{ref_name}"] = row[m] / ref[tp][m]
    ref_bound = table.get(BOUND_LABEL)
    if ref_locked is not None and ref_bound is not None:
        for lab in labels:
            for tp in table[lab]:
                table[lab][tp]["position_locked_to_bound"] = float(normalized_score(
                    table[lab][tp]["mpm_wire_deg"], ref_locked[tp]["mpm_wire_deg"],
                    ref_bound[tp]["mpm_wire_deg"]))
    averages = {}
    for lab in labels:
        rows = table[lab].values()
        averages[lab] = {m: float(np.mean([r[m] for r in rows])) for m in METRICS}
        for key in ("mpm_wire_deg_vs_locked", "mpm_wire_deg_vs_PD", "mpm_gripper_kN_vs_PD",
                    "mpm_gripper_kN_vs_locked", "position_locked_to_bound"):
            vals = [r[key] for r in rows if key in r]
            if vals:
                averages[lab][key] = float(np.mean(vals))
                if "_vs_" in key:           # the worst Tp beside the mean, for the ratios
                    averages[lab][key.replace("_vs_", "_max_vs_")] = float(np.max(vals))
    return {"per_tp": table, "average": averages, "tps": tps}
