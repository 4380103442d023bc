"""Cross-reference rules of a campaign spec, run whenever a ``CampaignFields`` is built.

Field types and ranges are pydantic's job; these are the rules that need the
whole spec or the registries: object ids in ``workers.sim.catalog``, policy
types in ``workers.policies.POLICIES`` and what their metadata asks for (a
``train`` section, demonstrations or not), backends in ``workers.trial.BACKENDS``,
names that refer to other parts of the spec, condition axes, analysis
comparisons, and the size of the expansion. Every problem is a
:class:`SpecIssue` with the field path; all of a phase's problems are raised
together. References are checked first; the rules that resolve the plan
(training objects, transfer pairs) only run on a spec whose references hold.
"""

from __future__ import annotations

from orchestrator.campaign.condition_checks import check_conditions, listed_twice
from orchestrator.campaign.conditions import combinations, membership
from orchestrator.campaign.errors import SpecError, SpecIssue, issue, unknown
from orchestrator.campaign.models import Block, CampaignFields
from orchestrator.campaign.plan import Plan
from orchestrator.campaign.rl_spec import check as rl_training_issues
from orchestrator.campaign.sweeps import check as sweep_issues
from orchestrator.campaign.sweeps import resolve as resolve_sweeps
from orchestrator.campaign.sweeps import selections as select_variants
from workers.errors import UnknownIdError, WorkerError
from workers.policies import POLICIES
from workers.sim import catalog
from workers.trial import BACKENDS

MAX_TRIALS = 5_000_000
TRAINING_KINDS = (None, "per_object", "pooled", "rl")


def check(spec: CampaignFields) -> None:
    """Raise :class:`SpecError` listing every broken rule of ``spec``."""
    issues: list[SpecIssue] = []
    issues += _objects(spec)
    issues += _backend(spec.backend, ("backend",))
    issues += _policies(spec)
    issues += sweep_issues(spec)
    issues += rl_training_issues(spec)
    issues += _blocks(spec)
    issues += _analysis(spec)
    issues += _sim(spec)
    if issues:
        raise SpecError(issues)
    issues += _plan(spec)
    if issues:
        raise SpecError(issues)


def _objects(spec: CampaignFields) -> list[SpecIssue]:
    out = []
    for obj, entry in spec.objects.items():
        overrides = entry.overrides()
        try:
            catalog.get_object(obj)
        except UnknownIdError as e:
            out.append(issue(("objects", obj), f"unknown object {obj!r}", e.hint, at_key=True))
            continue
        bad = False
        for name, value in overrides.items():
            try:
                catalog.get_object(obj, {name: value})
            except WorkerError as e:
                bad = True
                out.append(issue(("objects", obj, name), _strip_object(e.message, obj), e.hint))
        if not bad and overrides:
            try:
                catalog.get_object(obj, overrides)
            except WorkerError as e:
                out.append(issue(("objects", obj), _strip_object(e.message, obj), e.hint))
    return out


def _strip_object(message: str, obj: str) -> str:
    return message.removeprefix(f"object {obj!r}: ")


def _backend(backend: str | None, path: tuple[str | int, ...]) -> list[SpecIssue]:
    if backend is None:
        return []
    kind, sep, name = backend.partition(":")
    if kind not in BACKENDS:
        return [unknown(path, "backend", kind, BACKENDS.ids())]
    if kind == "station" and not name:
        return [issue(path, "a station backend names its station", "write 'station:<name>'")]
    if kind in ("sim", "null") and sep:
        return [issue(path, f"backend {kind!r} takes no ':{name}'", f"write '{kind}'")]
    return []


def _policies(spec: CampaignFields) -> list[SpecIssue]:
    out: list[SpecIssue] = []
    for name, entry in spec.policies.items():
        base = ("policies", name)
        try:
            meta = POLICIES.metadata(entry.type)
        except UnknownIdError as e:
            out.append(issue((*base, "type"), f"unknown policy type {entry.type!r}", e.hint))
            continue
        kind, demos, train = meta.get("training"), meta.get("demonstrations"), entry.train
        if kind not in TRAINING_KINDS:
            out.append(
                issue(
                    (*base, "type"),
                    f"policy type {entry.type!r} declares an unknown training kind {kind!r}",
                    "fix the policy's registration",
                )
            )
            continue
        if kind is None:
            if train is not None:
                out.append(
                    issue(
                        (*base, "train"),
                        f"policy type {entry.type!r} is not trained",
                        "remove 'train'",
                    )
                )
            continue
        if train is None:
            example = "train: {demonstrations: 50}" if demos else "train: {objects: [...]}"
            out.append(
                issue(
                    base,
                    f"policy type {entry.type!r} must be trained ({kind})",
                    f"add a train section, e.g. {example}",
                )
            )
            continue
        if demos and train.demonstrations is None:
            out.append(
                issue(
                    (*base, "train", "demonstrations"),
                    f"is required: {entry.type!r} learns from {demos} demonstrations",
                    "how many per training object, e.g. 50",
                )
            )
        if not demos:
            for field in ("demonstrations", "source"):
                if getattr(train, field) is not None:
                    out.append(
                        issue(
                            (*base, "train", field),
                            f"policy type {entry.type!r} learns without demonstrations",
                            f"remove '{field}'",
                        )
                    )
        if train.objects is not None:
            tpath = (*base, "train", "objects")
            out += listed_twice(tpath, train.objects)
            out += [
                unknown(
                    (*tpath, i), "object", o, spec.objects, where=" (not in the campaign's objects)"
                )
                for i, o in enumerate(train.objects)
                if o not in spec.objects
            ]
    return out


def _blocks(spec: CampaignFields) -> list[SpecIssue]:
    out: list[SpecIssue] = []
    names: set[str] = set()
    for i, block in enumerate(spec.blocks):
        base: tuple[str | int, ...] = ("blocks", i)
        if block.name in names:
            out.append(
                issue(
                    (*base, "name"),
                    f"block name {block.name!r} is used twice",
                    "block names are part of trial keys: make them unique",
                )
            )
        names.add(block.name)
        out += listed_twice((*base, "policies"), block.policies)
        out += [
            unknown((*base, "policies", j), "policy", p, spec.policies)
            for j, p in enumerate(block.policies)
            if p not in spec.policies
        ]
        if block.objects is not None:
            out += listed_twice((*base, "objects"), block.objects)
            out += [
                unknown(
                    (*base, "objects", j),
                    "object",
                    o,
                    spec.objects,
                    where=" (not in the campaign's objects)",
                )
                for j, o in enumerate(block.objects)
                if o not in spec.objects
            ]
        out += _backend(block.backend, (*base, "backend"))
        out += _trained_on(spec, block, base)
        if block.conditions is not None:
            out += check_conditions(block.conditions, (*base, "conditions"))
    return out


def _trained_on(spec: CampaignFields, block: Block, base: tuple[str | int, ...]) -> list[SpecIssue]:
    known = [p for p in block.policies if p in spec.policies]
    kinds = {}
    for p in known:
        try:
            kinds[p] = POLICIES.metadata(spec.policies[p].type).get("training")
        except UnknownIdError:
            return []  # reported under policies
    path = (*base, "trained_on")
    if block.trained_on == "transfer":
        others = [p for p in known if kinds[p] != "per_object"]
        if others:
            return [
                issue(
                    path,
                    f"'transfer' needs policies trained per object; {others[0]!r} is "
                    f"{kinds[others[0]] or 'not trained'}",
                    "test it in another block",
                )
            ]
        return []
    if not isinstance(block.trained_on, dict):
        return []
    out = []
    if known and not any(k == "per_object" for k in kinds.values()):
        out.append(
            issue(path, "no policy of this block is trained per object", "remove trained_on")
        )
    tested = block.objects if block.objects is not None else tuple(spec.objects)
    for test, trained in block.trained_on.items():
        if test not in tested:
            out.append(
                unknown(
                    (*path, test),
                    "test object",
                    test,
                    tested,
                    at_key=True,
                    where=" (not tested in this block)",
                )
            )
        if trained not in spec.objects:
            out.append(
                unknown(
                    (*path, test),
                    "object",
                    trained,
                    spec.objects,
                    where=" (not in the campaign's objects)",
                )
            )
    return out


def _analysis(spec: CampaignFields) -> list[SpecIssue]:
    out: list[SpecIssue] = []
    blocks = {b.name: b for b in spec.blocks}
    chosen = select_variants(spec) if any(p.sweep for p in spec.policies.values()) else None
    for k, comp in enumerate(spec.analysis.comparisons):
        base = ("analysis", "comparisons", k)
        sides = []
        for side in ("a", "b"):
            name = getattr(comp, side)
            if chosen is None and name not in spec.policies:
                out.append(unknown((*base, side), "policy", name, spec.policies))
            elif chosen is not None and name not in chosen:
                known = chosen if "[" in name else spec.policies  # a variant: suggest variants
                out.append(unknown((*base, side), "policy or variant", name, known))
            else:
                sides.append(set(chosen[name]) if chosen is not None else {name})
        if comp.a == comp.b:
            out.append(
                issue(
                    (*base, "b"),
                    "compares a policy with itself",
                    "a and b name two different policies",
                )
            )
        elif len(sides) == 2 and sides[0] & sides[1]:
            shared = sorted(sides[0] & sides[1])
            out.append(
                issue(
                    (*base, "b"),
                    f"{comp.a!r} and {comp.b!r} share variant(s) {', '.join(shared[:3])}",
                    "compare variants that differ, e.g. two batch sizes across the same seeds",
                )
            )
        for j, b in enumerate(comp.blocks or ()):
            if b not in blocks:
                out.append(unknown((*base, "blocks", j), "block", b, blocks))
    return out


