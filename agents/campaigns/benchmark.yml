# The fair benchmark's training campaign (monopile-cmg campaign --campaign benchmark):
# PPO (the shipped YAML, agents/hyperparams/ppo.yml), SAC and recurrent PPO, each with and
# without the wave sensor, five training seeds each, on the physical gravity lever (the
# default), on the shipped agents' training distribution (Hs 1.5-2.5 m at 15 m, Tp over
# the DNV range). The validation set that picks each run's best checkpoint is the thesis
# sea states on validation seeds, never the test seeds. dagger_mpc_wide is a student of the
# preview MPC with the same sensor (gyro_env.agents.learned.imitation), trained over the tasks'
# depths and sea states. SAC and recurrent PPO were run for
# the committed report on shorter budgets (--timesteps 150000 / 400000; docs/benchmark.md). A first
# try on the whole task range (Hs 1-3 m, 5-25 m) fell below the PD on the validation set
# within 0.8 M steps on two seeds; a curriculum over depths is the way there (docs/evaluation.md).
seeds: [0, 1, 2, 3, 4]
timesteps: 1.5e6
eval_every: 100000
configs:
  ppo_preview:            # what the shipped agents see: elevation, its rate, 1-4 s preview
    algo: ppo
  ppo_blind:              # no wave sensor: the PD's information
    algo: ppo
    env_kwargs: {wave_sensor: false, wave_preview_s: []}
  dagger_mpc_wide:        # the preview MPC as teacher: DAgger, 4 rounds of 64 episodes of
    algo: ppo             # 300 s over the tasks' range (Hs 1-3 m, 3-30 m), then one PPO
    timesteps: 16384      # iteration (the validation picks the best round or it)
    env_kwargs: {hs_range: [1.0, 3.0], submergence_range: [3.0, 30.0]}
    imitation: {teacher: mpc, episodes: 64, rounds: 4}
  dagger_preview0:        # students along the value-of-preview curve, at 15 m (the YAML's
    algo: ppo             # sea states): the elevation and its rate only ...
    timesteps: 16384
    env_kwargs: {wave_preview_s: []}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  dagger_preview16:       # ... and a 16 s preview (16 samples, 1 s apart)
    algo: ppo
    timesteps: 16384
    env_kwargs: {wave_preview_s: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  dagger_3x:              # the 3x CMG's student (the MPC with the 3x CMG as teacher)
    algo: ppo
    timesteps: 16384
    env_kwargs: {spin_momentum_scale: 3.0}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  sac_preview:            # SAC (agents/hyperparams/sac.yml: 8 envs, 4e5 steps by default)
    algo: sac
    timesteps: 4e5
  sac_blind:
    algo: sac
    timesteps: 4e5
    env_kwargs: {wave_sensor: false, wave_preview_s: []}
  rppo_preview:           # recurrent PPO (sb3-contrib; agents/hyperparams/recurrentppo.yml)
    algo: recurrentppo
    timesteps: 1e6
  rppo_blind:
    algo: recurrentppo
    timesteps: 1e6
    env_kwargs: {wave_sensor: false, wave_preview_s: []}
