"""The realistic wave sensors: radar and buoys up-wave, the deterministic wave
prediction of the preview (:mod:`gyro_env.sea.prediction`), what the 2-D and 3-D envs
observe and report with them, and the bad inputs. Each test says which bug would break it."""

from __future__ import annotations

import math
import pickle

import gymnasium as gym
import numpy as np
import pytest

from gyro_env.envs.monopile import MonopileCMGEnv
from gyro_env.params import InputTypeError
from gyro_env.envs.vector import MonopileCMGVectorEnv
from gyro_env.sea.prediction import (WavePredictor, skill)
from gyro_env.sea.propagation import predictable_zone
from gyro_env.sea.sensors import (BuoyConfig, RadarConfig)

FIXED = {"hs": 2.0, "tp": 8.0, "wave_seed": 7, "submergence_m": 15.0}
PREVIEW = (1.0, 2.0, 4.0)
SEA = dict(hs=2.0, tp=8.0, depth_m=40.0)


def run(env, n, actions=None):
    obs, infos = [], []
    for k in range(n):
        a = np.zeros(1) if actions is None else actions[k]
        o, _, te, tr, info = env.step(a)
        obs.append(o)
        infos.append(info)
    return np.array(obs), infos


def vector_matches_single_envs(env_id, kind, *, n, seed, n_steps):
    """``env_id``'s vector env and ``n`` single envs on seeds ``seed, seed + 1, ...`` with
    the sensor ``kind``, 30 s episodes, random actions: observations bit for bit, rewards
    and stated stds equal, through the autoreset at step 300; returns the single envs."""
    kw = dict(wave_sensor=kind, wave_preview_s=PREVIEW, episode_s=30.0)
    venv = gym.make_vec(env_id, num_envs=n, **kw)
    envs = [gym.make(env_id, **kw) for _ in range(n)]
    obs, info = venv.reset(seed=seed)
    assert np.array_equal(obs, np.stack([e.reset(seed=seed + i)[0]
                                         for i, e in enumerate(envs)]))
    rng = np.random.default_rng(0)
    for k in range(n_steps):
        a = rng.uniform(-1.0, 1.0, (n, 1)).astype(np.float32)
        obs, r, te, tr, info = venv.step(a)
        for i, e in enumerate(envs):
            if k == 300:
                oi, ii = e.reset()
            else:
                oi, ri, tei, tri, ii = e.step(a[i])
                assert r[i] == ri
                assert np.array_equal(info["preview_std_m"][i], ii["preview_std_m"])
            assert obs[i].tobytes() == oi.tobytes(), (k, i)
    return envs


# ------------------------------------------------------------------------- the exact sensor

def test_perfect_sensor_is_the_exact_preview_and_the_radar_touches_only_the_preview():
    """``True`` and ``"perfect"`` are the same exact preview, bit for bit (a routing of
    ``True`` through the predictor, or any change to the compiled preview, breaks it); its
    entries are the synthesized sea ``tau`` later (correlation 1) and ``info`` reports them
    with a zero std. A radar env on the same seed with the same actions differs in the
    preview entries only (a sensor that wrote outside them, or disturbed the physics,
    breaks the last assertion). (That the perfect path is bit-identical to the code before
    the sensors was checked once against the previous commit, single and vector envs.)"""
    rng = np.random.default_rng(1)
    acts = rng.uniform(-1, 1, (400, 1))
    envs = {k: MonopileCMGEnv(wave_sensor=k, wave_preview_s=PREVIEW)
            for k in (True, "perfect", "radar")}
    out = {}
    for k, e in envs.items():
        o0, info0 = e.reset(seed=0, options=FIXED)
        obs, infos = run(e, 400, acts)
        out[k] = (np.vstack([o0, obs]), [info0] + infos)
    assert out[True][0].tobytes() == out["perfect"][0].tobytes()
    obs, infos = out[True]
    ahead = obs[:, 11:14]
    eta = np.array([i["surface_elevation_m"] for i in infos])
    for h, tau in enumerate(PREVIEW):
        n = int(round(tau / 0.1))
        np.testing.assert_allclose(ahead[:-n, h], eta[n:], atol=1e-5)
        assert np.corrcoef(ahead[200:-n, h], eta[200 + n:])[0, 1] > 0.999999
    for o, i in zip(obs, infos):
        assert np.array_equal(o[11:14], i["preview_elevation_m"].astype(np.float32))
        assert np.all(i["preview_std_m"] == 0.0)
    radar = out["radar"][0]
    assert np.array_equal(np.delete(radar, [11, 12, 13], axis=1),
                          np.delete(obs, [11, 12, 13], axis=1))
    assert not np.array_equal(radar[:, 11:14], obs[:, 11:14])


