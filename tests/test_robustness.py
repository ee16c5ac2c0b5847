"""Bad input gets a clear error at the entry point, of the right kind, naming the parameter
and its valid range -- before any compiled kernel runs; a refused reset changes nothing;
stepping past the end is refused.

Each row of BAD_INPUTS is one kind of bad input. The bug each would catch: a value accepted
silently (a string taken as True, a bool as 1.0, a float seed truncated, a complex action
cast, a bound so loose that every episode ends at its first step or the reward is -inf, a
lowering that never lowers), an error that surfaces later and elsewhere (an
AttributeError deep in the engine, a "math domain error", a division by zero in the next
step, a crash mid-episode), or a message that names an argument nobody passed instead of
the one in conflict. Every config dataclass (SystemParams, HydroConfig, CMGConfig,
EngineConfig, simulation.LoopController) checks every field on construction: a bool is never a
number, NaN is refused, NumPy's integers and floats are numbers like Python's (and give the
same episode)."""

import copy
import math

import numpy as np
import pytest

from gyro_env import CMGConfig, SystemParams, scenario
from gyro_env.engine.config import EngineConfig
from gyro_env.envs.monopile import MonopileCMGEnv
from gyro_env.physics.hydro import HydroConfig
from gyro_env.runs.simulation import LoopController
from gyro_env.envs.vector import MonopileCMGVectorEnv

FIXED = {"hs": 2.0, "tp": 7.0, "wave_seed": 3, "submergence_m": 15.0}


def env_kw(**kw):
    return lambda: MonopileCMGEnv(**kw)


def reset_opts(**opts):
    def f():
        env = MonopileCMGEnv()
        env.reset(seed=0, options={**FIXED, **opts})
    return f


def reset_seed(seed):
    return lambda: MonopileCMGEnv().reset(seed=seed, options=FIXED)


def step_with(action):
    def f():
        env = MonopileCMGEnv()
        env.reset(seed=0, options=FIXED)
        env.step(action)
    return f


def vec(fn):
    def f():
        venv = MonopileCMGVectorEnv(3)
        fn(venv)
    return f


def params(**kw):
    return lambda: SystemParams(**kw)


def lowering_reset(vector=False, **opts):
    """A reset with a lowering to 10 m (single or vector env) from FIXED's 15 m."""
    def f():
        kw = dict(lowering_speed_m_s=0.2, lowering_to_m=10.0)
        env = MonopileCMGVectorEnv(2, **kw) if vector else MonopileCMGEnv(**kw)
        env.reset(seed=0, options={**FIXED, **opts})
    return f


SHALLOW = SystemParams(water_depth_m=5.0)        # max_submergence_m 5 m: the water depth


def simulate(**kw):
    def f():
        from gyro_env import make_plant
        from gyro_env.runs.simulation import run
        args = {"hs": 2.0, "tp": 7.0, "seed": 0, "duration_s": 10.0, **kw}
        run(make_plant(SystemParams()), **args)
    return f


