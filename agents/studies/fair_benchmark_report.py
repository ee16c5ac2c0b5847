"""The fair benchmark's report: ``report.md`` (:func:`report`: the tables with intervals, the
preview section, the targets), its figures (:func:`plots`, :func:`preview_figure`), written by
``monopile-cmg fair-benchmark`` from the raw results and their summary
(:mod:`gyro_env.agents.studies.fair_benchmark`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gyro_env.envs.registration import env_id_for


def _fmt(x, nd=3):
    return "–" if x is None or not np.isfinite(x) else f"{x:.{nd}f}"


def _ci(v, ci, nd=3):
    return f"{v:.{nd}f} [{ci[0]:.{nd}f}, {ci[1]:.{nd}f}]"


def report(raw: dict, summ: dict, elapsed_s: float, sources: list | None = None) -> str:
    from gyro_env._util.files import md_code
    lines = ["# The fair benchmark", "",
             "Every controller on the same held-out wave trains (seeds never drawn in training "
             "or validation), the physical CMG (0.3 rad/s, +-60 deg), in the environment "
             "each task names (`MonopileCMG-v1`: gravity at the steel's centre of gravity). "
             "*ratio*: MPM crane-wire angle over the scheduled PD's "
             "(the strongest classical controller without a wave sensor), mean over cases "
             "(*worst*: the largest); *score*: 0 = locked CMG, 1 = clairvoyant bound. "
             "Learned configurations: interquartile mean over (training seed, case) with a 95 % "
             "stratified-bootstrap interval. The first 40 s of each run are left out.", ""]
    for name, t in summ.items():
        rt = raw["tasks"][name]
        seeds = sorted({c["seed"] for c in rt["cases"]})
        lines += [f"## {t['title']}", "",
                  f"`{rt.get('env_id', env_id_for(rt['env_kwargs'].get('gravity_lever')))}`, "
                  f"{t['n_cases']} cases ({len(seeds)} wave seeds per sea state), "
                  f"{rt['duration_s']:g} s each."
                  + (f" Agents left out (trained for another CMG or physics): "
                     f"{', '.join(rt['agents_skipped'])}." if rt.get("agents_skipped") else ""),
                  "",
                  "| controller | MPM wire (deg) | ratio | worst | score | gripper ratio |",
                  "|---|---|---|---|---|---|"]
        for lab, r in t["controllers"].items():
            lines.append(f"| {lab} | {r['mpm_wire_deg']:.3f} | {r['ratio']:.3f} | "
                         f"{r['worst_ratio']:.3f} | {_fmt(r.get('score', np.nan))} | "
                         f"{_fmt(r['gripper_ratio'])} |")
        for cfg, e in t["learned"].items():
            sc = _ci(e["score_iqm"], e["score_ci"]) if "score_iqm" in e else "–"
            lines.append(f"| **{cfg}** ({e['n_seeds']} seed{'s' * (e['n_seeds'] > 1)}) | – | "
                         f"{_ci(e['ratio_iqm'], e['ratio_ci'])} | {e['worst_ratio']:.3f} | "
                         f"{sc} | {e['gripper_ratio_mean']:.3f} |")
        lines.append("")
    th = summ.get("thesis")
    if th:
        lines += information_section(th)
    curves = preview_section(summ)
    if curves:
        lines += curves + ["![value of preview](value_of_preview.png)", ""]
    if th:
        lines += compute_section(th)
    lines += ["## Targets", ""] + targets(summ) + [""]
    if sources:
        mg = raw.get("merge", {})
        lines += ["## Merged from", "",
                  "This report joins the runs below (`fair-benchmark --merge`); the first "
                  "run's row is kept where two have one. Rows two runs share were compared "
                  f"case by case: {mg.get('compared_rows', 0)} rows, largest relative "
                  f"difference {mg.get('max_rel_diff', 0.0):.1e}.", ""]
        for src in sources:
            cmd = src.get("command")
            cmd = " ".join(cmd) if isinstance(cmd, list) else (cmd or "?")
            t = src.get("elapsed_s")
            lines.append(f"- {md_code(src['file'])}: {md_code('monopile-cmg fair-benchmark ' + cmd)}"
                         + ("" if t is None else f" ({t / 60:.0f} min)"))
        lines.append("")
    lines += ["![performance profiles](profile.png)", "", "![tasks](tasks.png)", "",
              "*Run time: " + ("not recorded for every merged run*" if elapsed_s is None
                               else f"{elapsed_s / 60:.1f} min on the machine"
                               + (" (the merged runs' sum)*" if sources else "*"))]
    return "\n".join(lines) + "\n"


def information_section(th: dict) -> list[str]:
    """The thesis sweep's information x method table: each method's ratio to the scheduled
    PD without a wave sensor and with the exact and the radar's preview."""
    from gyro_env.agents.studies.fair_benchmark import AGENT_PREVIEW_S, REFERENCE, mpc_label
    lines = ["## Information x method (thesis sweep)", "",
              "Ratio to the scheduled PD (score in brackets). PD and LQR have no use for "
              "a wave sensor; a learned entry is a configuration's IQM over its training "
              "seeds and cases with its 95 % interval.", ""]
    c, lr = th["controllers"], th["learned"]

    def learned(algo, sensor):
        """RL from scratch by ``algo``, or (``algo="teacher"``) a student of the MPC;
        ``sensor`` None (blind) or the sensor kind, at the shipped preview."""
        return [k for k, e in lr.items()
                if (bool(e.get("teacher")) if algo == "teacher"
                    else e.get("algo") == algo and not e.get("teacher"))
                and _sensor(e) == sensor
                and (not sensor or tuple(e.get("preview_s") or ()) == AGENT_PREVIEW_S)]

    def cell(lab):
        if isinstance(lab, tuple):
            found = learned(*lab)
            if not found:
                return "not run"
            parts = []
            for k in found:
                e = lr[k]
                s = f"; score {e['score_iqm']:.2f}" if "score_iqm" in e else ""
                n = e["n_seeds"]
                parts.append(f"{e['ratio_iqm']:.3f} [{e['ratio_ci'][0]:.3f}, "
                             f"{e['ratio_ci'][1]:.3f}]{s} ({k}, {n} seed{'s' * (n > 1)})")
            return "<br>".join(parts)
        if lab in c:
            return f"{c[lab]['ratio']:.3f} (score {_fmt(c[lab].get('score', np.nan), 2)})"
        return "not run"
    methods = ("scheduled PD", "LQR", "MPC", "PPO", "SAC", "recurrent PPO",
               "student of the MPC (DAgger)")
    algos = ("ppo", "sac", "recurrentppo", "teacher")
    blind = (REFERENCE, "LQR", "MPC (no sensor)") + tuple((a, None) for a in algos)
    lines += ["| information | " + " | ".join(methods) + " |",
              "|---|" + "---|" * len(methods),
              "| no wave sensor | " + " | ".join(cell(x) for x in blind) + " |"]
    tau = AGENT_PREVIEW_S[-1]
    for sensor, what in (("perfect", "exact"), ("radar", "radar's")):
        row = (None, None, mpc_label(tau, sensor)) + tuple((a, sensor) for a in algos)
        if sensor == "perfect" or any(isinstance(x, str) and x in c for x in row) \
                or any(learned(a, sensor) for a in algos):
            lines.append(f"| {what} preview {tau:g} s | "
                         + " | ".join("–" if x is None else cell(x) for x in row) + " |")
    lines.append("")
    return lines


