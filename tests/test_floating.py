"""The pile installed from a floating vessel (gyro_env.physics.floating, the moving supports
of gyro_env.physics.dynamics, MonopileCMGFloating-v0).

What each test would catch:
* zero motion is the jack-up: a support entry written where it should not be, a changed
  order of arithmetic in the gradient, the vessel's observation entries put in the wrong
  place (the wave sensor's and the preview's shifted);
* the support rows between the step's ends, through a lowering and in the PD shadows: an
  interpolation at the wrong stage times, a resubmergence that loses the supports, shadows
  on another sea; the parallel kernel against the serial one;
* a steady uniform translation of both supports moves the pile by exactly that: a support
  offset applied with the wrong sign or in one of the wire's or the gripper's terms only;
* the crane tip's amplitude in a regular wave is |RAO_tip| a: a wrong lever (the cross
  product's order), a channel out of order, the amplitude or the ramp missing;
* the vessel's heave in a long wave follows the elevation at its reference point: the phase
  moved from the reference point to the pile with the wrong sign (or not at all);
* the energy balance with prescribed support motion: the potential's and the gradient's
  support terms disagreeing, the stage times of the support rows off by half a step;
* the compensating gripper: a servo that does not hold the contact point, a stroke past its
  end, a rate past its limit;
* bad input refused by name.
"""

from __future__ import annotations

import dataclasses
import math

import gymnasium as gym
import numpy as np
import pytest

import gyro_env  # noqa: F401  (registers the ids)
from gyro_env.engine.config import EngineConfig, EpisodeSpec
from gyro_env.engine.engine import Engine
from gyro_env.envs.monopile import MonopileCMGEnv
from gyro_env.envs.vector import MonopileCMGVectorEnv
from gyro_env.params import SystemParams
from gyro_env.physics import dynamics as dyn
from gyro_env.physics.floating import (CHANNELS, FloatingSetup, point_transfer,
                                       support_motion, support_power)
from gyro_env.physics.vessel import load_vessel
from gyro_env.sea.waves import regular_wave

OPTIONS = {"hs": 2.0, "tp": 8.0, "wave_seed": 11, "submergence_m": 15.0}
MRU = slice(9, 14)


def _episode(env, n, seed=0, options=OPTIONS):
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed, options=options)
    out = [(obs, 0.0, info)]
    for _ in range(n):
        obs, r, term, trunc, info = env.step(rng.uniform(-0.2, 0.2, 1))
        out.append((obs, r, info))
        if term or trunc:
            break
    return out


@pytest.mark.parametrize("kwargs", [{}, {"wave_sensor": True, "wave_preview_s": (2.0, 4.0)},
                                    {"lowering_speed_m_s": 0.2, "lowering_to_m": 17.0,
                                     "reward_baseline": "pd"}])
def test_a_vessel_that_does_not_move_is_the_jackup_bit_for_bit(kwargs):
    still = _episode(MonopileCMGEnv(vessel={"motion_scale": 0.0}, **kwargs), 300)
    fixed = _episode(MonopileCMGEnv(**kwargs), 300)
    assert len(still) == len(fixed) == 301
    for (o1, r1, i1), (o0, r0, i0) in zip(still, fixed):
        assert np.array_equal(np.delete(o1, np.r_[MRU]), o0)
        assert not o1[MRU].any()
        assert r1 == r0
        for key, value in i0.items():
            assert np.array_equal(i1[key], value), key


def test_the_floating_id_is_registered_with_a_vector_form_equal_to_single_envs():
    env = gym.make("MonopileCMGFloating-v0")
    assert env.unwrapped.cfg.vessel == FloatingSetup()
    assert env.unwrapped.obs_names[MRU] == ("vessel_gripper_x", "vessel_gripper_z",
                                            "vessel_gripper_xdot", "vessel_gripper_zdot",
                                            "gripper_stroke")
    vec = MonopileCMGVectorEnv(num_envs=3, vessel={"wave_direction_deg": 90.0})
    obs_v, _ = vec.reset(seed=[1, 2, 3], options=OPTIONS)
    singles = [MonopileCMGEnv(vessel={"wave_direction_deg": 90.0}) for _ in range(3)]
    obs_s = [e.reset(seed=s, options=OPTIONS)[0] for e, s in zip(singles, (1, 2, 3))]
    rng = np.random.default_rng(0)
    for _ in range(60):
        a = rng.uniform(-0.3, 0.3, (3, 1)).astype(np.float32)
        obs_v, r_v, *_ = vec.step(a)
        obs_s = [e.step(a[j])[0] for j, e in enumerate(singles)]
    assert np.array_equal(obs_v, np.stack(obs_s))
    assert np.abs(obs_v[:, MRU]).max() > 0.01          # the vessel moves (beam seas)


