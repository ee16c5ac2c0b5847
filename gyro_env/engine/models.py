"""The engine's models: one object per physics that the engine (:class:`gyro_env.engine.engine.Engine`)
and the environments look up instead of branching on which physics it is.

A model provides what differs between the planar 2-D pile (:mod:`gyro_env.physics.dynamics`,
stepped by :mod:`gyro_env.engine.kernels2d`) and the spatial 3-D pile (:mod:`gyro_env.physics.model3d`,
:mod:`gyro_env.engine.kernels3d`):

* its **state and plant layout** -- the engine's per-episode arrays (:meth:`Model.allocate`),
  the plant at a submergence and its equilibrium, the plant vector's wire entries;
* its **compiled kernels** -- the step, the observation of one episode and the whole run,
  and the records (tuples of the engine's arrays) they take (:meth:`Model.records`);
* its **observation layout**, **reward terms** (:attr:`Model.reward_terms`, which name
  ``info["reward_terms"]`` and size ``reward_weights``) and **info table**
  (:meth:`Model.info_one`, :meth:`Model.info_arrays`);
* its **capabilities** (:attr:`Model.capabilities`): what of the engine's configuration it
  takes (the PD reward baseline, gimbal-only observations, moment-tracking whole runs);
  the engine refuses the rest by name.

The engine keeps what both share: the sea (phasors, strips, the wave sensors), the winch
and the lowering, the episode bookkeeping, the reward baseline's shadow episodes. A third
model (the floating vessel's, say) is a subclass whose kernels take the support motions.
"""

from __future__ import annotations

import math

import numpy as np

from gyro_env.engine import kernels2d as core2d, kernels3d as core3d
from gyro_env.physics.dynamics import HALF_PI, N_P, N_SUPPORTS, P_L0, P_L0DOT, P_LCG, equilibrium_state, make_plant
from gyro_env.physics.floating import lever_map, vessel_transfer
from gyro_env.physics.vessel import DOFS
from gyro_env.physics.model3d import (WORK_SIZE, equilibrium_state3d)
from gyro_env.physics.plant3d import (N_P3, P3_L0, P3_L0DOT, P3_LCG)
from gyro_env.engine.observation import OBS_VESSEL, obs_layout, obs_layout_3d
from gyro_env.sea.waves import spreading_directions

__all__ = ["Model", "PlanarPile", "FloatingPlanarPile", "SpatialPile", "REWARD_TERMS", "model_for",
           "episode_directions"]

#: the reward's terms, in ``reward_weights``' order: both models' kernels compute these
#: four (the engine sizes ``terms`` and ``reward_weights`` by them); a model with other
#: terms needs kernels and arrays of its own
REWARD_TERMS = ("wire", "gripper", "rate", "torque")


