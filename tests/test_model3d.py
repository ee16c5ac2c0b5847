"""The 3-D model (gyro_env.physics.model3d, generated from gyro_env.physics.derive3d) against the 2-D model
and against itself: each test names the bug it catches."""

import math

import numpy as np
import pytest

from gyro_env.physics.dynamics import advance, equilibrium_state, make_plant, pd_torque
from gyro_env.control.linear import linear_model, tune_pd
from gyro_env.physics.model3d import (energy3d, equilibrium_state3d, free_motion3d, linear_model3d,
                                      natural_frequencies_hz, numerical_jacobian3d, rhs3d)
from gyro_env.physics.plant3d import (CONFIGURATIONS, make_plant3d)
from gyro_env.runs.simulation import wave_tables
from gyro_env.engine.engine import Engine
from gyro_env.physics.hydro import HydroConfig
from gyro_env.runs.simulation3d import Sea3D, run3d

IN_PLANE = [0, 2, 3, 6]          # x, z, theta, phi1 of the 7-DOF state's q


@pytest.mark.parametrize("mode", ["locked", "passive", "active"])
def test_planar_3d_model_is_the_2d_model(mode):
    """Held in the plane (y, chi, psi = 0), long-crested waves along x: the in-plane motion
    of the engine's 3-D model equals its 2-D model's on the same waves (the same running
    synthesis and kinematics rows) to 1e-9 of its range. Breaks with any in-plane term of
    the derivation wrong (a sign of the gyroscopic coupling, the gravity lever, the
    gripper's geometry, the buoyancy), a Morison load projected wrongly, the 3-D kernels
    reading the kinematics rows at other times than the 2-D ones, or the rate limit
    handled differently (a held gimbal that stops moving)."""
    p2 = make_plant(submergence_m=15.0, mode=mode)
    p3 = make_plant3d(submergence_m=15.0, mode=mode, planar=True)
    sea = Sea3D(2.0, 6.0, seed=3)
    train = sea.train(depth=40.0, ramp_s=50.0)
    g = tune_pd(submergence_m=15.0)
    gains = (g["kp"], g["kd"]) if mode == "active" else None
    dur = 120.0
    r3 = run3d(p3, sea, duration_s=dur, pd_gains=gains, train=train)
    n_ctrl = int(round(dur / 0.1))
    eng = Engine.for_runs([p2], [train[0]], dt=0.05, n_sub=2, hydro=HydroConfig(),
                          n_components=train[0].omega.size, ramp_s=50.0)
    traj = [eng.state[0].copy()]
    for _ in range(n_ctrl):
        s = eng.state[0]
        m = pd_torque(s[3], s[7], g["kp"], g["kd"]) if mode == "active" else 0.0
        eng.step(np.array([m / eng.cfg.max_torque_Nm]))
        traj.append(eng.state[0].copy())
    traj = np.array(traj)
    cols = IN_PLANE + [7 + i for i in IN_PLANE]
    err = np.abs(r3.states[:, cols] - traj).max(0) / (np.ptp(traj, 0) + 1e-12)
    assert err.max() < 1e-9, err
    assert np.ptp(traj[:, 2]) > math.radians(0.5)            # the waves moved it
    if mode != "locked":
        assert np.ptp(traj[:, 3]) > 0.3                      # and the gimbal


def test_the_engines_3d_run_converges_to_the_tabulated_kinematics():
    """The engine's 3-D run (kinematics synthesized as it goes, cubic Hermite rows inside
    the control step) against RK4 of the same model on exactly tabulated kinematics
    (:func:`gyro_env.sea.waves.directional_tables` at every stage time, the model's own
    rk4_step3d): ~1e-6 of the range over 60 s at the env's steps (0.05 s, control 0.1 s),
    falling with the control step (the rows' interval) as the interpolation's h^4 (at
    least 8x for half the step). Breaks if the directional split
    is wrong (cos/sin swapped: the cross-plane motion differs at once), the rows lag by a
    stage, or the 3-D kernel integrates differently from the model."""
    from gyro_env.physics.model3d import WORK_SIZE, equilibrium_state3d, rk4_step3d
    from gyro_env.physics.hydro import strips
    from gyro_env.sea.waves import directional_tables
    plant = make_plant3d(submergence_m=15.0, configuration="orthogonal")
    sea = Sea3D(2.0, 6.5, heading_deg=35.0, spreading_s=4.0, seed=4)
    train = sea.train(n_components=100, depth=40.0, ramp_s=20.0)
    errs = []
    for dt in (0.05, 0.025):                  # the control step 2 dt: the rows' interval
        dur, n_sub = 60.0, 2
        n_ctrl = int(round(dur / (2 * dt)))
        r = run3d(plant, sea, duration_s=dur, dt=dt, control_dt=2 * dt, train=train,
                  ramp_s=20.0, pd_gains=(2e5, 4e5))
        st = strips(plant.scenario, HydroConfig())
        _, tab = directional_tables(train[0], train[1], 0.0, dt / 2, 2 * n_ctrl * n_sub + 3,
                                    st.depth_m)
        s = equilibrium_state3d(plant)
        ws = np.empty(WORK_SIZE)
        out = [s.copy()]
        n = plant.nq
        for j in range(n_ctrl):
            tq = np.array([pd_torque(s[6 + k], s[n + 6 + k], 2e5, 4e5) for k in range(2)])
            for i in range(n_sub):
                rk4_step3d(s, plant.vector, tq, dt, tab, 2 * (j * n_sub + i), st.s_m,
                           st.inertia_coef, st.drag_coef, ws)
            out.append(s.copy())
        ref = np.array(out)
        errs.append((np.abs(r.states - ref).max(0) / (np.ptp(ref, 0) + 1e-300))[[3, 4, 5, 6, 7]])
        assert np.ptp(ref[:, 4]) > math.radians(0.05)          # it moves across the plane
    assert errs[0].max() < 1e-5, errs[0]
    assert np.all(errs[1] < errs[0] / 8), errs


