#!/usr/bin/env python
"""Workability and CMG sizing: the largest workable Hs per Tp for each controller and CMG.

Default: the thesis CMG, locked / passive / PD, Tp 5.0-8.0 s (the DNV range for Hs about
2 m), 15 m submergence, MPM crane-wire angle limit 2.0 deg, 3 held-out wave seeds of
1200 s each; a bracketing root search on Hs per (Tp, seed) (agents/studies/workability.py).
Writes ``--out`` (default ``results/workability``): ``workability.md`` (the table, the
gain in workable Hs against locked, the spread over seeds), ``workability.png`` (the
diagram: Hs limit against Tp per controller) and ``workability.json``; the run time is
printed. ``--sizing`` adds the CMG design axis (spin-momentum scales ``--scales``,
nutation-rate limits ``--rate-limits``) for PD and passive: ``sizing.png`` (mean workable
Hs against spin momentum) and the momentum needed for ``--target-gain``, with the ring's
mass and dimensions beside each size and the CMG's power: the PD's gimbal drive (peak and RMS
``M_phi * phidot`` in its most demanding workable sea states), the spin motor's holding power
(windage and bearings) and spin-up power (gyro_env.agents.studies.cmg_power, assumptions there). ``--backend ray`` runs the tasks on Ray
(``--ray-address`` for a cluster, a local Ray otherwise); the same seeds give the same table.

    monopile-cmg workability                           # the default table (a few minutes)
    monopile-cmg workability --sizing --scales 0.25 0.5 1 2 3 5
    monopile-cmg workability --submergence 5 15 25 --limit 3.0 --gripper-limit 6000
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from gyro_env import cli
from gyro_env.agents.studies.evaluation import BASELINES, check_cases, controller_specs, Case
from gyro_env.agents.studies.workability import (DEFAULT_TPS, WorkabilityTask, censored_cell,
    check_ray_address, ring_for_scale, workability)


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg workability", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--controllers", default="locked,passive,PD",
                    help="comma-separated baselines: locked, passive, PD, PD capped")
    ap.add_argument("--agent", action="append", default=[], metavar="AGENT",
                    help="a shipped agent's name or an agent folder (repeatable)")
    ap.add_argument("--tp", type=cli.positive_float, nargs="+", action=cli.BoundedList, default=list(DEFAULT_TPS))
    ap.add_argument("--limit", type=cli.positive_float, default=2.0,
                    help="MPM wire-angle limit, deg")
    ap.add_argument("--gripper-limit", type=cli.positive_float, default=None,
                    help="MPM gripper-force limit, kN")
    ap.add_argument("--seeds", type=cli.seeds_count, default=3)
    ap.add_argument("--duration", type=cli.duration_s, default=1200.0)
    ap.add_argument("--submergence", type=cli.nonnegative_float, nargs="+", action=cli.BoundedList, default=[15.0])
    ap.add_argument("--sizing", action="store_true", help="add the CMG design axis (PD, passive)")
    ap.add_argument("--scales", type=cli.positive_float, nargs="+", action=cli.BoundedList,
                    default=[0.25, 0.5, 1.0, 2.0, 3.0, 5.0])
    ap.add_argument("--rate-limits", type=cli.positive_float, nargs="+", action=cli.BoundedList, default=[0.3])
    ap.add_argument("--target-gain", type=cli.positive_float, default=1.0,
                    help="sizing: workable-Hs gain over locked to size the CMG for")
    ap.add_argument("--backend", choices=["local", "ray"], default="local")
    ap.add_argument("--ray-address", default=None,
                    help="host:port of a Ray head (checked within 10 s)")
    ap.add_argument("--workers", type=cli.positive_int, default=2)
    cli.add_output_args(ap, "results/workability")
    args = ap.parse_args(argv)
    cli.check_out(args, command="workability")
    if args.duration < 100.0:
        ap.error("--duration must be at least 100 s")
    if args.ray_address and args.backend != "ray":
        ap.error("--ray-address needs --backend ray")
    return args


def build_tasks(args) -> list[WorkabilityTask]:
    common = dict(tps=tuple(args.tp), n_seeds=args.seeds, duration_s=args.duration,
                  limit_deg=args.limit, gripper_limit_kN=args.gripper_limit)
    tasks = [WorkabilityTask(spec, submergence_m=sub, **common)
             for sub in args.submergence
             for spec in controller_specs(args.controllers, args.agent)]
    if args.sizing:
        by = {b.label: b for b in BASELINES}
        for rate in args.rate_limits:
            for scale in args.scales:
                for name in ("passive", "PD"):
                    t = WorkabilityTask(by[name], submergence_m=args.submergence[0],
                                        spin_momentum_scale=scale, rate_limit=rate, **common)
                    if t.key not in {x.key for x in tasks} and not (scale == 1.0 and rate == 0.3):
                        tasks.append(t)
    return tasks


def table(results, tps, submergence) -> list[str]:
    lines = []
    for sub in submergence:
        rows = [r for r in results if r["task"]["submergence_m"] == sub
                and r["task"]["spin_momentum_scale"] == 1.0 and r["task"]["rate_limit"] is None]
        locked = next((r for r in rows if r["label"] == "locked"), None)
        lines += [f"### Submergence {sub:g} m: workable Hs (m), mean ± std over seeds", "",
                  "| controller | " + " | ".join(f"Tp {t:g}" for t in tps) + " | mean | mean vs locked |",
                  "|---" * (len(tps) + 3) + "|"]
        for r in rows:
            cells = []
            for j in range(len(tps)):
                cells.append(censored_cell(f"{r['hs_limit_mean'][j]:.2f} ± "
                                           f"{r['hs_limit_std'][j]:.2f}",
                                           r["censored_low"][j], r["censored_high"][j]))
            mean = float(np.mean(r["hs_limit_mean"]))
            gain = "–" if locked is None else \
                f"{100 * (mean / np.mean(locked['hs_limit_mean']) - 1):+.0f} %"
            lines.append(f"| {r['label']} | " + " | ".join(cells) + f" | {mean:.2f} | {gain} |")
        lines.append("")
    return lines


def diagram(results, tps, out: Path, limit: float) -> None:
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the workability plots")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r in results:
        if r["task"]["spin_momentum_scale"] != 1.0 or r["task"]["rate_limit"] is not None:
            continue
        lab = r["label"] + ("" if len({x["task"]["submergence_m"] for x in results}) == 1
                            else f", {r['task']['submergence_m']:g} m")
        ax.errorbar(tps, r["hs_limit_mean"], yerr=r["hs_limit_std"], marker="o", capsize=3,
                    label=lab)
    ax.set_xlabel("peak period Tp (s)")
    ax.set_ylabel("workable Hs (m)")
    ax.set_title(f"Workability: MPM crane-wire angle <= {limit:g} deg "
                 "(below each line: workable)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "workability.png", dpi=110)
    plt.close(fig)


def sizing_power(results, args) -> dict:
    """Per (rate limit, scale): the PD's gimbal-drive power in its most demanding workable
    sea states (Hs = its workable Hs at each Tp, first held-out seed) and the spin motor's
    holding and spin-up power (gyro_env.agents.studies.cmg_power: assumptions there), the bearings
    loaded by the PD's mean moment."""
    from gyro_env.agents.studies.cmg_power import drive_power, power_summary, size_power
    sub = args.submergence[0]
    out = {}
    for r in results:
        tk = r["task"]
        if r["label"] != "PD" or tk["submergence_m"] != sub:
            continue
        rate = tk["rate_limit"] if tk["rate_limit"] is not None else 0.3
        scale = tk["spin_momentum_scale"]
        states = [(round(float(h), 3), float(tp)) for h, tp in zip(r["hs_limit_mean"], tk["tps"])
                  if h >= 0.1]
        if not states:
            continue
        from gyro_env.agents.studies.evaluation import ControllerSpec
        rows = drive_power(ControllerSpec(**{**tk["controller"],
                                             "options": tuple(tk["controller"]["options"])}),
                           states, spin_momentum_scale=scale, duration_s=args.duration,
                           submergence_m=sub)
        m = power_summary(rows)
        out[(rate, scale)] = {"drive": m, "per_sea_state": rows,
                              "spin": size_power(None, scale, m["mean_abs_moment_kNm"])}
    return out


