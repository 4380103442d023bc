"""From a catalog noodle strand to the lumped strand bundles the tray is filled with.

Why bundles, and why capsule chains. A tray of 150-300 g of boiled spaghetti holds
150-250 real strands of ~26 cm; simulating each one as a fine capsule chain costs
tens of milliseconds a step on a CPU and would make training impossible on two
cores. What decides a portion's weight is (a) how much noodle mass lies between
the fingers at the chosen place, depth and width and (b) how much more comes
along because strands crossing the grip are pulled out with it (length,
friction, stickiness). So one simulated strand is a *bundle*: ``lump`` real
strands side by side, shortened to ``SEGMENTS x SEGMENT_LENGTH_M``, with the
same mass per length as the bundle of real strands (radius sqrt(lump) x the real
one, same dough density). Two capsule segments joined by a ball joint keep it
flexible (it drapes over the pile and folds round a finger) while it stays
cheap; the joint's stiffness is the bundle's bending stiffness, ``lump x E I /
L`` of a real strand (strands in a bundle bend independently).

The stickiness of wet starch is lumped into friction: bundles slide on one
another with the strand's catalog friction plus ``STICKINESS``. (MuJoCo's adhesion
actuators were tried and dropped: they also pull the noodles onto the tray, and
that pull reads on the force-sensor scale as extra weight, tens of grams.)

The default tray (``SCENE_DEFAULTS`` of the env: 44 bundles, 300 g, the paper's
batch) makes a spaghetti bundle 6.8 g, about 14 real 10.5-cm strand sections side
by side, 7.8 mm thick. Lifted bundles are whole, but the scale reads continuous
weights because a bundle that still touches the pile is partly carried by it.
What the lumping does to the grasped-weight statistics is measured, not assumed:
``bench/seed003_portioning.py --lumping`` compares random grasps in this tray and
in one of twice as many bundles half as heavy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from workers.errors import WorkerError
from workers.sim.catalog import get_object

SEGMENTS = 3
SEGMENT_LENGTH_M = 0.035

STICKINESS = 0.3
"""Added to the strand's friction between bundles: drained noodles cling to one
another (estimate; without it a pinched clump slides apart as it is lifted)."""

STRAND_OF = {"spaghetti": "spaghetti_strand"}
"""Catalog ids whose entry is not itself a strand (food.yaml's ``spaghetti`` is a
50 g heap for the produce hand) -> the id of their strand."""


@dataclass(frozen=True, slots=True)
class Bundle:
    """One simulated strand bundle (all the tray's bundles are alike).

    Attributes:
        noodle: the catalog id of the noodle (``spaghetti``, ``udon``...).
        radius_m: capsule radius of each segment.
        segment_length_m: length of each segment's cylinder part.
        segment_mass_kg: mass of one segment.
        lump: how many real strands one bundle stands for.
        friction: sliding friction coefficient.
        bend_stiffness_nm: ball-joint stiffness between segments (N m / rad).
    """

    noodle: str
    radius_m: float
    segment_length_m: float
    segment_mass_kg: float
    lump: float
    friction: float
    bend_stiffness_nm: float

    @property
    def mass_kg(self) -> float:
        return SEGMENTS * self.segment_mass_kg


def strand_id(noodle: str) -> str:
    """The catalog id of ``noodle``'s single strand."""
    return STRAND_OF.get(noodle, noodle)


def bundle_for(noodle: str, tray_load_g: float, bundles: int) -> Bundle:
    """The bundle that fills a tray with ``tray_load_g`` of ``noodle`` in ``bundles`` pieces.

    Raises:
        WorkerError: the noodle's catalog entry is not a capsule strand.
    """
    strand = get_object(strand_id(noodle))
    if strand.shape != "capsule":
        raise WorkerError(
            f"object {noodle!r} is not a noodle strand (its catalog shape is {strand.shape})",
            hint="portioning objects: spaghetti, champon, udon, soba (workers/sim/objects/noodles.yaml)",
        )
    if bundles < 4 or tray_load_g <= 0:
        raise WorkerError(f"tray of {bundles} bundles and {tray_load_g} g", hint="need >= 4 bundles and a load > 0")
    r, half = strand.size_m
    length = 2.0 * half
    mass_per_m = strand.mass_kg / length
    bundle_mass = tray_load_g / 1000.0 / bundles
    bundle_length = SEGMENTS * SEGMENT_LENGTH_M
    lump = bundle_mass / (mass_per_m * bundle_length)
    inertia = math.pi * r**4 / 4.0
    return Bundle(
        noodle=noodle,
        radius_m=r * math.sqrt(lump),
        segment_length_m=SEGMENT_LENGTH_M,
        segment_mass_kg=bundle_mass / SEGMENTS,
        lump=lump,
        friction=strand.friction + STICKINESS,
        bend_stiffness_nm=lump * strand.modulus_pa * inertia / SEGMENT_LENGTH_M,
    )


__all__ = ["SEGMENTS", "STRAND_OF", "Bundle", "bundle_for", "strand_id"]
