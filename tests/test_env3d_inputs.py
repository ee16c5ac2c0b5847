"""MonopileCMG3D-v0 takes the 2-D env's input contract: its validation (the same checks and
messages for the arguments both envs have), its reset options (``submergence_m`` included)
and its seed policy (wave seeds from the training range of :mod:`gyro_env.seeds`), its info
names (``time_s``); a refused reset changes nothing.

Each row of BAD_INPUTS_3D is one bad input the 3-D env used to accept or fail on later (a
NaN rate limit letting the gimbal spin at 13 rad/s, a zero rate limit or end stop dividing by
zero in the observation, a negative end stop acting as its magnitude, a 1 s RK4 step, a
string or bool taken as a number, a breaking-steep sea, an unbounded reward weight,
``make_vec(num_envs=0)``'s IndexError)."""

import copy
import math

import gymnasium as gym
import numpy as np
import pytest

import gyro_env  # noqa: F401
from gyro_env.envs.monopile import MonopileCMGEnv
from gyro_env.envs.monopile3d import MonopileCMG3DEnv
from gyro_env.seeds import HELD_OUT_SEED_BASE, TRAINING_SEEDS
from gyro_env.runs.simulation3d import Sea3D, run3d
from gyro_env.physics.plant3d import make_plant3d

FIXED = {"hs": 2.0, "tp": 7.0, "wave_seed": 3, "heading_deg": 20.0, "spreading_s": 8.0}
SHORT = {"episode_s": 1.0}                   # short episodes: quick tests


def env_kw(**kw):
    return lambda: MonopileCMG3DEnv(**{**SHORT, **kw})


def reset_opts(**opts):
    def f():
        MonopileCMG3DEnv(**SHORT).reset(seed=0, options={**FIXED, **opts})
    return f


def step_with(action, configuration="scissored"):
    def f():
        env = MonopileCMG3DEnv(configuration=configuration, **SHORT)
        env.reset(seed=0, options=FIXED)
        env.step(action)
    return f


