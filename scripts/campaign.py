#!/usr/bin/env python
"""Train a campaign: configurations x training seeds (``gyro_env.agents.learned.campaign``).

    monopile-cmg campaign --campaign benchmark --root results/campaign
    monopile-cmg campaign --file my_campaign.yml --root results/c --backend ray
    monopile-cmg campaign --campaign benchmark --root /tmp/c --timesteps 4096 --seeds 0 1

Each run is ``monopile-cmg train`` with the run's settings into ``<root>/<config>/seed<k>``,
written when its training ends; a rerun after a kill skips the finished runs. ``--backend
local`` (worker processes, ``--workers``) and ``--backend ray`` (``--ray-address`` for a
cluster; a local Ray otherwise) train identical policies. ``<root>/campaign.json`` is the
manifest (run settings, status, steps, time, validation figures).
"""

from __future__ import annotations

import argparse

from gyro_env import cli


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg campaign", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--campaign", default="benchmark", type=cli.plain_name,
                     help="a shipped campaign (gyro_env/agents/campaigns/<name>.yml)")
    src.add_argument("--file", default=None, help="a campaign YAML file")
    ap.add_argument("--root", default="results/campaign", help="campaign folder")
    ap.add_argument("--only", nargs="+", action=cli.BoundedList, default=None, metavar="CONFIG",
                    help="train only these configurations")
    ap.add_argument("--seeds", nargs="+", action=cli.BoundedList, type=cli.nonnegative_int, default=None,
                    help="override the campaign's training seeds")
    ap.add_argument("--timesteps", type=cli.timesteps, default=None,
                    help="override every run's budget (smoke tests)")
    ap.add_argument("--backend", choices=["local", "ray"], default="local")
    ap.add_argument("--workers", type=cli.positive_int, default=2)
    ap.add_argument("--ray-address", default=None)
    ap.add_argument("--dry-run", action="store_true", help="list the runs and their state")
    ap.add_argument("--curves", default=None, metavar="OUT",
                    help="train nothing: write the runs' learning curves so far (finished "
                         "and in progress) into the folder OUT (curves.png, curves.json) with "
                         "the PD's and the same-sensor preview MPC's validation MPM as lines")
    ap.add_argument("--no-progress", action="store_true")
    return ap.parse_args(argv)


def main(argv=None) -> dict:
    args = parse(argv)
    from pathlib import Path

    from gyro_env.agents.learned.campaign import campaign_file, load_campaign, run_campaign
    path = Path(args.file) if args.file else campaign_file(args.campaign)
    camp = load_campaign(path, only=args.only, seeds=args.seeds, timesteps=args.timesteps)
    root = Path(args.root)
    if args.curves is not None:
        return _curves(args, camp, root)
    if args.dry_run:
        from gyro_env.agents.learned.campaign import check_runs
        check_runs(camp, root)                      # what the run would refuse, now
        for r in camp.runs:
            done = (root / r.folder / "training.json").is_file()
            print(f"{r.folder:28s} {r.algo} {r.timesteps:>10,d} steps  "
                  f"{'finished' if done else 'to train'}")
        return {}
    manifest = run_campaign(camp, root, backend=args.backend, workers=args.workers,
                            ray_address=args.ray_address, progress=not args.no_progress)
    runs = manifest["runs"]
    for folder, r in runs.items():
        t = r.get("training", {})
        print(f"{folder:28s} {r['status']:9s} best validation reward "
              f"{t.get('best_validation_reward', float('nan')):9.3g}  "
              f"{t.get('elapsed_s', float('nan')):7.0f} s"
              f"{'  (resumed)' if r.get('resumed') else ''}")
    print(f"manifest: {root / 'campaign.json'}")
    return manifest


def _curves(args, camp, root) -> dict:
    import json
    from pathlib import Path

    from gyro_env.agents.learned.campaign import learning_curves, plot_learning_curves
    from gyro_env.agents.baselines.controllers import PDController
    from gyro_env.agents.baselines.mpc import PreviewMPC
    from gyro_env.agents.learned.training import prepare
    from gyro_env.agents.learned.callbacks import EvalOnGrid
    cli.check_out(args, args.curves, command="campaign-curves")
    curves = learning_curves(camp, root)
    if not curves:
        raise ValueError(f"--root {root}: no run has a checkpoint or a result yet")
    # the references on the validation set, with the first configuration's sensor
    spec = next(s for s in camp.runs if s.config in curves)
    env_kwargs = prepare(spec.settings(root / ".curves-check"))["env_kwargs"]
    from gyro_env.envs.monopile import engine_config
    cfg = engine_config(**{k: v for k, v in env_kwargs.items()
                           if k not in ("hs_range", "submergence_range")})
    refs = {"thesis PD": EvalOnGrid(env_kwargs)(PDController.thesis(cfg))[1],
            "preview MPC, same sensor": EvalOnGrid(env_kwargs)(PreviewMPC(cfg))[1]}
    with cli.output_dir(args, "campaign-curves", out=args.curves) as out:
        plot_learning_curves(curves, refs, out / "curves.png",
                             f"{Path(camp.path).name}: validation MPM (dashed: in progress)")
        doc = {"campaign": camp.path, "root": str(root), "references_mpm_wire_deg": refs,
               "runs": {c: {str(k): v for k, v in r.items()} for c, r in curves.items()}}
        (out / "curves.json").write_text(json.dumps(doc, indent=1) + "\n")
        (out / "status.md").write_text(_status(curves, refs))
    print(f"wrote {args.curves}/curves.png, curves.json and status.md")
    return doc


def _status(curves: dict, refs: dict) -> str:
    """A markdown table of each run so far: steps, wall time, its best validation MPM and
    that as a ratio to the PD's and to the same-sensor MPC's."""
    pd, mpc = refs["thesis PD"], refs["preview MPC, same sensor"]
    lines = ["| run | state | steps | wall (h) | best validation MPM (deg) | / PD | / MPC |",
             "|---|---|---|---|---|---|---|"]
    for cfg, runs in sorted(curves.items()):
        for seed, rec in sorted(runs.items()):
            r = rec["records"]
            if not r:
                continue
            best = min(x[2] for x in r)
            lines.append(f"| {cfg}/seed{seed} | {'finished' if rec['finished'] else 'running'} "
                         f"| {int(r[-1][0]):,} | {r[-1][3] / 3600:.2f} | {best:.4f} | "
                         f"{best / pd:.3f} | {best / mpc:.3f} |")
    lines += ["", f"References on the same validation set: the thesis PD {pd:.4f} deg, the "
                  f"preview MPC with the same sensor {mpc:.4f} deg ({mpc / pd:.3f} of the PD).",
              ""]
    return "\n".join(lines)


if __name__ == "__main__":
    cli.script_main(main)
