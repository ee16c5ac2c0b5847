"""Operability at a site: the share of sea states a lowering can be done in, weather windows,
waiting time and the campaign's days and cost -- per controller and CMG size.

The expensive part, the workable Hs per Tp of each controller (a root search over wave
seeds), is :mod:`gyro_env.agents.studies.workability`'s; everything here is a fast, pure function of
that curve, a site's scatter table (:mod:`gyro_env.sea.climate`), the forecast factor and the
operation's duration:

1. **Forecast factor** (:func:`alpha`): a weather-restricted operation may start only if the
   *forecast* Hs is below ``alpha * Hs_limit`` (DNV-ST-N001 §2.6: the operational limit
   ``OP_LIM`` times ``alpha`` is the forecast limit ``OP_WF``). ``alpha`` depends on the
   planned operation period ``T_POP`` and on the limit itself; :data:`ALPHA_BASE_CASE` is the
   standard's base-case table for waves (no met-ocean monitoring, a regular forecast), linear
   in Hs between its columns as the standard allows -- its rows <= 12 h and <= 24 h
   agree with one third-party transcription (not a publication), the longer ones are from
   memory (see there).
2. **Operability** (:func:`operability`): the probability that a 3-hour sea state is
   workable, ``Hs <= alpha(T_POP, Hs_w(Tp)) * Hs_w(Tp)`` -- alpha applied once, here and only
   here (:func:`limit_hs`) -- with ``Hs_w`` interpolated linearly in Tp between the computed
   periods and each Hs bin counted by the share of it below the limit.
3. **Weather windows** (:func:`campaign`): an operation of ``duration_h`` (= T_POP) needs
   ``ceil(duration_h / 3)`` consecutive states below the forecast limit; on a synthetic
   3-hourly sequence with the site's distribution and a stated persistence
   (:func:`gyro_env.sea.climate.synthetic_series`) a campaign of N piles is run from many random
   start times: the mean waiting time per pile, the campaign's days and its cost at a day
   rate (thesis, chapter 1: up to $250,000 a day).
4. **The bound** (:func:`solve_bound_task`): the clairvoyant bound's workable Hs by a
   sparing sequential root search (each evaluation is a QP over the whole record).

Beyond the computed periods (``beyond``): ``"error"`` refuses a site with any probability at a
Tp outside the curve's range; ``"unworkable"`` counts those states as not workable
(conservative: nothing is assumed); ``"nearest"`` holds the curve's end values (an
extrapolation, reported as such). Whatever is chosen, the share of the site's sea states it
concerned is returned (``outside_share``).

The workable Hs carries its uncertainty over wave seeds: :meth:`WorkableCurve.ci` (Student-t
interval of the mean over seeds) gives the operability's interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gyro_env.sea.climate import SyntheticSeries
from gyro_env.sea.scatter import (STATE_H, Scatter)
from gyro_env.params import check_choice, check_int, check_number, check_numbers

__all__ = ["AlphaTable", "ALPHA_BASE_CASE", "alpha", "alpha_row", "limit_hs", "WorkableCurve",
           "operability", "campaign", "BEYOND", "THESIS_DAY_RATE_USD", "duration_h",
           "bound_root", "solve_bound_task", "summarize_controller", "BOUND_LABEL",
           "record_campaign", "check_earlier_controller", "check_earlier_provenance"]

THESIS_DAY_RATE_USD = 250_000.0      #: thesis, chapter 1: vessel days at up to $250,000
BEYOND = ("error", "unworkable", "nearest")
BOUND_LABEL = "bound"


@dataclass(frozen=True)
class AlphaTable:
    """``alpha[i][j]`` for planned operation periods up to ``t_pop_h[i]`` and a design
    (limiting) Hs of ``hs_m[j]``."""

    name: str
    t_pop_h: tuple
    hs_m: tuple
    alpha: tuple
    transcribed_elsewhere_t_pop_h: tuple = ()   # rows a third-party transcription agrees with


#: The base-case alpha-factor table for waves (no met-ocean monitoring, a regular forecast) of
#: DNV-OS-H101 (2011) Table 4-1, carried over into DNV-ST-N001 (2016) Sec. 2.6 (its table
#: numbering differs between editions): rows T_POP <= 12, 24, 36, 48, 72 h; columns design
#: (operational limit) Hs 1, 2, 4 and >= 6 m; linear interpolation between columns, as the
#: standard allows; below 1 m the 1 m value (our choice). **Not verified**: no copy of the
#: standard was reachable here. One third-party transcription in the public code index (the
#: test battery of an unnamed weather-window app, its numbers from its own rules file, not a
#: publication) has the rows T_POP <= 12 h (0.65, 0.76, 0.79, 0.80) and <= 24 h (0.63, 0.73,
#: 0.76, 0.78) over the same four columns, the last read as ">= 6 m": the same numbers as
#: here, but not an independent check (both may go back to the same recollection). Rows 36,
#: 48 and 72 h are transcribed from memory of the standard (an earlier version of this
#: table also carried an 8-m column that nothing supports; removed). A secondary description
#: (4insight's "Alpha factors explained") confirms the framework -- alpha applied to the
#: operational criterion, T_POP <= 72 h for a weather-restricted operation (DNV-ST-N001
#: 2.6.7.1, 2.6.10) -- but not these numbers. Check them against your edition before using a
#: result; later editions add tables for better forecast levels, with larger alpha.
ALPHA_BASE_CASE = AlphaTable(
    "DNV-ST-N001 (2016) Sec. 2.6 / DNV-OS-H101 (2011) Table 4-1, alpha-factor for waves, "
    "base case (rows <= 12 h and <= 24 h agree with a third-party transcription, 36-72 h from "
    "memory, not verified)",
    (12.0, 24.0, 36.0, 48.0, 72.0), (1.0, 2.0, 4.0, 6.0),
    ((0.65, 0.76, 0.79, 0.80),
     (0.63, 0.73, 0.76, 0.78),
     (0.62, 0.71, 0.73, 0.76),
     (0.60, 0.68, 0.71, 0.74),
     (0.55, 0.63, 0.68, 0.72)),
    transcribed_elsewhere_t_pop_h=(12.0, 24.0))


def duration_h(setup_h: float, lowering_m: float, winch_speed_m_min: float) -> float:
    """The operation's duration: set-up margins plus the lowering at a winch speed."""
    check_number("setup_h", setup_h, strict=False, finite=True)
    check_number("lowering_m", lowering_m, strict=False, finite=True)
    check_number("winch_speed_m_min", winch_speed_m_min, finite=True)
    return float(setup_h + lowering_m / winch_speed_m_min / 60.0)


