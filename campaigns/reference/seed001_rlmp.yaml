# The published figures of seed 001 (Qi et al., Biomimetics 2025, 10(3), 186), to show
# beside ours. Plain YAML (no code). The paper ran a real hand with real operators;
# our numbers come from the simulation (campaigns/seed001_rlmp.yaml), so the glove
# errors compare in ordering (which mapping is best), the DCNN accuracy directly,
# and Fig. 8 in shape (Q-values settle; the paper gives no numbers for its curves).
seed: "001"
campaign: seed001_rlmp
source: "../shared/seeds/001_45e69952c8100220.txt, Sec. 3.1-4.4, Table 1, Fig. 8, Fig. 10"

table1_mapping_error:
  metric: "|theta_robot_hand - theta_method| in degrees, mean +- std"
  methods: {multimodal: theta_fused, dip: theta_imu, flex: theta_flex}   # our names
  rows:
    - {joint: thumb_rotation, multimodal: [3.60, 2.16], dip: [11.48, 5.60], flex: [3.09, 1.54]}
    - {joint: thumb_bend, multimodal: [0.43, 0.45], dip: [2.93, 2.15], flex: [2.81, 0.85]}
    - {joint: index_bend, multimodal: [1.34, 0.71], dip: [12.54, 7.59], flex: [3.20, 3.54]}
    - {joint: middle_bend, multimodal: [1.57, 1.14], dip: [15.47, 7.13], flex: [6.08, 7.15]}
    - {joint: ring_bend, multimodal: [1.04, 0.72], dip: [8.47, 5.90], flex: [2.75, 1.99]}   # printed "Thumb bend" twice in the paper; the fifth row is the ring
    - {joint: pinky_bend, multimodal: [1.14, 0.99], dip: [8.36, 5.14], flex: [3.00, 2.64]}
  finding: "multimodal fusion has the smallest error on every bend angle; IMU-only (DIP) the largest"

fig8_q_convergence:
  blocks: [fig8]
  algorithms: [qlearning, sarsa]
  gammas: [0.1, 0.3, 0.5]
  initial_tables:
    Q1: [[2, 1, 3], [3, 2, 1], [1, 3, 2]]
    Q2: [[1, 1, 3], [3, 1, 1], [1, 3, 1]]
  hyperparameters: {epsilon: 0.4, alpha: 0.2, alpha_adaptive: "with tactile pressure gradients"}
  finding: >-
    Q-values converge over the epochs for every algorithm and gamma; gamma = 0.1 converges
    fastest (short-term focus), gamma = 0.5 later but with better long-term stability;
    SARSA is more conservative (more stable on rigid objects), Q-learning better on
    deformable ones. No numeric values are published.

grasping:
  objects: [rubber_doll, elastic_ball, plastic_cup, paper_cup]
  finding: "the learned policies grasp all four objects (qualitative, Fig. 9); no success rates are published"

dcnn_recognition:
  metric: test-set accuracy of the tactile DCNN over the four objects
  accuracy: 0.985
  finding: >-
    rigid objects (plastic / paper cup) near-perfect precision; deformable ones (doll,
    ball) marginally lower recall
  training: {optimizer: adam, lr: 1.0e-3, batch_size: 32, early_stopping_patience: 10, loss: mse, max_epochs: 300}
