"""The installation vessel's first-order motions from a boundary-element solver (Capytaine,
the ``bem`` extra: ``pip install "monopile-cmg[bem]"``): the hull's mesh, its mass with the
pile on the hook, the radiation and diffraction problems over frequencies x wave
directions, and the RAOs with the viscous roll damping and the DP system's soft springs.
:func:`compute_raos` returns a :class:`gyro_env.physics.vessel.VesselTable`;
``monopile-cmg vessel-raos`` writes it (the shipped table is that command's output, so the
core install needs no BEM solver).

The hull (:class:`Hull`) is a documented simplification: a box (vertical sides, flat bottom,
rectangular waterplane) at the main dimensions of today's monopile-installation vessels
(DEME Orion 216.5 x 49 m, Jan De Nul Les Alizes 236 x 52 m): 230 x 50 m at a 10.5 m draft.
A box displaces more than a ship of the same dimensions (block coefficient 1 against about
0.75) and has sharper bilges; its hydrostatics have closed forms (the checks of
:mod:`gyro_env.physics.vessel`), and its heave, roll and pitch natural periods (10.5, 15.2
and 9.7 s from the shipped table) lie in the band of the waves that matter. The loading condition: KG 16 m above the
keel with the pile on the hook (a few thousand tonnes at the crane's boom tip raise it);
radii of gyration 0.35 B in roll and 0.25 L in pitch and yaw, the usual estimates. The
irregular frequencies of the box (from about 1.0 rad/s) are removed with a lid on the
waterplane."""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from gyro_env._util.optional import require
from gyro_env.params import check_fields, check_number, check_positive

__all__ = ["Hull", "Loading", "MESHES", "compute_raos", "DEFAULT_PERIODS_S", "DEFAULT_DIRECTIONS_DEG"]

RHO = 1025.0                   # sea water, kg/m^3
G = 9.81
DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")

# wave periods: 3-40 s, finer where the hull's modes are (6-16 s)
DEFAULT_PERIODS_S = tuple(float(t) for t in sorted({*np.round(np.geomspace(3.0, 40.0, 24), 3),
                                                    *np.round(np.arange(6.0, 18.01, 0.25), 3)}))
# the direction the waves travel to, from the bow (x), anticlockwise from above: 180 head seas
DEFAULT_DIRECTIONS_DEG = tuple(float(d) for d in range(0, 181, 15))
#: panel sizes (m) of the meshes: the shipped table's and the coarse one of the convergence check
MESHES = {"fine": 2.5, "coarse": 5.0}


@dataclass(frozen=True)
class Hull:
    """A box hull: length, beam and draft (m)."""

    length_m: float = 230.0
    beam_m: float = 50.0
    draft_m: float = 10.5
    name: str = "box 230 x 50 x 10.5 m (a monopile-installation monohull's main dimensions)"

    def __post_init__(self) -> None:
        check_fields(self, {"length_m": check_positive, "beam_m": check_positive,
                            "draft_m": check_positive, "name": lambda n, v: str(v)})

    @property
    def displacement_m3(self) -> float:
        return self.length_m * self.beam_m * self.draft_m


@dataclass(frozen=True)
class Loading:
    """The loading condition: the centre of gravity above the keel (m, with the pile on
    the hook), the radii of gyration as fractions of the beam (roll) and length (pitch,
    yaw), the viscous roll damping (fraction of critical) and the DP system's natural
    periods in surge, sway and yaw (s: soft horizontal springs)."""

    kg_m: float = 16.0
    roll_gyration_beam: float = 0.35
    pitch_gyration_length: float = 0.25
    yaw_gyration_length: float = 0.25
    roll_damping_ratio: float = 0.05
    dp_periods_s: tuple = (150.0, 150.0, 150.0)

    def __post_init__(self) -> None:
        check_fields(self, {"kg_m": check_positive, "roll_gyration_beam": check_positive,
                            "pitch_gyration_length": check_positive,
                            "yaw_gyration_length": check_positive,
                            "roll_damping_ratio": lambda n, v: check_number(n, v, strict=False, high=1.0),
                            "dp_periods_s": _three_periods})


def _three_periods(name: str, value) -> tuple:
    v = tuple(value) if isinstance(value, (tuple, list)) else None
    if v is None or len(v) != 3:
        raise ValueError(f"{name} must be three periods (s): surge, sway, yaw; got {value!r}")
    return tuple(check_positive(name, x) for x in v)


def _mesh(hull: Hull, panel_m: float):
    cpt = require("capytaine", "the vessel's BEM computation")
    # even counts along x and y: the mesh is built from one quarter (the hull's two planes
    # of symmetry), which Capytaine's solver uses
    res = (2 * max(1, round(hull.length_m / panel_m / 2)), 2 * max(1, round(hull.beam_m / panel_m / 2)),
           max(2, round(hull.draft_m / panel_m)))
    mesh = cpt.mesh_parallelepiped(size=(hull.length_m, hull.beam_m, hull.draft_m),
                                   center=(0.0, 0.0, -hull.draft_m / 2.0), resolution=res,
                                   missing_sides={"top"}, reflection_symmetry=True, name="hull")
    # the lid (irregular frequencies) needs no finer panels than the hull's
    return mesh, mesh.generate_lid(z=-0.01 * panel_m, faces_max_radius=1.5 * panel_m)


