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
``north-sea``, ``northern-north-sea``, or a CSV file: format in ``gyro_env.climate``); its
interval comes from the
workable Hs's interval over seeds (Student-t, 95 %). Periods outside the computed Tp range
are counted as not workable by default (``--beyond``; ``error`` refuses, ``nearest`` holds
the curve's end values: an extrapolation, reported as such); their share of the site is
reported either way.

Weather windows: the operation needs ``ceil(duration / 3 h)`` consecutive workable states.
A synthetic 3-hourly sequence with the site's joint distribution and a stated persistence
(a Gaussian-copula AR(1), e-folding time ``--persistence-h``; see gyro_env.climate) is run for
``--piles`` operations from many start times: the mean waiting time per pile, the campaign's
days and its cost at ``--day-rate`` (default $250,000 a day, thesis chapter 1).

CMG power: the gimbal drive's peak and RMS power ``M_phi * phidot`` in the most demanding
workable sea states (Hs = the workable Hs at each Tp, one wave seed), the spin motor's
holding power (windage and bearings; assumptions in gyro_env.agents.cmg_power) and its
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
from dataclasses import replace
from pathlib import Path

import numpy as np

from gyro_env import cli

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
    from gyro_env.agents.benchmark import AGENT_PREVIEW_S
    from gyro_env.agents.evaluation import BASELINES, ControllerSpec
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
                         "table FILE.csv (format: gyro_env.climate)")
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
    from gyro_env.records import RECORDS, read_record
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

def _sized(label: str, scale: float) -> str:
    """A controller's name at a CMG size: ``PD``, ``PD (2x)``."""
    return label if scale == 1.0 else f"{label} ({scale:g}x)"


def _controller_list(names: str, flag: str) -> list:
    by = _specs()
    out = []
    for name in [s.strip() for s in str(names).split(",") if s.strip()]:
        if name not in by:
            raise ValueError(f"{flag}: unknown controller {name!r}; choose from {list(by)}")
        out.append(by[name])
    return out


def build_tasks(args) -> list:
    from gyro_env.agents.evaluation import controller_specs
    from gyro_env.agents.saved import load_agent
    from gyro_env.agents.workability import WorkabilityTask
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


def _key(kind: str, task, extra=None) -> str:
    from gyro_env.agents.workability import _task_dict
    return json.dumps([kind, _task_dict(task), extra], sort_keys=True)


class Cache:
    """Finished tasks by key, in a JSON file rewritten (atomically) after each; beside them,
    under ``"__timing__"``, the compute seconds of each phase as measured by the runs that
    did the work (so that a run served from the cache can still say what the work cost)."""

    TIMING = "__timing__"
    DIGESTS = "__sha256__"          # each entry's digest: an edited entry is not served
    FORMAT = "__format__"           # the mark of this command's cache: nothing else is taken
    MARK = "monopile-cmg operability cache 1"
    SPECIAL = (TIMING, DIGESTS, FORMAT)

    def __init__(self, path):
        from gyro_env._files import read_json
        self.path = Path(path) if path else None
        self.data = {}
        if self.path is not None:
            where = self.path.parent if str(self.path.parent) else Path(".")
            if not where.is_dir() or not os.access(where, os.W_OK | os.X_OK) or (
                    self.path.exists() and not os.access(self.path, os.W_OK)):
                raise ValueError(f"--cache {self.path}: cannot be written here (checked "
                                 "before any work)")
        if self.path is not None and self.path.exists():
            self.data = read_json(self.path, "--cache")
            if not isinstance(self.data, dict) or self.data.get(self.FORMAT) != self.MARK \
                    or not isinstance(self.data.get(self.TIMING, {}), dict):
                raise ValueError(f"--cache {self.path}: not a cache file of this command (it "
                                 "is left as it is; name a new file)")
            digests = self.data.get(self.DIGESTS)
            digests = digests if isinstance(digests, dict) else {}
            changed = [k for k in self.data if k not in self.SPECIAL
                       and digests.get(k) != _digest(self.data[k])]
            for k in changed:
                del self.data[k]
            if changed:
                print(f"note: --cache {self.path}: {len(changed)} entries changed since they "
                      "were written (or from an older version); computing them again",
                      file=sys.stderr)
        self.data[self.FORMAT] = self.MARK
        self.data[self.DIGESTS] = {k: _digest(v) for k, v in self.data.items()
                                   if k not in self.SPECIAL}
        self.hits = self.misses = 0

    @property
    def timing(self) -> dict:
        return self.data.setdefault(self.TIMING, {})

    def put(self, key, value) -> None:
        self.data[key] = value
        self.data[self.DIGESTS][key] = _digest(value)
        self._save()

    def _save(self) -> None:
        if self.path is not None:
            tmp = self.path.with_name(self.path.name + ".tmp")
            tmp.write_text(json.dumps(self.data))
            os.replace(tmp, self.path)


def _digest(value) -> str:
    import hashlib
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()


def _run_cached(cache: Cache, fn, jobs: list, keys: list, workers: int, desc: str) -> list:
    from gyro_env.agents._pool import run_tasks
    todo = [j for j, k in enumerate(keys) if k not in cache.data]
    cache.hits += len(keys) - len(todo)
    cache.misses += len(todo)
    if todo:
        last = [time.perf_counter()]

        def store(i, r):                       # wall seconds since the previous result
            now = time.perf_counter()
            cache.data[keys[todo[i]]] = r
            cache.data[cache.DIGESTS][keys[todo[i]]] = _digest(r)
            cache.timing[desc] = cache.timing.get(desc, 0.0) + (now - last[0])
            last[0] = now
            cache._save()
        run_tasks(fn, [jobs[j] for j in todo], workers=workers, progress=True, desc=desc,
                  on_result=store)
    return [cache.data[k] for k in keys]


