"""The controller registry: the built-ins by name, and a user's controller run by the
evaluation (in this process and in spawned workers) and named on the command line.

The bugs each test would catch: a built-in whose factory or env set-up was lost in the move
to the registry (the locked CMG no longer locked, the PD capped uncapped, the MPC without its
sensor); a user's controller that runs here but not in the evaluation's spawned workers
(the registry is per process); a name typo falling through to a default controller; a
registration that silently replaces a built-in."""

from __future__ import annotations

import numpy as np
import pytest

from gyro_env.agents.baselines.controllers import Controller
from gyro_env.agents.studies.evaluation import (BASELINES, Case, ControllerSpec, _build, controller_specs,
    evaluate)
from gyro_env.agents.registry import CONTROLLERS, register_controller


class HalfPD(Controller):
    """The worked example of docs/development.md (Extending: a controller): the thesis PD
    at half its gains, told the sea state at each reset."""

    name = "half_pd"

    def __init__(self, cfg):
        from gyro_env.agents.baselines.controllers import PDController
        self.pd = PDController.thesis(cfg)
        self.seen = []

    def start_episodes(self, info):
        self.seen.append(np.atleast_1d(info["hs_m"]).tolist())

    def action(self, obs):
        return 0.5 * self.pd.action(obs)


if "half_pd" not in CONTROLLERS:                 # at import: spawned workers import this module
    register_controller("half_pd", HalfPD, description="the thesis PD at half its gains")


def test_the_builtins_are_registered_with_their_env():
    assert {"locked", "passive", "pd", "pd_capped", "pd_scheduled", "lqr", "mpc"} <= set(CONTROLLERS)
    _, kw, _ = _build(ControllerSpec("locked", "locked"), {})
    assert kw["cmg_mode"] == "locked"
    _, kw, _ = _build(ControllerSpec("pd_capped", "c"), {})
    assert kw["moment_cap_Nm"] == pytest.approx(1158e3)
    ctrl, kw, _ = _build(ControllerSpec("mpc", "m", preview_s=(2.0, 4.0), sensor="radar"), {})
    assert kw["wave_sensor"] == "radar" and kw["wave_preview_s"] == [2.0, 4.0]
    assert type(ctrl).__name__ == "PreviewMPC"
    _, kw, _ = _build(ControllerSpec("pd", "PD"), {"spin_momentum_scale": 3.0})
    assert kw == {"spin_momentum_scale": 3.0}        # the common CMG passes unchanged


def test_a_users_controller_runs_in_the_evaluation():
    cases = [Case(2.0, 6.5, 1 << 30, 15.0)]
    spec = ControllerSpec("half_pd", "half")
    assert spec.module == __name__                   # recorded for the spawned workers
    res = evaluate([BASELINES[2], spec], cases, duration_s=60.0, workers=1, progress=False)
    rows = {r["label"]: r for r in res["controllers"]}
    pd, half = rows["PD"]["cases"][0], rows["half"]["cases"][0]
    # half the gains: a different result, and a smaller moment
    assert half["rms_moment_kNm"] < pd["rms_moment_kNm"]
    assert half["mpm_wire_deg"] != pd["mpm_wire_deg"]
    # by name, as `monopile-cmg evaluate --baselines PD,half_pd` takes it
    assert [s.kind for s in controller_specs("PD,half_pd")] == ["pd", "half_pd"]


def test_a_users_controller_runs_in_spawned_workers():
    cases = [Case(2.0, 6.5, (1 << 30) + 1, 15.0)]
    one = evaluate([ControllerSpec("half_pd", "half")], cases, duration_s=90.0, workers=1,
                   progress=False)
    two = evaluate([ControllerSpec("half_pd", "half"), BASELINES[1]], cases, duration_s=90.0,
                   workers=2, progress=False)
    assert one["controllers"][0]["cases"] == two["controllers"][0]["cases"]


def test_names_are_checked():
    with pytest.raises(ValueError, match="unknown controller kind 'pdd'.*registered"):
        ControllerSpec("pdd", "x")
    with pytest.raises(ValueError, match="registered already"):
        register_controller("pd", HalfPD)
    with pytest.raises(ValueError, match="trained agents' kind"):
        register_controller("agent", HalfPD)
    with pytest.raises(ValueError, match="short plain name"):
        register_controller("a b;", HalfPD)
    with pytest.raises(ValueError, match="unknown baseline 'half-pd'"):
        controller_specs("half-pd")


def test_a_partial_factory_records_the_module_that_registers_it():
    import functools
    entry = register_controller("half_pd_partial", functools.partial(HalfPD), replace=True)
    try:
        assert entry.module == __name__               # not "functools"
    finally:
        CONTROLLERS.pop("half_pd_partial", None)