# (id, call, exception, the message must match)
BAD_INPUTS = [
    # environment constructor: kinds
    ("wave_sensor str", env_kw(wave_sensor="no"), TypeError, "wave_sensor must be True or False"),
    ("gimbal_only_obs int", env_kw(gimbal_only_obs=2), TypeError, "gimbal_only_obs"),
    ("rate_limit bool", env_kw(rate_limit=True), ValueError, "rate_limit"),
    ("rate_limit negative", env_kw(rate_limit=-0.3), ValueError, r"rate_limit must be .*\(0"),
    ("reward_weights str", env_kw(reward_weights="abcd"), TypeError, "reward_weights must be a sequence"),
    ("reward_weights short", env_kw(reward_weights=(1.0, 2.0)), ValueError, "reward_weights must hold 4"),
    ("reward_weights negative", env_kw(reward_weights=(1, -1, 0, 0)), ValueError, "reward_weights"),
    ("wave_preview_s scalar", env_kw(wave_preview_s=5), TypeError, "wave_preview_s must be a sequence"),
    ("wave_preview_s out of range", env_kw(wave_preview_s=(0.0,)), ValueError, r"\(0, 60\]"),
    ("hydro str", env_kw(hydro="x"), TypeError, "hydro must be a HydroConfig"),
    ("params dict", env_kw(params={}), TypeError, "params must be a SystemParams"),
    ("dt tiny", env_kw(dt=1e-9), ValueError, r"dt must be .*0\.001"),
    ("dt large", env_kw(dt=0.5, control_dt=1.0), ValueError, r"dt must be"),
    ("control_dt not a multiple", env_kw(control_dt=0.07), ValueError, "control_dt"),
    ("episode_s negative", env_kw(episode_s=-1.0), ValueError, "episode_s"),
    ("episode_s inf", env_kw(episode_s=math.inf), ValueError, "episode_s"),
    ("lowering_to_m beyond the sea bed", env_kw(lowering_to_m=45.0), ValueError, "max_submergence_m"),
    ("lowering_speed_m_s too fast", env_kw(lowering_speed_m_s=5.0), ValueError, "lowering_speed_m_s"),
    ("lowering_accel_m_s2 zero", env_kw(lowering_accel_m_s2=0.0), ValueError, "lowering_accel_m_s2"),
    ("submergence_range too deep", env_kw(submergence_range=(5.0, 45.0)), ValueError, r"submergence_range must satisfy 0 <= low <= high <= 40"),
    ("submergence_range str", env_kw(submergence_range="ab"), TypeError, "submergence_range"),
    ("hs_range reversed", env_kw(hs_range=(3.0, 1.0)), ValueError, "hs_range"),
    ("n_wave_components float", env_kw(n_wave_components=10.5), TypeError, "n_wave_components must be an integer"),
    ("cmg_model unknown", env_kw(cmg_model="quantum"), ValueError, "cmg_model must be one of"),
    ("cmg_mode int", env_kw(cmg_mode=1), ValueError, "cmg_mode must be one of"),
    ("render_mode unknown", env_kw(render_mode="x"), ValueError, "render_mode"),
    ("spin_momentum_scale zero", env_kw(spin_momentum_scale=0.0), ValueError, "spin_momentum_scale"),
    ("reward_baseline unknown", env_kw(reward_baseline="sac"), ValueError, "reward_baseline must be one of"),
    ("max_episode_steps zero", env_kw(max_episode_steps=0), ValueError, "max_episode_steps"),
    ("end_stop_deg > 180", env_kw(end_stop_deg=200.0), ValueError, "end_stop_deg"),
    ("unknown keyword", env_kw(wave_height=2.0), TypeError, "wave_height"),
    # parameters
    ("steel_density inf", params(steel_density=math.inf), ValueError, r"steel_density must be a number in \(0, inf\)"),
    ("wire_stiffness nan", params(wire_stiffness=math.nan), ValueError, "wire_stiffness"),
    ("water int", params(water=1), ValueError, "water must be True or False"),
    ("gravity negative", params(gravity=-9.81), ValueError, "gravity"),
    ("pile too short to lower", params(pile_length_m=9.0), ValueError, "no depth to lower"),
    ("submergence below the sea bed", lambda: scenario(SystemParams(), submergence_m=45.0), ValueError, r"\[0, 40\]"),
    # reset
    ("options str", lambda: MonopileCMGEnv().reset(options="hs=2"), TypeError, "options must be a dict"),
    ("hs bool", reset_opts(hs=True), TypeError, "reset option hs must be a real number"),
    ("hs nan", reset_opts(hs=math.nan), ValueError, "reset option hs"),
    ("hs too high", reset_opts(hs=12.0), ValueError, r"hs must be within \(0, 10\]"),
    ("tp too steep", reset_opts(tp=1.0), ValueError, "tp must be within"),
    ("wave_seed float", reset_opts(wave_seed=1.5), TypeError, "wave_seed must be an integer"),
    ("wave_seed negative", reset_opts(wave_seed=-1), ValueError, r"wave_seed must be an integer in \[0, 9223372036854775807\]"),
    ("wave_seed 2^63", reset_opts(wave_seed=2 ** 63), ValueError, "wave_seed"),
    ("submergence too deep", reset_opts(submergence_m=45.0), ValueError, "max_submergence_m"),
    ("unknown option", reset_opts(wind=3.0), ValueError, "unknown reset options"),
    ("seed negative", reset_seed(-1), ValueError, "seed must be an integer in"),
    ("seed float", reset_seed(1.5), TypeError, "seed must be an integer"),
    # step
    ("action str", step_with("0.5"), TypeError, "actions must be real numbers"),
    ("action complex", step_with(1 + 1j), TypeError, "actions must be real numbers"),
    ("action bool", step_with(True), TypeError, "actions must be real numbers"),
    ("action nan", step_with(math.nan), ValueError, "finite"),
    ("action two values", step_with([0.1, 0.2]), ValueError, "expected 1 action value"),
    # vector env
    ("reset_mask wrong length", vec(lambda v: v.reset(seed=0, options={"reset_mask": [True, False]})), ValueError, "reset_mask must be 3 booleans"),
    ("reset_mask ints", vec(lambda v: v.reset(seed=0, options={"reset_mask": [1, 0, 1]})), ValueError, "reset_mask"),
    ("vector seed float", vec(lambda v: v.reset(seed=1.5)), TypeError, "seed must be an integer"),
    ("per-env option wrong length", vec(lambda v: v.reset(seed=0, options={"hs": [1.0, 2.0]})), ValueError, "holds 2 values for 3 envs"),
    ("vector actions wrong count", vec(lambda v: (v.reset(seed=0), v.step(np.zeros(2)))), ValueError, "expected 3 action values"),
    ("num_envs zero", lambda: MonopileCMGVectorEnv(0), ValueError, r"num_envs must be an integer in \[1, 4096\]; got 0"),
    ("num_envs huge", lambda: MonopileCMGVectorEnv(10 ** 9), ValueError, r"num_envs must be an integer in \[1, 4096\]"),
    ("num_envs radar", lambda: MonopileCMGVectorEnv(129, wave_sensor="radar", wave_preview_s=(1.0,)), ValueError, "at most 128 with a radar"),
    ("num_envs None", lambda: MonopileCMGVectorEnv(None), TypeError, r"num_envs must be an integer; got None"),
    ("num_envs float", lambda: MonopileCMGVectorEnv(2.0), TypeError, "num_envs must be an integer"),
    ("vector first reset with a partial reset_mask", vec(lambda v: v.reset(seed=0, options={"reset_mask": np.array([True, False, True])})), ValueError, r"reset_mask leaves envs \[1\] without an episode"),
    ("vector partial reset_mask before any reset", vec(lambda v: (v.reset(seed=0, options={"reset_mask": np.array([True, True, False])}), v.step(np.zeros(3)))), ValueError, r"envs \[2\] .*never reset"),
    # inputs that used to be accepted: bounds, and the messages that name the right argument
    ("spin_momentum_scale 1e300", env_kw(spin_momentum_scale=1e300), ValueError, r"spin_momentum_scale must be a number in \(0, 25\]"),
    ("spin_momentum_scale too big for dt 0.1", env_kw(spin_momentum_scale=20.0, dt=0.1), ValueError, r"spin_momentum_scale .*\(0, 12\.5\]"),
    ("spin_momentum_scale bool", env_kw(spin_momentum_scale=True), TypeError, "spin_momentum_scale must be a number"),
    ("reward_weights 1e308", env_kw(reward_weights=(1e308, 0.5, 0.05, 0.0)), ValueError, r"reward_weights\[0\] must be a number in \[0, 1e\+06\]"),
    ("reward_weights nan", env_kw(reward_weights=(1.0, math.nan, 0.05, 0.0)), ValueError, r"reward_weights\[1\]"),
    ("reward_weights bool", env_kw(reward_weights=(True, 0.5, 0.05, 0.0)), TypeError, "reward_weights must hold real numbers"),
    ("lowering_to_m shallower than the start", lowering_reset(), ValueError, r"lowering_to_m=10 is shallower than this reset's submergence_m=15"),
    ("lowering_to_m shallower than a vector start", lowering_reset(vector=True), ValueError, r"lowering_to_m=10 .*submergence_m=15"),
    ("submergence_range deeper than lowering_to_m", env_kw(lowering_speed_m_s=0.2, lowering_to_m=20.0, submergence_range=(5.0, 25.0)), ValueError, r"submergence_range=\(5\.0, 25\.0\) reaches below lowering_to_m=20"),
    ("lowering_to_m shallower than a checked start", lambda: MonopileCMGEnv(lowering_speed_m_s=0.2, lowering_to_m=10.0).check_options(FIXED), ValueError, "lowering_to_m=10 is shallower"),
    ("lowering_to_m default below shallow water", env_kw(params=SHALLOW, submergence_range=(1.0, 4.0), lowering_speed_m_s=0.1), ValueError, r"lowering_to_m must be a number in \[0, 5\] .*water_depth_m=5"),
    ("water_depth_m=5 against the default submergence_range", env_kw(params=SHALLOW), ValueError, r"^(?!.*lowering_to_m)submergence_range .*<= 5 .*water_depth_m=5"),
    ("water_depth_m=5 against scenario's 15 m", lambda: scenario(SHALLOW), ValueError, r"\[0, 5\] .*water_depth_m=5.*15 m is scenario\(\)'s default"),
    ("max_torque_Nm bool", env_kw(max_torque_Nm=True), TypeError, "max_torque_Nm must be a number"),
    ("ramp_s nan", env_kw(ramp_s=math.nan), ValueError, "ramp_s"),
    ("lowering_delay_s bool", env_kw(lowering_delay_s=False), TypeError, "lowering_delay_s"),
    ("end_stop_deg nan", env_kw(end_stop_deg=math.nan), ValueError, "end_stop_deg"),
    ("wire_angle_limit_deg bool", env_kw(wire_angle_limit_deg=True), TypeError, "wire_angle_limit_deg"),
    # config dataclasses: every field checked on construction, bool never a number
    ("HydroConfig drag_coefficient True", lambda: HydroConfig(drag_coefficient=True), TypeError, "drag_coefficient must be a number"),
    ("HydroConfig drag_coefficient 1e9", lambda: HydroConfig(drag_coefficient=1e9), ValueError, r"drag_coefficient must be a number in \[0, 10\]"),
    ("HydroConfig inertia_coefficient nan", lambda: HydroConfig(inertia_coefficient=math.nan), ValueError, "inertia_coefficient"),
    ("HydroConfig n_strips float", lambda: HydroConfig(n_strips=12.0), TypeError, "n_strips must be an integer"),
    ("HydroConfig n_strips bool", lambda: HydroConfig(n_strips=True), TypeError, "n_strips must be an integer"),
    ("HydroConfig diffraction int", lambda: HydroConfig(diffraction=1), TypeError, "diffraction must be True or False"),
    ("CMGConfig rate_limit True", lambda: CMGConfig(rate_limit=True), TypeError, "rate_limit must be a number"),
    ("CMGConfig end_stop_deg bool", lambda: CMGConfig(end_stop_deg=False), TypeError, "end_stop_deg"),
    ("CMGConfig moment_cap_Nm str", lambda: CMGConfig(moment_cap_Nm="1e6"), TypeError, "moment_cap_Nm"),
    ("CMGConfig torque_limit_Nm nan", lambda: CMGConfig(torque_limit_Nm=math.nan), ValueError, "torque_limit_Nm"),
    ("SystemParams gravity True", params(gravity=True), TypeError, "gravity must be a number"),
    ("SystemParams water_depth_m bool", params(water_depth_m=True), TypeError, "water_depth_m"),
    ("SystemParams cmg str", params(cmg="yes"), TypeError, "cmg must be True or False"),
    ("SystemParams spin_rpm nan", params(spin_rpm=math.nan), ValueError, "spin_rpm"),
    ("EngineConfig params dict", lambda: EngineConfig(params={}), TypeError, "params must be a SystemParams"),
    ("EngineConfig n_sub float", lambda: EngineConfig(n_sub=2.0), TypeError, "n_sub must be an integer"),
    ("EngineConfig wave_sensor int", lambda: EngineConfig(wave_sensor=1), TypeError, "wave_sensor must be True or False"),
    ("EngineConfig max_torque_Nm bool", lambda: EngineConfig(max_torque_Nm=True), TypeError, "max_torque_Nm"),
    ("EngineConfig dt nan", lambda: EngineConfig(dt=math.nan), ValueError, "dt must be"),
    ("EngineConfig reward_weights inf", lambda: EngineConfig(reward_weights=(math.inf, 0, 0, 0)), ValueError, r"reward_weights\[0\]"),
    ("EngineConfig lowering_to_m beyond the sea bed", lambda: EngineConfig(lowering_speed_m_s=0.1, lowering_to_m=45.0), ValueError, "lowering_to_m .*max_submergence_m"),
    ("EngineConfig PD baseline without gains", lambda: EngineConfig(reward_baseline="pd"), ValueError, "pd_gains"),
    ("simulation.LoopController kp bool", lambda: LoopController("pd", True, 0.0), TypeError, "kp must be a number"),
    ("simulation.LoopController kd nan", lambda: LoopController("pd", 1.0, math.nan), ValueError, "kd"),
    # functions
    ("simulation.run controller str", simulate(controller="pd"), TypeError, "controller must be a gyro_env.runs.simulation.LoopController"),
    ("simulation.run seed negative", simulate(seed=-3), ValueError, "seed must be an integer"),
    ("simulation.run seed float", simulate(seed=2.5), TypeError, "seed must be an integer"),
    ("jonswap gamma negative", simulate(gamma=-1.0), ValueError, "gamma must be a number"),
    ("jonswap gamma below 1", simulate(gamma=0.5), ValueError, "gamma .* must be >= 1"),
    ("unknown agent", lambda: __import__("gyro_env.agents.learned.saved", fromlist=["x"]).load_agent("nope"), FileNotFoundError, "neither a path nor a shipped agent"),
]


