# The fair benchmark's training campaign (monopile-cmg campaign --campaign benchmark):
# PPO (the shipped YAML, agents/hyperparams/ppo.yml), SAC and recurrent PPO, each with and
# without the wave sensor, five training seeds each, on the physical gravity lever (the
# default), on the shipped agents' training distribution (Hs 1.5-2.5 m at 15 m, Tp over
# the DNV range). The validation set that picks each run's best checkpoint is the thesis
# sea states on validation seeds, never the test seeds. ppo_mpc_teacher starts PPO from a
# student of the preview MPC with the same sensor (gyro_env.agents.imitation). SAC and
# recurrent PPO were run for
# the committed report on shorter budgets (--timesteps 150000 / 400000; README). A first
# try on the whole task range (Hs 1-3 m, 5-25 m) fell below the PD on the validation set
# within 0.8 M steps on two seeds; a curriculum over depths is the way there (README).
seeds: [0, 1, 2, 3, 4]
timesteps: 1.5e6
eval_every: 100000
configs:
  ppo_preview:            # what the shipped agents see: elevation, its rate, 1-4 s preview
    algo: ppo
  ppo_blind:              # no wave sensor: the PD's information
    algo: ppo
    env_kwargs: {wave_sensor: false, wave_preview_s: []}
  ppo_mpc_teacher:        # the preview MPC as teacher: DAgger (3 rounds of 32 episodes of
    algo: ppo             # 300 s), a 0.1 M-step critic warm-up, then PPO fine-tuning
    timesteps: 3e5
    imitation: {teacher: mpc, episodes: 32, rounds: 3, critic_warmup: 100000}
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
