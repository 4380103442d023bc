"""Seed 001's variant of the five-fingered hand on the produce scene: a side grasp felt by the pads."""

from __future__ import annotations

import numpy as np
import pytest

from workers.policies.plan_follower import PlanFollower
from workers.sim.context import produce_context
from workers.sim.env import ProduceGraspEnv
from workers.sim.five_finger.grip_hand import FiveFingerGripHand
from workers.sim.five_finger.hand import FINGERS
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


@pytest.mark.parametrize(("obj", "closure"), [("elastic_ball", 0.65), ("paper_cup", 0.6)])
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