def test_locked_eigenfrequencies_are_the_2d_ones_twice():
    """The locked CMG's pendulum modes in 3-D are the 2-D ones, each twice (the thesis'
    OrcaFlex remark), plus one heave and one yaw mode. Breaks if the cross-plane inertia,
    gripper or wire differ from the in-plane ones (e.g. the gripper holding one direction)."""
    f3 = natural_frequencies_hz(linear_model3d(make_plant3d(submergence_m=15.0, mode="locked")))
    f2 = natural_frequencies_hz(linear_model(submergence_m=15.0, mode="locked").A)
    pend = f2[f2 < 0.5]                                       # the two pendulum modes
    for f in pend:
        assert np.sum(np.isclose(f3, f, rtol=1e-9)) == 2, (f, f3)
    heave = f2[f2 > 0.5]
    assert np.sum(np.isclose(f3, heave[0], rtol=1e-9)) == 1
    assert f3.size == 2 * pend.size + 2                        # + yaw


@pytest.mark.parametrize("configuration", list(CONFIGURATIONS))
@pytest.mark.parametrize("mode", ["locked", "passive"])
def test_analytic_linearization_matches_finite_differences(configuration, mode):
    """The derivation's own linearization (K = the potential's Hessian, G = the spin's
    gyroscopic matrix) equals central differences of the compiled right-hand side: a
    code-generation slip, a wrong wire/buoyancy gradient or a gyroscopic term of the wrong
    sign in either makes them differ."""
    pl = make_plant3d(submergence_m=15.0, configuration=configuration, mode=mode,
                      rate_limit=math.inf, end_stop_deg=math.inf)
    A = linear_model3d(pl)
    J = numerical_jacobian3d(pl)
    assert np.abs(A - J).max() < 1e-7 * np.abs(A).max()
    if mode == "passive":
        assert np.abs(A[pl.nq:, pl.nq:]).max() > 1.0             # the gyroscopic terms exist


@pytest.mark.parametrize("configuration", list(CONFIGURATIONS))
def test_energy_is_conserved_without_loads_damping_and_torque(configuration):
    """A spinning passive CMG without limits, no waves, no yaw damper: ``T2 + V`` drifts by
    less than 1e-5 of the motion's energy in one hour at dt 0.01 s (the gyroscopic terms do
    no work). An energy-injecting sign error in a gyroscopic or centrifugal term, or a
    non-conservative wire or buoyancy gradient, breaks it."""
    pl = make_plant3d(submergence_m=15.0, configuration=configuration, mode="passive",
                      rate_limit=math.inf, end_stop_deg=math.inf, yaw_damping_Nms_rad=0.0)
    n = pl.nq
    s0 = equilibrium_state3d(pl)
    s0[n], s0[n + 1], s0[n + 5] = 3e-4, 8e-4, 1e-4           # both planes and yaw; no heave
    e_eq = energy3d(equilibrium_state3d(pl), pl.vector)
    S, E = free_motion3d(s0, pl.vector, 0.01, 360_000, 6000)
    assert np.abs(E - E[0]).max() < 1e-5 * (E[0] - e_eq)
    assert np.ptp(S[:, 4]) > 1e-5 and np.ptp(S[:, 5]) > 1e-6   # it moved out of the plane


