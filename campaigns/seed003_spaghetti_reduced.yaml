# Seed 003 at a budget that runs on two cores in minutes (full scale:
# seed003_spaghetti.yaml). Same scene, policies, reward and blocks; training is
# cut from 5000 episodes to 40 (at most 120 grasps, ~2 CPU-minutes per model) and
# evaluation from two trials of 100 grasps in a row to two trials of 5 (the
# generalization trials from 50 grasps to 3); on a
# machine shared by many, wall time is CPU time times the load. This shows the
# machinery end to end, not the paper's findings: at this budget SAC has not
# learnt the 50 g portion (BENCHMARKS.md, seed 003).
name: seed003_spaghetti_reduced
description: Seed 003 portioning, reduced budget (machinery check).
seed: 3
backend: sim

objects: [spaghetti, champon, udon, soba]

policies:
  sac_augmented:
    type: sac-portion-v1
    params: {augmentation: true, target_weight_g: 50.0, sigma_g: 5.0, tolerance_g: 5.0, scene: {max_grasps: 3}}
    train: {objects: [spaghetti], params: &sac {episodes: 40, update_every: 20, learning_starts: 20, checkpoint_every: 60}}
  sac_baseline:
    type: sac-portion-v1
    params: {augmentation: false, target_weight_g: 50.0, sigma_g: 5.0, tolerance_g: 5.0, scene: {max_grasps: 3}}
    train: {objects: [spaghetti], params: *sac}
  random:
    type: random-portion-v1
    params: {target_weight_g: 50.0}

blocks:
  - name: evaluation
    policies: [sac_augmented, sac_baseline, random]
    objects: [spaghetti]
    trials: 1
    conditions:
      cartesian:
        trial_set: [1, 2]
  - name: generalization
    policies: [sac_augmented, random]
    objects: [udon, champon, soba]
    trials: 1
    conditions:
      cartesian:
        grasps_per_trial: [3]

success:
  min_prehensile: 0.0
  target_weight_g: 50.0
  weight_tolerance_g: 5.0

analysis:
  comparisons:
    - {a: sac_augmented, b: sac_baseline, test: mcnemar, pair_by: cell, blocks: [evaluation]}

sim: {grasps_per_trial: 5}

logging: {enabled: true}
