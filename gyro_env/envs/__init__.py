"""The Gymnasium environments: ``MonopileCMG-v1``/``-v0`` (:mod:`.monopile`), the 3-D
``MonopileCMG3D-v0`` (:mod:`.monopile3d`), their native vector forms (:mod:`.vector`), the
registered ids (:mod:`.registration`) and the renderer (:mod:`.rendering`)."""
