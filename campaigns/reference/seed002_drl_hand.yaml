# Seed 002's published numbers (workshop paper, Sec. 3), quoted from
# shared/seeds/002_b2fdb2e44e2845c6.txt (line per finding; the text has no page breaks,
# and its Tables 1 and 2 are printed side by side, one row of each per text line).
# The paper's scene is not ours (the MPL hand of the HAPTIX model, its own length units):
# returns compare in sign and order, not in value; success rates compare directly.
paper: "Investigating Deep Reinforcement Learning for Grasping Objects with an Anthropomorphic Hand (workshop paper)"
text: 002_b2fdb2e44e2845c6.txt
campaigns: [seed002_drl_hand, seed002_drl_hand_reduced]
sections:
  - id: table1
    title: "Table 1: average episode return during training per batch size, mean ± std over 3 seeds"
    where: {section: "3.1", table: "1"}
    ours: {metric: seed_mean, field: final_return}
    note: "Ours: each training seed's mean return at its last learning-curve point; the paper: a return of about 120 and above means lifted (line 29)."
    findings:
      - {id: b40k, line: 43, quote: "40k 169.499 +/- 96.98", paper: {mean: 169.499, sd: 96.98, n: 3},
         ours: {policies: [trpo_b40k_s0, trpo_b40k_s1, trpo_b40k_s2]}, comparable: false, why: "returns in the paper's scene units"}
      - {id: b60k, line: 44, quote: "60k 332.57 +/- 21.04", paper: {mean: 332.57, sd: 21.04, n: 3},
         ours: {policies: [trpo_b60k_s0, trpo_b60k_s1, trpo_b60k_s2]}, comparable: false, why: "returns in the paper's scene units"}
      - {id: b80k, line: 45, quote: "80k 281.887 +/- 36.65", paper: {mean: 281.887, sd: 36.65, n: 3},
         ours: {policies: [trpo_b80k_s0, trpo_b80k_s1, trpo_b80k_s2]}, comparable: false, why: "returns in the paper's scene units"}
      - {id: b120k, line: 46, quote: "120k 349.90 +/- 38.60", paper: {mean: 349.90, sd: 38.60, n: 3},
         ours: {policies: [trpo_b120k_s0, trpo_b120k_s1, trpo_b120k_s2]}, comparable: false, why: "returns in the paper's scene units"}
  - id: table2
    title: "Table 2: success rate per object, trained on the sphere vs on sphere + cuboid + ellipsoid (~125 episodes each)"
    where: {section: "3.2", table: "2"}
    ours: {metric: success_rate, blocks: [generalization]}
    findings:
      - {id: sphere_on_cuboid, line: 42, quote: "cuboid 0.92 1.0", paper: {value: 0.92}, ours: {policy: trpo_sphere, objects: [cuboid]}}
      - {id: multi_on_cuboid, line: 42, quote: "cuboid 0.92 1.0", paper: {value: 1.0}, ours: {policy: trpo_multi, objects: [cuboid]}}
      - {id: sphere_on_sphere, line: 43, quote: "sphere 0.85 0.99", paper: {value: 0.85}, ours: {policy: trpo_sphere, objects: [sphere]}}
      - {id: multi_on_sphere, line: 43, quote: "sphere 0.85 0.99", paper: {value: 0.99}, ours: {policy: trpo_multi, objects: [sphere]}}
      - {id: sphere_on_ellipsoid, line: 44, quote: "ellipsoid 0.01 0.98", paper: {value: 0.01}, ours: {policy: trpo_sphere, objects: [ellipsoid]}}
      - {id: multi_on_ellipsoid, line: 44, quote: "ellipsoid 0.01 0.98", paper: {value: 0.98}, ours: {policy: trpo_multi, objects: [ellipsoid]}}
      - {id: sphere_on_cylinder, line: 45, quote: "cylinder 0.17 1.0", paper: {value: 0.17}, ours: {policy: trpo_sphere, objects: [cylinder]}}
      - {id: multi_on_cylinder, line: 45, quote: "cylinder 0.17 1.0", paper: {value: 1.0}, ours: {policy: trpo_multi, objects: [cylinder]}}
      - {id: sphere_on_can, line: 46, quote: "can 0.0 0.06", paper: {value: 0.0}, ours: {policy: trpo_sphere, objects: [can]}}
      - {id: multi_on_can, line: 46, quote: "can 0.0 0.06", paper: {value: 0.06}, ours: {policy: trpo_multi, objects: [can]}}
      - {id: sphere_on_coin, line: 47, quote: "coin 0.46 0.47", paper: {value: 0.46}, ours: {policy: trpo_sphere, objects: [coin]}}
      - {id: multi_on_coin, line: 47, quote: "coin 0.46 0.47", paper: {value: 0.47}, ours: {policy: trpo_multi, objects: [coin]}}
      - {id: sphere_on_screwdriver, line: 48, quote: "screwdriver 0.29 0.97", paper: {value: 0.29}, ours: {policy: trpo_sphere, objects: [screwdriver]}}
      - {id: multi_on_screwdriver, line: 48, quote: "screwdriver 0.29 0.97", paper: {value: 0.97}, ours: {policy: trpo_multi, objects: [screwdriver]}}
  - id: fig2a
    title: "Fig. 2a: return vs density (tested at 2-3), trained on density 1-3 minus trained on 1-2"
    where: {section: "3.3", figure: Fig. 2a}
    plot: {x: density_scale, y: episode_return}
    ours: {metric: mean_difference, field: episode_return, a: trpo_density3, b: trpo_density2, blocks: [density]}
    findings:
      - id: density_gap
        line: 75
        quote: "the performance gap between the two trained models should be small. Figure 2a shows that this is not the case"
        paper: {words: "the gap between the two models is not small (no number, no direction)"}
  - id: fig2b
    title: "Fig. 2b: grip force while lifting vs density, trained on 1-3 minus trained on 1-2"
    where: {section: "3.3", figure: Fig. 2b}
    plot: {x: density_scale, y: mean_grip_force_n}
    ours: {metric: mean_difference, field: mean_grip_force_n, a: trpo_density3, b: trpo_density2, blocks: [density]}
    findings:
      - id: density_force
        line: 75
        quote: "the average force exerted by the hand while lifting the object is higher when the model is trained with larger density variations (orange)"
        paper: {at_least: 0, reading: "'higher' read as a positive difference of mean grip force"}
  - id: fig2c
    title: "Fig. 2c: return vs observation noise (trained at sigma 1), with touch minus without"
    where: {section: "3.3", figure: Fig. 2c}
    plot: {x: sensor_noise, y: episode_return}
    ours: {metric: mean_difference, field: episode_return, a: trpo_noise_touch, b: trpo_noise, blocks: [noise]}
    findings:
      - {id: touch_noise_0, line: 77, quote: "Figure 2c shows that the policy using touch sensing (orange) performs significantly better across all noise levels",
         paper: {at_least: 0, reading: "'performs significantly better' read as a positive difference of mean return"}, ours: {condition: {sensor_noise: 0}}}
      - {id: touch_noise_1, line: 77, quote: "Figure 2c shows that the policy using touch sensing (orange) performs significantly better across all noise levels",
         paper: {at_least: 0, reading: "'performs significantly better' read as a positive difference of mean return"}, ours: {condition: {sensor_noise: 1}}}
      - {id: touch_noise_2, line: 77, quote: "Figure 2c shows that the policy using touch sensing (orange) performs significantly better across all noise levels",
         paper: {at_least: 0, reading: "'performs significantly better' read as a positive difference of mean return"}, ours: {condition: {sensor_noise: 2}}}
