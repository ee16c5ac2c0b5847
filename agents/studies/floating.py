"""Jack-up against floating installation: how much of the CMG's benefit survives on a floating
vessel, and does a motion-compensated gripper do more?

For each installation (:data:`INSTALLATIONS`: the jack-up's still supports; the floating
vessel of :mod:`gyro_env.physics.floating` in head and beam seas, its gripper fixed or
compensated) and each CMG (:data:`CMGS`: locked; the thesis PD at 1x and 2x the spin
momentum) the workable Hs per Tp comes from the workability root search
(:func:`gyro_env.agents.studies.workability.solve_task`: the largest Hs whose MPM crane-wire
angle over the run stays below the limit, per held-out wave seed), and the operability at a
site from the scatter table and the forecast factor
(:func:`gyro_env.agents.studies.operability.operability`), with Student-t intervals over the
seeds. :func:`answers` puts the three questions' answers in numbers.

The library behind ``monopile-cmg floating-study`` (``scripts/floating_study.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gyro_env.agents.studies.evaluation import BASELINES
from gyro_env.agents.studies.workability import WorkabilityTask

__all__ = ["Installation", "INSTALLATIONS", "CMGS", "DEFAULT_TPS", "study_tasks", "summarize",
           "answers"]

#: the Tp grid: the site's periods, where the vessel's roll (15 s) and heave (10.5 s) sit too
DEFAULT_TPS = (4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 14.0, 16.0)


@dataclass(frozen=True)
class Installation:
    """How the pile is held: ``vessel`` None (a jack-up) or a dict of
    :class:`gyro_env.physics.floating.FloatingSetup`'s fields."""

    label: str
    vessel: dict | None

    @property
    def floating(self) -> bool:
        return self.vessel is not None

    @property
    def compensated(self) -> bool:
        return bool(self.vessel) and self.vessel.get("gripper") == "compensated"


INSTALLATIONS = (
    Installation("jack-up", None),
    Installation("floating, head seas", {"wave_direction_deg": 180.0}),
    Installation("floating, head seas, compensated gripper",
                 {"wave_direction_deg": 180.0, "gripper": "compensated"}),
    Installation("floating, beam seas", {"wave_direction_deg": 90.0}),
    Installation("floating, beam seas, compensated gripper",
                 {"wave_direction_deg": 90.0, "gripper": "compensated"}),
)
#: (label, baseline controller, spin-momentum scale)
CMGS = (("locked", "locked", 1.0), ("PD 1x", "PD", 1.0), ("PD 2x", "PD", 2.0))


def study_tasks(installations=INSTALLATIONS, cmgs=CMGS, *, tps=DEFAULT_TPS, n_seeds: int = 5,
                duration_s: float = 1200.0, limit_deg: float = 2.0,
                submergence_m: float = 15.0, gripper_limit_kN: float | None = None
                ) -> list[tuple[Installation, str, WorkabilityTask]]:
    """One workability task per (installation, CMG): ``(installation, CMG label, task)``."""
    by = {b.label: b for b in BASELINES}
    out = []
    for inst in installations:
        for label, name, scale in cmgs:
            out.append((inst, label, WorkabilityTask(
                by[name], tuple(tps), n_seeds=n_seeds, duration_s=duration_s,
                limit_deg=limit_deg, gripper_limit_kN=gripper_limit_kN,
                submergence_m=submergence_m, spin_momentum_scale=scale,
                vessel=None if inst.vessel is None else dict(inst.vessel))))
    return out


