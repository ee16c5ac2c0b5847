# Students of the preview MPC beyond the shipped ones (monopile-cmg campaign --campaign
# students): DAgger from the MPC with the same wave sensor (gyro_env.agents.learned.imitation), the
# wide recipe of the fair benchmark's dagger_mpc_wide (4 rounds of 64 episodes of 300 s over
# Hs 1-3 m and 3-30 m submerged, then one PPO iteration; the validation picks the best
# round or it).
#
#   monopile-cmg campaign --campaign students --only dagger_3x_cmg_wide --seeds 0 \
#       --workers 1 --root runs/students > runs/students.log 2>&1 &
seeds: [0, 1, 2]
timesteps: 16384
eval_every: 100000
configs:
  dagger_3x_cmg_wide:     # the 3x CMG (three times the spin momentum) in MonopileCMG-v1:
    algo: ppo             # the physical lever (the shipped ppo_3x_cmg is a v0 agent)
    env_kwargs: {hs_range: [1.0, 3.0], submergence_range: [3.0, 30.0], spin_momentum_scale: 3.0}
    imitation: {teacher: mpc, episodes: 64, rounds: 4}
