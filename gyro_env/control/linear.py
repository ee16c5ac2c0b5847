"""Control design on the pile's linear models: state space, natural frequencies, Bode data,
PD tuning (one ring in the plane, and each ring of a 3-D plant), the discrete pile model and
the CMG-moment programme (:class:`MomentQP`) that the clairvoyant bound and the MPC solve,
with their scaling constants. One module below the engine, the bound and the agents: the
compiled modules never import it; the envs ask it for default gains only.

The analytic linearization of :mod:`gyro_env.physics.dynamics` about ``x = 0, theta = 0, phi = pi/2``
and the equilibrium ``z`` (thesis 3.123-3.141, with the buoyancy and gravity-lever terms of
our potential). States ``(x, z, theta, phi, xdot, zdot, thetadot, phidot)``; inputs
``(F_x, F_z, M_theta, M_phi)``; outputs the full state.

PD tuning follows the thesis' loop shaping (thesis section 2.2.5): with ``G`` the plant
``M_phi -> phi`` at the crossover ``f_c``, ``K_t = 1/|G(f_c)|``, ``K_p = K_t/3``,
``K_d = K_p/omega_d``, ``omega_d = 2 pi f_c/3``; the integral action is left out (``K_i = 0``),
as the thesis found it redundant. The PD feeds back the gimbal state only:
``M_phi = K_p (pi/2 - phi) - K_d phidot``.
"""

from __future__ import annotations

import math
from dataclasses import replace

import control
import numpy as np
import scipy.sparse as sp
from scipy.linalg import expm

from gyro_env.physics.dynamics import (CMGConfig, Plant, STATE_NAMES, make_plant, P_A, P_E, P_G, P_HS, P_IXY,
    P_KB, P_MODE, MODE_LOCKED, equilibrium_state, outputs)
from gyro_env.params import SystemParams

__all__ = ["linear_model", "linear_model_of", "stiffness_matrix", "natural_frequencies",
           "bode", "tune_pd", "closed_loop_pd", "numerical_jacobian", "INPUT_NAMES",
           "ring_pd_gains", "pile_model", "MomentQP", "lq_reference", "STATE_SCALE"]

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
    """The analytic linear model of a :class:`~gyro_env.physics.dynamics.Plant` at equilibrium."""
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
    """The thesis' loop-shaping PD for the gimbal (thesis section 2.2.5).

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
    from gyro_env.physics.dynamics import equilibrium_state, rhs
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


# -- the design on the linear models: ring gains, the CMG-moment programme ------------------

IDX = (0, 2, 4, 6)                     # x, theta, xdot, thetadot of the full state
MNM = 1e6                              # the programme's moment unit (MN m), for scaling
DEG2 = (180.0 / math.pi) ** 2          # cost in deg^2
STATE_SCALE = np.array([1.0, 0.05, 0.5, 0.01])


def ring_pd_gains(plant, crossover_hz: float = 0.3) -> np.ndarray:
    """``(n_cmg, 2)`` PD gains ``(K_p, K_d)``: each ring's by the thesis' loop shaping
    (:func:`tune_pd`) as if it were alone on the pile in the plane, at the
    plant's submergence (a ring of half the thickness gets the gains of half a ring)."""
    out = []
    for r in plant.rings:
        p = replace(plant.params, cmg_thickness_m=plant.params.cmg_thickness_m * r.ring_scale)
        g = tune_pd(p, submergence_m=plant.scenario.submergence_m, crossover_hz=crossover_hz)
        out.append((g["kp"], g["kd"]))
    return np.array(out)


def pile_model(plant, dt: float, damping: np.ndarray | None = None):
    """Discrete pile model ``x+ = A x + B M + E Q`` (``x = (x, theta, xdot, thetadot)``,
    ``M`` the CMG moment in MN m, ``Q = (Q_x, Q_theta)`` the wave loads in N, N m) and the
    wire-angle row ``C`` (rad per state), from the locked linear model and a finite
    difference of :func:`gyro_env.physics.dynamics.outputs`. ``damping`` (2x2, in ``(x, theta)``)
    adds a linear hydrodynamic damping to the model."""
    locked = make_plant(plant.params, submergence_m=plant.scenario.submergence_m,
                        cmg=CMGConfig(mode="locked"))
    ss = linear_model_of(locked)
    a = np.asarray(ss.A)[np.ix_(IDX, IDX)].copy()
    b_all = np.asarray(ss.B)[np.ix_(IDX, [0, 2])]            # F_x, M_theta
    if damping is not None:
        a[2:, 2:] -= b_all[2:, :] @ damping
    n = a.shape[0]
    # zero-order hold of [A, [B_M, E]] by the block matrix exponential
    bb = np.column_stack([b_all[:, 1] * MNM, b_all])
    blk = np.zeros((n + 3, n + 3))
    blk[:n, :n] = a
    blk[:n, n:] = bb
    e = expm(blk * dt)
    ad, bd = e[:n, :n], e[:n, n:]
    s0 = equilibrium_state(plant)
    c = np.zeros(n)
    for j, i in enumerate(IDX):
        h = 1e-7
        sp_, sm_ = s0.copy(), s0.copy()
        sp_[i] += h
        sm_[i] -= h
        c[j] = (outputs(sp_, plant.vector)[0] - outputs(sm_, plant.vector)[0]) / (2 * h)
    return ad, bd[:, :1], bd[:, 1:], c


