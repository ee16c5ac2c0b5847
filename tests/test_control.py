"""The classical controllers of the fair benchmark: the wave-load forecast, the scheduled PD,
LQR and the preview MPC; the benchmark's scores."""

import time

import numpy as np
import pytest

from gyro_env.engine.config import EngineConfig, EpisodeSpec, episode_train
from gyro_env.physics.dynamics import make_plant
from gyro_env.envs.monopile import engine_config
from gyro_env.sea.forecast import LoadForecast, velocity_std
from gyro_env.physics.hydro import equivalent_drag, strips



def _linear_loads(hs=2.0, tp=6.5, sub=15.0, seed=7, n=36_000, dt=0.1):
    """Elevation and the linearized Morison loads of a long synthetic sea, directly."""
    plant = make_plant(submergence_m=sub)
    train = episode_train(EngineConfig(n_components=200, ramp_s=0.0),
                          EpisodeSpec(hs, tp, seed, sub))
    st = strips(plant.scenario)
    eta, u, a = train.tables(0.0, dt, n, st.depth_m)
    cl = equivalent_drag(st.drag_coef, velocity_std(hs, tp, st.depth_m, 40.0))
    f = a * st.inertia_coef + u * cl
    lever = st.s_m - plant.scenario.cg_from_top_m
    return plant, eta, np.column_stack([f.sum(1), (f * lever).sum(1)]), dt


def test_forecast_error_matches_its_stated_uncertainty():
    """The conditional-mean forecast's empirical error equals its predicted standard
    deviation; inside the preview it is far better than beyond, and beyond the waves'
    correlation it has nothing left (error = the loads' own spread). A preview read with
    the wrong time sign, or a covariance with the wrong phase, breaks the agreement."""
    plant, eta, q, dt = _linear_loads()
    times = np.array([0.0, 2.0, 4.0, 8.0, 30.0])
    prev = (1.0, 2.0, 3.0, 4.0)
    fc = LoadForecast.build(plant, hs=2.0, tp=6.5, times_s=times, preview_s=prev)
    np.testing.assert_allclose(fc.prior_std, q.std(axis=0), rtol=0.06)   # one hour
    etad = np.gradient(eta, dt)
    ks = np.arange(100, eta.size - 400, 9)
    err = []
    for k in ks:
        y = [eta[k], etad[k]] + [eta[k + int(round(t / dt))] for t in prev]
        err.append(fc.predict(np.array(y)) - q[k + np.round(times / dt).astype(int)])
    emp = np.array(err).std(axis=0)                       # (times, 2)
    np.testing.assert_allclose(emp, fc.std, rtol=0.12)
    rel = fc.std[:, 0] / fc.prior_std[0]
    assert rel[1] < 0.3 and rel[3] > 0.7 and rel[4] > 0.97


def test_forecast_without_sensor_is_the_mean():
    plant = make_plant(submergence_m=15.0)
    fc = LoadForecast.build(plant, hs=2.0, tp=6.5, times_s=np.arange(3.0), wave_sensor=False)
    assert fc.gain.shape == (3, 2, 0)
    np.testing.assert_allclose(fc.std, np.tile(fc.prior_std, (3, 1)))


def test_scheduled_pd_is_the_thesis_pd_at_15_m_and_retuned_elsewhere():
    """At 15 m the scheduled PD acts exactly as the thesis PD; at 5 m with the gains
    tune_pd gives there (a schedule that ignored the observation's submergence fails)."""
    from gyro_env.agents.baselines.controllers import PDController, ScheduledPD
    from gyro_env.control.linear import tune_pd
    cfg = engine_config()
    sched, pd = ScheduledPD(cfg), PDController.thesis(cfg)
    rng = np.random.default_rng(0)
    obs = rng.uniform(-1, 1, (16, 9))
    obs[:, 8] = 15.0 / 30.0
    np.testing.assert_allclose(sched.action(obs), pd.action(obs), rtol=1e-12, atol=1e-15)
    obs[:, 8] = 5.0 / 30.0
    g5 = tune_pd(cfg.params, submergence_m=5.0)
    pd5 = PDController.for_env(cfg, g5["kp"], g5["kd"])
    np.testing.assert_allclose(sched.action(obs), pd5.action(obs), rtol=1e-9)
    assert not np.allclose(sched.action(obs), pd.action(obs), rtol=1e-3)


