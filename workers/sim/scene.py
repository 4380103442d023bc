"""Composable MjSpec scene builder: table + object + hand on a Cartesian wrist mount.

``build_spec`` assembles an ``MjSpec`` from parts (table, one catalog object, a
:class:`~workers.sim.hands.Hand`, and optional :class:`SceneAddon` s such as a
scale under a tray or fingertip IMUs, none of which exist yet);
``compile_scene`` compiles it once and resolves every id the env needs into a
:class:`Scene`. Compiled scenes are cached per (object, hand, config, addons),
because compiling costs far more than a whole trial of stepping.

The wrist mount is a mocap body; the hand is a free body welded to it (a soft
weld: an impedance-controlled arm, not a teleporting one), with gravity
compensation standing in for the arm's controller.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from workers.sim.catalog import ObjectSpec
from workers.sim.hands import OBJECT_BITS, TABLE_BITS, Hand, HandParts, ReflexHand

if TYPE_CHECKING:
    import mujoco

CONTACT_SLOTS = 8  # contacts reported per contact sensor (largest forces first)
CONTACT_STRIDE = 4  # per slot: normal force, two tangential forces, distance (< 0: penetration)
# Contact impedance of the produce (MuJoCo's d, constant over the depth). Under a
# steady load a soft contact is (d / (1 - d)) times stiffer than its dynamics (its
# time constant tc), so with d = 0.95 a contact that carries the catalog stiffness
# at rest responds like one ~20x softer to an impact: a beef tomato dropped 20 cm
# sank 21 mm into the table (a PhysicsError), 4x what the fruit's own spring allows.
# d = 0.7 keeps that ratio at 2.3 (drop depths 2-3x smaller); the lower impedance
# also softens friction by the same ratio, which SceneConfig.impratio gives back.
CONTACT_D = 0.7
TABLE_HALF_XY = (0.6, 0.45)  # the table top; the plane itself is infinite


@dataclass(frozen=True, slots=True)
class SceneConfig:
    """Scene layout and solver settings (part of the compiled-model cache key).

    Attributes:
        timestep: physics step (s).
        table_z: height of the table top (m).
        object_xy: nominal object position on the table (m).
        hand_start: wrist start position (m); the default is 25 cm above the table.
        iterations / ls_iterations / tolerance: constraint solver settings.
    """

    timestep: float = 0.002
    table_z: float = 0.75
    object_xy: tuple[float, float] = (0.0, 0.0)
    hand_start: tuple[float, float, float] = (0.0, 0.0, 1.0)
    iterations: int = 30
    ls_iterations: int = 10
    tolerance: float = 1e-8
    impratio: float = 20.0  # stiffer friction than normal (see CONTACT_D): held produce does not creep


class SceneAddon(Protocol):
    """Something added to a scene after the hand and object (a tray scale, IMUs...).

    ``add_to`` edits the spec; ``observation_keys`` names the extra observation
    entries it provides (read by an env extension through ``observe``).
    """

    name: str

    # Scenes are cached by their arguments, addons included: an addon is a frozen dataclass.
    def __hash__(self) -> int: ...

    def add_to(self, spec: mujoco.MjSpec, parts: HandParts) -> None: ...

    def observation_keys(self) -> Sequence[str]: ...

    def observe(self, model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, np.ndarray]: ...


@dataclass(frozen=True, slots=True)
class Scene:
    """A compiled scene and the ids the env reads every step.

    The model here is the pristine compiled one: envs copy it before changing
    masses, sizes or friction for randomization.
    """

    model: mujoco.MjModel
    obj: ObjectSpec
    hand: Hand
    parts: HandParts
    config: SceneConfig
    addons: tuple[SceneAddon, ...]
    hand_body: int
    object_body: int
    object_geom: int
    mount_mocap: int
    object_qpos: int  # qpos address of the object's free joint
    object_dof: int
    hand_qpos: int
    hand_dof: int
    touch_adr: np.ndarray  # sensordata index of every taxel, f_prs order
    motor_tendons: np.ndarray  # tendon id per motor, -1 when the motor reads a joint
    motor_qpos: np.ndarray  # qpos address per motor, -1 when it reads a tendon
    hand_contacts_adr: int  # sensordata start of the object-vs-hand contact forces
    table_contacts_adr: int
    object_rest_z: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def object_start_pos(self) -> np.ndarray:
        return np.array([*self.config.object_xy, self.object_rest_z])


def contact_solref(obj: ObjectSpec, timestep: float) -> tuple[float, float]:
    """MuJoCo ``solref`` (time constant, damping ratio) giving the object's stiffness.

    With a constant impedance d, a contact at rest under force F penetrates
    ``delta = (1 - d) F tc^2 zeta^2 / m`` (MuJoCo's regularised constraint with
    reference acceleration -k r), so ``K = F / delta`` fixes ``tc``. MuJoCo needs
    ``tc >= 2 timestep``: stiffer objects saturate there.
    """
    zeta = obj.damping_ratio
    tc = math.sqrt(obj.mass_kg / ((1.0 - CONTACT_D) * obj.stiffness_n_per_m)) / zeta
    return (max(tc, 2.0 * timestep), zeta)


def contact_solimp() -> list[float]:
    """MuJoCo ``solimp`` of the produce: the constant impedance ``CONTACT_D``."""
    return [CONTACT_D, CONTACT_D, 0.001, 0.5, 2.0]


def build_spec(
    obj: ObjectSpec,
    hand: Hand | None = None,
    config: SceneConfig | None = None,
    addons: Sequence[SceneAddon] = (),
) -> tuple[mujoco.MjSpec, HandParts]:
    """Assemble the scene's ``MjSpec`` (uncompiled), for callers that add more."""
    import mujoco

    hand_: Hand = hand if hand is not None else ReflexHand()
    config = config or SceneConfig()
    spec = mujoco.MjSpec()
    spec.modelname = f"graspcamp_{hand_.name}_{obj.id}"
    opt = spec.option
    opt.timestep = config.timestep
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.solver = mujoco.mjtSolver.mjSOL_NEWTON
    opt.iterations = config.iterations
    opt.ls_iterations = config.ls_iterations
    opt.tolerance = config.tolerance
    opt.impratio = config.impratio
    spec.compiler.autolimits = True
    spec.compiler.degree = False  # every angle here is in radians

    world = spec.worldbody
    world.add_light(pos=[0, -0.6, config.table_z + 1.2], dir=[0, 0.4, -1])
    world.add_geom(
        name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[*TABLE_HALF_XY, 0.02],
        pos=[0, 0, config.table_z], rgba=[0.55, 0.42, 0.3, 1], contype=TABLE_BITS[0],
        conaffinity=TABLE_BITS[1], friction=[0.8, 0.005, 0.0001],
    )

    half = obj.resting_half_extents_m
    rest_z = config.table_z + half[2]
    body = world.add_body(
        name="object", pos=[*config.object_xy, rest_z], quat=euler_quat(obj.euler_deg)
    )
    body.add_freejoint(name="object_free")
    body.add_geom(
        name="object_geom", type=_geom_type(obj.shape), size=_geom_size(obj), mass=obj.mass_kg,
        rgba=list(obj.rgba), contype=OBJECT_BITS[0], conaffinity=OBJECT_BITS[1], priority=1,
        condim=4, friction=[obj.friction, 0.005, 0.0001],
        solref=list(contact_solref(obj, config.timestep)),
        solimp=contact_solimp(),
    )

    mount = world.add_body(name="mount", pos=list(config.hand_start), quat=[1, 0, 0, 0])
    mount.mocap = True
    parts = hand_.add_to(spec, mount)

    for side, name in (("hand", parts.root), ("table", "table")):
        s = spec.add_sensor(name=f"object_{side}_contacts", type=mujoco.mjtSensor.mjSENS_CONTACT)
        s.objtype = mujoco.mjtObj.mjOBJ_BODY
        s.objname = "object"
        if side == "hand":
            s.reftype, s.refname = mujoco.mjtObj.mjOBJ_XBODY, name  # subtree of the hand
        else:
            s.reftype, s.refname = mujoco.mjtObj.mjOBJ_GEOM, name
        # data = force + dist, reduce = maxforce (2), num slots.
        fields = mujoco.mjtConDataField
        data = (1 << int(fields.mjCONDATA_FORCE)) | (1 << int(fields.mjCONDATA_DIST))
        s.intprm[:3] = [data, 2, CONTACT_SLOTS]
    for addon in addons:
        addon.add_to(spec, parts)
    return spec, parts


