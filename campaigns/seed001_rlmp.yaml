# Seed 001 ("Human-like Dexterous Grasping Through Reinforcement Learning and
# Multimodal Perception", Sec. 4.3-4.4) at the paper's scale.
#
# Every RL policy first records glove demonstrations in the sim (eight operators x
# 10 per object, Sec. 4.3: "over 10 trials"), learns its standard-grasp band and
# initial torque from them, then refines a per-object 3x3 Q-table online over
# `epochs` traversals of the four objects (workers/policies/rlmp.py).
#
# - Fig. 8: {Q-learning, SARSA} x gamma {0.1, 0.3, 0.5} x initial table {Q1, Q2}
#   (the paper's hand-set matrices): twelve trainings whose per-epoch mean_q / max_dq
#   are the learning curves of the report.
# - The same 2 x 3 sweep initialised from the demonstrations (the paper's Sec. 4.3
#   "initial Q-table by integrating demonstration data"), graded on the four objects
#   against the fixed-torque baseline (the demonstrations' mean torque, no learning).
#   A crushed cup or a deformed toy (quality < 3) is a failed grasp.
# - Sec. 4.4: qlearning_g05 also trains the tactile DCNN on snapshots of 50 greedy
#   grasps per object (held-out grasps, accuracy / confusion / P-R in its artifact).
# The paper's published figures: campaigns/seed001_reference.yaml.
# Cost (measured on this machine, see README "Seed 001"): ~0.3 s per simulated grasp,
# 320 demonstrations + 100 x 4 episodes per training = ~4 min per policy on one core.
name: seed001_rlmp
description: Tactile RL (Q-learning / SARSA, three discount factors) on four objects, glove demonstrations, tactile DCNN.
seed: 1
backend: sim

objects:
  rubber_doll:
  elastic_ball:
  plastic_cup:
  paper_cup:

policies:
  # Fig. 8: the paper's Q1 / Q2 initial tables.
  ql_g01_q1: {type: rlmp-qlearning-v1, params: {gamma: 0.1, epsilon: 0.4, alpha: 0.2, q_init: Q1}, train: &paper {objects: &four [rubber_doll, elastic_ball, plastic_cup, paper_cup], params: {operators: 8, demos_per_operator: 10, epochs: 100, checkpoint_every: 10}}}
  ql_g03_q1: {type: rlmp-qlearning-v1, params: {gamma: 0.3, epsilon: 0.4, alpha: 0.2, q_init: Q1}, train: *paper}
  ql_g05_q1: {type: rlmp-qlearning-v1, params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2, q_init: Q1}, train: *paper}
  ql_g01_q2: {type: rlmp-qlearning-v1, params: {gamma: 0.1, epsilon: 0.4, alpha: 0.2, q_init: Q2}, train: *paper}
  ql_g03_q2: {type: rlmp-qlearning-v1, params: {gamma: 0.3, epsilon: 0.4, alpha: 0.2, q_init: Q2}, train: *paper}
  ql_g05_q2: {type: rlmp-qlearning-v1, params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2, q_init: Q2}, train: *paper}
  sarsa_g01_q1: {type: rlmp-sarsa-v1, params: {gamma: 0.1, epsilon: 0.4, alpha: 0.2, q_init: Q1}, train: *paper}
  sarsa_g03_q1: {type: rlmp-sarsa-v1, params: {gamma: 0.3, epsilon: 0.4, alpha: 0.2, q_init: Q1}, train: *paper}
  sarsa_g05_q1: {type: rlmp-sarsa-v1, params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2, q_init: Q1}, train: *paper}
  sarsa_g01_q2: {type: rlmp-sarsa-v1, params: {gamma: 0.1, epsilon: 0.4, alpha: 0.2, q_init: Q2}, train: *paper}
  sarsa_g03_q2: {type: rlmp-sarsa-v1, params: {gamma: 0.3, epsilon: 0.4, alpha: 0.2, q_init: Q2}, train: *paper}
  sarsa_g05_q2: {type: rlmp-sarsa-v1, params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2, q_init: Q2}, train: *paper}
  # Sec. 4.3: initialised from the demonstrations.
  qlearning_g01: {type: rlmp-qlearning-v1, params: {gamma: 0.1, epsilon: 0.4, alpha: 0.2}, train: *paper}
  qlearning_g03: {type: rlmp-qlearning-v1, params: {gamma: 0.3, epsilon: 0.4, alpha: 0.2}, train: *paper}
  qlearning_g05:
    type: rlmp-qlearning-v1
    params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2}
    train: {objects: *four, params: {operators: 8, demos_per_operator: 10, epochs: 100, checkpoint_every: 10, dcnn_grasps: 50}}
  sarsa_g01: {type: rlmp-sarsa-v1, params: {gamma: 0.1, epsilon: 0.4, alpha: 0.2}, train: *paper}
  sarsa_g03: {type: rlmp-sarsa-v1, params: {gamma: 0.3, epsilon: 0.4, alpha: 0.2}, train: *paper}
  sarsa_g05: {type: rlmp-sarsa-v1, params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2}, train: *paper}
  fixed_torque: {type: rlmp-fixed-torque-v1, train: &demos {objects: *four, params: {operators: 8, demos_per_operator: 10, epochs: 0}}}
  # The ablation of the learning: each object's own demonstrated mean torque, held fixed.
  fixed_torque_per_object: {type: rlmp-fixed-torque-v1, params: {per_object: true}, train: *demos}

blocks:
  - name: rl
    policies: [qlearning_g01, qlearning_g03, qlearning_g05, sarsa_g01, sarsa_g03, sarsa_g05, fixed_torque,
               fixed_torque_per_object]
    objects: [rubber_doll, elastic_ball, plastic_cup, paper_cup]
    trials: 20   # the paper gives no count; 20 per cell
  - name: fig8
    policies: [ql_g01_q1, ql_g03_q1, ql_g05_q1, ql_g01_q2, ql_g03_q2, ql_g05_q2,
               sarsa_g01_q1, sarsa_g03_q1, sarsa_g05_q1, sarsa_g01_q2, sarsa_g03_q2, sarsa_g05_q2]
    objects: [rubber_doll, elastic_ball, plastic_cup, paper_cup]
    trials: 5

randomization:
  mass_variation: 0.1
  size_variation: 0.05
  pose_jitter_m: 0.003

success:
  min_prehensile: 4.0
  min_quality: 3.0   # a crushed cup or a permanently deformed toy is a failed grasp

analysis:
  comparisons:
    - {a: qlearning_g05, b: fixed_torque, test: mcnemar, pair_by: cell, blocks: [rl]}
    - {a: sarsa_g05, b: fixed_torque, test: mcnemar, pair_by: cell, blocks: [rl]}
    - {a: qlearning_g05, b: sarsa_g05, test: mcnemar, pair_by: cell, blocks: [rl]}
    - {a: qlearning_g05, b: fixed_torque_per_object, test: mcnemar, pair_by: cell, blocks: [rl]}
    - {a: qlearning_g01, b: qlearning_g05, test: wilcoxon, pair_by: object, blocks: [rl]}
