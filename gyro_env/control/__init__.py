"""Control design on the linear models: the linearized plant, PD tuning and the ring gains
(:mod:`.linear`), and the structured QP of the preview MPC (:mod:`.riccati_qp`)."""
