"""Learned agents: agent files (:mod:`.saved`), SB3 training (:mod:`.training`, :mod:`.sb3`,
:mod:`.residual`), imitation of the MPC (:mod:`.imitation`), training campaigns
(:mod:`.campaign`), RL Zoo formats (:mod:`.zoo`) and Minari datasets (:mod:`.dataset`)."""
