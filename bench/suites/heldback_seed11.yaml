# Held-back scenes (docs/sim.md "Validation split"), one seed, 15 s: docs/generalisation.md "The harder presets, first run".
name: heldback_seed11
deterministic: true
runs: 1
sequences:
  - {sim: walking_xyz_hard, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: walking_rpy_hard, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: walking_halfsphere_hard, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: walking_static_hard, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: sitting_xyz_hard, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: close_walkers, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: people_at_start, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: lab_walking, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: corridor_walking, seconds: 15, seed: 11, scene_seed: 21}
  - {sim: window_turn, seconds: 30, seed: 11, scene_seed: 21}
  - {sim: static_office_fr1, seconds: 15, seed: 11, scene_seed: 21}
methods: [aware]
