"""The wave-seed policy: which seeds training draws and which are kept for evaluation.

Resets draw wave seeds from :data:`TRAINING_SEEDS` (``[0, 2^30)``); evaluation, workability,
the bound and the agents' validation use seeds from :data:`HELD_OUT_SEED_BASE` (``2^30``) on,
which training never sees (validation: ``2^30 + 10000`` on, apart from the test seeds).
Seeds are integers in ``[0, 2^63)``, stored and reported exactly.
"""

__all__ = ["TRAINING_SEEDS", "HELD_OUT_SEED_BASE", "VALIDATION_SEED_BASE"]

TRAINING_SEEDS = (0, 2 ** 30)            # wave seeds drawn at reset; evaluation uses others
HELD_OUT_SEED_BASE = 2 ** 30             # first wave seed never drawn in training
VALIDATION_SEED_BASE = 2 ** 30 + 10_000  # the training's validation set, apart from the tests
