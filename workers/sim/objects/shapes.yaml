# Geometric objects of seed 002 (Table 2: cuboid, sphere, ellipsoid, cylinder, can,
# coin, screwdriver; screwdriver is in tools.yaml, shared with seed 004).
# The paper gives no sizes beyond epsilon = 0.15 "about twice the sphere radius"
# in its own scene units; sizes here are chosen to fit the hands of this
# simulator (5-10 cm objects) and are estimates; masses from a density of
# ~500-1000 kg/m3 (plastic / wood). Rigid: they do not bruise.
objects:
  sphere:
    family: shape
    shape: sphere
    size_m: [0.035]
    mass_kg: 0.12
    friction: 0.8
    stiffness_n_per_m: 50000
    modulus_pa: 5.0e7
    rgba: [0.2, 0.4, 0.9, 1]
    description: sphere (seed 002's training object)
    sources: [seed 002 Sec. 2-3 (shape); size/mass estimate]
  cuboid:
    family: shape
    shape: box
    size_m: [0.03, 0.03, 0.03]
    mass_kg: 0.15
    friction: 0.8
    stiffness_n_per_m: 50000
    modulus_pa: 5.0e7
    rgba: [0.2, 0.7, 0.4, 1]
    description: cube / cuboid (seed 002)
    sources: [seed 002 Table 2; size/mass estimate]
  ellipsoid:
    family: shape
    shape: ellipsoid
    size_m: [0.05, 0.03, 0.03]
    mass_kg: 0.14
    friction: 0.8
    stiffness_n_per_m: 50000
    modulus_pa: 5.0e7
    rgba: [0.8, 0.7, 0.2, 1]
    description: ellipsoid (seed 002)
    sources: [seed 002 Table 2; size/mass estimate]
  cylinder:
    family: shape
    shape: cylinder
    size_m: [0.03, 0.05]
    mass_kg: 0.14
    friction: 0.8
    stiffness_n_per_m: 50000
    modulus_pa: 5.0e7
    rgba: [0.6, 0.3, 0.8, 1]
    description: upright cylinder (seed 002)
    sources: [seed 002 Table 2; size/mass estimate]
  can:
    family: shape
    shape: cylinder
    size_m: [0.033, 0.0575]
    mass_kg: 0.345
    friction: 0.4                      # painted aluminium
    stiffness_n_per_m: 40000
    modulus_pa: 5.0e7
    rgba: [0.75, 0.75, 0.8, 1]
    description: drinks can, upright (seed 002 Table 2; seed 004 Table I (U))
    sources:
      - "Ball / Crown standard 330 ml beverage can: 66 mm body diameter, 115 mm tall"
      - "mass: 330 ml of drink (~0.33 kg) plus a ~13 g aluminium can (estimate)"
  coin:
    family: shape
    shape: cylinder
    size_m: [0.012875, 0.0011]
    mass_kg: 0.0085
    friction: 0.35
    stiffness_n_per_m: 100000
    modulus_pa: 1.0e11
    rgba: [0.8, 0.65, 0.3, 1]
    description: coin lying flat (seed 002 Table 2); hard to pick up by design
    sources:
      - "ECB euro coin specifications, 2 euro: 25.75 mm diameter, 2.20 mm thick, 8.50 g"