def compile_scene(
    obj: ObjectSpec,
    hand: Hand | None = None,
    config: SceneConfig | None = None,
    addons: Sequence[SceneAddon] = (),
) -> Scene:
    """Compile the scene (cached: same arguments, same pristine :class:`Scene`)."""
    hand_: Hand = hand if hand is not None else ReflexHand()
    return _compile_cached(obj, hand_, config or SceneConfig(), tuple(addons))


@lru_cache(maxsize=32)
def _compile_cached(
    obj: ObjectSpec, hand: Hand, config: SceneConfig, addons: tuple[SceneAddon, ...]
) -> Scene:
    import mujoco

    spec, parts = build_spec(obj, hand, config, addons)
    model = spec.compile()

    def sid(name: str) -> int:
        return int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)])

    def jid(name: str) -> int:
        return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name))

    hand_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, parts.root)
    object_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "object")
    mount_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "mount")
    tendons = [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, t) if t else -1
        for t in parts.motor_tendons
    ]
    motor_qpos = [int(model.jnt_qposadr[jid(j)]) if j else -1 for j in parts.motor_joints]
    obj_joint = jid("object_free")
    hand_joint = jid("hand_free")
    return Scene(
        model=model, obj=obj, hand=hand, parts=parts, config=config, addons=addons,
        hand_body=hand_body, object_body=object_body,
        object_geom=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "object_geom"),
        mount_mocap=int(model.body_mocapid[mount_body]),
        object_qpos=int(model.jnt_qposadr[obj_joint]), object_dof=int(model.jnt_dofadr[obj_joint]),
        hand_qpos=int(model.jnt_qposadr[hand_joint]), hand_dof=int(model.jnt_dofadr[hand_joint]),
        touch_adr=np.array([sid(n) for n in parts.touch_sensors], dtype=np.intp),
        motor_tendons=np.array(tendons, dtype=np.intp),
        motor_qpos=np.array(motor_qpos, dtype=np.intp),
        hand_contacts_adr=sid("object_hand_contacts"),
        table_contacts_adr=sid("object_table_contacts"),
        object_rest_z=config.table_z + obj.resting_half_extents_m[2],
    )


def _geom_type(shape: str) -> Any:
    import mujoco

    return {
        "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
        "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
        "box": mujoco.mjtGeom.mjGEOM_BOX,
        "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
        "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    }[shape]


def _geom_size(obj: ObjectSpec) -> list[float]:
    return [*obj.size_m, 0.0, 0.0][:3]


def euler_quat(euler_deg: tuple[float, float, float]) -> list[float]:
    """Quaternion (w, x, y, z) of intrinsic x-y-z Euler angles in degrees."""
    q = np.array([1.0, 0.0, 0.0, 0.0])
    for axis, deg in enumerate(euler_deg):
        half = math.radians(deg) / 2
        r = np.zeros(4)
        r[0] = math.cos(half)
        r[1 + axis] = math.sin(half)
        q = _quat_mul(q, r)
    return [float(v) for v in q]


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ])
