# Seed 002, reduced to run on 2 shared cores in minutes: the same four blocks as
# seed002_drl_hand.yaml (Table 1, Table 2, Fig. 2a/b, Fig. 2c) with tiny budgets.
# It exercises training, evaluation and reporting end to end; at 16k training steps
# per policy nothing learns to lift (see README "Seed 002" for the budget that does).
name: seed002_drl_hand_reduced
description: "Seed 002 at smoke-test scale: every block of the paper, budgets of minutes."
seed: 2
backend: sim

objects: [sphere, cuboid, ellipsoid, cylinder, can, coin, screwdriver]

policies:
  trpo_b4k:
    type: trpo-hand-v1
    params: &mlp {hidden: [32, 32], init_std: 3.0, touch: false}
    train: {objects: [sphere], params: {batch_size: 4000, total_timesteps: 8000, norm_episodes: 4}}
  trpo_sphere:   # also Table 1's larger batch
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], params: &small {batch_size: 8000, total_timesteps: 16000, norm_episodes: 4}}
  trpo_multi:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere, cuboid, ellipsoid], params: *small}
  trpo_density2:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], params: *small, randomization: {density_scale: [1.0, 2.0]}}
  trpo_density3:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], params: *small, randomization: {density_scale: [1.0, 3.0]}}
  trpo_noise:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], params: *small, randomization: {sensor_noise: 1.0}}
  trpo_noise_touch:
    type: trpo-hand-v1
    params: {hidden: [32, 32], init_std: 3.0, touch: true}
    train: {objects: [sphere], params: *small, randomization: {sensor_noise: 1.0}}

blocks:
  - name: batch_size
    policies: [trpo_b4k, trpo_sphere]
    objects: [sphere]
    trials: 5
  - name: generalization
    policies: [trpo_sphere, trpo_multi]
    objects: [cuboid, sphere, ellipsoid, cylinder, can, coin, screwdriver]
    trials: 3
  - name: density
    policies: [trpo_density2, trpo_density3]
    objects: [sphere]
    trials: 4
    conditions:
      cartesian:
        density_scale: [2.0, 2.5, 3.0]
  - name: noise
    policies: [trpo_noise, trpo_noise_touch]
    objects: [sphere]
    trials: 4
    conditions:
      cartesian:
        sensor_noise: [0.0, 1.0, 2.0]

randomization:
  pose_jitter_m: 0.04

success:
  min_prehensile: 3.0

analysis:
  comparisons:
    - {a: trpo_multi, b: trpo_sphere, test: wilcoxon, pair_by: object, blocks: [generalization]}
    - {a: trpo_density3, b: trpo_density2, test: wilcoxon, pair_by: cell, blocks: [density]}
    - {a: trpo_noise_touch, b: trpo_noise, test: wilcoxon, pair_by: cell, blocks: [noise]}

sim:
  duration_s: 4.0       # 200 control steps (the paper's 500 in the full campaign)
  control_hz: 50.0
  timestep_s: 0.004
  reward_epsilon_m: 0.07