class MomentQP:
    """The CMG-moment programme over ``N`` steps of the discrete pile model, built once and
    solved for any initial state, disturbance and bounds (the preview MPC re-solves it every
    few control steps, the clairvoyant bound once per window).

    Variables: the states ``x_0..x_N`` (4 each), the moments ``M_0..M_{N-1}`` (MN m) and the
    gimbal offsets ``g_0..g_N`` (rad). Cost: ``sum_{k>=1} DEG2 (C x_k)^2 + reg sum M_k^2 +
    centring sum_{k>=1} g_k^2``. Constraints: ``x_{k+1} = A x_k + B M_k + w_k``, ``g_{k+1} =
    g_k + dt M_k / H_s`` (the gimbal rate that puts ``M`` on the pile), ``|M_k| <= m_bound_k``,
    ``|g_k| <= stop``, and the given ``x_0``, ``g_0``.

    ``solver``: ``"riccati"`` (default) -- the interior-point method of
    :mod:`gyro_env.control.riccati_qp`, whose Newton steps are Riccati recursions over the stages
    (``O(N)`` per iteration); ``"clarabel"`` -- the general sparse interior-point solver
    Clarabel on the same programme (the reference the tests compare with; its data update
    keeps the factorization's structure between solves). Both stop at about 1e-8; their
    optima agree to ~1e-9 of the cost (see :mod:`gyro_env.control.riccati_qp`)."""

    SOLVERS = ("riccati", "clarabel")

    def __init__(self, ad, bm, c, N: int, hs: float, dt: float, reg: float,
                 centring: float = 0.0, solver: str = "riccati"):
        from gyro_env.params import check_choice
        check_choice("solver", solver, self.SOLVERS)
        self.solver_name = solver
        self.ad = np.asarray(ad, float)
        self.bm = np.asarray(bm, float).reshape(-1)
        self.c = np.asarray(c, float).reshape(-1)
        n_x = self.ad.shape[0]
        self.n_x, self.N = n_x, int(N)
        self.reg, self.centring = float(reg), float(centring)
        self.beta = dt * MNM / hs                # gimbal offset (rad) per MN m and step
        self.iterations: int | None = None
        self.solver = None
        if solver == "clarabel":
            self._build_clarabel()

    def _build_clarabel(self) -> None:
        from gyro_env._util.optional import require
        self.clarabel = require("clarabel", "the CMG-moment programme (solver='clarabel')")
        n_x, N, ad, bm = self.n_x, self.N, self.ad, self.bm[:, None]
        nX = (N + 1) * n_x
        self.iM, self.iG = nX, nX + N
        n_var = nX + N + (N + 1)
        cc = DEG2 * np.outer(self.c, self.c)
        gw = sp.diags(np.r_[0.0, np.full(N, self.centring)])
        self.P = sp.block_diag([sp.csc_matrix((n_x, n_x)), sp.kron(sp.eye(N), cc),
                                self.reg * sp.eye(N), gw], format="csc")
        self.q = np.zeros(n_var)
        ex = sp.kron(sp.eye(N + 1), sp.eye(n_x)) - sp.kron(sp.eye(N + 1, k=-1), ad)
        exm = -sp.kron(sp.eye(N + 1, N, k=-1), bm)
        eg = sp.eye(N + 1) - sp.eye(N + 1, k=-1)
        egm = -sp.eye(N + 1, N, k=-1) * self.beta
        aeq = sp.bmat([[ex, exm, None], [None, egm, eg]], format="csc")
        aineq = sp.bmat([[sp.csc_matrix((N, nX)), sp.eye(N), sp.csc_matrix((N, N + 1))],
                         [sp.csc_matrix((N + 1, nX)), sp.csc_matrix((N + 1, N)),
                          sp.eye(N + 1)]], format="csc")
        self.n_eq, self.n_in = aeq.shape[0], aineq.shape[0]
        # clarabel: A z + s = b, s in {0}^n_eq x R+^n_ineq (interior point: robust for this
        # long, lightly damped chain, where first-order splitting methods stall)
        self.A = sp.vstack([aeq, aineq, -aineq], format="csc")
        self.cones = [self.clarabel.ZeroConeT(self.n_eq),
                      self.clarabel.NonnegativeConeT(2 * self.n_in)]
        st = self.clarabel.DefaultSettings()
        st.verbose = False
        st.tol_gap_abs = st.tol_gap_rel = st.tol_feas = 1e-8
        st.max_iter = 400
        st.presolve_enable = False               # keep every row: the data are updated
        self.settings = st

    def _b(self, x0, w, g0, m_bound, stop) -> np.ndarray:
        N = self.N
        beq = np.concatenate([x0, w.reshape(-1), [g0], np.zeros(N)])
        hi = np.concatenate([m_bound, np.full(N + 1, stop)])
        return np.concatenate([beq, hi, hi])

    def solve(self, x0, w, g0, m_bound, stop):
        """Returns (moments MN m (N,), states (N+1, n_x), gimbal offsets (N+1,));
        ``RuntimeError`` when the solver does not converge."""
        x0, w = np.asarray(x0, float), np.asarray(w, float)
        if x0.shape != (self.n_x,) or w.shape != (self.N, self.n_x):
            raise ValueError(f"x0 must have shape ({self.n_x},) and w ({self.N}, {self.n_x}); "
                             f"got {x0.shape} and {w.shape}")
        m_bound = np.asarray(m_bound, float)
        if m_bound.shape not in ((), (self.N,)):
            raise ValueError(f"m_bound must be a number or have shape ({self.N},); got "
                             f"{m_bound.shape}")
        m_bound = np.broadcast_to(m_bound, (self.N,))
        if self.solver_name == "riccati":
            from gyro_env.control.riccati_qp import IPMStatus, solve_moment_programme
            mom, x, g, its, status = solve_moment_programme(
                self.ad, self.bm, self.c, w, x0, float(g0), m_bound, float(stop),
                beta=self.beta, reg=self.reg, centring=self.centring, deg2=DEG2)
            self.iterations = its
            if status != IPMStatus.SOLVED:
                raise RuntimeError(f"QP solver: {IPMStatus.names[status]} after {its} "
                                   "iterations")
            return mom, x, g
        b = self._b(x0, w, float(g0), np.asarray(m_bound), float(stop))
        if self.solver is None:
            self.solver = self.clarabel.DefaultSolver(sp.triu(self.P, format="csc"), self.q,
                                                      self.A, b, self.cones, self.settings)
        else:
            self.solver.update(b=b)
        res = self.solver.solve()
        self.iterations = int(res.iterations)
        if str(res.status) not in ("Solved", "AlmostSolved"):
            raise RuntimeError(f"QP solver: {res.status}")
        z = np.asarray(res.x)
        return z[self.iM:self.iG], z[:self.iM].reshape(self.N + 1, self.n_x), z[self.iG:]


def lq_reference(ad, bm, w, c, x0, reg):
    """Closed-form minimizer of ``sum_{k>=1} DEG2 (C x_k)^2 + reg sum M_k^2`` subject to
    ``x_{k+1} = A x_k + B M_k + w_k`` (no bounds): backward Riccati recursion with the
    known disturbance's affine term, then the forward pass. Returns the moments (MN m)."""
    N = w.shape[0]
    Q = DEG2 * np.outer(c, c)
    P = Q.copy()
    p = np.zeros(ad.shape[0])
    K = np.zeros((N, ad.shape[0]))
    kf = np.zeros(N)
    b = bm[:, 0]
    for k in range(N - 1, -1, -1):
        s = reg + b @ P @ b
        K[k] = (b @ P @ ad) / s
        kf[k] = (b @ (P @ w[k] + p)) / s
        acl = ad - np.outer(b, K[k])
        p = acl.T @ (P @ w[k] + p)
        P = Q + ad.T @ P @ acl
    x = x0.copy()
    m = np.zeros(N)
    for k in range(N):
        m[k] = -K[k] @ x - kf[k]
        x = ad @ x + b * m[k] + w[k]
    return m
