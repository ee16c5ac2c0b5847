"""The installation vessel's first-order motions: a table of response amplitude operators
(RAOs: the motion per metre of wave amplitude, 6 degrees of freedom, frequency x wave
direction) at the vessel's reference point, with the matrices it was solved from.

* :class:`VesselTable` -- the table and its matrices (mass, added mass, radiation damping,
  hydrostatic stiffness, the DP system's springs, the viscous roll damping);
  :meth:`~VesselTable.rao_at` interpolates it; :meth:`~VesselTable.natural_periods_s`
  solves ``w_n^2 (M + A(w_n)) = C`` per degree of freedom from the table's own matrices.
* :func:`load_vessel` -- the shipped vessel (``"box230"``: a box hull at a monopile
  installation vessel's main dimensions, :mod:`gyro_env.physics.vessel_bem`) or a user's
  table; :func:`read_rao_csv` / :func:`write_rao_csv` the documented CSV format;
  :func:`from_capytaine` a Capytaine dataset (the ``bem`` extra).
* :func:`box_hydrostatics` -- the closed forms of a box hull's heave, roll and pitch
  stiffness, ``C33 = rho g L B``, ``C44 = rho g V GM_T``, ``C55 = rho g V GM_L``.

**Conventions.** Deep water; the reference point amidships on the waterline; ``x`` forward,
``z`` up. ``direction_deg`` is the direction the waves travel to, from the bow (``x``),
anticlockwise seen from above: 180 is head seas, 90 waves from starboard travelling to port,
0 following seas. Motions are complex amplitudes per metre of wave amplitude, in Capytaine's
convention: a wave ``eta = Re(a exp(-i w t))`` at the reference point gives the motion
``Re(a RAO exp(-i w t))``; translations in m/m, rotations in rad/m (the CSV may give deg/m).

**The CSV format** (one row per frequency, direction and degree of freedom; ``#`` lines are
comments, the first of them ``# MonopileCMG vessel RAO table``)::

    omega_rad_s,direction_deg,dof,amplitude,phase_deg,unit
    0.157,180,heave,0.998,-0.2,m/m
    ...

with every degree of freedom (``surge, sway, heave, roll, pitch, yaw``) at every frequency
and direction. The matrices (for the natural periods) sit beside it in a JSON file of the
same name (``.json``), with the table's provenance; a CSV without one gives the RAOs only."""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["VesselTable", "natural_frequency", "load_vessel", "read_rao_csv", "write_rao_csv", "from_capytaine",
           "box_hydrostatics", "DOFS", "UNITS", "VESSELS", "VesselTableError"]

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
ROTATIONS = ("roll", "pitch", "yaw")
#: the units an amplitude may be given in -> its factor to the table's (m/m, rad/m)
UNITS = {"m/m": 1.0, "rad/m": 1.0, "deg/m": math.pi / 180.0}
HEADER = "# MonopileCMG vessel RAO table"
COLUMNS = ("omega_rad_s", "direction_deg", "dof", "amplitude", "phase_deg", "unit")
MATRICES = ("mass", "hydrostatic_stiffness", "dp_stiffness", "viscous_damping")
MAX_ROWS = 2_000_000
_DATA = Path(__file__).resolve().parents[1] / "data"
#: the shipped vessels: name -> the table's file in the package's data
VESSELS = {"box230": "vessel_box230_raos.csv", "box230_coarse": "vessel_box230_coarse_raos.csv"}


class VesselTableError(ValueError):
    """A malformed RAO table: the message starts with the file and names the field."""


