"""The pile in three dimensions: one or two CMGs with their full gyroscopic coupling, the
wire and gripper in 3-D, Morison loads in both horizontal directions (``docs/model.md``, Three dimensions).

The equations come from the Lagrangian in :mod:`gyro_env.physics.derive3d` (sympy), generated into
:mod:`gyro_env.physics._eom3d`; this module assembles the plant's parameter vector, adds what is
not smooth (the tension-only wire, the buoyancy of the part under water, the gimbal limits),
the loads and the yaw damping, and integrates with fixed-step RK4 as the 2-D model does.

State ``s = (q, qdot)`` with ``q = (x, y, z, theta, chi, psi, phi_1 [, phi_2])``: the
reference point (m), the in-plane tilt ``theta`` (the 2-D model's; positive tilts the top
towards -x), the cross-plane tilt ``chi`` (positive tilts the top towards -y), the yaw
``psi`` about the pile's axis, the gimbal angles (rad; equilibrium ``pi/2``).

CMG configurations (:data:`CONFIGURATIONS`), the rings' axes in pile axes:

* ``single`` -- the thesis' mounting: gimbal axis along ``x`` (the waves' direction), spin
  axis vertical at ``phi = pi/2``. Its moment is ``H sin(phi) phidot`` about the in-plane
  tilt axis, ``H cos(phi) phidot`` about the pile's own axis (the twist the 2-D model
  drops), and the drive's torque reacts on the cross-plane tilt.
* ``single_axial`` -- the gimbal axis along the pile, the spin axis along ``x``: the same
  in-plane moment, its leak into the cross-plane tilt instead of the yaw.
* ``scissored`` -- a thesis ring and its mirror image in the ``x-z`` plane (gimballed about
  ``+x``, spinning the other way: angular momentum mirrors as a pseudovector); at equal
  gimbal angles and rates -- which the symmetry keeps in head seas -- the twisting parts
  cancel and the in-plane parts add.
* ``orthogonal`` -- a thesis ring for the in-plane tilt and a second one gimballed about
  ``y`` for the cross-plane tilt.

Each ring is the thesis ring with its thickness scaled by ``ring_scale`` (mass, spin
momentum and spin inertia in proportion; the diametral inertia by its formula), so "equal
total ring mass" is ``ring_scale = 1/2`` for a pair and "equal ring size" ``1``.

The gripper's yaw restraint (rollers, friction) is a torsional spring ``yaw_stiffness_Nm_rad``
with a damper ``yaw_damping_Nms_rad``: the gripper of the thesis holds the pile only
horizontally and says nothing about torsion. Defaults 1e8 N m/rad and 5 % of critical
damping (a yaw period of ~2.4 s on the steel's axial inertia): a documented assumption,
varied in the 3-D study (``scripts/study3d.py``).

Held degrees of freedom: a locked CMG holds its gimbal (at ``pi/2``, not spinning); a gimbal
at its rate limit or end stop with its acceleration pushing further is held (its
acceleration set to zero, the rest of the system solved with it: in 3-D the gimbal is
coupled to the pile's rotation through the mass matrix); ``planar=True`` holds ``y``,
``chi`` and ``psi`` at zero, which turns the model into the 2-D one (the check of the
derivation: :func:`tests.test_model3d`).
"""

from __future__ import annotations

import math

import numpy as np

from gyro_env._util.jit import njit
from gyro_env.physics import _eom3d
from gyro_env.physics.dynamics import HALF_PI, pushes_past_stop
from gyro_env.physics.plant3d import (X_CPSI, X_L0DOT, X_MODE, X_PLANAR, X_RATE, X_STOP, X_TMAX,  # noqa: F401
                                      CONFIGURATIONS, DEFAULT_YAW_DAMPING_RATIO, DEFAULT_YAW_STIFFNESS,
                                      MODES, MOUNTINGS, Model3DConfig, N_P3, N_X, P3_L0, P3_L0DOT,
                                      P3_LCG, Plant3D, Ring, X_NCMG, _MODEL3D_CHECKS, _NB, _NC,
                                      _PLANT3D_CHECKS, _X0, _ring_inertia, _rings, _vector, make_plant3d)

__all__ = ["Ring", "Model3DConfig", "MOUNTINGS", "CONFIGURATIONS", "Plant3D", "make_plant3d", "rhs3d",
           "rk4_step3d", "energy3d", "outputs3d", "equilibrium_state3d",
           "DEFAULT_YAW_STIFFNESS", "DEFAULT_YAW_DAMPING_RATIO", "linear_model3d",
           "numerical_jacobian3d", "natural_frequencies_hz", "project3d", "morison3d",
           "free_motion3d", "work3d", "assemble3d", "WORK_SIZE"]

