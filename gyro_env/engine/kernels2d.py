"""The 2-D model's kernels for the engine (:class:`gyro_env.engine.engine.Engine` with the planar
pile, :data:`gyro_env.engine.models.PLANAR`): the pile of :mod:`gyro_env.physics.dynamics` in a
long-crested sea, stepped, observed and run whole in compiled code -- the only 2-D step loop
(the 3-D model's are in :mod:`gyro_env.engine.kernels3d`).

A step: the wave phasors advanced to the end of the step (:mod:`gyro_env.sea.synthesis`), the
strip kinematics filled in at the RK4 stage times, ``n_sub`` RK4 steps of
:func:`gyro_env.physics.dynamics.advance` with the gimbal torque held, the roll-back of a non-finite
state, then :func:`_finish`: the outputs, the observation, the reward terms and termination.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from gyro_env._util.jit import njit
from gyro_env.physics.dynamics import (HALF_PI, N_SUPPORTS, P_SUPPORTS, advance,
    moment_tracking_torque, outputs, pd_torque)
from gyro_env.physics.floating import compensate
from gyro_env.engine.observation import GRIPPER_SCALE_N, WIRE_SCALE_RAD, observe
from gyro_env.sea.synthesis import (ANCHOR_EVERY, anchor, elevation_rate, fill_rows, ramp_factor, rotate,
    fill_positions, sample, sample_supports)

__all__ = ["CTRL_ZERO", "CTRL_PD", "CTRL_MOMENT", "RUN_SERIES", "pd_action"]




# The kernels take the engine's arrays grouped into four records (tuples of arrays, one row
# per episode; built by Engine._records):
#   body  = (state, pvec, work, prev, s_m, ci, cd, k, sub)   the pile, its plant vector,
#            RK4 scratch, the state before the step, the Morison strips, step count, depth
#   sea   = (pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi)   the
#            wave phasors, their per-step rotation, the kinematics coefficients and rows,
#            the preview phasors (gyro_env.sea.synthesis)
#   setup = (preview, weights, scal, iscal)   preview horizons, reward weights, the scalars
#            (dt, max torque, ramp, wire limit, rate scale, end-stop scale) and integers
#            (n_sub, gimbal-only, wave sensor)
#   out   = (obs, rew, terms, term, outs, eta)   what a step leaves for the environment
#   ves   = (vr, vi, lever, rawv, rs, sup, stroke, mru, vinfo, servo)   the moving supports
#            (a floating vessel): each component's complex six motions, the real map from
#            the six motions to the four supports (gyro_env.physics.floating.lever_map), the
#            raw samples [start, end of step] x [displacement, rate] of the six motions and
#            of the supports, the supports' positions at the RK4 stage times (the gripper's
#            with its stroke), the compensator's stroke, what the vessel's motion reference
#            unit reads at the gripper, the floating model's info table (its entries in
#            models.VESSEL_INFO's order), the compensator's settings. On a jack-up the channel axes are empty
#            (zero size): the same compiled code, the supports never touched.


@njit(cache=True)
def _place(i, sup, stroke, mru, vinfo, row, p):
    """The supports at support row ``row`` into the plant vector, the vessel's own position
    at the gripper (the stroke taken off) as its motion reference unit reads it, and the
    first entries of ``info``'s table (``models.VESSEL_INFO``)."""
    for j in range(N_SUPPORTS):
        p[P_SUPPORTS + j] = sup[i, row, j]
    mru[i, 0] = sup[i, row, 2] - stroke[i, 0]
    mru[i, 1] = sup[i, row, 3]
    mru[i, 4] = stroke[i, 0]
    vinfo[i, 0] = sup[i, row, 0]
    vinfo[i, 1] = sup[i, row, 1]
    vinfo[i, 2] = mru[i, 0]
    vinfo[i, 3] = mru[i, 1]
    vinfo[i, 4] = stroke[i, 0]