def test_the_floating_env_passes_gymnasiums_checker():
    from gymnasium.utils.env_checker import check_env
    check_env(MonopileCMGEnv(vessel={"gripper": "compensated"}), skip_render_check=True)


@pytest.mark.parametrize("water", [False, True])
def test_moving_both_supports_by_a_steady_translation_moves_the_pile_by_it(water):
    params = SystemParams(water=water)
    plant = dyn.make_plant(params, submergence_m=15.0 if water else None, mode="locked")
    shift = np.array([0.7, 0.0]) if water else np.array([0.7, -1.3])   # sea level stays
    sup = np.tile([shift[0], shift[1], shift[0], shift[1]], (3, 1))
    s0 = dyn.equilibrium_state(plant, theta_deg=0.8, x_m=0.2)
    s1 = s0.copy()
    s1[:2] += shift
    p0, p1 = plant.vector.copy(), plant.vector.copy()
    work = np.empty((5, 8))
    loads = (2e5, -1e5, 3e6)                        # held loads: the motion is not trivial
    for _ in range(600):
        dyn.rk4_into(s0, p0, *loads, 0.0, 0.05, work, s0)
        dyn.rk4_into(s1, p1, *loads, 0.0, 0.05, work, s1, sup=sup)
    assert abs(s0[2] - math.radians(0.8)) > 1e-3     # it moved
    assert np.allclose(s1[:2] - shift, s0[:2], rtol=0, atol=1e-9)
    assert np.allclose(s1[2:], s0[2:], rtol=0, atol=1e-12)
    assert np.allclose(dyn.outputs(s1, p1), dyn.outputs(s0, p0), rtol=1e-9, atol=1e-6)


def _regular_engine(setup, period_s, height_m=2.0, steps=800):
    cfg = EngineConfig(vessel=setup, n_components=1, ramp_s=20.0, wire_limit_rad=math.inf,
                       cmg=dyn.CMGConfig(mode="locked"))
    eng = Engine(cfg, 1)
    train = regular_wave(height_m, period_s, ramp_s=20.0)
    spec = EpisodeSpec(0.0, period_s, 0, 15.0)
    eng.load(0, spec, eng.prepare(spec, train=train))
    rows = []
    for _ in range(steps):
        eng.step(np.zeros(1))
        info = eng.info(0)
        rows.append([info["time_s"], info["crane_tip_x_m"], info["crane_tip_z_m"],
                     info["vessel_heave_m"], info["surface_elevation_m"]])
    return np.asarray(rows), train


def _amplitude(t, y, omega):
    basis = np.column_stack([np.cos(omega * t), np.sin(omega * t)])
    c, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return float(np.hypot(*c))


@pytest.mark.parametrize("direction, period", [(180.0, 9.0), (90.0, 12.0), (135.0, 7.0)])
def test_in_a_regular_wave_the_crane_tip_moves_by_its_rao_times_the_amplitude(direction,
                                                                               period):
    setup = FloatingSetup(wave_direction_deg=direction)
    rows, train = _regular_engine(setup, period)
    late = rows[:, 0] > 30.0                          # after the ramp
    t = rows[late, 0]
    w = train.omega[0]
    table = load_vessel("box230")
    rao = table.rao_at(w, direction)                  # the six motions at the reference point
    xp, yp = setup.pile_position_m
    h = SystemParams().crane_height_m
    # the tip: xi + theta x r by hand, projected on the waves' direction
    beta = math.radians(direction)
    ux = rao[0] + rao[4] * h - rao[5] * yp
    uy = rao[1] + rao[5] * xp - rao[3] * h
    uz = rao[2] + rao[3] * yp - rao[4] * xp
    a = train.amplitude[0]
    assert _amplitude(t, rows[late, 1], w) == pytest.approx(
        abs(ux * math.cos(beta) + uy * math.sin(beta)) * a, rel=1e-6)
    assert _amplitude(t, rows[late, 2], w) == pytest.approx(abs(uz) * a, rel=1e-6)
    assert np.allclose(point_transfer(rao, (xp, yp, h)), [ux, uy, uz])


