"""The sea: spectra (:mod:`.spectra`), wave trains and their kinematics (:mod:`.waves`),
the running synthesis (:mod:`.synthesis`), the wave sensors' prediction (:mod:`.prediction`),
the load forecast (:mod:`.forecast`), site climates (:mod:`.climate`) and hindcast records
(:mod:`.records`)."""
