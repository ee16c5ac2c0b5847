#!/usr/bin/env python
"""Operability at a site: the share of 3-hour sea states in which the lowering can be done,
weather windows, waiting time and the days and cost of a campaign -- per controller and CMG
size, with the CMG's power.

For each controller (and CMG size) the workable Hs per peak period comes from the
workability root search (``monopile-cmg workability``: the largest Hs whose MPM crane-wire
angle over the simulated record stays below ``--limit``, on ``--seeds`` held-out wave seeds
per Tp, 15 m submerged). A sea state (Hs, Tp) of the site is workable when
``Hs <= alpha * Hs_workable(Tp)``: alpha is DNV-ST-N001's forecast factor for the planned
operation period ``--duration-h`` and the limit itself (base-case table; applied once).
Operability is the probability of that under the site's scatter table (``--site``:
``north-sea``, ``northern-north-sea``, or a CSV file: format in ``gyro_env.sea.climate``); its
interval comes from the
workable Hs's interval over seeds (Student-t, 95 %). Periods outside the computed Tp range
are counted as not workable by default (``--beyond``; ``error`` refuses, ``nearest`` holds
the curve's end values: an extrapolation, reported as such); their share of the site is
reported either way.

Weather windows: the operation needs ``ceil(duration / 3 h)`` consecutive workable states.
A synthetic 3-hourly sequence with the site's joint distribution and a stated persistence
(a Gaussian-copula AR(1), e-folding time ``--persistence-h``; see gyro_env.sea.climate) is run for
``--piles`` operations from many start times: the mean waiting time per pile, the campaign's
days and its cost at ``--day-rate`` (default $250,000 a day, thesis chapter 1).

CMG power: the gimbal drive's peak and RMS power ``M_phi * phidot`` in the most demanding
workable sea states (Hs = the workable Hs at each Tp, one wave seed), the spin motor's
holding power (windage and bearings; assumptions in gyro_env.agents.studies.cmg_power) and its
spin-up power, and the ring's mass, per CMG size.

Writes ``--out`` (default ``results/operability``): ``report.md``, ``results.json``,
``scatter.png`` (the scatter diagram with each controller's forecast limit drawn over it),
``sizing.png`` (operability and campaign days against the CMG size, with ``--scales``).

    monopile-cmg operability                                   # North Sea, locked/passive/PD
    monopile-cmg operability --agent mpc_student_thesis_cmg --bound --scales 1 2 3
    monopile-cmg operability --site my_site.csv --duration-h 8 --piles 60 --day-rate 180000
    monopile-cmg operability --from-results results/operability/results.json --site my.csv

``--from-results`` simulates nothing: an earlier run's workable Hs curves (per seed) and drive
power, weighed for this run's site, operation, alpha, persistence, piles and day rate. With
``--controllers``/``--agent`` beside it, it runs only those controllers' root searches (and
drive power), at the file's settings, and reports them with the file's:

    monopile-cmg operability --from-results results/operability/results.json \
        --controllers "MPC preview" --out results/operability_with_mpc
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shlex
import sys
import time
from pathlib import Path


from gyro_env import cli
from gyro_env.agents.studies.operability_report import plots as write_plots, report, row_t
from gyro_env.agents.studies.task_cache import Cache, run_cached
from gyro_env.agents.studies.operability_tasks import (bound_results, cmg_sizes, drive_power, earlier_records, json_default,
                                                   record_headings, share_outside, sized_label, task_key)

DEFAULT_TPS = (4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 16.0)
BEYOND = ("unworkable", "error", "nearest")
#: the flags that set the root searches (what --from-results takes from its file)
ROOT_SEARCH_ARGS = ("controllers", "agent", "bound", "bound_tps", "bound_seeds",
                    "bound_scales", "tps", "seeds", "duration", "limit", "gripper_limit",
                    "submergence", "scales", "size_controllers", "no_power")
#: refused beside --from-results too, but not taken from its file (this run's own), unless
#: controllers are added
_RUN_ARGS = ("cache", "workers")
#: beside --from-results: controllers whose root searches this run adds to the file's
_ADDABLE = ("controllers", "agent")
DEFAULT_CONTROLLERS = "locked,passive,PD"


def _specs():
    from gyro_env.agents.studies.fair_benchmark import AGENT_PREVIEW_S
    from gyro_env.agents.studies.evaluation import BASELINES, ControllerSpec
    by = {b.label: b for b in BASELINES}
    by["PD scheduled"] = ControllerSpec("pd_scheduled", "PD scheduled")
    by["LQR"] = ControllerSpec("lqr", "LQR")
    by["MPC"] = ControllerSpec("mpc", "MPC (no sensor)")
    by["MPC preview"] = ControllerSpec("mpc", "MPC (preview 4 s)", preview_s=AGENT_PREVIEW_S)
    return by


def parse(argv=None):
    ap = parser()
    args = ap.parse_args(argv)
    cli.check_out(args, command="operability")
    return _checked(ap, args)


def parser() -> argparse.ArgumentParser:
    """The command's arguments (their types also check an earlier run's settings)."""
    ap = cli.ArgumentParser(prog="monopile-cmg operability", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--site", default="north-sea",
                    help="north-sea, northern-north-sea (Haver & Nyhus 1986), or a scatter "
                         "table FILE.csv (format: gyro_env.sea.climate)")
    ap.add_argument("--duration-h", type=cli.operation_h, default=None,
                    help="planned operation period T_POP, hours (default: --setup-h + "
                         "--lowering-m at --winch-speed)")
    ap.add_argument("--setup-h", type=cli.nonnegative_float, default=5.0,
                    help="set-up margins of one operation, hours (default 5: an assumption)")
    ap.add_argument("--lowering-m", type=cli.nonnegative_float, default=40.0,
                    help="lowering distance, m (default 40: to the seabed at 40 m depth)")
    ap.add_argument("--winch-speed", type=cli.positive_float, default=1.0,
                    help="winch speed, m/min (default 1)")
    ap.add_argument("--piles", type=cli.piles, default=100)
    ap.add_argument("--day-rate", type=cli.day_rate, default=250_000.0,
                    help="vessel day rate, USD (default 250,000: thesis, chapter 1)")
    ap.add_argument("--controllers", default=None,
                    help="comma-separated: locked, passive, PD, PD capped, PD scheduled, LQR, "
                         "MPC (no wave sensor), MPC preview (the agents' 4 s sensor); "
                         f"default {DEFAULT_CONTROLLERS}")
    ap.add_argument("--agent", action="append", default=[], metavar="AGENT",
                    help="a shipped agent's name or an agent folder (repeatable); run at the "
                         "CMG size it was trained for")
    ap.add_argument("--bound", action="store_true", help="the clairvoyant bound too (slow)")
    ap.add_argument("--bound-tps", type=cli.positive_float, nargs="+", action=cli.BoundedList, default=None,
                    help="the bound's peak periods (default: --tps)")
    ap.add_argument("--bound-seeds", type=cli.positive_int, default=None,
                    help="the bound's wave seeds: the first N of --seeds (default: all)")
    ap.add_argument("--bound-scales", type=cli.positive_float, nargs="+", action=cli.BoundedList, default=[1.0],
                    help="CMG sizes for the bound (default: the thesis CMG only)")
    ap.add_argument("--tps", type=cli.positive_float, nargs="+", action=cli.BoundedList, default=list(DEFAULT_TPS))
    ap.add_argument("--seeds", type=cli.seeds_count, default=6,
                    help="held-out wave seeds per Tp (at least 2 for an interval; default 6)")
    ap.add_argument("--duration", type=cli.duration_s, default=1200.0,
                    help="simulated record per evaluation, s (the MPM is over it)")
    ap.add_argument("--limit", type=cli.positive_float, default=2.0,
                    help="MPM crane-wire angle limit, deg")
    ap.add_argument("--gripper-limit", type=cli.positive_float, default=None,
                    help="MPM gripper-force limit, kN")
    ap.add_argument("--submergence", type=cli.nonnegative_float, default=15.0)
    ap.add_argument("--scales", type=cli.positive_float, nargs="+", action=cli.BoundedList, default=[1.0],
                    help="spin-momentum scales (CMG sizes); sizes other than 1 run "
                         "--size-controllers")
    ap.add_argument("--size-controllers", default="passive,PD",
                    help="controllers run at every size (comma-separated, as --controllers)")
    ap.add_argument("--beyond", choices=BEYOND, default="unworkable",
                    help="sea states with Tp outside the computed range: not workable "
                         "(default), an error, or the curve's nearest end value (extrapolation)")
    ap.add_argument("--persistence-h", type=cli.persistence_h, default=48.0,
                    help="e-folding time of the synthetic sea-state series, hours")
    ap.add_argument("--persistence-sensitivity", type=cli.persistence_h, nargs="*",
                    default=[24.0, 96.0], help="other persistence times reported beside it")
    ap.add_argument("--record", default=None, metavar="NAME|FILE",
                    help="a sea-state record (nora10: the shipped NORA10 1958-1979 extract; "
                         "or a CSV time,hs_m,tp_s[,dir_deg] / NORA10 text file): weather "
                         "windows and campaigns on it from every start time, by month, beside "
                         "the synthetic series (whose persistence is also run at the record's)")
    ap.add_argument("--years", type=cli.years, default=200.0,
                    help="length of the synthetic series, years")
    ap.add_argument("--starts", type=cli.starts, default=400,
                    help="campaign start times drawn on the series")
    ap.add_argument("--no-power", action="store_true", help="skip the gimbal-drive power runs")
    ap.add_argument("--workers", type=cli.positive_int, default=2)
    ap.add_argument("--cache", default=None, metavar="FILE.json",
                    help="keep finished root searches in this file and reuse them")
    ap.add_argument("--from-results", default=None, metavar="RESULTS.json",
                    help="no simulation: an earlier run's workable Hs curves (per seed) and "
                         "drive power, weighed for this run's site, duration, alpha, "
                         "persistence, piles and day rate; the root searches' settings are "
                         "the file's (give none of them). --controllers/--agent beside it "
                         "add those controllers' root searches, at the file's settings")
    cli.add_output_args(ap, "results/operability")
    return ap


#: piles x campaign starts x years of series: the campaign simulation's work (each pile steps
#: every start; each start walks the series), bounded so that a command at its caps answers
#: in under half a minute rather than hours (10 000 piles x 1000 starts: 22 s)
MAX_CAMPAIGN_WORK = 1e7


def _load_record(value):
    """The ``--record``: a shipped record by name or a file (read and checked now, before any
    work; ``ValueError`` naming the file and row)."""
    if value is None:
        return None
    from gyro_env.sea.records import RECORDS, read_record
    if value in RECORDS:
        return RECORDS[value]()
    if not Path(value).exists():
        raise ValueError(f"--record {value[:80]}: neither a shipped record "
                         f"({', '.join(sorted(RECORDS))}) nor a file")
    return read_record(value)


def _checked(ap: argparse.ArgumentParser, args: argparse.Namespace) -> argparse.Namespace:
    args.sea_record = _load_record(args.record)
    work = float(args.piles) * float(args.starts) * max(1.0, float(args.years) / 200.0)
    if work > MAX_CAMPAIGN_WORK:
        ap.error(f"--piles {args.piles} x --starts {args.starts} (x --years {args.years:g} / "
                 f"200) = {work:.3g} pile-starts, more than {MAX_CAMPAIGN_WORK:.0e}: fewer "
                 "starts (400 give the campaign's mean to about 1 %) or piles")
    if args.from_results is not None:
        # --controllers and --agent add rows: their root searches run at the file's settings
        added = {k: getattr(args, k) != ap.get_default(k) for k in _ADDABLE}
        given = [k for k in ROOT_SEARCH_ARGS + _RUN_ARGS
                 if k not in _ADDABLE and getattr(args, k) != ap.get_default(k)]
        if any(added.values()):                 # workers and a cache serve the added rows
            given = [k for k in given if k not in _RUN_ARGS]
        if given and given[0] in _RUN_ARGS:
            ap.error(f"--{given[0]} beside --from-results serves only controllers it adds "
                     "(--controllers/--agent): without them nothing is simulated")
        if given:
            ap.error(f"--from-results takes the root searches' settings from its file; leave "
                     f"out --{given[0].replace('_', '-')}")
        args.adding = any(added.values())
        args.add_controllers = args.controllers or ""
        args.add_agents = list(args.agent)
        return args
    if args.controllers is None:
        args.controllers = DEFAULT_CONTROLLERS
    if args.seeds < 2:
        ap.error("--seeds must be at least 2 (the workable Hs's interval needs them)")
    if args.duration < 100.0:
        ap.error("--duration must be at least 100 s")
    if len(set(args.tps)) != len(args.tps) or sorted(args.tps) != list(args.tps):
        ap.error("--tps must be increasing and unique")
    if args.bound_tps is not None:
        if not args.bound:
            ap.error("--bound-tps needs --bound")
        if len(set(args.bound_tps)) != len(args.bound_tps) or \
                sorted(args.bound_tps) != list(args.bound_tps):
            ap.error("--bound-tps must be increasing and unique")
    if args.bound_seeds is not None:
        if not args.bound:
            ap.error("--bound-seeds needs --bound")
        if not 2 <= args.bound_seeds <= args.seeds:
            ap.error(f"--bound-seeds must be within 2..--seeds ({args.seeds})")
    if len(set(args.scales)) != len(args.scales):
        ap.error("--scales must be unique")
    if args.cache is not None and Path(args.cache).is_dir():
        ap.error(f"--cache {args.cache}: is a folder; give a file")
    return args


# ---------------------------------------------------------------- what to run

def _controller_list(names: str, flag: str) -> list:
    by = _specs()
    out = []
    for name in [s.strip() for s in str(names).split(",") if s.strip()]:
        if name not in by:
            raise ValueError(f"{flag}: unknown controller {name!r}; choose from {list(by)}")
        out.append(by[name])
    return out


def build_tasks(args) -> list:
    from gyro_env.agents.studies.evaluation import controller_specs
    from gyro_env.agents.learned.saved import load_agent
    from gyro_env.agents.studies.workability import WorkabilityTask
    common = dict(tps=tuple(args.tp_list), n_seeds=args.seeds, duration_s=args.duration,
                  limit_deg=args.limit, gripper_limit_kN=args.gripper_limit,
                  submergence_m=args.submergence)
    specs = _controller_list(args.controllers, "--controllers")
    sized = _controller_list(args.size_controllers, "--size-controllers")
    agents = controller_specs("", args.agent) if args.agent else []
    if not specs and not agents:
        raise ValueError("nothing to run: give --controllers and/or --agent")
    labels = [s.label for s in specs + agents]
    if len(set(labels)) != len(labels):
        raise ValueError(f"controller labels must be unique; got {labels}")
    tasks = []
    for spec in specs:
        tasks.append(WorkabilityTask(spec, spin_momentum_scale=1.0, **common))
    for spec in agents:
        a = load_agent(spec.path)
        scale = float(a.env_kwargs.get("spin_momentum_scale", 1.0))
        tasks.append(WorkabilityTask(spec, spin_momentum_scale=scale, **common))
    for scale in args.scales:
        if scale == 1.0:
            continue
        for spec in sized:
            if spec.kind == "locked":          # a locked CMG does not depend on its spin
                continue
            tasks.append(WorkabilityTask(spec, spin_momentum_scale=scale, **common))
    keys = [(t.controller.label, t.spin_momentum_scale) for t in tasks]
    return [t for i, t in enumerate(tasks) if keys.index(keys[i]) == i]


# ---------------------------------------------------------------- main

def main(argv=None) -> dict:
    args = parse(argv)
    from gyro_env.agents.studies.evaluation import Case, check_cases
    from gyro_env.agents.studies.operability import alpha_row, duration_h
    from gyro_env.sea.climate import site
    scatter = site(args.site)
    args.t_pop_h = args.duration_h if args.duration_h is not None else \
        duration_h(args.setup_h, args.lowering_m, args.winch_speed)
    alpha_row(args.t_pop_h)                       # > 72 h: not weather-restricted: refused
    if args.from_results is not None:
        given = earlier_results(args)
        tasks = _added_tasks(args, given)
        with cli.output_dir(args, "operability") as out:
            res = _run(args, scatter, tasks, out, given=given)
        print(f"operability: {len(res['controllers'])} controllers x sizes from "
              f"{args.from_results}" + (f" and {len(tasks)} added" if tasks else "")
              + f" -> {args.out}")
        return res
    args.tp_list = list(args.tps)
    tasks = build_tasks(args)
    all_tps = sorted(set(args.tps) | set(args.bound_tps or []))
    check_cases([Case(0.1, tp, 0, args.submergence) for tp in all_tps])
    with cli.output_dir(args, "operability") as out:
        res = _run(args, scatter, tasks, out)
    print(f"operability: {len(res['controllers'])} controllers x sizes -> {args.out}")
    return res


def _added_tasks(args, given: list) -> list:
    """The root searches an earlier run's file gains (``--controllers``/``--agent`` beside
    ``--from-results``): at the file's settings (periods, seeds, record, limits), at the
    thesis CMG size or an agent's own; a name the file already has is an error."""
    if not args.adding:
        return []
    from gyro_env.agents.studies.evaluation import Case, check_cases
    sub = argparse.Namespace(**vars(args))
    sub.controllers, sub.agent, sub.scales = args.add_controllers, args.add_agents, [1.0]
    tasks = build_tasks(sub)
    have = {sized_label(r["label"], float(r["task"]["spin_momentum_scale"])) for r in given}
    clash = sorted({sized_label(t.controller.label, t.spin_momentum_scale) for t in tasks} & have)
    if clash:
        raise ValueError(f"--from-results {args.from_results} already has {clash}: add only "
                         "controllers it lacks")
    check_cases([Case(0.1, tp, 0, args.submergence) for tp in args.tp_list])
    return tasks


