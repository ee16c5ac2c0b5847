"""The engine over model objects: the engine asks its model (gyro_env.engine.models) and never
branches on which physics it runs; a user's model runs on the same step loop.

The bugs each test would catch: a model branch creeping back into the engine (an
``if model3d`` in Engine, so that the next model must edit the step loop); a capability
refusal lost in the move (a 3-D env silently accepting a PD reward baseline it cannot
compute); a user's model class that the engine ignores (the default plant built anyway),
or one built on the wrong model's kernels."""

from __future__ import annotations

import ast
import dataclasses
import inspect
from pathlib import Path

import numpy as np
import pytest

from gyro_env.engine import engine as core
from gyro_env.engine.engine import Engine
from gyro_env.engine.config import EngineConfig, EpisodeSpec
from gyro_env.physics.dynamics import make_plant
from gyro_env.physics.plant3d import Model3DConfig
from gyro_env.engine.models import REWARD_TERMS, PlanarPile, SpatialPile, model_for


def test_the_engine_does_not_branch_on_the_physics():
    src = Path(core.__file__).read_text()
    tree = ast.parse(src)
    engine = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Engine")
    allowed = {"for_runs3d"}          # builds a 3-D configuration for whole runs of plants
    for fn in engine.body:
        if not isinstance(fn, ast.FunctionDef) or fn.name in allowed:
            continue
        body = fn.body[1:] if fn.body and isinstance(fn.body[0], ast.Expr) \
            and isinstance(fn.body[0].value, ast.Constant) else fn.body
        text = "\n".join(ast.unparse(b) for b in body)           # the code, not the prose
        for word in ("model3d", "_3d", "core3d.", "N_P3", "P3_"):
            assert word not in text, (fn.name, word)


def test_each_configuration_gets_its_model_and_its_refusals():
    assert isinstance(EngineConfig().physics, PlanarPile)
    cfg3 = EngineConfig(model3d=Model3DConfig(configuration="scissored"))
    assert isinstance(cfg3.physics, SpatialPile) and cfg3.n_actions == 2
    assert cfg3.physics.reward_terms == REWARD_TERMS
    with pytest.raises(ValueError, match="reward_baseline: not in the 3-D model"):
        EngineConfig(model3d=Model3DConfig(), reward_baseline="pd", pd_gains=(1.0, 1.0))
    with pytest.raises(ValueError, match="gimbal_only_obs: not in the 3-D model"):
        EngineConfig(model3d=Model3DConfig(), gimbal_only_obs=True)
    eng = Engine(dataclasses.replace(cfg3, wire_limit_rad=float("inf")), 1)
    with pytest.raises(ValueError, match="take no moment history"):
        eng.run(10, kind=np.zeros(1, np.int64), moment_Nm=np.zeros((1, 10)))


class SofteningGripper(PlanarPile):
    """The worked example of docs/development.md (Extending: a model): the 2-D pile whose
    gripper softens as the pile goes deeper (half its stiffness at 25 m), on the 2-D
    model's kernels -- the engine's step loop untouched."""

    name = "2-D, softening gripper"

    def plant(self, submergence_m):
        p = self.cfg.params
        soft = dataclasses.replace(p, gripper_stiffness=p.gripper_stiffness
                                   * (1.0 - 0.5 * min(submergence_m, 25.0) / 25.0))
        return make_plant(soft, submergence_m=submergence_m, cmg=self.cfg.cmg)


def _gripper_mpm(cfg, steps=600):
    eng = Engine(cfg, 1)
    eng.load(0, EpisodeSpec(2.0, 6.5, 3, 20.0))
    forces = []
    for _ in range(steps):
        eng.step(np.zeros(1))
        forces.append(eng.outs[0, 1])
    return eng, float(np.max(np.abs(forces[100:])))


def test_a_users_model_runs_on_the_engine():
    base, f0 = _gripper_mpm(EngineConfig())
    mine, f1 = _gripper_mpm(EngineConfig(model_class=SofteningGripper))
    assert type(mine.model) is SofteningGripper
    k0 = base.plants[0].params.gripper_stiffness
    assert mine.plants[0].params.gripper_stiffness == pytest.approx(0.6 * k0)
    assert f1 != f0                                       # its own plant, stepped
    # and the user's class must fit the configuration's kernels
    with pytest.raises(ValueError, match="must derive from SpatialPile"):
        EngineConfig(model3d=Model3DConfig(), model_class=SofteningGripper)
    with pytest.raises(TypeError, match="subclass of gyro_env.engine.models.Model"):
        EngineConfig(model_class=int)


def test_model_for_is_the_one_place_that_tells_the_models_apart():
    src = inspect.getsource(model_for)
    assert "model3d" in src
    models_src = Path(inspect.getfile(model_for)).read_text()
    for probe in ("cfg.model3d is", '"vessel", None) is'):   # which physics: only there
        assert models_src.count(probe) == src.count(probe), probe
    assert src.count("cfg.model3d is") >= 1
