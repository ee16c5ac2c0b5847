algo: ppo
env_id: gyro_env/MonopileCMG-v1
seed: 0
n_envs: 32
n_timesteps: 16384
normalize:
  norm_obs: true
  norm_reward: false
policy: MlpPolicy
policy_kwargs: dict(log_std_init=-1.5, net_arch=dict(pi=[128, 128], vf=[128, 128]))
env_kwargs:
  gravity_lever: steel_cg
  hs_range:
  - 1.0
  - 3.0
  submergence_range:
  - 3.0
  - 30.0
  wave_sensor: true
  wave_preview_s:
  - 1.0
  - 2.0
  - 3.0
  - 4.0
  reward_baseline: pd
  reward_weights:
  - 1.0
  - 0.5
  - 0.0
  - 0.0
  max_torque_Nm: 400000.0
  spin_momentum_scale: 3.0
residual: null
hyperparams:
  n_steps: 512
  batch_size: 2048
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.98
  learning_rate: 0.0001
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
conf_file: agents/hyperparams/ppo.yml   # (the package copy the run read)
validation:
  tps:
  - 5.0
  - 6.5
  - 8.0
  seed_base: 1073751824
  hs: 2.0
  submergence_m: 15.0
  episode_s: 300.0