class Model:
    """The engine's interface to one physics (see the module docstring)."""

    name = "model"
    reward_terms = REWARD_TERMS
    #: what of the engine's configuration the model takes
    capabilities: frozenset = frozenset()
    #: the plant vector's entries the winch and the lowering write
    p_lcg = p_l0 = p_l0dot = -1
    #: the column of ``outs`` holding the wire's angle (termination's reason)
    wire_out = 0

    def __init__(self, cfg):
        self.cfg = cfg

    # -- configuration -------------------------------------------------------------------
    @property
    def n_actions(self) -> int:
        return 1

    def obs_layout(self):
        raise NotImplementedError

    def check(self) -> None:
        """Refuse, by name, what the configuration asks and the model cannot do."""
        cfg = self.cfg
        for name, cap, given in (("reward_baseline", "reward_baseline",
                                  cfg.reward_baseline is not None),
                                 ("gimbal_only_obs", "gimbal_only_obs", cfg.gimbal_only_obs)):
            if given and cap not in self.capabilities:
                raise ValueError(f"{name}: not in the {self.name} model yet (the 2-D model "
                                 "has it); leave it at its default")

    # -- the engine's arrays ---------------------------------------------------------------
    def allocate(self, eng, n: int, nc: int, ns: int, rows: int) -> None:
        raise NotImplementedError

    def records(self, eng) -> tuple:
        """The engine's arrays as the model's kernels take them, ``(body, sea, setup,
        out)``: what both models share, with the model's own entries where its kernels
        expect them (:meth:`body_extra`, :meth:`kinematics`)."""
        return ((eng._state, eng.pvec, eng.work, eng.prev, eng.s_m, eng.ci, eng.cd,
                 eng._k, eng._sub) + self.body_extra(eng),
                (eng.pre, eng.pim, eng.rre, eng.rim, eng.amp, eng.omega, eng.phase,
                 eng.wk, eng.cu) + self.kinematics(eng) + (eng.pvr, eng.pvi),
                (eng.preview, eng.weights, eng.scal, eng.iscal),
                (eng._obs, eng._reward, eng._terms, eng._terminated, eng._outs, eng._eta))

    def body_extra(self, eng) -> tuple:
        """The model's arrays at the end of the body record (none)."""
        return ()

    def kinematics(self, eng) -> tuple:
        """The model's kinematics samples and stage-time rows in the sea record."""
        raise NotImplementedError

    # -- episodes ------------------------------------------------------------------------
    def plant(self, submergence_m: float):
        raise NotImplementedError

    def initial_state(self, eng, plant) -> np.ndarray:
        raise NotImplementedError

    def prepare(self, spec, prep: dict) -> None:
        """Add the model's own items to an episode's preparation (in place)."""

    def load(self, eng, i: int, prep: dict) -> None:
        """Copy the model's own items of a preparation into row ``i``."""

    def observe_row(self, eng, i: int) -> None:
        raise NotImplementedError

    def resubmerge(self, eng, i: int, plant, h: dict, sub: float) -> None:
        raise NotImplementedError

    # -- stepping --------------------------------------------------------------------------
    def step_kernel(self, eng, actions, act_mask, active):
        """``(actions, active mask, kernel)`` for one step of all rows."""
        raise NotImplementedError

    def run(self, eng, n_steps, n_rec, kind, kp, kd, moment_Nm, moment_every, record_every,
            states) -> tuple:
        raise NotImplementedError

    # -- info ------------------------------------------------------------------------------
    def info_one(self, eng, i: int) -> dict:
        raise NotImplementedError

    def info_arrays(self, eng) -> dict:
        raise NotImplementedError

    def _terms(self, t) -> dict:
        return {name: t[..., k].copy() if isinstance(t, np.ndarray) else t[k]
                for k, name in enumerate(self.reward_terms)}


