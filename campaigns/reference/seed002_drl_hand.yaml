# The published figures of seed 002 (workshop paper, Sec. 3), to show beside ours.
# Plain YAML (no code) for any report or notebook to read. Units are the paper's: its scene
# is not ours (the MPL hand of the HAPTIX model, its own length units), so returns
# compare in shape (ordering, trends), not in value; success rates compare directly.
seed: "002"
campaign: seed002_drl_hand
source: "../shared/seeds/002_b2fdb2e44e2845c6.txt, Sec. 3.1-3.3, Tables 1-2, Fig. 2"

table1_batch_size:
  block: batch_size
  metric: average undiscounted episode return during training, mean +- std over 3 seeds
  rows:
    - {batch_size: 40000, policies: [trpo_b40k_s0, trpo_b40k_s1, trpo_b40k_s2], mean: 169.499, std: 96.98}
    - {batch_size: 60000, policies: [trpo_b60k_s0, trpo_b60k_s1, trpo_b60k_s2], mean: 332.57, std: 21.04}
    - {batch_size: 80000, policies: [trpo_b80k_s0, trpo_b80k_s1, trpo_b80k_s2], mean: 281.887, std: 36.65}
    - {batch_size: 120000, policies: [trpo_b120k_s0, trpo_b120k_s1, trpo_b120k_s2], mean: 349.90, std: 38.60}
  finding: "a larger batch learns a more robust grasp-and-lift policy; a return of ~120 and above means lifted"

table2_generalization:
  block: generalization
  metric: success rate (object lifted to a distance >= 0.7 from the table), ~125 episodes per object
  columns: {trpo_sphere: "Sphere Success Rate", trpo_multi: "Multi-Obj Success Rate"}
  rows:
    - {object: cuboid, trpo_sphere: 0.92, trpo_multi: 1.0}
    - {object: sphere, trpo_sphere: 0.85, trpo_multi: 0.99}
    - {object: ellipsoid, trpo_sphere: 0.01, trpo_multi: 0.98}
    - {object: cylinder, trpo_sphere: 0.17, trpo_multi: 1.0}
    - {object: can, trpo_sphere: 0.0, trpo_multi: 0.06}
    - {object: coin, trpo_sphere: 0.46, trpo_multi: 0.47}
    - {object: screwdriver, trpo_sphere: 0.29, trpo_multi: 0.97}
  finding: "trained on the sphere it generalises to the cuboid only; trained on three objects it grasps most novel ones, not the can"

fig2a_density_return:
  block: density
  x: density_scale (tested 2-3)
  y: average episode return
  series: {trpo_density2: "trained on density 1-2 (blue)", trpo_density3: "trained on density 1-3 (orange)"}
  finding: "the gap between the two is not small: randomizing density to 3 is not enough to extrapolate"
  values: null   # published as a scatter plot only

fig2b_density_force:
  block: density
  x: density_scale (tested 2-3)
  y: average grip force while lifting (our extras.mean_grip_force_n)
  finding: "the policy trained up to density 3 grips harder than the one trained up to 2"
  values: null

fig2c_noise:
  block: noise
  x: sensor_noise sigma (tested 0-2; trained at 1)
  y: average episode return
  series: {trpo_noise: "without touch (blue)", trpo_noise_touch: "with 19 touch sensors (orange)"}
  finding: "performance degrades gracefully with noise; with touch it is significantly better at every noise level"
  values: null
