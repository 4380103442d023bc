# Seed 001 ("Human-like Dexterous Grasping Through Reinforcement Learning and
# Multimodal Perception", Sec. 4.3-4.4) at the paper's scale.
#
# The grasps run on the five-fingered hand with 5x5 taxel pads on every fingertip
# (workers/sim/five_finger/grip_hand.py: the tactile state comes from the 25 x 5
# pressure matrix, the action is one torque per finger).
# Every RL policy first records glove demonstrations in the sim (eight operators x
# 10 per object, Sec. 4.3: "over 10 trials"), learns its standard-grasp band and
# initial torque from them, then refines a per-object 3x3 Q-table online over
# `total_timesteps` epochs, each one grasp of every object (workers/policies/rlmp.py).
#
# - Sec. 4.3: {Q-learning, SARSA} x gamma {0.1, 0.3, 0.5} (sweeps), initialised from
#   the demonstrations, graded on the four objects against the fixed-torque baseline
#   (the demonstrations' mean torque over all objects, no learning) and its per-object
#   ablation. A crushed cup or a deformed toy (quality < 3) is a failed grasp.
# - Fig. 8: the same 2 x 3 from the paper's hand-set initial tables Q1 and Q2; the
#   per-epoch mean_q / max_dq of every variant are the report's learning curves.
# - Sec. 4.4: qlearning_g05_dcnn (= qlearning[gamma=0.5]) also trains the tactile
#   DCNN on snapshots of 50 greedy grasps per object (held-out grasps; accuracy,
#   confusion and precision / recall in its artifact, results.classification).
# The paper's published figures: campaigns/reference/seed001_rlmp.yaml.
# Cost (README "Seed 001"): a seven-second grasp of the five-fingered hand takes ~1.5-2 s
# on one (shared) core; 21 training jobs x (320 demonstrations + 400 learning grasps),
# 200 DCNN grasps and 960 trials are ~16,300 grasps: 7-9 core-hours.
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
  qlearning:
    type: rlmp-qlearning-v1
    params: {epsilon: 0.4, alpha: 0.2}
    train: &paper {objects: &four [rubber_doll, elastic_ball, plastic_cup, paper_cup], params: {operators: 8, demos_per_operator: 10, total_timesteps: 100, checkpoint_every: 10}}
    sweep: {params.gamma: [0.1, 0.3, 0.5]}
  sarsa:
    type: rlmp-sarsa-v1
    params: {epsilon: 0.4, alpha: 0.2}
    train: *paper
    sweep: {params.gamma: [0.1, 0.3, 0.5]}
  qlearning_fig8:
    type: rlmp-qlearning-v1
    params: {epsilon: 0.4, alpha: 0.2}
    train: *paper
    sweep: {params.gamma: [0.1, 0.3, 0.5], params.q_init: [Q1, Q2]}
  sarsa_fig8:
    type: rlmp-sarsa-v1
    params: {epsilon: 0.4, alpha: 0.2}
    train: *paper
    sweep: {params.gamma: [0.1, 0.3, 0.5], params.q_init: [Q1, Q2]}
  qlearning_g05_dcnn:
    type: rlmp-qlearning-v1
    params: {gamma: 0.5, epsilon: 0.4, alpha: 0.2}
    train: {objects: *four, params: {operators: 8, demos_per_operator: 10, total_timesteps: 100, checkpoint_every: 10, dcnn_grasps: 50}}
  fixed_torque: {type: rlmp-fixed-torque-v1, train: &demos {objects: *four, params: {operators: 8, demos_per_operator: 10, total_timesteps: 1}}}
  # The ablation of the learning: each object's own demonstrated mean torque, held fixed.
  fixed_torque_per_object: {type: rlmp-fixed-torque-v1, params: {per_object: true}, train: *demos}

blocks:
  - name: rl
    policies: [qlearning, sarsa, qlearning_g05_dcnn, fixed_torque, fixed_torque_per_object]
    objects: [rubber_doll, elastic_ball, plastic_cup, paper_cup]
    trials: 20   # the paper gives no count; 20 per cell
  - name: fig8
    policies: [qlearning_fig8, sarsa_fig8]
    objects: [rubber_doll, elastic_ball, plastic_cup, paper_cup]
    trials: 5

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
  min_quality: 3.0   # a crushed cup or a permanently deformed toy is a failed grasp

analysis:
  comparisons:   # sweep variants (qlearning[gamma=0.1]...) are compared with `graspcamp report --compare`
    - {a: qlearning_g05_dcnn, b: fixed_torque, test: mcnemar, pair_by: cell, blocks: [rl]}
    - {a: qlearning_g05_dcnn, b: fixed_torque_per_object, test: mcnemar, pair_by: cell, blocks: [rl]}
    - {a: fixed_torque_per_object, b: fixed_torque, test: mcnemar, pair_by: cell, blocks: [rl]}
