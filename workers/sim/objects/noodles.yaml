# Boiled noodle strands for seed 003's portioning scene (workers/sim/portioning).
# Each entry is ONE cooked strand as a capsule: size_m = (radius, half-length),
# mass_kg = that strand's mass (pi r^2 L x density of cooked dough, ~1.05-1.1 g/cm3),
# friction = strand on strand / finger for oiled, drained noodles (estimate),
# modulus_pa = Young's modulus of the cooked dough (sets the bending stiffness).
# The scene lumps several such strands into one simulated bundle of the same
# mass per length (see workers/sim/portioning/noodles.py).
#
# The paper (seed 003 Sec. 5.2) orders them: champon strands are thicker and larger
# than spaghetti, udon larger than spaghetti but thinner than champon, soba the
# thinnest and the lightest. The diameters below follow that order.
# `spaghetti` itself is the 50 g heap of food.yaml; its strand is spaghetti_strand.
objects:
  spaghetti_strand:
    family: food
    shape: capsule
    size_m: [0.00115, 0.13]      # 2.3 mm cooked (1.8 mm dry, ~25% swelling), 26 cm
    mass_kg: 0.00119             # pi (1.15 mm)^2 x 26 cm x 1.1 g/cm3
    friction: 0.3
    modulus_pa: 5.0e+5
    rgba: [0.95, 0.85, 0.45, 1]
    description: one boiled, drained and oiled spaghetti strand (seed 003)
    sources:
      - "Wikipedia, Spaghetti: dry spaghetti about 2 mm in diameter, 25-30 cm long"
      - "Barilla n.5 spaghetti, 1.78 mm dry diameter (maker's data sheet)"
      - "cooked-pasta density ~1.1 g/cm3 and ~25% diameter swelling on boiling (estimates)"
      - "cooked-pasta Young's modulus 0.1-1 MPa (order of magnitude, texture-analysis literature; estimate)"
  champon:
    family: food
    shape: capsule
    size_m: [0.0017, 0.125]      # 3.4 mm boiled, 25 cm
    mass_kg: 0.00250             # pi (1.7 mm)^2 x 25 cm x 1.1 g/cm3
    friction: 0.3
    modulus_pa: 6.0e+5
    rgba: [0.96, 0.9, 0.6, 1]
    description: a boiled Nagasaki champon noodle strand (kansui wheat noodle, thick)
    sources:
      - "Wikipedia, Champon: thick wheat noodles boiled in the soup (Nagasaki)"
      - "seed 003 Sec. 5.2: thicker and larger strands than spaghetti"
      - "3.4 mm boiled diameter, 1.1 g/cm3 (estimates in that order)"
  udon:
    family: food
    shape: capsule
    size_m: [0.0015, 0.13]       # 3.0 mm boiled, 26 cm
    mass_kg: 0.00193             # pi (1.5 mm)^2 x 26 cm x 1.05 g/cm3
    friction: 0.25
    modulus_pa: 3.0e+5
    rgba: [0.98, 0.97, 0.9, 1]
    description: a boiled udon strand (soft wheat noodle)
    sources:
      - "Japanese Agricultural Standard for dried noodles: udon at least 1.7 mm wide (hiyamugi 1.3-1.7, somen under 1.3)"
      - "Wikipedia, Udon: thick wheat-flour noodle"
      - "seed 003 Sec. 5.2: larger than spaghetti, thinner than champon; 3.0 mm boiled (estimate)"
  soba:
    family: food
    shape: capsule
    size_m: [0.0008, 0.12]       # 1.6 mm boiled, 24 cm
    mass_kg: 0.00051             # pi (0.8 mm)^2 x 24 cm x 1.05 g/cm3
    friction: 0.35
    modulus_pa: 4.0e+5
    rgba: [0.55, 0.45, 0.35, 1]
    description: a boiled soba strand (buckwheat noodle, the thinnest)
    sources:
      - "Wikipedia, Soba: thin buckwheat noodles, cut about 1.3 mm square (kiri soba)"
      - "seed 003 Sec. 5.2: the thinnest strands and the lowest overall weight"
      - "1.6 mm boiled, 1.05 g/cm3 (estimates)"
