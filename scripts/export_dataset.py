#!/usr/bin/env python
"""Write the classical controllers' episodes as Minari datasets, for offline RL and
imitation learning (``gyro_env.agents.learned.dataset``; needs ``pip install 'monopile-cmg[dataset]'``).

    monopile-cmg export-dataset --out results/dataset                  # MPC and PD, 8 x 300 s
    monopile-cmg export-dataset --controllers mpc --episodes 64 --out results/mpc64

One dataset per controller in ``--out`` (Minari's ``MINARI_DATASETS_PATH``), ids
``monopile-cmg/<sensor><preview>-<controller>-v0`` (default: the radar's 4 s preview, the
shipped agents' training sea states): observations, actions, rewards, terminations,
truncations and the env's spec. Load one with::

    MINARI_DATASETS_PATH=results/dataset python -c \\
        "import minari; print(minari.load_dataset('monopile-cmg/radar4-mpc-v0'))"

``summary.json`` lists each dataset's episodes, steps, mean return and the seconds it took.
"""

from __future__ import annotations

import argparse
import json

from gyro_env import cli


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg export-dataset", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--controllers", nargs="+", action=cli.BoundedList, choices=["mpc", "pd_scheduled"],
                    default=["mpc", "pd_scheduled"])
    ap.add_argument("--episodes", type=cli.seeds_count, default=8,
                    help="episodes per controller (reset seeds --seed, --seed + 1, ...)")
    ap.add_argument("--episode-s", type=cli.duration_s, default=300.0)
    ap.add_argument("--seed", type=cli.seed, default=0)
    ap.add_argument("--env-kwargs", default=None,
                    help="JSON dict of MonopileCMG-v1 arguments replacing the default "
                         "(the shipped agents' training settings with the radar's 4 s preview)")
    ap.add_argument("--no-progress", action="store_true")
    cli.add_output_args(ap, "results/dataset")
    args = ap.parse_args(argv)
    cli.check_out(args, command="export-dataset")
    return args


def main(argv=None) -> dict:
    args = parse(argv)
    from gyro_env.agents.learned.dataset import export_dataset
    kw = cli.json_object(args.env_kwargs, "--env-kwargs") or None
    if kw is not None:
        from gyro_env.envs.monopile import MonopileCMGEnv
        MonopileCMGEnv(**kw).close()                 # every argument checked before work
    with cli.output_dir(args, "export-dataset") as out:
        summary = export_dataset(out, controllers=args.controllers, episodes=args.episodes,
                                 episode_s=args.episode_s, env_kwargs=kw, seed=args.seed,
                                 progress=not args.no_progress)
        (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    print(f"wrote {len(summary)} Minari dataset(s) into {args.out}")
    return summary


if __name__ == "__main__":
    cli.script_main(main)
