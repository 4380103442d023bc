"""Sweeps of a policy entry: one policy variant per combination of the swept values.

A policy entry's ``sweep`` maps paths to value lists::

    trpo_sphere:
      type: trpo-hand-v1
      train: {objects: [sphere], params: {batch_size: 40000}}
      sweep: {train.params.batch_size: [40000, 80000], train.seed: [0, 1, 2]}

Paths: ``params.<key>`` (the policy's params), ``train.params.<key>`` (training
hyper-parameters; deeper keys with more dots), ``train.seed``. The variants are
the cartesian product over the paths in sorted order (values in listed order:
only lists order anything), each named ``<policy>[<key>=<value>,...]`` with the
last path component as key (the whole path where two would collide) and values in
compact JSON: ``trpo_sphere[batch_size=40000,seed=1]``. The names are stable: the
same sweep gives the same names whatever the YAML's key order.

``resolve(spec)`` returns the spec the expansion works on: swept entries replaced
by their variants (each with ``sweep: {}``), every block that names a swept policy
naming its variants instead, in order. Unswept specs come back unchanged.

``selections(spec)`` is what a comparison of ``analysis.comparisons`` may name: a
policy, one variant (``trpo_sphere[batch_size=40000,seed=1]``), a swept policy's
name for all its variants pooled, or a variant name with some keys left out for the
variants that agree on the rest (``trpo_sphere[batch_size=40000]``: every seed of
that batch size, pooled; the keys in the variant names' order).
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Mapping
from typing import Any, TypeVar

from pydantic import ValidationError

from orchestrator.campaign.errors import SpecIssue, issue
from orchestrator.campaign.models import MAX_SEED, CampaignFields, PolicyEntry

Spec = TypeVar("Spec", bound=CampaignFields)

ROOTS = ("params.", "train.params.")
MAX_VARIANTS = 1000
MAX_PARTIAL_KEYS = 6  # partial selectors (keys left out) only for sweeps of at most this many paths


def _labels(paths: list[str]) -> dict[str, str]:
    last = {p: p.rpartition(".")[2] for p in paths}
    counts: dict[str, int] = {}
    for label in last.values():
        counts[label] = counts.get(label, 0) + 1
    return {p: (label if counts[label] == 1 else p) for p, label in last.items()}


def _show(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value, separators=(",", ":"), sort_keys=True)


def _set(data: Mapping[str, Any], keys: list[str], value: Any) -> dict[str, Any]:
    out = dict(data)
    if len(keys) == 1:
        out[keys[0]] = value
    else:
        out[keys[0]] = _set(dict(out.get(keys[0]) or {}), keys[1:], value)
    return out


def variants(name: str, entry: PolicyEntry) -> list[tuple[str, PolicyEntry]]:
    """(variant name, concrete entry) of every combination; ``[(name, entry)]`` without a sweep."""
    if not entry.sweep:
        return [(name, entry)]
    paths = sorted(entry.sweep)
    labels = _labels(paths)
    out = []
    for values in itertools.product(*(entry.sweep[p] for p in paths)):
        params, train = dict(entry.params), entry.train
        for path, value in zip(paths, values, strict=True):
            if path.startswith("params."):
                params = _set(params, path.split(".")[1:], value)
            elif train is not None and path.startswith("train.params."):
                train = train.model_copy(update={"params": _set(train.params, path.split(".")[2:], value)})
            elif train is not None and path == "train.seed":
                train = train.model_copy(update={"seed": value})
        label = ",".join(f"{labels[p]}={_show(v)}" for p, v in zip(paths, values, strict=True))
        out.append((f"{name}[{label}]", entry.model_copy(update={"params": params, "train": train, "sweep": {}})))
    return out


def resolve(spec: Spec) -> Spec:
    """The spec with every swept policy replaced by its variants (see the module docstring)."""
    if not any(p.sweep for p in spec.policies.values()):
        return spec
    names: dict[str, list[str]] = {}
    policies: dict[str, PolicyEntry] = {}
    for name, entry in spec.policies.items():
        names[name] = []
        for variant, concrete in variants(name, entry):
            names[name].append(variant)
            policies[variant] = concrete
    blocks = tuple(
        b.model_copy(update={"policies": tuple(v for p in b.policies for v in names.get(p, [p]))})
        for b in spec.blocks
    )
    return spec.model_copy(update={"policies": policies, "blocks": blocks})


def selections(spec: CampaignFields) -> dict[str, list[str]]:
    """Every name a comparison side may give -> the variants it pools (module docstring)."""
    out: dict[str, list[str]] = {}
    for name, entry in spec.policies.items():
        if not entry.sweep:
            out[name] = [name]
            continue
        paths = sorted(entry.sweep)
        labels = _labels(paths)
        out[name] = []
        for values in itertools.product(*(entry.sweep[p] for p in paths)):
            shown = [f"{labels[p]}={_show(v)}" for p, v in zip(paths, values, strict=True)]
            full = f"{name}[{','.join(shown)}]"
            out[name].append(full)
            subsets: Any = range(1, len(shown)) if len(shown) <= MAX_PARTIAL_KEYS else ()
            for k in subsets:
                for chosen in itertools.combinations(shown, k):
                    out.setdefault(f"{name}[{','.join(chosen)}]", []).append(full)
            out[full] = [full]
    return out


def variant_names(spec: CampaignFields) -> dict[str, list[str]]:
    """Policy -> its variant names (a policy without a sweep is its own single variant)."""
    return {name: [v for v, _ in variants(name, entry)] for name, entry in spec.policies.items()}


def check(spec: CampaignFields) -> list[SpecIssue]:
    """Every problem of the spec's sweeps, located at ``policies.<name>.sweep.<path>``."""
    out: list[SpecIssue] = []
    for name, entry in spec.policies.items():
        total = 1
        for path, values in entry.sweep.items():
            where = ("policies", name, "sweep", path)
            total *= len(values)
            if path == "train.seed":
                if entry.train is None:
                    out.append(issue(where, "sweeps the training seed of a policy that is not trained", at_key=True))
                bad = [v for v in values if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= MAX_SEED]
                if bad:
                    out.append(issue(where, f"training seeds are integers >= 0, got {bad[0]!r}"))
            elif not path.startswith(ROOTS) or path in ROOTS or path.endswith("."):
                out.append(issue(where, f"cannot sweep {path!r}", "sweep params.<key>, train.params.<key> "
                                 "or train.seed", at_key=True))  # fmt: skip
            elif path.startswith("train.") and entry.train is None:
                out.append(issue(where, "sweeps training parameters of a policy that is not trained", at_key=True))
            elif path.startswith("params."):
                key = path.split(".")[1]
                hyper = entry.train.params if entry.train is not None else {}
                if key not in entry.params and key in hyper:
                    out.append(issue(where, f"{key!r} is a training hyper-parameter of this policy, not a "
                                     "policy param", f"did you mean 'train.params.{key}'?", at_key=True))  # fmt: skip
            seen: set[str] = set()
            for i, v in enumerate(values):
                if _show(v) in seen:
                    out.append(issue((*where, i), f"{v!r} is listed twice"))
                seen.add(_show(v))
        if total > MAX_VARIANTS:
            out.append(issue(("policies", name, "sweep"), f"makes {total} variants (limit {MAX_VARIANTS})",
                             "sweep fewer values"))  # fmt: skip
    if out:
        return out
    for name, entry in spec.policies.items():  # a swept value must still make a valid entry
        for variant, concrete in variants(name, entry):
            try:
                type(concrete).model_validate(concrete.model_dump())
            except ValidationError as e:
                first = e.errors(include_url=False)[0]
                out.append(issue(("policies", name, "sweep"), f"variant {variant}: {first['msg']}"))
                break
    return out


__all__ = ["MAX_VARIANTS", "check", "resolve", "selections", "variant_names", "variants"]