def _solve_bound_tp(task, starts):
    from gyro_env.agents.operability import solve_bound_task
    return solve_bound_task(task, starts)


def _drive(spec, sea_states, scale, duration, submergence):
    from gyro_env.agents.cmg_power import drive_power
    return drive_power(spec, sea_states, spin_momentum_scale=scale, duration_s=duration,
                       submergence_m=submergence)


def _start_for_bound(results: list, scale: float, tp: float, n_seeds: int):
    """Per seed, where the bound's search starts at ``tp``: the roots of the best
    controller at this size (the largest mean workable Hs at ``tp``, interpolated)."""
    best, h_best = None, -1.0
    for r in results:
        tk = r["task"]
        if tk["spin_momentum_scale"] != scale:
            continue
        per = np.array(r["hs_limit_per_seed"])
        tps = np.array(tk["tps"])
        row = np.array([np.interp(tp, tps, per[:, k]) for k in range(per.shape[1])])
        if row.mean() > h_best and per.shape[1] >= n_seeds:
            best, h_best = row[:n_seeds], row.mean()
    return None if best is None else [best.tolist()]


# ---------------------------------------------------------------- main

def main(argv=None) -> dict:
    args = parse(argv)
    from gyro_env.agents.evaluation import Case, check_cases
    from gyro_env.agents.operability import alpha_row, duration_h
    from gyro_env.climate import site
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
    from gyro_env.agents.evaluation import Case, check_cases
    sub = argparse.Namespace(**vars(args))
    sub.controllers, sub.agent, sub.scales = args.add_controllers, args.add_agents, [1.0]
    tasks = build_tasks(sub)
    have = {_sized(r["label"], float(r["task"]["spin_momentum_scale"])) for r in given}
    clash = sorted({_sized(t.controller.label, t.spin_momentum_scale) for t in tasks} & have)
    if clash:
        raise ValueError(f"--from-results {args.from_results} already has {clash}: add only "
                         "controllers it lacks")
    check_cases([Case(0.1, tp, 0, args.submergence) for tp in args.tp_list])
    return tasks


def earlier_results(args) -> list[dict]:
    """The root searches of an earlier run's ``results.json`` (``--from-results``), as
    :func:`gyro_env.agents.workability.solve_task` gave them (per-seed workable Hs, their
    mean and spread, the censoring marks) with each controller's drive power; ``args`` takes
    that run's root-search settings, so the report states them. A file that is not an
    operability results.json, or lacks the per-seed values, is an error naming it."""
    from gyro_env._files import InputFileError, read_json
    path = Path(args.from_results)
    doc = read_json(path, "--from-results")
    try:
        settings, controllers = doc["settings"], doc["controllers"]
        _check_settings(args, path, settings)
        return _earlier(args, path, doc, settings, controllers)
    except InputFileError:
        raise
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as exc:
        what = f"no {exc}" if isinstance(exc, KeyError) else f"{type(exc).__name__}: {exc}"
        raise ValueError(f"--from-results {path}: not an operability results.json "
                         f"({what})") from exc


def _check_settings(args, path, settings) -> None:
    """An earlier run's root-search settings, checked by this command's own argument types
    (a file edited to a negative limit or a thousand-hour record is refused like the flag)."""
    from gyro_env._files import InputFileError, show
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


def _check_controller(path, name: str, c) -> None:
    """The fields of one controller of an earlier results.json that this run reuses, each
    checked for its kind and range (``InputFileError`` naming the file and the field): a
    value of the wrong type would otherwise fail deep in the report."""
    import math as _m

    from gyro_env._files import InputFileError, show
    where = f"--from-results {path}: controllers[{name!r}]"

    def bad(field, why):
        raise InputFileError(f"{where}.{field} = {show(c.get(field))} {why}")

    def number(x, lo=0.0, hi=1e6):
        return isinstance(x, (int, float)) and not isinstance(x, bool) \
            and _m.isfinite(x) and lo <= x <= hi

    if not isinstance(c, dict):
        raise InputFileError(f"{where} must be an object")
    if not isinstance(c.get("kind"), str) or not c["kind"].replace("_", "").isalnum() \
            or len(c["kind"]) > 40:
        bad("kind", "must be a controller's kind (a plain name)")
    if not isinstance(c.get("n_seeds"), int) or isinstance(c["n_seeds"], bool) \
            or not 1 <= c["n_seeds"] <= 1000:
        bad("n_seeds", "must be an integer in [1, 1000]")
    if not number(c.get("spin_momentum_scale"), 1e-3, 25.0) \
            or c.get("spin_momentum_scale") <= 0:
        bad("spin_momentum_scale", "must be a number in (0, 25]")
    tps = c.get("tp_s", list(c.get("workable_hs_m") or {}))
    if not isinstance(tps, list) or not tps or len(tps) > 200 \
            or not all(number(float(t) if isinstance(t, str) and _is_num(t) else t, 0.5, 60.0)
                       for t in tps):
        bad("tp_s", "must be a list of peak periods in [0.5, 60] s")
    for f in ("workable_hs_m", "workable_hs_std_m"):
        v = c.get(f)
        if not isinstance(v, dict) or len(v) != len(tps) \
                or not all(number(x, 0.0, 100.0) for x in v.values()):
            bad(f, f"must map each of the {len(tps)} peak periods to a height in [0, 100] m")
    for f in ("censored_low", "censored_high"):
        v = c.get(f)
        if not isinstance(v, list) or len(v) != len(tps) or not all(isinstance(x, bool)
                                                                   for x in v):
            bad(f, f"must be a list of {len(tps)} true/false marks")
    ev = c.get("evaluations", 0)
    if not isinstance(ev, int) or isinstance(ev, bool) or not 0 <= ev <= 10 ** 9:
        bad("evaluations", "must be a count")
    p = c.get("power")
    if p is not None:
        rows = p.get("per_sea_state") if isinstance(p, dict) else None
        if not isinstance(rows, list) or len(rows) > 1000 or not all(
                isinstance(r, dict) and all(number(x, -1e9, 1e9) or isinstance(x, bool)
                                            for x in r.values()) for r in rows):
            bad("power", "must be the drive power's record (per_sea_state: rows of numbers)")


