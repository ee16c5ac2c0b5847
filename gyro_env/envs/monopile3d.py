"""``MonopileCMG3D-v0``: the pile in three dimensions, in short-crested seas, with one or two
CMGs (:mod:`gyro_env.physics.model3d`), single and native vector form -- both on the engine of
:mod:`gyro_env.engine.engine` (its 3-D kernels: :mod:`gyro_env.engine.kernels3d`), with the 2-D env's
contract. The environment only checks its arguments and draws the episodes."""

from __future__ import annotations

import dataclasses

import numpy as np

from gyro_env.engine.config import (DIRECTION_CHECKS, RESET_OPTIONS_3D, REWARD_WEIGHT_MAX, EngineConfig,
                                    EpisodeSpec, _range, draw_episode)
from gyro_env.envs.monopile import MonopileCMGEnv, engine_config
from gyro_env.physics.plant3d import (DEFAULT_YAW_STIFFNESS, Model3DConfig)
from gyro_env.engine.observation import obs_layout_3d, obs_names_3d
from gyro_env.params import check_number, check_numbers, depth_note, max_submergence_m
from gyro_env.envs.vector import MonopileCMGVectorEnv

__all__ = ["MonopileCMG3DEnv", "MonopileCMG3DVectorEnv", "engine_config3d", "obs_names_3d",
           "obs_layout_3d", "vector_env3d", "RESET_OPTIONS_3D"]

RENDER_FPS = 10
DEFAULT_HS_RANGE_3D = (1.5, 2.5)
DEFAULT_HEADING_RANGE_DEG = (-30.0, 30.0)


def engine_config3d(*, configuration: str = "single", ring_scale: float = 1.0,
                    yaw_stiffness_Nm_rad: float = DEFAULT_YAW_STIFFNESS,
                    yaw_damping_Nms_rad: float | None = None,
                    reward_weights=(1.0, 0.5, 0.05, 0.0), wave_sensor=False,
                    **kwargs) -> EngineConfig:
    """The 3-D env's :class:`EngineConfig`: the 2-D env's arguments through its own checks
    (:func:`gyro_env.envs.monopile.engine_config`: the same ranges and messages), the 3-D model's
    (:class:`gyro_env.physics.model3d.Model3DConfig`); ``reward_weights`` (wire, gripper, gimbal
    rate[, torque]) -- three weights, as before 0.3.0, mean no torque term. What the 3-D
    model does not have yet (a PD reward baseline, the thesis' linear CMG, a moment cap,
    gimbal-only observations) is refused by name. The radar and the buoys
    (``wave_sensor="radar"|"buoy"``, ``wave_sensor_config``) are taken as in the 2-D env."""
    w = check_numbers("reward_weights", reward_weights, strict=False, high=REWARD_WEIGHT_MAX,
                      what=" (wire, gripper, gimbal rate[, torque])")
    if len(w) not in (3, 4):
        raise ValueError(f"reward_weights must hold 3 or 4 numbers (wire, gripper, gimbal "
                         f"rate[, torque]); got {reward_weights!r}")
    cfg = engine_config(reward_weights=(w + (0.0,))[:4], wave_sensor=wave_sensor, **kwargs)
    return dataclasses.replace(cfg, model3d=Model3DConfig(
        configuration=configuration, ring_scale=ring_scale,
        yaw_stiffness_Nm_rad=yaw_stiffness_Nm_rad, yaw_damping_Nms_rad=yaw_damping_Nms_rad))


def _configure3d(env, *, hs_range=DEFAULT_HS_RANGE_3D, submergence_m: float = 15.0,
                 heading_range_deg=DEFAULT_HEADING_RANGE_DEG, spreading_s: float | None = 8.0,
                 **kwargs) -> None:
    """What both 3-D forms check and keep: ``cfg`` and the draws' ranges."""
    if "submergence_range" in kwargs:
        raise TypeError("MonopileCMG3D-v0 takes submergence_m (one submergence; a reset "
                        "option can change it), not submergence_range")
    env.cfg = cfg = engine_config3d(**kwargs)
    env.hs_range = _range("hs_range", hs_range, 0.1, 10.0)
    sub = check_number("submergence_m", submergence_m, strict=False,
                       high=max_submergence_m(cfg.params), what=depth_note(cfg.params))
    if cfg.lowering_speed_m_s > 0.0 and sub > cfg.lowering_to_m:
        raise ValueError(f"submergence_m={sub:g} is deeper than lowering_to_m="
                         f"{cfg.lowering_to_m:g}: a lowering starts no deeper than its target")
    env.submergence_range = (sub, sub)
    env.heading_range_deg = _range("heading_range_deg", heading_range_deg, -180.0, 180.0)
    env.spreading_s = DIRECTION_CHECKS["spreading_s"]("spreading_s", spreading_s)
    env.configuration = cfg.model3d.configuration


