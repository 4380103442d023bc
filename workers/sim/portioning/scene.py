"""The MuJoCo portioning scene: a tray of noodle bundles on a scale, a two-finger gripper.

Layout (metres, world frame): the tray's inner floor is ``TRAY_HALF_XY`` around the
origin at z = 0, walls ``WALL_HEIGHT_M`` high; it is one static body whose force
sensor is the scale (weight of the tray and of everything resting on it, minus
the tray's own tare). A table plane below catches what falls out. The gripper is
a mocap base (the arm, position-controlled) carrying two fingers on slide joints
along x, each driven by a force-limited position actuator (the stepper-driven
fingers of the paper), each plate ending in an inward bend (``HOOK_M``) that slides
under the strands, as the paper's curved fingertips do (Fig. 11). Fingers touch
noodles only, never the tray: they may pass through its walls near the edges.

A grasp (:meth:`PortioningScene.grasp`) is the paper's motion (Fig. 17) with the
transits shortened: open to the width above the pile, descend to the insertion
depth, close, lift, hold still and read the scale; the grasped weight is
``|w_before - w_after|`` (Eq. 5) from the scale, clipped to [0, 200] g (Eq. 6).
:meth:`PortioningScene.drop` carries the portion to a random drop pose over the
tray at least ``delta`` from the previous ones (Sec. 5.1), opens and lets it settle.

The depth view is ray cast (``mj_multiRay``) straight down from a virtual camera
over the tray at ``IMAGE_HW`` pixels: it needs no GL, gives the same image on every
worker, and costs ~1 ms. (EGL offscreen rendering works on the development machine
too, but not on every worker of a cluster.)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from workers.errors import PhysicsError
from workers.sim.portioning.noodles import SEGMENTS, Bundle

TRAY_HALF_XY = (0.08, 0.055)
WALL_HEIGHT_M = 0.07
IMAGE_HW = (24, 32)
"""Depth image rows x columns (y x x): 4.6 x 5.0 mm pixels over the 16 x 11 cm tray."""
CAMERA_Z_M = 0.30
MAX_HEIGHT_M = 0.06
"""Heights above the floor are scaled to 0-255 over this range in the image."""
MAX_WEIGHT_G = 200.0
TIMESTEP_S = 0.004
FINGER_HALF = (0.002, 0.04, 0.03)
"""Finger plate half-sizes: 4 mm thick, 8 cm wide (y), 6 cm tall."""
FINGER_FORCE_N = 10.0
HOOK_M = 0.015
"""How far each fingertip's inward bend reaches under the strands."""
CLOSE_S = 0.2
LIFT_SPEED = 0.25
WIDTH_RANGE_M = (0.02, 0.12)
RELEASE_HALF_M = 0.09
"""Finger travel when releasing: wide enough that no bundle can bridge the two hooks."""
INSERT_MAX_M = 0.03
"""Deepest insertion below the surface. The paper's fingers go down to 1 cm, about
four layers of 2.3 mm strands; a lumped bundle is sqrt(lump) ~ 3.7 times as thick
(workers.sim.portioning.noodles, at the default 300 g tray), so the same four
layers are about 3 cm here."""
LIFT_M = 0.05
FREE_DAMPING = 1.0e-3
"""Viscous damping of every bundle's free motion (N s/m): the water film's drag, and
what keeps the thin capsules' spin stable at the 4 ms step."""
DROP_DELTA_M = 0.025
DROP_HISTORY = 8
STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True, slots=True)
class Physics:
    """Solver budget and the durations of a grasp's phases (what a grasp costs).

    ``LEGACY`` is the first build (0.93 CPU s a grasp). ``CHEAP``, the default, is
    the same up to the moment the grasped weight is read, so a grasp from a given
    pile weighs exactly what it weighs under ``LEGACY`` (a test checks it); after
    that it spends fewer CG iterations (``transit_iterations``) and less time on
    the carry, release and settle, which change only the pile the next grasp meets.
    Cheaper settings before the weighing changed the grasped-weight distribution
    (BENCHMARKS.md, seed 003: KS p = 0.01 over 100 grasps).
    """

    timestep_s: float = TIMESTEP_S
    iterations: int = 30
    ls_iterations: int = 8
    transit_iterations: int = 20
    """CG iterations from the release of the weighed portion to the next grasp."""
    weigh_before_s: float = 0.06
    hold_s: float = 0.08
    weigh_after_s: float = 0.08
    carry_speed: float = 1.0
    open_s: float = 0.1
    slow_rise_m: float = 0.03
    slow_rise_speed: float = 0.3
    rise_speed: float = 2.0
    """Speed of the rise to the parking height once the hooks are clear of the strands."""
    settle_s: float = 0.12
    settle_read_s: float = 0.02


