"""Whole runs in a sea state, with the controller inside the compiled loop.

:func:`run` takes a :class:`~gyro_env.dynamics.Plant` (scenario + CMG model, mode and limits),
a sea state and seed, a controller and a duration, synthesizes the wave train, tabulates its
kinematics at the strips every ``dt/2`` (the RK4 stage times), and integrates. The
controller's torque is computed from the state at the start of each control step and held
over it (SPEC §8: a law evaluated inside the RK4 stages can chatter and cancel itself).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from . import stats
from .dynamics import (DEFAULT_DT, Plant, equilibrium_state, outputs, pd_torque,
                       rk4_into)
from .hydro import HydroConfig, strips
from .params import check_number, check_seed
from .waves import DEFAULT_COMPONENTS, WaveTrain, irregular_waves

__all__ = ["Controller", "RunResult", "run", "wave_tables", "SERIES"]

SERIES = ("theta_deg", "wire_angle_deg", "gripper_force_kN", "cmg_moment_kNm", "phi_deg",
          "phidot_rad_s", "eta_m", "torque_Nm")

CTRL_ZERO, CTRL_PD = 0, 1


@dataclass(frozen=True)
class Controller:
    """A compiled-loop controller: ``kind`` ``"zero"`` or ``"pd"`` with ``kp`` (N m/rad) and
    ``kd`` (N m s/rad): ``M_phi = kp (pi/2 - phi) - kd phidot`` (the thesis' gimbal PD)."""

    kind: str = "zero"
    kp: float = 0.0
    kd: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in ("zero", "pd"):
            raise ValueError(f"kind must be 'zero' or 'pd'; got {self.kind!r}")
        for n in ("kp", "kd"):
            v = getattr(self, n)
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"{n} must be a finite number; got {v!r}")

    @classmethod
    def thesis_pd(cls, params=None, submergence_m: float = 15.0) -> "Controller":
        from .linear import tune_pd
        g = tune_pd(params, submergence_m=submergence_m)
        return cls("pd", g["kp"], g["kd"])


@dataclass
class RunResult:
    """Time series of a run (``SERIES``, sampled every ``dt * record_every``) and its setup."""

    t: np.ndarray
    series: dict
    dt: float
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.series[name]

    def window(self, skip_s: float) -> slice:
        return slice(int(round(skip_s / self.dt)), None)

    def mpm(self, name: str, skip_s: float | None = None) -> float:
        """MPM of a series, leaving out the first ``skip_s`` seconds (default: 2 x ramp)."""
        skip = 2.0 * self.meta.get("ramp_s", 0.0) if skip_s is None else skip_s
        x = self.series[name][self.window(skip)]
        return stats.mpm(x, self.dt)


def wave_tables(train: WaveTrain, plant: Plant, n_steps: int, dt: float,
                hydro: HydroConfig = HydroConfig()):
    """Elevation (every ``dt/2``), strip velocity and acceleration tables, and the strips."""
    st = strips(plant.scenario, hydro)
    radius = plant.params.pile_diameter_m / 2.0 if hydro.diffraction else None
    n_rows = 2 * n_steps + 3
    eta, u, a = train.tables(0.0, dt / 2.0, n_rows, st.depth_m, diffraction_radius=radius)
    return eta, u, a, st


@njit(cache=True)
def _run_loop(s0, p, dt, n_steps, ctrl_every, kind, kp, kd, tab_u, tab_a, eta, s_m, ci, cd,
              rec_every, rec):
    work = np.empty((5, 8))
    s = s0.copy()
    m = 0.0
    j = 0
    for k in range(n_steps + 1):
        if k % ctrl_every == 0:
            if kind == CTRL_PD:
                m = pd_torque(s[3], s[7], kp, kd)
            else:
                m = 0.0
        if k % rec_every == 0:
            w, fg, ten, mc = outputs(s, p)
            rec[j, 0] = math.degrees(s[2])
            rec[j, 1] = math.degrees(w)
            rec[j, 2] = fg * 1e-3
            rec[j, 3] = mc * 1e-3
            rec[j, 4] = math.degrees(s[3])
            rec[j, 5] = s[7]
            rec[j, 6] = eta[2 * k]
            rec[j, 7] = m
            j += 1
        if k == n_steps:
            break
        rk4_into(s, p, 0.0, 0.0, 0.0, m, dt, work, s, tab_u, tab_a, 2 * k, s_m, ci, cd)
        if not np.all(np.isfinite(s)):
            return k
    return n_steps


def run(plant: Plant, *, hs: float, tp: float, seed: int | np.random.Generator,
        duration_s: float = 10800.0, controller: Controller | None = None,
        dt: float = DEFAULT_DT, control_dt: float | None = None, gamma: float | None = None,
        n_components: int = DEFAULT_COMPONENTS, hydro: HydroConfig = HydroConfig(),
        ramp_s: float = 50.0, record_every: int = 1, train: WaveTrain | None = None
        ) -> RunResult:
    """Simulate one run in an irregular JONSWAP sea; returns the time series.

    ``seed`` fixes the wave train (same seed, same train, bit for bit, whatever the plant or
    controller: runs with a shared seed see identical waves). The run starts at rest in
    equilibrium; the waves build up over ``ramp_s``. ``control_dt`` (default ``dt``) must be
    a multiple of ``dt``.
    """
    check_number("dt", dt, finite=True)
    check_number("duration_s", duration_s, finite=True)
    control_dt = dt if control_dt is None else control_dt
    ctrl_every = int(round(control_dt / dt))
    if ctrl_every < 1 or abs(ctrl_every * dt - control_dt) > 1e-9 * control_dt:
        raise ValueError(f"control_dt must be a positive multiple of dt={dt}; got {control_dt!r}")
    if int(record_every) != record_every or record_every < 1:
        raise ValueError(f"record_every must be a positive integer; got {record_every!r}")
    controller = Controller() if controller is None else controller
    if not isinstance(controller, Controller):
        raise TypeError(f"controller must be a gyro_env.simulation.Controller (or None: no "
                        f"gimbal torque); got {controller!r}")
    if not isinstance(seed, np.random.Generator):
        check_seed("seed", seed)
    n_steps = int(round(duration_s / dt))
    if train is None:
        rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        train = irregular_waves(hs, tp, rng, gamma=gamma, n_components=n_components,
                                depth=plant.params.water_depth_m, ramp_s=ramp_s)
    eta, u, a, st = wave_tables(train, plant, n_steps, dt, hydro)
    n_rec = n_steps // record_every + 1
    rec = np.full((n_rec, len(SERIES)), np.nan)
    kind = CTRL_PD if controller.kind == "pd" else CTRL_ZERO
    done = _run_loop(equilibrium_state(plant), plant.vector, dt, n_steps, ctrl_every, kind,
                     float(controller.kp), float(controller.kd), u, a, eta, st.s_m,
                     st.inertia_coef, st.drag_coef, record_every, rec)
    if done < n_steps:
        raise FloatingPointError(f"the state became non-finite at t = {done * dt:.2f} s")
    t = np.arange(n_rec) * dt * record_every
    series = {name: rec[:, i].copy() for i, name in enumerate(SERIES)}
    meta = {"hs": hs, "tp": tp, "gamma": train.gamma, "seed": seed if isinstance(seed, int) else None,
            "duration_s": duration_s, "dt": dt, "control_dt": control_dt, "ramp_s": ramp_s,
            "n_components": train.omega.size, "submergence_m": plant.scenario.submergence_m,
            "cmg_model": plant.cmg.model, "cmg_mode": plant.cmg.mode,
            "controller": controller.kind}
    return RunResult(t, series, dt * record_every, meta)
