#!/usr/bin/env python
"""Baselines versus saved agents on identical wave trains over a sea-state grid.

Default: the thesis sweep (Hs 2 m, 15 m submerged, Tp 5.0-8.0 s in 0.5 s steps) on three
held-out wave seeds (never drawn in training), 1800 s each (``--duration 10800`` for the
thesis' 3 hours), with locked, passive, PD and PD capped, plus every ``--agent`` run folder,
all under the same CMG (``--spin-momentum-scale``, ``--rate-limit``; default: the physical
CMG). Writes ``--out`` (default ``results/eval``): ``report.md`` (tables, reductions against
locked and PD, the thesis' percentages beside ours), ``summary.json`` (deterministic: the
same seeds reproduce it exactly), ``mpm_vs_tp.png``, ``timeseries.png``, ``spectra.png``.
Parallel over controllers (``--workers``, default 2), with a progress bar.

    monopile-cmg evaluate --agent ppo_thesis_cmg
    monopile-cmg evaluate --spin-momentum-scale 3 --agent ppo_3x_cmg
"""

from __future__ import annotations

import argparse
import math
import json
import sys
import time
from pathlib import Path

import numpy as np

from gyro_env import cli
from gyro_env.agents.studies.evaluation import (THESIS_TPS, check_cases, controller_specs, evaluate,
    sea_state_grid, summarize)
from gyro_env.envs.registration import env_id_for, physics_of
from gyro_env.seeds import HELD_OUT_SEED_BASE

# the thesis' own reductions of the MPM wire angle against locked (table 4.2 / section 4.3),
# linear CMG, unlimited: best and average over its sweep; for the report's comparison
THESIS_REDUCTIONS = {"PD": (74, 48), "PD capped": (None, 15)}


_LEVERS = {"steel_cg": "centre of gravity of the steel and the CMG (the physical lever)",
           "reference_point": "reference point (the thesis' MATLAB model)"}


def _pct(x):
    return "–" if x is None or not np.isfinite(x) else f"{x:.0%}"


def _fmt(x, nd=2):
    return "–" if x is None or not np.isfinite(x) else f"{x:.{nd}f}"


