"""The operability study's report (``report.md``) and figures (``scatter.png``,
``sizing.png``, ``seasons.png``): written from the results document that
``monopile-cmg operability`` builds (:mod:`gyro_env.scripts.operability`), so that the
command only parses, computes and writes."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

__all__ = ["plots", "report", "row_t"]


def plots(doc, scatter, out: Path) -> list[str]:
    try:
        from gyro_env._util.optional import require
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


def _header(doc, args) -> list[str]:
    """The command, the provenance of reused results, the site and the method."""
    from gyro_env._util.files import md_code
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
         f"{row_t(al['t_pop_h']):g} h: alpha = "
         + ", ".join(f"{a:.2f} at {h:g} m" for h, a in zip(al["hs_columns_m"], al["row"]))
         + " (linear between). **Applied once**: a sea state is workable when Hs <= "
         "alpha(Hs_w) x Hs_w(Tp). No copy of the standard was reachable here: the rows "
         "T_POP <= 12 h and <= 24 h agree with one third-party transcription (not a "
         "publication), the longer rows are transcribed from memory "
         "(gyro_env.agents.studies.operability): check them against your edition.", "",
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
         "gyro_env.sea.climate); campaigns from "
         f"{args.starts} random start times. Intervals: the workable Hs's 95 % interval over "
         "seeds carried through.", ""]
    return L


def report(doc, args, plots) -> str:
    """``report.md`` from the results document ``doc``, the command's settings ``args`` and
    the figures ``plots`` made."""
    cs = doc["controllers"]
    L = _header(doc, args)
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
    from gyro_env.agents.studies.workability import censored_cell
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
    L += _power_section(doc)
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


def _power_section(doc) -> list[str]:
    """The gimbal drive's power and the spin motor's sizes."""
    cs = doc["controllers"]
    L = []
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
    return L


def _record_section(doc, plots) -> list[str]:
    """The campaigns on the sea-state record beside the synthetic series'."""
    rd = doc.get("record")
    if not rd:
        return []
    from gyro_env._util.files import md_text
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
    hd = rd.get("headings")
    if hd:
        w, f = hd["weathervane"], hd["fixed"]
        L += [f"The record's waves against a vessel's bow (the 3-D and floating studies' "
              f"headings): weathervaning as a DP vessel does (bow into the last 6 h's mean "
              f"direction) {100 * w['within_15_deg']:.0f} % of the states within 15 deg of "
              f"head seas, {100 * w['within_30_deg']:.0f} % within 30 and "
              f"{100 * w['within_45_deg']:.0f} % within 45; on a fixed heading (the record's "
              f"mean direction, {hd['fixed_heading_deg']:.0f} deg) "
              f"{100 * f['within_15_deg']:.0f} %, {100 * f['within_30_deg']:.0f} % and "
              f"{100 * f['within_45_deg']:.0f} %.", ""]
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
    seasons = ("the site's table is an all-year climate (the seasons are the record's, in "
               "its section)" if doc.get("record") else
               "the site is an all-year climate: no seasons (a summer campaign does better; "
               "--record gives them)")
    L.append(f"- {seasons[0].upper() + seasons[1:]}; no wind, current or vessel-motion "
             "limits; transit, loading and other work between piles are not counted.")
    note = ("- The forecast factor's table is not verified against the standard (see above "
            "and gyro_env.agents.studies.operability)")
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


def row_t(t_pop: float) -> float:
    from gyro_env.agents.studies.operability import ALPHA_BASE_CASE
    return next(t for t in ALPHA_BASE_CASE.t_pop_h if t_pop <= t)


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:,.0f}" if v >= 100 else f"{v:.1f}"
