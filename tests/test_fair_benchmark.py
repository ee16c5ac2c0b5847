"""The fair benchmark's command on a tiny budget: tasks, lineup, scores, cache, report."""

import json

import pytest

pytest.importorskip("clarabel")
pytest.importorskip("torch")


def test_fair_benchmark_runs_reports_and_resumes_from_its_cache(tmp_path):
    """The thesis task on one seed of 100 s with the shipped agent: every controller row,
    the bound at score 1 and locked at 0, the information x method table; a second call
    with the same cache runs nothing and reproduces the results exactly (a cache key that
    missed an input, or a result not written whole, would show here)."""
    from gyro_env.scripts import fair_benchmark
    cache = tmp_path / "cache"
    argv = ["--tasks", "thesis", "--seeds", "1", "--duration", "100", "--no-preview-curve",
            "--agent", "ppo_thesis_cmg", "--cache", str(cache), "--workers", "2"]
    s1 = fair_benchmark.main(argv + ["--out", str(tmp_path / "a")])
    n_cached = len(list(cache.glob("*.json")))
    assert n_cached == 6 + 1 + 7                # classical lineup, the agent, 7 bound cases
    s2 = fair_benchmark.main(argv + ["--out", str(tmp_path / "b")])
    assert len(list(cache.glob("*.json"))) == n_cached
    r1 = json.loads((tmp_path / "a" / "results.json").read_text())["summary"]
    r2 = json.loads((tmp_path / "b" / "results.json").read_text())["summary"]
    assert r1 == r2 and s1 == s2
    th = s1["thesis"]
    rows = th["controllers"]
    assert {"locked", "PD (15 m)", "PD scheduled", "LQR", "MPC (no sensor)",
            "MPC (preview 4 s)", "bound"} <= set(rows)
    assert rows["locked"]["score"] == pytest.approx(0.0)
    assert rows["bound"]["score"] == 1.0 and rows["PD scheduled"]["ratio"] == 1.0
    agent = th["learned"]["ppo_thesis_cmg"]
    assert agent["n_seeds"] == 1 and agent["wave_sensor"] is True and agent["algo"] == "ppo"
    assert agent["ratio_ci"][0] == pytest.approx(agent["ratio_ci"][1])   # one seed
    text = (tmp_path / "a" / "report.md").read_text()
    assert "Information x method" in text and "not run" in text       # SAC column empty
    for png in ("value_of_preview.png", "profile.png", "tasks.png"):
        assert (tmp_path / "a" / png).is_file()


def test_tasks_and_their_agents():
    from gyro_env.agents.benchmark import benchmark_tasks
    tasks = benchmark_tasks(n_seeds=2)
    assert list(tasks) == ["thesis", "depths", "rough", "calm", "lowering", "cmg3x"]
    assert len(tasks["thesis"].cases) == 14 and not tasks["lowering"].bound
    seeds = {c.seed for t in tasks.values() for c in t.cases}
    from gyro_env.seeds import HELD_OUT_SEED_BASE
    assert min(seeds) >= HELD_OUT_SEED_BASE                  # never a training seed
    # an agent trained for the thesis CMG in the physical model: not in the 3x task, and
    # not where the physics differs
    assert tasks["thesis"].accepts({"gravity_lever": "steel_cg"})
    assert not tasks["cmg3x"].accepts({"gravity_lever": "steel_cg"})
    assert not tasks["thesis"].accepts({"gravity_lever": "reference_point"})
    with pytest.raises(ValueError, match="unknown task"):
        benchmark_tasks(only=["storm"])
