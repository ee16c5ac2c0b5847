"""Running wave synthesis: the incident wave kinematics computed as an episode goes.

A table of kinematics for 1024 episodes of 300 s would take gigabytes, so each wave
component carries a phasor ``e^{i(omega t + eps)}`` that is advanced by a fixed rotation
every control step (:func:`rotate`) and re-anchored exactly every :data:`ANCHOR_EVERY`
steps (:func:`anchor`); the strip velocities and accelerations are then one small
matrix-vector product (:func:`sample`) with the same depth-factor coefficients as
:meth:`gyro_env.sea.waves.WaveTrain.tables` (:meth:`~gyro_env.sea.waves.WaveTrain.coefficients`,
one source for both), filled in at the RK4 stage times by cubic Hermite interpolation
(:func:`fill_rows`), each row times the build-up :func:`ramp_factor`. Against the simulator's
precomputed tables a locked run agrees to 1e-7 of its range.
"""

from __future__ import annotations

import math

from gyro_env._util.jit import njit

__all__ = ["ANCHOR_EVERY", "ramp_factor", "anchor", "rotate", "sample", "sample_directional",
           "sample_supports", "fill_rows", "fill_positions", "hermite_weights",
           "elevation_rate"]

ANCHOR_EVERY = 64                       # control steps between exact phasor re-anchoring


@njit(cache=True)
def ramp_factor(t, ramp_s):
    """Build-up factor and its time derivative (raised cosine)."""
    if ramp_s <= 0.0 or t >= ramp_s:
        return 1.0, 0.0
    if t <= 0.0:
        return 0.0, 0.0
    w = math.pi / ramp_s
    return 0.5 * (1.0 - math.cos(w * t)), 0.5 * w * math.sin(w * t)


@njit(cache=True)
def anchor(pre, pim, omega, phase, t):
    for c in range(omega.shape[0]):
        a = omega[c] * t + phase[c]
        pre[c] = math.cos(a)
        pim[c] = math.sin(a)


@njit(cache=True)
def rotate(pre, pim, rre, rim):
    for c in range(pre.shape[0]):
        x = pre[c] * rre[c] - pim[c] * rim[c]
        pim[c] = pre[c] * rim[c] + pim[c] * rre[c]
        pre[c] = x


@njit(cache=True)
def sample(pre, pim, amp, wk, cu, raw):
    """Raw (unramped) kinematics at the strips for the current phasors ``p = x + i y``, into
    ``raw``: ``u = sum cu x``, ``du/dt = -sum cu (A1 y - A2 x)``, ``d2u/dt2 = -sum cu (J1 x +
    J2 y)`` with the per-component factors ``wk = (A1, A2, J1, J2) = omega g (cos, sin) lag,
    omega^2 g (cos, sin) lag`` (``g``, ``lag``: the diffraction gain and phase lag, 1 and 0
    without), so only ``cu`` (the largest array) is read; returns the raw elevation."""
    ns = raw.shape[1]
    for j in range(ns):
        raw[0, j] = 0.0
        raw[1, j] = 0.0
        raw[2, j] = 0.0
    eta = 0.0
    for c in range(pre.shape[0]):
        x = pre[c]
        y = pim[c]
        eta += amp[c] * x
        ya = wk[0, c] * y - wk[1, c] * x
        xj = wk[2, c] * x + wk[3, c] * y
        for j in range(ns):
            q = cu[c, j]
            raw[0, j] += q * x
            raw[1, j] -= q * ya
            raw[2, j] -= q * xj
    return eta


@njit(cache=True)
def sample_directional(pre, pim, amp, wk, cu, cosd, sind, rawx, rawy):
    """:func:`sample` for a short-crested sea at the undisplaced pile axis, where a
    component's phase does not depend on its direction: each component's horizontal
    kinematics split along its direction (``cosd``, ``sind`` per component) into ``rawx``
    and ``rawy`` in one pass over ``cu``; the 3-D model's. With ``cosd = 1``, ``sind = 0``
    ``rawx`` is :func:`sample`'s bit for bit (a test holds them so)."""
    ns = rawx.shape[1]
    for j in range(ns):
        for q in range(3):
            rawx[q, j] = 0.0
            rawy[q, j] = 0.0
    eta = 0.0
    for c in range(pre.shape[0]):
        x = pre[c]
        y = pim[c]
        eta += amp[c] * x
        ya = wk[0, c] * y - wk[1, c] * x
        xj = wk[2, c] * x + wk[3, c] * y
        cx = cosd[c]
        sy = sind[c]
        x0, x1, x2 = cx * x, cx * ya, cx * xj
        y0, y1, y2 = sy * x, sy * ya, sy * xj
        for j in range(ns):
            q = cu[c, j]
            rawx[0, j] += q * x0
            rawx[1, j] -= q * x1
            rawx[2, j] -= q * x2
            rawy[0, j] += q * y0
            rawy[1, j] -= q * y1
            rawy[2, j] -= q * y2
    return eta


