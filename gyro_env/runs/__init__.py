"""Whole runs for statistics: the 2-D and 3-D runs (:mod:`.simulation`, :mod:`.simulation3d`),
their statistics (:mod:`.statistics`: MPM, spectra) and the clairvoyant bound (:mod:`.bound`)."""
