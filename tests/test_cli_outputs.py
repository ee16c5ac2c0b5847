"""Nothing lost, nothing left behind: output folders, killed runs, caches, CLI arguments.

The bugs each test would catch: a command that deletes a user's folder (or the working
directory, or replaces a file by a folder) because it was named as ``--out``; two runs into
one folder that race into a mixed or missing output with stray partial folders; workers that
keep computing (and writing cache entries) after their caller was killed; partial folders of
killed runs that pile up; a cache that serves a row computed by other code or another agent
file; arguments refused only after work started, or with a traceback, or leaving an empty
folder behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from gyro_env import cli
from gyro_env._util.output_folders import MANIFEST, OutputError, output_dir, read_manifest, write_manifest

REPO = Path(__file__).resolve().parents[1]


def status_of(argv) -> int:
    try:
        return cli.main(argv)
    except SystemExit as e:                # argparse
        return e.code


def user_folder(root: Path) -> Path:
    victim = root / "victim"
    (victim / "sub").mkdir(parents=True)
    (victim / "a.txt").write_text("mine")
    (victim / "sub" / "b.txt").write_text("mine too")
    return victim


def tree(root: Path) -> dict:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


# every command with an output folder, with the least it needs to reach its output check
OUT_COMMANDS = [
    ["evaluate", "--baselines", "PD", "--tp", "6", "--seeds", "1", "--duration", "100"],
    ["train", "--algo", "ppo", "--timesteps", "64"],
    ["workability"],
    ["fair-benchmark", "--tasks", "thesis", "--seeds", "1"],
    ["study3d"],
    ["prediction", "--quick"],
    ["operability"],
    ["reproduce-thesis"],
    ["analyze"],
    ["env-figures"],
]


@pytest.mark.parametrize("argv", OUT_COMMANDS, ids=lambda a: a[0])
def test_no_command_replaces_a_users_folder(argv, tmp_path, monkeypatch, capsys):
    if argv[0] == "train":
        pytest.importorskip("torch")
    monkeypatch.chdir(tmp_path)
    victim = user_folder(tmp_path)
    before = tree(tmp_path)
    assert status_of(argv + ["--out", str(victim)]) == 2
    err = capsys.readouterr().err
    assert "not an output of monopile-cmg" in err and "--overwrite" in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert tree(tmp_path) == before                               # nothing touched or added
    assert sorted(p.name for p in tmp_path.iterdir()) == ["victim"]


def test_campaign_refuses_a_users_folder_as_its_root(tmp_path, monkeypatch, capsys):
    pytest.importorskip("torch")
    monkeypatch.chdir(tmp_path)
    victim = user_folder(tmp_path)
    before = tree(tmp_path)
    assert status_of(["campaign", "--campaign", "benchmark", "--only", "ppo_blind",
                      "--seeds", "0", "--timesteps", "64", "--root", str(victim)]) == 2
    assert "not an output of monopile-cmg" in capsys.readouterr().err
    assert tree(tmp_path) == before


@pytest.mark.parametrize("where", ["cwd", "dot", "empty", "parent_of_cwd", "file", "link"])
def test_the_working_directory_files_and_links_are_never_replaced(where, tmp_path, monkeypatch,
                                                                   capsys):
    work = tmp_path / "work"
    (work / "data").mkdir(parents=True)
    (work / "data" / "important.csv").write_text("1,2,3")
    (work / "notes.txt").write_text("notes")
    (work / "target").mkdir()
    (work / "link").symlink_to(work / "target")
    monkeypatch.chdir(work)
    out = {"cwd": str(work), "dot": ".", "empty": "", "parent_of_cwd": str(tmp_path),
           "file": "notes.txt", "link": "link"}[where]
    before = tree(tmp_path)
    # --overwrite does not lift these: they are never an output folder
    argv = ["evaluate", "--baselines", "PD", "--tp", "6", "--seeds", "1", "--duration", "100",
            "--overwrite", "--out", out]
    assert status_of(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert tree(tmp_path) == before
    assert (work / "link").is_symlink() and (work / "notes.txt").is_file()


def test_only_whole_outputs_and_empty_folders_are_replaced_whatever_the_flag(tmp_path):
    """The bug: ``--overwrite`` (or a manifest) that lets a command delete what the user
    made -- a plain folder, or an output the user added a file to."""
    out = tmp_path / "out"
    with output_dir(out, "evaluate", argv=["x"]) as d:
        (d / "a.txt").write_text("first")
        (d / "sub").mkdir()
        (d / "sub" / "b.txt").write_text("first")
    m = read_manifest(out)
    assert m["command"] == "evaluate" and m["complete"] and m["files"] == ["a.txt", "sub/b.txt"]
    with output_dir(out, "evaluate") as d:                         # a previous output
        (d / "b.txt").write_text("second")
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "b.txt"]
    empty = tmp_path / "empty"
    empty.mkdir()
    with output_dir(empty, "analyze") as d:                        # nothing to lose
        (d / "c.txt").write_text("c")
    assert (empty / "c.txt").is_file()
    victim = user_folder(tmp_path)
    for flag in (False, True):                                     # never a user's folder
        with pytest.raises(OutputError, match="not an output of monopile-cmg"):
            with output_dir(victim, "evaluate", overwrite=flag):
                raise AssertionError("the block must not run")
    # an output of another command: only when asked for
    with pytest.raises(OutputError, match="'monopile-cmg analyze', not of 'evaluate'.*--overwrite"):
        with output_dir(empty, "evaluate"):
            raise AssertionError("the block must not run")
    with output_dir(empty, "evaluate", overwrite=True) as d:
        (d / "e.txt").write_text("e")
    # an output the user added a file to is the user's again, whatever the flag
    (out / "paper.md").write_text("my notes")
    before = tree(out)
    for flag in (False, True):
        with pytest.raises(OutputError, match=r"did not write \(paper.md\)"):
            with output_dir(out, "evaluate", overwrite=flag):
                raise AssertionError("the block must not run")
    assert tree(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty", "out", "victim"]


@pytest.mark.parametrize("kind", ["home", "empty_home", "repository"])
def test_overwrite_never_empties_a_home_folder_or_a_repository(kind, tmp_path, monkeypatch,
                                                              capsys):
    home = tmp_path / "home"
    home.mkdir()
    if kind != "empty_home":                       # an empty home is still never replaced
        (home / ".git" if kind == "repository" else home / ".config").mkdir()
        (home / "thesis.tex").write_text("years of work")
    if kind != "repository":
        monkeypatch.setenv("HOME", str(home))
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    before = tree(tmp_path)
    out = "~" if kind != "repository" else str(home)
    assert status_of(["evaluate", "--baselines", "PD", "--tp", "6", "--seeds", "1",
                      "--duration", "100", "--overwrite", "--out", out]) == 2
    err = capsys.readouterr().err
    want = "not an output of monopile-cmg" if kind == "repository" else "the home folder"
    assert want in err and len(err.strip().splitlines()) == 1, err
    assert tree(tmp_path) == before


def test_a_campaign_json_does_not_make_a_folder_a_campaign_root(tmp_path, monkeypatch, capsys):
    """The bug: ``campaign --root DIR`` trusting any ``DIR/campaign.json``, stamping the folder
    as an output, after which another command's ``--out DIR`` deletes it."""
    pytest.importorskip("torch")
    monkeypatch.chdir(tmp_path)
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "campaign.json").write_text('{"my": "own file"}')
    (mine / "paper.md").write_text("draft")
    before = tree(tmp_path)
    assert status_of(["campaign", "--campaign", "benchmark", "--only", "ppo_blind",
                      "--seeds", "0", "--timesteps", "64", "--root", str(mine)]) == 2
    assert "not an output of monopile-cmg" in capsys.readouterr().err
    assert read_manifest(mine) is None and tree(tmp_path) == before
    results = REPO / "docs" / "results" / "operability" / "results.json"
    for flag in ([], ["--overwrite"]):
        assert status_of(["operability", "--from-results", str(results), "--out", str(mine)]
                         + flag) == 2
    assert tree(tmp_path) == before