@njit(cache=True)
def _sample_vessel(i, pre, pim, omega, ves, end, ramp, dramp):
    """The vessel's six motions and the supports' displacements and rates (raw) at the
    current phasors into sample ``end`` (0: start of the step, 1: its end); the six motions
    and the MRU's rates at the gripper, ramped, for the observation and ``info``."""
    vr, vi, lever, rawv, rs, _, _, mru, vinfo, _ = ves
    six = rawv[i, end]
    sample_supports(pre, pim, omega, vr[i], vi[i], six)
    out = rs[i, end]
    for q in range(2):
        for j in range(N_SUPPORTS):
            v = 0.0
            for m in range(six.shape[1]):
                v += lever[j, m] * six[q, m]
            out[q, j] = v
    mru[i, 2] = out[1, 2] * ramp + out[0, 2] * dramp      # d(ramp g)/dt
    mru[i, 3] = out[1, 3] * ramp + out[0, 3] * dramp
    for m in range(3):                  # the six motions, rotations in degrees
        vinfo[i, 5 + m] = six[0, m] * ramp
        vinfo[i, 8 + m] = math.degrees(six[0, 3 + m] * ramp)


@njit(cache=True)
def _support_rows(i, t0, h, ramp_s, pre, pim, omega, ves, p):
    """The moving supports over the coming step: the vessel sampled at its end, the
    supports' positions at the stage times, the compensator's stroke; leaves the supports
    at the step's end in ``p``."""
    rs, sup, stroke, mru, vinfo, servo = ves[4], ves[5], ves[6], ves[7], ves[8], ves[9]
    ramp, dramp = ramp_factor(t0 + h, ramp_s)
    _sample_vessel(i, pre, pim, omega, ves, 1, ramp, dramp)
    fill_positions(rs[i, 0], rs[i, 1], h, t0, ramp_s, sup[i])
    if servo[0] > 0.0:
        compensate(sup[i], stroke[i], servo)
    _place(i, sup, stroke, mru, vinfo, sup.shape[1] - 1, p)


@njit(cache=True)
def _supports_now(i, t, ramp_s, pre, pim, omega, ves, p):
    """The supports at the current time without stepping (a reset, a new submergence)."""
    rs, sup, stroke, mru, vinfo = ves[4], ves[5], ves[6], ves[7], ves[8]
    ramp, dramp = ramp_factor(t, ramp_s)
    _sample_vessel(i, pre, pim, omega, ves, 0, ramp, dramp)
    last = sup.shape[1] - 1
    for j in range(N_SUPPORTS):
        sup[i, last, j] = rs[i, 0, 0, j] * ramp
    sup[i, last, 2] += stroke[i, 0]
    _place(i, sup, stroke, mru, vinfo, last, p)


@njit(cache=True)
def _finish(i, a, finite, raw_eta, body, sea, setup, out, mru):
    """Outputs, observation, reward terms and termination of episode ``i`` at its step
    (``mru``: what a floating vessel's motion reference unit reads, empty on a jack-up)."""
    state, pvec, _, _, _, _, _, k, sub = body
    pre, pim, _, _, amp, omega, _, _, _, _, _, _, pvr, pvi = sea
    preview, weights, scal, iscal = setup
    obs, rew, terms, term, outs, eta_out = out
    s = state[i]
    p = pvec[i]
    t = k[i] * iscal[0] * scal[0]
    ramp, dramp = ramp_factor(t, scal[2])
    wire, fg, ten, mc = outputs(s, p)
    outs[i, 0] = wire
    outs[i, 1] = fg
    outs[i, 2] = ten
    outs[i, 3] = mc
    eta = raw_eta * ramp
    etad = elevation_rate(pre[i], pim[i], amp[i], omega[i], ramp, dramp)
    eta_out[i, 0] = eta
    eta_out[i, 1] = etad
    observe(s, p, wire, fg, sub[i], eta, etad, pre[i], pim[i], pvr[i], pvi[i], t, preview,
            scal[2], iscal[1] != 0, iscal[2] != 0, scal[4], mru, obs[i])
    # the reward: -(w_wire (wire/2 deg)^2 + w_gripper (F_g/5000 kN)^2
    #               + w_rate (phidot/rate scale)^2 + w_torque a^2)
    w = wire / WIRE_SCALE_RAD
    f = fg / GRIPPER_SCALE_N
    g = s[7] / scal[4]
    terms[i, 0] = weights[0] * w * w
    terms[i, 1] = weights[1] * f * f
    terms[i, 2] = weights[2] * g * g
    terms[i, 3] = weights[3] * a * a
    rew[i] = -(terms[i, 0] + terms[i, 1] + terms[i, 2] + terms[i, 3])
    term[i] = (not finite) or abs(wire) > scal[3]


