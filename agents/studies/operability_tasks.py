"""The operability study's computations beside its root searches: the clairvoyant bound's
workable curves (one cached root search per size and Tp, started from the best controller's
roots, merged per size), the gimbal drive's power in each controller's most demanding
workable sea states, an earlier run's ``results.json`` read back as root-search records
(``--from-results``), and the record's wave headings. ``monopile-cmg operability``
(``scripts/operability.py``) parses, calls these and writes; every task goes through the
study's cache (:mod:`gyro_env.agents.studies.task_cache`), keyed by :func:`task_key`."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from gyro_env.agents.studies.operability import check_earlier_controller, check_earlier_provenance
from gyro_env.agents.studies.task_cache import run_cached

__all__ = ["sized_label", "task_key", "bound_results", "drive_power", "cmg_sizes", "earlier_records",
           "record_headings", "json_default", "share_outside"]


def sized_label(label: str, scale: float) -> str:
    """A controller's name at a CMG size: ``PD``, ``PD (2x)``."""
    return label if scale == 1.0 else f"{label} ({scale:g}x)"


def task_key(kind: str, task, extra=None) -> str:
    """The cache's key of a task: its kind, the task's fields and what else it depends on."""
    from gyro_env.agents.studies.workability import _task_dict
    return json.dumps([kind, _task_dict(task), extra], sort_keys=True)


def _solve_bound_tp(task, starts):
    from gyro_env.agents.studies.operability import solve_bound_task
    return solve_bound_task(task, starts)


def _drive(spec, sea_states, scale, duration, submergence):
    from gyro_env.agents.studies.cmg_power import drive_power as power
    return power(spec, sea_states, spin_momentum_scale=scale, duration_s=duration,
                 submergence_m=submergence)


def _start_for_bound(results: list, scale: float, tp: float, n_seeds: int):
    """Per seed, where the bound's search starts at ``tp``: the roots of the best
    controller at this size (the largest mean workable Hs at ``tp``, interpolated)."""
    best, h_best = None, -1.0
    for r in results:
        tk = r["task"]
        if tk["spin_momentum_scale"] != scale:
            continue
        per = np.array(r["hs_limit_per_seed"])
        tps = np.array(tk["tps"])
        row = np.array([np.interp(tp, tps, per[:, k]) for k in range(per.shape[1])])
        if row.mean() > h_best and per.shape[1] >= n_seeds:
            best, h_best = row[:n_seeds], row.mean()
    return None if best is None else [best.tolist()]


def bound_results(tasks, results, cache, *, tps, scales, n_seeds: int, workers: int) -> list[dict]:
    """The clairvoyant bound's workable curves: one root-search task per (size, Tp), each
    started from the best controller's roots, merged into one curve per size."""
    from gyro_env.agents.studies.operability import BOUND_LABEL
    btps = list(tps)
    bscales = sorted(set(scales))
    nb = n_seeds
    base = tasks[0]
    jobs, keys = [], []
    for scale in bscales:
        for tp in btps:
            tk = replace(base, tps=(tp,), spin_momentum_scale=scale, n_seeds=nb)
            start = _start_for_bound(results, scale, tp, nb)
            jobs.append((tk, start))
            keys.append(task_key("bound", tk, start))
    parts = run_cached(cache, _solve_bound_tp, jobs, keys, workers, "bound")
    out = []
    for scale in bscales:
        ps = [p for (tk, _), p in zip(jobs, parts) if tk.spin_momentum_scale == scale]
        merged = dict(ps[0])
        merged["task"] = dict(ps[0]["task"], tps=btps)
        for k in ("hs_limit_per_seed", "hs_limit_mean", "hs_limit_std", "censored_low",
                  "censored_high"):
            merged[k] = [x for p in ps for x in p[k]]
        merged["evaluations"] = sum(p["evaluations"] for p in ps)
        merged["label"] = BOUND_LABEL
        merged["kind"] = "bound"
        out.append(merged)
    return out


def drive_power(tasks, solved, cache, *, duration_s: float, submergence_m: float,
                workers: int) -> dict:
    """The gimbal drive's power in the most demanding workable sea states of each
    controller this run solved (its mean workable Hs per Tp), by the controller's name."""
    from gyro_env.agents.studies.cmg_power import power_summary
    jobs, keys, names = [], [], []
    for t, r in zip(tasks, solved):
        if t.controller.kind == "locked":
            continue
        scale = t.spin_momentum_scale
        states = [(round(float(h), 3), float(tp)) for h, tp in
                  zip(r["hs_limit_mean"], t.tps) if h >= 0.1]
        if not states:
            continue
        jobs.append((t.controller, states, scale, duration_s, submergence_m))
        keys.append(task_key("power", t, states))
        names.append(sized_label(r["label"], scale))
    rows = run_cached(cache, _drive, jobs, keys, workers, "drive power")
    return {name: {"per_sea_state": rr, "max": power_summary(rr)}
            for name, rr in zip(names, rows)}



