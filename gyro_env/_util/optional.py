"""Optional dependencies, imported on first use with a message that names the extra.

The simulator and the environment need numpy, scipy, numba, gymnasium and control only.
Training and running agents (torch, Stable-Baselines3, safetensors, PyYAML), the bound's
solver (clarabel), plots (matplotlib) and progress bars (tqdm) come with the package's
extras: ``pip install "monopile-cmg[rl]"``, ``[bound]``, ``[plot]``, ``[progress]``, or
``[all]``.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["require", "install_hint", "progress_bar", "EXTRA_OF"]

# module -> the extra that installs it
EXTRA_OF = {
    "torch": "rl", "stable_baselines3": "rl", "safetensors": "rl", "yaml": "rl",
    "sb3_contrib": "rl", "clarabel": "bound", "matplotlib": "plot", "tqdm": "progress",
    "pygame": "render", "moviepy": "render", "rl_zoo3": "zoo", "ray": "ray",
    "tensorboard": "train", "capytaine": "bem", "xarray": "bem", "minari": "dataset",
}


def install_hint(module: str) -> str:
    """The command that installs ``module`` with the package: ``pip install
    "monopile-cmg[<extra>]"`` (right for a wheel and for a checkout alike)."""
    return f'pip install "monopile-cmg[{EXTRA_OF.get(module.split(".")[0], "all")}]"'


def require(module: str, purpose: str) -> ModuleType:
    """Import ``module`` or raise ``ImportError`` saying which extra installs it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(
            f"{purpose} needs the optional dependency {module.split('.')[0]!r}, which is not "
            f"installed: {install_hint(module)}") from exc


def progress_bar(iterable=None, *, enabled: bool = True, **kwargs):
    """A tqdm progress bar when tqdm is installed and ``enabled``; otherwise a silent
    stand-in with the same ``update``/``close``/iteration interface."""
    if enabled:
        try:
            from tqdm import tqdm
            return tqdm(iterable, **kwargs)
        except ImportError:
            pass
    return _Silent(iterable)


class _Silent:
    def __init__(self, iterable=None):
        self._it = iterable

    def __iter__(self):
        return iter(self._it if self._it is not None else ())

    def update(self, n: int = 1) -> None:
        pass

    def set_postfix(self, *args, **kwargs) -> None:
        pass

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass
