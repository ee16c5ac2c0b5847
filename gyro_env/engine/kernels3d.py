"""The 3-D model's kernels for the engine (:class:`gyro_env.engine.engine.Engine` with
``EngineConfig.model3d``): the pile of :mod:`gyro_env.physics.model3d` in a short-crested sea,
stepped, observed and run whole in compiled code -- the only 3-D step loop.

A step does what the 2-D step does (:func:`gyro_env.engine.kernels2d._step_one`), with the model's own
state, plant vector, outputs and observation: the wave phasors are advanced to the end of
the step (:mod:`gyro_env.sea.synthesis`, the same phasors and coefficients as 2-D); at the
undisplaced pile axis a component's phase does not depend on its direction, so the
directional kinematics are the 2-D ones with each component split along its direction
``beta`` (:func:`gyro_env.sea.synthesis.sample_directional`: one pass over the coefficients),
filled in at the RK4 stage times by the same cubic Hermite rows. The memory is that of the
phasors, whatever the episode's length. Then ``n_sub`` RK4 steps of
:func:`gyro_env.physics.model3d.rk4_step3d` with the gimbal torques held (limits and held degrees
of freedom inside), the roll-back of a non-finite state, and :func:`_finish3d`: the outputs
(:func:`gyro_env.physics.model3d.outputs3d`), the observation (:func:`gyro_env.engine.observation.observe3d`),
the reward terms ``w_wire (wire / 2 deg)^2 + w_gripper |F_g|^2 / (5000 kN)^2 + w_rate sum_k
(phidot_k / rate scale)^2 + w_torque sum_k a_k^2`` (``wire`` the wire's angle from vertical)
and termination.

The records (tuples of per-episode arrays, built by the engine):

* ``body = (state (n, 2 nq), pvec, work, prev, s_m, ci, cd, k, sub, torque (n, 2))``
* ``sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu (n, nc, ns), dirs (n, 2, nc):
  cos and sin of each component's direction, raw (n, 2, 2, 3, ns): [start, end] x [x, y]
  x [u, du/dt, d2u/dt2], tab (n, 4, rows, ns): u_x, u_y, a_x, a_y at the stage times, pvr,
  pvi)``
* ``setup = (preview, weights, scal, iscal)``: ``scal = (dt, max torque, ramp, wire limit,
  rate scale, end-stop scale)``, ``iscal = (n_sub, -, wave sensor)``
* ``out = (obs, rew, terms, term, outs (n, N_OUT), eta)``
"""

from __future__ import annotations

import math

from numba import prange

from gyro_env._util.jit import njit
from gyro_env.physics.dynamics import pd_torque
from gyro_env.physics.model3d import N_OUT, outputs3d, rk4_step3d
from gyro_env.engine.observation import GRIPPER_SCALE_N, WIRE_SCALE_RAD, observe3d
from gyro_env.sea.synthesis import (ANCHOR_EVERY, anchor, elevation_rate, fill_rows, ramp_factor, rotate,
    sample_directional)

__all__ = ["SERIES_3D", "N_OUT", "step_serial3d", "step_parallel3d", "observe_one3d",
           "run_serial3d", "run_parallel3d"]

#: recorded per control step by whole runs (:func:`gyro_env.runs.simulation3d.run3d`)
SERIES_3D = ("wire_angle_deg", "wire_inplane_deg", "wire_crossplane_deg", "gripper_force_kN",
             "gripper_x_kN", "gripper_y_kN", "tension_kN", "theta_deg", "chi_deg", "yaw_deg",
             "gimbal1_deg", "gimbal2_deg", "gimbal1_rate", "gimbal2_rate", "surface_elevation_m")