def test_in_a_long_wave_the_vessel_heaves_with_the_elevation_at_its_reference_point():
    setup = FloatingSetup(wave_direction_deg=180.0, pile_position_m=(-100.0, 0.0))
    rows, train = _regular_engine(setup, 30.0, steps=1200)
    late = rows[:, 0] > 40.0
    t = rows[late, 0]
    # head seas: the waves travel towards -x of the vessel, so its reference point,
    # 100 m forward of the pile, is 100 m up-wave: the elevation there at X = -100 m
    eta_ref = train.elevation(t, x=-100.0)
    heave = load_vessel("box230").rao_at(train.omega[0], 180.0)[2]
    assert abs(heave) == pytest.approx(1.0, abs=0.05)
    want = np.abs(heave) * train.elevation(t + np.angle(np.conj(heave)) / train.omega[0],
                                           x=-100.0)
    assert np.max(np.abs(rows[late, 3] - want)) < 1e-3 * np.ptp(eta_ref)
    # a wrong sign of the phase shift puts it 2 k 100 m out of phase: far off
    assert np.max(np.abs(rows[late, 3] - train.elevation(t, x=100.0))) > 0.3 * np.ptp(eta_ref)


def test_support_motion_matches_the_running_synthesis():
    env = MonopileCMGEnv(vessel={"wave_direction_deg": 120.0})
    out = _episode(env, 400)
    train = env.engine.trains[0]
    t = np.array([i["time_s"] for _, _, i in out])
    ref = support_motion(env.cfg.vessel, env.cfg.params, train, t)
    got = np.array([[i["crane_tip_x_m"], i["crane_tip_z_m"]] for _, _, i in out])
    assert np.max(np.abs(got - ref[:, :2])) < 1e-9 * np.ptp(ref[:, :2])
    assert CHANNELS[:2] == ("crane_tip_x", "crane_tip_z")


def test_the_supports_work_is_the_change_of_the_systems_energy():
    """No water, a locked CMG: nothing dissipates; the supports move sinusoidally (each
    with its own amplitude and phase) and the energy changes by their work."""
    params = SystemParams(water=False)
    plant = dyn.make_plant(params, mode="locked")
    p = plant.vector.copy()
    amp = np.array([0.8, 0.08, 0.5, 0.05])   # the wire stays taut (slack is a kink: RK4
    #                                          would converge at first order through it)
    ph = np.array([0.0, 1.0, 2.0, 0.5])
    w = 2 * math.pi / 7.0

    def pos(t):
        return amp * np.sin(w * t + ph)

    def vel(t):
        return amp * w * np.cos(w * t + ph)

    dt, n = 0.01, 4000
    s = dyn.equilibrium_state(plant, theta_deg=0.5)
    work = np.empty((5, 8))
    dyn._place_supports(p, pos(0.0)[None, :], 0)
    e0 = dyn.total_energy(s, p)
    power = [support_power(s, p, vel(0.0))]
    energy = [e0]
    for k in range(n):
        t = k * dt
        sup = np.stack([pos(t), pos(t + dt / 2), pos(t + dt)])
        dyn.rk4_into(s, p, 0.0, 0.0, 0.0, 0.0, dt, work, s, sup=sup)
        power.append(support_power(s, p, vel(t + dt)))
        energy.append(dyn.total_energy(s, p))
    power, energy = np.asarray(power), np.asarray(energy)
    # Simpson's rule over the steps (n even)
    w_in = dt / 3 * (power[0] + power[-1] + 4 * power[1:-1:2].sum() + 2 * power[2:-1:2].sum())
    swing = np.ptp(energy)
    assert swing > 1e3                                 # the supports did put work in
    assert energy[-1] - e0 == pytest.approx(w_in, abs=1e-6 * swing)   # RK4: 8e-8 at 0.01 s
    assert abs(w_in) > 1e-2 * swing                   # a net work that a sign error flips


def test_the_compensating_gripper_holds_the_contact_point_within_its_stroke():
    beam = {"wave_direction_deg": 90.0}
    fixed = _episode(MonopileCMGEnv(vessel=beam), 1200, options={**OPTIONS, "hs": 1.0})
    comp = _episode(MonopileCMGEnv(vessel={**beam, "gripper": "compensated"}), 1200,
                    options={**OPTIONS, "hs": 1.0})
    late = slice(300, None)
    g = np.array([i["vessel_gripper_x_m"] for _, _, i in comp])[late]
    stroke = np.array([i["gripper_stroke_m"] for _, _, i in comp])[late]
    assert np.std(g) > 0.05                            # the vessel moves at the gripper
    assert np.std(g + stroke) < 0.05 * np.std(g)       # the contact point hardly does
    assert not any(i["gripper_stroke_m"] for _, _, i in fixed)
    # a short stroke saturates at its end, and the stroke's speed stays at its limit
    short = _episode(MonopileCMGEnv(vessel={**beam, "gripper": "compensated",
                                            "stroke_m": 0.05, "stroke_rate_m_s": 0.2}),
                     600, options={**OPTIONS, "hs": 1.0})
    s = np.array([i["gripper_stroke_m"] for _, _, i in short])
    assert np.max(np.abs(s)) == pytest.approx(0.05, rel=1e-12)
    assert np.max(np.abs(np.diff(s))) <= 0.2 * 0.1 * (1 + 1e-9)


