"""The engine: one stepping loop (:mod:`.engine`) over model objects (:mod:`.models`: the
planar and the spatial pile), their compiled kernels (:mod:`.kernels2d`, :mod:`.kernels3d`)
and the observation layout (:mod:`.observation`)."""
