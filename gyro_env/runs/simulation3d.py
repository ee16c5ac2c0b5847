"""Whole runs of the 3-D model (:mod:`gyro_env.physics.model3d`) in a short-crested sea, with a PD
per CMG inside the compiled loop: the engine's whole run (:meth:`gyro_env.engine.engine.Engine.run`
on its 3-D kernels, :mod:`gyro_env.engine.kernels3d`), the kinematics synthesized as the run goes.

Each ring's gimbal torque is the thesis PD ``M_k = K_p (pi/2 - phi_k) - K_d phidot_k``,
computed at the start of each control step and held over it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gyro_env.runs import statistics as stats
from gyro_env.engine.engine import CTRL_PD, CTRL_ZERO, Engine
from gyro_env.engine.config import DIRECTION_CHECKS, SPREADING_S_MAX
from gyro_env.engine.kernels3d import SERIES_3D
from gyro_env.physics.hydro import HydroConfig
from gyro_env.physics.model3d import equilibrium_state3d
from gyro_env.physics.plant3d import Plant3D
from gyro_env.params import check_fields, check_instance, check_number, check_positive, check_seed
from gyro_env.defaults import CONTROL_DT_S, DT_S, RUN_COMPONENTS, RUN_RAMP_S
from gyro_env.sea.spectra import spectrum
from gyro_env.sea.waves import WaveTrain, irregular_waves, spreading_directions

__all__ = ["Sea", "Sea3D", "SHARED_NAMES", "Run3D", "run3d", "run3d_batch", "SERIES_3D", "SEA3D_CHECKS",
           "SPREADING_S_MAX"]


@dataclass(frozen=True)
class Sea:
    """A sea state for whole runs of either model: ``hs`` (m), ``tp`` (s), ``seed``;
    ``heading_deg`` (the mean direction from the gripper's axis ``x``) and ``spreading_s``
    (the cos-2s exponent, dimensionless; ``None``: long-crested) for the 3-D pile (the 2-D
    pile needs 0 and ``None``); ``spectrum`` (a :mod:`gyro_env.sea.spectra` name or object;
    ``None``: JONSWAP with the DNV peak enhancement). ``Sea3D`` is its name before 0.3.0."""

    hs: float
    tp: float
    heading_deg: float = 0.0
    spreading_s: float | None = None
    seed: int = 0
    spectrum: object = None

    def __post_init__(self) -> None:
        check_fields(self, SEA3D_CHECKS)

    def train(self, *, n_components: int = RUN_COMPONENTS, depth: float = 40.0,
              ramp_s: float = RUN_RAMP_S) -> tuple[WaveTrain, np.ndarray]:
        """The wave train (the 2-D model's for the same seed) and one direction per
        component (drawn from a separate stream, so the long-crested limit is the 2-D sea;
        the env's :func:`gyro_env.engine.models.episode_directions`)."""
        rng = np.random.default_rng(self.seed)
        tr = irregular_waves(self.hs, self.tp, rng, n_components=n_components, depth=depth,
                             ramp_s=ramp_s, spectrum=self.spectrum)
        d = spreading_directions(tr.omega.size, self.heading_deg, self.spreading_s,
                                 np.random.default_rng([self.seed, 3]))
        return tr, d


Sea3D = Sea                 # the name before 0.3.0


#: every field's check (check_fields): the direction's are the env's
#: (gyro_env.engine.config.DIRECTION_CHECKS)
SEA3D_CHECKS = {
    "hs": check_positive, "tp": check_positive, **DIRECTION_CHECKS, "seed": check_seed,
    "spectrum": lambda name, v: None if v is None else spectrum(v)}

#: the series names the 2-D runs use -> this model's own name for the same quantity
#: (:class:`Run3D` answers to both)
SHARED_NAMES = {"wire_tension_kN": "tension_kN", "pile_angle_deg": "theta_deg",
                "gimbal_angle_deg": "gimbal1_deg", "gimbal_rate_rad_s": "gimbal1_rate"}


@dataclass
class Run3D:
    """Time series (:data:`SERIES_3D`, per control step), the states and the setup."""

    t: np.ndarray
    series: dict
    states: np.ndarray
    dt: float
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        """A series by this model's name or the 2-D runs' name (:data:`SHARED_NAMES`)."""
        return self.series[SHARED_NAMES.get(name, name)]

    def mpm(self, name: str, skip_s: float | None = None, *, absolute: bool = False) -> float:
        """Most probable maximum of a series (of its magnitude with ``absolute``) from
        ``skip_s`` on (default: twice the ramp)."""
        skip = 2.0 * self.meta["ramp_s"] if skip_s is None else skip_s
        x = self[name][int(round(skip / self.dt)):]
        return stats.mpm(np.abs(x) if absolute else x, self.dt)


def run3d(plant: Plant3D, sea: Sea, *, duration_s: float = 600.0, dt: float = DT_S,
          control_dt: float = CONTROL_DT_S, pd_gains: tuple[float, float] | list | None = None,
          n_components: int = RUN_COMPONENTS, ramp_s: float = RUN_RAMP_S,
          hydro: HydroConfig = HydroConfig(), s0: np.ndarray | None = None,
          train: tuple[WaveTrain, np.ndarray] | None = None) -> Run3D:
    """One run from rest in equilibrium (or ``s0``): each ring under its PD
    (``pd_gains``: ``(K_p, K_d)`` for all rings or one pair per ring) or without torque
    (``None``: the passive CMG in an active plant; ``plant.mode`` locked/passive ignore it);
    :func:`run3d_batch` of one run."""
    return run3d_batch([plant], [sea], duration_s=duration_s, dt=dt, control_dt=control_dt,
                       pd_gains=[pd_gains], n_components=n_components, ramp_s=ramp_s,
                       hydro=hydro, s0=None if s0 is None else [s0],
                       trains=None if train is None else [train])[0]


def run3d_batch(plants: list, seas: list, *, duration_s: float = 600.0, dt: float = DT_S,
                control_dt: float = CONTROL_DT_S, pd_gains: list | None = None,
                n_components: int = RUN_COMPONENTS, ramp_s: float = RUN_RAMP_S,
                hydro: HydroConfig = HydroConfig(), s0: list | None = None,
                trains: list | None = None) -> list[Run3D]:
    """Whole 3-D runs on the engine (:meth:`gyro_env.engine.engine.Engine.for_runs3d`), all in one
    compiled call per ring count, in parallel over the runs: run ``i`` is ``plants[i]`` in
    ``seas[i]`` under ``pd_gains[i]`` (as :func:`run3d`'s; ``None`` in the list or for the
    list: no torque), from ``s0[i]`` or rest; the kinematics synthesized as the runs go."""
    check_number("duration_s", duration_s, finite=True)
    check_number("dt", dt, finite=True)                       # as simulation.run_batch
    check_number("control_dt", control_dt, finite=True, what=" s (a multiple of dt)")
    n_sub = int(round(control_dt / dt))
    if n_sub < 1 or abs(n_sub * dt - control_dt) > 1e-9:
        raise ValueError(f"control_dt must be a multiple of dt={dt}; got {control_dt!r}")
    if not plants or len(seas) != len(plants):
        raise ValueError(f"one sea per plant: {len(plants)} plants, {len(seas)} seas")
    pd_gains = [None] * len(plants) if pd_gains is None else list(pd_gains)
    for name, v in (("pd_gains", pd_gains), ("s0", s0), ("trains", trains)):
        if v is not None and len(v) != len(plants):
            raise ValueError(f"{name}: one entry per plant ({len(plants)}); got {len(v)}")
    for plant, sea in zip(plants, seas):
        check_instance("plant", plant, Plant3D)
        check_instance("sea", sea, Sea)
    n_ctrl = int(round(duration_s / control_dt))
    gains = [_ring_gains(p, g) for p, g in zip(plants, pd_gains)]
    if trains is None:
        trains = [sea.train(n_components=n_components, depth=p.params.water_depth_m,
                            ramp_s=ramp_s) for p, sea in zip(plants, seas)]
    out = [None] * len(plants)
    for n_cmg in sorted({p.n_cmg for p in plants}):
        idx = [i for i, p in enumerate(plants) if p.n_cmg == n_cmg]
        sizes = {trains[i][0].omega.size for i in idx}
        if len(sizes) != 1:
            raise ValueError(f"runs in one batch need as many wave components; got {sizes}")
        eng = Engine.for_runs3d([plants[i] for i in idx], [trains[i][0] for i in idx],
                                [trains[i][1] for i in idx], dt=dt, n_sub=n_sub, hydro=hydro,
                                n_components=sizes.pop(), ramp_s=ramp_s)
        for row, i in enumerate(idx):
            if s0 is not None and s0[i] is not None:
                st = np.array(s0[i], float)
                if st.shape != equilibrium_state3d(plants[i]).shape:
                    raise ValueError(f"s0 must hold {2 * plants[i].nq} numbers; got shape "
                                     f"{st.shape}")
                eng.set_state(row, st)
        rec, done, states = eng.run(
            n_ctrl, kind=[CTRL_ZERO if gains[i] is None else CTRL_PD for i in idx],
            kp=[np.zeros(n_cmg) if gains[i] is None else gains[i][:, 0] for i in idx],
            kd=[np.zeros(n_cmg) if gains[i] is None else gains[i][:, 1] for i in idx],
            states=True)
        bad = np.flatnonzero(done < n_ctrl)
        if bad.size:
            raise FloatingPointError(f"run {idx[bad[0]]}: the state became non-finite at "
                                     f"t = {done[bad[0]] * control_dt:.2f} s")
        for row, i in enumerate(idx):
            sea, plant = seas[i], plants[i]
            series = {k: rec[row, :, j].copy() for j, k in enumerate(SERIES_3D)}
            meta = {"hs": sea.hs, "tp": sea.tp, "heading_deg": sea.heading_deg,
                    "spreading_s": sea.spreading_s, "seed": sea.seed, "ramp_s": ramp_s,
                    "duration_s": duration_s, "dt": dt, "control_dt": control_dt,
                    "configuration": [r.mounting for r in plant.rings], "mode": plant.mode}
            out[i] = Run3D(np.arange(n_ctrl + 1) * control_dt, series, states[row],
                           control_dt, meta)
    return out


def _ring_gains(plant: Plant3D, pd_gains) -> np.ndarray | None:
    """``(n_cmg, 2)`` gains from one ``(K_p, K_d)`` pair or one per ring (or None)."""
    if pd_gains is None:
        return None
    try:
        g = np.asarray(pd_gains, float)
    except (TypeError, ValueError):
        g = None
    if g is None or g.shape not in ((2,), (1, 2), (plant.n_cmg, 2)) or not np.all(np.isfinite(g)):
        raise ValueError(f"pd_gains: finite (K_p, K_d) gains, one pair or one per ring "
                         f"({plant.n_cmg}); got {pd_gains!r}")
    return np.broadcast_to(g.reshape(-1, 2), (plant.n_cmg, 2)).copy()
