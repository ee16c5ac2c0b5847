#!/usr/bin/env python
"""Does one CMG disturb the other axes, and what does a second ring buy? The 3-D study.

Every CMG configuration of :mod:`gyro_env.physics.model3d`, each ring under its own thesis PD
(:func:`gyro_env.control.linear.ring_pd_gains`), on the same waves: Hs 2 m, Tp 6.5 s, 15 m,
mean headings 0 / 30 / 60 deg from the gripper's axis, long-crested and cos-2s spread
(s = 8, s = 2), ``--seeds`` held-out wave seeds (10) of ``--duration`` s (600). Reported per
configuration and sea: the MPM of the wire's angle from vertical, of its cross-plane part,
of the pile's yaw and of the gripper force, each the mean over the seeds with its 95 %
confidence interval. Pairs come twice: with the single ring's total mass (each
ring half as thick) and with two full rings. Then the yaw restraint's sensitivity (the
gripper's torsional stiffness, 1e6-1e10 N m/rad) for the single ring, and the workable Hs
per Tp (MPM wire angle at 2 deg; a root per seed, the 2-D workability's search) in an
oblique spread sea for locked, the single ring and the best pair, with its interval. Every
run is a whole run of the engine's 3-D model (:func:`gyro_env.runs.simulation3d.run3d_batch`),
in batches in parallel over the runs.

    monopile-cmg study3d                   # writes results/study3d (report.md, JSON, PNGs)
"""

from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gyro_env import cli

WIRE_LIMIT_DEG = 2.0


@dataclass(frozen=True)
class Config:
    label: str
    configuration: str
    ring_scale: float = 1.0
    mode: str = "active"


CONFIGS = (Config("locked", "single", 1.0, "locked"),
           Config("single (thesis mounting)", "single"),
           Config("single, gimbal along the pile", "single_axial"),
           Config("scissored pair, equal mass", "scissored", 0.5),
           Config("scissored pair, two full rings", "scissored", 1.0),
           Config("orthogonal pair, equal mass", "orthogonal", 0.5),
           Config("orthogonal pair, two full rings", "orthogonal", 1.0))
HEADINGS = (0.0, 30.0, 60.0)
SPREADS = (None, 8.0, 2.0)
YAW_STIFFNESS = (1e6, 1e7, 1e8, 1e9, 1e10)
WORK_TPS = (5.0, 6.0, 7.0, 8.0, 9.0)


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg study3d", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=cli.seeds_count, default=10,
                    help="held-out wave seeds per case (at least 2 for an interval)")
    ap.add_argument("--duration", type=cli.duration_s, default=600.0, help="s per run")
    ap.add_argument("--hs", type=cli.positive_float, default=2.0)
    ap.add_argument("--tp", type=cli.positive_float, default=6.5)
    ap.add_argument("--workers", type=cli.positive_int, default=2,
                    help="threads of the engine's parallel runs")
    ap.add_argument("--no-workability", action="store_true")
    cli.add_output_args(ap, "results/study3d")
    args = ap.parse_args(argv)
    if not MIN_DURATION_S <= args.duration <= MAX_DURATION_S:
        ap.error(f"--duration must be within [{MIN_DURATION_S:g}, {MAX_DURATION_S:g}] s (the "
                 "statistics leave out twice the 50 s ramp)")
    cli.check_sea_state(ap, args.hs, args.tp)
    cli.check_out(args, command="study3d")
    return args


MIN_DURATION_S = 200.0
MAX_DURATION_S = 1e5          # 28 h: each run's states are kept (at 1e5 s, 128 MB a run)


BATCH = 96                      # runs per engine call (their states: 770 kB each at 600 s)
CI_LEVEL = 0.95


def _plant(cfg: Config, yaw_k: float | None = None):
    from gyro_env.physics.plant3d import (DEFAULT_YAW_STIFFNESS, make_plant3d)
    return make_plant3d(configuration=cfg.configuration, ring_scale=cfg.ring_scale,
                        mode=cfg.mode, yaw_stiffness_Nm_rad=yaw_k or DEFAULT_YAW_STIFFNESS)


