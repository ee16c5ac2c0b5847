"""A structure-exploiting interior-point solver for the CMG-moment programme.

The programme of :class:`gyro_env.control.linear.MomentQP` is a linear-quadratic optimal control
problem with bounds: the stage state ``z_k = (x_k, g_k)`` (the pile's four scaled states and
the gimbal offset), one input ``M_k`` (the CMG's moment, MN m),

    minimize   1/2 sum_{k=1..N} z_k' Q z_k  +  1/2 reg sum_{k=0..N-1} M_k^2
    subject to z_{k+1} = Abar z_k + bbar M_k + (w_k, 0),   z_0 given,
               |M_k| <= m_k,   |g_k| <= stop  (k = 1..N),

with ``Q = diag(DEG2 c c', centring)``, ``Abar = diag(A, 1)`` and ``bbar = (B, dt/H_s)``.
A general sparse solver (Clarabel) factors the whole KKT system at every iteration; here each
Newton step of a primal-dual interior-point method (Mehrotra's predictor-corrector, one step
length for primal and dual) is the solution of an unconstrained LQ problem in the step --
the barrier's curvature adds to ``reg`` and to the gimbal's weight stage by stage -- and is
found by one backward Riccati recursion (5 x 5 per stage) and two cheap linear passes:
``O(N)`` work per iteration instead of a sparse factorization. The states are kept on the
dynamics exactly (the steps obey the homogeneous dynamics), so the equality constraints need
no multipliers; the dual residual that the stopping test checks is computed with the
costates of a backward pass.

Stopping: the bound and end-stop residuals below ``tol (1 + bound)``, the dual residual below
``tol (1 + |gradient|)`` and the mean complementarity below ``mu_tol``. Against Clarabel (its
tolerances 1e-8) on the same programmes: the same optimum to 1e-9 of the cost, most often a
little lower (``tests/test_riccati_qp.py``); the cost is flat along some directions, so the two plans
differ by up to ~5e-3 of a 1 MN m moment where Clarabel stops earlier, and in closed loop
the preview MPC's MPM wire angle moved by <= 2e-5 and the clairvoyant bound's by <= 4e-5
(relative, measured on thesis sea states). About 10 times faster than Clarabel at a 72 s
horizon (N = 360: 1.8 ms against 19 ms a programme) and 12 times on the bound's windows
(a 600 s case: 0.6 s against 7.1 s), measured on the idle 2-core machine.
"""

from __future__ import annotations

import math

import numpy as np

from gyro_env._util.jit import njit

__all__ = ["solve_moment_programme", "IPMStatus"]

class IPMStatus:
    """The solver's exit codes."""
    SOLVED = 0
    MAX_ITER = 1
    NUMERICAL = 2
    names = {0: "Solved", 1: "MaxIterations", 2: "NumericalError"}


@njit(cache=True)
def _forward(A, b, beta, x0, g0, w, u, z):
    N = u.shape[0]
    n = A.shape[0]
    for i in range(n):
        z[0, i] = x0[i]
    z[0, n] = g0
    for k in range(N):
        for i in range(n):
            acc = w[k, i] + b[i] * u[k]
            for j in range(n):
                acc += A[i, j] * z[k, j]
            z[k + 1, i] = acc
        z[k + 1, n] = z[k, n] + beta * u[k]


@njit(cache=True)
def _abar_t_times(A, v, out):
    """out = Abar' v for Abar = diag(A, 1)."""
    n = A.shape[0]
    for j in range(n):
        acc = 0.0
        for i in range(n):
            acc += A[i, j] * v[i]
        out[j] = acc
    out[n] = v[n]


@njit(cache=True)
def _qz(Q, z, out):
    m = z.shape[0]
    for i in range(m):
        acc = 0.0
        for j in range(m):
            acc += Q[i, j] * z[j]
        out[i] = acc


