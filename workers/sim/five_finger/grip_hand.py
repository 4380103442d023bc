"""Seed 001's hand: the five-fingered hand with 5x5 fingertip pads, on the produce scene's wrist mount.

The same palm, fingers and taxel pads as seed 002's hand (:func:`~.hand.build_palm`,
``HandOptions(fingertip_taxels=(5, 5), grip_actuation=True)``), without its arm
slides and wrist joints: here an impedance-controlled arm (the produce scene's mocap
mount and soft weld) carries it, so the nominal approach / grasp / lift / transport
/ place / release plan, the damage and slip monitor and Table II's scores of
:class:`~workers.sim.env.ProduceGraspEnv` apply unchanged.

Motors (``f_mot`` and action order): one flexor per finger, ``thumb``, ``index``,
``middle``, ``ring``, ``pinky`` (a position servo on the finger's flexor tendon,
whose length is the sum of its three flexion angles), then ``thumb_preshape``, the
thumb's opposition (``thumb_abd``): the paper's action ``[tau_1 .. tau_5]`` is one
torque per finger. ``f_prs`` is the 25 x 5 pressure matrix, row-flattened: finger
by finger (``FINGERS`` order), each pad's 5 rows from the joint to the tip.

Hand frame and grasp: the root body's origin is the palm's centre; the palm stands
upright facing +y with the fingers along +x and the thumb up (a side grasp: a top grasp
leaves the thumb no way to oppose the fingers on objects this size). The plan puts the
palm against the object's side (:meth:`FiveFingerGripHand.grasp_wrist_offset_m`), comes
down to it on a slant from a standoff, and the fingers wrap the object's far side,
pressing it with their distal pads into the palm.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from workers.sim.five_finger.hand import (
    _FLEX_RANGE,
    _FLEXOR_RANGE,
    _LENGTHS,
    _RADIUS,
    FINGERS,
    GRIP_MOMENT_ARMS,
    PALM_HALF,
    HandOptions,
    build_palm,
    taxel_names,
)
from workers.sim.hands import HAND_BITS, HandParts

if TYPE_CHECKING:
    import mujoco

_THUMB_RANGES = ((0.0, 1.0), (0.0, 1.2), (0.0, 1.3))  # thumb mcp, pip, dip (as in hand.py)
THUMB_ABD_RANGE = (0.0, 1.6)
NAMESPACE = "ff/"  # prefix of every name the hand adds to a scene
# The side grasp (see grasp_wrist_offset_m): palm facing +y, fingers along +x, thumb up.
PALM_QUAT = (0.7071067811865476, 0.7071067811865476, 0.0, 0.0)  # +90 degrees about x
NEAR_SIDE_BEHIND_M = 0.006  # the object's near side behind the palm's centre (x)
PALM_GAP_M = 0.0  # between the palm and the object at the grasp
TABLE_CLEARANCE_M = 0.004  # the palm's lower edge above the table


@dataclass(frozen=True, slots=True)
class FiveFingerGripHand:
    """The :class:`~workers.sim.hands.Hand` of seed 001 (hashable: scenes are cached by it).

    Attributes:
        taxels: rows x cols of each fingertip pad (the paper's 5 x 5).
        motor_kp: flexor servo gain (N m per rad of tendon error): a torque command
            ``tau`` becomes the target ``pos + tau / kp`` (:mod:`workers.policies.rlmp_control`).
        motor_max_torque: the flexor's force limit (N m on the tendon, hence at each joint).
        preshape_kp / preshape_max_torque: the thumb opposition servo's gain and limit (soft:
            the thumb swings in against the object, it does not punch it).
    """

    name: str = "five_finger_5x5"
    # Read by the plan (class constants): the thumb's opposition moves with the grasp, from
    # 0 by default (over the side grasp's top, where a swung-in thumb pushes a cup off the
    # fingers); the descent starts this far out from the grasp pose.
    preshape_with_grasp = True
    default_preshape = 0.0
    approach_standoff_m = (0.0, -0.025, 0.0)
    taxels: tuple[int, int] = (5, 5)
    # Compliant: a position command (the glove's, a scripted closure) squeezes with kp per rad
    # past contact, so the grip window of a cup (~0.08 N m a finger) spans 0.3 rad of the
    # tendon's travel, not 0.16 rad (3.6%, less than one operator adjustment) as at 0.5.
    motor_kp: float = 0.25
    motor_max_torque: float = 0.3
    preshape_kp: float = 0.5
    preshape_max_torque: float = 0.4
    friction: float = 1.2

    @property
    def n_taxels(self) -> int:
        return len(FINGERS) * self.taxels[0] * self.taxels[1]

    @property
    def n_motors(self) -> int:
        return len(FINGERS) + 1

    @property
    def motor_ranges(self) -> tuple[tuple[float, float], ...]:
        # The tendon's length is sum(arm * angle) (hand.GRIP_MOMENT_ARMS).
        thumb = (0.0, sum(a * hi for a, (_, hi) in zip(GRIP_MOMENT_ARMS, _THUMB_RANGES, strict=True)))
        fully_curled = sum(a * hi for a, (_, hi) in zip(GRIP_MOMENT_ARMS, _FLEX_RANGE.values(), strict=True))
        long_finger = (0.0, min(_FLEXOR_RANGE[1], fully_curled))
        return (thumb, *(long_finger for _ in FINGERS[1:]), THUMB_ABD_RANGE)

    @property
    def palm_offset_m(self) -> float:
        # The palm stands upright: its lower edge is the hand's lowest point below the wrist.
        return PALM_HALF[1]

    @property
    def reach_m(self) -> float:
        return 0.005

    @property
    def aperture_m(self) -> float:
        return 2 * (PALM_HALF[0] + _LENGTHS["middle"][0]) - 2 * _RADIUS["middle"]

    @property
    def pad_radius_m(self) -> float:
        """Curvature radius of the fingertip pads (for the Hertz pressure estimate)."""
        # The catalog states its crush thresholds as per-contact forces on 1 cm pads (the
        # produce hand's): the same radius keeps a cup crushed at the same force.
        return 0.01

    def grasp_palm_height(self, half_width: float, half_height: float) -> float:
        """Unused by the plan (:meth:`grasp_wrist_offset_m` places this hand): the palm's centre
        at the object's centre."""
        return 0.0

    def grasp_wrist_offset_m(self, half_extents: tuple[float, float, float]) -> tuple[float, float, float]:
        """Where the wrist (the palm's centre) goes relative to the object's centre at the grasp.

        Beside the object (-y) with the palm against it; the object's near side
        ``NEAR_SIDE_BEHIND_M`` behind the palm's centre, so the curling fingers pull it
        into the palm rather than sweep it out past its back edge; the palm's lower edge
        ``TABLE_CLEARANCE_M`` above the table.
        """
        hx, hy, hz = half_extents
        radius = max(hx, hy)
        dz = max(0.0, -hz + PALM_HALF[1] + TABLE_CLEARANCE_M)
        return (-(radius - NEAR_SIDE_BEHIND_M), -(radius + PALM_HALF[2] + PALM_GAP_M), dz)

    def add_to(self, spec: mujoco.MjSpec, mount: Any) -> HandParts:
        """Attach the hand under the world as a free body welded to ``mount`` (a mocap body)."""
        import mujoco

        child = mujoco.MjSpec.from_string(self.mjcf())
        frame = spec.worldbody.add_frame(pos=list(mount.pos), quat=list(mount.quat))
        # Attached names carry a namespace (MuJoCo warns on an empty one): "ff/hand", "ff/taxel_...".
        spec.attach(child, frame=frame, prefix=NAMESPACE)
        hand = spec.body(f"{NAMESPACE}hand")
        hand.add_freejoint(name="hand_free")
        eq = spec.add_equality(
            type=mujoco.mjtEq.mjEQ_WELD, objtype=mujoco.mjtObj.mjOBJ_BODY, name1=mount.name,
            name2=f"{NAMESPACE}hand", name="wrist_weld",
        )
        # The produce scene's impedance-controlled arm (see ReflexHand.add_to).
        eq.solref = [0.04, 1.0]
        eq.solimp = [0.9, 0.9, 0.001, 0.5, 2.0]
        eq.data[:3] = [0.0, 0.0, 0.0]
        eq.data[10] = 1.0
        ns = NAMESPACE
        return HandParts(
            root=f"{ns}hand",
            touch_sensors=tuple(ns + n for n in taxel_names(self.taxels)),
            actuators=(*(f"{ns}{f}_motor" for f in FINGERS), f"{ns}thumb_preshape_motor"),
            motor_tendons=(*(f"{ns}T_{f}_flex" for f in FINGERS), None),
            motor_joints=(*(None for _ in FINGERS), f"{ns}thumb_abd"),
        )

    def mjcf(self) -> str:
        """The hand alone as MJCF: root body ``hand``, its tendons, servos and sensors."""
        root = ET.Element("mujoco", model=self.name)
        ET.SubElement(root, "compiler", angle="radian", autolimits="true")
        default = ET.SubElement(root, "default")
        cls = ET.SubElement(default, "default", {"class": "hand"})
        # The produce scene's collision bits: the hand touches the object and the table,
        # never itself.
        ET.SubElement(cls, "geom", contype=str(HAND_BITS[0]), conaffinity=str(HAND_BITS[1]), condim="4",
                      friction=f"{self.friction:.6g} 0.005 0.0001", solref="0.01 1", solimp="0.95 0.99 0.001")
        ET.SubElement(default, "site", group="3")
        world = ET.SubElement(root, "worldbody")
        hand = ET.SubElement(world, "body", name="hand", gravcomp="1")
        ET.SubElement(hand, "inertial", pos="0 0 0", mass="0.05", diaginertia="5e-5 5e-5 5e-5")
        for tag in ("tendon", "equality", "actuator", "sensor"):
            ET.SubElement(root, tag)
        upright = ET.SubElement(hand, "body", name="mount_plate", gravcomp="1", quat=" ".join(f"{v:.9g}" for v in PALM_QUAT))
        ET.SubElement(upright, "inertial", pos="0 0 0", mass="0.01", diaginertia="1e-6 1e-6 1e-6")
        build_palm(upright, root, HandOptions(fingertip_taxels=self.taxels, grip_actuation=True))
        actuator = root.find("actuator")
        assert actuator is not None
        lo_hi = self.motor_ranges
        for finger, (lo, hi) in zip(FINGERS, lo_hi, strict=False):
            ET.SubElement(actuator, "position", name=f"{finger}_motor", tendon=f"T_{finger}_flex",
                          kp=f"{self.motor_kp:.6g}", ctrlrange=f"{lo:.6g} {hi:.6g}",
                          forcerange=f"{-self.motor_max_torque:.6g} {self.motor_max_torque:.6g}")
        lo, hi = THUMB_ABD_RANGE
        ET.SubElement(actuator, "position", name="thumb_preshape_motor", joint="thumb_abd",
                      kp=f"{self.preshape_kp:.6g}", ctrlrange=f"{lo:.6g} {hi:.6g}",
                      forcerange=f"{-self.preshape_max_torque:.6g} {self.preshape_max_torque:.6g}")
        return ET.tostring(root, encoding="unicode")


__all__ = ["FiveFingerGripHand"]