def write_report(res: dict, summ: dict, out: Path, elapsed_s: float | None = None) -> str:
    per_tp, avg, tps = summ["per_tp"], summ["average"], summ["tps"]
    labels = list(per_tp)
    ek = res["env_kwargs"]
    if ek.get("lowering_speed_m_s"):
        where = (f"lowering from {res['cases'][0]['submergence_m']:g} m to "
                 f"{ek['lowering_to_m']:g} m at {ek['lowering_speed_m_s']:g} m/s (winch "
                 f"acceleration {ek['lowering_accel_m_s2']:g} m/s^2, from "
                 f"{ek['lowering_delay_s']:g} s; statistics over the lowering)")
    else:
        where = f"submergence {res['cases'][0]['submergence_m']:g} m"
    lines = ["# Baselines versus agents", "",
             f"Hs {res['cases'][0]['hs']:g} m, {where}, "
             f"{len({c['seed'] for c in res['cases']})} wave seeds per Tp (held out from training: "
             f"{sorted({c['seed'] for c in res['cases']})}), {res['duration_s']:g} s per run, "
             f"the first {res['skip_s']:g} s left out. CMG: spin momentum x"
             f"{ek.get('spin_momentum_scale', 1.0):g}, rate limit "
             f"{ek.get('rate_limit') or 0.3:g} rad/s, end stops +-{ek.get('end_stop_deg', 60):g} deg "
             "(the physical limits unless stated). Every controller sees the same wave trains.", ""]
    lever = ek.get("gravity_lever", "steel_cg")
    lines += [f"Model physics: gravity at the {_LEVERS[lever]} (`{env_id_for(lever)}`).", ""]
    for c in res["controllers"]:
        tk = c.get("trained_env_kwargs") or {}
        s_tr = float(tk.get("spin_momentum_scale", 1.0))
        if c.get("kind") == "agent" and s_tr != float(ek.get("spin_momentum_scale", 1.0)):
            lines += [f"**Note:** agent {c['label']} was trained with spin momentum x{s_tr:g}; "
                      "here it runs a different CMG.", ""]
        a_lever = tk.get("gravity_lever", "steel_cg")
        if c.get("kind") == "agent" and a_lever != lever:
            lines += [f"**Note:** agent {c['label']} was trained with gravity at the "
                      f"{_LEVERS[a_lever]} (`{env_id_for(a_lever)}`) and runs in that physics, "
                      "while the other rows "
                      f"have it at the {_LEVERS[lever]}: its row is not comparable.", ""]
    lines += ["## MPM crane-wire angle (deg) per Tp", "",
              "| controller | " + " | ".join(f"Tp {t:g}" for t in tps) + " | mean | vs locked | vs PD |",
              "|---" * (len(tps) + 4) + "|"]
    for lab in labels:
        row = [per_tp[lab][f"{t:g}"]["mpm_wire_deg"] for t in tps]
        a = avg[lab]
        lines.append(f"| {lab} | " + " | ".join(_fmt(v) for v in row)
                     + f" | {_fmt(a['mpm_wire_deg'])} | {_fmt(a.get('mpm_wire_deg_vs_locked'), 3)}"
                     f" | {_fmt(a.get('mpm_wire_deg_vs_PD'), 3)} |")
    lines += ["", "*vs locked / vs PD: the mean over Tp of the per-Tp ratio of MPM wire angles.*", ""]
    lines += ["## Other responses (means over the sweep)", "",
              "| controller | MPM gripper (kN) | gripper vs PD | MPM pile (deg) | rms rate (rad/s) "
              "| max rate | at rate limit | at end stop | rms moment (kNm) |",
              "|---|---|---|---|---|---|---|---|---|"]
    for lab in labels:
        a = avg[lab]
        lines.append(f"| {lab} | {_fmt(a['mpm_gripper_kN'], 0)} | {_fmt(a.get('mpm_gripper_kN_vs_PD'), 3)}"
                     f" | {_fmt(a['mpm_pile_deg'])} | {_fmt(a['rms_rate_rad_s'], 3)}"
                     f" | {_fmt(a['max_rate_rad_s'], 3)} | {_pct(a['time_at_rate_limit'])}"
                     f" | {_pct(a['time_at_end_stop'])} | {_fmt(a['rms_moment_kNm'], 0)} |")
    if "bound" in per_tp:
        lines += ["", "## Between the locked CMG (0 %) and the clairvoyant bound (100 %)", "",
                  "The bound is the best any controller could do with this CMG and these limits "
                  "(gyro_env/runs/bound.py): the moment history that knows the waves in advance, "
                  "re-simulated in the nonlinear simulator.", "",
                  "| controller | " + " | ".join(f"Tp {t:g}" for t in tps) + " | mean |",
                  "|---" * (len(tps) + 2) + "|"]
        for lab in labels:
            row = [per_tp[lab][f"{t:g}"].get("position_locked_to_bound", np.nan) for t in tps]
            lines.append(f"| {lab} | " + " | ".join(f"{100 * v:.0f} %" for v in row)
                         + f" | {100 * np.mean(row):.0f} % |")
        lin = [per_tp["bound"][f"{t:g}"].get("mpm_wire_linear_deg", np.nan) for t in tps]
        res_ = [per_tp["bound"][f"{t:g}"]["mpm_wire_deg"] for t in tps]
        lines += ["", "Bound, linear prediction vs re-simulated MPM wire angle (deg): "
                  + ", ".join(f"Tp {t:g}: {a:.2f} / {b:.2f}" for t, a, b in zip(tps, lin, res_)) + "."]
    has_locked = any(np.isfinite(per_tp[lab][f"{t:g}"].get("mpm_wire_deg_vs_locked", np.nan))
                     for lab in labels for t in tps)
    if has_locked:
        lines += ["", "## Reductions of the MPM wire angle against locked", "",
                  "| controller | best | average | thesis (linear CMG, no limits): best / "
                  "average |", "|---|---|---|---|"]
    for lab in labels if has_locked else ():
        r = [1 - per_tp[lab][f"{t:g}"].get("mpm_wire_deg_vs_locked", np.nan) for t in tps]
        th = THESIS_REDUCTIONS.get(lab)
        ths = "–" if th is None else " / ".join("–" if v is None else f"{v} %" for v in th)
        lines.append(f"| {lab} | {100 * max(r):.0f} % | {100 * np.mean(r):.0f} % | {ths} |")
    if has_locked:
        lines += ["", "The thesis' percentages are for its linear CMG without rate limit, end "
                  "stops or sin(phi): an upper bound, not a machine (docs/model.md, The CMG). "
                  "Ours are under the limits above."]
    lines.append("")
    for name, cap in (("mpm_vs_tp.png", "MPM wire angle against Tp"),
                      ("timeseries.png", "time-series excerpt (first case shown)"),
                      ("spectra.png", "response spectra of the wire angle")):
        lines.append(f"![{cap}]({name})")
        lines.append("")
    if elapsed_s is not None:
        lines.append(f"Run time: {elapsed_s:.0f} s.")
    text = "\n".join(lines) + "\n"
    (out / "report.md").write_text(text)
    return text


