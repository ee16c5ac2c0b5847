"""Workability: the root search, its scaling for the locked CMG, and the backends."""

import numpy as np
import pytest

from gyro_env.agents.studies.evaluation import BASELINES, Case, run_controller
from gyro_env.agents.studies.workability import WorkabilityTask, ring_for_scale, solve_task, workability

LOCKED = BASELINES[0]


def test_root_is_where_the_mpm_meets_the_limit():
    task = WorkabilityTask(LOCKED, (6.0,), n_seeds=1, duration_s=400.0, limit_deg=1.5)
    r = solve_task(task)
    hs = r["hs_limit_per_seed"][0][0]
    res = run_controller(LOCKED, [Case(hs, 6.0, task.seed_base)], 400.0, {})
    assert res["cases"][0]["mpm_wire_deg"] == pytest.approx(1.5, rel=0.01)


def test_locked_workable_hs_scales_with_the_limit():
    """The locked CMG is linear but for the drag: doubling the limit roughly doubles the
    workable Hs. Tested at Tp 10 and 12 s, where the DNV gamma stays 1 over the Hs found
    (elsewhere gamma, and so the spectrum's shape, changes with Hs). The drag is the pile's
    only damping and grows with the motion, so the ratio comes out a little above 2
    (measured 2.22)."""
    tps = (10.0, 12.0)
    one = solve_task(WorkabilityTask(LOCKED, tps, n_seeds=2, duration_s=400.0, limit_deg=0.5))
    two = solve_task(WorkabilityTask(LOCKED, tps, n_seeds=2, duration_s=400.0, limit_deg=1.0))
    ratio = np.array(two["hs_limit_mean"]) / np.array(one["hs_limit_mean"])
    assert np.all((ratio > 1.9) & (ratio < 2.4)), ratio
    assert not any(one["censored_low"] + one["censored_high"])


def test_pd_makes_more_sea_workable_than_locked():
    tasks = [WorkabilityTask(s, (7.0,), n_seeds=1, duration_s=400.0) for s in (LOCKED, BASELINES[2])]
    locked, pd = workability(tasks, workers=2, progress=False)
    assert pd["hs_limit_mean"][0] > 1.5 * locked["hs_limit_mean"][0]


@pytest.mark.slow                     # starts a Ray cluster: ~10 s
def test_ray_and_local_backends_give_identical_tables():
    try:
        import ray  # noqa: F401
    except ImportError:
        pytest.skip('Ray is not installed (pip install "monopile-cmg[ray]"): the Ray backend is untested here')
    tasks = [WorkabilityTask(s, (6.0, 7.5), n_seeds=1, duration_s=200.0, max_iter=4)
             for s in (LOCKED, BASELINES[1])]
    local = workability(tasks, backend="local", workers=2, progress=False)
    on_ray = workability(tasks, backend="ray", workers=2, progress=False)
    assert [r["hs_limit_per_seed"] for r in local] == [r["hs_limit_per_seed"] for r in on_ray]


def test_ring_sizes():
    g = ring_for_scale(3.0)
    assert g["same_ring_rpm"] == pytest.approx(6000.0)
    assert g["max_moment_kNm"] == pytest.approx(3 * 1158, rel=0.01)
    assert g["scaled_ring_mass_t"] == pytest.approx(ring_for_scale(1.0)["scaled_ring_mass_t"] * 3 ** 0.6)


def test_bad_backend():
    with pytest.raises(ValueError, match="backend"):
        workability([], backend="dask")


def test_sizing_table_has_the_cmg_power_columns(tmp_path):
    """``--sizing`` puts the PD's gimbal-drive power and the spin motor's holding and
    spin-up power beside each size; the bigger CMG needs more of each."""
    import json

    from gyro_env.scripts import workability as script
    out = tmp_path / "w"
    script.main(["--sizing", "--scales", "1", "2", "--tp", "7", "--seeds", "1",
                 "--duration", "150", "--workers", "1", "--out", str(out)])
    text = (out / "workability.md").read_text()
    assert "PD drive: peak, RMS (kW)" in text and "spin motor holding" in text
    doc = json.loads((out / "workability.json").read_text())
    pw = {p["scale"]: p for p in doc["sizing_power"]}
    assert set(pw) == {1.0, 2.0}
    assert pw[2.0]["drive"]["peak_kW"] > pw[1.0]["drive"]["peak_kW"] > 0
    assert pw[2.0]["spin"]["scaled_ring"]["mass_t"] > pw[1.0]["spin"]["scaled_ring"]["mass_t"]
    assert pw[2.0]["spin"]["same_ring"]["spin_up_kW"] == \
        pytest.approx(4 * pw[1.0]["spin"]["same_ring"]["spin_up_kW"])


def test_the_root_search_finds_roots_and_censors_both_ends():
    """bracketed_roots on known monotone responses: each root to the tolerance, entries
    beyond either end censored, and the same roots whether f sees every entry or only those
    still searching (the 3-D study's mode). Breaks with the Illinois halving applied to the
    wrong end (it stalls: max_iter reached far from the root) or a censored entry left
    searching."""
    import numpy as np

    from gyro_env.agents.studies.workability import bracketed_roots
    roots = np.array([0.7, 2.3, 5.5, 0.01, 9.0])             # the last two outside [0.1, 8]
    calls = []

    def full(x):
        return np.tanh(x - roots) + 0.2 * (x - roots)

    def part(x, idx):
        calls.append(len(idx))
        return full_at(x, idx)

    def full_at(x, idx):
        return np.tanh(x - roots[idx]) + 0.2 * (x - roots[idx])
    a, b = np.full(5, 0.1), np.full(5, 8.0)
    r1 = bracketed_roots(full, a, b, tol=1e-6, max_iter=60)
    r2 = bracketed_roots(part, a, b, tol=1e-6, max_iter=60, only_active=True)
    assert r1["censored_low"].tolist() == [False, False, False, True, False]
    assert r1["censored_high"].tolist() == [False, False, False, False, True]
    np.testing.assert_allclose(r1["root"][:3], roots[:3], atol=1e-6)
    assert r1["root"][3] == 0.1 and r1["root"][4] == 8.0
    np.testing.assert_array_equal(r1["root"], r2["root"])
    assert calls[0] == 5 and max(calls[2:]) <= 3          # only the three searching
