"""The package as a user gets it: agent files that run no code, optional dependencies that
stay optional, documentation whose links resolve, and a wheel that works from anywhere.

The bugs these catch: a loader that unpickles (a crafted file runs code), a core module
that imports torch at the top, a README image that is not in the repository (an ignore
pattern), a wheel without its agents or commands, an import name that collides."""

import json
import os
import pickle
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


# ---------------------------------------------------------------- agent files

class _Payload:
    """Unpickling this writes a file: the harmless stand-in for code run on load."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (Path(self.marker).write_text, ("pwned",))


def _crafted_folder(tmp_path, marker) -> Path:
    """An SB3-style run folder whose vecnormalize.pkl and model.zip carry the payload."""
    folder = tmp_path / "evil"
    folder.mkdir()
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(_Payload(marker)))
    import base64
    blob = base64.b64encode(pickle.dumps(_Payload(marker))).decode()
    data = {"policy_class": {":type:": "<class 'abc.ABCMeta'>", ":serialized:": blob},
            "observation_space": {":type:": "x", ":serialized:": blob}}
    with zipfile.ZipFile(folder / "model.zip", "w") as z:
        z.writestr("data", json.dumps(data))
        z.writestr("_stable_baselines3_version", "2.9.2")
    (folder / "config.yaml").write_text("algo: ppo\nnormalize: {norm_obs: true}\n")
    return folder


def test_crafted_pickles_do_not_run_on_the_default_path(tmp_path):
    from gyro_env.agents.learned.saved import UnsafeAgentError, load_agent
    marker = tmp_path / "ran"
    folder = _crafted_folder(tmp_path, marker)
    with pytest.raises(UnsafeAgentError, match="trust_pickle=True only for files you trust"):
        load_agent(folder)
    with pytest.raises(UnsafeAgentError):
        load_agent(folder / "model.zip")
    assert not marker.exists()
    # with the opt-in the pickle is read -- the proof that the payload is live
    with pytest.raises(Exception):
        load_agent(folder, trust_pickle=True)
    assert marker.exists()


def test_a_safe_agent_beside_a_crafted_pickle_loads_without_running_it(tmp_path):
    import shutil

    from gyro_env.agents.learned.saved import agent_folder, load_agent
    marker = tmp_path / "ran"
    folder = tmp_path / "agent"
    shutil.copytree(agent_folder("ppo_thesis_cmg"), folder)
    (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(_Payload(marker)))
    agent = load_agent(folder)
    assert agent.predict(np.zeros(15, np.float32))[0].shape == (1,)
    assert not marker.exists()


def test_agent_json_may_name_only_allow_listed_classes(tmp_path):
    import shutil

    from gyro_env.agents.learned.saved import agent_folder, load_agent
    folder = tmp_path / "agent"
    shutil.copytree(agent_folder("ppo_thesis_cmg"), folder)
    doc = json.loads((folder / "agent.json").read_text())
    doc["policy_kwargs"]["activation_fn"] = {"class": "os.system"}
    (folder / "agent.json").write_text(json.dumps(doc))
    with pytest.raises(ValueError, match="not from the allowed modules"):
        load_agent(folder)


@pytest.mark.parametrize("name", ["ppo_thesis_cmg", "mpc_student_thesis_cmg",
                                  pytest.param("ppo_3x_cmg", marks=pytest.mark.slow)])
def test_shipped_agents_load_by_name_and_reproduce_their_reported_rows(name):
    """Loaded from the safe format, each shipped agent reproduces the MPM wire angles that
    the committed evaluation (docs/results/eval_*: the README's rows) reports for it, every
    case, in its own physics (the gravity lever it recorded)."""
    from gyro_env.agents.studies.evaluation import Case, ControllerSpec, run_controller
    from gyro_env.agents.learned.saved import agent_folder, load_agent, shipped_agents
    assert name in shipped_agents()
    agent = load_agent(name)
    assert agent.algo == "ppo" and agent.obs_normalizer is not None
    # the thesis-CMG agents were trained on the physical lever (the fair benchmark's
    # campaign: PPO, and the MPC's DAgger student); the 3x agent is the earlier one,
    # trained with gravity at the reference point
    lever = {"ppo_thesis_cmg": "steel_cg", "ppo_3x_cmg": "reference_point",
             "mpc_student_thesis_cmg": "steel_cg"}[name]
    assert agent.physics_kwargs == {"gravity_lever": lever}
    assert not list(agent_folder(name).glob("*.pkl")) and not list(agent_folder(name).glob("*.zip"))
    summary = ROOT / "docs" / "results" / f"eval_{name.removeprefix('ppo_')}" / "summary.json"
    s = json.loads(summary.read_text())
    assert s["settings"]["env_kwargs"]["gravity_lever"] == lever
    ctrl = next(c for c in s["controllers"] if c["kind"] == "agent")
    cases = [Case(**c) for c in s["settings"]["cases"]]
    # all cases in one vector env, as the evaluation ran them (the float32 policy's batched
    # matrix products round differently for other batch sizes and library builds: ~1e-9 to
    # 2e-7 over 1800 s; a wrong normalization, observation or physics moves it by > 1e-3)
    got = run_controller(ControllerSpec("agent", name, str(agent_folder(name))), cases,
                         s["settings"]["duration_s"], s["settings"]["env_kwargs"])
    np.testing.assert_allclose([c["mpm_wire_deg"] for c in got["cases"]],
                               [c["mpm_wire_deg"] for c in ctrl["cases"]], rtol=1e-6)


# ---------------------------------------------------------------- optional dependencies

BLOCKER = r"""
import sys, importlib.abc
# (matplotlib is not blocked: python-control, a core dependency, requires and imports it)
BLOCKED = ("torch", "stable_baselines3", "clarabel", "yaml", "tqdm",
           "safetensors", "sb3_contrib", "rl_zoo3", "ray", "pygame")
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ImportError(f"blocked {name}")
sys.meta_path.insert(0, Block())
"""


def test_simulator_and_environment_run_without_the_optional_dependencies():
    code = BLOCKER + r"""
import gymnasium as gym, numpy as np
import gyro_env
from gyro_env import make_plant
from gyro_env.runs.simulation import LoopController, run
from gyro_env.agents import PDController, run_episode
env = gym.make("MonopileCMG-v1", episode_s=30.0)
ep = run_episode(env, PDController.thesis(env), seed=0)
assert ep.length == 300, ep.length
r = run(make_plant(), hs=2.0, tp=7.0, seed=0, duration_s=60.0, controller=LoopController.thesis_pd())
venv = gym.make_vec("MonopileCMG-v1", num_envs=4)
venv.reset(seed=0); venv.step(np.zeros(4))
from gyro_env.agents.studies.evaluation import BASELINES, evaluate, sea_state_grid
evaluate(BASELINES[:3], sea_state_grid((6.0,), n_seeds=1), duration_s=100.0, workers=1)
for mod, extra in (("gyro_env.agents.learned.sb3", "rl"),):
    try:
        __import__(mod)
        raise SystemExit(f"{mod} imported with torch blocked")
    except ImportError as e:
        assert f"monopile-cmg[{extra}]" in str(e), str(e)
from gyro_env.agents import load_agent
try:
    load_agent("ppo_thesis_cmg")
except ImportError as e:
    assert "monopile-cmg[rl]" in str(e), str(e)
# the moment programme has its own solver: the bound and the MPC need no clarabel
from gyro_env.runs.bound import clairvoyant_bound
b = clairvoyant_bound(hs=2.0, tp=7.0, seed=0, duration_s=120.0)
assert 0.0 < b.mpm_resim_deg < 10.0, b
from gyro_env.agents.baselines.mpc import PreviewMPC
env = gym.make("MonopileCMG-v1", episode_s=20.0, wave_sensor=True, wave_preview_s=[1.0, 2.0])
assert run_episode(env, PreviewMPC(env), seed=0).length == 200
try:
    PreviewMPC(env, solver="clarabel").action(env.reset(seed=0)[0][None])
    raise SystemExit("the clarabel solver ran with clarabel blocked")
except ImportError as e:
    assert "monopile-cmg[bound]" in str(e), str(e)
print("ok")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=300, cwd=ROOT)
    assert r.returncode == 0 and r.stdout.strip().endswith("ok"), r.stderr[-3000:]