# (id, call, exception, the message must match)
BAD_INPUTS_3D = [
    # the CMG's limits (CMGConfig's checks, as in 2-D)
    ("rate_limit nan", env_kw(rate_limit=math.nan), ValueError, r"rate_limit must be a number in \(0, inf\]"),
    ("rate_limit zero", env_kw(rate_limit=0.0), ValueError, r"rate_limit must be a number in \(0"),
    ("rate_limit bool", env_kw(rate_limit=True), TypeError, "rate_limit must be a number"),
    ("end_stop_deg zero", env_kw(end_stop_deg=0.0), ValueError, r"end_stop_deg must be a number in \(0"),
    ("end_stop_deg negative", env_kw(end_stop_deg=-10.0), ValueError, "end_stop_deg"),
    ("end_stop_deg > 180", env_kw(end_stop_deg=200.0), ValueError, r"end_stop_deg must be in \(0, 180\]"),
    ("cmg_mode unknown", env_kw(cmg_mode="spinning"), ValueError, "cmg_mode must be one of"),
    # time steps (the 2-D bounds: dt in [1e-3, 0.1] s, control_dt a multiple of dt up to 1 s)
    ("dt = control_dt = 1 s", env_kw(dt=1.0, control_dt=1.0), ValueError, r"dt must be a number in \[0\.001, 0\.1\]"),
    ("dt tiny", env_kw(dt=1e-9), ValueError, r"dt must be .*0\.001"),
    ("control_dt 2 s", env_kw(control_dt=2.0), ValueError, r"control_dt must be a number in \[0\.05, 1\]"),
    ("control_dt not a multiple", env_kw(control_dt=0.07), ValueError, "control_dt must be a multiple of dt"),
    ("episode_s beyond 1e6", env_kw(episode_s=5e6), ValueError, r"episode_s must be a number in \[0\.1, 1e\+06\]"),
    # kinds: a bool is never a number, a string never one
    ("params dict", env_kw(params={}), TypeError, "params must be a SystemParams"),
    ("wave_sensor int", env_kw(wave_sensor=1), TypeError, "wave_sensor must be True or False"),
    ("n_wave_components float", env_kw(n_wave_components=10.5), TypeError, "n_wave_components must be an integer"),
    ("n_wave_components too many", env_kw(n_wave_components=5000), ValueError, "n_wave_components"),
    ("max_torque_Nm bool", env_kw(max_torque_Nm=True), TypeError, "max_torque_Nm must be a number"),
    ("ramp_s nan", env_kw(ramp_s=math.nan), ValueError, "ramp_s"),
    ("wire_angle_limit_deg bool", env_kw(wire_angle_limit_deg=True), TypeError, "wire_angle_limit_deg"),
    ("ring_scale bool", env_kw(ring_scale=True), TypeError, "ring_scale must be a number"),
    ("yaw_damping_Nms_rad nan", env_kw(yaw_damping_Nms_rad=math.nan), ValueError, "yaw_damping_Nms_rad"),
    ("yaw_damping_Nms_rad str", env_kw(yaw_damping_Nms_rad="1e6"), TypeError, "yaw_damping_Nms_rad"),
    ("submergence_m below the sea bed", env_kw(submergence_m=45.0), ValueError, r"submergence_m must be a number in \[0, 40\] .*water_depth_m=40"),
    ("spreading_s inf", env_kw(spreading_s=math.inf), ValueError, r"spreading_s must be a number in \(0, 1e\+06\]"),
    ("spreading_s bool", env_kw(spreading_s=True), TypeError, "spreading_s"),
    ("hs_range str", env_kw(hs_range="12"), TypeError, "hs_range must be a sequence"),
    # reward weights: three, each in [0, 1e6] (core.REWARD_WEIGHT_MAX)
    ("reward_weights 1e308", env_kw(reward_weights=(1e308, 0.5, 0.05)), ValueError, r"reward_weights\[0\] must be a number in \[0, 1e\+06\]"),
    ("reward_weights nan", env_kw(reward_weights=(1.0, math.nan, 0.05)), ValueError, r"reward_weights\[1\]"),
    ("reward_weights bool", env_kw(reward_weights=(True, 0.5, 0.05)), TypeError, "reward_weights must hold real numbers"),
    ("reward_weights five", env_kw(reward_weights=(1.0, 0.5, 0.05, 0.0, 1.0)), ValueError, "reward_weights must hold 3 or 4 numbers"),
    ("reward_weights two", env_kw(reward_weights=(1.0, 0.5)), ValueError, "reward_weights must hold 3 or 4 numbers"),
    ("lowering from below its target", env_kw(lowering_speed_m_s=0.2, lowering_to_m=10.0), ValueError, "a lowering starts no deeper than its target"),
    ("submergence_range in 3-D", env_kw(submergence_range=(5.0, 20.0)), TypeError, "takes submergence_m"),
    ("reward baseline in 3-D", env_kw(reward_baseline="pd"), ValueError, "reward_baseline: not in the 3-D model yet"),
    ("linear CMG in 3-D", env_kw(cmg_model="linear"), ValueError, "the 3-D model is the nonlinear CMG"),
    ("moment cap in 3-D", env_kw(moment_cap_Nm=1e6), ValueError, "the 3-D model is the nonlinear CMG"),
    ("gimbal-only obs in 3-D", env_kw(gimbal_only_obs=True), ValueError, "gimbal_only_obs: not in the 3-D model yet"),
    # reset options (the 2-D's checks, and the direction's)
    ("options str", lambda: MonopileCMG3DEnv(**SHORT).reset(options="hs=2"), TypeError, "options must be a dict"),
    ("hs str", reset_opts(hs="2"), TypeError, "reset option hs must be a real number"),
    ("hs bool", reset_opts(hs=True), TypeError, "reset option hs must be a real number"),
    ("hs too high", reset_opts(hs=12.0), ValueError, r"hs must be within \(0, 10\]"),
    ("tp breaking-steep", reset_opts(hs=2.0, tp=0.3), ValueError, r"tp must be within \[2\.55, 30\] s for hs=2"),
    ("heading_deg bool", reset_opts(heading_deg=True), TypeError, "reset option heading_deg must be a number"),
    ("heading_deg str", reset_opts(heading_deg="30"), TypeError, "reset option heading_deg must be a number"),
    ("heading_deg 400", reset_opts(heading_deg=400.0), ValueError, r"reset option heading_deg must be a number in \[-360, 360\]"),
    ("spreading_s option 1e308", reset_opts(spreading_s=1e308), ValueError, "reset option spreading_s"),
    ("submergence_m option too deep", reset_opts(submergence_m=45.0), ValueError, r"submergence_m must be within \[0, 40\]"),
    ("submergence_m option str", reset_opts(submergence_m="20"), TypeError, "reset option submergence_m must be a real number"),
    ("wave_seed float", reset_opts(wave_seed=1.5), TypeError, "wave_seed must be an integer"),
    ("wave_seed negative", reset_opts(wave_seed=-1), ValueError, "wave_seed must be an integer in"),
    ("unknown option", reset_opts(wind=3.0), ValueError, r"unknown reset options \['wind'\]; known: .*'submergence_m'"),
    ("seed negative", lambda: MonopileCMG3DEnv(**SHORT).reset(seed=-1), ValueError, "seed must be an integer in"),
    ("seed float", lambda: MonopileCMG3DEnv(**SHORT).reset(seed=1.5), TypeError, "seed must be an integer"),
    # actions (the 2-D's kinds)
    ("action str", step_with(["0.1", "0.2"]), TypeError, "actions must be real numbers"),
    ("action bool", step_with([True, False]), TypeError, "actions must be real numbers"),
    ("action complex", step_with(np.array([1j, 0.0])), TypeError, "actions must be real numbers"),
    ("action nan", step_with([0.1, math.nan]), ValueError, "actions must be finite"),
    ("action one for two rings", step_with([0.1]), ValueError, r"expected 2 action values \(one gimbal torque per ring\)"),
    # the vector form
    ("make_vec num_envs 0", lambda: gym.make_vec("MonopileCMG3D-v0", num_envs=0), ValueError, r"num_envs must be an integer in \[1, 4096\]; got 0"),
    ("make_vec num_envs float", lambda: gym.make_vec("MonopileCMG3D-v0", num_envs=2.0), TypeError, "num_envs must be an integer"),
    # the sea of whole runs (Sea3D checks every field)
    ("Sea3D hs str", lambda: Sea3D("2", 7.0), TypeError, "hs must be a number"),
    ("Sea3D tp nan", lambda: Sea3D(2.0, math.nan), ValueError, "tp must be a number"),
    ("Sea3D heading_deg bool", lambda: Sea3D(2.0, 7.0, True), TypeError, "heading_deg must be a number"),
    ("Sea3D spreading_s 1e308", lambda: Sea3D(2.0, 7.0, 0.0, 1e308), ValueError, "spreading_s"),
    ("Sea3D seed float", lambda: Sea3D(2.0, 7.0, seed=1.5), TypeError, "seed must be an integer"),
    ("run3d dt zero", lambda: run3d(make_plant3d(), Sea3D(2.0, 7.0), duration_s=1.0, dt=0.0), ValueError, "dt must be a number"),
]