class PlanarPile(Model):
    """The thesis' 2-D pile (:mod:`gyro_env.physics.dynamics`): state ``(x, z, theta, phi, xdot,
    zdot, thetadot, phidot)``, one CMG, the kernels of :mod:`gyro_env.engine.kernels2d`."""

    name = "2-D"
    capabilities = frozenset({"reward_baseline", "gimbal_only_obs", "moment_runs"})
    p_lcg, p_l0, p_l0dot = P_LCG, P_L0, P_L0DOT
    wire_out = 0
    #: whether the supports move (:class:`FloatingPlanarPile`)
    floating = False

    def obs_layout(self):
        cfg = self.cfg
        return obs_layout(end_stop_rad=cfg.end_stop_rad, rate_scale=cfg.rate_scale,
                          wave_sensor=cfg.wave_sensor, preview_s=tuple(cfg.preview_s),
                          vessel=self.floating)

    def allocate(self, eng, n, nc, ns, rows):
        eng.state = np.zeros((n, 8))
        eng.pvec = np.zeros((n, N_P))
        eng.work = np.zeros((n, 5, 8))
        eng.prev = np.zeros((n, 8))
        eng.raw = np.zeros((n, 2, 3, ns))  # [start, end of step] x [u, du/dt, d2u/dt2]
        eng.ku = np.zeros((n, rows, ns))
        eng.ka = np.zeros((n, rows, ns))
        eng.outs = np.zeros((n, 4))
    def kinematics(self, eng):
        return (eng.raw, eng.ku, eng.ka)

    def plant(self, submergence_m):
        cfg = self.cfg
        return make_plant(cfg.params, submergence_m=submergence_m, cmg=cfg.cmg)

    def initial_state(self, eng, plant):
        return equilibrium_state(plant)

    def observe_row(self, eng, i):
        core2d._observe_one(i, *eng._records())

    def resubmerge(self, eng, i, plant, h, sub):
        """The reference point moves along the pile by the change of its distance from the
        top; the wire's unstretched length and pay-out rate stay as integrated."""
        s = eng._state[i]
        d = plant.scenario.cg_from_top_m - eng.pvec[i, P_LCG]
        st, ct = math.sin(s[2]), math.cos(s[2])
        s[0] += d * st
        s[1] -= d * ct
        s[4] += d * ct * s[6]
        s[5] += d * st * s[6]
        l0, l0dot = eng.pvec[i, P_L0], eng.pvec[i, P_L0DOT]
        eng._commit_hydro(i, h, sub)
        eng.pvec[i, P_L0] = l0
        eng.pvec[i, P_L0DOT] = l0dot

    def step_kernel(self, eng, actions, act_mask, active):
        n = eng.n
        act = np.ascontiguousarray(actions, dtype=np.float64).reshape(n)
        if eng.m > n:                        # the shadows: the PD on their own state
            s = eng._state[n:]
            act = np.concatenate([act, core2d.pd_action(s, eng._pd, self.cfg.max_torque_Nm)])
            if active is not None:
                act_mask = np.concatenate([act_mask, act_mask])
        kernel = core2d._step_parallel if eng.m >= eng.parallel_from else core2d._step_serial
        return act, act_mask, kernel

    def run(self, eng, n_steps, n_rec, kind, kp, kd, moment_Nm, moment_every, record_every,
            states):
        rec = np.full((eng.n, n_rec, len(core2d.RUN_SERIES)), np.nan)
        done = np.zeros(eng.n, np.int64)
        act = np.zeros(eng.n)
        zeros = np.zeros(eng.n)
        kp = zeros if kp is None else np.asarray(kp, np.float64)
        kd = zeros if kd is None else np.asarray(kd, np.float64)
        m_ref = np.zeros((eng.n, 1)) if moment_Nm is None else \
            np.ascontiguousarray(moment_Nm, np.float64).reshape(eng.n, -1)
        # one run needs no threads (and must not start them: a forked worker that inherits
        # an initialized OpenMP runtime can hang in a parallel region)
        kernel = core2d._run_parallel if eng.n > 1 else core2d._run_serial
        kernel(int(n_steps), int(record_every), np.asarray(kind, np.int64), kp, kd, m_ref,
               int(moment_every), act, rec, done, *eng._flat)
        return (rec, done, None) if states else (rec, done)

    def info_one(self, eng, i):
        s = eng.state[i]
        wire, fg, ten, mc = eng.outs[i]
        hs, tp = eng.sea[i]
        cfg = self.cfg
        t = eng.terms[i].tolist()
        kw, kg, kr, kt = self.reward_terms       # the table's names (a literal: the hot path)
        return {"time_s": eng.time_s(i), "wire_angle_deg": math.degrees(wire),
                "gripper_force_kN": fg * 1e-3, "pile_angle_deg": math.degrees(s[2]),
                "gimbal_angle_deg": math.degrees(s[3] - HALF_PI),
                "gimbal_rate_rad_s": float(s[7]), "cmg_moment_kNm": mc * 1e-3,
                "wire_tension_kN": ten * 1e-3, "surface_elevation_m": float(eng.eta[i, 0]),
                "hs_m": float(hs), "tp_s": float(tp), "wave_seed": int(eng.seed[i]),
                "submergence_m": float(eng.sub[i]),
                "baseline_reward": float(eng.baseline_reward[i]),
                "reward_terms": {kw: t[0], kg: t[1], kr: t[2], kt: t[3]},
                "at_rate_limit": bool(abs(s[7]) >= cfg.rate_limit * (1 - 1e-9)),
                "at_end_stop": bool(eng._has_stops
                                    and abs(s[3] - HALF_PI) >= cfg.end_stop_rad * (1 - 1e-9)),
                **eng._preview_info(i)}

    def info_arrays(self, eng):
        s = eng.state
        cfg = self.cfg
        return {"time_s": eng.k * cfg.control_dt,
                "wire_angle_deg": np.degrees(eng.outs[:, 0]),
                "gripper_force_kN": eng.outs[:, 1] * 1e-3,
                "pile_angle_deg": np.degrees(s[:, 2]),
                "gimbal_angle_deg": np.degrees(s[:, 3] - HALF_PI),
                "gimbal_rate_rad_s": s[:, 7].copy(),
                "cmg_moment_kNm": eng.outs[:, 3] * 1e-3,
                "wire_tension_kN": eng.outs[:, 2] * 1e-3,
                "surface_elevation_m": eng.eta[:, 0].copy(),
                "hs_m": eng.sea[:, 0].copy(), "tp_s": eng.sea[:, 1].copy(),
                "wave_seed": eng.seed.copy(),
                "submergence_m": eng.sub.copy(),
                "baseline_reward": eng.baseline_reward.copy(),
                "reward_terms": self._terms(eng.terms),
                "at_rate_limit": np.abs(s[:, 7]) >= cfg.rate_limit * (1 - 1e-9),
                "at_end_stop": eng._has_stops
                & (np.abs(s[:, 3] - HALF_PI) >= cfg.end_stop_rad * (1 - 1e-9)),
                "preview_elevation_m": eng.preview_elevation().copy(),
                "preview_std_m": eng.preview_std().copy()}


