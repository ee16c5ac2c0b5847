# Students of the preview MPC with the radar's predicted preview (gyro_env.sea.prediction):
# the value-of-preview curve with a realistic wave sensor. The recipe of the exact-preview
# curve's students in benchmark.yml (dagger_preview0/16: DAgger from the MPC, 3 rounds of 48
# episodes of 300 s on the shipped agents' training distribution at 15 m, then one PPO
# iteration; the validation picks the best), the teacher reading the same radar predictions
# as the student. Previews beyond 16 s sampled every 2 s (the MPC curve's layout,
# gyro_env.agents.studies.fair_benchmark.preview_layout). The teacher's time sets the cost: per student,
# on one of the 2 cores while the other trains too, ~3 min at 8 s, ~5 at 30 s, ~10 at 60 s
# with the stage-wise QP solver (with Clarabel: ~12 min at 4 s, ~15 at 16 s, ~45 at 60 s).
# Run one configuration at a time with --only; parallel runs need a --root each
# (fair-benchmark --campaign-root takes them all).
seeds: [0, 1, 2, 3, 4]
timesteps: 16384
eval_every: 100000
configs:
  dagger_radar4:
    algo: ppo
    env_kwargs: {wave_sensor: radar, wave_preview_s: [1, 2, 3, 4]}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  dagger_radar8:
    algo: ppo
    env_kwargs: {wave_sensor: radar, wave_preview_s: [1, 2, 3, 4, 5, 6, 7, 8]}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  dagger_radar16:
    algo: ppo
    env_kwargs: {wave_sensor: radar, wave_preview_s: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  dagger_radar30:
    algo: ppo
    env_kwargs: {wave_sensor: radar, wave_preview_s: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 18, 20, 22, 24, 26, 28, 30]}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  dagger_radar60:
    algo: ppo
    env_kwargs: {wave_sensor: radar, wave_preview_s: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40, 42, 44, 46, 48, 50, 52, 54, 56, 58, 60]}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  dagger_buoy60:
    algo: ppo
    env_kwargs: {wave_sensor: buoy, wave_preview_s: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36, 38, 40, 42, 44, 46, 48, 50, 52, 54, 56, 58, 60]}
    imitation: {teacher: mpc, episodes: 48, rounds: 3}
  dagger_radar4_wide:     # the 4 s radar student over the tasks' range (the recipe of
    algo: ppo             # benchmark.yml's dagger_mpc_wide: 4 rounds of 64 episodes over
    env_kwargs: {wave_sensor: radar, wave_preview_s: [1, 2, 3, 4], hs_range: [1.0, 3.0], submergence_range: [3.0, 30.0]}
    imitation: {teacher: mpc, episodes: 64, rounds: 4}   # Hs 1-3 m, 3-30 m; ~7 min a seed)
  dagger_radar8_wide:     # the wide recipe at the radar's longer previews: within 1 % of
    algo: ppo             # the same-sensor MPC at 8-60 s is the target
    env_kwargs: {wave_sensor: radar, wave_preview_s: [1, 2, 3, 4, 5, 6, 7, 8], hs_range: [1.0, 3.0], submergence_range: [3.0, 30.0]}
    imitation: {teacher: mpc, episodes: 64, rounds: 4}
  dagger_radar16_wide:
    algo: ppo
    env_kwargs: {wave_sensor: radar, wave_preview_s: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16], hs_range: [1.0, 3.0], submergence_range: [3.0, 30.0]}
    imitation: {teacher: mpc, episodes: 64, rounds: 4}