def cmg_sizes(controllers: dict, scales) -> list[dict]:
    """Per CMG size (``scales`` and the controllers' own): the ring and spin motor
    (:func:`gyro_env.agents.studies.cmg_power.size_power`), the bearings loaded by the PD's
    moments in its most demanding workable sea states (else by the largest of any)."""
    from gyro_env.agents.studies.cmg_power import size_power
    sizes = []
    for scale in sorted(set(scales) | {float(c["spin_momentum_scale"]) for c in controllers.values()}):
        at = {n: c for n, c in controllers.items() if c["spin_momentum_scale"] == scale}
        if not at:
            continue
        mom = [c["power"]["max"]["mean_abs_moment_kNm"] for c in at.values() if "power" in c]
        pd = next((c for c in at.values() if c["kind"] == "pd" and "power" in c), None)
        m = pd["power"]["max"]["mean_abs_moment_kNm"] if pd else (max(mom) if mom else 0.0)
        sizes.append({**size_power(None, scale, m), "bearing_moment_kNm": m,
                      "controllers": sorted(at)})
    return sizes

def earlier_records(path, doc: dict) -> tuple[list[dict], dict]:
    """An earlier run's ``results.json`` (``doc``, read from ``path``) as root-search records
    (per-seed workable Hs, their mean and spread, the censoring marks, the drive power), each
    checked against its curve, and that run's provenance (its simulation's command, version,
    compute time and the runs that added rows since). Errors name the file."""
    from gyro_env._util.files import check_label
    controllers = doc["controllers"]
    out = []
    if not isinstance(controllers, dict) or not controllers:
        raise ValueError(f"--from-results {path}: no controllers' curves in it")
    for name, c in controllers.items():
        check_label(name, f"--from-results {path}: controllers")
        check_earlier_controller(path, name, c)
        if "hs_limit_per_seed" not in c:
            raise ValueError(f"--from-results {path}: {name!r} has no per-seed workable Hs "
                             "(hs_limit_per_seed)")
        tps = [float(t) for t in c.get("tp_s", c["workable_hs_m"])]
        per_seed = np.array(c["hs_limit_per_seed"], float)
        if not (np.all(np.isfinite(per_seed)) and np.all(per_seed >= 0)):
            raise ValueError(f"--from-results {path}: {name!r}'s per-seed workable Hs must be "
                             "finite numbers >= 0")
        scale = float(c["spin_momentum_scale"])
        base = name[:-len(f" ({scale:g}x)")] if scale != 1.0 else name
        label = base if sized_label(base, scale) == name else name     # "PD (2x)" -> "PD"
        r = {"label": label, "kind": c["kind"],
             "task": {"tps": tps, "n_seeds": int(c["n_seeds"]), "spin_momentum_scale": scale,
                      "controller": {"kind": c["kind"],
                                     "gravity_lever": c.get("gravity_lever")}},
             "hs_limit_per_seed": per_seed.tolist(),
             "hs_limit_mean": [float(c["workable_hs_m"][k]) for k in c["workable_hs_m"]],
             "hs_limit_std": [float(c["workable_hs_std_m"][k])
                              for k in c["workable_hs_std_m"]],
             "censored_low": c["censored_low"], "censored_high": c["censored_high"],
             "evaluations": c.get("evaluations", 0), "power": c.get("power"),
             "from": str(path)}
        if per_seed.shape != (len(tps), r["task"]["n_seeds"]) or not np.allclose(
                per_seed.mean(axis=1), r["hs_limit_mean"], rtol=1e-9, atol=1e-12):
            raise ValueError(f"--from-results {path}: {name!r}'s per-seed workable Hs do not "
                             "match its curve (a file edited by hand?)")
        out.append(r)
    # the simulation's command, also through a chain of re-weightings, and the runs that
    # added rows on the way
    check_earlier_provenance(path, doc)
    base = doc.get("from_results") or {}
    provenance = {"command": base.get("command") or doc.get("command"),
                  "added": list(base.get("added", [])),
                  "version": base.get("version") if base else doc.get("package_version"),
                  # what the simulation cost (its own record, kept through the chain)
                  "compute_s": base.get("compute_s") if base else doc.get("compute_s")}
    return out, provenance


def record_headings(record) -> dict | None:
    """The record's waves relative to a vessel's bow: weathervaning (DP) and on the fixed
    heading of the record's mean direction (the 3-D and floating studies' heading range)."""
    if record.dir_deg is None:
        return None
    from gyro_env.sea.records import heading_distribution
    d = np.radians(record.dir_deg)
    mean = float(np.degrees(np.arctan2(np.sin(d).mean(), np.cos(d).mean())) % 360.0)
    return {"weathervane": heading_distribution(record, "weathervane"),
            "fixed": heading_distribution(record, mean), "fixed_heading_deg": mean}


def json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o).__name__)


def share_outside(scatter, tps) -> float:
    """The probability of the site's sea states whose Tp lies outside the computed periods."""
    tp = np.asarray(scatter.tp_s)
    return float(scatter.tp_marginal[(tp < min(tps) - 1e-9) | (tp > max(tps) + 1e-9)].sum())