def plots(res: dict, summ: dict, out: Path, series_case: int) -> None:
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the evaluation plots")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from gyro_env.runs.statistics import spectral_density

    tps = summ["tps"]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for lab, rows in summ["per_tp"].items():
        ax[0].plot(tps, [rows[f"{t:g}"]["mpm_wire_deg"] for t in tps], "o-", label=lab)
        ax[1].plot(tps, [rows[f"{t:g}"]["mpm_gripper_kN"] for t in tps], "o-", label=lab)
    ax[0].set_ylabel("MPM wire angle (deg)")
    ax[1].set_ylabel("MPM gripper force (kN)")
    for a in ax:
        a.set_xlabel("Tp (s)")
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "mpm_vs_tp.png", dpi=110)
    plt.close(fig)

    case = res["cases"][series_case]
    fig, ax = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    dt = 0.1
    for c in res["controllers"]:
        s = c.get("series")
        if not s:
            continue
        t = np.arange(len(s["wire_angle_deg"])) * dt
        sl = slice(int(300 / dt), int(420 / dt))
        ax[0].plot(t[sl], np.asarray(s["wire_angle_deg"])[sl], lw=1, label=c["label"])
        ax[1].plot(t[sl], np.asarray(s["gimbal_angle_deg"])[sl], lw=1, label=c["label"])
        ax[2].plot(t[sl], np.asarray(s["cmg_moment_kNm"])[sl], lw=1, label=c["label"])
    ax[0].set_ylabel("wire angle (deg)")
    ax[1].set_ylabel("gimbal offset (deg)")
    ax[2].set_ylabel("CMG moment (kNm)")
    ax[2].set_xlabel("time (s)")
    ax[0].legend(fontsize=8, ncol=3)
    fig.suptitle(f"Hs {case['hs']:g} m, Tp {case['tp']:g} s, seed {case['seed']}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "timeseries.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    for c in res["controllers"]:
        s = c.get("series")
        if not s:
            continue
        x = np.asarray(s["wire_angle_deg"])[int(res["skip_s"] / dt):]
        f, p = spectral_density(x, dt)
        ax.semilogy(f, p, lw=1, label=c["label"])
    ax.set_xlim(0, 0.5)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("PSD of wire angle (deg²/Hz)")
    ax.set_title(f"Hs {case['hs']:g} m, Tp {case['tp']:g} s, seed {case['seed']}", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "spectra.png", dpi=110)
    plt.close(fig)


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg evaluate", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--agent", action="append", default=[], metavar="AGENT",
                    help="a shipped agent's name (monopile-cmg agents) or an agent folder "
                         "(repeatable)")
    ap.add_argument("--baselines", default="locked,passive,PD,PD capped",
                    help="comma-separated subset of: locked, passive, PD, PD capped, or any "
                         "registered controller's kind (pd_scheduled, lqr, mpc, a plugin's)")
    ap.add_argument("--plugin", action="append", default=[], metavar="MODULE",
                    help="import this module first (it registers controllers or spectra)")
    ap.add_argument("--tp", type=cli.positive_float, nargs="+", action=cli.BoundedList, default=list(THESIS_TPS),
                    help="peak periods, s")
    ap.add_argument("--hs", type=cli.positive_float, default=2.0, help="significant wave height, m")
    ap.add_argument("--submergence", type=cli.nonnegative_float, default=15.0, help="m")
    ap.add_argument("--seeds", type=cli.seeds_count, default=3, help="wave seeds per Tp")
    ap.add_argument("--seed-base", type=cli.nonnegative_int, default=HELD_OUT_SEED_BASE,
                    help="first wave seed (default 2^30: never drawn in training); the seeds "
                         "are seed-base, seed-base + 1, ...")
    ap.add_argument("--duration", type=cli.duration_s, default=None,
                    help=f"seconds per run (at least {MIN_DURATION_S:g}; default 1800, or the "
                         "lowering's length with --lowering)")
    ap.add_argument("--lowering", type=cli.positive_float, default=None, metavar="SPEED",
                    help="the lowering case instead of a fixed submergence: the winch pays out "
                         "at SPEED m/s from --lowering-from to --lowering-to, starting once "
                         "the waves are up (40 s)")
    ap.add_argument("--lowering-from", type=cli.nonnegative_float, default=1.0,
                    help="m (default 1: the pile bottom just in the splash zone)")
    ap.add_argument("--lowering-to", type=cli.positive_float, default=30.0, help="m")
    ap.add_argument("--spin-momentum-scale", type=cli.positive_float, default=1.0)
    ap.add_argument("--rate-limit", type=cli.positive_float, default=None,
                    help="rad/s (default: 0.3)")
    phys = ap.add_mutually_exclusive_group()
    phys.add_argument("--env", type=cli.env_id, default=None, metavar="ENV_ID",
                      help="the env the baselines run in: MonopileCMG-v1 (today's physics) or "
                           "MonopileCMG-v0 (the thesis' model); default: the agents' own if "
                           "they agree on one, else MonopileCMG-v1")
    phys.add_argument("--gravity-lever", choices=["steel_cg", "reference_point"], default=None,
                      help="the same by the model physics (SystemParams.gravity_lever)")
    ap.add_argument("--workers", type=cli.positive_int, default=2)
    ap.add_argument("--bound", action="store_true",
                    help="add the clairvoyant bound (gyro_env.runs.bound) per case: ~20 s each")
    cli.add_output_args(ap, "results/eval")
    args = ap.parse_args(argv)
    if args.lowering is not None:
        if args.bound:
            ap.error("--bound is for a fixed submergence; it does not model the lowering")
        if args.lowering_to <= args.lowering_from:
            ap.error("--lowering-to must be deeper than --lowering-from")
        if args.duration is None:
            args.duration = max(MIN_DURATION_S, float(math.ceil(SKIP_S + lowering_time_s(args) + 10.0)))
    elif args.duration is None:
        args.duration = 1800.0
    if not MIN_DURATION_S <= args.duration <= MAX_DURATION_S:
        ap.error(f"--duration must be within [{MIN_DURATION_S:g}, {MAX_DURATION_S:g}] s (the "
                 f"first {SKIP_S:g} s are left out of the statistics)")
    cli.check_out(args, command="evaluate")
    return args