def test_a_campaign_root_is_never_replaced_by_another_command(tmp_path, capsys):
    root = tmp_path / "campaign"
    root.mkdir()
    write_manifest(root, "campaign")
    (root / "ppo" / "seed0").mkdir(parents=True)
    (root / "ppo" / "seed0" / "agent.json").write_text("{}")
    before = tree(tmp_path)
    for flag in (False, True):
        with pytest.raises(OutputError, match="root of a training campaign"):
            with output_dir(root, "evaluate", overwrite=flag):
                raise AssertionError("the block must not run")
    assert tree(tmp_path) == before


def test_an_interrupted_run_leaves_the_previous_output_and_no_partial_folder(tmp_path):
    out = tmp_path / "run"
    with output_dir(out, "train") as d:
        (d / "a.txt").write_text("first")
    with pytest.raises(KeyboardInterrupt):
        with output_dir(out, "train") as d:
            (d / "b.txt").write_text("second, interrupted")
            raise KeyboardInterrupt
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "a.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


_RACER = textwrap.dedent("""
    import random, sys, time
    from gyro_env._util.output_folders import output_dir
    out, tag, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
    for i in range(n):
        with output_dir(out, "evaluate") as d:
            for k in range(5):
                (d / f"f{k}.txt").write_text(f"{tag}-{i}")
                time.sleep(random.random() * 0.002)
""")


