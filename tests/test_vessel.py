"""The installation vessel's RAO table (gyro_env.physics.vessel): its hydrostatics against the
box hull's closed forms, the long-wave limits, the natural periods from its own matrices
against the RAO peaks, the zeros symmetry demands, mesh convergence, and a malformed
table refused in one line naming the file and the field."""

import math

import numpy as np
import pytest

from gyro_env.physics.vessel import (DOFS, VesselTable, VesselTableError, box_hydrostatics,
                                     load_vessel, read_rao_csv, write_rao_csv)

HULL = dict(length_m=230.0, beam_m=50.0, draft_m=10.5, kg_m=16.0)
HEAD, BEAM = 180.0, 90.0


@pytest.fixture(scope="module")
def fine():
    return load_vessel("box230")


@pytest.fixture(scope="module")
def coarse():
    return load_vessel("box230_coarse")


def _rao(t, dof, direction):
    return np.abs(t.rao[:, list(t.direction_deg).index(direction), DOFS.index(dof)])


def test_the_table_records_its_vessel_and_provenance(fine):
    assert fine.vessel["hull"]["length_m"] == HULL["length_m"]
    assert fine.vessel["loading"]["kg_m"] == HULL["kg_m"]
    assert fine.provenance["solver"].startswith("capytaine")
    assert fine.provenance["panels"] > 2000 and fine.provenance["command"].startswith(
        "monopile-cmg vessel-raos")
    assert fine.direction_deg[0] == 0.0 and fine.direction_deg[-1] == 180.0


def test_hydrostatic_stiffness_is_the_box_hulls_closed_form(fine):
    """C33 = rho g L B, C44 = rho g V GM_T, C55 = rho g V GM_L within 1 % (a KG taken from
    the keel instead of the waterline, or the pile's mass left out, moves C44 by tens of %)."""
    ref = box_hydrostatics(**HULL)
    c = fine.hydrostatic_stiffness
    for j, key in ((2, "C33"), (3, "C44"), (4, "C55")):
        assert c[j, j] == pytest.approx(ref[key], rel=0.01), key
    assert fine.mass[0, 0] == pytest.approx(1025.0 * ref["volume_m3"], rel=1e-12)


def test_long_waves_are_followed(fine):
    """At 40 s the vessel rides the wave: heave -> 1, pitch (head seas) and roll (beam seas)
    -> the wave slope k = w^2 / g."""
    i = int(np.argmin(fine.omega))
    k = fine.omega[i] ** 2 / 9.81
    assert _rao(fine, "heave", HEAD)[i] == pytest.approx(1.0, abs=0.03)
    assert _rao(fine, "heave", BEAM)[i] == pytest.approx(1.0, abs=0.03)
    assert _rao(fine, "pitch", HEAD)[i] == pytest.approx(k, rel=0.05)
    assert _rao(fine, "roll", BEAM)[i] == pytest.approx(k, rel=0.05)


def test_symmetry_zeros(fine):
    """Head and following seas: no sway, roll or yaw; beam seas on a fore-aft symmetric hull:
    no surge, pitch or yaw (a direction convention off by 90 deg breaks both)."""
    for d in (0.0, HEAD):
        for dof in ("sway", "roll", "yaw"):
            assert _rao(fine, dof, d).max() < 1e-6 * max(_rao(fine, "heave", d).max(), 1e-9), (d, dof)
    for dof in ("surge", "pitch", "yaw"):
        scale = 1.0 if dof == "surge" else _rao(fine, "roll", BEAM).max()
        assert _rao(fine, dof, BEAM).max() < 1e-4 * scale, dof


def test_natural_periods_from_the_tables_matrices_are_at_the_rao_peaks(fine):
    """w_n^2 (M + A(w_n)) = C from the table's own mass, added mass and stiffness: within 5 %
    of the period of the largest RAO for heave and roll in beam seas. Pitch in head seas
    peaks where the long hull's excitation allows (the waves at its 9.7 s natural period are
    shorter than the hull, their pressure cancels along it), so its check is the peak of the
    pitch admittance |1 / H_55(w)|, the motion per unit moment (a mass, added mass or
    stiffness mixed up between the table's matrices and its RAOs breaks these)."""
    tn = fine.natural_periods_s()
    assert 7.0 < tn["heave"] < 13.0 and 10.0 < tn["roll"] < 20.0 and 6.0 < tn["pitch"] < 13.0, tn
    assert fine.peak_period_s("roll", BEAM) == pytest.approx(tn["roll"], rel=0.05)
    assert fine.peak_period_s("heave", BEAM) == pytest.approx(tn["heave"], rel=0.05)
    w, j = fine.omega, 4
    h = (-w ** 2 * (fine.mass[j, j] + fine.added_mass[:, j, j])
         - 1j * w * (fine.radiation_damping[:, j, j] + fine.viscous_damping[j, j])
         + fine.hydrostatic_stiffness[j, j] + fine.dp_stiffness[j, j])
    assert fine.periods_s[np.argmax(1.0 / np.abs(h))] == pytest.approx(tn["pitch"], rel=0.05)