@njit(cache=True)
def _finish3d(i, a2, finite, raw_eta, body, sea, setup, out):
    """Outputs, observation, reward terms and termination of episode ``i`` at its step
    (``a2``: the sum of the squared actions)."""
    state, pvec, _, _, _, _, _, k, sub, _ = body
    pre, pim, _, _, amp, omega, _, _, _, _, _, _, pvr, pvi = sea
    preview, weights, scal, iscal = setup
    obs, rew, terms, term, outs, eta_out = out
    s = state[i]
    o = outs[i]
    t = k[i] * iscal[0] * scal[0]
    ramp, dramp = ramp_factor(t, scal[2])
    outputs3d(s, pvec[i], o)
    eta = raw_eta * ramp
    etad = elevation_rate(pre[i], pim[i], amp[i], omega[i], ramp, dramp)
    eta_out[i, 0] = eta
    eta_out[i, 1] = etad
    observe3d(s, o, sub[i], eta, etad, pre[i], pim[i], pvr[i], pvi[i], t, preview, scal[2],
              iscal[2] != 0, scal[5], scal[4], obs[i])
    n = s.shape[0] // 2
    rr = 0.0
    for q in range(6, n):
        g = s[n + q] / scal[4]
        rr += g * g
    w = o[8] / WIRE_SCALE_RAD
    terms[i, 0] = weights[0] * w * w
    terms[i, 1] = weights[1] * (o[2] * o[2] + o[3] * o[3]) / (GRIPPER_SCALE_N * GRIPPER_SCALE_N)
    terms[i, 2] = weights[2] * rr
    terms[i, 3] = weights[3] * a2
    rew[i] = -(terms[i, 0] + terms[i, 1] + terms[i, 2] + terms[i, 3])
    term[i] = (not finite) or o[8] > scal[3]


@njit(cache=True)
def _step_one3d(i, act, body, sea, setup, out):
    """One control step of episode ``i`` (``act[i]``: one action per ring)."""
    state, pvec, work, prev, s_m, ci, cd, k, _, torque = body
    pre, pim, rre, rim, amp, omega, phase, wk, cu, dirs, raw, tab, _, _ = sea
    scal, iscal = setup[2], setup[3]
    dt = scal[0]
    n_sub = iscal[0]
    h = n_sub * dt
    s = state[i]
    m = s.shape[0]
    a2 = 0.0
    for q in range(m // 2 - 6):                  # the actions, clipped like actuators
        a = min(max(act[i, q], -1.0), 1.0)
        torque[i, q] = a * scal[1]
        a2 += a * a
    # wave kinematics at the end of the step, then at the RK4 stage times in between
    k1 = k[i] + 1
    if k1 % ANCHOR_EVERY == 0:
        anchor(pre[i], pim[i], omega[i], phase[i], k1 * n_sub * dt)
    else:
        rotate(pre[i], pim[i], rre[i], rim[i])
    raw_eta = sample_directional(pre[i], pim[i], amp[i], wk[i], cu[i], dirs[i, 0],
                                 dirs[i, 1], raw[i, 1, 0], raw[i, 1, 1])
    t0 = k[i] * n_sub * dt
    fill_rows(raw[i, 0, 0], raw[i, 1, 0], h, t0, scal[2], tab[i, 0], tab[i, 2])
    fill_rows(raw[i, 0, 1], raw[i, 1, 1], h, t0, scal[2], tab[i, 1], tab[i, 3])
    # the integration: n_sub RK4 steps with the gimbal torques held, limits inside
    for q in range(m):
        prev[i, q] = s[q]
    for r in range(n_sub):
        rk4_step3d(s, pvec[i], torque[i], dt, tab[i], 2 * r, s_m[i], ci[i], cd[i], work[i])
    k[i] = k1
    raw[i, 0] = raw[i, 1]
    # a non-finite state is rolled back and ends the episode
    finite = True
    for q in range(m):
        if not math.isfinite(s[q]):
            finite = False
    if not finite:
        for q in range(m):
            s[q] = prev[i, q]
    _finish3d(i, a2, finite, raw_eta, body, sea, setup, out)


@njit(cache=True)
def step_serial3d(active, act, state, pvec, work, prev, s_m, ci, cd, k, sub, torque, pre,
                  pim, rre, rim, amp, omega, phase, wk, cu, dirs, raw, tab, pvr, pvi, preview,
                  weights, scal, iscal, obs, rew, terms, term, outs, eta):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub, torque)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, dirs, raw, tab, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    for i in range(state.shape[0]):
        if active[i]:
            _step_one3d(i, act, body, sea, setup, out)


@njit(cache=True, parallel=True)
def step_parallel3d(active, act, state, pvec, work, prev, s_m, ci, cd, k, sub, torque, pre,
                    pim, rre, rim, amp, omega, phase, wk, cu, dirs, raw, tab, pvr, pvi, preview,
                    weights, scal, iscal, obs, rew, terms, term, outs, eta):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub, torque)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, dirs, raw, tab, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    for i in prange(state.shape[0]):
        if active[i]:
            _step_one3d(i, act, body, sea, setup, out)