def _is_num(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _check_provenance(path, doc) -> None:
    """The earlier run's command lines and chain of re-weightings: text and lists of the
    kinds the report shows (``InputFileError`` naming the field)."""
    from gyro_env._files import InputFileError, show
    where = f"--from-results {path}"
    if not isinstance(doc.get("command", ""), str):
        raise InputFileError(f"{where}: command = {show(doc.get('command'))} must be text")
    fr = doc.get("from_results")
    if fr is None:
        return
    if not isinstance(fr, dict):
        raise InputFileError(f"{where}: from_results = {show(fr)} must be an object or null")
    for f in ("command", "file", "version"):
        if fr.get(f) is not None and not isinstance(fr[f], str):
            raise InputFileError(f"{where}: from_results.{f} = {show(fr[f])} must be text")
    added = fr.get("added", [])
    if not isinstance(added, list) or len(added) > 1000 or not all(
            isinstance(a, dict) and isinstance(a.get("command", ""), str)
            and isinstance(a.get("labels", []), list)
            and all(isinstance(x, str) and len(x) <= 80 for x in a.get("labels", []))
            for a in added):
        raise InputFileError(f"{where}: from_results.added = {show(added)} must be a list "
                             "of {labels: [names], command: text}")
    def seconds(x):
        return isinstance(x, (int, float)) and not isinstance(x, bool) and 0 <= x < 1e12

    cs = fr.get("compute_s")
    if cs is not None and not (seconds(cs) or isinstance(cs, dict) and len(cs) <= 100 and all(
            isinstance(k, str) and len(k) <= 80 and seconds(v) for k, v in cs.items())):
        raise InputFileError(f"{where}: from_results.compute_s = {show(cs)} must be seconds "
                             "(or seconds per stage)")


def _earlier(args, path, doc, settings, controllers) -> list[dict]:
    import numpy as np
    for k in ROOT_SEARCH_ARGS:
        if k in settings:
            setattr(args, k, settings[k])
    args.tp_list = list(args.tps)
    out = []
    from gyro_env._files import check_label
    if not isinstance(controllers, dict) or not controllers:
        raise ValueError(f"--from-results {path}: no controllers' curves in it")
    for name, c in controllers.items():
        check_label(name, f"--from-results {path}: controllers")
        _check_controller(path, name, c)
        if "hs_limit_per_seed" not in c:
            raise ValueError(f"--from-results {path}: {name!r} has no per-seed workable Hs "
                             "(hs_limit_per_seed)")
        tps = [float(t) for t in c.get("tp_s", c["workable_hs_m"])]
        per_seed = np.array(c["hs_limit_per_seed"], float)
        if not (np.all(np.isfinite(per_seed)) and np.all(per_seed >= 0)):
            raise ValueError(f"--from-results {path}: {name!r}'s per-seed workable Hs must be "
                             "finite numbers >= 0")
        scale = float(c["spin_momentum_scale"])
        base = name[:-len(f" ({scale:g}x)")] if scale != 1.0 else name
        label = base if _sized(base, scale) == name else name     # "PD (2x)" -> "PD"
        r = {"label": label, "kind": c["kind"],
             "task": {"tps": tps, "n_seeds": int(c["n_seeds"]), "spin_momentum_scale": scale,
                      "controller": {"kind": c["kind"],
                                     "gravity_lever": c.get("gravity_lever")}},
             "hs_limit_per_seed": per_seed.tolist(),
             "hs_limit_mean": [float(c["workable_hs_m"][k]) for k in c["workable_hs_m"]],
             "hs_limit_std": [float(c["workable_hs_std_m"][k])
                              for k in c["workable_hs_std_m"]],
             "censored_low": c["censored_low"], "censored_high": c["censored_high"],
             "evaluations": c.get("evaluations", 0), "power": c.get("power"),
             "from": str(path)}
        if per_seed.shape != (len(tps), r["task"]["n_seeds"]) or not np.allclose(
                per_seed.mean(axis=1), r["hs_limit_mean"], rtol=1e-9, atol=1e-12):
            raise ValueError(f"--from-results {path}: {name!r}'s per-seed workable Hs do not "
                             "match its curve (a file edited by hand?)")
        out.append(r)
    # the simulation's command, also through a chain of re-weightings, and the runs that
    # added rows on the way
    _check_provenance(path, doc)
    base = doc.get("from_results") or {}
    args.earlier_command = base.get("command") or doc.get("command")
    args.earlier_added = list(base.get("added", []))
    args.earlier_version = base.get("version") if base else doc.get("package_version")
    # what the simulation cost (its own record, kept through the chain)
    args.earlier_compute_s = base.get("compute_s") if base else doc.get("compute_s")
    return out


def _run(args, scatter, tasks, out: Path, given: list | None = None) -> dict:
    from gyro_env.agents.cmg_power import power_summary, size_power
    from gyro_env.agents.operability import (ALPHA_BASE_CASE, BOUND_LABEL, WorkableCurve,
                                             alpha_row, summarize_controller)
    from gyro_env.agents.workability import solve_task
    from gyro_env.climate import STATE_H, synthetic_series
    t_start = time.perf_counter()
    here = [_sized(t.controller.label, t.spin_momentum_scale) for t in tasks]
    cache = Cache(args.cache)
    timing = {}
    t0 = time.perf_counter()
    solved = []
    if tasks:
        solved = _run_cached(cache, solve_task, [(t,) for t in tasks],
                             [_key("workability", t) for t in tasks], args.workers,
                             "root searches")
        timing["root searches"] = time.perf_counter() - t0
    results = (list(given) if given is not None else []) + solved
    # the bound: one task per (size, Tp), started from the best controller's roots
    if args.bound and given is None:
        t0 = time.perf_counter()
        btps = list(args.bound_tps or args.tps)
        bscales = sorted(set(args.bound_scales))
        nb = args.bound_seeds or args.seeds
        base = tasks[0]
        jobs, keys = [], []
        for scale in bscales:
            for tp in btps:
                tk = replace(base, tps=(tp,), spin_momentum_scale=scale, n_seeds=nb)
                start = _start_for_bound(results, scale, tp, nb)
                jobs.append((tk, start))
                keys.append(_key("bound", tk, start))
        parts = _run_cached(cache, _solve_bound_tp, jobs, keys, args.workers, "bound")
        for scale in bscales:
            ps = [p for (tk, _), p in zip(jobs, parts) if tk.spin_momentum_scale == scale]
            merged = dict(ps[0])
            merged["task"] = dict(ps[0]["task"], tps=btps)
            for k in ("hs_limit_per_seed", "hs_limit_mean", "hs_limit_std", "censored_low",
                      "censored_high"):
                merged[k] = [x for p in ps for x in p[k]]
            merged["evaluations"] = sum(p["evaluations"] for p in ps)
            merged["label"] = BOUND_LABEL
            merged["kind"] = "bound"
            results.append(merged)
        timing["bound"] = time.perf_counter() - t0
    # the sea-state sequences
    n_states = int(round(args.years * 365.25 * 24 / STATE_H))
    pers = [args.persistence_h] + [p for p in args.persistence_sensitivity
                                   if p != args.persistence_h]
    record = getattr(args, "sea_record", None)
    fitted = None
    if record is not None:                  # the synthetic series also at the record's
        from gyro_env.records import fitted_persistence_h
        fitted = round(fitted_persistence_h(record), 1)
        if fitted not in pers and math.isfinite(fitted):
            pers.append(fitted)
    series = {p: synthetic_series(scatter, n_states, persistence_h=p, seed=0) for p in pers}
    # per controller and size
    controllers = {}
    for r in results:
        tk = r["task"]
        scale = float(tk["spin_momentum_scale"])
        name = _sized(r["label"], scale)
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
    # the gimbal drive's power in the most demanding workable sea states
    if tasks and not args.no_power:
        t0 = time.perf_counter()
        jobs, keys, names = [], [], []
        for t, r in zip(tasks, solved):
            if t.controller.kind == "locked":
                continue
            scale = t.spin_momentum_scale
            name = _sized(r["label"], scale)
            states = [(round(float(h), 3), float(tp)) for h, tp in
                      zip(r["hs_limit_mean"], t.tps) if h >= 0.1]
            if not states:
                continue
            jobs.append((t.controller, states, scale, args.duration, args.submergence))
            keys.append(_key("power", t, states))
            names.append(name)
        rows = _run_cached(cache, _drive, jobs, keys, args.workers, "drive power")
        for name, rr in zip(names, rows):
            controllers[name]["power"] = {"per_sea_state": rr, "max": power_summary(rr)}
        timing["drive power"] = time.perf_counter() - t0
    # sizes: ring, spin motor (bearing load from the PD's moments, else the largest)
    sizes = []
    for scale in sorted(set(args.scales) | {float(t.spin_momentum_scale) for t in tasks}
                        | {float(c["spin_momentum_scale"]) for c in controllers.values()}):
        at = {n: c for n, c in controllers.items() if c["spin_momentum_scale"] == scale}
        if not at:
            continue
        mom = [c["power"]["max"]["mean_abs_moment_kNm"] for c in at.values() if "power" in c]
        pd = next((c for c in at.values() if c["kind"] == "pd" and "power" in c), None)
        m = pd["power"]["max"]["mean_abs_moment_kNm"] if pd else (max(mom) if mom else 0.0)
        sizes.append({**size_power(None, scale, m), "bearing_moment_kNm": m,
                      "controllers": sorted(at)})
    locked = next((n for n, c in controllers.items() if c["kind"] == "locked"), None)
    row = alpha_row(args.t_pop_h)
    doc = {"site": {"name": scatter.name, "source": scatter.source, "argument": args.site,
                    "mean_hs_m": scatter.mean_hs(), "p_hs_above_2m": scatter.prob_hs_above(2.0),
                    "p_hs_at_most_1_5m": scatter.prob_hs_below(1.5),
                    "p_hs_at_most_2_5m": scatter.prob_hs_below(2.5),
                    "tp_outside_computed_range": _outside(scatter, args.tps)},
           "alpha": {"table": ALPHA_BASE_CASE.name, "t_pop_h": args.t_pop_h,
                     "hs_columns_m": list(ALPHA_BASE_CASE.hs_m), "row": list(row),
                     "applied": "once: a sea state is workable when Hs <= alpha(T_POP, "
                                "Hs_w(Tp)) * Hs_w(Tp), alpha linear in Hs_w between the "
                                "columns and held at the end columns",
                     "verified": False,     # no copy of the standard was reachable
                     "row_matches_third_party_transcription": _row_t(args.t_pop_h)
                     in ALPHA_BASE_CASE.transcribed_elsewhere_t_pop_h},
           "scatter": {"hs_m": list(scatter.hs_m), "tp_s": list(scatter.tp_s),
                       "probability": [list(r) for r in scatter.probability],
                       "within_bin": "uniform in Hs; edges half-way between centres"},
           "beyond": args.beyond, "piles": args.piles, "day_rate_usd": args.day_rate,
           "duration_h": args.t_pop_h, "persistence_h": args.persistence_h,
           "record": None if record is None else {
               "name": record.name, "summary": record.describe(), "source": record.source,
               "fitted_persistence_h": fitted, "assumed_persistence_h": args.persistence_h},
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
                                                 default=_json_default))
    plots = _plots(doc, scatter, out)
    text = _report(doc, args, plots)
    (out / "report.md").write_text(text)
    print(text)
    return doc


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o).__name__)


