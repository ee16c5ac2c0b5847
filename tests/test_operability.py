"""Operability at a site: the climates, the forecast factor, weather windows, the CMG's power
and the command (``monopile-cmg operability``)."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from gyro_env import cli
from gyro_env.agents.studies import cmg_power, operability as op
from gyro_env.sea.climate import (NORTH_SEA, NORTHERN_NORTH_SEA, SyntheticSeries, site, synthetic_series)
from gyro_env.sea.scatter import (Scatter, read_scatter_csv)

REPO = Path(__file__).resolve().parents[1]
COMMITTED = REPO / "docs" / "results" / "operability" / "results.json"


def status_of(argv) -> int:
    try:
        return cli.main(argv)
    except SystemExit as e:                # argparse
        return e.code


# ---------------------------------------------------------------- the shipped climate

@pytest.fixture(scope="module")
def north_sea():
    return site("north-sea")


def test_north_sea_table_reproduces_its_joint_model(north_sea):
    """The discretized table against the model it comes from, computed independently: the
    Hs marginal is the 3-parameter Weibull's probability per bin (scipy), the mean and the
    exceedances its own; the Tp marginal against a Monte Carlo sample of the model."""
    s = north_sea
    assert s.p.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(s.p >= 0)
    w = stats.weibull_min(1.2550, loc=0.5026, scale=1.9536)
    e = s.hs_edges
    per_bin = np.diff(w.cdf(e))
    per_bin[-1] += w.sf(e[-1])                      # the tail is in the last bin
    np.testing.assert_allclose(s.hs_marginal, per_bin, atol=1e-9)
    assert s.mean_hs() == pytest.approx(w.mean(), abs=0.002)
    assert s.prob_hs_above(2.0) == pytest.approx(w.sf(2.0), abs=1e-9)
    # the numbers the docstring states
    assert w.mean() == pytest.approx(2.32, abs=0.005)
    assert w.sf(2.0) == pytest.approx(0.49, abs=0.005)
    assert w.cdf(1.5) == pytest.approx(0.35, abs=0.005)
    assert w.cdf(2.5) == pytest.approx(0.64, abs=0.005)
    assert math.exp(NORTH_SEA.ln_tp_mean(1.0)) == pytest.approx(7.1, abs=0.05)
    assert math.exp(NORTH_SEA.ln_tp_mean(2.5)) == pytest.approx(8.5, abs=0.05)
    # Tp marginal: a sample of the model (Hs from the Weibull, ln Tp normal given Hs)
    rng = np.random.default_rng(1)
    hs = w.rvs(size=400_000, random_state=rng)
    tp = np.exp(rng.normal(NORTH_SEA.ln_tp_mean(hs), NORTH_SEA.ln_tp_std(hs)))
    te = s.tp_edges.copy()
    te[0], te[-1] = 0.0, np.inf                     # the tails are in the outer bins
    mc = np.histogram(tp, te)[0] / tp.size
    np.testing.assert_allclose(s.tp_marginal, mc, atol=0.003)
    # and the joint table cell by cell
    he = s.hs_edges.copy()
    he[-1] = np.inf
    joint = np.histogram2d(hs, tp, [he, te])[0] / tp.size
    assert np.max(np.abs(joint - s.p)) < 0.003


def test_northern_north_sea_reproduces_haver_and_nyhus():
    """The lognormal-Weibull site against its published form: the two pieces of the Hs
    density join at Hc = 3.27 m (within 0.1 %: how Haver chose Hc; a slip in any of the four
    Hs parameters opens a gap of percents) and hold all but 4e-4 of the probability; the
    table's Hs marginal is the model's CDF per bin (scipy's lognormal and Weibull, evaluated
    here apart from the model); the median Tp at Hs 2 m is exp(1.59 + 0.42 ln 4) = 8.78 s and
    the variance of ln Tp there 0.005 + 0.09 exp(-0.13 * 2^1.34) = 0.0698 (a model that took
    the variance for a standard deviation, as the issue's set was read once, gives 0.26)."""
    ln = stats.lognorm(math.sqrt(0.376), scale=math.exp(0.836))
    w = stats.weibull_min(1.547, scale=2.82)
    assert ln.pdf(3.27) == pytest.approx(w.pdf(3.27), rel=1e-3)
    z = ln.cdf(3.27) + w.sf(3.27)
    assert z == pytest.approx(1.0, abs=4e-4)
    s = site("northern-north-sea")
    e = s.hs_edges
    cdf = np.where(e <= 3.27, ln.cdf(np.minimum(e, 3.27)),
                   ln.cdf(3.27) + w.cdf(e) - w.cdf(3.27)) / z
    per_bin = np.diff(cdf)
    per_bin[-1] += 1.0 - cdf[-1]
    np.testing.assert_allclose(s.hs_marginal, per_bin, atol=1e-9)
    assert math.exp(NORTHERN_NORTH_SEA.ln_tp_mean(2.0)) == pytest.approx(8.778, abs=0.001)
    assert NORTHERN_NORTH_SEA.ln_tp_std(2.0) ** 2 == pytest.approx(0.0698, abs=1e-4)
    # what the docstring states: a rougher site than the set
    assert s.mean_hs() == pytest.approx(2.68, abs=0.01)
    assert s.prob_hs_below(1.5) == pytest.approx(0.24, abs=0.005)
    assert s.mean_hs() > site("north-sea").mean_hs()


def test_unknown_sites_are_refused_with_the_choices():
    # a typo must not fall through to a file read or a default site
    with pytest.raises(ValueError, match="unknown site 'baltic'.*north-atlantic"):
        site("baltic")
    with pytest.raises(FileNotFoundError, match="no such file"):
        site("nothere.csv")


# ---------------------------------------------------------------- CSV tables

def _write(path: Path, rows) -> Path:
    with path.open("w", newline="") as f:
        csv.writer(f).writerows(rows)
    return path


GOOD = [["# test site, 3-hourly"], ["hs\\tp", "5", "7", "9"],
        ["0.5", "0.10", "0.15", "0.05"], ["1.5", "0.05", "0.30", "0.15"],
        ["2.5", "0.00", "0.10", "0.10"]]


def test_a_csv_table_reads_back_with_its_source(tmp_path):
    s = read_scatter_csv(_write(tmp_path / "mine.csv", GOOD))
    assert s.hs_m == (0.5, 1.5, 2.5) and s.tp_s == (5.0, 7.0, 9.0)
    assert s.p[1, 1] == pytest.approx(0.30)
    assert s.source == "test site, 3-hourly"
    counts = [["hs/tp per 1000", "5", "7"], ["1", "250", "250"], ["2", "400", "100"]]
    c = read_scatter_csv(_write(tmp_path / "counts.csv", counts))
    assert c.p.tolist() == [[0.25, 0.25], [0.4, 0.1]]
    assert site(str(tmp_path / "mine.csv")).p.tolist() == s.p.tolist()


@pytest.mark.parametrize("edit, match", [
    (lambda r: r[2].__setitem__(2, "-0.15"), "negative probability -0.15 at Hs 0.5, Tp 7"),
    (lambda r: r[2].__setitem__(2, "0.25"), "must sum to 1.*sum to 1.1"),
    (lambda r: r[1].__setitem__(2, "4"), "bin centres must be increasing; 4 follows 5"),
    (lambda r: r[3].__setitem__(0, "0.5"), "duplicated bin centre 0.5"),
    (lambda r: r[3].__setitem__(2, ""), "line 4, column 3: missing cell"),
    (lambda r: r[3].pop(), "line 4: 2 cells for 3 Tp columns"),
    (lambda r: r[3].__setitem__(1, "abc"), "not a number: 'abc'"),
    (lambda r: r[1].__setitem__(0, "height"), "first cell must be 'hs\\\\tp'"),
])
def test_bad_csv_tables_are_refused_naming_the_problem(tmp_path, edit, match):
    rows = [list(r) for r in GOOD]
    edit(rows)
    with pytest.raises(ValueError, match=match):
        read_scatter_csv(_write(tmp_path / "bad.csv", rows))


def test_a_scatter_checks_its_shape_and_numbers():
    with pytest.raises(ValueError, match="one row per Hs bin"):
        Scatter("x", (1.0, 2.0), (5.0,), ((1.0,),))
    with pytest.raises(ValueError, match=r"probability\[0\]\[0\] must be a number in \[0"):
        Scatter("x", (1.0, 2.0), (5.0,), ((-0.5,), (1.5,)))


# ---------------------------------------------------------------- the persistence model

def test_synthetic_series_has_the_tables_distribution_and_its_stated_autocorrelation(north_sea):
    """A Gaussian-copula AR(1): the normal scores of Hs have autocorrelation exp(-3 k / T)
    at lag k states (T the e-folding time, h); Hs has the table's marginal exactly and
    (Hs bin, Tp bin) the table's joint distribution."""
    s = north_sea
    T = 48.0
    ser = synthetic_series(s, 400_000, persistence_h=T, seed=3)
    marg = np.bincount(ser.hs_bin, minlength=len(s.hs_m)) / ser.hs_bin.size
    np.testing.assert_allclose(marg, s.hs_marginal, atol=0.006)
    joint = np.zeros_like(s.p)
    np.add.at(joint, (ser.hs_bin, ser.tp_bin), 1.0)
    joint /= ser.hs_bin.size
    assert np.max(np.abs(joint - s.p)) < 0.006
    # normal scores from the table's marginal CDF (piecewise linear within bins)
    cdf = np.r_[0.0, np.cumsum(s.hs_marginal)]
    z = stats.norm.ppf(np.clip(np.interp(ser.hs_m, s.hs_edges, cdf), 1e-12, 1 - 1e-12))
    z = (z - z.mean()) / z.std()
    for k in (1, 4, 16):
        r = float(np.mean(z[:-k] * z[k:]))
        assert r == pytest.approx(math.exp(-3.0 * k / T), abs=0.02), k
    # shorter persistence, faster decorrelation
    short = synthetic_series(s, 100_000, persistence_h=6.0, seed=3)
    zs = stats.norm.ppf(np.clip(np.interp(short.hs_m, s.hs_edges, cdf), 1e-12, 1 - 1e-12))
    assert np.corrcoef(zs[:-4], zs[4:])[0, 1] == pytest.approx(math.exp(-2.0), abs=0.03)


# ---------------------------------------------------------------- the forecast factor

def test_alpha_rows_columns_and_limits():
    assert op.alpha(2.0, 6.0) == pytest.approx(0.76)          # T_POP <= 12 h, Hs 2 m
    assert op.alpha(3.0, 30.0) == pytest.approx(0.5 * (0.71 + 0.73))
    assert op.alpha(0.4, 6.0) == pytest.approx(0.65)           # below 1 m: the 1 m value
    assert op.alpha(12.0, 72.0) == pytest.approx(0.72)         # >= 6 m: the last column
    assert op.alpha(6.0, 12.0) == op.alpha(9.0, 12.0) == pytest.approx(0.80)
    with pytest.raises(ValueError, match=r"duration_h \(T_POP\) must be a number in \(0"):
        op.alpha(2.0, 0.0)
    with pytest.raises(ValueError, match="not a weather-restricted operation"):
        op.alpha(2.0, 80.0)


def test_alpha_is_applied_exactly_once():
    """One Tp column, one Hs bin from 0 to 2 m (uniform within): the share workable is the
    forecast limit over 2 m -- alpha(Hs_w) Hs_w, not alpha applied to the result again."""
    s = Scatter("one", (0.5, 1.5), (8.0,), ((0.5,), (0.5,)))
    assert s.hs_edges.tolist() == [0.0, 1.0, 2.0]
    curve = op.WorkableCurve("c", (6.0, 10.0), (1.6, 1.6))
    a = 0.65 + 0.6 * (0.76 - 0.65)                             # alpha(1.6 m), T_POP <= 12 h
    r = op.operability(s, curve, 6.0)
    assert r["limit_hs_m"][0] == pytest.approx(a * 1.6)
    assert r["operability"] == pytest.approx(a * 1.6 / 2.0)
    twice = op.alpha(a * 1.6, 6.0) * a * 1.6 / 2.0
    assert abs(r["operability"] - twice) > 0.02                # so the test can tell


def test_periods_outside_the_curve_are_never_extrapolated_silently():
    s = Scatter("two", (0.5, 1.5), (5.0, 9.0), ((0.2, 0.3), (0.2, 0.3)))
    curve = op.WorkableCurve("c", (4.0, 6.0), (2.0, 2.0))
    with pytest.raises(ValueError, match=r"60 % of the site's sea states have Tp outside .* 4-6 s"):
        op.operability(s, curve, 6.0)
    un = op.operability(s, curve, 6.0, beyond="unworkable")
    near = op.operability(s, curve, 6.0, beyond="nearest")
    assert un["outside_share"] == near["outside_share"] == pytest.approx(0.6)
    assert un["operability"] == pytest.approx(0.4 * 0.76)      # limit 1.52 m of a 0-2 m bin
    assert near["operability"] == pytest.approx(0.76)
    with pytest.raises(ValueError, match="beyond must be one of"):
        op.operability(s, curve, 6.0, beyond="linear")


def test_the_workable_hs_interval_carries_into_operability(north_sea):
    curve = op.WorkableCurve("c", (4.0, 10.0, 16.0), (2.0, 1.5, 1.2), (0.3, 0.2, 0.1), 8)
    lo, hi = curve.ci()
    assert np.all(lo < np.array(curve.hs_m)) and np.all(hi > np.array(curve.hs_m))
    half = stats.t.ppf(0.975, 7) * 0.3 / math.sqrt(8)
    assert hi[0] - 2.0 == pytest.approx(half)
    o = [op.operability(north_sea, curve, 6.0, beyond="unworkable", hs=h)["operability"]
         for h in (lo, None, hi)]
    assert o[0] < o[1] < o[2]


# ---------------------------------------------------------------- weather windows

def _series(ok: np.ndarray) -> SyntheticSeries:
    """States of Hs 1 m (workable under a 1.5 m limit) or 3 m, all in Tp column 0."""
    ok = np.asarray(ok, bool)
    return SyntheticSeries(np.where(ok, 1.0, 3.0), np.zeros(ok.size, int),
                           np.zeros(ok.size, int), 48.0)


def test_campaign_days_and_waiting_are_exact_on_known_sequences():
    calm = _series(np.ones(10_000))
    c = op.campaign(calm, [1.5], 5.0, 10, starts=50, day_rate_usd=100.0)
    assert c["operation_states"] == 2
    assert c["waiting_days"] == 0.0
    assert c["campaign_days"] == pytest.approx((9 * 6 + 5) / 24)    # 9 full windows + the last
    assert c["cost_usd"] == pytest.approx(100.0 * (9 * 6 + 5) / 24)
    # a window of two workable states every 8 states: each pile waits for the next one
    pattern = np.tile([1, 1, 0, 0, 0, 0, 0, 0], 5000)
    c = op.campaign(_series(pattern), [1.5], 6.0, 20, starts=200)
    assert c["window_share"] == pytest.approx(1 / 8, abs=1e-3)
    per = c["campaign_days"] - (19 * 24 + 6) / 24       # the first wait (its start varies)
    assert 0 <= per <= 21 / 24 + 1e-9
    assert c["waiting_days"] * 20 == pytest.approx(19 * 18 / 24 + per, abs=1e-9)
    never = op.campaign(_series(np.zeros(1000)), [1.5], 6.0, 3, starts=10)
    assert never["campaign_days"] is None and never["unfinished"] == 10


def test_persistence_lengthens_calm_spells(north_sea):
    """At the same operability, a persistent sea has longer calm spells: a long operation
    waits less for its window than in a sea of independent states."""
    lim = np.full(len(north_sea.tp_s), 1.5)
    slow = synthetic_series(north_sea, 200_000, persistence_h=48.0, seed=1)
    fast = synthetic_series(north_sea, 200_000, persistence_h=0.5, seed=1)
    a = op.campaign(slow, lim, 12.0, 20, starts=100)
    b = op.campaign(fast, lim, 12.0, 20, starts=100)
    assert a["workable_share"] == pytest.approx(b["workable_share"], abs=0.01)
    assert a["window_share"] > 2 * b["window_share"]
    assert a["waiting_days"] < b["waiting_days"]


# ---------------------------------------------------------------- power

def test_gimbal_power_is_the_gyroscopic_holding_torque_times_the_rate():
    """At a constant gimbal rate (the drive at its limit) the drive holds the gyroscopic
    reaction: torque H_s sin(phi) theta' - (I_xy - I_z) theta'^2 sin cos, power that times
    the rate; it brakes (P < 0) when the reaction drives the gimbal."""
    n, dt = 50, 0.1
    phi = np.pi / 2 + 0.3 * dt * np.arange(n + 1)
    phidot = np.full(n + 1, 0.3)
    thetadot = np.full(n + 1, -0.01)
    hs, ixy, iz = 3.86e6, 1e4, 1.8e4
    tau, p = cmg_power.gimbal_power_series(phi, phidot, thetadot, dt, ixy, iz, hs)
    ph = 0.5 * (phi[1:] + phi[:-1])
    want = hs * np.sin(ph) * -0.01 - (ixy - iz) * 1e-4 * np.sin(ph) * np.cos(ph)
    np.testing.assert_allclose(tau, want)
    np.testing.assert_allclose(p, want * 0.3)
    assert np.all(p < 0)


def test_drive_power_in_a_sea_state():
    """Locked: no drive power. Passive: the drive only ever holds the rate limit against the
    gyroscopic reaction -- it brakes, never does work. The power never exceeds the peak
    torque times the rate limit."""
    from gyro_env.agents.studies.evaluation import BASELINES
    rows = {s.label: cmg_power.drive_power(s, [(1.0, 7.0)], duration_s=200.0)[0]
            for s in BASELINES[:3]}
    assert rows["locked"]["peak_kW"] == 0.0
    assert rows["passive"]["rms_kW"] > 1.0
    assert rows["passive"]["mean_positive_kW"] < 1e-3 * rows["passive"]["rms_kW"]
    for r in rows.values():
        assert r["peak_kW"] <= 0.3 * r["peak_torque_kNm"] * 1.001 + 1e-9
        assert r["mean_abs_moment_kNm"] <= 1157.8 * 1.001


def test_spin_motor_model_scales_as_stated():
    p = cmg_power.SystemParams()
    ring, w = cmg_power.ring_of(p, 1.0, "same_ring")
    a = cmg_power.spin_power(ring, w)
    b = cmg_power.spin_power(ring, 2 * w)
    assert a["energy_kWh"] * 3.6e6 == pytest.approx(0.5 * ring["iz_kgm2"] * w ** 2)
    assert a["rim_speed_m_s"] == pytest.approx(314.16, abs=0.1)
    assert a["spin_up_kW"] == pytest.approx(a["energy_kWh"])        # 1 h spin-up
    assert b["windage_kW"] / a["windage_kW"] == pytest.approx(2 ** 2.8, rel=0.05)
    assert b["rim_stress_MPa"] == pytest.approx(4 * a["rim_stress_MPa"])
    thin = cmg_power.spin_power(ring, w, model=cmg_power.SpinLossModel(air_density=0.012))
    assert thin["windage_kW"] < 0.03 * a["windage_kW"]               # a partial vacuum
    loaded = cmg_power.spin_power(ring, w, mean_abs_moment_Nm=1e6)
    assert loaded["bearing_kW"] > a["bearing_kW"]
    s = cmg_power.size_power(None, 3.0, 500.0)
    assert s["scaled_ring"]["mass_t"] == pytest.approx(ring["mass_kg"] * 1e-3 * 3 ** 0.6)
    assert s["same_ring"]["rpm"] == pytest.approx(6000.0)


# ---------------------------------------------------------------- computed orderings

def test_locked_is_worse_than_the_pd_and_the_bound_at_least_as_good():
    """A small computed case (Tp 7 s, one held-out seed, 300-s records): the locked CMG's
    workable Hs < the PD's <= the clairvoyant bound's."""
    from gyro_env.agents.studies.evaluation import BASELINES
    from gyro_env.agents.studies.workability import WorkabilityTask, solve_task
    kw = dict(tps=(7.0,), n_seeds=1, duration_s=300.0)
    locked = solve_task(WorkabilityTask(BASELINES[0], **kw))["hs_limit_mean"][0]
    pd = solve_task(WorkabilityTask(BASELINES[2], **kw))
    h_pd = pd["hs_limit_mean"][0]
    b = op.solve_bound_task(WorkabilityTask(BASELINES[2], **kw), pd["hs_limit_per_seed"])
    assert locked < 0.8 * h_pd
    assert b["hs_limit_mean"][0] >= h_pd - 0.01
    assert b["evaluations"] <= 6


def test_bound_root_search_on_a_known_response():
    """The search itself, on a response with a known root (MPM ~ Hs^1.3, limit at 2.2 m)."""
    from gyro_env.agents.studies.evaluation import BASELINES
    from gyro_env.agents.studies.workability import WorkabilityTask
    task = WorkabilityTask(BASELINES[2], (8.0,))
    f = lambda h: (h / 2.2) ** 1.3 - 1.0                              # noqa: E731
    h, n, flag = op.bound_root(task, 8.0, 0, 1.0, excess=f)
    assert h == pytest.approx(2.2, abs=0.02) and flag == "" and n <= 5
    h, n, flag = op.bound_root(task, 8.0, 0, 1.0, excess=lambda h: -0.5)
    assert flag == "high" and h == pytest.approx(8.0)
    h, n, flag = op.bound_root(task, 8.0, 0, 1.0, excess=lambda h: 3.0)
    assert flag == "low" and h == pytest.approx(0.05)
    h, n, flag = op.bound_root(task, 8.0, 0, 1.0, excess=lambda h: 0.01 + 0 * h, max_evals=3)
    assert flag == "unresolved"


# ---------------------------------------------------------------- the committed report

@pytest.fixture(scope="module")
def committed():
    if not COMMITTED.exists():
        pytest.skip("no committed operability report (docs/results/operability)")
    return json.loads(COMMITTED.read_text())


def _recompute(doc: dict, c: dict) -> float:
    """Operability from the tables in results.json alone, implemented here again: the
    workable Hs linear in Tp at the scatter's Tp centres (outside the computed range as
    ``doc["beyond"]`` says), alpha linear in Hs between the table's columns, Hs uniform
    within bins whose edges lie half-way between centres."""
    sc = doc["scatter"]
    hs, tp, p = np.array(sc["hs_m"]), np.array(sc["tp_s"]), np.array(sc["probability"])
    ct = np.array([float(t) for t in c["workable_hs_m"]])
    ch = np.array(list(c["workable_hs_m"].values()))
    hw = np.interp(tp, ct, ch)
    out = (tp < ct[0] - 1e-9) | (tp > ct[-1] + 1e-9)
    assert doc["beyond"] in ("unworkable", "nearest")
    if doc["beyond"] == "unworkable":
        hw[out] = 0.0
    a = np.interp(hw, doc["alpha"]["hs_columns_m"], doc["alpha"]["row"])
    limit = a * hw
    mid = 0.5 * (hs[1:] + hs[:-1])
    edges = np.r_[max(0.0, hs[0] - (mid[0] - hs[0])), mid, hs[-1] + (hs[-1] - mid[-1])]
    share = np.clip((limit[None, :] - edges[:-1, None]) / np.diff(edges)[:, None], 0, 1)
    return float(np.sum(p * share))


def test_committed_operability_recomputes_from_its_own_tables(committed):
    p = np.array(committed["scatter"]["probability"])
    assert p.shape == (len(committed["scatter"]["hs_m"]), len(committed["scatter"]["tp_s"]))
    assert p.sum() == pytest.approx(1.0, abs=1e-9)
    assert committed["site"]["name"] == "north-sea"
    for name, c in committed["controllers"].items():
        assert _recompute(committed, c) == pytest.approx(c["operability"], abs=1e-9), name
        lo, hi = c["operability_ci"]
        assert lo <= c["operability"] <= hi, name
        assert c["n_seeds"] >= 6, name
    # the forecast limits in the file are alpha x Hs_w, once
    c = committed["controllers"]["PD"]
    for t, h in c["workable_hs_m"].items():
        a = np.interp(h, committed["alpha"]["hs_columns_m"], committed["alpha"]["row"])
        assert c["forecast_limit_hs_m"][t] == pytest.approx(a * h)


def test_committed_ordering_locked_pd_wave_sensor_bound(committed):
    """locked < PD <= the MPC's student (a wave sensor) <= the clairvoyant bound, on the
    thesis CMG, in operability; per Tp, the bound at least the PD's and the student's (within
    0.05 m: a root search's tolerance and seed noise), and the student at least the PD's
    within the seas it was trained in (Tp <= 12 s: beyond, it falls behind the PD)."""
    cs = committed["controllers"]
    locked, pd = cs["locked"], cs["PD"]
    student, bound = cs["mpc_student_thesis_cmg"], cs["bound"]
    assert locked["operability"] < pd["operability"] <= student["operability"]
    assert student["operability"] <= bound["operability"]
    assert cs["PD scheduled"]["workable_hs_m"] == pd["workable_hs_m"]   # tuned at 15 m
    for t, h in bound["workable_hs_m"].items():
        assert h >= max(student["workable_hs_m"][t], pd["workable_hs_m"][t]) - 0.05, t
        if float(t) <= 12.0:
            assert student["workable_hs_m"][t] >= pd["workable_hs_m"][t] - 0.05, t
    # more spin momentum, more operability, fewer days
    sizes = [cs["PD"], cs["PD (2x)"], cs["PD (3x)"]]
    assert sizes[0]["operability"] < sizes[1]["operability"] < sizes[2]["operability"]
    assert sizes[0]["campaign_days"] > sizes[1]["campaign_days"] > sizes[2]["campaign_days"]


# ---------------------------------------------------------------- the command

@pytest.mark.parametrize("argv, match", [
    (["--site", "baltic"], "unknown site 'baltic'"),
    (["--site", "missing.csv"], "no such file"),
    (["--site", "bad.csv"], "negative probability"),
    (["--duration-h", "0"], r"must be in \(0, 720\] hours"),
    (["--persistence-h", "1e20"], r"must be in \(0, 8760\] hours"),
    (["--day-rate", "1e308"], r"must be in \[0, 1e\+09\] USD"),
    (["--piles", "100000000"], "must be an integer in"),
    (["--duration-h", "100"], "not a weather-restricted operation"),
    (["--seeds", "1"], "at least 2"),
    (["--tps", "8", "6"], "increasing and unique"),
    (["--controllers", "PD,foo"], "unknown controller 'foo'"),
    (["--beyond", "linear"], "invalid choice"),
    (["--tps", "0.5", "6"], "steeper seas break|tp"),
    (["--bound-tps", "6"], "needs --bound"),
])
def test_the_command_refuses_bad_arguments_and_writes_nothing(argv, match, tmp_path,
                                                              monkeypatch, capsys):
    import re
    monkeypatch.chdir(tmp_path)
    rows = [list(r) for r in GOOD]
    rows[2][2] = "-0.15"
    _write(tmp_path / "bad.csv", rows)
    before = set(tmp_path.rglob("*"))
    assert status_of(["operability", *argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert re.search(match, err), err
    assert "Traceback" not in err
    assert set(tmp_path.rglob("*")) == before                     # nothing written


def test_operability_from_an_earlier_runs_results(tmp_path, capsys):
    """--from-results weighs the committed run's curves again without simulating: for the
    same site and operation it reproduces every controller's operability, interval and
    campaign days exactly (a curve rebuilt from the wrong column, or the seeds' spread
    lost, breaks it); for the rougher northern North Sea every controller's operability
    falls and the ordering stays; re-weighing that file again names the first simulation
    (a chain that dropped the per-seed curves or the provenance breaks it); a root-search flag beside it, or a file that is not an
    operability results.json, is refused in one line and nothing is written."""
    from gyro_env.scripts import operability as script
    committed = json.loads(COMMITTED.read_text())
    doc = script.main(["--from-results", str(COMMITTED), "--piles", "100",
                       "--out", str(tmp_path / "same")])
    for name, c in committed["controllers"].items():
        r = doc["controllers"][name]
        for k in ("operability", "operability_ci", "campaign_days", "campaign_days_ci",
                  "waiting_days"):
            assert r[k] == pytest.approx(c[k], rel=1e-12, abs=1e-12), (name, k)
        for t, ci in c["workable_hs_ci_m"].items():
            assert r["workable_hs_ci_m"][t] == pytest.approx(ci, rel=1e-12), (name, t)
        assert r.get("power") == c.get("power"), name
    assert doc["from_results"]["file"] == str(COMMITTED)
    rough = script.main(["--from-results", str(COMMITTED), "--site", "northern-north-sea",
                         "--out", str(tmp_path / "nns")])
    for name, c in committed["controllers"].items():
        assert rough["controllers"][name]["operability"] < c["operability"], name
    ops = {n: rough["controllers"][n]["operability"] for n in ("locked", "PD", "bound")}
    assert ops["locked"] < ops["PD"] < ops["bound"]
    # a re-weighted file re-weighs again, back to the first site, and still names the
    # simulation that made the curves (not the re-weighting in between)
    again = script.main(["--from-results", str(tmp_path / "nns" / "results.json"),
                         "--piles", "100", "--out", str(tmp_path / "again")])
    first = (committed.get("from_results") or {}).get("command") or committed["command"]
    assert again["from_results"]["command"] == first
    assert again["from_results"]["added"] == (committed.get("from_results") or {}).get(
        "added", [])
    for name, c in committed["controllers"].items():
        assert again["controllers"][name]["operability"] == pytest.approx(
            c["operability"], rel=1e-12), name
    capsys.readouterr()
    assert status_of(["operability", "--from-results", str(COMMITTED), "--seeds", "8",
                      "--out", str(tmp_path / "x")]) == 2
    assert "leave out --seeds" in capsys.readouterr().err
    assert status_of(["operability", "--from-results", str(COMMITTED), "--cache",
                      str(tmp_path / "c.json"), "--out", str(tmp_path / "x")]) == 2
    assert "serves only controllers it adds" in capsys.readouterr().err
    assert status_of(["operability", "--from-results", str(COMMITTED), "--controllers", "",
                      "--out", str(tmp_path / "x")]) == 2     # given, but names nothing
    assert "nothing to run" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"raw": {}}))
    assert status_of(["operability", "--from-results", str(bad), "--out",
                      str(tmp_path / "y")]) == 2
    assert "not an operability results.json" in capsys.readouterr().err
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_the_command_is_registered():
    assert "operability" in cli.COMMANDS
    assert cli.COMMANDS["operability"][0] == "gyro_env.scripts.operability"


