"""Whole runs of the 3-D model (:mod:`gyro_env.model3d`) in a short-crested sea, with a PD
per CMG inside the compiled loop: the engine's whole run (:meth:`gyro_env.core.Engine.run`
on its 3-D kernels, :mod:`gyro_env.core3d`), the kinematics synthesized as the run goes.

Each ring's gimbal torque is the thesis PD ``M_k = K_p (pi/2 - phi_k) - K_d phidot_k``,
computed at the start of each control step and held over it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import stats
from .core import CTRL_PD, CTRL_ZERO, DIRECTION_CHECKS, SPREADING_S_MAX, Engine
from .core3d import SERIES_3D
from .hydro import HydroConfig
from .model3d import Plant3D, equilibrium_state3d
from .params import check_fields, check_instance, check_number, check_positive, check_seed
from .waves import DEFAULT_COMPONENTS, WaveTrain, irregular_waves, spreading_directions

__all__ = ["Sea3D", "Run3D", "run3d", "SERIES_3D", "ring_pd_gains", "SEA3D_CHECKS",
           "SPREADING_S_MAX"]


@dataclass(frozen=True)
class Sea3D:
    """A short-crested JONSWAP sea: ``hs`` (m), ``tp`` (s), ``heading_deg`` (the mean
    direction from the gripper's axis ``x``), ``spreading_s`` (cos-2s exponent; ``None``
    long-crested), ``seed``."""

    hs: float
    tp: float
    heading_deg: float = 0.0
    spreading_s: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        check_fields(self, SEA3D_CHECKS)

    def train(self, *, n_components: int = DEFAULT_COMPONENTS, depth: float = 40.0,
              ramp_s: float = 50.0) -> tuple[WaveTrain, np.ndarray]:
        """The wave train (the 2-D model's for the same seed) and one direction per
        component (drawn from a separate stream, so the long-crested limit is the 2-D sea;
        the env's :func:`gyro_env.core.episode_directions`)."""
        rng = np.random.default_rng(self.seed)
        tr = irregular_waves(self.hs, self.tp, rng, n_components=n_components, depth=depth,
                             ramp_s=ramp_s)
        d = spreading_directions(tr.omega.size, self.heading_deg, self.spreading_s,
                                 np.random.default_rng([self.seed, 3]))
        return tr, d


#: every field's check (check_fields): the direction's are the env's (core.DIRECTION_CHECKS)
SEA3D_CHECKS = {
    "hs": check_positive, "tp": check_positive, **DIRECTION_CHECKS, "seed": check_seed}


@dataclass
class Run3D:
    """Time series (:data:`SERIES_3D`, per control step), the states and the setup."""

    t: np.ndarray
    series: dict
    states: np.ndarray
    dt: float
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.series[name]

    def mpm(self, name: str, skip_s: float | None = None, *, absolute: bool = False) -> float:
        """Most probable maximum of a series (of its magnitude with ``absolute``) from
        ``skip_s`` on (default: twice the ramp)."""
        skip = 2.0 * self.meta["ramp_s"] if skip_s is None else skip_s
        x = self.series[name][int(round(skip / self.dt)):]
        return stats.mpm(np.abs(x) if absolute else x, self.dt)


def run3d(plant: Plant3D, sea: Sea3D, *, duration_s: float = 600.0, dt: float = 0.05,
          control_dt: float = 0.1, pd_gains: tuple[float, float] | list | None = None,
          n_components: int = DEFAULT_COMPONENTS, ramp_s: float = 50.0,
          hydro: HydroConfig = HydroConfig(), s0: np.ndarray | None = None,
          train: tuple[WaveTrain, np.ndarray] | None = None) -> Run3D:
    """One run from rest in equilibrium (or ``s0``): each ring under its PD
    (``pd_gains``: ``(K_p, K_d)`` for all rings or one pair per ring) or without torque
    (``None``: the passive CMG in an active plant; ``plant.mode`` locked/passive ignore it);
    on the engine (:meth:`gyro_env.core.Engine.for_runs3d`)."""
    check_instance("plant", plant, Plant3D)
    check_instance("sea", sea, Sea3D)
    check_number("duration_s", duration_s, finite=True)
    check_number("dt", dt, finite=True)                       # as simulation.run_batch
    check_number("control_dt", control_dt, finite=True, what=" s (a multiple of dt)")
    n_sub = int(round(control_dt / dt))
    if n_sub < 1 or abs(n_sub * dt - control_dt) > 1e-9:
        raise ValueError(f"control_dt must be a multiple of dt={dt}; got {control_dt!r}")
    n_ctrl = int(round(duration_s / control_dt))
    tr, dirs = train if train is not None else sea.train(
        n_components=n_components, depth=plant.params.water_depth_m, ramp_s=ramp_s)
    nc = plant.n_cmg
    kp = np.zeros(nc)
    kd = np.zeros(nc)
    if pd_gains is not None:
        g = np.asarray(pd_gains, float).reshape(-1, 2)
        if g.shape[0] not in (1, nc):
            raise ValueError(f"pd_gains: one (K_p, K_d) pair or one per ring ({nc}); got "
                             f"{g.shape[0]}")
        g = np.broadcast_to(g, (nc, 2))
        kp[:], kd[:] = g[:, 0], g[:, 1]
    eng = Engine.for_runs3d([plant], [tr], [dirs], dt=dt, n_sub=n_sub, hydro=hydro,
                            n_components=tr.omega.size, ramp_s=ramp_s)
    if s0 is not None:
        s0 = np.array(s0, float)
        if s0.shape != equilibrium_state3d(plant).shape:
            raise ValueError(f"s0 must hold {2 * plant.nq} numbers; got shape {s0.shape}")
        eng.set_state(0, s0)
    rec, done, states = eng.run(n_ctrl, kind=[CTRL_PD if pd_gains is not None else CTRL_ZERO],
                                kp=kp[None], kd=kd[None], states=True)
    if done[0] < n_ctrl:
        raise FloatingPointError(f"the state became non-finite at t = "
                                 f"{done[0] * control_dt:.2f} s")
    series = {k: rec[0, :, i].copy() for i, k in enumerate(SERIES_3D)}
    meta = {"hs": sea.hs, "tp": sea.tp, "heading_deg": sea.heading_deg,
            "spreading_s": sea.spreading_s, "seed": sea.seed, "ramp_s": ramp_s,
            "duration_s": duration_s, "dt": dt, "control_dt": control_dt,
            "configuration": [r.mounting for r in plant.rings], "mode": plant.mode}
    return Run3D(np.arange(n_ctrl + 1) * control_dt, series, states[0], control_dt, meta)


def ring_pd_gains(plant: Plant3D, crossover_hz: float = 0.3) -> np.ndarray:
    """``(n_cmg, 2)`` PD gains ``(K_p, K_d)``: each ring's by the thesis' loop shaping
    (:func:`gyro_env.linear.tune_pd`) as if it were alone on the pile in the plane, at the
    plant's submergence (a ring of half the thickness gets the gains of half a ring)."""
    from dataclasses import replace

    from .linear import tune_pd
    out = []
    for r in plant.rings:
        p = replace(plant.params, cmg_thickness_m=plant.params.cmg_thickness_m * r.ring_scale)
        g = tune_pd(p, submergence_m=plant.scenario.submergence_m, crossover_hz=crossover_hz)
        out.append((g["kp"], g["kd"]))
    return np.array(out)