@pytest.mark.parametrize("name,call,exc,match", BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS])
def test_bad_input_is_refused_clearly(name, call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_the_table_covers_at_least_forty_kinds():
    assert len(BAD_INPUTS) >= 40 and len({b[0] for b in BAD_INPUTS}) == len(BAD_INPUTS)


def _number_fields(cls):
    """(field, default) of every number and bool field of a config dataclass."""
    import dataclasses
    obj = cls()
    return [(f.name, getattr(obj, f.name)) for f in dataclasses.fields(cls)
            if isinstance(getattr(obj, f.name), (bool, int, float))]


CONFIGS = (SystemParams, HydroConfig, CMGConfig, EngineConfig, LoopController)
FIELDS = [(cls, name, default) for cls in CONFIGS for name, default in _number_fields(cls)]


@pytest.mark.parametrize("cls,name,default", FIELDS,
                         ids=[f"{c.__name__}.{n}" for c, n, _ in FIELDS])
def test_every_config_field_refuses_the_wrong_kind_and_nan(cls, name, default):
    """Each number field of each config dataclass refuses a bool (TypeError) and NaN
    (ValueError), each bool field an int, naming the field."""
    if isinstance(default, bool):
        with pytest.raises(TypeError, match=f"{name} must be True or False"):
            cls(**{name: int(default)})
        return
    with pytest.raises(TypeError, match=name):
        cls(**{name: True})
    with pytest.raises(ValueError, match=name):
        cls(**{name: math.nan})


def test_every_config_field_has_a_check():
    """A new field without a check in its table is an error at the first construction."""
    import dataclasses

    from gyro_env.params import check_fields

    @dataclasses.dataclass(frozen=True)
    class Config:
        a: float = 1.0
        b: float = 2.0

        def __post_init__(self):
            check_fields(self, {"a": lambda name, value: value})

    with pytest.raises(TypeError, match=r"\['b'\] have no check"):
        Config()


def test_numpy_numbers_are_numbers_and_give_the_same_episode():
    """NumPy integers and floats are accepted wherever Python's are, stored as Python
    numbers, and give the same result bit for bit."""
    hydro = HydroConfig(n_strips=np.int64(12), drag_coefficient=np.float64(1.0))
    assert hydro == HydroConfig() and type(hydro.n_strips) is int
    p = SystemParams(water_depth_m=np.float64(40.0), pile_length_m=np.int64(80))
    assert p == SystemParams() and type(p.water_depth_m) is float
    assert CMGConfig(end_stop_deg=np.int32(60), rate_limit=np.float32(0.5)).rate_limit == 0.5
    plain = dict(hydro=HydroConfig(n_strips=12), dt=0.05, control_dt=0.1,
                 spin_momentum_scale=2, reward_weights=(1.0, 0.5, 0.05, 0.0),
                 n_wave_components=100, max_episode_steps=20, lowering_speed_m_s=0.1,
                 lowering_to_m=20)
    numpy = dict(hydro=hydro, dt=np.float64(0.05), control_dt=np.float64(0.1),
                 spin_momentum_scale=np.int64(2), reward_weights=np.array([1.0, 0.5, 0.05, 0.0]),
                 n_wave_components=np.int64(100), max_episode_steps=np.int64(20),
                 lowering_speed_m_s=np.float64(0.1), lowering_to_m=np.int64(20))
    out = []
    for kw in (plain, numpy):
        env = MonopileCMGEnv(**kw)
        assert env.cfg == MonopileCMGEnv(**plain).cfg
        obs, _ = env.reset(seed=0, options=FIXED)
        rewards = [env.step(np.array([0.1]))[1] for _ in range(20)]
        out.append((obs, rewards, env.engine.state.copy()))
    np.testing.assert_array_equal(out[0][0], out[1][0])
    assert out[0][1] == out[1][1]
    np.testing.assert_array_equal(out[0][2], out[1][2])


def test_shallow_water_needs_only_its_own_ranges():
    """lowering_to_m (default 30 m) matters only with a lowering: shallow water asks for a
    submergence_range, nothing more; the PD reward baseline is tuned within the depth."""
    env = MonopileCMGEnv(params=SHALLOW, submergence_range=(1.0, 4.0), reward_baseline="pd")
    env.reset(seed=0, options={"hs": 1.0, "tp": 6.0})
    env.step(np.zeros(1))


def test_the_scheduled_pd_works_in_shallow_water():
    """Its gain grid always held 15 m, where a pile cannot be in shallow water: building it
    failed in tune_pd."""
    from gyro_env.agents.baselines.controllers import ScheduledPD
    from gyro_env.params import max_submergence_m
    from gyro_env.agents.episodes import run_episode
    env = MonopileCMGEnv(params=SHALLOW, submergence_range=(1.0, 4.0), episode_s=30.0)
    ctrl = ScheduledPD(env)
    assert ctrl.depths.max() == max_submergence_m(SHALLOW) < 15.0
    ep = run_episode(env, ctrl, options={"hs": 1.0, "tp": 6.0, "wave_seed": 1,
                                         "submergence_m": 3.0})
    assert ep.length == 300 and np.isfinite(ep.mpm("wire_angle_deg", 5.0))


def test_a_lowering_may_start_at_its_target_and_a_later_partial_reset_is_fine():
    env = MonopileCMGEnv(lowering_speed_m_s=0.2, lowering_to_m=15.0)
    env.reset(seed=0, options=FIXED)                     # nothing to lower: not refused
    env.step(np.zeros(1))
    assert env.submergence_range == (5.0, 15.0)          # the default, capped at the target
    venv = MonopileCMGVectorEnv(8, lowering_speed_m_s=0.2, lowering_to_m=10.0)
    venv.reset(seed=0)                                   # random starts: none deeper than 10 m
    assert np.all(venv.engine.sub <= 10.0)
    venv = MonopileCMGVectorEnv(3)
    venv.reset(seed=0, options=FIXED)
    venv.step(np.zeros(3))
    venv.reset(options={**FIXED, "reset_mask": np.array([True, False, True])})
    obs, reward, *_ = venv.step(np.zeros(3))
    assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))


