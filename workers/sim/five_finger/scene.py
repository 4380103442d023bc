"""The seed-002 scene: a table bounded by four walls, one catalog object, the hand.

:func:`scene_xml` writes the whole MJCF (the hand from :mod:`.hand`);
:func:`compile_scene` compiles it once per (object, options) and resolves the ids
the env needs into a :class:`FiveFingerScene`. The world frame has its origin on
the table top, z up; the hand starts above the table, palm down, fingers along +x.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from workers.sim.catalog import ObjectSpec, get_object
from workers.sim.five_finger.hand import (
    ACTUATORS,
    GRASP_SITE,
    JOINTS,
    TOUCH_SENSORS,
    HandOptions,
    build_hand,
)

if TYPE_CHECKING:
    import mujoco

TABLE_HALF = 0.25  # the table top inside the walls is 50 x 50 cm
WALL_HEIGHT = 0.08  # the visible (green) walls
# Above them, transparent walls and a lid keep a knocked or thrown object in the box:
# an object that leaves the table makes D_op (and the reach penalty) unbounded.
ENCLOSURE_HEIGHT = 0.5
HAND_MOUNT = (-0.06, 0.0, 0.20)  # palm centre at rest, 20 cm above the table
# Slide ranges relative to the mount: the palm can reach the whole walled table
# and come down until the fingers touch it.
ARM_RANGE = ((-0.18, 0.26), (-0.22, 0.22), (-0.19, 0.10))
OBJECT_XY = (0.02, 0.0)  # nominal object position (under the grasp centre + reach)


@dataclass(frozen=True, slots=True)
class SceneOptions:
    """Physics and variant settings of the compiled model (part of its cache key)."""

    timestep: float = 0.004
    hand: HandOptions = field(default_factory=HandOptions)


def _fmt(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _euler_quat(euler_deg: tuple[float, float, float]) -> tuple[float, float, float, float]:
    """xyz (extrinsic-free, MuJoCo's default 'xyz' intrinsic) Euler degrees to a quaternion."""
    q = np.array([1.0, 0.0, 0.0, 0.0])
    for axis, deg in zip(np.eye(3), euler_deg, strict=True):
        h = math.radians(deg) / 2
        r = np.array([math.cos(h), *(math.sin(h) * axis)])
        w1, x1, y1, z1 = q
        w2, x2, y2, z2 = r
        q = np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                      w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])
    return tuple(float(v) for v in q)  # type: ignore[return-value]


def _object_geom(body: ET.Element, obj: ObjectSpec) -> None:
    s = obj.size_m
    attrs: dict[str, str] = {"name": "object", "rgba": _fmt(*obj.rgba), "mass": f"{obj.mass_kg:.6g}",
                             "friction": _fmt(obj.friction, 0.01, 0.001), "condim": "4",
                             "contype": "1", "conaffinity": "1", "priority": "1"}
    if obj.shape == "box":
        attrs.update(type="box", size=_fmt(*s))
    elif obj.shape == "sphere":
        attrs.update(type="sphere", size=_fmt(s[0]))
    elif obj.shape == "ellipsoid":
        attrs.update(type="ellipsoid", size=_fmt(*s))
    else:  # cylinder, capsule: radius, half-length
        attrs.update(type=obj.shape, size=_fmt(s[0], s[1]))
    ET.SubElement(body, "geom", attrs)