def _draw3d(env, rng: np.random.Generator, options) -> EpisodeSpec:
    return draw_episode(rng, env.hs_range, env.submergence_range, options,
                        max_submergence=max_submergence_m(env.cfg.params),
                        directional=(env.heading_range_deg, env.spreading_s))


class MonopileCMG3DEnv(MonopileCMGEnv):
    """The CMG-steadied monopile in three dimensions, in short-crested seas.

    ## Description
    The monopile of ``MonopileCMG-v1`` hanging from the crane wire and held by the gripper
    ring, now free to tilt in and across the vessel's plane and to twist about its axis
    (restrained by the gripper's rollers, ``yaw_stiffness_Nm_rad``), in waves from any
    heading with directional spreading. One or two CMGs sit on its top
    (``configuration``: ``"single"`` -- the thesis' mounting, gimbal along ``x``;
    ``"single_axial"`` -- gimbal along the pile; ``"scissored"`` -- a mirrored pair;
    ``"orthogonal"`` -- a second ring for the cross-plane tilt), each with the full
    gyroscopic coupling of the 3-D Lagrangian (:mod:`gyro_env.physics.derive3d`): a single ring
    also twists the pile (``H cos(phi) phidot``) and is driven by its roll. It runs on the
    2-D env's engine (:mod:`gyro_env.engine.engine`, the 3-D kernels of :mod:`gyro_env.engine.kernels3d`):
    the same running wave synthesis (the memory does not grow with the episode), seed
    policy, checks, info names and termination.

    ## Action Space
    ``Box(-1, 1, (n_cmg,), float32)``: one gimbal torque per ring as a fraction of
    ``max_torque_Nm`` (4e5 N m), held over the control step; the drives saturate at
    ``rate_limit`` (0.3 rad/s) and the gimbals stop at ``+-end_stop_deg`` (60 deg).
    Finite values outside the box saturate (``info["n_action_saturated"]``); NaN or inf
    raise ``ValueError``.

    ## Observation Space
    ``Box(-inf, inf, (15 + 2 n_cmg [+ 2] [+ n_preview],), float32)``, scaled to order one
    (``env.unwrapped.obs_layout`` names, scales and decodes them): in-plane and cross-plane
    tilt (2 deg) and their rates (1 deg/s), yaw (1 deg) and its rate (1 deg/s), ``x``,
    ``y`` (1 m) and their rates (0.5 m/s), the crane-wire angle in-plane and cross-plane
    (2 deg), the gripper force ``F_x``, ``F_y`` (5000 kN), the submergence (30 m), per
    ring the gimbal offset from pi/2 (end stop) and its rate (rate scale); with
    ``wave_sensor`` the incident elevation at the pile and its rate (1 m, 1 m/s), and with
    ``wave_preview_s`` the elevation at the pile ``tau`` s ahead per horizon (1 m): exact
    (``wave_sensor=True``/``"perfect"``) or predicted from a radar's or buoys' readings
    (``"radar"``, ``"buoy"``: :mod:`gyro_env.sea.prediction`). The sensor looks up-wave
    along the episode's mean heading and measures the short-crested sea itself; the
    prediction's prior is the sea state's directional spectrum (its Hs, Tp and
    ``spreading_s``, as a wave forecast gives them), so its skill falls with the
    spreading: waves from other directions cross the radar's line obliquely or miss it
    (a line image along the mean direction, not a 2-D one). ``info["preview_std_m"]`` is
    the prediction's stated error, ``info["preview_elevation_m"]`` what went into the
    observation.

    ## Rewards
    ``r = -(w_wire (wire / 2 deg)^2 + w_gripper (|F_g| / 5000 kN)^2 + w_rate sum_k
    (phidot_k / rate scale)^2 + w_torque sum_k a_k^2)`` per control step, ``wire`` the
    wire's angle from vertical (both planes), ``|F_g|`` the magnitude of the gripper force,
    ``a_k`` the actions; ``reward_weights`` (1.0, 0.5, 0.05, 0.0; three weights: no torque
    term); the terms in ``info["reward_terms"]`` (``wire``, ``gripper``, ``rate``,
    ``torque``, as in 2-D).

    ## Starting State
    Static equilibrium at rest, gimbals at pi/2; the waves build up over ``ramp_s`` (20 s).
    Each reset draws Hs from ``hs_range``, Tp within the DNV range, a wave seed from the
    training seeds of :mod:`gyro_env.seeds` (``[0, 2^30)``, as ``MonopileCMG-v1``: the
    held-out seeds are never drawn) and the mean heading from ``heading_range_deg``; the
    submergence is ``submergence_m``; ``spreading_s`` is the cos-2s exponent (``None``:
    long-crested). With ``lowering_speed_m_s > 0`` the winch lowers the pile to
    ``lowering_to_m`` during the episode, as in 2-D (the wire paid out inside the
    integrator, the plant following the submergence in 5 cm steps; in head seas it is the
    2-D lowering). ``options`` (``hs``, ``tp``, ``wave_seed``, ``submergence_m`` -- the 2-D
    env's, with its checks: Hs within (0, 10] m, Tp not breaking-steep -- and
    ``heading_deg``, ``spreading_s``) fix any of them (``spreading_s=None`` in the options:
    long-crested); the draws are made in a fixed order, so fixing one leaves the others'
    values unchanged. A refused reset raises and leaves the env as it was. ``info`` has the
    2-D env's names where the quantity is the same (``time_s``, ``wire_angle_deg`` -- from
    vertical --, ``gripper_force_kN`` -- the magnitude --, ``pile_angle_deg`` -- the
    in-plane tilt --, ``wire_tension_kN``, ``surface_elevation_m``, ``hs_m``, ``tp_s``,
    ``wave_seed``, ``submergence_m``, ``reward_terms``, ``at_rate_limit``,
    ``at_end_stop``, ``preview_elevation_m``, ``preview_std_m``), the gimbals' entries one
    per ring, and its own: ``wire_inplane_deg``, ``wire_crossplane_deg``,
    ``gripper_x_kN``, ``gripper_y_kN``, ``pile_crossplane_deg``, ``yaw_deg``,
    ``heading_deg``, ``spreading_s``.

    ## Episode End
    Terminated when the wire angle passes ``wire_angle_limit_deg`` (10 deg) or the state is
    not finite (the last finite state is kept); truncated after ``episode_s`` (300 s).
    ``step()`` after the end raises.

    ## Arguments
    ``configuration``, ``ring_scale`` (each ring's thickness relative to the thesis ring),
    ``yaw_stiffness_Nm_rad``, ``yaw_damping_Nms_rad`` (None: 5 % of critical),
    ``submergence_m`` (15), ``hs_range`` (1.5-2.5 m), ``heading_range_deg`` (-30 to 30),
    ``spreading_s`` (8; at most 1e6), ``reward_weights`` (each in [0, 1e6]), ``wave_sensor``
    (False, True/"perfect", "radar", "buoy"), ``wave_sensor_config`` (the radar's or buoys'
    :class:`~gyro_env.sea.prediction.RadarConfig` / ``BuoyConfig`` or a dict of its
    fields), ``render_mode`` (None, "rgb_array", "human"), and the 2-D
    env's arguments with its checks (:func:`gyro_env.envs.monopile.engine_config`): ``params``,
    ``gravity_lever``, ``cmg_mode``, ``rate_limit``, ``end_stop_deg``,
    ``spin_momentum_scale``, ``max_torque_Nm``, ``control_dt``, ``dt``, ``episode_s``,
    ``wire_angle_limit_deg``, ``wave_preview_s``, ``n_wave_components`` (100), ``ramp_s``,
    ``hydro``, ``max_episode_steps``, ``lowering_speed_m_s``, ``lowering_to_m``,
    ``lowering_accel_m_s2``, ``lowering_delay_s``. A bad value raises ``ValueError`` (out of range) or
    ``TypeError`` (wrong kind: a bool is never a number) naming the argument; what the 3-D
    model does not have yet (``reward_baseline``, ``cmg_model="linear"``, ``moment_cap_Nm``, ``gimbal_only_obs``) is refused by name.

    ## Vector form
    ``gym.make_vec("MonopileCMG3D-v0", num_envs=N)`` is :class:`MonopileCMG3DVectorEnv`:
    ``N`` episodes in one compiled engine, equal to ``N`` single envs reset with seeds
    ``seed, seed + 1, ...`` bit for bit (the 2-D vector env's contract: per-env options,
    ``reset_mask``, ``autoreset_mode``).

    ## Version History
    * ``MonopileCMG3D-v0`` (package 0.3.0): on the engine. The kinematics are synthesized
      as the episode runs (the tables of 0.2.0 took 239 MB for a 300 s episode and grew
      with its length), at the RK4 stage times by the 2-D engine's cubic Hermite rows:
      trajectories differ from 0.2.0's by ~1e-6 of their range over 120 s (5e-7 to 3e-6
      measured), a numerical change of the same physics (the id stays); the gimbal rate's reward
      scale is the rate scale (0.3 rad/s by default, as before); ``info["reward_terms"]``'s
      ``gimbal_rate`` is ``rate`` (the 2-D name), ``info["gimbal_angle_deg"]`` per ring as
      before; a non-finite state rolls back (the 2-D rule) instead of a reward of -1000;
      new: ``wave_preview_s``, the lowering, a fourth (torque) reward weight, the native
      vector form, the radar and buoy wave sensors (the preview predicted from the
      short-crested sea they measure).
    * ``MonopileCMG3D-v0`` (package 0.1.0): the first version. The pile's weight acts at the
      steel's centre of gravity (``params.gravity_lever``, default ``"steel_cg"``), as in
      ``MonopileCMG-v1``; in its plane (heading 0, long-crested, one ring) it is that env's
      model.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": RENDER_FPS}
    _action_what = "one gimbal torque per ring"

    def _configure(self, **kwargs) -> None:
        _configure3d(self, **kwargs)

    def _draw(self, rng, options) -> EpisodeSpec:
        return _draw3d(self, rng, options)

    def _renderer_class(self):
        from gyro_env.envs.rendering import Renderer3D
        return Renderer3D

    @property
    def plant(self):
        """The episode's plant (:class:`gyro_env.physics.model3d.Plant3D`; before the first reset,
        the one at ``submergence_m``)."""
        plant = self.engine.plants[0]
        if plant is None:
            plant = self.engine.plant_at(self.submergence_range[0])
        return plant

    @property
    def submergence_m(self) -> float:
        """The episode's submergence (before the first reset, the env's)."""
        return float(self.engine.sub[0]) if self._started else self.submergence_range[0]

    @property
    def n_cmg(self) -> int:
        return self.cfg.model3d.n_cmg


class MonopileCMG3DVectorEnv(MonopileCMGVectorEnv):
    """``num_envs`` episodes of :class:`MonopileCMG3DEnv` in one compiled engine
    (``prange`` over the episodes from 64 on); ``gym.make_vec("MonopileCMG3D-v0",
    num_envs=N)``. Actions ``(N, n_cmg)``; ``info`` holds per-episode arrays of the single
    env's entries (the gimbals' ``(N, n_cmg)``; ``spreading_s`` NaN where the single env
    says None: long-crested). Sub-environment ``i`` draws from its own
    generator seeded ``seed + i``: ``N`` single envs with seeds ``seed, seed + 1, ...`` give
    the same episodes bit for bit."""

    _action_what = "one gimbal torque per ring and env"

    def _configure(self, **kwargs) -> None:
        _configure3d(self, **kwargs)

    def _draw_spec(self, rng, options) -> EpisodeSpec:
        return _draw3d(self, rng, options)


def vector_env3d(num_envs: int = 1, **kwargs) -> MonopileCMG3DVectorEnv:
    """``gym.make_vec("MonopileCMG3D-v0", num_envs=N, **kwargs)`` (the id's
    ``vector_entry_point``): the native vector env. ``vectorization_mode="sync"`` or
    ``"async"`` are Gymnasium's wrappers of single envs, built by Gymnasium itself."""
    return MonopileCMG3DVectorEnv(num_envs, **kwargs)
