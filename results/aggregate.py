"""Success rates, Wilson intervals and transfer matrices over trial records.

Only finished trials are counted: ``done`` trials make up ``n``; ``errored`` ones
(an exception, a physics blow-up, a lost station) are not failed grasps, so they
are counted apart in ``errors`` and left out of ``n``. Pending, running and
cancelled trials are ignored.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from results.errors import ResultsError, did_you_mean
from results.records import TrialRecord

GROUP_FIELDS = ("policy", "trained_on", "object", "condition", "block")
DEFAULT_GROUP_BY = ("policy", "trained_on", "object", "condition")
CONFIDENCE = 0.95
# Seed 000, Table II: a quality score of 4 is "no visible modification"; anything less is damage.
UNDAMAGED_QUALITY = 4.0

GroupKey = tuple[str | None, ...]


def parse_group_by(fields: str | Sequence[str]) -> tuple[str, ...]:
    """Validate a grouping: a comma-separated string or a sequence of field names.

    Raises:
        ResultsError: for an unknown or repeated field, with a "did you mean".
    """
    names = [f.strip() for f in fields.split(",")] if isinstance(fields, str) else list(fields)
    names = [n for n in names if n]
    out: list[str] = []
    for name in names:
        if name not in GROUP_FIELDS:
            hint = did_you_mean(name, GROUP_FIELDS)
            hint += " " if hint else ""
            raise ResultsError(
                f"cannot group by {name!r}", hint=f"{hint}fields: {', '.join(GROUP_FIELDS)}"
            )
        if name in out:
            raise ResultsError(f"group-by field {name!r} is given twice")
        out.append(name)
    return tuple(out)


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """The Wilson score interval of ``successes`` out of ``n``, as scipy computes it.

    Raises:
        ResultsError: when ``n`` is 0 (no interval exists).
    """
    if n < 1:
        raise ResultsError("a Wilson interval needs at least one trial")
    from scipy.stats import binomtest

    ci = binomtest(successes, n).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


@dataclass(frozen=True, slots=True)
class Cell:
    """Aggregate of the trials sharing one value of each group-by field.

    ``rate``, ``ci_low`` and ``ci_high`` are None when ``n`` is 0 (only errored trials);
    the score means and ``damage_rate`` are None when no trial of the cell has that score.
    ``damage_rate`` is the share of scored done trials with quality below 4.
    """

    group_by: tuple[str, ...]
    key: GroupKey
    n: int
    successes: int
    rate: float | None
    ci_low: float | None
    ci_high: float | None
    prehensile_mean: float | None
    quality_mean: float | None
    damage_rate: float | None
    errors: int

    def value(self, name: str) -> str | None:
        """The cell's value of group-by field ``name``."""
        return self.key[self.group_by.index(name)]

    def as_dict(self) -> dict[str, Any]:
        """The JSON form: each group-by field, then the figures (the report contract)."""
        out: dict[str, Any] = dict(zip(self.group_by, self.key, strict=True))
        out.update(
            n=self.n,
            successes=self.successes,
            rate=self.rate,
            ci_low=self.ci_low,
            ci_high=self.ci_high,
            prehensile_mean=self.prehensile_mean,
            quality_mean=self.quality_mean,
            damage_rate=self.damage_rate,
            errors=self.errors,
        )
        return out


def sort_key(key: GroupKey) -> tuple[tuple[int, str], ...]:
    """Order group keys deterministically, empty values (no trained_on, no condition) first."""
    return tuple((0, "") if v is None else (1, v) for v in key)


def _mean(values: list[float]) -> float | None:
    # math.fsum: the mean must not depend on the order the trials arrive in.
    return math.fsum(values) / len(values) if values else None


def summarize(group_by: tuple[str, ...], key: GroupKey, records: Iterable[TrialRecord]) -> Cell:
    """One cell from the records that belong to it (only done and errored ones count)."""
    n = successes = errors = 0
    prehensile: list[float] = []
    quality: list[float] = []
    for r in records:
        if r.state == "errored":
            errors += 1
            continue
        if r.state != "done":
            continue
        n += 1
        successes += bool(r.success)
        if r.prehensile_score is not None:
            prehensile.append(r.prehensile_score)
        if r.quality_score is not None:
            quality.append(r.quality_score)
    rate = ci_low = ci_high = None
    if n:
        rate = successes / n
        ci_low, ci_high = wilson_interval(successes, n)
    damage = sum(q < UNDAMAGED_QUALITY for q in quality) / len(quality) if quality else None
    return Cell(
        group_by=group_by,
        key=key,
        n=n,
        successes=successes,
        rate=rate,
        ci_low=ci_low,
        ci_high=ci_high,
        prehensile_mean=_mean(prehensile),
        quality_mean=_mean(quality),
        damage_rate=damage,
        errors=errors,
    )


