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
- ``Plan(spec)``: how a spec resolves (training kind of each policy, training
  objects, (trained_on, object) pairs of a block, condition combinations); used
  by the expansion and by the spec's cross-reference checks. Condition
  combinations are generated lazily and counted arithmetically
  (``orchestrator.campaign.conditions``), so no check ever materialises them.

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

Training jobs (content-keyed, no campaign name, so campaigns share artifacts).
For a policy trained on demonstrations: a ``demonstrations`` job per (training
object, source) with params ``{"source", "count", "min_rating",
"object_overrides", "randomization", "sim"}``, and a ``fit`` job per (policy,
trained_on) -- or one pooled fit over all training objects -- with params
``{"policy_params", "train"}`` and ``depends_on`` the demonstration keys sorted
by object. A policy trained without demonstrations (RL) gets fit jobs only,
whose ``train`` also carries the ``objects``, their ``object_overrides`` and
``sim``. A policy registered with ``training="rl"`` gets one ``rl`` job, pooled
over its ``train.objects`` (in spec order), with params ``{"policy_params",
"objects", "object_overrides", "hyper" (the spec's train.params), "randomization",
"sim", "seed", "resources"}`` and seed ``train.seed``; its resources are not
hashed (they change where it runs, not what it learns). Job keys also hash
``workers.training.jobs.TRAINING_CODE_VERSION`` and the engine versions
(``workers.provenance.engine_versions``),
so changed training code never reuses old artifacts. ``TrialSpec.training_key``
is the trial's fit key.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from orchestrator.campaign.conditions import combinations, count_combinations
from workers.contract import TrainingJob, TrialSpec, condition_label
from workers.policies import POLICIES
from workers.provenance import engine_versions
from workers.training.jobs import TRAINING_CODE_VERSION

if TYPE_CHECKING:
    from orchestrator.campaign.spec import Block, CampaignSpec

KEY_HEX = 32
# What a cell's trials need besides the cell: policy params, overrides, randomization, sim.
_CellContext = tuple[Mapping[str, Any], dict[str, Any], dict[str, Any], dict[str, Any]]


def _digest(data: Any) -> bytes:
    from orchestrator.campaign.spec import canonical_json

    return hashlib.sha256(canonical_json(data).encode()).digest()


def _words(digest: bytes) -> tuple[int, ...]:
    return tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4))


def _seeds(entropy: int, digest: bytes, n: int) -> list[int]:
    state = np.random.SeedSequence(entropy=entropy, spawn_key=_words(digest)).generate_state(
        n, np.uint64
    )
    seeds: list[int] = (state >> np.uint64(1)).tolist()
    return seeds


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


class Plan:
    """How a spec resolves, without building trials. Assumes references are valid."""

    def __init__(self, spec: CampaignSpec) -> None:
        self.spec = spec
        self.metadata = {name: POLICIES.metadata(p.type) for name, p in spec.policies.items()}
        self._default_training: tuple[str, ...] | None = None

    def training_kind(self, policy: str) -> str | None:
        """None (untrained), ``per_object`` or ``pooled``."""
        kind: str | None = self.metadata[policy].get("training")
        return kind

    def demonstration_source(self, policy: str) -> str | None:
        """The demonstrations a policy learns from, None for one trained without any."""
        train = self.spec.policies[policy].train
        declared: str | None = self.metadata[policy].get("demonstrations")
        if declared is None:
            return None
        return train.source if train is not None and train.source else declared

    def test_objects(self, block: Block) -> tuple[str, ...]:
        return block.objects if block.objects is not None else tuple(sorted(self.spec.objects))

    def default_training_objects(self) -> tuple[str, ...]:
        """Every object a per-object policy is trained on by a 'same' or mapped block."""
        if self._default_training is None:
            found: set[str] = set()
            for block in self.spec.blocks:
                if block.trained_on == "transfer":
                    continue
                if any(self.training_kind(p) == "per_object" for p in block.policies):
                    mapping = block.trained_on if isinstance(block.trained_on, dict) else {}
                    found.update(mapping.get(o, o) for o in self.test_objects(block))
            self._default_training = tuple(sorted(found))
        return self._default_training

    def training_objects(self, policy: str) -> tuple[str, ...]:
        train = self.spec.policies[policy].train
        if train is not None and train.objects is not None:
            return train.objects
        return self.default_training_objects()

    def pairs(self, block: Block, policy: str) -> list[tuple[str | None, str]]:
        """(trained_on, test object) pairs of ``policy`` in ``block``."""
        objects = self.test_objects(block)
        if self.training_kind(policy) != "per_object":
            return [(None, o) for o in objects]
        if block.trained_on == "transfer":
            return [(t, o) for t in self.training_objects(policy) for o in objects if o != t]
        mapping = block.trained_on if isinstance(block.trained_on, dict) else {}
        return [(mapping.get(o, o), o) for o in objects]

    @staticmethod
    def conditions(block: Block) -> Iterator[dict[str, Any]]:
        """Condition combinations of ``block``, lazily (``{}`` alone without conditions)."""
        return combinations(block.conditions)

    def block_trials(self, block: Block, policy: str) -> int:
        """Trials of ``policy`` in ``block``, counted without building a combination."""
        return len(self.pairs(block, policy)) * count_combinations(block.conditions) * block.trials

    def cell_count(self) -> int:
        """Trials of the whole campaign (a product per block, nothing materialised)."""
        return sum(self.block_trials(b, p) for b in self.spec.blocks for p in b.policies)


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
    from orchestrator.campaign.spec import spec_hash
    from orchestrator.campaign.sweeps import resolve, variant_names

    expansion = _Expander(resolve(spec), spec_hash(spec)).run()
    expansion.variants = variant_names(spec)
    return expansion


