"""Whole runs of either model through one API: a plant (the 2-D :class:`~gyro_env.physics.dynamics.Plant`
or the 3-D :class:`~gyro_env.physics.plant3d.Plant3D`), a :class:`Sea`, a duration and a
controller inside the compiled loop.

    from gyro_env import make_plant
    from gyro_env.physics.plant3d import make_plant3d
    from gyro_env.runs.whole import Sea, run

    sea = Sea(hs=2.0, tp=6.5, seed=1)
    r2 = run(make_plant(submergence_m=15.0), sea, controller="pd")     # the 2-D pile
    r3 = run(make_plant3d(submergence_m=15.0), sea, controller="pd")   # the 3-D pile
    r2.mpm("wire_angle_deg"), r3.mpm("wire_angle_deg")                 # one vocabulary

The model is looked up from the plant's type (:data:`MODELS`), never branched on by the
caller. Both results give the series by the same names for the same quantities
(:data:`SERIES`: ``wire_angle_deg``, ``gripper_force_kN``, ``wire_tension_kN``,
``pile_angle_deg``, ``surface_elevation_m``, ...); the 3-D run adds its own
(``wire_inplane_deg``, ``wire_crossplane_deg``, ``yaw_deg``, the rings'). Two of the
shared names mean a magnitude in the 3-D run and a signed in-plane value in the 2-D one:
``wire_angle_deg`` (the wire's angle from the vertical, whichever way it leans) and
``gripper_force_kN`` (the gripper force's size); their MPMs compare (the largest
excursions), their time series differ in sign (the 3-D in-plane ones are
``wire_inplane_deg`` and ``gripper_x_kN``). The same seed gives the same wave train in both
models (the 3-D sea's directions come from a separate stream, so the long-crested 3-D sea
at heading 0 is the 2-D sea). The models keep their own time steps: the 2-D run records
every 0.05 s with the PD at every step, the 3-D run every control step of 0.1 s.

``controller``: ``None`` (no gimbal torque), ``"pd"`` (the thesis' PD tuned at the plant's
submergence; per ring for the 3-D pile) or the model's own form
(:class:`~gyro_env.runs.simulation.LoopController` for the 2-D pile, ``(K_p, K_d)`` or one
pair per ring for the 3-D one). ``duration_s`` defaults to 600 s for both models (the
older :func:`~gyro_env.runs.simulation.run` defaults to 3 hours, the thesis' record).
:func:`~gyro_env.runs.simulation.run_batch` and
:func:`~gyro_env.runs.simulation3d.run3d_batch` stay as the models' own entry points."""

from __future__ import annotations

from gyro_env.defaults import RUN_COMPONENTS, RUN_RAMP_S
from gyro_env.physics.dynamics import Plant
from gyro_env.physics.plant3d import Plant3D
from gyro_env.runs.simulation import LoopController, RunResult, RunSpec, run_batch as _run_batch_2d
from gyro_env.runs.simulation3d import Run3D, Sea, run3d_batch as _run_batch_3d

__all__ = ["Sea", "SERIES", "MODELS", "run", "run_batch"]

#: the shared series names -> the 3-D run's own name where it differs (the 2-D run uses the
#: shared names)
SERIES = {"wire_angle_deg": "wire_angle_deg", "gripper_force_kN": "gripper_force_kN",
          "wire_tension_kN": "tension_kN", "pile_angle_deg": "theta_deg",
          "surface_elevation_m": "surface_elevation_m", "gimbal_angle_deg": "gimbal1_deg",
          "gimbal_rate_rad_s": "gimbal1_rate"}


def _controller_2d(plant: Plant, controller) -> LoopController:
    if controller is None:
        return LoopController()
    if isinstance(controller, str) and controller == "pd":
        return LoopController.thesis_pd(plant.params, plant.scenario.submergence_m)
    if isinstance(controller, LoopController):
        return controller
    raise TypeError(f"controller for the 2-D pile: None, 'pd' or a LoopController; got "
                    f"{controller!r}")