#: the floating model's ``info`` entries, in the order its kernels write them (``vinfo``)
VESSEL_INFO = ("crane_tip_x_m", "crane_tip_z_m", "vessel_gripper_x_m", "vessel_gripper_z_m",
               "gripper_stroke_m", "vessel_surge_m", "vessel_sway_m", "vessel_heave_m",
               "vessel_roll_deg", "vessel_pitch_deg", "vessel_yaw_deg")


class FloatingPlanarPile(PlanarPile):
    """The 2-D pile installed from a floating vessel (:mod:`gyro_env.physics.floating`): the
    crane tip and the gripper point move with the vessel's first-order motions (the RAO
    table of ``cfg.vessel``, projected into the wave plane), synthesized from the same wave
    components as the loads; the gripper fixed to the vessel or motion-compensated. The
    observation adds what the vessel's motion reference unit reads at the gripper; ``info``
    the supports' displacements, the stroke and the vessel's six motions. With
    ``motion_scale=0`` it is the jack-up, bit for bit."""

    name = "2-D floating"
    floating = True
    capabilities = PlanarPile.capabilities - {"moment_runs"}

    @property
    def vessel(self):
        return self.cfg.vessel

    def allocate(self, eng, n, nc, ns, rows):
        super().allocate(eng, n, nc, ns, rows)
        # kernels2d's ``ves`` record: each component's six motions, the map onto the
        # supports, the raw samples [start, end] x [displacement, rate] of the six motions
        # and of the four supports, the supports at the stage times, the stroke, the MRU's
        # reading, the six motions now, the compensator's settings
        c = len(DOFS)
        eng.vr = np.zeros((n, nc, c))
        eng.vi = np.zeros((n, nc, c))
        eng.lever = lever_map(self.vessel, self.cfg.params)
        eng.rawv = np.zeros((n, 2, 2, c))
        eng.rs = np.zeros((n, 2, 2, N_SUPPORTS))
        eng.sup = np.zeros((n, rows, N_SUPPORTS))
        eng.stroke = np.zeros((n, 2))                  # the stroke (m), its command (-1..1)
        eng.mru = np.zeros((n, len(OBS_VESSEL)))
        eng.vinfo = np.zeros((n, len(VESSEL_INFO)))
        eng.servo = self.vessel.servo(self.cfg.dt / 2.0)     # support rows every dt/2

    def records(self, eng):
        return super().records(eng) + ((eng.vr, eng.vi, eng.lever, eng.rawv, eng.rs, eng.sup,
                                        eng.stroke, eng.mru, eng.vinfo, eng.servo),)

    def observe_row(self, eng, i):
        core2d._observe_floating(i, *eng._records())

    @property
    def n_actions(self) -> int:
        """The gimbal torque, and with an actuated gripper its stroke command."""
        return 2 if self.vessel.actuated else 1

    def step_kernel(self, eng, actions, act_mask, active):
        if self.vessel.actuated:              # the stroke commands for the kernel's servo
            a = np.asarray(actions, dtype=np.float64).reshape(eng.n, 2)
            eng.stroke[: eng.n, 1] = np.clip(a[:, 1], -1.0, 1.0)   # (the shadows' stay 0)
            actions = a[:, 0]
        act, act_mask, kernel = super().step_kernel(eng, actions, act_mask, active)
        kernel = (core2d._step_parallel_floating if kernel is core2d._step_parallel
                  else core2d._step_serial_floating)
        return act, act_mask, kernel

    def run(self, eng, *args, **kwargs):
        raise ValueError("whole runs of the floating model are not built yet: step its "
                         "environment (MonopileCMGFloating-v0)")

    def prepare(self, spec, prep):
        train = prep["train"]
        prep["supports"] = vessel_transfer(self.vessel, train.omega, train.k) * train.amplitude

    def load(self, eng, i, prep):
        eng.vr[i] = prep["supports"].real.T             # (components, motions)
        eng.vi[i] = prep["supports"].imag.T
        eng.rawv[i] = 0.0
        eng.rs[i] = 0.0
        eng.sup[i] = 0.0
        eng.stroke[i] = 0.0

    def info_one(self, eng, i):
        info = super().info_one(eng, i)
        info.update(zip(VESSEL_INFO, eng.vinfo[i].tolist()))    # the kernel's table
        return info

    def info_arrays(self, eng):
        info = super().info_arrays(eng)
        v = eng.vinfo[: eng.n]
        info.update({k: v[:, j].copy() for j, k in enumerate(VESSEL_INFO)})
        return info


