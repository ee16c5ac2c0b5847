"""The studies: evaluation of controllers (:mod:`.evaluation`), the fair benchmark
(:mod:`.fair_benchmark`, :mod:`.scores`), workability (:mod:`.workability`), operability
(:mod:`.operability`, :mod:`.operability_report`, :mod:`.task_cache`) and the CMG's power
(:mod:`.cmg_power`)."""
