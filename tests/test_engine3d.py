"""The 3-D model on the engine (gyro_env.engine.engine with gyro_env.engine.kernels3d): one engine for both
models, the 3-D env's contract equal to the 2-D env's, memory that does not grow with the
episode. Each test names the bug it catches."""

import math
import tracemalloc

import gymnasium as gym
import numpy as np
import pytest

import gyro_env  # noqa: F401
from conftest import assert_single_infos_match_vector_rows
from gyro_env.engine.engine import CTRL_PD, Engine
from gyro_env.engine.config import EngineConfig, EpisodeSpec
from gyro_env.engine.kernels3d import SERIES_3D
from gyro_env.envs.monopile3d import MonopileCMG3DEnv, engine_config3d
from gyro_env.physics.plant3d import Model3DConfig
from gyro_env.seeds import HELD_OUT_SEED_BASE
from gyro_env.control.linear import ring_pd_gains
from gyro_env.runs.simulation3d import Sea3D, run3d

SEA = dict(hs=2.0, tp=7.0, wave_seed=5, heading_deg=25.0, spreading_s=6.0)


def test_the_engine_holds_either_model_by_its_config():
    """EngineConfig selects the model; the 2-D engine is unchanged in shape. Breaks if the
    3-D arrays are sized by the 2-D state (8) or the plant vector of the wrong model."""
    e2 = Engine(EngineConfig(), 2)
    e3 = Engine(engine_config3d(configuration="orthogonal"), 2)
    assert e2.state.shape == (2, 8) and e2.cfg.model == "2d" and e2.cfg.n_actions == 1
    assert e3.state.shape == (2, 16) and e3.cfg.model == "3d" and e3.cfg.n_actions == 2
    assert e3.dirs.shape == (2, 2, e3.cfg.n_components) and e3.outs.shape[1] == 9
    assert e3.cfg.n_obs == 15 + 4


def test_single_env_info_equals_the_vector_envs_row():
    """The single env's info (plain numbers) and the vector env's (arrays) are the same
    quantities: every key, every step. Breaks if one of the two info builders drops or
    scales an entry (the single env has its own fast path)."""
    kw = dict(configuration="scissored", wave_preview_s=(2.0, 4.0), wave_sensor=True,
              episode_s=20.0)
    vi = assert_single_infos_match_vector_rows(
        gym.make_vec("MonopileCMG3D-v0", num_envs=2, **kw),
        [gym.make("MonopileCMG3D-v0", **kw) for _ in range(2)], SEA, 60, (2,), same_keys=True)
    assert np.ptp(vi["preview_elevation_m"]) > 0.0


def test_memory_does_not_grow_with_the_episode():
    """A 3-hour episode costs what a 300 s one does (0.2.0 tabulated the whole episode's
    kinematics: 239 MB for 300 s, 729 MB for 3 h). Breaks if a reset tabulates the episode
    again."""
    peaks = []
    for episode_s in (300.0, 10800.0):
        tracemalloc.start()
        env = MonopileCMG3DEnv(episode_s=episode_s)
        env.reset(seed=0)
        env.step(np.zeros(1))
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[1] < 1.2 * peaks[0] and peaks[1] < 20e6, peaks


def test_3d_training_resets_stay_off_the_held_out_seeds():
    """Every reset draws its wave seed from the training range of gyro_env.seeds (0.2.0 drew
    from [0, 2^62), among the held-out seeds). Breaks with a seed drawn outside draw_episode."""
    env = MonopileCMG3DEnv(episode_s=1.0)
    seeds = [env.reset(seed=s)[1]["wave_seed"] for s in range(200)]
    assert max(seeds) < HELD_OUT_SEED_BASE and len(set(seeds)) == 200


def test_whole_runs_and_the_env_are_one_step():
    """run3d (the engine's whole run, PD inside the compiled loop) and the env stepped by the
    same PD from its observation give the same wire angle to rounding: one step loop.
    Breaks if the run and the env integrate differently (another loop, another kinematics
    or another order of torque and step)."""
    env = gym.make("MonopileCMG3D-v0", configuration="orthogonal", n_wave_components=100)
    u = env.unwrapped
    obs, _ = env.reset(seed=0, options=SEA)
    g = ring_pd_gains(u.plant)
    wires = []
    for _ in range(600):
        s = u.engine.state[0]
        n = s.size // 2
        m = [g[k, 0] * (math.pi / 2 - s[6 + k]) - g[k, 1] * s[n + 6 + k] for k in range(2)]
        *_, info = env.step(np.array(m) / u.cfg.max_torque_Nm)
        wires.append(info["wire_angle_deg"])
    sea = Sea3D(SEA["hs"], SEA["tp"], SEA["heading_deg"], SEA["spreading_s"], SEA["wave_seed"])
    r = run3d(u.plant, sea, duration_s=60.0, pd_gains=g, n_components=100, ramp_s=20.0)
    np.testing.assert_allclose(wires, r["wire_angle_deg"][1:], rtol=0, atol=1e-9)
    assert max(wires) > 0.2