def alpha_row(t_pop_h: float, table: AlphaTable = ALPHA_BASE_CASE) -> tuple:
    """The table's row for a planned operation period (the first with ``T_POP >= t_pop_h``);
    ``ValueError`` for a period <= 0 or beyond the table (weather-unrestricted operations
    need extreme-value criteria, not a forecast factor)."""
    check_number("duration_h (T_POP)", t_pop_h, finite=True)
    for t, row in zip(table.t_pop_h, table.alpha):
        if t_pop_h <= t:
            return row
    raise ValueError(f"duration_h (T_POP) {t_pop_h:g} h exceeds {table.t_pop_h[-1]:g} h: not a "
                     "weather-restricted operation (DNV-ST-N001), no alpha-factor applies")


def alpha(hs_limit, t_pop_h: float, table: AlphaTable = ALPHA_BASE_CASE) -> np.ndarray:
    """The forecast factor for operational Hs limits ``hs_limit`` (m) and a planned operation
    period ``t_pop_h`` (h): linear in Hs between the table's columns, clamped at its ends."""
    row = alpha_row(t_pop_h, table)
    return np.interp(np.asarray(hs_limit, float), table.hs_m, row)


def limit_hs(hs_workable, t_pop_h: float, table: AlphaTable = ALPHA_BASE_CASE) -> np.ndarray:
    """The forecast limit ``alpha * Hs_workable`` -- the one place alpha is applied."""
    h = np.asarray(hs_workable, float)
    return alpha(h, t_pop_h, table) * h


