"""Whole runs in a sea state, with the controller inside the compiled loop.

:func:`run` takes a :class:`~gyro_env.physics.dynamics.Plant` (scenario + CMG model, mode and limits),
a sea state and seed, a controller and a duration, and runs it on the environment's engine
(:class:`gyro_env.engine.engine.Engine`: the same compiled step, the same running wave synthesis);
:func:`run_batch` runs many at once, in parallel over the runs (the thesis sweep is one
call). The controller's torque is computed from the state at the start of each control step
and held over it (a law evaluated inside the RK4 stages can chatter and cancel itself).
:func:`wave_tables` tabulates a train's kinematics at the strips (the bound's programme
needs the loads ahead of time).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from gyro_env.runs import statistics as stats
from gyro_env.physics.dynamics import DEFAULT_DT, Plant
from gyro_env.physics.hydro import HydroConfig, strips
from gyro_env.params import check_choice, check_fields, check_number, check_seed
from gyro_env.defaults import RUN_COMPONENTS, RUN_RAMP_S
from gyro_env.sea.waves import WaveTrain, irregular_waves

__all__ = ["LoopController", "RunResult", "RunSpec", "run", "run_batch", "wave_tables"]


@dataclass(frozen=True)
class LoopController:
    """A controller inside the compiled loop of whole runs: ``kind`` ``"zero"`` or ``"pd"``
    with ``kp`` (N m/rad) and ``kd`` (N m s/rad): ``M_phi = kp (pi/2 - phi) - kd phidot``
    (the thesis' gimbal PD). (Called ``Controller`` before 0.3.0, the name of the agents'
    controllers' base class, :class:`gyro_env.agents.baselines.controllers.Controller`.)"""

    kind: str = "zero"
    kp: float = 0.0
    kd: float = 0.0

    def __post_init__(self) -> None:
        check_fields(self, _CONTROLLER_CHECKS)

    @classmethod
    def thesis_pd(cls, params=None, submergence_m: float = 15.0) -> "LoopController":
        from gyro_env.control.linear import tune_pd
        g = tune_pd(params, submergence_m=submergence_m)
        return cls("pd", g["kp"], g["kd"])


_GAIN = functools.partial(check_number, low=-math.inf, finite=True)
_CONTROLLER_CHECKS = {"kind": functools.partial(check_choice, choices=("zero", "pd")),
                      "kp": _GAIN, "kd": _GAIN}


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


@dataclass(frozen=True)
class RunSpec:
    """One whole run of :func:`run_batch`: a plant, a sea state and wave seed (or a train),
    a controller."""

    plant: Plant
    hs: float
    tp: float
    seed: int | None = None
    controller: LoopController = field(default_factory=LoopController)
    train: WaveTrain | None = None
    gamma: float | None = None
    #: the sea's spectrum (:mod:`gyro_env.sea.spectra`; None: JONSWAP with ``gamma``)
    spectrum: object = None


def run_batch(runs: list[RunSpec], *, duration_s: float = 10800.0, dt: float = DEFAULT_DT,
              control_dt: float | None = None, n_components: int = RUN_COMPONENTS,
              hydro: HydroConfig = HydroConfig(), ramp_s: float = RUN_RAMP_S, record_every: int = 1,
              resonance_hz: float | None = None) -> list[RunResult]:
    """Whole runs on the environment's engine (:class:`gyro_env.engine.engine.Engine`), all in one
    compiled call in parallel over the runs, each with its controller inside the loop and
    its own plant (CMG model, mode, limits) and waves. The kinematics are the engine's
    running synthesis (agreeing with precomputed tables to 1e-7), the same arithmetic as
    the environment's: a run equals the same episode stepped through the env.
    ``resonance_hz``: the trains' frequency bins also resolve that structural mode
    (:func:`gyro_env.sea.waves.irregular_waves`; None: equal-energy bins)."""
    from gyro_env.engine.engine import CTRL_PD, CTRL_ZERO, RUN_SERIES, Engine
    check_number("dt", dt, finite=True)
    check_number("duration_s", duration_s, finite=True)
    control_dt = dt if control_dt is None else control_dt
    n_sub = int(round(control_dt / dt))
    if n_sub < 1 or abs(n_sub * dt - control_dt) > 1e-9 * control_dt:
        raise ValueError(f"control_dt must be a positive multiple of dt={dt}; got {control_dt!r}")
    if isinstance(record_every, bool) or int(record_every) != record_every or record_every < 1 \
            or record_every % n_sub:
        raise ValueError(f"record_every must be a positive multiple of control_dt / dt = "
                         f"{n_sub}; got {record_every!r}")
    if not runs:
        raise ValueError("no runs given")
    trains = []
    for r in runs:
        if not isinstance(r.controller, LoopController):
            raise TypeError(f"controller must be a gyro_env.runs.simulation.LoopController (or None: no "
                            f"gimbal torque); got {r.controller!r}")
        train = r.train
        if train is None:
            seed = r.seed
            if not isinstance(seed, np.random.Generator):
                check_seed("seed", seed)
            rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
            train = irregular_waves(r.hs, r.tp, rng, gamma=r.gamma, n_components=n_components,
                                    depth=r.plant.params.water_depth_m, ramp_s=ramp_s,
                                    resonance_hz=resonance_hz, spectrum=r.spectrum)
        trains.append(train)
    eng = Engine.for_runs([r.plant for r in runs], trains, dt=dt, n_sub=n_sub, hydro=hydro,
                          n_components=n_components, ramp_s=ramp_s)
    n_ctrl = int(round(duration_s / control_dt))
    kind = [CTRL_PD if r.controller.kind == "pd" else CTRL_ZERO for r in runs]
    rec, done = eng.run(n_ctrl, kind=kind, kp=[r.controller.kp for r in runs],
                        kd=[r.controller.kd for r in runs], record_every=record_every // n_sub)
    bad = np.flatnonzero(done < n_ctrl)
    if bad.size:
        raise FloatingPointError(f"run {int(bad[0])}: the state became non-finite at "
                                 f"t = {done[bad[0]] * control_dt:.2f} s")
    step = dt * record_every
    out = []
    for i, r in enumerate(runs):
        series = {name: rec[i, :, j].copy() for j, name in enumerate(RUN_SERIES)}
        meta = {"hs": r.hs, "tp": r.tp, "gamma": trains[i].gamma,
                "spectrum": trains[i].sea_spectrum().name,
                "seed": r.seed if isinstance(r.seed, (int, np.integer)) else None,
                "duration_s": duration_s, "dt": dt, "control_dt": control_dt,
                "ramp_s": ramp_s, "n_components": trains[i].omega.size,
                "submergence_m": r.plant.scenario.submergence_m, "cmg_model": r.plant.cmg.model,
                "cmg_mode": r.plant.cmg.mode, "controller": r.controller.kind}
        out.append(RunResult(np.arange(rec.shape[1]) * step, series, step, meta))
    return out


def run(plant: Plant, *, hs: float, tp: float, seed: int | np.random.Generator,
        duration_s: float = 10800.0, controller: LoopController | None = None,
        dt: float = DEFAULT_DT, control_dt: float | None = None, gamma: float | None = None,
        n_components: int = RUN_COMPONENTS, hydro: HydroConfig = HydroConfig(),
        ramp_s: float = RUN_RAMP_S, record_every: int = 1, train: WaveTrain | None = None,
        spectrum=None) -> RunResult:
    """Simulate one run in an irregular sea (JONSWAP with ``gamma``, or ``spectrum``: a
    :mod:`gyro_env.sea.spectra` name or object); returns the time series
    (:data:`gyro_env.engine.engine.RUN_SERIES`, every ``dt * record_every``).

    ``seed`` fixes the wave train (same seed, same train, bit for bit, whatever the plant or
    controller: runs with a shared seed see identical waves). The run starts at rest in
    equilibrium; the waves build up over ``ramp_s``. ``control_dt`` (default ``dt``) must be
    a multiple of ``dt``. One run of :func:`run_batch`.
    """
    controller = LoopController() if controller is None else controller
    return run_batch([RunSpec(plant, hs, tp, seed, controller, train, gamma, spectrum)],
                     duration_s=duration_s, dt=dt, control_dt=control_dt,
                     n_components=n_components, hydro=hydro, ramp_s=ramp_s,
                     record_every=record_every)[0]


def __getattr__(name: str):
    if name == "Controller":                 # the name before 0.3.0
        import warnings
        warnings.warn("gyro_env.runs.simulation.Controller is now LoopController (the name "
                      "Controller is the agents' controllers' base class)",
                      DeprecationWarning, stacklevel=2)
        return LoopController
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
