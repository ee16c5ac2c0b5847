"""The jack-up-against-floating study (gyro_env.agents.studies.floating).

Would catch: the vessel not reaching the study's envs (a floating task that is a jack-up),
gains taken against the wrong baseline or with the wrong sign, the surviving share inverted.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from gyro_env.agents.studies.floating import CMGS, INSTALLATIONS, answers, study_tasks
from gyro_env.agents.studies.workability import solve_task


def test_a_floating_task_runs_on_the_vessel():
    tasks = study_tasks(INSTALLATIONS[::3], CMGS[:1], tps=(9.0,), n_seeds=2, duration_s=150.0)
    assert [t[0].label for t in tasks] == ["jack-up", "floating, beam seas"]
    res = [solve_task(dataclasses.replace(t, max_iter=5, tol_m=0.05)) for _, _, t in tasks]
    jack, beam = (r["hs_limit_per_seed"][0] for r in res)
    assert res[1]["task"]["vessel"] == {"wave_direction_deg": 90.0}
    assert jack != beam                         # the vessel's motion changes the answer


def _rows(values):
    """Rows with three seeds each, spread about the given means (the same spread in
    every configuration, so paired differences are exact)."""
    rows = []
    for inst in INSTALLATIONS:
        for cmg, _, _ in CMGS:
            hs, op = values[(inst.label, cmg)]
            rows.append({"installation": inst.label, "cmg": cmg, "mean_hs_m": hs,
                         "mean_hs_per_seed_m": [hs - 0.1, hs, hs + 0.1],
                         "operability": op,
                         "operability_per_seed": [op - 0.01, op, op + 0.01]})
    return rows


def test_the_answers_are_gains_against_the_same_installation_locked():
    v = {}
    for inst in INSTALLATIONS:
        for cmg, _, _ in CMGS:
            v[(inst.label, cmg)] = (1.0, 0.5)
    v[("jack-up", "PD 1x")] = (1.4, 0.6)                       # +0.4 on the jack-up
    v[("floating, beam seas", "locked")] = (0.8, 0.4)
    v[("floating, beam seas", "PD 1x")] = (0.9, 0.45)          # +0.1: a quarter survives
    v[("floating, beam seas, compensated gripper", "locked")] = (1.1, 0.55)
    v[("floating, beam seas, compensated gripper", "PD 1x")] = (1.3, 0.6)
    a = answers(_rows(v))["beam"]
    assert a["cmg_gain_jackup_m"]["mean"] == pytest.approx(0.4)
    assert a["cmg_gain_jackup_m"]["ci"] == pytest.approx([0.4, 0.4])   # paired: no spread
    assert a["cmg_gain_floating_m"]["mean"] == pytest.approx(0.1)
    assert a["cmg_share_surviving"] == pytest.approx(0.25)
    assert a["cmg_share_per_seed"] == pytest.approx([0.25] * 3)
    assert a["cmg_share_ci"] == pytest.approx([0.25, 0.25])
    assert a["gripper_gain_m"]["mean"] == pytest.approx(0.3)
    assert a["both_gain_m"]["mean"] == pytest.approx(0.5)
    assert a["both_gain_op"]["mean"] == pytest.approx(0.2)
    assert a["floating_locked_vs_jackup_m"]["mean"] == pytest.approx(-0.2)
    head = answers(_rows(v))["head"]
    assert head["cmg_gain_floating_m"]["mean"] == 0.0 and head["cmg_share_surviving"] == 0.0
    v[("jack-up", "PD 1x")] = (1.0, 0.5)
    assert math.isnan(answers(_rows(v))["beam"]["cmg_share_surviving"])


def test_the_report_and_figure_from_results(tmp_path):
    """summarize -> answers -> the report's table and the figure, from results in
    solve_task's format (the root searches themselves: test_a_floating_task_runs_on_the_vessel)."""
    import argparse

    import numpy as np

    from gyro_env.scripts.floating_study import figure, report
    from gyro_env.sea.climate import site
    tps = (5.0, 8.0, 12.0)
    tasks = study_tasks(tps=tps, n_seeds=3)
    rng = np.random.default_rng(0)
    results = []
    for inst, label, task in tasks:
        base = 1.0 + 0.3 * (label != "locked") - 0.2 * inst.floating + 0.1 * inst.compensated
        per = base + 0.05 * rng.standard_normal((len(tps), 3))
        results.append({"task": {"tps": list(tps), "n_seeds": 3}, "label": label,
                        "hs_limit_per_seed": per.tolist(),
                        "hs_limit_mean": per.mean(axis=1).tolist(),
                        "hs_limit_std": per.std(axis=1, ddof=1).tolist(),
                        "censored_low": [False] * 3, "censored_high": [False] * 3})
    from gyro_env.agents.studies.floating import summarize
    rows = summarize(tasks, results, site("north-sea"), 5.67)
    ans = answers(rows)
    assert ans["beam"]["gripper_gain_m"]["mean"] == pytest.approx(0.1, abs=0.06)
    lo, hi = ans["beam"]["gripper_gain_m"]["ci"]
    assert lo < ans["beam"]["gripper_gain_m"]["mean"] < hi
    assert 0.0 < rows[0]["operability"] < 1.0
    lo, hi = rows[0]["operability_ci"]
    assert lo <= rows[0]["operability"] <= hi
    args = argparse.Namespace(duration=1200.0, limit=2.0, seeds=3, submergence=15.0, tp=tps,
                              site="north-sea", t_pop_h=5.67, workers=1, gripper_limit=None)
    text = "\n".join(report(rows, ans, args, 1.0))
    assert "## The answer" in text and "share of the CMG's gain that survives" in text
    assert text.count("| floating, beam seas, compensated gripper |") == 6   # two tables
    figure(rows, args, tmp_path)
    assert (tmp_path / "floating.png").stat().st_size > 10_000
