"""Condition combinations of a block: enumerated lazily, counted by arithmetic.

``combinations(cond)`` yields them in expansion order (cartesian axes in
sorted name order, the zip group last, excluded ones dropped);
``count_combinations(cond)`` says how many there are without building one,
so a spec of 10^8 combinations is refused in milliseconds, and
``contains(cond, combo)`` tests membership without enumerating.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING, Any, cast

if TYPE_CHECKING:
    from orchestrator.spec import Conditions


def value_key(value: Any) -> tuple[str, Any]:
    """Equality of condition values as the user means it: 1 == 1.0, but True != 1."""
    if isinstance(value, bool):
        return ("b", value)
    if isinstance(value, int | float):
        return ("n", float(value))
    return ("s", value)


def combinations(cond: Conditions | None) -> Iterator[dict[str, Any]]:
    """Condition combinations, axes in sorted order (``{}`` alone without conditions).

    A generator: a block of a million combinations costs one at a time. Count
    them with :func:`count_combinations`, never with ``len(list(...))``.
    """
    if cond is None:
        yield {}
        return
    axes = sorted(cond.cartesian)
    zipped = sorted(cond.zip)
    zip_rows = list(zip(*(cond.zip[a] for a in zipped), strict=True)) if zipped else [()]
    excluded = [{a: value_key(v) for a, v in ex.items()} for ex in cond.exclude]
    values: tuple[Any, ...]
    for values in itertools.product(*(cond.cartesian[a] for a in axes), zip_rows):
        combo = dict(zip(axes, values[:-1], strict=True))
        combo.update(zip(zipped, cast(tuple[Any, ...], values[-1]), strict=True))
        if any(all(value_key(combo.get(a)) == v for a, v in ex.items()) for ex in excluded):
            continue
        yield dict(sorted(combo.items()))


class TooComplexToCount(ValueError):
    """The exclusions of a block overlap in too many ways to count within the budget."""


MAX_COUNT_STEPS = 100_000


def count_combinations(cond: Conditions | None) -> int:
    """How many combinations :func:`combinations` yields, by arithmetic.

    The product of the axis lengths (the zip group counts as one axis of its
    rows) minus the combinations some ``exclude`` entry matches. Each entry is a
    box (a set of allowed values per axis); their union is counted by splitting
    on one axis at a time into classes of values that keep the same boxes alive,
    memoised on (axis, boxes alive). Time depends on the exclusions, never on the
    product.

    Raises:
        TooComplexToCount: more than :data:`MAX_COUNT_STEPS` steps (hostile
            exclusions); the spec checks turn it into a located refusal.
    """
    if cond is None:
        return 1
    domains: list[list[Any]] = [
        [value_key(v) for v in cond.cartesian[a]] for a in sorted(cond.cartesian)
    ]
    axis_of = {a: i for i, a in enumerate(sorted(cond.cartesian))}
    zipped = sorted(cond.zip)
    rows: list[dict[str, Any]] = []
    if zipped:
        n_rows = min(len(cond.zip[a]) for a in zipped)  # unequal lengths are refused elsewhere
        rows = [{a: value_key(cond.zip[a][r]) for a in zipped} for r in range(n_rows)]
        domains.append(rows)
    sizes = [len(d) for d in domains]
    total = math.prod(sizes)
    boxes: list[list[frozenset[int] | None]] = []
    for ex in cond.exclude:
        box: list[frozenset[int] | None] = [None] * len(domains)
        on_zip = {a: value_key(v) for a, v in ex.items() if a in cond.zip}
        if any(a not in axis_of and a not in cond.zip for a in ex):
            continue  # names an axis the block lacks: matches nothing
        for a, v in ex.items():
            if a in axis_of:
                i = axis_of[a]
                box[i] = frozenset(j for j, w in enumerate(domains[i]) if w == value_key(v))
        if on_zip:
            box[-1] = frozenset(
                r for r, row in enumerate(rows) if all(row[a] == v for a, v in on_zip.items())
            )
        if all(s is None or s for s in box):
            boxes.append(box)
    return total - _union_size(sizes, boxes)


def _union_size(sizes: list[int], boxes: list[list[frozenset[int] | None]]) -> int:
    """Points of the grid ``sizes`` inside at least one box (see count_combinations)."""
    n = len(sizes)
    suffix = [1] * (n + 1)
    for i in range(n - 1, -1, -1):
        suffix[i] = suffix[i + 1] * sizes[i]
    last = [max((i for i, s in enumerate(b) if s is not None), default=-1) for b in boxes]
    memo: dict[tuple[int, frozenset[int]], int] = {}
    steps = 0

    def inside(axis: int, alive: frozenset[int]) -> int:
        nonlocal steps
        if not alive:
            return 0
        if any(last[b] < axis for b in alive):
            return suffix[axis]  # a box leaves every remaining axis free: all of it
        key = (axis, alive)
        if key in memo:
            return memo[key]
        steps += 1
        if steps > MAX_COUNT_STEPS:
            raise TooComplexToCount(f"more than {MAX_COUNT_STEPS} steps")
        free = frozenset(b for b in alive if boxes[b][axis] is None)
        classes: dict[frozenset[int], int] = {}
        mentioned: dict[int, set[int]] = {}
        for b in alive - free:
            for v in cast(frozenset[int], boxes[b][axis]):
                mentioned.setdefault(v, set()).add(b)
        for members in mentioned.values():
            sig = free | frozenset(members)
            classes[sig] = classes.get(sig, 0) + 1
        unmentioned = sizes[axis] - len(mentioned)
        if unmentioned:
            classes[free] = classes.get(free, 0) + unmentioned
        result = sum(c * inside(axis + 1, sig) for sig, c in classes.items())
        memo[key] = result
        return result

    return inside(0, frozenset(range(len(boxes))))


def contains(cond: Conditions | None, combo: Mapping[str, Any]) -> bool:
    """Whether ``combo`` is one of the combinations of ``cond`` (values as value_key compares)."""
    if cond is None:
        return not combo
    if set(combo) != set(cond.cartesian) | set(cond.zip):
        return False
    for a, values in cond.cartesian.items():
        if value_key(combo[a]) not in {value_key(v) for v in values}:
            return False
    if cond.zip:
        zipped = sorted(cond.zip)
        wanted = tuple(value_key(combo[a]) for a in zipped)
        rows = zip(*(cond.zip[a] for a in zipped), strict=False)
        if not any(tuple(value_key(v) for v in row) == wanted for row in rows):
            return False
    return not any(
        all(a in combo and value_key(combo[a]) == value_key(v) for a, v in ex.items())
        for ex in cond.exclude
    )


__all__ = [
    "MAX_COUNT_STEPS",
    "TooComplexToCount",
    "combinations",
    "contains",
    "count_combinations",
    "value_key",
]
