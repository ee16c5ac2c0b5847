"""System parameters of the monopile / crane wire / gripper / CMG model.

All quantities are SI (m, kg, s, N, rad) unless the name says otherwise. The defaults are the
thesis' tables 3.1 and 3.5 (see ``shared/SPEC.md`` §1).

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
CMG as a point mass at the pile top (SPEC slip 3.130).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

__all__ = ["SystemParams", "Scenario", "scenario", "cmg_ring", "max_submergence_m",
           "GRIPPER_CLEARANCE_M", "wire_length_for", "check_number", "check_bool", "check_int",
           "check_seed", "check_choice", "check_sequence", "SEED_MAX"]


def check_number(name: str, value: float, *, low: float = 0.0, strict: bool = True,
                 high: float = math.inf, finite: bool = False, what: str = "") -> float:
    """Raise ``ValueError`` naming ``name`` and its valid range if ``value`` is outside it
    (``strict``: ``value > low``; ``finite``: inf is refused too); returns it as a float.
    The one range check of the package's public inputs."""
    bad = (not isinstance(value, (int, float, np.integer, np.floating))
           or isinstance(value, bool) or math.isnan(value))
    if not bad:
        bad = ((value <= low if strict else value < low) or value > high
               or (finite and math.isinf(value)))
    if bad:
        lo = "(" if strict else "["
        rng = f"{lo}{low:g}, {high:g}]" if math.isfinite(high) else f"{lo}{low:g}, inf)"
        raise ValueError(f"{name} must be a number in {rng}{what}; got {value!r}")
    return float(value)


GRAVITY_LEVERS = ("steel_cg", "reference_point")
SEED_MAX = 2 ** 63          #: seeds are integers in [0, 2^63), stored and reported exactly


def check_bool(name: str, value) -> bool:
    """``value`` as a bool, or ``TypeError``: only ``True``/``False`` (and NumPy's) count."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False; got {value!r}")
    return bool(value)


def check_int(name: str, value, *, low: int = 0, high: int | None = None) -> int:
    """``value`` as an int in ``[low, high)``, or ``TypeError`` (not an integer: floats and
    bools are refused, even 2.0) / ``ValueError`` (out of range)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer; got {value!r} "
                        f"({type(value).__name__})")
    v = int(value)
    if v < low or (high is not None and v >= high):
        rng = f"[{low}, {high})" if high is not None else f">= {low}"
        raise ValueError(f"{name} must be an integer in {rng}; got {v}")
    return v


def check_seed(name: str, value) -> int:
    """A seed: a Python or NumPy integer in ``[0, 2^63)``."""
    return check_int(name, value, low=0, high=SEED_MAX)


def check_choice(name: str, value, choices: tuple):
    if not isinstance(value, (str, type(None))) or value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}; got {value!r}")
    return value


