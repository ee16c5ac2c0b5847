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
    rows = []
    for inst in INSTALLATIONS:
        for cmg, _, _ in CMGS:
            hs, op = values[(inst.label, cmg)]
            rows.append({"installation": inst.label, "cmg": cmg, "mean_hs_m": hs,
                         "operability": op})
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
    assert a["cmg_gain_jackup_m"] == pytest.approx(0.4)
    assert a["cmg_gain_floating_m"] == pytest.approx(0.1)
    assert a["cmg_share_surviving"] == pytest.approx(0.25)
    assert a["gripper_gain_m"] == pytest.approx(0.3)
    assert a["both_gain_m"] == pytest.approx(0.5)
    assert a["both_gain_op"] == pytest.approx(0.2)
    assert a["floating_locked_vs_jackup_m"] == pytest.approx(-0.2)
    head = answers(_rows(v))["head"]
    assert head["cmg_gain_floating_m"] == 0.0 and head["cmg_share_surviving"] == 0.0
    v[("jack-up", "PD 1x")] = (1.0, 0.5)
    assert math.isnan(answers(_rows(v))["beam"]["cmg_share_surviving"])
