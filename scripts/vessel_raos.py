#!/usr/bin/env python
"""The installation vessel's RAO table by BEM (Capytaine; ``pip install "monopile-cmg[bem]"``).

    monopile-cmg vessel-raos --out results/vessel                 # the shipped tables
    monopile-cmg vessel-raos --mesh coarse --kg 18 --out results/vessel_kg18

The hull is a box at a monopile-installation vessel's main dimensions (230 x 50 m, draft
10.5 m; ``gyro_env.physics.vessel_bem``), its centre of gravity ``--kg`` above the keel with
the pile on the hook, radii of gyration 0.35 B (roll) and 0.25 L (pitch, yaw), the viscous
roll damping ``--roll-damping`` of critical and the DP system's springs at 150 s. Writes
``vessel_box230_raos.csv`` (the fine mesh, 2.5 m panels) and, with ``--mesh both`` (the
default), ``vessel_box230_coarse_raos.csv`` (5 m, the convergence check), each with its
matrices and provenance in the ``.json`` beside it (``gyro_env.physics.vessel``: the
format). The shipped tables in ``gyro_env/data`` are this command's output with the
defaults (about 10 minutes on one core).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys

from gyro_env import cli


def parse(argv=None):
    ap = cli.ArgumentParser(prog="monopile-cmg vessel-raos", description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh", choices=["fine", "coarse", "both"], default="both")
    ap.add_argument("--kg", type=cli.positive_float, default=16.0,
                    help="centre of gravity above the keel, m (default 16, the pile on the hook)")
    ap.add_argument("--roll-damping", type=cli.nonnegative_float, default=0.05,
                    help="viscous roll damping, fraction of critical (default 0.05)")
    ap.add_argument("--no-progress", action="store_true")
    cli.add_output_args(ap, "results/vessel")
    args = ap.parse_args(argv)
    if args.roll_damping > 1.0:
        ap.error("--roll-damping: a fraction of critical, at most 1")
    cli.check_out(args, command="vessel-raos")
    return args


def main(argv=None) -> dict:
    args = parse(argv)
    from gyro_env.physics.vessel import VESSELS, write_rao_csv
    from gyro_env.physics.vessel_bem import MESHES, Hull, Loading, compute_raos
    from gyro_env._util.optional import require
    require("capytaine", "monopile-cmg vessel-raos")
    meshes = ("fine", "coarse") if args.mesh == "both" else (args.mesh,)
    loading = Loading(kg_m=args.kg, roll_damping_ratio=args.roll_damping)
    summary = {}
    with cli.output_dir(args, "vessel-raos") as out:
        for mesh in meshes:
            table = compute_raos(Hull(), loading, panel_m=MESHES[mesh],
                                 progress=not args.no_progress)
            table.provenance["command"] = "monopile-cmg vessel-raos " + " ".join(
                shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv))
            name = VESSELS["box230" if mesh == "fine" else "box230_coarse"]
            write_rao_csv(table, out / name)
            summary[mesh] = {"file": name, **table.provenance,
                             "natural_periods_s": table.natural_periods_s()}
        (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    return summary


if __name__ == "__main__":
    cli.script_main(main)
