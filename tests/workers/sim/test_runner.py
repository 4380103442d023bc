"""The sim backend: run_sim_trial end to end, MCAP, settings, env reuse."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest

from tests.workers.sim.conftest import Hold, make_spec
from workers.errors import UnknownIdError, WorkerError
from workers.mcap_log import read_summary
from workers.policies.context import PolicyContext
from workers.policies.plan_follower import PlanFollower
from workers.sim.runner import env_for, run_sim_trial, sim_settings, trial_randomization
from workers.trial import BACKENDS, run_trial


class Recorder(PlanFollower):
    """The plan follower, keeping the context it was given."""

    def reset(self, context: PolicyContext) -> None:
        self.context = context
        super().reset(context)


def test_a_trial_returns_an_outcome_and_a_readable_mcap() -> None:
    spec = make_spec("tangerine", seed=5, randomization={"pose_jitter_m": 0.005})
    policy = Recorder(0.7)
    outcome, mcap = run_sim_trial(spec, policy)
    ctx = policy.context
    assert isinstance(ctx, PolicyContext) and not hasattr(ctx, "env")  # a policy never sees the env
    assert ctx.spec is spec and ctx.object == "tangerine" and ctx.dt == pytest.approx(0.02)
    assert ctx.control_hz == pytest.approx(50.0) and ctx.plan is not None and ctx.station is None
    env = env_for(spec)
    assert ctx.observation_space == env.observation_space and ctx.action_space == env.action_space
    assert ctx.hand is not None and ctx.hand.motor_ranges == env.hand.motor_ranges
    assert [f.preshape_sign for f in ctx.hand.fingers] == [f.preshape_sign for f in env.hand.fingers]
    assert ctx.hand.n_taxels == env.hand.n_taxels and ctx.operator_view is not None
    assert mcap is not None
    summary = read_summary(mcap)
    assert summary["metadata"]["key"] == spec.key
    assert summary["channels"]["/hand/state"] == 300  # 6 s at 50 Hz
    assert summary["outcome"]["prehensile_score"] == outcome.prehensile_score
    assert summary["channels"]["/events"] >= 7  # six phases + lift-off at least
    assert outcome.duration_s == pytest.approx(6.0)


def test_the_sim_backend_is_the_registered_one() -> None:
    assert BACKENDS.load("sim") is run_sim_trial


def test_run_trial_records_a_sim_failure_as_errored() -> None:
    spec = make_spec(policy_type="noop-v1", sim={"duration_s": 1.0, "timestep_s": 0.05, "control_hz": 20.0},
                     object="coin", logging={"enabled": False})
    result = run_trial(spec)
    assert result.status == "errored"
    assert "PhysicsError" in (result.error or "")


def test_sim_settings_validate_and_conditions_override() -> None:
    spec = make_spec(sim={"duration_s": 2.0}, condition={"control_hz": 25.0, "pose_jitter_m": 0.0,
                                                         "approach": "D1"},
                     randomization={"pose_jitter_m": 0.01, "size_variation": 0.05})
    settings = sim_settings(spec)
    assert settings["duration_s"] == 2.0 and settings["control_hz"] == 25.0
    assert trial_randomization(spec) == {"pose_jitter_m": 0.0, "size_variation": 0.05}
    outcome, _ = run_sim_trial(spec, Hold())
    assert outcome.duration_s == pytest.approx(2.0)
    with pytest.raises(WorkerError, match="did you mean 'duration_s'"):
        sim_settings(make_spec(sim={"duraton_s": 2.0}))
    with pytest.raises(UnknownIdError):
        run_sim_trial(make_spec("navel_orang"), Hold())


def test_envs_are_reused_across_trials_of_one_object() -> None:
    a = make_spec("plum_tomato", seed=1, logging={"enabled": False})
    b = make_spec("plum_tomato", seed=2, logging={"enabled": False})
    assert env_for(a) is env_for(b)
    assert env_for(a) is not env_for(make_spec("plum_tomato", object_overrides={"mass_kg": 0.08}))
    first, _ = run_sim_trial(a, PlanFollower(0.6))
    run_sim_trial(b, PlanFollower(0.6))
    again, _ = run_sim_trial(a, PlanFollower(0.6))
    assert first.to_dict() == again.to_dict()


def test_a_policy_with_a_wrong_action_shape_is_refused() -> None:
    class Bad:
        def reset(self, context: Mapping[str, Any]) -> None:
            return None

        def act(self, observation: Mapping[str, Any]) -> np.ndarray:
            return np.zeros(7)

    with pytest.raises(WorkerError, match=r"shape \(7,\)"):
        run_sim_trial(make_spec(logging={"enabled": False}), Bad())
