"""The ``demonstrations`` and ``fit`` training jobs (dispatched by ``workers.training.jobs.run_job``).

- ``demonstrations`` (params ``source``, ``count``, ``min_rating``,
  ``object_overrides``, ``randomization``, ``sim``): the simulated teleoperator
  demonstrates ``count`` prehensile moves of ``job.object`` in the real sim
  (:mod:`workers.demonstrations.collect`); the artifact is a
  :class:`~workers.demonstrations.demoset.DemonstrationSet` (npz). Seed 004's
  ``softhand_handle`` source records a person with the SoftHand handle instead (JSON).
- ``fit`` (params ``policy_params``, ``train``): the registered factory of
  ``job.policy_type`` fits itself on the demonstration sets named by
  ``job.depends_on`` (its ``fit`` method); the artifact is whatever that factory
  loads back (npz for the SVRs, JSON for the impedance thresholds).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from workers.contract import TrainingJob
from workers.demonstrations.collect import collect_demonstrations
from workers.demonstrations.demoset import DemonstrationSet
from workers.errors import WorkerError
from workers.policies import POLICIES

DEMO_SOURCES = ("haptic", "non_haptic", "softhand_handle")
"""Demonstration interfaces: seed 000's teleoperator with or without force feedback, and
seed 004's SoftHand handle (a person wearing the hand grasps a ball; soft_hand.demonstrations)."""
DEMO_PARAMS = {"source", "count", "min_rating", "object_overrides", "randomization", "sim"}


def run_demonstrations_job(job: TrainingJob) -> bytes:
    """The artifact of a ``demonstrations`` job (its parameters checked first)."""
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


def run_fit_job(job: TrainingJob, inputs: Mapping[str, bytes]) -> bytes:
    """The artifact of a ``fit`` job: its policy factory's ``fit`` over the input demonstrations."""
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
