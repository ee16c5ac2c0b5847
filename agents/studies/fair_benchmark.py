"""The fair benchmark: learned and classical controllers with the same wave information, on
named tasks, over training seeds.

Tasks (:func:`benchmark_tasks`; held-out wave seeds, never drawn in training or validation):

* ``thesis`` -- Hs 2 m, 15 m submerged, Tp 5-8 s (the thesis sweep);
* ``depths`` -- Hs 2 m, Tp 6.5 s at 5, 10 and 25 m;
* ``rough`` -- Hs 3 m, Tp 6, 8, 10 s; ``calm`` -- Hs 1 m, Tp 4.5, 5.5, 6.5 s;
* ``lowering`` -- through the splash zone from 1 m to 30 m at 0.1 m/s in Hs 2 m;
* ``cmg3x`` -- the thesis sweep with three times the spin momentum.

Controllers: the locked CMG (score 0), the thesis PD (tuned at 15 m), the PD scheduled by
submergence, LQR state feedback, the preview MPC without a wave sensor and with the agent's
sensor (elevation, its rate, 1-4 s preview), the learned agents of a training campaign
(every seed's validation-best policy) and the clairvoyant bound (score 1). Every one runs
every case of a task on the same wave trains. The value of preview: the MPC with previews
of 0 (the elevation alone) to 16 s on the thesis task.

Results per case, per controller: the MPM wire angle, gripper force and pile angle; scores
``(locked - x) / (locked - bound)``; ratios to the scheduled PD (the strongest classical
controller without preview). Learned configurations are reported by the interquartile mean
over (seed, case) scores with 95 % stratified-bootstrap intervals (:mod:`.scores`).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from gyro_env.defaults import ENV_MPM_SKIP_S
from gyro_env.envs.registration import env_id_for
from gyro_env.seeds import HELD_OUT_SEED_BASE
from gyro_env.sea.sensors import sensor_kind

from gyro_env.agents.studies.evaluation import (THESIS_TPS, Case, ControllerSpec, Task, _job_key,  # noqa: F401
    run_controller, run_jobs)
from gyro_env.agents.studies.scores import iqm, normalized_score, stratified_bootstrap_ci

__all__ = ["Task", "check_raw_results", "benchmark_tasks", "classical_controllers", "preview_controllers",
           "campaign_agents", "run_benchmark", "summarize_benchmark", "AGENT_PREVIEW_S",
           "PREVIEW_CURVE_S", "RADAR_CURVE_S", "BUOY_CURVE_S", "CURVE_TASKS", "REFERENCE",
           "mpc_label", "preview_layout", "merge_results"]

AGENT_PREVIEW_S = (1.0, 2.0, 3.0, 4.0)          # the shipped agents' preview horizons
PREVIEW_CURVE_S = (0, 1, 2, 4, 8, 16, 30, 60)   # the value-of-preview horizons, s (exact)
RADAR_CURVE_S = (4, 8, 16, 30, 60)              # ... with the radar's predicted preview
BUOY_CURVE_S = (60,)                            # ... and with the buoys'
CURVE_TASKS = ("thesis", "depths", "rough")     # the tasks the curves run on
THESIS_ONLY_S = (1, 2)                          # the exact curve's extra points (thesis)
REFERENCE = "PD scheduled"                       # ratios are to this controller
SKIP_S = ENV_MPM_SKIP_S
LOWERING = {"lowering_speed_m_s": 0.1, "lowering_to_m": 30.0, "lowering_accel_m_s2": 0.1,
            "lowering_delay_s": SKIP_S}


def _grid(hs, tps, subs, n_seeds, seed_base):
    return tuple(Case(float(hs), float(tp), int(seed_base + k), float(sub))
                 for sub in subs for tp in tps for k in range(n_seeds))


def _lowering_duration(start_m: float) -> float:
    """The lowering task's episode: the statistics' start, the winch's time, 20 s after."""
    from gyro_env.physics.lowering import lowering_time_s
    t = lowering_time_s(start_m, LOWERING["lowering_to_m"], LOWERING["lowering_speed_m_s"],
                        LOWERING["lowering_accel_m_s2"])
    return float(math.ceil(SKIP_S + t + 20.0))


