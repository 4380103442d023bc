"""A five-fingered anthropomorphic hand, written for graspcamp as MJCF (seed 002).

In the spirit of the MPL hand of the DARPA HAPTIX model that seed 002 used (our own
geometry and numbers, not a copy): 25 joints, 13 actuated, plus 3 translational
degrees of freedom of the arm, hence 16 position actuators, and 19 touch sensors.

Joints (``JOINTS``, in qpos order):

- ``arm_x``, ``arm_y``, ``arm_z``: slides of the hand's mount (the arm), metres.
- ``wrist_pro``, ``wrist_dev``, ``wrist_flex``: wrist pronation, deviation, flexion.
- thumb ``abd mcp pip dip``; index ``abd mcp pip dip``; middle ``mcp pip dip``;
  ring ``abd mcp pip dip``; pinky ``abd mcp pip dip``: 19 finger joints.

Actuators (``ACTUATORS``, the action order): the three slides, the three wrist
joints, the four thumb joints one by one, index abduction, then one flexor per
finger for index, middle, ring and pinky, and pinky abduction. A flexor is a
position actuator on a *fixed tendon* through the finger's three flexion joints:
the tendon's pull bends all three, against each joint's spring, so curling the
finger moves every joint of it and a finger blocked at the proximal phalanx still
wraps its distal ones around the object (an under-actuated, adaptive finger). Ring
abduction is coupled to pinky abduction by a tendon equality (half its angle).

Touch sensors (``TOUCH_SENSORS``, 19): the proximal, middle and distal phalanx of
each finger (15) and four palm zones (the thumb base, the centre, the pinky side
and the heel). A touch sensor reads the summed normal contact force (N) inside
its site.

Variants: :class:`HandOptions` carries ``fingertip_taxels`` (an ``n x m`` grid of
extra touch sites on each distal pad, named ``taxel_<finger>_<row>_<col>``) and
``sensor_hooks``, callables ``hook(ctx)`` that may add sites, sensors or geoms to
any phalanx through :class:`HookContext` before the XML is serialised.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

FINGERS = ("thumb", "index", "middle", "ring", "pinky")
PHALANGES = ("proximal", "middle", "distal")
ARM_JOINTS = ("arm_x", "arm_y", "arm_z")
WRIST_JOINTS = ("wrist_pro", "wrist_dev", "wrist_flex")
FINGER_JOINTS: dict[str, tuple[str, ...]] = {
    "thumb": ("thumb_abd", "thumb_mcp", "thumb_pip", "thumb_dip"),
    "index": ("index_abd", "index_mcp", "index_pip", "index_dip"),
    "middle": ("middle_mcp", "middle_pip", "middle_dip"),
    "ring": ("ring_abd", "ring_mcp", "ring_pip", "ring_dip"),
    "pinky": ("pinky_abd", "pinky_mcp", "pinky_pip", "pinky_dip"),
}
JOINTS: tuple[str, ...] = (
    ARM_JOINTS + WRIST_JOINTS + tuple(j for f in FINGERS for j in FINGER_JOINTS[f])
)
ACTUATORS: tuple[str, ...] = (
    "A_arm_x", "A_arm_y", "A_arm_z", "A_wrist_pro", "A_wrist_dev", "A_wrist_flex",
    "A_thumb_abd", "A_thumb_mcp", "A_thumb_pip", "A_thumb_dip", "A_index_abd",
    "A_index_flex", "A_middle_flex", "A_ring_flex", "A_pinky_flex", "A_pinky_abd",
)
PALM_ZONES = ("palm_thumb", "palm_center", "palm_pinky", "palm_heel")
TOUCH_SENSORS: tuple[str, ...] = tuple(
    f"touch_{f}_{p}" for f in FINGERS for p in PHALANGES
) + tuple(f"touch_{z}" for z in PALM_ZONES)

PALM_HALF = (0.045, 0.042, 0.012)  # palm box half-extents (m): x to the fingers, z to the back
GRASP_SITE = "grasp_center"  # under the palm, where D_op (palm-object distance) is measured
# Phalanx lengths (m): proximal, middle, distal; capsule radius.
_LENGTHS: dict[str, tuple[float, float, float]] = {
    "thumb": (0.038, 0.030, 0.026), "index": (0.044, 0.027, 0.022),
    "middle": (0.048, 0.030, 0.024), "ring": (0.045, 0.028, 0.022),
    "pinky": (0.036, 0.022, 0.019),
}
_RADIUS = {"thumb": 0.0105, "index": 0.009, "middle": 0.0093, "ring": 0.0088, "pinky": 0.0078}
# Finger bases on the palm's front edge (x, y); y > 0 is the thumb side (a right hand, palm down).
_BASE_Y = {"index": 0.029, "middle": 0.009, "ring": -0.011, "pinky": -0.030}
# Flexion: a tendon through MCP, PIP and DIP with unit moment arms; joint springs
# share its pull. Softer distal joints curl first when the proximal one is blocked.
_FLEX_RANGE = {"mcp": (0.0, 1.6), "pip": (0.0, 1.75), "dip": (0.0, 1.4)}
_FLEX_STIFFNESS = {"mcp": 0.12, "pip": 0.2, "dip": 0.3}  # N m / rad
_FLEXOR_RANGE = (0.0, 4.5)
# Under grip actuation the springs only share the tendon's pull out (same ratios, softer):
# seed 001's torques (at most 1.5 N m over five fingers) must squeeze, not hold springs.
_GRIP_SPRING_SCALE = 0.3
# Under grip actuation the flexor's moment arm shrinks from MCP to DIP, as a finger's
# flexor tendon's does (and as a linkage finger's coupling does): the torque command is
# the MCP's, and a fingertip contact feels it over the whole finger's lever rather than
# over the distal phalanx alone (unit arms put the full torque on a 2 cm phalanx).
GRIP_MOMENT_ARMS = (1.0, 0.75, 0.5)  # MCP, PIP, DIP (thumb: its MCP, PIP, DIP)
_ABD_SPRING = 0.3  # N m / rad: the passive spread of index and pinky when nothing actuates it
# The pad (flexor side) of each finger in its phalanx frame: fingers curl to -z, the thumb to -y.
PAD_ANGLE = {"thumb": math.pi, "index": -math.pi / 2, "middle": -math.pi / 2, "ring": -math.pi / 2,
             "pinky": -math.pi / 2}  # tendon length target (sum of the three angles, rad)


@dataclass(frozen=True)
class HookContext:
    """What a sensor hook sees: the phalanx body element and its geometry.

    Attributes:
        finger: ``thumb`` ... ``pinky``, or ``palm`` (then ``phalanx`` is ``palm``).
        phalanx: ``proximal``, ``middle``, ``distal`` or ``palm``.
        body: the body element (add ``site``/``geom`` children to it).
        sensor: the model's ``<sensor>`` element (add sensors reading your sites).
        length_m: the phalanx length along its body x axis (0 for the palm).
        radius_m: the phalanx capsule radius (the palm's half-thickness for the palm).
        pad_angle: where the pad (the flexor side) faces, as the angle in the body's
            y-z plane: the pad's outward normal is ``(0, cos a, sin a)``.
    """

    finger: str
    phalanx: str
    body: ET.Element
    sensor: ET.Element
    length_m: float
    radius_m: float
    pad_angle: float = -math.pi / 2


SensorHook = Callable[[HookContext], None]


@dataclass(frozen=True)
class HandOptions:
    """Variants of the hand (hashable: part of every compiled-model cache key; hooks by identity).

    Attributes:
        fingertip_taxels: ``(rows, cols)`` of touch taxels on each distal pad, or None.
        sensor_hooks: extra sensor builders called for every phalanx and the palm.
        actuator_kp: position gains: (arm N/m, wrist N m/rad, fingers N m/rad).
        grip_actuation: seed 001's torque-controlled variant: the thumb's three flexion
            joints on one tendon like the other fingers (``T_thumb_flex``), index and pinky
            abduction passive springs; the actuators are then the wrist-mounted hand's
            (:mod:`workers.sim.five_finger.grip_hand`), and :func:`build_hand` refuses it.
    """

    fingertip_taxels: tuple[int, int] | None = None
    sensor_hooks: tuple[SensorHook, ...] = field(default_factory=tuple)
    actuator_kp: tuple[float, float, float] = (400.0, 6.0, 1.5)
    grip_actuation: bool = False


def _fmt(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _section(root: ET.Element, tag: str) -> ET.Element:
    found = root.find(tag)  # an Element with no children is falsy: compare with None
    return found if found is not None else _sub(root, tag)


def _sub(parent: ET.Element, tag: str, **attrs: object) -> ET.Element:
    return ET.SubElement(parent, tag, {k: str(v) for k, v in attrs.items()})


def build_hand(
    worldbody: ET.Element,
    root: ET.Element,
    *,
    mount_pos: Sequence[float],
    arm_range: Sequence[tuple[float, float]],
    options: HandOptions | None = None,
) -> None:
    """Add the hand (bodies, tendons, equalities, actuators, sensors) to an MJCF tree.

    Args:
        worldbody: the ``<worldbody>`` element.
        root: the ``<mujoco>`` element (tendon, equality, actuator, sensor sections).
        mount_pos: world position of the arm slides' origin (the palm centre at rest).
        arm_range: (lo, hi) of the x, y and z slides (metres, relative to ``mount_pos``).
    """
    opts = options or HandOptions()
    if opts.grip_actuation:
        raise ValueError("grip_actuation is the wrist-mounted hand's (workers.sim.five_finger.grip_hand)")
    actuator = _section(root, "actuator")

    mount = _sub(worldbody, "body", name="arm_mount", pos=_fmt(*mount_pos), gravcomp=1)
    _sub(mount, "inertial", pos="0 0 0", mass=0.3, diaginertia="1e-3 1e-3 1e-3")
    body = mount
    for name, axis, (lo, hi) in zip(ARM_JOINTS, ("1 0 0", "0 1 0", "0 0 1"), arm_range, strict=True):
        _sub(body, "joint", name=name, type="slide", axis=axis, range=_fmt(lo, hi),
             damping=35, armature=0.05)
        if name != ARM_JOINTS[-1]:
            body = _sub(body, "body", name=f"{name}_link", gravcomp=1)
            _sub(body, "inertial", pos="0 0 0", mass=0.1, diaginertia="1e-4 1e-4 1e-4")
    # Wrist: pronation about the forearm (x), deviation about z, flexion about y.
    wrist_axes = (("wrist_pro", "1 0 0", (-1.57, 1.57)), ("wrist_dev", "0 0 1", (-0.35, 0.35)),
                  ("wrist_flex", "0 1 0", (-1.0, 1.0)))
    for name, axis, (lo, hi) in wrist_axes:
        body = _sub(body, "body", name=f"{name}_link", gravcomp=1)
        _sub(body, "inertial", pos="0 0 0", mass=0.05, diaginertia="5e-5 5e-5 5e-5")
        _sub(body, "joint", name=name, axis=axis, range=_fmt(lo, hi), damping=1.0, armature=0.01)
    build_palm(body, root, opts)

    kp_arm, kp_wrist, kp_finger = opts.actuator_kp
    for name, (lo, hi) in zip(ARM_JOINTS, arm_range, strict=True):
        _sub(actuator, "position", name=f"A_{name}", joint=name, kp=kp_arm, ctrlrange=_fmt(lo, hi),
             forcerange="-60 60")
    for name, _axis, (lo, hi) in wrist_axes:
        _sub(actuator, "position", name=f"A_{name}", joint=name, kp=kp_wrist, ctrlrange=_fmt(lo, hi))
    thumb_ranges = {"thumb_abd": (0.0, 1.6), "thumb_mcp": (0.0, 1.0), "thumb_pip": (0.0, 1.2),
                    "thumb_dip": (0.0, 1.3)}
    for name, (lo, hi) in thumb_ranges.items():
        _sub(actuator, "position", name=f"A_{name}", joint=name, kp=kp_finger, ctrlrange=_fmt(lo, hi))
    _sub(actuator, "position", name="A_index_abd", joint="index_abd", kp=kp_finger, ctrlrange="-0.3 0.3")
    for finger in ("index", "middle", "ring", "pinky"):
        # A flexor's gain acts on the tendon (sum of angles): scaled so the finger is as stiff.
        _sub(actuator, "position", name=f"A_{finger}_flex", tendon=f"T_{finger}_flex", kp=kp_finger,
             ctrlrange=_fmt(*_FLEXOR_RANGE), forcerange="-3 3")
    _sub(actuator, "position", name="A_pinky_abd", joint="pinky_abd", kp=kp_finger, ctrlrange="-0.35 0.1")


def build_palm(parent: ET.Element, root: ET.Element, options: HandOptions | None = None,
               pos: Sequence[float] = (0.0, 0.0, 0.0)) -> ET.Element:
    """Add the palm and the five fingers (joints, flexor tendons, touch sensors) under ``parent``.

    The arm and wrist of seed 002 (:func:`build_hand`) and the wrist mount of seed 001's
    torque-controlled variant (:mod:`workers.sim.five_finger.grip_hand`) share it; the
    actuators are each caller's. Returns the palm body (its origin the palm box's centre).
    """
    opts = options or HandOptions()
    tendon, equality, sensor = (_section(root, t) for t in ("tendon", "equality", "sensor"))
    palm = _sub(parent, "body", name="palm", pos=_fmt(*pos), gravcomp=1)
    _sub(palm, "geom", name="palm", type="box", size=_fmt(*PALM_HALF), mass=0.35,
         rgba="0.85 0.7 0.6 1", **{"class": "hand"})
    _sub(palm, "geom", name="forearm", type="capsule", fromto=_fmt(-0.05, 0, 0.002, -0.13, 0, 0.01),
         size=0.022, mass=0.2, rgba="0.85 0.7 0.6 1", **{"class": "hand"})
    _sub(palm, "site", name=GRASP_SITE, pos=_fmt(0.015, 0.0, -PALM_HALF[2] - 0.02), size=0.005,
         rgba="1 0 0 0.3")
    _palm_touch(palm, sensor)
    for hook in opts.sensor_hooks:
        hook(HookContext("palm", "palm", palm, sensor, 0.0, PALM_HALF[2], -math.pi / 2))

    for finger in FINGERS:
        _finger(palm, finger, tendon, sensor, opts)

    # Ring abduction follows the pinky's at half its angle (one actuator spreads both).
    _sub(tendon, "fixed", name="T_ring_pinky_abd").extend([
        ET.Element("joint", joint="ring_abd", coef="1"), ET.Element("joint", joint="pinky_abd", coef="-0.5")])
    _sub(equality, "tendon", name="E_ring_pinky_abd", tendon1="T_ring_pinky_abd", polycoef="0 0 0 0 0")
    return palm


def _palm_touch(palm: ET.Element, sensor: ET.Element) -> None:
    hz = PALM_HALF[2]
    zones = {  # (x, y) centre and (half x, half y) of each zone on the palm's underside
        "palm_thumb": ((-0.01, 0.025), (0.025, 0.017)),
        "palm_center": ((0.02, 0.0), (0.025, 0.042)),
        "palm_pinky": ((-0.01, -0.025), (0.025, 0.017)),
        "palm_heel": ((-0.038, 0.0), (0.008, 0.042)),
    }
    for zone, ((x, y), (sx, sy)) in zones.items():
        _sub(palm, "site", name=f"S_{zone}", type="box", pos=_fmt(x, y, -hz), size=_fmt(sx, sy, 0.004),
             rgba="0.2 0.6 1 0.2")
        _sub(sensor, "touch", name=f"touch_{zone}", site=f"S_{zone}")


def _finger(palm: ET.Element, finger: str, tendon: ET.Element, sensor: ET.Element,
            opts: HandOptions) -> None:
    lengths, radius = _LENGTHS[finger], _RADIUS[finger]
    if finger == "thumb":
        # At rest the thumb lies beside the palm pointing out and forward; abduction
        # (about the palm's -x axis) swings it down under the palm's thumb side, and
        # its flexion curls the tip forward (+x): it opposes the curled fingers.
        base = _sub(palm, "body", name="thumb_base", pos=_fmt(-0.03, PALM_HALF[1] - 0.008, -PALM_HALF[2]),
                    gravcomp=1)
        _sub(base, "joint", name="thumb_abd", axis="-1 0 0", range="0 1.6", damping=0.05, armature=1e-4)
        _sub(base, "geom", type="sphere", size=radius, mass=0.01, rgba="0.85 0.7 0.6 1",
             **{"class": "hand"})
        parent, first_x = base, 0.0
        joint_names: tuple[str, ...] = ("thumb_mcp", "thumb_pip", "thumb_dip")
        ranges: tuple[tuple[float, float], ...] = ((0.0, 1.0), (0.0, 1.2), (0.0, 1.3))
        # Seed 002: each thumb joint has its own actuator. Grip actuation: one flexor tendon,
        # as the long fingers have, so each finger takes one torque (seed 001's tau_1..tau_5).
        stiffness: tuple[float, ...] = (
            tuple(_GRIP_SPRING_SCALE * _FLEX_STIFFNESS[j] for j in ("mcp", "pip", "dip"))
            if opts.grip_actuation else (0.0, 0.0, 0.0))
        flex_axis, first_euler = "0 0 -1", _fmt(0, 0, 1.2)
    else:
        base = _sub(palm, "body", name=f"{finger}_base", pos=_fmt(PALM_HALF[0], _BASE_Y[finger], 0),
                    gravcomp=1)
        _sub(base, "inertial", pos="0 0 0", mass=0.005, diaginertia="1e-7 1e-7 1e-7")
        if finger != "middle":
            rng = {"index": "-0.3 0.3", "ring": "-0.2 0.1", "pinky": "-0.35 0.1"}[finger]
            # Unactuated under grip actuation: a spring holds the fingers' spread.
            spring = 0.05 if finger == "ring" else (_ABD_SPRING if opts.grip_actuation else 0.0)
            _sub(base, "joint", name=f"{finger}_abd", axis="0 0 1", range=rng, damping=0.05,
                 armature=1e-4, stiffness=spring)
        parent, first_x = base, 0.004
        joint_names = tuple(f"{finger}_{j}" for j in ("mcp", "pip", "dip"))
        ranges = tuple(_FLEX_RANGE[j] for j in ("mcp", "pip", "dip"))
        scale = _GRIP_SPRING_SCALE if opts.grip_actuation else 1.0
        stiffness = tuple(scale * _FLEX_STIFFNESS[j] for j in ("mcp", "pip", "dip"))
        # Flexion about +y curls the phalanx's x axis towards -z: under the palm.
        flex_axis, first_euler = "0 1 0", _fmt(0, 0, 0)
    pad_angle = PAD_ANGLE[finger]
    x = first_x
    for phalanx, joint, length, (lo, hi), k in zip(PHALANGES, joint_names, lengths, ranges, stiffness,
                                                   strict=True):
        body = _sub(parent, "body", name=f"{finger}_{phalanx}", pos=_fmt(x, 0, 0), gravcomp=1,
                    euler=first_euler if phalanx == "proximal" else "0 0 0")
        _sub(body, "joint", name=joint, axis=flex_axis, range=_fmt(lo, hi), damping=0.03,
             armature=1e-4, stiffness=k)
        r = radius * (0.92 if phalanx == "distal" else 1.0)
        _sub(body, "geom", name=f"G_{finger}_{phalanx}", type="capsule",
             fromto=_fmt(0, 0, 0, length, 0, 0), size=r, mass=0.012 * length / 0.03,
             rgba="0.85 0.7 0.6 1", **{"class": "hand"})
        # The sensing zone: the whole phalanx (flexor side and sides), slightly larger.
        _sub(body, "site", name=f"S_{finger}_{phalanx}", type="capsule",
             fromto=_fmt(0, 0, 0, length, 0, 0), size=r + 0.002, rgba="0.2 0.6 1 0.15")
        _sub(sensor, "touch", name=f"touch_{finger}_{phalanx}", site=f"S_{finger}_{phalanx}")
        if phalanx == "distal" and opts.fingertip_taxels is not None:
            _taxels(body, sensor, finger, length, r, pad_angle, opts.fingertip_taxels)
        for hook in opts.sensor_hooks:
            hook(HookContext(finger, phalanx, body, sensor, length, r, pad_angle))
        parent, x = body, length
    if finger != "thumb" or opts.grip_actuation:
        flex = _sub(tendon, "fixed", name=f"T_{finger}_flex")
        arms = GRIP_MOMENT_ARMS if opts.grip_actuation else (1.0, 1.0, 1.0)
        for joint, arm in zip(joint_names, arms, strict=True):
            _sub(flex, "joint", joint=joint, coef=f"{arm:.6g}")


def _taxels(body: ET.Element, sensor: ET.Element, finger: str, length: float, radius: float,
            pad_angle: float, grid: tuple[int, int]) -> None:
    """A ``rows x cols`` grid of touch taxels shaped to the distal pad, fingertip included.

    Rows run along the finger, from ``PAD_START`` of the phalanx to ``PAD_CAP_RAD`` around
    its hemispherical end (where a curled finger meets an object: a grid on the cylinder
    alone read 0 N in a wrapped grasp whose every contact was on the caps); columns run
    across the pad, ``PAD_ARC`` around the flexor side. Each taxel is a thin box tangent to
    the capsule (its z axis the outward normal): MuJoCo's touch sensor adds a contact whose
    point lies inside the box, or whose outward normal ray crosses it. Neighbours leave a
    small gap, so no contact is counted twice.
    """
    rows, cols = int(grid[0]), int(grid[1])
    if rows < 1 or cols < 1:
        raise ValueError(f"fingertip_taxels: need rows, cols >= 1, got {grid}")
    for i, j, pos, (ax, ay, _normal), (hs, ht) in pad_taxels(length, radius, pad_angle, rows, cols):
        name = f"taxel_{finger}_{i}_{j}"
        _sub(body, "site", name=name, type="box", pos=_fmt(*pos), xyaxes=_fmt(*ax, *ay),
             size=_fmt(hs, ht, TAXEL_HALF_DEPTH), rgba="1 0.5 0 0.3")
        _sub(sensor, "touch", name=name, site=name)


PAD_START = 0.15  # the pad starts this far along the distal phalanx (fraction of its length)
PAD_CAP_RAD = math.radians(65)  # ... and wraps this far around the fingertip's end
PAD_ARC = 0.6 * math.pi  # across: +-54 degrees around the flexor side
TAXEL_HALF_DEPTH = 0.002  # m: contact points lie within ~1 mm of the surface
TAXEL_FILL = 0.94  # a taxel covers this fraction of its pitch in each direction


Vec3 = tuple[float, float, float]
PadTaxel = tuple[int, int, Vec3, tuple[Vec3, Vec3, Vec3], tuple[float, float]]


def pad_taxels(length: float, radius: float, pad_angle: float, rows: int, cols: int) -> list[PadTaxel]:
    """Where each taxel of a distal pad lies, in the phalanx frame (x along it, from its joint).

    Returns ``(row, col, centre, (x axis, y axis, outward normal), (half along, half across))``
    per taxel, row 0 nearest the joint, column 0 at ``pad_angle - PAD_ARC / 2``. The pad's
    centreline is measured by arc length: ``(1 - PAD_START) length`` on the cylinder, then
    ``radius * PAD_CAP_RAD`` on the cap, cut into equal rows.
    """
    x0 = PAD_START * length
    cyl, cap = length - x0, radius * PAD_CAP_RAD
    pitch_s = (cyl + cap) / rows
    dpsi = PAD_ARC / cols
    out: list[PadTaxel] = []
    for i in range(rows):
        s = (i + 0.5) * pitch_s
        phi = max(0.0, (s - cyl) / radius)  # polar angle on the cap, 0 on the cylinder
        for j in range(cols):
            psi = pad_angle + dpsi * (j + 0.5) - PAD_ARC / 2
            ny, nz = math.cos(psi), math.sin(psi)
            normal = (math.sin(phi), math.cos(phi) * ny, math.cos(phi) * nz)
            along = (math.cos(phi), -math.sin(phi) * ny, -math.sin(phi) * nz)
            across = (0.0, -nz, ny)  # normal x along, the direction of increasing psi
            base_x = min(x0 + s, length)
            centre = (base_x + radius * normal[0], radius * normal[1], radius * normal[2])
            half = (0.5 * TAXEL_FILL * pitch_s, 0.5 * TAXEL_FILL * radius * dpsi * math.cos(phi))
            out.append((i, j, centre, (along, across, normal), half))
    return out


def taxel_names(grid: tuple[int, int]) -> tuple[str, ...]:
    """The touch sensor names ``fingertip_taxels=grid`` adds, in sensor order per finger."""
    return tuple(f"taxel_{f}_{i}_{j}" for f in FINGERS for i in range(grid[0]) for j in range(grid[1]))


def pressure_matrix(model: Any, data: Any, grid: tuple[int, int] = (5, 5)) -> np.ndarray:
    """The fingertip pressure matrix: each finger's ``rows x cols`` pad, stacked in ``FINGERS`` order.

    For the 5x5 pads this is the paper's 25 x 5 matrix (seed 001, Sec. 3.3): rows 0-4 the
    thumb (row 0 nearest the joint, row 4 on the tip), 5-9 the index, ... 20-24 the
    pinky; column 0 is ``pad_angle - PAD_ARC / 2``. Values are taxel normal forces (N);
    ``matrix[5 * f : 5 * f + 5].reshape(-1)`` is finger f's row-flattened pad.
    """
    return data.sensordata[taxel_addresses(model, grid)].reshape(len(FINGERS) * grid[0], grid[1])


def taxel_addresses(model: Any, grid: tuple[int, int] = (5, 5)) -> np.ndarray:
    """sensordata indices of the taxels in :func:`pressure_matrix` order (not contiguous:
    each finger's taxels follow its phalanx zones in the sensor list)."""
    import mujoco

    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, n) for n in taxel_names(grid)]
    if min(ids) < 0:
        raise ValueError(f"the model has no {grid[0]}x{grid[1]} fingertip taxels")
    return np.asarray(model.sensor_adr[ids], dtype=np.intp)
