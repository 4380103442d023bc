# The four objects of seed 001 (Sec. 4: rubber doll, elastic (bouncy) ball,
# plastic cup, corrugated paper cup), grasped there by a five-fingered hand with
# 5x5 fingertip pressure arrays. Sizes/masses are typical retail values
# (estimates). "Bruising" here is being crushed or permanently deformed: the
# thresholds are the Hertz pressures (workers/sim/monitor.py, 1 cm finger pads)
# of a per-contact force of ~2.5 N for the plastic cup (it "cannot withstand
# pressure"), ~3.5 N for the stronger corrugated paper cup, and ~8 N for the doll
# and the ball ("excessive force can lead to irreversible deformation"); the
# small tolerances make a sustained over-squeeze a failed grasp (quality < 3)
# while a contact transient of a few hundredths of a second is not (seed 001 Sec. 4.4).
objects:
  rubber_doll:
    family: toy
    shape: capsule
    size_m: [0.03, 0.05]
    mass_kg: 0.12
    friction: 0.9
    stiffness_n_per_m: 4000
    modulus_pa: 2.0e6
    bruise_threshold_pa: 3.7e5
    bruise_tolerance: 0.6
    rgba: [0.95, 0.75, 0.65, 1]
    description: rubber doll, upright envelope, irregular in the paper (seed 001)
    sources: [seed 001 Sec. 4; estimate]
  elastic_ball:
    family: toy
    shape: sphere
    size_m: [0.03]
    mass_kg: 0.05
    friction: 0.9
    stiffness_n_per_m: 6000
    modulus_pa: 2.0e6
    bruise_threshold_pa: 3.7e5
    bruise_tolerance: 0.6
    rgba: [0.9, 0.2, 0.6, 1]
    description: elastic (bouncy) ball, 6 cm (seed 001)
    sources: [seed 001 Sec. 4; estimate]
  plastic_cup:
    family: household
    shape: cylinder
    size_m: [0.037, 0.05]
    mass_kg: 0.012
    friction: 0.45
    stiffness_n_per_m: 3000
    modulus_pa: 1.0e9
    bruise_threshold_pa: 1.5e7
    bruise_tolerance: 0.3
    rgba: [0.7, 0.85, 1.0, 0.7]
    description: empty thin-walled plastic cup, upright (seed 001); rigid class in the paper
    sources: [seed 001 Sec. 4; typical 250 ml cup (estimate)]
  paper_cup:
    family: household
    shape: cylinder
    size_m: [0.04, 0.045]
    mass_kg: 0.01
    friction: 0.6
    stiffness_n_per_m: 1500
    modulus_pa: 5.0e8
    bruise_threshold_pa: 1.05e7
    bruise_tolerance: 0.3
    rgba: [0.85, 0.7, 0.5, 1]
    description: empty corrugated paper cup (seed 001); dents when squeezed hard
    sources: [seed 001 Sec. 4; estimate]