@njit(cache=True)
def _begin(i, act, body, sea, setup):
    """The start of a control step of episode ``i``: its action clipped like an actuator,
    the wave phasors advanced to the end of the step and the kinematics filled in at the
    RK4 stage times; returns the action and the raw elevation at the step's end."""
    k = body[7]
    pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, _, _ = sea
    scal, iscal = setup[2], setup[3]
    dt = scal[0]
    n_sub = iscal[0]
    a = act[i]
    if a > 1.0:
        a = 1.0
    elif a < -1.0:
        a = -1.0
    k1 = k[i] + 1
    if k1 % ANCHOR_EVERY == 0:
        anchor(pre[i], pim[i], omega[i], phase[i], k1 * n_sub * dt)
    else:
        rotate(pre[i], pim[i], rre[i], rim[i])
    raw_eta = sample(pre[i], pim[i], amp[i], wk[i], cu[i], raw[i, 1])
    fill_rows(raw[i, 0], raw[i, 1], n_sub * dt, k[i] * n_sub * dt, scal[2], ku[i], ka[i])
    return a, raw_eta


@njit(cache=True)
def _integrate(i, a, body, sea, setup, sup):
    """``n_sub`` RK4 steps of episode ``i`` with the gimbal torque held (limits inside) and
    the supports at the rows ``sup`` (empty: still); a non-finite state is rolled back;
    returns whether the state stayed finite."""
    state, pvec, work, prev, s_m, ci, cd, k, _ = body
    raw, ku, ka = sea[9], sea[10], sea[11]
    scal, iscal = setup[2], setup[3]
    s = state[i]
    for q in range(8):
        prev[i, q] = s[q]
    advance(s, pvec[i], a * scal[1], scal[0], iscal[0], ku[i], ka[i], 0, s_m[i], ci[i], cd[i],
            work[i], sup)
    k[i] += 1
    for q in range(3):
        for j in range(raw.shape[3]):
            raw[i, 0, q, j] = raw[i, 1, q, j]
    finite = True
    for q in range(8):
        if not math.isfinite(s[q]):
            finite = False
    if not finite:
        for q in range(8):
            s[q] = prev[i, q]
    return finite


_STILL = np.zeros((0, 0))          # no support rows: a jack-up's still supports
_NO_MRU = np.zeros(0)


@njit(cache=True)
def _step_one(i, act, body, sea, setup, out):
    """One control step of episode ``i`` on a jack-up: the physics of a step, in one place
    (:func:`_step_floating` adds the moving supports to the same pieces)."""
    a, raw_eta = _begin(i, act, body, sea, setup)
    finite = _integrate(i, a, body, sea, setup, _STILL)
    _finish(i, a, finite, raw_eta, body, sea, setup, out, _NO_MRU)


@njit(cache=True)
def _step_floating(i, act, body, sea, setup, out, ves):
    """One control step of episode ``i`` from a floating vessel: :func:`_step_one` with the
    supports' rows synthesized for the step (the vessel sampled at its end, the
    compensator's stroke) and the vessel's motion reference unit observed."""
    pre, pim, omega = sea[0], sea[1], sea[5]
    scal, iscal = setup[2], setup[3]
    h = iscal[0] * scal[0]
    a, raw_eta = _begin(i, act, body, sea, setup)
    _support_rows(i, body[7][i] * h, h, scal[2], pre[i], pim[i], omega[i], ves, body[1][i])
    finite = _integrate(i, a, body, sea, setup, ves[5][i])
    rawv, rs = ves[3], ves[4]
    for q in range(2):
        for j in range(rawv.shape[3]):
            rawv[i, 0, q, j] = rawv[i, 1, q, j]
        for j in range(rs.shape[3]):
            rs[i, 0, q, j] = rs[i, 1, q, j]
    _finish(i, a, finite, raw_eta, body, sea, setup, out, ves[7][i])