@njit(cache=True)
def _factor(A, b, beta, Q, reg, Wu, Wg, Huu, Huz):
    """Backward Riccati recursion of the step's LQ problem: per stage ``Huu`` (the input's
    curvature) and ``Huz`` (its coupling to the state), for the linear passes."""
    N = Wu.shape[0]
    n = A.shape[0]
    m = n + 1
    P = Q.copy()
    P[n, n] += Wg[N - 1]
    PB = np.zeros(m)
    PA = np.zeros((m, m))
    Pn = np.zeros((m, m))
    bb = np.zeros(m)
    for i in range(n):
        bb[i] = b[i]
    bb[n] = beta
    for k in range(N - 1, -1, -1):
        # PB = P bbar; PA = P Abar
        for i in range(m):
            acc = 0.0
            for j in range(m):
                acc += P[i, j] * bb[j]
            PB[i] = acc
            for j in range(n):
                acc2 = 0.0
                for l in range(n):
                    acc2 += P[i, l] * A[l, j]
                PA[i, j] = acc2
            PA[i, n] = P[i, n]
        huu = reg + Wu[k]
        for i in range(m):
            huu += bb[i] * PB[i]
        Huu[k] = huu
        # Huz = bbar' P Abar = PB' Abar
        for j in range(n):
            acc = 0.0
            for i in range(n):
                acc += PB[i] * A[i, j]
            Huz[k, j] = acc
        Huz[k, n] = PB[n]
        if k >= 1:
            # P_k = Q + Wg e e' + Abar' P Abar - Huz' Huz / Huu
            for i in range(m):
                for j in range(i, m):
                    if i < n:
                        acc = 0.0
                        for l in range(n):
                            acc += A[l, i] * PA[l, j]
                    else:
                        acc = PA[n, j]
                    v = Q[i, j] + acc - Huz[k, i] * Huz[k, j] / huu
                    Pn[i, j] = v
                    Pn[j, i] = v
            Pn[n, n] += Wg[k - 1]
            for i in range(m):
                for j in range(m):
                    P[i, j] = Pn[i, j]


@njit(cache=True)
def _direction(A, b, beta, Q, reg, u, z, Huu, Huz, lup, lum, lgp, lgm, sup, sum_, sgp, sgm,
               rup, rum, rgp, rgm, cup, cum, cgp, cgm, du, dz, dsup, dsum, dsgp, dsgm,
               dlup, dlum, dlgp, dlgm):
    """The Newton step for complementarity right-hand sides ``c*`` (the factor is fixed)."""
    N = u.shape[0]
    n = A.shape[0]
    m = n + 1
    kff = np.zeros(N)
    p = np.zeros(m)
    q = np.zeros(m)
    tmp = np.zeros(m)
    # q_N
    _qz(Q, z[N], p)
    p[n] += (lgp[N - 1] - lgm[N - 1] + (cgp[N - 1] + lgp[N - 1] * rgp[N - 1]) / sgp[N - 1]
             - (cgm[N - 1] + lgm[N - 1] * rgm[N - 1]) / sgm[N - 1])
    for k in range(N - 1, -1, -1):
        rho = (reg * u[k] + lup[k] - lum[k] + (cup[k] + lup[k] * rup[k]) / sup[k]
               - (cum[k] + lum[k] * rum[k]) / sum_[k])
        hu = rho + beta * p[n]
        for i in range(n):
            hu += b[i] * p[i]
        kff[k] = -hu / Huu[k]
        if k >= 1:
            _qz(Q, z[k], q)
            q[n] += (lgp[k - 1] - lgm[k - 1] + (cgp[k - 1] + lgp[k - 1] * rgp[k - 1]) / sgp[k - 1]
                     - (cgm[k - 1] + lgm[k - 1] * rgm[k - 1]) / sgm[k - 1])
            _abar_t_times(A, p, tmp)
            for i in range(m):
                p[i] = q[i] + tmp[i] + Huz[k, i] * kff[k]
    for i in range(m):
        dz[0, i] = 0.0
    for k in range(N):
        acc = kff[k]
        for i in range(m):
            acc -= Huz[k, i] * dz[k, i] / Huu[k]
        du[k] = acc
        for i in range(n):
            v = b[i] * acc
            for j in range(n):
                v += A[i, j] * dz[k, j]
            dz[k + 1, i] = v
        dz[k + 1, n] = dz[k, n] + beta * acc
    for k in range(N):
        dsup[k] = -rup[k] - du[k]
        dsum[k] = -rum[k] + du[k]
        dg = dz[k + 1, n]
        dsgp[k] = -rgp[k] - dg
        dsgm[k] = -rgm[k] + dg
        dlup[k] = (cup[k] - lup[k] * dsup[k]) / sup[k]
        dlum[k] = (cum[k] - lum[k] * dsum[k]) / sum_[k]
        dlgp[k] = (cgp[k] - lgp[k] * dsgp[k]) / sgp[k]
        dlgm[k] = (cgm[k] - lgm[k] * dsgm[k]) / sgm[k]


@njit(cache=True)
def _max_step(v, dv, amax):
    for i in range(v.shape[0]):
        if dv[i] < 0.0:
            a = -v[i] / dv[i]
            if a < amax:
                amax = a
    return amax