# ------------------------------------------------------------------------- the radar in the env

def test_radar_info_reports_what_went_into_the_observation_and_its_std():
    """``preview_elevation_m`` is exactly the observation's preview entries (a report of the
    truth or of another horizon breaks it), ``preview_std_m`` the stated std (positive,
    below the sea's Hs/4 inside the zone, times the build-up ramp), ``surface_elevation_m``
    the true elevation now (entry 9); the predictions track the truth (correlation > 0.8
    at 1-4 s: a predictor with the propagation's sign wrong is uncorrelated)."""
    env = MonopileCMGEnv(wave_sensor="radar", wave_preview_s=PREVIEW, episode_s=400.0)
    o, info = env.reset(seed=0, options=FIXED)
    assert info["preview_std_m"].shape == (3,)
    assert np.all(info["preview_std_m"] < 0.1 * 2.0 / 4.0)    # times the ramp at 1-4 s
    obs, infos = run(env, 3000)
    eta = np.array([i["surface_elevation_m"] for i in infos])
    np.testing.assert_array_equal(obs[:, 9], eta.astype(np.float32))
    for o, i in zip(obs, infos):
        assert np.array_equal(o[11:14], i["preview_elevation_m"].astype(np.float32))
    std = np.array([i["preview_std_m"] for i in infos])
    assert np.all(std[300:] > 0.05)
    assert np.all(std[300:] < 2.0 / 4.0)
    for h, tau in enumerate(PREVIEW):
        n = int(round(tau / 0.1))
        c = np.corrcoef(obs[300:-n, 11 + h], eta[300 + n:])[0, 1]
        assert c > 0.8, (tau, c)


def test_gymnasium_checks_the_radar_env():
    """Gymnasium's env checker on the radar env (a reset whose readings did not follow the
    seed, or an observation outside its space's dtype, fails it)."""
    from gymnasium.utils.env_checker import check_env
    check_env(MonopileCMGEnv(wave_sensor="radar", wave_preview_s=(2.0, 8.0)),
              skip_render_check=True)


@pytest.mark.parametrize("kind", ["radar", "buoy"])
def test_vector_env_matches_single_envs_bit_for_bit_with_the_sensor(kind):
    """The vector env and single envs on the same seeds give the same observations bit for
    bit with a radar or buoys, through an autoreset (a sensor whose noise was drawn from a
    shared generator, or whose frames followed the vector's step count instead of the
    episode's, breaks it); and a pickled env continues identically."""
    envs = vector_matches_single_envs("MonopileCMG-v1", kind, n=3, seed=21, n_steps=320)
    env = envs[0].unwrapped
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(20):
        assert env.step(np.array([0.1]))[0].tobytes() == clone.step(np.array([0.1]))[0].tobytes()


