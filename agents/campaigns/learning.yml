# RL without a teacher (monopile-cmg campaign --campaign learning): recipes that should learn
# to use the wave sensor's preview on their own, each screened on 3 seeds, the radar's 4 s
# preview (the realistic sensor), trained on the shipped agents' sea states at 15 m and
# validated on the thesis sea states. Long runs: a killed run continues from its last
# checkpoint when the campaign is started again with the same --root (run it in the
# background with a log; one worker per core).
#
#   monopile-cmg campaign --campaign learning --only residual_ppo_radar4 --workers 1 \
#       --root runs/learning > runs/learning.log 2>&1 &
seeds: [0, 1, 2]
timesteps: 1e7
eval_every: 200000
configs:
  residual_ppo_radar4:     # PPO as a correction to the scheduled PD (action = PD + policy),
    algo: ppo              # gamma 0.998 (a 50 s horizon), 10 M steps
    conf_file: ../hyperparams/ppo_residual.yml
    residual: {base: pd_scheduled, scale: 1.0}
  ppo_radar4:              # the same PPO without the residual (the control: from scratch)
    algo: ppo
    conf_file: ../hyperparams/ppo_residual.yml
  residual_ppo_radar4_sde: # the residual recipe with gSDE (smooth exploration, 0.8 s)
    algo: ppo
    conf_file: ../hyperparams/ppo_residual_sde.yml
    residual: {base: pd_scheduled, scale: 1.0}
