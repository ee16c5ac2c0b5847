"""The CMG's power: the gimbal drive per sea state and the spin motor, with the ring's mass.

**Gimbal drive.** The drive's torque is what makes the gimbal move as it does -- the gimbal
equation (``docs/model.md``, Equations) solved for ``M_phi``::

    M_phi = I_xy phi'' - (I_xy - I_z) theta'^2 sin(phi) cos(phi) + H_s sin(phi) theta'

(at the rate limit the drive holds the rate against the gyroscopic reaction ``H_s theta'``:
that torque is the drive's too, and is most of it). :func:`drive_power` runs a controller in
sea states and evaluates it per control step (torque held over the step: ``phi''`` from the
step's change of rate, the rest at mid-step) from the engine's state; the power is
``P = M_phi * phi'``, positive when the drive does work, negative when it brakes. Reported:
the peak ``|P|``, its RMS and the mean of the positive part (a drive that cannot regenerate).

**Spin motor** (:func:`spin_power`): at constant spin the motor supplies the losses,

* windage (air at the housing's pressure): each face of the ring an annulus of the
  turbulent free disc, torque per face ``0.0365 rho w^2 (nu / w)^0.2 (r_o^4.6 - r_i^4.6)``
  -- von Karman's 1/7-power-law result for the free rotating disc, moment coefficient
  ``C_M = 0.146 Re^-1/5`` for both sides, ``M = C_M rho w^2 R^5 / 2`` (Schlichting,
  *Boundary-Layer Theory*, the rotating disc), applied to an annulus as the difference of
  two discs -- and the ring's outer and inner cylindrical surfaces with the skin friction
  of a rotating cylinder,
  ``1/sqrt(C_f) = -0.6 + 4.07 log10(Re sqrt(C_f))``, torque ``pi C_f rho w^2 r^4 L``
  (Theodorsen & Regier, NACA Report 793, 1944, as commonly quoted; the report itself was
  not checked here). Both are incompressible, low-speed laws: the thesis ring's rim runs at
  314 m/s, Mach 0.9 in air, where they are at best estimates. At atmospheric pressure the
  windage is hundreds of kW -- which is why flywheels of this rim speed run in a partial
  vacuum; the turbulent torques scale about as ``rho^0.8`` (``air_density``);
* bearings: SKF's simplified friction model ``M = 0.5 mu P d`` (SKF rolling bearings
  catalogue, "estimating the frictional moment"; ``mu`` 0.0018 for spherical roller
  bearings -- values as remembered, not checked against the catalogue here) with ``P`` the ring's weight on the
  thrust bearing plus, on two radial bearings ``span`` apart, the gyroscopic moment
  ``|H_s phi' sin(phi)|`` the ring puts through them (``2 |M| / span``), at its mean over
  the run; the bore ``d`` and the span are assumptions (:class:`SpinLossModel`), not data
  of the thesis;

and to spin up in ``spin_up_h`` hours the kinetic energy ``E = I_z w^2 / 2`` at constant
power (a constant-torque drive needs twice that at the end). The ring's rim stress
``sigma = rho_steel v_rim^2`` (a thin ring) is reported beside it: a spin-momentum scale
reached by spinning the same ring faster raises it with the square of the scale.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from gyro_env.defaults import ENV_MPM_SKIP_S

from gyro_env.params import SystemParams, check_number, cmg_ring

__all__ = ["SpinLossModel", "spin_power", "drive_power", "gimbal_power_series", "ring_of",
           "power_summary", "size_power"]


@dataclass(frozen=True)
class SpinLossModel:
    """Assumptions of the spin-motor model: air in the housing, the bearings, spin-up."""

    air_density: float = 1.2            # kg/m^3: air at 1 atm, 20 C (a vacuum housing: less)
    air_viscosity: float = 1.5e-5       # m^2/s, kinematic, at 1 atm
    bearing_mu: float = 0.0018          # SKF: spherical roller (thrust) bearings
    bearing_bore_m: float = 0.3         # assumption
    bearing_span_m: float = 0.8         # assumption: the two radial bearings' distance
    spin_up_h: float = 1.0              # the time to spin up, hours

    def __post_init__(self) -> None:
        for k, v in asdict(self).items():
            check_number(k, v, finite=True)


def _cylinder_cf(re: float) -> float:
    """Theodorsen & Regier's rotating-cylinder skin friction, by fixed-point iteration."""
    cf = 0.003
    for _ in range(60):
        cf = 1.0 / (-0.6 + 4.07 * math.log10(re * math.sqrt(cf))) ** 2
    return cf