def sizing(results, args, out: Path, power: dict | None = None) -> list[str]:
    power = power or {}
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the workability plots")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sub = args.submergence[0]
    locked = next(r for r in results if r["label"] == "locked"
                  and r["task"]["submergence_m"] == sub and r["task"]["spin_momentum_scale"] == 1.0)
    base = float(np.mean(locked["hs_limit_mean"]))
    lines = ["## CMG sizing", "",
             f"Mean workable Hs over Tp {', '.join(f'{t:g}' for t in args.tp)} s against the spin "
             f"momentum (locked CMG: {base:.2f} m). Ring: the thesis ring spun faster, or at "
             "2000 rpm a geometrically similar ring (dimensions x scale^(1/5)).", "",
             "| scale | H_s (kNms) | max moment (kNm) | rate limit (rad/s) | passive Hs (m) | PD Hs (m) "
             "| PD vs locked | same ring: rpm, rim speed | scaled ring: outer radius, thickness, mass "
             "| PD drive: peak, RMS (kW) | spin motor holding: same ring, scaled ring (kW) "
             "| spin-up in 1 h: same, scaled (kW) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    need = {}
    for rate in args.rate_limits:
        curves = {}
        for name in ("passive", "PD"):
            pts = []
            for r in results:
                tk = r["task"]
                rl = tk["rate_limit"] if tk["rate_limit"] is not None else 0.3
                if r["label"] == name and tk["submergence_m"] == sub and abs(rl - rate) < 1e-12:
                    pts.append((tk["spin_momentum_scale"], float(np.mean(r["hs_limit_mean"]))))
            pts.sort()
            curves[name] = pts
            ring = [ring_for_scale(s) for s, _ in pts]
            ax.plot([g["spin_momentum_kNms"] for g in ring], [h for _, h in pts], "o-",
                    label=f"{name}, rate limit {rate:g} rad/s")
        ax_pts = dict(curves["PD"])
        for s, h_p in curves["passive"]:
            g = ring_for_scale(s)
            h_pd = ax_pts.get(s, float("nan"))
            pw = power.get((rate, s))
            if pw:
                dm, sp = pw["drive"], pw["spin"]
                extra = (f" | {dm['peak_kW']:.0f}, {dm['rms_kW']:.0f} "
                         f"| {sp['same_ring']['hold_kW']:.0f}, {sp['scaled_ring']['hold_kW']:.0f} "
                         f"| {sp['same_ring']['spin_up_kW']:.0f}, {sp['scaled_ring']['spin_up_kW']:.0f} |")
            else:
                extra = " | – | – | – |"
            lines.append(f"| {s:g} | {g['spin_momentum_kNms']:.0f} | {g['max_moment_kNm'] * rate / 0.3:.0f} "
                         f"| {rate:g} | {h_p:.2f} | {h_pd:.2f} | {100 * (h_pd / base - 1):+.0f} % "
                         f"| {g['same_ring_rpm']:.0f} rpm, {g['same_ring_rim_speed_m_s']:.0f} m/s "
                         f"| {g['scaled_ring_outer_radius_m']:.2f} m, {g['scaled_ring_thickness_m']:.2f} m, "
                         f"{g['scaled_ring_mass_t']:.1f} t" + extra)
        # the momentum for the target gain, by interpolation along the PD curve
        s_arr = np.array([s for s, _ in curves["PD"]])
        g_arr = np.array([h for _, h in curves["PD"]]) / base - 1
        ok = np.flatnonzero(g_arr >= args.target_gain)
        if ok.size and ok[0] > 0:
            j = ok[0]
            need[rate] = float(np.interp(args.target_gain, g_arr[j - 1:j + 1], s_arr[j - 1:j + 1]))
        elif ok.size:
            need[rate] = -float(s_arr[0])              # reached at the smallest size swept
        else:
            need[rate] = None
    ax.axhline(base, color="k", ls="--", lw=1, label="locked")
    ax.axhline(base * (1 + args.target_gain), color="grey", ls=":", lw=1,
               label=f"locked +{100 * args.target_gain:.0f} %")
    ax.set_xscale("log")
    ax.set_xlabel("spin momentum H_s (kNms)")
    ax.set_ylabel("mean workable Hs (m)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "sizing.png", dpi=110)
    plt.close(fig)
    lines.append("")
    for rate, s in need.items():
        if s is None:
            lines.append(f"At {rate:g} rad/s no size in the sweep reaches +{100 * args.target_gain:.0f} % "
                         "workable Hs with the PD.")
        elif s < 0:
            lines.append(f"At {rate:g} rad/s already the smallest size swept ({-s:g} x) gives "
                         f"+{100 * args.target_gain:.0f} % workable Hs with the PD.")
        else:
            g = ring_for_scale(s)
            lines.append(f"For +{100 * args.target_gain:.0f} % workable Hs with the PD at {rate:g} rad/s: "
                         f"about {s:.1f} x the thesis' spin momentum ({g['spin_momentum_kNms']:.0f} kNms; "
                         f"the same ring at {g['same_ring_rpm']:.0f} rpm, or a {g['scaled_ring_mass_t']:.1f} t "
                         f"ring of {g['scaled_ring_outer_radius_m']:.2f} m outer radius at 2000 rpm).")
    lines.append("")
    if power:
        lines.append("Power (gyro_env.agents.studies.cmg_power): the PD's gimbal drive `M_phi * phidot` in "
                     "its most demanding workable sea states (Hs = its workable Hs at each Tp, one "
                     "wave seed; the largest over Tp); the spin motor's holding power against "
                     "windage (air at 1 atm in the housing: a vacuum housing cuts it) and bearing "
                     "friction (assumed bearings), and the power to spin up in 1 h. The same ring "
                     "spun faster has a rim stress of rho v^2: 0.78 GPa at 2000 rpm, x scale^2 "
                     "beyond: only the scaled (heavier) ring is credible above the thesis size.")
        lines.append("")
    lines.append("![sizing](sizing.png)")
    return lines


def main(argv=None) -> list[dict]:
    args = parse(argv)
    tasks = build_tasks(args)
    # Tp and submergence as the env will see them (Hs varies in the search; 0.1 m: its least)
    check_cases([Case(0.1, tp, 0, sub) for tp in args.tp for sub in args.submergence])
    if args.backend == "ray":
        from gyro_env._util.optional import require
        require("ray", "--backend ray")
        check_ray_address(args.ray_address)
    with cli.output_dir(args, "workability") as out:
        results = _run(args, tasks, out)
    print(f"workability: {len(tasks)} tasks -> {args.out}")
    return results


def _run(args, tasks, out: Path) -> list[dict]:
    t0 = time.perf_counter()
    results = workability(tasks, backend=args.backend, workers=args.workers,
                          ray_address=args.ray_address)
    elapsed = time.perf_counter() - t0
    lines = ["# Workability", "",
             f"Largest Hs whose MPM crane-wire angle stays below {args.limit:g} deg"
             + (f" and MPM gripper force below {args.gripper_limit:g} kN" if args.gripper_limit else "")
             + f"; {args.seeds} held-out wave seeds x {args.duration:g} s per Hs; root search per seed "
             "(Illinois regula falsi on Hs); the CMG under the physical limits. '≥': workable up to "
             "the steepest sea searched; '≤': not workable even at the smallest.", ""]
    lines += table(results, args.tp, args.submergence)
    lines += ["![workability diagram](workability.png)", ""]
    diagram(results, args.tp, out, args.limit)
    power = {}
    if args.sizing:
        power = sizing_power(results, args)
        lines += sizing(results, args, out, power)
    lines += ["", f"Run time: {elapsed:.0f} s on {args.workers} workers ({args.backend})."]
    text = "\n".join(lines) + "\n"
    (out / "workability.md").write_text(text)
    doc = {"settings": vars(args), "results": results}
    if power:
        doc["sizing_power"] = [{"rate_limit": k[0], "scale": k[1], **v} for k, v in power.items()]
    (out / "workability.json").write_text(json.dumps(doc, indent=1, sort_keys=True))
    print(text)
    return results


if __name__ == "__main__":
    cli.script_main(main)
