# Tuning split, the 14 cells of docs/generalisation.md "Predicted poses": the harder walking presets on seeds 1 and 3
# (and walking_rpy_hard, walking_static_hard on seed 2), 15 s, the real detector. Tune here, report held back.
name: tune_split_14
deterministic: true
runs: 1
sequences:
  - {sim: walking_xyz_hard, seconds: 15, seed: 1, scene_seed: 1}
  - {sim: walking_xyz_hard, seconds: 15, seed: 3, scene_seed: 3}
  - {sim: walking_rpy_hard, seconds: 15, seed: 1, scene_seed: 1}
  - {sim: walking_rpy_hard, seconds: 15, seed: 2, scene_seed: 2}
  - {sim: walking_rpy_hard, seconds: 15, seed: 3, scene_seed: 3}
  - {sim: walking_static_hard, seconds: 15, seed: 1, scene_seed: 1}
  - {sim: walking_static_hard, seconds: 15, seed: 2, scene_seed: 2}
  - {sim: walking_static_hard, seconds: 15, seed: 3, scene_seed: 3}
  - {sim: close_walkers, seconds: 15, seed: 1, scene_seed: 1}
  - {sim: close_walkers, seconds: 15, seed: 3, scene_seed: 3}
  - {sim: people_at_start, seconds: 15, seed: 1, scene_seed: 1}
  - {sim: people_at_start, seconds: 15, seed: 3, scene_seed: 3}
  - {sim: lab_walking, seconds: 15, seed: 1, scene_seed: 1}
  - {sim: lab_walking, seconds: 15, seed: 3, scene_seed: 3}
methods: [aware]