def benchmark_tasks(*, n_seeds: int = 2, duration_s: float = 600.0,
                    seed_base: int = HELD_OUT_SEED_BASE, only: list[str] | None = None
                    ) -> dict[str, Task]:
    """The named tasks on ``n_seeds`` held-out wave seeds per sea state."""
    g = lambda hs, tps, subs=(15.0,): _grid(hs, tps, subs, n_seeds, seed_base)  # noqa: E731
    tasks = [
        Task("thesis", "Thesis sweep: Hs 2 m, 15 m, Tp 5-8 s", g(2.0, THESIS_TPS), duration_s),
        Task("depths", "Depths: Hs 2 m, Tp 6.5 s at 5, 10, 25 m", g(2.0, (6.5,), (5.0, 10.0, 25.0)),
             duration_s),
        Task("rough", "Rough: Hs 3 m, 15 m, Tp 6-10 s", g(3.0, (6.0, 8.0, 10.0)), duration_s),
        Task("calm", "Calm: Hs 1 m, 15 m, Tp 4.5-6.5 s", g(1.0, (4.5, 5.5, 6.5)), duration_s),
        Task("lowering", "Lowering: 1 m to 30 m at 0.1 m/s in Hs 2 m",
             g(2.0, (5.5, 7.0), (1.0,)), _lowering_duration(1.0), dict(LOWERING), bound=False),
        Task("cmg3x", "3x CMG: the thesis sweep with three times the spin momentum",
             g(2.0, THESIS_TPS), duration_s, {"spin_momentum_scale": 3.0}),
    ]
    names = [t.name for t in tasks]
    if only:
        bad = [n for n in only if n not in names]
        if bad:
            raise ValueError(f"unknown task {bad[0]!r}; choose from {names}")
        tasks = [t for t in tasks if t.name in only]
    return {t.name: t for t in tasks}


def classical_controllers(mpc: bool = True) -> list[ControllerSpec]:
    """The classical lineup: locked, thesis PD, scheduled PD, LQR and (``mpc``) the MPC
    without and with the agent's wave sensor. Without the MPC it is what a run needs to be
    scored on its own (the reference, locked and the bound run with it), the cheap part to
    repeat when agents join a benchmark run earlier (``fair-benchmark --merge``)."""
    out = [ControllerSpec("locked", "locked"), ControllerSpec("pd", "PD (15 m)"),
           ControllerSpec("pd_scheduled", REFERENCE), ControllerSpec("lqr", "LQR")]
    if mpc:
        out += [ControllerSpec("mpc", "MPC (no sensor)"),
                ControllerSpec("mpc", "MPC (preview 4 s)", preview_s=AGENT_PREVIEW_S)]
    return out


def preview_layout(tau_s: float) -> tuple:
    """The preview horizons for a preview of ``tau_s``: every second up to 16 s, every two
    seconds beyond (a long preview compressed: the MPC interpolates its forecast between
    them; none for 0)."""
    tau = int(tau_s)
    return tuple(float(t) for t in range(1, min(tau, 16) + 1)) \
        + tuple(float(t) for t in range(18, tau + 1, 2))


def mpc_label(tau_s: float, sensor: str = "perfect") -> str:
    """The MPC's label at a preview of ``tau_s`` from ``sensor``: ``"MPC (preview 8 s)"``
    (exact), ``"MPC (radar, preview 8 s)"``."""
    what = "" if sensor == "perfect" else f"{sensor}, "
    return f"MPC ({what}preview {tau_s:g} s)"


def preview_controllers(task: str = "thesis") -> list[ControllerSpec]:
    """The MPC along the value-of-preview curves on ``task`` (the curve tasks: exact preview
    at :data:`PREVIEW_CURVE_S`, the radar's at :data:`RADAR_CURVE_S`, the buoys' at
    :data:`BUOY_CURVE_S`; the 1 and 2 s points on the thesis sweep only). The 4 s point
    with the exact preview is the lineup's; a predicted preview of 0 s is the exact one
    (the elevation now and its rate come from a gauge at the pile, whichever the sensor)."""
    if task not in CURVE_TASKS:
        return []
    taus = [t for t in PREVIEW_CURVE_S if t != 4 and (task == "thesis" or t not in THESIS_ONLY_S)]
    specs = [ControllerSpec("mpc", mpc_label(t), preview_s=preview_layout(t)) for t in taus]
    for sensor, curve in (("radar", RADAR_CURVE_S), ("buoy", BUOY_CURVE_S)):
        specs += [ControllerSpec("mpc", mpc_label(t, sensor), preview_s=preview_layout(t),
                                 sensor=sensor) for t in curve]
    return specs


