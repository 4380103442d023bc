"""Test-only policies and a backend, registered in the test process and in every Ray worker.

The session ``ray_local`` fixture names ``register`` as Ray's
``worker_process_setup_hook``; subprocess drivers get it through
``RAY_JOB_CONFIG_JSON_ENV_VAR`` (``job_config_env()``). They exist so that
orchestration tests control trial duration and failure without MuJoCo:

- ``test-sleep-v1``: a policy whose construction takes ``params["sleep_s"]``;
- ``test-raise-v1``: a policy whose construction raises (the trial errors);
- backend ``test-logged``: sleeps ``policy_params["sleep_s"]`` and writes a real
  MCAP log through ``workers.mcap_log.TrialLog``;
- backend ``test-counted``: leaves one file per execution in ``policy_params["count_dir"]``
  (so a test counts how often each trial ran, on any node), then sleeps ``sleep_s``;
- ``test-rl-v1``: a policy trained by "reinforcement learning" (``training="rl"``)
  whose trainer counts timesteps in ``checkpoint_every`` slices of ``slice_s``
  seconds through the real session: it logs ``mean_return`` (NaN from step
  ``nan_at`` on), checkpoints each slice, writes its pid to ``pid_file`` when
  given, and its artifact records where it resumed from;
- the ``station`` backend is wrapped: a trial whose ``policy_params`` hold
  ``test_station_s`` stands in for a robot (sleeps that long; with
  ``test_lose_once`` naming a file that does not exist yet, it creates it and
  loses the station; with ``count_dir``, it counts its executions as
  ``test-counted`` does); every other station trial goes to the real
  ``workers.stations.runner.run_station_trial``.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from workers.contract import Outcome, TrialSpec

SETUP_HOOK = "tests.orchestrator.ray_plugins.register"  # Ray wants module.attr, not module:attr
ROOT = Path(__file__).resolve().parents[2]


def register() -> None:
    from workers.policies import POLICIES
    from workers.trial import BACKENDS

    POLICIES.register("test-sleep-v1", "tests.orchestrator.ray_plugins:SleepPolicy", training=None)
    POLICIES.register("test-raise-v1", "tests.orchestrator.ray_plugins:raising_policy", training=None)
    POLICIES.register("test-rl-v1", "tests.orchestrator.ray_plugins:ToyRL", training="rl")
    BACKENDS.register("test-logged", "tests.orchestrator.ray_plugins:run_logged_trial")
    BACKENDS.register("test-counted", "tests.orchestrator.ray_plugins:run_counted_trial")
    BACKENDS.register("station", "tests.orchestrator.ray_plugins:run_station_or_test_trial")


def runtime_env() -> dict[str, Any]:
    """The Ray runtime_env that makes workers import the repository and run ``register``."""
    return {"worker_process_setup_hook": SETUP_HOOK, "env_vars": {"PYTHONPATH": str(ROOT)}}


def job_config_env() -> dict[str, str]:
    """Environment that gives a subprocess driver (``graspcamp run``) the same runtime_env."""
    return {"RAY_JOB_CONFIG_JSON_ENV_VAR": json.dumps({"runtime_env": runtime_env()})}


class SleepPolicy:
    def __init__(self, params: Mapping[str, Any], artifact: bytes | None) -> None:
        time.sleep(float(params.get("sleep_s", 0.0)))

    def reset(self, context: Mapping[str, Any]) -> None:
        return None

    def act(self, observation: Mapping[str, Any]) -> None:
        return None


class ToyRL:
    """``test-rl-v1`` (see the module docstring); as a policy it holds its artifact."""

    def __init__(self, params: Mapping[str, Any], artifact: bytes | None) -> None:
        self.trained = json.loads(artifact or b"null")
        if not self.trained:
            raise RuntimeError("test-rl-v1 built without its artifact")

    def reset(self, context: Mapping[str, Any]) -> None:
        return None

    def act(self, observation: Mapping[str, Any]) -> None:
        return None

    @staticmethod
    def train_rl(session: Any) -> bytes:
        import math
        import os

        job = session.job
        h = job.hyper
        total, every = int(h["total_timesteps"]), int(h["checkpoint_every"])
        if h.get("pid_file"):
            Path(h["pid_file"]).write_text(str(os.getpid()))
        step = json.loads(session.resume.blob)["step"] if session.resume is not None else 0
        resumed_from = step
        while step < total and not session.stop_requested():
            time.sleep(float(h.get("slice_s", 0.0)))
            step = min(total, step + every)
            nan_at = h.get("nan_at")
            value = math.nan if nan_at is not None and step >= nan_at else step / total + job.seed
            session.log(step, {"mean_return": value, "success_rate": step / total})
            session.checkpoint(step, json.dumps({"step": step}).encode())
        return json.dumps({"steps": step, "resumed_from": resumed_from, "seed": job.seed}).encode()


def raising_policy(params: Mapping[str, Any], artifact: bytes | None) -> Any:
    fixed_by = params.get("fixed_by")  # a file whose existence stands for "the bug is fixed"
    if fixed_by and Path(fixed_by).exists():
        return SleepPolicy(params, artifact)
    raise RuntimeError(f"test-raise-v1 refuses to build ({params.get('why', 'on purpose')})")


def run_logged_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    from workers.mcap_log import TrialLog, trial_metadata

    time.sleep(float(spec.policy_params.get("sleep_s", 0.0)))
    outcome = Outcome(success=spec.seed % 2 == 0, prehensile_score=float(spec.seed % 5), quality_score=4.0)
    with TrialLog(trial_metadata(spec), rate_hz=50.0) as log:
        for i in range(5):
            t = i * 0.02
            log.step(t, g_pos=[0, 0, t, 1, 0, 0, 0], obj_pose=[0, 0, 0, 1, 0, 0, 0],
                     f_prs=[0.0] * 27, f_mot=[0.0] * 4, command=[0.0] * 10, contact_force=0.0)
        log.event(0.1, "lift")
        log.outcome(outcome.to_dict())
    return outcome, log.data


def _count_execution(spec: TrialSpec) -> None:
    import os
    import uuid

    folder = Path(spec.policy_params["count_dir"])
    (folder / f"{spec.key}.{os.uname().nodename}.{uuid.uuid4().hex[:8]}").touch()


def run_counted_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    _count_execution(spec)
    time.sleep(float(spec.policy_params.get("sleep_s", 0.0)))
    return Outcome(success=spec.seed % 2 == 0, prehensile_score=4.0, quality_score=4.0), None


def run_station_or_test_trial(spec: TrialSpec, policy: Any) -> tuple[Outcome, bytes | None]:
    params = spec.policy_params
    if "test_station_s" not in params:
        from workers.stations.runner import run_station_trial

        return run_station_trial(spec, policy)
    flag = params.get("test_lose_once")
    if flag and not Path(flag).exists():
        from workers.errors import StationLostError

        Path(flag).write_text(spec.key)
        raise StationLostError(f"test station {spec.station} lost (once)")
    if "count_dir" in params:
        _count_execution(spec)
    time.sleep(float(params["test_station_s"]))
    return Outcome(success=True, prehensile_score=4.0, quality_score=4.0), None