class SpatialPile(Model):
    """The 3-D pile (:mod:`gyro_env.physics.model3d`): the pile's six degrees of freedom and one
    gimbal per ring, in a short-crested sea; the kernels of :mod:`gyro_env.engine.kernels3d`."""

    name = "3-D"
    capabilities = frozenset()
    p_lcg, p_l0, p_l0dot = P3_LCG, P3_L0, P3_L0DOT
    wire_out = 8

    @property
    def m3(self):
        return self.cfg.model3d

    @property
    def n_actions(self) -> int:
        return self.m3.n_cmg

    def check(self) -> None:
        self.m3.plant(self.cfg.params, self.cfg.cmg, 0.0)        # the CMG the model takes
        super().check()

    def obs_layout(self):
        cfg = self.cfg
        return obs_layout_3d(self.m3.n_cmg, cfg.wave_sensor, cfg.end_stop_rad,
                             cfg.rate_scale, tuple(cfg.preview_s))

    def allocate(self, eng, n, nc, ns, rows):
        nx = 2 * (6 + self.m3.n_cmg)
        eng.state = np.zeros((n, nx))
        eng.pvec = np.zeros((n, N_P3))
        eng.work = np.zeros((n, WORK_SIZE))
        eng.prev = np.zeros((n, nx))
        eng.torque = np.zeros((n, 2))
        eng.directions = np.zeros((n, nc))
        # cos and sin of each component's direction; the raw samples [start, end of step]
        # x [x, y] x [u, du/dt, d2u/dt2]; the rows u_x, u_y, du_x/dt, du_y/dt at the RK4
        # stage times
        eng.dirs = np.zeros((n, 2, nc))
        eng.raw = np.zeros((n, 2, 2, 3, ns))
        eng.tab = np.zeros((n, 4, rows, ns))
        eng.outs = np.zeros((n, core3d.N_OUT))

    def body_extra(self, eng):
        return (eng.torque,)

    def kinematics(self, eng):
        return (eng.dirs, eng.raw, eng.tab)

    def plant(self, submergence_m):
        cfg = self.cfg
        return self.m3.plant(cfg.params, cfg.cmg, submergence_m)

    def initial_state(self, eng, plant):
        if 2 * plant.nq != eng.state.shape[1]:
            raise ValueError(f"a plant with {plant.n_cmg} rings on an engine for "
                             f"{self.m3.n_cmg}")
        return equilibrium_state3d(plant)

    def prepare(self, spec, prep):
        prep["directions"] = episode_directions(self.cfg.n_components, spec)

    def load(self, eng, i, prep):                  # each component along its direction
        eng.directions[i] = prep["directions"]
        eng.dirs[i] = np.cos(prep["directions"]), np.sin(prep["directions"])

    def observe_row(self, eng, i):
        core3d.observe_one3d(i, *eng._flat)

    def resubmerge(self, eng, i, plant, h, sub):
        """The reference point moves along the pile's axis ``a = (-sin theta cos chi,
        -sin chi, cos theta cos chi)`` by the change of its distance from the top,
        ``r' = r - d a``, ``r'dot = rdot - d adot``."""
        s = eng._state[i]
        n = s.size // 2
        d = plant.scenario.cg_from_top_m - eng.pvec[i, P3_LCG]
        th, ch, thd, chd = s[3], s[4], s[n + 3], s[n + 4]
        st, ct, sc, cc = math.sin(th), math.cos(th), math.sin(ch), math.cos(ch)
        a = (-st * cc, -sc, ct * cc)
        ad = (-ct * cc * thd + st * sc * chd, -cc * chd, -st * cc * thd - ct * sc * chd)
        for k in range(3):
            s[k] -= d * a[k]
            s[n + k] -= d * ad[k]
        l0, l0dot = eng.pvec[i, P3_L0], eng.pvec[i, P3_L0DOT]
        eng._commit_hydro(i, h, sub)
        eng.pvec[i, P3_L0] = l0
        eng.pvec[i, P3_L0DOT] = l0dot

    def step_kernel(self, eng, actions, act_mask, active):
        act = np.ascontiguousarray(actions, dtype=np.float64).reshape(eng.n, self.m3.n_cmg)
        kernel = core3d.step_parallel3d if eng.n >= eng.parallel_from else \
            core3d.step_serial3d
        return act, act_mask, kernel

    def run(self, eng, n_steps, n_rec, kind, kp, kd, moment_Nm, moment_every, record_every,
            states):
        from gyro_env.engine.kernels2d import CTRL_PD, CTRL_ZERO
        kind = np.asarray(kind, np.int64).reshape(eng.n)
        if np.any((kind != CTRL_ZERO) & (kind != CTRL_PD)):
            raise ValueError("3-D whole runs take CTRL_ZERO or CTRL_PD (a PD per ring)")
        nc = self.m3.n_cmg
        gains = []
        for g in (kp, kd):
            g = np.zeros(eng.n) if g is None else np.asarray(g, np.float64)
            g = np.broadcast_to(g.reshape(eng.n, -1), (eng.n, nc))
            full = np.zeros((eng.n, 2))
            full[:, :nc] = g
            gains.append(full)
        rec = np.full((eng.n, n_rec, len(core3d.SERIES_3D)), np.nan)
        srec = np.full((eng.n, n_rec, eng.state.shape[1]), np.nan)
        done = np.zeros(eng.n, np.int64)
        act = np.zeros((eng.n, nc))
        kernel = core3d.run_parallel3d if eng.n > 1 else core3d.run_serial3d
        kernel(int(n_steps), int(record_every), kind == CTRL_PD, gains[0], gains[1], act,
               rec, srec, done, *eng._flat)
        return (rec, done, srec) if states else (rec, done)

    def info_arrays(self, eng, rows: slice | None = None):
        """The 3-D model's ``info`` quantities for the episodes ``rows``, as arrays: the 2-D
        names where the quantity is the same (the wire's angle is from vertical, the gripper
        force its magnitude, the pile angle the in-plane tilt; the gimbals' entries one
        column per ring)."""
        rows = slice(0, eng.n) if rows is None else rows
        s, o, cfg = eng.state[rows], eng.outs[rows], self.cfg
        nq = s.shape[1] // 2
        g, gd = s[:, 6:nq], s[:, nq + 6:]
        return {"time_s": eng.k[rows] * cfg.control_dt,
                "wire_angle_deg": np.degrees(o[:, 8]),
                "wire_inplane_deg": np.degrees(o[:, 0]),
                "wire_crossplane_deg": np.degrees(o[:, 1]),
                "gripper_force_kN": np.sqrt(o[:, 2] * o[:, 2] + o[:, 3] * o[:, 3]) * 1e-3,
                "gripper_x_kN": o[:, 2] * 1e-3, "gripper_y_kN": o[:, 3] * 1e-3,
                "wire_tension_kN": o[:, 4] * 1e-3,
                "pile_angle_deg": np.degrees(s[:, 3]),
                "pile_crossplane_deg": np.degrees(s[:, 4]),
                "yaw_deg": np.degrees(s[:, 5]),
                "gimbal_angle_deg": np.degrees(g - HALF_PI), "gimbal_rate_rad_s": gd.copy(),
                "surface_elevation_m": eng.eta[rows, 0].copy(),
                "hs_m": eng.sea[rows, 0].copy(), "tp_s": eng.sea[rows, 1].copy(),
                "heading_deg": eng.heading[rows].copy(),
                "spreading_s": eng.spreading[rows].copy(),
                "wave_seed": eng.seed[rows].copy(), "submergence_m": eng.sub[rows].copy(),
                "baseline_reward": eng.baseline_reward[rows].copy(),
                "reward_terms": self._terms(eng.terms[rows]),
                "at_rate_limit": np.abs(gd) >= cfg.rate_limit * (1 - 1e-9),
                "at_end_stop": eng._has_stops
                & (np.abs(g - HALF_PI) >= cfg.end_stop_rad * (1 - 1e-9)),
                "preview_elevation_m": eng.preview_elevation()[rows].copy(),
                "preview_std_m": eng.preview_std()[rows].copy()}

    def info_one(self, eng, i):
        """:meth:`info_arrays` for one episode in plain Python numbers (the single env's
        hot path; the same quantities, a test holds them equal)."""
        cfg = self.cfg
        st = eng.state[i]
        s = st.tolist()
        o = eng.outs[i].tolist()
        nq = len(s) // 2
        g = st[6:nq] - HALF_PI
        gd = st[nq + 6:]
        t = eng.terms[i].tolist()
        hs, tp = eng.sea[i].tolist()
        spread = float(eng.spreading[i])
        deg = math.degrees
        return {"time_s": float(eng.k[i]) * cfg.control_dt,
                "wire_angle_deg": deg(o[8]), "wire_inplane_deg": deg(o[0]),
                "wire_crossplane_deg": deg(o[1]),
                "gripper_force_kN": math.sqrt(o[2] * o[2] + o[3] * o[3]) * 1e-3,
                "gripper_x_kN": o[2] * 1e-3, "gripper_y_kN": o[3] * 1e-3,
                "wire_tension_kN": o[4] * 1e-3,
                "pile_angle_deg": deg(s[3]), "pile_crossplane_deg": deg(s[4]),
                "yaw_deg": deg(s[5]),
                "gimbal_angle_deg": np.degrees(g), "gimbal_rate_rad_s": gd.copy(),
                "surface_elevation_m": float(eng.eta[i, 0]), "hs_m": hs, "tp_s": tp,
                "heading_deg": float(eng.heading[i]),
                "spreading_s": None if math.isnan(spread) else spread,
                "wave_seed": int(eng.seed[i]), "submergence_m": float(eng.sub[i]),
                "baseline_reward": float(eng.baseline_reward[i]),
                "reward_terms": dict(zip(self.reward_terms, t)),
                "at_rate_limit": np.abs(gd) >= cfg.rate_limit * (1 - 1e-9),
                "at_end_stop": (np.abs(g) >= cfg.end_stop_rad * (1 - 1e-9)) & eng._has_stops,
                **eng._preview_info(i)}