CHEAP = Physics()
LEGACY = Physics(transit_iterations=30, carry_speed=0.6, open_s=0.15, slow_rise_m=0.04, slow_rise_speed=0.2,
                 settle_s=0.2, settle_read_s=0.04)
BRISK = Physics(transit_iterations=15, carry_speed=1.5, open_s=0.08, rise_speed=5.0, settle_s=0.1)
"""A candidate after ``CHEAP``, not adopted: the same up to the weighing, a brisker drop
(fewer CG iterations, faster carry and parking rise, shorter open and settle), 1.26x
cheaper; over 300 grasps in a row its weights' shape moved (KS p = 0.066, fewer
near-empty grasps; BENCHMARKS.md, seed 003). Kept selectable for further checks."""


@dataclass(frozen=True, slots=True)
class GraspResult:
    """What one grasp did.

    Attributes:
        weight_before_g / weight_after_g: scale readings (noodles only, tare removed).
        grasped_g: ``|before - after|`` clipped to [0, 200] (the paper's w_grasp).
        x_m, y_m, z_m: where the finger tips went (z: tip height above the floor).
        width_m: finger opening before closing.
        sim_time_s: simulated seconds of the grasp.
    """

    weight_before_g: float
    weight_after_g: float
    grasped_g: float
    x_m: float
    y_m: float
    z_m: float
    width_m: float
    sim_time_s: float


def _scene_xml(bundle: Bundle, count: int, physics: Physics) -> str:
    hx, hy = TRAY_HALF_XY
    t = 0.008
    wall = WALL_HEIGHT_M / 2
    seg = bundle.segment_length_m
    r = bundle.radius_m
    m = bundle.segment_mass_kg
    fric = f"{bundle.friction} 0.005 0.0001"
    strands = []
    for i in range(count):
        inner = ""
        close = ""
        for k in range(1, SEGMENTS):
            inner += (
                f'<body name="n{i}_{k}" pos="{seg} 0 0"><joint name="b{i}_{k}" type="ball" '
                f'stiffness="{bundle.bend_stiffness_nm:.3e}" damping="{bundle.bend_stiffness_nm * 0.05:.3e}" armature="1e-6"/>'
                f'<geom class="noodle" fromto="0 0 0 {seg} 0 0"/>'
            )
            close += "</body>"
        strands.append(
            f'<body name="n{i}_0" pos="0 0 {0.2 + 0.02 * i}"><joint name="f{i}" type="free" damping="{FREE_DAMPING}"/>'
            f'<geom class="noodle" fromto="0 0 0 {seg} 0 0"/>{inner}{close}</body>'
        )
    fx, fy, fz = FINGER_HALF
    return f"""
<mujoco model="portioning tray">
  <option timestep="{physics.timestep_s}" integrator="implicitfast" cone="pyramidal" solver="CG"
          iterations="{physics.iterations}" ls_iterations="{physics.ls_iterations}" tolerance="1e-6"/>
  <default>
    <geom solref="0.01 1" solimp="0.9 0.95 0.001"/>
    <default class="noodle">
      <geom type="capsule" size="{r:.5f}" mass="{m:.6f}" friction="{fric}" condim="3"
            contype="1" conaffinity="3" margin="0.0005" rgba="{' '.join(map(str, _rgba(bundle)))}"/>
    </default>
    <default class="tray"><geom type="box" contype="1" conaffinity="1" rgba="0.8 0.8 0.85 1" mass="0.05"/></default>
    <default class="finger"><geom type="box" contype="2" conaffinity="0" friction="0.8 0.005 0.0001"
             mass="0.02" rgba="0.2 0.2 0.25 1"/></default>
  </default>
  <worldbody>
    <geom name="table" type="plane" size="0.5 0.5 0.01" pos="0 0 -0.05" contype="1" conaffinity="1"/>
    <body name="tray">
      <site name="scale"/>
      <geom class="tray" size="{hx + t} {hy + t} 0.01" pos="0 0 -0.01"/>
      <geom class="tray" size="{t / 2} {hy + t} {wall}" pos="{hx + t / 2} 0 {wall}"/>
      <geom class="tray" size="{t / 2} {hy + t} {wall}" pos="{-hx - t / 2} 0 {wall}"/>
      <geom class="tray" size="{hx} {t / 2} {wall}" pos="0 {hy + t / 2} {wall}"/>
      <geom class="tray" size="{hx} {t / 2} {wall}" pos="0 {-hy - t / 2} {wall}"/>
    </body>
    <body name="gripper" mocap="true" pos="0 0 0.3">
      <body name="finger_l">
        <joint name="slide_l" type="slide" axis="-1 0 0" range="0.0 0.09" damping="10"/>
        <geom class="finger" size="{fx} {fy} {fz}" pos="{-0.003 - fx} 0 {fz}"/>
        <geom class="finger" type="box" size="{HOOK_M / 2} {fy} 0.002" pos="{-0.003 + HOOK_M / 2} 0 0.002"/>
      </body>
      <body name="finger_r">
        <joint name="slide_r" type="slide" axis="1 0 0" range="0.0 0.09" damping="10"/>
        <geom class="finger" size="{fx} {fy} {fz}" pos="{0.003 + fx} 0 {fz}"/>
        <geom class="finger" type="box" size="{HOOK_M / 2} {fy} 0.002" pos="{0.003 - HOOK_M / 2} 0 0.002"/>
      </body>
    </body>
    {''.join(strands)}
  </worldbody>
  <actuator>
    <position name="grip_l" joint="slide_l" kp="400" forcerange="{-FINGER_FORCE_N} {FINGER_FORCE_N}" ctrlrange="0 0.09"/>
    <position name="grip_r" joint="slide_r" kp="400" forcerange="{-FINGER_FORCE_N} {FINGER_FORCE_N}" ctrlrange="0 0.09"/>
  </actuator>
  <sensor><force name="scale" site="scale"/></sensor>
</mujoco>"""


def _rgba(bundle: Bundle) -> tuple[float, ...]:
    from workers.sim.catalog import get_object
    from workers.sim.portioning.noodles import strand_id

    return tuple(get_object(strand_id(bundle.noodle)).rgba)