# ---------------------------------------------------------------- documentation

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


# the READMEs and every page of the documentation site (docs/, but not the command outputs
# under docs/results/, whose links their commands write)
SITE_PAGES = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").rglob("*.md")
                    if (ROOT / "docs" / "results") not in p.parents)
DOCS = ["README.md", "agents/trained/README.md", *SITE_PAGES]


def test_the_site_pages_are_link_checked():
    """The parametrization below sees the site: a glob that found nothing (a moved docs/)
    would pass silently."""
    assert "docs/index.md" in SITE_PAGES and len(SITE_PAGES) >= 10, SITE_PAGES
    assert not any(p.startswith("docs/results/") for p in SITE_PAGES)


@pytest.mark.parametrize("doc", DOCS)
def test_every_relative_link_and_image_exists(doc):
    path = ROOT / doc
    text = path.read_text()
    targets = [t for t in LINK.findall(text) if "://" not in t and not t.startswith("#")]
    # also backticked repository paths the text points the reader to
    targets += re.findall(r"`((?:docs|agents|scripts|gyro_env|tests)/[^`*<>\s]+\.\w+)`", text)
    if doc.endswith("README.md"):
        assert targets, "no links found: the pattern is broken"
    missing = [t for t in targets
               if not (path.parent / t.split("#")[0]).exists() and not (ROOT / t).exists()]
    assert not missing, missing
    assert "../shared" not in text and not re.search(r"\bissue \d+\b", text, re.I)


