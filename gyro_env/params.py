"""System parameters of the monopile / crane wire / gripper / CMG model.

All quantities are SI (m, kg, s, N, rad) unless the name says otherwise. The defaults are the
thesis' tables 3.1 and 3.5 (see ``docs/model.md``, Parameters).

Two layers:

* :class:`SystemParams` -- what a user chooses (geometry, materials, stiffnesses, CMG ring).
  Immutable; vary it with :func:`dataclasses.replace`. Validated on construction.
* :class:`Scenario` -- what follows from the parameters for one stage of the lowering, given
  either the submergence (m) or the paid-out wire length (m): masses, centre of gravity,
  inertia, trapped and added mass, buoyancy-corrected static stretch, equilibrium ``z``.
  Built by :func:`scenario`.

Conventions (thesis §3.1): origin at the crane tip, ``x`` horizontal (wave direction), ``z`` up,
mean sea level at ``z = -crane_height_m``. Distances along the pile are measured from its top
(the hook). The generalized coordinate ``(x, z)`` is the centre of the horizontal (``m_x``)
mass distribution -- pile, CMG, trapped and added water -- as in thesis eq. 3.130, with the
CMG as a point mass at the pile top (a slip of the thesis, eq. 3.130: ``docs/model.md``, Where the model differs from the thesis).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, fields

import numpy as np

__all__ = ["SystemParams", "Scenario", "scenario", "cmg_ring", "max_submergence_m",
           "depth_note", "GRIPPER_CLEARANCE_M", "wire_length_for", "scale_spin",
           "SPIN_SCALE_DT_S", "check_number", "check_bool", "check_int", "check_seed",
           "check_choice", "check_sequence", "check_numbers", "check_positive",
           "check_nonnegative", "check_instance", "check_fields", "optional",
           "InputTypeError", "SEED_MAX", "MAX_NUM_ENVS"]


class InputTypeError(TypeError, ValueError):
    """A value of the wrong kind (a bool or a string for a number, a float for an integer):
    a ``TypeError``, and a ``ValueError`` too, what the range checks raise, so that code
    that catches bad input as ``ValueError`` catches it as well."""


_REAL = (int, float, np.integer, np.floating)


def _is_bool(value) -> bool:
    return isinstance(value, (bool, np.bool_))


def check_number(name: str, value: float, *, low: float = 0.0, strict: bool = True,
                 high: float = math.inf, finite: bool = False, what: str = "") -> float:
    """``value`` as a float in its range (``strict``: ``value > low``; ``finite``: inf is
    refused too), else :class:`InputTypeError` (not a real number: a bool never is; NumPy's
    integers and floats are) or ``ValueError`` (NaN or out of range), naming ``name`` and
    the range. The one range check of the package's public inputs."""
    if _is_bool(value) or not isinstance(value, _REAL):
        raise InputTypeError(f"{name} must be a number in {_interval(low, strict, high, finite)}"
                             f"{what}; got {value!r} ({type(value).__name__})")
    if math.isnan(value) or (value <= low if strict else value < low) or value > high \
            or (finite and math.isinf(value)):
        raise ValueError(f"{name} must be a number in {_interval(low, strict, high, finite)}"
                         f"{what}; got {value!r}")
    return float(value)


def _interval(low: float, strict: bool, high: float, finite: bool) -> str:
    lo = "(" if strict else "["
    hi = "]" if math.isfinite(high) or not finite else ")"
    return f"{lo}{low:g}, {high:g}{hi}"


GRAVITY_LEVERS = ("steel_cg", "reference_point")
MAX_NUM_ENVS = 4096        #: episodes one vector env (or a training) steps together
SEED_MAX = 2 ** 63          #: seeds are integers in [0, 2^63), stored and reported exactly


def check_bool(name: str, value) -> bool:
    """``value`` as a bool, or :class:`InputTypeError`: only ``True``/``False`` (and
    NumPy's) count, not 1 or "yes"."""
    if not _is_bool(value):
        raise InputTypeError(f"{name} must be True or False; got {value!r}")
    return bool(value)


