# PPO for MonopileCMG-v0 (RL Zoo format: also read by `python -m rl_zoo3.train --algo ppo
# --gym-packages gyro_env --env gyro_env/MonopileCMG-v0 --conf-file agents/hyperparams/ppo.yml`).
# Sea states around the evaluation sweep (Hs 2 m, 15 m, Tp over the DNV range), the
# physical CMG, and the idealized wave sensor with a 1-4 s preview.
gyro_env/MonopileCMG-v0:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=True)"
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  env_kwargs:
    hs_range: [1.5, 2.5]
    submergence_range: [15.0, 15.0]
    wave_sensor: true
    wave_preview_s: [1.0, 2.0, 3.0, 4.0]
