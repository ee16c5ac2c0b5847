"""The lowering: the winch pays the wire out continuously, the pile follows without the
wire going slack or snapping.

The bugs these catch: an unstretched wire length that jumps (the wire goes slack, then
snatches: tens of MN), a plant swapped for a deeper one without re-expressing the state
about its new reference point (the pile jumps), a speed step that rings the heave mode, and
a lowering target deeper than the model can go (a crash mid-episode)."""

import math

import numpy as np
import pytest

from gyro_env import SystemParams
from gyro_env.agents.baselines.controllers import PDController, ZeroTorque
from gyro_env.agents.episodes import rollout
from gyro_env.physics.lowering import winch_payout, winch_profile
from gyro_env.envs.monopile import MonopileCMGEnv
from gyro_env.params import max_submergence_m
from gyro_env.envs.vector import MonopileCMGVectorEnv

P = SystemParams()
WEIGHT_N = (P.pile_mass_kg + P.cmg_mass_kg) * P.gravity
KB = P.pile_area_m2 * P.water_density * P.gravity


def quasi_static_tension_N(submergence_m):
    return WEIGHT_N - KB * np.asarray(submergence_m)


@pytest.mark.parametrize("speed", [0.2, 1.0])
def test_calm_sea_lowering_never_slackens_and_tracks_the_static_tension(speed):
    env = MonopileCMGEnv(cmg_mode="locked", lowering_speed_m_s=speed, lowering_to_m=25.0,
                         episode_s=200.0)
    env.reset(seed=0, options={"hs": 0.1, "tp": 6.0, "wave_seed": 1, "submergence_m": 5.0})
    eng = env.unwrapped.engine
    ten, sub, rate = [], [], []
    for _ in range(2000):
        *_, term, trunc, info = env.step(np.zeros(1))
        ten.append(info["wire_tension_kN"] * 1e3)
        sub.append(info["submergence_m"])
        rate.append(eng.pvec[0, -1])
        if term or trunc:
            break
    ten, sub, rate = map(np.asarray, (ten, sub, rate))
    ratio = ten / quasi_static_tension_N(sub)
    assert ten.min() > 0.9 * quasi_static_tension_N(25.0)            # never slack
    assert sub[-1] == 25.0 and np.all(np.diff(sub) >= 0)             # got there, monotone
    at_speed = np.isclose(rate, rate.max(), rtol=1e-9, atol=0)
    assert at_speed.sum() > 20                                       # it did cruise
    assert np.max(np.abs(ratio[at_speed] - 1.0)) < 0.05
    assert np.max(np.abs(ratio - 1.0)) < 0.05                       # and on the ramps too
    # the pile followed the wire down: the hook is where the wire puts it
    assert eng.pvec[0, 7] == pytest.approx(
        __import__("gyro_env.params", fromlist=["x"]).wire_length_for(P, 25.0)[0], abs=1e-9)


def test_winch_profile_reaches_speed_with_the_given_acceleration():
    d, v, a = 20.0, 1.0, 0.1
    vc, ta = winch_profile(d, v, a)
    assert vc == v and ta == pytest.approx(math.pi * v / (2 * a))
    t = np.linspace(-1, 60, 6101)
    x = winch_payout(t, np.full_like(t, d), np.full_like(t, vc), np.full_like(t, ta))
    vel = np.gradient(x, t)
    acc = np.gradient(vel, t)
    assert x[0] == 0.0 and x[-1] == d and np.all(np.diff(x) >= -1e-12)
    assert vel.max() == pytest.approx(v, rel=1e-3)
    assert np.abs(acc).max() == pytest.approx(a, rel=2e-2)
    short, ta_s = winch_profile(1.0, 1.0, 0.1)          # too short to reach 1 m/s
    assert short == pytest.approx(math.sqrt(2 * 0.1 * 1.0 / math.pi)) and short < 1.0


def test_lowering_through_waves_completes_for_every_controller():
    """5 -> 30 m in Hs 2 m, every controller on the same waves: finite all the way down."""
    opts = {"hs": 2.0, "tp": 7.0, "wave_seed": 2 ** 30, "submergence_m": 5.0}
    kw = dict(lowering_speed_m_s=0.2, lowering_to_m=30.0, episode_s=160.0)
    controllers = {"locked": (ZeroTorque(), {"cmg_mode": "locked"}),
                   "passive": (ZeroTorque(), {}),
                   "PD": (PDController.thesis(MonopileCMGEnv()), {})}
    try:
        from gyro_env.agents.learned.saved import load_agent
        agent = load_agent("ppo_thesis_cmg")
        controllers["agent"] = (agent, agent.obs_kwargs)
    except ImportError:
        pass
    for name, (ctrl, extra) in controllers.items():
        venv = MonopileCMGVectorEnv(1, **kw, **extra)
        ep = rollout(venv, ctrl, seed=0, options=opts)[0]
        assert not ep.terminated, name
        assert ep.meta["final_submergence_m"] == 30.0, name
        assert np.all(np.isfinite(ep.series["wire_angle_deg"])), name
        assert np.all(np.isfinite(venv.engine.state)), name


def test_max_submergence_is_refused_everywhere_with_the_true_range():
    top = max_submergence_m(P)
    assert top == 40.0
    for kw in ({"lowering_to_m": top + 1}, {"submergence_range": (5.0, top + 1)}):
        with pytest.raises(ValueError, match="40"):
            MonopileCMGEnv(**kw)
    env = MonopileCMGEnv(lowering_to_m=top)            # the limit itself is fine
    env.reset(seed=0, options={"hs": 1.0, "tp": 6.0, "submergence_m": top})
    with pytest.raises(ValueError, match="max_submergence_m"):
        env.reset(options={"hs": 1.0, "tp": 6.0, "submergence_m": top + 0.5})


def test_evaluate_reports_the_lowering_case(tmp_path):
    from gyro_env.scripts import evaluate as ev
    s = ev.main(["--lowering", "0.5", "--lowering-from", "1", "--lowering-to", "20",
                 "--baselines", "locked,PD", "--tp", "6.5", "--seeds", "1", "--workers", "1",
                 "--out", str(tmp_path / "low")])
    assert s["settings"]["env_kwargs"]["lowering_speed_m_s"] == 0.5
    assert s["settings"]["cases"][0]["submergence_m"] == 1.0
    assert s["settings"]["duration_s"] >= 40 + 19 / 0.5
    assert "lowering from 1 m to 20 m" in (tmp_path / "low" / "report.md").read_text()
    assert s["average"]["PD"]["mpm_wire_deg_vs_locked"] < 1.0
