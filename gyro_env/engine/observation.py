"""What the agent observes: the scaled observation vectors of ``MonopileCMG-v1`` / ``-v0``
(:func:`observe`) and of ``MonopileCMG3D-v0`` (:func:`observe3d`).

Each entry is scaled to order one (the env card in :mod:`gyro_env.envs.monopile` has the table)::

    pile tilt / 2 deg, pile tilt rate / (1 deg/s), x / 1 m, xdot / (0.5 m/s),
    (phi - pi/2) / end stop, phidot / rate scale, wire angle / 2 deg,
    gripper force / 5000 kN, submergence / 30 m
    [, vessel x, z at the gripper / 1 m, their rates / (1 m/s), the gripper's stroke / 1 m]
                                                                    (floating)
    [, eta / 1 m, deta/dt / (1 m/s), eta(t + tau_j) / 1 m ...]

``gimbal_only_obs`` zeroes the pile entries :data:`PILE_ONLY` (the thesis' sensor set).
The 3-D layout (:data:`OBS_BASE_3D`, then per ring its gimbal offset and rate, then the wave
entries) uses the same scales for the same quantities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gyro_env._util.jit import njit

from gyro_env.physics.dynamics import HALF_PI, P_STOP
from gyro_env.sea.synthesis import ramp_factor

__all__ = ["OBS_BASE", "OBS_VESSEL", "PILE_ONLY", "WIRE_SCALE_RAD", "RATE_SCALE_RAD_S", "GRIPPER_SCALE_N",
           "SUBMERGENCE_SCALE_M", "XDOT_SCALE_M_S", "YAW_SCALE_RAD", "ObsLayout", "obs_layout",
           "obs_names", "observe", "observe_preview", "OBS_BASE_3D", "obs_names_3d",
           "obs_layout_3d", "observe3d"]

OBS_BASE = ("pile_angle", "pile_rate", "x", "xdot", "gimbal_offset", "gimbal_rate",
            "wire_angle", "gripper_force", "submergence")
#: what a floating vessel adds after OBS_BASE: its motion reference unit's reading (the
#: vessel's own motion at the gripper in the wave plane, the stroke not included), then the
#: gripper's stroke
OBS_VESSEL = ("vessel_gripper_x", "vessel_gripper_z", "vessel_gripper_xdot",
              "vessel_gripper_zdot", "gripper_stroke")
PILE_ONLY = (0, 1, 2, 3, 6, 7)          # zeroed by gimbal_only_obs
WIRE_SCALE_RAD = math.radians(2.0)
RATE_SCALE_RAD_S = math.radians(1.0)
GRIPPER_SCALE_N = 5e6
SUBMERGENCE_SCALE_M = 30.0
XDOT_SCALE_M_S = 0.5


@dataclass(frozen=True)
class ObsLayout:
    """The observation's entries: their ``names``, the physical value that 1.0 stands for
    in each (``scales``, SI) and its unit. ``env.unwrapped.obs_layout`` on every env;
    controllers read the observation through :meth:`decode` (never by index and scale)."""

    names: tuple
    scales: tuple
    units: tuple

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise ValueError(f"no observation entry {name!r} (entries: {list(self.names)})"
                             ) from None

    def decode(self, obs, name: str) -> np.ndarray:
        """Entry ``name`` of observations ``obs`` (``(..., n)``) in SI units."""
        i = self.index(name)
        return np.asarray(obs)[..., i] * self.scales[i]

    def encode(self, value, name: str):
        """A physical value of entry ``name`` as the observation shows it."""
        return np.asarray(value) / self.scales[self.index(name)]


def obs_layout(*, end_stop_rad: float, rate_scale: float, wave_sensor: bool = False,
               preview_s: tuple = (), vessel: bool = False) -> ObsLayout:
    """The 2-D envs' layout (:func:`observe` writes it), for the gimbal's finite end stop
    and rate scale (the env's ``EngineConfig.end_stop_rad`` and ``rate_scale``); ``vessel``:
    with the floating vessel's entries (:data:`OBS_VESSEL`)."""
    scales = (WIRE_SCALE_RAD, RATE_SCALE_RAD_S, 1.0, XDOT_SCALE_M_S, end_stop_rad,
              rate_scale, WIRE_SCALE_RAD, GRIPPER_SCALE_N, SUBMERGENCE_SCALE_M)
    units = ("rad", "rad/s", "m", "m/s", "rad", "rad/s", "rad", "N", "m")
    if vessel:
        scales += (1.0, 1.0, 1.0, 1.0, 1.0)
        units += ("m", "m", "m/s", "m/s", "m")
    if wave_sensor:
        scales += (1.0, 1.0)
        units += ("m", "m/s")
    scales += (1.0,) * len(preview_s)
    units += ("m",) * len(preview_s)
    return ObsLayout(obs_names(wave_sensor, preview_s, vessel), scales, units)


def obs_names(wave_sensor: bool = False, preview_s: tuple = (), vessel: bool = False
              ) -> tuple[str, ...]:
    names = OBS_BASE + (OBS_VESSEL if vessel else ())
    if wave_sensor:
        names += ("wave_elevation", "wave_elevation_rate")
    return names + tuple(f"wave_preview_{t:g}s" for t in preview_s)


@njit(cache=True)
def observe(s, p, wire, fg, sub, eta, etad, pre, pim, pvr, pvi, t, preview, ramp_s,
             gimbal_only, wave_sensor, rate, mru, obs):
    """The 2-D observation into ``obs``; ``mru``: the vessel's motion at the gripper
    (:data:`OBS_VESSEL`, SI; empty without a vessel)."""
    stop = p[P_STOP] if math.isfinite(p[P_STOP]) else math.pi / 3
    obs[0] = s[2] / WIRE_SCALE_RAD             # the tilt shares the wire's 2 deg scale
    obs[1] = s[6] / RATE_SCALE_RAD_S
    obs[2] = s[0]
    obs[3] = s[4] / XDOT_SCALE_M_S
    obs[4] = (s[3] - HALF_PI) / stop
    obs[5] = s[7] / rate
    obs[6] = wire / WIRE_SCALE_RAD
    obs[7] = fg / GRIPPER_SCALE_N
    obs[8] = sub / SUBMERGENCE_SCALE_M
    if gimbal_only:
        for q in PILE_ONLY:
            obs[q] = 0.0
    j = 9
    for q in range(mru.shape[0]):
        obs[j + q] = mru[q]
    j += mru.shape[0]
    if wave_sensor:
        obs[j] = eta
        obs[j + 1] = etad
        j += 2
    observe_preview(pre, pim, pvr, pvi, t, preview, ramp_s, obs, j)


@njit(cache=True)
def observe_preview(pre, pim, pvr, pvi, t, preview, ramp_s, obs, j):
    """The exact preview entries from ``obs[j]`` on: the elevation at the pile ``tau`` s
    ahead per horizon (the phasors times the preview rotations ``pvr + i pvi``, ramped)."""
    for h in range(preview.shape[0]):
        e = 0.0
        for c in range(pre.shape[0]):
            e += pre[c] * pvr[c, h] - pim[c] * pvi[c, h]
        r, _ = ramp_factor(t + preview[h], ramp_s)
        obs[j + h] = e * r


# -- the 3-D model's observation (MonopileCMG3D-v0) ----------------------------------------

OBS_BASE_3D = ("pile_tilt_inplane", "pile_tilt_crossplane", "tilt_rate_inplane",
               "tilt_rate_crossplane", "yaw", "yaw_rate", "x", "y", "xdot", "ydot",
               "wire_angle_inplane", "wire_angle_crossplane", "gripper_force_x",
               "gripper_force_y", "submergence")
YAW_SCALE_RAD = math.radians(1.0)


def obs_names_3d(n_cmg: int, wave_sensor: bool = False, preview_s: tuple = ()
                 ) -> tuple[str, ...]:
    names = OBS_BASE_3D
    for k in range(n_cmg):
        names += (f"gimbal{k + 1}_offset", f"gimbal{k + 1}_rate")
    if wave_sensor:
        names += ("wave_elevation", "wave_elevation_rate")
    return names + tuple(f"wave_preview_{t:g}s" for t in preview_s)


def obs_layout_3d(n_cmg: int, wave_sensor: bool, end_stop_rad: float, rate_scale: float,
                  preview_s: tuple = ()) -> ObsLayout:
    """The 3-D env's layout (:func:`observe3d` writes it): names, scales (SI), units."""
    scales = (WIRE_SCALE_RAD, WIRE_SCALE_RAD, RATE_SCALE_RAD_S, RATE_SCALE_RAD_S,
              YAW_SCALE_RAD, RATE_SCALE_RAD_S, 1.0, 1.0, XDOT_SCALE_M_S, XDOT_SCALE_M_S,
              WIRE_SCALE_RAD, WIRE_SCALE_RAD, GRIPPER_SCALE_N, GRIPPER_SCALE_N,
              SUBMERGENCE_SCALE_M) + (end_stop_rad, rate_scale) * n_cmg
    units = ("rad", "rad", "rad/s", "rad/s", "rad", "rad/s", "m", "m", "m/s", "m/s", "rad",
             "rad", "N", "N", "m") + ("rad", "rad/s") * n_cmg
    if wave_sensor:
        scales += (1.0, 1.0)
        units += ("m", "m/s")
    scales += (1.0,) * len(preview_s)
    units += ("m",) * len(preview_s)
    return ObsLayout(obs_names_3d(n_cmg, wave_sensor, preview_s), scales, units)


@njit(cache=True)
def observe3d(s, o, sub, eta, etad, pre, pim, pvr, pvi, t, preview, ramp_s, wave_sensor,
              stop, rate, obs):
    """The 3-D observation of state ``s`` with its outputs ``o``
    (:func:`gyro_env.physics.model3d.outputs3d`) into ``obs``."""
    n = s.shape[0] // 2
    obs[0] = s[3] / WIRE_SCALE_RAD
    obs[1] = s[4] / WIRE_SCALE_RAD
    obs[2] = s[n + 3] / RATE_SCALE_RAD_S
    obs[3] = s[n + 4] / RATE_SCALE_RAD_S
    obs[4] = s[5] / YAW_SCALE_RAD
    obs[5] = s[n + 5] / RATE_SCALE_RAD_S
    obs[6] = s[0]
    obs[7] = s[1]
    obs[8] = s[n] / XDOT_SCALE_M_S
    obs[9] = s[n + 1] / XDOT_SCALE_M_S
    obs[10] = o[0] / WIRE_SCALE_RAD
    obs[11] = o[1] / WIRE_SCALE_RAD
    obs[12] = o[2] / GRIPPER_SCALE_N
    obs[13] = o[3] / GRIPPER_SCALE_N
    obs[14] = sub / SUBMERGENCE_SCALE_M
    j = 15
    for k in range(n - 6):
        obs[j] = (s[6 + k] - HALF_PI) / stop
        obs[j + 1] = s[n + 6 + k] / rate
        j += 2
    if wave_sensor:
        obs[j] = eta
        obs[j + 1] = etad
        j += 2
    observe_preview(pre, pim, pvr, pvi, t, preview, ramp_s, obs, j)
