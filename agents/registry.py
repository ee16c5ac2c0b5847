"""The controllers by name: what the evaluation, the workability and operability studies and
the fair benchmark can run (``ControllerSpec(kind, label)``), and the extension point for a
user's own.

A registered controller is a factory ``make(cfg, **options) -> Controller`` (``cfg`` the
:class:`gyro_env.engine.engine.EngineConfig` of the env it will run in; ``options`` the spec's) and,
where the controller needs the env set up its way, ``env_kwargs(kw, spec) -> kw`` (the locked
CMG, the thesis' moment cap, the MPC's wave sensor). The built-ins:

======================  ======================================================================
``locked``              the CMG locked (no gimbal motion): the uncontrolled pile
``passive``             no gimbal torque (the passive CMG)
``pd``                  the thesis' gimbal PD, tuned at 15 m
``pd_capped``           the same with the thesis' moment cap (1158 kNm)
``pd_scheduled``        the PD re-tuned at the submergence it reads (the reference baseline)
``lqr``                 state feedback on the pile's linear model
``mpc``                 the preview MPC on the moment programme and the load forecast
======================  ======================================================================

``agent`` (a trained agent's folder) is not a factory of this table: it is loaded from its
files (:mod:`gyro_env.agents.learned.saved`).

A new controller (``docs/development.md``, Extending)::

    from gyro_env.agents.baselines.controllers import Controller
    from gyro_env.agents.registry import register_controller

    class Bang(Controller):
        name = "bang"
        def action(self, obs):
            return -np.sign(obs[:, 0])

    register_controller("bang", lambda cfg: Bang(), description="bang-bang on the wire")

Register at a module's import (the evaluation's worker processes are spawned: they import
the module the factory was defined in before they look the name up).
"""

from __future__ import annotations

import functools
import importlib
from dataclasses import dataclass
from typing import Callable

__all__ = ["Registered", "CONTROLLERS", "register_controller", "registered", "THESIS_CAP_NM"]

THESIS_CAP_NM = 1158e3      #: the thesis' cap on the CMG's moment (the PD capped)


@dataclass(frozen=True)
class Registered:
    """One entry: the factory, the env it needs, where it was defined, what it is."""

    kind: str
    make: Callable
    env_kwargs: Callable | None = None
    module: str | None = None
    description: str = ""


CONTROLLERS: dict[str, Registered] = {}


def register_controller(kind: str, make: Callable, *, env_kwargs: Callable | None = None,
                        description: str = "", replace: bool = False,
                        module: str | None = None) -> Registered:
    """Name a controller factory for ``ControllerSpec(kind, ...)``. ``ValueError`` for a
    name taken (``replace=True`` to replace it) or ``agent``. ``module``: the module whose
    import registers it (for the spawned workers; default the factory's own, through
    ``functools.partial``)."""
    kind = str(kind)
    if not kind or len(kind) > 40 or not kind.replace("_", "").replace("-", "").isalnum():
        raise ValueError(f"a controller's kind is a short plain name (letters, digits, _ "
                         f"and -); got {kind[:40]!r}")
    if kind == "agent":
        raise ValueError("'agent' is the trained agents' kind (loaded from their folders)")
    if kind in CONTROLLERS and not replace:
        raise ValueError(f"controller {kind!r} is registered already (replace=True to "
                         "replace it)")
    if not callable(make) or (env_kwargs is not None and not callable(env_kwargs)):
        raise TypeError(f"register_controller({kind!r}): make and env_kwargs must be callables")
    if module is None:
        inner = make
        while isinstance(inner, functools.partial):
            inner = inner.func
        module = getattr(inner, "__module__", None)
    entry = Registered(kind, make, env_kwargs, module, description)
    CONTROLLERS[kind] = entry
    return entry


def registered(kind: str, module: str | None = None) -> Registered:
    """The entry for ``kind``; ``module`` (where it was registered) is imported first if the
    name is not known in this process (a spawned worker)."""
    if kind not in CONTROLLERS and module and module not in ("__main__", "__mp_main__"):
        importlib.import_module(module)
    try:
        return CONTROLLERS[kind]
    except KeyError:
        raise ValueError(f"unknown controller kind {kind!r}; registered: "
                         f"{sorted(CONTROLLERS) + ['agent']}") from None


# ---------------------------------------------------------------------------- built-ins

def _locked(kw, spec):
    return {**kw, "cmg_mode": "locked"}


def _capped(kw, spec):
    return {**kw, "moment_cap_Nm": THESIS_CAP_NM}


def _mpc_sensor(kw, spec):
    sensor = False if spec.preview_s is None else (
        True if spec.sensor == "perfect" else spec.sensor)
    return {**kw, "wave_sensor": sensor, "wave_preview_s": list(spec.preview_s or ())}


def _zero(cfg, **options):
    from gyro_env.agents.baselines.controllers import ZeroTorque
    return ZeroTorque(**options)


def _pd(cfg, **options):
    from gyro_env.agents.baselines.controllers import PDController
    return PDController.thesis(cfg, **options)


def _scheduled(cfg, **options):
    from gyro_env.agents.baselines.controllers import ScheduledPD
    return ScheduledPD(cfg, **options)


def _lqr(cfg, **options):
    from gyro_env.agents.baselines.mpc import StateFeedback
    return StateFeedback(cfg, **options)


def _mpc(cfg, **options):
    from gyro_env.agents.baselines.mpc import PreviewMPC
    return PreviewMPC(cfg, **options)


for _k, _f, _e, _d in (
        ("locked", _zero, _locked, "the CMG locked: the uncontrolled pile"),
        ("passive", _zero, None, "no gimbal torque: the passive CMG"),
        ("pd", _pd, None, "the thesis' gimbal PD, tuned at 15 m"),
        ("pd_capped", _pd, _capped, "the thesis' PD with its moment cap (1158 kNm)"),
        ("pd_scheduled", _scheduled, None, "the PD re-tuned at the submergence it reads"),
        ("lqr", _lqr, None, "state feedback on the pile's linear model"),
        ("mpc", _mpc, _mpc_sensor, "the preview MPC (moment programme, load forecast)")):
    register_controller(_k, _f, env_kwargs=_e, description=_d)