def test_mesh_convergence(fine, coarse):
    """The coarse (5 m panels) and the shipped (2.5 m) mesh agree at 5-15 s, where the pile's
    sea states are: every response's largest value within 5 %, the natural periods within 2 %, and
    every value within 5 % of the peak -- but for the beam-sea roll and sway on the flanks of
    the roll resonance (within 15 % of its period), where the coarse mesh's 1 % longer
    roll period (its waterplane's inertia, summed over panel centres, is 1 % low) moves a
    sharp peak's flank by up to 12 % of the peak."""
    assert np.array_equal(fine.omega, coarse.omega)
    p = fine.periods_s
    band = (p >= 5.0) & (p <= 15.0)
    t_roll = fine.natural_periods_s()["roll"]
    for name, tf in fine.natural_periods_s().items():
        assert coarse.natural_periods_s()[name] == pytest.approx(tf, rel=0.02), name
    for dof, d in (("heave", HEAD), ("pitch", HEAD), ("surge", HEAD), ("heave", BEAM),
                   ("sway", BEAM), ("roll", BEAM)):
        a, b = _rao(fine, dof, d), _rao(coarse, dof, d)
        assert b.max() == pytest.approx(a.max(), rel=0.05), (dof, d)
        near_roll = (np.abs(p / t_roll - 1.0) < 0.15) if dof in ("roll", "sway") else np.zeros_like(band)
        keep = band & ~near_roll
        err = np.max(np.abs(a - b)[keep]) / a[band].max()
        assert err < 0.05, (dof, d, err)


def test_interpolation_returns_the_grid_and_mirrors_the_port_side(fine):
    i, k = 20, list(fine.direction_deg).index(120.0)
    np.testing.assert_allclose(fine.rao_at(fine.omega[i], 120.0), fine.rao[i, k], rtol=1e-12)
    port = fine.rao_at(fine.omega[i], 240.0)
    np.testing.assert_allclose(port, fine.rao[i, k] * np.array([1, -1, 1, -1, 1, -1]), rtol=1e-12)
    with pytest.raises(ValueError, match="covers wave directions"):
        VesselTable("t", fine.omega, np.array([90.0, 180.0]), fine.rao[:, -7:][:, [0, 6]]).rao_at(1.0, 45.0)


def test_a_table_written_is_read_back(fine, tmp_path):
    f = write_rao_csv(fine, tmp_path / "t.csv")
    back = read_rao_csv(f)
    np.testing.assert_allclose(back.rao, fine.rao, rtol=2e-5, atol=1e-9)
    np.testing.assert_array_equal(back.hydrostatic_stiffness, fine.hydrostatic_stiffness)
    assert back.natural_periods_s() == fine.natural_periods_s()


def _csv(tmp_path, rows, header="# MonopileCMG vessel RAO table",
         columns="omega_rad_s,direction_deg,dof,amplitude,phase_deg,unit"):
    f = tmp_path / "bad.csv"
    f.write_text("\n".join([header, columns] + rows) + "\n")
    return f


def _rows(omegas=(0.5, 1.0), directions=(180.0,), skip=None, unit=None):
    out = []
    for w in omegas:
        for d in directions:
            for dof in DOFS:
                if (w, d, dof) == skip:
                    continue
                u = unit or ("rad/m" if dof in ("roll", "pitch", "yaw") else "m/m")
                out.append(f"{w},{d},{dof},0.5,10.0,{u}")
    return out


@pytest.mark.parametrize("make,match", [
    (lambda p: _csv(p, _rows(), header="# something else"), "not a vessel RAO table"),
    (lambda p: _csv(p, _rows(), columns="omega,direction,dof,amp,phase,unit"), "the columns must be"),
    (lambda p: _csv(p, _rows() + ["0.7,180,heave,nan,0,m/m"]), r"row \d+: a value is not finite"),
    (lambda p: _csv(p, _rows() + ["-0.7,180,heave,1,0,m/m"]), r"row \d+: omega_rad_s must be positive"),
    (lambda p: _csv(p, _rows() + ["0.5,180,heave,1,0,m/m"]), r"row \d+: a second row"),
    (lambda p: _csv(p, _rows(skip=(1.0, 180.0, "yaw"))), "no row for omega 1, direction 180, yaw"),
    (lambda p: _csv(p, _rows() + ["0.7,180,heave,1,0,ft/m"]), r"row \d+: unit of heave must be m/m"),
    (lambda p: _csv(p, _rows() + ["0.7,180,roll,1,0,m/m"]), r"row \d+: unit of roll must be rad/m"),
    (lambda p: _csv(p, _rows() + ["0.7,180,heaving,1,0,m/m"]), r"row \d+: dof must be one of"),
    (lambda p: _csv(p, _rows() + ["0.7,180,heave,1,m/m"]), r"row \d+: 5 fields, expected 6"),
    (lambda p: _csv(p, _rows() + ["0.7,north,heave,1,0,m/m"]), r"row \d+: .* must be numbers"),
])
def test_a_malformed_table_is_refused_naming_the_file_and_the_field(tmp_path, make, match):
    f = make(tmp_path)
    with pytest.raises(VesselTableError, match=match) as e:
        read_rao_csv(f)
    assert str(e.value).startswith(str(f)) and "\n" not in str(e.value)


