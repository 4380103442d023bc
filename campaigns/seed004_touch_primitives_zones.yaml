# Seed 004 at every zone: all 29 contact zones on four of its objects (a phone, a pen,
# a wrench, a table-tennis ball), with the primitives and closing in place, plus the
# 10 bump taps: 242 trials, about 8 minutes on this 2-core machine under load. The
# reduced campaign (seed004_touch_primitives_reduced.yaml) is the few-minute one.
# Same policies, training (39 demonstrations) and scoring as seed004_touch_primitives.yaml.
name: seed004_touch_primitives_zones
description: Seed 004 handovers at all 29 zones on 4 objects (thin, flat, small), with and without primitives.
seed: 4
backend: sim

objects: [cell_phone, pen, wrench, table_tennis_ball, tennis_ball]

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
    objects: [cell_phone, pen, wrench, table_tennis_ball]
    trials: 1
    conditions:
      cartesian:
        contact: [D1, D2, D3, D4, D5, D6, D7, D8, D9, D10, D11, D12, D13, I1, I2, I3, I4, I5, I6, I7, I8, P1, P2, P3, P4, P5, P6, P7, P8]
  # The same handovers (same seeds: same speeds, yaws, hits) without primitives.
  - name: baseline
    policies: [close_in_place]
    objects: [cell_phone, pen, wrench, table_tennis_ball]
    trials: 1
    conditions:
      cartesian:
        contact: [D1, D2, D3, D4, D5, D6, D7, D8, D9, D10, D11, D12, D13, I1, I2, I3, I4, I5, I6, I7, I8, P1, P2, P3, P4, P5, P6, P7, P8]
  - name: bumps
    policies: [primitives]
    objects: [wrench]
    trials: 2
    conditions:
      cartesian:
        contact: [B1, B2, B3, B4, B5]

success:
  min_prehensile: 4.0

analysis:
  comparisons:
    - a: primitives
      b: close_in_place
      test: mcnemar
      pair_by: cell
      blocks: [handover, baseline]

sim:
  duration_s: 20.0
