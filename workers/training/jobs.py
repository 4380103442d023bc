"""Training jobs: ``run_job(job, inputs) -> bytes`` for every node of the training graph.

- ``demonstrations`` and ``fit``: learning from demonstration, run by
  :mod:`workers.demonstrations.jobs` (the artifact of a ``demonstrations`` job is a
  :class:`~workers.demonstrations.demoset.DemonstrationSet`; a fit's is whatever its
  factory loads back).

- ``rl`` (params ``policy_params``, ``objects``, ``object_overrides``, ``hyper``,
  ``randomization``, ``sim``, ``seed``, ``resources``): the registered factory of
  ``job.policy_type`` (registered with ``training="rl"``) trains itself through its
  ``train_rl(session)`` method (see :mod:`workers.training.rl`); the runner's session
  makes checkpoints durable and stores the learning curve.

A third-party policy becomes trainable by giving its factory a ``fit`` method with
the same signature as :meth:`workers.policies.svr.SVRFactory.fit`, or a ``train_rl``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from workers.contract import TrainingJob
from workers.errors import WorkerError

if TYPE_CHECKING:
    from workers.training.rl import RLJob, TrainingSession

TRAINING_CODE_VERSION = "1"
"""Bumped when a change here alters artifacts; part of what training keys may hash."""


def run_job(
    job: TrainingJob, inputs: Mapping[str, bytes], session: TrainingSession | None = None
) -> bytes:
    """Run one training job; ``inputs`` holds the artifact of every ``depends_on`` key.

    ``session`` is an ``rl`` job's view of its runner (durable checkpoints, stored
    curve); without one it trains in a :class:`~workers.training.rl.LocalSession`
    (memory only: nothing survives the process).
    """
    # Imported here: the orchestrator reads TRAINING_CODE_VERSION without numpy or the sim.
    from workers.demonstrations.jobs import run_demonstrations_job, run_fit_job

    missing = [k for k in job.depends_on if k not in inputs]
    if missing:
        raise WorkerError(f"training job {job.key}: missing input artifact(s) {missing}")
    if job.kind == "demonstrations":
        return run_demonstrations_job(job)
    if job.kind == "fit":
        return run_fit_job(job, inputs)
    if job.kind == "rl":
        return _rl(job, session)
    raise WorkerError(
        f"training job {job.key}: unknown kind {job.kind!r}", hint="kinds: demonstrations, fit, rl"
    )


def rl_job(job: TrainingJob) -> RLJob:
    """The :class:`~workers.training.rl.RLJob` a trainer sees of an ``rl`` training job."""
    from workers.training.rl import RLJob

    p = dict(job.params)
    resources = dict(p.get("resources") or {})
    return RLJob(
        key=job.key,
        policy_type=job.policy_type or "",
        objects=tuple(p.get("objects") or ()),
        policy_params=dict(p.get("policy_params") or {}),
        hyper=dict(p.get("hyper") or {}),
        randomization=dict(p.get("randomization") or {}),
        sim=dict(p.get("sim") or {}),
        seed=job.seed,
        cpus=int(resources.get("cpus", 1)),
        object_overrides={k: dict(v) for k, v in (p.get("object_overrides") or {}).items()},
        gpus=float(resources.get("gpus", 0.0)),
    )


def _rl(job: TrainingJob, session: TrainingSession | None) -> bytes:
    from workers.policies import POLICIES
    from workers.training.rl import LocalSession

    if not job.policy_type:
        raise WorkerError(f"rl job {job.key}: no policy_type")
    factory: Any = POLICIES.load(job.policy_type)
    train_rl = getattr(factory, "train_rl", None)
    if train_rl is None:
        raise WorkerError(
            f"policy {job.policy_type!r} has no train_rl(session) method",
            hint="register it with training='rl' only if its factory can train itself",
        )
    result = train_rl(session if session is not None else LocalSession(rl_job(job)))
    if not isinstance(result, bytes | bytearray):
        raise WorkerError(
            f"policy {job.policy_type!r}: train_rl returned {type(result).__name__}, not bytes",
            hint="return the artifact that factory(params, artifact) loads",
        )
    return bytes(result)


__all__ = ["TRAINING_CODE_VERSION", "rl_job", "run_job"]