def test_concurrent_runs_into_one_folder_end_with_one_complete_output_and_no_strays(tmp_path):
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    procs = [subprocess.Popen([sys.executable, "-c", _RACER, str(out), tag, "60"], env=env,
                              stderr=subprocess.PIPE, text=True) for tag in ("A", "B")]
    errs = [p.communicate(timeout=120)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errs
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no .partial- / .old-
    contents = {(out / f"f{k}.txt").read_text() for k in range(5)}
    assert len(contents) == 1                                     # one run's files, whole
    assert read_manifest(out)["complete"]


def test_stale_partials_of_killed_runs_are_removed_and_others_kept(tmp_path, capsys):
    out = tmp_path / "out"
    dead = tmp_path / ".out.partial-999999999-dead"
    dead.mkdir()
    write_manifest(dead, "evaluate", pid=999_999_999, complete=False, target="out",
                   uid=os.getuid())
    other = tmp_path / ".out.partial-999999998-othr"
    other.mkdir()
    write_manifest(other, "train", pid=999_999_998, complete=False, target="out",
                   uid=os.getuid())
    live = tmp_path / ".out.partial-live"
    live.mkdir()
    from gyro_env._util.output_folders import _start_ticks
    write_manifest(live, "evaluate", pid=os.getpid(), start_ticks=_start_ticks(os.getpid()))
    with output_dir(out, "evaluate") as d:
        (d / "x").write_text("x")
    left = sorted(p.name for p in tmp_path.iterdir())
    assert dead.name not in left                                  # its writer is gone
    assert other.name in left and live.name in left               # another command's; running
    err = capsys.readouterr().err
    assert f"removed {dead}" in err and str(other) in err


def test_cleanup_removes_only_what_a_manifest_proves_and_matches_names_literally(tmp_path):
    """The bugs: a user's folder named like a partial (no manifest) removed as 'stale'; the
    target's name used as a glob (``--out 'r*'`` widening the clean-up to ``.run.partial-*``);
    a folder others may write to (its manifest may be planted) trusted."""
    def planted(name: str, mode: int | None = None, **fields) -> Path:
        p = tmp_path / name
        p.mkdir()
        (p / "data.txt").write_text("user data")
        if fields:
            write_manifest(p, "evaluate", pid=999_999_999, complete=False, **fields)
        if mode is not None:
            p.chmod(mode)
        return p

    no_manifest = planted(".r*.partial-mine")
    other_target = planted(".run.partial-999-dead", target="run", uid=os.getuid())
    writable = planted(".r*.partial-999-open", mode=0o777, target="r*")
    claims_other = planted(".r*.partial-999-else", target="elsewhere")
    other_user = planted(".r*.old-999-user", target="r*", uid=os.getuid() + 1)
    no_target = planted(".r*.partial-999-notarget", uid=os.getuid())
    linked = planted(".r*.partial-999-linked")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    write_manifest(elsewhere, "evaluate", pid=999_999_999, complete=False, target="r*",
                   uid=os.getuid())
    (linked / MANIFEST).symlink_to(elsewhere / MANIFEST)           # a manifest not its own
    dead = planted(".r*.partial-999-dead", target="r*", uid=os.getuid())
    with output_dir(tmp_path / "r*", "evaluate") as d:
        (d / "x").write_text("x")
    left = {p.name for p in tmp_path.iterdir()}
    for kept in (no_manifest, other_target, writable, claims_other, other_user, no_target,
                 linked):
        assert kept.name in left and (kept / "data.txt").read_text() == "user data", kept
    assert dead.name not in left


# SIGTERM (the clean-up path, which once deleted the checkpoints) in the default run; SIGKILL
# (nothing runs on the way out) with the slow ones
@pytest.mark.parametrize("sig", [pytest.param(signal.SIGKILL, marks=pytest.mark.slow,
                                              id="SIGKILL"),
                                 pytest.param(signal.SIGTERM, id="SIGTERM")])
def test_a_killed_training_run_continues_where_it_stopped(tmp_path, sig):
    """The bug: a run killed part-way (a session's end) that starts over, or whose
    continuation loses its step count, validation records or schedule; with SIGTERM (the
    polite kill, which cleans partial outputs up) its checkpoints were deleted."""
    pytest.importorskip("stable_baselines3")
    argv = [sys.executable, "-m", "gyro_env.cli", "train", "--algo", "ppo", "--n-envs", "4",
            "--timesteps", "12288", "--eval-every", "2048", "--checkpoint-every", "1024",
            "--residual", "pd_scheduled", "--no-progress", "--out", "run",
            "--env-kwargs", '{"wave_sensor": false, "wave_preview_s": []}']
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    p = subprocess.Popen(argv, cwd=tmp_path, env=env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    deadline = time.time() + 240
    ckpts = []
    while time.time() < deadline and p.poll() is None:
        ckpts = sorted(tmp_path.glob(".run.partial-*/checkpoints/step-*/state.json"))
        if ckpts and json.loads(ckpts[-1].read_text())["num_timesteps"] >= 4096:
            break
        time.sleep(0.2)
    assert p.poll() is None, "the run ended before it could be killed"
    p.send_signal(sig)
    p.wait(timeout=120)
    stopped = json.loads(sorted(tmp_path.glob(
        ".run.partial-*/checkpoints/step-*/state.json"))[-1].read_text())
    done = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    assert "continuing the run" in done.stderr
    info = json.loads((tmp_path / "run" / "training.json").read_text())
    assert info["resumed_from_step"] == stopped["num_timesteps"] >= 4096
    assert info["executed_timesteps"] == 12288                    # not 12288 more
    import numpy as np
    records = np.load(tmp_path / "run" / "evaluations.npz")["records"]
    n_before = len(stopped["records"])
    np.testing.assert_array_equal(records[:n_before], np.array(stopped["records"]))
    assert list(records[:, 0]) == sorted(records[:, 0])           # steps go on, not restart
    assert info["elapsed_s"] >= stopped["elapsed_s"]
    agent = json.loads((tmp_path / "run" / "agent.json").read_text())
    assert agent["residual"] == {"base": "pd_scheduled", "scale": 1.0}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # the partial taken over


# ---------------------------------------------------------------- killed runs

def _descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (from /proc)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    out, todo = set(), [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out.add(c)
            todo.append(c)
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT],
                         ids=lambda s: signal.Signals(s).name)
def test_a_killed_command_leaves_no_process_and_no_partial_output(sig, tmp_path):
    """evaluate with two workers, signalled while they compute: SIGKILL gives the caller no
    chance to clean up, so the workers must die with it (they would compute for ~40 s);
    SIGTERM and Ctrl-C end with status 130 and nothing half-written. The next run into the
    same place removes what the SIGKILLed one left."""
    out = tmp_path / "e"
    cmd = [sys.executable, "-m", "gyro_env.cli", "evaluate", "--baselines", "locked,PD",
           "--tp", "5", "6", "7", "8", "--seeds", "4", "--duration", "20000", "--workers", "2",
           "--out", str(out)]
    # the command starts with Ctrl-C's default disposition whatever this process inherited:
    # a test run started in the background of a non-interactive shell (nohup ... &) ignores
    # SIGINT, and an ignored SIGINT is inherited through exec (Python then keeps ignoring it)
    p = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True, env={**os.environ, "PYTHONPATH": str(REPO)},
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    workers: set[int] = set()
    t0 = time.monotonic()
    while time.monotonic() - t0 < 60 and len(workers) < 3:       # 2 workers + the tracker
        workers = _descendants(p.pid)
        time.sleep(0.2)
    assert len(workers) >= 3, "the workers never started"
    time.sleep(2.0)                                               # they are computing now
    p.send_signal(sig)
    rc = p.wait(timeout=30)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if _alive(w)], "workers outlived the command"
    assert not out.exists()
    partials = [q for q in tmp_path.iterdir() if q.name.startswith(".e.partial-")]
    if sig == signal.SIGKILL:
        assert rc == -signal.SIGKILL and len(partials) == 1       # no chance to clean up
        with output_dir(out, "evaluate") as d:                    # ... the next run does
            (d / "x").write_text("x")
        assert sorted(q.name for q in tmp_path.iterdir()) == ["e"]
    else:
        assert rc == 130, p.stderr.read()[-2000:]
        assert partials == []


