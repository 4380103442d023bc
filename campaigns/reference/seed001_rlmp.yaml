# Seed 001's published numbers (Qi et al., Biomimetics 2025, 10(3), 186), quoted from
# shared/seeds/001_45e69952c8100220.txt (line per finding; the text has no page breaks).
# The paper ran a real hand with real operators and publishes no grasp success rates and
# no values for its Fig. 8 curves; what the campaign's trials can be set against is the
# abstract's "reliable grasping" (read as a bound, see `reading`). Table 1's glove errors
# and the DCNN's accuracy are measured on the demonstrations and the DCNN's held-out
# snapshots (training artifacts), not on the campaign's trials: they are listed here,
# marked not comparable in the trial report (README, seed 001, has our figures).
paper: "Qi, Fan, Zheng, Su, Alfayad, Human-like Dexterous Grasping Through Reinforcement Learning and Multimodal Perception, Biomimetics 2025, 10(3), 186"
text: 001_45e69952c8100220.txt
campaigns: [seed001_rlmp, seed001_rlmp_reduced]
sections:
  - id: grasping
    title: "Grasping the four objects with the learned policy (abstract; Sec. 4.3, Fig. 9 qualitative)"
    where: {section: Abstract}
    ours: {metric: success_rate, policy: qlearning_g05_dcnn, blocks: [rl]}
    findings:
      - id: deformable
        claim: the learned policy grasps the deformable objects (rubber doll, elastic ball) reliably
        line: 30
        quote: "Experimental results demonstrate reliable grasping performance across deformable and rigid objects"
        paper: {at_least: 0.7, reading: "'reliable grasping performance' read as at least 70% success; the paper gives no rate"}
        ours: {objects: [rubber_doll, elastic_ball]}
      - id: rigid
        claim: the learned policy grasps the rigid objects (plastic and paper cup) reliably
        line: 30
        quote: "Experimental results demonstrate reliable grasping performance across deformable and rigid objects"
        paper: {at_least: 0.7, reading: "'reliable grasping performance' read as at least 70% success; the paper gives no rate"}
        ours: {objects: [plastic_cup, paper_cup]}
  - id: dcnn
    title: "Sec. 4.4, Fig. 10: tactile DCNN object recognition"
    where: {section: "4.4", figure: Fig. 10}
    findings:
      - id: accuracy
        claim: the tactile DCNN classifies the four objects with 98.5% test accuracy
        line: 157
        quote: "Tactile-based identification achieves 98.5% classification accuracy on the test set"
        paper: {value: 0.985}
        ours: {metric: none, why: "measured on the DCNN's held-out grasp snapshots in its training job, not on the campaign's trials"}
  - id: table1
    title: "Table 1: glove-to-hand mapping error, degrees, mean ± SD"
    where: {section: "4.2", table: "1"}
    ours: {metric: none, why: "measured on the glove demonstrations (training data), not on the campaign's trials"}
    note: >-
      The paper prints the fifth joint as "Thumb bend angle" a second time; between the
      middle and the pinky rows it is the ring finger's bend. The text: "Except for the more
      complex variations in the Thumb Rotation angle, the multimodal mapping achieves the
      highest accuracy in the bending error comparison across the five fingers" (line 141).
    findings:
      - {id: thumb_rotation_multimodal, line: 210, quote: "3.60 ± 2.16", paper: {mean: 3.60, sd: 2.16}}
      - {id: thumb_rotation_dip, line: 211, quote: "11.48 ± 5.60", paper: {mean: 11.48, sd: 5.60}}
      - {id: thumb_rotation_flex, line: 212, quote: "3.09 ± 1.54", paper: {mean: 3.09, sd: 1.54}}
      - {id: thumb_bend_multimodal, line: 213, quote: "0.43 ± 0.45", paper: {mean: 0.43, sd: 0.45}}
      - {id: thumb_bend_dip, line: 214, quote: "2.93 ± 2.15", paper: {mean: 2.93, sd: 2.15}}
      - {id: thumb_bend_flex, line: 215, quote: "2.81 ± 0.85", paper: {mean: 2.81, sd: 0.85}}
      - {id: index_bend_multimodal, line: 216, quote: "1.34 ± 0.71", paper: {mean: 1.34, sd: 0.71}}
      - {id: index_bend_dip, line: 217, quote: "12.54 ± 7.59", paper: {mean: 12.54, sd: 7.59}}
      - {id: index_bend_flex, line: 218, quote: "3.20 ± 3.54", paper: {mean: 3.20, sd: 3.54}}
      - {id: middle_bend_multimodal, line: 219, quote: "1.57 ± 1.14", paper: {mean: 1.57, sd: 1.14}}
      - {id: middle_bend_dip, line: 220, quote: "15.47 ± 7.13", paper: {mean: 15.47, sd: 7.13}}
      - {id: middle_bend_flex, line: 221, quote: "6.08 ± 7.15", paper: {mean: 6.08, sd: 7.15}}
      - {id: ring_bend_multimodal, line: 222, quote: "1.04 ± 0.72", paper: {mean: 1.04, sd: 0.72}}
      - {id: ring_bend_dip, line: 223, quote: "8.47 ± 5.90", paper: {mean: 8.47, sd: 5.90}}
      - {id: ring_bend_flex, line: 224, quote: "2.75 ± 1.99", paper: {mean: 2.75, sd: 1.99}}
      - {id: pinky_bend_multimodal, line: 225, quote: "1.14 ± 0.99", paper: {mean: 1.14, sd: 0.99}}
      - {id: pinky_bend_dip, line: 226, quote: "8.36 ± 5.14", paper: {mean: 8.36, sd: 5.14}}
      - {id: pinky_bend_flex, line: 227, quote: "3.00 ± 2.64", paper: {mean: 3.00, sd: 2.64}}
