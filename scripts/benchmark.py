#!/usr/bin/env python
"""Speed of the simulator, the wave runs and the environment.

Prints steps per second of the compiled RK4 step (0.05 s) for one state, looped inside numba
and called once per step from Python, and the wall time of a 3-hour run (216,000 steps);
a 3-hour wave run; ``gym.make("MonopileCMG-v1")`` steps/s beside Gymnasium's ``Pendulum-v1``
measured in the same run, and the native vector env's env-steps/s at 1024 envs, autoresets
included. ``--studies`` adds the thesis sweep and the default workability table (wall
time); ``--training`` adds PPO with the shipped YAML and its periodic validation (env-steps/s
over 2^18 steps). Each figure is printed with its target (:data:`TARGETS`, for the 2 cores
of the development machine) and the ratio to it. The host is noisy: compare ratios
measured in one run (each figure is the best of three). The 3-D model's figures
(:func:`bench_3d`: the engine's 3-D kernels, whole run, ``gym.make``, the native vector
env, memory), the floating env against the jack-up (:func:`bench_floating`) and the
preview MPC's moment programme (:func:`bench_control`) close the default run. ``--json
PATH`` saves the figures; ``--only env`` runs the environment part, ``--only 3d`` the 3-D
part, ``--only floating`` the floating env's, ``--only control`` the MPC's programme.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from gyro_env import cli, make_plant
from gyro_env.physics import dynamics as dyn

THREE_HOURS = 216_000

#: Targets on the 2-core development machine: (figure, bound, "min" or "max").
TARGETS = {
    "env_vs_pendulum": (1.5, "min"),
    "vector_env_steps_per_s": (1.2e6, "min"),
    "vector_env_steps_per_s_30s_episodes": (1.0e6, "min"),
    "thesis_sweep_s": (30.0, "max"),
    "workability_table_s": (20.0, "max"),
    "ppo_with_eval_steps_per_s": (8000.0, "min"),
    "step3d_per_s": (1.0e5, "min"),
    "env3d_steps_per_s": (4.0e4, "min"),
    "vector3d_env_steps_per_s": (1.5e5, "min"),
    "mpc_programme_ms": (5.0, "max"),
    "floating_vs_fixed_single": (0.8, "min"),
    "floating_vs_fixed_vector": (0.8, "min"),
}


def verdict(name: str, value: float) -> str:
    """``(target >= x: 0.83 of it)``-style remark for a figure with a target."""
    if name not in TARGETS:
        return ""
    bound, kind = TARGETS[name]
    ratio = value / bound
    sign = ">=" if kind == "min" else "<="
    ok = ratio >= 1.0 if kind == "min" else ratio <= 1.0
    return f"(target {sign} {bound:,.10g}: {ratio:.2f} of it, {'met' if ok else 'missed'})"


def best_of(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def bench_simulator() -> dict:
    plant = make_plant(submergence_m=15.0)
    p = plant.vector
    s0 = dyn.equilibrium_state(plant, theta_deg=1.0)
    torque = np.zeros(1)
    loads = np.zeros(3)
    dyn.simulate(s0, p, 10, 0.05, torque, loads)                   # compile / load cache
    t3h = best_of(lambda: dyn.simulate(s0, p, THREE_HOURS, 0.05, torque, loads))
    n = 20_000
    s = s0.copy()
    work = np.empty((5, 8))
    dyn.rk4_into(s, p, 0.0, 0.0, 0.0, 0.0, 0.05, work, s)

    def per_call():
        st = s0.copy()
        for _ in range(n):
            dyn.rk4_into(st, p, 0.0, 0.0, 0.0, 0.0, 0.05, work, st)
    tcall = best_of(per_call)
    return {"loop_steps_per_s": THREE_HOURS / t3h, "three_hour_run_s": t3h,
            "python_call_steps_per_s": n / tcall}


def bench_wave_run() -> dict:
    """A 3-hour run in a JONSWAP sea with the PD on the engine, its set-up included."""
    from gyro_env.runs.simulation import LoopController, run
    plant = make_plant(submergence_m=15.0)
    pd = LoopController.thesis_pd()
    run(plant, hs=2.0, tp=6.5, seed=0, duration_s=60.0, controller=pd)   # compile / cache
    t = best_of(lambda: run(plant, hs=2.0, tp=6.5, seed=0, duration_s=10800.0, controller=pd),
                repeat=2)
    return {"three_hour_wave_run_s": t}


def _command(argv: list[str]) -> None:
    """Run a ``monopile-cmg`` command as a user would (through the dispatcher: a command is
    timed whole, and scripts do not import scripts), its output swallowed; a failure
    raises."""
    import contextlib
    import io
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    if rc not in (0, None):
        raise RuntimeError(f"monopile-cmg {argv[0]} failed: {err.getvalue().strip()[-300:]}")


def bench_thesis_sweep() -> dict:
    """The thesis sweep (7 Tp x 6 systems x 3 seeds x 3 h) as monopile-cmg reproduce-thesis
    runs it: batches on the engine, in parallel over the runs (target: 30 s)."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        _command(["reproduce-thesis", "--out", f"{tmp}/thesis"])
        sweep = time.perf_counter() - t0
        t0 = time.perf_counter()
        _command(["workability", "--out", f"{tmp}/workability"])
        return {"thesis_sweep_s": sweep, "workability_table_s": time.perf_counter() - t0}