def episode_directions(n_components: int, spec) -> np.ndarray:
    """One direction (rad) per wave component of a 3-D episode: the cos-2s spreading about
    the heading, drawn from its own stream of the wave seed (``[seed, 3]``), so that the
    components' amplitudes and phases are the 2-D train's and the long-crested limit is the
    2-D sea."""
    return spreading_directions(n_components, spec.heading_deg, spec.spreading_s,
                                np.random.default_rng([spec.wave_seed, 3]))


def model_for(cfg) -> Model:
    """The model object of an engine configuration: the user's ``cfg.model_class`` where
    given, else the 3-D pile where ``cfg.model3d`` is, else the 2-D pile (the one place
    that tells them apart)."""
    floating = getattr(cfg, "vessel", None) is not None
    spatial = cfg.model3d is not None
    if floating and spatial:
        raise ValueError("vessel: the floating vessel is in the 2-D model only so far (the "
                         "3-D model's supports do not move yet); leave vessel=None with "
                         "model3d")
    if cfg.model_class is not None:
        if issubclass(cfg.model_class, FloatingPlanarPile) and not floating:
            raise ValueError(f"model_class {cfg.model_class.__name__} is a floating model: "
                             "give the vessel (EngineConfig.vessel, the env's vessel=)")
        want = SpatialPile if spatial else (FloatingPlanarPile if floating else PlanarPile)
        if not issubclass(cfg.model_class, want):
            raise ValueError(f"model_class {cfg.model_class.__name__} must derive from "
                             f"{want.__name__} for this configuration (its kernels and "
                             "arrays are that model's)")
        return cfg.model_class(cfg)
    if spatial:
        return SpatialPile(cfg)
    return FloatingPlanarPile(cfg) if floating else PlanarPile(cfg)
