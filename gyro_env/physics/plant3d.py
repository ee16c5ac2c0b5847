"""The 3-D pile's parameters: its CMG rings (:class:`Ring`, their mountings :data:`MOUNTINGS`
and the configurations :data:`CONFIGURATIONS`), the plant (:class:`Plant3D`: a scenario with
its rings, CMG mode and limits and the yaw restraint; :func:`make_plant3d`), the engine's
3-D settings (:class:`Model3DConfig`) and the plant vector the compiled code reads (its
layout: :data:`N_P3`, :data:`P3_LCG`, ...). The equations are :mod:`gyro_env.physics.model3d`."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace

import numpy as np

from gyro_env.physics import _eom3d
from gyro_env.physics.dynamics import _CMG_CHECKS, DEFAULT_END_STOP_DEG
from gyro_env.params import (Scenario, SystemParams, check_bool, check_choice, check_fields, check_instance,
    check_nonnegative, check_number, check_positive, cmg_ring, optional, scenario)


#: (gimbal axis, spin axis at phi = pi/2) in pile axes
MOUNTINGS = {"thesis": ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
             "axial": ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0)),
             "mirror": ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0)),
             "roll": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0))}


CONFIGURATIONS = {"single": ("thesis",), "single_axial": ("axial",),
                  "scissored": ("thesis", "mirror"), "orthogonal": ("thesis", "roll")}


DEFAULT_YAW_STIFFNESS = 1.0e8          # N m / rad
DEFAULT_YAW_DAMPING_RATIO = 0.05
MODES = ("locked", "passive", "active")
_NB = len(_eom3d.PARAMS)
_NC = len(_eom3d.CMG_PARAMS)
# extra entries after the generated parameters and the rings
X_NCMG, X_MODE, X_RATE, X_STOP, X_CPSI, X_PLANAR, X_TMAX, X_L0DOT = range(8)


N_X = 8


@dataclass(frozen=True)
class Ring:
    """One CMG: its mounting (:data:`MOUNTINGS`) and thickness scale."""

    mounting: str = "thesis"
    ring_scale: float = 1.0

    def __post_init__(self) -> None:
        check_fields(self, {"mounting": functools.partial(check_choice,
                                                          choices=tuple(MOUNTINGS)),
                            "ring_scale": check_positive})


@dataclass(frozen=True)
class Plant3D:
    """A scenario with its rings, CMG mode and limits and the yaw restraint."""

    scenario: Scenario
    rings: tuple[Ring, ...]
    mode: str = "active"
    rate_limit: float | None = None
    end_stop_deg: float = DEFAULT_END_STOP_DEG
    yaw_stiffness_Nm_rad: float = DEFAULT_YAW_STIFFNESS
    yaw_damping_Nms_rad: float | None = None
    planar: bool = False
    torque_limit_Nm: float = math.inf
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        check_fields(self, _PLANT3D_CHECKS)

    @property
    def params(self) -> SystemParams:
        return self.scenario.params

    @property
    def n_cmg(self) -> int:
        return len(self.rings)

    @property
    def nq(self) -> int:
        return 6 + self.n_cmg

    @property
    def axial_inertia_kgm2(self) -> float:
        """The steel's inertia about the pile's axis (the water inside does not turn)."""
        p = self.params
        return 0.5 * p.pile_mass_kg * (p.pile_outer_radius_m ** 2 + p.pile_inner_radius_m ** 2)

    @property
    def yaw_damping(self) -> float:
        if self.yaw_damping_Nms_rad is not None:
            return float(self.yaw_damping_Nms_rad)
        ia = self.axial_inertia_kgm2 + sum(_ring_inertia(self.params, r)[2] for r in self.rings)
        return 2.0 * DEFAULT_YAW_DAMPING_RATIO * math.sqrt(self.yaw_stiffness_Nm_rad * ia)

    def ring_inertia(self, k: int) -> tuple[float, float, float]:
        """Mass, diametral and spin inertia of ring ``k``."""
        return _ring_inertia(self.params, self.rings[k])

    def spin_momentum(self, k: int) -> float:
        return self.ring_inertia(k)[2] * self.params.spin_rad_s if self.mode != "locked" else 0.0

    @property
    def rate(self) -> float:
        return self.params.nutation_rate_limit if self.rate_limit is None else float(self.rate_limit)

    @property
    def vector(self) -> np.ndarray:
        v = self._cache.get("vector")
        if v is None:
            v = _vector(self)
            self._cache["vector"] = v
        return v


def _ring_inertia(p: SystemParams, r: Ring) -> tuple[float, float, float]:
    return cmg_ring(replace(p, cmg_thickness_m=p.cmg_thickness_m * r.ring_scale))


def _rings(name: str, value) -> tuple:
    if not (isinstance(value, tuple) and 1 <= len(value) <= 2
            and all(isinstance(r, Ring) for r in value)):
        raise ValueError(f"{name} must be a tuple of one or two Ring; got {value!r}")
    return value


#: every field of :class:`Plant3D` and its check (the CMG's limits as the 2-D CMGConfig's)
_PLANT3D_CHECKS = {
    "scenario": functools.partial(check_instance, cls=Scenario), "rings": _rings,
    "mode": functools.partial(check_choice, choices=MODES),
    "rate_limit": _CMG_CHECKS["rate_limit"], "end_stop_deg": _CMG_CHECKS["end_stop_deg"],
    "torque_limit_Nm": _CMG_CHECKS["torque_limit_Nm"],
    "yaw_stiffness_Nm_rad": check_nonnegative,
    "yaw_damping_Nms_rad": optional(check_nonnegative), "planar": check_bool,
    "_cache": functools.partial(check_instance, cls=dict)}


@dataclass(frozen=True)
class Model3DConfig:
    """The 3-D model's own settings for the engine (``EngineConfig.model3d``; the CMG's mode
    and limits come from the engine's ``CMGConfig`` as in 2-D): the CMG ``configuration``
    (:data:`CONFIGURATIONS`), each ring's thickness scale ``ring_scale`` and the gripper's
    yaw restraint (``yaw_damping_Nms_rad`` None: 5 % of critical)."""

    configuration: str = "single"
    ring_scale: float = 1.0
    yaw_stiffness_Nm_rad: float = DEFAULT_YAW_STIFFNESS
    yaw_damping_Nms_rad: float | None = None

    def __post_init__(self) -> None:
        check_fields(self, _MODEL3D_CHECKS)

    @property
    def n_cmg(self) -> int:
        return len(CONFIGURATIONS[self.configuration])

    def plant(self, params: SystemParams, cmg, submergence_m: float) -> Plant3D:
        """The plant at ``submergence_m`` with the CMG's mode and limits of ``cmg`` (a
        :class:`gyro_env.physics.dynamics.CMGConfig`: the nonlinear CMG, no moment cap)."""
        if cmg.model != "nonlinear" or math.isfinite(cmg.moment_cap_Nm):
            raise ValueError("the 3-D model is the nonlinear CMG without a moment cap "
                             f"(cmg_model='nonlinear', moment_cap_Nm=inf); got {cmg!r}")
        return make_plant3d(params, submergence_m=submergence_m,
                            configuration=self.configuration, ring_scale=self.ring_scale,
                            mode=cmg.mode, rate_limit=cmg.rate_limit,
                            end_stop_deg=cmg.end_stop_deg, torque_limit_Nm=cmg.torque_limit_Nm,
                            yaw_stiffness_Nm_rad=self.yaw_stiffness_Nm_rad,
                            yaw_damping_Nms_rad=self.yaw_damping_Nms_rad)


_MODEL3D_CHECKS = {
    "configuration": functools.partial(check_choice, choices=tuple(CONFIGURATIONS)),
    "ring_scale": functools.partial(check_positive, what=" (each ring's thickness relative "
                                    "to the thesis ring)"),
    "yaw_stiffness_Nm_rad": functools.partial(check_nonnegative, what=" N m/rad"),
    "yaw_damping_Nms_rad": optional(functools.partial(
        check_nonnegative, what=" N m s/rad (None: 5 % of critical)"))}


def make_plant3d(params: SystemParams | None = None, *, submergence_m: float = 15.0,
                 configuration: str = "single", ring_scale: float = 1.0,
                 rings: tuple[Ring, ...] | None = None, **kwargs) -> Plant3D:
    """A :class:`Plant3D` for a CMG configuration (:data:`CONFIGURATIONS`) with every ring at
    ``ring_scale``, or explicit ``rings``; ``kwargs`` go to :class:`Plant3D`. The scenario
    (masses, inertia about the reference point) counts the rings' total mass at the top."""
    params = params or SystemParams()
    if rings is None:
        check_choice("configuration", configuration, tuple(CONFIGURATIONS))
        rings = tuple(Ring(m, ring_scale) for m in CONFIGURATIONS[configuration])
    if not 1 <= len(rings) <= 2:
        raise ValueError(f"one or two rings are modelled; got {len(rings)}")
    total = sum(r.ring_scale for r in rings)
    scn_params = replace(params, cmg_thickness_m=params.cmg_thickness_m * total)
    scn = scenario(scn_params, submergence_m=submergence_m)
    mode = kwargs.get("mode", "active")
    check_choice("mode", mode, MODES)
    check_number("yaw_stiffness_Nm_rad", kwargs.get("yaw_stiffness_Nm_rad",
                                                    DEFAULT_YAW_STIFFNESS), strict=False,
                 finite=True)
    return Plant3D(replace(scn, params=params), tuple(rings), **kwargs)