def compute_section(th: dict) -> list[str]:
    """The MPC's compute per programme on the thesis sweep (the first programme, which also
    compiles the solver, in its own column)."""
    lines = []
    c = th["controllers"]
    comp = {lab: r["compute"] for lab, r in c.items() if "compute" in r}
    if comp:
        lines += ["MPC compute per programme (one every "
                  f"{next(iter(comp.values()))['replan_s']:g} s), mean / max over the "
                  "run after its first programme, and how much faster than real time "
                  "that is on one core (wall time: it includes any time the host gave to "
                  "other work); the first programme of a process also compiles the "
                  "solver (once; its own column):", "",
                  "| MPC | ms (mean) | ms (max) | x real time | first programme (ms, "
                  "with compilation) |", "|---|---|---|---|---|"]
        for lab, x in comp.items():
            first = x.get("first_solve_ms")
            lines.append(f"| {lab} | {x['solve_ms_mean']:.1f} | {x['solve_ms_max']:.0f} | "
                         f"{x['replan_s'] * 1e3 / x['solve_ms_mean']:.0f} | "
                         + ("–" if first is None else f"{first:.0f}") + " |")
        lines.append("")
    return lines


def _sensor(e: dict) -> str | None:
    """A learned configuration's wave sensor: None, "perfect", "radar" or "buoy" (results
    from before the sensors say only whether it had one: the exact preview)."""
    if "sensor" in e:
        return e["sensor"]
    return "perfect" if e.get("wave_sensor") else None