def campaign_agents(*roots: str | Path) -> dict[str, list[ControllerSpec]]:
    """Every finished run of one or several campaign folders, by configuration: each seed's
    validation-best policy (``<config>/seed<k>/best``). A configuration trained in several
    folders (the manifest is one process's, so parallel trainings use a folder each) joins
    their seeds if it was trained the same way (the run's settings but its seed equal);
    the same run in two folders, or a name trained two ways, is an error."""
    from gyro_env.agents.learned.saved import load_agent
    out: dict[str, list[ControllerSpec]] = {}
    recipe: dict[str, dict] = {}
    for root in map(Path, roots):
        manifest = root / "campaign.json"
        if not manifest.is_file():
            raise FileNotFoundError(f"{root} is not a campaign folder (no campaign.json)")
        runs = _campaign_runs(manifest)
        for folder, r in runs.items():
            if r.get("status") != "finished":
                continue
            cfg = r["spec"]["config"]
            have = out.setdefault(cfg, [])
            if any(s.label == folder for s in have):
                raise ValueError(f"{root}: run {folder} is also in an earlier campaign folder")
            how = {k: v for k, v in r["spec"].items() if k != "seed"}
            if recipe.setdefault(cfg, how) != how:
                raise ValueError(f"{root}: {cfg} was trained otherwise than in an earlier "
                                 "campaign folder (its settings differ); rename one")
            best = root / folder / "best"
            agent = load_agent(best)
            have.append(ControllerSpec("agent", folder, str(best),
                                       agent.physics_kwargs["gravity_lever"]))
    return out


_RUN_FOLDER = re.compile(r"^([A-Za-z0-9][A-Za-z0-9_.-]*)/seed([0-9]{1,20})$")


def _campaign_runs(manifest: Path) -> dict:
    """The runs of a ``campaign.json``, checked: each run's folder is ``<config>/seed<k>``
    inside the campaign (never a path out of it) and agrees with its spec."""
    from gyro_env._util.files import read_json, show
    doc = read_json(manifest, "campaign manifest")
    runs = doc.get("runs") if isinstance(doc, dict) else None
    if not isinstance(runs, dict):
        raise ValueError(f"campaign manifest {manifest}: no 'runs' object")
    for folder, r in runs.items():
        m = _RUN_FOLDER.match(folder) if isinstance(folder, str) else None
        if m is None or ".." in folder:
            raise ValueError(f"campaign manifest {manifest}: run {show(folder)} is not a "
                             "<config>/seed<k> folder of the campaign")
        spec = r.get("spec") if isinstance(r, dict) else None
        if not isinstance(spec, dict) or spec.get("config") != m.group(1) \
                or spec.get("seed") != int(m.group(2)):
            raise ValueError(f"campaign manifest {manifest}: run {folder}'s spec does not name "
                             "its folder's configuration and seed")
    return runs


def run_benchmark(tasks: dict[str, Task], classical: list[ControllerSpec],
                  agents: dict[str, list[ControllerSpec]], *, preview_curve: bool = True,
                  workers: int = 2, progress: bool = True, backend: str = "local",
                  ray_address: str | None = None, cache: str | Path | None = None) -> dict:
    """Run every controller (and the bound) on every task; returns the raw results. With
    ``cache`` (a folder) each job's result is stored as it finishes and reused by later
    calls with the same inputs: an interrupted benchmark resumes, and adding agents to a
    finished one runs only theirs."""
    from gyro_env.agents.learned.saved import load_agent
    jobs, skipped = [], {}
    for t in tasks.values():
        specs = list(classical)
        if preview_curve:
            specs += preview_controllers(t.name)
        for cfg, runs in agents.items():
            for spec in runs:
                if t.accepts(load_agent(spec.path).env_kwargs):
                    specs.append(spec)
                else:
                    skipped.setdefault(t.name, []).append(spec.label)
        jobs += [(t.name, "ctrl", s) for s in specs]
        if t.bound:
            jobs += [(t.name, "bound", i) for i in range(len(t.cases))]
    results = run_jobs(jobs, tasks, backend=backend, workers=workers, ray_address=ray_address,
                       progress=progress, desc="benchmark", cache=cache)
    by_job = dict(enumerate(results))
    info = {}
    for c, runs in agents.items():
        a = load_agent(runs[0].path)
        info[c] = {"algo": a.algo, "wave_sensor": bool(a.env_kwargs.get("wave_sensor", False)),
                   "sensor": sensor_kind(a.env_kwargs.get("wave_sensor", False)),
                   "preview_s": list(a.env_kwargs.get("wave_preview_s") or []),
                   "gravity_lever": a.physics_kwargs["gravity_lever"], "env_id": a.env_id,
                   "teacher": _teacher(runs[0].path)}
    out = {"tasks": {}, "agents": {c: [s.label for s in runs] for c, runs in agents.items()},
           "agent_info": info}
    for name, t in tasks.items():
        ctrl = [by_job[j] for j, (tn, kind, _) in enumerate(jobs) if tn == name and kind == "ctrl"]
        bound = [by_job[j] for j, (tn, kind, _) in enumerate(jobs)
                 if tn == name and kind == "bound"]
        out["tasks"][name] = {"title": t.title, "cases": [c.__dict__ for c in t.cases],
                              "duration_s": t.duration_s,
                              "env_id": env_id_for(t.env_kwargs.get("gravity_lever")),
                              "env_kwargs": t.env_kwargs,
                              "controllers": ctrl, "bound": bound or None,
                              "agents_skipped": skipped.get(name, [])}
    return out


