# Seed 002, at the paper's scale ("Investigating Deep Reinforcement Learning for
# Grasping Objects with an Anthropomorphic Hand"): TRPO from scratch on the
# five-finger hand (workers/sim/five_finger), 16 position actuators, 19 touch sensors.
#   batch_size      Table 1: batch 40k / 60k / 80k / 120k x 3 training seeds, average
#                   episode return (mean +- std over seeds)
#   generalization  Table 2: trained on the sphere vs on sphere + cuboid + ellipsoid,
#                   success per object on ~125 episodes each
#   density         Fig. 2a/b: trained with density 1-2 vs 1-3, tested at 2-3
#                   (return and average grip force vs density)
#   noise           Fig. 2c: trained with noise sigma 1, with and without touch,
#                   tested at noise 0-2 (return vs noise)
# The paper's numbers ship beside it: campaigns/reference/seed002_drl_hand.yaml.
# A lab-cluster campaign (about 345 M training steps, see BENCHMARKS.md for the
# wall time on N cores); campaigns/seed002_drl_hand_reduced.yaml runs here.
#
# Budget assumption (the paper gives batch sizes, not iterations): 250 TRPO updates
# per policy, so total_timesteps = 250 x batch_size ("performance scaled linearly
# with the number of trajectories TRPO saw").
name: seed002_drl_hand
description: "TRPO grasping with a 16-actuator hand: batch size, object generalization, density and sensor-noise robustness."
seed: 2
backend: sim

objects: [sphere, cuboid, ellipsoid, cylinder, can, coin, screwdriver]

policies:
  # Table 1: batch size x 3 seeds (the 80k seed-0 run is the same job as trpo_sphere).
  trpo_b40k_s0: &b40k
    type: trpo-hand-v1
    params: &mlp {hidden: [32, 32], init_std: 3.0, touch: false}
    train: {objects: [sphere], seed: 0, params: &p40k {batch_size: 40000, total_timesteps: 10000000, norm_episodes: 1000}}
  trpo_b40k_s1: {<<: *b40k, train: {objects: [sphere], seed: 1, params: *p40k}}
  trpo_b40k_s2: {<<: *b40k, train: {objects: [sphere], seed: 2, params: *p40k}}
  trpo_b60k_s0: &b60k
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], seed: 0, params: &p60k {batch_size: 60000, total_timesteps: 15000000, norm_episodes: 1000}}
  trpo_b60k_s1: {<<: *b60k, train: {objects: [sphere], seed: 1, params: *p60k}}
  trpo_b60k_s2: {<<: *b60k, train: {objects: [sphere], seed: 2, params: *p60k}}
  trpo_b80k_s0: &b80k
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], seed: 0, params: &p80k {batch_size: 80000, total_timesteps: 20000000, norm_episodes: 1000}}
  trpo_b80k_s1: {<<: *b80k, train: {objects: [sphere], seed: 1, params: *p80k}}
  trpo_b80k_s2: {<<: *b80k, train: {objects: [sphere], seed: 2, params: *p80k}}
  trpo_b120k_s0: &b120k
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], seed: 0, params: &p120k {batch_size: 120000, total_timesteps: 30000000, norm_episodes: 1000}}
  trpo_b120k_s1: {<<: *b120k, train: {objects: [sphere], seed: 1, params: *p120k}}
  trpo_b120k_s2: {<<: *b120k, train: {objects: [sphere], seed: 2, params: *p120k}}
  # Table 2 and Fig. 2: batch 80k.
  trpo_sphere:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], params: *p80k}
  trpo_multi:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere, cuboid, ellipsoid], params: *p80k}
  trpo_density2:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], params: *p80k, randomization: {density_scale: [1.0, 2.0]}}
  trpo_density3:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], params: *p80k, randomization: {density_scale: [1.0, 3.0]}}
  trpo_noise:
    type: trpo-hand-v1
    params: *mlp
    train: {objects: [sphere], params: *p80k, randomization: {sensor_noise: 1.0}}
  trpo_noise_touch:
    type: trpo-hand-v1
    params: {hidden: [32, 32], init_std: 3.0, touch: true}
    train: {objects: [sphere], params: *p80k, randomization: {sensor_noise: 1.0}}

blocks:
  - name: batch_size
    description: "Table 1: average episode return per batch size (mean +- std over 3 seeds)."
    policies: [trpo_b40k_s0, trpo_b40k_s1, trpo_b40k_s2, trpo_b60k_s0, trpo_b60k_s1, trpo_b60k_s2,
               trpo_b80k_s0, trpo_b80k_s1, trpo_b80k_s2, trpo_b120k_s0, trpo_b120k_s1, trpo_b120k_s2]
    objects: [sphere]
    trials: 100
  - name: generalization
    description: "Table 2: success per object, trained on the sphere vs on three objects."
    policies: [trpo_sphere, trpo_multi]
    objects: [cuboid, sphere, ellipsoid, cylinder, can, coin, screwdriver]
    trials: 125
  - name: density
    description: "Fig. 2a/b: return and grip force vs density (tested at 2-3)."
    policies: [trpo_density2, trpo_density3]
    objects: [sphere]
    trials: 200
    conditions:
      cartesian:
        density_scale: [2.0, 2.25, 2.5, 2.75, 3.0]
  - name: noise
    description: "Fig. 2c: return vs observation noise sigma (0-2), with and without touch."
    policies: [trpo_noise, trpo_noise_touch]
    objects: [sphere]
    trials: 200
    conditions:
      cartesian:
        sensor_noise: [0.0, 0.5, 1.0, 1.5, 2.0]

randomization:
  pose_jitter_m: 0.04   # the object's position varies (the env's default, stated here)

success:
  min_prehensile: 3.0   # lifted clear (5 cm) and still held at the episode's end (workers/sim/five_finger/runner.py)

analysis:
  comparisons:
    - {a: trpo_multi, b: trpo_sphere, test: wilcoxon, pair_by: object, blocks: [generalization]}
    - {a: trpo_density3, b: trpo_density2, test: wilcoxon, pair_by: cell, blocks: [density]}
    - {a: trpo_noise_touch, b: trpo_noise, test: wilcoxon, pair_by: cell, blocks: [noise]}

sim:
  duration_s: 10.0      # 500 control steps at 50 Hz: the paper's episode
  control_hz: 50.0
  timestep_s: 0.004
  reward_epsilon_m: 0.07  # two sphere radii, as the paper's 0.15