# ---------------------------------------------------------------- the wheel, as a user

def _deps_dir(tmp: Path) -> Path:
    """The dependencies of this environment without the project itself: links to every
    entry of site-packages but ours (the editable install and its finder)."""
    import sysconfig
    site = Path(sysconfig.get_paths()["purelib"])
    deps = tmp / "deps"
    deps.mkdir()
    for entry in site.iterdir():
        n = entry.name.lower()
        if n.startswith(("monopile_cmg", "__editable__", "_monopile")) or n.endswith(".pth"):
            continue
        (deps / entry.name).symlink_to(entry)
    return deps


USER_SCRIPT = r"""
import json, subprocess, sys
import gymnasium as gym, numpy as np
import gyro_env
assert "site-packages" in gyro_env.__file__, gyro_env.__file__
from gyro_env.agents import PDController, load_agent, run_episode, shipped_agents
env = gym.make("MonopileCMG-v1", episode_s=20.0)
ep = run_episode(env, PDController.thesis(env), seed=0, options={"hs": 2.0, "tp": 7.0})
assert ep.length == 200
names = shipped_agents()
assert names == ["mpc_student_3x_cmg", "mpc_student_thesis_cmg", "ppo_3x_cmg",
                 "ppo_thesis_cmg", "residual_ppo_radar4", "residual_ppo_radar4_10m"], names
for name in names:
    agent = load_agent(name)
    e = agent.make_env(episode_s=10.0)
    ep = run_episode(e, agent, seed=0, options={"hs": 2.0, "tp": 7.0})
    assert ep.length == 100 and np.isfinite(ep.series["wire_angle_deg"]).all()
import importlib.util
assert importlib.util.find_spec("agents") is None      # no generic top-level name
from gyro_env.agents.learned.training import hyperparams_file
assert hyperparams_file("ppo").is_file()
# the package data: the North Atlantic table and the NORA10 record with its licence notice
from gyro_env.sea.climate import site
from gyro_env.sea.records import nora10_record
assert abs(site("north-atlantic").mean_hs() - 3.4067) < 1e-3
assert nora10_record().hs_m.size == 64280
import pathlib
assert (pathlib.Path(gyro_env.__file__).parent / "data" / "nora10_test_record.LICENSE.txt").is_file()
# the vessel's RAO table with its matrices (the .json beside the .csv)
from gyro_env.physics.vessel import load_vessel
assert abs(load_vessel("box230").natural_periods_s()["heave"] - 10.52) < 0.01
# a 0.2.0 import path still works from the wheel
import warnings
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    from gyro_env.core import Engine
print("user ok")
"""