# The entry points take the records' arrays flat (Engine._flat): numba types a tuple of
# arrays passed from Python several microseconds slower than the arrays themselves, which
# is a third of the single env's step; inside, they are grouped again.

@njit(cache=True)
def _step_serial(active, act, state, pvec, work, prev, s_m, ci, cd, k, sub, pre, pim, rre,
                 rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi, preview, weights,
                 scal, iscal, obs, rew, terms, term, outs, eta):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    for i in range(state.shape[0]):
        if active[i]:
            _step_one(i, act, body, sea, setup, out)


@njit(cache=True, parallel=True)
def _step_parallel(active, act, state, pvec, work, prev, s_m, ci, cd, k, sub, pre, pim, rre,
                   rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi, preview, weights,
                   scal, iscal, obs, rew, terms, term, outs, eta):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    for i in prange(state.shape[0]):
        if active[i]:
            _step_one(i, act, body, sea, setup, out)


# The floating vessel's entry points: the same with the vessel's record after the rest (a
# jack-up's steps do not carry it: ten more arguments and a bigger tuple through the calls
# cost its single step about 2 us, 8 %).

@njit(cache=True)
def _step_serial_floating(active, act, state, pvec, work, prev, s_m, ci, cd, k, sub, pre,
                          pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi,
                          preview, weights, scal, iscal, obs, rew, terms, term, outs, eta,
                          vr, vi, lever, rawv, rs, sup, stroke, mru, vinfo, servo):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    ves = (vr, vi, lever, rawv, rs, sup, stroke, mru, vinfo, servo)
    for i in range(state.shape[0]):
        if active[i]:
            _step_floating(i, act, body, sea, setup, out, ves)


@njit(cache=True, parallel=True)
def _step_parallel_floating(active, act, state, pvec, work, prev, s_m, ci, cd, k, sub, pre,
                            pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi,
                            preview, weights, scal, iscal, obs, rew, terms, term, outs, eta,
                            vr, vi, lever, rawv, rs, sup, stroke, mru, vinfo, servo):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    ves = (vr, vi, lever, rawv, rs, sup, stroke, mru, vinfo, servo)
    for i in prange(state.shape[0]):
        if active[i]:
            _step_floating(i, act, body, sea, setup, out, ves)


@njit(cache=True)
def _observe_one(i, body, sea, setup, out):
    """Sample the kinematics and observe episode ``i`` at its current time without stepping
    (after a reset or a change of submergence); the reward terms are those of the state."""
    pre, pim, _, _, amp, _, _, wk, cu, raw, _, _, _, _ = sea
    raw_eta = sample(pre[i], pim[i], amp[i], wk[i], cu[i], raw[i, 0])
    _finish(i, 0.0, True, raw_eta, body, sea, setup, out, _NO_MRU)


@njit(cache=True)
def _observe_floating(i, body, sea, setup, out, ves):
    """:func:`_observe_one` from a floating vessel: the supports placed at the current
    time first."""
    pre, pim, _, _, amp, omega, _, wk, cu, raw, _, _, _, _ = sea
    raw_eta = sample(pre[i], pim[i], amp[i], wk[i], cu[i], raw[i, 0])
    t = body[7][i] * setup[3][0] * setup[2][0]
    _supports_now(i, t, setup[2][2], pre[i], pim[i], omega[i], ves, body[1][i])
    _finish(i, 0.0, True, raw_eta, body, sea, setup, out, ves[7][i])


CTRL_ZERO, CTRL_PD, CTRL_MOMENT = 0, 1, 2   # the whole-run kernels' controllers
RUN_SERIES = ("pile_angle_deg", "wire_angle_deg", "gripper_force_kN", "cmg_moment_kNm",
              "gimbal_angle_deg", "gimbal_rate_rad_s", "surface_elevation_m", "torque_Nm",
              "wire_tension_kN")