def _metrics(plant, r) -> dict:
    """A run's MPMs: the wire angle, its cross-plane part, the yaw, the gripper force, the
    twist on the gripper, and the share of time at the gimbal rate limit."""
    from gyro_env.runs import statistics as stats
    rates = np.abs(r.states[:, plant.nq + 6:])
    skip = int(round(2 * r.meta["ramp_s"] / r.dt))
    twist = plant.yaw_stiffness_Nm_rad * r.states[:, 5] + plant.yaw_damping * \
        r.states[:, plant.nq + 5]
    return {"wire": r.mpm("wire_angle_deg"),
            "twist_kNm": stats.mpm(np.abs(twist[skip:]) / 1e3, r.dt),
            "cross": r.mpm("wire_crossplane_deg", absolute=True),
            "yaw": r.mpm("yaw_deg", absolute=True),
            "gripper": r.mpm("gripper_force_kN"),
            "at_rate_limit": float((rates[skip:] >= plant.rate - 1e-9).mean())
            if rates.size else 0.0}


def run_cases(cases: list[tuple], duration: float, bar=None) -> list[dict]:
    """Each case ``(Config, hs, tp, heading, spread, seed, yaw_k)`` run for ``duration`` s,
    each ring under its thesis PD (:func:`gyro_env.control.linear.ring_pd_gains`), in engine
    batches of :data:`BATCH` (:func:`gyro_env.runs.simulation3d.run3d_batch`: in parallel over
    the runs); the metrics of :func:`_metrics` per case."""
    from gyro_env.control.linear import ring_pd_gains
    from gyro_env.runs.simulation3d import Sea, run3d_batch
    out = []
    for k in range(0, len(cases), BATCH):
        chunk = cases[k:k + BATCH]
        plants = [_plant(c[0], c[6]) for c in chunk]
        seas = [Sea(hs, tp, h, sp, seed) for _, hs, tp, h, sp, seed, _ in chunk]
        gains = [ring_pd_gains(p) if c[0].mode == "active" else None
                 for p, c in zip(plants, chunk)]
        runs = run3d_batch(plants, seas, duration_s=duration, pd_gains=gains)
        out += [_metrics(p, r) for p, r in zip(plants, runs)]
        if bar is not None:
            bar.update(len(chunk))
    return out


def workable_hs(configs: list[Config], tps, heading: float, spread, seeds: int,
                duration: float, bar=None) -> dict:
    """Workable Hs per configuration and Tp: for every wave seed the largest Hs whose MPM
    wire angle stays within the 2 deg limit -- the 2-D workability's root search
    (:func:`gyro_env.agents.studies.workability.bracketed_roots`), every (configuration, Tp, seed)
    advanced together, one engine batch of the rows still searching per iteration -- up to
    the steepest sea the 2-D workability allows and at most 8 m (``min(8 m, (2 Tp)^2 /
    13)``; a seed at that end is censored: the result is marked capped; a seed unworkable
    even at 0.1 m is counted in ``unworkable_seeds``). The mean over seeds with its
    confidence interval."""
    from gyro_env.agents.studies.workability import bracketed_roots, hs_upper
    from gyro_env.seeds import HELD_OUT_SEED_BASE
    rows = [(c, tp, HELD_OUT_SEED_BASE + k) for c in configs for tp in tps
            for k in range(seeds)]

    def f(hs, idx):              # the rows idx still searching, at Hs hs
        cases = [(rows[i][0], float(h), rows[i][1], heading, spread, rows[i][2], None)
                 for i, h in zip(idx, hs)]
        wire = np.array([m["wire"] for m in run_cases(cases, duration)])
        if bar is not None:
            bar.update(1)
        return wire / WIRE_LIMIT_DEG - 1.0
    r = bracketed_roots(f, np.full(len(rows), 0.1), hs_upper([t for _, t, _ in rows], 8.0),
                        tol=0.02, max_iter=12, only_active=True)
    roots = r["root"].reshape(len(configs), len(tps), seeds)
    capped = r["censored_high"].reshape(roots.shape)
    low = r["censored_low"].reshape(roots.shape)
    out = {}
    for i, c in enumerate(configs):
        out[c.label] = {}
        for j, tp in enumerate(tps):
            m = _mean_ci(roots[i, j])
            out[c.label][f"{tp:g}"] = {"hs": m["mean"], "ci": m["ci"],
                                       "capped": bool(capped[i, j].any()),
                                       "unworkable_seeds": int(low[i, j].sum()),
                                       "per_seed": roots[i, j].tolist()}
    return out


