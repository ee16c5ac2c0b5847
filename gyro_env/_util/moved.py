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
        warnings.warn(f"{old} is deprecated: it moved to {self.new} in 0.3.0 (the old path goes "
                      "in 0.4.0)", DeprecationWarning, stacklevel=2)
        # the import system returns what sys.modules holds under the old name after this:
        # the new module itself, not a copy
        sys.modules[old] = importlib.import_module(self.new)


class _Finder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _Alias(new))


_FINDER = _Finder()


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once)."""
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)


def attribute(package: str, name: str):
    """``gyro_env.<old name>`` as an attribute (a package's ``__getattr__``): the new module,
    imported under the old name (so with the warning)."""
    if f"{package}.{name}" in MOVED:
        return importlib.import_module(f"{package}.{name}")
    raise AttributeError(f"module {package!r} has no attribute {name!r}")
