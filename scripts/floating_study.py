#!/usr/bin/env python
"""Jack-up against floating installation (gyro_env.agents.studies.floating).

Workable Hs per Tp (the largest Hs whose MPM crane-wire angle over a ``--duration`` run stays
below ``--limit``; a root search per held-out wave seed) and operability at ``--site`` for
the pile installed from a jack-up and from the floating vessel (``MonopileCMGFloating-v0``'s
box hull, head and beam seas), the gripper fixed to the vessel or motion-compensated, with
the CMG locked and under the thesis PD at 1x and 2x the spin momentum. Writes ``--out``
(default ``results/floating``): ``floating.md`` (the answer table first, then the workable Hs
per Tp and the operability with 95 % intervals over the seeds), ``floating.png`` and
``floating.json``.

    monopile-cmg floating-study                     # 5 seeds x 1200 s (about 20 min, 2 workers)
    monopile-cmg floating-study --seeds 2 --duration 300 --out /tmp/quick
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path


from gyro_env import cli
from gyro_env.agents.studies.floating import (DEFAULT_TPS, INSTALLATIONS, answers, study_tasks,
                                              summarize)


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg floating-study", description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tp", type=cli.positive_float, nargs="+", action=cli.BoundedList,
                    default=list(DEFAULT_TPS))
    ap.add_argument("--seeds", type=cli.seeds_count, default=5)
    ap.add_argument("--duration", type=cli.duration_s, default=1200.0)
    ap.add_argument("--limit", type=cli.positive_float, default=2.0,
                    help="MPM wire-angle limit, deg")
    ap.add_argument("--gripper-limit", type=cli.positive_float, default=None,
                    help="also an MPM gripper-force limit, kN (where a compensated gripper "
                         "is meant to help)")
    ap.add_argument("--submergence", type=cli.nonnegative_float, default=15.0)
    ap.add_argument("--site", default="north-sea", help="the operability's site (a scatter)")
    ap.add_argument("--duration-h", type=cli.operation_h, default=None,
                    help="planned operation period T_POP, hours (default: 5 h set-up + 40 m "
                         "lowering at 1 m/min, as monopile-cmg operability's)")
    ap.add_argument("--workers", type=cli.positive_int, default=2)
    ap.add_argument("--from-results", type=Path, default=None, metavar="FLOATING_JSON",
                    help="re-make the report from an earlier run's floating.json (its root "
                         "searches; the settings must match) instead of running them")
    cli.add_output_args(ap, "results/floating")
    args = ap.parse_args(argv)
    cli.check_out(args, command="floating-study")
    if args.duration < 100.0:
        ap.error("--duration must be at least 100 s")
    if args.seeds < 2:
        ap.error("--seeds must be at least 2 (the intervals need them)")
    if len(set(args.tp)) != len(args.tp) or sorted(args.tp) != list(args.tp):
        ap.error("--tp must be increasing and unique")
    return args


def _pm(x, ci, digits=2) -> str:
    return f"{x:.{digits}f} [{ci[0]:.{digits}f}, {ci[1]:.{digits}f}]"


def report(rows, ans, args, elapsed: float) -> list[str]:
    pct = 100.0
    grip = "" if args.gripper_limit is None else \
        f" and whose MPM gripper force stays below {args.gripper_limit:g} kN"
    lines = ["# Installing from a floating vessel: jack-up against floating", "",
             f"Workable Hs: the largest Hs whose MPM crane-wire angle over {args.duration:g} s "
             f"stays below {args.limit:g} deg{grip}, {args.seeds} held-out wave seeds, pile "
             f"{args.submergence:g} m submerged; mean over Tp {', '.join(f'{t:g}' for t in args.tp)} s. "
             f"Operability: the share of {args.site}'s 3-hour sea states workable for an "
             f"operation of {args.t_pop_h:.2f} h (forecast factor applied; periods outside "
             "the grid unworkable). Brackets: 95 % intervals over the seeds. The vessel: the "
             "shipped 230 x 50 m box hull (gyro_env/data/vessel_box230_raos.csv), the pile 60 m "
             "aft of midships and 33 m to starboard, crane tip 150 m above the sea; one-way "
             "coupling. The CMG under the physical limits (0.3 rad/s).", "",
             "## The answer", "",
             "| | head seas | beam seas |", "|---|---|---|"]
    h, b = ans["head"], ans["beam"]

    def d(x, scale=1.0, digits=2):
        m, (lo, hi) = scale * x["mean"], (scale * x["ci"][0], scale * x["ci"][1])
        return f"{m:+.{digits}f} [{lo:+.{digits}f}, {hi:+.{digits}f}]"

    def share(a):
        lo, hi = a["cmg_share_ci"]
        ci = f" [{pct * lo:.0f}, {pct * hi:.0f}]" if lo == lo else ""
        return f"{pct * a['cmg_share_surviving']:.0f} %{ci}"

    lines += [
        f"| CMG (PD 1x) gain in mean workable Hs on the jack-up (m) | {d(h['cmg_gain_jackup_m'])} | {d(b['cmg_gain_jackup_m'])} |",
        f"| ... on the floating vessel, gripper fixed (m) | {d(h['cmg_gain_floating_m'])} | {d(b['cmg_gain_floating_m'])} |",
        f"| **share of the CMG's gain that survives** | {share(h)} | {share(b)} |",
        f"| compensated gripper alone (CMG locked), gain (m) | {d(h['gripper_gain_m'])} | {d(b['gripper_gain_m'])} |",
        f"| both together, gain (m) | {d(h['both_gain_m'])} | {d(b['both_gain_m'])} |",
        f"| CMG's gain in operability on the jack-up (points) | {d(h['cmg_gain_op_jackup'], pct, 1)} | {d(b['cmg_gain_op_jackup'], pct, 1)} |",
        f"| ... on the floating vessel (points) | {d(h['cmg_gain_op_floating'], pct, 1)} | {d(b['cmg_gain_op_floating'], pct, 1)} |",
        f"| compensated gripper's gain in operability (points) | {d(h['gripper_gain_op'], pct, 1)} | {d(b['gripper_gain_op'], pct, 1)} |",
        f"| both together, operability gain (points) | {d(h['both_gain_op'], pct, 1)} | {d(b['both_gain_op'], pct, 1)} |",
        f"| floating against the jack-up, CMG locked (m) | {d(h['floating_locked_vs_jackup_m'])} | {d(b['floating_locked_vs_jackup_m'])} |",
        f"| floating against the jack-up, PD 1x (m) | {d(h['floating_cmg_vs_jackup_m'])} | {d(b['floating_cmg_vs_jackup_m'])} |",
        "", "Gains against the same vessel and heading with the CMG locked and the gripper "
        "fixed; each a difference on the same wave seeds, with its paired 95 % interval over "
        "the seeds (the CMG's gain on the jack-up: PD 1x against locked on the jack-up).",
        "", "## Mean workable Hs and operability", "",
        "| installation | CMG | mean workable Hs (m) | operability (%) |", "|---|---|---|---|"]
    for r in rows:
        ci = [pct * x for x in r["operability_ci"]]
        lines.append(f"| {r['installation']} | {r['cmg']} | {_pm(r['mean_hs_m'], r['mean_hs_ci_m'])} "
                     f"| {_pm(pct * r['operability'], ci, 1)} |")
    lines += ["", "## Workable Hs per Tp (m, mean ± std over seeds)", "",
              "| installation | CMG | " + " | ".join(f"Tp {t:g}" for t in args.tp) + " |",
              "|---|---|" + "---|" * len(args.tp)]
    from gyro_env.agents.studies.workability import censored_cell
    for r in rows:
        cells = [censored_cell(f"{m:.2f} ± {s:.2f}", lo, hi) for m, s, lo, hi in
                 zip(r["hs_mean_m"], r["hs_std_m"], r["censored_low"], r["censored_high"])]
        lines.append(f"| {r['installation']} | {r['cmg']} | " + " | ".join(cells) + " |")
    lines += ["", "'≥': workable up to the steepest sea searched; '≤': not even at the smallest.",
              "", "![workable Hs](floating.png)", "",
              (f"Run time: {elapsed:.0f} s on {args.workers} workers." if elapsed == elapsed
               else "The root searches: an earlier run's (`--from-results`).") + " Reproduce: "
              f"`monopile-cmg floating-study --seeds {args.seeds} --duration {args.duration:g}"
              + ("" if args.gripper_limit is None else f" --gripper-limit {args.gripper_limit:g}")
              + "`"
              " (`--from-results floating.json` re-makes this report from the root searches)."]
    return lines


def figure(rows, args, out: Path) -> None:
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the floating study's plot")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.3), sharey=True)
    for ax, cmg in zip(axes, ("locked", "PD 1x")):
        for inst in INSTALLATIONS:
            r = next(x for x in rows if x["installation"] == inst.label and x["cmg"] == cmg)
            ax.errorbar(args.tp, r["hs_mean_m"], yerr=r["hs_std_m"], marker="o", capsize=2,
                        ls="-" if not inst.compensated else "--", label=inst.label)
        ax.set_title(f"CMG {cmg}", fontsize=10)
        ax.set_xlabel("peak period Tp (s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(f"workable Hs (m): MPM wire <= {args.limit:g} deg")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "floating.png", dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    args = parse(argv)
    from gyro_env.agents.studies.operability import duration_h
    from gyro_env.agents.studies.workability import workability
    from gyro_env.sea.climate import site
    scatter = site(args.site)
    args.t_pop_h = args.duration_h if args.duration_h is not None else duration_h(5.0, 40.0, 1.0)
    tasks = study_tasks(tps=tuple(args.tp), n_seeds=args.seeds, duration_s=args.duration,
                        limit_deg=args.limit, submergence_m=args.submergence,
                        gripper_limit_kN=args.gripper_limit)
    given = None if args.from_results is None else _earlier(args, tasks)
    with cli.output_dir(args, "floating-study") as out:
        t0 = time.perf_counter()
        if given is None:
            results = workability([t for _, _, t in tasks], workers=args.workers)
            elapsed = time.perf_counter() - t0
        else:
            results, elapsed = given
        rows = summarize(tasks, results, scatter, args.t_pop_h)
        ans = answers(rows)
        text = "\n".join(report(rows, ans, args, elapsed)) + "\n"
        figure(rows, args, out)
        (out / "floating.md").write_text(text)
        doc = {"settings": {**vars(args), "elapsed_s": elapsed}, "rows": rows,
               "answers": ans, "results": results}
        (out / "floating.json").write_text(json.dumps(doc, indent=1, sort_keys=True,
                                                      default=str))
    print(text)
    print(f"floating-study: {len(tasks)} tasks -> {args.out}")
    return {"rows": rows, "answers": ans}


def _earlier(args, tasks) -> tuple[list, float]:
    """An earlier run's root searches, checked to be these tasks'."""
    from gyro_env._util.files import read_json
    from gyro_env.agents.studies.workability import _task_dict
    doc = read_json(args.from_results, "--from-results")
    results = doc.get("results") if isinstance(doc, dict) else None
    if not isinstance(results, list) or len(results) != len(tasks):
        raise SystemExit(f"--from-results {args.from_results}: not a floating-study output "
                         f"with {len(tasks)} results")
    for (_, _, t), r in zip(tasks, results):
        want = json.loads(json.dumps(_task_dict(t)))
        if not isinstance(r, dict) or r.get("task") != want:
            raise SystemExit(f"--from-results {args.from_results}: its tasks differ from "
                             f"these settings' (first: {want['controller']['label']}, "
                             f"vessel {want['vessel']}); give the same --tp, --seeds, "
                             "--duration, --limit and --submergence")
    elapsed = float((doc.get("settings") or {}).get("elapsed_s", float("nan")))
    return results, elapsed


if __name__ == "__main__":
    cli.script_main(main)
