#!/usr/bin/env bash
# Set up (if needed) and run the main job: the shipped thesis-CMG agent against the
# baselines (locked, passive, PD, PD capped) and the clairvoyant bound, on the thesis sweep
# (Hs 2 m, 15 m, Tp 5-8 s) with held-out wave seeds. Writes results/main/ (report.md,
# summary.json, PNGs). Extra arguments go to `monopile-cmg evaluate` (e.g. --duration 10800).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$PWD/.numba_cache}
exec .venv/bin/monopile-cmg evaluate --agent ppo_thesis_cmg --bound \
    --seeds 2 --duration 1200 --out results/main "$@"