def spin_power(ring: dict, spin_rad_s: float, mean_abs_moment_Nm: float = 0.0,
               model: SpinLossModel = SpinLossModel()) -> dict:
    """Losses and spin-up of a ring ``{"outer_radius_m", "inner_radius_m",
    "thickness_m", "mass_kg", "iz_kgm2"}`` spinning at ``spin_rad_s``; kW unless named."""
    w = check_number("spin_rad_s", spin_rad_s, finite=True)
    ro, ri, t = ring["outer_radius_m"], ring["inner_radius_m"], ring["thickness_m"]
    rho, nu = model.air_density, model.air_viscosity
    faces = 2 * 0.0365 * rho * w ** 2 * (nu / w) ** 0.2 * (ro ** 4.6 - ri ** 4.6)
    cyl = sum(math.pi * _cylinder_cf(w * r * r / nu) * rho * w ** 2 * r ** 4 * t
              for r in (ro, ri))
    load = ring["mass_kg"] * 9.81 + 2.0 * mean_abs_moment_Nm / model.bearing_span_m
    bearing = 0.5 * model.bearing_mu * load * model.bearing_bore_m
    energy = 0.5 * ring["iz_kgm2"] * w ** 2
    hold = (faces + cyl + bearing) * w
    v = w * ro
    return {"windage_kW": (faces + cyl) * w * 1e-3, "bearing_kW": bearing * w * 1e-3,
            "hold_kW": hold * 1e-3, "spin_up_kW": energy / (model.spin_up_h * 3600.0) * 1e-3,
            "energy_kWh": energy / 3.6e6, "rim_speed_m_s": v,
            "rim_stress_MPa": 7850.0 * v * v * 1e-6}


def ring_of(params: SystemParams, scale: float, how: str) -> tuple[dict, float]:
    """(ring dimensions and inertia, spin rad/s) for a spin-momentum ``scale``: ``how``
    ``"same_ring"`` -- the thesis ring spun ``scale`` times faster (what the simulator's
    sizing does) -- or ``"scaled_ring"`` -- at the thesis rpm, all dimensions x
    ``scale^(1/5)`` (:func:`gyro_env.agents.studies.workability.ring_for_scale`)."""
    f = 1.0 if how == "same_ring" else scale ** 0.2
    m, _, iz = cmg_ring(params)
    ring = {"outer_radius_m": params.cmg_outer_radius_m * f,
            "inner_radius_m": params.cmg_inner_radius_m * f,
            "thickness_m": params.cmg_thickness_m * f, "mass_kg": m * f ** 3,
            "iz_kgm2": iz * f ** 5}
    w = params.spin_rpm * 2 * math.pi / 60 * (scale if how == "same_ring" else 1.0)
    return ring, w


def gimbal_power_series(phi, phidot, thetadot, dt: float, ixy: float, iz: float,
                        hs: float) -> tuple[np.ndarray, np.ndarray]:
    """(drive torque N m, drive power W) per step from the state at the step ends (arrays
    of n+1 samples): the torque held over each step, the power at the step's mean rate."""
    phi, phidot, thetadot = (np.asarray(a, float) for a in (phi, phidot, thetadot))
    ph = 0.5 * (phi[1:] + phi[:-1])
    pr = 0.5 * (phidot[1:] + phidot[:-1])
    th = 0.5 * (thetadot[1:] + thetadot[:-1])
    acc = np.diff(phidot) / dt
    sp, cp = np.sin(ph), np.cos(ph)
    tau = ixy * acc - (ixy - iz) * th * th * sp * cp + hs * sp * th
    return tau, tau * pr


