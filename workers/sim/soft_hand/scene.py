"""The handover scene: the soft hand on its wrist, one catalog object, and who holds it.

The object is a free body welded (a soft weld: a human grip, or the Velcro of the
paper's pole) to a mocap body, the *holder*: the simulated person's hand during
a handover, the pole during a demonstration. Releasing the object is switching
that weld off. A floor 1 m below the hand catches what falls; a table (a mocap box,
parked under the floor in handovers) carries the object in the table-grasp trials.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from workers.sim.catalog import ObjectSpec
from workers.sim.soft_hand.hand import (
    FINGERS,
    IMUS,
    SEGMENTS,
    WRIST_JOINTS,
    SoftHandParams,
    hand_xml,
)

if TYPE_CHECKING:
    import mujoco

GLOVE_FRICTION = 1.1


def _object_geom(obj: ObjectSpec) -> str:
    s = " ".join(f"{v:.5f}" for v in obj.size_m)
    # The object's own contact parameters win (priority): friction against the rubber
    # glove is the geometric mean of both, softness follows the object's stiffness.
    mu = math.sqrt(obj.friction * GLOVE_FRICTION)
    timeconst = min(0.03, max(0.004, 0.006 * math.sqrt(2.0e4 / obj.stiffness_n_per_m)))
    rgba = " ".join(f"{c:.3f}" for c in obj.rgba)
    ex, ey, ez = (math.radians(a) for a in obj.euler_deg)
    return (
        f'<geom name="object" type="{obj.shape}" size="{s}" euler="{ex:.5f} {ey:.5f} {ez:.5f}" mass="{obj.mass_kg}" '
        f'friction="{mu:.3f} 0.01 0.001" condim="4" priority="2" solref="{timeconst:.4f} 1" '
        f'solimp="0.9 0.97 0.002" contype="1" conaffinity="2" rgba="{rgba}"/>'
    )


def scene_xml(obj: ObjectSpec, params: SoftHandParams | None = None, timestep: float = 0.002) -> str:
    """The whole MJCF of a handover of ``obj`` (object at the origin until placed)."""
    defaults, hand, tendon, actuators = hand_xml(params)
    return f"""
<mujoco model="soft_handover_{obj.id}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep}" integrator="implicitfast" cone="elliptic" impratio="10" noslip_iterations="2"/>
  <default>{defaults}</default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1" contype="4" conaffinity="1" rgba="0.8 0.8 0.8 1"/>
    <light pos="0 0 3" dir="0 0 -1"/>
    {hand}
    <body name="holder" mocap="true" pos="0.3 0 0.5"/>
    <!-- The table of the table-grasp trials (a mocap body, parked under the floor otherwise). -->
    <body name="table" mocap="true" pos="0 0 -1">
      <geom name="table" type="box" size="0.25 0.2 0.02" contype="4" conaffinity="3" rgba="0.55 0.42 0.3 1"/>
    </body>
    <body name="object" pos="0.3 0 0.5">
      <freejoint name="object"/>
      {_object_geom(obj)}
    </body>
  </worldbody>
  {tendon}
  <equality>
    <weld name="grip" body1="holder" body2="object" solref="0.03 1" solimp="0.9 0.95 0.001"/>
  </equality>
  {actuators}
</mujoco>"""


@dataclass
class SoftHandScene:
    """A compiled handover model of one object, with the ids the episode code reads."""

    obj: ObjectSpec
    params: SoftHandParams = field(default_factory=SoftHandParams)
    timestep: float = 0.002
    model: mujoco.MjModel = field(init=False)

    def __post_init__(self) -> None:
        import mujoco

        self.model = mujoco.MjModel.from_xml_string(scene_xml(self.obj, self.params, self.timestep))

    def _id(self, kind: str, name: str) -> int:
        import mujoco

        obj_type = {"body": mujoco.mjtObj.mjOBJ_BODY, "site": mujoco.mjtObj.mjOBJ_SITE,
                    "joint": mujoco.mjtObj.mjOBJ_JOINT, "actuator": mujoco.mjtObj.mjOBJ_ACTUATOR,
                    "geom": mujoco.mjtObj.mjOBJ_GEOM, "sensor": mujoco.mjtObj.mjOBJ_SENSOR}[kind]
        i = int(mujoco.mj_name2id(self.model, obj_type, name))
        if i < 0:
            raise KeyError(f"{kind} {name!r} not in the soft-hand model")
        return i

    @cached_property
    def imu_sites(self) -> np.ndarray:
        return np.array([self._id("site", f"imu_{n}") for n in IMUS])

    @cached_property
    def sensor_slice(self) -> slice:
        """acc (6 x 3) then gyro (6 x 3), contiguous in sensordata."""
        first = int(self.model.sensor_adr[self._id("sensor", "acc_thumb")])
        return slice(first, first + 36)

    @cached_property
    def wrist_qpos(self) -> np.ndarray:
        return np.array([self.model.jnt_qposadr[self._id("joint", j)] for j in WRIST_JOINTS])

    @cached_property
    def wrist_actuators(self) -> np.ndarray:
        return np.array([self._id("actuator", j) for j in WRIST_JOINTS])

    @cached_property
    def synergy(self) -> int:
        return self._id("actuator", "synergy")

    @cached_property
    def synergy_max(self) -> float:
        return float(self.model.actuator_ctrlrange[self.synergy][1])

    @cached_property
    def object_body(self) -> int:
        return self._id("body", "object")

    @cached_property
    def object_qpos(self) -> int:
        return int(self.model.jnt_qposadr[self.model.body_jntadr[self.object_body]])

    @cached_property
    def object_dof(self) -> int:
        return int(self.model.jnt_dofadr[self.model.body_jntadr[self.object_body]])

    @cached_property
    def object_geom(self) -> int:
        return self._id("geom", "object")

    @cached_property
    def holder_mocap(self) -> int:
        return int(self.model.body_mocapid[self._id("body", "holder")])

    @cached_property
    def table_mocap(self) -> int:
        return int(self.model.body_mocapid[self._id("body", "table")])

    @cached_property
    def grasp_site(self) -> int:
        return self._id("site", "grasp_center")

    @cached_property
    def hand_geoms(self) -> frozenset[int]:
        names = ["palm", *(f"{f}_{s}" for f in FINGERS for s in SEGMENTS)]
        return frozenset(self._id("geom", n) for n in names)

    def body(self, name: str) -> int:
        return self._id("body", name)
