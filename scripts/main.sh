#!/usr/bin/env bash
# Set up (if needed) and run the main job: the fair benchmark's headline -- the shipped
# thesis-CMG agents (PPO, the preview MPC's DAgger student, and the residual PPO trained
# without a teacher on the radar's 4 s) against the classical
# controllers with the same wave information (the
# PD, the PD scheduled by submergence, LQR, the preview MPC without and with the agent's
# sensor) and the clairvoyant bound, on the thesis sweep (Hs 2 m, 15 m, Tp 5-8 s) with a
# held-out wave seed per sea state. Writes results/main/ (report.md, results.json, PNGs).
# Extra arguments go to `monopile-cmg fair-benchmark` (e.g. --seeds 2, --tasks thesis depths).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$PWD/.numba_cache}
exec .venv/bin/monopile-cmg fair-benchmark --agent ppo_thesis_cmg --agent mpc_student_thesis_cmg \
    --agent residual_ppo_radar4 \
    --tasks thesis --seeds 1 \
    --no-preview-curve --out results/main "$@"
