"""Seed 001's variant of the five-fingered hand on the produce scene: a side grasp felt by the pads."""

from __future__ import annotations

import numpy as np
import pytest

from workers.policies.plan_follower import PlanFollower
from workers.sim.context import produce_context
from workers.sim.env import ProduceGraspEnv
from workers.sim.five_finger.grip_hand import FiveFingerGripHand
from workers.sim.five_finger.hand import FINGERS, GRIP_MOMENT_ARMS
from workers.sim.scoring import score_trial

PLAN = {"timing": {"approach": 1.8}}  # as campaigns/seed001_rlmp*.yaml


def test_the_variant_is_the_same_hand_with_one_flexor_per_finger_and_125_taxels() -> None:
    env = ProduceGraspEnv("elastic_ball", hand=FiveFingerGripHand(), plan=PLAN, duration_s=7.0)
    m = env.model
    names = [m.actuator(i).name for i in range(m.nu)]
    assert names == [f"ff/{f}_motor" for f in FINGERS] + ["ff/thumb_preshape_motor"]
    assert env.observation_space["f_prs"].shape == (125,) and env.observation_space["f_mot"].shape == (6,)
    bodies = {m.body(i).name for i in range(m.nbody)}
    assert {f"ff/{f}_{p}" for f in FINGERS for p in ("proximal", "middle", "distal")} <= bodies
    assert "arm_x_link" not in bodies and "ff/arm_x_link" not in bodies  # the produce arm carries it


@pytest.mark.parametrize(("obj", "closure"), [("elastic_ball", 0.75), ("paper_cup", 0.6)])
def test_a_scripted_side_grasp_lifts_the_object_and_only_touching_pads_read_force(obj: str, closure: float) -> None:
    env = ProduceGraspEnv(obj, hand=FiveFingerGripHand(), plan=PLAN, duration_s=7.0)
    obs, _ = env.reset(seed=0)
    policy = PlanFollower(closure)
    policy.reset(produce_context(env))
    held: list[np.ndarray] = []
    for _ in range(env.max_steps):
        obs, *_ = env.step(policy.act(obs))
        if env.plan.phase_at(float(obs["time"][0])).name == "transport":
            held.append(obs["f_prs"].reshape(25, 5).copy())
    out = score_trial(env.monitor.record, env.object, {"min_prehensile": 4.0, "min_quality": 3.0})
    assert out.success, out
    pads = np.mean(held, axis=0).reshape(5, 5, 5)  # finger, row, column
    per_finger = pads.sum(axis=(1, 2))
    assert (per_finger > 0.2).sum() >= 2 and per_finger.sum() < 40.0  # a grip's force on the pads
    assert np.count_nonzero(pads) < pads.size / 2  # point contacts: most taxels read nothing


def test_a_flexor_torque_reaches_the_distal_joints_through_shrinking_moment_arms() -> None:
    # The torque command is the MCP's; PIP and DIP get 0.75 and 0.5 of it (a unit arm on
    # every joint put the whole torque on the 2 cm distal phalanx: 5x a fingertip's force).
    import mujoco

    hand = FiveFingerGripHand()
    env = ProduceGraspEnv("elastic_ball", hand=hand, plan=PLAN, duration_s=7.0)
    m, d = env.model, env.data
    env.reset(seed=0)
    index = m.actuator("ff/index_motor").id
    d.ctrl[:] = 0.0
    d.ctrl[index] = 1.0  # 1 rad of tendon past the open finger: kp x 1 rad of pull
    mujoco.mj_forward(m, d)
    torques = [d.qfrc_actuator[m.joint(f"ff/index_{j}").dofadr[0]] for j in ("mcp", "pip", "dip")]
    assert torques[0] == pytest.approx(hand.motor_kp, rel=1e-6)
    assert np.allclose(np.array(torques) / torques[0], GRIP_MOMENT_ARMS)
    assert hand.motor_ranges[1][1] == pytest.approx(1.6 + 0.75 * 1.75 + 0.5 * 1.4)  # the fully curled tendon