def test_the_largest_spin_momentum_scale_runs_a_whole_episode():
    """At the bound (25 at dt = 0.05 s) the engine still follows the gyroscopic mode."""
    env = MonopileCMGEnv(spin_momentum_scale=25.0, cmg_mode="passive", episode_s=60.0)
    env.reset(seed=0, options=FIXED)
    for _ in range(600):
        *_, term, trunc, _ = env.step(np.zeros(1))
        assert not term
    assert trunc


@pytest.mark.parametrize("argv,match", [
    (["evaluate", "--hs", "-1"], "must be > 0"),
    (["evaluate", "--tp", "nan"], "not finite"),
    (["evaluate", "--seeds", "0"], r"must be an integer in \[1, 1000\]"),
    (["evaluate", "--seeds", "1000000"], r"must be an integer in \[1, 1000\]"),
    (["evaluate", "--duration", "1e9"], r"must be in \(0, 21600\] s"),
    (["train", "--algo", "ppo", "--timesteps", "1e15"], r"in \[1, 1e\+09\]"),
    (["train", "--algo", "ppo", "--n-envs", "100000000"], r"an integer in \[1, 4096\]"),
    (["evaluate", "--duration", "10"], r"--duration must be (at least 100|within \[100,)"),
    (["evaluate", "--submergence", "45"], "max_submergence_m"),
    (["evaluate", "--baselines", ""], "nothing to evaluate"),
    (["evaluate", "--agent", "no_such_agent"], "neither a path nor a shipped agent"),
    (["workability", "--limit", "-1"], "must be > 0"),
    (["workability", "--backend", "ray", "--ray-address", "127.0.0.1:1"], "no Ray head answers"),
    (["train", "--algo", "ppo", "--timesteps", "-1"], "whole number of steps"),
    (["train", "--algo", "ppo", "--env-kwargs", "not json"], "--env-kwargs: not valid JSON"),
    (["train", "--algo", "ppo", "--env-kwargs", '{"wave_sensor": "no"}'], "wave_sensor must be True or False"),
    (["train", "--algo", "ppo", "--name", "../../x"], "plain name"),
    (["evaluate", "--env", "MonopileCMG-v7"], "env_id must be one of"),
    (["train", "--algo", "ppo", "--env", "MonopileCMG3D-v0"], "env_id must be one of"),
    (["train", "--algo", "ppo", "--env", "MonopileCMG-v1", "--env-kwargs",
      '{"gravity_lever": "reference_point"}'], "choose the env with --env"),
])
def test_commands_refuse_bad_arguments_with_one_line_and_status_2(argv, match, capsys, tmp_path,
                                                                   monkeypatch):
    """Before any simulation: argparse errors and the commands' own checks exit 2 with a
    message, no traceback; nothing is written."""
    pytest.importorskip("torch")
    if "ray" in argv:
        pytest.importorskip("ray")
    from gyro_env import cli
    monkeypatch.chdir(tmp_path)
    try:
        status = cli.main(argv)
    except SystemExit as e:              # argparse
        status = e.code
    err = capsys.readouterr().err
    assert status == 2, err
    assert match in err or __import__("re").search(match, err), err
    assert "Traceback" not in err
    assert not list(tmp_path.rglob("*"))


