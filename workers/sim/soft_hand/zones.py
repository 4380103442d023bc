"""The 29 contact zones of seed 004 (Fig. 3): distal D1-D13, intermediate I1-I8, proximal P1-P8.

The paper's Fig. 3 (which phalanx and side each label is) is an image the text
does not carry, so the assignment below is ours, kept to what the text says:
D1-D13 are the 13 demonstrated approach directions, all on the sensorised distal
phalanges; I and P are the intermediate and proximal phalanges used only in the
handover; contacts come from underneath (palmar side), the side or the front
(fingertip), never from above. The thumb's "intermediate" and "proximal" zones
are its proximal phalanx and metacarpal.

A zone is a point on a phalanx's surface and the direction the object moves in
to touch it, both in the phalanx's frame (x along it, y its flexion axis, z its
back): palmar ``(a L, 0, -r)`` moving ``+z``; tip ``(L + r, 0, 0)`` moving
``-x``; a side ``(a L, +-r, 0)`` moving ``-+y``.
"""

from __future__ import annotations

from dataclasses import dataclass

from workers.sim.soft_hand.hand import FINGER_GEOMETRY

SIDES = ("palmar", "tip", "radial", "ulnar")


@dataclass(frozen=True, slots=True)
class Zone:
    """One contact zone: ``finger``'s ``segment`` (prox/mid/dist) touched on ``side``."""

    name: str
    finger: str
    segment: str
    side: str

    @property
    def body(self) -> str:
        return f"{self.finger}_{self.segment}"

    def local_contact(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(surface point, object motion direction), in the phalanx frame (metres, unit)."""
        geo = next(f for f in FINGER_GEOMETRY if f.name == self.finger)
        i = ("prox", "mid", "dist").index(self.segment)
        length, r = geo.lengths[i], geo.radius * (1.0 - 0.06 * i)
        a = 0.65 if self.segment == "dist" else 0.5
        if self.side == "palmar":
            return (a * length, 0.0, -r), (0.0, 0.0, 1.0)
        if self.side == "tip":
            return (length + r, 0.0, 0.0), (-1.0, 0.0, 0.0)
        # radial = the side away from the little finger (+y for fingers; the thumb's
        # outer side); ulnar the other one.
        sign = 1.0 if self.side == "radial" else -1.0
        return (a * length, sign * r, 0.0), (0.0, -sign, 0.0)


_TABLE = (
    ("D1", "thumb", "dist", "palmar"), ("D2", "thumb", "dist", "radial"), ("D3", "thumb", "dist", "tip"),
    ("D4", "index", "dist", "palmar"), ("D5", "index", "dist", "tip"), ("D6", "index", "dist", "radial"),
    ("D7", "middle", "dist", "palmar"), ("D8", "middle", "dist", "tip"),
    ("D9", "ring", "dist", "palmar"), ("D10", "ring", "dist", "tip"),
    ("D11", "little", "dist", "palmar"), ("D12", "little", "dist", "tip"), ("D13", "little", "dist", "ulnar"),
    ("I1", "thumb", "mid", "palmar"), ("I2", "thumb", "mid", "radial"),
    ("I3", "index", "mid", "palmar"), ("I4", "index", "mid", "radial"), ("I5", "middle", "mid", "palmar"),
    ("I6", "ring", "mid", "palmar"), ("I7", "little", "mid", "palmar"), ("I8", "little", "mid", "ulnar"),
    ("P1", "thumb", "prox", "palmar"), ("P2", "thumb", "prox", "radial"),
    ("P3", "index", "prox", "palmar"), ("P4", "index", "prox", "radial"), ("P5", "middle", "prox", "palmar"),
    ("P6", "ring", "prox", "palmar"), ("P7", "little", "prox", "palmar"), ("P8", "little", "prox", "ulnar"),
)
ZONES: dict[str, Zone] = {name: Zone(name, f, s, side) for name, f, s, side in _TABLE}
DEMO_DIRECTIONS = tuple(f"D{i}" for i in range(1, 14))
"""The 13 demonstrated directions of Sec. III-A (the distal zones)."""

BUMPS: dict[str, Zone] = {
    f"B{i + 1}": Zone(f"B{i + 1}", f, "dist", "dorsal")
    for i, f in enumerate(("thumb", "index", "middle", "ring", "little"))
}
"""Hits on the back of each fingertip from above (the paper's wrench taps): false positives."""


def zone(name: str) -> Zone:
    """The zone or bump called ``name``; a located error lists the known ones."""
    from workers.errors import UnknownIdError, close_matches

    found = ZONES.get(name) or BUMPS.get(name)
    if found is None:
        known = [*ZONES, *BUMPS]
        raise UnknownIdError("contact zone", name, close_matches(name, known, n=2), known)
    return found


def dorsal_contact(z: Zone) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """A bump's point on the back of the phalanx and its downward motion (phalanx frame)."""
    geo = next(f for f in FINGER_GEOMETRY if f.name == z.finger)
    i = ("prox", "mid", "dist").index(z.segment)
    length, r = geo.lengths[i], geo.radius * (1.0 - 0.06 * i)
    return (0.5 * length, 0.0, r), (0.0, 0.0, -1.0)