def _mean_ci(x) -> dict:
    """Mean and the half-width of its Student-t confidence interval (:data:`CI_LEVEL`)."""
    from scipy import stats as st
    x = np.asarray(x, float)
    half = float(st.t.ppf(0.5 + CI_LEVEL / 2, x.size - 1) * x.std(ddof=1) / math.sqrt(x.size)) \
        if x.size > 1 else math.nan
    return {"mean": float(x.mean()), "ci": half}


def main(argv=None) -> dict:
    args = parse(argv)
    import numba

    from gyro_env._util.optional import progress_bar
    from gyro_env.seeds import HELD_OUT_SEED_BASE
    numba.set_num_threads(min(args.workers, numba.config.NUMBA_NUM_THREADS))
    t0 = time.time()
    cases, keys = [], []
    for ci, c in enumerate(CONFIGS):
        for h in HEADINGS:
            for s in SPREADS:
                for k in range(args.seeds):
                    cases.append((c, args.hs, args.tp, h, s, HELD_OUT_SEED_BASE + k, None))
                    keys.append(("sea", ci, h, s, k))
    single = CONFIGS[1]
    for yk in YAW_STIFFNESS:
        for k in range(args.seeds):
            cases.append((single, args.hs, args.tp, 30.0, 8.0, HELD_OUT_SEED_BASE + k, yk))
            keys.append(("yaw", yk, k))
    with cli.output_dir(args, "study3d") as out:
        bar = progress_bar(total=len(cases), desc="3-D study", unit="run")
        res = run_cases(cases, args.duration, bar)
        bar.close()
        seas = _table(keys, res, args.seeds)
        yaw = {f"{yk:.0e}": _mean([res[i] for i, kk in enumerate(keys)
                                  if kk[0] == "yaw" and kk[1] == yk]) for yk in YAW_STIFFNESS}
        work = {}
        if not args.no_workability:
            best = _best_design(seas)
            chosen = [CONFIGS[0], CONFIGS[1], CONFIGS[best]]
            bar = progress_bar(total=14, desc="workability", unit="batch")
            work = workable_hs(chosen, WORK_TPS, 30.0, 8.0, args.seeds, args.duration, bar)
            bar.close()
        data = {"settings": {"hs": args.hs, "tp": args.tp, "submergence_m": 15.0,
                             "seeds": args.seeds, "duration_s": args.duration,
                             "ci_level": CI_LEVEL,
                             "headings_deg": list(HEADINGS),
                             "spreading_s": [s for s in SPREADS],
                             "workability": {"heading_deg": 30.0, "spreading_s": 8.0,
                                             "wire_limit_deg": WIRE_LIMIT_DEG}},
                "configs": [c.__dict__ for c in CONFIGS], "seas": seas, "yaw_stiffness": yaw,
                "workability": work, "elapsed_s": time.time() - t0}
        (out / "results.json").write_text(json.dumps(data, indent=1) + "\n")
        (out / "report.md").write_text(report(data))
        plots(data, out)
    print(report(data))
    return data


def _mean(rows: list[dict]) -> dict:
    """The mean of each metric over the seeds, and (``<metric>_ci``) the half-width of its
    confidence interval."""
    out = {}
    for k in rows[0]:
        m = _mean_ci([r[k] for r in rows])
        out[k], out[f"{k}_ci"] = m["mean"], m["ci"]
    return out


def _spread_label(s) -> str:
    return "long-crested" if s is None else f"s = {s:g}"


def _table(keys, res, seeds) -> list[dict]:
    out = []
    for ci, c in enumerate(CONFIGS):
        for h in HEADINGS:
            for s in SPREADS:
                rows = [res[i] for i, k in enumerate(keys)
                        if k[0] == "sea" and k[1] == ci and k[2] == h and k[3] == s]
                out.append({"config": c.label, "heading_deg": h, "spreading_s": s,
                            **_mean(rows)})
    return out