@njit(cache=True)
def sample_supports(pre, pim, omega, vr, vi, raw):
    """Raw (unramped) motions of a floating vessel for the current phasors ``p = x + i y``,
    into ``raw`` (``(2, channels)``: displacement, rate): ``d = sum vr x + vi y``,
    ``dd/dt = sum w (vi x - vr y)``, with ``vr + i vi`` each component's complex motion
    (:func:`gyro_env.physics.floating.vessel_transfer` times its amplitude; ``(components,
    channels)``)."""
    nch = raw.shape[1]
    for j in range(nch):
        raw[0, j] = 0.0
        raw[1, j] = 0.0
    for c in range(pre.shape[0]):
        x = pre[c]
        y = pim[c]
        wx = omega[c] * x
        wy = omega[c] * y
        for j in range(nch):               # contiguous: the channels of one component
            a = vr[c, j]
            b = vi[c, j]
            raw[0, j] += a * x + b * y
            raw[1, j] += b * wx - a * wy


@njit(cache=True)
def hermite_weights(tau, h):
    """The cubic Hermite basis at ``tau`` in [0, 1] of an interval of length ``h``: the
    weights of the value and the slope at its start and its end, ``(h00, h10 h, h01, h11
    h)`` (:func:`fill_rows` and :func:`fill_positions`)."""
    t2 = tau * tau
    t3 = t2 * tau
    return (2.0 * t3 - 3.0 * t2 + 1.0, (t3 - 2.0 * t2 + tau) * h, 3.0 * t2 - 2.0 * t3,
            (t3 - t2) * h)


@njit(cache=True)
def fill_positions(raw0, raw1, h, t0, ramp_s, rows):
    """Positions at the RK4 stage times of one control step for the channels of ``rows``
    (``(R + 1, channels)``): :func:`fill_rows`' cubic Hermite interpolation of a value from
    its samples and slopes at both ends (``raw[0]``, ``raw[1]``), each row times the ramp
    (the moving supports' rows)."""
    nr = rows.shape[0] - 1
    for r in range(nr + 1):
        tau = r / nr
        ramp, _ = ramp_factor(t0 + r * (h / nr), ramp_s)
        h00, h10, h01, h11 = hermite_weights(tau, h)
        for j in range(rows.shape[1]):
            rows[r, j] = (h00 * raw0[0, j] + h10 * raw0[1, j] + h01 * raw1[0, j]
                          + h11 * raw1[1, j]) * ramp


@njit(cache=True)
def fill_rows(raw0, raw1, h, t0, ramp_s, ku, ka):
    """Kinematics rows at the RK4 stage times ``t0 + r h / R`` (``R = rows - 1``) of one
    control step: the exact samples at both ends, cubic Hermite interpolation between them
    (velocity from its value and slope, acceleration likewise), each row times the ramp.
    At 0.1 s the interpolation error is below 1e-6 of the amplitude at the spectral peak
    and 1e-3 at six times the peak frequency."""
    rows = ku.shape[0] - 1
    ns = ku.shape[1]
    for r in range(rows + 1):
        tau = r / rows
        ramp, _ = ramp_factor(t0 + r * (h / rows), ramp_s)
        if r == 0:
            for j in range(ns):
                ku[0, j] = raw0[0, j] * ramp
                ka[0, j] = raw0[1, j] * ramp
        elif r == rows:
            for j in range(ns):
                ku[r, j] = raw1[0, j] * ramp
                ka[r, j] = raw1[1, j] * ramp
        else:
            h00, h10, h01, h11 = hermite_weights(tau, h)
            for j in range(ns):
                ku[r, j] = (h00 * raw0[0, j] + h10 * raw0[1, j] + h01 * raw1[0, j]
                            + h11 * raw1[1, j]) * ramp
                ka[r, j] = (h00 * raw0[1, j] + h10 * raw0[2, j] + h01 * raw1[1, j]
                            + h11 * raw1[2, j]) * ramp


@njit(cache=True)
def elevation_rate(pre, pim, amp, omega, ramp, dramp):
    """``d(ramp eta)/dt`` for the current phasors."""
    e = 0.0
    r = 0.0
    for c in range(pre.shape[0]):
        e += amp[c] * pre[c]
        r -= amp[c] * omega[c] * pim[c]
    return r * ramp + e * dramp
