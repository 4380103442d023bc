"""graspcamp/HandGrasp-v0: spaces, check_env, determinism, noise, density, reward, success."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import workers.sim.five_finger  # noqa: F401  (registers the id)
from workers.errors import WorkerError
from workers.sim.five_finger.env import HandGraspEnv
from workers.sim.five_finger.hand import ACTUATORS


def _action(env: HandGraspEnv, **targets: float) -> np.ndarray:
    """Normalised action holding the named actuators at the given targets (others at 0)."""
    ctrl = np.clip(np.zeros(16), env.scene.ctrl_low, env.scene.ctrl_high)
    for name, value in targets.items():
        ctrl[ACTUATORS.index(f"A_{name}")] = value
    return (ctrl - env._mid) / env._half


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize(("touch", "dims"), [(False, 53), (True, 72)])
def test_registered_env_passes_check_env_with_53_or_72_observations(touch: bool, dims: int) -> None:
    env = gym.make("graspcamp/HandGrasp-v0", touch=touch, episode_steps=20)
    assert env.observation_space.shape == (dims,) and env.action_space.shape == (16,)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (dims,)


def test_same_seed_same_episode() -> None:
    a, b = HandGraspEnv(randomization={"sensor_noise": 0.5}), HandGraspEnv(randomization={"sensor_noise": 0.5})
    oa, _ = a.reset(seed=7)
    ob, _ = b.reset(seed=7)
    rng = np.random.default_rng(0)
    for _ in range(20):
        act = rng.uniform(-1, 1, 16)
        oa, ra, *_ = a.step(act)
        ob, rb, *_ = b.step(act)
    assert np.array_equal(oa, ob) and ra == rb
    oc, _ = a.reset(seed=8)
    assert not np.array_equal(oc[-3:], HandGraspEnv().reset(seed=7)[0][-3:])  # the object moved


def test_sensor_noise_changes_what_the_policy_sees_not_the_physics() -> None:
    clean, noisy = HandGraspEnv(touch=True), HandGraspEnv(touch=True, randomization={"sensor_noise": 1.0})
    oc, _ = clean.reset(seed=3)
    on, info = noisy.reset(seed=3)
    assert info["sensor_noise"] == 1.0
    act = np.full(16, 0.3)
    for _ in range(10):
        oc, *_ = clean.step(act)
        on, *_ = noisy.step(act)
    assert np.array_equal(clean.data.qpos, noisy.data.qpos)  # same physics
    assert np.abs(oc - on).mean() > 0.05  # different observations


def test_density_scale_is_drawn_per_episode_and_scales_the_mass() -> None:
    env = HandGraspEnv(randomization={"density_scale": [1.0, 3.0]})
    scales = []
    for seed in range(5):
        _, info = env.reset(seed=seed)
        scales.append(info["density_scale"])
        mass = env.model.body_mass[env.scene.object_body]
        assert mass == pytest.approx(env.scene.base_mass * info["density_scale"])
    assert min(scales) >= 1.0 and max(scales) <= 3.0 and len(set(scales)) == 5


def test_reward_reaches_then_lifts_and_a_scripted_grasp_succeeds() -> None:
    env = HandGraspEnv(episode_steps=260, randomization={"pose_jitter_m": 0.0})
    env.reset(seed=0)
    first = env.step(_action(env))[1]
    assert first == pytest.approx(-0.1 * env.palm_object_distance_m)  # far: the reach penalty
    flex = {f"{f}_flex": 3.0 for f in ("index", "middle", "ring", "pinky")}
    phases = [(25, {"thumb_abd": 0.3}), (75, {"thumb_abd": 0.3, "arm_x": 0.07, "arm_z": -0.15}),
              (50, {"thumb_abd": 1.0, "thumb_mcp": 1.0, "thumb_pip": 1.0, "thumb_dip": 1.0,
                    "arm_x": 0.07, "arm_z": -0.15, **flex}),
              (109, {"thumb_abd": 1.0, "thumb_mcp": 1.0, "thumb_pip": 1.0, "thumb_dip": 1.0,
                     "arm_x": 0.07, "arm_z": 0.05, **flex})]
    rewards: list[float] = []
    info: dict[str, object] = {}
    for steps, targets in phases:
        for _ in range(steps):
            _, r, term, trunc, info = env.step(_action(env, **targets))
            rewards.append(r)
    assert trunc and not term
    assert info["is_success"] is True
    # Close: D_ot, the object's height from the table (its centre above the table top).
    assert rewards[-1] == pytest.approx(env.object_height_m + env.scene.rest_z) and rewards[-1] > 0.1
    # Reaching pays at once: within epsilon, before any lift, D_ot is about the resting height.
    reached = [r for r in rewards[:150] if r > 0]
    assert reached and max(reached) == pytest.approx(env.scene.rest_z, abs=0.01)


def test_reward_height_rest_measures_d_ot_from_the_resting_height() -> None:
    """The same scripted reach in both readings: inside epsilon they differ by the rest height."""
    envs = [HandGraspEnv(episode_steps=200, reward_height=h, randomization={"pose_jitter_m": 0.0})
            for h in ("table", "rest")]
    inside = 0
    for env in envs:
        env.reset(seed=0)
    for step in range(100):
        targets = {"thumb_abd": 0.3} if step < 25 else {"thumb_abd": 0.3, "arm_x": 0.07, "arm_z": -0.15}
        (_, r_table, *_, info), (_, r_rest, *_) = (env.step(_action(env, **targets)) for env in envs)
        if info["d_op"] < envs[0].reward_epsilon_m:
            inside += 1
            assert r_table - r_rest == pytest.approx(envs[0].scene.rest_z)
        else:
            assert r_table == r_rest
    assert inside > 10


def test_random_actions_do_not_lift_the_sphere() -> None:
    env = HandGraspEnv(episode_steps=150)
    rng = np.random.default_rng(1)
    env.reset(seed=1)
    info: dict[str, object] = {}
    for _ in range(150):
        *_, info = env.step(rng.uniform(-1, 1, 16))
    assert info["is_success"] is False


def test_bad_options_are_located_errors() -> None:
    with pytest.raises(WorkerError, match="render_mode"):
        HandGraspEnv(render_mode="ascii")
    env = HandGraspEnv()
    with pytest.raises(WorkerError, match="not one of this env's"):
        env.reset(seed=0, options={"object": "coin"})
    with pytest.raises(WorkerError, match="unknown field"):
        HandGraspEnv(randomization={"densty_scale": 2.0})