def _best_design(seas) -> int:
    """The configuration (index) with the lowest wire MPM over all seas, locked excluded
    (a pair so far; a single ring would be taken if it were best)."""
    scores = [np.mean([r["wire"] for r in seas if r["config"] == c.label]) for c in CONFIGS]
    return int(np.argmin(scores[1:]) + 1)


def report(d: dict) -> str:
    st = d["settings"]
    lines = ["# The pile in three dimensions: does one CMG disturb the other axes?", "",
             f"Hs {st['hs']:g} m, Tp {st['tp']:g} s, 15 m submerged, {st['seeds']} wave seeds "
             f"x {st['duration_s']:g} s per sea (each figure the mean over the seeds, +- the "
             f"half-width of its {100 * st.get('ci_level', 0.95):g} % confidence interval for "
             "the wire angles); each ring under its own thesis PD (loop "
             "shaping as if alone in the plane); physical CMG limits (0.3 rad/s, +-60 deg); "
             "gripper yaw restraint 1e8 N m/rad, 5 % damping. MPM = most probable maximum "
             "over the run (first 100 s left out); *wire*: the wire's angle from vertical, "
             "*cross*: its cross-plane part, *yaw*: the pile's twist about its axis, "
             "*twist*: the moment the gripper's yaw restraint takes.", ""]
    for s in SPREADS:
        lines += [f"## {_spread_label(s).capitalize()}", "",
                  "| configuration | " + " | ".join(
                      f"{h:g} deg: wire / cross / yaw (deg); gripper, twist (kN, kN m)"
                      for h in HEADINGS)
                  + " |", "|---|" + "---|" * len(HEADINGS)]
        for c in CONFIGS:
            cells = []
            for h in HEADINGS:
                r = next(x for x in d["seas"] if x["config"] == c.label
                         and x["heading_deg"] == h and x["spreading_s"] == s)
                cells.append(f"{r['wire']:.2f}±{r['wire_ci']:.2f} / "
                             f"{r['cross']:.2f}±{r['cross_ci']:.2f} / {r['yaw']:.2f}; "
                             f"{r['gripper']:.0f}, {r['twist_kNm']:.0f}")
            lines.append(f"| {c.label} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += ["## The answer", ""] + answer(d) + [""]
    lines += ["## The gripper's yaw restraint (single ring, heading 30 deg, s = 8)", "",
              "| torsional stiffness (N m/rad) | wire (deg) | yaw (deg) | gripper (kN) | "
              "twist on the gripper (kN m) |", "|---|---|---|---|---|"]
    for k, r in d["yaw_stiffness"].items():
        lines.append(f"| {k} | {r['wire']:.3f} | {r['yaw']:.3f} | {r['gripper']:.0f} | "
                     f"{r['twist_kNm']:.0f} |")
    lines.append("")
    if d["workability"]:
        w = d["settings"]["workability"]
        lines += [f"## Workable Hs (MPM wire angle {w['wire_limit_deg']:g} deg; heading "
                  f"{w['heading_deg']:g} deg, s = {w['spreading_s']:g})", "",
                  "| configuration | " + " | ".join(f"Tp {t} s" for t in
                                                   next(iter(d["workability"].values())))
                  + " |", "|---|" + "---|" * len(WORK_TPS)]
        for lab, row in d["workability"].items():
            lines.append(f"| {lab} | " + " | ".join(
                f"{v['hs']:.2f} ± {v['ci']:.2f} m" + (" (cap)" if v["capped"] else "")
                + (f" ({v['unworkable_seeds']} unworkable)" if v.get("unworkable_seeds")
                   else "")
                for v in row.values()) + " |")
        lines += ["", "Each cell: the mean over the seeds of each seed's workable Hs, +- the "
                  "half-width of its confidence interval. *(cap)*: at least one seed workable "
                  "up to the largest Hs searched, min(8 m, (2 Tp)^2 / 13) (the steepest sea "
                  "the 2-D workability searches): the mean is then a lower bound.", ""]
    lines += ["![3-D study](study3d.png)", "",
              f"*{d['elapsed_s'] / 60:.1f} min on this machine: `monopile-cmg study3d`.*", ""]
    return "\n".join(lines)


def _row(d, label, h, s):
    return next(x for x in d["seas"] if x["config"] == label and x["heading_deg"] == h
                and x["spreading_s"] == s)


def answer(d: dict) -> list[str]:
    """The thesis' question in numbers (head seas, long-crested, and the oblique spread sea)."""
    lk, one, ax = CONFIGS[0].label, CONFIGS[1].label, CONFIGS[2].label
    sc_m, sc_f, or_m, or_f = (c.label for c in CONFIGS[3:7])
    out = []
    h0 = {c.label: _row(d, c.label, 0.0, None) for c in CONFIGS}
    ob = {c.label: _row(d, c.label, 30.0, 8.0) for c in CONFIGS}
    out.append(f"- **Head seas, long-crested** (the 2-D case): the single ring takes the wire "
               f"angle from {h0[lk]['wire']:.2f} (locked) to {h0[one]['wire']:.2f} deg, and "
               f"twists the pile by {h0[one]['yaw']:.2f} deg (MPM; a twisting moment of "
               f"{h0[one]['twist_kNm']:.0f} kN m on the gripper) and tilts it sideways "
               f"(cross-plane wire {h0[one]['cross']:.2f} deg) where the locked pile does "
               f"neither: yes, one CMG disturbs the other axes.")
    out.append(f"- Mounted with its gimbal along the pile, the same ring gives "
               f"{h0[ax]['wire']:.2f} deg with yaw {h0[ax]['yaw']:.2f} deg and cross-plane "
               f"{h0[ax]['cross']:.2f} deg: the leak moves from the twist to the sideways tilt.")
    out.append(f"- The scissored pair cancels the twist ({h0[sc_m]['yaw']:.2g} deg at equal "
               f"mass): {h0[sc_m]['wire']:.2f} deg at the single ring's mass, "
               f"{h0[sc_f]['wire']:.2f} deg with two full rings.")
    out.append(f"- **Oblique spread sea** (heading 30 deg, s = 8): locked {ob[lk]['wire']:.2f}, "
               f"single {ob[one]['wire']:.2f} (cross {ob[one]['cross']:.2f}), scissored "
               f"{ob[sc_m]['wire']:.2f} / {ob[sc_f]['wire']:.2f}, orthogonal "
               f"{ob[or_m]['wire']:.2f} / {ob[or_f]['wire']:.2f} deg (equal mass / two full "
               f"rings): a ring on the cross-plane axis is what reduces the sideways wire "
               f"angle (cross {ob[or_f]['cross']:.2f} vs {ob[one]['cross']:.2f} deg).")
    return out


def plots(d: dict, out: Path) -> None:
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the 3-D study's plots")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2), sharey=True)
    x = np.arange(len(HEADINGS))
    wdt = 0.8 / len(CONFIGS)
    for a, s in zip(axes, SPREADS):
        for i, c in enumerate(CONFIGS):
            v = [_row(d, c.label, h, s)["wire"] for h in HEADINGS]
            e = [_row(d, c.label, h, s).get("wire_ci", 0.0) for h in HEADINGS]
            cr = [_row(d, c.label, h, s)["cross"] for h in HEADINGS]
            a.bar(x + (i - len(CONFIGS) / 2 + 0.5) * wdt, v, wdt, yerr=e, capsize=1.5,
                  error_kw={"elinewidth": 0.6}, label=c.label)
            a.scatter(x + (i - len(CONFIGS) / 2 + 0.5) * wdt, cr, color="k", s=8, zorder=3)
        a.set_xticks(x, [f"{h:g} deg" for h in HEADINGS])
        a.set_title(_spread_label(s))
        a.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("MPM wire angle (deg, 95 % CI); dots: cross-plane part")
    h, lab = axes[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle("CMG configurations in 3-D (Hs 2 m, Tp 6.5 s, 15 m), by mean heading",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    fig.savefig(out / "study3d.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    cli.script_main(main)
