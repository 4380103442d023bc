"""Tests of physical sense: things fall, open hands lift nothing, firm grasps carry."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from tests.workers.sim.conftest import Hold, OpenHandLift, make_spec
from workers.errors import PhysicsError
from workers.policies.plan_follower import PlanFollower
from workers.sim.env import ProduceGraspEnv
from workers.sim.runner import run_sim_trial

NO_LOG = {"enabled": False}


def test_a_dropped_orange_comes_to_rest_on_the_table() -> None:
    env = ProduceGraspEnv("navel_orange")
    env.reset(seed=0)
    q = env.scene.object_qpos
    env.data.qpos[q + 2] += 0.10  # 10 cm above its resting height
    mujoco.mj_forward(env.model, env.data)
    heights = []
    for _ in range(75):  # 1.5 s
        env.step(env.hold_action())
        heights.append(float(env.object_pos[2]))
    rest = env.object_rest_z
    assert min(heights[:10]) < rest + 0.09  # it fell
    assert abs(heights[-1] - rest) < 0.002  # ... onto the table, not through it
    assert np.linalg.norm(env.data.qvel[env.scene.object_dof : env.scene.object_dof + 6]) < 0.02
    # The impact registered on the table contact and bruised nothing much at 10 cm.
    assert env.monitor.record.peak_pressure_pa > 0
    assert env.monitor.record.lifted_at is None


def test_an_open_hand_lifting_scores_prehensile_zero() -> None:
    outcome, mcap = run_sim_trial(make_spec(logging=NO_LOG), OpenHandLift())
    assert mcap is None
    assert outcome.prehensile_score == 0.0
    assert not outcome.success
    assert outcome.lift_height_m < 0.01


def test_holding_still_scores_zero() -> None:
    outcome, _ = run_sim_trial(make_spec(logging=NO_LOG), Hold())
    assert outcome.prehensile_score == 0.0 and outcome.peak_force_n == 0.0
    assert outcome.quality_score == 4.0


def test_a_firm_centred_grasp_carries_the_orange() -> None:
    spec = make_spec(logging=NO_LOG)
    follower = PlanFollower(closure=0.7)
    outcome, _ = run_sim_trial(spec, follower)
    assert outcome.prehensile_score == 4.0, outcome
    assert outcome.success
    assert outcome.lift_height_m > 0.08
    assert outcome.slip_time_s is None
    assert outcome.quality_score >= 3.0
    assert 3.0 < outcome.peak_force_n < 100.0
    # It was set down where the plan said, not dropped on the way, and stays on the table.
    assert outcome.extras["place_error_m"] < 0.03
    from workers.sim.runner import env_for

    env = env_for(spec)
    assert abs(float(env.object_pos[2]) - env.object_rest_z) < 0.005


def test_squeezing_a_tomato_past_its_threshold_bruises_it() -> None:
    gentle, _ = run_sim_trial(make_spec("beef_tomato", logging=NO_LOG), PlanFollower(closure=0.5))
    squeezed, _ = run_sim_trial(make_spec("beef_tomato", logging=NO_LOG), PlanFollower(closure=1.0))
    assert gentle.quality_score >= 3.5
    assert squeezed.extras["damage"] > gentle.extras["damage"]
    # 1.5, not 2.0, since the produce contact became a true spring (scene.CONTACT_D): fully
    # squeezed, this centred tomato now pops out of the hand at lift-off, ending its dose early.
    assert squeezed.quality_score < gentle.quality_score - 1.5
    assert squeezed.peak_force_n > gentle.peak_force_n
    # A gentle hold carries it; the squeeze is about the fruit, not the move.
    assert gentle.prehensile_score == 4.0


def test_injected_nan_velocity_raises_physics_error_and_reset_recovers() -> None:
    env = ProduceGraspEnv("navel_orange")
    env.reset(seed=0)
    env.data.qvel[env.scene.object_dof] = 1e12  # MuJoCo flags and resets it
    with pytest.raises(PhysicsError, match="diverged"):
        env.step(env.hold_action())
    env.reset(seed=0)
    env.step(env.hold_action())  # a fresh episode runs again


def test_a_too_coarse_timestep_raises_physics_error() -> None:
    # A 2 g coin at 50 ms steps tunnels into the table: the run is unphysical.
    env = ProduceGraspEnv("coin", timestep_s=0.05, control_hz=20.0)
    env.reset(seed=0)
    with pytest.raises(PhysicsError, match="unstable"):
        for _ in range(100):
            env.step(env.hold_action())