def _tau(e: dict) -> float:
    return float(max(e.get("preview_s") or [0.0]))


def _mpc_at(c: dict, tau: float, sensor: str | None):
    """The MPC row with ``sensor``'s preview of ``tau`` s (a predicted 0 s preview is the
    exact one), or None."""
    from gyro_env.agents.studies.fair_benchmark import mpc_label
    if sensor is None:
        return c.get("MPC (no sensor)")
    return c.get(mpc_label(tau, "perfect" if tau == 0 else sensor))


def preview_section(summ: dict) -> list[str]:
    """The value-of-preview tables: per curve task, the MPC with the exact, the radar's and
    the buoys' preview and the learned configurations at their previews."""
    from gyro_env.agents.studies.fair_benchmark import AGENT_PREVIEW_S, CURVE_TASKS, PREVIEW_CURVE_S
    if not any(n in summ for n in CURVE_TASKS):
        return []
    out = ["## The value of preview: exact and predicted", "",
           "Ratio to the scheduled PD (score in brackets) of the preview MPC along the curves: "
           "with the exact preview (the synthesized sea ahead), with the radar's and with the "
           "buoys' predicted preview (`gyro_env.sea.prediction`: the default sensors, the "
           "MPC's forecast conditioned on the predictions and their stated errors). A "
           "predicted 0 s preview is the exact one (the elevation now and its rate come from "
           "a gauge at the pile whatever the sensor); beyond 16 s the preview is sampled every "
           "2 s. Students: the MPC's DAgger students (a teacher reading the same sensor), "
           "IQM ratio over (training seed, case) with its 95 % interval and the number of "
           "training seeds.", ""]
    for name in CURVE_TASKS:
        t = summ.get(name)
        if not t:
            continue
        c, lr = t["controllers"], t["learned"]
        taus = [x for x in PREVIEW_CURVE_S
                if any(_mpc_at(c, x, k) is not None for k in ("perfect", "radar", "buoy"))
                or any(_tau(e) == x for e in lr.values() if _sensor(e))]
        if not taus:
            continue

        def cell(row, score=True):
            if row is None:
                return "–"
            sc = f" ({_fmt(row.get('score', np.nan), 2)})" if score else ""
            return f"{row['ratio']:.3f}{sc}"

        def learned_at(tau, sensor):
            parts = [f"{e['ratio_iqm']:.3f} [{e['ratio_ci'][0]:.3f}, {e['ratio_ci'][1]:.3f}] "
                     f"({k}, {e['n_seeds']})" for k, e in lr.items()
                     if _sensor(e) == sensor and _tau(e) == tau and e.get("teacher")]
            return "<br>".join(parts) or "–"
        out += [f"### {t['title']}", "",
                "| preview (s) | MPC, exact | MPC, radar | MPC, buoys | students, exact | "
                "students, radar | students, buoys |", "|---|---|---|---|---|---|---|"]
        if "MPC (no sensor)" in c:
            out.append(f"| no sensor | {cell(c['MPC (no sensor)'])} | | | | | |")
        for x in taus:
            rad = _mpc_at(c, x, "radar")
            buoy = _mpc_at(c, x, "buoy") if x else None
            out.append(f"| {x:g} | {cell(_mpc_at(c, x, 'perfect'))} | "
                       f"{cell(rad) if x else '= exact'} | {cell(buoy)} | "
                       f"{learned_at(x, 'perfect')} | {learned_at(x, 'radar')} | "
                       f"{learned_at(x, 'buoy')} |")
        if "bound" in c:
            out.append(f"| clairvoyant bound | {c['bound']['ratio']:.3f} (1) | | | | | |")
        out.append("")
        other = [(k, e) for k, e in lr.items() if _sensor(e) and not e.get("teacher")
                 and _tau(e) != AGENT_PREVIEW_S[-1]]
        if other:
            out += ["Other learned configurations with a sensor (IQM ratio, 95 % interval; "
                    "against the MPC with the same sensor and preview):", "",
                    "| configuration | sensor | preview (s) | ratio | MPC |", "|---|---|---|---|---|"]
            for k, e in other:
                m = _mpc_at(c, _tau(e), _sensor(e))
                out.append(f"| {k} | {_sensor(e)} | {_tau(e):g} | "
                           f"{_ci(e['ratio_iqm'], e['ratio_ci'])} | "
                           f"{'–' if m is None else format(m['ratio'], '.3f')} |")
            out.append("")
    return out