# ---------------------------------------------------------------- the benchmark's cache

def test_the_cache_key_covers_the_code_the_agent_folder_and_the_task(tmp_path, monkeypatch):
    import shutil

    from gyro_env._util import sources as _sources
    from gyro_env.agents.studies import fair_benchmark as benchmark
    from gyro_env.agents.studies.fair_benchmark import ControllerSpec, benchmark_tasks
    from gyro_env.agents.learned.saved import agent_folder
    task = benchmark_tasks(n_seeds=1, only=["thesis"])["thesis"]
    lqr = ControllerSpec("lqr", "LQR")
    key = benchmark._job_key("ctrl", lqr, task)
    assert benchmark._job_key("ctrl", lqr, task) == key           # deterministic
    # a code change (the LQR's cost weight, an agent's network) is a new key
    monkeypatch.setattr(_sources, "source_hash", lambda *p: "edited")
    assert benchmark._job_key("ctrl", lqr, task) != key
    monkeypatch.undo()
    # the task's definition
    longer = benchmark_tasks(n_seeds=1, duration_s=900.0, only=["thesis"])["thesis"]
    assert benchmark._job_key("ctrl", lqr, longer) != key
    # every file of the agent's folder, not only its weights
    folder = tmp_path / "agent"
    shutil.copytree(agent_folder("ppo_thesis_cmg"), folder)
    spec = ControllerSpec("agent", "a", str(folder))
    k1 = benchmark._job_key("ctrl", spec, task)
    doc = json.loads((folder / "agent.json").read_text())
    doc["obs_normalization"]["clip_obs"] = 5.0
    (folder / "agent.json").write_text(json.dumps(doc))
    assert benchmark._job_key("ctrl", spec, task) != k1