def check_sequence(name: str, value, *, length: int | None = None, what: str = "") -> tuple:
    """A list, tuple or 1-D array of real numbers as a tuple of floats (``TypeError``
    otherwise, naming ``name``)."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (list, tuple, np.ndarray)) \
            or np.ndim(value) != 1:
        raise TypeError(f"{name} must be a sequence of numbers{what}; got {value!r}")
    out = []
    for x in value:
        if isinstance(x, (bool, np.bool_)) or not isinstance(x, (int, float, np.integer,
                                                                  np.floating)):
            raise TypeError(f"{name} must hold real numbers{what}; got {value!r}")
        out.append(float(x))
    if length is not None and len(out) != length:
        raise ValueError(f"{name} must hold {length} numbers{what}; got {len(out)}")
    return tuple(out)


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
        for f in fields(self):
            v = getattr(self, f.name)
            if f.type in ("bool", bool):
                if not isinstance(v, bool):
                    raise ValueError(f"{f.name} must be True or False; got {v!r}")
        check_number("crane_height_m", self.crane_height_m, finite=True)
        check_number("gripper_height_m", self.gripper_height_m, strict=False,
                     high=self.crane_height_m, what=" (between sea level and the crane tip)")
        check_number("gripper_stiffness", self.gripper_stiffness, strict=False, finite=True)
        check_number("pile_length_m", self.pile_length_m, finite=True)
        check_number("pile_diameter_m", self.pile_diameter_m, finite=True)
        check_number("pile_wall_m", self.pile_wall_m, finite=True)
        if self.pile_wall_m >= self.pile_diameter_m / 2.0:
            raise ValueError(
                f"pile_wall_m must be below the pile radius {self.pile_diameter_m / 2:g} m; "
                f"got {self.pile_wall_m!r}")
        check_number("steel_density", self.steel_density, finite=True)
        check_number("wire_stiffness", self.wire_stiffness, finite=True)
        check_number("water_density", self.water_density, finite=True)
        check_number("added_mass_coefficient", self.added_mass_coefficient, strict=False,
                     finite=True)
        check_number("water_depth_m", self.water_depth_m, finite=True)
        check_number("cmg_thickness_m", self.cmg_thickness_m, finite=True)
        check_number("cmg_outer_radius_m", self.cmg_outer_radius_m, finite=True)
        check_number("cmg_inner_radius_m", self.cmg_inner_radius_m, strict=False, finite=True)
        if self.cmg_inner_radius_m >= self.cmg_outer_radius_m:
            raise ValueError(
                f"cmg_inner_radius_m must be below cmg_outer_radius_m "
                f"({self.cmg_outer_radius_m:g} m); got {self.cmg_inner_radius_m!r}")
        check_number("spin_rpm", self.spin_rpm, strict=False, finite=True)
        check_number("nutation_rate_limit", self.nutation_rate_limit, finite=True)
        check_number("gravity", self.gravity, finite=True)
        check_choice("gravity_lever", self.gravity_lever, GRAVITY_LEVERS)
        if self.water and max_submergence_m(self) <= 0.0:
            raise ValueError(
                f"these parameters leave no depth to lower the pile into: its top reaches the "
                f"gripper before its bottom reaches the sea (pile_length_m="
                f"{self.pile_length_m:g} must exceed crane_height_m - gripper_height_m + "
                f"{GRIPPER_CLEARANCE_M:g} m clearance - ... = "
                f"{self.crane_height_m - self.gripper_depth_below_tip_m + GRIPPER_CLEARANCE_M:g} m)")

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


GRIPPER_CLEARANCE_M = 0.5     #: least distance of the pile top (hook) above the gripper


def max_submergence_m(p: SystemParams) -> float:
    """The deepest the pile can be lowered, m: the least of its length, the water depth
    (its bottom stays above the sea bed) and the submergence at which its top comes within
    :data:`GRIPPER_CLEARANCE_M` of the gripper (which must hold the pile below the top):
    ``D_g - clearance + L - C_height``. The one source of this limit for every entry point
    (scenario, environment ranges and options, lowering, command line). With the thesis'
    parameters it is the water depth, 40 m (the gripper limit is 69.5 m)."""
    top_limit = p.gripper_depth_below_tip_m - GRIPPER_CLEARANCE_M + p.pile_length_m \
        - p.crane_height_m
    return min(p.pile_length_m, p.water_depth_m, top_limit)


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
    if submergence_m is None and wire_length_m is None:
        if p.water:
            submergence_m = 15.0
        else:
            wire_length_m = 75.0
    kb = p.pile_area_m2 * p.water_density * p.gravity if p.water else 0.0
    if submergence_m is not None:
        if not p.water:
            raise ValueError("submergence_m needs water=True; give wire_length_m in air")
        check_number("submergence_m", submergence_m, strict=False, high=max_submergence_m(p),
                     what=" (the pile's length, the water depth and the gripper allow no more:"
                          " params.max_submergence_m)")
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
