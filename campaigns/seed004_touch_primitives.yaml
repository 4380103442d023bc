# Seed 004 ("Touch-Based Grasp Primitives for Soft Hands: Applications to
# Human-to-Robot Handover Tasks and Beyond", Sec. III-IV), in simulation:
#   handover  22 objects handed to the soft hand at 29 contact zones (distal D1-D13,
#             intermediate I1-I8, proximal P1-P8), three times each: 1914 trials with
#             the primitives (Table II), and the same 1914 with the no-primitive
#             baseline (close the hand in place on contact)
#   bumps     a wrench tapped on the back of each fingertip from above (B1-B5), twice:
#             10 taps, the paper's false-positive test (88% rejected there)
#   table     tennis ball, teddy bear and water bottle Velcroed to a table, the hand moved
#             onto them along three trajectories at 11.5 and 17.5 cm/s (Sec. IV-C), five
#             times each: 90 trials (workers/sim/soft_hand/table.py)
# The 13 primitives are extracted from a simulated person grasping a tennis ball on a
# pole from 13 directions, three times each (39 demonstrations, Sec. III-A), through
# the SoftHand handle (workers/sim/soft_hand/demonstrations.py).
# The paper's published numbers: campaigns/reference/seed004_touch_primitives.yaml; compare with
#   graspcamp table seed004_touch_primitives --rows contact --cols object --where block=handover \
#     --reference campaigns/reference/seed004_touch_primitives.yaml
# Cost, projected from measured runs (2026-12-16, the shared 2-core dev machine): a
# handover is 2,300-10,300 physics steps (a held object is simulated through its 15 s
# hold and the hit), 3.3-5.8k on average with primitives and 2.8-3.2k without; the
# whole campaign is 13-17 M steps: about 20-25 core-minutes at the 10-16k steps/s of an
# idle core, 1.8-2.3 core-hours at the 2.1k steps/s measured under today's load (the
# 242-trial zones campaign took 500 s wall on 2 loaded cores: 2.1 s a trial, so ~2.2 h
# for 3838 trials here). Training (39 demonstrations) is 50-180 s, once. MCAP: ~9 KB a
# trial. Run it on a cluster (graspcamp serve / worker start) or overnight.
name: seed004_touch_primitives
description: Touch-triggered grasp primitives of a soft hand in human-to-robot handovers.
seed: 4
backend: sim

objects: [screwdriver, wrench, reel, battery_aa, pliers, plier, hammer, hotglue_gun, caliper,
          pen, stapler, bottle, torch, computer_mouse, cell_phone, eraser, lighter,
          table_tennis_ball, human_hand, mug, can, teddy_bear, tennis_ball]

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
    objects: [screwdriver, wrench, reel, battery_aa, pliers, plier, hammer, hotglue_gun,
              caliper, pen, stapler, bottle, torch, computer_mouse, cell_phone, eraser,
              lighter, table_tennis_ball, human_hand, mug, can, teddy_bear]
    trials: 3
    conditions:
      cartesian:
        contact: [D1, D2, D3, D4, D5, D6, D7, D8, D9, D10, D11, D12, D13,
                  I1, I2, I3, I4, I5, I6, I7, I8, P1, P2, P3, P4, P5, P6, P7, P8]
  # The same handovers (same seeds: same speeds, yaws, hits) without primitives.
  - name: baseline
    policies: [close_in_place]
    objects: [screwdriver, wrench, reel, battery_aa, pliers, plier, hammer, hotglue_gun,
              caliper, pen, stapler, bottle, torch, computer_mouse, cell_phone, eraser,
              lighter, table_tennis_ball, human_hand, mug, can, teddy_bear]
    trials: 3
    conditions:
      cartesian:
        contact: [D1, D2, D3, D4, D5, D6, D7, D8, D9, D10, D11, D12, D13,
                  I1, I2, I3, I4, I5, I6, I7, I8, P1, P2, P3, P4, P5, P6, P7, P8]
  # Sec. IV-C: the arm moves the hand onto an object Velcroed to a table, along three
  # trajectories at the paper's two speeds; the paper reports these only qualitatively.
  - name: table
    policies: [primitives]
    objects: [tennis_ball, teddy_bear, bottle]
    trials: 5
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

# Success: the grip holds for 15 s and survives a hit above 0.5 g on a finger
# (prehensile 4 on the soft-hand scale, workers/sim/soft_hand/runner.py).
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