@dataclass
class VesselTable:
    """RAOs ``rao[i_omega, i_direction, dof]`` (complex; m/m and rad/m) on the grid
    ``omega`` (rad/s, increasing) x ``direction_deg``, and the matrices about the reference
    point that produced them (6 x 6; ``added_mass`` and ``radiation_damping`` per
    frequency; any may be None for a table of RAOs only)."""

    name: str
    omega: np.ndarray
    direction_deg: np.ndarray
    rao: np.ndarray
    mass: np.ndarray | None = None
    added_mass: np.ndarray | None = None
    radiation_damping: np.ndarray | None = None
    hydrostatic_stiffness: np.ndarray | None = None
    dp_stiffness: np.ndarray | None = None
    viscous_damping: np.ndarray | None = None
    #: the wave excitation per metre of wave amplitude (``(frequencies, directions, 6)``,
    #: complex; N/m and N m/m): with the matrices, what the RAOs solve
    excitation: np.ndarray | None = None
    vessel: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    source: str = ""

    def __post_init__(self) -> None:
        _check_table(self, self.source or self.name)

    @property
    def periods_s(self) -> np.ndarray:
        return 2.0 * math.pi / self.omega

    def rao_at(self, omega, direction_deg) -> np.ndarray:
        """The complex RAOs (``(..., 6)``) at frequencies ``omega`` (rad/s) and directions
        (deg), bilinear in frequency and direction (real and imaginary parts); outside the
        frequency grid, held at its ends (below the lowest frequency the vessel follows the
        wave: the table's longest period); a direction outside the table's range is an
        error, after mapping the port side onto the starboard one by the hull's symmetry
        (``d -> 360 - d``) where the table covers only 0-180 deg."""
        w = np.asarray(omega, float)
        d = np.mod(np.asarray(direction_deg, float), 360.0)
        lo, hi = float(self.direction_deg.min()), float(self.direction_deg.max())
        mirror = lo >= 0.0 and hi <= 180.0 + 1e-9
        sign = np.ones(d.shape + (6,))
        if mirror:
            port = d > 180.0 + 1e-9
            d = np.where(port, 360.0 - d, d)
            sign[port] = (1.0, -1.0, 1.0, -1.0, 1.0, -1.0)   # sway, roll, yaw change sign
        grid, table = self.direction_deg, self.rao
        step = np.diff(grid).max() if grid.size > 1 else 360.0
        if not mirror and grid.size > 1 and 360.0 - (hi - lo) <= step + 1e-9:
            # the table goes round the circle: close it (the first direction again at +360)
            grid = np.r_[grid, grid[0] + 360.0]
            table = np.concatenate([table, table[:, :1]], axis=1)
            d = np.where(d < lo, d + 360.0, d)
            hi = lo + 360.0
        if np.any((d < lo - 1e-9) | (d > hi + 1e-9)):
            raise ValueError(f"{self.name}: the table covers wave directions {lo:g}-{hi:g} deg; "
                             f"asked for {np.unique(np.round(d, 3))[:5].tolist()}")
        out = np.empty(np.broadcast(w, d).shape + (6,), complex)
        ww, dd = np.broadcast_arrays(w, d)
        for j in range(6):
            for part in ("real", "imag"):
                tab = getattr(table[:, :, j], part)
                v = _bilinear(self.omega, grid, tab, ww, dd)
                if part == "real":
                    out[..., j] = v
                else:
                    out[..., j] += 1j * v
        return out * sign

    def natural_periods_s(self) -> dict:
        """Heave, roll and pitch natural periods from the table's own matrices: the root of
        ``w^2 (M_jj + A_jj(w)) = C_jj`` on the frequency grid (A interpolated linearly)."""
        if self.mass is None or self.added_mass is None or self.hydrostatic_stiffness is None:
            raise ValueError(f"{self.name}: the table lacks the matrices for natural periods "
                             "(mass, added_mass, hydrostatic_stiffness in the .json beside it)")
        out = {}
        for j, name in ((2, "heave"), (3, "roll"), (4, "pitch")):
            w = natural_frequency(self.omega, self.mass[j, j] + self.added_mass[:, j, j],
                                  self.hydrostatic_stiffness[j, j])
            out[name] = math.nan if w is None else 2.0 * math.pi / w
        return out

    def peak_period_s(self, dof: str, direction_deg: float) -> float:
        """The period of the largest RAO amplitude of ``dof`` at a tabulated direction."""
        j, k = DOFS.index(dof), _index(self.direction_deg, direction_deg, self.name)
        return float(self.periods_s[int(np.argmax(np.abs(self.rao[:, k, j])))])


def natural_frequency(omega: np.ndarray, inertia: np.ndarray, stiffness: float) -> float | None:
    """The first frequency of the grid ``omega`` where ``w^2 inertia(w) = stiffness``
    (``inertia`` per frequency; linear between the grid's points), or None without a root."""
    f = stiffness - omega ** 2 * inertia
    k = np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:]))
    if not k.size:
        return None
    i = int(k[0])
    return float(omega[i] - f[i] * (omega[i + 1] - omega[i]) / (f[i + 1] - f[i]))


def _index(grid: np.ndarray, value: float, name: str) -> int:
    k = np.flatnonzero(np.isclose(grid, value))
    if not k.size:
        raise ValueError(f"{name}: no direction {value:g} deg in the table ({grid.tolist()})")
    return int(k[0])


