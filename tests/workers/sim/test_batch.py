"""Lock-step batches (workers.sim.batch) give bit-for-bit the results of one trial at a time."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from workers.contract import TrialSpec
from workers.policies import build_policy
from workers.policies.noop import NoopPolicy
from workers.policies.plan_follower import PlanFollower
from workers.sim.batch import run_sim_batch
from workers.trial import run_trial, run_trials

from .conftest import make_spec

RAND = {"pose_jitter_m": 0.005, "yaw_jitter_deg": 10.0, "size_variation": 0.05, "mass_variation": 0.05,
        "sensor_noise": 0.005}
SIM = {"duration_s": 3.0}


def _spec(policy_type: str, obj: str, seed: int, **params: Any) -> TrialSpec:
    return make_spec(obj, seed, key=f"{policy_type}-{obj}-{seed}", policy=policy_type,
                     policy_type=policy_type, policy_params=params, sim=SIM, randomization=RAND)


def test_lockstep_batch_equals_one_at_a_time_bit_for_bit() -> None:
    assert mujoco.__version__ == "4.0.1"  # the locked engine the equality is promised on
    specs = [
        *(_spec("teleop-v1", obj, s, haptic=h) for obj in ("navel_orange", "beef_tomato")
          for s, h in ((1, True), (2, False), (3, True))),
        *(_spec("noop-v1", obj, s) for obj in ("navel_orange", "lettuce") for s in (4, 5)),
    ]
    alone = [run_trial(s) for s in specs]
    # every trial in lock-step: the teleoperator one trial at a time, noop batched
    together = run_sim_batch(specs, [build_policy(s, None) for s in specs])
    for a, (outcome, mcap) in zip(alone, together, strict=True):
        assert a.status == "done" and a.outcome is not None, a.error
        assert a.outcome.to_dict() == outcome.to_dict()
        assert a.mcap is not None and a.mcap == mcap
    # a second batch, in another order: the pooled envs carry nothing from trial to trial
    again = run_sim_batch(specs[::-1], [build_policy(s, None) for s in specs[::-1]])
    assert [mcap for _, mcap in again[::-1]] == [r.mcap for r in alone]
    # a worker's batch (run_trials): noop in lock-step, the rest one at a time, in order
    results = run_trials(specs)
    assert [r.key for r in results] == [s.key for s in specs]
    assert [r.mcap for r in results] == [r.mcap for r in alone]


class _BadShape:
    def reset(self, context: Any) -> None:
        self.n = 0

    def act(self, observation: Any) -> np.ndarray:
        self.n += 1
        return np.zeros(3) if self.n > 20 else np.zeros(10)


def test_a_failing_trial_does_not_end_its_batch_mates() -> None:
    specs = [_spec("scripted", "navel_orange", s) for s in (1, 2, 3)]
    policies = [PlanFollower(), _BadShape(), NoopPolicy({}, None)]
    results = run_sim_batch(specs, policies)
    assert isinstance(results[1], Exception) and "shape" in str(results[1])
    assert not isinstance(results[0], BaseException) and not isinstance(results[2], BaseException)
    alone = run_sim_batch([specs[0]], [PlanFollower()])[0]
    assert results[0][0].to_dict() == alone[0].to_dict() and results[0][1] == alone[1]
