"""The fair benchmark's command on a tiny budget: tasks, lineup, scores, cache, report."""

import json

import pytest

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
    from gyro_env.agents.studies.fair_benchmark import benchmark_tasks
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
    """targets() checks each learned configuration with a sensor against the MPC with the
    same sensor and preview: the shipped preview's targets, 'within 1 %' at every preview,
    and the best realistic configuration against 0.90x the PD. Breaks if only the first
    configuration is checked, a preview-16 agent is held to the 4 s MPC, or a radar
    student is held to the exact-preview MPC (0.92 would fail it; its own MPC is 0.95)."""
    from gyro_env.agents.studies.fair_benchmark_report import targets

    def cfg(ratio, preview, teacher=None, sensor="perfect"):
        return {"wave_sensor": True, "sensor": sensor, "preview_s": preview, "algo": "ppo",
                "teacher": teacher, "ratio_iqm": ratio, "ratio_ci": [ratio, ratio],
                "worst_ratio": ratio, "gripper_ratio_mean": 1.0, "n_seeds": 1,
                "seeds": {"s": {"per_case_ratio": [ratio, ratio]}}}
    four = [1.0, 2.0, 3.0, 4.0]
    lr = {"ppo_preview": cfg(0.99, four),
          "dagger": cfg(0.91, four, "mpc"),
          "dagger16": cfg(0.885, [float(t) for t in range(1, 17)], "mpc"),
          "dagger_radar4": cfg(0.948, four, "mpc", "radar")}
    summ = {"thesis": {"learned": lr, "controllers": {
        "PD (15 m)": {"per_case_ratio": [1.0, 1.0]}, "MPC (preview 4 s)": {"ratio": 0.92},
        "MPC (preview 16 s)": {"ratio": 0.88}, "MPC (radar, preview 4 s)": {"ratio": 0.95},
        "MPC (radar, preview 16 s)": {"ratio": 0.93}}}}
    lines = targets(summ)
    assert sum("at or below the MPC with the same sensor" in x for x in lines) == 3
    assert any("dagger (perfect, preview 4 s) at or below" in x and "-> met" in x
               for x in lines)
    assert any("ppo_preview (perfect, preview 4 s) at or below" in x and "-> missed" in x
               for x in lines)
    assert any("dagger16 (perfect, preview 16 s) within 1 %" in x and "0.880" in x
               and "-> met" in x for x in lines)
    assert any("dagger_radar4 (radar, preview 4 s) at or below" in x and "0.950" in x
               and "-> met" in x for x in lines)
    assert any("realistic sensor at most 0.90x" in x and "MPC (radar, preview 16 s) 0.930"
               in x and "-> missed" in x for x in lines)


def test_preview_curves_specs_and_the_sensor_of_an_mpc():
    """The curve tasks run the MPC with the exact preview to 60 s and with the radar's
    and buoys' (a buoy or radar row built with the exact sensor, or a 30 s preview of 30
    samples instead of the compressed 23, breaks it); an MPC spec's sensor reaches its env
    and a bad sensor is refused by name."""
    from gyro_env.agents.studies.fair_benchmark import preview_controllers, preview_layout
    from gyro_env.agents.studies.evaluation import ControllerSpec, _build
    th = {s.label: s for s in preview_controllers("thesis")}
    assert "MPC (preview 60 s)" in th and "MPC (radar, preview 60 s)" in th
    assert "MPC (buoy, preview 60 s)" in th and "MPC (preview 4 s)" not in th
    assert "MPC (preview 1 s)" not in {s.label for s in preview_controllers("rough")}
    assert preview_controllers("calm") == []
    assert len(preview_layout(30)) == 16 + 7 and preview_layout(0) == ()
    assert preview_layout(16) == tuple(float(t) for t in range(1, 17))
    ctl, kw, _ = _build(th["MPC (radar, preview 8 s)"], {})
    assert kw["wave_sensor"] == "radar" and ctl.predictor is not None
    ctl, kw, _ = _build(th["MPC (preview 8 s)"], {})
    assert kw["wave_sensor"] is True and ctl.predictor is None
    with pytest.raises(ValueError, match="sensor must be one of"):
        ControllerSpec("mpc", "x", preview_s=(1.0,), sensor="lidar")
    with pytest.raises(ValueError, match="is for an MPC with a preview"):
        ControllerSpec("mpc", "x", sensor="radar")


def _raw(rows: dict, cases=({"hs": 2.0, "tp": 6.0, "seed": 1, "submergence_m": 15.0},),
         agents=None):
    ctrls = [{"label": lab, "cases": [{"mpm_wire_deg": v, "mpm_gripper_kN": 1.0,
                                       "terminated": False} for v in vals]}
             for lab, vals in rows.items()]
    return {"tasks": {"thesis": {"title": "t", "cases": list(cases), "duration_s": 100.0,
                                 "env_kwargs": {}, "controllers": ctrls,
                                 "bound": [{"mpm_wire_deg": 1.0, "mpm_gripper_kN": 1.0}],
                                 "agents_skipped": []}},
            "agents": agents or {}, "agent_info": {}}


