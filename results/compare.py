"""Comparisons of two policies on trial records: pairing, then the test, then Holm.

- Wilcoxon, ``pair_by="object"``: one pair per test object, the two policies' success
  rates (or mean scores, with ``metric``) pooled over conditions.
- Wilcoxon, ``pair_by="cell"``: one pair per (object, condition) cell, and per training
  object too when both policies are trained (transfer designs).
- McNemar (``pair_by="trial"``): trial of A and trial of B with the same object,
  condition and seed (a campaign that gives every policy the same seeds), else the same
  trial index within the cell.

A policy tried in several blocks (seed 000's SVR-WHT is in the tailored and the transfer
block) must be restricted to the block(s) meant, or the pairing would pool a tailored
cell with transfer cells; such an ambiguity is an error that says how to name a block.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from results.errors import ResultsError, did_you_mean
from results.records import TrialRecord
from results.stats import DEFAULT_ALPHA, PairedResult, holm, mcnemar, wilcoxon_signed_rank

TESTS = ("wilcoxon", "mcnemar")
PAIR_BY = ("object", "cell", "trial")
METRICS = ("success", "prehensile_score", "quality_score")
CORRECTIONS = ("holm", "none")

Unit = tuple[Any, ...]


@dataclass(frozen=True, slots=True)
class ComparisonSpec:
    """Which two policies to compare, and how.

    ``a_blocks``/``b_blocks`` restrict a side to those blocks (None: every block).
    ``a_policies``/``b_policies`` make a side the pooled trials of those policies (the
    variants of a sweep a name stands for; None: the trials of ``a`` / ``b`` itself).
    A McNemar test always pairs by trial; ``pair_by`` is set to ``trial`` for it.
    """

    a: str
    b: str
    test: str = "wilcoxon"
    pair_by: str = "object"
    metric: str = "success"
    a_blocks: tuple[str, ...] | None = None
    b_blocks: tuple[str, ...] | None = None
    a_policies: tuple[str, ...] | None = None
    b_policies: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        for name, value, allowed in (
            ("test", self.test, TESTS),
            ("pair_by", self.pair_by, PAIR_BY),
            ("metric", self.metric, METRICS),
        ):
            if value not in allowed:
                hint = did_you_mean(value, allowed)
                hint += " " if hint else ""
                raise ResultsError(
                    f"comparison {self.a}:{self.b}: unknown {name} {value!r}",
                    hint=f"{hint}one of {', '.join(allowed)}",
                )
        if self.test == "mcnemar":
            object.__setattr__(self, "pair_by", "trial")
            if self.metric != "success":
                raise ResultsError(
                    f"comparison {self.label}: McNemar compares paired successes, not {self.metric}",
                    hint="use the wilcoxon test for scores",
                )
        elif self.pair_by == "trial":
            object.__setattr__(self, "test", "mcnemar")
        if self.a == self.b and self.a_blocks == self.b_blocks:
            raise ResultsError(f"comparison {self.label}: a policy compared with itself")

    @classmethod
    def parse(
        cls, text: str, *, pair_by: str = "object", metric: str = "success"
    ) -> ComparisonSpec:
        """``A:B``, ``A@BLOCK:B`` or ``A@B1,B2:B@B3``; ``pair_by`` ``trial`` means McNemar."""
        parts = text.split(":")
        if len(parts) != 2 or not all(p.strip() and not p.strip().startswith("@") for p in parts):
            raise ResultsError(
                f"cannot read comparison {text!r}",
                hint="write POLICY_A:POLICY_B, e.g. svr_wht:misimi2018 "
                "(POLICY@BLOCK restricts a side to a block)",
            )
        sides: list[tuple[str, tuple[str, ...] | None]] = []
        for part in parts:
            policy, _, blocks = part.strip().partition("@")
            names = tuple(b.strip() for b in blocks.split(",") if b.strip())
            sides.append((policy.strip(), names or None))
        (a, a_blocks), (b, b_blocks) = sides
        test = "mcnemar" if pair_by == "trial" else "wilcoxon"
        return cls(a, b, test, pair_by, metric, a_blocks, b_blocks)

    @property
    def label(self) -> str:
        """``A vs B``, with the blocks when restricted, for tables and messages."""

        if self.a_blocks and self.a_blocks == self.b_blocks:
            return f"{self.a} vs {self.b} (blocks {', '.join(self.a_blocks)})"

        def side(policy: str, blocks: tuple[str, ...] | None) -> str:
            return f"{policy}@{','.join(blocks)}" if blocks else policy

        return f"{side(self.a, self.a_blocks)} vs {side(self.b, self.b_blocks)}"


@dataclass(frozen=True, slots=True)
class Pair:
    """One pairing unit of a Wilcoxon comparison: each side's trial count and value.

    The value is the success rate, or the mean score for a score metric.
    """

    unit: Unit
    a_n: int
    a_value: float
    b_n: int
    b_value: float


@dataclass(frozen=True, slots=True)
class Comparison:
    """A comparison as reported: its result (None when it could not run) and its pairs.

    ``table`` is McNemar's (both succeeded, only A, only B, neither); ``notes`` say what a
    reader must know (units left unpaired, degenerate data, why the test did not run).
    """

    spec: ComparisonSpec
    result: PairedResult | None
    p_adjusted: float | None = None
    pairs: tuple[Pair, ...] = ()
    unit_fields: tuple[str, ...] = ()
    table: tuple[int, int, int, int] | None = None
    notes: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        """The JSON form of the report contract."""
        r = self.result
        return {
            "a": self.spec.a,
            "b": self.spec.b,
            "test": self.spec.test,
            "pair_by": self.spec.pair_by,
            "n_pairs": r.n_pairs if r else 0,
            "statistic": r.statistic if r else None,
            "z": r.z if r else None,
            "p_value": r.p_value if r else None,
            "p_adjusted": self.p_adjusted,
            "effect_size": r.effect_size if r else None,
            **({"a_policies": list(self.spec.a_policies)} if self.spec.a_policies else {}),
            **({"b_policies": list(self.spec.b_policies)} if self.spec.b_policies else {}),
        }


def _side(
    records: Sequence[TrialRecord],
    policy: str,
    blocks: tuple[str, ...] | None,
    members: tuple[str, ...] | None = None,
) -> list[TrialRecord]:
    names = set(members or (policy,))
    mine = [r for r in records if r.policy in names and r.state in ("done", "errored")]
    if not mine:
        policies = sorted({r.policy for r in records if r.state in ("done", "errored")})
        hint = did_you_mean(policy, policies)
        hint += " " if hint else ""
        raise ResultsError(
            f"no finished trials of policy {policy!r}",
            hint=f"{hint}policies with finished trials: {', '.join(policies) or 'none'}",
        )
    if blocks is None:
        return mine
    chosen = [r for r in mine if r.block in blocks]
    if not chosen:
        known = sorted({str(r.block) for r in mine})
        raise ResultsError(
            f"policy {policy!r} has no finished trials in block {', '.join(blocks)}",
            hint=f"its blocks: {', '.join(known)}",
        )
    return chosen


def _unit_fields(pair_by: str, everyone: Sequence[TrialRecord]) -> tuple[str, ...]:
    if pair_by == "object":
        return ("object",)
    # Two trained policies are paired on the training object too (transfer designs); an
    # untrained baseline (teleoperation, impedance) matches whatever the other was trained on.
    if all(r.trained_on is not None for r in everyone):
        return ("trained_on", "object", "condition")
    return ("object", "condition")


def _unit_text(unit: Unit) -> str:
    return "/".join("-" if v is None else str(v) for v in unit)


def _unit_order(unit: Unit) -> tuple[tuple[int, str], ...]:
    return tuple((0, "") if v is None else (1, str(v)) for v in unit)


def _check_unambiguous(
    side: Sequence[TrialRecord], fields: tuple[str, ...], spec: ComparisonSpec, policy: str
) -> None:
    sources: dict[Unit, set[tuple[str, str]]] = defaultdict(set)
    for r in side:
        sources[tuple(r.value(f) for f in fields)].add((str(r.block), str(r.trained_on or "-")))
    for unit in sorted(sources, key=_unit_order):
        cells = sorted(sources[unit])
        if len(cells) < 2:
            continue
        blocks = sorted({b for b, _ in cells})
        listed = "; ".join(f"block {b} trained on {t}" for b, t in cells)
        if len(blocks) > 1:
            hint = f"restrict it to one block, e.g. --compare {policy}@{blocks[0]}:... (or blocks: in the spec)"
        else:
            hint = "pair by cell to pair each training object separately"
        raise ResultsError(
            f"comparison {spec.label}: policy {policy!r} has trials of {_unit_text(unit)} "
            f"from {len(cells)} different cells ({listed})",
            hint=hint,
        )


def _value_getter(metric: str) -> Callable[[TrialRecord], float | None]:
    if metric == "success":
        return lambda r: float(bool(r.success))
    return lambda r: getattr(r, metric)


def _wilcoxon(
    spec: ComparisonSpec, a_side: list[TrialRecord], b_side: list[TrialRecord], alpha: float
) -> Comparison:
    fields = _unit_fields(spec.pair_by, [*a_side, *b_side])
    _check_unambiguous(a_side, fields, spec, spec.a)
    _check_unambiguous(b_side, fields, spec, spec.b)
    get = _value_getter(spec.metric)

    def per_unit(side: list[TrialRecord]) -> dict[Unit, tuple[int, float]]:
        values: dict[Unit, list[float]] = defaultdict(list)
        for r in side:
            value = get(r) if r.state == "done" else None
            if value is not None:
                values[tuple(r.value(f) for f in fields)].append(value)
        return {u: (len(v), sum(v) / len(v)) for u, v in values.items()}

    a_units, b_units = per_unit(a_side), per_unit(b_side)
    shared = sorted(set(a_units) & set(b_units), key=_unit_order)
    pairs = tuple(Pair(u, *a_units[u], *b_units[u]) for u in shared)
    notes = []
    for name, mine, other in ((spec.a, a_units, b_units), (spec.b, b_units, a_units)):
        alone = sorted((u for u in mine if u not in other), key=_unit_order)
        if alone:
            notes.append(
                f"left out, only {name} has trials of: {', '.join(map(_unit_text, alone))}"
            )
    if not pairs:
        what = "scored trials" if spec.metric != "success" else "finished trials"
        raise ResultsError(
            f"comparison {spec.label}: the two policies have no {'/'.join(fields)} with {what} in common",
            hint="compare policies that were tried on the same objects",
        )
    result = wilcoxon_signed_rank(
        [p.a_value for p in pairs], [p.b_value for p in pairs], alpha=alpha
    )
    return Comparison(spec, result, pairs=pairs, unit_fields=fields, notes=tuple(notes))


def _seed(r: TrialRecord) -> int | None:
    return r.seed


def _trial(r: TrialRecord) -> int | None:
    return r.trial


def _mcnemar_pairs(
    spec: ComparisonSpec,
    a_side: list[TrialRecord],
    b_side: list[TrialRecord],
    fields: tuple[str, ...],
    index: Callable[[TrialRecord], int | None],
) -> tuple[dict[Unit, TrialRecord], dict[Unit, TrialRecord]]:
    def by_key(side: list[TrialRecord], policy: str) -> dict[Unit, TrialRecord]:
        out: dict[Unit, TrialRecord] = {}
        for r in side:
            key = (*(r.value(f) for f in fields[:-1]), index(r))
            if key in out:
                raise ResultsError(
                    f"comparison {spec.label}: policy {policy!r} has two trials with "
                    f"{'/'.join(fields)} {_unit_text(key)}",
                    hint="McNemar pairs one trial of A with one of B; restrict a side "
                    "to one block (POLICY@BLOCK)",
                )
            out[key] = r
        return out

    return by_key(a_side, spec.a), by_key(b_side, spec.b)


def _mcnemar(
    spec: ComparisonSpec, a_side: list[TrialRecord], b_side: list[TrialRecord], alpha: float
) -> Comparison:
    everyone = [*a_side, *b_side]
    cell = _unit_fields("cell", everyone)
    # Same seed = same randomization: a true paired design. Failing that, trial i of A is
    # paired with trial i of B in the same cell; with independent trials the exact test
    # stays valid (it only lacks the power common random numbers would give).
    ways = [
        (name, get)
        for name, get in (("seed", _seed), ("trial", _trial))
        if all(get(r) is not None for r in everyone)
    ]
    if not ways:
        raise ResultsError(
            f"comparison {spec.label}: McNemar pairs single trials by seed or trial index, "
            "and some trials have neither",
            hint="give every row a seed or trial column, or compare rates with pair_by object",
        )
    problem: ResultsError | None = None
    for pair_on, index in ways:
        fields = (*cell, pair_on)
        try:
            a_map, b_map = _mcnemar_pairs(spec, a_side, b_side, fields, index)
        except ResultsError as e:
            problem = problem or e
            continue
        shared = [k for k in a_map if k in b_map]
        done = [k for k in shared if a_map[k].state == "done" and b_map[k].state == "done"]
        if done:
            break
        problem = problem or ResultsError(
            f"comparison {spec.label}: no finished trials of the two policies share "
            f"{'/'.join(fields)}",
            hint="McNemar needs the same seeds (or trial indices) across policies; "
            "compare success rates with pair_by object instead",
        )
    else:
        raise problem or ResultsError(f"comparison {spec.label}: nothing to pair")
    notes = []
    if pair_on == "trial" and ways[0][0] == "seed":
        notes.append(
            "the policies' trials have different seeds, so trial i of one is paired with trial i "
            "of the other in the same cell (a valid test, without the power of shared seeds)"
        )
    if len(done) < len(shared):
        notes.append(f"{len(shared) - len(done)} pairs left out because a trial errored")
    unpaired = len(a_map) + len(b_map) - 2 * len(shared)
    if unpaired:
        notes.append(f"{unpaired} trials have no partner with the same {'/'.join(fields)}")
    a_ok = [bool(a_map[k].success) for k in done]
    b_ok = [bool(b_map[k].success) for k in done]
    both = sum(x and y for x, y in zip(a_ok, b_ok, strict=True))
    only_a = sum(x and not y for x, y in zip(a_ok, b_ok, strict=True))
    only_b = sum(y and not x for x, y in zip(a_ok, b_ok, strict=True))
    table = (both, only_a, only_b, len(done) - both - only_a - only_b)
    result = mcnemar(a_ok, b_ok, alpha=alpha)
    return Comparison(spec, result, unit_fields=fields, table=table, notes=tuple(notes))


def compare(
    records: Sequence[TrialRecord], spec: ComparisonSpec, *, alpha: float = DEFAULT_ALPHA
) -> Comparison:
    """Run one comparison on trial records (``p_adjusted`` is left to ``compare_all``).

    Raises:
        ResultsError: unknown policy or block, ambiguous pairing, nothing to pair.
    """
    a_side = _side(records, spec.a, spec.a_blocks, spec.a_policies)
    b_side = _side(records, spec.b, spec.b_blocks, spec.b_policies)
    if spec.test == "mcnemar":
        return _mcnemar(spec, a_side, b_side, alpha)
    return _wilcoxon(spec, a_side, b_side, alpha)


def compare_all(
    records: Iterable[TrialRecord],
    specs: Sequence[ComparisonSpec],
    *,
    alpha: float = DEFAULT_ALPHA,
    correction: str = "holm",
    strict: bool = True,
) -> list[Comparison]:
    """Run every comparison and Holm-correct their p-values as one family.

    Args:
        records: trial records.
        specs: the comparisons, in report order.
        alpha: the significance level the notes refer to.
        correction: ``holm`` (``p_adjusted`` over the family of comparisons that ran; a
            family of one is its own p) or ``none`` (``p_adjusted`` None).
        strict: raise on a comparison that cannot run; otherwise report it, with a note.
    """
    if correction not in CORRECTIONS:
        raise ResultsError(
            f"unknown correction {correction!r}", hint=f"one of {', '.join(CORRECTIONS)}"
        )
    if not 0 < alpha < 1:
        raise ResultsError(f"alpha must be between 0 and 1, got {alpha:g}")
    records = list(records)
    ran: list[Comparison] = []
    for spec in specs:
        try:
            ran.append(compare(records, spec, alpha=alpha))
        except ResultsError as e:
            if strict:
                raise
            ran.append(Comparison(spec, None, notes=(f"not run: {e}",)))
    if correction == "none":
        return ran
    adjusted = holm([c.result.p_value if c.result else None for c in ran])
    return [
        Comparison(c.spec, c.result, p, c.pairs, c.unit_fields, c.table, c.notes)
        for c, p in zip(ran, adjusted, strict=True)
    ]
