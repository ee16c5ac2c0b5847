# SAC for MonopileCMG-v0 (RL Zoo format; see ppo.yml).
gyro_env/MonopileCMG-v0:
  n_envs: 8
  n_timesteps: !!float 3e5
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=False)"
  learning_rate: !!float 7.3e-4
  buffer_size: 300000
  batch_size: 256
  gamma: 0.99
  tau: 0.02
  train_freq: 8
  gradient_steps: 4
  learning_starts: 10000
  policy_kwargs: "dict(log_std_init=-2.0, net_arch=[64, 64])"
  env_kwargs:
    hs_range: [1.5, 2.5]
    submergence_range: [15.0, 15.0]
    wave_sensor: true
    wave_preview_s: [1.0, 2.0, 3.0, 4.0]
