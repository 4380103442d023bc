# Seed 001 reduced to run on 2 shared cores in minutes: the paper's 2 x 3 sweep
# ({Q-learning, SARSA} x gamma {0.1, 0.3, 0.5}, initialised from the glove
# demonstrations) against the fixed-torque baseline (the demonstrations' mean torque
# over all objects) and its per-object ablation on the four objects, plus the tactile
# DCNN (trained by `qlearning_g05_dcnn`: the same training as qlearning[gamma=0.5] plus the
# DCNN stage), all on the five-fingered hand with 5x5 fingertip pads. Budgets: two
# demonstrations per operator and object (64 per policy),
# 15 learning epochs, 6 trials per cell. The full-scale version is
# campaigns/seed001_rlmp.yaml; the paper's figures: campaigns/reference/seed001_rlmp.yaml.
name: seed001_rlmp_reduced
description: "Seed 001 at smoke-test scale: the 2 x 3 RL sweep, the fixed-torque baselines, the DCNN."
seed: 1
backend: sim

objects:
  rubber_doll:
  elastic_ball:
  plastic_cup:
  paper_cup:

policies:
  qlearning:
    type: rlmp-qlearning-v1
    params: {epsilon: 0.4, alpha: 0.2}
    train: &small {objects: &four [rubber_doll, elastic_ball, plastic_cup, paper_cup], params: {operators: 8, demos_per_operator: 2, total_timesteps: 15, checkpoint_every: 5}}
    sweep: {params.gamma: [0.1, 0.3, 0.5]}
  sarsa:
    type: rlmp-sarsa-v1
    params: {epsilon: 0.4, alpha: 0.2}
    train: *small
    sweep: {params.gamma: [0.1, 0.3, 0.5]}
  qlearning_g05_dcnn:
    type: rlmp-qlearning-v1
    params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2}
    train: {objects: *four, params: {operators: 8, demos_per_operator: 2, total_timesteps: 15, checkpoint_every: 5, dcnn_grasps: 8}}
  fixed_torque: {type: rlmp-fixed-torque-v1, train: &demos {objects: *four, params: {operators: 8, demos_per_operator: 2, total_timesteps: 1}}}
  # The ablation of the learning: each object's own demonstrated mean torque, held fixed.
  fixed_torque_per_object: {type: rlmp-fixed-torque-v1, params: {per_object: true}, train: *demos}

blocks:
  - name: rl
    policies: [qlearning, sarsa, qlearning_g05_dcnn, fixed_torque, fixed_torque_per_object]
    objects: [rubber_doll, elastic_ball, plastic_cup, paper_cup]
    trials: 6

# The five-fingered hand's side grasp comes from further than the produce hand's top
# grasp, and its arm lags: a longer approach (and a 7 s trial) lets it arrive before closing.
sim:
  duration_s: 7.0
  plan: {timing: {approach: 1.8}}

randomization:
  mass_variation: 0.1
  size_variation: 0.05
  pose_jitter_m: 0.003

success:
  min_prehensile: 4.0
  min_quality: 3.0

analysis:
  comparisons:   # sweep variants (qlearning[gamma=0.5]...) are compared with `graspcamp report --compare`
    - {a: qlearning_g05_dcnn, b: fixed_torque, test: mcnemar, pair_by: cell}
    - {a: qlearning_g05_dcnn, b: fixed_torque_per_object, test: mcnemar, pair_by: cell}
    - {a: fixed_torque_per_object, b: fixed_torque, test: mcnemar, pair_by: cell}
