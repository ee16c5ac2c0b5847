# PPO with generalized state-dependent exploration (gSDE, Raffin et al. 2022) for a residual
# policy over the scheduled PD: ppo_residual.yml with use_sde (the exploration noise a
# smooth function of the state, resampled every 8 steps = 0.8 s, instead of white noise at
# every step, which the pile's 0.115 Hz mode filters away). The noise is the latent
# features (128) weighted by N(0, std^2): log_std_init -5 (std 0.0067) gives an action
# noise of about 0.04 of the action scale, the size of the PD's actions and of
# ppo_residual.yml's white noise (std 0.05).
gyro_env/MonopileCMG-v1: &monopile
  n_envs: 32
  n_timesteps: !!float 1e7
  policy: 'MlpPolicy'
  normalize: "dict(norm_obs=True, norm_reward=False)"
  n_steps: 1024
  batch_size: 4096
  n_epochs: 10
  gamma: 0.998
  gae_lambda: 0.98
  learning_rate: lin_1e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  use_sde: True
  sde_sample_freq: 8
  policy_kwargs: "dict(log_std_init=-5.0, net_arch=dict(pi=[128, 128], vf=[256, 256]))"
  env_kwargs:
    hs_range: [1.5, 2.5]
    submergence_range: [15.0, 15.0]
    wave_sensor: radar
    wave_preview_s: [1.0, 2.0, 3.0, 4.0]
    reward_baseline: pd
    reward_weights: [1.0, 0.5, 0.0, 0.0]
    max_torque_Nm: 400000.0

# the thesis' MATLAB model (weight at the reference point): the same settings
gyro_env/MonopileCMG-v0: *monopile