def test_unwritable_output_is_refused_before_work(tmp_path, capsys):
    from gyro_env import cli
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        import os
        if os.access(ro, os.W_OK):          # root ignores the bits: use a file as parent
            blocker = tmp_path / "file"
            blocker.write_text("")
            out = blocker / "out"
        else:
            out = ro / "out"
        status = cli.main(["evaluate", "--baselines", "PD", "--tp", "6", "--seeds", "1",
                           "--duration", "100", "--out", str(out)])
    finally:
        ro.chmod(0o700)
    assert status == 2
    assert "cannot write the output folder" in capsys.readouterr().err


def test_sigterm_stops_the_worker_processes():
    """A SIGTERM to a command (its handler raises KeyboardInterrupt) cancels the pending
    tasks and terminates the workers -- also when they inherited that handler, which used
    to let them catch the signal as a task's exception and live on."""
    import multiprocessing as mp
    import os
    import signal
    import threading
    import time

    from gyro_env.agents._pool import map_tasks
    from gyro_env.cli import _sigterm_as_interrupt
    before = {p.pid for p in mp.active_children()}
    previous = _sigterm_as_interrupt()
    try:
        threading.Timer(2.0, os.kill, (os.getpid(), signal.SIGTERM)).start()
        t0 = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            map_tasks(time.sleep, [(30,)] * 4, workers=2)
        assert time.perf_counter() - t0 < 10                 # not after the 30 s tasks
    finally:
        signal.signal(signal.SIGTERM, previous)
    time.sleep(0.5)
    left = [p for p in mp.active_children() if p.pid not in before and p.is_alive()]
    assert not left


