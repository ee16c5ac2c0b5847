"""Nonlinear simulator: Lagrange equations, free decay, energy, limits, reproducibility."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from gyro_env import CMGConfig, SystemParams, make_plant
from gyro_env.physics import dynamics as dyn
from gyro_env.control.linear import natural_frequencies

from conftest import plant_at


# ---- an independent reference: Lagrange's equations from T and V by finite differences ----

def _lagrangian_parts(plant):
    v = plant.vector
    m_x, m_z, i_p = v[dyn.P_MX], v[dyn.P_MZ], v[dyn.P_I]
    ixy, iz, hs = v[dyn.P_IXY], v[dyn.P_IZ], v[dyn.P_HS]
    psi0 = hs / iz

    def T(q, qd):
        _, _, _, phi = q
        xd, zd, thd, phid = qd
        return (0.5 * m_x * xd ** 2 + 0.5 * m_z * zd ** 2 + 0.5 * i_p * thd ** 2
                + 0.5 * ixy * (phid ** 2 + thd ** 2 * math.sin(phi) ** 2)
                # 1/2 I_z (psi0 + thd cos phi)^2 less its constant 1/2 I_z psi0^2,
                # which would swamp the finite differences in round-off
                + iz * psi0 * thd * math.cos(phi) + 0.5 * iz * (thd * math.cos(phi)) ** 2)

    def V(q):
        s = np.zeros(8)
        s[:4] = q
        return dyn.potential_energy(s, v)
    return T, V


def _lagrange_accel(plant, s, m_phi):
    """Solve M(q) qdd = Q - dT/dq... numerically from the energies (no shared code)."""
    T, V = _lagrangian_parts(plant)
    q, qd = s[:4].copy(), s[4:].copy()
    h = 1e-2         # T is quadratic in the rates: central differences are exact
    n = 4
    M = np.zeros((n, n))
    C = np.zeros((n, n))           # d2T/dqd dq
    dTdq = np.zeros(n)
    dVdq = np.zeros(n)
    e = np.eye(n)
    for i in range(n):
        for j in range(n):
            hi, hj = h * max(1, abs(qd[i])), h * max(1, abs(qd[j]))
            M[i, j] = (T(q, qd + hi * e[i] + hj * e[j]) - T(q, qd + hi * e[i] - hj * e[j])
                       - T(q, qd - hi * e[i] + hj * e[j]) + T(q, qd - hi * e[i] - hj * e[j])
                       ) / (4 * hi * hj)
            hq = 1e-5
            C[i, j] = (T(q + hq * e[j], qd + hi * e[i]) - T(q - hq * e[j], qd + hi * e[i])
                       - T(q + hq * e[j], qd - hi * e[i]) + T(q - hq * e[j], qd - hi * e[i])
                       ) / (4 * hi * hq)
        hq = 1e-6 * max(1.0, abs(q[i]))
        dTdq[i] = (T(q + hq * e[i], qd) - T(q - hq * e[i], qd)) / (2 * hq)
        dVdq[i] = (V(q + hq * e[i]) - V(q - hq * e[i])) / (2 * hq)
    rhs = np.array([0.0, 0.0, 0.0, m_phi]) - C @ qd + dTdq - dVdq
    return np.linalg.solve(M, rhs)


@pytest.mark.parametrize("seed", range(5))
def test_compiled_rhs_matches_lagrange_equations(seed):
    rng = np.random.default_rng(seed)
    plant = plant_at(15.0, model="nonlinear", mode="active")
    s = dyn.equilibrium_state(plant)
    s += np.array([0.5, 0.05, 0.03, 0.0, 0.3, 0.05, 0.02, 0.0]) * rng.standard_normal(8)
    s[3] += rng.uniform(-0.8, 0.8)
    s[7] = rng.uniform(-0.2, 0.2)
    m_phi = rng.uniform(-2e4, 2e4)
    out = np.empty(8)
    dyn.rhs(s, plant.vector, 0.0, 0.0, 0.0, m_phi, out)
    ref = _lagrange_accel(plant, s, m_phi)
    np.testing.assert_allclose(out[4:], ref, rtol=2e-4, atol=1e-7 * np.abs(ref).max())
    np.testing.assert_array_equal(out[:4], s[4:])


def test_potential_gradient_matches_potential():
    plant = plant_at(20.0)
    s = dyn.equilibrium_state(plant, theta_deg=3.0, x_m=0.7)
    s[1] += 0.2
    g = dyn.potential_gradient(s[0], s[1], s[2], plant.vector)
    for i in range(3):
        h = 1e-6
        sp, sm = s.copy(), s.copy()
        sp[i] += h
        sm[i] -= h
        fd = (dyn.potential_energy(sp, plant.vector) - dyn.potential_energy(sm, plant.vector)) / (2 * h)
        assert g[i] == pytest.approx(fd, rel=1e-5, abs=1.0)


def test_equilibrium_is_static():
    for mode in ("locked", "active"):
        plant = plant_at(15.0, mode=mode)
        s = dyn.equilibrium_state(plant)
        out = np.empty(8)
        dyn.rhs(s, plant.vector, 0, 0, 0, 0, out)
        assert np.abs(out).max() < 1e-9


def _period(signal, dt):
    y = signal - signal.mean()
    i = np.where((y[:-1] < 0) & (y[1:] >= 0))[0]
    tc = i - y[i] / (y[i + 1] - y[i])
    return np.diff(tc).mean() * dt


@pytest.mark.parametrize("model,mode,tilt", [("nonlinear", "locked", 0.5),
                                             ("linear", "passive", 0.5),
                                             ("nonlinear", "passive", 0.01)])
def test_free_decay_period_matches_linear_first_mode(model, mode, tilt):
    plant = plant_at(15.0, model=model, mode=mode)
    s0 = dyn.equilibrium_state(plant, theta_deg=tilt, centred_gimbal=True)
    # 90 s (about 12 to 20 periods): a free nonlinear gimbal has no restoring torque and
    # slowly walks away from pi/2 (a second-order drift), which longer records would show
    traj = dyn.simulate(s0, plant.vector, 1800, 0.05, np.zeros(1), np.zeros(3))
    f1 = natural_frequencies(submergence_m=15.0, mode=mode)[0]
    assert _period(traj[:, 2], 0.05) == pytest.approx(1.0 / f1, rel=0.01)


@pytest.mark.parametrize("model,mode", [("nonlinear", "locked"), ("nonlinear", "passive"),
                                        ("linear", "passive")])
def test_energy_conserved_without_dissipation(model, mode):
    plant = plant_at(15.0, model=model, mode=mode)
    p = plant.vector
    s0 = dyn.equilibrium_state(plant, theta_deg=2.0, keep_wire_length=True)
    e_eq = dyn.total_energy(dyn.equilibrium_state(plant), p)
    traj = dyn.simulate(s0, p, 360000, 0.01, np.zeros(1), np.zeros(3))   # one hour
    e = np.array([dyn.total_energy(s, p) for s in traj[::500]])
    drift = np.abs(e - e[0]).max() / (e[0] - e_eq)
    assert drift < 1e-4
    assert np.abs(traj[:, 2]).max() > math.radians(1.0)   # it really moved


def test_energy_test_can_fail_with_a_coarse_step():
    plant = plant_at(15.0, model="nonlinear", mode="locked")
    p = plant.vector
    s0 = dyn.equilibrium_state(plant, theta_deg=2.0)       # excites heave
    e_eq = dyn.total_energy(dyn.equilibrium_state(plant), p)
    traj = dyn.simulate(s0, p, 72000, 0.05, np.zeros(1), np.zeros(3))
    drift = abs(dyn.total_energy(traj[-1], p) - dyn.total_energy(s0, p)) / (dyn.total_energy(s0, p) - e_eq)
    assert drift > 1e-4       # docs/model.md, numerical facts: RK4 at 0.05 s damps the heave mode measurably


def test_wire_is_tension_only():
    plant = plant_at(15.0)
    s = dyn.equilibrium_state(plant)
    s[1] += 1.0                                           # lift the pile: wire slack
    _, _, tension, _ = dyn.outputs(s, plant.vector)
    assert tension == 0.0
    out = np.empty(8)
    dyn.rhs(s, plant.vector, 0, 0, 0, 0, out)
    v = plant.vector
    expected = -(v[dyn.P_MZ] * v[dyn.P_G] - v[dyn.P_KB] * (plant.scenario.submergence_m - 1.0)) / v[dyn.P_MZ]
    assert out[5] == pytest.approx(expected, rel=1e-9)    # free fall less buoyancy


LIMITED = dict(model="nonlinear", mode="active", end_stop_deg=60.0, moment_cap_Nm=800e3)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2 ** 31), amp=st.floats(1e2, 1e8), tilt=st.floats(-5, 5))
def test_limits_never_exceeded_under_any_torque(seed, amp, tilt):
    rng = np.random.default_rng(seed)
    params = SystemParams()
    for cfg in (CMGConfig(model="nonlinear", mode="active"),
                CMGConfig(**LIMITED), CMGConfig(model="linear", mode="active",
                                                moment_cap_Nm=900e3)):
        plant = make_plant(params, submergence_m=15.0, cmg=cfg)
        p = plant.vector
        s0 = dyn.equilibrium_state(plant, theta_deg=tilt)
        torque = amp * rng.choice([-1.0, 1.0], 400) * rng.uniform(0, 1, 400)
        loads = np.array([0.0, 0.0, rng.uniform(-5e7, 5e7)])
        traj = dyn.simulate(s0, p, 400, 0.05, torque, loads)
        rate = plant.rate_limit
        assert np.all(np.abs(traj[:, 7]) <= rate * (1 + 1e-12))
        assert np.all(np.abs(traj[:, 3] - math.pi / 2) <= math.radians(cfg.end_stop_deg) + 1e-12)
        moments = np.array([dyn.outputs(s, p)[3] for s in traj])
        assert np.all(np.abs(moments) <= min(cfg.moment_cap_Nm, params.cmg_max_moment_Nm) * (1 + 1e-9))


def test_rate_limit_binds_under_large_torque():
    plant = make_plant(submergence_m=15.0, model="nonlinear", mode="active")
    traj = dyn.simulate(dyn.equilibrium_state(plant), plant.vector, 40, 0.05,
                        np.array([1e6]), np.zeros(3))
    assert traj[-1, 7] == pytest.approx(0.3)
    assert traj[-1, 3] - math.pi / 2 > 0.3                # moved, at the limited rate


def test_end_stop_holds_the_gimbal():
    plant = make_plant(submergence_m=15.0, model="nonlinear", mode="active", end_stop_deg=30.0)
    traj = dyn.simulate(dyn.equilibrium_state(plant), plant.vector, 200, 0.05,
                        np.array([1e6]), np.zeros(3))
    assert traj[-1, 3] == pytest.approx(math.pi / 2 + math.radians(30.0))
    assert traj[-1, 7] == 0.0


def test_locked_and_passive_ignore_torque():
    for mode in ("locked", "passive"):
        plant = make_plant(submergence_m=15.0, model="nonlinear", mode=mode)
        s0 = dyn.equilibrium_state(plant, theta_deg=1.0)
        a = dyn.simulate(s0, plant.vector, 100, 0.05, np.array([5e4]), np.zeros(3))
        b = dyn.simulate(s0, plant.vector, 100, 0.05, np.array([0.0]), np.zeros(3))
        np.testing.assert_array_equal(a, b)


def test_same_input_same_trajectory_bit_for_bit():
    plant = make_plant(submergence_m=15.0)
    s0 = dyn.equilibrium_state(plant, theta_deg=1.0)
    torque = np.random.default_rng(1).normal(0, 1e4, 1000)
    a = dyn.simulate(s0, plant.vector, 1000, 0.05, torque, np.zeros(3))
    b = dyn.simulate(s0, plant.vector, 1000, 0.05, torque, np.zeros(3))
    assert a.tobytes() == b.tobytes()


@pytest.mark.parametrize("kw,match", [({"model": "quadratic"}, "model"),
                                      ({"mode": "spinning"}, "mode"),
                                      ({"rate_limit": -0.3}, "rate_limit"),
                                      ({"end_stop_deg": float("nan")}, "end_stop_deg"),
                                      ({"moment_cap_Nm": 0.0}, "moment_cap_Nm")])
def test_bad_cmg_config_raises(kw, match):
    with pytest.raises(ValueError, match=match):
        CMGConfig(**kw)
