# Seed 001 reduced to run on 2 shared cores in minutes: the paper's 2 x 3 sweep
# ({Q-learning, SARSA} x gamma {0.1, 0.3, 0.5}, initialised from the glove
# demonstrations) against the fixed-torque baseline on the four objects, plus the
# tactile DCNN trained by qlearning_g05. Budgets: one demonstration per operator
# and object (32 per policy), 15 learning epochs, 6 trials per cell. The
# full-scale version is campaigns/seed001_rlmp.yaml; the paper's figures are in
# campaigns/seed001_reference.yaml.
name: seed001_rlmp_reduced
description: "Seed 001 at smoke-test scale: the 2 x 3 RL sweep, the fixed-torque baseline, the DCNN."
seed: 1
backend: sim

objects:
  rubber_doll:
  elastic_ball:
  plastic_cup:
  paper_cup:

policies:
  qlearning_g01: {type: rlmp-qlearning-v1, params: {gamma: 0.1, epsilon: 0.4, alpha: 0.2}, train: &small {objects: &four [rubber_doll, elastic_ball, plastic_cup, paper_cup], params: {operators: 8, demos_per_operator: 1, epochs: 15, checkpoint_every: 5}}}
  qlearning_g03: {type: rlmp-qlearning-v1, params: {gamma: 0.3, epsilon: 0.4, alpha: 0.2}, train: *small}
  qlearning_g05:
    type: rlmp-qlearning-v1
    params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2}
    train: {objects: *four, params: {operators: 8, demos_per_operator: 1, epochs: 15, checkpoint_every: 5, dcnn_grasps: 8}}
  sarsa_g01: {type: rlmp-sarsa-v1, params: {gamma: 0.1, epsilon: 0.4, alpha: 0.2}, train: *small}
  sarsa_g03: {type: rlmp-sarsa-v1, params: {gamma: 0.3, epsilon: 0.4, alpha: 0.2}, train: *small}
  sarsa_g05: {type: rlmp-sarsa-v1, params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2}, train: *small}
  fixed_torque: {type: rlmp-fixed-torque-v1, train: &demos {objects: *four, params: {operators: 8, demos_per_operator: 1, epochs: 0}}}
  # The ablation of the learning: each object's own demonstrated mean torque, held fixed.
  fixed_torque_per_object: {type: rlmp-fixed-torque-v1, params: {per_object: true}, train: *demos}

blocks:
  - name: rl
    policies: [qlearning_g01, qlearning_g03, qlearning_g05, sarsa_g01, sarsa_g03, sarsa_g05, fixed_torque,
               fixed_torque_per_object]
    objects: [rubber_doll, elastic_ball, plastic_cup, paper_cup]
    trials: 6

randomization:
  mass_variation: 0.1
  size_variation: 0.05
  pose_jitter_m: 0.003

success:
  min_prehensile: 4.0
  min_quality: 3.0

analysis:
  comparisons:
    - {a: qlearning_g05, b: fixed_torque, test: mcnemar, pair_by: cell}
    - {a: sarsa_g05, b: fixed_torque, test: mcnemar, pair_by: cell}
    - {a: qlearning_g05, b: sarsa_g05, test: mcnemar, pair_by: cell}
    - {a: qlearning_g05, b: fixed_torque_per_object, test: mcnemar, pair_by: cell}