def test_a_horizon_beyond_anything_the_radar_saw_relaxes_to_the_mean():
    """A radar that sees 50-150 m and a 60 s preview: no wave it saw can reach the pile
    60 s on (150 m at the slowest group velocity of the band, 2.4 m/s, is 63 s; the
    fastest, 9.5 m/s, 16 s), so the 60 s preview is the statistical mean -- near zero --
    with the sea's own std Hs/4 as its stated error, while the 2 s preview is informed.
    (A predictor that extrapolated beyond its data, or stated a small error there, breaks
    it.) The same through :class:`WavePredictor` at 600 s for the default radar."""
    cfg = RadarConfig(r_min_m=50.0, r_max_m=150.0, n_scans=10)
    env = MonopileCMGEnv(wave_sensor="radar", wave_sensor_config=cfg,
                         wave_preview_s=(2.0, 60.0), episode_s=200.0)
    env.reset(seed=0, options=FIXED)
    obs, infos = run(env, 1500)
    std = np.array([i["preview_std_m"] for i in infos])[300:]
    prev = obs[300:, 11:13]
    assert np.all(std[:, 1] > 0.97 * 0.5) and np.all(std[:, 1] <= 0.5 + 1e-9)
    assert np.all(std[:, 0] < 0.8 * 0.5)
    assert np.std(prev[:, 1]) < 0.25 * np.std(prev[:, 0])
    zone = predictable_zone(cfg, **SEA)
    assert zone["any"][1] < 70.0
    sol = WavePredictor(RadarConfig(), depth_m=40.0, preview_s=(600.0,), step_s=0.1).solve(2.0, 8.0)
    assert sol.std[0, 0] == pytest.approx(0.5, rel=1e-3)
    assert np.linalg.norm(sol.weights, axis=2).max() < 0.02     # a prediction std < 1 cm


# ------------------------------------------------------------------------- skill and the stated std

def test_radar_skill_at_short_horizon_its_decay_and_its_stated_std():
    """The default radar at Tp 8 s (long-crested): correlation > 0.85 at 2 s (the published
    0.8-0.9 of a ship's radar), falling beyond the zone (120 s < 60 s < 2 s; a predictor
    that ignored dispersion or the group velocity's limit would not fall, or not be high);
    the stated std within 25 % of the empirical RMS error at every horizon (a stated std
    that left out the noise, the coherent error or the sub-step's age breaks it). With
    the errors off the propagation alone gives > 0.97 at 2 s."""
    taus = (2.0, 16.0, 60.0, 120.0, 240.0)
    r = skill(RadarConfig(), preview_s=taus, seeds=range(4), duration_s=450.0, **SEA)
    c = r["correlation"]
    assert c[0] > 0.85 and c[0] > c[2] > c[3] > c[4]
    for tau, e, s in zip(taus, r["rms_error_m"], r["stated_std_m"]):
        assert abs(e / s - 1.0) < 0.25, (tau, e, s)
    clean = skill(RadarConfig(noise_std=0.05, coherent_std=0.0), preview_s=(2.0,),
                  seeds=range(2), duration_s=300.0, **SEA)
    assert clean["correlation"][0] > 0.97


def test_buoy_skill_and_stated_std():
    """Buoys at 100/200/300 m: informed inside their zone (correlation > 0.8 at 4 s and
    16 s), the stated std within 25 % of the RMS error at every horizon (a buoy predictor
    with the buoys' distances mis-signed breaks both)."""
    taus = (4.0, 16.0, 40.0)
    r = skill(BuoyConfig(), preview_s=taus, seeds=range(3), duration_s=450.0, **SEA)
    assert r["correlation"][0] > 0.8 and r["correlation"][1] > 0.8
    for tau, e, s in zip(taus, r["rms_error_m"], r["stated_std_m"]):
        assert abs(e / s - 1.0) < 0.25, (tau, e, s)


def test_same_seed_same_readings():
    """The measurement errors come from the episode's wave seed: two envs on the same
    seed observe the same, another seed differs (errors drawn from a global generator
    break the first)."""
    a, b = (MonopileCMGEnv(wave_sensor="radar", wave_preview_s=(4.0,)) for _ in range(2))
    a.reset(seed=3, options=FIXED)
    b.reset(seed=3, options=FIXED)
    oa, _ = run(a, 60)
    ob, _ = run(b, 60)
    assert oa.tobytes() == ob.tobytes()
    b.reset(seed=3, options={**FIXED, "wave_seed": 8})
    oc, _ = run(b, 60)
    assert not np.array_equal(oa[:, 11], oc[:, 11])


# ------------------------------------------------------------------------- bad input