def iter_trials(spec: CampaignSpec) -> Iterator[TrialSpec]:
    """The trials of ``expand(spec)``, same order and keys, one at a time (constant memory)."""
    from orchestrator.campaign.spec import spec_hash
    from orchestrator.campaign.sweeps import resolve

    expander = _Expander(resolve(spec), spec_hash(spec))
    for cell, context in expander.cells():
        yield from expander._trials(cell, *context)


def iter_cells(spec: CampaignSpec) -> Iterator[Cell]:
    """The cells of ``expand(spec)``, same order, one at a time, building no trial."""
    from orchestrator.campaign.spec import spec_hash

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
    from orchestrator.campaign.spec import spec_hash
    from orchestrator.campaign.sweeps import resolve, variant_names

    counts = _Expander(resolve(spec), spec_hash(spec)).count()
    counts.variants.update(variant_names(spec))
    return counts


class _Expander:
    def __init__(self, spec: CampaignSpec, hash_: str) -> None:
        self.spec = spec
        self.hash = hash_
        self.plan = Plan(spec)
        self.jobs: dict[str, TrainingJob] = {}
        self.fit_keys: dict[tuple[str, str | None], str] = {}
        self.engine = engine_versions()
        self._resolved: dict[str, dict[tuple[Any, ...], tuple[dict[str, Any], dict[str, Any]]]] = {}
        # A job's resources change where it runs, not what it learns: they key nothing.
        self.policy_content = {
            name: p.model_dump(mode="json", exclude={"sweep": True, "train": {"resources"}})
            for name, p in spec.policies.items()
        }
        self.success = spec.success.to_trial()
        self.sim = spec.sim.to_trial()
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
            self.spec.name, self.hash, trials, list(self.jobs.values()), cells, blocks,
            job_policies=self.job_users(),
        )

    def job_users(self) -> dict[str, list[str]]:
        """Training job key -> the policies whose trials need its artifact, in spec order."""
        users: dict[str, list[str]] = {}
        for (policy, _), key in self.fit_keys.items():
            if key is not None and policy not in users.setdefault(key, []):
                users[key].append(policy)
        return users

    def cells(self) -> Iterator[tuple[Cell, _CellContext]]:
        """Every cell in campaign order with (params, overrides, randomization, sim), lazily."""
        spec = self.spec
        for block in spec.blocks:
            backend = block.backend or spec.backend
            for policy in block.policies:
                entry = spec.policies[policy]
                for trained_on, obj in self.plan.pairs(block, policy):
                    training_key = self._fit(policy, trained_on)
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
                    self._fit(policy, trained_on)
                cells += len(pairs) * n
                blocks[block.name] += len(pairs) * n * block.trials
        total = sum(blocks.values())
        return Counts(
            self.spec.name, self.hash, total, cells, blocks, tuple(self.jobs.values()),
            job_policies=self.job_users(),
        )

    def _conditions(
        self, block: Block
    ) -> Iterator[tuple[dict[str, Any], dict[str, Any], dict[str, Any]]]:
        """(condition, randomization, sim) of each combination, lazily.

        Combinations are re-enumerated per (policy, pair) rather than kept, so memory
        stays flat; the settings they resolve to are memoised on the axes that set them
        (usually none), so a million combinations validate a handful of models.
        """
        from orchestrator.campaign.spec import Randomization, Sim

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
        from orchestrator.campaign.spec import Randomization

        values = self.spec.randomization.model_dump(mode="json")
        if block.randomization is not None:
            values.update(block.randomization.overrides())
        values.update({k: v for k, v in condition.items() if k in Randomization.model_fields})
        return Randomization.model_validate(values).model_dump(mode="json")

    def _sim(self, condition: Mapping[str, Any]) -> dict[str, Any]:
        from orchestrator.campaign.spec import Sim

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
            if cell.backend.partition(":")[0] == "station"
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
        digest = _digest(content)
        scene = _digest(
            {
                "master_seed": self.spec.seed,
                "object": cell.object,
                "object_overrides": overrides,
                "condition": cell.condition,
                "randomization": randomization,
                "sim": sim,
            }
        )
        base = hashlib.sha256(digest)
        # One set of mappings per cell, shared by its trials: treat them as read-only.
        policy_params, condition = dict(params), dict(cell.condition)
        success, logging = self.success, self.logging
        campaign, hash_ = self.spec.name, self.hash
        for index, seed in enumerate(_seeds(self.spec.seed, scene, cell.trials)):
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

    # ------------------------------------------------------------------ training jobs

    def _train_section(self, policy: str) -> dict[str, Any]:
        from orchestrator.campaign.spec import Randomization

        train = self.spec.policies[policy].train
        if train is None:
            # Unreachable for a CampaignSpec: its checks refuse a trained type without one.
            raise RuntimeError(f"policy {policy!r} has no train section")
        randomization = self.spec.randomization.model_dump(mode="json")
        if train.randomization is not None:
            randomization.update(train.randomization.overrides())
        randomization = Randomization.model_validate(randomization).model_dump(mode="json")
        return {
            "demonstrations": train.demonstrations,
            "source": self.plan.demonstration_source(policy),
            "min_rating": train.min_rating,
            "params": dict(train.params),
            "seed": train.seed,
            "randomization": randomization,
        }

    def _add(
        self,
        kind: str,
        obj: str | None,
        policy_type: str | None,
        params: dict[str, Any],
        depends_on: tuple[str, ...],
        seed_entropy: int,
    ) -> str:
        content = {
            "kind": kind,
            "object": obj,
            "policy_type": policy_type,
            "params": params,
            "depends_on": list(depends_on),
            "code": TRAINING_CODE_VERSION,
            # An artifact made under another MuJoCo / torch / scikit-learn is another artifact.
            "engine": self.engine,
        }
        digest = _digest(content)
        key = digest.hex()[:KEY_HEX]
        if key not in self.jobs:
            seed = _seeds(seed_entropy, digest, 1)[0]
            self.jobs[key] = TrainingJob(key, kind, obj, policy_type, params, depends_on, seed)
        return key

    def _demonstrations(self, train: dict[str, Any], obj: str) -> str:
        params = {
            "source": train["source"],
            "count": train["demonstrations"],
            "min_rating": train["min_rating"],
            "object_overrides": self.spec.objects[obj].overrides(),
            "randomization": train["randomization"],
            "sim": self.sim,
        }
        return self._add("demonstrations", obj, None, params, (), train["seed"])

    def _fit(self, policy: str, trained_on: str | None) -> str | None:
        kind = self.plan.training_kind(policy)
        if kind is None:
            return None
        memo = (policy, trained_on)
        if memo in self.fit_keys:
            return self.fit_keys[memo]
        if kind == "rl":
            self.fit_keys[memo] = self._rl(policy)
            return self.fit_keys[memo]
        entry = self.spec.policies[policy]
        train = self._train_section(policy)
        objects = (
            [trained_on]
            if kind == "per_object" and trained_on
            else sorted(self.plan.training_objects(policy))
        )
        if train["source"] is not None:
            depends_on = tuple(self._demonstrations(train, o) for o in objects)
            fit_train = dict(train)
        else:
            depends_on = ()
            fit_train = {
                **train,
                "object_overrides": {o: self.spec.objects[o].overrides() for o in objects},
                "sim": self.sim,
            }
        if kind == "pooled":
            fit_train["objects"] = objects
        params = {"policy_params": dict(entry.params), "train": fit_train}
        key = self._add(
            "fit",
            trained_on if kind == "per_object" else None,
            entry.type,
            params,
            depends_on,
            train["seed"],
        )
        self.fit_keys[memo] = key
        return key

    def _rl(self, policy: str) -> str:
        """The one ``rl`` job of a policy trained by reinforcement learning (pooled objects)."""
        entry = self.spec.policies[policy]
        train = self._train_section(policy)
        resources = entry.train.resources if entry.train is not None else None
        objects = list(self.plan.training_objects(policy))  # spec order: the env's object list
        params = {
            "policy_params": dict(entry.params),
            "objects": objects,
            "object_overrides": {o: self.spec.objects[o].overrides() for o in objects},
            "hyper": train["params"],
            "randomization": train["randomization"],
            "sim": self.sim,
            "seed": train["seed"],
        }
        content = {"kind": "rl", "policy_type": entry.type, "params": params, "code": TRAINING_CODE_VERSION}
        key = _digest(content).hex()[:KEY_HEX]
        if key not in self.jobs:
            # The job's seed is the spec's train.seed itself: sweeps name it ("seed=1") and
            # RL libraries seed NumPy's legacy generator, which takes 32 bits at most.
            job_params = {**params, "resources": resources.model_dump(mode="json") if resources else {}}
            self.jobs[key] = TrainingJob(key, "rl", None, entry.type, job_params, (), int(train["seed"]))
        return key