def test_single_cmg_moment_split_of_spec_section_9():
    """With the pile at rest and the gimbal turning at ``phidot`` at an offset ``d`` from
    pi/2, the thesis ring's gyroscopic load on the pile is ``H sin(phi) phidot`` on the
    in-plane tilt and ``H cos(phi) phidot`` on the yaw: the yaw share is ``tan d`` (58 % at
    30 deg). Breaks with the spin axis in the wrong plane or the twist dropped."""
    pl = make_plant3d(submergence_m=15.0, mode="passive", rate_limit=math.inf,
                      end_stop_deg=math.inf, yaw_stiffness_Nm_rad=0.0, yaw_damping_Nms_rad=0.0)
    H = pl.spin_momentum(0)
    for d_deg in (0.0, 30.0, 45.0):
        s = equilibrium_state3d(pl)
        s[6] = math.pi / 2 + math.radians(d_deg)
        s[13] = 0.1
        from gyro_env.physics.model3d import assemble3d
        _, f = assemble3d(s, pl.vector)
        s_rest = s.copy()
        s_rest[13] = 0.0
        _, f0 = assemble3d(s_rest, pl.vector)
        gyro = f - f0                                         # the loads of the gimbal rate
        phi = s[6]
        assert gyro[3] == pytest.approx(H * math.sin(phi) * 0.1, rel=1e-9)
        assert abs(gyro[5]) == pytest.approx(abs(H * math.cos(phi) * 0.1), rel=1e-9, abs=1e-6)
        if d_deg == 30.0:
            assert abs(gyro[5] / gyro[3]) == pytest.approx(math.tan(math.radians(30)), rel=1e-9)


def test_scissored_pair_cancels_the_twist():
    """The scissored pair at equal gimbal angles and rates (its mirror-symmetric motion):
    the in-plane loads add, the twisting ones cancel. Breaks with the mirror ring spinning
    the same way as the first (then the twist adds and the in-plane loads cancel)."""
    pl = make_plant3d(submergence_m=15.0, configuration="scissored", mode="passive",
                      rate_limit=math.inf, end_stop_deg=math.inf)
    from gyro_env.physics.model3d import assemble3d
    s = equilibrium_state3d(pl)
    s[6], s[7] = math.pi / 2 + 0.4, math.pi / 2 + 0.4
    s0 = s.copy()
    s[8 + 6], s[8 + 7] = 0.1, 0.1
    _, f = assemble3d(s, pl.vector)
    _, f0 = assemble3d(s0, pl.vector)
    g = f - f0
    H = pl.spin_momentum(0)
    assert g[3] == pytest.approx(2 * H * math.sin(math.pi / 2 + 0.4) * 0.1, rel=1e-9)
    assert abs(g[5]) < 1e-9 * abs(g[3])


def test_limits_are_never_exceeded_in_3d():
    """A stiff PD on every ring in a rough oblique short-crested sea: the gimbal rates never
    pass the drive's limit and the gimbals never pass their end stops."""
    pl = make_plant3d(submergence_m=15.0, configuration="orthogonal")
    r = run3d(pl, Sea3D(3.0, 7.0, heading_deg=40.0, spreading_s=2.0, seed=5),
              duration_s=200.0, pd_gains=(5e5, 1e5))
    rates = r.states[:, pl.nq + 6:]
    offs = r.states[:, 6:pl.nq] - math.pi / 2
    assert np.abs(rates).max() <= 0.3 + 1e-12
    assert np.abs(offs).max() <= math.radians(60.0) + 1e-12
    assert np.abs(rates).max() > 0.299                       # the limit was reached
    assert np.abs(r["wire_crossplane_deg"]).max() > 0.1       # an oblique sea moves it sideways


def test_rhs_refuses_nothing_silently_for_two_rings():
    """Both ring counts run (7- and 8-DOF code paths) and give finite derivatives."""
    for cfg in CONFIGURATIONS:
        pl = make_plant3d(configuration=cfg)
        s = equilibrium_state3d(pl, theta_deg=0.3, chi_deg=-0.2)
        out = np.empty_like(s)
        rhs3d(s, pl.vector, np.zeros(6), np.zeros(2), out)
        assert np.all(np.isfinite(out))


def test_scissored_pair_keeps_its_symmetry_in_head_seas():
    """Head seas, one PD per ring: the two gimbals move alike and the pile does not twist
    (the single ring twists it by about a degree)."""
    from gyro_env.control.linear import tune_pd
    g = tune_pd(submergence_m=15.0)
    sea = Sea3D(2.0, 6.5, seed=11)
    pair = run3d(make_plant3d(configuration="scissored", ring_scale=0.5), sea,
                 duration_s=300.0, pd_gains=(g["kp"], g["kd"]))
    one = run3d(make_plant3d(configuration="single"), sea, duration_s=300.0,
                pd_gains=(g["kp"], g["kd"]))
    assert np.abs(pair["gimbal1_deg"] - pair["gimbal2_deg"]).max() < 1e-6
    assert pair.mpm("yaw_deg", absolute=True) < 1e-6
    assert one.mpm("yaw_deg", absolute=True) > 0.3


@pytest.mark.slow                     # sympy re-derives the Lagrangian: ~13 s
def test_generated_code_is_the_derivation():
    """gyro_env/physics/_eom3d.py is what gyro_env/physics/derive3d.py generates today: breaks when the
    derivation changed without re-running it, or the generated file was edited by hand."""
    pytest.importorskip("sympy")
    from pathlib import Path

    import gyro_env
    from gyro_env.physics.derive3d import generate
    text = (Path(gyro_env.__file__).parent / "physics" / "_eom3d.py").read_text()
    assert generate() == text