def drive_power(spec, sea_states, *, spin_momentum_scale: float = 1.0,
                duration_s: float = 1200.0, seed: int | None = None, skip_s: float = ENV_MPM_SKIP_S,
                submergence_m: float = 15.0) -> list[dict]:
    """The gimbal drive's power for controller ``spec`` (a
    :class:`gyro_env.agents.studies.evaluation.ControllerSpec`) in each sea state ``(hs, tp)`` (one
    vector env, one wave seed: the first held-out seed unless given); per sea state the
    peak |P|, RMS P and mean positive P (kW), the peak and RMS drive torque (kN m), the mean
    |moment| on the pile (kN m, for the spin bearings) and the time at the end stops.
    Steps that touch an end stop are left out of the drive's figures: there the stop, not
    the drive, stops the gimbal (inelastically), and the rate is zero after it."""
    from gyro_env.seeds import HELD_OUT_SEED_BASE
    from gyro_env.envs.vector import MonopileCMGVectorEnv

    from gyro_env.agents.episodes import _start_episodes
    from gyro_env.agents.studies.evaluation import _build
    check_number("duration_s", duration_s, finite=True)
    seed = HELD_OUT_SEED_BASE if seed is None else seed
    controller, kw, _ = _build(spec, {"spin_momentum_scale": spin_momentum_scale})
    n = len(sea_states)
    venv = MonopileCMGVectorEnv(n, episode_s=duration_s, **kw)
    steps = venv.cfg.max_steps                       # episode_s over the env's control step
    opts = {"hs": [float(h) for h, _ in sea_states], "tp": [float(t) for _, t in sea_states],
            "wave_seed": [seed] * n, "submergence_m": submergence_m}
    obs, info = venv.reset(seed=0, options=opts)
    _start_episodes(controller, info)
    eng = venv.engine
    rec = np.zeros((steps + 1, n, 3))
    mom = np.zeros((steps + 1, n))
    stop = np.zeros((steps + 1, n), bool)
    rec[0] = eng.state[:, [3, 7, 6]]                   # phi, phidot, thetadot
    stop[0] = np.asarray(info["at_end_stop"], bool)
    length = np.full(n, steps)
    alive = np.ones(n, bool)
    state, start = None, np.ones(n, bool)
    try:
        for j in range(steps):
            action, state = controller.predict(obs, state=state, episode_start=start)
            start = np.zeros(n, bool)
            obs, _, te, tr, info = venv.step(action)
            done = alive & (te | tr)
            # a sub-env that ended is autoreset at its next step: its record stops here
            rec[j + 1] = np.where(alive[:, None], eng.state[:, [3, 7, 6]], rec[j])
            mom[j + 1] = np.where(alive, info["cmg_moment_kNm"], 0.0)
            stop[j + 1] = np.where(alive, np.asarray(info["at_end_stop"], bool), False)
            length[done & (length == steps)] = j + 1
            alive &= ~done
            if not alive.any():
                break
    finally:
        venv.close()
    p = eng.cfg.params
    _, ixy, iz = cmg_ring(p)
    hs = p.spin_momentum
    dt = eng.cfg.control_dt
    k0 = int(round(skip_s / dt))
    out = []
    for i in range(n):
        m = int(length[i])
        tau, pw = gimbal_power_series(rec[:m + 1, i, 0], rec[:m + 1, i, 1], rec[:m + 1, i, 2],
                                      dt, ixy, iz, hs)
        free = ~(stop[:m, i] | stop[1:m + 1, i])
        if kw.get("cmg_mode") in ("locked", "passive"):     # no drive: nothing to power
            tau, pw = np.zeros_like(tau), np.zeros_like(pw)
        tau, pw, free = tau[k0:], pw[k0:], free[k0:]
        tf, pf = (tau[free], pw[free]) if free.any() else (np.zeros(1), np.zeros(1))
        out.append({"hs_m": float(sea_states[i][0]), "tp_s": float(sea_states[i][1]),
                    "peak_kW": float(np.max(np.abs(pf)) * 1e-3),
                    "rms_kW": float(np.sqrt(np.mean(pf ** 2)) * 1e-3),
                    "mean_positive_kW": float(np.mean(np.maximum(pf, 0.0)) * 1e-3),
                    "peak_torque_kNm": float(np.max(np.abs(tf)) * 1e-3),
                    "rms_torque_kNm": float(np.sqrt(np.mean(tf ** 2)) * 1e-3),
                    "mean_abs_moment_kNm": float(np.mean(np.abs(mom[k0 + 1:m + 1, i]))),
                    "time_at_end_stop": float(1.0 - free.mean()) if free.size else 0.0,
                    "length_s": m * dt, "terminated": bool(m < steps)})
    return out


def power_summary(rows: list[dict]) -> dict:
    """Over the sea states of :func:`drive_power`: the largest peak and RMS power, torque
    and mean |moment| (the worst sea state for each)."""
    if not rows:
        return {}
    keys = ("peak_kW", "rms_kW", "mean_positive_kW", "peak_torque_kNm", "rms_torque_kNm",
            "mean_abs_moment_kNm", "time_at_end_stop")
    return {k: float(max(r[k] for r in rows)) for k in keys}


def size_power(params: SystemParams | None, scale: float, mean_abs_moment_kNm: float,
               model: SpinLossModel = SpinLossModel()) -> dict:
    """Spin-motor power and ring mass for a spin-momentum ``scale``, for both ways of
    getting it (:func:`ring_of`): ``same_ring`` (the simulator's: the thesis ring faster)
    and ``scaled_ring`` (a similar ring at the thesis rpm); bearing load from the mean
    |moment| on the pile (kN m)."""
    p = params or SystemParams()
    out = {"scale": float(scale)}
    for how in ("same_ring", "scaled_ring"):
        ring, w = ring_of(p, scale, how)
        sp = spin_power(ring, w, mean_abs_moment_kNm * 1e3, model)
        out[how] = {"mass_t": ring["mass_kg"] * 1e-3, "rpm": w * 60 / (2 * math.pi),
                    "outer_radius_m": ring["outer_radius_m"], **sp}
    out["model"] = asdict(model)
    return out
