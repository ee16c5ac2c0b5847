"""The clairvoyant bound: the QP against the closed-form LQ solution, and the bound against
the controllers it must dominate."""

import math

import numpy as np
import pytest

from gyro_env.runs import bound as B
from gyro_env.control import linear as L
from gyro_env.engine.config import EngineConfig, EpisodeSpec, episode_train
from gyro_env.physics.dynamics import CMGConfig, make_plant
from gyro_env.runs.simulation import wave_tables


def _problem(duration_s=60.0, hs=1.0):
    plant = make_plant(submergence_m=15.0, cmg=CMGConfig())
    cfg = EngineConfig()
    train = episode_train(cfg, EpisodeSpec(hs, 6.5, 7, 15.0))
    n = int(duration_s / 0.1)
    _, u, a, st = wave_tables(train, plant, 2 * n, 0.05)
    ad, bm, bq, c = L.pile_model(plant, 0.1)
    loads = np.zeros((n, 2))
    rows = np.arange(n) * 4 + 2
    z = np.zeros(n)
    B._loads_along(z, z, z, plant.vector[B.P_LCG], u, a, rows, st.s_m, st.inertia_coef,
                   st.drag_coef, loads)
    return plant, ad, bm, c, loads @ bq.T


def test_unconstrained_programme_matches_the_riccati_lq_solution():
    plant, ad, bm, c, w = _problem()
    hs = plant.vector[B.P_HS]
    reg = 1e-4
    m_qp, X, _ = B._qp(ad, bm, w, c, np.zeros(4), 0.0, hs, 0.1, np.full(w.shape[0], 1e6), 1e6, reg)
    m_lq = L.lq_reference(ad, bm, w, c, np.zeros(4), reg)
    assert np.max(np.abs(m_qp - m_lq)) < 1e-5 * np.max(np.abs(m_lq))
    # and the programme's states follow the model it was given
    x = np.zeros(4)
    for k in range(20):
        x = ad @ x + bm[:, 0] * m_qp[k] + w[k]
    np.testing.assert_allclose(X[20], x, rtol=1e-6, atol=1e-12)


def test_bounds_and_end_stops_hold():
    plant, ad, bm, c, w = _problem(hs=2.0)
    hs = plant.vector[B.P_HS]
    mb = np.full(w.shape[0], 0.5)
    m, X, g = B._qp(ad, bm, w, c, np.zeros(4), 0.0, hs, 0.1, mb, math.radians(20.0), 1e-6)
    assert np.all(np.abs(m) <= 0.5 + 1e-6)
    assert np.all(np.abs(g) <= math.radians(20.0) + 1e-6)
    assert np.any(np.abs(m) > 0.49)                     # it does use the moment it has


def _pd_mpm(hs, tp, seed, duration):
    from gyro_env.agents.studies.evaluation import Case, ControllerSpec, run_controller
    out = {}
    for kind in ("locked", "passive", "pd"):
        r = run_controller(ControllerSpec(kind, kind), [Case(hs, tp, seed)], duration, {})
        out[kind] = r["cases"][0]["mpm_wire_deg"]
    return out


def test_in_a_small_sea_the_bound_beats_the_unsaturated_pd():
    """Hs 0.08 m, Tp 3 s: the PD's gimbal never reaches the rate limit (its moment never
    saturates), and the bound -- which could copy the PD -- does better, in its linear
    prediction and re-simulated. (The gimbal saturates from a pile tilt of about
    ``0.3 I_xy / H_s`` = 0.04 deg on, so only a very small sea leaves the PD unsaturated.)"""
    from gyro_env.agents.studies.evaluation import Case, ControllerSpec, run_controller
    r = run_controller(ControllerSpec("pd", "PD"), [Case(0.08, 3.0, 3)], 600.0, {})
    pd = r["cases"][0]
    assert pd["time_at_rate_limit"] == 0.0 and pd["max_rate_rad_s"] < 0.3
    b = B.clairvoyant_bound(hs=0.08, tp=3.0, seed=3, duration_s=600.0)
    assert b.mpm_linear_deg <= pd["mpm_wire_deg"]
    assert b.mpm_resim_deg <= pd["mpm_wire_deg"]


def test_bound_dominates_the_baselines_on_a_thesis_case():
    hs, tp, seed = 2.0, 6.5, 2 ** 30
    b = B.clairvoyant_bound(hs=hs, tp=tp, seed=seed, duration_s=600.0)
    ref = _pd_mpm(hs, tp, seed, 600.0)
    assert b.mpm_resim_deg < min(ref.values())
    assert abs(b.mpm_resim_deg / b.mpm_linear_deg - 1) < 0.05
    assert np.max(np.abs(b.moment_kNm)) <= b.meta["max_moment_kNm"] * (1 + 1e-6)
    assert np.max(np.abs(b.gimbal_deg)) <= 60.0 + 1e-6
    assert b.meta["elapsed_s"] < 60.0


@pytest.mark.slow
def test_bound_on_the_reference_sweep_cases():
    """Issue 7's reference cases (1800 s): never worse than PD, passive, locked; the
    re-simulation within 5 % of the linear prediction; under a minute each."""
    for tp in (5.0, 6.5, 8.0):
        b = B.clairvoyant_bound(hs=2.0, tp=tp, seed=2 ** 30, duration_s=1800.0)
        ref = _pd_mpm(2.0, tp, 2 ** 30, 1800.0)
        assert b.mpm_resim_deg < min(ref.values()), (tp, b.mpm_resim_deg, ref)
        assert abs(b.mpm_resim_deg / b.mpm_linear_deg - 1) < 0.05
        assert b.meta["elapsed_s"] < 60.0


def test_bad_input():
    with pytest.raises(ValueError, match="duration_s"):
        B.clairvoyant_bound(hs=2.0, tp=6.5, seed=0, duration_s=-1.0)


@pytest.mark.parametrize("kw", [{"moment_cap_Nm": 1.0}, {"rate_limit": 1e-6},
                                {"moment_cap_Nm": 1e4}])
def test_the_bound_is_feasible_and_tends_to_the_locked_cmg_as_the_limits_vanish(kw):
    """Zero moment is always feasible, yet with tiny limits (1 N m, 1e-6 rad/s) the drag
    iteration ran away over 1800 s until the programme was reported PrimalInfeasible; now
    the last sane iterate is kept (``meta["stopped"]`` says so), and as the limits vanish
    the re-simulated bound is the locked CMG's response."""
    from gyro_env.agents.studies.evaluation import Case, ControllerSpec, run_controller
    case = Case(2.0, 6.5, 2 ** 30)
    b = B.clairvoyant_bound(hs=case.hs, tp=case.tp, seed=case.seed, duration_s=1800.0, **kw)
    locked = run_controller(ControllerSpec("locked", "locked"), [case], 1800.0,
                            {})["cases"][0]["mpm_wire_deg"]
    assert np.isfinite(b.mpm_resim_deg)
    assert b.mpm_resim_deg <= locked * 1.01
    assert b.mpm_resim_deg == pytest.approx(locked, rel=0.02)