# ---------------------------------------------------------------- transactional reset

def _snapshot(env):
    eng = env.unwrapped.engine
    return (eng._state.copy(), eng._k.copy(), eng._sea.copy(), eng._seed.copy(),
            eng.pvec.copy(), eng.pre.copy(), eng.amp.copy(),
            copy.deepcopy(env.unwrapped.np_random.bit_generator.state))


@pytest.mark.parametrize("bad", [{"submergence_m": 45.0}, {"tp": 1.0}, {"wave_seed": -1},
                                 {"hs": "2"}])
def test_a_refused_reset_leaves_the_env_exactly_as_it_was(bad):
    env = MonopileCMGEnv()
    env.reset(seed=5, options=FIXED)
    for _ in range(30):
        env.step(np.array([0.1]))
    before = _snapshot(env)
    info_before = env.unwrapped.engine.info(0)
    with pytest.raises((ValueError, TypeError)):
        env.reset(options={**FIXED, **bad})
    after = _snapshot(env)
    for a, b in zip(before[:-1], after[:-1]):
        np.testing.assert_array_equal(a, b)
    assert before[-1] == after[-1]                            # the generator too
    info_after = env.unwrapped.engine.info(0)
    assert info_after.keys() == info_before.keys()
    for k, v in info_before.items():                          # arrays (the preview) too
        np.testing.assert_array_equal(info_after[k], v, err_msg=k)
    # and the episode goes on as if nothing had happened
    ref = MonopileCMGEnv()
    ref.reset(seed=5, options=FIXED)
    for _ in range(30):
        ref.step(np.array([0.1]))
    np.testing.assert_array_equal(env.step(np.array([0.1]))[0], ref.step(np.array([0.1]))[0])