@njit(cache=True)
def observe_one3d(i, state, pvec, work, prev, s_m, ci, cd, k, sub, torque, pre, pim, rre,
                  rim, amp, omega, phase, wk, cu, dirs, raw, tab, pvr, pvi, preview, weights,
                  scal, iscal, obs, rew, terms, term, outs, eta):
    """Sample the kinematics and observe episode ``i`` at its current time (after a reset)."""
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub, torque)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, dirs, raw, tab, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    raw_eta = sample_directional(pre[i], pim[i], amp[i], wk[i], cu[i], dirs[i, 0],
                                 dirs[i, 1], raw[i, 0, 0], raw[i, 0, 1])
    _finish3d(i, 0.0, True, raw_eta, body, sea, setup, out)


@njit(cache=True)
def _run_one3d(i, n_steps, rec_every, pd, kp, kd, act, rec, srec, body, sea, setup, out):
    """A whole episode ``i`` of ``n_steps`` control steps, each ring under its PD
    ``M_k = K_p (pi/2 - phi_k) - K_d phidot_k`` (``pd[i]``; else no torque) computed at the
    start of each control step and held over it, recording :data:`SERIES_3D` and the state
    every ``rec_every`` steps; returns the steps done (fewer if the state became
    non-finite)."""
    state = body[0]
    scal = setup[2]
    outs, eta = out[4], out[5]
    deg = 180.0 / math.pi
    half_pi = 0.5 * math.pi
    j = 0
    for k in range(n_steps + 1):
        s = state[i]
        n = s.shape[0] // 2
        nc = n - 6
        if k % rec_every == 0:
            o = outs[i]
            rec[i, j, 0] = o[8] * deg
            rec[i, j, 1] = o[0] * deg
            rec[i, j, 2] = o[1] * deg
            rec[i, j, 3] = math.sqrt(o[2] * o[2] + o[3] * o[3]) * 1e-3
            rec[i, j, 4] = o[2] * 1e-3
            rec[i, j, 5] = o[3] * 1e-3
            rec[i, j, 6] = o[4] * 1e-3
            rec[i, j, 7] = s[3] * deg
            rec[i, j, 8] = s[4] * deg
            rec[i, j, 9] = s[5] * deg
            for q in range(nc):
                rec[i, j, 10 + q] = (s[6 + q] - half_pi) * deg
                rec[i, j, 12 + q] = s[n + 6 + q]
            rec[i, j, 14] = eta[i, 0]
            for q in range(s.shape[0]):
                srec[i, j, q] = s[q]
            j += 1
        if k == n_steps:
            break
        for q in range(nc):
            act[i, q] = pd_torque(s[6 + q], s[n + 6 + q], kp[i, q], kd[i, q]) / scal[1] \
                if pd[i] else 0.0
        _step_one3d(i, act, body, sea, setup, out)
        if out[3][i]:           # whole runs have no wire limit: only a non-finite state ends
            return k
    return n_steps


@njit(cache=True, parallel=True)
def run_parallel3d(n_steps, rec_every, pd, kp, kd, act, rec, srec, done, state, pvec, work,
                   prev, s_m, ci, cd, k, sub, torque, pre, pim, rre, rim, amp, omega, phase,
                   wk, cu, dirs, raw, tab, pvr, pvi, preview, weights, scal, iscal, obs, rew, terms,
                   term, outs, eta):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub, torque)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, dirs, raw, tab, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    for i in prange(state.shape[0]):
        done[i] = _run_one3d(i, n_steps, rec_every, pd, kp, kd, act, rec, srec, body, sea,
                             setup, out)


@njit(cache=True)
def run_serial3d(n_steps, rec_every, pd, kp, kd, act, rec, srec, done, state, pvec, work,
                 prev, s_m, ci, cd, k, sub, torque, pre, pim, rre, rim, amp, omega, phase,
                 wk, cu, dirs, raw, tab, pvr, pvi, preview, weights, scal, iscal, obs, rew, terms,
                 term, outs, eta):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub, torque)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, dirs, raw, tab, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    for i in range(state.shape[0]):
        done[i] = _run_one3d(i, n_steps, rec_every, pd, kp, kd, act, rec, srec, body, sea,
                             setup, out)