def group_records(
    records: Iterable[TrialRecord], group_by: Sequence[str]
) -> dict[GroupKey, list[TrialRecord]]:
    """Finished records by their group key, keys in ``sort_key`` order."""
    fields = tuple(group_by)
    groups: dict[GroupKey, list[TrialRecord]] = defaultdict(list)
    for r in records:
        if r.state in ("done", "errored"):
            groups[tuple(r.value(f) for f in fields)].append(r)
    return {k: groups[k] for k in sorted(groups, key=sort_key)}


def aggregate(
    records: Iterable[TrialRecord], group_by: Sequence[str] = DEFAULT_GROUP_BY
) -> list[Cell]:
    """One cell per distinct value of the group-by fields, in a deterministic order.

    The result does not depend on the order of ``records``, and the cells' ``n + errors``
    sum to the number of done and errored records.
    """
    fields = parse_group_by(group_by)
    return [summarize(fields, key, rs) for key, rs in group_records(records, fields).items()]


@dataclass(frozen=True, slots=True)
class TransferEntry:
    """One cell of a transfer matrix: ``policy`` trained on ``trained_on``, tested on ``object``."""

    policy: str
    trained_on: str
    object: str
    n: int
    successes: int
    rate: float | None
    errors: int

    def as_dict(self) -> dict[str, Any]:
        """The JSON form of the report contract."""
        return {
            "policy": self.policy,
            "trained_on": self.trained_on,
            "object": self.object,
            "n": self.n,
            "rate": self.rate,
        }


def transfer_policies(records: Iterable[TrialRecord]) -> list[str]:
    """Policies tested in a transfer design: some object was grasped by the policy trained on two or more objects."""
    trained: dict[tuple[str, str], set[str]] = defaultdict(set)
    for r in records:
        if r.trained_on is not None and r.state in ("done", "errored"):
            trained[(r.policy, r.object)].add(r.trained_on)
    return sorted({policy for (policy, _), sources in trained.items() if len(sources) > 1})


def transfer_blocks(records: Iterable[TrialRecord]) -> set[str | None]:
    """Blocks that try trained policies on objects they were not trained on.

    A block is one when some policy grasped one object (and condition) with policies
    trained on different objects (seed 000's transfer block), or when none of its trained
    trials is on the training object itself (quickstart's 2 x 2 transfer, off the diagonal).
    A tailored block that maps tangerine to the navel-orange policy has its diagonal too.
    """
    trained: dict[tuple[str | None, str, str, str], set[str]] = defaultdict(set)
    diagonal: dict[str | None, bool] = {}
    for r in records:
        if r.trained_on is not None and r.state in ("done", "errored"):
            trained[(r.block, r.policy, r.object, r.condition)].add(r.trained_on)
            diagonal[r.block] = diagonal.get(r.block, False) or r.trained_on == r.object
    mixed = {key[0] for key, sources in trained.items() if len(sources) > 1}
    return mixed | {block for block, has in diagonal.items() if not has}


def transfer_matrix(
    records: Iterable[TrialRecord], policies: Iterable[str] | None = None
) -> list[TransferEntry]:
    """Success rate of each trained policy per (trained_on, tested object), as seed 000's Fig. 6 (right).

    Pooled over blocks and conditions, so a tailored block's cells fill the diagonal of
    the transfer block's matrix.

    Args:
        records: trial records.
        policies: the policies to include; by default ``transfer_policies(records)``.
    """
    records = list(records)
    wanted = set(transfer_policies(records) if policies is None else policies)
    cells: dict[tuple[str, str, str], list[int]] = defaultdict(lambda: [0, 0, 0])
    for r in records:
        if r.policy not in wanted or r.trained_on is None:
            continue
        counts = cells[(r.policy, r.trained_on, r.object)]
        if r.state == "done":
            counts[0] += 1
            counts[1] += bool(r.success)
        elif r.state == "errored":
            counts[2] += 1
    return [
        TransferEntry(p, t, o, n, s, s / n if n else None, e)
        for (p, t, o), (n, s, e) in sorted(cells.items())
    ]