@dataclass(frozen=True)
class WorkableCurve:
    """A controller's workable Hs per Tp: the mean over ``n_seeds`` wave seeds and, where
    there are several, their standard deviation (from the root search's result)."""

    label: str
    tp_s: tuple
    hs_m: tuple
    hs_std: tuple = ()
    n_seeds: int = 1
    note: str = ""

    def __post_init__(self) -> None:
        tp = check_numbers("tp_s", self.tp_s, finite=True)
        if len(tp) < 1 or np.any(np.diff(tp) <= 0):
            raise ValueError(f"{self.label}: the workability curve's Tp must be increasing "
                             f"and unique; got {list(tp)}")
        hs = check_numbers("hs_m", self.hs_m, length=len(tp), strict=False, finite=True)
        std = check_numbers("hs_std", self.hs_std or (0.0,) * len(tp), length=len(tp),
                            strict=False, finite=True)
        check_int("n_seeds", self.n_seeds, low=1)
        object.__setattr__(self, "tp_s", tp)
        object.__setattr__(self, "hs_m", hs)
        object.__setattr__(self, "hs_std", std)

    @classmethod
    def from_workability(cls, result: dict, label: str | None = None) -> "WorkableCurve":
        """From one result of :func:`gyro_env.agents.studies.workability.solve_task`."""
        tk = result["task"]
        return cls(label or result["label"], tuple(tk["tps"]), tuple(result["hs_limit_mean"]),
                   tuple(result["hs_limit_std"]), int(tk["n_seeds"]))

    def ci(self, level: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
        """Student-t interval of the mean workable Hs over seeds (none with one seed)."""
        from scipy import stats
        h, s = np.array(self.hs_m), np.array(self.hs_std)
        if self.n_seeds < 2:
            return h, h
        half = stats.t.ppf(0.5 + level / 2, self.n_seeds - 1) * s / math.sqrt(self.n_seeds)
        return np.maximum(h - half, 0.0), h + half

    def at(self, tp, hs=None, beyond: str = "error") -> tuple[np.ndarray, np.ndarray]:
        """(workable Hs at periods ``tp``, mask of the periods outside the curve's range),
        linear in Tp inside; outside, by ``beyond`` (``error`` is the caller's to raise)."""
        check_choice("beyond", beyond, BEYOND)
        tp = np.asarray(tp, float)
        h = np.interp(tp, self.tp_s, self.hs_m if hs is None else hs)
        out = (tp < self.tp_s[0] - 1e-9) | (tp > self.tp_s[-1] + 1e-9)
        if beyond == "unworkable":
            h = np.where(out, 0.0, h)
        return h, out


def operability(scatter: Scatter, curve: WorkableCurve, t_pop_h: float, *,
                beyond: str = "error", hs=None, table: AlphaTable = ALPHA_BASE_CASE) -> dict:
    """The probability that a 3-hour sea state of ``scatter`` is workable for ``curve``
    (``hs``: another set of the curve's values, e.g. an end of its interval), the forecast
    limit per Tp column and the share of the site outside the curve's Tp range."""
    h, out = curve.at(scatter.tp_s, hs, beyond)
    outside = float(scatter.tp_marginal[out].sum())
    if beyond == "error" and outside > 0:
        raise ValueError(
            f"{curve.label}: {100 * outside:.3g} % of the site's sea states have Tp outside the "
            f"workability curve's range {curve.tp_s[0]:g}-{curve.tp_s[-1]:g} s; compute the "
            "curve over the site's periods or choose how to treat them (beyond='unworkable' "
            "or 'nearest')")
    lim = limit_hs(h, t_pop_h, table)
    share = scatter.workable_share(lim)
    return {"operability": float(np.sum(scatter.p * share)), "limit_hs_m": lim,
            "workable_hs_m": h, "outside_share": outside}


def _windows(series: SyntheticSeries, limit_by_tp, duration: float):
    """``(workable, window, k)``: each state workable (``Hs <= limit_by_tp[Tp column]``),
    each state opening a window (it and the next ``k - 1`` workable), and ``k``, the states
    an operation of ``duration`` hours occupies."""
    lim = np.asarray(limit_by_tp, float)
    ok = series.hs_m <= lim[series.tp_bin]
    k = max(1, math.ceil(duration / STATE_H - 1e-9))
    n = ok.size
    c = np.r_[0, np.cumsum(ok)]
    win = np.zeros(n, bool)
    if n >= k:
        win[:n - k + 1] = (c[k:] - c[:-k]) == k            # states i..i+k-1 all workable
    return ok, win, k


def campaign(series: SyntheticSeries, limit_by_tp, duration: float, piles: int, *,
             starts: int = 400, seed: int = 0,
             day_rate_usd: float = THESIS_DAY_RATE_USD, start_states=None,
             per_start: bool = False) -> dict:
    """Weather windows on a synthetic 3-hourly sequence: ``piles`` operations of ``duration``
    hours, one after the other. An operation starts at a sea-state boundary when the next
    ``k = ceil(duration / 3)`` states are all workable (``Hs <= limit_by_tp[Tp column]``:
    the forecast limit, alpha already applied) and occupies those ``k`` states; the next
    one can start when they are over. Transit and loading between piles are not modelled
    (add what is weather-restricted to ``duration``). Campaigns start at ``starts`` random
    times in the first half of the sequence.

    Returns the mean waiting time per pile (days: from when the vessel is ready to when
    its window opens), the mean campaign duration (days, from the start to the end of the
    last operation) and cost at ``day_rate_usd``, their 5-95 % range over start times, the
    share of states that are workable and that open a window, and ``unfinished``: how many
    campaigns did not finish within the sequence -- then their days are lower bounds, and
    ``campaign_days`` is ``None`` when all of them did not. ``start_states`` (state indices)
    replaces the random starts (a record: every start time); ``per_start`` adds each
    start's campaign days (NaN where it did not finish) as ``days_per_start`` and the states'
    masks (:func:`_windows`) as ``workable`` and ``windows``."""
    check_number("duration_h", duration, finite=True)
    check_int("piles", piles, low=1)
    check_int("starts", starts, low=1)
    check_number("day_rate_usd", day_rate_usd, strict=False, finite=True)
    ok, win, k = _windows(series, limit_by_tp, duration)
    n = ok.size
    idx = np.where(win, np.arange(n), n)
    nxt = np.r_[np.minimum.accumulate(idx[::-1])[::-1], n]  # first window at or after i
    if start_states is None:
        rng = np.random.default_rng(seed)
        t0 = rng.integers(0, max(1, n // 2), size=starts)
    else:
        t0 = np.asarray(start_states)
        if t0.ndim != 1 or t0.size == 0 or not np.issubdtype(t0.dtype, np.integer) \
                or t0.min() < 0 or t0.max() >= n:
            raise ValueError(f"start_states must be state indices in [0, {n}), at least one")
        t0 = t0.astype(np.int64)
        starts = t0.size
    t = t0.copy()
    waited = np.zeros(starts)
    end = t0.astype(float) * STATE_H
    done = np.ones(starts, bool)
    for _ in range(piles):
        j = nxt[np.minimum(t, n)]
        done &= j < n
        waited += np.where(done, j - t, 0) * STATE_H
        end = np.where(done, j * STATE_H + duration, n * STATE_H)
        t = np.minimum(j + k, n)
    days = (end - t0 * STATE_H) / 24.0
    out = {"operation_states": k, "starts": int(starts), "unfinished": int((~done).sum()),
           "window_share": float(win.mean()), "workable_share": float(ok.mean())}
    if per_start:
        out["days_per_start"] = np.where(done, days, np.nan)
        out["workable"], out["windows"] = ok, win
    if done.any():
        d = days[done]
        out.update(campaign_days=float(d.mean()),
                   campaign_days_p05_p95=[float(np.percentile(d, 5)), float(np.percentile(d, 95))],
                   waiting_days=float(waited[done].mean() / piles / 24.0),
                   cost_usd=float(d.mean() * day_rate_usd))
    else:
        out.update(campaign_days=None, campaign_days_p05_p95=None, waiting_days=None,
                   cost_usd=None, campaign_days_at_least=float(days.min()))
    return out


# ---------------------------------------------------------------- the bound's workable Hs

def _bound_excess(task, hs: float, tp: float, seed: int, env_kwargs: dict) -> float:
    from gyro_env.agents.studies.evaluation import Case, run_bound
    r = run_bound(Case(float(hs), float(tp), int(seed), task.submergence_m), task.duration_s,
                  env_kwargs)
    x = r["mpm_wire_deg"] / task.limit_deg
    if task.gripper_limit_kN is not None:
        x = max(x, r["mpm_gripper_kN"] / task.gripper_limit_kN)
    return float(x - 1.0)


def bound_root(task, tp: float, seed: int, start: float | None = None, *,
               f_tol: float = 0.005, max_evals: int = 8, excess=None) -> tuple[float, int, str]:
    """The clairvoyant bound's workable Hs for one (Tp, wave seed): ``(Hs, evaluations,
    flag)``, flag ``""``, ``"low"`` (not workable at the bracket's lower end) or ``"high"``
    (workable up to its upper end: the bracket's, or the steepest sea the env accepts).

    Each evaluation is one bound (a QP over the whole record and its re-simulation), so the
    search is sequential and sparing: from ``start`` (a controller's root, which the bound
    should reach at least), a proportional step ``Hs / (1 + excess)`` (the MPM is close to
    proportional to Hs), then regula falsi inside the bracket found, until the excess is
    within ``f_tol`` of the limit (0.5 %: 0.01 deg at 2 deg) or the bracket is narrower than
    ``task.tol_m``."""
    lo = float(task.hs_bracket[0])
    hi = float(min(task.hs_bracket[1], 0.999 * (2.0 * tp) ** 2 / 13.0))
    env_kwargs = {"spin_momentum_scale": task.spin_momentum_scale}
    if task.rate_limit is not None:
        env_kwargs["rate_limit"] = task.rate_limit
    f = excess or (lambda h: _bound_excess(task, h, tp, seed, env_kwargs))
    h = min(max(float(start) if start is not None and math.isfinite(start) else 1.0, lo), hi)
    neg, pos = [], []                          # (Hs, excess) with excess < 0 / >= 0
    for it in range(1, max_evals + 1):
        fh = f(h)
        (neg if fh < 0 else pos).append((h, fh))
        if abs(fh) <= f_tol:
            return h, it, ""
        a = max(neg) if neg else None          # the largest workable Hs tried
        b = min(pos) if pos else None          # the smallest unworkable Hs tried
        if a is not None and b is not None:
            if b[0] - a[0] <= task.tol_m:
                break
            h = a[0] - a[1] * (b[0] - a[0]) / (b[1] - a[1])
            h = min(max(h, a[0] + 0.05 * (b[0] - a[0])), b[0] - 0.05 * (b[0] - a[0]))
        elif b is not None:                    # unworkable so far: go down
            if b[0] <= lo * (1 + 1e-9):
                return lo, it, "low"
            h = max(lo, min(b[0] / (1.0 + b[1]), 0.97 * b[0]))
        else:                                  # workable so far: go up
            if a[0] >= hi * (1 - 1e-9):
                return hi, it, "high"
            h = min(hi, max(a[0] / (1.0 + a[1]), 1.03 * a[0]))
    a = max(neg) if neg else None
    b = min(pos) if pos else None
    if a is not None and b is not None:
        return a[0] - a[1] * (b[0] - a[0]) / (b[1] - a[1]), it, ""
    return (a or b)[0], it, "unresolved"          # no bracket within max_evals


def solve_bound_task(task, starts=None) -> dict:
    """The clairvoyant bound's workable Hs per (Tp, seed) of a
    :class:`~gyro_env.agents.studies.workability.WorkabilityTask` (its controller is ignored; the
    CMG's size and limits, the seeds, the duration and the response limit are the task's),
    in :func:`gyro_env.agents.studies.workability.solve_task`'s result format. ``starts[i][k]``:
    where to start the search at Tp ``i``, seed ``k`` (a controller's roots)."""
    from gyro_env.agents.studies.workability import _task_dict
    per = np.zeros((len(task.tps), task.n_seeds))
    low = np.zeros_like(per, bool)
    high = np.zeros_like(per, bool)
    evals = unresolved = 0
    for i, tp in enumerate(task.tps):
        for k in range(task.n_seeds):
            s0 = None if starts is None else float(starts[i][k])
            h, n, flag = bound_root(task, tp, task.seed_base + k, s0)
            per[i, k], low[i, k], high[i, k] = h, flag == "low", flag == "high"
            evals += n
            unresolved += flag == "unresolved"
    return {"task": _task_dict(task), "label": BOUND_LABEL, "hs_limit_per_seed": per.tolist(),
            "hs_limit_mean": per.mean(axis=1).tolist(),
            "hs_limit_std": per.std(axis=1, ddof=1).tolist() if task.n_seeds > 1
            else [0.0] * len(task.tps),
            "censored_low": low.any(axis=1).tolist(), "censored_high": high.any(axis=1).tolist(),
            "evaluations": evals, "unresolved": unresolved}


# ---------------------------------------------------------------- one controller's figures

def summarize_controller(scatter: Scatter, curve: WorkableCurve, t_pop_h: float,
                         series: dict, piles: int, *, beyond: str = "unworkable",
                         day_rate_usd: float = THESIS_DAY_RATE_USD, starts: int = 400,
                         persistence_h: float | None = None, level: float = 0.95,
                         table: AlphaTable = ALPHA_BASE_CASE, record=None) -> dict:
    """Operability, its interval from the workable Hs's over seeds, and the campaign (at the
    mean curve and at the interval's ends) on ``series`` (``{persistence_h: SyntheticSeries}``;
    ``persistence_h`` names the main one, the others give the sensitivity); with ``record``
    (a :class:`gyro_env.sea.records.SeaRecord`) also the campaign on the record, every start
    time, by month (:func:`record_campaign`)."""
    main = operability(scatter, curve, t_pop_h, beyond=beyond, table=table)
    lo_h, hi_h = curve.ci(level)
    lo = operability(scatter, curve, t_pop_h, beyond=beyond, hs=lo_h, table=table)
    hi = operability(scatter, curve, t_pop_h, beyond=beyond, hs=hi_h, table=table)
    key = persistence_h if persistence_h is not None else next(iter(series))
    camp = campaign(series[key], main["limit_hs_m"], t_pop_h, piles, starts=starts,
                    day_rate_usd=day_rate_usd)
    c_lo = campaign(series[key], hi["limit_hs_m"], t_pop_h, piles, starts=starts,
                    day_rate_usd=day_rate_usd)
    c_hi = campaign(series[key], lo["limit_hs_m"], t_pop_h, piles, starts=starts,
                    day_rate_usd=day_rate_usd)
    tps = [f"{t:g}" for t in curve.tp_s]
    alpha_at = alpha(np.asarray(curve.hs_m), t_pop_h, table)
    out = {"label": curve.label, "n_seeds": curve.n_seeds,
           "tp_s": [float(t) for t in curve.tp_s],
           "workable_hs_m": dict(zip(tps, map(float, curve.hs_m))),
           "workable_hs_std_m": dict(zip(tps, map(float, curve.hs_std))),
           "workable_hs_ci_m": {t: [float(a), float(b)] for t, a, b in zip(tps, lo_h, hi_h)},
           "alpha_at_tp": dict(zip(tps, map(float, alpha_at))),
           "forecast_limit_hs_m": dict(zip(tps, map(float, alpha_at * np.asarray(curve.hs_m)))),
           "operability": main["operability"],
           "operability_ci": [lo["operability"], hi["operability"]],
           "outside_share": main["outside_share"],
           "waiting_days": camp["waiting_days"], "campaign_days": camp["campaign_days"],
           "campaign_days_ci": [c_lo["campaign_days"], c_hi["campaign_days"]],
           "campaign_days_p05_p95": camp["campaign_days_p05_p95"],
           "cost_usd": camp["cost_usd"], "unfinished": camp["unfinished"],
           "window_share": camp["window_share"], "operation_states": camp["operation_states"],
           "persistence": {f"{p:g}": campaign(s, main["limit_hs_m"], t_pop_h, piles,
                                              starts=starts, day_rate_usd=day_rate_usd)
                           ["campaign_days"] for p, s in series.items()}}
    if camp["campaign_days"] is None:
        out["campaign_days_at_least"] = camp["campaign_days_at_least"]
    if record is not None:
        out["record"] = record_campaign(record, scatter, main["limit_hs_m"], t_pop_h, piles,
                                        day_rate_usd=day_rate_usd)
    return out


def record_campaign(record, scatter: Scatter, limit_by_tp, duration: float, piles: int, *,
                    day_rate_usd: float = THESIS_DAY_RATE_USD) -> dict:
    """Weather windows and campaigns on a sea-state record (:mod:`gyro_env.sea.records`) rather
    than a synthetic series: the campaign (:func:`campaign`) started at *every* state of the
    record's first half, so that the distribution over start dates is the record's own; with
    per calendar month the share of workable states and of window openings, and per start
    month the mean campaign days (the seasons). ``limit_by_tp`` as for :func:`campaign`."""
    from gyro_env.sea.records import record_series
    series = record_series(record, scatter)
    n = series.hs_m.size
    starts = np.arange(max(1, n // 2))
    out = campaign(series, limit_by_tp, duration, piles, start_states=starts,
                   day_rate_usd=day_rate_usd, per_start=True)
    ok, win = out.pop("workable"), out.pop("windows")
    month = record.month
    days = out.pop("days_per_start")
    smonth = month[starts]
    out["by_month"] = {
        "workable_share": [float(ok[month == m].mean()) if np.any(month == m) else None
                           for m in range(1, 13)],
        "window_share": [float(win[month == m].mean()) if np.any(month == m) else None
                         for m in range(1, 13)],
        "campaign_days_by_start_month": [
            float(np.nanmean(days[smonth == m])) if np.any(np.isfinite(days[smonth == m]))
            else None for m in range(1, 13)]}
    out["record"] = record.describe()
    return out


# ------------------------------------------- an earlier run's results (--from-results)

def check_earlier_controller(path, name: str, c) -> None:
    """The fields of one controller of an earlier results.json that this run reuses, each
    checked for its kind and range (``InputFileError`` naming the file and the field): a
    value of the wrong type would otherwise fail deep in the report."""
    import math as _m

    from gyro_env._util.files import InputFileError, show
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


def check_earlier_provenance(path, doc) -> None:
    """The earlier run's command lines and chain of re-weightings: text and lists of the
    kinds the report shows (``InputFileError`` naming the field)."""
    from gyro_env._util.files import InputFileError, show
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
