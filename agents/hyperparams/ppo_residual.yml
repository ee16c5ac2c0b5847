# PPO for a residual policy over the scheduled PD (monopile-cmg train --residual
# pd_scheduled; gyro_env.agents.learned.residual): the env gets clip(PD + scale * policy, -1, 1), so
# the first policy is the PD. RL Zoo format (RL Zoo's own trainer has no residual option:
# use monopile-cmg train or a campaign). What differs from ppo.yml, and why:
# * gamma 0.998, gae_lambda 0.98: the return's horizon 1 / (1 - gamma) = 500 steps = 50 s,
#   about six pile periods (8.7 s), so a correction's effect on later swings is credited;
# * log_std_init -3 (std 0.05 of the action scale, the PD's own size): exploration around
#   the PD instead of drowning it (the PD's actions are 0.01-0.03 of max_torque_Nm);
# * 1024 steps per env and rollout (102 s of each of 32 episodes), batches of 4096.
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
  policy_kwargs: "dict(log_std_init=-3.0, net_arch=dict(pi=[128, 128], vf=[256, 256]))"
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