def _vector(plant: Plant3D) -> np.ndarray:
    s, p = plant.scenario, plant.params
    base = dict(mx=s.m_x, mz=s.m_z, I=s.inertia, Ia=plant.axial_inertia_kgm2,
                Lcg=s.cg_from_top_m, L0=s.wire_length_m, kw=p.wire_stiffness,
                kg=p.gripper_stiffness, Dg=p.gripper_depth_below_tip_m, grav=p.gravity,
                kb=p.pile_area_m2 * p.water_density * p.gravity if p.water else 0.0,
                C=p.crane_height_m, A=p.pile_length_m - s.cg_from_top_m, e=0.0,
                kpsi=plant.yaw_stiffness_Nm_rad)
    if p.gravity_lever == "steel_cg":
        steel_cg = (p.pile_mass_kg * p.pile_length_m / 2.0) / s.m_z
        base["e"] = s.cg_from_top_m - steel_cg
    v = np.zeros(N_P3)
    for i, n in enumerate(_eom3d.PARAMS):
        v[i] = base[n]
    for k, r in enumerate(plant.rings):
        _, ixy, iz = plant.ring_inertia(k)
        g, s0 = MOUNTINGS[r.mounting]
        j = _NB + k * _NC
        v[j:j + _NC] = (ixy, iz, plant.spin_momentum(k), *g, *s0)
    x = _NB + 2 * _NC
    v[x + X_NCMG] = plant.n_cmg
    v[x + X_MODE] = MODES.index(plant.mode)
    v[x + X_RATE] = plant.rate
    v[x + X_STOP] = math.radians(plant.end_stop_deg) if math.isfinite(plant.end_stop_deg) \
        else math.inf
    v[x + X_CPSI] = plant.yaw_damping
    v[x + X_PLANAR] = 1.0 if plant.planar else 0.0
    v[x + X_TMAX] = plant.torque_limit_Nm
    v[x + X_L0DOT] = 0.0
    return v


_X0 = _NB + 2 * _NC
N_P3 = _X0 + N_X                             #: the plant vector's length (one or two rings)
P3_LCG = _eom3d.PARAMS.index("Lcg")          #: the plant vector's L_cg (reference point)
P3_L0 = _eom3d.PARAMS.index("L0")            #: the wire's unstretched length, m
P3_L0DOT = _X0 + X_L0DOT                     #: the winch's pay-out rate dL0/dt, m/s