def _bilinear(xg, yg, tab, x, y):
    x = np.clip(x, xg[0], xg[-1])
    i = np.clip(np.searchsorted(xg, x) - 1, 0, xg.size - 2)
    tx = (x - xg[i]) / (xg[i + 1] - xg[i])
    if yg.size == 1:
        return tab[i, 0] * (1 - tx) + tab[i + 1, 0] * tx
    k = np.clip(np.searchsorted(yg, y) - 1, 0, yg.size - 2)
    ty = np.clip((y - yg[k]) / (yg[k + 1] - yg[k]), 0.0, 1.0)
    return ((tab[i, k] * (1 - tx) + tab[i + 1, k] * tx) * (1 - ty)
            + (tab[i, k + 1] * (1 - tx) + tab[i + 1, k + 1] * tx) * ty)


def _check_table(t: VesselTable, where: str) -> None:
    def bad(field_: str, what: str):
        raise VesselTableError(f"{where}: {field_} {what}")

    t.omega = np.asarray(t.omega, float)
    t.direction_deg = np.asarray(t.direction_deg, float)
    t.rao = np.asarray(t.rao, complex)
    if t.direction_deg.ndim == 1 and np.all(np.isfinite(t.direction_deg)) and (
            np.any(t.direction_deg < 0.0) or np.any(t.direction_deg >= 360.0)) \
            and t.rao.ndim == 3 and t.rao.shape[1] == t.direction_deg.size:
        # directions as Capytaine's [-pi, pi) or any other turn: onto [0, 360), sorted
        d = np.mod(t.direction_deg, 360.0)
        order = np.argsort(d, kind="stable")
        t.direction_deg, t.rao = d[order], t.rao[:, order]
    if t.omega.ndim != 1 or t.omega.size < 2:
        bad("omega_rad_s", "must hold at least two frequencies")
    if not np.all(np.isfinite(t.omega)) or np.any(t.omega <= 0):
        bad("omega_rad_s", "must be finite and positive")
    if np.any(np.diff(t.omega) <= 0):
        bad("omega_rad_s", "must increase")
    if t.direction_deg.ndim != 1 or t.direction_deg.size < 1 or np.any(np.diff(t.direction_deg) <= 0) \
            or not np.all(np.isfinite(t.direction_deg)):
        bad("direction_deg", "must be finite and increasing")
    if t.rao.shape != (t.omega.size, t.direction_deg.size, 6):
        bad("rao", f"must have the shape (frequencies, directions, 6) = "
                   f"({t.omega.size}, {t.direction_deg.size}, 6); got {t.rao.shape}")
    if not np.all(np.isfinite(t.rao)):
        bad("amplitude", "must be finite (NaN or inf in the table)")
    for name in MATRICES:
        v = getattr(t, name)
        if v is not None:
            v = _finite(v, (6, 6))
            if v is None:
                bad(name, "must be a finite 6 x 6 matrix")
            setattr(t, name, v)
    if t.excitation is not None:
        t.excitation = np.asarray(t.excitation, complex)
        if t.excitation.shape != t.rao.shape or not np.all(np.isfinite(t.excitation)):
            bad("excitation", f"must be finite, of the RAOs' shape {t.rao.shape}")
    for name in ("added_mass", "radiation_damping"):
        v = getattr(t, name)
        if v is not None:
            v = _finite(v, (t.omega.size, 6, 6))
            if v is None:
                bad(name, f"must be finite, one 6 x 6 matrix per frequency ({t.omega.size})")
            setattr(t, name, v)


# ---------------------------------------------------------------- files