def check_raw_results(raw: dict, label: str) -> None:
    """A benchmark's raw results as read from a file: the shape :func:`merge_results` reads
    (tasks with cases, duration and controllers, each controller a label and per-case
    figures) and every MPM a finite number >= 0; ``ValueError`` naming ``label`` and the
    field otherwise."""
    from gyro_env._util.files import check_label, show

    def bad(where: str, what: str):
        raise ValueError(f"{label}: {where} {what}")

    for cfg, names in (raw.get("agents") or {}).items():
        check_label(cfg, f"{label}: agents")
        if not isinstance(names, list):
            bad(f"agents.{cfg}", "must be a list of run names")
        for n in names:
            check_label(n, f"{label}: agents.{cfg}")
    for name, t in raw["tasks"].items():
        check_label(name, f"{label}: tasks")
        if not isinstance(t, dict) or not isinstance(t.get("cases"), list) \
                or not isinstance(t.get("controllers"), list) or "duration_s" not in t:
            bad(f"task {show(name)}", "needs cases, duration_s and controllers")
        for c in t["controllers"]:
            if not isinstance(c, dict) or not isinstance(c.get("label"), str) \
                    or not isinstance(c.get("cases"), list):
                bad(f"task {show(name)}", "has a controller without a label or cases")
            check_label(c["label"], f"{label}: task {name}")
            for k, case in enumerate(c["cases"]):
                if not isinstance(case, dict):
                    bad(f"task {show(name)}, {show(c['label'])}", f"case {k} is not an object")
                for m, v in case.items():
                    if m.startswith("mpm") and (isinstance(v, bool) or not isinstance(
                            v, (int, float)) or not math.isfinite(v) or v < 0):
                        bad(f"task {show(name)}, {show(c['label'])}, case {k}: {m}",
                            f"must be a finite number >= 0; got {show(v)}")
        for k, b in enumerate(t.get("bound") or []):
            v = b.get("mpm_wire_deg") if isinstance(b, dict) else None
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or v < 0:
                bad(f"task {show(name)}, bound case {k}: mpm_wire_deg",
                    f"must be a finite number >= 0; got {show(v)}")