DOF_3D = ("x", "y", "z", "theta", "chi", "psi")

N_OUT = 9                                    # entries that :func:`outputs3d` writes

# ----------------------------------------------------------------------------------------
# compiled physics
# ----------------------------------------------------------------------------------------

#: scratch floats the compiled right-hand side and RK4 step need (``work3d``)
def work3d() -> np.ndarray:
    """A scratch array for :func:`rk4_step3d` / :func:`rhs3d` (reused: no allocation in
    the hot loop)."""
    return np.empty(WORK_SIZE)


_NMAX = 8                                    # the most degrees of freedom (two rings)
_RHS_WORK = 2 * _NMAX * _NMAX + 7 * _NMAX    # M, L; f, three gradients, y, free, index
WORK_SIZE = 5 * 2 * _NMAX + 6 + _RHS_WORK    # k1..k4, tmp, loads; the rhs's
_NO_WORK = np.zeros(0)


@njit(cache=True)
def _assemble(q, qd, p, M, f, g):
    """Mass matrix and forcing without loads and torques: the generated smooth part, the
    tension-only wire, the buoyancy and the yaw damping (``g``: (3, n) scratch)."""
    n = q.shape[0]
    g_lw, g_d, g_az = g[0], g[1], g[2]
    if n == 7:
        _eom3d.mass_f_1(q, qd, p, M, f)
        lw, d, az = _eom3d.geometry_1(q, p, g_lw, g_d, g_az)
    else:
        _eom3d.mass_f_2(q, qd, p, M, f)
        lw, d, az = _eom3d.geometry_2(q, p, g_lw, g_d, g_az)
    le = lw - p[5]
    if le > 0.0:
        ten = p[6] * le
        for i in range(n):
            f[i] -= ten * g_lw[i]
    kb = p[10]
    if kb > 0.0 and d > 0.0:
        for i in range(n):
            f[i] -= kb * (d * g_d[i] / az - 0.5 * d * d * g_az[i] / (az * az))
    f[5] -= p[_X0 + X_CPSI] * qd[5]