def test_the_source_hash_sees_an_edit(tmp_path, monkeypatch):
    from gyro_env._util import sources as _sources
    pkg = tmp_path / "fakepkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "physics.py").write_text("G = 9.81\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    h1 = _sources.source_hash.__wrapped__("fakepkg")
    (pkg / "sub" / "physics.py").write_text("G = 9.80\n")
    assert _sources.source_hash.__wrapped__("fakepkg") != h1


# ---------------------------------------------------------------- arguments

@pytest.mark.parametrize("argv, match", [
    (["train", "--algo", "ppo", "--device", "foo"], "not a torch device"),
    (["train", "--algo", "ppo", "--seed", str(2 ** 64)], r"within \[0, 2\*\*32\)"),
    (["evaluate", "--baselines", "PD", "--duration", "1e12"],
     r"--duration: .1e12. must be in \(0, 21600\] s"),
    (["analyze", "--submergence", "45"], "--submergence must be at most 40"),
    (["analyze", "--crossover-hz", "0"], "must be > 0"),
    (["study3d", "--duration", "10"], "--duration must be within"),
    (["study3d", "--hs", "50"], r"--hs 50 --tp 6.5: hs must be within \(0, 10\]"),
    (["study3d", "--hs", "2", "--tp", "0.5"], "steeper seas break"),
])
def test_arguments_are_checked_before_any_work(argv, match, tmp_path, monkeypatch, capsys):
    import re
    if argv[0] == "train":
        pytest.importorskip("torch")
    monkeypatch.chdir(tmp_path)
    assert status_of(argv) == 2
    err = capsys.readouterr().err
    assert re.search(match, err), err
    assert "Traceback" not in err
    assert not list(tmp_path.rglob("*"))                          # nothing written


