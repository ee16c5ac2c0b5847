"""The 0.2.0 import paths keep working for one release, with a DeprecationWarning, and give
the new module itself; the package's own code uses none of them."""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import gyro_env
import gyro_env.agents  # noqa: F401
from gyro_env._util.moved import MOVED

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_path_warns_and_is_the_new_module(old):
    """Breaks if a shim hands back a copy (a monkeypatch of the old name would then miss the
    code that runs), names the wrong module, or stays silent."""
    new = MOVED[old]
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=f"{old} is deprecated: it moved to {new}"):
        module = importlib.import_module(old)
    assert module is importlib.import_module(new)
    assert module.__name__ == new and module.__spec__.name == new   # the new module untouched


def test_from_import_of_an_old_path_in_a_fresh_interpreter():
    """What a user's 0.2.0 script does: the names it imports are the new classes."""
    code = ("import warnings; warnings.simplefilter('error', DeprecationWarning)\n"
            "try:\n    from gyro_env.core import Engine\nexcept DeprecationWarning as w:\n"
            "    print('warned', w)\n"
            "warnings.simplefilter('ignore')\n"
            "from gyro_env.core import Engine\nfrom gyro_env.agents.mpc import PreviewMPC\n"
            "import gyro_env.engine.engine as e, gyro_env.agents.baselines.mpc as m\n"
            "print(Engine is e.Engine, PreviewMPC is m.PreviewMPC)\n"
            "import gyro_env; print(gyro_env.simulation is __import__('gyro_env.runs.simulation').runs.simulation)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out = r.stdout.split("\n")
    assert out[0].startswith("warned gyro_env.core is deprecated: it moved to gyro_env.engine.engine")
    assert out[1:3] == ["True True", "True"]


def test_an_unknown_attribute_is_still_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        gyro_env.nonexistent  # noqa: B018
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        gyro_env.agents.nonexistent  # noqa: B018


def _package_imports():
    folders = {"gyro_env": "gyro_env", "agents": "gyro_env.agents", "scripts": "gyro_env.scripts",
               "tests": "tests"}
    for folder, package in folders.items():
        for f in sorted((ROOT / folder).rglob("*.py")):
            if f.name in ("moved.py", "test_moved.py"):
                continue
            for node in ast.walk(ast.parse(f.read_text())):
                if isinstance(node, ast.ImportFrom) and not node.level and node.module:
                    yield f, node.module, [node.module] + [f"{node.module}.{a.name}" for a in node.names]
                elif isinstance(node, ast.Import):
                    for a in node.names:
                        yield f, a.name, [a.name]


def test_the_package_uses_no_old_path():
    """Breaks if code or a test imports a 0.2.0 path (it would pass through the shim, warn,
    and break in 0.4.0), relative imports included: the package imports absolutely."""
    bad = [(str(f.relative_to(ROOT)), m) for f, m, names in _package_imports()
           if any(n in MOVED for n in names)]
    assert not bad, bad
    relative = [str(f.relative_to(ROOT)) for folder in ("gyro_env", "agents", "scripts")
                for f in (ROOT / folder).rglob("*.py")
                if any(isinstance(n, ast.ImportFrom) and n.level for n in ast.walk(ast.parse(f.read_text())))]
    assert not relative, relative


def test_python_dash_m_of_an_old_path_runs_the_new_modules_code():
    """``python -m gyro_env.derive3d`` (0.2.0's documented command) goes through the
    loader's get_code and needs the new file as the origin (``__file__``)."""
    import importlib.util
    sys.modules.pop("gyro_env.stats", None)             # as in a fresh ``python -m``
    spec = importlib.util.find_spec("gyro_env.stats")
    assert spec.origin.endswith("runs/statistics.py")
    with pytest.warns(DeprecationWarning, match="gyro_env.stats is deprecated"):
        code = spec.loader.get_code("gyro_env.stats")
    assert code.co_filename.endswith("runs/statistics.py")


def test_an_old_attribute_blames_the_callers_line():
    """The warning must point at the user's line, not at importlib (the default filters
    show a DeprecationWarning only where it is attributed to __main__ or the caller)."""
    sys.modules.pop("gyro_env.forecast", None)
    gyro_env.__dict__.pop("forecast", None)             # as before the first access
    with pytest.warns(DeprecationWarning) as record:
        gyro_env.forecast  # noqa: B018
    assert record[0].filename == __file__
