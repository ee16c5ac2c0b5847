"""The registered environment ids and what each version of the physics means.

Environments are versioned as Gymnasium versions its own: a change that alters results gets
a new id, and an old id keeps its physics. The 2-D pile:

* ``MonopileCMG-v1`` -- the physical model, the pile's weight acting at the steel's centre of
  gravity (``gravity_lever="steel_cg"``; first natural frequency 0.1152 Hz at 15 m).
* ``MonopileCMG-v0`` -- the thesis' MATLAB model as it was, the weight acting at the pile's
  reference point (``gravity_lever="reference_point"``; 0.1302 Hz at 15 m): the thesis
  reproduction and results made under this name before 0.2.0 stay reproducible.
* ``MonopileCMGFloating-v0`` -- ``MonopileCMG-v1``'s pile installed from a floating vessel
  (``vessel={}``: the shipped box hull in head seas, the gripper fixed to the vessel;
  :mod:`gyro_env.physics.floating`): the crane tip and the gripper move with the vessel, and
  the observation adds the vessel's motion at the gripper. ``vessel={"motion_scale": 0}``
  is ``MonopileCMG-v1`` bit for bit.

The id fixes the gravity lever (a ``gravity_lever`` keyword passed to ``gym.make``
overrides it, as any keyword overrides the registered ones). ``MonopileCMG3D-v0`` is the 3-D
model (its weight at the steel's centre of gravity, like ``MonopileCMG-v1``). Every id is
also registered under the namespace ``gyro_env/`` (RL Zoo's ``--gym-packages gyro_env``).
"""

from __future__ import annotations

import copy

__all__ = ["ENV_ID", "ENV_3D_ID", "ENV_FLOATING_ID", "ENV_VERSIONS", "NAMESPACE", "register_envs", "env_id_for",
           "physics_of", "canonical_env_id"]

NAMESPACE = "gyro_env"
ENV_ID = "MonopileCMG-v1"            #: today's physics: the package's default 2-D env
ENV_3D_ID = "MonopileCMG3D-v0"
#: each 2-D id's physics: the keyword arguments it is registered with
ENV_VERSIONS = {
    "MonopileCMG-v0": {"gravity_lever": "reference_point"},
    "MonopileCMG-v1": {"gravity_lever": "steel_cg"},
    "MonopileCMGFloating-v0": {"gravity_lever": "steel_cg", "vessel": {}},
}
ENV_FLOATING_ID = "MonopileCMGFloating-v0"


def canonical_env_id(env_id: str) -> str:
    """``env_id`` without the ``gyro_env/`` namespace, checked to be a registered 2-D id
    (``ValueError`` otherwise)."""
    if not isinstance(env_id, str):
        raise TypeError(f"env_id must be a string; got {type(env_id).__name__}")
    bare = env_id[len(NAMESPACE) + 1:] if env_id.startswith(NAMESPACE + "/") else env_id
    if bare not in ENV_VERSIONS:
        raise ValueError(f"env_id must be one of {sorted(ENV_VERSIONS)} (optionally as "
                         f"'{NAMESPACE}/<id>'); got {env_id!r}")
    return bare


def physics_of(env_id: str) -> dict:
    """The physics keyword arguments that ``env_id`` is registered with (a copy)."""
    return copy.deepcopy(ENV_VERSIONS[canonical_env_id(env_id)])


def env_id_for(gravity_lever: str | None = None) -> str:
    """The jack-up 2-D env id whose physics has ``gravity_lever`` (``None``: the package
    default)."""
    if gravity_lever is None:
        from gyro_env.params import SystemParams
        gravity_lever = SystemParams().gravity_lever
    for env_id, physics in ENV_VERSIONS.items():
        if physics["gravity_lever"] == gravity_lever and "vessel" not in physics:
            return env_id
    raise ValueError(f"no registered env has gravity_lever={gravity_lever!r} "
                     f"(known: {sorted(v['gravity_lever'] for v in ENV_VERSIONS.values())})")


def register_envs() -> None:
    """Register every id (idempotent)."""
    from gymnasium.envs.registration import register, registry
    for bare, physics in ENV_VERSIONS.items():
        for env_id in (bare, f"{NAMESPACE}/{bare}"):
            if env_id not in registry:
                # no max_episode_steps: the env truncates itself after episode_s (a TimeLimit
                # wrapper would cut episode_s=1200 at 300 s, and make_vec would pass it on)
                register(id=env_id, entry_point="gyro_env.envs.monopile:MonopileCMGEnv",
                         vector_entry_point="gyro_env.envs.vector:MonopileCMGVectorEnv",
                         kwargs=copy.deepcopy(physics))
    for env_id in (ENV_3D_ID, f"{NAMESPACE}/{ENV_3D_ID}"):
        if env_id not in registry:
            # vector form: Gymnasium's sync vectorization of the single env, num_envs checked
            register(id=env_id, entry_point="gyro_env.envs.monopile3d:MonopileCMG3DEnv",
                     vector_entry_point="gyro_env.envs.monopile3d:vector_env3d")