def test_engine_runs_batch_3d_runs_in_parallel_bit_for_bit():
    """Several 3-D runs in one engine call (prange) equal each run alone. Breaks if
    episodes share scratch (the torque, the work arrays) across threads."""
    from gyro_env.physics.hydro import HydroConfig
    from gyro_env.physics.plant3d import make_plant3d
    plants = [make_plant3d(configuration="scissored", submergence_m=z) for z in (10.0, 15.0, 20.0)]
    seas = [Sea3D(2.0, 6.5, h, 4.0, k) for k, h in enumerate((0.0, 30.0, -60.0))]
    trains = [s.train(n_components=50, depth=40.0, ramp_s=20.0) for s in seas]
    gains = [ring_pd_gains(p) for p in plants]

    def run(idx):
        eng = Engine.for_runs3d([plants[i] for i in idx], [trains[i][0] for i in idx],
                                [trains[i][1] for i in idx], dt=0.05, n_sub=2,
                                hydro=HydroConfig(), n_components=50, ramp_s=20.0)
        return eng.run(300, kind=[CTRL_PD] * len(idx), kp=[gains[i][:, 0] for i in idx],
                       kd=[gains[i][:, 1] for i in idx])[0]
    together = run([0, 1, 2])
    for i in range(3):
        np.testing.assert_array_equal(together[i], run([i])[0])
    assert np.ptp(together[:, :, SERIES_3D.index("wire_crossplane_deg")]) > 0.0


@pytest.mark.parametrize("kw, match", [
    ({"configuration": "triple"}, "configuration must be one of"),
    ({"ring_scale": -1.0}, "ring_scale must be a number"),
])
def test_bad_3d_config_is_refused_by_name(kw, match):
    with pytest.raises(ValueError, match=match):
        engine_config3d(**kw)


def test_model3d_config_checks_its_fields():
    with pytest.raises(ValueError, match="yaw_stiffness_Nm_rad"):
        Model3DConfig(yaw_stiffness_Nm_rad=math.nan)
    with pytest.raises(TypeError, match="yaw_damping_Nms_rad"):
        Model3DConfig(yaw_damping_Nms_rad="5")
    with pytest.raises(ValueError, match="a plant with 2 rings on an engine for 1"):
        from gyro_env.physics.plant3d import make_plant3d
        eng = Engine(engine_config3d(), 1)
        eng.prepare(EpisodeSpec(2.0, 7.0, 0, 15.0), plant=make_plant3d(configuration="scissored"))


def test_directional_sampling_is_the_2d_sampling_split_along_each_direction():
    """sample_directional with every component along x is sample bit for bit (the long-
    crested 3-D sea is the 2-D one), and in general it is sample of the coefficients times
    cos and sin of each direction. Breaks with cos and sin swapped, a sign of the
    acceleration terms, or one direction applied to every component."""
    from gyro_env.sea.synthesis import sample, sample_directional
    rng = np.random.default_rng(3)
    nc, ns = 40, 9
    pre, pim, amp = rng.normal(size=nc), rng.normal(size=nc), rng.random(nc)
    wk, cu = rng.normal(size=(4, nc)), rng.normal(size=(nc, ns))
    beta = rng.uniform(-math.pi, math.pi, nc)
    raw, rx, ry = np.empty((3, 3, ns))
    e2 = sample(pre, pim, amp, wk, cu, raw)
    e3 = sample_directional(pre, pim, amp, wk, cu, np.ones(nc), np.zeros(nc), rx, ry)
    assert e2 == e3
    np.testing.assert_array_equal(rx, raw)
    assert not ry.any()
    sample_directional(pre, pim, amp, wk, cu, np.cos(beta), np.sin(beta), rx, ry)
    for w, got in ((np.cos(beta), rx), (np.sin(beta), ry)):
        sample(pre * w, pim * w, amp, wk, cu, raw)        # linear in the phasors
        np.testing.assert_allclose(got, raw, rtol=1e-12, atol=1e-12)


