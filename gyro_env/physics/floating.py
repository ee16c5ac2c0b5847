"""The pile's supports on a floating vessel: the crane tip and the gripper point moving with
the vessel's first-order motions, and the motion-compensated gripper.

**Motion of a vessel point.** The vessel's six motions per metre of wave amplitude are its
RAOs at the reference point (:class:`gyro_env.physics.vessel.VesselTable`, Capytaine's
``exp(-i w t)`` convention, the wave's phase at the reference point). A point ``r`` of the
vessel (``x`` forward, ``y`` to port, ``z`` up from the reference point) moves by
``u = xi + theta x r`` (translations ``xi``, rotations ``theta``: small, linear). The pile
hangs at ``pile_position_m`` (its axis, ``(x, y)``), the crane tip above it at the crane's
height above the waterline, the gripper point at the gripper's height
(``SystemParams.crane_height_m``, ``gripper_height_m``): the supports are two points of the
vessel on the pile's still axis.

**The 2-D wave plane.** The planar pile lives in the vertical plane of the waves: ``x`` along
the waves' direction of travel, ``z`` up. The vessel lies at ``wave_direction_deg`` to the
waves (the table's convention: the direction the waves travel to, from the bow; 180 head
seas, 90 beam seas from starboard, 0 following seas); a point's motion is projected into the
plane, ``(u . e, u_z)`` with ``e = (cos beta, sin beta, 0)`` in the vessel's axes, and its
component across the plane is dropped (the 3-D model would keep it).

**Phase.** The engine's sea has component ``i``'s elevation ``a_i cos(w_i t + eps_i)`` at
the pile and ``a_i cos(w_i t - k_i X + eps_i)`` a distance ``X`` down-wave, so at the
vessel's reference point, ``d = r_ref - r_pile`` away, its phase is ``eps_i - k_i e . d``.
In the ``exp(-i w t)`` convention the motion is ``Re(RAO a e^{-i(eps - k e.d)} e^{-i w t})``;
with the engine's phasor ``x + i y = e^{i(w t + eps)}`` that is ``a (Re R x + Im R y)`` for
``R = RAO e^{i k e.d}`` (:func:`vessel_transfer`), the same components as the loads, so
motions and loads stay coherent, advanced by the running synthesis
(:func:`gyro_env.sea.synthesis.sample_supports`: the six motions, mapped onto the supports
by the real :func:`lever_map`, which keeps the per-component coefficients to six).

**One-way coupling** (OrcaFlex's "RAO vessel"): the vessel's motion is prescribed; the pile
(about 1.5 kt on the hook) does not move a vessel of about 120 kt displacement. The
pile's weight is in the loading condition (the table's KG).

**The motion-compensated gripper** (``gripper="compensated"``): rollers on hydraulic
cylinders move the contact point horizontally, relative to the vessel, to keep it still in
space: a servo whose stroke ``s`` follows ``s_ref = -g_x`` (the vessel's horizontal motion
at the gripper, from its motion reference unit): the measured motion fed forward and a
first-order position loop of bandwidth ``bandwidth_hz`` on what is left, its speed
saturating at ``stroke_rate_m_s`` and its travel ending at ``+/- stroke_m``
(:func:`compensate`). The contact point is at ``g_x + s``; the gripper's
height moves with the vessel (the cylinders act horizontally). ``gripper="actuated"``: the
same cylinders, their stroke commanded by the agent (the env's second action, ``-1..1`` of
the stroke), followed through the position loop with the same limits (no feedforward).
``gripper="fixed"`` is a gripper bolted to the vessel.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gyro_env._util.jit import njit
from gyro_env.physics.dynamics import (P_DG, P_GRIP_X, P_GRIP_Z, P_KG, P_KW, P_L0, P_LCG,
                                       P_TIP_X, P_TIP_Z)
from gyro_env.params import (SystemParams, check_choice, check_fields, check_number,
                             check_numbers)
from gyro_env.physics.vessel import DOFS, VesselTable, load_vessel

__all__ = ["FloatingSetup", "GRIPPER_MODES", "SUPPORT_NAMES", "CHANNELS",
           "vessel_transfer", "lever_map",
           "point_transfer", "support_motion", "compensate", "support_power", "GRIP_FIXED",
           "GRIP_COMPENSATED", "GRIP_ACTUATED"]

GRIPPER_MODES = ("fixed", "compensated", "actuated")
GRIP_FIXED, GRIP_COMPENSATED, GRIP_ACTUATED = 0.0, 1.0, 2.0
#: the support channels, in the plant vector's order (``dynamics.P_TIP_X`` ...)
SUPPORT_NAMES = ("crane_tip_x", "crane_tip_z", "gripper_x", "gripper_z")
#: the supports, then the vessel's six motions at its reference point (m and rad, the
#: vessel's axes): :func:`support_motion`'s columns (the running synthesis carries the six
#: motions and maps them onto the supports, :func:`lever_map`)
CHANNELS = SUPPORT_NAMES + DOFS


def _vessel(name: str, value):
    if isinstance(value, VesselTable):
        return value
    if isinstance(value, (str, Path)):
        return value
    raise TypeError(f"{name} must be a shipped vessel's name ('box230'), a path to an RAO "
                    f"table or a VesselTable; got {value!r}")


@dataclass(frozen=True, eq=False)
class FloatingSetup:
    """An installation from a floating vessel (see the module docstring).

    Args:
        vessel: the RAO table: a shipped vessel's name (``"box230"``), a path to a table in
            the documented CSV format, or a :class:`~gyro_env.physics.vessel.VesselTable`.
        wave_direction_deg: the waves' direction of travel relative to the bow (deg;
            180 head seas, 90 beam seas from starboard); it must lie in the table's
            directions (the port side mirrored onto the starboard one).
        pile_position_m: the pile's axis from the vessel's reference point, ``(x forward,
            y to port)`` in m: by default 60 m aft of midships, 33 m to starboard (the hull's
            25 m half-beam, the gripper's reach and the pile's radius).
        motion_scale: the vessel's motion times this (1: the table's; 0: a vessel that does
            not move, which is the jack-up bit for bit).
        gripper: ``"fixed"`` (to the vessel), ``"compensated"`` (the servo above) or
            ``"actuated"`` (its stroke the env's second action).
        stroke_m: the compensator's travel either side of its centre (m).
        stroke_rate_m_s: its largest speed (m/s).
        bandwidth_hz: its loop's bandwidth (Hz).
    """

    vessel: str | Path | VesselTable = "box230"
    wave_direction_deg: float = 180.0
    pile_position_m: tuple = (-60.0, -33.0)
    motion_scale: float = 1.0
    gripper: str = "fixed"
    stroke_m: float = 2.0
    stroke_rate_m_s: float = 1.0
    bandwidth_hz: float = 1.0

    def __post_init__(self) -> None:
        check_fields(self, _CHECKS)
        table = self.vessel if isinstance(self.vessel, VesselTable) else _load(str(self.vessel))
        object.__setattr__(self, "_table", table)
        table.rao_at(1.0, self.wave_direction_deg)         # a direction the table covers

    @property
    def table(self) -> VesselTable:
        return self._table

    def _key(self) -> tuple:
        # a VesselTable (arrays: no == or hash of its own) counts by identity, a name or a
        # path by value
        v = self.vessel
        return ((id(v),) if isinstance(v, VesselTable) else (str(v),)) + tuple(
            getattr(self, f) for f in _CHECKS if f != "vessel")

    def __eq__(self, other) -> bool:
        if not isinstance(other, FloatingSetup):
            return NotImplemented
        if isinstance(self.vessel, VesselTable) or isinstance(other.vessel, VesselTable):
            return self.vessel is other.vessel and self._key()[1:] == other._key()[1:]
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    @property
    def compensated(self) -> bool:
        return self.gripper == "compensated"

    @property
    def actuated(self) -> bool:
        return self.gripper == "actuated"

    def servo(self, row_dt: float) -> np.ndarray:
        """The gripper's settings for :func:`compensate`: ``(mode, stroke, rate limit per
        row, the loop's decay over a row)`` for rows ``row_dt`` apart."""
        mode = {"fixed": GRIP_FIXED, "compensated": GRIP_COMPENSATED,
                "actuated": GRIP_ACTUATED}[self.gripper]
        return np.array([mode, self.stroke_m, self.stroke_rate_m_s * row_dt,
                         math.exp(-2.0 * math.pi * self.bandwidth_hz * row_dt)])


@functools.lru_cache(maxsize=8)
def _load(name: str) -> VesselTable:
    return load_vessel(name)


_CHECKS = {
    "vessel": _vessel,
    "wave_direction_deg": functools.partial(check_number, low=-360.0, strict=False,
                                            high=360.0, what=" (deg; 180: head seas)"),
    "pile_position_m": functools.partial(check_numbers, length=2, low=-500.0, strict=False,
                                         high=500.0, what=" ((x, y) from the vessel's "
                                                          "reference point, m)"),
    "motion_scale": functools.partial(check_number, strict=False, high=10.0),
    "gripper": functools.partial(check_choice, choices=GRIPPER_MODES),
    "stroke_m": functools.partial(check_number, high=10.0, what=" (m)"),
    "stroke_rate_m_s": functools.partial(check_number, high=10.0, what=" (m/s)"),
    "bandwidth_hz": functools.partial(check_number, high=10.0, what=" (Hz)"),
}


def point_transfer(rao: np.ndarray, point_m) -> np.ndarray:
    """The complex motion ``xi + theta x r`` of the vessel point ``r = point_m`` (3,) per
    metre of wave amplitude, from the six RAOs ``rao`` (``(..., 6)``); ``(..., 3)``."""
    r = np.asarray(point_m, float)
    return rao[..., :3] + np.cross(rao[..., 3:], r)


def vessel_transfer(setup: FloatingSetup, omega: np.ndarray, k: np.ndarray) -> np.ndarray:
    """The vessel's six motions at its reference point per metre of wave amplitude,
    ``(6, n)`` complex for components ``omega`` (rad/s) of wave numbers ``k`` (1/m), each
    component's phase moved from the reference point to the pile (the module docstring):
    the motion is ``a (Re R x + Im R y)`` for the engine's phasor ``x + i y``; times
    ``motion_scale``."""
    beta = math.radians(setup.wave_direction_deg)
    rao = setup.table.rao_at(np.asarray(omega, float), setup.wave_direction_deg)
    xp, yp = setup.pile_position_m
    # k e . (r_ref - r_pile), the reference point at the origin
    shift = np.exp(-1j * np.asarray(k, float) * (xp * math.cos(beta) + yp * math.sin(beta)))
    return rao.T * shift * setup.motion_scale


def lever_map(setup: FloatingSetup, params: SystemParams) -> np.ndarray:
    """The real ``(4, 6)`` map from the vessel's six motions to the supports' displacements
    in the wave plane (rows :data:`SUPPORT_NAMES`): a point ``r`` moves by ``xi + theta x
    r``, of which ``e . (xi + theta x r) = e . xi + theta . (r x e)`` along the waves and
    ``xi_z + theta_x r_y - theta_y r_x`` up."""
    beta = math.radians(setup.wave_direction_deg)
    e = np.array([math.cos(beta), math.sin(beta), 0.0])
    xp, yp = setup.pile_position_m
    rows = []
    for height in (params.crane_height_m, params.gripper_height_m):
        r = np.array([xp, yp, height])
        rows.append(np.r_[e, np.cross(r, e)])
        rows.append([0.0, 0.0, 1.0, yp, -xp, 0.0])
    return np.array(rows)


def support_motion(setup: FloatingSetup, params: SystemParams, train, t) -> np.ndarray:
    """The supports' displacements and the vessel's motions ``(len(t), 10)`` (m, rad;
    :data:`CHANNELS`) in a wave train at times ``t``, by the direct sum over its components,
    ramped like the sea (for checks and plots; the engine synthesizes the same as it
    runs)."""
    t = np.atleast_1d(np.asarray(t, float))
    six = vessel_transfer(setup, train.omega, train.k)
    r = np.vstack([lever_map(setup, params) @ six, six]) * train.amplitude
    ph = np.outer(t, train.omega) + train.phase
    return (np.cos(ph) @ r.real.T + np.sin(ph) @ r.imag.T) * train.ramp(t)[:, None]


@njit(cache=True)
def compensate(sup, stroke, servo):
    """The gripper's cylinders over one control step's support rows ``sup`` (``(rows, 4)``,
    the vessel's motion; rows equally spaced): the stroke ``stroke[0]`` (m, carried from step
    to step) follows its reference -- compensating, ``-sup[r, 2]``, with the vessel's motion
    over a row fed forward (the motion reference unit's); actuated, the command
    ``stroke[1]`` (-1..1) times the stroke, without -- the rest corrected by the first-order
    position loop, the speed limited and the travel stopped at the stroke's ends (``servo``
    from :meth:`FloatingSetup.servo`), and the contact point ``sup[r, 2] + s`` replaces the
    gripper's row; returns the stroke at the end of the step. Row 0 is the step's start,
    where the stroke is the one carried."""
    lim, rate, decay = servo[1], servo[2], servo[3]
    actuated = servo[0] == GRIP_ACTUATED
    s = stroke[0]
    g0 = sup[0, 2]
    sup[0, 2] += s
    for r in range(1, sup.shape[0]):
        g = sup[r, 2]
        ref = stroke[1] * lim if actuated else -g
        if ref > lim:
            ref = lim
        elif ref < -lim:
            ref = -lim
        # the feedforward (the stroke against the vessel's motion over the row), then the
        # position loop's correction of what is left
        ff = 0.0 if actuated else -(g - g0)
        g0 = g
        ds = ff + (ref - s - ff) * (1.0 - decay)
        if ds > rate:
            ds = rate
        elif ds < -rate:
            ds = -rate
        s += ds
        if s > lim:
            s = lim
        elif s < -lim:
            s = -lim
        sup[r, 2] += s
    stroke[0] = s
    return s


@njit(cache=True)
def support_power(s, p, vel):
    """``dV/dt`` at fixed pile coordinates (W): the power the moving supports put into the
    pile, for support velocities ``vel = (tip x, tip z, gripper x, gripper z)`` (m/s) at the
    supports' positions in ``p``. Without dissipation the system's energy changes by its
    integral (Lagrange: ``dE/dt = dV/dt`` for ``L = T - V(q, t)``)."""
    x, z, th = s[0], s[1], s[2]
    st, ct = math.sin(th), math.cos(th)
    lcg = p[P_LCG]
    hx = x - lcg * st - p[P_TIP_X]
    hz = z + lcg * ct - p[P_TIP_Z]
    lw = math.sqrt(hx * hx + hz * hz)
    le = lw - p[P_L0]
    f = p[P_KW] * le / lw if le > 0.0 else 0.0
    tt = st / ct
    fg = p[P_KG] * (x - p[P_GRIP_X] + (p[P_DG] + z - p[P_GRIP_Z]) * tt)
    return -(f * hx * vel[0] + f * hz * vel[1] + fg * vel[2] + fg * tt * vel[3])