def targets(summ: dict) -> list[str]:
    """The targets, checked for every learned configuration with a wave sensor: at the
    shipped preview, against the MPC with the same sensor and preview, the PD, the gripper
    limit and on every case of every task; at every preview, within 1 % of the MPC with the
    same sensor and preview; and the best configuration with a realistic sensor (the MPC's
    or a learned one) against 0.90 x the scheduled PD on the thesis sweep."""
    from gyro_env.agents.studies.fair_benchmark import AGENT_PREVIEW_S, mpc_label
    out = []
    th = summ.get("thesis")
    lr = (th or {}).get("learned", {})
    c = (th or {}).get("controllers", {})
    real = [(r["ratio"], lab) for lab, r in c.items()
            if lab.startswith(("MPC (radar", "MPC (buoy"))]
    real += [(e["ratio_iqm"], k) for k, e in lr.items() if _sensor(e) in ("radar", "buoy")]
    if real:
        best = min(real)
        out.append(f"- the best configuration with a realistic sensor at most 0.90x the "
                   f"scheduled PD on the thesis sweep: {best[1]} {best[0]:.3f} -> "
                   f"{'met' if best[0] <= 0.90 else 'missed'}")
    cfgs = [k for k, e in lr.items() if _sensor(e)]
    if not cfgs:
        return out + ["(no learned configuration with a wave sensor in this run)"]
    pd_case = np.array(c["PD (15 m)"]["per_case_ratio"])   # both ratios: to the scheduled PD
    longest = max((_tau(lr[k]), k) for k in cfgs if _sensor(lr[k]) == "perfect") \
        if any(_sensor(lr[k]) == "perfect" for k in cfgs) else (None, None)
    for cfg in cfgs:
        e = lr[cfg]
        tau, sensor = _tau(e), _sensor(e)
        mpc = _mpc_at(c, tau, sensor)
        what = f"{sensor}, preview {tau:g} s"
        shipped = tuple(e.get("preview_s") or ()) == AGENT_PREVIEW_S
        if mpc is None:
            out.append(f"- {cfg} ({what}): no MPC row with that sensor and preview in this "
                       "run (merge one: fair-benchmark --merge)")
        elif not shipped:
            ok = e["ratio_iqm"] <= 1.01 * mpc["ratio"]
            out.append(f"- {cfg} ({what}) within 1 % of the MPC with the same sensor and "
                       f"preview: {e['ratio_iqm']:.3f} against {mpc['ratio']:.3f} -> "
                       f"{'met' if ok else 'missed'}")
        if cfg == longest[1] and "bound" in c:
            ok = e["ratio_iqm"] <= 1.05 * c["bound"]["ratio"]
            out.append(f"- {cfg}, the longest exact preview ({tau:g} s), within 5 % of the "
                       f"clairvoyant bound: {e['ratio_iqm']:.3f} against "
                       f"{c['bound']['ratio']:.3f} -> {'met' if ok else 'missed'}")
        if not shipped:
            continue
        ratio_pd = float(np.mean([np.mean(np.array(r["per_case_ratio"]) / pd_case)
                                  for r in e["seeds"].values()]))
        if mpc is not None:
            out.append(f"- {cfg} ({what}) at or below the MPC with the same sensor and "
                       f"preview: IQM ratio {e['ratio_iqm']:.3f} against the MPC's "
                       f"{mpc['ratio']:.3f} -> "
                       f"{'met' if e['ratio_iqm'] <= mpc['ratio'] else 'missed'}")
        out.append(f"- {cfg} at most 0.93x the PD: {ratio_pd:.3f} (mean over seeds, vs the "
                   f"15 m PD) -> {'met' if ratio_pd <= 0.93 else 'missed'}")
        out.append(f"- {cfg} gripper force no more than 2 % above the PD's: "
                   f"{e['gripper_ratio_mean']:.3f} -> "
                   f"{'met' if e['gripper_ratio_mean'] <= 1.02 else 'missed'}")
        worst = max((t["learned"][cfg]["worst_ratio"], name)
                    for name, t in summ.items() if cfg in t["learned"])
        out.append(f"- {cfg} on no case of any task worse than the scheduled PD: worst ratio "
                   f"{worst[0]:.3f} ({worst[1]}) -> {'met' if worst[0] <= 1.0 else 'missed'}")
    x3 = summ.get("cmg3x")                  # the 3x CMG: the 4 s target against its MPC
    if x3 and "MPC (preview 4 s)" in x3["controllers"]:
        m = x3["controllers"][mpc_label(4)]["ratio"]
        for cfg, e in x3["learned"].items():
            if _sensor(e) == "perfect" and tuple(e.get("preview_s") or ()) == AGENT_PREVIEW_S:
                out.append(f"- {cfg} (3x CMG, preview 4 s) vs the MPC with the same preview: "
                           f"{e['ratio_iqm']:.3f} against {m:.3f} -> "
                           f"{'met' if e['ratio_iqm'] <= m else 'missed'}")
    return out