def merge_results(raws: list[dict], *, rtol: float = 1e-9) -> dict:
    """One benchmark's raw results from several runs of :func:`run_benchmark` (for example
    the MPC's curves from one and a campaign's agents from a later one): the tasks must
    have the same cases; a controller (by label) or a bound that two runs share must agree
    case by case within ``rtol`` (else ``ValueError`` naming it: the runs were not made
    with the same physics); the first run's entry is kept. Agents and their information
    are joined; ``merge`` says how many shared rows were compared and their largest
    relative difference."""
    if not raws:
        raise ValueError("nothing to merge: give at least one results file")
    out = {"tasks": {}, "agents": {}, "agent_info": {}}
    seen = {"compared_rows": 0, "max_rel_diff": 0.0}
    for k, raw in enumerate(raws):
        for cfg, labels in raw.get("agents", {}).items():
            have = out["agents"].setdefault(cfg, [])
            have += [x for x in labels if x not in have]
        out["agent_info"].update({c: i for c, i in raw.get("agent_info", {}).items()
                                  if c not in out["agent_info"]})
        for name, t in raw["tasks"].items():
            if name not in out["tasks"]:
                out["tasks"][name] = {**t, "controllers": list(t["controllers"]),
                                      "agents_skipped": list(t.get("agents_skipped", []))}
                continue
            m = out["tasks"][name]
            if t["cases"] != m["cases"] or t["duration_s"] != m["duration_s"]:
                raise ValueError(f"results {k + 1}: task {name!r} has other cases or another "
                                 "duration than the first run's; only runs of the same tasks "
                                 "merge")
            have = {c["label"]: c for c in m["controllers"]}
            for c in t["controllers"]:
                if c["label"] in have:
                    for metric in ("mpm_wire_deg", "mpm_gripper_kN"):
                        _same(name, f"{c['label']} ({metric})",
                              _metric(have[c["label"]], metric), _metric(c, metric), rtol,
                              seen)
                else:
                    m["controllers"].append(c)
            if t.get("bound"):
                if m.get("bound"):
                    _same(name, "bound", np.array([b["mpm_wire_deg"] for b in m["bound"]]),
                          np.array([b["mpm_wire_deg"] for b in t["bound"]]), rtol, seen)
                else:
                    m["bound"] = t["bound"]
            m["agents_skipped"] += [x for x in t.get("agents_skipped", [])
                                    if x not in m["agents_skipped"]]
    out["merge"] = seen
    return out


def _same(task: str, label: str, a: np.ndarray, b: np.ndarray, rtol: float,
          seen: dict) -> None:
    """``a`` and ``b`` (one figure per case) agree within ``rtol`` relative to the larger;
    NaN only where both are NaN; else ``ValueError`` naming the row."""
    if a.shape != b.shape:
        d = math.inf
    elif not np.array_equal(np.isnan(a), np.isnan(b)):
        d = math.inf
    else:
        ok = ~np.isnan(a)
        scale = np.maximum(np.maximum(np.abs(a[ok]), np.abs(b[ok])), 1e-300)
        d = float(np.max(np.abs(a[ok] - b[ok]) / scale, initial=0.0))
    if not d <= rtol:
        raise ValueError(f"task {task!r}: {label!r} differs between the runs (largest "
                         f"relative difference {d:.2g} > {rtol:g}): not the same physics or "
                         "code; rerun one of them")
    seen["compared_rows"] += 1
    seen["max_rel_diff"] = max(seen["max_rel_diff"], d)


def _teacher(path: str) -> str | None:
    """The teacher a run's policy started from (``imitation.json`` beside or above the
    agent folder: ``best/`` sits in its run folder), ``None`` for RL from scratch."""
    for folder in (Path(path), Path(path).parent):
        f = folder / "imitation.json"
        if f.is_file():
            d = json.loads(f.read_text())
            return d.get("teacher") or ("student" if d.get("student") else None)
    return None


# ----------------------------------------------------------------------------- summary

def _metric(ctrl: dict, m: str = "mpm_wire_deg") -> np.ndarray:
    return np.array([c[m] for c in ctrl["cases"]], float)


