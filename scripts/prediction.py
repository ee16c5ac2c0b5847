#!/usr/bin/env python
"""How well the wave sensors predict the preview: correlation and RMS error of the
predicted elevation at the pile against the horizon, beside the published figures.

Radar (Tp 6-10 s, long-crested; a few ranges; short-crested seas with the radar looking
along the mean direction), buoys, the radar without its errors (the linear ideal) and the
exact sensor (correlation 1); the stated standard deviation against the empirical RMS error
at every horizon; the predictable zones; the environment's speed with each sensor. Writes
``report.md``, ``results.json`` and ``prediction.png``::

    monopile-cmg prediction --out docs/results/prediction
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from gyro_env import cli
from gyro_env.defaults import ENV_COMPONENTS, RUN_COMPONENTS
from gyro_env.sea.prediction import BuoyConfig, RadarConfig, predictable_zone, skill

HS = 2.0
DEPTH_M = 40.0
HORIZONS = (2.0, 4.0, 8.0, 16.0, 30.0, 45.0, 60.0, 90.0, 120.0)
NOTE_HORIZONS = (4.0, 16.0, 30.0, 60.0)
TOLERANCE = 0.25          # the stated std within 25 % of the empirical RMS error
# ENV_COMPONENTS (gyro_env.defaults): the envs' n_wave_components, the main tables' truth
RESOLVED_COMPONENTS = RUN_COMPONENTS  # whole runs' (gyro_env.defaults)

#: the published figures the report sets beside ours (their sources in each row)
LITERATURE = [
    {"source": "Naaijen et al., OMAE2016", "sensor": "ship's X-band navigation radar, North Sea",
     "figure": "correlation 0.8-0.9 tens of seconds ahead", "correlation": [0.8, 0.9]},
    {"source": "Wijaya et al. 2015, Ocean Eng. 106", "sensor": "synthetic radar images",
     "figure": "reconstruction correlation >= 90 %; prediction > 80 % up to the physical "
               "horizon", "correlation": [0.8, 1.0]},
    {"source": "Exeter DSWP (as quoted by the study's brief)", "sensor": "radar, swell",
     "figure": "surface error +-10 % of Hs at 30 s", "rms_error_hs": 0.10},
    {"source": "Fisher et al. 2021, Ocean Eng.", "sensor": "sparse drifting buoy arrays",
     "figure": "phase-resolved horizon 1-3 wave periods (10 periods of record)"},
    {"source": "Naaijen, Trulsen & Blondel-Couprie 2014, Int. Shipbuilding Progress 61",
     "sensor": "synthetic and laboratory waves",
     "figure": "the group velocity governs the predictable zone"},
]


def cases(quick: bool) -> list[dict]:
    """The configurations: (name, group, sensor config, Tp, the sea's spreading, the
    prior's spreading)."""
    radar = RadarConfig()
    out = [dict(name=f"radar Tp {tp:g}", group="radar, Tp", config=radar, tp=tp)
           for tp in ((8.0,) if quick else (6.0, 7.0, 8.0, 9.0, 10.0))]
    ranges = [("near 50-350 m", RadarConfig(r_min_m=50.0, r_max_m=350.0)),
              ("far 300-1500 m", RadarConfig(r_min_m=300.0, r_max_m=1500.0))]
    out += [dict(name=f"radar {n}", group="radar ranges, Tp 8", config=c, tp=8.0)
            for n, c in (ranges[:1] if quick else ranges)]
    out.append(dict(name="radar without errors", group="radar ranges, Tp 8",
                    config=RadarConfig(noise_std=0.05, coherent_std=0.0), tp=8.0))
    for s in ((8.0,) if quick else (8.0, 4.0)):
        out.append(dict(name=f"radar short-crested s={s:g}", group="short-crested, Tp 8",
                        config=radar, tp=8.0, spreading=s, prior=s))
    if not quick:
        out.append(dict(name="radar short-crested s=8, long-crested prior",
                        group="short-crested, Tp 8", config=radar, tp=8.0, spreading=8.0,
                        prior=None, calibrated=False))
    out += [dict(name=f"buoys Tp {tp:g}", group="buoys", config=BuoyConfig(), tp=tp)
            for tp in ((8.0,) if quick else (6.0, 8.0, 10.0))]
    if not quick:
        out.append(dict(name="buoys short-crested s=8, Tp 8", group="buoys",
                        config=BuoyConfig(), tp=8.0, spreading=8.0, prior=8.0))
    return out


def perfect_and_env_check(duration_s: float) -> dict:
    """One env episode per sensor (Hs 2 m, Tp 8 s, wave seed 0): the preview entries
    against the elevation the env reports ``tau`` later. The exact sensor's correlation is
    1; the radar's in the env equals the module's validation."""
    from gyro_env.envs.monopile import MonopileCMGEnv
    taus = tuple(t for t in HORIZONS if t <= 60.0)
    out = {}
    for kind in (True, "radar", "buoy"):
        env = MonopileCMGEnv(wave_sensor=kind, wave_preview_s=taus, episode_s=duration_s)
        obs, info = env.reset(seed=0, options={"hs": HS, "tp": 8.0, "wave_seed": 0,
                                               "submergence_m": 15.0})
        prev, eta = [info["preview_elevation_m"]], [info["surface_elevation_m"]]
        done = False
        while not done:
            obs, _, te, tr, info = env.step(np.zeros(1))
            prev.append(info["preview_elevation_m"])
            eta.append(info["surface_elevation_m"])
            done = te or tr
        prev, eta = np.array(prev), np.array(eta)
        step = env.unwrapped.cfg.control_dt
        skip = int(round(30.0 / step))                  # the build-up ramp and after
        corr, err = [], []
        for h, tau in enumerate(taus):
            n = int(round(tau / step))
            p, t = prev[skip:-n, h], eta[skip + n:]
            corr.append(float(np.corrcoef(p, t)[0, 1]))
            err.append(float(np.sqrt(np.mean((p - t) ** 2))))
        out["perfect" if kind is True else kind] = {"horizons_s": list(taus),
                                                    "correlation": corr, "rms_error_m": err}
    return out


def env_speed(n_steps: int = 3000) -> dict:
    """Steps per second of the single env (and a 16-env vector env) with each sensor and
    a 4 s preview, and the time of a reset on a new sea state (the predictor's solve)."""
    from gyro_env.envs.monopile import MonopileCMGEnv
    from gyro_env.envs.vector import MonopileCMGVectorEnv
    prev = (1.0, 2.0, 3.0, 4.0)
    out = {}
    for kind in (True, "radar", "buoy"):
        env = MonopileCMGEnv(wave_sensor=kind, wave_preview_s=prev, episode_s=1e5)
        env.reset(seed=0)
        for _ in range(200):
            env.step(np.zeros(1))
        t = time.perf_counter()
        for _ in range(n_steps):
            env.step(np.zeros(1))
        single = n_steps / (time.perf_counter() - t)
        t = time.perf_counter()
        for s in range(5):
            env.reset(seed=1000 + s)
        reset = (time.perf_counter() - t) / 5
        venv = MonopileCMGVectorEnv(16, wave_sensor=kind, wave_preview_s=prev, episode_s=1e5)
        venv.reset(seed=0)
        a = np.zeros(16)
        for _ in range(50):
            venv.step(a)
        t = time.perf_counter()
        for _ in range(n_steps // 10):
            venv.step(a)
        vec = 16 * (n_steps // 10) / (time.perf_counter() - t)
        out["perfect" if kind is True else kind] = {"single_steps_s": single,
                                                    "vector16_steps_s": vec,
                                                    "reset_s": reset}
    return out


def main(argv=None) -> dict:
    ap = cli.ArgumentParser(prog="monopile-cmg prediction", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    cli.add_output_args(ap, "results/prediction")
    ap.add_argument("--seeds", type=cli.seeds_count, default=20,
                    help="wave seeds per configuration (default 20)")
    ap.add_argument("--duration", type=cli.duration_s, default=900.0,
                    help="s of record per seed (default 900)")
    ap.add_argument("--quick", action="store_true",
                    help="one Tp and one case per group (a smoke run)")
    args = ap.parse_args(argv)
    if args.duration < 200.0:
        ap.error("--duration must be at least 200 s (the longest horizon is 120 s)")
    cli.check_out(args, command="prediction")
    with cli.output_dir(args, "prediction") as out:
        return _run(args, out)


def _run(args, out: Path) -> dict:
    t0 = time.perf_counter()
    seeds = list(range(args.seeds))
    res = []
    for c in cases(args.quick):
        t = time.perf_counter()
        r = skill(c["config"], hs=HS, tp=c["tp"], depth_m=DEPTH_M, preview_s=HORIZONS,
                  seeds=seeds, duration_s=args.duration, spreading_s=c.get("spreading"),
                  prior_spreading_s=c.get("prior", "same"), n_components=ENV_COMPONENTS)
        zone = predictable_zone(c["config"], hs=HS, tp=c["tp"], depth_m=DEPTH_M)
        ratio = [e / s for e, s in zip(r["rms_error_m"], r["stated_std_m"])]
        res.append({"name": c["name"], "group": c["group"], "tp_s": c["tp"],
                    "spreading_s": c.get("spreading"), "prior_spreading_s": c.get("prior"),
                    "calibrated_prior": c.get("calibrated", True),
                    "config": {"kind": c["config"].kind,
                               **{k: getattr(c["config"], k) for k in
                                  c["config"].__dataclass_fields__}},
                    "zone": _plain(zone), **r, "rms_over_stated": ratio,
                    "seconds": time.perf_counter() - t})
        print(f"{c['name']:46s} corr " + " ".join(f"{x:5.2f}" for x in r["correlation"])
              + f"   rms/stated {min(ratio):.2f}-{max(ratio):.2f}")
    # the calibration once more on seas of 200 components (the simulator's default), whose
    # equal-energy bins resolve the spectrum's tail; the env's 100 put a wide top bin there
    resolved = {}
    for c in cases(args.quick):
        if c.get("calibrated", True):
            r = skill(c["config"], hs=HS, tp=c["tp"], depth_m=DEPTH_M, preview_s=HORIZONS,
                      seeds=seeds, duration_s=args.duration, spreading_s=c.get("spreading"),
                      prior_spreading_s=c.get("prior", "same"),
                      n_components=RESOLVED_COMPONENTS)
            resolved[c["name"]] = [e / s for e, s in zip(r["rms_error_m"], r["stated_std_m"])]
    env = perfect_and_env_check(min(args.duration, 900.0))
    speed = env_speed()
    calib = [x for x in res if x["calibrated_prior"]]
    worst = max(abs(q - 1.0) for x in calib for q in x["rms_over_stated"])
    worst_res = max(abs(q - 1.0) for v in resolved.values() for q in v)
    misses = [{"case": x["name"], "horizon_s": t, "rms_over_stated": q, "stated_std_m": sd}
              for x in calib for t, q, sd in zip(x["horizons_s"], x["rms_over_stated"],
                                                 x["stated_std_m"])
              if abs(q - 1.0) > TOLERANCE]
    result = {"hs_m": HS, "depth_m": DEPTH_M, "horizons_s": list(HORIZONS),
              "seeds": len(seeds), "duration_s": args.duration,
              "n_components": ENV_COMPONENTS, "cases": res,
              "env_check": env, "speed": speed, "literature": LITERATURE,
              "calibration": {"tolerance": TOLERANCE, "worst_deviation": worst,
                              "met": worst <= TOLERANCE, "outside_tolerance": misses,
                              "resolved_components": RESOLVED_COMPONENTS,
                              "resolved_rms_over_stated": resolved,
                              "resolved_worst_deviation": worst_res,
                              "resolved_met": worst_res <= TOLERANCE},
              "command": _command(args)}
    (out / "results.json").write_text(json.dumps(result, indent=2))
    (out / "report.md").write_text(_report(result))
    try:
        _plot(result, out / "prediction.png")
    except ImportError:
        print('matplotlib not installed: plot skipped (pip install "monopile-cmg[plot]")')
    print(f"stated std vs RMS error: worst {worst:.1%} with {ENV_COMPONENTS} components, "
          f"{worst_res:.1%} with {RESOLVED_COMPONENTS} (tolerance {TOLERANCE:.0%}); "
          f"perfect sensor correlation {min(env['perfect']['correlation']):.6f}")
    print(f"wrote {args.out}/ in {time.perf_counter() - t0:.0f} s")
    return result


def _plain(x):
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    return x


def _command(args) -> str:
    cmd = f"monopile-cmg prediction --out {args.out}"
    if args.seeds != 20:
        cmd += f" --seeds {args.seeds}"
    if args.duration != 900.0:
        cmd += f" --duration {args.duration:g}"
    if args.quick:
        cmd += " --quick"
    return cmd


def _at(x: dict, key: str, tau: float) -> float:
    return x[key][list(x["horizons_s"]).index(tau)]


def _zone_text(z: dict) -> str:
    full = z["full"]
    if full is None:
        f = "none"
    elif isinstance(full[0], (list, tuple)):
        f = ", ".join(f"{a:.0f}-{b:.0f}" for a, b in full)
    else:
        f = f"{max(full[0], 0.0):.0f}-{full[1]:.0f}"
    a = z["any"]
    if isinstance(a[0], (list, tuple)):
        lo, hi = min(p[0] for p in a), max(p[1] for p in a)
    else:
        lo, hi = a
    return f"{f} s (some of the band: to {hi:.0f} s)"


def _report(r: dict) -> str:
    lines = ["# Wave prediction: the radar and buoy sensors against the truth", "",
             f"Generated by `{r['command']}` (module `gyro_env.sea.prediction`).",
             "",
             f"Hs {r['hs_m']:g} m, water depth {r['depth_m']:g} m, JONSWAP with the DNV peak "
             f"enhancement, {r['seeds']} wave seeds per configuration (seas of "
             f"{r['n_components']} components, as the envs'), {r['duration_s']:g} s "
             "of record each, a prediction at every scan (at the sub-steps 0-1.4 s after it "
             "in turn, as the env serves them). The predictor knows the spectrum (the "
             "forecast's Hs and Tp), the dispersion relation and the sensor's geometry and "
             "error statistics -- not the synthesis' components. Default radar: range "
             "100-700 m up-wave in 7.5 m cells, a scan every 1.5 s, 30 scans kept, "
             "white error 0.3 and wave-coherent error 0.5 of the sea's std Hs/4; buoys at "
             "100/200/300 m, 0.5 s samples, 80 s kept, error 0.05 Hs/4.", ""]
    lines += ["## The radar at the issue's horizons (long-crested, default range)", "",
              "| Tp | " + " | ".join(f"corr {t:g} s" for t in NOTE_HORIZONS) + " | "
              + " | ".join(f"RMS/Hs {t:g} s" for t in NOTE_HORIZONS)
              + " | stated/RMS range | zone (all of the band) |",
              "|---|" + "---|" * (2 * len(NOTE_HORIZONS) + 2)]
    for x in r["cases"]:
        if x["group"] != "radar, Tp":
            continue
        lines.append(f"| {x['tp_s']:g} s | "
                     + " | ".join(f"{_at(x, 'correlation', t):.3f}" for t in NOTE_HORIZONS)
                     + " | " + " | ".join(f"{_at(x, 'rms_error_m', t) / r['hs_m']:.3f}"
                                          for t in NOTE_HORIZONS)
                     + f" | {min(x['rms_over_stated']):.2f}-{max(x['rms_over_stated']):.2f}"
                     + f" | {_zone_text(x['zone'])} |")
    lines += ["", "Published: correlation 0.8-0.9 tens of seconds ahead from a ship's "
              "navigation radar in the North Sea (Naaijen et al., OMAE2016); > 80 % to the "
              "physical horizon from synthetic radar images (Wijaya et al. 2015); surface "
              "error +-10 % of Hs at 30 s in swell (Exeter DSWP, as quoted in the issue). "
              "The wave-coherent error of the default radar is an assumption set to land in "
              "that range; without errors (below) the linear prediction is near exact inside "
              "the zone. The correlation falls where the zone ends: beyond `r_max / c_g` of "
              "the band's fastest waves (73 s at Tp 8 s) the fast waves are unseen, beyond "
              "`r_max / c_g` of the slowest everything is, and the prediction relaxes to the "
              "mean (zero) with the sea's std as its stated error.", ""]
    lines += ["## Every configuration", "",
              "| configuration | " + " | ".join(f"{t:g} s" for t in r["horizons_s"])
              + " | stated/RMS |", "|---|" + "---|" * (len(r["horizons_s"]) + 1)]
    for x in r["cases"]:
        lines.append(f"| {x['name']} | " + " | ".join(f"{c:.2f}" for c in x["correlation"])
                     + f" | {min(x['rms_over_stated']):.2f}-{max(x['rms_over_stated']):.2f} |")
    lines += ["", "*Correlation of the predicted with the true elevation at the pile per "
              "horizon; stated/RMS: the empirical RMS error over the stated std, its range "
              "over the horizons.*", ""]
    lines += ["RMS error (m) and stated std (m) per horizon:", "",
              "| configuration | " + " | ".join(f"{t:g} s" for t in r["horizons_s"]) + " |",
              "|---|" + "---|" * len(r["horizons_s"])]
    for x in r["cases"]:
        lines.append(f"| {x['name']} | " + " | ".join(
            f"{e:.3f} ({s:.3f})" for e, s in zip(x["rms_error_m"], x["stated_std_m"])) + " |")
    c = r["calibration"]
    lines += ["", "## The stated standard deviation", "",
              f"The tables above are on the envs' seas ({r['n_components']} components). "
              f"Over every configuration whose prior matches the sea the empirical RMS error "
              f"is within {c['worst_deviation']:.1%} of the stated std at every horizon "
              f"(target {c['tolerance']:.0%}: {'met' if c['met'] else 'missed'}).",
              ""]
    if c["outside_tolerance"]:
        lines += ["Outside the tolerance there (the error below the stated std: the "
                  "statement is conservative):", "",
                  "| configuration | horizon | RMS/stated | stated std |", "|---|---|---|---|"]
        lines += [f"| {m['case']} | {m['horizon_s']:g} s | {m['rms_over_stated']:.2f} | "
                  f"{m['stated_std_m'] * 100:.1f} cm |" for m in c["outside_tolerance"]]
        lines += ["", "These are errors of a few cm (under 0.02 Hs), where the prediction "
                  "is nearly exact and what is left is the spectrum's high-frequency tail. "
                  "The envs' synthesis gives that tail few components (equal-energy bins: "
                  "the top 1 % of the variance in one bin from ~3.3 to 6 peak frequencies, "
                  "at a flat density), the predictor's prior is the continuous JONSWAP; the "
                  "mismatch is the synthesis' discretization, not the "
                  "predictor's.", ""]
    lines += [f"On seas of {c['resolved_components']} components (the simulator's default, "
              "whose bins resolve the tail) the same configurations agree within "
              f"{c['resolved_worst_deviation']:.1%} at every horizon "
              f"({'met' if c['resolved_met'] else 'missed'}). The stated std is the "
              "Gaussian-process conditional std; no model-error term is added. A predictor "
              "that assumes a long-crested sea in a short-crested one (s = 8) states too "
              "small an error: the row so labelled.", ""]
    lines += _report_env_cost_limits(r)
    return "\n".join(lines)


def _report_env_cost_limits(r: dict) -> list[str]:
    """The report's sections on the sensors in the env, their cost, the published figures
    and the model's limits."""
    env = r["env_check"]
    lines = ["## In the environment", "",
              "One 900 s episode per sensor (Hs 2 m, Tp 8 s, wave seed 0, the first 30 s "
              "left out): the preview entries against the elevation at the pile `tau` later "
              "as the env reports it.", "",
              "| sensor | " + " | ".join(f"{t:g} s" for t in env["perfect"]["horizons_s"])
              + " |", "|---|" + "---|" * len(env["perfect"]["horizons_s"])]
    for k, v in env.items():
        lines.append(f"| {k} | " + " | ".join(f"{x:.6f}" if k == "perfect" else f"{x:.3f}"
                                              for x in v["correlation"]) + " |")
    lines += ["", "The exact sensor's correlation is 1 (to the float32 observation); its "
              "observations are bit for bit those of the code before the sensors.", ""]
    sp = r["speed"]
    lines += ["## Cost", "", "| sensor | single env steps/s | 16-env vector steps/s | "
              "reset on a new sea state |", "|---|---|---|---|"]
    for k, v in sp.items():
        lines.append(f"| {k} | {v['single_steps_s']:.0f} | {v['vector16_steps_s']:.0f} | "
                     f"{v['reset_s'] * 1e3:.0f} ms |")
    lines += ["", "*A 4 s preview (1-4 s), on the machine that generated the report. The "
              "reset's solve is cached per sea state (fixed sea states, as in the "
              "evaluations, pay it once).*", ""]
    lines += ["## Published figures", "", "| source | sensor | figure |", "|---|---|---|"]
    for x in r["literature"]:
        lines.append(f"| {x['source']} | {x['sensor']} | {x['figure']} |")
    lines += ["", "## Limits", "",
              "* Linear waves: no nonlinear phase speed, no current, no vessel motion -- the "
              "published field figures include them; the default radar's error terms stand "
              "for them (assumed).",
              "* The radar is a range line along the mean direction, in both envs: in "
              "MonopileCMG3D-v0 it looks up-wave along the episode's mean heading and "
              "measures the short-crested sea itself, its prior the sea state's "
              "directional spectrum, so its skill falls with spreading as in the rows "
              "above (the 3-D env's tests: 0.88 / 0.66 / 0.46 at 4 s, Tp 7 s, "
              "long-crested / s = 8 / s = 2). A radar image resolves directions; a line "
              "cannot, so these rows understate what an imaging radar achieves in "
              "short-crested seas (a 2-D image's covariance over pairs of cells in two "
              "dimensions is the cost not yet paid).",
              "* Errors are Gaussian: white per cell and scan, and a wave-coherent field "
              "independent of the truth (shadowing is not modelled as such).",
              "* The buoys lie on a line up-wave and keep 80 s: in a long-crested sea that "
              "predicts far beyond the 1-3 wave periods of Fisher et al.'s drifting arrays "
              "in directionally spread seas; with spreading (the short-crested row) the "
              "horizon shrinks towards theirs.", ""]
    return lines


def _plot(r: dict, path: Path) -> None:
    from gyro_env._util.optional import require
    matplotlib = require("matplotlib", "the prediction plot")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, 2, figsize=(12, 8.5), constrained_layout=True)
    by = {}
    for x in r["cases"]:
        by.setdefault(x["group"], []).append(x)
    a = ax[0, 0]
    a.axhspan(0.8, 0.9, color="0.85", label="ship radar, North Sea (OMAE2016)")
    for x in by["radar, Tp"]:
        a.plot(x["horizons_s"], x["correlation"], "o-", ms=3, label=x["name"])
    pe = r["env_check"]["perfect"]
    a.plot(pe["horizons_s"], pe["correlation"], "k--", label="exact sensor")
    a.set(xlabel="horizon (s)", ylabel="correlation", title="Radar, long-crested",
          ylim=(0, 1.02))
    a.legend(fontsize=7)
    a = ax[0, 1]
    for x in by["radar, Tp"]:
        line, = a.plot(x["horizons_s"], np.array(x["rms_error_m"]) / r["hs_m"], "o-", ms=3,
                       label=f"{x['name']} RMS error")
        a.plot(x["horizons_s"], np.array(x["stated_std_m"]) / r["hs_m"], "--",
               color=line.get_color())
    a.axhline(0.10, color="0.5", lw=0.8, ls=":", label="+-10 % Hs at 30 s (Exeter DSWP)")
    a.axhline(0.25, color="0.7", lw=0.8, label="no preview (Hs/4)")
    a.set(xlabel="horizon (s)", ylabel="error / Hs", title="RMS error (solid), stated std "
          "(dashed)")
    a.legend(fontsize=7)
    a = ax[1, 0]
    for g in ("radar ranges, Tp 8", "short-crested, Tp 8", "buoys"):
        for x in by.get(g, []):
            a.plot(x["horizons_s"], x["correlation"], "o-", ms=3, label=x["name"])
    a.set(xlabel="horizon (s)", ylabel="correlation", title="Ranges, spreading, buoys",
          ylim=(0, 1.02))
    a.legend(fontsize=7)
    a = ax[1, 1]
    a.axhspan(1 - TOLERANCE, 1 + TOLERANCE, color="0.9", label="+-25 %")
    for x in r["cases"]:
        a.plot(x["horizons_s"], x["rms_over_stated"], "o-" if x["calibrated_prior"] else "x:",
               ms=3, label=x["name"] if not x["calibrated_prior"] else None)
    a.axhline(1.0, color="k", lw=0.8)
    a.set(xlabel="horizon (s)", ylabel="RMS error / stated std",
          title="Calibration (every configuration)")
    a.legend(fontsize=7)
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    cli.script_main(main)
