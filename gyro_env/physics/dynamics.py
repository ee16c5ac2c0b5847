"""Nonlinear equations of motion of the monopile--wire--gripper--CMG system (``docs/model.md``: Equations; The CMG).

State ``s = (x, z, theta, phi, xdot, zdot, thetadot, phidot)``: the reference point (centre
of the horizontal mass, thesis 3.130) in m, the pile tilt and the gimbal (nutation) angle in
rad (equilibrium ``phi = pi/2``), and their rates.

Lagrangian (``docs/model.md``, Equations, with ``H_s = I_z psi_dot0``)::

    T = 1/2 m_x xdot^2 + 1/2 m_z zdot^2 + 1/2 I thetadot^2
        + 1/2 I_xy (phidot^2 + thetadot^2 sin^2 phi) + 1/2 I_z (psi_dot0 + thetadot cos phi)^2
    V = m_z g (z + e cos theta) + 1/2 k_wire max(L_e, 0)^2 + 1/2 k_gripper G_x^2 + V_buoy

* ``L_e = |H| - L0`` with the hook ``H = (x - L_cg sin theta, z + L_cg cos theta)``: the wire
  is tension-only (it goes slack, as OrcaFlex's tether does).
* ``G_x = x + (D_g + z) tan theta``: the gripper holds the pile axis horizontally.
* Moving supports (a floating vessel, :mod:`gyro_env.physics.floating`): with the crane tip
  displaced by ``(c_x(t), c_z(t))`` and the gripper point by ``(g_x(t), g_z(t))``, the same
  Lagrangian with time-dependent support positions, ``H = (x - L_cg sin theta - c_x, z +
  L_cg cos theta - c_z)`` and ``G_x = x - g_x + (D_g + z - g_z) tan theta`` (the axis where
  it crosses the gripper's height); ``T`` is unchanged (the pile's coordinates are
  absolute) and the supports' power is ``dV/dt`` at fixed coordinates
  (:func:`gyro_env.physics.floating.support_power`). Zero displacements are the still
  supports, bit for bit.
* ``e``: height of the centre of gravity of the steel and the CMG above the reference point
  (``SystemParams.gravity_lever="steel_cg"``, the default: the physical lever); the thesis'
  MATLAB model puts gravity at the reference point, ``e = 0``
  (``gravity_lever="reference_point"``).
* ``V_buoy = rho g A_steel d^2 / (2 cos theta)``, ``d`` the depth of the pile bottom: the
  potential of the buoyancy of the submerged steel, acting at its centre (its derivative is
  the upward force ``rho g A_steel L_sub`` at the centre of the submerged steel).

CMG models (``cmg_model``):

* ``"nonlinear"`` -- the full Lagrangian above; moment on the pile ``~ H_s sin(phi) phidot``.
* ``"linear"`` -- the thesis' own CMG (eq. 3.148 corrected): ``I_xy phiddot = M_phi - H_s
  thetadot``; moment on the pile ``H_s phidot`` (pitch inertia ``I + I_xy``).

CMG modes: ``"locked"`` (on the pile, gimbal fixed at pi/2 and not spinning), ``"passive"``
(spinning, no gimbal torque), ``"active"`` (gimbal torque ``M_phi`` from a controller).

Limits, all enforced so that they are never exceeded:

* rate limit: the gimbal drive saturates at ``|phidot| = rate_limit`` (default 0.3 rad/s);
  at the limit the drive holds the rate against any torque pushing it further.
* end stops: ``|phi - pi/2| <= end_stop`` (default 60 deg, where ``sin phi`` and so the
  moment per unit rate has fallen to 1/2); the gimbal stops dead at a stop (inelastic).
* moment cap: ``|moment on the pile| <= moment_cap`` (thesis "active limited": 1158 kNm).
  For the linear CMG the output moment is clipped (as the thesis did); for the nonlinear CMG
  the cap acts through the rate, ``|phidot| <= cap / (H_s |sin phi|)``, so that the
  gyroscopic coupling stays conservative.
* gimbal torque limit ``torque_limit`` (N m) on the commanded torque.

Integration: fixed-step RK4 (default 0.05 s) with the gimbal torque and external loads held
over the step, compiled with numba (no ``fastmath``: seeds must reproduce bit for bit).
The limits are applied inside each stage and by a projection after each step.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from gyro_env.defaults import DT_S
from gyro_env._util.jit import njit

from gyro_env.physics.hydro import morison_loads
from gyro_env.params import (Scenario, SystemParams, check_choice, check_fields, check_number, optional,
    scenario)

__all__ = [
    "CMGConfig", "Plant", "make_plant", "rhs", "rk4_step", "simulate", "equilibrium_state",
    "potential_energy", "kinetic_energy", "total_energy", "outputs", "pd_torque",
    "moment_tracking_torque", "DEFAULT_DT", "N_SUPPORTS",
    "DEFAULT_END_STOP_DEG", "CMG_MODELS", "CMG_MODES", "STATE_NAMES",
]

DEFAULT_DT = DT_S                       #: gyro_env.defaults
DEFAULT_END_STOP_DEG = 60.0
CMG_MODELS = ("nonlinear", "linear")
CMG_MODES = ("locked", "passive", "active")
STATE_NAMES = ("x", "z", "theta", "phi", "xdot", "zdot", "thetadot", "phidot")
HALF_PI = 0.5 * math.pi

# indices into the plant vector handed to the compiled code
P_MX, P_MZ, P_I, P_IXY, P_IZ, P_HS, P_LCG, P_L0, P_KW, P_KG, P_DG, P_G, P_KB, P_C, \
    P_A, P_E, P_MODEL, P_MODE, P_RATE, P_STOP, P_CAP, P_TMAX, P_L0DOT, \
    P_TIP_X, P_TIP_Z, P_GRIP_X, P_GRIP_Z = range(27)
N_P = 27      # P_L0DOT: the winch's pay-out rate dL0/dt (m/s) over a step; 0 but in lowering
#: the supports' displacements from their still positions (m, in the wave plane): the crane
#: tip's and the gripper point's, written at each RK4 stage time by :func:`rk4_into` from a
#: table of support rows (a floating vessel, :mod:`gyro_env.physics.floating`); zero on a
#: jack-up, where ``x - 0.0`` leaves every expression as it was, bit for bit
P_SUPPORTS = P_TIP_X
N_SUPPORTS = 4
MODEL_LINEAR, MODEL_NONLINEAR = 0.0, 1.0
MODE_LOCKED, MODE_PASSIVE, MODE_ACTIVE = 0.0, 1.0, 2.0


@dataclass(frozen=True)
class CMGConfig:
    """How the CMG is modelled and limited.

    Args:
        model: ``"nonlinear"`` (physical CMG, default) or ``"linear"`` (the thesis' CMG).
        mode: ``"locked"``, ``"passive"`` or ``"active"``.
        rate_limit: gimbal rate limit in rad/s; ``None`` takes ``SystemParams.nutation_rate_limit``,
            ``math.inf`` removes it (the thesis' unlimited systems).
        end_stop_deg: gimbal travel either side of pi/2 in degrees (``math.inf``: none).
        moment_cap_Nm: cap on the CMG moment on the pile, N m (``math.inf``: none).
        torque_limit_Nm: limit of the commanded gimbal torque, N m (``math.inf``: none).
    """

    model: str = "nonlinear"
    mode: str = "active"
    rate_limit: float | None = None
    end_stop_deg: float = DEFAULT_END_STOP_DEG
    moment_cap_Nm: float = math.inf
    torque_limit_Nm: float = math.inf

    def __post_init__(self) -> None:
        check_fields(self, _CMG_CHECKS)

    @classmethod
    def thesis(cls, mode: str, *, capped: bool = False, params: SystemParams | None = None
               ) -> "CMGConfig":
        """One of the thesis' four systems: linear CMG, no rate limit, no end stops."""
        cap = (params or SystemParams()).cmg_max_moment_Nm if capped else math.inf
        return cls(model="linear", mode=mode, rate_limit=math.inf, end_stop_deg=math.inf,
                   moment_cap_Nm=cap)


def _end_stop(name: str, value) -> float:
    """Gimbal travel either side of pi/2: (0, 180] deg, or ``math.inf`` (no end stops)."""
    v = check_number(name, value, what=" (deg, at most 180; math.inf: no end stops)")
    if math.isfinite(v) and v > 180.0:
        raise ValueError(f"{name} must be in (0, 180] deg or math.inf; got {value!r}")
    return v


def _limit(what: str):
    return functools.partial(check_number, what=f" ({what}; math.inf: none)")


_CMG_CHECKS = {"model": functools.partial(check_choice, choices=CMG_MODELS),
               "mode": functools.partial(check_choice, choices=CMG_MODES),
               "rate_limit": optional(_limit("rad/s; None: params.nutation_rate_limit")),
               "end_stop_deg": _end_stop, "moment_cap_Nm": _limit("N m"),
               "torque_limit_Nm": _limit("N m")}


@dataclass(frozen=True)
class Plant:
    """A scenario plus a CMG configuration: everything the compiled dynamics needs."""

    scenario: Scenario
    cmg: CMGConfig

    @property
    def params(self) -> SystemParams:
        return self.scenario.params

    @property
    def rate_limit(self) -> float:
        r = self.cmg.rate_limit
        return self.params.nutation_rate_limit if r is None else float(r)

    @property
    def vector(self) -> np.ndarray:
        """The float64 plant vector for the compiled functions (cached)."""
        v = self.__dict__.get("_vector")
        if v is None:
            v = _plant_vector(self)
            object.__setattr__(self, "_vector", v)
        return v

    def __getstate__(self):
        d = dict(self.__dict__)
        d.pop("_vector", None)
        return d

    def __setstate__(self, d):
        for k, v in d.items():
            object.__setattr__(self, k, v)


def make_plant(params: SystemParams | None = None, *, submergence_m: float | None = None,
               wire_length_m: float | None = None, cmg: CMGConfig | None = None,
               **cmg_kwargs) -> Plant:
    """Build a :class:`Plant` from parameters, a scenario and CMG settings.

    ``cmg_kwargs`` (``model``, ``mode``, ``rate_limit``, ...) build a :class:`CMGConfig` when
    ``cmg`` is not given.
    """
    params = params or SystemParams()
    if cmg is None:
        cmg = CMGConfig(**cmg_kwargs)
    elif cmg_kwargs:
        raise ValueError("give either cmg or CMG keyword arguments, not both")
    scn = scenario(params, submergence_m=submergence_m, wire_length_m=wire_length_m)
    return Plant(scn, cmg)


def _plant_vector(plant: Plant) -> np.ndarray:
    s, p, c = plant.scenario, plant.params, plant.cmg
    v = np.zeros(N_P)
    v[P_MX], v[P_MZ], v[P_I] = s.m_x, s.m_z, s.inertia
    v[P_IXY], v[P_IZ] = p.cmg_inertia_xy_kgm2, p.cmg_inertia_z_kgm2
    spinning = p.cmg and c.mode != "locked"
    v[P_HS] = p.spin_momentum if spinning else 0.0
    v[P_LCG], v[P_L0] = s.cg_from_top_m, s.wire_length_m
    v[P_KW], v[P_KG] = p.wire_stiffness, p.gripper_stiffness
    v[P_DG], v[P_G] = p.gripper_depth_below_tip_m, p.gravity
    v[P_KB] = p.pile_area_m2 * p.water_density * p.gravity if p.water else 0.0
    v[P_C] = p.crane_height_m
    v[P_A] = p.pile_length_m - s.cg_from_top_m
    if p.gravity_lever == "steel_cg":
        steel_cg = (p.pile_mass_kg * p.pile_length_m / 2.0) / s.m_z   # CMG at the top (0)
        v[P_E] = s.cg_from_top_m - steel_cg
    v[P_MODEL] = MODEL_NONLINEAR if c.model == "nonlinear" else MODEL_LINEAR
    v[P_MODE] = {"locked": MODE_LOCKED, "passive": MODE_PASSIVE, "active": MODE_ACTIVE}[c.mode]
    if not p.cmg:
        v[P_MODE] = MODE_LOCKED
    v[P_RATE] = plant.rate_limit
    v[P_STOP] = math.radians(c.end_stop_deg) if math.isfinite(c.end_stop_deg) else math.inf
    v[P_CAP] = c.moment_cap_Nm
    v[P_TMAX] = c.torque_limit_Nm
    return v


# ----------------------------------------------------------------------------------------
# compiled physics
# ----------------------------------------------------------------------------------------

@njit(cache=True)
def potential_gradient(x, z, th, p):
    """``(dV/dx, dV/dz, dV/dtheta)``."""
    st, ct = math.sin(th), math.cos(th)
    lcg = p[P_LCG]
    hx = x - lcg * st - p[P_TIP_X]                      # the hook from the crane tip
    hz = z + lcg * ct - p[P_TIP_Z]
    lw = math.sqrt(hx * hx + hz * hz)
    le = lw - p[P_L0]
    ten = p[P_KW] * le if le > 0.0 else 0.0            # tension-only wire
    f = ten / lw
    dvx = f * hx
    dvz = f * hz
    dvt = -f * lcg * (hx * ct + hz * st)
    tt = st / ct
    arm = p[P_DG] + z - p[P_GRIP_Z]                     # the axis at the gripper's height
    fg = p[P_KG] * (x - p[P_GRIP_X] + arm * tt)         # gripper force
    dvx += fg
    dvz += fg * tt
    dvt += fg * arm / (ct * ct)
    dvz += p[P_MZ] * p[P_G]
    dvt -= p[P_MZ] * p[P_G] * p[P_E] * st
    kb = p[P_KB]
    if kb > 0.0:
        d = -p[P_C] - z + p[P_A] * ct                    # depth of the pile bottom
        if d > 0.0:
            dvz -= kb * d / ct
            dvt += kb * (-d * p[P_A] * st / ct + 0.5 * d * d * st / (ct * ct))
    return dvx, dvz, dvt


@njit(cache=True)
def potential_energy(s, p):
    """Total potential energy ``V`` in J (gravity, wire, gripper, buoyancy)."""
    x, z, th = s[0], s[1], s[2]
    st, ct = math.sin(th), math.cos(th)
    lcg = p[P_LCG]
    hx = x - lcg * st - p[P_TIP_X]
    hz = z + lcg * ct - p[P_TIP_Z]
    le = math.sqrt(hx * hx + hz * hz) - p[P_L0]
    v = p[P_MZ] * p[P_G] * (z + p[P_E] * ct)
    if le > 0.0:
        v += 0.5 * p[P_KW] * le * le
    gx = x - p[P_GRIP_X] + (p[P_DG] + z - p[P_GRIP_Z]) * st / ct
    v += 0.5 * p[P_KG] * gx * gx
    if p[P_KB] > 0.0:
        d = -p[P_C] - z + p[P_A] * ct
        if d > 0.0:
            v += 0.5 * p[P_KB] * d * d / ct
    return v


@njit(cache=True)
def pitch_inertia(phi, p):
    """``M_theta_theta``: pitch inertia including the ring in its current orientation."""
    if p[P_MODEL] == MODEL_LINEAR or p[P_MODE] == MODE_LOCKED:
        return p[P_I] + p[P_IXY]
    sp, cp = math.sin(phi), math.cos(phi)
    return p[P_I] + p[P_IXY] * sp * sp + p[P_IZ] * cp * cp


@njit(cache=True)
def kinetic_energy(s, p):
    """The quadratic part of ``T`` in J (the conserved energy is this plus ``V``)."""
    return 0.5 * (p[P_MX] * s[4] * s[4] + p[P_MZ] * s[5] * s[5]
                  + pitch_inertia(s[3], p) * s[6] * s[6] + p[P_IXY] * s[7] * s[7])


@njit(cache=True)
def total_energy(s, p):
    return kinetic_energy(s, p) + potential_energy(s, p)


@njit(cache=True)
def effective_rate_limit(phi, p):
    """Gimbal rate bound: the drive's limit, tightened by a moment cap (nonlinear CMG)."""
    r = p[P_RATE]
    cap = p[P_CAP]
    if p[P_MODEL] == MODEL_NONLINEAR and cap < math.inf and p[P_HS] > 0.0:
        sp = abs(math.sin(phi))
        if sp * r * p[P_HS] > cap:
            r = cap / (p[P_HS] * sp)
    return r


@njit(cache=True)
def cmg_moment(phi, phid, p):
    """Moment the CMG puts on the pile, N m (positive: increases theta)."""
    hs = p[P_HS]
    if p[P_MODE] == MODE_LOCKED or hs == 0.0:
        return 0.0
    if p[P_MODEL] == MODEL_LINEAR:
        m = hs * phid
        cap = p[P_CAP]
        if m > cap:
            m = cap
        elif m < -cap:
            m = -cap
        return m
    return hs * math.sin(phi) * phid


@njit(cache=True)
def applied_torque(m_phi, p):
    """Commanded gimbal torque after the mode (passive: 0) and the torque limit."""
    if p[P_MODE] != MODE_ACTIVE:
        return 0.0
    t = p[P_TMAX]
    if m_phi > t:
        return t
    if m_phi < -t:
        return -t
    return m_phi


@njit(cache=True)
def rhs(s, p, qx, qz, qth, m_phi, out):
    """Write ``ds/dt`` into ``out`` for external generalized forces and gimbal torque."""
    x, z, th, phi = s[0], s[1], s[2], s[3]
    xd, zd, thd, phid = s[4], s[5], s[6], s[7]
    dvx, dvz, dvt = potential_gradient(x, z, th, p)
    out[0] = xd
    out[1] = zd
    out[2] = thd
    out[4] = (qx - dvx) / p[P_MX]
    out[5] = (qz - dvz) / p[P_MZ]
    if p[P_MODE] == MODE_LOCKED:
        out[3] = 0.0
        out[6] = (qth - dvt) / (p[P_I] + p[P_IXY])
        out[7] = 0.0
        return
    out[3] = phid
    hs, ixy, iz = p[P_HS], p[P_IXY], p[P_IZ]
    tq = applied_torque(m_phi, p)
    if p[P_MODEL] == MODEL_LINEAR:
        out[6] = (qth - dvt + cmg_moment(phi, phid, p)) / (p[P_I] + ixy)
        acc = (tq - hs * thd) / ixy
    else:
        sp, cp = math.sin(phi), math.cos(phi)
        mtt = p[P_I] + ixy * sp * sp + iz * cp * cp
        out[6] = (qth - dvt - 2.0 * (ixy - iz) * sp * cp * phid * thd + hs * sp * phid) / mtt
        acc = (tq + (ixy - iz) * thd * thd * sp * cp - hs * thd * sp) / ixy
    # the drive holds the rate at its limit; an end stop holds the gimbal
    r = effective_rate_limit(phi, p)
    if (phid >= r and acc > 0.0) or (phid <= -r and acc < 0.0):
        acc = 0.0
    if pushes_past_stop(phi - HALF_PI, phid, acc, p[P_STOP]):
        acc = 0.0
    out[7] = acc


#: how close to an end stop (rad) the gimbal counts as at it: the projection puts it at
#: ``HALF_PI + stop`` exactly, but ``phi - HALF_PI`` then rounds to within a few 1e-16 of
#: ``stop`` on either side -- below it, an exact comparison would leave the acceleration
#: free inside the next RK4 step (it did at 50, 55 and 60 deg on the upper side)
STOP_TOL_RAD = 1e-9


@njit(cache=True)
def pushes_past_stop(dphi, phid, acc, stop):
    """Whether a gimbal at ``dphi = phi - pi/2`` with rate ``phid`` is at an end stop
    (within :data:`STOP_TOL_RAD`) with its acceleration ``acc`` pushing it further: then
    the stop holds it (both models call this)."""
    return (dphi >= stop - STOP_TOL_RAD and phid >= 0.0 and acc > 0.0) or \
        (dphi <= -stop + STOP_TOL_RAD and phid <= 0.0 and acc < 0.0)


@njit(cache=True)
def pd_torque(phi, phidot, kp, kd):
    """The thesis' gimbal PD (section 2.2.5): ``M_phi = K_p (pi/2 - phi) - K_d phidot``, N m
    (numbers or arrays). The one PD law: the simulator's compiled loop, the reward
    baseline's shadow and :class:`gyro_env.agents.PDController` all call it."""
    return kp * (HALF_PI - phi) - kd * phidot


@njit(cache=True)
def moment_tracking_torque(s, p, moment_Nm, dt):
    """The gimbal torque that makes the CMG put ``moment_Nm`` on the pile: the rate
    ``M / (H_s sin phi)`` (``sin phi`` floored at 0.2), with the gimbal's gyroscopic reaction
    cancelled and a rate loop closed over one step ``dt`` (the clairvoyant bound's
    re-simulation)."""
    hs, ixy, iz = p[P_HS], p[P_IXY], p[P_IZ]
    sphi = math.sin(s[3])
    r = moment_Nm / (hs * max(sphi, 0.2))
    thd = s[6]
    cp = math.cos(s[3])
    return hs * thd * sphi - (ixy - iz) * thd * thd * sphi * cp + ixy * (r - s[7]) / dt


@njit(cache=True)
def project_limits(s, p):
    """Enforce the gimbal limits on a state in place (after each step)."""
    if p[P_MODE] == MODE_LOCKED:
        s[3] = HALF_PI
        s[7] = 0.0
        return
    stop = p[P_STOP]
    dphi = s[3] - HALF_PI
    if dphi > stop:
        s[3] = HALF_PI + stop
        if s[7] > 0.0:
            s[7] = 0.0
    elif dphi < -stop:
        s[3] = HALF_PI - stop
        if s[7] < 0.0:
            s[7] = 0.0
    r = effective_rate_limit(s[3], p)
    if s[7] > r:
        s[7] = r
    elif s[7] < -r:
        s[7] = -r


_NO_TABLE = np.zeros((0, 0))
_NO_STRIPS = np.zeros(0)


@njit(cache=True)
def _stage_rhs(s, p, qx, qz, qth, m_phi, tab_u, tab_a, row, s_m, ci, cd, out):
    """Right-hand side with the Morison loads of table row ``row`` added to ``Q``."""
    if s_m.shape[0] > 0:
        fx, ft = morison_loads(s[4], s[2], s[6], p[P_LCG], tab_u[row], tab_a[row], s_m, ci, cd)
        rhs(s, p, qx + fx, qz, qth + ft, m_phi, out)
    else:
        rhs(s, p, qx, qz, qth, m_phi, out)


@njit(cache=True)
def _place_supports(p, sup, row):
    """The supports' displacements of support row ``row`` into the plant vector."""
    for j in range(N_SUPPORTS):
        p[P_SUPPORTS + j] = sup[row, j]


@njit(cache=True)
def rk4_into(s, p, qx, qz, qth, m_phi, dt, work, out, tab_u=_NO_TABLE, tab_a=_NO_TABLE,
             row=0, s_m=_NO_STRIPS, ci=_NO_STRIPS, cd=_NO_STRIPS, sup=_NO_TABLE):
    """One RK4 step from ``s`` into ``out`` (``out`` may be ``s``); ``work`` is (5, 8) scratch.

    Loads ``(qx, qz, qth)`` and gimbal torque are held over the step. With strips, the wave
    kinematics tables (sampled every ``dt/2``) add the Morison loads at the stage times:
    rows ``row`` (start), ``row + 1`` (midpoint, stages 2 and 3), ``row + 2`` (end). With
    support rows ``sup`` (``(rows, >= 4)``: the crane tip's and the gripper's displacements,
    every ``dt/2`` like the kinematics), the supports sit at those rows' positions at the
    stage times (left at the end of the step in ``p``): the pile's equations with
    time-dependent support positions.
    """
    if s_m.shape[0] > 0 and (row < 0 or row + 2 >= tab_u.shape[0] or row + 2 >= tab_a.shape[0]):
        raise IndexError("wave table too short for this step")
    moving = sup.shape[1] > 0
    if moving and (row < 0 or row + 2 >= sup.shape[0] or sup.shape[1] < N_SUPPORTS):
        raise IndexError("support table too short for this step")
    k1, k2, k3, k4, tmp = work[0], work[1], work[2], work[3], work[4]
    # a paying-out winch: the unstretched wire grows continuously, L0(t) at each stage time
    # (left at its end-of-step value in p)
    l0 = p[P_L0]
    l0dot = p[P_L0DOT]
    if moving:
        _place_supports(p, sup, row)
    _stage_rhs(s, p, qx, qz, qth, m_phi, tab_u, tab_a, row, s_m, ci, cd, k1)
    for i in range(8):
        tmp[i] = s[i] + 0.5 * dt * k1[i]
    if l0dot != 0.0:
        p[P_L0] = l0 + 0.5 * dt * l0dot
    if moving:
        _place_supports(p, sup, row + 1)
    _stage_rhs(tmp, p, qx, qz, qth, m_phi, tab_u, tab_a, row + 1, s_m, ci, cd, k2)
    for i in range(8):
        tmp[i] = s[i] + 0.5 * dt * k2[i]
    _stage_rhs(tmp, p, qx, qz, qth, m_phi, tab_u, tab_a, row + 1, s_m, ci, cd, k3)
    for i in range(8):
        tmp[i] = s[i] + dt * k3[i]
    if l0dot != 0.0:
        p[P_L0] = l0 + dt * l0dot
    if moving:
        _place_supports(p, sup, row + 2)
    _stage_rhs(tmp, p, qx, qz, qth, m_phi, tab_u, tab_a, row + 2, s_m, ci, cd, k4)
    for i in range(8):
        out[i] = s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    project_limits(out, p)


@njit(cache=True)
def rk4_step(s, p, q, m_phi, dt):
    """One RK4 step with constant loads ``q = (Q_x, Q_z, Q_theta)``; returns a new state."""
    out = np.empty(8)
    work = np.empty((5, 8))
    rk4_into(s, p, q[0], q[1], q[2], m_phi, dt, work, out)
    return out


@njit(cache=True)
def simulate(s0, p, n_steps, dt, torque, loads):
    """Integrate ``n_steps`` RK4 steps with per-step gimbal torque and constant loads.

    ``torque``: array of length ``n_steps`` (or 1: held); ``loads``: ``(Q_x, Q_z, Q_theta)``.
    Returns the states, shape ``(n_steps + 1, 8)``.
    """
    traj = np.empty((n_steps + 1, 8))
    traj[0] = s0
    work = np.empty((5, 8))
    s = s0.copy()
    nt = torque.shape[0]
    for k in range(n_steps):
        m = torque[k] if nt > 1 else torque[0]
        rk4_into(s, p, loads[0], loads[1], loads[2], m, dt, work, s)
        traj[k + 1] = s
    return traj


@njit(cache=True)
def advance(s, p, m_phi, dt, n_sub, tab_u, tab_a, row0, s_m, ci, cd, work, sup=_NO_TABLE):
    """``n_sub`` RK4 steps in place with the torque held (one control step of an env);
    ``sup``: the support rows of the step (``rk4_into``), or none (still supports)."""
    for k in range(n_sub):
        rk4_into(s, p, 0.0, 0.0, 0.0, m_phi, dt, work, s, tab_u, tab_a, row0 + 2 * k, s_m, ci,
                 cd, sup)


@njit(cache=True)
def outputs(s, p):
    """``(wire_angle_rad, gripper_force_N, wire_tension_N, cmg_moment_Nm)`` of a state."""
    x, z, th = s[0], s[1], s[2]
    lcg = p[P_LCG]
    hx = x - lcg * math.sin(th) - p[P_TIP_X]
    hz = z + lcg * math.cos(th) - p[P_TIP_Z]
    wire = math.atan2(hx, -hz)
    le = math.sqrt(hx * hx + hz * hz) - p[P_L0]
    ten = p[P_KW] * le if le > 0.0 else 0.0
    fg = p[P_KG] * (x - p[P_GRIP_X] + (p[P_DG] + z - p[P_GRIP_Z]) * math.tan(th))
    return wire, fg, ten, cmg_moment(s[3], s[7], p)


def equilibrium_state(plant: Plant, *, theta_deg: float = 0.0, x_m: float = 0.0,
                      phi_offset_deg: float = 0.0, keep_wire_length: bool = False,
                      centred_gimbal: bool = False) -> np.ndarray:
    """The static equilibrium state, optionally displaced in tilt, x or gimbal angle.

    ``keep_wire_length`` moves ``z`` so that the tilted pile keeps the static wire length
    (does not excite the ~1 Hz heave mode). ``centred_gimbal`` gives the gimbal the rate
    ``-H_s theta / I_xy`` that makes its free motion oscillate about pi/2 instead of drifting
    (the gimbal's momentum ``I_xy phidot + H_s theta`` is conserved when no torque acts).
    """
    s = np.zeros(8)
    s[0] = x_m
    s[1] = plant.scenario.z_eq
    s[2] = math.radians(theta_deg)
    s[3] = HALF_PI + math.radians(phi_offset_deg)
    if keep_wire_length:
        lcg = plant.scenario.cg_from_top_m
        lw = plant.scenario.wire_length_m + plant.scenario.static_stretch_m
        hx = x_m - lcg * math.sin(s[2])
        s[1] = -math.sqrt(lw * lw - hx * hx) - lcg * math.cos(s[2])
    v = plant.vector
    if centred_gimbal and v[P_MODE] != MODE_LOCKED and v[P_IXY] > 0:
        s[7] = -v[P_HS] * s[2] / v[P_IXY]
    return s
