# Seed 000, Sec. V: the whole autonomous evaluation of "Human-Inspired
# Haptic-Enabled Learning from Prehensile Move Demonstrations" -- 2370 grasps.
#
#   tailored   SVR, SVR-W, SVR-WH, SVR-WHT x 7 produce x 30            =  840
#              (tangerine uses the navel-orange-trained policies, plum
#              tomato the beef-tomato-trained ones, Sec. V-C)
#   baselines  Misimi et al. 2018, impedance gentle, impedance strong
#              x 7 produce x 30                                         =  630
#   transfer   SVR-WHT trained on each of the 5 training produce, tried
#              on each of the other 6 produce x 30                      =  900
#
# The paper's published figures, shown beside ours in the report:
# campaigns/reference/lfd_food.yaml. A run of the same design that fits a shared
# 2-core machine in minutes: campaigns/lfd_food_small.yaml.
#
# Demonstrations (Sec. III-B): 50 teleoperated grasps of each training produce,
# rated 0-4 by the operator; those rated >= 3 are learned from. Misimi et al.
# learn from non-haptic teleoperation (declared by their policy type).
name: lfd_food
description: >
  Seed 000 evaluation: four SVR learning-from-demonstration policies tailored to
  each produce, three baselines, and SVR-WHT transferred across produce.
seed: 2370
backend: sim

objects:
  aubergine:
  bell_pepper:
  lettuce:
  navel_orange:
  beef_tomato:
  tangerine:       # ~50% smaller than the navel orange, not demonstrated
  plum_tomato:     # ~50% smaller than the beef tomato, not demonstrated

policies:
  svr:
    type: svr-v1
    train: &demonstrated
      demonstrations: 50
      min_rating: 3.0
      objects: [aubergine, bell_pepper, lettuce, navel_orange, beef_tomato]
  svr_w:
    type: svr-w-v1
    train: *demonstrated
  svr_wh:
    type: svr-wh-v1
    train: *demonstrated
  svr_wht:
    type: svr-wht-v1
    train: *demonstrated
  misimi2018:
    type: misimi2018-v1
    train: *demonstrated
  # Force threshold = 1x / 2x the mean tactile force of the haptic teleoperation
  # trials (over each whole trial, approach to release), pooled over the five
  # training produce (Sec. V-B vii, viii).
  impedance_gentle:
    type: impedance-gentle-v1
    train: *demonstrated
  impedance_strong:
    type: impedance-strong-v1
    train: *demonstrated

blocks:
  - name: tailored
    policies: [svr, svr_w, svr_wh, svr_wht]
    objects: &produce [aubergine, bell_pepper, lettuce, navel_orange, beef_tomato, tangerine, plum_tomato]
    trials: 30
    trained_on: &smaller {tangerine: navel_orange, plum_tomato: beef_tomato}
  - name: baselines
    policies: [misimi2018, impedance_gentle, impedance_strong]
    objects: *produce
    trials: 30
    trained_on: *smaller
  - name: transfer
    description: each tailored SVR-WHT on every produce but its own
    policies: [svr_wht]
    objects: *produce
    trials: 30
    trained_on: transfer

# Produce is placed at a marked spot; fruit and vegetables vary biologically.
randomization:
  pose_jitter_m: 0.005
  yaw_jitter_deg: 10.0
  size_variation: 0.05
  mass_variation: 0.05

# A grasp succeeds when the produce is grasped, lifted and moved (Table II: 4).
success:
  min_prehensile: 4.0
  min_quality: 0.0

retries: 2

analysis:
  alpha: 0.05
  holm: true
  comparisons:
    # "For SVR-WHT vs. Misimi et al., a related-samples Wilcoxon signed-rank test
    # showed a significant difference (z = 1.997, p = 0.046)."
    - a: svr_wht
      b: misimi2018
      test: wilcoxon
      pair_by: object
      blocks: [tailored, baselines]

logging:
  enabled: true
  rate_hz: 50.0

sim:
  duration_s: 8.0
  timestep_s: 0.002
  control_hz: 50.0