@njit(cache=True)
def _dual_residual(A, b, beta, Q, reg, u, z, lup, lum, lgp, lgm):
    """max |dL/dM_k| with the costates that zero dL/dz_k (a backward pass), and the size
    of the gradient it is measured against."""
    N = u.shape[0]
    n = A.shape[0]
    m = n + 1
    nu = np.zeros(m)          # nu_k, from nu_N = 0
    tmp = np.zeros(m)
    q = np.zeros(m)
    worst = 0.0
    scale = 0.0
    for k in range(N, 0, -1):
        # nu_{k-1} = Q z_k + e_g (lgp - lgm) + Abar' nu_k
        _qz(Q, z[k], q)
        q[n] += lgp[k - 1] - lgm[k - 1]
        _abar_t_times(A, nu, tmp)
        for i in range(m):
            nu[i] = q[i] + tmp[i]
        # stationarity in M_{k-1}
        r = reg * u[k - 1] + lup[k - 1] - lum[k - 1] + beta * nu[n]
        g = abs(reg * u[k - 1]) + abs(lup[k - 1]) + abs(lum[k - 1]) + abs(beta * nu[n])
        for i in range(n):
            r += b[i] * nu[i]
            g += abs(b[i] * nu[i])
        if abs(r) > worst:
            worst = abs(r)
        if g > scale:
            scale = g
    return worst, scale


@njit(cache=True)
def _ipm(A, b, beta, Q, reg, x0, g0, w, mb, stop, tol, mu_tol, max_iter, u, z):
    N = u.shape[0]
    n = A.shape[0]
    m = n + 1
    Huu = np.zeros(N)
    Huz = np.zeros((N, m))
    dz = np.zeros((N + 1, m))
    du = np.zeros(N)
    dza = np.zeros((N + 1, m))
    dua = np.zeros(N)
    arrs = np.zeros((34, N))
    sup, sum_, sgp, sgm, lup, lum, lgp, lgm = arrs[0], arrs[1], arrs[2], arrs[3], arrs[4], \
        arrs[5], arrs[6], arrs[7]
    rup, rum, rgp, rgm, cup, cum, cgp, cgm = arrs[8], arrs[9], arrs[10], arrs[11], arrs[12], \
        arrs[13], arrs[14], arrs[15]
    dsup, dsum, dsgp, dsgm, dlup, dlum, dlgp, dlgm = arrs[16], arrs[17], arrs[18], arrs[19], \
        arrs[20], arrs[21], arrs[22], arrs[23]
    asup, asum, asgp, asgm, alup, alum, algp, algm = arrs[24], arrs[25], arrs[26], arrs[27], \
        arrs[28], arrs[29], arrs[30], arrs[31]
    Wu, Wg = arrs[32], arrs[33]
    for k in range(N):
        u[k] = 0.0
    _forward(A, b, beta, x0, g0, w, u, z)
    big = 0.0
    for k in range(N):
        if mb[k] > big:
            big = mb[k]
    if stop > big:
        big = stop
    floor = 1e-2 * big
    for k in range(N):
        sup[k] = max(mb[k] - u[k], floor)
        sum_[k] = max(mb[k] + u[k], floor)
        g = z[k + 1, n]
        sgp[k] = max(stop - g, floor)
        sgm[k] = max(stop + g, floor)
        lup[k] = 1.0
        lum[k] = 1.0
        lgp[k] = 1.0
        lgm[k] = 1.0
    n_in = 4.0 * N
    tol_p = tol * (1.0 + big)
    for it in range(max_iter):
        mu = 0.0
        rmax = 0.0
        for k in range(N):
            g = z[k + 1, n]
            rup[k] = u[k] + sup[k] - mb[k]
            rum[k] = -u[k] + sum_[k] - mb[k]
            rgp[k] = g + sgp[k] - stop
            rgm[k] = -g + sgm[k] - stop
            rmax = max(rmax, abs(rup[k]), abs(rum[k]), abs(rgp[k]), abs(rgm[k]))
            mu += sup[k] * lup[k] + sum_[k] * lum[k] + sgp[k] * lgp[k] + sgm[k] * lgm[k]
        mu /= n_in
        rd, gscale = _dual_residual(A, b, beta, Q, reg, u, z, lup, lum, lgp, lgm)
        if rmax <= tol_p and rd <= tol * (1.0 + gscale) and mu <= mu_tol:
            return it, 0
        for k in range(N):
            Wu[k] = lup[k] / sup[k] + lum[k] / sum_[k]
            Wg[k] = lgp[k] / sgp[k] + lgm[k] / sgm[k]
        _factor(A, b, beta, Q, reg, Wu, Wg, Huu, Huz)
        for k in range(N):
            if not (Huu[k] > 0.0) or not math.isfinite(Huu[k]):
                return it, 2
        # predictor (affine scaling)
        for k in range(N):
            cup[k] = -sup[k] * lup[k]
            cum[k] = -sum_[k] * lum[k]
            cgp[k] = -sgp[k] * lgp[k]
            cgm[k] = -sgm[k] * lgm[k]
        _direction(A, b, beta, Q, reg, u, z, Huu, Huz, lup, lum, lgp, lgm, sup, sum_, sgp,
                   sgm, rup, rum, rgp, rgm, cup, cum, cgp, cgm, dua, dza, asup, asum, asgp,
                   asgm, alup, alum, algp, algm)
        a = 1.0
        for v, dv in ((sup, asup), (sum_, asum), (sgp, asgp), (sgm, asgm), (lup, alup),
                      (lum, alum), (lgp, algp), (lgm, algm)):
            a = _max_step(v, dv, a)
        mu_aff = 0.0
        for k in range(N):
            mu_aff += ((sup[k] + a * asup[k]) * (lup[k] + a * alup[k])
                       + (sum_[k] + a * asum[k]) * (lum[k] + a * alum[k])
                       + (sgp[k] + a * asgp[k]) * (lgp[k] + a * algp[k])
                       + (sgm[k] + a * asgm[k]) * (lgm[k] + a * algm[k]))
        mu_aff /= n_in
        sigma = (mu_aff / mu) ** 3 if mu > 0.0 else 0.0
        if sigma > 1.0:
            sigma = 1.0
        sm = sigma * mu
        # corrector
        for k in range(N):
            cup[k] = -sup[k] * lup[k] + sm - asup[k] * alup[k]
            cum[k] = -sum_[k] * lum[k] + sm - asum[k] * alum[k]
            cgp[k] = -sgp[k] * lgp[k] + sm - asgp[k] * algp[k]
            cgm[k] = -sgm[k] * lgm[k] + sm - asgm[k] * algm[k]
        _direction(A, b, beta, Q, reg, u, z, Huu, Huz, lup, lum, lgp, lgm, sup, sum_, sgp,
                   sgm, rup, rum, rgp, rgm, cup, cum, cgp, cgm, du, dz, dsup, dsum, dsgp,
                   dsgm, dlup, dlum, dlgp, dlgm)
        a = 1.0
        for v, dv in ((sup, dsup), (sum_, dsum), (sgp, dsgp), (sgm, dsgm), (lup, dlup),
                      (lum, dlum), (lgp, dlgp), (lgm, dlgm)):
            a = _max_step(v, dv, a)
        a = min(1.0, 0.99 * a)
        for k in range(N):
            u[k] += a * du[k]
            sup[k] += a * dsup[k]
            sum_[k] += a * dsum[k]
            sgp[k] += a * dsgp[k]
            sgm[k] += a * dsgm[k]
            lup[k] += a * dlup[k]
            lum[k] += a * dlum[k]
            lgp[k] += a * dlgp[k]
            lgm[k] += a * dlgm[k]
        for k in range(1, N + 1):
            for i in range(m):
                z[k, i] += a * dz[k, i]
    return max_iter, 1