def preview_figure(summ: dict, path: Path, plt) -> None:
    """The value-of-preview curves, one panel per curve task: the MPC with the exact, the
    radar's and the buoys' preview, its DAgger students at their previews (filled: a
    predicted preview, open: the exact one), the blind MPC, the PD (1) and the bound."""
    from gyro_env.agents.studies.fair_benchmark import CURVE_TASKS, PREVIEW_CURVE_S
    names = [n for n in CURVE_TASKS if n in summ]
    if not names:
        return
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names) + 2.4, 3.9),
                             sharey=False, squeeze=False)
    style = {"perfect": ("C0", "o", "MPC, exact preview"),
             "radar": ("C1", "s", "MPC, radar's predicted preview"),
             "buoy": ("C2", "^", "MPC, buoys' predicted preview")}
    for ax, name in zip(axes[0], names):
        t = summ[name]
        c, lr = t["controllers"], t["learned"]
        for sensor, (col, mk, lab) in style.items():
            pts = [(x, _mpc_at(c, x, sensor)) for x in PREVIEW_CURVE_S
                   if sensor == "perfect" or x > 0]
            pts = [(x, r["ratio"]) for x, r in pts if r is not None]
            if sensor != "perfect" and pts and _mpc_at(c, 0, "perfect") is not None:
                pts = [(0, _mpc_at(c, 0, "perfect")["ratio"])] + pts
            if pts:
                ax.plot(*zip(*pts), mk + ("-" if len(pts) > 2 else ""), color=col, lw=1.4,
                        ms=5, label=lab)
        students = [(k, e) for k, e in lr.items() if _sensor(e) and e.get("teacher")]
        for j, (cfg, e) in enumerate(students):
            sensor = _sensor(e)
            col = style[sensor][0]
            ax.errorbar([_tau(e) * (1.0 + 0.04 * (j % 3 - 1))], [e["ratio_iqm"]],
                        yerr=[[e["ratio_iqm"] - e["ratio_ci"][0]],
                              [e["ratio_ci"][1] - e["ratio_iqm"]]],
                        fmt="DPXh*"[j % 5], ms=6, color=col,
                        mfc=col if sensor != "perfect" else "white", capsize=3,
                        label=f"student {cfg} ({e['n_seeds']} seed{'s' * (e['n_seeds'] > 1)})")
        if "MPC (no sensor)" in c:
            ax.axhline(c["MPC (no sensor)"]["ratio"], color="grey", ls=":", lw=1,
                       label="MPC without a sensor")
        if "bound" in c:
            ax.axhline(c["bound"]["ratio"], color="k", ls="--", lw=1, label="clairvoyant bound")
        ax.axhline(1.0, color="grey", lw=0.8)
        ax.set_xscale("symlog", linthresh=4.0, linscale=0.6)
        ax.set_xticks([0, 1, 2, 4, 8, 16, 30, 60], ["0", "1", "2", "4", "8", "16", "30", "60"])
        ax.set_xlabel("wave preview (s)")
        ax.set_title(t["title"], fontsize=8)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("MPM wire angle / scheduled PD's")
    handles, labels = [], []
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, fontsize=7, loc="center right")
    fig.suptitle("What seeing the waves ahead is worth: the exact preview and a radar's "
                 "prediction", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1 - 2.4 / (4.2 * len(names) + 2.4), 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plots(raw: dict, summ: dict, out: Path) -> None:
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the benchmark's plots")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from gyro_env.agents.studies.scores import performance_profile
    preview_figure(summ, out / "value_of_preview.png", plt)
    th = summ.get("thesis")
    if th:
        c = th["controllers"]
        # performance profiles of the normalized score on the thesis task
        thr = np.linspace(-0.5, 1.0, 151)
        fig, ax = plt.subplots(figsize=(6, 3.8))
        for lab in ("PD scheduled", "LQR", "MPC (no sensor)", "MPC (preview 4 s)"):
            if lab in c and "per_case_score" in c[lab]:
                ax.plot(thr, performance_profile(c[lab]["per_case_score"], thr), lw=1.2,
                        label=lab)
        for cfg, e in th["learned"].items():
            if "score_matrix" in e:
                ax.plot(thr, performance_profile(e["score_matrix"], thr), lw=2,
                        label=f"{cfg} ({e['n_seeds']} seeds)")
        ax.set_xlabel("normalized score tau (0 locked, 1 bound)")
        ax.set_ylabel("fraction of (seed, case) with score > tau")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / "profile.png", dpi=120)
        plt.close(fig)
    # ratio per task and controller
    names = list(summ)
    labels = []
    for t in summ.values():
        for lab in list(t["controllers"]) + list(t["learned"]):
            # the lineup, not the preview curve's other points, and not locked (off scale)
            keep = lab != "locked" and (not lab.startswith(("MPC (preview", "MPC (radar",
                                                            "MPC (buoy"))
                                        or lab == "MPC (preview 4 s)")
            if keep and lab not in labels:
                labels.append(lab)
    fig, ax = plt.subplots(figsize=(max(6, 1.3 * len(names) + 2), 3.8))
    w = 0.8 / max(1, len(labels))
    for j, lab in enumerate(labels):
        vals = []
        for t in summ.values():
            if lab in t["controllers"]:
                vals.append(t["controllers"][lab]["ratio"])
            elif lab in t["learned"]:
                vals.append(t["learned"][lab]["ratio_iqm"])
            else:
                vals.append(np.nan)
        ax.bar(np.arange(len(names)) + (j - len(labels) / 2 + 0.5) * w, vals, w, label=lab)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(np.arange(len(names)), names)
    ax.set_ylabel("MPM wire angle / scheduled PD's")
    ax.set_ylim(0.5, 1.3)
    ax.legend(fontsize=6, ncol=3)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(out / "tasks.png", dpi=120)
    plt.close(fig)
