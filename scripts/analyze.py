#!/usr/bin/env python
"""Linear analysis of the thesis model: table 3.2, figures 3.4/3.5 and 3.16-3.19, PD gains.

Writes PNGs and ``analysis.json`` to the output folder and prints a short table::

    monopile-cmg analyze --out results/analysis
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from gyro_env import SystemParams, cli
from gyro_env.params import max_submergence_m
from gyro_env.control.linear import bode, closed_loop_pd, linear_model, natural_frequencies, tune_pd

THESIS_TABLE_3_2 = {"no gripper": (22.0, 5.82), "gripper": (7.00, 1.31)}
THESIS_PD = {"plant_gain_db": -87.8, "kp": 8.18e3, "kd": 1.30e4, "phase_margin_deg": 39.8}


def table_3_2() -> dict:
    out = {}
    for name, kg in (("no gripper", 0.0), ("gripper", 10e6)):
        p = SystemParams(water=False, cmg=False, gripper_stiffness=kg)
        f = natural_frequencies(p, wire_length_m=75.0)
        out[name] = {"periods_s": [1 / f[0], 1 / f[1]], "thesis_periods_s": THESIS_TABLE_3_2[name],
                     "heave_hz": f[2]}
    return out


LEVERS = ("steel_cg", "reference_point")
LEVER_LABEL = {"steel_cg": "gravity at the steel CG", "reference_point": "at the reference point"}
THESIS_ORCAFLEX_GAP = 0.12      # thesis §3.3.2: OrcaFlex's frequencies up to 12 % lower


def frequency_sweep(wire_lengths: np.ndarray) -> dict:
    """Modes 1 and 2 against the wire length, for both gravity levers (the physical one and
    the thesis' MATLAB model's)."""
    res = {"wire_length_m": wire_lengths.tolist()}
    for lever in LEVERS:
        p = SystemParams(gravity_lever=lever)
        res[lever] = {}
        for mode in ("locked", "active"):
            f = np.array([natural_frequencies(p, wire_length_m=L, mode=mode)[:2]
                          for L in wire_lengths])
            key = "locked" if mode == "locked" else "spinning"
            res[lever][key] = {"f1_hz": f[:, 0].tolist(), "f2_hz": f[:, 1].tolist()}
    return res


def lever_gap(submergences=(5.0, 15.0, 30.0)) -> dict:
    """The locked first mode with either lever and how much lower the physical one is."""
    out = {}
    for d in submergences:
        ref = natural_frequencies(SystemParams(gravity_lever="reference_point"),
                                  submergence_m=d, mode="locked")[0]
        phys = natural_frequencies(SystemParams(), submergence_m=d, mode="locked")[0]
        out[f"{d:g}"] = {"reference_point_hz": ref, "steel_cg_hz": phys,
                         "lower_by": 1.0 - phys / ref}
    return out


def main(argv=None) -> dict:
    ap = cli.ArgumentParser(prog="monopile-cmg analyze", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    cli.add_output_args(ap, "results/analysis")
    ap.add_argument("--submergence", type=cli.positive_float, default=15.0,
                    help="tuning case, m submerged")
    ap.add_argument("--crossover-hz", type=cli.positive_float, default=0.3)
    args = ap.parse_args(argv)
    deepest = max_submergence_m(SystemParams())
    if args.submergence > deepest:
        ap.error(f"--submergence must be at most {deepest:.1f} m (the pile's top stays above "
                 "the water, its bottom above the sea bed)")
    if args.crossover_hz > 2.0:
        ap.error("--crossover-hz must be at most 2 Hz (the PD's crossover lies between the "
                 "pile's modes, 0.1-0.4 Hz)")
    cli.check_out(args, command="analyze")
    with cli.output_dir(args, "analyze") as out:
        return _analyze(args, out)


def _analyze(args, out: Path) -> dict:
    t0 = time.perf_counter()

    tab = table_3_2()
    sweep = frequency_sweep(np.arange(69.0, 99.5, 1.0))
    pd = tune_pd(SystemParams(), submergence_m=args.submergence, crossover_hz=args.crossover_hz)
    thesis_model = SystemParams(gravity_lever="reference_point")
    pd_ref = tune_pd(thesis_model, submergence_m=args.submergence,
                     crossover_hz=args.crossover_hz)
    f15_locked = natural_frequencies(submergence_m=15.0, mode="locked")
    f15_spin = natural_frequencies(submergence_m=15.0)
    r15_locked = natural_frequencies(thesis_model, submergence_m=15.0, mode="locked")
    r15_spin = natural_frequencies(thesis_model, submergence_m=15.0)
    gap = lever_gap()
    result = {"table_3_2": tab, "frequency_sweep": sweep, "pd": pd,
              "pd_reference_point": pd_ref, "thesis_pd": THESIS_PD, "lever_gap": gap,
              "thesis_orcaflex_gap": THESIS_ORCAFLEX_GAP,
              "modes_15m_hz": {"locked": f15_locked.tolist(), "spinning": f15_spin.tolist()},
              "modes_15m_hz_reference_point": {"locked": r15_locked.tolist(),
                                               "spinning": r15_spin.tolist()}}
    (out / "analysis.json").write_text(json.dumps(result, indent=2))

    print("Table 3.2 (in air, 75 m wire, no CMG)      ours      thesis")
    for name, r in tab.items():
        for k in range(2):
            print(f"  {name:11s} mode {k + 1} period [s]  {r['periods_s'][k]:7.3f}  {r['thesis_periods_s'][k]:7.2f}")
    for label, lo, sp in (("steel CG (default)", f15_locked, f15_spin),
                          ("reference point", r15_locked, r15_spin)):
        print(f"Modes at 15 m [Hz], gravity at the {label:18s}: locked {lo[0]:.3f}, "
              f"{lo[1]:.3f}; spinning {sp[0]:.3f}, {sp[1]:.3f}   (thesis ~0.13, ~0.21, ~0.32)")
    print("Locked first mode [Hz]    reference point   steel CG   lower by   "
          f"(thesis: OrcaFlex up to {THESIS_ORCAFLEX_GAP:.0%} below MATLAB)")
    for d, g in gap.items():
        print(f"  {d:>4s} m submerged        {g['reference_point_hz']:10.4f} "
              f"{g['steel_cg_hz']:10.4f} {g['lower_by']:9.1%}")
    print("PD tuning at 15 m, f_c = 0.3 Hz       steel CG   ref. point    thesis")
    for k, unit in (("plant_gain_db", "dB"), ("kp", "N m/rad"), ("kd", "N m s/rad"),
                    ("phase_margin_deg", "deg")):
        print(f"  {k:18s} [{unit:9s}] {pd[k]:10.4g} {pd_ref[k]:10.4g} {THESIS_PD[k]:10.4g}")

    try:
        _plots(out, sweep, pd)
    except ImportError:
        print('matplotlib not installed: plots skipped (pip install "monopile-cmg[plot]")')
    print(f"wrote {args.out}/ in {time.perf_counter() - t0:.1f} s")
    return result


def _plots(out: Path, sweep: dict, pd: dict) -> None:
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the analysis plots")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    L = np.array(sweep["wire_length_m"])
    for k, fig_no in ((1, "3.4"), (2, "3.5")):
        fig, ax = plt.subplots(figsize=(6, 4))
        for lever, ls in (("steel_cg", "-"), ("reference_point", "--")):
            for key, mk, col in (("locked", "o", "C0"), ("spinning", "s", "C1")):
                ax.plot(L, sweep[lever][key][f"f{k}_hz"], ls + mk, color=col, ms=3,
                        label=f"CMG {key}, {LEVER_LABEL[lever]}")
        ax.set(xlabel="unstretched wire length [m]", ylabel=f"natural frequency {k} [Hz]",
               title=f"Mode {k} against wire length (thesis fig. {fig_no})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        sec = ax.secondary_xaxis("top", functions=(lambda x: x - 70.0, lambda s: s + 70.0))
        sec.set_xlabel("submergence [m] (approx.)")
        fig.tight_layout()
        fig.savefig(out / f"fig3_{3 + k}_mode{k}_vs_wire.png", dpi=120)
        plt.close(fig)

    f = np.logspace(-2, 0.3, 800)

    def bode_fig(curves, inp, outp, title, fname):
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
        for label, sys in curves:
            mag, ph = bode(sys, inp, outp, f)
            a1.semilogx(f, mag, label=label)
            a2.semilogx(f, ph, label=label)
        a1.set(ylabel="magnitude [dB]", title=title)
        a2.set(xlabel="frequency [Hz]", ylabel="phase [deg]")
        for a in (a1, a2):
            a.grid(alpha=0.3, which="both")
        a1.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / fname, dpi=120)
        plt.close(fig)

    bode_fig([(f"{d:g} m submerged", linear_model(submergence_m=d)) for d in (5, 15, 30)],
             "M_theta", "theta", "M_theta -> theta, spinning CMG (thesis fig. 3.16)",
             "fig3_16_bode_submergence.png")
    base = SystemParams()
    bode_fig([(f"{r:g} rpm", linear_model(dataclasses.replace(base, spin_rpm=r), submergence_m=15,
                                          mode="active" if r > 0 else "locked"))
              for r in (0, 1000, 2000, 3000)],
             "M_theta", "theta", "M_theta -> theta at 15 m, spin rate (thesis fig. 3.17)",
             "fig3_17_bode_spin.png")
    sys15 = linear_model(submergence_m=15)
    cl = closed_loop_pd(sys15, pd["kp"], pd["kd"])
    bode_fig([("MP + CMG (open)", sys15), ("with PD (closed loop)", cl)], "M_phi", "phi",
             "M_phi -> phi at 15 m (thesis fig. 3.18)", "fig3_18_bode_gimbal.png")
    bode_fig([("CMG locked", linear_model(submergence_m=15, mode="locked")),
              ("CMG passive", sys15), ("CMG with PD", cl)], "M_theta", "theta",
             "M_theta -> theta at 15 m with the PD (thesis fig. 3.19)", "fig3_19_bode_pd.png")


if __name__ == "__main__":
    from gyro_env import cli
    cli.script_main(main)