BAD = [
    ("unknown kind", dict(wave_sensor="lidar"), InputTypeError, "wave_sensor must be True or False, or one of"),
    ("kind as int", dict(wave_sensor=1), TypeError, "wave_sensor must be True or False"),
    ("negative range", dict(wave_sensor="radar", wave_sensor_config=dict(r_min_m=-10.0)), ValueError, "r_min_m must be"),
    ("inverted range", dict(wave_sensor="radar", wave_sensor_config=dict(r_min_m=500.0, r_max_m=200.0)), ValueError, "r_max_m must exceed r_min_m"),
    ("zero scan period", dict(wave_sensor="radar", wave_sensor_config=dict(scan_period_s=0.0)), ValueError, "scan_period_s must be"),
    ("negative scan period", dict(wave_sensor="radar", wave_sensor_config=dict(scan_period_s=-1.5)), ValueError, "scan_period_s must be"),
    ("scan period off the control step", dict(wave_sensor="radar", wave_sensor_config=dict(scan_period_s=1.55)), ValueError, "scan_period_s=1.55 must be a multiple"),
    ("NaN noise", dict(wave_sensor="radar", wave_sensor_config=dict(noise_std=math.nan)), ValueError, "noise_std must be"),
    ("inf coherent error", dict(wave_sensor="radar", wave_sensor_config=dict(coherent_std=math.inf)), ValueError, "coherent_std must be"),
    ("bool noise", dict(wave_sensor="radar", wave_sensor_config=dict(noise_std=True)), InputTypeError, "noise_std must be a number"),
    ("float scan count", dict(wave_sensor="radar", wave_sensor_config=dict(n_scans=20.0)), InputTypeError, "n_scans must be an integer"),
    ("unknown field", dict(wave_sensor="radar", wave_sensor_config=dict(range_m=5.0)), ValueError, "unknown RadarConfig fields"),
    ("buoy distance inf", dict(wave_sensor="buoy", wave_sensor_config=dict(distances_m=(100.0, math.inf))), ValueError, r"distances_m\[1\] must be"),
    ("buoy distance NaN", dict(wave_sensor="buoy", wave_sensor_config=dict(distances_m=[math.nan])), ValueError, r"distances_m\[0\] must be"),
    ("buoy distance negative", dict(wave_sensor="buoy", wave_sensor_config=dict(distances_m=[-50.0])), ValueError, r"distances_m\[0\] must be"),
    ("no buoy", dict(wave_sensor="buoy", wave_sensor_config=dict(distances_m=[])), ValueError, "distances_m must hold at least one"),
    ("buoy sample period 0", dict(wave_sensor="buoy", wave_sensor_config=dict(sample_period_s=0.0)), ValueError, "sample_period_s must be"),
    ("config of the wrong kind", dict(wave_sensor="radar", wave_sensor_config=BuoyConfig()), TypeError, "wave_sensor_config must be a RadarConfig"),
    ("config for the exact sensor", dict(wave_sensor=True, wave_sensor_config=RadarConfig()), ValueError, "wave_sensor_config is for"),
]


@pytest.mark.parametrize("case, kw, exc, match", BAD, ids=[b[0] for b in BAD])
def test_bad_sensor_inputs_name_the_parameter(case, kw, exc, match):
    """Each bad sensor input is refused with the parameter named, by both env forms (a
    check that let NaN or a reversed range through, or named no field, breaks it)."""
    with pytest.raises(exc, match=match):
        MonopileCMGEnv(wave_preview_s=(2.0,), **kw)
    with pytest.raises(exc, match=match):
        MonopileCMGVectorEnv(2, wave_preview_s=(2.0,), **kw)


# ------------------------------------------------------------------------- the 3-D env's sensors

FIXED3D = {**FIXED, "tp": 7.0, "wave_seed": 11}


def run3d(kind, options, n, preview=PREVIEW, seed=3, **kw):
    """``n`` steps of MonopileCMG3D-v0 with the gimbals held (zero torque): the previews
    that went into the observation, the true elevation now and the stated stds."""
    env = gym.make("MonopileCMG3D-v0", wave_sensor=kind, wave_preview_s=preview, **kw)
    env.reset(seed=seed, options=options)
    obs, infos = run(env, n, np.zeros((n, env.action_space.shape[0]), np.float32))
    prev = np.array([i["preview_elevation_m"] for i in infos])
    np.testing.assert_array_equal(obs[:, -len(preview):], prev.astype(np.float32))
    return (prev, np.array([i["surface_elevation_m"] for i in infos]),
            np.array([i["preview_std_m"] for i in infos]))