def write_rao_csv(table: VesselTable, path: str | Path) -> Path:
    """The table in the documented CSV format, its matrices and provenance in the JSON
    beside it; written whole (a temporary file renamed)."""
    path = Path(path)
    lines = [HEADER, f"# vessel: {table.name}",
             "# direction_deg: where the waves travel to, from the bow, anticlockwise from "
             "above (180 head seas); phases in Capytaine's exp(-i w t) convention",
             ",".join(COLUMNS)]
    for i, w in enumerate(table.omega):
        for k, d in enumerate(table.direction_deg):
            for j, dof in enumerate(DOFS):
                z = table.rao[i, k, j]
                unit = "rad/m" if dof in ROTATIONS else "m/m"
                lines.append(f"{w:.6g},{d:g},{dof},{abs(z):.6e},{math.degrees(math.atan2(z.imag, z.real)):.4f},{unit}")
    _atomic_write(path, "\n".join(lines) + "\n")
    side = {"name": table.name, "vessel": table.vessel, "provenance": table.provenance}
    for name in MATRICES + ("added_mass", "radiation_damping"):
        v = getattr(table, name)
        side[name] = None if v is None else np.asarray(v).tolist()
    side["excitation"] = None if table.excitation is None else [
        np.asarray(table.excitation).real.tolist(), np.asarray(table.excitation).imag.tolist()]
    _atomic_write(path.with_suffix(".json"), json.dumps(side, indent=0) + "\n")
    return path


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def read_rao_csv(path: str | Path) -> VesselTable:
    """A table in the documented CSV format (and its ``.json`` beside it, if any); a
    malformed file is refused naming the file, the row and the field."""
    from gyro_env._util.files import read_json, read_text
    path = Path(path)
    text = read_text(path, "vessel RAO table")
    rows = [r for r in csv.reader(io.StringIO(text)) if r and not r[0].lstrip().startswith("#")]
    if not text.lstrip().startswith(HEADER):
        raise VesselTableError(f"{path}: not a vessel RAO table (its first line must be "
                               f"{HEADER!r})")
    if not rows or tuple(c.strip() for c in rows[0]) != COLUMNS:
        raise VesselTableError(f"{path}: the columns must be {','.join(COLUMNS)}")
    if len(rows) - 1 > MAX_ROWS:
        raise VesselTableError(f"{path}: more than {MAX_ROWS} rows")
    entries = {}
    for n, r in enumerate(rows[1:], start=2):
        if len(r) != len(COLUMNS):
            raise VesselTableError(f"{path}: row {n}: {len(r)} fields, expected {len(COLUMNS)}")
        try:
            w, d = float(r[0]), float(r[1])
            amp, ph = float(r[3]), float(r[4])
        except ValueError:
            raise VesselTableError(f"{path}: row {n}: omega_rad_s, direction_deg, amplitude "
                                   "and phase_deg must be numbers") from None
        dof, unit = r[2].strip(), r[5].strip()
        if dof not in DOFS:
            raise VesselTableError(f"{path}: row {n}: dof must be one of {DOFS}; got {dof!r}")
        if unit not in UNITS or (unit == "m/m") != (dof not in ROTATIONS):
            ok = "m/m" if dof not in ROTATIONS else "rad/m or deg/m"
            raise VesselTableError(f"{path}: row {n}: unit of {dof} must be {ok}; got {unit!r}")
        if not all(math.isfinite(x) for x in (w, d, amp, ph)):
            raise VesselTableError(f"{path}: row {n}: a value is not finite (NaN or inf)")
        if w <= 0 or amp < 0:
            raise VesselTableError(f"{path}: row {n}: omega_rad_s must be positive and "
                                   "amplitude non-negative")
        key = (w, d, dof)
        if key in entries:
            raise VesselTableError(f"{path}: row {n}: a second row for omega {w:g}, "
                                   f"direction {d:g}, {dof}")
        entries[key] = amp * UNITS[unit] * complex(math.cos(math.radians(ph)), math.sin(math.radians(ph)))
    omega = np.array(sorted({k[0] for k in entries}))
    dirs = np.array(sorted({k[1] for k in entries}))
    if len(entries) != omega.size * dirs.size * 6:        # before allocating the grid
        have = {(w, d) for w, d, _ in entries}
        for w in omega:
            for d in dirs:
                for dof in DOFS:
                    if (w, d, dof) not in entries:
                        raise VesselTableError(
                            f"{path}: no row for omega {w:g}, direction {d:g}, {dof} (every "
                            f"dof at every frequency and direction; {len(have)} of "
                            f"{omega.size * dirs.size} pairs given)")
    rao = np.empty((omega.size, dirs.size, 6), complex)         # every entry given (counted)
    for (w, d, dof), z in entries.items():
        rao[np.searchsorted(omega, w), np.searchsorted(dirs, d), DOFS.index(dof)] = z
    side = {}
    sp = path.with_suffix(".json")
    if sp.is_file():
        side = _read_sidecar(sp, read_json(sp, "vessel RAO matrices"), omega.size)
    name = next((line[len("# vessel:"):].strip() for line in text.splitlines()
                 if line.startswith("# vessel:")), path.stem)
    return VesselTable(name=name, omega=omega, direction_deg=dirs, rao=rao,
                       **{k: side.get(k) for k in MATRICES + ("added_mass", "radiation_damping")},
                       excitation=side.get("excitation"),
                       vessel=side.get("vessel") or {}, provenance=side.get("provenance") or {},
                       source=str(path))


