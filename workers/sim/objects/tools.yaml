# The objects handed over in seed 004 (Table I, (A)-(V)), plus the tennis ball of
# its primitive identification and its table-grasp experiments (tennis ball,
# teddy bear, water bottle); the can (U) is in shapes.yaml (shared with seed 002).
# Each is one MuJoCo primitive of the object's rough envelope. Sizes and masses come
# from a standard or a manufacturer's specification where one exists (cited in
# `sources:`); where none does, the source says "estimate" and what the value is
# typical of. The paper names the objects but gives no sizes or models, so a
# campaign about one particular tool should override them. Long objects lie along x.
# Rigid ones do not bruise (bruise_threshold_pa omitted); the teddy bear is soft.
# Caveat: the standards' and manufacturers' figures were written down on 2026-12-20 on a
# machine without network access, from the documents as remembered; they were not
# re-checked against the documents themselves (do that before publishing a result on them).
objects:
  screwdriver:            # (A); also seed 002 Table 2
    family: tool
    shape: capsule
    size_m: [0.013, 0.085]
    euler_deg: [0, 90, 0]
    mass_kg: 0.09
    friction: 0.6
    stiffness_n_per_m: 50000
    modulus_pa: 2.0e9
    rgba: [0.9, 0.8, 0.1, 1]
    description: screwdriver, handle + shaft envelope (seed 004 (A), seed 002)
    sources:
      - "seed 004 Table I (A)"
      - "estimate: ISO 2380 fixes slotted blade tips, not handle or length; a 200 mm screwdriver (100 mm blade, 26 mm handle) of ~90 g, the common workshop size"
  wrench:                 # (B)
    family: tool
    shape: box
    size_m: [0.085, 0.013, 0.004]
    mass_kg: 0.12
    friction: 0.45
    stiffness_n_per_m: 100000
    modulus_pa: 2.0e11
    rgba: [0.7, 0.7, 0.72, 1]
    description: open-end wrench (seed 004 (B))
    sources:
      - "seed 004 Table I (B)"
      - "length: DIN 3113 / ISO 7738 combination wrench, 13 mm size, about 170 mm overall (manufacturers' catalogues list 165-178 mm)"
      - "mass: estimate (~120 g, steel bar of that envelope); no standard fixes it"
  reel:                   # (C)
    family: tool
    shape: cylinder
    size_m: [0.035, 0.02]
    mass_kg: 0.1
    friction: 0.6
    stiffness_n_per_m: 50000
    modulus_pa: 2.0e9
    rgba: [0.3, 0.3, 0.35, 1]
    description: reel (of tape or wire), flat on the table (seed 004 (C))
    sources:
      - "seed 004 Table I (C)"
      - "estimate: the paper shows no size; a 70 mm x 40 mm reel of tape or wire, ~100 g"
  battery_aa:             # (D)
    family: tool
    shape: cylinder
    size_m: [0.00725, 0.02525]
    euler_deg: [0, 90, 0]
    mass_kg: 0.023
    friction: 0.4
    stiffness_n_per_m: 100000
    modulus_pa: 1.0e11
    rgba: [0.1, 0.1, 0.1, 1]
    description: AA battery, 14.5 x 50.5 mm, lying (seed 004 (D))
    sources:
      - "IEC 60086-2 LR6 (AA): diameter 13.5-14.5 mm, height 49.2-50.5 mm"
      - "mass: Energizer E91 AA alkaline datasheet, 23 g"
  pliers:                 # (E)
    family: tool
    shape: box
    size_m: [0.09, 0.025, 0.008]
    mass_kg: 0.25
    friction: 0.55
    stiffness_n_per_m: 100000
    modulus_pa: 2.0e11
    rgba: [0.8, 0.15, 0.15, 1]
    description: pliers (seed 004 (E))
    sources:
      - "seed 004 Table I (E)"
      - "length: ISO 5746 combination pliers, 180 mm nominal size"
      - "mass: estimate (~250 g, typical of 180 mm combination pliers in catalogues)"
  plier:                  # (F)
    family: tool
    shape: box
    size_m: [0.08, 0.02, 0.007]
    mass_kg: 0.15
    friction: 0.55
    stiffness_n_per_m: 100000
    modulus_pa: 2.0e11
    rgba: [0.15, 0.35, 0.8, 1]
    description: the second, smaller pliers of seed 004 (F)
    sources:
      - "seed 004 Table I (F)"
      - "length: ISO 5745 long-nose pliers, 160 mm nominal size"
      - "mass: estimate (~150 g)"
  hammer:                 # (G)
    family: tool
    shape: capsule
    size_m: [0.016, 0.15]
    euler_deg: [0, 90, 0]
    mass_kg: 0.6
    friction: 0.6
    stiffness_n_per_m: 100000
    modulus_pa: 2.0e9
    rgba: [0.55, 0.35, 0.15, 1]
    description: hammer, handle envelope (head mass lumped) (seed 004 (G))
    sources:
      - "seed 004 Table I (G)"
      - "16 oz claw hammer: the trade size names the head, 16 oz = 454 g; overall ~0.6 kg and ~330 mm (estimate: handle mass and length vary by maker)"
  hotglue_gun:            # (H)
    family: tool
    shape: box
    size_m: [0.08, 0.02, 0.07]
    mass_kg: 0.25
    friction: 0.6
    stiffness_n_per_m: 50000
    modulus_pa: 2.0e9
    rgba: [0.9, 0.4, 0.1, 1]
    description: hot-glue gun, standing (seed 004 (H))
    sources:
      - "seed 004 Table I (H)"
      - "estimate: a full-size (11 mm stick) glue gun, ~160 x 140 mm, ~250 g; no standard"
  caliper:                # (I)
    family: tool
    shape: box
    size_m: [0.118, 0.03, 0.006]
    mass_kg: 0.17
    friction: 0.4
    stiffness_n_per_m: 100000
    modulus_pa: 2.0e11
    rgba: [0.75, 0.75, 0.75, 1]
    description: vernier caliper (seed 004 (I))
    sources:
      - "seed 004 Table I (I)"
      - "DIN 862 vernier caliper, 150 mm measuring range: ~235 mm overall (manufacturers' data)"
      - "mass: estimate (~170 g, steel 150 mm calipers list 150-190 g)"
  pen:                    # (J)
    family: tool
    shape: capsule
    size_m: [0.004, 0.0705]
    euler_deg: [0, 90, 0]
    mass_kg: 0.006
    friction: 0.5
    stiffness_n_per_m: 50000
    modulus_pa: 2.0e9
    rgba: [0.1, 0.2, 0.7, 1]
    description: ballpoint pen (seed 004 (J))
    sources:
      - "seed 004 Table I (J)"
      - "BIC Cristal ballpoint: ~150 mm long with cap, ~8 mm across the hexagon (manufacturer's product data)"
      - "mass: estimate (~6 g for the pen and cap)"
  stapler:                # (K)
    family: tool
    shape: box
    size_m: [0.07, 0.02, 0.03]
    mass_kg: 0.25
    friction: 0.5
    stiffness_n_per_m: 100000
    modulus_pa: 2.0e9
    rgba: [0.2, 0.2, 0.2, 1]
    description: desk stapler (seed 004 (K))
    sources:
      - "seed 004 Table I (K)"
      - "estimate: a half-strip desk stapler, ~140 x 40 x 60 mm, ~250 g; no standard"
  bottle:                 # (L); also the water bottle of the table experiments
    family: household
    shape: cylinder
    size_m: [0.0325, 0.1]
    mass_kg: 0.52
    friction: 0.45
    stiffness_n_per_m: 20000
    modulus_pa: 1.0e8
    rgba: [0.6, 0.8, 0.95, 0.8]
    description: 500 ml water bottle, full, upright (seed 004 (L) and its table experiment)
    sources:
      - "seed 004 Table I (L); Sec. IV-B: it had water moving inside"
      - "500 ml of water is 0.50 kg (density 1.0 g/ml); a 500 ml PET bottle adds ~10-20 g (estimate)"
      - "size: estimate (~65 x 200 mm, typical 500 ml PET water bottle; no standard)"
  torch:                  # (M)
    family: tool
    shape: cylinder
    size_m: [0.0125, 0.073]
    euler_deg: [0, 90, 0]
    mass_kg: 0.12
    friction: 0.5
    stiffness_n_per_m: 100000
    modulus_pa: 7.0e10
    rgba: [0.15, 0.15, 0.15, 1]
    description: torch (flashlight), lying (seed 004 (M))
    sources:
      - "seed 004 Table I (M)"
      - "estimate: a 2 x AA mini torch, ~146 mm long, ~25 mm across, ~120 g with batteries (two IEC 60086 AA cells are 46 g)"
  computer_mouse:         # (N)
    family: household
    shape: ellipsoid
    size_m: [0.0495, 0.03, 0.0195]
    mass_kg: 0.075
    friction: 0.5
    stiffness_n_per_m: 50000
    modulus_pa: 2.0e9
    rgba: [0.3, 0.3, 0.3, 1]
    description: computer mouse (seed 004 (N))
    sources:
      - "seed 004 Table I (N)"
      - "Logitech M185 wireless mouse (manufacturer's spec): 99 x 60 x 39 mm, 75 g with battery"
  cell_phone:             # (O)
    family: household
    shape: box
    size_m: [0.0739, 0.0344, 0.00425]
    mass_kg: 0.163
    friction: 0.4
    stiffness_n_per_m: 100000
    modulus_pa: 7.0e10
    rgba: [0.05, 0.05, 0.05, 1]
    description: smartphone lying flat (seed 004 (O))
    sources:
      - "seed 004 Table I (O)"
      - "Samsung Galaxy S9 (2018, manufacturer's spec): 147.7 x 68.7 x 8.5 mm, 163 g"
  eraser:                 # (P)
    family: household
    shape: box
    size_m: [0.0325, 0.0115, 0.0065]
    mass_kg: 0.025
    friction: 0.9
    stiffness_n_per_m: 20000
    modulus_pa: 5.0e6
    rgba: [0.95, 0.9, 0.85, 1]
    description: eraser (seed 004 (P))
    sources:
      - "seed 004 Table I (P)"
      - "Staedtler Mars plastic 526 50 eraser (manufacturer's spec): 65 x 23 x 13 mm"
      - "mass: estimate from its volume (19 cm3) at ~1.3 g/cm3 (PVC eraser)"
  lighter:                # (Q)
    family: household
    shape: box
    size_m: [0.0125, 0.007, 0.04]
    mass_kg: 0.021
    friction: 0.45
    stiffness_n_per_m: 50000
    modulus_pa: 2.0e9
    rgba: [0.9, 0.1, 0.4, 1]
    description: disposable lighter, standing (seed 004 (Q))
    sources:
      - "seed 004 Table I (Q)"
      - "estimate: a BIC J26 Maxi-size disposable lighter, ~80 x 25 x 14 mm, ~21 g full (retail listings)"
  table_tennis_ball:      # (R)
    family: toy
    shape: sphere
    size_m: [0.02]
    mass_kg: 0.0027
    friction: 0.4
    stiffness_n_per_m: 8000
    modulus_pa: 2.0e9
    rgba: [1.0, 1.0, 1.0, 1]
    description: table tennis ball, 40 mm, 2.7 g (seed 004 (R))
    sources:
      - "ITTF Handbook, Laws of Table Tennis 2.3: 40 mm diameter, 2.7 g"
  human_hand:             # (S)
    family: household
    shape: box
    size_m: [0.095, 0.043, 0.015]
    mass_kg: 0.42
    friction: 0.9
    stiffness_n_per_m: 15000  # soft tissue over bone: a few mm under tens of N
    modulus_pa: 1.0e5
    rgba: [0.9, 0.7, 0.6, 1]
    description: stand-in for a human hand offered to the robot (seed 004 (S)); a flat box
    sources:
      - "seed 004 Table I (S)"
      - "size: adult hand ~190 x 86 mm (anthropometric tables, e.g. Pheasant & Haslegrave, Bodyspace, 50th-percentile man); 30 mm thick (estimate)"
      - "mass: 0.6 % of body mass (Dempster's segment data, Winter, Biomechanics and Motor Control of Human Movement, Table 4.1) for a 70 kg person"
  mug:                    # (T)
    family: household
    shape: cylinder
    size_m: [0.041, 0.048]
    mass_kg: 0.34
    friction: 0.5
    stiffness_n_per_m: 100000
    modulus_pa: 7.0e10
    rgba: [0.95, 0.95, 0.9, 1]
    description: ceramic mug, upright, handle omitted (seed 004 (T))
    sources:
      - "seed 004 Table I (T)"
      - "the 11 oz ceramic mug (the sublimation-blank standard size): ~82 mm across, ~96 mm tall, ~340 g empty (suppliers' data; estimate, no formal standard)"
  teddy_bear:             # (V); also the table experiments
    family: toy
    shape: ellipsoid
    size_m: [0.06, 0.05, 0.09]
    mass_kg: 0.15
    friction: 0.9
    stiffness_n_per_m: 1500
    modulus_pa: 5.0e4
    rgba: [0.6, 0.4, 0.2, 1]
    description: small plush teddy bear, sitting (seed 004 (V)); soft, does not bruise
    sources:
      - "seed 004 Table I (V)"
      - "estimate: a small plush bear, ~18 cm sitting, ~150 g; no standard"
  tennis_ball:
    family: toy
    shape: sphere
    size_m: [0.0335]
    mass_kg: 0.0577
    friction: 0.9
    stiffness_n_per_m: 20000
    modulus_pa: 5.0e6
    rgba: [0.8, 0.95, 0.2, 1]
    description: tennis ball, seed 004's primitive-identification object (on a pole there)
    sources:
      - "ITF Rules of Tennis, Appendix I: diameter 6.54-6.86 cm, mass 56.0-59.4 g (midpoints used)"
