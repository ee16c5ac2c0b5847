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


def test_targets_cover_every_sensor_configuration_and_the_preview_curve():
    """targets() checks each learned configuration with the sensor: the shipped preview's
    four targets, and for another preview 'within 2 % of the MPC with it'; a teacher-taught
    configuration is told apart in the information table. Breaks if only the first
    configuration is checked, or a preview-16 agent is held to the 4 s MPC."""
    from gyro_env.scripts.fair_benchmark import targets

    def cfg(ratio, preview, teacher=None):
        return {"wave_sensor": True, "preview_s": preview, "algo": "ppo", "teacher": teacher,
                "ratio_iqm": ratio, "ratio_ci": [ratio, ratio], "worst_ratio": ratio,
                "gripper_ratio_mean": 1.0, "n_seeds": 1,
                "seeds": {"s": {"per_case_ratio": [ratio, ratio]}}}
    lr = {"ppo_preview": cfg(0.99, [1.0, 2.0, 3.0, 4.0]),
          "dagger": cfg(0.91, [1.0, 2.0, 3.0, 4.0], "mpc"),
          "dagger16": cfg(0.895, [float(t) for t in range(1, 17)], "mpc")}
    summ = {"thesis": {"learned": lr, "controllers": {
        "PD (15 m)": {"per_case_ratio": [1.0, 1.0]}, "MPC (preview 4 s)": {"ratio": 0.92},
        "MPC (preview 16 s)": {"ratio": 0.88}}}}
    lines = targets(summ)
    assert sum("vs the MPC with the same preview" in x for x in lines) == 2
    assert any("dagger (preview 4 s)" in x and "-> met" in x for x in lines)
    assert any("ppo_preview (preview 4 s)" in x and "-> missed" in x for x in lines)
    assert any("dagger16 (preview 16 s) within 2 %" in x and "0.880" in x and "-> met" in x
               for x in lines)


def test_a_run_started_from_the_teacher_is_recognised(tmp_path):
    from gyro_env.agents.benchmark import _teacher
    run = tmp_path / "run"
    (run / "best").mkdir(parents=True)
    assert _teacher(str(run / "best")) is None
    (run / "imitation.json").write_text(json.dumps({"teacher": "mpc"}))
    assert _teacher(str(run / "best")) == "mpc"


def test_evaluate_is_one_task_on_the_benchmarks_harness():
    """`evaluate` and `run_benchmark` are one harness (evaluation.run_jobs): the same
    controller on the same cases gives the same result through either, bit for bit, and
    the summary's locked-to-bound position is scores.normalized_score. Breaks if one of
    them runs its jobs with other settings (the statistics' start, the env's keywords) or
    a second score formula drifts."""
    from gyro_env.agents.benchmark import run_benchmark
    from gyro_env.agents.evaluation import Case, ControllerSpec, Task, evaluate, summarize
    from gyro_env.agents.scores import normalized_score
    cases = [Case(2.0, 6.5, 2**30 + k, 15.0) for k in range(2)]
    specs = [ControllerSpec("locked", "locked"), ControllerSpec("pd", "PD")]
    ev = evaluate(specs, cases, duration_s=60.0, workers=1, progress=False, skip_s=10.0)
    task = Task("t", "", tuple(cases), 60.0, {}, bound=False, skip_s=10.0)
    bm = run_benchmark({"t": task}, specs, {}, preview_curve=False, workers=1,
                       progress=False)["tasks"]["t"]["controllers"]
    assert [c["cases"] for c in ev["controllers"]] == [c["cases"] for c in bm]
    fake = {**ev, "controllers": ev["controllers"] + [
        {**ev["controllers"][1], "label": "bound",
         "cases": [{**c, "mpm_wire_deg": 0.5 * c["mpm_wire_deg"]}
                   for c in ev["controllers"][1]["cases"]]}]}
    table = summarize(fake)["per_tp"]
    row = next(iter(table["PD"].values()))
    lo = next(iter(table["locked"].values()))["mpm_wire_deg"]
    bo = next(iter(table["bound"].values()))["mpm_wire_deg"]
    assert row["position_locked_to_bound"] == float(normalized_score(row["mpm_wire_deg"], lo, bo))