@pytest.mark.parametrize("kind", ["radar", "buoy"])
def test_3d_sensor_in_head_seas_is_the_2d_sensor(kind):
    """In a long-crested sea from heading 0 the 3-D env's radar or buoys read what the 2-D
    env's do, bit for bit: the same predictions, stds and elevation on the same seed (a 3-D
    sensor fed the wrong train, its errors drawn from another stream, or the predictions
    not written into the 3-D observation's preview entries, breaks it; the latter also
    the observation check inside ``run3d``)."""
    p3, e3, s3 = run3d(kind, {**FIXED3D, "heading_deg": 0.0, "spreading_s": None}, 400)
    env = gym.make("MonopileCMG-v1", wave_sensor=kind, wave_preview_s=PREVIEW)
    env.reset(seed=3, options=FIXED3D)
    _, infos = run(env, 400)
    assert np.array_equal(p3, np.array([i["preview_elevation_m"] for i in infos]))
    assert np.array_equal(s3, np.array([i["preview_std_m"] for i in infos]))
    assert np.array_equal(e3, np.array([i["surface_elevation_m"] for i in infos]))
    assert np.std(p3[:, 0]) > 0.2 and np.all(s3[100:] > 0.0)


def test_3d_sensor_looks_up_wave_along_the_heading():
    """A short-crested sea (s = 8) from heading 0 and the same sea turned to 90 deg: the
    radar turns with the waves, so its readings and predictions are the same to rounding
    (a radar fixed along x sees another sea and breaks it; one looking down-wave is caught
    by the head-seas test above)."""
    a = run3d("radar", {**FIXED3D, "heading_deg": 0.0, "spreading_s": 8.0}, 300)
    b = run3d("radar", {**FIXED3D, "heading_deg": 90.0, "spreading_s": 8.0}, 300)
    np.testing.assert_allclose(b[0], a[0], atol=1e-9)
    np.testing.assert_allclose(b[2], a[2], atol=1e-12)
    assert np.std(a[0][:, 0]) > 0.1


def test_3d_radar_skill_falls_with_spreading_and_states_its_error():
    """The 3-D env's radar on one seed, 300 s, Tp 7 s, heading 20 deg, 4 s ahead:
    correlation > 0.85 long-crested, lower by 0.1 at s = 8 and by 0.25 at s = 2 (waves
    from other directions cross the radar's line obliquely; seen 0.88 / 0.66 / 0.46), and
    at every spreading the stated std within 15 % of the RMS error against the elevation
    that came (seen 1-3 %). A prior that ignored the spreading would state too small an
    error in the short-crested seas; a sensor that measured the components as if they all
    came from the heading (a long-crested copy of the sea) predicts better than its prior
    states (seen 0.77 / 0.72, RMS 0.81-0.86 of the stated) and breaks both bounds."""
    corr = {}
    for s in (None, 8.0, 2.0):
        prev, eta, std = run3d("radar", {**FIXED3D, "heading_deg": 20.0, "spreading_s": s},
                               3000, preview=(4.0,))
        a, b = prev[300:-40, 0], eta[340:]
        corr[s] = np.corrcoef(a, b)[0, 1]
        rms = np.sqrt(np.mean((a - b) ** 2))
        stated = np.sqrt(np.mean(std[300:-40, 0] ** 2))
        assert abs(rms / stated - 1.0) < 0.15, (s, rms, stated)
    assert corr[None] > 0.85 and corr[8.0] < corr[None] - 0.1, corr
    assert corr[2.0] < corr[8.0] and corr[2.0] < corr[None] - 0.25, corr


@pytest.mark.parametrize("kind", ["radar", "buoy"])
def test_3d_vector_env_matches_single_envs_with_the_sensor(kind):
    """The 3-D vector env and single envs on the same seeds (each drawing its own heading
    in short-crested seas) give the same observations and stated stds bit for bit, through
    an autoreset (a sensor row shared between episodes, or the predictor of another
    episode's spreading, breaks it)."""
    vector_matches_single_envs("MonopileCMG3D-v0", kind, n=2, seed=5, n_steps=310)