def bench_training(timesteps: int = 2 ** 18) -> dict:
    """PPO with the shipped YAML (32 envs) and its validation every 50k steps, as
    ``monopile-cmg train --algo ppo`` runs it: executed env-steps per second of ``learn``."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        _command(["train", "--algo", "ppo", "--out", f"{tmp}/ppo", "--timesteps",
                  str(timesteps), "--eval-every", "50000", "--no-progress"])
        info = json.loads((Path(tmp) / "ppo" / "training.json").read_text())
    return {"ppo_with_eval_steps_per_s": info["fps"], "ppo_timesteps": timesteps}


def _gym_rate(env_id: str, n: int, **kwargs) -> float:
    import gymnasium as gym
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (n, 1)).astype(np.float32)
    if env_id.startswith("Pendulum"):
        actions *= 2.0

    def go():
        env.reset(seed=0)
        for a in actions:
            _, _, te, tr, _ = env.step(a)
            if te or tr:
                env.reset()
    go()
    return n / best_of(go)


def _vector_rate(n_envs: int, n_steps: int, repeat: int, env_id: str = "MonopileCMG-v1",
                 **kwargs) -> float:
    import gymnasium as gym
    import gyro_env  # noqa: F401
    venv = gym.make_vec(env_id, num_envs=n_envs, **kwargs)
    acts = np.random.default_rng(0).uniform(-1, 1, (8, n_envs, 1)).astype(np.float32)
    venv.reset(seed=0)
    for j in range(5):
        venv.step(acts[j % 8])

    def go():
        for j in range(n_steps):
            venv.step(acts[j % 8])
    return n_envs * n_steps / best_of(go, repeat)


def bench_env(n_single: int = 20_000, n_envs: int = 1024) -> dict:
    """gym.make single-env steps/s vs Pendulum-v1, and the vector env at ``n_envs``: over one
    whole default episode (3000 steps, so each sub-env also resets once) and with 30 s
    episodes (ten times the resets)."""
    pend = _gym_rate("Pendulum-v1", n_single)
    ours = _gym_rate("MonopileCMG-v1", n_single)
    vec = _vector_rate(n_envs, 3000, 1)
    vec_short = _vector_rate(n_envs, 600, 2, episode_s=30.0)
    return {"pendulum_steps_per_s": pend, "env_steps_per_s": ours, "env_vs_pendulum": ours / pend,
            "vector_envs": n_envs, "vector_env_steps_per_s": vec,
            "vector_env_steps_per_s_30s_episodes": vec_short}


def bench_floating(n_single: int = 20_000, n_envs: int = 256) -> dict:
    """``MonopileCMGFloating-v0`` (the box hull in head seas) against ``MonopileCMG-v1``
    measured back to back in this run: ``gym.make`` steps/s and the native vector env at
    ``n_envs`` (one 300 s episode each), and their ratios."""
    fixed = _gym_rate("MonopileCMG-v1", n_single)
    floating = _gym_rate("MonopileCMGFloating-v0", n_single)
    vf = _vector_rate(n_envs, 600, 2)
    vv = _vector_rate(n_envs, 600, 2, env_id="MonopileCMGFloating-v0")
    return {"fixed_steps_per_s": fixed, "floating_steps_per_s": floating,
            "floating_vs_fixed_single": floating / fixed, "vector_envs": n_envs,
            "fixed_vector_steps_per_s": vf, "floating_vector_steps_per_s": vv,
            "floating_vs_fixed_vector": vv / vf}


def _print_floating(r: dict) -> dict:
    print("floating vessel (MonopileCMGFloating-v0, head seas) against the jack-up, this run")
    print(f"  gym.make                 {r['floating_steps_per_s']:12,.0f} steps/s "
          f"({r['floating_vs_fixed_single']:.2f} x) "
          f"{verdict('floating_vs_fixed_single', r['floating_vs_fixed_single'])}")
    print(f"  vector env, {r['vector_envs']} envs   {r['floating_vector_steps_per_s']:12,.0f} "
          f"env-steps/s ({r['floating_vs_fixed_vector']:.2f} x) "
          f"{verdict('floating_vs_fixed_vector', r['floating_vs_fixed_vector'])}")
    return r


def _peak_reset_mb(env_id: str, **kwargs) -> float:
    """The peak of Python-allocated memory (MB, tracemalloc: NumPy's arrays included) of
    building one env and its first reset and step."""
    import tracemalloc

    import gymnasium as gym
    tracemalloc.start()
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.step(env.action_space.sample() * 0)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    env.close()
    return peak / 1e6


def bench_3d(n_envs: int = 1024) -> dict:
    """The 3-D model on the engine (:mod:`gyro_env.engine.kernels3d`): the whole run's control steps
    per second on one core (2 RK4 steps of 0.05 s with the Morison loads, the running
    directional synthesis and a PD per ring), ``gym.make("MonopileCMG3D-v0")`` steps/s,
    the native vector env at ``n_envs`` (autoresets included) and the memory of one env
    with a 300 s and a 3-hour episode (the same: the kinematics are synthesized as the
    episode goes)."""
    import gymnasium as gym

    import gyro_env  # noqa: F401
    from gyro_env.physics.plant3d import make_plant3d
    from gyro_env.control.linear import ring_pd_gains
    from gyro_env.runs.simulation3d import Sea, run3d
    plant = make_plant3d(configuration="single")
    sea = Sea(2.0, 6.5, 30.0, 8.0, 1)
    g = ring_pd_gains(plant)
    n_ctrl = 6000
    run3d(plant, sea, duration_s=1.0, pd_gains=g, n_components=100)
    t_run = best_of(lambda: run3d(plant, sea, duration_s=n_ctrl * 0.1, pd_gains=g,
                                  n_components=100))
    env_rate = _gym_rate("MonopileCMG3D-v0", 6000)
    venv = gym.make_vec("MonopileCMG3D-v0", num_envs=n_envs)
    acts = np.random.default_rng(0).uniform(-1, 1, (8, n_envs, 1)).astype(np.float32)
    venv.reset(seed=0)
    venv.step(acts[0])

    def go():
        for j in range(300):
            venv.step(acts[j % 8])
    t_vec = best_of(go, 2)
    return {"step3d_per_s": n_ctrl / t_run, "env3d_steps_per_s": env_rate,
            "vector3d_envs": n_envs, "vector3d_env_steps_per_s": n_envs * 300 / t_vec,
            "env3d_peak_mb_300s": _peak_reset_mb("MonopileCMG3D-v0"),
            "env3d_peak_mb_3h": _peak_reset_mb("MonopileCMG3D-v0", episode_s=10800.0)}


def bench_control(preview_s: float = 60.0, episode_s: float = 60.0) -> dict:
    """The preview MPC's moment programme at the longest preview of the benchmark's curve
    (60 s exact preview: a 72 s horizon, 360 stages), re-planned every 0.5 s along an
    episode: the median solve time with the stage-wise solver and, when clarabel is
    installed, with Clarabel on the same programmes' data."""
    import gymnasium as gym

    import gyro_env  # noqa: F401  (registers the envs)
    from gyro_env.agents.studies.fair_benchmark import preview_layout
    from gyro_env.agents.episodes import run_episode
    from gyro_env.agents.baselines.mpc import PreviewMPC
    out = {"mpc_horizon_stages": None}
    solvers = ["riccati"]
    try:
        import clarabel  # noqa: F401
        solvers.append("clarabel")
    except ImportError:
        pass
    for solver in solvers:
        env = gym.make("MonopileCMG-v1", episode_s=episode_s, wave_sensor=True,
                       wave_preview_s=list(preview_layout(preview_s)))
        mpc = PreviewMPC(env, solver=solver)
        run_episode(env, mpc, seed=1)
        out["mpc_horizon_stages"] = mpc.N
        key = "mpc_programme_ms" if solver == "riccati" else f"mpc_programme_ms_{solver}"
        out[key] = 1e3 * float(np.median(mpc.solve_times[1:]))
    return out


def _print_control(r: dict) -> dict:
    print(f"preview MPC, 60 s exact preview ({r['mpc_horizon_stages']} stages), "
          "median per programme")
    print(f"  stage-wise solver        {r['mpc_programme_ms']:12.2f} ms "
          f"{verdict('mpc_programme_ms', r['mpc_programme_ms'])}")
    if "mpc_programme_ms_clarabel" in r:
        print(f"  Clarabel (reference)     {r['mpc_programme_ms_clarabel']:12.2f} ms")
    return r


def main(argv=None) -> dict:
    ap = cli.ArgumentParser(prog="monopile-cmg benchmark", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", default=None)
    ap.add_argument("--only", choices=["env", "3d", "control", "floating"], default=None)
    ap.add_argument("--studies", "--sweep", action="store_true", dest="studies",
                    help="also time the thesis sweep and the workability table (2 min)")
    ap.add_argument("--training", action="store_true",
                    help="also time PPO training with its validation (1 min)")
    args = ap.parse_args(argv)
    _check_json_path(ap, args.json)
    if args.only in ("3d", "control", "floating"):
        res = ({"model3d": _print_3d(bench_3d())} if args.only == "3d"
               else {"floating": _print_floating(bench_floating())} if args.only == "floating"
               else {"control": _print_control(bench_control())})
        _save(args.json, res)
        return res
    res = {"env": bench_env()}
    e = res["env"]
    print("environment (gym.make, one env, random actions, resets included)")
    print(f"  Pendulum-v1              {e['pendulum_steps_per_s']:12,.0f} steps/s")
    print(f"  MonopileCMG-v1           {e['env_steps_per_s']:12,.0f} steps/s "
          f"({e['env_vs_pendulum']:.2f} x Pendulum) {verdict('env_vs_pendulum', e['env_vs_pendulum'])}")
    print(f"vector env, {e['vector_envs']} envs, random actions, autoresets included")
    for key, label in (("vector_env_steps_per_s", "300 s episodes"),
                       ("vector_env_steps_per_s_30s_episodes", "30 s episodes")):
        print(f"  {label:24s} {e[key]:12,.0f} env-steps/s {verdict(key, e[key])}")
    if args.only == "env":
        _save(args.json, res)
        return res
    res.update(simulator=bench_simulator(), waves=bench_wave_run())
    r = res["simulator"]
    print("simulator (single state, RK4, dt 0.05 s, no waves)")
    print(f"  loop inside numba        {r['loop_steps_per_s']:12,.0f} steps/s")
    print(f"  one call per step        {r['python_call_steps_per_s']:12,.0f} steps/s")
    print(f"  3-hour run (216,000)     {r['three_hour_run_s']:12.3f} s")
    print("3-hour run in waves (Hs 2 m, Tp 6.5 s, PD, 200 components, 12 strips)")
    print(f"  set-up + run on the engine {res['waves']['three_hour_wave_run_s']:10.3f} s")
    res["model3d"] = _print_3d(bench_3d())
    res["floating"] = _print_floating(bench_floating())
    res["control"] = _print_control(bench_control())
    if args.studies:
        res["studies"] = st = bench_thesis_sweep()
        print("studies, batched on the engine, all cores")
        print(f"  thesis sweep (126 x 3 h) {st['thesis_sweep_s']:12.1f} s "
              f"{verdict('thesis_sweep_s', st['thesis_sweep_s'])}")
        print(f"  workability table        {st['workability_table_s']:12.1f} s "
              f"{verdict('workability_table_s', st['workability_table_s'])}")
    if args.training:
        res["training"] = tr = bench_training()
        print(f"PPO, shipped YAML, validation every 50k steps ({tr['ppo_timesteps']:,} steps)")
        print(f"  learn()                  {tr['ppo_with_eval_steps_per_s']:12,.0f} env-steps/s "
              f"{verdict('ppo_with_eval_steps_per_s', tr['ppo_with_eval_steps_per_s'])}")
    _save(args.json, res)
    return res


def _print_3d(r: dict) -> dict:
    print("3-D model on the engine (MonopileCMG3D-v0, one thesis ring, heading 30 deg, s = 8)")
    print(f"  whole run, one core      {r['step3d_per_s']:12,.0f} steps/s "
          f"{verdict('step3d_per_s', r['step3d_per_s'])}")
    print(f"  gym.make                 {r['env3d_steps_per_s']:12,.0f} steps/s "
          f"{verdict('env3d_steps_per_s', r['env3d_steps_per_s'])}")
    print(f"  vector env, {r['vector3d_envs']} envs  {r['vector3d_env_steps_per_s']:12,.0f} "
          f"env-steps/s {verdict('vector3d_env_steps_per_s', r['vector3d_env_steps_per_s'])}")
    print(f"  one env's memory, 300 s / 3 h episode {r['env3d_peak_mb_300s']:6.1f} / "
          f"{r['env3d_peak_mb_3h']:.1f} MB")
    return r


def _check_json_path(ap, path) -> None:
    """``--json``: a new file, or a regular file it replaces (never a link, a folder or a
    FIFO), in a folder that can be written; checked before the measurements."""
    import os
    from pathlib import Path
    if path is None:
        return
    p = Path(path)
    if p.is_symlink() or (p.exists() and not p.is_file()):
        ap.error(f"--json {path}: exists and is not a regular file")
    if not os.access(p.parent if str(p.parent) else ".", os.W_OK | os.X_OK):
        ap.error(f"--json {path}: its folder cannot be written")


def _save(path, res) -> None:
    """Write the figures atomically (a temporary file beside it, then a rename)."""
    if path:
        import os
        tmp = f"{path}.tmp-{os.getpid()}"
        with open(tmp, "w") as fh:
            json.dump(res, fh, indent=2)
        os.replace(tmp, path)


if __name__ == "__main__":
    cli.script_main(main)