def summarize_benchmark(raw: dict, agents: dict[str, list[str]] | None = None) -> dict:
    """Per task: each classical controller's mean MPM, ratio to the scheduled PD (mean and
    worst case), score and gripper ratio; each learned configuration's IQM score and ratio
    with 95 % stratified-bootstrap intervals over its seeds, and every seed's figures."""
    agents = agents if agents is not None else raw.get("agents", {})
    seed_of = {lab: cfg for cfg, labs in agents.items() for lab in labs}
    out = {}
    for name, t in raw["tasks"].items():
        ctrls = {c["label"]: c for c in t["controllers"]}
        ref = _metric(ctrls[REFERENCE])
        ref_g = _metric(ctrls[REFERENCE], "mpm_gripper_kN")
        locked = _metric(ctrls["locked"]) if "locked" in ctrls else None
        bound = np.array([b["mpm_wire_deg"] for b in t["bound"]]) if t["bound"] else None
        rows, learned = {}, {}
        for lab, c in ctrls.items():
            x = _metric(c)
            row = {"mpm_wire_deg": float(x.mean()), "ratio": float(np.mean(x / ref)),
                   "worst_ratio": float(np.max(x / ref)),
                   "gripper_ratio": float(np.mean(_metric(c, "mpm_gripper_kN") / ref_g)),
                   "per_case_ratio": (x / ref).tolist(),
                   "terminated": int(sum(cc["terminated"] for cc in c["cases"]))}
            if locked is not None and bound is not None:
                s = normalized_score(x, locked, bound)
                row["score"] = float(s.mean())
                row["per_case_score"] = s.tolist()
            if "compute" in c:
                row["compute"] = c["compute"]
            if lab in seed_of:
                learned.setdefault(seed_of[lab], {})[lab] = row
            else:
                rows[lab] = row
        if bound is not None:
            rows["bound"] = {"mpm_wire_deg": float(bound.mean()),
                             "ratio": float(np.mean(bound / ref)),
                             "worst_ratio": float(np.max(bound / ref)),
                             "gripper_ratio": float(np.mean(
                                 np.array([b["mpm_gripper_kN"] for b in t["bound"]]) / ref_g)),
                             "score": 1.0, "terminated": 0}
        configs = {}
        for cfg, seeds in learned.items():
            ratio = np.array([r["per_case_ratio"] for r in seeds.values()])
            entry = {"seeds": seeds, "n_seeds": len(seeds),
                     "ratio_iqm": iqm(ratio), "ratio_ci": stratified_bootstrap_ci(ratio),
                     "ratio_mean": float(ratio.mean()),
                     "worst_ratio": float(ratio.max()),
                     "gripper_ratio_mean": float(np.mean([r["gripper_ratio"]
                                                          for r in seeds.values()]))}
            if all("per_case_score" in r for r in seeds.values()):
                sc = np.array([r["per_case_score"] for r in seeds.values()])
                entry.update(score_iqm=iqm(sc), score_ci=stratified_bootstrap_ci(sc),
                             score_matrix=sc.tolist())
            entry.update(raw.get("agent_info", {}).get(cfg, {}))
            configs[cfg] = entry
        out[name] = {"title": t["title"], "n_cases": len(t["cases"]), "controllers": rows,
                     "learned": configs}
    return out


# ----------------------------------------------------------------------------- tuning
# the search behind gyro_env.agents.baselines.mpc.TUNED (the LQR's and the MPC's cost weights)

TUNING_GRID = {"lqr": {"reg": (0.1, 0.3, 1.0), "centring": (0.03, 0.1, 0.3, 1.0)},
               "mpc": {"reg": (0.001, 0.003, 0.01, 0.05), "centring": (0.01, 0.03, 0.1, 0.5)}}


def tune_weights(kind: str, grid: dict | None = None, *, duration_s: float = 600.0,
                 workers: int = 2, progress: bool = True) -> list[dict]:
    """The LQR's or the MPC's (with the agent's sensor) cost weights over a grid, scored by
    the mean ratio of MPM wire angles to the thesis PD's on the validation sea states (Hs
    2 m, 15 m, Tp 5.0 / 6.5 / 8.0 s, validation seeds: never the test seeds); best first."""
    import itertools

    from gyro_env.seeds import VALIDATION_SEED_BASE

    from gyro_env.agents.learned.callbacks import VALIDATION_TPS
    if kind not in TUNING_GRID:
        raise ValueError(f"kind must be one of {list(TUNING_GRID)}; got {kind!r}")
    grid = grid or TUNING_GRID[kind]
    cases = [Case(2.0, tp, VALIDATION_SEED_BASE, 15.0) for tp in VALIDATION_TPS]
    combos = [dict(zip(grid, v)) for v in itertools.product(*grid.values())]
    preview = AGENT_PREVIEW_S if kind == "mpc" else None
    specs = [ControllerSpec("pd", "PD")] + [
        ControllerSpec(kind, json.dumps(c, sort_keys=True), preview_s=preview,
                       options=tuple(sorted(c.items()))) for c in combos]
    from gyro_env.agents._pool import run_tasks
    res = run_tasks(run_controller, [(s, cases, duration_s, {}) for s in specs],
                    workers=workers, progress=progress, desc=f"tuning {kind}", unit="setting")
    pd = _metric(res[0])
    rows = [{"weights": c, "ratio_to_pd": float(np.mean(_metric(r) / pd)),
             "per_case": (_metric(r) / pd).tolist()} for c, r in zip(combos, res[1:])]
    return sorted(rows, key=lambda r: r["ratio_to_pd"])