def test_lqr_closes_a_stable_loop_on_its_model():
    from gyro_env.agents.baselines.mpc import StateFeedback
    from gyro_env.control.linear import MNM
    sf = StateFeedback(engine_config())
    m = sf.model(15.0, (2.0, 6.5))
    k = sf.gain(m) / MNM
    a = np.zeros((5, 5))
    a[:4, :4] = m.ad
    a[4, 4] = 1.0
    b = np.zeros(5)
    b[:4] = m.bm[:, 0]
    b[4] = sf.model_dt * MNM / m.hs_Nms
    assert np.max(np.abs(np.linalg.eigvals(a - np.outer(b, k)))) < 1.0


def _mpm_ratio(make_controller, tp=6.5, duration=300.0, **env_kwargs):
    from gyro_env.agents.baselines.controllers import PDController
    from gyro_env.agents.episodes import rollout
    from gyro_env.seeds import VALIDATION_SEED_BASE
    from gyro_env.envs.vector import MonopileCMGVectorEnv
    opts = {"hs": 2.0, "tp": tp, "wave_seed": VALIDATION_SEED_BASE + 1, "submergence_m": 15.0}
    out = []
    for fn, kw in ((lambda v: PDController.thesis(v), {}), (make_controller, env_kwargs)):
        venv = MonopileCMGVectorEnv(1, episode_s=duration, **kw)
        c = fn(venv)
        t0 = time.process_time()
        ep = rollout(venv, c, seed=0, options=opts)[0]
        out.append((ep.mpm("wire_angle_deg"), time.process_time() - t0, c))
    return out[1][0] / out[0][0], out[1][1], out[1][2]


def test_preview_mpc_beats_the_pd_within_its_time_budget():
    """With the agent's sensor (elevation, rate, 1-4 s preview) the MPC beats the PD on a
    short case, and runs at least 10x faster than real time on one core (programme and
    everything else included). A forecast that ignored the preview, or one that looked at
    the true future, would miss the first bound or beat the clairvoyant bound's ~0.83."""
    from gyro_env.agents.studies.fair_benchmark import AGENT_PREVIEW_S
    from gyro_env.agents.baselines.mpc import TUNED
    from gyro_env.agents.baselines.mpc import PreviewMPC
    ratio, cpu_s, mpc = _mpm_ratio(lambda v: PreviewMPC(v, **TUNED["mpc"]),
                                   wave_sensor=True, wave_preview_s=list(AGENT_PREVIEW_S))
    assert 0.8 < ratio < 0.95, ratio
    assert cpu_s < 300.0 / 10.0, cpu_s
    assert np.mean(mpc.solve_times) < 0.05


def test_mpc_without_sensor_is_no_better_than_the_pd():
    """Without wave information the constrained MPC is at the PD's level (the PD is
    already as good as a constrained controller without preview); a leak of the future
    into the blind MPC would show as a clear gain."""
    from gyro_env.agents.baselines.mpc import TUNED, PreviewMPC
    ratio, _, _ = _mpm_ratio(lambda v: PreviewMPC(v, **TUNED["mpc"]))
    assert 0.97 < ratio < 1.1, ratio


def test_model_based_controllers_refuse_gimbal_only_observations():
    from gyro_env.agents.baselines.mpc import PreviewMPC, StateFeedback
    cfg = engine_config(gimbal_only_obs=True)
    for cls in (PreviewMPC, StateFeedback):
        with pytest.raises(ValueError, match="pile's state"):
            cls(cfg)


# ----------------------------------------------------------------------------- scores

def test_iqm_and_stratified_bootstrap():
    """IQM ignores the outer quartiles; the interval holds the point estimate, shrinks with
    more seeds and is zero-width for one seed. A bootstrap that resampled cases instead of
    runs within cases would give a non-zero width for one run."""
    from gyro_env.agents.studies.scores import (iqm, normalized_score, performance_profile,
        stratified_bootstrap_ci)
    assert iqm([0, 1, 2, 3, 4, 5, 6, 100]) == pytest.approx(3.5)
    rng = np.random.default_rng(1)
    x5 = 0.5 + 0.1 * rng.standard_normal((5, 7))
    x20 = 0.5 + 0.1 * rng.standard_normal((20, 7))
    lo5, hi5 = stratified_bootstrap_ci(x5)
    lo20, hi20 = stratified_bootstrap_ci(x20)
    assert lo5 <= iqm(x5) <= hi5 and hi20 - lo20 < hi5 - lo5
    assert stratified_bootstrap_ci(x5[:1]) == pytest.approx((iqm(x5[:1]),) * 2)
    np.testing.assert_allclose(normalized_score([3.0, 2.0, 1.0], 3.0, 1.0), [0.0, 0.5, 1.0])
    np.testing.assert_allclose(performance_profile([0.1, 0.5, 0.9], [0.0, 0.5, 1.0]),
                               [1.0, 1 / 3, 0.0])
    with pytest.raises(ValueError):
        stratified_bootstrap_ci(np.zeros(3))