def _read_sidecar(sp: Path, side, n_omega: int) -> dict:
    """The matrices and provenance beside a CSV, each field checked, errors naming the .json."""
    if not isinstance(side, dict):
        raise VesselTableError(f"{sp}: must be a JSON object")
    out = {}
    for key in ("vessel", "provenance"):
        v = side.get(key)
        if v is not None and not isinstance(v, dict):
            raise VesselTableError(f"{sp}: {key} must be an object")
        out[key] = v
    shapes = {**{k: (6, 6) for k in MATRICES},
              "added_mass": (n_omega, 6, 6), "radiation_damping": (n_omega, 6, 6)}
    for key, shape in shapes.items():
        if side.get(key) is not None:
            out[key] = _finite(side[key], shape)
            if out[key] is None:
                raise VesselTableError(f"{sp}: {key} must be finite numbers of the shape {shape}")
    v = side.get("excitation")
    if v is not None:
        a = _finite(v)
        if a is None or a.ndim != 4 or a.shape[0] != 2 or a.shape[1] != n_omega or a.shape[3] != 6:
            raise VesselTableError(f"{sp}: excitation must be [real, imaginary] parts of the "
                                   f"shape (frequencies {n_omega}, directions, 6)")
        out["excitation"] = a[0] + 1j * a[1]
    return out


def _finite(value, shape: tuple | None = None) -> np.ndarray | None:
    """``value`` as a float array of ``shape`` (any, if None) with only finite numbers, or
    None (not numbers, ragged, another shape, NaN or inf)."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if (shape is not None and a.shape != shape) or not np.all(np.isfinite(a)):
        return None
    return a


def load_vessel(name_or_path: str | Path = "box230") -> VesselTable:
    """A shipped vessel by name (:data:`VESSELS`) or a table file (CSV)."""
    if isinstance(name_or_path, str) and name_or_path in VESSELS:
        return read_rao_csv(_DATA / VESSELS[name_or_path])
    p = Path(name_or_path)
    if not p.is_file():
        raise FileNotFoundError(f"vessel {str(name_or_path)!r}: neither a shipped vessel "
                                f"({sorted(VESSELS)}) nor a file")
    return read_rao_csv(p)


def from_capytaine(dataset, *, name: str = "capytaine", rao=None) -> VesselTable:
    """A Capytaine dataset (``BEMSolver.fill_dataset``, with the body's inertia and
    hydrostatics) as a table: its RAOs (``capytaine.post_pro.rao``, or ``rao`` if given) and
    matrices. Its ``wave_direction`` (rad, where the waves travel to) becomes
    ``direction_deg``."""
    from gyro_env._util.optional import require
    cpt = require("capytaine", "reading a Capytaine dataset")
    r = cpt.post_pro.rao(dataset) if rao is None else rao
    keep = ("omega", "wave_direction", "radiating_dof", "influenced_dof")
    r = r.squeeze([d for d in r.dims if r.sizes[d] == 1 and d not in keep])
    r = r.transpose("omega", "wave_direction", "radiating_dof")
    ds = dataset.squeeze([d for d in dataset.dims if dataset.sizes[d] == 1 and d not in keep])
    return VesselTable(
        name=name, omega=np.asarray(r["omega"].values, float),
        direction_deg=np.degrees(np.asarray(r["wave_direction"].values, float)),
        rao=np.asarray(r.values),
        mass=np.asarray(ds["inertia_matrix"].values, float) if "inertia_matrix" in ds else None,
        added_mass=np.asarray(ds["added_mass"].transpose("omega", "radiating_dof", "influenced_dof").values, float),
        radiation_damping=np.asarray(ds["radiation_damping"].transpose("omega", "radiating_dof", "influenced_dof").values, float),
        hydrostatic_stiffness=np.asarray(ds["hydrostatic_stiffness"].values, float)
        if "hydrostatic_stiffness" in ds else None, provenance={"solver": "capytaine"})


def box_hydrostatics(length_m: float, beam_m: float, draft_m: float, kg_m: float,
                     rho: float = 1025.0, g: float = 9.81) -> dict:
    """A box hull's closed forms: ``C33 = rho g L B``, ``C44 = rho g V GM_T``,
    ``C55 = rho g V GM_L`` with ``GM = KB + BM - KG``, ``KB = T / 2``, ``BM_T = B^2 / (12 T)``,
    ``BM_L = L^2 / (12 T)`` (N/m and N m/rad)."""
    v = length_m * beam_m * draft_m
    kb = draft_m / 2.0
    gm_t = kb + beam_m ** 2 / (12.0 * draft_m) - kg_m
    gm_l = kb + length_m ** 2 / (12.0 * draft_m) - kg_m
    return {"C33": rho * g * length_m * beam_m, "C44": rho * g * v * gm_t,
            "C55": rho * g * v * gm_l, "GM_T": gm_t, "GM_L": gm_l, "volume_m3": v}