def test_malformed_arrays_are_refused(fine):
    w, d, r = fine.omega, fine.direction_deg, fine.rao
    with pytest.raises(VesselTableError, match="omega_rad_s must increase"):
        VesselTable("t", w[::-1], d, r)
    with pytest.raises(VesselTableError, match="rao must have the shape"):
        VesselTable("t", w, d, r[:, :, :5])
    with pytest.raises(VesselTableError, match="added_mass must be finite"):
        VesselTable("t", w, d, r, added_mass=np.zeros((3, 6, 6)))
    bad = r.copy()
    bad[0, 0, 0] = complex(math.nan, 0.0)
    with pytest.raises(VesselTableError, match="amplitude must be finite"):
        VesselTable("t", w, d, bad)
    with pytest.raises(FileNotFoundError, match="neither a shipped vessel"):
        load_vessel("no-such-vessel")


def test_the_bem_computation_runs_on_a_coarse_mesh():
    """The command's computation end to end on a 10 m mesh and three periods: its waterplane
    is the hull's exactly, head seas give no sway, and an unstable KG is refused."""
    pytest.importorskip("capytaine")
    from gyro_env.physics.vessel_bem import Hull, Loading, compute_raos
    t = compute_raos(panel_m=10.0, periods_s=(6.0, 9.0, 40.0), directions_deg=(90.0, 180.0))
    assert t.hydrostatic_stiffness[2, 2] == pytest.approx(1025.0 * 9.81 * 230.0 * 50.0, rel=1e-9)
    assert np.abs(t.rao[:, 1, 1]).max() < 1e-6
    assert np.abs(t.rao[0, 1, 2]) == pytest.approx(1.0, abs=0.03)           # 40 s: heave 1
    with pytest.raises(ValueError, match="unstable"):
        compute_raos(Hull(), Loading(kg_m=40.0), panel_m=25.0, periods_s=(9.0, 10.0),
                     directions_deg=(180.0,))
    # a Capytaine dataset with one wave direction reads back (its direction axis kept)
    import capytaine as cpt
    import xarray as xr
    from gyro_env.physics.vessel import from_capytaine
    mesh = cpt.mesh_parallelepiped(size=(20.0, 10.0, 4.0), center=(0, 0, -2.0), resolution=(4, 2, 2),
                                   missing_sides={"top"})
    body = cpt.FloatingBody(mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)),
                            center_of_mass=(0, 0, -1.0))
    body.inertia_matrix = body.compute_rigid_body_inertia()
    body.hydrostatic_stiffness = body.compute_hydrostatic_stiffness()
    ds = cpt.BEMSolver().fill_dataset(xr.Dataset(coords={
        "omega": [0.8, 1.2], "wave_direction": [np.pi], "radiating_dof": list(body.dofs),
        "water_depth": [np.inf]}), body)
    one = from_capytaine(ds, name="box")
    assert one.rao.shape == (2, 1, 6) and one.direction_deg.tolist() == [180.0]


def test_the_mass_matrix_is_the_rigid_bodys_about_the_reference_point(fine):
    """M from the loading by the general rigid-body formula (the mass at r_G = (0, 0, zg),
    the parallel-axis theorem, the coupling -m S(r_G)): breaks with a sign flipped or a
    term left out in the surge-pitch or sway-roll coupling or the m zg^2 inertia."""
    v = fine.vessel
    m, zg = v["mass_kg"], v["zg_m"]
    hull, load = v["hull"], v["loading"]
    r = np.array([0.0, 0.0, zg])
    s = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    i_g = m * np.diag([(load["roll_gyration_beam"] * hull["beam_m"]) ** 2,
                       (load["pitch_gyration_length"] * hull["length_m"]) ** 2,
                       (load["yaw_gyration_length"] * hull["length_m"]) ** 2])
    i_o = i_g + m * (r @ r * np.eye(3) - np.outer(r, r))
    expected = np.block([[m * np.eye(3), -m * s], [m * s, i_o]])
    np.testing.assert_allclose(fine.mass, expected, rtol=1e-12, atol=1e-6)