def test_a_refused_vector_reset_changes_no_sub_env():
    venv = MonopileCMGVectorEnv(3)
    venv.reset(seed=0, options=FIXED)
    venv.step(np.zeros(3))
    state = venv.engine.state.copy()
    with pytest.raises(ValueError):
        venv.reset(options={**FIXED, "submergence_m": [10.0, 20.0, 45.0]})
    np.testing.assert_array_equal(venv.engine.state, state)


def test_step_after_the_end_is_refused_until_reset():
    env = MonopileCMGEnv(episode_s=1.0)
    env.reset(seed=0, options=FIXED)
    for _ in range(10):
        *_, truncated, _ = env.step(np.zeros(1))
    assert truncated
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(1))
    env.reset(seed=0, options=FIXED)
    env.step(np.zeros(1))                                     # fine again


def test_worker_pools_survive_threads_in_the_caller(tmp_path):
    """evaluate loads the agents (torch's OpenMP threads start) before its workers run the
    engine's parallel kernel (64 episodes per controller): workers forked from such a
    process hung in their first parallel region; they come from a fork server now."""
    import subprocess
    import sys
    pytest.importorskip("torch")
    cmd = [sys.executable, "-m", "gyro_env.cli", "evaluate", "--agent", "ppo_thesis_cmg",
           "--baselines", "locked,PD", "--tp", "5", "6", "7", "8", "--seeds", "16",
           "--duration", "100", "--workers", "2", "--out", str(tmp_path / "e")]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=150)   # ~20 s; hung before
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "e" / "summary.json").exists()


