#!/usr/bin/env python
"""The fair benchmark: learned versus classical control with the same wave information, on
named tasks, over training seeds (``gyro_env.agents.studies.fair_benchmark``).

    monopile-cmg fair-benchmark --campaign-root results/campaign      # the full report
    monopile-cmg fair-benchmark --tasks thesis --seeds 1 --agent ppo_thesis_cmg

Every controller -- locked, the thesis PD, the PD scheduled by submergence, LQR, the preview
MPC without and with the agent's wave sensor, the learned agents (each training seed's
validation-best policy from ``--campaign-root``, or ``--agent`` folders / shipped names)
and the clairvoyant bound -- runs every case of every task on the same held-out wave
trains. Writes ``--out`` (default ``results/fair_benchmark``): ``report.md`` (a table per
task, the information x method summary, the value of preview, the targets),
``results.json`` (raw per-case figures and the summary; the same seeds reproduce it),
``value_of_preview.png``, ``profile.png`` (performance profiles of the normalized score)
and ``tasks.png``.

The value-of-preview curves (the thesis, depths and rough tasks): the MPC with the exact
preview to 60 s, with the radar's and the buoys' predicted preview, and the agents at their
own sensor and preview. ``--merge A/results.json B/results.json`` writes one report from
several runs (the MPC's curves from one, a later campaign's agents from another: ``--no-mpc``
runs agents with only the cheap lineup and the bound); a row two runs share must agree case
by case within ``--merge-rtol``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from gyro_env import cli
from gyro_env.agents.studies.fair_benchmark_report import (_ci, _fmt, _mpc_at, _sensor, _tau, plots,  # noqa: F401
                                                           preview_figure, preview_section, report,
                                                           targets)


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg fair-benchmark", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--campaign-root", nargs="+", action=cli.BoundedList, default=None, metavar="ROOT",
                    help="training campaigns' folders (monopile-cmg campaign --root); a "
                         "configuration found in several joins their seeds")
    ap.add_argument("--agent", action="append", default=[], metavar="AGENT",
                    help="an agent (shipped name or folder) as a one-seed configuration")
    ap.add_argument("--controller", action="append", default=[], metavar="KIND",
                    help="a registered controller (gyro_env.agents.registry; with --plugin, "
                         "a user's) as another classical row in every task")
    ap.add_argument("--plugin", action="append", default=[], metavar="MODULE",
                    help="import this module first (it registers controllers or spectra)")
    ap.add_argument("--tasks", nargs="+", action=cli.BoundedList, default=None, metavar="TASK",
                    help="thesis depths rough calm lowering cmg3x (default: all)")
    ap.add_argument("--seeds", type=cli.seeds_count, default=2, help="wave seeds per sea state")
    ap.add_argument("--duration", type=cli.duration_s, default=600.0,
                    help="s per run (the lowering task takes its own length)")
    ap.add_argument("--no-preview-curve", action="store_true",
                    help="leave out the MPC's value-of-preview curves")
    ap.add_argument("--no-mpc", action="store_true",
                    help="leave out the MPC (its lineup rows and curves): for agents that "
                         "join an earlier run's MPC rows with --merge")
    ap.add_argument("--workers", type=cli.positive_int, default=2)
    ap.add_argument("--backend", choices=["local", "ray"], default="local")
    ap.add_argument("--ray-address", default=None)
    ap.add_argument("--cache", default=None, metavar="DIR",
                    help="keep each job's result in DIR and reuse it (resume after a kill; "
                         "add agents to a finished benchmark)")
    ap.add_argument("--merge", nargs="+", action=cli.BoundedList, default=None, metavar="RESULTS",
                    help="instead of running: the report of several runs' results.json "
                         "together (for example the MPC's curves and a campaign's agents "
                         "run later); a controller two runs share must agree case by case "
                         "within --merge-rtol")
    ap.add_argument("--merge-rtol", type=cli.positive_float, default=1e-9,
                    help="how far a shared row may differ between merged runs (relative, "
                         "per case; default 1e-9: the same code)")
    ap.add_argument("--tune", choices=["lqr", "mpc"], default=None,
                    help="instead of the benchmark: search the LQR's or the MPC's cost weights "
                         "on the validation sea states (writes <out>/tuning_<kind>.json)")
    cli.add_output_args(ap, "results/fair_benchmark")
    args = ap.parse_args(argv)
    cli.check_out(args, command="fair-benchmark")
    if args.merge is not None:
        clash = [k for k in ("campaign_root", "agent", "tasks", "seeds", "duration",
                             "no_preview_curve", "no_mpc", "workers", "backend",
                             "ray_address", "cache", "tune")
                 if getattr(args, k) != ap.get_default(k)]
        if clash:
            ap.error(f"--merge runs nothing: leave out --{clash[0].replace('_', '-')}")
    elif args.merge_rtol != ap.get_default("merge_rtol"):
        ap.error("--merge-rtol needs --merge")
    if args.duration < 100.0:
        ap.error("--duration must be at least 100 s (the first 40 s are left out)")
    if args.cache is not None:
        from gyro_env._util.output_folders import check_writable
        if Path(args.cache).exists() and not Path(args.cache).is_dir():
            ap.error(f"--cache {args.cache} is not a folder")
        check_writable(args.cache, "--cache")        # not a read-only folder found mid-run
    return args



def tune(args) -> list[dict]:
    from gyro_env.agents.studies.fair_benchmark import tune_weights
    rows = tune_weights(args.tune, workers=args.workers)
    with cli.output_dir(args, "fair-benchmark") as out:
        (out / f"tuning_{args.tune}.json").write_text(json.dumps(rows, indent=1))
    print(f"{args.tune} weights, mean MPM ratio to the thesis PD on the validation sea states:")
    for r in rows:
        print(f"  {json.dumps(r['weights'], sort_keys=True):40s} {r['ratio_to_pd']:.4f}")
    return rows


def _write(args, raw: dict, summ: dict, elapsed: float, command: list, **extra) -> None:
    """results.json, the plots and report.md into ``--out`` (atomically); ``merged_from``
    (in ``extra``) lists the runs a merged report joins."""
    with cli.output_dir(args, "fair-benchmark") as out:
        (out / "results.json").write_text(json.dumps({"raw": raw, "summary": summ,
                                                      "command": command, **extra},
                                                     indent=1))
        try:
            plots(raw, summ, out)
        except ImportError as exc:
            print(f"plots skipped: {exc}", file=sys.stderr)
        text = report(raw, summ, elapsed, extra.get("merged_from"))
        (out / "report.md").write_text(text)
    print(text)
    print(f"wrote {args.out}/report.md, results.json and the plots")


def merge(args, argv) -> dict:
    """The report of several runs' ``results.json`` together (checked before anything is
    written: a missing or foreign file, or a shared controller whose cases differ, is an
    error naming it)."""
    from gyro_env._util.files import read_json
    from gyro_env.agents.studies.fair_benchmark import check_raw_results, merge_results, summarize_benchmark
    raws, sources = [], []
    for f in args.merge:
        path = Path(f)
        doc = read_json(path, "--merge", allow_nan=True)   # NaN: a figure not defined
        if not isinstance(doc, dict) or not isinstance(doc.get("raw"), dict) \
                or not isinstance(doc["raw"].get("tasks"), dict):
            raise ValueError(f"--merge {f}: not a fair-benchmark results.json (no raw "
                             "tasks)")
        check_raw_results(doc["raw"], f"--merge {f}")
        raws.append(doc["raw"])
        sources.append({"file": str(path), "command": doc.get("command"),
                        "elapsed_s": doc.get("elapsed_s")})
    try:
        raw = merge_results(raws, rtol=args.merge_rtol)
    except ValueError as exc:
        raise ValueError(f"--merge: {exc}") from exc
    summ = summarize_benchmark(raw)
    known = [float(s["elapsed_s"]) for s in sources if s.get("elapsed_s") is not None]
    elapsed = sum(known) if len(known) == len(sources) else None
    _write(args, raw, summ, elapsed, sys.argv[1:] if argv is None else list(argv),
           merged_from=sources, elapsed_s=elapsed)
    return summ


def main(argv=None) -> dict:
    args = parse(argv)
    cli.import_plugins(args.plugin)
    if args.tune:
        return {"tuning": tune(args)}
    if args.merge:
        return merge(args, argv)
    from gyro_env.agents.studies.fair_benchmark import (benchmark_tasks, campaign_agents,
        classical_controllers, run_benchmark, summarize_benchmark)
    from gyro_env.agents.studies.evaluation import check_cases, controller_specs
    tasks = benchmark_tasks(n_seeds=args.seeds, duration_s=args.duration, only=args.tasks)
    for t in tasks.values():
        check_cases(list(t.cases), t.env_kwargs)
    classical = classical_controllers(mpc=not args.no_mpc) + \
        controller_specs(",".join(args.controller)) if args.controller else \
        classical_controllers(mpc=not args.no_mpc)
    agents = campaign_agents(*(args.campaign_root or []))
    for a in controller_specs("", args.agent) if args.agent else []:
        agents.setdefault(a.label, []).append(a)
    t0 = time.perf_counter()
    raw = run_benchmark(tasks, classical, agents,
                        preview_curve=not (args.no_preview_curve or args.no_mpc),
                        workers=args.workers,
                        backend=args.backend, ray_address=args.ray_address, cache=args.cache)
    summ = summarize_benchmark(raw)
    elapsed = time.perf_counter() - t0
    _write(args, raw, summ, elapsed, sys.argv[1:] if argv is None else list(argv),
           elapsed_s=elapsed)
    return summ


if __name__ == "__main__":
    cli.script_main(main)