def test_the_3d_engines_preview_is_the_observations_last_entries():
    """Engine.preview_elevation() on the 3-D model reads the preview entries (the last ones),
    as info does. Breaks if it slices at the 2-D layout's offset (it read ydot and the wire
    angle there)."""
    env = gym.make("MonopileCMG3D-v0", wave_sensor=True, wave_preview_s=(2.0, 4.0))
    u = env.unwrapped
    env.reset(seed=1, options=SEA)
    for _ in range(300):
        obs, *_, info = env.step(np.zeros(1))
    np.testing.assert_array_equal(u.engine.preview_elevation()[0], info["preview_elevation_m"])
    np.testing.assert_allclose(obs[-2:], info["preview_elevation_m"], rtol=1e-6)
    assert np.ptp(info["preview_elevation_m"]) > 0.0


def test_pd_per_ring_drives_the_native_vector_env():
    """PDPerCMG takes the vector env too (its default plant), actions (N, n_cmg), the same
    actions as on each single env. Breaks if the controller needs a single env's plant."""
    from gyro_env.agents.baselines.controllers import PDPerCMG
    venv = gym.make_vec("MonopileCMG3D-v0", num_envs=3, configuration="scissored")
    env = gym.make("MonopileCMG3D-v0", configuration="scissored")
    pv, ps = PDPerCMG(venv), PDPerCMG(env)
    np.testing.assert_array_equal(pv.gains, ps.gains)
    obs, _ = venv.reset(seed=4)
    a, _ = pv.predict(obs)
    assert a.shape == (3, 2)
    np.testing.assert_array_equal(a[1], ps.predict(obs[1])[0])
    venv.step(a)


def test_run3d_batch_wants_one_entry_per_plant():
    from gyro_env.physics.plant3d import make_plant3d
    p, sea = make_plant3d(), Sea3D(2.0, 7.0)
    with pytest.raises(ValueError, match="pd_gains: one entry per plant"):
        from gyro_env.runs.simulation3d import run3d_batch
        run3d_batch([p, p], [sea, sea], duration_s=1.0, pd_gains=[(1e4, 1e4)])
    with pytest.raises(ValueError, match="one sea per plant"):
        run3d_batch([p, p], [sea], duration_s=1.0)


def test_the_3d_lowering_is_the_2d_lowering_in_head_seas():
    """The winch in 3-D (the wire paid out inside RK4, the plant following the submergence
    with the state re-expressed about the new reference point along the pile's axis):
    locked, long-crested head seas, it is the 2-D lowering to 1e-12 of the range, and the
    pile stays in the plane. Breaks with the reference point moved the wrong way, the
    pay-out rate written into another entry of the 3-D plant vector, or the wire's length
    reset at a change of plant (a tension jump)."""
    kw = dict(cmg_mode="locked", lowering_speed_m_s=0.3, lowering_to_m=20.0, episode_s=60.0)
    e3 = gym.make("MonopileCMG3D-v0", submergence_m=10.0, **kw)
    e2 = gym.make("MonopileCMG-v1", submergence_range=(10.0, 10.0), **kw)
    opts = dict(hs=2.0, tp=7.0, wave_seed=3)
    e3.reset(seed=0, options={**opts, "heading_deg": 0.0, "spreading_s": None})
    e2.reset(seed=0, options=opts)
    w2, w3, t3 = [], [], []
    for _ in range(600):
        *_, i3 = e3.step(np.zeros(1))
        *_, i2 = e2.step(np.zeros(1))
        w2.append(i2["wire_angle_deg"])
        w3.append(i3["wire_inplane_deg"])
        t3.append(i3["wire_tension_kN"])
    assert i3["submergence_m"] == i2["submergence_m"] == 20.0
    np.testing.assert_allclose(w3, w2, rtol=0, atol=1e-12 * np.ptp(w2))
    assert np.max(np.abs(np.diff(t3))) < 0.02 * np.mean(t3)
    assert abs(i3["wire_crossplane_deg"]) < 1e-12


def test_the_3d_lowering_in_a_spread_sea_with_two_rings():
    """An oblique short-crested sea, the orthogonal pair under its PD: the lowering reaches
    its target, the state stays finite and the pile moves across the plane."""
    from gyro_env.agents.baselines.controllers import PDPerCMG
    env = gym.make("MonopileCMG3D-v0", configuration="orthogonal", lowering_speed_m_s=0.3,
                   lowering_to_m=20.0, submergence_m=10.0, episode_s=60.0)
    pd = PDPerCMG(env)
    obs, _ = env.reset(seed=0, options=SEA)
    for _ in range(600):
        obs, _, te, tr, info = env.step(pd.predict(obs)[0])
    assert tr and not te and info["submergence_m"] == 20.0
    assert abs(info["wire_crossplane_deg"]) > 1e-3
