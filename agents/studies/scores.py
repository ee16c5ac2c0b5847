"""Scores of controllers over training seeds, the way RL results should be reported
(Agarwal et al., "Deep RL at the edge of the statistical precipice", NeurIPS 2021).

* :func:`normalized_score` -- ``(MPM_locked - MPM) / (MPM_locked - MPM_bound)`` per case:
  0 is the locked CMG, 1 the clairvoyant bound (the best any controller could do).
* :func:`iqm` -- the interquartile mean over all (run, case) scores: the mean of the middle
  50 % (``scipy.stats.trim_mean``), robust to one bad seed yet using half the data.
* :func:`stratified_bootstrap_ci` -- a percentile interval of a statistic by resampling the
  runs with replacement *within each case* (stratified: every case keeps its weight), as
  rliable does. (rliable itself is not a dependency: its pinned ``arch < 8`` fails to import
  beside pandas 3.)
* :func:`performance_profile` -- the fraction of (run, case) scores above each threshold.

A score matrix is ``(n_runs, n_cases)``: one row per training seed, one column per case.
"""

from __future__ import annotations

import numpy as np
from scipy import stats as sstats

__all__ = ["normalized_score", "iqm", "stratified_bootstrap_ci", "performance_profile"]


def normalized_score(mpm, mpm_locked, mpm_bound) -> np.ndarray:
    """0 = locked CMG, 1 = clairvoyant bound, per case (arrays broadcast)."""
    lo, bo = np.asarray(mpm_locked, float), np.asarray(mpm_bound, float)
    return (lo - np.asarray(mpm, float)) / (lo - bo)


def iqm(scores) -> float:
    """Interquartile mean of all entries (25 % trimmed from each end)."""
    x = np.asarray(scores, float).ravel()
    if x.size == 0:
        raise ValueError("no scores")
    return float(sstats.trim_mean(x, 0.25))


def stratified_bootstrap_ci(scores, statistic=iqm, *, reps: int = 2000, level: float = 0.95,
                            seed: int = 0) -> tuple[float, float]:
    """Percentile interval of ``statistic`` over a ``(n_runs, n_cases)`` matrix: each
    replicate draws ``n_runs`` runs with replacement independently for every case. One run
    gives a zero-width interval (nothing to resample)."""
    x = np.asarray(scores, float)
    if x.ndim != 2 or x.size == 0:
        raise ValueError(f"scores must be a non-empty (runs, cases) matrix; got shape {x.shape}")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must be within (0, 1); got {level!r}")
    n_runs, n_cases = x.shape
    rng = np.random.default_rng(seed)
    cols = np.arange(n_cases)
    reps_vals = np.empty(reps)
    for r in range(reps):
        rows = rng.integers(0, n_runs, size=(n_runs, n_cases))
        reps_vals[r] = statistic(x[rows, cols])
    a = (1.0 - level) / 2.0
    lo, hi = np.quantile(reps_vals, [a, 1.0 - a])
    return float(lo), float(hi)


def performance_profile(scores, thresholds) -> np.ndarray:
    """Fraction of all (run, case) scores above each threshold."""
    x = np.asarray(scores, float).ravel()
    t = np.asarray(thresholds, float)
    return (x[None, :] > t[:, None]).mean(axis=1)