def test_3d_sensor_bad_inputs_and_the_mpc_guard():
    """The 3-D env takes the 2-D env's sensor checks (an unknown kind, a configuration of
    the wrong kind, a reversed range: each named); the predictions' transfer, which the 2-D
    MPC's forecast uses, refuses a short-crested prior instead of silently treating it as
    long-crested."""
    with pytest.raises(ValueError, match="wave_sensor must be"):
        gym.make("MonopileCMG3D-v0", wave_sensor="lidar")
    with pytest.raises(TypeError, match="wave_sensor_config must be a RadarConfig"):
        gym.make("MonopileCMG3D-v0", wave_sensor="radar", wave_sensor_config=BuoyConfig(),
                 wave_preview_s=(2.0,))
    with pytest.raises(ValueError, match="r_max_m must exceed"):
        gym.make("MonopileCMG3D-v0", wave_sensor="radar", wave_preview_s=(2.0,),
                 wave_sensor_config={"r_min_m": 300.0, "r_max_m": 200.0})
    sol = WavePredictor(RadarConfig(), depth_m=40.0, preview_s=(4.0,), step_s=0.1,
                        spreading_s=8.0).solve(2.0, 7.0)
    with pytest.raises(NotImplementedError, match="long-crested"):
        sol.transfer(np.array([0.5, 1.0]), 0)


def test_spreading_average_table_matches_the_quadrature():
    """The spreading's average ``<e^{i k dx cos b}>`` interpolated from its table equals
    the quadrature at every separation and frequency to 1e-6, for dx of both signs and
    s from 1 to 30 (a wrong table offset, a missing conjugate for dx < 0 or a coarse step
    breaks it)."""
    from gyro_env.sea.waves import wave_number
    from gyro_env.sea.propagation import _phase_factors, _phase_factors_direct
    k = wave_number(np.linspace(0.3, 6.0, 200) * 2 * np.pi / 5.0, 40.0)
    dx = np.linspace(-700.0, 700.0, 41)
    for s in (1.0, 2.5, 8.0, 30.0):
        np.testing.assert_allclose(_phase_factors(k, dx, s), _phase_factors_direct(k, dx, s),
                                   rtol=0, atol=1e-6)


# ------------------------------------------------------------------------- the MPC with the radar

def test_preview_mpc_with_the_radar_lies_between_none_and_the_exact_preview():
    """The preview MPC conditions its load forecast on the radar's predictions with their
    errors: on one case (Hs 2 m, Tp 6.5 s, 300 s, a 1-4 s preview) its MPM wire angle lies
    between the blind MPC's and the exact-preview MPC's (seen: 0.84 exact, 0.89 radar,
    1.00 blind, x the PD). An MPC handed the truth would equal the exact one; a forecast
    that ignored the predictions would equal the blind one."""
    from gyro_env.agents.studies.fair_benchmark import AGENT_PREVIEW_S
    from gyro_env.agents.episodes import rollout
    from gyro_env.agents.baselines.mpc import TUNED, PreviewMPC
    from gyro_env.seeds import VALIDATION_SEED_BASE
    opts = {"hs": 2.0, "tp": 6.5, "wave_seed": VALIDATION_SEED_BASE + 1, "submergence_m": 15.0}
    mpm = {}
    for name, kw in (("blind", {}), ("exact", dict(wave_sensor=True)),
                     ("radar", dict(wave_sensor="radar"))):
        if kw:
            kw["wave_preview_s"] = list(AGENT_PREVIEW_S)
        venv = MonopileCMGVectorEnv(1, episode_s=300.0, **kw)
        mpc = PreviewMPC(venv, **TUNED["mpc"])
        mpm[name] = rollout(venv, mpc, seed=0, options=opts)[0].mpm("wire_angle_deg")
        if name == "radar":
            assert mpc.predictor is not None and len(mpc._forecasts) > 1   # per sub-step
    assert mpm["exact"] * 1.02 < mpm["radar"] < mpm["blind"] * 0.97, mpm