@pytest.mark.parametrize("control_dt", [0.05, 0.2])
def test_an_evaluation_at_another_control_step_runs_its_whole_duration(control_dt):
    """The harnesses counted steps as duration / 0.1 s: at a 0.05 s control step the
    episode silently ended half-way (and at 0.2 s ran twice as long)."""
    from gyro_env.agents.studies.evaluation import Case, ControllerSpec, run_controller
    r = run_controller(ControllerSpec("pd", "PD"), [Case(2.0, 7.0, 1 << 30)], 60.0,
                       {"control_dt": control_dt})
    assert r["cases"][0]["length_steps"] == round(60.0 / control_dt)


def test_without_end_stops_the_gimbal_is_never_at_one():
    """info's at_end_stop used the observation's finite scale (60 deg) where the stops are
    infinite: the power and end-stop statistics then dropped every step beyond 60 deg."""
    import math as _m
    env = MonopileCMGEnv(end_stop_deg=_m.inf, episode_s=30.0)
    env.reset(seed=0, options=FIXED)
    beyond = 0
    for _ in range(100):
        _, _, _, _, info = env.step(np.array([1.0]))
        beyond += abs(info["gimbal_angle_deg"]) > 61.0
        assert info["at_end_stop"] is False
    assert beyond > 10                                 # it did travel past 60 deg
    stopped = MonopileCMGEnv(episode_s=30.0)
    stopped.reset(seed=0, options=FIXED)
    for _ in range(100):
        _, _, _, _, info = stopped.step(np.array([1.0]))
    assert info["at_end_stop"] is True                 # with stops it is