def _outside(scatter, tps) -> float:
    tp = np.asarray(scatter.tp_s)
    return float(scatter.tp_marginal[(tp < min(tps) - 1e-9) | (tp > max(tps) + 1e-9)].sum())


def _command_line() -> str:
    argv = sys.argv
    if argv and argv[0].endswith("monopile-cmg"):
        prog = "monopile-cmg " + " ".join(shlex.quote(a) for a in argv[1:])
    else:
        prog = " ".join(shlex.quote(a) for a in argv)
    env = " ".join(f"{k}={os.environ[k]}" for k in ("NUMBA_NUM_THREADS",) if k in os.environ)
    return (env + " " if env else "") + prog


# ---------------------------------------------------------------- plots

def _plots(doc, scatter, out: Path) -> list[str]:
    try:
        from gyro_env._optional import require
        matplotlib = require("matplotlib", "the operability plots")
    except ImportError as exc:
        print(f"operability: no plots ({exc})", file=sys.stderr)
        return []
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    made = []
    fig, ax = plt.subplots(figsize=(8, 5.5))
    p = scatter.p.copy()
    p[p <= 0] = np.nan
    mesh = ax.pcolormesh(scatter.tp_edges, scatter.hs_edges, p, cmap="Blues",
                         norm=LogNorm(vmin=1e-5, vmax=np.nanmax(p)), shading="flat")
    fig.colorbar(mesh, ax=ax, label="probability of a 3-h sea state")
    for name, c in doc["controllers"].items():
        if c["spin_momentum_scale"] != 1.0:
            continue
        tps = [float(t) for t in c["forecast_limit_hs_m"]]
        ax.plot(tps, list(c["forecast_limit_hs_m"].values()), "o-", ms=3, lw=1.5,
                label=f"{name}: {100 * c['operability']:.0f} %")
    ax.set_xlim(scatter.tp_edges[0], min(20.0, scatter.tp_edges[-1]))
    ax.set_ylim(0, min(8.0, scatter.hs_edges[-1]))
    ax.set_xlabel("peak period Tp (s)")
    ax.set_ylabel("significant wave height Hs (m)")
    ax.set_title(f"{doc['site']['name']}: forecast limit alpha x workable Hs "
                 f"(T_POP {doc['duration_h']:.3g} h); below a line: workable", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "scatter.png", dpi=110)
    plt.close(fig)
    made.append("scatter.png")
    scales = sorted({c["spin_momentum_scale"] for c in doc["controllers"].values()})
    if len(scales) > 1:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
        base = {}
        for name, c in doc["controllers"].items():
            lab = name.split(" (")[0] if c["spin_momentum_scale"] != 1.0 else name
            base.setdefault((c["kind"], lab), []).append(c)
        for (kind, lab), cs in base.items():
            if kind == "locked":
                c = cs[0]
                a1.axhline(100 * c["operability"], color="k", ls="--", lw=1, label="locked")
                if c["campaign_days"] is not None:
                    a2.axhline(c["campaign_days"], color="k", ls="--", lw=1, label="locked")
                continue
            if len(cs) < 2:
                continue
            cs = sorted(cs, key=lambda c: c["spin_momentum_scale"])
            x = [c["spin_momentum_scale"] for c in cs]
            op = np.array([c["operability"] for c in cs])
            ci = np.array([c["operability_ci"] for c in cs])
            a1.errorbar(x, 100 * op, yerr=100 * np.abs(ci.T - op), marker="o", capsize=3,
                        label=lab)
            days = [c["campaign_days"] if c["campaign_days"] is not None else np.nan
                    for c in cs]
            dci = np.array([[d if d is not None else np.nan for d in c["campaign_days_ci"]]
                            for c in cs])
            a2.errorbar(x, days, yerr=np.abs(dci.T - np.array(days)), marker="o", capsize=3,
                        label=lab)
        a1.set_xlabel("spin momentum / thesis CMG's")
        a1.set_ylabel("operability (% of 3-h sea states)")
        a2.set_xlabel("spin momentum / thesis CMG's")
        a2.set_ylabel(f"campaign days ({doc['piles']} piles)")
        for a in (a1, a2):
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / "sizing.png", dpi=110)
        plt.close(fig)
        made.append("sizing.png")
    rec = {n: c["record"] for n, c in doc["controllers"].items() if c.get("record")}
    if rec:
        months = np.arange(1, 13)
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
        colours = plt.cm.tab20(np.linspace(0, 1, 20))
        for j, (name, r) in enumerate(rec.items()):
            col = colours[j % 20]
            a1.plot(months, r["by_month"]["workable_share"], marker="o", ms=3, label=name,
                    color=col)
            days = [np.nan if d is None else d
                    for d in r["by_month"]["campaign_days_by_start_month"]]
            a2.plot(months, days, marker="o", ms=3, label=name, color=col)
        a1.set_ylabel("share of workable sea states")
        a2.set_ylabel(f"campaign days ({doc['piles']} piles), by start month")
        for a in (a1, a2):
            a.set_xticks(months)
            a.set_xticklabels("JFMAMJJASOND")
            a.grid(alpha=0.3)
        a1.legend(fontsize=7)
        fig.suptitle(f"Seasons on the record {doc['record']['name']}")
        fig.tight_layout()
        fig.savefig(out / "seasons.png", dpi=110)
        plt.close(fig)
        made.append("seasons.png")
    return made