def check_int(name: str, value, *, low: int = 0, high: int | None = None) -> int:
    """``value`` as an int in ``[low, high)``, or :class:`InputTypeError` (not an integer:
    floats and bools are refused, even 2.0; NumPy's integers are integers) / ``ValueError``
    (out of range)."""
    if _is_bool(value) or not isinstance(value, (int, np.integer)):
        raise InputTypeError(f"{name} must be an integer; got {value!r} "
                             f"({type(value).__name__})")
    v = int(value)
    if v < low or (high is not None and v >= high):
        rng = f"in [{low}, {high - 1}]" if high is not None else f">= {low}"   # inclusive, as the CLI's
        raise ValueError(f"{name} must be an integer {rng}; got {v}")
    return v


def check_seed(name: str, value) -> int:
    """A seed: a Python or NumPy integer in ``[0, 2^63)``."""
    return check_int(name, value, low=0, high=SEED_MAX)


def check_choice(name: str, value, choices: tuple):
    if not isinstance(value, (str, type(None))) or value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}; got {value!r}")
    return value


def check_sequence(name: str, value, *, length: int | None = None, what: str = "") -> tuple:
    """A list, tuple or 1-D array of real numbers as a tuple of floats
    (:class:`InputTypeError` otherwise, naming ``name``)."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple, np.ndarray)) \
            or np.ndim(value) != 1:
        raise InputTypeError(f"{name} must be a sequence of numbers{what}; got {value!r}")
    if any(_is_bool(x) or not isinstance(x, _REAL) for x in value):
        raise InputTypeError(f"{name} must hold real numbers{what}; got {value!r}")
    out = tuple(float(x) for x in value)
    if length is not None and len(out) != length:
        raise ValueError(f"{name} must hold {length} numbers{what}; got {len(out)}")
    return out


def check_numbers(name: str, value, *, length: int | None = None, what: str = "",
                  **limits) -> tuple:
    """A sequence of numbers (:func:`check_sequence`), each in :func:`check_number`'s range
    ``limits``; element ``i`` is named ``name[i]``."""
    seq = check_sequence(name, value, length=length, what=what)
    return tuple(check_number(f"{name}[{i}]", x, what=what, **limits) for i, x in enumerate(seq))


check_positive = functools.partial(check_number, finite=True)                #: (0, inf)
check_nonnegative = functools.partial(check_number, strict=False, finite=True)  #: [0, inf)


def check_instance(name: str, value, cls: type):
    """``value`` if it is a ``cls``, else ``TypeError`` naming ``name``."""
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be a {cls.__name__}; got {value!r}")
    return value


def optional(check):
    """``check`` that lets ``None`` through (a field whose ``None`` means "the default")."""
    return lambda name, value: None if value is None else check(name, value)


def check_fields(obj, checks: dict) -> None:
    """Validate every field of the dataclass ``obj`` in place (``__post_init__``):
    ``checks`` maps each field's name to a check ``f(name, value)`` (the ``check_*``
    functions above, with :func:`functools.partial` for their ranges) that returns the
    value as a plain Python value -- a NumPy integer stored as an int, a NumPy float as a
    float -- or raises naming the field. A field without a check is an error, so that a
    new field cannot go unchecked."""
    names = [f.name for f in fields(obj)]
    if set(names) != set(checks):
        raise TypeError(f"{type(obj).__name__}: fields {sorted(set(names) ^ set(checks))} "
                        f"have no check or are not fields")
    for n in names:
        object.__setattr__(obj, n, checks[n](n, getattr(obj, n)))


@dataclass(frozen=True)
class SystemParams:
    """Physical parameters of the system (defaults: thesis tables 3.1 and 3.5).

    Geometry and structure
        crane_height_m: crane tip above mean sea level.
        gripper_height_m: gripper above mean sea level.
        gripper_stiffness: horizontal gripper stiffness, N/m (0 = no gripper).
        pile_length_m, pile_diameter_m, pile_wall_m: monopile (uniform hollow cylinder).
        steel_density: kg/m^3 (pile and CMG ring).
        wire_stiffness: axial crane-wire stiffness, N/m (tension only).
    Water
        water: whether the pile is in water (False: the thesis' in-air validation case).
        water_density: kg/m^3.
        added_mass_coefficient: C_a of the outer added mass (1 for a cylinder, thesis 3.71).
        water_depth_m: for wave kinematics (not given by the thesis).
    CMG
        cmg: whether a CMG sits on the pile top (False: bare pile).
        cmg_thickness_m, cmg_outer_radius_m, cmg_inner_radius_m: the spinning steel ring.
        spin_rpm: ring spin, held constant by its motor.
        nutation_rate_limit: gimbal (nutation) rate limit of the drive, rad/s.
    Other
        gravity: m/s^2.
        gravity_lever: where the weight acts: ``"steel_cg"`` (default) at the centre of
            gravity of the steel and the CMG, 13-20 m above the reference point once the
            trapped and added water shift that down (the physical lever: the locked first
            mode at 5 / 15 / 30 m is 6 / 12 / 14 % lower, the gap the thesis saw between its
            MATLAB model and OrcaFlex); ``"reference_point"`` at the reference point, as the
            thesis' MATLAB model (and its potential ``V = m_z g z``) has it. In air both
            are the same point.
    """

    crane_height_m: float = 150.0
    gripper_height_m: float = 10.0
    gripper_stiffness: float = 10.0e6
    pile_length_m: float = 80.0
    pile_diameter_m: float = 8.0
    pile_wall_m: float = 0.06
    steel_density: float = 7850.0
    wire_stiffness: float = 37.0e6
    water: bool = True
    water_density: float = 1025.0
    added_mass_coefficient: float = 1.0
    water_depth_m: float = 40.0
    cmg: bool = True
    cmg_thickness_m: float = 0.5
    cmg_outer_radius_m: float = 1.5
    cmg_inner_radius_m: float = 1.2
    spin_rpm: float = 2000.0
    nutation_rate_limit: float = 0.3
    gravity: float = 9.81
    gravity_lever: str = "steel_cg"

    def __post_init__(self) -> None:
        check_fields(self, _PARAM_CHECKS)
        if self.gripper_height_m > self.crane_height_m:
            raise ValueError(f"gripper_height_m must be between sea level and the crane tip "
                             f"(crane_height_m={self.crane_height_m:g}); "
                             f"got {self.gripper_height_m!r}")
        if self.pile_wall_m >= self.pile_diameter_m / 2.0:
            raise ValueError(
                f"pile_wall_m must be below the pile radius {self.pile_diameter_m / 2:g} m; "
                f"got {self.pile_wall_m!r}")
        if self.cmg_inner_radius_m >= self.cmg_outer_radius_m:
            raise ValueError(
                f"cmg_inner_radius_m must be below cmg_outer_radius_m "
                f"({self.cmg_outer_radius_m:g} m); got {self.cmg_inner_radius_m!r}")
        if self.water and max_submergence_m(self) <= 0.0:
            raise ValueError(
                f"these parameters leave no depth to lower the pile into: its top reaches the "
                f"gripper before its bottom reaches the sea (pile_length_m="
                f"{self.pile_length_m:g} must exceed gripper_height_m + "
                f"{GRIPPER_CLEARANCE_M:g} m clearance = "
                f"{self.gripper_height_m + GRIPPER_CLEARANCE_M:g} m)")

    # --- pile -------------------------------------------------------------------------
    @property
    def pile_outer_radius_m(self) -> float:
        return self.pile_diameter_m / 2.0

    @property
    def pile_inner_radius_m(self) -> float:
        return self.pile_diameter_m / 2.0 - self.pile_wall_m

    @property
    def pile_area_m2(self) -> float:
        """Steel cross-section (thesis 3.60)."""
        return math.pi * (self.pile_outer_radius_m ** 2 - self.pile_inner_radius_m ** 2)

    @property
    def pile_mass_kg(self) -> float:
        """Thesis 3.59."""
        return self.steel_density * self.pile_area_m2 * self.pile_length_m

    @property
    def pile_inertia_kgm2(self) -> float:
        """Pile inertia about its own centre (thesis 3.64)."""
        ro, ri = self.pile_outer_radius_m, self.pile_inner_radius_m
        return self.pile_mass_kg / 12.0 * (3.0 * (ro ** 2 + ri ** 2) + self.pile_length_m ** 2)

    @property
    def gripper_depth_below_tip_m(self) -> float:
        """``D_g = C_height - G_height`` (thesis 3.12)."""
        return self.crane_height_m - self.gripper_height_m

    # --- CMG --------------------------------------------------------------------------
    @property
    def cmg_mass_kg(self) -> float:
        return cmg_ring(self)[0] if self.cmg else 0.0

    @property
    def cmg_inertia_xy_kgm2(self) -> float:
        """Ring inertia about a diameter (thesis 3.116)."""
        return cmg_ring(self)[1] if self.cmg else 0.0

    @property
    def cmg_inertia_z_kgm2(self) -> float:
        """Ring inertia about its spin axis (thesis 3.117)."""
        return cmg_ring(self)[2] if self.cmg else 0.0

    @property
    def spin_rad_s(self) -> float:
        return self.spin_rpm * 2.0 * math.pi / 60.0

    @property
    def spin_momentum(self) -> float:
        """``H_s = I_z psi_dot0`` in N m s (0 without a CMG)."""
        return self.cmg_inertia_z_kgm2 * self.spin_rad_s

    @property
    def cmg_max_moment_Nm(self) -> float:
        """``H_s * nutation_rate_limit`` (thesis 3.119: 1157.8 kNm)."""
        return self.spin_momentum * self.nutation_rate_limit


# every field's check (check_fields); the checks between fields are in __post_init__
_PARAM_CHECKS = {
    "crane_height_m": check_positive, "gripper_height_m": check_nonnegative,
    "gripper_stiffness": check_nonnegative, "pile_length_m": check_positive,
    "pile_diameter_m": check_positive, "pile_wall_m": check_positive,
    "steel_density": check_positive, "wire_stiffness": check_positive,
    "water": check_bool, "water_density": check_positive,
    "added_mass_coefficient": check_nonnegative, "water_depth_m": check_positive,
    "cmg": check_bool, "cmg_thickness_m": check_positive,
    "cmg_outer_radius_m": check_positive, "cmg_inner_radius_m": check_nonnegative,
    "spin_rpm": check_nonnegative, "nutation_rate_limit": check_positive,
    "gravity": check_positive,
    "gravity_lever": functools.partial(check_choice, choices=GRAVITY_LEVERS),
}


#: ``spin_momentum_scale * dt`` at most, s: the gyroscopic (nutation) mode's frequency grows
#: with the spin momentum, and RK4 loses it at about twice this (scale 50 at dt = 0.05 s with
#: the thesis' unlimited linear CMG, 80 with the default CMG; 25 at dt = 0.1 s)
SPIN_SCALE_DT_S = 1.25


def scale_spin(p: SystemParams, spin_momentum_scale: float, dt: float) -> SystemParams:
    """``p`` with ``spin_momentum_scale`` times its spin and so its ``H_s`` (a bigger or
    smaller CMG), for an RK4 step of ``dt`` s: the scale must lie in
    ``(0, SPIN_SCALE_DT_S / dt]`` -- 25 at the default 0.05 s, where the CMG sizing studies
    use 0.25-5."""
    hi = SPIN_SCALE_DT_S / dt
    check_number("spin_momentum_scale", spin_momentum_scale, high=hi,
                 what=f" (times the spin momentum: beyond {SPIN_SCALE_DT_S:g} s / dt = {hi:g} "
                      f"the RK4 step of {dt:g} s cannot follow the gyroscopic mode)")
    return dataclasses.replace(p, spin_rpm=p.spin_rpm * spin_momentum_scale)


GRIPPER_CLEARANCE_M = 0.5     #: least distance of the pile top (hook) above the gripper


def max_submergence_m(p: SystemParams) -> float:
    """The deepest the pile can be lowered, m: the least of its length, the water depth
    (its bottom stays above the sea bed) and the submergence at which its top comes within
    :data:`GRIPPER_CLEARANCE_M` of the gripper (which must hold the pile below the top):
    ``D_g - clearance + L - C_height``. The one source of this limit for every entry point
    (scenario, environment ranges and options, lowering, command line). With the thesis'
    parameters it is the water depth, 40 m (the gripper limit is 69.5 m)."""
    return _depth_limit(p)[0]


def _depth_limit(p: SystemParams) -> tuple[float, str]:
    """The least limit of the submergence, m, and what sets it (for messages)."""
    top_limit = p.gripper_depth_below_tip_m - GRIPPER_CLEARANCE_M + p.pile_length_m \
        - p.crane_height_m
    limits = [(p.water_depth_m, f"water_depth_m={p.water_depth_m:g} keeps the pile's bottom "
                                "above the sea bed"),
              (p.pile_length_m, f"pile_length_m={p.pile_length_m:g}: the whole pile is under "
                                "water"),
              (top_limit, f"the pile's top stays {GRIPPER_CLEARANCE_M:g} m above the gripper "
                          f"(pile_length_m={p.pile_length_m:g}, crane_height_m="
                          f"{p.crane_height_m:g}, gripper_height_m={p.gripper_height_m:g})")]
    return min(limits, key=lambda lim: lim[0])


def depth_note(p: SystemParams) -> str:
    """`` (params.max_submergence_m = 40 m: water_depth_m=40 keeps ...)``: what limits the
    submergence, for the messages of every check against :func:`max_submergence_m`."""
    depth, why = _depth_limit(p)
    return f" (params.max_submergence_m = {depth:g} m: {why})"


def wire_length_for(p: SystemParams, submergence_m: float) -> tuple[float, float]:
    """Unstretched wire length ``L0`` (m) that holds the pile at rest at ``submergence_m``,
    and the static stretch (m), buoyancy included (thesis 3.74-3.75, with the CMG's weight).
    Linear in the submergence: a winch paying out at ``v`` lowers the pile at
    ``v / (1 + k_b / k_wire)``."""
    w = (p.pile_mass_kg + p.cmg_mass_kg) * p.gravity
    kb = p.pile_area_m2 * p.water_density * p.gravity if p.water else 0.0
    stretch = (w - kb * submergence_m) / p.wire_stiffness
    return submergence_m - stretch - p.pile_length_m + p.crane_height_m, stretch


def cmg_ring(p: SystemParams) -> tuple[float, float, float]:
    """Mass (kg), diametral inertia ``I_xy`` and spin inertia ``I_z`` (kg m^2) of the ring."""
    ro, ri, t = p.cmg_outer_radius_m, p.cmg_inner_radius_m, p.cmg_thickness_m
    m = math.pi * (ro ** 2 - ri ** 2) * t * p.steel_density
    ixy = m / 12.0 * (3.0 * (ro ** 2 + ri ** 2) + t ** 2)
    iz = 0.5 * m * (ro ** 2 + ri ** 2)
    return m, ixy, iz


@dataclass(frozen=True)
class Scenario:
    """Quantities derived from :class:`SystemParams` at one stage of the lowering.

    Lengths along the pile are measured from its top (the hook).
    """

    params: SystemParams
    wire_length_m: float          #: unstretched paid-out wire ``L0``
    submergence_m: float          #: submerged pile length ``L_sub`` at rest
    static_stretch_m: float       #: buoyancy-corrected static wire stretch (thesis 3.75)
    m_x: float                    #: horizontal mass: pile + CMG + trapped + added water
    m_z: float                    #: vertical (and gravitating) mass: pile + CMG
    trapped_mass_kg: float
    added_mass_kg: float
    inertia: float                #: pitch inertia ``I`` about the reference point (thesis 3.131)
    cg_from_top_m: float          #: ``L_cgtot``: reference point below the hook
    buoyancy_N: float             #: static buoyancy of the submerged steel

    @property
    def z_eq(self) -> float:
        """Equilibrium ``z`` of the reference point (thesis 3.68)."""
        return -(self.wire_length_m + self.static_stretch_m + self.cg_from_top_m)

    @property
    def static_tension_N(self) -> float:
        return self.params.wire_stiffness * self.static_stretch_m


def _static(p: SystemParams, l0: float) -> tuple[float, float]:
    """Static stretch and submergence for unstretched wire ``l0`` (thesis 3.74-3.75)."""
    w = (p.pile_mass_kg + p.cmg_mass_kg) * p.gravity
    k = p.wire_stiffness
    s_free = w / k
    dry_depth = l0 + p.pile_length_m - p.crane_height_m   # pile-bottom depth without stretch
    if not p.water or dry_depth + s_free <= 0.0:
        return s_free, max(dry_depth + s_free, 0.0) if p.water else 0.0
    kb = p.pile_area_m2 * p.water_density * p.gravity      # buoyancy per metre
    stretch = (w - kb * dry_depth) / (k + kb)
    return stretch, dry_depth + stretch


def scenario(p: SystemParams, *, submergence_m: float | None = None,
             wire_length_m: float | None = None) -> Scenario:
    """Derived quantities at a submergence (m) or a paid-out wire length (m).

    Give one of the two. In air (``p.water`` False) only ``wire_length_m`` makes sense;
    it defaults to the thesis' 75 m. In water the default is 15 m submergence (the thesis'
    tuning case). Raises ``ValueError`` for a submergence outside the pile, or a wire too
    short for the pile to hang above the gripper.
    """
    if submergence_m is not None and wire_length_m is not None:
        raise ValueError("give either submergence_m or wire_length_m, not both")
    default = ""
    if submergence_m is None and wire_length_m is None:
        if p.water:
            submergence_m, default = 15.0, "; 15 m is scenario()'s default"
        else:
            wire_length_m = 75.0
    kb = p.pile_area_m2 * p.water_density * p.gravity if p.water else 0.0
    if submergence_m is not None:
        if not p.water:
            raise ValueError("submergence_m needs water=True; give wire_length_m in air")
        check_number("submergence_m", submergence_m, strict=False, high=max_submergence_m(p),
                     what=depth_note(p) + default)
        l0, stretch = wire_length_for(p, submergence_m)
        check_number("wire_length_m", l0, what=" (the submergence asks for a negative wire)")
        sub = float(submergence_m)
    else:
        check_number("wire_length_m", wire_length_m)
        l0 = float(wire_length_m)
        stretch, sub = _static(p, l0)
        if p.water and sub > max_submergence_m(p):
            raise ValueError(f"wire_length_m={wire_length_m!r} submerges the pile {sub:.2f} m, "
                             f"beyond the maximum {max_submergence_m(p):.2f} m "
                             "(params.max_submergence_m)")
    # the pile top (hook) must stay above the gripper so that the gripper holds the pile
    top_depth = l0 + stretch                       # below the crane tip
    if top_depth >= p.gripper_depth_below_tip_m:
        raise ValueError(f"wire_length_m={l0:.3f} puts the pile top below the gripper "
                         f"(must be below {p.gripper_depth_below_tip_m - stretch:.3f} m)")
    if top_depth + p.pile_length_m <= p.gripper_depth_below_tip_m:
        raise ValueError(f"wire_length_m={l0:.3f} is too short: the pile bottom is above the "
                         f"gripper (need more than "
                         f"{p.gripper_depth_below_tip_m - p.pile_length_m - stretch:.3f} m)")
    if stretch <= 0.0:
        raise ValueError("the buoyancy exceeds the weight: the wire would be slack")

    rho = p.water_density
    ri, ro = p.pile_inner_radius_m, p.pile_outer_radius_m
    m_tm = math.pi * ri ** 2 * sub * rho if p.water else 0.0
    m_am = p.added_mass_coefficient * math.pi * ro ** 2 * sub * rho if p.water else 0.0
    m_mp, m_cmg = p.pile_mass_kg, p.cmg_mass_kg
    m_x = m_mp + m_cmg + m_tm + m_am
    m_z = m_mp + m_cmg
    l_mp = p.pile_length_m / 2.0
    l_am = p.pile_length_m - sub / 2.0
    l_cg = (l_mp * m_mp + l_am * (m_tm + m_am) + 0.0 * m_cmg) / m_x
    i_tm = m_tm / 12.0 * (3.0 * ri ** 2 + sub ** 2)
    r_am = math.sqrt(2.0) * ro                           # thesis 3.78
    i_am = m_am / 12.0 * (3.0 * (r_am ** 2 + ro ** 2) + sub ** 2)
    inertia = (p.pile_inertia_kgm2 + m_mp * (l_mp - l_cg) ** 2
               + i_am + m_am * (l_am - l_cg) ** 2
               + i_tm + m_tm * (l_am - l_cg) ** 2
               + m_cmg * l_cg ** 2)
    return Scenario(params=p, wire_length_m=l0, submergence_m=sub, static_stretch_m=stretch,
                    m_x=m_x, m_z=m_z, trapped_mass_kg=m_tm, added_mass_kg=m_am,
                    inertia=inertia, cg_from_top_m=l_cg, buoyancy_N=kb * sub)
