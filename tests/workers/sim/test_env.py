"""The gymnasium env: registration, spaces, check_env, actions, determinism."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import workers.sim  # registers the id
from workers.errors import WorkerError
from workers.policies.plan_follower import PlanFollower
from workers.sim.context import produce_context
from workers.sim.env import ProduceGraspEnv

RANDOM = {"pose_jitter_m": 0.01, "yaw_jitter_deg": 20.0, "size_variation": 0.1,
          "mass_variation": 0.1, "friction_variation": 0.1, "density_scale": [1.0, 1.5],
          "sensor_noise": [0.0, 0.05]}


def test_check_env_passes() -> None:
    env = gym.make(workers.sim.ENV_ID, object="tangerine", randomization=RANDOM)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no checker warning either
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_observation_and_action_layout() -> None:
    env = ProduceGraspEnv("navel_orange")
    obs, info = env.reset(seed=3)
    assert {k: v.shape for k, v in obs.items()} == {
        "g_pos": (7,), "f_prs": (27,), "f_mot": (4,), "obj_rel": (7,), "time": (1,),
    }
    assert env.action_space.shape == (10,)
    assert np.isclose(np.linalg.norm(obs["g_pos"][3:]), 1.0)
    # The object hangs below the palm-down wrist at the start.
    assert obs["obj_rel"][2] < -0.1 and abs(obs["obj_rel"][0]) < 0.02
    assert info["object"] == "navel_orange"
    # Observations are fresh arrays: a policy may keep a history of them.
    obs2, *_ = env.step(env.hold_action())
    assert not np.shares_memory(obs["g_pos"], obs2["g_pos"])
    assert obs2["time"][0] == pytest.approx(env.dt)


def test_targets_to_action_reaches_a_near_target_in_one_step() -> None:
    env = ProduceGraspEnv("navel_orange")
    obs, _ = env.reset(seed=0)
    target = obs["g_pos"].copy()
    target[:3] += [0.002, -0.001, 0.003]
    yaw = 0.02
    target[3:] = [np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
    motors = np.array([0.5, 0.5, 0.5, 0.3])
    a = env.targets_to_action(target, motors)
    assert a.shape == (10,) and np.all(np.abs(a) <= 1.0)
    env.step(a)
    assert np.allclose(env.data.mocap_pos[env.scene.mount_mocap], target[:3], atol=1e-6)
    assert np.allclose(env.data.mocap_quat[env.scene.mount_mocap], target[3:], atol=1e-5)
    assert np.allclose(env.data.ctrl, motors, atol=1e-6)
    # A far target saturates at the speed limit, direction kept.
    far = target.copy()
    far[:3] += [1.0, 0.0, 0.0]
    a = env.targets_to_action(far, motors)
    assert a[0] == pytest.approx(1.0) and abs(a[1]) < 0.01


def test_reach_then_lift_reward_is_shaped_like_seed_002() -> None:
    env = ProduceGraspEnv("navel_orange", reward="reach_lift", duration_s=6.0)  # lifted by 2.8 s
    env.reset(seed=0)
    _, r, *_ = env.step(env.hold_action())
    assert r == pytest.approx(-0.1 * env.palm_object_distance())  # far: penalise the distance
    follower = PlanFollower(0.7)
    obs, _ = env.reset(seed=0)
    follower.reset(produce_context(env))
    rewards = []
    for _ in range(int(2.8 / env.dt)):  # through the lift
        obs, r, *_ = env.step(follower.act(obs))
        rewards.append(r)
    assert rewards[-1] > 0.05  # near and lifted: the object's height
    with pytest.raises(WorkerError, match="unknown reward"):
        ProduceGraspEnv("navel_orange", reward="sparse")


def _rollout(env: ProduceGraspEnv, seed: int, randomization: dict | None = None) -> np.ndarray:
    follower = PlanFollower(0.7)
    obs, _ = env.reset(seed=seed, options={"randomization": randomization})
    follower.reset(produce_context(env))
    rows = []
    for _ in range(150):  # 3 s: approach, grasp, lift
        obs, *_ = env.step(follower.act(obs))
        rows.append(np.concatenate([env.data.qpos, env.data.qvel, obs["f_prs"], obs["f_mot"]]))
    return np.array(rows)


def test_same_seed_same_trajectory_bit_for_bit() -> None:
    reused = ProduceGraspEnv("beef_tomato", randomization=RANDOM)
    a = _rollout(reused, seed=7)
    _rollout(reused, seed=8)  # something else in between
    b = _rollout(reused, seed=7)
    c = _rollout(ProduceGraspEnv("beef_tomato", randomization=RANDOM), seed=7)
    assert np.array_equal(a, b) and np.array_equal(a, c)
    d = _rollout(reused, seed=9)
    assert not np.array_equal(a, d)


def test_randomization_moves_and_resizes_the_object() -> None:
    env = ProduceGraspEnv("navel_orange", randomization={"pose_jitter_m": 0.02, "size_variation": 0.2})
    positions, sizes = set(), set()
    for seed in range(4):
        env.reset(seed=seed)
        positions.add(tuple(np.round(env.object_pos[:2], 6)))
        sizes.add(env.object.size_m[0])
        assert env.object_pos[2] == pytest.approx(env.object_rest_z)
        assert float(env.model.geom_size[env.scene.object_geom][0]) == env.object.size_m[0]
    assert len(positions) == 4 and len(sizes) == 4
    # Per-episode options replace the env's randomization; none restores the catalog object.
    env.reset(seed=0, options={"randomization": {"size_variation": 0.0, "pose_jitter_m": 0.0}})
    assert env.object.size_m == env.base_object.size_m
    assert float(env.model.geom_size[env.scene.object_geom][0]) == env.base_object.size_m[0]
    with pytest.raises(WorkerError, match="did you mean 'pose_jitter_m'"):
        env.reset(seed=0, options={"randomization": {"pose_jitter": 0.1}})


def test_sb3_vec_env_helpers_and_gymnasiums_render_checks_work(monkeypatch: pytest.MonkeyPatch) -> None:
    # The 2026-12-16 failure: make_vec_env asks for render_mode="rgb_array".
    from stable_baselines3.common.env_util import make_vec_env

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    venv = make_vec_env(workers.sim.ENV_ID, n_envs=2, env_kwargs={"object": "navel_orange"})
    venv.reset()
    venv.step(np.zeros((2, 10), dtype=np.float32))
    try:
        frame = venv.render()
    except WorkerError as e:  # a machine without any GL backend: the clear error, then stop
        assert "no OpenGL backend" in str(e)
        pytest.skip(f"no OpenGL backend here: {e}")
    finally:
        venv.close()
    assert frame is not None and frame.dtype == np.uint8 and frame.ndim == 3
    env = gym.make(workers.sim.ENV_ID, object="navel_orange", render_mode="rgb_array")
    assert env.unwrapped.metadata["render_modes"] == ["rgb_array", "depth_array"]  # no display: no human
    check_env(env.unwrapped)  # with its render checks: every listed mode, one env each
    env.close()


def test_human_rendering_without_a_display_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    # MuJoCo's viewer without a display makes GLFW fail and MuJoCo exit the process.
    from workers.sim.five_finger.env import HandGraspEnv

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    for env in (ProduceGraspEnv("navel_orange", render_mode="human"), HandGraspEnv("sphere", render_mode="human")):
        env.reset(seed=0)
        with pytest.raises(WorkerError, match="needs a display"):
            env.render()
        env.close()
