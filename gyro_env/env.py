"""The Gymnasium environment ``MonopileCMG-v0`` (single environment; see issue notes for
what is still to come: vector form, rendering, the lowering scenario)."""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .dynamics import (CMGConfig, DEFAULT_END_STOP_DEG, HALF_PI, advance, equilibrium_state,
                       make_plant, outputs)
from .params import SystemParams
from .simulation import wave_tables
from .waves import irregular_waves, tp_range

__all__ = ["MonopileCMGEnv"]

OBS_NAMES = ("theta", "thetadot", "x", "xdot", "gimbal_offset", "gimbal_rate", "wire_angle",
             "gripper_force", "submergence")


def _range(name: str, v, lo: float, hi: float) -> tuple[float, float]:
    try:
        a, b = float(v[0]), float(v[1])
    except (TypeError, IndexError, ValueError):
        raise ValueError(f"{name} must be a (low, high) pair; got {v!r}") from None
    if not (math.isfinite(a) and math.isfinite(b) and lo <= a <= b <= hi):
        raise ValueError(f"{name} must satisfy {lo:g} <= low <= high <= {hi:g}; got {v!r}")
    return a, b


class MonopileCMGEnv(gym.Env):
    """A monopile hanging from a crane wire in irregular waves, steadied by a CMG.

    ## Description
    A steel monopile (80 m, 8 m diameter) hangs from a crane wire through the wave zone, held
    horizontally by a gripper on the vessel 10 m above the sea. A control moment gyroscope
    (a 10 t steel ring spinning at 2000 rpm in a gimbal) sits on its top. The agent sets the
    gimbal (nutation) torque; the ring's gyroscopic moment ``~ H_s sin(phi) phidot`` acts on
    the pile. The physics is the nonlinear simulator of :mod:`gyro_env.dynamics` with
    JONSWAP waves and Morison loads (:mod:`gyro_env.waves`, :mod:`gyro_env.hydro`). The
    default CMG is the physical one: the gimbal drive saturates at 0.3 rad/s (so the moment
    on the pile is at most 1158 kNm), end stops at +-60 deg.

    ## Action Space
    ``Box(-1, 1, (1,), float32)``: the gimbal torque as a fraction of ``max_torque_Nm``
    (default 5e4 N m, several times the PD's typical torque and about the gyroscopic torque
    ``H_s thetadot`` of a 0.7 deg/s pile motion). Finite values outside the box saturate
    (counted in ``info["action_saturated"]``); NaN or inf raise ``ValueError``.

    ## Observation Space
    ``Box(-inf, inf, (9,), float32)``, each entry scaled to order one:

    | idx | observation | scale |
    |---|---|---|
    | 0 | pile tilt theta | 2 deg |
    | 1 | pile tilt rate | 1 deg/s |
    | 2 | horizontal position x of the reference point | 1 m |
    | 3 | its velocity | 0.5 m/s |
    | 4 | gimbal angle offset phi - pi/2 | end stop (60 deg) |
    | 5 | gimbal rate | rate limit (0.3 rad/s) |
    | 6 | crane-wire angle from vertical | 2 deg |
    | 7 | gripper force | 5000 kN |
    | 8 | submergence | 30 m |

    With ``gimbal_only_obs=True`` (the thesis' controller has no pile sensor) entries 0-3
    and 6-7 are zero.

    ## Rewards
    ``r = -(w_wire (wire / 2 deg)^2 + w_gripper (F_g / 5000 kN)^2 + w_rate (phidot / 0.3)^2
    + w_torque a^2)`` per control step, defaults ``w = (1.0, 0.5, 0.05, 0.0)``; each term is
    in ``info["reward_terms"]``.

    ## Starting State
    Static equilibrium at rest; the waves build up over a 20 s ramp. Each reset draws Hs
    from ``hs_range`` (default 1-3 m), Tp uniformly within the DNV range
    ``sqrt(13 Hs) - sqrt(30 Hs)``, a wave seed and the submergence from
    ``submergence_range`` (default 5-25 m); ``options`` (``hs``, ``tp``, ``wave_seed``,
    ``submergence_m``) fix any of them.

    ## Episode End
    Terminated when the wire angle passes ``wire_angle_limit_deg`` (default 10 deg) or the
    state is not finite (the last finite observation is returned). Truncated after
    ``episode_s`` (default 300 s = 3000 control steps of 0.1 s: long enough for ~40 wave
    periods and the slow gimbal drift, short enough for RL).

    ## Arguments
    ``params`` (SystemParams), ``cmg_model`` ("nonlinear"/"linear"), ``cmg_mode``
    ("locked"/"passive"/"active"), ``rate_limit`` (rad/s, None: params'), ``end_stop_deg``,
    ``moment_cap_Nm``, ``spin_momentum_scale`` (multiplies the spin rate), ``max_torque_Nm``,
    ``control_dt`` (0.1 s), ``dt`` (0.05 s), ``episode_s``, ``hs_range``,
    ``submergence_range``, ``wire_angle_limit_deg``, ``reward_weights``,
    ``gimbal_only_obs``.
    """

    metadata = {"render_modes": []}

    def __init__(self, *, params: SystemParams | None = None, cmg_model: str = "nonlinear",
                 cmg_mode: str = "active", rate_limit: float | None = None,
                 end_stop_deg: float = DEFAULT_END_STOP_DEG, moment_cap_Nm: float = math.inf,
                 spin_momentum_scale: float = 1.0, max_torque_Nm: float = 5e4,
                 control_dt: float = 0.1, dt: float = 0.05, episode_s: float = 300.0,
                 hs_range=(1.0, 3.0), submergence_range=(5.0, 25.0),
                 wire_angle_limit_deg: float = 10.0, reward_weights=(1.0, 0.5, 0.05, 0.0),
                 gimbal_only_obs: bool = False, render_mode: str | None = None):
        params = params or SystemParams()
        for name, v in (("spin_momentum_scale", spin_momentum_scale),
                        ("max_torque_Nm", max_torque_Nm), ("control_dt", control_dt),
                        ("dt", dt), ("episode_s", episode_s),
                        ("wire_angle_limit_deg", wire_angle_limit_deg)):
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be a positive finite number; got {v!r}")
        n_sub = round(control_dt / dt)
        if n_sub < 1 or abs(n_sub * dt - control_dt) > 1e-9:
            raise ValueError(f"control_dt must be a multiple of dt={dt}; got {control_dt!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported yet")
        w = tuple(float(x) for x in reward_weights)
        if len(w) != 4 or any(not math.isfinite(x) or x < 0 for x in w):
            raise ValueError(f"reward_weights must be 4 numbers >= 0; got {reward_weights!r}")
        self.params = dataclasses.replace(params, spin_rpm=params.spin_rpm * spin_momentum_scale)
        self.cmg = CMGConfig(model=cmg_model, mode=cmg_mode, rate_limit=rate_limit,
                             end_stop_deg=end_stop_deg, moment_cap_Nm=moment_cap_Nm)
        self.hs_range = _range("hs_range", hs_range, 0.1, 10.0)
        self.submergence_range = _range("submergence_range", submergence_range, 0.0, 30.0)
        self.max_torque_Nm = float(max_torque_Nm)
        self.dt, self.n_sub = float(dt), int(n_sub)
        self.control_dt = float(control_dt)
        self.max_steps = int(round(episode_s / control_dt))
        self.wire_limit = math.radians(wire_angle_limit_deg)
        self.weights = w
        self.gimbal_only_obs = bool(gimbal_only_obs)
        self.render_mode = None
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (len(OBS_NAMES),), np.float32)
        self._rate = self.cmg.rate_limit or self.params.nutation_rate_limit
        self._stop = math.radians(end_stop_deg) if math.isfinite(end_stop_deg) else math.pi / 3
        self._work = np.empty((5, 8))
        self._state = None

    # -- helpers ----------------------------------------------------------------------
    def _obs(self, out) -> np.ndarray:
        s = self._state
        wire, fg, _, _ = out
        o = np.array([s[2] / math.radians(2.0), s[6] / math.radians(1.0), s[0], s[4] / 0.5,
                      (s[3] - HALF_PI) / self._stop, s[7] / self._rate,
                      wire / math.radians(2.0), fg / 5e6, self._sub / 30.0], np.float32)
        if self.gimbal_only_obs:
            o[[0, 1, 2, 3, 6, 7]] = 0.0
        return o

    def _info(self, out, terms=None, saturated=False) -> dict:
        s = self._state
        wire, fg, ten, mc = out
        k = self._k
        return {"time_s": k * self.control_dt, "wire_angle_deg": math.degrees(wire),
                "gripper_force_kN": fg * 1e-3, "pile_angle_deg": math.degrees(s[2]),
                "gimbal_angle_deg": math.degrees(s[3] - HALF_PI), "gimbal_rate_rad_s": s[7],
                "cmg_moment_kNm": mc * 1e-3, "wire_tension_kN": ten * 1e-3,
                "surface_elevation_m": float(self._eta[2 * self.n_sub * k]),
                "hs_m": self._hs, "tp_s": self._tp, "wave_seed": self._wave_seed,
                "submergence_m": self._sub, "reward_terms": terms or {},
                "action_saturated": saturated, "n_action_saturated": self._n_sat,
                "at_rate_limit": abs(s[7]) >= self._rate * (1 - 1e-9),
                "at_end_stop": abs(s[3] - HALF_PI) >= self._stop * (1 - 1e-9)}

    # -- Gymnasium API ----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"hs", "tp", "wave_seed", "submergence_m"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}")
        rng = self.np_random
        hs = float(options.get("hs", rng.uniform(*self.hs_range)))
        lo, hi = tp_range(hs)
        tp = float(options.get("tp", rng.uniform(lo, hi)))
        if not (0.5 * lo <= tp <= 2.0 * hi):
            raise ValueError(f"tp must be within [{0.5 * lo:.2f}, {2 * hi:.2f}] s for hs={hs:g}; got {tp!r}")
        wave_seed = int(options.get("wave_seed", rng.integers(2 ** 31)))
        sub = float(options.get("submergence_m", rng.uniform(*self.submergence_range)))
        self._plant = make_plant(self.params, submergence_m=sub, cmg=self.cmg)
        train = irregular_waves(hs, tp, np.random.default_rng(wave_seed),
                                depth=self.params.water_depth_m, ramp_s=20.0)
        n_steps = self.max_steps * self.n_sub
        self._eta, self._u, self._a, self._strips = wave_tables(train, self._plant, n_steps, self.dt)
        self._hs, self._tp, self._wave_seed, self._sub = hs, tp, wave_seed, sub
        self._state = equilibrium_state(self._plant)
        self._k = 0
        self._n_sat = 0
        out = outputs(self._state, self._plant.vector)
        return self._obs(out), self._info(out)

    def step(self, action):
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.size != 1 or not np.all(np.isfinite(a)):
            raise ValueError(f"action must be one finite number; got {action!r}")
        saturated = bool(abs(a[0]) > 1.0)
        self._n_sat += saturated
        u = float(np.clip(a[0], -1.0, 1.0))
        st = self._strips
        prev = self._state.copy()
        advance(self._state, self._plant.vector, u * self.max_torque_Nm, self.dt, self.n_sub,
                self._u, self._a, 2 * self.n_sub * self._k, st.s_m, st.inertia_coef,
                st.drag_coef, self._work)
        self._k += 1
        finite = bool(np.all(np.isfinite(self._state)))
        if not finite:
            self._state = prev
        out = outputs(self._state, self._plant.vector)
        wire, fg, _, _ = out
        terms = {"wire": self.weights[0] * (wire / math.radians(2.0)) ** 2,
                 "gripper": self.weights[1] * (fg / 5e6) ** 2,
                 "rate": self.weights[2] * (self._state[7] / self._rate) ** 2,
                 "torque": self.weights[3] * u * u}
        reward = -float(sum(terms.values()))
        terminated = (not finite) or abs(wire) > self.wire_limit
        truncated = self._k >= self.max_steps
        return self._obs(out), reward, terminated, truncated, self._info(out, terms, saturated)