def _mass_matrix(hull: Hull, loading: Loading, mass: float, zg: float) -> np.ndarray:
    """The rigid-body mass matrix about the waterline origin (the reference point): the
    mass, the radii of gyration about the centre of gravity, and the coupling of the
    horizontal translations with the rotations through the height of the centre of gravity."""
    kxx = loading.roll_gyration_beam * hull.beam_m
    kyy = loading.pitch_gyration_length * hull.length_m
    kzz = loading.yaw_gyration_length * hull.length_m
    m = np.zeros((6, 6))
    m[0, 0] = m[1, 1] = m[2, 2] = mass
    m[3, 3] = mass * (kxx ** 2 + zg ** 2)
    m[4, 4] = mass * (kyy ** 2 + zg ** 2)
    m[5, 5] = mass * kzz ** 2
    m[0, 4] = m[4, 0] = mass * zg
    m[1, 3] = m[3, 1] = -mass * zg
    return m


def compute_raos(hull: Hull = Hull(), loading: Loading = Loading(), *, panel_m: float = 2.5,
                 periods_s=DEFAULT_PERIODS_S, directions_deg=DEFAULT_DIRECTIONS_DEG,
                 progress: bool = False):
    """The vessel's RAO table (:class:`gyro_env.physics.vessel.VesselTable`) from Capytaine:
    deep water, the waterline origin amidships as the reference point."""
    cpt = require("capytaine", "the vessel's BEM computation")
    xr = require("xarray", "the vessel's BEM computation")
    from gyro_env.physics.vessel import VesselTable, natural_frequency
    t0 = time.perf_counter()
    mesh, lid = _mesh(hull, panel_m)
    zg = loading.kg_m - hull.draft_m                  # z up from the waterline
    mass = RHO * hull.displacement_m3                 # floating freely: the displaced water
    body = cpt.FloatingBody(mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)),
                            lid_mesh=lid, center_of_mass=(0.0, 0.0, zg), mass=mass, name="vessel")
    stiffness = np.asarray(body.compute_hydrostatic_stiffness(rho=RHO, g=G).values, float)
    if stiffness[3, 3] <= 0.0 or stiffness[4, 4] <= 0.0:
        raise ValueError(f"kg_m = {loading.kg_m:g} m: the vessel is unstable (no positive "
                         "metacentric height in roll or pitch)")
    m = _mass_matrix(hull, loading, mass, zg)
    omega = np.sort(2.0 * math.pi / np.asarray(periods_s, float))
    dirs = np.radians(np.asarray(directions_deg, float))
    test = xr.Dataset(coords={"omega": omega, "wave_direction": dirs,
                              "radiating_dof": list(body.dofs), "water_depth": [np.inf],
                              "rho": [RHO], "g": [G]})
    ds = cpt.BEMSolver().fill_dataset(test, body, progress_bar=progress)
    A = np.asarray(ds["added_mass"].squeeze().transpose("omega", "radiating_dof", "influenced_dof").values, float)
    B = np.asarray(ds["radiation_damping"].squeeze().transpose("omega", "radiating_dof", "influenced_dof").values, float)
    F = np.asarray(ds["excitation_force"].squeeze().transpose("omega", "wave_direction", "influenced_dof").values)
    # the DP system: soft springs in surge, sway and yaw at the stated natural periods
    dp = np.zeros((6, 6))
    a0 = A[0]                                         # the longest period's added mass
    for j, T in zip((0, 1, 5), loading.dp_periods_s):
        dp[j, j] = (m[j, j] + a0[j, j]) * (2.0 * math.pi / T) ** 2
    # viscous roll damping: a fraction of critical at the roll natural frequency
    c44 = stiffness[3, 3]
    w_roll = natural_frequency(omega, m[3, 3] + A[:, 3, 3], c44)
    if w_roll is None:                               # no root on the grid: its nearer end
        w_roll = float(omega[0] if c44 < omega[0] ** 2 * (m[3, 3] + A[0, 3, 3]) else omega[-1])
    visc = np.zeros((6, 6))
    visc[3, 3] = 2.0 * loading.roll_damping_ratio * math.sqrt(c44 * (m[3, 3] + np.interp(
        w_roll, omega, A[:, 3, 3])))
    K = stiffness + dp
    rao = np.empty((omega.size, dirs.size, 6), complex)
    for i, w in enumerate(omega):
        H = -w ** 2 * (m + A[i]) - 1j * w * (B[i] + visc) + K
        rao[i] = np.linalg.solve(H, F[i].T).T
    provenance = {"solver": f"capytaine {cpt.__version__}", "water_depth": "infinite",
                  "rho_kg_m3": RHO, "g_m_s2": G, "panel_m": panel_m,
                  "panels": int(mesh.nb_faces), "lid_panels": int(lid.nb_faces),
                  "frequencies": int(omega.size), "directions": int(dirs.size),
                  "seconds": round(time.perf_counter() - t0, 1),
                  "command": "monopile-cmg vessel-raos"}
    return VesselTable(
        name=hull.name, omega=omega, direction_deg=np.degrees(dirs), rao=rao,
        mass=m, added_mass=A, radiation_damping=B, hydrostatic_stiffness=stiffness,
        dp_stiffness=dp, viscous_damping=visc, excitation=F,
        vessel={"hull": asdict(hull), "loading": {**asdict(loading),
                                                  "dp_periods_s": list(loading.dp_periods_s)},
                "mass_kg": mass, "zg_m": zg, "reference_point": "amidships on the waterline"},
        provenance=provenance)