def solve_moment_programme(ad, bm, c, w, x0, g0, m_bound, stop, *, beta, reg, centring,
                           deg2, tol=1e-9, mu_tol=1e-11, max_iter=100):
    """Solve the moment programme (see the module's docstring). ``ad`` (n x n), ``bm`` (n,)
    or (n, 1), ``c`` (n,): the scaled pile model; ``w`` (N, n) its disturbance; ``beta`` the
    gimbal offset per MN m and step. Returns ``(moments (N,), states (N+1, n), gimbal
    offsets (N+1,), iterations, status)``, status an :class:`IPMStatus` code."""
    A = np.ascontiguousarray(ad, float)
    n = A.shape[0]
    N = np.shape(w)[0]
    if (A.shape != (n, n) or np.shape(w) != (N, n) or np.size(bm) != n or np.size(c) != n
            or np.shape(x0) != (n,) or np.shape(m_bound) != (N,)):
        raise ValueError("solve_moment_programme: ad (n, n), bm and c (n), w (N, n), x0 (n,) "
                         "and m_bound (N,) must agree")
    b = np.ascontiguousarray(np.asarray(bm, float).reshape(n))
    cc = np.asarray(c, float).reshape(n)
    w = np.ascontiguousarray(w, float)
    N = w.shape[0]
    Q = np.zeros((n + 1, n + 1))
    Q[:n, :n] = deg2 * np.outer(cc, cc)
    Q[n, n] = centring
    u = np.zeros(N)
    z = np.zeros((N + 1, n + 1))
    its, status = _ipm(A, b, float(beta), Q, float(reg), np.ascontiguousarray(x0, float),
                       float(g0), w, np.ascontiguousarray(m_bound, float), float(stop),
                       float(tol), float(mu_tol), int(max_iter), u, z)
    return u, z[:, :n].copy(), z[:, n].copy(), int(its), int(status)
