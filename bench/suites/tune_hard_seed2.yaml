# Tuning split (seed 2, scene seed 2), the harder presets: docs/generalisation.md "The harder presets, first run".
name: tune_hard_seed2
deterministic: true
runs: 1
sequences:
  - {sim: close_walkers, seconds: 15, seed: 2, scene_seed: 2}
  - {sim: people_at_start, seconds: 15, seed: 2, scene_seed: 2}
  - {sim: walking_xyz_hard, seconds: 15, seed: 2, scene_seed: 2}
  - {sim: window_turn, seconds: 30, seed: 2, scene_seed: 2}
  - {sim: static_office_fr1, seconds: 15, seed: 2, scene_seed: 2}
  - {sim: sitting_xyz_hard, seconds: 15, seed: 2, scene_seed: 2}
methods: [aware, oracle]