def summarize(tasks, results, scatter, t_pop_h: float, *, level: float = 0.95) -> list[dict]:
    """Per (installation, CMG): the mean workable Hs over Tp with its interval, the
    workable Hs per Tp, and the operability at the site with its interval (the curve's
    interval ends over seeds; periods outside the curve count as unworkable)."""
    from gyro_env.agents.studies.operability import WorkableCurve, operability
    rows = []
    for (inst, label, _), res in zip(tasks, results):
        curve = WorkableCurve.from_workability(res, f"{inst.label}: {label}")
        lo, hi = curve.ci(level)
        per = np.asarray(res["hs_limit_per_seed"])        # (tp, seed)
        seeds_mean = per.mean(axis=0)                     # the mean over Tp, per seed
        op = [operability(scatter, curve, t_pop_h, beyond="unworkable", hs=h)["operability"]
              for h in (None, lo, hi)]
        op_seed = [operability(scatter, curve, t_pop_h, beyond="unworkable",
                               hs=per[:, j])["operability"] for j in range(per.shape[1])]
        rows.append({"installation": inst.label, "cmg": label, "floating": inst.floating,
                     "compensated": inst.compensated, "tps": list(curve.tp_s),
                     "hs_mean_m": [float(x) for x in curve.hs_m],
                     "hs_std_m": [float(x) for x in curve.hs_std],
                     "mean_hs_m": float(seeds_mean.mean()),
                     "mean_hs_ci_m": _t_interval(seeds_mean, level),
                     "mean_hs_per_seed_m": seeds_mean.tolist(),
                     "operability": op[0], "operability_ci": [op[1], op[2]],
                     "operability_per_seed": op_seed,
                     "censored_low": res["censored_low"], "censored_high": res["censored_high"]})
    return rows


def _get(rows, inst: str, cmg: str) -> dict:
    return next(r for r in rows if r["installation"] == inst and r["cmg"] == cmg)


def _t_interval(x, level: float) -> list:
    """The Student-t interval of the mean of ``x`` over the seeds."""
    from scipy import stats
    x = np.asarray(x, float)
    half = (stats.t.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)
            if x.size > 1 else 0.0)
    return [float(x.mean() - half), float(x.mean() + half)]


def _paired(a: dict, b: dict, key: str, level: float) -> dict:
    """``a - b`` of a per-seed quantity (the same wave seeds in both): the mean difference
    and its Student-t interval over the seeds."""
    d = np.asarray(a[key], float) - np.asarray(b[key], float)
    return {"mean": float(d.mean()), "ci": _t_interval(d, level)}


def answers(rows, level: float = 0.95) -> dict:
    """The three questions per heading (head and beam seas), each a difference of mean
    workable Hs (m) or operability between two configurations on the same wave seeds, with
    its paired interval: the CMG's gain (PD 1x over locked) on the jack-up and on the
    vessel, and the share of it that survives; the compensated gripper's gain (CMG locked)
    against the CMG's on the vessel; both together; the vessel against the jack-up."""
    out = {}
    jack_l, jack_c = _get(rows, "jack-up", "locked"), _get(rows, "jack-up", "PD 1x")
    hs, op = "mean_hs_per_seed_m", "operability_per_seed"
    for heading in ("head", "beam"):
        fixed = f"floating, {heading} seas"
        comp = f"floating, {heading} seas, compensated gripper"
        base = _get(rows, fixed, "locked")
        cmg = _get(rows, fixed, "PD 1x")
        grip = _get(rows, comp, "locked")
        both = _get(rows, comp, "PD 1x")
        jack_gain = _paired(jack_c, jack_l, hs, level)
        gain = _paired(cmg, base, hs, level)
        share = np.asarray(cmg[hs]) - np.asarray(base[hs])
        jack_each = np.asarray(jack_c[hs]) - np.asarray(jack_l[hs])
        out[heading] = {
            "cmg_gain_jackup_m": jack_gain, "cmg_gain_floating_m": gain,
            "cmg_share_surviving": (gain["mean"] / jack_gain["mean"]
                                    if jack_gain["mean"] > 0 else math.nan),
            "cmg_share_per_seed": (share / jack_each).tolist() if np.all(jack_each > 0) else [],
            "cmg_share_ci": _t_interval(share / jack_each, level) if np.all(jack_each > 0)
            else [math.nan, math.nan],
            "cmg_gain_op_jackup": _paired(jack_c, jack_l, op, level),
            "cmg_gain_op_floating": _paired(cmg, base, op, level),
            "gripper_gain_m": _paired(grip, base, hs, level),
            "gripper_gain_op": _paired(grip, base, op, level),
            "both_gain_m": _paired(both, base, hs, level),
            "both_gain_op": _paired(both, base, op, level),
            "floating_locked_vs_jackup_m": _paired(base, jack_l, hs, level),
            "floating_cmg_vs_jackup_m": _paired(cmg, jack_c, hs, level),
        }
    return out