def test_merging_runs_keeps_one_copy_and_refuses_a_disagreement(tmp_path):
    """Two runs' results merge into one benchmark: rows of both, a shared row once; a shared
    row whose cases differ (another physics), or other cases, is an error naming it; the
    command writes the merged report and refuses a file that is not a results.json with a
    one-line error, writing nothing."""
    from gyro_env.agents.studies.fair_benchmark import merge_results
    a = _raw({"PD scheduled": [2.0], "locked": [3.0], "MPC (preview 60 s)": [1.5]})
    b = _raw({"PD scheduled": [2.0], "locked": [3.0], "agent/seed0": [1.8]},
             agents={"agent": ["agent/seed0"]})
    m = merge_results([a, b])
    labels = [c["label"] for c in m["tasks"]["thesis"]["controllers"]]
    assert labels == ["PD scheduled", "locked", "MPC (preview 60 s)", "agent/seed0"]
    assert m["agents"] == {"agent": ["agent/seed0"]}
    assert m["merge"] == {"compared_rows": 5, "max_rel_diff": 0.0}   # 2 rows x 2, the bound
    with pytest.raises(ValueError, match="'PD scheduled \\(mpm_wire_deg\\)' differs"):
        merge_results([a, _raw({"PD scheduled": [float("nan")]})])
    loose = merge_results([a, _raw({"PD scheduled": [2.0 * (1 + 1e-6)]})], rtol=1e-5)
    assert loose["merge"]["max_rel_diff"] == pytest.approx(1e-6, rel=1e-3)
    with pytest.raises(ValueError, match="'PD scheduled \\(mpm_wire_deg\\)' differs between"):
        merge_results([a, _raw({"PD scheduled": [2.0 * (1 + 1e-6)]})])
    with pytest.raises(ValueError, match="other cases"):
        merge_results([a, _raw({"x": [1.0]}, cases=({"hs": 3.0},))])
    from gyro_env import cli
    from gyro_env.scripts import fair_benchmark
    for k, raw in enumerate((a, b)):
        (tmp_path / f"r{k}.json").write_text(json.dumps({"raw": raw, "command": [],
                                                         "elapsed_s": 60.0}))
    summ = fair_benchmark.main(["--merge", str(tmp_path / "r0.json"), str(tmp_path / "r1.json"),
                                "--out", str(tmp_path / "m")])
    assert summ["thesis"]["learned"]["agent"]["ratio_iqm"] == pytest.approx(0.9)
    doc = json.loads((tmp_path / "m" / "results.json").read_text())
    assert [x["file"] for x in doc["merged_from"]] == [str(tmp_path / "r0.json"),
                                                        str(tmp_path / "r1.json")]
    for argv in (["--merge", str(tmp_path / "r0.json"), "--tasks", "thesis"],
                 ["--merge-rtol", "1e-3"]):            # a flag --merge cannot honour
        with pytest.raises(SystemExit) as e:
            fair_benchmark.main(argv + ["--out", str(tmp_path / "n")])
        assert e.value.code == 2
    (tmp_path / "bad.json").write_text("{}")
    assert cli.run(fair_benchmark.main, ["--merge", str(tmp_path / "bad.json"), "--out",
                                         str(tmp_path / "n")]) == 2
    assert not (tmp_path / "n").exists()


def test_a_run_started_from_the_teacher_is_recognised(tmp_path):
    from gyro_env.agents.studies.fair_benchmark import _teacher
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
    from gyro_env.agents.studies.fair_benchmark import run_benchmark
    from gyro_env.agents.studies.evaluation import Case, ControllerSpec, Task, evaluate, summarize
    from gyro_env.agents.studies.scores import normalized_score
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


def test_campaign_folders_join_their_seeds_by_configuration(tmp_path):
    """Two campaign folders that trained the same configuration (parallel trainings keep a
    manifest each): their finished seeds join under the configuration, unfinished runs are
    left out, and a run found in both folders is refused (it would be counted twice), as is
    a configuration of the same name trained with other settings."""
    import shutil

    from gyro_env.agents.studies.fair_benchmark import campaign_agents
    from gyro_env.agents.learned.saved import shipped_folder

    shipped = shipped_folder("ppo_thesis_cmg")

    def root(name, runs, steps=100):
        r = tmp_path / name
        for folder, status in runs.items():
            if status == "finished":
                shutil.copytree(shipped, r / folder / "best")
        (r / "campaign.json").parent.mkdir(parents=True, exist_ok=True)
        (r / "campaign.json").write_text(json.dumps({"runs": {
            f: {"status": st, "spec": {"config": f.split("/")[0], "seed": int(f[-1]),
                                       "timesteps": steps}}
            for f, st in runs.items()}}))
        return r

    a = root("a", {"cfg/seed0": "finished", "cfg/seed1": "pending", "other/seed0": "finished"})
    b = root("b", {"cfg/seed1": "finished", "cfg/seed2": "finished"})
    got = campaign_agents(a, b)
    assert sorted(s.label for s in got["cfg"]) == ["cfg/seed0", "cfg/seed1", "cfg/seed2"]
    assert [s.label for s in got["other"]] == ["other/seed0"]
    assert got["cfg"][1].path == str(b / "cfg" / "seed1" / "best")
    with pytest.raises(ValueError, match="also in an earlier campaign folder"):
        campaign_agents(b, b)
    with pytest.raises(FileNotFoundError, match="not a campaign folder"):
        campaign_agents(a, tmp_path)
    other = root("c", {"cfg/seed3": "finished"}, steps=200)     # same name, another recipe
    with pytest.raises(ValueError, match="trained otherwise"):
        campaign_agents(a, other)
