"""The training jobs a campaign needs, keyed by content and not by campaign name, so
campaigns share artifacts.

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

from typing import Any

from orchestrator.campaign.keys import KEY_HEX, digest, seeds
from orchestrator.campaign.models import CampaignFields, Randomization
from orchestrator.campaign.plan import Plan
from workers.contract import TrainingJob
from workers.provenance import engine_versions
from workers.training.jobs import TRAINING_CODE_VERSION


class TrainingJobs:
    """The jobs of one spec, made as the expansion asks for each policy's fit key."""

    def __init__(self, spec: CampaignFields, plan: Plan, sim: dict[str, Any]) -> None:
        self.spec = spec
        self.plan = plan
        self.sim = sim
        self.engine = engine_versions()
        self.jobs: dict[str, TrainingJob] = {}
        self.fit_keys: dict[tuple[str, str | None], str] = {}

    def users(self) -> dict[str, list[str]]:
        """Training job key -> the policies whose trials need its artifact, in spec order."""
        users: dict[str, list[str]] = {}
        for (policy, _), key in self.fit_keys.items():
            if key is not None and policy not in users.setdefault(key, []):
                users[key].append(policy)
        return users

    def _train_section(self, policy: str) -> dict[str, Any]:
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
        key_digest = digest(content)
        key = key_digest.hex()[:KEY_HEX]
        if key not in self.jobs:
            seed = seeds(seed_entropy, key_digest, 1)[0]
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

    def fit(self, policy: str, trained_on: str | None) -> str | None:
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
        key = digest(content).hex()[:KEY_HEX]
        if key not in self.jobs:
            # The job's seed is the spec's train.seed itself: sweeps name it ("seed=1") and
            # RL libraries seed NumPy's legacy generator, which takes 32 bits at most.
            job_params = {**params, "resources": resources.model_dump(mode="json") if resources else {}}
            self.jobs[key] = TrainingJob(key, "rl", None, entry.type, job_params, (), int(train["seed"]))
        return key