def test_the_wheel_installs_and_works_from_outside_the_repository(tmp_path):
    pytest.importorskip("torch")
    import shutil
    # build from a copy of the source: a build/ folder left in the repository could carry
    # stale modules into later wheels
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "results", ".numba_cache", "*.egg-info", "__pycache__",
        ".pytest_cache", ".hypothesis", "docs"))
    wheels = tmp_path / "wheels"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                        "--no-build-isolation", "-q", "-w", str(wheels), str(src)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    wheel = next(wheels.glob("monopile_cmg-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if not n.startswith("monopile_cmg-")}
    assert tops == {"gyro_env"}, tops
    for must in ("gyro_env/agents/trained/ppo_thesis_cmg/agent.json",
                 "gyro_env/agents/trained/ppo_thesis_cmg/policy.safetensors",
                 "gyro_env/agents/hyperparams/ppo.yml", "gyro_env/scripts/evaluate.py"):
        assert must in names, must
    assert not [n for n in names if n.endswith((".pkl", ".zip"))]
    print(f"wheel {wheel.name}: {wheel.stat().st_size / 1e6:.2f} MB")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=120)
    py = venv / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (Path(site) / "_deps.pth").write_text(str(_deps_dir(tmp_path)) + "\n")
    # install the wheel with this environment's pip into the new one (no index: offline)
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q",
                        "--no-deps", "--no-index", str(wheel)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "check"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")
    r = subprocess.run([str(py), "-c", USER_SCRIPT], capture_output=True, text=True,
                       timeout=600, cwd=work, env=env)
    assert r.returncode == 0 and "user ok" in r.stdout, r.stderr[-3000:]
    # the READMEs' usage snippets, as written, from the installed wheel
    blocks = []
    for doc in ("README.md", "agents/trained/README.md"):
        blocks += re.findall(r"```python\n(.*?)```", (ROOT / doc).read_text(), re.S)
    assert len(blocks) >= 4
    snippet = work / "snippets.py"
    snippet.write_text("\n\n".join(blocks))
    r = subprocess.run([str(py), str(snippet)], capture_output=True, text=True, timeout=600,
                       cwd=work, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    snippet.unlink()
    cmd = venv / "bin" / "monopile-cmg"
    from gyro_env.cli import COMMANDS
    for sub in [None, *COMMANDS]:
        argv = [str(cmd)] + ([sub] if sub else []) + ["--help"]
        r = subprocess.run(argv, capture_output=True, text=True, timeout=300, cwd=work, env=env)
        assert r.returncode == 0 and "usage" in r.stdout.lower(), (sub, r.stderr[-2000:])
    assert not list(work.iterdir())                          # --help wrote nothing


@pytest.mark.parametrize("damage", ["weights", "json", "shape"])
def test_a_damaged_agent_fails_fast_with_one_line(damage, tmp_path, capsys):
    """evaluate loads every agent before simulating anything: a corrupt file is a one-line
    error with status 2 in about a second, not a traceback after the baselines have run."""
    import shutil
    import time

    from gyro_env import cli
    from gyro_env.agents.learned.saved import agent_folder
    folder = tmp_path / "agent"
    shutil.copytree(agent_folder("ppo_thesis_cmg"), folder)
    if damage == "weights":
        (folder / "policy.safetensors").write_bytes(b"\x00garbage" * 10)
    elif damage == "json":
        (folder / "agent.json").write_text("{not json")
    else:
        doc = json.loads((folder / "agent.json").read_text())
        doc["policy_kwargs"]["net_arch"] = {"pi": [16], "vf": [16]}
        (folder / "agent.json").write_text(json.dumps(doc))
    t0 = time.perf_counter()
    status = cli.main(["evaluate", "--agent", str(folder), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2 and "Traceback" not in err and str(folder) in err, err
    assert time.perf_counter() - t0 < 20
    assert not (tmp_path / "out").exists()
