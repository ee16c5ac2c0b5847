"""The import paths of 0.2.0, kept working for one release (0.3.x) with a ``DeprecationWarning``.

0.3.0 put the flat modules into subpackages that show the layers (``physics``, ``sea``,
``control``, ``engine``, ``envs``, ``runs``; ``agents.baselines``, ``agents.learned``,
``agents.studies``). ``import gyro_env.core`` (or ``from gyro_env.core import Engine``) still
works: a finder on ``sys.meta_path`` answers for the old names only, warns once per name, and
hands back the new module itself (the same object: ``gyro_env.core is gyro_env.engine.engine``,
so a monkeypatch or an ``isinstance`` check sees one module). The old names go in 0.4.0."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings

__all__ = ["MOVED", "install"]

_G = {
    "_cache": "_util.cache", "_files": "_util.files", "_jit": "_util.jit",
    "_optional": "_util.optional", "_sources": "_util.sources", "outputs": "_util.output_folders",
    "dynamics": "physics.dynamics", "hydro": "physics.hydro", "lowering": "physics.lowering",
    "model3d": "physics.model3d", "derive3d": "physics.derive3d", "_eom3d": "physics._eom3d",
    "waves": "sea.waves", "synthesis": "sea.synthesis", "spectra": "sea.spectra",
    "wave_prediction": "sea.prediction", "forecast": "sea.forecast", "climate": "sea.climate",
    "records": "sea.records",
    "linear": "control.linear", "riccati_qp": "control.riccati_qp",
    "core": "engine.engine", "core2d": "engine.kernels2d", "core3d": "engine.kernels3d",
    "models": "engine.models", "observation": "engine.observation",
    "env": "envs.monopile", "env3d": "envs.monopile3d", "vector": "envs.vector",
    "registration": "envs.registration", "rendering": "envs.rendering",
    "simulation": "runs.simulation", "simulation3d": "runs.simulation3d",
    "stats": "runs.statistics", "bound": "runs.bound",
}
_A = {
    "controllers": "baselines.controllers", "mpc": "baselines.mpc",
    "saved": "learned.saved", "training": "learned.training", "imitation": "learned.imitation",
    "campaign": "learned.campaign", "zoo": "learned.zoo", "sb3": "learned.sb3",
    "residual": "learned.residual", "dataset": "learned.dataset",
    "evaluation": "studies.evaluation", "benchmark": "studies.fair_benchmark",
    "scores": "studies.scores", "workability": "studies.workability",
    "operability": "studies.operability", "operability_report": "studies.operability_report",
    "task_cache": "studies.task_cache", "cmg_power": "studies.cmg_power",
}
#: old dotted module name -> its 0.3.0 name
MOVED: dict[str, str] = {**{f"gyro_env.{k}": f"gyro_env.{v}" for k, v in _G.items()},
                         **{f"gyro_env.agents.{k}": f"gyro_env.agents.{v}" for k, v in _A.items()}}


class _Alias(importlib.abc.Loader):
    def __init__(self, new: str):
        self.new = new

    def create_module(self, spec):
        return None                                    # a placeholder, replaced below

    def exec_module(self, module) -> None:
        old = module.__name__
        if not _QUIET.get(old):
            warnings.warn(_message(old, self.new), DeprecationWarning, stacklevel=2)
        # the import system returns what sys.modules holds under the old name after this:
        # the new module itself, not a copy
        sys.modules[old] = importlib.import_module(self.new)

    # ``python -m <old name>`` (runpy asks the loader for the code): the new module's code
    def get_code(self, fullname):
        warnings.warn(_message(fullname, self.new), DeprecationWarning, stacklevel=2)
        spec = importlib.util.find_spec(self.new)
        return spec.loader.get_code(self.new)

    def is_package(self, fullname) -> bool:
        return False


def _message(old: str, new: str) -> str:
    return f"{old} is deprecated: it moved to {new} in 0.3.0 (the old path goes in 0.4.0)"


_QUIET: dict = {}


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        if new is None:
            return None
        # the new module's file as the origin: code run as ``python -m <old name>`` sees
        # its own ``__file__``
        found = importlib.util.find_spec(new)
        return importlib.machinery.ModuleSpec(fullname, _Alias(new),
                                              origin=None if found is None else found.origin)


_FINDER = _Finder()


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once)."""
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)


def attribute(package: str, name: str):
    """``gyro_env.<old name>`` as an attribute (a package's ``__getattr__``): the new module,
    imported under the old name, the warning blamed on the caller's line."""
    old = f"{package}.{name}"
    if old in MOVED:
        if old not in sys.modules:
            warnings.warn(_message(old, MOVED[old]), DeprecationWarning, stacklevel=3)
            _QUIET[old] = True
            try:
                return importlib.import_module(old)
            finally:
                _QUIET.pop(old, None)
        return sys.modules[old]
    raise AttributeError(f"module {package!r} has no attribute {name!r}")