def _sim(spec: CampaignFields) -> list[SpecIssue]:
    out = []
    steps = 1.0 / (spec.sim.control_hz * spec.sim.timestep_s)
    if steps < 1 - 1e-9 or abs(steps - round(steps)) > 1e-6:
        out.append(
            issue(
                ("sim", "control_hz"),
                f"the control period (1/{spec.sim.control_hz:g} s) "
                f"must be a whole number of timesteps ({spec.sim.timestep_s:g} s)",
                "e.g. control_hz 50 with timestep_s 0.002",
            )
        )
    if spec.logging.enabled and spec.logging.rate_hz > spec.sim.control_hz:
        out.append(
            issue(
                ("logging", "rate_hz"),
                f"must be <= sim.control_hz "
                f"({spec.sim.control_hz:g}): the log records control steps",
            )
        )
    return out


def _plan(spec: CampaignFields) -> list[SpecIssue]:
    """Rules on the resolved plan; references are known to be valid here."""
    plan = Plan(spec)
    out: list[SpecIssue] = []
    for name in spec.policies:
        kind = plan.training_kind(name)
        if kind in ("pooled", "rl") and not plan.training_objects(name):
            out.append(
                issue(
                    ("policies", name),
                    f"a {'pooled' if kind == 'pooled' else 'reinforcement-learning'} policy "
                    "needs training objects",
                    f"set policies.{name}.train.objects",
                )
            )
    for i, block in enumerate(spec.blocks):
        base: tuple[str | int, ...] = ("blocks", i)
        for policy in block.policies:
            if plan.training_kind(policy) != "per_object":
                continue
            allowed = plan.training_objects(policy)
            if block.trained_on == "transfer":
                if not allowed:
                    out.append(
                        issue(
                            (*base, "trained_on"),
                            "'transfer' has no training objects",
                            f"set policies.{policy}.train.objects",
                        )
                    )
                elif not plan.pairs(block, policy):
                    out.append(
                        issue(
                            (*base, "trained_on"),
                            "'transfer' leaves no (trained, "
                            "tested) pair: every test object is the training object",
                            "test other objects",
                        )
                    )
                continue
            train = spec.policies[policy].train
            if train is None or train.objects is None:
                continue
            for trained, tested in plan.pairs(block, policy):
                if trained not in allowed:
                    path = _pair_path(block, base, tested)
                    out.append(
                        issue(
                            path,
                            f"policy {policy!r} is not trained on {trained!r} "
                            f"(train.objects: {', '.join(allowed)})",
                            f"add it to policies.{policy}.train.objects or map it with trained_on",
                        )
                    )
    out += _comparison_overlap(spec, plan)
    swept = any(p.sweep for p in spec.policies.values())
    # arithmetic: nothing is built to count it
    total = Plan(resolve_sweeps(spec)).cell_count() if swept else plan.cell_count()
    if not out and total > MAX_TRIALS:
        out.append(
            issue(
                ("blocks",), f"expands to {total} trials (limit {MAX_TRIALS})", "split the campaign"
            )
        )
        return out
    return out


def _pair_path(block: Block, base: tuple[str | int, ...], tested: str) -> tuple[str | int, ...]:
    if isinstance(block.trained_on, dict) and tested in block.trained_on:
        return (*base, "trained_on", tested)
    if block.objects is not None:
        return (*base, "objects", block.objects.index(tested))
    return (*base, "objects")


def _comparison_overlap(spec: CampaignFields, plan: Plan) -> list[SpecIssue]:
    out = []
    for k, comp in enumerate(spec.analysis.comparisons):
        chosen = [b for b in spec.blocks if comp.blocks is None or b.name in comp.blocks]
        sides: dict[str, list[tuple[Block, set[str]]]] = {}
        missing = False
        for side in ("a", "b"):
            policy = getattr(comp, side).partition("[")[0]  # a variant is tested where its policy is
            # Where each side is tested: (block, its test objects); conditions stay unbuilt.
            tested = [
                (b, {o for _, o in plan.pairs(b, policy)}) for b in chosen if policy in b.policies
            ]
            tested = [(b, objects) for b, objects in tested if objects]
            if not tested:
                where = "the chosen blocks" if comp.blocks else "any block"
                out.append(
                    issue(
                        ("analysis", "comparisons", k, side),
                        f"policy {policy!r} is not tested in {where}",
                    )
                )
                missing = True
            sides[side] = tested
        if not missing and not _share_a_cell(sides["a"], sides["b"], comp.pair_by == "cell"):
            out.append(
                issue(
                    ("analysis", "comparisons", k, "pair_by"),
                    f"{comp.a!r} and {comp.b!r} share no {comp.pair_by} to pair by",
                    "test them on the same objects (and conditions)",
                )
            )
    return out


def _share_a_cell(
    a: list[tuple[Block, set[str]]], b: list[tuple[Block, set[str]]], by_condition: bool
) -> bool:
    """Whether some test object (and, by cell, some condition) is tested on both sides.

    Conditions are compared by streaming one block's combinations against the
    other block's axes, so memory stays flat whatever the counts.
    """
    for block_a, objects_a in a:
        for block_b, objects_b in b:
            if not objects_a & objects_b:
                continue
            if not by_condition or block_a is block_b or block_a.conditions == block_b.conditions:
                return True
            member = membership(block_b.conditions)
            if any(member(c) for c in combinations(block_a.conditions)):
                return True
    return False


__all__ = ["MAX_TRIALS", "check"]
