"""``graspcamp/ProduceGrasp-v0``: grasp one catalog object with the tactile hand.

Observation (Dict, float64): ``g_pos`` (7: wrist xyz + unit quaternion wxyz),
``f_prs`` (27 taxel forces, N), ``f_mot`` (4 motor positions: three tendon
lengths in rad of joint travel, the preshape angle), ``obj_rel`` (7: object pose
in the wrist frame), ``time`` (1, s).

Action Box(-1, 1, (10,)): wrist linear velocity (3, x ``max_lin_speed``) and
angular velocity (3, world frame, x ``max_ang_speed``), then the four motor
targets mapped linearly onto their ranges (-1 open, +1 fully closed). The wrist
command moves the mount (a mocap body); the hand follows through a soft weld,
and the mount never runs more than ``MAX_LAG_M`` ahead of the hand, as an arm's
impedance controller would saturate. ``targets_to_action`` turns a wanted wrist
pose and motor targets into the action that reaches them in one control step
(clipped to the speed limits).

Physics runs ``n_substeps`` MuJoCo steps per ``env.step`` (2 ms x 10 = 50 Hz by
default). Instability (MuJoCo's automatic reset after a bad qacc/qpos/qvel,
an object flying off or sinking into the table) raises
:class:`~workers.errors.PhysicsError`.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from workers.errors import PhysicsError, WorkerError
from workers.sim.catalog import ObjectSpec, get_object
from workers.sim.hands import Hand
from workers.sim.monitor import TrialMonitor
from workers.sim.plan import PlanOptions, PrehensilePlan, make_plan
from workers.sim.randomize import Draw, Randomization
from workers.sim.render import RENDER_MODES, FrameRenderer, available_modes
from workers.sim.rewards import REWARDS, RewardFn
from workers.sim.scene import (
    CONTACT_SLOTS,
    CONTACT_STRIDE,
    TABLE_HALF_XY,
    Scene,
    SceneConfig,
    compile_scene,
    contact_solref,
    euler_quat,
)
from workers.sim.settings import (
    DEFAULT_CONTROL_HZ,
    DEFAULT_DURATION_S,
    DEFAULT_MAX_ANG_SPEED,
    DEFAULT_MAX_LIN_SPEED,
    DEFAULT_TIMESTEP_S,
)

MAX_LAG_M = 0.015  # mount ahead of the hand: with the weld's ~5 kN/m, at most ~75 N of push
MAX_OBJECT_SPEED = 20.0  # m/s: nothing in a grasp trial moves this fast
MAX_PENETRATION_M = 0.01  # or half the object's thinnest half-extent, or its squeeze depth
SOFT_SQUEEZE_N = 80.0  # about the hardest pinch of the hand near its knuckles
# ndarray.sum / .min without their Python wrappers (the very reductions they call).
_ADD_REDUCE = np.add.reduce
_MIN_REDUCE = np.minimum.reduce
_SENSOR_BIT = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)
_BADQVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
_BADQPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)
_WARNINGS = (
    "mjWARN_INERTIA", "mjWARN_CONTACTFULL", "mjWARN_CNSTRFULL", "mjWARN_BADQPOS",
    "mjWARN_BADQVEL", "mjWARN_BADQACC", "mjWARN_BADCTRL",
)




class ProduceGraspEnv(gym.Env[dict[str, Any], np.ndarray]):
    """Grasp a catalog object from the table with the tactile 3-finger hand.

    Args:
        object: catalog id.
        object_overrides: field -> value replacements for the catalog entry.
        randomization: see :class:`~workers.sim.randomize.Randomization`; may be
            replaced per episode with ``reset(options={"randomization": {...}})``.
        duration_s: episode length (truncation), s; the defaults are
            :mod:`workers.sim.settings`'s (a trial's, except ``reward``: RL's here).
        timestep_s: physics step, s.
        control_hz: env steps per second (physics substeps = 1 / (hz * timestep)).
        reward: ``reach_lift`` (seed 002), ``lift``, ``none``, or a callable(env).
        reward_epsilon_m: reach radius of ``reach_lift`` (default 2x the object's
            radius + 3 cm of palm clearance).
        max_lin_speed / max_ang_speed: wrist speed at action +-1 (m/s, rad/s).
        plan: :class:`~workers.sim.plan.PlanOptions` fields for the nominal plan.
        hand: the hand (the ReFlex-like one by default).
    """

    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 50}  # noqa: RUF012

    def __init__(
        self,
        object: str = "navel_orange",  # the campaign's word (shadows the builtin here only)
        object_overrides: Mapping[str, Any] | None = None,
        randomization: Mapping[str, Any] | Randomization | None = None,
        *,
        duration_s: float = DEFAULT_DURATION_S,
        timestep_s: float = DEFAULT_TIMESTEP_S,
        control_hz: float = DEFAULT_CONTROL_HZ,
        reward: str | RewardFn = "reach_lift",
        reward_epsilon_m: float | None = None,
        max_lin_speed: float = DEFAULT_MAX_LIN_SPEED,
        max_ang_speed: float = DEFAULT_MAX_ANG_SPEED,
        plan: Mapping[str, Any] | PlanOptions | None = None,
        hand: Hand | None = None,
        scene_config: SceneConfig | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise WorkerError(
                f"render_mode {render_mode!r} is not supported", hint="one of " + ", ".join(RENDER_MODES)
            )
        self.render_mode = render_mode
        timestep = float(timestep_s)
        n_sub = round(1.0 / (control_hz * timestep)) if control_hz > 0 and timestep > 0 else 0
        if n_sub < 1 or not (0 < timestep <= 0.05) or duration_s <= 0:
            raise WorkerError(
                f"sim settings: timestep_s={timestep}, control_hz={control_hz}, duration_s={duration_s}",
                hint="need 0 < timestep_s <= 0.05, control_hz <= 1/timestep_s, duration_s > 0",
            )
        self.base_object: ObjectSpec = get_object(object, object_overrides)
        config = scene_config or SceneConfig(timestep=timestep)
        if config.timestep != timestep:
            raise WorkerError("scene_config.timestep and timestep_s differ")
        self.scene: Scene = compile_scene(self.base_object, hand, config)
        self.model: mujoco.MjModel = copy.copy(self.scene.model)  # ours to randomize
        self.data = mujoco.MjData(self.model)
        self.hand = self.scene.hand
        self.n_substeps = n_sub
        self.dt = n_sub * timestep
        self.duration_s = duration_s
        self.max_steps = max(1, round(duration_s / self.dt))
        self.max_lin_speed = float(max_lin_speed)
        self.max_ang_speed = float(max_ang_speed)
        if isinstance(reward, str):
            if reward not in REWARDS:
                raise WorkerError(f"unknown reward {reward!r}", hint="known: " + ", ".join(REWARDS))
            self._reward: RewardFn = REWARDS[reward]
        else:
            self._reward = reward
        self._reward_epsilon = reward_epsilon_m
        self.randomization = (
            randomization if isinstance(randomization, Randomization)
            else Randomization.from_mapping(randomization)
        )
        self.plan_options = plan if isinstance(plan, PlanOptions) else PlanOptions.from_mapping(plan)

        ranges = np.array(self.hand.motor_ranges, dtype=float)
        self._motor_lo = ranges[:, 0].copy()
        self._motor_span = ranges[:, 1] - ranges[:, 0]
        n_tax, n_mot = self.hand.n_taxels, self.hand.n_motors
        # Generous finite bounds (gymnasium's checker frowns on infinite ones);
        # the episode ends before the object leaves the table, far inside them.
        pose_lo = np.array([-10.0, -10.0, -10.0, -1.0, -1.0, -1.0, -1.0])
        big = 1.0e4
        self.observation_space = spaces.Dict({
            "g_pos": spaces.Box(pose_lo, -pose_lo, (7,), np.float64),
            "f_prs": spaces.Box(0.0, big, (n_tax,), np.float64),
            "f_mot": spaces.Box(-big, big, (n_mot,), np.float64),
            "obj_rel": spaces.Box(pose_lo, -pose_lo, (7,), np.float64),
            "time": spaces.Box(0.0, big, (1,), np.float64),
        })
        self.n_actions = 6 + n_mot
        self.action_space = spaces.Box(-1.0, 1.0, (self.n_actions,), np.float32)
        self._bind_views()
        self._draw = Draw()
        self.object: ObjectSpec = self.base_object
        self._object_limits()
        self.plan: PrehensilePlan = self._make_plan()
        self.monitor = TrialMonitor(
            self.object, self.object_rest_z, self._pad_radius(), self.plan.carry_path_m
        )
        self.steps = 0
        self._expected_time = 0.0
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt),
                         "render_modes": available_modes(RENDER_MODES)}  # fmt: skip
        self._frames: FrameRenderer | None = None

    def render(self) -> np.ndarray | None:
        """A frame in the env's ``render_mode`` (None without one, or for ``human``)."""
        if self.render_mode is None:
            return None
        if self._frames is None:
            self._frames = FrameRenderer(self.model, self.render_mode)
        return self._frames.render(self.data)

    def close(self) -> None:
        if self._frames is not None:
            self._frames.close()
            self._frames = None

    # ------------------------------------------------------------------ wiring

    def _bind_views(self) -> None:
        """Numpy views into MjData, taken once (MjData is never reallocated)."""
        sc, d = self.scene, self.data
        self._hand_pos = d.xpos[sc.hand_body]
        self._hand_quat = d.xquat[sc.hand_body]
        self.object_pos = d.xpos[sc.object_body]
        self._obj_quat = d.xquat[sc.object_body]
        self._mocap_pos = d.mocap_pos[sc.mount_mocap]
        self._mocap_quat = d.mocap_quat[sc.mount_mocap]
        self._obj_vel = d.qvel[sc.object_dof : sc.object_dof + 3]
        adr = sc.touch_adr
        if len(adr) and np.array_equal(adr, np.arange(adr[0], adr[0] + len(adr))):
            self._touch = d.sensordata[adr[0] : adr[0] + len(adr)]
            self._touch_idx: np.ndarray | None = None
        else:
            self._touch = d.sensordata
            self._touch_idx = adr
        h, t, n, k = sc.hand_contacts_adr, sc.table_contacts_adr, CONTACT_SLOTS, CONTACT_STRIDE
        self._hand_normals = d.sensordata[h : h + k * n : k]
        self._table_normals = d.sensordata[t : t + k * n : k]
        if t != h + k * n:  # build_spec adds the two contact sensors one after the other
            raise WorkerError("scene: the object's contact sensors are not adjacent in sensordata")
        self._dists = d.sensordata[h + 3 : t + k * n : k]  # every contact distance, one view
        self._warning = d.warning
        tendons = sc.motor_tendons
        self._motor_tendon_mask = tendons >= 0
        self._motor_tendon_ids = tendons[tendons >= 0]
        self._motor_qpos_ids = sc.motor_qpos[tendons < 0]
        # Fast path: tendon motors first and contiguous, then joint motors.
        nt = len(self._motor_tendon_ids)
        self._motor_fast = bool(
            np.all(self._motor_tendon_mask[:nt]) and not np.any(self._motor_tendon_mask[nt:])
            and (nt == 0 or np.array_equal(self._motor_tendon_ids, np.arange(tendons[0], tendons[0] + nt)))
        )
        self._n_tendon_motors = nt
        self._ten_lo = int(tendons[0]) if nt else 0
        self._neg_pos = np.zeros(3)
        self._neg_quat = np.zeros(4)
        self._dq = np.zeros(4)
        self._qtmp = np.zeros(4)
        self._act = np.zeros(self.n_actions, dtype=np.float64)
        self._palm = np.zeros(3)
        self._ctrl = d.ctrl
        self._opt = self.model.opt
        self._motor_half_span = 0.5 * self._motor_span
        self._motor_mid = self._motor_lo + self._motor_half_span
        self._lin_step = self.max_lin_speed * self.dt
        self._ang_step = self.max_ang_speed * self.dt
        self._palm_offset = np.array([0.0, 0.0, -self.hand.palm_offset_m])
        self._qerr = np.zeros(4)
        self._qneg = np.zeros(4)
        self._qunit = np.zeros(4)
        self._vel = np.zeros(3)
        self._lag = np.zeros(3)
        self._lin = np.zeros(3)
        self._axis = np.zeros(3)
        # Views of the clipped action, and per-env constants of targets_to_action as
        # Python floats: on 3- and 4-element vectors, float arithmetic beats numpy's calls
        # and gives the same IEEE results for + - * / (dot products and quaternion
        # products stay in numpy / MuJoCo: their rounding differs from plain float code).
        a = self._act
        self._a_lin, self._a_ang, self._a_mot = a[:3], a[3:6], a[6:]
        self._inv_lin = 1.0 / (self.dt * self.max_lin_speed)
        self._ang_gain = self.dt * self.max_ang_speed
        self._lo_list: list[float] = self._motor_lo.tolist()
        self._span_list: list[float] = self._motor_span.tolist()
        # The observation is one fresh buffer per step filled by a single concatenate of
        # these views (MjData is never reallocated, so they stay valid).
        n_tax, n_mot = self.hand.n_taxels, self.hand.n_motors
        self._obs_len = 7 + n_tax + n_mot + 7 + 1
        self._obs_slices = (
            slice(0, 7), slice(7, 7 + n_tax), slice(7 + n_tax, 7 + n_tax + n_mot),
            slice(7 + n_tax + n_mot, self._obs_len - 1), slice(self._obs_len - 1, self._obs_len),
        )
        qpos_ids = self._motor_qpos_ids
        qpos_contiguous = len(qpos_ids) == 0 or np.array_equal(
            qpos_ids, np.arange(qpos_ids[0], qpos_ids[0] + len(qpos_ids))
        )
        self._obs_parts: tuple[np.ndarray, ...] | None = None
        if self._touch_idx is None and self._motor_fast and qpos_contiguous:
            q0 = int(qpos_ids[0]) if len(qpos_ids) else 0
            lo = self._ten_lo
            self._obs_parts = (
                self._hand_pos, self._hand_quat, self._touch,
                d.ten_length[lo : lo + self._n_tendon_motors], d.qpos[q0 : q0 + len(qpos_ids)],
            )
        self._n_state = 7 + n_tax + n_mot

    def _pad_radius(self) -> float:
        return float(getattr(self.hand, "pad_radius_m", 0.01))

    def _make_plan(self) -> PrehensilePlan:
        sc = self.scene
        start = np.array([*self.hand_start(), 1.0, 0.0, 0.0, 0.0])
        pos = np.array([sc.config.object_xy[0] + self._draw.dx, sc.config.object_xy[1] + self._draw.dy,
                        self.object_rest_z])
        return make_plan(
            pos, self.object.resting_half_extents_m, start_pose=start, table_z=sc.config.table_z,
            hand=self.hand, duration_s=self.duration_s, options=self.plan_options,
            object_yaw_rad=self._draw.yaw_rad,
        )

    @property
    def reward_epsilon_m(self) -> float:
        if self._reward_epsilon is not None:
            return self._reward_epsilon
        return self._default_epsilon

    # ------------------------------------------------------------------ gym API

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        options = options or {}
        rand = self.randomization.merged(options.get("randomization"))
        self._draw = rand.sample(self.np_random)
        self._apply_object(self._draw.apply(self.base_object))
        m, d, sc = self.model, self.data, self.scene
        mujoco.mj_resetData(m, d)
        q = sc.object_qpos
        d.qpos[q : q + 3] = self.plan_object_pos()
        rest = np.array(euler_quat(self.object.euler_deg))
        yaw = np.array([math.cos(self._draw.yaw_rad / 2), 0, 0, math.sin(self._draw.yaw_rad / 2)])
        mujoco.mju_mulQuat(d.qpos[q + 3 : q + 7], yaw, rest)
        start = self.hand_start()
        d.mocap_pos[sc.mount_mocap] = start
        d.mocap_quat[sc.mount_mocap] = (1.0, 0.0, 0.0, 0.0)
        h = sc.hand_qpos
        d.qpos[h : h + 3] = start
        d.qpos[h + 3 : h + 7] = (1.0, 0.0, 0.0, 0.0)
        self.plan = self._make_plan()
        d.ctrl[:] = self.plan.open_target
        mujoco.mj_forward(m, d)
        self.monitor = TrialMonitor(self.object, self.object_rest_z, self._pad_radius(), self.plan.carry_path_m)
        self.steps = 0
        self._expected_time = 0.0
        return self._observe(), {"object": self.object.id, "draw": self._draw}

    def hand_start(self) -> np.ndarray:
        """Wrist start: the configured one, raised so the open fingers clear a tall object."""
        start = np.array(self.scene.config.hand_start, dtype=float)
        top = self.object_rest_z + self.object.resting_half_extents_m[2]
        start[2] = max(start[2], top + self.hand.palm_offset_m + self.hand.reach_m + 0.03)
        return start

    def plan_object_pos(self) -> np.ndarray:
        xy = self.scene.config.object_xy
        return np.array([xy[0] + self._draw.dx, xy[1] + self._draw.dy, self.object_rest_z])

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        a = self._act
        np.maximum(action, -1.0, out=a)  # two ufuncs: np.clip's wrappers cost more
        np.minimum(a, 1.0, out=a)
        vals = a.tolist()
        if not math.isfinite(sum(vals)):  # clipped to [-1, 1]: only a NaN survives
            raise WorkerError(f"non-finite action {action!r}", hint="policies must return finite numbers")
        mp = self._mocap_pos
        mp += np.multiply(self._a_lin, self._lin_step, out=self._lin)
        lag = np.subtract(mp, self._hand_pos, out=self._lag)
        lag_n = math.sqrt(float(lag @ lag))
        if lag_n > MAX_LAG_M:
            mp -= lag * (1.0 - MAX_LAG_M / lag_n)
        if vals[3] or vals[4] or vals[5]:
            w = self._a_ang
            norm = math.sqrt(float(w @ w))
            mujoco.mju_axisAngle2Quat(self._dq, np.divide(w, norm, out=self._axis), norm * self._ang_step)
            mujoco.mju_mulQuat(self._qtmp, self._dq, self._mocap_quat)
            mujoco.mju_normalize4(self._qtmp)
            self._mocap_quat[:] = self._qtmp
        ctrl = self._ctrl
        np.multiply(self._a_mot, self._motor_half_span, out=ctrl)
        ctrl += self._motor_mid
        m, d, opt = self.model, self.data, self._opt
        if self.n_substeps > 1:
            # Sensors are read once per control step: skip them on the substeps before.
            flags = opt.disableflags
            opt.disableflags = flags | _SENSOR_BIT
            mujoco.mj_step(m, d, self.n_substeps - 1)
            opt.disableflags = flags & ~_SENSOR_BIT
        mujoco.mj_step(m, d)
        self.steps += 1
        dt = self.dt
        self._expected_time += dt
        self._check_physics()
        obs = self._observe()
        self.monitor.update(
            d.time, dt, self.object_pos, self._obj_rel_pos, self._hand_normals, self._table_normals
        )
        reward = float(self._reward(self))
        truncated = self.steps >= self.max_steps
        terminated = self._off_table()
        return obs, reward, terminated, truncated, {}

    # ------------------------------------------------------------------ helpers

    def targets_to_action(self, g_pos_target: np.ndarray, f_mot_target: np.ndarray) -> np.ndarray:
        """The action that moves the mount to ``g_pos_target`` within one control step.

        Velocities that would exceed the speed limits are scaled down (direction
        kept); motor targets outside their ranges are clipped.

        Args:
            g_pos_target: (7,) wrist position + unit quaternion (wxyz).
            f_mot_target: (4,) motor targets in motor units (rad).
        """
        g = np.asarray(g_pos_target, dtype=float)
        gx, gy, gz = g.tolist()[:3]
        mx, my, mz = self._mocap_pos.tolist()
        k = self._inv_lin
        lx, ly, lz = (gx - mx) * k, (gy - my) * k, (gz - mz) * k
        peak = max(abs(lx), abs(ly), abs(lz))
        if peak > 1.0:
            lx, ly, lz = lx / peak, ly / peak, lz / peak
        q = g[3:7]
        qn = math.sqrt(float(q @ q))
        mujoco.mju_negQuat(self._qneg, self._mocap_quat)
        mujoco.mju_mulQuat(self._qerr, np.divide(q, qn, out=self._qunit), self._qneg)
        if self._qerr[0] < 0:
            self._qerr *= -1.0
        vec = self._vel
        mujoco.mju_quat2Vel(vec, self._qerr, self._ang_gain)
        vx, vy, vz = vec.tolist()
        peak = max(abs(vx), abs(vy), abs(vz))
        if peak > 1.0:
            vx, vy, vz = vx / peak, vy / peak, vz / peak
        out = [lx, ly, lz, vx, vy, vz]
        f = np.asarray(f_mot_target, dtype=float).tolist()
        for fi, lo, span in zip(f, self._lo_list, self._span_list, strict=True):
            mi = 2.0 * (fi - lo) / span - 1.0
            # np.clip's order: a NaN stays NaN (and is refused by step)
            out.append(-1.0 if mi < -1.0 else 1.0 if mi > 1.0 else mi)
        return np.array(out, dtype=np.float32)

    def hold_action(self) -> np.ndarray:
        """Wrist still, fingers open (what a policy returning None means)."""
        out = np.zeros(self.n_actions, dtype=np.float32)
        out[6:] = -1.0
        return out

    @property
    def grip_force_n(self) -> float:
        """Total normal force between the hand and the object now (N)."""
        return float(_ADD_REDUCE(self._hand_normals))  # ndarray.sum's reduction, without its wrapper

    def _off_table(self) -> bool:
        """The object left the table top (it would fall to the floor): the episode ends."""
        x, y, _ = self.object_pos.tolist()
        hx, hy = TABLE_HALF_XY
        return abs(x) > hx or abs(y) > hy

    def palm_object_distance(self) -> float:
        palm = self._palm
        mujoco.mju_rotVecQuat(palm, self._palm_offset, self._hand_quat)
        palm += self._hand_pos
        palm -= self.object_pos
        return math.sqrt(float(palm @ palm))

    def object_pose(self) -> np.ndarray:
        """Object pose in the world (7,), new array."""
        return np.concatenate((self.object_pos, self._obj_quat))

    def _observe(self) -> dict[str, np.ndarray]:
        # One fresh buffer per step, handed out as views: a policy may keep them.
        d = self.data
        buf = np.empty(self._obs_len)
        s_g, s_prs, s_mot, s_rel, s_t = self._obs_slices
        g_pos, f_prs, f_mot, obj_rel, time_ = buf[s_g], buf[s_prs], buf[s_mot], buf[s_rel], buf[s_t]
        if self._obs_parts is not None:
            np.concatenate(self._obs_parts, out=buf[: self._n_state])
        else:
            g_pos[:3] = self._hand_pos
            g_pos[3:] = self._hand_quat
            if self._touch_idx is None:
                f_prs[:] = self._touch
            else:
                f_prs[:] = self._touch[self._touch_idx]
            f_mot[self._motor_tendon_mask] = d.ten_length[self._motor_tendon_ids]
            f_mot[~self._motor_tendon_mask] = d.qpos[self._motor_qpos_ids]
        noise = self._draw.sensor_noise
        if noise > 0:
            f_prs += self.np_random.normal(0.0, noise, f_prs.shape)
            np.maximum(f_prs, 0.0, out=f_prs)
            f_mot += self.np_random.normal(0.0, noise, f_mot.shape)
        rel_pos, rel_quat = obj_rel[:3], obj_rel[3:]
        mujoco.mju_negPose(self._neg_pos, self._neg_quat, self._hand_pos, self._hand_quat)
        mujoco.mju_mulPose(rel_pos, rel_quat, self._neg_pos, self._neg_quat, self.object_pos, self._obj_quat)
        self._obj_rel_pos = rel_pos
        time_[0] = d.time
        return {"g_pos": g_pos, "f_prs": f_prs, "f_mot": f_mot, "obj_rel": obj_rel, "time": time_}

    def _check_physics(self) -> None:
        d = self.data
        # MuJoCo resets the data after a bad qpos/qvel/qacc, so time jumps back;
        # only a reset in the very first substeps hides that: read the warnings then.
        bad = False
        if self.steps == 1:
            warn = self._warning
            bad = bool(warn[_BADQACC].number or warn[_BADQVEL].number or warn[_BADQPOS].number)
        if bad or abs(d.time - self._expected_time) > 1e-6 * max(1.0, self._expected_time):
            # MuJoCo resets the data itself after a NaN / huge qpos, qvel or qacc.
            fired = [n for n in _WARNINGS if d.warning[getattr(mujoco.mjtWarning, n)].number > 0]
            raise PhysicsError(
                f"simulation diverged near t={self._expected_time:.3f}s "
                f"(MuJoCo reset the state; warnings: {', '.join(fired) or 'none'})",
                hint="lower the timestep or soften the object (stiffness_n_per_m)",
            )
        v = self._obj_vel
        speed2 = float(v @ v)
        if speed2 > MAX_OBJECT_SPEED**2 or self.object_pos[2] < self._sink_z or not math.isfinite(speed2):
            raise PhysicsError(
                f"simulation unstable at t={d.time:.3f}s: object speed {math.sqrt(speed2):.1f} m/s, "
                f"height {self.object_pos[2] - self.scene.config.table_z:+.3f} m over the table",
                hint="lower the timestep or soften the object (stiffness_n_per_m)",
            )
        depth = -float(_MIN_REDUCE(self._dists))
        if depth > self._max_depth:
            raise PhysicsError(
                f"simulation unstable at t={d.time:.3f}s: the object sinks {depth * 1000:.0f} mm "
                "into a finger or the table",
                hint="lower the timestep or stiffen the object (stiffness_n_per_m)",
            )
        if self.steps >= self.max_steps:  # rare: checked once, at the end of the episode
            for name in ("mjWARN_CONTACTFULL", "mjWARN_CNSTRFULL"):
                if d.warning[getattr(mujoco.mjtWarning, name)].number:
                    raise PhysicsError(f"MuJoCo {name}: out of contact/constraint memory")

    def _apply_object(self, obj: ObjectSpec) -> None:
        """Write a (randomized) object into our model copy, from the pristine values."""
        base, m, sc = self.scene.model, self.model, self.scene
        g, b = sc.object_geom, sc.object_body
        if obj == self.object and obj == self.base_object:
            return
        s = obj.size_m[0] / self.base_object.size_m[0]
        mass_ratio = obj.mass_kg / self.base_object.mass_kg
        m.geom_size[g] = base.geom_size[g] * s
        m.geom_rbound[g] = base.geom_rbound[g] * s
        m.geom_aabb[g] = base.geom_aabb[g] * s
        m.body_mass[b] = base.body_mass[b] * mass_ratio
        m.body_inertia[b] = base.body_inertia[b] * mass_ratio * s * s
        m.geom_friction[g, 0] = obj.friction
        m.geom_solref[g] = contact_solref(obj, m.opt.timestep)
        mujoco.mj_setConst(m, self.data)
        self.object = obj
        self._object_limits()

    def _object_limits(self) -> None:
        """Per-object constants of the step checks (computed once, not per step)."""
        obj, table_z = self.object, self.scene.config.table_z
        half = obj.resting_half_extents_m
        self.object_rest_z = table_z + half[2]
        # Sunk below a quarter of its thinnest half-extent (it may tip over onto it).
        self._sink_z = table_z + 0.25 * min(obj.half_extents_m)
        # A soft object may legitimately sink deep under the hardest squeeze.
        self._max_depth = max(
            MAX_PENETRATION_M, 0.5 * min(obj.half_extents_m), SOFT_SQUEEZE_N / obj.stiffness_n_per_m
        )
        # Seed 002: about twice the object's radius; plus the palm's clearance here.
        self._default_epsilon = 2.0 * max(half) + 0.03
