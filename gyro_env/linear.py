"""Linear analysis at equilibrium: state space, natural frequencies, Bode data, PD tuning.

The analytic linearization of :mod:`gyro_env.dynamics` about ``x = 0, theta = 0, phi = pi/2``
and the equilibrium ``z`` (thesis 3.123-3.141, with the buoyancy and gravity-lever terms of
our potential). States ``(x, z, theta, phi, xdot, zdot, thetadot, phidot)``; inputs
``(F_x, F_z, M_theta, M_phi)``; outputs the full state.

PD tuning follows the thesis' loop shaping (section 2.2.5, SPEC §4): with ``G`` the plant
``M_phi -> phi`` at the crossover ``f_c``, ``K_t = 1/|G(f_c)|``, ``K_p = K_t/3``,
``K_d = K_p/omega_d``, ``omega_d = 2 pi f_c/3``; the integral action is left out (``K_i = 0``),
as the thesis found it redundant. The PD feeds back the gimbal state only:
``M_phi = K_p (pi/2 - phi) - K_d phidot``.
"""

from __future__ import annotations

import math

import control
import numpy as np

from .dynamics import (CMGConfig, Plant, STATE_NAMES, make_plant, P_A, P_E, P_G, P_HS,
                       P_IXY, P_KB, P_MODE, MODE_LOCKED)
from .params import SystemParams

__all__ = ["linear_model", "linear_model_of", "stiffness_matrix", "natural_frequencies",
           "bode", "tune_pd", "closed_loop_pd", "numerical_jacobian", "INPUT_NAMES"]

INPUT_NAMES = ("F_x", "F_z", "M_theta", "M_phi")


def stiffness_matrix(plant: Plant) -> np.ndarray:
    """The 3x3 stiffness in ``(x, z, theta)`` at equilibrium (thesis 3.42-3.50 plus buoyancy)."""
    s, p = plant.scenario, plant.params
    v = plant.vector
    lw = s.wire_length_m + s.static_stretch_m
    t0 = s.static_tension_N
    lcg = s.cg_from_top_m
    kg = p.gripper_stiffness
    arm = p.gripper_depth_below_tip_m + s.z_eq          # D_g + z_eq (negative: gripper above cg)
    d0 = s.submergence_m if p.water else 0.0           # depth of the pile bottom
    kb = v[P_KB]
    k11 = kg + t0 / lw
    k13 = kg * arm - lcg * t0 / lw
    k22 = p.wire_stiffness + (kb if d0 > 0 else 0.0)
    k33 = (kg * arm ** 2 + lcg * t0 * (lw + lcg) / lw
           - s.m_z * v[P_G] * v[P_E]
           + (kb * d0 * (0.5 * d0 - v[P_A]) if d0 > 0 else 0.0))
    return np.array([[k11, 0.0, k13], [0.0, k22, 0.0], [k13, 0.0, k33]])


def _matrices(plant: Plant) -> tuple[np.ndarray, np.ndarray]:
    s = plant.scenario
    v = plant.vector
    locked = v[P_MODE] == MODE_LOCKED
    ixy, hs = v[P_IXY], (0.0 if locked else v[P_HS])
    m = np.array([s.m_x, s.m_z, s.inertia + ixy, ixy])
    k = np.zeros((4, 4))
    k[:3, :3] = stiffness_matrix(plant)
    d = np.zeros((4, 4))
    d[2, 3], d[3, 2] = -hs, hs                           # gyroscopic coupling (thesis 3.126)
    minv = np.zeros(4)
    minv[:3] = 1.0 / m[:3]
    if not locked and ixy > 0:
        minv[3] = 1.0 / ixy
    a = np.zeros((8, 8))
    a[:4, 4:] = np.eye(4)
    a[4:, :4] = -minv[:, None] * k
    a[4:, 4:] = -minv[:, None] * d
    b = np.zeros((8, 4))
    b[4:, :] = np.diag(minv)
    return a, b


def linear_model_of(plant: Plant) -> control.StateSpace:
    """The analytic linear model of a :class:`~gyro_env.dynamics.Plant` at equilibrium."""
    a, b = _matrices(plant)
    return control.ss(a, b, np.eye(8), np.zeros((8, 4)), inputs=list(INPUT_NAMES),
                      outputs=list(STATE_NAMES), states=list(STATE_NAMES))


def _plant(params: SystemParams | None, submergence_m, wire_length_m, mode: str | None,
           cmg_model: str = "linear") -> Plant:
    params = params or SystemParams()
    if mode is None:
        mode = "active" if params.cmg and params.spin_rpm > 0 else "locked"
    return make_plant(params, submergence_m=submergence_m, wire_length_m=wire_length_m,
                      cmg=CMGConfig(model=cmg_model, mode=mode, rate_limit=math.inf,
                                    end_stop_deg=math.inf))


def linear_model(params: SystemParams | None = None, *, submergence_m: float | None = None,
                 wire_length_m: float | None = None, mode: str | None = None
                 ) -> control.StateSpace:
    """Linear state-space model at equilibrium for a scenario.

    ``mode`` is ``"locked"`` (CMG not spinning, gimbal fixed) or ``"active"``/``"passive"``
    (spinning; the same linear plant, with ``M_phi`` as the control input). By default the
    CMG spins when ``params.cmg`` and ``params.spin_rpm > 0``.
    """
    return linear_model_of(_plant(params, submergence_m, wire_length_m, mode))


