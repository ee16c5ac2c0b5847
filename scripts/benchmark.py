#!/usr/bin/env python
"""Speed of the simulator (and, as they land, the wave runs and the environment).

Prints steps per second of the compiled RK4 step (0.05 s) for one state, looped inside numba
and called once per step from Python, and the wall time of a 3-hour run (216,000 steps).
The host is noisy: compare ratios measured in one run. ``--json PATH`` saves the figures.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from gyro_env import make_plant
from gyro_env import dynamics as dyn

THREE_HOURS = 216_000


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
    """A 3-hour run in a JONSWAP sea with the PD, wave synthesis and tables included."""
    from gyro_env.simulation import Controller, run
    plant = make_plant(submergence_m=15.0)
    pd = Controller.thesis_pd()
    run(plant, hs=2.0, tp=6.5, seed=0, duration_s=60.0, controller=pd)   # compile / cache
    t = best_of(lambda: run(plant, hs=2.0, tp=6.5, seed=0, duration_s=10800.0, controller=pd),
                repeat=2)
    return {"three_hour_wave_run_s": t}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    res = {"simulator": bench_simulator(), "waves": bench_wave_run()}
    r = res["simulator"]
    print("simulator (single state, RK4, dt 0.05 s, no waves)")
    print(f"  loop inside numba        {r['loop_steps_per_s']:12,.0f} steps/s")
    print(f"  one call per step        {r['python_call_steps_per_s']:12,.0f} steps/s")
    print(f"  3-hour run (216,000)     {r['three_hour_run_s']:12.3f} s")
    print("3-hour run in waves (Hs 2 m, Tp 6.5 s, PD, 200 components, 12 strips)")
    print(f"  synthesis + tables + run  {res['waves']['three_hour_wave_run_s']:11.3f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)
    return res


if __name__ == "__main__":
    main()
