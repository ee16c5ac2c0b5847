"""Fingerprints of fixed episodes of every controller (2-D and 3-D, every wave sensor, a
lowering, both env ids, the shipped agents): a refactoring that must not move a number is
checked by running this before and after and comparing the two outputs line by line.

    python tests/episode_hashes.py > before.txt     # on the old code
    python tests/episode_hashes.py > after.txt      # on the new code
    diff before.txt after.txt && echo identical

Each line is a name and the first 16 hex digits of a SHA-256 of the episode's results
(every metric and series of ``evaluation.run_controller`` over two 120-s cases; for the env
rows, the observations and rewards of 200 steps of seeded random actions). Give names to
run only those. About 3 minutes on one core with a warm compiled-code cache."""
import hashlib
import json
import sys
import numpy as np
import gymnasium as gym
import gyro_env  # noqa: F401
from gyro_env.agents.studies.evaluation import ControllerSpec, Case, run_controller

def h(obj):
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:16]

cases = [Case(2.0, 6.5, 1000001, 15.0), Case(2.0, 5.0, 1000002, 10.0)]
P4 = (1.0, 2.0, 3.0, 4.0)
specs = {
 "locked": (ControllerSpec("locked", "locked"), {}),
 "passive": (ControllerSpec("passive", "passive"), {}),
 "pd": (ControllerSpec("pd", "PD"), {}),
 "pd_capped": (ControllerSpec("pd_capped", "PD capped"), {}),
 "pd_scheduled": (ControllerSpec("pd_scheduled", "PDs"), {}),
 "lqr": (ControllerSpec("lqr", "LQR"), {}),
 "mpc_exact4": (ControllerSpec("mpc", "MPC", preview_s=P4), {}),
 "mpc_radar4": (ControllerSpec("mpc", "MPCr", preview_s=P4, sensor="radar"), {}),
 "mpc_buoy": (ControllerSpec("mpc", "MPCb", preview_s=(8.0, 16.0), sensor="buoy"), {}),
 "pd_lowering": (ControllerSpec("pd", "PD"), {"lowering_speed_m_s": 0.1, "lowering_to_m": 20.0}),
 "pd_v0": (ControllerSpec("pd", "PD"), {"gravity_lever": "reference_point"}),
 "agent_ppo": (ControllerSpec("agent", "ppo", path="ppo_thesis_cmg"), {}),
 "agent_student": (ControllerSpec("agent", "st", path="mpc_student_thesis_cmg"), {}),
}
out = {}
for k, (spec, kw) in specs.items():
    if sys.argv[1:] and k not in sys.argv[1:]:
        continue
    try:
        if spec.kind == "agent":
            from gyro_env.agents.learned.saved import agent_folder
            spec = ControllerSpec("agent", spec.label, path=str(agent_folder(spec.path)), gravity_lever="steel_cg")
        r = run_controller(spec, cases, 120.0, kw, keep_series=0)
        r.pop("compute", None); r.pop("path", None)
        out[k] = h(r)
    except Exception as e:
        out[k] = f"ERR {type(e).__name__}: {e}"[:300]
    print(k, out[k], flush=True)

def env_hash(env_id, kw, steps=200, opts=None):
    env = gym.make(env_id, **kw)
    obs, info = env.reset(seed=3, options=opts)
    O, R = [obs], []
    rng = np.random.default_rng(0)
    for _ in range(steps):
        obs, r, te, tr, info = env.step(rng.uniform(-0.2, 0.2, env.action_space.shape).astype(np.float32))
        O.append(obs); R.append(r)
        if te or tr:
            break
    m = hashlib.sha256(np.asarray(O, np.float64).tobytes() + np.asarray(R, np.float64).tobytes())
    return m.hexdigest()[:16]

envs = {
 "env_v1_radar": ("MonopileCMG-v1", {"wave_sensor": "radar", "wave_preview_s": [2.0, 4.0]}),
 "env_v1_pdbase": ("MonopileCMG-v1", {"reward_baseline": "pd", "wave_sensor": True, "wave_preview_s": [2.0]}),
 "env_3d": ("MonopileCMG3D-v0", {}),
 "env_3d_radar": ("MonopileCMG3D-v0", {"wave_sensor": "radar", "wave_preview_s": [2.0, 4.0]}),
 "env_3d_scissored": ("MonopileCMG3D-v0", {"configuration": "scissored"}),
}
for k, (eid, kw) in envs.items():
    if sys.argv[1:] and k not in sys.argv[1:]:
        continue
    try:
        out[k] = env_hash(eid, kw)
    except Exception as e:
        out[k] = f"ERR {type(e).__name__}: {e}"[:300]
    print(k, out[k], flush=True)