def earlier_results(args) -> list[dict]:
    """The root searches of an earlier run's ``results.json`` (``--from-results``), as
    :func:`gyro_env.agents.studies.workability.solve_task` gave them (per-seed workable Hs, their
    mean and spread, the censoring marks) with each controller's drive power; ``args`` takes
    that run's root-search settings, so the report states them. A file that is not an
    operability results.json, or lacks the per-seed values, is an error naming it."""
    from gyro_env._util.files import InputFileError, read_json
    path = Path(args.from_results)
    doc = read_json(path, "--from-results")
    try:
        settings = doc["settings"]
        _check_settings(args, path, settings)
        for k in ROOT_SEARCH_ARGS:
            if k in settings:
                setattr(args, k, settings[k])
        args.tp_list = list(args.tps)
        records, provenance = earlier_records(path, doc)
        args.earlier_command, args.earlier_added = provenance["command"], provenance["added"]
        args.earlier_version, args.earlier_compute_s = provenance["version"], provenance["compute_s"]
        return records
    except InputFileError:
        raise
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        what = f"no {exc}" if isinstance(exc, KeyError) else f"{type(exc).__name__}: {exc}"
        raise ValueError(f"--from-results {path}: not an operability results.json "
                         f"({what})") from exc


def _check_settings(args, path, settings) -> None:
    """An earlier run's root-search settings, checked by this command's own argument types
    (a file edited to a negative limit or a thousand-hour record is refused like the flag)."""
    from gyro_env._util.files import InputFileError, show
    if not isinstance(settings, dict):
        raise InputFileError(f"--from-results {path}: settings must be an object")
    actions = {a.dest: a for a in parser()._actions}
    for k in ROOT_SEARCH_ARGS:
        if k not in settings:
            continue
        a, v = actions[k], settings[k]
        if v is None and a.default is None:
            continue
        if a.nargs == 0:                                  # a switch
            ok = isinstance(v, bool)
        else:
            many = a.nargs in ("+", "*") or isinstance(a, argparse._AppendAction)
            values = v if isinstance(v, list) and many else [v]
            ok = bool(values) or a.nargs == "*" or isinstance(a, argparse._AppendAction)
            try:
                for x in values:
                    if isinstance(x, (bool, dict, list)) or x is None:
                        ok = False
                    elif isinstance(x, str) and a.type not in (None, str):
                        ok = False                    # a number written as text
                    elif a.type is not None:
                        a.type(str(x))
                    if a.choices is not None and x not in a.choices:
                        ok = False
            except (argparse.ArgumentTypeError, ValueError, TypeError):
                ok = False
        if not ok:
            raise InputFileError(f"--from-results {path}: settings.{k} = {show(v)} is not a "
                                 f"valid --{k.replace('_', '-')}")