def assemble3d(s: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(M, f)`` of a state (no loads, no torque): for checks and analysis."""
    n = s.shape[0] // 2
    M, f, g = np.empty((n, n)), np.empty(n), np.empty((3, n))
    _assemble(s[:n], s[n:], p, M, f, g)
    return M, f


@njit(cache=True)
def _held(q, qd, p, acc_k, k) -> bool:
    """Whether gimbal ``k``'s acceleration ``acc_k`` pushes past its rate limit or end stop."""
    r = p[_X0 + X_RATE]
    phid = qd[6 + k]
    if (phid >= r and acc_k > 0.0) or (phid <= -r and acc_k < 0.0):
        return True
    return pushes_past_stop(q[6 + k] - HALF_PI, phid, acc_k, p[_X0 + X_STOP])


@njit(cache=True)
def _solve_free(M, f, free, out, L, y, idx):
    """``M[free, free] a = f[free]`` for the free accelerations (Cholesky: ``M`` is
    symmetric positive definite), zero for the held ones (``free`` > 0 where free; ``L``,
    ``y``, ``idx``: scratch)."""
    n = f.shape[0]
    m = 0
    for i in range(n):
        out[i] = 0.0
        if free[i] > 0.0:
            idx[m] = i
            m += 1
    for a in range(m):
        ia = int(idx[a])
        for c in range(a + 1):
            v = M[ia, int(idx[c])]
            for k in range(c):
                v -= L[a, k] * L[c, k]
            if a == c:
                L[a, a] = math.sqrt(v)
            else:
                L[a, c] = v / L[c, c]
    for a in range(m):
        v = f[int(idx[a])]
        for k in range(a):
            v -= L[a, k] * y[k]
        y[a] = v / L[a, a]
    for a in range(m - 1, -1, -1):
        v = y[a]
        for k in range(a + 1, m):
            v -= L[k, a] * y[k]
        y[a] = v / L[a, a]
    for a in range(m):
        out[int(idx[a])] = y[a]


@njit(cache=True)
def rhs3d(s, p, loads, torque, out, ws=_NO_WORK):
    """``ds/dt`` into ``out`` for the generalized loads ``loads`` (6: on x, y, z, theta,
    chi, psi) and the gimbal torques ``torque`` (one per ring; ignored unless active);
    ``ws`` scratch (:func:`work3d`; allocated here if not given)."""
    n = s.shape[0] // 2
    nc = n - 6
    if ws.shape[0] < _RHS_WORK:
        ws = np.empty(_RHS_WORK)
    M = ws[:n * n].reshape((n, n))
    L = ws[n * n:2 * n * n].reshape((n, n))
    o = 2 * n * n
    f = ws[o:o + n]
    g = ws[o + n:o + 4 * n].reshape((3, n))
    y = ws[o + 4 * n:o + 5 * n]
    free = ws[o + 5 * n:o + 6 * n]
    idx = ws[o + 6 * n:o + 7 * n]
    q = s[:n]
    qd = s[n:]
    _assemble(q, qd, p, M, f, g)
    for i in range(6):
        f[i] += loads[i]
    mode = p[_X0 + X_MODE]
    tmax = p[_X0 + X_TMAX]
    planar = p[_X0 + X_PLANAR] != 0.0
    for i in range(n):
        free[i] = 1.0
    if planar:
        free[1] = 0.0
        free[4] = 0.0
        free[5] = 0.0
    for k in range(nc):
        if mode == 0.0:
            free[6 + k] = 0.0
        elif mode == 2.0:
            t = torque[k]
            f[6 + k] += min(max(t, -tmax), tmax)
    acc = out[n:]
    _solve_free(M, f, free, acc, L, y, idx)
    if mode != 0.0:
        for _ in range(nc):              # hold each gimbal that would pass a limit
            changed = False
            for k in range(nc):
                if free[6 + k] > 0.0 and _held(q, qd, p, acc[6 + k], k):
                    free[6 + k] = 0.0
                    changed = True
            if not changed:
                break
            _solve_free(M, f, free, acc, L, y, idx)
    for i in range(n):                   # planar and locked DOFs stay where they are
        held = (planar and (i == 1 or i == 4 or i == 5)) or (mode == 0.0 and i >= 6)
        out[i] = 0.0 if held else qd[i]


@njit(cache=True)
def project3d(s, p):
    """The gimbal limits (and the held degrees of freedom) on a state, after each step."""
    n = s.shape[0] // 2
    if p[_X0 + X_PLANAR] != 0.0:
        for i in (1, 4, 5):
            s[i] = 0.0
            s[n + i] = 0.0
    mode = p[_X0 + X_MODE]
    stop = p[_X0 + X_STOP]
    r = p[_X0 + X_RATE]
    for k in range(n - 6):
        j = 6 + k
        if mode == 0.0:
            s[j] = HALF_PI
            s[n + j] = 0.0
            continue
        dphi = s[j] - HALF_PI
        if dphi > stop:
            s[j] = HALF_PI + stop
            if s[n + j] > 0.0:
                s[n + j] = 0.0
        elif dphi < -stop:
            s[j] = HALF_PI - stop
            if s[n + j] < 0.0:
                s[n + j] = 0.0
        if s[n + j] > r:
            s[n + j] = r
        elif s[n + j] < -r:
            s[n + j] = -r


@njit(cache=True)
def morison3d(s, lcg, ux, uy, ax, ay, s_m, ci, cd, loads):
    """Generalized Morison loads (``loads[0..5]``) from the incident kinematics at the strips
    (both horizontal components), drag on the horizontal velocity relative to the strip."""
    n = s.shape[0] // 2
    th, ch = s[3], s[4]
    xd, yd, thd, chd = s[n], s[n + 1], s[n + 3], s[n + 4]
    st, ct, sc, cc = math.sin(th), math.cos(th), math.sin(ch), math.cos(ch)
    for i in range(6):
        loads[i] = 0.0
    for j in range(s_m.shape[0]):
        lv = s_m[j] - lcg                          # below the reference point, along the axis
        vx = xd - lv * (-ct * cc * thd + st * sc * chd)
        vy = yd + lv * cc * chd
        rx = ux[j] - vx
        ry = uy[j] - vy
        sp = math.sqrt(rx * rx + ry * ry)
        fx = ci[j] * ax[j] + cd[j] * sp * rx
        fy = ci[j] * ay[j] + cd[j] * sp * ry
        loads[0] += fx
        loads[1] += fy
        loads[3] += lv * fx * ct * cc
        loads[4] += -lv * (fx * st * sc - fy * cc)


@njit(cache=True)
def _stage(s, p, torque, tab, row, s_m, ci, cd, loads, out, ws):
    if s_m.shape[0] > 0:
        morison3d(s, p[4], tab[0, row], tab[1, row], tab[2, row], tab[3, row], s_m, ci, cd,
                  loads)
    else:
        for i in range(6):
            loads[i] = 0.0
    rhs3d(s, p, loads, torque, out, ws)


@njit(cache=True)
def rk4_step3d(s, p, torque, dt, tab, row, s_m, ci, cd, ws=_NO_WORK):
    """One RK4 step in place, torques held; ``tab`` (4, rows, strips): ``u_x, u_y, du_x/dt,
    du_y/dt`` every ``dt/2`` (rows ``row``, ``row + 1``, ``row + 2`` are the stage times);
    ``ws`` scratch (:func:`work3d`; allocated here if not given)."""
    m = s.shape[0]
    if ws.shape[0] < WORK_SIZE:
        ws = np.empty(WORK_SIZE)
    k1 = ws[:m]
    k2 = ws[m:2 * m]
    k3 = ws[2 * m:3 * m]
    k4 = ws[3 * m:4 * m]
    tmp = ws[4 * m:5 * m]
    loads = ws[5 * m:5 * m + 6]
    rw = ws[5 * m + 6:]
    # a paying-out winch: the unstretched wire grows continuously, L0(t) at each stage time
    # (left at its end-of-step value in p), as in the 2-D model
    l0 = p[P3_L0]
    l0dot = p[P3_L0DOT]
    _stage(s, p, torque, tab, row, s_m, ci, cd, loads, k1, rw)
    for i in range(m):
        tmp[i] = s[i] + 0.5 * dt * k1[i]
    if l0dot != 0.0:
        p[P3_L0] = l0 + 0.5 * dt * l0dot
    _stage(tmp, p, torque, tab, row + 1, s_m, ci, cd, loads, k2, rw)
    for i in range(m):
        tmp[i] = s[i] + 0.5 * dt * k2[i]
    _stage(tmp, p, torque, tab, row + 1, s_m, ci, cd, loads, k3, rw)
    for i in range(m):
        tmp[i] = s[i] + dt * k3[i]
    if l0dot != 0.0:
        p[P3_L0] = l0 + dt * l0dot
    _stage(tmp, p, torque, tab, row + 2, s_m, ci, cd, loads, k4, rw)
    for i in range(m):
        s[i] = s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    project3d(s, p)


@njit(cache=True)
def energy3d(s, p):
    """``T2 + V`` (J): the energy conserved without loads, damping and gimbal torque."""
    n = s.shape[0] // 2
    q = s[:n]
    qd = s[n:]
    if n == 7:
        t2, v = _eom3d.energy_1(q, qd, p)
        g_lw = np.empty(n)
        lw, d, az = _eom3d.geometry_1(q, p, g_lw, g_lw.copy(), g_lw.copy())
    else:
        t2, v = _eom3d.energy_2(q, qd, p)
        g_lw = np.empty(n)
        lw, d, az = _eom3d.geometry_2(q, p, g_lw, g_lw.copy(), g_lw.copy())
    le = lw - p[5]
    if le > 0.0:
        v += 0.5 * p[6] * le * le
    if p[10] > 0.0 and d > 0.0:
        v += 0.5 * p[10] * d * d / az
    return t2 + v


@njit(cache=True)
def outputs3d(s, p, out):
    """Into ``out`` (9): wire angle in-plane and cross-plane (rad; the wire's direction from
    the crane tip, as the 2-D ``atan2(h_x, -h_z)``), gripper force ``(F_x, F_y)`` (N), wire
    tension (N), the pile's body rates (rad/s, 3), the wire's angle from vertical (rad)."""
    n = s.shape[0] // 2
    x, y, z, th, ch = s[0], s[1], s[2], s[3], s[4]
    lcg = p[4]
    ax = -math.sin(th) * math.cos(ch)
    ay = -math.sin(ch)
    az = math.cos(th) * math.cos(ch)
    hx, hy, hz = x + lcg * ax, y + lcg * ay, z + lcg * az
    out[0] = math.atan2(hx, -hz)
    out[1] = math.atan2(hy, -hz)
    t = (-p[8] - z) / az
    out[2] = p[7] * (x + t * ax)
    out[3] = p[7] * (y + t * ay)
    le = math.sqrt(hx * hx + hy * hy + hz * hz) - p[5]
    out[4] = p[6] * le if le > 0.0 else 0.0
    out[8] = math.atan2(math.sqrt(hx * hx + hy * hy), -hz)
    w = out[5:8]
    if n == 7:
        _eom3d.body_rates_1(s[:n], s[n:], p, w)
    else:
        _eom3d.body_rates_2(s[:n], s[n:], p, w)


def equilibrium_state3d(plant: Plant3D, *, theta_deg: float = 0.0,
                        chi_deg: float = 0.0) -> np.ndarray:
    """The static equilibrium (gimbals at ``pi/2``), optionally tilted."""
    s = np.zeros(2 * plant.nq)
    s[2] = plant.scenario.z_eq
    s[3] = math.radians(theta_deg)
    s[4] = math.radians(chi_deg)
    s[6:plant.nq] = HALF_PI
    return s


def linear_model3d(plant: Plant3D) -> np.ndarray:
    """The state matrix ``A`` (``ds/dt = A (s - s_eq)``) at the static equilibrium from the
    derivation's own linearization (:func:`gyro_env.physics.derive3d.derive`: ``M qddot + G qdot +
    K q = 0`` plus the yaw damper), the held degrees of freedom (locked gimbals, planar)
    removed from the motion (their rows and columns zero). No gimbal limits, no loads."""
    s = equilibrium_state3d(plant)
    n = plant.nq
    q, qd = s[:n], s[n:]
    p = plant.vector
    M, f = np.empty((n, n)), np.empty(n)
    K, G = np.empty((n, n)), np.empty((n, n))
    if n == 7:
        _eom3d.mass_f_1(q, qd, p, M, f)
        _eom3d.linear_1(q, p, K, G)
    else:
        _eom3d.mass_f_2(q, qd, p, M, f)
        _eom3d.linear_2(q, p, K, G)
    G[5, 5] += p[_X0 + X_CPSI]
    free = np.ones(n, bool)
    if plant.planar:
        free[[1, 4, 5]] = False
    if plant.mode == "locked":
        free[6:] = False
    i = np.flatnonzero(free)
    A = np.zeros((2 * n, 2 * n))
    Mi = np.linalg.inv(M[np.ix_(i, i)])
    A[i, n + i] = 1.0
    A[np.ix_(n + i, i)] = -Mi @ K[np.ix_(i, i)]
    A[np.ix_(n + i, n + i)] = -Mi @ G[np.ix_(i, i)]
    return A


def numerical_jacobian3d(plant: Plant3D, eps: float = 1e-6) -> np.ndarray:
    """``d(ds/dt)/ds`` of :func:`rhs3d` at the equilibrium by central differences (no loads,
    no torque; limits at infinity are the caller's choice through the plant)."""
    s0 = equilibrium_state3d(plant)
    p = plant.vector
    m = s0.size
    J = np.zeros((m, m))
    out_p, out_m = np.empty(m), np.empty(m)
    zero6, zt = np.zeros(6), np.zeros(2)
    for j in range(m):
        h = eps * max(1.0, abs(s0[j]))
        sp, sm = s0.copy(), s0.copy()
        sp[j] += h
        sm[j] -= h
        rhs3d(sp, p, zero6, zt, out_p)
        rhs3d(sm, p, zero6, zt, out_m)
        J[:, j] = (out_p - out_m) / (2 * h)
    return J


def natural_frequencies_hz(A: np.ndarray) -> np.ndarray:
    """The distinct oscillation frequencies (Hz, ascending) of a state matrix."""
    ev = np.linalg.eigvals(A)
    f = np.abs(ev[ev.imag > 1e-9].imag) / (2 * math.pi)
    return np.sort(f)


@njit(cache=True)
def free_motion3d(s0, p, dt, n_steps, record_every):
    """RK4 without loads or torque (``n_steps`` of ``dt``); returns the states every
    ``record_every`` steps and the energy :func:`energy3d` of each."""
    m = s0.shape[0]
    n_rec = n_steps // record_every + 1
    out = np.empty((n_rec, m))
    en = np.empty(n_rec)
    s = s0.copy()
    tab = np.zeros((4, 3, 0))
    none = np.zeros(0)
    torque = np.zeros(2)
    ws = np.empty(WORK_SIZE)
    out[0] = s
    en[0] = energy3d(s, p)
    r = 1
    for k in range(1, n_steps + 1):
        rk4_step3d(s, p, torque, dt, tab, 0, none, none, none, ws)
        if k % record_every == 0:
            out[r] = s
            en[r] = energy3d(s, p)
            r += 1
    return out, en
