"""The stage-wise interior-point solver of the CMG-moment programme against the closed-form
LQ solution (no active bound) and against Clarabel on the same programme (bounds and end
stops active): feasible, and no worse an optimum."""

import math

import numpy as np
import pytest

from gyro_env.runs import bound as B
from gyro_env.control import linear as L
from gyro_env.engine.config import EngineConfig, EpisodeSpec, episode_train
from gyro_env.physics.dynamics import CMGConfig, make_plant
from gyro_env.control.riccati_qp import solve_moment_programme
from gyro_env.runs.simulation import wave_tables

DT = 0.2


def _scaled_problem(hs=2.0, tp=6.5, seed=7, duration_s=60.0, submergence_m=15.0):
    """A preview-MPC-sized programme on the scaled pile model (as the MPC and the bound
    build it), its disturbance the true wave loads of a sea state."""
    plant = make_plant(submergence_m=submergence_m, cmg=CMGConfig())
    train = episode_train(EngineConfig(), EpisodeSpec(hs, tp, seed, submergence_m))
    n = int(round(duration_s / DT))
    _, u, a, st = wave_tables(train, plant, 2 * n, DT / 2)
    ad, bm, bq, c = L.pile_model(plant, DT)
    loads = np.zeros((n, 2))
    z = np.zeros(n)
    B._loads_along(z, z, z, plant.vector[B.P_LCG], u, a, np.arange(n) * 2 + 1, st.s_m,
                   st.inertia_coef, st.drag_coef, loads)
    S, Si = np.diag(L.STATE_SCALE), np.diag(1.0 / L.STATE_SCALE)
    return (Si @ ad @ S, Si @ bm, c @ S, (loads @ bq.T) @ Si.T, float(plant.vector[B.P_HS]))


def _objective(qp, x0, w, g0, mom):
    x = np.zeros((qp.N + 1, qp.n_x))
    g = np.zeros(qp.N + 1)
    x[0], g[0] = x0, g0
    for k in range(qp.N):
        x[k + 1] = qp.ad @ x[k] + qp.bm * mom[k] + w[k]
        g[k + 1] = g[k] + qp.beta * mom[k]
    return 0.5 * (L.DEG2 * np.sum((x[1:] @ qp.c) ** 2) + qp.reg * np.sum(mom ** 2)
                  + qp.centring * np.sum(g[1:] ** 2)), x, g