def _run(args, scatter, tasks, out: Path, given: list | None = None) -> dict:
    from gyro_env.agents.studies.operability import (ALPHA_BASE_CASE, WorkableCurve, alpha_row,
        summarize_controller)
    from gyro_env.agents.studies.workability import solve_task
    from gyro_env.sea.climate import synthetic_series
    from gyro_env.sea.scatter import STATE_H
    t_start = time.perf_counter()
    here = [sized_label(t.controller.label, t.spin_momentum_scale) for t in tasks]
    cache = Cache(args.cache)
    timing = {}
    t0 = time.perf_counter()
    solved = []
    if tasks:
        solved = run_cached(cache, solve_task, [(t,) for t in tasks],
                             [task_key("workability", t) for t in tasks], args.workers,
                             "root searches")
        timing["root searches"] = time.perf_counter() - t0
    results = (list(given) if given is not None else []) + solved
    if args.bound and given is None:
        t0 = time.perf_counter()
        results += bound_results(tasks, results, cache, tps=args.bound_tps or args.tps,
                                 scales=args.bound_scales, n_seeds=args.bound_seeds or args.seeds,
                                 workers=args.workers)
        timing["bound"] = time.perf_counter() - t0
    # the sea-state sequences
    n_states = int(round(args.years * 365.25 * 24 / STATE_H))
    pers = [args.persistence_h] + [p for p in args.persistence_sensitivity
                                   if p != args.persistence_h]
    record = getattr(args, "sea_record", None)
    fitted = None
    if record is not None:                  # the synthetic series also at the record's
        from gyro_env.sea.records import fitted_persistence_h
        fitted = round(fitted_persistence_h(record), 1)
        if fitted not in pers and math.isfinite(fitted):
            pers.append(fitted)
    series = {p: synthetic_series(scatter, n_states, persistence_h=p, seed=0) for p in pers}
    # per controller and size
    controllers = {}
    for r in results:
        tk = r["task"]
        scale = float(tk["spin_momentum_scale"])
        name = sized_label(r["label"], scale)
        curve = WorkableCurve.from_workability(r, name)
        s = summarize_controller(scatter, curve, args.t_pop_h, series, args.piles,
                                 beyond=args.beyond, day_rate_usd=args.day_rate,
                                 starts=args.starts, persistence_h=args.persistence_h,
                                 record=record)
        s.update(kind=r.get("kind", tk["controller"]["kind"]), spin_momentum_scale=scale,
                 censored_low=r["censored_low"], censored_high=r["censored_high"],
                 hs_limit_per_seed=r["hs_limit_per_seed"], evaluations=r["evaluations"])
        if tk["controller"].get("gravity_lever") and r.get("kind") != "bound":
            s["gravity_lever"] = tk["controller"]["gravity_lever"]
        if r.get("power"):                     # an earlier run's (--from-results)
            s["power"] = r["power"]
        controllers[name] = s
    if tasks and not args.no_power:
        t0 = time.perf_counter()
        for name, power in drive_power(tasks, solved, cache, duration_s=args.duration,
                                       submergence_m=args.submergence, workers=args.workers).items():
            controllers[name]["power"] = power
        timing["drive power"] = time.perf_counter() - t0
    # sizes: ring, spin motor (bearing load from the PD's moments, else the largest)
    sizes = cmg_sizes(controllers, set(args.scales) | {float(t.spin_momentum_scale) for t in tasks})
    locked = next((n for n, c in controllers.items() if c["kind"] == "locked"), None)
    row = alpha_row(args.t_pop_h)
    doc = {"site": {"name": scatter.name, "source": scatter.source, "argument": args.site,
                    "mean_hs_m": scatter.mean_hs(), "p_hs_above_2m": scatter.prob_hs_above(2.0),
                    "p_hs_at_most_1_5m": scatter.prob_hs_below(1.5),
                    "p_hs_at_most_2_5m": scatter.prob_hs_below(2.5),
                    "tp_outside_computed_range": share_outside(scatter, args.tps)},
           "alpha": {"table": ALPHA_BASE_CASE.name, "t_pop_h": args.t_pop_h,
                     "hs_columns_m": list(ALPHA_BASE_CASE.hs_m), "row": list(row),
                     "applied": "once: a sea state is workable when Hs <= alpha(T_POP, "
                                "Hs_w(Tp)) * Hs_w(Tp), alpha linear in Hs_w between the "
                                "columns and held at the end columns",
                     "verified": False,     # no copy of the standard was reachable
                     "row_matches_third_party_transcription": row_t(args.t_pop_h)
                     in ALPHA_BASE_CASE.transcribed_elsewhere_t_pop_h},
           "scatter": {"hs_m": list(scatter.hs_m), "tp_s": list(scatter.tp_s),
                       "probability": [list(r) for r in scatter.probability],
                       "within_bin": "uniform in Hs; edges half-way between centres"},
           "beyond": args.beyond, "piles": args.piles, "day_rate_usd": args.day_rate,
           "duration_h": args.t_pop_h, "persistence_h": args.persistence_h,
           "record": None if record is None else {
               "name": record.name, "summary": record.describe(), "source": record.source,
               "fitted_persistence_h": fitted, "assumed_persistence_h": args.persistence_h,
               "headings": record_headings(record)},
           "controllers": controllers, "sizes": sizes, "locked_reference": locked,
           "settings": {k: v for k, v in vars(args).items() if k not in ("tp_list", "sea_record")},
           "command": _command_line(), "timing_s": timing,
           "from_results": None if given is None else {
               "file": str(args.from_results), "command": args.earlier_command,
               "version": args.earlier_version, "compute_s": args.earlier_compute_s,
               "added": args.earlier_added + ([{
                   "labels": here, "command": _command_line(),
                   "version": __import__("gyro_env").__version__}] if tasks else []),
               "added_here": here},
           "package_version": __import__("gyro_env").__version__,
           "compute_s": {k: v for k, v in cache.timing.items()},
           "tasks_from_cache": cache.hits, "tasks_computed": cache.misses,
           "environment": {k: os.environ[k] for k in ("NUMBA_NUM_THREADS",) if k in os.environ}}
    doc["timing_s"]["total"] = time.perf_counter() - t_start
    (out / "results.json").write_text(json.dumps(doc, indent=1, sort_keys=False,
                                                 default=json_default))
    made = write_plots(doc, scatter, out)
    text = report(doc, args, made)
    (out / "report.md").write_text(text)
    print(text)
    return doc


def _command_line() -> str:
    argv = sys.argv
    if argv and argv[0].endswith("monopile-cmg"):
        prog = "monopile-cmg " + " ".join(shlex.quote(a) for a in argv[1:])
    else:
        prog = " ".join(shlex.quote(a) for a in argv)
    env = " ".join(f"{k}={os.environ[k]}" for k in ("NUMBA_NUM_THREADS",) if k in os.environ)
    return (env + " " if env else "") + prog


if __name__ == "__main__":
    cli.script_main(main)