def _as_if_dead(partial):
    """A partial folder as a run that has ended leaves it (its process gone)."""
    m = read_manifest(partial)
    m["start_ticks"] = -1                 # not this process's: an ended run's
    (partial / MANIFEST).write_text(json.dumps(m))


def test_a_resumable_run_continues_under_other_arguments_with_the_same_identity(tmp_path):
    """The same training from another checkout names its YAML by another path: the
    identity (the file's content) still matches, so the run continues instead of starting
    over and removing the other's partial folder. A different identity does not."""
    from gyro_env._util.output_folders import output_dir, read_manifest
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        with output_dir(out, "train", argv=["--conf-file", "/a/ppo.yml"], resume=True,
                        identity=["--conf-file", "sha256:abc"]) as tmp:
            (tmp / "checkpoint.txt").write_text("step 1000")
            raise KeyboardInterrupt
    _as_if_dead(tmp)
    with output_dir(out, "train", argv=["--conf-file", "/b/ppo.yml"], resume=True,
                    identity=["--conf-file", "sha256:abc"]) as tmp:
        assert (tmp / "checkpoint.txt").read_text() == "step 1000"
        assert read_manifest(tmp)["resumed"] == 1
    with pytest.raises(KeyboardInterrupt):
        with output_dir(tmp_path / "other", "train", argv=["x"], resume=True,
                        identity=["sha256:abc"]) as tmp:
            (tmp / "checkpoint.txt").write_text("step 5")
            raise KeyboardInterrupt
    _as_if_dead(tmp)
    with output_dir(tmp_path / "other", "train", argv=["x"], resume=True,
                    identity=["sha256:def"]) as tmp:
        assert not (tmp / "checkpoint.txt").exists()


def test_a_trainings_identity_names_its_yaml_by_content(tmp_path):
    from gyro_env.agents.learned.training import TrainSettings, hyperparams_file
    a, b = tmp_path / "a.yml", tmp_path / "b.yml"
    a.write_bytes(hyperparams_file("ppo").read_bytes())
    b.write_bytes(hyperparams_file("ppo").read_bytes())
    sa, sb = TrainSettings(algo="ppo", conf_file=str(a)), TrainSettings(algo="ppo", conf_file=str(b))
    assert sa.argv() != sb.argv() and sa.identity(a) == sb.identity(b)
    b.write_text(b.read_text() + "\n# changed\n")
    assert sa.identity(a) != sb.identity(b)