def scene_xml(obj: ObjectSpec, options: SceneOptions | None = None) -> str:
    """The full MJCF text of the scene with ``obj`` resting at the nominal position."""
    opts = options or SceneOptions()
    root = ET.Element("mujoco", model=f"five_finger_{obj.id}")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=f"{opts.timestep:.6g}", integrator="implicitfast",
                  cone="elliptic", impratio="10")
    ET.SubElement(root, "size", memory="20M")
    default = ET.SubElement(root, "default")
    hand_cls = ET.SubElement(default, "default", {"class": "hand"})
    # Hand geoms touch the object, table and walls but not each other (contype 1, conaffinity 0).
    ET.SubElement(hand_cls, "geom", contype="1", conaffinity="0", condim="4", friction="1.2 0.02 0.001",
                  solref="0.01 1", solimp="0.95 0.99 0.001")
    ET.SubElement(default, "site", group="3")
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="640", offheight="480")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 -0.4 1.2", dir="0 0.3 -1", diffuse="0.8 0.8 0.8")
    ET.SubElement(world, "camera", name="overview", pos="0.55 -0.55 0.5", xyaxes="0.707 0.707 0 -0.35 0.35 0.87")
    static = {"contype": "0", "conaffinity": "1", "condim": "3", "friction": "0.8 0.01 0.001"}
    ET.SubElement(world, "geom", name="table", type="box", pos=_fmt(0, 0, -0.02),
                  size=_fmt(TABLE_HALF + 0.02, TABLE_HALF + 0.02, 0.02), rgba="0.55 0.42 0.3 1", attrib=static)
    for i, (x, y, hx, hy) in enumerate((
        (TABLE_HALF + 0.01, 0, 0.01, TABLE_HALF + 0.02), (-TABLE_HALF - 0.01, 0, 0.01, TABLE_HALF + 0.02),
        (0, TABLE_HALF + 0.01, TABLE_HALF, 0.01), (0, -TABLE_HALF - 0.01, TABLE_HALF, 0.01),
    )):
        ET.SubElement(world, "geom", name=f"wall_{i}", type="box", pos=_fmt(x, y, WALL_HEIGHT / 2),
                      size=_fmt(hx, hy, WALL_HEIGHT / 2), rgba="0.3 0.7 0.3 1", attrib=static)
        upper = (ENCLOSURE_HEIGHT - WALL_HEIGHT) / 2
        ET.SubElement(world, "geom", name=f"glass_{i}", type="box", pos=_fmt(x, y, WALL_HEIGHT + upper),
                      size=_fmt(hx, hy, upper), rgba="0 0 0 0", group="4", attrib=static)
    ET.SubElement(world, "geom", name="lid", type="box", pos=_fmt(0, 0, ENCLOSURE_HEIGHT + 0.01),
                  size=_fmt(TABLE_HALF + 0.02, TABLE_HALF + 0.02, 0.01), rgba="0 0 0 0", group="4",
                  attrib=static)
    rest_z = obj.resting_half_extents_m[2]
    body = ET.SubElement(world, "body", name="object", pos=_fmt(*OBJECT_XY, rest_z),
                         quat=_fmt(*_euler_quat(obj.euler_deg)))
    ET.SubElement(body, "freejoint", name="object_free")
    _object_geom(body, obj)
    build_hand(world, root, mount_pos=HAND_MOUNT, arm_range=ARM_RANGE, options=opts.hand)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


@dataclass(frozen=True)
class FiveFingerScene:
    """A compiled scene and the ids the env reads every step.

    Attributes:
        qpos_idx / qvel_idx: addresses of the 25 hand joints (``JOINTS`` order).
        touch_adr: sensordata addresses of the 19 touch sensors (``TOUCH_SENSORS`` order).
        object_qpos: address of the object's free joint (xyz then quaternion).
        rest_z: the object's centre height when resting.
        base_mass / base_inertia: the object's mass and inertia before density scaling.
    """

    obj: ObjectSpec
    options: SceneOptions
    model: mujoco.MjModel
    qpos_idx: np.ndarray
    qvel_idx: np.ndarray
    touch_adr: np.ndarray
    object_body: int
    object_geom: int
    object_qpos: int
    object_dof: int
    grasp_site: int
    palm_body: int
    ctrl_low: np.ndarray
    ctrl_high: np.ndarray
    rest_z: float
    base_mass: float
    base_inertia: np.ndarray


@lru_cache(maxsize=16)
def compile_scene(object_id: str, options: SceneOptions | None = None) -> FiveFingerScene:
    """Compile the scene of ``object_id`` (cached: each env copies nothing but MjData)."""
    import mujoco

    opts = options or SceneOptions()
    obj = get_object(object_id)
    model = mujoco.MjModel.from_xml_string(scene_xml(obj, opts))
    jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in JOINTS]
    sid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, s) for s in TOUCH_SENSORS]
    aid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in ACTUATORS]
    assert aid == list(range(len(ACTUATORS))), "actuators must be declared in ACTUATORS order"
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    free = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "object_free")
    return FiveFingerScene(
        obj=obj, options=opts, model=model,
        qpos_idx=np.array([model.jnt_qposadr[j] for j in jid]),
        qvel_idx=np.array([model.jnt_dofadr[j] for j in jid]),
        touch_adr=np.array([model.sensor_adr[s] for s in sid]),
        object_body=body,
        object_geom=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "object"),
        object_qpos=int(model.jnt_qposadr[free]), object_dof=int(model.jnt_dofadr[free]),
        grasp_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, GRASP_SITE),
        palm_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "palm"),
        ctrl_low=model.actuator_ctrlrange[:, 0].copy(), ctrl_high=model.actuator_ctrlrange[:, 1].copy(),
        rest_z=float(obj.resting_half_extents_m[2]),
        base_mass=float(model.body_mass[body]), base_inertia=model.body_inertia[body].copy(),
    )
