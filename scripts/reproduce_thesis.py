#!/usr/bin/env python
"""The thesis experiment (chapter 4): Hs 2 m, Tp 5.0-8.0 s, 15 m submergence, 3-hour runs.

Systems: the thesis' four (its linear CMG: locked, passive, active PD, active PD capped at
1158 kNm) plus the physical ones (nonlinear CMG, 0.3 rad/s rate limit, +-60 deg end stops):
the PD and the passive gimbal. Every system sees the same wave trains (shared seeds).
Writes ``results.json``, ``summary.md`` and PNGs like thesis figures 4.4-4.7::

    monopile-cmg reproduce-thesis --out results/thesis            # 3 seeds x 3 h
    monopile-cmg reproduce-thesis --duration 1800 --seeds 1       # quick look
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from gyro_env import CMGConfig, SystemParams, make_plant
from gyro_env.runs.simulation import LoopController, RunSpec, run_batch
from gyro_env.runs import statistics as stats
from gyro_env.sea import waves
from gyro_env import cli
from gyro_env._util.optional import progress_bar

QUANTITIES = {"pile_angle_deg": "pile angle [deg]", "wire_angle_deg": "crane-wire angle [deg]",
              "gripper_force_kN": "gripper force [kN]"}
BATCH = 36          # runs per engine call (records of 3 h at 0.05 s: ~16 MB per run)
# thesis §4.2 / figs. 4.5-4.7: reductions against the locked CMG (best, average)
THESIS_REDUCTIONS = {
    "active": {"wire_angle_deg": {"best": 74, "average": 48},
               "gripper_force_kN": {"best": 38, "average": 17}},
    "active_capped": {"wire_angle_deg": {"average": 15}, "gripper_force_kN": {"average": 7}},
}
SYSTEMS = {
    # name: (CMG config builder, controller?, label)
    "locked": (lambda p: CMGConfig.thesis("locked"), False, "locked (not spinning)"),
    "passive": (lambda p: CMGConfig.thesis("passive"), False, "passive (thesis linear CMG)"),
    "active": (lambda p: CMGConfig.thesis("active"), True, "active PD (thesis, unlimited)"),
    "active_capped": (lambda p: CMGConfig.thesis("active", capped=True, params=p), True,
                      "active PD capped 1158 kNm (thesis)"),
    "pd_rate_limited": (lambda p: CMGConfig(model="nonlinear", mode="active"), True,
                        "PD, physical CMG (0.3 rad/s, +-60 deg)"),
    "passive_rate_limited": (lambda p: CMGConfig(model="nonlinear", mode="passive"), False,
                             "passive, physical CMG"),
}


def _specs(tp, seed, hs, submergence, systems, lever) -> list[RunSpec]:
    params = SystemParams(gravity_lever=lever)
    pd = LoopController.thesis_pd(params, submergence_m=submergence)
    out = []
    for name in systems:
        build, controlled, _ = SYSTEMS[name]
        plant = make_plant(params, submergence_m=submergence, cmg=build(params))
        out.append(RunSpec(plant, hs, tp, seed, pd if controlled else LoopController()))
    return out


def _statistics(name: str, r) -> dict:
    w = r.window(2 * r.meta["ramp_s"])
    out = {q: stats.mpm(r[q][w], r.dt) for q in QUANTITIES}
    out["max_cmg_moment_kNm"] = float(np.abs(r["cmg_moment_kNm"][w]).max())
    out["max_phidot_rad_s"] = float(np.abs(r["gimbal_rate_rad_s"][w]).max())
    if name == "locked":
        eta = r["surface_elevation_m"][w]
        out["_waves"] = {"hs_measured": stats.hs_estimate(eta, r.dt),
                         "tz_measured": stats.tz_estimate(eta, r.dt)}
    return out


def main(argv=None) -> dict:
    ap = cli.ArgumentParser(prog="monopile-cmg reproduce-thesis", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    cli.add_output_args(ap, "results/thesis")
    ap.add_argument("--hs", type=cli.positive_float, default=2.0)
    ap.add_argument("--tp", type=cli.positive_float, nargs="+", action=cli.BoundedList,
                    default=list(np.arange(5.0, 8.01, 0.5)))
    ap.add_argument("--seeds", type=cli.seeds_count, default=3,
                    help="number of wave seeds (0, 1, ...)")
    ap.add_argument("--duration", type=cli.duration_s, default=10800.0, help="s per run")
    ap.add_argument("--submergence", type=cli.nonnegative_float, default=15.0)
    ap.add_argument("--systems", nargs="+", action=cli.BoundedList, default=list(SYSTEMS), choices=list(SYSTEMS))
    ap.add_argument("--workers", type=cli.positive_int, default=os.cpu_count() or 1,
                    help="threads of the batched engine (numba)")
    ap.add_argument("--resolve-modes", action="store_true",
                    help="wave bins that resolve the locked pile's modes (half the "
                         "components on the modes' resonances; default: equal-energy bins)")
    ap.add_argument("--gravity-lever", choices=["steel_cg", "reference_point"],
                    default="steel_cg", help="the model physics (reference_point: the "
                                             "thesis' MATLAB model)")
    args = ap.parse_args(argv)
    if args.duration < 200.0:
        ap.error("--duration must be at least 200 s (the statistics skip twice the 50 s ramp)")
    cli.check_out(args, command="reproduce-thesis")
    make_plant(SystemParams(), submergence_m=args.submergence)     # a reachable depth
    with cli.output_dir(args, "reproduce-thesis") as out:
        return _run(args, out)


def _run(args, out: Path) -> dict:
    import numba
    numba.set_num_threads(min(args.workers, numba.config.NUMBA_NUM_THREADS))
    t0 = time.perf_counter()
    # every (Tp, seed, system) run in batches on the engine, in parallel over the runs
    tasks = [(float(tp), seed) for tp in args.tp for seed in range(args.seeds)]
    jobs = [(tp, seed, name, spec) for tp, seed in tasks
            for name, spec in zip(args.systems, _specs(tp, seed, args.hs, args.submergence,
                                                        args.systems, args.gravity_lever))]
    raw = {key: {} for key in tasks}
    resonance = None
    if args.resolve_modes:           # the locked pile's modes, for every system's waves
        from gyro_env.control.linear import natural_frequencies
        resonance = tuple(float(f) for f in natural_frequencies(
            SystemParams(gravity_lever=args.gravity_lever), submergence_m=args.submergence,
            mode="locked"))
    bar = progress_bar(total=len(jobs), desc="runs", unit="run")
    for j in range(0, len(jobs), BATCH):
        chunk = jobs[j:j + BATCH]
        for (tp, seed, name, _), r in zip(chunk, run_batch([c[3] for c in chunk],
                                                           duration_s=args.duration,
                                                           resonance_hz=resonance)):
            res = _statistics(name, r)
            waves_ = res.pop("_waves", None)
            raw[(tp, seed)][name] = res
            if waves_ is not None:
                raw[(tp, seed)]["_waves"] = waves_
        bar.update(len(chunk))
    bar.close()
    tps = [float(tp) for tp in args.tp]
    mean = {name: {q: [float(np.mean([raw[(tp, s)][name][q] for s in range(args.seeds)]))
                       for tp in tps] for q in list(QUANTITIES) + ["max_cmg_moment_kNm"]}
            for name in args.systems}
    spread = {name: {q: [float(np.std([raw[(tp, s)][name][q] for s in range(args.seeds)]))
                         for tp in tps] for q in QUANTITIES} for name in args.systems}
    reductions = {}
    if "locked" in mean:
        for name in args.systems:
            if name == "locked":
                continue
            reductions[name] = {}
            for q in QUANTITIES:
                r = [100.0 * (1 - a / b) for a, b in zip(mean[name][q], mean["locked"][q])]
                reductions[name][q] = {"per_tp": r, "best": max(r), "average": float(np.mean(r))}
    elapsed = time.perf_counter() - t0
    result = {"hs": args.hs, "tp": tps, "seeds": args.seeds, "duration_s": args.duration,
              "gravity_lever": args.gravity_lever,
              "wave_bins": "equal energy" if resonance is None
              else {"resolving_modes_hz": list(resonance),
                    "damping_ratio": waves.RESONANCE_DAMPING},
              "submergence_m": args.submergence, "gamma": [waves.dnv_gamma(args.hs, tp) for tp in tps],
              "mpm_mean": mean, "mpm_std_over_seeds": spread, "reductions_vs_locked_pct": reductions,
              "thesis_reductions_pct": THESIS_REDUCTIONS,
              "waves_measured": {f"{tp}": [raw[(tp, s)]["_waves"] for s in range(args.seeds)]
                                 for tp in tps} if "locked" in args.systems else {},
              "wall_time_s": elapsed}
    (out / "results.json").write_text(json.dumps(result, indent=2))
    (out / "summary.md").write_text(summary_markdown(result))
    print(summary_markdown(result))
    try:
        plots(result, out)
    except ImportError:
        print("matplotlib not installed: plots skipped")
    print(f"{len(tasks)} sea states x {len(args.systems)} systems in {elapsed:.1f} s -> {args.out}/")
    return result


def summary_markdown(res: dict) -> str:
    tps = res["tp"]
    lines = [f"# Thesis experiment: Hs {res['hs']:g} m, {res['submergence_m']:g} m submerged, "
             f"{res['duration_s']:g} s x {res['seeds']} seeds",
             "", "Gravity at the " + ("centre of gravity of the steel and the CMG (the physical "
                                      "lever)" if res.get("gravity_lever", "steel_cg") == "steel_cg"
                                      else "reference point (the thesis' MATLAB model)") + "."]
    bins = res.get("wave_bins", "equal energy")
    if bins != "equal energy":
        lines += ["", "Wave bins resolving the locked pile's modes ("
                  + ", ".join(f"{f:.3f}" for f in bins["resolving_modes_hz"])
                  + f" Hz, damping ratio {bins['damping_ratio']:g}): half the components on "
                  "their resonance curves (`--resolve-modes`)."]
    lines += ["", "MPM crane-wire angle [deg], mean over seeds:", "",
             "| system | " + " | ".join(f"Tp {tp:g}" for tp in tps) + " |",
             "|---|" + "---|" * len(tps)]
    for name, m in res["mpm_mean"].items():
        lines.append(f"| {SYSTEMS[name][2]} | " + " | ".join(f"{v:.2f}" for v in m["wire_angle_deg"]) + " |")
    lines += ["", "Reduction against the locked CMG [%] (best Tp / average over Tp), ours and the thesis':", "",
              "| system | wire angle ours | wire angle thesis | gripper force ours | gripper force thesis |",
              "|---|---|---|---|---|"]
    for name, red in res["reductions_vs_locked_pct"].items():
        th = THESIS_REDUCTIONS.get(name, {})

        def fmt(d):
            return (f"{d['best']:.0f} / {d['average']:.0f}" if "best" in d
                    else f"- / {d['average']:.0f}") if d else "-"
        lines.append(f"| {SYSTEMS[name][2]} | {fmt(red['wire_angle_deg'])} | {fmt(th.get('wire_angle_deg'))} | "
                     f"{fmt(red['gripper_force_kN'])} | {fmt(th.get('gripper_force_kN'))} |")
    lines.append("")
    return "\n".join(lines)


def plots(res: dict, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    tps = res["tp"]
    for q, fig_no in (("pile_angle_deg", "4.5"), ("wire_angle_deg", "4.6"), ("gripper_force_kN", "4.7")):
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for name, m in res["mpm_mean"].items():
            sd = res["mpm_std_over_seeds"][name][q]
            ax.errorbar(tps, m[q], yerr=sd, marker="o", ms=4, capsize=3, label=SYSTEMS[name][2],
                        ls="--" if name in ("pd_rate_limited", "passive_rate_limited") else "-")
        ax.set(xlabel="peak period Tp [s]", ylabel=f"MPM {QUANTITIES[q]}",
               title=f"MPM {QUANTITIES[q]}, Hs {res['hs']:g} m (thesis fig. {fig_no})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / f"fig4_{fig_no.split('.')[1]}_mpm_{q}.png", dpi=120)
        plt.close(fig)
    # fig 4.4: spectrum of a wave train, Tp 8 s
    train = waves.irregular_waves(res["hs"], 8.0, np.random.default_rng(0), ramp_s=0)
    eta = train.tables(0, 0.1, int(res["duration_s"] / 0.1), np.array([-1.0]))[0]
    f, s = stats.spectral_density(eta, 0.1)
    w = np.linspace(0.05, 4, 800)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(f, s, label="synthesized record (Welch)")
    ax.plot(w / (2 * math.pi), waves.jonswap(w, res["hs"], 8.0) * 2 * math.pi, "--", label="JONSWAP target")
    ax.set(xlim=(0, 0.4), xlabel="frequency [Hz]", ylabel="S [m^2/Hz]",
           title=f"Wave spectrum, Hs {res['hs']:g} m, Tp 8 s (thesis fig. 4.4)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "fig4_4_wave_spectrum.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    cli.script_main(main)
