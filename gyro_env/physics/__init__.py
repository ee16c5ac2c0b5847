"""The physics of the hanging pile: the 2-D pile with its CMG (:mod:`.dynamics`), the
hydrodynamic loads (:mod:`.hydro`), the winch (:mod:`.lowering`) and the 3-D model
(:mod:`.model3d`, its equations derived by :mod:`.derive3d` into :mod:`._eom3d`)."""