@pytest.mark.parametrize("name,call,exc,match", BAD_INPUTS_3D, ids=[b[0] for b in BAD_INPUTS_3D])
def test_bad_3d_input_is_refused_clearly(name, call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_the_3d_table_has_one_row_per_kind():
    assert len({b[0] for b in BAD_INPUTS_3D}) == len(BAD_INPUTS_3D) >= 50


def test_a_training_reset_draws_its_wave_seed_from_the_training_range():
    """A reset without a wave_seed option draws it from seeds.TRAINING_SEEDS -- the same
    draw as the 2-D env's for the same reset seed -- and never a held-out seed. Breaks with
    the old rng.integers(0, 2**62), whose draws were held-out seeds but for 2^-32 of them."""
    env = MonopileCMG3DEnv(**SHORT)
    env2d = MonopileCMGEnv(episode_s=1.0)
    seeds = []
    for s in range(300):
        _, info = env.reset(seed=s)
        seeds.append(info["wave_seed"])
        if s < 5:
            assert info["wave_seed"] == env2d.reset(seed=s)[1]["wave_seed"]
    seeds = np.array(seeds)
    assert np.all((TRAINING_SEEDS[0] <= seeds) & (seeds < TRAINING_SEEDS[1]))
    assert np.all(seeds < HELD_OUT_SEED_BASE)
    assert seeds.max() > TRAINING_SEEDS[1] // 2 and len(set(seeds)) == len(seeds)
    # and with no reset seed at all
    for _ in range(50):
        assert env.reset()[1]["wave_seed"] < HELD_OUT_SEED_BASE


def test_fixing_one_option_leaves_the_other_draws_unchanged():
    env = MonopileCMG3DEnv(**SHORT)
    _, free = env.reset(seed=4)
    _, fixed = env.reset(seed=4, options={"hs": 2.2})
    assert fixed["hs_m"] == 2.2 and free["hs_m"] != 2.2
    for key in ("wave_seed", "heading_deg"):
        assert fixed[key] == free[key]


def test_submergence_is_a_reset_option():
    """options={"submergence_m": 20} puts the pile 20 m deep for that episode (plant,
    observation, info); the next reset without it goes back to the env's submergence_m."""
    env = MonopileCMG3DEnv(**SHORT)
    obs15, info15 = env.reset(seed=0, options=FIXED)
    z15 = env.state[2]
    obs, info = env.reset(seed=0, options={**FIXED, "submergence_m": 20})
    assert env.plant.scenario.submergence_m == 20.0 == info["submergence_m"]
    assert obs[env.obs_names.index("submergence")] * 30.0 == pytest.approx(20.0)
    assert env.state[2] != z15                       # another equilibrium: a deeper pile
    assert info15["submergence_m"] == 15.0
    obs, _, _, _, info = env.step(np.zeros(1))
    assert info["submergence_m"] == 20.0 and np.all(np.isfinite(obs))
    _, info = env.reset(seed=0, options=FIXED)
    assert env.plant.scenario.submergence_m == 15.0 == info["submergence_m"]
    assert env.state[2] == z15


def test_info_says_time_s_as_the_2d_env():
    env = MonopileCMG3DEnv(**SHORT)
    _, info = env.reset(seed=0, options=FIXED)
    assert info["time_s"] == 0.0 and "t_s" not in info
    for k in range(3):
        *_, info = env.step(np.zeros(1))
    assert info["time_s"] == pytest.approx(0.3) and "t_s" not in info
    assert {"time_s", "wire_angle_deg", "gripper_force_kN", "hs_m", "tp_s", "wave_seed",
            "submergence_m", "surface_elevation_m"} <= set(info)


def _snapshot(env):
    eng = env.engine
    return (env.state.copy(), int(eng.k[0]), tuple(eng.sea[0]), env.plant, eng.pre.copy(),
            env.submergence_m, copy.deepcopy(env.np_random.bit_generator.state))


@pytest.mark.parametrize("bad", [{"submergence_m": 45.0}, {"tp": 0.3}, {"wave_seed": -1},
                                 {"hs": "2"}, {"heading_deg": True}, {"spreading_s": 1e308}])
def test_a_refused_3d_reset_leaves_the_env_exactly_as_it_was(bad):
    env = MonopileCMG3DEnv(episode_s=5.0)
    env.reset(seed=5, options={**FIXED, "submergence_m": 20.0})
    for _ in range(10):
        env.step(np.array([0.1]))
    before = _snapshot(env)
    with pytest.raises((ValueError, TypeError)):
        env.reset(options={**FIXED, **bad})
    after = _snapshot(env)
    np.testing.assert_array_equal(before[0], after[0])
    np.testing.assert_array_equal(before[4], after[4])
    assert before[1:4] == after[1:4] and before[3] is after[3] and before[5:] == after[5:]
    ref = MonopileCMG3DEnv(episode_s=5.0)
    ref.reset(seed=5, options={**FIXED, "submergence_m": 20.0})
    for _ in range(10):
        ref.step(np.array([0.1]))
    np.testing.assert_array_equal(env.step(np.array([0.1]))[0], ref.step(np.array([0.1]))[0])


def test_numpy_numbers_are_numbers_and_give_the_same_episode():
    plain = MonopileCMG3DEnv(dt=0.05, control_dt=0.1, n_wave_components=100, **SHORT)
    numpy = MonopileCMG3DEnv(dt=np.float64(0.05), control_dt=np.float64(0.1),
                             n_wave_components=np.int64(100), **SHORT)
    opts = {"hs": np.float64(2.0), "tp": np.float32(7.0), "wave_seed": np.int64(3),
            "heading_deg": np.int32(20), "submergence_m": np.int64(15)}
    a, _ = plain.reset(seed=0, options={k: v.item() for k, v in opts.items()})
    b, _ = numpy.reset(seed=0, options=opts)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(plain.step(np.array([0.25]))[0],
                                  numpy.step(np.array([0.25], np.float32))[0])


def test_make_vec_builds_the_native_vector_env_equal_to_single_envs():
    """The registered vector_entry_point gives the native vector env (one engine), equal
    bit for bit to Gymnasium's SyncVectorEnv of single envs (vectorization_mode="sync":
    row i of a reset with seed s is the single env reset with seed s + i) over steps with
    autoresets. Breaks if a row reads another row's waves or state, or a reset draws in
    another order."""
    from gyro_env.envs.monopile3d import MonopileCMG3DVectorEnv
    kw = dict(configuration="scissored", episode_s=3.0, **{k: v for k, v in SHORT.items()
                                                         if k != "episode_s"})
    venv = gym.make_vec("MonopileCMG3D-v0", num_envs=3, **kw)
    sync = gym.make_vec("MonopileCMG3D-v0", num_envs=3, vectorization_mode="sync", **kw)
    assert isinstance(venv, MonopileCMG3DVectorEnv)
    a, ia = venv.reset(seed=3)
    b, ib = sync.reset(seed=3)
    np.testing.assert_array_equal(a, b)
    assert np.all(ia["wave_seed"] < HELD_OUT_SEED_BASE)
    np.testing.assert_array_equal(ia["heading_deg"], ib["heading_deg"])
    rng = np.random.default_rng(1)
    for _ in range(70):                       # past two ends of 3 s episodes: autoresets
        act = rng.uniform(-1.5, 1.5, (3, 2)).astype(np.float32)
        a, ra, ta, ua, ia = venv.step(act)
        b, rb, tb, ub, ib = sync.step(act)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(ra, rb)
        np.testing.assert_array_equal(ua, ub)
        np.testing.assert_array_equal(ia["wire_angle_deg"], ib["wire_angle_deg"])
        np.testing.assert_array_equal(ia["gimbal_angle_deg"], ib["gimbal_angle_deg"])
    single = MonopileCMG3DEnv(**kw)
    np.testing.assert_array_equal(venv.reset(seed=3)[0][1], single.reset(seed=4)[0])
    with pytest.raises(ValueError, match="num_envs must be an integer"):
        gym.make_vec("MonopileCMG3D-v0", num_envs=0)
    with pytest.raises(ValueError, match="one gimbal torque per ring and env"):
        venv.step(np.zeros((3, 1)))


@pytest.mark.parametrize("kw, field", [
    ({"rate_limit": float("nan")}, "rate_limit"), ({"rate_limit": 0.0}, "rate_limit"),
    ({"end_stop_deg": -10.0}, "end_stop_deg"), ({"end_stop_deg": 0.0}, "end_stop_deg"),
    ({"yaw_damping_Nms_rad": "5"}, "yaw_damping_Nms_rad"),
    ({"yaw_stiffness_Nm_rad": float("nan")}, "yaw_stiffness_Nm_rad"),
    ({"planar": 1}, "planar"), ({"mode": "spinning"}, "mode"),
    ({"ring_scale": 0.0}, "ring_scale"), ({"ring_scale": True}, "ring_scale"),
])
def test_the_3d_plant_checks_its_fields_outside_the_env(kw, field):
    """make_plant3d (the study's and run3d's way in) refused none of these: a NaN rate limit
    let the gimbal reach 13 rad/s, a negative stop acted as its absolute value."""
    from gyro_env.physics.plant3d import make_plant3d
    with pytest.raises((ValueError, TypeError), match=field):
        make_plant3d(**kw)
