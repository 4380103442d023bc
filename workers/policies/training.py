"""Training jobs: ``run_job(job, inputs) -> bytes`` for ``demonstrations`` and ``fit`` nodes.

- ``demonstrations`` (params ``source``, ``count``, ``min_rating``,
  ``object_overrides``, ``randomization``): the simulated teleoperator demonstrates
  ``count`` prehensile moves of ``job.object`` in the real sim; the artifact is a
  :class:`~workers.policies.demoset.DemonstrationSet` (npz).
- ``fit`` (params ``policy_params``, ``train``): the registered factory of
  ``job.policy_type`` fits itself on the demonstration sets named by
  ``job.depends_on`` (its ``fit`` method); the artifact is whatever that factory
  loads back (npz for the SVRs, JSON for the impedance thresholds).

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

from workers.errors import WorkerError
from workers.trial import TrainingJob

if TYPE_CHECKING:
    from workers.training.rl import RLJob, TrainingSession

TRAINING_CODE_VERSION = "1"
"""Bumped when a change here alters artifacts; part of what training keys may hash."""

DEMO_SOURCES = ("haptic", "non_haptic", "softhand_handle")
"""Demonstration interfaces: seed 000's teleoperator with or without force feedback, and
seed 004's SoftHand handle (a person wearing the hand grasps a ball; soft_hand.demonstrations)."""
DEMO_PARAMS = {"source", "count", "min_rating", "object_overrides", "randomization", "sim"}


def run_job(
    job: TrainingJob, inputs: Mapping[str, bytes], session: TrainingSession | None = None
) -> bytes:
    """Run one training job; ``inputs`` holds the artifact of every ``depends_on`` key.

    ``session`` is an ``rl`` job's view of its runner (durable checkpoints, stored
    curve); without one it trains in a :class:`~workers.training.rl.LocalSession`
    (memory only: nothing survives the process).
    """
    missing = [k for k in job.depends_on if k not in inputs]
    if missing:
        raise WorkerError(f"training job {job.key}: missing input artifact(s) {missing}")
    if job.kind == "demonstrations":
        return _demonstrations(job)
    if job.kind == "fit":
        return _fit(job, inputs)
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


def _demonstrations(job: TrainingJob) -> bytes:
    from workers.policies.demonstrations import collect_demonstrations

    p = dict(job.params)
    unknown = sorted(set(p) - DEMO_PARAMS)
    if unknown:
        raise WorkerError(
            f"demonstrations job {job.key}: unknown parameter(s) {unknown}",
            hint="known: " + ", ".join(sorted(DEMO_PARAMS)),
        )
    if job.object is None:
        raise WorkerError(f"demonstrations job {job.key}: needs an object")
    source = p.get("source", "haptic")
    if source not in DEMO_SOURCES:
        raise WorkerError(f"demonstrations job {job.key}: source {source!r}", hint=", ".join(DEMO_SOURCES))
    count = int(p.get("count", 50))
    if count < 1:
        raise WorkerError(f"demonstrations job {job.key}: count must be >= 1, got {count}")
    if source == "softhand_handle":
        import json

        from workers.sim.soft_hand.demonstrations import collect

        return json.dumps(collect(count, job.seed, job.object)).encode()
    demos = collect_demonstrations(
        job.object,
        source=source,
        count=count,
        seed=job.seed,
        min_rating=float(p.get("min_rating", 3.0)),
        object_overrides=p.get("object_overrides") or {},
        randomization=p.get("randomization") or {},
        sim=p.get("sim") or {},
    )
    return demos.to_bytes()


def _fit(job: TrainingJob, inputs: Mapping[str, bytes]) -> bytes:
    from workers.policies import POLICIES
    from workers.policies.demoset import DemonstrationSet

    if not job.policy_type:
        raise WorkerError(f"fit job {job.key}: no policy_type")
    factory: Any = POLICIES.load(job.policy_type)
    fit = getattr(factory, "fit", None)
    if fit is None:
        raise WorkerError(
            f"policy {job.policy_type!r} has nothing to fit",
            hint="declare training: null for it, or give its factory a fit() method",
        )
    # A factory whose demonstrations are not DemonstrationSets decodes its own.
    decode = getattr(factory, "demonstration_set", None) or DemonstrationSet.from_bytes
    sets = [decode(inputs[k]) for k in job.depends_on]
    if not sets:
        raise WorkerError(f"fit job {job.key} ({job.policy_type}): no demonstration inputs")
    params = dict(job.params)
    result: bytes = fit(
        sets,
        object_id=job.object,
        policy_params=dict(params.get("policy_params") or {}),
        train=fit_hyperparameters(params.get("train")),
        seed=job.seed,
    )
    return result


# Keys of a campaign's ``train:`` section (orchestrator.campaign.spec.Training); the fit's own
# hyper-parameters are its ``params``.
_SECTION_KEYS = {"demonstrations", "source", "min_rating", "objects", "randomization", "params", "seed"}


def fit_hyperparameters(train: Mapping[str, Any] | None) -> dict[str, Any]:
    """The fit's hyper-parameters from a fit job's ``train`` parameter.

    That is either the campaign's whole ``train:`` section (hyper-parameters under
    its ``params``) or, for jobs built by hand, the hyper-parameters themselves.
    """
    if not train:
        return {}
    if set(train) & _SECTION_KEYS:
        return dict(train.get("params") or {})
    return dict(train)


__all__ = ["TRAINING_CODE_VERSION", "rl_job", "run_job"]
