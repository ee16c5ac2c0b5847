"""The classical controllers: the controller interface and the PD family, LQR, the passive
and locked CMG (:mod:`.controllers`), and the preview MPC (:mod:`.mpc`)."""
