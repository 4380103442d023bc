# The reduced seed-004 campaign: runs on a laptop core in a few minutes
# (`graspcamp run campaigns/seed004_touch_primitives_reduced.yaml`).
# Same policies, training (39 demonstrations) and scoring as
# seed004_touch_primitives.yaml; 6 of its 22 objects (thin and flat ones among them),
# 8 of its 29 zones (distal, intermediate and proximal), one handover each, with the
# primitives and with the close-in-place baseline; the 10 bump taps; and the 18 table
# grasps (3 objects x 3 trajectories x 2 speeds, once each).
name: seed004_touch_primitives_reduced
description: Seed 004 handovers, reduced (6 objects x 8 zones x 2 policies + 10 bumps + 18 table grasps).
seed: 4
backend: sim

objects: [cell_phone, pen, wrench, bottle, table_tennis_ball, mug, tennis_ball, teddy_bear]

# reject_dps: a contact is a bump (no grasp) when the four fingers' mean flexion rate
# around the spike exceeds this. The paper's 15 deg/s is its hardware's; on the simulated
# hand a handover reads at most 38 deg/s and a wrench or bottle tap from above 47-132
# (50 handovers, 16 taps, see workers/sim/soft_hand/imu.py), so the simulated campaigns
# use 42, between the two. Checked on held-out contacts (2026-12-20: 6 other objects at
# 10 other zones, another seed; taps with hammer, screwdriver, pliers, torch): 5 of 55
# handovers read over 42 (rejected: thumb zones I1/P1 and P6) and 16 of 20 taps were
# rejected (80%; the paper 88%).
policies:
  primitives:
    type: touch-primitives-v1
    params: {contact_threshold_g: 0.5, window_samples: 30, reject_dps: 42.0}
    train: {demonstrations: 39, objects: [tennis_ball]}
  close_in_place:
    type: touch-close-v1
    params: {contact_threshold_g: 0.5, window_samples: 30, reject_dps: 42.0}

blocks:
  - name: handover
    policies: [primitives]
    objects: [cell_phone, pen, wrench, bottle, table_tennis_ball, mug]
    trials: 1
    conditions:
      cartesian:
        contact: [D1, D4, D7, D11, I3, I5, P3, P5]
  # The same handovers (same seeds: same speeds, yaws, hits) without primitives.
  - name: baseline
    policies: [close_in_place]
    objects: [cell_phone, pen, wrench, bottle, table_tennis_ball, mug]
    trials: 1
    conditions:
      cartesian:
        contact: [D1, D4, D7, D11, I3, I5, P3, P5]
  # Sec. IV-C: the arm moves the hand onto an object Velcroed to a table, along three
  # trajectories at the paper's two speeds; the paper reports these only qualitatively.
  - name: table
    policies: [primitives]
    objects: [tennis_ball, teddy_bear, bottle]
    trials: 1
    conditions:
      cartesian:
        trajectory: [vertical, side, front]
        speed_cm_s: [11.5, 17.5]
  - name: bumps
    policies: [primitives]
    objects: [wrench]
    trials: 2
    conditions:
      cartesian:
        contact: [B1, B2, B3, B4, B5]

success:
  min_prehensile: 4.0

# Primitives against closing in place, on the same handovers (trial i of each cell
# shares its seed: the same speed, yaw and hit).
analysis:
  comparisons:
    - a: primitives
      b: close_in_place
      test: mcnemar
      pair_by: cell
      blocks: [handover, baseline]

sim:
  duration_s: 20.0