def test_the_raos_solve_the_tables_own_equations(fine):
    """[-w^2 (M + A) - i w (B + B_visc) + C + C_DP] RAO = F at every frequency and direction
    (to the CSV's six digits): a RAO computed with other matrices than those shipped, or
    with a coupling dropped, breaks it."""
    w = fine.omega
    for i in range(0, w.size, 4):
        h = (-w[i] ** 2 * (fine.mass + fine.added_mass[i])
             - 1j * w[i] * (fine.radiation_damping[i] + fine.viscous_damping)
             + fine.hydrostatic_stiffness + fine.dp_stiffness)
        lhs = fine.rao[i] @ h.T
        scale = np.abs(fine.excitation[i]).max()
        np.testing.assert_allclose(lhs, fine.excitation[i], atol=2e-4 * scale)


def test_interpolation_between_grid_points(fine):
    """A point between the grid's frequencies and directions against the hand-written
    bilinear weights of its four neighbours."""
    i, k = 30, 7
    w = 0.3 * fine.omega[i] + 0.7 * fine.omega[i + 1]
    d = 0.6 * fine.direction_deg[k] + 0.4 * fine.direction_deg[k + 1]
    r = fine.rao
    expected = (0.3 * 0.6 * r[i, k] + 0.7 * 0.6 * r[i + 1, k] + 0.3 * 0.4 * r[i, k + 1]
                + 0.7 * 0.4 * r[i + 1, k + 1])
    np.testing.assert_allclose(fine.rao_at(w, d), expected, rtol=1e-10)


def test_a_table_of_directions_round_the_circle(fine):
    """Directions as Capytaine's [-180, 180) go onto [0, 360); such a table interpolates
    across 345 -> 360 (a table without the wrap would refuse or extrapolate there)."""
    half = fine.rao
    full = np.concatenate([half, half[:, -2:0:-1] * np.array([1, -1, 1, -1, 1, -1])], axis=1)
    dirs = np.r_[fine.direction_deg, 360.0 - fine.direction_deg[-2:0:-1]]      # 0..345
    shifted = np.where(dirs >= 180.0, dirs - 360.0, dirs)                       # -180..165
    t = VesselTable("circle", fine.omega, shifted, full)
    assert t.direction_deg[0] == 0.0 and t.direction_deg[-1] == 345.0
    mid = t.rao_at(fine.omega[20], 352.5)
    np.testing.assert_allclose(mid, 0.5 * (full[20, -1] + full[20, 0]), rtol=1e-12)
    np.testing.assert_allclose(t.rao_at(fine.omega[20], 240.0), fine.rao_at(fine.omega[20], 240.0),
                               rtol=1e-12)


@pytest.mark.parametrize("edit,match", [
    (lambda d: d.update(hydrostatic_stiffness="stiff"), "hydrostatic_stiffness must be finite numbers"),
    (lambda d: d.update(mass=[[1.0] * 6] * 5), r"mass must be finite numbers of the shape \(6, 6\)"),
    (lambda d: d.update(added_mass=[[[0.0] * 6] * 6]), "added_mass must be finite numbers"),
    (lambda d: d.update(vessel=[1, 2]), "vessel must be an object"),
    (lambda d: d.update(provenance=3), "provenance must be an object"),
    (lambda d: d.update(excitation=[[0.0]]), "excitation must be"),
])
def test_a_malformed_sidecar_is_refused_naming_the_json(fine, tmp_path, edit, match):
    import json
    f = write_rao_csv(fine, tmp_path / "t.csv")
    side = json.loads(f.with_suffix(".json").read_text())
    edit(side)
    f.with_suffix(".json").write_text(json.dumps(side))
    with pytest.raises(VesselTableError, match=match) as e:
        read_rao_csv(f)
    assert str(e.value).startswith(str(f.with_suffix(".json")))


def test_a_table_of_many_pairs_with_rows_missing_is_refused_before_allocating(tmp_path):
    """A short file naming thousands of (frequency, direction) pairs, one row each: refused
    by counting, not after allocating the full grid."""
    rows = [f"{0.1 + 1e-4 * n},{n % 360},heave,1.0,0.0,m/m" for n in range(3000)]
    with pytest.raises(VesselTableError, match="no row for omega"):
        read_rao_csv(_csv(tmp_path, rows))


def test_the_dp_system_needs_three_periods():
    from gyro_env.physics.vessel_bem import Loading
    with pytest.raises(ValueError, match="three periods"):
        Loading(dp_periods_s=(150.0, 150.0))