@pytest.mark.parametrize("vessel, match", [
    ({"wave_direction_deg": math.nan}, "wave_direction_deg"),
    ({"gripper": "magnetic"}, "gripper"),
    ({"stroke_m": -1.0}, "stroke_m"),
    ({"pile_position_m": (1.0,)}, "pile_position_m"),
    ({"motion_scale": math.inf}, "motion_scale"),
    ({"vessel": "no-such-vessel.csv"}, "no-such-vessel"),
    ({"draught": 3.0}, "unknown fields"),
    ("box230", "vessel must be None"),
])
def test_bad_vessel_input_is_refused_by_name(vessel, match):
    with pytest.raises((ValueError, TypeError, FileNotFoundError), match=match):
        MonopileCMGEnv(vessel=vessel)


def test_the_3d_model_refuses_a_vessel_by_name():
    from gyro_env.physics.plant3d import Model3DConfig
    with pytest.raises(ValueError, match="vessel: the floating vessel is in the 2-D model"):
        EngineConfig(model3d=Model3DConfig(), vessel=FloatingSetup())


def test_a_setup_is_a_plain_value():
    a, b = FloatingSetup(), FloatingSetup()
    assert a == b and dataclasses.replace(a, gripper="compensated").compensated
    import pickle
    assert pickle.loads(pickle.dumps(a)) == a


def test_the_observation_carries_the_vessels_motion_where_its_layout_says():
    """The MRU's entries are the vessel's motion at the gripper (info), and the wave
    sensor's entries after them are still the elevation: a misplaced block would show."""
    env = MonopileCMGEnv(vessel={"wave_direction_deg": 90.0}, wave_sensor=True,
                         wave_preview_s=(3.0,))
    layout = env.obs_layout
    for obs, _, info in _episode(env, 300)[100:]:
        assert layout.decode(obs, "vessel_gripper_x") == pytest.approx(
            info["vessel_gripper_x_m"], rel=1e-6, abs=1e-6)
        assert layout.decode(obs, "vessel_gripper_z") == pytest.approx(
            info["vessel_gripper_z_m"], rel=1e-6, abs=1e-6)
        assert layout.decode(obs, "wave_elevation") == pytest.approx(
            info["surface_elevation_m"], rel=1e-6, abs=1e-6)
        assert layout.decode(obs, "wave_preview_3s") == pytest.approx(
            info["preview_elevation_m"][0], rel=1e-6, abs=1e-6)
    # the MRU's rate is the time derivative of its position, also while the sea builds up
    out = _episode(env, 400)
    x = np.array([i["vessel_gripper_x_m"] for _, _, i in out])[20:]
    v = np.array([layout.decode(o, "vessel_gripper_xdot") for o, _, _ in out])[20:]
    assert np.max(np.abs(np.gradient(x, 0.1) - v)[1:-1]) < 0.02 * np.max(np.abs(v))


def test_an_actuated_gripper_follows_its_stroke_command_within_its_limits():
    env = MonopileCMGEnv(vessel={"wave_direction_deg": 90.0, "gripper": "actuated",
                                 "stroke_m": 1.5, "stroke_rate_m_s": 0.5})
    assert env.action_space.shape == (2,)
    env.reset(seed=0, options=OPTIONS)
    strokes = []
    for _ in range(100):                                 # full stroke one way, 10 s
        obs, _, _, _, info = env.step(np.array([0.0, 1.0], np.float32))
        strokes.append(info["gripper_stroke_m"])
    assert strokes[-1] == pytest.approx(1.5, rel=1e-9)   # at its end, not past it
    assert np.max(np.diff(strokes)) <= 0.5 * 0.1 * (1 + 1e-9)   # at most its speed
    assert env.obs_layout.decode(obs, "gripper_stroke") == pytest.approx(1.5, rel=1e-6)
    for _ in range(100):                                 # half a stroke the other way
        info = env.step(np.array([0.0, -0.5], np.float32))[4]
    assert info["gripper_stroke_m"] == pytest.approx(-0.75, abs=1e-6)
    with pytest.raises(ValueError, match="expected 2 action values"):
        env.step(np.zeros(1))
    from gymnasium.utils.env_checker import check_env
    check_env(MonopileCMGEnv(vessel={"gripper": "actuated"}), skip_render_check=True)
    vec = MonopileCMGVectorEnv(num_envs=2, vessel={"gripper": "actuated"})
    vec.reset(seed=0)
    vec.step(np.array([[0.0, 1.0], [0.0, -1.0]], np.float32))
    s = vec.engine.stroke[:2, 0]
    assert s[0] > 0 > s[1]