def test_without_active_bounds_it_is_the_riccati_lq_solution():
    """Bounds far away and no centring: the closed-form LQ minimizer (a sign slip in the
    step's gradient, or a stage off by one in the recursion, moves it)."""
    ad, bm, c, w, hs = _scaled_problem(hs=1.0)
    N = w.shape[0]
    reg = 1e-3
    qp = L.MomentQP(ad, bm, c, N, hs, DT, reg, 0.0, solver="riccati")
    m, x, g = qp.solve(np.zeros(4), w, 0.0, np.full(N, 1e3), 1e3)
    m_lq = L.lq_reference(ad, bm, w, c, np.zeros(4), reg)
    assert np.max(np.abs(m - m_lq)) < 1e-6 * np.max(np.abs(m_lq))
    _, x_ref, g_ref = _objective(qp, np.zeros(4), w, 0.0, m)
    np.testing.assert_allclose(x, x_ref, rtol=1e-9, atol=1e-12)   # states on the dynamics
    np.testing.assert_allclose(g, g_ref, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("hs, g0_frac, centring", [(2.0, 0.0, 0.1), (3.0, 0.9, 0.1),
                                                   (2.5, 1.0, 0.0), (1.0, -0.5, 0.5)])
def test_it_matches_clarabel_with_bounds_and_end_stops_active(hs, g0_frac, centring):
    """Moment bounds and end stops active (the gimbal starting at or near a stop): both
    solvers feasible, the stage-wise one's optimum no worse than Clarabel's (to 1e-9 of the
    cost) and the plans close (the programme is flat in some directions, so closeness is to
    ~1e-2 of the moment's scale). A wrong barrier term on the gimbal's bound, or a step that
    leaves the dynamics, fails the feasibility or the optimum."""
    pytest.importorskip("clarabel")
    ad, bm, c, w, hs_Nms = _scaled_problem(hs=hs, seed=11)
    N = w.shape[0]
    stop = math.radians(30.0)
    mb = np.full(N, 0.4) * (1.0 + 0.3 * np.sin(np.arange(N) / 17.0))   # time-varying bound
    x0 = np.array([0.2, -0.5, 0.1, 0.3])
    g0 = g0_frac * stop
    out = {}
    for solver in L.MomentQP.SOLVERS:
        qp = L.MomentQP(ad, bm, c, N, hs_Nms, DT, 0.003, centring, solver=solver)
        m, x, g = qp.solve(x0, w, g0, mb, stop)
        J, x_ref, g_ref = _objective(qp, x0, w, g0, m)
        assert np.all(np.abs(m) <= mb + 1e-7), solver
        assert np.all(np.abs(g) <= stop + 1e-7), solver
        np.testing.assert_allclose(g, g_ref, atol=1e-7)
        out[solver] = (J, m)
    assert np.mean(np.abs(np.abs(out["clarabel"][1]) - mb) < 1e-5) > 0.2   # bounds active
    assert out["riccati"][0] <= out["clarabel"][0] * (1 + 1e-9) + 1e-12
    assert np.max(np.abs(out["riccati"][1] - out["clarabel"][1])) < 1e-2 * mb.max()


def test_the_end_stop_binds_when_the_moment_would_push_the_gimbal_through_it():
    """A strong sea, a generous moment and a tight end stop: the gimbal rides the stop (a
    solver that ignored the stop would pass through it)."""
    ad, bm, c, w, hs_Nms = _scaled_problem(hs=3.0, seed=5)
    N = w.shape[0]
    stop = math.radians(5.0)
    m, _, g, its, status = solve_moment_programme(
        ad, bm, c, w, np.zeros(4), 0.0, np.full(N, 5.0), stop, beta=DT * L.MNM / hs_Nms,
        reg=0.003, centring=0.0, deg2=L.DEG2)
    assert status == 0 and its < 40
    assert np.all(np.abs(g) <= stop + 1e-7)
    assert np.mean(np.abs(np.abs(g[1:]) - stop) < 1e-4) > 0.1


def test_it_matches_clarabel_when_the_end_stop_dominates():
    """A tight end stop the gimbal rides for much of the horizon (the regime the moment
    bound's comparison above barely reaches): both solvers feasible, the same optimum."""
    pytest.importorskip("clarabel")
    ad, bm, c, w, hs_Nms = _scaled_problem(hs=3.0, seed=5)
    N = w.shape[0]
    stop = math.radians(5.0)
    out = {}
    for solver in L.MomentQP.SOLVERS:
        qp = L.MomentQP(ad, bm, c, N, hs_Nms, DT, 0.003, 0.0, solver=solver)
        m, _, g = qp.solve(np.zeros(4), w, 0.0, 5.0, stop)
        assert np.all(np.abs(g) <= stop + 1e-7), solver
        out[solver] = _objective(qp, np.zeros(4), w, 0.0, m)[0]
        at_stop = np.mean(np.abs(np.abs(g[1:]) - stop) < 1e-4)
    assert at_stop > 0.1
    assert out["riccati"] == pytest.approx(out["clarabel"], rel=1e-8)


def test_no_convergence_is_an_error_and_a_bad_solver_is_named():
    ad, bm, c, w, hs_Nms = _scaled_problem(hs=2.0)
    N = w.shape[0]
    *_, its, status = solve_moment_programme(
        ad, bm, c, w, np.zeros(4), 0.0, np.full(N, 0.4), 0.5, beta=DT * L.MNM / hs_Nms,
        reg=0.003, centring=0.1, deg2=L.DEG2, max_iter=2)
    assert (its, status) == (2, 1)
    with pytest.raises(ValueError, match="solver"):
        L.MomentQP(ad, bm, c, N, hs_Nms, DT, 0.003, solver="osqp")
    qp = L.MomentQP(ad, bm, c, N, hs_Nms, DT, 0.003, 0.1)
    with pytest.raises(RuntimeError, match="MaxIterations"):      # g0 beyond a stop it
        qp.solve(np.zeros(4), w, 0.9, np.full(N, 1e-3), 0.5)      # cannot get back within
    for bad in ((np.zeros(3), w, np.full(N, 0.4)), (np.zeros(4), w[:-1], np.full(N, 0.4)),
                (np.zeros(4), w, np.full(N - 1, 0.4))):
        with pytest.raises(ValueError, match="shape"):
            qp.solve(bad[0], bad[1], 0.0, bad[2], 0.5)
