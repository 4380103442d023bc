# Seed 003's published numbers (Tables 3 and 4), quoted from
# shared/seeds/003_d9774b52ec451b75.txt (line per finding; the text has no page breaks and
# prints the tables' cells run together, as quoted). Real robot (Motoman SIA5F), boiled
# noodles, 5000 training episodes per model; percent error = |mean - target| / target x 100,
# target 50 g. Table 3: two trials of 100 grasps per model (line 184); Table 4: 50 grasps
# per noodle with the SAC + augmentation model (line 184).
paper: "Gamolped, Koomklang, Mowshowitz, Hayashi, Autonomous Grasping of Deformable Objects with Deep Reinforcement Learning: A Study on Spaghetti Manipulation, Robotics 2025, 14(8), 113"
text: 003_d9774b52ec451b75.txt
campaigns: [seed003_spaghetti, seed003_spaghetti_reduced]
sections:
  - id: table3
    title: "Table 3: grasped weight (g) of the two trained models, two trials each"
    where: {section: "5.2", table: "3"}
    ours: {metric: mean, field: grasped_weight_g, target: 50.0, blocks: [evaluation], objects: [spaghetti]}
    findings:
      - {id: augmented_trial1, claim: "SAC + augmentation, first trial: on target, small spread", line: 296, quote: "SAC + AugmentationFirst50.24085.60220.4816",
         paper: {mean: 50.2408, sd: 5.6022, n: 100, percent_error: 0.4816}, ours: {policy: sac_augmented, condition: {trial_set: 1}}}
      - {id: augmented_trial2, claim: "SAC + augmentation, second trial", line: 297, quote: "Second48.12135.23843.7573",
         paper: {mean: 48.1213, sd: 5.2384, n: 100, percent_error: 3.7573}, ours: {policy: sac_augmented, condition: {trial_set: 2}}}
      - {id: baseline_trial1, claim: "SAC without augmentation, first trial: lower, about three times the spread", line: 298, quote: "SACFirst45.074714.07979.8504",
         paper: {mean: 45.0747, sd: 14.0797, n: 100, percent_error: 9.8504}, ours: {policy: sac_baseline, condition: {trial_set: 1}}}
      - {id: baseline_trial2, claim: "SAC without augmentation, second trial", line: 299, quote: "Second42.197115.723415.6056",
         paper: {mean: 42.1971, sd: 15.7234, n: 100, percent_error: 15.6056}, ours: {policy: sac_baseline, condition: {trial_set: 2}}}
      - {id: augmented_trial1_sd, claim: "SAC + augmentation, first trial: spread (SD, g)", line: 296, quote: "SAC + AugmentationFirst50.24085.60220.4816",
         paper: {value: 5.6022}, ours: {metric: sd, policy: sac_augmented, condition: {trial_set: 1}}}
      - {id: augmented_trial2_sd, claim: "SAC + augmentation, second trial: spread (SD, g)", line: 297, quote: "Second48.12135.23843.7573",
         paper: {value: 5.2384}, ours: {metric: sd, policy: sac_augmented, condition: {trial_set: 2}}}
      - {id: baseline_trial1_sd, claim: "SAC without augmentation, first trial: spread (SD, g)", line: 298, quote: "SACFirst45.074714.07979.8504",
         paper: {value: 14.0797}, ours: {metric: sd, policy: sac_baseline, condition: {trial_set: 1}}}
      - {id: baseline_trial2_sd, claim: "SAC without augmentation, second trial: spread (SD, g)", line: 299, quote: "Second42.197115.723415.6056",
         paper: {value: 15.7234}, ours: {metric: sd, policy: sac_baseline, condition: {trial_set: 2}}}
  - id: table4
    title: "Table 4: the augmented model on other noodles (50 grasps each)"
    where: {section: "5.2", table: "4"}
    ours: {metric: mean, field: grasped_weight_g, target: 50.0, blocks: [generalization], policy: sac_augmented}
    findings:
      - {id: udon, claim: "the augmented model transfers to udon", line: 303, quote: "Udon50.24725.84640.4944",
         paper: {mean: 50.2472, sd: 5.8464, n: 50, percent_error: 0.4944}, ours: {objects: [udon]}}
      - {id: champon, claim: "the augmented model transfers to champon", line: 304, quote: "Champon48.76385.93252.4723",
         paper: {mean: 48.7638, sd: 5.9325, n: 50, percent_error: 2.4723}, ours: {objects: [champon]}}
      - {id: soba, claim: "the augmented model does not transfer to soba (lighter, thinner strands)", line: 305, quote: "Soba36.21160.93227.576",
         paper: {mean: 36.2116, sd: 0.932, n: 50, percent_error: 27.576}, ours: {objects: [soba]}}
