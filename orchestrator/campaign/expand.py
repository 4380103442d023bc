"""Campaign spec -> trials and the training jobs they need. Pure, deterministic, no Ray.

Public API:

- ``expand(spec) -> Expansion`` with ``.trials`` (``list[TrialSpec]``, campaign
  order), ``.jobs`` (``list[TrainingJob]``, every job after the jobs it depends
  on), ``.cells`` (``list[Cell]``), ``.blocks`` (block -> trial count),
  ``.total``, ``.spec_hash`` and ``.summary()`` (the ``expand --format json``
  document).
- ``iter_trials(spec)``: the same trials one at a time (constant memory), and
  ``count(spec) -> Counts``: trials, cells, blocks and training jobs by
  arithmetic, building no trial (``graspcamp validate``).
- How a spec resolves (training kinds, training objects, pairs, condition
  combinations) is ``orchestrator.campaign.plan.Plan``, which the spec's checks
  read too; content keys and seeds are ``orchestrator.campaign.keys``.

Order. Blocks as listed; in a block, policies as listed, then (trained_on,
object) pairs (test objects as listed; for ``transfer``, each training object
in turn against every other test object), then conditions (cartesian product
over the axes in sorted name order, the zip group last, excluded combinations
dropped), then trial index. Only lists order anything: mappings (objects,
policies, condition axes) never do, so re-ordering YAML keys changes nothing.

Keys. A cell's content (campaign name, master seed, block name, the policy
entry, its training key, object and overrides, trained_on, condition,
effective randomization, success, sim, logging, backend) is hashed once; a
trial key is that digest extended by the trial index and seed (32 hex). So a
trial's key changes exactly when something that affects the trial changes:
editing one block re-keys only that block, raising ``trials`` keeps the
existing keys, and changing a policy or an object re-keys the trials using it
(wherever they are). Training objects default to every object some block
trains on, so a block edit that changes *that* set also changes the pooled
fits and transfer trials that depend on it; pin ``train.objects`` to avoid it.

Seeds. Common random numbers: a trial's seed depends on its *scene* only (master
seed, object and overrides, condition, randomization, sim), not on the policy,
block or training, so trial *i* of every policy on the same object and condition
sees the same randomized scene. That makes comparisons paired by design
(McNemar pairs by seed) and removes scene noise from the policy differences.
Per scene, ``SeedSequence(entropy=master seed, spawn_key=scene digest)``
generates one 64-bit word per trial (shifted to 63 bits, so they fit SQLite
integers); word *i* does not depend on how many are drawn. One SeedSequence
per cell instead of per trial keeps 100k trials well under a second.

Training jobs (demonstrations, fits, rl) and their keys: ``orchestrator.campaign.jobs``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from orchestrator.campaign.conditions import count_combinations
from orchestrator.campaign.jobs import TrainingJobs
from orchestrator.campaign.keys import KEY_HEX, digest, seeds, spec_hash
from orchestrator.campaign.models import Block, CampaignFields, Randomization, Sim
from orchestrator.campaign.plan import Plan
from orchestrator.campaign.spec import CampaignSpec
from orchestrator.campaign.sweeps import resolve, variant_names
from workers.contract import Backend, TrainingJob, TrialSpec, condition_label

# What a cell's trials need besides the cell: policy params, overrides, randomization, sim.
_CellContext = tuple[Mapping[str, Any], dict[str, Any], dict[str, Any], dict[str, Any]]


@dataclass(frozen=True, slots=True)
class Cell:
    """One (block, policy, trained_on, object, condition) cell and its trial count."""

    block: str
    policy: str
    policy_type: str
    trained_on: str | None
    object: str
    condition: Mapping[str, Any]
    trials: int
    backend: str
    training_key: str | None = None

    @property
    def condition_label(self) -> str:
        """``approach=D1,noise=0``, or ``-`` without conditions (as ``TrialSpec``)."""
        return condition_label(self.condition)

    def to_dict(self) -> dict[str, Any]:
        """The ``cells`` entry of ``graspcamp expand --format json``."""
        return {
            "block": self.block,
            "policy": self.policy,
            "trained_on": self.trained_on,
            "object": self.object,
            "condition": self.condition_label,
            "trials": self.trials,
        }


@dataclass(slots=True)
class Expansion:
    """Everything a campaign means: its trials, cells and training jobs."""

    campaign: str
    spec_hash: str
    trials: list[TrialSpec]
    jobs: list[TrainingJob]
    cells: list[Cell]
    blocks: dict[str, int] = field(default_factory=dict)
    variants: dict[str, list[str]] = field(default_factory=dict)
    """Policy -> its variant names (``orchestrator.campaign.sweeps``; itself when not swept)."""
    job_policies: dict[str, list[str]] = field(default_factory=dict)
    """Training job key -> the policy variants whose trials need its artifact."""

    @property
    def total(self) -> int:
        return len(self.trials)

    def summary(self, *, with_trials: bool = False) -> dict[str, Any]:
        """The ``graspcamp expand --format json`` document (``--trials`` adds ``trials``)."""
        out: dict[str, Any] = {
            "campaign": self.campaign,
            "spec_hash": self.spec_hash,
            "total": self.total,
            "blocks": dict(self.blocks),
            "training_jobs": len(self.jobs),
            "cells": [c.to_dict() for c in self.cells],
            "variants": {p: list(v) for p, v in self.variants.items()},
            "jobs": job_summaries(self.jobs, self.job_policies),
        }
        if with_trials:
            out["trials"] = [trial_summary(t) for t in self.trials]
        return out


def expand(spec: CampaignSpec) -> Expansion:
    """Every trial and training job of ``spec``, in campaign order (see module docstring)."""
    expansion = _Expander(resolve(spec), spec_hash(spec)).run()
    expansion.variants = variant_names(spec)
    return expansion


def iter_trials(spec: CampaignSpec) -> Iterator[TrialSpec]:
    """The trials of ``expand(spec)``, same order and keys, one at a time (constant memory)."""
    expander = _Expander(resolve(spec), spec_hash(spec))
    for cell, context in expander.cells():
        yield from expander._trials(cell, *context)


def iter_cells(spec: CampaignSpec) -> Iterator[Cell]:
    """The cells of ``expand(spec)``, same order, one at a time, building no trial."""
    for cell, _ in _Expander(spec, spec_hash(spec)).cells():
        yield cell


def trial_summary(t: TrialSpec) -> dict[str, Any]:
    """One entry of ``trials`` in ``graspcamp expand --format json --trials``."""
    return {
        "key": t.key,
        "block": t.block,
        "policy": t.policy,
        "trained_on": t.trained_on,
        "object": t.object,
        "condition": t.condition_label,
        "index": t.index,
        "seed": t.seed,
        "training_key": t.training_key,
    }


@dataclass(frozen=True, slots=True)
class Counts:
    """The sizes of ``expand(spec)`` without building a trial or a cell (``graspcamp validate``)."""

    campaign: str
    spec_hash: str
    total: int
    cells: int
    blocks: dict[str, int]
    jobs: tuple[TrainingJob, ...]
    """The training jobs, built (they are few), in the order ``expand`` lists them."""
    variants: dict[str, list[str]] = field(default_factory=dict)
    """As ``Expansion.variants``."""
    job_policies: dict[str, list[str]] = field(default_factory=dict)
    """As ``Expansion.job_policies``."""


def job_summaries(jobs: Iterable[TrainingJob], job_policies: Mapping[str, list[str]]) -> list[dict[str, Any]]:
    """The ``jobs`` entries of ``graspcamp expand --format json``."""
    return [
        {"key": j.key, "kind": j.kind, "policy_type": j.policy_type, "object": j.object,
         "seed": j.seed, "policies": list(job_policies.get(j.key, []))}
        for j in jobs
    ]  # fmt: skip


def count(spec: CampaignSpec) -> Counts:
    """Trials, cells, per-block trials and training jobs of ``spec``, by arithmetic."""
    counts = _Expander(resolve(spec), spec_hash(spec)).count()
    counts.variants.update(variant_names(spec))
    return counts


class _Expander:
    def __init__(self, spec: CampaignFields, hash_: str) -> None:
        self.spec = spec
        self.hash = hash_
        self.plan = Plan(spec)
        self._resolved: dict[str, dict[tuple[Any, ...], tuple[dict[str, Any], dict[str, Any]]]] = {}
        # A job's resources change where it runs, not what it learns: they key nothing.
        self.policy_content = {
            name: p.model_dump(mode="json", exclude={"sweep": True, "train": {"resources"}})
            for name, p in spec.policies.items()
        }
        self.success = spec.success.to_trial()
        self.sim = spec.sim.to_trial()
        self.training = TrainingJobs(spec, self.plan, self.sim)
        self.logging = spec.logging.model_dump(mode="json")
        self.common = {
            "campaign": spec.name,
            "master_seed": spec.seed,
            "success": self.success,
            "logging": self.logging,
        }

    def run(self) -> Expansion:
        trials: list[TrialSpec] = []
        cells: list[Cell] = []
        blocks = dict.fromkeys((b.name for b in self.spec.blocks), 0)
        for cell, context in self.cells():
            cells.append(cell)
            trials.extend(self._trials(cell, *context))
            blocks[cell.block] += cell.trials
        return Expansion(
            self.spec.name, self.hash, trials, list(self.training.jobs.values()), cells, blocks,
            job_policies=self.training.users(),
        )

    def cells(self) -> Iterator[tuple[Cell, _CellContext]]:
        """Every cell in campaign order with (params, overrides, randomization, sim), lazily."""
        spec = self.spec
        for block in spec.blocks:
            backend = block.backend or spec.backend
            for policy in block.policies:
                entry = spec.policies[policy]
                for trained_on, obj in self.plan.pairs(block, policy):
                    training_key = self.training.fit(policy, trained_on)
                    overrides = spec.objects[obj].overrides()
                    for condition, randomization, sim in self._conditions(block):
                        cell = Cell(
                            block.name,
                            policy,
                            entry.type,
                            trained_on,
                            obj,
                            condition,
                            block.trials,
                            backend,
                            training_key,
                        )
                        yield cell, (entry.params, overrides, randomization, sim)

    def count(self) -> Counts:
        """What ``run`` would build, counted: only the training jobs are made."""
        blocks = dict.fromkeys((b.name for b in self.spec.blocks), 0)
        cells = 0
        for block in self.spec.blocks:
            n = count_combinations(block.conditions)
            for policy in block.policies:
                pairs = self.plan.pairs(block, policy)
                for trained_on, _ in pairs:
                    self.training.fit(policy, trained_on)
                cells += len(pairs) * n
                blocks[block.name] += len(pairs) * n * block.trials
        total = sum(blocks.values())
        return Counts(
            self.spec.name, self.hash, total, cells, blocks, tuple(self.training.jobs.values()),
            job_policies=self.training.users(),
        )

    def _conditions(
        self, block: Block
    ) -> Iterator[tuple[dict[str, Any], dict[str, Any], dict[str, Any]]]:
        """(condition, randomization, sim) of each combination, lazily.

        Combinations are re-enumerated per (policy, pair) rather than kept, so memory
        stays flat; the settings they resolve to are memoised on the axes that set them
        (usually none), so a million combinations validate a handful of models.
        """
        memo = self._resolved.setdefault(block.name, {})
        for c in self.plan.conditions(block):
            key = tuple(
                (k, type(v).__name__, v)
                for k, v in c.items()
                if k in Randomization.model_fields or k in Sim.model_fields
            )
            if key not in memo:
                memo[key] = (self._randomization(block, c), self._sim(c))
            yield (c, *memo[key])

    def _randomization(self, block: Block, condition: Mapping[str, Any]) -> dict[str, Any]:
        values = self.spec.randomization.model_dump(mode="json")
        if block.randomization is not None:
            values.update(block.randomization.overrides())
        values.update({k: v for k, v in condition.items() if k in Randomization.model_fields})
        return Randomization.model_validate(values).model_dump(mode="json")

    def _sim(self, condition: Mapping[str, Any]) -> dict[str, Any]:
        values = {k: v for k, v in condition.items() if k in Sim.model_fields}
        if not values:
            return self.sim
        return self.spec.sim.model_validate({**self.spec.sim.model_dump(), **values}).to_trial()

    def _trials(
        self,
        cell: Cell,
        params: Mapping[str, Any],
        overrides: dict[str, Any],
        randomization: dict[str, Any],
        sim: dict[str, Any],
    ) -> Iterator[TrialSpec]:
        # Only a station's operator sees (or is blinded to) the policy; sim keys ignore it.
        operator = (
            {"blinded": self.spec.operator.blinded}
            if Backend.parse(cell.backend).station is not None
            else {}
        )
        content = {
            **self.common,
            "block": cell.block,
            "policy": cell.policy,
            "policy_entry": self.policy_content[cell.policy],
            "training_key": cell.training_key,
            "object": cell.object,
            "object_overrides": overrides,
            "trained_on": cell.trained_on,
            "condition": cell.condition,
            "randomization": randomization,
            "sim": sim,
            "backend": cell.backend,
            "operator": operator,
        }
        cell_digest = digest(content)
        scene = digest(
            {
                "master_seed": self.spec.seed,
                "object": cell.object,
                "object_overrides": overrides,
                "condition": cell.condition,
                "randomization": randomization,
                "sim": sim,
            }
        )
        base = hashlib.sha256(cell_digest)
        # One set of mappings per cell, shared by its trials: treat them as read-only.
        policy_params, condition = dict(params), dict(cell.condition)
        success, logging = self.success, self.logging
        campaign, hash_ = self.spec.name, self.hash
        for index, seed in enumerate(seeds(self.spec.seed, scene, cell.trials)):
            h = base.copy()
            h.update(b"/%d/%d" % (index, seed))
            yield (
                TrialSpec(
                    key=h.hexdigest()[:KEY_HEX],
                    campaign=campaign,
                    spec_hash=hash_,
                    block=cell.block,
                    policy=cell.policy,
                    policy_type=cell.policy_type,
                    object=cell.object,
                    index=index,
                    seed=seed,
                    trained_on=cell.trained_on,
                    condition=condition,
                    backend=cell.backend,
                    training_key=cell.training_key,
                    policy_params=policy_params,
                    object_overrides=overrides,
                    randomization=randomization,
                    success=success,
                    logging=logging,
                    sim=sim,
                    operator=operator,
                )
            )