# ---------------------------------------------------------------- report

def _days(c, key="campaign_days") -> str:
    v = c.get(key)
    if v is None:
        return f"> {c.get('campaign_days_at_least', float('nan')):.0f}" if key == "campaign_days" \
            else "–"
    return f"{v:,.0f}" if v >= 100 else f"{v:.1f}"


def _report(doc, args, plots) -> str:
    from gyro_env._files import md_code
    st = doc["site"]
    al = doc["alpha"]
    cs = doc["controllers"]
    L = ["# Operability at a site", "",
         f"Command: {md_code(doc['command'])}", ""]
    if doc.get("from_results"):
        fr = doc["from_results"]
        added = fr.get("added", [])
        mine = fr.get("added_here", [])
        other = "other " if mine else ""
        L += [("No simulation in this run" if not mine else
               f"Root searches in this run only for {', '.join(mine)} (at the file's "
               "settings)") + f": the {other}workable Hs curves (per seed) and drive power "
              f"are those of {md_code(fr['file'])} (made by {md_code(fr['command'])}"
              + "".join(f"; {', '.join(a['labels'])} added by {md_code(a['command'])}"
                        + (f" (version {a['version']})" if a.get("version") else "")
                        for a in (added[:-1] if mine else added))
              + "), weighed here for this site, duration, forecast factor, persistence and "
              "fleet.", ""]
    L += [
         f"Site **{st['name']}** ({st['source']}): mean Hs {st['mean_hs_m']:.2f} m, "
         f"P(Hs > 2 m) {st['p_hs_above_2m']:.2f}, P(Hs <= 1.5 m) {st['p_hs_at_most_1_5m']:.2f}, "
         f"P(Hs <= 2.5 m) {st['p_hs_at_most_2_5m']:.2f}; an all-year climate (no seasons).", "",
         f"Operation: planned period T_POP {doc['duration_h']:.3g} h "
         + ("(--duration-h)" if args.duration_h is not None else
            f"({args.setup_h:g} h set-up + {args.lowering_m:g} m at {args.winch_speed:g} m/min)")
         + f", i.e. {next(iter(cs.values()))['operation_states']} consecutive 3-h sea states; "
         f"{doc['piles']} piles at ${doc['day_rate_usd']:,.0f} a day.", "",
         f"Forecast factor: {al['table']}, row T_POP <= "
         f"{_row_t(al['t_pop_h']):g} h: alpha = "
         + ", ".join(f"{a:.2f} at {h:g} m" for h, a in zip(al["hs_columns_m"], al["row"]))
         + " (linear between). **Applied once**: a sea state is workable when Hs <= "
         "alpha(Hs_w) x Hs_w(Tp). No copy of the standard was reachable here: the rows "
         "T_POP <= 12 h and <= 24 h agree with one third-party transcription (not a "
         "publication), the longer rows are transcribed from memory "
         "(gyro_env.agents.operability): check them against your edition.", "",
         f"Workable Hs: largest Hs whose MPM crane-wire angle over a {args.duration:g}-s record "
         f"stays below {args.limit:g} deg"
         + (f" (and MPM gripper force below {args.gripper_limit:g} kN)" if args.gripper_limit
            else "")
         + f", {args.submergence:g} m submerged, the physical CMG (0.3 rad/s, end stops), "
         f"{args.seeds} held-out wave seeds per Tp; Tp {', '.join(f'{t:g}' for t in args.tps)} s. "
         f"The site's sea states with Tp outside {min(args.tps):g}-{max(args.tps):g} s: "
         f"**{100 * st['tp_outside_computed_range']:.1f} %** of the time, "
         + {"unworkable": "counted as not workable (a lower bound on operability)",
            "nearest": "given the curve's nearest end value (an extrapolation)",
            "error": "none (refused otherwise)"}[args.beyond] + ".", "",
         f"Weather windows: a synthetic 3-hourly series of {args.years:g} years with the site's "
         f"joint distribution and persistence e-folding time {args.persistence_h:g} h (an "
         "assumption: the synoptic scale, not a fit to a record; a Gaussian-copula AR(1), "
         "gyro_env.climate); campaigns from "
         f"{args.starts} random start times. Intervals: the workable Hs's 95 % interval over "
         "seeds carried through.", ""]
    L += ["## Headline", "",
          f"| controller | CMG | operability | campaign of {doc['piles']} piles (days) | cost (M USD) |",
          "|---|---|---|---|---|"]
    for name, c in cs.items():
        L.append(f"| {name} | {c['spin_momentum_scale']:g}x | {100 * c['operability']:.0f} % | "
                 f"{_days(c)} | "
                 + (f"{c['cost_usd'] / 1e6:,.0f}" if c["cost_usd"] is not None else "–") + " |")
    L.append("")
    L += ["## Operability and campaign, per controller", "",
          "| controller | CMG | mean workable Hs over its Tp (m) | operability | 95 % interval | waiting per pile (days) "
          f"| campaign, {doc['piles']} piles (days) | interval | 5-95 % over start dates | cost (M USD) |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for name, c in cs.items():
        h = np.mean(list(c["workable_hs_m"].values()))
        ci = c["operability_ci"]
        dci = c["campaign_days_ci"]
        p5 = c["campaign_days_p05_p95"]
        L.append(f"| {name} | {c['spin_momentum_scale']:g}x | {h:.2f} | "
                 f"{100 * c['operability']:.1f} % | {100 * ci[0]:.1f}-{100 * ci[1]:.1f} % | "
                 f"{_days(c, 'waiting_days')} | {_days(c)} | "
                 f"{_fmt(dci[0])}-{_fmt(dci[1])} | "
                 + (f"{_fmt(p5[0])}-{_fmt(p5[1])}" if p5 else "–") + " | "
                 + (f"{c['cost_usd'] / 1e6:,.0f}" if c["cost_usd"] is not None else "–") + " |")
    L.append("")
    pers = sorted({float(p) for c in cs.values() for p in c["persistence"]})
    if len(pers) > 1:
        L += ["Campaign days against the assumed persistence (e-folding time of the series):", "",
              "| controller | " + " | ".join(f"{p:g} h" for p in pers) + " |",
              "|---" * (len(pers) + 1) + "|"]
        for name, c in cs.items():
            L.append(f"| {name} | " + " | ".join(_fmt(c["persistence"][f"{p:g}"]) for p in pers)
                     + " |")
        L.append("")
    L += ["## Workable Hs per Tp (m, mean over seeds; '≥': workable up to the steepest sea "
          "searched, '≤': not workable even at the smallest)", ""]
    all_tps = sorted({float(t) for c in cs.values() for t in c["workable_hs_m"]})
    L += ["| controller | " + " | ".join(f"{t:g}" for t in all_tps) + " |",
          "|---" * (len(all_tps) + 1) + "|"]
    from gyro_env.scripts.workability import censored_cell
    for name, c in cs.items():
        cells = []
        keys = list(c["workable_hs_m"])
        for t in all_tps:
            k = f"{t:g}"
            if k not in c["workable_hs_m"]:
                cells.append("–")
                continue
            j = keys.index(k)
            cells.append(censored_cell(f"{c['workable_hs_m'][k]:.2f}", c["censored_low"][j],
                                       c["censored_high"][j]))
        L.append(f"| {name} | " + " | ".join(cells) + " |")
    L.append("")
    if "scatter.png" in plots:
        L += ["![scatter diagram with the forecast limits](scatter.png)", ""]
    # power and sizes
    pw = {n: c["power"]["max"] for n, c in cs.items() if "power" in c}
    if pw:
        L += ["## CMG power", "",
              "Gimbal drive: `M_phi * phidot` from the gimbal equation (inverse dynamics per "
              "control step), in the most demanding workable sea states (Hs = the workable Hs "
              "at each Tp, first held-out seed); the largest over Tp. Steps at an end stop "
              "are left out (the stop holds the gimbal there). Positive power: the drive does "
              "work; negative: it brakes. In these seas the gyroscopic reaction drives the "
              "gimbal to its rate limit and the drive holds it there, so it brakes almost all "
              "the time (mean positive power near zero): the drive's rating is set by the "
              "braking torque and power, which a regenerative drive could recover.", "",
              "| controller | peak power (kW) | RMS power (kW) | mean positive (kW) | peak torque (kNm) "
              "| RMS torque (kNm) | mean moment on pile (kNm) |", "|---|---|---|---|---|---|---|"]
        for n, m in pw.items():
            L.append(f"| {n} | {m['peak_kW']:.1f} | {m['rms_kW']:.1f} | {m['mean_positive_kW']:.1f} "
                     f"| {m['peak_torque_kNm']:.0f} | {m['rms_torque_kNm']:.0f} "
                     f"| {m['mean_abs_moment_kNm']:.0f} |")
        L.append("")
    if doc["sizes"]:
        mdl = doc["sizes"][0]["model"]
        L += [f"Spin motor (assumptions: air {mdl['air_density']:g} kg/m3 in the housing, "
              f"bearings mu {mdl['bearing_mu']:g}, bore {mdl['bearing_bore_m']:g} m, span "
              f"{mdl['bearing_span_m']:g} m, spin-up in {mdl['spin_up_h']:g} h; bearing load from "
              "the PD's mean moment): the simulator's sizes spin the *same ring* faster; a "
              "*similar ring* at 2000 rpm (dimensions x scale^(1/5)) is the alternative.", "",
              "| scale | ring | mass (t) | rpm | rim speed (m/s) | rim stress (MPa) | windage (kW) "
              "| bearings (kW) | holding (kW) | spin-up (kW) | stored energy (kWh) |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
        for s in doc["sizes"]:
            for how, lab in (("same_ring", "same ring"), ("scaled_ring", "similar ring")):
                r = s[how]
                L.append(f"| {s['scale']:g} | {lab} | {r['mass_t']:.1f} | {r['rpm']:.0f} | "
                         f"{r['rim_speed_m_s']:.0f} | {r['rim_stress_MPa']:.0f} | "
                         f"{r['windage_kW']:.0f} | {r['bearing_kW']:.1f} | {r['hold_kW']:.0f} | "
                         f"{r['spin_up_kW']:.0f} | {r['energy_kWh']:.0f} |")
        L += ["", "A thin ring's rim stress is rho v^2: steel rings above about 1 GPa are not "
              "credible, so the larger sizes need the similar (heavier) ring, not more rpm.", ""]
    if "sizing.png" in plots:
        L += ["## Operability and campaign days against the CMG size", "",
              "![sizing](sizing.png)", ""]
    L += _record_section(doc, plots)
    notes = [f"{n}: run with gravity lever '{c['gravity_lever']}' (the physics it was trained in)"
             for n, c in cs.items() if c.get("gravity_lever") not in (None, "steel_cg")]
    if notes:
        L += ["Notes: " + "; ".join(notes) + ".", ""]
    L += _caveats(doc, args)
    tm = doc["timing_s"]
    line = ("Run time of this invocation: " + ", ".join(f"{k} {v:.0f} s" for k, v in tm.items())
            + f" ({args.workers} worker{'s' if args.workers > 1 else ''})")
    if doc["tasks_from_cache"]:
        cp = doc["compute_s"]
        line += (f"; {doc['tasks_from_cache']} of {doc['tasks_from_cache'] + doc['tasks_computed']} "
                 f"tasks were taken from --cache, filled by earlier runs of this command"
                 + (" (their compute time as recorded there: "
                    + ", ".join(f"{k} {v:.0f} s" for k, v in cp.items()) + ")" if cp else ""))
    L += [line + ".", ""]
    return "\n".join(L)


def _record_section(doc, plots) -> list[str]:
    """The campaigns on the sea-state record beside the synthetic series'."""
    rd = doc.get("record")
    if not rd:
        return []
    from gyro_env._files import md_text
    fit = rd["fitted_persistence_h"]
    L = ["## On the record", "",
         f"Record: {md_text(rd['summary'])} ({md_text(rd['source'])}). Campaigns of "
         f"{doc['piles']} piles start at every 3-hourly state of its first half (not at "
         "random times on a synthetic series); the windows, waiting and campaign days are "
         f"the record's own. Its normal-score Hs decorrelates (1/e) in {fit:g} h; the synthetic "
         f"series assumes {rd['assumed_persistence_h']:g} h, and is also run at {fit:g} h "
         "(the columns at the right).", "",
         "| controller | campaign days (record) | 5-95 % over starts | waiting per pile (d) | "
         "best start month | worst start month | synthetic, assumed | synthetic, fitted |",
         "|---|---|---|---|---|---|---|---|"]
    names = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
    assumed_key, fitted_key = f"{rd['assumed_persistence_h']:g}", f"{fit:g}"
    for name, c in doc["controllers"].items():
        r = c.get("record")
        if not r:
            continue
        by = r["by_month"]["campaign_days_by_start_month"]
        known = [(d, k) for k, d in enumerate(by) if d is not None]
        best = min(known)[1] if known else None
        worst = max(known)[1] if known else None
        p = r["campaign_days_p05_p95"] or [math.nan, math.nan]
        syn = c.get("persistence", {})

        def fmt(v):
            return "-" if v is None else f"{v:.0f}"
        L.append(f"| {name} | {fmt(r['campaign_days'])} | {p[0]:.0f}-{p[1]:.0f} | "
                 f"{(r['waiting_days'] or math.nan):.2f} | "
                 f"{names[best] if best is not None else '-'} ({fmt(by[best]) if best is not None else '-'}) | "
                 f"{names[worst] if worst is not None else '-'} ({fmt(by[worst]) if worst is not None else '-'}) | "
                 f"{fmt(syn.get(assumed_key))} | {fmt(syn.get(fitted_key))} |")
    L.append("")
    if "seasons.png" in plots:
        L += ["![seasons: workable share per month, campaign days by start month](seasons.png)",
              ""]
    return L


def _caveats(doc, args) -> list[str]:
    cs = doc["controllers"]
    kinds = {c["kind"] for c in cs.values()}
    L = ["## What these numbers are, and are not", ""]
    rec = max(args.duration - 40.0, 1.0)             # the record after the left-out ramp
    fac = [100 * (math.sqrt(math.log(10800.0 / tz) / math.log(max(rec / tz, 1.01))) - 1)
           for tz in (4.0, 10.0)]
    L.append(f"- The workable Hs is the thesis' criterion at one submergence ({args.submergence:g} m, "
             f"where the PD is tuned) and the MPM over the simulated {args.duration:g}-s record, not "
             "over a 3-h sea state: a 3-h MPM is larger by sqrt(ln(3 h / T_z) / ln(record / T_z)), "
             f"{min(fac):.0f}-{max(fac):.0f} % for response periods T_z of 4-10 s, so every "
             "workable Hs here is optimistic by roughly as much (less the drag's nonlinearity); "
             "the lowering passes through other depths; the gripper force is "
             + ("limited too." if args.gripper_limit else "not limited."))
    L.append("- The site is an all-year climate: no seasons (a summer campaign does better) and "
             "no wind, current or vessel-motion limits; transit, loading and other work between "
             "piles are not counted.")
    note = ("- The forecast factor's table is not verified against the standard (see above "
            "and gyro_env.agents.operability)")
    if doc["site"]["argument"] == "north-sea":
        note += ("; the North Sea parameters are DNV's axtreme example's, their primary "
                 "published source not found")
    fr = doc.get("from_results") or {}
    versions = {a.get("version") for a in fr.get("added", [])}
    if fr.get("added") and versions != {fr.get("version")}:
        base = (f"version {fr['version']}" if fr.get("version")
                else "an unrecorded earlier version")
        new = ", ".join(sorted(v or "?" for v in versions))
        L.append(f"- Rows from different runs of different code: the file's curves by {base}, "
                 f"the added ones by version {new} (see the CHANGELOG for what changed "
                 "between them).")
    L.append(f"{note}; the persistence time ({args.persistence_h:g} h) is an assumption, "
             "with its sensitivity "
             "in the table above.")
    if "mpc" not in kinds:
        hours = len(args.tps) * args.seeds * 15 * 10.0 * args.duration / 1200.0 / 3600.0
        L.append("- The preview MPC was not run: its root search costs about 10 s of one core per "
                 "sea state and evaluation of a 1200-s record (measured here), some "
                 f"{hours:.0f} core-hours for the thesis CMG alone at these settings. The MPC's "
                 "DAgger student (`mpc_student_thesis_cmg`, the same wave sensor) stands in for "
                 "it: in the fair benchmark (docs/results/fair_benchmark) the students "
                 "(dagger_mpc_wide) match the MPC's MPM ratio on the thesis sweep (0.921 against "
                 "0.919) and come within 5 % of it at other depths.")
    if "bound" in kinds:
        b = [c for c in cs.values() if c["kind"] == "bound"]
        L.append("- The clairvoyant bound was computed at Tp "
                 + ", ".join(f"{float(t):g}" for t in b[0]["workable_hs_m"])
                 + f" s only ({b[0]['n_seeds']} seeds; each evaluation is a QP over the whole "
                 "record), interpolated linearly between them like the other curves; at sizes "
                 + ", ".join(f"{c['spin_momentum_scale']:g}x" for c in b) + ".")
    L.append("")
    return L


def _row_t(t_pop: float) -> float:
    from gyro_env.agents.operability import ALPHA_BASE_CASE
    return next(t for t in ALPHA_BASE_CASE.t_pop_h if t_pop <= t)


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:,.0f}" if v >= 100 else f"{v:.1f}"


if __name__ == "__main__":
    cli.script_main(main)
