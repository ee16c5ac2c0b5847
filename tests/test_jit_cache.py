"""The compiled-code cache cannot serve stale code: it is keyed by the package's source."""

import math
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from gyro_env._util import jit as _jit
from gyro_env.physics import dynamics

PACKAGE = Path(_jit.__file__).resolve().parents[1]


def test_every_compiled_function_caches_under_the_source_key():
    """Breaks if a module compiles with numba's own njit (an unkeyed cache) again."""
    for name in ("rhs", "rk4_step", "pd_torque", "project_limits"):
        path = getattr(dynamics, name)._cache._cache_path
        assert Path(path).is_relative_to(_jit.cache_dir()), (name, path)
    for f in PACKAGE.rglob("*.py"):
        if f.name != "jit.py":
            assert "from numba import njit" not in f.read_text(), f.name


def test_the_key_changes_with_any_module_and_only_with_content(tmp_path):
    pkg = tmp_path / "pkg"
    shutil.copytree(PACKAGE, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    key = _jit.source_key.__wrapped__(pkg)
    assert key == _jit.source_key()                     # a copy is the same source
    (pkg / "params.py").write_text((pkg / "params.py").read_text() + "\n# an edit\n")
    assert _jit.source_key.__wrapped__(pkg) != key


_PROBE = '''

@njit(cache=True)
def _probe_cache():
    return pd_torque(1.0, 0.0, 2.0, 0.0)
'''


def test_an_edited_callee_in_another_module_is_recompiled(tmp_path):
    """The case numba's own cache gets wrong: a cached caller in engine/kernels2d.py, its callee
    dynamics.pd_torque edited (kernels2d.py untouched); the second run must see the edit."""
    root = tmp_path / "src"
    shutil.copytree(PACKAGE, root / "gyro_env", ignore=shutil.ignore_patterns("__pycache__"))
    core = root / "gyro_env" / "engine" / "kernels2d.py"
    core.write_text(core.read_text() + _PROBE)          # core2d imports pd_torque
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": str(root)}
    code = "from gyro_env.engine.kernels2d import _probe_cache; print(_probe_cache())"

    def run() -> float:
        r = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path,
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr[-2000:]
        return float(r.stdout.split()[-1])

    first = run()
    assert first == run()                               # served from the cache
    assert list((tmp_path / "cache").glob("gyro_env-src-*/*/*.nbi"))
    dyn = root / "gyro_env" / "physics" / "dynamics.py"
    text = dyn.read_text()
    assert "return kp * (HALF_PI - phi) - kd * phidot" in text
    dyn.write_text(text.replace("return kp * (HALF_PI - phi) - kd * phidot",
                                "return 3.0 * kp * (HALF_PI - phi) - kd * phidot"))
    assert run() == 3.0 * first


# ---------------------------------------------------------------- a private cache

_USE = ("from gyro_env.physics import dynamics; "
        "print(dynamics.pd_torque(1.0, 0.0, 2.0, 0.0), dynamics.pd_torque.stats.cache_path)")


def _run(tmp_path, cache, pythonpath=None):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    r = subprocess.run([sys.executable, "-c", _USE], env=env, cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    value, path = r.stdout.split()
    assert abs(float(value) - 2.0 * (math.pi / 2 - 1.0)) < 1e-12    # pd_torque's value
    return Path(path), r.stderr


class _Planted:
    """A pickle that, when loaded, writes a marker file: the attack on numba's index."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (exec, (f"open({str(self.marker)!r}, 'w').write('ran')",))


@pytest.mark.parametrize("how", ["shared", "parent_shared", "foreign", "inner_shared",
                                 "inner_link"])
def test_code_planted_in_the_cache_never_runs(how, tmp_path):
    """The bug: numba unpickling an index file that someone else could write (a shared or
    foreign cache folder), running their code at import."""
    import pickle
    if how in ("foreign", "inner_shared", "inner_link") and os.geteuid() != 0:
        pytest.skip("giving a folder to another user needs root")
    cache = tmp_path / "cache"
    used, _ = _run(tmp_path, cache)
    key_dir = next(cache.glob("gyro_env-src-*"))
    assert used.is_relative_to(key_dir)
    assert stat.S_IMODE(key_dir.stat().st_mode) == 0o700           # created private
    marker = tmp_path / "pwned"
    indexes = list(key_dir.rglob("*.nbi"))
    assert indexes
    for f in indexes:
        f.write_bytes(pickle.dumps(_Planted(marker)))
    if how == "shared":
        key_dir.chmod(0o777)
    elif how == "parent_shared":
        cache.chmod(0o777)
    elif how == "inner_shared":                 # the key folder private, numba's inside not
        for p in key_dir.iterdir():
            for q in [p, *p.rglob("*")]:
                os.chown(q, 65534, 65534)
            p.chmod(0o777)
    elif how == "inner_link":                   # numba's folder a link to a shared one
        for p in list(key_dir.iterdir()):
            shared = tmp_path / f"shared-{p.name}"
            shutil.move(str(p), str(shared))
            shared.chmod(0o777)
            p.symlink_to(shared)
    else:
        for p in [key_dir, *key_dir.rglob("*")]:
            os.chown(p, 65534, 65534)
    used, err = _run(tmp_path, cache)
    assert not marker.exists(), "the planted index was unpickled"
    assert not used.is_relative_to(cache)                           # compiled elsewhere
    assert "is not used" in err and str(key_dir) in err, err
    want = {"shared": "can be written by other users",
            "parent_shared": "can be written by other users", "foreign": "another user",
            "inner_shared": "another user", "inner_link": "symbolic link"}[how]
    assert want in err, err


def test_a_cache_setting_that_is_a_file_never_writes_into_the_package(tmp_path):
    """The bug: numba falling back to ``__pycache__`` beside the installed package (keyed by
    timestamps: stale kernels) when NUMBA_CACHE_DIR is unusable."""
    src = tmp_path / "src"
    shutil.copytree(PACKAGE, src / "gyro_env", ignore=shutil.ignore_patterns("__pycache__"))
    setting = tmp_path / "not_a_folder"
    setting.write_text("a file")
    used, err = _run(tmp_path, setting, pythonpath=src)
    assert "is not used" in err and "cannot be created" in err, err
    assert not list(src.rglob("*.nbi")) and not list(src.rglob("*.nbc"))
    assert setting.read_text() == "a file"


def test_a_corrupted_cache_compiles_again(tmp_path):
    """The bug: a truncated or garbled cache file failing every run until deleted by hand."""
    cache = tmp_path / "cache"
    _run(tmp_path, cache)
    files = list(cache.rglob("*.nbi")) + list(cache.rglob("*.nbc"))
    assert files
    for f in files:
        f.write_bytes(b"\x80\x05garbage")
    _, err = _run(tmp_path, cache)
    assert "cannot be read" in err and "compiling it again" in err, err
    _, err = _run(tmp_path, cache)                                  # rewritten: clean again
    assert "cannot be read" not in err, err