MIN_DURATION_S = 100.0
MAX_DURATION_S = 1e6          # MonopileCMG-v1's longest episode (episode_s)
from gyro_env.defaults import ENV_MPM_SKIP_S  # noqa: E402

SKIP_S = ENV_MPM_SKIP_S
LOWERING_ACCEL_M_S2 = 0.1


def lowering_time_s(args) -> float:
    """How long the winch takes from --lowering-from to --lowering-to (ramps included)."""
    from gyro_env.physics.lowering import lowering_time_s as winch_time_s
    return winch_time_s(args.lowering_from, args.lowering_to, args.lowering,
                        LOWERING_ACCEL_M_S2)


def prepare(args):
    """Everything checked before any simulation: controllers (agents loaded), sea states
    (each case accepted by the environment), CMG settings, the bound's solver."""
    cli.import_plugins(args.plugin)
    specs = controller_specs(args.baselines, args.agent)
    lever = args.gravity_lever
    if args.env is not None:
        lever = physics_of(args.env)["gravity_lever"]
    if lever is None:
        from gyro_env.params import SystemParams
        levers = {s.gravity_lever for s in specs if s.kind == "agent"}
        lever = levers.pop() if len(levers) == 1 else SystemParams().gravity_lever
    start = args.submergence if args.lowering is None else args.lowering_from
    cases = sea_state_grid(args.tp, hs=args.hs, n_seeds=args.seeds,
                           submergence_m=start, seed_base=args.seed_base)
    env_kwargs = {"spin_momentum_scale": args.spin_momentum_scale, "gravity_lever": lever}
    if args.lowering is not None:
        env_kwargs.update(lowering_speed_m_s=args.lowering, lowering_to_m=args.lowering_to,
                          lowering_accel_m_s2=LOWERING_ACCEL_M_S2, lowering_delay_s=SKIP_S)
        from gyro_env.envs.monopile import engine_config
        engine_config(**env_kwargs)                        # the lowering's own checks
    if args.rate_limit is not None:
        env_kwargs["rate_limit"] = args.rate_limit
    check_cases(cases, env_kwargs)
    return specs, cases, env_kwargs


def main(argv=None) -> dict:
    args = parse(argv)
    specs, cases, env_kwargs = prepare(args)
    show = min(range(len(cases)), key=lambda i: abs(cases[i].tp - 6.5))
    with cli.output_dir(args, "evaluate") as out:
        t0 = time.perf_counter()
        res = evaluate(specs, cases, duration_s=args.duration, env_kwargs=env_kwargs,
                       workers=args.workers, keep_series=show, bound=args.bound,
                       skip_s=SKIP_S)
        summ = summarize(res)
        elapsed = time.perf_counter() - t0
        series = {c["label"]: c.pop("series", None) for c in res["controllers"]}
        summary = {"settings": {k: res[k] for k in ("cases", "duration_s", "skip_s", "env_id",
                                                    "env_kwargs")},
                   "controllers": res["controllers"], "per_tp": summ["per_tp"],
                   "average": summ["average"]}
        (out / "summary.json").write_text(json.dumps(summary, indent=1, sort_keys=True))
        for c in res["controllers"]:
            c["series"] = series[c["label"]]
        try:
            plots(res, summ, out, show)
        except ImportError as exc:
            print(f"plots skipped: {exc}", file=sys.stderr)
        text = write_report(res, summ, out, elapsed)
    print(text)
    print(f"wrote {args.out}/report.md, summary.json and the plots in {elapsed:.0f} s")
    return summary


if __name__ == "__main__":
    cli.script_main(main)