def test_the_supports_follow_the_vessel_between_steps_through_a_lowering_and_the_shadows():
    """The support rows at the RK4 stage times (not only the step's end) against the direct
    sum; a lowering's resubmergences keep the supports in the plant vector; the PD reward
    baseline's shadow rows carry the same vessel."""
    env = MonopileCMGEnv(vessel={"wave_direction_deg": 90.0}, lowering_speed_m_s=0.5,
                         lowering_to_m=20.0, reward_baseline="pd")
    env.reset(seed=2, options=OPTIONS)
    eng = env.engine
    train = eng.trains[0]
    h = env.cfg.control_dt
    rows = eng.sup.shape[1]
    worst = 0.0
    for k in range(400):
        env.step(np.zeros(1))
        t = (k + np.arange(rows) / (rows - 1)) * h
        want = support_motion(env.cfg.vessel, env.cfg.params, train, t)[:, :4]
        worst = max(worst, np.max(np.abs(eng.sup[0] - want)))
        assert np.array_equal(eng.pvec[0, dyn.P_SUPPORTS:dyn.P_SUPPORTS + 4], eng.sup[0, -1])
        assert np.array_equal(eng.sup[1], eng.sup[0])            # the PD shadow
    assert eng.sub[0] > OPTIONS["submergence_m"] + 1.0             # it was lowered
    assert worst < 1e-5 * np.ptp(want) + 1e-7                     # Hermite between the ends


def test_the_parallel_floating_kernel_equals_the_serial_one():
    kw = dict(vessel={"wave_direction_deg": 120.0, "gripper": "compensated"})
    par = MonopileCMGVectorEnv(num_envs=64, **kw)
    ser = MonopileCMGVectorEnv(num_envs=64, **kw)
    ser.engine.parallel_from = 10 ** 9
    seeds = list(range(64))
    o1, _ = par.reset(seed=seeds, options={"hs": 2.0, "tp": 9.0})
    o2, _ = ser.reset(seed=seeds, options={"hs": 2.0, "tp": 9.0})
    rng = np.random.default_rng(1)
    for _ in range(50):
        a = rng.uniform(-0.2, 0.2, (64, 1)).astype(np.float32)
        o1 = par.step(a)[0]
        o2 = ser.step(a)[0]
    assert np.array_equal(o1, o2)


def test_a_floating_model_needs_a_vessel_and_a_table_setup_compares_by_identity():
    from gyro_env.engine.models import FloatingPlanarPile
    with pytest.raises(ValueError, match="give the vessel"):
        EngineConfig(model_class=FloatingPlanarPile)
    table = load_vessel("box230")
    a, b = FloatingSetup(vessel=table), FloatingSetup(vessel=table)
    assert a == b and hash(a) == hash(b)
    assert a != FloatingSetup(vessel=load_vessel("box230")) != FloatingSetup()


def test_an_agent_trained_afloat_keeps_its_vessel():
    """The physics an agent carries (agent files): a floating agent's env is the floating
    one, with its vessel, not a jack-up of the same lever."""
    from gyro_env.agents.learned.agent_file import PHYSICS_KWARGS
    from gyro_env.agents.learned.saved import _pickled_env_id
    from gyro_env.envs.registration import physics_of
    assert "vessel" in PHYSICS_KWARGS
    assert _pickled_env_id("MonopileCMG-v1", {"vessel": {}}) == "MonopileCMGFloating-v0"
    assert _pickled_env_id("x", {"gravity_lever": "steel_cg"}) == "MonopileCMG-v1"
    assert physics_of("MonopileCMGFloating-v0")["vessel"] == {}


def test_the_benchmark_measures_the_floating_env_against_the_jackup():
    from gyro_env.scripts.benchmark import bench_floating, verdict
    r = bench_floating(n_single=300, n_envs=4)
    assert r["floating_steps_per_s"] > 0 and r["fixed_vector_steps_per_s"] > 0
    assert r["floating_vs_fixed_single"] == pytest.approx(
        r["floating_steps_per_s"] / r["fixed_steps_per_s"])
    assert "target >= 0.8" in verdict("floating_vs_fixed_vector", r["floating_vs_fixed_vector"])
