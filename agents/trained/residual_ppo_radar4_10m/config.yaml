algo: ppo
env_id: gyro_env/MonopileCMG-v1
seed: 3
n_envs: 32
n_timesteps: 10000000
normalize:
  norm_obs: true
  norm_reward: false
policy: MlpPolicy
policy_kwargs: dict(log_std_init=-3.0, net_arch=dict(pi=[128, 128], vf=[256, 256]))
env_kwargs:
  gravity_lever: steel_cg
  hs_range:
  - 1.5
  - 2.5
  submergence_range:
  - 15.0
  - 15.0
  wave_sensor: radar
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
residual:
  base: pd_scheduled
  scale: 1.0
hyperparams:
  n_steps: 1024
  batch_size: 4096
  n_epochs: 10
  gamma: 0.998
  gae_lambda: 0.98
  learning_rate: lin_1e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
conf_file: /work/train/.venv/lib/python3.11/site-packages/gyro_env/agents/hyperparams/ppo_residual.yml
validation:
  tps:
  - 5.0
  - 6.5
  - 8.0
  seed_base: 1073751824
  hs: 2.0
  submergence_m: 15.0
  episode_s: 300.0