def _controller_3d(plant: Plant3D, controller):
    if controller is None:
        return None
    if isinstance(controller, str) and controller == "pd":
        from gyro_env.control.linear import ring_pd_gains
        return ring_pd_gains(plant)
    if isinstance(controller, (str, LoopController)):
        raise TypeError(f"controller for the 3-D pile: None, 'pd' or finite (K_p, K_d) gains "
                        f"(one pair or one per ring, {plant.n_cmg}); got {controller!r}")
    return controller                   # the gains' numbers checked by the 3-D runs themselves


def _batch_2d(plants, seas, controllers, *, duration_s, n_components, ramp_s):
    for sea in seas:
        if sea.spreading_s is not None or sea.heading_deg != 0.0:
            raise ValueError("the 2-D pile sees a long-crested sea along its plane: heading_deg "
                             f"0 and spreading_s None; got {sea!r} (use the 3-D plant)")
    specs = [RunSpec(p, s.hs, s.tp, s.seed, _controller_2d(p, c), spectrum=s.spectrum)
             for p, s, c in zip(plants, seas, controllers)]
    return _run_batch_2d(specs, duration_s=duration_s, n_components=n_components, ramp_s=ramp_s)


def _batch_3d(plants, seas, controllers, *, duration_s, n_components, ramp_s):
    gains = [_controller_3d(p, c) for p, c in zip(plants, controllers)]
    return _run_batch_3d(list(plants), list(seas), duration_s=duration_s, pd_gains=gains,
                         n_components=n_components, ramp_s=ramp_s)


#: the plant's type -> the model's batch of whole runs
MODELS = {Plant: _batch_2d, Plant3D: _batch_3d}


def run_batch(plants: list, seas: list, *, controllers: list | None = None,
              duration_s: float = 600.0, n_components: int = RUN_COMPONENTS,
              ramp_s: float = RUN_RAMP_S) -> list[RunResult | Run3D]:
    """Whole runs, ``plants[i]`` in ``seas[i]`` under ``controllers[i]`` (default: no
    torque), the plants of either model mixed; the runs of each model go in compiled calls
    in parallel (the 3-D model's one per ring count). Results in the order given."""
    if len(seas) != len(plants) or (controllers is not None and len(controllers) != len(plants)):
        raise ValueError(f"one sea and one controller per plant: {len(plants)} plants, "
                         f"{len(seas)} seas, {'no' if controllers is None else len(controllers)} "
                         "controllers")
    if not plants:
        raise ValueError("no runs given")
    controllers = [None] * len(plants) if controllers is None else list(controllers)
    for sea in seas:
        if not isinstance(sea, Sea):
            raise TypeError(f"seas must be gyro_env.runs.whole.Sea; got {sea!r}")
    out = [None] * len(plants)
    for kind, batch in MODELS.items():
        idx = [i for i, p in enumerate(plants) if type(p) is kind]
        if idx:
            res = batch([plants[i] for i in idx], [seas[i] for i in idx],
                        [controllers[i] for i in idx], duration_s=duration_s,
                        n_components=n_components, ramp_s=ramp_s)
            for i, r in zip(idx, res):
                out[i] = r
    unknown = [type(p).__name__ for p, r in zip(plants, out) if r is None]
    if unknown:
        raise TypeError(f"plants must be a Plant (2-D) or a Plant3D (3-D); got {unknown}")
    return out


def run(plant, sea: Sea, *, controller=None, duration_s: float = 600.0,
        n_components: int = RUN_COMPONENTS, ramp_s: float = RUN_RAMP_S) -> RunResult | Run3D:
    """One whole run of either model (:func:`run_batch` of one)."""
    return run_batch([plant], [sea], controllers=[controller], duration_s=duration_s,
                     n_components=n_components, ramp_s=ramp_s)[0]
