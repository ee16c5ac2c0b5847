"""The lowering: how the winch pays the wire out.

The winch reaches its speed, cruises and stops with a raised-cosine speed ramp: a speed step
would ring the pile's ~1 Hz heave mode, which almost nothing damps (1 m/s at once means
+-60 % tension swings for the rest of the episode). :func:`winch_profile` sizes the ramp from
the speed and the peak acceleration, :func:`winch_payout` gives the wire paid out at any
time; the engine (:mod:`gyro_env.engine.engine`) turns it into the pay-out rate over each step, which
the integrator applies continuously (``P_L0DOT``).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["winch_payout", "winch_profile", "lowering_time_s"]


def winch_payout(t: np.ndarray, distance: np.ndarray, speed: np.ndarray,
                 t_acc: np.ndarray) -> np.ndarray:
    """Wire paid out (m) at times ``t`` (s) since the lowering began, for a winch that
    reaches ``speed`` with a raised-cosine speed ramp of ``t_acc`` s (peak acceleration
    ``pi speed / (2 t_acc)``), cruises, and slows down the same way to stop after
    ``distance`` m. Element-wise over episodes; zero distance pays out nothing."""
    t = np.asarray(t, float)
    out = np.zeros_like(t)
    go = distance > 0.0
    if not np.any(go):
        return out
    v, ta, d, tt = speed[go], t_acc[go], distance[go], t[go]
    t_total = d / v + ta                           # 2 ta + cruise
    ramp = lambda u: 0.5 * v * (u - ta / np.pi * np.sin(np.pi * np.clip(u, 0, ta) / ta))  # noqa: E731
    uu = np.clip(tt, 0.0, None)
    res = np.where(uu < ta, ramp(np.minimum(uu, ta)), 0.5 * v * ta + v * (uu - ta))
    back = t_total - uu
    res = np.where(back < ta, d - ramp(np.clip(back, 0.0, ta)), res)
    out[go] = np.where(uu >= t_total, d, np.minimum(res, d))
    return out


def winch_profile(distance: float, speed: float, accel: float) -> tuple[float, float]:
    """``(cruise speed, ramp time)`` of :func:`winch_payout` for a lowering of ``distance`` m
    at ``speed`` m/s with peak acceleration ``accel`` m/s^2 (a short lowering never reaches
    ``speed``: its peak speed is ``sqrt(2 accel distance / pi)``)."""
    if distance <= 0.0 or speed <= 0.0:
        return 0.0, 0.0
    t_acc = math.pi * speed / (2.0 * accel)
    if distance < speed * t_acc:
        speed = math.sqrt(2.0 * accel * distance / math.pi)
        t_acc = math.pi * speed / (2.0 * accel)
    return speed, t_acc


def lowering_time_s(from_m: float, to_m: float, speed: float, accel: float,
                    params=None) -> float:
    """How long the winch takes to lower the pile from ``from_m`` to ``to_m`` submergence at
    ``speed`` m/s with peak acceleration ``accel`` (the wire to pay out at those
    submergences, :func:`gyro_env.params.wire_length_for`; the ramps included): the one
    composition of a lowering's duration (the evaluation's and the fair benchmark's)."""
    from gyro_env.params import SystemParams, wire_length_for
    p = SystemParams() if params is None else params
    d = wire_length_for(p, to_m)[0] - wire_length_for(p, from_m)[0]
    v, ta = winch_profile(d, speed, accel)
    return d / v + ta if v > 0.0 else 0.0
