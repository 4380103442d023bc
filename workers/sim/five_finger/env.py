"""``graspcamp/HandGrasp-v0``: seed 002's grasp-and-lift task for the five-fingered hand.

Observation (float32): the 25 hand joint positions, their 25 velocities and the
object position (53 values); with ``touch=True`` the 19 touch readings (N) follow
(72 values). Gaussian sensor noise is added to what the policy sees, never to the
physics; its deviation ``sigma`` is in :data:`NOISE_UNIT` s per observation group
(sigma = 1: 0.1 rad on a joint angle, 1 cm on a slide or the object position,
1 rad/s or 0.1 m/s on a velocity, 1 N on a touch reading).

Action: the 16 actuator position targets, scaled to [-1, 1] over each actuator's
control range (the paper sets the actuator positions directly).

Reward (the paper's, Sec. 2): with ``D_op`` the distance from the palm's grasp
centre to the object and ``D_ot`` "the height of the object from the table" (its
centre's height above the table top), ``r = -0.1 * D_op`` while ``D_op >= epsilon``
(reaching), ``r = D_ot`` once closer (grasping). Units are metres: epsilon defaults
to 0.07 m, two radii of the 3.5 cm catalog sphere, as the paper's 0.15 was about two
radii of its sphere. Read literally, ``D_ot`` is positive as soon as the hand is
close ("a positive value signifies that the hand has reached the object"), so
reaching pays at once; ``reward_height="rest"`` measures it from the object's
resting height instead (zero until lifted), a much weaker reaching signal.

Episodes last ``episode_steps`` (500) control steps of ``frame_skip`` physics
steps; they are truncated, never terminated (a physics failure terminates with
``info["physics_error"]``). The last step's ``info["is_success"]`` says whether the
object ends the episode lifted clear (its rest height + ``lift_height_m``) and held.

Per episode, from ``randomization`` (the campaign's fields, see
:class:`workers.sim.randomize.Randomization`): the object's x/y offset
(``pose_jitter_m``, default 4 cm), ``density_scale`` (mass and inertia scaled at fixed
size) and ``sensor_noise`` (sigma, a number or a [lo, hi] range drawn per episode).
With several objects, each episode picks one uniformly.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from workers.errors import WorkerError
from workers.sim.five_finger.hand import (
    ARM_JOINTS,
    JOINTS,
    TOUCH_SENSORS,
    HandOptions,
)
from workers.sim.five_finger.scene import FiveFingerScene, SceneOptions, compile_scene
from workers.sim.randomize import Randomization
from workers.sim.render import available_modes, open_renderer, open_viewer

DEFAULT_RANDOMIZATION: Mapping[str, Any] = {"pose_jitter_m": 0.04}
N_PROPRIO = 2 * len(JOINTS) + 3  # 53
N_TOUCH = len(TOUCH_SENSORS)  # 19
_SENSOR_BIT = int(mujoco.mjtDisableBit.mjDSBL_SENSOR)


def _noise_unit() -> dict[str, np.ndarray]:
    slide = np.array([j in ARM_JOINTS for j in JOINTS])
    pos = np.where(slide, 0.01, 0.1)
    vel = np.where(slide, 0.1, 1.0)
    return {"pos": pos, "vel": vel, "object": np.full(3, 0.01), "touch": np.ones(N_TOUCH)}


NOISE_UNIT: Mapping[str, np.ndarray] = _noise_unit()
"""Per observation group, the noise deviation that ``sigma = 1`` stands for."""


class HandGraspEnv(gym.Env[np.ndarray, np.ndarray]):
    """Grasp one object off a walled table and lift it (see the module docstring)."""

    metadata: dict[str, Any] = {"render_modes": ["human", "rgb_array"], "render_fps": 50}  # noqa: RUF012

    def __init__(
        self,
        objects: Sequence[str] | str = ("sphere",),
        *,
        touch: bool = False,
        episode_steps: int = 500,
        frame_skip: int = 5,
        timestep: float = 0.004,
        reward_epsilon_m: float = 0.07,
        lift_height_m: float = 0.05,
        reward_height: str = "table",
        randomization: Mapping[str, Any] | None = None,
        hand_options: HandOptions | None = None,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 640),
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise WorkerError(f"render_mode {render_mode!r} is not supported",
                              hint="use one of " + ", ".join(self.metadata["render_modes"]))
        names = (objects,) if isinstance(objects, str) else tuple(objects)
        if not names:
            raise WorkerError("HandGraspEnv: needs at least one object", hint="e.g. objects=['sphere']")
        if episode_steps < 1 or frame_skip < 1:
            raise WorkerError("HandGraspEnv: episode_steps and frame_skip must be >= 1")
        opts = SceneOptions(timestep=float(timestep), hand=hand_options or HandOptions())
        # Each env owns its models: density randomization edits masses in place.
        self._scenes: dict[str, FiveFingerScene] = {n: compile_scene(n, opts) for n in names}
        self._models = {n: copy.deepcopy(s.model) for n, s in self._scenes.items()}
        self._datas = {n: mujoco.MjData(m) for n, m in self._models.items()}
        self.objects = names
        self.touch = bool(touch)
        self.episode_steps = int(episode_steps)
        self.frame_skip = int(frame_skip)
        self.reward_epsilon_m = float(reward_epsilon_m)
        self.lift_height_m = float(lift_height_m)
        if reward_height not in ("table", "rest"):
            raise WorkerError(f"HandGraspEnv: reward_height {reward_height!r} is not 'table' or 'rest'",
                              hint="'table': D_ot from the table top (the paper); 'rest': from the resting height")
        self.reward_height = reward_height
        self.randomization = Randomization.from_mapping({**DEFAULT_RANDOMIZATION, **(randomization or {})})
        self.render_mode = render_mode
        self._render_size = render_size
        self._renderer: Any = None
        self._viewer: Any = None
        self.metadata = {**self.metadata, "render_fps": round(1.0 / (timestep * frame_skip)),
                         "render_modes": available_modes(type(self).metadata["render_modes"])}  # fmt: skip
        n_obs = N_PROPRIO + (N_TOUCH if self.touch else 0)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (16,), np.float32)
        self._noise_unit = np.concatenate(
            [NOISE_UNIT["pos"], NOISE_UNIT["vel"], NOISE_UNIT["object"]]
            + ([NOISE_UNIT["touch"]] if self.touch else [])
        )
        self._select(names[0])
        self.sensor_noise = 0.0
        self.density_scale = 1.0
        self._steps = 0

    # -- state -----------------------------------------------------------------------------
    def _select(self, name: str) -> None:
        self.object_id = name
        self.scene = self._scenes[name]
        self.model = self._models[name]
        self.data = self._datas[name]
        s = self.scene
        self._mid = 0.5 * (s.ctrl_high + s.ctrl_low)
        self._half = 0.5 * (s.ctrl_high - s.ctrl_low)

    @property
    def dt(self) -> float:
        return float(self.model.opt.timestep) * self.frame_skip

    @property
    def object_pos(self) -> np.ndarray:
        return self.data.xpos[self.scene.object_body]

    @property
    def object_height_m(self) -> float:
        """``D_ot``: the object's height above its resting height (m)."""
        return float(self.object_pos[2] - self.scene.rest_z)

    @property
    def palm_object_distance_m(self) -> float:
        """``D_op``: distance from the palm's grasp centre to the object's centre (m)."""
        return float(np.linalg.norm(self.data.site_xpos[self.scene.grasp_site] - self.object_pos))

    @property
    def touch_n(self) -> np.ndarray:
        """The 19 touch readings (N), noise-free."""
        return self.data.sensordata[self.scene.touch_adr]

    @property
    def hand_object_force_n(self) -> float:
        """Sum of the normal forces between the hand and the object (N): the grip force."""
        total = 0.0
        geom = self.scene.object_geom
        force = np.zeros(6)
        for i in range(self.data.ncon):
            c = self.data.contact[i]
            if (c.geom1 == geom) != (c.geom2 == geom):
                other = c.geom2 if c.geom1 == geom else c.geom1
                if self.model.geom_bodyid[other] != 0:  # not the table or a wall
                    mujoco.mj_contactForce(self.model, self.data, i, force)
                    total += abs(force[0])
        return total

    def _observe(self) -> np.ndarray:
        d, s = self.data, self.scene
        parts = [d.qpos[s.qpos_idx], d.qvel[s.qvel_idx], self.object_pos]
        if self.touch:
            parts.append(d.sensordata[s.touch_adr])
        obs = np.concatenate(parts)
        if self.sensor_noise > 0.0:
            obs = obs + self.np_random.normal(0.0, 1.0, obs.shape) * (self.sensor_noise * self._noise_unit)
        return obs.astype(np.float32)

    # -- gymnasium ---------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        opts = dict(options or {})
        rand = self.randomization.merged(opts.get("randomization"))
        name = opts.get("object")
        if name is None:
            name = self.objects[int(self.np_random.integers(len(self.objects)))]
        elif name not in self._scenes:
            raise WorkerError(f"HandGraspEnv.reset: object {name!r} is not one of this env's",
                              hint="this env was built for: " + ", ".join(self.objects))
        self._select(str(name))
        draw = rand.sample(self.np_random)
        m, d, s = self.model, self.data, self.scene
        # Density scales mass and inertia together (the size is fixed).
        self.density_scale = float(draw.mass_scale)
        m.body_mass[s.object_body] = s.base_mass * self.density_scale
        m.body_inertia[s.object_body] = s.base_inertia * self.density_scale
        self.sensor_noise = float(draw.sensor_noise)
        mujoco.mj_resetData(m, d)
        q = s.object_qpos
        d.qpos[q] += draw.dx
        d.qpos[q + 1] += draw.dy
        if draw.yaw_rad:
            yaw = np.array([np.cos(draw.yaw_rad / 2), 0.0, 0.0, np.sin(draw.yaw_rad / 2)])
            quat = np.empty(4)
            mujoco.mju_mulQuat(quat, yaw, d.qpos[q + 3 : q + 7].copy())
            d.qpos[q + 3 : q + 7] = quat
        d.ctrl[:] = np.clip(0.0, s.ctrl_low, s.ctrl_high)  # the hand holds its rest pose
        mujoco.mj_forward(m, d)
        self._steps = 0
        info = {"object": self.object_id, "density_scale": self.density_scale,
                "sensor_noise": self.sensor_noise}
        return self._observe(), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        m, d = self.model, self.data
        d.ctrl[:] = self._mid + a * self._half
        # Touch is read once per control step: sensors are skipped on the substeps before.
        if self.frame_skip > 1:
            m.opt.disableflags |= _SENSOR_BIT
            mujoco.mj_step(m, d, nstep=self.frame_skip - 1)
            m.opt.disableflags &= ~_SENSOR_BIT
        mujoco.mj_step(m, d)
        self._steps += 1
        info: dict[str, Any] = {}
        if not np.all(np.isfinite(d.qpos)) or d.warning[int(mujoco.mjtWarning.mjWARN_BADQACC)].number > 0:
            info["physics_error"] = True
            mujoco.mj_resetData(m, d)
            mujoco.mj_forward(m, d)
            return self._observe(), 0.0, True, False, info
        d_op = self.palm_object_distance_m
        d_ot = self.object_height_m
        if self.reward_height == "table":
            d_ot += self.scene.rest_z  # the table top is z = 0: the centre's height above it
        reward = -0.1 * d_op if d_op >= self.reward_epsilon_m else d_ot
        truncated = self._steps >= self.episode_steps
        info["d_op"], info["d_ot"] = d_op, d_ot
        if truncated:
            info["is_success"] = self.lifted_and_held()
        if self.render_mode == "human":
            self.render()
        return self._observe(), float(reward), False, truncated, info

    def lifted_and_held(self) -> bool:
        """The object is clear of the table by ``lift_height_m`` and the hand touches it."""
        return bool(self.object_height_m >= self.lift_height_m and self.hand_object_force_n > 0.0)

    def render(self) -> np.ndarray | None:
        if self.render_mode == "rgb_array":
            if self._renderer is None:
                h, w = self._render_size
                self._renderer = open_renderer(self.model, h, w)
            self._renderer.update_scene(self.data, camera="overview")
            return np.asarray(self._renderer.render())
        if self.render_mode == "human":
            if self._viewer is None:
                self._viewer = open_viewer(self.model, self.data)
            self._viewer.sync()
        return None

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
