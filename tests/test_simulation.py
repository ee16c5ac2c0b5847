"""Whole runs in waves: reproducibility, controllers, the thesis sweep's trends."""


import numpy as np
import pytest

from gyro_env import CMGConfig, SystemParams, make_plant
from gyro_env.runs.simulation import LoopController, RunSpec, run, run_batch

PD = LoopController.thesis_pd()


def _plant(cfg):
    return make_plant(SystemParams(), submergence_m=15.0, cmg=cfg)


def test_same_seed_bit_for_bit_and_seeds_differ():
    pl = _plant(CMGConfig())
    a = run(pl, hs=2.0, tp=6.0, seed=5, duration_s=300, controller=PD)
    b = run(pl, hs=2.0, tp=6.0, seed=5, duration_s=300, controller=PD)
    c = run(pl, hs=2.0, tp=6.0, seed=6, duration_s=300, controller=PD)
    for k in a.series:
        assert a[k].tobytes() == b[k].tobytes()
    assert not np.allclose(a["wire_angle_deg"], c["wire_angle_deg"])
    # shared seed: identical waves for different systems
    d = run(_plant(CMGConfig.thesis("locked")), hs=2.0, tp=6.0, seed=5, duration_s=300)
    assert a["surface_elevation_m"].tobytes() == d["surface_elevation_m"].tobytes()


def test_pd_beats_locked_on_a_fixed_sea_state():
    locked = run(_plant(CMGConfig.thesis("locked")), hs=2.0, tp=7.5, seed=0, duration_s=600)
    pd = run(_plant(CMGConfig()), hs=2.0, tp=7.5, seed=0, duration_s=600, controller=PD)
    assert pd.mpm("wire_angle_deg") < locked.mpm("wire_angle_deg")


def test_physical_limits_hold_in_a_run():
    r = run(_plant(CMGConfig()), hs=3.0, tp=6.0, seed=1, duration_s=600, controller=PD)
    assert np.abs(r["gimbal_rate_rad_s"]).max() <= 0.3 + 1e-12
    assert np.abs(r["gimbal_angle_deg"]).max() <= 60 + 1e-9
    assert np.abs(r["cmg_moment_kNm"]).max() <= SystemParams().cmg_max_moment_Nm / 1e3 * (1 + 1e-9)


def test_waves_move_the_pile_and_the_ramp_starts_at_rest():
    r = run(_plant(CMGConfig.thesis("locked")), hs=2.0, tp=6.0, seed=2, duration_s=200)
    assert r["pile_angle_deg"][0] == 0.0 and r["surface_elevation_m"][0] == 0.0
    assert np.abs(r["pile_angle_deg"]).max() > 0.1


def test_sweep_trends_of_thesis_figure_4_5():
    """PD below locked at every Tp; passive's worst Tp shorter than locked's (thesis fig. 4.5)."""
    tps = np.arange(5.0, 8.01, 0.5)
    out = {}
    for name, cfg, ctl in (("locked", CMGConfig.thesis("locked"), None),
                           ("passive", CMGConfig.thesis("passive"), None),
                           ("active", CMGConfig.thesis("active"), PD)):
        pl = _plant(cfg)
        out[name] = [run(pl, hs=2.0, tp=tp, seed=11, duration_s=1800, controller=ctl,
                         record_every=2).mpm("wire_angle_deg") for tp in tps]
    assert all(a < l for a, l in zip(out["active"], out["locked"]))
    assert tps[np.argmax(out["passive"])] < tps[np.argmax(out["locked"])]


def test_a_batch_equals_its_runs_one_by_one():
    """run_batch puts every run in one engine (prange over the runs): each run's series are
    bit for bit those of the same run alone, whatever else is in the batch."""
    specs = [RunSpec(_plant(CMGConfig()), 2.0, 6.0, 3, PD),
             RunSpec(_plant(CMGConfig.thesis("locked")), 2.0, 7.0, 4),
             RunSpec(_plant(CMGConfig.thesis("active")), 1.5, 6.5, 5, PD)]
    batch = run_batch(specs, duration_s=200)
    for spec, b in zip(specs, batch):
        one = run(spec.plant, hs=spec.hs, tp=spec.tp, seed=spec.seed, duration_s=200,
                  controller=spec.controller)
        for k in one.series:
            assert one[k].tobytes() == b[k].tobytes(), k


def test_a_run_equals_the_same_episode_through_the_env():
    """One engine: simulation.run with the env's waves and settings gives the env's episode
    bit for bit (passive gimbal and locked CMG, no torque)."""
    import gymnasium as gym

    import gyro_env  # noqa: F401
    from gyro_env.agents import ZeroTorque, run_episode
    opts = {"hs": 2.0, "tp": 7.0, "wave_seed": 9, "submergence_m": 15.0}
    for mode in ("passive", "locked"):
        env = gym.make("MonopileCMG-v1", cmg_mode=mode, episode_s=120.0)
        ep = run_episode(env, ZeroTorque(), options=opts)
        u = env.unwrapped
        r = run(u.plant, hs=2.0, tp=7.0, seed=9, train=u.engine.trains[0], duration_s=120.0,
                dt=0.05, control_dt=0.1, n_components=u.cfg.n_components, ramp_s=u.cfg.ramp_s,
                record_every=2)
        for name in ("wire_angle_deg", "gripper_force_kN", "pile_angle_deg", "cmg_moment_kNm",
                     "gimbal_angle_deg", "gimbal_rate_rad_s", "surface_elevation_m"):
            np.testing.assert_array_equal(r[name], ep.series[name], err_msg=f"{mode} {name}")


def test_bad_run_arguments():
    pl = _plant(CMGConfig())
    with pytest.raises(ValueError, match="control_dt"):
        run(pl, hs=2, tp=6, seed=0, duration_s=10, control_dt=0.07)
    with pytest.raises(ValueError, match="duration_s"):
        run(pl, hs=2, tp=6, seed=0, duration_s=-1)
    with pytest.raises(ValueError, match="kind"):
        LoopController("lqr")