class PortioningScene:
    """The compiled tray scene; one instance per env, reused across piles.

    Args:
        bundle: the bundle the tray is filled with.
        count: how many bundles.
        physics: solver budget and phase durations.
    """

    def __init__(self, bundle: Bundle, count: int, physics: Physics = CHEAP) -> None:
        self.bundle = bundle
        self.count = count
        self.physics = physics
        self.model = mujoco.MjModel.from_xml_string(_scene_xml(bundle, count, physics))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._tray = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "tray")
        self._tare_n = float(m.body_mass[self._tray]) * 9.81
        self._roots = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"n{i}_0") for i in range(count)]
        )
        self._segments = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"n{i}_{k}") for i in range(count) for k in range(SEGMENTS)]
        )
        self._free_qpos = np.array([m.jnt_qposadr[m.body_jntadr[b]] for b in self._roots])
        self._free_dofs = np.concatenate(
            [np.arange(m.jnt_dofadr[m.body_jntadr[b]], m.jnt_dofadr[m.body_jntadr[b]] + 6) for b in self._roots]
        )
        self._ball_qpos = np.array(
            [m.jnt_qposadr[m.body_jntadr[b]] for b in self._segments if b not in set(self._roots)]
        )
        self._grip_act = np.array([0, 1])
        self._slides = np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]
                                 for n in ("slide_l", "slide_r")])
        self._drops: list[tuple[float, float]] = []
        self._rays = self._ray_grid()
        # A pinhole camera at CAMERA_Z_M over the tray's centre, one ray per pixel
        # through the pixel's point on the floor (unit directions: dist is metres).
        self._camera = np.array([0.0, 0.0, CAMERA_Z_M])
        dirs = np.column_stack([self._rays, np.full(len(self._rays), -CAMERA_Z_M)])
        self._ray_dirs = (dirs / np.linalg.norm(dirs, axis=1, keepdims=True)).ravel()
        self._geomgroup = np.zeros(6, dtype=np.uint8)
        self._geomgroup[0] = 1
        gripper_bodies = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in ("gripper", "finger_l", "finger_r")}
        # The depth camera sees the tray and the noodles, not the parked gripper.
        for g in range(m.ngeom):
            if m.geom_bodyid[g] in gripper_bodies:
                m.geom_group[g] = 3
        self.sim_time_s = 0.0
        self.last_weight_g = 0.0
        """The last settled scale reading (what w_tray shows)."""

    # ------------------------------------------------------------------ piles

    def new_pile(self, rng: np.random.Generator, settle_s: float = 0.8) -> None:
        """Drop every bundle into the tray in crossed layers and let the pile settle."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        hx, hy = TRAY_HALF_XY
        r = self.bundle.radius_m
        length = SEGMENTS * self.bundle.segment_length_m
        order = rng.permutation(self.count)
        z = r + 0.002
        placed = 0
        layer = 0
        while placed < self.count:
            # Layers cross at +-0.3 rad (every bundle lies mostly along x, the long side),
            # one bundle per lane across y, so that no two start overlapping.
            yaw_layer = 0.3 if layer % 2 == 0 else -0.3
            extent_y = length * abs(np.sin(yaw_layer)) + 2 * r + 0.01
            lanes = max(int(2 * hy // extent_y), 1)
            lane_w = 2 * hy / lanes
            for lane in range(lanes):
                if placed == self.count:
                    break
                i = int(order[placed])
                yaw = yaw_layer + rng.uniform(-0.08, 0.08)
                c, s = np.cos(yaw), np.sin(yaw)
                # The root sits at one end: keep the whole bundle inside the walls.
                x_lo, x_hi = -hx + r + 0.003, hx - r - 0.003 - c * length
                y_mid = -hy + (lane + 0.5) * lane_w
                x0 = rng.uniform(x_lo, max(x_hi, x_lo + 1e-4))
                y0 = y_mid - s * length / 2 + rng.uniform(-0.1, 0.1) * lane_w
                a = self._free_qpos[i]
                d.qpos[a : a + 3] = (x0, y0, z)
                d.qpos[a + 3 : a + 7] = (np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2))
                placed += 1
            z += 2.3 * r
            layer += 1
        for a in self._ball_qpos:
            bend = rng.uniform(-0.15, 0.15)
            d.qpos[a : a + 4] = (np.cos(bend / 2), 0.0, 0.0, np.sin(bend / 2))
        d.ctrl[self._grip_act] = RELEASE_HALF_M
        d.qpos[self._slides] = RELEASE_HALF_M
        d.mocap_pos[0] = (0.0, 0.0, 0.35)
        self._drops.clear()
        # Lower the layers in slowly (heavy drag) so nothing bounces over the walls,
        # then let the pile relax with the normal drag.
        m.dof_damping[self._free_dofs] = FREE_DAMPING * 30.0
        self._run(settle_s * 0.6)
        m.dof_damping[self._free_dofs] = FREE_DAMPING
        self._run(settle_s * 0.4)
        self._read_scale(0.04)
        # Kinematics of the settled state (what the depth view sees), as restore() has it.
        mujoco.mj_forward(m, d)

    def snapshot(self) -> np.ndarray:
        """The full integration state (with the scale's last reading and the drop history)."""
        state = np.empty(mujoco.mj_stateSize(self.model, STATE), dtype=np.float64)
        mujoco.mj_getState(self.model, self.data, state, STATE)
        drops = np.full(2 * DROP_HISTORY, np.nan)
        drops[: 2 * len(self._drops)] = np.ravel(self._drops)
        return np.concatenate([state, [self.last_weight_g], drops])

    def restore(self, snapshot: np.ndarray) -> None:
        """Return to a :meth:`snapshot` (positions, velocities, warm start, controls)."""
        n = mujoco.mj_stateSize(self.model, STATE)
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_setState(self.model, self.data, snapshot[:n], STATE)
        mujoco.mj_forward(self.model, self.data)
        self.last_weight_g = float(snapshot[n])
        drops = snapshot[n + 1 :]
        self._drops = [(float(x), float(y)) for x, y in drops.reshape(-1, 2) if not np.isnan(x)]

    # ------------------------------------------------------------------ sensing

    def scale_g(self) -> float:
        """The scale's instantaneous reading: noodle weight on the tray (tare removed), grams.

        The force between the tray and the world: the tray's weight (tared) plus every
        contact force the noodles press on it with; at rest it reads the load to +-1 g.
        """
        return (float(self.data.sensordata[2]) - self._tare_n) / 9.81 * 1000.0

    def _read_scale(self, seconds: float) -> float:
        """Step for ``seconds`` and return the scale's mean reading over them (a settled scale)."""
        n = max(round(seconds / self.physics.timestep_s), 1)
        total = 0.0
        for _ in range(n):
            self._step()
            total += self.scale_g()
        self.last_weight_g = total / n
        return self.last_weight_g

    def tray_mass_g(self) -> float:
        """Noodle mass inside the tray's walls (from the bodies; for checks, not the agent)."""
        xpos = self.data.xpos[self._segments]
        hx, hy = TRAY_HALF_XY
        inside = (np.abs(xpos[:, 0]) < hx) & (np.abs(xpos[:, 1]) < hy) & (xpos[:, 2] > -0.01) & (xpos[:, 2] < WALL_HEIGHT_M)
        return float(inside.sum()) * self.bundle.segment_mass_kg * 1000.0

    def _ray_grid(self) -> np.ndarray:
        rows, cols = IMAGE_HW
        hx, hy = TRAY_HALF_XY
        xs = -hx + (np.arange(cols) + 0.5) * (2 * hx / cols)
        ys = hy - (np.arange(rows) + 0.5) * (2 * hy / rows)  # row 0 at +y, as an image seen from above
        gx, gy = np.meshgrid(xs, ys)
        return np.stack([gx.ravel(), gy.ravel()], axis=1)

    def height_map(self) -> np.ndarray:
        """Height of the top surface above the tray floor at every pixel (rows x cols, m)."""
        m, d = self.model, self.data
        n = len(self._rays)
        geomid = np.zeros(n, dtype=np.int32)
        dist = np.zeros(n, dtype=np.float64)
        mujoco.mj_multiRay(
            m, d, self._camera, self._ray_dirs, self._geomgroup, 1, -1, geomid, dist, None, n, 2 * CAMERA_Z_M
        )
        height = np.where(dist >= 0, CAMERA_Z_M + dist * self._ray_dirs[2::3], 0.0)
        return np.clip(height, 0.0, MAX_HEIGHT_M).reshape(IMAGE_HW)

    def pixel_xy(self, row: int, col: int) -> tuple[float, float]:
        x, y = self._rays[row * IMAGE_HW[1] + col]
        return float(x), float(y)

    # ------------------------------------------------------------------ acting

    def grasp(self, x: float, y: float, insert_m: float, width_m: float, surface_m: float) -> GraspResult:
        """Grasp at (x, y), tips ``insert_m`` below ``surface_m``, opened to ``width_m``."""
        d = self.data
        t0 = self.sim_time_s
        ph = self.physics
        before = self._read_scale(ph.weigh_before_s)
        width = float(np.clip(width_m, *WIDTH_RANGE_M))
        half = width / 2 - 0.003
        tip_z = max(surface_m - insert_m, 0.003)
        top = float(self.height_map().max()) + 0.01
        self._set_fingers(half)
        d.mocap_pos[0] = (x, y, max(top, tip_z + 0.01))
        d.qpos[self._slides] = half
        d.qvel[:] = np.where(np.isin(np.arange(self.model.nv), self._slide_dofs()), 0.0, d.qvel)
        self._move_to((x, y, tip_z), speed=0.4)
        self._close(CLOSE_S)
        self._move_to((x, y, tip_z + LIFT_M), speed=LIFT_SPEED)
        self._run(ph.hold_s)  # let the portion stop swinging before it is weighed
        after = self._read_scale(ph.weigh_after_s)
        grasped = float(np.clip(abs(before - after), 0.0, MAX_WEIGHT_G))
        return GraspResult(before, after, grasped, x, y, float(tip_z), width, self.sim_time_s - t0)

    def drop(self, rng: np.random.Generator) -> tuple[float, float]:
        """Carry what is held to a random drop pose over the tray, release it, let it settle."""
        hx, hy = TRAY_HALF_XY
        for _ in range(50):
            p = (float(rng.uniform(-hx + 0.025, hx - 0.025)), float(rng.uniform(-hy + 0.02, hy - 0.02)))
            if all(np.hypot(p[0] - q[0], p[1] - q[1]) >= DROP_DELTA_M for q in self._drops):
                break
        self._drops.append(p)
        del self._drops[:-DROP_HISTORY]
        ph = self.physics
        z = float(self.data.mocap_pos[0][2])
        self.model.opt.iterations = ph.transit_iterations
        try:
            self._move_to((p[0], p[1], z), speed=ph.carry_speed)
            self._open(ph.open_s)
            # Rise slowly first: strands draped over the hooks slide off instead of flying.
            self._move_to((p[0], p[1], z + ph.slow_rise_m), speed=ph.slow_rise_speed)
            self._move_to((p[0], p[1], 0.3), speed=ph.rise_speed)
            self._run(ph.settle_s)
        finally:
            # The tray's reading after the drop (w_tray) wants converged contact forces:
            # at 10 iterations a settled 100 g pile read 107 g.
            self.model.opt.iterations = ph.iterations
        self._read_scale(ph.settle_read_s)
        return p

    # ------------------------------------------------------------------ internals

    def _slide_dofs(self) -> list[int]:
        m = self.model
        return [int(m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]) for n in ("slide_l", "slide_r")]

    def _set_fingers(self, half: float) -> None:
        self.data.ctrl[self._grip_act] = max(half, 0.0)

    def _close(self, seconds: float) -> None:
        start = float(self.data.ctrl[0])
        n = max(round(seconds / self.physics.timestep_s), 1)
        for i in range(n):
            self._set_fingers(start * (1 - (i + 1) / n))
            self._step()

    def _open(self, seconds: float) -> None:
        """Open to the release travel gradually: a snap open flings strands out of the tray."""
        start = float(self.data.ctrl[0])
        n = max(round(seconds / self.physics.timestep_s), 1)
        for i in range(n):
            self._set_fingers(start + (RELEASE_HALF_M - start) * (i + 1) / n)
            self._step()

    def _move_to(self, target: Sequence[float], speed: float) -> None:
        d = self.data
        start = d.mocap_pos[0].copy()
        goal = np.asarray(target, dtype=np.float64)
        n = max(int(np.ceil(np.linalg.norm(goal - start) / (speed * self.physics.timestep_s))), 1)
        for i in range(n):
            d.mocap_pos[0] = start + (goal - start) * (i + 1) / n
            self._step()

    def _run(self, seconds: float) -> None:
        for _ in range(max(round(seconds / self.physics.timestep_s), 1)):
            self._step()

    def _step(self) -> None:
        m, d = self.model, self.data
        mujoco.mj_step(m, d)
        self.sim_time_s += self.physics.timestep_s
        if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            raise PhysicsError("portioning scene: MuJoCo reset the simulation (bad qacc)")


__all__ = ["BRISK", "CHEAP", "IMAGE_HW", "LEGACY", "MAX_WEIGHT_G", "TRAY_HALF_XY", "GraspResult", "Physics", "PortioningScene"]