@njit(cache=True)
def _run_one(i, n_steps, rec_every, kind, kp, kd, m_ref, ref_every, act, rec, body, sea,
             setup, out):
    """A whole episode ``i`` of ``n_steps`` control steps with its controller inside the
    compiled loop (``CTRL_PD``: :func:`gyro_env.physics.dynamics.pd_torque` on the state;
    ``CTRL_MOMENT``: :func:`gyro_env.physics.dynamics.moment_tracking_torque` of the moment history
    ``m_ref[i]``, one value per ``ref_every`` steps; else no torque), recording
    :data:`RUN_SERIES` every ``rec_every`` steps; returns the steps done (fewer if the
    state became non-finite)."""
    state, pvec = body[0], body[1]
    scal = setup[2]
    outs, eta = out[4], out[5]
    dt = scal[0] * setup[3][0]
    j = 0
    for k in range(n_steps + 1):
        s = state[i]
        if kind[i] == CTRL_PD:
            m = pd_torque(s[3], s[7], kp[i], kd[i])
        elif kind[i] == CTRL_MOMENT:
            m = moment_tracking_torque(s, pvec[i], m_ref[i, min(k // ref_every,
                                                                m_ref.shape[1] - 1)], dt)
        else:
            m = 0.0
        if k % rec_every == 0:
            rec[i, j, 0] = math.degrees(s[2])
            rec[i, j, 1] = math.degrees(outs[i, 0])
            rec[i, j, 2] = outs[i, 1] * 1e-3
            rec[i, j, 3] = outs[i, 3] * 1e-3
            rec[i, j, 4] = math.degrees(s[3] - HALF_PI)
            rec[i, j, 5] = s[7]
            rec[i, j, 6] = eta[i, 0]
            rec[i, j, 7] = m
            rec[i, j, 8] = outs[i, 2] * 1e-3
            j += 1
        if k == n_steps:
            break
        act[i] = m / scal[1]
        _step_one(i, act, body, sea, setup, out)
        if out[3][i]:           # whole runs have no wire limit: only a non-finite state ends
            return k
    return n_steps


@njit(cache=True, parallel=True)
def _run_parallel(n_steps, rec_every, kind, kp, kd, m_ref, ref_every, act, rec, done, state,
                  pvec, work, prev,
                  s_m, ci, cd, k, sub, pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku,
                  ka, pvr, pvi, preview, weights, scal, iscal, obs, rew, terms, term, outs,
                  eta):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    for i in prange(state.shape[0]):
        done[i] = _run_one(i, n_steps, rec_every, kind, kp, kd, m_ref, ref_every, act, rec,
                           body, sea, setup, out)


@njit(cache=True)
def _run_serial(n_steps, rec_every, kind, kp, kd, m_ref, ref_every, act, rec, done, state,
                pvec, work, prev,
                  s_m, ci, cd, k, sub, pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku,
                  ka, pvr, pvi, preview, weights, scal, iscal, obs, rew, terms, term, outs,
                  eta):
    body = (state, pvec, work, prev, s_m, ci, cd, k, sub)
    sea = (pre, pim, rre, rim, amp, omega, phase, wk, cu, raw, ku, ka, pvr, pvi)
    setup = (preview, weights, scal, iscal)
    out = (obs, rew, terms, term, outs, eta)
    for i in range(state.shape[0]):
        done[i] = _run_one(i, n_steps, rec_every, kind, kp, kd, m_ref, ref_every, act, rec,
                           body, sea, setup, out)


# ---------------------------------------------------------------------------------------


def pd_action(state: np.ndarray, gains: tuple, max_torque_Nm: float) -> np.ndarray:
    """The gimbal PD ``M_phi = K_p (pi/2 - phi) - K_d phidot`` on states ``(n, 8)``, as env
    actions (torque / ``max_torque_Nm``): the reward baseline's shadow controller."""
    kp, kd = gains
    return pd_torque(np.ascontiguousarray(state[:, 3]), np.ascontiguousarray(state[:, 7]),
                     kp, kd) / max_torque_Nm