def test_the_command_end_to_end_on_a_users_table(tmp_path):
    """A small run on a CSV site: the files, results.json's schema, its operability
    recomputed from its own tables, the share of the site outside the computed periods."""
    rows = [["# a made-up site"], ["hs\\tp", "5", "7", "9", "12"],
            ["0.5", "0.10", "0.15", "0.05", "0.05"], ["1.5", "0.05", "0.20", "0.10", "0.05"],
            ["2.5", "0.00", "0.10", "0.10", "0.05"]]
    csv_path = _write(tmp_path / "site.csv", rows)
    out = tmp_path / "out"
    assert status_of(["operability", "--site", str(csv_path), "--tps", "5", "9",
                      "--seeds", "2", "--duration", "150", "--controllers", "locked,PD",
                      "--duration-h", "8", "--piles", "5", "--years", "5", "--starts", "20",
                      "--workers", "1", "--out", str(out)]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"report.md", "results.json", "scatter.png"} <= names
    doc = json.loads((out / "results.json").read_text())
    assert set(doc) >= {"site", "alpha", "scatter", "controllers"}
    assert doc["scatter"]["tp_s"] == [5.0, 7.0, 9.0, 12.0]
    assert np.array(doc["scatter"]["probability"]).shape == (3, 4)
    assert doc["site"]["tp_outside_computed_range"] == pytest.approx(0.15)
    assert doc["alpha"]["row"] == list(op.alpha_row(8.0))
    for name in ("locked", "PD"):
        c = doc["controllers"][name]
        assert set(c) >= {"workable_hs_m", "operability", "waiting_days", "campaign_days"}
        assert list(c["workable_hs_m"]) == ["5", "9"]
        assert _recompute(doc, c) == pytest.approx(c["operability"], abs=1e-12)
        assert c["outside_share"] == pytest.approx(0.15)
    assert "Command: `" in (out / "report.md").read_text()
    # a controller added to that run: only its root search runs, at the file's settings
    # (periods, seeds, record); the file's rows are carried unchanged; a name the file
    # already has is refused
    more = tmp_path / "more"
    assert status_of(["operability", "--from-results", str(out / "results.json"),
                      "--site", str(csv_path), "--duration-h", "8", "--piles", "5",
                      "--years", "5", "--starts", "20", "--controllers", "passive",
                      "--workers", "1", "--out", str(more)]) == 0
    doc2 = json.loads((more / "results.json").read_text())
    assert set(doc2["controllers"]) == {"locked", "PD", "passive"}
    for name in ("locked", "PD"):
        assert doc2["controllers"][name]["operability"] == doc["controllers"][name]["operability"]
        assert doc2["controllers"][name].get("power") == doc["controllers"][name].get("power")
    p = doc2["controllers"]["passive"]
    assert list(p["workable_hs_m"]) == ["5", "9"] and len(p["hs_limit_per_seed"][0]) == 2
    assert "power" in p and doc2["tasks_computed"] == 2           # root search + power
    assert doc2["from_results"]["added"][0]["labels"] == ["passive"]
    assert "Root searches in this run only for passive" in (more / "report.md").read_text()
    assert status_of(["operability", "--from-results", str(more / "results.json"),
                      "--controllers", "PD", "--out", str(tmp_path / "clash")]) == 2
    assert not (tmp_path / "clash").exists()