def natural_frequencies(params: SystemParams | None = None, *,
                        submergence_m: float | None = None,
                        wire_length_m: float | None = None, mode: str | None = None
                        ) -> np.ndarray:
    """Undamped natural frequencies in Hz, ascending, zero (rigid-body) modes left out."""
    a, _ = _matrices(_plant(params, submergence_m, wire_length_m, mode))
    lam = np.linalg.eigvals(a)
    w = np.abs(lam.imag[lam.imag > 0])
    scale = max(np.abs(lam).max(), 1.0)
    w = w[w > 1e-9 * scale]
    return np.sort(w) / (2.0 * math.pi)


def bode(sys: control.StateSpace, inp: str, out: str, freqs_hz: np.ndarray
         ) -> tuple[np.ndarray, np.ndarray]:
    """Magnitude (dB) and phase (deg) of one input/output channel at ``freqs_hz``."""
    i, o = INPUT_NAMES.index(inp), STATE_NAMES.index(out)
    g = control.ss(sys.A, sys.B[:, [i]], sys.C[[o], :], sys.D[[o], [i]])
    resp = g.frequency_response(2.0 * math.pi * np.asarray(freqs_hz))
    h = np.asarray(resp.complex).reshape(-1)
    return 20.0 * np.log10(np.abs(h)), np.degrees(np.unwrap(np.angle(h)))


def tune_pd(params: SystemParams | None = None, *, submergence_m: float = 15.0,
            crossover_hz: float = 0.3) -> dict:
    """The thesis' loop-shaping PD for the gimbal (SPEC §4).

    Returns a dict with ``kp`` (N m/rad), ``kd`` (N m s/rad), ``ki`` (0, as in the thesis),
    ``plant_gain_db`` (``|M_phi -> phi|`` at the crossover), ``phase_margin_deg``,
    ``gain_margin_db`` (``inf`` when the phase never crosses -180 deg), the crossover
    frequencies python-control finds, and ``crossover_hz``.
    """
    if not (isinstance(crossover_hz, (int, float)) and crossover_hz > 0
            and math.isfinite(crossover_hz)):
        raise ValueError(f"crossover_hz must be a positive number; got {crossover_hz!r}")
    params = params or SystemParams()
    if not params.cmg or params.spin_rpm <= 0:
        raise ValueError("tune_pd needs a spinning CMG (params.cmg and spin_rpm > 0)")
    sys = linear_model(params, submergence_m=submergence_m, mode="active")
    g = control.ss(sys.A, sys.B[:, [3]], sys.C[[3], :], 0.0)
    wc = 2.0 * math.pi * crossover_hz
    gc = complex(np.asarray(g(1j * wc)).reshape(-1)[0])
    kt = 1.0 / abs(gc)
    kp = kt / 3.0
    wd = wc / 3.0
    kd = kp / wd
    pd = control.tf([kd, kp], [1.0])
    loop = control.series(pd, control.ss2tf(g))
    gm, pm, wcg, wcp = control.margin(loop)
    return {
        "kp": kp, "kd": kd, "ki": 0.0, "kt": kt,
        "plant_gain_db": 20.0 * math.log10(abs(gc)),
        "plant_phase_deg": math.degrees(math.atan2(gc.imag, gc.real)),
        "phase_margin_deg": float(pm),
        "gain_margin_db": float(20.0 * math.log10(gm)) if np.isfinite(gm) and gm > 0
        else math.inf,
        "gain_crossover_hz": float(wcp) / (2 * math.pi) if np.isfinite(wcp) else math.nan,
        "phase_crossover_hz": float(wcg) / (2 * math.pi) if np.isfinite(wcg) else math.nan,
        "crossover_hz": float(crossover_hz), "submergence_m": float(submergence_m),
        "omega_d": wd,
    }


def closed_loop_pd(sys: control.StateSpace, kp: float, kd: float) -> control.StateSpace:
    """The linear model with the gimbal PD ``M_phi = -kp (phi - pi/2) - kd phidot`` closed.

    The ``M_phi`` input stays as an additive torque on top of the controller's.
    """
    k = np.zeros((1, 8))
    k[0, STATE_NAMES.index("phi")] = kp
    k[0, STATE_NAMES.index("phidot")] = kd
    a = sys.A - sys.B[:, [3]] @ k
    return control.ss(a, sys.B, sys.C, sys.D, inputs=list(INPUT_NAMES),
                      outputs=list(STATE_NAMES), states=list(STATE_NAMES))


def numerical_jacobian(plant: Plant, state: np.ndarray | None = None, *, rel_step: float = 1e-6
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Central-difference ``A`` and ``B`` of the compiled nonlinear right-hand side."""
    from .dynamics import equilibrium_state, rhs
    x0 = equilibrium_state(plant) if state is None else np.asarray(state, float)
    p = plant.vector
    out_p, out_m = np.empty(8), np.empty(8)
    scales = np.array([1.0, 1.0, 0.01, 0.01, 0.1, 0.1, 0.01, 0.01])
    a = np.zeros((8, 8))
    for j in range(8):
        h = rel_step * scales[j] * 100
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        rhs(xp, p, 0.0, 0.0, 0.0, 0.0, out_p)
        rhs(xm, p, 0.0, 0.0, 0.0, 0.0, out_m)
        a[:, j] = (out_p - out_m) / (2 * h)
    b = np.zeros((8, 4))
    u_scale = np.array([1e5, 1e5, 1e6, 1e3])
    for j in range(4):
        u = np.zeros(4)
        u[j] = u_scale[j] * 1e-3
        rhs(x0, p, u[0], u[1], u[2], u[3], out_p)
        rhs(x0, p, -u[0], -u[1], -u[2], -u[3], out_m)
        b[:, j] = (out_p - out_m) / (2 * u[j])
    return a, b
