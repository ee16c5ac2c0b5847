"""Workability: the largest Hs each controller and CMG keep within a response limit.

For each peak period Tp and controller, the workable Hs is the largest significant wave
height whose MPM crane-wire angle stays below ``limit_deg`` (default 2 deg; optionally
also an MPM gripper-force limit). It is found by a bracketing root search on Hs (the
Illinois variant of regula falsi: it keeps a sign change at every step, like bisection,
and converges superlinearly on these smooth, monotone responses), run for every
(Tp, wave seed) at once in one vector environment: each seed gets its own root, so the
answer's spread over seeds is reported beside its mean. The same wave seeds serve every
Hs, Tp and controller (a seed fixes the components' phases and frequencies within the
spectrum; Hs scales them).

:func:`workability` is the library function behind ``scripts/workability.py``; it runs
one task per (controller, CMG design, submergence) on local worker processes or, with
``backend="ray"``, as Ray tasks -- the same function, so the same seeds give the same
table either way.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from gyro_env.seeds import HELD_OUT_SEED_BASE

from gyro_env.agents._pool import check_ray_address, run_tasks  # noqa: F401 (check_ray_address: API)
from gyro_env.agents.studies.evaluation import ControllerSpec, _build

__all__ = ["WorkabilityTask", "solve_task", "workability", "ring_for_scale", "DEFAULT_TPS",
           "bracketed_roots", "hs_upper"]

DEFAULT_TPS = (5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0)   # the DNV range for Hs about 2 m


@dataclass(frozen=True)
class WorkabilityTask:
    """One root search: a controller under one CMG design at one submergence, all Tp."""

    controller: ControllerSpec
    tps: tuple
    n_seeds: int = 3
    duration_s: float = 1200.0
    limit_deg: float = 2.0
    gripper_limit_kN: float | None = None
    submergence_m: float = 15.0
    spin_momentum_scale: float = 1.0
    rate_limit: float | None = None
    hs_bracket: tuple = (0.05, 8.0)
    tol_m: float = 0.01
    max_iter: int = 14
    seed_base: int = HELD_OUT_SEED_BASE
    #: the floating vessel (a dict of :class:`gyro_env.physics.floating.FloatingSetup`'s
    #: fields; None: a jack-up)
    vessel: dict | None = None

    @property
    def key(self) -> tuple:
        vessel = None if self.vessel is None else tuple(sorted(self.vessel.items()))
        return (self.controller.label, self.spin_momentum_scale, self.rate_limit,
                self.submergence_m, vessel)


def _responses(task: WorkabilityTask, hs: np.ndarray, controller, env_kwargs) -> np.ndarray:
    """Normalized excess ``max(MPM wire / limit, MPM gripper / limit) - 1`` per sub-env."""
    from gyro_env.envs.vector import MonopileCMGVectorEnv

    from gyro_env.agents.episodes import rollout
    tps = np.repeat(np.asarray(task.tps, float), task.n_seeds)
    seeds = np.tile(task.seed_base + np.arange(task.n_seeds), len(task.tps))
    venv = MonopileCMGVectorEnv(len(hs), episode_s=task.duration_s, **env_kwargs)
    opts = {"hs": hs.tolist(), "tp": tps.tolist(), "wave_seed": seeds.tolist(),
            "submergence_m": task.submergence_m}
    eps = rollout(venv, controller, seed=0, options=opts)
    out = np.empty(len(hs))
    for i, ep in enumerate(eps):
        if ep.terminated:                   # past the env's 10 deg safety limit: unworkable
            out[i] = max(10.0 / task.limit_deg, 2.0) - 1.0
            continue
        r = ep.mpm("wire_angle_deg") / task.limit_deg
        if task.gripper_limit_kN is not None:
            r = max(r, ep.mpm("gripper_force_kN") / task.gripper_limit_kN)
        out[i] = r - 1.0
    return out


def bracketed_roots(f, a, b, *, tol: float, max_iter: int, low_value=None,
                    only_active: bool = False) -> dict:
    """The roots of an increasing response ``f(x) -> excess`` (vectorized: ``x`` an array,
    one search per entry) in ``[a, b]`` by the Illinois variant of regula falsi, all
    searches advanced together (one call of ``f`` per iteration). An entry with
    ``f(a) > 0`` is censored low (its root is ``low_value``, by default ``a``), one with
    ``f(b) < 0`` censored high (its root is ``b``). The one root search of the 2-D
    workability and the 3-D study. By default ``f`` gets every entry each time, the
    finished ones at their ``a`` (one vector env of fixed size, as 2-D's); with
    ``only_active`` it is called ``f(x, idx)`` with the entries ``idx`` still searching
    only (independent runs, as the 3-D study's). Returns ``root``, ``censored_low``,
    ``censored_high`` and ``evaluations`` (calls of ``f``)."""
    a = np.asarray(a, float).copy()
    b = np.broadcast_to(np.asarray(b, float), a.shape).copy()
    n = a.size
    if only_active:
        everyone = np.arange(n)
        fa, fb = f(a, everyone), f(b, everyone)
    else:
        fa, fb = f(a), f(b)
    root = np.full(n, np.nan)
    below = fa > 0                                  # unworkable even at the smallest x
    above = fb < 0                                  # workable up to the largest x
    root[below] = a[below] if low_value is None else low_value
    root[above] = b[above]
    active = ~(below | above)
    last = np.zeros(n, int)                         # which end moved last: -1 a, +1 b
    evals = 2
    for _ in range(max_iter):
        active &= (b - a) > tol
        if not active.any():
            break
        c = b - fb * (b - a) / (fb - fa)            # regula falsi (fa < 0 < fb)
        c = np.clip(c, a + 0.02 * (b - a), b - 0.02 * (b - a))
        if only_active:
            fc = np.array(fa, float)
            idx = np.flatnonzero(active)
            fc[idx] = f(c[idx], idx)
        else:
            fc = f(np.where(active, c, a))
        evals += 1
        move_a = active & (fc < 0)                  # root in [c, b]
        move_b = active & (fc >= 0)                 # root in [a, c]
        fb = np.where(move_a & (last == -1), 0.5 * fb, fb)   # Illinois: the end kept
        fa = np.where(move_b & (last == 1), 0.5 * fa, fa)    # twice has its value halved
        a, fa = np.where(move_a, c, a), np.where(move_a, fc, fa)
        b, fb = np.where(move_b, c, b), np.where(move_b, fc, fb)
        last = np.where(move_a, -1, np.where(move_b, 1, last))
    fin = ~(below | above)
    root[fin] = (b - fb * (b - a) / (fb - fa))[fin]
    return {"root": root, "censored_low": below, "censored_high": above, "evaluations": evals}


def hs_upper(tps, cap_m: float) -> np.ndarray:
    """The largest Hs searched at each Tp: ``cap_m`` or the steepest sea the envs accept
    (Tp >= sqrt(13 Hs) / 2, the DNV range's lower end halved)."""
    return np.minimum(float(cap_m), 0.999 * (2.0 * np.asarray(tps, float)) ** 2 / 13.0)


def solve_task(task: WorkabilityTask) -> dict:
    """Workable Hs per (Tp, seed) for one task, by a vectorized Illinois root search
    (:func:`bracketed_roots`)."""
    env_kwargs = {"spin_momentum_scale": task.spin_momentum_scale}
    if task.rate_limit is not None:
        env_kwargs["rate_limit"] = task.rate_limit
    if task.vessel is not None:
        env_kwargs["vessel"] = dict(task.vessel)
    controller, kw, _ = _build(task.controller, env_kwargs)
    n = len(task.tps) * task.n_seeds
    tps = np.repeat(np.asarray(task.tps, float), task.n_seeds)
    r = bracketed_roots(lambda hs: _responses(task, hs, controller, kw),
                        np.full(n, float(task.hs_bracket[0])), hs_upper(tps, task.hs_bracket[1]),
                        tol=task.tol_m, max_iter=task.max_iter)
    per = r["root"].reshape(len(task.tps), task.n_seeds)
    return {"task": _task_dict(task), "label": task.controller.label,
            "hs_limit_per_seed": per.tolist(),
            "hs_limit_mean": per.mean(axis=1).tolist(),
            "hs_limit_std": per.std(axis=1, ddof=1).tolist() if task.n_seeds > 1
            else [0.0] * len(task.tps),
            "censored_low": r["censored_low"].reshape(per.shape).any(axis=1).tolist(),
            "censored_high": r["censored_high"].reshape(per.shape).any(axis=1).tolist(),
            "evaluations": r["evaluations"]}


def _task_dict(task: WorkabilityTask) -> dict:
    d = asdict(task)
    d["controller"] = asdict(task.controller)
    d["tps"] = list(task.tps)
    d["hs_bracket"] = list(task.hs_bracket)
    return d


def workability(tasks: list[WorkabilityTask], *, backend: str = "local", workers: int = 2,
                ray_address: str | None = None, progress: bool = True) -> list[dict]:
    """Solve the tasks on local worker processes (``backend="local"``) or Ray
    (``backend="ray"``; ``ray.init(address=ray_address)`` when given, a local Ray
    otherwise); results in task order, identical for both backends."""
    return run_tasks(solve_task, [(t,) for t in tasks], backend=backend, workers=workers,
                     ray_address=ray_address, progress=progress,
                     desc=f"workability ({backend})", unit="task")


def ring_for_scale(scale: float, params=None) -> dict:
    """What a spin-momentum scale means for the ring: the same ring spun faster (rpm and rim
    speed) or, at the same rpm, a geometrically similar ring (all dimensions x
    ``scale^(1/5)``: ``I_z ~ rho L^5``), with its mass."""
    from gyro_env.params import SystemParams, cmg_ring
    p = params or SystemParams()
    m, _, iz = cmg_ring(p)
    f = scale ** 0.2
    return {"scale": scale, "spin_momentum_kNms": p.spin_momentum * scale * 1e-3,
            "same_ring_rpm": p.spin_rpm * scale,
            "same_ring_rim_speed_m_s": p.spin_rpm * scale * 2 * math.pi / 60 * p.cmg_outer_radius_m,
            "scaled_ring_outer_radius_m": p.cmg_outer_radius_m * f,
            "scaled_ring_thickness_m": p.cmg_thickness_m * f,
            "scaled_ring_mass_t": m * f ** 3 * 1e-3,
            "max_moment_kNm": p.spin_momentum * scale * p.nutation_rate_limit * 1e-3}


def censored_cell(text: str, low: bool, high: bool) -> str:
    """A workable-Hs cell marked '≤' (not workable even at the smallest Hs searched) or '≥'
    (workable up to the steepest sea searched)."""
    if low:
        text = "≤ " + text
    if high:
        text = "≥ " + text
    return text
